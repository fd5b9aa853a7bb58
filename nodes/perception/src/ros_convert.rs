//! The perception node's own message conversions: a `LaserScan` as the library's
//! [`RawScan`], the kinds of point cloud faults, and `~/markers`. Messages other nodes share
//! (`/obstacles`, `/map`, `/tf`) convert in [`folla_ros::convert`].

use crate::{RawScan, Track};
use folla_msgs::geometry_msgs::{Point, Pose, Vector3};
use folla_msgs::point_cloud::PointCloudError;
use folla_msgs::sensor_msgs::LaserScan;
use folla_msgs::std_msgs::{ColorRGBA, Header};
use folla_msgs::visualization_msgs::{Marker, MarkerArray};
use folla_msgs::Time;
use folla_types::Obstacle;

/// The library's view of a LaserScan (borrowed: the ranges are not copied).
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

fn color(r: f32, g: f32, b: f32, a: f32) -> ColorRGBA {
    ColorRGBA { r, g, b, a }
}

/// `~/markers`: a DELETEALL, then per live track a flat cylinder (the virtual box), a
/// velocity arrow and its id; tracks not in `published` (tentative, coasting) in grey.
pub fn markers(stamp: Time, frame: &str, tracks: &[Track], published: &[Obstacle]) -> MarkerArray {
    let header = Header::new(stamp, frame);
    let mut out = Vec::with_capacity(1 + 3 * tracks.len());
    out.push(Marker::delete_all(header.clone(), "perception"));
    for (k, t) in tracks.iter().enumerate() {
        let shown = t.id.is_some_and(|id| published.iter().any(|o| o.id == id));
        let c = if shown {
            color(0.9, 0.2, 0.1, 0.6)
        } else {
            color(0.6, 0.6, 0.6, 0.3)
        };
        out.extend(track_markers(&header, 3 * k as i32, t, c));
    }
    MarkerArray { markers: out }
}

/// The three markers of one track, ids `base`, `base + 1`, `base + 2`.
fn track_markers(header: &Header, base: i32, t: &Track, c: ColorRGBA) -> [Marker; 3] {
    let p = t.position();
    let v = t.velocity();
    let at = |z: f64| Pose {
        position: Point::new(p.x, p.y, z),
        ..Pose::default()
    };
    [
        Marker {
            header: header.clone(),
            ns: "virtual_box".into(),
            id: base,
            type_: Marker::CYLINDER,
            action: Marker::ADD,
            pose: at(0.05),
            scale: Vector3::new(2.0 * t.radius, 2.0 * t.radius, 0.1),
            color: c,
            ..Marker::default()
        },
        Marker {
            header: header.clone(),
            ns: "velocity".into(),
            id: base + 1,
            type_: Marker::ARROW,
            action: Marker::ADD,
            points: vec![
                Point::new(p.x, p.y, 0.1),
                Point::new(p.x + v.x, p.y + v.y, 0.1),
            ],
            scale: Vector3::new(0.05, 0.1, 0.1),
            color: c,
            ..Marker::default()
        },
        Marker {
            header: header.clone(),
            ns: "id".into(),
            id: base + 2,
            type_: Marker::TEXT_VIEW_FACING,
            action: Marker::ADD,
            pose: at(0.6),
            scale: Vector3::new(0.0, 0.0, 0.3),
            color: color(1.0, 1.0, 1.0, 0.9),
            text: t.id.map_or_else(|| "?".to_string(), |id| id.to_string()),
            ..Marker::default()
        },
    ]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Perception, PerceptionParams, Sweep};
    use folla_types::Vec2;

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
    fn a_scan_is_viewed_with_its_fields_widened() {
        let msg = LaserScan {
            angle_min: -1.5,
            angle_max: 1.5,
            angle_increment: 0.25,
            range_min: 0.05,
            range_max: 10.0,
            ranges: vec![1.0; 13],
            ..LaserScan::default()
        };
        let r = raw_scan(&msg);
        assert_eq!(
            (r.angle_min, r.angle_max, r.angle_increment),
            (-1.5, 1.5, 0.25)
        );
        assert_eq!((r.range_min, r.range_max), (f64::from(0.05f32), 10.0));
        assert_eq!(r.ranges.len(), 13);
    }

    #[test]
    fn markers_carry_the_tracks() {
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
        assert_eq!(m.markers[1].ns, "virtual_box");
        assert_eq!(m.markers[1].color.r, 0.9, "a published track is coloured");
        assert_eq!(m.markers[3].text, published[0].id.to_string());
        assert!((m.markers[1].scale.x - 2.0 * published[0].radius).abs() < 1e-12);
        // Not published: grey.
        let grey = markers(Time::from_seconds(0.2), "map", p.tracks(), &[]);
        assert_eq!(grey.markers[1].color.r, 0.6);
    }
}
