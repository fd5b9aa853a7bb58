//! folla's command-line tools, as a DDS-free library behind two thin binaries.
//!
//! - `folla_record --out FILE.mcap [--ros-args ...]` (node `/recorder`): subscribes to every
//!   topic of docs/interfaces.md ([`topics::CONTRACT_TOPICS`]) and writes an MCAP file Foxglove and
//!   `ros2 bag` open: one channel per topic, schema encoding `ros2msg` with the message
//!   definition text ([`msgdefs`]), message encoding `cdr`, the payload exactly as ROS 2 puts
//!   it on the wire. The writing half is [`McapRecorder`], usable without DDS.
//! - `folla_goal X Y [YAW] [--frame map] [--ros-args ...]`: publishes one
//!   `geometry_msgs/PoseStamped` on `/goal_pose`; its command line is [`goal::GoalArgs`].
//! - `folla_link --host-a NETNS --host-b NETNS`: an impaired Ethernet link (delay, jitter,
//!   loss) between two network namespaces, relaying frames between two TAP devices; its
//!   model is [`link`].
//!
//! The binaries (feature `ros`, on by default) are the only code here touching ros2-client,
//! through `folla_ros`.
//!
//! ```
//! use folla_msgs::geometry_msgs::Twist;
//! use folla_tools::{topics::CONTRACT_TOPICS, McapRecorder};
//!
//! let mut rec = McapRecorder::new(std::io::Cursor::new(Vec::new()), CONTRACT_TOPICS).unwrap();
//! let cmd_vel = rec.channel("/cmd_vel").unwrap();
//! let bytes = folla_msgs::cdr::to_vec(&Twist::default()).unwrap();
//! rec.write(cmd_vel, 1_000, 1_000, &bytes).unwrap();
//! let counts = rec.finish().unwrap();
//! assert_eq!(counts.messages("/cmd_vel"), 1);
//! ```

pub mod goal;
pub mod link;
pub mod log_msg;
pub mod mcap_out;
pub mod msgdefs;
pub mod params;
pub mod stamp;
pub mod topics;

pub use mcap_out::{ChannelId, McapRecorder, RecordCounts, RecordError};
pub use params::{GoalParams, RecorderParams};
pub use stamp::Stamped;
pub use topics::{QosKind, TopicSpec};
