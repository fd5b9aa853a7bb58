//! The tools' ROS parameters (`--ros-args -p name:=value` or a params file; sections
//! `recorder:` and `folla_goal:`).

use folla_types::{NodeParameters, ParamError};
use serde::{Deserialize, Serialize};

/// Parameters of `folla_record` (node `/recorder`).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RecorderParams {
    /// Record `/cmd_vel` as `geometry_msgs/msg/TwistStamped` instead of `Twist`; set it like
    /// the controller's parameter of the same name. Default false.
    pub stamped_cmd_vel: bool,
}

impl NodeParameters for RecorderParams {
    fn validate(&self) -> Result<(), ParamError> {
        Ok(())
    }
}

/// Parameters of `folla_goal`: none besides ROS's own `use_sim_time` (which stamps the goal
/// with `/clock` time).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GoalParams {}

impl NodeParameters for GoalParams {
    fn validate(&self) -> Result<(), ParamError> {
        Ok(())
    }
}
