//! Property tests: after random sequences of pedestrian additions, removals and moves (cost
//! changes), interleaved with growth and replans, the RRTx invariants hold.

mod common;

use common::*;
use folla_planner::{PlanOutcome, Planner, PlannerParams};
use folla_types::{Obstacle, Vec2};
use proptest::prelude::*;

#[derive(Debug, Clone)]
enum Op {
    Add {
        x: f64,
        y: f64,
        vx: f64,
        vy: f64,
        r: f64,
    },
    Remove(usize),
    Move {
        i: usize,
        dx: f64,
        dy: f64,
        vx: f64,
        vy: f64,
    },
    Grow(u32),
    Replan {
        x: f64,
        y: f64,
    },
}

fn op() -> impl Strategy<Value = Op> {
    prop_oneof![
        3 => (0.3..5.7f64, 0.3..5.7f64, -0.6..0.6f64, -0.6..0.6f64, 0.0..0.4f64)
            .prop_map(|(x, y, vx, vy, r)| Op::Add { x, y, vx, vy, r }),
        1 => (0usize..8).prop_map(Op::Remove),
        4 => (0usize..8, -0.3..0.3f64, -0.3..0.3f64, -0.6..0.6f64, -0.6..0.6f64)
            .prop_map(|(i, dx, dy, vx, vy)| Op::Move { i, dx, dy, vx, vy }),
        1 => (1u32..60).prop_map(Op::Grow),
        2 => (0.3..5.7f64, 0.3..5.7f64).prop_map(|(x, y)| Op::Replan { x, y }),
    ]
}

fn planner(seed: u64, epsilon: f64) -> Planner {
    let params = PlannerParams {
        seed,
        consistency_epsilon: epsilon,
        wheelchair_radius: 0.2,
        prediction_horizon: 2.0,
        ..Default::default()
    };
    let world = world_of(6.0, &[[2.5, 2.5, 3.5, 3.5]]);
    let mut p = Planner::from_world(params, world).unwrap();
    p.set_goal(Vec2::new(5.5, 5.5)).unwrap();
    p.grow(400);
    p
}

/// The path must avoid static obstacles and every current virtual box (the join leg may
/// leave a box the wheelchair is already in).
fn check_path(p: &Planner, peds: &[Obstacle], waypoints: &[Vec2]) -> Result<(), String> {
    let r = p.params().wheelchair_radius;
    for (k, w) in waypoints.windows(2).enumerate() {
        if !p.static_map().segment_free(w[0], w[1]) {
            return Err(format!("leg {k} hits a static obstacle"));
        }
        for o in peds {
            let rb = o.radius + r;
            if k == 0 && (o.position - w[0]).norm() < rb {
                continue;
            }
            let d = folla_planner::collision::distance_point_segment(o.position, w[0], w[1]);
            if d < rb {
                return Err(format!("leg {k} crosses pedestrian {}'s box", o.id));
            }
        }
    }
    Ok(())
}

fn run(seed: u64, epsilon: f64, ops: &[Op]) -> Result<(), TestCaseError> {
    let mut p = planner(seed, epsilon);
    let mut peds: Vec<Obstacle> = Vec::new();
    let mut next_id = 0u32;
    for op in ops {
        match *op {
            Op::Add { x, y, vx, vy, r } => {
                peds.push(Obstacle::new(
                    next_id,
                    Vec2::new(x, y),
                    Vec2::new(vx, vy),
                    r,
                ));
                next_id += 1;
            }
            Op::Remove(i) if !peds.is_empty() => {
                peds.remove(i % peds.len());
            }
            Op::Move { i, dx, dy, vx, vy } if !peds.is_empty() => {
                let n = peds.len();
                let o = &mut peds[i % n];
                o.position += Vec2::new(dx, dy);
                o.velocity = Vec2::new(vx, vy);
            }
            Op::Grow(n) => {
                p.grow(n);
            }
            Op::Replan { x, y } => {
                let start = Vec2::new(x, y);
                if let PlanOutcome::Found(path) = p.plan(0.0, start, 0.0).unwrap() {
                    check_path(&p, &peds, &path.waypoints).map_err(TestCaseError::fail)?;
                    if epsilon == 0.0 {
                        // With ε = 0 the repaired tree is exact at v_bot: its lmc is the
                        // shortest cost over the current graph.
                        let rrtx = p.rrtx().unwrap();
                        let b = rrtx.v_bot().unwrap();
                        let want = rrtx.graph_shortest_costs()[b as usize];
                        let (_, lmc) = rrtx.costs(b);
                        prop_assert!(
                            (lmc - want).abs() <= 1e-9 * (1.0 + want),
                            "v_bot {b}: lmc {lmc} vs shortest {want}"
                        );
                    }
                }
            }
            _ => {}
        }
        if !matches!(op, Op::Grow(_) | Op::Replan { .. }) {
            p.update_obstacles(&peds).unwrap();
        }
        p.rrtx()
            .unwrap()
            .check_invariants()
            .map_err(|e| TestCaseError::fail(format!("after {op:?}: {e}")))?;
    }
    Ok(())
}

proptest! {
    // 40 cases by default; PROPTEST_CASES=N for a longer soak.
    #![proptest_config(ProptestConfig {
        cases: std::env::var("PROPTEST_CASES").ok().and_then(|s| s.parse().ok()).unwrap_or(40),
        ..ProptestConfig::default()
    })]

    #[test]
    fn invariants_hold_under_pedestrian_changes(
        seed in 0u64..1000,
        ops in prop::collection::vec(op(), 1..40),
    ) {
        run(seed, 0.01, &ops)?;
    }

    #[test]
    fn exact_at_v_bot_with_zero_epsilon(
        seed in 0u64..1000,
        ops in prop::collection::vec(op(), 1..30),
    ) {
        run(seed, 0.0, &ops)?;
    }
}

#[test]
fn a_wall_of_pedestrians_cuts_the_goal_off_then_reopens() {
    let mut p = planner(3, 0.01);
    p.grow(1500);
    let start = Vec2::new(0.5, 0.5);
    assert!(matches!(
        p.plan(0.0, start, 0.0).unwrap(),
        PlanOutcome::Found(_)
    ));
    // A ring of standing pedestrians around the goal corner.
    let wall: Vec<Obstacle> = (0..7)
        .map(|i| {
            let a = i as f64 * std::f64::consts::FRAC_PI_2 / 6.0 + std::f64::consts::PI;
            let c = Vec2::new(5.5, 5.5) + Vec2::new(a.cos(), a.sin()) * 1.6;
            Obstacle::new(i, c, Vec2::zeros(), 0.3)
        })
        .chain([
            Obstacle::new(20, Vec2::new(3.9, 6.0), Vec2::zeros(), 0.3),
            Obstacle::new(21, Vec2::new(6.0, 3.9), Vec2::zeros(), 0.3),
        ])
        .collect();
    p.update_obstacles(&wall).unwrap();
    p.rrtx().unwrap().check_invariants().unwrap();
    let out = p.plan(0.0, start, 0.0).unwrap();
    assert!(
        matches!(out, PlanOutcome::NoPath { .. }),
        "expected no path, got {}",
        out.message()
    );
    p.rrtx().unwrap().check_invariants().unwrap();
    // They leave: the tree repairs and the path comes back.
    p.update_obstacles(&[]).unwrap();
    let PlanOutcome::Found(path) = p.plan(0.0, start, 0.0).unwrap() else {
        panic!("path did not come back");
    };
    assert!(path.length > 7.0);
    p.rrtx().unwrap().check_invariants().unwrap();
}

#[test]
fn a_pedestrian_ahead_makes_the_path_bend_around_its_prediction() {
    let params = PlannerParams {
        seed: 2,
        ..Default::default()
    };
    let world = folla_types::World::new([0.0, 0.0, 10.0, 5.0], vec![]).unwrap();
    let mut p = Planner::from_world(params, world).unwrap();
    p.set_goal(Vec2::new(8.0, 2.5)).unwrap();
    p.grow(4000);
    let start = Vec2::new(1.0, 2.5);
    let PlanOutcome::Found(free) = p.plan(0.0, start, 0.0).unwrap() else {
        panic!()
    };
    // A pedestrian walking towards the wheelchair on the straight line.
    let ped = Obstacle::new(1, Vec2::new(5.0, 2.5), Vec2::new(-0.3, 0.0), 0.3);
    let rep = p.update_obstacles(&[ped]).unwrap();
    assert!(rep.increased > 0 && rep.edges_examined >= rep.increased);
    let PlanOutcome::Found(around) = p.plan(0.0, start, 0.0).unwrap() else {
        panic!()
    };
    assert!(around.length > free.length + 0.1);
    let min_d = around
        .waypoints
        .windows(2)
        .map(|w| folla_planner::collision::distance_point_segment(ped.position, w[0], w[1]))
        .fold(f64::INFINITY, f64::min);
    assert!(min_d >= 0.75, "path passes {min_d} m from the pedestrian");
    // Only edges near the pedestrian were examined.
    let total = p.stats().unwrap().edges;
    assert!(
        rep.edges_examined < total / 2,
        "{} of {total}",
        rep.edges_examined
    );
}

#[test]
fn a_long_crowd_run_exercises_every_update_branch() {
    // 10 pedestrians walking for 150 perception updates (15 Hz) through a 6 × 6 room while
    // the graph grows and the wheelchair replans; the tallies show that appearing,
    // vanishing and cost-change branches all ran, and the invariants hold throughout.
    use rand::{Rng, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(9);
    let mut p = planner(9, 0.01);
    p.grow(1500);
    let mut peds: Vec<Obstacle> = (0..10)
        .map(|i| {
            Obstacle::new(
                i,
                Vec2::new(rng.gen_range(0.5..5.5), rng.gen_range(0.5..5.5)),
                Vec2::new(rng.gen_range(-0.5..0.5), rng.gen_range(-0.5..0.5)),
                0.3,
            )
        })
        .collect();
    let (mut inc, mut dec, mut orphaned, mut found, mut no_path) = (0, 0, 0, 0, 0);
    let mut robot = Vec2::new(0.5, 0.5);
    for step in 0..150 {
        for o in peds.iter_mut() {
            o.position += o.velocity / 15.0;
            if !(0.3..5.7).contains(&o.position.x) {
                o.velocity.x = -o.velocity.x;
            }
            if !(0.3..5.7).contains(&o.position.y) {
                o.velocity.y = -o.velocity.y;
            }
        }
        // Track 7 appears late, track 3 vanishes midway.
        let visible: Vec<Obstacle> = peds
            .iter()
            .filter(|o| !((o.id == 7 && step < 50) || (o.id == 3 && step > 80)))
            .copied()
            .collect();
        let rep = p.update_obstacles(&visible).unwrap();
        inc += rep.increased;
        dec += rep.decreased;
        orphaned += rep.orphaned;
        p.grow(20);
        if step % 5 == 0 {
            match p.plan(step as f64 / 15.0, robot, 0.3).unwrap() {
                PlanOutcome::Found(path) => {
                    found += 1;
                    check_path(&p, &visible, &path.waypoints).unwrap();
                    robot = path.trajectory.sample(step as f64 / 15.0 + 1.0).position;
                }
                _ => no_path += 1,
            }
        }
        p.rrtx().unwrap().check_invariants().unwrap();
    }
    println!(
        "increased {inc}, decreased {dec}, orphaned {orphaned}, found {found}, no path {no_path}"
    );
    assert!(inc > 1000 && dec > 1000 && orphaned > 10 && found > 10);
}
