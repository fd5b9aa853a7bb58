//! Bad input is refused with a clear reason, never a panic.

use folla_planner::{GoalRefused, PlanOutcome, Planner, PlannerError, PlannerParams};
use folla_types::{GridError, Obstacle, ObstacleError, Polygon, Vec2, World};

fn room() -> Planner {
    let pillar = Polygon::new(vec![
        Vec2::new(4.0, 2.0),
        Vec2::new(6.0, 2.0),
        Vec2::new(6.0, 3.0),
        Vec2::new(4.0, 3.0),
    ]);
    let world = World::new([0.0, 0.0, 10.0, 5.0], vec![pillar]).unwrap();
    Planner::from_world(PlannerParams::default(), world).unwrap()
}

#[test]
fn nan_goal_is_refused() {
    let mut p = room();
    let e = p.set_goal(Vec2::new(f64::NAN, 1.0)).unwrap_err();
    assert!(matches!(
        e,
        PlannerError::Goal(GoalRefused::NotFinite { .. })
    ));
    assert!(e.to_string().contains("not a finite point"), "{e}");
    let e = p.set_goal(Vec2::new(1.0, f64::INFINITY)).unwrap_err();
    assert!(matches!(
        e,
        PlannerError::Goal(GoalRefused::NotFinite { .. })
    ));
    assert_eq!(p.goal(), None);
}

#[test]
fn goal_in_an_obstacle_or_outside_is_refused_and_the_old_goal_kept() {
    let mut p = room();
    p.set_goal(Vec2::new(8.0, 1.0)).unwrap();
    // The pillar's centre is 0.95 m from any point the chair fits (0.5 m to its edge, then
    // the 0.45 m radius): beyond the 0.5 m goal tolerance.
    let e = p.set_goal(Vec2::new(5.0, 2.5)).unwrap_err();
    assert!(
        matches!(e, PlannerError::Goal(GoalRefused::InObstacle { tolerance, .. }) if tolerance == 0.5),
        "{e}"
    );
    assert!(e.to_string().contains("goal_tolerance 0.5 m"), "{e}");
    let e = p.set_goal(Vec2::new(12.0, 1.0)).unwrap_err();
    assert!(
        matches!(e, PlannerError::Goal(GoalRefused::OutsideMap { .. })),
        "{e}"
    );
    let e = p
        .set_goal_in_frame("odom", Vec2::new(8.0, 1.0))
        .unwrap_err();
    assert!(
        matches!(e, PlannerError::Goal(GoalRefused::WrongFrame { .. })),
        "{e}"
    );
    assert_eq!(p.goal(), Some(Vec2::new(8.0, 1.0)));
}

#[test]
fn goal_within_goal_tolerance_of_free_space_is_moved_to_the_nearest_free_point() {
    let mut p = room();
    // 0.15 m inside the pillar's inflation (its west face at x = 4, radius 0.45 m).
    let placed = p.set_goal(Vec2::new(3.7, 2.5)).unwrap();
    assert!(
        (placed.x - 3.55).abs() <= 0.011 && (placed.y - 2.5).abs() < 0.006,
        "{placed:?}"
    );
    assert_eq!(p.goal(), Some(placed));
    assert_eq!(p.requested_goal(), Some(Vec2::new(3.7, 2.5)));
    // 0.25 m inside the east wall's (x = 10).
    let placed = p.set_goal(Vec2::new(9.8, 1.0)).unwrap();
    assert!(
        (placed.x - 9.55).abs() <= 0.011 && (placed.y - 1.0).abs() < 0.006,
        "{placed:?}"
    );
    // Into a corner: both walls' inflations, the nearest free point is on the diagonal.
    let placed = p.set_goal(Vec2::new(9.7, 4.7)).unwrap();
    assert!(
        (placed - Vec2::new(9.55, 4.55)).norm() <= 0.015,
        "{placed:?}"
    );
    // A free goal stays where it is.
    assert_eq!(
        p.set_goal(Vec2::new(2.0, 1.0)).unwrap(),
        Vec2::new(2.0, 1.0)
    );
}

#[test]
fn goal_tolerance_zero_refuses_every_goal_in_an_inflated_obstacle() {
    let world = World::new([0.0, 0.0, 10.0, 5.0], vec![]).unwrap();
    let params = PlannerParams {
        goal_tolerance: 0.0,
        ..PlannerParams::default()
    };
    let mut p = Planner::from_world(params, world).unwrap();
    let e = p.set_goal(Vec2::new(9.8, 1.0)).unwrap_err();
    assert!(
        matches!(e, PlannerError::Goal(GoalRefused::InObstacle { .. })),
        "{e}"
    );
    assert_eq!(p.goal(), None);
}

#[test]
fn malformed_maps_are_refused() {
    let params = PlannerParams::default();
    let e =
        Planner::from_occupancy(params.clone(), 0.0, 2, 2, Vec2::zeros(), vec![0; 4]).unwrap_err();
    assert_eq!(e, PlannerError::Map(GridError::BadResolution(0.0)));
    assert!(e.to_string().contains("resolution"), "{e}");
    let e = Planner::from_occupancy(params.clone(), f64::NAN, 2, 2, Vec2::zeros(), vec![0; 4])
        .unwrap_err();
    assert!(matches!(e, PlannerError::Map(GridError::BadResolution(_))));
    let e =
        Planner::from_occupancy(params.clone(), 0.05, 3, 2, Vec2::zeros(), vec![0; 5]).unwrap_err();
    assert!(matches!(
        e,
        PlannerError::Map(GridError::SizeMismatch {
            got: 5,
            expected: 6,
            ..
        })
    ));
    assert!(e.to_string().contains("3 × 2"), "{e}");
    let e = Planner::from_occupancy(params.clone(), 0.05, 0, 0, Vec2::zeros(), vec![]).unwrap_err();
    assert_eq!(e, PlannerError::Map(GridError::Empty));
    // A well-formed map is accepted and plans.
    let mut data = vec![0i8; 100 * 60];
    for c in 0..100 {
        data[c] = 100;
        data[59 * 100 + c] = 100;
    }
    let mut p = Planner::from_occupancy(params, 0.05, 100, 60, Vec2::zeros(), data).unwrap();
    p.set_goal(Vec2::new(4.0, 1.5)).unwrap();
    p.grow(500);
    assert!(matches!(
        p.plan(0.0, Vec2::new(1.0, 1.5), 0.0).unwrap(),
        PlanOutcome::Found(_)
    ));
}

#[test]
fn bad_obstacles_are_refused_whole() {
    let mut p = room();
    p.set_goal(Vec2::new(8.0, 1.0)).unwrap();
    let good = Obstacle::new(1, Vec2::new(2.0, 1.0), Vec2::zeros(), 0.3);
    p.update_obstacles(&[good]).unwrap();
    let neg = Obstacle::new(2, Vec2::new(3.0, 1.0), Vec2::zeros(), -0.1);
    let e = p.update_obstacles(&[good, neg]).unwrap_err();
    assert!(matches!(
        e,
        PlannerError::Obstacle(ObstacleError::NegativeRadius { id: 2, .. })
    ));
    assert!(e.to_string().contains("negative"), "{e}");
    let nan = Obstacle::new(3, Vec2::new(f64::NAN, 1.0), Vec2::zeros(), 0.3);
    let e = p.update_obstacles(&[nan]).unwrap_err();
    assert!(matches!(
        e,
        PlannerError::Obstacle(ObstacleError::NonFinite { id: 3 })
    ));
    let e = p.update_obstacles(&[good, good]).unwrap_err();
    assert_eq!(e, PlannerError::DuplicateObstacleId(1));
    // The refused updates changed nothing.
    assert_eq!(p.markers().virtual_boxes.len(), 1);
}

#[test]
fn bad_replan_inputs_and_blocked_starts() {
    let mut p = room();
    assert_eq!(
        p.plan(0.0, Vec2::new(1.0, 1.0), 0.0).unwrap(),
        PlanOutcome::NoGoal
    );
    p.set_goal(Vec2::new(8.0, 1.0)).unwrap();
    p.grow(300);
    assert!(matches!(
        p.plan(f64::NAN, Vec2::new(1.0, 1.0), 0.0),
        Err(PlannerError::NonFiniteInput { what: "time" })
    ));
    assert!(matches!(
        p.plan(0.0, Vec2::new(1.0, 1.0), f64::NAN),
        Err(PlannerError::NonFiniteInput { what: "speed" })
    ));
    assert!(matches!(
        p.plan(0.0, Vec2::new(5.0, 2.5), 0.0).unwrap(),
        PlanOutcome::StartBlocked { .. }
    ));
}

#[test]
fn bad_parameters_are_refused() {
    let world = World::new([0.0, 0.0, 10.0, 5.0], vec![]).unwrap();
    let params = PlannerParams {
        cruise_speed: -1.0,
        ..Default::default()
    };
    let e = Planner::from_world(params, world).unwrap_err();
    assert!(
        matches!(e, PlannerError::Param(ref pe) if pe.name == "cruise_speed"),
        "{e}"
    );
}
