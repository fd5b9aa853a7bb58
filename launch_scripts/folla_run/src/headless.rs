//! The headless run: the node cores — [`SimNode`], [`PerceptionNode`], [`PlannerNode`],
//! [`ControllerNode`] and, unless turned off, [`MonitorNode`] — in one process, in lockstep, exchanging the messages they exchange over
//! DDS. The cores are the nodes' whole behaviour (their binaries only wire topics to them), so
//! what is evaluated here is what runs over DDS; `launch_scripts/replay` proves it for a
//! recorded DDS run.
//!
//! The lockstep: simulated time advances one odometry period at a time (what the simulator's
//! binary does at `--rate 1`); each message the simulator publishes is delivered at once, at
//! that time, to every core subscribed to its topic, and so on through the cores' outputs
//! (first in, first out) until nothing is left: perception's `/obstacles` to planner and
//! controller, the planner's `/plan` to the controller, a `/replan` call answered by the
//! planner, `/cmd_vel_nav` to the collision monitor (and its `/cmd_vel` to the simulator;
//! without the monitor the controller's command goes to the simulator). Then the timers that are due fire: the planner's cycle
//! tick every `cycle_period`, the controller's step when [`ControllerNode::tick_due`] and the
//! monitor's stale-scan check at every step. The
//! goal is given at [`GOAL_TIME`], as the DDS runner does. Deterministic for a seed: nothing
//! reads a clock except the CPU-time figures.
//!
//! What differs from a DDS run is only the transport: no message is lost or late, and a
//! `/replan` answer arrives in the same instant.
//!
//! The variants of `evaluate` are parameters the nodes honour too:
//! `global_planner.planner: straight_line` and `mpc_controller.pedestrian_constraints: false`.
//!
//! [`Faults`] are the headless counterpart of the DDS runner's `--fault` for the safety tests:
//! perception dead from a time on (no more `/obstacles`; the controller keeps the last ones),
//! and a faulty controller whose every command is one constant twist.

use crate::log::{Limits, RunLog};
use crate::node_params::RunParams;
use crate::nonfinite::NonFinite;
use anyhow::Context as _;
use folla_controller::{CmdVel, ControllerInput, ControllerNode, ControllerOutput};
use folla_msgs::Time;
use folla_perception::{PerceptionInput, PerceptionNode, PerceptionOutput};
use folla_planner::{PlannerInput, PlannerKind, PlannerNode, PlannerOutput};
use folla_ros::core::{Level, LogEvent};
use folla_safety::{Command, MonitorInput, MonitorNode, MonitorOutput};
use folla_sim::{scenario::Scenario, SimInput, SimNode, SimOutput};
use folla_types::Twist2;
use std::collections::VecDeque;

/// CPU time consumed by the calling thread so far, s (0 if the clock is unavailable). Robust
/// to other processes sharing the machine, unlike wall time.
fn thread_cpu_s() -> f64 {
    cpu_time::ThreadTime::try_now().map_or(0.0, |t| t.as_duration().as_secs_f64())
}

/// Which layers run: the full system, or one of the two baselines of `evaluate`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Variant {
    /// RRTx plan + MPC with pedestrian constraints (the thesis).
    Full,
    /// No RRTx: the MPC tracks a straight line to the goal under the same time law.
    MpcStraightLine,
    /// RRTx plan, MPC without pedestrian constraints (it sees no obstacles).
    RrtxNoPedestrianConstraints,
}

impl Variant {
    pub fn name(self) -> &'static str {
        match self {
            Variant::Full => "full",
            Variant::MpcStraightLine => "mpc_straight_line",
            Variant::RrtxNoPedestrianConstraints => "rrtx_no_pedestrian_constraints",
        }
    }

    /// The nodes' parameters of this variant: the baselines are node parameters.
    pub fn apply(self, params: &RunParams) -> RunParams {
        let mut p = params.clone();
        match self {
            Variant::Full => {}
            Variant::MpcStraightLine => p.planner.planner = PlannerKind::StraightLine,
            Variant::RrtxNoPedestrianConstraints => p.controller.pedestrian_constraints = false,
        }
        p
    }
}

/// Sim time at which the runner gives the goal, s, in both modes: perception has confirmed
/// the pedestrians by then (birth after M of N scans at 15 Hz), as it has over DDS when a
/// person publishes `/goal_pose` to running nodes.
pub const GOAL_TIME: f64 = 1.0;

/// CPU time (of the thread running it) spent in each core of a headless run, s (measured,
/// never used for a decision; logged at `info` when the run ends and returned by
/// [`run_timed`], to see where a run's time goes).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PhaseTimes {
    /// Building the cores before the first step.
    pub setup: f64,
    /// The simulator: physics, pedestrians, lidar ray casting, ground-truth record, messages.
    pub sim: f64,
    /// Perception: scans through tf, filtering, clustering, tracking.
    pub perception: f64,
    /// The planner: obstacle updates, growth, plans.
    pub planner: f64,
    /// Controller steps.
    pub controller: f64,
    /// The collision monitor.
    pub monitor: f64,
    /// The runner's own work: routing messages, the log, the final report.
    pub runner: f64,
}

impl PhaseTimes {
    /// The phases' sum: the run's whole CPU time.
    pub fn total(&self) -> f64 {
        self.setup
            + self.sim
            + self.perception
            + self.planner
            + self.controller
            + self.monitor
            + self.runner
    }
}

/// Faults injected into a headless run (none by default).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Faults {
    /// From this sim time on perception receives nothing (its process died): no more
    /// `/obstacles`.
    pub perception_dies_at: Option<f64>,
    /// A faulty controller: every command it sends is replaced by this one.
    pub constant_command: Option<Twist2>,
}

/// Runs one scenario to its end (goal reached or duration elapsed) and returns its log.
pub fn run(scenario: &Scenario, params: &RunParams, variant: Variant) -> anyhow::Result<RunLog> {
    run_timed(scenario, params, variant).map(|(log, _)| log)
}

/// [`run`], also returning where the CPU time went.
pub fn run_timed(
    scenario: &Scenario,
    params: &RunParams,
    variant: Variant,
) -> anyhow::Result<(RunLog, PhaseTimes)> {
    run_with_faults(scenario, params, variant, Faults::default())
}

/// [`run_timed`] with faults injected.
pub fn run_with_faults(
    scenario: &Scenario,
    params: &RunParams,
    variant: Variant,
    faults: Faults,
) -> anyhow::Result<(RunLog, PhaseTimes)> {
    let started = thread_cpu_s();
    let params = variant.apply(params);
    let mut lockstep = Lockstep::new(scenario, &params, variant)?;
    lockstep.cores.faults = faults;
    lockstep.cores.times.setup = thread_cpu_s() - started;
    let goal_at = nanos(GOAL_TIME);
    let mut goal_given = false;
    while !lockstep.cores.ended {
        lockstep.step(|now, _| {
            if goal_given || now.as_nanos() < goal_at {
                return None;
            }
            goal_given = true;
            Some(Msg::Planner(PlannerInput::Goal(goal_pose(scenario))))
        });
    }
    let mut cores = lockstep.cores;
    let c = thread_cpu_s();
    cores.log.finish(cores.sim.simulation());
    cores.log.collision_monitor = cores.monitor.as_ref().map(MonitorNode::counts);
    cores.times.runner += thread_cpu_s() - c;
    let times = cores.times;
    let cores_total =
        times.sim + times.perception + times.planner + times.controller + times.monitor;
    let times = PhaseTimes {
        runner: (thread_cpu_s() - started - times.setup - cores_total).max(0.0),
        ..times
    };
    tracing::info!(
        "headless CPU s: total {:.3}, setup {:.3}, sim {:.3}, perception {:.3}, planner {:.3}, \
         controller {:.3}, monitor {:.3}, runner {:.3}",
        times.total(),
        times.setup,
        times.sim,
        times.perception,
        times.planner,
        times.controller,
        times.monitor,
        times.runner
    );
    Ok((cores.log, times))
}

/// The lockstep of the cores: simulated time advances one odometry period a step.
pub(crate) struct Lockstep {
    pub(crate) cores: Cores,
    queue: VecDeque<Msg>,
    /// The odometry period and the planner's cycle, ns.
    period: i64,
    cycle: i64,
    next_cycle: i64,
    k: i64,
}

impl Lockstep {
    pub(crate) fn new(
        scenario: &Scenario,
        params: &RunParams,
        variant: Variant,
    ) -> anyhow::Result<Self> {
        let mut cores = Cores::new(scenario, params, variant)?;
        let mut queue = VecDeque::new();
        for out in cores.sim.start() {
            cores.route_sim(out, &mut queue);
        }
        Ok(Self {
            cores,
            queue,
            period: nanos(1.0 / params.sim.odom_rate_hz),
            cycle: nanos(params.planner.cycle_period),
            next_cycle: 0,
            k: 0,
        })
    }

    /// One step at the next instant: the simulator advances and what it publishes goes
    /// through the cores; then `input` (the runner's own, e.g. a goal; it sees the cores as
    /// they are then), the planner's cycle tick and the controller's step when due.
    /// Returns that instant.
    pub(crate) fn step(&mut self, input: impl FnOnce(Time, &Cores) -> Option<Msg>) -> Time {
        let now = Time::from_nanos(self.k * self.period);
        if self.k > 0 {
            self.queue.push_back(Msg::Sim(SimInput::Advance(now)));
        }
        self.cores.deliver(now, &mut self.queue);
        if self.cores.ended {
            return now;
        }
        if let Some(msg) = input(now, &self.cores) {
            self.queue.push_back(msg);
        }
        if now.as_nanos() >= self.next_cycle {
            self.queue.push_back(Msg::Planner(PlannerInput::Tick));
            self.next_cycle += self.cycle;
        }
        if self.cores.controller.tick_due(now) {
            self.queue.push_back(Msg::Controller(ControllerInput::Tick));
        }
        if self.cores.monitor.as_ref().is_some_and(|m| m.tick_due(now)) {
            self.queue.push_back(Msg::Monitor(MonitorInput::Tick));
        }
        self.cores.deliver(now, &mut self.queue);
        self.k += 1;
        now
    }
}

/// The nanoseconds of `s` seconds.
pub(crate) fn nanos(s: f64) -> i64 {
    (s * 1e9).round() as i64
}

/// The scenario's goal as `/goal_pose` (what the DDS runner publishes).
pub(crate) fn goal_pose(scenario: &Scenario) -> folla_msgs::geometry_msgs::PoseStamped {
    folla_ros::convert::goal::goal_pose(Time::from_seconds(GOAL_TIME), "map", scenario.goal, None)
}

/// An input on its way to one core.
pub(crate) enum Msg {
    Sim(SimInput),
    Perception(PerceptionInput),
    Planner(PlannerInput),
    Controller(ControllerInput),
    Monitor(MonitorInput),
}

/// The cores, the run log and the CPU-time figures.
pub(crate) struct Cores {
    pub(crate) sim: SimNode,
    pub(crate) perception: PerceptionNode,
    pub(crate) planner: PlannerNode,
    pub(crate) controller: ControllerNode,
    pub(crate) monitor: Option<MonitorNode>,
    /// Whether perception subscribes `/cloud`.
    cloud: bool,
    /// Whether the monitor subscribes `/cloud`.
    monitor_cloud: bool,
    faults: Faults,
    frame: String,
    pub(crate) log: RunLog,
    pub(crate) times: PhaseTimes,
    pub(crate) ended: bool,
    /// Outputs that carried a NaN or an infinity (none should: a soak asserts it).
    pub(crate) nonfinite: NonFinite,
}

impl Cores {
    fn new(scenario: &Scenario, params: &RunParams, variant: Variant) -> anyhow::Result<Self> {
        let cloud = params.perception.cloud_topics.iter().any(|t| t == "/cloud");
        let monitor_cloud = params
            .collision_monitor
            .as_ref()
            .is_some_and(|m| m.cloud_topics.iter().any(|t| t == "/cloud"));
        let sim =
            SimNode::with_seed(scenario, params.sim.clone(), scenario.seed).context("simulator")?;
        let monitor = match &params.collision_monitor {
            Some(p) => Some(MonitorNode::new(p.clone()).context("collision monitor")?),
            None => None,
        };
        Ok(Self {
            sim: if cloud || monitor_cloud {
                sim
            } else {
                sim.without_cloud()
            },
            perception: PerceptionNode::new(params.perception.clone()).context("perception")?,
            planner: PlannerNode::new(params.planner.clone()),
            controller: ControllerNode::new(params.controller.clone()).context("controller")?,
            monitor,
            cloud,
            monitor_cloud,
            faults: Faults::default(),
            frame: params.controller.global_frame.clone(),
            log: RunLog::new(scenario, variant, Limits::of(params)),
            times: PhaseTimes::default(),
            ended: false,
            nonfinite: NonFinite::default(),
        })
    }

    /// Hands every queued input to its core at `now`, and the cores' outputs on, until the
    /// queue is empty.
    fn deliver(&mut self, now: Time, queue: &mut VecDeque<Msg>) {
        while let Some(msg) = queue.pop_front() {
            let c = thread_cpu_s();
            match msg {
                Msg::Sim(i) => {
                    let out = self.sim.handle(i);
                    self.times.sim += thread_cpu_s() - c;
                    out.into_iter().for_each(|o| self.route_sim(o, queue));
                }
                Msg::Perception(_) if self.perception_dead(now) => {}
                Msg::Perception(i) => {
                    let out = self.perception.handle(Some(now), i);
                    self.times.perception += thread_cpu_s() - c;
                    let t = now.as_seconds();
                    out.iter().for_each(|o| self.nonfinite.perception(t, o));
                    out.into_iter()
                        .for_each(|o| route_perception(now, o, queue));
                }
                Msg::Planner(i) => {
                    let out = self.planner.handle(Some(now), i);
                    self.times.planner += thread_cpu_s() - c;
                    let t = now.as_seconds();
                    out.iter().for_each(|o| self.nonfinite.planner(t, o));
                    out.into_iter()
                        .for_each(|o| self.route_planner(now, o, queue));
                }
                Msg::Controller(i) => {
                    let out = self.controller.handle(Some(now), i);
                    self.times.controller += thread_cpu_s() - c;
                    let t = now.as_seconds();
                    out.iter().for_each(|o| self.nonfinite.controller(t, o));
                    out.into_iter()
                        .for_each(|o| self.route_controller(now, o, queue));
                }
                Msg::Monitor(i) => {
                    let Some(monitor) = self.monitor.as_mut() else {
                        continue;
                    };
                    let out = monitor.handle(Some(now), i);
                    self.times.monitor += thread_cpu_s() - c;
                    out.into_iter().for_each(|o| route_monitor(now, o, queue));
                }
            }
        }
    }

    fn perception_dead(&self, now: Time) -> bool {
        self.faults
            .perception_dies_at
            .is_some_and(|t| now.as_seconds() >= t)
    }

    /// A message of the simulator to the monitor, when there is one.
    fn to_monitor(&self, q: &mut VecDeque<Msg>, input: MonitorInput) {
        if self.monitor.is_some() {
            q.push_back(Msg::Monitor(input));
        }
    }

    /// The simulator's topics to their subscribers.
    fn route_sim(&mut self, out: SimOutput, q: &mut VecDeque<Msg>) {
        use ControllerInput as C;
        use PerceptionInput as P;
        use PlannerInput as G;
        match out {
            SimOutput::Odom(m) => {
                self.to_monitor(q, MonitorInput::Odom(m.clone()));
                q.push_back(Msg::Planner(G::Odom(m.clone())));
                q.push_back(Msg::Controller(C::Odom(m)));
            }
            SimOutput::Tf(m) => {
                q.push_back(Msg::Perception(P::Tf(m.clone())));
                q.push_back(Msg::Planner(G::Tf(m.clone())));
                q.push_back(Msg::Controller(C::Tf(m)));
            }
            SimOutput::TfStatic(m) => {
                self.to_monitor(q, MonitorInput::TfStatic(m.clone()));
                q.push_back(Msg::Perception(P::TfStatic(m.clone())));
                q.push_back(Msg::Planner(G::TfStatic(m.clone())));
                q.push_back(Msg::Controller(C::TfStatic(m)));
            }
            SimOutput::Map(m) => {
                q.push_back(Msg::Perception(P::Map(m.clone())));
                q.push_back(Msg::Planner(G::Map(m.clone())));
                q.push_back(Msg::Controller(C::Map(m)));
            }
            SimOutput::Scan { topic, msg } => {
                let topic = topic.to_string();
                self.to_monitor(
                    q,
                    MonitorInput::Scan {
                        topic: topic.clone(),
                        msg: msg.clone(),
                    },
                );
                q.push_back(Msg::Perception(P::Scan { topic, msg }));
            }
            SimOutput::Cloud(msg) if self.cloud || self.monitor_cloud => {
                let topic = "/cloud".to_string();
                if self.monitor_cloud {
                    self.to_monitor(
                        q,
                        MonitorInput::Cloud {
                            topic: topic.clone(),
                            msg: msg.clone(),
                        },
                    );
                }
                if self.cloud {
                    q.push_back(Msg::Perception(P::Cloud { topic, msg }));
                }
            }
            SimOutput::Ended { .. } => self.ended = true,
            SimOutput::Log(e) => node_log("wheelchair_sim", None, &e),
            // The clock is `now`; ground truth and the report are read from the simulation.
            SimOutput::Cloud(_)
            | SimOutput::Clock(_)
            | SimOutput::Pedestrians(_)
            | SimOutput::Report(_) => {}
        }
    }

    /// The planner's outputs: `/plan` to the controller and the log, its diagnostics to the
    /// log, a `/replan` answer to the controller.
    fn route_planner(&mut self, now: Time, out: PlannerOutput, q: &mut VecDeque<Msg>) {
        match out {
            PlannerOutput::Plan(path) => {
                if let Err(e) = self.log.on_plan(now.as_seconds(), &path, &self.frame) {
                    tracing::warn!("/plan not logged: {e}");
                }
                q.push_back(Msg::Controller(ControllerInput::Plan(path)));
            }
            PlannerOutput::ReplanResponse { call_id, response } => {
                q.push_back(Msg::Controller(ControllerInput::ReplanReply {
                    call_id,
                    reply: Ok(response),
                }));
            }
            PlannerOutput::Diagnostics(d) => self.log.on_planner_diagnostics(&d),
            PlannerOutput::Log(e) => node_log("global_planner", Some(now), &e),
            // No action client headless: the runner gives goals as /goal_pose.
            PlannerOutput::Markers(_)
            | PlannerOutput::NavigateGoalResponse { .. }
            | PlannerOutput::NavigateCancelResponse { .. }
            | PlannerOutput::NavigateResultResponse { .. }
            | PlannerOutput::NavigateFeedback(_)
            | PlannerOutput::NavigateStatus(_) => {}
        }
    }

    /// The controller's outputs: `/cmd_vel_nav` to the monitor (to the simulator without
    /// one), a `/replan` call to the planner, its diagnostics to the log.
    fn route_controller(&mut self, now: Time, out: ControllerOutput, q: &mut VecDeque<Msg>) {
        match out {
            ControllerOutput::Cmd(cmd) => {
                let cmd = match (cmd, self.faults.constant_command) {
                    (CmdVel::Plain(_), Some(c)) => {
                        CmdVel::Plain(folla_ros::convert::twist::twist(&c))
                    }
                    (CmdVel::Stamped(m), Some(c)) => CmdVel::Stamped(
                        folla_ros::convert::twist::twist_stamped(m.header.stamp, &c),
                    ),
                    (cmd, None) => cmd,
                };
                let cmd = match cmd {
                    CmdVel::Plain(m) => Command::Plain(m),
                    CmdVel::Stamped(m) => Command::Stamped(m),
                };
                if self.monitor.is_some() {
                    q.push_back(Msg::Monitor(MonitorInput::Cmd(cmd)));
                } else {
                    q.push_back(Msg::Sim(to_sim(cmd)));
                }
            }
            ControllerOutput::ReplanCall { call_id, request } => {
                q.push_back(Msg::Planner(PlannerInput::Replan { call_id, request }))
            }
            ControllerOutput::Diagnostics(d) => self.log.on_controller_diagnostics(&d),
            ControllerOutput::Log(e) => node_log("mpc_controller", Some(now), &e),
            ControllerOutput::Markers(_) => {}
        }
    }
}

/// The `tracing` target of the node cores' own log lines in headless runs (`evaluate`
/// silences it by default; `RUST_LOG` overrides).
pub const NODE_LOG_TARGET: &str = "folla_run::node";

/// A core's log line at its own level (what the node would put on `/rosout`), with the node's
/// name and the sim time.
fn node_log(node: &str, now: Option<Time>, e: &LogEvent) {
    let t = now.map_or(String::new(), |t| format!(" [t {:.2} s]", t.as_seconds()));
    match e.level {
        Level::Debug => tracing::debug!(target: NODE_LOG_TARGET, "{node}{t}: {}", e.message),
        Level::Info => tracing::info!(target: NODE_LOG_TARGET, "{node}{t}: {}", e.message),
        Level::Warn => tracing::warn!(target: NODE_LOG_TARGET, "{node}{t}: {}", e.message),
        Level::Error => tracing::error!(target: NODE_LOG_TARGET, "{node}{t}: {}", e.message),
    }
}

/// A command on `/cmd_vel` as the simulator's input.
fn to_sim(cmd: Command) -> SimInput {
    match cmd {
        Command::Plain(m) => SimInput::CmdVel(m),
        Command::Stamped(m) => SimInput::CmdVelStamped(m),
    }
}

/// The monitor's `/cmd_vel` to the simulator.
fn route_monitor(now: Time, out: MonitorOutput, q: &mut VecDeque<Msg>) {
    match out {
        MonitorOutput::Cmd(cmd) => q.push_back(Msg::Sim(to_sim(cmd))),
        MonitorOutput::Log(e) => node_log("collision_monitor", Some(now), &e),
        MonitorOutput::State(_) | MonitorOutput::Markers(_) => {}
    }
}

/// Perception's `/obstacles` to planner and controller.
fn route_perception(now: Time, out: PerceptionOutput, q: &mut VecDeque<Msg>) {
    match out {
        PerceptionOutput::Obstacles(m) => {
            q.push_back(Msg::Planner(PlannerInput::Obstacles(m.clone())));
            q.push_back(Msg::Controller(ControllerInput::Obstacles(m)));
        }
        PerceptionOutput::Log(e) => node_log("perception", Some(now), &e),
        PerceptionOutput::Markers(_) => {}
    }
}
