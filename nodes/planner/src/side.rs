//! On which side of the pedestrians a route passes, and whether two routes differ there.
//!
//! Two routes from the wheelchair to the goal pass a pedestrian on the same side exactly
//! when the closed loop made of one route and the other walked back does not wind around
//! the pedestrian (winding number 0): the loop then encloses no pedestrian between the
//! routes. The point tested is the pedestrian's current position: its current virtual box is
//! the only part of a pedestrian no route may cross (a route may cross its predicted area,
//! which only inflates costs), so every route has a well-defined side of it.
//!
//! Only pedestrians near the routes count — those whose predicted motion (the segment from
//! their position to where they are predicted at the end of the horizon) comes within
//! `side_distance` of one of the two routes. A person far away between two routes that part
//! around a pillar is no reason for the hysteresis.

use crate::collision::{distance_segment_segment, PedestrianShape};
use folla_types::Vec2;

/// Whether the routes `a` and `b`, polylines from the same start to the same end, pass
/// some pedestrian of `peds` near either of them on different sides (see the module's
/// documentation). Routes with fewer than two points pass nobody.
pub fn sides_differ(a: &[Vec2], b: &[Vec2], peds: &[PedestrianShape], side_distance: f64) -> bool {
    if a.len() < 2 || b.len() < 2 {
        return false;
    }
    let ring: Vec<Vec2> = a.iter().chain(b.iter().rev()).copied().collect();
    peds.iter().any(|p| {
        let (c0, c1) = (p.predicted.capsule.a, p.predicted.capsule.b);
        let near = |route: &[Vec2]| {
            route
                .windows(2)
                .any(|w| distance_segment_segment(c0, c1, w[0], w[1]) <= side_distance)
        };
        (near(a) || near(b)) && winding_number(&ring, p.position) != 0
    })
}

/// The winding number of the closed polygon `ring` (its last point joined back to the first)
/// around `c` (Sunday's crossing rule: +1 for each upward crossing with `c` on its left, −1
/// for each downward one with `c` on its right). 0 when `c` is outside.
pub fn winding_number(ring: &[Vec2], c: Vec2) -> i32 {
    let n = ring.len();
    let mut w = 0;
    for i in 0..n {
        let (p, q) = (ring[i], ring[(i + 1) % n]);
        // > 0 when c is left of p → q.
        let side = (q.x - p.x) * (c.y - p.y) - (c.x - p.x) * (q.y - p.y);
        if p.y <= c.y {
            if q.y > c.y && side > 0.0 {
                w += 1;
            }
        } else if q.y <= c.y && side < 0.0 {
            w -= 1;
        }
    }
    w
}

#[cfg(test)]
mod tests {
    use super::*;
    use folla_types::Obstacle;

    fn v(x: f64, y: f64) -> Vec2 {
        Vec2::new(x, y)
    }

    fn standing(id: u32, x: f64, y: f64) -> PedestrianShape {
        PedestrianShape::new(&Obstacle::new(id, v(x, y), Vec2::zeros(), 0.3), 0.45, 3.0)
    }

    #[test]
    fn winding_number_of_a_square_both_ways() {
        let sq = [v(0.0, 0.0), v(2.0, 0.0), v(2.0, 2.0), v(0.0, 2.0)];
        assert_eq!(winding_number(&sq, v(1.0, 1.0)), 1);
        let rev: Vec<Vec2> = sq.iter().rev().copied().collect();
        assert_eq!(winding_number(&rev, v(1.0, 1.0)), -1);
        assert_eq!(winding_number(&sq, v(3.0, 1.0)), 0);
        assert_eq!(winding_number(&sq, v(1.0, -0.5)), 0);
    }

    #[test]
    fn north_and_south_of_a_person_differ_and_two_norths_do_not() {
        let (s, g) = (v(0.0, 0.0), v(10.0, 0.0));
        let north = [s, v(5.0, 1.0), g];
        let far_north = [s, v(4.0, 1.5), v(6.0, 1.2), g];
        let south = [s, v(5.0, -1.0), g];
        let person = [standing(1, 5.0, 0.0)];
        assert!(sides_differ(&north, &south, &person, 1.5));
        assert!(sides_differ(&south, &north, &person, 1.5));
        assert!(!sides_differ(&north, &far_north, &person, 1.5));
        assert!(!sides_differ(&north, &north, &person, 1.5));
        // A person beyond side_distance of both routes does not count.
        let far = [standing(2, 5.0, 0.0)];
        assert!(!sides_differ(&north, &south, &far, 0.5));
        // Nobody: never.
        assert!(!sides_differ(&north, &south, &[], 1.5));
    }

    #[test]
    fn a_walker_counts_by_its_predicted_motion_and_its_current_position() {
        let (s, g) = (v(0.0, 0.0), v(10.0, 0.0));
        let north = [s, v(5.0, 1.0), g];
        let south = [s, v(5.0, -1.0), g];
        // 3 m south of both routes' axis, walking north at 1 m/s: within reach in 3 s.
        let walker =
            PedestrianShape::new(&Obstacle::new(3, v(5.0, -3.0), v(0.0, 1.0), 0.3), 0.45, 3.0);
        // Both routes pass north of its current position (the south one at y = −1, still
        // north of y = −3): the same side.
        assert!(!sides_differ(&north, &south, &[walker], 1.5));
        let under = [s, v(5.0, -4.0), g];
        assert!(sides_differ(&north, &under, &[walker], 1.5));
    }
}
