"""Cyclone DDS peer of the folla_perception node's DDS test (nodes/perception/tests/dds.rs).

Run inside one private network namespace with the node, which must be started with
``-p use_sim_time:=true -p cloud_topics:=[/cloud] -p publish_coast_time:=0.6``:

    .venv/bin/python tests/dds/perception_check.py

This peer is the whole world of the node. It publishes ``/clock`` (sim time from 1000 s),
``/tf_static`` (map→odom, base_link→laser_front, base_link→laser_rear; map→odom is not the
identity, so the whole chain is exercised), ``/tf`` (odom→base_link), a ``/map`` of a 10 × 10 m
room, and at 15 Hz:

- ``/scan_front``: 811 beams ray-cast against the room's walls and a walking pedestrian
  (radius 0.30 m, from (2.5, 7.5) at (0.20, 0.03) m/s in map), noise σ 0.01 m (seeded);
  beams 0–4 are +inf and beam 810 is −inf in every scan (REP-117 "no return" / "too close",
  normal readings that must not be warned about);
- ``/scan_rear``: the rear lidar's view of the walls;
- ``/cloud``: a standing person at (7.0, 3.0), seen only in this PointCloud2 (x, y, z,
  intensity float32, frame laser_rear), so /obstacles proves that clouds are used too.

After a warm-up (both people tracked for 1 s), phases of sim time follow; in each bad phase the
good streams go on and one kind of bad message is added (or, for ``nan_ranges``, the front
scans themselves carry NaN and negative ranges):

    good, nan_ranges, count_mismatch, cloud_without_xy, cloud_bad_length, unknown_frame,
    stale_stamp, future_stamp, good_after

For every phase it prints one line ``PHASE {json}``: the bad messages sent, the /obstacles
messages received whose stamp falls in the phase, in how many the walking pedestrian and the
standing person were found (nearest obstacle within 0.3 m), the worst position and velocity
errors against the truth at each message's stamp, the obstacles that were neither (ghosts),
the ids seen and whether every message was in frame ``map`` (for ``nan_ranges`` also the
NaN and negative ranges of one scan, which the node's warning must report). The Rust test asserts on these
lines and on the node's stderr. Exit code 0 unless the peer itself failed.
"""
import json
import math
import os
import sys
import time

import numpy as np
from cyclonedds.core import Policy, Qos
from cyclonedds.domain import DomainParticipant
from cyclonedds.pub import DataWriter
from cyclonedds.sub import DataReader
from cyclonedds.topic import Topic

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "interop"))
from ros_types import (  # noqa: E402
    Clock,
    Header,
    LaserScan,
    MapMetaData,
    ObstacleArray,
    OccupancyGrid,
    Point,
    PointCloud2,
    PointField,
    Pose,
    TFMessage,
    Time,
    Transform,
    TransformStamped,
    Vector3,
    domain_id,
)
from peer_checks import quat, secs  # noqa: E402


RATE = 15.0
T0 = 1000.0  # sim time of the first tick, s
ROOM = (0.0, 0.0, 10.0, 10.0)
RES = 0.05
# Poses (x, y, yaw) of the tf tree.
MAP_T_ODOM = (0.5, -0.3, 0.1)
ODOM_T_BASE = (1.5, 5.4, 0.2)
BASE_T_FRONT = (0.45, 0.30, math.radians(45.0))
BASE_T_REAR = (-0.45, -0.30, math.radians(-135.0))
# TiM561.
BEAMS = 811
ANGLE_MIN = math.radians(-135.0)
ANGLE_INC = math.radians(270.0 / 810.0)
RANGE_MIN, RANGE_MAX = 0.05, 10.0
NOISE = 0.01
BODY = 0.30
WALKER_P0 = np.array([2.5, 7.5])
WALKER_V = np.array([0.20, 0.03])
STANDING = np.array([7.0, 3.0])

PHASES = [
    ("good", 1.5),
    ("nan_ranges", 2.5),
    ("count_mismatch", 1.5),
    ("cloud_without_xy", 1.5),
    ("cloud_bad_length", 1.5),
    ("unknown_frame", 1.5),
    ("stale_stamp", 1.5),
    ("future_stamp", 1.5),
    ("good_after", 1.0),
]
WARMUP_MAX_WALL = 25.0  # s of wall time to see both people tracked for 1 s


def compose(a, b):
    x, y, th = a
    c, s = math.cos(th), math.sin(th)
    return (x + c * b[0] - s * b[1], y + s * b[0] + c * b[1], th + b[2])


MAP_T_BASE = compose(MAP_T_ODOM, ODOM_T_BASE)
MAP_T_FRONT = compose(MAP_T_BASE, BASE_T_FRONT)
MAP_T_REAR = compose(MAP_T_BASE, BASE_T_REAR)


def stamp(t):
    ns = int(round(t * 1e9))
    return Time(ns // 1_000_000_000, ns % 1_000_000_000)


def tfs(parent, child, pose, t):
    return TransformStamped(Header(stamp(t), parent), child,
                            Transform(Vector3(pose[0], pose[1], 0.0), quat(pose[2])))


def walker(t):
    return WALKER_P0 + WALKER_V * (t - T0)


def ray_cast(sensor, circles):
    """Ranges of the 811 beams of a sensor at pose `sensor` (map) against the room and circles."""
    x, y, th = sensor
    a = th + ANGLE_MIN + np.arange(BEAMS) * ANGLE_INC
    c, s = np.cos(a), np.sin(a)
    x0, y0, x1, y1 = ROOM
    with np.errstate(divide="ignore", invalid="ignore"):
        tx = np.where(c > 1e-12, (x1 - x) / c, np.where(c < -1e-12, (x0 - x) / c, np.inf))
        ty = np.where(s > 1e-12, (y1 - y) / s, np.where(s < -1e-12, (y0 - y) / s, np.inf))
    d = np.minimum(tx, ty)
    for centre, r in circles:
        ox, oy = x - centre[0], y - centre[1]
        b = c * ox + s * oy
        disc = b * b - (ox * ox + oy * oy - r * r)
        hit = disc >= 0
        t = np.where(hit, -b - np.sqrt(np.where(hit, disc, 0.0)), np.inf)
        d = np.where((t > 0) & (t < d), t, d)
    return d


def to_ranges(d, rng):
    noisy = d + rng.normal(0.0, NOISE, d.shape)
    r = np.where(d > RANGE_MAX, np.inf, np.clip(noisy, RANGE_MIN, RANGE_MAX - 1e-3))
    return r.astype(np.float32)


def scan_msg(t, frame, ranges, n_angles=BEAMS):
    return LaserScan(Header(stamp(t), frame), np.float32(ANGLE_MIN),
                     np.float32(ANGLE_MIN + (n_angles - 1) * ANGLE_INC), np.float32(ANGLE_INC),
                     np.float32(1.0 / (RATE * 1080.0)), np.float32(1.0 / RATE),
                     np.float32(RANGE_MIN), np.float32(RANGE_MAX),
                     [float(v) for v in ranges], [])


XYZI = [PointField("x", 0, 7, 1), PointField("y", 4, 7, 1), PointField("z", 8, 7, 1),
        PointField("intensity", 12, 7, 1)]


def standing_points_in_rear(rng):
    """The visible half of the standing person, as the rear sensor sees it, in laser_rear."""
    sx, sy, sth = MAP_T_REAR
    towards = math.atan2(sy - STANDING[1], sx - STANDING[0])
    phi = towards + np.radians(np.linspace(-80.0, 80.0, 33))
    r = BODY + rng.normal(0.0, NOISE, phi.shape)
    px = STANDING[0] + r * np.cos(phi) - sx
    py = STANDING[1] + r * np.sin(phi) - sy
    c, s = math.cos(-sth), math.sin(-sth)
    return np.stack([c * px - s * py, s * px + c * py], axis=1)


def cloud_msg(t, xy, fields=XYZI, cut=0):
    n = len(xy)
    pts = np.zeros((n, 4), dtype="<f4")
    pts[:, :2] = xy
    pts[:, 3] = 100.0
    data = pts.tobytes()
    if cut:
        data = data[:-cut]
    return PointCloud2(Header(stamp(t), "laser_rear"), 1, n, fields, False, 16, 16 * n,
                       data, True)


def main():
    dp = DomainParticipant(domain_id())
    reliable = Policy.Reliability.Reliable(max_blocking_time=1_000_000_000)
    best_effort = Policy.Reliability.BestEffort
    volatile = Policy.Durability.Volatile
    latched = Qos(reliable, Policy.Durability.TransientLocal, Policy.History.KeepLast(1))
    sensor = Qos(reliable, volatile, Policy.History.KeepLast(5))

    def writer(name, typ, qos):
        return DataWriter(dp, Topic(dp, name, typ), qos=qos)

    clock_w = writer("rt/clock", Clock, Qos(best_effort, volatile, Policy.History.KeepLast(1)))
    tfs_w = writer("rt/tf_static", TFMessage, latched)
    tf_w = writer("rt/tf", TFMessage, Qos(reliable, volatile, Policy.History.KeepLast(100)))
    map_w = writer("rt/map", OccupancyGrid, latched)
    front_w = writer("rt/scan_front", LaserScan, sensor)
    rear_w = writer("rt/scan_rear", LaserScan, sensor)
    cloud_w = writer("rt/cloud", PointCloud2, sensor)
    obs_r = DataReader(dp, Topic(dp, "rt/obstacles", ObstacleArray),
                       qos=Qos(reliable, volatile, Policy.History.KeepLast(200)))

    # Latched: the node gets them whenever it matches.
    tfs_w.write(TFMessage([
        tfs("map", "odom", MAP_T_ODOM, 0.0),
        tfs("base_link", "laser_front", BASE_T_FRONT, 0.0),
        tfs("base_link", "laser_rear", BASE_T_REAR, 0.0),
    ]))
    ox, oy = ROOM[0] - 2 * RES, ROOM[1] - 2 * RES
    w = int(round((ROOM[2] - ROOM[0]) / RES)) + 4
    h = int(round((ROOM[3] - ROOM[1]) / RES)) + 4
    cx = ox + (np.arange(w) + 0.5) * RES
    cy = oy + (np.arange(h) + 0.5) * RES
    gx, gy = np.meshgrid(cx, cy)
    wall = (gx < ROOM[0] + RES) | (gx > ROOM[2] - RES) | (gy < ROOM[1] + RES) | (gy > ROOM[3] - RES)
    grid = np.where(wall, 100, 0).astype(np.int8).ravel()
    map_w.write(OccupancyGrid(Header(stamp(T0), "map"),
                              MapMetaData(stamp(T0), RES, w, h, Pose(Point(ox, oy, 0.0), quat(0.0))),
                              [int(v) for v in grid]))

    rng = np.random.default_rng(7)
    invalid = {}  # NaN and negative ranges in one nan_ranges front scan
    received = []  # (stamp, ObstacleArray)

    def drain():
        for m in obs_r.take(N=200):
            received.append((secs(m.header.stamp), m))

    def tick(t, phase):
        """One 1/15 s step of the world at sim time t; returns the bad messages sent."""
        clock_w.write(Clock(stamp(t)))
        tf_w.write(TFMessage([tfs("odom", "base_link", ODOM_T_BASE, t)]))
        front = to_ranges(ray_cast(MAP_T_FRONT, [(walker(t), BODY)]), rng)
        front[:5] = np.inf
        front[-1] = -np.inf
        bad = 0
        if phase == "nan_ranges":
            k = np.arange(BEAMS)
            front[(k % 4 == 1) & (k > 4)] = np.nan
            front[(k % 4 == 3) & (k < BEAMS - 1)] = -1.5
            invalid["nan"] = int(np.isnan(front).sum())
            invalid["negative"] = int((front < 0).sum() - np.isneginf(front).sum())
            bad = 1
        front_w.write(scan_msg(t, "laser_front", front))
        good_rear = to_ranges(ray_cast(MAP_T_REAR, []), rng)
        rear_w.write(scan_msg(t, "laser_rear", good_rear))
        cloud_w.write(cloud_msg(t, standing_points_in_rear(rng)))
        if phase == "count_mismatch":
            rear_w.write(scan_msg(t, "laser_rear", good_rear[:700]))
            bad = 1
        elif phase == "cloud_without_xy":
            fields = [PointField("a", 0, 7, 1), PointField("b", 4, 7, 1),
                      PointField("z", 8, 7, 1), PointField("intensity", 12, 7, 1)]
            cloud_w.write(cloud_msg(t, standing_points_in_rear(rng), fields=fields))
            bad = 1
        elif phase == "cloud_bad_length":
            cloud_w.write(cloud_msg(t, standing_points_in_rear(rng), cut=10))
            bad = 1
        elif phase == "unknown_frame":
            rear_w.write(scan_msg(t, "laser_ghost", good_rear))
            bad = 1
        elif phase == "stale_stamp":
            rear_w.write(scan_msg(t - 30.0, "laser_rear", good_rear))
            bad = 1
        elif phase == "future_stamp":
            rear_w.write(scan_msg(t + 30.0, "laser_rear", good_rear))
            bad = 1
        return bad

    start = [time.monotonic()]
    k = 0

    def pace():
        # Sim time runs with wall time: tick k is due k/15 s after the start. When this peer
        # falls behind (a loaded machine), sim time waits instead of catching up in a burst
        # that would overflow the node's keep-last-5 sensor queues.
        delay = start[0] + k / RATE - time.monotonic()
        if delay > 0:
            time.sleep(delay)
        elif delay < -1.0 / RATE:
            start[0] -= delay

    t_wall0 = time.monotonic()
    # Warm-up: good data until both people have been tracked, with stable ids, for 1 s.
    first_seen = {}
    warm_ok = False
    while time.monotonic() - t_wall0 < WARMUP_MAX_WALL:
        t = T0 + k / RATE
        tick(t, "warmup")
        k += 1
        pace()
        drain()
        for st, m in received[-5:]:
            for name, truth in (("walker", walker(st)), ("standing", STANDING)):
                near = [o for o in m.obstacles
                        if math.hypot(o.position.x - truth[0], o.position.y - truth[1]) < 0.3]
                if near:
                    first_seen.setdefault((name, near[0].id), st)
        seen = {name for (name, _), st in first_seen.items() if t - st >= 1.0}
        if seen == {"walker", "standing"}:
            warm_ok = True
            break
    print("WARMUP " + json.dumps({"ok": warm_ok, "wall_s": round(time.monotonic() - t_wall0, 2),
                                  "sim_s": round(k / RATE, 2), "messages": len(received)}),
          flush=True)
    if not warm_ok:
        return 0

    bounds = []
    sent = {}
    for name, dur in PHASES:
        t_begin = T0 + k / RATE
        n = int(round(dur * RATE))
        sent[name] = 0
        for _ in range(n):
            sent[name] += tick(T0 + k / RATE, name)
            k += 1
            pace()
            drain()
        bounds.append((name, t_begin, T0 + k / RATE, n))
    # Let the last messages arrive (clock and tf keep going, no more scans).
    t_end = time.monotonic() + 1.0
    while time.monotonic() < t_end:
        drain()
        time.sleep(0.05)

    for name, t_begin, t_end, ticks in bounds:
        msgs = [m for st, m in received if t_begin <= st < t_end]
        found = {"walker": 0, "standing": 0}
        worst = {"walker_pos": 0.0, "walker_vel": 0.0, "standing_pos": 0.0, "standing_vel": 0.0}
        ghosts, ids, frames_ok = 0, set(), True
        for m in msgs:
            st = secs(m.header.stamp)
            frames_ok &= m.header.frame_id == "map"
            used = set()
            for who, truth, v in (("walker", walker(st), WALKER_V),
                                  ("standing", STANDING, np.zeros(2))):
                best = None
                for i, o in enumerate(m.obstacles):
                    d = math.hypot(o.position.x - truth[0], o.position.y - truth[1])
                    if d < 0.3 and (best is None or d < best[0]):
                        best = (d, i, o)
                if best is None:
                    continue
                d, i, o = best
                used.add(i)
                found[who] += 1
                ids.add(f"{who}:{o.id}")
                worst[who + "_pos"] = max(worst[who + "_pos"], d)
                ev = math.hypot(o.velocity.x - v[0], o.velocity.y - v[1])
                worst[who + "_vel"] = max(worst[who + "_vel"], ev)
            ghosts += len(m.obstacles) - len(used)
        line = {"phase": name, "ticks": ticks, "bad_sent": sent[name], "messages": len(msgs),
                "walker_found": found["walker"], "standing_found": found["standing"],
                "ghosts": ghosts, "ids": sorted(ids), "frames_ok": bool(frames_ok)}
        line.update({k2: round(v2, 4) for k2, v2 in worst.items()})
        if name == "nan_ranges":
            line.update(invalid)
        print("PHASE " + json.dumps(line), flush=True)
    print("DONE", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
