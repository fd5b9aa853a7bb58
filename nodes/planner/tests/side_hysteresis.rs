//! The side hysteresis of replans: a route that passes a person on the other side than the
//! current route is taken only when it is clearly cheaper, or when the current side is
//! blocked; `Planner::side_changes` counts the plans that changed side.
//!
//! The room is 10 × 6 m; the chair replans from (3, 3) to the goal (7, 3) around a person
//! standing near (5, 3). Standing 0.3 m north of the line, the way south of them is ≈ 10 %
//! shorter than the way north (4.10 m against 4.52 m: passing at their box's radius, 0.75 m),
//! and the other way round 0.3 m south: the perception noise of a tracked person, which made
//! the replans alternate between the two sides.

use folla_planner::{PlanOutcome, PlannedPath, Planner, PlannerParams, RouteChoice};
use folla_types::{Obstacle, Vec2, World};

fn start() -> Vec2 {
    Vec2::new(3.0, 3.0)
}

fn planner(side_switch_margin: f64) -> Planner {
    let world = World::new([0.0, 0.0, 10.0, 6.0], vec![]).unwrap();
    let params = PlannerParams {
        side_switch_margin,
        seed: 3,
        ..Default::default()
    };
    let mut p = Planner::from_world(params, world).unwrap();
    p.set_goal(Vec2::new(7.0, 3.0)).unwrap();
    p.grow(6000);
    p
}

fn standing(id: u32, x: f64, y: f64) -> Obstacle {
    Obstacle::new(id, Vec2::new(x, y), Vec2::zeros(), 0.3)
}

fn plan(p: &mut Planner, people: &[Obstacle]) -> PlannedPath {
    p.update_obstacles(people).unwrap();
    match p.plan(0.0, start(), 0.0).unwrap() {
        PlanOutcome::Found(path) => path,
        other => panic!("no path: {}", other.message()),
    }
}

/// Where the route crosses x = 5 (the person's x), m.
fn y_at_5(path: &PlannedPath) -> f64 {
    path.waypoints
        .windows(2)
        .find(|w| (w[0].x - 5.0) * (w[1].x - 5.0) <= 0.0 && w[0].x != w[1].x)
        .map(|w| w[0].y + (w[1].y - w[0].y) * (5.0 - w[0].x) / (w[1].x - w[0].x))
        .expect("the route crosses x = 5")
}

/// Ten replans with the person jittering ±0.3 m about the line: (side changes, the sides
/// taken, north = true).
fn jitter(p: &mut Planner) -> (u32, Vec<bool>) {
    let mut sides = Vec::new();
    for k in 0..10 {
        let y = if k % 2 == 0 { 3.3 } else { 2.7 };
        let path = plan(p, &[standing(1, 5.0, y)]);
        sides.push(y_at_5(&path) > y);
    }
    (p.side_changes(), sides)
}

#[test]
fn without_hysteresis_the_replans_flip_flop_around_a_jittering_person() {
    let mut p = planner(0.0);
    let (changes, sides) = jitter(&mut p);
    eprintln!("without the margin: {changes} side changes in 10 plans: {sides:?}");
    // The cheapest side alternates with the jitter, and each replan takes it.
    assert!(changes >= 7, "{changes} side changes: {sides:?}");
    assert!(!sides[0], "south of a person north of the line");
}

#[test]
fn with_the_default_margin_the_route_keeps_its_side() {
    let mut p = planner(PlannerParams::default().side_switch_margin);
    let (changes, sides) = jitter(&mut p);
    assert_eq!(changes, 0, "{sides:?}");
    assert!(sides.iter().all(|s| !s), "{sides:?}");
    // The replans that found the other side cheaper said why they kept this one.
    let path = plan(&mut p, &[standing(1, 5.0, 2.7)]);
    assert_eq!(path.route, RouteChoice::Kept);
    let path = plan(&mut p, &[standing(1, 5.0, 3.3)]);
    assert_eq!(path.route, RouteChoice::SameSide);
}

/// The rule itself, on two planners with the same tree (same seed and inputs: the
/// hysteresis never touches the tree): after the person steps 0.6 m south, the best way on
/// the old side squeezes south of them at ≈ 4.5 m, the way north is ≈ 4.1 m — cheaper by
/// more than 5 % and less than 20 %.
#[test]
fn the_other_side_is_taken_when_cheaper_by_the_margin_and_counted() {
    let mut keen = planner(0.05);
    let mut calm = planner(0.2);
    for p in [&mut keen, &mut calm] {
        let first = plan(p, &[standing(1, 5.0, 3.3)]);
        assert_eq!(first.route, RouteChoice::First);
        assert!(y_at_5(&first) < 3.3);
    }
    let switched = plan(&mut keen, &[standing(1, 5.0, 2.7)]);
    let kept = plan(&mut calm, &[standing(1, 5.0, 2.7)]);
    assert_eq!(switched.route, RouteChoice::ChangedSide);
    assert_eq!(kept.route, RouteChoice::Kept);
    assert!(y_at_5(&switched) > 2.7 && y_at_5(&kept) < 2.7);
    assert!(
        switched.cost * 1.05 < kept.cost && kept.cost <= switched.cost * 1.2,
        "north {} south {}",
        switched.cost,
        kept.cost
    );
    assert_eq!((keen.side_changes(), calm.side_changes()), (1, 0));
}

#[test]
fn a_blocked_side_is_left_whatever_the_margin() {
    let mut p = planner(10.0);
    let first = plan(&mut p, &[standing(1, 5.0, 3.2)]);
    assert!(y_at_5(&first) < 3.2);
    // Two more people close the south side: their boxes (0.75 m) overlap down to the wall.
    let wall = [
        standing(1, 5.0, 3.2),
        standing(2, 5.0, 1.8),
        standing(3, 5.0, 0.6),
    ];
    let path = plan(&mut p, &wall);
    assert_eq!(path.route, RouteChoice::ChangedSide);
    assert!(y_at_5(&path) > 3.2);
    assert_eq!(p.side_changes(), 1);
    // A new goal starts the count again.
    p.set_goal(Vec2::new(8.0, 3.0)).unwrap();
    assert_eq!(p.side_changes(), 0);
}
