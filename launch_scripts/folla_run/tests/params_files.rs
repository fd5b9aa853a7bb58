//! Every `params/<node>.yaml` loads into its node's params struct (no unknown names, no wrong
//! types, values valid) and names every parameter the struct has, so the files users edit and
//! the code cannot drift apart.

use folla_ros::{merge_parameters, ParamDoc};
use folla_types::NodeParameters;
use std::collections::BTreeSet;
use std::path::PathBuf;

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn check<P: NodeParameters>(node: &str) {
    let path = repo().join("params").join(format!("{node}.yaml"));
    let doc = ParamDoc::read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    merge_parameters::<P>(&format!("/{node}"), std::slice::from_ref(&doc), &[])
        .unwrap_or_else(|e| panic!("{e}"));

    let file: serde_yaml_ng::Value = serde_yaml_ng::from_str(&doc.text).unwrap();
    let in_file: BTreeSet<String> = file[node]["ros__parameters"]
        .as_mapping()
        .unwrap_or_else(|| panic!("{}: no `{node}: ros__parameters:` mapping", path.display()))
        .keys()
        .filter_map(|k| k.as_str().map(str::to_string))
        .collect();
    let defaults = serde_json::to_value(P::default()).unwrap();
    let in_struct: BTreeSet<String> = defaults.as_object().unwrap().keys().cloned().collect();
    let missing: Vec<_> = in_struct.difference(&in_file).collect();
    assert!(
        missing.is_empty(),
        "{}: parameters missing from the file: {missing:?}",
        path.display()
    );
}

#[test]
fn wheelchair_sim_file_matches_its_struct() {
    check::<folla_sim::SimParams>("wheelchair_sim");
}

#[test]
fn perception_file_matches_its_struct() {
    check::<folla_perception::PerceptionParams>("perception");
}

#[test]
fn global_planner_file_matches_its_struct() {
    check::<folla_planner::PlannerParams>("global_planner");
}

#[test]
fn mpc_controller_file_matches_its_struct() {
    check::<folla_controller::ControllerParams>("mpc_controller");
}
