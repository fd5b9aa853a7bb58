//! Parameters through a real node start (`params_probe`, args → params → DDS node), inside a
//! private network namespace: the merge of `--params-file` and `-p`, and one test per
//! refusal (unknown parameter, wrong type, out of range), each exiting with code 2 and a
//! message naming file, node, parameter and reason.

use std::{path::PathBuf, time::Duration};

use folla_system_tests::{lines_with, NetnsRun, Peer, PeerOutput, TestGroup, TestParams};

const PROBE: &str = env!("CARGO_BIN_EXE_params_probe");

fn params_file(name: &str, text: &str) -> PathBuf {
    let p = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("{name}.yaml"));
    std::fs::write(&p, text).unwrap();
    p
}

fn probe(args: &[&str]) -> PeerOutput {
    let mut argv = vec![PROBE];
    argv.extend_from_slice(args);
    let out = NetnsRun::new(Duration::from_secs(30))
        .peer(Peer::new("probe", &argv))
        .run()
        .unwrap();
    assert!(!out.timed_out, "{}", out.dump());
    out.peer("probe").clone()
}

fn printed(p: &PeerOutput) -> serde_json::Value {
    let line = lines_with(&p.stdout, "PARAMS ")
        .next()
        .unwrap_or_else(|| panic!("no PARAMS line: {p:?}"));
    serde_json::from_str(line).unwrap()
}

#[test]
#[ignore = "needs network namespaces: run launch_scripts/test"]
fn params_file_then_p_override_are_merged() {
    let f = params_file(
        "merge",
        "probe:\n  ros__parameters:\n    a: 5\n    b: 3.5\n    group:\n      c: 0.25\n\
         /**:\n  ros__parameters:\n    a: 9\n    enabled: true\n    use_sim_time: true\n",
    );
    let p = probe(&[
        "--ros-args",
        "--params-file",
        f.to_str().unwrap(),
        "-p",
        "a:=3",
    ]);
    assert_eq!(p.code, Some(0), "{p:?}");
    let v = printed(&p);
    let got: TestParams = serde_json::from_value(v["params"].clone()).unwrap();
    let want = TestParams {
        a: 3,
        b: 3.5,
        enabled: true,
        weights: vec![1.0, 1.0],
        group: TestGroup {
            c: 0.25,
            frame: "map".into(),
        },
    };
    assert_eq!(got, want);
    assert_eq!(v["use_sim_time"], true);
    assert_eq!(v["node"], "/probe");
}

#[test]
#[ignore = "needs network namespaces: run launch_scripts/test"]
fn namespace_and_node_remaps_select_the_file_section() {
    let f = params_file(
        "ns",
        "/robot/probe2:\n  ros__parameters:\n    a: 6\nprobe:\n  ros__parameters:\n    a: 2\n",
    );
    let p = probe(&[
        "--ros-args",
        "-r",
        "__ns:=/robot",
        "-r",
        "__node:=probe2",
        "--params-file",
        f.to_str().unwrap(),
    ]);
    assert_eq!(p.code, Some(0), "{p:?}");
    let v = printed(&p);
    assert_eq!(v["node"], "/robot/probe2");
    assert_eq!(v["params"]["a"], 6);
}

fn assert_refused(p: &PeerOutput, needles: &[&str]) {
    assert_eq!(p.code, Some(2), "{p:?}");
    assert!(!p.stdout.contains("PARAMS"), "node ran: {p:?}");
    for n in needles {
        assert!(p.stderr.contains(n), "stderr lacks {n:?}: {}", p.stderr);
    }
}

#[test]
#[ignore = "needs network namespaces: run launch_scripts/test"]
fn unknown_parameter_stops_the_node() {
    let f = params_file(
        "unknown",
        "probe:\n  ros__parameters:\n    a: 2\n    zzz: 1\n",
    );
    let path = f.to_str().unwrap();
    let p = probe(&["--ros-args", "--params-file", path]);
    assert_refused(&p, &[path, "node `/probe`", "unknown parameter `zzz`"]);
}

#[test]
#[ignore = "needs network namespaces: run launch_scripts/test"]
fn wrong_type_stops_the_node() {
    let f = params_file("wrong_type", "probe:\n  ros__parameters:\n    a: three\n");
    let path = f.to_str().unwrap();
    let p = probe(&["--ros-args", "--params-file", path]);
    assert_refused(
        &p,
        &[
            path,
            "node `/probe`",
            "parameter `a`",
            "wrong type: expected integer, got string",
        ],
    );
}

#[test]
#[ignore = "needs network namespaces: run launch_scripts/test"]
fn out_of_range_value_stops_the_node() {
    let f = params_file(
        "range",
        "/**:\n  ros__parameters:\n    group:\n      c: 1.5\n",
    );
    let path = f.to_str().unwrap();
    let p = probe(&["--ros-args", "--params-file", path]);
    assert_refused(
        &p,
        &[
            path,
            "node `/probe`",
            "parameter `group.c`",
            "must be within [0, 1] (got 1.5)",
        ],
    );
    // The same from the command line names the argument instead of a file.
    let p = probe(&["--ros-args", "-p", "b:=-1.0"]);
    assert_refused(
        &p,
        &[
            "command line `-p b:=-1.0`",
            "node `/probe`",
            "parameter `b`",
        ],
    );
}

#[test]
#[ignore = "needs network namespaces: run launch_scripts/test"]
fn missing_params_file_and_bad_arguments_stop_the_node() {
    let p = probe(&["--ros-args", "--params-file", "/nonexistent/p.yaml"]);
    assert_refused(&p, &["/nonexistent/p.yaml"]);
    let p = probe(&["--ros-args", "--enclave", "/x"]);
    assert_refused(&p, &["unsupported ROS argument `--enclave`"]);
}
