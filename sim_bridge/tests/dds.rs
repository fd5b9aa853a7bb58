//! The DDS check of the `folla_sim` node against an independent peer (Cyclone DDS's Python
//! binding), inside a private network namespace: `tests/dds/check_sim_dds.py` publishes
//! `/cmd_vel` (0.3 m/s, 0.2 rad/s) for 3 s and reads `/odom`, `/tf`, `/tf_static`, `/map` and
//! `/scan_front` (odometry on the commanded arc within 2 cm, well-formed scans that see the
//! walls, the watchdog, a NaN command ignored, report.json written at SIGINT).
#![cfg(feature = "ros")]

use std::path::PathBuf;
use std::time::Duration;

use folla_system_tests::{venv_python, workspace_root, NetnsRun, Peer};

#[test]
#[ignore = "needs the Python venv and network namespaces: run launch_scripts/test"]
fn folla_sim_over_dds_with_a_cyclone_peer() {
    let python = std::env::var("FOLLA_PYTHON")
        .map(PathBuf::from)
        .unwrap_or_else(|_| venv_python());
    assert!(
        python.exists(),
        "{} missing: run launch_scripts/setup",
        python.display()
    );
    let script = workspace_root().join("sim_bridge/tests/dds/check_sim_dds.py");
    let run = NetnsRun::new(Duration::from_secs(300))
        .peer(
            Peer::new(
                "check",
                &[
                    python.to_str().expect("UTF-8 path"),
                    script.to_str().expect("UTF-8 path"),
                    env!("CARGO_BIN_EXE_folla_sim"),
                ],
            )
            .env("RUST_LOG", "warn,rustdds=error"),
        )
        .run()
        .expect("launch_scripts/netns runs");
    let check = run.peer("check");
    let stdout = &check.stdout;
    println!("{stdout}\n{}\n{}", check.stderr, run.shell_stderr);
    assert!(!run.timed_out, "the DDS check timed out:\n{stdout}");
    assert_eq!(check.code, Some(0), "the DDS check failed:\n{stdout}");
    assert!(
        stdout.contains(" 0 failed"),
        "no closing 'N passed, 0 failed' line:\n{stdout}"
    );
}
