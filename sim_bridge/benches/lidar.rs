//! Casting both TiM561 lidars (2 × 811 beams) in a 10 × 10 m room with two pillars and 20
//! pedestrians. Target: under 200 µs per pair of scans.

use criterion::{criterion_group, criterion_main, Criterion};
use folla_sim::geometry::StaticScene;
use folla_sim::{Lidar, SimParams};
use folla_types::{Obstacle, Polygon, Pose2, Vec2, World};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::hint::black_box;

fn square(x: f64, y: f64, s: f64) -> Polygon {
    Polygon::new(vec![
        Vec2::new(x, y),
        Vec2::new(x + s, y),
        Vec2::new(x + s, y + s),
        Vec2::new(x, y + s),
    ])
}

fn bench_lidar_pair(c: &mut Criterion) {
    let world = World::new(
        [0.0, 0.0, 10.0, 10.0],
        vec![square(3.0, 6.0, 1.0), square(7.0, 2.0, 0.8)],
    )
    .unwrap();
    let scene = StaticScene::new(&world);
    let params = SimParams::default();
    let lidars = Lidar::pair(&params);
    let mut rng = ChaCha8Rng::seed_from_u64(42);
    let base = Pose2::new(5.0, 5.0, 0.3);
    let mut people = Vec::new();
    while people.len() < 20 {
        let p = Vec2::new(rng.gen_range(0.5..9.5), rng.gen_range(0.5..9.5));
        if world.clearance(p) > 0.35 && (p - base.position()).norm() > 1.2 {
            people.push(Obstacle::new(people.len() as u32, p, Vec2::zeros(), 0.3));
        }
    }
    c.bench_function("lidar_pair_20_pedestrians", |b| {
        b.iter(|| {
            for l in &lidars {
                black_box(l.scan(&scene, black_box(base), &people, 0.0, &mut rng));
            }
        })
    });
    c.bench_function("lidar_pair_static_only", |b| {
        b.iter(|| {
            for l in &lidars {
                black_box(l.scan(&scene, black_box(base), &[], 0.0, &mut rng));
            }
        })
    });
}

criterion_group!(benches, bench_lidar_pair);
criterion_main!(benches);
