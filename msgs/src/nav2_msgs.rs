//! `nav2_msgs/action/NavigateToPose`: the goal, result and feedback of Nav2's navigation
//! action, in the layout of the ROS distribution the crate is built for.
//!
//! Goal and feedback are the same in Humble and Jazzy. The result differs: Jazzy's carries
//! `uint16 error_code` and `string error_msg`, Humble's is one `std_msgs/Empty result`. The
//! default is Jazzy's; the `humble` feature selects Humble's. [`NavigateToPoseResult::new`]
//! builds either from a code and a message (Humble's drops them: only the goal's status says
//! how it ended).
//!
//! The action's services and feedback topic carry these wrapped with the goal id
//! ([`NavigateToPoseSendGoalRequest`], …), as the ROS 2 action protocol defines them.

use serde::{Deserialize, Serialize};

use crate::builtin_interfaces::{Duration, Time};
use crate::geometry_msgs::PoseStamped;
use crate::ros_type::RosAction;
use crate::unique_identifier_msgs::UUID;

/// nav2_msgs/action/NavigateToPose goal: where to go.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct NavigateToPoseGoal {
    /// The goal pose (frame `map`).
    pub pose: PoseStamped,
    /// Nav2's behaviour tree file; folla has none and ignores it.
    pub behavior_tree: String,
}

/// nav2_msgs/action/NavigateToPose result, Jazzy's layout.
#[cfg(not(feature = "humble"))]
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct NavigateToPoseResult {
    /// [`NavigateToPoseResult::NONE`] on success, otherwise why the goal failed.
    pub error_code: u16,
    /// The reason in words (empty on success).
    pub error_msg: String,
}

/// nav2_msgs/action/NavigateToPose result, Humble's layout (empty).
#[cfg(feature = "humble")]
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct NavigateToPoseResult {
    /// Nothing: Humble's result is `std_msgs/Empty`.
    pub result: crate::std_msgs::Empty,
}

impl NavigateToPoseResult {
    /// No error.
    pub const NONE: u16 = 0;
    /// Nav2's "unknown" error (Jazzy's later releases): folla's "no path" and "goal refused".
    pub const UNKNOWN: u16 = 9000;
    /// Nav2's "timeout" error code (Jazzy's later releases).
    pub const TIMEOUT: u16 = 9003;

    /// The result with `error_code` and `error_msg` (Humble's layout has no room for them).
    #[cfg(not(feature = "humble"))]
    pub fn new(error_code: u16, error_msg: impl Into<String>) -> Self {
        Self {
            error_code,
            error_msg: error_msg.into(),
        }
    }

    /// The result with `error_code` and `error_msg` (Humble's layout has no room for them).
    #[cfg(feature = "humble")]
    pub fn new(_error_code: u16, _error_msg: impl Into<String>) -> Self {
        Self::default()
    }

    /// The error code (always [`Self::NONE`] in Humble's layout).
    #[cfg(not(feature = "humble"))]
    pub fn error_code(&self) -> u16 {
        self.error_code
    }

    /// The error code (always [`Self::NONE`] in Humble's layout).
    #[cfg(feature = "humble")]
    pub fn error_code(&self) -> u16 {
        Self::NONE
    }

    /// The reason in words (always empty in Humble's layout).
    #[cfg(not(feature = "humble"))]
    pub fn error_msg(&self) -> &str {
        &self.error_msg
    }

    /// The reason in words (always empty in Humble's layout).
    #[cfg(feature = "humble")]
    pub fn error_msg(&self) -> &str {
        ""
    }
}

/// nav2_msgs/action/NavigateToPose feedback: progress, published while the goal runs.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct NavigateToPoseFeedback {
    /// The chair's pose now.
    pub current_pose: PoseStamped,
    /// Since the goal was accepted.
    pub navigation_time: Duration,
    /// Until the planned arrival.
    pub estimated_time_remaining: Duration,
    /// Replans since the goal was accepted.
    pub number_of_recoveries: i16,
    /// Along the plan, m.
    pub distance_remaining: f32,
}

/// The action type `nav2_msgs/action/NavigateToPose` (a marker; see [`RosAction`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct NavigateToPose;

impl RosAction for NavigateToPose {
    const PACKAGE: &'static str = "nav2_msgs";
    const NAME: &'static str = "NavigateToPose";
    type Goal = NavigateToPoseGoal;
    type Result = NavigateToPoseResult;
    type Feedback = NavigateToPoseFeedback;
}

/// `NavigateToPose_SendGoal` request (`…/_action/send_goal`): the client's goal id and goal.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct NavigateToPoseSendGoalRequest {
    pub goal_id: UUID,
    pub goal: NavigateToPoseGoal,
}

/// `NavigateToPose_SendGoal` response: accepted or not, and when.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct NavigateToPoseSendGoalResponse {
    pub accepted: bool,
    pub stamp: Time,
}

/// `NavigateToPose_GetResult` request (`…/_action/get_result`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct NavigateToPoseGetResultRequest {
    pub goal_id: UUID,
}

/// `NavigateToPose_GetResult` response: the goal's final status (an
/// `action_msgs/GoalStatus` `STATUS_*`) and its result.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct NavigateToPoseGetResultResponse {
    pub status: i8,
    pub result: NavigateToPoseResult,
}

/// `NavigateToPose_FeedbackMessage` (`…/_action/feedback`): feedback of one goal.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct NavigateToPoseFeedbackMessage {
    pub goal_id: UUID,
    pub feedback: NavigateToPoseFeedback,
}
