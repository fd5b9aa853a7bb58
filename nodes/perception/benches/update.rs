//! Perception's cycle time, thread CPU per call (`cpu_time::ThreadTime`: the figures do not
//! count the time other builds on the same cores take, though their cache pollution shows).
//!
//! 1. The reference scene: two TiM561 scans (2 × 811 beams) of a 10 × 10 m room with 20
//!    pedestrians, map loaded, 20 tracks live: the library ([`Perception::update`], and with
//!    the scans' conversion to sweeps) and the node core ([`PerceptionNode::handle`]: `/tf`,
//!    the rear and the front scan as messages in, `/obstacles` and `~/markers` out), so the
//!    core's overhead over the library shows. Per call, and as means of batches of 100 (the
//!    form of earlier figures).
//! 2. Scaling with people: 0, 5, 10, 20, 40 pedestrians in a 14 × 14 m room (2 × 811 beams).
//! 3. Scaling with points: 20 pedestrians, 2 × 203 … 2 × 3244 beams over the same field of
//!    view.
//!
//! Prints the table and writes `$CARGO_TARGET_DIR/folla-bench/perception_update.json`.

#[path = "../tests/common/mod.rs"]
mod common;

use common::{cast_beams, mounts, raw_beams, scan_msg, BEAMS, SCAN_RATE};
use cpu_time::ThreadTime;
use folla_msgs::Time;
use folla_perception::{
    scan_to_sweep, Perception, PerceptionInput, PerceptionNode, PerceptionParams, Sweep,
};
use folla_ros::convert::{occupancy::occupancy_grid, tf::tf_message};
use folla_system_tests::bench_crowd::reference_crowd;
use folla_system_tests::bench_report::BenchReport;
use folla_types::{GridMap, Pose2, Segment, Vec2, World};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::hint::black_box;

/// Calls per case (per-call figures); the reference cases take more.
const CALLS: usize = 2000;
const REFERENCE_CALLS: usize = 5000;

/// A room, its pedestrians (position, velocity) and the wheelchair's pose.
struct Scene {
    world: World,
    peds: Vec<(Vec2, Vec2)>,
    base: Pose2,
}

/// The reference scene: 20 pedestrians on a 5 × 4 grid around the wheelchair at (5, 5).
fn reference_scene() -> Scene {
    Scene {
        world: World::new([0.0, 0.0, 10.0, 10.0], vec![]).unwrap(),
        peds: reference_crowd(),
        base: Pose2::new(5.0, 5.0, 0.3),
    }
}

/// `n` (≤ 40) pedestrians spread over a 14 × 14 m room around the wheelchair at (7, 7): the
/// first `n` of a 7 × 6 grid taken in a fixed scattered order, so every count fills the room.
fn crowd_scene(n: usize) -> Scene {
    let mut spots = Vec::new();
    for i in 0..7 {
        for j in 0..6 {
            let p = Vec2::new(
                1.0 + 2.0 * i as f64,
                1.1 + 2.3 * j as f64 + 0.3 * (i % 2) as f64,
            );
            if (p - Vec2::new(7.0, 7.0)).norm() > 1.2 {
                let v = Vec2::new(0.3 * ((i + j) % 3) as f64 - 0.3, 0.2 * (j % 2) as f64 - 0.1);
                spots.push(((i * 17 + j * 11) % 42, (p, v)));
            }
        }
    }
    spots.sort_by_key(|s| s.0);
    Scene {
        world: World::new([0.0, 0.0, 14.0, 14.0], vec![]).unwrap(),
        peds: spots.into_iter().take(n).map(|s| s.1).collect(),
        base: Pose2::new(7.0, 7.0, 0.3),
    }
}

impl Scene {
    fn sensor_poses(&self) -> Vec<Pose2> {
        mounts().iter().map(|m| self.base.compose(m)).collect()
    }

    /// Both scans at time `t`, `beams` beams each.
    fn ranges(&self, t: f64, beams: usize, rng: &mut ChaCha8Rng) -> Vec<Vec<f32>> {
        let walls: Vec<Segment> = self.world.segments();
        let now: Vec<(Vec2, f64)> = self.peds.iter().map(|(p, v)| (p + v * t, 0.3)).collect();
        self.sensor_poses()
            .iter()
            .map(|s| cast_beams(s, &now, &walls, 0.02, beams, rng))
            .collect()
    }

    fn sweeps(&self, ranges: &[Vec<f32>]) -> Vec<Sweep> {
        ranges
            .iter()
            .zip(self.sensor_poses())
            .map(|(r, p)| scan_to_sweep(&raw_beams(r, r.len()), &p).unwrap())
            .collect()
    }

    /// A perception core with the map, after 30 cycles of the crowd walking (tracks confirmed
    /// and moving); returns it, the last cycle's ranges and stamp.
    fn warmed_up(&self, beams: usize) -> (Perception, Vec<Vec<f32>>, f64) {
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let mut perception = Perception::new(PerceptionParams::default()).unwrap();
        perception.set_map(&GridMap::from_world(&self.world, 0.05).unwrap());
        let mut ranges = Vec::new();
        let mut t = 0.0;
        for _ in 0..31 {
            ranges = self.ranges(t, beams, &mut rng);
            perception.update(t, &self.sweeps(&ranges)).unwrap();
            t += 1.0 / SCAN_RATE;
        }
        (perception, ranges, t)
    }
}

/// Thread CPU time of each of `calls` calls of `f`, µs.
fn per_call(calls: usize, f: impl FnMut()) -> Vec<f64> {
    per_call_switches(calls, f)
        .into_iter()
        .map(|s| s.0)
        .collect()
}

/// [`per_call`], each call with whether the thread was switched out during it (the kernel's
/// count of this thread's context switches, read outside the timing). A call switched out
/// resumes on caches the other processes have used: on a loaded machine these calls make
/// the tail, and the calls that ran through show the code's own.
fn per_call_switches(calls: usize, mut f: impl FnMut()) -> Vec<(f64, bool)> {
    (0..calls)
        .map(|_| {
            let before = context_switches();
            let start = ThreadTime::now();
            f();
            let us = start.elapsed().as_secs_f64() * 1e6;
            (us, context_switches() != before)
        })
        .collect()
}

/// Voluntary plus involuntary context switches of this thread so far (`None` where
/// `/proc/thread-self/status` is not readable: then no call counts as switched out).
fn context_switches() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/thread-self/status").ok()?;
    let count = |key: &str| -> Option<u64> {
        let line = status.lines().find(|l| l.starts_with(key))?;
        line.split_whitespace().nth(1)?.parse().ok()
    };
    Some(count("voluntary_ctxt_switches:")? + count("nonvoluntary_ctxt_switches:")?)
}

/// Adds `case` with every call, and `case` over the calls that ran without a context switch.
fn add_with_quiet(report: &mut BenchReport, case: &str, samples: &[(f64, bool)]) {
    let all: Vec<f64> = samples.iter().map(|s| s.0).collect();
    let quiet: Vec<f64> = samples.iter().filter(|s| !s.1).map(|s| s.0).collect();
    report.add(case, &all);
    report.add(&format!("{case} (calls not switched out)"), &quiet);
}

/// Mean thread CPU time per call over batches of 100 calls, µs (`calls / 100` samples).
fn batch_means(calls: usize, mut f: impl FnMut()) -> Vec<f64> {
    (0..calls / 100)
        .map(|_| {
            let start = ThreadTime::now();
            for _ in 0..100 {
                f();
            }
            start.elapsed().as_secs_f64() * 1e6 / 100.0
        })
        .collect()
}

/// Part 1: the library and the node core in the reference scene.
fn reference(report: &mut BenchReport) {
    let scene = reference_scene();
    let (mut perception, ranges, t) = scene.warmed_up(BEAMS);
    let sweeps = scene.sweeps(&ranges);
    let obs = perception.update(t, &sweeps).unwrap();
    eprintln!("reference scene: {:?}", perception.stats());
    eprintln!(
        "reference scene: {} points, {} tracks, {} obstacles",
        sweeps.iter().map(|s| s.points.len()).sum::<usize>(),
        perception.tracks().len(),
        obs.len()
    );
    let mut stamp = t;
    let mut update = || {
        stamp += 1e-6;
        black_box(perception.update(stamp, black_box(&sweeps)).unwrap());
    };
    let samples = per_call_switches(REFERENCE_CALLS, &mut update);
    add_with_quiet(report, "update, 20 people", &samples);
    report.add(
        "update, 20 people (batch means)",
        &batch_means(REFERENCE_CALLS, &mut update),
    );
    let mut cycle = || {
        stamp += 1e-6;
        let sweeps = scene.sweeps(&ranges);
        black_box(perception.update(stamp, black_box(&sweeps)).unwrap());
    };
    let samples = per_call_switches(REFERENCE_CALLS, &mut cycle);
    add_with_quiet(report, "2 scans to sweeps + update, 20 people", &samples);
    node_core(&scene, report);
}

/// The node core's two-scan cycle through [`PerceptionNode::handle`] in the reference scene:
/// warmed up like the library, then the last scans again every 1/15 s (the messages are
/// made outside the timing).
fn node_core(scene: &Scene, report: &mut BenchReport) {
    use PerceptionInput as I;
    let mut node = PerceptionNode::new(PerceptionParams::default()).unwrap();
    let map = GridMap::from_world(&scene.world, 0.05).unwrap();
    let [front, rear] = mounts();
    let statics = tf_message(
        Time::default(),
        [
            ("map", "odom", &Pose2::default()),
            ("base_link", "laser_front", &front),
            ("base_link", "laser_rear", &rear),
        ],
    );
    let t0 = Time::from_seconds(1.0);
    node.handle(Some(t0), I::Map(occupancy_grid(t0, "map", &map)));
    node.handle(Some(t0), I::TfStatic(statics));
    let cycle = |k: usize, ranges: &[Vec<f32>]| -> (Time, [I; 3]) {
        let t = Time::from_nanos(1_000_000_000 + (k as f64 * 1e9 / SCAN_RATE) as i64);
        let scan = |topic: &str, frame: &str, r: &Vec<f32>| I::Scan {
            topic: topic.into(),
            msg: scan_msg(t, frame, r.clone()),
        };
        let inputs = [
            I::Tf(tf_message(t, [("odom", "base_link", &scene.base)])),
            scan("/scan_rear", "laser_rear", &ranges[1]),
            scan("/scan_front", "laser_front", &ranges[0]),
        ];
        (t, inputs)
    };
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let mut ranges = Vec::new();
    for k in 0..31 {
        ranges = scene.ranges(k as f64 / SCAN_RATE, BEAMS, &mut rng);
        let (t, inputs) = cycle(k, &ranges);
        for i in inputs {
            node.handle(Some(t), i);
        }
    }
    eprintln!(
        "node core: {} tracks after the warm-up",
        node.perception().tracks().len()
    );
    let mut k = 31;
    let mut run = |n: usize, batch: usize| -> Vec<(f64, bool)> {
        (0..n / batch)
            .map(|_| {
                let cycles: Vec<_> = (0..batch)
                    .map(|_| {
                        k += 1;
                        cycle(k, &ranges)
                    })
                    .collect();
                let before = context_switches();
                let start = ThreadTime::now();
                for (t, inputs) in cycles {
                    for i in inputs {
                        black_box(node.handle(Some(t), black_box(i)));
                    }
                }
                let us = start.elapsed().as_secs_f64() * 1e6 / batch as f64;
                (us, context_switches() != before)
            })
            .collect()
    };
    let samples = run(REFERENCE_CALLS, 1);
    add_with_quiet(report, "node core: /tf + 2 scans, 20 people", &samples);
    let means: Vec<f64> = run(REFERENCE_CALLS, 100).iter().map(|s| s.0).collect();
    report.add("node core: /tf + 2 scans, 20 people (batch means)", &means);
}

/// Part 2: scans + update against the number of pedestrians.
fn people_scaling(report: &mut BenchReport) {
    for n in [0, 5, 10, 20, 40] {
        scaling_case(report, &crowd_scene(n), BEAMS, &format!("people {n:>2}"));
    }
}

/// Part 3: scans + update against the number of beams, 20 pedestrians.
fn point_scaling(report: &mut BenchReport) {
    let scene = reference_scene();
    for beams in [203, 406, 811, 1622, 3244] {
        scaling_case(report, &scene, beams, &format!("beams 2 × {beams:>4}"));
    }
}

/// One scaling case: scans + update of `scene` with `beams` per scan, named `what` and the
/// cycle's sizes.
fn scaling_case(report: &mut BenchReport, scene: &Scene, beams: usize, what: &str) {
    let (mut perception, ranges, mut stamp) = scene.warmed_up(beams);
    perception.update(stamp, &scene.sweeps(&ranges)).unwrap();
    let s = *perception.stats();
    let samples = per_call(CALLS, || {
        stamp += 1e-6;
        let sweeps = scene.sweeps(&ranges);
        black_box(perception.update(stamp, black_box(&sweeps)).unwrap());
    });
    let case = format!(
        "{what}: {} points, {} candidates, {} clusters, {} tracks",
        s.input_points,
        s.candidate_points,
        s.clusters,
        perception.tracks().len()
    );
    report.add(&case, &samples);
}

fn main() {
    // `cargo bench` passes `--bench`; a filter argument, if any, picks the parts to run.
    let filter: Option<String> = std::env::args().skip(1).find(|a| !a.starts_with('-'));
    let wanted = |part: &str| filter.as_deref().is_none_or(|f| part.contains(f));
    let mut report = BenchReport::new("perception_update", "µs, thread CPU per call");
    if wanted("reference") {
        reference(&mut report);
    }
    if wanted("people") {
        people_scaling(&mut report);
    }
    if wanted("beams") {
        point_scaling(&mut report);
    }
    report.print();
    if filter.is_none() {
        report.write();
    } else {
        println!("a part of the bench only: perception_update.json not written");
    }
}
