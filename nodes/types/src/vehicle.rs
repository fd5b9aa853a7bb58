//! The wheelchair's geometry (Degonda Twist t4 2x2; values from docs/thesis.md, "Vehicle and
//! sensors").

use serde::{Deserialize, Serialize};

/// Geometry every node agrees on. Each node's parameter struct embeds the fields it needs;
/// `Default` here is the single place those figures are written.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct WheelchairGeometry {
    /// Drive wheel radius R, m.
    pub wheel_radius: f64,
    /// Distance between the drive wheels d, m.
    pub wheel_separation: f64,
    /// Radius of the circle enclosing the wheelchair, centred on the axle midpoint C, m.
    pub radius: f64,
}

impl Default for WheelchairGeometry {
    fn default() -> Self {
        Self {
            wheel_radius: 0.17,
            wheel_separation: 0.56,
            radius: 0.45,
        }
    }
}

impl WheelchairGeometry {
    /// Wheel angular speeds (ω_R, ω_L), rad/s, of a unicycle command (v, ω).
    pub fn wheel_speeds(&self, v: f64, omega: f64) -> (f64, f64) {
        let half = 0.5 * self.wheel_separation;
        (
            (v + half * omega) / self.wheel_radius,
            (v - half * omega) / self.wheel_radius,
        )
    }

    /// Unicycle command (v, ω) of wheel angular speeds (ω_R, ω_L).
    pub fn unicycle(&self, omega_r: f64, omega_l: f64) -> (f64, f64) {
        let v = 0.5 * self.wheel_radius * (omega_r + omega_l);
        let omega = self.wheel_radius * (omega_r - omega_l) / self.wheel_separation;
        (v, omega)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wheel_speeds_round_trip() {
        let g = WheelchairGeometry::default();
        let (r, l) = g.wheel_speeds(0.3, 0.2);
        let (v, w) = g.unicycle(r, l);
        assert!((v - 0.3).abs() < 1e-12 && (w - 0.2).abs() < 1e-12);
        assert!(r > l);
    }
}
