//! The `folla_controller` node over DDS, in a real closed loop: the example
//! `controller_dds_peer` (a unicycle integrating `/cmd_vel_nav`, `/clock`, `/tf`, `/tf_static`,
//! `/odom`, `/map`, `/plan`, `/obstacles` and, in one scenario, the `/replan` server) starts
//! the node as the launch scripts do (`--params-file params/mpc_controller.yaml`, then
//! `-p use_sim_time:=true` and the scenario's overrides), all inside one private network
//! namespace, and records what it sees; these tests make the assertions on that record and
//! on the node's log.
//!
//! - `tracks_a_plan_refuses_bad_input_and_brakes_on_stale_odometry`: `/cmd_vel_nav` with v > 0,
//!   the plan followed within 5 cm in a corridor from `/map` (wall rows active), diagnostics
//!   keys present and parseable, obstacles with NaN or a negative radius skipped, a plan with
//!   a repeated stamp and a plan (and obstacles) in a wrong frame refused while the old plan
//!   is kept, and with `/odom` stopped (while `/clock` runs) the commands brake to exactly
//!   zero within `odom_timeout + v/a_max` (+ 0.7 s).
//! - `replans_on_tracking_error_and_adopts_the_answer`: the wheelchair held still → `/replan`
//!   called (reason `tracking_error`, error > ε_max), one call at a time though the answer
//!   takes 1.5 s and the cooldown is 0.5 s, the returned trajectory (towards +y) adopted and
//!   followed; SIGINT while moving → a zero command.
//! - `without_a_planner_keeps_its_trajectory_to_the_end`: no `/replan` server → the calls
//!   time out after `replan_timeout`, the node keeps its trajectory, follows it to its end and
//!   stops.
//! - `a_crossing_pedestrian_is_given_room_over_dds`: a pedestrian on `/obstacles` walks
//!   across the plan; the centre distance stays ≥ r_c − 5 cm = 0.70 m and inside r_c the
//!   wheelchair never moves towards the pedestrian (see the test), the pedestrian's rows and
//!   slack show in the diagnostics, `~/markers` carry constraint lines and personal spaces;
//!   every command's wheel speeds (all scenarios) stay within v_max / R.
//! - `node_drives_a_cyclone_peer_along_its_plan`: the same closed loop against Cyclone DDS
//!   (`tests/dds/controller_cyclone_check.py`), an implementation independent of ros2-client.
//!
//! The example is built by `cargo test -p folla_controller` (examples are built with the
//! tests); `cargo test --test dds` alone does not build it.
#![cfg(feature = "ros")]

use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::Duration;

use folla_controller::ros_convert::diag_keys as keys;
use folla_system_tests::{venv_python, workspace_root, NetnsRun, Peer};
use serde_json::Value;

/// Node defaults the assertions use (`ControllerParams::default()`).
const ODOM_TIMEOUT: f64 = 0.5;
const A_MAX: f64 = 0.3;
const EPSILON: f64 = 0.25;
const V_MAX: f64 = 0.6;
const WHEEL_RADIUS: f64 = 0.17;
const WHEEL_SEPARATION: f64 = 0.56;
/// r_c: wheelchair radius 0.45 m + the pedestrian's 0.3 m.
const R_C: f64 = 0.75;

/// `<target>/<profile>/examples/controller_dds_peer`, next to this test's `deps/`.
/// The runs are closed loops in real time (the peer integrates the chair on the wall clock):
/// one at a time, so that on a two-core machine no run's timing depends on the others'.
static SERIAL: Mutex<()> = Mutex::new(());

fn peer_exe() -> PathBuf {
    let exe = std::env::current_exe().expect("test executable path");
    let profile_dir = exe
        .parent()
        .and_then(Path::parent)
        .expect("test executable in <target>/<profile>/deps");
    let peer = profile_dir.join("examples/controller_dds_peer");
    assert!(
        peer.exists(),
        "{} missing: build it with `cargo test -p folla_controller` or \
         `cargo build -p folla_controller --example controller_dds_peer`",
        peer.display()
    );
    peer
}

/// What one scenario produced.
struct Run {
    result: Value,
    node_log: String,
    peer_log: String,
}

impl Run {
    fn dump(&self) -> String {
        let tail = |s: &str| {
            s.chars()
                .rev()
                .take(4000)
                .collect::<Vec<_>>()
                .into_iter()
                .rev()
        };
        // The chair every 0.5 s (the peer's states are at 50 Hz), to see what it did.
        let track: String = self
            .states()
            .iter()
            .step_by(25)
            .map(|s| {
                format!(
                    "  t {:.2} x {:.3} y {:.3} yaw {:.3} err {}\n",
                    s.0,
                    s.1,
                    s.2,
                    s.3,
                    s.4.map_or("-".into(), |e| format!("{e:.3}"))
                )
            })
            .collect();
        format!(
            "events {}\nreplans {}\n--- chair\n{track}--- node log (tail)\n{}\n--- peer log (tail)\n{}",
            self.result["events"],
            self.result["replans"],
            tail(&strip_ansi(&self.node_log)).collect::<String>(),
            tail(&strip_ansi(&self.peer_log)).collect::<String>()
        )
    }

    fn event(&self, name: &str) -> f64 {
        self.result["events"][name]
            .as_f64()
            .unwrap_or_else(|| panic!("no event `{name}`\n{}", self.dump()))
    }

    /// `(t, v, ω)` of every `/cmd_vel_nav` received (NaN where the value was not a number).
    fn cmds(&self) -> Vec<(f64, f64, f64)> {
        let num = |v: &Value| v.as_f64().unwrap_or(f64::NAN);
        self.result["cmds"]
            .as_array()
            .map(|a| {
                a.iter()
                    .map(|c| (num(&c[0]), num(&c[1]), num(&c[2])))
                    .collect()
            })
            .unwrap_or_default()
    }

    /// `(t, x, y, yaw, peer's tracking error of P)` at 50 Hz.
    fn states(&self) -> Vec<(f64, f64, f64, f64, Option<f64>)> {
        self.result["states"]
            .as_array()
            .map(|a| {
                a.iter()
                    .map(|s| {
                        let f = |i: usize| s[i].as_f64().unwrap_or(f64::NAN);
                        (f(0), f(1), f(2), f(3), s[4].as_f64())
                    })
                    .collect()
            })
            .unwrap_or_default()
    }

    /// `(t, values)` of every "mpc" diagnostic.
    fn diags(&self) -> Vec<(f64, serde_json::Map<String, Value>)> {
        self.result["diags"]
            .as_array()
            .map(|a| {
                a.iter()
                    .filter_map(|d| Some((d["t"].as_f64()?, d["values"].as_object()?.clone())))
                    .collect()
            })
            .unwrap_or_default()
    }
}

fn strip_ansi(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    let mut it = s.chars();
    while let Some(c) = it.next() {
        if c == '\u{1b}' {
            for d in it.by_ref() {
                if d.is_ascii_alphabetic() {
                    break;
                }
            }
        } else {
            out.push(c);
        }
    }
    out
}

/// Runs the peer (which runs the node) in one fresh network namespace.
fn run(scenario: &str) -> Run {
    let dir = std::env::temp_dir().join(format!(
        "folla-controller-dds-{}-{scenario}",
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("temp dir");
    let argv = [
        peer_exe(),
        PathBuf::from(scenario),
        PathBuf::from(env!("CARGO_BIN_EXE_folla_controller")),
        dir.clone(),
        workspace_root().join("params/mpc_controller.yaml"),
    ]
    .map(|a| a.display().to_string());
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let out = NetnsRun::new(Duration::from_secs(90))
        .peer(Peer::new("peer", &argv).env("RUST_LOG", "warn,rustdds=off,ros2_client=error"))
        .run()
        .expect("launch_scripts/netns runs");
    let peer = out.peer("peer");
    let status = (!out.timed_out).then_some(peer.code).flatten();
    let read = |f: &str| std::fs::read_to_string(dir.join(f)).unwrap_or_default();
    let run = Run {
        result: serde_json::from_str(&read("result.json")).unwrap_or(Value::Null),
        node_log: read("node.log"),
        peer_log: format!("{}{}{}", peer.stdout, peer.stderr, out.shell_stderr),
    };
    assert!(
        status == Some(0),
        "peer failed or timed out ({status:?})\n{}",
        run.dump()
    );
    assert!(
        run.result["error"].is_null(),
        "peer error: {}\n{}",
        run.result["error"],
        run.dump()
    );
    assert_eq!(
        run.result["node_exit"].as_i64(),
        Some(0),
        "the node must exit 0 on SIGINT\n{}",
        run.dump()
    );
    let _ = std::fs::remove_dir_all(&dir);
    run
}

/// Every command a finite number with both wheel speeds within ω̄_M = v_max / R (eq. 5.35);
/// the last one (after SIGINT) exactly zero.
fn assert_commands_finite_and_final_zero(r: &Run) {
    let cmds = r.cmds();
    assert!(cmds.len() > 20, "{} commands\n{}", cmds.len(), r.dump());
    for c in &cmds {
        assert!(
            c.1.is_finite() && c.2.is_finite(),
            "non-finite command {c:?}"
        );
        for wheel in [
            c.1 + 0.5 * WHEEL_SEPARATION * c.2,
            c.1 - 0.5 * WHEEL_SEPARATION * c.2,
        ] {
            assert!(
                wheel.abs() / WHEEL_RADIUS <= V_MAX / WHEEL_RADIUS + 1e-6,
                "wheel speed {} rad/s above {} in {c:?}",
                wheel.abs() / WHEEL_RADIUS,
                V_MAX / WHEEL_RADIUS
            );
        }
    }
    let sigint = r.event("sigint_sent");
    let last = cmds.last().copied().unwrap_or((0.0, 1.0, 1.0));
    assert!(
        last.0 >= sigint,
        "no command after SIGINT: last at {}, SIGINT at {sigint}",
        last.0
    );
    assert_eq!(
        (last.1, last.2),
        (0.0, 0.0),
        "the command on shutdown must be zero"
    );
}

/// The node's own step timing line ("controller stopped ... p50_ms=... p99_ms=...").
fn node_step_timing(log: &str) -> String {
    log.lines()
        .find(|l| l.contains("controller stopped"))
        .and_then(|l| l.find("steps=").map(|i| l[i..].to_string()))
        .unwrap_or_else(|| "no timing line".into())
}

fn parse_f64(values: &serde_json::Map<String, Value>, key: &str) -> f64 {
    let s = values
        .get(key)
        .and_then(Value::as_str)
        .unwrap_or_else(|| panic!("diagnostics key `{key}` missing: {values:?}"));
    s.parse::<f64>()
        .unwrap_or_else(|_| panic!("diagnostics `{key}` = {s:?} is not a number"))
}

#[test]
#[ignore = "needs network namespaces: run launch_scripts/test"]
fn tracks_a_plan_refuses_bad_input_and_brakes_on_stale_odometry() {
    let r = run("track");
    let log = strip_ansi(&r.node_log);
    let t0 = r.event("plan_t0");
    let stale = r.event("stale_from");
    let cmds = r.cmds();
    assert_commands_finite_and_final_zero(&r);
    assert!(
        cmds.iter().any(|c| c.0 < stale && c.1 > 0.25),
        "never drove at the plan's 0.3 m/s\n{}",
        r.dump()
    );

    // Tracking: P within 5 cm of P_ref(t) from 2 s into the plan until /odom stops (this
    // window holds every bad input, so it also shows the old plan was kept).
    let states = r.states();
    let window: Vec<f64> = states
        .iter()
        .filter(|s| s.0 >= t0 + 2.0 && s.0 <= stale)
        .filter_map(|s| s.4)
        .collect();
    assert!(window.len() > 100, "{} states in the window", window.len());
    let worst = window.iter().copied().fold(0.0, f64::max);
    assert!(worst < 0.05, "tracking error up to {worst} m");
    let moved = states
        .iter()
        .filter(|s| s.0 <= stale)
        .map(|s| s.1)
        .fold(0.0, f64::max);
    assert!(moved > 1.2, "moved only {moved} m along the plan");
    let lateral = states.iter().map(|s| s.2.abs()).fold(0.0, f64::max);
    assert!(
        lateral < 0.02,
        "left the line by {lateral} m (a bad plan adopted?)"
    );

    // Diagnostics: every key present and parseable; the node's tracking error agrees.
    let diags = r.diags();
    let numeric = [
        keys::SLACK_PERSONAL_SPACE_MAX,
        keys::SOLVE_TIME_MS,
        keys::SOLVER_ITERATIONS,
        keys::CONSTRAINED_PEDESTRIANS,
        keys::ACTIVE_PEDESTRIAN_ROWS,
        keys::ACTIVE_WALL_ROWS,
        keys::SKIPPED_OBSTACLES,
        keys::REPLANS,
        keys::CMD_V,
        keys::CMD_OMEGA,
    ];
    let tracking: Vec<&serde_json::Map<String, Value>> = diags
        .iter()
        .filter(|d| d.0 > t0 + 2.0 && d.0 < stale)
        .map(|d| &d.1)
        .collect();
    assert!(
        tracking.len() > 10,
        "{} diagnostics while tracking",
        tracking.len()
    );
    for v in &tracking {
        let status = v.get(keys::STATUS).and_then(Value::as_str).unwrap_or("");
        assert!(
            matches!(status, "Solved" | "Relaxed"),
            "status {status}: {v:?}"
        );
        for key in numeric {
            let x = parse_f64(v, key);
            assert!(x.is_finite() && x >= -1.0, "{key} = {x}");
        }
        let e = parse_f64(v, keys::TRACKING_ERROR);
        assert!(e < 0.05, "node's tracking error {e}");
        let slack_a = v[keys::SLACK_ACCELERATION].as_str().unwrap_or("");
        let parts: Vec<f64> = slack_a.split(',').filter_map(|p| p.parse().ok()).collect();
        assert_eq!(parts.len(), 2, "slack_acceleration {slack_a:?}");
        for key in [
            keys::SOLVER_STATUS,
            keys::SOLVER_REBUILT,
            keys::SLACK_VIRTUAL_BOX,
            keys::REPLAN_PENDING,
            keys::SLACK_PERSONAL_SPACE,
        ] {
            assert!(v.contains_key(key), "key {key} missing");
        }
        assert!(v[keys::SOLVER_STATUS]
            .as_str()
            .is_some_and(|s| s.starts_with("Solved")));
        assert!(parse_f64(v, keys::SOLVE_TIME_MS) > 0.0);
    }
    assert!(
        r.result["markers"].as_u64().unwrap_or(0) > 10,
        "few ~/markers"
    );
    // The corridor's walls (1 m from the line, within wall_radius 1.2 m) give rows.
    assert!(log.contains("map indexed"), "/map not used\n{}", r.dump());
    assert!(
        tracking
            .iter()
            .any(|v| parse_f64(v, keys::ACTIVE_WALL_ROWS) > 0.0),
        "no wall rows from /map"
    );

    // Bad obstacles: two of three skipped with a warning, the node keeps driving.
    let bad_obs = r.event("bad_obstacles");
    let skipped: Vec<f64> = diags
        .iter()
        .filter(|d| d.0 > bad_obs + 0.3 && d.0 < stale)
        .map(|d| parse_f64(&d.1, keys::SKIPPED_OBSTACLES))
        .collect();
    assert!(
        !skipped.is_empty() && skipped.iter().all(|&s| s == 2.0),
        "skipped {skipped:?}"
    );
    assert!(
        log.contains("invalid obstacle(s) skipped"),
        "no obstacle warning\n{}",
        r.dump()
    );
    // One (throttled) line names every skipped obstacle.
    assert!(log.contains("2 invalid obstacle(s) skipped: obstacle 7: non-finite"));
    assert!(log.contains("; obstacle 8: radius -0.2 m is negative"));
    // Bad plans and a wrong-frame /obstacles: refused with a warning.
    assert!(
        log.contains("/plan refused, keeping the current trajectory: non-increasing stamps"),
        "repeated-stamp plan not refused\n{}",
        r.dump()
    );
    assert!(log.contains("/plan refused, keeping the current trajectory: frame `odom`"));
    assert!(log.contains("/obstacles dropped: frame `odom`"));
    assert_eq!(
        log.matches("new plan adopted").count(),
        1,
        "a bad plan was adopted"
    );
    let last_bad = r.event("bad_obstacles_3");
    assert!(
        cmds.iter()
            .any(|c| c.0 > last_bad + 0.3 && c.0 < stale && c.1 > 0.25),
        "the node stopped driving after the bad input"
    );

    // Stale odometry: braking from the last command to exactly zero, by at most a_max τ per
    // step, no later than odom_timeout + v/a_max + 0.7 s (the detecting step may come up to
    // one τ late, plus DDS and scheduling delays on a loaded machine).
    let v_stale = cmds.iter().rfind(|c| c.0 <= stale).map_or(0.0, |c| c.1);
    assert!(v_stale > 0.25, "not moving when /odom stopped: {v_stale}");
    let zero_by = stale + ODOM_TIMEOUT + v_stale / A_MAX + 0.7;
    let after: Vec<(f64, f64, f64)> = cmds.iter().copied().filter(|c| c.0 > stale).collect();
    let late: Vec<&(f64, f64, f64)> = after.iter().filter(|c| c.0 >= zero_by).collect();
    assert!(late.len() >= 5, "{} commands after {zero_by}", late.len());
    for c in &late {
        assert_eq!(
            (c.1, c.2),
            (0.0, 0.0),
            "still moving at {} s after /odom stopped",
            c.0 - stale
        );
    }
    // From the last MPC command on, the speed falls by at most a_max τ per step.
    let first_stale = diags
        .iter()
        .find(|d| {
            d.0 > stale && d.1.get(keys::STATUS).and_then(Value::as_str) == Some("StaleOdometry")
        })
        .map(|d| d.0)
        .unwrap_or_else(|| panic!("no StaleOdometry diagnostics\n{}", r.dump()));
    assert!(
        first_stale < stale + ODOM_TIMEOUT + 0.5,
        "stale detected late: {first_stale}"
    );
    let from = after
        .iter()
        .rposition(|c| c.0 < first_stale - 0.1)
        .unwrap_or(0);
    for w in after[from..].windows(2) {
        assert!(w[1].1 <= w[0].1 + 1e-9, "speed rose while braking: {w:?}");
        assert!(
            w[0].1 - w[1].1 <= A_MAX * 0.2 + 1e-6,
            "braked harder than a_max: {w:?}"
        );
    }
    assert!(log.contains("s old (> 0.5 s): braking"));
    let zero_at = after
        .iter()
        .find(|c| c.1 == 0.0)
        .map_or(f64::NAN, |c| c.0 - stale);
    println!(
        "track: P tracking error max {:.4} m (plan time 2 s → /odom stop), lateral max {:.4} m; \
         stale: stale status {:.2} s and v = 0 {:.2} s after /odom stopped (bound {:.2} s); \
         node: {}",
        worst,
        lateral,
        first_stale - stale,
        zero_at,
        zero_by - stale,
        node_step_timing(&log)
    );
}

#[test]
#[ignore = "needs network namespaces: run launch_scripts/test"]
fn replans_on_tracking_error_and_adopts_the_answer() {
    let r = run("replan");
    let log = strip_ansi(&r.node_log);
    assert_commands_finite_and_final_zero(&r);
    let replans = r.result["replans"].as_array().cloned().unwrap_or_default();
    assert!(!replans.is_empty(), "no /replan call\n{}", r.dump());
    let first = &replans[0];
    assert_eq!(first["reason"], "tracking_error");
    let err = first["tracking_error"].as_f64().unwrap_or(0.0);
    assert!(err > 0.4 && err < 0.6, "tracking_error {err} (ε_max 0.4)");
    // One call at a time: the answer takes 1.5 s, the cooldown is 0.5 s.
    assert_eq!(
        r.result["max_in_flight"].as_u64(),
        Some(1),
        "overlapping calls"
    );
    for w in replans.windows(2) {
        let answered = w[0]["t_response"].as_f64().unwrap_or(f64::INFINITY);
        let next = w[1]["t_request"].as_f64().unwrap_or(0.0);
        assert!(
            next > answered,
            "a call at {next} before the answer at {answered}"
        );
    }
    let t_resp = first["t_response"]
        .as_f64()
        .unwrap_or_else(|| panic!("first call never answered\n{}", r.dump()));
    assert!(
        log.contains("replan adopted"),
        "answer not adopted\n{}",
        r.dump()
    );

    // The commands turn towards the new trajectory (+y, to the left) and follow it.
    let cmds = r.cmds();
    assert!(
        cmds.iter()
            .any(|c| c.0 > t_resp && c.0 < t_resp + 2.0 && c.2 > 0.3),
        "no left turn after the answer\n{}",
        r.dump()
    );
    let states = r.states();
    let sigint = r.event("sigint_sent");
    let at = |t: f64| states.iter().find(|s| s.0 >= t).copied();
    let s3 = at(t_resp + 3.0).expect("state 3 s after the answer");
    assert!(s3.3 > 1.0, "heading {} rad 3 s after the answer", s3.3);
    let s_end = at(sigint - 0.05).expect("state before SIGINT");
    let p_y = s_end.2 + EPSILON * s_end.3.sin();
    assert!(p_y > 0.8, "P only reached y = {p_y}");
    // The new trajectory leaves at 90° to the chair's heading: turning in place within
    // alpha_max (1.2 rad/s²) and the steering cost takes over 2 s, during which P falls behind
    // (0.16 m measured), then the chair converges and follows (0.036 m from 6 s on, measured,
    // while the reference slows down to its end).
    let err_max = |from: f64| {
        states
            .iter()
            .filter(|s| s.0 > from && s.0 < sigint)
            .filter_map(|s| s.4)
            .fold(0.0, f64::max)
    };
    let peak = err_max(t_resp);
    assert!(peak < 0.3, "tracking error after the answer up to {peak} m");
    let converged = states
        .iter()
        .filter(|s| s.0 > t_resp + 6.0 && s.0 < sigint && s.4.is_some())
        .count();
    assert!(
        converged > 20,
        "{converged} states from 6 s after the answer to SIGINT"
    );
    let worst = err_max(t_resp + 6.0);
    assert!(
        worst < 0.05,
        "tracking error on the new trajectory, 6 s after the answer, up to {worst} m"
    );
    // SIGINT came while moving.
    let v_before = cmds.iter().rfind(|c| c.0 < sigint).map_or(0.0, |c| c.1);
    assert!(v_before > 0.2, "not moving at SIGINT: {v_before}");
    println!(
        "replan: {} call(s), first at tracking error {err:.3} m, answered after {:.2} s; \
         heading {:.2} rad 3 s later; tracking error after the answer max {peak:.4} m, from \
         6 s on max {worst:.6} m ({converged} states); \
         v {v_before:.3} → 0 on SIGINT; node: {}",
        replans.len(),
        t_resp - first["t_request"].as_f64().unwrap_or(f64::NAN),
        s3.3,
        node_step_timing(&log)
    );
}

#[test]
#[ignore = "needs network namespaces: run launch_scripts/test"]
fn without_a_planner_keeps_its_trajectory_to_the_end() {
    let r = run("planner_dies");
    let log = strip_ansi(&r.node_log);
    assert_commands_finite_and_final_zero(&r);
    assert!(
        log.contains("calling /replan"),
        "no /replan call\n{}",
        r.dump()
    );
    assert!(
        log.contains("replan failed: /replan: call 1 unanswered after 1.5 s"),
        "no timeout\n{}",
        r.dump()
    );
    assert!(!log.contains("replan adopted"));
    // The call is pending for replan_timeout (sim time runs at wall speed here).
    let diags = r.diags();
    let pending = |d: &(f64, serde_json::Map<String, Value>)| {
        d.1.get(keys::REPLAN_PENDING).and_then(Value::as_str) == Some("true")
    };
    let start = diags
        .iter()
        .find(|d| pending(d))
        .map(|d| d.0)
        .expect(keys::REPLAN_PENDING);
    let end = diags
        .iter()
        .find(|d| d.0 > start && !pending(d) && d.1.contains_key(keys::REPLAN_PENDING))
        .map(|d| d.0)
        .expect("replan_pending cleared");
    assert!(end - start > 1.2, "pending only {} s", end - start);

    // It follows the only trajectory it has to the end and stops with its centre C there.
    let goal = (r.event("plan_end_x"), r.event("plan_end_y"));
    let states = r.states();
    let last = states.last().copied().expect("states");
    let miss = (last.1 - goal.0).hypot(last.2 - goal.1);
    assert!(miss < 0.15, "C stopped {miss} m from the trajectory's end");
    assert!(diags
        .iter()
        .any(|d| d.1.get(keys::STATUS).and_then(Value::as_str) == Some("GoalReached")));
    let sigint = r.event("sigint_sent");
    let cmds = r.cmds();
    let tail: Vec<_> = cmds.iter().filter(|c| c.0 > sigint - 1.5).collect();
    assert!(tail.len() >= 5);
    for c in tail {
        assert_eq!((c.1, c.2), (0.0, 0.0), "still moving at the end: {c:?}");
    }
    assert!(cmds.iter().any(|c| c.1 > 0.25), "never drove");
    println!(
        "planner_dies: replan pending {:.2} s (timeout 1.5 s), P stopped {miss:.4} m from the \
         trajectory's end; node: {}",
        end - start,
        node_step_timing(&log)
    );
}

#[test]
#[ignore = "needs network namespaces: run launch_scripts/test"]
fn a_crossing_pedestrian_is_given_room_over_dds() {
    let r = run("crossing");
    assert_commands_finite_and_final_zero(&r);
    let min_d = r.result["min_ped_distance"].as_f64().unwrap_or(0.0);
    // With the hard r_c of the thesis the QP went infeasible here and the chair braked beside
    // the pedestrian's line (0.64 and 0.68 m in 2 runs of 11). With soft r_c it never brakes
    // for the pedestrian: 11 runs gave 0.746–1.19 m (0.746, 0.766, 0.769, 0.787, 0.803,
    // 0.854, 0.857, 0.874, 0.925, 0.981, 1.192) with σ = 0 throughout; the few mm below r_c
    // are the model error of the constraint on C (headings predicted from the previous
    // solution while the chair swerves) and the DDS delays, not a relaxed constraint. So: at
    // most 5 cm inside r_c, and never a step *towards* the pedestrian while well inside it.
    assert!(
        min_d >= R_C - 0.05,
        "centre distance {min_d} m\n{}",
        r.dump()
    );
    let raw = r.result["states"].as_array().cloned().unwrap_or_default();
    let ped_states: Vec<(f64, f64, f64, f64)> = raw
        .iter()
        .filter_map(|s| {
            Some((
                s[1].as_f64()?,
                s[2].as_f64()?,
                s[5].as_f64()?,
                s[6].as_f64()?,
            ))
        })
        .collect();
    assert!(
        ped_states.len() > 300,
        "{} states with the pedestrian",
        ped_states.len()
    );
    let mut inside = 0;
    for w in ped_states.windows(2) {
        let (x, y, px, py) = w[0];
        let d = (px - x).hypot(py - y);
        if d < R_C {
            inside += 1;
        }
        // 3 cm of slack for riding the constraint's boundary (discrete steps, DDS latency).
        if d < R_C - 0.03 {
            let towards = ((w[1].0 - x) * (px - x) + (w[1].1 - y) * (py - y)) / d;
            assert!(
                towards <= 0.002,
                "moved {towards} m towards the pedestrian at {d} m (inside r_c)\n{}",
                r.dump()
            );
        }
    }
    let diags = r.diags();
    // Soft r_c: the largest virtual-box slack the node reported, and the statuses around the
    // closest approach (printed, for the figures in the report).
    let sigma_max = diags
        .iter()
        .filter_map(|d| {
            d.1.get(keys::SLACK_VIRTUAL_BOX)?
                .as_str()
                .map(str::to_string)
        })
        .flat_map(|s| {
            s.split(',')
                .filter_map(|p| p.split_once(':')?.1.parse::<f64>().ok())
                .collect::<Vec<_>>()
        })
        .fold(0.0, f64::max);
    let t_min = ped_states
        .iter()
        .zip(raw.iter())
        .map(|(p, s)| ((p.2 - p.0).hypot(p.3 - p.1), s[0].as_f64().unwrap_or(0.0)))
        .fold((f64::INFINITY, 0.0), |a, b| if b.0 < a.0 { b } else { a })
        .1;
    for d in diags.iter().filter(|d| (d.0 - t_min).abs() < 1.0) {
        println!(
            "  t {:.2} (closest at {t_min:.2}): {} σ [{}] u_sl [{}] v {} ω {}",
            d.0,
            d.1[keys::STATUS].as_str().unwrap_or(""),
            d.1.get(keys::SLACK_VIRTUAL_BOX)
                .and_then(Value::as_str)
                .unwrap_or(""),
            d.1.get(keys::SLACK_PERSONAL_SPACE)
                .and_then(Value::as_str)
                .unwrap_or(""),
            d.1.get(keys::CMD_V).and_then(Value::as_str).unwrap_or(""),
            d.1.get(keys::CMD_OMEGA)
                .and_then(Value::as_str)
                .unwrap_or(""),
        );
    }
    println!("crossing: largest virtual-box slack σ {sigma_max:.3} m");
    let constrained: Vec<_> = diags
        .iter()
        .filter(|d| d.1.contains_key(keys::ACTIVE_PEDESTRIAN_ROWS))
        .filter(|d| parse_f64(&d.1, keys::ACTIVE_PEDESTRIAN_ROWS) > 0.0)
        .collect();
    assert!(
        constrained.len() > 3,
        "the pedestrian was never constrained\n{}",
        r.dump()
    );
    for d in &constrained {
        assert_eq!(d.1[keys::CONSTRAINED_PEDESTRIAN_IDS], "7");
        let slack = d.1[keys::SLACK_PERSONAL_SPACE].as_str().unwrap_or("");
        if slack.is_empty() {
            continue; // a braking step (no solution, no slack)
        }
        let (id, value) = slack
            .split_once(':')
            .expect("slack_personal_space id:value");
        assert_eq!(id, "7");
        let value: f64 = value.parse().expect("slack value");
        assert!((-1e-6..=1.0 + 1e-6).contains(&value), "u_sl_p = {value}");
    }
    let ns: Vec<&str> = r.result["marker_namespaces"]
        .as_array()
        .map(|a| a.iter().filter_map(Value::as_str).collect())
        .unwrap_or_default();
    for want in [
        "reference",
        "predicted_p",
        "constraint_lines",
        "personal_space",
    ] {
        assert!(ns.contains(&want), "no `{want}` markers: {ns:?}");
    }
    // It moves on (how far varies: some runs pass in front of the pedestrian, some make a
    // wide detour to its side; 1.26 m was the least of 17 runs by the end).
    let passed = r.states().iter().map(|s| s.1).fold(0.0, f64::max);
    assert!(passed > 1.0, "the wheelchair hardly moved (x ≤ {passed})");
    let worst_err = r.states().iter().filter_map(|s| s.4).fold(0.0, f64::max);
    println!(
        "crossing: min centre distance {min_d:.3} m (r_c {R_C}; {inside} samples of 20 ms \
         inside), largest tracking error {worst_err:.2} m, {} constrained steps, markers \
         {ns:?}; node: {}",
        constrained.len(),
        node_step_timing(&strip_ansi(&r.node_log))
    );
}

/// The same node against an independent DDS implementation: `tests/dds/
/// controller_cyclone_check.py` (Cyclone DDS's Python binding) plays clock, tf, odometry
/// (a unicycle on the received `/cmd_vel`) and `/plan`, and checks type names, tracking,
/// diagnostics, the goal and the zero command on SIGINT.
#[test]
#[ignore = "needs the Python venv and network namespaces: run launch_scripts/test"]
fn node_drives_a_cyclone_peer_along_its_plan() {
    let root = workspace_root();
    let python = std::env::var("FOLLA_PYTHON")
        .map(PathBuf::from)
        .unwrap_or_else(|_| venv_python());
    assert!(
        python.exists(),
        "{} missing: run launch_scripts/setup",
        python.display()
    );
    let argv = [
        python,
        root.join("nodes/controller/tests/dds/controller_cyclone_check.py"),
        PathBuf::from(env!("CARGO_BIN_EXE_folla_controller")),
        root.join("params/mpc_controller.yaml"),
    ]
    .map(|a| a.display().to_string());
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let out = NetnsRun::new(Duration::from_secs(300))
        .peer(Peer::new("cyclone", &argv))
        .run()
        .expect("launch_scripts/netns runs");
    let cyclone = out.peer("cyclone");
    let stdout = &cyclone.stdout;
    println!("{stdout}\n{}{}", cyclone.stderr, out.shell_stderr);
    assert!(
        !out.timed_out && cyclone.code == Some(0),
        "the Cyclone check failed:\n{stdout}"
    );
    assert!(
        stdout.contains(" 0 failed") && stdout.contains("9 passed"),
        "no closing '9 passed, 0 failed' line:\n{stdout}"
    );
}

#[test]
#[ignore = "needs network namespaces: run launch_scripts/test"]
fn help_names_the_node_and_the_ros_arguments_without_dds() {
    folla_system_tests::assert_help_without_dds(
        &[env!("CARGO_BIN_EXE_folla_controller")],
        &folla_system_tests::node_help_needles("mpc_controller", &["MPC", "--version"]),
    );
}

#[test]
#[ignore = "needs network namespaces: run launch_scripts/test"]
fn peer_help_names_its_arguments_without_dds() {
    let peer = peer_exe().display().to_string();
    folla_system_tests::assert_help_without_dds(
        &[&peer],
        &folla_system_tests::node_help_needles(
            "controller_dds_peer",
            &[
                "<SCENARIO> <NODE_EXE> <OUT_DIR> <PARAMS_FILE>",
                "planner_dies",
            ],
        ),
    );
}
