//! `scenarios/goal_by_the_wall.yaml`, headless: a goal 0.48 m from a wall (the chair's radius
//! is 0.45 m) lies a few centimetres inside the planner's grid-inflated wall. With the default
//! `goal_tolerance` the planner moves it to the nearest point the chair fits and the run
//! reaches it, without touching the wall; with `goal_tolerance` 0 it is refused and the chair
//! never sets off (what every such goal got before the tolerance existed).

use folla_run::headless::{self, Variant};
use folla_run::node_params::RunParams;
use folla_sim::scenario::Scenario;
use std::path::PathBuf;

fn run(goal_tolerance: Option<f64>) -> folla_sim::RunReport {
    let repo = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..");
    let path = repo.join("scenarios/goal_by_the_wall.yaml");
    let mut scenario = Scenario::load(&path).expect("scenario");
    if let Some(t) = goal_tolerance {
        scenario
            .parameters
            .entry("global_planner".into())
            .or_default()
            .insert("goal_tolerance".into(), serde_yaml_ng::Value::from(t));
    }
    let params =
        RunParams::load(&repo.join("params"), &scenario, "goal_by_the_wall").expect("params");
    let log = headless::run(&scenario, &params, Variant::Full).expect("run");
    log.report.expect("report")
}

#[test]
fn a_goal_just_inside_the_grid_inflation_is_reached() {
    let r = run(None);
    assert!(r.reached_goal, "{r:?}");
    assert_eq!(r.collisions, 0, "{r:?}");
    assert_eq!(r.wall_collisions, 0, "{r:?}");
    println!("goal_by_the_wall: time to goal {:?} s", r.time_to_goal_s);
}

#[test]
fn without_the_tolerance_the_same_goal_is_refused() {
    let r = run(Some(0.0));
    assert!(!r.reached_goal, "{r:?}");
    assert!(r.path_length_m < 0.05, "the chair moved: {r:?}");
}
