//! `/plan`'s poses keep the wheelchair clear of walls between them: on random rooms with
//! pillars and thin inner walls (whose ends paths wrap around), every straight segment
//! between consecutive published poses keeps at least the wheelchair radius from every wall
//! piece, for plans from rest and from a moving chair, among pedestrians.

mod common;

use common::*;
use folla_planner::collision::distance_segment_segment;
use folla_planner::{PlanOutcome, Planner, PlannerParams};
use folla_types::{GridMap, Obstacle, Vec2, World};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const RADIUS: f64 = 0.45;

/// A 10 × 10 m room with a thin wall from the bottom (x = 3.5) and one from the top
/// (x = 6.5), each ending 3.5 m short of the far wall, and three 0.5 m pillars placed at
/// random where they leave every way at least 1.1 m wide (so that the rooms are passable on
/// a grid too).
fn room(seed: u64) -> World {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let thin = |x: f64, y0: f64, y1: f64| block_polygon([x - 0.05, y0, x + 0.05, y1]);
    let pillar = |x: f64, y: f64| block_polygon([x - 0.25, y - 0.25, x + 0.25, y + 0.25]);
    let obstacles = vec![
        thin(3.5, 0.0, 6.5),
        thin(6.5, 3.5, 10.0),
        pillar(rng.gen_range(1.6..1.9), rng.gen_range(2.0..5.0)),
        pillar(rng.gen_range(4.8..5.2), rng.gen_range(2.0..8.0)),
        pillar(rng.gen_range(8.1..8.4), rng.gen_range(5.0..8.0)),
    ];
    World::new([0.0, 0.0, 10.0, 10.0], obstacles).unwrap()
}

/// The least distance from the segment `a`–`b` to any wall piece of `world`.
fn clearance(world: &World, a: Vec2, b: Vec2) -> f64 {
    world
        .segments()
        .iter()
        .map(|s| distance_segment_segment(a, b, s.a, s.b))
        .fold(f64::INFINITY, f64::min)
}

/// Whether `q` lies on the segment `s[0]`–`s[1]` (to rounding).
fn on(q: Vec2, s: &[Vec2]) -> bool {
    folla_planner::collision::distance_point_segment(q, s[0], s[1]) < 1e-9
}

/// Plans from the start, then from points along each plan (replans from a chair moving at
/// 0.4 m/s), among a few pedestrians; returns the least clearance over all published pose
/// segments and the number of segments checked.
fn least_clearance(mut planner: Planner, world: &World, seed: u64) -> (f64, usize) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    planner.set_goal(Vec2::new(9.0, 9.0)).unwrap();
    planner.grow(4000);
    let peds: Vec<Obstacle> = (0..4)
        .map(|i| {
            let p = Vec2::new(rng.gen_range(1.0..9.0), rng.gen_range(1.0..9.0));
            let v = Vec2::new(rng.gen_range(-0.5..0.5), rng.gen_range(-0.5..0.5));
            Obstacle::new(i, p, v, 0.3)
        })
        // Clear of walls by more than their box (0.75 m) and the chair (0.45 m), so that no
        // one closes a way.
        .filter(|o| world.clearance(o.position) > 1.45)
        .filter(|o| (o.position - Vec2::new(1.0, 1.0)).norm() > 1.5)
        .filter(|o| (o.position - Vec2::new(9.0, 9.0)).norm() > 1.5)
        .collect();
    planner.update_obstacles(&peds).unwrap();
    let (mut least, mut checked) = (f64::INFINITY, 0);
    let mut from = vec![(Vec2::new(1.0, 1.0), 0.0)];
    while let Some((start, speed)) = from.pop() {
        let path = match planner.plan(0.0, start, speed).unwrap() {
            PlanOutcome::Found(path) => path,
            // A replan may start in a pedestrian's box; the first plan must succeed.
            other if speed > 0.0 => {
                eprintln!("replan from {start:?}: {}", other.message());
                continue;
            }
            other => panic!("seed {seed}: {}", other.message()),
        };
        let pts = path.trajectory.points();
        for w in pts.windows(2) {
            let (a, b) = (w[0].position, w[1].position);
            // By construction: the two poses lie on one segment of the path, which the
            // planner checked against the walls (no chord across a corner).
            assert!(
                path.waypoints.windows(2).any(|s| on(a, s) && on(b, s)),
                "seed {seed}: poses {a:?} → {b:?} cut a corner of the path"
            );
            least = least.min(clearance(world, a, b));
            checked += 1;
        }
        // A few replans from along the first plan.
        if speed == 0.0 {
            for k in (7..pts.len()).step_by(23) {
                from.push((pts[k].position, 0.4));
            }
        }
    }
    (least, checked)
}

/// The clearance cost off: the property must hold by construction, not because the cost
/// keeps paths away from the walls.
fn params(seed: u64) -> PlannerParams {
    PlannerParams {
        seed,
        wall_cost_weight: 0.0,
        ..Default::default()
    }
}

#[test]
fn pose_segments_keep_the_radius_from_every_wall_on_the_exact_map() {
    let mut total = 0;
    for seed in 1..=6 {
        let world = room(seed);
        let planner = Planner::from_world(params(seed), world.clone()).unwrap();
        let (least, checked) = least_clearance(planner, &world, seed);
        assert!(checked > 200, "seed {seed}: only {checked} segments");
        assert!(
            least >= RADIUS,
            "seed {seed}: a pose segment passes {least:.4} m from a wall"
        );
        total += checked;
    }
    assert!(total > 2000, "{total}");
}

/// On an occupancy grid the walls are known to a cell: a free cell's centre is at least
/// `radius + resolution / 2` from every occupied cell's centre, so a point of it is at least
/// `radius + resolution / 2 − √2 · resolution` from the wall (half a diagonal each for the
/// point in its cell and the wall in its cell), less a quarter cell between the edge test's
/// samples. The segments between poses lie on the checked edges, so they keep that much.
#[test]
fn pose_segments_keep_the_radius_less_the_grid_rounding_on_an_occupancy_grid() {
    let res = 0.05;
    let tolerance = res * (2f64.sqrt() + 0.25) - res / 2.0;
    let mut least_all = f64::INFINITY;
    for seed in 1..=6 {
        let world = room(seed);
        let grid = GridMap::from_world(&world, res).unwrap();
        let planner = Planner::from_grid(params(seed), &grid).unwrap();
        let (least, checked) = least_clearance(planner, &world, seed);
        assert!(checked > 200, "seed {seed}: only {checked} segments");
        assert!(
            least >= RADIUS - tolerance,
            "seed {seed}: a pose segment passes {least:.4} m from a wall"
        );
        least_all = least_all.min(least);
    }
    eprintln!("least clearance on the grid: {least_all:.4} m (tolerance {tolerance:.4} m)");
}
