//! Growing the graph: randomNode, nearest, saturate, extend and findParent (figures 3.1–3.3).

use super::graph::NodeId;
use super::{edge_cost, GrowReport, Rrtx, DUPLICATE_TOLERANCE};
use folla_types::Vec2;
use rand::Rng;

/// Outcome of offering one sample to the graph.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Insert {
    Added(NodeId),
    InObstacle,
    NoParent,
    Duplicate,
}

impl Rrtx {
    /// Runs `iterations` iterations of the main loop of figure 3.1 (sample, saturate,
    /// extend, rewireNeighbours, reduceInconsistency). Obstacle and robot updates, the other
    /// lines of that loop, are separate calls ([`Rrtx::update_pedestrians`],
    /// [`Rrtx::update_robot`]) made by the caller between growth budgets.
    pub fn grow(&mut self, iterations: u32) -> GrowReport {
        let mut rep = GrowReport::default();
        for _ in 0..iterations {
            rep.iterations += 1;
            let v = self.random_node();
            match self.insert_sample(v) {
                Insert::Added(_) => rep.added += 1,
                Insert::InObstacle => rep.in_obstacle += 1,
                Insert::NoParent => rep.no_parent += 1,
                Insert::Duplicate => rep.duplicate += 1,
            }
        }
        rep
    }

    /// Offers a given position as a sample (used to re-insert the previous graph's nodes
    /// when the tree is re-rooted at a new goal); true when it was inserted.
    pub fn replay(&mut self, v: Vec2) -> bool {
        matches!(self.insert_sample(v), Insert::Added(_))
    }

    /// randomNode: a uniform sample of the map's bounding rectangle (the obstacle test
    /// follows saturation, line 13 of figure 3.1).
    fn random_node(&mut self) -> Vec2 {
        let [x0, y0, x1, y1] = self.map.bounds();
        Vec2::new(self.rng.gen_range(x0..x1), self.rng.gen_range(y0..y1))
    }

    /// Lines 4 and 10–17 of figure 3.1 for one sample `v`.
    ///
    /// Deviation from the thesis: a sample farther than `min(δ, r)` (not δ) from its nearest
    /// node is saturated to that distance, so that the nearest node is always inside the
    /// ball and the sample is not wasted once r < δ.
    pub(crate) fn insert_sample(&mut self, mut v: Vec2) -> Insert {
        self.r = self.shrinking_ball_radius();
        let nodes = &self.graph.nodes;
        let Some((nearest, d)) = self.node_grid.nearest(v) else {
            return Insert::NoParent;
        };
        if d < DUPLICATE_TOLERANCE {
            return Insert::Duplicate;
        }
        let reach = self.cfg.delta.min(self.r);
        if d > reach {
            v = saturate(v, nodes[nearest as usize].pos, reach);
        }
        if !self.map.point_free(v) {
            return Insert::InObstacle;
        }
        match self.extend(v) {
            Some(id) => {
                self.rewire_neighbours(id);
                // Deviation from the thesis: figure 3.1 leaves the new node with g = ∞ and
                // outside Q; having just rewired its neighbours it is processed, so it takes
                // g = lmc as reduceInconsistency would on popping it.
                let n = &mut self.graph.nodes[id as usize];
                n.g = n.lmc;
                self.reduce_inconsistency();
                Insert::Added(id)
            }
            None => Insert::NoParent,
        }
    }

    /// extend(v, r) (figure 3.2): find a parent among the nodes within r; if there is one,
    /// insert v and connect it to every neighbour whose straight edge is clear of static
    /// obstacles.
    ///
    /// Deviation from the thesis: an edge blocked only by a pedestrian's current virtual box
    /// is still added, with cost ∞, so that it comes back when the pedestrian has passed
    /// (static obstacles never change, so their edges are never made).
    fn extend(&mut self, v: Vec2) -> Option<NodeId> {
        let r = self.r;
        let mut near = self.take_scratch();
        self.node_grid.near(v, r, &mut near);
        // Candidate edges: (neighbour, length, static cost, cost) for those clear of static
        // obstacles.
        let mut cand = std::mem::take(&mut self.cand_scratch);
        cand.clear();
        // Edges no longer than v's free radius are clear without walking them; the others
        // are walked only where the two ends' free radii leave them uncovered.
        let rho = self.map.free_radius(v);
        let rho2 = if rho >= 0.0 { rho * rho } else { -1.0 };
        let nodes = &self.graph.nodes;
        for &u in &near {
            let pu = nodes[u as usize].pos;
            let d = pu - v;
            if d.norm_squared() <= rho2
                || self
                    .map
                    .segment_free_within(v, pu, rho, self.free_radius[u as usize])
            {
                let len = d.norm();
                let fixed = self.wall_cost.static_cost(&self.map, v, pu, len);
                let cost = edge_cost(fixed, v, pu, &self.peds, self.cfg.d_pr_min);
                cand.push((u, len, fixed, cost));
            }
        }
        self.give_scratch(near);
        let Some((parent, lmc)) = self.find_parent(&cand, r) else {
            self.cand_scratch = cand;
            return None;
        };
        let id = self.add_node(v, cand.len(), rho);
        self.graph.nodes[id as usize].lmc = lmc;
        let mut parent_edge = None;
        for &(u, len, fixed, cost) in &cand {
            let e = self.graph.add_edge(id, u, len, fixed, cost);
            self.edge_grid.insert(e, id, u);
            if u == parent {
                parent_edge = Some(e);
            }
        }
        self.cand_scratch = cand;
        if let Some(e) = parent_edge {
            self.graph.make_parent_of(parent, id, e);
        }
        Some(id)
    }

    /// findParent(v, U) (figure 3.3): the neighbour u minimising `d_π(v, u) + lmc(u)` over
    /// edges not longer than r and not blocked; returns it with that lmc.
    fn find_parent(&self, cand: &[(NodeId, f64, f64, f64)], r: f64) -> Option<(NodeId, f64)> {
        let mut best: Option<(NodeId, f64)> = None;
        for &(u, len, _, cost) in cand {
            let lmc_u = self.graph.nodes[u as usize].lmc;
            let through = cost + lmc_u;
            if len <= r
                && cost.is_finite()
                && through.is_finite()
                && best.is_none_or(|(_, l)| l > through)
            {
                best = Some((u, through));
            }
        }
        best
    }
}

/// saturate(v, v_nearest): the point at distance `reach` from `nearest` towards `v`.
fn saturate(v: Vec2, nearest: Vec2, reach: f64) -> Vec2 {
    // A hair inside the ball, so that rounding keeps `nearest` within r.
    let d = v - nearest;
    nearest + d * (reach * (1.0 - 1e-9) / d.norm())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn saturate_keeps_direction_and_distance() {
        let s = saturate(Vec2::new(3.0, 4.0), Vec2::zeros(), 1.0);
        assert!((s - Vec2::new(0.6, 0.8)).norm() < 1e-8);
    }
}
