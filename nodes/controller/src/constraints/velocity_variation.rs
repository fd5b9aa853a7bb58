//! Velocity-variation (acceleration) constraints, section 5.2.4 as docs/thesis.md reconstructs
//! it, softened by the two slacks of eq. 5.73–5.74. Used with
//! `acceleration_limits: point_p`; the default bounds the chair's own accelerations instead
//! ([`super::chair_acceleration`]).
//!
//! For i = 0..N−1 and each axis a: `u_a(k+i) − u_a(k+i−1) − Δv_sl,a ≤ Δv_max` and
//! `u_a(k+i−1) − u_a(k+i) − Δv_sl,a ≤ Δv_max`, with `u(k−1) = v₀` the measured velocity of P
//! (eq. 5.51: `A_ΔV 𝒰 ≤ ΔV + A_var v₀`).
//!
//! Deviation from the thesis: eq. 5.73's second and fourth rows add `+Δv_sl`, which would
//! *tighten* the bound as the slack grows; the slack must loosen both directions, so it enters
//! every row with `−Δv_sl` (matching the `−1` entries of A_Δsl in eq. 5.77).

use crate::params::ControllerParams;
use crate::qp::{QpLayout, RowBuilder, RowKind, SlackScales};
use folla_types::Vec2;

/// Pushes the 4N velocity-variation rows, with `u(k+i) − u(k+i−1) = (X_{i+1} − 2X_i +
/// X_{i−1})/τ` (X₀ = 0; for i = 0, `X₁/τ − v₀`) and `Δv_sl = w_a / k_a`. Each row is
/// multiplied by τ (the same half-space) so that it reads in metres like the position rows.
pub fn push_rows(
    rows: &mut RowBuilder,
    l: &QpLayout,
    scales: &SlackScales,
    params: &ControllerParams,
    v0: Vec2,
) {
    let tau = params.tau;
    let dv = params.delta_v_max() * tau;
    let inv = 1.0;
    let mut coefs = Vec::with_capacity(4);
    for i in 0..l.horizon {
        for axis in 0..2 {
            for sign in [1.0, -1.0] {
                coefs.clear();
                if i >= 2 {
                    coefs.push((l.x(i - 1, axis), sign * inv));
                }
                if i >= 1 {
                    coefs.push((l.x(i, axis), -2.0 * sign * inv));
                }
                coefs.push((l.x(i + 1, axis), sign * inv));
                if params.a_sl_max > 0.0 {
                    coefs.push((l.slack_a(axis), -tau / scales.a)); // A_Δsl (eq. 5.77)
                }
                // A_var v₀ (eq. 5.51) at i = 0; for i = 1 the −X₀ term vanishes.
                let b = if i == 0 {
                    dv + sign * tau * v0[axis]
                } else {
                    dv
                };
                rows.push(RowKind::VelocityVariation { step: i, axis }, &coefs, b);
            }
        }
    }
}

/// Pushes the slack-bound rows (eq. 5.91–5.94) in the scaled variables: `0 ≤ u_sl_p ≤ 1`,
/// `σ ≥ 0` (pedestrian and wall rows), and `0 ≤ Δv_sl ≤ max` for the acceleration slacks in
/// `accel_slack_max` (axis, max in m/s). An acceleration slack in no row (hard acceleration
/// rows) is left out: its cost alone keeps it at 0, and its bounds would be an equality,
/// which an interior-point method has no interior for.
pub fn push_slack_bounds(
    rows: &mut RowBuilder,
    l: &QpLayout,
    scales: &SlackScales,
    accel_slack_max: &[(usize, f64)],
) {
    for j in 0..l.ped_slots {
        rows.push(RowKind::SlackBound, &[(l.slack_p(j), 1.0)], scales.p);
        rows.push(RowKind::SlackBound, &[(l.slack_p(j), -1.0)], 0.0);
    }
    for k in 0..l.soft_row_slacks() {
        rows.push(RowKind::SlackBound, &[(l.slack_c(k), -1.0)], 0.0);
    }
    for &(axis, max) in accel_slack_max {
        let c = l.slack_a(axis);
        rows.push(RowKind::SlackBound, &[(c, 1.0)], scales.a * max); // eq. 5.75
        rows.push(RowKind::SlackBound, &[(c, -1.0)], 0.0);
    }
}
