//! Wall-clock latencies of the three navigation nodes over DDS, between real processes inside
//! one private network namespace per node (`launch_scripts/netns`, through [`NetnsRun`]):
//! the release node binary (background) and `dds_latency_peer` (foreground), which feeds the
//! node and measures:
//!
//! | case | from | to | target p99 |
//! | --- | --- | --- | --- |
//! | perception | `/scan_front` publication (the scan that runs a cycle) | that cycle's `/obstacles` received | 2 ms |
//! | controller | the tick (the stamp of the `TwistStamped` command, node wall clock) | `/cmd_vel_nav` received | 2 ms |
//! | planner | `/replan` call | reply received | 5 ms |
//!
//! The "to" end is the peer's reception, so each figure holds the DDS delivery too: an upper
//! bound of the publication time. Each case also reports its discovery time: from the peer's
//! start to its first answer (first `/obstacles`, `/cmd_vel`, `/plan`), one sample per run.
//! Prints the table and writes `$CARGO_TARGET_DIR/folla-bench/dds_latency.json`.
//!
//! `--secure`: every case runs twice, unsecured and then with SROS2 security on both sides
//! (`ROS_SECURITY_STRATEGY=Enforce`, a keystore made by `launch_scripts/keystore` in
//! `folla-bench/keystore`, the peer with its own enclave), so the table shows what security
//! costs; the report is then `dds_latency_secure.json`.
//!
//! Needs the node binaries in release (`cargo build --release -p folla_perception -p
//! folla_planner -p folla_controller`); `cargo bench -p folla_system_tests --bench
//! dds_latency [-- [--secure] [SAMPLES]]`.

use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};
use std::time::Duration;

use folla_system_tests::bench_report::{bench_dir, BenchReport};
use folla_system_tests::{lines_with, workspace_root, NetnsRun, Peer};

/// Samples per node unless given on the command line.
const SAMPLES: usize = 300;

/// One node under measurement.
struct Case {
    /// The peer's mode and the node binary's name.
    mode: &'static str,
    binary: &'static str,
    params_file: &'static str,
    /// Parameters on top of the file.
    overrides: &'static [&'static str],
    case: &'static str,
    target_ms: f64,
}

const CASES: [Case; 3] = [
    Case {
        mode: "perception",
        binary: "folla_perception",
        params_file: "params/perception.yaml",
        overrides: &[],
        case: "perception: /scan_front published → /obstacles received",
        target_ms: 2.0,
    },
    Case {
        mode: "controller",
        binary: "folla_controller",
        params_file: "params/mpc_controller.yaml",
        overrides: &["stamped_cmd_vel:=true"],
        case: "controller: tick (command stamp) → /cmd_vel_nav received",
        target_ms: 2.0,
    },
    Case {
        mode: "planner",
        binary: "folla_planner",
        params_file: "params/global_planner.yaml",
        overrides: &[],
        case: "planner: /replan called → reply received",
        target_ms: 5.0,
    },
];

/// The peer's enclave: the worlds of the three cases.
const PEER_POLICY: &str = "/dds_latency_peer \
    pub=/tf_static,/tf,/odom,/map,/scan_front,/scan_rear,/plan,/obstacles,/goal_pose \
    sub=/obstacles,/cmd_vel,/plan call=/replan\n";

/// One run's figures: latency samples and the discovery time, ms.
struct Measured {
    samples: Vec<f64>,
    first_answer_ms: Option<f64>,
}

/// `folla-bench/keystore`, made (or completed) by `launch_scripts/keystore`.
fn make_keystore() -> Result<PathBuf, String> {
    let dir = bench_dir().ok_or("no target directory")?.join("keystore");
    let policy = dir.with_extension("policy");
    std::fs::create_dir_all(dir.parent().unwrap_or(Path::new(".")))
        .and_then(|()| std::fs::write(&policy, PEER_POLICY))
        .map_err(|e| format!("{}: {e}", policy.display()))?;
    let out = Command::new(workspace_root().join("launch_scripts/keystore"))
        .arg("--policy")
        .arg(&policy)
        .arg(&dir)
        .output()
        .map_err(|e| format!("launch_scripts/keystore: {e}"))?;
    if !out.status.success() {
        return Err(format!(
            "launch_scripts/keystore: {}",
            String::from_utf8_lossy(&out.stderr)
        ));
    }
    Ok(dir)
}

/// `peer` with SROS2 security on (its enclave: its node name), when `keystore` is given.
fn secured(peer: Peer, keystore: Option<&Path>) -> Peer {
    match keystore {
        Some(k) => peer
            .env("ROS_SECURITY_ENABLE", "true")
            .env("ROS_SECURITY_STRATEGY", "Enforce")
            .env("ROS_SECURITY_KEYSTORE", &k.display().to_string()),
        None => peer,
    }
}

/// The release binaries: `<target>/release/`, next to `folla-bench/`.
fn release_dir() -> Option<PathBuf> {
    Some(bench_dir()?.parent()?.join("release"))
}

/// Runs one node with its peer (both secured with `keystore`); the figures, or why there
/// are none.
fn measure(case: &Case, samples: usize, keystore: Option<&Path>) -> Result<Measured, String> {
    let exe = release_dir()
        .map(|d| d.join(case.binary))
        .filter(|p| p.exists())
        .ok_or_else(|| format!("{} not built in release", case.binary))?;
    let params = workspace_root().join(case.params_file);
    let mut argv = vec![
        exe.display().to_string(),
        "--ros-args".into(),
        "--params-file".into(),
        params.display().to_string(),
    ];
    for o in case.overrides {
        argv.extend(["-p".to_string(), o.to_string()]);
    }
    let peer = [
        env!("CARGO_BIN_EXE_dds_latency_peer").to_string(),
        case.mode.to_string(),
        samples.to_string(),
    ];
    // 15 Hz scans, 5 Hz ticks, a replan every 0.2 s: a minute and a half covers 300 of each
    // with discovery on a loaded machine.
    let timeout = Duration::from_secs(60 + samples as u64 / 4);
    let out = NetnsRun::new(timeout)
        .peer(secured(
            Peer::new("node", &argv)
                .env("RUST_LOG", "warn")
                .background(),
            keystore,
        ))
        .peer(secured(
            Peer::new("peer", &peer).env("RUST_LOG", "warn").delay(0.3),
            keystore,
        ))
        .run()
        .map_err(|e| format!("launch_scripts/netns: {e}"))?;
    let p = out.peer("peer");
    let values: Vec<f64> = lines_with(&p.stdout, "SAMPLE ")
        .filter_map(|s| s.trim().parse().ok())
        .collect();
    if out.timed_out || p.code != Some(0) || values.len() != samples {
        return Err(format!(
            "{} samples of {samples}, peer exit {:?}, timed out {}\n{}",
            values.len(),
            p.code,
            out.timed_out,
            out.dump()
        ));
    }
    let first_answer_ms = lines_with(&p.stdout, "FIRST ").find_map(|s| s.trim().parse().ok());
    Ok(Measured {
        samples: values,
        first_answer_ms,
    })
}

fn main() -> ExitCode {
    // `cargo bench` passes `--bench`; a number, if any, is the samples per node.
    let args: Vec<String> = std::env::args().skip(1).collect();
    let samples = args
        .iter()
        .find_map(|a| a.parse::<usize>().ok())
        .unwrap_or(SAMPLES);
    let secure = args.iter().any(|a| a == "--secure");
    let keystore = if secure {
        match make_keystore() {
            Ok(k) => Some(k),
            Err(e) => {
                eprintln!("no keystore: {e}");
                return ExitCode::FAILURE;
            }
        }
    } else {
        None
    };
    let name = if secure {
        "dds_latency_secure"
    } else {
        "dds_latency"
    };
    let mut report = BenchReport::new(name, "ms, wall clock");
    let mut verdicts = Vec::new();
    let mut failed = false;
    let modes: Vec<Option<&Path>> = match &keystore {
        Some(k) => vec![None, Some(k.as_path())],
        None => vec![None],
    };
    for case in &CASES {
        for &ks in &modes {
            let label = if ks.is_some() { " (secured)" } else { "" };
            match measure(case, samples, ks) {
                Ok(m) => {
                    let title = format!("{}{label}", case.case);
                    if let Some(c) = report.add(&title, &m.samples) {
                        let met = if c.p99 <= case.target_ms {
                            "met"
                        } else {
                            "NOT met"
                        };
                        verdicts.push(format!(
                            "{}{label}: p99 {:.3} ms, target ≤ {} ms: {met}",
                            case.mode, c.p99, case.target_ms
                        ));
                    }
                    if let Some(f) = m.first_answer_ms {
                        report.add(
                            &format!(
                                "{}{label}: discovery (peer start → first answer)",
                                case.mode
                            ),
                            &[f],
                        );
                    }
                }
                Err(e) => {
                    eprintln!("{}{label}: no figures: {e}", case.mode);
                    verdicts.push(format!("{}{label}: not measured", case.mode));
                    failed = true;
                }
            }
        }
    }
    report.print();
    for v in &verdicts {
        println!("{v}");
    }
    if !report.cases.is_empty() {
        report.write();
    }
    if failed {
        ExitCode::FAILURE
    } else {
        ExitCode::SUCCESS
    }
}
