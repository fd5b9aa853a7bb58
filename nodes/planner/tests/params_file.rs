//! `params/global_planner.yaml` loads into `PlannerParams` and equals its defaults, so file
//! and struct cannot drift.

use folla_planner::PlannerParams;
use folla_types::NodeParameters;

#[test]
fn params_yaml_file_loads_and_equals_defaults() {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../params/global_planner.yaml"
    ))
    .unwrap();
    let v: serde_yaml_ng::Value = serde_yaml_ng::from_str(&text).unwrap();
    let inner = v["global_planner"]["ros__parameters"].clone();
    let p: PlannerParams = serde_yaml_ng::from_value(inner).unwrap();
    assert_eq!(p, PlannerParams::default());
    assert!(p.validate().is_ok());
}

#[test]
fn background_growth_stops_at_max_nodes() {
    use folla_planner::Planner;
    use folla_types::{Vec2, World};
    let params = PlannerParams {
        max_nodes: 200,
        initial_iterations: 150,
        ..Default::default()
    };
    let world = World::new([0.0, 0.0, 10.0, 10.0], vec![]).unwrap();
    let mut p = Planner::from_world(params, world).unwrap();
    p.set_goal(Vec2::new(9.0, 9.0)).unwrap();
    let r = p.grow_initial();
    assert_eq!(r.iterations, 150);
    assert!(!p.is_full());
    for _ in 0..10 {
        p.grow_cycle();
    }
    assert_eq!(p.stats().unwrap().nodes, 200);
    assert!(p.is_full());
    assert_eq!(p.grow_cycle().iterations, 0);
    // An explicit budget is not capped.
    p.grow(100);
    assert!(p.stats().unwrap().nodes > 200);
}
