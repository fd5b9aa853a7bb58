//! Pedestrians as RRTx obstacles (thesis 3.1.3) and updateObstacles (figures 3.7–3.10):
//! removeObstacle, addNewObstacle, propagateDescendants, verifyOrphan.
//!
//! Each pedestrian ([`PedestrianShape`]) has two shapes. Its current enlarged virtual box
//! (radius + wheelchair radius) blocks an edge (cost ∞). Its predicted area — the box swept
//! at constant velocity over the prediction horizon, a capsule — inflates the cost of the
//! edges crossing it by eq. 3.9 ([`crate::edge_cost`]). Updates are incremental: only edges
//! near an old or a new predicted area are checked, and only those whose cost changed are
//! touched. A cost decrease is handled as an obstacle vanishing (removeObstacle: updateLMC,
//! verifyQueue), an increase as one appearing (addNewObstacle: verifyOrphan, then
//! propagateDescendants).

use super::graph::{EdgeId, NodeId};
use super::{ObstacleUpdateReport, Rrtx};
use crate::collision::PedestrianShape;
use crate::edge_cost::{edge_cost_packed, PackedBoxes};

/// The buffers of one obstacle update, kept between updates to reuse their allocations.
#[derive(Debug, Clone, Default)]
pub(crate) struct UpdateScratch {
    /// Bounding boxes of the predicted areas of the pedestrians that vanished or moved, as
    /// they were.
    old_areas: Vec<[f64; 4]>,
    /// Per current pedestrian: it appeared or moved.
    moved: Vec<bool>,
    /// The current pedestrians' predicted areas' bounding boxes.
    boxes: PackedBoxes,
    /// Per node: inside a current virtual box by more than the rounding allowance
    /// ([`PedestrianShape::holds_deeply`]), so that every edge from it is blocked.
    deep: Vec<bool>,
    /// The nodes set in `deep`, to clear them.
    deep_nodes: Vec<NodeId>,
    /// Candidate edges (in the index cells of the changed areas), ascending.
    edges: Vec<EdgeId>,
    /// Edges whose cost went down / up, with the new cost, ascending.
    decreased: Vec<(EdgeId, f64)>,
    increased: Vec<(EdgeId, f64)>,
    /// removeObstacle's nodes to updateLMC.
    starts: Vec<NodeId>,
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
        let mut s = std::mem::take(&mut self.update_scratch);
        changed_areas(&self.peds, &new, &mut s.old_areas, &mut s.moved);
        self.peds = new;
        if !s.old_areas.is_empty() || s.moved.contains(&true) {
            for bb in &s.old_areas {
                self.edge_grid.mark_bbox(*bb);
            }
            for (p, _) in self.peds.iter().zip(&s.moved).filter(|(_, m)| **m) {
                self.edge_grid.mark_bbox(p.predicted.bbox);
            }
            s.edges.clear();
            self.edge_grid.take_marked(&mut s.edges);
            rep.edges_examined = s.edges.len();
            self.changed_costs(&mut s);
            rep.decreased = s.decreased.len();
            rep.increased = s.increased.len();
            self.repair(&mut s, &mut rep);
        }
        self.update_scratch = s;
        rep
    }

    /// The new costs of the candidate edges `s.edges` that changed, into `s.decreased` and
    /// `s.increased` (ascending edge ids).
    ///
    /// An edge from a node deep inside a virtual box is blocked, ∞ whatever the other
    /// pedestrians do, and [`edge_cost_packed`] would say so (that box meets the edge and
    /// blocks it): it is set without a computation, since near a crowd such edges are many.
    fn changed_costs(&self, s: &mut UpdateScratch) {
        s.boxes.rebuild(&self.peds);
        self.mark_deep_nodes(&mut s.deep, &mut s.deep_nodes);
        s.decreased.clear();
        s.increased.clear();
        for &e in &s.edges {
            let ed = &self.graph.edges[e as usize];
            let c = if s.deep[ed.a as usize] || s.deep[ed.b as usize] {
                f64::INFINITY
            } else {
                let (pa, pb) = (self.positions[ed.a as usize], self.positions[ed.b as usize]);
                let fixed = self.graph.static_cost(e);
                edge_cost_packed(fixed, pa, pb, &self.peds, &s.boxes, self.cfg.d_pr_min)
            };
            let old = self.graph.cost(e);
            if c < old {
                s.decreased.push((e, c));
            } else if c > old {
                s.increased.push((e, c));
            }
        }
    }

    /// Sets `deep` (sized to the nodes) for the nodes deep inside a current virtual box,
    /// `deep_nodes` listing them, after clearing those of the last call.
    fn mark_deep_nodes(&self, deep: &mut Vec<bool>, deep_nodes: &mut Vec<NodeId>) {
        for &v in deep_nodes.iter() {
            deep[v as usize] = false;
        }
        deep.resize(self.graph.nodes.len(), false);
        deep_nodes.clear();
        for p in &self.peds {
            let start = deep_nodes.len();
            self.node_grid.near(p.position, p.box_radius, deep_nodes);
            let mut kept = start;
            for i in start..deep_nodes.len() {
                let v = deep_nodes[i];
                if !deep[v as usize] && p.holds_deeply(self.positions[v as usize]) {
                    deep[v as usize] = true;
                    deep_nodes[kept] = v;
                    kept += 1;
                }
            }
            deep_nodes.truncate(kept);
        }
    }

    /// The tree repair for the changed costs: decreases first (the "vanished" branch, then
    /// reduceInconsistency), then increases (the "appeared" branch: propagateDescendants,
    /// verifyQueue(v_bot), reduceInconsistency).
    fn repair(&mut self, s: &mut UpdateScratch, rep: &mut ObstacleUpdateReport) {
        if !s.decreased.is_empty() {
            self.remove_obstacle(&s.decreased, &mut s.starts);
            self.reduce_inconsistency();
        }
        if !s.increased.is_empty() {
            rep.orphaned = self.add_new_obstacle(&s.increased);
            rep.orphaned_total = self.propagate_descendants();
            if let Some(b) = self.v_bot {
                self.verify_queue(b);
            }
            self.reduce_inconsistency();
        }
    }

    /// removeObstacle (figure 3.8), for edges whose cost went down: set the new cost, then
    /// updateLMC of each edge's start node and queue it if inconsistent.
    ///
    /// Deviation from the thesis: updateLMC(v) only runs when a changed edge `v → u` now
    /// offers v a cheaper parent (`lmc(v) > d_π(v, u) + lmc(u)`, u neither an orphan nor a
    /// child of v). The out-edges of v that did not change cannot have become better, so
    /// the result is the same, without scanning the neighbourhood of every endpoint of the
    /// tens of thousands of edges a crowd changes at each update.
    fn remove_obstacle(&mut self, changed: &[(EdgeId, f64)], starts: &mut Vec<NodeId>) {
        for &(e, c) in changed {
            self.graph.set_cost(e, c);
        }
        starts.clear();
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
        for &v in starts.iter() {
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
            self.graph.set_cost(e, c);
            let ed = &self.graph.edges[e as usize];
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

/// What differs between the pedestrians `old` and `new` (both sorted by id): into
/// `old_areas` the bounding boxes of the predicted areas of those that vanished or moved, as
/// they were; into `moved`, per new pedestrian, whether it appeared or moved.
fn changed_areas(
    old: &[PedestrianShape],
    new: &[PedestrianShape],
    old_areas: &mut Vec<[f64; 4]>,
    moved: &mut Vec<bool>,
) {
    old_areas.clear();
    for o in old {
        match new.binary_search_by_key(&o.id, |p| p.id) {
            Ok(i) if new[i] == *o => {}
            _ => old_areas.push(o.predicted.bbox),
        }
    }
    moved.clear();
    moved.extend(new.iter().map(|p| {
        old.binary_search_by_key(&p.id, |q| q.id)
            .map_or(true, |i| old[i] != *p)
    }));
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::collision::{InflatedWorld, StaticMap};
    use crate::edge_cost::edge_cost;
    use crate::params::PlannerParams;
    use folla_types::{Obstacle, Vec2, World};
    use rand::{Rng, SeedableRng};

    /// After a run of updates with pedestrians moving, appearing and vanishing, every edge
    /// holds, to the bit, the cost [`edge_cost`] gives among the current pedestrians from
    /// its static cost, itself the one [`crate::WallCost`] gives (a pillar and the border
    /// make the wall clearance cost matter).
    #[test]
    fn incremental_costs_equal_costs_from_scratch() {
        let pillar = folla_types::Polygon::new(vec![
            Vec2::new(4.0, 4.0),
            Vec2::new(5.0, 4.0),
            Vec2::new(5.0, 5.0),
            Vec2::new(4.0, 5.0),
        ]);
        let world = World::new([0.0, 0.0, 10.0, 10.0], vec![pillar]).unwrap();
        let map = StaticMap::World(InflatedWorld::new(world, 0.45));
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(4);
        let cfg = PlannerParams::default();
        let d_pr_min = cfg.d_pr_min;
        let mut rrtx = Rrtx::new(cfg, map, Vec2::new(9.0, 5.0), vec![], rng.clone());
        rrtx.grow(2000);
        let mut obstacles: Vec<Obstacle> = (0..8)
            .map(|i| {
                let p = Vec2::new(rng.gen_range(1.0..9.0), rng.gen_range(1.0..9.0));
                let v = Vec2::new(rng.gen_range(-0.5..0.5), rng.gen_range(-0.5..0.5));
                Obstacle::new(i, p, v, 0.3)
            })
            .collect();
        let (mut deep, mut changed, mut near_walls) = (0, 0, 0);
        for k in 0..30 {
            for o in &mut obstacles {
                o.position += o.velocity / 15.0;
            }
            // One pedestrian is seen every other update, one stands still.
            obstacles[7].velocity = Vec2::zeros();
            let seen = if k % 2 == 0 { 8 } else { 7 };
            let shapes = obstacles[..seen]
                .iter()
                .map(|o| PedestrianShape::new(o, 0.45, 3.0))
                .collect();
            let rep = rrtx.update_pedestrians(shapes);
            changed += rep.increased + rep.decreased;
            deep += rrtx.update_scratch.deep_nodes.len();
            for (e, ed) in rrtx.graph.edges.iter().enumerate() {
                let (a, b) = (rrtx.positions[ed.a as usize], rrtx.positions[ed.b as usize]);
                let e = e as EdgeId;
                let len = rrtx.graph.len(e);
                let fixed = rrtx.wall_cost.static_cost(&rrtx.map, a, b, len);
                assert_eq!(rrtx.graph.static_cost(e).to_bits(), fixed.to_bits());
                near_walls += usize::from(k == 0 && fixed > len);
                let want = edge_cost(fixed, a, b, &rrtx.peds, d_pr_min);
                assert_eq!(
                    rrtx.graph.cost(e).to_bits(),
                    want.to_bits(),
                    "edge {e}, update {k}"
                );
            }
        }
        assert!(
            changed > 1000 && deep > 1000 && near_walls > 1000,
            "{changed} changed, {deep} deep, {near_walls} near walls"
        );
    }
}
