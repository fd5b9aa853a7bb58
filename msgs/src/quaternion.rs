//! Quaternion ⇄ yaw for planar motion (rotation about z only).

use crate::geometry_msgs::Quaternion;

/// The quaternion of a rotation by `yaw` rad about z: `(0, 0, sin(yaw/2), cos(yaw/2))`.
pub fn from_yaw(yaw: f64) -> Quaternion {
    let half = 0.5 * yaw;
    Quaternion {
        x: 0.0,
        y: 0.0,
        z: half.sin(),
        w: half.cos(),
    }
}

/// The yaw (rotation about z, in `(-π, π]`) of any quaternion, normalised or not:
/// `atan2(2(wz + xy), 1 − 2(y² + z²))` scaled by the squared norm. The zero quaternion gives 0.
pub fn to_yaw(q: &Quaternion) -> f64 {
    let n2 = q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w;
    if n2 == 0.0 || !n2.is_finite() {
        return 0.0;
    }
    let siny_cosp = 2.0 * (q.w * q.z + q.x * q.y);
    let cosy_cosp = n2 - 2.0 * (q.y * q.y + q.z * q.z);
    let yaw = siny_cosp.atan2(cosy_cosp);
    // atan2 returns -π for (−0, negative); report the boundary as +π.
    if yaw == -std::f64::consts::PI {
        std::f64::consts::PI
    } else {
        yaw
    }
}

impl Quaternion {
    /// The rotation by `yaw` rad about z (see [`from_yaw`]).
    pub fn from_yaw(yaw: f64) -> Self {
        from_yaw(yaw)
    }

    /// The yaw of this rotation in `(-π, π]` (see [`to_yaw`]).
    pub fn yaw(&self) -> f64 {
        to_yaw(self)
    }
}

impl crate::geometry_msgs::Pose {
    /// A planar pose: position `(x, y, 0)`, rotation `yaw` about z.
    pub fn from_xy_yaw(x: f64, y: f64, yaw: f64) -> Self {
        Self {
            position: crate::geometry_msgs::Point::new(x, y, 0.0),
            orientation: from_yaw(yaw),
        }
    }
}
