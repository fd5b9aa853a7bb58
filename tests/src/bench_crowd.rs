//! The benches' reference crowd: 20 people on a 5 × 4 grid around a wheelchair at (5, 5) in
//! a 10 × 10 m room, each walking slowly in one of a few directions. The perception bench
//! and the DDS latency bench see the same people.

use folla_types::Vec2;

/// Position and velocity (m, m/s) of each of the reference crowd's 20 people.
pub fn reference_crowd() -> Vec<(Vec2, Vec2)> {
    let mut people = Vec::with_capacity(20);
    for i in 0..5 {
        for j in 0..4 {
            let p = Vec2::new(
                1.2 + 1.9 * i as f64,
                1.3 + 2.45 * j as f64 + 0.3 * (i % 2) as f64,
            );
            let v = Vec2::new(0.3 * ((i + j) % 3) as f64 - 0.3, 0.2 * (j % 2) as f64 - 0.1);
            people.push((p, v));
        }
    }
    people
}
