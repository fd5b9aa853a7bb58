//! The simulator's parameters (`/wheelchair_sim` node): one flat struct, `Default` is the only
//! place a default is written, [`SimParams::validate`] the only place a range is checked.

use folla_types::{check_positive, check_range, NodeParameters, ParamError, WheelchairGeometry};
use serde::{Deserialize, Serialize};

/// Parameters of the simulated driver. Field names are the ROS parameter names
/// (`wheelchair_sim: {ros__parameters: {...}}`). The vehicle and lidar defaults are the figures
/// of docs/thesis.md, "Vehicle and sensors".
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SimParams {
    /// Integration rate of the wheelchair and pedestrian models, Hz (≥ 100). The
    /// default 300 Hz is a multiple of 15 Hz and 50 Hz, so scans and odometry fall on steps.
    pub integration_rate_hz: f64,
    /// Rate of `/odom` and `/tf`, Hz.
    pub odom_rate_hz: f64,
    /// Rate of `/sim/pedestrians` and of the run record's time series, Hz.
    pub ground_truth_rate_hz: f64,
    /// Command watchdog: no `/cmd_vel` for this long → the wheelchair stops, s (0.5).
    pub cmd_timeout_s: f64,
    /// Top speed v_max, m/s; wheel limit ω̄_M = v_max / R (eq. 5.35, 0.6).
    pub v_max: f64,
    /// Drive wheel radius R, m (0.17).
    pub wheel_radius: f64,
    /// Wheel separation d, m (eq. 4.1, 0.56).
    pub wheel_separation: f64,
    /// Radius of the circle enclosing the wheelchair, centred on C, m (0.45).
    pub robot_radius: f64,
    /// Feedback-linearisation offset ε of point P ahead of C, m (section 4.1.2, 0.25).
    pub epsilon: f64,
    /// σ of the heading noise w_θ ~ N(0, σ²) added to θ̇ at every integration step, rad/s
    /// (section 4.1.1; 0 = noise off, deterministic).
    pub heading_noise_sigma: f64,
    /// Scan rate of each TiM561, Hz (datasheet 15).
    pub scan_rate_hz: f64,
    /// Shortest measurable range, m (TiM561: 0.05).
    pub range_min: f64,
    /// Longest range, m (TiM561: 10); no return within it → +inf (REP-117).
    pub range_max: f64,
    /// 1σ Gaussian range noise, m (TiM561 datasheet: 0.02).
    pub range_noise_sigma: f64,
    /// Front lidar mount in base_link: x, m (+0.45).
    pub laser_front_x: f64,
    /// Front lidar mount in base_link: y, m (+0.30).
    pub laser_front_y: f64,
    /// Front lidar mount yaw, rad (+45°).
    pub laser_front_yaw: f64,
    /// Rear lidar mount in base_link: x, m (−0.45).
    pub laser_rear_x: f64,
    /// Rear lidar mount in base_link: y, m (−0.30).
    pub laser_rear_y: f64,
    /// Rear lidar mount yaw, rad (−135°).
    pub laser_rear_yaw: f64,
    /// `/map` resolution, m/cell (0.05).
    pub map_resolution: f64,
    /// Goal reached when the chair's centre C is this close to the goal, m (Nav2's goal
    /// checker's name and default).
    pub xy_goal_tolerance: f64,
    /// Personal-space floor added to r_c = robot_radius + pedestrian radius, m: the run record
    /// counts "intrusion" time while a centre distance is below r_c + this floor
    /// (Hall's intimate distance 0.45 m).
    pub personal_space_floor: f64,
    /// Comfort limit of the chair's linear acceleration for the run record, m/s²: a braking
    /// harder than 1.05 × this is counted in report.json `comfort.emergency_stops`. Set it to
    /// the controller's `a_max` (0.3). Range (0, 10].
    pub comfort_accel_limit: f64,
    /// Social force: relaxation time τ_α of the goal attraction, s (Helbing–Molnár 1995: 0.5).
    pub sf_relaxation_time: f64,
    /// Social force: strength A of pedestrian–pedestrian repulsion, m/s² (Helbing–Molnár: V⁰/σ ≈ 7 at contact; 3.0 here, with collision prediction).
    pub sf_ped_strength: f64,
    /// Social force: range B of pedestrian–pedestrian repulsion, m (Helbing 2000: 0.3).
    pub sf_ped_range: f64,
    /// Social force: strength of wall and polygon repulsion, m/s².
    pub sf_wall_strength: f64,
    /// Social force: range of wall and polygon repulsion, m.
    pub sf_wall_range: f64,
    /// Social force: strength of the repulsion from the wheelchair, m/s² (people react to it).
    pub sf_robot_strength: f64,
    /// Social force: range of the repulsion from the wheelchair, m.
    pub sf_robot_range: f64,
    /// Social force: anisotropy λ ∈ [0, 1], weight of interactions behind a pedestrian
    /// (Helbing 2000 / Moussaïd: 0.35; 1 = isotropic).
    pub sf_anisotropy: f64,
    /// Social force: body compression stiffness k/m on overlap, 1/s² (Helbing 2000:
    /// k = 1.2e5 kg/s² for m = 80 kg → 1500).
    pub sf_body_stiffness: f64,
    /// Social force: sideways share of a repulsion from someone ahead, pushing to the right of
    /// the walking direction (0 = pure Helbing–Molnár). Deviation from the thesis and from
    /// Helbing–Molnár: without it two people walking exactly head-on only brake, because the
    /// exponential repulsion is collinear with their motion; people keep right instead.
    pub sf_sidestep: f64,
    /// Social force: anticipation horizon, s — repulsion from people and the wheelchair acts at
    /// their predicted closest approach within this time (0 = current positions only).
    pub sf_anticipation_s: f64,
    /// Social force: speed cap, m/s (Helbing: 1.3 × the 1.0–1.34 m/s desired speed).
    pub sf_max_speed: f64,
    /// Social force: desired speed of a pedestrian given a goal and zero velocity, m/s.
    pub sf_default_speed: f64,
    /// Social force: a pedestrian this close to its goal stops there, m.
    pub sf_goal_tolerance: f64,
    /// Social force: interactions farther than this are ignored, m.
    pub sf_interaction_cutoff: f64,
    /// Subscribe `/cmd_vel` as `geometry_msgs/TwistStamped` instead of `Twist` (set it like the
    /// controller's `stamped_cmd_vel`).
    pub stamped_cmd_vel: bool,
}

impl Default for SimParams {
    fn default() -> Self {
        let g = WheelchairGeometry::default();
        Self {
            integration_rate_hz: 300.0,
            odom_rate_hz: 50.0,
            ground_truth_rate_hz: 10.0,
            cmd_timeout_s: 0.5,
            v_max: 0.6,
            wheel_radius: g.wheel_radius,
            wheel_separation: g.wheel_separation,
            robot_radius: g.radius,
            epsilon: 0.25,
            heading_noise_sigma: 0.0,
            scan_rate_hz: 15.0,
            range_min: 0.05,
            range_max: 10.0,
            range_noise_sigma: 0.02,
            laser_front_x: 0.45,
            laser_front_y: 0.30,
            laser_front_yaw: 45f64.to_radians(),
            laser_rear_x: -0.45,
            laser_rear_y: -0.30,
            laser_rear_yaw: (-135f64).to_radians(),
            map_resolution: 0.05,
            xy_goal_tolerance: 0.25,
            personal_space_floor: 0.45,
            comfort_accel_limit: 0.3,
            sf_relaxation_time: 0.5,
            sf_ped_strength: 3.0,
            sf_ped_range: 0.3,
            sf_wall_strength: 5.0,
            sf_wall_range: 0.2,
            sf_robot_strength: 4.0,
            sf_robot_range: 0.5,
            sf_anisotropy: 0.35,
            sf_body_stiffness: 1500.0,
            sf_sidestep: 0.3,
            sf_anticipation_s: 1.0,
            sf_max_speed: 1.3,
            sf_default_speed: 1.0,
            sf_goal_tolerance: 0.3,
            sf_interaction_cutoff: 4.0,
            stamped_cmd_vel: false,
        }
    }
}

impl SimParams {
    /// The wheelchair geometry these parameters describe.
    pub fn geometry(&self) -> WheelchairGeometry {
        WheelchairGeometry {
            wheel_radius: self.wheel_radius,
            wheel_separation: self.wheel_separation,
            radius: self.robot_radius,
        }
    }

    /// Wheel speed limit ω̄_M = v_max / R, rad/s (eq. 5.35).
    pub fn wheel_speed_limit(&self) -> f64 {
        self.v_max / self.wheel_radius
    }

    /// Integration step, s.
    pub fn dt(&self) -> f64 {
        1.0 / self.integration_rate_hz
    }

    /// These parameters with a scenario's `parameters: {wheelchair_sim: {...}}` overrides
    /// applied (unknown names and wrong types refused, the result validated).
    pub fn with_overrides(
        &self,
        overrides: &std::collections::BTreeMap<String, serde_yaml_ng::Value>,
    ) -> Result<Self, ParamError> {
        let mut value = serde_yaml_ng::to_value(self)
            .map_err(|e| ParamError::new("wheelchair_sim", e.to_string()))?;
        if let serde_yaml_ng::Value::Mapping(map) = &mut value {
            for (k, v) in overrides {
                map.insert(serde_yaml_ng::Value::String(k.clone()), v.clone());
            }
        }
        let merged: Self = serde_yaml_ng::from_value(value).map_err(|e| {
            let name = overrides.keys().cloned().collect::<Vec<_>>().join(", ");
            ParamError::new(name, e.to_string())
        })?;
        merged.validate()?;
        Ok(merged)
    }
}

impl NodeParameters for SimParams {
    fn validate(&self) -> Result<(), ParamError> {
        check_range(
            "integration_rate_hz",
            self.integration_rate_hz,
            100.0,
            10_000.0,
        )?;
        check_range(
            "odom_rate_hz",
            self.odom_rate_hz,
            1.0,
            self.integration_rate_hz,
        )?;
        check_range(
            "ground_truth_rate_hz",
            self.ground_truth_rate_hz,
            0.1,
            self.integration_rate_hz,
        )?;
        check_positive("cmd_timeout_s", self.cmd_timeout_s)?;
        check_positive("v_max", self.v_max)?;
        check_positive("wheel_radius", self.wheel_radius)?;
        check_positive("wheel_separation", self.wheel_separation)?;
        check_positive("robot_radius", self.robot_radius)?;
        check_range("epsilon", self.epsilon, 0.0, 5.0)?;
        check_range("heading_noise_sigma", self.heading_noise_sigma, 0.0, 10.0)?;
        check_range(
            "scan_rate_hz",
            self.scan_rate_hz,
            0.1,
            self.integration_rate_hz,
        )?;
        check_positive("range_min", self.range_min)?;
        if !(self.range_max.is_finite() && self.range_max > self.range_min) {
            return Err(ParamError::new(
                "range_max",
                format!(
                    "must be finite and > range_min = {} (got {})",
                    self.range_min, self.range_max
                ),
            ));
        }
        check_range("range_noise_sigma", self.range_noise_sigma, 0.0, 1.0)?;
        for (name, v) in [
            ("laser_front_x", self.laser_front_x),
            ("laser_front_y", self.laser_front_y),
            ("laser_front_yaw", self.laser_front_yaw),
            ("laser_rear_x", self.laser_rear_x),
            ("laser_rear_y", self.laser_rear_y),
            ("laser_rear_yaw", self.laser_rear_yaw),
        ] {
            check_range(name, v, -10.0, 10.0)?;
        }
        check_range("map_resolution", self.map_resolution, 0.005, 1.0)?;
        check_positive("xy_goal_tolerance", self.xy_goal_tolerance)?;
        check_range("personal_space_floor", self.personal_space_floor, 0.0, 10.0)?;
        check_positive("comfort_accel_limit", self.comfort_accel_limit)?;
        check_range("comfort_accel_limit", self.comfort_accel_limit, 0.0, 10.0)?;
        check_positive("sf_relaxation_time", self.sf_relaxation_time)?;
        check_range("sf_ped_strength", self.sf_ped_strength, 0.0, 1e4)?;
        check_positive("sf_ped_range", self.sf_ped_range)?;
        check_range("sf_wall_strength", self.sf_wall_strength, 0.0, 1e4)?;
        check_positive("sf_wall_range", self.sf_wall_range)?;
        check_range("sf_robot_strength", self.sf_robot_strength, 0.0, 1e4)?;
        check_positive("sf_robot_range", self.sf_robot_range)?;
        check_range("sf_anisotropy", self.sf_anisotropy, 0.0, 1.0)?;
        check_range("sf_body_stiffness", self.sf_body_stiffness, 0.0, 1e6)?;
        check_range("sf_sidestep", self.sf_sidestep, 0.0, 2.0)?;
        check_range("sf_anticipation_s", self.sf_anticipation_s, 0.0, 10.0)?;
        check_positive("sf_max_speed", self.sf_max_speed)?;
        check_range(
            "sf_default_speed",
            self.sf_default_speed,
            0.0,
            self.sf_max_speed,
        )?;
        check_positive("sf_goal_tolerance", self.sf_goal_tolerance)?;
        check_positive("sf_interaction_cutoff", self.sf_interaction_cutoff)?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_valid_and_match_the_thesis_figures() {
        let p = SimParams::default();
        p.validate().unwrap();
        assert!((p.wheel_speed_limit() - 0.6 / 0.17).abs() < 1e-12);
        assert!(p.integration_rate_hz >= 100.0);
    }

    #[test]
    fn validate_names_the_bad_parameter() {
        let p = SimParams {
            integration_rate_hz: 50.0,
            ..SimParams::default()
        };
        assert_eq!(p.validate().unwrap_err().name, "integration_rate_hz");
        let p = SimParams {
            range_max: 0.01,
            ..SimParams::default()
        };
        assert_eq!(p.validate().unwrap_err().name, "range_max");
    }

    #[test]
    fn scenario_overrides_apply_and_are_checked() {
        let mut o = std::collections::BTreeMap::new();
        o.insert(
            "heading_noise_sigma".to_string(),
            serde_yaml_ng::Value::from(0.05),
        );
        let p = SimParams::default().with_overrides(&o).unwrap();
        assert_eq!(p.heading_noise_sigma, 0.05);
        o.insert("no_such_param".to_string(), serde_yaml_ng::Value::from(1));
        assert!(SimParams::default().with_overrides(&o).is_err());
        let mut bad = std::collections::BTreeMap::new();
        bad.insert("v_max".to_string(), serde_yaml_ng::Value::from(-1.0));
        assert_eq!(
            SimParams::default().with_overrides(&bad).unwrap_err().name,
            "v_max"
        );
    }

    #[test]
    fn yaml_refuses_unknown_keys_and_fills_defaults() {
        let p: SimParams = serde_yaml_ng::from_str("v_max: 0.5\n").unwrap();
        assert_eq!(p.v_max, 0.5);
        assert_eq!(p.range_max, 10.0);
        assert!(serde_yaml_ng::from_str::<SimParams>("vmax: 0.5\n").is_err());
    }
}
