//! The DDS check of the `folla_sim` node against an independent peer (Cyclone DDS's Python
//! binding), inside a private network namespace: `tests/dds/check_sim_dds.py` publishes
//! `/cmd_vel` (0.3 m/s, 0.2 rad/s) for 3 s and reads `/odom`, `/tf`, `/tf_static`, `/map` and
//! `/scan_front` (odometry on the commanded arc within 2 cm, well-formed scans that see the
//! walls, the watchdog, a NaN command ignored, report.json written at SIGINT).
#![cfg(feature = "ros")]

use std::path::PathBuf;
use std::process::Command;

#[test]
fn folla_sim_over_dds_with_a_cyclone_peer() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..");
    let python = std::env::var("FOLLA_PYTHON")
        .map(PathBuf::from)
        .unwrap_or_else(|_| root.join(".venv/bin/python"));
    assert!(
        python.exists(),
        "{} missing: run launch_scripts/setup",
        python.display()
    );
    let out = Command::new(root.join("launch_scripts/netns"))
        .arg(&python)
        .arg(root.join("sim_bridge/tests/dds/check_sim_dds.py"))
        .arg(env!("CARGO_BIN_EXE_folla_sim"))
        .env("RUST_LOG", "warn,rustdds=error")
        .output()
        .expect("launch_scripts/netns runs");
    let stdout = String::from_utf8_lossy(&out.stdout);
    println!("{stdout}\n{}", String::from_utf8_lossy(&out.stderr));
    assert!(out.status.success(), "the DDS check failed:\n{stdout}");
    assert!(
        stdout.contains(" 0 failed"),
        "no closing 'N passed, 0 failed' line:\n{stdout}"
    );
}
