//! `G = L D Lᵀ` of the Gram matrix `G = M_W M_Wᵀ` of the working set's rows, kept up to date as
//! rows are appended and removed (the recursive LDLᵀ updates of a dual active-set method, as in
//! DAQP: Arnström, Bemporad, Axehill 2022).
//!
//! Written here rather than taken from nalgebra (whose `Cholesky::insert_column` exists): the
//! solver must see the new pivot to tell a linearly dependent row before it is added, and the
//! factor is updated in place every iteration without allocating.

// The triangular solves and updates index rows and columns of the factor as the formulas do.
#![allow(clippy::needless_range_loop)]

/// `a · b` over the shorter length, in four interleaved partial sums: a single running sum
/// is one dependent chain of additions (the compiler may not reorder floating-point sums),
/// four chains keep the adder busy. These dot products (the Gram columns, the triangular
/// solves) are most of the solver's time per iteration.
#[inline]
pub(super) fn dot(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len().min(b.len());
    let (a, b) = (&a[..n], &b[..n]);
    let mut acc = [0.0; 4];
    let (ca, cb) = (a.chunks_exact(4), b.chunks_exact(4));
    let (ra, rb) = (ca.remainder(), cb.remainder());
    for (x, y) in ca.zip(cb) {
        for i in 0..4 {
            acc[i] += x[i] * y[i];
        }
    }
    let tail: f64 = ra.iter().zip(rb).map(|(x, y)| x * y).sum();
    (acc[0] + acc[2]) + (acc[1] + acc[3]) + tail
}

/// `y −= alpha x` over the shorter length.
#[inline]
pub(super) fn axpy_sub(y: &mut [f64], alpha: f64, x: &[f64]) {
    for (y, x) in y.iter_mut().zip(x) {
        *y -= alpha * x;
    }
}

/// Unit lower triangular L (row-major, `cap × cap`, row i uses columns `0..i`) and diagonal D.
#[derive(Debug, Clone, Default)]
pub struct GramLdl {
    cap: usize,
    k: usize,
    l: Vec<f64>,
    d: Vec<f64>,
    /// Scratch: `w = D Lᵀ`-solve of the last appended column.
    w: Vec<f64>,
}

/// The outcome of [`GramLdl::try_append`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Append {
    /// The row was independent of the working set and is now its last row.
    Added,
    /// The row lies (numerically) in the span of the working set; nothing changed, and
    /// [`GramLdl::dependence`] gives its coefficients.
    Dependent,
}

impl GramLdl {
    /// An empty factor for at most `cap` rows.
    pub fn reset(&mut self, cap: usize) {
        self.cap = cap;
        self.l.resize(cap * cap, 0.0);
        self.d.resize(cap, 0.0);
        self.w.resize(cap, 0.0);
        self.k = 0;
    }

    /// Rows in the factor.
    pub fn len(&self) -> usize {
        self.k
    }

    pub fn is_empty(&self) -> bool {
        self.k == 0
    }

    /// Capacity (rows).
    pub fn capacity(&self) -> usize {
        self.cap
    }

    /// Appends the row m_e given `cross[i] = m_iᵀ m_e` (i < len) and `self_dot = ‖m_e‖²`,
    /// unless its new pivot `‖m_e‖² − Σ w_i²/D_i` is at most `dep_tol · ‖m_e‖²` (the squared
    /// sine of its angle to the working set's span).
    pub fn try_append(&mut self, cross: &[f64], self_dot: f64, dep_tol: f64) -> Append {
        let k = self.k;
        debug_assert!(cross.len() == k);
        // L w = cross, then the new row of L is w / D.
        let mut pivot = self_dot;
        let cap = self.cap;
        for i in 0..k {
            let s = cross[i] - dot(&self.l[i * cap..i * cap + i], &self.w[..i]);
            self.w[i] = s;
            pivot -= s * s / self.d[i];
        }
        // k = cap rows of dimension cap already span everything.
        if k == self.cap || pivot.is_nan() || pivot <= dep_tol * self_dot {
            return Append::Dependent;
        }
        for i in 0..k {
            self.l[k * self.cap + i] = self.w[i] / self.d[i];
        }
        self.d[k] = pivot;
        self.k += 1;
        Append::Added
    }

    /// After [`Append::Dependent`] the coefficients c of `m_e = Σ c_i m_i` (into `out[..len]`),
    /// i.e. `G c = cross`, from the scratch of the refused append.
    pub fn dependence(&self, out: &mut [f64]) {
        for i in 0..self.k {
            out[i] = self.w[i] / self.d[i];
        }
        self.solve_lt(out);
    }

    /// Removes row `j`, updating the trailing factor with the rank-one term `D_j l_j l_jᵀ` of
    /// the removed column (Gill, Golub, Murray, Saunders 1974, method C1).
    pub fn remove(&mut self, j: usize) {
        let k = self.k;
        debug_assert!(j < k);
        let cap = self.cap;
        // z = column j below the diagonal, alpha = D_j.
        let mut alpha = self.d[j];
        for p in j + 1..k {
            self.w[p] = self.l[p * cap + j];
        }
        for p in j + 1..k {
            let zp = self.w[p];
            let dp = self.d[p];
            let dbar = dp + alpha * zp * zp;
            let beta = zp * alpha / dbar;
            alpha = dp * alpha / dbar;
            self.d[p] = dbar;
            for r in p + 1..k {
                let lrp = self.l[r * cap + p];
                self.w[r] -= zp * lrp;
                self.l[r * cap + p] = lrp + beta * self.w[r];
            }
        }
        // Delete row j and column j.
        for r in j + 1..k {
            let (src, dst) = (r * cap, (r - 1) * cap);
            for c in 0..j {
                self.l[dst + c] = self.l[src + c];
            }
            for c in j + 1..r {
                self.l[dst + c - 1] = self.l[src + c];
            }
            self.d[r - 1] = self.d[r];
        }
        self.k -= 1;
    }

    /// `x ← G⁻¹ x` (len entries).
    pub fn solve(&self, x: &mut [f64]) {
        let (k, cap) = (self.k, self.cap);
        for i in 0..k {
            x[i] -= dot(&self.l[i * cap..i * cap + i], &x[..i]);
        }
        for i in 0..k {
            x[i] /= self.d[i];
        }
        self.solve_lt(x);
    }

    /// `x ← L⁻ᵀ x`, by rows of L (contiguous): once x_i is final, its multiple of row i
    /// leaves the entries before it.
    fn solve_lt(&self, x: &mut [f64]) {
        let cap = self.cap;
        for i in (1..self.k).rev() {
            let (head, tail) = x.split_at_mut(i);
            axpy_sub(head, tail[0], &self.l[i * cap..i * cap + i]);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{DMatrix, DVector};

    fn rows() -> Vec<Vec<f64>> {
        (0..5)
            .map(|i| {
                (0..6)
                    .map(|j| ((i * 7 + j * 3) as f64 * 0.61).sin() + if i == j { 2.0 } else { 0.0 })
                    .collect()
            })
            .collect()
    }

    fn dot(a: &[f64], b: &[f64]) -> f64 {
        a.iter().zip(b).map(|(x, y)| x * y).sum()
    }

    fn append(f: &mut GramLdl, set: &[Vec<f64>], m: &[f64]) -> Append {
        let cross: Vec<f64> = set.iter().map(|r| dot(r, m)).collect();
        f.try_append(&cross, dot(m, m), 1e-12)
    }

    fn check_solve(f: &GramLdl, set: &[Vec<f64>]) {
        let k = set.len();
        let g = DMatrix::from_fn(k, k, |i, j| dot(&set[i], &set[j]));
        let rhs = DVector::from_fn(k, |i, _| 1.0 + i as f64);
        let want = g.lu().solve(&rhs).unwrap();
        let mut x: Vec<f64> = rhs.iter().copied().collect();
        f.solve(&mut x);
        for i in 0..k {
            assert!((x[i] - want[i]).abs() < 1e-9, "{x:?} vs {want}");
        }
    }

    #[test]
    fn append_remove_and_solve_match_a_dense_solve() {
        let rs = rows();
        let mut f = GramLdl::default();
        f.reset(6);
        let mut set = Vec::new();
        for r in &rs {
            assert_eq!(append(&mut f, &set, r), Append::Added);
            set.push(r.clone());
            check_solve(&f, &set);
        }
        for j in [1, 0, 2] {
            f.remove(j);
            set.remove(j);
            check_solve(&f, &set);
        }
        assert_eq!(append(&mut f, &set, &rs[1]), Append::Added);
        set.push(rs[1].clone());
        check_solve(&f, &set);
    }

    #[test]
    fn a_reset_to_fewer_rows_caps_the_factor() {
        let rs = rows();
        let mut f = GramLdl::default();
        f.reset(6);
        f.reset(2);
        let mut set = Vec::new();
        for r in &rs[..2] {
            assert_eq!(append(&mut f, &set, r), Append::Added);
            set.push(r.clone());
        }
        assert_eq!(append(&mut f, &set, &rs[2]), Append::Dependent);
        check_solve(&f, &set);
    }

    #[test]
    fn a_dependent_row_is_refused_with_its_coefficients() {
        let rs = rows();
        let mut f = GramLdl::default();
        f.reset(6);
        let set: Vec<Vec<f64>> = rs[..3].to_vec();
        for (i, r) in set.iter().enumerate() {
            assert_eq!(append(&mut f, &set[..i], r), Append::Added);
        }
        let combo: Vec<f64> = (0..6).map(|j| 2.0 * set[0][j] - 0.5 * set[2][j]).collect();
        assert_eq!(append(&mut f, &set, &combo), Append::Dependent);
        assert_eq!(f.len(), 3);
        let mut c = [0.0; 3];
        f.dependence(&mut c);
        assert!((c[0] - 2.0).abs() < 1e-9 && c[1].abs() < 1e-9 && (c[2] + 0.5).abs() < 1e-9);
    }
}
