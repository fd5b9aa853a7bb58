//! DBSCAN in the plane (Ester et al., KDD 1996) with a uniform grid of cell size ε, so each
//! neighbourhood query looks at 3 × 3 cells: ~linear for lidar points.
//!
//! Deterministic: points are visited in index order; clusters come out ordered by their
//! first (smallest-index) core point, each cluster's indices ascending.

use folla_types::Vec2;

const UNVISITED: u32 = u32::MAX;
const NOISE: u32 = u32::MAX - 1;

/// DBSCAN with reusable scratch space (keep one per node to avoid allocating every cycle).
#[derive(Debug, Clone, Default)]
pub struct Clusterer {
    /// (cell key, point index), sorted.
    cells: Vec<(u64, u32)>,
    labels: Vec<u32>,
    queue: Vec<u32>,
    neighbours: Vec<u32>,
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
        if n == 0 || !(eps > 0.0) {
            return clusters;
        }
        let inv = 1.0 / eps;
        self.cells.clear();
        self.cells.extend(
            points
                .iter()
                .enumerate()
                .map(|(i, p)| (cell_key(cell_coord(p.x, inv), cell_coord(p.y, inv)), i as u32)),
        );
        self.cells.sort_unstable();
        self.labels.clear();
        self.labels.resize(n, UNVISITED);
        let eps2 = eps * eps;

        for start in 0..n {
            if self.labels[start] != UNVISITED {
                continue;
            }
            self.region(points, start, inv, eps2);
            if self.neighbours.len() < min_points {
                self.labels[start] = NOISE;
                continue;
            }
            let id = clusters.len() as u32;
            let mut members = Vec::new();
            self.labels[start] = id;
            members.push(start);
            self.queue.clear();
            self.queue.extend_from_slice(&self.neighbours);
            while let Some(q) = self.queue.pop() {
                let q = q as usize;
                match self.labels[q] {
                    NOISE => {
                        // A border point: joins, but does not expand.
                        self.labels[q] = id;
                        members.push(q);
                    }
                    UNVISITED => {
                        self.labels[q] = id;
                        members.push(q);
                        self.region(points, q, inv, eps2);
                        if self.neighbours.len() >= min_points {
                            for &r in &self.neighbours {
                                let l = self.labels[r as usize];
                                if l == UNVISITED || l == NOISE {
                                    self.queue.push(r);
                                }
                            }
                        }
                    }
                    _ => {}
                }
            }
            members.sort_unstable();
            clusters.push(members);
        }
        clusters
    }

    /// Fills `self.neighbours` with the indices within √eps2 of `points[i]` (itself included).
    fn region(&mut self, points: &[Vec2], i: usize, inv: f64, eps2: f64) {
        self.neighbours.clear();
        let p = points[i];
        let (cx, cy) = (cell_coord(p.x, inv), cell_coord(p.y, inv));
        for dx in -1..=1 {
            for dy in -1..=1 {
                let key = cell_key(cx.saturating_add(dx), cy.saturating_add(dy));
                let lo = self.cells.partition_point(|&(k, _)| k < key);
                for &(k, j) in &self.cells[lo..] {
                    if k != key {
                        break;
                    }
                    if (points[j as usize] - p).norm_squared() <= eps2 {
                        self.neighbours.push(j);
                    }
                }
            }
        }
    }
}

fn cell_coord(v: f64, inv: f64) -> i32 {
    // `as` saturates for huge values (and maps NaN to 0): only slows such points down.
    (v * inv).floor() as i32
}

fn cell_key(x: i32, y: i32) -> u64 {
    (u64::from(x as u32) << 32) | u64::from(y as u32)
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
        let centres = [Vec2::new(0.0, 0.0), Vec2::new(2.0, 0.0), Vec2::new(0.0, -3.0)];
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
                assert!(!pts.iter().enumerate().any(|(j, q)| core[j] && (q - pts[i]).norm() <= eps));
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
    }
}
