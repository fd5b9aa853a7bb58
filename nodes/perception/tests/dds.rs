//! The `folla_perception` node over DDS, against an independent peer (Cyclone DDS's Python
//! binding, `tests/dds/perception_check.py`), both inside ONE private network namespace.
//!
//! The peer is the node's whole world: `/clock` (the node runs with `use_sim_time`),
//! `/tf_static`, `/tf`, `/map`, ray-cast scans of a walking pedestrian on `/scan_front`, the
//! rear lidar's walls on `/scan_rear`, and a standing person seen only in a PointCloud2 on
//! `/cloud`. After a warm-up it runs phases of sim time; in each bad phase the good streams go
//! on and one kind of bad message is added. One DDS run serves every test here (the first test
//! to need it starts it; the others wait for it), and each case has its own test, assertions
//! and failure message:
//!
//! - good data: `/obstacles` in frame `map`, both people where they are (≤ 0.10 m) with a
//!   velocity estimate, no ghost;
//! - per bad case: while bad messages keep coming the node keeps publishing correct
//!   `/obstacles` from the good streams, and its stderr carries that case's warning exactly
//!   once (throttled: not once per message);
//! - ids stay the same through every phase (no reset, no re-birth) and SIGINT ends the node
//!   with exit code 0.
#![cfg(feature = "ros")]

use std::collections::BTreeSet;
use std::sync::OnceLock;
use std::time::Duration;

use folla_system_tests::{lines_with, venv_python, workspace_root, NetnsRun, Peer, RunOutput};
use serde_json::Value;

/// The walking pedestrian within this of the truth, m (the required accuracy: ±0.1 m).
const WALKER_POSITION_TOLERANCE: f64 = 0.10;
/// The standing person (there to show clouds are used) within this of the truth, m: 33 cloud
/// points over half its body put its box up to ≈ 0.075 m off.
const STANDING_POSITION_TOLERANCE: f64 = 0.15;
/// In at least this share of a phase's `/obstacles` messages both people are present (not
/// all: a loaded machine may stall the node past the coast time now and then; a dropped stream
/// leaves them out of most messages).
const FOUND_SHARE: f64 = 0.9;
/// Walker's velocity estimate within this of the truth at every message, m/s (it is seen by
/// an 811-beam scan at 2–5 m).
const WALKER_VELOCITY_TOLERANCE: f64 = 0.10;
/// Standing person's velocity estimate within this of zero at every message, m/s (it is seen
/// only through 33 cloud points over half its body).
const STANDING_VELOCITY_TOLERANCE: f64 = 0.20;

struct Outcome {
    run: RunOutput,
    warmup: Option<Value>,
    phases: Vec<Value>,
}

impl Outcome {
    fn node_stderr(&self) -> &str {
        &self.run.peer("node").stderr
    }

    fn phase(&self, name: &str) -> &Value {
        self.phases
            .iter()
            .find(|p| p["phase"] == name)
            .unwrap_or_else(|| panic!("no PHASE line for `{name}`:\n{}", self.run.dump()))
    }

    /// Lines of the node's stderr that are warnings containing `text`.
    fn warnings_with(&self, text: &str) -> Vec<&str> {
        self.node_stderr()
            .lines()
            .filter(|l| l.contains("WARN") && l.contains(text))
            .collect()
    }
}

fn outcome() -> &'static Outcome {
    static OUTCOME: OnceLock<Outcome> = OnceLock::new();
    OUTCOME.get_or_init(|| {
        let python = venv_python();
        assert!(
            python.exists(),
            "{} is missing: run launch_scripts/setup",
            python.display()
        );
        let peer = workspace_root().join("tests/dds/perception_check.py");
        let run = NetnsRun::new(Duration::from_secs(120))
            .peer(
                Peer::new(
                    "node",
                    &[
                        env!("CARGO_BIN_EXE_folla_perception"),
                        "--ros-args",
                        "-p",
                        "use_sim_time:=true",
                        "-p",
                        "cloud_topics:=[/cloud]",
                        // A track whose data stopped vanishes after 0.6 s (default 1 s), so
                        // a stream that the node wrongly dropped shows as missing people.
                        "-p",
                        "publish_coast_time:=0.6",
                    ],
                )
                .env("RUST_LOG", "info,rustdds=error")
                .background(),
            )
            .peer(
                Peer::new(
                    "peer",
                    &[python.display().to_string(), peer.display().to_string()],
                )
                .delay(0.3),
            )
            .run()
            .expect("launch_scripts/netns starts");
        let out = &run.peer("peer").stdout;
        let parse = |s: &str| serde_json::from_str::<Value>(s).ok();
        let warmup = lines_with(out, "WARMUP ").next().and_then(parse);
        let phases = lines_with(out, "PHASE ").filter_map(parse).collect();
        Outcome {
            run,
            warmup,
            phases,
        }
    })
}

fn f(v: &Value, key: &str) -> f64 {
    v[key]
        .as_f64()
        .unwrap_or_else(|| panic!("no number `{key}` in {v}"))
}

/// The node kept publishing correct `/obstacles` through phase `name`: a message for at least
/// half the scans, both people in nearly every message ([`FOUND_SHARE`]) and where they are
/// in every message that has them, no ghost, frame `map`.
fn assert_phase_healthy(o: &Outcome, name: &str) {
    let warm = o
        .warmup
        .as_ref()
        .unwrap_or_else(|| panic!("no WARMUP line:\n{}", o.run.dump()));
    assert_eq!(
        warm["ok"],
        true,
        "warm-up: the node never tracked both people for 1 s:\n{}",
        o.run.dump()
    );
    let p = o.phase(name);
    let msgs = f(p, "messages");
    assert!(
        msgs >= f(p, "ticks") / 2.0,
        "{name}: only {msgs} /obstacles messages for {} scans: {p}",
        p["ticks"]
    );
    for who in ["walker", "standing"] {
        let found = f(p, &format!("{who}_found"));
        assert!(
            found >= FOUND_SHARE * msgs,
            "{name}: {who} missing from {} of {msgs} /obstacles messages (stream dropped?): {p}",
            msgs - found
        );
    }
    assert_eq!(f(p, "ghosts"), 0.0, "{name}: ghost obstacles: {p}");
    assert_eq!(
        p["frames_ok"], true,
        "{name}: /obstacles not in frame map: {p}"
    );
    for (who, tol) in [
        ("walker", WALKER_POSITION_TOLERANCE),
        ("standing", STANDING_POSITION_TOLERANCE),
    ] {
        let e = f(p, &format!("{who}_pos"));
        assert!(e <= tol, "{name}: {who} position error {e} m > {tol}: {p}");
    }
    let ev = f(p, "walker_vel");
    assert!(
        ev <= WALKER_VELOCITY_TOLERANCE,
        "{name}: walker velocity error {ev} m/s > {WALKER_VELOCITY_TOLERANCE}: {p}"
    );
    let ev = f(p, "standing_vel");
    assert!(
        ev <= STANDING_VELOCITY_TOLERANCE,
        "{name}: standing person's speed {ev} m/s > {STANDING_VELOCITY_TOLERANCE}: {p}"
    );
}

/// Phase `name` sent many bad messages, and the node's stderr warns about them exactly once.
fn assert_warned_once(o: &Outcome, name: &str, text: &str) {
    let p = o.phase(name);
    let sent = f(p, "bad_sent");
    assert!(sent >= 15.0, "{name}: only {sent} bad messages sent: {p}");
    let w = o.warnings_with(text);
    assert_eq!(
        w.len(),
        1,
        "{name}: {sent} bad messages should give exactly one throttled warning containing \
         {text:?}, got {}:\n{w:#?}\n--- node stderr:\n{}",
        w.len(),
        o.node_stderr()
    );
}

#[test]
#[ignore = "needs the Python venv and network namespaces: run launch_scripts/test"]
fn good_data_gives_both_people_in_map_frame_with_velocities() {
    let o = outcome();
    assert_phase_healthy(o, "good");
}

#[test]
#[ignore = "needs the Python venv and network namespaces: run launch_scripts/test"]
fn nan_and_negative_ranges_are_skipped_the_valid_rays_used_and_inf_is_no_fault() {
    let o = outcome();
    // The walker is seen only by these scans: still tracked means their valid rays were used.
    assert_phase_healthy(o, "nan_ranges");
    let p = o.phase("nan_ranges");
    // Every scan of the run carried +inf and −inf (REP-117 "no return" / "too close"): the
    // one warning comes from the NaN/negative scans and counts only those.
    let counts = format!(
        "({} NaN, {} negative of 811)",
        f(p, "nan"),
        f(p, "negative")
    );
    assert_warned_once(o, "nan_ranges", "/scan_front: invalid ranges skipped");
    let w = o.warnings_with("/scan_front: invalid ranges skipped");
    assert!(
        w[0].contains(&counts),
        "the warning should report {counts}: {}",
        w[0]
    );
}

#[test]
#[ignore = "needs the Python venv and network namespaces: run launch_scripts/test"]
fn a_range_count_that_does_not_match_the_angles_is_dropped() {
    let o = outcome();
    assert_phase_healthy(o, "count_mismatch");
    assert_warned_once(
        o,
        "count_mismatch",
        "/scan_rear: scan dropped: scan has 700 ranges but its angles call for 811",
    );
}

#[test]
#[ignore = "needs the Python venv and network namespaces: run launch_scripts/test"]
fn a_cloud_without_x_and_y_is_dropped() {
    let o = outcome();
    assert_phase_healthy(o, "cloud_without_xy");
    assert_warned_once(
        o,
        "cloud_without_xy",
        "/cloud: cloud dropped: point cloud has no field \"x\"",
    );
}

#[test]
#[ignore = "needs the Python venv and network namespaces: run launch_scripts/test"]
fn a_cloud_whose_data_length_is_not_width_times_point_step_is_dropped() {
    let o = outcome();
    assert_phase_healthy(o, "cloud_bad_length");
    // 33 points × 16 bytes, 10 bytes cut.
    assert_warned_once(
        o,
        "cloud_bad_length",
        "/cloud: cloud dropped: point cloud data has 518 bytes, layout needs 528",
    );
}

#[test]
#[ignore = "needs the Python venv and network namespaces: run launch_scripts/test"]
fn a_scan_in_a_frame_tf_does_not_know_is_dropped() {
    let o = outcome();
    assert_phase_healthy(o, "unknown_frame");
    assert_warned_once(
        o,
        "unknown_frame",
        "/scan_rear: dropped, no transform map ← \"laser_ghost\"",
    );
}

#[test]
#[ignore = "needs the Python venv and network namespaces: run launch_scripts/test"]
fn a_stale_scan_is_dropped_without_resetting_the_tracks() {
    let o = outcome();
    assert_phase_healthy(o, "stale_stamp");
    assert_warned_once(o, "stale_stamp", "/scan_rear: stale input dropped: stamp");
    // The scan is stamped 30 s before the peer's clock; the node reads the age against the
    // last `/clock` it has, which is best effort: one clock message lost or late under load
    // is a tick (1/15 s) less.
    let warnings = o.warnings_with("stale input dropped");
    let age = warnings.first().and_then(|w| {
        let (before, _) = w.split_once(" s old")?;
        before.rsplit(' ').next()?.parse::<f64>().ok()
    });
    assert!(
        age.is_some_and(|a| (a - 30.0).abs() <= 0.2),
        "the stale warning should give the age, 30 s within 3 clock ticks ({age:?}):\n{}",
        o.node_stderr()
    );
}

#[test]
#[ignore = "needs the Python venv and network namespaces: run launch_scripts/test"]
fn a_scan_stamped_in_the_future_is_dropped_without_blocking_later_scans() {
    let o = outcome();
    assert_phase_healthy(o, "future_stamp");
    assert_warned_once(
        o,
        "future_stamp",
        "/scan_rear: input from the future dropped",
    );
}

#[test]
#[ignore = "needs the Python venv and network namespaces: run launch_scripts/test"]
fn after_all_that_the_same_tracks_go_on_and_the_node_stops_cleanly() {
    let o = outcome();
    assert_phase_healthy(o, "good_after");
    // One walker id and one standing-person id over every phase: no reset, no re-birth.
    let mut ids = BTreeSet::new();
    for p in &o.phases {
        for id in p["ids"].as_array().into_iter().flatten() {
            ids.insert(id.as_str().unwrap_or_default().to_string());
        }
    }
    assert_eq!(
        ids.len(),
        2,
        "ids changed across phases (tracks reset or re-born): {ids:?}"
    );
    assert_eq!(o.phases.len(), 9, "{}", o.run.dump());
    assert!(!o.run.timed_out, "the run timed out:\n{}", o.run.dump());
    assert_eq!(o.run.peer("peer").code, Some(0), "{}", o.run.dump());
    assert_eq!(
        o.run.peer("node").code,
        Some(0),
        "SIGINT should end the node with exit code 0:\n{}",
        o.run.dump()
    );
    assert!(
        o.node_stderr().contains("perception stopped"),
        "{}",
        o.node_stderr()
    );
}

/// The stamp `X` of a tf warning "... no transform map ← "frame" at X s: ...", s.
fn tf_warning_stamp(line: &str) -> Option<f64> {
    let rest = line.split("no transform").nth(1)?;
    let at = rest.split(" at ").nth(1)?;
    at.split(" s").next()?.trim().parse().ok()
}

#[test]
#[ignore = "needs the Python venv and network namespaces: run launch_scripts/test"]
fn good_data_gives_no_warning_of_its_own() {
    let o = outcome();
    let warm = o.warmup.as_ref().expect("no WARMUP line");
    // Sim time starts at 1000 s (the peer's T0); the warm-up ends this much later.
    let warm_end = 1000.0 + f(warm, "sim_s");
    // Every warning of the node is one of the seven bad cases', or a tf warning during the
    // warm-up, for a scan that came before the transforms (DDS delivers /tf, /tf_static and
    // the scans independently).
    let expected = [
        "invalid ranges skipped",
        "ranges but its angles call for",
        "point cloud has no field",
        "point cloud data has",
        "laser_ghost",
        "stale input dropped",
        "input from the future dropped",
    ];
    // The node's own warnings: its core's (logged through folla_ros::core) and its binary's.
    let unexpected: Vec<&str> = o
        .node_stderr()
        .lines()
        .filter(|l| l.contains("WARN"))
        .filter(|l| l.contains("folla_ros::core") || l.contains("folla_perception"))
        .filter(|l| !expected.iter().any(|e| l.contains(e)))
        .filter(|l| !tf_warning_stamp(l).is_some_and(|t| t < warm_end))
        .collect();
    assert!(
        unexpected.is_empty(),
        "warnings nobody asked for (warm-up ended at {warm_end} s):\n{unexpected:#?}"
    );
}

#[test]
fn tf_warning_stamps_are_read() {
    let line = "WARN folla_ros::core: /scan_front: dropped, no transform map ← \"laser_front\" \
                at 1000.067 s: no tf path from `laser_front` to `map`";
    assert_eq!(tf_warning_stamp(line), Some(1000.067));
    assert_eq!(tf_warning_stamp("WARN stale input dropped"), None);
}

#[test]
#[ignore = "needs network namespaces: run launch_scripts/test"]
fn help_names_the_node_and_the_ros_arguments_without_dds() {
    folla_system_tests::assert_help_without_dds(
        &[env!("CARGO_BIN_EXE_folla_perception")],
        &folla_system_tests::node_help_needles("perception", &["/obstacles", "--version"]),
    );
}
