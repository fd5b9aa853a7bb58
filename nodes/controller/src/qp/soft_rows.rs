//! The QP without its linear-cost slacks: each becomes a bound on its row's multiplier.
//!
//! A soft row of the MPC is `a·y − k t ≤ b` with its own slack `t ≥ 0` costing `c t` (c > 0)
//! and nothing else (no Hessian entry, no other row): the exact ℓ1 penalty of
//! [`crate::qp::SlackScales::c`]. Minimising over t gives `(c/k) max(0, a·y − b)`, whose dual
//! is the row `a·y ≤ b` with its multiplier boxed, `0 ≤ λ ≤ c/k` (KKT in t: `c − k λ − μ_t = 0`,
//! `μ_t ≥ 0`). Folding every such slack into its row this way is exact, removes the
//! directions in which the Hessian is only semidefinite (what a dual active-set method cannot
//! factor) and leaves a problem with fewer variables and rows.
//!
//! The detection looks only at the matrices, not at the MPC's layout: any column with no
//! Hessian entry must be such a slack, or the problem is refused
//! ([`PresolveError::SemidefiniteColumn`]) and the caller solves it otherwise.

use clarabel::algebra::CscMatrix;

/// One folded slack: column `column` with cost `cost`, coefficient `−scale` in its row, and
/// the row `−t ≤ 0` that bounded it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FoldedSlack {
    pub column: usize,
    pub cost: f64,
    pub scale: f64,
    pub bound_row: usize,
}

/// Why a QP is not in the form this solver handles.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum PresolveError {
    /// Column without a Hessian entry that is not a one-row, non-negative, positively priced
    /// slack: the reduced Hessian would be singular.
    #[error("column {column} has no Hessian entry and is not a single row's slack")]
    SemidefiniteColumn { column: usize },
}

/// The QP `min ½ xᵀHx + fᵀx  s.t.  g_r·x ≤ h_r, multiplier λ_r ∈ [0, upper_r]` over the
/// remaining columns, rows stored by row (CSR).
#[derive(Debug, Clone, Default)]
pub struct ReducedQp {
    /// Remaining column i is original column `columns[i]`.
    pub columns: Vec<usize>,
    /// Original column → remaining column (`usize::MAX` when folded).
    pub remaining: Vec<usize>,
    /// Hessian entries (row, column, value) in remaining columns, upper triangle.
    pub hessian: Vec<(usize, usize, f64)>,
    pub f: Vec<f64>,
    pub row_ptr: Vec<usize>,
    pub cols: Vec<usize>,
    pub vals: Vec<f64>,
    pub rhs: Vec<f64>,
    /// Multiplier bound of each row: ∞ for a hard row, `cost / scale` for a soft one.
    pub upper: Vec<f64>,
    /// The original row of each row.
    pub original_row: Vec<usize>,
    /// Original row → row (`usize::MAX` for the bound rows of folded slacks).
    pub row_of: Vec<usize>,
    /// The folded slack of each soft row.
    pub slack: Vec<Option<FoldedSlack>>,
}

impl ReducedQp {
    pub fn n(&self) -> usize {
        self.columns.len()
    }

    pub fn m(&self) -> usize {
        self.rhs.len()
    }

    /// `g_r · x`.
    #[inline]
    pub fn row_dot(&self, r: usize, x: &[f64]) -> f64 {
        let (lo, hi) = (self.row_ptr[r], self.row_ptr[r + 1]);
        self.cols[lo..hi]
            .iter()
            .zip(&self.vals[lo..hi])
            .map(|(&c, &v)| v * x[c])
            .sum()
    }

    /// Builds the reduced problem of `min ½ yᵀPy + qᵀy  s.t.  A y ≤ b` (P by its upper
    /// triangle, Clarabel's form with the non-negative cone).
    pub fn build(
        &mut self,
        p: &CscMatrix<f64>,
        q: &[f64],
        a: &CscMatrix<f64>,
        b: &[f64],
    ) -> Result<(), PresolveError> {
        let (n, m) = (a.n, a.m);
        let mut in_hessian = vec![false; n];
        for c in 0..p.n {
            for k in p.colptr[c]..p.colptr[c + 1] {
                if p.nzval[k] != 0.0 {
                    in_hessian[c] = true;
                    in_hessian[p.rowval[k]] = true;
                }
            }
        }
        let mut row_nnz = vec![0usize; m];
        for &r in &a.rowval {
            row_nnz[r] += 1;
        }
        // Folded slacks: (column, soft row, bound row, scale).
        let mut folded_at_row: Vec<Option<FoldedSlack>> = vec![None; m];
        let mut is_bound_row = vec![false; m];
        self.remaining.clear();
        self.remaining.resize(n, usize::MAX);
        self.columns.clear();
        for (j, &with_hessian) in in_hessian.iter().enumerate() {
            if with_hessian {
                self.remaining[j] = self.columns.len();
                self.columns.push(j);
                continue;
            }
            let fold = fold_slack(a, b, q, j, &row_nnz)
                .ok_or(PresolveError::SemidefiniteColumn { column: j })?;
            let (soft_row, slack) = fold;
            if folded_at_row[soft_row].is_some() {
                return Err(PresolveError::SemidefiniteColumn { column: j });
            }
            folded_at_row[soft_row] = Some(slack);
            is_bound_row[slack.bound_row] = true;
        }
        self.hessian.clear();
        for c in 0..p.n {
            for k in p.colptr[c]..p.colptr[c + 1] {
                let r = p.rowval[k];
                if p.nzval[k] != 0.0 {
                    self.hessian
                        .push((self.remaining[r], self.remaining[c], p.nzval[k]));
                }
            }
        }
        self.f.clear();
        self.f.extend(self.columns.iter().map(|&j| q[j]));
        self.fill_rows(a, b, &folded_at_row, &is_bound_row);
        Ok(())
    }

    /// The rows by row, without the folded columns and the folded slacks' bound rows.
    fn fill_rows(
        &mut self,
        a: &CscMatrix<f64>,
        b: &[f64],
        folded_at_row: &[Option<FoldedSlack>],
        is_bound_row: &[bool],
    ) {
        let m = a.m;
        self.row_of.clear();
        self.row_of.resize(m, usize::MAX);
        self.original_row.clear();
        for (r, &bound) in is_bound_row.iter().enumerate() {
            if !bound {
                self.row_of[r] = self.original_row.len();
                self.original_row.push(r);
            }
        }
        let mr = self.original_row.len();
        let mut count = vec![0usize; mr + 1];
        for c in 0..a.n {
            if self.remaining[c] == usize::MAX {
                continue;
            }
            for k in a.colptr[c]..a.colptr[c + 1] {
                let r = self.row_of[a.rowval[k]];
                if r != usize::MAX {
                    count[r + 1] += 1;
                }
            }
        }
        for r in 0..mr {
            count[r + 1] += count[r];
        }
        self.row_ptr.clone_from(&count);
        let nnz = count[mr];
        self.cols.clear();
        self.cols.resize(nnz, 0);
        self.vals.clear();
        self.vals.resize(nnz, 0.0);
        let mut next = count;
        for c in 0..a.n {
            let rc = self.remaining[c];
            if rc == usize::MAX {
                continue;
            }
            for k in a.colptr[c]..a.colptr[c + 1] {
                let r = self.row_of[a.rowval[k]];
                if r != usize::MAX {
                    self.cols[next[r]] = rc;
                    self.vals[next[r]] = a.nzval[k];
                    next[r] += 1;
                }
            }
        }
        self.rhs.clear();
        self.upper.clear();
        self.slack.clear();
        for &r in &self.original_row {
            self.rhs.push(b[r]);
            let s = folded_at_row[r];
            self.upper
                .push(s.map_or(f64::INFINITY, |s| s.cost / s.scale));
            self.slack.push(s);
        }
    }
}

/// Column j as a folded slack: exactly two entries in A, one a row of its own `−k_b t ≤ 0`,
/// the other `−k t` in its soft row, and a positive cost. Returns (soft row, slack).
fn fold_slack(
    a: &CscMatrix<f64>,
    b: &[f64],
    q: &[f64],
    j: usize,
    row_nnz: &[usize],
) -> Option<(usize, FoldedSlack)> {
    let (lo, hi) = (a.colptr[j], a.colptr[j + 1]);
    if hi - lo != 2 || q[j].is_nan() || q[j] <= 0.0 {
        return None;
    }
    let entries = [
        (a.rowval[lo], a.nzval[lo]),
        (a.rowval[lo + 1], a.nzval[lo + 1]),
    ];
    let is_bound = |(r, v): (usize, f64)| row_nnz[r] == 1 && v < 0.0 && b[r] == 0.0;
    let (bound, soft) = if is_bound(entries[0]) {
        (entries[0], entries[1])
    } else if is_bound(entries[1]) {
        (entries[1], entries[0])
    } else {
        return None;
    };
    if soft.1.is_nan() || soft.1 >= 0.0 || row_nnz[soft.0] < 2 {
        return None;
    }
    Some((
        soft.0,
        FoldedSlack {
            column: j,
            cost: q[j],
            scale: -soft.1,
            bound_row: bound.0,
        },
    ))
}
