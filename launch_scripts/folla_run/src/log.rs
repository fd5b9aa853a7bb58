//! What a run leaves behind: the simulator's ground truth plus what the navigation cores did
//! (every plan, every controller step), from which report.json and the plots are made.

use crate::headless::Variant;
use folla_controller::StepOutput;
use folla_sim::{scenario::Scenario, Percentiles, RunReport, Sample, Simulation};
use folla_types::Trajectory;
use serde::Serialize;

/// One reference trajectory: the first plan or a replan.
#[derive(Debug, Clone, Serialize)]
pub struct PlanEvent {
    /// When it was made, s.
    pub t: f64,
    /// "initial", "tracking_error", …
    pub reason: String,
    pub trajectory: Trajectory,
}

/// One controller step, reduced to what the plots and the report need.
#[derive(Debug, Clone, Serialize)]
pub struct StepRecord {
    pub t: f64,
    pub tracking_error: Option<f64>,
    pub v: f64,
    pub omega: f64,
    pub braking: bool,
    pub status: String,
    pub slack_personal_space_max: f64,
    pub constrained_pedestrians: usize,
}

impl StepRecord {
    pub fn of(t: f64, out: &StepOutput) -> Self {
        let d = &out.diagnostics;
        Self {
            t,
            tracking_error: d.tracking_error,
            v: out.cmd.v,
            omega: out.cmd.omega,
            braking: out.status.is_braking(),
            status: format!("{:?}", out.status),
            slack_personal_space_max: d
                .slack_personal_space
                .iter()
                .map(|(_, s)| *s)
                .fold(0.0, f64::max),
            constrained_pedestrians: d.constrained_pedestrians.len(),
        }
    }
}

/// The limits the plots draw (from the nodes' parameters).
#[derive(Debug, Clone, Copy, Serialize)]
pub struct Limits {
    /// ε_max, m (controller).
    pub epsilon_max: f64,
    /// v_max, m/s (controller).
    pub v_max: f64,
    /// ω̄_M = v_max / R, rad/s (eq. 5.35).
    pub wheel_speed_max: f64,
    /// Wheelchair radius, m.
    pub robot_radius: f64,
}

/// The whole run.
#[derive(Debug, Clone, Serialize)]
pub struct RunLog {
    pub scenario: Scenario,
    pub variant: Variant,
    pub limits: Limits,
    pub plans: Vec<PlanEvent>,
    pub steps: Vec<StepRecord>,
    /// Times of the controller's replan requests, s.
    pub replan_times: Vec<f64>,
    /// Wall time of each controller step, ms.
    pub controller_step_ms: Vec<f64>,
    /// Wall time of each plan (first and replans), ms.
    pub planner_replan_ms: Vec<f64>,
    /// Ground truth time series (pose, P, pedestrians, commands, wheel speeds).
    pub samples: Vec<Sample>,
    /// The report, filled by [`RunLog::finish`].
    pub report: Option<RunReport>,
}

impl RunLog {
    pub fn new(scenario: &Scenario, variant: Variant, limits: Limits) -> Self {
        Self {
            scenario: scenario.clone(),
            variant,
            limits,
            plans: Vec::new(),
            steps: Vec::new(),
            replan_times: Vec::new(),
            controller_step_ms: Vec::new(),
            planner_replan_ms: Vec::new(),
            samples: Vec::new(),
            report: None,
        }
    }

    /// Takes the simulator's ground truth and completes the report with the nodes' figures.
    pub fn finish(&mut self, sim: &Simulation) {
        self.finish_with(sim.report(), sim.record().samples().to_vec());
    }

    /// [`RunLog::finish`] from a simulator that ran elsewhere (its report and samples).
    pub fn finish_with(&mut self, mut report: RunReport, samples: Vec<Sample>) {
        self.samples = samples;
        report.replans = Some(self.replan_times.len() as u32);
        report.max_tracking_error_m = self
            .steps
            .iter()
            .filter_map(|s| s.tracking_error)
            .reduce(f64::max);
        report.controller_step_ms = percentiles(&self.controller_step_ms);
        report.planner_replan_ms = percentiles(&self.planner_replan_ms);
        self.report = Some(report);
    }
}

/// p50 / p99 / max of a sample (nearest-rank), None when empty.
pub fn percentiles(values: &[f64]) -> Option<Percentiles> {
    if values.is_empty() {
        return None;
    }
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    let rank = |q: f64| v[((q * v.len() as f64).ceil() as usize).clamp(1, v.len()) - 1];
    Some(Percentiles {
        p50: rank(0.50),
        p99: rank(0.99),
        max: v[v.len() - 1],
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nearest_rank_percentiles() {
        let v: Vec<f64> = (1..=100).map(f64::from).collect();
        let p = percentiles(&v).unwrap();
        assert_eq!((p.p50, p.p99, p.max), (50.0, 99.0, 100.0));
        assert!(percentiles(&[]).is_none());
        let one = percentiles(&[3.0]).unwrap();
        assert_eq!((one.p50, one.p99, one.max), (3.0, 3.0, 3.0));
    }
}
