//! `diagnostic_msgs` (Jazzy): DiagnosticArray, DiagnosticStatus, KeyValue.

use serde::{Deserialize, Serialize};

use crate::ros_type::ros_message;
use crate::std_msgs::Header;

/// diagnostic_msgs/msg/KeyValue: one named value of a status.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct KeyValue {
    /// What the value is.
    pub key: String,
    /// The value, as text.
    pub value: String,
}
ros_message!(KeyValue, "diagnostic_msgs", "KeyValue");

impl KeyValue {
    /// A key-value pair.
    pub fn new(key: impl Into<String>, value: impl Into<String>) -> Self {
        Self {
            key: key.into(),
            value: value.into(),
        }
    }
}

/// diagnostic_msgs/msg/DiagnosticStatus: the state of one component.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct DiagnosticStatus {
    /// [`DiagnosticStatus::OK`], [`DiagnosticStatus::WARN`], [`DiagnosticStatus::ERROR`] or
    /// [`DiagnosticStatus::STALE`] (`byte`).
    pub level: u8,
    /// Name of the component.
    pub name: String,
    /// Human-readable state.
    pub message: String,
    /// Hardware identifier.
    pub hardware_id: String,
    /// Named values.
    pub values: Vec<KeyValue>,
}
ros_message!(DiagnosticStatus, "diagnostic_msgs", "DiagnosticStatus");

impl DiagnosticStatus {
    /// Level: working.
    pub const OK: u8 = 0;
    /// Level: warning.
    pub const WARN: u8 = 1;
    /// Level: error.
    pub const ERROR: u8 = 2;
    /// Level: no recent data.
    pub const STALE: u8 = 3;
}

/// diagnostic_msgs/msg/DiagnosticArray: the statuses published at one time.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct DiagnosticArray {
    /// Time (frame unused).
    pub header: Header,
    /// The statuses.
    pub status: Vec<DiagnosticStatus>,
}
ros_message!(DiagnosticArray, "diagnostic_msgs", "DiagnosticArray");
