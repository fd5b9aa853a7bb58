//! The rewiring cascade: rewireNeighbours (figure 3.4), cullNeighbours (figure 3.5),
//! reduceInconsistency (figure 3.6) and updateLMC (Otte & Frazzoli, algorithm 13).

use super::graph::{NodeId, NONE};
use super::Rrtx;

impl Rrtx {
    /// cullNeighbours(v, r) (figure 3.5): drops running out-neighbours farther than r,
    /// except v's parent.
    ///
    /// Deviation from the thesis: the far end's entry of a culled edge `v → u` lives in
    /// `N₀⁻(u)` (it was made when u was inserted), not in `N_r⁻(u)` as figure 3.5 writes; it is
    /// removed from there, so that `u`'s in-neighbour set never offers a culled edge (which
    /// would let rewireNeighbours give `u`'s neighbour a parent that is not its
    /// out-neighbour).
    ///
    /// A pass at the radius of the last one only has the last pass's parent to look at:
    /// since then `outr` has gained nothing (a new entry clears the mark) and kept only
    /// entries within r, and that parent's, which is culled now if it is no longer the
    /// parent and lies beyond r. The same entries go as in a full pass, in the same order.
    pub(crate) fn cull_neighbours(&mut self, v: NodeId) {
        let r = self.r;
        let node = &mut self.graph.nodes[v as usize];
        let parent = node.parent;
        let last = node.culled_at.replace((r, parent));
        match last {
            Some((last_r, last_parent)) if last_r == r => {
                if last_parent == parent || last_parent == NONE {
                    return;
                }
                let outr = &self.graph.nodes[v as usize].outr;
                if let Some(i) = outr.iter().position(|a| a.node == last_parent) {
                    if r < self.graph.len(outr[i].edge) {
                        self.cull_entry(v, i);
                    }
                }
            }
            _ => {
                let mut i = 0;
                while i < self.graph.nodes[v as usize].outr.len() {
                    let adj = self.graph.nodes[v as usize].outr[i];
                    if r < self.graph.len(adj.edge) && adj.node != parent {
                        self.cull_entry(v, i);
                    } else {
                        i += 1;
                    }
                }
            }
        }
    }

    /// Drops the running out-neighbour `outr[i]` of `v` and its far end's entry.
    fn cull_entry(&mut self, v: NodeId, i: usize) {
        let adj = self.graph.nodes[v as usize].outr.swap_remove(i);
        self.graph.edges[adj.edge as usize].ba_alive = false;
        let in0 = &mut self.graph.nodes[adj.node as usize].in0;
        if let Some(j) = in0.iter().position(|a| a.edge == adj.edge) {
            in0.swap_remove(j);
        }
    }

    /// rewireNeighbours(v) (figure 3.4): when v's cost has dropped (`g − lmc > ε`), offer v
    /// as the parent of each in-neighbour it would make cheaper, queueing those that become
    /// inconsistent.
    pub(crate) fn rewire_neighbours(&mut self, v: NodeId) {
        let n = &self.graph.nodes[v as usize];
        // `g − lmc` is NaN when both are ∞: not inconsistent.
        let inconsistent = n.g - n.lmc > self.cfg.consistency_epsilon;
        if !inconsistent {
            return;
        }
        self.cull_neighbours(v);
        let n = &self.graph.nodes[v as usize];
        let (lmc_v, parent_v) = (n.lmc, n.parent);
        let count = n.in0.len() + n.inr.len();
        self.work.scans += count as u64;
        for k in 0..count {
            let n = &self.graph.nodes[v as usize];
            let adj = if k < n.in0.len() {
                n.in0[k]
            } else {
                n.inr[k - n.in0.len()]
            };
            let u = adj.node;
            if u == parent_v {
                continue;
            }
            let through = self.graph.cost(adj.edge) + lmc_v;
            let nu = &mut self.graph.nodes[u as usize];
            if nu.lmc > through {
                nu.lmc = through;
                self.graph.make_parent_of(v, u, adj.edge);
                let nu = &self.graph.nodes[u as usize];
                if nu.g - nu.lmc > self.cfg.consistency_epsilon {
                    self.verify_queue(u);
                }
            }
        }
    }

    /// updateLMC(v) (Otte & Frazzoli, algorithm 13): the cheapest out-neighbour that is not
    /// an orphan nor a child of v becomes v's parent if it lowers lmc(v).
    ///
    /// lmc(v) is only ever lowered here; it rises only through propagateDescendants (to ∞).
    /// This keeps `lmc(v) ≥ d_π(v, p) + lmc(p)` along every tree edge, hence no cycles.
    pub(crate) fn update_lmc(&mut self, v: NodeId) {
        if v == self.goal {
            return;
        }
        self.cull_neighbours(v);
        let n = &self.graph.nodes[v as usize];
        let mut best = None;
        let mut lmc = n.lmc;
        let scanned = (n.out0.len() + n.outr.len()) as u64;
        for adj in n.out_neighbours() {
            let u = &self.graph.nodes[adj.node as usize];
            if u.orphan || u.parent == v {
                continue;
            }
            let through = self.graph.cost(adj.edge) + u.lmc;
            if lmc > through {
                lmc = through;
                best = Some(*adj);
            }
        }
        self.work.scans += scanned;
        if let Some(adj) = best {
            self.graph.nodes[v as usize].lmc = lmc;
            self.graph.make_parent_of(adj.node, v, adj.edge);
        }
    }

    /// reduceInconsistency() (figure 3.6): the rewiring cascade, popping Q while its top key
    /// is below v_bot's or v_bot is not yet consistent.
    ///
    /// Deviations from the thesis, both guards against the cascade draining the whole queue:
    /// - the loop stops when the top key is infinite: every node left can only be reached
    ///   through an unreachable one, so popping it changes nothing (this is the case when
    ///   v_bot is cut off from the goal, `g(v_bot) = ∞`);
    /// - whenever v_bot has `lmc ≠ g` but is not queued (rewireNeighbours does not queue a
    ///   node made inconsistent by less than ε, and that can happen to v_bot during the
    ///   cascade itself), it is queued, since otherwise nothing in Q could end the loop, or
    ///   the loop would end on an empty Q with v_bot inconsistent (found by the property
    ///   test, regression case seed 355 in `tests/invariants.proptest-regressions`).
    ///
    /// Without a v_bot (no replan asked yet) Q is drained.
    pub(crate) fn reduce_inconsistency(&mut self) {
        loop {
            if let Some(b) = self.v_bot {
                let nb = &self.graph.nodes[b as usize];
                if nb.lmc != nb.g && !self.queue.contains(b) && nb.lmc.is_finite() {
                    self.verify_queue(b);
                }
            }
            let Some((top, _)) = self.queue.peek() else {
                break;
            };
            if top.0.is_infinite() {
                break;
            }
            let go_on = match self.v_bot {
                None => true,
                Some(b) => {
                    let nb = &self.graph.nodes[b as usize];
                    top.less(&self.key(b))
                        || nb.lmc != nb.g
                        || nb.g.is_infinite()
                        || self.queue.contains(b)
                }
            };
            if !go_on {
                break;
            }
            let Some(v) = self.queue.pop() else { break };
            self.work.pops += 1;
            let n = &self.graph.nodes[v as usize];
            if n.g - n.lmc > self.cfg.consistency_epsilon {
                self.update_lmc(v);
                self.rewire_neighbours(v);
            }
            let n = &mut self.graph.nodes[v as usize];
            n.g = n.lmc;
        }
    }

    /// Tree depth guard for walks along parents.
    pub(crate) fn parent_of(&self, v: NodeId) -> Option<NodeId> {
        let p = self.graph.nodes[v as usize].parent;
        (p != NONE).then_some(p)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::collision::{InflatedWorld, StaticMap};
    use crate::params::PlannerParams;
    use folla_types::{Vec2, World};
    use rand::SeedableRng;

    /// The cull pass that only looks at the last parent leaves the neighbour sets a full
    /// pass leaves, as after propagateDescendants detaches orphans from their parents.
    #[test]
    fn short_cull_pass_culls_what_a_full_pass_culls() {
        let world = World::new([0.0, 0.0, 10.0, 10.0], vec![]).unwrap();
        let map = StaticMap::World(InflatedWorld::new(world, 0.45));
        let rng = rand_chacha::ChaCha8Rng::seed_from_u64(2);
        let mut rrtx = Rrtx::new(
            PlannerParams::default(),
            map,
            Vec2::new(9.0, 5.0),
            vec![],
            rng,
        );
        rrtx.grow(5000);
        let n = rrtx.node_count() as NodeId;
        for v in 0..n {
            rrtx.cull_neighbours(v);
        }
        // Every third node loses its parent, which may lie beyond the ball now.
        for v in (1..n).step_by(3) {
            rrtx.graph.detach_from_parent(v);
        }
        let mut full = rrtx.clone();
        for node in &mut full.graph.nodes {
            node.culled_at = None;
        }
        let before: usize = rrtx.graph.nodes.iter().map(|n| n.outr.len()).sum();
        for v in 0..n {
            rrtx.cull_neighbours(v);
            full.cull_neighbours(v);
        }
        let after: usize = rrtx.graph.nodes.iter().map(|n| n.outr.len()).sum();
        assert!(before - after > 20, "{before} → {after}: nothing culled");
        for (a, b) in rrtx.graph.nodes.iter().zip(&full.graph.nodes) {
            assert_eq!(a.outr, b.outr);
            assert_eq!(a.in0, b.in0);
        }
    }
}
