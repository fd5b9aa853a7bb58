//! The collision monitor's parameters: the one place their defaults and documentation live.

use folla_types::{check_positive, check_range, NodeParameters, ParamError};
use serde::{Deserialize, Serialize};

/// Parameters of the collision monitor (`/collision_monitor`). Flat snake_case names, as in
/// `params/collision_monitor.yaml`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MonitorParams {
    /// LaserScan topics whose points are checked; every one must be fresh (`scan_timeout`) or
    /// the monitor publishes zero.
    pub scan_topics: Vec<String>,
    /// PointCloud2 topics whose points are checked too when they are fresh (fields x, y at
    /// least); a silent cloud is not a fault.
    pub cloud_topics: Vec<String>,
    /// The chair's frame: the footprint is centred on its origin (the axle midpoint C).
    pub base_frame: String,
    /// Radius of the circle enclosing the wheelchair, m (the controller's
    /// `wheelchair_radius`). Range (0, 5].
    pub wheelchair_radius: f64,
    /// The "approach" footprint is the chair's circle enlarged by this, m. 0 by default: the
    /// monitor's footprint must lie inside the controller's keep-out (`r_c_margin`, 0.05 m
    /// beyond the chair for a person where perception puts them) by the lidar's range noise,
    /// or the two layers fight over every person the controller passes at its margin.
    /// Range [0, 1].
    pub footprint_margin: f64,
    /// The "stop" circle is the chair's circle enlarged by this, m: a point inside it ahead
    /// of the chair's motion stops the chair at once (0 by default, as `footprint_margin`:
    /// the chair's own circle). Range [0, footprint_margin].
    pub stop_margin: f64,
    /// The approach model simulates the commanded (v, ω) arc for this long and scales the
    /// command so that no scan point enters the footprint within it, s. The points are taken
    /// as standing still, so every person walking ahead within v · this of the footprint slows
    /// the chair: 1 s reaches 0.6 m at v_max, twice the stop at `a_brake`, without braking
    /// behind everyone the controller follows at a distance it judged safe from their
    /// motion. Range (0, 10].
    pub time_before_collision: f64,
    /// Deceleration the monitor may brake with, m/s² (the controller's `a_brake`): whatever
    /// the approach law asks, the chair is kept able to stop before the nearest point at this
    /// rate. Range (0, 10].
    pub a_brake: f64,
    /// Deceleration the monitor slows the chair with while a stop at `a_brake` is still
    /// possible, m/s² (the controller's `a_max`): what a passenger accepts; harder only when
    /// the point leaves no other choice. Range (0, a_brake].
    pub a_max: f64,
    /// Below this speed a scaled command becomes a stop, m/s (the approach law only tends to
    /// zero). Range [0, 0.5].
    pub stop_speed: f64,
    /// Arc length between two footprint positions of the simulated path, m. Range
    /// [0.001, 0.2].
    pub path_step: f64,
    /// A scan (or cloud) stamped longer ago than this by the node clock is stale; with a
    /// stale scan topic the monitor publishes zero, s. Range (0, 10].
    pub scan_timeout: f64,
    /// The last command is re-checked on every new scan (and republished, lower, when the
    /// scan leaves no stop at `a_brake`) only while it is younger than this, s (the base's own
    /// command timeout stops a chair whose controller fell silent). It is also how recent the
    /// last command sent must be to brake from its speed. Range (0, 10].
    pub cmd_timeout: f64,
    /// Odometry older than this is not used for the current speed (the speed braked from
    /// when no command was sent within `cmd_timeout`), s. Range (0, 10].
    pub odom_timeout: f64,
    /// `geometry_msgs/TwistStamped` instead of `Twist` on both command topics (the
    /// controller's `stamped_cmd_vel`).
    pub stamped_cmd_vel: bool,
    /// Publish every input on `~/inputs` (`folla_msgs/InputRecord`) so that the run can be
    /// replayed through the same core.
    pub record_inputs: bool,
}

impl Default for MonitorParams {
    fn default() -> Self {
        Self {
            scan_topics: vec!["/scan_front".into(), "/scan_rear".into()],
            cloud_topics: Vec::new(),
            base_frame: "base_link".into(),
            wheelchair_radius: 0.45,
            footprint_margin: 0.0,
            stop_margin: 0.0,
            time_before_collision: 1.0,
            a_brake: 0.6,
            a_max: 0.3,
            stop_speed: 0.01,
            path_step: 0.01,
            scan_timeout: 0.3,
            cmd_timeout: 0.5,
            odom_timeout: 0.5,
            stamped_cmd_vel: false,
            record_inputs: false,
        }
    }
}

impl MonitorParams {
    /// Radius of the approach footprint, m.
    pub fn approach_radius(&self) -> f64 {
        self.wheelchair_radius + self.footprint_margin
    }

    /// Radius of the stop circle, m.
    pub fn stop_radius(&self) -> f64 {
        self.wheelchair_radius + self.stop_margin
    }
}

impl NodeParameters for MonitorParams {
    fn validate(&self) -> Result<(), ParamError> {
        if self.scan_topics.is_empty() {
            return Err(ParamError::new(
                "scan_topics",
                "must name at least one LaserScan topic",
            ));
        }
        check_range("wheelchair_radius", self.wheelchair_radius, 1e-6, 5.0)?;
        check_range("footprint_margin", self.footprint_margin, 0.0, 1.0)?;
        check_range("stop_margin", self.stop_margin, 0.0, self.footprint_margin)?;
        check_range(
            "time_before_collision",
            self.time_before_collision,
            1e-6,
            10.0,
        )?;
        check_range("a_brake", self.a_brake, 1e-6, 10.0)?;
        check_range("a_max", self.a_max, 1e-6, self.a_brake)?;
        check_range("stop_speed", self.stop_speed, 0.0, 0.5)?;
        check_range("path_step", self.path_step, 0.001, 0.2)?;
        check_positive("scan_timeout", self.scan_timeout)?;
        check_range("scan_timeout", self.scan_timeout, 0.0, 10.0)?;
        check_positive("cmd_timeout", self.cmd_timeout)?;
        check_range("cmd_timeout", self.cmd_timeout, 0.0, 10.0)?;
        check_positive("odom_timeout", self.odom_timeout)?;
        check_range("odom_timeout", self.odom_timeout, 0.0, 10.0)?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_valid_and_bad_values_are_named() {
        assert_eq!(MonitorParams::default().validate(), Ok(()));
        let p = MonitorParams {
            stop_margin: 0.2,
            ..MonitorParams::default()
        };
        assert_eq!(p.validate().unwrap_err().name, "stop_margin");
        let p = MonitorParams {
            scan_topics: vec![],
            ..MonitorParams::default()
        };
        assert_eq!(p.validate().unwrap_err().name, "scan_topics");
        let p = MonitorParams {
            time_before_collision: f64::NAN,
            ..MonitorParams::default()
        };
        assert_eq!(p.validate().unwrap_err().name, "time_before_collision");
    }

    #[test]
    fn the_params_file_matches_the_struct() {
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../params/collision_monitor.yaml"
        );
        let text = std::fs::read_to_string(path).unwrap();
        let doc: serde_yaml_ng::Value = serde_yaml_ng::from_str(&text).unwrap();
        let section = doc["collision_monitor"]["ros__parameters"].clone();
        let p: MonitorParams = serde_yaml_ng::from_value(section).unwrap();
        assert_eq!(p, MonitorParams::default(), "{path}: not the defaults");
    }

    #[test]
    fn the_brake_is_the_controllers() {
        // Same value as mpc_controller's a_brake (params/mpc_controller.yaml).
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../params/mpc_controller.yaml"
        );
        let doc: serde_yaml_ng::Value =
            serde_yaml_ng::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
        let ros = &doc["mpc_controller"]["ros__parameters"];
        let p = MonitorParams::default();
        assert_eq!(ros["a_brake"].as_f64(), Some(p.a_brake));
        assert_eq!(ros["a_max"].as_f64(), Some(p.a_max));
    }
}
