//! `launch_scripts/navigation` with stand-in node binaries (shell stubs, no DDS): each node
//! gets `--ros-args`, its own parameter file, the user's files and ROS arguments in order,
//! and SIGTERM to the script stops all of them and ends the script with code 0.

use std::path::Path;
use std::process::Command;
use std::time::{Duration, Instant};

use folla_system_tests::workspace_root;

const STUB: &str = r#"#!/bin/sh
name=$(basename "$0")
trap 'echo stopped > "$STUB_OUT/$name.stopped"; exit 0' TERM
echo "$@" > "$STUB_OUT/$name.args"
while :; do sleep 0.05; done
"#;

fn wait_until(what: &str, timeout: Duration, mut ok: impl FnMut() -> bool) {
    let t = Instant::now();
    while !ok() {
        assert!(t.elapsed() < timeout, "timed out waiting for {what}");
        std::thread::sleep(Duration::from_millis(50));
    }
}

#[test]
fn navigation_passes_params_and_ros_args_and_forwards_sigterm() {
    use std::os::unix::fs::PermissionsExt;
    let dir = std::env::temp_dir().join(format!("folla-nav-{}", std::process::id()));
    let bin = dir.join("bin");
    let out = dir.join("out");
    std::fs::create_dir_all(&bin).unwrap();
    std::fs::create_dir_all(&out).unwrap();
    let nodes = [
        "folla_perception",
        "folla_planner",
        "folla_controller",
        "folla_safety",
    ];
    for n in nodes {
        let p = bin.join(n);
        std::fs::write(&p, STUB).unwrap();
        std::fs::set_permissions(&p, std::fs::Permissions::from_mode(0o755)).unwrap();
    }
    let user = dir.join("user.yaml");
    std::fs::write(&user, "/**:\n  ros__parameters:\n    use_sim_time: true\n").unwrap();
    let mut child = Command::new(workspace_root().join("launch_scripts/navigation"))
        .arg("--params-file")
        .arg(&user)
        .args(["-p", "use_sim_time:=true", "-r", "/cmd_vel:=/wheel/cmd"])
        .env("FOLLA_BIN_DIR", &bin)
        .env("STUB_OUT", &out)
        .spawn()
        .unwrap();
    let args_of = |n: &str| std::fs::read_to_string(out.join(format!("{n}.args")));
    wait_until("the four nodes", Duration::from_secs(20), || {
        nodes.iter().all(|n| args_of(n).is_ok())
    });
    let tail = format!(
        "--params-file {} -p use_sim_time:=true -r /cmd_vel:=/wheel/cmd",
        user.display()
    );
    let own = |n: &str| -> Option<String> {
        let files: &[&str] = match n {
            "folla_perception" => &["perception.yaml"],
            "folla_planner" => &["planner.yaml", "global_planner.yaml"],
            "folla_safety" => &["collision_monitor.yaml"],
            _ => &["controller.yaml", "mpc_controller.yaml"],
        };
        files
            .iter()
            .map(|f| workspace_root().join("params").join(f))
            .find(|p| Path::new(p).is_file())
            .map(|p| p.display().to_string())
    };
    for n in nodes {
        let a = args_of(n).unwrap();
        let a = a.trim();
        let expected = match own(n) {
            Some(f) => format!("--ros-args --params-file {f} {tail}"),
            None => format!("--ros-args {tail}"),
        };
        assert_eq!(a, expected, "{n}");
    }
    let pid = child.id().to_string();
    assert!(Command::new("kill")
        .args(["-TERM", &pid])
        .status()
        .unwrap()
        .success());
    let t = Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        assert!(
            t.elapsed() < Duration::from_secs(20),
            "navigation did not exit"
        );
        std::thread::sleep(Duration::from_millis(50));
    };
    assert_eq!(status.code(), Some(0));
    for n in nodes {
        assert!(
            out.join(format!("{n}.stopped")).exists(),
            "{n} was not stopped"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn navigation_refuses_a_missing_parameter_file() {
    let s = Command::new(workspace_root().join("launch_scripts/navigation"))
        .args(["--params-file", "/nonexistent/x.yaml"])
        .env("FOLLA_BIN_DIR", "/nonexistent")
        .output()
        .unwrap();
    assert_eq!(s.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&s.stderr).contains("no such parameter file"));
}
