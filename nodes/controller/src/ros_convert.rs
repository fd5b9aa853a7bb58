//! The controller's own output messages: `~/diagnostics` (the "mpc" status, its keys shared
//! with every reader through [`diag_keys`]) and `~/markers`. Messages the controller shares
//! with other nodes (`/plan`, `/odom`, `/obstacles`, `/cmd_vel`, `/map`) convert in
//! `folla_ros::convert`.

use folla_msgs::builtin_interfaces::Time;
use folla_msgs::diagnostic_msgs::{DiagnosticArray, DiagnosticStatus, KeyValue};
use folla_msgs::geometry_msgs::{Point, Vector3};
use folla_msgs::std_msgs::{ColorRGBA, Header};
use folla_msgs::visualization_msgs::{Marker, MarkerArray};
use folla_types::Vec2;

use crate::{Diagnostics, LineSource, StepOutput, StepStatus};

/// A short name of a step status.
pub fn status_name(status: &StepStatus) -> String {
    match status {
        StepStatus::Mpc(o) => format!("{o:?}"),
        StepStatus::NoTrajectory => "NoTrajectory".into(),
        StepStatus::GoalReached => "GoalReached".into(),
        StepStatus::StaleOdometry { .. } => "StaleOdometry".into(),
        StepStatus::BadState => "BadState".into(),
    }
}

/// Keys of the `~/diagnostics` "mpc" status written by [`diagnostics`]; readers (folla_run,
/// the tests) use these names instead of repeating the strings. Each constant's value is the key.
#[allow(missing_docs)]
pub mod diag_keys {
    pub const STATUS: &str = "status";
    pub const TRACKING_ERROR: &str = "tracking_error";
    pub const SLACK_PERSONAL_SPACE_MAX: &str = "slack_personal_space_max";
    pub const SLACK_PERSONAL_SPACE: &str = "slack_personal_space";
    pub const SLACK_VIRTUAL_BOX: &str = "slack_virtual_box";
    pub const SLACK_WALL: &str = "slack_wall";
    pub const SLACK_ACCELERATION: &str = "slack_acceleration";
    pub const EMERGENCY_BRAKE: &str = "emergency_brake";
    pub const YIELDING: &str = "yielding";
    pub const SOLVE_TIME_MS: &str = "solve_time_ms";
    pub const SOLVER_STATUS: &str = "solver_status";
    pub const SOLVER_ITERATIONS: &str = "solver_iterations";
    pub const SOLVER_REBUILT: &str = "solver_rebuilt";
    pub const QP_ROWS: &str = "qp_rows";
    pub const CONSTRAINED_PEDESTRIANS: &str = "constrained_pedestrians";
    pub const CONSTRAINED_PEDESTRIAN_IDS: &str = "constrained_pedestrian_ids";
    pub const ACTIVE_PEDESTRIAN_ROWS: &str = "active_pedestrian_rows";
    pub const ACTIVE_WALL_ROWS: &str = "active_wall_rows";
    pub const SKIPPED_OBSTACLES: &str = "skipped_obstacles";
    pub const REPLANS: &str = "replans";
    pub const REPLAN_PENDING: &str = "replan_pending";
    pub const CMD_V: &str = "cmd_v";
    pub const CMD_OMEGA: &str = "cmd_omega";
}

/// Node-side figures added to the library's diagnostics.
#[derive(Debug, Clone, Copy, Default)]
pub struct NodeFigures {
    /// CPU time of `Controller::step` measured by the node, ms.
    pub solve_time_ms: f64,
    /// Replan calls so far.
    pub replans: u64,
    /// Whether a replan call is in flight.
    pub replan_pending: bool,
}

/// `id:slack,…` of per-pedestrian slacks.
fn fmt_id_slacks(slacks: &[(u32, f64)]) -> String {
    slacks
        .iter()
        .map(|(id, s)| format!("{id}:{s:.6}"))
        .collect::<Vec<_>>()
        .join(",")
}

fn fmt_opt(v: Option<f64>) -> String {
    v.map_or_else(|| "none".to_string(), |x| format!("{x:.6}"))
}

/// `~/diagnostics`: one DiagnosticStatus "mpc". Level OK when the MPC solved, WARN when it
/// used its slacks or there is nothing to track / the goal is reached, ERROR when it brakes
/// for a failure (infeasible, failed, stale odometry, bad state).
pub fn diagnostics(stamp: Time, out: &StepOutput, node: &NodeFigures) -> DiagnosticArray {
    use crate::MpcOutcome;
    let d: &Diagnostics = &out.diagnostics;
    let level = match out.status {
        StepStatus::Mpc(MpcOutcome::Solved) => DiagnosticStatus::OK,
        StepStatus::Mpc(MpcOutcome::Relaxed)
        | StepStatus::NoTrajectory
        | StepStatus::GoalReached => DiagnosticStatus::WARN,
        _ => DiagnosticStatus::ERROR,
    };
    let ps_max = d
        .slack_personal_space
        .iter()
        .map(|(_, s)| *s)
        .fold(0.0_f64, f64::max);
    let ps_list = fmt_id_slacks(&d.slack_personal_space);
    let vb_list = fmt_id_slacks(&d.slack_virtual_box);
    let peds = d
        .constrained_pedestrians
        .iter()
        .map(|id| id.to_string())
        .collect::<Vec<_>>()
        .join(",");
    let mut message = status_name(&out.status);
    if let StepStatus::StaleOdometry { age } = out.status {
        message = format!("{message} (age {age:.3} s)");
    }
    let values = vec![
        KeyValue::new(diag_keys::STATUS, status_name(&out.status)),
        KeyValue::new(diag_keys::TRACKING_ERROR, fmt_opt(d.tracking_error)),
        KeyValue::new(diag_keys::SLACK_PERSONAL_SPACE_MAX, format!("{ps_max:.6}")),
        KeyValue::new(diag_keys::SLACK_PERSONAL_SPACE, ps_list),
        // Soft r_c: how far each pedestrian's hard margin had to give, m (0 normally).
        KeyValue::new(diag_keys::SLACK_VIRTUAL_BOX, vb_list),
        // Soft walls: how far the wall planes had to give, m (largest row; 0 normally).
        KeyValue::new(diag_keys::SLACK_WALL, format!("{:.6}", d.slack_wall)),
        KeyValue::new(
            diag_keys::SLACK_ACCELERATION,
            format!(
                "{:.6},{:.6}",
                d.slack_acceleration[0], d.slack_acceleration[1]
            ),
        ),
        // Braking beyond a_max this tick (the emergency QP or a failed step's brake).
        KeyValue::new(diag_keys::EMERGENCY_BRAKE, d.emergency_brake.to_string()),
        // At the goal: the id of the pedestrian the waiting chair gives way to, "returning",
        // or "none".
        KeyValue::new(
            diag_keys::YIELDING,
            d.yielding
                .map_or_else(|| "none".to_string(), |y| y.to_string()),
        ),
        KeyValue::new(
            diag_keys::SOLVE_TIME_MS,
            format!("{:.3}", node.solve_time_ms),
        ),
        KeyValue::new(
            diag_keys::SOLVER_STATUS,
            d.solver_status
                .map_or_else(|| "none".to_string(), |s| format!("{s:?}")),
        ),
        KeyValue::new(
            diag_keys::SOLVER_ITERATIONS,
            d.solver_iterations.to_string(),
        ),
        KeyValue::new(diag_keys::SOLVER_REBUILT, d.solver_rebuilt.to_string()),
        KeyValue::new(diag_keys::QP_ROWS, d.qp_rows.to_string()),
        KeyValue::new(
            diag_keys::CONSTRAINED_PEDESTRIANS,
            d.constrained_pedestrians.len().to_string(),
        ),
        KeyValue::new(diag_keys::CONSTRAINED_PEDESTRIAN_IDS, peds),
        KeyValue::new(
            diag_keys::ACTIVE_PEDESTRIAN_ROWS,
            d.active_pedestrian_rows.to_string(),
        ),
        KeyValue::new(diag_keys::ACTIVE_WALL_ROWS, d.active_wall_rows.to_string()),
        KeyValue::new(
            diag_keys::SKIPPED_OBSTACLES,
            d.skipped_obstacles.to_string(),
        ),
        KeyValue::new(diag_keys::REPLANS, node.replans.to_string()),
        KeyValue::new(diag_keys::REPLAN_PENDING, node.replan_pending.to_string()),
        KeyValue::new(diag_keys::CMD_V, format!("{:.6}", out.cmd.v)),
        KeyValue::new(diag_keys::CMD_OMEGA, format!("{:.6}", out.cmd.omega)),
    ];
    DiagnosticArray {
        header: Header::new(stamp, ""),
        status: vec![DiagnosticStatus {
            level,
            name: "mpc".into(),
            message,
            hardware_id: "mpc_controller".into(),
            values,
        }],
    }
}

fn color(r: f32, g: f32, b: f32, a: f32) -> ColorRGBA {
    ColorRGBA { r, g, b, a }
}

fn point(p: Vec2) -> Point {
    Point {
        x: p.x,
        y: p.y,
        z: 0.0,
    }
}

/// Half the drawn length of a constraint line, m.
const LINE_HALF_LENGTH: f64 = 0.6;
/// Points on a drawn personal-space outline.
const OUTLINE_POINTS: usize = 48;

/// `~/markers`: a DELETEALL, then (namespaces) `reference` (a sphere at P_ref),
/// `predicted_p` (line strip of the predicted P), `constraint_lines` (pedestrian lines red,
/// wall lines grey, each drawn at its foot point nearest the predicted P of its step),
/// `personal_space` (the outline of each personal space, two half-ellipses or a circle).
pub fn markers(stamp: Time, frame: &str, d: &Diagnostics) -> MarkerArray {
    let header = Header::new(stamp, frame);
    let base = |ns: &str, id: i32, type_: i32| Marker::added(header.clone(), ns, id, type_);
    let mut out = vec![Marker::delete_all(header.clone(), "")];
    if let Some(r) = d.reference {
        let mut m = base("reference", 0, Marker::SPHERE);
        m.pose.position = point(r);
        m.scale = Vector3 {
            x: 0.12,
            y: 0.12,
            z: 0.12,
        };
        m.color = color(0.1, 0.8, 0.1, 1.0);
        out.push(m);
    }
    if d.predicted_p.len() >= 2 {
        let mut m = base("predicted_p", 0, Marker::LINE_STRIP);
        m.scale.x = 0.03;
        m.color = color(0.1, 0.3, 1.0, 1.0);
        m.points = d.predicted_p.iter().copied().map(point).collect();
        out.push(m);
    }
    let mut lines = base("constraint_lines", 0, Marker::LINE_LIST);
    lines.scale.x = 0.015;
    lines.color = color(1.0, 1.0, 1.0, 1.0);
    for c in &d.constraint_lines {
        let h = c.plane.h;
        let hn = h.norm();
        if !(hn.is_finite() && hn > 1e-9 && c.plane.l.is_finite()) {
            continue;
        }
        let n = h / hn;
        let along = Vec2::new(-n.y, n.x);
        let near = d
            .predicted_p
            .get(c.step)
            .copied()
            .or(d.p)
            .unwrap_or_else(Vec2::zeros);
        // Foot of `near` on the line h·x = l.
        let foot = near - n * ((h.dot(&near) - c.plane.l) / hn);
        let col = match c.source {
            LineSource::Wall => color(0.6, 0.6, 0.6, 0.8),
            _ => color(1.0, 0.2, 0.2, 0.8),
        };
        for s in [-LINE_HALF_LENGTH, LINE_HALF_LENGTH] {
            lines.points.push(point(foot + along * s));
            lines.colors.push(col);
        }
    }
    if !lines.points.is_empty() {
        out.push(lines);
    }
    for (i, ps) in d.personal_spaces.iter().enumerate() {
        let mut m = base("personal_space", i as i32, Marker::LINE_STRIP);
        m.scale.x = 0.02;
        m.color = color(1.0, 0.6, 0.0, 0.9);
        let fwd = ps.forward.unwrap_or_else(|| Vec2::new(1.0, 0.0));
        let left = Vec2::new(-fwd.y, fwd.x);
        for k in 0..=OUTLINE_POINTS {
            let a = k as f64 / OUTLINE_POINTS as f64 * std::f64::consts::TAU;
            let (s, c) = a.sin_cos();
            // Front half (c ≥ 0): the ellipse, σ_y ahead and σ_x across; behind: the circle
            // σ_x (eq. 4.18; a circle when standing, σ_y = σ_x).
            let ahead = if c >= 0.0 { ps.sigma_y } else { ps.sigma_x };
            let q = ps.center + fwd * (ahead * c) + left * (ps.sigma_x * s);
            if q.x.is_finite() && q.y.is_finite() {
                m.points.push(point(q));
            }
        }
        out.push(m);
    }
    MarkerArray { markers: out }
}
