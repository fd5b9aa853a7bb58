//! ROS 2 message types for folla, as plain serde structs, and their CDR wire encoding.
//!
//! Every message of docs/interfaces.md is a struct with public fields in the order of
//! its ROS 2 Jazzy `.msg` file, in a module named after its package ([`geometry_msgs`],
//! [`sensor_msgs`], …, and [`folla_msgs`] for the project's own interfaces). Each is bound to
//! its ROS 2 type name by [`RosMessage`] (services by [`RosService`], actions by
//! [`RosAction`]; [`nav2_msgs`]' result follows the `humble` feature); nothing here depends on
//! DDS: `folla_ros` maps these traits to ros2-client.
//!
//! For ros2-client, `folla_ros` builds `MessageTypeName::new(T::PACKAGE, T::NAME)` (DDS name
//! [`RosMessage::dds_type_name`], e.g. `sensor_msgs::msg::dds_::LaserScan_`) and
//! `ServiceTypeName::new(Replan::PACKAGE, Replan::NAME)`. The project's own types live in the
//! module `folla_msgs::folla_msgs` (named after their ROS package like the others); import
//! them by path (`use folla_msgs::folla_msgs::ObstacleArray;`), since after
//! `use folla_msgs::*` the name `folla_msgs` is ambiguous.
//!
//! [`cdr::to_vec`] / [`cdr::from_slice`] produce and read the bytes ROS 2 puts on the wire
//! (byte-exact against the `rosbags` Jazzy typestore, see `tests/fixtures.rs`). The helper
//! modules do what every node needs: [`point_cloud`] (PointCloud2 ⇄ points),
//! [`laser_scan`] (LaserScan → points), [`quaternion`] (⇄ yaw) and [`time`] (Time ⇄ seconds).
//!
//! ```
//! use folla_msgs::geometry_msgs::{Pose, PoseStamped};
//! use folla_msgs::std_msgs::Header;
//! use folla_msgs::{cdr, quaternion, RosMessage, Time};
//!
//! let goal = PoseStamped {
//!     header: Header::new(Time::from_seconds(12.5), "map"),
//!     pose: Pose { orientation: quaternion::from_yaw(0.5), ..Pose::default() },
//! };
//! assert_eq!(PoseStamped::dds_type_name(), "geometry_msgs::msg::dds_::PoseStamped_");
//! let bytes = cdr::to_vec(&goal).unwrap();
//! assert_eq!(&bytes[..4], &[0, 1, 0, 0]); // CDR_LE encapsulation
//! let back: PoseStamped = cdr::from_slice(&bytes).unwrap();
//! assert_eq!(back, goal);
//! assert!((quaternion::to_yaw(&back.pose.orientation) - 0.5).abs() < 1e-12);
//! ```

pub mod action_msgs;
pub mod builtin_interfaces;
pub mod cdr;
pub mod diagnostic_msgs;
pub mod folla_msgs;
pub mod geometry_msgs;
pub mod laser_scan;
pub mod nav2_msgs;
pub mod nav_msgs;
pub mod point_cloud;
pub mod quaternion;
mod ros_type;
pub mod rosgraph_msgs;
pub mod sensor_msgs;
pub mod std_msgs;
pub mod tf2_msgs;
pub mod time;
pub mod unique_identifier_msgs;
pub mod visualization_msgs;

pub use builtin_interfaces::{Duration, Time};
pub use cdr::CdrError;
pub use ros_type::{RosAction, RosMessage, RosService};
