//! Shared helpers of the integration tests: reference trajectories and an in-process
//! unicycle integrated at a small step.
#![allow(dead_code)]

use folla_controller::feedback_linearization::point_p;
use folla_controller::{Controller, ControllerParams, StepOutput};
use folla_types::{Obstacle, Pose2, Trajectory, TrajectoryPoint, Twist2, Vec2, WheelchairGeometry};

/// Trapezoidal speed profile s(t), ṡ(t) (accel `a` up to `v`, total length `len`).
pub fn trapezoid(t: f64, v: f64, a: f64, len: f64) -> (f64, f64) {
    let t_acc = v / a;
    let d_acc = 0.5 * a * t_acc * t_acc;
    let (t_acc, v_peak, d_acc) = if 2.0 * d_acc > len {
        let tp = (len / a).sqrt();
        (tp, a * tp, len / 2.0)
    } else {
        (t_acc, v, d_acc)
    };
    let t_cruise = (len - 2.0 * d_acc) / v_peak;
    let t_end = 2.0 * t_acc + t_cruise;
    if t <= 0.0 {
        (0.0, 0.0)
    } else if t < t_acc {
        (0.5 * a * t * t, a * t)
    } else if t < t_acc + t_cruise {
        (d_acc + v_peak * (t - t_acc), v_peak)
    } else if t < t_end {
        let r = t_end - t;
        (len - 0.5 * a * r * r, a * r)
    } else {
        (len, 0.0)
    }
}

/// A trajectory along `path(s) -> (position, unit tangent)` with a trapezoidal time law,
/// sampled every `dt`.
pub fn trajectory_along(
    path: impl Fn(f64) -> (Vec2, Vec2),
    len: f64,
    v: f64,
    a: f64,
    dt: f64,
) -> Trajectory {
    let t_total = len / v + v / a + 1.0;
    let n = (t_total / dt).ceil() as usize;
    let pts = (0..=n)
        .map(|k| {
            let t = k as f64 * dt;
            let (s, sd) = trapezoid(t, v, a, len);
            let (p, tan) = path(s);
            TrajectoryPoint::new(t, p, tan * sd)
        })
        .collect();
    Trajectory::new(pts).unwrap()
}

/// Straight line from `start` along +x.
pub fn straight(start: Vec2, len: f64, v: f64) -> Trajectory {
    trajectory_along(
        move |s| (start + Vec2::new(s, 0.0), Vec2::new(1.0, 0.0)),
        len,
        v,
        0.25,
        0.2,
    )
}

/// A left-turning arc of radius `r` starting at `start` heading +x.
pub fn arc(start: Vec2, r: f64, len: f64, v: f64) -> Trajectory {
    trajectory_along(
        move |s| {
            let a = s / r;
            (
                start + Vec2::new(r * a.sin(), r * (1.0 - a.cos())),
                Vec2::new(a.cos(), a.sin()),
            )
        },
        len,
        v,
        0.25,
        0.2,
    )
}

/// One logged control step.
#[derive(Debug, Clone)]
pub struct Logged {
    pub t: f64,
    /// Pose the step was given.
    pub pose_at_step: Pose2,
    /// Pose after the step's command was applied for τ.
    pub pose: Pose2,
    pub out: StepOutput,
    /// Pedestrians at the step time.
    pub peds: Vec<Obstacle>,
    /// Least centre distance C ↔ pedestrian over the fine steps until the next control step.
    pub min_ped_distance: f64,
}

/// Runs the controller in closed loop on a unicycle integrated at `dt_sim`, pedestrians moving
/// at constant velocity. Odometry is exact (pose, twist = applied command, stamp = t).
pub fn run(
    ctrl: &mut Controller,
    start: Pose2,
    peds0: &[Obstacle],
    duration: f64,
    dt_sim: f64,
) -> Vec<Logged> {
    run_loop(ctrl, start, peds0, duration, dt_sim, true)
}

/// [`run`] for the whole `duration`, on past the goal (what the waiting chair does).
pub fn run_through(
    ctrl: &mut Controller,
    start: Pose2,
    peds0: &[Obstacle],
    duration: f64,
    dt_sim: f64,
) -> Vec<Logged> {
    run_loop(ctrl, start, peds0, duration, dt_sim, false)
}

fn run_loop(
    ctrl: &mut Controller,
    start: Pose2,
    peds0: &[Obstacle],
    duration: f64,
    dt_sim: f64,
    stop_at_goal: bool,
) -> Vec<Logged> {
    let tau = ctrl.params().tau;
    let sub = (tau / dt_sim).round() as usize;
    let mut pose = start;
    let mut twist = Twist2::new(0.0, 0.0);
    let mut log = Vec::new();
    let steps = (duration / tau).round() as usize;
    for k in 0..steps {
        let t = k as f64 * tau;
        let peds: Vec<Obstacle> = peds0
            .iter()
            .map(|o| Obstacle {
                position: o.predict(t),
                ..*o
            })
            .collect();
        let out = ctrl.step(t, pose, twist, t, &peds);
        assert!(out.cmd.is_finite(), "non-finite command at t = {t}");
        twist = out.cmd;
        let pose_at_step = pose;
        let mut min_d = f64::INFINITY;
        for j in 0..sub {
            let ts = t + j as f64 * dt_sim;
            for o in peds0 {
                let d = (o.predict(ts) - pose.position()).norm();
                min_d = min_d.min(d);
            }
            pose.x += twist.v * pose.yaw.cos() * dt_sim;
            pose.y += twist.v * pose.yaw.sin() * dt_sim;
            pose.yaw += twist.omega * dt_sim;
        }
        log.push(Logged {
            t,
            pose_at_step,
            pose,
            out,
            peds,
            min_ped_distance: min_d,
        });
        if stop_at_goal && log.last().is_some_and(|l| l.out.goal_reached) {
            break;
        }
    }
    log
}

/// Largest wheel speed |ω_R|, |ω_L| of a command.
pub fn wheel_speed(cmd: &Twist2, params: &ControllerParams) -> f64 {
    let g = WheelchairGeometry {
        wheel_radius: params.wheel_radius,
        wheel_separation: params.wheel_separation,
        radius: params.wheelchair_radius,
    };
    let (r, l) = g.wheel_speeds(cmd.v, cmd.omega);
    r.abs().max(l.abs())
}

/// P of a pose.
pub fn p_of(pose: &Pose2, params: &ControllerParams) -> Vec2 {
    point_p(pose, params.epsilon)
}

/// Writes one QP record as JSON for the OSQP cross-check (P's upper triangle and A as
/// triplets; the slack columns and their scales so that the script compares physical slacks).
pub fn qp_json(rec: &folla_controller::QpRecord) -> serde_json::Value {
    let qp = &rec.qp;
    let triplets = |m: &clarabel::algebra::CscMatrix<f64>| {
        let (mut r, mut c, mut v) = (Vec::new(), Vec::new(), Vec::new());
        for col in 0..m.n {
            for k in m.colptr[col]..m.colptr[col + 1] {
                r.push(m.rowval[k]);
                c.push(col);
                v.push(m.nzval[k]);
            }
        }
        serde_json::json!({"rows": r, "cols": c, "vals": v})
    };
    let l = qp.layout;
    let slack_p: Vec<usize> = (0..l.ped_slots).map(|j| l.slack_p(j)).collect();
    // Every soft-row slack σ (pedestrian rows, then wall rows) with its own scale.
    let slack_c: Vec<usize> = (0..l.soft_row_slacks()).map(|k| l.slack_c(k)).collect();
    let slack_c_scale: Vec<f64> = (0..l.soft_row_slacks())
        .map(|k| {
            if k < l.virtual_box_slacks {
                qp.scales.c
            } else {
                qp.scales.w
            }
        })
        .collect();
    serde_json::json!({
        "n": qp.a.n,
        "n_u": 2 * l.horizon,
        "ped_slots": l.ped_slots,
        "slack_p_cols": slack_p,
        "slack_p_scale": qp.scales.p,
        "slack_c_cols": slack_c,
        "slack_c_scale": slack_c_scale,
        "slack_a_cols": [l.slack_a(0), l.slack_a(1)],
        "slack_a_scale": qp.scales.a,
        "m": qp.b.len(),
        "P": triplets(&qp.p),
        "q": qp.q,
        "A": triplets(&qp.a),
        "b": qp.b,
        "cones": [{"nonnegative": qp.b.len()}],
        "clarabel_x": rec.z,
        "status": format!("{:?}", rec.status),
    })
}
