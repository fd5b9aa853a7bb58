//! `evaluate` with and without the collision monitor on a random set: the monitor must not
//! cost a success (it changes a command only when a scan point would enter the chair's
//! footprint within 1 s), and its activations are counted per run.

use folla_run::evaluate::{self, Summary};
use folla_run::headless::Variant;
use std::path::PathBuf;

/// The set: `evaluate random:200:1`, the README's.
const SPEC: &str = "random:200:1";

fn summary(monitor: bool) -> Summary {
    let repo = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..");
    let sources = evaluate::collect(&[SPEC.to_string()]).expect("scenarios");
    let jobs = std::thread::available_parallelism().map_or(1, |n| n.get());
    evaluate::evaluate(
        &sources,
        &[Variant::Full],
        &repo.join("params"),
        jobs,
        monitor,
    )
    .expect("evaluate")
}

#[test]
fn the_monitor_costs_no_success_and_its_activations_are_counted() {
    let on = summary(true);
    let off = summary(false);
    let successes = |s: &Summary| s.runs.iter().filter(|r| r.report.reached_goal).count();
    let (n_on, n_off) = (successes(&on), successes(&off));
    print!("{}", evaluate::table(&on));
    print!("{}", evaluate::table(&off));
    println!("{SPEC}: {n_on} successes with the monitor, {n_off} without");
    // The runs whose outcome the monitor changed, and its counts in each run it acted in.
    for (a, b) in on.runs.iter().zip(&off.runs) {
        assert_eq!(a.origin, b.origin);
        let c = a.collision_monitor.expect("counts");
        if a.report.reached_goal != b.report.reached_goal || c.activations > 0 {
            println!(
                "{}: reached {} with the monitor, {} without; {c:?}",
                a.origin, a.report.reached_goal, b.report.reached_goal
            );
        }
    }
    assert!(
        n_on >= n_off,
        "{n_on} successes with the monitor, {n_off} without"
    );
    // Every run with the monitor has its counts; none without.
    assert!(on.runs.iter().all(|r| r.collision_monitor.is_some()));
    assert!(off.runs.iter().all(|r| r.collision_monitor.is_none()));
    let m = on.variants[0].collision_monitor.expect("monitor summary");
    assert!(off.variants[0].collision_monitor.is_none());
    let active = on
        .runs
        .iter()
        .filter(|r| r.collision_monitor.is_some_and(|c| c.activations > 0))
        .count();
    assert_eq!(m.runs_active, active);
    // No more collisions caused by the chair with the monitor than without.
    let by_chair = |s: &Summary| {
        s.runs
            .iter()
            .filter(|r| r.report.collisions_by_wheelchair > 0)
            .count()
    };
    assert!(
        by_chair(&on) <= by_chair(&off),
        "{} > {}",
        by_chair(&on),
        by_chair(&off)
    );
    let walls = |s: &Summary| {
        s.runs
            .iter()
            .filter(|r| r.report.wall_collisions > 0)
            .count()
    };
    assert!(
        walls(&on) <= walls(&off),
        "{} > {}",
        walls(&on),
        walls(&off)
    );
}
