//! The active-set QP solver against Clarabel on QPs recorded from closed loops with
//! pedestrians and walls: each QP the active-set solver answered (warm-started, as in the
//! controller) is solved again by Clarabel, and the two must have the same active set and the
//! same solution to 1e-6 in physical units (metres of P position; u_sl; σ in metres; Δv_sl in
//! m/s). A difference counts as explained only when Clarabel at tolerances 1e-12 agrees with
//! the active-set solution in the same sense (the default Clarabel stops at a relative gap of
//! 1e-8, which on objectives of 1e2–1e8 leaves more than 1e-6 m undetermined).

mod common;
#[path = "../benches/scene/room_crowd.rs"]
mod room_crowd;

use clarabel::solver::SolverStatus;
use common::*;
use folla_controller::qp::active_set::{
    ActiveSetSettings, ActiveSetSolver, ActiveSetStatus, WarmStart,
};
use folla_controller::qp::warm_start::WarmStartMode;
use folla_controller::qp::{MpcQpSolver, QpData, QpRole, QpSolver, QpSolverKind, RowKind};
use folla_controller::{Controller, ControllerParams, MpcOutcome, StepStatus};
use folla_types::{Obstacle, Pose2, Trajectory, Vec2, World};
use nalgebra::{DMatrix, DVector};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use room_crowd::{crowd, trajectory};

/// Agreement threshold in physical units.
const TOL: f64 = 1e-6;
/// A row is active when its physical slack is at most this.
const ACTIVE: f64 = 1e-6;

struct Scenario {
    name: String,
    world: Option<World>,
    trajectory: Trajectory,
    start: Pose2,
    pedestrians: Vec<Obstacle>,
    duration: f64,
}

/// The bench's room: 14 × 8 m, a straight run at y = 4 through a crowd walking across it.
fn room_crowd(n: usize) -> Scenario {
    let pedestrians = crowd(n);
    Scenario {
        name: format!("room/{n}"),
        world: Some(World::new([0.0, 0.0, 14.0, 8.0], vec![]).unwrap()),
        trajectory: trajectory(),
        start: Pose2::new(0.5, 4.0, 0.0),
        pedestrians,
        duration: 30.0,
    }
}

/// Seeded random walkers around a straight 9 m run in a 12 × 6 m room.
fn random_crowd(seed: u64, n: usize) -> Scenario {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let pedestrians = (0..n)
        .map(|j| {
            let p = Vec2::new(rng.gen_range(2.0..11.0), rng.gen_range(0.8..5.2));
            let v = Vec2::new(rng.gen_range(-0.4..0.4), rng.gen_range(-0.3..0.3));
            Obstacle::new(100 + j as u32, p, v, rng.gen_range(0.2..0.35))
        })
        .collect();
    Scenario {
        name: format!("random/{seed}"),
        world: Some(World::new([0.0, 0.0, 12.0, 6.0], vec![]).unwrap()),
        trajectory: straight(Vec2::new(0.75, 3.0), 9.0, 0.5),
        start: Pose2::new(0.5, 3.0, 0.0),
        pedestrians,
        duration: 25.0,
    }
}

/// A scenario's closed loop with every QP recorded.
fn recorded_run(s: &Scenario, params: &ControllerParams) -> Vec<Logged> {
    let mut c = Controller::new(params.clone()).unwrap();
    c.set_record_qp(true);
    if let Some(w) = &s.world {
        c.set_world(w, 0.05).unwrap();
    }
    c.set_trajectory(s.trajectory.clone());
    run(&mut c, s.start, &s.pedestrians, s.duration, 0.01)
}

fn scenarios() -> Vec<Scenario> {
    let mut s = vec![
        Scenario {
            name: "crossing".into(),
            world: None,
            trajectory: straight(Vec2::new(0.25, 0.0), 8.0, 0.5),
            start: Pose2::new(0.0, 0.0, 0.0),
            pedestrians: vec![Obstacle::new(
                7,
                Vec2::new(4.0, -3.4),
                Vec2::new(0.0, 0.4),
                0.3,
            )],
            duration: 30.0,
        },
        Scenario {
            name: "corridor".into(),
            world: Some(World::new([0.0, -1.5, 12.0, 1.5], vec![]).unwrap()),
            trajectory: straight(Vec2::new(0.75, 0.0), 9.0, 0.5),
            start: Pose2::new(0.5, 0.0, 0.0),
            pedestrians: vec![Obstacle::new(
                3,
                Vec2::new(9.0, 0.2),
                Vec2::new(-0.3, 0.0),
                0.3,
            )],
            duration: 30.0,
        },
    ];
    s.extend([5, 10, 20, 40].map(room_crowd));
    s.extend((1..=3).map(|seed| random_crowd(seed, 12)));
    s
}

/// `b − A y` of every row in physical units: slack-bound rows divided by their slack's scale.
fn physical_slacks(qp: &QpData, y: &[f64]) -> Vec<f64> {
    let ay = qp.a_times(y);
    let l = qp.layout;
    let mut scale = vec![1.0; qp.a.m];
    for c in 0..qp.a.n {
        let s = if c >= l.slack_p(0) && c < l.slack_c(0) {
            qp.scales.p
        } else if c >= l.slack_c(0) && c < l.slack_w(0) {
            qp.scales.c
        } else if c >= l.slack_w(0) && c < l.slack_a(0) {
            qp.scales.w
        } else if c >= l.slack_a(0) {
            qp.scales.a
        } else {
            continue;
        };
        for k in qp.a.colptr[c]..qp.a.colptr[c + 1] {
            let r = qp.a.rowval[k];
            if qp.kinds[r] == RowKind::SlackBound {
                scale[r] = s * qp.a.nzval[k].abs();
            }
        }
    }
    (0..qp.a.m).map(|r| (qp.b[r] - ay[r]) / scale[r]).collect()
}

/// Positions (m) and slacks in physical units: u_sl, σ (m), Δv_sl (m/s).
fn physical(qp: &QpData, y: &[f64]) -> Vec<f64> {
    let l = qp.layout;
    let mut out: Vec<f64> = y[..2 * l.horizon].to_vec();
    out.extend((0..l.ped_slots).map(|j| y[l.slack_p(j)] / qp.scales.p));
    out.extend((0..l.virtual_box_slacks).map(|k| y[l.slack_c(k)] / qp.scales.c));
    out.extend((0..l.wall_slacks).map(|k| y[l.slack_w(k)] / qp.scales.w));
    out.extend((0..2).map(|a| y[l.slack_a(a)] / qp.scales.a));
    out
}

/// How two solutions of one QP compare.
#[derive(Debug, Clone, Copy)]
struct Comparison {
    /// Largest difference of positions and physical slacks.
    max_diff: f64,
    /// Rows active in exactly one of the two.
    active_mismatch: usize,
}

impl Comparison {
    fn of(qp: &QpData, a: &[f64], b: &[f64]) -> Self {
        let max_diff = physical(qp, a)
            .iter()
            .zip(physical(qp, b))
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max);
        let (sa, sb) = (physical_slacks(qp, a), physical_slacks(qp, b));
        let active_mismatch = sa
            .iter()
            .zip(&sb)
            .filter(|(x, y)| (**x <= ACTIVE) != (**y <= ACTIVE))
            .count();
        Self {
            max_diff,
            active_mismatch,
        }
    }

    fn agrees(&self) -> bool {
        self.max_diff <= TOL && self.active_mismatch == 0
    }
}

/// An independent optimality certificate for the active-set solution: the equality QP on its
/// final rows (the working set, plus the σ ≥ 0 bounds of the working soft rows; the saturated
/// soft rows keep their σ free) solved as one dense KKT system by LU, then checked for every
/// KKT condition: primal feasibility of all rows within 1e-9 and dual feasibility of the
/// multipliers (`z ≥ 0`, including the folded bounds' `q_σ − k z ≥ 0`) within 1e-9 of the
/// largest. A point passing this is the QP's optimum up to rounding (convex QP: KKT is
/// sufficient), computed without the solver's own factorisations.
fn kkt_certificate(qp: &QpData, start: &WarmStart) -> Option<Vec<f64>> {
    let (n, m) = (qp.a.n, qp.a.m);
    let mut dense_a = DMatrix::<f64>::zeros(m, n);
    for c in 0..n {
        for k in qp.a.colptr[c]..qp.a.colptr[c + 1] {
            dense_a[(qp.a.rowval[k], c)] = qp.a.nzval[k];
        }
    }
    // Soft rows' σ columns and their bound rows, found as in the solver (single −1 entry, b = 0).
    let single_bound = |r: usize| {
        let nz: Vec<usize> = (0..n).filter(|&c| dense_a[(r, c)] != 0.0).collect();
        (nz.len() == 1 && dense_a[(r, nz[0])] < 0.0 && qp.b[r] == 0.0).then(|| nz[0])
    };
    // σ ≥ 0 holds with equality for every soft row except the saturated ones.
    let mut rows: Vec<usize> = start.active.clone();
    for b in 0..m {
        let Some(c) = single_bound(b) else { continue };
        let saturated = start
            .saturated
            .iter()
            .any(|&r| r != b && dense_a[(r, c)] != 0.0);
        if qp.q[c] > 0.0 && !saturated {
            rows.push(b);
        }
    }
    rows.extend(&start.saturated);
    rows.sort_unstable();
    rows.dedup();
    let k = rows.len();
    let mut kkt = DMatrix::<f64>::zeros(n + k, n + k);
    for c in 0..n {
        for j in qp.p.colptr[c]..qp.p.colptr[c + 1] {
            let r = qp.p.rowval[j];
            kkt[(r, c)] = qp.p.nzval[j];
            kkt[(c, r)] = qp.p.nzval[j];
        }
    }
    let mut rhs = DVector::<f64>::zeros(n + k);
    for c in 0..n {
        rhs[c] = -qp.q[c];
    }
    for (i, &r) in rows.iter().enumerate() {
        for c in 0..n {
            kkt[(n + i, c)] = dense_a[(r, c)];
            kkt[(c, n + i)] = dense_a[(r, c)];
        }
        rhs[n + i] = qp.b[r];
    }
    // LU with three steps of iterative refinement (multipliers up to 1e12 in these systems).
    let lu = kkt.clone().lu();
    let mut sol = lu.solve(&rhs)?;
    for _ in 0..3 {
        let residual = &rhs - &kkt * &sol;
        sol += lu.solve(&residual)?;
    }
    let y: Vec<f64> = sol.rows(0, n).iter().copied().collect();
    let z = sol.rows(n, k);
    let zmax = z.iter().fold(1.0f64, |a, v| a.max(v.abs()));
    let dual_ok = z.iter().all(|&v| v >= -1e-9 * zmax);
    // The saturated rows' σ bounds are not in the set: their multipliers q − k z must be ≥ 0.
    let bounds_ok = (0..m)
        .filter_map(|b| single_bound(b).map(|c| (b, c)))
        .all(|(b, c)| {
            if rows.contains(&b) || qp.q[c] <= 0.0 {
                return true;
            }
            rows.iter().enumerate().all(|(i, &r)| {
                let coef = dense_a[(r, c)];
                r == b || coef == 0.0 || qp.q[c] + coef * z[i] >= -1e-9 * zmax
            })
        });
    let primal_ok = physical_slacks(qp, &y).iter().all(|s| *s >= -1e-9);
    (dual_ok && bounds_ok && primal_ok).then_some(y)
}

/// One QP the active-set solver answered in a closed loop, with its solution.
struct Instance {
    scenario: String,
    t: f64,
    qp: QpData,
    y: Vec<f64>,
}

/// Runs every scenario with the active-set solver, recording; returns the QPs it answered,
/// the ticks it handed to Clarabel and the ticks with an MPC solution.
fn record() -> (Vec<Instance>, usize, usize) {
    let params = ControllerParams {
        qp_solver: QpSolverKind::ActiveSet,
        ..Default::default()
    };
    let (mut out, mut fallbacks, mut solved) = (Vec::new(), 0, 0);
    for s in scenarios() {
        let log = recorded_run(&s, &params);
        for l in log {
            let d = &l.out.diagnostics;
            fallbacks += usize::from(d.solver_fallback.is_some());
            let StepStatus::Mpc(MpcOutcome::Solved | MpcOutcome::Relaxed) = l.out.status else {
                continue;
            };
            solved += 1;
            if d.qp_solver != Some(QpSolverKind::ActiveSet) {
                continue;
            }
            let rec = d.qp.as_ref().expect("recording is on");
            out.push(Instance {
                scenario: s.name.clone(),
                t: l.t,
                qp: rec.qp.clone(),
                y: rec.z.clone(),
            });
        }
    }
    (out, fallbacks, solved)
}

/// σ > 0 somewhere: a pedestrian's (or wall's) hard margin given up at the exact penalty
/// s_c = 1e12 per metre. Its multipliers reach 1e12, so double precision determines the
/// positions only to about 1e-16 · 1e12 · (row scale) ≈ 1e-5 m, for any solver.
fn gives_up_a_hard_margin(qp: &QpData, y: &[f64]) -> bool {
    let l = qp.layout;
    (0..l.soft_row_slacks()).any(|k| {
        let scale = if k < l.virtual_box_slacks {
            qp.scales.c
        } else {
            qp.scales.w
        };
        y[l.slack_c(k)] / scale > 1e-9
    })
}

/// Agreement floor of the σ > 0 instances (see [`gives_up_a_hard_margin`]).
const SIGMA_FLOOR: f64 = 1e-4;

#[derive(Debug, Default)]
struct Tally {
    agree_default: usize,
    agree_precise: usize,
    certified: usize,
    /// Certified ones whose objective is no higher than Clarabel's at 1e-12.
    certified_lower: usize,
    at_floor: usize,
    with_peds: usize,
    with_slack: usize,
    with_sigma: usize,
    /// Instances where Clarabel at 1e-12 is not `Solved` or violates a row by > 1e-6.
    precise_failed: usize,
    /// Instances the warm-started solve solved and a cold start did not (iteration limit).
    cold_failed: usize,
    worst_agreed: f64,
    worst_default_gap: f64,
    worst_certified: f64,
    worst_floor: f64,
    worst_warm_cold: f64,
    worst_warm_cold_sigma: f64,
}

#[test]
fn active_set_matches_clarabel_on_closed_loop_instances() {
    let (instances, fallbacks, solved) = record();
    let params = ControllerParams::default();
    let mut clarabel = QpSolver::new(params.max_iterations);
    let mut precise = QpSolver::precise(400);
    let mut cold = ActiveSetSolver::new(ActiveSetSettings::default());
    let mut t = Tally::default();
    let mut unexplained = Vec::new();
    for inst in &instances {
        let qp = &inst.qp;
        let phys = physical(qp, &inst.y);
        let sigma = gives_up_a_hard_margin(qp, &inst.y);
        t.with_peds += usize::from(qp.layout.ped_slots > 0);
        t.with_slack += usize::from(phys[2 * qp.layout.horizon..].iter().any(|s| *s > 1e-4));
        t.with_sigma += usize::from(sigma);
        // The warm-started answer (the controller's) is the one from scratch.
        let scratch = cold.solve(qp.into(), &WarmStart::default());
        if scratch.status != Some(ActiveSetStatus::Solved) {
            eprintln!(
                "{} t = {}: the cold solve of an instance the warm one solved: {:?} after {} \
                 iterations",
                inst.scenario, inst.t, scratch.status, scratch.iterations
            );
            t.cold_failed += 1;
            continue;
        }
        let warm_cold = Comparison::of(qp, &inst.y, &scratch.y);
        let (worst, bound) = if sigma {
            (&mut t.worst_warm_cold_sigma, SIGMA_FLOOR)
        } else {
            (&mut t.worst_warm_cold, TOL)
        };
        *worst = worst.max(warm_cold.max_diff);
        assert!(
            warm_cold.max_diff <= bound,
            "{} t = {}: warm and cold solves differ, {warm_cold:?}",
            inst.scenario,
            inst.t
        );
        let c = clarabel.solve(qp).unwrap();
        let cmp = Comparison::of(qp, &inst.y, &c.y);
        if c.status == SolverStatus::Solved && cmp.agrees() {
            t.agree_default += 1;
            t.worst_agreed = t.worst_agreed.max(cmp.max_diff);
            continue;
        }
        let p = precise.solve(qp).unwrap();
        let tight = Comparison::of(qp, &inst.y, &p.y);
        let p_violation = physical_slacks(qp, &p.y)
            .iter()
            .fold(0.0f64, |m, s| m.max(-s));
        if tight.agrees() {
            t.agree_precise += 1;
            t.worst_default_gap = t.worst_default_gap.max(cmp.max_diff);
            t.worst_agreed = t.worst_agreed.max(tight.max_diff);
            continue;
        }
        // Clarabel even at 1e-12 differs: the active-set answer must be the KKT point of its
        // own active set, computed independently.
        let at_kkt =
            kkt_certificate(qp, &scratch.start).map(|y| Comparison::of(qp, &inst.y, &y).max_diff);
        t.precise_failed += usize::from(p.status != SolverStatus::Solved || p_violation > TOL);
        match at_kkt {
            Some(d) if d <= TOL => {
                t.certified += 1;
                t.worst_certified = t.worst_certified.max(tight.max_diff);
                let (ja, jp) = (qp.objective(&inst.y), qp.objective(&p.y));
                t.certified_lower += usize::from(ja <= jp + 1e-12 * jp.abs());
            }
            Some(d) if sigma && d <= SIGMA_FLOOR => {
                t.at_floor += 1;
                t.worst_floor = t.worst_floor.max(d);
            }
            _ => unexplained.push(format!(
                "{} t = {:.1}: vs Clarabel {cmp:?}, at 1e-12 ({:?}, violation {p_violation:.1e}) \
                 {tight:?}, KKT certificate {at_kkt:?}, σ > 0: {sigma}",
                inst.scenario, inst.t, p.status
            )),
        }
    }
    println!(
        "{} QPs answered by the active-set solver ({} with pedestrian rows, {} with a slack \
         in use, {} with σ > 0) of {solved} ticks with an MPC solution; {fallbacks} ticks fell \
         back to Clarabel.\n\
         - {} agree with Clarabel (default tolerances) to {TOL:e} in positions and physical \
         slacks, with the same active set (row slack ≤ {ACTIVE:e});\n\
         - {} differ from it (by up to {:.2e}) but agree with Clarabel at tolerance 1e-12;\n\
         - {} differ from Clarabel at 1e-12 by up to {:.2e} and are within {TOL:e} of the \
         independently solved KKT point of their active set ({} of them with an objective no \
         higher than Clarabel's);\n\
         - {} with σ > 0 are within {:.2e} of their KKT point (the σ floor, {SIGMA_FLOOR:e});\n\
         - worst difference of the agreeing ones {:.2e}; warm vs cold solves {:.2e} (σ > 0: \
         {:.2e});\n\
         - Clarabel at 1e-12 is not `Solved` or violates rows by more than {TOL:e} on {} of \
         the last two groups;\n\
         - {} unexplained.",
        instances.len(),
        t.with_peds,
        t.with_slack,
        t.with_sigma,
        t.agree_default,
        t.agree_precise,
        t.worst_default_gap,
        t.certified,
        t.worst_certified,
        t.certified_lower,
        t.at_floor,
        t.worst_floor,
        t.worst_agreed,
        t.worst_warm_cold,
        t.worst_warm_cold_sigma,
        t.precise_failed,
        unexplained.len()
    );
    println!(
        "cold starts (no warm start) that hit the iteration limit: {} of {}",
        t.cold_failed,
        instances.len()
    );
    for u in &unexplained {
        println!("  {u}");
    }
    // A cold start needs more iterations than the warm one; in the controller a failure hands
    // the tick to Clarabel. Rare, or the warm start would matter more than this test assumes.
    assert!(
        t.cold_failed * 100 <= instances.len(),
        "{} cold starts failed",
        t.cold_failed
    );
    assert!(
        instances.len() >= 1000,
        "only {} instances",
        instances.len()
    );
    assert!(
        t.with_peds >= 500,
        "only {} with pedestrian rows",
        t.with_peds
    );
    assert!(unexplained.is_empty(), "{} unexplained", unexplained.len());
    // The floor is for the rare σ > 0 ticks only.
    assert!(
        t.at_floor * 50 <= instances.len(),
        "{} at the σ floor",
        t.at_floor
    );
    assert!(
        fallbacks * 100 <= solved,
        "{fallbacks} fallbacks in {solved} ticks"
    );
}

#[test]
fn the_comparison_sees_a_wrong_solution() {
    // Negative control: the solution of the same QP with its most binding pedestrian row
    // removed must be flagged (a different position or active set), so the check above can
    // fail.
    let (instances, _, _) = record_one();
    let mut clarabel = QpSolver::new(100);
    let mut flagged = 0;
    let mut tried = 0;
    for inst in instances
        .iter()
        .filter(|i| i.qp.layout.ped_slots > 0)
        .take(40)
    {
        let slacks = physical_slacks(&inst.qp, &inst.y);
        let Some(r) = (0..inst.qp.a.m)
            .filter(|&r| matches!(inst.qp.kinds[r], RowKind::Pedestrian { .. }))
            .min_by(|&a, &b| slacks[a].total_cmp(&slacks[b]))
        else {
            continue;
        };
        if slacks[r] > ACTIVE {
            continue;
        }
        let mut loose = inst.qp.clone();
        loose.b[r] += 0.5;
        let sol = clarabel.solve(&loose).unwrap();
        tried += 1;
        flagged += usize::from(!Comparison::of(&inst.qp, &inst.y, &sol.y).agrees());
    }
    println!("{flagged} of {tried} solutions with a binding row loosened are flagged");
    assert!(
        tried >= 10,
        "only {tried} instances with a binding pedestrian row"
    );
    assert_eq!(flagged, tried);
}

/// The 10-pedestrian room alone (the negative control needs only a few instances).
fn record_one() -> (Vec<Instance>, usize, usize) {
    let s = room_crowd(10);
    let log = recorded_run(&s, &ControllerParams::default());
    let instances = log
        .into_iter()
        .filter_map(|l| {
            let rec = l.out.diagnostics.qp.as_ref()?;
            (l.out.diagnostics.qp_solver == Some(QpSolverKind::ActiveSet)
                && !l.out.status.is_braking())
            .then(|| Instance {
                scenario: s.name.clone(),
                t: l.t,
                qp: rec.qp.clone(),
                y: rec.z.clone(),
            })
        })
        .collect();
    (instances, 0, 0)
}

#[test]
fn the_emergency_qp_starts_from_the_first_and_leaves_its_memory() {
    // Every tick of the 20-pedestrian room that solved an emergency QP, replayed alone: the
    // emergency QP must start from the same tick's QP solved before it (the first QP or its
    // re-linearisation; all of its final rows guessed),
    // and solving it must not change what the next first QP starts from (the first QP solved
    // again after it, warm-started at the same step, runs as it does without the emergency QP
    // in between: one iteration, unless its final rows are degenerate).
    let s = room_crowd(20);
    let params = ControllerParams::default();
    let log = recorded_run(&s, &params);
    let (mut ticks, mut restarts) = (0, 0);
    for l in &log {
        // The tick's solves: the first QP, its re-linearisation, then the emergency QP, which
        // starts from the one solved just before it.
        let solves = &l.out.diagnostics.solves;
        let Some(k) = solves.iter().position(|s| s.role == QpRole::Emergency) else {
            continue;
        };
        assert!(k >= 1, "an emergency QP without a first one");
        let (first, emergency) = (&solves[k - 1], &solves[k]);
        assert_ne!(first.role, QpRole::Emergency);
        let (Some(fq), Some(eq)) = (&first.qp, &emergency.qp) else {
            panic!("recording is on");
        };
        let new_solver = || {
            let mut solver = MpcQpSolver::new(
                QpSolverKind::ActiveSet,
                params.max_iterations,
                params.solution_tolerance,
            );
            solver.set_warm_start_mode(WarmStartMode::SameStep);
            solver
        };
        // `solver` solves the emergency QP in between, `twin` does not.
        let (mut solver, mut twin) = (new_solver(), new_solver());
        let f = solver.solve_as(fq, QpRole::First).unwrap();
        if f.solver != QpSolverKind::ActiveSet {
            continue;
        }
        twin.solve_as(fq, QpRole::First).unwrap();
        let e = solver.solve_as(eq, QpRole::Emergency).unwrap();
        let again = solver.solve_as(fq, QpRole::First).unwrap();
        let unchanged = twin.solve_as(fq, QpRole::First).unwrap();
        let (fs, es) = (f.active_set.unwrap(), e.active_set.unwrap());
        assert_eq!(
            es.guessed_active + es.guessed_saturated,
            fs.final_working + fs.final_saturated,
            "t = {}: the emergency QP's guess is not the first QP's final rows",
            l.t
        );
        // Solved again from its own final rows, the first QP stops at once, unless those rows
        // are degenerate (dependent rows swapped in and out); either way it must start where
        // it would have without the emergency QP.
        assert_eq!(
            (again.iterations, again.active_set),
            (unchanged.iterations, unchanged.active_set),
            "t = {}: the emergency QP changed where the first QP starts",
            l.t
        );
        restarts += usize::from(again.iterations > 1);
        ticks += 1;
    }
    println!("{ticks} ticks with an emergency QP replayed, {restarts} degenerate");
    assert!(ticks >= 3, "only {ticks} ticks with an emergency QP");
    assert!(
        restarts * 4 <= ticks,
        "{restarts} of {ticks} first QPs restarted"
    );
}
