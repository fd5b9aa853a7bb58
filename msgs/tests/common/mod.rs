//! Shared by the integration tests: the list of every message type and the fixture helpers.
#![allow(dead_code)]

pub mod pattern;

use std::path::PathBuf;

/// Calls `$m!(ros_type_name, RustType)` for every message type `folla_msgs` binds.
#[macro_export]
macro_rules! for_each_message {
    ($m:ident) => {{
        $m!(
            "builtin_interfaces/msg/Time",
            ::folla_msgs::builtin_interfaces::Time
        );
        $m!(
            "builtin_interfaces/msg/Duration",
            ::folla_msgs::builtin_interfaces::Duration
        );
        $m!("std_msgs/msg/Header", ::folla_msgs::std_msgs::Header);
        $m!("std_msgs/msg/ColorRGBA", ::folla_msgs::std_msgs::ColorRGBA);
        $m!(
            "geometry_msgs/msg/Point",
            ::folla_msgs::geometry_msgs::Point
        );
        $m!(
            "geometry_msgs/msg/Point32",
            ::folla_msgs::geometry_msgs::Point32
        );
        $m!(
            "geometry_msgs/msg/Vector3",
            ::folla_msgs::geometry_msgs::Vector3
        );
        $m!(
            "geometry_msgs/msg/Quaternion",
            ::folla_msgs::geometry_msgs::Quaternion
        );
        $m!("geometry_msgs/msg/Pose", ::folla_msgs::geometry_msgs::Pose);
        $m!(
            "geometry_msgs/msg/PoseStamped",
            ::folla_msgs::geometry_msgs::PoseStamped
        );
        $m!(
            "geometry_msgs/msg/PoseWithCovariance",
            ::folla_msgs::geometry_msgs::PoseWithCovariance
        );
        $m!(
            "geometry_msgs/msg/Twist",
            ::folla_msgs::geometry_msgs::Twist
        );
        $m!(
            "geometry_msgs/msg/TwistStamped",
            ::folla_msgs::geometry_msgs::TwistStamped
        );
        $m!(
            "geometry_msgs/msg/TwistWithCovariance",
            ::folla_msgs::geometry_msgs::TwistWithCovariance
        );
        $m!(
            "geometry_msgs/msg/Transform",
            ::folla_msgs::geometry_msgs::Transform
        );
        $m!(
            "geometry_msgs/msg/TransformStamped",
            ::folla_msgs::geometry_msgs::TransformStamped
        );
        $m!("nav_msgs/msg/Odometry", ::folla_msgs::nav_msgs::Odometry);
        $m!("nav_msgs/msg/Path", ::folla_msgs::nav_msgs::Path);
        $m!(
            "nav_msgs/msg/OccupancyGrid",
            ::folla_msgs::nav_msgs::OccupancyGrid
        );
        $m!(
            "nav_msgs/msg/MapMetaData",
            ::folla_msgs::nav_msgs::MapMetaData
        );
        $m!(
            "sensor_msgs/msg/LaserScan",
            ::folla_msgs::sensor_msgs::LaserScan
        );
        $m!(
            "sensor_msgs/msg/PointCloud2",
            ::folla_msgs::sensor_msgs::PointCloud2
        );
        $m!(
            "sensor_msgs/msg/PointField",
            ::folla_msgs::sensor_msgs::PointField
        );
        $m!(
            "sensor_msgs/msg/CompressedImage",
            ::folla_msgs::sensor_msgs::CompressedImage
        );
        $m!("tf2_msgs/msg/TFMessage", ::folla_msgs::tf2_msgs::TFMessage);
        $m!(
            "rosgraph_msgs/msg/Clock",
            ::folla_msgs::rosgraph_msgs::Clock
        );
        $m!(
            "visualization_msgs/msg/Marker",
            ::folla_msgs::visualization_msgs::Marker
        );
        $m!(
            "visualization_msgs/msg/MarkerArray",
            ::folla_msgs::visualization_msgs::MarkerArray
        );
        $m!(
            "visualization_msgs/msg/UVCoordinate",
            ::folla_msgs::visualization_msgs::UVCoordinate
        );
        $m!(
            "visualization_msgs/msg/MeshFile",
            ::folla_msgs::visualization_msgs::MeshFile
        );
        $m!(
            "diagnostic_msgs/msg/KeyValue",
            ::folla_msgs::diagnostic_msgs::KeyValue
        );
        $m!(
            "diagnostic_msgs/msg/DiagnosticStatus",
            ::folla_msgs::diagnostic_msgs::DiagnosticStatus
        );
        $m!(
            "diagnostic_msgs/msg/DiagnosticArray",
            ::folla_msgs::diagnostic_msgs::DiagnosticArray
        );
        $m!(
            "folla_msgs/msg/Obstacle",
            ::folla_msgs::folla_msgs::Obstacle
        );
        $m!(
            "folla_msgs/msg/ObstacleArray",
            ::folla_msgs::folla_msgs::ObstacleArray
        );
        $m!(
            "folla_msgs/msg/InputRecord",
            ::folla_msgs::folla_msgs::InputRecord
        );
        $m!("std_msgs/msg/Empty", ::folla_msgs::std_msgs::Empty);
        $m!(
            "unique_identifier_msgs/msg/UUID",
            ::folla_msgs::unique_identifier_msgs::UUID
        );
        $m!(
            "action_msgs/msg/GoalInfo",
            ::folla_msgs::action_msgs::GoalInfo
        );
        $m!(
            "action_msgs/msg/GoalStatus",
            ::folla_msgs::action_msgs::GoalStatus
        );
        $m!(
            "action_msgs/msg/GoalStatusArray",
            ::folla_msgs::action_msgs::GoalStatusArray
        );
    }};
}

/// [`for_each_message`], then the two halves of the Replan service and the three parts of
/// the NavigateToPose action.
#[macro_export]
macro_rules! for_each_type {
    ($m:ident) => {{
        for_each_message!($m);
        $m!(
            "folla_msgs/srv/Replan_Request",
            ::folla_msgs::folla_msgs::ReplanRequest
        );
        $m!(
            "folla_msgs/srv/Replan_Response",
            ::folla_msgs::folla_msgs::ReplanResponse
        );
        $m!(
            "nav2_msgs/action/NavigateToPose_Goal",
            ::folla_msgs::nav2_msgs::NavigateToPoseGoal
        );
        $m!(
            "nav2_msgs/action/NavigateToPose_Result",
            ::folla_msgs::nav2_msgs::NavigateToPoseResult
        );
        $m!(
            "nav2_msgs/action/NavigateToPose_Feedback",
            ::folla_msgs::nav2_msgs::NavigateToPoseFeedback
        );
    }};
}

/// `msgs/tests/fixtures`.
pub fn fixtures_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests")
        .join("fixtures")
}

/// File name of a fixture: `<pkg>__<Name>__<case>.cdr`.
pub fn fixture_name(ros_type: &str, case: &str) -> String {
    let mut parts = ros_type.split('/');
    let pkg = parts.next().unwrap_or_default();
    let name = parts.nth(1).unwrap_or_default();
    format!("{pkg}__{name}__{case}.cdr")
}

/// Reads a fixture, panicking with its path when missing.
pub fn read_fixture(name: &str) -> Vec<u8> {
    let path = fixtures_dir().join(name);
    std::fs::read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// All fixture files (`*.cdr`), sorted.
pub fn all_fixtures() -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(fixtures_dir())
        .expect("fixtures dir")
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".cdr"))
        .collect();
    v.sort();
    v
}
