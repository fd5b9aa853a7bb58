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

/// DBSCAN with reusable scratch space (keep one per node to avoid allocating every cycle).
#[derive(Debug, Clone, Default)]
pub struct Clusterer {
    /// Point indices sorted by cell (counting sort), and where each cell starts.
    order: Vec<u32>,
    cell_start: Vec<u32>,
    cell_of: Vec<u32>,
    /// Per cell, points not yet in a cluster (unvisited or noise).
    cell_open: Vec<u32>,
    labels: Vec<u32>,
    queue: Vec<u32>,
    neighbours: Vec<u32>,
    grid: Grid,
}

/// A dense grid over the points' bounding box.
#[derive(Debug, Clone, Copy, Default)]
struct Grid {
    origin_x: f64,
    origin_y: f64,
    inv: f64,
    cols: usize,
    rows: usize,
}

impl Grid {
    fn cell(&self, p: &Vec2) -> (usize, usize) {
        // In range by construction; clamp against rounding.
        let c = ((p.x - self.origin_x) * self.inv) as usize;
        let r = ((p.y - self.origin_y) * self.inv) as usize;
        (c.min(self.cols - 1), r.min(self.rows - 1))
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
        let n = points.len();
        let mut clusters: Vec<Vec<usize>> = Vec::new();
        if n == 0 || eps.is_nan() || eps <= 0.0 {
            return clusters;
        }
        self.build_grid(points, eps);
        self.labels.clear();
        self.labels.resize(n, UNVISITED);
        let eps2 = eps * eps;

        for start in 0..n {
            if self.labels[start] != UNVISITED {
                continue;
            }
            self.region(points, start, eps2);
            if self.neighbours.len() < min_points {
                self.labels[start] = NOISE;
                continue;
            }
            let id = clusters.len() as u32;
            let mut members = vec![start];
            self.labels[start] = id;
            self.cell_open[self.cell_of[start] as usize] -= 1;
            self.queue.clear();
            self.absorb(id, &mut members);
            while let Some(q) = self.queue.pop() {
                // Nothing left to absorb around q: its core status no longer matters.
                if self.all_taken_around(&points[q as usize]) {
                    continue;
                }
                self.region(points, q as usize, eps2);
                if self.neighbours.len() >= min_points {
                    self.absorb(id, &mut members);
                }
            }
            members.sort_unstable();
            clusters.push(members);
        }
        clusters
    }

    /// Labels the current neighbours with `id`: unvisited ones are queued for expansion, noise
    /// ones join as border points. Each point is queued at most once.
    fn absorb(&mut self, id: u32, members: &mut Vec<usize>) {
        for &r in &self.neighbours {
            let l = &mut self.labels[r as usize];
            if *l == UNVISITED || *l == NOISE {
                if *l == UNVISITED {
                    self.queue.push(r);
                }
                *l = id;
                members.push(r as usize);
                self.cell_open[self.cell_of[r as usize] as usize] -= 1;
            }
        }
    }

    /// Every point in the 3 × 3 cells around `p` already belongs to a cluster.
    fn all_taken_around(&self, p: &Vec2) -> bool {
        let g = self.grid;
        let (c, r) = g.cell(p);
        (r.saturating_sub(1)..=(r + 1).min(g.rows - 1)).all(|rr| {
            (c.saturating_sub(1)..=(c + 1).min(g.cols - 1))
                .all(|cc| self.cell_open[rr * g.cols + cc] == 0)
        })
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
        let axis = |d: f64| ((d * inv).min((MAX_AXIS_CELLS - 1) as f64).max(0.0) as usize) + 1;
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
            let (c, r) = self.grid.cell(p);
            let k = r * cols + c;
            self.cell_of.push(k as u32);
            self.cell_start[k + 1] += 1;
        }
        self.cell_open.clear();
        self.cell_open.extend(self.cell_start[1..].iter().copied());
        for k in 0..cells {
            self.cell_start[k + 1] += self.cell_start[k];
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
        let g = self.grid;
        let (c, r) = g.cell(&p);
        for rr in r.saturating_sub(1)..=(r + 1).min(g.rows - 1) {
            for cc in c.saturating_sub(1)..=(c + 1).min(g.cols - 1) {
                let k = rr * g.cols + cc;
                let (a, b) = (self.cell_start[k] as usize, self.cell_start[k + 1] as usize);
                for &j in &self.order[a..b] {
                    if (points[j as usize] - p).norm_squared() <= eps2 {
                        self.neighbours.push(j);
                    }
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
