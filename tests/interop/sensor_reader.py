"""Cyclone DDS peer: checks a Rust node's sensor output value by value.

- rt/scan_front, sensor_msgs/LaserScan: 811 beams, ranges/intensities as in ros_types;
- rt/cloud, sensor_msgs/PointCloud2: POINTS points (argv[1], default 2000), fields
  x,y,z,intensity float32 at 0,4,8,12, point data as in ros_types;
- rt/tf_static, tf2_msgs/TFMessage: a reader that joins *after* the other two have data
  (and at least 1 s after the talker published its only tf_static sample), transient local,
  must still get the three static transforms.

Prints `OK <topic> ...` per check and exits 0 when all pass; `BAD ...` and exit 1 on a wrong
value; exit 2 on timeout (20 s).
"""
import math
import sys
import time

import numpy as np
from cyclonedds.core import Policy, Qos
from cyclonedds.domain import DomainParticipant
from cyclonedds.sub import DataReader
from cyclonedds.topic import Topic
from cyclonedds.util import duration

from ros_types import (LaserScan, PointCloud2, TFMessage, cloud_points, domain_id,
                       scan_intensities, scan_ranges)

POINTS = int(sys.argv[1]) if len(sys.argv) > 1 else 2000
DEADLINE = time.time() + 20.0


def bad(msg):
    print("BAD " + msg, flush=True)
    sys.exit(1)


def first_sample(reader):
    while time.time() < DEADLINE:
        samples = reader.take(10)
        if samples:
            return samples[-1]
        time.sleep(0.02)
    print("TIMEOUT waiting for " + reader.topic.name, flush=True)
    sys.exit(2)


dp = DomainParticipant(domain_id())
reliable = Qos(
    Policy.Reliability.Reliable(duration(seconds=1)),
    Policy.Durability.Volatile,
    Policy.History.KeepLast(5),
)
scan_reader = DataReader(dp, Topic(dp, "rt/scan_front", LaserScan), qos=reliable)
cloud_reader = DataReader(dp, Topic(dp, "rt/cloud", PointCloud2), qos=reliable)
print("READY", flush=True)

scan = first_sample(scan_reader)
if scan.header.frame_id != "laser_front" or scan.header.stamp.sec != 7:
    bad(f"scan header {scan.header}")
if len(scan.ranges) != 811 or len(scan.intensities) != 811:
    bad(f"scan has {len(scan.ranges)} ranges, {len(scan.intensities)} intensities")
if not np.array_equal(np.array(scan.ranges, dtype=np.float32), scan_ranges(811)):
    bad("scan ranges differ")
if not np.array_equal(np.array(scan.intensities, dtype=np.float32), scan_intensities(811)):
    bad("scan intensities differ")
if abs(scan.angle_min - math.radians(-135)) > 1e-6 or abs(scan.range_max - 10.0) > 1e-6:
    bad(f"scan angles/limits {scan.angle_min} {scan.range_max}")
print(f"OK scan_front ranges={len(scan.ranges)}", flush=True)

cloud = first_sample(cloud_reader)
fields = [(f.name, f.offset, f.datatype, f.count) for f in cloud.fields]
if fields != [("x", 0, 7, 1), ("y", 4, 7, 1), ("z", 8, 7, 1), ("intensity", 12, 7, 1)]:
    bad(f"cloud fields {fields}")
if (cloud.width, cloud.height, cloud.point_step, cloud.row_step) != (POINTS, 1, 16, 16 * POINTS):
    bad(f"cloud layout {cloud.width} {cloud.height} {cloud.point_step} {cloud.row_step}")
if cloud.is_bigendian or not cloud.is_dense:
    bad("cloud flags")
data = np.frombuffer(bytes(cloud.data), dtype="<f4").reshape(-1, 4)
if data.shape[0] != POINTS or not np.array_equal(data, cloud_points(POINTS)):
    bad("cloud points differ")
print(f"OK cloud points={POINTS} bytes={len(cloud.data)}", flush=True)

# Join late: the talker published /tf_static once, before we even saw a scan.
time.sleep(1.0)
latched = Qos(
    Policy.Reliability.Reliable(duration(seconds=1)),
    Policy.Durability.TransientLocal,
    Policy.History.KeepLast(1),
)
tf_reader = DataReader(dp, Topic(dp, "rt/tf_static", TFMessage), qos=latched)
tf = first_sample(tf_reader)
got = {(t.header.frame_id, t.child_frame_id): t for t in tf.transforms}
want = {
    ("map", "odom"): (0.0, 0.0, 0.0),
    ("base_link", "laser_front"): (0.45, 0.30, math.radians(45)),
    ("base_link", "laser_rear"): (-0.45, -0.30, math.radians(-135)),
}
if set(got) != set(want):
    bad(f"tf_static edges {sorted(got)}")
for key, (x, y, yaw) in want.items():
    t = got[key]
    tr, q = t.transform.translation, t.transform.rotation
    if t.header.stamp.sec != 100 or t.header.stamp.nanosec != 5:
        bad(f"tf_static stamp {t.header.stamp}")
    if abs(tr.x - x) > 1e-12 or abs(tr.y - y) > 1e-12 or tr.z != 0.0:
        bad(f"tf_static {key} translation {tr}")
    if abs(q.z - math.sin(yaw / 2)) > 1e-12 or abs(q.w - math.cos(yaw / 2)) > 1e-12:
        bad(f"tf_static {key} rotation {q}")
print(f"OK tf_static transforms={len(tf.transforms)} (late joiner)", flush=True)
sys.exit(0)
