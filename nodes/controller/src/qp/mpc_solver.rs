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

/// The chosen solver, its warm start and the Clarabel fallback.
#[derive(Debug)]
pub struct MpcQpSolver {
    kind: QpSolverKind,
    clarabel: QpSolver,
    active_set: ActiveSetSolver,
    memory: WarmStartMemory,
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
            memory: WarmStartMemory::new(WarmStartMode::default()),
            solution_tolerance,
            keys: Vec::new(),
            warm: WarmStart::default(),
            fallbacks: 0,
        }
    }

    pub fn kind(&self) -> QpSolverKind {
        self.kind
    }

    /// How the active-set solver is started from the previous tick (bench comparisons).
    pub fn set_warm_start_mode(&mut self, mode: WarmStartMode) {
        self.memory = WarmStartMemory::new(mode);
    }

    /// Solves `qp` with the chosen solver; see [`QpSolution::solver`] and
    /// [`QpSolution::fallback`] for which one answered.
    pub fn solve(&mut self, qp: &QpData) -> Result<QpSolution, String> {
        if self.kind == QpSolverKind::Clarabel {
            return self.clarabel.solve(qp);
        }
        row_keys(qp, &mut self.keys);
        self.memory
            .guess(&self.keys, qp.layout.horizon, &mut self.warm);
        let sol = self.active_set.solve(qp.into(), &self.warm);
        let status = match sol.status {
            Some(ActiveSetStatus::Solved)
                if check_solution(qp, &sol.y, self.solution_tolerance).is_empty() =>
            {
                self.memory.remember(&self.keys, &sol.start);
                return Ok(QpSolution {
                    status: ActiveSetStatus::Solved.solver_status(),
                    y: sol.y,
                    iterations: sol.iterations,
                    rebuilt: false,
                    solver: QpSolverKind::ActiveSet,
                    fallback: None,
                });
            }
            // A solution the row check refuses counts as a numerical failure.
            Some(ActiveSetStatus::Solved) | None => ActiveSetStatus::NumericalFailure,
            Some(s) => s,
        };
        self.memory.clear();
        self.fallbacks += 1;
        let mut out = self.clarabel.solve(qp)?;
        out.fallback = Some(status);
        Ok(out)
    }
}
