//! Messages the planner node builds: `~/diagnostics` and `~/markers`. Pure message building,
//! so the key set, the number formats and the drawing are unit-tested here; the node core
//! ([`crate::node`]) decides when to publish.
//!
//! `~/diagnostics` (`/global_planner/diagnostics`, diagnostic_msgs/DiagnosticArray): one
//! DiagnosticStatus named `rrtx` per array.
//! - After every plan made ([`PlanRecord`]): keys exactly `event`, `reason`, `success`,
//!   `plan_ms`, `nodes`, `path_length_m`, `message`; level OK, WARN when `success` is false.
//! - At 1 Hz ([`PeriodicRecord`]): `event` = `periodic`, `nodes`, `obstacle_update_ms`,
//!   `obstacles`, plus `grow_ms` and `obstacle_updates`; level OK.
//!
//! Numbers: milliseconds and metres as `%.3f`, `nan` when there is none.

use crate::Markers;
use folla_msgs::builtin_interfaces::Time;
use folla_msgs::diagnostic_msgs::{DiagnosticArray, DiagnosticStatus, KeyValue};
use folla_msgs::geometry_msgs::{Point, Vector3};
use folla_msgs::std_msgs::{ColorRGBA, Header};
use folla_msgs::visualization_msgs::{Marker, MarkerArray};
use folla_types::Vec2;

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
    /// CPU time of the plan itself (join v_bot, repair, extract, time law), ms.
    pub plan_ms: f64,
    /// Graph size when the plan was made.
    pub nodes: usize,
    /// Length of the path found, m (None without a path).
    pub path_length_m: Option<f64>,
    /// The outcome line (as in the `/replan` response).
    pub message: String,
    /// How the route relates to the previous plan's ("" without a path).
    pub route: &'static str,
    /// Plans for the current goal so far whose route changed side.
    pub side_changes: u32,
}

/// The 1 Hz status.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PeriodicRecord {
    pub nodes: usize,
    /// CPU time of the last `/obstacles` update, ms (None before the first).
    pub obstacle_update_ms: Option<f64>,
    /// Pedestrians currently applied.
    pub obstacles: usize,
    /// CPU time of the last growth cycle, ms (None before the first).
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
        KeyValue::new("route", r.route),
        KeyValue::new("side_changes", r.side_changes.to_string()),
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

fn color(r: f32, g: f32, b: f32, a: f32) -> ColorRGBA {
    ColorRGBA { r, g, b, a }
}

fn point(p: Vec2, z: f64) -> Point {
    Point::new(p.x, p.y, z)
}

/// Segments of a circle of `n` sides as LINE_LIST point pairs.
fn circle(c: Vec2, r: f64, z: f64, n: usize, out: &mut Vec<Point>) {
    for k in 0..n {
        let a0 = std::f64::consts::TAU * k as f64 / n as f64;
        let a1 = std::f64::consts::TAU * (k + 1) as f64 / n as f64;
        out.push(point(c + Vec2::new(a0.cos(), a0.sin()) * r, z));
        out.push(point(c + Vec2::new(a1.cos(), a1.sin()) * r, z));
    }
}

/// `~/markers`: a DELETEALL, then (stable ids per namespace) the tree edges (thin LINE_LIST),
/// the predicted areas (capsule outlines), the virtual boxes (flat cylinders), the path
/// (LINE_STRIP) and the goal (sphere).
pub fn markers(stamp: Time, frame: &str, m: &Markers) -> MarkerArray {
    let header = Header::new(stamp, frame);
    let base = |ns: &str, id: i32, type_: i32| Marker::added(header.clone(), ns, id, type_);
    let mut out = vec![Marker::delete_all(header.clone(), "global_planner")];
    if !m.tree_edges.is_empty() {
        let mut e = base("tree", 0, Marker::LINE_LIST);
        e.scale = Vector3::new(0.01, 0.0, 0.0);
        e.color = color(0.5, 0.5, 0.5, 0.4);
        for (a, b) in &m.tree_edges {
            e.points.push(point(*a, 0.0));
            e.points.push(point(*b, 0.0));
        }
        out.push(e);
    }
    if !m.predicted_areas.is_empty() {
        let mut e = base("predicted_areas", 0, Marker::LINE_LIST);
        e.scale = Vector3::new(0.03, 0.0, 0.0);
        e.color = color(1.0, 0.6, 0.0, 0.8);
        for c in &m.predicted_areas {
            circle(c.a, c.radius, 0.02, 24, &mut e.points);
            circle(c.b, c.radius, 0.02, 24, &mut e.points);
            let d = c.b - c.a;
            if d.norm() > 1e-9 {
                let n = Vec2::new(-d.y, d.x) / d.norm() * c.radius;
                for s in [n, -n] {
                    e.points.push(point(c.a + s, 0.02));
                    e.points.push(point(c.b + s, 0.02));
                }
            }
        }
        out.push(e);
    }
    for (k, (c, r)) in m.virtual_boxes.iter().enumerate() {
        let mut e = base("virtual_boxes", k as i32, Marker::CYLINDER);
        e.pose.position = point(*c, 0.05);
        e.scale = Vector3::new(2.0 * r, 2.0 * r, 0.1);
        e.color = color(0.9, 0.2, 0.1, 0.4);
        out.push(e);
    }
    if m.path.len() >= 2 {
        let mut e = base("path", 0, Marker::LINE_STRIP);
        e.scale = Vector3::new(0.05, 0.0, 0.0);
        e.color = color(0.1, 0.8, 0.2, 1.0);
        e.points = m.path.iter().map(|p| point(*p, 0.05)).collect();
        out.push(e);
    }
    if let Some(g) = m.goal {
        let mut e = base("goal", 0, Marker::SPHERE);
        e.pose.position = point(g, 0.1);
        e.scale = Vector3::new(0.2, 0.2, 0.2);
        e.color = color(0.1, 0.3, 1.0, 1.0);
        out.push(e);
    }
    MarkerArray { markers: out }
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
    fn plan_status_has_exactly_the_documented_keys_in_order() {
        let r = PlanRecord {
            event: PlanEvent::Replan,
            reason: "tracking_error".into(),
            success: true,
            plan_ms: 1.23456,
            nodes: 2500,
            path_length_m: Some(7.0004),
            message: "path of 7.00 m".into(),
            route: "kept",
            side_changes: 2,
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
                ("route", "kept"),
                ("side_changes", "2"),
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
            route: "",
            side_changes: 0,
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
    fn markers_start_with_deleteall_and_have_stable_namespaces() {
        let m = Markers {
            tree_edges: vec![(Vec2::new(0.0, 0.0), Vec2::new(1.0, 0.0))],
            path: vec![Vec2::new(0.0, 0.0), Vec2::new(1.0, 1.0)],
            goal: Some(Vec2::new(1.0, 1.0)),
            ..Markers::default()
        };
        let a = markers(Time::from_seconds(1.0), "map", &m);
        assert_eq!(a.markers[0].action, Marker::DELETEALL);
        let ns: Vec<&str> = a.markers.iter().skip(1).map(|m| m.ns.as_str()).collect();
        assert_eq!(ns, ["tree", "path", "goal"]);
        assert_eq!(a.markers[1].points.len(), 2);
    }
}
