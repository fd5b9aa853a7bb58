//! Constraint families of the QP, one file each: wheel speeds (5.2.3), velocity variation
//! (5.2.4 as reconstructed, 5.3.2) or, beyond the thesis, the chair's own accelerations,
//! pedestrians (5.2.5, 5.3.3, Algorithm 2) and walls (beyond the thesis).

pub mod chair_acceleration;
pub mod pedestrian;
pub mod velocity_variation;
pub mod walls;
pub mod wheel_speed;

use crate::collision_cone::HalfPlane;

/// A half-plane on the wheelchair centre C at one horizon step, `h · C ≤ l − Δl (1 − u_sl)`
/// (eq. 5.79); walls have Δl = 0 and no slack.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PositionConstraint {
    pub plane: HalfPlane,
    /// Personal-space margin Δl, m (eq. 5.80; |h| = 1).
    pub delta_l: f64,
}
