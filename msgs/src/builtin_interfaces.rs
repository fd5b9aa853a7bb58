//! `builtin_interfaces` (Jazzy): Time and Duration.
//!
//! Conversions to and from seconds live in [`crate::time`].

use serde::{Deserialize, Serialize};

use crate::ros_type::ros_message;

/// builtin_interfaces/msg/Time: seconds and nanoseconds since the epoch (or since the start of
/// simulated time). `nanosec` is in `[0, 1e9)` when normalised.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Default, Serialize, Deserialize,
)]
pub struct Time {
    /// Whole seconds (int32), may be negative.
    pub sec: i32,
    /// Nanoseconds (uint32) added to `sec`.
    pub nanosec: u32,
}
ros_message!(Time, "builtin_interfaces", "Time");

/// builtin_interfaces/msg/Duration: a signed span of `sec + nanosec·1e-9` seconds.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Default, Serialize, Deserialize,
)]
pub struct Duration {
    /// Whole seconds (int32), may be negative.
    pub sec: i32,
    /// Nanoseconds (uint32) added to `sec`.
    pub nanosec: u32,
}
ros_message!(Duration, "builtin_interfaces", "Duration");
