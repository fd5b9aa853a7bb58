//! The planner node's core ([`PlannerNode`]) without DDS: what it publishes, answers and logs
//! for each input, at node times the test chooses.

use folla_msgs::diagnostic_msgs::DiagnosticArray;
use folla_msgs::folla_msgs::{Obstacle as ObstacleMsg, ObstacleArray, ReplanRequest};
use folla_msgs::geometry_msgs::{Point, Vector3};
use folla_msgs::nav_msgs::{OccupancyGrid, Path};
use folla_msgs::std_msgs::Header;
use folla_msgs::Time;
use folla_planner::{
    PlannerInput as I, PlannerKind, PlannerNode, PlannerOutput as O, PlannerParams,
};
use folla_ros::convert;
use folla_ros::core::Level;
use folla_types::{GridMap, Pose2, Vec2, World};

fn t(s: f64) -> Option<Time> {
    Some(Time::from_seconds(s))
}

/// A walled 10 × 10 m room as `/map`.
fn room() -> OccupancyGrid {
    let world = World::new([0.0, 0.0, 10.0, 10.0], vec![]).expect("world");
    let grid = GridMap::from_world(&world, 0.05).expect("grid");
    convert::occupancy::occupancy_grid(Time::default(), "map", &grid)
}

fn goal(x: f64, y: f64) -> I {
    I::Goal(convert::goal::goal_pose(
        Time::default(),
        "map",
        Vec2::new(x, y),
        None,
    ))
}

/// `map → base_link` as the simulator publishes it (map → odom static, odom → base_link).
fn pose_inputs(x: f64, y: f64, yaw: f64) -> [I; 2] {
    let id = Pose2::new(0.0, 0.0, 0.0);
    let p = Pose2::new(x, y, yaw);
    [
        I::TfStatic(convert::tf::tf_message(
            Time::default(),
            [("map", "odom", &id)],
        )),
        I::Tf(convert::tf::tf_message(
            Time::default(),
            [("odom", "base_link", &p)],
        )),
    ]
}

fn obstacles(list: &[(u32, f64, f64, f64)]) -> I {
    I::Obstacles(ObstacleArray {
        header: Header::new(Time::default(), "map"),
        obstacles: list
            .iter()
            .map(|&(id, x, y, r)| ObstacleMsg {
                id,
                position: Point::new(x, y, 0.0),
                velocity: Vector3::new(0.0, 0.0, 0.0),
                radius: r,
            })
            .collect(),
    })
}

fn replan(call_id: u64) -> I {
    I::Replan {
        call_id,
        request: ReplanRequest {
            reason: "operator".into(),
            tracking_error: 0.0,
        },
    }
}

fn plans(out: &[O]) -> Vec<&Path> {
    out.iter()
        .filter_map(|o| match o {
            O::Plan(p) => Some(p),
            _ => None,
        })
        .collect()
}

fn statuses(out: &[O]) -> Vec<&DiagnosticArray> {
    out.iter()
        .filter_map(|o| match o {
            O::Diagnostics(d) => Some(d),
            _ => None,
        })
        .collect()
}

fn value<'a>(d: &'a DiagnosticArray, key: &str) -> Option<&'a str> {
    d.status[0]
        .values
        .iter()
        .find(|kv| kv.key == key)
        .map(|kv| kv.value.as_str())
}

fn warnings(out: &[O]) -> Vec<String> {
    out.iter()
        .filter_map(|o| match o {
            O::Log(e) if e.level == Level::Warn => Some(e.message.clone()),
            _ => None,
        })
        .collect()
}

/// A node with a map and a pose at (1, 1) facing +x; nothing published yet.
fn ready(params: PlannerParams) -> PlannerNode {
    let mut node = PlannerNode::new(params);
    node.handle(t(0.0), I::Map(room()));
    for i in pose_inputs(1.0, 1.0, 0.0) {
        node.handle(t(0.0), i);
    }
    node
}

#[test]
fn a_goal_gives_a_plan_from_point_p_and_a_goal_status() {
    let mut node = ready(PlannerParams::default());
    let out = node.handle(t(1.0), goal(8.0, 8.0));
    let p = plans(&out);
    assert_eq!(p.len(), 1, "one /plan for the goal");
    let path = p[0];
    assert_eq!(path.header.frame_id, "map");
    assert_eq!(path.header.stamp, Time::from_seconds(1.0));
    // Point P is ε = 0.25 m ahead of C = (1, 1) along +x.
    let first = &path.poses[0].pose.position;
    assert!(
        (first.x - 1.25).abs() < 1e-9 && (first.y - 1.0).abs() < 1e-9,
        "{first:?}"
    );
    let last = &path.poses.last().expect("poses").pose.position;
    assert!((last.x - 8.0).hypot(last.y - 8.0) < 1e-6);
    assert!((path.poses[0].header.stamp.as_seconds() - 1.0).abs() < 1e-9);
    let s = statuses(&out);
    assert_eq!(s.len(), 1);
    assert_eq!(value(s[0], "event"), Some("goal"));
    assert_eq!(value(s[0], "success"), Some("true"));
    assert!(out.iter().any(|o| matches!(o, O::Markers(_))));
}

#[test]
fn a_goal_before_the_map_waits_for_it() {
    let mut node = PlannerNode::new(PlannerParams::default());
    let out = node.handle(t(0.5), goal(8.0, 8.0));
    assert!(plans(&out).is_empty());
    assert!(warnings(&out).iter().any(|w| w.contains("before /map")));
    for i in pose_inputs(1.0, 1.0, 0.0) {
        node.handle(t(0.6), i);
    }
    let out = node.handle(t(1.0), I::Map(room()));
    assert_eq!(plans(&out).len(), 1, "the map applies the waiting goal");
    assert_eq!(value(statuses(&out)[0], "event"), Some("goal"));
}

#[test]
fn without_a_pose_the_first_plan_is_retried_at_each_tick() {
    let mut node = PlannerNode::new(PlannerParams::default());
    node.handle(t(0.0), I::Map(room()));
    let out = node.handle(t(0.1), goal(8.0, 8.0));
    assert!(plans(&out).is_empty(), "no pose: no plan yet");
    assert!(statuses(&out).is_empty(), "a wait is not a failed plan");
    let out = node.handle(t(0.2), I::Tick);
    assert!(plans(&out).is_empty());
    for i in pose_inputs(1.0, 1.0, 0.0) {
        node.handle(t(0.25), i);
    }
    let out = node.handle(t(0.3), I::Tick);
    assert_eq!(plans(&out).len(), 1, "the tick after the pose plans");
}

#[test]
fn refused_goals_and_maps_keep_the_previous_ones() {
    let mut node = ready(PlannerParams::default());
    node.handle(t(1.0), goal(8.0, 8.0));
    for (g, why) in [
        (goal(f64::NAN, 1.0), "not a finite point"),
        (goal(-3.0, 1.0), ""),
    ] {
        let out = node.handle(t(2.0), g);
        assert!(plans(&out).is_empty());
        let s = statuses(&out);
        assert_eq!(value(s[0], "event"), Some("goal_refused"));
        assert!(warnings(&out).iter().any(|w| w.contains(why)));
    }
    let mut bad = room();
    bad.data.truncate(100);
    let out = node.handle(t(3.0), I::Map(bad));
    assert!(warnings(&out).iter().any(|w| w.contains("/map refused")));
    let out = node.handle(t(4.0), replan(7));
    let answer = out.iter().find_map(|o| match o {
        O::ReplanResponse { call_id, response } => Some((*call_id, response)),
        _ => None,
    });
    let (id, r) = answer.expect("an answer");
    assert_eq!(id, 7);
    assert!(r.success, "{}", r.message);
    let last = &r.trajectory.poses.last().expect("poses").pose.position;
    assert!(
        (last.x - 8.0).hypot(last.y - 8.0) < 1e-6,
        "the old goal stays"
    );
    assert_eq!(plans(&out).len(), 1, "a replan republishes /plan");
}

/// The last pose of the only `/plan` in `out`.
fn plan_end(out: &[O]) -> Vec2 {
    let p = plans(out);
    assert_eq!(p.len(), 1, "one /plan");
    let last = &p[0].poses.last().expect("poses").pose.position;
    Vec2::new(last.x, last.y)
}

#[test]
fn a_goal_the_chair_fits_but_the_grid_inflation_does_not_is_moved_with_a_warning() {
    // 0.48 m from the room's east wall (x = 10): the chair (radius 0.45 m) fits, but the
    // grid's rasterised wall (cells within half a diagonal of the wall line) and the cell-centre
    // test block everything beyond x = 9.5.
    let mut node = ready(PlannerParams::default());
    let out = node.handle(t(1.0), goal(9.52, 5.0));
    let end = plan_end(&out);
    let moved = (end - Vec2::new(9.52, 5.0)).norm();
    assert!(moved > 0.0 && moved < 0.04, "moved {moved} m to {end:?}");
    assert!(end.x <= 9.5 + 1e-9 && (end.y - 5.0).abs() < 0.01, "{end:?}");
    let w = warnings(&out);
    assert!(
        w.iter().any(|m| m.contains("(9.520, 5.000)")
            && m.contains(&format!("({:.3}, {:.3})", end.x, end.y))
            && m.contains("goal_tolerance 0.5 m")),
        "{w:?}"
    );
    assert_eq!(value(statuses(&out)[0], "event"), Some("goal"));
    // A goal the grid leaves free is taken as it is, without a warning.
    let out = node.handle(t(2.0), goal(9.0, 5.0));
    assert!((plan_end(&out) - Vec2::new(9.0, 5.0)).norm() < 1e-9);
    assert!(warnings(&out).is_empty(), "{:?}", warnings(&out));
}

#[test]
fn a_goal_farther_than_goal_tolerance_from_free_space_is_refused() {
    // 0.45 m inside the wall's inflation: within the default 0.5 m tolerance, but not 0.3 m.
    let mut node = ready(PlannerParams::default());
    let out = node.handle(t(1.0), goal(9.9, 5.0));
    let end = plan_end(&out);
    assert!(end.x <= 9.5 + 1e-9 && end.x > 9.45, "{end:?}");
    let params = PlannerParams {
        goal_tolerance: 0.3,
        ..PlannerParams::default()
    };
    let mut node = ready(params);
    node.handle(t(1.0), goal(8.0, 8.0));
    let out = node.handle(t(2.0), goal(9.9, 5.0));
    assert!(plans(&out).is_empty());
    assert_eq!(value(statuses(&out)[0], "event"), Some("goal_refused"));
    let w = warnings(&out);
    assert!(
        w.iter()
            .any(|m| m.contains("inside an obstacle") && m.contains("goal_tolerance 0.3 m")),
        "{w:?}"
    );
}

#[test]
fn a_new_map_places_the_requested_goal_again() {
    let mut node = ready(PlannerParams::default());
    node.handle(t(1.0), goal(9.52, 5.0));
    // The same room with its east wall 1 m farther out (an 11 m wide room): the requested
    // goal is now free and is planned to as it was given, not to where it had been moved.
    let world = World::new([0.0, 0.0, 11.0, 10.0], vec![]).expect("world");
    let grid = GridMap::from_world(&world, 0.05).expect("grid");
    let map = convert::occupancy::occupancy_grid(Time::default(), "map", &grid);
    let out = node.handle(t(2.0), I::Map(map));
    assert!((plan_end(&out) - Vec2::new(9.52, 5.0)).norm() < 1e-9);
}

#[test]
fn a_replan_without_a_map_answers_why() {
    let mut node = PlannerNode::new(PlannerParams::default());
    let out = node.handle(t(1.0), replan(1));
    match out.last() {
        Some(O::ReplanResponse {
            call_id: 1,
            response,
        }) => {
            assert!(!response.success);
            assert!(response.message.contains("no map"), "{}", response.message);
        }
        other => panic!("{other:?}"),
    }
    assert!(plans(&out).is_empty());
}

#[test]
fn bad_obstacles_are_skipped_alone_and_counted_in_the_periodic_status() {
    let mut node = ready(PlannerParams::default());
    node.handle(t(1.0), goal(8.0, 8.0));
    let out = node.handle(
        t(1.1),
        obstacles(&[(1, 3.0, 3.0, 0.3), (2, 6.0, 3.0, 0.3), (99, 5.0, 5.0, -0.2)]),
    );
    assert!(
        warnings(&out)
            .iter()
            .any(|w| w.contains("obstacle 99") && w.contains("skipped")),
        "{:?}",
        warnings(&out)
    );
    let out = node.handle(t(1.2), I::Tick);
    let periodic: Vec<_> = statuses(&out)
        .into_iter()
        .filter(|s| value(s, "event") == Some("periodic"))
        .collect();
    assert_eq!(periodic.len(), 1);
    assert_eq!(value(periodic[0], "obstacles"), Some("2"));
    assert_eq!(value(periodic[0], "obstacle_updates"), Some("1"));
    // The next periodic status comes a second of node time later, not at every tick.
    let out = node.handle(t(1.5), I::Tick);
    assert!(statuses(&out).is_empty());
    let out = node.handle(t(2.25), I::Tick);
    assert_eq!(statuses(&out).len(), 1);
}

#[test]
fn a_wrong_frame_drops_the_message_with_one_warning_per_burst() {
    let mut node = ready(PlannerParams::default());
    let mut msg = obstacles(&[(1, 3.0, 3.0, 0.3)]);
    if let I::Obstacles(m) = &mut msg {
        m.header.frame_id = "odom".into();
    }
    let mut said = 0;
    for k in 0..20 {
        let out = node.handle(t(1.0 + 0.1 * f64::from(k)), msg.clone());
        said += warnings(&out).len();
    }
    assert_eq!(said, 1, "throttled to one warning per 5 s");
}

#[test]
fn the_straight_line_planner_ignores_the_graph() {
    let params = PlannerParams {
        planner: PlannerKind::StraightLine,
        ..PlannerParams::default()
    };
    let mut node = ready(params);
    let out = node.handle(t(1.0), goal(8.0, 1.0));
    let p = plans(&out);
    assert_eq!(p.len(), 1);
    assert!(
        p[0].poses
            .iter()
            .all(|q| (q.pose.position.y - 1.0).abs() < 1e-9),
        "every pose on the segment P → goal"
    );
}

#[test]
fn the_same_inputs_give_the_same_outputs() {
    let run = || {
        let mut node = ready(PlannerParams::default());
        let mut all = Vec::new();
        all.extend(node.handle(t(1.0), goal(8.0, 8.0)));
        for k in 0..30 {
            let s = 1.0 + 0.1 * f64::from(k);
            let x = 2.0 + 0.1 * f64::from(k);
            all.extend(node.handle(t(s), obstacles(&[(1, x, 5.0, 0.3)])));
            all.extend(node.handle(t(s + 0.05), I::Tick));
        }
        all.extend(node.handle(t(5.0), replan(3)));
        // Diagnostics carry CPU times, which differ from run to run: compare the rest.
        all.retain(|o| !matches!(o, O::Diagnostics(_) | O::Log(_)));
        all
    };
    let (a, b) = (run(), run());
    assert!(!plans(&a).is_empty());
    assert_eq!(a, b);
}

#[test]
fn shutdown_logs_the_timing_summary() {
    let mut node = ready(PlannerParams::default());
    node.handle(t(1.0), goal(8.0, 8.0));
    node.handle(t(2.0), replan(1));
    let out = node.handle(t(3.0), I::Shutdown);
    let lines: Vec<String> = out
        .iter()
        .filter_map(|o| match o {
            O::Log(e) => Some(e.message.clone()),
            _ => None,
        })
        .collect();
    assert_eq!(lines.len(), 4);
    assert!(
        lines[0].starts_with("timing replan: n=1 p50_ms="),
        "{}",
        lines[0]
    );
}
