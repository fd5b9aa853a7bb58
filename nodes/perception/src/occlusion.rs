//! Is a pedestrian who is no longer detected hidden, or gone?
//!
//! A track that finds no detection coasts on its prediction. Whether it should still be
//! published depends on why it is not seen: a person walking behind another person or a
//! pillar is still there, while a person whose place the lidars see straight through has left
//! it. A cycle's sweeps tell the two apart. Along the bearing of the track's predicted centre
//! (its central beams), each lidar either
//! - returned a point in front of the body: something stands between (*blocked*);
//! - returned nothing on that bearing (*no return*);
//! - returned points from beyond the body only: it saw through, nobody there;
//! - or returned a point from the body's place itself: something is there but was not
//!   detected as this person (another person just behind, a wall the body touches), which
//!   proves nothing.
//!
//! The track is *hidden* when every lidar is blocked or has no return. "No return" counts on
//! purpose: the sweeps do not say whether a bearing lies outside a lidar's field of view or
//! beyond its range, and a lost person must not vanish for want of a wall behind them.

use crate::scan::Sweep;
use folla_types::Vec2;

/// Fraction of the body's angular half-width, as seen from a lidar, over which its beams are
/// read: the central beams, which would have hit the body had it been at its prediction.
const CENTRAL_FRACTION: f64 = 0.5;

/// Whether every sweep is blocked, or has no return, on the bearing of the disc at `center`
/// of radius `radius` (module docs).
pub fn hidden(center: Vec2, radius: f64, sweeps: &[Sweep]) -> bool {
    sweeps
        .iter()
        .all(|s| blocked_or_no_return(s, center, radius))
}

/// Whether `sweep`'s central beams towards the disc returned a point in front of it, or no
/// point at all.
fn blocked_or_no_return(sweep: &Sweep, center: Vec2, radius: f64) -> bool {
    let w = center - sweep.origin;
    let d = w.norm();
    if !(d.is_finite() && d > radius) {
        // The lidar inside the body (or a non-finite prediction): no view to judge by.
        return true;
    }
    let cos_window = (CENTRAL_FRACTION * (radius / d).asin()).cos();
    let mut returned = false;
    for q in &sweep.points {
        let u = q - sweep.origin;
        let r = u.norm();
        if !r.is_finite() || r == 0.0 || u.dot(&w) < r * d * cos_window {
            continue;
        }
        if r < d - radius {
            return true;
        }
        returned = true;
    }
    !returned
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A sweep from `origin` with one return per bearing in `[a0, a1]` (rad, step `da`), at
    /// the range `range(a)`.
    fn sweep(origin: Vec2, a0: f64, a1: f64, da: f64, range: impl Fn(f64) -> f64) -> Sweep {
        let n = ((a1 - a0) / da).round() as usize;
        let points = (0..=n)
            .map(|i| {
                let a = a0 + i as f64 * da;
                origin + range(a) * Vec2::new(a.cos(), a.sin())
            })
            .collect();
        Sweep {
            origin,
            points,
            ordered: true,
            ..Sweep::default()
        }
    }

    const STEP: f64 = 0.0058; // a TiM561's 0.33°

    #[test]
    fn a_wall_seen_behind_the_place_means_gone() {
        let s = sweep(Vec2::zeros(), -1.0, 1.0, STEP, |_| 5.0);
        assert!(!hidden(Vec2::new(2.0, 0.0), 0.3, &[s]));
    }

    #[test]
    fn a_person_in_front_hides_the_place() {
        // An occluder at 1 m on the bearing, the wall at 5 m elsewhere.
        let s = sweep(Vec2::zeros(), -1.0, 1.0, STEP, |a| {
            if a.abs() < 0.3 {
                1.0
            } else {
                5.0
            }
        });
        assert!(hidden(Vec2::new(2.0, 0.0), 0.3, &[s]));
    }

    #[test]
    fn returns_from_the_body_place_prove_nothing() {
        // Something at the predicted place (another person just behind, a wall the body
        // touches): not hidden, so the usual coasting rules apply.
        for at in [1.75, 2.25] {
            let s = sweep(Vec2::zeros(), -1.0, 1.0, STEP, |a| {
                if a.abs() < 0.1 {
                    at
                } else {
                    5.0
                }
            });
            assert!(
                !hidden(Vec2::new(2.0, 0.0), 0.3, &[s]),
                "a return at {at} m"
            );
        }
    }

    #[test]
    fn no_return_on_the_bearing_counts_as_hidden() {
        // The sweep covers only the other side (out of the field of view, or open space).
        let s = sweep(Vec2::zeros(), 1.0, 2.0, STEP, |_| 5.0);
        assert!(hidden(Vec2::new(2.0, 0.0), 0.3, &[s]));
        assert!(hidden(Vec2::new(2.0, 0.0), 0.3, &[]));
    }

    #[test]
    fn one_lidar_seeing_the_place_is_enough() {
        let blocked = sweep(Vec2::zeros(), -1.0, 1.0, STEP, |_| 1.0);
        let other_origin = Vec2::new(2.0, -3.0);
        let clear = sweep(other_origin, 1.0, 2.2, STEP, |_| 6.0);
        let c = Vec2::new(2.0, 0.0);
        assert!(hidden(c, 0.3, std::slice::from_ref(&blocked)));
        assert!(!hidden(c, 0.3, &[blocked, clear]));
    }

    #[test]
    fn non_finite_points_are_no_return_and_a_lidar_inside_the_body_sees_nothing() {
        let mut s = sweep(Vec2::zeros(), -0.2, 0.2, STEP, |_| f64::NAN);
        assert!(hidden(Vec2::new(2.0, 0.0), 0.3, std::slice::from_ref(&s)));
        s.points.push(Vec2::new(5.0, 0.0));
        assert!(!hidden(Vec2::new(2.0, 0.0), 0.3, std::slice::from_ref(&s)));
        assert!(hidden(Vec2::new(0.1, 0.0), 0.3, &[s]));
    }
}
