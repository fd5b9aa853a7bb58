"""Writes the ros2msg definitions (message text with its dependencies, the format MCAP's
`ros2msg` schema encoding and `ros2 bag` use) of every type folla records, one file per type.

Run: .venv/bin/python launch_scripts/folla_run/tools/make_msgdefs.py
The output is committed (msgdefs/*.msg), so recording needs no Python; rosbags generates the
text, so it is independent of our own serializer.
"""

from pathlib import Path

from rosbags.typesys import Stores, get_typestore, get_types_from_msg

HERE = Path(__file__).resolve().parent.parent
ROOT = HERE.parent.parent
FOLLA_MSGS = ROOT / "msgs" / "ros" / "folla_msgs"

TYPES = [
    "sensor_msgs/msg/LaserScan",
    "sensor_msgs/msg/PointCloud2",
    "nav_msgs/msg/Odometry",
    "nav_msgs/msg/OccupancyGrid",
    "nav_msgs/msg/Path",
    "tf2_msgs/msg/TFMessage",
    "rosgraph_msgs/msg/Clock",
    "geometry_msgs/msg/Twist",
    "geometry_msgs/msg/TwistStamped",
    "geometry_msgs/msg/PoseStamped",
    "visualization_msgs/msg/MarkerArray",
    "rcl_interfaces/msg/Log",
    "diagnostic_msgs/msg/DiagnosticArray",
    "folla_msgs/msg/Obstacle",
    "folla_msgs/msg/ObstacleArray",
    "folla_msgs/msg/InputRecord",
    "action_msgs/msg/GoalStatusArray",
]


def main() -> None:
    store = get_typestore(Stores.ROS2_JAZZY)
    add = {}
    for name in ("Obstacle", "ObstacleArray", "InputRecord"):
        text = (FOLLA_MSGS / "msg" / f"{name}.msg").read_text()
        add.update(get_types_from_msg(text, f"folla_msgs/msg/{name}"))
    store.register(add)
    out = HERE / "msgdefs"
    out.mkdir(exist_ok=True)
    for t in TYPES:
        text, _ = store.generate_msgdef(t, ros_version=2)
        (out / (t.replace("/", "__") + ".msg")).write_text(text)
        print(f"wrote {t}")


if __name__ == "__main__":
    main()
