//! Closed loop in-process: the controller drives a unicycle integrated at 10 ms.

mod common;

use clarabel::solver::SolverStatus;
use common::*;
use folla_controller::qp::check_solution;
use folla_controller::{Controller, ControllerParams, MpcOutcome, StepStatus};
use folla_types::{Obstacle, Pose2, Trajectory, Vec2, World};

fn check_every_solution(log: &[Logged], params: &ControllerParams) {
    let w_max = params.wheel_speed_max();
    for l in log {
        let ws = wheel_speed(&l.out.cmd, params);
        assert!(
            ws <= w_max * (1.0 + 1e-6),
            "t = {}: wheel speed {ws} > {w_max}",
            l.t
        );
        if let StepStatus::Mpc(MpcOutcome::Solved | MpcOutcome::Relaxed) = l.out.status {
            let rec = l.out.diagnostics.qp.as_ref().expect("recording is on");
            // Full accuracy 1e-6; a reduced-accuracy AlmostSolved within its 1e-3 gate.
            let tol = if rec.status == SolverStatus::Solved {
                1e-6
            } else {
                1e-3
            };
            let bad = check_solution(&rec.qp, &rec.z, tol);
            assert!(bad.is_empty(), "t = {}: violated rows {bad:?}", l.t);
        }
    }
}

fn steady_error(
    log: &[Logged],
    traj: &Trajectory,
    params: &ControllerParams,
    from: f64,
    to: f64,
) -> f64 {
    log.iter()
        .filter(|l| l.t >= from && l.t <= to)
        .map(|l| (p_of(&l.pose_at_step, params) - traj.sample(l.t).position).norm())
        .fold(0.0, f64::max)
}

#[test]
fn straight_line_tracked_within_5cm() {
    let params = ControllerParams::default();
    let mut c = Controller::new(params.clone()).unwrap();
    c.set_record_qp(true);
    let traj = straight(Vec2::new(0.25, 0.0), 8.0, 0.5);
    let t_end = traj.end_time();
    c.set_trajectory(traj.clone());
    let log = run(&mut c, Pose2::new(0.0, 0.0, 0.0), &[], t_end + 3.0, 0.01);
    check_every_solution(&log, &params);
    assert!(log
        .iter()
        .all(|l| !l.out.status.is_braking() || l.out.goal_reached));
    let e = steady_error(&log, &traj, &params, 3.0, t_end - 3.0);
    println!("straight: steady-state tracking error {e:.4} m");
    assert!(e < 0.05, "steady-state error {e}");
    assert!(log.last().unwrap().out.goal_reached, "goal not reached");
}

#[test]
fn curved_trajectory_tracked_within_5cm() {
    let params = ControllerParams::default();
    let mut c = Controller::new(params.clone()).unwrap();
    c.set_record_qp(true);
    // Radius 2 m at 0.4 m/s, a quarter circle and more.
    let traj = arc(Vec2::new(0.25, 0.0), 2.0, 5.0, 0.4);
    let t_end = traj.end_time();
    c.set_trajectory(traj.clone());
    let log = run(&mut c, Pose2::new(0.0, 0.0, 0.0), &[], t_end + 3.0, 0.01);
    check_every_solution(&log, &params);
    let e = steady_error(&log, &traj, &params, 4.0, t_end - 3.0);
    println!("arc: steady-state tracking error {e:.4} m");
    assert!(e < 0.05, "steady-state error {e}");
}

#[test]
fn pedestrian_crossing_ahead_keeps_r_c() {
    let params = ControllerParams::default();
    let mut c = Controller::new(params.clone()).unwrap();
    c.set_record_qp(true);
    let traj = straight(Vec2::new(0.25, 0.0), 8.0, 0.5);
    let t_end = traj.end_time();
    c.set_trajectory(traj);
    // Without avoidance the two would meet at x ≈ 4 around t ≈ 8.5 s.
    let ped = Obstacle::new(7, Vec2::new(4.0, -3.4), Vec2::new(0.0, 0.4), 0.3);
    let log = run(&mut c, Pose2::new(0.0, 0.0, 0.0), &[ped], t_end + 8.0, 0.01);
    check_every_solution(&log, &params);
    let min_d = log
        .iter()
        .map(|l| l.min_ped_distance)
        .fold(f64::INFINITY, f64::min);
    let constrained = log
        .iter()
        .filter(|l| l.out.diagnostics.active_pedestrian_rows > 0)
        .count();
    println!("crossing: min centre distance {min_d:.3} m, {constrained} constrained steps");
    assert!(
        constrained > 0,
        "the pedestrian never produced a constraint"
    );
    assert!(min_d >= 0.75, "min centre distance {min_d} < r_c");
    assert!(log.last().unwrap().out.goal_reached, "goal not reached");
}

#[test]
fn head_on_in_a_corridor_never_touches_the_walls() {
    let params = ControllerParams::default();
    let mut c = Controller::new(params.clone()).unwrap();
    c.set_record_qp(true);
    let world = World::new([0.0, -1.5, 12.0, 1.5], vec![]).unwrap();
    c.set_world(&world, 0.05).unwrap();
    let traj = straight(Vec2::new(0.75, 0.0), 9.0, 0.5);
    let t_end = traj.end_time();
    c.set_trajectory(traj);
    let ped = Obstacle::new(3, Vec2::new(9.0, 0.2), Vec2::new(-0.3, 0.0), 0.3);
    let log = run(
        &mut c,
        Pose2::new(0.5, 0.0, 0.0),
        &[ped],
        t_end + 10.0,
        0.01,
    );
    check_every_solution(&log, &params);
    let min_wall = log
        .iter()
        .map(|l| world.clearance(l.pose.position()))
        .fold(f64::INFINITY, f64::min);
    let min_d = log
        .iter()
        .map(|l| l.min_ped_distance)
        .fold(f64::INFINITY, f64::min);
    let walls = log
        .iter()
        .map(|l| l.out.diagnostics.active_wall_rows)
        .max()
        .unwrap_or(0);
    println!("corridor: min wall clearance {min_wall:.3} m, min ped distance {min_d:.3} m");
    assert!(walls > 0, "no wall constraint was ever active");
    assert!(
        min_wall >= params.wheelchair_radius - 1e-3,
        "wall clearance {min_wall}"
    );
    assert!(min_d >= 0.75, "min centre distance {min_d}");
}
