//! Two hosts over a real link (`launch_scripts/netns --two-hosts`): host A, the wheelchair's
//! computer, runs the simulated driver (`folla_sim`, the hardware stand-in), perception, the
//! controller, the collision monitor and the recorder; host B, the base station, runs the planner and the goal
//! sender. Discovery and data cross `wan0`, a veth pair (clean) or the `folla_link` TAP relay
//! (impaired: 20 ms ± 10 ms delay, 2 % loss each way, seeded).
//!
//! - The link itself, measured with UDP both ways at once: the clean one loses nothing, the
//!   impaired one has the delay, spread and loss asked for and never reorders.
//! - Thesis Sim 1 reaches its goal with no contact on the clean and on the impaired link.
//! - Link loss: the link goes down for 5 s mid-run and comes back; nothing crashes, every
//!   `/cmd_vel` the collision monitor published is finite and within the wheel limits, and the goal
//!   is still reached, and the planner's status reaches the chair again afterwards.
//! - `folla_link` and `launch_scripts/netns` refuse bad options with a reason.
//!
//! Ground truth is the simulator's own record (`--report`, `--record`); `/cmd_vel` is read
//! from the recorder's MCAP. The plan latency across the link is the wall time from the
//! planner's log line for a plan to the controller's `new plan adopted` (one machine, one
//! clock). The runs are real time, so they are serialised. They need root (`ip netns`, TAP
//! devices) and the workspace's binaries (`cargo build --workspace`), so they are ignored
//! in a plain `cargo test`; CI runs them with `--include-ignored`.

use folla_msgs::geometry_msgs::Twist;
use folla_system_tests::{binaries_in, workspace_root, Host, Link, NetnsRun, Peer, RunOutput};
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::{Duration, Instant};

static SERIAL: Mutex<()> = Mutex::new(());

const LINK_PROBE: &str = env!("CARGO_BIN_EXE_link_probe");
const SCENARIO: &str = "scenarios/thesis_sim1.yaml";
/// What the nodes log (the plan lines are info).
const NODE_LOG: &str = "info,rustdds=off,ros2_client=error";

/// The workspace's binaries: next to this test's `deps/` folder.
fn bin_dir() -> PathBuf {
    let exe = std::env::current_exe().expect("test executable");
    let dir = exe
        .parent()
        .and_then(Path::parent)
        .expect("target/<profile>")
        .to_path_buf();
    binaries_in(
        dir,
        &[
            "folla_sim",
            "folla_perception",
            "folla_planner",
            "folla_controller",
            "folla_safety",
            "folla_record",
            "folla_goal",
            "folla_link",
        ],
    )
}

fn out_dir(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
        .join("two_hosts")
        .join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn yaml(path: &Path) -> serde_yaml_ng::Value {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    serde_yaml_ng::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn f64_at(v: &serde_yaml_ng::Value, path: &[&str]) -> f64 {
    let mut v = v;
    for k in path {
        v = &v[*k];
    }
    v.as_f64()
        .unwrap_or_else(|| panic!("{} is not a number", path.join(".")))
}

// ---- the link itself -------------------------------------------------------------------

/// 500 datagrams B → A → B, one every 10 ms.
fn measure_link(link: Link) -> Value {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let out = NetnsRun::new(Duration::from_secs(40))
        .two_hosts(link)
        .env("FOLLA_BIN_DIR", &bin_dir().to_string_lossy())
        .peer(
            Peer::new("echo", &[LINK_PROBE, "echo", "7777", "9"])
                .on(Host::A)
                .background(),
        )
        .peer(
            Peer::new("ping", &[LINK_PROBE, "ping", "10.77.0.1:7777", "500", "10"])
                .on(Host::B)
                .delay(0.5),
        )
        .run()
        .expect("launch_scripts/netns --two-hosts runs");
    assert!(!out.timed_out, "{}", out.dump());
    let ping = out.peer("ping");
    assert_eq!(ping.code, Some(0), "{}", out.dump());
    let line = folla_system_tests::lines_with(&ping.stdout, "LINK ")
        .next()
        .unwrap_or_else(|| panic!("no LINK line\n{}", out.dump()));
    let v: Value = serde_json::from_str(line).unwrap();
    println!("{link:?}: {v}");
    v
}

fn losses(v: &Value) -> (f64, f64) {
    let sent = v["sent"].as_f64().unwrap();
    let there = v["received_there"].as_f64().unwrap();
    let back = v["answered"].as_f64().unwrap();
    (1.0 - there / sent, 1.0 - back / there)
}

#[test]
#[ignore = "needs root (ip netns) and the workspace's binaries; CI runs it"]
fn the_clean_link_is_fast_and_loses_nothing() {
    let v = measure_link(Link::Clean);
    assert_eq!(v["answered"], v["sent"], "{v}");
    assert_eq!(v["reordered"], 0, "{v}");
    assert!(v["rtt_ms"]["mean"].as_f64().unwrap() < 5.0, "{v}");
}

#[test]
#[ignore = "needs root (ip netns, TAP devices) and the workspace's binaries; CI runs it"]
fn the_impaired_link_delays_jitters_and_loses_as_asked() {
    let v = measure_link(Link::Impaired { seed: 11 });
    let (there, back) = losses(&v);
    // 500 datagrams at 2 %: σ ≈ 0.6 %.
    for (dir, loss) in [("B→A", there), ("A→B", back)] {
        assert!((0.002..0.05).contains(&loss), "{dir} loss {loss}: {v}");
    }
    let rtt = &v["rtt_ms"];
    let (min, mean, max) = (
        rtt["min"].as_f64().unwrap(),
        rtt["mean"].as_f64().unwrap(),
        rtt["max"].as_f64().unwrap(),
    );
    // Two one-way delays of 10–30 ms each (held back, never early, behind a slower frame).
    assert!((20.0..28.0).contains(&min), "{v}");
    assert!((38.0..50.0).contains(&mean), "{v}");
    // The spread reaches 2 × 30 ms; a busy machine adds its scheduling delays on top.
    assert!(max > 50.0 && max < 250.0, "{v}");
    assert_eq!(v["reordered"], 0, "{v}");
}

// ---- the system on two hosts -------------------------------------------------------------

/// What a two-host run of Sim 1 left.
struct HostRun {
    out: RunOutput,
    report: Value,
    dir: PathBuf,
    wall_s: f64,
}

impl HostRun {
    fn log(&self, peer: &str) -> &str {
        &self.out.peer(peer).stderr
    }
}

/// When the link goes down, s after the goal sender started, and for how long.
#[derive(Clone, Copy)]
struct Outage {
    after_goal: f64,
    secs: f64,
}

fn sim1(link: Link, outage: Option<Outage>, name: &str) -> HostRun {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let root = workspace_root();
    let bins = bin_dir();
    let dir = out_dir(name);
    let scenario_file = root.join(SCENARIO);
    let scenario = yaml(&scenario_file);
    let goal_at = |i: usize| {
        scenario["wheelchair"]["goal"][i]
            .as_f64()
            .expect("wheelchair.goal: [x, y]")
    };
    let goal = (goal_at(0), goal_at(1));
    let bin = |b: &str| bins.join(b).to_string_lossy().to_string();
    let params = |f: &str| root.join("params").join(f).to_string_lossy().to_string();
    let overrides = write_overrides(&scenario, &dir);
    let node = |role: &str, binary: &str, file: &str, host: Host| {
        Peer::new(
            role,
            &[
                bin(binary),
                "--ros-args".into(),
                "--params-file".into(),
                params(file),
                "--params-file".into(),
                overrides.clone(),
            ],
        )
        .env("RUST_LOG", NODE_LOG)
        .on(host)
        .background()
    };
    let path = |f: &str| dir.join(f).to_string_lossy().to_string();
    let mut run = NetnsRun::new(Duration::from_secs(150))
        .two_hosts(link)
        .env("FOLLA_BIN_DIR", &bins.to_string_lossy())
        .peer(
            Peer::new(
                "recorder",
                &[
                    bin("folla_record"),
                    "--out".into(),
                    path("run.mcap"),
                    "--ros-args".into(),
                    "-p".into(),
                    "use_sim_time:=true".into(),
                ],
            )
            .env("RUST_LOG", NODE_LOG)
            .on(Host::A)
            .background(),
        )
        .peer(node(
            "perception",
            "folla_perception",
            "perception.yaml",
            Host::A,
        ))
        .peer(node(
            "controller",
            "folla_controller",
            "mpc_controller.yaml",
            Host::A,
        ))
        // On the chair, between the controller's /cmd_vel_nav and the base's /cmd_vel.
        .peer(node(
            "collision_monitor",
            "folla_safety",
            "collision_monitor.yaml",
            Host::A,
        ))
        .peer(node(
            "planner",
            "folla_planner",
            "global_planner.yaml",
            Host::B,
        ))
        // Discovery across the link before the run starts.
        .peer(
            Peer::new(
                "sim",
                &[
                    bin("folla_sim"),
                    scenario_file.to_string_lossy().to_string(),
                    "--report".into(),
                    path("sim_report.json"),
                    "--record".into(),
                    path("ground_truth.json"),
                    "--ros-args".into(),
                    "--params-file".into(),
                    params("wheelchair_sim.yaml"),
                ],
            )
            .env("RUST_LOG", NODE_LOG)
            .on(Host::A)
            .delay(4.0),
        )
        .peer(
            Peer::new(
                "goal",
                &[
                    root.join("launch_scripts/goal")
                        .to_string_lossy()
                        .to_string(),
                    goal.0.to_string(),
                    goal.1.to_string(),
                    "--ros-args".into(),
                    "-p".into(),
                    "use_sim_time:=true".into(),
                ],
            )
            .env("RUST_LOG", NODE_LOG)
            .env("FOLLA_BIN_DIR", &bins.to_string_lossy())
            .on(Host::B)
            .delay(2.0),
        );
    if let Some(o) = outage {
        run = run.peer(Peer::new("outage", &["sh", "-c", &outage_script(o)]));
    }
    let started = Instant::now();
    let out = run.run().expect("launch_scripts/netns --two-hosts runs");
    let wall_s = started.elapsed().as_secs_f64();
    assert!(!out.timed_out, "{}", out.dump());
    let text = std::fs::read_to_string(dir.join("sim_report.json"))
        .unwrap_or_else(|e| panic!("sim_report.json: {e}\n{}", out.dump()));
    let report: Value = serde_json::from_str(&text).unwrap();
    HostRun {
        out,
        report,
        dir,
        wall_s,
    }
}

/// `use_sim_time` for the three navigation nodes and the scenario's `parameters:`, as
/// run_scenario applies them after params/<node>.yaml; the file's path.
fn write_overrides(scenario: &serde_yaml_ng::Value, dir: &Path) -> String {
    let mut doc = serde_yaml_ng::Mapping::new();
    for node in [
        "perception",
        "global_planner",
        "mpc_controller",
        "collision_monitor",
    ] {
        let mut params = match &scenario["parameters"][node] {
            serde_yaml_ng::Value::Mapping(m) => m.clone(),
            _ => serde_yaml_ng::Mapping::new(),
        };
        params.insert("use_sim_time".into(), true.into());
        let mut section = serde_yaml_ng::Mapping::new();
        section.insert("ros__parameters".into(), params.into());
        doc.insert(node.into(), section.into());
    }
    let path = dir.join("params.yaml");
    std::fs::write(&path, serde_yaml_ng::to_string(&doc).unwrap()).unwrap();
    path.to_string_lossy().to_string()
}

/// Cuts the link at both ends for `o.secs`, printing B's received-frame counter at the cut
/// and at the restore (the same number: nothing crossed).
fn outage_script(o: Outage) -> String {
    let netns = workspace_root().join("launch_scripts/netns");
    let n = netns.to_string_lossy();
    let rx = format!("'{n}' --host b cat /sys/class/net/wan0/statistics/rx_packets");
    // Started right after the goal sender.
    format!(
        "set -e; sleep {}; '{n}' --link down; echo DOWN $({rx}); sleep {}; echo UP $({rx}); '{n}' --link up",
        o.after_goal,
        o.secs
    )
}

/// The run's safety, from the simulator's record: reached, no contact, the least distance
/// above r_c.
fn assert_safe_arrival(run: &HostRun) {
    let r = &run.report;
    let all = || format!("{r}\n{}", run.out.dump());
    assert_eq!(r["reached_goal"], true, "{}", all());
    assert_eq!(r["end_reason"], "goal_reached", "{}", all());
    assert_eq!(r["collisions"], 0, "{}", all());
    assert_eq!(r["wall_collisions"], 0, "{}", all());
    let min = r["min_distance_m"].as_f64().unwrap();
    assert!(min > 0.75, "least distance {min} m ≤ r_c\n{}", all());
    // Every process ran to the end and stopped on SIGINT by itself.
    for p in &run.out.peers {
        if p.name != "outage" {
            assert_eq!(p.code, Some(0), "{} exited {:?}\n{}", p.name, p.code, all());
        }
    }
}

/// Every message the recorder on host A got on `topic`: (log time in sim s, CDR bytes).
fn recorded(run: &HostRun, topic: &str) -> Vec<(f64, Vec<u8>)> {
    let bytes = std::fs::read(run.dir.join("run.mcap")).expect("run.mcap");
    let mut out = Vec::new();
    for m in mcap::MessageStream::new(&bytes).expect("an MCAP file") {
        let m = m.expect("a readable MCAP message");
        if m.channel.topic == topic {
            out.push((m.log_time as f64 / 1e9, m.data.to_vec()));
        }
    }
    out
}

/// Every `/cmd_vel` the recorder got on host A: (v, ω).
fn recorded_cmd_vel(run: &HostRun) -> Vec<(f64, f64)> {
    recorded(run, "/cmd_vel")
        .iter()
        .map(|(_, data)| {
            let t: Twist = folla_msgs::cdr::from_slice(data).expect("a CDR Twist");
            (t.linear.x, t.angular.z)
        })
        .collect()
}

/// Every command finite and within the drive's limits: each wheel's rim speed v ± ω d / 2
/// at most v_max (the controller's wheel limit ω̄_M = v_max / R), up to 1 mm/s (the QP's
/// solution tolerance: the simulator reports such commands as "scaled by 1.000").
fn assert_commands_sane(run: &HostRun) {
    let p = yaml(&workspace_root().join("params/mpc_controller.yaml"));
    let v_max = f64_at(&p, &["mpc_controller", "ros__parameters", "v_max"]);
    let d = f64_at(
        &p,
        &["mpc_controller", "ros__parameters", "wheel_separation"],
    );
    let cmds = recorded_cmd_vel(run);
    let duration = run.report["sim_time_s"].as_f64().unwrap();
    // The controller commands every τ = 0.2 s.
    assert!(
        cmds.len() as f64 > duration * 2.0,
        "{} commands in {duration} s",
        cmds.len()
    );
    for (i, (v, w)) in cmds.iter().enumerate() {
        assert!(v.is_finite() && w.is_finite(), "command {i}: ({v}, {w})");
        for rim in [v + w * d / 2.0, v - w * d / 2.0] {
            assert!(rim.abs() <= v_max + 1e-3, "command {i}: ({v}, {w})");
        }
    }
}

/// `line` without its terminal colour codes (`ESC [ ... m`).
fn strip_colours(line: &str) -> String {
    let mut out = String::with_capacity(line.len());
    let mut chars = line.chars();
    while let Some(c) = chars.next() {
        if c == '\u{1b}' {
            for d in chars.by_ref() {
                if d == 'm' {
                    break;
                }
            }
        } else {
            out.push(c);
        }
    }
    out
}

/// Seconds of the day of a log line's timestamp (`2026-01-01T12:34:56.789012Z ...`).
fn log_time(line: &str) -> Option<f64> {
    let line = strip_colours(line);
    let stamp = line.split_whitespace().next()?;
    let time = stamp.split_once('T')?.1.trim_end_matches('Z');
    let mut parts = time.split(':');
    let h: f64 = parts.next()?.parse().ok()?;
    let m: f64 = parts.next()?.parse().ok()?;
    let s: f64 = parts.next()?.parse().ok()?;
    Some(h * 3600.0 + m * 60.0 + s)
}

fn times_of(log: &str, needles: &[&str]) -> Vec<f64> {
    log.lines()
        .filter(|l| needles.iter().any(|n| l.contains(n)))
        .filter_map(log_time)
        .collect()
}

/// How much later than the other host's line a plan's "published" log line may be stamped,
/// s: the planner writes it after the publish, and across a clean link the controller can
/// adopt the plan (and log so) first.
const LOG_ORDER_SLACK: f64 = 0.05;

/// Plan latencies across the link, ms: each plan the controller adopted, from the last plan
/// the planner published before it (or within [`LOG_ORDER_SLACK`] after it: latency 0).
fn plan_latencies(run: &HostRun) -> Vec<f64> {
    let published = times_of(run.log("planner"), &["plan published (", "replan ("]);
    let adopted = times_of(run.log("controller"), &["new plan adopted"]);
    adopted
        .iter()
        .filter_map(|a| {
            published
                .iter()
                .rfind(|p| **p <= a + LOG_ORDER_SLACK)
                .map(|p| ((a - p) * 1e3).max(0.0))
        })
        .collect()
}

/// The figures of a run, printed for the record.
fn figures(name: &str, run: &HostRun) -> Value {
    let lat = plan_latencies(run);
    let replans = times_of(run.log("controller"), &["calling /replan"]).len();
    let unanswered = times_of(run.log("controller"), &["unanswered"]).len();
    let r = &run.report;
    let v = serde_json::json!({
        "run": name,
        "wall_s": (run.wall_s * 10.0).round() / 10.0,
        "time_to_goal_s": r["time_to_goal_s"],
        "min_distance_m": r["min_distance_m"],
        "replans_called": replans,
        "replans_unanswered": unanswered,
        "plans_adopted": lat.len(),
        "plan_latency_ms": lat.iter().map(|l| (l * 10.0).round() / 10.0).collect::<Vec<_>>(),
    });
    println!("TWO_HOSTS {v}");
    v
}

#[test]
#[ignore = "needs root (ip netns) and the workspace's binaries; CI runs it"]
fn sim1_reaches_its_goal_across_a_clean_link() {
    let run = sim1(Link::Clean, None, "clean");
    let f = figures("clean", &run);
    assert_safe_arrival(&run);
    assert_commands_sane(&run);
    assert!(f["plans_adopted"].as_u64().unwrap() >= 1, "{f}");
}

#[test]
#[ignore = "needs root (ip netns, TAP devices) and the workspace's binaries; CI runs it"]
fn sim1_reaches_its_goal_across_an_impaired_link() {
    let run = sim1(Link::Impaired { seed: 1 }, None, "impaired");
    let f = figures("impaired", &run);
    assert_safe_arrival(&run);
    assert_commands_sane(&run);
    assert!(f["plans_adopted"].as_u64().unwrap() >= 1, "{f}");
}

#[test]
#[ignore = "needs root (ip netns, TAP devices) and the workspace's binaries; CI runs it"]
fn sim1_survives_the_link_going_down_for_5_s() {
    let outage = Outage {
        after_goal: 6.0,
        secs: 5.0,
    };
    let run = sim1(Link::Impaired { seed: 2 }, Some(outage), "link_loss");
    let f = figures("link_loss", &run);
    let cut = run.out.peer("outage");
    assert_eq!(cut.code, Some(0), "{}", run.out.dump());
    let counter = |tag: &str| -> u64 {
        folla_system_tests::lines_with(&cut.stdout, tag)
            .next()
            .and_then(|s| s.trim().parse().ok())
            .unwrap_or_else(|| panic!("no {tag}line\n{}", run.out.dump()))
    };
    assert_eq!(
        counter("DOWN "),
        counter("UP "),
        "frames reached B during the outage"
    );
    assert_safe_arrival(&run);
    assert_commands_sane(&run);
    assert!(f["plans_adopted"].as_u64().unwrap() >= 1, "{f}");
    // The link came back: the planner's 1 Hz status from host B reaches host A again in the
    // run's last 5 s (the outage ended ~15 s before the run did).
    let end = run.report["sim_time_s"].as_f64().unwrap();
    let late = recorded(&run, "/global_planner/diagnostics")
        .iter()
        .filter(|(t, _)| *t > end - 5.0)
        .count();
    assert!(
        late >= 2,
        "{late} planner statuses in the last 5 s\n{}",
        run.out.dump()
    );
}

#[test]
#[ignore = "needs the workspace's binaries (cargo build --workspace); CI runs it"]
fn bad_link_options_are_refused_with_a_reason() {
    let link = bin_dir().join("folla_link");
    let out = std::process::Command::new(&link)
        .args(["--host-a", "x", "--host-b", "y", "--loss", "1.5"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("loss: 1.5 is not a probability"), "{err}");
    let out = std::process::Command::new(workspace_root().join("launch_scripts/netns"))
        .args(["--two-hosts", "--link", "lossy", "true"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(64));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("`lossy` is not clean or impaired"), "{err}");
    let out = std::process::Command::new(workspace_root().join("launch_scripts/netns"))
        .args(["--host", "a", "true"])
        .env_remove("FOLLA_HOST_A")
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(64));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("only inside launch_scripts/netns --two-hosts"),
        "{err}"
    );
}
