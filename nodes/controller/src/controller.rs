//! The controller core: one call of [`Controller::step`] every τ, used alike by the ROS node
//! and the headless runner. Pure: time, pose and obstacles come in as arguments.

use crate::arrival::ArrivalShift;
use crate::collision_cone::HalfPlane;
use crate::constraints::pedestrian::{pedestrian_constraints, PedestrianConstraints};
use crate::constraints::walls::{wall_constraints, WallBand, WallMap, WallSelection};
use crate::constraints::PositionConstraint;
use crate::error::ControllerError;
use crate::feedback_linearization::{point_c, point_p, unicycle_command, velocity_of_p};
use crate::mpc::{assemble, predict, shift_solution, MpcInputs, Prediction};
use crate::params::ControllerParams;
use crate::personal_space::PersonalSpace;
use crate::qp::active_set::{ActiveSetStats, ActiveSetStatus};
use crate::qp::{
    check_solution, MpcQpSolver, QpData, QpLayout, QpRole, QpSolution, QpSolverKind, RowBuilder,
};
use crate::yielding::{self, Yield};
use clarabel::solver::SolverStatus;
use folla_ros::core::{LogEvent, LogThrottle};
use folla_types::{
    GridMap, NodeParameters, Obstacle, Pose2, Trajectory, TrajectoryPoint, Twist2, Vec2, World,
};
use nalgebra::DVector;

/// Outcome of one QP solve, mapped from Clarabel's `SolverStatus`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MpcOutcome {
    /// Solved with every slack at zero (below `slack_active_threshold`).
    Solved,
    /// Solved, but the personal-space, acceleration, virtual-box or wall slacks are in use (a
    /// virtual-box slack σ > 0 means a pedestrian's hard margin r_c could not be kept, a wall
    /// slack σ > 0 that a wall plane could not: the command is the best evasion the limits
    /// allow).
    Relaxed,
    /// The QP has no solution (hard constraints contradict: hard walls with `s_w = 0`, or a
    /// hard r_c with `s_c = 0`): braking.
    Infeasible,
    /// The solver failed (iterations, numerics, a non-finite result): braking.
    Failed,
}

/// What a step did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum StepStatus {
    /// The MPC ran; a `Solved`/`Relaxed` outcome gives its command, others brake.
    Mpc(MpcOutcome),
    /// No trajectory yet: braking to a stop.
    NoTrajectory,
    /// Goal reached: braking to a stop (latched until a new trajectory).
    GoalReached,
    /// Odometry older than `odom_timeout`: braking.
    StaleOdometry { age: f64 },
    /// Non-finite time, pose or twist: braking.
    BadState,
}

impl StepStatus {
    /// True when the command is a brake rather than an MPC solution.
    pub fn is_braking(&self) -> bool {
        !matches!(
            self,
            StepStatus::Mpc(MpcOutcome::Solved) | StepStatus::Mpc(MpcOutcome::Relaxed)
        )
    }
}

/// Why a replan is asked for (`folla_msgs/srv/Replan` `reason`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ReplanReason {
    TrackingError,
}

impl ReplanReason {
    pub fn as_str(&self) -> &'static str {
        match self {
            ReplanReason::TrackingError => "tracking_error",
        }
    }
}

/// A request for `/replan`; the caller sends it and reports back with
/// [`Controller::replan_finished`]. No new request is made until then.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReplanRequest {
    pub reason: ReplanReason,
    /// ε_tr, m.
    pub tracking_error: f64,
}

/// Where a constraint line comes from (markers).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LineSource {
    Pedestrian { id: u32 },
    Wall,
}

/// A constraint line on the centre C at horizon step `step` (1..=N): `h·C ≤ l`, with the
/// personal-space margin `delta_l` (the soft line is `h·C ≤ l − Δl`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ConstraintLine {
    pub source: LineSource,
    pub step: usize,
    pub plane: HalfPlane,
    pub delta_l: f64,
}

/// One QP instance with its solution, kept when recording is on (cross-checks, debugging).
#[derive(Debug, Clone, PartialEq)]
pub struct QpRecord {
    pub qp: QpData,
    /// The solver's solution in the QP's variables (positions and scaled slacks).
    pub z: Vec<f64>,
    pub status: SolverStatus,
}

/// One QP solved in a tick: the first, then the emergency QP when it was tried.
#[derive(Debug, Clone, PartialEq)]
pub struct SolveRecord {
    pub role: QpRole,
    /// The solver that answered (None when the solve erred).
    pub solver: Option<QpSolverKind>,
    pub iterations: u32,
    pub fallback: Option<ActiveSetStatus>,
    /// The active-set solver's counts, when it ran.
    pub active_set: Option<ActiveSetStats>,
    /// The QP, when recording (see [`Controller::set_record_qp`]).
    pub qp: Option<Box<QpData>>,
}

/// What the node publishes as diagnostics and markers.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Diagnostics {
    /// ε_tr = |P − P_ref(t)|, m (None without a trajectory).
    pub tracking_error: Option<f64>,
    /// P_ref(t).
    pub reference: Option<Vec2>,
    /// Position of P now.
    pub p: Option<Vec2>,
    /// Personal-space slack u_sl_p per constrained pedestrian (id, value in [0, 1]).
    pub slack_personal_space: Vec<(u32, f64)>,
    /// Acceleration slacks Δv_sl (x, y), m/s.
    pub slack_acceleration: [f64; 2],
    /// Virtual-box slack σ per constrained pedestrian (id, m): how far the hard margin r_c
    /// had to give (soft r_c, [`ControllerParams::s_c`]).
    pub slack_virtual_box: Vec<(u32, f64)>,
    /// The largest wall-row slack σ, m: how far a wall plane had to give (soft walls,
    /// [`ControllerParams::s_w`]); 0 without wall rows or with hard ones.
    pub slack_wall: f64,
    /// True when this tick's command is the emergency QP's (braking beyond a_max, up to
    /// [`ControllerParams::a_brake`]).
    pub emergency_brake: bool,
    /// At the goal, whom the waiting chair gives way to, or that it returns
    /// ([`crate::yielding`]); None otherwise (standing, or not at the goal).
    pub yielding: Option<Yield>,
    /// Clarabel's status of this tick's solve.
    pub solver_status: Option<SolverStatus>,
    pub solver_iterations: u32,
    /// True when one of the tick's solves needed a new solver (a new sparsity pattern)
    /// instead of a data update.
    pub solver_rebuilt: bool,
    /// The solver whose solution this tick used.
    pub qp_solver: Option<QpSolverKind>,
    /// Why the active-set solver handed this tick's QP to Clarabel, if it did.
    pub solver_fallback: Option<ActiveSetStatus>,
    /// Rows of this tick's QP.
    pub qp_rows: usize,
    /// Pedestrians with at least one active constraint row, and the number of such rows.
    pub constrained_pedestrians: Vec<u32>,
    pub active_pedestrian_rows: usize,
    pub active_wall_rows: usize,
    /// Obstacles skipped as invalid (NaN, negative radius).
    pub skipped_obstacles: usize,
    /// Predicted P positions over the horizon (i = 0..=N) from this tick's solution.
    pub predicted_p: Vec<Vec2>,
    /// Predicted C positions used for the constraints (i = 0..=N).
    pub predicted_c: Vec<Vec2>,
    /// Every active position-constraint line.
    pub constraint_lines: Vec<ConstraintLine>,
    /// The personal space of each constrained pedestrian at its first constrained step.
    pub personal_spaces: Vec<PersonalSpace>,
    /// The QP and its solution, when recording (see [`Controller::set_record_qp`]).
    pub qp: Option<Box<QpRecord>>,
    /// Every QP solved this tick, in order.
    pub solves: Vec<SolveRecord>,
}

/// The result of one step.
#[derive(Debug, Clone, PartialEq)]
pub struct StepOutput {
    /// The command for `/cmd_vel`; always finite.
    pub cmd: Twist2,
    pub status: StepStatus,
    pub replan_request: Option<ReplanRequest>,
    pub goal_reached: bool,
    pub diagnostics: Diagnostics,
    /// What the step had to say (throttled warnings, the goal, a replan), in order.
    pub log: Vec<LogEvent>,
}

/// Braking within a_max and α_max: `v ← sign(v) max(|v| − a_max τ, 0)` and the same for ω
/// with α_max. Deviation from the thesis, which stops the turn at once (`ω ← 0`): a turn
/// stopped within one step is an angular jolt of |ω|/τ (2.5 rad/s² from 0.5 rad/s) that a
/// passenger feels and a real chair's drive cannot give; within α_max the heading drifts by
/// at most ω²/(2 α_max) (0.125 rad from 0.5 rad/s). Non-finite input brakes to zero.
pub fn brake_command(twist: &Twist2, a_max: f64, alpha_max: f64, tau: f64) -> Twist2 {
    if !twist.is_finite() {
        return Twist2::new(0.0, 0.0);
    }
    let toward_zero = |x: f64, step: f64| x.signum() * (x.abs() - step).max(0.0);
    Twist2::new(
        toward_zero(twist.v, a_max * tau),
        toward_zero(twist.omega, alpha_max * tau),
    )
}

/// Scales (v, ω) down uniformly when a wheel would exceed ω̄_M = v_max / R (eq. 5.34–5.35).
pub fn limit_wheel_speeds(cmd: Twist2, params: &ControllerParams) -> Twist2 {
    let half = 0.5 * params.wheel_separation;
    let wr = (cmd.v + half * cmd.omega) / params.wheel_radius;
    let wl = (cmd.v - half * cmd.omega) / params.wheel_radius;
    let peak = wr.abs().max(wl.abs());
    let limit = params.wheel_speed_max();
    if peak > limit {
        let k = limit / peak;
        Twist2::new(cmd.v * k, cmd.omega * k)
    } else {
        cmd
    }
}

/// Least sim time between two logged warnings of one kind, s.
const WARN_PERIOD: f64 = 5.0;

/// At the goal, a waiting chair pushed this much farther from the goal than it arrived drives
/// back, m.
const HOLD_RETURN_TOLERANCE: f64 = 0.05;

/// What a waiting chair does ([`Controller::yield_at_goal`]), with the pedestrian it gives way
/// to when it does.
struct Yielding<'o> {
    state: Yield,
    walker: Option<&'o Obstacle>,
}

/// The reference at this step: what P must track now and over the horizon.
struct Tracking {
    /// ξ(k): P now.
    xi: Vec2,
    /// C now.
    c: Vec2,
    /// ε_tr = |P − P_ref(t)|, m.
    error: f64,
    /// P_ref(t), shifted near the goal ([`ArrivalShift`]).
    reference: Vec2,
    /// The trajectory's own point at t (unshifted).
    planned: Vec2,
    /// The trajectory's last point (the goal).
    goal: Vec2,
    /// Its end time, s.
    end_time: f64,
    /// Ξ_ref: P_ref at t + iτ, i = 1..=N, stacked (2N).
    xi_ref: DVector<f64>,
    /// u_ref at t + iτ, i = 0..N−1, stacked (2N); zero for the thesis cost.
    u_ref: DVector<f64>,
}

/// This step's constraints and QP.
/// What [`Controller::assemble_qp`] builds a QP from: the prediction, the pedestrian and wall
/// constraints along it, and the variables' layout.
type ProblemParts<'a> = (
    &'a Prediction,
    &'a [PedestrianConstraints],
    &'a [Vec<PositionConstraint>],
    QpLayout,
);

struct Problem {
    prediction: Prediction,
    pedestrians: Vec<PedestrianConstraints>,
    walls: Vec<Vec<PositionConstraint>>,
    layout: QpLayout,
    qp: QpData,
}

/// The MPC controller.
#[derive(Debug)]
pub struct Controller {
    params: ControllerParams,
    solver: MpcQpSolver,
    rows: RowBuilder,
    warnings: LogThrottle,
    log: Vec<LogEvent>,
    trajectory: Option<Trajectory>,
    /// The trajectory's shift near the goal, so that C arrives there.
    arrival: Option<ArrivalShift>,
    walls: Option<WallMap>,
    prev_u: Option<Vec<Vec2>>,
    replan_pending: bool,
    last_replan_t: Option<f64>,
    goal_latched: bool,
    /// How far C stood from the goal when it was reached: a waiting chair pushed farther
    /// than that (and [`HOLD_RETURN_TOLERANCE`]) drives back.
    hold_distance: Option<f64>,
    record_qp: bool,
    scratch: Vec<Vec2>,
    /// The last command returned: stale or bad odometry brakes from it, not from the
    /// (frozen) odometry twist.
    last_cmd: Option<Twist2>,
}

impl Controller {
    /// A controller with validated parameters.
    pub fn new(params: ControllerParams) -> Result<Self, ControllerError> {
        params.validate()?;
        Ok(Self {
            solver: MpcQpSolver::new(
                params.qp_solver,
                params.max_iterations,
                params.solution_tolerance,
            ),
            rows: RowBuilder::default(),
            warnings: LogThrottle::new(WARN_PERIOD),
            log: Vec::new(),
            params,
            trajectory: None,
            arrival: None,
            walls: None,
            prev_u: None,
            replan_pending: false,
            last_replan_t: None,
            goal_latched: false,
            hold_distance: None,
            record_qp: false,
            scratch: Vec::new(),
            last_cmd: None,
        })
    }

    pub fn params(&self) -> &ControllerParams {
        &self.params
    }

    /// What the controller had to say since the last call (warnings throttled by sim time:
    /// the first of each kind, then at most one every 5 s with the number suppressed). Each
    /// [`StepOutput`] carries its step's lines; this drains the others (map, trajectories,
    /// replans).
    pub fn take_log(&mut self) -> Vec<LogEvent> {
        std::mem::take(&mut self.log)
    }

    fn info(&mut self, message: String) {
        self.log.push(LogEvent::info(message));
    }

    fn warn(&mut self, kind: &str, t: f64, message: String) {
        if let Some(e) = self.warnings.warn(kind, Some(t), message) {
            self.log.push(e);
        }
    }

    /// Adopts a trajectory (from `/plan`); clears the goal latch.
    pub fn set_trajectory(&mut self, trajectory: Trajectory) {
        let (epsilon, blend) = (self.params.epsilon, self.params.arrival_blend);
        self.arrival = ArrivalShift::for_trajectory(&trajectory, epsilon, blend);
        self.trajectory = Some(trajectory);
        self.goal_latched = false;
        self.hold_distance = None;
    }

    /// Validates raw points and adopts them; a bad sequence (e.g. non-increasing stamps) is
    /// refused with a warning and the current trajectory is kept.
    pub fn set_trajectory_points(
        &mut self,
        points: Vec<TrajectoryPoint>,
    ) -> Result<(), ControllerError> {
        match Trajectory::new(points) {
            Ok(t) => {
                self.set_trajectory(t);
                Ok(())
            }
            Err(e) => {
                self.log
                    .push(LogEvent::warn(format!("refusing trajectory: {e}")));
                Err(e.into())
            }
        }
    }

    pub fn trajectory(&self) -> Option<&Trajectory> {
        self.trajectory.as_ref()
    }

    /// Uses `map` (from `/map`) for the wall half-planes.
    pub fn set_map(&mut self, map: &GridMap) {
        let bucket = self.params.wall_radius.max(0.5);
        let walls = WallMap::from_grid(map, self.params.map_occupied_threshold, bucket)
            .with_band(WallBand::from_params(&self.params));
        self.info(format!("map indexed: {} boundary cells", walls.len()));
        self.walls = Some(walls);
    }

    /// Headless: renders `world` at `resolution` and uses it as the map.
    pub fn set_world(&mut self, world: &World, resolution: f64) -> Result<(), ControllerError> {
        let grid = GridMap::from_world(world, resolution)?;
        self.set_map(&grid);
        Ok(())
    }

    /// Keeps each tick's QP and solution in the diagnostics (costly; tests and debugging).
    pub fn set_record_qp(&mut self, on: bool) {
        self.record_qp = on;
    }

    /// True while a replan request awaits [`Controller::replan_finished`].
    pub fn replan_pending(&self) -> bool {
        self.replan_pending
    }

    /// The planner's answer to the last request: a trajectory to adopt, or why it failed.
    pub fn replan_finished(&mut self, result: Result<Trajectory, String>) {
        self.replan_pending = false;
        match result {
            Ok(t) => {
                self.info(format!("replan adopted: {} points", t.points().len()));
                self.set_trajectory(t);
            }
            Err(reason) => self
                .log
                .push(LogEvent::warn(format!("replan failed: {reason}"))),
        }
    }

    fn brake(
        &mut self,
        status: StepStatus,
        twist: &Twist2,
        mut diagnostics: Diagnostics,
    ) -> StepOutput {
        self.prev_u = None;
        // Every brake ramps down from the last command, so that the commands keep within the
        // chair's limits from one to the next (odometry's twist lags the command a little);
        // stale or non-finite odometry is no news of the speed anyway. Without a command yet,
        // from the measured twist.
        let from = self.last_cmd.filter(Twist2::is_finite).unwrap_or(*twist);
        // A failed MPC step is an emergency: brake at a_brake (with the chair's limits; the
        // thesis's mode brakes within a_max). Every other brake is a plain stop within a_max.
        let p = &self.params;
        let emergency = matches!(status, StepStatus::Mpc(_)) && p.emergency_braking();
        let decel = if emergency { p.a_brake } else { p.a_max };
        diagnostics.emergency_brake |= emergency;
        StepOutput {
            cmd: brake_command(&from, decel, p.alpha_max, p.tau),
            status,
            replan_request: None,
            goal_reached: status == StepStatus::GoalReached,
            diagnostics,
            log: Vec::new(),
        }
    }

    /// The command for a tick without any state to step on (no pose or no odometry yet):
    /// braking within a_max from the last command, which repeated reaches zero.
    pub fn brake_without_state(&mut self) -> Twist2 {
        self.prev_u = None;
        let from = self
            .last_cmd
            .filter(Twist2::is_finite)
            .unwrap_or(Twist2::new(0.0, 0.0));
        let cmd = brake_command(
            &from,
            self.params.a_max,
            self.params.alpha_max,
            self.params.tau,
        );
        self.last_cmd = Some(cmd);
        cmd
    }

    /// One control step at time `t` with the pose and twist of odometry stamped `odom_stamp`
    /// and the pedestrians of `/obstacles` (already in the map frame).
    pub fn step(
        &mut self,
        t: f64,
        pose: Pose2,
        twist: Twist2,
        odom_stamp: f64,
        obstacles: &[Obstacle],
    ) -> StepOutput {
        let mut out = self.step_stages(t, pose, twist, odom_stamp, obstacles);
        out.goal_reached |= self.goal_latched;
        self.last_cmd = Some(out.cmd);
        out.log = self.take_log();
        out
    }

    /// The step as its stages: check the state, the reference and the goal, the replan
    /// trigger, select pedestrians, build the QP, solve, classify, command.
    fn step_stages(
        &mut self,
        t: f64,
        pose: Pose2,
        twist: Twist2,
        odom_stamp: f64,
        obstacles: &[Obstacle],
    ) -> StepOutput {
        let mut diag = Diagnostics::default();
        if let Err(status) = self.check_state(t, &pose, &twist, odom_stamp) {
            return self.brake(status, &twist, diag);
        }
        if let Some(arrival) = self.arrival.as_mut() {
            arrival.observe_centre(pose.position());
        }
        let Some(mut tracking) = self.track(t, &pose) else {
            return self.brake(StepStatus::NoTrajectory, &twist, diag);
        };
        let mut replan_request = None;
        if self.goal_reached(t, &tracking) {
            match self.yield_at_goal(obstacles, &tracking) {
                Some(what) => {
                    if let Some(walker) = what.walker {
                        tracking = self.aside_reference(&tracking, walker);
                    }
                    diag.yielding = Some(what.state);
                }
                None => {
                    diag.p = Some(tracking.xi);
                    return self.brake(StepStatus::GoalReached, &twist, diag);
                }
            }
        } else {
            replan_request = self.replan_trigger(t, tracking.error);
        }
        diag.tracking_error = Some(tracking.error);
        diag.reference = Some(tracking.reference);
        diag.p = Some(tracking.xi);
        let peds = self.select_pedestrians(t, &pose, obstacles, &mut diag);
        let mut problem = self.build_qp(&pose, &twist, &tracking, &peds, None);
        let mut solved = self.solve(t, &problem.qp, QpRole::First, &mut diag);
        // Re-linearisation: the rows and the steering cost are built at headings predicted
        // from the previous tick's solution; solved again at the headings of a step towards
        // this one's, they hold at the headings the chair will have. A full step makes the
        // solutions alternate between two (a zigzag of the steering), so it is damped.
        let w = self.params.relinearization_step;
        for _ in 0..self.params.relinearizations {
            let Some((sol, MpcOutcome::Solved | MpcOutcome::Relaxed)) = &solved else {
                break;
            };
            let u: Vec<Vec2> = problem
                .qp
                .inputs(&sol.y)
                .iter()
                .zip(&problem.prediction.u)
                .map(|(u, old)| Vec2::new(u[0], u[1]) * w + old * (1.0 - w))
                .collect();
            let again = self.build_qp(&pose, &twist, &tracking, &peds, Some(&u));
            let retry = self.solve(t, &again.qp, QpRole::Relinearized, &mut diag);
            if let Some((_, MpcOutcome::Solved | MpcOutcome::Relaxed)) = &retry {
                (problem, solved) = (again, retry);
            } else {
                break;
            }
        }
        if self.needs_emergency(&problem.qp, solved.as_ref()) {
            let v0 = velocity_of_p(pose.yaw, self.params.epsilon, &twist);
            let parts = (
                &problem.prediction,
                &problem.pedestrians[..],
                &problem.walls[..],
                problem.layout,
            );
            let emergency = self.assemble_qp(&twist, &tracking, parts, v0, true);
            let retry = self.solve(t, &emergency, QpRole::Emergency, &mut diag);
            if better_emergency(&problem.qp, solved.as_ref(), &emergency, retry.as_ref()) {
                (problem.qp, solved) = (emergency, retry);
                diag.emergency_brake = true;
            }
        }
        describe_constraints(&problem, self.params.wall_constraints_per_step, &mut diag);
        let Some((sol, outcome)) = solved else {
            diag.predicted_p = problem.prediction.p.clone();
            return self.finish_brake(MpcOutcome::Failed, &twist, diag, replan_request);
        };
        diag.solver_status = Some(sol.status);
        diag.solver_iterations = sol.iterations;
        diag.qp_solver = Some(sol.solver);
        diag.solver_fallback = sol.fallback;
        if self.record_qp {
            diag.qp = Some(Box::new(QpRecord {
                qp: problem.qp.clone(),
                z: sol.y.clone(),
                status: sol.status,
            }));
        }
        if outcome != MpcOutcome::Solved {
            self.warn(
                "mpc_braking",
                t,
                format!("MPC {outcome:?} ({:?}): braking", sol.status),
            );
            diag.predicted_p = problem.prediction.p.clone();
            return self.finish_brake(outcome, &twist, diag, replan_request);
        }
        self.command(
            &pose,
            &twist,
            &tracking,
            &problem,
            &sol,
            diag,
            replan_request,
        )
    }

    /// Solves `problem` and classifies the solution; `None` when the solver errs (warned).
    fn solve(
        &mut self,
        t: f64,
        qp: &QpData,
        role: QpRole,
        diag: &mut Diagnostics,
    ) -> Option<(QpSolution, MpcOutcome)> {
        let result = self.solver.solve_as(qp, role);
        let ok = result.as_ref().ok();
        diag.solver_rebuilt |= ok.is_some_and(|s| s.rebuilt);
        diag.solves.push(SolveRecord {
            role,
            solver: ok.map(|s| s.solver),
            iterations: ok.map_or(0, |s| s.iterations),
            fallback: ok.and_then(|s| s.fallback),
            active_set: ok.and_then(|s| s.active_set),
            qp: self.record_qp.then(|| Box::new(qp.clone())),
        });
        match result {
            Ok(sol) => {
                let outcome = self.classify(t, qp, &sol);
                Some((sol, outcome))
            }
            Err(e) => {
                self.warn("solver_error", t, format!("QP solver error: {e}: braking"));
                None
            }
        }
    }

    /// Whether the QP within the chair's limits keeps r_c and the walls; otherwise the
    /// emergency QP (braking at up to a_brake) is tried.
    fn needs_emergency(&self, qp: &QpData, solved: Option<&(QpSolution, MpcOutcome)>) -> bool {
        let p = &self.params;
        if !p.emergency_braking() {
            return false;
        }
        match solved {
            Some((sol, MpcOutcome::Solved)) => {
                qp.soft_row_slack_total(&sol.y) > p.slack_active_threshold
            }
            _ => true,
        }
    }

    /// Non-finite or stale state brakes (with the status saying why).
    fn check_state(
        &mut self,
        t: f64,
        pose: &Pose2,
        twist: &Twist2,
        odom_stamp: f64,
    ) -> Result<(), StepStatus> {
        if !(t.is_finite() && odom_stamp.is_finite() && pose.is_finite() && twist.is_finite()) {
            self.warn(
                "bad_state",
                t,
                "non-finite time, pose or twist: braking".to_string(),
            );
            return Err(StepStatus::BadState);
        }
        let age = t - odom_stamp;
        if age > self.params.odom_timeout {
            let limit = self.params.odom_timeout;
            self.warn(
                "stale_odometry",
                t,
                format!("odometry is {age:.3} s old (> {limit} s): braking"),
            );
            return Err(StepStatus::StaleOdometry { age });
        }
        Ok(())
    }

    /// The reference at `t` and over the horizon, P's shifted near the goal so that C arrives
    /// there ([`ArrivalShift`]); `None` without a trajectory.
    fn track(&self, t: f64, pose: &Pose2) -> Option<Tracking> {
        let traj = self.trajectory.as_ref()?;
        let (n, tau) = (self.params.horizon, self.params.tau);
        let xi = point_p(pose, self.params.epsilon);
        let shift = |p: Vec2| self.arrival.map_or(p, |a| a.shift(p));
        let planned = traj.sample(t).position;
        // The reference at t + iτ, i = 0..=N, sampled once for both ξ_ref and u_ref.
        let ahead: Vec<TrajectoryPoint> =
            (0..=n).map(|i| traj.sample(t + i as f64 * tau)).collect();
        let shifted: Vec<Vec2> = ahead.iter().map(|p| shift(p.position)).collect();
        let u_ref = if self.params.track_reference_velocity {
            // The time law's velocity plus the shift's rate over the step.
            DVector::from_fn(2 * n, |r, _| {
                let (i, axis) = (r / 2, r % 2);
                let extra =
                    (shifted[i + 1] - ahead[i + 1].position) - (shifted[i] - ahead[i].position);
                ahead[i].velocity[axis] + extra[axis] / tau
            })
        } else {
            DVector::zeros(2 * n)
        };
        let xi_ref = DVector::from_fn(2 * n, |r, _| shifted[r / 2 + 1][r % 2]);
        let reference = shifted[0];
        Some(Tracking {
            xi,
            c: pose.position(),
            error: (xi - reference).norm(), // ε_tr
            reference,
            planned,
            goal: traj.last().position,
            end_time: traj.end_time(),
            xi_ref,
            u_ref,
        })
    }

    /// Goal: the chair's centre C within `xy_goal_tolerance`, and the time law there too (at
    /// its end, or the planned reference itself within the tolerance of the goal), so that
    /// passing near the goal ahead of the schedule does not stop the chair early. Latched
    /// until a new trajectory.
    fn goal_reached(&mut self, t: f64, tr: &Tracking) -> bool {
        let tol = self.params.xy_goal_tolerance;
        let at_goal = (tr.c - tr.goal).norm() <= tol;
        let schedule_done = t >= tr.end_time || (tr.planned - tr.goal).norm() <= tol;
        if self.goal_latched || (at_goal && schedule_done) {
            if !self.goal_latched {
                self.info(format!("goal reached at t = {t:.2} s"));
            }
            self.goal_latched = true;
        }
        self.goal_latched
    }

    /// At the goal: whom the waiting chair gives way to, or that it returns to the goal (the
    /// time law's end, shifted for C, [`ArrivalShift`]); None to stand still.
    fn yield_at_goal<'o>(
        &mut self,
        obstacles: &'o [Obstacle],
        tracking: &Tracking,
    ) -> Option<Yielding<'o>> {
        let p = &self.params;
        let from_goal = (tracking.c - tracking.goal).norm();
        let arrived_at = *self.hold_distance.get_or_insert(from_goal);
        if !p.yield_at_goal {
            return None;
        }
        let horizon = p.horizon as f64 * p.tau;
        let margin = p.personal_space_floor;
        let threat =
            yielding::walking_into(tracking.c, obstacles, p.wheelchair_radius, margin, horizon);
        if let Some((walker, _)) = threat {
            return Some(Yielding {
                state: Yield::To(walker.id),
                walker: Some(walker),
            });
        }
        (from_goal > arrived_at + HOLD_RETURN_TOLERANCE).then_some(Yielding {
            state: Yield::Returning,
            walker: None,
        })
    }

    /// While giving way, the reference is P's place at the goal stepped across the walker's
    /// line until C would be the rows' r_c (with its margin) plus the personal-space floor
    /// from it, and held there (the goal itself would pull the chair back into their way). That
    /// is `r_c_margin` beyond the walking-into test's distance, so the step ends clear of it.
    fn aside_reference(&self, tracking: &Tracking, walker: &Obstacle) -> Tracking {
        let n = self.params.horizon;
        let p = &self.params;
        // Anchored where the chair waits: P's reference at the goal, C at the goal.
        let clearance = p.r_c(walker.radius) + p.personal_space_floor;
        let step = yielding::step_aside(tracking.goal, tracking.c, walker, clearance);
        let here = tracking.reference + step;
        Tracking {
            error: 0.0,
            reference: here,
            xi_ref: DVector::from_fn(2 * n, |r, _| here[r % 2]),
            u_ref: DVector::zeros(2 * n),
            ..*tracking
        }
    }

    /// Replanning trigger (eq. 3.8): ε_tr > ε_max, no request pending, and the cooldown over.
    fn replan_trigger(&mut self, t: f64, tracking_error: f64) -> Option<ReplanRequest> {
        let cooled = self
            .last_replan_t
            .is_none_or(|lt| t - lt >= self.params.replan_cooldown);
        if tracking_error <= self.params.epsilon_max || self.replan_pending || !cooled {
            return None;
        }
        let limit = self.params.epsilon_max;
        self.info(format!(
            "tracking error {tracking_error:.2} m > {limit} m: replan"
        ));
        self.replan_pending = true;
        self.last_replan_t = Some(t);
        Some(ReplanRequest {
            reason: ReplanReason::TrackingError,
            tracking_error,
        })
    }

    /// The pedestrians to constrain: bad ones skipped (counted and warned), the nearest
    /// `max_pedestrians` to C kept.
    fn select_pedestrians<'o>(
        &mut self,
        t: f64,
        pose: &Pose2,
        obstacles: &'o [Obstacle],
        diag: &mut Diagnostics,
    ) -> Vec<&'o Obstacle> {
        let eps = self.params.epsilon;
        let c_now = point_c(point_p(pose, eps), pose.yaw, eps);
        let mut peds: Vec<&Obstacle> = Vec::with_capacity(obstacles.len());
        let mut refused = Vec::new();
        for o in obstacles {
            match o.validate() {
                Ok(()) => peds.push(o),
                Err(e) => refused.push(e.to_string()),
            }
        }
        if !refused.is_empty() {
            diag.skipped_obstacles = refused.len();
            let message = format!(
                "skipping {} obstacle(s): {}",
                refused.len(),
                refused.join("; ")
            );
            self.warn("bad_obstacle", t, message);
        }
        peds.sort_by(|a, b| {
            let da = (a.position - c_now).norm() - a.radius;
            let db = (b.position - c_now).norm() - b.radius;
            da.total_cmp(&db).then(a.id.cmp(&b.id))
        });
        peds.truncate(self.params.max_pedestrians);
        peds
    }

    /// The prediction from the previous solution (eq. 5.58–5.61), the pedestrian and wall
    /// constraints along it, and the QP.
    fn build_qp(
        &mut self,
        pose: &Pose2,
        twist: &Twist2,
        tracking: &Tracking,
        peds: &[&Obstacle],
        linearize_at: Option<&[Vec2]>,
    ) -> Problem {
        let params = &self.params;
        let (n, eps) = (params.horizon, params.epsilon);
        let c_now = point_c(tracking.xi, pose.yaw, eps);
        let v0 = velocity_of_p(pose.yaw, eps, twist);
        let u_pred = match (linearize_at, &self.prev_u) {
            (Some(u), _) if u.len() == n => u.to_vec(),
            (_, Some(prev)) if prev.len() == n => shift_solution(prev),
            _ => vec![v0; n],
        };
        let prediction = predict(pose, &u_pred, params);
        let pedestrians: Vec<PedestrianConstraints> = peds
            .iter()
            .map(|o| pedestrian_constraints(o, &prediction, params))
            .filter(|pc| pc.active_steps() > 0)
            .collect();
        let walls: Vec<Vec<PositionConstraint>> = match &self.walls {
            Some(map) => {
                let sel = WallSelection {
                    radius: params.wall_radius,
                    sectors: params.wall_sectors,
                    per_step: params.wall_constraints_per_step,
                    wheelchair_radius: params.wheelchair_radius,
                };
                (1..=n)
                    .map(|i| wall_constraints(map, &sel, prediction.c[i], c_now, &mut self.scratch))
                    .collect()
            }
            None => Vec::new(),
        };
        let layout = qp_layout(params, &pedestrians, &walls);
        let qp = self.assemble_qp(
            twist,
            tracking,
            (&prediction, &pedestrians, &walls, layout),
            v0,
            false,
        );
        Problem {
            prediction,
            pedestrians,
            walls,
            layout,
            qp,
        }
    }

    /// The QP of a prediction and its constraints; `emergency` gives the chair's braking rows
    /// their slack. The emergency QP differs from the first in those rows only, so it reuses
    /// the first's prediction and constraints.
    fn assemble_qp(
        &mut self,
        twist: &Twist2,
        tracking: &Tracking,
        (prediction, pedestrians, walls, layout): ProblemParts<'_>,
        v0: Vec2,
        emergency: bool,
    ) -> QpData {
        let inputs = MpcInputs {
            xi: tracking.xi,
            v0,
            twist0: *twist,
            emergency,
            xi_ref: tracking.xi_ref.clone(),
            u_ref: tracking.u_ref.clone(),
            prediction,
            pedestrians,
            walls,
        };
        assemble(layout, &self.params, &inputs, &mut self.rows)
    }

    /// The solver's status as an outcome: a solution is only `Solved` when it is finite and
    /// keeps every row within `solution_tolerance`.
    fn classify(&mut self, t: f64, qp: &QpData, sol: &QpSolution) -> MpcOutcome {
        match sol.status {
            SolverStatus::Solved | SolverStatus::AlmostSolved => {
                let violations = check_solution(qp, &sol.y, self.params.solution_tolerance);
                if sol.y.iter().all(|v| v.is_finite()) && violations.is_empty() {
                    MpcOutcome::Solved
                } else {
                    let worst = violations
                        .iter()
                        .max_by(|a, b| a.excess.total_cmp(&b.excess));
                    let message = format!(
                        "solution violates {} rows (worst: {:?})",
                        violations.len(),
                        worst.map(|v| (v.kind, v.excess))
                    );
                    self.warn("violated_rows", t, message);
                    MpcOutcome::Failed
                }
            }
            SolverStatus::PrimalInfeasible
            | SolverStatus::DualInfeasible
            | SolverStatus::AlmostPrimalInfeasible
            | SolverStatus::AlmostDualInfeasible => MpcOutcome::Infeasible,
            _ => MpcOutcome::Failed,
        }
    }

    /// The command of a solved QP: u(k) through eq. 5.30, the slacks in the diagnostics.
    #[allow(clippy::too_many_arguments)]
    fn command(
        &mut self,
        pose: &Pose2,
        twist: &Twist2,
        tracking: &Tracking,
        problem: &Problem,
        sol: &QpSolution,
        mut diag: Diagnostics,
        replan_request: Option<ReplanRequest>,
    ) -> StepOutput {
        let params = &self.params;
        let qp = &problem.qp;
        let u: Vec<Vec2> = qp
            .inputs(&sol.y)
            .iter()
            .map(|u| Vec2::new(u[0], u[1]))
            .collect();
        record_slacks(problem, &sol.y, &mut diag);
        let relaxed = diag
            .slack_personal_space
            .iter()
            .chain(&diag.slack_virtual_box)
            .map(|s| s.1)
            .chain(diag.slack_acceleration)
            .chain([diag.slack_wall])
            .any(|s| s > params.slack_active_threshold);
        // eq. 5.30, then a guard against the solver's last digits (a reduced-accuracy solve is
        // accepted within `solution_tolerance`): wheel speeds never exceed ω̄_M.
        let cmd = limit_wheel_speeds(unicycle_command(pose.yaw, params.epsilon, u[0]), params);
        if !cmd.is_finite() {
            diag.predicted_p = problem.prediction.p.clone();
            return self.finish_brake(MpcOutcome::Failed, twist, diag, replan_request);
        }
        let mut pp = Vec::with_capacity(u.len() + 1);
        let mut p = tracking.xi;
        pp.push(p);
        for ui in &u {
            p += ui * params.tau;
            pp.push(p);
        }
        diag.predicted_p = pp;
        self.prev_u = Some(u);
        let outcome = if relaxed {
            MpcOutcome::Relaxed
        } else {
            MpcOutcome::Solved
        };
        StepOutput {
            cmd,
            status: StepStatus::Mpc(outcome),
            replan_request,
            goal_reached: false,
            diagnostics: diag,
            log: Vec::new(),
        }
    }

    fn finish_brake(
        &mut self,
        outcome: MpcOutcome,
        twist: &Twist2,
        diag: Diagnostics,
        replan_request: Option<ReplanRequest>,
    ) -> StepOutput {
        let mut out = self.brake(StepStatus::Mpc(outcome), twist, diag);
        out.replan_request = replan_request;
        out
    }
}

/// Whether the emergency solution replaces the first: it must be solved, and either the first
/// was not, or it needs less of the virtual-box and wall slacks (by more than 1 mm: harder
/// braking that buys nothing is not taken).
fn better_emergency(
    first: &QpData,
    first_sol: Option<&(QpSolution, MpcOutcome)>,
    emergency: &QpData,
    emergency_sol: Option<&(QpSolution, MpcOutcome)>,
) -> bool {
    let Some((esol, MpcOutcome::Solved)) = emergency_sol else {
        return false;
    };
    match first_sol {
        Some((sol, MpcOutcome::Solved)) => {
            emergency.soft_row_slack_total(&esol.y) < first.soft_row_slack_total(&sol.y) - 1e-3
        }
        _ => true,
    }
}

/// The QP's variables for these constraints: one personal-space slack per constrained
/// pedestrian, one σ per pedestrian row with soft r_c, one per wall row with soft walls.
fn qp_layout(
    params: &ControllerParams,
    pedestrians: &[PedestrianConstraints],
    walls: &[Vec<PositionConstraint>],
) -> QpLayout {
    QpLayout {
        horizon: params.horizon,
        ped_slots: pedestrians.len(),
        virtual_box_slacks: if params.s_c > 0.0 {
            pedestrians
                .iter()
                .map(PedestrianConstraints::active_steps)
                .sum()
        } else {
            0
        },
        // Beyond the thesis (soft walls, ControllerParams::s_w): one σ per wall row.
        wall_slacks: if params.s_w > 0.0 {
            walls
                .iter()
                .map(|w| w.len().min(params.wall_constraints_per_step))
                .sum()
        } else {
            0
        },
    }
}

/// The constraint lines, pedestrians and rows of this step, for the diagnostics and markers.
fn describe_constraints(problem: &Problem, per_step: usize, diag: &mut Diagnostics) {
    diag.qp_rows = problem.qp.b.len();
    for pc in &problem.pedestrians {
        diag.constrained_pedestrians.push(pc.id);
        diag.active_pedestrian_rows += pc.active_steps();
        if let Some(ps) = pc.personal_space {
            diag.personal_spaces.push(ps);
        }
        for (k, s) in pc.steps.iter().enumerate() {
            if let Some(s) = s {
                diag.constraint_lines.push(ConstraintLine {
                    source: LineSource::Pedestrian { id: pc.id },
                    step: k + 1,
                    plane: s.plane,
                    delta_l: s.delta_l,
                });
            }
        }
    }
    for (k, ws) in problem.walls.iter().enumerate() {
        for w in ws.iter().take(per_step) {
            diag.active_wall_rows += 1;
            diag.constraint_lines.push(ConstraintLine {
                source: LineSource::Wall,
                step: k + 1,
                plane: w.plane,
                delta_l: 0.0,
            });
        }
    }
    diag.predicted_c = problem.prediction.c.clone();
}

/// The slacks of a solution, per pedestrian and kind.
fn record_slacks(problem: &Problem, y: &[f64], diag: &mut Diagnostics) {
    let qp = &problem.qp;
    for (slot, pc) in problem.pedestrians.iter().enumerate() {
        diag.slack_personal_space
            .push((pc.id, qp.slack_personal_space(y, slot)));
        if problem.layout.virtual_box_slacks > 0 {
            diag.slack_virtual_box
                .push((pc.id, qp.slack_virtual_box(y, slot)));
        }
    }
    diag.slack_acceleration = [qp.slack_acceleration(y, 0), qp.slack_acceleration(y, 1)];
    diag.slack_wall = qp.slack_wall(y);
}
