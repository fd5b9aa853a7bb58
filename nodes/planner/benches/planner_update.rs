//! The node-mode obstacle update: [`Planner::update_obstacles`] with the immediate repair,
//! as the node runs it for every `/obstacles` message (15 Hz), at (3 000, 10 000) graph
//! nodes × (5, 10, 20) moving pedestrians in the 10 × 10 m room. Prints p50 / p99 / max /
//! mean thread CPU ms per case and writes `$CARGO_TARGET_DIR/folla-bench/planner_update.json`
//! as `{name, unit, cases: [{case, p50, p99, max, n}]}`.
//!
//! Each case grows the graph to its node count (`max_nodes`, so the full graph stops
//! growing, as in the node), plans once, then runs 300 updates (20 s of perception) with a
//! replan every 7 updates from a wheelchair moving along its plan. Every update is counted,
//! the first one (all pedestrians appearing at once) included.
//!
//! Per case it also prints the CPU time of growing the graph (where the wall clearance cost
//! of every new edge is computed) and the p50 / max of the plans.
//!
//! `cargo bench -p folla_planner --no-default-features --bench planner_update`
//! (`FOLLA_BENCH_CASE=10000/20` runs one case only and `FOLLA_BENCH_UPDATES=100` fewer
//! updates, e.g. under a profiler; `FOLLA_BENCH_WALL_COST_WEIGHT=0` turns the wall clearance
//! cost off, to measure what it costs).

use cpu_time::ThreadTime;
use folla_planner::{PlanOutcome, Planner, PlannerParams};
use folla_types::{GridMap, Obstacle, Vec2, World};
use rand::{Rng, SeedableRng};
use serde::Serialize;
use std::path::PathBuf;

const NODES: [u32; 2] = [3000, 10_000];
const PEDESTRIANS: [u32; 3] = [5, 10, 20];
const DEFAULT_UPDATES: usize = 300;
const REPLAN_EVERY: usize = 7;
/// Perception period, s.
const DT: f64 = 1.0 / 15.0;

#[derive(Serialize)]
struct Case {
    case: String,
    p50: f64,
    p99: f64,
    max: f64,
    n: usize,
}

#[derive(Serialize)]
struct Report {
    name: &'static str,
    unit: &'static str,
    cases: Vec<Case>,
}

/// Pedestrians walking at 0.1–0.5 m/s in random directions from random places.
fn crowd(count: u32, rng: &mut impl Rng) -> Vec<Obstacle> {
    (0..count)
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
        .collect()
}

/// One perception period of walking, bouncing off the room's walls.
fn walk(peds: &mut [Obstacle]) {
    for o in peds {
        o.position += o.velocity * DT;
        if !(0.8..9.2).contains(&o.position.x) {
            o.velocity.x = -o.velocity.x;
        }
        if !(0.8..9.2).contains(&o.position.y) {
            o.velocity.y = -o.velocity.y;
        }
    }
}

/// `FOLLA_BENCH_WALL_COST_WEIGHT`, else the default.
fn wall_cost_weight() -> f64 {
    std::env::var("FOLLA_BENCH_WALL_COST_WEIGHT")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(PlannerParams::default().wall_cost_weight)
}

fn full_planner(nodes: u32) -> Planner {
    let world = World::new([0.0, 0.0, 10.0, 10.0], vec![]).expect("room");
    let grid = GridMap::from_world(&world, 0.05).expect("grid");
    let params = PlannerParams {
        max_nodes: nodes,
        wall_cost_weight: wall_cost_weight(),
        ..PlannerParams::default()
    };
    let mut p = Planner::from_grid(params, &grid).expect("planner");
    p.set_goal(Vec2::new(9.0, 5.0)).expect("goal");
    while !p.is_full() {
        p.grow_cycle();
    }
    p
}

/// Update CPU times (ms) of one case.
fn run_case(nodes: u32, pedestrians: u32, updates: usize) -> Vec<f64> {
    let start = ThreadTime::now();
    let mut p = full_planner(nodes);
    let grow_ms = start.elapsed().as_secs_f64() * 1e3;
    let mut plan_ms = Vec::new();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    let mut peds = crowd(pedestrians, &mut rng);
    let mut robot = Vec2::new(0.5, 5.0);
    let mut times = Vec::with_capacity(updates);
    for k in 0..updates {
        let t = k as f64 * DT;
        if k % REPLAN_EVERY == 0 {
            let start = ThreadTime::now();
            let plan = p.plan(t, robot, 0.3);
            plan_ms.push(start.elapsed().as_secs_f64() * 1e3);
            if let Ok(PlanOutcome::Found(path)) = plan {
                robot = path
                    .trajectory
                    .sample(t + REPLAN_EVERY as f64 * DT)
                    .position;
            }
        }
        walk(&mut peds);
        let start = ThreadTime::now();
        p.update_obstacles(&peds).expect("update");
        times.push(start.elapsed().as_secs_f64() * 1e3);
    }
    plan_ms.sort_by(f64::total_cmp);
    println!(
        "  {nodes}/{pedestrians}: growth {grow_ms:.1} ms, plans p50 {:.3} max {:.3} ms (n={})",
        percentile(&plan_ms, 0.5),
        percentile(&plan_ms, 1.0),
        plan_ms.len()
    );
    times
}

/// The nearest-rank percentile of ascending samples (`folla_types::stats`).
fn percentile(sorted: &[f64], q: f64) -> f64 {
    folla_types::stats::percentile_sorted(sorted, q).unwrap_or(f64::NAN)
}

/// `$CARGO_TARGET_DIR`, or the target directory holding this bench binary
/// (`<target>/<profile>/deps/…`); `None` for a binary run from elsewhere.
fn target_dir() -> Option<PathBuf> {
    if let Some(d) = std::env::var_os("CARGO_TARGET_DIR") {
        return Some(PathBuf::from(d));
    }
    let exe = std::env::current_exe().ok()?;
    let deps = exe.parent()?;
    if deps.file_name()? != "deps" {
        return None;
    }
    Some(deps.parent()?.parent()?.to_path_buf())
}

fn load_average() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .map(|s| s.split_whitespace().take(3).collect::<Vec<_>>().join(" "))
        .unwrap_or_else(|_| "unknown".into())
}

fn main() {
    let only = std::env::var("FOLLA_BENCH_CASE").ok();
    let updates = std::env::var("FOLLA_BENCH_UPDATES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(DEFAULT_UPDATES);
    println!("node-mode obstacle update (update_obstacles), thread CPU ms");
    println!("load average before: {}", load_average());
    let mut cases = Vec::new();
    for nodes in NODES {
        for peds in PEDESTRIANS {
            let case = format!("{nodes}/{peds}");
            if only.as_ref().is_some_and(|o| *o != case) {
                continue;
            }
            let mut t = run_case(nodes, peds, updates);
            if t.is_empty() {
                continue;
            }
            let mean = t.iter().sum::<f64>() / t.len() as f64;
            t.sort_by(f64::total_cmp);
            let c = Case {
                case,
                p50: percentile(&t, 0.5),
                p99: percentile(&t, 0.99),
                max: t[t.len() - 1],
                n: t.len(),
            };
            println!(
                "{nodes:>6} nodes {peds:>3} pedestrians: p50 {:7.3}  p99 {:7.3}  max {:7.3}  mean {:7.3}  (n {})",
                c.p50, c.p99, c.max, mean, c.n
            );
            cases.push(c);
        }
    }
    println!("load average after: {}", load_average());
    let report = Report {
        name: "planner_update",
        unit: "ms",
        cases,
    };
    let Some(dir) = target_dir().map(|d| d.join("folla-bench")) else {
        eprintln!("no target directory found; JSON not written");
        return;
    };
    let path = dir.join("planner_update.json");
    let written = std::fs::create_dir_all(&dir).and_then(|()| {
        let json = serde_json::to_string_pretty(&report).map_err(std::io::Error::other)?;
        std::fs::write(&path, json)
    });
    match written {
        Ok(()) => println!("wrote {}", path.display()),
        Err(e) => eprintln!("could not write {}: {e}", path.display()),
    }
}
