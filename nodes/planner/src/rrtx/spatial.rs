//! Uniform-grid spatial indexes over the (bounded) sampling region: one for nodes (one
//! insert per iteration, radius and nearest queries) and one for edges (bounding-box
//! queries, to find the edges a pedestrian's predicted area may touch).
//!
//! A grid hash suits RRTx better than a k-d tree here: inserts are O(1) and never rebalance,
//! and duplicate samples (refused before insertion anyway) cannot degrade it.

use folla_types::Vec2;

use super::graph::{EdgeId, NodeId};

#[derive(Debug, Clone)]
struct CellGrid {
    origin: Vec2,
    cell: f64,
    nx: usize,
    ny: usize,
}

impl CellGrid {
    fn new(bounds: [f64; 4], cell: f64) -> Self {
        let [x0, y0, x1, y1] = bounds;
        let nx = (((x1 - x0) / cell).ceil() as usize).max(1);
        let ny = (((y1 - y0) / cell).ceil() as usize).max(1);
        Self {
            origin: Vec2::new(x0, y0),
            cell,
            nx,
            ny,
        }
    }

    /// Cell coordinates of `p`, clamped into the grid.
    fn coords(&self, p: Vec2) -> (usize, usize) {
        let q = (p - self.origin) / self.cell;
        let cx = if q.x.is_finite() && q.x > 0.0 {
            (q.x as usize).min(self.nx - 1)
        } else {
            0
        };
        let cy = if q.y.is_finite() && q.y > 0.0 {
            (q.y as usize).min(self.ny - 1)
        } else {
            0
        };
        (cx, cy)
    }

    /// Inclusive cell range covering the box `[xmin, ymin, xmax, ymax]`.
    fn range(&self, bb: [f64; 4]) -> (usize, usize, usize, usize) {
        let (a, b) = self.coords(Vec2::new(bb[0], bb[1]));
        let (c, d) = self.coords(Vec2::new(bb[2], bb[3]));
        (a, b, c, d)
    }
}

/// Node index: node ids bucketed by the cell holding their position, each stored with its
/// position (queries then read one contiguous list per cell instead of the node arena).
#[derive(Debug, Clone)]
pub struct NodeGrid {
    grid: CellGrid,
    cells: Vec<Vec<(NodeId, Vec2)>>,
}

impl NodeGrid {
    pub fn new(bounds: [f64; 4], cell: f64) -> Self {
        let grid = CellGrid::new(bounds, cell);
        let cells = vec![Vec::new(); grid.nx * grid.ny];
        Self { grid, cells }
    }

    pub fn insert(&mut self, id: NodeId, p: Vec2) {
        let (cx, cy) = self.grid.coords(p);
        self.cells[cy * self.grid.nx + cx].push((id, p));
    }

    /// Appends to `out` the ids of nodes within distance `r` of `p` (inclusive), in
    /// cell-then-insertion order (deterministic).
    pub fn near(&self, p: Vec2, r: f64, out: &mut Vec<NodeId>) {
        let (x0, y0, x1, y1) = self.grid.range([p.x - r, p.y - r, p.x + r, p.y + r]);
        let r2 = r * r;
        for cy in y0..=y1 {
            let row = cy * self.grid.nx;
            for cell in &self.cells[row + x0..=row + x1] {
                for &(id, q) in cell {
                    if (q - p).norm_squared() <= r2 {
                        out.push(id);
                    }
                }
            }
        }
    }

    /// The nearest node to `p` and its distance (ties: the lower id), searching rings of
    /// cells outwards until no closer node can exist.
    pub fn nearest(&self, p: Vec2) -> Option<(NodeId, f64)> {
        let (cx, cy) = self.grid.coords(p);
        let mut best: Option<(NodeId, f64)> = None;
        let max_ring = self.grid.nx.max(self.grid.ny);
        for ring in 0..=max_ring {
            // Every node in ring k is at least (k - 1) cells away from p.
            if let Some((_, d)) = best {
                if (ring as f64 - 1.0) * self.grid.cell > d {
                    break;
                }
            }
            let (rx0, rx1) = (cx as i64 - ring as i64, cx as i64 + ring as i64);
            let (ry0, ry1) = (cy as i64 - ring as i64, cy as i64 + ring as i64);
            for y in ry0..=ry1 {
                if y < 0 || y >= self.grid.ny as i64 {
                    continue;
                }
                let on_edge_row = y == ry0 || y == ry1;
                let mut x = rx0;
                while x <= rx1 {
                    if x >= 0 && x < self.grid.nx as i64 {
                        for &(id, q) in &self.cells[y as usize * self.grid.nx + x as usize] {
                            let d = (q - p).norm();
                            let better = match best {
                                None => true,
                                Some((bid, bd)) => d < bd || (d == bd && id < bid),
                            };
                            if better {
                                best = Some((id, d));
                            }
                        }
                    }
                    // Interior rows of a ring only have their two end cells.
                    x = if on_edge_row || x == rx1 { x + 1 } else { rx1 };
                }
            }
        }
        best
    }
}

/// Edge index: edge ids registered in every cell their bounding box overlaps.
///
/// Queries mark cells, then the edges of the marked cells in a bit set (one bit per edge
/// id) rather than listing them: several overlapping boxes (a pedestrian's area before and
/// after it moved) then visit each cell and report each edge once, and the marked edges
/// come out in ascending id order without a sort (an obstacle update marks tens of
/// thousands).
#[derive(Debug, Clone)]
pub struct EdgeGrid {
    grid: CellGrid,
    cells: Vec<Vec<EdgeId>>,
    marked: Vec<u64>,
    /// Cells marked by [`EdgeGrid::mark_bbox`] since the last [`EdgeGrid::take_marked`].
    marked_cells: Vec<bool>,
    /// Per node id, the cell holding it: an edge's bounding box covers the cells between
    /// its ends' cells (cell coordinates are monotone in position), so inserting an edge
    /// needs no arithmetic.
    node_cells: Vec<(u32, u32)>,
}

impl EdgeGrid {
    pub fn new(bounds: [f64; 4], cell: f64) -> Self {
        let grid = CellGrid::new(bounds, cell);
        let cells = vec![Vec::new(); grid.nx * grid.ny];
        Self {
            cells,
            marked: Vec::new(),
            marked_cells: vec![false; grid.nx * grid.ny],
            node_cells: Vec::new(),
            grid,
        }
    }

    /// Registers node `id` at `p`; nodes are added in id order (0, 1, …), each once.
    pub fn add_node(&mut self, id: NodeId, p: Vec2) {
        debug_assert_eq!(id as usize, self.node_cells.len());
        let (cx, cy) = self.grid.coords(p);
        self.node_cells.push((cx as u32, cy as u32));
    }

    /// Registers edge `id` between the nodes `a` and `b` (both added) in every cell its
    /// bounding box overlaps.
    pub fn insert(&mut self, id: EdgeId, a: NodeId, b: NodeId) {
        let (ax, ay) = self.node_cells[a as usize];
        let (bx, by) = self.node_cells[b as usize];
        let (x0, x1) = (ax.min(bx) as usize, ax.max(bx) as usize);
        let (y0, y1) = (ay.min(by) as usize, ay.max(by) as usize);
        for cy in y0..=y1 {
            let row = cy * self.grid.nx;
            for cell in &mut self.cells[row + x0..=row + x1] {
                cell.push(id);
            }
        }
        let word = id as usize / 64;
        if self.marked.len() <= word {
            self.marked.resize(word + 1, 0);
        }
    }

    /// Marks the edges registered in cells overlapping `bb`.
    pub fn mark_bbox(&mut self, bb: [f64; 4]) {
        let (x0, y0, x1, y1) = self.grid.range(bb);
        for cy in y0..=y1 {
            let row = cy * self.grid.nx;
            self.marked_cells[row + x0..=row + x1].fill(true);
        }
    }

    /// Appends the edges of the cells marked since the last call, in ascending id order,
    /// and clears the marks.
    pub fn take_marked(&mut self, out: &mut Vec<EdgeId>) {
        for (cell, marked) in self.cells.iter().zip(self.marked_cells.iter_mut()) {
            if std::mem::take(marked) {
                for &e in cell {
                    self.marked[e as usize / 64] |= 1 << (e % 64);
                }
            }
        }
        for (w, bits) in self.marked.iter_mut().enumerate() {
            let mut b = std::mem::take(bits);
            while b != 0 {
                out.push((w * 64) as EdgeId + b.trailing_zeros());
                b &= b - 1;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn near_and_nearest_match_brute_force() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let pts: Vec<Vec2> = (0..500)
            .map(|_| Vec2::new(rng.gen_range(0.0..10.0), rng.gen_range(0.0..5.0)))
            .collect();
        let mut g = NodeGrid::new([0.0, 0.0, 10.0, 5.0], 0.3);
        for (i, p) in pts.iter().enumerate() {
            g.insert(i as NodeId, *p);
        }
        for _ in 0..100 {
            let q = Vec2::new(rng.gen_range(-1.0..11.0), rng.gen_range(-1.0..6.0));
            let r = rng.gen_range(0.0..1.5);
            let mut got = Vec::new();
            g.near(q, r, &mut got);
            got.sort();
            let want: Vec<NodeId> = (0..pts.len() as NodeId)
                .filter(|&i| (pts[i as usize] - q).norm() <= r)
                .collect();
            assert_eq!(got, want);
            let (n, d) = g.nearest(q).unwrap();
            let best = pts
                .iter()
                .map(|p| (p - q).norm())
                .fold(f64::INFINITY, f64::min);
            assert!((d - best).abs() < 1e-12, "nearest {n}: {d} vs {best}");
        }
    }

    #[test]
    fn edge_queries_report_each_edge_once() {
        let mut g = EdgeGrid::new([0.0, 0.0, 4.0, 4.0], 0.5);
        let pts = [
            Vec2::new(0.1, 0.1),
            Vec2::new(1.9, 0.1),
            Vec2::new(3.0, 3.0),
            Vec2::new(3.2, 3.9),
            Vec2::new(0.2, 0.2),
            Vec2::new(0.3, 0.3),
        ];
        for (i, p) in pts.iter().enumerate() {
            g.add_node(i as NodeId, *p);
        }
        g.insert(0, 0, 1);
        g.insert(1, 2, 3);
        g.insert(70, 4, 5);
        let mut out = Vec::new();
        g.mark_bbox([0.0, 0.0, 2.0, 1.0]);
        g.mark_bbox([1.0, 0.0, 2.0, 1.0]);
        g.take_marked(&mut out);
        assert_eq!(out, vec![0, 70]);
        out.clear();
        g.take_marked(&mut out);
        assert!(out.is_empty(), "marks are cleared");
        g.mark_bbox([3.1, 3.5, 3.3, 3.6]);
        g.take_marked(&mut out);
        assert_eq!(out, vec![1]);
    }
}
