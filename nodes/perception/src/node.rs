//! [`PerceptionNode`]: the whole behaviour of the `/perception` node, sans IO.
//!
//! Typed inputs with the node clock's time in ([`PerceptionInput`]), typed outputs out
//! ([`PerceptionOutput`]): the `folla_perception` binary only maps topics onto
//! [`PerceptionNode::handle`] and publishes what comes back; the headless runner and the
//! replay tool drive the same core. Everything the node decides lives here:
//!
//! - the stamp checks of every scan and cloud against the node clock (`max_input_age`,
//!   `max_input_lead`), the sensor's pose from tf at the message's own stamp, NaN or negative
//!   ranges (skipped, the valid ones used), cloud layout faults: each fault drops the message
//!   (or the bad readings) with a warning throttled per topic and kind of fault, so one fault
//!   never hides another;
//! - the cycle trigger: the sweeps received since the last cycle are merged (the two lidars'
//!   views cluster together); a cycle runs at each sweep of the first of `scan_topics`, or at
//!   any sweep once that topic has been silent for `primary_scan_timeout` (by the stamps);
//! - a cycle stamped before the previous one is dropped, unless the clock itself went back
//!   (then the tracks reset); a node clock that jumps back by more than
//!   [`CLOCK_RESTART`] (a simulator restart) resets tracks, pending sweeps and the tf history;
//! - per cycle, `/obstacles` and `~/markers`, stamped with the newest input of the cycle.
//!
//! Deterministic: the same inputs at the same times give the same outputs, bit for bit. The
//! only clock read is the thread's CPU time around each cycle, which reaches nothing but the
//! shutdown summary.

use crate::input::{check_stamp, on_time_backwards, BackwardsAction, StampVerdict, CLOCK_RESTART};
use crate::ros_convert::{self, cloud_error_kind, raw_scan};
use crate::{
    points_to_sweep, scan_to_sweep_into, Perception, PerceptionError, PerceptionParams, Sweep,
};
use folla_msgs::folla_msgs::ObstacleArray;
use folla_msgs::geometry_msgs::TransformStamped;
use folla_msgs::nav_msgs::OccupancyGrid;
use folla_msgs::point_cloud;
use folla_msgs::sensor_msgs::{LaserScan, PointCloud2};
use folla_msgs::tf2_msgs::TFMessage;
use folla_msgs::visualization_msgs::MarkerArray;
use folla_msgs::{RosMessage, Time};
use folla_ros::convert;
use folla_ros::core::{seconds, LogEvent, LogThrottle, NodeCore};
use folla_ros::input_record::{Payload, RecordError, RecordedInput};
use folla_ros::tf::{LookupTime, TfBuffer};
use folla_types::{ParamError, Pose2, Vec2};
use std::collections::BTreeMap;

/// Period of the throttle on bad-input warnings, s of node time.
const WARN_PERIOD: f64 = 5.0;

/// Sweeps kept for their point buffers between cycles (two lidars, with room to spare).
const SPARE_SWEEPS: usize = 4;

/// The `input` names of the records. Scans and clouds are recorded under their topic as
/// written in `scan_topics` / `cloud_topics` (whatever the remapping) and told apart by their
/// message type.
pub mod inputs {
    pub const MAP: &str = "/map";
    pub const TF: &str = "/tf";
    pub const TF_STATIC: &str = "/tf_static";
    pub const SHUTDOWN: &str = "shutdown";
}

/// One input of the perception node.
#[derive(Debug, Clone, PartialEq)]
pub enum PerceptionInput {
    /// A scan of `topic`, one of `scan_topics` (as written there).
    Scan {
        topic: String,
        msg: LaserScan,
    },
    /// A point cloud of `topic`, one of `cloud_topics` (as written there).
    Cloud {
        topic: String,
        msg: PointCloud2,
    },
    Map(OccupancyGrid),
    Tf(TFMessage),
    TfStatic(TFMessage),
    /// The node is stopping: the summary.
    Shutdown,
}

/// One output of the perception node.
#[derive(Debug, Clone, PartialEq)]
pub enum PerceptionOutput {
    /// Publish on `/obstacles`.
    Obstacles(ObstacleArray),
    /// Publish on `~/markers`.
    Markers(MarkerArray),
    Log(LogEvent),
}

/// What the node counts for its shutdown summary.
#[derive(Debug, Default)]
struct Summary {
    cycle_ms: Vec<f64>,
    sweeps: u64,
    dropped: u64,
}

/// The perception node's core.
#[derive(Debug)]
pub struct PerceptionNode {
    perception: Perception,
    tf: TfBuffer,
    /// The latest valid `/tf_static` transform of each child frame, to rebuild the tf buffer
    /// from after a clock restart.
    statics: BTreeMap<String, TransformStamped>,
    /// The sweeps received since the last cycle, and the newest stamp among them.
    pending: Vec<Sweep>,
    pending_stamp: Option<Time>,
    /// Sweeps of past cycles, their point buffers reused for the next scans.
    spare: Vec<Sweep>,
    /// Stamp of the last sweep of the first scan topic, s.
    last_primary: f64,
    /// The latest node time seen, s.
    latest_now: f64,
    throttle: LogThrottle,
    summary: Summary,
}

/// The throttle key of one kind of fault on one topic: each kind is throttled on its own, so
/// one fault never hides another.
fn key(topic: &str, kind: &str) -> String {
    format!("{topic}:{kind}")
}

impl PerceptionNode {
    /// A core without a map or tracks. Refuses invalid parameters.
    pub fn new(params: PerceptionParams) -> Result<Self, ParamError> {
        Ok(Self {
            perception: Perception::new(params)?,
            tf: TfBuffer::default(),
            statics: BTreeMap::new(),
            pending: Vec::new(),
            pending_stamp: None,
            spare: Vec::new(),
            last_primary: f64::NEG_INFINITY,
            latest_now: f64::NEG_INFINITY,
            throttle: LogThrottle::new(WARN_PERIOD),
            summary: Summary::default(),
        })
    }

    pub fn params(&self) -> &PerceptionParams {
        self.perception.params()
    }

    /// The library pipeline (tests, benches: its tracks and last cycle's figures).
    pub fn perception(&self) -> &Perception {
        &self.perception
    }

    /// Hands one input to the core at node time `now` (`None` before the node clock has a
    /// time) and returns what to publish and log, in order.
    pub fn handle(&mut self, now: Option<Time>, input: PerceptionInput) -> Vec<PerceptionOutput> {
        let mut out = Vec::new();
        let t = seconds(now);
        self.watch_clock(t, &mut out);
        match input {
            PerceptionInput::Scan { topic, msg } => self.on_scan(t, &topic, &msg, &mut out),
            PerceptionInput::Cloud { topic, msg } => self.on_cloud(t, &topic, &msg, &mut out),
            PerceptionInput::Map(msg) => self.on_map(t, &msg, &mut out),
            PerceptionInput::Tf(msg) => self.on_tf(t, &msg, false, &mut out),
            PerceptionInput::TfStatic(msg) => self.on_tf(t, &msg, true, &mut out),
            PerceptionInput::Shutdown => out.push(PerceptionOutput::Log(self.summary_line())),
        }
        out
    }

    fn warn(
        &mut self,
        key: &str,
        t: Option<f64>,
        message: String,
        out: &mut Vec<PerceptionOutput>,
    ) {
        if let Some(e) = self.throttle.warn(key, t, message) {
            out.push(PerceptionOutput::Log(e));
        }
    }

    /// A scan or cloud not used: counted, and a throttled warning.
    fn drop_input(
        &mut self,
        key: &str,
        t: Option<f64>,
        message: String,
        out: &mut Vec<PerceptionOutput>,
    ) {
        self.summary.dropped += 1;
        self.warn(key, t, message, out);
    }

    /// A node clock gone back by more than [`CLOCK_RESTART`] is a restart (a simulator reset,
    /// a bag looping): the old run's tracks, sweeps and tf history would refuse or corrupt
    /// every input of the new one (the tf buffer would drop the new, older samples as out of
    /// its cache window).
    fn watch_clock(&mut self, t: Option<f64>, out: &mut Vec<PerceptionOutput>) {
        let Some(t) = t else { return };
        if t + CLOCK_RESTART < self.latest_now {
            out.push(PerceptionOutput::Log(LogEvent::warn(format!(
                "the clock went back from {:.3} s to {t:.3} s: tracks, pending scans and tf history reset",
                self.latest_now
            ))));
            self.restart();
            self.latest_now = t;
        } else {
            self.latest_now = self.latest_now.max(t);
        }
    }

    fn restart(&mut self) {
        self.perception.reset();
        self.pending.clear();
        self.pending_stamp = None;
        self.last_primary = f64::NEG_INFINITY;
        self.tf = TfBuffer::default();
        for m in self.statics.values() {
            // Each was inserted once without error, and a tree stays a tree in any order.
            let _ = self.tf.insert_msgs(std::slice::from_ref(m), true);
        }
    }

    fn on_tf(
        &mut self,
        t: Option<f64>,
        msg: &TFMessage,
        is_static: bool,
        out: &mut Vec<PerceptionOutput>,
    ) {
        let topic = if is_static {
            inputs::TF_STATIC
        } else {
            inputs::TF
        };
        for m in &msg.transforms {
            let errors = self.tf.insert_msgs(std::slice::from_ref(m), is_static);
            if errors.is_empty() && is_static {
                let child = m.child_frame_id.trim_start_matches('/').to_string();
                self.statics.insert(child, m.clone());
            }
            for e in errors {
                self.warn(topic, t, format!("{topic}: {e}"), out);
            }
        }
    }

    fn on_map(&mut self, t: Option<f64>, msg: &OccupancyGrid, out: &mut Vec<PerceptionOutput>) {
        match convert::occupancy::grid_map_in(msg, &self.params().global_frame) {
            Ok(map) => {
                self.perception.set_map(&map);
                out.push(PerceptionOutput::Log(LogEvent::info(format!(
                    "map received: {} × {} cells of {:.3} m",
                    map.width(),
                    map.height(),
                    map.resolution()
                ))));
            }
            Err(e) => self.warn(inputs::MAP, t, format!("/map dropped: {e}"), out),
        }
    }

    fn on_scan(
        &mut self,
        t: Option<f64>,
        topic: &str,
        msg: &LaserScan,
        out: &mut Vec<PerceptionOutput>,
    ) {
        let Some(index) = self.params().scan_topics.iter().position(|s| s == topic) else {
            let text = format!("{topic}: not one of scan_topics, scan dropped");
            return self.drop_input(&key(topic, "unknown_topic"), t, text, out);
        };
        let stamp = msg.header.stamp;
        if !self.fresh(topic, stamp, t, out) {
            return;
        }
        let Some(pose) = self.sensor_pose(topic, &msg.header.frame_id, stamp, t, out) else {
            return;
        };
        let mut sweep = self.spare.pop().unwrap_or_default();
        match scan_to_sweep_into(&raw_scan(msg), &pose, &mut sweep) {
            Ok(()) => {
                let k = sweep.skipped;
                if k.invalid() > 0 {
                    let text = format!(
                        "{topic}: invalid ranges skipped ({} NaN, {} negative of {}), the valid ones used",
                        k.nan,
                        k.negative,
                        msg.ranges.len()
                    );
                    self.warn(&key(topic, "invalid_ranges"), t, text, out);
                }
                self.add_sweep(t, stamp, sweep, index == 0, out);
            }
            Err(e) => {
                self.spare.push(sweep);
                let text = format!("{topic}: scan dropped: {e}");
                self.drop_input(&key(topic, e.kind()), t, text, out);
            }
        }
    }

    fn on_cloud(
        &mut self,
        t: Option<f64>,
        topic: &str,
        msg: &PointCloud2,
        out: &mut Vec<PerceptionOutput>,
    ) {
        if !self.params().cloud_topics.iter().any(|s| s == topic) {
            let text = format!("{topic}: not one of cloud_topics, cloud dropped");
            return self.drop_input(&key(topic, "unknown_topic"), t, text, out);
        }
        let points = match point_cloud::read_points(msg) {
            Ok(p) => p,
            Err(e) => {
                let text = format!("{topic}: cloud dropped: {e}");
                return self.drop_input(&key(topic, cloud_error_kind(&e)), t, text, out);
            }
        };
        let stamp = msg.header.stamp;
        if !self.fresh(topic, stamp, t, out) {
            return;
        }
        let Some(pose) = self.sensor_pose(topic, &msg.header.frame_id, stamp, t, out) else {
            return;
        };
        let xy: Vec<Vec2> = points.iter().map(|p| Vec2::new(p.x, p.y)).collect();
        // A single-row cloud (a 2-D lidar's) is in beam order; others are not.
        match points_to_sweep(&xy, &pose, msg.height == 1) {
            Ok(sweep) => self.add_sweep(t, stamp, sweep, false, out),
            Err(e) => {
                let text = format!("{topic}: cloud dropped: {e}");
                self.drop_input(&key(topic, e.kind()), t, text, out);
            }
        }
    }

    /// Whether a scan or cloud stamped `stamp` is recent enough by the node clock (with no
    /// clock time yet, nothing can be judged: it is).
    fn fresh(
        &mut self,
        topic: &str,
        stamp: Time,
        t: Option<f64>,
        out: &mut Vec<PerceptionOutput>,
    ) -> bool {
        let (max_age, max_lead) = (self.params().max_input_age, self.params().max_input_lead);
        let s = stamp.as_seconds();
        let (kind, text) = match check_stamp(s, t, max_age, max_lead) {
            StampVerdict::Fresh => return true,
            StampVerdict::Stale { age } => (
                "stale",
                format!("{topic}: stale input dropped: stamp {s:.3} s is {age:.3} s old (max_input_age {max_age} s)"),
            ),
            StampVerdict::Ahead { lead } => (
                "ahead",
                format!("{topic}: input from the future dropped: stamp {s:.3} s is {lead:.3} s ahead of the clock (max_input_lead {max_lead} s)"),
            ),
        };
        self.drop_input(&key(topic, kind), t, text, out);
        false
    }

    /// The sensor's pose in `global_frame` at `stamp` from tf, or `None` (throttled warning)
    /// when the frame is unknown or not known at that time.
    fn sensor_pose(
        &mut self,
        topic: &str,
        sensor_frame: &str,
        stamp: Time,
        t: Option<f64>,
        out: &mut Vec<PerceptionOutput>,
    ) -> Option<Pose2> {
        let frame = &self.perception.params().global_frame;
        match self
            .tf
            .lookup_pose2(frame, sensor_frame, LookupTime::At(stamp.as_nanos()))
        {
            Ok(p) => Some(p),
            Err(e) => {
                let text = format!(
                    "{topic}: dropped, no transform {frame} ← {sensor_frame:?} at {:.3} s: {e}",
                    stamp.as_seconds()
                );
                self.drop_input(&key(topic, "tf"), t, text, out);
                None
            }
        }
    }

    /// Adds a sweep to the next cycle, and runs the cycle when it is due.
    fn add_sweep(
        &mut self,
        t: Option<f64>,
        stamp: Time,
        sweep: Sweep,
        primary: bool,
        out: &mut Vec<PerceptionOutput>,
    ) {
        self.summary.sweeps += 1;
        self.pending.push(sweep);
        let newest = match self.pending_stamp {
            Some(p) if p.as_nanos() >= stamp.as_nanos() => p,
            _ => stamp,
        };
        self.pending_stamp = Some(newest);
        if primary {
            self.last_primary = stamp.as_seconds();
        }
        let silence = newest.as_seconds() - self.last_primary;
        if primary || silence > self.params().primary_scan_timeout {
            self.run_cycle(t, newest, out);
        }
    }

    /// One perception cycle on the pending sweeps, at their newest stamp.
    fn run_cycle(&mut self, t: Option<f64>, stamp: Time, out: &mut Vec<PerceptionOutput>) {
        let sweeps = std::mem::take(&mut self.pending);
        self.pending_stamp = None;
        let cycle_stamp = stamp.as_seconds();
        let started = cpu_time::ThreadTime::now();
        let mut result = self.perception.update(cycle_stamp, &sweeps);
        if let Err(PerceptionError::TimeWentBackwards { previous, .. }) = result {
            match on_time_backwards(t, previous) {
                BackwardsAction::Reset => {
                    out.push(PerceptionOutput::Log(LogEvent::warn(format!(
                        "the clock went back (cycle at {cycle_stamp:.3} s after one at {previous:.3} s): tracks reset"
                    ))));
                    self.perception.reset();
                    self.last_primary = f64::NEG_INFINITY;
                    result = self.perception.update(cycle_stamp, &sweeps);
                }
                BackwardsAction::Drop => self.warn(
                    "cycle:out_of_order",
                    t,
                    format!("inputs out of order: cycle at {cycle_stamp:.3} s is before the previous one at {previous:.3} s, dropped"),
                    out,
                ),
            }
        }
        let cycle_ms = started.elapsed().as_secs_f64() * 1e3;
        // Keep the allocations for the next cycle: the list, and the scans' point buffers
        // (a few: clouds arrive as new buffers and need not pile up).
        self.pending = sweeps;
        let room = SPARE_SWEEPS.saturating_sub(self.spare.len());
        self.spare.extend(self.pending.drain(..).take(room));
        match result {
            Ok(obstacles) => {
                self.summary.cycle_ms.push(cycle_ms);
                let frame = &self.perception.params().global_frame;
                let stamp = stamp.normalized();
                out.push(PerceptionOutput::Obstacles(
                    convert::obstacles::obstacle_array(stamp, frame, &obstacles),
                ));
                out.push(PerceptionOutput::Markers(ros_convert::markers(
                    stamp,
                    frame,
                    self.perception.tracks(),
                    &obstacles,
                )));
            }
            Err(PerceptionError::TimeWentBackwards { .. }) => {}
            Err(e) => self.warn("cycle", t, format!("cycle refused: {e}"), out),
        }
    }

    /// The shutdown summary: cycles and their CPU-time percentiles, sweeps used, inputs
    /// dropped.
    pub fn summary_line(&self) -> LogEvent {
        let s = &self.summary;
        let p = folla_types::stats::Percentiles::of(&s.cycle_ms);
        LogEvent::info(format!(
            "perception stopped: {} cycles, cycle CPU ms p50 {:.3} p99 {:.3} max {:.3}, {} scans and clouds used, {} dropped",
            s.cycle_ms.len(),
            p.map_or(0.0, |p| p.p50),
            p.map_or(0.0, |p| p.p99),
            p.map_or(0.0, |p| p.max),
            s.sweeps,
            s.dropped
        ))
    }
}

impl NodeCore for PerceptionNode {
    type Input = PerceptionInput;
    type Output = PerceptionOutput;

    fn handle(&mut self, now: Option<Time>, input: PerceptionInput) -> Vec<PerceptionOutput> {
        PerceptionNode::handle(self, now, input)
    }
}

impl RecordedInput for PerceptionInput {
    fn payload(&self) -> Result<Payload, RecordError> {
        use PerceptionInput as I;
        match self {
            I::Scan { topic, msg } => Payload::message(topic, msg),
            I::Cloud { topic, msg } => Payload::message(topic, msg),
            I::Map(m) => Payload::message(inputs::MAP, m),
            I::Tf(m) => Payload::message(inputs::TF, m),
            I::TfStatic(m) => Payload::message(inputs::TF_STATIC, m),
            I::Shutdown => Ok(Payload::bare(inputs::SHUTDOWN)),
        }
    }

    fn from_payload(p: &Payload) -> Result<Self, RecordError> {
        use PerceptionInput as I;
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
            inputs::MAP => I::Map(p.decode()?),
            inputs::TF => I::Tf(p.decode()?),
            inputs::TF_STATIC => I::TfStatic(p.decode()?),
            inputs::SHUTDOWN => I::Shutdown,
            _ => return Err(p.unknown()),
        })
    }
}
