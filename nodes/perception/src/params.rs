//! The perception node's parameters: the one place their defaults and documentation live.

use folla_types::{check_positive, check_range, NodeParameters, ParamError};
use serde::{Deserialize, Serialize};

/// Parameters of the perception node (`/perception`). Flat snake_case names, as in
/// `params/perception.yaml`. Defaults follow docs/thesis.md (TiM561 lidars, 0.30 m body radius).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PerceptionParams {
    /// LaserScan topics to subscribe (each moved into `global_frame` through tf at its stamp).
    pub scan_topics: Vec<String>,
    /// PointCloud2 topics to subscribe (fields x, y at least).
    pub cloud_topics: Vec<String>,
    /// Frame the obstacles are published in (`map`, where planning and control work).
    pub global_frame: String,
    /// A scan or cloud older than this by the node clock is stale and dropped, s (a TiM561
    /// scans every 0.067 s; this leaves room for transport and a loaded machine). Range
    /// (0, 60].
    pub max_input_age: f64,
    /// A scan or cloud stamped ahead of the node clock by more than this is dropped, s (a
    /// sensor clock gone wrong; used, it would hold back every later scan). Range [0, 10].
    pub max_input_lead: f64,
    /// A cycle runs at each scan of the first of `scan_topics` (15 Hz for a TiM561); when that
    /// topic has sent nothing for this long (by the stamps), at every scan or cloud instead,
    /// s (the front lidar's driver died: the rear lidar still sees people). Range (0, 10].
    pub primary_scan_timeout: f64,

    /// Body radius of a pedestrian, m: the virtual box is never smaller (thesis 4.2.2,
    /// 0.30). Range (0, 2].
    pub body_radius: f64,
    /// When a one-sided view is pushed onto the body (see [`crate::virtual_box()`]), how far a
    /// point may stick out of the box, m (lidar noise: ≈ 1σ). 0 keeps every point inside.
    /// Range [0, 0.5].
    pub box_point_tolerance: f64,
    /// Largest virtual box kept as an obstacle, m; bigger clusters (furniture, an unmapped
    /// wall corner) are dropped. Range [body_radius, 20].
    pub max_obstacle_radius: f64,

    /// Points within this distance of an occupied cell of `/map` are static structure, m
    /// (measured between cell centres, so ± half a cell). Range [0, 5].
    pub static_margin: f64,
    /// Map value from which a cell counts as occupied (0..=100, nav_msgs/OccupancyGrid).
    /// Unknown cells (−1) are never occupied. Range [1, 100].
    pub occupied_threshold: i32,
    /// In beam order, a point closer than this to the previous kept one is dropped (close
    /// range beams are ~1 cm apart: they add cost, not information); the last point of a run
    /// is always kept. 0 keeps every point. m, range [0, 0.2].
    pub decimation_distance: f64,
    /// Without a map, remove long straight runs of ordered scan points (walls).
    pub straight_segment_filter: bool,
    /// Run that filter with a map too (walls the map does not know: moved furniture, doors).
    /// Off by default: with the map it mostly nibbles at people (costs accuracy and time).
    pub straight_segment_filter_with_map: bool,
    /// Consecutive scan points farther apart than this start a new run, m. Range (0, 5].
    pub segment_break_distance: f64,
    /// Split-and-merge tolerance: a run is split where a point is farther than this from the
    /// chord, m. Range (0, 1].
    pub segment_split_tolerance: f64,
    /// A straight piece at least this long is a wall, m. Must exceed the straight pieces of a
    /// person's arc (≈ 0.39 m for a 0.30 m body at 0.07 m tolerance). Range (0, 100].
    pub wall_min_length: f64,
    /// A straight piece needs at least this many points to be a wall. Range [2, 10000].
    pub wall_min_points: usize,

    /// DBSCAN neighbourhood radius ε, m. Range (0, 5].
    pub cluster_distance: f64,
    /// DBSCAN minimum points (the point itself included) for a core point. Range [1, 1000].
    pub cluster_min_points: usize,

    /// Spectral density q of the white acceleration driving the constant-velocity Kalman
    /// filter, m²/s³. Range (0, 100].
    pub process_noise: f64,
    /// Standard deviation of a virtual-box centre measurement, m. Range (0, 5].
    pub measurement_noise: f64,
    /// Standard deviation of a new track's velocity, m/s (its initial velocity is 0). Range
    /// (0, 10].
    pub initial_velocity_std: f64,
    /// Association gate on the squared Mahalanobis distance of the innovation (χ², 2 degrees
    /// of freedom; 9.21 = 99 %). Range (0, 1000].
    pub gate_chi2: f64,
    /// Association gate on the Euclidean innovation, m (whatever the covariance). Range
    /// (0, 10].
    pub gate_distance: f64,
    /// Birth: a track is confirmed after `birth_hits` (M) detections ... Range [1, 32].
    pub birth_hits: u32,
    /// ... within its last `birth_window` (N) cycles; a tentative track that cannot make it
    /// is dropped. Range [birth_hits, 32].
    pub birth_window: u32,
    /// A track not updated for this long dies, s (it coasts on its prediction until then).
    /// Range (0, 60].
    pub track_timeout: f64,
    /// A confirmed track is published while its last update is at most this old, s (the
    /// prediction keeps an occluded pedestrian visible to the planner for a while).
    /// Range [0, track_timeout].
    pub publish_coast_time: f64,
    /// Beyond the thesis: a confirmed track coasting unseen, but hidden (no lidar saw through
    /// its predicted place: someone or something in front of it, or no return on its bearing),
    /// is published and kept alive while its last update is at most this old, s. A person
    /// walking behind another stays visible to the controller; one whose place the lidars see
    /// through is dropped after `publish_coast_time`. Range [publish_coast_time, 60].
    pub occluded_coast_time: f64,
    /// A track gets that credit only once it has been seen (first to last detection) for at
    /// least this long, s: a short-lived track is more likely clutter, or a duplicate of one
    /// person, than a person. Range [0, 60].
    pub occlusion_min_seen_time: f64,
    /// Beyond the thesis: a coasting track's published radius grows by this much per second
    /// since its last update, m/s: an unseen person's predicted place grows less certain (a
    /// velocity error of a few cm/s drifts it by centimetres), and the controller keeps r_c
    /// from the radius. 0 publishes the virtual box as last seen. Range [0, 1].
    pub coast_radius_growth: f64,
    /// Gain of the low-pass filter on a track's radius (1 = last measurement). Range (0, 1].
    pub radius_filter_gain: f64,
    /// A cluster whose enclosing circle holds two or more confirmed tracks' predictions and is
    /// larger than this factor × `body_radius` is split between them (pedestrians passing
    /// close). Range [1, 10].
    pub merged_cluster_factor: f64,
    /// Publish every input on `~/inputs` (`folla_msgs/InputRecord`) so that the run can be
    /// replayed through the same core (`launch_scripts/replay`).
    pub record_inputs: bool,
}

impl Default for PerceptionParams {
    fn default() -> Self {
        Self {
            scan_topics: vec!["/scan_front".into(), "/scan_rear".into()],
            cloud_topics: Vec::new(),
            global_frame: "map".into(),
            max_input_age: 1.0,
            max_input_lead: 0.5,
            primary_scan_timeout: 0.2,
            body_radius: 0.30,
            box_point_tolerance: 0.02,
            max_obstacle_radius: 1.2,
            static_margin: 0.15,
            occupied_threshold: 50,
            decimation_distance: 0.03,
            straight_segment_filter: true,
            straight_segment_filter_with_map: false,
            segment_break_distance: 0.25,
            segment_split_tolerance: 0.07,
            wall_min_length: 0.5,
            wall_min_points: 6,
            cluster_distance: 0.15,
            cluster_min_points: 3,
            process_noise: 0.2,
            measurement_noise: 0.08,
            initial_velocity_std: 1.0,
            gate_chi2: 9.21,
            gate_distance: 1.0,
            birth_hits: 3,
            birth_window: 5,
            track_timeout: 2.0,
            publish_coast_time: 1.0,
            occluded_coast_time: 2.0,
            occlusion_min_seen_time: 1.0,
            coast_radius_growth: 0.05,
            radius_filter_gain: 0.3,
            merged_cluster_factor: 1.3,
            record_inputs: false,
        }
    }
}

impl NodeParameters for PerceptionParams {
    fn validate(&self) -> Result<(), ParamError> {
        if self.scan_topics.is_empty() && self.cloud_topics.is_empty() {
            return Err(ParamError::new(
                "scan_topics",
                "no input: scan_topics and cloud_topics are both empty",
            ));
        }
        for (name, list) in [
            ("scan_topics", &self.scan_topics),
            ("cloud_topics", &self.cloud_topics),
        ] {
            if list.iter().any(|t| t.trim().is_empty()) {
                return Err(ParamError::new(name, "contains an empty topic name"));
            }
        }
        if self.global_frame.trim().is_empty() {
            return Err(ParamError::new("global_frame", "must not be empty"));
        }
        check_range("max_input_age", self.max_input_age, f64::MIN_POSITIVE, 60.0)?;
        check_range("max_input_lead", self.max_input_lead, 0.0, 10.0)?;
        check_range(
            "primary_scan_timeout",
            self.primary_scan_timeout,
            f64::MIN_POSITIVE,
            10.0,
        )?;
        check_range("body_radius", self.body_radius, f64::MIN_POSITIVE, 2.0)?;
        check_range("box_point_tolerance", self.box_point_tolerance, 0.0, 0.5)?;
        check_range(
            "max_obstacle_radius",
            self.max_obstacle_radius,
            self.body_radius,
            20.0,
        )?;
        check_range("static_margin", self.static_margin, 0.0, 5.0)?;
        if !(1..=100).contains(&self.occupied_threshold) {
            return Err(ParamError::new(
                "occupied_threshold",
                format!("must be within [1, 100] (got {})", self.occupied_threshold),
            ));
        }
        check_range("decimation_distance", self.decimation_distance, 0.0, 0.2)?;
        check_range(
            "segment_break_distance",
            self.segment_break_distance,
            f64::MIN_POSITIVE,
            5.0,
        )?;
        check_range(
            "segment_split_tolerance",
            self.segment_split_tolerance,
            f64::MIN_POSITIVE,
            1.0,
        )?;
        check_range(
            "wall_min_length",
            self.wall_min_length,
            f64::MIN_POSITIVE,
            100.0,
        )?;
        check_count("wall_min_points", self.wall_min_points, 2, 10_000)?;
        check_range(
            "cluster_distance",
            self.cluster_distance,
            f64::MIN_POSITIVE,
            5.0,
        )?;
        check_count("cluster_min_points", self.cluster_min_points, 1, 1000)?;
        check_range(
            "process_noise",
            self.process_noise,
            f64::MIN_POSITIVE,
            100.0,
        )?;
        check_range(
            "measurement_noise",
            self.measurement_noise,
            f64::MIN_POSITIVE,
            5.0,
        )?;
        check_range(
            "initial_velocity_std",
            self.initial_velocity_std,
            f64::MIN_POSITIVE,
            10.0,
        )?;
        check_range("gate_chi2", self.gate_chi2, f64::MIN_POSITIVE, 1000.0)?;
        check_range("gate_distance", self.gate_distance, f64::MIN_POSITIVE, 10.0)?;
        check_count("birth_hits", self.birth_hits as usize, 1, 32)?;
        check_count(
            "birth_window",
            self.birth_window as usize,
            self.birth_hits as usize,
            32,
        )?;
        check_positive("track_timeout", self.track_timeout)?;
        check_range("track_timeout", self.track_timeout, 0.0, 60.0)?;
        check_range(
            "publish_coast_time",
            self.publish_coast_time,
            0.0,
            self.track_timeout,
        )?;
        check_range(
            "occluded_coast_time",
            self.occluded_coast_time,
            self.publish_coast_time,
            60.0,
        )?;
        check_range(
            "occlusion_min_seen_time",
            self.occlusion_min_seen_time,
            0.0,
            60.0,
        )?;
        check_range("coast_radius_growth", self.coast_radius_growth, 0.0, 1.0)?;
        check_range(
            "radius_filter_gain",
            self.radius_filter_gain,
            f64::MIN_POSITIVE,
            1.0,
        )?;
        check_range(
            "merged_cluster_factor",
            self.merged_cluster_factor,
            1.0,
            10.0,
        )?;
        Ok(())
    }
}

fn check_count(name: &str, value: usize, lo: usize, hi: usize) -> Result<(), ParamError> {
    if (lo..=hi).contains(&value) {
        Ok(())
    } else {
        Err(ParamError::new(
            name,
            format!("must be within [{lo}, {hi}] (got {value})"),
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_valid() {
        assert_eq!(PerceptionParams::default().validate(), Ok(()));
    }

    #[test]
    fn refuses_bad_values_by_name() {
        let p = PerceptionParams {
            birth_window: 2,
            ..PerceptionParams::default()
        };
        assert_eq!(p.validate().unwrap_err().name, "birth_window");
        let p = PerceptionParams {
            publish_coast_time: 5.0,
            ..PerceptionParams::default()
        };
        assert_eq!(p.validate().unwrap_err().name, "publish_coast_time");
        let p = PerceptionParams {
            body_radius: f64::NAN,
            ..PerceptionParams::default()
        };
        assert_eq!(p.validate().unwrap_err().name, "body_radius");
        let p = PerceptionParams {
            scan_topics: vec![],
            ..PerceptionParams::default()
        };
        assert_eq!(p.validate().unwrap_err().name, "scan_topics");
    }

    /// `params/perception.yaml` loads into the struct (no unknown or mistyped names, valid
    /// values) and names every field, so the file users edit and the struct cannot drift.
    #[test]
    fn the_params_file_matches_the_struct() {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../params/perception.yaml");
        let text = std::fs::read_to_string(path).unwrap();
        let doc: serde_yaml_ng::Value = serde_yaml_ng::from_str(&text).unwrap();
        let section = doc["perception"]["ros__parameters"].clone();
        let p: PerceptionParams = serde_yaml_ng::from_value(section.clone()).unwrap();
        assert_eq!(p.validate(), Ok(()));
        let defaults = serde_yaml_ng::to_value(PerceptionParams::default()).unwrap();
        let names = |v: &serde_yaml_ng::Value| -> Vec<String> {
            v.as_mapping()
                .unwrap()
                .keys()
                .filter_map(|k| k.as_str().map(str::to_string))
                .collect()
        };
        let in_file = names(&section);
        let missing: Vec<String> = names(&defaults)
            .into_iter()
            .filter(|n| !in_file.contains(n))
            .collect();
        assert!(missing.is_empty(), "{path}: missing {missing:?}");
    }

    #[test]
    fn yaml_overrides_and_unknown_fields() {
        let p: PerceptionParams =
            serde_yaml_ng::from_str("cluster_distance: 0.2\nscan_topics: [/a]\n").unwrap();
        assert_eq!(p.cluster_distance, 0.2);
        assert_eq!(p.scan_topics, vec!["/a".to_string()]);
        assert_eq!(p.body_radius, 0.30);
        assert!(serde_yaml_ng::from_str::<PerceptionParams>("bogus: 1\n").is_err());
    }
}
