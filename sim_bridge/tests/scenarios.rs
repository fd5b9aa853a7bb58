//! Every shipped scenario loads; every invalid scenario fails with file, line, field and reason.

use folla_sim::{
    PedestrianModel, Scenario, ScenarioError, ScenarioErrorKind, SimParams, Simulation,
};
use std::path::{Path, PathBuf};

fn repo_scenarios() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenarios")
}

fn invalid(name: &str) -> ScenarioError {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/invalid")
        .join(name);
    let err = Scenario::load(&path).expect_err("must be refused");
    assert_eq!(err.file, path.display().to_string(), "file named");
    assert!(err.to_string().starts_with(&err.file));
    assert!(!err.reason.is_empty());
    println!("{err}");
    err
}

#[test]
fn every_shipped_scenario_loads_and_runs_a_second() {
    let mut names = Vec::new();
    let mut entries: Vec<_> = std::fs::read_dir(repo_scenarios())
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "yaml"))
        .collect();
    entries.sort();
    for path in entries {
        let s = Scenario::load(&path).unwrap_or_else(|e| panic!("{e}"));
        assert!(!s.description.is_empty(), "{}: description", s.name);
        assert_eq!(
            path.file_stem().unwrap().to_str().unwrap(),
            s.name,
            "file name = scenario name"
        );
        let mut sim = Simulation::new(&s, SimParams::default()).unwrap();
        assert!(!sim.advance_to(1.0).is_empty());
        names.push(s.name);
    }
    for required in [
        "thesis_sim1",
        "thesis_sim2",
        "thesis_sim3",
        "corridor_head_on",
        "crossing_flows",
        "pillar_people",
        "standing_group",
        "dense_crowd",
    ] {
        assert!(names.iter().any(|n| n == required), "{required} missing");
    }
}

#[test]
fn thesis_scenarios_carry_the_thesis_numbers() {
    let s = Scenario::load(&repo_scenarios().join("thesis_sim3.yaml")).unwrap();
    assert_eq!(s.world.bounds, [0.0, 0.0, 10.0, 10.0]);
    assert_eq!((s.start.x, s.start.y, s.start.yaw), (0.5, 5.0, 0.0));
    assert_eq!((s.goal.x, s.goal.y), (9.0, 5.0));
    assert_eq!(s.pedestrian_model, PedestrianModel::ConstantVelocity);
    let got: Vec<[f64; 4]> = s
        .pedestrians
        .iter()
        .map(|p| [p.position.x, p.position.y, p.velocity.x, p.velocity.y])
        .collect();
    assert_eq!(
        got,
        vec![
            [2.5, 7.5, 0.1, 0.0],
            [3.0, 7.0, 0.0, -0.2],
            [4.5, 9.0, 0.0, -0.15],
            [7.5, 6.0, -0.15, 0.0],
            [8.0, 4.5, -0.15, 0.0],
            [6.0, 2.0, 0.0, 0.2],
        ]
    );
    assert_eq!(s.duration, 60.0);
    let s1 = Scenario::load(&repo_scenarios().join("thesis_sim1.yaml")).unwrap();
    assert_eq!(s1.world.bounds, [0.0, 0.0, 10.0, 5.0]);
    assert_eq!(s1.pedestrians.len(), 3);
    let s2 = Scenario::load(&repo_scenarios().join("thesis_sim2.yaml")).unwrap();
    assert_eq!(
        (s2.start.x, s2.start.y, s2.goal.x, s2.goal.y),
        (0.5, 6.0, 8.5, 6.0)
    );
    assert_eq!(s2.pedestrians.len(), 4);
    let dense = Scenario::load(&repo_scenarios().join("dense_crowd.yaml")).unwrap();
    assert!(dense.pedestrians.len() >= 15);
    assert_eq!(dense.pedestrian_model, PedestrianModel::SocialForce);
}

#[test]
fn missing_field() {
    let e = invalid("missing_field.yaml");
    assert_eq!(e.kind, ScenarioErrorKind::MissingField);
    assert_eq!(e.field, "wheelchair.goal");
    // serde_yaml_ng points at the mapping lacking the key: `wheelchair:`'s body, line 8.
    assert_eq!(e.line, Some(8));
    assert!(e.reason.contains("missing field `goal`"), "{e}");
}

#[test]
fn wrong_type() {
    let e = invalid("wrong_type.yaml");
    assert_eq!(e.kind, ScenarioErrorKind::WrongType);
    assert_eq!(e.field, "duration");
    assert_eq!(e.line, Some(17));
    assert!(e.reason.contains("invalid type"), "{e}");
}

#[test]
fn start_inside_a_wall() {
    let e = invalid("start_in_wall.yaml");
    assert_eq!(e.kind, ScenarioErrorKind::Invalid);
    assert_eq!(e.field, "wheelchair.start");
    assert_eq!(e.line, Some(8));
    assert!(
        e.reason.contains("(0.2, 2)") && e.reason.contains("0.45"),
        "{e}"
    );
}

#[test]
fn start_inside_a_static_polygon() {
    let e = invalid("start_in_polygon.yaml");
    assert_eq!(e.field, "wheelchair.start");
    assert_eq!(e.line, Some(8));
    assert!(e.reason.contains("world.obstacles[0]"), "{e}");
}

#[test]
fn goal_outside_the_bounds() {
    let e = invalid("goal_outside_bounds.yaml");
    assert_eq!(e.kind, ScenarioErrorKind::Invalid);
    assert_eq!(e.field, "wheelchair.goal");
    assert_eq!(e.line, Some(9));
    assert!(e.reason.contains("outside the bounds"), "{e}");
}

#[test]
fn negative_radius() {
    let e = invalid("negative_radius.yaml");
    assert_eq!(e.kind, ScenarioErrorKind::Invalid);
    assert_eq!(e.field, "pedestrians.list[1].radius");
    assert_eq!(e.line, Some(16));
    assert!(e.reason.contains("-0.3"), "{e}");
}

#[test]
fn negative_hold() {
    let e = invalid("negative_hold.yaml");
    assert_eq!(e.kind, ScenarioErrorKind::Invalid);
    assert_eq!(e.field, "hold_s");
    assert_eq!(e.line, Some(9));
    assert!(e.reason.contains("-5"), "{e}");
}

#[test]
fn clockwise_polygon() {
    let e = invalid("clockwise_polygon.yaml");
    assert_eq!(e.field, "world.obstacles[0]");
    assert_eq!(e.line, Some(6));
    assert!(e.reason.contains("counter-clockwise"), "{e}");
}

#[test]
fn unknown_pedestrian_model() {
    let e = invalid("unknown_model.yaml");
    assert_eq!(e.kind, ScenarioErrorKind::WrongType);
    assert_eq!(e.field, "pedestrians.model");
    assert_eq!(e.line, Some(11));
    assert!(e.reason.contains("random_walk"), "{e}");
}

#[test]
fn unknown_key() {
    let e = invalid("unknown_key.yaml");
    assert_eq!(e.kind, ScenarioErrorKind::UnknownField);
    assert_eq!(e.field, "sede");
    assert_eq!(e.line, Some(19));
}

#[test]
fn syntax_error() {
    let e = invalid("syntax_error.yaml");
    assert_eq!(e.kind, ScenarioErrorKind::Syntax);
    assert_eq!(e.line, Some(8), "{e}");
}

#[test]
fn unreadable_file() {
    let e = Scenario::load(Path::new("/nonexistent/x.yaml")).unwrap_err();
    assert_eq!(e.kind, ScenarioErrorKind::Io);
    assert_eq!(e.file, "/nonexistent/x.yaml");
}
