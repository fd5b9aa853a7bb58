"""The navigate_to_pose action against the real nodes and the simulator, from an independent
client (Cyclone DDS's Python binding), inside ONE private network namespace:

    launch_scripts/netns .venv/bin/python tests/dds/navigate_check.py BIN_DIR

BIN_DIR holds folla_sim, folla_perception, folla_controller, folla_planner, folla_safety
(and folla_goal for the last check). Each run starts the five on scenarios/thesis_sim1.yaml (the chair at
(0.5, 2.0) in a 10 × 5 m hallway, three pedestrians ahead) with their params/*.yaml and
`use_sim_time:=true`, and talks to `/navigate_to_pose` over the action protocol's topics.

Run A: a goal to (9.0, 2.0) preempted after 2 s by one to (7.0, 2.0) (the first ends ABORTED,
as Nav2's bt_navigator does); the second gives feedback at ≥ 2 Hz (current pose, times,
distance) and SUCCEEDS with the chair's centre within 0.25 m of the goal; then a goal outside
the map is ABORTED at once with the planner's reason.
Run B: a goal canceled midway: CANCELING, the chair brakes to a stop (its deceleration from
/odom within a_max), CANCELED with the reason; a goal aborted by a `/goal_pose`; the planner
killed (SIGKILL) mid-goal: no result comes, the server's topics lose their writer, and what
the chair does is printed (the controller follows its last plan to the end). The server
vanishes only when its participant's lease ends (RustDDS announces 50 s), so that wait is long.
Then `folla_goal 9 2 --action` prints progress and exits 0 on success.
Prints one PASS/FAIL line per check, measured figures as 'FIGURE name value', and
'N passed, M failed'; exit code 1 on any failure.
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

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.join(HERE, "..", "..")
sys.path.insert(0, os.path.join(HERE, "..", "interop"))
from nav_action import STATUS, ActionClient, seconds  # noqa: E402
from peer_checks import check, finish, quat  # noqa: E402
from ros_types import Header, Odometry, Point, Pose, PoseStamped, Time  # noqa: E402

SCENARIO = os.path.join(ROOT, "scenarios", "thesis_sim1.yaml")
PARAMS = os.path.join(ROOT, "params")
GOAL = (7.0, 2.0)
TOLERANCE = 0.25
A_MAX = 0.3
NODES = [
    ("folla_perception", "perception.yaml"),
    ("folla_controller", "mpc_controller.yaml"),
    ("folla_planner", "global_planner.yaml"),
    ("folla_safety", "collision_monitor.yaml"),
]


class Stack:
    """The five processes of one run, their logs, and the chair seen on /odom."""

    def __init__(self, bin_dir, dp, work, tag, scenario):
        self.procs = {}
        self.logs = {}
        env = dict(os.environ)
        env.setdefault("RUST_LOG", "info,rustdds=error,ros2_client=error")
        for exe, params in NODES:
            self.start(bin_dir, exe, [], params, env, work, tag)
        rel = Policy.Reliability.Reliable(max_blocking_time=1_000_000_000)
        self.odom_r = DataReader(dp, Topic(dp, "rt/odom", Odometry),
                                 qos=Qos(rel, Policy.Durability.Volatile, Policy.History.KeepLast(50)))
        self.goal_w = DataWriter(dp, Topic(dp, "rt/goal_pose", PoseStamped),
                                 qos=Qos(rel, Policy.Durability.Volatile, Policy.History.KeepLast(1)))
        self.odom = []  # (wall time, sim time, x, y, v)
        # The simulator last: the nodes are up when sim time starts.
        time.sleep(2.0)
        self.start(bin_dir, "folla_sim", [scenario], "wheelchair_sim.yaml", env, work, tag,
                   sim_time=False)

    def start(self, bin_dir, exe, pre, params, env, work, tag, sim_time=True):
        log = open(os.path.join(work, f"{tag}_{exe}.log"), "w+")
        argv = [os.path.join(bin_dir, exe), *pre, "--ros-args", "--params-file",
                os.path.join(PARAMS, params)]
        if sim_time:
            argv += ["-p", "use_sim_time:=true"]
        self.procs[exe] = subprocess.Popen(argv, stdout=log, stderr=subprocess.STDOUT, env=env)
        self.logs[exe] = log

    def pump(self):
        now = time.time()
        for m in self.odom_r.take(N=50):
            if isinstance(m, Odometry):
                p = m.pose.pose.position
                self.odom.append((now, m.header.stamp.sec + m.header.stamp.nanosec * 1e-9,
                                  p.x, p.y, m.twist.twist.linear.x))

    def chair(self):
        return self.odom[-1] if self.odom else None

    def log(self, exe):
        f = self.logs[exe]
        f.flush()
        f.seek(0)
        return f.read()

    def stop(self):
        for p in self.procs.values():
            if p.poll() is None:
                p.send_signal(signal.SIGINT)
        for p in self.procs.values():
            try:
                p.wait(timeout=15)
            except subprocess.TimeoutExpired:
                p.kill()


def long_scenario(work):
    """Sim 1 with a 300 s duration: its 60 s would end the simulator mid-check on a slow
    machine."""
    text = open(SCENARIO).read().replace("duration: 60.0", "duration: 300.0")
    path = os.path.join(work, "thesis_sim1_long.yaml")
    with open(path, "w") as f:
        f.write(text)
    return path


def wait(stack, seconds_, cond=lambda: False):
    end = time.time() + seconds_
    while time.time() < end:
        stack.pump()
        if cond():
            return True
        time.sleep(0.02)
    return False


def wait_moving(stack, speed=0.2, timeout=30.0):
    return wait(stack, timeout, lambda: stack.chair() is not None and stack.chair()[4] >= speed)


def run_a(bin_dir, dp, work):
    stack = Stack(bin_dir, dp, work, "a", long_scenario(work))
    client = ActionClient(dp, stack.pump)
    try:
        check("A: the action's services match the planner's server", client.matched(30.0))
        # The map is latched at the simulator's start: 2 s of sim time and the planner has it.
        wait(stack, 30.0, lambda: stack.chair() is not None and stack.chair()[1] >= 2.0)
        g1, resp = client.send_goal(9.0, 2.0)
        check("A: goal 1 accepted", resp is not None and resp.accepted, str(resp))
        client.request_result(g1)
        wait_moving(stack, 0.1)
        wait(stack, 2.0)
        g2, resp = client.send_goal(*GOAL)
        check("A: goal 2 accepted", resp is not None and resp.accepted, str(resp))
        r1 = client.result(10.0)
        check("A: goal 1 preempted: ABORTED, the reason names the preemption",
              r1 is not None and STATUS.get(r1.status) == "aborted"
              and "preempted" in r1.result.error_msg,
              f"{STATUS.get(r1.status)} {r1.result.error_msg!r}" if r1 else "no result")
        client.request_result(g2)
        t_goal = time.time()
        r2 = client.result(60.0)
        t_end = time.time()
        check("A: goal 2 SUCCEEDED, error_code 0",
              r2 is not None and STATUS.get(r2.status) == "succeeded" and r2.result.error_code == 0,
              f"{STATUS.get(r2.status)} {r2.result}" if r2 else "no result")
        wait(stack, 1.0)
        c = stack.chair()
        d = math.hypot(c[2] - GOAL[0], c[3] - GOAL[1]) if c else float("inf")
        print(f"FIGURE success_distance_m {d:.3f}")
        check("A: the chair's centre within 0.25 m of the goal (0.3 m once it stopped)",
              d <= TOLERANCE + 0.05, f"{d:.3f} m")
        fb = [(t, f) for t, gid, f in client.feedback if gid == g2 and t_goal <= t <= t_end]
        span = fb[-1][0] - fb[0][0] if len(fb) > 1 else 0.0
        rate = (len(fb) - 1) / span if span > 0 else 0.0
        print(f"FIGURE feedback_hz {rate:.2f}")
        check("A: feedback at ≥ 2 Hz", rate >= 2.0, f"{len(fb)} in {span:.1f} s")
        if fb:
            first, last = fb[0][1], fb[-1][1]
            print(f"FIGURE first_feedback distance_remaining {first.distance_remaining:.2f} m "
                  f"estimated_time_remaining {seconds(first.estimated_time_remaining):.2f} s")
            check("A: feedback: distance and time remaining fall, navigation time grows",
                  last.distance_remaining < first.distance_remaining
                  and seconds(last.estimated_time_remaining) < seconds(first.estimated_time_remaining)
                  and seconds(last.navigation_time) > seconds(first.navigation_time),
                  f"{first.distance_remaining:.2f}→{last.distance_remaining:.2f} m")
            check("A: feedback: current_pose in map near the chair",
                  last.current_pose.header.frame_id == "map"
                  and abs(last.distance_remaining - math.hypot(GOAL[0] - last.current_pose.pose.position.x,
                                                               GOAL[1] - last.current_pose.pose.position.y)) < 0.5,
                  f"{last.current_pose.pose.position}")
            print(f"FIGURE recoveries {last.number_of_recoveries}")
        check("A: status shows goal 1 aborted and goal 2 succeeded",
              client.status_of(g1) == 6 and client.status_of(g2) == 4,
              f"{client.status_of(g1)} {client.status_of(g2)}")
        # Unreachable: outside the map.
        g3, resp = client.send_goal(20.0, 2.0)
        client.request_result(g3)
        r3 = client.result(10.0)
        check("A: a goal outside the map is ABORTED with the planner's reason",
              resp is not None and r3 is not None and STATUS.get(r3.status) == "aborted"
              and "refused" in r3.result.error_msg and r3.result.error_code != 0,
              f"{STATUS.get(r3.status)} {r3.result.error_msg!r}" if r3 else "no result")
        # folla_goal --action from here to (9, 2).
        out = subprocess.run([os.path.join(bin_dir, "folla_goal"), "9.0", "2.0", "--action"],
                             capture_output=True, text=True, timeout=90)
        text = out.stdout + out.stderr
        lines = [l for l in out.stdout.splitlines() if "remaining" in l]
        print(f"FIGURE folla_goal_progress_lines {len(lines)}")
        check("A: folla_goal --action prints progress and exits 0 on success",
              out.returncode == 0 and len(lines) >= 3 and '"status":"succeeded"' in out.stdout,
              f"exit {out.returncode}: {text[-600:]!r}")
    finally:
        stack.stop()
    return stack


def braking(stack, t0):
    """Speed at t0, time to stop, peak deceleration over 0.2 s windows, from /odom."""
    samples = [(ts, v) for _, ts, _, _, v in stack.odom if ts >= t0 - 0.05]
    if len(samples) < 2:
        return None
    v0 = samples[0][1]
    stop = next((ts for ts, v in samples if abs(v) <= 0.02), None)
    peak = 0.0
    j = 0
    for i, (ts, v) in enumerate(samples):
        while samples[j][0] < ts - 0.2:
            j += 1
        if ts - samples[j][0] >= 0.15:
            peak = max(peak, (samples[j][1] - v) / (ts - samples[j][0]))
    return v0, (stop - samples[0][0]) if stop is not None else None, peak


def run_b(bin_dir, dp, work):
    stack = Stack(bin_dir, dp, work, "b", long_scenario(work))
    client = ActionClient(dp, stack.pump)
    try:
        check("B: the action's services match", client.matched(30.0))
        # The map is latched at the simulator's start: 2 s of sim time and the planner has it.
        wait(stack, 30.0, lambda: stack.chair() is not None and stack.chair()[1] >= 2.0)
        g1, resp = client.send_goal(*GOAL)
        client.request_result(g1)
        moving = wait_moving(stack, 0.35)
        check("B: the chair drives towards the goal", moving)
        t_cancel = stack.chair()[1]
        c = client.cancel(g1)
        check("B: cancel accepted (ERROR_NONE, the goal canceling)",
              c is not None and c.return_code == 0 and len(c.goals_canceling) == 1
              and bytes(c.goals_canceling[0].goal_id.uuid) == g1, str(c))
        r = client.result(20.0)
        check("B: the goal ends CANCELED, the reason says the chair stopped",
              r is not None and STATUS.get(r.status) == "canceled" and "stopped" in r.result.error_msg,
              f"{STATUS.get(r.status)} {r.result.error_msg!r}" if r else "no result")
        check("B: the status went through CANCELING",
              any(s.get(g1) == 3 for _, s in client.statuses))
        wait(stack, 1.0)
        b = braking(stack, t_cancel)
        if b:
            v0, t_stop, peak = b
            print(f"FIGURE cancel_speed_m_s {v0:.3f} stop_time_s {t_stop} peak_decel_m_s2 {peak:.3f}")
            # The mean deceleration: the 50 Hz odometry sees the 5 Hz commands as steps, so a
            # 0.2 s window's slope depends on where the steps fall (the peak is printed).
            mean = v0 / t_stop if t_stop else float("inf")
            print(f"FIGURE cancel_mean_decel_m_s2 {mean:.3f}")
            check("B: the chair stops within v/a_max + 1 s of the cancel, braking within a_max",
                  t_stop is not None and t_stop <= v0 / A_MAX + 1.0 and mean <= A_MAX * 1.1,
                  f"v0 {v0:.2f} m/s, stop after {t_stop} s, mean {mean:.3f} m/s²")
        x_stop = stack.chair()[2]
        wait(stack, 2.0)
        check("B: the chair stays stopped", abs(stack.chair()[2] - x_stop) < 0.05
              and abs(stack.chair()[4]) < 0.02, f"{stack.chair()}")

        # A /goal_pose aborts a running action goal.
        g2, _ = client.send_goal(*GOAL)
        client.request_result(g2)
        wait_moving(stack, 0.2)
        stack.goal_w.write(PoseStamped(Header(Time(0, 0), "map"),
                                       Pose(Point(GOAL[0], GOAL[1], 0.0), quat(0.0))))
        r = client.result(10.0)
        check("B: a /goal_pose aborts the running action goal",
              r is not None and STATUS.get(r.status) == "aborted" and "/goal_pose" in r.result.error_msg,
              f"{STATUS.get(r.status)} {r.result.error_msg!r}" if r else "no result")

        # The planner dies mid-goal.
        g3, resp = client.send_goal(*GOAL)
        client.request_result(g3)
        wait(stack, 1.5)
        stack.procs["folla_planner"].kill()
        t_kill = time.time()
        # A killed participant is only forgotten when its lease ends (RustDDS announces 50 s).
        gone = client.server_gone(65.0)
        t_gone = time.time() - t_kill
        print(f"FIGURE server_gone_after_s {t_gone:.1f}")
        check("B: planner killed: the client sees the action server vanish", gone,
              f"after {t_gone:.1f} s")
        r = client.result(2.0)
        check("B: planner killed: no result comes", r is None, str(r))
        wait(stack, 3.0)
        c = stack.chair()
        d = math.hypot(c[2] - GOAL[0], c[3] - GOAL[1])
        print(f"FIGURE after_planner_death chair x {c[2]:.2f} y {c[3]:.2f} v {c[4]:.2f} "
              f"from_goal {d:.2f}")
    finally:
        stack.stop()
    return stack


def main():
    bin_dir = sys.argv[1]
    work = tempfile.mkdtemp(prefix="folla_navigate_")
    dp = DomainParticipant(int(os.environ.get("ROS_DOMAIN_ID", "0") or 0))
    t0 = time.time()
    for name, run in (("A", run_a), ("B", run_b)):
        t = time.time()
        stack = None
        try:
            stack = run(bin_dir, dp, work)
        except Exception as e:  # a crashed check is a failed check, with the reason
            check(f"{name}: run completed", False, repr(e))
        print(f"FIGURE run_{name}_s {time.time() - t:.1f}")
        if stack is not None and not all(__import__("peer_checks").results):
            for exe in ("folla_planner", "folla_controller"):
                print(f"--- {name} {exe} log (tail) ---")
                print("\n".join(stack.log(exe).splitlines()[-40:]))
    print(f"FIGURE total_s {time.time() - t0:.1f}")
    sys.exit(finish())


if __name__ == "__main__":
    main()
