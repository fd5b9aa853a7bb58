//! `folla_msgs`: the project's own interfaces (`msgs/ros/folla_msgs/` has the `.msg`/`.srv`
//! files, docs/interfaces.md "Messages").

use serde::{Deserialize, Serialize};

use crate::builtin_interfaces::Time;
use crate::geometry_msgs::{Point, Vector3};
use crate::nav_msgs::Path;
use crate::ros_type::{ros_message, RosService};
use crate::std_msgs::Header;

/// folla_msgs/msg/Obstacle: one tracked obstacle (a pedestrian's virtual box).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Obstacle {
    /// Track id, stable while the track lives.
    pub id: u32,
    /// Centre of the circle enclosing the cluster, m.
    pub position: Point,
    /// Estimated velocity, m/s.
    pub velocity: Vector3,
    /// Radius of that circle, m (not enlarged by the wheelchair).
    pub radius: f64,
}
ros_message!(Obstacle, "folla_msgs", "Obstacle");

/// folla_msgs/msg/ObstacleArray: the tracked obstacles at one time, frame `map`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct ObstacleArray {
    /// Time and frame.
    pub header: Header,
    /// The obstacles.
    pub obstacles: Vec<Obstacle>,
}
ros_message!(ObstacleArray, "folla_msgs", "ObstacleArray");

/// folla_msgs/srv/Replan request.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct ReplanRequest {
    /// Why: `"tracking_error"`, `"operator"`, …
    pub reason: String,
    /// Tracking error, m; 0 when not triggered by tracking error.
    pub tracking_error: f64,
}

/// folla_msgs/srv/Replan response.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct ReplanResponse {
    /// Whether a new trajectory was planned.
    pub success: bool,
    /// Human-readable outcome.
    pub message: String,
    /// The new trajectory (each pose's stamp is the time law).
    pub trajectory: Path,
}

/// folla_msgs/srv/Replan: the service type (a marker; see [`RosService`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Replan;

impl RosService for Replan {
    const PACKAGE: &'static str = "folla_msgs";
    const NAME: &'static str = "Replan";
    type Request = ReplanRequest;
    type Response = ReplanResponse;
}

/// folla_msgs/msg/InputRecord: one input of a node's core as the node received it, published
/// on `~/inputs` when the node's `record_inputs` parameter is true, so that a recorded run can
/// be replayed through the same core (`launch_scripts/replay`).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct InputRecord {
    /// The node clock when the input was handled (meaningless when `has_time` is false).
    pub received: Time,
    /// False before the node clock had a time (no `/clock` yet under `use_sim_time`).
    pub has_time: bool,
    /// 0, 1, 2, … per run of the node: a gap means a record was lost.
    pub seq: u64,
    /// What the input is: a topic (`"/odom"`), `"tick"`, `"/replan"`, …
    pub input: String,
    /// ROS 2 type of `data` (`"nav_msgs/msg/Odometry"`), empty when there is none.
    #[serde(rename = "type")]
    pub type_name: String,
    /// The service call a request or reply belongs to, else 0.
    pub call_id: u64,
    /// The message in CDR, with its encapsulation header.
    #[serde(with = "serde_bytes")]
    pub data: Vec<u8>,
}
ros_message!(InputRecord, "folla_msgs", "InputRecord");
