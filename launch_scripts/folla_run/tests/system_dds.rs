//! The whole system over DDS: every node its own process inside one private network namespace
//! per run (`launch_scripts/netns folla_run scenario FILE --out DIR`), as
//! `launch_scripts/run_scenario` runs it.
//!
//! - The thesis's six runs (three scenarios × two ε_max) reach the goal, never closer than
//!   r_c = 0.75 m to a pedestrian, no collision with a person or a wall.
//! - The MCAP of a run decodes completely with the Python `mcap-ros2-support` reader.
//! - Faults: the planner killed mid-run (the controller keeps to its last trajectory and
//!   stops at its end), the controller killed (the driver's watchdog stops the wheelchair),
//!   the controller killed and restarted (navigation resumes), the planner killed and
//!   restarted (the runner gives it the goal again; it plans, navigation goes on).
//!
//! The runs are real time (sim time follows the wall clock), so they are serialised: two at
//! once on a 2-core machine would measure the machine, not the system. The node binaries
//! must sit next to `folla_run` (`cargo build --workspace` puts them there).

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::Mutex;

static SERIAL: Mutex<()> = Mutex::new(());

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn bin_dir() -> PathBuf {
    let exe = PathBuf::from(env!("CARGO_BIN_EXE_folla_run"));
    let dir = exe.parent().unwrap().to_path_buf();
    for b in [
        "folla_sim",
        "folla_perception",
        "folla_planner",
        "folla_controller",
        "folla_safety",
        "folla_record",
    ] {
        assert!(
            dir.join(b).is_file(),
            "{} missing: build the workspace first (cargo build --workspace)",
            dir.join(b).display()
        );
    }
    dir
}

/// One DDS run: its report.json, its dds_run.json and its folder.
struct Run {
    report: Value,
    dds: Value,
    dir: PathBuf,
    stdout: String,
}

impl Run {
    fn ground_truth(&self) -> Vec<Value> {
        let text = std::fs::read_to_string(self.dir.join("ground_truth.json")).unwrap();
        serde_json::from_str::<Vec<Value>>(&text).unwrap()
    }

    fn describe(&self) -> String {
        let logs = self.dir.join("logs");
        let mut s = format!("{}\n", self.stdout);
        if let Ok(entries) = std::fs::read_dir(&logs) {
            for e in entries.flatten() {
                let text = std::fs::read_to_string(e.path()).unwrap_or_default();
                let tail: Vec<&str> = text.lines().rev().take(15).collect();
                s += &format!("--- {} (last lines)\n", e.path().display());
                for l in tail.iter().rev() {
                    s += l;
                    s += "\n";
                }
            }
        }
        s
    }
}

fn dds_run(scenario: &Path, out: &Path, extra: &[&str]) -> Run {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let _ = std::fs::remove_dir_all(out);
    let output = Command::new(repo().join("launch_scripts/netns"))
        .arg(env!("CARGO_BIN_EXE_folla_run"))
        .arg("scenario")
        .arg(scenario)
        .arg("--out")
        .arg(out)
        .arg("--params-dir")
        .arg(repo().join("params"))
        .arg("--bin-dir")
        .arg(bin_dir())
        .arg("--no-progress")
        .args(extra)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&output.stdout).to_string();
    let stderr = String::from_utf8_lossy(&output.stderr).to_string();
    assert!(
        output.status.success(),
        "run of {} failed ({:?}):\n{stdout}\n{stderr}",
        scenario.display(),
        output.status
    );
    let read = |f: &str| -> Value {
        let text = std::fs::read_to_string(out.join(f))
            .unwrap_or_else(|e| panic!("{f}: {e}\n{stdout}\n{stderr}"));
        serde_json::from_str(&text).unwrap()
    };
    let run = Run {
        report: read("report.json"),
        dds: read("dds_run.json"),
        dir: out.to_path_buf(),
        stdout,
    };
    println!("{}: {}", scenario.display(), run.report);
    run
}

fn out_dir(name: &str) -> PathBuf {
    let base = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("system_dds");
    std::fs::create_dir_all(&base).unwrap();
    base.join(name)
}

/// A thesis scenario over DDS, recorded (run.mcap with every node's `~/inputs`), then
/// replayed through the node cores: the outputs must be the recorded ones, bit for bit.
fn thesis(name: &str, epsilon_max: f64) -> Run {
    let set = format!("mpc_controller.epsilon_max={epsilon_max}");
    let extra = vec!["--set", set.as_str()];
    let run = dds_run(
        &repo().join("scenarios").join(format!("{name}.yaml")),
        &out_dir(&format!("{name}_eps{epsilon_max}")),
        &extra,
    );
    let r = &run.report;
    let why = run.describe();
    assert_eq!(
        r["reached_goal"],
        Value::Bool(true),
        "{name} ε_max={epsilon_max}: goal not reached\n{why}"
    );
    let d = r["min_distance_m"]
        .as_f64()
        .expect("pedestrians in the scenario");
    assert!(
        d >= 0.75,
        "{name} ε_max={epsilon_max}: min distance {d} m < r_c\n{why}"
    );
    assert_eq!(r["collisions"], 0, "{name} ε_max={epsilon_max}\n{why}");
    assert_eq!(r["wall_collisions"], 0, "{name} ε_max={epsilon_max}\n{why}");
    assert!(
        r["controller_step_ms"]["p50"].as_f64().is_some(),
        "the controller's diagnostics reached the runner: {r}"
    );
    println!(
        "{name} ε_max={epsilon_max}: replans {} (over DDS)",
        r["replans"]
    );
    assert_replay_identical(&run);
    run
}

/// `folla_run replay` of the run's recording: every recorded `/obstacles`, `/plan`,
/// `/cmd_vel_nav` and `/cmd_vel` message comes out of the cores again with the same bytes.
fn assert_replay_identical(run: &Run) {
    let mcap = run.dir.join("run.mcap");
    let report = folla_run::replay::replay(&mcap, &run.dir.join("replay"))
        .unwrap_or_else(|e| panic!("replay of {}: {e:#}", mcap.display()));
    let nodes: Vec<&str> = report.nodes.iter().map(|n| n.node.as_str()).collect();
    assert_eq!(
        nodes,
        [
            "perception",
            "global_planner",
            "mpc_controller",
            "collision_monitor"
        ]
    );
    for topic in ["/obstacles", "/plan", "/cmd_vel_nav", "/cmd_vel"] {
        let t = report
            .topic(topic)
            .unwrap_or_else(|| panic!("{topic}: not compared: {report:?}"));
        assert!(t.recorded > 0, "{topic}: nothing recorded");
        assert_eq!(
            (t.replayed, t.identical, t.differing),
            (t.recorded, t.recorded, 0),
            "{topic}: replay differs from the DDS run: {t:?}"
        );
    }
    println!("replay of {}: identical", mcap.display());
}

#[test]
#[ignore = "needs the Python venv and network namespaces: run launch_scripts/test"]
fn thesis_sim1_eps_1_over_dds_with_mcap() {
    let run = thesis("thesis_sim1", 1.0);
    // The recording decodes completely with the independent Python reader.
    let mcap = run.dir.join("run.mcap");
    assert!(mcap.is_file(), "no run.mcap\n{}", run.describe());
    let py = repo().join(".venv/bin/python");
    assert!(
        py.exists(),
        "{} missing: run launch_scripts/setup",
        py.display()
    );
    let out = Command::new(py)
        .arg(repo().join("launch_scripts/folla_tools/tests/read_mcap.py"))
        .arg(&mcap)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "read_mcap.py: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    // Python's json writes ±inf (a lidar's "no return", REP 117) as bare Infinity.
    let text = String::from_utf8_lossy(&out.stdout)
        .replace("-Infinity", "null")
        .replace("Infinity", "null")
        .replace("NaN", "null");
    let decoded: Value = serde_json::from_str(&text).unwrap();
    let topics = decoded["topics"].as_object().unwrap();
    for t in [
        "/scan_front",
        "/scan_rear",
        "/odom",
        "/tf",
        "/tf_static",
        "/clock",
        "/map",
        "/cmd_vel_nav",
        "/cmd_vel",
        "/goal_pose",
        "/obstacles",
        "/plan",
        "/sim/pedestrians",
        "/mpc_controller/diagnostics",
        "/global_planner/diagnostics",
        "/collision_monitor/state",
        "/rosout",
    ] {
        let n = topics.get(t).and_then(|v| v["count"].as_u64()).unwrap_or(0);
        assert!(n > 0, "{t}: nothing recorded; topics: {:?}", topics.keys());
    }
    // A 15 s run at 15 Hz per lidar and 50 Hz odometry: most of it is there.
    let scans = topics["/scan_front"]["count"].as_u64().unwrap();
    let t = run.report["sim_time_s"].as_f64().unwrap();
    assert!(
        scans as f64 >= 0.8 * 15.0 * t,
        "{scans} front scans in {t} s of simulation"
    );
}

#[test]
#[ignore = "needs network namespaces: run launch_scripts/test"]
fn thesis_sim1_eps_05_over_dds() {
    thesis("thesis_sim1", 0.5);
}

#[test]
#[ignore = "needs network namespaces: run launch_scripts/test"]
fn thesis_sim2_eps_1_over_dds() {
    thesis("thesis_sim2", 1.0);
}

#[test]
#[ignore = "needs network namespaces: run launch_scripts/test"]
fn thesis_sim2_eps_05_over_dds() {
    thesis("thesis_sim2", 0.5);
}

#[test]
#[ignore = "needs network namespaces: run launch_scripts/test"]
fn thesis_sim3_eps_1_over_dds() {
    thesis("thesis_sim3", 1.0);
}

#[test]
#[ignore = "needs network namespaces: run launch_scripts/test"]
fn thesis_sim3_eps_2_over_dds() {
    thesis("thesis_sim3", 2.0);
}

/// An empty corridor: the plan is a straight line, so where the wheelchair must end is known.
fn corridor(name: &str, duration: f64) -> PathBuf {
    let path = out_dir(&format!("{name}.yaml"));
    std::fs::write(
        &path,
        format!(
            "name: {name}\n\
             description: empty corridor for the fault tests\n\
             world:\n  bounds: [0.0, 0.0, 10.0, 4.0]\n\
             wheelchair:\n  start: [1.0, 2.0, 0.0]\n  goal: [8.0, 2.0]\n\
             pedestrians:\n  model: constant_velocity\n  list: []\n\
             duration: {duration}\n\
             seed: 3\n"
        ),
    )
    .unwrap();
    path
}

/// (t, x, speed command v) of each ground-truth sample.
fn motion(run: &Run) -> Vec<(f64, f64, f64)> {
    run.ground_truth()
        .iter()
        .map(|s| {
            (
                s["t"].as_f64().unwrap(),
                s["pose"][0].as_f64().unwrap(),
                s["cmd"][0].as_f64().unwrap(),
            )
        })
        .collect()
}

fn event_time(run: &Run, what: &str) -> f64 {
    run.dds["events"]
        .as_array()
        .unwrap()
        .iter()
        .find(|e| e[1].as_str().is_some_and(|s| s.starts_with(what)))
        .and_then(|e| e[0].as_f64())
        .unwrap_or_else(|| panic!("no `{what}` event: {}", run.dds))
}

#[test]
#[ignore = "needs network namespaces: run launch_scripts/test"]
fn planner_dies_controller_keeps_last_trajectory_and_stops_at_its_end() {
    let scenario = corridor("fault_planner", 25.0);
    let run = dds_run(
        &scenario,
        &out_dir("fault_planner"),
        &["--no-record", "--fault", "planner@3"],
    );
    let why = run.describe();
    let killed = event_time(&run, "killed folla_planner");
    assert!(killed >= 3.0, "{why}");
    // The plan made before the kill ends at the goal: the controller follows it there.
    assert_eq!(run.report["reached_goal"], Value::Bool(true), "{why}");
    assert!(
        run.report["time_to_goal_s"].as_f64().unwrap() > killed,
        "the goal was reached after the planner died\n{why}"
    );
    // The run goes on for the scenario's hold_s after arrival: the chair's centre ends at the
    // goal, at rest.
    let m = motion(&run);
    let (_, x_end, v_end) = *m.last().unwrap();
    assert!((x_end - 8.0).abs() < 0.25, "ended at x = {x_end}\n{why}");
    assert!(
        v_end.abs() < 1e-9,
        "still commanded {v_end} m/s at the end\n{why}"
    );
    // Not a single replan answered after the kill.
    let log: Value =
        serde_json::from_str(&std::fs::read_to_string(run.dir.join("log.json")).unwrap()).unwrap();
    assert_eq!(
        log["plans"].as_array().unwrap().len(),
        1,
        "one plan only (the goal's)\n{why}"
    );
    // The controller survived its planner: it stopped on the runner's SIGINT (exit 0).
    let exits = run.dds["exits"].as_array().unwrap();
    assert!(
        exits
            .iter()
            .any(|e| e[0] == "controller" && e[1].as_i64() == Some(0)),
        "controller exits: {exits:?}\n{why}"
    );
}

#[test]
#[ignore = "needs network namespaces: run launch_scripts/test"]
fn controller_dies_watchdog_stops_the_wheelchair() {
    let scenario = corridor("fault_controller", 12.0);
    let run = dds_run(
        &scenario,
        &out_dir("fault_controller"),
        &["--no-record", "--fault", "controller@4"],
    );
    let why = run.describe();
    let killed = event_time(&run, "killed folla_controller");
    let m = motion(&run);
    let moving_before = m
        .iter()
        .filter(|(t, _, _)| *t > killed - 1.0 && *t < killed)
        .any(|(_, _, v)| *v > 0.1);
    assert!(
        moving_before,
        "the wheelchair was not moving before the kill\n{why}"
    );
    // The watchdog (0.5 s) zeroes the command; leave 0.5 s more for the runner's reaction.
    let late: Vec<_> = m.iter().filter(|(t, _, _)| *t > killed + 1.0).collect();
    assert!(
        !late.is_empty(),
        "the run ended right after the kill\n{why}"
    );
    for (t, _, v) in &late {
        assert!(
            v.abs() < 1e-9,
            "command {v} m/s at t = {t} s after the kill\n{why}"
        );
    }
    let x_stop = late[0].1;
    let x_end = m.last().unwrap().1;
    assert!(
        (x_end - x_stop).abs() < 0.05,
        "moved {} m after stopping\n{why}",
        x_end - x_stop
    );
    assert_eq!(run.report["reached_goal"], Value::Bool(false), "{why}");
}

#[test]
#[ignore = "needs network namespaces: run launch_scripts/test"]
fn controller_restarted_mid_run_resumes_navigation() {
    let scenario = corridor("fault_restart", 40.0);
    let run = dds_run(
        &scenario,
        &out_dir("fault_restart"),
        &["--no-record", "--fault", "controller@4:7"],
    );
    let why = run.describe();
    let killed = event_time(&run, "killed folla_controller");
    let restarted = event_time(&run, "restarted folla_controller");
    let m = motion(&run);
    let stopped = m
        .iter()
        .filter(|(t, _, _)| *t > killed + 1.0 && *t < restarted)
        .all(|(_, _, v)| v.abs() < 1e-9);
    assert!(
        stopped,
        "the wheelchair did not stop while the controller was dead\n{why}"
    );
    assert_eq!(run.report["reached_goal"], Value::Bool(true), "{why}");
    assert!(
        run.report["time_to_goal_s"].as_f64().unwrap() > restarted,
        "{why}"
    );
}

#[test]
#[ignore = "needs network namespaces: run launch_scripts/test"]
fn planner_restarted_mid_run_gets_the_goal_again_and_navigation_resumes() {
    let scenario = corridor("fault_planner_restart", 40.0);
    let run = dds_run(
        &scenario,
        &out_dir("fault_planner_restart"),
        &["--no-record", "--fault", "planner@2:4"],
    );
    let why = run.describe();
    let restarted = event_time(&run, "restarted folla_planner");
    let goals: Vec<f64> = run.dds["events"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|e| e[1].as_str().is_some_and(|s| s.starts_with("goal (")))
        .filter_map(|e| e[0].as_f64())
        .collect();
    assert!(
        goals.iter().any(|t| *t >= restarted),
        "the goal was not given to the new planner: {goals:?}\n{why}"
    );
    let log: Value =
        serde_json::from_str(&std::fs::read_to_string(run.dir.join("log.json")).unwrap()).unwrap();
    let plan_times: Vec<f64> = log["plans"]
        .as_array()
        .unwrap()
        .iter()
        .filter_map(|p| p["t"].as_f64())
        .collect();
    assert!(
        plan_times.iter().any(|t| *t > restarted),
        "no plan from the restarted planner: {plan_times:?}\n{why}"
    );
    assert_eq!(run.report["reached_goal"], Value::Bool(true), "{why}");
}

/// `folla_run` parses its command line before anything else (no node, no DDS), so its help
/// and usage errors are tested without a network namespace.
#[test]
fn help_of_every_subcommand_and_usage_errors() {
    let run = |args: &[&str]| {
        let out = Command::new(env!("CARGO_BIN_EXE_folla_run"))
            .args(args)
            .output()
            .unwrap();
        let text = String::from_utf8_lossy(&out.stdout).to_string()
            + &String::from_utf8_lossy(&out.stderr);
        (out.status.code(), text)
    };
    for (args, needles) in [
        (
            &["--help"][..],
            &["scenario", "evaluate", "replay", "defaults"][..],
        ),
        (
            &["scenario", "--help"],
            &["--out <DIR>", "--fault <NODE@T[:T2]>", "--set"],
        ),
        (
            &["evaluate", "--help"],
            &["<SPEC>...", "--jobs <N>", "--variants"],
        ),
        (&["replay", "--help"], &["<RUN.mcap>", "--out <DIR>"]),
        (&["defaults", "--help"], &["Usage: folla_run defaults"]),
    ] {
        let (code, text) = run(args);
        assert_eq!(code, Some(0), "{args:?}: {text}");
        for n in needles {
            assert!(text.contains(n), "{args:?}: `{n}` missing:\n{text}");
        }
    }
    for args in [
        &[][..],
        &["bogus"],
        &["scenario", "s.yaml"],
        &["scenario", "s.yaml", "--out", "o", "--no-such-option"],
        &["evaluate", "--out", "o"],
    ] {
        let (code, text) = run(args);
        assert_eq!(code, Some(2), "{args:?}: {text}");
    }
}
