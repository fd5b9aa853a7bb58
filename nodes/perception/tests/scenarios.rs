//! Ground truth on the thesis scenarios, through the simulator library `folla_sim`: its
//! pedestrians, its two TiM561 lidars (0.02 m noise, the scenario's seed), its `/map`. The
//! wheelchair drives straight ahead at 0.2 m/s (no controller: perception only).
//!
//! Once a pedestrian has been seen for 1 s (≥ 3 lidar points in a cycle, counted from its
//! first such cycle): position error ≤ 0.10 m and velocity error ≤ 0.10 m/s at the 95th
//! percentile, per scenario; no ghost tracks on walls or the pillar.
//!
//! Evaluation rule: the scenarios' `constant_velocity` pedestrians walk through each other
//! (thesis Sim 3: pedestrians 4 and 5 cross at 0.1 m centre distance). While another
//! pedestrian's centre is within 0.7 m (bodies less than 0.1 m apart or interpenetrating) no
//! lidar can tell the two apart; such samples are counted (`overlapping`) but not scored.

use folla_perception::{scan_to_sweep, Perception, PerceptionParams, RawScan, Sweep};
use folla_sim::{Scenario, SimEvent, SimParams, Simulation};
use folla_types::{Obstacle, Twist2};
use std::path::PathBuf;

const RATE: f64 = 15.0;
const DURATION: f64 = 15.0;
const MIN_POINTS: usize = 3;

#[derive(Debug)]
struct Figures {
    pos_p95: f64,
    vel_p95: f64,
    samples: usize,
    misses: usize,
    ghosts: usize,
    cycles: usize,
    /// Points the straight-segment filter removed although the map had removed the walls.
    segment_points: usize,
    overlapping: usize,
}

/// p-th percentile (0..=100) by nearest rank (`folla_types::stats`).
fn percentile(values: &[f64], p: f64) -> f64 {
    folla_types::stats::percentile(values, p / 100.0).unwrap_or(f64::NAN)
}

fn scenario(name: &str) -> Scenario {
    let path: PathBuf = [env!("CARGO_MANIFEST_DIR"), "..", "..", "scenarios", name]
        .iter()
        .collect();
    Scenario::load(&path).unwrap_or_else(|e| panic!("{name}: {e}"))
}

fn run(name: &str) -> Figures {
    let scenario = scenario(name);
    let mut sim = Simulation::new(&scenario, SimParams::default()).unwrap();
    let mut perception = Perception::new(PerceptionParams::default()).unwrap();
    perception.set_map(sim.map());
    let mounts: Vec<(String, folla_types::Pose2)> = sim
        .lidars()
        .iter()
        .map(|l| (l.frame_id.clone(), l.mount))
        .collect();
    let n_peds = sim.crowd().pedestrians().len();
    let mut first_seen: Vec<Option<f64>> = vec![None; n_peds];
    let (mut pos_err, mut vel_err) = (Vec::new(), Vec::new());
    let (mut misses, mut ghosts, mut cycles, mut segment_points) = (0, 0, 0, 0);
    let mut overlapping = 0;
    for k in 0..=(DURATION * RATE) as usize {
        let t = k as f64 / RATE;
        sim.set_command(t, Twist2::new(0.2, 0.0));
        let outputs = sim.advance_to(t);
        let base = sim.wheelchair().pose();
        let mut sweeps: Vec<Sweep> = Vec::new();
        let mut stamp = None::<f64>;
        for out in &outputs {
            let SimEvent::Scan(scan) = out else { continue };
            let Some((_, mount)) = mounts.iter().find(|(f, _)| *f == scan.frame_id) else {
                panic!("unknown frame {}", scan.frame_id);
            };
            let raw = RawScan {
                angle_min: f64::from(scan.angle_min),
                angle_max: f64::from(scan.angle_max),
                angle_increment: f64::from(scan.angle_increment),
                range_min: f64::from(scan.range_min),
                range_max: f64::from(scan.range_max),
                ranges: &scan.ranges,
            };
            sweeps.push(scan_to_sweep(&raw, &base.compose(mount)).unwrap());
            stamp = Some(stamp.map_or(scan.stamp, |s: f64| s.max(scan.stamp)));
        }
        if sim.ended().is_some() {
            break;
        }
        let Some(stamp) = stamp else { continue };
        let obs: Vec<Obstacle> = perception.update(stamp, &sweeps).unwrap();
        cycles += 1;
        segment_points += perception.stats().wall_points;
        let truth = sim.crowd().obstacles();
        for o in &obs {
            if truth.iter().all(|p| (o.position - p.position).norm() > 0.6) {
                ghosts += 1;
            }
        }
        for (i, p) in truth.iter().enumerate() {
            let seen = sweeps
                .iter()
                .flat_map(|s| s.points.iter())
                .filter(|q| (*q - p.position).norm() <= p.radius + 0.06)
                .count();
            if seen < MIN_POINTS {
                continue;
            }
            let since = *first_seen[i].get_or_insert(stamp);
            if stamp - since < 1.0 {
                continue;
            }
            let close = truth
                .iter()
                .enumerate()
                .any(|(j, q)| j != i && (q.position - p.position).norm() < 0.7);
            if close {
                overlapping += 1;
                continue;
            }
            match obs
                .iter()
                .filter(|o| (o.position - p.position).norm() < 0.5)
                .min_by(|a, b| {
                    (a.position - p.position)
                        .norm()
                        .total_cmp(&(b.position - p.position).norm())
                }) {
                Some(o) => {
                    pos_err.push((o.position - p.position).norm());
                    vel_err.push((o.velocity - p.velocity).norm());
                }
                None => misses += 1,
            }
        }
    }
    Figures {
        pos_p95: percentile(&pos_err, 95.0),
        vel_p95: percentile(&vel_err, 95.0),
        samples: pos_err.len(),
        misses,
        ghosts,
        cycles,
        segment_points,
        overlapping,
    }
}

fn check(name: &str) {
    let f = run(name);
    eprintln!(
        "{name}: position p95 {:.3} m, velocity p95 {:.3} m/s over {} samples \
         ({} misses, {} not scored: overlapping pedestrians), {} ghost obstacle-cycles in {} \
         cycles, {} points taken by the segment filter",
        f.pos_p95,
        f.vel_p95,
        f.samples,
        f.misses,
        f.overlapping,
        f.ghosts,
        f.cycles,
        f.segment_points
    );
    assert!(f.cycles > 100, "{name}: {f:?}");
    assert!(f.samples > 100, "{name}: {f:?}");
    assert!(f.pos_p95 <= 0.10, "{name}: {f:?}");
    assert!(f.vel_p95 <= 0.10, "{name}: {f:?}");
    assert!(
        (f.misses as f64) <= 0.02 * (f.samples + f.misses) as f64,
        "{name}: {f:?}"
    );
    assert_eq!(f.ghosts, 0, "{name}: {f:?}");
}

#[test]
fn thesis_sim1_same_direction() {
    check("thesis_sim1.yaml");
}

#[test]
fn thesis_sim2_opposite_directions() {
    check("thesis_sim2.yaml");
}

#[test]
fn thesis_sim3_crowd() {
    check("thesis_sim3.yaml");
}
