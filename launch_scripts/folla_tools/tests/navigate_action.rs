//! The `navigate_to_pose` action end to end: the real node binaries (folla_sim on
//! scenarios/thesis_sim1.yaml, folla_perception, folla_controller, folla_planner, folla_safety) and an
//! independent client speaking the ROS 2 action protocol (Cyclone DDS's Python binding,
//! `tests/dds/navigate_check.py`), all inside ONE private network namespace: a goal
//! preempted (aborted) by another that succeeds, with feedback at ≥ 2 Hz; a goal outside the
//! map aborted with the reason; a goal canceled midway (the chair brakes within a_max, then
//! CANCELED); a `/goal_pose` aborting a running goal; the planner killed mid-goal (the server
//! vanishes, no result); and `folla_goal X Y --action` exiting 0 on success.
//!
//! The node binaries must sit next to folla_goal (`cargo build --workspace` puts them there).
#![cfg(feature = "ros")]

use std::path::PathBuf;
use std::time::Duration;

use folla_system_tests::{binaries_in, venv_python, workspace_root, NetnsRun, Peer};

/// Three real-time runs of ≈ 35 s each on an idle machine; generous for a loaded one.
const TIMEOUT: Duration = Duration::from_secs(420);

fn bin_dir() -> PathBuf {
    let exe = PathBuf::from(env!("CARGO_BIN_EXE_folla_goal"));
    let dir = exe.parent().expect("bin dir").to_path_buf();
    binaries_in(
        dir,
        &[
            "folla_sim",
            "folla_perception",
            "folla_planner",
            "folla_controller",
            "folla_safety",
        ],
    )
}

#[test]
#[ignore = "needs the Python venv, network namespaces and the workspace's binaries: run launch_scripts/test"]
fn navigate_to_pose_against_an_independent_action_client() {
    let python = venv_python();
    assert!(
        python.exists(),
        "{} missing: run launch_scripts/setup",
        python.display()
    );
    let script = workspace_root().join("tests/dds/navigate_check.py");
    let dir = bin_dir();
    let run = NetnsRun::new(TIMEOUT)
        .peer(Peer::new(
            "check",
            &[
                python.to_str().expect("UTF-8 path"),
                script.to_str().expect("UTF-8 path"),
                dir.to_str().expect("UTF-8 path"),
            ],
        ))
        .run()
        .expect("launch_scripts/netns runs");
    let check = run.peer("check");
    let stdout = &check.stdout;
    println!("{stdout}\n{}\n{}", check.stderr, run.shell_stderr);
    assert!(!run.timed_out, "the action check timed out:\n{stdout}");
    let fails: Vec<&str> = stdout.lines().filter(|l| l.starts_with("FAIL")).collect();
    assert!(fails.is_empty(), "{fails:?}");
    assert_eq!(check.code, Some(0), "the action check failed:\n{stdout}");
    let summary = stdout
        .lines()
        .find(|l| l.ends_with(" 0 failed"))
        .unwrap_or_else(|| panic!("no closing 'N passed, 0 failed' line:\n{stdout}"));
    let passed: usize = summary
        .split_whitespace()
        .next()
        .and_then(|n| n.parse().ok())
        .unwrap_or(0);
    // Every check ran (a client that stopped early prints fewer).
    assert!(passed >= 22, "only {passed} checks passed:\n{stdout}");
}
