//! The DDS peer of the controller node's test (`tests/dds.rs`): a simulated wheelchair, its
//! clock and a planner, talking to a real `folla_controller` process over DDS.
//!
//! ```text
//! controller_dds_peer SCENARIO NODE_EXE OUT_DIR PARAMS_FILE      (inside launch_scripts/netns)
//! ```
//! Starts `NODE_EXE --ros-args --params-file PARAMS_FILE -p use_sim_time:=true ...` (its log
//! in `OUT_DIR/node.log`),
//! publishes `/clock` (sim time = 100 s + wall time since start, 100 Hz), `/tf_static`
//! map → odom (identity), and from a unicycle that integrates the received `/cmd_vel_nav`
//! exactly, `/tf` odom → base_link and `/odom` at 50 Hz. Once the node's first command
//! arrives it publishes a `/plan` (straight line, trapezoidal time law 0.3 m/s, 0.3 m/s²,
//! one pose every 0.2 s). Then, by SCENARIO:
//!
//! - `track`: a corridor on `/map` (walls beyond |y| = 1 m); follows the plan; bad input at plan time 3.5–5.25 s (obstacles with NaN and
//!   negative radius, a plan with a repeated stamp, a plan in frame `odom`, obstacles in frame
//!   `odom`); `/odom` stops at 6 s while `/clock` and `/tf` go on; SIGINT at 9 s.
//! - `replan`: the wheelchair is held still; `/replan` is served, each answer 1.5 s (wall)
//!   late, with a trajectory from the current P towards +y; the wheelchair is released when
//!   the answer goes out; SIGINT 7 s after the first answer, while moving.
//! - `planner_dies`: no `/replan` server; the wheelchair is held for the first 2 s of the
//!   plan, then follows; SIGINT at 11 s.
//! - `crossing`: a pedestrian (radius 0.3 m) walks across the line at 0.4 m/s, timed to meet
//!   the wheelchair's centre at x = 2 m; `/obstacles` at 15 Hz (its true position and
//!   velocity); the peer records the centre distance; SIGINT at 13 s.
//!
//! After SIGINT it keeps listening until the node has exited, then writes everything it saw
//! to `OUT_DIR/result.json` (commands, states with the peer's own tracking error, the node's
//! diagnostics, replan calls, events); the test makes the assertions.

use std::collections::BTreeMap;
use std::path::PathBuf;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use anyhow::{bail, Context as _};
use folla_msgs::diagnostic_msgs::DiagnosticArray;
use folla_msgs::folla_msgs::{Obstacle as ObstacleMsg, ObstacleArray, Replan, ReplanResponse};
use folla_msgs::geometry_msgs::{
    Point, Pose, PoseStamped, PoseWithCovariance, Quaternion, Transform, TransformStamped, Twist,
    TwistWithCovariance, Vector3,
};
use folla_msgs::nav_msgs::{MapMetaData, OccupancyGrid, Odometry, Path};
use folla_msgs::rosgraph_msgs::Clock;
use folla_msgs::std_msgs::Header;
use folla_msgs::tf2_msgs::TFMessage;
use folla_msgs::visualization_msgs::MarkerArray;
use folla_msgs::Time;
use folla_ros::ros2_client::qos::{History, QosProfile};
use folla_ros::ros2_client::RmwRequestId;
use folla_ros::{qos, run_node_with_args, ServiceServer};
use folla_types::{NodeParameters, ParamError};
use futures::StreamExt;
use serde_json::{json, Value};

/// Sim time at the peer's start, s.
const T0: f64 = 100.0;
/// Feedback-linearisation offset ε of the node's default parameters, m.
const EPSILON: f64 = 0.25;
/// Cruise speed and acceleration of the plans' time law.
const PLAN_SPEED: f64 = 0.3;
const PLAN_ACC: f64 = 0.3;
/// One pose every this many seconds.
const PLAN_DT: f64 = 0.2;
/// Sim time from the first `/replan` answer to SIGINT in the `replan` scenario, s: the chair
/// turns 90° in place within its angular acceleration limit (at least 2.3 s at 1.2 rad/s²)
/// and then converges onto the new trajectory.
const REPLAN_RUN_S: f64 = 7.0;
/// Wall delay of each `/replan` answer in the `replan` scenario, s.
const REPLAN_DELAY: f64 = 1.5;

/// The peer takes no ROS parameters.
#[derive(Debug, Clone, Default, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
struct PeerParams {}

impl NodeParameters for PeerParams {
    fn validate(&self) -> Result<(), ParamError> {
        Ok(())
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Scenario {
    Track,
    Replan,
    PlannerDies,
    Crossing,
}

impl Scenario {
    fn parse(s: &str) -> anyhow::Result<Self> {
        Ok(match s {
            "track" => Scenario::Track,
            "replan" => Scenario::Replan,
            "planner_dies" => Scenario::PlannerDies,
            "crossing" => Scenario::Crossing,
            _ => bail!("unknown scenario `{s}` (track, replan, planner_dies, crossing)"),
        })
    }

    /// The node's parameter overrides.
    fn node_params(self) -> &'static [&'static str] {
        match self {
            Scenario::Track | Scenario::Crossing => &[],
            // The peer measures P against its plan to the end: P's reference as planned, not
            // shifted for C's arrival.
            Scenario::Replan => &[
                "epsilon_max:=0.4",
                "replan_cooldown:=0.5",
                "arrival_blend:=0.0",
            ],
            Scenario::PlannerDies => &["epsilon_max:=0.3", "replan_timeout:=1.5"],
        }
    }
}

/// A plan: (t, x, y) every `PLAN_DT`, as published.
#[derive(Debug, Clone)]
struct Plan {
    pts: Vec<(f64, f64, f64)>,
}

impl Plan {
    /// A straight line from `a` along `heading`, `length` m long, starting at rest at `t0`
    /// with a trapezoidal time law.
    fn straight(a: (f64, f64), heading: f64, length: f64, t0: f64) -> Self {
        let t_acc = PLAN_SPEED / PLAN_ACC;
        let d_acc = 0.5 * PLAN_ACC * t_acc * t_acc;
        let t_cruise = (length - 2.0 * d_acc).max(0.0) / PLAN_SPEED;
        let total = 2.0 * t_acc + t_cruise;
        let s = |tau: f64| -> f64 {
            if tau < t_acc {
                0.5 * PLAN_ACC * tau * tau
            } else if tau < t_acc + t_cruise {
                d_acc + PLAN_SPEED * (tau - t_acc)
            } else {
                let r = (total - tau).max(0.0);
                length - 0.5 * PLAN_ACC * r * r
            }
        };
        let (c, sn) = (heading.cos(), heading.sin());
        let mut pts: Vec<(f64, f64, f64)> = Vec::new();
        let n = (total / PLAN_DT).ceil() as usize;
        for k in 0..=n {
            let tau = (k as f64 * PLAN_DT).min(total);
            if pts.last().is_some_and(|p| t0 + tau <= p.0 + 1e-6) {
                continue;
            }
            let d = s(tau);
            pts.push((t0 + tau, a.0 + c * d, a.1 + sn * d));
        }
        Self { pts }
    }

    /// Position at `t` (linear between poses, clamped at the ends).
    fn sample(&self, t: f64) -> (f64, f64) {
        let first = self.pts[0];
        let last = self.pts[self.pts.len() - 1];
        if t <= first.0 {
            return (first.1, first.2);
        }
        if t >= last.0 {
            return (last.1, last.2);
        }
        let i = self.pts.partition_point(|p| p.0 <= t);
        let (p0, p1) = (self.pts[i - 1], self.pts[i]);
        let f = (t - p0.0) / (p1.0 - p0.0);
        (p0.1 + f * (p1.1 - p0.1), p0.2 + f * (p1.2 - p0.2))
    }

    fn end(&self) -> (f64, f64) {
        let last = self.pts[self.pts.len() - 1];
        (last.1, last.2)
    }

    fn to_path(&self, frame: &str) -> Path {
        let yaw = match (self.pts.first(), self.pts.last()) {
            (Some(a), Some(b)) => (b.2 - a.2).atan2(b.1 - a.1),
            _ => 0.0,
        };
        Path {
            header: Header::new(Time::from_seconds(self.pts[0].0), frame),
            poses: self
                .pts
                .iter()
                .map(|&(t, x, y)| PoseStamped {
                    header: Header::new(Time::from_seconds(t), frame),
                    pose: Pose::from_xy_yaw(x, y, yaw),
                })
                .collect(),
        }
    }
}

/// The simulated wheelchair: a unicycle driven exactly by the last command.
#[derive(Debug, Clone, Copy)]
struct Unicycle {
    x: f64,
    y: f64,
    yaw: f64,
    v: f64,
    omega: f64,
}

impl Unicycle {
    fn advance(&mut self, dt: f64, held: bool) {
        if held || dt <= 0.0 {
            return;
        }
        let (v, w) = (self.v, self.omega);
        if w.abs() < 1e-9 {
            self.x += v * self.yaw.cos() * dt;
            self.y += v * self.yaw.sin() * dt;
        } else {
            let y1 = self.yaw + w * dt;
            self.x += v / w * (y1.sin() - self.yaw.sin());
            self.y -= v / w * (y1.cos() - self.yaw.cos());
        }
        self.yaw += w * dt;
    }

    /// Point P, ε ahead of the axle.
    fn p(&self) -> (f64, f64) {
        (
            self.x + EPSILON * self.yaw.cos(),
            self.y + EPSILON * self.yaw.sin(),
        )
    }
}

/// The node process; killed on drop if still running.
struct NodeProcess(Child);

impl Drop for NodeProcess {
    fn drop(&mut self) {
        if matches!(self.0.try_wait(), Ok(None)) {
            let _ = self.0.kill();
            let _ = self.0.wait();
        }
    }
}

fn vec3(x: f64, y: f64, z: f64) -> Vector3 {
    Vector3 { x, y, z }
}

fn obstacle(id: u32, x: f64, y: f64, radius: f64) -> ObstacleMsg {
    ObstacleMsg {
        id,
        position: Point::new(x, y, 0.0),
        velocity: vec3(0.0, 0.0, 0.0),
        radius,
    }
}

/// A depth-`n` version of a reader QoS, so no command or diagnostic is lost to the test.
fn deep(q: QosProfile, n: usize) -> QosProfile {
    q.history(History::KeepLast { depth: n })
}

/// The `track` scenario's map: a corridor along x, walls (0.5 m thick) beyond |y| = 1 m,
/// x from −1 to 7 m, 0.05 m cells.
fn corridor() -> OccupancyGrid {
    let (res, w, h) = (0.05_f32, 160_u32, 60_u32);
    let origin = (-1.0, -1.5);
    let data = (0..h)
        .flat_map(|r| {
            let y = origin.1 + (f64::from(r) + 0.5) * f64::from(res);
            (0..w).map(move |_| if y.abs() > 1.0 { 100 } else { 0 })
        })
        .collect();
    OccupancyGrid {
        header: Header::new(Time::from_seconds(T0), "map"),
        info: MapMetaData {
            map_load_time: Time::from_seconds(T0),
            resolution: res,
            width: w,
            height: h,
            origin: Pose::from_xy_yaw(origin.0, origin.1, 0.0),
        },
        data,
    }
}

/// The `crossing` pedestrian's centre at plan time `rel`: along x = 2 m at +0.4 m/s, at
/// y = 0 when the wheelchair's centre C would be there on the plan (P, ε ahead, at 2.25 m:
/// plan time 1 + (2.25 − 0.25 − 0.15) / 0.3 s).
fn crossing_pedestrian(rel: f64) -> (f64, f64) {
    let meet = 1.0 + (2.0 - 0.15) / PLAN_SPEED;
    (2.0, 0.4 * (rel - meet))
}

/// True the first time `rel ≥ at`; records event `name` at sim time `t`.
fn once(
    events: &mut BTreeMap<&'static str, f64>,
    rel: f64,
    t: f64,
    name: &'static str,
    at: f64,
) -> bool {
    if rel >= at && !events.contains_key(name) {
        events.insert(name, t);
        true
    } else {
        false
    }
}

/// The DDS peer of the controller's test: a simulated wheelchair, its clock and a planner.
#[derive(clap::Parser)]
#[command(version)]
struct Cli {
    /// track | replan | planner_dies | crossing
    #[arg(value_parser = Scenario::parse)]
    scenario: Scenario,
    /// The folla_controller binary to start.
    node_exe: String,
    /// Where node.log and result.json go.
    out_dir: PathBuf,
    /// The controller's parameter file.
    params_file: String,
}

fn main() -> std::process::ExitCode {
    run_node_with_args::<PeerParams, Cli, _, _, anyhow::Error>(
        "controller_dds_peer",
        |mut rt, cli| async move {
            let Cli {
                scenario,
                node_exe,
                out_dir,
                params_file,
            } = cli;

            // Publishers with the QoS of the driver and the planner (docs/interfaces.md, "Topics").
            let clock_pub = rt.publisher::<Clock>("/clock", qos::clock())?;
            let tf_static_pub = rt.publisher::<TFMessage>("/tf_static", qos::tf_static())?;
            let tf_pub = rt.publisher::<TFMessage>("/tf", qos::tf())?;
            let odom_pub = rt.publisher::<Odometry>("/odom", qos::odom())?;
            let plan_pub = rt.publisher::<Path>("/plan", qos::latched())?;
            let obstacles_pub = rt.publisher::<ObstacleArray>("/obstacles", qos::command())?;
            let map_pub = rt.publisher::<OccupancyGrid>("/map", qos::latched())?;
            // Readers deeper than the writers' keep-last 1, so the record is complete.
            let cmd_sub =
                rt.subscription::<Twist>("/cmd_vel_nav", deep(qos::command_subscriber(), 200))?;
            let diag_sub = rt.subscription::<DiagnosticArray>(
                "/mpc_controller/diagnostics",
                deep(qos::command_subscriber(), 200),
            )?;
            let markers_sub = rt.subscription::<MarkerArray>(
                "/mpc_controller/markers",
                qos::command_subscriber(),
            )?;
            let server: Option<ServiceServer<Replan>> = match scenario {
                Scenario::Replan => Some(rt.service_server::<Replan>("/replan")?),
                _ => None,
            };
            let stop = rt.shutdown();

            let identity = TFMessage {
                transforms: vec![TransformStamped {
                    header: Header::new(Time::from_seconds(T0), "map"),
                    child_frame_id: "odom".into(),
                    transform: Transform {
                        translation: vec3(0.0, 0.0, 0.0),
                        rotation: Quaternion::from_yaw(0.0),
                    },
                }],
            };
            tf_static_pub
                .publish(identity)
                .map_err(|e| anyhow::anyhow!("/tf_static: {e:?}"))?;

            if scenario == Scenario::Track {
                map_pub
                    .publish(corridor())
                    .map_err(|e| anyhow::anyhow!("/map: {e:?}"))?;
            }

            let log = std::fs::File::create(out_dir.join("node.log")).context("node.log")?;
            let mut cmd = Command::new(&node_exe);
            cmd.args(["--ros-args", "--params-file", &params_file]);
            cmd.args(["-p", "use_sim_time:=true"]);
            for p in scenario.node_params() {
                cmd.args(["-p", p]);
            }
            let child = cmd
                .env("RUST_LOG", "info,rustdds=error")
                .stdin(Stdio::null())
                .stdout(log.try_clone()?)
                .stderr(log)
                .spawn()
                .with_context(|| format!("starting {node_exe}"))?;
            let mut node = NodeProcess(child);

            let start = Instant::now();
            let now = || T0 + start.elapsed().as_secs_f64();
            let mut chair = Unicycle {
                x: 0.0,
                y: 0.0,
                yaw: 0.0,
                v: 0.0,
                omega: 0.0,
            };
            let mut held = matches!(scenario, Scenario::Replan | Scenario::PlannerDies);
            let mut odom_on = true;
            let mut t_last = now();
            let mut tick: u64 = 0;
            let mut plan: Option<Plan> = None;
            let mut plan_t0 = f64::NAN;
            let mut node_up: Option<f64> = None;
            let mut events: BTreeMap<&'static str, f64> = BTreeMap::new();
            let mut cmds: Vec<Value> = Vec::new();
            let mut states: Vec<Value> = Vec::new();
            let mut diags: Vec<Value> = Vec::new();
            let mut replans: Vec<Value> = Vec::new();
            let mut in_flight: usize = 0;
            let mut max_in_flight: usize = 0;
            let mut pending: Vec<(Instant, RmwRequestId, usize)> = Vec::new();
            let mut markers: usize = 0;
            let mut marker_ns: std::collections::BTreeSet<String> = Default::default();
            let mut min_ped_distance = f64::INFINITY;
            let mut next_obstacles = 0.0_f64;
            let mut marker_errors: usize = 0;
            let mut sigint_at: Option<Instant> = None;
            let mut node_exit: Option<i32> = None;
            let mut done_at: Option<Instant> = None;
            let mut error: Option<String> = None;

            let cmd_stream = cmd_sub.async_stream();
            let diag_stream = diag_sub.async_stream();
            let markers_stream = markers_sub.async_stream();
            futures::pin_mut!(cmd_stream, diag_stream, markers_stream);
            let mut interval = tokio::time::interval(Duration::from_millis(10));
            interval.set_missed_tick_behavior(tokio::time::MissedTickBehavior::Skip);

            loop {
                tokio::select! {
                    _ = stop.wait() => break,
                    m = cmd_stream.next() => {
                        let Some(Ok((m, _))) = m else { continue };
                        let t = now();
                        let (v, w) = (m.linear.x, m.angular.z);
                        cmds.push(json!([t, v, w]));
                        // A non-finite command never moves the chair (and fails the test).
                        let ok = v.is_finite() && w.is_finite();
                        chair.v = if ok { v } else { 0.0 };
                        chair.omega = if ok { w } else { 0.0 };
                        if node_up.is_none() {
                            node_up = Some(t);
                        }
                    }
                    m = diag_stream.next() => {
                        let Some(Ok((m, _))) = m else { continue };
                        for s in &m.status {
                            let values: BTreeMap<String, String> =
                                s.values.iter().map(|kv| (kv.key.clone(), kv.value.clone())).collect();
                            diags.push(json!({"t": now(), "level": s.level, "name": s.name,
                                              "message": s.message, "values": values}));
                        }
                    }
                    m = markers_stream.next() => match m {
                        Some(Ok((m, _))) => {
                            markers += 1;
                            marker_ns.extend(m.markers.iter().map(|mk| mk.ns.clone()));
                        }
                        Some(Err(e)) => {
                            marker_errors += 1;
                            tracing::warn!("~/markers: {e}");
                        }
                        None => {}
                    },
                    r = async {
                        match &server {
                            Some(s) => s.next_request().await,
                            None => std::future::pending().await,
                        }
                    } => {
                        match r {
                            Ok((id, req)) => {
                                let t = now();
                                in_flight += 1;
                                max_in_flight = max_in_flight.max(in_flight);
                                replans.push(json!({"t_request": t, "reason": req.reason,
                                                    "tracking_error": req.tracking_error,
                                                    "in_flight": in_flight, "t_response": null}));
                                pending.push((
                                    Instant::now() + Duration::from_secs_f64(REPLAN_DELAY),
                                    id,
                                    replans.len() - 1,
                                ));
                            }
                            Err(e) => tracing::warn!("bad /replan request: {e}"),
                        }
                    }
                    _ = interval.tick() => {
                        let t = now();
                        tick += 1;
                        chair.advance(t - t_last, held);
                        t_last = t;
                        let stamp = Time::from_seconds(t);
                        let _ = clock_pub.publish(Clock { clock: stamp });
                        if tick.is_multiple_of(2) {
                            let tf = TFMessage {
                                transforms: vec![TransformStamped {
                                    header: Header::new(stamp, "odom"),
                                    child_frame_id: "base_link".into(),
                                    transform: Transform {
                                        translation: vec3(chair.x, chair.y, 0.0),
                                        rotation: Quaternion::from_yaw(chair.yaw),
                                    },
                                }],
                            };
                            let _ = tf_pub.publish(tf);
                            let (v, w) = if held { (0.0, 0.0) } else { (chair.v, chair.omega) };
                            if odom_on {
                                let odom = Odometry {
                                    header: Header::new(stamp, "odom"),
                                    child_frame_id: "base_link".into(),
                                    pose: PoseWithCovariance {
                                        pose: Pose::from_xy_yaw(chair.x, chair.y, chair.yaw),
                                        ..PoseWithCovariance::default()
                                    },
                                    twist: TwistWithCovariance {
                                        twist: Twist {
                                            linear: vec3(v, 0.0, 0.0),
                                            angular: vec3(0.0, 0.0, w),
                                        },
                                        ..TwistWithCovariance::default()
                                    },
                                };
                                let _ = odom_pub.publish(odom);
                            }
                            let p = chair.p();
                            let err = plan.as_ref().map(|pl| {
                                let r = pl.sample(t);
                                (p.0 - r.0).hypot(p.1 - r.1)
                            });
                            let rel = t - plan_t0;
                            let ped = (scenario == Scenario::Crossing && rel.is_finite())
                                .then(|| crossing_pedestrian(rel));
                            states.push(json!([
                                t,
                                chair.x,
                                chair.y,
                                chair.yaw,
                                err,
                                ped.map(|p| p.0),
                                ped.map(|p| p.1)
                            ]));
                        }

                        // Answers due (replan scenario).
                        if let Some(s) = &server {
                            let due: Vec<_> = pending
                                .iter()
                                .filter(|(d, _, _)| Instant::now() >= *d)
                                .map(|(_, id, k)| (*id, *k))
                                .collect();
                            pending.retain(|(d, _, _)| Instant::now() < *d);
                            for (id, k) in due {
                                let p = chair.p();
                                let new = Plan::straight(p, std::f64::consts::FRAC_PI_2, 2.0, t + 0.2);
                                let resp = ReplanResponse {
                                    success: true,
                                    message: "replanned towards +y".into(),
                                    trajectory: new.to_path("map"),
                                };
                                match s.respond(id, resp).await {
                                    Ok(()) => {
                                        replans[k]["t_response"] = json!(t);
                                        replans[k]["new_start"] = json!([p.0, p.1]);
                                        plan = Some(new);
                                        held = false;
                                        events.entry("release").or_insert(t);
                                        events.entry("first_response").or_insert(t);
                                    }
                                    Err(e) => error = Some(format!("respond: {e}")),
                                }
                                in_flight = in_flight.saturating_sub(1);
                            }
                        }

                        // The node's first command: publish the plan.
                        if let (Some(_), None) = (node_up, plan.as_ref()) {
                            plan_t0 = t + 0.5;
                            let length = if scenario == Scenario::PlannerDies { 2.0 } else { 3.0 };
                            let pl = Plan::straight(chair.p(), 0.0, length, plan_t0);
                            if let Err(e) = plan_pub.publish(pl.to_path("map")) {
                                error = Some(format!("/plan: {e:?}"));
                            }
                            events.insert("plan_t0", plan_t0);
                            events.insert("plan_end_x", pl.end().0);
                            events.insert("plan_end_y", pl.end().1);
                            events.insert("plan_t_end", pl.pts[pl.pts.len() - 1].0);
                            plan = Some(pl);
                        }
                        if node_up.is_none() && start.elapsed() > Duration::from_secs(40) {
                            error = Some("no /cmd_vel_nav from the node within 40 s".into());
                            sigint_at.get_or_insert_with(Instant::now);
                        }
                        let rel = t - plan_t0; // NaN before the plan: no comparison holds
                        match scenario {
                            Scenario::Track => {
                                let bad = |frame: &str| ObstacleArray {
                                    header: Header::new(stamp, frame),
                                    obstacles: vec![
                                        obstacle(7, f64::NAN, 1.0, 0.3),
                                        obstacle(8, 2.0, 3.0, -0.2),
                                        obstacle(9, 1.5, 4.0, 0.3),
                                    ],
                                };
                                if once(&mut events, rel, t, "bad_obstacles", 3.5)
                                    || once(&mut events, rel, t, "bad_obstacles_2", 4.25)
                                    || once(&mut events, rel, t, "bad_obstacles_3", 5.25)
                                {
                                    let _ = obstacles_pub.publish(bad("map"));
                                }
                                if once(&mut events, rel, t, "bad_plan_stamps", 4.0) {
                                    // Towards −y, with a repeated stamp: must be refused.
                                    let mut p = Plan::straight(chair.p(), -1.2, 2.0, t).to_path("map");
                                    p.poses[3].header.stamp = p.poses[2].header.stamp;
                                    let _ = plan_pub.publish(p);
                                }
                                if once(&mut events, rel, t, "bad_plan_frame", 4.5) {
                                    let p = Plan::straight(chair.p(), -1.2, 2.0, t).to_path("odom");
                                    let _ = plan_pub.publish(p);
                                }
                                if once(&mut events, rel, t, "bad_obstacles_frame", 5.0) {
                                    let _ = obstacles_pub.publish(bad("odom"));
                                }
                                if once(&mut events, rel, t, "stale_from", 6.0) {
                                    odom_on = false;
                                }
                                if once(&mut events, rel, t, "sigint", 9.0) {
                                    sigint_at.get_or_insert_with(Instant::now);
                                }
                            }
                            Scenario::Replan => {
                                if let Some(&tr) = events.get("first_response") {
                                    if t >= tr + REPLAN_RUN_S && !events.contains_key("sigint") {
                                        events.insert("sigint", t);
                                        sigint_at.get_or_insert_with(Instant::now);
                                    }
                                } else if once(&mut events, rel, t, "sigint", 12.0) {
                                    error = Some("no /replan call within 12 s of the plan".into());
                                    sigint_at.get_or_insert_with(Instant::now);
                                }
                            }
                            Scenario::Crossing => {
                                if rel.is_finite() {
                                    let ped = crossing_pedestrian(rel);
                                    let d = (chair.x - ped.0).hypot(chair.y - ped.1);
                                    min_ped_distance = min_ped_distance.min(d);
                                    if t >= next_obstacles {
                                        next_obstacles = t + 1.0 / 15.0;
                                        let mut o = obstacle(7, ped.0, ped.1, 0.3);
                                        o.velocity = vec3(0.0, 0.4, 0.0);
                                        let _ = obstacles_pub.publish(ObstacleArray {
                                            header: Header::new(stamp, "map"),
                                            obstacles: vec![o],
                                        });
                                    }
                                }
                                if once(&mut events, rel, t, "sigint", 13.0) {
                                    sigint_at.get_or_insert_with(Instant::now);
                                }
                            }
                            Scenario::PlannerDies => {
                                if once(&mut events, rel, t, "release", 2.0) {
                                    held = false;
                                }
                                if once(&mut events, rel, t, "sigint", 11.0) {
                                    sigint_at.get_or_insert_with(Instant::now);
                                }
                            }
                        }

                        // Shutdown of the node, then the end of the run.
                        if let Some(at) = sigint_at {
                            if !events.contains_key("sigint_sent") {
                                events.insert("sigint_sent", t);
                                let pid = node.0.id().to_string();
                                let _ = Command::new("kill").args(["-INT", &pid]).status();
                            }
                            if node_exit.is_none() {
                                if let Ok(Some(st)) = node.0.try_wait() {
                                    node_exit = Some(st.code().unwrap_or(-1));
                                    events.insert("node_exited", t);
                                    done_at = Some(Instant::now() + Duration::from_millis(500));
                                } else if at.elapsed() > Duration::from_secs(10) {
                                    error.get_or_insert("node did not exit within 10 s of SIGINT".into());
                                    let _ = node.0.kill();
                                    done_at = Some(Instant::now());
                                }
                            }
                            if done_at.is_some_and(|d| Instant::now() >= d) {
                                break;
                            }
                        }
                    }
                }
            }

            let result = json!({
                "scenario": format!("{scenario:?}"),
                "error": error,
                "events": events,
                "cmds": cmds,
                "states": states,
                "diags": diags,
                "replans": replans,
                "max_in_flight": max_in_flight,
                "markers": markers,
                "marker_errors": marker_errors,
                "marker_namespaces": marker_ns,
                "min_ped_distance": min_ped_distance,
                "node_exit": node_exit,
            });
            std::fs::write(out_dir.join("result.json"), serde_json::to_vec(&result)?)
                .context("result.json")?;
            println!(
                "RESULT written ({} commands)",
                result["cmds"].as_array().map_or(0, Vec::len)
            );
            Ok(())
        },
    )
}
