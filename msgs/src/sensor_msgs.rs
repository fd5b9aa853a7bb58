//! `sensor_msgs` (Jazzy): LaserScan, PointCloud2, PointField, CompressedImage.
//!
//! Conversions to points live in [`crate::laser_scan`] and [`crate::point_cloud`].

use serde::{Deserialize, Serialize};

use crate::ros_type::ros_message;
use crate::std_msgs::Header;

/// sensor_msgs/msg/LaserScan: one planar scan, angles in rad CCW from the sensor's x axis.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct LaserScan {
    /// Acquisition time of the first ray, and the sensor frame.
    pub header: Header,
    /// Angle of the first range, rad.
    pub angle_min: f32,
    /// Angle of the last range, rad.
    pub angle_max: f32,
    /// Angular distance between measurements, rad.
    pub angle_increment: f32,
    /// Time between measurements, s.
    pub time_increment: f32,
    /// Time between scans, s.
    pub scan_time: f32,
    /// Minimum valid range, m.
    pub range_min: f32,
    /// Maximum valid range, m.
    pub range_max: f32,
    /// Ranges, m (values outside `[range_min, range_max]` are to be discarded).
    pub ranges: Vec<f32>,
    /// Intensities (device-specific units), empty or one per range.
    pub intensities: Vec<f32>,
}
ros_message!(LaserScan, "sensor_msgs", "LaserScan");

/// sensor_msgs/msg/PointField: one field of a PointCloud2 point.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct PointField {
    /// Field name, e.g. `"x"`.
    pub name: String,
    /// Byte offset from the start of the point.
    pub offset: u32,
    /// One of the datatype constants ([`PointField::FLOAT32`], …).
    pub datatype: u8,
    /// Number of elements of the field.
    pub count: u32,
}
ros_message!(PointField, "sensor_msgs", "PointField");

impl PointField {
    /// int8.
    pub const INT8: u8 = 1;
    /// uint8.
    pub const UINT8: u8 = 2;
    /// int16.
    pub const INT16: u8 = 3;
    /// uint16.
    pub const UINT16: u8 = 4;
    /// int32.
    pub const INT32: u8 = 5;
    /// uint32.
    pub const UINT32: u8 = 6;
    /// float32.
    pub const FLOAT32: u8 = 7;
    /// float64.
    pub const FLOAT64: u8 = 8;

    /// A field of `count` elements of `datatype` at `offset`.
    pub fn new(name: impl Into<String>, offset: u32, datatype: u8, count: u32) -> Self {
        Self {
            name: name.into(),
            offset,
            datatype,
            count,
        }
    }
}

/// sensor_msgs/msg/PointCloud2: an N-dimensional point cloud in a packed byte buffer.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct PointCloud2 {
    /// Time and frame.
    pub header: Header,
    /// Rows (1 for an unordered cloud).
    pub height: u32,
    /// Points per row.
    pub width: u32,
    /// Layout of one point.
    pub fields: Vec<PointField>,
    /// Byte order of `data`.
    pub is_bigendian: bool,
    /// Bytes per point.
    pub point_step: u32,
    /// Bytes per row.
    pub row_step: u32,
    /// The points, `row_step * height` bytes (uint8[]).
    #[serde(with = "serde_bytes")]
    pub data: Vec<u8>,
    /// True when no point is invalid (NaN).
    pub is_dense: bool,
}
ros_message!(PointCloud2, "sensor_msgs", "PointCloud2");

/// sensor_msgs/msg/CompressedImage (nested in a Marker's texture).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct CompressedImage {
    /// Time and frame.
    pub header: Header,
    /// Encoding, e.g. `"png"`.
    pub format: String,
    /// Compressed bytes (uint8[]).
    #[serde(with = "serde_bytes")]
    pub data: Vec<u8>,
}
ros_message!(CompressedImage, "sensor_msgs", "CompressedImage");
