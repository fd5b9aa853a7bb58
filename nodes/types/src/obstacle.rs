//! A tracked obstacle: one pedestrian's virtual box (thesis 4.2.2) with its velocity.

use crate::Vec2;
use serde::{Deserialize, Serialize};
use thiserror::Error;

/// One pedestrian as perception reports it (or as the simulator knows it, for ground truth):
/// the circle enclosing its points, *not* enlarged by the wheelchair radius, and its estimated
/// velocity. Mirrors `folla_msgs/msg/Obstacle`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Obstacle {
    /// Track id, stable while the track lives.
    pub id: u32,
    /// Centre of the enclosing circle, m, `map` frame.
    pub position: Vec2,
    /// Estimated velocity, m/s, `map` frame.
    pub velocity: Vec2,
    /// Radius of the enclosing circle, m.
    pub radius: f64,
}

/// Why an obstacle is unusable.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ObstacleError {
    #[error("obstacle {id}: non-finite position, velocity or radius")]
    NonFinite { id: u32 },
    #[error("obstacle {id}: radius {radius} m is negative")]
    NegativeRadius { id: u32, radius: f64 },
}

impl Obstacle {
    pub fn new(id: u32, position: Vec2, velocity: Vec2, radius: f64) -> Self {
        Self {
            id,
            position,
            velocity,
            radius,
        }
    }

    /// Checks what a message from outside may get wrong: NaN/inf values, a negative radius.
    pub fn validate(&self) -> Result<(), ObstacleError> {
        let finite = self
            .position
            .iter()
            .chain(self.velocity.iter())
            .all(|v| v.is_finite())
            && self.radius.is_finite();
        if !finite {
            return Err(ObstacleError::NonFinite { id: self.id });
        }
        if self.radius < 0.0 {
            return Err(ObstacleError::NegativeRadius {
                id: self.id,
                radius: self.radius,
            });
        }
        Ok(())
    }

    /// Position predicted at constant velocity `dt` seconds ahead (eq. 4.14–4.15).
    pub fn predict(&self, dt: f64) -> Vec2 {
        self.position + self.velocity * dt
    }

    /// The same obstacle moved `dt` seconds ahead at its velocity (eq. 4.15).
    pub fn advanced(&self, dt: f64) -> Self {
        Self {
            position: self.predict(dt),
            ..*self
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn validate_rejects_nan_and_negative_radius() {
        let ok = Obstacle::new(1, Vec2::new(1.0, 2.0), Vec2::zeros(), 0.3);
        assert!(ok.validate().is_ok());
        let nan = Obstacle {
            radius: f64::NAN,
            ..ok
        };
        assert_eq!(nan.validate(), Err(ObstacleError::NonFinite { id: 1 }));
        let neg = Obstacle { radius: -0.1, ..ok };
        assert!(matches!(
            neg.validate(),
            Err(ObstacleError::NegativeRadius { .. })
        ));
    }

    #[test]
    fn predict_moves_at_constant_velocity() {
        let o = Obstacle::new(0, Vec2::new(1.0, 0.0), Vec2::new(0.5, -0.25), 0.3);
        assert_eq!(o.predict(2.0), Vec2::new(2.0, -0.5));
    }
}
