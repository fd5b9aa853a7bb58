//! Yielding at the goal: a chair waiting where it arrived still gives way to people.
//!
//! Once the goal is reached the controller stands (exactly zero command). A pedestrian walking
//! on a line that would bring them within r_c + `personal_space_floor` of the standing chair
//! within the MPC's horizon is "walking into it": the MPC then runs again with a stationary
//! reference at the point P stood at on arrival, so its pedestrian rows (eq. 5.79–5.82) move
//! the chair aside or back within the chair's limits while the reference draws it back once
//! the way is clear. Beyond the thesis, whose runs end at arrival.

use folla_types::{Obstacle, Vec2};

/// What a waiting chair is doing when it moves.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Yield {
    /// Giving way to the pedestrian of this id.
    To(u32),
    /// Driving back to the goal once the way is clear.
    Returning,
}

impl std::fmt::Display for Yield {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Yield::To(id) => write!(f, "{id}"),
            Yield::Returning => f.write_str("returning"),
        }
    }
}

/// Below this speed a person stands (a standing person walks into no one), m/s.
pub const WALKING_SPEED_MIN: f64 = 0.1;

/// The first pedestrian (by time of closest approach) whose straight walk at their current
/// velocity comes within `radius + pedestrian radius + margin` of a standing chair at `c`
/// within `horizon` seconds, and the time of that approach. Invalid obstacles and people
/// standing (below [`WALKING_SPEED_MIN`]) are ignored.
pub fn walking_into(
    c: Vec2,
    obstacles: &[Obstacle],
    radius: f64,
    margin: f64,
    horizon: f64,
) -> Option<(u32, f64)> {
    obstacles
        .iter()
        .filter(|o| o.validate().is_ok() && o.velocity.norm() >= WALKING_SPEED_MIN)
        .filter_map(|o| {
            let (t, d) = closest_approach(o.position - c, o.velocity, horizon);
            (d < radius + o.radius + margin).then_some((o.id, t))
        })
        .min_by(|a, b| a.1.total_cmp(&b.1))
}

/// Time in [0, horizon] and distance of the closest approach to the origin of a point at
/// `r` moving at `v`.
fn closest_approach(r: Vec2, v: Vec2, horizon: f64) -> (f64, f64) {
    let vv = v.norm_squared();
    let t = if vv > 1e-12 {
        (-r.dot(&v) / vv).clamp(0.0, horizon)
    } else {
        0.0
    };
    (t, (r + v * t).norm())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ped(id: u32, x: f64, y: f64, vx: f64, vy: f64) -> Obstacle {
        Obstacle::new(id, Vec2::new(x, y), Vec2::new(vx, vy), 0.3)
    }

    #[test]
    fn someone_walking_straight_at_the_chair_is_walking_into_it() {
        let peds = [ped(4, 3.0, 0.0, -1.0, 0.0)];
        let (id, t) = walking_into(Vec2::zeros(), &peds, 0.45, 0.45, 4.0).unwrap();
        assert_eq!(id, 4);
        assert!((t - 3.0).abs() < 1e-12);
    }

    #[test]
    fn passing_wide_walking_away_or_too_far_off_is_not() {
        let c = Vec2::zeros();
        // Passes 1.5 m to the side: beyond 0.45 + 0.3 + 0.45 = 1.2 m.
        assert!(walking_into(c, &[ped(1, 3.0, 1.5, -1.0, 0.0)], 0.45, 0.45, 4.0).is_none());
        // Walks away.
        assert!(walking_into(c, &[ped(2, 1.5, 0.0, 1.0, 0.0)], 0.45, 0.45, 4.0).is_none());
        // Straight at it, but 6 s away with a 4 s horizon.
        assert!(walking_into(c, &[ped(3, 6.0, 0.0, -1.0, 0.0)], 0.45, 0.45, 4.0).is_none());
        // Standing 1 m away, within the margin: not walking into it.
        assert!(walking_into(c, &[ped(5, 1.0, 0.0, 0.0, 0.0)], 0.45, 0.45, 4.0).is_none());
    }

    #[test]
    fn the_earliest_approach_is_named_and_bad_entries_are_ignored() {
        let peds = [
            ped(1, 3.0, 0.0, -1.0, 0.0),
            ped(2, 0.0, 2.0, 0.0, -1.0),
            ped(3, f64::NAN, 0.0, -1.0, 0.0),
        ];
        let (id, _) = walking_into(Vec2::zeros(), &peds, 0.45, 0.45, 4.0).unwrap();
        assert_eq!(id, 2);
    }
}
