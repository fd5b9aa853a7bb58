//! The RRTx graph G = (V, E) and its tree T, in arenas indexed by `u32` ids.
//!
//! Each node keeps the four neighbour sets of eq. 3.5: original out/in `N₀⁺, N₀⁻` (fixed
//! when the node was inserted) and running out/in `N_r⁺, N_r⁻` (gained when later nodes were
//! inserted; running out-neighbours are culled as the ball shrinks). An edge record is shared
//! by the two directions of a pair of nodes, since in the plane both directions have the
//! same trajectory and cost: when node `a` is inserted next to an older node `b`, the
//! direction `a → b` is `b ∈ N₀⁺(a)`, `a ∈ N_r⁻(b)`, and `b → a` is `a ∈ N_r⁺(b)`,
//! `b ∈ N₀⁻(a)`. Only `b → a` can be culled, so an edge record is never dropped.

use folla_types::Vec2;

/// Index of a node in the arena.
pub type NodeId = u32;
/// Index of an edge in the arena.
pub type EdgeId = u32;
/// "No node" (no parent).
pub const NONE: NodeId = u32::MAX;

/// One entry of a neighbour set: the neighbour and the edge leading to it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Adj {
    pub node: NodeId,
    pub edge: EdgeId,
}

/// A node of G.
///
/// The fields the rewiring cascade reads of every neighbour it scans (`lmc`, `parent`,
/// `orphan`) come first and the record is cache-line aligned, so that a scan loads one line
/// per neighbour.
#[derive(Debug, Clone)]
#[repr(C, align(64))]
pub struct Node {
    /// One-step look-ahead cost-to-goal `lmc(v) = min_u d_π(v, u) + lmc(u)`.
    pub lmc: f64,
    /// Cost-to-goal through the tree, as last made consistent.
    pub g: f64,
    /// p⁺_T(v), or [`NONE`].
    pub parent: NodeId,
    /// The edge v → parent (meaningless when there is no parent).
    pub parent_edge: EdgeId,
    /// Member of the orphan set V_T^c (only between addNewObstacle and propagateDescendants).
    pub orphan: bool,
    pub pos: Vec2,
    /// C⁻_T(v).
    pub children: Vec<NodeId>,
    pub out0: Vec<Adj>,
    pub outr: Vec<Adj>,
    pub in0: Vec<Adj>,
    pub inr: Vec<Adj>,
    /// The ball radius and parent of the last cullNeighbours pass over `outr`, cleared when
    /// `outr` gains an entry: a pass with the same radius and parent would cull nothing, so
    /// it is skipped (the cascade calls cullNeighbours on the same nodes many times at one
    /// radius).
    pub culled_at: Option<(f64, NodeId)>,
}

impl Node {
    pub fn new(pos: Vec2) -> Self {
        Self {
            pos,
            g: f64::INFINITY,
            lmc: f64::INFINITY,
            parent: NONE,
            parent_edge: 0,
            children: Vec::new(),
            out0: Vec::new(),
            outr: Vec::new(),
            in0: Vec::new(),
            inr: Vec::new(),
            orphan: false,
            culled_at: None,
        }
    }

    /// N⁺(v) = N₀⁺(v) ∪ N_r⁺(v).
    pub fn out_neighbours(&self) -> impl Iterator<Item = &Adj> {
        self.out0.iter().chain(self.outr.iter())
    }

    /// N⁻(v) = N₀⁻(v) ∪ N_r⁻(v).
    pub fn in_neighbours(&self) -> impl Iterator<Item = &Adj> {
        self.in0.iter().chain(self.inr.iter())
    }
}

/// An edge of G (both directions of one pair of nodes): its ends. Its length and cost are
/// kept apart ([`Graph::len`], [`Graph::cost`]), packed, since the cascade reads the cost
/// of every neighbour edge it scans and little else.
#[derive(Debug, Clone, Copy)]
pub struct Edge {
    /// The node that was inserted when the edge was made.
    pub a: NodeId,
    /// The older node.
    pub b: NodeId,
    /// The direction `b → a` (a running out-neighbour of b) has not been culled.
    pub ba_alive: bool,
}

/// The arenas.
#[derive(Debug, Clone, Default)]
pub struct Graph {
    pub nodes: Vec<Node>,
    pub edges: Vec<Edge>,
    /// Per edge, its original length ‖a − b‖, m.
    lens: Vec<f64>,
    /// Per edge, its static cost: the length plus the wall clearance cost
    /// ([`crate::wall_cost`]), fixed since walls do not move.
    statics: Vec<f64>,
    /// Per edge, its current cost d_π: the static cost, inflated by predicted pedestrian
    /// areas (eq. 3.9), or ∞ while a pedestrian's current virtual box blocks it.
    costs: Vec<f64>,
}

impl Graph {
    pub fn add_node(&mut self, pos: Vec2) -> NodeId {
        self.nodes.push(Node::new(pos));
        (self.nodes.len() - 1) as NodeId
    }

    /// [`Graph::add_node`] with room for `edges` original neighbours (`N₀⁺`, `N₀⁻`), the
    /// number [`Graph::add_edge`] is about to add: one allocation each instead of a doubling
    /// series.
    pub fn add_node_with_capacity(&mut self, pos: Vec2, edges: usize) -> NodeId {
        let mut n = Node::new(pos);
        n.out0.reserve_exact(edges);
        n.in0.reserve_exact(edges);
        self.nodes.push(n);
        (self.nodes.len() - 1) as NodeId
    }

    /// Adds the edge pair between the new node `a` and the older node `b` to the four
    /// neighbour sets (figure 3.2, lines 7–13).
    pub fn add_edge(
        &mut self,
        a: NodeId,
        b: NodeId,
        len: f64,
        static_cost: f64,
        cost: f64,
    ) -> EdgeId {
        let e = self.edges.len() as EdgeId;
        self.edges.push(Edge {
            a,
            b,
            ba_alive: true,
        });
        self.lens.push(len);
        self.statics.push(static_cost);
        self.costs.push(cost);
        self.nodes[a as usize].out0.push(Adj { node: b, edge: e });
        let nb = &mut self.nodes[b as usize];
        nb.inr.push(Adj { node: a, edge: e });
        nb.outr.push(Adj { node: a, edge: e });
        nb.culled_at = None;
        self.nodes[a as usize].in0.push(Adj { node: b, edge: e });
        e
    }

    pub fn cost(&self, e: EdgeId) -> f64 {
        self.costs[e as usize]
    }

    pub fn set_cost(&mut self, e: EdgeId, cost: f64) {
        self.costs[e as usize] = cost;
    }

    pub fn len(&self, e: EdgeId) -> f64 {
        self.lens[e as usize]
    }

    /// The static cost of `e` (length and wall clearance cost), which eq. 3.9 inflates.
    pub fn static_cost(&self, e: EdgeId) -> f64 {
        self.statics[e as usize]
    }

    /// makeParentOf(p, v): v's parent becomes p through edge `e` (v → p).
    pub fn make_parent_of(&mut self, p: NodeId, v: NodeId, e: EdgeId) {
        self.detach_from_parent(v);
        let node = &mut self.nodes[v as usize];
        node.parent = p;
        node.parent_edge = e;
        self.nodes[p as usize].children.push(v);
    }

    /// Removes v from its parent's child set and clears its parent.
    pub fn detach_from_parent(&mut self, v: NodeId) {
        let old = self.nodes[v as usize].parent;
        if old != NONE {
            let ch = &mut self.nodes[old as usize].children;
            if let Some(i) = ch.iter().position(|&c| c == v) {
                ch.swap_remove(i);
            }
            self.nodes[v as usize].parent = NONE;
        }
    }
}
