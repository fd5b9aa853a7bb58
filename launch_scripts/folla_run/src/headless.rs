//! The headless run: the four node cores — [`SimNode`], [`PerceptionNode`], [`PlannerNode`],
//! [`ControllerNode`] — in one process, in lockstep, exchanging the messages they exchange over
//! DDS. The cores are the nodes' whole behaviour (their binaries only wire topics to them), so
//! what is evaluated here is what runs over DDS; `launch_scripts/replay` proves it for a
//! recorded DDS run.
//!
//! The lockstep: simulated time advances one odometry period at a time (what the simulator's
//! binary does at `--rate 1`); each message the simulator publishes is delivered at once, at
//! that time, to every core subscribed to its topic, and so on through the cores' outputs
//! (first in, first out) until nothing is left: perception's `/obstacles` to planner and
//! controller, the planner's `/plan` to the controller, a `/replan` call answered by the
//! planner, `/cmd_vel` to the simulator. Then the timers that are due fire: the planner's cycle
//! tick every `cycle_period` and the controller's step when [`ControllerNode::tick_due`]. The
//! goal is given at [`GOAL_TIME`], as the DDS runner does. Deterministic for a seed: nothing
//! reads a clock except the CPU-time figures.
//!
//! What differs from a DDS run is only the transport: no message is lost or late, and a
//! `/replan` answer arrives in the same instant.
//!
//! The variants of `evaluate` are parameters the nodes honour too:
//! `global_planner.planner: straight_line` and `mpc_controller.pedestrian_constraints: false`.

use crate::log::{Limits, RunLog};
use crate::node_params::RunParams;
use anyhow::Context as _;
use folla_controller::{CmdVel, ControllerInput, ControllerNode, ControllerOutput};
use folla_msgs::Time;
use folla_perception::{PerceptionInput, PerceptionNode, PerceptionOutput};
use folla_planner::{PlannerInput, PlannerKind, PlannerNode, PlannerOutput};
use folla_ros::core::{Level, LogEvent};
use folla_sim::{scenario::Scenario, SimInput, SimNode, SimOutput};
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
    /// The runner's own work: routing messages, the log, the final report.
    pub runner: f64,
}

impl PhaseTimes {
    /// The phases' sum: the run's whole CPU time.
    pub fn total(&self) -> f64 {
        self.setup + self.sim + self.perception + self.planner + self.controller + self.runner
    }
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
    let started = thread_cpu_s();
    let params = variant.apply(params);
    let mut cores = Cores::new(scenario, &params, variant)?;
    cores.times.setup = thread_cpu_s() - started;
    let step = nanos(1.0 / params.sim.odom_rate_hz);
    let cycle = nanos(params.planner.cycle_period);
    let goal_at = nanos(GOAL_TIME);
    let (mut next_cycle, mut goal_given) = (0, false);
    let mut queue = VecDeque::new();
    for out in cores.sim.start() {
        cores.route_sim(out, &mut queue);
    }
    let mut k: i64 = 0;
    while !cores.ended {
        let now = Time::from_nanos(k * step);
        if k > 0 {
            queue.push_back(Msg::Sim(SimInput::Advance(now)));
        }
        cores.deliver(now, &mut queue);
        if cores.ended {
            break;
        }
        if !goal_given && now.as_nanos() >= goal_at {
            queue.push_back(Msg::Planner(PlannerInput::Goal(goal_pose(scenario))));
            goal_given = true;
        }
        if now.as_nanos() >= next_cycle {
            queue.push_back(Msg::Planner(PlannerInput::Tick));
            next_cycle += cycle;
        }
        if cores.controller.tick_due(now) {
            queue.push_back(Msg::Controller(ControllerInput::Tick));
        }
        cores.deliver(now, &mut queue);
        k += 1;
    }
    let c = thread_cpu_s();
    cores.log.finish(cores.sim.simulation());
    cores.times.runner += thread_cpu_s() - c;
    let times = cores.times;
    let cores_total = times.sim + times.perception + times.planner + times.controller;
    let times = PhaseTimes {
        runner: (thread_cpu_s() - started - times.setup - cores_total).max(0.0),
        ..times
    };
    tracing::info!(
        "headless CPU s: total {:.3}, setup {:.3}, sim {:.3}, perception {:.3}, planner {:.3}, \
         controller {:.3}, runner {:.3}",
        times.total(),
        times.setup,
        times.sim,
        times.perception,
        times.planner,
        times.controller,
        times.runner
    );
    Ok((cores.log, times))
}

/// The nanoseconds of `s` seconds.
fn nanos(s: f64) -> i64 {
    (s * 1e9).round() as i64
}

/// The scenario's goal as `/goal_pose` (what the DDS runner publishes).
fn goal_pose(scenario: &Scenario) -> folla_msgs::geometry_msgs::PoseStamped {
    folla_ros::convert::goal::goal_pose(Time::from_seconds(GOAL_TIME), "map", scenario.goal, None)
}

/// An input on its way to one core.
enum Msg {
    Sim(SimInput),
    Perception(PerceptionInput),
    Planner(PlannerInput),
    Controller(ControllerInput),
}

/// The four cores, the run log and the CPU-time figures.
struct Cores {
    sim: SimNode,
    perception: PerceptionNode,
    planner: PlannerNode,
    controller: ControllerNode,
    /// Whether perception subscribes `/cloud`.
    cloud: bool,
    frame: String,
    log: RunLog,
    times: PhaseTimes,
    ended: bool,
}

impl Cores {
    fn new(scenario: &Scenario, params: &RunParams, variant: Variant) -> anyhow::Result<Self> {
        let cloud = params.perception.cloud_topics.iter().any(|t| t == "/cloud");
        let sim =
            SimNode::with_seed(scenario, params.sim.clone(), scenario.seed).context("simulator")?;
        Ok(Self {
            sim: if cloud { sim } else { sim.without_cloud() },
            perception: PerceptionNode::new(params.perception.clone()).context("perception")?,
            planner: PlannerNode::new(params.planner.clone()),
            controller: ControllerNode::new(params.controller.clone()).context("controller")?,
            cloud,
            frame: params.controller.global_frame.clone(),
            log: RunLog::new(scenario, variant, Limits::of(params)),
            times: PhaseTimes::default(),
            ended: false,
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
                Msg::Perception(i) => {
                    let out = self.perception.handle(Some(now), i);
                    self.times.perception += thread_cpu_s() - c;
                    out.into_iter()
                        .for_each(|o| route_perception(now, o, queue));
                }
                Msg::Planner(i) => {
                    let out = self.planner.handle(Some(now), i);
                    self.times.planner += thread_cpu_s() - c;
                    out.into_iter()
                        .for_each(|o| self.route_planner(now, o, queue));
                }
                Msg::Controller(i) => {
                    let out = self.controller.handle(Some(now), i);
                    self.times.controller += thread_cpu_s() - c;
                    out.into_iter()
                        .for_each(|o| self.route_controller(now, o, queue));
                }
            }
        }
    }

    /// The simulator's topics to their subscribers.
    fn route_sim(&mut self, out: SimOutput, q: &mut VecDeque<Msg>) {
        use ControllerInput as C;
        use PerceptionInput as P;
        use PlannerInput as G;
        match out {
            SimOutput::Odom(m) => {
                q.push_back(Msg::Planner(G::Odom(m.clone())));
                q.push_back(Msg::Controller(C::Odom(m)));
            }
            SimOutput::Tf(m) => {
                q.push_back(Msg::Perception(P::Tf(m.clone())));
                q.push_back(Msg::Planner(G::Tf(m.clone())));
                q.push_back(Msg::Controller(C::Tf(m)));
            }
            SimOutput::TfStatic(m) => {
                q.push_back(Msg::Perception(P::TfStatic(m.clone())));
                q.push_back(Msg::Planner(G::TfStatic(m.clone())));
                q.push_back(Msg::Controller(C::TfStatic(m)));
            }
            SimOutput::Map(m) => {
                q.push_back(Msg::Perception(P::Map(m.clone())));
                q.push_back(Msg::Planner(G::Map(m.clone())));
                q.push_back(Msg::Controller(C::Map(m)));
            }
            SimOutput::Scan { topic, msg } => q.push_back(Msg::Perception(P::Scan {
                topic: topic.to_string(),
                msg,
            })),
            SimOutput::Cloud(msg) if self.cloud => q.push_back(Msg::Perception(P::Cloud {
                topic: "/cloud".to_string(),
                msg,
            })),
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

    /// The controller's outputs: `/cmd_vel` to the simulator, a `/replan` call to the planner,
    /// its diagnostics to the log.
    fn route_controller(&mut self, now: Time, out: ControllerOutput, q: &mut VecDeque<Msg>) {
        match out {
            ControllerOutput::Cmd(CmdVel::Plain(m)) => q.push_back(Msg::Sim(SimInput::CmdVel(m))),
            ControllerOutput::Cmd(CmdVel::Stamped(m)) => {
                q.push_back(Msg::Sim(SimInput::CmdVelStamped(m)))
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
