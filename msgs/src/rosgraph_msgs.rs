//! `rosgraph_msgs` (Jazzy): Clock, the payload of `/clock`.

use serde::{Deserialize, Serialize};

use crate::builtin_interfaces::Time;
use crate::ros_type::ros_message;

/// rosgraph_msgs/msg/Clock: the current simulated time.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct Clock {
    /// Simulated time.
    pub clock: Time,
}
ros_message!(Clock, "rosgraph_msgs", "Clock");
