//! The recorder over DDS, inside a private network namespace: a test talker publishes known
//! messages (two latched before the recorder starts), `folla_record` records them, and the
//! Python `mcap-ros2-support` reader (`tests/read_mcap.py`) must decode the whole file with the
//! values the talker sent.

use std::path::PathBuf;
use std::process::Command;
use std::time::Duration;

use folla_system_tests::{venv_python, NetnsRun, Peer};
use serde_json::Value;

const RECORD: &str = env!("CARGO_BIN_EXE_folla_record");
const TALKER: &str = env!("CARGO_BIN_EXE_folla_tools_test_talker");

fn wall_nanos() -> u64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .unwrap()
        .as_nanos() as u64
}

fn read_mcap(file: &std::path::Path) -> Value {
    let script = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/read_mcap.py");
    let py = venv_python();
    assert!(
        py.exists(),
        "{} missing: run launch_scripts/setup",
        py.display()
    );
    let out = Command::new(py).arg(script).arg(file).output().unwrap();
    assert!(
        out.status.success(),
        "read_mcap.py failed ({:?}): {}",
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

fn f(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

#[test]
#[ignore = "needs the Python venv and network namespaces: run launch_scripts/test"]
fn recorded_mcap_decodes_completely_with_the_python_reader() {
    let dir = std::env::temp_dir().join(format!("folla-record-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("run.mcap");
    let _ = std::fs::remove_file(&file);
    let t0 = wall_nanos();
    let run = NetnsRun::new(Duration::from_secs(90))
        .peer(Peer::new("talker", &[TALKER, "5"]))
        // Starts after the talker has published its latched /tf_static and /plan.
        .peer(
            Peer::new("recorder", &[RECORD, "--out", file.to_str().unwrap()])
                .background()
                .delay(1.0),
        )
        .run()
        .unwrap();
    let t1 = wall_nanos();
    let talker = run.peer("talker");
    assert_eq!(talker.code, Some(0), "{}", run.dump());
    assert!(talker.stdout.contains("SENT 5"), "{}", run.dump());
    let rec = run.peer("recorder");
    assert_eq!(rec.code, Some(0), "{}", run.dump());
    assert!(
        rec.stdout.contains("RECORDED /scan_front 5"),
        "{}",
        run.dump()
    );
    assert!(
        rec.stdout.contains("RECORDED /tf_static 1"),
        "{}",
        run.dump()
    );

    let j = read_mcap(&file);
    assert_eq!(j["profile"], "ros2");
    assert!(j["chunks"].as_u64().unwrap() >= 1, "{j}");
    let channels = j["channels"].as_object().unwrap();
    // The 23 topics of docs/interfaces.md, the four nodes' ~/inputs records and the
    // navigate_to_pose action's status.
    assert_eq!(channels.len(), 27, "{j}");
    for (topic, c) in channels {
        assert_eq!(c["schema_encoding"], "ros2msg", "{topic}");
        assert_eq!(c["message_encoding"], "cdr", "{topic}");
    }
    assert_eq!(
        channels["/scan_front"]["schema"],
        "sensor_msgs/msg/LaserScan"
    );
    assert_eq!(
        channels["/obstacles"]["schema"],
        "folla_msgs/msg/ObstacleArray"
    );
    assert_eq!(channels["/rosout"]["schema"], "rcl_interfaces/msg/Log");
    assert_eq!(
        channels["/navigate_to_pose/_action/status"]["schema"],
        "action_msgs/msg/GoalStatusArray"
    );
    assert_eq!(
        channels["/global_planner/inputs"]["schema"],
        "folla_msgs/msg/InputRecord"
    );

    let topics = &j["topics"];
    let count = |t: &str| topics[t]["count"].as_u64().unwrap_or(0);
    for (t, n) in [
        ("/scan_front", 5),
        ("/odom", 5),
        ("/obstacles", 5),
        ("/cmd_vel", 5),
        ("/tf_static", 1),
        ("/plan", 1),
        ("/scan_rear", 0),
        ("/map", 0),
    ] {
        assert_eq!(count(t), n, "{t}: {j}");
    }

    // LaserScan: 811 beams, beam b of scan i = 1 + b/1000 + i.
    let scan = &topics["/scan_front"];
    let first = &scan["first"];
    assert_eq!(first["header"]["frame_id"], "laser_front");
    assert_eq!(first["ranges"]["len"], 811);
    assert!(
        (f(&first["ranges"]["head"][1]) - 1.001).abs() < 1e-6,
        "{first}"
    );
    let last = &scan["last"];
    assert_eq!(last["header"]["stamp"]["nanosec"], 4000);
    let expected_sum = 811.0 * 5.0 + (810.0 * 811.0 / 2.0) / 1000.0;
    assert!(
        (f(&last["ranges"]["sum"]) - expected_sum).abs() < 1e-2,
        "{last}"
    );
    assert!((f(&last["range_max"]) - 10.0).abs() < 1e-6);

    // Odometry: x = 0.25 i, yaw 0.5.
    let odom = &topics["/odom"]["last"];
    assert_eq!(f(&odom["pose"]["pose"]["position"]["x"]), 1.0);
    assert_eq!(odom["child_frame_id"], "base_link");
    assert!((f(&odom["pose"]["pose"]["orientation"]["z"]) - 0.25f64.sin()).abs() < 1e-12);
    // ObstacleArray: ids i and 100 + i.
    let obs = &topics["/obstacles"]["last"]["obstacles"];
    assert_eq!(
        (obs[0]["id"].as_u64(), obs[1]["id"].as_u64()),
        (Some(4), Some(104))
    );
    assert_eq!(f(&obs[1]["position"]["x"]), 2.0);
    assert_eq!(f(&obs[0]["radius"]), 0.3);
    // Twist (no header).
    let cmd = &topics["/cmd_vel"]["last"];
    assert!((f(&cmd["linear"]["x"]) - 0.4).abs() < 1e-12);
    assert_eq!(f(&cmd["angular"]["z"]), -0.2);
    // The latched ones, though published before the recorder existed.
    let tf = &topics["/tf_static"]["first"]["transforms"];
    let children: Vec<&str> = (0..3)
        .map(|i| tf[i]["child_frame_id"].as_str().unwrap())
        .collect();
    assert_eq!(children, ["odom", "laser_front", "laser_rear"]);
    let plan = &topics["/plan"]["first"];
    assert_eq!(plan["poses"].as_array().unwrap().len(), 4);
    assert_eq!(plan["poses"][3]["header"]["stamp"]["sec"], 5);
    assert_eq!(f(&plan["poses"][3]["pose"]["position"]["x"]), 3.0);

    // publish_time = header stamp; log_time = receive (wall) time; Twist: publish = log.
    let times = |t: &str, k: &str| -> Vec<u64> {
        topics[t][k]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_u64().unwrap())
            .collect()
    };
    let scan_pub: Vec<u64> = (0..5).map(|i| 10_000_000_000 + i * 1000).collect();
    assert_eq!(times("/scan_front", "publish_times"), scan_pub);
    let odom_pub: Vec<u64> = (0..5).map(|i| (20 + i) * 1_000_000_000).collect();
    assert_eq!(times("/odom", "publish_times"), odom_pub);
    assert_eq!(times("/tf_static", "publish_times"), [1_000_000_000]);
    assert_eq!(
        times("/cmd_vel", "publish_times"),
        times("/cmd_vel", "log_times")
    );
    for t in ["/scan_front", "/odom", "/plan", "/cmd_vel"] {
        for lt in times(t, "log_times") {
            assert!(
                (t0..=t1).contains(&lt),
                "{t}: log_time {lt} outside [{t0}, {t1}]"
            );
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn recorder_without_out_exits_2_before_any_dds() {
    for args in [&[][..], &["--out"][..], &["--out", "a.mcap", "extra"][..]] {
        let out = Command::new(RECORD).args(args).output().unwrap();
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        // clap's error, naming the option (and pointing at --help).
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            err.starts_with("error: ") && err.contains("--help"),
            "{args:?}: {err}"
        );
    }
    // An unknown parameter is refused the same way (a parameters struct with deny_unknown).
    let out = Command::new(RECORD)
        .args(["--out", "x.mcap", "--ros-args", "-p", "no_such:=1"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("no_such"));
}

#[test]
#[ignore = "needs network namespaces: run launch_scripts/test"]
fn recorder_help_names_its_options_without_dds() {
    folla_system_tests::assert_help_without_dds(
        &[RECORD],
        &folla_system_tests::node_help_needles("recorder", &["-o, --out <FILE.mcap>"]),
    );
}

#[test]
#[ignore = "needs network namespaces: run launch_scripts/test"]
fn talker_help_names_its_argument_without_dds() {
    folla_system_tests::assert_help_without_dds(
        &[TALKER],
        &folla_system_tests::node_help_needles("test_talker", &["[N]", "[default: 5]"]),
    );
}
