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

use std::io::Read;
use std::os::unix::process::CommandExt;
use std::path::PathBuf;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// The whole check takes ≈ 13 s on an idle machine; generous for a loaded 2-core one.
const TIMEOUT: Duration = Duration::from_secs(150);

#[test]
fn folla_planner_over_dds_with_a_cyclone_peer() {
    let manifest = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let root = manifest.join("../..");
    let python = std::env::var("FOLLA_PYTHON")
        .map(PathBuf::from)
        .unwrap_or_else(|_| root.join(".venv/bin/python"));
    assert!(
        python.exists(),
        "{} missing: run launch_scripts/setup",
        python.display()
    );
    let mut child = Command::new(root.join("launch_scripts/netns"))
        .arg(&python)
        .arg(root.join("tests/dds/planner_dds_check.py"))
        .arg(env!("CARGO_BIN_EXE_folla_planner"))
        .env_remove("FOLLA_NETNS")
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        // Own process group: on a timeout the peer and the node are killed together.
        .process_group(0)
        .spawn()
        .expect("launch_scripts/netns runs");
    let mut out = child.stdout.take().expect("stdout piped");
    let reader = std::thread::spawn(move || {
        let mut s = String::new();
        let _ = out.read_to_string(&mut s);
        s
    });
    let mut err = child.stderr.take().expect("stderr piped");
    let err_reader = std::thread::spawn(move || {
        let mut s = String::new();
        let _ = err.read_to_string(&mut s);
        s
    });
    let start = Instant::now();
    let status = loop {
        if let Some(st) = child.try_wait().expect("wait on the check") {
            break Some(st);
        }
        if start.elapsed() > TIMEOUT {
            let _ = Command::new("kill")
                .args(["-KILL", "--", &format!("-{}", child.id())])
                .status();
            let _ = child.wait();
            break None;
        }
        std::thread::sleep(Duration::from_millis(100));
    };
    let stdout = reader.join().unwrap_or_default();
    let stderr = err_reader.join().unwrap_or_default();
    println!("{stdout}\n{stderr}");
    let status = status.unwrap_or_else(|| panic!("the DDS check timed out:\n{stdout}"));
    assert!(status.success(), "the DDS check failed:\n{stdout}");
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
