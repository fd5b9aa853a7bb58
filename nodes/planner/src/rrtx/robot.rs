//! updateRobot (v_bot) and path extraction from the wheelchair's actual position.
//!
//! Deviation from the thesis (docs/thesis.md, "Replanning from the wheelchair"): the thesis
//! starts a replanned trajectory at the graph node nearest the wheelchair; here the
//! wheelchair's actual position is joined to the tree by a straight edge to the node
//! minimising `join cost + lmc`, so the reference does not jump. That node is v_bot.

use super::graph::NodeId;
use super::{edge_cost, PedestrianShape, Rrtx};
use folla_types::Vec2;

/// Most candidates [`Rrtx::continue_route`] judges the side of (the cheapest ones): each
/// costs a walk to the goal and a side test, so a crowd cannot make a replan slow.
pub const MAX_SIDE_CANDIDATES: usize = 256;

/// A way [`Rrtx::continue_route`] considers: along the earlier route from its node `k` to
/// its node `j`, then to `via` if any, then along the tree.
struct Candidate {
    cost: f64,
    k: usize,
    j: usize,
    via: Option<NodeId>,
}

/// How the wheelchair's position joins the tree.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Join {
    /// The node joined (v_bot).
    pub node: NodeId,
    /// Cost of the straight edge from the wheelchair to that node (eq. 3.9 applied).
    pub cost: f64,
    /// lmc of that node when chosen.
    pub lmc: f64,
}

/// The tree path from a joined position to the goal.
#[derive(Debug, Clone, PartialEq)]
pub struct TreePath {
    /// Waypoints: the wheelchair's position, v_bot, …, the goal.
    pub waypoints: Vec<Vec2>,
    /// Node ids from v_bot to the goal.
    pub nodes: Vec<NodeId>,
    /// Sum of the current edge costs (join edge included), m.
    pub cost: f64,
    /// Geometric length, m.
    pub length: f64,
}

/// Why no tree path is returned.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PathFailure {
    /// No node is joinable by a collision-free edge within the join radius.
    NoNodeInReach,
    /// Joinable nodes exist, but none is connected to the goal (every lmc is ∞).
    GoalUnreachable,
    /// The parent walk met a blocked edge or did not end at the goal (should not happen
    /// after reduceInconsistency; reported rather than trusted).
    BrokenTree,
}

impl Rrtx {
    /// The cheapest joinable node for the position `p`: within `max(join_radius, r)`, edge
    /// clear of static obstacles and of virtual boxes (a box containing `p` itself is
    /// ignored, so that the wheelchair can always leave a pedestrian's box it is in).
    pub fn best_join(&self, p: Vec2) -> Option<Join> {
        let radius = self.cfg.join_radius.max(self.r);
        let mut near = Vec::new();
        let nodes = &self.graph.nodes;
        self.node_grid.near(p, radius, &mut near);
        let peds = self.join_pedestrians(p);
        let mut best: Option<Join> = None;
        for u in near {
            let pu = nodes[u as usize].pos;
            let lmc = nodes[u as usize].lmc;
            if !lmc.is_finite() && best.is_some() {
                continue;
            }
            let len = (pu - p).norm();
            let free = len < super::DUPLICATE_TOLERANCE || self.map.segment_free(p, pu);
            if !free {
                continue;
            }
            let cost = self.straight_cost(p, pu, &peds);
            if !cost.is_finite() {
                continue;
            }
            let better = match best {
                None => true,
                Some(b) => {
                    let (x, y) = (cost + lmc, b.cost + b.lmc);
                    x < y || (!y.is_finite() && x.is_finite())
                }
            };
            if better {
                best = Some(Join { node: u, cost, lmc });
            }
        }
        best
    }

    /// updateRobot: v_bot ← the best join node for `p`, then reduceInconsistency until v_bot
    /// is consistent; repeated (at most 4 times) while the repaired costs make another node
    /// the better join.
    pub fn update_robot(&mut self, p: Vec2) -> Option<Join> {
        let mut join = None;
        for _ in 0..4 {
            let Some(j) = self.best_join(p) else {
                self.v_bot = None;
                return None;
            };
            let same = self.v_bot == Some(j.node);
            self.v_bot = Some(j.node);
            self.reduce_inconsistency();
            join = Some(j);
            if same {
                break;
            }
        }
        // Costs after the repair.
        join.map(|j| Join {
            lmc: self.graph.nodes[j.node as usize].lmc,
            ..j
        })
    }

    /// The pedestrians a join edge from `p` is tested against: all but those whose box holds
    /// `p` itself, so that the wheelchair can always leave a box it is in.
    fn join_pedestrians(&self, p: Vec2) -> Vec<PedestrianShape> {
        self.peds
            .iter()
            .filter(|q| (q.position - p).norm() >= q.box_radius)
            .copied()
            .collect()
    }

    /// The cost of the straight edge `a`–`b`, clear of static obstacles, among `peds`: its
    /// static cost (length and wall clearance cost) inflated by eq. 3.9.
    fn straight_cost(&self, a: Vec2, b: Vec2, peds: &[PedestrianShape]) -> f64 {
        let fixed = self.wall_cost.static_cost(&self.map, a, b, (b - a).norm());
        edge_cost(fixed, a, b, peds, self.cfg.d_pr_min)
    }

    /// An earlier route — `nodes`, graph nodes from its v_bot to the goal, as
    /// [`TreePath::nodes`] — continued from `p` at today's costs: `p` joined (as
    /// [`Rrtx::best_join`] joins, within the same radius) to the route's node minimising
    /// `join cost + cost of the rest of the route`, each segment costed now. `None` when no
    /// node of the route is joinable or the rest of the route is blocked. The tree is not
    /// touched: the route is what an earlier tree held, costed as RRTx costs edges.
    pub fn route_from(&self, p: Vec2, nodes: &[NodeId]) -> Option<TreePath> {
        if nodes.last() != Some(&self.goal) {
            return None;
        }
        let pos = |k: usize| self.graph.nodes[nodes[k] as usize].pos;
        // rest[k]: the cost from nodes[k] to the goal along the route.
        let mut rest = vec![0.0; nodes.len()];
        for k in (0..nodes.len() - 1).rev() {
            rest[k] = rest[k + 1] + self.straight_cost(pos(k), pos(k + 1), &self.peds);
        }
        let radius = self.cfg.join_radius.max(self.r);
        let peds = self.join_pedestrians(p);
        let mut best: Option<(usize, f64)> = None;
        for (k, rest_k) in rest.iter().enumerate() {
            let pk = pos(k);
            let len = (pk - p).norm();
            if len > radius || !rest_k.is_finite() {
                continue;
            }
            if len >= super::DUPLICATE_TOLERANCE && !self.map.segment_free(p, pk) {
                continue;
            }
            let total = self.straight_cost(p, pk, &peds) + rest_k;
            if total.is_finite() && best.is_none_or(|(_, t)| total < t) {
                best = Some((k, total));
            }
        }
        let (k, total) = best?;
        let mut waypoints = vec![p];
        waypoints.extend((k..nodes.len()).map(pos).filter(|q| (q - p).norm() > 0.0));
        Some(TreePath {
            length: waypoints.windows(2).map(|w| (w[1] - w[0]).norm()).sum(),
            waypoints,
            nodes: nodes[k..].to_vec(),
            cost: total,
        })
    }

    /// The cheapest way from `p` to the goal that keeps to an earlier route's side, as
    /// `accept` judges a route's waypoints. Candidates: `p` joined to a node `k` of the
    /// earlier route `nodes` (as [`Rrtx::route_from`] joins, within the same radius), along
    /// the route to a node `j ≥ k`, optionally one graph edge on from `j`, then along the
    /// tree to the goal (`j` the goal: the whole earlier route). So when a pedestrian now
    /// blocks the earlier route, the ways around them that leave it before the block are
    /// candidates, and the side is kept if one of them keeps it. Candidates are costed now
    /// and tried cheapest first, at most [`MAX_SIDE_CANDIDATES`] of them (∞ ones never);
    /// `None` when `accept` takes none.
    pub fn continue_route(
        &self,
        p: Vec2,
        nodes: &[NodeId],
        accept: impl Fn(&[Vec2]) -> bool,
    ) -> Option<TreePath> {
        if nodes.last() != Some(&self.goal) {
            return None;
        }
        let pos = |k: usize| self.graph.nodes[nodes[k] as usize].pos;
        let seg: Vec<f64> = (0..nodes.len() - 1)
            .map(|k| self.straight_cost(pos(k), pos(k + 1), &self.peds))
            .collect();
        let mut tails = vec![f64::NAN; self.graph.nodes.len()];
        let radius = self.cfg.join_radius.max(self.r);
        let peds = self.join_pedestrians(p);
        let mut cands: Vec<Candidate> = Vec::new();
        for k in 0..nodes.len() {
            let len = (pos(k) - p).norm();
            if len > radius
                || (len >= super::DUPLICATE_TOLERANCE && !self.map.segment_free(p, pos(k)))
            {
                continue;
            }
            let mut along = self.straight_cost(p, pos(k), &peds);
            for j in k..nodes.len() {
                if !along.is_finite() {
                    break;
                }
                let v = nodes[j];
                let cost = along + self.tail_cost(v, &mut tails);
                cands.push(Candidate {
                    cost,
                    k,
                    j,
                    via: None,
                });
                for a in self.graph.nodes[v as usize].out_neighbours() {
                    let cost = along + self.graph.cost(a.edge) + self.tail_cost(a.node, &mut tails);
                    cands.push(Candidate {
                        cost,
                        k,
                        j,
                        via: Some(a.node),
                    });
                }
                if j + 1 < nodes.len() {
                    along += seg[j];
                }
            }
        }
        cands.retain(|c| c.cost.is_finite());
        cands.sort_by(|a, b| a.cost.total_cmp(&b.cost));
        cands.truncate(MAX_SIDE_CANDIDATES);
        cands.into_iter().find_map(|c| {
            let mut ids: Vec<NodeId> = nodes[c.k..=c.j].to_vec();
            let mut v = nodes[c.j];
            if let Some(u) = c.via {
                ids.push(u);
                v = u;
            }
            while let Some(parent) = self.parent_of(v) {
                ids.push(parent);
                v = parent;
            }
            let mut waypoints = vec![p];
            for &v in &ids {
                let q = self.graph.nodes[v as usize].pos;
                if (q - waypoints[waypoints.len() - 1]).norm() > super::DUPLICATE_TOLERANCE {
                    waypoints.push(q);
                }
            }
            accept(&waypoints).then(|| TreePath {
                length: waypoints.windows(2).map(|w| (w[1] - w[0]).norm()).sum(),
                waypoints,
                nodes: ids,
                cost: c.cost,
            })
        })
    }

    /// The cost of the tree's way from `v` to the goal, its edges as they stand (∞ when one
    /// is blocked or the walk does not reach the goal), `memo` (NaN: not known yet, sized to
    /// the nodes) keeping every node's figure on the way.
    fn tail_cost(&self, v: NodeId, memo: &mut [f64]) -> f64 {
        let mut chain = Vec::new();
        let mut u = v;
        let base = loop {
            if !memo[u as usize].is_nan() {
                break memo[u as usize];
            }
            if u == self.goal {
                break 0.0;
            }
            chain.push(u);
            match self.parent_of(u) {
                Some(parent) if chain.len() <= self.graph.nodes.len() => u = parent,
                _ => break f64::INFINITY,
            }
        };
        let mut acc = base;
        for &w in chain.iter().rev() {
            let n = &self.graph.nodes[w as usize];
            acc += if n.parent == super::NONE {
                f64::INFINITY
            } else {
                self.graph.cost(n.parent_edge)
            };
            memo[w as usize] = acc;
        }
        if v == self.goal {
            0.0
        } else {
            memo[v as usize]
        }
    }

    /// The path from `p` joined at `join` along parents to the goal.
    pub fn tree_path(&self, p: Vec2, join: Join) -> Result<TreePath, PathFailure> {
        if !self.graph.nodes[join.node as usize].lmc.is_finite() {
            return Err(PathFailure::GoalUnreachable);
        }
        let mut waypoints = vec![p];
        let mut ids = Vec::new();
        let mut cost = join.cost;
        let mut v = join.node;
        let limit = self.graph.nodes.len();
        loop {
            let n = &self.graph.nodes[v as usize];
            if (n.pos - waypoints[waypoints.len() - 1]).norm() > super::DUPLICATE_TOLERANCE {
                waypoints.push(n.pos);
            }
            ids.push(v);
            if v == self.goal {
                break;
            }
            let Some(parent) = self.parent_of(v) else {
                return Err(PathFailure::BrokenTree);
            };
            let c = self.graph.cost(n.parent_edge);
            if !c.is_finite() || ids.len() > limit {
                return Err(PathFailure::BrokenTree);
            }
            cost += c;
            v = parent;
        }
        let length = waypoints.windows(2).map(|w| (w[1] - w[0]).norm()).sum();
        Ok(TreePath {
            waypoints,
            nodes: ids,
            cost,
            length,
        })
    }
}
