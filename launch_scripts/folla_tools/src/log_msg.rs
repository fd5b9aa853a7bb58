//! `rcl_interfaces/msg/Log`, the `/rosout` message, which `folla_msgs` does not carry (the
//! nodes publish it through ros2-client's own logging). Defined here for the recorder.
//! Definition: <https://github.com/ros2/rcl_interfaces/blob/jazzy/rcl_interfaces/msg/Log.msg>.

use folla_msgs::{RosMessage, Time};
use serde::{Deserialize, Serialize};

/// rcl_interfaces/msg/Log: one log record, fields in the `.msg` order.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Log {
    /// When the record was produced.
    pub stamp: Time,
    /// Severity: 10 DEBUG, 20 INFO, 30 WARN, 40 ERROR, 50 FATAL.
    pub level: u8,
    /// Logger name (the node's).
    pub name: String,
    /// The text.
    pub msg: String,
    /// Source file.
    pub file: String,
    /// Function.
    pub function: String,
    /// Line.
    pub line: u32,
}

impl RosMessage for Log {
    const PACKAGE: &'static str = "rcl_interfaces";
    const NAME: &'static str = "Log";
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cdr_layout_follows_the_msg_file() {
        let l = Log {
            stamp: Time::new(1, 2),
            level: 20,
            name: "n".into(),
            msg: String::new(),
            file: String::new(),
            function: String::new(),
            line: 7,
        };
        let b = folla_msgs::cdr::to_vec(&l).unwrap();
        // header, sec, nanosec, level (u8), pad to 4, "n\0" (len 2), then three empty
        // strings (len 1, "\0", padded), line.
        assert_eq!(&b[4..12], &[1, 0, 0, 0, 2, 0, 0, 0]);
        assert_eq!(b[12], 20);
        assert_eq!(&b[16..22], &[2, 0, 0, 0, b'n', 0]);
        assert_eq!(&b[b.len() - 4..], &[7, 0, 0, 0]);
        assert_eq!(folla_msgs::cdr::from_slice::<Log>(&b).unwrap(), l);
        assert_eq!(Log::dds_type_name(), "rcl_interfaces::msg::dds_::Log_");
    }
}
