//! Cholesky factor `H = L Lᵀ` of a symmetric positive definite band matrix, and the triangular
//! solves the active-set solver needs.
//!
//! The MPC's Hessian in the positions of P is banded (each step couples only with its
//! neighbours, see [`crate::mpc::position_hessian`]), so with bandwidth b the factor costs
//! O(n b²) and each solve O(n b), against O(n³) and O(n²) dense. Any symmetric matrix is
//! accepted; a wide band only makes it slower.

// The triangular solves and updates index rows and columns of the band as the formulas do.
#![allow(clippy::needless_range_loop)]

/// Lower band factor L of bandwidth b, row-wise: row i holds `L[i, i−b..=i]`.
#[derive(Debug, Clone, Default)]
pub struct BandedCholesky {
    n: usize,
    b: usize,
    /// `band[i (b+1) + (j + b − i)] = L[i, j]` for `i − b ≤ j ≤ i`.
    band: Vec<f64>,
    /// `1 / L[i, i]`: the solves multiply (a division per entry cost as much as the rest of
    /// a narrow band's row).
    inv_diag: Vec<f64>,
}

/// Why a matrix could not be factored.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum CholeskyError {
    /// A pivot at or below the tolerance: the matrix is not (numerically) positive definite.
    #[error("pivot {pivot:e} at column {column}: not positive definite")]
    NotPositiveDefinite { column: usize, pivot: f64 },
}

impl BandedCholesky {
    /// Factors the n × n symmetric matrix given by `entries` (row, column, value) of its upper
    /// or lower triangle (each off-diagonal pair once). A pivot below `rel_tol` times its
    /// diagonal entry (or non-finite) fails.
    pub fn factor(
        &mut self,
        n: usize,
        entries: impl Iterator<Item = (usize, usize, f64)> + Clone,
        rel_tol: f64,
    ) -> Result<(), CholeskyError> {
        let b = entries
            .clone()
            .map(|(r, c, _)| r.abs_diff(c))
            .max()
            .unwrap_or(0);
        self.n = n;
        self.b = b;
        self.band.clear();
        self.band.resize(n * (b + 1), 0.0);
        self.inv_diag.clear();
        self.inv_diag.resize(n, 0.0);
        for (r, c, v) in entries {
            let (i, j) = if r >= c { (r, c) } else { (c, r) };
            self.band[i * (b + 1) + j + b - i] += v;
        }
        for i in 0..n {
            let lo = i.saturating_sub(b);
            for j in lo..=i {
                let klo = lo.max(j.saturating_sub(b));
                let mut s = self.at(i, j);
                for k in klo..j {
                    s -= self.at(i, k) * self.at(j, k);
                }
                if i == j {
                    let diag = self.at(i, i).abs();
                    if s.is_nan() || s <= rel_tol * diag || s.is_infinite() {
                        return Err(CholeskyError::NotPositiveDefinite {
                            column: i,
                            pivot: s,
                        });
                    }
                    self.set(i, i, s.sqrt());
                    self.inv_diag[i] = 1.0 / s.sqrt();
                } else {
                    let v = s / self.at(j, j);
                    self.set(i, j, v);
                }
            }
        }
        Ok(())
    }

    pub fn n(&self) -> usize {
        self.n
    }

    /// Bandwidth b (0 for a diagonal matrix).
    pub fn bandwidth(&self) -> usize {
        self.b
    }

    #[inline]
    fn at(&self, i: usize, j: usize) -> f64 {
        self.band[i * (self.b + 1) + j + self.b - i]
    }

    #[inline]
    fn set(&mut self, i: usize, j: usize, v: f64) {
        let b = self.b;
        self.band[i * (b + 1) + j + b - i] = v;
    }

    /// `x ← L⁻¹ x`, skipping the leading zeros of `x`; returns the index of its first possibly
    /// non-zero entry (L⁻¹ is lower triangular, so leading zeros stay zero).
    pub fn solve_lower(&self, x: &mut [f64]) -> usize {
        let start = x.iter().position(|v| *v != 0.0).unwrap_or(self.n);
        for i in start..self.n {
            let lo = i.saturating_sub(self.b).max(start);
            let mut s = x[i];
            for k in lo..i {
                s -= self.at(i, k) * x[k];
            }
            x[i] = s * self.inv_diag[i];
        }
        start
    }

    /// `x ← L⁻ᵀ x`.
    pub fn solve_upper(&self, x: &mut [f64]) {
        for i in (0..self.n).rev() {
            let hi = (i + self.b).min(self.n - 1);
            let mut s = x[i];
            for k in i + 1..=hi {
                s -= self.at(k, i) * x[k];
            }
            x[i] = s * self.inv_diag[i];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{DMatrix, DVector};

    /// A tridiagonal-plus-diagonal matrix like the MPC's, with interleaved axes (bandwidth 2).
    fn mpc_like(n: usize) -> DMatrix<f64> {
        let mut h = DMatrix::zeros(n, n);
        for i in 0..n {
            h[(i, i)] = 102.0 + i as f64 * 0.1;
            if i >= 2 {
                h[(i, i - 2)] = -50.0;
                h[(i - 2, i)] = -50.0;
            }
        }
        h
    }

    fn upper_entries(h: &DMatrix<f64>) -> Vec<(usize, usize, f64)> {
        let mut e = Vec::new();
        for c in 0..h.ncols() {
            for r in 0..=c {
                if h[(r, c)] != 0.0 {
                    e.push((r, c, h[(r, c)]));
                }
            }
        }
        e
    }

    #[test]
    fn factor_and_solves_match_dense_cholesky() {
        let h = mpc_like(12);
        let e = upper_entries(&h);
        let mut f = BandedCholesky::default();
        f.factor(12, e.iter().copied(), 1e-12).unwrap();
        assert_eq!(f.bandwidth(), 2);
        let dense = h.clone().cholesky().unwrap();
        let l = dense.l();
        let rhs = DVector::from_fn(12, |i, _| if i < 3 { 0.0 } else { (i as f64).sin() });
        let mut x: Vec<f64> = rhs.iter().copied().collect();
        assert_eq!(f.solve_lower(&mut x), 3);
        let want = l.solve_lower_triangular(&rhs).unwrap();
        for i in 0..12 {
            assert!(
                (x[i] - want[i]).abs() < 1e-12,
                "{i}: {} vs {}",
                x[i],
                want[i]
            );
        }
        f.solve_upper(&mut x);
        let want = h.clone().lu().solve(&rhs).unwrap();
        for i in 0..12 {
            assert!((x[i] - want[i]).abs() < 1e-12);
        }
    }

    #[test]
    fn a_semidefinite_matrix_is_refused() {
        // diag(2, 0): the second pivot is zero.
        let mut f = BandedCholesky::default();
        let r = f.factor(2, [(0, 0, 2.0)].into_iter(), 1e-12);
        assert!(matches!(
            r,
            Err(CholeskyError::NotPositiveDefinite { column: 1, .. })
        ));
        // [[1, 1], [1, 1]]: singular.
        let r = f.factor(
            2,
            [(0, 0, 1.0), (0, 1, 1.0), (1, 1, 1.0)].into_iter(),
            1e-12,
        );
        assert!(r.is_err());
    }
}
