//! Conversions between `folla_msgs` and the perception library's types: the one module at
//! that boundary.

use folla_msgs::builtin_interfaces::Time;
use folla_msgs::folla_msgs::{Obstacle as ObstacleMsg, ObstacleArray};
use folla_msgs::geometry_msgs::{Point, Pose, Vector3};
use folla_msgs::nav_msgs::OccupancyGrid;
use folla_msgs::point_cloud::PointCloudError;
use folla_msgs::sensor_msgs::LaserScan;
use folla_msgs::std_msgs::{ColorRGBA, Header};
use folla_msgs::visualization_msgs::{Marker, MarkerArray};
use folla_perception::{RawScan, Track};
use folla_types::{GridMap, Obstacle};

/// The library's view of a LaserScan.
pub fn raw_scan(msg: &LaserScan) -> RawScan<'_> {
    RawScan {
        angle_min: f64::from(msg.angle_min),
        angle_max: f64::from(msg.angle_max),
        angle_increment: f64::from(msg.angle_increment),
        range_min: f64::from(msg.range_min),
        range_max: f64::from(msg.range_max),
        ranges: &msg.ranges,
    }
}

/// A short stable name of the kind of a cloud fault, for log keys (each kind is throttled on
/// its own, so one fault never hides another).
pub fn cloud_error_kind(e: &PointCloudError) -> &'static str {
    match e {
        PointCloudError::MissingField { .. } => "missing_field",
        PointCloudError::UnknownDatatype { .. } => "unknown_datatype",
        PointCloudError::FieldOutsidePoint { .. } => "field_outside_point",
        PointCloudError::RowStepTooSmall { .. } => "row_step_too_small",
        PointCloudError::DataLength { .. } => "data_length",
        _ => "cloud_layout",
    }
}

/// `/map` as a grid: [`folla_ros::convert::occupancy::grid_map`].
pub fn grid_map(msg: &OccupancyGrid) -> Result<GridMap, String> {
    folla_ros::convert::occupancy::grid_map(msg).map_err(|e| e.to_string())
}

/// `/obstacles`.
pub fn obstacle_array(stamp: Time, frame: &str, obstacles: &[Obstacle]) -> ObstacleArray {
    ObstacleArray {
        header: Header::new(stamp, frame),
        obstacles: obstacles
            .iter()
            .map(|o| ObstacleMsg {
                id: o.id,
                position: Point {
                    x: o.position.x,
                    y: o.position.y,
                    z: 0.0,
                },
                velocity: Vector3 {
                    x: o.velocity.x,
                    y: o.velocity.y,
                    z: 0.0,
                },
                radius: o.radius,
            })
            .collect(),
    }
}

fn color(r: f32, g: f32, b: f32, a: f32) -> ColorRGBA {
    ColorRGBA { r, g, b, a }
}

/// `~/markers`: a DELETEALL, then per published track a flat cylinder (the virtual box), a
/// velocity arrow and its id; tentative or coasting tracks in grey.
pub fn markers(stamp: Time, frame: &str, tracks: &[Track], published: &[Obstacle]) -> MarkerArray {
    let header = Header::new(stamp, frame);
    let mut out = vec![Marker::delete_all(header.clone(), "perception")];
    for (k, t) in tracks.iter().enumerate() {
        let shown = t.id.is_some_and(|id| published.iter().any(|o| o.id == id));
        let c = if shown {
            color(0.9, 0.2, 0.1, 0.6)
        } else {
            color(0.6, 0.6, 0.6, 0.3)
        };
        let p = t.position();
        let v = t.velocity();
        let base = 3 * k as i32;
        let at = |z: f64| Pose {
            position: Point { x: p.x, y: p.y, z },
            ..Pose::default()
        };
        out.push(Marker {
            header: header.clone(),
            ns: "virtual_box".into(),
            id: base,
            type_: Marker::CYLINDER,
            action: Marker::ADD,
            pose: at(0.05),
            scale: Vector3 {
                x: 2.0 * t.radius,
                y: 2.0 * t.radius,
                z: 0.1,
            },
            color: c,
            ..Marker::default()
        });
        out.push(Marker {
            header: header.clone(),
            ns: "velocity".into(),
            id: base + 1,
            type_: Marker::ARROW,
            action: Marker::ADD,
            points: vec![
                Point {
                    x: p.x,
                    y: p.y,
                    z: 0.1,
                },
                Point {
                    x: p.x + v.x,
                    y: p.y + v.y,
                    z: 0.1,
                },
            ],
            scale: Vector3 {
                x: 0.05,
                y: 0.1,
                z: 0.1,
            },
            color: c,
            ..Marker::default()
        });
        out.push(Marker {
            header: header.clone(),
            ns: "id".into(),
            id: base + 2,
            type_: Marker::TEXT_VIEW_FACING,
            action: Marker::ADD,
            pose: at(0.6),
            scale: Vector3 {
                x: 0.0,
                y: 0.0,
                z: 0.3,
            },
            color: color(1.0, 1.0, 1.0, 0.9),
            text: t.id.map_or_else(|| "?".to_string(), |id| id.to_string()),
            ..Marker::default()
        });
    }
    MarkerArray { markers: out }
}

#[cfg(test)]
mod tests {
    use super::*;
    use folla_msgs::nav_msgs::MapMetaData;
    use folla_msgs::quaternion;
    use folla_perception::{Perception, PerceptionParams, Sweep};
    use folla_types::Vec2;

    fn grid(yaw: f64, cells: usize) -> OccupancyGrid {
        OccupancyGrid {
            info: MapMetaData {
                resolution: 0.1,
                width: 4,
                height: 3,
                origin: Pose {
                    position: Point {
                        x: -1.0,
                        y: 2.0,
                        z: 0.0,
                    },
                    orientation: quaternion::from_yaw(yaw),
                },
                ..MapMetaData::default()
            },
            data: vec![0; cells],
            ..OccupancyGrid::default()
        }
    }

    #[test]
    fn cloud_fault_kinds_are_distinct() {
        let name = || "x".to_string();
        let all = [
            PointCloudError::MissingField { name: name() },
            PointCloudError::UnknownDatatype {
                name: name(),
                datatype: 0,
            },
            PointCloudError::FieldOutsidePoint {
                name: name(),
                offset: 0,
                size: 4,
                point_step: 2,
            },
            PointCloudError::RowStepTooSmall {
                row_step: 0,
                width: 1,
                point_step: 4,
            },
            PointCloudError::DataLength {
                expected: 4,
                actual: 3,
            },
        ];
        let kinds: std::collections::BTreeSet<&str> = all.iter().map(cloud_error_kind).collect();
        assert_eq!(kinds.len(), all.len());
    }

    #[test]
    fn maps_are_converted_or_refused() {
        let g = grid_map(&grid(0.0, 12)).unwrap();
        assert_eq!((g.width(), g.height()), (4, 3));
        assert_eq!(g.origin(), Vec2::new(-1.0, 2.0));
        assert!(grid_map(&grid(0.3, 12)).unwrap_err().contains("rotated"));
        assert!(grid_map(&grid(0.0, 11)).is_err());
    }

    #[test]
    fn obstacles_and_markers_carry_the_tracks() {
        let obs = [Obstacle::new(
            7,
            Vec2::new(1.0, 2.0),
            Vec2::new(0.5, 0.0),
            0.3,
        )];
        let msg = obstacle_array(Time::from_seconds(3.5), "map", &obs);
        assert_eq!(msg.header.frame_id, "map");
        assert_eq!(msg.obstacles.len(), 1);
        let o = &msg.obstacles[0];
        assert_eq!(
            (o.id, o.position.x, o.position.y, o.velocity.x, o.radius),
            (7, 1.0, 2.0, 0.5, 0.3)
        );

        // Three cycles of a point cluster: one confirmed track → DELETEALL + 3 markers.
        let mut p = Perception::new(PerceptionParams::default()).unwrap();
        let sweep = Sweep {
            origin: Vec2::zeros(),
            points: (0..10)
                .map(|k| Vec2::new(2.0, -0.2 + 0.04 * k as f64))
                .collect(),
            ordered: false,
            ..Sweep::default()
        };
        let mut published = Vec::new();
        for k in 0..3 {
            published = p
                .update(k as f64 * 0.1, std::slice::from_ref(&sweep))
                .unwrap();
        }
        assert_eq!(published.len(), 1);
        let m = markers(Time::from_seconds(0.2), "map", p.tracks(), &published);
        assert_eq!(m.markers.len(), 4);
        assert_eq!(m.markers[0].action, Marker::DELETEALL);
        assert_eq!(m.markers[3].text, published[0].id.to_string());
        assert!((m.markers[1].scale.x - 2.0 * published[0].radius).abs() < 1e-12);
    }
}
