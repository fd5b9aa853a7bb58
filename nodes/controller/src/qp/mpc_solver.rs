//! The QP solver the controller calls: the one chosen by
//! [`crate::ControllerParams::qp_solver`], and Clarabel in the same tick whenever the active-set
//! solver does not return a checked solution, so that no tick loses a solve it would have had
//! with Clarabel alone.

use super::active_set::{ActiveSetSettings, ActiveSetSolver, ActiveSetStatus, WarmStart};
use super::warm_start::{row_keys, RowKey, WarmStartMemory, WarmStartMode};
use super::{check_solution, QpData, QpSolution, QpSolver};
use serde::{Deserialize, Serialize};

/// Which solver solves the MPC's QP.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum QpSolverKind {
    /// The warm-started dual active-set solver ([`super::active_set`]), Clarabel as fallback.
    #[default]
    ActiveSet,
    /// Clarabel's interior-point method alone (the reference).
    Clarabel,
}

/// Which of a tick's QPs is being solved: the QP within the chair's limits, solved every
/// tick; the same re-linearised at headings nearer its solution; or the emergency QP solved
/// after them when they need slack.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum QpRole {
    #[default]
    First,
    Relinearized,
    Emergency,
}

/// The chosen solver, its warm starts and the Clarabel fallback.
///
/// The first QP of a tick starts from the previous tick's first QP (shifted by a step), the
/// re-linearised and the emergency QP from this tick's last (the same instants, and the same
/// rows but for the braking ones); a re-linearised QP that solves is what the next tick
/// starts from. When one memory served both, a tick with an emergency solve started the
/// next tick's first QP from the emergency QP's rows, and the emergency QP from the first
/// QP's rows shifted by a step the chair had not moved; starting it from the previous tick's
/// emergency QP instead needed more iterations than this (measured on the crowd bench, 20
/// pedestrians: 141 a solve against 96).
#[derive(Debug)]
pub struct MpcQpSolver {
    kind: QpSolverKind,
    clarabel: QpSolver,
    active_set: ActiveSetSolver,
    /// The last first QP's final rows: shifted for the next tick's first QP, as they are for
    /// this tick's emergency QP.
    first: WarmStartMemory,
    solution_tolerance: f64,
    keys: Vec<RowKey>,
    warm: WarmStart,
    /// Ticks the active-set solver handed to Clarabel so far.
    pub fallbacks: usize,
}

impl MpcQpSolver {
    /// `max_iterations` is Clarabel's; a solution violating a row by more than
    /// `solution_tolerance` is not accepted from the active-set solver.
    pub fn new(kind: QpSolverKind, max_iterations: u32, solution_tolerance: f64) -> Self {
        Self {
            kind,
            clarabel: QpSolver::new(max_iterations),
            active_set: ActiveSetSolver::new(ActiveSetSettings::default()),
            first: WarmStartMemory::new(WarmStartMode::default()),
            solution_tolerance,
            keys: Vec::new(),
            warm: WarmStart::default(),
            fallbacks: 0,
        }
    }

    pub fn kind(&self) -> QpSolverKind {
        self.kind
    }

    /// How the first QP starts from the previous tick (bench comparisons); the emergency QP
    /// starts from this tick's first QP unless the mode is `Cold`.
    pub fn set_warm_start_mode(&mut self, mode: WarmStartMode) {
        self.first = WarmStartMemory::new(mode);
    }

    /// Solves `qp` with the chosen solver; see [`QpSolution::solver`] and
    /// [`QpSolution::fallback`] for which one answered.
    pub fn solve(&mut self, qp: &QpData) -> Result<QpSolution, String> {
        self.solve_as(qp, QpRole::First)
    }

    /// Solves `qp` in its role in the tick (which warm start it gets).
    pub fn solve_as(&mut self, qp: &QpData, role: QpRole) -> Result<QpSolution, String> {
        if self.kind == QpSolverKind::Clarabel {
            return self.clarabel.solve(qp);
        }
        row_keys(qp, &mut self.keys);
        let mode = match (role, self.first.mode) {
            (QpRole::Emergency | QpRole::Relinearized, m) if m != WarmStartMode::Cold => {
                WarmStartMode::SameStep
            }
            (_, m) => m,
        };
        self.first
            .guess_as(mode, &self.keys, qp.layout.horizon, &mut self.warm);
        let sol = self.active_set.solve(qp.into(), &self.warm);
        let status = match sol.status {
            Some(ActiveSetStatus::Solved)
                if check_solution(qp, &sol.y, self.solution_tolerance).is_empty() =>
            {
                if role != QpRole::Emergency {
                    self.first.remember(&self.keys, &sol.start);
                }
                return Ok(QpSolution {
                    status: ActiveSetStatus::Solved.solver_status(),
                    y: sol.y,
                    iterations: sol.iterations,
                    rebuilt: false,
                    solver: QpSolverKind::ActiveSet,
                    fallback: None,
                    active_set: Some(sol.stats),
                });
            }
            // A solution the row check refuses counts as a numerical failure.
            Some(ActiveSetStatus::Solved) | None => ActiveSetStatus::NumericalFailure,
            Some(s) => s,
        };
        if role == QpRole::First {
            self.first.clear();
        }
        self.fallbacks += 1;
        let mut out = self.clarabel.solve(qp)?;
        out.fallback = Some(status);
        out.active_set = Some(sol.stats);
        Ok(out)
    }
}
