//! Binding of a Rust type to its ROS 2 interface name, without any DDS dependency.
//!
//! `folla_ros` maps these traits onto ros2-client's `MessageTypeName` / `ServiceTypeName`
//! (`MessageTypeName::new(T::PACKAGE, T::NAME)`); the DDS names given here are the ones ROS 2
//! puts on the wire (and that Cyclone DDS matches on, so a typo shows up as silence).

use serde::de::DeserializeOwned;
use serde::Serialize;

/// A ROS 2 message type: serde (CDR) data bound to `PACKAGE/msg/NAME`.
pub trait RosMessage: Serialize + DeserializeOwned {
    /// ROS 2 package, e.g. `"sensor_msgs"`.
    const PACKAGE: &'static str;
    /// Message name inside the package, e.g. `"LaserScan"`.
    const NAME: &'static str;

    /// The ROS 2 type name, e.g. `"sensor_msgs/msg/LaserScan"`.
    fn ros_type_name() -> String {
        format!("{}/msg/{}", Self::PACKAGE, Self::NAME)
    }

    /// The DDS type name, e.g. `"sensor_msgs::msg::dds_::LaserScan_"`.
    fn dds_type_name() -> String {
        format!("{}::msg::dds_::{}_", Self::PACKAGE, Self::NAME)
    }
}

/// A ROS 2 service type `PACKAGE/srv/NAME` with its request and response messages.
pub trait RosService {
    /// ROS 2 package, e.g. `"folla_msgs"`.
    const PACKAGE: &'static str;
    /// Service name inside the package, e.g. `"Replan"`.
    const NAME: &'static str;
    /// The request (the part above `---` in the `.srv` file).
    type Request: Serialize + DeserializeOwned;
    /// The response (the part below `---`).
    type Response: Serialize + DeserializeOwned;

    /// The ROS 2 type name, e.g. `"folla_msgs/srv/Replan"`.
    fn ros_type_name() -> String {
        format!("{}/srv/{}", Self::PACKAGE, Self::NAME)
    }

    /// The DDS type name of the request, e.g. `"folla_msgs::srv::dds_::Replan_Request_"`.
    fn dds_request_type_name() -> String {
        format!("{}::srv::dds_::{}_Request_", Self::PACKAGE, Self::NAME)
    }

    /// The DDS type name of the response, e.g. `"folla_msgs::srv::dds_::Replan_Response_"`.
    fn dds_response_type_name() -> String {
        format!("{}::srv::dds_::{}_Response_", Self::PACKAGE, Self::NAME)
    }
}

/// Implements [`RosMessage`] for a type: `ros_message!(Type, "pkg", "Name");`.
macro_rules! ros_message {
    ($ty:ty, $pkg:literal, $name:literal) => {
        impl $crate::RosMessage for $ty {
            const PACKAGE: &'static str = $pkg;
            const NAME: &'static str = $name;
        }
    };
}
pub(crate) use ros_message;

/// A ROS 2 action type `PACKAGE/action/NAME` with its goal, result and feedback messages.
pub trait RosAction {
    /// ROS 2 package, e.g. `"nav2_msgs"`.
    const PACKAGE: &'static str;
    /// Action name inside the package, e.g. `"NavigateToPose"`.
    const NAME: &'static str;
    /// The goal (the first part of the `.action` file).
    type Goal: Serialize + DeserializeOwned + std::fmt::Debug;
    /// The result (the second part).
    type Result: Serialize + DeserializeOwned + std::fmt::Debug;
    /// The feedback (the third part).
    type Feedback: Serialize + DeserializeOwned + std::fmt::Debug;

    /// The ROS 2 type name, e.g. `"nav2_msgs/action/NavigateToPose"`.
    fn ros_type_name() -> String {
        format!("{}/action/{}", Self::PACKAGE, Self::NAME)
    }
}
