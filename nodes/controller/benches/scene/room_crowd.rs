//! The bench's scene, one definition for `benches/step.rs`, `examples/controller_fingerprint.rs`
//! and `tests/active_set_crosscheck.rs` (each includes this file with `#[path]`; it sits in a
//! folder so that cargo does not take it for a bench): a straight run at y = 4 m of a
//! 14 × 8 m room under the trapezoidal time law (0.25 m/s², 0.5 m/s), and a crowd walking
//! slowly across it.

use folla_types::{Obstacle, Trajectory, TrajectoryPoint, Vec2};

/// 30 s of reference at τ = 0.2 s from (0.75, 4).
pub fn trajectory() -> Trajectory {
    let pts = (0..=150)
        .map(|k| {
            let t = k as f64 * 0.2;
            let v = (0.25 * t).min(0.5);
            let x = if t < 2.0 {
                0.125 * t * t
            } else {
                0.5 + 0.5 * (t - 2.0)
            };
            TrajectoryPoint::new(t, Vec2::new(0.75 + x, 4.0), Vec2::new(v, 0.0))
        })
        .collect();
    Trajectory::new(pts).expect("the bench trajectory is valid")
}

/// `n` pedestrians spread over the room, walking slowly across the wheelchair's path.
pub fn crowd(n: usize) -> Vec<Obstacle> {
    (0..n)
        .map(|j| {
            let col = (j / 4) as f64;
            let row = (j % 4) as f64;
            let x = 2.5 + 1.6 * col;
            let y = 1.0 + 2.0 * row + 0.3 * (j % 3) as f64;
            let vy = if j % 2 == 0 { 0.15 } else { -0.15 };
            Obstacle::new(j as u32, Vec2::new(x, y), Vec2::new(-0.05, vy), 0.3)
        })
        .collect()
}
