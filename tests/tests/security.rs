//! SROS2 access control over DDS, inside private network namespaces.
//!
//! One secured run of Sim 1 (`folla_run scenario --secure`: every node and the runner with its
//! own enclave, `ROS_SECURITY_STRATEGY=Enforce`) is shared by three tests, with two more
//! participants beside the system in the same namespace:
//! - a plain Cyclone DDS peer without any identity, publishing `/cmd_vel` (full speed
//!   backwards) and `/goal_pose` (a goal behind the start) and subscribing to `/plan`,
//!   `/odom` and the scans;
//! - a Rust node with a valid identity (enclave `/intruder`) whose permissions allow `/odom`
//!   but not `/cmd_vel`.
//!
//! The system must reach the goal as if they were not there; the Cyclone peer must match none
//! of their readers and receive nothing; the intruder must read `/odom` and be refused the
//! `/cmd_vel` publisher.
//!
//! A short run checks the strategies: Enforce refuses to start a node whose enclave is
//! missing (exit 2, naming the directory) or whose permissions were edited after signing;
//! Permissive starts it unsecured with a warning; the enclave override is honoured (and its
//! permissions are that enclave's: another node's parameter services are refused).
//! The node binaries must sit next to the test binaries (`cargo build --workspace`).

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;
use std::time::Duration;

use folla_system_tests::{
    binaries_in, interop_script, lines_with, venv_python, workspace_root, NetnsRun, Peer, RunOutput,
};
use serde_json::Value;

const INTRUDER: &str = env!("CARGO_BIN_EXE_secure_intruder");
const PROBE: &str = env!("CARGO_BIN_EXE_params_probe");

/// The enclave of the intruder: a valid identity, `/odom` only.
const INTRUDER_POLICY: &str = "/intruder sub=/odom\n";

fn bin_dir() -> PathBuf {
    let dir = Path::new(INTRUDER).parent().unwrap().to_path_buf();
    binaries_in(
        dir,
        &[
            "folla_run",
            "folla_sim",
            "folla_perception",
            "folla_planner",
            "folla_controller",
            "folla_record",
        ],
    )
}

fn out_dir(name: &str) -> PathBuf {
    let base = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("security");
    std::fs::create_dir_all(&base).unwrap();
    base.join(name)
}

/// `launch_scripts/keystore [--policy FILE] DIR`.
fn make_keystore(dir: &Path, policy: Option<&str>) {
    let mut cmd = Command::new(workspace_root().join("launch_scripts/keystore"));
    if let Some(p) = policy {
        let file = dir.with_extension("policy");
        std::fs::write(&file, p).unwrap();
        cmd.arg("--policy").arg(file);
    }
    let out = cmd.arg(dir).output().unwrap();
    assert!(
        out.status.success(),
        "keystore: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

fn result_line(out: &RunOutput, peer: &str) -> Value {
    let p = out.peer(peer);
    let line = lines_with(&p.stdout, "RESULT ")
        .next()
        .unwrap_or_else(|| panic!("{peer}: no RESULT line\n{}", out.dump()));
    serde_json::from_str(line).unwrap()
}

/// The shared secured run and what the two extra participants saw.
struct SecuredRun {
    report: Value,
    ground_truth: Vec<Value>,
    node_logs: Vec<(String, String)>,
    cyclone: Value,
    intruder: Value,
    dump: String,
}

/// The shared run; started by the first test that asks, once (a failed run fails every test
/// that shares it, with its reason, instead of being run again).
fn secured_run() -> &'static SecuredRun {
    static RUN: OnceLock<Result<SecuredRun, String>> = OnceLock::new();
    let run = RUN.get_or_init(|| {
        std::panic::catch_unwind(run_secured).map_err(|p| {
            p.downcast_ref::<String>()
                .cloned()
                .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_default()
        })
    });
    run.as_ref()
        .unwrap_or_else(|e| panic!("the secured run failed: {e}"))
}

fn run_secured() -> SecuredRun {
    let out = out_dir("sim1_secure");
    let _ = std::fs::remove_dir_all(&out);
    std::fs::create_dir_all(&out).unwrap();
    let keystore = out.join("keystore");
    // The runner completes this keystore (its CA is kept, so the intruder stays valid).
    make_keystore(&keystore, Some(INTRUDER_POLICY));
    let ks = keystore.display().to_string();
    let bins = bin_dir();
    let folla_run = bins.join("folla_run").display().to_string();
    let scenario = workspace_root().join("scenarios/thesis_sim1.yaml");
    let python = venv_python();
    assert!(
        python.exists(),
        "{} missing: run launch_scripts/setup",
        python.display()
    );
    let system = [
        folla_run,
        "scenario".into(),
        scenario.display().to_string(),
        "--out".into(),
        out.display().to_string(),
        "--params-dir".into(),
        workspace_root().join("params").display().to_string(),
        "--bin-dir".into(),
        bins.display().to_string(),
        "--no-progress".into(),
        "--secure".into(),
    ];
    let run = NetnsRun::new(Duration::from_secs(300))
        .peer(
            Peer::new(
                "cyclone",
                &[
                    python.display().to_string(),
                    interop_script("unauthenticated_peer.py")
                        .display()
                        .to_string(),
                    "280".into(),
                ],
            )
            .background(),
        )
        .peer(Peer::new("system", &system))
        .peer(
            Peer::new("intruder", &[INTRUDER, "40"])
                .env("ROS_SECURITY_ENABLE", "true")
                .env("ROS_SECURITY_STRATEGY", "Enforce")
                .env("ROS_SECURITY_KEYSTORE", &ks)
                .delay(5.0),
        )
        .run()
        .unwrap();
    let dump = run.dump();
    assert!(!run.timed_out, "secured run timed out\n{dump}");
    assert_eq!(run.peer("system").code, Some(0), "{dump}");
    let read = |f: &str| -> String {
        std::fs::read_to_string(out.join(f)).unwrap_or_else(|e| panic!("{f}: {e}\n{dump}"))
    };
    let mut node_logs = Vec::new();
    for e in std::fs::read_dir(out.join("logs")).unwrap().flatten() {
        let name = e.file_name().to_string_lossy().to_string();
        node_logs.push((name, std::fs::read_to_string(e.path()).unwrap_or_default()));
    }
    node_logs.sort();
    SecuredRun {
        report: serde_json::from_str(&read("report.json")).unwrap(),
        ground_truth: serde_json::from_str(&read("ground_truth.json")).unwrap(),
        node_logs,
        cyclone: result_line(&run, "cyclone"),
        intruder: result_line(&run, "intruder"),
        dump,
    }
}

#[test]
#[ignore = "needs the Python venv and network namespaces: run launch_scripts/test"]
fn the_secured_system_reaches_the_goal_in_sim1() {
    let run = secured_run();
    let r = &run.report;
    assert_eq!(r["reached_goal"], Value::Bool(true), "{r}\n{}", run.dump);
    assert_eq!(r["collisions"], 0, "{r}");
    assert_eq!(r["wall_collisions"], 0, "{r}");
    // Every process of the run, the runner's own node included, used its enclave.
    let secured: Vec<&str> = run
        .node_logs
        .iter()
        .filter(|(_, text)| text.contains("DDS security on"))
        .map(|(n, _)| n.as_str())
        .collect();
    assert_eq!(
        secured.len(),
        run.node_logs.len(),
        "secured: {secured:?} of {:?}",
        run.node_logs.iter().map(|(n, _)| n).collect::<Vec<_>>()
    );
    assert!(run.node_logs.len() >= 4, "{:?}", run.node_logs.len());
    println!("secured sim1: {r}");
}

#[test]
#[ignore = "needs the Python venv and network namespaces: run launch_scripts/test"]
fn an_unauthenticated_cyclone_peer_moves_nothing_and_reads_nothing() {
    let run = secured_run();
    let c = &run.cyclone;
    println!("cyclone peer: {c}");
    assert!(c["sent"]["/cmd_vel"].as_u64().unwrap() > 200, "{c}");
    assert!(c["sent"]["/goal_pose"].as_u64().unwrap() > 20, "{c}");
    // No secured reader matched its writers, and nothing came to its readers.
    assert_eq!(c["matched_readers"]["/cmd_vel"], 0, "{c}");
    assert_eq!(c["matched_readers"]["/goal_pose"], 0, "{c}");
    for topic in ["/plan", "/odom", "/scan_front", "/scan_rear"] {
        assert_eq!(c["received"][topic], 0, "{topic}: {c}");
    }
    // The wheelchair never drove backwards (its commands were -1 m/s) and went to the
    // scenario's goal, not to the one behind the start.
    let min_v = run
        .ground_truth
        .iter()
        .filter_map(|s| s["cmd"][0].as_f64())
        .fold(f64::INFINITY, f64::min);
    assert!(min_v > -0.3, "applied v down to {min_v} m/s");
    assert_eq!(
        run.report["reached_goal"],
        Value::Bool(true),
        "{}",
        run.report
    );
}

#[test]
#[ignore = "needs the Python venv and network namespaces: run launch_scripts/test"]
fn a_valid_identity_without_permission_for_cmd_vel_cannot_publish_it() {
    let run = secured_run();
    let i = &run.intruder;
    println!("intruder: {i}");
    // Authenticated and allowed /odom: it hears the simulator.
    assert!(
        i["odom_received"].as_u64().unwrap() > 50,
        "{i}\n{}",
        run.dump
    );
    // Not allowed /cmd_vel: DDS security refused the writer.
    let why = i["cmd_vel_refused"]
        .as_str()
        .unwrap_or_else(|| panic!("{i}"));
    assert!(!why.is_empty(), "{i}");
    assert_eq!(i["cmd_vel_sent"], 0, "{i}");
}

#[test]
#[ignore = "needs network namespaces: run launch_scripts/test"]
fn enforce_refuses_a_missing_or_tampered_enclave_and_permissive_runs_unsecured() {
    let keystore = out_dir("strategies_keystore");
    let _ = std::fs::remove_dir_all(&keystore);
    make_keystore(&keystore, Some("/tampered pub=/goal_pose\n"));
    // A permissions document edited after signing: it grants /cmd_vel, its signature no
    // longer matches.
    let signed = keystore.join("enclaves/tampered/permissions.p7s");
    let text = std::fs::read_to_string(&signed).unwrap();
    assert!(text.contains("rt/goal_pose"), "{text}");
    std::fs::write(&signed, text.replace("rt/goal_pose", "rt/cmd_vel")).unwrap();
    let ks = keystore.display().to_string();
    let secured = |p: Peer| {
        p.env("ROS_SECURITY_ENABLE", "true")
            .env("ROS_SECURITY_KEYSTORE", &ks)
    };
    // params_probe's node is /probe: the keystore has no such enclave.
    let out = NetnsRun::new(Duration::from_secs(60))
        .peer(secured(Peer::new("enforce", &[PROBE])).env("ROS_SECURITY_STRATEGY", "Enforce"))
        .peer(secured(Peer::new("permissive", &[PROBE])).env("ROS_SECURITY_STRATEGY", "Permissive"))
        .peer(
            secured(Peer::new("override", &[PROBE]))
                .env("ROS_SECURITY_STRATEGY", "Enforce")
                .env("ROS_SECURITY_ENCLAVE_OVERRIDE", "/perception"),
        )
        .peer(
            secured(Peer::new("tampered", &[PROBE]))
                .env("ROS_SECURITY_STRATEGY", "Enforce")
                .env("ROS_SECURITY_ENCLAVE_OVERRIDE", "/tampered"),
        )
        .run()
        .unwrap();
    let dump = out.dump();
    let tampered = out.peer("tampered");
    assert_eq!(tampered.code, Some(2), "{dump}");
    assert!(
        tampered
            .stderr
            .contains("enclave `/tampered`: DDS security refused its files"),
        "{dump}"
    );
    let enforce = out.peer("enforce");
    assert_eq!(enforce.code, Some(2), "{dump}");
    assert!(
        enforce.stderr.contains("enclaves/probe") && enforce.stderr.contains("does not exist"),
        "{dump}"
    );
    let permissive = out.peer("permissive");
    assert_eq!(permissive.code, Some(0), "{dump}");
    assert!(permissive.stderr.contains("WITHOUT DDS security"), "{dump}");
    // The override is honoured, and the enclave's permissions are /perception's: the node
    // /probe may not serve its own parameter services with them.
    let ov = out.peer("override");
    assert_eq!(ov.code, Some(1), "{dump}");
    assert!(
        ov.stderr.contains("DDS security on") && ov.stderr.contains("enclaves/perception"),
        "{dump}"
    );
    assert!(
        ov.stderr
            .contains("Not allowed to create the topic rq/probe/"),
        "{dump}"
    );
}
