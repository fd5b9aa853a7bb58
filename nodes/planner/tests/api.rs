//! The public API as the node uses it: parameters from ROS YAML, goals re-rooting the tree,
//! growth, markers.

use folla_planner::{PlanOutcome, Planner, PlannerParams};
use folla_types::{NodeParameters, Obstacle, Polygon, Vec2, World};

#[test]
fn params_load_from_ros_yaml_and_refuse_unknown_names() {
    let yaml = "
global_planner:
  ros__parameters:
    prediction_horizon: 2.5
    cruise_speed: 0.4
    seed: 7
";
    let doc: serde_yaml_ng::Value = serde_yaml_ng::from_str(yaml).unwrap();
    let params: PlannerParams =
        serde_yaml_ng::from_value(doc["global_planner"]["ros__parameters"].clone()).unwrap();
    assert_eq!(params.prediction_horizon, 2.5);
    assert_eq!(params.cruise_speed, 0.4);
    assert_eq!(params.seed, 7);
    assert_eq!(params.tau, PlannerParams::default().tau);
    assert!(params.validate().is_ok());
    let bad: Result<PlannerParams, _> = serde_yaml_ng::from_str("cruise_sped: 0.4");
    assert!(bad.unwrap_err().to_string().contains("cruise_sped"));
    // Defaults round-trip.
    let text = serde_yaml_ng::to_string(&PlannerParams::default()).unwrap();
    let back: PlannerParams = serde_yaml_ng::from_str(&text).unwrap();
    assert_eq!(back, PlannerParams::default());
}

fn hallway() -> Planner {
    let block = Polygon::new(vec![
        Vec2::new(4.0, 0.0),
        Vec2::new(5.0, 0.0),
        Vec2::new(5.0, 1.0),
        Vec2::new(4.0, 1.0),
    ]);
    let world = World::new([0.0, 0.0, 10.0, 5.0], vec![block]).unwrap();
    Planner::from_world(PlannerParams::default(), world).unwrap()
}

#[test]
fn a_new_goal_re_roots_the_tree_keeping_its_density() {
    let mut p = hallway();
    p.set_goal(Vec2::new(7.0, 2.0)).unwrap();
    p.grow(3000);
    let before = p.stats().unwrap().nodes;
    p.set_goal(Vec2::new(1.0, 4.0)).unwrap();
    let rrtx = p.rrtx().unwrap();
    assert_eq!(rrtx.position(rrtx.goal()), Vec2::new(1.0, 4.0));
    assert_eq!(rrtx.costs(rrtx.goal()), (0.0, 0.0));
    let after = p.stats().unwrap().nodes;
    assert!(
        after as f64 > 0.95 * before as f64,
        "{after} of {before} nodes kept"
    );
    rrtx.check_invariants().unwrap();
    let PlanOutcome::Found(path) = p.plan(0.0, Vec2::new(9.0, 1.0), 0.0).unwrap() else {
        panic!()
    };
    assert_eq!(*path.waypoints.last().unwrap(), Vec2::new(1.0, 4.0));
    let straight = (Vec2::new(1.0, 4.0) - Vec2::new(9.0, 1.0)).norm();
    assert!(
        path.length < 1.05 * straight + 0.3,
        "{} vs {straight}",
        path.length
    );
}

#[test]
fn same_seed_same_plan() {
    let run = || {
        let mut p = hallway();
        p.set_goal(Vec2::new(7.0, 2.0)).unwrap();
        p.grow(1000);
        p.update_obstacles(&[Obstacle::new(
            4,
            Vec2::new(3.0, 2.5),
            Vec2::new(0.2, 0.0),
            0.3,
        )])
        .unwrap();
        p.grow(200);
        match p.plan(1.0, Vec2::new(0.5, 2.0), 0.0).unwrap() {
            PlanOutcome::Found(path) => path.trajectory,
            other => panic!("{}", other.message()),
        }
    };
    assert_eq!(run(), run());
}

#[test]
fn markers_show_tree_boxes_areas_and_path() {
    let mut p = hallway();
    assert!(p.markers().tree_edges.is_empty());
    p.set_goal(Vec2::new(7.0, 2.0)).unwrap();
    p.grow(500);
    let ped = Obstacle::new(1, Vec2::new(3.0, 3.5), Vec2::new(0.4, 0.0), 0.3);
    p.update_obstacles(&[ped]).unwrap();
    let PlanOutcome::Found(path) = p.plan(0.0, Vec2::new(0.5, 2.0), 0.0).unwrap() else {
        panic!()
    };
    let m = p.markers();
    let nodes = p.stats().unwrap().nodes;
    assert!(m.tree_edges.len() > nodes / 2 && m.tree_edges.len() < nodes);
    assert_eq!(m.virtual_boxes, vec![(ped.position, 0.75)]);
    let area = m.predicted_areas[0];
    assert_eq!(area.a, ped.position);
    assert!((area.b - Vec2::new(3.0 + 0.4 * 3.0, 3.5)).norm() < 1e-12);
    assert_eq!(m.path, path.waypoints);
    assert_eq!(m.goal, Some(Vec2::new(7.0, 2.0)));
}
