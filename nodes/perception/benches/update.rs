//! One perception cycle: two TiM561 scans (2 × 811 beams) of a 10 × 10 m room with 20
//! pedestrians, map loaded, 20 tracks live. Target: under 150 µs.
//!
//! Thread-CPU percentiles of the library ([`Perception::update`], and with the scans' conversion
//! to sweeps) and of the node core ([`PerceptionNode::handle`]: `/tf`, the rear and the front
//! scan as messages in, `/obstacles` and `~/markers` out), so the core's overhead over the
//! library shows.

#[path = "../tests/common/mod.rs"]
mod common;

use common::{cast_ranges, mounts, raw, scan_msg, SCAN_RATE};
use criterion::{criterion_group, criterion_main, Criterion};
use folla_msgs::Time;
use folla_perception::{
    scan_to_sweep, Perception, PerceptionInput, PerceptionNode, PerceptionOutput, PerceptionParams,
};
use folla_ros::convert::{occupancy::occupancy_grid, tf::tf_message};
use folla_types::stats::Percentiles;
use folla_types::{GridMap, Pose2, Vec2, World};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::hint::black_box;

fn scene() -> (World, Vec<(Vec2, Vec2)>) {
    let world = World::new([0.0, 0.0, 10.0, 10.0], vec![]).unwrap();
    // 20 pedestrians on a 5 × 4 grid around the wheelchair at (5, 5), walking.
    let mut peds = Vec::new();
    for i in 0..5 {
        for j in 0..4 {
            let p = Vec2::new(
                1.2 + 1.9 * i as f64,
                1.3 + 2.45 * j as f64 + 0.3 * (i % 2) as f64,
            );
            let v = Vec2::new(0.3 * ((i + j) % 3) as f64 - 0.3, 0.2 * (j % 2) as f64 - 0.1);
            peds.push((p, v));
        }
    }
    (world, peds)
}

fn bench(c: &mut Criterion) {
    let (world, peds) = scene();
    let walls = world.segments();
    let base = Pose2::new(5.0, 5.0, 0.3);
    let poses: Vec<Pose2> = mounts().iter().map(|m| base.compose(m)).collect();
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let mut perception = Perception::new(PerceptionParams::default()).unwrap();
    perception.set_map(&GridMap::from_world(&world, 0.05).unwrap());

    let cast = |t: f64, rng: &mut ChaCha8Rng| -> Vec<Vec<f32>> {
        let now: Vec<(Vec2, f64)> = peds.iter().map(|(p, v)| (p + v * t, 0.3)).collect();
        poses
            .iter()
            .map(|s| cast_ranges(s, &now, &walls, 0.02, rng))
            .collect()
    };
    // Warm up: tracks confirmed and moving.
    let mut t = 0.0;
    for _ in 0..30 {
        let ranges = cast(t, &mut rng);
        let sweeps: Vec<_> = ranges
            .iter()
            .zip(&poses)
            .map(|(r, p)| scan_to_sweep(&raw(r), p).unwrap())
            .collect();
        perception.update(t, &sweeps).unwrap();
        t += 1.0 / SCAN_RATE;
    }
    let published = perception.update(t, &[]).map(|o| o.len()).unwrap_or(0);
    let ranges = cast(t, &mut rng);
    let sweeps: Vec<_> = ranges
        .iter()
        .zip(&poses)
        .map(|(r, p)| scan_to_sweep(&raw(r), p).unwrap())
        .collect();
    let obs = perception.update(t, &sweeps).unwrap();
    eprintln!("stats: {:?}", perception.stats());
    eprintln!(
        "scene: {} points, {} tracks, {} obstacles published ({} after an empty cycle)",
        sweeps.iter().map(|s| s.points.len()).sum::<usize>(),
        perception.tracks().len(),
        obs.len(),
        published
    );

    let mut stamp = t;
    cpu_time_report("update (thread CPU time)", 5000, || {
        stamp += 1e-6;
        black_box(perception.update(stamp, black_box(&sweeps)).unwrap());
    });
    cpu_time_report("2 scans to sweeps + update (thread CPU time)", 5000, || {
        stamp += 1e-6;
        let sweeps: Vec<_> = ranges
            .iter()
            .zip(&poses)
            .map(|(r, p)| scan_to_sweep(&raw(r), p).unwrap())
            .collect();
        black_box(perception.update(stamp, black_box(&sweeps)).unwrap());
    });
    node_cycle(&world, &base, &poses, &peds, &walls);
    c.bench_function("cycle: 2 scans to sweeps + update (20 pedestrians)", |b| {
        b.iter(|| {
            stamp += 1e-6;
            let sweeps: Vec<_> = ranges
                .iter()
                .zip(&poses)
                .map(|(r, p)| scan_to_sweep(&raw(r), p).unwrap())
                .collect();
            black_box(perception.update(stamp, black_box(&sweeps)).unwrap())
        })
    });
    c.bench_function("update only (2 × 811 points, 20 pedestrians)", |b| {
        b.iter(|| {
            stamp += 1e-6;
            black_box(perception.update(stamp, black_box(&sweeps)).unwrap())
        })
    });
    let mut no_map = Perception::new(PerceptionParams::default()).unwrap();
    for k in 0..10 {
        no_map.update(k as f64, &sweeps).unwrap();
    }
    let mut stamp2 = 10.0;
    c.bench_function("update only, no map (segment filter)", |b| {
        b.iter(|| {
            stamp2 += 1e-6;
            black_box(no_map.update(stamp2, black_box(&sweeps)).unwrap())
        })
    });
}

/// The node core's two-scan cycle through [`PerceptionNode::handle`], in the same scene:
/// warmed up like the library, then the last scans again every 1/15 s (the messages are
/// cloned outside the timed batches).
fn node_cycle(
    world: &World,
    base: &Pose2,
    poses: &[Pose2],
    peds: &[(Vec2, Vec2)],
    walls: &[folla_types::Segment],
) {
    use PerceptionInput as I;
    let mut node = PerceptionNode::new(PerceptionParams::default()).unwrap();
    let map = GridMap::from_world(world, 0.05).unwrap();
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
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let cycle = |k: u64, ranges: &[Vec<f32>]| -> (Time, [I; 3]) {
        let t = Time::from_nanos(1_000_000_000 + (k as f64 * 1e9 / SCAN_RATE) as i64);
        let scan = |topic: &str, frame: &str, r: &Vec<f32>| I::Scan {
            topic: topic.into(),
            msg: scan_msg(t, frame, r.clone()),
        };
        let inputs = [
            I::Tf(tf_message(t, [("odom", "base_link", base)])),
            scan("/scan_rear", "laser_rear", &ranges[1]),
            scan("/scan_front", "laser_front", &ranges[0]),
        ];
        (t, inputs)
    };
    let mut ranges = Vec::new();
    for k in 0..30 {
        let s = k as f64 / SCAN_RATE;
        let now: Vec<(Vec2, f64)> = peds.iter().map(|(p, v)| (p + v * s, 0.3)).collect();
        ranges = poses
            .iter()
            .map(|p| cast_ranges(p, &now, walls, 0.02, &mut rng))
            .collect();
        let (t, inputs) = cycle(k, &ranges);
        for i in inputs {
            node.handle(Some(t), i);
        }
    }
    let published = |out: &[PerceptionOutput]| {
        out.iter()
            .find_map(|o| match o {
                PerceptionOutput::Obstacles(m) => Some(m.obstacles.len()),
                _ => None,
            })
            .unwrap_or(0)
    };
    let (t, inputs) = cycle(30, &ranges);
    let out: Vec<_> = inputs
        .into_iter()
        .flat_map(|i| node.handle(Some(t), i))
        .collect();
    eprintln!(
        "node: {} obstacles published, {} outputs per cycle, {} tracks",
        published(&out),
        out.len(),
        node.perception().tracks().len()
    );
    let mut k = 31;
    cpu_time_batches(
        "node core: /tf + 2 scans through handle (thread CPU time)",
        50,
        || {
            (0..100)
                .map(|_| {
                    k += 1;
                    cycle(k, &ranges)
                })
                .collect()
        },
        |(t, inputs)| {
            for i in inputs {
                black_box(node.handle(Some(t), black_box(i)));
            }
        },
    );
}

/// This thread's CPU time, ns (Linux `/proc/thread-self/schedstat`, first field), so that the
/// figure does not depend on how many other builds share the 2 cores.
fn thread_cpu_ns() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    s.split_whitespace().next()?.parse().ok()
}

/// Runs `f` in batches of 100 and prints the per-call CPU time: mean, p50 and p99 of batches
/// (schedstat is updated at scheduler ticks, so a batch must span several of them).
fn cpu_time_report(name: &str, calls: usize, mut f: impl FnMut()) {
    cpu_time_batches(name, calls / 100, || vec![(); 100], |()| f());
}

/// Runs `f` on each item of `batches` batches made by `prepare` (outside the timing) and
/// prints the per-item CPU time: mean, p50 and p99 of batches.
fn cpu_time_batches<T>(
    name: &str,
    batches: usize,
    mut prepare: impl FnMut() -> Vec<T>,
    mut f: impl FnMut(T),
) {
    let mut per_call = Vec::new();
    for _ in 0..batches {
        let items = prepare();
        let n = items.len().max(1) as f64;
        let Some(a) = thread_cpu_ns() else { return };
        for item in items {
            f(item);
        }
        let Some(b) = thread_cpu_ns() else { return };
        per_call.push((b - a) as f64 / n / 1000.0);
    }
    let Some(p) = Percentiles::of(&per_call) else {
        return;
    };
    let mean = per_call.iter().sum::<f64>() / per_call.len() as f64;
    eprintln!(
        "{name}: mean {mean:.1} µs, p50 {:.1} µs, p99 {:.1} µs per call ({} batches of 100)",
        p.p50,
        p.p99,
        per_call.len()
    );
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(50).measurement_time(std::time::Duration::from_secs(3));
    targets = bench
}
criterion_main!(benches);
