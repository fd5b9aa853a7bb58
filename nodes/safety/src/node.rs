//! [`MonitorNode`]: the whole behaviour of the `/collision_monitor` node, sans IO.
//!
//! Typed inputs with the node clock's time in ([`MonitorInput`]), typed outputs out
//! ([`MonitorOutput`]): the `folla_safety` binary only maps topics and a timer onto
//! [`MonitorNode::handle`] and publishes what comes back; the headless runner drives the same
//! core between the controller and the simulator. What the node decides:
//!
//! - each scan (and cloud) is turned into points in `base_frame` through the sensor's static
//!   transform; each topic's newest points are kept. A scan stamped too old or ahead, with an
//!   unknown frame, or malformed is dropped with a throttled warning. A lidar that reads −∞
//!   on most beams is covered: it adds a point just inside the chair's circle at its bearing
//!   (something touches the chair there), with a throttled warning;
//! - each command on `/cmd_vel_nav` goes through the models of [`crate::approach`]: unchanged
//!   (the same message, bit for bit), scaled, or zero; the result goes out on `/cmd_vel`;
//! - each new scan re-checks the last command while it is fresh (`cmd_timeout`), and sends it
//!   again, lower, when the new points leave no stop at `a_brake` at the speed sent (a person
//!   stepping out close is acted on within one scan); a gentler limit waits for the
//!   controller's next command;
//! - with any of `scan_topics` stale (`scan_timeout`) every command becomes zero, and the
//!   timer sends one zero when a topic goes stale between commands;
//! - `~/state` (diagnostics: the model, the scale, the limiting point) and `~/markers` with
//!   every command sent.
//!
//! Deterministic: the same inputs at the same times give the same outputs, bit for bit.

use crate::approach::{decide, BrakeFrom, Decision, Model};
use crate::ros_convert;
use crate::MonitorParams;
use folla_msgs::diagnostic_msgs::DiagnosticArray;
use folla_msgs::geometry_msgs::{Twist, TwistStamped};
use folla_msgs::nav_msgs::Odometry;
use folla_msgs::point_cloud;
use folla_msgs::sensor_msgs::{LaserScan, PointCloud2};
use folla_msgs::tf2_msgs::TFMessage;
use folla_msgs::visualization_msgs::MarkerArray;
use folla_msgs::{RosMessage, Time};
use folla_ros::convert;
use folla_ros::core::{insert_tf, seconds, LogEvent, LogThrottle, NodeCore};
use folla_ros::input_record::{Payload, RecordError, RecordedInput, TICK};
use folla_ros::tf::{LookupTime, TfBuffer};
use folla_types::{Pose2, Twist2, Vec2};
use std::collections::BTreeMap;

/// Period of the throttle on bad-input warnings, s of node time.
const WARN_PERIOD: f64 = 5.0;
/// A scan stamped ahead of the node clock by more than this is dropped, s.
const MAX_LEAD: f64 = 0.5;
/// How far inside the chair's circle the point of a covered sensor is put, m.
const TOUCH_DEPTH: f64 = 1e-3;

/// The `input` names of the records (the names in docs/interfaces.md, whatever the
/// remapping). Scans and clouds are recorded under their topic as written in the parameters.
pub mod inputs {
    pub const CMD_VEL_NAV: &str = "/cmd_vel_nav";
    pub const ODOM: &str = "/odom";
    pub use folla_ros::core::TF_STATIC;
    pub const SHUTDOWN: &str = "shutdown";
}

/// A velocity command in the type the parameters ask for (in and out alike).
#[derive(Debug, Clone, PartialEq)]
pub enum Command {
    Plain(Twist),
    Stamped(TwistStamped),
}

impl Command {
    fn twist(&self) -> &Twist {
        match self {
            Command::Plain(t) => t,
            Command::Stamped(s) => &s.twist,
        }
    }

    /// The same type with (v, ω) replaced.
    fn with(&self, cmd: Twist2) -> Command {
        match self {
            Command::Plain(_) => Command::Plain(convert::twist::twist(&cmd)),
            Command::Stamped(s) => Command::Stamped(TwistStamped {
                header: s.header.clone(),
                twist: convert::twist::twist(&cmd),
            }),
        }
    }
}

/// One input of the collision monitor.
#[derive(Debug, Clone, PartialEq)]
pub enum MonitorInput {
    /// A scan of `topic`, one of `scan_topics` (as written there).
    Scan {
        topic: String,
        msg: LaserScan,
    },
    /// A cloud of `topic`, one of `cloud_topics` (as written there).
    Cloud {
        topic: String,
        msg: PointCloud2,
    },
    /// The controller's command (`/cmd_vel_nav`).
    Cmd(Command),
    Odom(Box<Odometry>),
    TfStatic(TFMessage),
    /// The timer: a zero when the scans went stale since the last command.
    Tick,
    /// The node is stopping: the summary.
    Shutdown,
}

/// One output of the collision monitor.
#[derive(Debug, Clone, PartialEq)]
pub enum MonitorOutput {
    /// Publish on `/cmd_vel`.
    Cmd(Command),
    /// Publish on `~/state`.
    State(DiagnosticArray),
    /// Publish on `~/markers`.
    Markers(MarkerArray),
    Log(LogEvent),
}

/// What the monitor counts: per run in reports, in `~/state`, in the shutdown summary.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct MonitorCounts {
    /// Commands sent on `/cmd_vel`.
    pub commands: u64,
    /// Of them, changed (scaled, stopped or zeroed).
    pub limited: u64,
    /// Times the monitor went from passing commands to changing them.
    pub activations: u64,
    /// Of the commands changed, by the stop model.
    pub stops: u64,
    /// Of the commands changed, zeroed for stale scans (or a malformed command).
    pub stale: u64,
}

/// The newest points of one scan or cloud topic.
#[derive(Debug, Clone)]
struct TopicPoints {
    stamp: f64,
    points: Vec<Vec2>,
}

/// The last command sent.
#[derive(Debug, Clone)]
struct Sent {
    at: f64,
    cmd: Twist2,
    model: Model,
}

/// The collision monitor's core.
#[derive(Debug)]
pub struct MonitorNode {
    params: MonitorParams,
    tf: TfBuffer,
    topics: BTreeMap<String, TopicPoints>,
    /// The last command received and when.
    last_in: Option<(f64, Command)>,
    last_out: Option<Sent>,
    /// The latest odometry: the twist and its stamp, s.
    odom: Option<(Twist2, f64)>,
    throttle: LogThrottle,
    counts: MonitorCounts,
}

impl MonitorNode {
    pub fn new(params: MonitorParams) -> Result<Self, folla_types::ParamError> {
        use folla_types::NodeParameters as _;
        params.validate()?;
        Ok(Self {
            params,
            tf: TfBuffer::default(),
            topics: BTreeMap::new(),
            last_in: None,
            last_out: None,
            odom: None,
            throttle: LogThrottle::new(WARN_PERIOD),
            counts: MonitorCounts::default(),
        })
    }

    pub fn params(&self) -> &MonitorParams {
        &self.params
    }

    /// What the monitor counted so far.
    pub fn counts(&self) -> MonitorCounts {
        self.counts
    }

    /// Hands one input to the core at node time `now` (`None` before the node clock has a
    /// time) and returns what to publish and log, in order.
    pub fn handle(&mut self, now: Option<Time>, input: MonitorInput) -> Vec<MonitorOutput> {
        let mut out = Vec::new();
        let t = seconds(now);
        match input {
            MonitorInput::Scan { topic, msg } => {
                if self.on_scan(t, &topic, &msg, &mut out) {
                    self.recheck(now, &mut out);
                }
            }
            MonitorInput::Cloud { topic, msg } => {
                if self.on_cloud(t, &topic, &msg, &mut out) {
                    self.recheck(now, &mut out);
                }
            }
            MonitorInput::Cmd(cmd) => self.on_cmd(now, cmd, &mut out),
            MonitorInput::Odom(msg) => match convert::odometry::twist(&msg) {
                Ok((twist, stamp)) => self.odom = Some((twist, stamp)),
                Err(e) => self.warn(inputs::ODOM, t, format!("/odom dropped: {e}"), &mut out),
            },
            MonitorInput::TfStatic(msg) => {
                let events = insert_tf(&mut self.tf, &mut self.throttle, t, &msg, true);
                out.extend(events.into_iter().map(MonitorOutput::Log));
            }
            MonitorInput::Tick => self.on_tick(now, &mut out),
            MonitorInput::Shutdown => {
                // Leave the wheelchair at rest.
                let zero = Twist2::new(0.0, 0.0);
                let cmd = if self.params.stamped_cmd_vel {
                    Command::Stamped(convert::twist::twist_stamped(
                        now.unwrap_or_default(),
                        &zero,
                    ))
                } else {
                    Command::Plain(convert::twist::twist(&zero))
                };
                out.push(MonitorOutput::Cmd(cmd));
                out.push(MonitorOutput::Log(self.summary_line()));
            }
        }
        out
    }

    fn warn(&mut self, key: &str, t: Option<f64>, message: String, out: &mut Vec<MonitorOutput>) {
        if let Some(e) = self.throttle.warn(key, t, message) {
            out.push(MonitorOutput::Log(e));
        }
    }

    /// Stores a scan's points; whether it was used.
    fn on_scan(
        &mut self,
        t: Option<f64>,
        topic: &str,
        msg: &LaserScan,
        out: &mut Vec<MonitorOutput>,
    ) -> bool {
        if !self.params.scan_topics.iter().any(|s| s == topic) {
            let text = format!("{topic}: not one of scan_topics, scan dropped");
            self.warn(&format!("{topic}:unknown"), t, text, out);
            return false;
        }
        let stamp = msg.header.stamp.as_seconds();
        let Some(pose) = self.usable(t, topic, stamp, &msg.header.frame_id, out) else {
            return false;
        };
        match ros_convert::scan_points(msg, &pose) {
            Ok(mut points) => {
                if ros_convert::is_covered(msg) {
                    let text = format!(
                        "{topic}: the lidar is covered (most readings too close to range): \
                         the chair is taken to touch something at its bearing"
                    );
                    self.warn(&format!("{topic}:covered"), t, text, out);
                    points.push(touching(pose.position(), self.params.wheelchair_radius));
                }
                self.store(topic, stamp, points)
            }
            Err(e) => {
                self.warn(
                    &format!("{topic}:malformed"),
                    t,
                    format!("{topic}: scan dropped: {e}"),
                    out,
                );
                false
            }
        }
    }

    /// Stores a cloud's points; whether it was used.
    fn on_cloud(
        &mut self,
        t: Option<f64>,
        topic: &str,
        msg: &PointCloud2,
        out: &mut Vec<MonitorOutput>,
    ) -> bool {
        if !self.params.cloud_topics.iter().any(|s| s == topic) {
            let text = format!("{topic}: not one of cloud_topics, cloud dropped");
            self.warn(&format!("{topic}:unknown"), t, text, out);
            return false;
        }
        let stamp = msg.header.stamp.as_seconds();
        let Some(pose) = self.usable(t, topic, stamp, &msg.header.frame_id, out) else {
            return false;
        };
        match point_cloud::read_points(msg) {
            Ok(points) => {
                let points = points
                    .iter()
                    .map(|p| Vec2::new(p.x, p.y))
                    .filter(|p| p.x.is_finite() && p.y.is_finite())
                    .map(|p| pose.transform_point(p))
                    .collect();
                self.store(topic, stamp, points)
            }
            Err(e) => {
                self.warn(
                    &format!("{topic}:malformed"),
                    t,
                    format!("{topic}: cloud dropped: {e}"),
                    out,
                );
                false
            }
        }
    }

    fn store(&mut self, topic: &str, stamp: f64, points: Vec<Vec2>) -> bool {
        self.topics
            .insert(topic.to_string(), TopicPoints { stamp, points });
        true
    }

    /// The sensor's pose in `base_frame` when the stamp is usable, else `None` (warned).
    fn usable(
        &mut self,
        t: Option<f64>,
        topic: &str,
        stamp: f64,
        frame: &str,
        out: &mut Vec<MonitorOutput>,
    ) -> Option<Pose2> {
        if let Some(now) = t {
            if !stamp.is_finite() || now - stamp > self.params.scan_timeout {
                let text = format!("{topic}: stale input dropped: stamp {stamp:.3} s at {now:.3} s (scan_timeout {} s)", self.params.scan_timeout);
                self.warn(&format!("{topic}:stale"), t, text, out);
                return None;
            }
            if stamp - now > MAX_LEAD {
                let text = format!(
                    "{topic}: input from the future dropped: stamp {stamp:.3} s at {now:.3} s"
                );
                self.warn(&format!("{topic}:ahead"), t, text, out);
                return None;
            }
        }
        match self
            .tf
            .lookup_pose2(&self.params.base_frame, frame, LookupTime::Latest)
        {
            Ok(p) => Some(p),
            Err(e) => {
                let base = &self.params.base_frame;
                let text = format!("{topic}: dropped, no transform {base} ← {frame:?}: {e}");
                self.warn(&format!("{topic}:tf"), t, text, out);
                None
            }
        }
    }

    /// The first of `scan_topics` without a fresh scan at `t`, if any.
    fn stale_topic(&self, t: Option<f64>) -> Option<&str> {
        let timeout = self.params.scan_timeout;
        self.params
            .scan_topics
            .iter()
            .find(|topic| match (self.topics.get(*topic), t) {
                (None, _) => true,
                (Some(_), None) => false,
                (Some(p), Some(now)) => now - p.stamp > timeout,
            })
            .map(String::as_str)
    }

    /// Every fresh point: the scan topics' and the fresh clouds'.
    fn points(&self, t: Option<f64>) -> Vec<Vec2> {
        let timeout = self.params.scan_timeout;
        self.topics
            .values()
            .filter(|p| t.is_none_or(|now| now - p.stamp <= timeout))
            .flat_map(|p| p.points.iter().copied())
            .collect()
    }

    fn on_cmd(&mut self, now: Option<Time>, cmd: Command, out: &mut Vec<MonitorOutput>) {
        let t = seconds(now);
        self.last_in = Some((t.unwrap_or(f64::NAN), cmd.clone()));
        let decision = self.judge(t, &cmd, out);
        self.send(now, &cmd, decision, out);
    }

    /// A new scan: the last command again, when it is fresh and the new points leave the chair
    /// unable to stop in time at the speed sent ([`Decision::urgent`]). A gentler limit, or a
    /// looser one, waits for the controller's next command: re-scaling at the scan rate would
    /// add its steps to the controller's own braking within one period.
    fn recheck(&mut self, now: Option<Time>, out: &mut Vec<MonitorOutput>) {
        let t = seconds(now);
        let Some((at, cmd)) = self.last_in.clone() else {
            return;
        };
        let fresh = t.is_none_or(|now| now - at <= self.params.cmd_timeout);
        if !fresh {
            return;
        }
        let decision = self.judge(t, &cmd, out);
        let tightens = self
            .last_out
            .as_ref()
            .is_none_or(|s| decision.cmd.v.abs() < s.cmd.v.abs());
        if decision.urgent && tightens {
            self.send(now, &cmd, decision, out);
        }
    }

    /// Whether a [`MonitorInput::Tick`] at `now` has work: the last command sent moves the
    /// chair and a scan topic went stale since. The binary and the headless runner only tick
    /// then, so that idle ticks are not recorded.
    pub fn tick_due(&self, now: Time) -> bool {
        let moving = self
            .last_out
            .as_ref()
            .is_some_and(|s| s.cmd != Twist2::new(0.0, 0.0));
        moving && self.stale_topic(Some(now.as_seconds())).is_some()
    }

    fn on_tick(&mut self, now: Option<Time>, out: &mut Vec<MonitorOutput>) {
        let due = now.is_some_and(|t| self.tick_due(t));
        if due {
            if let Some((_, cmd)) = self.last_in.clone() {
                let decision = self.judge(seconds(now), &cmd, out);
                self.send(now, &cmd, decision, out);
            }
        }
    }

    /// The decision on one command at `t`.
    fn judge(&mut self, t: Option<f64>, cmd: &Command, out: &mut Vec<MonitorOutput>) -> Decision {
        let twist = convert::twist::command(cmd.twist());
        if !twist.is_finite() {
            self.warn(
                "cmd:non_finite",
                t,
                format!("{}: non-finite command, zero sent", inputs::CMD_VEL_NAV),
                out,
            );
            return Decision::stale();
        }
        if twist == Twist2::new(0.0, 0.0) {
            // Standing still is always allowed: a stop passes as it came.
            return decide(&[], twist, None, &self.params);
        }
        if let Some(topic) = self.stale_topic(t) {
            let text = format!(
                "{topic}: no scan within scan_timeout ({} s): zero sent",
                self.params.scan_timeout
            );
            self.warn("stale", t, text, out);
            return Decision::stale();
        }
        let from = self.brake_from(t, twist);
        decide(&self.points(t), twist, from, &self.params)
    }

    /// The speed the chair brakes from, along the command's direction: the one sent last, and
    /// how long ago; after a silence of the controller (`cmd_timeout`) the measured one.
    fn brake_from(&self, t: Option<f64>, cmd: Twist2) -> Option<BrakeFrom> {
        let along = |was: Twist2, elapsed: f64| BrakeFrom {
            speed: (was.v * cmd.v.signum()).max(0.0),
            elapsed,
        };
        let sent = self.last_out.as_ref()?;
        let now = t.unwrap_or(sent.at);
        let elapsed = (now - sent.at).max(0.0);
        if elapsed <= self.params.cmd_timeout {
            return Some(along(sent.cmd, elapsed));
        }
        let (twist, stamp) = self.odom?;
        (now - stamp <= self.params.odom_timeout).then(|| along(twist, (now - stamp).max(0.0)))
    }

    fn send(
        &mut self,
        now: Option<Time>,
        cmd: &Command,
        decision: Decision,
        out: &mut Vec<MonitorOutput>,
    ) {
        let t = seconds(now);
        let was_active = self.last_out.as_ref().is_some_and(|s| s.model.is_active());
        let c = &mut self.counts;
        c.commands += 1;
        if decision.model.is_active() {
            c.limited += 1;
            c.activations += u64::from(!was_active);
            c.stops += u64::from(decision.model == Model::Stop);
            c.stale += u64::from(decision.model == Model::Stale);
        }
        if decision.model.is_active() && !was_active {
            let text = ros_convert::describe(&decision);
            out.push(MonitorOutput::Log(LogEvent::info(text)));
        }
        // Below the limits the command passes as it came, bit for bit.
        let sent = if decision.model == Model::Pass {
            cmd.clone()
        } else {
            cmd.with(decision.cmd)
        };
        out.push(MonitorOutput::Cmd(sent));
        let stamp = now.unwrap_or_default();
        out.push(MonitorOutput::State(ros_convert::state(
            stamp,
            &decision,
            &self.counts,
        )));
        out.push(MonitorOutput::Markers(ros_convert::markers(
            stamp,
            &self.params,
            &decision,
        )));
        self.last_out = Some(Sent {
            at: t.unwrap_or(f64::NAN),
            cmd: decision.cmd,
            model: decision.model,
        });
    }

    /// The shutdown summary.
    pub fn summary_line(&self) -> LogEvent {
        let c = &self.counts;
        LogEvent::info(format!(
            "collision monitor stopped: {} commands, {} changed ({} activations, {} stops, {} zero for stale scans)",
            c.commands, c.limited, c.activations, c.stops, c.stale
        ))
    }
}

impl NodeCore for MonitorNode {
    type Input = MonitorInput;
    type Output = MonitorOutput;

    fn handle(&mut self, now: Option<Time>, input: MonitorInput) -> Vec<MonitorOutput> {
        MonitorNode::handle(self, now, input)
    }
}

impl RecordedInput for MonitorInput {
    fn payload(&self) -> Result<Payload, RecordError> {
        use MonitorInput as I;
        match self {
            I::Scan { topic, msg } => Payload::message(topic, msg),
            I::Cloud { topic, msg } => Payload::message(topic, msg),
            I::Cmd(Command::Plain(m)) => Payload::message(inputs::CMD_VEL_NAV, m),
            I::Cmd(Command::Stamped(m)) => Payload::message(inputs::CMD_VEL_NAV, m),
            I::Odom(m) => Payload::message(inputs::ODOM, m.as_ref()),
            I::TfStatic(m) => Payload::message(inputs::TF_STATIC, m),
            I::Tick => Ok(Payload::bare(TICK)),
            I::Shutdown => Ok(Payload::bare(inputs::SHUTDOWN)),
        }
    }

    fn from_payload(p: &Payload) -> Result<Self, RecordError> {
        use MonitorInput as I;
        // Scans and clouds first, by type: their topics are parameters.
        if p.type_name == LaserScan::ros_type_name() {
            return Ok(I::Scan {
                topic: p.input.clone(),
                msg: p.decode()?,
            });
        }
        if p.type_name == PointCloud2::ros_type_name() {
            return Ok(I::Cloud {
                topic: p.input.clone(),
                msg: p.decode()?,
            });
        }
        Ok(match p.input.as_str() {
            inputs::CMD_VEL_NAV if p.type_name == TwistStamped::ros_type_name() => {
                I::Cmd(Command::Stamped(p.decode()?))
            }
            inputs::CMD_VEL_NAV => I::Cmd(Command::Plain(p.decode()?)),
            inputs::ODOM => I::Odom(Box::new(p.decode()?)),
            inputs::TF_STATIC => I::TfStatic(p.decode()?),
            TICK => I::Tick,
            inputs::SHUTDOWN => I::Shutdown,
            _ => return Err(p.unknown()),
        })
    }
}

/// Where a covered sensor at `sensor` (base frame) says the chair touches something: on the
/// chair's circle at the sensor's bearing, just inside it, so that the stop model stops any
/// motion of C towards it (turning, and moving away, stay free). A sensor at C says nothing.
fn touching(sensor: Vec2, radius: f64) -> Vec2 {
    let d = sensor.norm();
    if d < 1e-9 {
        return sensor;
    }
    sensor * ((radius - TOUCH_DEPTH) / d)
}
