//! DBSCAN in the plane (Ester et al., KDD 1996) with a uniform grid of cell size ε, so each
//! neighbourhood query looks at 3 × 3 cells: ~linear for lidar points.
//!
//! Deterministic: points are visited in index order; clusters come out ordered by their
//! first (smallest-index) core point, each cluster's indices ascending.

use folla_types::Vec2;

const UNVISITED: u32 = u32::MAX;
const NOISE: u32 = u32::MAX - 1;
/// Largest number of grid cells along an axis.
const MAX_AXIS_CELLS: usize = 1024;

/// DBSCAN's clusters as one flat list: cluster `k` is `members()[starts[k]..starts[k + 1]]`
/// (reused between cycles, so a cycle allocates nothing once the buffers have grown).
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Clusters {
    members: Vec<usize>,
    starts: Vec<usize>,
}

impl Clusters {
    /// Number of clusters.
    pub fn len(&self) -> usize {
        self.starts.len().saturating_sub(1)
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The point indices of cluster `k`, ascending.
    pub fn get(&self, k: usize) -> &[usize] {
        &self.members[self.starts[k]..self.starts[k + 1]]
    }

    /// Every cluster in order, each as its ascending point indices.
    pub fn iter(&self) -> impl Iterator<Item = &[usize]> + '_ {
        self.starts.windows(2).map(|w| &self.members[w[0]..w[1]])
    }

    fn clear(&mut self) {
        self.members.clear();
        self.starts.clear();
    }
}

/// DBSCAN with reusable scratch space (keep one per node to avoid allocating every cycle).
#[derive(Debug, Clone, Default)]
pub struct Clusterer {
    /// Point indices sorted by cell (counting sort), and where each cell starts.
    order: Vec<u32>,
    cell_start: Vec<u32>,
    /// Each point's cell (padded grid index), computed once per cycle.
    cell_of: Vec<u32>,
    /// Per cell, points not yet in a cluster (unvisited or noise).
    cell_open: Vec<u32>,
    labels: Vec<u32>,
    queue: Vec<u32>,
    neighbours: Vec<u32>,
    grid: Grid,
}

/// A dense grid over the points' bounding box with one empty cell of padding on every side,
/// so the 3 × 3 cells around any point's cell exist: no bounds checks in the neighbour
/// search, and each row of three cells is one contiguous run of `order`.
#[derive(Debug, Clone, Copy, Default)]
struct Grid {
    origin_x: f64,
    origin_y: f64,
    inv: f64,
    /// Cells along x and y, padding included.
    cols: usize,
    rows: usize,
}

impl Grid {
    /// The padded index of `p`'s cell.
    fn cell(&self, p: &Vec2) -> usize {
        // In range by construction; clamp against rounding.
        let c = ((p.x - self.origin_x) * self.inv) as usize;
        let r = ((p.y - self.origin_y) * self.inv) as usize;
        (r.min(self.rows - 3) + 1) * self.cols + c.min(self.cols - 3) + 1
    }
}

impl Clusterer {
    pub fn new() -> Self {
        Self::default()
    }

    /// Clusters `points` (finite coordinates): a point with at least `min_points` points
    /// (itself included) within `eps` is a core point; clusters are the core points connected
    /// through ε-neighbourhoods plus the border points they reach. Noise is left out.
    /// Returns each cluster as point indices.
    pub fn cluster(&mut self, points: &[Vec2], eps: f64, min_points: usize) -> Vec<Vec<usize>> {
        let mut out = Clusters::default();
        self.cluster_into(points, eps, min_points, &mut out);
        out.iter().map(<[usize]>::to_vec).collect()
    }

    /// [`Clusterer::cluster`] into reused buffers.
    pub fn cluster_into(
        &mut self,
        points: &[Vec2],
        eps: f64,
        min_points: usize,
        out: &mut Clusters,
    ) {
        out.clear();
        let n = points.len();
        if n == 0 || eps.is_nan() || eps <= 0.0 {
            return;
        }
        self.build_grid(points, eps);
        self.labels.clear();
        self.labels.resize(n, UNVISITED);
        let eps2 = eps * eps;
        let mut clusters = 0u32;
        for start in 0..n {
            if self.labels[start] != UNVISITED {
                continue;
            }
            self.region(points, start, eps2);
            if self.neighbours.len() < min_points {
                self.labels[start] = NOISE;
                continue;
            }
            let id = clusters;
            clusters += 1;
            self.labels[start] = id;
            self.cell_open[self.cell_of[start] as usize] -= 1;
            self.queue.clear();
            self.absorb(id);
            while let Some(q) = self.queue.pop() {
                // Nothing left to absorb around q: its core status no longer matters.
                if self.all_taken_around(q as usize) {
                    continue;
                }
                self.region(points, q as usize, eps2);
                if self.neighbours.len() >= min_points {
                    self.absorb(id);
                }
            }
        }
        self.collect_members(clusters as usize, out);
    }

    /// Each cluster's members from the labels, by a counting sort on the label: ascending
    /// indices within a cluster without sorting, clusters in the order they were found.
    fn collect_members(&mut self, clusters: usize, out: &mut Clusters) {
        out.starts.resize(clusters + 1, 0);
        for &l in &self.labels {
            if (l as usize) < clusters {
                out.starts[l as usize + 1] += 1;
            }
        }
        for k in 0..clusters {
            out.starts[k + 1] += out.starts[k];
        }
        out.members.resize(out.starts[clusters], 0);
        // The next free slot of each cluster (the queue's buffer, idle now).
        let next = &mut self.queue;
        next.clear();
        next.extend(out.starts[..clusters].iter().map(|&s| s as u32));
        for (i, &l) in self.labels.iter().enumerate() {
            if (l as usize) < clusters {
                out.members[next[l as usize] as usize] = i;
                next[l as usize] += 1;
            }
        }
    }

    /// Labels the current neighbours with `id`: unvisited ones are queued for expansion, noise
    /// ones join as border points. Each point is queued at most once.
    fn absorb(&mut self, id: u32) {
        for &r in &self.neighbours {
            let l = &mut self.labels[r as usize];
            if *l == UNVISITED || *l == NOISE {
                if *l == UNVISITED {
                    self.queue.push(r);
                }
                *l = id;
                self.cell_open[self.cell_of[r as usize] as usize] -= 1;
            }
        }
    }

    /// Every point in the 3 × 3 cells around point `i`'s cell already belongs to a cluster.
    fn all_taken_around(&self, i: usize) -> bool {
        let (k, cols) = (self.cell_of[i] as usize, self.grid.cols);
        let open = &self.cell_open;
        [k - cols, k, k + cols]
            .iter()
            .all(|&m| (open[m - 1] | open[m] | open[m + 1]) == 0)
    }

    fn build_grid(&mut self, points: &[Vec2], eps: f64) {
        let (mut lo, mut hi) = (points[0], points[0]);
        for p in points {
            lo = lo.inf(p);
            hi = hi.sup(p);
        }
        // Cells of size ε, coarser when the points spread over more than ~1000 ε (far
        // outliers, huge coordinates): bounded memory, only slower.
        let span = (hi - lo).max();
        let mut size = eps.max(span / (MAX_AXIS_CELLS - 1) as f64);
        if !size.is_finite() {
            size = f64::MAX;
        }
        let inv = 1.0 / size;
        let axis = |d: f64| ((d * inv).min((MAX_AXIS_CELLS - 1) as f64).max(0.0) as usize) + 3;
        let (cols, rows) = (axis(hi.x - lo.x), axis(hi.y - lo.y));
        self.grid = Grid {
            origin_x: lo.x,
            origin_y: lo.y,
            inv,
            cols,
            rows,
        };
        let cells = cols * rows;
        self.cell_start.clear();
        self.cell_start.resize(cells + 1, 0);
        self.cell_of.clear();
        for p in points {
            let k = self.grid.cell(p);
            self.cell_of.push(k as u32);
            self.cell_start[k + 1] += 1;
        }
        self.cell_open.clear();
        self.cell_open.extend_from_slice(&self.cell_start[1..]);
        let mut sum = 0;
        for c in &mut self.cell_start[1..] {
            sum += *c;
            *c = sum;
        }
        self.order.clear();
        self.order.resize(points.len(), 0);
        // Fill each cell from its start, in index order (deterministic).
        self.queue.clear();
        self.queue.extend_from_slice(&self.cell_start[..cells]);
        for (i, &k) in self.cell_of.iter().enumerate() {
            let slot = &mut self.queue[k as usize];
            self.order[*slot as usize] = i as u32;
            *slot += 1;
        }
        self.queue.clear();
    }

    /// Fills `self.neighbours` with the indices within √eps2 of `points[i]` (itself included).
    fn region(&mut self, points: &[Vec2], i: usize, eps2: f64) {
        self.neighbours.clear();
        let p = points[i];
        let (k, cols) = (self.cell_of[i] as usize, self.grid.cols);
        for row in [k - cols, k, k + cols] {
            // Three neighbouring cells of a row are contiguous in `order`.
            let (a, b) = (
                self.cell_start[row - 1] as usize,
                self.cell_start[row + 2] as usize,
            );
            for &j in &self.order[a..b] {
                if (points[j as usize] - p).norm_squared() <= eps2 {
                    self.neighbours.push(j);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// O(n²) DBSCAN straight from the paper, to compare against.
    fn brute_core_sets(points: &[Vec2], eps: f64, min_points: usize) -> Vec<bool> {
        points
            .iter()
            .map(|p| points.iter().filter(|q| (*q - p).norm() <= eps).count() >= min_points)
            .collect()
    }

    fn blob(rng: &mut ChaCha8Rng, c: Vec2, r: f64, n: usize) -> Vec<Vec2> {
        (0..n)
            .map(|_| {
                let a = rng.gen_range(0.0..std::f64::consts::TAU);
                let d = r * rng.gen_range(0.0f64..1.0).sqrt();
                c + d * Vec2::new(a.cos(), a.sin())
            })
            .collect()
    }

    #[test]
    fn separated_blobs_are_separate_clusters() {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let centres = [
            Vec2::new(0.0, 0.0),
            Vec2::new(2.0, 0.0),
            Vec2::new(0.0, -3.0),
        ];
        let mut pts = Vec::new();
        for c in centres {
            pts.extend(blob(&mut rng, c, 0.3, 40));
        }
        let clusters = Clusterer::new().cluster(&pts, 0.15, 3);
        assert_eq!(clusters.len(), 3);
        for (k, c) in clusters.iter().enumerate() {
            assert_eq!(c.len(), 40);
            assert!(c.iter().all(|&i| i / 40 == k), "cluster {k} mixes blobs");
        }
    }

    #[test]
    fn a_chain_of_close_points_is_one_cluster() {
        // 5 cm spacing along a bent line: every neighbour is within ε, so one cluster,
        // however far its ends are apart.
        let mut pts: Vec<Vec2> = (0..60).map(|i| Vec2::new(0.05 * i as f64, 0.0)).collect();
        pts.extend((1..60).map(|i| Vec2::new(2.95, 0.05 * i as f64)));
        let clusters = Clusterer::new().cluster(&pts, 0.06, 2);
        assert_eq!(clusters.len(), 1);
        assert_eq!(clusters[0].len(), pts.len());
        // A gap wider than ε cuts the chain.
        pts.push(Vec2::new(2.95, 2.95 + 0.2));
        pts.push(Vec2::new(2.95, 2.95 + 0.25));
        let clusters = Clusterer::new().cluster(&pts, 0.06, 2);
        assert_eq!(clusters.len(), 2);
        assert_eq!(clusters[1].len(), 2);
    }

    #[test]
    fn sparse_noise_is_dropped_and_cores_match_the_definition() {
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let mut pts = blob(&mut rng, Vec2::new(1.0, 1.0), 0.25, 50);
        let noise: Vec<Vec2> = (0..100)
            .map(|_| Vec2::new(rng.gen_range(-10.0..10.0), rng.gen_range(-10.0..10.0)))
            .collect();
        pts.extend(&noise);
        let (eps, min_pts) = (0.15, 4);
        let clusters = Clusterer::new().cluster(&pts, eps, min_pts);
        let core = brute_core_sets(&pts, eps, min_pts);
        let mut clustered = vec![false; pts.len()];
        for c in &clusters {
            assert!(c.iter().any(|&i| core[i]), "a cluster without a core point");
            for &i in c {
                assert!(!clustered[i], "point {i} in two clusters");
                clustered[i] = true;
            }
        }
        for i in 0..pts.len() {
            if core[i] {
                assert!(clustered[i], "core point {i} left out");
            }
            if !clustered[i] {
                // Noise: not core and no core neighbour.
                assert!(!pts
                    .iter()
                    .enumerate()
                    .any(|(j, q)| core[j] && (q - pts[i]).norm() <= eps));
            }
        }
        assert!(clusters.iter().any(|c| c.len() >= 50));
        assert!(clusters.iter().map(|c| c.len()).sum::<usize>() < 60);
    }

    #[test]
    fn degenerate_inputs() {
        let mut c = Clusterer::new();
        assert!(c.cluster(&[], 0.1, 1).is_empty());
        let same = vec![Vec2::new(1.0, 1.0); 5];
        assert_eq!(c.cluster(&same, 0.1, 5), vec![vec![0, 1, 2, 3, 4]]);
        assert!(c.cluster(&same, 0.1, 6).is_empty());
        let far = [Vec2::new(1e300, -1e300), Vec2::new(1e300, -1e300)];
        assert_eq!(c.cluster(&far, 0.1, 2).len(), 1);
        let spread = [
            Vec2::new(1.7e308, -1.7e308),
            Vec2::new(-1.7e308, 1.7e308),
            Vec2::new(0.0, 0.0),
            Vec2::new(0.01, 0.0),
        ];
        assert_eq!(c.cluster(&spread, 0.1, 2), vec![vec![2, 3]]);
    }
}
