//! The whole controller step (constraints + QP solve) with Clarabel and with the active-set
//! fast path, at 0–80 pedestrians.
//!
//! First a closed-loop run per crowd size and solver is timed step by step and p50/p99/max
//! printed (the figures the report quotes; also written to
//! `$CARGO_TARGET_DIR/folla-bench/controller_step.json`), then the solvers alone on the same
//! recorded QPs (with each warm start), then criterion measures one step on a fixed state.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use folla_controller::qp::active_set::ActiveSetStats;
use folla_controller::qp::warm_start::WarmStartMode;
use folla_controller::qp::{MpcQpSolver, QpData, QpRole, QpSolver, QpSolverKind};
use folla_controller::{Controller, ControllerParams, MpcOutcome, StepStatus};
use folla_types::{Obstacle, Pose2, Twist2, World};
use std::time::Instant;

#[path = "scene/room_crowd.rs"]
mod room_crowd;
use room_crowd::{crowd, trajectory};

fn controller_with(params: ControllerParams) -> Controller {
    let mut c = Controller::new(params).unwrap();
    let world = World::new([0.0, 0.0, 14.0, 8.0], vec![]).unwrap();
    c.set_world(&world, 0.05).unwrap();
    c.set_trajectory(trajectory());
    c
}

/// CPU time of this thread, s (immune to other processes competing for the cores).
fn thread_cpu_time() -> f64 {
    cpu_time::ThreadTime::try_now().map_or(0.0, |t| t.as_duration().as_secs_f64())
}

/// The nearest-rank percentile of ascending samples (`folla_types::stats`).
fn percentile(sorted: &[f64], p: f64) -> f64 {
    folla_types::stats::percentile_sorted(sorted, p).unwrap_or(f64::NAN)
}

/// Crowd sizes of the closed-loop table (at most `max_pedestrians` = 20 get constraints).
const CROWDS: [usize; 6] = [0, 5, 10, 20, 40, 80];

fn params_for(solver: QpSolverKind) -> ControllerParams {
    ControllerParams {
        qp_solver: solver,
        ..Default::default()
    }
}

fn solver_name(solver: QpSolverKind) -> &'static str {
    match solver {
        QpSolverKind::ActiveSet => "fast",
        QpSolverKind::Clarabel => "clarabel",
    }
}

fn closed_loop_figures() -> Vec<Case> {
    println!("controller step, closed loop 30 s (150 steps), per-thread CPU ms:");
    let mut cases = Vec::new();
    let mut p99 = std::collections::BTreeMap::new();
    for &n in &CROWDS {
        for solver in [QpSolverKind::Clarabel, QpSolverKind::ActiveSet] {
            let f = closed_loop(n, params_for(solver));
            println!(
                "  {:8} {n:2} pedestrians: {}",
                solver_name(solver),
                f.line()
            );
            if solver == QpSolverKind::ActiveSet {
                println!("           QPs: {}", f.solves.line());
            }
            p99.insert((n, solver_name(solver)), (f.cpu_p50, f.cpu_p99, f.cpu_max));
            cases.push(f.case(format!("{}/{n}", solver_name(solver))));
        }
        let (c, a) = (p99[&(n, "clarabel")], p99[&(n, "fast")]);
        println!(
            "  ratio fast/clarabel {n:2} pedestrians: p50 {:.2} p99 {:.2} max {:.2}",
            a.0 / c.0,
            a.1 / c.1,
            a.2 / c.2
        );
    }
    // Sensitivity: the thesis's hard r_c (no virtual-box slacks), and soft wall rows.
    for (label, base) in [
        (
            "hard r_c (s_c = 0)",
            ControllerParams {
                s_c: 0.0,
                ..Default::default()
            },
        ),
        (
            "soft walls (s_w = 1e12)",
            ControllerParams {
                s_w: 1e12,
                ..Default::default()
            },
        ),
    ] {
        println!("same crowds with {label}:");
        for &n in &[10usize, 20] {
            for solver in [QpSolverKind::Clarabel, QpSolverKind::ActiveSet] {
                let f = closed_loop(
                    n,
                    ControllerParams {
                        qp_solver: solver,
                        ..base.clone()
                    },
                );
                println!(
                    "  {:8} {n:2} pedestrians: {}",
                    solver_name(solver),
                    f.line()
                );
            }
        }
    }
    cases
}

/// Figures of one closed-loop run.
struct Figures {
    cpu: Vec<f64>,
    cpu_p50: f64,
    cpu_p99: f64,
    cpu_max: f64,
    wall_p50: f64,
    wall_p99: f64,
    iterations_mean: f64,
    iterations_max: f64,
    rows_mean: f64,
    rows_max: f64,
    rebuilt: usize,
    fallbacks: usize,
    relaxed: usize,
    soft_rc: usize,
    soft_wall: usize,
    braking: usize,
    statuses: std::collections::BTreeMap<String, usize>,
    solves: SolveFigures,
}

/// Iterations of the first and the emergency QPs and what the active-set solver's
/// iterations did (sums over the solves it ran, fallbacks included).
#[derive(Default)]
struct SolveFigures {
    iterations: [Vec<f64>; 2],
    stats: ActiveSetStats,
    active_set_solves: u32,
}

impl SolveFigures {
    fn add(&mut self, d: &folla_controller::Diagnostics) {
        for s in &d.solves {
            self.iterations[usize::from(s.role == QpRole::Emergency)].push(f64::from(s.iterations));
            let Some(a) = s.active_set else { continue };
            self.active_set_solves += 1;
            let t = &mut self.stats;
            t.guessed_active += a.guessed_active;
            t.guessed_saturated += a.guessed_saturated;
            t.kept += a.kept;
            t.entered += a.entered;
            t.unsaturated += a.unsaturated;
            t.left += a.left;
            t.saturated += a.saturated;
            t.dependent += a.dependent;
            t.final_working += a.final_working;
            t.final_saturated += a.final_saturated;
            t.final_kept += a.final_kept;
            t.final_dropped += a.final_dropped;
        }
    }

    fn line(&self) -> String {
        let per = |v: u32| f64::from(v) / f64::from(self.active_set_solves.max(1));
        let t = &self.stats;
        let role = |i: usize| {
            let v = &self.iterations[i];
            let mean = v.iter().sum::<f64>() / v.len().max(1) as f64;
            let max = v.iter().copied().fold(0.0, f64::max);
            format!("{} iterations mean {mean:.1} max {max}", v.len()).replace("-0.0", "0.0")
        };
        format!(
            "first {} | emergency {} | a solve: guessed {:.1} (saturated {:.1}), kept {:.1}, \
             entered {:.1}, unsaturated {:.1}, left {:.1}, saturated {:.1}, dependent {:.1}; \
             final working {:.1}, saturated {:.1}, of them kept {:.1}, dropped {:.1}",
            role(0),
            role(1),
            per(t.guessed_active),
            per(t.guessed_saturated),
            per(t.kept),
            per(t.entered),
            per(t.unsaturated),
            per(t.left),
            per(t.saturated),
            per(t.dependent),
            per(t.final_working),
            per(t.final_saturated),
            per(t.final_kept),
            per(t.final_dropped),
        )
    }
}

impl Figures {
    fn line(&self) -> String {
        format!(
            "CPU p50 {:.3} p99 {:.3} max {:.3} | wall p50 {:.3} p99 {:.3} | iterations mean \
             {:.1} max {} | fallbacks {} | rows mean {:.0} max {} | Clarabel built {} times | \
             relaxed {} (σ > 0: {}, wall σ > 0: {}) | braking {} | statuses {:?}",
            self.cpu_p50,
            self.cpu_p99,
            self.cpu_max,
            self.wall_p50,
            self.wall_p99,
            self.iterations_mean,
            self.iterations_max,
            self.fallbacks,
            self.rows_mean,
            self.rows_max,
            self.rebuilt,
            self.relaxed,
            self.soft_rc,
            self.soft_wall,
            self.braking,
            self.statuses
        )
    }

    fn case(&self, case: String) -> Case {
        Case {
            case,
            p50: self.cpu_p50,
            p99: self.cpu_p99,
            max: self.cpu_max,
            n: self.cpu.len(),
        }
    }
}

/// One entry of `controller_step.json`.
struct Case {
    case: String,
    p50: f64,
    p99: f64,
    max: f64,
    n: usize,
}

/// The pedestrians of `peds0` at time t.
fn crowd_at(peds0: &[Obstacle], t: f64) -> Vec<Obstacle> {
    peds0
        .iter()
        .map(|o| Obstacle {
            position: o.predict(t),
            ..*o
        })
        .collect()
}

/// Drives the unicycle with the step's command for τ (20 sub-steps).
fn drive(pose: &mut Pose2, tw: &Twist2) {
    for _ in 0..20 {
        pose.x += tw.v * pose.yaw.cos() * 0.01;
        pose.y += tw.v * pose.yaw.sin() * 0.01;
        pose.yaw += tw.omega * 0.01;
    }
}

fn closed_loop(n: usize, params: ControllerParams) -> Figures {
    let mut c = controller_with(params);
    let peds0 = crowd(n);
    let mut pose = Pose2::new(0.5, 4.0, 0.0);
    let mut tw = Twist2::new(0.0, 0.0);
    let mut ms = Vec::new();
    let mut cpu = Vec::new();
    let (mut braking, mut relaxed, mut rebuilt, mut soft_rc, mut soft_wall) = (0, 0, 0, 0, 0);
    let mut fallbacks = 0;
    let (mut iters, mut rows) = (Vec::new(), Vec::new());
    let mut statuses = std::collections::BTreeMap::<String, usize>::new();
    let mut solves = SolveFigures::default();
    for k in 0..150 {
        let t = k as f64 * 0.2;
        let peds = crowd_at(&peds0, t);
        let t0 = Instant::now();
        let c0 = thread_cpu_time();
        let out = c.step(t, pose, tw, t, &peds);
        cpu.push((thread_cpu_time() - c0) * 1e3);
        ms.push(t0.elapsed().as_secs_f64() * 1e3);
        let d = &out.diagnostics;
        solves.add(d);
        braking += usize::from(out.status.is_braking());
        relaxed += usize::from(out.status == StepStatus::Mpc(MpcOutcome::Relaxed));
        rebuilt += usize::from(d.solver_rebuilt);
        fallbacks += usize::from(d.solver_fallback.is_some());
        soft_rc += usize::from(d.slack_virtual_box.iter().any(|s| s.1 > 1e-4));
        soft_wall += usize::from(d.slack_wall > 1e-4);
        iters.push(d.solver_iterations as f64);
        rows.push(d.qp_rows as f64);
        let key = match d.solver_fallback {
            Some(f) => format!("{:?} after {f:?}", d.solver_status),
            None => format!("{:?}", d.solver_status),
        };
        *statuses.entry(key).or_default() += 1;
        tw = out.cmd;
        drive(&mut pose, &tw);
    }
    ms.sort_by(f64::total_cmp);
    cpu.sort_by(f64::total_cmp);
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len().max(1) as f64;
    let max = |v: &[f64]| v.iter().copied().fold(0.0, f64::max);
    Figures {
        cpu_p50: percentile(&cpu, 0.5),
        cpu_p99: percentile(&cpu, 0.99),
        cpu_max: cpu[cpu.len() - 1],
        cpu,
        wall_p50: percentile(&ms, 0.5),
        wall_p99: percentile(&ms, 0.99),
        iterations_mean: mean(&iters),
        iterations_max: max(&iters),
        rows_mean: mean(&rows),
        rows_max: max(&rows),
        rebuilt,
        fallbacks,
        relaxed,
        soft_rc,
        soft_wall,
        braking,
        statuses,
        solves,
    }
}

/// The QPs of each tick (the first, and the emergency QP when it was solved) of one closed
/// loop driven by the fast path, in tick order.
fn recorded_qps(n: usize) -> Vec<Vec<(QpRole, QpData)>> {
    let mut c = controller_with(params_for(QpSolverKind::ActiveSet));
    c.set_record_qp(true);
    let peds0 = crowd(n);
    let mut pose = Pose2::new(0.5, 4.0, 0.0);
    let mut tw = Twist2::new(0.0, 0.0);
    let mut ticks = Vec::new();
    for k in 0..150 {
        let t = k as f64 * 0.2;
        let out = c.step(t, pose, tw, t, &crowd_at(&peds0, t));
        let solves = out.diagnostics.solves.into_iter();
        ticks.push(solves.filter_map(|s| Some((s.role, *s.qp?))).collect());
        tw = out.cmd;
        drive(&mut pose, &tw);
    }
    ticks
}

/// The solvers alone on the same recorded QPs, a tick's QPs in order and timed together:
/// Clarabel (reused while its pattern stays, as in the controller) and the active-set solver
/// with each warm start of the first QP (the emergency QP starts from the tick's first).
fn replay_figures() {
    println!(
        "solvers alone on the QPs of the fast closed loop, in tick order, per-thread CPU ms a \
         tick (its first QP, and its emergency QP when solved):"
    );
    for &n in &[10usize, 20] {
        let ticks = recorded_qps(n);
        let count: [usize; 2] = [QpRole::First, QpRole::Emergency].map(|r| {
            ticks
                .iter()
                .flatten()
                .filter(|(role, _)| *role == r)
                .count()
        });
        let mut clarabel = QpSolver::new(ControllerParams::default().max_iterations);
        let (times, iters) = time_each(&ticks, |qp, _| {
            clarabel.solve(qp).map(|s| s.iterations).unwrap_or(0)
        });
        println!(
            "  {n:2} pedestrians, {} ticks, {} first and {} emergency QPs: clarabel {}",
            ticks.len(),
            count[0],
            count[1],
            summary(&times, &iters)
        );
        for mode in [
            WarmStartMode::Cold,
            WarmStartMode::SameStep,
            WarmStartMode::Shifted,
        ] {
            let p = ControllerParams::default();
            let mut s = MpcQpSolver::new(
                QpSolverKind::ActiveSet,
                p.max_iterations,
                p.solution_tolerance,
            );
            s.set_warm_start_mode(mode);
            let (times, iters) = time_each(&ticks, |qp, role| {
                s.solve_as(qp, role).map(|s| s.iterations).unwrap_or(0)
            });
            println!(
                "      active set, warm start {mode:?}: {} | fallbacks {}",
                summary(&times, &iters),
                s.fallbacks
            );
        }
    }
}

/// CPU time of each tick's solves together, and the iterations of each role's QPs.
fn time_each(
    ticks: &[Vec<(QpRole, QpData)>],
    mut solve: impl FnMut(&QpData, QpRole) -> u32,
) -> (Vec<f64>, [Vec<f64>; 2]) {
    let (mut times, mut iters) = (Vec::new(), [Vec::new(), Vec::new()]);
    for tick in ticks {
        let c0 = thread_cpu_time();
        for (role, qp) in tick {
            let it = solve(qp, *role);
            iters[usize::from(*role == QpRole::Emergency)].push(f64::from(it));
        }
        times.push((thread_cpu_time() - c0) * 1e3);
    }
    (times, iters)
}

fn summary(times: &[f64], iters: &[Vec<f64>; 2]) -> String {
    let mut t = times.to_vec();
    t.sort_by(f64::total_cmp);
    let stats = |v: &[f64]| {
        let mean = v.iter().sum::<f64>() / v.len().max(1) as f64;
        let max = v.iter().copied().fold(0.0, f64::max);
        format!("mean {mean:.1} max {max}").replace("-0.0", "0.0")
    };
    format!(
        "p50 {:.3} p99 {:.3} max {:.3} | iterations first {} emergency {}",
        percentile(&t, 0.5),
        percentile(&t, 0.99),
        t[t.len() - 1],
        stats(&iters[0]),
        stats(&iters[1])
    )
}

/// `$CARGO_TARGET_DIR/folla-bench/controller_step.json` (the target directory from the
/// environment, else from this executable's path, `target/release/deps/…`).
fn write_json(cases: &[Case]) {
    let target = std::env::var_os("CARGO_TARGET_DIR")
        .map(std::path::PathBuf::from)
        .or_else(|| {
            let exe = std::env::current_exe().ok()?;
            Some(exe.parent()?.parent()?.parent()?.to_path_buf())
        });
    let Some(target) = target else {
        eprintln!("no target directory: controller_step.json not written");
        return;
    };
    let dir = target.join("folla-bench");
    let json = serde_json::json!({
        "name": "controller_step",
        "unit": "ms (thread CPU)",
        "cases": cases.iter().map(|c| serde_json::json!({
            "case": c.case, "p50": c.p50, "p99": c.p99, "max": c.max, "n": c.n,
        })).collect::<Vec<_>>(),
    });
    let written = std::fs::create_dir_all(&dir).and_then(|()| {
        std::fs::write(
            dir.join("controller_step.json"),
            serde_json::to_string_pretty(&json).unwrap_or_default(),
        )
    });
    match written {
        Ok(()) => println!("wrote {}", dir.join("controller_step.json").display()),
        Err(e) => eprintln!("controller_step.json not written: {e}"),
    }
}

fn bench_step(cr: &mut Criterion) {
    let cases = closed_loop_figures();
    write_json(&cases);
    replay_figures();
    let mut g = cr.benchmark_group("controller_step");
    g.sample_size(30);
    g.measurement_time(std::time::Duration::from_secs(3));
    for &n in &[0usize, 5, 10, 20] {
        let peds: Vec<Obstacle> = crowd(n)
            .iter()
            .map(|o| Obstacle {
                position: o.predict(6.0),
                ..*o
            })
            .collect();
        let pose = Pose2::new(2.0, 4.0, 0.0);
        let tw = Twist2::new(0.5, 0.0);
        for solver in [QpSolverKind::Clarabel, QpSolverKind::ActiveSet] {
            let mut c = controller_with(params_for(solver));
            let id = BenchmarkId::new(format!("step_{}", solver_name(solver)), n);
            g.bench_with_input(id, &n, |b, _| b.iter(|| c.step(6.0, pose, tw, 6.0, &peds)));
        }
    }
    g.finish();
}

criterion_group!(benches, bench_step);
criterion_main!(benches);
