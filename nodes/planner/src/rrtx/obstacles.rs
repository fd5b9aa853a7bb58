//! Pedestrians as RRTx obstacles (thesis 3.1.3) and updateObstacles (figures 3.7–3.10):
//! removeObstacle, addNewObstacle, propagateDescendants, verifyOrphan.
//!
//! Each pedestrian has two shapes. Its current enlarged virtual box (radius + wheelchair
//! radius) blocks an edge (cost ∞). Its predicted area — the box swept at constant velocity
//! over the prediction horizon, a capsule — inflates the cost of the edges crossing it by
//! eq. 3.9. Updates are incremental: only edges near an old or a new predicted area are
//! recomputed, and only those whose cost changed are touched. A cost decrease is handled as
//! an obstacle vanishing (removeObstacle: updateLMC, verifyQueue), an increase as one
//! appearing (addNewObstacle: verifyOrphan, then propagateDescendants).

use super::graph::{EdgeId, NodeId};
use super::{ObstacleUpdateReport, Rrtx};
use crate::collision::{distance_point_segment, Capsule, PreparedCapsule};
use folla_types::{Obstacle, Vec2};

/// One pedestrian as the planner sees it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PedestrianShape {
    pub id: u32,
    /// Current centre, m.
    pub position: Vec2,
    /// Velocity, m/s.
    pub velocity: Vec2,
    /// Radius of the enlarged virtual box: pedestrian radius + wheelchair radius, m.
    pub box_radius: f64,
    /// The box swept from the current position over the prediction horizon (with its
    /// bounding box and axis computed once, for the many edges clipped against it).
    pub predicted: PreparedCapsule,
}

impl PedestrianShape {
    /// The shapes of a (validated) obstacle.
    pub fn new(o: &Obstacle, wheelchair_radius: f64, horizon: f64) -> Self {
        let box_radius = o.radius + wheelchair_radius;
        Self {
            id: o.id,
            position: o.position,
            velocity: o.velocity,
            box_radius,
            predicted: PreparedCapsule::new(Capsule {
                a: o.position,
                b: o.predict(horizon),
                radius: box_radius,
            }),
        }
    }

    /// Does the current virtual box block the straight edge `a`–`b`?
    pub fn blocks(&self, a: Vec2, b: Vec2) -> bool {
        distance_point_segment(self.position, a, b) < self.box_radius
    }
}

/// Cost d_π of the straight edge `a`–`b` of length `len` among `peds`: ∞ when a current
/// virtual box blocks it; otherwise the length multiplied, for each predicted area it
/// crosses, by `1 + 1/d_pr` (eq. 3.9), d_pr being the distance from the pedestrian's current
/// position to the nearest point of the edge inside that area, floored at `d_pr_min`.
///
/// With several pedestrians eq. 3.9 is applied once per pedestrian (the factors multiply);
/// the thesis does not say how they combine.
pub fn edge_cost(len: f64, a: Vec2, b: Vec2, peds: &[PedestrianShape], d_pr_min: f64) -> f64 {
    let edge_box = [a.x.min(b.x), a.y.min(b.y), a.x.max(b.x), a.y.max(b.y)];
    let mut factor = 1.0;
    for p in peds {
        if p.predicted.bbox_disjoint(&edge_box) {
            continue;
        }
        if p.blocks(a, b) {
            return f64::INFINITY;
        }
        if let Some((s0, s1)) = p.predicted.clip_segment(a, b) {
            let (q0, q1) = (a + (b - a) * s0, a + (b - a) * s1);
            let d_pr = distance_point_segment(p.position, q0, q1).max(d_pr_min);
            factor *= 1.0 + 1.0 / d_pr; // eq. 3.9
        }
    }
    len * factor
}

impl Rrtx {
    /// updateObstacles (figure 3.7) for a new list of pedestrians (already validated, ids
    /// unique). Pedestrians that appeared, vanished or moved are all handled through the cost
    /// changes of the edges near their old and new predicted areas: decreases first (the
    /// "vanished" branch, then reduceInconsistency), then increases (the "appeared" branch:
    /// propagateDescendants, verifyQueue(v_bot), reduceInconsistency).
    pub fn update_pedestrians(&mut self, new: Vec<PedestrianShape>) -> ObstacleUpdateReport {
        let mut new = new;
        new.sort_by_key(|p| p.id);
        let mut rep = ObstacleUpdateReport::default();
        // Areas to look at: each pedestrian that changed, before and after.
        let mut boxes: Vec<[f64; 4]> = Vec::new();
        for old in &self.peds {
            match new.binary_search_by_key(&old.id, |p| p.id) {
                Ok(i) if new[i] == *old => {}
                _ => boxes.push(old.predicted.bbox),
            }
        }
        for p in &new {
            match self.peds.binary_search_by_key(&p.id, |q| q.id) {
                Ok(i) if self.peds[i] == *p => {}
                _ => boxes.push(p.predicted.bbox),
            }
        }
        self.peds = new;
        if boxes.is_empty() {
            return rep;
        }
        let mut edges: Vec<EdgeId> = Vec::new();
        for bb in &boxes {
            self.edge_grid.mark_bbox(*bb);
        }
        self.edge_grid.take_marked(&mut edges); // ascending ids
        rep.edges_examined = edges.len();
        let mut decreased: Vec<(EdgeId, f64)> = Vec::new();
        let mut increased: Vec<(EdgeId, f64)> = Vec::new();
        for &e in &edges {
            let ed = self.graph.edges[e as usize];
            let (pa, pb) = (
                self.graph.nodes[ed.a as usize].pos,
                self.graph.nodes[ed.b as usize].pos,
            );
            let c = edge_cost(ed.len, pa, pb, &self.peds, self.cfg.d_pr_min);
            if c < ed.cost {
                decreased.push((e, c));
            } else if c > ed.cost {
                increased.push((e, c));
            }
        }
        rep.decreased = decreased.len();
        rep.increased = increased.len();
        if !decreased.is_empty() {
            self.remove_obstacle(&decreased);
            self.reduce_inconsistency();
        }
        if !increased.is_empty() {
            rep.orphaned = self.add_new_obstacle(&increased);
            rep.orphaned_total = self.propagate_descendants();
            if let Some(b) = self.v_bot {
                self.verify_queue(b);
            }
            self.reduce_inconsistency();
        }
        rep
    }

    /// removeObstacle (figure 3.8), for edges whose cost went down: set the new cost, then
    /// updateLMC of each edge's start node and queue it if inconsistent.
    ///
    /// Deviation from the thesis: updateLMC(v) only runs when a changed edge `v → u` now
    /// offers v a cheaper parent (`lmc(v) > d_π(v, u) + lmc(u)`, u neither an orphan nor a
    /// child of v). The out-edges of v that did not change cannot have become better, so
    /// the result is the same, without scanning the neighbourhood of every endpoint of the
    /// tens of thousands of edges a crowd changes at each update.
    fn remove_obstacle(&mut self, changed: &[(EdgeId, f64)]) {
        for &(e, c) in changed {
            self.graph.edges[e as usize].cost = c;
        }
        let mut starts: Vec<NodeId> = Vec::new();
        for &(e, c) in changed {
            let ed = self.graph.edges[e as usize];
            let dirs = [(ed.a, ed.b, true), (ed.b, ed.a, ed.ba_alive)];
            for (v, u, alive) in dirs {
                let (nv, nu) = (&self.graph.nodes[v as usize], &self.graph.nodes[u as usize]);
                if alive && !nu.orphan && nu.parent != v && nv.lmc > c + nu.lmc {
                    starts.push(v);
                }
            }
        }
        starts.sort_unstable();
        starts.dedup();
        for v in starts {
            self.update_lmc(v);
            let n = &self.graph.nodes[v as usize];
            if n.lmc != n.g {
                self.verify_queue(v);
            }
        }
    }

    /// addNewObstacle (figure 3.9), for edges whose cost went up: set the new cost; a node
    /// whose parent edge it is becomes an orphan. Returns the number of orphans made.
    ///
    /// The figure's last line (`π_bot = ∅` when the robot's current move crosses the
    /// obstacle) has no counterpart: the planner joins the wheelchair's position afresh at
    /// every replan instead of keeping a robot move.
    fn add_new_obstacle(&mut self, changed: &[(EdgeId, f64)]) -> usize {
        let before = self.orphans.len();
        for &(e, c) in changed {
            let ed = &mut self.graph.edges[e as usize];
            ed.cost = c;
            let (a, b) = (ed.a, ed.b);
            for (v, u) in [(a, b), (b, a)] {
                let n = &self.graph.nodes[v as usize];
                if n.parent == u && n.parent_edge == e {
                    self.verify_orphan(v);
                }
            }
        }
        self.orphans.len() - before
    }

    /// verifyOrphan(v): take v out of Q and into the orphan set V_T^c.
    pub(crate) fn verify_orphan(&mut self, v: NodeId) {
        self.queue.remove(v);
        let n = &mut self.graph.nodes[v as usize];
        if !n.orphan {
            n.orphan = true;
            self.orphans.push(v);
        }
    }

    /// propagateDescendants (figure 3.10): the orphans' descendants become orphans, and
    /// every orphan leaves the tree with g = lmc = ∞; the cascade that follows reconnects
    /// them.
    ///
    /// Deviation from the thesis (same result, a fraction of the work): figure 3.10 sets
    /// g = ∞ on every non-orphan out-neighbour (and parent) of every orphan and queues them,
    /// so that each of them, popped, rewires its whole in-neighbourhood and thereby offers
    /// itself to the orphans. Here each orphan instead pulls its best non-orphan
    /// out-neighbour itself (updateLMC) and is queued with that lmc; popped, it rewires its
    /// in-neighbours, which carries the repair to the orphans that have no non-orphan
    /// neighbour. The non-orphans' costs are unchanged by the obstacle, so their own
    /// rewiring could only have improved orphans, which the pull does directly. With a
    /// crowd orphaning thousands of nodes per update this avoids queueing the ~60
    /// neighbours of each. Descendants are also taken out of Q, as verifyOrphan does for
    /// the first orphans, so that no stale key stays queued.
    pub(crate) fn propagate_descendants(&mut self) -> usize {
        let mut i = 0;
        while i < self.orphans.len() {
            let v = self.orphans[i];
            let children = std::mem::take(&mut self.graph.nodes[v as usize].children);
            for &c in &children {
                if !self.graph.nodes[c as usize].orphan {
                    self.graph.nodes[c as usize].orphan = true;
                    self.queue.remove(c);
                    self.orphans.push(c);
                }
            }
            self.graph.nodes[v as usize].children = children;
            i += 1;
        }
        let orphans = std::mem::take(&mut self.orphans);
        for &v in &orphans {
            self.graph.detach_from_parent(v);
            let n = &mut self.graph.nodes[v as usize];
            n.g = f64::INFINITY;
            n.lmc = f64::INFINITY;
        }
        // Every child of an orphan is an orphan and has left, so the child sets are empty.
        for &v in &orphans {
            self.update_lmc(v);
        }
        for &v in &orphans {
            self.graph.nodes[v as usize].orphan = false;
        }
        for &v in &orphans {
            if self.graph.nodes[v as usize].lmc.is_finite() {
                self.verify_queue(v);
            }
        }
        orphans.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ped(x: f64, y: f64, vx: f64, vy: f64) -> PedestrianShape {
        PedestrianShape::new(
            &Obstacle::new(1, Vec2::new(x, y), Vec2::new(vx, vy), 0.3),
            0.45,
            2.0,
        )
    }

    #[test]
    fn box_blocks_and_prediction_inflates_by_eq_3_9() {
        let p = ped(0.0, 0.0, 1.0, 0.0); // box radius 0.75, predicted area to x = 2
        let (a, b) = (Vec2::new(-1.0, 0.5), Vec2::new(1.0, 0.5));
        assert_eq!(edge_cost(2.0, a, b, &[p], 0.1), f64::INFINITY);
        // A vertical edge at x = 1.5 crosses the area for y in [-0.75, 0.75]; the nearest
        // point inside to the pedestrian is (1.5, 0): d_pr = 1.5.
        let (a, b) = (Vec2::new(1.5, -2.0), Vec2::new(1.5, 2.0));
        let c = edge_cost(4.0, a, b, &[p], 0.1);
        assert!((c - 4.0 * (1.0 + 1.0 / 1.5)).abs() < 1e-12, "{c}");
        // An edge clear of the area keeps its length.
        let (a, b) = (Vec2::new(-1.0, 2.0), Vec2::new(1.0, 2.0));
        assert_eq!(edge_cost(2.0, a, b, &[p], 0.1), 2.0);
        // Two pedestrians multiply their factors.
        let mut q = ped(3.0, 0.0, -1.0, 0.0);
        q.id = 2;
        let (a, b) = (Vec2::new(1.5, -2.0), Vec2::new(1.5, 2.0));
        let c2 = edge_cost(4.0, a, b, &[p, q], 0.1);
        assert!(
            (c2 - 4.0 * (1.0f64 + 1.0 / 1.5).powi(2)).abs() < 1e-12,
            "{c2}"
        );
    }
}
