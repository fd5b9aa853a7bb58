//! The collision monitor in closed loop, headless (the same cores as over DDS, in lockstep):
//!
//! - a person stepping out from behind a pillar about 1.2 m in front of a chair at 0.6 m/s and
//!   walking across its line: the chair stops without contact, and drives on after. The chair is driven by a faulty controller commanding a
//!   constant 0.6 m/s (blind to everyone: the worst case of the MPC's 0.2 s blindness while
//!   perception confirms a new person), so that the step-out happens at 0.6 m/s to the
//!   centimetre, and the same scenario runs with the MPC too;
//! - perception dies mid-run (no more `/obstacles`; the controller drives on the last ones
//!   while the people move on): the chair hits nothing;
//! - a wall approached head-on by a faulty controller that keeps commanding 0.6 m/s: the chair
//!   stops with its footprint clear of the wall.
//!
//! Each runs without the monitor too, to show what the monitor prevents (the test fails if the
//! scenario stops being dangerous).

use folla_run::headless::{self, Faults, Variant};
use folla_run::log::RunLog;
use folla_run::node_params::RunParams;
use folla_sim::scenario::Scenario;
use folla_types::Twist2;
use std::path::PathBuf;

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn scenario(name: &str) -> Scenario {
    Scenario::load(&repo().join("scenarios").join(name)).expect("scenario")
}

fn run(scenario: &Scenario, monitor: bool, faults: Faults) -> RunLog {
    let params = RunParams::load(&repo().join("params"), scenario, &scenario.name)
        .expect("params")
        .with_collision_monitor(monitor);
    let (log, _) =
        headless::run_with_faults(scenario, &params, Variant::Full, faults).expect("run");
    log
}

/// The faulty controller of the tests: 0.6 m/s straight on, whatever it sees.
fn blind_controller() -> Faults {
    Faults {
        constant_command: Some(Twist2::new(0.6, 0.0)),
        ..Faults::default()
    }
}

/// The smallest gap between the chair's circle and any pedestrian's body over the run, m.
fn min_gap_to_people(log: &RunLog) -> f64 {
    let r = log.limits.robot_radius;
    log.samples
        .iter()
        .flat_map(|s| {
            s.pedestrians
                .iter()
                .map(move |p| (p.1 - s.pose[0]).hypot(p.2 - s.pose[1]) - r - p.5)
        })
        .fold(f64::INFINITY, f64::min)
}

/// How far ahead of C (along x) the person is when their body first enters the chair's
/// corridor (|y − y_chair| < chair radius + body radius), and the chair's speed then.
fn step_out(log: &RunLog) -> Option<(f64, f64)> {
    let r = log.limits.robot_radius;
    log.samples.iter().find_map(|s| {
        let p = s.pedestrians.first()?;
        ((p.2 - s.pose[1]).abs() < r + p.5).then_some((p.1 - s.pose[0], s.cmd[0]))
    })
}

#[test]
fn a_person_stepping_out_from_behind_a_pillar_stops_the_chair_without_contact() {
    let sc = scenario("pillar_step_out.yaml");
    let off = run(&sc, false, blind_controller());
    let (ahead, speed) = step_out(&off).expect("the person steps out");
    println!("step-out: {ahead:.2} m ahead of C at {speed:.2} m/s");
    assert!((ahead - 1.2).abs() < 0.15, "step-out {ahead:.2} m ahead");
    assert!((speed - 0.6).abs() < 1e-9, "chair at {speed} m/s");
    let r_off = off.report.as_ref().unwrap();
    assert!(
        r_off.collisions > 0,
        "without the monitor the chair must hit: {r_off:?}"
    );

    let on = run(&sc, true, blind_controller());
    let r = on.report.as_ref().unwrap();
    let gap = min_gap_to_people(&on);
    let counts = on.collision_monitor.expect("monitor counts");
    println!("with the monitor: gap {gap:.3} m, {counts:?}");
    assert_eq!(r.collisions, 0, "{r:?}");
    assert_eq!(r.wall_collisions, 0, "{r:?}");
    assert!(gap > 0.0, "gap {gap}");
    assert!(counts.activations >= 1 && counts.limited > 0, "{counts:?}");
    // It stopped while the person crossed, and drove on after.
    let slowest = on
        .samples
        .iter()
        .map(|s| s.cmd[0])
        .fold(f64::INFINITY, f64::min);
    let last = on.samples.last().unwrap();
    assert!(slowest.abs() < 1e-9, "never stopped: {slowest}");
    assert!(last.pose[0] > 5.0, "did not drive on: {:?}", last.pose);

    // The full system (the MPC driving) on the same scenario: no contact either.
    let full = run(&sc, true, Faults::default());
    let rf = full.report.as_ref().unwrap();
    println!(
        "MPC + monitor: gap {:.3} m, {:?}",
        min_gap_to_people(&full),
        full.collision_monitor
    );
    assert_eq!(rf.collisions, 0, "{rf:?}");
    assert_eq!(rf.wall_collisions, 0, "{rf:?}");
}

#[test]
fn a_faulty_controller_driving_at_a_wall_is_stopped_clear_of_it() {
    let sc = scenario("wall_head_on.yaml");
    let off = run(&sc, false, blind_controller());
    let r_off = off.report.as_ref().unwrap();
    assert!(r_off.wall_collisions > 0, "{r_off:?}");

    let on = run(&sc, true, blind_controller());
    let r = on.report.as_ref().unwrap();
    let last = on.samples.last().unwrap();
    // The wall is the hallway's end at x = 6.
    let gap = 6.0 - last.pose[0] - on.limits.robot_radius;
    println!(
        "wall: stopped with {gap:.3} m to the wall, min clearance {:.3} m, {:?}",
        r.min_wall_clearance_m, on.collision_monitor
    );
    assert_eq!(r.wall_collisions, 0, "{r:?}");
    assert!(r.min_wall_clearance_m > 0.0, "{r:?}");
    assert!(gap > 0.0 && gap < 0.1, "gap {gap}");
    assert!(last.cmd[0].abs() < 0.02, "still moving: {:?}", last.cmd);
    // Braked within a_brake until the stop (the sim's commanded speeds).
    let a_brake = 0.6;
    for w in on.samples.windows(2) {
        let dv = w[0].cmd[0] - w[1].cmd[0];
        let dt = w[1].t - w[0].t;
        assert!(
            dv <= a_brake * dt.max(1.0 / 15.0) + 1e-6,
            "braked {dv} m/s in {dt} s"
        );
    }
}

#[test]
fn with_perception_dead_mid_run_the_chair_hits_nothing() {
    // Perception dies at one of seven instants of thesis Sims 1 and 3: the controller drives
    // on its last obstacles. Whether the chair then hits someone depends on where the crowd
    // was at that instant, so the test takes all fourteen runs: without the monitor the chair
    // drives into someone in several (the negative control), with it in none.
    let mut hit_without = 0;
    for name in ["thesis_sim1.yaml", "thesis_sim3.yaml"] {
        let sc = scenario(name);
        for dies in [2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0] {
            let faults = Faults {
                perception_dies_at: Some(dies),
                ..Faults::default()
            };
            let off = run(&sc, false, faults);
            let r_off = off.report.as_ref().unwrap();
            hit_without += usize::from(r_off.collisions_by_wheelchair > 0);
            let on = run(&sc, true, faults);
            let r = on.report.as_ref().unwrap();
            println!(
                "{name}, perception dead at {dies} s: without the monitor {} contacts of the \
                 chair's, with it gap {:.3} m, {:?}",
                r_off.collisions_by_wheelchair,
                min_gap_to_people(&on),
                on.collision_monitor
            );
            assert_eq!(r.collisions_by_wheelchair, 0, "{name} at {dies} s: {r:?}");
            assert_eq!(r.wall_collisions, 0, "{name} at {dies} s: {r:?}");
        }
    }
    assert!(
        hit_without >= 5,
        "without the monitor the chair hit someone in only {hit_without} of 14 runs"
    );
}
