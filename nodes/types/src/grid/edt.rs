//! The exact squared Euclidean distance transform of a grid (Felzenszwalb & Huttenlocher,
//! "Distance Transforms of Sampled Functions", Theory of Computing 8, 2012): O(cells), one
//! pass along the rows and one along the columns, each the lower envelope of parabolas.
//!
//! Distances are between cell centres, in cells. Inputs and results are small integers held
//! exactly in `f64`, so the result does not depend on the order of the two passes.

/// Squared distance, in cells², from each cell centre to the nearest site's centre; infinite
/// everywhere when there is no site. `sites` is row-major, `width × height`.
///
/// # Panics
/// When `sites.len() != width * height`.
pub fn squared_distance_transform(sites: &[bool], width: usize, height: usize) -> Vec<f64> {
    assert_eq!(sites.len(), width * height, "sites must be width × height");
    let mut d2: Vec<f64> = sites
        .iter()
        .map(|&s| if s { 0.0 } else { f64::INFINITY })
        .collect();
    let mut envelope = LowerEnvelope::new(width.max(height));
    for row in d2.chunks_exact_mut(width.max(1)) {
        envelope.transform(row);
    }
    let mut column = vec![0.0; height];
    for col in 0..width {
        for (row, c) in column.iter_mut().enumerate() {
            *c = d2[row * width + col];
        }
        envelope.transform(&mut column);
        for (row, c) in column.iter().enumerate() {
            d2[row * width + col] = *c;
        }
    }
    d2
}

/// Scratch space of the 1-D transform, reused across lines.
struct LowerEnvelope {
    /// Sites of the parabolas in the envelope.
    v: Vec<usize>,
    /// Boundaries between them (`z[k]` to `z[k + 1]` belongs to `v[k]`).
    z: Vec<f64>,
    out: Vec<f64>,
}

impl LowerEnvelope {
    fn new(n: usize) -> Self {
        Self {
            v: vec![0; n],
            z: vec![0.0; n + 1],
            out: vec![0.0; n],
        }
    }

    /// In place: `f[q] ← min_p (q − p)² + f[p]`. Infinite entries are not sites; with no
    /// finite entry the line stays infinite.
    fn transform(&mut self, f: &mut [f64]) {
        let Some(k) = self.build(f) else {
            return;
        };
        let mut j = 0;
        for q in 0..f.len() {
            while j < k && self.z[j + 1] < q as f64 {
                j += 1;
            }
            let p = self.v[j];
            let d = q as f64 - p as f64;
            self.out[q] = d * d + f[p];
        }
        f.copy_from_slice(&self.out[..f.len()]);
    }

    /// The lower envelope of the parabolas of the finite entries of `f`; returns the index of
    /// its last parabola, `None` when there is none.
    fn build(&mut self, f: &[f64]) -> Option<usize> {
        let mut sites = (0..f.len()).filter(|&q| f[q].is_finite());
        let first = sites.next()?;
        let mut k = 0;
        self.v[0] = first;
        self.z[0] = f64::NEG_INFINITY;
        self.z[1] = f64::INFINITY;
        for q in sites {
            loop {
                let p = self.v[k];
                // Where the parabolas of p and q cross.
                let s = ((f[q] + (q * q) as f64) - (f[p] + (p * p) as f64))
                    / (2.0 * (q as f64 - p as f64));
                // z[0] = −∞, so this never steps below k = 0.
                if s <= self.z[k] {
                    k -= 1;
                } else {
                    k += 1;
                    self.v[k] = q;
                    self.z[k] = s;
                    self.z[k + 1] = f64::INFINITY;
                    break;
                }
            }
        }
        Some(k)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    fn brute_force(sites: &[bool], w: usize, h: usize) -> Vec<f64> {
        (0..w * h)
            .map(|i| {
                let (c, r) = ((i % w) as f64, (i / w) as f64);
                (0..w * h)
                    .filter(|&j| sites[j])
                    .map(|j| {
                        let (cc, rr) = ((j % w) as f64, (j / w) as f64);
                        (c - cc).powi(2) + (r - rr).powi(2)
                    })
                    .fold(f64::INFINITY, f64::min)
            })
            .collect()
    }

    #[test]
    fn one_site_by_hand() {
        // 4 × 3, the site at column 1, row 1.
        let mut sites = vec![false; 12];
        sites[4 + 1] = true;
        let want = [
            2.0, 1.0, 2.0, 5.0, //
            1.0, 0.0, 1.0, 4.0, //
            2.0, 1.0, 2.0, 5.0,
        ];
        assert_eq!(squared_distance_transform(&sites, 4, 3), want);
    }

    #[test]
    fn two_sites_take_the_nearer() {
        // One row of 7: sites at 0 and 6, the middle cell 3 away from both.
        let mut sites = vec![false; 7];
        sites[0] = true;
        sites[6] = true;
        let want = [0.0, 1.0, 4.0, 9.0, 4.0, 1.0, 0.0];
        assert_eq!(squared_distance_transform(&sites, 7, 1), want);
        // One column of 5 with a site at the bottom.
        let mut sites = vec![false; 5];
        sites[4] = true;
        let want = [16.0, 9.0, 4.0, 1.0, 0.0];
        assert_eq!(squared_distance_transform(&sites, 1, 5), want);
    }

    #[test]
    fn no_site_is_infinitely_far() {
        let d2 = squared_distance_transform(&[false; 6], 3, 2);
        assert!(d2.iter().all(|d| *d == f64::INFINITY));
        assert!(squared_distance_transform(&[], 0, 0).is_empty());
    }

    #[test]
    fn matches_brute_force_on_random_grids() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        for _ in 0..200 {
            let (w, h) = (rng.gen_range(1..24), rng.gen_range(1..24));
            let density = rng.gen_range(0.0..0.3);
            let sites: Vec<bool> = (0..w * h).map(|_| rng.gen_bool(density)).collect();
            let got = squared_distance_transform(&sites, w, h);
            assert_eq!(got, brute_force(&sites, w, h), "{w} × {h}");
        }
    }
}
