//! Bad input, the braking fallback, replanning and the goal.

mod common;

use common::*;
use folla_controller::qp::check_solution;
use folla_controller::{Controller, ControllerError, ControllerParams, MpcOutcome, StepStatus};
use folla_types::{Obstacle, Pose2, TrajectoryPoint, Twist2, Vec2};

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
    assert_eq!(out.cmd.omega, 0.0);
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

#[test]
fn infeasible_problem_brakes_along_the_heading() {
    // Full speed towards a standing pedestrian 0.9 m ahead (r_c = 0.75): stopping before the
    // hard half-plane needs more than a_max + a_sl_max.
    let mut c = Controller::new(ControllerParams::default()).unwrap();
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
        (out.cmd.v - 0.54).abs() < 1e-12 && out.cmd.omega == 0.0,
        "{:?}",
        out.cmd
    );
    assert!(out.status.is_braking());
    // The same pedestrian 2 m ahead: solvable, and the solution meets every row.
    let mut c = Controller::new(ControllerParams::default()).unwrap();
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
    // P at the goal: pose 0.25 m behind it.
    let pose = Pose2::new(goal.x - 0.25, goal.y + 0.05, 0.0);
    let out = c.step(40.0, pose, Twist2::new(0.1, 0.0), 40.0, &[]);
    assert!(out.goal_reached);
    assert_eq!(out.status, StepStatus::GoalReached);
    assert!(out.cmd.v.abs() < 0.1 && out.cmd.omega == 0.0);
    let out = c.step(40.2, pose, Twist2::new(0.0, 0.0), 40.2, &[]);
    assert!(out.goal_reached && out.cmd == Twist2::new(0.0, 0.0));
}

#[test]
fn no_trajectory_brakes() {
    let mut c = Controller::new(ControllerParams::default()).unwrap();
    let out = c.step(0.0, Pose2::default(), Twist2::new(0.3, 0.1), 0.0, &[]);
    assert_eq!(out.status, StepStatus::NoTrajectory);
    assert!((out.cmd.v - 0.24).abs() < 1e-12);
}

#[test]
fn qp_structure_is_reused_from_tick_to_tick() {
    let mut c = controller();
    let ped = Obstacle::new(1, Vec2::new(2.5, 0.3), Vec2::new(-0.1, 0.0), 0.3);
    let mut pose = Pose2::new(0.0, 0.0, 0.0);
    let mut rebuilt = 0;
    for k in 0..15 {
        let t = k as f64 * 0.2;
        let out = c.step(t, pose, Twist2::new(0.3, 0.0), t, &[ped]);
        rebuilt += usize::from(out.diagnostics.solver_rebuilt);
        pose.x += 0.06;
    }
    // Shapes: (no pedestrian rows) and (1 slot): at most two builds in 15 ticks.
    assert!(rebuilt <= 2, "rebuilt {rebuilt} times");
}

#[test]
fn params_yaml_file_loads() {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../params/mpc_controller.yaml"
    ))
    .unwrap();
    let v: serde_yaml::Value = serde_yaml::from_str(&text).unwrap();
    let inner = v["mpc_controller"]["ros__parameters"].clone();
    let p: ControllerParams = serde_yaml::from_value(inner).unwrap();
    assert_eq!(p, ControllerParams::default());
}
