//! The static part of an edge's cost: its length plus a clearance cost that grows as the
//! edge nears a wall, shaped like Nav2's inflation layer.
//!
//! Nav2 gives a cell at distance d from the nearest obstacle the cost
//! `252 · exp(−cost_scaling_factor · (d − inscribed_radius))` while `d < inflation_radius`,
//! and rules it out below the inscribed radius. Here the same shape is a cost per metre of
//! edge, integrated along the edge:
//!
//! `c_static(a, b) = ∫ (1 + w(d(s))) ds`, `w(d) = wall_cost_weight · exp(−k (d − R))` for
//! `d < wall_inflation_radius` (0 beyond), d the distance from the point s of the edge to
//! the nearest wall, R the wheelchair radius and k `wall_cost_scaling_factor`.
//!
//! The term never rules an edge out: only the wheelchair radius does
//! ([`crate::collision::StaticMap::segment_free`]). Walls do not move, so an edge's static
//! cost is computed once, when the edge is made, and pedestrians' eq. 3.9 multiplies it as
//! it multiplied the length before ([`crate::edge_cost`]): every cost RRTx holds is still
//! the one it would compute from scratch.

use crate::collision::StaticMap;
use crate::params::PlannerParams;
use folla_types::Vec2;

/// Longest stretch of an edge one sample of the wall distance stands for, m (the integral
/// is a midpoint sum). A tenth of the decay length 1/k at k = 2 /m: the sum is within a few
/// tenths of a per cent of the integral.
pub const WALL_COST_STEP: f64 = 0.05;

/// The clearance cost's parameters, taken from [`PlannerParams`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WallCost {
    /// Extra cost per metre of edge at the wheelchair radius from a wall (≥ 0).
    pub weight: f64,
    /// k, 1/m.
    pub scaling_factor: f64,
    /// R, m.
    pub wheelchair_radius: f64,
    /// Distance from a wall beyond which the term is 0, m.
    pub inflation_radius: f64,
}

impl WallCost {
    pub fn from_params(p: &PlannerParams) -> Self {
        Self {
            weight: p.wall_cost_weight,
            scaling_factor: p.wall_cost_scaling_factor,
            wheelchair_radius: p.wheelchair_radius,
            inflation_radius: p.wall_inflation_radius,
        }
    }

    /// Whether the term can be non-zero anywhere.
    pub fn active(&self) -> bool {
        self.weight > 0.0 && self.inflation_radius > self.wheelchair_radius
    }

    /// w(d): the extra cost per metre at distance `d` from the nearest wall.
    pub fn density(&self, d: f64) -> f64 {
        if d >= self.inflation_radius {
            return 0.0;
        }
        // Below R the edge is ruled out by the collision test; the density is capped at its
        // value at R so a point on the rounding boundary gives a finite figure.
        let beyond = (d - self.wheelchair_radius).max(0.0);
        self.weight * (-self.scaling_factor * beyond).exp()
    }

    /// The static cost of the straight edge `a`–`b` of length `len`: `len` plus the
    /// clearance cost integrated along it (midpoint sum, samples at most
    /// [`WALL_COST_STEP`] apart). Exactly `len` when no point of the edge can be within
    /// the inflation radius of a wall (checked at the ends: the wall distance changes by at
    /// most the distance moved).
    pub fn static_cost(&self, map: &StaticMap, a: Vec2, b: Vec2, len: f64) -> f64 {
        if !self.active() || len <= 0.0 {
            return len;
        }
        let cap = self.inflation_radius;
        let half = 0.5 * len;
        let (da, db) = (map.wall_distance(a, cap), map.wall_distance(b, cap));
        // Every point of the edge is within len/2 of an end.
        if da.min(db) >= cap + half {
            return len;
        }
        let n = (len / WALL_COST_STEP).ceil().max(1.0);
        let step = len / n;
        let extra: f64 = (0..n as usize)
            .map(|i| {
                let f = (i as f64 + 0.5) / n;
                self.density(map.wall_distance(a + (b - a) * f, cap))
            })
            .sum();
        len + extra * step
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::collision::InflatedWorld;
    use folla_types::{GridMap, World};

    fn cost() -> WallCost {
        WallCost {
            weight: 1.0,
            scaling_factor: 3.0,
            wheelchair_radius: 0.45,
            inflation_radius: 1.2,
        }
    }

    fn world() -> World {
        World::new([0.0, 0.0, 10.0, 5.0], vec![]).unwrap()
    }

    #[test]
    fn density_decays_like_the_inflation_layer_and_stops_at_its_radius() {
        let c = cost();
        assert!((c.density(0.45) - 1.0).abs() < 1e-12);
        assert!((c.density(0.45 + 1.0 / 3.0) - (-1.0f64).exp()).abs() < 1e-12);
        assert!(c.density(0.9) < c.density(0.6));
        assert_eq!(c.density(1.2), 0.0);
        assert_eq!(c.density(4.0), 0.0);
        // Inside the radius (ruled out elsewhere) it is capped, not infinite.
        assert_eq!(c.density(0.1), 1.0);
    }

    #[test]
    fn an_edge_along_a_wall_costs_the_integral_and_one_far_off_its_length() {
        let map = StaticMap::World(InflatedWorld::new(world(), 0.45));
        let c = cost();
        // 0.6 m from the bottom wall, 4 m long, far from the others: (1 + w(0.6)) · 4.
        let (a, b) = (Vec2::new(3.0, 0.6), Vec2::new(7.0, 0.6));
        let want = 4.0 * (1.0 + c.density(0.6));
        assert!((c.static_cost(&map, a, b, 4.0) - want).abs() < 1e-9);
        // The room's middle is more than 1.2 m from every wall: the length alone.
        let (a, b) = (Vec2::new(3.0, 2.5), Vec2::new(7.0, 2.5));
        assert_eq!(c.static_cost(&map, a, b, 4.0), 4.0);
        // Moving away from the wall, the integral of w over d (closed form).
        let (a, b) = (Vec2::new(5.0, 0.5), Vec2::new(5.0, 1.2));
        let k = 3.0;
        let closed = 0.7 + ((-k * 0.05f64).exp() - (-k * 0.75f64).exp()) / k;
        let got = c.static_cost(&map, a, b, 0.7);
        assert!((got - closed).abs() < 1e-3, "{got} vs {closed}");
        // Off: the length.
        let off = WallCost { weight: 0.0, ..c };
        assert_eq!(off.static_cost(&map, Vec2::new(5.0, 0.5), b, 0.7), 0.7);
    }

    #[test]
    fn grid_and_world_agree_to_a_cell() {
        let w = world();
        let grid = GridMap::from_world(&w, 0.05).unwrap();
        let g = StaticMap::Grid(crate::collision::InflatedGrid::new(&grid, 0.45, 50, true));
        let m = StaticMap::World(InflatedWorld::new(w, 0.45));
        let c = cost();
        for (a, b) in [
            (Vec2::new(1.0, 0.6), Vec2::new(2.0, 0.9)),
            (Vec2::new(0.5, 0.5), Vec2::new(0.5, 1.5)),
            (Vec2::new(9.0, 4.0), Vec2::new(9.5, 4.5)),
        ] {
            let len = (b - a).norm();
            let (cg, cw) = (c.static_cost(&g, a, b, len), c.static_cost(&m, a, b, len));
            assert!(cw > len, "{a:?} {b:?}");
            // A cell's rounding (≤ 0.07 m of distance) changes w by at most 1 − e^(−0.21).
            assert!((cg - cw).abs() <= 0.2 * len * c.weight, "{cg} vs {cw}");
        }
    }
}
