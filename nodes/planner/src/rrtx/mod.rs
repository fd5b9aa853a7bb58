//! RRTx (Otte & Frazzoli, IJRR 2016; thesis section 3.1.2, figures 3.1–3.10): a graph of
//! samples rooted at the goal whose shortest-path tree is repaired in place when obstacles
//! (here: pedestrians) move.
//!
//! Files follow the procedures: `extend` (randomNode, nearest, saturate, extend, findParent),
//! `rewire` (rewireNeighbours, cullNeighbours, reduceInconsistency, updateLMC,
//! verifyQueue), `obstacles` (the pedestrian model of 3.1.3, updateObstacles with
//! addNewObstacle / removeObstacle, propagateDescendants, verifyOrphan), `robot`
//! (updateRobot and path extraction).

mod extend;
pub mod graph;
mod obstacles;
pub mod queue;
mod rewire;
mod robot;
pub mod spatial;

pub use crate::collision::PedestrianShape;
pub use crate::edge_cost::edge_cost;
pub use graph::{EdgeId, NodeId, NONE};
pub use robot::{Join, PathFailure, TreePath};

use crate::collision::StaticMap;
use crate::params::PlannerParams;
use crate::wall_cost::WallCost;
use folla_types::Vec2;
use graph::Graph;
use queue::{Key, Queue};
use rand_chacha::ChaCha8Rng;
use spatial::{EdgeGrid, NodeGrid};

/// Samples closer than this to an existing node are refused as duplicates, m.
pub const DUPLICATE_TOLERANCE: f64 = 1e-9;

/// What one call of [`Rrtx::grow`] did.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct GrowReport {
    /// Main-loop iterations run.
    pub iterations: u32,
    /// Samples inserted into the graph.
    pub added: u32,
    /// Samples refused: in a static obstacle.
    pub in_obstacle: u32,
    /// Samples refused: no collision-free parent within the ball.
    pub no_parent: u32,
    /// Samples refused: duplicates of an existing node.
    pub duplicate: u32,
}

/// What one obstacle update changed.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct ObstacleUpdateReport {
    /// Candidate edges whose cost was checked: those registered in the edge-index cells
    /// overlapping the old and new predicted areas of the pedestrians that changed.
    pub edges_examined: usize,
    /// Edges whose cost went down (removeObstacle path).
    pub decreased: usize,
    /// Edges whose cost went up (addNewObstacle path).
    pub increased: usize,
    /// Nodes orphaned (before propagation to descendants).
    pub orphaned: usize,
    /// Nodes that left the tree, descendants included (propagateDescendants).
    pub orphaned_total: usize,
}

/// Size and queue statistics.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RrtxStats {
    pub nodes: usize,
    pub edges: usize,
    pub queue: usize,
    pub ball_radius: f64,
    /// Work done so far (a machine-independent cost measure).
    pub work: Work,
}

/// Cumulative work counters.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Work {
    /// Nodes popped from Q by reduceInconsistency.
    pub pops: u64,
    /// Neighbour entries scanned by rewireNeighbours and updateLMC.
    pub scans: u64,
}

/// The RRTx state: graph, tree, queue, indexes, pedestrians, sampler.
#[derive(Debug, Clone)]
pub struct Rrtx {
    pub(crate) cfg: PlannerParams,
    pub(crate) map: StaticMap,
    pub(crate) graph: Graph,
    pub(crate) queue: Queue,
    pub(crate) node_grid: NodeGrid,
    pub(crate) edge_grid: EdgeGrid,
    /// Per node, its [`StaticMap::free_radius`] (the map never changes).
    pub(crate) free_radius: Vec<f64>,
    /// Per node, its position: the nodes' own copies, packed, for the obstacle update's
    /// pass over tens of thousands of edges (a node record spans several cache lines).
    pub(crate) positions: Vec<Vec2>,
    pub(crate) goal: NodeId,
    pub(crate) v_bot: Option<NodeId>,
    /// Current shrinking-ball radius r.
    pub(crate) r: f64,
    /// V_T^c.
    pub(crate) orphans: Vec<NodeId>,
    /// Current pedestrians, sorted by id.
    pub(crate) peds: Vec<PedestrianShape>,
    pub(crate) rng: ChaCha8Rng,
    pub(crate) work: Work,
    scratch: Vec<NodeId>,
    /// extend's candidate edges (neighbour, length, static cost, cost), kept to reuse the
    /// allocation.
    cand_scratch: Vec<(NodeId, f64, f64, f64)>,
    /// The wall clearance cost of the edges' static costs.
    pub(crate) wall_cost: WallCost,
    update_scratch: obstacles::UpdateScratch,
}

impl Rrtx {
    /// A graph holding only the goal node (the tree's root, g = lmc = 0). The caller has
    /// checked that the goal is free and the parameters valid.
    pub fn new(
        cfg: PlannerParams,
        map: StaticMap,
        goal: Vec2,
        peds: Vec<PedestrianShape>,
        rng: ChaCha8Rng,
    ) -> Self {
        let bounds = map.bounds();
        let node_cell = (cfg.delta / 4.0).max(0.05);
        let edge_cell = (cfg.delta / 2.0).max(0.1);
        let mut s = Self {
            wall_cost: WallCost::from_params(&cfg),
            node_grid: NodeGrid::new(bounds, node_cell),
            edge_grid: EdgeGrid::new(bounds, edge_cell),
            free_radius: Vec::new(),
            positions: Vec::new(),
            cfg,
            map,
            graph: Graph::default(),
            queue: Queue::default(),
            goal: 0,
            v_bot: None,
            r: 0.0,
            orphans: Vec::new(),
            peds,
            rng,
            work: Work::default(),
            scratch: Vec::new(),
            cand_scratch: Vec::new(),
            update_scratch: Default::default(),
        };
        s.goal = s.add_node(goal, 0, s.map.free_radius(goal));
        let root = &mut s.graph.nodes[s.goal as usize];
        root.g = 0.0;
        root.lmc = 0.0;
        s.r = s.shrinking_ball_radius();
        s
    }

    /// Hands the sampler over (to a rebuilt graph after a new goal).
    pub fn into_rng(self) -> ChaCha8Rng {
        self.rng
    }

    pub fn goal(&self) -> NodeId {
        self.goal
    }

    pub fn goal_position(&self) -> Vec2 {
        self.graph.nodes[self.goal as usize].pos
    }

    pub fn v_bot(&self) -> Option<NodeId> {
        self.v_bot
    }

    pub fn map(&self) -> &StaticMap {
        &self.map
    }

    pub fn pedestrians(&self) -> &[PedestrianShape] {
        &self.peds
    }

    pub fn node_count(&self) -> usize {
        self.graph.nodes.len()
    }

    pub fn stats(&self) -> RrtxStats {
        RrtxStats {
            nodes: self.graph.nodes.len(),
            edges: self.graph.edges.len(),
            queue: self.queue.len(),
            ball_radius: self.r,
            work: self.work,
        }
    }

    /// Position of node `v`.
    pub fn position(&self, v: NodeId) -> Vec2 {
        self.graph.nodes[v as usize].pos
    }

    /// `(g, lmc)` of node `v`.
    pub fn costs(&self, v: NodeId) -> (f64, f64) {
        let n = &self.graph.nodes[v as usize];
        (n.g, n.lmc)
    }

    /// Parent of `v` in the tree.
    pub fn parent(&self, v: NodeId) -> Option<NodeId> {
        let p = self.graph.nodes[v as usize].parent;
        (p != NONE).then_some(p)
    }

    /// Node positions in insertion order (the goal first).
    pub fn positions(&self) -> impl Iterator<Item = Vec2> + '_ {
        self.graph.nodes.iter().map(|n| n.pos)
    }

    /// Tree edges (child, parent) as segments, in node order — for `~/markers`.
    pub fn tree_segments(&self) -> Vec<(Vec2, Vec2)> {
        self.graph
            .nodes
            .iter()
            .filter(|n| n.parent != NONE)
            .map(|n| (n.pos, self.graph.nodes[n.parent as usize].pos))
            .collect()
    }

    /// shrinkingBallRadius (eq. 3.4 with the exponent 1/d, d = 2, restored as in docs/thesis.md):
    /// `r = min(γ (log|V| / |V|)^(1/2), δ)`.
    ///
    /// Deviation from the thesis: |V| counts the sample being inserted and is at least 2,
    /// since with the goal alone log 1 = 0 would give a zero ball.
    pub fn shrinking_ball_radius(&self) -> f64 {
        let n = (self.graph.nodes.len() + 1).max(2) as f64;
        (self.cfg.gamma * (n.ln() / n).sqrt()).min(self.cfg.delta) // eq. 3.4
    }

    /// Adds a node at `p` to the graph and the indexes, with room for `edges` original
    /// neighbours; `free_radius` is `self.map.free_radius(p)` (the caller may have it).
    pub(crate) fn add_node(&mut self, p: Vec2, edges: usize, free_radius: f64) -> NodeId {
        let id = self.graph.add_node_with_capacity(p, edges);
        self.node_grid.insert(id, p);
        self.edge_grid.add_node(id, p);
        self.free_radius.push(free_radius);
        self.positions.push(p);
        id
    }

    pub(crate) fn key(&self, v: NodeId) -> Key {
        let n = &self.graph.nodes[v as usize];
        Key(n.g.min(n.lmc), n.g)
    }

    /// verifyQueue(v): insert v into Q or update its key.
    pub(crate) fn verify_queue(&mut self, v: NodeId) {
        let k = self.key(v);
        self.queue.push_or_update(v, k);
    }

    pub(crate) fn take_scratch(&mut self) -> Vec<NodeId> {
        let mut s = std::mem::take(&mut self.scratch);
        s.clear();
        s
    }

    pub(crate) fn give_scratch(&mut self, s: Vec<NodeId>) {
        self.scratch = s;
    }

    /// Shortest cost-to-goal of every node over the graph's current out-neighbour sets and
    /// edge costs (Dijkstra from the goal on reversed edges) — the reference the tree is
    /// checked against in the tests. O((|V| + |E|) log |V|).
    pub fn graph_shortest_costs(&self) -> Vec<f64> {
        use std::cmp::Reverse;
        use std::collections::BinaryHeap;
        #[derive(PartialEq)]
        struct D(f64);
        impl Eq for D {}
        impl PartialOrd for D {
            fn partial_cmp(&self, o: &Self) -> Option<std::cmp::Ordering> {
                Some(self.cmp(o))
            }
        }
        impl Ord for D {
            fn cmp(&self, o: &Self) -> std::cmp::Ordering {
                self.0.total_cmp(&o.0)
            }
        }
        let n = self.graph.nodes.len();
        // Reverse adjacency: for each directed edge v → u, an entry u ← v.
        let mut rev: Vec<Vec<(NodeId, f64)>> = vec![Vec::new(); n];
        for (v, node) in self.graph.nodes.iter().enumerate() {
            for a in node.out_neighbours() {
                rev[a.node as usize].push((v as NodeId, self.graph.cost(a.edge)));
            }
        }
        let mut dist = vec![f64::INFINITY; n];
        dist[self.goal as usize] = 0.0;
        let mut heap = BinaryHeap::new();
        heap.push(Reverse((D(0.0), self.goal)));
        while let Some(Reverse((D(d), u))) = heap.pop() {
            if d > dist[u as usize] {
                continue;
            }
            for &(v, c) in &rev[u as usize] {
                let nd = d + c;
                if nd < dist[v as usize] {
                    dist[v as usize] = nd;
                    heap.push(Reverse((D(nd), v)));
                }
            }
        }
        dist
    }

    /// Checks the structural invariants; `Err` names the first violation. Used by the
    /// tests after every operation, and cheap enough for debugging (O(|V| + |E|)).
    ///
    /// - every tree node's parent is one of its out-neighbours, through a finite edge, and
    ///   the node is in its parent's child set (and vice versa);
    /// - no cycles: following parents from any node reaches the goal;
    /// - `lmc ≤ g` everywhere and `g − lmc ≤ ε` for every node outside Q;
    /// - v_bot (if any) is consistent: out of Q with `g = lmc`, or Q holds only keys not
    ///   below v_bot's (or only unreachable nodes).
    pub fn check_invariants(&self) -> Result<(), String> {
        let nodes = &self.graph.nodes;
        let eps = self.cfg.consistency_epsilon;
        for (i, n) in nodes.iter().enumerate() {
            let v = i as NodeId;
            if n.orphan {
                return Err(format!("node {v} still marked orphan"));
            }
            if !(n.lmc <= n.g || (n.lmc.is_infinite() && n.g.is_infinite())) {
                return Err(format!("node {v}: lmc {} > g {}", n.lmc, n.g));
            }
            if !self.queue.contains(v) && n.g - n.lmc > eps {
                return Err(format!(
                    "node {v} outside Q is inconsistent: g {} lmc {}",
                    n.g, n.lmc
                ));
            }
            if v == self.goal {
                if n.parent != NONE || n.lmc != 0.0 {
                    return Err("goal has a parent or a non-zero lmc".into());
                }
                continue;
            }
            if n.parent == NONE {
                if n.lmc.is_finite() {
                    return Err(format!("node {v} has finite lmc {} but no parent", n.lmc));
                }
                continue;
            }
            let p = n.parent;
            if !n
                .out_neighbours()
                .any(|a| a.node == p && a.edge == n.parent_edge)
            {
                return Err(format!("node {v}: parent {p} is not an out-neighbour"));
            }
            if !nodes[p as usize].children.contains(&v) {
                return Err(format!("node {v} missing from its parent {p}'s children"));
            }
            let c = self.graph.cost(n.parent_edge);
            if !c.is_finite() {
                return Err(format!("node {v}: parent edge has cost {c}"));
            }
            if n.lmc + 1e-9 * (1.0 + n.lmc.abs()) < c + nodes[p as usize].lmc {
                return Err(format!(
                    "node {v}: lmc {} below d + lmc(parent) = {}",
                    n.lmc,
                    c + nodes[p as usize].lmc
                ));
            }
        }
        for (i, n) in nodes.iter().enumerate() {
            for &c in &n.children {
                if nodes[c as usize].parent != i as NodeId {
                    return Err(format!("child {c} of {i} has another parent"));
                }
            }
        }
        // No cycles: depth along parents is bounded by |V|.
        let mut state = vec![0u8; nodes.len()]; // 0 unknown, 1 on current walk, 2 reaches goal
        state[self.goal as usize] = 2;
        for start in 0..nodes.len() {
            let mut walk = Vec::new();
            let mut v = start as NodeId;
            loop {
                match state[v as usize] {
                    2 => break,
                    1 => return Err(format!("parent cycle through node {v}")),
                    _ => {}
                }
                state[v as usize] = 1;
                walk.push(v);
                let p = nodes[v as usize].parent;
                if p == NONE {
                    break;
                }
                v = p;
            }
            for w in walk {
                state[w as usize] = 2;
            }
        }
        if let Some(b) = self.v_bot {
            let nb = &nodes[b as usize];
            let settled = !self.queue.contains(b) && nb.g == nb.lmc;
            let top_ok = match self.queue.peek() {
                None => true,
                Some((k, _)) => !k.less(&self.key(b)) || k.0.is_infinite(),
            };
            let unreachable =
                nb.g.is_infinite() && self.queue.peek().is_none_or(|(k, _)| k.0.is_infinite());
            if !(unreachable || (settled && top_ok)) {
                return Err(format!(
                    "v_bot {b} not settled: g {} lmc {} queued {} top {:?}",
                    nb.g,
                    nb.lmc,
                    self.queue.contains(b),
                    self.queue.peek()
                ));
            }
        }
        Ok(())
    }
}
