//! [`SimNode`]: the whole behaviour of the `/wheelchair_sim` node, sans IO.
//!
//! Typed inputs in ([`SimInput`]), ready-to-publish messages out ([`SimOutput`]): the
//! `folla_sim` binary only maps `/cmd_vel` and a wall-clock timer onto [`SimNode::handle`],
//! publishes what comes back and writes the report files. The simulator owns time: inputs carry
//! no receive time, a command applies at the current simulated time, and every message is
//! stamped with the simulated instant it became due. Everything the node decides lives here:
//!
//! - the start: `/tf_static` and `/map`, once, stamped 0 ([`SimNode::start`]; the first
//!   [`SimNode::handle`] call emits them first if `start` was not called);
//! - per [`SimInput::Advance`]: what became due, in time order — `/odom` with its `/tf`, the
//!   two scans of an instant (the rear one first, see [`SimNode::flush_scans`]) followed by
//!   their merged `/cloud`, `/sim/pedestrians` — then one `/clock` at the new simulated time;
//! - `/cmd_vel`: non-finite commands ignored and commands beyond the wheel limit scaled, each
//!   with a warning throttled on simulated time;
//! - the end of the run (goal reached, duration elapsed): [`SimOutput::Ended`] is the last
//!   output of its batch and the node emits nothing more until [`SimInput::Shutdown`], which
//!   hands over the run's report once.
//!
//! Deterministic: the same scenario, parameters, seed and inputs give the same outputs, bit for
//! bit; nothing here reads a clock.

use crate::lidar::LaserScan;
use crate::record::{EndReason, RunRecord, RunReport};
use crate::ros_convert;
use crate::scenario::Scenario;
use crate::simulation::{OdometrySample, SimError, SimEvent, Simulation};
use crate::wheelchair::CommandOutcome;
use crate::SimParams;
use folla_msgs::folla_msgs::ObstacleArray;
use folla_msgs::geometry_msgs::{Twist, TwistStamped};
use folla_msgs::nav_msgs::{OccupancyGrid, Odometry};
use folla_msgs::rosgraph_msgs::Clock;
use folla_msgs::sensor_msgs::{LaserScan as LaserScanMsg, PointCloud2};
use folla_msgs::tf2_msgs::TFMessage;
use folla_msgs::Time;
use folla_ros::convert;
use folla_ros::core::{LogEvent, LogThrottle};
use folla_types::{Obstacle, Twist2};

/// Period of the throttle on `/cmd_vel` warnings, s of simulated time (a controller sending
/// NaN at 50 Hz logs one line per period, with the count).
const WARN_PERIOD: f64 = 2.0;

/// Topic of the front lidar's scans.
pub const SCAN_FRONT: &str = "/scan_front";
/// Topic of the rear lidar's scans.
pub const SCAN_REAR: &str = "/scan_rear";
/// Frame of the front lidar: its scans go on [`SCAN_FRONT`], every other one on [`SCAN_REAR`].
const FRAME_FRONT: &str = "laser_front";

/// One input of the simulator node.
#[derive(Debug, Clone, PartialEq)]
pub enum SimInput {
    /// `/cmd_vel` as `geometry_msgs/Twist` (`stamped_cmd_vel: false`).
    CmdVel(Twist),
    /// `/cmd_vel` as `geometry_msgs/TwistStamped` (`stamped_cmd_vel: true`). The header is not
    /// used: the command applies when it is received, like a plain one.
    CmdVelStamped(TwistStamped),
    /// Advance the simulation to this simulated time (no-op when it is not ahead).
    Advance(Time),
    /// The node is stopping (a signal, or after [`SimOutput::Ended`]): ends a run still going
    /// at the current simulated time and hands over the report.
    Shutdown,
}

/// One output of the simulator node: a message ready to publish, or what to log or write.
#[derive(Debug, Clone, PartialEq)]
pub enum SimOutput {
    /// Publish on `/odom`.
    Odom(Box<Odometry>),
    /// Publish on `/tf` (odom → base_link).
    Tf(TFMessage),
    /// Publish on `/tf_static` (base_link → laser_front, laser_rear; map → odom).
    TfStatic(TFMessage),
    /// Publish on `/clock`.
    Clock(Clock),
    /// Publish on `/map`.
    Map(OccupancyGrid),
    /// Publish on `topic` ([`SCAN_FRONT`] or [`SCAN_REAR`]).
    Scan {
        topic: &'static str,
        msg: LaserScanMsg,
    },
    /// Publish on `/cloud`.
    Cloud(PointCloud2),
    /// Publish on `/sim/pedestrians`.
    Pedestrians(ObstacleArray),
    /// The run ended (goal reached or duration elapsed); nothing follows until
    /// [`SimInput::Shutdown`].
    Ended {
        reason: EndReason,
    },
    /// The run's report.json, once, in answer to [`SimInput::Shutdown`].
    Report(Box<RunReport>),
    Log(LogEvent),
}

/// The simulator node's core.
#[derive(Debug)]
pub struct SimNode {
    sim: Simulation,
    started: bool,
    /// `Ended` was emitted (or the run was stopped): nothing more is published.
    ended: bool,
    reported: bool,
    /// Scans of the current instant not yet emitted, in the simulation's lidar order.
    pending_scans: Vec<LaserScan>,
    /// Whether `/cloud` is built (a runner whose perception reads only the scans turns it off).
    cloud: bool,
    throttle: LogThrottle,
}

impl SimNode {
    /// A node running `scenario` with its own seed.
    pub fn new(scenario: &Scenario, params: SimParams) -> Result<Self, SimError> {
        Self::with_seed(scenario, params, scenario.seed)
    }

    /// A node running `scenario` with an explicit seed (overriding the scenario's).
    pub fn with_seed(scenario: &Scenario, params: SimParams, seed: u64) -> Result<Self, SimError> {
        Ok(Self {
            sim: Simulation::with_seed(scenario, params, seed)?,
            started: false,
            ended: false,
            reported: false,
            pending_scans: Vec::new(),
            cloud: true,
            throttle: LogThrottle::new(WARN_PERIOD),
        })
    }

    /// The same node without `/cloud`: for a runner whose perception subscribes only the
    /// scans, so that no point cloud is built at every scan instant for nobody.
    pub fn without_cloud(mut self) -> Self {
        self.cloud = false;
        self
    }

    /// The simulation (state, parameters, record) for read access.
    pub fn simulation(&self) -> &Simulation {
        &self.sim
    }

    /// The simulation for the runner's own changes between steps (a soak's next goal).
    pub fn simulation_mut(&mut self) -> &mut Simulation {
        &mut self.sim
    }

    pub fn params(&self) -> &SimParams {
        self.sim.params()
    }

    /// The run's ground truth (the `--record` time series).
    pub fn record(&self) -> &RunRecord {
        self.sim.record()
    }

    /// Whether the run is over (ended or stopped): the binary stops advancing.
    pub fn ended(&self) -> bool {
        self.ended
    }

    /// The outputs of the start: `/tf_static`, `/map` (both stamped 0, published once; their
    /// QoS keeps them for late subscribers) and a log line. Empty when already started.
    pub fn start(&mut self) -> Vec<SimOutput> {
        if self.started {
            return Vec::new();
        }
        self.started = true;
        let zero = Time::from_seconds(0.0);
        let statics = self.sim.static_transforms();
        let tf_static = convert::tf::tf_message(
            zero,
            statics
                .iter()
                .map(|s| (s.parent, s.child.as_str(), &s.pose)),
        );
        let map = convert::occupancy::occupancy_grid(zero, "map", self.sim.map());
        vec![
            SimOutput::TfStatic(tf_static),
            SimOutput::Map(map),
            SimOutput::Log(LogEvent::info(format!(
                "simulation started: scenario {}",
                self.sim.scenario_name()
            ))),
        ]
    }

    /// Handles one input; the first call also emits the start outputs first when
    /// [`Self::start`] was not called.
    pub fn handle(&mut self, input: SimInput) -> Vec<SimOutput> {
        let mut out = self.start();
        match input {
            SimInput::CmdVel(twist) => self.command(&twist, &mut out),
            SimInput::CmdVelStamped(msg) => self.command(&msg.twist, &mut out),
            SimInput::Advance(t) => self.advance(t, &mut out),
            SimInput::Shutdown => self.shutdown(&mut out),
        }
        out
    }

    /// A `/cmd_vel` at the current simulated time (ignored once the run is over).
    fn command(&mut self, twist: &Twist, out: &mut Vec<SimOutput>) {
        if self.ended {
            return;
        }
        let t = self.sim.time();
        let cmd: Twist2 = convert::twist::command(twist);
        let warning = match self.sim.set_command(t, cmd) {
            CommandOutcome::RejectedNonFinite => self.throttle.warn(
                "cmd_nan",
                Some(t),
                format!(
                    "/cmd_vel ignored: non-finite value (linear.x {}, angular.z {})",
                    twist.linear.x, twist.angular.z
                ),
            ),
            CommandOutcome::Saturated { factor, .. } => self.throttle.warn(
                "cmd_sat",
                Some(t),
                format!("/cmd_vel exceeds the wheel limit: scaled by {factor:.3}"),
            ),
            CommandOutcome::Accepted => None,
        };
        out.extend(warning.map(SimOutput::Log));
    }

    /// Advances to `t`: every message that became due, then `/clock`, then `Ended` if the run
    /// ended on the way.
    fn advance(&mut self, t: Time, out: &mut Vec<SimOutput>) {
        if self.ended {
            return;
        }
        let mut ended = None;
        for event in self.sim.advance_to(t.as_seconds()) {
            match event {
                SimEvent::Odometry(o) => odometry(&o, out),
                SimEvent::Scan(s) => {
                    self.pending_scans.push(s);
                    if self.pending_scans.len() == self.sim.lidars().len() {
                        self.flush_scans(out);
                    }
                }
                SimEvent::Pedestrians { stamp, obstacles } => pedestrians(stamp, &obstacles, out),
                SimEvent::Ended { stamp, reason } => ended = Some((stamp, reason)),
            }
        }
        // The simulation emits every lidar's scan of an instant together; this only keeps an
        // incomplete set from lingering into a later batch.
        self.flush_scans(out);
        out.push(SimOutput::Clock(Clock {
            clock: Time::from_seconds(self.sim.time()),
        }));
        if let Some((stamp, reason)) = ended {
            self.ended = true;
            out.push(SimOutput::Log(LogEvent::info(format!(
                "run ended at {stamp:.3} s: {}",
                reason_text(reason)
            ))));
            out.push(SimOutput::Ended { reason });
        }
    }

    /// Emits the pending scans of one instant, then their merged `/cloud`.
    ///
    /// The scans go out in reverse lidar order, so the front scan comes last: perception runs
    /// a cycle at each scan of its primary topic (`/scan_front`, the first of its
    /// `scan_topics`) on the sweeps received until then, so a rear scan published after the
    /// front one would wait for the next cycle, one scan period late. The cloud keeps the
    /// lidar order (front points first), as before.
    fn flush_scans(&mut self, out: &mut Vec<SimOutput>) {
        if self.pending_scans.is_empty() {
            return;
        }
        let scans = std::mem::take(&mut self.pending_scans);
        // Built before the scans are moved into their messages.
        let cloud = self.cloud.then(|| {
            let pairs: Vec<_> = self
                .sim
                .lidars()
                .iter()
                .map(|l| l.mount)
                .zip(scans.iter())
                .collect();
            ros_convert::cloud(scans[0].stamp, &pairs)
        });
        for s in scans.into_iter().rev() {
            out.push(SimOutput::Scan {
                topic: scan_topic(&s.frame_id),
                msg: ros_convert::scan(s),
            });
        }
        out.extend(cloud.map(SimOutput::Cloud));
    }

    /// Ends a run still going at the current simulated time (the last instant the record has
    /// observed) and hands over the report, once.
    fn shutdown(&mut self, out: &mut Vec<SimOutput>) {
        if self.reported {
            return;
        }
        self.reported = true;
        if !self.ended {
            let t = self.sim.time();
            self.sim.stop(t);
            self.ended = true;
            out.push(SimOutput::Log(LogEvent::info(format!(
                "run stopped at {t:.3} s before its end"
            ))));
        }
        let report = self.sim.report();
        out.push(SimOutput::Log(LogEvent::info(format!(
            "run summary: reached_goal {}, collisions {}, path {:.2} m",
            report.reached_goal, report.collisions, report.path_length_m
        ))));
        out.push(SimOutput::Report(Box::new(report)));
    }
}

/// `/odom` and its `/tf` odom → base_link.
fn odometry(o: &OdometrySample, out: &mut Vec<SimOutput>) {
    let stamp = Time::from_seconds(o.stamp);
    let odom = convert::odometry::odometry(stamp, &o.pose, &o.twist);
    let tf = convert::tf::tf_message(stamp, [("odom", "base_link", &o.pose)]);
    out.push(SimOutput::Odom(Box::new(odom)));
    out.push(SimOutput::Tf(tf));
}

/// `/sim/pedestrians`: the ground truth in map.
fn pedestrians(stamp: f64, obstacles: &[Obstacle], out: &mut Vec<SimOutput>) {
    let msg = convert::obstacles::obstacle_array(Time::from_seconds(stamp), "map", obstacles);
    out.push(SimOutput::Pedestrians(msg));
}

fn scan_topic(frame_id: &str) -> &'static str {
    if frame_id == FRAME_FRONT {
        SCAN_FRONT
    } else {
        SCAN_REAR
    }
}

fn reason_text(reason: EndReason) -> &'static str {
    match reason {
        EndReason::GoalReached => "goal reached",
        EndReason::DurationElapsed => "duration elapsed",
        EndReason::Stopped => "stopped",
    }
}
