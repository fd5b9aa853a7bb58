//! The planner's parameters: the single place their defaults live.

use folla_types::{check_positive, check_range, NodeParameters, ParamError};
use serde::{Deserialize, Serialize};

/// When the graph is repaired after an obstacle update.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ObstacleRepair {
    /// At each `/obstacles` message (RRTx's updateObstacles).
    Immediate,
    /// At the next plan or growth that reads the graph.
    #[default]
    Deferred,
}

/// Which planner makes the plans.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PlannerKind {
    /// RRTx over the graph rooted at the goal.
    #[default]
    Rrtx,
    /// The straight segment from point P to the goal (a baseline).
    StraightLine,
}

/// Parameters of the `/global_planner` node (ROS YAML `global_planner: {ros__parameters:
/// {...}}`, flat snake_case names). `Default` is the only place defaults are written.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PlannerParams {
    /// Frame of goals, obstacles and the published plan (REP-105). Must be `"map"`.
    pub global_frame: String,
    /// γ of the shrinking ball `r = min(γ (log|V|/|V|)^(1/2), δ)` (eq. 3.4 with the exponent
    /// restored), m. Otte & Frazzoli require γ > 2 (1 + 1/d)^(1/d) (μ(X_free)/ζ_d)^(1/d),
    /// ≈ 13.8 for a 10 × 10 m room. Range (0, 100].
    pub gamma: f64,
    /// δ: the largest ball radius and the saturation distance of a new sample, m. Range (0, 10].
    pub delta: f64,
    /// ε of eq. 3.6: consistency tolerance (`g − lmc > ε` means inconsistent), m.
    /// Range [0, 1]. (Named apart from `epsilon`, which is the controller's ε.)
    pub consistency_epsilon: f64,
    /// ε of the controller (section 4.1): the trajectory is planned for point P, ε ahead of
    /// the wheel axle along the heading (P = C + ε (cos θ, sin θ)), because P is the point the
    /// MPC tracks. Must equal `/mpc_controller`'s `epsilon`, m. Range [0, 2].
    pub epsilon: f64,
    /// Pedestrian prediction window of section 3.1.3 (constant velocity), s. Range [0, 30].
    pub prediction_horizon: f64,
    /// Floor on d_pr in eq. 3.9 `d ← d (1 + 1/d_pr)`, so an intersection at the pedestrian
    /// does not give an infinite cost, m. Range (0, 10].
    pub d_pr_min: f64,
    /// Cruise speed of the trapezoidal velocity profile (section 3.2), m/s. Range (0, 2].
    pub cruise_speed: f64,
    /// Acceleration (and deceleration) limit of the profile, m/s². Range (0, 5].
    pub acceleration: f64,
    /// τ: sampling period of the published trajectory (the controller's period), s.
    /// Range [0.01, 1].
    pub tau: f64,
    /// Graph-growth budget per planner cycle (RRTx main-loop iterations), count.
    /// Range [1, 1 000 000].
    pub iterations_per_cycle: u32,
    /// Iterations grown right after a new goal, before the first plan is published, count.
    /// 3000 iterations of a 10 × 10 m room (≈ 2 500 nodes once obstacle samples are refused)
    /// give a path within a few % of the final one in ≈ 50 ms. Range [0, 1 000 000].
    pub initial_iterations: u32,
    /// Most graph nodes background growth ([`crate::Planner::grow_cycle`],
    /// [`crate::Planner::grow_initial`]) adds; beyond it the graph stops growing (explicit
    /// [`crate::Planner::grow`] calls are not capped). Why a cap: an obstacle update touches
    /// every edge near a pedestrian's predicted area, and edge count grows with nodes
    /// (≈ 40 ms CPU per 10-pedestrian update at 10 000 nodes, γ = 15), while the room "fills
    /// up": 3 000 nodes in a 10 × 10 m room is a node every ≈ 0.18 m, finer than the
    /// wheelchair's 0.45 m radius, so paths hardly improve past it. Count, range [2, 1 000 000].
    pub max_nodes: u32,
    /// Period of the node's background cycle, s of node time: without an `/obstacles` message
    /// for this long, a cycle grows the graph alone (`iterations_per_cycle`). Range [0.01, 1].
    pub cycle_period: f64,
    /// When an `/obstacles` message repairs the graph: `deferred` (the default: at the next
    /// plan, or at the next growth while the graph is below `max_nodes`; several messages
    /// cost one repair — see [`crate::Planner::defer_obstacles`]) or `immediate` (at each
    /// message, as RRTx's updateObstacles). Plans see the same pedestrians either way (the
    /// same costs up to `consistency_epsilon`); deferred costs one repair per plan instead
    /// of one per `/obstacles` (15 Hz), measured on thesis Sim 3: the same run, plan time
    /// 7–16 ms instead of 0.1 ms, the planner's CPU time about 15× lower.
    pub obstacle_repair: ObstacleRepair,
    /// Which planner answers: `rrtx` (the thesis' global planner) or `straight_line` (the
    /// baseline of the evaluation: the trapezoidal profile along the straight segment from
    /// point P to the goal, walls and pedestrians ignored; no graph is grown).
    pub planner: PlannerKind,
    /// Publish every input the node handles on `~/inputs` (folla_msgs/InputRecord), so a
    /// recorded run can be replayed through the same core and compared bit for bit.
    pub record_inputs: bool,
    /// Radius of the circle enclosing the wheelchair: static obstacles are inflated by it and
    /// each pedestrian's virtual box is enlarged by it, m. Range [0, 2].
    pub wheelchair_radius: f64,
    /// Clearance cost at the wheelchair radius from a wall: an edge's cost per metre there is
    /// `1 + wall_cost_weight`, decaying as Nav2's inflation layer does
    /// (`exp(−wall_cost_scaling_factor · (d − wheelchair_radius))`, d the distance to the
    /// nearest wall) and 0 from `wall_inflation_radius` on. It only makes paths keep away
    /// from walls where the room allows; the wheelchair radius alone rules edges out. 0 turns
    /// it off. Dimensionless, range [0, 100].
    pub wall_cost_weight: f64,
    /// k of the clearance cost's decay (Nav2's `cost_scaling_factor`), 1/m: the cost falls by
    /// e every 1/k beyond the wheelchair radius. Range (0, 100].
    pub wall_cost_scaling_factor: f64,
    /// Distance from a wall beyond which the clearance cost is 0 (Nav2's
    /// `inflation_radius`), m; at or below `wheelchair_radius` the cost is off. Range [0, 10].
    pub wall_inflation_radius: f64,
    /// Hysteresis of a replan whose best route passes a pedestrian on the other side than
    /// the current route: it is taken only when its cost times `1 + side_switch_margin` is
    /// below that of the best way that keeps the current side (the current route from the
    /// wheelchair, or its start and the tree's way around whoever now blocks it; costs of
    /// now), or when no way keeps that side; otherwise that way is taken. 0 takes the
    /// cheapest route always (the thesis). Dimensionless, range [0, 10].
    pub side_switch_margin: f64,
    /// A pedestrian counts for the side of a route when one of the two routes compared
    /// passes within this distance of the segment from their position to their predicted
    /// position at the end of `prediction_horizon`, m. Range [0, 20].
    pub side_distance: f64,
    /// Occupancy value (0..=100) at or above which a `/map` cell is an obstacle.
    pub occupied_threshold: i32,
    /// Whether unknown `/map` cells (−1) count as obstacles.
    pub unknown_is_occupied: bool,
    /// Radius within which the wheelchair's actual position is joined to the tree on a
    /// replan (at least the current ball radius is always used), m. Range (0, 10].
    pub join_radius: f64,
    /// Seed of the sampler (ChaCha8); the same seed and inputs give the same graph.
    pub seed: u64,
    /// A goal inside a static obstacle inflated by the wheelchair radius is moved to the
    /// nearest point the wheelchair fits within this distance (with a warning naming both
    /// points), as Nav2's planners do; beyond it the goal is refused. 0 refuses every such
    /// goal, m. Range [0, 5].
    pub goal_tolerance: f64,
    /// `navigate_to_pose` succeeds when the chair's centre is within this distance of the
    /// goal; keep equal to `/mpc_controller`'s `xy_goal_tolerance`, m. Range (0, 5].
    pub xy_goal_tolerance: f64,
    /// A `navigate_to_pose` goal not reached after this long is aborted (timeout) and the
    /// chair held, s. Range (0, 86400].
    pub navigation_timeout: f64,
    /// A `navigate_to_pose` goal for which no path was found this long after it was accepted
    /// is aborted (no path) and the chair held, s. Range (0, 3600].
    pub no_path_timeout: f64,
}

impl Default for PlannerParams {
    fn default() -> Self {
        Self {
            global_frame: "map".to_string(),
            gamma: 15.0,
            delta: 1.0,
            consistency_epsilon: 0.01,
            epsilon: 0.25,
            prediction_horizon: 3.0,
            d_pr_min: 0.1,
            cruise_speed: 0.5,
            acceleration: 0.25,
            tau: 0.2,
            iterations_per_cycle: 500,
            initial_iterations: 3000,
            max_nodes: 3000,
            cycle_period: 0.1,
            obstacle_repair: ObstacleRepair::Deferred,
            planner: PlannerKind::Rrtx,
            record_inputs: false,
            wheelchair_radius: 0.45,
            wall_cost_weight: 1.0,
            wall_cost_scaling_factor: 3.0,
            wall_inflation_radius: 1.2,
            side_switch_margin: 0.2,
            side_distance: 1.5,
            occupied_threshold: 50,
            unknown_is_occupied: true,
            join_radius: 1.0,
            seed: 1,
            goal_tolerance: 0.5,
            xy_goal_tolerance: 0.25,
            navigation_timeout: 600.0,
            no_path_timeout: 10.0,
        }
    }
}

impl NodeParameters for PlannerParams {
    fn validate(&self) -> Result<(), ParamError> {
        if self.global_frame != "map" {
            return Err(ParamError::new(
                "global_frame",
                format!("must be \"map\" (got {:?})", self.global_frame),
            ));
        }
        check_range("gamma", self.gamma, f64::MIN_POSITIVE, 100.0)?;
        check_range("delta", self.delta, f64::MIN_POSITIVE, 10.0)?;
        check_range("consistency_epsilon", self.consistency_epsilon, 0.0, 1.0)?;
        check_range("epsilon", self.epsilon, 0.0, 2.0)?;
        check_range("prediction_horizon", self.prediction_horizon, 0.0, 30.0)?;
        check_range("d_pr_min", self.d_pr_min, f64::MIN_POSITIVE, 10.0)?;
        check_range("cruise_speed", self.cruise_speed, f64::MIN_POSITIVE, 2.0)?;
        check_range("acceleration", self.acceleration, f64::MIN_POSITIVE, 5.0)?;
        check_range("tau", self.tau, 0.01, 1.0)?;
        check_range("wheelchair_radius", self.wheelchair_radius, 0.0, 2.0)?;
        check_positive("join_radius", self.join_radius)?;
        check_range("join_radius", self.join_radius, 0.0, 10.0)?;
        check_range("goal_tolerance", self.goal_tolerance, 0.0, 5.0)?;
        check_range(
            "xy_goal_tolerance",
            self.xy_goal_tolerance,
            f64::MIN_POSITIVE,
            5.0,
        )?;
        check_range(
            "navigation_timeout",
            self.navigation_timeout,
            f64::MIN_POSITIVE,
            86400.0,
        )?;
        check_range(
            "no_path_timeout",
            self.no_path_timeout,
            f64::MIN_POSITIVE,
            3600.0,
        )?;
        check_range("wall_cost_weight", self.wall_cost_weight, 0.0, 100.0)?;
        check_range(
            "wall_cost_scaling_factor",
            self.wall_cost_scaling_factor,
            f64::MIN_POSITIVE,
            100.0,
        )?;
        check_range(
            "wall_inflation_radius",
            self.wall_inflation_radius,
            0.0,
            10.0,
        )?;
        check_range("side_switch_margin", self.side_switch_margin, 0.0, 10.0)?;
        check_range("side_distance", self.side_distance, 0.0, 20.0)?;
        if !(1..=1_000_000).contains(&self.iterations_per_cycle) {
            return Err(ParamError::new(
                "iterations_per_cycle",
                format!(
                    "must be within [1, 1000000] (got {})",
                    self.iterations_per_cycle
                ),
            ));
        }
        check_range("cycle_period", self.cycle_period, 0.01, 1.0)?;
        if self.initial_iterations > 1_000_000 {
            return Err(ParamError::new(
                "initial_iterations",
                format!(
                    "must be within [0, 1000000] (got {})",
                    self.initial_iterations
                ),
            ));
        }
        if !(2..=1_000_000).contains(&self.max_nodes) {
            return Err(ParamError::new(
                "max_nodes",
                format!("must be within [2, 1000000] (got {})", self.max_nodes),
            ));
        }
        if !(0..=100).contains(&self.occupied_threshold) {
            return Err(ParamError::new(
                "occupied_threshold",
                format!("must be within [0, 100] (got {})", self.occupied_threshold),
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_valid_and_follow_the_thesis_figures() {
        let p = PlannerParams::default();
        assert!(p.validate().is_ok());
        assert_eq!(p.cruise_speed, 0.5);
        assert_eq!(p.acceleration, 0.25);
        assert_eq!(p.tau, 0.2);
        assert_eq!(p.wheelchair_radius, 0.45);
    }

    #[test]
    fn validate_names_the_bad_field() {
        let p = PlannerParams {
            tau: 0.0,
            ..Default::default()
        };
        assert_eq!(p.validate().unwrap_err().name, "tau");
        let p = PlannerParams {
            global_frame: "odom".into(),
            ..Default::default()
        };
        assert_eq!(p.validate().unwrap_err().name, "global_frame");
        let p = PlannerParams {
            occupied_threshold: 101,
            ..Default::default()
        };
        assert_eq!(p.validate().unwrap_err().name, "occupied_threshold");
    }
}
