//! Bad input, the braking fallback, replanning and the goal.

mod common;

use common::*;
use folla_controller::qp::{check_solution, QpSolverKind};
use folla_controller::{Controller, ControllerError, ControllerParams, MpcOutcome, StepStatus};
use folla_types::{Obstacle, Pose2, TrajectoryPoint, Twist2, Vec2, World};

fn controller() -> Controller {
    let mut c = Controller::new(ControllerParams::default()).unwrap();
    c.set_trajectory(straight(Vec2::new(0.25, 0.0), 8.0, 0.5));
    c
}

#[test]
fn nan_and_negative_radius_obstacles_are_skipped() {
    let good = Obstacle::new(1, Vec2::new(3.0, 2.0), Vec2::zeros(), 0.3);
    let nan = Obstacle::new(2, Vec2::new(f64::NAN, 0.0), Vec2::zeros(), 0.3);
    let nan_r = Obstacle::new(3, Vec2::new(1.0, 0.0), Vec2::zeros(), f64::NAN);
    let neg = Obstacle::new(4, Vec2::new(1.0, 0.0), Vec2::zeros(), -0.2);
    let pose = Pose2::new(0.0, 0.0, 0.0);
    let tw = Twist2::new(0.2, 0.0);
    let clean = controller().step(1.0, pose, tw, 1.0, &[good]);
    let out = controller().step(1.0, pose, tw, 1.0, &[nan, good, nan_r, neg]);
    assert_eq!(out.diagnostics.skipped_obstacles, 3);
    assert_eq!(clean.diagnostics.skipped_obstacles, 0);
    assert!(!out.status.is_braking(), "{:?}", out.status);
    assert!(out.cmd.is_finite());
    // Skipping means exactly that: the command is the one without the bad obstacles.
    assert_eq!(out.cmd, clean.cmd);
}

#[test]
fn non_increasing_trajectory_is_refused_and_the_old_one_kept() {
    let mut c = controller();
    let before = c.trajectory().cloned();
    let pts = vec![
        TrajectoryPoint::new(0.0, Vec2::new(0.0, 0.0), Vec2::zeros()),
        TrajectoryPoint::new(1.0, Vec2::new(1.0, 0.0), Vec2::zeros()),
        TrajectoryPoint::new(1.0, Vec2::new(2.0, 0.0), Vec2::zeros()),
    ];
    let err = c.set_trajectory_points(pts).unwrap_err();
    assert!(matches!(err, ControllerError::Trajectory(_)), "{err}");
    assert_eq!(c.trajectory().cloned(), before);
}

#[test]
fn stale_odometry_brakes_within_a_max() {
    let mut c = controller();
    let p = c.params().clone();
    let out = c.step(
        5.0,
        Pose2::new(1.0, 0.0, 0.0),
        Twist2::new(0.5, 0.3),
        5.0 - 0.6,
        &[],
    );
    assert!(matches!(out.status, StepStatus::StaleOdometry { age } if (age - 0.6).abs() < 1e-9));
    assert!((out.cmd.v - (0.5 - p.a_max * p.tau)).abs() < 1e-12);
    // The turn stops within α_max as well.
    assert!((out.cmd.omega - (0.3 - p.alpha_max * p.tau)).abs() < 1e-12);
    // Fresh odometry: the MPC runs again.
    let out = c.step(
        5.0,
        Pose2::new(1.0, 0.0, 0.0),
        Twist2::new(0.5, 0.0),
        4.9,
        &[],
    );
    assert!(matches!(out.status, StepStatus::Mpc(_)));
}

#[test]
fn odometry_that_stays_stale_brakes_to_rest() {
    // The odometry twist is frozen at its last value: braking must go on from the commands.
    let mut c = controller();
    let p = c.params().clone();
    let frozen = Twist2::new(0.5, 0.0);
    let mut last = f64::INFINITY;
    for k in 0..20 {
        let t = 5.0 + k as f64 * p.tau;
        let out = c.step(t, Pose2::new(1.0, 0.0, 0.0), frozen, 4.0, &[]);
        assert!(matches!(out.status, StepStatus::StaleOdometry { .. }));
        let expected = (0.5 - (k + 1) as f64 * p.a_max * p.tau).max(0.0);
        assert!(
            (out.cmd.v - expected).abs() < 1e-12,
            "step {k}: {}",
            out.cmd.v
        );
        assert!(out.cmd.v <= last);
        last = out.cmd.v;
    }
    assert_eq!(last, 0.0);
}

#[test]
fn non_finite_state_brakes_without_nan() {
    let mut c = controller();
    let out = c.step(
        1.0,
        Pose2::new(f64::NAN, 0.0, 0.0),
        Twist2::new(0.4, 0.0),
        1.0,
        &[],
    );
    assert_eq!(out.status, StepStatus::BadState);
    assert!(out.cmd.is_finite());
    let first = out.cmd;
    let p = c.params().clone();
    // A NaN twist says nothing of the speed: braking goes on from the last command.
    let out = c.step(
        1.2,
        Pose2::new(0.0, 0.0, 0.0),
        Twist2::new(f64::NAN, 0.0),
        1.2,
        &[],
    );
    assert_eq!(out.status, StepStatus::BadState);
    let expected = (first.v - p.a_max * p.tau).max(0.0);
    assert!((out.cmd.v - expected).abs() < 1e-12, "{:?}", out.cmd);
    assert_eq!(out.cmd.omega, 0.0);
    // Without any command before it, a NaN twist brakes to zero.
    let mut fresh = controller();
    let out = fresh.step(
        1.0,
        Pose2::new(0.0, 0.0, 0.0),
        Twist2::new(f64::NAN, 0.0),
        1.0,
        &[],
    );
    assert_eq!(out.cmd, Twist2::new(0.0, 0.0));
}

/// The thesis's hard r_c (`s_c = 0`).
fn hard_r_c() -> ControllerParams {
    ControllerParams {
        s_c: 0.0,
        ..Default::default()
    }
}

#[test]
fn infeasible_problem_brakes_along_the_heading() {
    // Full speed towards a standing pedestrian 0.9 m ahead (r_c = 0.75): stopping before the
    // hard half-plane needs more than a_brake. With the thesis's hard r_c the QP is
    // infeasible, the emergency QP too, and the step brakes at a_brake (0.6 − 0.6·0.2).
    let mut c = Controller::new(hard_r_c()).unwrap();
    c.set_trajectory(straight(Vec2::new(0.25, 0.0), 8.0, 0.5));
    c.set_record_qp(true);
    let ped = Obstacle::new(9, Vec2::new(0.9, 0.0), Vec2::zeros(), 0.3);
    let out = c.step(
        3.0,
        Pose2::new(0.0, 0.0, 0.0),
        Twist2::new(0.6, 0.0),
        3.0,
        &[ped],
    );
    assert_eq!(
        out.status,
        StepStatus::Mpc(MpcOutcome::Infeasible),
        "{:?}",
        out.diagnostics.solver_status
    );
    assert!(
        (out.cmd.v - 0.48).abs() < 1e-12 && out.cmd.omega == 0.0 && out.diagnostics.emergency_brake,
        "{:?}",
        out.cmd
    );
    assert!(out.status.is_braking());
    // The same pedestrian 2 m ahead: solvable, and the solution meets every row.
    let mut c = Controller::new(hard_r_c()).unwrap();
    c.set_trajectory(straight(Vec2::new(0.25, 0.0), 8.0, 0.5));
    c.set_record_qp(true);
    let ped = Obstacle::new(9, Vec2::new(2.0, 0.0), Vec2::zeros(), 0.3);
    let out = c.step(
        3.0,
        Pose2::new(0.0, 0.0, 0.0),
        Twist2::new(0.6, 0.0),
        3.0,
        &[ped],
    );
    assert!(!out.status.is_braking(), "{:?}", out.status);
    assert!(out.diagnostics.active_pedestrian_rows > 0);
    let rec = out.diagnostics.qp.unwrap();
    assert!(check_solution(&rec.qp, &rec.z, 1e-6).is_empty());
}

#[test]
fn soft_r_c_solves_what_was_infeasible_and_brakes_harder() {
    // The infeasible case above with the default soft r_c: within a_max the QP needs a
    // virtual-box slack (stopping takes 0.6 m), so the emergency QP runs: it reports the
    // slack left (the unavoidable intrusion) and brakes at a_brake instead of the
    // fallback's a_max.
    let mut c = controller();
    c.set_record_qp(true);
    let p = c.params().clone();
    let ped = Obstacle::new(9, Vec2::new(0.9, 0.0), Vec2::zeros(), 0.3);
    let out = c.step(
        3.0,
        Pose2::new(0.0, 0.0, 0.0),
        Twist2::new(0.6, 0.0),
        3.0,
        &[ped],
    );
    assert_eq!(out.status, StepStatus::Mpc(MpcOutcome::Relaxed));
    let sigma = out.diagnostics.slack_virtual_box[0];
    assert_eq!(sigma.0, 9);
    // Stopping from 0.6 m/s at 0.12 m/s per step travels at least 0.24 m; the hard line is
    // at x = 0.15: about 0.09 m must give.
    assert!(sigma.1 > 0.05 && sigma.1 < 0.15, "σ = {}", sigma.1);
    assert!(out.diagnostics.emergency_brake);
    let dv = p.a_brake * p.tau;
    assert!((out.cmd.v - (0.6 - dv)).abs() < 1e-3, "{:?}", out.cmd);
    let rec = out.diagnostics.qp.unwrap();
    assert!(check_solution(&rec.qp, &rec.z, 1e-6).is_empty());
}

#[test]
fn pedestrian_inside_the_hard_margin_is_evaded() {
    // A pedestrian already inside r_c (0.6 m beside the chair, standing): the thesis's QP is
    // infeasible (the hard line through the chair's own position cannot be met after a step
    // of drift); soft r_c solves it and the chair moves away, the distance growing.
    let ped = Obstacle::new(4, Vec2::new(0.3, 0.6), Vec2::zeros(), 0.3);
    let mut hard = Controller::new(hard_r_c()).unwrap();
    hard.set_trajectory(straight(Vec2::new(0.25, 0.0), 8.0, 0.5));
    let out = hard.step(
        3.0,
        Pose2::new(0.0, 0.0, 0.0),
        Twist2::new(0.3, 0.0),
        3.0,
        &[ped],
    );
    let hard_brakes = out.status.is_braking();
    // The trajectory (along y = 0) passes 0.6 m from the pedestrian: inside r_c as well.
    let mut c = controller();
    let log = run(&mut c, Pose2::new(0.0, 0.0, 0.0), &[ped], 6.0, 0.01);
    let d0 = (ped.position - log[0].pose_at_step.position()).norm();
    assert!(d0 < 0.75, "starts inside r_c: {d0}");
    for l in &log {
        assert!(
            !l.out.status.is_braking(),
            "t = {}: {:?}",
            l.t,
            l.out.status
        );
    }
    let d_end = (ped.position - log.last().unwrap().pose.position()).norm();
    let d_min = log
        .iter()
        .map(|l| l.min_ped_distance)
        .fold(f64::INFINITY, f64::min);
    println!("inside r_c: hard r_c braking {hard_brakes}; distance {d0:.3} → {d_end:.3} m (least {d_min:.3})");
    assert!(hard_brakes, "the thesis's QP was expected infeasible here");
    assert!(d_end > 0.75, "still inside r_c after 6 s: {d_end}");
    assert!(d_min >= d0 - 0.02, "came closer: {d_min} < {d0}");
}

#[test]
fn replan_once_until_answered_then_cooldown() {
    let params = ControllerParams {
        replan_cooldown: 2.0,
        ..Default::default()
    };
    let mut c = Controller::new(params).unwrap();
    c.set_trajectory(straight(Vec2::new(0.25, 0.0), 8.0, 0.5));
    // 1.5 m off the reference: ε_tr > ε_max = 1.
    let off = Pose2::new(0.0, 1.5, 0.0);
    let tw = Twist2::new(0.0, 0.0);
    let r = c.step(0.0, off, tw, 0.0, &[]).replan_request.unwrap();
    assert_eq!(r.reason.as_str(), "tracking_error");
    assert!((r.tracking_error - 1.5).abs() < 1e-9);
    assert!(c.replan_pending());
    // Pending: no overlapping request.
    assert!(c.step(0.2, off, tw, 0.2, &[]).replan_request.is_none());
    // The planner answers with a trajectory from where the wheelchair is.
    c.replan_finished(Ok(straight(Vec2::new(0.25, 1.5), 7.0, 0.5)));
    assert!(!c.replan_pending());
    assert_eq!(
        c.trajectory().unwrap().first().position,
        Vec2::new(0.25, 1.5)
    );
    // Failure answer then still-large error: only after the cooldown.
    c.set_trajectory(straight(Vec2::new(0.25, 0.0), 8.0, 0.5));
    assert!(c.step(0.4, off, tw, 0.4, &[]).replan_request.is_none());
    assert!(c.step(2.0, off, tw, 2.0, &[]).replan_request.is_some());
    c.replan_finished(Err("no path".into()));
    assert!(c.trajectory().is_some());
    assert!(c.step(2.2, off, tw, 2.2, &[]).replan_request.is_none());
}

#[test]
fn goal_reached_stops_and_latches() {
    let mut c = controller();
    let goal = c.trajectory().unwrap().last().position;
    // C within xy_goal_tolerance of the goal (0.2 m off).
    let pose = Pose2::new(goal.x - 0.2, goal.y + 0.05, 0.0);
    let out = c.step(40.0, pose, Twist2::new(0.1, 0.0), 40.0, &[]);
    assert!(out.goal_reached);
    assert_eq!(out.status, StepStatus::GoalReached);
    assert!(out.cmd.v.abs() < 0.1 && out.cmd.omega == 0.0);
    let out = c.step(40.2, pose, Twist2::new(0.0, 0.0), 40.2, &[]);
    assert!(out.goal_reached && out.cmd == Twist2::new(0.0, 0.0));
}

#[test]
fn p_at_the_goal_is_not_arrival_the_chairs_centre_is() {
    // P at the goal with C ε = 0.25 m behind it, beyond xy_goal_tolerance (0.2 m here): not
    // reached at the end of the time law; C at the goal is.
    let mut c = Controller::new(ControllerParams {
        xy_goal_tolerance: 0.2,
        ..ControllerParams::default()
    })
    .unwrap();
    c.set_trajectory(straight(Vec2::new(0.25, 0.0), 5.0, 0.5));
    let goal = c.trajectory().unwrap().last().position;
    let p_at_goal = Pose2::new(goal.x - 0.25, goal.y, 0.0);
    let out = c.step(40.0, p_at_goal, Twist2::new(0.0, 0.0), 40.0, &[]);
    assert!(!out.goal_reached, "{:?}", out.status);
    let c_at_goal = Pose2::new(goal.x - 0.05, goal.y, 0.0);
    assert!(
        c.step(40.2, c_at_goal, Twist2::new(0.0, 0.0), 40.2, &[])
            .goal_reached
    );
}

#[test]
fn goal_waits_for_the_time_law() {
    // C already at the goal while the reference is still far behind it (t = 5 s of a 20 s
    // trajectory): no latch, the MPC runs. At the end of the time law it latches.
    let mut c = controller();
    let traj = c.trajectory().unwrap().clone();
    let goal = traj.last().position;
    let pose = Pose2::new(goal.x, goal.y, 0.0);
    let early = c.step(5.0, pose, Twist2::new(0.0, 0.0), 5.0, &[]);
    assert!(!early.goal_reached, "{:?}", early.status);
    assert!(matches!(early.status, StepStatus::Mpc(_)));
    // The reference within the tolerance of the goal (shortly before the end): latched.
    let t_near = (0..2000)
        .map(|k| k as f64 * 0.01)
        .find(|&t| (traj.sample(t).position - goal).norm() <= c.params().xy_goal_tolerance)
        .unwrap();
    assert!(t_near < traj.end_time());
    let out = c.step(t_near, pose, Twist2::new(0.0, 0.0), t_near, &[]);
    assert!(out.goal_reached, "{:?}", out.status);
    // Latched: stays reached.
    let out = c.step(t_near + 0.2, pose, Twist2::new(0.0, 0.0), t_near + 0.2, &[]);
    assert!(out.goal_reached);
}

#[test]
fn per_step_warnings_are_throttled_by_sim_time() {
    // A NaN obstacle on every one of 60 steps (12 s of sim time): "skipping 1 obstacle(s)" is
    // logged at t = 0, 5, 10 only, the later two with the count of those suppressed; every
    // step still reports the skip in its diagnostics.
    let nan = Obstacle::new(2, Vec2::new(f64::NAN, 0.0), Vec2::zeros(), 0.3);
    let mut skipped = 0;
    let mut lines = Vec::new();
    let mut c = controller();
    for k in 0..60 {
        let t = k as f64 * 0.2;
        let out = c.step(
            t,
            Pose2::new(0.0, 0.0, 0.0),
            Twist2::new(0.0, 0.0),
            t,
            &[nan],
        );
        skipped += out.diagnostics.skipped_obstacles;
        lines.extend(
            out.log
                .into_iter()
                .filter(|e| {
                    e.message
                        .contains("skipping 1 obstacle(s): obstacle 2: non-finite")
                })
                .map(|e| (t, e)),
        );
    }
    assert_eq!(skipped, 60);
    assert_eq!(lines.len(), 3, "{lines:?}");
    let times: Vec<f64> = lines.iter().map(|(t, _)| *t).collect();
    assert!(
        (times[1] - 5.0).abs() < 1e-9 && (times[2] - 10.0).abs() < 1e-9,
        "{times:?}"
    );
    assert_eq!(lines[0].1.level, folla_ros::core::Level::Warn);
    assert!(!lines[0].1.message.contains("more like it"));
    assert!(
        lines[1].1.message.contains("(24 more like it"),
        "{:?}",
        lines[1]
    );
    assert!(
        lines[2].1.message.contains("(24 more like it"),
        "{:?}",
        lines[2]
    );
}

#[test]
fn no_trajectory_brakes() {
    let mut c = Controller::new(ControllerParams::default()).unwrap();
    let out = c.step(0.0, Pose2::default(), Twist2::new(0.3, 0.1), 0.0, &[]);
    assert_eq!(out.status, StepStatus::NoTrajectory);
    assert!((out.cmd.v - 0.24).abs() < 1e-12);
}

#[test]
fn clarabel_structure_is_reused_from_tick_to_tick() {
    // Nobody around: the pattern (wheel, acceleration and slack rows) is the same every tick,
    // so one Clarabel solver is built and then only updated (the active-set solver builds
    // nothing: `solver_rebuilt` is a Clarabel figure).
    // One solve a tick (no re-linearisation), so that consecutive solves are consecutive
    // ticks.
    let mut c = Controller::new(ControllerParams {
        qp_solver: QpSolverKind::Clarabel,
        relinearizations: 0,
        ..Default::default()
    })
    .unwrap();
    c.set_trajectory(straight(Vec2::new(0.25, 0.0), 8.0, 0.5));
    let mut pose = Pose2::new(0.0, 0.0, 0.0);
    let mut rebuilt = 0;
    for k in 0..15 {
        let t = k as f64 * 0.2;
        let out = c.step(t, pose, Twist2::new(0.3, 0.0), t, &[]);
        assert!(!out.status.is_braking());
        rebuilt += usize::from(out.diagnostics.solver_rebuilt);
        pose.x += 0.06;
    }
    assert_eq!(rebuilt, 1, "rebuilt {rebuilt} times");
    // A pedestrian's rows change the pattern: a new solver, reused while the rows stay. Both
    // ticks predict from the measured velocity (no previous solution), so their rows match.
    let ped = Obstacle::new(1, Vec2::new(2.5, 0.3), Vec2::zeros(), 0.3);
    c.brake_without_state();
    let first = c.step(3.0, pose, Twist2::new(0.3, 0.0), 3.0, &[ped]);
    assert!(first.diagnostics.active_pedestrian_rows > 0);
    assert!(first.diagnostics.solver_rebuilt);
    // The same tick again from the same prediction (no previous solution): same rows.
    c.brake_without_state();
    let again = c.step(3.0, pose, Twist2::new(0.3, 0.0), 3.0, &[ped]);
    assert_eq!(
        again.diagnostics.active_pedestrian_rows,
        first.diagnostics.active_pedestrian_rows
    );
    assert!(!again.diagnostics.solver_rebuilt);
}

#[test]
fn params_yaml_file_loads() {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../params/mpc_controller.yaml"
    ))
    .unwrap();
    let v: serde_yaml_ng::Value = serde_yaml_ng::from_str(&text).unwrap();
    let inner = v["mpc_controller"]["ros__parameters"].clone();
    let p: ControllerParams = serde_yaml_ng::from_value(inner).unwrap();
    assert_eq!(p, ControllerParams::default());
}

fn hard_walls() -> ControllerParams {
    ControllerParams {
        s_w: 0.0,
        ..Default::default()
    }
}

/// One step of a chair at `y` (its centre C; the bottom wall's cells end at y = 0.05) heading
/// straight at the wall (yaw −π/2) at `v`, the trajectory running along the wall.
fn towards_the_wall(params: ControllerParams, y: f64, v: f64) -> folla_controller::StepOutput {
    let mut c = Controller::new(params).unwrap();
    let world = World::new([0.0, 0.0, 10.0, 4.0], vec![]).unwrap();
    c.set_world(&world, 0.05).unwrap();
    c.set_trajectory(straight(Vec2::new(5.25, y), 4.0, 0.5));
    c.set_record_qp(true);
    let pose = Pose2::new(5.0, y, -std::f64::consts::FRAC_PI_2);
    c.step(3.0, pose, Twist2::new(v, 0.0), 3.0, &[])
}

#[test]
fn soft_walls_solve_what_hard_walls_made_infeasible() {
    // C 0.1 m outside the contact-free distance (0.45 + half a cell diagonal from the cell
    // centres at y = 0.025), rushing at the wall at 0.6 m/s: stopping takes about 0.24 m, the
    // planes leave 0.05 m. Hard wall rows: infeasible (the emergency QP too), and the
    // fallback brakes along the heading at a_brake.
    let p = ControllerParams::default();
    let y = 0.025 + p.wheelchair_radius + 0.05 * std::f64::consts::FRAC_1_SQRT_2 + 0.1;
    let hard = towards_the_wall(hard_walls(), y, 0.6);
    assert_eq!(hard.status, StepStatus::Mpc(MpcOutcome::Infeasible));
    assert!(hard.diagnostics.active_wall_rows > 0);
    assert!((hard.cmd.v - (0.6 - p.a_brake * p.tau)).abs() < 1e-12 && hard.cmd.omega == 0.0);
    // Soft wall rows: the QP solves, reports how far the planes give, and the chair slows
    // down harder than the fallback (the acceleration slacks as well) or turns. s_w = 1e10:
    // at 1e11 and above Clarabel runs into its iteration limit on this instance (σ ≈ 0.2 m
    // on many rows) and the step brakes as before (ControllerParams::s_w).
    // The tick's first QP alone (no re-linearisation): what the soft rows make of it.
    let soft_w = ControllerParams {
        s_w: 1e10,
        relinearizations: 0,
        ..p.clone()
    };
    let soft = towards_the_wall(soft_w, y, 0.6);
    assert_eq!(soft.status, StepStatus::Mpc(MpcOutcome::Relaxed));
    let sigma = soft.diagnostics.slack_wall;
    assert!(sigma > 0.05 && sigma < 0.3, "σ_wall = {sigma}");
    println!("soft walls: σ_wall = {sigma:.4} m, cmd {:?}", soft.cmd);
    assert!(
        soft.cmd.v < hard.cmd.v - 0.02 || soft.cmd.omega.abs() > 0.1,
        "{:?}",
        soft.cmd
    );
    let rec = soft.diagnostics.qp.unwrap();
    assert!(check_solution(&rec.qp, &rec.z, 1e-6).is_empty());
    // The predicted stop: nearer the wall than the hard planes allow, but the motion into it
    // ends (the last predicted centre is no closer than the one before).
    let c = &soft.diagnostics.predicted_p;
    let n = c.len();
    assert!(c[n - 1].y >= c[n - 2].y - 1e-3, "{:?}", &c[n - 3..]);
}

#[test]
fn soft_walls_change_nothing_where_hard_walls_are_feasible() {
    // 0.5 m out at 0.3 m/s: the hard QP solves; the soft one (s_w = 1e12, like s_c) gives
    // the same command, σ = 0.
    let p = ControllerParams::default();
    let y = 0.025 + p.wheelchair_radius + 0.05 * std::f64::consts::FRAC_1_SQRT_2 + 0.5;
    let hard = towards_the_wall(hard_walls(), y, 0.3);
    let soft = towards_the_wall(ControllerParams { s_w: 1e12, ..p }, y, 0.3);
    assert!(!hard.status.is_braking(), "{:?}", hard.status);
    assert!(soft.diagnostics.active_wall_rows > 0);
    assert_eq!(soft.status, hard.status);
    assert!(soft.diagnostics.slack_wall < 1e-6);
    let (a, b) = (soft.cmd, hard.cmd);
    assert!(
        (a.v - b.v).abs() < 1e-6 && (a.omega - b.omega).abs() < 1e-6,
        "{a:?} vs {b:?}"
    );
}
