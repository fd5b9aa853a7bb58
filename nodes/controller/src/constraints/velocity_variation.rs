//! Velocity-variation (acceleration) constraints, section 5.2.4 as THESIS-NOTES reconstructs
//! it, softened by the two slacks of eq. 5.73–5.74.
//!
//! For i = 0..N−1 and each axis a: `u_a(k+i) − u_a(k+i−1) − Δv_sl,a ≤ Δv_max` and
//! `u_a(k+i−1) − u_a(k+i) − Δv_sl,a ≤ Δv_max`, with `u(k−1) = v₀` the measured velocity of P
//! (eq. 5.51: `A_ΔV 𝒰 ≤ ΔV + A_var v₀`).
//!
//! Deviation from the thesis: eq. 5.73's second and fourth rows add `+Δv_sl`, which would
//! *tighten* the bound as the slack grows; the slack must loosen both directions, so it enters
//! every row with `−Δv_sl` (matching the `−1` entries of A_Δsl in eq. 5.77).

use crate::params::ControllerParams;
use crate::qp::QpData;
use folla_types::Vec2;

/// Fills the 4N velocity-variation rows.
pub fn fill(qp: &mut QpData, params: &ControllerParams, v0: Vec2) {
    let l = qp.layout;
    let dv = params.delta_v_max();
    let r0 = l.velocity_rows().start;
    for i in 0..l.horizon {
        for axis in 0..2 {
            let up = r0 + 4 * i + 2 * axis;
            let down = up + 1;
            qp.a[(up, l.u(i, axis))] = 1.0;
            qp.a[(down, l.u(i, axis))] = -1.0;
            qp.a[(up, l.slack_a(axis))] = -1.0; // A_Δsl (eq. 5.77)
            qp.a[(down, l.slack_a(axis))] = -1.0;
            if i > 0 {
                qp.a[(up, l.u(i - 1, axis))] = -1.0;
                qp.a[(down, l.u(i - 1, axis))] = 1.0;
                qp.b[up] = dv;
                qp.b[down] = dv;
            } else {
                // A_var v₀ (eq. 5.51)
                qp.b[up] = dv + v0[axis];
                qp.b[down] = dv - v0[axis];
            }
        }
    }
}

/// Fills the slack-bound rows (eq. 5.91–5.94): `0 ≤ u_sl_p ≤ 1`, `0 ≤ Δv_sl ≤ Δv_sl,max`.
pub fn fill_slack_bounds(qp: &mut QpData, params: &ControllerParams) {
    let l = qp.layout;
    let s0 = l.slack_rows().start;
    for j in 0..l.ped_slots {
        qp.a[(s0 + 2 * j, l.slack_p(j))] = 1.0;
        qp.b[s0 + 2 * j] = 1.0;
        qp.a[(s0 + 2 * j + 1, l.slack_p(j))] = -1.0;
        qp.b[s0 + 2 * j + 1] = 0.0;
    }
    for axis in 0..2 {
        let r = s0 + 2 * l.ped_slots + 2 * axis;
        qp.a[(r, l.slack_a(axis))] = 1.0;
        qp.b[r] = params.delta_v_sl_max(); // eq. 5.75
        qp.a[(r + 1, l.slack_a(axis))] = -1.0;
        qp.b[r + 1] = 0.0;
    }
}
