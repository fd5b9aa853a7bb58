//! The QP of chapter 5 in Clarabel's form `min ½ yᵀ P y + qᵀ y  s.t.  A y + s = b, s ≥ 0`,
//! written in the positions of P and with only the rows that exist this tick.
//!
//! **Variables.** `y = [X; w_p; t_c; w_a]` with
//! - `X = (ξ(k+1) − ξ(k), …, ξ(k+N) − ξ(k))`, the positions of P relative to now (2N);
//!   the inputs of eq. 5.72 are `u(k+i) = (X_{i+1} − X_i) / τ` (eq. 4.9 with A = I, B = τ I;
//!   X₀ = 0), i.e. `𝒰 = T X` with T lower bidiagonal and invertible;
//! - `w_p = k_p u_sl_p`, the personal-space slack of each pedestrian slot (eq. 5.79–5.82);
//! - `t_c = k_c σ`, the virtual-box slack of each pedestrian row (deviation, see
//!   [`SlackScales::c`]), then `t_w = k_w σ`, the slack of each wall row (beyond the thesis,
//!   see [`SlackScales::w`]): one block of soft-row slacks, each with a linear cost only;
//! - `w_a = k_a Δv_sl`, the two acceleration slacks (eq. 5.73–5.74).
//!
//! Not in the thesis: a change of variables, with the same optimum. In 𝒰 (eq. 5.65) every
//! position row at step i has 2i non-zeros and the Hessian H is dense; in X a position row
//! has two, a wheel row four, an acceleration row up to six, and P is banded, so the KKT
//! factorisation is several times cheaper. The slack scales make every diagonal entry of P
//! O(1): with s_p = 1e9 on the raw u_sl_p the interior-point method stalled or needed a
//! second, better-conditioned solve (the former `s_p_retry`).
//!
//! **Rows.** Only rows that constrain something: the wheel and acceleration rows, the slack
//! bounds, and one row per *active* pedestrian or wall half-plane (no `0 ≤ 1` placeholders).
//! [`QpSolver`] keeps one Clarabel solver and updates its data in place while the sparsity
//! pattern stays the same (no pedestrian or wall row appearing or vanishing); otherwise it
//! builds a new one, which at this size costs about as much as one solve.
//!
//! **Solvers.** [`MpcQpSolver`] solves with the one [`crate::ControllerParams::qp_solver`]
//! names: the warm-started dual active-set solver of [`active_set`] (the default, Clarabel in
//! the same tick when it fails) or Clarabel alone, the reference.
//!
//! Scaling (eq. 5.26 vs 5.70, settled in docs/thesis.md, "The QP"): the objective is
//! `J = Σ‖ξ − ξ_ref‖²_{Q,S} + Σ‖u − u_ref‖²_R + s_p‖u_sl_p‖² + s_a‖Δv_sl‖² + s_c Σσ_c + s_w Σσ_w`
//! minus its constant, i.e. Clarabel's `P = ∇²J`.

pub mod active_set;
pub mod banded_cholesky;
pub mod gram_ldl;
pub mod mpc_solver;
pub mod soft_rows;
pub mod warm_start;

pub use mpc_solver::{MpcQpSolver, QpRole, QpSolverKind};

use active_set::ActiveSetStatus;
use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettings, DefaultSettingsBuilder, DefaultSolver, IPSolver, NonnegativeConeT,
    SolverStatus,
};

/// What a constraint row means (for the checker, the diagnostics and the markers).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum RowKind {
    /// Wheel-speed limit at step i (eq. 5.36–5.41).
    WheelSpeed { step: usize },
    /// Velocity variation at step i on one axis (eq. 5.51, 5.73).
    VelocityVariation { step: usize, axis: usize },
    /// The chair's linear (`angular: false`) or angular acceleration at step i (beyond the
    /// thesis, [`crate::constraints::chair_acceleration`]).
    ChairAcceleration { step: usize, angular: bool },
    /// Bounds of a slack variable (eq. 5.91–5.92).
    SlackBound,
    /// Position constraint of pedestrian slot j at step i (eq. 5.79).
    Pedestrian { slot: usize, step: usize },
    /// Wall half-plane at step i (beyond the thesis).
    Wall { step: usize },
}

/// The QP's variables: horizon N, pedestrian slots, and the number of soft-row slacks σ:
/// virtual-box slacks (one per pedestrian row with soft r_c, `s_c > 0`; none with the
/// thesis's hard r_c) followed by wall slacks (one per wall row with soft walls, `s_w > 0`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub struct QpLayout {
    pub horizon: usize,
    pub ped_slots: usize,
    pub virtual_box_slacks: usize,
    pub wall_slacks: usize,
}

impl QpLayout {
    /// Number of decision variables, 2N + n_obs + 2 (eq. 5.72), plus the σ.
    pub fn n_vars(&self) -> usize {
        2 * self.horizon + self.ped_slots + self.soft_row_slacks() + 2
    }
    /// Number of soft-row slacks σ (pedestrian and wall rows).
    pub fn soft_row_slacks(&self) -> usize {
        self.virtual_box_slacks + self.wall_slacks
    }
    /// Column of X_step (= ξ(k+step) − ξ(k)) on `axis` (0 = x, 1 = y), step 1..=N.
    pub fn x(&self, step: usize, axis: usize) -> usize {
        2 * (step - 1) + axis
    }
    /// Column of the (scaled) personal-space slack of slot j.
    pub fn slack_p(&self, slot: usize) -> usize {
        2 * self.horizon + slot
    }
    /// Column of the (scaled) virtual-box slack σ of the k-th pedestrian row; also the first
    /// column of the soft-row block (k = 0) when there are none.
    pub fn slack_c(&self, k: usize) -> usize {
        2 * self.horizon + self.ped_slots + k
    }
    /// Column of the (scaled) slack σ of the k-th wall row (after the virtual-box slacks).
    pub fn slack_w(&self, k: usize) -> usize {
        self.slack_c(self.virtual_box_slacks + k)
    }
    /// Column of the (scaled) acceleration slack Δv_sl on `axis`.
    pub fn slack_a(&self, axis: usize) -> usize {
        self.n_vars() - 2 + axis
    }
}

/// Variable scales of the slacks: the solver sees `k · (physical slack)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SlackScales {
    /// k_p = √s_p: `s_p u_sl²` becomes `w_p²`.
    pub p: f64,
    /// k_c: σ (m) = t_c / k_c. Deviation from the thesis (soft r_c): σ ≥ 0 relaxes the hard
    /// part of one pedestrian row, `h·C ≤ l − Δl (1 − u_sl) + σ`, at the linear cost s_c σ
    /// (an exact ℓ1 penalty, one σ per row so that an unavoidable violation at one step buys
    /// no violation at the others). k_c = √s_c splits the scale between the cost (√s_c) and
    /// the row (1/√s_c): with k_c = s_c Clarabel's infeasibility test fires on the tiny row
    /// coefficient, with k_c = 1 the huge cost entry ruins its cost scaling.
    pub c: f64,
    /// k_w = √s_w: σ (m) of a wall row = t_w / k_w, the same soft row as [`SlackScales::c`]
    /// (see [`crate::ControllerParams::s_w`] for why walls are soft).
    pub w: f64,
    /// k_a = √s_a.
    pub a: f64,
}

impl SlackScales {
    pub fn new(s_p: f64, s_c: f64, s_w: f64, s_a: f64) -> Self {
        Self {
            p: s_p.sqrt(),
            c: soft_row_scale(s_c),
            w: soft_row_scale(s_w),
            a: s_a.sqrt(),
        }
    }

    /// The scales of `params`' slack weights.
    pub fn of(params: &crate::ControllerParams) -> Self {
        Self::new(params.s_p, params.s_c, params.s_w, params.s_a)
    }
}

/// Variable scale of a soft-row slack with linear weight `s` (1/m): √s, split between cost
/// and row ([`SlackScales::c`]); 1 for a hard row (s = 0, no slack column).
pub fn soft_row_scale(s: f64) -> f64 {
    if s > 0.0 {
        s.sqrt()
    } else {
        1.0
    }
}

/// One QP instance: Clarabel data plus row meanings.
#[derive(Debug, Clone, PartialEq)]
pub struct QpData {
    pub layout: QpLayout,
    pub scales: SlackScales,
    /// Step τ of the change of variables `u(k+i) = (X_{i+1} − X_i) / τ`.
    pub tau: f64,
    /// Upper triangle of P (n × n).
    pub p: CscMatrix<f64>,
    pub q: Vec<f64>,
    /// A (m × n).
    pub a: CscMatrix<f64>,
    pub b: Vec<f64>,
    pub kinds: Vec<RowKind>,
    /// The pedestrian id of each slot (what identifies a pedestrian row from tick to tick).
    pub pedestrian_ids: Vec<u32>,
}

impl QpData {
    /// Objective ½ yᵀ P y + qᵀ y (P given by its upper triangle).
    pub fn objective(&self, y: &[f64]) -> f64 {
        let mut quad = 0.0;
        for c in 0..self.p.n {
            for k in self.p.colptr[c]..self.p.colptr[c + 1] {
                let r = self.p.rowval[k];
                let v = self.p.nzval[k] * y[r] * y[c];
                quad += if r == c { 0.5 * v } else { v };
            }
        }
        quad + self.q.iter().zip(y).map(|(q, y)| q * y).sum::<f64>()
    }

    /// A y.
    pub fn a_times(&self, y: &[f64]) -> Vec<f64> {
        let mut out = vec![0.0; self.a.m];
        for (c, &yc) in y.iter().enumerate().take(self.a.n) {
            for k in self.a.colptr[c]..self.a.colptr[c + 1] {
                out[self.a.rowval[k]] += self.a.nzval[k] * yc;
            }
        }
        out
    }

    /// The inputs u(k+i), i = 0..N−1, of a solution `y`.
    pub fn inputs(&self, y: &[f64]) -> Vec<[f64; 2]> {
        let n = self.layout.horizon;
        (0..n)
            .map(|i| {
                let mut u = [0.0; 2];
                for (axis, ua) in u.iter_mut().enumerate() {
                    let prev = if i == 0 {
                        0.0
                    } else {
                        y[self.layout.x(i, axis)]
                    };
                    *ua = (y[self.layout.x(i + 1, axis)] - prev) / self.tau;
                }
                u
            })
            .collect()
    }

    /// u_sl_p of slot j (in [0, 1]).
    pub fn slack_personal_space(&self, y: &[f64], slot: usize) -> f64 {
        y[self.layout.slack_p(slot)] / self.scales.p
    }

    /// The largest σ of slot j's rows, m (0 without virtual-box slacks).
    pub fn slack_virtual_box(&self, y: &[f64], slot: usize) -> f64 {
        if self.layout.virtual_box_slacks == 0 {
            return 0.0;
        }
        self.kinds
            .iter()
            .filter(|k| matches!(k, RowKind::Pedestrian { .. }))
            .enumerate()
            .filter(|(_, k)| matches!(k, RowKind::Pedestrian { slot: s, .. } if *s == slot))
            .map(|(k, _)| y[self.layout.slack_c(k)] / self.scales.c)
            .fold(0.0, f64::max)
    }

    /// The largest σ of the wall rows, m (0 without wall slacks).
    pub fn slack_wall(&self, y: &[f64]) -> f64 {
        (0..self.layout.wall_slacks)
            .map(|k| y[self.layout.slack_w(k)] / self.scales.w)
            .fold(0.0, f64::max)
    }

    /// The sum of every σ (virtual-box and wall rows), m: how far the hard rows had to give.
    pub fn soft_row_slack_total(&self, y: &[f64]) -> f64 {
        let l = &self.layout;
        let vb: f64 = (0..l.virtual_box_slacks)
            .map(|k| y[l.slack_c(k)] / self.scales.c)
            .sum();
        let w: f64 = (0..l.wall_slacks)
            .map(|k| y[l.slack_w(k)] / self.scales.w)
            .sum();
        vb + w
    }

    /// Δv_sl on `axis`, m/s.
    pub fn slack_acceleration(&self, y: &[f64], axis: usize) -> f64 {
        y[self.layout.slack_a(axis)] / self.scales.a
    }
}

/// Collects the rows of one tick and produces the CSC matrix A (column-major) in one pass.
#[derive(Debug, Clone, Default)]
pub struct RowBuilder {
    /// (column, row, value) of every entry.
    entries: Vec<(usize, usize, f64)>,
    b: Vec<f64>,
    kinds: Vec<RowKind>,
}

impl RowBuilder {
    pub fn clear(&mut self) {
        self.entries.clear();
        self.b.clear();
        self.kinds.clear();
    }

    /// Adds the row `Σ coef · y[col] ≤ b`. Explicit zeros are kept (a stable pattern).
    pub fn push(&mut self, kind: RowKind, coefs: &[(usize, f64)], b: f64) {
        let r = self.b.len();
        for &(c, v) in coefs {
            self.entries.push((c, r, v));
        }
        self.b.push(b);
        self.kinds.push(kind);
    }

    pub fn n_rows(&self) -> usize {
        self.b.len()
    }

    /// The finished QP.
    pub fn finish(
        &mut self,
        layout: QpLayout,
        scales: SlackScales,
        tau: f64,
        p: CscMatrix<f64>,
        q: Vec<f64>,
    ) -> QpData {
        let n = layout.n_vars();
        let m = self.b.len();
        // Rows are pushed in order, so sorting by column keeps rows ascending within each.
        self.entries.sort_by_key(|e| e.0);
        let mut colptr = vec![0usize; n + 1];
        for &(c, _, _) in &self.entries {
            colptr[c + 1] += 1;
        }
        for c in 0..n {
            colptr[c + 1] += colptr[c];
        }
        let rowval = self.entries.iter().map(|e| e.1).collect();
        let nzval = self.entries.iter().map(|e| e.2).collect();
        QpData {
            layout,
            scales,
            tau,
            p,
            q,
            a: CscMatrix::new(m, n, colptr, rowval, nzval),
            b: std::mem::take(&mut self.b),
            kinds: std::mem::take(&mut self.kinds),
            pedestrian_ids: Vec::new(),
        }
    }
}

/// A violated row found by [`check_solution`].
#[derive(Debug, Clone, PartialEq)]
pub struct Violation {
    pub row: usize,
    pub kind: RowKind,
    /// `a_row · y − b_row` (> tol).
    pub excess: f64,
}

/// Checks `A y ≤ b + tol` row by row; returns every violated row. Used on every returned
/// solution (controller and tests).
pub fn check_solution(qp: &QpData, y: &[f64], tol: f64) -> Vec<Violation> {
    if y.len() != qp.a.n {
        return vec![Violation {
            row: 0,
            kind: RowKind::SlackBound,
            excess: f64::INFINITY,
        }];
    }
    let ay = qp.a_times(y);
    (0..qp.b.len())
        .filter_map(|r| {
            let excess = ay[r] - qp.b[r];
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
    /// The solution in the QP's own variables `y`.
    pub y: Vec<f64>,
    pub iterations: u32,
    /// True when this solve had to build a new Clarabel solver (a new sparsity pattern).
    pub rebuilt: bool,
    /// The solver that produced `y`.
    pub solver: QpSolverKind,
    /// Why the active-set solver handed this QP to Clarabel, if it did.
    pub fallback: Option<ActiveSetStatus>,
    /// The active-set solver's counts, when it ran (also before a fallback).
    pub active_set: Option<active_set::ActiveSetStats>,
}

/// The sparsity pattern a built solver was made for.
#[derive(Debug, Clone, PartialEq)]
struct Pattern {
    m: usize,
    p_colptr: Vec<usize>,
    p_rowval: Vec<usize>,
    a_colptr: Vec<usize>,
    a_rowval: Vec<usize>,
}

impl Pattern {
    fn of(qp: &QpData) -> Self {
        Self {
            m: qp.a.m,
            p_colptr: qp.p.colptr.clone(),
            p_rowval: qp.p.rowval.clone(),
            a_colptr: qp.a.colptr.clone(),
            a_rowval: qp.a.rowval.clone(),
        }
    }

    fn matches(&self, qp: &QpData) -> bool {
        self.m == qp.a.m
            && self.p_colptr == qp.p.colptr
            && self.p_rowval == qp.p.rowval
            && self.a_colptr == qp.a.colptr
            && self.a_rowval == qp.a.rowval
    }
}

/// One Clarabel solver, updated in place while the pattern stays, rebuilt when it changes.
pub struct QpSolver {
    settings: DefaultSettings<f64>,
    built: Option<(DefaultSolver<f64>, Pattern)>,
    /// Solvers built so far.
    pub builds: usize,
}

impl std::fmt::Debug for QpSolver {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("QpSolver")
            .field("builds", &self.builds)
            .finish()
    }
}

impl QpSolver {
    pub fn new(max_iterations: u32) -> Self {
        Self::with_settings(Self::settings(max_iterations).build().unwrap_or_default())
    }

    /// A solver with tolerances far below the defaults (1e-8): duality gap and feasibility
    /// 1e-12 (cross-checks, where the default's last digits would hide a difference).
    pub fn precise(max_iterations: u32) -> Self {
        let settings = Self::settings(max_iterations)
            .tol_gap_abs(1e-12)
            .tol_gap_rel(1e-12)
            .tol_feas(1e-12)
            .tol_ktratio(1e-10)
            .build()
            .unwrap_or_default();
        Self::with_settings(settings)
    }

    /// The settings every solver shares. Presolve and zero-dropping off so that `update_*`
    /// keep the pattern (Clarabel docs).
    fn settings(max_iterations: u32) -> DefaultSettingsBuilder<f64> {
        let mut b = DefaultSettingsBuilder::default();
        b.verbose(false)
            .presolve_enable(false)
            .input_sparse_dropzeros(false)
            .max_iter(max_iterations);
        b
    }

    fn with_settings(settings: DefaultSettings<f64>) -> Self {
        Self {
            settings,
            built: None,
            builds: 0,
        }
    }

    /// Solves `qp`, reusing the solver when the sparsity pattern is unchanged.
    pub fn solve(&mut self, qp: &QpData) -> Result<QpSolution, String> {
        let reuse = self.built.as_ref().is_some_and(|(_, pat)| pat.matches(qp));
        if reuse {
            if let Some((solver, _)) = self.built.as_mut() {
                // P depends on the predicted headings with a steering cost (`s_omega`).
                solver.update_P(&qp.p.nzval).map_err(|e| e.to_string())?;
                solver.update_q(&qp.q).map_err(|e| e.to_string())?;
                solver.update_A(&qp.a.nzval).map_err(|e| e.to_string())?;
                solver.update_b(&qp.b).map_err(|e| e.to_string())?;
            }
        } else {
            self.built = None;
            let cones = [NonnegativeConeT(qp.a.m)];
            let solver =
                DefaultSolver::new(&qp.p, &qp.q, &qp.a, &qp.b, &cones, self.settings.clone())
                    .map_err(|e| e.to_string())?;
            self.built = Some((solver, Pattern::of(qp)));
            self.builds += 1;
        }
        let Some((solver, _)) = self.built.as_mut() else {
            return Err("no solver".into());
        };
        solver.solve();
        let sol = &solver.solution;
        Ok(QpSolution {
            status: sol.status,
            y: sol.x.clone(),
            iterations: sol.iterations,
            rebuilt: !reuse,
            solver: QpSolverKind::Clarabel,
            fallback: None,
            active_set: None,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn diag_p(n: usize, v: f64) -> CscMatrix<f64> {
        CscMatrix::new(n, n, (0..=n).collect(), (0..n).collect(), vec![v; n])
    }

    #[test]
    fn builder_makes_csc_in_column_order() {
        let l = QpLayout {
            horizon: 2,
            ped_slots: 1,
            virtual_box_slacks: 1,
            wall_slacks: 0,
        };
        assert_eq!(l.n_vars(), 8);
        assert_eq!((l.slack_p(0), l.slack_c(0), l.slack_a(1)), (4, 5, 7));
        let mut rb = RowBuilder::default();
        rb.push(RowKind::WheelSpeed { step: 0 }, &[(2, 1.0), (0, 2.0)], 3.0);
        rb.push(RowKind::SlackBound, &[(0, -1.0), (7, 4.0)], 0.5);
        let qp = rb.finish(
            l,
            SlackScales::new(1.0, 1.0, 1.0, 1.0),
            0.2,
            diag_p(8, 2.0),
            vec![0.0; 8],
        );
        assert_eq!(qp.a.colptr, vec![0, 2, 2, 3, 3, 3, 3, 3, 4]);
        assert_eq!(qp.a.rowval, vec![0, 1, 0, 1]);
        let y = [1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0];
        assert_eq!(qp.a_times(&y), vec![3.0, 3.0]);
        let bad = check_solution(&qp, &y, 1e-9);
        assert_eq!(bad.len(), 1);
        assert_eq!(bad[0].row, 1);
        assert!((bad[0].excess - 2.5).abs() < 1e-12);
        // ½ yᵀ 2I y = |y|² = 3.
        assert!((qp.objective(&y) - 3.0).abs() < 1e-12);
    }

    #[test]
    fn tiny_qp_solves_updates_and_reports_infeasibility() {
        // min (x − 1)² subject to x ≤ 0.5 (all other variables free but penalised).
        let l = QpLayout {
            horizon: 1,
            ped_slots: 0,
            virtual_box_slacks: 0,
            wall_slacks: 0,
        };
        let n = l.n_vars();
        let build = |b: f64, extra: Option<f64>| {
            let mut rb = RowBuilder::default();
            rb.push(RowKind::WheelSpeed { step: 0 }, &[(0, 1.0)], b);
            rb.push(
                RowKind::WheelSpeed { step: 0 },
                &[(0, -1.0)],
                extra.unwrap_or(10.0),
            );
            let mut q = vec![0.0; n];
            q[0] = -2.0;
            rb.finish(
                l,
                SlackScales::new(1.0, 1.0, 1.0, 1.0),
                0.2,
                diag_p(n, 2.0),
                q,
            )
        };
        let mut s = QpSolver::new(100);
        let qp = build(0.5, None);
        let sol = s.solve(&qp).unwrap();
        assert_eq!(sol.status, SolverStatus::Solved);
        assert!(sol.rebuilt);
        assert!((sol.y[0] - 0.5).abs() < 1e-6);
        assert!(check_solution(&qp, &sol.y, 1e-7).is_empty());
        let qp = build(0.25, None);
        let sol = s.solve(&qp).unwrap();
        assert!(!sol.rebuilt);
        assert!((sol.y[0] - 0.25).abs() < 1e-6);
        // Infeasible: x ≤ −1 and −x ≤ −1.
        let sol = s.solve(&build(-1.0, Some(-1.0))).unwrap();
        assert_eq!(sol.status, SolverStatus::PrimalInfeasible);
        assert_eq!(s.builds, 1);
    }
}
