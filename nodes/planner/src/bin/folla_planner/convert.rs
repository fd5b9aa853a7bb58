//! Conversions between `folla_msgs` and the planner library's types: the one module at that
//! boundary. Every incoming message is checked here; a refusal is a `String` reason the node
//! logs (throttled) before dropping the message.

use folla_msgs::builtin_interfaces::Time;
use folla_msgs::folla_msgs::ObstacleArray;
use folla_msgs::geometry_msgs::{Point, Pose, PoseStamped, Vector3};
use folla_msgs::nav_msgs::{OccupancyGrid, Odometry, Path};
use folla_msgs::quaternion;
use folla_msgs::std_msgs::{ColorRGBA, Header};
use folla_msgs::visualization_msgs::{Marker, MarkerArray};
use folla_planner::Markers;
use folla_types::{GridMap, Obstacle, Trajectory, Vec2};

/// `/map` → a validated grid. Refused: a frame other than `global_frame`, and what
/// [`folla_ros::convert::occupancy::grid_map`] refuses (rotated or non-finite origin, zero or
/// non-finite resolution, data size ≠ width × height).
pub fn grid_map(msg: &OccupancyGrid, global_frame: &str) -> Result<GridMap, String> {
    if msg.header.frame_id != global_frame {
        return Err(format!(
            "map frame {:?} is not the global frame {global_frame:?}",
            msg.header.frame_id
        ));
    }
    folla_ros::convert::occupancy::grid_map(msg).map_err(|e| e.to_string())
}

/// `/goal_pose` → (frame, position). Only the shape is checked here (finite position); the
/// frame, the map's extent and obstacles are the planner's checks (`set_goal_in_frame`).
pub fn goal(msg: &PoseStamped) -> Result<(String, Vec2), String> {
    let p = &msg.pose.position;
    if !(p.x.is_finite() && p.y.is_finite()) {
        return Err(format!("goal ({}, {}) is not a finite point", p.x, p.y));
    }
    Ok((msg.header.frame_id.clone(), Vec2::new(p.x, p.y)))
}

/// `/obstacles` → the library's obstacles, and why each skipped one was skipped. The whole
/// message is refused when its frame is not `global_frame`; otherwise an obstacle with a
/// non-finite field or a negative radius, or repeating an earlier track id, is skipped (the
/// node warns) and the others are kept.
pub fn obstacles(
    msg: &ObstacleArray,
    global_frame: &str,
) -> Result<(Vec<Obstacle>, Vec<String>), String> {
    if msg.header.frame_id != global_frame {
        return Err(format!(
            "obstacles frame {:?} is not the global frame {global_frame:?}",
            msg.header.frame_id
        ));
    }
    let mut out: Vec<Obstacle> = Vec::with_capacity(msg.obstacles.len());
    let mut skipped = Vec::new();
    for o in &msg.obstacles {
        let ob = Obstacle {
            id: o.id,
            position: Vec2::new(o.position.x, o.position.y),
            velocity: Vec2::new(o.velocity.x, o.velocity.y),
            radius: o.radius,
        };
        if let Err(e) = ob.validate() {
            skipped.push(e.to_string());
        } else if out.iter().any(|k| k.id == o.id) {
            skipped.push(format!("obstacle {}: track id repeated", o.id));
        } else {
            out.push(ob);
        }
    }
    Ok((out, skipped))
}

/// `/odom` → the forward speed (twist in `base_link`, m/s). Refused: non-finite.
pub fn odom_speed(msg: &Odometry) -> Result<f64, String> {
    let v = msg.twist.twist.linear.x;
    if !v.is_finite() {
        return Err(format!("odometry speed {v} is not finite"));
    }
    Ok(v)
}

/// A trajectory → `/plan` (nav_msgs/Path, frame `global_frame`): one pose per trajectory
/// point, `header.stamp` = its time-law time, orientation along the path (the velocity's
/// direction, or the direction to the next distinct point when the velocity is zero; the last
/// pose keeps the previous orientation).
pub fn path(stamp: Time, frame: &str, trajectory: &Trajectory) -> Path {
    let pts = trajectory.points();
    let mut yaws = Vec::with_capacity(pts.len());
    let mut last_yaw = 0.0;
    for (k, p) in pts.iter().enumerate() {
        let yaw = if p.velocity.norm() > 1e-9 {
            Some(p.velocity.y.atan2(p.velocity.x))
        } else {
            pts[k + 1..]
                .iter()
                .map(|q| q.position - p.position)
                .find(|d| d.norm() > 1e-9)
                .map(|d| d.y.atan2(d.x))
        };
        last_yaw = yaw.unwrap_or(last_yaw);
        yaws.push(last_yaw);
    }
    // Poses before the first known heading take the first one found.
    if let Some(first) = pts
        .iter()
        .zip(&yaws)
        .position(|(p, _)| p.velocity.norm() > 1e-9)
    {
        let y0 = yaws[first];
        for y in yaws.iter_mut().take(first) {
            if *y == 0.0 {
                *y = y0;
            }
        }
    }
    Path {
        header: Header::new(stamp, frame),
        poses: pts
            .iter()
            .zip(yaws)
            .map(|(p, yaw)| PoseStamped {
                header: Header::new(Time::from_seconds(p.t), frame),
                pose: Pose {
                    position: Point::new(p.position.x, p.position.y, 0.0),
                    orientation: quaternion::from_yaw(yaw),
                },
            })
            .collect(),
    }
}

fn color(r: f32, g: f32, b: f32, a: f32) -> ColorRGBA {
    ColorRGBA { r, g, b, a }
}

fn point(p: Vec2, z: f64) -> Point {
    Point::new(p.x, p.y, z)
}

/// Segments of a circle of `n` sides as LINE_LIST point pairs.
fn circle(c: Vec2, r: f64, z: f64, n: usize, out: &mut Vec<Point>) {
    for k in 0..n {
        let a0 = std::f64::consts::TAU * k as f64 / n as f64;
        let a1 = std::f64::consts::TAU * (k + 1) as f64 / n as f64;
        out.push(point(c + Vec2::new(a0.cos(), a0.sin()) * r, z));
        out.push(point(c + Vec2::new(a1.cos(), a1.sin()) * r, z));
    }
}

/// `~/markers`: a DELETEALL, then (stable ids per namespace) the tree edges (thin LINE_LIST),
/// the predicted areas (capsule outlines), the virtual boxes (flat cylinders), the path
/// (LINE_STRIP) and the goal (sphere).
pub fn markers(stamp: Time, frame: &str, m: &Markers) -> MarkerArray {
    let header = Header::new(stamp, frame);
    let base = |ns: &str, id: i32, type_: i32| Marker::added(header.clone(), ns, id, type_);
    let mut out = vec![Marker::delete_all(header.clone(), "global_planner")];
    if !m.tree_edges.is_empty() {
        let mut e = base("tree", 0, Marker::LINE_LIST);
        e.scale = Vector3::new(0.01, 0.0, 0.0);
        e.color = color(0.5, 0.5, 0.5, 0.4);
        for (a, b) in &m.tree_edges {
            e.points.push(point(*a, 0.0));
            e.points.push(point(*b, 0.0));
        }
        out.push(e);
    }
    if !m.predicted_areas.is_empty() {
        let mut e = base("predicted_areas", 0, Marker::LINE_LIST);
        e.scale = Vector3::new(0.03, 0.0, 0.0);
        e.color = color(1.0, 0.6, 0.0, 0.8);
        for c in &m.predicted_areas {
            circle(c.a, c.radius, 0.02, 24, &mut e.points);
            circle(c.b, c.radius, 0.02, 24, &mut e.points);
            let d = c.b - c.a;
            if d.norm() > 1e-9 {
                let n = Vec2::new(-d.y, d.x) / d.norm() * c.radius;
                for s in [n, -n] {
                    e.points.push(point(c.a + s, 0.02));
                    e.points.push(point(c.b + s, 0.02));
                }
            }
        }
        out.push(e);
    }
    for (k, (c, r)) in m.virtual_boxes.iter().enumerate() {
        let mut e = base("virtual_boxes", k as i32, Marker::CYLINDER);
        e.pose.position = point(*c, 0.05);
        e.scale = Vector3::new(2.0 * r, 2.0 * r, 0.1);
        e.color = color(0.9, 0.2, 0.1, 0.4);
        out.push(e);
    }
    if m.path.len() >= 2 {
        let mut e = base("path", 0, Marker::LINE_STRIP);
        e.scale = Vector3::new(0.05, 0.0, 0.0);
        e.color = color(0.1, 0.8, 0.2, 1.0);
        e.points = m.path.iter().map(|p| point(*p, 0.05)).collect();
        out.push(e);
    }
    if let Some(g) = m.goal {
        let mut e = base("goal", 0, Marker::SPHERE);
        e.pose.position = point(g, 0.1);
        e.scale = Vector3::new(0.2, 0.2, 0.2);
        e.color = color(0.1, 0.3, 1.0, 1.0);
        out.push(e);
    }
    MarkerArray { markers: out }
}

#[cfg(test)]
mod tests {
    use super::*;
    use folla_msgs::folla_msgs::Obstacle as ObstacleMsg;
    use folla_planner::{Planner, PlannerParams};
    use folla_types::TrajectoryPoint;

    fn map_msg(res: f32, w: u32, h: u32, n: usize) -> OccupancyGrid {
        let mut m = OccupancyGrid::default();
        m.header.frame_id = "map".into();
        m.info.resolution = res;
        m.info.width = w;
        m.info.height = h;
        m.info.origin.orientation = quaternion::from_yaw(0.0);
        m.data = vec![0; n];
        m
    }

    /// A 10 × 10 m room at 0.1 m with a wall block at x ∈ [4, 6], y ∈ [0, 8].
    fn room() -> OccupancyGrid {
        let mut m = map_msg(0.1, 100, 100, 10_000);
        for r in 0..80 {
            for c in 40..60 {
                m.data[r * 100 + c] = 100;
            }
        }
        m
    }

    #[test]
    fn good_map_is_accepted() {
        let g = grid_map(&room(), "map").unwrap();
        assert_eq!((g.width(), g.height()), (100, 100));
    }

    #[test]
    fn zero_resolution_map_is_refused() {
        let e = grid_map(&map_msg(0.0, 10, 10, 100), "map").unwrap_err();
        assert!(e.contains("resolution"), "{e}");
    }

    #[test]
    fn bad_data_size_map_is_refused() {
        let e = grid_map(&map_msg(0.1, 10, 10, 99), "map").unwrap_err();
        assert!(e.contains("99") || e.contains("size"), "{e}");
    }

    #[test]
    fn rotated_or_wrong_frame_map_is_refused() {
        let mut m = map_msg(0.1, 10, 10, 100);
        m.info.origin.orientation = quaternion::from_yaw(0.3);
        assert!(grid_map(&m, "map").unwrap_err().contains("rotated"));
        let mut m = map_msg(0.1, 10, 10, 100);
        m.header.frame_id = "odom".into();
        assert!(grid_map(&m, "map").unwrap_err().contains("frame"));
    }

    #[test]
    fn nan_goal_is_refused() {
        let mut g = PoseStamped::default();
        g.header.frame_id = "map".into();
        g.pose.position.x = f64::NAN;
        assert!(goal(&g).unwrap_err().contains("finite"));
        g.pose.position.x = 1.0;
        assert_eq!(goal(&g).unwrap(), ("map".into(), Vec2::new(1.0, 0.0)));
    }

    #[test]
    fn goal_in_obstacle_or_wrong_frame_is_refused_by_the_planner() {
        let grid = grid_map(&room(), "map").unwrap();
        let mut p = Planner::from_grid(PlannerParams::default(), &grid).unwrap();
        let mut g = PoseStamped::default();
        g.header.frame_id = "map".into();
        g.pose.position = Point::new(5.0, 4.0, 0.0);
        let (frame, at) = goal(&g).unwrap();
        let e = p.set_goal_in_frame(&frame, at).unwrap_err().to_string();
        assert!(e.contains("inside an obstacle"), "{e}");
        let e = p
            .set_goal_in_frame("odom", Vec2::new(8.0, 8.0))
            .unwrap_err()
            .to_string();
        assert!(e.contains("frame"), "{e}");
        let e = p
            .set_goal_in_frame("map", Vec2::new(11.0, 8.0))
            .unwrap_err()
            .to_string();
        assert!(e.contains("outside"), "{e}");
        assert!(p.goal().is_none());
    }

    fn obstacles_msg(radius: f64, x: f64) -> ObstacleArray {
        let mut m = ObstacleArray::default();
        m.header.frame_id = "map".into();
        m.obstacles.push(ObstacleMsg {
            id: 1,
            position: Point::new(1.0, 1.0, 0.0),
            velocity: Vector3::new(0.5, 0.0, 0.0),
            radius: 0.3,
        });
        m.obstacles.push(ObstacleMsg {
            id: 2,
            position: Point::new(x, 2.0, 0.0),
            velocity: Vector3::new(0.0, 0.0, 0.0),
            radius,
        });
        m
    }

    #[test]
    fn negative_radius_nan_or_repeated_obstacles_are_skipped_alone() {
        let (ok, skipped) = obstacles(&obstacles_msg(0.3, 2.0), "map").unwrap();
        assert_eq!((ok.len(), skipped.len()), (2, 0));
        let (ok, skipped) = obstacles(&obstacles_msg(-0.1, 2.0), "map").unwrap();
        assert_eq!(ok.iter().map(|o| o.id).collect::<Vec<_>>(), [1]);
        assert_eq!(skipped.len(), 1);
        assert!(skipped[0].contains("obstacle 2"), "{skipped:?}");
        let (ok, skipped) = obstacles(&obstacles_msg(0.3, f64::NAN), "map").unwrap();
        assert_eq!((ok.len(), skipped.len()), (1, 1));
        let mut m = obstacles_msg(0.3, 2.0);
        m.obstacles[1].id = 1;
        let (ok, skipped) = obstacles(&m, "map").unwrap();
        assert_eq!(ok.len(), 1);
        assert!(skipped[0].contains("repeated"), "{skipped:?}");
        let mut m = obstacles_msg(0.3, 2.0);
        m.header.frame_id = "base_link".into();
        assert!(obstacles(&m, "map").unwrap_err().contains("frame"));
    }

    #[test]
    fn nan_odometry_is_refused() {
        let mut o = Odometry::default();
        o.twist.twist.linear.x = 0.3;
        assert_eq!(odom_speed(&o).unwrap(), 0.3);
        o.twist.twist.linear.x = f64::NAN;
        assert!(odom_speed(&o).is_err());
    }

    #[test]
    fn path_stamps_are_the_time_law_and_orientation_follows_the_path() {
        let t = Trajectory::new(vec![
            TrajectoryPoint::new(10.0, Vec2::new(0.0, 0.0), Vec2::new(0.0, 0.0)),
            TrajectoryPoint::new(10.2, Vec2::new(0.0, 0.1), Vec2::new(0.0, 0.5)),
            TrajectoryPoint::new(10.4, Vec2::new(0.0, 0.2), Vec2::new(0.0, 0.0)),
        ])
        .unwrap();
        let p = path(Time::from_seconds(10.0), "map", &t);
        assert_eq!(p.header.frame_id, "map");
        assert_eq!(p.poses.len(), 3);
        let stamps: Vec<f64> = p
            .poses
            .iter()
            .map(|q| q.header.stamp.as_seconds())
            .collect();
        for (s, want) in stamps.iter().zip([10.0, 10.2, 10.4]) {
            assert!((s - want).abs() < 1e-6, "{s} vs {want}");
        }
        for q in &p.poses {
            let yaw = quaternion::to_yaw(&q.pose.orientation);
            assert!((yaw - std::f64::consts::FRAC_PI_2).abs() < 1e-9, "{yaw}");
        }
    }

    #[test]
    fn markers_start_with_deleteall_and_have_stable_namespaces() {
        let m = Markers {
            tree_edges: vec![(Vec2::new(0.0, 0.0), Vec2::new(1.0, 0.0))],
            path: vec![Vec2::new(0.0, 0.0), Vec2::new(1.0, 1.0)],
            goal: Some(Vec2::new(1.0, 1.0)),
            ..Markers::default()
        };
        let a = markers(Time::from_seconds(1.0), "map", &m);
        assert_eq!(a.markers[0].action, Marker::DELETEALL);
        let ns: Vec<&str> = a.markers.iter().skip(1).map(|m| m.ns.as_str()).collect();
        assert_eq!(ns, ["tree", "path", "goal"]);
        assert_eq!(a.markers[1].points.len(), 2);
    }
}
