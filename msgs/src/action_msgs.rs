//! `action_msgs` (Jazzy): the goal identity and status every ROS 2 action shares (the
//! `…/_action/status` topic and the `cancel_goal` service).

use serde::{Deserialize, Serialize};

use crate::builtin_interfaces::Time;
use crate::ros_type::ros_message;
use crate::unique_identifier_msgs::UUID;

/// action_msgs/msg/GoalInfo: a goal's id and when the server accepted it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct GoalInfo {
    /// The client's id of the goal.
    pub goal_id: UUID,
    /// Acceptance time (in a cancel request: cancel the goals accepted at or before it).
    pub stamp: Time,
}
ros_message!(GoalInfo, "action_msgs", "GoalInfo");

/// action_msgs/msg/GoalStatus: one goal's state.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct GoalStatus {
    /// Which goal.
    pub goal_info: GoalInfo,
    /// One of the `STATUS_*` constants.
    pub status: i8,
}
ros_message!(GoalStatus, "action_msgs", "GoalStatus");

impl GoalStatus {
    pub const STATUS_UNKNOWN: i8 = 0;
    pub const STATUS_ACCEPTED: i8 = 1;
    pub const STATUS_EXECUTING: i8 = 2;
    pub const STATUS_CANCELING: i8 = 3;
    pub const STATUS_SUCCEEDED: i8 = 4;
    pub const STATUS_CANCELED: i8 = 5;
    pub const STATUS_ABORTED: i8 = 6;
}

/// action_msgs/msg/GoalStatusArray: the server's goals that are active or recently ended.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct GoalStatusArray {
    /// One entry per goal.
    pub status_list: Vec<GoalStatus>,
}
ros_message!(GoalStatusArray, "action_msgs", "GoalStatusArray");

/// action_msgs/srv/CancelGoal request: which goals to cancel (a zero id: every goal accepted
/// at or before `stamp`; a zero id and a zero stamp: every goal).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct CancelGoalRequest {
    pub goal_info: GoalInfo,
}

/// action_msgs/srv/CancelGoal response.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct CancelGoalResponse {
    /// One of the `ERROR_*` constants.
    pub return_code: i8,
    /// The goals that now cancel.
    pub goals_canceling: Vec<GoalInfo>,
}

impl CancelGoalResponse {
    pub const ERROR_NONE: i8 = 0;
    pub const ERROR_REJECTED: i8 = 1;
    pub const ERROR_UNKNOWN_GOAL_ID: i8 = 2;
    pub const ERROR_GOAL_TERMINATED: i8 = 3;
}
