//! Interop over DDS, each test inside its own private network namespace:
//! Cyclone DDS (Python) → Rust, Rust → Cyclone DDS (LaserScan 811, PointCloud2 2000 points,
//! late-joining /tf_static), a Replan service round trip between two Rust nodes (through
//! remapped names), parameters served to the rcl_interfaces parameter services, and
//! `ROS_DOMAIN_ID` handling.

use std::time::Duration;

use folla_system_tests::{interop_script, lines_with, venv_python, NetnsRun, Peer};

const GOAL_LISTENER: &str = env!("CARGO_BIN_EXE_interop_goal_listener");
const SENSOR_TALKER: &str = env!("CARGO_BIN_EXE_interop_sensor_talker");
const REPLAN_SERVER: &str = env!("CARGO_BIN_EXE_interop_replan_server");
const REPLAN_CLIENT: &str = env!("CARGO_BIN_EXE_interop_replan_client");
const PROBE: &str = env!("CARGO_BIN_EXE_params_probe");
const PARAM_CLIENT: &str = env!("CARGO_BIN_EXE_param_client");

fn python() -> String {
    let p = venv_python();
    assert!(
        p.exists(),
        "{} is missing: run launch_scripts/setup to create the virtual environment",
        p.display()
    );
    p.display().to_string()
}

fn script(name: &str) -> String {
    interop_script(name).display().to_string()
}

#[test]
#[ignore = "needs the Python venv and network namespaces: run launch_scripts/test"]
fn cyclone_goal_pose_reaches_a_rust_node_on_the_same_domain() {
    let out = NetnsRun::new(Duration::from_secs(60))
        .peer(Peer::new("listener", &[GOAL_LISTENER, "25"]).env("ROS_DOMAIN_ID", "7"))
        .peer(
            Peer::new("writer", &[python(), script("goal_writer.py")])
                .env("ROS_DOMAIN_ID", "7")
                .background()
                .delay(0.5),
        )
        .run()
        .unwrap();
    let l = out.peer("listener");
    assert_eq!(l.code, Some(0), "{}", out.dump());
    let json = lines_with(&l.stdout, "GOAL ").next().expect("no GOAL line");
    let g: serde_json::Value = serde_json::from_str(json).unwrap();
    assert_eq!(g["frame"], "map");
    assert_eq!(
        (g["sec"].as_i64(), g["nanosec"].as_i64()),
        (Some(42), Some(500))
    );
    assert_eq!(
        (g["x"].as_f64(), g["y"].as_f64(), g["z"].as_f64()),
        (Some(7.0), Some(2.0), Some(0.0))
    );
    assert_eq!((g["qx"].as_f64(), g["qy"].as_f64()), (Some(0.0), Some(0.0)));
    assert_eq!((g["qz"].as_f64(), g["qw"].as_f64()), (Some(0.6), Some(0.8)));
    // The writer was stopped by SIGINT and left cleanly.
    assert_eq!(out.peer("writer").code, Some(0), "{}", out.dump());
}

#[test]
#[ignore = "needs the Python venv and network namespaces: run launch_scripts/test"]
fn rust_scan_cloud_and_late_joined_tf_static_arrive_intact_at_cyclone() {
    let out = NetnsRun::new(Duration::from_secs(60))
        .peer(Peer::new("talker", &[SENSOR_TALKER, "2000"]).background())
        .peer(
            Peer::new(
                "reader",
                &[python(), script("sensor_reader.py"), "2000".into()],
            )
            .delay(0.5),
        )
        .run()
        .unwrap();
    let r = out.peer("reader");
    assert_eq!(r.code, Some(0), "{}", out.dump());
    assert!(
        r.stdout.contains("OK scan_front ranges=811"),
        "{}",
        out.dump()
    );
    assert!(
        r.stdout.contains("OK cloud points=2000 bytes=32000"),
        "{}",
        out.dump()
    );
    assert!(
        r.stdout.contains("OK tf_static transforms=3 (late joiner)"),
        "{}",
        out.dump()
    );
    // SIGINT → the talker's loop ends and the process exits 0.
    let t = out.peer("talker");
    assert_eq!(t.code, Some(0), "{}", out.dump());
    assert!(t.stdout.contains("SENT "), "{}", out.dump());
}

#[test]
#[ignore = "needs network namespaces: run launch_scripts/test"]
fn replan_service_round_trip_between_two_rust_nodes_with_remapped_names() {
    let out = NetnsRun::new(Duration::from_secs(60))
        .peer(
            Peer::new(
                "server",
                &[REPLAN_SERVER, "--ros-args", "-r", "replan:=/planner/replan"],
            )
            .background(),
        )
        .peer(
            Peer::new(
                "client",
                &[REPLAN_CLIENT, "--ros-args", "-r", "/replan:=planner/replan"],
            )
            .delay(0.3),
        )
        .run()
        .unwrap();
    let c = out.peer("client");
    assert_eq!(c.code, Some(0), "{}", out.dump());
    let json = lines_with(&c.stdout, "REPLAN ")
        .next()
        .expect("no REPLAN line");
    let v: serde_json::Value = serde_json::from_str(json).unwrap();
    assert_eq!(v["service"], "/planner/replan");
    assert_eq!(v["poses"], 5);
    let s = out.peer("server");
    assert!(s.stdout.contains("READY /planner/replan"), "{}", out.dump());
    assert!(s.stdout.contains("SERVED 1"), "{}", out.dump());
    assert_eq!(s.code, Some(0), "{}", out.dump());
}

#[test]
#[ignore = "needs network namespaces: run launch_scripts/test"]
fn parameters_are_served_read_only_to_parameter_services() {
    let out = NetnsRun::new(Duration::from_secs(60))
        .peer(Peer::new("probe", &[PROBE, "30", "--ros-args", "-p", "a:=4"]).background())
        .peer(Peer::new("client", &[PARAM_CLIENT, "/probe"]).delay(0.3))
        .run()
        .unwrap();
    let c = out.peer("client");
    assert_eq!(c.code, Some(0), "{}", out.dump());
    let list: Vec<String> =
        serde_json::from_str(lines_with(&c.stdout, "LIST ").next().expect("no LIST")).unwrap();
    for n in [
        "a",
        "b",
        "enabled",
        "weights",
        "group.c",
        "group.frame",
        "use_sim_time",
    ] {
        assert!(list.iter().any(|l| l == n), "{n} not listed in {list:?}");
    }
    let get: Vec<String> =
        serde_json::from_str(lines_with(&c.stdout, "GET ").next().expect("no GET")).unwrap();
    assert_eq!(get, vec!["Integer(4)", "Double(0.5)", "Boolean(false)"]);
    let set: serde_json::Value =
        serde_json::from_str(lines_with(&c.stdout, "SET ").next().expect("no SET")).unwrap();
    assert_eq!(set[0]["successful"], false, "{set}");
    assert!(
        set[0]["reason"]
            .as_str()
            .unwrap_or("")
            .contains("read-only"),
        "{set}"
    );
    assert_eq!(out.peer("probe").code, Some(0), "{}", out.dump());
}

#[test]
#[ignore = "needs network namespaces: run launch_scripts/test"]
fn a_bad_ros_domain_id_stops_the_node_with_code_2() {
    let out = NetnsRun::new(Duration::from_secs(30))
        .peer(Peer::new("probe", &[PROBE]).env("ROS_DOMAIN_ID", "banana"))
        .peer(Peer::new("too_big", &[PROBE]).env("ROS_DOMAIN_ID", "300"))
        .run()
        .unwrap();
    for (name, value) in [("probe", "banana"), ("too_big", "300")] {
        let p = out.peer(name);
        assert_eq!(p.code, Some(2), "{}", out.dump());
        assert!(
            p.stderr.contains(&format!("ROS_DOMAIN_ID=`{value}`")),
            "{}",
            out.dump()
        );
    }
}

#[test]
#[ignore = "needs the Python venv and network namespaces: run launch_scripts/test"]
fn sim_time_tf_listener_rosout_and_clean_leave_seen_from_cyclone() {
    const RUNTIME_PROBE: &str = env!("CARGO_BIN_EXE_runtime_probe");
    let out = NetnsRun::new(Duration::from_secs(60))
        .peer(Peer::new("talker", &[SENSOR_TALKER, "10"]).background())
        .peer(Peer::new("observer", &[python(), script("node_observer.py")]).delay(0.3))
        .peer(
            Peer::new(
                "probe",
                &[RUNTIME_PROBE, "--ros-args", "-p", "use_sim_time:=true"],
            )
            .background()
            .delay(0.3),
        )
        .run()
        .unwrap();
    let p = out.peer("probe");
    assert_eq!(p.code, Some(0), "{}", out.dump());
    assert!(p.stdout.contains("SIMTIME 1234.5\n"), "{}", out.dump());
    let tf: Vec<f64> = lines_with(&p.stdout, "TF ")
        .next()
        .expect("no TF line")
        .split_whitespace()
        .map(|v| v.parse().unwrap())
        .collect();
    // laser_rear_T_laser_front through base_link: the lidars sit at (0.45, 0.30, 45°) and
    // (−0.45, −0.30, −135°), so the front one is R(135°)·(0.9, 0.6) from the rear one,
    // turned by 180°.
    assert_eq!(tf.len(), 3);
    let a = 135f64.to_radians();
    let (x, y) = (a.cos() * 0.9 - a.sin() * 0.6, a.sin() * 0.9 + a.cos() * 0.6);
    assert!(
        (tf[0] - x).abs() < 1e-9 && (tf[1] - y).abs() < 1e-9,
        "{tf:?}"
    );
    assert!((tf[2].abs() - std::f64::consts::PI).abs() < 1e-9, "{tf:?}");
    assert!(p.stdout.contains("STOPPED"), "{}", out.dump());
    let o = out.peer("observer");
    assert_eq!(o.code, Some(0), "{}", out.dump());
    assert!(
        o.stdout.contains("OK rosout PROBE_LOG sim time 1234.5"),
        "{}",
        out.dump()
    );
    let left: f64 = lines_with(&o.stdout, "OK left ")
        .next()
        .expect("no OK left")
        .trim()
        .parse()
        .unwrap();
    // Lease expiry would take ≥ 10 s; a clean leave is seen within about a second or two.
    assert!(left < 5.0, "left after {left} s: {}", out.dump());
}

#[test]
#[ignore = "needs network namespaces: run launch_scripts/test"]
fn test_nodes_help_names_their_arguments_without_dds() {
    let runtime_probe = env!("CARGO_BIN_EXE_runtime_probe");
    for (exe, node, own) in [
        (PROBE, "probe", &["[SECS]", "[default: 0]"][..]),
        (PARAM_CLIENT, "param_client", &["<TARGET>"]),
        (GOAL_LISTENER, "goal_listener", &["[SECS]", "[default: 20]"]),
        (
            SENSOR_TALKER,
            "sensor_talker",
            &["[POINTS]", "[default: 2000]"],
        ),
        (REPLAN_SERVER, "global_planner", &[]),
        (REPLAN_CLIENT, "mpc_controller", &[]),
        (runtime_probe, "runtime_probe", &[]),
    ] {
        folla_system_tests::assert_help_without_dds(
            &[exe],
            &folla_system_tests::node_help_needles(node, own),
        );
    }
}
