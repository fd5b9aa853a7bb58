//! `folla_goal` over DDS (a Cyclone DDS reader in a private namespace gets the goal) and its
//! refusals (exit 2 before any DDS), also through `launch_scripts/goal`.

use std::path::PathBuf;
use std::process::Command;
use std::time::Duration;

use folla_system_tests::{lines_with, venv_python, workspace_root, NetnsRun, Peer};

const GOAL: &str = env!("CARGO_BIN_EXE_folla_goal");

fn reader_script() -> String {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/goal_reader.py")
        .display()
        .to_string()
}

#[test]
#[ignore = "needs the Python venv and network namespaces: run launch_scripts/test"]
fn goal_arrives_at_a_cyclone_reader_with_its_values() {
    let py = venv_python().display().to_string();
    let run = NetnsRun::new(Duration::from_secs(60))
        .peer(Peer::new("reader", &[py, reader_script()]))
        .peer(Peer::new("goal", &[GOAL, "7", "-2", "0.5", "--frame", "map"]).delay(0.5))
        .run()
        .unwrap();
    let r = run.peer("reader");
    assert_eq!(r.code, Some(0), "{}", run.dump());
    let g: serde_json::Value =
        serde_json::from_str(lines_with(&r.stdout, "GOAL ").next().expect("no GOAL")).unwrap();
    assert_eq!(g["frame"], "map");
    assert_eq!((g["x"].as_f64(), g["y"].as_f64()), (Some(7.0), Some(-2.0)));
    let qz = g["qz"].as_f64().unwrap();
    let qw = g["qw"].as_f64().unwrap();
    assert!(
        (qz - 0.25f64.sin()).abs() < 1e-12 && (qw - 0.25f64.cos()).abs() < 1e-12,
        "{g}"
    );
    let p = run.peer("goal");
    assert_eq!(p.code, Some(0), "{}", run.dump());
    let line = lines_with(&p.stdout, "GOAL ").next().expect("no GOAL line");
    let mine: serde_json::Value = serde_json::from_str(line).unwrap();
    assert_eq!(mine["topic"], "/goal_pose");
    assert!(mine["subscribers"].as_u64().unwrap() >= 1, "{line}");
    // Wall-clock stamp (no use_sim_time): some time after 2020.
    assert!(g["sec"].as_i64().unwrap() > 1_577_000_000, "{g}");
}

#[test]
#[ignore = "needs network namespaces: run launch_scripts/test"]
fn goal_without_a_subscriber_publishes_after_the_timeout_and_warns() {
    let run = NetnsRun::new(Duration::from_secs(30))
        .peer(Peer::new("goal", &[GOAL, "1", "2"]))
        .run()
        .unwrap();
    let p = run.peer("goal");
    assert_eq!(p.code, Some(0), "{}", run.dump());
    assert!(
        p.stderr.contains("no subscriber on /goal_pose"),
        "{}",
        run.dump()
    );
    assert!(p.stdout.contains("\"subscribers\":0"), "{}", run.dump());
}

#[test]
fn bad_arguments_exit_2_with_clap_errors() {
    let cases: &[&[&str]] = &[
        &[],
        &["1"],
        &["1", "2", "3", "4"],
        &["abc", "1"],
        &["1", "nan"],
        &["1", "2", "--frame"],
        &["1", "2", "--speed", "3"],
        &["1", "2", "--ros-args", "-p", "no_such:=1"],
    ];
    for args in cases {
        let out = Command::new(GOAL).args(*args).output().unwrap();
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        assert!(!String::from_utf8_lossy(&out.stderr).is_empty(), "{args:?}");
    }
    let out = Command::new(GOAL).args(["1", "x"]).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("invalid value 'x' for '<Y>': `x` is not a finite number")
            && err.contains("--help"),
        "{err}"
    );
    // The same through the launch script (pointed at the test build, no cargo build).
    let bin_dir = PathBuf::from(GOAL).parent().unwrap().to_path_buf();
    let out = Command::new(workspace_root().join("launch_scripts/goal"))
        .args(["1", "oops"])
        .env("FOLLA_BIN_DIR", &bin_dir)
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
#[ignore = "needs network namespaces: run launch_scripts/test"]
fn help_names_the_arguments_and_the_ros_arguments_without_dds() {
    folla_system_tests::assert_help_without_dds(
        &[GOAL],
        &folla_system_tests::node_help_needles(
            "folla_goal",
            &[
                "<X> <Y> [YAW]",
                "--frame <FRAME>",
                "[default: map]",
                "/goal_pose",
            ],
        ),
    );
}

#[test]
fn the_launch_script_shows_the_binary_help() {
    let bin_dir = PathBuf::from(GOAL).parent().unwrap().to_path_buf();
    let out = Command::new(workspace_root().join("launch_scripts/goal"))
        .arg("--help")
        .env("FOLLA_BIN_DIR", &bin_dir)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(0));
    let help = String::from_utf8_lossy(&out.stdout);
    assert!(
        help.contains("Usage: folla_goal") && help.contains("--frame"),
        "{help}"
    );
}
