//! Independent cross-check: QP instances dumped from closed-loop runs are solved again by
//! OSQP (Python package in the workspace venv, `tests/osqp_crosscheck.py`) and must agree with
//! Clarabel to 1e-4.

mod common;

use common::*;
use folla_controller::{Controller, ControllerParams, MpcOutcome, StepStatus};
use folla_types::{Obstacle, Pose2, Vec2, World};
use std::path::PathBuf;

fn python() -> PathBuf {
    if let Ok(p) = std::env::var("FOLLA_PYTHON") {
        return PathBuf::from(p);
    }
    // Canonical: a venv finds its pyvenv.cfg from the path it is started by.
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../.venv/bin/python");
    let dir = p.parent().and_then(|d| std::fs::canonicalize(d).ok());
    dir.map_or(p, |d| d.join("python"))
}

#[test]
#[ignore = "needs the Python venv: run launch_scripts/test"]
fn clarabel_agrees_with_osqp_on_closed_loop_instances() {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("osqp_crosscheck");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let params = ControllerParams::default();
    let mut written = 0;
    let mut relaxed = 0;
    let mut with_peds = 0;
    let scenarios: Vec<(Vec<Obstacle>, bool)> = vec![
        (
            vec![Obstacle::new(
                1,
                Vec2::new(4.0, -3.4),
                Vec2::new(0.0, 0.4),
                0.3,
            )],
            false,
        ),
        (
            vec![
                Obstacle::new(2, Vec2::new(9.0, 0.2), Vec2::new(-0.3, 0.0), 0.3),
                Obstacle::new(3, Vec2::new(3.0, 0.8), Vec2::new(0.1, 0.0), 0.3),
            ],
            true,
        ),
    ];
    for (k, (peds, walls)) in scenarios.iter().enumerate() {
        let mut c = Controller::new(params.clone()).unwrap();
        c.set_record_qp(true);
        if *walls {
            let world = World::new([0.0, -1.5, 12.0, 1.5], vec![]).unwrap();
            c.set_world(&world, 0.05).unwrap();
        }
        c.set_trajectory(straight(Vec2::new(0.75, 0.0), 9.0, 0.5));
        let log = run(&mut c, Pose2::new(0.5, 0.0, 0.0), peds, 30.0, 0.01);
        for (i, l) in log.iter().enumerate() {
            let StepStatus::Mpc(outcome @ (MpcOutcome::Solved | MpcOutcome::Relaxed)) =
                l.out.status
            else {
                continue;
            };
            // Every 3rd instance, plus every one with a pedestrian constraint.
            let peds_active = l.out.diagnostics.active_pedestrian_rows > 0;
            if i % 3 != 0 && !peds_active {
                continue;
            }
            let rec = l.out.diagnostics.qp.as_ref().unwrap();
            let path = dir.join(format!("s{k}_{i:04}.json"));
            std::fs::write(&path, serde_json::to_string(&qp_json(rec)).unwrap()).unwrap();
            written += 1;
            relaxed += usize::from(outcome == MpcOutcome::Relaxed);
            with_peds += usize::from(peds_active);
        }
    }
    println!("dumped {written} instances ({with_peds} with pedestrian rows, {relaxed} relaxed)");
    assert!(written >= 50, "only {written} instances");
    assert!(
        with_peds >= 10,
        "only {with_peds} instances with pedestrian constraints"
    );
    let script = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/osqp_crosscheck.py");
    let py = python();
    assert!(
        py.exists(),
        "python venv not found at {py:?} (set FOLLA_PYTHON)"
    );
    let out = std::process::Command::new(&py)
        .arg(&script)
        .arg(&dir)
        .arg("1e-4")
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    println!("{stdout}{}", String::from_utf8_lossy(&out.stderr));
    assert!(
        out.status.success(),
        "OSQP disagrees with Clarabel:\n{stdout}"
    );
    assert!(stdout.contains(&format!("{written} instances;")));
}
