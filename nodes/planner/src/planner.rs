//! The planner the node (and the headless runner) drives: a map, a goal, pedestrians, a
//! growing RRTx graph, and replans that return a time-stamped trajectory.

use crate::collision::{Capsule, InflatedGrid, InflatedWorld, StaticMap};
use crate::error::{GoalRefused, PlannerError};
use crate::params::PlannerParams;
use crate::rrtx::{
    GrowReport, ObstacleUpdateReport, PedestrianShape, Rrtx, RrtxStats, DUPLICATE_TOLERANCE,
};
use crate::tvp::{time_law, Profile, TvpLimits};
use folla_types::{GridMap, NodeParameters, Obstacle, Trajectory, Vec2, World};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

pub use crate::rrtx::PathFailure;

/// A successful replan.
#[derive(Debug, Clone, PartialEq)]
pub struct PlannedPath {
    /// The time law along the path, sampled at τ from the replan time.
    pub trajectory: Trajectory,
    /// Waypoints: the wheelchair's position, the tree nodes, the goal.
    pub waypoints: Vec<Vec2>,
    /// Geometric length, m.
    pub length: f64,
    /// Sum of edge costs (pedestrian-inflated lengths), m.
    pub cost: f64,
    /// The speed profile (duration, peak speed, whether it is triangular or had to brake
    /// harder than the limit).
    pub profile: Profile,
    /// How this route relates to the previous plan's (the side hysteresis).
    pub route: RouteChoice,
}

/// How a plan's route relates to the previous plan's, on the sides of the pedestrians near
/// them ([`crate::side`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RouteChoice {
    /// No previous route for this goal (the first plan, or the straight-line baseline).
    First,
    /// The tree's best route passes every pedestrian near it on the previous route's side.
    SameSide,
    /// The tree's best route passes someone on the other side and is not cheaper than the
    /// previous route by the margin: the previous route is kept.
    Kept,
    /// The route changed side: cheaper than the previous one by the margin, or the previous
    /// one is blocked.
    ChangedSide,
}

impl RouteChoice {
    pub fn as_str(self) -> &'static str {
        match self {
            RouteChoice::First => "first",
            RouteChoice::SameSide => "same_side",
            RouteChoice::Kept => "kept",
            RouteChoice::ChangedSide => "changed_side",
        }
    }
}

/// Why there is no path (a normal outcome, not a fault).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NoPathReason {
    /// No tree node is joinable from the wheelchair by a collision-free edge.
    NoNodeInReach,
    /// The joinable nodes are cut off from the goal (e.g. pedestrians block every way).
    GoalUnreachable,
    /// The tree was inconsistent at extraction (reported, never expected).
    BrokenTree,
}

impl std::fmt::Display for NoPathReason {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            NoPathReason::NoNodeInReach => "no tree node is reachable from the wheelchair",
            NoPathReason::GoalUnreachable => "the goal is unreachable from the wheelchair",
            NoPathReason::BrokenTree => "the tree was inconsistent",
        })
    }
}

/// Outcome of [`Planner::plan`].
#[derive(Debug, Clone, PartialEq)]
pub enum PlanOutcome {
    Found(PlannedPath),
    NoPath {
        reason: NoPathReason,
    },
    /// The wheelchair's position is inside a static obstacle (inflated).
    StartBlocked {
        position: Vec2,
    },
    /// No goal has been set.
    NoGoal,
}

impl PlanOutcome {
    /// One line for a log or the `/replan` response's `message`.
    pub fn message(&self) -> String {
        match self {
            PlanOutcome::Found(p) => format!(
                "path of {:.2} m, {} poses, {:.1} s",
                p.length,
                p.trajectory.points().len(),
                p.profile.duration
            ),
            PlanOutcome::NoPath { reason } => format!("no path: {reason}"),
            PlanOutcome::StartBlocked { position } => format!(
                "start ({:.2}, {:.2}) is inside an obstacle",
                position.x, position.y
            ),
            PlanOutcome::NoGoal => "no goal set".to_string(),
        }
    }
}

/// What `~/markers` draws, as plain data.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Markers {
    /// Tree edges (child, parent).
    pub tree_edges: Vec<(Vec2, Vec2)>,
    /// Each pedestrian's current enlarged virtual box (centre, radius).
    pub virtual_boxes: Vec<(Vec2, f64)>,
    /// Each pedestrian's predicted area over the prediction horizon.
    pub predicted_areas: Vec<Capsule>,
    /// Waypoints of the last path found.
    pub path: Vec<Vec2>,
    /// The goal.
    pub goal: Option<Vec2>,
}

/// The global planner.
#[derive(Debug, Clone)]
pub struct Planner {
    params: PlannerParams,
    map: StaticMap,
    peds: Vec<PedestrianShape>,
    rrtx: Option<Rrtx>,
    rng: Option<ChaCha8Rng>,
    last_path: Vec<Vec2>,
    /// True when `peds` holds pedestrians given by [`Planner::defer_obstacles`] that the
    /// RRTx graph has not seen yet.
    peds_pending: bool,
    /// The goal given to the last accepted [`Planner::set_goal`].
    requested_goal: Option<Vec2>,
    /// The graph nodes (v_bot … goal) of the last route planned for the current goal.
    route: Vec<crate::rrtx::NodeId>,
    /// Plans for the current goal whose route changed side ([`RouteChoice::ChangedSide`]).
    side_changes: u32,
}

impl Planner {
    /// Headless: static obstacles from a scenario world (exact inflated geometry).
    pub fn from_world(params: PlannerParams, world: World) -> Result<Self, PlannerError> {
        let world = World::new(world.bounds, world.obstacles)?;
        let r = params.wheelchair_radius;
        Self::new(params, StaticMap::World(InflatedWorld::new(world, r)))
    }

    /// From a validated occupancy grid, inflated by the wheelchair radius.
    pub fn from_grid(params: PlannerParams, map: &GridMap) -> Result<Self, PlannerError> {
        params.validate()?;
        let grid = InflatedGrid::new(
            map,
            params.wheelchair_radius,
            params.occupied_threshold as i8,
            params.unknown_is_occupied,
        );
        Self::new(params, StaticMap::Grid(grid))
    }

    /// From the raw fields of a `/map` message; a malformed map (zero resolution, data size
    /// not width × height, …) is refused with [`PlannerError::Map`].
    pub fn from_occupancy(
        params: PlannerParams,
        resolution: f64,
        width: u32,
        height: u32,
        origin: Vec2,
        data: Vec<i8>,
    ) -> Result<Self, PlannerError> {
        let map = GridMap::new(resolution, width, height, origin, data)?;
        Self::from_grid(params, &map)
    }

    fn new(params: PlannerParams, map: StaticMap) -> Result<Self, PlannerError> {
        params.validate()?;
        let rng = ChaCha8Rng::seed_from_u64(params.seed);
        Ok(Self {
            params,
            map,
            peds: Vec::new(),
            rrtx: None,
            rng: Some(rng),
            last_path: Vec::new(),
            peds_pending: false,
            requested_goal: None,
            route: Vec::new(),
            side_changes: 0,
        })
    }

    pub fn params(&self) -> &PlannerParams {
        &self.params
    }

    pub fn static_map(&self) -> &StaticMap {
        &self.map
    }

    /// The RRTx state (None before the first goal). After [`Planner::defer_obstacles`] it
    /// holds the pedestrians applied last until the next repair ([`Planner::obstacles_pending`]).
    pub fn rrtx(&self) -> Option<&Rrtx> {
        self.rrtx.as_ref()
    }

    pub fn goal(&self) -> Option<Vec2> {
        self.rrtx.as_ref().map(|r| r.goal_position())
    }

    pub fn stats(&self) -> Option<RrtxStats> {
        self.rrtx.as_ref().map(|r| r.stats())
    }

    /// Where a requested goal goes, without setting it: the goal itself when the wheelchair
    /// fits there, else the nearest point it fits within `goal_tolerance` (the convention of
    /// Nav2's planners: a goal a few centimetres inside the inflated walls — an occupancy
    /// grid's rounding, a click in RViz — is still a goal); refused beyond that.
    pub fn place_goal(&self, goal: Vec2) -> Result<Vec2, GoalRefused> {
        let (x, y) = (goal.x, goal.y);
        if !(x.is_finite() && y.is_finite()) {
            return Err(GoalRefused::NotFinite { x, y });
        }
        if !self.map.contains(goal) {
            return Err(GoalRefused::OutsideMap { x, y });
        }
        if self.map.point_free(goal) {
            return Ok(goal);
        }
        let tolerance = self.params.goal_tolerance;
        nearest_free_point(goal, tolerance, |p| self.map.point_free(p))
            .ok_or(GoalRefused::InObstacle { x, y, tolerance })
    }

    /// A goal given in `frame`; refused unless `frame` is the global frame. Returns where the
    /// goal was placed (see [`Planner::place_goal`]).
    pub fn set_goal_in_frame(&mut self, frame: &str, goal: Vec2) -> Result<Vec2, PlannerError> {
        if frame != self.params.global_frame {
            return Err(GoalRefused::WrongFrame {
                got: frame.to_string(),
                expected: self.params.global_frame.clone(),
            }
            .into());
        }
        self.set_goal(goal)
    }

    /// A new goal re-roots the tree: the graph is rebuilt with the goal as root, re-inserting
    /// the previous graph's node positions (nearest to the new goal first, two passes) so the
    /// new tree is as dense as the old one at once. The tree's root is where
    /// [`Planner::place_goal`] puts the goal, which is returned. Refused (previous goal kept)
    /// when the goal is not finite, outside the map, or inside an inflated static obstacle
    /// farther than `goal_tolerance` from a point the wheelchair fits.
    pub fn set_goal(&mut self, requested: Vec2) -> Result<Vec2, PlannerError> {
        let goal = self.place_goal(requested)?;
        let (old_positions, rng) = match self.rrtx.take() {
            Some(old) => {
                let pos: Vec<Vec2> = old.positions().collect();
                (pos, old.into_rng())
            }
            None => (
                Vec::new(),
                self.rng
                    .take()
                    .unwrap_or_else(|| ChaCha8Rng::seed_from_u64(self.params.seed)),
            ),
        };
        let mut rrtx = Rrtx::new(
            self.params.clone(),
            self.map.clone(),
            goal,
            self.peds.clone(),
            rng,
        );
        let mut order: Vec<(f64, usize)> = old_positions
            .iter()
            .enumerate()
            .map(|(i, p)| ((p - goal).norm(), i))
            .collect();
        order.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        let mut retry = Vec::new();
        for &(_, i) in &order {
            if !rrtx.replay(old_positions[i]) {
                retry.push(i);
            }
        }
        for i in retry {
            rrtx.replay(old_positions[i]);
        }
        self.rrtx = Some(rrtx);
        self.peds_pending = false; // the new graph was built with the current pedestrians
        self.last_path.clear();
        // Node ids belong to the old graph, and a new goal is a new route anyway.
        self.route.clear();
        self.side_changes = 0;
        self.requested_goal = Some(requested);
        Ok(goal)
    }

    /// Plans since the current goal was set whose route passed a pedestrian on the other
    /// side than the plan before ([`RouteChoice::ChangedSide`]).
    pub fn side_changes(&self) -> u32 {
        self.side_changes
    }

    /// The goal as last requested (before [`Planner::place_goal`] moved it, if it did).
    pub fn requested_goal(&self) -> Option<Vec2> {
        self.requested_goal
    }

    /// Replaces the pedestrians (the whole `/obstacles` list). Each is validated (finite,
    /// radius ≥ 0) and ids must be unique; a bad list is refused whole and nothing changes.
    /// The graph is repaired at once (updateObstacles), as the node does for every message.
    pub fn update_obstacles(
        &mut self,
        obstacles: &[Obstacle],
    ) -> Result<ObstacleUpdateReport, PlannerError> {
        self.defer_obstacles(obstacles)?;
        Ok(self.flush_obstacles())
    }

    /// Like [`Planner::update_obstacles`] (same validation, same refusal of a bad list), but
    /// the graph repair is postponed to the next call that needs a consistent graph:
    /// [`Planner::plan`], a growing [`Planner::grow`] (and so `grow_cycle`/`grow_initial`
    /// while below `max_nodes`) or [`Planner::flush_obstacles`]. Several deferred lists in a
    /// row cost one repair, from the graph's last pedestrians straight to the newest ones.
    ///
    /// Deviation from the thesis: RRTx repairs the tree at every obstacle update. The
    /// headless runner (which must run ≥ 50× faster than real time) uses this instead: once
    /// the graph is full, nothing reads the tree between two plans, so the repair at the
    /// plan gives a tree consistent with the same pedestrians (its cost-to-goal values are
    /// the same up to `consistency_epsilon`; among equal-cost parents the choice may differ
    /// from the one the per-message repairs would have made).
    pub fn defer_obstacles(&mut self, obstacles: &[Obstacle]) -> Result<(), PlannerError> {
        let mut ids = Vec::with_capacity(obstacles.len());
        for o in obstacles {
            o.validate()?;
            ids.push(o.id);
        }
        ids.sort_unstable();
        if let Some(w) = ids.windows(2).find(|w| w[0] == w[1]) {
            return Err(PlannerError::DuplicateObstacleId(w[0]));
        }
        let (r, h) = (
            self.params.wheelchair_radius,
            self.params.prediction_horizon,
        );
        self.peds = obstacles
            .iter()
            .map(|o| PedestrianShape::new(o, r, h))
            .collect();
        self.peds.sort_by_key(|p| p.id);
        self.peds_pending = self.rrtx.is_some();
        Ok(())
    }

    /// True when pedestrians given by [`Planner::defer_obstacles`] await the graph repair.
    pub fn obstacles_pending(&self) -> bool {
        self.peds_pending
    }

    /// Applies the pedestrians deferred by [`Planner::defer_obstacles`] to the graph
    /// (updateObstacles); does nothing (an empty report) when none are pending.
    pub fn flush_obstacles(&mut self) -> ObstacleUpdateReport {
        if !std::mem::take(&mut self.peds_pending) {
            return ObstacleUpdateReport::default();
        }
        match self.rrtx.as_mut() {
            Some(rrtx) => rrtx.update_pedestrians(self.peds.clone()),
            None => ObstacleUpdateReport::default(),
        }
    }

    /// Grows the graph by `iterations` RRTx iterations (nothing before the first goal).
    pub fn grow(&mut self, iterations: u32) -> GrowReport {
        if iterations > 0 {
            // New samples are joined with the current edge costs.
            self.flush_obstacles();
        }
        match self.rrtx.as_mut() {
            Some(r) => r.grow(iterations),
            None => GrowReport::default(),
        }
    }

    /// Background growth: the per-cycle budget `iterations_per_cycle`, stopping once the
    /// graph has `max_nodes` nodes (see [`PlannerParams::max_nodes`]).
    pub fn grow_cycle(&mut self) -> GrowReport {
        self.grow_capped(self.params.iterations_per_cycle)
    }

    /// The budget grown after a new goal, before the first plan: `initial_iterations`,
    /// capped at `max_nodes` nodes. The node and the headless runner both call this.
    pub fn grow_initial(&mut self) -> GrowReport {
        self.grow_capped(self.params.initial_iterations)
    }

    /// Whether background growth has reached `max_nodes`.
    pub fn is_full(&self) -> bool {
        self.rrtx
            .as_ref()
            .is_some_and(|r| r.stats().nodes >= self.params.max_nodes as usize)
    }

    /// Up to `iterations` iterations, stopping at `max_nodes` nodes (an iteration adds at
    /// most one node, so the cap is exact). The node calls this in small chunks between
    /// messages to honour its wall-clock cap per cycle.
    pub fn grow_capped(&mut self, iterations: u32) -> GrowReport {
        let mut total = GrowReport::default();
        let mut left = iterations;
        let cap = self.params.max_nodes as usize;
        while left > 0 {
            let nodes = self.stats().map_or(cap, |s| s.nodes);
            if nodes >= cap {
                break;
            }
            let n = left.min(u32::try_from(cap - nodes).unwrap_or(u32::MAX));
            let r = self.grow(n);
            total.iterations += r.iterations;
            total.added += r.added;
            total.in_obstacle += r.in_obstacle;
            total.no_parent += r.no_parent;
            total.duplicate += r.duplicate;
            left -= n;
        }
        total
    }

    /// Replan: joins the wheelchair's actual position to the tree (v_bot), repairs the tree
    /// until v_bot is consistent, follows parents to the goal, and applies the time law from
    /// the current speed `speed` (m/s, along the path) at time `t_now` (s).
    pub fn plan(
        &mut self,
        t_now: f64,
        position: Vec2,
        speed: f64,
    ) -> Result<PlanOutcome, PlannerError> {
        if !t_now.is_finite() {
            return Err(PlannerError::NonFiniteInput { what: "time" });
        }
        if !(position.x.is_finite() && position.y.is_finite()) {
            return Err(PlannerError::NonFiniteInput { what: "position" });
        }
        if !speed.is_finite() {
            return Err(PlannerError::NonFiniteInput { what: "speed" });
        }
        self.flush_obstacles();
        let Some(rrtx) = self.rrtx.as_mut() else {
            return Ok(PlanOutcome::NoGoal);
        };
        if !self.map.point_free(position) {
            return Ok(PlanOutcome::StartBlocked { position });
        }
        let goal = rrtx.goal_position();
        let path = if (goal - position).norm() < DUPLICATE_TOLERANCE {
            crate::rrtx::TreePath {
                waypoints: vec![position],
                nodes: vec![rrtx.goal()],
                cost: 0.0,
                length: 0.0,
            }
        } else {
            let Some(join) = rrtx.update_robot(position) else {
                return Ok(PlanOutcome::NoPath {
                    reason: NoPathReason::NoNodeInReach,
                });
            };
            match rrtx.tree_path(position, join) {
                Ok(p) => p,
                Err(PathFailure::GoalUnreachable) | Err(PathFailure::NoNodeInReach) => {
                    return Ok(PlanOutcome::NoPath {
                        reason: NoPathReason::GoalUnreachable,
                    })
                }
                Err(PathFailure::BrokenTree) => {
                    tracing::warn!("planner: tree walk from v_bot did not reach the goal");
                    return Ok(PlanOutcome::NoPath {
                        reason: NoPathReason::BrokenTree,
                    });
                }
            }
        };
        let (path, route) = self.choose_route(position, path);
        let lim = TvpLimits {
            cruise_speed: self.params.cruise_speed,
            acceleration: self.params.acceleration,
        };
        let timed = time_law(&path.waypoints, t_now, speed, lim, self.params.tau)?;
        self.last_path = path.waypoints.clone();
        self.route = path.nodes;
        Ok(PlanOutcome::Found(PlannedPath {
            trajectory: timed.trajectory,
            waypoints: path.waypoints,
            length: path.length,
            cost: path.cost,
            profile: timed.profile,
            route,
        }))
    }

    /// The side hysteresis: the tree's best route `fresh` from `position`, unless it passes a
    /// pedestrian near it on the other side than the previous route and is not cheaper than
    /// that route (continued from `position`, costed now) by `side_switch_margin`; then the
    /// previous route. RRTx's tree stays as it is either way: a kept route is a choice among
    /// routes, the tree still holds every node's best cost-to-goal.
    fn choose_route(
        &mut self,
        position: Vec2,
        fresh: crate::rrtx::TreePath,
    ) -> (crate::rrtx::TreePath, RouteChoice) {
        let Some(rrtx) = self.rrtx.as_ref() else {
            return (fresh, RouteChoice::First);
        };
        if self.route.is_empty() || fresh.waypoints.len() < 2 {
            return (fresh, RouteChoice::First);
        }
        let kept = rrtx.route_from(position, &self.route);
        // Without a way onto the previous route its shape still says which side it took.
        let previous = kept.as_ref().map_or_else(
            || route_shape(rrtx, position, &self.route),
            |k| k.waypoints.clone(),
        );
        let peds = rrtx.pedestrians();
        if !crate::side::sides_differ(&fresh.waypoints, &previous, peds, self.params.side_distance)
        {
            return (fresh, RouteChoice::SameSide);
        }
        // The cheapest way on the previous route's side (the previous route itself, or its
        // start and the tree's way around whoever now blocks it).
        let (distance, margin) = (self.params.side_distance, self.params.side_switch_margin);
        let kept = rrtx.continue_route(position, &self.route, |w| {
            !crate::side::sides_differ(w, &previous, peds, distance)
        });
        tracing::debug!(
            "planner: the best route changes side: cost {:.3} against {} on the current side",
            fresh.cost,
            kept.as_ref()
                .map_or("none".to_string(), |k| format!("{:.3}", k.cost))
        );
        match kept {
            Some(k) if !clearly_better(fresh.cost, k.cost, margin) => (k, RouteChoice::Kept),
            _ => {
                self.side_changes += 1;
                (fresh, RouteChoice::ChangedSide)
            }
        }
    }

    /// What `~/markers` draws.
    pub fn markers(&self) -> Markers {
        Markers {
            tree_edges: self
                .rrtx
                .as_ref()
                .map(|r| r.tree_segments())
                .unwrap_or_default(),
            virtual_boxes: self
                .peds
                .iter()
                .map(|p| (p.position, p.box_radius))
                .collect(),
            predicted_areas: self.peds.iter().map(|p| p.predicted.capsule).collect(),
            path: self.last_path.clone(),
            goal: self.goal(),
        }
    }
}

/// Whether a route of cost `new` is clearly better than one of cost `current`: cheaper by
/// the factor `1 + margin` (a blocked current route, ∞, is beaten by any finite one).
pub fn clearly_better(new: f64, current: f64, margin: f64) -> bool {
    new * (1.0 + margin) < current
}

/// The shape of the route `nodes` as seen from `p`: `p`, then the route from its node
/// nearest to `p` (for comparing sides when the route cannot be joined any more).
fn route_shape(rrtx: &Rrtx, p: Vec2, nodes: &[crate::rrtx::NodeId]) -> Vec<Vec2> {
    let pos: Vec<Vec2> = nodes.iter().map(|&v| rrtx.position(v)).collect();
    let nearest = pos
        .iter()
        .enumerate()
        .min_by(|a, b| (a.1 - p).norm().total_cmp(&(b.1 - p).norm()))
        .map_or(0, |(k, _)| k);
    std::iter::once(p)
        .chain(pos[nearest..].iter().copied())
        .collect()
}

/// Radial step of [`nearest_free_point`]'s search, m: the placed goal is within this of the
/// nearest free point.
const GOAL_SEARCH_STEP: f64 = 0.01;

/// The free point nearest to `p` within `tolerance`, to [`GOAL_SEARCH_STEP`]: circles around
/// `p` of radius `k · GOAL_SEARCH_STEP`, each sampled at most `GOAL_SEARCH_STEP` apart; on the
/// first circle with a free sample, the middle of its longest run of free samples (on a
/// circle all samples are equally far from `p`; the run's middle faces the nearest free
/// point, by symmetry, for a wall face as for a corner). Deterministic.
fn nearest_free_point(p: Vec2, tolerance: f64, free: impl Fn(Vec2) -> bool) -> Option<Vec2> {
    let rings = (tolerance / GOAL_SEARCH_STEP).floor() as usize;
    (1..=rings).find_map(|k| {
        let r = k as f64 * GOAL_SEARCH_STEP;
        let n = ((std::f64::consts::TAU * r / GOAL_SEARCH_STEP).ceil() as usize).max(8);
        let at = |i: usize| {
            let a = std::f64::consts::TAU * (i % n) as f64 / n as f64;
            p + Vec2::new(r * a.cos(), r * a.sin())
        };
        let is_free: Vec<bool> = (0..n).map(|i| free(at(i))).collect();
        longest_circular_run(&is_free).map(|(first, len)| at(first + len / 2))
    })
}

/// The longest run of `true` in `flags` read as a circle: (first index, length), the
/// earliest first index among equal lengths; `None` when there is no `true`.
fn longest_circular_run(flags: &[bool]) -> Option<(usize, usize)> {
    let n = flags.len();
    if flags.iter().all(|f| *f) {
        return (n > 0).then_some((0, n));
    }
    // Start scanning just after a `false`, so that no run is split at the wrap.
    let origin = flags.iter().position(|f| !f)? + 1;
    let mut best: Option<(usize, usize)> = None;
    let mut run_start = None;
    for j in 0..=n {
        let i = (origin + j) % n;
        match (j < n && flags[i], run_start) {
            (true, None) => run_start = Some(j),
            (false, Some(s)) => {
                let len = j - s;
                if best.is_none_or(|(_, l)| len > l) {
                    best = Some(((origin + s) % n, len));
                }
                run_start = None;
            }
            _ => {}
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn longest_circular_run_joins_the_run_across_the_wrap() {
        let (t, f) = (true, false);
        assert_eq!(longest_circular_run(&[f, f, f]), None);
        assert_eq!(longest_circular_run(&[t, t, t]), Some((0, 3)));
        assert_eq!(longest_circular_run(&[t, f, t, t, f, t, t]), Some((5, 3)));
        assert_eq!(longest_circular_run(&[f, t, t, f, t, t]), Some((1, 2)));
        assert_eq!(longest_circular_run(&[]), None);
    }

    fn room() -> Planner {
        let world = World::new([0.0, 0.0, 10.0, 5.0], vec![]).unwrap();
        let grid = GridMap::from_world(&world, 0.05).unwrap();
        let mut p = Planner::from_grid(PlannerParams::default(), &grid).unwrap();
        p.set_goal(Vec2::new(8.0, 2.5)).unwrap();
        p.grow(2000);
        p
    }

    fn walker(x: f64) -> Obstacle {
        Obstacle::new(1, Vec2::new(x, 2.5), Vec2::new(-0.3, 0.0), 0.3)
    }

    #[test]
    fn deferred_obstacles_are_applied_before_a_plan() {
        let mut p = room();
        let start = Vec2::new(1.0, 2.5);
        // A pedestrian on the straight line, then walking: several deferred lists.
        for k in 0..5 {
            p.defer_obstacles(&[walker(5.0 - 0.02 * k as f64)]).unwrap();
            assert!(p.obstacles_pending());
        }
        // The graph has not seen them yet, and is still consistent with what it has seen.
        p.rrtx().unwrap().check_invariants().unwrap();
        let PlanOutcome::Found(path) = p.plan(0.0, start, 0.0).unwrap() else {
            panic!("no path");
        };
        assert!(!p.obstacles_pending());
        p.rrtx().unwrap().check_invariants().unwrap();
        let ped = walker(5.0 - 0.02 * 4.0);
        let min_d = path
            .waypoints
            .windows(2)
            .map(|w| crate::collision::distance_point_segment(ped.position, w[0], w[1]))
            .fold(f64::INFINITY, f64::min);
        assert!(min_d >= 0.75, "path passes {min_d} m from the pedestrian");
        // Nothing pending: a flush is a no-op.
        assert_eq!(p.flush_obstacles(), ObstacleUpdateReport::default());
    }

    #[test]
    fn deferred_and_immediate_updates_give_the_same_plan_cost() {
        let mut eager = room();
        let mut lazy = room();
        let start = Vec2::new(1.0, 2.5);
        for k in 0..6 {
            let peds = [walker(5.0 - 0.05 * k as f64)];
            eager.update_obstacles(&peds).unwrap();
            lazy.defer_obstacles(&peds).unwrap();
        }
        let (PlanOutcome::Found(a), PlanOutcome::Found(b)) = (
            eager.plan(0.0, start, 0.0).unwrap(),
            lazy.plan(0.0, start, 0.0).unwrap(),
        ) else {
            panic!("no path");
        };
        // Both trees are consistent for the same pedestrians (up to ε per node on the way).
        let tol = 0.01 * a.waypoints.len() as f64;
        assert!((a.cost - b.cost).abs() <= tol, "{} vs {}", a.cost, b.cost);
    }

    #[test]
    fn a_bad_deferred_list_is_refused_whole() {
        let mut p = room();
        let good = walker(5.0);
        p.defer_obstacles(&[good]).unwrap();
        p.flush_obstacles();
        let e = p.defer_obstacles(&[good, good]).unwrap_err();
        assert!(matches!(e, PlannerError::DuplicateObstacleId(1)));
        assert!(!p.obstacles_pending());
    }
}
