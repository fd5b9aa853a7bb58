//! The DDS check of the `folla_planner` node against an independent peer (Cyclone DDS's
//! Python binding), all participants inside ONE private network namespace:
//! `<repo>/tests/dds/planner_dds_check.py` starts the node with `-p use_sim_time:=true`, publishes
//! `/clock`, `/map` (transient local), `/tf_static` map→odom, `/tf` odom→base_link, `/odom`,
//! `/obstacles` and `/goal_pose`, calls `/replan` over `rq/replanRequest` / `rr/replanReply`,
//! reads `/plan` and `/global_planner/diagnostics`, and checks (one PASS/FAIL line each):
//! the plan's time law, start, end and free space; the replan answer; the diagnostics
//! statuses; the refusals of a NaN goal, a goal in a wall, a zero-resolution map, a map of the
//! wrong size and an obstacle with a negative radius (warnings, node keeps answering); the
//! goal enclosed by pedestrians, then by walls, answered `success: false` with the reason;
//! a replan at 0.3 m/s starts its time law at that speed; a new map re-plans; SIGINT → exit 0;
//! a second node (its `/map` remapped) keeps a goal sent before any map and plans it when the
//! map arrives.
//!
//! The same script measures the node under load (not a test: it runs for as long as asked):
//! `launch_scripts/netns .venv/bin/python tests/dds/planner_dds_check.py
//! target/<dir>/debug/folla_planner --load 30`.
#![cfg(feature = "ros")]

use std::path::PathBuf;
use std::time::Duration;

use folla_system_tests::{venv_python, workspace_root, NetnsRun, Peer};

/// The whole check takes ≈ 13 s on an idle machine; generous for a loaded 2-core one.
const TIMEOUT: Duration = Duration::from_secs(150);

#[test]
#[ignore = "needs the Python venv and network namespaces: run launch_scripts/test"]
fn folla_planner_over_dds_with_a_cyclone_peer() {
    let python = std::env::var("FOLLA_PYTHON")
        .map(PathBuf::from)
        .unwrap_or_else(|_| venv_python());
    assert!(
        python.exists(),
        "{} missing: run launch_scripts/setup",
        python.display()
    );
    let script = workspace_root().join("tests/dds/planner_dds_check.py");
    let run = NetnsRun::new(TIMEOUT)
        .peer(Peer::new(
            "check",
            &[
                python.to_str().expect("UTF-8 path"),
                script.to_str().expect("UTF-8 path"),
                env!("CARGO_BIN_EXE_folla_planner"),
            ],
        ))
        .run()
        .expect("launch_scripts/netns runs");
    let check = run.peer("check");
    let stdout = &check.stdout;
    println!("{stdout}\n{}\n{}", check.stderr, run.shell_stderr);
    assert!(!run.timed_out, "the DDS check timed out:\n{stdout}");
    assert_eq!(check.code, Some(0), "the DDS check failed:\n{stdout}");
    let fails: Vec<&str> = stdout.lines().filter(|l| l.starts_with("FAIL")).collect();
    assert!(fails.is_empty(), "{fails:?}");
    let summary = stdout
        .lines()
        .find(|l| l.ends_with(" 0 failed"))
        .unwrap_or_else(|| panic!("no closing 'N passed, 0 failed' line:\n{stdout}"));
    let passed: usize = summary
        .split_whitespace()
        .next()
        .and_then(|n| n.parse().ok())
        .unwrap_or(0);
    // Every check ran (a peer that stopped early prints fewer).
    assert!(passed >= 52, "only {passed} checks passed:\n{stdout}");
}

#[test]
#[ignore = "needs network namespaces: run launch_scripts/test"]
fn help_names_the_node_and_the_ros_arguments_without_dds() {
    folla_system_tests::assert_help_without_dds(
        &[env!("CARGO_BIN_EXE_folla_planner")],
        &folla_system_tests::node_help_needles("global_planner", &["RRTx", "--version"]),
    );
}
