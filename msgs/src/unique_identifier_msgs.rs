//! `unique_identifier_msgs` (Jazzy): the UUID that names an action goal.

use serde::{Deserialize, Serialize};

use crate::ros_type::ros_message;

/// unique_identifier_msgs/msg/UUID: 16 bytes, chosen by the action client.
#[allow(clippy::upper_case_acronyms)] // the ROS message's name
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Default, Serialize, Deserialize,
)]
pub struct UUID {
    /// The identifier's bytes (RFC 4122 order).
    pub uuid: [u8; 16],
}
ros_message!(UUID, "unique_identifier_msgs", "UUID");

impl UUID {
    /// The all-zero UUID: "every goal" in a cancel request.
    pub const ZERO: UUID = UUID { uuid: [0; 16] };

    /// The UUID in the usual 8-4-4-4-12 hex form.
    pub fn hex(&self) -> String {
        let mut s = String::with_capacity(36);
        for (i, b) in self.uuid.iter().enumerate() {
            if matches!(i, 4 | 6 | 8 | 10) {
                s.push('-');
            }
            s.push_str(&format!("{b:02x}"));
        }
        s
    }
}
