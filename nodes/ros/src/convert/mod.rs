//! Message ⇄ library type, one module per message, both directions, used by every node core,
//! the simulator and the runner (pure: no DDS).
//!
//! Every incoming message is checked here, by one rule per message: a frame that is not the
//! expected one refuses the whole message; a non-finite number refuses it or, for list
//! messages, skips the entry and says why ([`obstacles::Decoded::skipped`]).
//!
//! | module | message | decode (into) | encode (from) |
//! |---|---|---|---|
//! | [`path`] | `nav_msgs/Path` | the controller's [`folla_types::Trajectory`] | the planner's trajectory |
//! | [`obstacles`] | `folla_msgs/ObstacleArray` | planner's and controller's obstacles | perception's tracks, the simulator's ground truth |
//! | [`odometry`] | `nav_msgs/Odometry` | twist and stamp | the simulator's odometry |
//! | [`twist`] | `geometry_msgs/Twist(Stamped)` | the simulator's command | the controller's command |
//! | [`occupancy`] | `nav_msgs/OccupancyGrid` | [`folla_types::GridMap`] | the simulator's map |
//! | [`goal`] | `geometry_msgs/PoseStamped` | the planner's goal | the runner's and the CLI's goal |
//! | [`tf`] | `tf2_msgs/TFMessage` | (the tf buffer, `crate::tf`) | the simulator's transforms |

pub mod goal;
pub mod obstacles;
pub mod occupancy;
pub mod odometry;
pub mod path;
pub mod tf;
pub mod twist;

/// Why a message was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ConvertError {
    /// The message's frame is not the expected one.
    #[error("frame `{got}`, expected `{expected}`")]
    WrongFrame { got: String, expected: String },
    /// A non-finite number.
    #[error("non-finite value in {0}")]
    NonFinite(&'static str),
    /// Any other shape problem (empty path, non-increasing stamps, bad grid).
    #[error("{0}")]
    Invalid(String),
}

/// Frames compare without a leading `/` (tf2's rule: `/map` and `map` are one frame).
pub fn check_frame(got: &str, expected: &str) -> Result<(), ConvertError> {
    if got.trim_start_matches('/') == expected.trim_start_matches('/') {
        Ok(())
    } else {
        Err(ConvertError::WrongFrame {
            got: got.to_string(),
            expected: expected.to_string(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frames_compare_without_a_leading_slash() {
        assert!(check_frame("/map", "map").is_ok());
        assert!(check_frame("map", "/map").is_ok());
        assert_eq!(
            check_frame("odom", "map"),
            Err(ConvertError::WrongFrame {
                got: "odom".into(),
                expected: "map".into()
            })
        );
    }
}
