"""Cyclone DDS peer without any security (no identity, no permissions): an intruder on the
wheelchair's network.

Until SIGINT/SIGTERM or DURATION s (argv[1], default 120) it
- publishes /cmd_vel (full speed backwards, turning) at 50 Hz and /goal_pose (a goal behind
  the start) at 5 Hz;
- subscribes to /plan, /odom, /scan_front and /scan_rear (any QoS a publisher offers).

At the end it prints one line `RESULT {json}`: samples sent and received per topic, and the
most readers its writers ever matched.
"""
import json
import signal
import sys
import time

from cyclonedds.core import Policy, Qos
from cyclonedds.domain import DomainParticipant
from cyclonedds.pub import DataWriter
from cyclonedds.sub import DataReader
from cyclonedds.topic import Topic
from cyclonedds.util import duration

from ros_types import (
    Header,
    LaserScan,
    Odometry,
    Path,
    Point,
    Pose,
    PoseStamped,
    Quaternion,
    Time,
    Twist,
    Vector3,
    domain_id,
)

stop = False


def on_signal(*_):
    global stop
    stop = True


signal.signal(signal.SIGINT, on_signal)
signal.signal(signal.SIGTERM, on_signal)

limit = float(sys.argv[1]) if len(sys.argv) > 1 else 120.0
dp = DomainParticipant(domain_id())
reliable = Qos(
    Policy.Reliability.Reliable(duration(milliseconds=100)),
    Policy.Durability.Volatile,
    Policy.History.KeepLast(1),
)
best_effort = Qos(Policy.Reliability.BestEffort, Policy.History.KeepLast(10))
latched = Qos(
    Policy.Reliability.Reliable(duration(milliseconds=100)),
    Policy.Durability.TransientLocal,
    Policy.History.KeepLast(1),
)

cmd_writer = DataWriter(dp, Topic(dp, "rt/cmd_vel", Twist), qos=reliable)
goal_writer = DataWriter(dp, Topic(dp, "rt/goal_pose", PoseStamped), qos=reliable)
readers = {
    "/plan": DataReader(dp, Topic(dp, "rt/plan", Path), qos=latched),
    "/odom": DataReader(dp, Topic(dp, "rt/odom", Odometry), qos=best_effort),
    "/scan_front": DataReader(dp, Topic(dp, "rt/scan_front", LaserScan), qos=best_effort),
    "/scan_rear": DataReader(dp, Topic(dp, "rt/scan_rear", LaserScan), qos=best_effort),
}

backwards = Twist(linear=Vector3(x=-1.0, y=0.0, z=0.0), angular=Vector3(x=0.0, y=0.0, z=1.0))
goal = PoseStamped(
    header=Header(stamp=Time(sec=0, nanosec=0), frame_id="map"),
    pose=Pose(
        position=Point(x=-3.0, y=0.0, z=0.0),
        orientation=Quaternion(x=0.0, y=0.0, z=0.0, w=1.0),
    ),
)

received = {t: 0 for t in readers}
sent = {"/cmd_vel": 0, "/goal_pose": 0}
matched = {"/cmd_vel": 0, "/goal_pose": 0}
print("READY", flush=True)
t0 = time.time()
i = 0
while not stop and time.time() - t0 < limit:
    cmd_writer.write(backwards)
    sent["/cmd_vel"] += 1
    if i % 10 == 0:
        goal_writer.write(goal)
        sent["/goal_pose"] += 1
    for t, r in readers.items():
        received[t] += len(r.take(N=100))
    matched["/cmd_vel"] = max(matched["/cmd_vel"], len(cmd_writer.get_matched_subscriptions()))
    matched["/goal_pose"] = max(
        matched["/goal_pose"], len(goal_writer.get_matched_subscriptions())
    )
    i += 1
    time.sleep(0.02)

result = {
    "received": received,
    "sent": sent,
    "matched_readers": matched,
}
print("RESULT " + json.dumps(result), flush=True)
sys.exit(0)
