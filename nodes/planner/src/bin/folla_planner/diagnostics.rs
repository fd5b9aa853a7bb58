//! `~/diagnostics` (`/global_planner/diagnostics`, diagnostic_msgs/DiagnosticArray): one
//! DiagnosticStatus named `rrtx` per array. Pure message building, so the key set and the
//! number formats are unit-tested here; the node decides when to publish.
//!
//! - After every plan made ([`PlanRecord`]): keys exactly `event`, `reason`, `success`,
//!   `plan_ms`, `nodes`, `path_length_m`, `message`; level OK, WARN when `success` is false.
//! - At 1 Hz ([`PeriodicRecord`]): `event` = `periodic`, `nodes`, `obstacle_update_ms`,
//!   `obstacles`, plus `grow_ms` and `obstacle_updates`; level OK.
//!
//! Numbers: milliseconds and metres as `%.3f`, `nan` when there is none.

use folla_msgs::builtin_interfaces::Time;
use folla_msgs::diagnostic_msgs::{DiagnosticArray, DiagnosticStatus, KeyValue};
use folla_msgs::std_msgs::Header;

/// The status name every array carries.
pub const STATUS_NAME: &str = "rrtx";

/// Why a plan was made (the `event` value).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PlanEvent {
    /// The first plan after a new `/goal_pose` (or a goal waiting for the map, applied when
    /// it arrived).
    Goal,
    /// A `/replan` request.
    Replan,
    /// A new `/map` rebuilt the planner and the current goal was re-applied.
    Map,
    /// A goal's first plan failed (no path yet); a later cycle's retry succeeded.
    Retry,
    /// A `/goal_pose` was refused: no plan was made (`plan_ms` 0, `success` false).
    GoalRefused,
}

impl PlanEvent {
    /// The `event` value.
    pub fn as_str(self) -> &'static str {
        match self {
            PlanEvent::Goal => "goal",
            PlanEvent::Replan => "replan",
            PlanEvent::Map => "map",
            PlanEvent::Retry => "retry",
            PlanEvent::GoalRefused => "goal_refused",
        }
    }
}

/// One plan, as published after it was made.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanRecord {
    pub event: PlanEvent,
    /// The Replan request's `reason` ("" for other events).
    pub reason: String,
    pub success: bool,
    /// Wall time of the plan itself (join v_bot, repair, extract, time law), ms.
    pub plan_ms: f64,
    /// Graph size when the plan was made.
    pub nodes: usize,
    /// Length of the path found, m (None without a path).
    pub path_length_m: Option<f64>,
    /// The outcome line (as in the `/replan` response).
    pub message: String,
}

/// The 1 Hz status.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PeriodicRecord {
    pub nodes: usize,
    /// Wall time of the last `/obstacles` update, ms (None before the first).
    pub obstacle_update_ms: Option<f64>,
    /// Pedestrians currently applied.
    pub obstacles: usize,
    /// Wall time of the last growth cycle, ms (None before the first).
    pub grow_ms: Option<f64>,
    /// `/obstacles` updates applied since the start.
    pub obstacle_updates: u64,
}

fn ms(v: f64) -> String {
    format!("{v:.3}")
}

fn opt(v: Option<f64>) -> String {
    match v {
        Some(x) if x.is_finite() => format!("{x:.3}"),
        _ => "nan".to_string(),
    }
}

fn array(stamp: Time, level: u8, message: String, values: Vec<KeyValue>) -> DiagnosticArray {
    DiagnosticArray {
        header: Header::new(stamp, ""),
        status: vec![DiagnosticStatus {
            level,
            name: STATUS_NAME.to_string(),
            message,
            hardware_id: String::new(),
            values,
        }],
    }
}

/// The array published after a plan.
pub fn plan_status(stamp: Time, r: &PlanRecord) -> DiagnosticArray {
    let level = if r.success {
        DiagnosticStatus::OK
    } else {
        DiagnosticStatus::WARN
    };
    let values = vec![
        KeyValue::new("event", r.event.as_str()),
        KeyValue::new("reason", r.reason.clone()),
        KeyValue::new("success", if r.success { "true" } else { "false" }),
        KeyValue::new("plan_ms", ms(r.plan_ms)),
        KeyValue::new("nodes", r.nodes.to_string()),
        KeyValue::new("path_length_m", opt(r.path_length_m)),
        KeyValue::new("message", r.message.clone()),
    ];
    array(
        stamp,
        level,
        format!("{}: {}", r.event.as_str(), r.message),
        values,
    )
}

/// The 1 Hz array.
pub fn periodic_status(stamp: Time, r: &PeriodicRecord) -> DiagnosticArray {
    let values = vec![
        KeyValue::new("event", "periodic"),
        KeyValue::new("nodes", r.nodes.to_string()),
        KeyValue::new("obstacle_update_ms", opt(r.obstacle_update_ms)),
        KeyValue::new("obstacles", r.obstacles.to_string()),
        KeyValue::new("grow_ms", opt(r.grow_ms)),
        KeyValue::new("obstacle_updates", r.obstacle_updates.to_string()),
    ];
    array(
        stamp,
        DiagnosticStatus::OK,
        format!("{} nodes, {} pedestrians", r.nodes, r.obstacles),
        values,
    )
}

/// p50 / p99 / max of a sample (nearest rank), None when empty.
pub fn percentiles(samples: &[f64]) -> Option<(f64, f64, f64)> {
    if samples.is_empty() {
        return None;
    }
    let mut v = samples.to_vec();
    v.sort_by(f64::total_cmp);
    let q = |f: f64| v[((v.len() - 1) as f64 * f).round() as usize];
    Some((q(0.5), q(0.99), v[v.len() - 1]))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn keys(a: &DiagnosticArray) -> Vec<(&str, &str)> {
        a.status[0]
            .values
            .iter()
            .map(|kv| (kv.key.as_str(), kv.value.as_str()))
            .collect()
    }

    #[test]
    fn plan_status_has_exactly_the_contract_keys_in_order() {
        let r = PlanRecord {
            event: PlanEvent::Replan,
            reason: "tracking_error".into(),
            success: true,
            plan_ms: 1.23456,
            nodes: 2500,
            path_length_m: Some(7.0004),
            message: "path of 7.00 m".into(),
        };
        let a = plan_status(Time::from_seconds(3.5), &r);
        assert_eq!(a.status.len(), 1);
        assert_eq!(a.status[0].name, "rrtx");
        assert_eq!(a.status[0].level, DiagnosticStatus::OK);
        assert_eq!(a.header.stamp, Time::from_seconds(3.5));
        assert_eq!(
            keys(&a),
            [
                ("event", "replan"),
                ("reason", "tracking_error"),
                ("success", "true"),
                ("plan_ms", "1.235"),
                ("nodes", "2500"),
                ("path_length_m", "7.000"),
                ("message", "path of 7.00 m"),
            ]
        );
    }

    #[test]
    fn a_failed_plan_is_a_warning_with_nan_length() {
        let r = PlanRecord {
            event: PlanEvent::Goal,
            reason: String::new(),
            success: false,
            plan_ms: 0.5,
            nodes: 10,
            path_length_m: None,
            message: "no path: the goal is unreachable from the wheelchair".into(),
        };
        let a = plan_status(Time::default(), &r);
        assert_eq!(a.status[0].level, DiagnosticStatus::WARN);
        let k = keys(&a);
        assert_eq!(k[0], ("event", "goal"));
        assert_eq!(k[2], ("success", "false"));
        assert_eq!(k[5], ("path_length_m", "nan"));
    }

    #[test]
    fn periodic_status_reports_nodes_and_obstacle_update_time() {
        let a = periodic_status(
            Time::default(),
            &PeriodicRecord {
                nodes: 3000,
                obstacle_update_ms: Some(2.0),
                obstacles: 10,
                grow_ms: None,
                obstacle_updates: 150,
            },
        );
        assert_eq!(a.status[0].level, DiagnosticStatus::OK);
        assert_eq!(
            keys(&a),
            [
                ("event", "periodic"),
                ("nodes", "3000"),
                ("obstacle_update_ms", "2.000"),
                ("obstacles", "10"),
                ("grow_ms", "nan"),
                ("obstacle_updates", "150"),
            ]
        );
    }

    #[test]
    fn percentiles_by_nearest_rank() {
        assert_eq!(percentiles(&[]), None);
        assert_eq!(percentiles(&[3.0]), Some((3.0, 3.0, 3.0)));
        let v: Vec<f64> = (1..=101).rev().map(f64::from).collect();
        assert_eq!(percentiles(&v), Some((51.0, 100.0, 101.0)));
    }
}
