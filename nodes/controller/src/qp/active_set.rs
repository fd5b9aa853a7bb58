//! A dual active-set QP solver for `min ½ yᵀPy + qᵀy  s.t.  A y ≤ b` with P ⪰ 0, warm-started
//! from a guess of the active rows.
//!
//! **Method.** The linear-cost slacks are folded into box bounds on their rows' multipliers
//! ([`super::soft_rows`]), which leaves a positive definite H. With `H = L Lᵀ` (banded,
//! [`super::banded_cholesky`]) and `v = Lᵀx + L⁻¹f`, the problem is the least-distance problem
//! `min ½‖v‖²  s.t.  M v ≤ d` with rows `m_r = L⁻¹ g_r`, `d_r = h_r + g_r·H⁻¹f`, whose dual is
//! the box-constrained `min ½‖Mᵀλ‖² + dᵀλ, 0 ≤ λ ≤ λ̄` (λ̄ = ∞ for hard rows). This is the
//! dual active-set method of Goldfarb and Idnani in the form of DAQP (Arnström, Bemporad,
//! Axehill 2022: the Gram matrix of the working set W factored as LDLᵀ and updated by one row
//! per iteration, [`super::gram_ldl`]), extended by the upper bounds: a soft row whose
//! multiplier reaches λ̄ leaves W *saturated* (its row violated by exactly its slack σ,
//! `λ = λ̄` fixed), and returns to W when its row is met again.
//!
//! Every iterate is dual feasible (λ in its box); the primal is `v = −Mᵀλ` and the first
//! iterate meeting every row within `primal_tolerance` is optimal. A violated row that is
//! linearly dependent on W is handled by a step along the null space of W's rows (the
//! multipliers move, the primal does not); when no multiplier limits that step the QP is
//! infeasible (Goldfarb–Idnani's certificate).
//!
//! **Why this method** (measured on the controller's own instances, see the crate's bench):
//! an iteration changes W by one row and costs a few microseconds, while an interior-point
//! method needs its ~20 iterations and a new KKT factorisation whenever rows appear or
//! vanish. Without pedestrians consecutive ticks share their active rows and a warm-started
//! solve takes one or two iterations; in a crowd the optimum's rows change by about half
//! from tick to tick (20 pedestrians: of the ~37 final rows, ~14 were in the kept guess),
//! and a solve takes ~90 iterations, still 4 times faster than Clarabel at p50. The rows are
//! never formed densely: the feasibility scan uses the sparse `g_r·x`, and `m_r` is computed
//! only for rows that enter W.

use super::banded_cholesky::BandedCholesky;
use super::gram_ldl::{axpy_sub, dot, Append, GramLdl};
use super::soft_rows::{PresolveError, ReducedQp};
use clarabel::algebra::CscMatrix;

/// Steps on the final working set after the scan finds every row met (iterative refinement of
/// the last step's rounding); each is followed by a fresh scan.
const REFINEMENT_STEPS: usize = 2;

/// A multiplier beyond this (far above the largest exact penalty the controller allows,
/// 1e15) means a near-dependent working set has sent the null-space step astray; the solve
/// gives up and the caller falls back.
const MULTIPLIER_LIMIT: f64 = 1e18;

/// Tolerances and limits of [`ActiveSetSolver`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ActiveSetSettings {
    /// Iterations (one working-set change each) before giving up.
    pub max_iterations: u32,
    /// A row counts as met when `g·x ≤ h + primal_tolerance` (the rows' own units: metres
    /// for the MPC's position, wheel and acceleration rows).
    pub primal_tolerance: f64,
    /// A row is taken as dependent on W when its new Gram pivot is below this fraction of
    /// `‖m‖²` (its squared sine to W's span).
    pub dependence_tolerance: f64,
    /// Smallest pivot of H's Cholesky factor relative to its diagonal entry.
    pub pivot_tolerance: f64,
}

impl Default for ActiveSetSettings {
    fn default() -> Self {
        Self {
            max_iterations: 500,
            primal_tolerance: 1e-9,
            dependence_tolerance: 1e-10,
            pivot_tolerance: 1e-12,
        }
    }
}

/// How a solve ended. Maps onto Clarabel's [`clarabel::solver::SolverStatus`] (and through
/// it onto [`crate::MpcOutcome`]) with [`ActiveSetStatus::solver_status`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum ActiveSetStatus {
    /// Optimal: every row met within the tolerance, every multiplier in its box.
    Solved,
    /// A hard row is violated at every point meeting the working set (no multiplier bounds
    /// the dual ray).
    Infeasible,
    /// `max_iterations` working-set changes without reaching the optimum.
    IterationLimit,
    /// A non-finite number, or a factorisation breaking down.
    NumericalFailure,
    /// The QP is not of the form handled here: a semidefinite direction that is not a single
    /// row's linear-cost slack, or a Hessian that is not positive definite on the rest.
    Unsupported,
}

impl ActiveSetStatus {
    /// The equivalent Clarabel status (what the controller maps to its outcome).
    pub fn solver_status(self) -> clarabel::solver::SolverStatus {
        use clarabel::solver::SolverStatus as S;
        match self {
            ActiveSetStatus::Solved => S::Solved,
            ActiveSetStatus::Infeasible => S::PrimalInfeasible,
            ActiveSetStatus::IterationLimit => S::MaxIterations,
            ActiveSetStatus::NumericalFailure | ActiveSetStatus::Unsupported => S::NumericalError,
        }
    }
}

/// The QP in Clarabel's form (`A y + s = b, s ≥ 0`, P by its upper triangle), as borrowed by
/// the solver.
#[derive(Debug, Clone, Copy)]
pub struct QpForm<'a> {
    pub p: &'a CscMatrix<f64>,
    pub q: &'a [f64],
    pub a: &'a CscMatrix<f64>,
    pub b: &'a [f64],
}

impl<'a> From<&'a super::QpData> for QpForm<'a> {
    fn from(qp: &'a super::QpData) -> Self {
        Self {
            p: &qp.p,
            q: &qp.q,
            a: &qp.a,
            b: &qp.b,
        }
    }
}

/// A starting guess, in the rows of the QP being solved: the rows expected at equality and
/// the soft rows expected violated (multiplier at its bound).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct WarmStart {
    pub active: Vec<usize>,
    pub saturated: Vec<usize>,
}

/// The result of [`ActiveSetSolver::solve`]; `y` and `z` are meaningful when `Solved`.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ActiveSetSolution {
    pub status: Option<ActiveSetStatus>,
    /// Primal solution in the QP's variables.
    pub y: Vec<f64>,
    /// Multipliers of every row, Clarabel's convention: `P y + q + Aᵀz = 0`, `z ≥ 0`.
    pub z: Vec<f64>,
    pub iterations: u32,
    /// The final working set and saturated soft rows (original row numbers): the next tick's
    /// warm start.
    pub start: WarmStart,
    /// What the iterations did (the bench's profile of the warm start).
    pub stats: ActiveSetStats,
}

/// Counts of one solve: how good its warm start was and where its iterations went.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct ActiveSetStats {
    /// Rows and columns after folding the slacks.
    pub rows: u32,
    pub columns: u32,
    /// Rows of the guess found in this QP, as active and as saturated.
    pub guessed_active: u32,
    pub guessed_saturated: u32,
    /// Rows of the guess still in W or saturated when the iterations begin.
    pub kept: u32,
    /// Violated rows that entered W, and saturated rows that re-entered it (met again).
    pub entered: u32,
    pub unsaturated: u32,
    /// Rows that left W at λ = 0, and at λ̄ (saturated).
    pub left: u32,
    pub saturated: u32,
    /// Null-space steps of rows dependent on W.
    pub dependent: u32,
    /// The final working set and saturated rows.
    pub final_working: u32,
    pub final_saturated: u32,
    /// Rows of the final working set or saturated that the guess had, kept by the warm start
    /// or dropped by it.
    pub final_kept: u32,
    pub final_dropped: u32,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum RowState {
    Inactive,
    Working,
    Saturated,
}

/// A row entering W: from its lower bound (violated, λ grows) or from saturation (met
/// again, λ shrinks from λ̄).
#[derive(Debug, Clone, Copy, PartialEq)]
enum Entering {
    Violated,
    Unsaturated,
}

/// The dual active-set solver with its workspace (reused from solve to solve).
#[derive(Debug, Clone, Default)]
pub struct ActiveSetSolver {
    pub settings: ActiveSetSettings,
    red: ReducedQp,
    chol: BandedCholesky,
    gram: GramLdl,
    /// `m_r` of the rows computed so far (row-major, n each) and their first non-zero.
    m_rows: Vec<f64>,
    m_start: Vec<usize>,
    m_ready: Vec<bool>,
    state: Vec<RowState>,
    /// W in factor order and its multipliers.
    work: Vec<usize>,
    lam: Vec<f64>,
    /// `L⁻¹ f`.
    v_f: Vec<f64>,
    /// The current point: `v = −Σ λ_r m_r` (W and saturated rows) and `x = L⁻ᵀ(v − L⁻¹f)`.
    v: Vec<f64>,
    x: Vec<f64>,
    cross: Vec<f64>,
    step: Vec<f64>,
    /// Set by a null-space step: v is recomputed from λ before the next step.
    resync_after_dependent: bool,
    stats: ActiveSetStats,
    /// What the warm start did with each row (the final sets are compared with it).
    start_state: Vec<StartState>,
}

#[derive(Debug, Clone, Copy, PartialEq, Default)]
enum StartState {
    #[default]
    NotGuessed,
    Kept,
    Dropped,
}

impl ActiveSetSolver {
    pub fn new(settings: ActiveSetSettings) -> Self {
        Self {
            settings,
            ..Default::default()
        }
    }

    /// Solves `qp` from the guess `warm` (rows out of range are ignored).
    pub fn solve(&mut self, qp: QpForm<'_>, warm: &WarmStart) -> ActiveSetSolution {
        let mut out = ActiveSetSolution::default();
        let status = match self.prepare(qp) {
            Ok(()) => {
                self.start_from(warm);
                self.iterate(&mut out.iterations)
            }
            Err(status) => status,
        };
        self.count_final_rows();
        out.stats = self.stats;
        let status = if status == ActiveSetStatus::Solved && !self.x.iter().all(|v| v.is_finite()) {
            ActiveSetStatus::NumericalFailure
        } else {
            status
        };
        out.status = Some(status);
        if status == ActiveSetStatus::Solved {
            self.write_solution(qp, &mut out);
        }
        out
    }

    /// The final sets' sizes and how many of their rows the guess had.
    fn count_final_rows(&mut self) {
        let t = &mut self.stats;
        t.final_working = self.work.len() as u32;
        for (st, start) in self.state.iter().zip(&self.start_state) {
            t.final_saturated += u32::from(*st == RowState::Saturated);
            if *st != RowState::Inactive {
                t.final_kept += u32::from(*start == StartState::Kept);
                t.final_dropped += u32::from(*start == StartState::Dropped);
            }
        }
    }

    /// Presolve, factor H, and the unconstrained optimum as the starting point.
    fn prepare(&mut self, qp: QpForm<'_>) -> Result<(), ActiveSetStatus> {
        self.red
            .build(qp.p, qp.q, qp.a, qp.b)
            .map_err(|PresolveError::SemidefiniteColumn { .. }| ActiveSetStatus::Unsupported)?;
        let (n, m) = (self.red.n(), self.red.m());
        self.chol
            .factor(
                n,
                self.red.hessian.iter().copied(),
                self.settings.pivot_tolerance,
            )
            .map_err(|_| ActiveSetStatus::Unsupported)?;
        self.v_f.clone_from(&self.red.f);
        self.chol.solve_lower(&mut self.v_f);
        self.m_rows.resize(m * n, 0.0);
        self.m_start.resize(m, 0);
        self.m_ready.clear();
        self.m_ready.resize(m, false);
        self.state.clear();
        self.state.resize(m, RowState::Inactive);
        self.work.clear();
        self.lam.clear();
        self.gram.reset(n.max(1));
        self.resync_after_dependent = false;
        self.stats = ActiveSetStats {
            rows: m as u32,
            columns: n as u32,
            ..Default::default()
        };
        self.v.clear();
        self.v.resize(n, 0.0);
        self.x.clear();
        self.x.resize(n, 0.0);
        self.update_x();
        self.cross.resize(n.max(1), 0.0);

        self.step.resize(n.max(1), 0.0);
        Ok(())
    }

    /// `m_r = L⁻¹ g_r`, once per solve.
    fn ensure_row(&mut self, r: usize) {
        if self.m_ready[r] {
            return;
        }
        let n = self.red.n();
        let row = &mut self.m_rows[r * n..(r + 1) * n];
        row.fill(0.0);
        let (lo, hi) = (self.red.row_ptr[r], self.red.row_ptr[r + 1]);
        for k in lo..hi {
            row[self.red.cols[k]] += self.red.vals[k];
        }
        self.m_start[r] = self.chol.solve_lower(row);
        self.m_ready[r] = true;
    }

    fn m_row(&self, r: usize) -> &[f64] {
        let n = self.red.n();
        &self.m_rows[r * n..(r + 1) * n]
    }

    fn dot_rows(&self, r: usize, s: usize) -> f64 {
        let from = self.m_start[r].max(self.m_start[s]);
        let (a, b) = (self.m_row(r), self.m_row(s));
        dot(&a[from..], &b[from..])
    }

    /// `x = L⁻ᵀ (v − L⁻¹f)`.
    fn update_x(&mut self) {
        for ((x, v), vf) in self.x.iter_mut().zip(&self.v).zip(&self.v_f) {
            *x = v - vf;
        }
        self.chol.solve_upper(&mut self.x);
    }

    /// `v = −Σ λ_r m_r` over W and the saturated rows, from scratch, then x: restores the
    /// relation of v to λ (stationarity) after the null-space steps of dependent rows, which
    /// move λ without moving v and, with the rounding of their coefficients, would otherwise
    /// let the two drift apart.
    fn resync(&mut self) {
        let n = self.red.n();
        self.v.fill(0.0);
        for (p, &r) in self.work.iter().enumerate() {
            let l = self.lam[p];
            let st = self.m_start[r];
            axpy_sub(&mut self.v[st..], l, &self.m_rows[r * n + st..(r + 1) * n]);
        }
        for r in 0..self.red.m() {
            if self.state[r] == RowState::Saturated {
                let l = self.red.upper[r];
                let st = self.m_start[r];
                axpy_sub(&mut self.v[st..], l, &self.m_rows[r * n + st..(r + 1) * n]);
            }
        }
        self.update_x();
    }

    /// `v −= Σ_W delta_p m_p` (a change of W's multipliers), then x.
    fn move_along(&mut self, delta: &[f64]) {
        let n = self.red.n();
        for (p, &dl) in delta.iter().enumerate() {
            let r = self.work[p];
            let st = self.m_start[r];
            axpy_sub(&mut self.v[st..], dl, &self.m_rows[r * n + st..(r + 1) * n]);
        }
        self.update_x();
    }

    /// Appends row r to the factor (cross products with W first).
    fn try_append(&mut self, r: usize) -> Append {
        for p in 0..self.work.len() {
            self.cross[p] = self.dot_rows(self.work[p], r);
        }
        let self_dot = self.dot_rows(r, r);
        let k = self.work.len();
        self.gram.try_append(
            &self.cross[..k],
            self_dot,
            self.settings.dependence_tolerance,
        )
    }

    /// The guess: its saturated soft rows start saturated (λ = λ̄, their pull in v), its
    /// independent active rows form W with λ = 0, which is dual feasible whatever W is. Then
    /// the rows whose multiplier on W would be negative leave
    /// ([`Self::drop_negative_multipliers`]).
    ///
    /// Starting a saturated row at λ = 0 in W instead (as this solver first did) costs an
    /// iteration for each to climb back to λ̄ = s_c/k_c (1e12), and worse, while they sit in W
    /// as equalities the subproblem is a different one, whose multipliers drop most of the
    /// right rows: measured on the crowd bench, a QP restarted from its own solution needed
    /// as many iterations as from scratch whenever a row was saturated, and one otherwise.
    /// The 1e12-sized terms this puts in v are the ones the iteration reaches anyway; the
    /// steps are computed from the residuals ([`Self::subproblem_step`]), and v is rebuilt
    /// from λ before the final refinement ([`Self::resync`]).
    fn start_from(&mut self, warm: &WarmStart) {
        let found = |rows: &[usize]| {
            rows.iter()
                .filter(|&&o| self.red.row_of.get(o).is_some_and(|&r| r != usize::MAX))
                .count() as u32
        };
        self.stats.guessed_active = found(&warm.active);
        self.stats.guessed_saturated = found(&warm.saturated);
        let saturated = self.saturate_guess(&warm.saturated);
        for &orig in &warm.active {
            let Some(r) = self.guessed_row(orig) else {
                continue;
            };
            if self.work.len() == self.gram.capacity() {
                break;
            }
            self.ensure_row(r);
            if self.try_append(r) == Append::Added {
                self.work.push(r);
                self.lam.push(0.0);
                self.state[r] = RowState::Working;
            }
        }
        self.drop_negative_multipliers();
        self.stats.kept = self.work.len() as u32 + saturated;
        self.start_state.clear();
        self.start_state
            .resize(self.red.m(), StartState::NotGuessed);
        for &orig in warm.active.iter().chain(&warm.saturated) {
            if let Some(&r) = self.red.row_of.get(orig).filter(|&&r| r != usize::MAX) {
                self.start_state[r] = if self.state[r] == RowState::Inactive {
                    StartState::Dropped
                } else {
                    StartState::Kept
                };
            }
        }
    }

    /// Row of this QP for the guessed original row `orig`, when it exists and is not yet
    /// placed.
    fn guessed_row(&self, orig: usize) -> Option<usize> {
        let r = self.red.row_of.get(orig).copied()?;
        (r != usize::MAX && self.state[r] == RowState::Inactive).then_some(r)
    }

    /// The guessed saturated rows (soft rows only: a hard row cannot saturate) at λ̄, with
    /// v and x moved accordingly. Returns how many.
    fn saturate_guess(&mut self, rows: &[usize]) -> u32 {
        let n = self.red.n();
        let mut count = 0;
        for &orig in rows {
            let Some(r) = self.guessed_row(orig) else {
                continue;
            };
            let upper = self.red.upper[r];
            if !upper.is_finite() {
                continue;
            }
            self.ensure_row(r);
            let st = self.m_start[r];
            axpy_sub(
                &mut self.v[st..],
                upper,
                &self.m_rows[r * n + st..(r + 1) * n],
            );
            self.state[r] = RowState::Saturated;
            count += 1;
        }
        if count > 0 {
            self.update_x();
        }
        count
    }

    /// Drops from W, one at a time, the row whose multiplier on W would be the most negative,
    /// until none is: at λ = 0 dropping costs no step, where the iteration would drop them one
    /// per step. One at a time because a row's multiplier depends on the others in W: dropping
    /// every negative one at once (as this solver first did) also dropped rows that the
    /// optimum keeps (measured on the crowd bench, 20 pedestrians: 113 iterations a first QP
    /// against 104, 100 an emergency QP against 82).
    fn drop_negative_multipliers(&mut self) {
        while self.subproblem_step() {
            let k = self.work.len();
            let most_negative = (0..k)
                .filter(|&p| self.step[p] < 0.0)
                .min_by(|&a, &b| self.step[a].total_cmp(&self.step[b]));
            let Some(p) = most_negative else {
                break;
            };
            let r = self.work[p];
            self.gram.remove(p);
            self.work.remove(p);
            self.lam.remove(p);
            self.state[r] = RowState::Inactive;
        }
    }

    /// Violations `g_p·x − h_p` of W's rows into `step`, then `step ← G⁻¹ step`: the change of
    /// W's multipliers that puts every row of W on its boundary (`v − M_Wᵀ Δ` meets them all).
    /// Computed from the residuals at the current point, never from the 1e12-sized terms of
    /// `v` itself, so that its accuracy does not depend on the size of the multipliers.
    fn subproblem_step(&mut self) -> bool {
        let k = self.work.len();
        for p in 0..k {
            let r = self.work[p];
            self.step[p] = self.red.row_dot(r, &self.x) - self.red.rhs[r];
        }
        self.gram.solve(&mut self.step[..k]);
        self.step[..k].iter().all(|v| v.is_finite())
    }

    fn iterate(&mut self, iterations: &mut u32) -> ActiveSetStatus {
        loop {
            if *iterations >= self.settings.max_iterations {
                return ActiveSetStatus::IterationLimit;
            }
            *iterations += 1;
            if std::mem::take(&mut self.resync_after_dependent) {
                self.resync();
            }
            if !self.subproblem_step() {
                return ActiveSetStatus::NumericalFailure;
            }
            if !self.step_in_box() {
                self.step_to_first_bound();
                continue;
            }
            self.take_step();
            let mut entering = self.most_violated();
            if entering.is_none() {
                self.resync();
                self.refine();
                entering = self.most_violated();
            }
            let Some((e, how)) = entering else {
                return ActiveSetStatus::Solved;
            };
            if let Err(status) = self.enter(e, how) {
                return status;
            }
        }
    }

    /// Whether λ + Δ stays in every box.
    fn step_in_box(&self) -> bool {
        (0..self.work.len()).all(|p| {
            let l = self.lam[p] + self.step[p];
            l >= 0.0 && l <= self.red.upper[self.work[p]]
        })
    }

    /// λ ← λ + Δ (the whole step), v and x with it.
    fn take_step(&mut self) {
        let k = self.work.len();
        for p in 0..k {
            self.lam[p] += self.step[p];
        }
        let delta = std::mem::take(&mut self.step);
        self.move_along(&delta[..k]);
        self.step = delta;
    }

    /// Iterative refinement at the optimum: the rows of W are equalities, but a step with
    /// multipliers up to 1e12 (the exact penalties) leaves rounding of its size in v. More
    /// steps on W from the residuals put the rows back on their boundary; a step that would
    /// leave a box is not taken.
    fn refine(&mut self) {
        for _ in 0..REFINEMENT_STEPS {
            if !self.subproblem_step() || !self.step_in_box() {
                return;
            }
            self.take_step();
        }
    }

    /// λ ← λ + α Δ up to the first bound met, and that row leaves W.
    fn step_to_first_bound(&mut self) {
        let k = self.work.len();
        let mut alpha = 1.0;
        let mut block = None;
        for p in 0..k {
            let (l, dl) = (self.lam[p], self.step[p]);
            let upper = self.red.upper[self.work[p]];
            let (a, to_upper) = if l + dl < 0.0 {
                (l / -dl, false)
            } else if l + dl > upper {
                ((upper - l) / dl, true)
            } else {
                continue;
            };
            if block.is_none() || a < alpha {
                alpha = a.clamp(0.0, 1.0);
                block = Some((p, to_upper));
            }
        }
        for p in 0..k {
            self.step[p] *= alpha;
            self.lam[p] += self.step[p];
        }
        let delta = std::mem::take(&mut self.step);
        self.move_along(&delta[..k]);
        self.step = delta;
        if let Some((p, to_upper)) = block {
            self.lam[p] = if to_upper {
                self.red.upper[self.work[p]]
            } else {
                0.0
            };
            self.leave(p, to_upper);
        }
    }

    /// Row W[p] leaves W, its multiplier at a bound: 0 (inactive) or λ̄ (saturated; v keeps
    /// its λ̄ m_r).
    fn leave(&mut self, p: usize, to_upper: bool) {
        let r = self.work[p];
        self.gram.remove(p);
        self.work.remove(p);
        self.lam.remove(p);
        self.state[r] = if to_upper {
            self.stats.saturated += 1;
            RowState::Saturated
        } else {
            self.stats.left += 1;
            RowState::Inactive
        };
    }

    /// The row violated most (or the saturated row met by the widest margin).
    fn most_violated(&self) -> Option<(usize, Entering)> {
        let tol = self.settings.primal_tolerance;
        let mut best: Option<(usize, Entering)> = None;
        let mut worst = tol;
        for r in 0..self.red.m() {
            let how = match self.state[r] {
                RowState::Working => continue,
                RowState::Inactive => Entering::Violated,
                RowState::Saturated => Entering::Unsaturated,
            };
            let excess = self.red.row_dot(r, &self.x) - self.red.rhs[r];
            let gap = if how == Entering::Violated {
                excess
            } else {
                -excess
            };
            if gap > worst {
                worst = gap;
                best = Some((r, how));
            }
        }
        best
    }

    /// Row e joins W; when it depends on W, the multipliers first move along the null space
    /// of W's rows (the primal stays) until a row leaves W or e itself reaches a bound.
    fn enter(&mut self, e: usize, how: Entering) -> Result<(), ActiveSetStatus> {
        self.ensure_row(e);
        match how {
            Entering::Violated => self.stats.entered += 1,
            Entering::Unsaturated => self.stats.unsaturated += 1,
        }
        let upper = self.red.upper[e];
        let (mut lam_e, sign) = match how {
            Entering::Violated => (0.0, 1.0),
            Entering::Unsaturated => (upper, -1.0),
        };
        self.state[e] = RowState::Inactive;
        loop {
            if self.try_append(e) == Append::Added {
                self.work.push(e);
                self.lam.push(lam_e);
                self.state[e] = RowState::Working;
                return Ok(());
            }
            let k = self.work.len();
            self.stats.dependent += 1;
            self.gram.dependence(&mut self.cross[..k]);
            // Δλ_W = −sign c, Δλ_e = sign.
            let mut alpha = if sign > 0.0 { upper - lam_e } else { lam_e };
            let mut block: Option<(usize, bool)> = None;
            for p in 0..k {
                let dl = -sign * self.cross[p];
                let (l, up) = (self.lam[p], self.red.upper[self.work[p]]);
                let (a, to_upper) = if dl < 0.0 {
                    (l / -dl, false)
                } else if dl > 0.0 && up.is_finite() {
                    ((up - l) / dl, true)
                } else {
                    continue;
                };
                if a < alpha {
                    alpha = a.max(0.0);
                    block = Some((p, to_upper));
                }
            }
            if !alpha.is_finite() {
                return Err(ActiveSetStatus::Infeasible);
            }
            for p in 0..k {
                self.lam[p] -= alpha * sign * self.cross[p];
            }
            lam_e += alpha * sign;
            if !(alpha * sign).is_finite() || lam_e.abs() > MULTIPLIER_LIMIT {
                return Err(ActiveSetStatus::NumericalFailure);
            }
            self.resync_after_dependent = true;
            match block {
                None => {
                    // e reached its own bound: saturated (violated) or inactive (met).
                    if sign > 0.0 {
                        self.state[e] = RowState::Saturated;
                    }
                    return Ok(());
                }
                Some((p, to_upper)) => {
                    self.lam[p] = if to_upper {
                        self.red.upper[self.work[p]]
                    } else {
                        0.0
                    };
                    self.leave(p, to_upper);
                }
            }
        }
    }

    /// y (folded slacks from their rows' violation) and z (the folded bounds' multipliers).
    fn write_solution(&self, qp: QpForm<'_>, out: &mut ActiveSetSolution) {
        let red = &self.red;
        out.y = vec![0.0; qp.a.n];
        for (i, &c) in red.columns.iter().enumerate() {
            out.y[c] = self.x[i];
        }
        let mut lam_row = vec![0.0; red.m()];
        for (p, &r) in self.work.iter().enumerate() {
            lam_row[r] = self.lam[p];
            out.start.active.push(red.original_row[r]);
        }
        for (r, lam) in lam_row.iter_mut().enumerate() {
            if self.state[r] == RowState::Saturated {
                *lam = red.upper[r];
                out.start.saturated.push(red.original_row[r]);
            }
        }
        out.z = vec![0.0; qp.a.m];
        for (r, &lam) in lam_row.iter().enumerate() {
            out.z[red.original_row[r]] = lam;
            if let Some(s) = red.slack[r] {
                let sigma = (red.row_dot(r, &self.x) - red.rhs[r]).max(0.0);
                out.y[s.column] = if self.state[r] == RowState::Saturated {
                    sigma / s.scale
                } else {
                    0.0
                };
                out.z[s.bound_row] = (s.cost - s.scale * lam).max(0.0);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::qp::QpSolver;
    use clarabel::solver::SolverStatus;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// CSC from dense rows (explicit zeros dropped).
    fn csc(rows: &[Vec<f64>], n: usize) -> CscMatrix<f64> {
        let m = rows.len();
        let (mut colptr, mut rowval, mut nzval) = (vec![0], Vec::new(), Vec::new());
        for c in 0..n {
            for (r, row) in rows.iter().enumerate() {
                if row[c] != 0.0 {
                    rowval.push(r);
                    nzval.push(row[c]);
                }
            }
            colptr.push(rowval.len());
        }
        CscMatrix::new(m, n, colptr, rowval, nzval)
    }

    fn upper(p: &[Vec<f64>]) -> CscMatrix<f64> {
        let n = p.len();
        let tri: Vec<Vec<f64>> = (0..n)
            .map(|r| (0..n).map(|c| if r <= c { p[r][c] } else { 0.0 }).collect())
            .collect();
        csc(&tri, n)
    }

    fn solve(p: &[Vec<f64>], q: &[f64], a: &[Vec<f64>], b: &[f64]) -> ActiveSetSolution {
        let (pm, am) = (upper(p), csc(a, q.len()));
        let mut s = ActiveSetSolver::new(ActiveSetSettings::default());
        s.solve(
            QpForm {
                p: &pm,
                q,
                a: &am,
                b,
            },
            &WarmStart::default(),
        )
    }

    #[test]
    fn projection_onto_two_rows() {
        // min (x−1)² + (y−2)²  s.t.  x + y ≤ 1, −x ≤ 0: the projection (0, 1), both rows
        // active (one of them with a zero multiplier).
        let p = vec![vec![2.0, 0.0], vec![0.0, 2.0]];
        let sol = solve(
            &p,
            &[-2.0, -4.0],
            &[vec![1.0, 1.0], vec![-1.0, 0.0]],
            &[1.0, 0.0],
        );
        assert_eq!(sol.status, Some(ActiveSetStatus::Solved));
        assert!(
            sol.y[0].abs() < 1e-12 && (sol.y[1] - 1.0).abs() < 1e-12,
            "{:?}",
            sol.y
        );
        // Stationarity: P y + q + Aᵀ z = 0.
        assert!((2.0 * sol.y[0] - 2.0 + sol.z[0] - sol.z[1]).abs() < 1e-12);
        assert!((2.0 * sol.y[1] - 4.0 + sol.z[0]).abs() < 1e-12);
    }

    #[test]
    fn a_soft_row_saturates_below_its_price() {
        // min (x−2)² + c t  s.t.  x − t ≤ 1, −t ≤ 0: the row's multiplier would be 2; with
        // c = 1 it saturates (x = 1.5, t = 0.5), with c = 5 it holds (x = 1, t = 0).
        for (c, x, t) in [(1.0, 1.5, 0.5), (5.0, 1.0, 0.0)] {
            let p = vec![vec![2.0, 0.0], vec![0.0, 0.0]];
            let sol = solve(
                &p,
                &[-4.0, c],
                &[vec![1.0, -1.0], vec![0.0, -1.0]],
                &[1.0, 0.0],
            );
            assert_eq!(sol.status, Some(ActiveSetStatus::Solved));
            assert!((sol.y[0] - x).abs() < 1e-12 && (sol.y[1] - t).abs() < 1e-12);
            assert!((sol.z[0] - c.min(2.0)).abs() < 1e-12, "{:?}", sol.z);
            assert_eq!(sol.start.saturated.is_empty(), c > 2.0);
        }
    }

    #[test]
    fn contradicting_rows_are_infeasible() {
        let p = vec![vec![2.0]];
        let sol = solve(&p, &[0.0], &[vec![1.0], vec![-1.0]], &[-1.0, -1.0]);
        assert_eq!(sol.status, Some(ActiveSetStatus::Infeasible));
    }

    #[test]
    fn dependent_rows_are_handled() {
        // The same row twice and a multiple of another: min ‖y − (3, 3)‖² s.t. x ≤ 1 (twice),
        // x + y ≤ 2, 2x + 2y ≤ 4 → (1, 1).
        let p = vec![vec![2.0, 0.0], vec![0.0, 2.0]];
        let a = vec![
            vec![1.0, 0.0],
            vec![1.0, 0.0],
            vec![1.0, 1.0],
            vec![2.0, 2.0],
        ];
        let sol = solve(&p, &[-6.0, -6.0], &a, &[1.0, 1.0, 2.0, 4.0]);
        assert_eq!(sol.status, Some(ActiveSetStatus::Solved));
        assert!((sol.y[0] - 1.0).abs() < 1e-12 && (sol.y[1] - 1.0).abs() < 1e-12);
    }

    #[test]
    fn a_free_linear_column_is_unsupported() {
        // t has no Hessian entry and two rows of its own: not a foldable slack.
        let p = vec![vec![2.0, 0.0], vec![0.0, 0.0]];
        let a = vec![vec![1.0, -1.0], vec![1.0, -1.0], vec![0.0, -1.0]];
        let sol = solve(&p, &[0.0, 1.0], &a, &[1.0, 2.0, 0.0]);
        assert_eq!(sol.status, Some(ActiveSetStatus::Unsupported));
    }

    /// A random banded QP like the MPC's: positions with a tridiagonal Hessian, soft rows with
    /// their own slacks, box rows; feasible at y = 0 for the hard rows.
    /// Dense P, q, A, b.
    type DenseQp = (Vec<Vec<f64>>, Vec<f64>, Vec<Vec<f64>>, Vec<f64>);

    fn random_qp(rng: &mut ChaCha8Rng) -> DenseQp {
        let nx = 12;
        let n_soft = 6;
        let n = nx + n_soft;
        let mut p = vec![vec![0.0; n]; n];
        for i in 0..nx {
            p[i][i] = 4.0 + rng.gen::<f64>();
            if i + 1 < nx {
                p[i][i + 1] = -1.0;
                p[i + 1][i] = -1.0;
            }
        }
        let mut q: Vec<f64> = (0..nx).map(|_| rng.gen_range(-20.0..20.0)).collect();
        let (mut a, mut b) = (Vec::new(), Vec::new());
        for _ in 0..20 {
            let mut row = vec![0.0; n];
            let i = rng.gen_range(0..nx - 1);
            row[i] = rng.gen_range(-1.0..1.0);
            row[i + 1] = rng.gen_range(-1.0..1.0);
            a.push(row);
            b.push(rng.gen_range(0.0..1.0));
        }
        for k in 0..n_soft {
            let mut row = vec![0.0; n];
            let i = rng.gen_range(0..nx);
            row[i] = 1.0;
            row[nx + k] = -1.0 / 10.0;
            a.push(row);
            b.push(rng.gen_range(-1.0..0.5));
            let mut bound = vec![0.0; n];
            bound[nx + k] = -1.0;
            a.push(bound);
            b.push(0.0);
            q.push(rng.gen_range(0.1..30.0) / 10.0);
        }
        (p, q, a, b)
    }

    #[test]
    fn random_banded_qps_match_clarabel_warm_or_cold() {
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let mut clarabel = QpSolver::precise(200);
        let mut s = ActiveSetSolver::new(ActiveSetSettings::default());
        let (mut saturated, mut warm_iters, mut cold_iters) = (0, 0, 0);
        for _ in 0..200 {
            let (p, q, a, b) = random_qp(&mut rng);
            let (pm, am) = (upper(&p), csc(&a, q.len()));
            let form = QpForm {
                p: &pm,
                q: &q,
                a: &am,
                b: &b,
            };
            let cold = s.solve(form, &WarmStart::default());
            assert_eq!(cold.status, Some(ActiveSetStatus::Solved));
            // Started from its own answer it stops at once, saturated rows included (they
            // start at their bound).
            let warm = s.solve(form, &cold.start);
            assert_eq!(warm.status, Some(ActiveSetStatus::Solved));
            assert_eq!(warm.iterations, 1, "{:?}", cold.start);
            (cold_iters, warm_iters) = (cold_iters + cold.iterations, warm_iters + warm.iterations);
            saturated += usize::from(!cold.start.saturated.is_empty());
            let qp = super::super::QpData {
                layout: super::super::QpLayout {
                    horizon: 1,
                    ped_slots: 0,
                    virtual_box_slacks: 0,
                    wall_slacks: 0,
                },
                scales: super::super::SlackScales::new(1.0, 1.0, 1.0, 1.0),
                tau: 1.0,
                p: pm.clone(),
                q: q.clone(),
                a: am.clone(),
                b: b.clone(),
                kinds: vec![super::super::RowKind::SlackBound; b.len()],
                pedestrian_ids: Vec::new(),
            };
            let c = clarabel.solve(&qp).unwrap();
            assert_eq!(c.status, SolverStatus::Solved);
            let (ja, jc) = (qp.objective(&cold.y), qp.objective(&c.y));
            for (i, (x, y)) in cold.y.iter().zip(&c.y).enumerate() {
                assert!((x - y).abs() < 1e-7, "y[{i}]: {x} vs {y}; J {ja} vs {jc}");
            }
            for (i, (x, y)) in cold.y.iter().zip(&warm.y).enumerate() {
                assert!((x - y).abs() < 1e-12, "y[{i}]: {x} vs {y}");
            }
        }
        println!(
            "cold {cold_iters} iterations, warm {warm_iters}; {saturated} with a saturated row"
        );
        assert!(
            saturated > 20,
            "only {saturated} QPs with a saturated soft row"
        );
    }
}
