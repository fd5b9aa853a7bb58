//! Yielding at the goal: a chair waiting where it arrived still gives way to people.
//!
//! Once the goal is reached the controller stands (exactly zero command). A pedestrian walking
//! on a line that would bring them within r_c + `personal_space_floor` of the standing chair
//! within the MPC's horizon is "walking into it": the MPC then runs again with a stationary
//! reference beside that person's line ([`step_aside`]), so the chair steps out of their way
//! within its limits while its pedestrian rows (eq. 5.79–5.82) keep r_c; once the way is clear
//! the reference draws it back to where it waited. Beyond the thesis, whose runs end at
//! arrival.
//!
//! Why aside and not in place: with a reference where the chair stands, only the pedestrian
//! rows move it, and they may just as well move it along the person's line, away from them.
//! Someone walking faster than the chair's v_max then catches up with it (a person at 0.8 m/s
//! coming diagonally reached 0.22 m in a closed-loop test); a step across their line clears it
//! within a metre.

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
) -> Option<(&Obstacle, f64)> {
    obstacles
        .iter()
        .filter(|o| o.validate().is_ok() && o.velocity.norm() >= WALKING_SPEED_MIN)
        .filter_map(|o| {
            let (t, d) = closest_approach(o.position - c, o.velocity, horizon);
            (d < radius + o.radius + margin).then_some((o, t))
        })
        .min_by(|a, b| a.1.total_cmp(&b.1))
}

/// The displacement that moves `anchor` (where the chair waits) straight across `walker`'s
/// line of walking until it is `clearance` from that line (zero if it already is), on the side
/// the chair at `c` is on (the walker's right when it stands on the line). The target is
/// anchored, not taken from where the chair is now: a reference that moved with the chair
/// would let it flee along the line. A walker standing still (below [`WALKING_SPEED_MIN`])
/// needs no step.
pub fn step_aside(anchor: Vec2, c: Vec2, walker: &Obstacle, clearance: f64) -> Vec2 {
    let speed = walker.velocity.norm();
    if speed.is_nan() || speed < WALKING_SPEED_MIN {
        return Vec2::zeros();
    }
    let along = walker.velocity / speed;
    let right = Vec2::new(along.y, -along.x);
    let side = if (c - walker.position).dot(&right) < 0.0 {
        -right
    } else {
        right
    };
    side * (clearance - (anchor - walker.position).dot(&side)).max(0.0)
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
    fn the_step_aside_crosses_the_walkers_line_on_the_chairs_side() {
        // Walking west along y = 0.2: a chair at the origin is 0.2 m right of the line (south).
        let w = ped(1, 3.0, 0.2, -0.8, 0.0);
        let o = Vec2::zeros();
        let s = step_aside(o, o, &w, 1.25);
        assert!((s - Vec2::new(0.0, -1.05)).norm() < 1e-12, "{s:?}");
        // Anchored: a chair that has fled west along the line still gets the same target.
        assert_eq!(step_aside(o, Vec2::new(-2.0, 0.1), &w, 1.25), s);
        // On the line: to the walker's right (north, walking west).
        let on = ped(1, 3.0, 0.0, -0.8, 0.0);
        assert!((step_aside(o, o, &on, 1.0) - Vec2::new(0.0, 1.0)).norm() < 1e-12);
        // The chair already across the line from its anchor: the whole way to its side.
        let across = step_aside(o, Vec2::new(0.0, 0.5), &w, 1.25);
        assert!((across - Vec2::new(0.0, 1.45)).norm() < 1e-12, "{across:?}");
        // Already clear, or a person standing: no step.
        let far = Vec2::new(0.0, -2.0);
        assert_eq!(step_aside(far, far, &w, 1.25), Vec2::zeros());
        let standing = ped(1, 3.0, 0.0, 0.0, 0.0);
        assert_eq!(step_aside(o, o, &standing, 1.0), Vec2::zeros());
    }

    #[test]
    fn someone_walking_straight_at_the_chair_is_walking_into_it() {
        let peds = [ped(4, 3.0, 0.0, -1.0, 0.0)];
        let (o, t) = walking_into(Vec2::zeros(), &peds, 0.45, 0.45, 4.0).unwrap();
        assert_eq!(o.id, 4);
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
        let (o, _) = walking_into(Vec2::zeros(), &peds, 0.45, 0.45, 4.0).unwrap();
        assert_eq!(o.id, 2);
    }
}
