//! Closed loop in-process: the controller drives a unicycle integrated at 10 ms.

mod common;

use clarabel::algebra::CscMatrix;
use clarabel::solver::SolverStatus;
use common::*;
use folla_controller::qp::{check_solution, QpData, QpLayout, QpSolver, QpSolverKind, RowBuilder};
use folla_controller::{Controller, ControllerParams, MpcOutcome, StepStatus};
use folla_types::{Obstacle, Pose2, Trajectory, Vec2, World};

/// How far a step's QP solution may miss a row (row units, metres): the active-set solver's
/// checked solutions 1e-6; Clarabel's Solved 1e-4, since its feasibility tolerance is relative
/// to the data's scale, which the exact penalties (1e12) make large; a reduced-accuracy
/// AlmostSolved within the controller's 1e-3 gate.
fn row_tolerance(l: &Logged) -> f64 {
    let d = &l.out.diagnostics;
    match (d.qp.as_ref().map(|r| r.status), d.qp_solver) {
        (Some(SolverStatus::Solved), Some(QpSolverKind::ActiveSet)) | (None, _) => 1e-6,
        (Some(SolverStatus::Solved), _) => 1e-4,
        (Some(_), _) => 1e-3,
    }
}

fn check_every_solution(log: &[Logged], params: &ControllerParams) {
    let w_max = params.wheel_speed_max();
    // The chair's own accelerations, command to command: within a_max and α_max, except on a
    // step that says it brakes in an emergency (and then only braking harder). The rows are
    // in units of τ·v and τ·ε·ω, so the solve's row tolerance (1e-6 for Solved, 1e-3 for a
    // reduced-accuracy AlmostSolved, as below) is that over τ and τ·ε in v and ω.
    for w in log.windows(2) {
        let (a, b) = (&w[0].out.cmd, &w[1].out.cmd);
        let dv = b.v - a.v;
        let dw = (b.omega - a.omega).abs();
        let row_tol = row_tolerance(&w[1]);
        let (tol, tol_w) = (
            row_tol / params.tau,
            row_tol / (params.tau * params.epsilon),
        );
        assert!(
            dw <= params.alpha_max * params.tau + tol_w,
            "t = {}: Δω = {dw} > α_max τ",
            w[1].t
        );
        if w[1].out.diagnostics.emergency_brake && dv.abs() > params.a_max * params.tau + tol {
            assert!(
                dv.abs() <= params.a_brake * params.tau + tol && dv * a.v <= 0.0,
                "t = {}: emergency Δv = {dv} from v = {} ({:?})",
                w[1].t,
                a.v,
                w[1].out.status
            );
        } else {
            assert!(
                dv.abs() <= params.a_max * params.tau + tol,
                "t = {}: Δv = {dv} > a_max τ",
                w[1].t
            );
        }
    }
    for l in log {
        let ws = wheel_speed(&l.out.cmd, params);
        assert!(
            ws <= w_max * (1.0 + 1e-6),
            "t = {}: wheel speed {ws} > {w_max}",
            l.t
        );
        if let StepStatus::Mpc(MpcOutcome::Solved | MpcOutcome::Relaxed) = l.out.status {
            let rec = l.out.diagnostics.qp.as_ref().expect("recording is on");
            let bad = check_solution(&rec.qp, &rec.z, row_tolerance(l));
            assert!(bad.is_empty(), "t = {}: violated rows {bad:?}", l.t);
        }
    }
}

/// Largest |P − P_ref| over [from, to]: the reference as the controller tracks it, which near
/// the goal is the trajectory shifted so that C arrives (folla_controller::arrival); before
/// that shift begins it is the trajectory's own point, checked too.
fn steady_error(
    log: &[Logged],
    traj: &Trajectory,
    params: &ControllerParams,
    from: f64,
    to: f64,
) -> f64 {
    log.iter()
        .filter(|l| l.t >= from && l.t <= to)
        .map(|l| {
            let reference = l.out.diagnostics.reference.expect("a tracked step");
            let planned = traj.sample(l.t).position;
            if (planned - traj.last().position).norm() > params.arrival_blend {
                assert_eq!(reference, planned, "t = {}: shifted before the blend", l.t);
            }
            (p_of(&l.pose_at_step, params) - reference).norm()
        })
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

/// What the position rows cannot see of the centre's distance, m (see the corridor test).
const LINEARISATION_ALLOWANCE: f64 = 0.06;

/// One head-on corridor pass: (least centre distance to the pedestrian, largest σ reported,
/// least wall clearance, whether a step braked on an infeasible QP before that clearance,
/// most wall rows of a step).
fn corridor_pass(params: &ControllerParams, ped_start: Vec2) -> (f64, f64, f64, bool, usize) {
    let mut c = Controller::new(params.clone()).unwrap();
    c.set_record_qp(true);
    let world = World::new([0.0, -1.5, 12.0, 1.5], vec![]).unwrap();
    c.set_world(&world, 0.05).unwrap();
    let traj = straight(Vec2::new(0.75, 0.0), 9.0, 0.5);
    let t_end = traj.end_time();
    c.set_trajectory(traj);
    let ped = Obstacle::new(3, ped_start, Vec2::new(-0.3, 0.0), 0.3);
    let log = run(
        &mut c,
        Pose2::new(0.5, 0.0, 0.0),
        &[ped],
        t_end + 10.0,
        0.01,
    );
    check_every_solution(&log, params);
    let min_d = log
        .iter()
        .map(|l| l.min_ped_distance)
        .fold(f64::INFINITY, f64::min);
    let sigma = log
        .iter()
        .flat_map(|l| l.out.diagnostics.slack_virtual_box.iter().map(|s| s.1))
        .fold(0.0, f64::max);
    let (mut min_wall, mut infeasible_before, mut infeasible) = (f64::INFINITY, false, false);
    for l in &log {
        infeasible |= l.out.status == StepStatus::Mpc(MpcOutcome::Infeasible);
        let clearance = world.clearance(l.pose.position());
        if clearance < min_wall {
            (min_wall, infeasible_before) = (clearance, infeasible);
        }
    }
    let walls = log
        .iter()
        .map(|l| l.out.diagnostics.active_wall_rows)
        .max()
        .unwrap_or(0);
    (min_d, sigma, min_wall, infeasible_before, walls)
}

#[test]
fn head_on_in_a_corridor_touches_neither_walls_nor_r_c_unless_told() {
    // Which passes of this head-on meeting end below r_c or against a wall is chaotic: a few
    // centimetres of the pedestrian's start, or rounding-level differences between the two QP
    // solvers, decide it. So the pass is run from 15 starts around (9, 0.2), and each must
    // keep what the controller promises: r_c given up by no more than the virtual-box slack σ
    // its QPs reported (soft r_c) plus what the rows cannot see, the centre's offset error
    // ε |θ − θ̂| from the predicted heading (ε = 0.25 m: 5 cm at 0.2 rad) and the dip of the
    // distance between two ticks (under 1 cm), and the walls kept unless an
    // infeasible QP made it brake blindly first (hard walls, ControllerParams::s_w).
    let params = ControllerParams::default();
    let (mut walls_seen, mut contacts) = (0, 0);
    for dx in [-0.1, -0.05, 0.0, 0.05, 0.1] {
        for dy in [-0.05, 0.0, 0.05] {
            let start = Vec2::new(9.0 + dx, 0.2 + dy);
            let (min_d, sigma, min_wall, braked, walls) = corridor_pass(&params, start);
            println!(
                "corridor from {start:?}: min ped distance {min_d:.3} m (σ ≤ {sigma:.3} m), \
                 min wall clearance {min_wall:.3} m{}",
                if braked {
                    " after an infeasible QP"
                } else {
                    ""
                }
            );
            walls_seen = walls_seen.max(walls);
            assert!(
                min_d >= 0.75 - sigma - LINEARISATION_ALLOWANCE,
                "from {start:?}: min centre distance {min_d} with σ ≤ {sigma}"
            );
            let contact = min_wall < params.wheelchair_radius - 1e-3;
            contacts += usize::from(contact);
            assert!(
                !contact || braked,
                "from {start:?}: wall clearance {min_wall} without an infeasible QP"
            );
        }
    }
    println!("corridor: {contacts} of 15 passes touched a wall after an infeasible QP");
    assert!(walls_seen > 0, "no wall constraint was ever active");
}

/// The thesis's QP of a recorded instance: the virtual-box slacks σ removed (hard r_c).
fn without_virtual_box_slacks(qp: &QpData) -> QpData {
    let l = qp.layout;
    let n_sigma = l.virtual_box_slacks;
    let sigma = l.slack_c(0)..l.slack_c(0) + n_sigma;
    let remap = |c: usize| if c >= sigma.end { c - n_sigma } else { c };
    let mut rows: Vec<Vec<(usize, f64)>> = vec![Vec::new(); qp.a.m];
    for c in 0..qp.a.n {
        for k in qp.a.colptr[c]..qp.a.colptr[c + 1] {
            rows[qp.a.rowval[k]].push((c, qp.a.nzval[k]));
        }
    }
    let mut rb = RowBuilder::default();
    for (r, coefs) in rows.iter().enumerate() {
        let kept: Vec<(usize, f64)> = coefs
            .iter()
            .filter(|(c, _)| !sigma.contains(c))
            .map(|&(c, v)| (remap(c), v))
            .collect();
        if kept.is_empty() {
            continue; // the bound −σ ≤ 0
        }
        rb.push(qp.kinds[r], &kept, qp.b[r]);
    }
    let n = qp.p.n - n_sigma;
    let (mut colptr, mut rowval, mut nzval) = (vec![0], Vec::new(), Vec::new());
    for c in (0..qp.p.n).filter(|c| !sigma.contains(c)) {
        for k in qp.p.colptr[c]..qp.p.colptr[c + 1] {
            rowval.push(remap(qp.p.rowval[k]));
            nzval.push(qp.p.nzval[k]);
        }
        colptr.push(rowval.len());
    }
    let q: Vec<f64> = (0..qp.q.len())
        .filter(|c| !sigma.contains(c))
        .map(|c| qp.q[c])
        .collect();
    let layout = QpLayout {
        virtual_box_slacks: 0,
        ..l
    };
    rb.finish(
        layout,
        qp.scales,
        qp.tau,
        CscMatrix::new(n, n, colptr, rowval, nzval),
        q,
    )
}

#[test]
fn soft_r_c_changes_nothing_where_the_thesis_qp_is_feasible() {
    // Every QP of the crossing run solved again without the virtual-box slacks (the thesis's
    // hard r_c): wherever that one solves, the soft QP's solution is the same (the exact
    // penalty leaves the optimum alone) and its σ are zero.
    let params = ControllerParams::default();
    let mut c = Controller::new(params.clone()).unwrap();
    c.set_record_qp(true);
    let traj = straight(Vec2::new(0.25, 0.0), 8.0, 0.5);
    let t_end = traj.end_time();
    c.set_trajectory(traj);
    let ped = Obstacle::new(7, Vec2::new(4.0, -3.4), Vec2::new(0.0, 0.4), 0.3);
    let log = run(&mut c, Pose2::new(0.0, 0.0, 0.0), &[ped], t_end + 8.0, 0.01);
    let mut solver = QpSolver::new(params.max_iterations);
    let (mut compared, mut with_slack, mut worst) = (0, 0, 0.0f64);
    for l in &log {
        let Some(rec) = &l.out.diagnostics.qp else {
            continue;
        };
        if rec.qp.layout.virtual_box_slacks == 0 || rec.status != SolverStatus::Solved {
            continue;
        }
        let hard = without_virtual_box_slacks(&rec.qp);
        let sol = solver.solve(&hard).unwrap();
        if sol.status != SolverStatus::Solved {
            continue;
        }
        let n2 = 2 * rec.qp.layout.horizon;
        let d = rec.z[..n2]
            .iter()
            .zip(&sol.y[..n2])
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        let usl = (0..rec.qp.layout.ped_slots)
            .map(|j| rec.qp.slack_personal_space(&rec.z, j))
            .fold(0.0, f64::max);
        if usl < 1e-4 {
            worst = worst.max(d);
        } else {
            // s_p = 1e9 with the personal-space slack in use: the objective (~1e8) is
            // determined to the solvers' relative gap and the positions only to ~mm; compare
            // what is determined, objective and slacks (to 1e-6 relative; 1.9e-7 seen between
            // the active-set solver and Clarabel's default tolerances).
            let (js, jh) = (rec.qp.objective(&rec.z), hard.objective(&sol.y));
            assert!((js - jh).abs() <= 1e-6 * js.abs().max(1.0), "{js} vs {jh}");
            for j in 0..rec.qp.layout.ped_slots {
                let a = rec.qp.slack_personal_space(&rec.z, j);
                let b = hard.slack_personal_space(&sol.y, j);
                assert!((a - b).abs() < 1e-4, "t = {}: u_sl {a} vs {b}", l.t);
            }
            with_slack += 1;
        }
        let k = rec.qp.layout.slack_c(0);
        for &t_c in &rec.z[k..k + rec.qp.layout.virtual_box_slacks] {
            assert!(t_c / rec.qp.scales.c < 1e-6, "t = {}: σ = {t_c}", l.t);
        }
        compared += 1;
    }
    println!(
        "soft vs hard r_c: {compared} QPs compared ({with_slack} with the personal-space slack \
         in use: objective and slacks), positions agree to {worst:.2e} m"
    );
    assert!(
        compared - with_slack > 10,
        "only {compared} QPs with pedestrian rows compared"
    );
    assert!(worst < 1e-5, "positions differ by {worst} m");
}

/// The chair drives 6 m to its goal and waits there; a person then walks at `speed` straight
/// through the goal, coming from the direction of `from` (relative to the goal). Returns the
/// least centre distance after arrival and how far C ends from the goal.
fn walked_into_at_the_goal(params: &ControllerParams, from: Vec2, speed: f64) -> (f64, f64) {
    let mut c = Controller::new(params.clone()).unwrap();
    c.set_record_qp(true);
    let traj = straight(Vec2::new(0.25, 0.0), 6.0, 0.5);
    // The trajectory's last point: where C, not P, arrives.
    let goal = traj.last().position;
    // The person reaches the goal at t = 30 s, long after the chair (about 15 s).
    let v = -from.normalize() * speed;
    let ped = Obstacle::new(9, goal - v * 30.0, v, 0.3);
    c.set_trajectory(traj);
    let log = run_through(&mut c, Pose2::new(0.0, 0.0, 0.0), &[ped], 60.0, 0.01);
    check_every_solution(&log, params);
    let arrived = log
        .iter()
        .find(|l| l.out.goal_reached)
        .map(|l| l.t)
        .expect("the goal is reached before the person comes");
    assert!(arrived < 25.0, "arrived at {arrived}");
    let min_d = log
        .iter()
        .filter(|l| l.t >= arrived)
        .map(|l| l.min_ped_distance)
        .fold(f64::INFINITY, f64::min);
    let end = log.last().unwrap();
    assert!(end.out.goal_reached, "still at the goal at the end");
    (min_d, (end.pose.position() - goal).norm())
}

#[test]
fn a_waiting_chair_gives_way_to_someone_walking_into_it() {
    let params = ControllerParams::default();
    let r_c = params.wheelchair_radius + 0.3;
    // From sixteen directions (off the axes, so that no case is symmetric), at a stroll, a
    // walk and a brisk walk. Faster walkers (1.2 m/s) are a known limit: the chair, at
    // v_max = 0.6 m/s and a_max = 0.3 m/s², cannot always get out of the way in time.
    let mut worst = f64::INFINITY;
    for k in 0..16 {
        let a = f64::from(k) * std::f64::consts::PI / 8.0 + 0.1;
        let from = Vec2::new(a.cos(), a.sin()) * 6.0;
        for speed in [0.5, 0.8, 1.0] {
            let (min_d, back) = walked_into_at_the_goal(&params, from, speed);
            worst = worst.min(min_d);
            // What the controller promises (as in the corridor test): r_c, less what its
            // rows, linearised at predicted headings, cannot see.
            assert!(
                min_d >= r_c - LINEARISATION_ALLOWANCE,
                "from {from:?} at {speed} m/s: least distance {min_d} < r_c {r_c}"
            );
            // Once the person has passed, it is back where it waited.
            assert!(
                back <= params.xy_goal_tolerance,
                "from {from:?} at {speed} m/s: {back} m off at the end"
            );
        }
    }
    println!("48 walkers into the waiting chair: least distance {worst:.3} m");
    // Without yielding the same people walk into it.
    let standing = ControllerParams {
        yield_at_goal: false,
        ..params.clone()
    };
    let (min_d, _) = walked_into_at_the_goal(&standing, Vec2::new(6.0, 0.0), 0.5);
    assert!(
        min_d < r_c - LINEARISATION_ALLOWANCE,
        "standing still, least distance {min_d}"
    );
}
