//! The thesis's six runs (three scenarios × two ε_max, chapter 6), headless: each reaches the
//! goal, never comes closer than r_c = 0.75 m to a pedestrian, never touches one or a wall;
//! and two runs with the same seed give identical reports.

use folla_run::headless::{self, Variant};
use folla_run::node_params::RunParams;
use folla_sim::scenario::Scenario;
use std::path::PathBuf;

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn run(name: &str, epsilon_max: f64) -> folla_sim::RunReport {
    run_log(name, epsilon_max).report.unwrap()
}

fn run_log(name: &str, epsilon_max: f64) -> folla_run::log::RunLog {
    let path = repo().join("scenarios").join(format!("{name}.yaml"));
    let mut scenario = Scenario::load(&path).unwrap();
    scenario
        .parameters
        .entry("mpc_controller".into())
        .or_default()
        .insert(
            "epsilon_max".into(),
            serde_yaml_ng::Value::from(epsilon_max),
        );
    let params = RunParams::load(&repo().join("params"), &scenario, name).unwrap();
    let log = headless::run(&scenario, &params, Variant::Full).unwrap();
    let report = log.report.as_ref().unwrap();
    println!("{name} ε_max={epsilon_max}: {}", report.to_json().unwrap());
    log
}

fn check(name: &str, epsilon_max: f64) {
    let r = run(name, epsilon_max);
    assert!(
        r.reached_goal,
        "{name} ε_max={epsilon_max}: goal not reached: {r:?}"
    );
    let d = r.min_distance_m.expect("the scenario has pedestrians");
    assert!(
        d >= 0.75,
        "{name} ε_max={epsilon_max}: min distance {d} m < r_c"
    );
    assert_eq!(r.collisions, 0, "{name} ε_max={epsilon_max}");
    assert_eq!(r.wall_collisions, 0, "{name} ε_max={epsilon_max}");
}

#[test]
fn sim1_same_direction_eps_1() {
    check("thesis_sim1", 1.0);
}

#[test]
fn sim1_same_direction_eps_05() {
    check("thesis_sim1", 0.5);
}

#[test]
fn sim2_opposite_directions_eps_1() {
    check("thesis_sim2", 1.0);
}

#[test]
fn sim2_opposite_directions_eps_05() {
    check("thesis_sim2", 0.5);
}

#[test]
fn sim3_crowd_eps_1() {
    check("thesis_sim3", 1.0);
}

#[test]
fn sim3_crowd_eps_2() {
    check("thesis_sim3", 2.0);
}

/// Same seed → the same report, but for the wall-clock timing percentiles (measured, not
/// simulated: they are the only fields allowed to differ).
#[test]
fn same_seed_same_report() {
    let strip = |r: folla_sim::RunReport| {
        let mut v = serde_json::to_value(r).unwrap();
        let m = v.as_object_mut().unwrap();
        m.remove("controller_step_ms");
        m.remove("planner_replan_ms");
        v
    };
    let (a, b) = (run_log("thesis_sim3", 1.0), run_log("thesis_sim3", 1.0));
    // The whole trajectory too, not only its summary.
    let path = |l: &folla_run::log::RunLog| serde_json::to_string(&l.samples).unwrap();
    assert_eq!(path(&a), path(&b));
    let plans = |l: &folla_run::log::RunLog| serde_json::to_string(&l.plans).unwrap();
    assert_eq!(plans(&a), plans(&b));
    assert_eq!(strip(a.report.unwrap()), strip(b.report.unwrap()));
}
