//! What each row of the MPC's QP is about, stable from tick to tick, so that the active set of
//! one tick can start the next one even though rows appear, vanish and move.
//!
//! A row is identified by its [`RowKind`] with the pedestrian's id instead of its slot (slots
//! follow the distance order, which changes), a slack bound by the slack it bounds, and an
//! ordinal among consecutive rows of the same subject (the four wheel rows of a step, the two
//! signs of an acceleration row, the wall planes of a step).
//!
//! Consecutive ticks predict the same instants one index apart: the prediction of this tick
//! is the previous solution shifted by one step (eq. 5.59–5.61), so the row about step i now
//! is the row about step i + 1 a tick ago ([`WarmStartMode::Shifted`]; the last step, where the
//! shift repeats the last input, maps to the last step).

use super::active_set::WarmStart;
use super::{QpData, RowKind};
use std::collections::BTreeSet;

/// The variable a slack-bound row bounds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum ColumnSubject {
    PersonalSpace { id: u32 },
    SoftRow { index: usize },
    Acceleration { axis: usize },
    Other { column: usize },
}

/// What a row constrains.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum RowSubject {
    WheelSpeed { step: usize },
    VelocityVariation { step: usize, axis: usize },
    ChairAcceleration { step: usize, angular: bool },
    Pedestrian { id: u32, step: usize },
    Wall { step: usize },
    SlackBound { column: ColumnSubject, upper: bool },
}

/// A row's identity across ticks.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub struct RowKey {
    pub subject: RowSubject,
    /// Index among the consecutive rows of the same subject.
    pub ordinal: u16,
}

/// How the previous tick's active set is mapped onto this tick's rows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum WarmStartMode {
    /// No warm start: every solve starts from the unconstrained optimum.
    Cold,
    /// The row about the same step index.
    SameStep,
    /// The row about the same instant (step index + 1 a tick ago).
    #[default]
    Shifted,
}

/// The subject of every row of `qp`.
pub fn row_keys(qp: &QpData, out: &mut Vec<RowKey>) {
    out.clear();
    let l = &qp.layout;
    let id_of = |slot: usize| qp.pedestrian_ids.get(slot).copied().unwrap_or(slot as u32);
    // The column of each single-entry row (slack bounds), found by one pass over A.
    let mut single = vec![None; qp.a.m];
    for c in 0..qp.a.n {
        for k in qp.a.colptr[c]..qp.a.colptr[c + 1] {
            single[qp.a.rowval[k]] = Some((c, qp.a.nzval[k] > 0.0));
        }
    }
    let column_subject = |c: usize| {
        if c >= l.slack_p(0) && c < l.slack_p(0) + l.ped_slots {
            ColumnSubject::PersonalSpace {
                id: id_of(c - l.slack_p(0)),
            }
        } else if c >= l.slack_c(0) && c < l.slack_c(0) + l.soft_row_slacks() {
            ColumnSubject::SoftRow {
                index: c - l.slack_c(0),
            }
        } else if c >= l.slack_a(0) && c < l.n_vars() {
            ColumnSubject::Acceleration {
                axis: c - l.slack_a(0),
            }
        } else {
            ColumnSubject::Other { column: c }
        }
    };
    for (r, kind) in qp.kinds.iter().enumerate() {
        let subject = match *kind {
            RowKind::WheelSpeed { step } => RowSubject::WheelSpeed { step },
            RowKind::VelocityVariation { step, axis } => {
                RowSubject::VelocityVariation { step, axis }
            }
            RowKind::ChairAcceleration { step, angular } => {
                RowSubject::ChairAcceleration { step, angular }
            }
            RowKind::Pedestrian { slot, step } => RowSubject::Pedestrian {
                id: id_of(slot),
                step,
            },
            RowKind::Wall { step } => RowSubject::Wall { step },
            RowKind::SlackBound => {
                let (c, upper) = single[r].unwrap_or((usize::MAX, false));
                RowSubject::SlackBound {
                    column: column_subject(c),
                    upper,
                }
            }
        };
        let ordinal = match out.last() {
            Some(prev) if prev.subject == subject => prev.ordinal.saturating_add(1),
            _ => 0,
        };
        out.push(RowKey { subject, ordinal });
    }
}

/// The key a tick ago of the row `key` now (the same instant), horizon N.
fn one_tick_ago(key: RowKey, horizon: usize) -> RowKey {
    // Wheel and acceleration rows are about inputs 0..N−1, position rows about steps 1..N.
    let later = |step: usize, last: usize| (step + 1).min(last);
    let subject = match key.subject {
        RowSubject::WheelSpeed { step } => RowSubject::WheelSpeed {
            step: later(step, horizon - 1),
        },
        RowSubject::VelocityVariation { step, axis } => RowSubject::VelocityVariation {
            step: later(step, horizon - 1),
            axis,
        },
        RowSubject::ChairAcceleration { step, angular } => RowSubject::ChairAcceleration {
            step: later(step, horizon - 1),
            angular,
        },
        RowSubject::Pedestrian { id, step } => RowSubject::Pedestrian {
            id,
            step: later(step, horizon),
        },
        RowSubject::Wall { step } => RowSubject::Wall {
            step: later(step, horizon),
        },
        s @ RowSubject::SlackBound { .. } => s,
    };
    RowKey { subject, ..key }
}

/// The previous tick's final working set and saturated rows, by key.
#[derive(Debug, Clone, Default)]
pub struct WarmStartMemory {
    pub mode: WarmStartMode,
    active: BTreeSet<RowKey>,
    saturated: BTreeSet<RowKey>,
}

impl WarmStartMemory {
    pub fn new(mode: WarmStartMode) -> Self {
        Self {
            mode,
            ..Default::default()
        }
    }

    /// Forgets the last active set (the next solve starts cold).
    pub fn clear(&mut self) {
        self.active.clear();
        self.saturated.clear();
    }

    /// The rows of this tick (with `keys`) that were active or saturated a tick ago.
    pub fn guess(&self, keys: &[RowKey], horizon: usize, out: &mut WarmStart) {
        self.guess_as(self.mode, keys, horizon, out);
    }

    /// [`Self::guess`] with the remembered rows mapped by `mode` (`SameStep` for another QP
    /// of the same tick).
    pub fn guess_as(
        &self,
        mode: WarmStartMode,
        keys: &[RowKey],
        horizon: usize,
        out: &mut WarmStart,
    ) {
        out.active.clear();
        out.saturated.clear();
        if mode == WarmStartMode::Cold {
            return;
        }
        for (r, &key) in keys.iter().enumerate() {
            let before = match mode {
                WarmStartMode::Shifted => one_tick_ago(key, horizon),
                _ => key,
            };
            if self.active.contains(&before) {
                out.active.push(r);
            } else if self.saturated.contains(&before) {
                out.saturated.push(r);
            }
        }
    }

    /// Keeps a solve's final sets (rows of the QP with `keys`).
    pub fn remember(&mut self, keys: &[RowKey], start: &WarmStart) {
        self.clear();
        self.active
            .extend(start.active.iter().filter_map(|&r| keys.get(r).copied()));
        self.saturated
            .extend(start.saturated.iter().filter_map(|&r| keys.get(r).copied()));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_row_maps_to_the_same_instant_a_tick_ago() {
        let key = |subject| RowKey {
            subject,
            ordinal: 1,
        };
        let ped = |step| key(RowSubject::Pedestrian { id: 7, step });
        assert_eq!(one_tick_ago(ped(3), 20), ped(4));
        assert_eq!(one_tick_ago(ped(20), 20), ped(20));
        let wheel = |step| key(RowSubject::WheelSpeed { step });
        assert_eq!(one_tick_ago(wheel(0), 20), wheel(1));
        assert_eq!(one_tick_ago(wheel(19), 20), wheel(19));
        let bound = key(RowSubject::SlackBound {
            column: ColumnSubject::PersonalSpace { id: 7 },
            upper: true,
        });
        assert_eq!(one_tick_ago(bound, 20), bound);
    }

    #[test]
    fn memory_guesses_by_key_not_by_row_number() {
        let k = |id, step| RowKey {
            subject: RowSubject::Pedestrian { id, step },
            ordinal: 0,
        };
        let mut m = WarmStartMemory::new(WarmStartMode::Shifted);
        // A tick ago: rows [ped 1 step 5, ped 2 step 5]; ped 2's row active.
        m.remember(
            &[k(1, 5), k(2, 5)],
            &WarmStart {
                active: vec![1],
                saturated: vec![],
            },
        );
        // Now ped 2 comes first (a new slot order) and the instant is step 4.
        let mut w = WarmStart::default();
        m.guess(&[k(2, 4), k(1, 4), k(2, 5)], 20, &mut w);
        assert_eq!(w.active, vec![0]);
        m.mode = WarmStartMode::Cold;
        m.guess(&[k(2, 4)], 20, &mut w);
        assert!(w.active.is_empty());
    }
}
