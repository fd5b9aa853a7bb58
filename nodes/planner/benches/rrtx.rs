//! Planner benchmarks: building 10 000 nodes in the 10 × 10 m room, obstacle-update latency
//! with 10 moving pedestrians (p50 / p99 printed), replan latency (p50 / p99 printed).
//!
//! `cargo bench -p folla_planner --no-default-features --bench rrtx`

use criterion::{black_box, Criterion};
use folla_planner::{PlanOutcome, Planner, PlannerParams};
use folla_types::{GridMap, Obstacle, Vec2, World};
use rand::{Rng, SeedableRng};
use std::time::{Duration, Instant};

/// The thesis's Sim 2/3 room: 10 × 10 m, walls only, as the simulated `/map` (5 cm cells).
fn room_planner(seed: u64) -> Planner {
    let world = World::new([0.0, 0.0, 10.0, 10.0], vec![]).expect("room");
    let grid = GridMap::from_world(&world, 0.05).expect("grid");
    // FOLLA_GAMMA=… overrides γ, to see how the neighbourhood size drives the costs.
    let defaults = PlannerParams::default();
    let gamma = std::env::var("FOLLA_GAMMA")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(defaults.gamma);
    let params = PlannerParams {
        seed,
        gamma,
        ..defaults
    };
    let mut p = Planner::from_grid(params, &grid).expect("planner");
    p.set_goal(Vec2::new(9.0, 5.0)).expect("goal");
    p
}

fn grow_to(p: &mut Planner, nodes: usize) {
    while p.stats().map_or(0, |s| s.nodes) < nodes {
        p.grow(100);
    }
}

/// CPU time of the calling thread (robust to the other processes sharing the machine).
fn thread_cpu() -> Duration {
    cpu_time::ThreadTime::try_now().map_or(Duration::ZERO, |t| t.as_duration())
}

/// p50 / p99 / max, ms (`folla_types::stats`' nearest rank).
fn percentiles(v: Vec<Duration>) -> (f64, f64, f64) {
    let ms: Vec<f64> = v.iter().map(|d| d.as_secs_f64() * 1e3).collect();
    folla_types::stats::Percentiles::of(&ms)
        .map_or((f64::NAN, f64::NAN, f64::NAN), |p| (p.p50, p.p99, p.max))
}

/// 10 pedestrians crossing the room at 0.1–0.5 m/s, updated at the perception rate (15 Hz),
/// bouncing off the walls; after each update the wheelchair (moving along its plan) replans.
fn latency_report() {
    let mut p = room_planner(1);
    grow_to(&mut p, 10_000);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    let mut peds: Vec<Obstacle> = (0..10)
        .map(|i| {
            let a: f64 = rng.gen_range(0.0..std::f64::consts::TAU);
            let s: f64 = rng.gen_range(0.1..0.5);
            Obstacle::new(
                i,
                Vec2::new(rng.gen_range(1.5..8.5), rng.gen_range(1.5..8.5)),
                Vec2::new(a.cos(), a.sin()) * s,
                0.3,
            )
        })
        .collect();
    let dt = 1.0 / 15.0;
    let mut robot = Vec2::new(0.5, 5.0);
    let (mut upd, mut replan) = (Vec::new(), Vec::new());
    let (mut upd_cpu, mut replan_cpu) = (Vec::new(), Vec::new());
    let work0 = p.stats().expect("stats").work;
    let (mut examined, mut changed, mut orphans) = (0usize, 0usize, 0usize);
    let steps = 300;
    for k in 0..steps {
        for o in peds.iter_mut() {
            o.position += o.velocity * dt;
            if !(0.8..9.2).contains(&o.position.x) {
                o.velocity.x = -o.velocity.x;
            }
            if !(0.8..9.2).contains(&o.position.y) {
                o.velocity.y = -o.velocity.y;
            }
        }
        let (t0, c0) = (Instant::now(), thread_cpu());
        let rep = p.update_obstacles(&peds).expect("update");
        upd.push(t0.elapsed());
        upd_cpu.push(thread_cpu() - c0);
        examined += rep.edges_examined;
        changed += rep.increased + rep.decreased;
        orphans += rep.orphaned_total;
        let t = k as f64 * dt;
        let (t0, c0) = (Instant::now(), thread_cpu());
        let out = p.plan(t, robot, 0.3).expect("plan");
        replan.push(t0.elapsed());
        replan_cpu.push(thread_cpu() - c0);
        if let PlanOutcome::Found(path) = out {
            robot = path.trajectory.sample(t + dt).position;
        }
    }
    let stats = p.stats().expect("stats");
    let (u50, u99, umax) = percentiles(upd);
    let (r50, r99, rmax) = percentiles(replan);
    let (uc50, uc99, ucmax) = percentiles(upd_cpu);
    let (rc50, rc99, rcmax) = percentiles(replan_cpu);
    let work = stats.work;
    println!(
        "graph: {} nodes, {} edges, ball radius {:.3} m",
        stats.nodes, stats.edges, stats.ball_radius
    );
    println!(
        "obstacle update, 10 moving pedestrians, {steps} updates at 15 Hz: p50 {u50:.2} ms, p99 {u99:.2} ms, max {umax:.2} ms ({} edges examined, {} changed, {} nodes orphaned per update)",
        examined / steps,
        changed / steps,
        orphans / steps
    );
    println!("  thread CPU time: p50 {uc50:.2} ms, p99 {uc99:.2} ms, max {ucmax:.2} ms");
    println!("replan after each update: p50 {r50:.3} ms, p99 {r99:.3} ms, max {rmax:.3} ms");
    println!("  thread CPU time: p50 {rc50:.3} ms, p99 {rc99:.3} ms, max {rcmax:.3} ms");
    println!(
        "work per update+replan: {} queue pops, {} neighbour scans",
        (work.pops - work0.pops) / steps as u64,
        (work.scans - work0.scans) / steps as u64
    );
}

fn benches(c: &mut Criterion) {
    let mut g = c.benchmark_group("rrtx");
    g.sample_size(10);
    g.measurement_time(Duration::from_secs(8));
    g.bench_function("build_10000_nodes_room_10x10", |b| {
        b.iter(|| {
            let mut p = room_planner(3);
            grow_to(&mut p, 10_000);
            black_box(p.stats())
        })
    });
    let mut p = room_planner(4);
    grow_to(&mut p, 10_000);
    g.bench_function("replan_static_10000_nodes", |b| {
        b.iter(|| black_box(p.plan(0.0, Vec2::new(0.5, 5.0), 0.0).expect("plan")))
    });
    g.bench_function("grow_100_iterations_at_10000_nodes", |b| {
        b.iter_batched(
            || p.clone(),
            |mut q| black_box(q.grow(100)),
            criterion::BatchSize::LargeInput,
        )
    });
    g.finish();
}

fn main() {
    latency_report();
    let mut c = Criterion::default().configure_from_args();
    benches(&mut c);
    c.final_summary();
}
