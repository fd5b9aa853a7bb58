//! Arrival of the chair's centre C, not of P, at the goal.
//!
//! The MPC steers P = C + ε·heading (eq. 4.3), and the planner's trajectory is one for P that
//! ends at the goal: tracked as it is, the chair stops with its centre ε short of the goal.
//! Near the end the reference of P is therefore shifted ahead along the direction of arrival
//! u, by ε·w with a weight w rising from 0 at `arrival_blend` from the goal to 1 at the goal,
//! so that the time law ends with P at goal + ε·u. w = (1 − d/D)² has zero slope where the
//! shift begins, so the reference's speed does not jump there; its largest extra speed, 2ε/D
//! times the reference's own, comes where that speed is lowest (at the goal).
//!
//! u is the line of sight from C to the goal (the trajectory's last direction until C is
//! known, and kept once C is within [`LINE_OF_SIGHT_MIN`], where the line of sight turns
//! erratic). With P at rest at goal + ε·u and C = P − ε·h, C − goal = ε(u − h) while u points
//! from C to the goal: the only rest point is C at the goal facing u. A fixed u (the path's
//! last direction) would leave C up to 2ε off whenever the chair came in another way, e.g.
//! after dodging someone near the goal.

use folla_types::{Trajectory, Vec2};

/// How far back from the goal the trajectory's last direction is taken, m: far enough that the
/// direction does not depend on the last few millimetres of the time law.
const DIRECTION_BASE: f64 = 0.05;

/// Distance of C from the goal below which the line of sight is no longer followed, m.
pub const LINE_OF_SIGHT_MIN: f64 = 0.1;

/// The shift of P's reference near the goal; see the module's documentation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArrivalShift {
    goal: Vec2,
    /// The direction of arrival, unit.
    direction: Vec2,
    epsilon: f64,
    blend: f64,
}

impl ArrivalShift {
    /// The shift for `trajectory`; `None` when it never leaves the goal's neighbourhood (no
    /// direction of arrival), or when ε or the blend distance is zero.
    pub fn for_trajectory(trajectory: &Trajectory, epsilon: f64, blend: f64) -> Option<Self> {
        if epsilon <= 0.0 || blend <= 0.0 {
            return None;
        }
        let goal = trajectory.last().position;
        let from = trajectory
            .points()
            .iter()
            .rev()
            .map(|p| p.position)
            .find(|p| (goal - p).norm() >= DIRECTION_BASE)?;
        Some(Self {
            goal,
            direction: (goal - from).normalize(),
            epsilon,
            blend,
        })
    }

    /// The goal C is brought to (the trajectory's last point).
    pub fn goal(&self) -> Vec2 {
        self.goal
    }

    /// Follows the line of sight from C (now) to the goal while C is farther than
    /// [`LINE_OF_SIGHT_MIN`] from it.
    pub fn observe_centre(&mut self, c: Vec2) {
        let to_goal = self.goal - c;
        if to_goal.norm() > LINE_OF_SIGHT_MIN {
            self.direction = to_goal.normalize();
        }
    }

    /// w at a reference position of P.
    pub fn weight(&self, reference: Vec2) -> f64 {
        let x = (1.0 - (reference - self.goal).norm() / self.blend).max(0.0);
        x * x
    }

    /// P's reference shifted: reference + ε·w·u.
    pub fn shift(&self, reference: Vec2) -> Vec2 {
        reference + self.direction * (self.epsilon * self.weight(reference))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use folla_types::TrajectoryPoint;

    fn straight(to_x: f64) -> Trajectory {
        let pts = (0..=20)
            .map(|k| {
                let s = k as f64 / 20.0;
                TrajectoryPoint::new(k as f64, Vec2::new(s * to_x, 1.0), Vec2::new(0.1, 0.0))
            })
            .collect();
        Trajectory::new(pts).unwrap()
    }

    #[test]
    fn the_end_of_the_reference_moves_epsilon_ahead_along_the_arrival() {
        let a = ArrivalShift::for_trajectory(&straight(4.0), 0.25, 1.0).unwrap();
        assert!((a.shift(Vec2::new(4.0, 1.0)) - Vec2::new(4.25, 1.0)).norm() < 1e-12);
        // Half way into the blend: w = 0.25.
        assert!((a.shift(Vec2::new(3.5, 1.0)) - Vec2::new(3.5625, 1.0)).norm() < 1e-12);
    }

    #[test]
    fn the_reference_is_untouched_beyond_the_blend_distance() {
        let a = ArrivalShift::for_trajectory(&straight(4.0), 0.25, 1.0).unwrap();
        for x in [0.0, 1.0, 2.9, 3.0] {
            assert_eq!(a.shift(Vec2::new(x, 1.0)), Vec2::new(x, 1.0));
        }
    }

    #[test]
    fn the_shifted_reference_moves_forward_monotonically() {
        // The shift never makes the reference run backwards along the path.
        let a = ArrivalShift::for_trajectory(&straight(4.0), 0.25, 0.5).unwrap();
        let xs: Vec<f64> = (0..=400)
            .map(|k| a.shift(Vec2::new(k as f64 * 0.01, 1.0)).x)
            .collect();
        assert!(xs.windows(2).all(|w| w[1] >= w[0]));
    }

    #[test]
    fn the_direction_follows_the_line_of_sight_from_c() {
        let mut a = ArrivalShift::for_trajectory(&straight(4.0), 0.25, 1.0).unwrap();
        a.observe_centre(Vec2::new(4.0, 2.0));
        assert!((a.shift(Vec2::new(4.0, 1.0)) - Vec2::new(4.0, 0.75)).norm() < 1e-12);
        // Within LINE_OF_SIGHT_MIN of the goal the last direction is kept.
        a.observe_centre(Vec2::new(4.05, 1.0));
        assert!((a.shift(Vec2::new(4.0, 1.0)) - Vec2::new(4.0, 0.75)).norm() < 1e-12);
    }

    #[test]
    fn a_trajectory_standing_at_the_goal_has_no_shift() {
        let pts = vec![
            TrajectoryPoint::new(0.0, Vec2::new(1.0, 1.0), Vec2::zeros()),
            TrajectoryPoint::new(1.0, Vec2::new(1.01, 1.0), Vec2::zeros()),
        ];
        let t = Trajectory::new(pts).unwrap();
        assert!(ArrivalShift::for_trajectory(&t, 0.25, 1.0).is_none());
        assert!(ArrivalShift::for_trajectory(&straight(4.0), 0.0, 1.0).is_none());
    }
}
