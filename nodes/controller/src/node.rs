//! [`ControllerNode`]: the whole behaviour of the `/mpc_controller` node, sans IO.
//!
//! Typed inputs with the node clock's time in ([`ControllerInput`]), typed outputs out
//! ([`ControllerOutput`]): the `folla_controller` binary only maps topics, the service client
//! and a timer onto [`ControllerNode::handle`] and publishes what comes back; the headless
//! runner and the replay tool drive the same core. Everything the node decides lives here:
//! when a step is due, how old odometry may be, how `/obstacles` are moved to the step time,
//! the `/replan` client's state and its timeout, braking without a state, the final zero.
//!
//! Deterministic: the same inputs at the same times give the same outputs, bit for bit. The
//! only clock read is the thread's CPU time around each MPC step, which reaches nothing but
//! the `solve_time_ms` diagnostic.

use crate::ros_convert::{self, diag_keys, NodeFigures};
use crate::{Controller, ControllerError, ControllerParams, StepOutput};
use folla_msgs::diagnostic_msgs::{DiagnosticArray, DiagnosticStatus, KeyValue};
use folla_msgs::folla_msgs::ObstacleArray;
use folla_msgs::folla_msgs::{ReplanRequest as ReplanRequestMsg, ReplanResponse};
use folla_msgs::geometry_msgs::{Twist, TwistStamped};
use folla_msgs::nav_msgs::{OccupancyGrid, Odometry, Path};
use folla_msgs::std_msgs::Header;
use folla_msgs::tf2_msgs::TFMessage;
use folla_msgs::visualization_msgs::MarkerArray;
use folla_msgs::Time;
use folla_ros::convert::{self, obstacles::Decoded};
use folla_ros::core::{insert_tf, LogEvent, LogThrottle, NodeCore};
use folla_ros::input_record::{Payload, RecordError, RecordedInput, TICK};
use folla_ros::tf::{LookupTime, TfBuffer};
use folla_types::{Obstacle, Pose2, Twist2};

/// Period of the throttle on bad-input warnings, s of node time.
const WARN_PERIOD: f64 = 5.0;
/// A step falls due this much before its time: the schedule adds τ in floating point, and
/// 0.6000000000000001 s must not make the step at 0.6 s wait for the next clock reading (one
/// odometry period headless, a poll over DDS), which jolts the chair with two commands less
/// than τ apart.
const STEP_SLACK_S: f64 = 1e-6;
/// The `input` names of the records (the names in docs/interfaces.md, whatever the remapping).
pub mod inputs {
    pub const ODOM: &str = "/odom";
    pub const OBSTACLES: &str = "/obstacles";
    pub const PLAN: &str = "/plan";
    pub const MAP: &str = "/map";
    pub use folla_ros::core::{TF, TF_STATIC};
    pub const REPLAN: &str = "/replan";
    pub const SHUTDOWN: &str = "shutdown";
}

/// One input of the controller node.
#[derive(Debug, Clone, PartialEq)]
pub enum ControllerInput {
    Odom(Box<Odometry>),
    Obstacles(ObstacleArray),
    Plan(Path),
    Map(OccupancyGrid),
    Tf(TFMessage),
    TfStatic(TFMessage),
    /// The answer to [`ControllerOutput::ReplanCall`] `call_id`, or why the call failed.
    ReplanReply {
        call_id: u64,
        reply: Result<ReplanResponse, String>,
    },
    /// The control timer: a step when one is due ([`ControllerNode::tick_due`]).
    Tick,
    /// The node is stopping: a zero command and the summary.
    Shutdown,
}

/// `/cmd_vel` in the type the parameters ask for.
#[derive(Debug, Clone, PartialEq)]
pub enum CmdVel {
    Plain(Twist),
    Stamped(TwistStamped),
}

/// One output of the controller node.
#[derive(Debug, Clone, PartialEq)]
pub enum ControllerOutput {
    /// Publish on `/cmd_vel`.
    Cmd(CmdVel),
    /// Publish on `~/diagnostics`.
    Diagnostics(DiagnosticArray),
    /// Publish on `~/markers`.
    Markers(MarkerArray),
    /// Call `/replan`; answer with [`ControllerInput::ReplanReply`] of the same `call_id`.
    ReplanCall {
        call_id: u64,
        request: ReplanRequestMsg,
    },
    Log(LogEvent),
}

/// A `/replan` call awaiting its answer.
#[derive(Debug, Clone, Copy)]
struct PendingCall {
    call_id: u64,
    sent_at: f64,
}

/// What the node counts for its shutdown summary.
#[derive(Debug, Default)]
struct Summary {
    step_ms: Vec<f64>,
    replans: u64,
    braking: u64,
}

/// The controller node's core.
#[derive(Debug)]
pub struct ControllerNode {
    controller: Controller,
    tf: TfBuffer,
    /// The latest odometry: twist in base_link and its stamp, s.
    odom: Option<(Twist2, f64)>,
    /// The latest `/obstacles` (valid entries), their stamp and how many were skipped.
    obstacles: Decoded,
    next_step: Option<f64>,
    last_t: f64,
    goal_logged: bool,
    replan: Option<PendingCall>,
    next_call_id: u64,
    throttle: LogThrottle,
    summary: Summary,
}

impl ControllerNode {
    pub fn new(params: ControllerParams) -> Result<Self, ControllerError> {
        Ok(Self {
            controller: Controller::new(params)?,
            tf: TfBuffer::default(),
            odom: None,
            obstacles: Decoded {
                stamp: f64::NAN,
                ..Decoded::default()
            },
            next_step: None,
            last_t: f64::NEG_INFINITY,
            goal_logged: false,
            replan: None,
            next_call_id: 1,
            throttle: LogThrottle::new(WARN_PERIOD),
            summary: Summary::default(),
        })
    }

    pub fn params(&self) -> &ControllerParams {
        self.controller.params()
    }

    /// The library controller (tests, benches).
    pub fn controller(&self) -> &Controller {
        &self.controller
    }

    /// Whether a [`ControllerInput::Tick`] at `now` would step: the first tick, a step time
    /// reached, or a clock gone back. A binary polls this to hand the core only the ticks
    /// that matter (each tick handed over is an input record).
    pub fn tick_due(&self, now: Time) -> bool {
        let t = now.as_seconds();
        self.next_step.is_none_or(|n| t + STEP_SLACK_S >= n) || t < self.last_t
    }

    /// Hands one input to the core at node time `now` (`None` before the node clock has a
    /// time) and returns what to publish, call and log, in order.
    pub fn handle(&mut self, now: Option<Time>, input: ControllerInput) -> Vec<ControllerOutput> {
        let mut out = Vec::new();
        let t = now.map(|n| n.as_seconds());
        match input {
            ControllerInput::Odom(msg) => self.on_odom(t, &msg, &mut out),
            ControllerInput::Obstacles(msg) => self.on_obstacles(t, &msg, &mut out),
            ControllerInput::Plan(msg) => self.on_plan(&msg, &mut out),
            ControllerInput::Map(msg) => self.on_map(t, &msg, &mut out),
            ControllerInput::Tf(msg) => self.on_tf(t, &msg, false, &mut out),
            ControllerInput::TfStatic(msg) => self.on_tf(t, &msg, true, &mut out),
            ControllerInput::ReplanReply { call_id, reply } => {
                self.on_replan_reply(call_id, reply, &mut out)
            }
            ControllerInput::Tick => {
                if let Some(now) = now {
                    self.on_tick(now, &mut out);
                }
            }
            ControllerInput::Shutdown => self.on_shutdown(now.unwrap_or_default(), &mut out),
        }
        self.drain_library_log(&mut out);
        out
    }

    fn warn(
        &mut self,
        key: &str,
        t: Option<f64>,
        message: String,
        out: &mut Vec<ControllerOutput>,
    ) {
        if let Some(e) = self.throttle.warn(key, t, message) {
            out.push(ControllerOutput::Log(e));
        }
    }

    fn drain_library_log(&mut self, out: &mut Vec<ControllerOutput>) {
        out.extend(
            self.controller
                .take_log()
                .into_iter()
                .map(ControllerOutput::Log),
        );
    }

    fn on_odom(&mut self, t: Option<f64>, msg: &Odometry, out: &mut Vec<ControllerOutput>) {
        match convert::odometry::twist(msg) {
            Ok(o) => self.odom = Some(o),
            Err(e) => self.warn(inputs::ODOM, t, format!("/odom dropped: {e}"), out),
        }
    }

    fn on_obstacles(
        &mut self,
        t: Option<f64>,
        msg: &ObstacleArray,
        out: &mut Vec<ControllerOutput>,
    ) {
        match convert::obstacles::obstacles(msg, &self.params().global_frame) {
            Ok(d) => {
                if !d.skipped.is_empty() {
                    let text = format!(
                        "/obstacles: {} invalid obstacle(s) skipped: {}",
                        d.skipped.len(),
                        d.skipped.join("; ")
                    );
                    self.warn("/obstacles-invalid", t, text, out);
                }
                self.obstacles = d;
            }
            Err(e) => self.warn(
                inputs::OBSTACLES,
                t,
                format!("/obstacles dropped: {e}"),
                out,
            ),
        }
    }

    fn on_plan(&mut self, msg: &Path, out: &mut Vec<ControllerOutput>) {
        match convert::path::trajectory(msg, &self.params().global_frame) {
            Ok(tr) => {
                out.push(ControllerOutput::Log(LogEvent::info(format!(
                    "new plan adopted: {} points from {:.3} s to {:.3} s",
                    tr.points().len(),
                    tr.start_time(),
                    tr.end_time()
                ))));
                self.controller.set_trajectory(tr);
            }
            // Not throttled: plans are rare, each refusal is worth a line.
            Err(e) => out.push(ControllerOutput::Log(LogEvent::warn(format!(
                "/plan refused, keeping the current trajectory: {e}"
            )))),
        }
    }

    fn on_map(&mut self, t: Option<f64>, msg: &OccupancyGrid, out: &mut Vec<ControllerOutput>) {
        match convert::occupancy::grid_map_in(msg, &self.params().global_frame) {
            Ok(map) => self.controller.set_map(&map),
            Err(e) => self.warn(inputs::MAP, t, format!("/map dropped: {e}"), out),
        }
    }

    fn on_tf(
        &mut self,
        t: Option<f64>,
        msg: &TFMessage,
        is_static: bool,
        out: &mut Vec<ControllerOutput>,
    ) {
        let warnings = insert_tf(&mut self.tf, &mut self.throttle, t, msg, is_static);
        out.extend(warnings.into_iter().map(ControllerOutput::Log));
    }

    fn on_replan_reply(
        &mut self,
        call_id: u64,
        reply: Result<ReplanResponse, String>,
        out: &mut Vec<ControllerOutput>,
    ) {
        if self.replan.is_none_or(|p| p.call_id != call_id) {
            out.push(ControllerOutput::Log(LogEvent::new(
                folla_ros::core::Level::Debug,
                format!("/replan: late answer to call {call_id} ignored"),
            )));
            return;
        }
        self.replan = None;
        let frame = self.params().global_frame.clone();
        let outcome = match reply {
            Ok(resp) if resp.success => convert::path::trajectory(&resp.trajectory, &frame)
                .map_err(|e| format!("returned trajectory refused: {e}")),
            Ok(resp) => Err(format!("planner: {}", resp.message)),
            Err(e) => Err(format!("/replan: {e}")),
        };
        // A failure keeps the last trajectory (the library says so).
        self.controller.replan_finished(outcome);
    }

    /// A replan call unanswered after `replan_timeout` (node time) counts as failed.
    fn check_replan_timeout(&mut self, t: f64) {
        let timeout = self.params().replan_timeout;
        if let Some(p) = self.replan.filter(|p| t - p.sent_at > timeout) {
            self.replan = None;
            self.controller.replan_finished(Err(format!(
                "/replan: call {} unanswered after {timeout} s",
                p.call_id
            )));
        }
    }

    /// Whether a step is due at `t`; schedules the next one.
    fn step_due(&mut self, t: f64, out: &mut Vec<ControllerOutput>) -> bool {
        if t < self.last_t {
            out.push(ControllerOutput::Log(LogEvent::warn(format!(
                "clock went backwards ({t:.3} s after {:.3} s): step timing reset",
                self.last_t
            ))));
            self.next_step = None;
        }
        self.last_t = t;
        if !self.next_step.is_none_or(|n| t + STEP_SLACK_S >= n) {
            return false;
        }
        let tau = self.params().tau;
        let mut n = self.next_step.unwrap_or(t) + tau;
        if n <= t {
            n = t + tau; // fell behind: keep the cadence from now
        }
        self.next_step = Some(n);
        true
    }

    fn on_tick(&mut self, now: Time, out: &mut Vec<ControllerOutput>) {
        let t = now.as_seconds();
        if !self.step_due(t, out) {
            return;
        }
        self.check_replan_timeout(t);
        let frame = self.params().global_frame.clone();
        let pose = self
            .tf
            .lookup_pose2(&frame, "base_link", LookupTime::Latest)
            .map_err(|e| e.to_string());
        match (pose, self.odom) {
            (Ok(pose), Some((twist, odom_stamp))) => {
                self.step(now, t, pose, twist, odom_stamp, out)
            }
            (pose, _) => {
                let why = match pose {
                    Err(e) => format!("no pose of base_link in {frame}: {e}"),
                    Ok(_) => "no odometry yet".to_string(),
                };
                self.brake_without_state(now, why, out);
            }
        }
    }

    /// The pedestrians at the step time: `/obstacles` come at the perception rate and a
    /// little late, so each is moved on at its velocity (the constant-velocity model of eq.
    /// 4.15) from its message's stamp, by at most `odom_timeout` (an unstamped or stale
    /// message is not projected). None at all with `pedestrian_constraints: false`.
    fn obstacles_at(&self, t: f64) -> Vec<Obstacle> {
        if !self.params().pedestrian_constraints {
            return Vec::new();
        }
        let age = t - self.obstacles.stamp;
        let dt = if age.is_finite() {
            age.clamp(0.0, self.params().odom_timeout)
        } else {
            0.0
        };
        self.obstacles
            .obstacles
            .iter()
            .map(|o| o.advanced(dt))
            .collect()
    }

    fn step(
        &mut self,
        now: Time,
        t: f64,
        pose: Pose2,
        twist: Twist2,
        odom_stamp: f64,
        out: &mut Vec<ControllerOutput>,
    ) {
        let obstacles = self.obstacles_at(t);
        let started = cpu_time::ThreadTime::now();
        let mut step = self.controller.step(t, pose, twist, odom_stamp, &obstacles);
        let solve_time_ms = started.elapsed().as_secs_f64() * 1e3;
        self.summary.step_ms.push(solve_time_ms);
        // Entries the conversion already skipped count with those the library skipped.
        step.diagnostics.skipped_obstacles += self.obstacles.skipped.len();
        if step.status.is_braking() {
            self.summary.braking += 1;
        }
        out.push(ControllerOutput::Cmd(self.cmd_vel(now, &step.cmd)));
        out.extend(step.log.drain(..).map(ControllerOutput::Log));
        if step.goal_reached && !self.goal_logged {
            out.push(ControllerOutput::Log(LogEvent::info(format!(
                "goal reached at {t:.3} s: stopping"
            ))));
        }
        self.goal_logged = step.goal_reached;
        if let Some(req) = &step.replan_request {
            self.call_replan(t, req, out);
        }
        self.publish_step(now, &step, solve_time_ms, out);
    }

    fn call_replan(&mut self, t: f64, req: &crate::ReplanRequest, out: &mut Vec<ControllerOutput>) {
        if self.replan.is_some() {
            // The library never asks while one is pending; be safe anyway.
            self.controller
                .replan_finished(Err("a /replan call is in flight".into()));
            return;
        }
        let call_id = self.next_call_id;
        self.next_call_id += 1;
        self.replan = Some(PendingCall {
            call_id,
            sent_at: t,
        });
        self.summary.replans += 1;
        out.push(ControllerOutput::Log(LogEvent::info(format!(
            "calling /replan ({}, tracking error {:.3} m)",
            req.reason.as_str(),
            req.tracking_error
        ))));
        out.push(ControllerOutput::ReplanCall {
            call_id,
            request: ReplanRequestMsg {
                reason: req.reason.as_str().to_string(),
                tracking_error: req.tracking_error,
            },
        });
    }

    fn publish_step(
        &self,
        now: Time,
        step: &StepOutput,
        solve_time_ms: f64,
        out: &mut Vec<ControllerOutput>,
    ) {
        let figures = NodeFigures {
            solve_time_ms,
            replans: self.summary.replans,
            replan_pending: self.replan.is_some(),
        };
        out.push(ControllerOutput::Diagnostics(ros_convert::diagnostics(
            now, step, &figures,
        )));
        out.push(ControllerOutput::Markers(ros_convert::markers(
            now,
            &self.params().global_frame,
            &step.diagnostics,
        )));
    }

    /// No pose or no odometry yet: brake from the last command (it reaches zero within
    /// v / a_max) and say why in the diagnostics.
    fn brake_without_state(&mut self, now: Time, why: String, out: &mut Vec<ControllerOutput>) {
        let t = Some(now.as_seconds());
        self.warn("no-state", t, format!("{why}: braking"), out);
        let cmd = self.controller.brake_without_state();
        self.summary.braking += 1;
        out.push(ControllerOutput::Cmd(self.cmd_vel(now, &cmd)));
        out.push(ControllerOutput::Diagnostics(stale_diagnostics(now, &why)));
    }

    fn on_shutdown(&mut self, now: Time, out: &mut Vec<ControllerOutput>) {
        // Leave the wheelchair at rest.
        out.push(ControllerOutput::Cmd(
            self.cmd_vel(now, &Twist2::new(0.0, 0.0)),
        ));
        out.push(ControllerOutput::Log(self.summary_line()));
    }

    fn cmd_vel(&self, now: Time, cmd: &Twist2) -> CmdVel {
        if self.params().stamped_cmd_vel {
            CmdVel::Stamped(convert::twist::twist_stamped(now, cmd))
        } else {
            CmdVel::Plain(convert::twist::twist(cmd))
        }
    }

    /// The shutdown summary: step-time percentiles, replans, braking steps.
    pub fn summary_line(&self) -> LogEvent {
        let s = &self.summary;
        let p = folla_types::stats::Percentiles::of(&s.step_ms);
        LogEvent::info(format!(
            "controller stopped: {} steps, step CPU ms p50 {:.3} p99 {:.3} max {:.3}, {} replans, {} braking steps",
            s.step_ms.len(),
            p.map_or(0.0, |p| p.p50),
            p.map_or(0.0, |p| p.p99),
            p.map_or(0.0, |p| p.max),
            s.replans,
            s.braking
        ))
    }
}

/// The diagnostics of a tick without a state to step on (status `NoState`, level STALE).
fn stale_diagnostics(now: Time, why: &str) -> DiagnosticArray {
    DiagnosticArray {
        header: Header::new(now, ""),
        status: vec![DiagnosticStatus {
            level: DiagnosticStatus::STALE,
            name: "mpc".into(),
            message: why.to_string(),
            hardware_id: "mpc_controller".into(),
            values: vec![KeyValue::new(diag_keys::STATUS, "NoState")],
        }],
    }
}

const REPLAN_RESPONSE_TYPE: &str = "folla_msgs/srv/Replan_Response";

impl NodeCore for ControllerNode {
    type Input = ControllerInput;
    type Output = ControllerOutput;

    fn handle(&mut self, now: Option<Time>, input: ControllerInput) -> Vec<ControllerOutput> {
        ControllerNode::handle(self, now, input)
    }
}

impl RecordedInput for ControllerInput {
    fn payload(&self) -> Result<Payload, RecordError> {
        use ControllerInput as I;
        match self {
            I::Odom(m) => Payload::message(inputs::ODOM, m.as_ref()),
            I::Obstacles(m) => Payload::message(inputs::OBSTACLES, m),
            I::Plan(m) => Payload::message(inputs::PLAN, m),
            I::Map(m) => Payload::message(inputs::MAP, m),
            I::Tf(m) => Payload::message(inputs::TF, m),
            I::TfStatic(m) => Payload::message(inputs::TF_STATIC, m),
            I::ReplanReply { call_id, reply } => match reply {
                Ok(r) => Payload::call(inputs::REPLAN, REPLAN_RESPONSE_TYPE, *call_id, r),
                Err(e) => Ok(Payload::text(inputs::REPLAN, *call_id, e)),
            },
            I::Tick => Ok(Payload::bare(TICK)),
            I::Shutdown => Ok(Payload::bare(inputs::SHUTDOWN)),
        }
    }

    fn from_payload(p: &Payload) -> Result<Self, RecordError> {
        use ControllerInput as I;
        Ok(match p.input.as_str() {
            inputs::ODOM => I::Odom(Box::new(p.decode()?)),
            inputs::OBSTACLES => I::Obstacles(p.decode()?),
            inputs::PLAN => I::Plan(p.decode()?),
            inputs::MAP => I::Map(p.decode()?),
            inputs::TF => I::Tf(p.decode()?),
            inputs::TF_STATIC => I::TfStatic(p.decode()?),
            inputs::REPLAN if p.type_name == REPLAN_RESPONSE_TYPE => I::ReplanReply {
                call_id: p.call_id,
                reply: Ok(p.decode()?),
            },
            inputs::REPLAN => I::ReplanReply {
                call_id: p.call_id,
                reply: Err(p.decode_text()?),
            },
            TICK => I::Tick,
            inputs::SHUTDOWN => I::Shutdown,
            _ => return Err(p.unknown()),
        })
    }
}
