//! Path quality against a visibility graph that knows the optimum.

mod common;

use common::*;
use folla_planner::{PlanOutcome, Planner, PlannerParams};
use folla_types::Vec2;

fn point_robot(seed: u64) -> PlannerParams {
    PlannerParams {
        wheelchair_radius: 0.0,
        seed,
        ..Default::default()
    }
}

#[test]
fn visibility_graph_checker_by_hand() {
    // One 2 × 2 block between start and goal: around it via two corners.
    let b = [4.0, 4.0, 6.0, 6.0];
    let s = Vec2::new(3.0, 5.0);
    let g = Vec2::new(7.0, 5.0);
    let want = 2.0 * (1.0f64 + 1.0).sqrt() + 2.0;
    assert!((visibility_shortest(s, g, &[b]) - want).abs() < 1e-12);
    assert!(crosses_interior(s, g, b));
    assert!(!crosses_interior(
        Vec2::new(4.0, 3.0),
        Vec2::new(4.0, 7.0),
        b
    ));
}

#[test]
fn path_cost_within_5_percent_of_optimal_at_10000_samples() {
    let start = Vec2::new(0.5, 0.5);
    let goal = Vec2::new(9.5, 9.5);
    for seed in [11u64, 12, 13] {
        // Blocks across the diagonal, then random ones around them.
        let mut blocks: Vec<Block> = vec![[2.0, 2.6, 3.4, 4.0], [4.2, 3.9, 6.0, 5.7]];
        for b in random_blocks(seed, 10.0, 12, &[start, goal]) {
            let apart = blocks.iter().all(|o| {
                b[0] > o[2] + 0.3 || b[2] + 0.3 < o[0] || b[1] > o[3] + 0.3 || b[3] + 0.3 < o[1]
            });
            if apart && blocks.len() < 8 {
                blocks.push(b);
            }
        }
        assert!(blocks.len() >= 5, "world {seed} too empty");
        let optimum = visibility_shortest(start, goal, &blocks);
        let straight = (goal - start).norm();
        assert!(
            optimum > straight + 0.1,
            "world {seed}: the blocks do not matter"
        );
        let mut planner = Planner::from_world(point_robot(seed), world_of(10.0, &blocks)).unwrap();
        planner.set_goal(goal).unwrap();
        let grown = planner.grow(10_000);
        let PlanOutcome::Found(path) = planner.plan(0.0, start, 0.0).unwrap() else {
            panic!("world {seed}: no path");
        };
        let ratio = path.length / optimum;
        println!(
            "world {seed}: {} blocks, {} nodes, optimum {optimum:.3} m, RRTx {:.3} m, ratio {ratio:.4}",
            blocks.len(),
            grown.added,
            path.length
        );
        assert!(
            path.length >= optimum - 1e-9,
            "beat the optimum: {}",
            path.length
        );
        assert!(ratio <= 1.05, "world {seed}: ratio {ratio}");
        // Every leg is collision-free.
        for w in path.waypoints.windows(2) {
            for b in &blocks {
                assert!(!crosses_interior(w[0], w[1], *b));
            }
        }
        planner.rrtx().unwrap().check_invariants().unwrap();
    }
}

#[test]
fn inflated_grid_map_path_is_bracketed_by_visibility_graphs() {
    // The wheelchair (r = 0.45) on an occupancy grid rendered from a block world. Its free
    // space lies between the blocks grown by r as squares (less free space: an upper bound
    // on the optimum) and smaller grown blocks (a lower bound); grid rounding is absorbed by
    // one cell of margin.
    let r = 0.45;
    let res = 0.05;
    let start = Vec2::new(1.0, 1.0);
    let goal = Vec2::new(9.0, 9.0);
    let blocks = random_blocks(5, 10.0, 5, &[start, goal]);
    let world = world_of(10.0, &blocks);
    let grid = folla_types::GridMap::from_world(&world, res).unwrap();
    // The bounds are on the shortest path's length: the clearance cost (which trades length
    // for distance from the blocks) is off.
    let params = PlannerParams {
        seed: 5,
        wall_cost_weight: 0.0,
        ..Default::default()
    };
    let mut planner = Planner::from_grid(params, &grid).unwrap();
    planner.set_goal(goal).unwrap();
    planner.grow(10_000);
    let PlanOutcome::Found(path) = planner.plan(0.0, start, 0.0).unwrap() else {
        panic!("no path");
    };
    // Walls grown by r too: shrink the room.
    let m = r + res;
    let upper_blocks: Vec<Block> = blocks
        .iter()
        .map(|b| [b[0] - m, b[1] - m, b[2] + m, b[3] + m])
        .collect();
    let upper = visibility_shortest(start, goal, &upper_blocks);
    // Lower bound: the square grown by (r - res) / √2 has its corners at r - res from the
    // block's, so it lies inside the block grown by r - res (rounded corners).
    let k = (r - res) / 2f64.sqrt();
    let lower_blocks: Vec<Block> = blocks
        .iter()
        .map(|b| [b[0] - k, b[1] - k, b[2] + k, b[3] + k])
        .collect();
    let lower = visibility_shortest(start, goal, &lower_blocks);
    println!(
        "grid: lower {lower:.3} m, RRTx {:.3} m, upper {upper:.3} m",
        path.length
    );
    assert!(path.length >= lower - 1e-9, "{} < {lower}", path.length);
    assert!(
        path.length <= 1.05 * upper,
        "{} > 1.05 × {upper}",
        path.length
    );
    for w in &path.waypoints {
        assert!(planner.static_map().point_free(*w));
    }
}
