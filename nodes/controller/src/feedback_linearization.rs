//! Feedback linearisation of the unicycle (thesis 4.1.2): the point P at distance ε ahead of
//! the wheel axle moves as a single integrator, `ṗ = u` (eq. 4.7).

use folla_types::{Pose2, Twist2, Vec2};

/// Position of P, `x_P = x_C + ε cos θ`, `y_P = y_C + ε sin θ` (eq. 4.3).
pub fn point_p(pose: &Pose2, epsilon: f64) -> Vec2 {
    pose.position() + pose.heading() * epsilon
}

/// Centre C from P and the heading (eq. 4.3 inverted).
pub fn point_c(p: Vec2, yaw: f64, epsilon: f64) -> Vec2 {
    p - Vec2::new(yaw.cos(), yaw.sin()) * epsilon
}

/// Velocity of P, `v_P = T(θ, ε) [v, ω]ᵀ` (eq. 4.5–4.6).
pub fn velocity_of_p(yaw: f64, epsilon: f64, twist: &Twist2) -> Vec2 {
    let (s, c) = yaw.sin_cos();
    Vec2::new(
        c * twist.v - epsilon * s * twist.omega,
        s * twist.v + epsilon * c * twist.omega,
    )
}

/// Unicycle command of a velocity u of P, `[v, ω]ᵀ = T(θ, ε)⁻¹ u` (eq. 5.30). T is
/// invertible for every θ when ε ≠ 0 (det T = ε).
pub fn unicycle_command(yaw: f64, epsilon: f64, u: Vec2) -> Twist2 {
    let (s, c) = yaw.sin_cos();
    Twist2::new(c * u.x + s * u.y, (c * u.y - s * u.x) / epsilon)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::FRAC_PI_2;

    #[test]
    fn p_is_ahead_of_the_axle() {
        let p = point_p(&Pose2::new(1.0, 2.0, FRAC_PI_2), 0.25);
        assert!((p - Vec2::new(1.0, 2.25)).norm() < 1e-12);
        assert!((point_c(p, FRAC_PI_2, 0.25) - Vec2::new(1.0, 2.0)).norm() < 1e-12);
    }

    #[test]
    fn t_inverse_undoes_t() {
        for &yaw in &[0.0, 0.7, -2.5, 3.1] {
            let tw = Twist2::new(0.4, -0.9);
            let u = velocity_of_p(yaw, 0.25, &tw);
            let back = unicycle_command(yaw, 0.25, u);
            assert!((back.v - tw.v).abs() < 1e-12 && (back.omega - tw.omega).abs() < 1e-12);
        }
        // Hand case: θ = 0, u = (0, 0.25) is a pure rotation ω = u_y / ε = 1 rad/s.
        let c = unicycle_command(0.0, 0.25, Vec2::new(0.0, 0.25));
        assert!(c.v.abs() < 1e-12 && (c.omega - 1.0).abs() < 1e-12);
    }

    #[test]
    fn p_moves_with_u_when_the_unicycle_is_integrated() {
        // Integrate the unicycle at a fine step under the FL command: P follows ṗ = u.
        let eps = 0.25;
        let u = Vec2::new(0.3, 0.2);
        let mut pose = Pose2::new(0.0, 0.0, 0.4);
        let p0 = point_p(&pose, eps);
        let dt = 1e-4;
        for _ in 0..10_000 {
            let cmd = unicycle_command(pose.yaw, eps, u);
            pose.x += cmd.v * pose.yaw.cos() * dt;
            pose.y += cmd.v * pose.yaw.sin() * dt;
            pose.yaw += cmd.omega * dt;
        }
        let p1 = point_p(&pose, eps);
        assert!((p1 - p0 - u).norm() < 1e-3, "{:?}", p1 - p0);
    }
}
