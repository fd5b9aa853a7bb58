//! The topics the recorder subscribes to: the table of docs/interfaces.md ("Topics"), with the
//! reader QoS each needs.

/// Which reader QoS a topic needs to match its publishers (the binary maps it to a
/// ros2-client profile).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum QosKind {
    /// Best effort, volatile: matches any publisher, reliable or not. For data that hardware
    /// or foreign tools may publish best effort (sick_scan_xd's scans, `/clock`, a goal from
    /// any tool).
    BestEffort,
    /// Reliable, volatile: every sample of our (reliable) publishers, none dropped.
    Reliable,
    /// Reliable, transient local: a late-joining recorder still gets the latched sample
    /// (`/tf_static`, `/map`, `/plan`); a volatile reader would not.
    Latched,
    /// A node's input records (`~/inputs`): reliable, transient local and deep, so the
    /// history the node kept for a late reader arrives whole (replay needs every record).
    InputLog,
}

/// One recorded topic.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TopicSpec {
    /// Topic name as in docs/interfaces.md (remapping is applied by the recorder node).
    pub name: &'static str,
    /// ROS 2 type name, `pkg/msg/Type`.
    pub ros_type: &'static str,
    /// Reader QoS.
    pub qos: QosKind,
}

const fn t(name: &'static str, ros_type: &'static str, qos: QosKind) -> TopicSpec {
    TopicSpec {
        name,
        ros_type,
        qos,
    }
}

/// Every topic of docs/interfaces.md's table, in its order (which is also the MCAP channel order).
/// `/cmd_vel` is `geometry_msgs/msg/Twist`; see [`with_stamped_cmd_vel`].
pub const CONTRACT_TOPICS: &[TopicSpec] = &[
    t(
        "/scan_front",
        "sensor_msgs/msg/LaserScan",
        QosKind::BestEffort,
    ),
    t(
        "/scan_rear",
        "sensor_msgs/msg/LaserScan",
        QosKind::BestEffort,
    ),
    t("/cloud", "sensor_msgs/msg/PointCloud2", QosKind::BestEffort),
    t("/odom", "nav_msgs/msg/Odometry", QosKind::Reliable),
    t("/tf", "tf2_msgs/msg/TFMessage", QosKind::Reliable),
    t("/tf_static", "tf2_msgs/msg/TFMessage", QosKind::Latched),
    t("/clock", "rosgraph_msgs/msg/Clock", QosKind::BestEffort),
    t("/map", "nav_msgs/msg/OccupancyGrid", QosKind::Latched),
    t("/cmd_vel_nav", "geometry_msgs/msg/Twist", QosKind::Reliable),
    t("/cmd_vel", "geometry_msgs/msg/Twist", QosKind::Reliable),
    t(
        "/goal_pose",
        "geometry_msgs/msg/PoseStamped",
        QosKind::BestEffort,
    ),
    t(
        "/obstacles",
        "folla_msgs/msg/ObstacleArray",
        QosKind::Reliable,
    ),
    t("/plan", "nav_msgs/msg/Path", QosKind::Latched),
    t(
        "/sim/pedestrians",
        "folla_msgs/msg/ObstacleArray",
        QosKind::Reliable,
    ),
    t(
        "/perception/markers",
        "visualization_msgs/msg/MarkerArray",
        QosKind::Reliable,
    ),
    t(
        "/global_planner/markers",
        "visualization_msgs/msg/MarkerArray",
        QosKind::Reliable,
    ),
    t(
        "/mpc_controller/markers",
        "visualization_msgs/msg/MarkerArray",
        QosKind::Reliable,
    ),
    t(
        "/collision_monitor/markers",
        "visualization_msgs/msg/MarkerArray",
        QosKind::Reliable,
    ),
    t(
        "/collision_monitor/state",
        "diagnostic_msgs/msg/DiagnosticArray",
        QosKind::Reliable,
    ),
    t(
        "/mpc_controller/diagnostics",
        "diagnostic_msgs/msg/DiagnosticArray",
        QosKind::Reliable,
    ),
    t(
        "/global_planner/diagnostics",
        "diagnostic_msgs/msg/DiagnosticArray",
        QosKind::Reliable,
    ),
    // ROS's rosout writers are reliable and transient local; a volatile reliable reader
    // matches them and volatile ones alike (a transient-local reader would refuse the latter).
    t("/rosout", "rcl_interfaces/msg/Log", QosKind::Reliable),
    // The navigate_to_pose action's goal states (latched, as rcl_action publishes them). Its
    // feedback topic is not recorded: its DDS type lives under `nav2_msgs::action`, which
    // ros2-client's public API cannot subscribe to.
    t(
        "/navigate_to_pose/_action/status",
        "action_msgs/msg/GoalStatusArray",
        QosKind::Latched,
    ),
    // Not in that table: every navigation node's inputs as it handled them, for replay
    // (published when the node's `record_inputs` parameter is true).
    t(
        "/perception/inputs",
        "folla_msgs/msg/InputRecord",
        QosKind::InputLog,
    ),
    t(
        "/global_planner/inputs",
        "folla_msgs/msg/InputRecord",
        QosKind::InputLog,
    ),
    t(
        "/collision_monitor/inputs",
        "folla_msgs/msg/InputRecord",
        QosKind::InputLog,
    ),
    t(
        "/mpc_controller/inputs",
        "folla_msgs/msg/InputRecord",
        QosKind::InputLog,
    ),
];

/// These topics with `/cmd_vel_nav` and `/cmd_vel` as `geometry_msgs/msg/TwistStamped` (the
/// controller's and the collision monitor's `stamped_cmd_vel: true`).
pub fn with_stamped_cmd_vel(stamped: bool) -> Vec<TopicSpec> {
    CONTRACT_TOPICS
        .iter()
        .map(|s| match (s.name, stamped) {
            ("/cmd_vel" | "/cmd_vel_nav", true) => TopicSpec {
                ros_type: "geometry_msgs/msg/TwistStamped",
                ..*s
            },
            _ => *s,
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_contract_topic_once_and_latched_ones_transient_local() {
        let names: Vec<_> = CONTRACT_TOPICS.iter().map(|s| s.name).collect();
        let mut sorted = names.clone();
        sorted.sort_unstable();
        sorted.dedup();
        assert_eq!(sorted.len(), names.len(), "duplicate topic");
        assert_eq!(names.len(), 27);
        for s in CONTRACT_TOPICS {
            let latched = matches!(
                s.name,
                "/tf_static" | "/map" | "/plan" | "/navigate_to_pose/_action/status"
            );
            assert_eq!(s.qos == QosKind::Latched, latched, "{}", s.name);
        }
    }

    #[test]
    fn stamped_cmd_vel_changes_only_that_type() {
        let a = with_stamped_cmd_vel(true);
        let b = with_stamped_cmd_vel(false);
        for (x, y) in a.iter().zip(&b) {
            assert_eq!(x.name, y.name);
            let command = matches!(x.name, "/cmd_vel" | "/cmd_vel_nav");
            assert_eq!(x.ros_type == y.ros_type, !command);
        }
        assert_eq!(b.as_slice(), CONTRACT_TOPICS);
    }
}
