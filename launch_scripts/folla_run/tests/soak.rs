//! The soak's CI version: ten simulated minutes of the node cores in lockstep with 20
//! social-force people and a new goal at each arrival (the README gives the two-hour command).
//! Alone in its test binary, so that the resident set it samples is its own.

use folla_run::soak::{self, Outcome, SoakOptions};
use std::path::PathBuf;

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

#[test]
fn ten_minutes_of_goals_keep_memory_flat_outputs_finite_and_end_every_goal() {
    let opts = SoakOptions {
        duration_s: 600.0,
        ..SoakOptions::default()
    };
    let report = soak::run(&opts, &repo().join("params"), &[]).unwrap();
    for line in report.lines() {
        println!("{line}");
    }
    let out = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("soak");
    report.write_json(&out).unwrap();
    folla_run::plots::write_soak(&report, &out).unwrap();
    assert!(report.failures.is_empty(), "{:#?}", report.failures);
    let s = &report.summary;
    assert!(s.goals >= 8, "{} goals in ten minutes", s.goals);
    let last = report.legs.len() - 1;
    for (i, leg) in report.legs.iter().enumerate() {
        match &leg.outcome {
            Outcome::Reached { time_to_goal_s } => assert!(*time_to_goal_s > 0.0, "{leg:?}"),
            Outcome::Aborted { reason } => assert!(!reason.trim().is_empty(), "{leg:?}"),
            Outcome::Unfinished => assert_eq!(i, last, "only the last goal may be unfinished"),
        }
    }
    // Navigation still works: at least half of the finished goals are reached. This is a
    // soak of resources, not a measure of navigation (evaluate is): 20 social-force people in
    // a 14 × 10 m room at times block every route, and a goal then times out (the two-hour
    // soak of the README reached 72 % of 104 goals). Eight goals are too few for a tighter
    // bound to be a property of the system rather than of one run.
    let finished = s.goals - s.unfinished;
    assert!(
        s.reached * 2 >= finished,
        "{} of {finished} goals reached",
        s.reached
    );
    // Memory was sampled all along, after the warm-up too.
    assert!(
        report.samples.len() >= 60,
        "{} samples",
        report.samples.len()
    );
    assert!(s.rss_warm_kib.is_some() && s.rss_peak_kib.is_some());
    assert!(s.max_planner_nodes > 0 && s.max_tracks > 0);
}
