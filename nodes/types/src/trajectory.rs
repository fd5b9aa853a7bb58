//! A time-stamped reference trajectory: what the planner's time law (thesis 3.2) produces and
//! the controller tracks. Mirrors `nav_msgs/Path` on `/plan`, where each pose's stamp is `t`.

use crate::Vec2;
use serde::{Deserialize, Serialize};
use thiserror::Error;

/// One sample of the time law: where the wheelchair's point P must be at time `t`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TrajectoryPoint {
    /// Absolute time, s (the clock the nodes share: sim time or wall time).
    pub t: f64,
    /// Reference position, m, `map` frame.
    pub position: Vec2,
    /// Reference velocity, m/s (derivative of the time law).
    pub velocity: Vec2,
}

impl TrajectoryPoint {
    pub fn new(t: f64, position: Vec2, velocity: Vec2) -> Self {
        Self {
            t,
            position,
            velocity,
        }
    }
}

/// Why a sequence of points is not a trajectory.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum TrajectoryError {
    #[error("trajectory is empty")]
    Empty,
    #[error("trajectory point {index} has a non-finite time, position or velocity")]
    NonFinite { index: usize },
    #[error("trajectory stamps do not increase at point {index} ({prev} s then {next} s)")]
    NonIncreasing { index: usize, prev: f64, next: f64 },
}

/// A validated trajectory: non-empty, finite, strictly increasing stamps.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Trajectory {
    points: Vec<TrajectoryPoint>,
}

impl Trajectory {
    pub fn new(points: Vec<TrajectoryPoint>) -> Result<Self, TrajectoryError> {
        if points.is_empty() {
            return Err(TrajectoryError::Empty);
        }
        for (i, p) in points.iter().enumerate() {
            let finite = p.t.is_finite()
                && p.position
                    .iter()
                    .chain(p.velocity.iter())
                    .all(|v| v.is_finite());
            if !finite {
                return Err(TrajectoryError::NonFinite { index: i });
            }
            if i > 0 && points[i - 1].t >= p.t {
                return Err(TrajectoryError::NonIncreasing {
                    index: i,
                    prev: points[i - 1].t,
                    next: p.t,
                });
            }
        }
        Ok(Self { points })
    }

    pub fn points(&self) -> &[TrajectoryPoint] {
        &self.points
    }

    pub fn start_time(&self) -> f64 {
        self.points[0].t
    }

    pub fn end_time(&self) -> f64 {
        self.points[self.points.len() - 1].t
    }

    pub fn first(&self) -> &TrajectoryPoint {
        &self.points[0]
    }

    pub fn last(&self) -> &TrajectoryPoint {
        &self.points[self.points.len() - 1]
    }

    /// The reference at time `t`: linear interpolation between samples, held at the ends
    /// (before the start the first point, after the end the last point with zero velocity).
    pub fn sample(&self, t: f64) -> TrajectoryPoint {
        let pts = &self.points;
        if t <= pts[0].t {
            return TrajectoryPoint { t, ..pts[0] };
        }
        let last = pts[pts.len() - 1];
        if t >= last.t {
            return TrajectoryPoint {
                t,
                position: last.position,
                velocity: Vec2::zeros(),
            };
        }
        // First index whose stamp is > t; stamps strictly increase, so 1 <= i < len.
        let i = pts.partition_point(|p| p.t <= t);
        let (a, b) = (&pts[i - 1], &pts[i]);
        let s = (t - a.t) / (b.t - a.t);
        TrajectoryPoint {
            t,
            position: a.position + (b.position - a.position) * s,
            velocity: a.velocity + (b.velocity - a.velocity) * s,
        }
    }

    /// Length of the polyline through the samples, m.
    pub fn length(&self) -> f64 {
        self.points
            .windows(2)
            .map(|w| (w[1].position - w[0].position).norm())
            .sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn p(t: f64, x: f64) -> TrajectoryPoint {
        TrajectoryPoint::new(t, Vec2::new(x, 0.0), Vec2::new(1.0, 0.0))
    }

    #[test]
    fn rejects_non_increasing_and_non_finite() {
        assert_eq!(Trajectory::new(vec![]), Err(TrajectoryError::Empty));
        let e = Trajectory::new(vec![p(0.0, 0.0), p(0.0, 1.0)]).unwrap_err();
        assert!(matches!(e, TrajectoryError::NonIncreasing { index: 1, .. }));
        let e = Trajectory::new(vec![p(0.0, 0.0), p(f64::NAN, 1.0)]).unwrap_err();
        assert_eq!(e, TrajectoryError::NonFinite { index: 1 });
    }

    #[test]
    fn sample_interpolates_and_holds_ends() {
        let tr = Trajectory::new(vec![p(1.0, 0.0), p(2.0, 1.0), p(3.0, 3.0)]).unwrap();
        assert!((tr.sample(2.5).position.x - 2.0).abs() < 1e-12);
        assert_eq!(tr.sample(0.0).position.x, 0.0);
        let end = tr.sample(10.0);
        assert_eq!(end.position.x, 3.0);
        assert_eq!(end.velocity, Vec2::zeros());
        assert!((tr.length() - 3.0).abs() < 1e-12);
    }
}
