"""DDS check of the folla_sim node, run inside a private network namespace:

    launch_scripts/netns .venv/bin/python sim_bridge/tests/dds/check_sim_dds.py PATH/TO/folla_sim

A Cyclone DDS peer publishes /cmd_vel (0.3 m/s, 0.2 rad/s) for 3 s and reads /odom, /tf,
/tf_static, /map and /scan_front. Checks: the odometry follows the commanded arc within 2 cm,
the watchdog stops the chair after the commands end, the scans are well formed and see the
walls where they are, a NaN command is ignored with a warning, and SIGINT writes report.json.
Prints one line per check and a closing 'N passed, M failed'; exit code 1 on any failure.
"""
import json
import math
import os
import signal
import subprocess
import sys
import tempfile
import time

from cyclonedds.core import Policy, Qos
from cyclonedds.domain import DomainParticipant
from cyclonedds.pub import DataWriter
from cyclonedds.sub import DataReader
from cyclonedds.topic import Topic

# The message types both DDS checks use live in one place: tests/interop/ros_types.py.
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "..", "tests", "interop"))
from ros_types import LaserScan, OccupancyGrid, Odometry, TFMessage, Twist, Vector3  # noqa: E402


SCENARIO = """\
name: dds_check
description: empty 10 x 10 m room for the DDS check
world:
  bounds: [0.0, 0.0, 10.0, 10.0]
wheelchair:
  start: [2.0, 5.0, 0.0]
  goal: [9.0, 9.0]
duration: 120.0
seed: 5
"""
START = (2.0, 5.0, 0.0)
V, W = 0.3, 0.2

results = []


def check(name, ok, detail=""):
    results.append(ok)
    print(f"{'PASS' if ok else 'FAIL'}: {name}{' — ' + detail if detail else ''}", flush=True)


def secs(t):
    return t.sec + t.nanosec * 1e-9


def yaw_of(q):
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))


def arc(tau):
    x0, y0, th0 = START
    th = th0 + W * tau
    r = V / W
    return (x0 + r * (math.sin(th) - math.sin(th0)), y0 - r * (math.cos(th) - math.cos(th0)), th)


def ray_to_walls(x, y, a, bounds=(0.0, 0.0, 10.0, 10.0)):
    x0, y0, x1, y1 = bounds
    c, s = math.cos(a), math.sin(a)
    ts = []
    if c > 1e-12:
        ts.append((x1 - x) / c)
    if c < -1e-12:
        ts.append((x0 - x) / c)
    if s > 1e-12:
        ts.append((y1 - y) / s)
    if s < -1e-12:
        ts.append((y0 - y) / s)
    return min(t for t in ts if t >= 0)


def main():
    exe = sys.argv[1]
    proc = None
    try:
        return run(exe, lambda p: procs.append(p))
    finally:
        for p in procs:
            if p.poll() is None:
                p.kill()


procs = []


def run(exe, keep):
    work = tempfile.mkdtemp(prefix="folla_sim_dds_")
    scenario = os.path.join(work, "dds_check.yaml")
    with open(scenario, "w") as f:
        f.write(SCENARIO)
    report = os.path.join(work, "report.json")
    log = open(os.path.join(work, "sim.log"), "w+")
    proc = subprocess.Popen([exe, scenario, "--report", report], stdout=log, stderr=subprocess.STDOUT)
    keep(proc)

    dp = DomainParticipant(0)
    reliable = Policy.Reliability.Reliable(max_blocking_time=1_000_000_000)
    volatile_q = Qos(reliable, Policy.Durability.Volatile, Policy.History.KeepLast(100))
    latched_q = Qos(reliable, Policy.Durability.TransientLocal, Policy.History.KeepLast(1))
    odom_r = DataReader(dp, Topic(dp, "rt/odom", Odometry), qos=volatile_q)
    tf_r = DataReader(dp, Topic(dp, "rt/tf", TFMessage), qos=volatile_q)
    tfs_r = DataReader(dp, Topic(dp, "rt/tf_static", TFMessage), qos=latched_q)
    map_r = DataReader(dp, Topic(dp, "rt/map", OccupancyGrid), qos=latched_q)
    scan_r = DataReader(dp, Topic(dp, "rt/scan_front", LaserScan), qos=volatile_q)
    cmd_w = DataWriter(dp, Topic(dp, "rt/cmd_vel", Twist),
                       qos=Qos(reliable, Policy.Durability.Volatile, Policy.History.KeepLast(1)))

    odoms, tfs, scans, statics, maps = [], [], [], [], []

    def drain():
        odoms.extend(odom_r.take(N=1000))
        tfs.extend(tf_r.take(N=1000))
        scans.extend(scan_r.take(N=1000))
        statics.extend(tfs_r.take(N=10))
        maps.extend(map_r.take(N=10))

    # Wait for the node.
    deadline = time.time() + 20
    while time.time() < deadline and not (odoms and statics and maps):
        drain()
        time.sleep(0.05)
    check("node up: /odom, /tf_static and /map received", bool(odoms and statics and maps),
          f"odom {len(odoms)}, tf_static {len(statics)}, map {len(maps)}")
    if not odoms:
        proc.kill()
        log.seek(0)
        print(log.read())
        return finish()

    # 3 s of commands at 20 Hz, then silence.
    t_end = time.time() + 3.0
    while time.time() < t_end:
        cmd_w.write(Twist(Vector3(V, 0.0, 0.0), Vector3(0.0, 0.0, W)))
        drain()
        time.sleep(0.05)
    cmd_w.write(Twist(Vector3(float("nan"), 0.0, 0.0), Vector3(0.0, 0.0, 0.0)))
    t_end = time.time() + 1.5
    while time.time() < t_end:
        drain()
        time.sleep(0.05)

    moving = [o for o in odoms if abs(o.twist.twist.linear.x - V) < 1e-9
              and abs(o.twist.twist.angular.z - W) < 1e-9]
    check("odometry reports the commanded twist", len(moving) > 100, f"{len(moving)} samples")
    worst = 0.0
    for o in moving + [o for o in odoms if o.twist.twist.linear.x == 0.0]:
        p = o.pose.pose
        th = yaw_of(p.orientation)
        ex, ey, _ = arc(th / W)
        worst = max(worst, math.hypot(p.position.x - ex, p.position.y - ey))
    check("odometry follows the commanded arc within 2 cm", worst < 0.02, f"worst {worst * 100:.3f} cm")
    if moving:
        dur = secs(moving[-1].header.stamp) - secs(moving[0].header.stamp)
        check("moved for about the 3 s of commands", 2.5 < dur < 3.6, f"{dur:.2f} s")
    last = odoms[-1]
    check("watchdog stopped the wheelchair after the commands ended (NaN ignored)",
          last.twist.twist.linear.x == 0.0 and last.twist.twist.angular.z == 0.0,
          f"last twist {last.twist.twist.linear.x}, {last.twist.twist.angular.z}")
    frames = all(o.header.frame_id == "odom" and o.child_frame_id == "base_link" for o in odoms)
    check("/odom frames odom → base_link", frames)

    tf_ok = len(tfs) > 50 and all(
        t.transforms[0].header.frame_id == "odom" and t.transforms[0].child_frame_id == "base_link"
        for t in tfs)
    by_stamp = {(o.header.stamp.sec, o.header.stamp.nanosec): o for o in odoms}
    same = [t for t in tfs if (t.transforms[0].header.stamp.sec, t.transforms[0].header.stamp.nanosec) in by_stamp]
    agree = all(abs(t.transforms[0].transform.translation.x
                    - by_stamp[(t.transforms[0].header.stamp.sec, t.transforms[0].header.stamp.nanosec)].pose.pose.position.x) < 1e-9
                for t in same)
    check("/tf odom → base_link matches /odom", tf_ok and len(same) > 50 and agree, f"{len(tfs)} messages")

    st = statics[-1].transforms if statics else []
    got = {(t.header.frame_id, t.child_frame_id): t.transform for t in st}
    def tf_is(key, x, y, yaw):
        t = got.get(key)
        return t is not None and abs(t.translation.x - x) < 1e-9 and abs(t.translation.y - y) < 1e-9 \
            and abs(math.remainder(yaw_of(t.rotation) - yaw, 2 * math.pi)) < 1e-9
    check("/tf_static has base_link→laser_front, base_link→laser_rear, map→odom in one message",
          len(st) == 3 and tf_is(("base_link", "laser_front"), 0.45, 0.30, math.radians(45))
          and tf_is(("base_link", "laser_rear"), -0.45, -0.30, math.radians(-135))
          and tf_is(("map", "odom"), 0.0, 0.0, 0.0), str(sorted(got)))

    m = maps[-1] if maps else None
    map_ok = m is not None and m.header.frame_id == "map" and abs(m.info.resolution - 0.05) < 1e-7 \
        and (m.info.width, m.info.height) == (202, 202) and len(m.data) == 202 * 202
    if map_ok:
        def cell(x, y):
            c = int((x - m.info.origin.position.x) / 0.05)
            r = int((y - m.info.origin.position.y) / 0.05)
            return m.data[r * m.info.width + c]
        map_ok = cell(0.0, 5.0) == 100 and cell(10.0, 5.0) == 100 and cell(5.0, 5.0) == 0
    check("/map: 202 × 202 cells of 0.05 m, walls occupied, inside free (transient local)", map_ok)

    good = [s for s in scans if len(s.ranges) == 811 and s.header.frame_id == "laser_front"
            and abs(s.angle_min - math.radians(-135)) < 1e-6 and abs(s.angle_max - math.radians(135)) < 1e-6
            and abs(s.angle_increment - math.radians(270 / 810)) < 1e-7
            and abs(s.scan_time - 1 / 15) < 1e-6 and abs(s.time_increment - 1 / 16200) < 1e-9
            and abs(s.range_min - 0.05) < 1e-7 and abs(s.range_max - 10.0) < 1e-6]
    check("/scan_front well formed (811 beams, ±135°, 270°/810, 1/15 s, 0.05–10 m)",
          len(scans) > 20 and len(good) == len(scans), f"{len(good)}/{len(scans)}")
    rate = (len(scans) - 1) / (secs(scans[-1].header.stamp) - secs(scans[0].header.stamp)) if len(scans) > 1 else 0
    check("/scan_front at 15 Hz (sim time)", abs(rate - 15.0) < 0.5, f"{rate:.2f} Hz")
    # Walls where they are: compare each scan with rays from the odometry pose at its stamp.
    errs = []
    for s in scans:
        key = (s.header.stamp.sec, s.header.stamp.nanosec)
        o = by_stamp.get(key)
        if o is None:
            continue
        p = o.pose.pose
        th = yaw_of(p.orientation)
        sx = p.position.x + 0.45 * math.cos(th) - 0.30 * math.sin(th)
        sy = p.position.y + 0.45 * math.sin(th) + 0.30 * math.cos(th)
        for i in range(0, 811, 10):
            a = th + math.radians(45) + s.angle_min + i * s.angle_increment
            errs.append(abs(s.ranges[i] - ray_to_walls(sx, sy, a)))
    errs.sort()
    med = errs[len(errs) // 2] if errs else 1.0
    p99 = errs[int(len(errs) * 0.99)] if errs else 1.0
    check("scans see the walls where they are (noise σ 0.02 m)", len(errs) > 500 and med < 0.03 and p99 < 0.08,
          f"{len(errs)} beams, median {med:.4f} m, p99 {p99:.4f} m")

    proc.send_signal(signal.SIGINT)
    try:
        rc = proc.wait(timeout=10)
    except subprocess.TimeoutExpired:
        proc.kill()
        rc = None
    log.seek(0)
    text = log.read()
    check("NaN /cmd_vel ignored with a warning", "non-finite" in text)
    check("SIGINT ends the node cleanly", rc == 0, f"exit {rc}")
    try:
        with open(report) as f:
            rep = json.load(f)
        keys = {"scenario", "reached_goal", "time_to_goal_s", "path_length_m", "min_distance_m",
                "collisions", "wall_collisions", "personal_space_intrusion_s"}
        check("report.json written on SIGINT with the standard fields",
              keys <= set(rep) and rep["end_reason"] == "stopped" and rep["path_length_m"] > 0.8,
              f"path {rep.get('path_length_m')}")
    except (OSError, ValueError) as e:
        check("report.json written on SIGINT", False, str(e))
    if not all(results):
        print(text[-3000:])
    return finish()


def finish():
    passed = sum(results)
    failed = len(results) - passed
    print(f"{passed} passed, {failed} failed")
    return 0 if failed == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
