//! `folla_planner` (node `/global_planner`): the RRTx global planner on ROS 2.
//!
//! ```text
//! folla_planner [--ros-args [--params-file FILE]... [-p name:=value]... [-r from:=to]...]
//! ```
//! Subscribes `/map` (nav_msgs/OccupancyGrid, transient local), `/obstacles`
//! (folla_msgs/ObstacleArray), `/goal_pose` (geometry_msgs/PoseStamped, best effort), `/odom`
//! (the wheelchair's speed), `/tf` + `/tf_static` (`map → base_link`, latest). Publishes
//! `/plan` (nav_msgs/Path, transient local, each pose stamped with the time law),
//! `~/diagnostics` and `~/markers`; serves `/replan` (folla_msgs/srv/Replan).
//!
//! # Behaviour
//! - A map refused (wrong frame, rotated origin, zero resolution, data size ≠ width × height)
//!   keeps the previous one; a new map rebuilds the planner and re-applies goal and
//!   pedestrians.
//! - A new goal re-roots the tree, grows `initial_iterations` (capped at `max_nodes`), and
//!   publishes `/plan` from point P = C + ε (cos θ, sin θ) (the point the controller tracks)
//!   at the speed `/odom` reports. A goal that arrives before the map waits for it. A goal
//!   that is not finite, not in `map`, outside the map or inside an (inflated) obstacle is
//!   refused with a warning and the previous goal stays.
//! - Each `/obstacles` message is one cycle, in the headless runner's order: the pedestrians
//!   update (an obstacle with a non-finite field, a negative radius or a repeated id is skipped
//!   with a warning, the others are applied), then the growth budget `iterations_per_cycle`
//!   in chunks, stopping at `cycle_time_cap` of wall time or at `max_nodes` nodes. Without
//!   `/obstacles` for a `cycle_period`, a timer runs the growth alone.
//! - `/replan` answers the current best path from P with a time law from the current speed
//!   (`success: false` + the reason otherwise) and republishes it on `/plan`.
//! - At shutdown: p50 / p99 / max of the replan, obstacle-update, growth and cycle times.
//!
//! # `~/diagnostics` (`/global_planner/diagnostics`)
//! diagnostic_msgs/DiagnosticArray, reliable, volatile, keep last 10, stamped with the node
//! clock; one DiagnosticStatus named `rrtx` per array.
//! - After every plan made (level OK, WARN when it failed), KeyValues exactly:
//!   `event` (`goal`: the first plan for a new goal; `replan`: a `/replan` call; `map`: a new
//!   map re-applied the goal; `retry`: a goal's first plan found no path and a later cycle's
//!   did; `goal_refused`: a goal was refused, no plan made), `reason` (the Replan request's
//!   reason, else ""), `success` (`true`/`false`), `plan_ms` (wall ms of that plan: joining
//!   the wheelchair to the tree, repair, extraction and time law, as the headless runner
//!   measures it; `%.3f`), `nodes` (graph size), `path_length_m` (`%.3f` or `nan`),
//!   `message` (the outcome, as in the `/replan` response). A goal's first plan that has to
//!   wait for a pose or a clock is published when it is made.
//! - Every second (level OK): `event` = `periodic`, `nodes`, `obstacle_update_ms` (the last
//!   update's wall ms, `%.3f` or `nan`), `obstacles` (pedestrians applied), `grow_ms` (the
//!   last cycle's growth, wall ms) and `obstacle_updates` (count since start).

mod convert;
mod diagnostics;

use diagnostics::{PeriodicRecord, PlanEvent, PlanRecord};
use folla_msgs::diagnostic_msgs::DiagnosticArray;
use folla_msgs::folla_msgs::{ObstacleArray, Replan, ReplanResponse};
use folla_msgs::geometry_msgs::PoseStamped;
use folla_msgs::nav_msgs::{OccupancyGrid, Odometry, Path};
use folla_msgs::visualization_msgs::MarkerArray;
use folla_planner::{PlanOutcome, Planner, PlannerParams};
use folla_ros::{
    qos, run_node, warn_throttled, Clock, LookupTime, NodeRuntime, TfBuffer, Throttle,
};
use folla_types::{GridMap, Vec2};
use futures::stream::{self, StreamExt};
use ros2_client::qos::{Durability, History, QosProfile, Reliability, WhenFull};
use ros2_client::Publisher;
use std::process::ExitCode;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

const NODE: &str = "global_planner";
/// Iterations per growth chunk: the wall-clock cap is checked between chunks (≈ 1 ms each at
/// a few thousand nodes).
const GROW_CHUNK: u32 = 25;
/// `~/markers` is refreshed every this many timer cycles (and after each plan).
const MARKER_EVERY: u32 = 10;
/// Period of the `periodic` diagnostics status.
const DIAGNOSTICS_PERIOD: Duration = Duration::from_secs(1);
/// Most timing samples kept per kind for the shutdown percentiles (the oldest half is
/// dropped beyond it, so a long run does not grow without bound).
const MAX_SAMPLES: usize = 200_000;

fn main() -> ExitCode {
    run_node::<PlannerParams, _, _, anyhow::Error>(NODE, run)
}

/// `~/diagnostics`: reliable (the orchestrator must not miss a plan record), volatile,
/// keep last 10 (a burst of plans is queued, not collapsed).
fn diagnostics_qos() -> QosProfile {
    QosProfile::publisher_default()
        .reliability(Reliability::Reliable {
            when_full: WhenFull::DEFAULT,
        })
        .durability(Durability::Volatile)
        .history(History::KeepLast { depth: 10 })
}

/// One received message, tagged with its source.
enum Input {
    Map(OccupancyGrid),
    Obstacles(ObstacleArray),
    Goal(PoseStamped),
    Odom(Box<Odometry>),
    Error(&'static str, String),
}

/// Publishers and shared inputs the node's handlers use.
struct Io {
    frame: String,
    plan_pub: Publisher<Path>,
    markers_pub: Publisher<MarkerArray>,
    diag_pub: Publisher<DiagnosticArray>,
    tf: Arc<Mutex<TfBuffer>>,
    clock: Clock,
    throttle: Throttle,
}

impl Io {
    fn publish_plan(&self, path: &Path) {
        if let Err(e) = self.plan_pub.publish(path.clone()) {
            warn_throttled!(self.throttle, "/plan", "/plan: {e:?}");
        }
    }

    fn publish_diagnostics(&self, msg: DiagnosticArray) {
        if let Err(e) = self.diag_pub.publish(msg) {
            warn_throttled!(self.throttle, "~/diagnostics", "~/diagnostics: {e:?}");
        }
    }

    fn publish_markers(&self, planner: Option<&Planner>) {
        let Some(p) = planner else {
            return;
        };
        let msg = convert::markers(self.clock.now(), &self.frame, &p.markers());
        if let Err(e) = self.markers_pub.publish(msg) {
            warn_throttled!(self.throttle, "~/markers", "~/markers: {e:?}");
        }
    }
}

/// Wall-time samples, ms, for the shutdown percentiles.
#[derive(Default)]
struct Timings {
    replan: Vec<f64>,
    obstacle_update: Vec<f64>,
    grow: Vec<f64>,
    cycle: Vec<f64>,
}

fn push_sample(v: &mut Vec<f64>, ms: f64) {
    if v.len() >= MAX_SAMPLES {
        v.drain(..MAX_SAMPLES / 2);
    }
    v.push(ms);
}

/// The node's state besides the library's planner.
struct State {
    params: PlannerParams,
    planner: Option<Planner>,
    /// The last accepted pedestrians (re-applied when a new map rebuilds the planner).
    obstacles: Vec<folla_types::Obstacle>,
    /// A goal received before any map, applied when the map arrives.
    pending_goal: Option<(String, Vec2)>,
    /// An accepted goal whose first plan is not made yet, with the event it will be published
    /// as: retried each cycle (`Goal`/`Map` while it waits for a pose or a clock, `Retry`
    /// once the planner has answered "no path").
    plan_pending: Option<PlanEvent>,
    /// Last forward speed from `/odom` (its magnitude, as the headless runner uses), m/s.
    speed: f64,
    said_no_map: bool,
    timings: Timings,
    last_obstacle_ms: Option<f64>,
    last_grow_ms: Option<f64>,
    obstacle_updates: u64,
    /// When growth last ran (an `/obstacles` cycle or the timer).
    last_grow: Instant,
}

/// Why no plan could be made (the `/replan` message).
enum NoPlan {
    NoMap,
    NoPose(String),
    NoClock,
    /// The planner ran and answered without a path (or refused an input).
    Outcome {
        message: String,
        plan_ms: f64,
    },
}

impl NoPlan {
    fn message(&self) -> String {
        match self {
            NoPlan::NoMap => "no map received yet".into(),
            NoPlan::NoPose(e) => format!("no wheelchair pose (tf map → base_link): {e}"),
            NoPlan::NoClock => "no /clock received yet (use_sim_time)".into(),
            NoPlan::Outcome { message, .. } => message.clone(),
        }
    }
}

/// A plan made: the `/plan` message and what the diagnostics report.
struct Made {
    path: Path,
    message: String,
    length: f64,
    plan_ms: f64,
}

async fn run(mut rt: NodeRuntime<PlannerParams>) -> anyhow::Result<()> {
    let params = rt.params().clone();

    // QoS as CONTRACT.md "Topics" says (the reasons are in folla_ros::qos):
    // /plan: reliable, transient local, keep last 1 — a controller started later gets it.
    let plan_pub = rt.publisher::<Path>("/plan", qos::latched())?;
    // ~/markers: reliable, volatile, keep last 1 — only the newest drawing counts.
    let markers_pub = rt.publisher::<MarkerArray>("~/markers", qos::command())?;
    // ~/diagnostics: reliable, volatile, keep last 10 (see diagnostics_qos).
    let diag_pub = rt.publisher::<DiagnosticArray>("~/diagnostics", diagnostics_qos())?;
    // /map: reliable transient local reader, so a map published before we started arrives.
    let map_sub = rt.subscription::<OccupancyGrid>("/map", qos::latched())?;
    // /obstacles: reliable keep last 1 (perception publishes reliable; only the newest counts).
    let obstacles_sub =
        rt.subscription::<ObstacleArray>("/obstacles", qos::command_subscriber())?;
    // /goal_pose: best effort keep last 1, matching RViz, `ros2 topic pub` and our CLI.
    let goal_sub = rt.subscription::<PoseStamped>("/goal_pose", qos::goal_subscriber())?;
    // /odom: reliable keep last 10 as the driver publishes it.
    let odom_sub = rt.subscription::<Odometry>("/odom", qos::odom())?;
    // /tf (reliable, keep last 100) and /tf_static (transient local) through folla_ros.
    let tf = rt.tf_listener()?;
    let replan_srv = rt.service_server::<Replan>("/replan")?;
    let stop = rt.shutdown();
    let io = Io {
        frame: params.global_frame.clone(),
        plan_pub,
        markers_pub,
        diag_pub,
        tf,
        clock: rt.clock(),
        throttle: Throttle::new(Duration::from_secs(5)),
    };

    let inputs = vec![
        map_sub
            .async_stream()
            .map(|m| match m {
                Ok((msg, _)) => Input::Map(msg),
                Err(e) => Input::Error("/map", e.to_string()),
            })
            .boxed(),
        obstacles_sub
            .async_stream()
            .map(|m| match m {
                Ok((msg, _)) => Input::Obstacles(msg),
                Err(e) => Input::Error("/obstacles", e.to_string()),
            })
            .boxed(),
        goal_sub
            .async_stream()
            .map(|m| match m {
                Ok((msg, _)) => Input::Goal(msg),
                Err(e) => Input::Error("/goal_pose", e.to_string()),
            })
            .boxed(),
        odom_sub
            .async_stream()
            .map(|m| match m {
                Ok((msg, _)) => Input::Odom(Box::new(msg)),
                Err(e) => Input::Error("/odom", e.to_string()),
            })
            .boxed(),
    ];
    let mut inputs = stream::select_all(inputs);
    let cycle_period = Duration::from_secs_f64(params.cycle_period);
    let mut tick = tokio::time::interval(cycle_period);
    tick.set_missed_tick_behavior(tokio::time::MissedTickBehavior::Delay);
    let mut diag_tick = tokio::time::interval(DIAGNOSTICS_PERIOD);
    diag_tick.set_missed_tick_behavior(tokio::time::MissedTickBehavior::Delay);

    let mut st = State {
        params: params.clone(),
        planner: None,
        obstacles: Vec::new(),
        pending_goal: None,
        plan_pending: None,
        speed: 0.0,
        said_no_map: false,
        timings: Timings::default(),
        last_obstacle_ms: None,
        last_grow_ms: None,
        obstacle_updates: 0,
        last_grow: Instant::now(),
    };
    tracing::info!(
        frame = %io.frame,
        max_nodes = params.max_nodes,
        epsilon = params.epsilon,
        "global planner started; waiting for /map"
    );

    let mut cycles: u32 = 0;
    loop {
        tokio::select! {
            _ = stop.wait() => break,
            req = replan_srv.next_request() => {
                let (id, req) = match req {
                    Ok(r) => r,
                    Err(e) => {
                        warn_throttled!(io.throttle, "/replan", "/replan: {e}");
                        continue;
                    }
                };
                let response = match st.make_plan(PlanEvent::Replan, &req.reason, &io) {
                    Ok(made) => {
                        tracing::info!(reason = %req.reason, tracking_error = req.tracking_error,
                            latency_ms = made.plan_ms, "replan: {}", made.message);
                        ReplanResponse { success: true, message: made.message, trajectory: made.path }
                    }
                    Err(e) => {
                        let message = e.message();
                        tracing::warn!(reason = %req.reason, "replan failed: {message}");
                        ReplanResponse { success: false, message, trajectory: Path::default() }
                    }
                };
                if let Err(e) = replan_srv.respond(id, response).await {
                    warn_throttled!(io.throttle, "/replan", "/replan: response not sent: {e}");
                }
            }
            i = inputs.next() => {
                let Some(input) = i else { break };
                if let Input::Obstacles(msg) = input {
                    // One perception cycle, in the headless runner's order: update, grow.
                    let update_ms = st.on_obstacles(&msg, &io);
                    st.grow(update_ms);
                } else if st.handle(input, &io) {
                    // A new goal (or map): plan at once from the wheelchair's actual state.
                    st.first_plan(&io);
                }
            }
            _ = tick.tick() => {
                cycles = cycles.wrapping_add(1);
                if st.last_grow.elapsed() >= cycle_period {
                    st.grow(None);
                }
                if st.plan_pending.is_some() {
                    st.first_plan(&io);
                }
                if cycles.is_multiple_of(MARKER_EVERY) {
                    io.publish_markers(st.planner.as_ref());
                }
            }
            _ = diag_tick.tick() => {
                let rec = PeriodicRecord {
                    nodes: st.nodes(),
                    obstacle_update_ms: st.last_obstacle_ms,
                    obstacles: st.obstacles.len(),
                    grow_ms: st.last_grow_ms,
                    obstacle_updates: st.obstacle_updates,
                };
                io.publish_diagnostics(diagnostics::periodic_status(io.clock.now(), &rec));
            }
        }
    }
    log_timings(&st.timings);
    tracing::info!("global planner stopped");
    Ok(())
}

impl State {
    fn nodes(&self) -> usize {
        self.planner
            .as_ref()
            .and_then(|p| p.stats())
            .map_or(0, |s| s.nodes)
    }

    /// Applies one message other than `/obstacles`; true when a goal was accepted (so a
    /// first plan is due, `plan_pending` says as which event).
    fn handle(&mut self, input: Input, io: &Io) -> bool {
        match input {
            Input::Error(topic, e) => {
                warn_throttled!(io.throttle, topic, "{topic}: {e}");
                false
            }
            Input::Odom(msg) => {
                match convert::odom_speed(&msg) {
                    Ok(v) => self.speed = v.abs(),
                    Err(e) => warn_throttled!(io.throttle, "/odom", "/odom dropped: {e}"),
                }
                false
            }
            Input::Map(msg) => match convert::grid_map(&msg, &io.frame) {
                Ok(map) => self.set_map(&map, io),
                // Not throttled: maps are rare (latched), each refusal is worth a line.
                Err(e) => {
                    tracing::warn!("/map refused (previous map kept): {e}");
                    false
                }
            },
            Input::Obstacles(msg) => {
                self.on_obstacles(&msg, io);
                self.grow(None);
                false
            }
            Input::Goal(msg) => {
                let (gframe, g) = match convert::goal(&msg) {
                    Ok(g) => g,
                    Err(e) => {
                        self.goal_refused(format!("/goal_pose refused: {e}"), io);
                        return false;
                    }
                };
                if self.planner.is_none() {
                    tracing::warn!(
                        x = g.x,
                        y = g.y,
                        "/goal_pose received before /map: it is kept and applied when the map arrives"
                    );
                    self.pending_goal = Some((gframe, g));
                    return false;
                }
                self.accept_goal(&gframe, g, PlanEvent::Goal, io)
            }
        }
    }

    /// A refused goal: a warning and a `goal_refused` status (no plan made).
    fn goal_refused(&mut self, message: String, io: &Io) {
        tracing::warn!("{message}");
        let rec = PlanRecord {
            event: PlanEvent::GoalRefused,
            reason: String::new(),
            success: false,
            plan_ms: 0.0,
            nodes: self.nodes(),
            path_length_m: None,
            message,
        };
        io.publish_diagnostics(diagnostics::plan_status(io.clock.now(), &rec));
    }

    /// Sets a goal on the planner (re-root + initial budget); true when accepted, and then
    /// the first plan is pending as `event`.
    fn accept_goal(&mut self, gframe: &str, g: Vec2, event: PlanEvent, io: &Io) -> bool {
        let Some(p) = self.planner.as_mut() else {
            return false;
        };
        match p.set_goal_in_frame(gframe, g) {
            Ok(()) => {
                let started = Instant::now();
                let rep = p.grow_initial();
                tracing::info!(
                    x = g.x,
                    y = g.y,
                    nodes = p.stats().map_or(0, |s| s.nodes),
                    added = rep.added,
                    ms = started.elapsed().as_secs_f64() * 1e3,
                    "new goal: tree re-rooted"
                );
                self.plan_pending = Some(event);
                true
            }
            Err(e) => {
                self.goal_refused(format!("/goal_pose refused (previous goal kept): {e}"), io);
                false
            }
        }
    }

    /// A new map: rebuild the planner, re-apply pedestrians and the goal (pending or current).
    fn set_map(&mut self, map: &GridMap, io: &Io) -> bool {
        let current = self
            .planner
            .as_ref()
            .and_then(|p| p.goal())
            .map(|g| (self.params.global_frame.clone(), g, PlanEvent::Map));
        let pending = self
            .pending_goal
            .take()
            .map(|(f, g)| (f, g, PlanEvent::Goal));
        let mut planner = match Planner::from_grid(self.params.clone(), map) {
            Ok(p) => p,
            Err(e) => {
                tracing::warn!("/map refused (previous map kept): {e}");
                return false;
            }
        };
        if let Err(e) = planner.update_obstacles(&self.obstacles) {
            tracing::warn!("pedestrians not re-applied to the new map: {e}");
        }
        tracing::info!(
            width = map.width(),
            height = map.height(),
            resolution = map.resolution(),
            "map received"
        );
        self.planner = Some(planner);
        self.said_no_map = false;
        self.plan_pending = None;
        match pending.or(current) {
            Some((f, g, event)) => self.accept_goal(&f, g, event, io),
            None => false,
        }
    }

    /// One `/obstacles` message: bad obstacles skipped with a warning, the rest applied.
    /// Returns the update's wall time, ms, when the planner's graph was updated.
    fn on_obstacles(&mut self, msg: &ObstacleArray, io: &Io) -> Option<f64> {
        let started = Instant::now();
        let (obs, skipped) = match convert::obstacles(msg, &io.frame) {
            Ok(x) => x,
            Err(e) => {
                warn_throttled!(io.throttle, "/obstacles", "/obstacles dropped: {e}");
                return None;
            }
        };
        for s in &skipped {
            warn_throttled!(
                io.throttle,
                "/obstacles skipped",
                "/obstacles: {s}: skipped"
            );
        }
        match self.planner.as_mut().map(|p| p.update_obstacles(&obs)) {
            Some(Err(e)) => {
                warn_throttled!(io.throttle, "/obstacles", "/obstacles dropped: {e}");
                return None;
            }
            Some(Ok(rep)) => tracing::trace!(?rep, "obstacle update"),
            None => {}
        }
        self.obstacles = obs;
        self.planner.as_ref()?;
        let ms = started.elapsed().as_secs_f64() * 1e3;
        push_sample(&mut self.timings.obstacle_update, ms);
        self.last_obstacle_ms = Some(ms);
        self.obstacle_updates += 1;
        Some(ms)
    }

    /// One growth budget: chunks until `iterations_per_cycle`, the wall cap or `max_nodes`.
    /// After an `/obstacles` update (`update_ms`, its wall time), the cycle's time (update +
    /// growth) is recorded too.
    fn grow(&mut self, update_ms: Option<f64>) {
        self.last_grow = Instant::now();
        let Some(p) = self.planner.as_mut() else {
            if !self.said_no_map {
                tracing::info!("no /map yet: cannot plan");
                self.said_no_map = true;
            }
            return;
        };
        if p.goal().is_none() {
            return;
        }
        let started = Instant::now();
        let deadline = started + Duration::from_secs_f64(self.params.cycle_time_cap);
        let mut left = self.params.iterations_per_cycle;
        while left > 0 && Instant::now() < deadline && !p.is_full() {
            let n = left.min(GROW_CHUNK);
            p.grow_capped(n);
            left -= n;
        }
        let ms = started.elapsed().as_secs_f64() * 1e3;
        push_sample(&mut self.timings.grow, ms);
        self.last_grow_ms = Some(ms);
        if let Some(u) = update_ms {
            push_sample(&mut self.timings.cycle, u + ms);
        }
    }

    /// The path from point P at the current speed, as a `/plan` message.
    fn plan_now(&mut self, io: &Io) -> Result<Made, NoPlan> {
        let eps = self.params.epsilon;
        let speed = self.speed;
        let Some(p) = self.planner.as_mut() else {
            return Err(NoPlan::NoMap);
        };
        if !io.clock.has_time() {
            return Err(NoPlan::NoClock);
        }
        let pose = match io.tf.lock() {
            Ok(b) => b
                .lookup_pose2(&io.frame, "base_link", LookupTime::Latest)
                .map_err(|e| NoPlan::NoPose(e.to_string()))?,
            Err(_) => return Err(NoPlan::NoPose("tf buffer poisoned".into())),
        };
        // The controller tracks P, ε ahead of the axle (section 4.1).
        let point_p = pose.position() + pose.heading() * eps;
        let now = io.clock.now_secs();
        let started = Instant::now();
        let result = p.plan(now, point_p, speed);
        let plan_ms = started.elapsed().as_secs_f64() * 1e3;
        match result {
            Ok(PlanOutcome::Found(path)) => {
                let message = PlanOutcome::Found(path.clone()).message();
                Ok(Made {
                    path: convert::path(io.clock.now(), &io.frame, &path.trajectory),
                    message,
                    length: path.length,
                    plan_ms,
                })
            }
            Ok(other) => Err(NoPlan::Outcome {
                message: other.message(),
                plan_ms,
            }),
            Err(e) => Err(NoPlan::Outcome {
                message: e.to_string(),
                plan_ms,
            }),
        }
    }

    /// Makes a plan for `event`; on success publishes `/plan`, its status and the markers; on
    /// failure publishes a failed status (except while a goal's first plan waits for a pose or
    /// a clock, which is retried, or a retry that still finds no path).
    fn make_plan(&mut self, event: PlanEvent, reason: &str, io: &Io) -> Result<Made, NoPlan> {
        let result = self.plan_now(io);
        let nodes = self.nodes();
        let rec = |success: bool, plan_ms: f64, length: Option<f64>, message: String| PlanRecord {
            event,
            reason: reason.to_string(),
            success,
            plan_ms,
            nodes,
            path_length_m: length,
            message,
        };
        match &result {
            Ok(made) => {
                if event == PlanEvent::Replan {
                    push_sample(&mut self.timings.replan, made.plan_ms);
                }
                // Any plan made for the current goal ends a pending first plan's retries.
                self.plan_pending = None;
                io.publish_plan(&made.path);
                let r = rec(true, made.plan_ms, Some(made.length), made.message.clone());
                io.publish_diagnostics(diagnostics::plan_status(io.clock.now(), &r));
                io.publish_markers(self.planner.as_ref());
            }
            Err(e) => {
                let waits = matches!(e, NoPlan::NoPose(_) | NoPlan::NoClock | NoPlan::NoMap);
                let publish = match event {
                    PlanEvent::Replan => true,
                    PlanEvent::Retry => false,
                    _ => !waits,
                };
                if event == PlanEvent::Replan {
                    if let NoPlan::Outcome { plan_ms, .. } = e {
                        push_sample(&mut self.timings.replan, *plan_ms);
                    }
                }
                if publish {
                    let plan_ms = match e {
                        NoPlan::Outcome { plan_ms, .. } => *plan_ms,
                        _ => 0.0,
                    };
                    let r = rec(false, plan_ms, None, e.message());
                    io.publish_diagnostics(diagnostics::plan_status(io.clock.now(), &r));
                }
            }
        }
        result
    }

    /// The first plan after a new goal (or map); retried each cycle until it is made.
    fn first_plan(&mut self, io: &Io) {
        let Some(event) = self.plan_pending else {
            return;
        };
        match self.make_plan(event, "", io) {
            Ok(made) => {
                tracing::info!(event = event.as_str(), "plan published: {}", made.message);
                self.plan_pending = None;
            }
            Err(e @ (NoPlan::NoPose(_) | NoPlan::NoClock | NoPlan::NoMap)) => {
                warn_throttled!(io.throttle, "first_plan", "plan waits: {}", e.message());
            }
            Err(e) => {
                // No path now (e.g. still growing): keep trying each cycle.
                warn_throttled!(io.throttle, "first_plan", "no plan yet: {}", e.message());
                self.plan_pending = Some(PlanEvent::Retry);
            }
        }
    }
}

/// Logs p50 / p99 / max of each timing, one line each (`timing KIND: n=… p50_ms=… p99_ms=…
/// max_ms=…`, parsed by the DDS check).
fn log_timings(t: &Timings) {
    for (kind, v) in [
        ("replan", &t.replan),
        ("obstacle_update", &t.obstacle_update),
        ("grow", &t.grow),
        ("cycle", &t.cycle),
    ] {
        match diagnostics::percentiles(v) {
            Some((p50, p99, max)) => tracing::info!(
                "timing {kind}: n={} p50_ms={p50:.3} p99_ms={p99:.3} max_ms={max:.3}",
                v.len()
            ),
            None => tracing::info!("timing {kind}: n=0"),
        }
    }
}
