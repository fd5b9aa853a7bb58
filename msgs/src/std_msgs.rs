//! `std_msgs` (Jazzy): Header, ColorRGBA and Empty.

use serde::{Deserialize, Serialize};

use crate::builtin_interfaces::Time;
use crate::ros_type::ros_message;

/// std_msgs/msg/Header: when and in which frame the data was taken.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Header {
    /// Acquisition time.
    pub stamp: Time,
    /// Coordinate frame, e.g. `"map"`.
    pub frame_id: String,
}
ros_message!(Header, "std_msgs", "Header");

impl Header {
    /// A header with the given stamp and frame.
    pub fn new(stamp: Time, frame_id: impl Into<String>) -> Self {
        Self {
            stamp,
            frame_id: frame_id.into(),
        }
    }
}

/// std_msgs/msg/ColorRGBA: colour components in `[0, 1]`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct ColorRGBA {
    /// Red.
    pub r: f32,
    /// Green.
    pub g: f32,
    /// Blue.
    pub b: f32,
    /// Alpha (0 is invisible in RViz).
    pub a: f32,
}
ros_message!(ColorRGBA, "std_msgs", "ColorRGBA");

impl ColorRGBA {
    /// A colour from its four components.
    pub const fn new(r: f32, g: f32, b: f32, a: f32) -> Self {
        Self { r, g, b, a }
    }
}

/// std_msgs/msg/Empty: no data (one padding byte on the wire, as every empty ROS 2 message).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct Empty {
    /// Always 0.
    pub structure_needs_at_least_one_member: u8,
}
ros_message!(Empty, "std_msgs", "Empty");
