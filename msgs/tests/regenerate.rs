//! The committed fixtures are exactly what `msgs/tools/make_fixtures.py` writes today.
//!
//! Needs Python with rosbags (`.venv/bin/python` at the workspace root, or `FOLLA_PYTHON`),
//! so a bare `cargo test` skips it and `launch_scripts/test` runs it. The committed fixtures
//! alone are the byte-exactness check (`tests/fixtures.rs`).

mod common;

use std::path::PathBuf;
use std::process::Command;

#[test]
#[ignore = "needs the Python venv: run launch_scripts/test"]
fn fixtures_are_what_the_script_writes() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let python = std::env::var_os("FOLLA_PYTHON")
        .map(PathBuf::from)
        .unwrap_or_else(|| root.join("..").join(".venv").join("bin").join("python"));
    assert!(
        python.exists(),
        "no Python at {} (set FOLLA_PYTHON)",
        python.display()
    );
    let out = std::env::temp_dir().join(format!("folla_msgs_fixtures_{}", std::process::id()));
    let status = Command::new(&python)
        .arg(root.join("tools").join("make_fixtures.py"))
        .arg(&out)
        .status()
        .expect("run make_fixtures.py");
    assert!(status.success(), "make_fixtures.py failed: {status}");
    let mut names: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    let mut committed = common::all_fixtures();
    committed.push("schema.json".into());
    committed.sort();
    assert_eq!(names, committed, "file sets differ");
    for name in &names {
        let fresh = std::fs::read(out.join(name)).unwrap();
        let ours = std::fs::read(common::fixtures_dir().join(name)).unwrap();
        assert!(
            fresh == ours,
            "{name} differs from a fresh run of the script"
        );
    }
    std::fs::remove_dir_all(&out).unwrap();
}
