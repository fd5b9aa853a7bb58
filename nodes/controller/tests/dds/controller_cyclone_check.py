"""DDS check of the folla_controller node against an independent DDS (Cyclone), inside ONE
private network namespace:

    launch_scripts/netns .venv/bin/python nodes/controller/tests/dds/controller_cyclone_check.py \
        PATH/TO/folla_controller params/mpc_controller.yaml

The Cyclone peer starts the node (`--params-file`, `-p use_sim_time:=true`) and plays the
wheelchair: /clock (sim time from 100 s, 1:1 with wall time, 100 Hz), /tf_static map→odom
(identity), and from a unicycle integrating the received /cmd_vel_nav, /tf odom→base_link and
/odom at 50 Hz. Once the node's first /cmd_vel_nav arrives it publishes /plan (nav_msgs/Path,
transient local, a straight 2.5 m line along x, trapezoidal time law 0.3 m/s, 0.3 m/s²).
Checks: every message type matches (Cyclone matches on type names: silence otherwise),
/cmd_vel_nav drives at the plan's speed, point P tracks the plan within 5 cm from 2 s to 6 s,
~/diagnostics carry the "mpc" status with parseable keys, the goal is reached and the
commands are zero, SIGINT ends the node with exit 0 after a zero command.
Prints one line per check and a closing 'N passed, M failed'; exit code 1 on any failure.
"""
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

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "..", "..",
                                "tests", "interop"))
from ros_types import (  # noqa: E402
    Clock,
    DiagnosticArray,
    Header,
    Odometry,
    Path,
    Point,
    Pose,
    PoseStamped,
    PoseWithCovariance,
    Quaternion,
    TFMessage,
    Time,
    Transform,
    TransformStamped,
    Twist,
    TwistWithCovariance,
    Vector3,
)


T0 = 100.0
EPS = 0.25
V, ACC, DT = 0.3, 0.3, 0.2
LENGTH = 2.5

results = []


def check(name, ok, detail=""):
    results.append(bool(ok))
    print(f"{'PASS' if ok else 'FAIL'}: {name}{' — ' + detail if detail else ''}", flush=True)


def stamp(t):
    sec = int(math.floor(t))
    return Time(sec, int(round((t - sec) * 1e9)) % 1_000_000_000)


def quat(yaw):
    return Quaternion(0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2))


def plan_points(t0, x0):
    """(t, x) of the time law, every DT, ending at rest."""
    t_acc = V / ACC
    d_acc = 0.5 * ACC * t_acc ** 2
    t_cr = (LENGTH - 2 * d_acc) / V
    total = 2 * t_acc + t_cr

    def s(tau):
        if tau < t_acc:
            return 0.5 * ACC * tau ** 2
        if tau < t_acc + t_cr:
            return d_acc + V * (tau - t_acc)
        r = max(total - tau, 0.0)
        return LENGTH - 0.5 * ACC * r ** 2

    pts = []
    k = 0
    while True:
        tau = min(k * DT, total)
        if not pts or t0 + tau > pts[-1][0] + 1e-6:
            pts.append((t0 + tau, x0 + s(tau)))
        if tau >= total:
            return pts
        k += 1


def ref_at(pts, t):
    if t <= pts[0][0]:
        return pts[0][1]
    if t >= pts[-1][0]:
        return pts[-1][1]
    for (ta, xa), (tb, xb) in zip(pts, pts[1:]):
        if ta <= t <= tb:
            return xa + (xb - xa) * (t - ta) / (tb - ta)
    return pts[-1][1]


def main():
    exe, params = sys.argv[1], sys.argv[2]
    work = tempfile.mkdtemp(prefix="folla_controller_cyclone_")
    log = open(os.path.join(work, "node.log"), "w+")
    env = dict(os.environ, RUST_LOG="info,rustdds=error")
    proc = subprocess.Popen([exe, "--ros-args", "--params-file", params, "-p", "use_sim_time:=true"],
                            stdout=log, stderr=subprocess.STDOUT, env=env)
    try:
        return run(proc, log)
    finally:
        if proc.poll() is None:
            proc.kill()


def run(proc, log):
    dp = DomainParticipant(0)
    reliable = Policy.Reliability.Reliable(max_blocking_time=1_000_000_000)
    volatile = lambda depth: Qos(reliable, Policy.Durability.Volatile, Policy.History.KeepLast(depth))  # noqa: E731
    latched = Qos(reliable, Policy.Durability.TransientLocal, Policy.History.KeepLast(1))
    best_effort = Qos(Policy.Reliability.BestEffort, Policy.Durability.Volatile, Policy.History.KeepLast(1))
    clock_w = DataWriter(dp, Topic(dp, "rt/clock", Clock), qos=best_effort)
    tfs_w = DataWriter(dp, Topic(dp, "rt/tf_static", TFMessage), qos=latched)
    tf_w = DataWriter(dp, Topic(dp, "rt/tf", TFMessage), qos=volatile(100))
    odom_w = DataWriter(dp, Topic(dp, "rt/odom", Odometry), qos=volatile(10))
    plan_w = DataWriter(dp, Topic(dp, "rt/plan", Path), qos=latched)
    cmd_r = DataReader(dp, Topic(dp, "rt/cmd_vel_nav", Twist), qos=volatile(100))
    diag_r = DataReader(dp, Topic(dp, "rt/mpc_controller/diagnostics", DiagnosticArray), qos=volatile(100))

    tfs_w.write(TFMessage([TransformStamped(Header(stamp(T0), "map"), "odom",
                                            Transform(Vector3(0.0, 0.0, 0.0), quat(0.0)))]))
    start = time.time()
    now = lambda: T0 + time.time() - start  # noqa: E731
    x, y, yaw, v, w = 0.0, 0.0, 0.0, 0.0, 0.0
    t_last = now()
    k = 0
    cmds, diags, errs = [], [], []
    pts = None
    t_sigint = None
    deadline_up = time.time() + 40
    while True:
        t = now()
        dt = t - t_last
        t_last = t
        if abs(w) < 1e-9:
            x += v * math.cos(yaw) * dt
            y += v * math.sin(yaw) * dt
        else:
            x += v / w * (math.sin(yaw + w * dt) - math.sin(yaw))
            y -= v / w * (math.cos(yaw + w * dt) - math.cos(yaw))
        yaw += w * dt
        clock_w.write(Clock(stamp(t)))
        if k % 2 == 0:
            st = stamp(t)
            tf_w.write(TFMessage([TransformStamped(Header(st, "odom"), "base_link",
                                                   Transform(Vector3(x, y, 0.0), quat(yaw)))]))
            odom_w.write(Odometry(Header(st, "odom"), "base_link",
                                  PoseWithCovariance(Pose(Point(x, y, 0.0), quat(yaw)), [0.0] * 36),
                                  TwistWithCovariance(Twist(Vector3(v, 0.0, 0.0), Vector3(0.0, 0.0, w)),
                                                      [0.0] * 36)))
            if pts is not None:
                px = x + EPS * math.cos(yaw)
                py = y + EPS * math.sin(yaw)
                errs.append((t, math.hypot(px - ref_at(pts, t), py)))
        k += 1
        for c in cmd_r.take(N=100):
            if not isinstance(c, Twist):  # an InvalidSample (the writer leaving)
                continue
            cmds.append((t, c.linear.x, c.angular.z))
            if math.isfinite(c.linear.x) and math.isfinite(c.angular.z):
                v, w = c.linear.x, c.angular.z
            else:
                v, w = 0.0, 0.0
        for d in diag_r.take(N=100):
            if isinstance(d, DiagnosticArray):
                diags.extend((t, s) for s in d.status)
        if pts is None and cmds:
            t0 = t + 0.5
            pts = plan_points(t0, x + EPS)
            plan_w.write(Path(Header(stamp(t0), "map"),
                              [PoseStamped(Header(stamp(tp), "map"), Pose(Point(xp, 0.0, 0.0), quat(0.0)))
                               for tp, xp in pts]))
        if pts is None and time.time() > deadline_up:
            break
        if pts is not None and t_sigint is None and t > pts[-1][0] + 1.5:
            t_sigint = t
            proc.send_signal(signal.SIGINT)
        if t_sigint is not None and (proc.poll() is not None or t > t_sigint + 10):
            end = time.time() + 0.5
            while time.time() < end:
                cmds.extend((now(), c.linear.x, c.angular.z) for c in cmd_r.take(N=100)
                            if isinstance(c, Twist))
                time.sleep(0.02)
            break
        time.sleep(0.01)

    check("/cmd_vel_nav (geometry_msgs/Twist) from the node reaches Cyclone", len(cmds) > 20, f"{len(cmds)} commands")
    check("the plan (nav_msgs/Path from Cyclone) is followed: v reaches the plan's 0.3 m/s",
          any(c[1] > 0.25 for c in cmds), f"max v {max((c[1] for c in cmds), default=0):.3f}")
    check("every command finite", all(math.isfinite(c[1]) and math.isfinite(c[2]) for c in cmds))
    if pts is not None:
        window = [e for t, e in errs if pts[0][0] + 2.0 <= t <= pts[0][0] + 6.0]
        worst = max(window, default=1.0)
        check("P tracks the plan within 5 cm (2 s to 6 s)", len(window) > 100 and worst < 0.05,
              f"{len(window)} samples, worst {worst * 100:.2f} cm")
        # The chair's centre C, not P, arrives at the plan's end.
        check("the goal is reached (C within 0.15 m of the plan's end)", abs(x - pts[-1][1]) < 0.15 and abs(y) < 0.05,
              f"C at ({x:.3f}, {y:.3f}), end {pts[-1][1]:.3f}")
    mpc = [s for _, s in diags if s.name == "mpc"]
    keys = {"status", "tracking_error", "slack_personal_space_max", "slack_acceleration", "solve_time_ms",
            "solver_status", "solver_iterations", "active_pedestrian_rows", "active_wall_rows",
            "skipped_obstacles", "replans", "cmd_v", "cmd_omega"}
    solved = [s for s in mpc if {kv.key: kv.value for kv in s.values}.get("status") == "Solved"]
    ok = bool(solved)
    for s in solved:
        vals = {kv.key: kv.value for kv in s.values}
        ok &= keys <= set(vals) and s.level == 0
        try:
            float(vals["tracking_error"])
            float(vals["solve_time_ms"])
            [float(p) for p in vals["slack_acceleration"].split(",")]
        except (KeyError, ValueError):
            ok = False
    check("~/diagnostics (diagnostic_msgs/DiagnosticArray) 'mpc' status with parseable keys", ok,
          f"{len(mpc)} statuses, {len(solved)} Solved")
    check("GoalReached reported", any({kv.key: kv.value for kv in s.values}.get("status") == "GoalReached"
                                      for s in mpc))
    rc = proc.poll()
    check("SIGINT ends the node with exit 0", t_sigint is not None and rc == 0, f"exit {rc}")
    check("the last command (on shutdown) is zero", bool(cmds) and cmds[-1][1] == 0.0 and cmds[-1][2] == 0.0,
          f"last {cmds[-1] if cmds else None}")
    if not all(results):
        log.seek(0)
        print(log.read()[-4000:])
    passed = sum(results)
    print(f"{passed} passed, {len(results) - passed} failed")
    return 0 if passed == len(results) else 1


if __name__ == "__main__":
    sys.exit(main())
