//! What a run leaves behind: the simulator's ground truth plus what the navigation cores did
//! (every plan, every controller step), from which report.json and the plots are made.

use crate::headless::Variant;
use crate::node_params::RunParams;
use folla_controller::ros_convert::diag_keys as keys;
use folla_msgs::diagnostic_msgs::{DiagnosticArray, DiagnosticStatus};
use folla_msgs::nav_msgs::Path as PathMsg;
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

/// A planner status with `success: false`: a goal refused or a plan not found.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PlannerFailure {
    /// Its stamp, s.
    pub t: f64,
    /// "goal_refused", "goal", "replan", …
    pub event: String,
    pub message: String,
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
    /// The chair's acceleration limits a_max (m/s²) and α_max (rad/s²), and the emergency
    /// deceleration a_brake (m/s²) (controller).
    pub a_max: f64,
    pub alpha_max: f64,
    pub a_brake: f64,
}

impl Limits {
    /// The limits of a run's parameters (the controller's: what the plots hold the ride to).
    pub fn of(params: &RunParams) -> Self {
        let c = &params.controller;
        Self {
            epsilon_max: c.epsilon_max,
            v_max: c.v_max,
            wheel_speed_max: c.v_max / c.wheel_radius,
            robot_radius: c.wheelchair_radius,
            a_max: c.a_max,
            alpha_max: c.alpha_max,
            a_brake: c.a_brake,
        }
    }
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
    /// The controller's (cumulative) replan count when this log began: 0 for a run, the
    /// previous leg's count for a soak's next leg ([`RunLog::next_leg`]).
    #[serde(skip)]
    replan_base: usize,
    /// Wall time of each controller step, ms.
    pub controller_step_ms: Vec<f64>,
    /// Wall time of each plan (first and replans), ms.
    pub planner_replan_ms: Vec<f64>,
    /// The planner's count of plans whose route changed side (its latest diagnostics).
    pub side_changes: Option<u32>,
    /// Goals refused and plans that failed, as the planner reported them.
    pub planner_failures: Vec<PlannerFailure>,
    /// Ground truth time series (pose, P, pedestrians, commands, wheel speeds).
    pub samples: Vec<Sample>,
    /// The report, filled by [`RunLog::finish`].
    pub report: Option<RunReport>,
    /// What the collision monitor counted (`None`: the run had none, or its counts are
    /// unknown).
    pub collision_monitor: Option<folla_safety::MonitorCounts>,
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
            replan_base: 0,
            controller_step_ms: Vec::new(),
            planner_replan_ms: Vec::new(),
            side_changes: None,
            planner_failures: Vec::new(),
            samples: Vec::new(),
            report: None,
            collision_monitor: None,
        }
    }

    /// An empty log for the next leg of a continuing run (same scenario, variant and limits),
    /// counting only the replans made from now on.
    pub fn next_leg(&self) -> Self {
        let mut next = Self::new(&self.scenario, self.variant, self.limits);
        next.replan_base = self.replan_base + self.replan_times.len();
        next
    }

    /// A `/plan` heard at `t`: the first is the initial plan, later ones replans. The
    /// trajectory is the one the controller reads from it.
    pub fn on_plan(&mut self, t: f64, msg: &PathMsg, frame: &str) -> Result<(), String> {
        let trajectory =
            folla_ros::convert::path::trajectory(msg, frame).map_err(|e| e.to_string())?;
        let reason = if self.plans.is_empty() {
            "initial"
        } else {
            "replan"
        };
        self.plans.push(PlanEvent {
            t,
            reason: reason.into(),
            trajectory,
        });
        Ok(())
    }

    /// The controller's `~/diagnostics`: one step record per "mpc" status, its solve time,
    /// and the time of each new replan call (the node's `replans` count).
    pub fn on_controller_diagnostics(&mut self, d: &DiagnosticArray) {
        for s in d.status.iter().filter(|s| s.name == "mpc") {
            let Some(r) = controller_step(d, s) else {
                continue;
            };
            if let Some(ms) = number(s, keys::SOLVE_TIME_MS) {
                self.controller_step_ms.push(ms);
            }
            let n = number(s, keys::REPLANS).map_or(0, |n| n as usize);
            let n = n.saturating_sub(self.replan_base);
            while self.replan_times.len() < n {
                self.replan_times.push(r.t);
            }
            self.steps.push(r);
        }
    }

    /// The planner's `~/diagnostics`: the time of every plan made for a goal or a replan,
    /// its count of side changes (each plan status carries the count so far) and its
    /// failures.
    pub fn on_planner_diagnostics(&mut self, d: &DiagnosticArray) {
        for s in d.status.iter().filter(|s| s.name == "rrtx") {
            if matches!(value(s, "event"), Some("goal" | "replan")) {
                if let Some(ms) = number(s, "plan_ms") {
                    self.planner_replan_ms.push(ms);
                }
            }
            if let Some(n) = number(s, "side_changes") {
                self.side_changes = Some(n as u32);
            }
            if value(s, "success") == Some("false") {
                self.planner_failures.push(PlannerFailure {
                    t: d.header.stamp.as_seconds(),
                    event: value(s, "event").unwrap_or("?").to_string(),
                    message: value(s, "message").unwrap_or("").to_string(),
                });
            }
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
        report.side_changes = Some(self.side_changes.unwrap_or(0));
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

/// p50 / p99 / max of a sample (`folla_types::stats`' nearest rank), None when empty.
pub fn percentiles(values: &[f64]) -> Option<Percentiles> {
    folla_types::stats::Percentiles::of(values)
}

/// A KeyValue of a diagnostics status.
pub fn value<'a>(status: &'a DiagnosticStatus, key: &str) -> Option<&'a str> {
    status
        .values
        .iter()
        .find(|kv| kv.key == key)
        .map(|kv| kv.value.as_str())
}

/// A finite number KeyValue of a diagnostics status.
pub fn number(status: &DiagnosticStatus, key: &str) -> Option<f64> {
    value(status, key)
        .and_then(|v| v.parse::<f64>().ok())
        .filter(|v| v.is_finite())
}

/// One controller step from its diagnostics status (None for a status without a `status`
/// key: the node's "no state yet" ticks).
fn controller_step(d: &DiagnosticArray, s: &DiagnosticStatus) -> Option<StepRecord> {
    let status = value(s, keys::STATUS)?.to_string();
    Some(StepRecord {
        t: d.header.stamp.as_seconds(),
        tracking_error: number(s, keys::TRACKING_ERROR),
        v: number(s, keys::CMD_V).unwrap_or(0.0),
        omega: number(s, keys::CMD_OMEGA).unwrap_or(0.0),
        braking: !matches!(status.as_str(), "Solved" | "Relaxed"),
        status,
        slack_personal_space_max: number(s, keys::SLACK_PERSONAL_SPACE_MAX).unwrap_or(0.0),
        constrained_pedestrians: value(s, keys::CONSTRAINED_PEDESTRIAN_IDS)
            .map_or(0, |v| v.split(',').filter(|x| !x.trim().is_empty()).count()),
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
