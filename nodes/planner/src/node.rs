//! [`PlannerNode`]: the whole behaviour of the `/global_planner` node, sans IO.
//!
//! Typed inputs with the node clock's time in ([`PlannerInput`]), typed outputs out
//! ([`PlannerOutput`]): the `folla_planner` binary only maps topics, the `/replan` server and
//! a timer onto [`PlannerNode::handle`] and publishes what comes back; the headless runner and
//! the replay tool drive the same core.
//!
//! # Behaviour
//! - A map refused (wrong frame, rotated origin, zero resolution, data size ≠ width × height)
//!   keeps the previous one; a new map rebuilds the planner and re-applies goal and
//!   pedestrians.
//! - A new goal re-roots the tree, grows `initial_iterations` (capped at `max_nodes`) and
//!   publishes `/plan` from point P = C + ε (cos θ, sin θ) (the point the controller tracks)
//!   at the speed `/odom` reports. A goal that arrives before the map waits for it. A goal
//!   that is not finite, not in `map`, outside the map or inside an (inflated) obstacle is
//!   refused with a warning and the previous goal stays. Until the first plan is made (no
//!   pose, no clock yet, or no path yet) it is retried at every [`PlannerInput::Tick`].
//! - Each `/obstacles` message is one cycle: the pedestrians update (an obstacle with a
//!   non-finite field, a negative radius or a repeated id is skipped with a warning, the
//!   others are applied; the graph repaired now or at the next plan, `obstacle_repair`), then
//!   one growth budget `iterations_per_cycle` (up to `max_nodes`). A tick with no cycle for a
//!   `cycle_period` of node time runs the growth alone.
//! - `/replan` answers the current best path from P with a time law from the current speed
//!   (`success: false` and the reason otherwise) and republishes it on `/plan`.
//! - `~/markers` after each plan and every second; the `periodic` status every second.
//! - At shutdown: p50 / p99 / max of the replan, obstacle-update, growth and cycle CPU times.
//!
//! Deterministic: the same inputs at the same times give the same outputs, bit for bit. The
//! only clock read is the thread's CPU time around the planner's calls, which reaches
//! nothing but the `*_ms` diagnostics and the shutdown timings.

use crate::navigator::{ActionReply, Effect, Navigator, NavigatorParams, Progress};
use crate::params::{ObstacleRepair, PlannerKind};
use crate::ros_convert::{self, PeriodicRecord, PlanEvent, PlanRecord};
use crate::{
    time_law, PlanOutcome, PlannedPath, Planner, PlannerError, PlannerParams, RouteChoice,
    TvpLimits,
};
use folla_msgs::action_msgs::{CancelGoalRequest, CancelGoalResponse, GoalStatusArray};
use folla_msgs::diagnostic_msgs::DiagnosticArray;
use folla_msgs::folla_msgs::{ObstacleArray, ReplanRequest, ReplanResponse};
use folla_msgs::geometry_msgs::{Point, Pose, PoseStamped};
use folla_msgs::nav2_msgs::{
    NavigateToPoseFeedbackMessage, NavigateToPoseGetResultRequest, NavigateToPoseGetResultResponse,
    NavigateToPoseResult, NavigateToPoseSendGoalRequest, NavigateToPoseSendGoalResponse,
};
use folla_msgs::nav_msgs::{OccupancyGrid, Odometry, Path};
use folla_msgs::std_msgs::Header;
use folla_msgs::tf2_msgs::TFMessage;
use folla_msgs::visualization_msgs::MarkerArray;
use folla_msgs::Time;
use folla_ros::convert;
use folla_ros::core::{insert_tf, LogEvent, LogThrottle, NodeCore};
use folla_ros::input_record::{Payload, RecordError, RecordedInput, TICK};
use folla_ros::tf::{LookupTime, TfBuffer};
use folla_types::stats::Percentiles;
use folla_types::{GridMap, Obstacle, Vec2};

/// Period of the throttle on bad-input warnings, s of node time.
const WARN_PERIOD: f64 = 5.0;
/// Period of the `periodic` status and of the `~/markers` refresh, s of node time.
const STATUS_PERIOD: f64 = 1.0;
/// Period of the `navigate_to_pose` feedback, s of node time (4 Hz; Nav2 publishes it at its
/// behaviour tree's rate, 10 Hz by default).
const FEEDBACK_PERIOD: f64 = 0.25;
/// Most timing samples kept per kind for the shutdown percentiles (the oldest half is
/// dropped beyond it, so a long run does not grow without bound).
const MAX_SAMPLES: usize = 200_000;

/// The `input` names of the records (the standard names, whatever the remapping).
pub mod inputs {
    pub const MAP: &str = "/map";
    pub const OBSTACLES: &str = "/obstacles";
    pub const GOAL: &str = "/goal_pose";
    pub const ODOM: &str = "/odom";
    pub use folla_ros::core::{TF, TF_STATIC};
    pub const REPLAN: &str = "/replan";
    pub const NAVIGATE_SEND_GOAL: &str = "/navigate_to_pose/_action/send_goal";
    pub const NAVIGATE_CANCEL_GOAL: &str = "/navigate_to_pose/_action/cancel_goal";
    pub const NAVIGATE_GET_RESULT: &str = "/navigate_to_pose/_action/get_result";
    pub const SHUTDOWN: &str = "shutdown";
}

/// One input of the planner node.
#[derive(Debug, Clone, PartialEq)]
pub enum PlannerInput {
    Map(OccupancyGrid),
    Obstacles(ObstacleArray),
    Goal(PoseStamped),
    Odom(Box<Odometry>),
    Tf(TFMessage),
    TfStatic(TFMessage),
    /// A `/replan` request; answer with [`PlannerOutput::ReplanResponse`] of the same
    /// `call_id`.
    Replan {
        call_id: u64,
        request: ReplanRequest,
    },
    /// A `navigate_to_pose` goal (send_goal); answer with
    /// [`PlannerOutput::NavigateGoalResponse`] of the same `call_id`.
    NavigateGoal {
        call_id: u64,
        request: NavigateToPoseSendGoalRequest,
    },
    /// A `navigate_to_pose` cancel_goal request; answer with
    /// [`PlannerOutput::NavigateCancelResponse`].
    NavigateCancel {
        call_id: u64,
        request: CancelGoalRequest,
    },
    /// A `navigate_to_pose` get_result request; answered by
    /// [`PlannerOutput::NavigateResultResponse`] once the goal has ended.
    NavigateResult {
        call_id: u64,
        request: NavigateToPoseGetResultRequest,
    },
    /// The cycle timer (every `cycle_period`): background growth, retries, periodic output.
    Tick,
    /// The node is stopping: the timing summary.
    Shutdown,
}

/// One output of the planner node.
#[derive(Debug, Clone, PartialEq)]
pub enum PlannerOutput {
    /// Publish on `/plan`.
    Plan(Path),
    /// The answer to [`PlannerInput::Replan`] `call_id`.
    ReplanResponse {
        call_id: u64,
        response: ReplanResponse,
    },
    /// Publish on `~/diagnostics`.
    Diagnostics(DiagnosticArray),
    /// Publish on `~/markers`.
    Markers(MarkerArray),
    /// The answer to [`PlannerInput::NavigateGoal`] `call_id`.
    NavigateGoalResponse {
        call_id: u64,
        response: NavigateToPoseSendGoalResponse,
    },
    /// The answer to [`PlannerInput::NavigateCancel`] `call_id`.
    NavigateCancelResponse {
        call_id: u64,
        response: CancelGoalResponse,
    },
    /// The answer to [`PlannerInput::NavigateResult`] `call_id`.
    NavigateResultResponse {
        call_id: u64,
        response: NavigateToPoseGetResultResponse,
    },
    /// Publish on `/navigate_to_pose/_action/feedback`.
    NavigateFeedback(NavigateToPoseFeedbackMessage),
    /// Publish on `/navigate_to_pose/_action/status`.
    NavigateStatus(GoalStatusArray),
    Log(LogEvent),
}

/// CPU-time samples, ms, for the shutdown percentiles.
#[derive(Debug, Default)]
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

/// CPU milliseconds of `f` on this thread.
fn cpu_ms<R>(f: impl FnOnce() -> R) -> (R, f64) {
    let started = cpu_time::ThreadTime::now();
    let r = f();
    (r, started.elapsed().as_secs_f64() * 1e3)
}

/// Why no plan could be made (the `/replan` message).
enum NoPlan {
    NoMap,
    NoPose(String),
    NoClock,
    /// Navigation was canceled or aborted: the chair is held, no plan until a new goal.
    Held,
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
            NoPlan::Held => {
                "navigation canceled or aborted: the chair is held until a new goal".into()
            }
            NoPlan::Outcome { message, .. } => message.clone(),
        }
    }

    /// A wait for an input, not an answer of the planner: a first plan is retried.
    fn waits(&self) -> bool {
        !matches!(self, NoPlan::Outcome { .. } | NoPlan::Held)
    }
}

/// A plan made: the `/plan` message and what the diagnostics report.
struct Made {
    path: Path,
    message: String,
    length: f64,
    plan_ms: f64,
    route: RouteChoice,
}

/// The planner node's core.
#[derive(Debug)]
pub struct PlannerNode {
    params: PlannerParams,
    planner: Option<Planner>,
    tf: TfBuffer,
    /// The last accepted pedestrians (re-applied when a new map rebuilds the planner).
    obstacles: Vec<Obstacle>,
    /// A goal received before any map, applied when the map arrives.
    pending_goal: Option<(String, Vec2)>,
    /// An accepted goal whose first plan is not made yet, with the event it will be published
    /// as: `Goal`/`Map` while it waits for a pose or a clock, `Retry` once the planner has
    /// answered "no path".
    plan_pending: Option<PlanEvent>,
    /// Last forward speed from `/odom` (its magnitude), m/s: the speed the time law starts
    /// from. Deviation: the trajectory is P's, whose speed is √(v² + ε²ω²) (eq. 4.3
    /// differentiated), not |v|; the two differ while the chair turns, by at most ε|ω|.
    speed: f64,
    said_no_map: bool,
    timings: Timings,
    last_obstacle_ms: Option<f64>,
    last_grow_ms: Option<f64>,
    obstacle_updates: u64,
    /// Node time of the last growth (an `/obstacles` cycle or a tick), s.
    last_grow: Option<f64>,
    next_status: Option<f64>,
    throttle: LogThrottle,
    /// The `navigate_to_pose` action's goals.
    navigator: Navigator,
    /// After a cancel or an abort: the chair is held (a stop plan), no plan is made and
    /// `/replan` fails until a new goal is accepted.
    held: bool,
    /// `/replan` calls answered with a plan since the start (the feedback's recoveries).
    replans: u64,
    /// The last plan published: positions and time-law stamps (the feedback's remaining
    /// distance and time).
    last_plan: Vec<(Vec2, f64)>,
    /// Whether a plan was made since the running action goal was accepted.
    action_planned: bool,
    /// Why the last plan attempt failed (for the action's "no path" abort).
    no_plan_reason: Option<String>,
    /// Why the last goal was refused.
    last_refusal: Option<String>,
}

impl PlannerNode {
    pub fn new(params: PlannerParams) -> Self {
        Self {
            planner: None,
            tf: TfBuffer::default(),
            obstacles: Vec::new(),
            pending_goal: None,
            plan_pending: None,
            speed: 0.0,
            said_no_map: false,
            timings: Timings::default(),
            last_obstacle_ms: None,
            last_grow_ms: None,
            obstacle_updates: 0,
            last_grow: None,
            next_status: None,
            throttle: LogThrottle::new(WARN_PERIOD),
            navigator: Navigator::new(NavigatorParams {
                xy_goal_tolerance: params.xy_goal_tolerance,
                navigation_timeout: params.navigation_timeout,
                no_path_timeout: params.no_path_timeout,
                feedback_period: FEEDBACK_PERIOD,
            }),
            held: false,
            replans: 0,
            last_plan: Vec::new(),
            action_planned: false,
            no_plan_reason: None,
            last_refusal: None,
            params,
        }
    }

    pub fn params(&self) -> &PlannerParams {
        &self.params
    }

    /// The library planner, once a map has arrived (tests, benches, the runner's figures).
    pub fn planner(&self) -> Option<&Planner> {
        self.planner.as_ref()
    }

    /// Hands one input to the core at node time `now` (`None` before the node clock has a
    /// time) and returns what to publish, answer and log, in order.
    pub fn handle(&mut self, now: Option<Time>, input: PlannerInput) -> Vec<PlannerOutput> {
        let mut out = Vec::new();
        let t = now.map(|n| n.as_seconds());
        match input {
            PlannerInput::Map(msg) => {
                if self.on_map(t, &msg, &mut out) {
                    self.first_plan(now, &mut out);
                }
            }
            PlannerInput::Goal(msg) => {
                if self.navigator.running().is_some() {
                    let why = "superseded by a goal on /goal_pose".to_string();
                    self.end_action(t, NavigateToPoseResult::UNKNOWN, why, false, &mut out);
                }
                if self.on_goal(now, &msg, &mut out) {
                    self.held = false;
                    self.first_plan(now, &mut out);
                }
            }
            PlannerInput::NavigateGoal { call_id, request } => {
                self.on_navigate_goal(now, call_id, &request, &mut out)
            }
            PlannerInput::NavigateCancel { call_id, request } => {
                self.on_navigate_cancel(now, call_id, &request, &mut out)
            }
            PlannerInput::NavigateResult { call_id, request } => {
                let replies = self.navigator.get_result(call_id, request.goal_id);
                self.push_replies(replies, &mut out);
            }
            PlannerInput::Obstacles(msg) => {
                let update_ms = self.on_obstacles(t, &msg, &mut out);
                self.grow(t, update_ms, &mut out);
            }
            PlannerInput::Odom(msg) => self.on_odom(t, &msg, &mut out),
            PlannerInput::Tf(msg) => self.on_tf(t, &msg, false, &mut out),
            PlannerInput::TfStatic(msg) => self.on_tf(t, &msg, true, &mut out),
            PlannerInput::Replan { call_id, request } => {
                let response = self.on_replan(now, &request, &mut out);
                out.push(PlannerOutput::ReplanResponse { call_id, response });
            }
            PlannerInput::Tick => self.on_tick(now, &mut out),
            PlannerInput::Shutdown => out.extend(self.timing_lines().map(PlannerOutput::Log)),
        }
        out
    }

    /// The planner's side changes for the current goal (0 before a map).
    fn side_changes(&self) -> u32 {
        self.planner.as_ref().map_or(0, Planner::side_changes)
    }

    fn nodes(&self) -> usize {
        self.planner
            .as_ref()
            .and_then(|p| p.stats())
            .map_or(0, |s| s.nodes)
    }

    fn warn(&mut self, key: &str, t: Option<f64>, message: String, out: &mut Vec<PlannerOutput>) {
        if let Some(e) = self.throttle.warn(key, t, message) {
            out.push(PlannerOutput::Log(e));
        }
    }

    fn on_odom(&mut self, t: Option<f64>, msg: &Odometry, out: &mut Vec<PlannerOutput>) {
        match convert::odometry::twist(msg) {
            Ok((twist, _)) => self.speed = twist.v.abs(),
            Err(e) => self.warn(inputs::ODOM, t, format!("/odom dropped: {e}"), out),
        }
    }

    fn on_tf(
        &mut self,
        t: Option<f64>,
        msg: &TFMessage,
        is_static: bool,
        out: &mut Vec<PlannerOutput>,
    ) {
        let warnings = insert_tf(&mut self.tf, &mut self.throttle, t, msg, is_static);
        out.extend(warnings.into_iter().map(PlannerOutput::Log));
    }

    /// A `/map`: true when a goal was (re-)accepted on it, so a first plan is due.
    fn on_map(
        &mut self,
        t: Option<f64>,
        msg: &OccupancyGrid,
        out: &mut Vec<PlannerOutput>,
    ) -> bool {
        match convert::occupancy::grid_map_in(msg, &self.params.global_frame) {
            Ok(map) => self.set_map(t, &map, out),
            // Not throttled: maps are rare (latched), each refusal is worth a line.
            Err(e) => {
                out.push(PlannerOutput::Log(LogEvent::warn(format!(
                    "/map refused (previous map kept): {e}"
                ))));
                false
            }
        }
    }

    /// A `/goal_pose`: true when accepted (a first plan is due).
    fn on_goal(
        &mut self,
        now: Option<Time>,
        msg: &PoseStamped,
        out: &mut Vec<PlannerOutput>,
    ) -> bool {
        let goal = match convert::goal::goal(msg) {
            Ok(g) => g,
            Err(e) => {
                self.goal_refused(now, format!("/goal_pose refused: {e}"), out);
                return false;
            }
        };
        let g = goal.position;
        if self.planner.is_none() {
            out.push(PlannerOutput::Log(LogEvent::warn(format!(
                "/goal_pose ({:.3}, {:.3}) received before /map: it is kept and applied when \
                 the map arrives",
                g.x, g.y
            ))));
            self.pending_goal = Some((goal.frame, g));
            return false;
        }
        self.accept_goal(now, &goal.frame, g, PlanEvent::Goal, out)
    }

    /// A refused goal: a warning and a `goal_refused` status (no plan made).
    fn goal_refused(&mut self, now: Option<Time>, message: String, out: &mut Vec<PlannerOutput>) {
        out.push(PlannerOutput::Log(LogEvent::warn(message.clone())));
        self.last_refusal = Some(message.clone());
        let rec = PlanRecord {
            event: PlanEvent::GoalRefused,
            reason: String::new(),
            success: false,
            plan_ms: 0.0,
            nodes: self.nodes(),
            path_length_m: None,
            message,
            route: "",
            side_changes: self.side_changes(),
        };
        let stamp = now.unwrap_or_default();
        out.push(PlannerOutput::Diagnostics(ros_convert::plan_status(
            stamp, &rec,
        )));
    }

    /// Sets a goal on the planner (re-root + initial budget); true when accepted, and then
    /// the first plan is pending as `event`.
    fn accept_goal(
        &mut self,
        now: Option<Time>,
        frame: &str,
        g: Vec2,
        event: PlanEvent,
        out: &mut Vec<PlannerOutput>,
    ) -> bool {
        let Some(p) = self.planner.as_mut() else {
            return false;
        };
        match p.set_goal_in_frame(frame, g) {
            Ok(placed) => {
                if placed != g {
                    out.push(PlannerOutput::Log(LogEvent::warn(format!(
                        "goal ({:.3}, {:.3}) is inside an obstacle (inflated by the \
                         wheelchair radius): moved {:.3} m to the nearest free point \
                         ({:.3}, {:.3}) (goal_tolerance {} m)",
                        g.x,
                        g.y,
                        (placed - g).norm(),
                        placed.x,
                        placed.y,
                        self.params.goal_tolerance
                    ))));
                }
                let (rep, ms) = cpu_ms(|| p.grow_initial());
                let nodes = p.stats().map_or(0, |s| s.nodes);
                out.push(PlannerOutput::Log(LogEvent::info(format!(
                    "new goal ({:.3}, {:.3}): tree re-rooted, {nodes} nodes ({} added in \
                     {ms:.1} ms)",
                    placed.x, placed.y, rep.added
                ))));
                self.plan_pending = Some(event);
                true
            }
            Err(e) => {
                let message = format!("/goal_pose refused (previous goal kept): {e}");
                self.goal_refused(now, message, out);
                false
            }
        }
    }

    /// A new map: rebuild the planner, re-apply pedestrians and the goal (pending or current).
    fn set_map(&mut self, t: Option<f64>, map: &GridMap, out: &mut Vec<PlannerOutput>) -> bool {
        let frame = self.params.global_frame.clone();
        let current = self
            .planner
            .as_ref()
            .and_then(Planner::requested_goal)
            .filter(|_| !self.held)
            .map(|g| (frame, g, PlanEvent::Map));
        let pending = self
            .pending_goal
            .take()
            .map(|(f, g)| (f, g, PlanEvent::Goal));
        let mut planner = match Planner::from_grid(self.params.clone(), map) {
            Ok(p) => p,
            Err(e) => {
                out.push(PlannerOutput::Log(LogEvent::warn(format!(
                    "/map refused (previous map kept): {e}"
                ))));
                return false;
            }
        };
        if let Err(e) = planner.update_obstacles(&self.obstacles) {
            self.warn(
                "map-obstacles",
                t,
                format!("pedestrians not re-applied to the new map: {e}"),
                out,
            );
        }
        out.push(PlannerOutput::Log(LogEvent::info(format!(
            "map received: {} × {} cells of {} m",
            map.width(),
            map.height(),
            map.resolution()
        ))));
        self.planner = Some(planner);
        self.said_no_map = false;
        self.plan_pending = None;
        match pending.or(current) {
            Some((f, g, event)) => {
                let now = t.map(Time::from_seconds);
                self.accept_goal(now, &f, g, event, out)
            }
            None => false,
        }
    }

    /// One `/obstacles` message: bad obstacles skipped with a warning, the rest applied.
    /// Returns the update's CPU time, ms, when the planner's graph was updated.
    fn on_obstacles(
        &mut self,
        t: Option<f64>,
        msg: &ObstacleArray,
        out: &mut Vec<PlannerOutput>,
    ) -> Option<f64> {
        let decoded = match convert::obstacles::obstacles(msg, &self.params.global_frame) {
            Ok(d) => d,
            Err(e) => {
                self.warn(
                    inputs::OBSTACLES,
                    t,
                    format!("/obstacles dropped: {e}"),
                    out,
                );
                return None;
            }
        };
        for s in &decoded.skipped {
            self.warn(
                "/obstacles-skipped",
                t,
                format!("/obstacles: {s}: skipped"),
                out,
            );
        }
        let obstacles = decoded.obstacles;
        let repair = self.params.obstacle_repair;
        let Some(p) = self.planner.as_mut() else {
            self.obstacles = obstacles;
            return None;
        };
        // `deferred` (the default) departs from RRTx, which repairs at every update: the
        // repair waits for the next plan or growth (see `ObstacleRepair`, docs/thesis.md).
        let (result, ms) = cpu_ms(|| match repair {
            ObstacleRepair::Immediate => p.update_obstacles(&obstacles).map(|_| ()),
            ObstacleRepair::Deferred => p.defer_obstacles(&obstacles),
        });
        if let Err(e) = result {
            self.warn(
                inputs::OBSTACLES,
                t,
                format!("/obstacles dropped: {e}"),
                out,
            );
            return None;
        }
        self.obstacles = obstacles;
        push_sample(&mut self.timings.obstacle_update, ms);
        self.last_obstacle_ms = Some(ms);
        self.obstacle_updates += 1;
        Some(ms)
    }

    /// One growth budget (`iterations_per_cycle`, up to `max_nodes`). After an `/obstacles`
    /// update (`update_ms`, its CPU time) the cycle's time (update + growth) is recorded too.
    fn grow(&mut self, t: Option<f64>, update_ms: Option<f64>, out: &mut Vec<PlannerOutput>) {
        self.last_grow = t.or(self.last_grow);
        let Some(p) = self.planner.as_mut() else {
            if !self.said_no_map {
                out.push(PlannerOutput::Log(LogEvent::info(
                    "no /map yet: cannot plan",
                )));
                self.said_no_map = true;
            }
            return;
        };
        if p.goal().is_none() || self.params.planner == PlannerKind::StraightLine {
            return;
        }
        let (_, ms) = cpu_ms(|| p.grow_cycle());
        push_sample(&mut self.timings.grow, ms);
        self.last_grow_ms = Some(ms);
        if let Some(u) = update_ms {
            push_sample(&mut self.timings.cycle, u + ms);
        }
    }

    fn on_tick(&mut self, now: Option<Time>, out: &mut Vec<PlannerOutput>) {
        let Some(now) = now else {
            // Nothing is timed before the clock has a time; a pending plan needs one anyway.
            return;
        };
        let t = now.as_seconds();
        if self
            .last_grow
            .is_none_or(|g| t - g >= self.params.cycle_period || t < g)
        {
            self.grow(Some(t), None, out);
        }
        if self.plan_pending.is_some() {
            self.first_plan(Some(now), out);
        }
        self.navigate_cycle(now, out);
        if self
            .next_status
            .is_none_or(|n| t >= n || t < n - STATUS_PERIOD)
        {
            self.next_status = Some(t + STATUS_PERIOD);
            self.periodic(now, out);
        }
    }

    /// The `periodic` status and a `~/markers` refresh.
    fn periodic(&mut self, now: Time, out: &mut Vec<PlannerOutput>) {
        let rec = PeriodicRecord {
            nodes: self.nodes(),
            obstacle_update_ms: self.last_obstacle_ms,
            obstacles: self.obstacles.len(),
            grow_ms: self.last_grow_ms,
            obstacle_updates: self.obstacle_updates,
        };
        out.push(PlannerOutput::Diagnostics(ros_convert::periodic_status(
            now, &rec,
        )));
        self.push_markers(now, out);
    }

    fn push_markers(&self, now: Time, out: &mut Vec<PlannerOutput>) {
        if let Some(p) = &self.planner {
            let m = ros_convert::markers(now, &self.params.global_frame, &p.markers());
            out.push(PlannerOutput::Markers(m));
        }
    }

    fn on_replan(
        &mut self,
        now: Option<Time>,
        req: &ReplanRequest,
        out: &mut Vec<PlannerOutput>,
    ) -> ReplanResponse {
        match self.make_plan(now, PlanEvent::Replan, &req.reason, out) {
            Ok(made) => {
                self.replans += 1;
                out.push(PlannerOutput::Log(LogEvent::info(format!(
                    "replan ({}, tracking error {:.3} m) in {:.3} ms: {}",
                    req.reason, req.tracking_error, made.plan_ms, made.message
                ))));
                ReplanResponse {
                    success: true,
                    message: made.message,
                    trajectory: made.path,
                }
            }
            Err(e) => {
                let message = e.message();
                out.push(PlannerOutput::Log(LogEvent::warn(format!(
                    "replan ({}) failed: {message}",
                    req.reason
                ))));
                ReplanResponse {
                    success: false,
                    message,
                    trajectory: Path::default(),
                }
            }
        }
    }

    /// The path from point P at the current speed, as a `/plan` message.
    fn plan_now(&mut self, now: Option<Time>) -> Result<Made, NoPlan> {
        if self.held {
            return Err(NoPlan::Held);
        }
        let frame = self.params.global_frame.clone();
        let Some(p) = self.planner.as_mut() else {
            return Err(NoPlan::NoMap);
        };
        let now = now.ok_or(NoPlan::NoClock)?;
        let pose = self
            .tf
            .lookup_pose2(&frame, "base_link", LookupTime::Latest)
            .map_err(|e| NoPlan::NoPose(e.to_string()))?;
        // The controller tracks P, ε ahead of the axle (eq. 4.3).
        let point_p = pose.position() + pose.heading() * self.params.epsilon;
        let t = now.as_seconds();
        let (speed, kind) = (self.speed, self.params.planner);
        let (result, plan_ms) = cpu_ms(|| match kind {
            PlannerKind::Rrtx => p.plan(t, point_p, speed),
            PlannerKind::StraightLine => straight_line(p, t, point_p, speed),
        });
        let outcome = |message| NoPlan::Outcome { message, plan_ms };
        match result {
            Ok(PlanOutcome::Found(path)) => Ok(Made {
                path: convert::path::path(now, &frame, &path.trajectory),
                message: PlanOutcome::Found(path.clone()).message(),
                length: path.length,
                plan_ms,
                route: path.route,
            }),
            Ok(other) => Err(outcome(other.message())),
            Err(e) => Err(outcome(e.to_string())),
        }
    }

    /// Makes a plan for `event`; on success outputs `/plan`, its status and the markers; on
    /// failure a failed status (except while a goal's first plan waits for a pose or a clock,
    /// which is retried, or a retry that still finds no path).
    fn make_plan(
        &mut self,
        now: Option<Time>,
        event: PlanEvent,
        reason: &str,
        out: &mut Vec<PlannerOutput>,
    ) -> Result<Made, NoPlan> {
        let result = self.plan_now(now);
        let stamp = now.unwrap_or_default();
        let nodes = self.nodes();
        let side_changes = self.side_changes();
        let rec = |success, plan_ms, length, message, route| PlanRecord {
            event,
            reason: reason.to_string(),
            success,
            plan_ms,
            nodes,
            path_length_m: length,
            message,
            route,
            side_changes,
        };
        match &result {
            Ok(made) => {
                if event == PlanEvent::Replan {
                    push_sample(&mut self.timings.replan, made.plan_ms);
                }
                // Any plan made for the current goal ends a pending first plan's retries.
                self.plan_pending = None;
                self.action_planned = true;
                self.no_plan_reason = None;
                self.last_plan = made
                    .path
                    .poses
                    .iter()
                    .map(|p| {
                        let q = &p.pose.position;
                        (Vec2::new(q.x, q.y), p.header.stamp.as_seconds())
                    })
                    .collect();
                let r = rec(
                    true,
                    made.plan_ms,
                    Some(made.length),
                    made.message.clone(),
                    made.route.as_str(),
                );
                out.push(PlannerOutput::Plan(made.path.clone()));
                out.push(PlannerOutput::Diagnostics(ros_convert::plan_status(
                    stamp, &r,
                )));
                self.push_markers(stamp, out);
            }
            Err(e) => {
                self.no_plan_reason = Some(e.message());
                let plan_ms = match e {
                    NoPlan::Outcome { plan_ms, .. } => *plan_ms,
                    _ => 0.0,
                };
                if event == PlanEvent::Replan && !e.waits() {
                    push_sample(&mut self.timings.replan, plan_ms);
                }
                let publish = match event {
                    PlanEvent::Replan => true,
                    PlanEvent::Retry => false,
                    _ => !e.waits(),
                };
                if publish {
                    let r = rec(false, plan_ms, None, e.message(), "");
                    out.push(PlannerOutput::Diagnostics(ros_convert::plan_status(
                        stamp, &r,
                    )));
                }
            }
        }
        result
    }

    /// The first plan after a new goal (or map); retried each tick until it is made.
    fn first_plan(&mut self, now: Option<Time>, out: &mut Vec<PlannerOutput>) {
        let Some(event) = self.plan_pending else {
            return;
        };
        if self.held {
            self.plan_pending = None;
            return;
        }
        let t = now.map(|n| n.as_seconds());
        match self.make_plan(now, event, "", out) {
            Ok(made) => out.push(PlannerOutput::Log(LogEvent::info(format!(
                "plan published ({}): {}",
                event.as_str(),
                made.message
            )))),
            Err(e) if e.waits() => {
                self.warn("first_plan", t, format!("plan waits: {}", e.message()), out)
            }
            Err(e) => {
                // No path now (e.g. still growing): keep trying each cycle.
                self.warn(
                    "first_plan",
                    t,
                    format!("no plan yet: {}", e.message()),
                    out,
                );
                self.plan_pending = Some(PlanEvent::Retry);
            }
        }
    }

    /// A `navigate_to_pose` goal: accepted (the protocol's answer), the running goal
    /// preempted, then given to the planner as `/goal_pose` would be; a goal the planner
    /// refuses (or one before any map) ends aborted at once, and the chair is held.
    fn on_navigate_goal(
        &mut self,
        now: Option<Time>,
        call_id: u64,
        req: &NavigateToPoseSendGoalRequest,
        out: &mut Vec<PlannerOutput>,
    ) {
        let stamp = now.unwrap_or_default();
        out.push(PlannerOutput::NavigateGoalResponse {
            call_id,
            response: NavigateToPoseSendGoalResponse {
                accepted: true,
                stamp,
            },
        });
        let p = &req.goal.pose.pose.position;
        let id = req.goal_id;
        out.push(PlannerOutput::Log(LogEvent::info(format!(
            "navigate_to_pose: goal {} to ({:.3}, {:.3}) accepted",
            id.hex(),
            p.x,
            p.y
        ))));
        let replies = self
            .navigator
            .start(stamp, id, Vec2::new(p.x, p.y), self.replans);
        self.push_replies(replies, out);
        self.action_planned = false;
        self.no_plan_reason = None;
        self.last_plan.clear();
        let t = now.map(|n| n.as_seconds());
        if self.planner.is_none() {
            let why = "goal refused: no /map received yet".to_string();
            self.end_action(t, NavigateToPoseResult::UNKNOWN, why, true, out);
            return;
        }
        self.last_refusal = None;
        if self.on_goal(now, &req.goal.pose, out) {
            self.held = false;
            self.first_plan(now, out);
        } else {
            let why = self
                .last_refusal
                .take()
                .unwrap_or_else(|| "goal refused".to_string());
            self.end_action(t, NavigateToPoseResult::UNKNOWN, why, true, out);
        }
    }

    fn on_navigate_cancel(
        &mut self,
        now: Option<Time>,
        call_id: u64,
        req: &CancelGoalRequest,
        out: &mut Vec<PlannerOutput>,
    ) {
        let t = now.map_or(0.0, |n| n.as_seconds());
        let (response, replies, effect) = self.navigator.cancel(t, req);
        out.push(PlannerOutput::NavigateCancelResponse { call_id, response });
        self.push_replies(replies, out);
        if effect == Effect::Hold {
            out.push(PlannerOutput::Log(LogEvent::info(
                "navigate_to_pose: cancel requested: braking to a stop",
            )));
            self.hold(now, out);
        }
    }

    /// Aborts the running action goal with `why` (logged) and, with `hold`, holds the chair.
    fn end_action(
        &mut self,
        t: Option<f64>,
        code: u16,
        why: String,
        hold: bool,
        out: &mut Vec<PlannerOutput>,
    ) {
        let Some(id) = self.navigator.running() else {
            return;
        };
        out.push(PlannerOutput::Log(LogEvent::warn(format!(
            "navigate_to_pose: goal {} aborted: {why}",
            id.hex()
        ))));
        let replies = self.navigator.abort(code, why);
        self.push_replies(replies, out);
        if hold {
            self.hold(t.map(Time::from_seconds), out);
        }
    }

    /// Each cycle: has the running action goal ended? Feedback when due.
    fn navigate_cycle(&mut self, now: Time, out: &mut Vec<PlannerOutput>) {
        if self.navigator.running().is_none() {
            return;
        }
        let pose = self
            .tf
            .lookup_pose2(&self.params.global_frame, "base_link", LookupTime::Latest)
            .ok();
        let progress = Progress {
            t: now.as_seconds(),
            pose,
            speed: self.speed,
            plan: &self.last_plan,
            replans: self.replans,
            planned: self.action_planned,
            no_plan_reason: self.no_plan_reason.as_deref(),
        };
        let id = self.navigator.running();
        let cycle = self.navigator.cycle(now, &progress);
        if let (Some((how, why)), Some(id)) = (&cycle.ended, id) {
            let line = format!(
                "navigate_to_pose: goal {} {}: {why}",
                id.hex(),
                how.as_str()
            );
            out.push(PlannerOutput::Log(match how {
                crate::navigator::Ending::Aborted => LogEvent::warn(line),
                _ => LogEvent::info(line),
            }));
        }
        self.push_replies(cycle.replies, out);
        if cycle.effect == Effect::Hold {
            self.hold(Some(now), out);
        }
    }

    /// Holds the chair: a one-pose `/plan` at the point where its centre stops braking at
    /// the planner's `acceleration` (≤ the controller's a_max) along its heading, so the
    /// controller's arrival test brakes it there within a_max; no plan is made (and
    /// `/replan` fails) until a new goal.
    fn hold(&mut self, now: Option<Time>, out: &mut Vec<PlannerOutput>) {
        self.held = true;
        self.plan_pending = None;
        let frame = self.params.global_frame.clone();
        let Ok(pose) = self
            .tf
            .lookup_pose2(&frame, "base_link", LookupTime::Latest)
        else {
            out.push(PlannerOutput::Log(LogEvent::warn(
                "navigate_to_pose: no pose of the chair to hold it at: no stop plan sent",
            )));
            return;
        };
        let stamp = now.unwrap_or_default();
        let stop = pose.position()
            + pose.heading() * (self.speed * self.speed / (2.0 * self.params.acceleration));
        let pose_msg = PoseStamped {
            header: Header::new(stamp, frame.clone()),
            pose: Pose {
                position: Point::new(stop.x, stop.y, 0.0),
                orientation: folla_msgs::quaternion::from_yaw(pose.yaw),
            },
        };
        out.push(PlannerOutput::Log(LogEvent::info(format!(
            "holding the chair: stop plan at ({:.3}, {:.3})",
            stop.x, stop.y
        ))));
        self.last_plan.clear();
        out.push(PlannerOutput::Plan(Path {
            header: Header::new(stamp, frame),
            poses: vec![pose_msg],
        }));
    }

    fn push_replies(&self, replies: Vec<ActionReply>, out: &mut Vec<PlannerOutput>) {
        out.extend(replies.into_iter().map(|r| match r {
            ActionReply::Result { call_id, response } => {
                PlannerOutput::NavigateResultResponse { call_id, response }
            }
            ActionReply::Feedback { goal_id, feedback } => {
                PlannerOutput::NavigateFeedback(NavigateToPoseFeedbackMessage { goal_id, feedback })
            }
            ActionReply::Status(s) => PlannerOutput::NavigateStatus(s),
        }));
    }

    /// p50 / p99 / max of each timing, one line each (`timing KIND: n=… p50_ms=… p99_ms=…
    /// max_ms=…`, a format scripts parse).
    pub fn timing_lines(&self) -> impl Iterator<Item = LogEvent> + '_ {
        let t = &self.timings;
        [
            ("replan", &t.replan),
            ("obstacle_update", &t.obstacle_update),
            ("grow", &t.grow),
            ("cycle", &t.cycle),
        ]
        .into_iter()
        .map(|(kind, v)| {
            LogEvent::info(match Percentiles::of(v) {
                Some(p) => format!(
                    "timing {kind}: n={} p50_ms={:.3} p99_ms={:.3} max_ms={:.3}",
                    v.len(),
                    p.p50,
                    p.p99,
                    p.max
                ),
                None => format!("timing {kind}: n=0"),
            })
        })
    }
}

/// The straight-line baseline: the trapezoidal profile along P → goal.
fn straight_line(
    planner: &Planner,
    t: f64,
    point_p: Vec2,
    speed: f64,
) -> Result<PlanOutcome, PlannerError> {
    let Some(goal) = planner.goal() else {
        return Ok(PlanOutcome::NoGoal);
    };
    let params = planner.params();
    let limits = TvpLimits {
        cruise_speed: params.cruise_speed,
        acceleration: params.acceleration,
    };
    let waypoints = vec![point_p, goal];
    let law = time_law(&waypoints, t, speed, limits, params.tau)?;
    let length = law.profile.length;
    Ok(PlanOutcome::Found(PlannedPath {
        trajectory: law.trajectory,
        waypoints,
        length,
        cost: length,
        profile: law.profile,
        route: RouteChoice::First,
    }))
}

const REPLAN_REQUEST_TYPE: &str = "folla_msgs/srv/Replan_Request";
const SEND_GOAL_REQUEST_TYPE: &str = "nav2_msgs/action/NavigateToPose_SendGoal_Request";
const CANCEL_GOAL_REQUEST_TYPE: &str = "action_msgs/srv/CancelGoal_Request";
const GET_RESULT_REQUEST_TYPE: &str = "nav2_msgs/action/NavigateToPose_GetResult_Request";

impl NodeCore for PlannerNode {
    type Input = PlannerInput;
    type Output = PlannerOutput;

    fn handle(&mut self, now: Option<Time>, input: PlannerInput) -> Vec<PlannerOutput> {
        PlannerNode::handle(self, now, input)
    }
}

impl RecordedInput for PlannerInput {
    fn payload(&self) -> Result<Payload, RecordError> {
        use PlannerInput as I;
        match self {
            I::Map(m) => Payload::message(inputs::MAP, m),
            I::Obstacles(m) => Payload::message(inputs::OBSTACLES, m),
            I::Goal(m) => Payload::message(inputs::GOAL, m),
            I::Odom(m) => Payload::message(inputs::ODOM, m.as_ref()),
            I::Tf(m) => Payload::message(inputs::TF, m),
            I::TfStatic(m) => Payload::message(inputs::TF_STATIC, m),
            I::Replan { call_id, request } => {
                Payload::call(inputs::REPLAN, REPLAN_REQUEST_TYPE, *call_id, request)
            }
            I::NavigateGoal { call_id, request } => Payload::call(
                inputs::NAVIGATE_SEND_GOAL,
                SEND_GOAL_REQUEST_TYPE,
                *call_id,
                request,
            ),
            I::NavigateCancel { call_id, request } => Payload::call(
                inputs::NAVIGATE_CANCEL_GOAL,
                CANCEL_GOAL_REQUEST_TYPE,
                *call_id,
                request,
            ),
            I::NavigateResult { call_id, request } => Payload::call(
                inputs::NAVIGATE_GET_RESULT,
                GET_RESULT_REQUEST_TYPE,
                *call_id,
                request,
            ),
            I::Tick => Ok(Payload::bare(TICK)),
            I::Shutdown => Ok(Payload::bare(inputs::SHUTDOWN)),
        }
    }

    fn from_payload(p: &Payload) -> Result<Self, RecordError> {
        use PlannerInput as I;
        Ok(match p.input.as_str() {
            inputs::MAP => I::Map(p.decode()?),
            inputs::OBSTACLES => I::Obstacles(p.decode()?),
            inputs::GOAL => I::Goal(p.decode()?),
            inputs::ODOM => I::Odom(Box::new(p.decode()?)),
            inputs::TF => I::Tf(p.decode()?),
            inputs::TF_STATIC => I::TfStatic(p.decode()?),
            inputs::REPLAN if p.type_name == REPLAN_REQUEST_TYPE => I::Replan {
                call_id: p.call_id,
                request: p.decode()?,
            },
            inputs::NAVIGATE_SEND_GOAL if p.type_name == SEND_GOAL_REQUEST_TYPE => {
                I::NavigateGoal {
                    call_id: p.call_id,
                    request: p.decode()?,
                }
            }
            inputs::NAVIGATE_CANCEL_GOAL if p.type_name == CANCEL_GOAL_REQUEST_TYPE => {
                I::NavigateCancel {
                    call_id: p.call_id,
                    request: p.decode()?,
                }
            }
            inputs::NAVIGATE_GET_RESULT if p.type_name == GET_RESULT_REQUEST_TYPE => {
                I::NavigateResult {
                    call_id: p.call_id,
                    request: p.decode()?,
                }
            }
            TICK => I::Tick,
            inputs::SHUTDOWN => I::Shutdown,
            _ => return Err(p.unknown()),
        })
    }
}
