//! folla's RRTx on the OMPL comparison world (`ompl_bench/world_blocks.txt`): path cost at
//! 0.1, 0.5 and 2 s of planning and the first time it is within 5 % of the optimum (the
//! visibility-graph shortest path, printed for the OMPL harness).
//!
//! `cargo bench -p folla_planner --no-default-features --bench compare [-- SEEDS]`

#[path = "../tests/common/mod.rs"]
mod common;

use folla_planner::{PlanOutcome, Planner, PlannerParams};
use folla_types::Vec2;
use std::time::Instant;

fn main() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/ompl_bench/world_blocks.txt");
    let text = std::fs::read_to_string(path).expect("world file");
    let (mut blocks, mut start, mut goal) = (Vec::new(), Vec2::zeros(), Vec2::zeros());
    let mut size = 10.0;
    for line in text.lines() {
        let f: Vec<&str> = line.split_whitespace().collect();
        let num = |i: usize| f[i].parse::<f64>().expect("number");
        match f.first() {
            Some(&"bounds") => size = num(3),
            Some(&"start") => start = Vec2::new(num(1), num(2)),
            Some(&"goal") => goal = Vec2::new(num(1), num(2)),
            Some(&"block") => blocks.push([num(1), num(2), num(3), num(4)]),
            _ => {}
        }
    }
    let optimum = common::visibility_shortest(start, goal, &blocks);
    println!("optimum (visibility graph): {optimum:.4} m");
    let seeds: Vec<u64> = std::env::args()
        .skip(1)
        .filter_map(|a| a.parse().ok())
        .collect();
    let seeds = if seeds.is_empty() {
        vec![1, 2, 3, 4, 5]
    } else {
        seeds
    };
    for seed in seeds {
        let params = PlannerParams {
            wheelchair_radius: 0.0,
            seed,
            ..Default::default()
        };
        let mut p = Planner::from_world(params, common::world_of(size, &blocks)).expect("world");
        let t0 = Instant::now();
        p.set_goal(goal).expect("goal");
        let checkpoints = [0.1, 0.5, 2.0];
        let mut cost_at = [f64::NAN; 3];
        let mut within = f64::NAN;
        let mut next = 0;
        while next < 3 {
            p.grow(50);
            let cost = match p.plan(0.0, start, 0.0).expect("plan") {
                PlanOutcome::Found(path) => path.length,
                _ => f64::NAN,
            };
            let t = t0.elapsed().as_secs_f64();
            if within.is_nan() && cost <= 1.05 * optimum {
                within = t;
            }
            while next < 3 && t >= checkpoints[next] {
                cost_at[next] = cost;
                next += 1;
            }
        }
        println!(
            "folla rrtx seed {seed}: cost@0.1s {:.4} cost@0.5s {:.4} cost@2s {:.4} within5% {within:.3} s ({} nodes)",
            cost_at[0],
            cost_at[1],
            cost_at[2],
            p.stats().map_or(0, |s| s.nodes)
        );
    }
}
