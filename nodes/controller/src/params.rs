//! The controller's parameters: the one place their defaults and documentation live.

use crate::qp::QpSolverKind;
use folla_types::{check_positive, check_range, NodeParameters, ParamError};
use serde::{Deserialize, Serialize};

/// What the controller's acceleration limits bound ([`ControllerParams::acceleration_limits`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum AccelerationLimits {
    /// The chair's |v̇| ≤ ā_max and |ω̇| ≤ α_max
    /// ([`crate::constraints::chair_acceleration`]).
    #[default]
    Chair,
    /// The thesis's per-axis bound on P's acceleration (eq. 5.51).
    PointP,
}

/// Parameters of the MPC controller (`/mpc_controller`). Flat snake_case names, as in
/// `params/mpc_controller.yaml`. Defaults are the figures of docs/thesis.md (ch. 5, 6.2).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ControllerParams {
    /// Controller sampling time τ, s (eq. 4.8, 6.9). Range (0.01, 1].
    pub tau: f64,
    /// Prediction horizon N, steps (eq. 5.20, 6.9); N·τ = T_ph (eq. 6.8). Range [2, 60].
    pub horizon: usize,
    /// Feedback-linearisation offset ε of point P ahead of the axle, m (eq. 4.3). Range
    /// (0.01, 2].
    pub epsilon: f64,
    /// Maximum longitudinal speed v_max, m/s; wheel limits ω̄_M = v_max/R, ω̄_m = −ω̄_M (eq.
    /// 5.35). Range (0, 5].
    pub v_max: f64,
    /// Maximum acceleration ā_max, m/s²: of the chair's forward speed with
    /// `acceleration_limits: chair`, of P per axis with `point_p` (Δv_max = ā_max τ, eq. 5.51
    /// as reconstructed in docs/thesis.md). Also the braking deceleration of the fallback.
    /// Range (0, 5]. Must satisfy N τ > v_max / a_max (eq. 6.10).
    pub a_max: f64,
    /// Beyond the thesis: maximum angular acceleration of the chair α_max, rad/s², with
    /// `acceleration_limits: chair`; also how fast the fallback brake stops a turn. The
    /// default is ā_max / ε = 1.2 rad/s²: P's acceleration across the chair from steering,
    /// ε ω̇, then stays within the thesis's own bound on P, and turning in place asks each
    /// drive wheel's rim for α d / 2 = 0.34 m/s², about ā_max. (1.0 made thesis Sim 3 take 12
    /// replans and 50 s: the chair could not turn onto its reference fast enough.) Range
    /// (0, 20].
    pub alpha_max: f64,
    /// Beyond the thesis: weight of the steering cost `s_ω Σ (ω(k+i) − ω(k+i−1))²` (ω in
    /// rad/s, the first change from the measured ω), with `acceleration_limits: chair`: it
    /// makes the QP pay for every change of the turn rate, so that a constraint appearing or
    /// moving from one step to the next does not flip the steering. 0 turns it off. The
    /// default, 10 (a change of 0.2 rad/s costs as much as 0.63 m of tracking error at one
    /// step), halved the steering reversals of 200 random crowds (p50 36 → 20) without
    /// costing success; 100 cut them to 5 but made 18 of 200 runs time out. Range [0, 1e6].
    pub s_omega: f64,
    /// Beyond the thesis: emergency deceleration a_brake, m/s², ≥ a_max, with
    /// `acceleration_limits: chair`. When the QP within a_max cannot keep r_c or a wall (it is
    /// infeasible, or needs a virtual-box or wall slack), it is solved again with the chair
    /// allowed to *brake* (never to speed up or turn) at up to a_brake, and that solution is
    /// taken if it needs less slack; an MPC step that fails brakes at a_brake. Such a step is
    /// an emergency stop: its diagnostics say so (`emergency_brake`) and the run's comfort
    /// figures count it. The default is the thesis's a_max + ā_sl,max, the braking its own
    /// QP allowed. a_brake = a_max turns emergencies off. Range [a_max, 5].
    pub a_brake: f64,
    /// Beyond the thesis: what the acceleration limits bound. `chair` (default): the chair's
    /// own forward and angular accelerations, |v̇| ≤ ā_max and |ω̇| ≤ α_max, what a passenger
    /// feels. `point_p`: the thesis's per-axis box on P (eq. 5.51), which lets the chair
    /// reach ā_max·√2 and swing its heading at several rad/s². One of `chair`, `point_p`.
    pub acceleration_limits: AccelerationLimits,
    /// State weight q, Q = q I (eq. 5.16, 6.2). Range (0, 1e6].
    pub q: f64,
    /// Input weight r, R = r I (eq. 5.16, 6.2). Range (0, 1e6].
    pub r: f64,
    /// Terminal weight s, S = s I (eq. 5.16, 6.3, 6.7: 9.67). Range (0, 1e6].
    pub s: f64,
    /// Deviation from the thesis: penalise `‖u − u_ref‖²_R` (u_ref the trajectory's velocity
    /// at each step) instead of `‖u‖²_R` in eq. 5.16. With `‖u‖²_R` the optimum trades speed
    /// for error: P cuts inside curves (8 cm on a 2 m radius at 0.4 m/s) and stops early.
    /// `false` gives the thesis cost.
    pub track_reference_velocity: bool,
    /// Weight s_p of each pedestrian's personal-space slack u_sl_p (eq. 5.69, 6.13). Range
    /// (0, 1e12].
    pub s_p: f64,
    /// Deviation from the thesis (soft r_c): weight of the virtual-box slack σ_j ≥ 0 of each
    /// pedestrian, per metre, linear, `h·C ≤ l − Δl (1 − u_sl_p) + σ_j`. An exact penalty:
    /// whenever the thesis's QP is feasible with multipliers below s_c its solution is
    /// unchanged; otherwise (a pedestrian already inside the hard margin, or closing faster
    /// than the wheel and acceleration limits allow) the QP still solves, the chair evades as
    /// well as it can and the step reports `Relaxed`, instead of braking blindly. 1 mm of σ
    /// costs as much as a whole personal-space slack (s_p · 1²). 0 = the thesis's hard
    /// constraint. Range [0, 1e15].
    pub s_c: f64,
    /// Beyond the thesis (soft walls): weight of the slack σ ≥ 0 of each wall row, per metre,
    /// linear, `h·C ≤ l + σ` (the mechanism of [`ControllerParams::s_c`]). With hard wall rows
    /// an infeasible QP — the chair inside the margin still moving towards the wall, or a wall
    /// and a pedestrian squeezing it — brakes blindly along the heading, 0.1–0.4 m into the
    /// wall in `evaluate random:200:1`; a soft wall lets the QP pick the least-bad motion
    /// (slow down and turn away), and the exact penalty keeps the hard solution whenever one
    /// exists. σ > 0 reports `Relaxed`. 0 = hard wall rows. Range [0, 1e15].
    ///
    /// Default 0 (hard walls) for now, measured on `evaluate random:200:1` (full variant):
    /// hard walls 15 wall-contact runs, closest 0.313 m (93 infeasible + 60 failed steps);
    /// s_w = 1e12: 9 runs, closest 0.310 m (4 infeasible, 80 failed: Clarabel hits
    /// `max_iterations` when many wall rows need σ ≈ 0.2 m) but the corridor closed-loop test
    /// then loses r_c (0.726 m) after two failed steps; 1e11: 12 runs, and 1e10: 13 runs, each
    /// with runs where the chair's centre ends inside a wall (the QP trades the wall for the
    /// pedestrians' heavier s_c, s_p). Enable once Clarabel's convergence at 1e12 is fixed.
    pub s_w: f64,
    /// Weight s_a of the two acceleration slacks Δv_sl (eq. 5.69, 6.13). Range (0, 1e12].
    pub s_a: f64,
    /// Extra acceleration ā_sl,max the slacks may add to P's, m/s², with
    /// `acceleration_limits: point_p`; Δv_sl,max = ā_sl,max τ (eq. 5.74–5.75). The thesis's
    /// value is 0.3; the chair's limits have no such slack (a slack that doubles the limit
    /// whenever the tracking cost pays for it is the jerk a passenger feels) but an emergency
    /// braking, `a_brake`. 0 makes P's rows hard. Range [0, 5].
    pub a_sl_max: f64,
    /// Tracking error ε_max above which a replan is requested, m (ch. 2, 6.3). Range (0, 100].
    pub epsilon_max: f64,
    /// Least time between two replan requests, s. Range [0, 600].
    pub replan_cooldown: f64,
    /// A `/replan` call unanswered after this long counts as failed (the last trajectory is
    /// kept), s (node only). Range (0, 600].
    pub replan_timeout: f64,
    /// Distance of the chair's centre C from the trajectory's last point at which the goal
    /// counts as reached (and the chair stops), m; Nav2's goal checker's name and default.
    /// Range (0, 10].
    pub xy_goal_tolerance: f64,
    /// Distance from the goal over which P's reference is shifted ε ahead along the direction
    /// of arrival, so that C, not P, ends at the goal, m; 0 tracks the trajectory as it is
    /// (P at the goal, the thesis). Range [0, 10].
    pub arrival_blend: f64,
    /// At the goal, give way to a pedestrian walking into the waiting chair (within r_c +
    /// `personal_space_floor` over the horizon, at their velocity): the MPC runs again with a
    /// stationary reference beside the person's line, stepping the chair aside and then back;
    /// false stands still, whatever comes.
    pub yield_at_goal: bool,
    /// Beyond the thesis: solves the QP again this many times, its rows and steering cost
    /// linearised at headings nearer the last solution's (rather than the previous tick's
    /// solution, shifted), so that they hold at the headings the chair will have. Range
    /// [0, 3].
    pub relinearizations: u32,
    /// Each re-linearisation's step from the inputs the last QP was linearised at towards its
    /// solution (1: the solution itself, where consecutive solves alternate between two).
    /// Range (0, 1].
    pub relinearization_step: f64,
    /// Odometry older than this (step time − odometry stamp) makes the step brake, s. Range
    /// (0, 10].
    pub odom_timeout: f64,
    /// Gain of the personal-space size on the relative speed, σ_x = gain · |v_rel|, s (eq.
    /// 4.16: 3). Range [0, 20].
    pub personal_space_gain: f64,
    /// Ratio σ_y / σ_x in front of a moving pedestrian (eq. 4.17: 1.5). Range [1, 10].
    pub personal_space_front_ratio: f64,
    /// Floor of σ_x, m, measured from the pedestrian's centre, so that a standing pedestrian
    /// still gets room (Hall's intimate distance 0.45 m). Range [0, 5].
    pub personal_space_floor: f64,
    /// Deviation from the thesis: a pedestrian whose predicted centre distance to C is below
    /// r_c + this margin gets a separating half-plane even when the relative velocity lies
    /// outside the collision cone, m. 0 disables it (thesis behaviour). Range [0, 5].
    pub proximity_margin: f64,
    /// Beyond the thesis: added to r_c = r_wc + pedestrian radius in the pedestrian rows, m:
    /// the error budget of what the rows do not see, perception's estimate of a person's
    /// centre (a few cm, more while two people overlap) and the rows' linearisation at
    /// predicted headings. The MPC holds r_c exactly against the published estimate, so
    /// without it every centimetre of error is a centimetre into r_c. Measured on
    /// `evaluate random:200:1/2/3` (full variant), 0 / 0.03 / 0.05 m: success 596 / 596 / 596,
    /// runs with a contact 34 / 23 / 23, of them the chair's 5 / 2 / 0, wall runs 2 / 0 / 2,
    /// least distance p5 0.70–0.76 / 0.77–0.78 / 0.80–0.81 m, mean time to goal +0.5 s. 0 is
    /// the thesis. Range [0, 0.5].
    pub r_c_margin: f64,
    /// Most pedestrians given constraints (the nearest ones); fixes the QP's largest shape.
    /// Range [0, 64].
    pub max_pedestrians: usize,
    /// Deviation from the thesis: radius around each predicted C within which occupied map
    /// cells give wall half-planes, m. 0 disables walls. Range [0, 10].
    pub wall_radius: f64,
    /// Wall half-planes per horizon step (the nearest directions). Range [0, 16].
    pub wall_constraints_per_step: usize,
    /// Angular sectors around C; at most one wall half-plane (the nearest cell) per sector.
    /// Range [1, 64].
    pub wall_sectors: usize,
    /// Beyond the thesis: margin of the wall planes beyond the contact-free distance (wheelchair
    /// radius + cell half-diagonal from a cell centre), m: while C is farther out the planes
    /// stand this far beyond contact, so a brake starts with room to spare. Range
    /// [0, 1].
    pub wall_margin: f64,
    /// Beyond the thesis: inside the margin band C may be planned this much closer to the wall
    /// than now (never into contact), so that the QP can plan its stop there, m. Range [0, 1].
    pub wall_approach: f64,
    /// Occupancy value (0..=100) from which a map cell counts as occupied. Range [1, 100].
    pub map_occupied_threshold: i8,
    /// A slack above this value marks the solution `Relaxed`. Range (0, 1].
    pub slack_active_threshold: f64,
    /// Every solution is checked against its rows (`A z ≤ b + tol`); a larger violation
    /// (e.g. of a reduced-accuracy `AlmostSolved`) is treated as `Failed`. Range (0, 1].
    pub solution_tolerance: f64,
    /// Interior-point iteration limit of the QP solver. Range [5, 1000].
    pub max_iterations: u32,
    /// Beyond the thesis: the QP solver, `active_set` (a warm-started dual active-set method
    /// exploiting the QP's band structure; Clarabel takes over in the same tick whenever it
    /// does not return a checked solution) or `clarabel` (interior point, the reference). Both
    /// give the same solutions (cross-checked in `tests/active_set_crosscheck.rs`). One of
    /// `active_set`, `clarabel`.
    pub qp_solver: QpSolverKind,
    /// Drive wheel radius R, m (eq. 5.31). Range (0, 2].
    pub wheel_radius: f64,
    /// Wheel separation d, m (eq. 5.31). Range (0, 5].
    pub wheel_separation: f64,
    /// Radius of the circle enclosing the wheelchair, m; enlarges each virtual box (4.2.2).
    /// Range (0, 5].
    pub wheelchair_radius: f64,
    /// Publish `geometry_msgs/TwistStamped` instead of `Twist` on `/cmd_vel`.
    pub stamped_cmd_vel: bool,
    /// Frame of planning and control.
    pub global_frame: String,
    /// Whether `/obstacles` constrain the MPC. `false` is a baseline for evaluations (the
    /// chair tracks its plan blind to people: what the pedestrian constraints are worth);
    /// never on a chair with a person in it.
    pub pedestrian_constraints: bool,
    /// Publish every input on `~/inputs` (`folla_msgs/InputRecord`) so that the run can be
    /// replayed through the same core (`launch_scripts/replay`).
    pub record_inputs: bool,
}

impl Default for ControllerParams {
    fn default() -> Self {
        Self {
            tau: 0.2,
            horizon: 20,
            epsilon: 0.25,
            v_max: 0.6,
            a_max: 0.3,
            alpha_max: 1.2,
            a_brake: 0.6,
            s_omega: 10.0,
            acceleration_limits: AccelerationLimits::Chair,
            q: 1.0,
            r: 1.0,
            s: 9.67,
            track_reference_velocity: true,
            s_p: 1e9,
            s_c: 1e12,
            s_w: 0.0,
            s_a: 1e3,
            a_sl_max: 0.3,
            epsilon_max: 1.0,
            replan_cooldown: 2.0,
            replan_timeout: 5.0,
            xy_goal_tolerance: 0.25,
            arrival_blend: 1.0,
            yield_at_goal: true,
            relinearizations: 1,
            relinearization_step: 0.5,
            odom_timeout: 0.5,
            personal_space_gain: 3.0,
            personal_space_front_ratio: 1.5,
            personal_space_floor: 0.45,
            proximity_margin: 0.3,
            r_c_margin: 0.05,
            max_pedestrians: 20,
            wall_radius: 1.2,
            wall_constraints_per_step: 3,
            wall_sectors: 8,
            wall_margin: 0.05,
            wall_approach: 0.05,
            map_occupied_threshold: 50,
            slack_active_threshold: 1e-4,
            solution_tolerance: 1e-3,
            max_iterations: 100,
            qp_solver: QpSolverKind::ActiveSet,
            wheel_radius: 0.17,
            wheel_separation: 0.56,
            wheelchair_radius: 0.45,
            stamped_cmd_vel: false,
            global_frame: "map".to_string(),
            pedestrian_constraints: true,
            record_inputs: false,
        }
    }
}

impl ControllerParams {
    /// r_c of a pedestrian of `radius` as the pedestrian rows hold it, m: the enlarged virtual
    /// box (eq. 5.3, the pedestrian's radius plus the chair's) and the error budget
    /// `r_c_margin`.
    pub fn r_c(&self, radius: f64) -> f64 {
        radius + self.wheelchair_radius + self.r_c_margin
    }

    /// Largest speed change of P per step and axis, Δv_max = ā_max τ, m/s.
    pub fn delta_v_max(&self) -> f64 {
        self.a_max * self.tau
    }

    /// Largest extra speed change the acceleration slacks allow, Δv_sl,max = ā_sl,max τ (eq.
    /// 5.75), m/s.
    pub fn delta_v_sl_max(&self) -> f64 {
        self.a_sl_max * self.tau
    }

    /// Whether the emergency QP and the harder brake of a failed step exist: with the chair's
    /// limits and a_brake above a_max ([`ControllerParams::a_brake`]).
    pub fn emergency_braking(&self) -> bool {
        self.acceleration_limits == AccelerationLimits::Chair && self.a_brake > self.a_max
    }

    /// Wheel speed limit ω̄_M = v_max / R, rad/s (eq. 5.35).
    pub fn wheel_speed_max(&self) -> f64 {
        self.v_max / self.wheel_radius
    }
}

fn check_count(name: &str, value: usize, lo: usize, hi: usize) -> Result<(), ParamError> {
    if (lo..=hi).contains(&value) {
        Ok(())
    } else {
        Err(ParamError::new(
            name,
            format!("must be within [{lo}, {hi}] (got {value})"),
        ))
    }
}

impl NodeParameters for ControllerParams {
    fn validate(&self) -> Result<(), ParamError> {
        check_range("tau", self.tau, 0.01, 1.0)?;
        check_count("horizon", self.horizon, 2, 60)?;
        check_range("epsilon", self.epsilon, 0.01, 2.0)?;
        check_range("v_max", self.v_max, 1e-6, 5.0)?;
        check_range("a_max", self.a_max, 1e-6, 5.0)?;
        check_range("alpha_max", self.alpha_max, 1e-6, 20.0)?;
        check_range("a_brake", self.a_brake, self.a_max, 5.0)?;
        check_range("s_omega", self.s_omega, 0.0, 1e6)?;
        check_range("q", self.q, 1e-9, 1e6)?;
        check_range("r", self.r, 1e-9, 1e6)?;
        check_range("s", self.s, 1e-9, 1e6)?;
        check_range("s_p", self.s_p, 1e-9, 1e12)?;
        check_range("s_c", self.s_c, 0.0, 1e15)?;
        check_range("s_w", self.s_w, 0.0, 1e15)?;
        check_range("s_a", self.s_a, 1e-9, 1e12)?;
        check_range("a_sl_max", self.a_sl_max, 0.0, 5.0)?;
        check_range("epsilon_max", self.epsilon_max, 1e-6, 100.0)?;
        check_range("replan_cooldown", self.replan_cooldown, 0.0, 600.0)?;
        check_range("replan_timeout", self.replan_timeout, 1e-6, 600.0)?;
        check_range("xy_goal_tolerance", self.xy_goal_tolerance, 1e-6, 10.0)?;
        check_range("arrival_blend", self.arrival_blend, 0.0, 10.0)?;
        check_range("r_c_margin", self.r_c_margin, 0.0, 0.5)?;
        check_range(
            "relinearizations",
            f64::from(self.relinearizations),
            0.0,
            3.0,
        )?;
        check_range("relinearization_step", self.relinearization_step, 1e-3, 1.0)?;
        check_range("odom_timeout", self.odom_timeout, 1e-6, 10.0)?;
        check_range("personal_space_gain", self.personal_space_gain, 0.0, 20.0)?;
        check_range(
            "personal_space_front_ratio",
            self.personal_space_front_ratio,
            1.0,
            10.0,
        )?;
        check_range("personal_space_floor", self.personal_space_floor, 0.0, 5.0)?;
        check_range("proximity_margin", self.proximity_margin, 0.0, 5.0)?;
        check_count("max_pedestrians", self.max_pedestrians, 0, 64)?;
        check_range("wall_radius", self.wall_radius, 0.0, 10.0)?;
        check_count(
            "wall_constraints_per_step",
            self.wall_constraints_per_step,
            0,
            16,
        )?;
        check_count("wall_sectors", self.wall_sectors, 1, 64)?;
        check_range("wall_margin", self.wall_margin, 0.0, 1.0)?;
        check_range("wall_approach", self.wall_approach, 0.0, 1.0)?;
        check_range(
            "map_occupied_threshold",
            f64::from(self.map_occupied_threshold),
            1.0,
            100.0,
        )?;
        check_range(
            "slack_active_threshold",
            self.slack_active_threshold,
            1e-12,
            1.0,
        )?;
        check_range("solution_tolerance", self.solution_tolerance, 1e-12, 1.0)?;
        check_count("max_iterations", self.max_iterations as usize, 5, 1000)?;
        check_range("wheel_radius", self.wheel_radius, 1e-6, 2.0)?;
        check_range("wheel_separation", self.wheel_separation, 1e-6, 5.0)?;
        check_range("wheelchair_radius", self.wheelchair_radius, 1e-6, 5.0)?;
        check_positive("tau", self.tau)?;
        // eq. 6.10: the horizon must be long enough to stop from full speed.
        let t_ph = self.horizon as f64 * self.tau;
        if t_ph <= self.v_max / self.a_max {
            return Err(ParamError::new(
                "horizon",
                format!(
                    "N τ = {t_ph} s must exceed v_max / a_max = {} s (eq. 6.10)",
                    self.v_max / self.a_max
                ),
            ));
        }
        if self.global_frame.is_empty() {
            return Err(ParamError::new("global_frame", "must not be empty"));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_valid_and_match_the_thesis_figures() {
        let p = ControllerParams::default();
        assert!(p.validate().is_ok());
        assert!((p.delta_v_max() - 0.06).abs() < 1e-12);
        // eq. 6.3 with k = −1/(2τ): s = (q + k² r) / (1 − (1 + τ k)²) = 9.67
        let k = -1.0 / (2.0 * p.tau);
        let s = (p.q + k * k * p.r) / (1.0 - (1.0 + p.tau * k).powi(2));
        assert!((s - p.s).abs() < 5e-3, "s = {s}");
    }

    #[test]
    fn validate_names_the_bad_field() {
        let p = ControllerParams {
            epsilon_max: -1.0,
            ..Default::default()
        };
        assert_eq!(p.validate().unwrap_err().name, "epsilon_max");
        let p = ControllerParams {
            horizon: 5,
            ..Default::default()
        };
        assert_eq!(p.validate().unwrap_err().name, "horizon");
    }

    #[test]
    fn qp_solver_takes_the_two_names_only() {
        let p: ControllerParams = serde_yaml_ng::from_str("qp_solver: clarabel").unwrap();
        assert_eq!(p.qp_solver, QpSolverKind::Clarabel);
        let p: ControllerParams = serde_yaml_ng::from_str("qp_solver: active_set").unwrap();
        assert_eq!(p.qp_solver, QpSolverKind::ActiveSet);
        assert!(serde_yaml_ng::from_str::<ControllerParams>("qp_solver: osqp").is_err());
        assert_eq!(
            serde_json::to_value(ControllerParams::default()).unwrap()["qp_solver"],
            "active_set"
        );
    }

    #[test]
    fn unknown_fields_are_refused() {
        let ok: ControllerParams = serde_yaml_ng::from_str("epsilon_max: 0.5").unwrap();
        assert_eq!(ok.epsilon_max, 0.5);
        assert_eq!(ok.tau, 0.2);
        assert!(serde_yaml_ng::from_str::<ControllerParams>("epsilon_mx: 0.5").is_err());
    }
}
