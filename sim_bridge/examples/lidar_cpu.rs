//! CPU time (not wall time) of casting both lidars with 20 pedestrians, from /proc/self/stat,
//! so the figure does not depend on how loaded the machine is. Same world as
//! `benches/lidar.rs`. Run: `cargo run --release -p folla_sim --no-default-features --example
//! lidar_cpu`.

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

/// utime + stime of this process, s (Linux, 100 ticks per second).
fn cpu_seconds() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    let rest = &stat[stat.rfind(')')? + 2..];
    let f: Vec<&str> = rest.split_whitespace().collect();
    let ticks: u64 = f.get(11)?.parse::<u64>().ok()? + f.get(12)?.parse::<u64>().ok()?;
    Some(ticks as f64 / 100.0)
}

fn main() {
    let Ok(world) = World::new(
        [0.0, 0.0, 10.0, 10.0],
        vec![square(3.0, 6.0, 1.0), square(7.0, 2.0, 0.8)],
    ) else {
        return;
    };
    let scene = StaticScene::new(&world);
    let lidars = Lidar::pair(&SimParams::default());
    let mut rng = ChaCha8Rng::seed_from_u64(42);
    let base = Pose2::new(5.0, 5.0, 0.3);
    let mut people = Vec::new();
    while people.len() < 20 {
        let p = Vec2::new(rng.gen_range(0.5..9.5), rng.gen_range(0.5..9.5));
        if world.clearance(p) > 0.35 && (p - base.position()).norm() > 1.2 {
            people.push(Obstacle::new(people.len() as u32, p, Vec2::zeros(), 0.3));
        }
    }
    let n = 10_000;
    let (Some(c0), w0) = (cpu_seconds(), std::time::Instant::now()) else {
        return;
    };
    for _ in 0..n {
        for l in &lidars {
            black_box(l.scan(&scene, black_box(base), &people, 0.0, &mut rng));
        }
    }
    let (Some(c1), wall) = (cpu_seconds(), w0.elapsed().as_secs_f64()) else {
        return;
    };
    println!(
        "lidar pair, 20 pedestrians: {:.1} µs CPU per pair ({:.1} µs wall) over {n} pairs",
        (c1 - c0) / n as f64 * 1e6,
        wall / n as f64 * 1e6
    );
}
