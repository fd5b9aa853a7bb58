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
//! bound of the publication time. Prints the table and writes
//! `$CARGO_TARGET_DIR/folla-bench/dds_latency.json`.
//!
//! Needs the node binaries in release (`cargo build --release -p folla_perception -p
//! folla_planner -p folla_controller`); `cargo bench -p folla_system_tests --bench
//! dds_latency [-- SAMPLES]`.

use std::path::PathBuf;
use std::process::ExitCode;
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

/// The release binaries: `<target>/release/`, next to `folla-bench/`.
fn release_dir() -> Option<PathBuf> {
    Some(bench_dir()?.parent()?.join("release"))
}

/// Runs one node with its peer; the samples, ms, or why there are none.
fn measure(case: &Case, samples: usize) -> Result<Vec<f64>, String> {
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
        .peer(
            Peer::new("node", &argv)
                .env("RUST_LOG", "warn")
                .background(),
        )
        .peer(Peer::new("peer", &peer).env("RUST_LOG", "warn").delay(0.3))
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
    Ok(values)
}

fn main() -> ExitCode {
    // `cargo bench` passes `--bench`; a number, if any, is the samples per node.
    let samples = std::env::args()
        .skip(1)
        .find_map(|a| a.parse::<usize>().ok())
        .unwrap_or(SAMPLES);
    let mut report = BenchReport::new("dds_latency", "ms, wall clock");
    let mut verdicts = Vec::new();
    let mut failed = false;
    for case in &CASES {
        match measure(case, samples) {
            Ok(values) => {
                if let Some(c) = report.add(case.case, &values) {
                    let met = if c.p99 <= case.target_ms {
                        "met"
                    } else {
                        "NOT met"
                    };
                    verdicts.push(format!(
                        "{}: p99 {:.3} ms, target ≤ {} ms: {met}",
                        case.mode, c.p99, case.target_ms
                    ));
                }
            }
            Err(e) => {
                eprintln!("{}: no figures: {e}", case.mode);
                verdicts.push(format!("{}: not measured", case.mode));
                failed = true;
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
