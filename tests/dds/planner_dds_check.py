"""DDS check of the folla_planner node, run inside ONE private network namespace:

    launch_scripts/netns .venv/bin/python tests/dds/planner_dds_check.py PATH/TO/folla_planner
    launch_scripts/netns .venv/bin/python tests/dds/planner_dds_check.py PATH/TO/folla_planner --load 30

A Cyclone DDS peer (independent of ros2-client) starts the node with `use_sim_time:=true` and
plays the rest of the system: /clock (sim time from 100 s, 1:1 with wall time), /map (10 × 10 m
room, 0.05 m cells, border walls and a wall x ∈ [4.5, 5.5], y ∈ [0, 6.5]), /tf_static map→odom,
/tf odom→base_link and /odom (wheelchair standing at (1.5, 2.0), facing +x), /obstacles at
15 Hz, /goal_pose; it calls /replan over the request/reply topics `rq/replanRequest` /
`rr/replanReply` (ros2-client's server answers a request without a related sample identity
with the request's own identity, so a plain Cyclone writer/reader pair is a client).

Default mode checks: /plan (frame map, stamps = time law strictly increasing from the clock,
first pose near the wheelchair, last at the goal, every pose in free space, speeds within the
cruise speed); /replan success with a trajectory; ~/diagnostics statuses (keys, events goal,
replan, goal_refused, map, periodic); a NaN goal and a goal in the wall refused (warning, no
new /plan); a zero-resolution map and a map whose data size ≠ width × height refused (warning,
node still answers); an obstacle with a negative radius skipped (warning, the others applied);
the goal enclosed by pedestrians → /replan success false with the reason, and true again once
they leave; a new map re-plans (event map); a goal walled in by that map → a failed `goal`
status and /replan success false with the reason; SIGINT ends the node with exit 0; a second
node (its /map remapped to /map_late) keeps a goal sent before any map and plans it when the
map arrives.
Prints one line per check and a closing 'N passed, M failed'; exit code 1 on any failure.

`--load SECONDS`: 10 pedestrians moving at 0.1–0.5 m/s (as benches/headless_load.rs),
published at 15 Hz, for SECONDS with a goal set and a /replan every second; then SIGINT;
prints the node's CPU share, its timing lines (replan, obstacle update, growth, cycle) and the
p50 / max of the periodic statuses' `obstacle_update_ms`.
"""
import math
import os
import random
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

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "interop"))
from ros_types import (  # noqa: E402
    Clock,
    DiagnosticArray,
    Header,
    MapMetaData,
    Obstacle,
    ObstacleArray,
    OccupancyGrid,
    Odometry,
    Path,
    Point,
    Pose,
    PoseStamped,
    PoseWithCovariance,
    ReplanRequest,
    ReplanResponse,
    TFMessage,
    Transform,
    TransformStamped,
    Twist,
    TwistWithCovariance,
    Vector3,
)
from peer_checks import check, finish, quat, results, secs, stamp  # noqa: E402


PLAN_KEYS = ["event", "reason", "success", "plan_ms", "nodes", "path_length_m", "message", "route", "side_changes"]
RES = 0.05
N = 200  # cells per side: 10 m
WALL = (4.5, 5.5, 0.0, 6.5)  # x0 x1 y0 y1
START = (1.5, 2.0, 0.0)
EPSILON = 0.25
GOAL = (8.0, 2.0)
CRUISE, TAU = 0.5, 0.2
T0 = 100.0  # sim time at start, s

def make_map():
    data = [0] * (N * N)
    for r in range(N):
        for c in range(N):
            x, y = (c + 0.5) * RES, (r + 0.5) * RES
            border = r == 0 or c == 0 or r == N - 1 or c == N - 1
            wall = WALL[0] <= x <= WALL[1] and WALL[2] <= y <= WALL[3]
            if border or wall:
                data[r * N + c] = 100
    return data


POCKET = (7.0, 9.0, 7.0, 9.0)  # x0 x1 y0 y1 of a closed square wall, 0.1 m thick
POCKET_GOAL = (8.0, 8.0)


def walled_pocket(data):
    out = list(data)
    x0, x1, y0, y1 = POCKET
    for r in range(N):
        for c in range(N):
            x, y = (c + 0.5) * RES, (r + 0.5) * RES
            inside_outer = x0 <= x <= x1 and y0 <= y <= y1
            inside_inner = x0 + 0.1 < x < x1 - 0.1 and y0 + 0.1 < y < y1 - 0.1
            if inside_outer and not inside_inner:
                out[r * N + c] = 100
    return out


def occupied_centres(data):
    return [((i % N + 0.5) * RES, (i // N + 0.5) * RES) for i, v in enumerate(data) if v >= 50]


def grid_msg(data, resolution=RES, width=N, height=N):
    return OccupancyGrid(
        Header(stamp(T0), "map"),
        MapMetaData(stamp(T0), resolution, width, height, Pose(Point(0.0, 0.0, 0.0), quat(0.0))),
        data)


class Peer:
    """The Cyclone side: writers, readers, and a pump keeping /clock, /tf, /odom and
    /obstacles flowing while the checks wait."""

    def __init__(self, dp):
        rel = Policy.Reliability.Reliable(max_blocking_time=1_000_000_000)
        latched = Qos(rel, Policy.Durability.TransientLocal, Policy.History.KeepLast(1))
        self.dp, self.latched = dp, latched
        vol = lambda depth: Qos(rel, Policy.Durability.Volatile, Policy.History.KeepLast(depth))
        best = Qos(Policy.Reliability.BestEffort, Policy.Durability.Volatile, Policy.History.KeepLast(1))
        self.map_w = DataWriter(dp, Topic(dp, "rt/map", OccupancyGrid), qos=latched)
        self.tfs_w = DataWriter(dp, Topic(dp, "rt/tf_static", TFMessage), qos=latched)
        self.tf_w = DataWriter(dp, Topic(dp, "rt/tf", TFMessage), qos=vol(100))
        self.odom_w = DataWriter(dp, Topic(dp, "rt/odom", Odometry), qos=vol(10))
        self.clock_w = DataWriter(dp, Topic(dp, "rt/clock", Clock), qos=best)
        self.obs_w = DataWriter(dp, Topic(dp, "rt/obstacles", ObstacleArray), qos=vol(1))
        self.goal_w = DataWriter(dp, Topic(dp, "rt/goal_pose", PoseStamped), qos=vol(1))
        self.req_w = DataWriter(dp, Topic(dp, "rq/replanRequest", ReplanRequest), qos=vol(10))
        self.plan_r = DataReader(dp, Topic(dp, "rt/plan", Path), qos=latched)
        self.diag_r = DataReader(dp, Topic(dp, "rt/global_planner/diagnostics", DiagnosticArray),
                                 qos=vol(1000))
        self.rep_r = DataReader(dp, Topic(dp, "rr/replanReply", ReplanResponse), qos=vol(10))
        self.t_start = time.time()
        self.obstacles = []  # list of (id, x, y, vx, vy, r) or a callable(t) giving that list
        self.plans = []      # (sim time received, Path)
        self.diags = []      # (sim time received, DiagnosticStatus)
        self.replies = []
        self.next_odom = self.next_obs = 0.0
        self.obs_sent = 0
        self.speed = 0.0  # /odom forward speed, m/s

    def now(self):
        return T0 + (time.time() - self.t_start)

    def publish_static(self, data):
        tfm = TransformStamped(Header(stamp(T0), "map"), "odom",
                               Transform(Vector3(0.0, 0.0, 0.0), quat(0.0)))
        self.tfs_w.write(TFMessage([tfm]))
        self.map_w.write(grid_msg(data))

    def pump(self, seconds, until=None):
        """Publishes and drains for `seconds`, or until `until()` is true. Returns whether
        `until` came true (True when no condition)."""
        end = time.time() + seconds
        while time.time() < end:
            t = self.now()
            self.clock_w.write(Clock(stamp(t)))
            if time.time() >= self.next_odom:
                self.next_odom = time.time() + 0.05
                x, y, yaw = START
                h = Header(stamp(t), "odom")
                self.tf_w.write(TFMessage([TransformStamped(
                    h, "base_link", Transform(Vector3(x, y, 0.0), quat(yaw)))]))
                self.odom_w.write(Odometry(
                    h, "base_link",
                    PoseWithCovariance(Pose(Point(x, y, 0.0), quat(yaw)), [0.0] * 36),
                    TwistWithCovariance(Twist(Vector3(self.speed, 0.0, 0.0), Vector3(0.0, 0.0, 0.0)),
                                        [0.0] * 36)))
            if time.time() >= self.next_obs:
                self.next_obs = time.time() + 1.0 / 15.0
                obs = self.obstacles(t) if callable(self.obstacles) else self.obstacles
                self.obs_sent += 1
                self.obs_w.write(ObstacleArray(Header(stamp(t), "map"), [
                    Obstacle(i, Point(x, y, 0.0), Vector3(vx, vy, 0.0), r)
                    for (i, x, y, vx, vy, r) in obs]))
            self.drain()
            if until is not None and until():
                return True
            time.sleep(0.01)
        return until is None

    def drain(self):
        t = self.now()
        # A writer leaving shows up as an invalid sample (no data): skipped.
        self.plans.extend((t, p) for p in self.plan_r.take(N=100) if isinstance(p, Path))
        for a in self.diag_r.take(N=1000):
            if isinstance(a, DiagnosticArray):
                self.diags.extend((t, s) for s in a.status)
        self.replies.extend(r for r in self.rep_r.take(N=10) if isinstance(r, ReplanResponse))

    def diag_events(self, event):
        return [s for _, s in self.diags if kv(s).get("event") == event]

    def matched(self, writer, n=1):
        return writer.get_publication_matched_status().current_count >= n

    def replan(self, reason, timeout=15.0):
        """Calls /replan once the request writer and reply reader are matched; returns
        (reply or None, sim time of the call)."""
        self.pump(20.0, lambda: self.matched(self.req_w)
                  and self.rep_r.get_subscription_matched_status().current_count >= 1)
        self.replies.clear()
        t = self.now()
        self.req_w.write(ReplanRequest(reason, 0.0))
        self.pump(timeout, lambda: bool(self.replies))
        return (self.replies[0] if self.replies else None), t

    def send_goal(self, x, y, frame="map"):
        self.pump(20.0, lambda: self.matched(self.goal_w))
        self.goal_w.write(PoseStamped(Header(stamp(self.now()), frame),
                                      Pose(Point(x, y, 0.0), quat(0.0))))


def kv(status):
    return {v.key: v.value for v in status.values}


def free_of(path_poses, occ, margin):
    """Least clearance (m) of the poses from the occupied cell centres; and whether every pose
    lies inside the map on a free cell."""
    worst = float("inf")
    inside = True
    occ_near = occ
    for p in path_poses:
        x, y = p.pose.position.x, p.pose.position.y
        c, r = int(x / RES), int(y / RES)
        if not (0 <= c < N and 0 <= r < N):
            inside = False
            continue
        d = min((x - ox) ** 2 + (y - oy) ** 2 for ox, oy in occ_near)
        worst = min(worst, math.sqrt(d))
    return worst, inside and worst >= margin


def check_trajectory(name, path, t_call, goal, occ, v0=0.0):
    poses = path.poses
    ok_frame = path.header.frame_id == "map" and all(p.header.frame_id == "map" for p in poses)
    check(f"{name}: frame map, {len(poses)} poses", ok_frame and len(poses) > 10)
    if len(poses) < 2:
        return
    ts = [secs(p.header.stamp) for p in poses]
    inc = all(b > a for a, b in zip(ts, ts[1:]))
    # A pose every τ from the first, plus one at every corner of the path (at the time the
    # profile reaches it): no gap over τ, and every multiple of τ present.
    gaps_ok = all(b - a <= TAU + 1e-3 for a, b in zip(ts, ts[1:]))
    grid = [round((t - ts[0]) / TAU) for t in ts if abs((t - ts[0]) / TAU - round((t - ts[0]) / TAU)) < 1e-3]
    steps_ok = gaps_ok and sorted(set(grid)) == list(range(max(grid) + 1))
    check(f"{name}: stamps strictly increasing, a pose every τ = 0.2 s and at the corners (the time law)",
          inc and steps_ok, f"{ts[0]:.3f} … {ts[-1]:.3f}, {len(ts)} poses, {len(set(grid))} on the τ grid")
    check(f"{name}: time law starts at the node's sim clock", abs(ts[0] - t_call) < 1.0,
          f"first stamp {ts[0]:.3f}, clock at call {t_call:.3f}")
    x0, y0 = poses[0].pose.position.x, poses[0].pose.position.y
    d0 = math.hypot(x0 - START[0], y0 - START[1])
    check(f"{name}: first pose near the wheelchair (point P, ε = 0.25 m ahead)", d0 < 0.35,
          f"({x0:.3f}, {y0:.3f}), {d0:.3f} m from C")
    xl, yl = poses[-1].pose.position.x, poses[-1].pose.position.y
    dl = math.hypot(xl - goal[0], yl - goal[1])
    check(f"{name}: last pose at the goal", dl < 0.05, f"({xl:.3f}, {yl:.3f})")
    worst, ok = free_of(poses, occ, 0.40)
    check(f"{name}: every pose in free space, ≥ 0.40 m from occupied cells", ok,
          f"least clearance {worst:.3f} m")
    speeds = [math.hypot(b.pose.position.x - a.pose.position.x, b.pose.position.y - a.pose.position.y)
              / (tb - ta) for a, b, ta, tb in zip(poses, poses[1:], ts, ts[1:])]
    # Mean speed over the first τ: v0 accelerated at no more than 0.25 m/s² (± 0.03 m/s).
    first_ok = v0 - 0.03 <= speeds[0] <= v0 + 0.25 * TAU + 0.03
    check(f"{name}: speeds within the cruise speed 0.5 m/s, starting from {v0} m/s",
          max(speeds) <= CRUISE * 1.02 and first_ok,
          f"max {max(speeds):.3f} m/s, first {speeds[0]:.3f} m/s")
    length = sum(math.hypot(b.pose.position.x - a.pose.position.x,
                            b.pose.position.y - a.pose.position.y) for a, b in zip(poses, poses[1:]))
    return length


def start_node(exe, work, extra=(), name="planner.log"):
    log = open(os.path.join(work, name), "w+")
    env = dict(os.environ)
    env.setdefault("RUST_LOG", "info,rustdds=error,ros2_client=error")
    proc = subprocess.Popen([exe, "--ros-args", "-p", "use_sim_time:=true", *extra], stdout=log,
                            stderr=subprocess.STDOUT, env=env)
    return proc, log


def log_text(log):
    log.flush()
    log.seek(0)
    return log.read()


def stop_node(proc):
    proc.send_signal(signal.SIGINT)
    try:
        return proc.wait(timeout=15)
    except subprocess.TimeoutExpired:
        proc.kill()
        return None


def main():
    exe = sys.argv[1]
    load = None
    if len(sys.argv) > 3 and sys.argv[2] == "--load":
        load = float(sys.argv[3])
    work = tempfile.mkdtemp(prefix="folla_planner_dds_")
    proc, log = start_node(exe, work)
    try:
        dp = DomainParticipant(0)
        peer = Peer(dp)
        data = make_map()
        peer.publish_static(data)
        if load is not None:
            return run_load(peer, proc, log, load)
        return run_checks(peer, proc, log, data, exe, work)
    finally:
        if proc.poll() is None:
            proc.kill()


def run_checks(peer, proc, log, data, exe, work):
    occ = occupied_centres(data)
    peer.obstacles = [(1, 2.0, 8.8, 0.1, 0.0, 0.3), (2, 8.5, 8.8, -0.1, 0.0, 0.3)]
    up = peer.pump(20.0, lambda: peer.matched(peer.goal_w) and bool(peer.diag_events("periodic")))
    check("node up: /goal_pose matched and a periodic status received", up)
    if not up:
        print(log_text(log)[-4000:])
        return finish()

    # 1. A goal → /plan.
    t_goal = peer.now()
    peer.send_goal(*GOAL)
    got = peer.pump(20.0, lambda: bool(peer.plans))
    check("/plan received after /goal_pose", got)
    if got:
        length = check_trajectory("/plan", peer.plans[0][1], t_goal, GOAL, occ)
    peer.pump(1.0)
    goals = peer.diag_events("goal")
    check("~/diagnostics: one `goal` status after the goal", len(goals) == 1, f"{len(goals)}")
    if goals:
        s = goals[0]
        d = kv(s)
        check("`goal` status: name rrtx, level OK, keys exactly as in docs/interfaces.md",
              s.name == "rrtx" and s.level == 0 and [v.key for v in s.values] == PLAN_KEYS,
              str([v.key for v in s.values]))
        ok = d.get("success") == "true" and float(d["plan_ms"]) >= 0.0 and int(d["nodes"]) > 100
        pl = float(d["path_length_m"])
        check("`goal` status: success, plan_ms, nodes and path_length_m agree with /plan",
              ok and got and abs(pl - length) < 0.05 * pl,
              f"plan_ms {d.get('plan_ms')}, nodes {d.get('nodes')}, length {pl} vs /plan {length:.3f}")
    per = peer.diag_events("periodic")
    keys_ok = per and all(set(kv(s)) >= {"event", "nodes", "obstacle_update_ms", "obstacles"}
                          for s in per)
    check("periodic statuses at ~1 Hz with nodes, obstacle_update_ms, obstacles",
          keys_ok and kv(per[-1])["obstacles"] == "2" and kv(per[-1])["obstacle_update_ms"] != "nan",
          f"{len(per)} statuses, last {kv(per[-1]) if per else None}")

    # 2. /replan → success and a trajectory (a Cyclone client on rq/replanRequest).
    n_plans = len(peer.plans)
    rep, t_call = peer.replan("operator")
    check("/replan answered (Cyclone request/reply)", rep is not None)
    if rep is not None:
        check("/replan: success true", rep.success, rep.message)
        check_trajectory("/replan trajectory", rep.trajectory, t_call, GOAL, occ)
    peer.pump(2.0, lambda: len(peer.plans) > n_plans and peer.diag_events("replan"))
    check("/replan republished /plan", len(peer.plans) > n_plans)
    reps = peer.diag_events("replan")
    check("`replan` status with reason operator, success true",
          len(reps) == 1 and kv(reps[0])["reason"] == "operator" and kv(reps[0])["success"] == "true"
          and [v.key for v in reps[0].values] == PLAN_KEYS, str([kv(s) for s in reps]))

    # 2b. /replan while /odom reports 0.3 m/s: the new time law starts at that speed.
    peer.speed = 0.3
    peer.pump(0.5)
    rep, t_call = peer.replan("operator")
    check("/replan at 0.3 m/s answered with success", rep is not None and rep.success,
          rep.message if rep else "no answer")
    if rep is not None and rep.success:
        check_trajectory("/replan at 0.3 m/s", rep.trajectory, t_call, GOAL, occ, v0=0.3)
    peer.speed = 0.0
    peer.pump(0.5)

    # 3. Bad goals: NaN and inside the wall → refused, no new /plan.
    n_plans = len(peer.plans)
    peer.send_goal(float("nan"), 2.0)
    peer.pump(10.0, lambda: len(peer.diag_events("goal_refused")) >= 1)
    peer.send_goal(5.0, 3.0)
    peer.pump(10.0, lambda: len(peer.diag_events("goal_refused")) >= 2)
    peer.pump(1.0)
    text = log_text(log)
    check("NaN goal refused with a warning", "not a finite point" in text)
    check("goal inside the wall refused with a warning", "inside an obstacle" in text)
    check("no new /plan after the refused goals", len(peer.plans) == n_plans,
          f"{len(peer.plans) - n_plans} new")
    refused = peer.diag_events("goal_refused")
    check("two `goal_refused` statuses, level WARN", len(refused) == 2
          and all(s.level == 1 and kv(s)["success"] == "false" for s in refused))

    # 4. Bad maps: zero resolution, data size ≠ width × height → refused, node still answers.
    peer.map_w.write(grid_msg(data, resolution=0.0))
    peer.pump(10.0, lambda: "resolution 0 m/cell" in log_text(log))
    peer.map_w.write(grid_msg(data[:-7]))
    peer.pump(10.0, lambda: "39993 cells" in log_text(log))
    text = log_text(log)
    check("zero-resolution map refused with a warning",
          "/map refused" in text and "resolution 0 m/cell" in text)
    check("map with data size ≠ width × height refused with a warning",
          "39993 cells but width × height" in text)
    rep, _ = peer.replan("after_bad_maps")
    check("after the bad maps the node still answers /replan with a path (map kept)",
          rep is not None and rep.success and len(rep.trajectory.poses) > 10,
          rep.message if rep else "no answer")

    # 5. A negative radius: that obstacle skipped, the others applied.
    peer.obstacles = [(1, 2.0, 8.8, 0.1, 0.0, 0.3), (2, 8.5, 8.8, -0.1, 0.0, 0.3),
                      (99, 3.0, 3.0, 0.0, 0.0, -0.2)]
    n_per = len(peer.diag_events("periodic"))
    peer.pump(4.0, lambda: len(peer.diag_events("periodic")) >= n_per + 2)
    text = log_text(log)
    per = peer.diag_events("periodic")
    check("obstacle with a negative radius skipped with a warning",
          "obstacle 99: radius -0.2 m is negative: skipped" in text)
    check("the other obstacles still applied (periodic status: 2 obstacles)",
          len(per) > n_per and kv(per[-1])["obstacles"] == "2", str(kv(per[-1])) if per else "")

    # 6. The goal enclosed by pedestrians: /replan success false with the reason.
    ring = [(10 + k, GOAL[0] + math.cos(k * math.pi / 4), GOAL[1] + math.sin(k * math.pi / 4),
             0.0, 0.0, 0.3) for k in range(8)]
    peer.obstacles = ring
    n_per = len(peer.diag_events("periodic"))
    peer.pump(4.0, lambda: any(kv(s)["obstacles"] == "8" for s in peer.diag_events("periodic")[n_per:]))
    rep, _ = peer.replan("tracking_error")
    check("goal enclosed by pedestrians: /replan success false with a reason",
          rep is not None and not rep.success and "no path" in rep.message
          and len(rep.trajectory.poses) == 0, rep.message if rep else "no answer")
    peer.pump(1.0)
    fails = [s for s in peer.diag_events("replan") if kv(s)["success"] == "false"]
    check("a failed `replan` status, level WARN, path_length_m nan",
          len(fails) == 1 and fails[0].level == 1 and kv(fails[0])["path_length_m"] == "nan"
          and kv(fails[0])["reason"] == "tracking_error", str([kv(s) for s in fails]))
    peer.obstacles = []
    n_per = len(peer.diag_events("periodic"))
    peer.pump(4.0, lambda: any(kv(s)["obstacles"] == "0" for s in peer.diag_events("periodic")[n_per:]))
    rep, _ = peer.replan("operator")
    check("pedestrians gone: /replan success again", rep is not None and rep.success,
          rep.message if rep else "no answer")

    # 7. A new map (with a walled-in pocket around (8, 8)) re-applies the goal and re-plans
    # (event map); a goal inside the pocket is accepted (a free cell) but has no path.
    n_plans = len(peer.plans)
    pocket = walled_pocket(data)
    peer.map_w.write(grid_msg(pocket))
    peer.pump(10.0, lambda: len(peer.plans) > n_plans and peer.diag_events("map"))
    maps = peer.diag_events("map")
    check("a new map re-plans: /plan and a `map` status with success",
          len(peer.plans) > n_plans and len(maps) == 1 and kv(maps[0])["success"] == "true",
          str([kv(s) for s in maps]))
    n_plans = len(peer.plans)
    n_goals = len(peer.diag_events("goal"))
    peer.send_goal(*POCKET_GOAL)
    peer.pump(10.0, lambda: len(peer.diag_events("goal")) > n_goals)
    goals = peer.diag_events("goal")[n_goals:]
    check("goal enclosed by walls: a failed `goal` status with the reason, no new /plan",
          len(goals) == 1 and kv(goals[0])["success"] == "false" and goals[0].level == 1
          and "no path" in kv(goals[0])["message"] and len(peer.plans) == n_plans,
          str([kv(s) for s in goals]))
    rep, _ = peer.replan("operator")
    check("goal enclosed by walls: /replan success false with a reason",
          rep is not None and not rep.success and "no path" in rep.message,
          rep.message if rep else "no answer")

    rc = stop_node(proc)
    text = log_text(log)
    check("SIGINT ends the node cleanly", rc == 0, f"exit {rc}")
    check("timing summary logged at shutdown", "timing replan: n=" in text
          and "timing obstacle_update: n=" in text)
    if not all(results):
        print(text[-6000:])

    # 8. A second node whose /map is remapped to /map_late: a goal before any map waits and
    # is planned (event goal) when the map arrives.
    proc2, log2 = start_node(exe, work, ["-r", "/map:=/map_late"], "planner2.log")
    try:
        late_w = DataWriter(peer.dp, Topic(peer.dp, "rt/map_late", OccupancyGrid), qos=peer.latched)
        n_per = len(peer.diag_events("periodic"))
        peer.pump(20.0, lambda: len(peer.diag_events("periodic")) > n_per and peer.matched(peer.goal_w))
        n_plans = len(peer.plans)
        n_goals = len(peer.diag_events("goal"))
        peer.send_goal(*GOAL)
        waited = peer.pump(10.0, lambda: "received before /map" in log_text(log2))
        check("second node: a goal before the map is kept (logged), no /plan yet",
              waited and len(peer.plans) == n_plans)
        late_w.write(grid_msg(data))
        peer.pump(20.0, lambda: len(peer.diag_events("goal")) > n_goals)
        goals = peer.diag_events("goal")[n_goals:]
        check("second node: the map arrives → /plan and a `goal` status with success",
              len(peer.plans) > n_plans and len(goals) == 1 and kv(goals[0])["success"] == "true",
              str([kv(s) for s in goals]))
        rc = stop_node(proc2)
        check("second node: SIGINT ends it cleanly", rc == 0, f"exit {rc}")
        if not all(results):
            print(log_text(log2)[-3000:])
    finally:
        if proc2.poll() is None:
            proc2.kill()
    return finish()


def run_load(peer, proc, log, seconds):
    rnd = random.Random(7)
    peds = []
    for i in range(10):
        x, y = rnd.uniform(3.0, 8.5), rnd.uniform(1.5, 8.5)
        a = rnd.uniform(0, 2 * math.pi)
        v = rnd.uniform(0.1, 0.5)
        peds.append([i, x, y, v * math.cos(a), v * math.sin(a), 0.3])
    last = [peer.now()]

    def moving(t):
        dt = t - last[0]
        last[0] = t
        for p in peds:
            p[1] += p[3] * dt
            p[2] += p[4] * dt
            if not 0.3 < p[1] < 9.7:
                p[3] = -p[3]
            if not 0.3 < p[2] < 9.7:
                p[4] = -p[4]
        return [tuple(p) for p in peds]

    peer.obstacles = moving
    up = peer.pump(20.0, lambda: peer.matched(peer.goal_w))
    check("node up", up)
    peer.send_goal(*GOAL)
    peer.pump(20.0, lambda: bool(peer.plans))
    check("/plan received", bool(peer.plans))
    n0 = len(peer.diag_events("periodic"))
    cpu0, wall0, sent0 = cpu_seconds(proc.pid), time.time(), peer.obs_sent
    answered = 0
    while time.time() < wall0 + seconds:
        peer.pump(1.0)
        rep, _ = peer.replan("load", timeout=5.0)
        answered += rep is not None
    cpu1, wall1, sent1 = cpu_seconds(proc.pid), time.time(), peer.obs_sent
    check("every /replan of the load run answered", answered > 0
          and answered == len([s for s in peer.diag_events("replan")]), f"{answered}")
    print(f"LOAD node CPU {100 * (cpu1 - cpu0) / (wall1 - wall0):.1f} % of one core over "
          f"{wall1 - wall0:.1f} s; /obstacles sent {(sent1 - sent0) / (wall1 - wall0):.1f} Hz")
    per = peer.diag_events("periodic")[n0:]
    upd = sorted(float(kv(s)["obstacle_update_ms"]) for s in per if kv(s)["obstacle_update_ms"] != "nan")
    nodes = [int(kv(s)["nodes"]) for s in per]
    counts = [int(kv(s)["obstacle_updates"]) for s in per]
    if upd:
        rate = (counts[-1] - counts[0]) / max(1, len(per) - 1)
        print(f"LOAD periodic statuses {len(per)}: obstacle_update_ms p50 {upd[len(upd) // 2]:.3f} "
              f"max {upd[-1]:.3f}; nodes {nodes[0]}..{nodes[-1]}; updates/s {rate:.1f}")
    rc = stop_node(proc)
    text = log_text(log)
    for line in text.splitlines():
        if "timing " in line:
            print("LOAD", line.split("timing ", 1)[1])
    check("SIGINT ends the node cleanly", rc == 0, f"exit {rc}")
    return finish()


def cpu_seconds(pid):
    """User + system CPU time of a process, s (Linux /proc)."""
    with open(f"/proc/{pid}/stat") as f:
        fields = f.read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


if __name__ == "__main__":
    sys.exit(main())
