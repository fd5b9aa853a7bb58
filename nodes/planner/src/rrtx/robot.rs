//! updateRobot (v_bot) and path extraction from the wheelchair's actual position.
//!
//! Deviation from the thesis (docs/thesis.md, "Replanning from the wheelchair"): the thesis
//! starts a replanned trajectory at the graph node nearest the wheelchair; here the
//! wheelchair's actual position is joined to the tree by a straight edge to the node
//! minimising `join cost + lmc`, so the reference does not jump. That node is v_bot.

use super::graph::NodeId;
use super::{edge_cost, Rrtx};
use folla_types::Vec2;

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
        let peds: Vec<_> = self
            .peds
            .iter()
            .filter(|q| (q.position - p).norm() >= q.box_radius)
            .copied()
            .collect();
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
            let cost = edge_cost(len, p, pu, &peds, self.cfg.d_pr_min);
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
