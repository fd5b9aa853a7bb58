//! What the planner costs the lead's headless runner at the default `max_nodes`: a 30 s run
//! in the 10 × 10 m room with 10 moving pedestrians, perception at 15 Hz, each update
//! followed by a background `grow_cycle()` (as the runner does) and a replan every 0.5 s.
//! Prints the planner's total CPU time and the resulting speed-up over real time (the runner
//! must stay ≥ 50× faster than real time; this is the planner's share of that budget), with
//! update p50 / p99.
//!
//! Run twice: with the node's immediate repair at each update (`update_obstacles`), and with
//! the headless runner's deferred repair (`defer_obstacles`, repaired at the next plan).
//!
//! `cargo bench -p folla_planner --no-default-features --bench headless_load`

use folla_planner::{Planner, PlannerParams};
use folla_types::{GridMap, Obstacle, Vec2, World};
use rand::{Rng, SeedableRng};
use std::time::Instant;

/// The nearest-rank percentile (`folla_types::stats`).
fn percentile(v: &mut [f64], q: f64) -> f64 {
    folla_types::stats::percentile(v, q).unwrap_or(f64::NAN)
}

fn main() {
    run(false);
    run(true);
}

fn run(deferred: bool) {
    println!(
        "{}:",
        if deferred {
            "deferred repair (headless runner)"
        } else {
            "repair at every update (node)"
        }
    );
    let world = World::new([0.0, 0.0, 10.0, 10.0], vec![]).expect("room");
    let grid = GridMap::from_world(&world, 0.05).expect("grid");
    let params = PlannerParams::default();
    let max_nodes = params.max_nodes;
    let mut p = Planner::from_grid(params, &grid).expect("planner");
    let t_start = Instant::now();
    p.set_goal(Vec2::new(9.0, 5.0)).expect("goal");
    p.grow_initial();
    let initial_ms = t_start.elapsed().as_secs_f64() * 1e3;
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
    let steps = 450; // 30 s at 15 Hz
    let mut robot = Vec2::new(0.5, 5.0);
    let mut upd = Vec::with_capacity(steps);
    let t0 = Instant::now();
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
        let u0 = Instant::now();
        if deferred {
            p.defer_obstacles(&peds).expect("update");
        } else {
            p.update_obstacles(&peds).expect("update");
        }
        p.grow_cycle();
        upd.push(u0.elapsed().as_secs_f64() * 1e3);
        if k % 7 == 0 {
            let t = k as f64 * dt;
            if let Ok(folla_planner::PlanOutcome::Found(path)) = p.plan(t, robot, 0.3) {
                robot = path.trajectory.sample(t + 7.0 * dt).position;
            }
        }
    }
    let total = t0.elapsed().as_secs_f64();
    let nodes = p.stats().map_or(0, |s| s.nodes);
    println!(
        "max_nodes {max_nodes}: graph {nodes} nodes; initial goal + grow_initial {initial_ms:.1} ms"
    );
    println!(
        "30 s of 15 Hz updates (+grow_cycle, replan every 0.47 s): planner {:.3} s total → {:.0}× real time",
        total,
        30.0 / total
    );
    println!(
        "per update+grow_cycle: p50 {:.2} ms, p99 {:.2} ms",
        percentile(&mut upd, 0.5),
        percentile(&mut upd, 0.99)
    );
}
