//! `nav_msgs` (Jazzy): Odometry, Path, OccupancyGrid, MapMetaData.

use serde::{Deserialize, Serialize};

use crate::builtin_interfaces::Time;
use crate::geometry_msgs::{Pose, PoseStamped, PoseWithCovariance, TwistWithCovariance};
use crate::ros_type::ros_message;
use crate::std_msgs::Header;

/// nav_msgs/msg/Odometry: pose in `header.frame_id`, twist in `child_frame_id`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Odometry {
    /// Time and frame of the pose (`odom`).
    pub header: Header,
    /// Frame of the twist (`base_link`).
    pub child_frame_id: String,
    /// Estimated pose.
    pub pose: PoseWithCovariance,
    /// Estimated twist.
    pub twist: TwistWithCovariance,
}
ros_message!(Odometry, "nav_msgs", "Odometry");

/// nav_msgs/msg/Path: a sequence of stamped poses (in folla, each stamp is the time law).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Path {
    /// Frame of the path.
    pub header: Header,
    /// The poses, in order.
    pub poses: Vec<PoseStamped>,
}
ros_message!(Path, "nav_msgs", "Path");

/// nav_msgs/msg/MapMetaData: the geometry of an occupancy grid.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct MapMetaData {
    /// When the map was loaded.
    pub map_load_time: Time,
    /// Cell edge, m/cell.
    pub resolution: f32,
    /// Cells along x.
    pub width: u32,
    /// Cells along y.
    pub height: u32,
    /// Pose of cell (0,0)'s corner in the map frame.
    pub origin: Pose,
}
ros_message!(MapMetaData, "nav_msgs", "MapMetaData");

/// nav_msgs/msg/OccupancyGrid: row-major cells, 0 free … 100 occupied, -1 unknown.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct OccupancyGrid {
    /// Time and frame.
    pub header: Header,
    /// Grid geometry.
    pub info: MapMetaData,
    /// Cells, row-major starting at (0,0) (int8[]).
    pub data: Vec<i8>,
}
ros_message!(OccupancyGrid, "nav_msgs", "OccupancyGrid");
