// The peer's subcommands, each what a ROS 2 command-line tool does on rmw_fastrtps.
#pragma once

#include <string>
#include <vector>

namespace folla_peer {

/// `version`: the Fast DDS and Fast CDR versions this peer was built with.
int cmd_version();
/// `pub-goal X Y YAW [TIMEOUT]`: `ros2 topic pub --once /goal_pose geometry_msgs/msg/PoseStamped`.
int cmd_pub_goal(const std::vector<std::string>& args);
/// `echo TOPIC COUNT [TIMEOUT]`: `ros2 topic echo TOPIC` for /plan, /cmd_vel, /obstacles, /odom.
int cmd_echo(const std::vector<std::string>& args);
/// `call-replan REASON TRACKING_ERROR [TIMEOUT]`: `ros2 service call /replan folla_msgs/srv/Replan`.
int cmd_call_replan(const std::vector<std::string>& args);
/// `navigate X Y YAW [TIMEOUT] [--cancel-after S]`: `ros2 action send_goal --feedback
/// /navigate_to_pose nav2_msgs/action/NavigateToPose`.
int cmd_navigate(const std::vector<std::string>& args);

}  // namespace folla_peer
