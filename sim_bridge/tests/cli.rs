//! The `folla_sim` binary refuses invalid scenarios with exit code 2 and a message naming
//! file, line, field and reason — before any DDS participant is created.
#![cfg(feature = "ros")]

use std::path::Path;
use std::process::Command;

fn run_on(file: &str) -> (i32, String) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/invalid")
        .join(file);
    let out = Command::new(env!("CARGO_BIN_EXE_folla_sim"))
        .arg(&path)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr).to_string();
    assert!(
        stderr.contains(&format!("{}:", path.display())),
        "file not named: {stderr}"
    );
    (out.status.code().unwrap(), stderr)
}

#[test]
fn each_invalid_scenario_exits_2_naming_file_line_field_reason() {
    for (file, line, field, reason) in [
        ("missing_field.yaml", 8, "wheelchair.goal", "missing field"),
        ("wrong_type.yaml", 17, "duration", "invalid type"),
        ("start_in_wall.yaml", 8, "wheelchair.start", "free space"),
        (
            "goal_outside_bounds.yaml",
            9,
            "wheelchair.goal",
            "outside the bounds",
        ),
        (
            "negative_radius.yaml",
            16,
            "pedestrians.list[1].radius",
            "> 0",
        ),
    ] {
        let (code, stderr) = run_on(file);
        assert_eq!(code, 2, "{file}: {stderr}");
        assert!(
            stderr.contains(&format!(".yaml:{line}:")),
            "{file}: line: {stderr}"
        );
        assert!(
            stderr.contains(&format!("`{field}`")),
            "{file}: field: {stderr}"
        );
        assert!(stderr.contains(reason), "{file}: reason: {stderr}");
    }
}

#[test]
fn missing_scenario_argument_exits_2() {
    let out = Command::new(env!("CARGO_BIN_EXE_folla_sim"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
}

#[test]
#[ignore = "needs network namespaces: run launch_scripts/test"]
fn help_names_every_option_and_the_ros_arguments_without_dds() {
    folla_system_tests::assert_help_without_dds(
        &[env!("CARGO_BIN_EXE_folla_sim")],
        &folla_system_tests::node_help_needles(
            "wheelchair_sim",
            &[
                "<SCENARIO.yaml>",
                "--rate <X>",
                "[default: 1]",
                "--report <FILE>",
                "[default: report.json]",
                "--record <FILE>",
            ],
        ),
    );
}

#[test]
fn bad_rate_and_two_scenarios_exit_2_before_the_scenario_is_read() {
    for args in [
        &["s.yaml", "--rate", "0"][..],
        &["s.yaml", "--rate", "fast"],
        &["s.yaml", "--rate"],
        &["a.yaml", "b.yaml"],
    ] {
        let out = Command::new(env!("CARGO_BIN_EXE_folla_sim"))
            .args(args)
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(stderr.starts_with("error: "), "{args:?}: {stderr}");
    }
}
