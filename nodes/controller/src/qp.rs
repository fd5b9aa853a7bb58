//! The QP of chapter 5 in Clarabel's form `min ½ zᵀ P z + qᵀ z  s.t.  A z + s = b, s ≥ 0`,
//! with the decision vector of eq. 5.72, `z = [𝒰; u_sl_p; Δv_sl]`, and a fixed row layout so
//! that one solver per shape is built once and updated in place every tick.
//!
//! Scaling (THESIS-NOTES on eq. 5.26 vs 5.70): we minimise `J̄ = 𝒰ᵀH𝒰 + 2fᵀ𝒰 + s_p‖u_sl_p‖² +
//! s_a‖Δv_sl‖²` (eq. 5.26, 5.68), i.e. Clarabel's `P = 2 blkdiag(H, S_p, S_a)`, `q = 2 f̄`.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettings, DefaultSettingsBuilder, DefaultSolver, IPSolver, NonnegativeConeT,
    SolverStatus,
};
use nalgebra::{DMatrix, DVector};
use std::collections::BTreeMap;

/// What a constraint row means (for the checker, the diagnostics and the markers).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RowKind {
    /// Wheel-speed limit at step i (eq. 5.36–5.41).
    WheelSpeed { step: usize },
    /// Velocity variation at step i on one axis (eq. 5.51, 5.73).
    VelocityVariation { step: usize, axis: usize },
    /// Bounds of a slack variable (eq. 5.91–5.92).
    SlackBound,
    /// Position constraint of pedestrian slot j at step i (eq. 5.79); inactive rows are 0 ≤ 1.
    Pedestrian { slot: usize, step: usize },
    /// Wall half-plane slot w at step i (beyond the thesis); inactive rows are 0 ≤ 1.
    Wall { slot: usize, step: usize },
}

/// The QP's shape: horizon N, pedestrian slots and wall slots per step.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub struct QpLayout {
    pub horizon: usize,
    pub ped_slots: usize,
    pub wall_slots: usize,
}

impl QpLayout {
    /// Number of decision variables, 2N + n_obs + 2 (eq. 5.72).
    pub fn n_vars(&self) -> usize {
        2 * self.horizon + self.ped_slots + 2
    }
    /// Column of u(k+i) on `axis` (0 = x, 1 = y).
    pub fn u(&self, step: usize, axis: usize) -> usize {
        2 * step + axis
    }
    /// Column of the personal-space slack u_sl_p of slot j.
    pub fn slack_p(&self, slot: usize) -> usize {
        2 * self.horizon + slot
    }
    /// Column of the acceleration slack Δv_sl on `axis`.
    pub fn slack_a(&self, axis: usize) -> usize {
        2 * self.horizon + self.ped_slots + axis
    }
    pub fn wheel_rows(&self) -> std::ops::Range<usize> {
        0..4 * self.horizon
    }
    pub fn velocity_rows(&self) -> std::ops::Range<usize> {
        4 * self.horizon..8 * self.horizon
    }
    pub fn slack_rows(&self) -> std::ops::Range<usize> {
        let s = 8 * self.horizon;
        s..s + 2 * self.ped_slots + 4
    }
    /// Row of pedestrian slot j at step i (1..=N).
    pub fn ped_row(&self, slot: usize, step: usize) -> usize {
        self.slack_rows().end + slot * self.horizon + (step - 1)
    }
    /// Row of wall slot w at step i (1..=N).
    pub fn wall_row(&self, slot: usize, step: usize) -> usize {
        self.slack_rows().end + self.ped_slots * self.horizon + slot * self.horizon + (step - 1)
    }
    pub fn n_rows(&self) -> usize {
        self.slack_rows().end + (self.ped_slots + self.wall_slots) * self.horizon
    }

    /// The kind of every row, in order.
    pub fn row_kinds(&self) -> Vec<RowKind> {
        let n = self.horizon;
        let mut k = Vec::with_capacity(self.n_rows());
        for i in 0..2 * n {
            k.push(RowKind::WheelSpeed { step: (i % n) });
            k.push(RowKind::WheelSpeed { step: (i % n) });
        }
        for i in 0..n {
            for axis in 0..2 {
                k.push(RowKind::VelocityVariation { step: i, axis });
                k.push(RowKind::VelocityVariation { step: i, axis });
            }
        }
        for _ in self.slack_rows() {
            k.push(RowKind::SlackBound);
        }
        for slot in 0..self.ped_slots {
            for step in 1..=n {
                k.push(RowKind::Pedestrian { slot, step });
            }
        }
        for slot in 0..self.wall_slots {
            for step in 1..=n {
                k.push(RowKind::Wall { slot, step });
            }
        }
        k
    }

    /// The structural non-zeros of A, decided by the layout alone (never by values), so
    /// the pattern is the same every tick: `mask[row][col]`.
    pub fn a_pattern(&self) -> Vec<Vec<bool>> {
        let (n, nv) = (self.horizon, self.n_vars());
        let mut m = vec![vec![false; nv]; self.n_rows()];
        // Wheel speed: rows 2i, 2i+1 (and 2N + 2i, 2N + 2i + 1) use u(i).
        for i in 0..n {
            for r in [2 * i, 2 * i + 1, 2 * n + 2 * i, 2 * n + 2 * i + 1] {
                m[r][self.u(i, 0)] = true;
                m[r][self.u(i, 1)] = true;
            }
        }
        // Velocity variation: u(i), u(i−1) on the axis, and the axis slack.
        let v0 = self.velocity_rows().start;
        for i in 0..n {
            for axis in 0..2 {
                for s in 0..2 {
                    let r = v0 + 4 * i + 2 * axis + s;
                    m[r][self.u(i, axis)] = true;
                    if i > 0 {
                        m[r][self.u(i - 1, axis)] = true;
                    }
                    m[r][self.slack_a(axis)] = true;
                }
            }
        }
        // Slack bounds.
        let s0 = self.slack_rows().start;
        for j in 0..self.ped_slots {
            m[s0 + 2 * j][self.slack_p(j)] = true;
            m[s0 + 2 * j + 1][self.slack_p(j)] = true;
        }
        for axis in 0..2 {
            let r = s0 + 2 * self.ped_slots + 2 * axis;
            m[r][self.slack_a(axis)] = true;
            m[r + 1][self.slack_a(axis)] = true;
        }
        // Position rows: step i depends on u(0..i) through ℬ (eq. 5.65, 5.89).
        for step in 1..=n {
            for j in 0..self.ped_slots {
                let r = self.ped_row(j, step);
                m[r][..2 * step].fill(true);
                m[r][self.slack_p(j)] = true;
            }
            for w in 0..self.wall_slots {
                let r = self.wall_row(w, step);
                m[r][..2 * step].fill(true);
            }
        }
        m
    }
}

/// One QP instance: Clarabel data plus row meanings.
#[derive(Debug, Clone, PartialEq)]
pub struct QpData {
    pub layout: QpLayout,
    /// Full symmetric cost matrix P (n × n).
    pub p: DMatrix<f64>,
    pub q: DVector<f64>,
    /// Constraint matrix A (m × n); zeros outside the layout's pattern.
    pub a: DMatrix<f64>,
    pub b: DVector<f64>,
    pub kinds: Vec<RowKind>,
}

impl QpData {
    /// An all-inactive instance of `layout` with cost matrix `p`: A = 0, b = 1.
    pub fn new(layout: QpLayout, p: DMatrix<f64>) -> Self {
        let (m, n) = (layout.n_rows(), layout.n_vars());
        Self {
            layout,
            p,
            q: DVector::zeros(n),
            a: DMatrix::zeros(m, n),
            b: DVector::from_element(m, 1.0),
            kinds: layout.row_kinds(),
        }
    }

    /// Upper triangle of P in CSC (all of the dense upper triangle is structural).
    pub fn p_csc(&self) -> CscMatrix<f64> {
        let n = self.p.ncols();
        let mut colptr = Vec::with_capacity(n + 1);
        let mut rowval = Vec::new();
        let mut nzval = Vec::new();
        colptr.push(0);
        for c in 0..n {
            for r in 0..=c {
                // The slack blocks are diagonal: keep only their diagonal.
                let slack = r >= 2 * self.layout.horizon || c >= 2 * self.layout.horizon;
                if !slack || r == c {
                    rowval.push(r);
                    nzval.push(self.p[(r, c)]);
                }
            }
            colptr.push(rowval.len());
        }
        CscMatrix::new(n, n, colptr, rowval, nzval)
    }

    /// A in CSC with the layout's fixed pattern.
    pub fn a_csc(&self, pattern: &[Vec<bool>]) -> CscMatrix<f64> {
        let (m, n) = (self.a.nrows(), self.a.ncols());
        let mut colptr = Vec::with_capacity(n + 1);
        let mut rowval = Vec::new();
        let mut nzval = Vec::new();
        colptr.push(0);
        for c in 0..n {
            for (r, row) in pattern.iter().enumerate().take(m) {
                if row[c] {
                    rowval.push(r);
                    nzval.push(self.a[(r, c)]);
                }
            }
            colptr.push(rowval.len());
        }
        CscMatrix::new(m, n, colptr, rowval, nzval)
    }

    /// Objective ½ zᵀ P z + qᵀ z.
    pub fn objective(&self, z: &[f64]) -> f64 {
        let z = DVector::from_column_slice(z);
        0.5 * (z.transpose() * &self.p * &z)[(0, 0)] + self.q.dot(&z)
    }
}

/// A violated row found by [`check_solution`].
#[derive(Debug, Clone, PartialEq)]
pub struct Violation {
    pub row: usize,
    pub kind: RowKind,
    /// `a_row · z − b_row` (> tol).
    pub excess: f64,
}

/// Checks `A z ≤ b + tol` row by row; returns every violated row. Used by the tests on
/// every returned solution.
pub fn check_solution(qp: &QpData, z: &[f64], tol: f64) -> Vec<Violation> {
    let zv = DVector::from_column_slice(z);
    let az = &qp.a * zv;
    (0..qp.b.len())
        .filter_map(|r| {
            let excess = az[r] - qp.b[r];
            (excess > tol || !excess.is_finite()).then_some(Violation {
                row: r,
                kind: qp.kinds[r],
                excess,
            })
        })
        .collect()
}

/// What the solver returned.
#[derive(Debug, Clone, PartialEq)]
pub struct QpSolution {
    pub status: SolverStatus,
    pub z: Vec<f64>,
    pub iterations: u32,
    /// True when this solve had to build a new solver (a new shape).
    pub rebuilt: bool,
}

/// A built solver with the A pattern and the P it was built with.
type CachedSolver = (DefaultSolver<f64>, Vec<Vec<bool>>, DMatrix<f64>);

/// Clarabel solvers, one per QP shape, built on first use and updated in place after.
pub struct QpSolver {
    settings: DefaultSettings<f64>,
    cache: BTreeMap<QpLayout, CachedSolver>,
    positions: PositionCache,
}

impl std::fmt::Debug for QpSolver {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("QpSolver")
            .field("shapes", &self.cache.keys().collect::<Vec<_>>())
            .finish()
    }
}

impl QpSolver {
    pub fn new(max_iterations: u32) -> Self {
        // Presolve and zero-dropping off so that `update_*` keep the pattern (Clarabel docs).
        let settings = DefaultSettingsBuilder::default()
            .verbose(false)
            .presolve_enable(false)
            .input_sparse_dropzeros(false)
            .max_iter(max_iterations)
            .build()
            .unwrap_or_default();
        Self {
            settings,
            cache: BTreeMap::new(),
            positions: PositionCache::default(),
        }
    }

    /// Number of shapes built so far (both forms).
    pub fn shapes(&self) -> usize {
        self.cache.len() + self.positions.solvers.len()
    }

    /// Solves `qp`, reusing the solver of its shape when one exists.
    pub fn solve(&mut self, qp: &QpData) -> Result<QpSolution, String> {
        let mut rebuilt = false;
        let reuse = match self.cache.get(&qp.layout) {
            Some((_, _, p)) => *p == qp.p,
            None => false,
        };
        if !reuse {
            let pattern = qp.layout.a_pattern();
            let cones = [NonnegativeConeT(qp.layout.n_rows())];
            let solver = DefaultSolver::new(
                &qp.p_csc(),
                qp.q.as_slice(),
                &qp.a_csc(&pattern),
                qp.b.as_slice(),
                &cones,
                self.settings.clone(),
            )
            .map_err(|e| e.to_string())?;
            self.cache
                .insert(qp.layout, (solver, pattern, qp.p.clone()));
            rebuilt = true;
        }
        let Some((solver, pattern, _)) = self.cache.get_mut(&qp.layout) else {
            return Err("solver cache lost its entry".into());
        };
        if !rebuilt {
            let a = qp.a_csc(pattern);
            solver
                .update_q(&qp.q.as_slice().to_vec())
                .map_err(|e| e.to_string())?;
            solver.update_A(&a.nzval).map_err(|e| e.to_string())?;
            solver
                .update_b(&qp.b.as_slice().to_vec())
                .map_err(|e| e.to_string())?;
        }
        solver.solve();
        let sol = &solver.solution;
        Ok(QpSolution {
            status: sol.status,
            z: sol.x.clone(),
            iterations: sol.iterations,
            rebuilt,
        })
    }
}

/// The same QP in the positions of P: `z = [𝒰; u_sl_p; Δv_sl]` becomes `y = [X; u_sl_p;
/// Δv_sl]` with `X = (ξ(k+1) − ξ(k), …, ξ(k+N) − ξ(k))` (positions relative to now, so the
/// solver's tolerances act on magnitudes like those of 𝒰) and `u(k+i) = (ξ(k+i+1) −
/// ξ(k+i)) / τ` (eq. 4.9, A = I, B = τ I), i.e. `𝒰 = T X` with T lower bidiagonal.
///
/// Not in the thesis: a change of variables for speed, with the same optimum. In 𝒰 every
/// position row at step i has 2i non-zeros (eq. 5.65) and P is dense; in X a position row has
/// two, a wheel row four, an acceleration row three, and `P_X = Tᵀ 2H T = 2(𝒬 + Tᵀℛ T)` is
/// banded, so the KKT factorisation is several times cheaper. The transformed data are checked
/// to have no entry outside the banded pattern (else the caller falls back to the 𝒰 form).
#[derive(Debug, Clone, PartialEq)]
struct PositionForm {
    /// P_X (full, symmetric), q_X, A_X, b_X.
    p: DMatrix<f64>,
    q: Vec<f64>,
    a: DMatrix<f64>,
    b: Vec<f64>,
}

/// The structural pattern of A in the positions form, `mask[row][col]`.
fn position_a_pattern(layout: &QpLayout) -> Vec<Vec<bool>> {
    let n2 = 2 * layout.horizon;
    let u_pat = layout.a_pattern();
    let kinds = layout.row_kinds();
    u_pat
        .iter()
        .zip(&kinds)
        .map(|(row, kind)| {
            let mut y = vec![false; row.len()];
            match kind {
                RowKind::Pedestrian { step, .. } | RowKind::Wall { step, .. } => {
                    // h·C_i only involves ξ(k+i).
                    y[2 * (step - 1)] = true;
                    y[2 * (step - 1) + 1] = true;
                }
                _ => {
                    for j in 0..n2 {
                        y[j] = row[j] || (j + 2 < n2 && row[j + 2]);
                    }
                }
            }
            y[n2..].copy_from_slice(&row[n2..]);
            y
        })
        .collect()
}

/// P_X's pattern (upper triangle): the same or neighbouring steps; slack blocks diagonal.
fn position_p_in_pattern(layout: &QpLayout, r: usize, c: usize) -> bool {
    let n2 = 2 * layout.horizon;
    if r >= n2 || c >= n2 {
        return r == c;
    }
    (r / 2).abs_diff(c / 2) <= 1
}

impl PositionForm {
    /// Transforms `qp` (in 𝒰) with step τ; None when the data do not have the banded
    /// structure (then the 𝒰 form is solved).
    fn new(qp: &QpData, pattern: &[Vec<bool>], tau: f64) -> Option<Self> {
        let l = qp.layout;
        let n2 = 2 * l.horizon;
        let nv = l.n_vars();
        let m = l.n_rows();
        if !(tau.is_finite() && tau > 0.0) || qp.p.nrows() != nv || qp.a.shape() != (m, nv) {
            return None;
        }
        let inv = 1.0 / tau;
        // P_uu T, column j: (P[:, j] − P[:, j+2]) / τ.
        let mut pt = DMatrix::zeros(nv, n2);
        for j in 0..n2 {
            for r in 0..nv {
                let next = if j + 2 < n2 { qp.p[(r, j + 2)] } else { 0.0 };
                pt[(r, j)] = (qp.p[(r, j)] - next) * inv;
            }
        }
        let mut p = qp.p.clone();
        let mut scale = 0.0f64;
        for i in 0..n2 {
            for j in 0..n2 {
                let next = if i + 2 < n2 { pt[(i + 2, j)] } else { 0.0 };
                let v = (pt[(i, j)] - next) * inv;
                p[(i, j)] = v;
                scale = scale.max(v.abs());
            }
        }
        // The cross blocks P_{u,slack} must be zero (blkdiag) for the slack block to stay.
        for i in 0..n2 {
            for j in n2..nv {
                if qp.p[(i, j)] != 0.0 || qp.p[(j, i)] != 0.0 {
                    return None;
                }
            }
        }
        let tol = 1e-9 * scale.max(1.0);
        for i in 0..n2 {
            for j in 0..n2 {
                if !position_p_in_pattern(&l, i, j) {
                    if p[(i, j)].abs() > tol {
                        return None;
                    }
                    p[(i, j)] = 0.0;
                }
            }
        }
        // q_X = Tᵀ q_u.
        let mut qu: Vec<f64> = (0..n2).map(|r| qp.q[r]).collect();
        qu.push(0.0);
        qu.push(0.0);
        let mut q: Vec<f64> = (0..n2).map(|i| (qu[i] - qu[i + 2]) * inv).collect();
        q.extend((n2..nv).map(|j| qp.q[j]));
        // A_X = A_u T, b_X = b.
        let mut a = DMatrix::zeros(m, nv);
        for j in 0..n2 {
            for r in 0..m {
                let next = if j + 2 < n2 { qp.a[(r, j + 2)] } else { 0.0 };
                a[(r, j)] = (qp.a[(r, j)] - next) * inv;
            }
        }
        for j in n2..nv {
            for r in 0..m {
                a[(r, j)] = qp.a[(r, j)];
            }
        }
        let mut b = Vec::with_capacity(m);
        for (r, row) in pattern.iter().enumerate().take(m) {
            let mut row_scale = 1.0f64;
            for j in 0..nv {
                row_scale = row_scale.max(a[(r, j)].abs());
            }
            for (j, &structural) in row.iter().enumerate() {
                if !structural {
                    if a[(r, j)].abs() > 1e-9 * row_scale {
                        return None;
                    }
                    a[(r, j)] = 0.0;
                }
            }
            b.push(qp.b[r]);
        }
        Some(Self { p, q, a, b })
    }

    /// Back to 𝒰: `u(k+i) = (ξ(k+i+1) − ξ(k+i)) / τ`; the slacks are shared.
    fn to_inputs(y: &[f64], n2: usize, tau: f64) -> Vec<f64> {
        let mut z = y.to_vec();
        for i in 0..n2 {
            let prev = if i >= 2 { y[i - 2] } else { 0.0 };
            z[i] = (y[i] - prev) / tau;
        }
        z
    }

    fn p_csc(&self, layout: &QpLayout) -> CscMatrix<f64> {
        let n = self.p.ncols();
        let mut colptr = Vec::with_capacity(n + 1);
        let mut rowval = Vec::new();
        let mut nzval = Vec::new();
        colptr.push(0);
        for c in 0..n {
            for r in 0..=c {
                if position_p_in_pattern(layout, r, c) {
                    rowval.push(r);
                    nzval.push(self.p[(r, c)]);
                }
            }
            colptr.push(rowval.len());
        }
        CscMatrix::new(n, n, colptr, rowval, nzval)
    }
}

/// A built positions-form solver: the solver, the (row, col) of A's non-zeros in CSC order
/// and the P_X it was built with.
type PositionSolver = (DefaultSolver<f64>, Vec<(usize, usize)>, DMatrix<f64>);

/// Clarabel solvers for the positions form of the QP ([`QpSolver::solve_in_positions`]).
#[derive(Default)]
struct PositionCache {
    solvers: BTreeMap<QpLayout, PositionSolver>,
    patterns: BTreeMap<QpLayout, Vec<Vec<bool>>>,
}

impl QpSolver {
    /// Solves `qp` (built for the step `tau`) in the positions of P (`PositionForm`: same
    /// optimum, a sparser KKT system) and returns the solution in `qp`'s own variables.
    /// Falls back to [`QpSolver::solve`] when `qp` does not have the structure of the MPC
    /// (A = I, B = τ I).
    pub fn solve_in_positions(&mut self, qp: &QpData, tau: f64) -> Result<QpSolution, String> {
        let layout = qp.layout;
        let pattern = self
            .positions
            .patterns
            .entry(layout)
            .or_insert_with(|| position_a_pattern(&layout));
        let Some(form) = PositionForm::new(qp, pattern, tau) else {
            return self.solve(qp);
        };
        let mut rebuilt = false;
        let reuse = match self.positions.solvers.get(&layout) {
            Some((_, _, p)) => *p == form.p,
            None => false,
        };
        if !reuse {
            let (m, n) = (layout.n_rows(), layout.n_vars());
            let mut colptr = Vec::with_capacity(n + 1);
            let mut rowval = Vec::new();
            let mut nzval = Vec::new();
            let mut entries = Vec::new();
            colptr.push(0);
            for c in 0..n {
                for (r, row) in pattern.iter().enumerate().take(m) {
                    if row[c] {
                        rowval.push(r);
                        nzval.push(form.a[(r, c)]);
                        entries.push((r, c));
                    }
                }
                colptr.push(rowval.len());
            }
            let a = CscMatrix::new(m, n, colptr, rowval, nzval);
            let cones = [NonnegativeConeT(m)];
            let solver = DefaultSolver::new(
                &form.p_csc(&layout),
                &form.q,
                &a,
                &form.b,
                &cones,
                self.settings.clone(),
            )
            .map_err(|e| e.to_string())?;
            self.positions
                .solvers
                .insert(layout, (solver, entries, form.p.clone()));
            rebuilt = true;
        }
        let Some((solver, entries, _)) = self.positions.solvers.get_mut(&layout) else {
            return Err("solver cache lost its entry".into());
        };
        if !rebuilt {
            let nz: Vec<f64> = entries.iter().map(|&(r, c)| form.a[(r, c)]).collect();
            solver.update_q(&form.q).map_err(|e| e.to_string())?;
            solver.update_A(&nz).map_err(|e| e.to_string())?;
            solver.update_b(&form.b).map_err(|e| e.to_string())?;
        }
        solver.solve();
        let sol = &solver.solution;
        Ok(QpSolution {
            status: sol.status,
            z: PositionForm::to_inputs(&sol.x, 2 * layout.horizon, tau),
            iterations: sol.iterations,
            rebuilt,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn layout_rows_and_pattern_agree() {
        let l = QpLayout {
            horizon: 4,
            ped_slots: 2,
            wall_slots: 1,
        };
        assert_eq!(l.n_vars(), 12);
        assert_eq!(l.row_kinds().len(), l.n_rows());
        assert_eq!(l.n_rows(), 16 + 16 + 8 + 8 + 4);
        let pat = l.a_pattern();
        // The last pedestrian row of step N uses all 2N inputs and its slack.
        let r = l.ped_row(1, 4);
        assert_eq!(pat[r].iter().filter(|&&b| b).count(), 9);
        assert!(pat[r][l.slack_p(1)] && !pat[r][l.slack_p(0)]);
        assert!(matches!(
            l.row_kinds()[l.wall_row(0, 2)],
            RowKind::Wall { slot: 0, step: 2 }
        ));
    }

    #[test]
    fn positions_form_has_the_optimum_of_the_inputs_form() {
        use crate::{Controller, ControllerParams};
        use folla_types::{Obstacle, Pose2, Trajectory, TrajectoryPoint, Twist2, Vec2, World};
        let params = ControllerParams::default();
        let mut c = Controller::new(params.clone()).unwrap();
        c.set_world(&World::new([0.0, 0.0, 12.0, 6.0], vec![]).unwrap(), 0.05)
            .unwrap();
        let pts = (0..=100)
            .map(|k| {
                let t = k as f64 * 0.2;
                let v = (0.25 * t).min(0.5);
                let x = if t < 2.0 {
                    0.125 * t * t
                } else {
                    0.5 + 0.5 * (t - 2.0)
                };
                TrajectoryPoint::new(t, Vec2::new(0.75 + x, 3.0), Vec2::new(v, 0.0))
            })
            .collect();
        c.set_trajectory(Trajectory::new(pts).unwrap());
        c.set_record_qp(true);
        let peds0: Vec<Obstacle> = (0..5)
            .map(|j| {
                let p = Vec2::new(3.0 + 1.2 * j as f64, 1.5 + 0.7 * j as f64);
                Obstacle::new(j, p, Vec2::new(-0.1, 0.1 - 0.05 * j as f64), 0.3)
            })
            .collect();
        let (mut pose, mut tw) = (Pose2::new(0.5, 3.0, 0.0), Twist2::new(0.0, 0.0));
        let (mut plain, mut positions) = (QpSolver::new(100), QpSolver::new(100));
        let (mut compared, mut with_peds) = (0, 0);
        for k in 0..60 {
            let t = k as f64 * 0.2;
            let peds: Vec<Obstacle> = peds0
                .iter()
                .map(|o| Obstacle {
                    position: o.predict(t),
                    ..*o
                })
                .collect();
            let out = c.step(t, pose, tw, t, &peds);
            if let Some(rec) = &out.diagnostics.qp {
                let a = plain.solve(&rec.qp).unwrap();
                let b = positions.solve_in_positions(&rec.qp, params.tau).unwrap();
                if a.status == SolverStatus::Solved && b.status == SolverStatus::Solved {
                    let dz = a.z.iter().zip(&b.z).map(|(x, y)| (x - y).abs());
                    let dz = dz.fold(0.0, f64::max);
                    let (ja, jb) = (rec.qp.objective(&a.z), rec.qp.objective(&b.z));
                    assert!((ja - jb).abs() <= 1e-6 * (1.0 + ja.abs()), "{ja} vs {jb}");
                    // With a personal-space slack in use, s_p = 1e9 dominates the objective
                    // and the solver's relative gap leaves 𝒰 loose (cm); otherwise it is
                    // determined to the solver's accuracy.
                    let l = rec.qp.layout;
                    let slack = (0..l.ped_slots)
                        .map(|j| a.z[l.slack_p(j)])
                        .fold(0.0, f64::max);
                    if slack < 1e-6 {
                        assert!(dz < 1e-4, "t = {t}: solutions differ by {dz}");
                    }
                    assert!(check_solution(&rec.qp, &b.z, 1e-6).is_empty());
                    compared += 1;
                    with_peds += usize::from(rec.qp.layout.ped_slots > 0);
                }
            }
            tw = out.cmd;
            for _ in 0..20 {
                pose.x += tw.v * pose.yaw.cos() * 0.01;
                pose.y += tw.v * pose.yaw.sin() * 0.01;
                pose.yaw += tw.omega * 0.01;
            }
        }
        assert!(
            compared > 30 && with_peds > 5,
            "{compared} compared, {with_peds} with pedestrians"
        );
    }

    #[test]
    fn positions_form_refuses_data_without_the_mpc_structure() {
        // A row on u(k+1) alone is not banded in the positions: A_X gets a non-zero at the
        // step before, outside the pattern of a position row; the solve falls back.
        let l = QpLayout {
            horizon: 3,
            ped_slots: 1,
            wall_slots: 0,
        };
        let n = l.n_vars();
        let mut qp = QpData::new(l, DMatrix::identity(n, n) * 2.0);
        qp.q[0] = -1.0;
        let r = l.ped_row(0, 2);
        qp.a[(r, l.u(1, 0))] = 1.0; // only the second input: not h·B_2 𝒰
        qp.b[r] = 0.1;
        let pattern = position_a_pattern(&l);
        assert!(PositionForm::new(&qp, &pattern, 0.2).is_none());
        let mut s = QpSolver::new(100);
        let sol = s.solve_in_positions(&qp, 0.2).unwrap();
        assert_eq!(sol.status, SolverStatus::Solved);
        assert!(check_solution(&qp, &sol.z, 1e-7).is_empty());
    }

    #[test]
    fn tiny_qp_solves_and_updates() {
        // min (u0 − 1)² subject to everything inactive except the wheel row u0 ≤ 0.5.
        let l = QpLayout {
            horizon: 2,
            ped_slots: 0,
            wall_slots: 0,
        };
        let mut p = DMatrix::identity(l.n_vars(), l.n_vars()) * 2.0;
        p[(0, 0)] = 2.0;
        let mut qp = QpData::new(l, p);
        qp.q[0] = -2.0;
        qp.a[(0, 0)] = 1.0;
        qp.b[0] = 0.5;
        let mut s = QpSolver::new(100);
        let sol = s.solve(&qp).unwrap();
        assert_eq!(sol.status, SolverStatus::Solved);
        assert!(sol.rebuilt);
        assert!((sol.z[0] - 0.5).abs() < 1e-6);
        assert!(check_solution(&qp, &sol.z, 1e-7).is_empty());
        qp.b[0] = 0.25;
        let sol = s.solve(&qp).unwrap();
        assert!(!sol.rebuilt);
        assert!((sol.z[0] - 0.25).abs() < 1e-6);
        // Infeasible: u0 ≤ −1 and −u0 ≤ −1.
        qp.b[0] = -1.0;
        qp.a[(2 * l.horizon, 0)] = -1.0;
        qp.b[2 * l.horizon] = -1.0;
        let sol = s.solve(&qp).unwrap();
        assert_eq!(sol.status, SolverStatus::PrimalInfeasible);
    }
}
