"""Cyclone DDS peer: writes geometry_msgs/PoseStamped on rt/goal_pose every 0.2 s (reliable,
volatile, keep last 1, like `ros2 topic pub`) until SIGINT/SIGTERM or 30 s.

The goal: frame map, stamp 42 s + 500 ns, position (7, 2, 0), orientation (0, 0, 0.6, 0.8)
(yaw 2·atan2(0.6, 0.8); literal values so both sides compare exactly).
"""
import signal
import sys
import time

from cyclonedds.core import Policy, Qos
from cyclonedds.domain import DomainParticipant
from cyclonedds.pub import DataWriter
from cyclonedds.topic import Topic
from cyclonedds.util import duration

from ros_types import Header, Point, Pose, PoseStamped, Quaternion, Time, domain_id

stop = False


def on_signal(*_):
    global stop
    stop = True


signal.signal(signal.SIGINT, on_signal)
signal.signal(signal.SIGTERM, on_signal)

dp = DomainParticipant(domain_id())
topic = Topic(dp, "rt/goal_pose", PoseStamped)
qos = Qos(
    Policy.Reliability.Reliable(duration(milliseconds=100)),
    Policy.Durability.Volatile,
    Policy.History.KeepLast(1),
)
writer = DataWriter(dp, topic, qos=qos)
goal = PoseStamped(
    header=Header(stamp=Time(sec=42, nanosec=500), frame_id="map"),
    pose=Pose(
        position=Point(x=7.0, y=2.0, z=0.0),
        orientation=Quaternion(x=0.0, y=0.0, z=0.6, w=0.8),
    ),
)
print("READY", flush=True)
n = 0
t0 = time.time()
while not stop and time.time() - t0 < 30.0:
    writer.write(goal)
    n += 1
    time.sleep(0.2)
print(f"WROTE {n}", flush=True)
sys.exit(0)
