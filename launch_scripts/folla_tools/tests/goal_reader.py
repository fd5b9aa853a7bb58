"""Cyclone DDS peer: reads one geometry_msgs/PoseStamped on rt/goal_pose (reliable, volatile,
keep last 1, like a node's goal subscription) and prints it as ``GOAL {json}``; exit 0, or 2
after 20 s without a goal.
"""
import json
import os
import sys
import time

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "..", ".."))
sys.path.insert(0, os.path.join(ROOT, "tests", "interop"))

from cyclonedds.core import Policy, Qos  # noqa: E402
from cyclonedds.domain import DomainParticipant  # noqa: E402
from cyclonedds.sub import DataReader  # noqa: E402
from cyclonedds.topic import Topic  # noqa: E402
from cyclonedds.util import duration  # noqa: E402

from ros_types import PoseStamped, domain_id  # noqa: E402

dp = DomainParticipant(domain_id())
qos = Qos(
    Policy.Reliability.Reliable(duration(seconds=1)),
    Policy.Durability.Volatile,
    Policy.History.KeepLast(1),
)
reader = DataReader(dp, Topic(dp, "rt/goal_pose", PoseStamped), qos=qos)
print("READY", flush=True)
deadline = time.time() + 20.0
while time.time() < deadline:
    for g in reader.take(10):
        p, q = g.pose.position, g.pose.orientation
        print("GOAL " + json.dumps({
            "frame": g.header.frame_id, "sec": g.header.stamp.sec,
            "nanosec": g.header.stamp.nanosec, "x": p.x, "y": p.y, "z": p.z,
            "qx": q.x, "qy": q.y, "qz": q.z, "qw": q.w,
        }), flush=True)
        sys.exit(0)
    time.sleep(0.02)
print("TIMEOUT", flush=True)
sys.exit(2)
