//! The headless run: the simulator and the three navigation cores stepped in lockstep in one
//! process, with the same inputs the nodes get over DDS (scans moved into `map` through a tf
//! buffer at their stamps, the rendered `/map`, `/obstacles` at the scan rate, one controller
//! step every τ, `/replan` answered by the planner). Deterministic for a seed: no clock
//! reaches any decision; wall time is only measured for the timing percentiles, and the
//! thread's CPU time for the per-phase totals logged at `info` ([`PhaseTimes`], returned by
//! [`run_timed`]).
//!
//! One thing differs from the nodes, for speed (≥ 50× real time): the planner's graph repair
//! for moving pedestrians waits for the next plan or growth (`Planner::defer_obstacles`).

use crate::log::{Limits, PlanEvent, RunLog, StepRecord};
use crate::node_params::RunParams;
use anyhow::{anyhow, Context as _};
use folla_controller::{Controller, StepOutput};
use folla_perception::{scan_to_sweep, Perception, RawScan, Sweep};
use folla_planner::{tvp, ObstacleUpdateReport, PlanOutcome, Planner};
use folla_ros::tf::{LookupTime, TfBuffer, Transform3};
use folla_sim::{scenario::Scenario, SimEvent, Simulation};
use folla_types::{Obstacle, Pose2, Trajectory, Vec2};
use nalgebra::Vector3;
use std::time::Instant;

/// CPU time consumed by the calling thread so far, s (0 if the clock is unavailable). Robust
/// to other processes sharing the machine, unlike wall time.
pub fn thread_cpu_s() -> f64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: clock_gettime only writes into the timespec we own.
    let rc = unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
    if rc != 0 {
        return 0.0;
    }
    ts.tv_sec as f64 + ts.tv_nsec as f64 * 1e-9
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
}

/// Sim time at which the runner gives the goal, s, in both modes: perception has confirmed
/// the pedestrians by then (birth after M of N scans at 15 Hz), as it has over DDS when a
/// person publishes `/goal_pose` to running nodes.
pub const GOAL_TIME: f64 = 1.0;

/// The nanosecond stamp of a sim time.
fn nanos(t: f64) -> i64 {
    (t * 1e9).round() as i64
}

fn transform(p: &Pose2) -> Transform3 {
    Transform3::new(Vector3::new(p.x, p.y, 0.0), Vector3::new(0.0, 0.0, p.yaw))
}

/// CPU time (of the thread running it) spent in each part of a headless run, s (measured,
/// never used for a decision; logged at `info` when the run ends and returned by
/// [`run_timed`], to see where a run's time goes).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PhaseTimes {
    /// Building the cores before the first step: simulator and its `/map`, the planner's
    /// inflated grid, perception's and the controller's maps.
    pub setup: f64,
    /// The simulator: physics, pedestrians, lidar ray casting, ground-truth record.
    pub sim: f64,
    /// Scans to sweeps through tf.
    pub sweeps: f64,
    /// Perception updates.
    pub perception: f64,
    /// Planner obstacle updates.
    pub planner_obstacles: f64,
    /// Planner background growth.
    pub planner_grow: f64,
    /// Plans (first plan and replans).
    pub planner_plan: f64,
    /// Controller steps.
    pub controller: f64,
    /// The runner's own work between the phases (tf buffer, logs, the final report).
    pub runner: f64,
}

impl PhaseTimes {
    /// The phases' sum: the run's whole CPU time.
    pub fn total(&self) -> f64 {
        self.setup
            + self.runner
            + self.sim
            + self.sweeps
            + self.perception
            + self.planner_obstacles
            + self.planner_grow
            + self.planner_plan
            + self.controller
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
    let started_cpu = thread_cpu_s();
    let mut sim =
        Simulation::with_seed(scenario, params.sim.clone(), scenario.seed).context("simulator")?;
    let map = sim.map().clone();
    let mut perception = Perception::new(params.perception.clone()).context("perception")?;
    perception.set_map(&map);
    let mut planner = Planner::from_grid(params.planner.clone(), &map).context("planner")?;
    let mut controller = Controller::new(params.controller.clone()).context("controller")?;
    controller.set_map(&map);

    let tau = params.controller.tau;
    let mut tf = TfBuffer::new(10.0, 0.05);
    for st in sim.static_transforms() {
        tf.insert(st.parent, &st.child, 0, transform(&st.pose), true)
            .map_err(|e| anyhow!("static transform: {e}"))?;
    }

    let c = &params.controller;
    let limits = Limits {
        epsilon_max: c.epsilon_max,
        v_max: c.v_max,
        wheel_speed_max: c.v_max / c.wheel_radius,
        robot_radius: c.wheelchair_radius,
    };
    let mut log = RunLog::new(scenario, variant, limits);
    let goal = scenario.goal;
    let mut goal_given = false;

    let mut odom: Option<folla_sim::OdometrySample> = None;
    let mut obstacles: Vec<Obstacle> = Vec::new();
    let mut k: u64 = 0;
    let mut times = PhaseTimes {
        setup: thread_cpu_s() - started_cpu,
        ..PhaseTimes::default()
    };
    loop {
        let t = k as f64 * tau;
        let mut ended = false;
        let mut sweeps: Vec<(f64, Sweep)> = Vec::new();
        let clock = thread_cpu_s();
        let outputs = sim.advance_to(t);
        let clock = lap(clock, &mut times.sim);
        for out in outputs {
            match out {
                SimEvent::Odometry(o) => {
                    tf.insert(
                        "odom",
                        "base_link",
                        nanos(o.stamp),
                        transform(&o.pose),
                        false,
                    )
                    .map_err(|e| anyhow!("odometry transform: {e}"))?;
                    odom = Some(o);
                }
                SimEvent::Scan(scan) => {
                    if let Some(sweep) = sweep_of(&tf, &scan, &params.perception.global_frame) {
                        sweeps.push((scan.stamp, sweep));
                    }
                }
                SimEvent::Pedestrians { .. } => {}
                SimEvent::Ended { .. } => ended = true,
            }
        }
        lap(clock, &mut times.sweeps);
        // The two lidars scan in sync: scans sharing a stamp make one perception cycle (the
        // sweeps are moved into it, not copied).
        let mut sweeps = sweeps.into_iter().peekable();
        while let Some((stamp, first)) = sweeps.next() {
            let mut cycle = vec![first];
            while let Some((_, s)) = sweeps.next_if(|(t, _)| *t == stamp) {
                cycle.push(s);
            }
            let clock = thread_cpu_s();
            obstacles = perception
                .update(stamp, &cycle)
                .context("perception update")?;
            let clock = lap(clock, &mut times.perception);
            // Deviation from the thesis (and from the node, which repairs the graph at each
            // `/obstacles`): the repair waits for the next plan or growth (see
            // `Planner::defer_obstacles`); the plans see the same pedestrians.
            planner
                .defer_obstacles(&obstacles)
                .context("planner obstacles")?;
            let clock = lap(clock, &mut times.planner_obstacles);
            planner.grow_cycle();
            lap(clock, &mut times.planner_grow);
        }
        if ended {
            break;
        }
        let Some(o) = odom else {
            k += 1;
            continue;
        };
        if !goal_given && t >= GOAL_TIME {
            planner
                .set_goal(goal)
                .context("goal refused by the planner")?;
            let clock = thread_cpu_s();
            planner.grow_initial(); // as the node does on a new goal
            lap(clock, &mut times.planner_grow);
            goal_given = true;
        }
        if goal_given && controller.trajectory().is_none() && !controller.replan_pending() {
            let traj = plan(
                &mut planner,
                variant,
                t,
                &o,
                params,
                goal,
                &mut log,
                "initial",
                &mut times,
            )?;
            if let Some(traj) = traj {
                controller.set_trajectory(traj);
            }
        }
        let seen: &[Obstacle] = match variant {
            Variant::RrtxNoPedestrianConstraints => &[],
            _ => &obstacles,
        };
        let (started, clock) = (Instant::now(), thread_cpu_s());
        let out: StepOutput = controller.step(t, o.pose, o.twist, o.stamp, seen);
        let step_s = started.elapsed().as_secs_f64();
        lap(clock, &mut times.controller);
        log.controller_step_ms.push(step_s * 1e3);
        sim.set_command(t, out.cmd);
        log.steps.push(step_record(t, &out));
        if let Some(req) = out.replan_request {
            log.replan_times.push(t);
            let reason = req.reason.as_str();
            let result = plan(
                &mut planner,
                variant,
                t,
                &o,
                params,
                goal,
                &mut log,
                reason,
                &mut times,
            )?;
            controller.replan_finished(result.ok_or_else(|| "no path".to_string()));
        }
        k += 1;
    }
    log.finish(&sim);
    let phases = times.total();
    times.runner = (thread_cpu_s() - started_cpu - phases).max(0.0);
    tracing::info!(
        "headless phases (CPU s): total {:.3}, setup {:.3}, runner {:.3}, sim {:.3}, \
         sweeps {:.3}, perception {:.3}, planner obstacles {:.3}, grow {:.3}, plan {:.3}, \
         controller {:.3}",
        times.total(),
        times.setup,
        times.runner,
        times.sim,
        times.sweeps,
        times.perception,
        times.planner_obstacles,
        times.planner_grow,
        times.planner_plan,
        times.controller
    );
    Ok((log, times))
}

/// Adds the CPU time since `clock` ([`thread_cpu_s`]) to `acc` and returns a new clock.
fn lap(clock: f64, acc: &mut f64) -> f64 {
    let now = thread_cpu_s();
    *acc += now - clock;
    now
}

/// Point P of the wheelchair (the point the trajectory is for), eq. 4.3.
fn point_p(pose: &Pose2, epsilon: f64) -> Vec2 {
    pose.position() + pose.heading() * epsilon
}

/// A plan from the wheelchair's current state: RRTx, or the straight-line baseline.
#[allow(clippy::too_many_arguments)]
fn plan(
    planner: &mut Planner,
    variant: Variant,
    t: f64,
    odom: &folla_sim::OdometrySample,
    params: &RunParams,
    goal: Vec2,
    log: &mut RunLog,
    reason: &str,
    times: &mut PhaseTimes,
) -> anyhow::Result<Option<Trajectory>> {
    let p = point_p(&odom.pose, params.controller.epsilon);
    let speed = odom.twist.v.abs();
    // The deferred graph repair, timed apart: in the node it runs in the background, before
    // the request comes, so `planner_replan_ms` stays comparable.
    let clock = thread_cpu_s();
    let repair = planner.flush_obstacles();
    let clock = lap(clock, &mut times.planner_obstacles);
    log_repair(t, &repair);
    let started = Instant::now();
    let traj = match variant {
        Variant::MpcStraightLine => {
            let lim = tvp::TvpLimits {
                cruise_speed: params.planner.cruise_speed,
                acceleration: params.planner.acceleration,
            };
            let law = tvp::time_law(&[p, goal], t, speed, lim, params.planner.tau)
                .context("straight-line time law")?;
            Some(law.trajectory)
        }
        _ => match planner.plan(t, p, speed).context("planner")? {
            PlanOutcome::Found(path) => Some(path.trajectory),
            other => {
                tracing::warn!(t, reason, "no plan: {}", other.message());
                None
            }
        },
    };
    log.planner_replan_ms
        .push(started.elapsed().as_secs_f64() * 1e3);
    lap(clock, &mut times.planner_plan);
    if let Some(tr) = &traj {
        log.plans.push(PlanEvent {
            t,
            reason: reason.to_string(),
            trajectory: tr.clone(),
        });
    }
    Ok(traj)
}

fn log_repair(t: f64, repair: &ObstacleUpdateReport) {
    tracing::debug!(
        t,
        edges_examined = repair.edges_examined,
        orphaned_total = repair.orphaned_total,
        "deferred obstacle repair"
    );
}

/// A simulated scan moved into the global frame through tf at its stamp, as the node does.
fn sweep_of(tf: &TfBuffer, scan: &folla_sim::LaserScan, frame: &str) -> Option<Sweep> {
    let pose = tf
        .lookup_pose2(frame, &scan.frame_id, LookupTime::At(nanos(scan.stamp)))
        .ok()?;
    let raw = RawScan {
        angle_min: scan.angle_min as f64,
        angle_max: scan.angle_max as f64,
        angle_increment: scan.angle_increment as f64,
        range_min: scan.range_min as f64,
        range_max: scan.range_max as f64,
        ranges: &scan.ranges,
    };
    scan_to_sweep(&raw, &pose).ok()
}

/// Until the headless runner drives the node cores: a step record from the library's output.
fn step_record(t: f64, out: &StepOutput) -> StepRecord {
    let d = &out.diagnostics;
    StepRecord {
        t,
        tracking_error: d.tracking_error,
        v: out.cmd.v,
        omega: out.cmd.omega,
        braking: out.status.is_braking(),
        status: format!("{:?}", out.status),
        slack_personal_space_max: d
            .slack_personal_space
            .iter()
            .map(|(_, s)| *s)
            .fold(0.0, f64::max),
        constrained_pedestrians: d.constrained_pedestrians.len(),
    }
}
