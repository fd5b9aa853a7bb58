//! Wheel-speed constraints (eq. 5.33–5.41) on u = v_P with the headings predicted from the
//! previous solution.

use crate::params::ControllerParams;
use crate::qp::{QpLayout, RowBuilder, RowKind};

/// Ā_i of eq. 5.38: rows give (ω_R, ω_L) as linear functions of (v_Px, v_Py) at heading θ
/// (eq. 5.33).
#[allow(non_snake_case)]
pub fn wheel_matrix(theta: f64, R: f64, d: f64, epsilon: f64) -> [[f64; 2]; 2] {
    let (s, c) = theta.sin_cos();
    let k = 1.0 / (2.0 * R);
    let de = d / epsilon;
    [
        [k * (2.0 * c - de * s), k * (2.0 * s + de * c)], // ω_R
        [k * (2.0 * c + de * s), k * (2.0 * s - de * c)], // ω_L
    ]
}

/// Pushes the 4N wheel rows: `[Ā_i; −Ā_i] u(k+i) ≤ [ω̄_M; −ω̄_m]` with ω̄_m = −ω̄_M (eq. 5.35,
/// 5.39–5.41), with `u(k+i) = (X_{i+1} − X_i)/τ` (X₀ = 0). `headings[i]` is θ̂(k+i|k−1),
/// `headings[0]` the measured heading. Each row is multiplied by τR (the same half-space),
/// so that it reads in metres of wheel rim per step like the position rows: the solution
/// checks use one absolute tolerance.
pub fn push_rows(rows: &mut RowBuilder, l: &QpLayout, params: &ControllerParams, headings: &[f64]) {
    let scale = params.wheel_radius; // τR · (1/τ)
    let w_max = params.wheel_speed_max() * params.tau * params.wheel_radius;
    let inv = scale;
    let mut coefs = Vec::with_capacity(4);
    for (i, &theta) in headings.iter().enumerate().take(l.horizon) {
        let a = wheel_matrix(
            theta,
            params.wheel_radius,
            params.wheel_separation,
            params.epsilon,
        );
        for sign in [1.0, -1.0] {
            for row in &a {
                coefs.clear();
                if i > 0 {
                    coefs.push((l.x(i, 0), -sign * row[0] * inv));
                    coefs.push((l.x(i, 1), -sign * row[1] * inv));
                }
                coefs.push((l.x(i + 1, 0), sign * row[0] * inv));
                coefs.push((l.x(i + 1, 1), sign * row[1] * inv));
                rows.push(RowKind::WheelSpeed { step: i }, &coefs, w_max); // ω̄_M = −ω̄_m
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::feedback_linearization::unicycle_command;
    use folla_types::{Vec2, WheelchairGeometry};

    #[test]
    fn wheel_matrix_matches_geometry() {
        let g = WheelchairGeometry::default();
        for &theta in &[0.0, 0.5, -2.0] {
            let u = Vec2::new(0.3, -0.1);
            let cmd = unicycle_command(theta, 0.25, u);
            let (wr, wl) = g.wheel_speeds(cmd.v, cmd.omega);
            let a = wheel_matrix(theta, g.wheel_radius, g.wheel_separation, 0.25);
            assert!((a[0][0] * u.x + a[0][1] * u.y - wr).abs() < 1e-12);
            assert!((a[1][0] * u.x + a[1][1] * u.y - wl).abs() < 1e-12);
        }
    }
}
