//! The monitor's own conversions: a `LaserScan` as points in the chair's frame, `~/state`
//! (the "collision_monitor" status, its keys in [`state_keys`]) and `~/markers`.

use crate::approach::{Decision, Model};
use crate::{MonitorCounts, MonitorParams, ScanError};
use folla_msgs::diagnostic_msgs::{DiagnosticArray, DiagnosticStatus, KeyValue};
use folla_msgs::geometry_msgs::{Point, Vector3};
use folla_msgs::sensor_msgs::LaserScan;
use folla_msgs::std_msgs::{ColorRGBA, Header};
use folla_msgs::visualization_msgs::{Marker, MarkerArray};
use folla_msgs::Time;
use folla_types::{Pose2, Vec2};

/// Keys of the `~/state` status; readers (folla_run, the tests) use these names.
#[allow(missing_docs)]
pub mod state_keys {
    pub const MODEL: &str = "model";
    pub const SCALE: &str = "scale";
    pub const LIMIT_X: &str = "limit_x";
    pub const LIMIT_Y: &str = "limit_y";
    pub const FREE_DISTANCE: &str = "free_distance";
    pub const CMD_V: &str = "cmd_v";
    pub const CMD_OMEGA: &str = "cmd_omega";
    pub const COMMANDS: &str = "commands";
    pub const LIMITED: &str = "limited";
    pub const ACTIVATIONS: &str = "activations";
    pub const STOPS: &str = "stops";
    pub const STALE: &str = "stale";
}

/// The returns of a scan as points in the frame of `sensor` (the sensor's pose in the
/// chair's frame). A reading within `[range_min, range_max]` is a point; −∞ (REP 117: an
/// object too close to the sensor to range, e.g. a person pressed against its window) is a
/// point at `range_min` along its beam, since what covers a lidar is what the chair would hit
/// first; +∞, NaN and readings outside the limits are no return.
pub fn scan_points(scan: &LaserScan, sensor: &Pose2) -> Result<Vec<Vec2>, ScanError> {
    let (a0, inc) = (f64::from(scan.angle_min), f64::from(scan.angle_increment));
    if !(a0.is_finite() && inc.is_finite() && inc != 0.0) {
        return Err(ScanError::Angles);
    }
    let (lo, hi) = (f64::from(scan.range_min), f64::from(scan.range_max));
    if !(lo.is_finite() && hi.is_finite() && lo <= hi) {
        return Err(ScanError::Limits);
    }
    Ok(scan
        .ranges
        .iter()
        .enumerate()
        .filter_map(|(i, &r)| {
            let r = f64::from(r);
            let r = if r == f64::NEG_INFINITY { lo } else { r };
            (r.is_finite() && r >= lo && r <= hi).then(|| {
                let a = a0 + i as f64 * inc;
                sensor.transform_point(Vec2::new(r * a.cos(), r * a.sin()))
            })
        })
        .collect())
}

/// At least this share of a scan's readings −∞ makes its lidar covered.
pub const COVERED_SHARE: f64 = 0.5;

/// Whether the lidar is covered: at least [`COVERED_SHARE`] of its readings are −∞ (REP 117:
/// too close to range), as when a person leans on it or stands over it.
pub fn is_covered(scan: &LaserScan) -> bool {
    let n = scan.ranges.len();
    let close = scan
        .ranges
        .iter()
        .filter(|&&r| r == f32::NEG_INFINITY)
        .count();
    n > 0 && close as f64 >= COVERED_SHARE * n as f64
}

/// The log line when the monitor starts changing commands.
pub fn describe(d: &Decision) -> String {
    match d.limit {
        Some(l) => format!(
            "{}: scale {:.3}, point ({:.2}, {:.2}) m in the chair's frame, free distance {:.3} m",
            d.model.name(),
            d.scale,
            l.point.x,
            l.point.y,
            l.free_distance
        ),
        None => format!("{}: zero", d.model.name()),
    }
}

/// `~/state`: one DiagnosticStatus "collision_monitor". OK while passing, WARN while scaling,
/// ERROR on a stop or stale scans.
pub fn state(stamp: Time, d: &Decision, counts: &MonitorCounts) -> DiagnosticArray {
    use state_keys as k;
    let level = match d.model {
        Model::Pass => DiagnosticStatus::OK,
        Model::Approach => DiagnosticStatus::WARN,
        Model::Stop | Model::Stale => DiagnosticStatus::ERROR,
    };
    let (x, y, free) = d.limit.map_or_else(
        || ("none".to_string(), "none".to_string(), "none".to_string()),
        |l| {
            (
                format!("{:.4}", l.point.x),
                format!("{:.4}", l.point.y),
                format!("{:.4}", l.free_distance),
            )
        },
    );
    let values = vec![
        KeyValue::new(k::MODEL, d.model.name()),
        KeyValue::new(k::SCALE, format!("{:.6}", d.scale)),
        KeyValue::new(k::LIMIT_X, x),
        KeyValue::new(k::LIMIT_Y, y),
        KeyValue::new(k::FREE_DISTANCE, free),
        KeyValue::new(k::CMD_V, format!("{:.6}", d.cmd.v)),
        KeyValue::new(k::CMD_OMEGA, format!("{:.6}", d.cmd.omega)),
        KeyValue::new(k::COMMANDS, counts.commands.to_string()),
        KeyValue::new(k::LIMITED, counts.limited.to_string()),
        KeyValue::new(k::ACTIVATIONS, counts.activations.to_string()),
        KeyValue::new(k::STOPS, counts.stops.to_string()),
        KeyValue::new(k::STALE, counts.stale.to_string()),
    ];
    DiagnosticArray {
        header: Header::new(stamp, ""),
        status: vec![DiagnosticStatus {
            level,
            name: "collision_monitor".into(),
            message: describe(d),
            hardware_id: "collision_monitor".into(),
            values,
        }],
    }
}

/// The counts of a `~/state` message (what the runner reads over DDS), `None` when it is not
/// the monitor's status or a count is missing.
pub fn counts_of(d: &DiagnosticArray) -> Option<MonitorCounts> {
    use state_keys as k;
    let status = d.status.iter().find(|s| s.name == "collision_monitor")?;
    let get = |key: &str| -> Option<u64> {
        status
            .values
            .iter()
            .find(|v| v.key == key)
            .and_then(|v| v.value.parse().ok())
    };
    Some(MonitorCounts {
        commands: get(k::COMMANDS)?,
        limited: get(k::LIMITED)?,
        activations: get(k::ACTIVATIONS)?,
        stops: get(k::STOPS)?,
        stale: get(k::STALE)?,
    })
}

fn color(r: f32, g: f32, b: f32, a: f32) -> ColorRGBA {
    ColorRGBA { r, g, b, a }
}

/// Points on a drawn circle.
const CIRCLE_POINTS: usize = 48;

fn circle(header: &Header, ns: &str, radius: f64, col: ColorRGBA) -> Marker {
    let mut m = Marker::added(header.clone(), ns, 0, Marker::LINE_STRIP);
    m.scale.x = 0.02;
    m.color = col;
    m.points = (0..=CIRCLE_POINTS)
        .map(|i| {
            let a = i as f64 * std::f64::consts::TAU / CIRCLE_POINTS as f64;
            Point {
                x: radius * a.cos(),
                y: radius * a.sin(),
                z: 0.0,
            }
        })
        .collect();
    m
}

/// `~/markers` in the chair's frame: a DELETEALL, then (namespaces) `footprint` (the approach
/// footprint, green while passing, orange while scaling, red on a stop), `stop` (the stop
/// circle) and `limit` (a sphere on the limiting point).
pub fn markers(stamp: Time, p: &MonitorParams, d: &Decision) -> MarkerArray {
    let header = Header::new(stamp, p.base_frame.as_str());
    let footprint_color = match d.model {
        Model::Pass => color(0.1, 0.8, 0.1, 0.8),
        Model::Approach => color(1.0, 0.6, 0.0, 0.9),
        Model::Stop | Model::Stale => color(1.0, 0.1, 0.1, 1.0),
    };
    let mut out = vec![
        Marker::delete_all(header.clone(), ""),
        circle(&header, "footprint", p.approach_radius(), footprint_color),
        circle(&header, "stop", p.stop_radius(), color(1.0, 0.1, 0.1, 0.6)),
    ];
    if let Some(l) = d.limit {
        let mut m = Marker::added(header.clone(), "limit", 0, Marker::SPHERE);
        m.pose.position = Point {
            x: l.point.x,
            y: l.point.y,
            z: 0.0,
        };
        m.scale = Vector3 {
            x: 0.1,
            y: 0.1,
            z: 0.1,
        };
        m.color = color(1.0, 0.0, 1.0, 1.0);
        out.push(m);
    }
    MarkerArray { markers: out }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_counts_read_back_from_the_state() {
        let counts = MonitorCounts {
            commands: 7,
            limited: 3,
            activations: 2,
            stops: 1,
            stale: 0,
        };
        let d = Decision::stale();
        assert_eq!(
            counts_of(&state(Time::default(), &d, &counts)),
            Some(counts)
        );
        assert_eq!(counts_of(&DiagnosticArray::default()), None);
    }

    #[test]
    fn a_scan_becomes_points_in_the_chairs_frame() {
        let scan = LaserScan {
            angle_min: 0.0,
            angle_max: std::f32::consts::FRAC_PI_2,
            angle_increment: std::f32::consts::FRAC_PI_2,
            range_min: 0.05,
            range_max: 10.0,
            ranges: vec![1.0, 2.0, f32::NAN, 20.0],
            ..LaserScan::default()
        };
        // A sensor 0.3 m ahead of C, facing backwards.
        let sensor = Pose2::new(0.3, 0.0, std::f64::consts::PI);
        let pts = scan_points(&scan, &sensor).unwrap();
        assert_eq!(pts.len(), 2);
        assert!((pts[0] - Vec2::new(-0.7, 0.0)).norm() < 1e-6);
        assert!((pts[1] - Vec2::new(0.3, -2.0)).norm() < 1e-6);
        // Too close to range (−∞): at range_min; beyond range (+∞): nothing.
        let covered = LaserScan {
            ranges: vec![f32::NEG_INFINITY, f32::INFINITY],
            ..scan.clone()
        };
        let pts = scan_points(&covered, &sensor).unwrap();
        assert_eq!(pts.len(), 1);
        assert!((pts[0] - Vec2::new(0.25, 0.0)).norm() < 1e-6, "{pts:?}");
        // Half of it −∞: covered; less: not.
        assert!(is_covered(&covered));
        let partly = LaserScan {
            ranges: vec![f32::NEG_INFINITY, 1.0, 1.0],
            ..scan.clone()
        };
        assert!(!is_covered(&partly));
        let bad = LaserScan {
            angle_increment: f32::NAN,
            ..scan
        };
        assert!(scan_points(&bad, &Pose2::default()).is_err());
    }
}
