//! Acceleration limits on the chair itself (C), beyond the thesis.
//!
//! The thesis bounds the acceleration of P per axis (eq. 5.51, [`super::velocity_variation`]).
//! That box lets the chair's own linear acceleration reach ā_max·√2, and P's lateral
//! acceleration is ε·ω̇, so a bound that reads 0.3 m/s² on P allows the chair to swing its
//! heading at several rad/s². A passenger feels the chair's v̇ and ω̇, so these rows bound
//! those: for i = 0..N−1
//!
//! `|v(k+i) − v(k+i−1)| ≤ a_max τ` and `|ω(k+i) − ω(k+i−1)| ≤ α_max τ`,
//!
//! with (v, ω) of each input through the inverse of eq. 4.3 at the predicted heading θ̂_i,
//! `v = cos θ̂ u_x + sin θ̂ u_y`, `ε ω = −sin θ̂ u_x + cos θ̂ u_y`, and (v, ω)(k−1) the measured
//! twist of the chair. At i = 0 the heading is the measured one, so the first command, the one
//! sent, keeps both limits exactly; later steps use the headings predicted from the previous
//! solution, as the wheel rows do (eq. 5.38).
//!
//! The rows are hard. Only in an emergency ([`crate::ControllerParams::a_brake`]) does the
//! first acceleration slack Δv_sl (eq. 5.73–5.74) loosen the linear rows on the braking side
//! (those that slow the chair's current direction of travel), up to (a_brake − a_max) τ, and
//! the speed keeps its sign over the horizon: the chair may then brake harder, down to a
//! stop, never speed up, reverse or turn harder.

use crate::params::ControllerParams;
use crate::qp::{QpLayout, RowBuilder, RowKind, SlackScales};
use folla_types::Twist2;

/// `τ·v_i` (`linear`) or `τ·ε·ω_i` as a linear form in the positions X: the coefficients of
/// X_{i+1} and of X_i (`u_i = (X_{i+1} − X_i)/τ`, X₀ = 0).
fn rate_form(theta: f64, linear: bool) -> [f64; 2] {
    let (s, c) = theta.sin_cos();
    if linear {
        [c, s]
    } else {
        [-s, c]
    }
}

/// Adds `k · form_i` of step i to `coefs` (merging entries on the same column).
fn add_form(coefs: &mut Vec<(usize, f64)>, l: &QpLayout, i: usize, form: [f64; 2], k: f64) {
    let mut add = |col: usize, v: f64| match coefs.iter_mut().find(|e| e.0 == col) {
        Some(e) => e.1 += v,
        None => coefs.push((col, v)),
    };
    for (axis, f) in form.into_iter().enumerate() {
        add(l.x(i + 1, axis), k * f);
        if i >= 1 {
            add(l.x(i, axis), -k * f);
        }
    }
}

/// Pushes the 4N rows, each multiplied by τ (the angular ones by τε as well) so that they
/// read in metres like the position rows. `headings[i]` is θ̂(k+i|k−1), `headings[0]` the
/// measured heading; `twist0` is the chair's measured twist; `emergency` gives the braking
/// rows their slack (its bounds: [`emergency_slack_max`]).
pub fn push_rows(
    rows: &mut RowBuilder,
    l: &QpLayout,
    scales: &SlackScales,
    params: &ControllerParams,
    headings: &[f64],
    twist0: Twist2,
    emergency: bool,
) {
    let (tau, eps) = (params.tau, params.epsilon);
    // The row `sign · (v_i − v_{i−1}) ≤ a_max τ` that limits slowing down the current motion.
    let braking_sign = if twist0.v >= 0.0 { -1.0 } else { 1.0 };
    let mut coefs = Vec::with_capacity(7);
    for i in 0..l.horizon.min(headings.len()) {
        for (q, linear) in [(0, true), (1, false)] {
            let (bound, measured) = if linear {
                (params.a_max * tau * tau, tau * twist0.v)
            } else {
                (params.alpha_max * tau * tau * eps, tau * eps * twist0.omega)
            };
            for sign in [1.0, -1.0] {
                rate_change(&mut coefs, l, headings, i, linear, sign);
                if emergency && linear && sign == braking_sign {
                    coefs.push((l.slack_a(q), -tau / scales.a));
                }
                let b = if i == 0 {
                    bound + sign * measured
                } else {
                    bound
                };
                rows.push(
                    RowKind::ChairAcceleration {
                        step: i,
                        angular: !linear,
                    },
                    &coefs,
                    b,
                );
            }
            if emergency && linear {
                // Braking stops at zero: `braking_sign · τ v_i ≤ 0`, so that the harder
                // deceleration the slack allows never turns into accelerating the other way.
                coefs.clear();
                add_form(&mut coefs, l, i, rate_form(headings[i], true), braking_sign);
                rows.push(
                    RowKind::ChairAcceleration {
                        step: i,
                        angular: false,
                    },
                    &coefs,
                    0.0,
                );
            }
        }
    }
}

/// Sets `coefs` to `sign · τ (v_i − v_{i−1})` (`linear`) or `sign · τ ε (ω_i − ω_{i−1})` in X,
/// without the measured twist of i = 0 (it goes to the bound).
fn rate_change(
    coefs: &mut Vec<(usize, f64)>,
    l: &QpLayout,
    headings: &[f64],
    i: usize,
    linear: bool,
    sign: f64,
) {
    coefs.clear();
    add_form(coefs, l, i, rate_form(headings[i], linear), sign);
    if i >= 1 {
        add_form(coefs, l, i - 1, rate_form(headings[i - 1], linear), -sign);
    }
}

/// The coefficients of `τ ε (ω(k+i) − ω(k+i−1))` in X, without the measured ω(k−1) of
/// i = 0 (the angular row of [`push_rows`] with sign +1).
pub fn omega_change(l: &QpLayout, headings: &[f64], i: usize, coefs: &mut Vec<(usize, f64)>) {
    rate_change(coefs, l, headings, i, false, 1.0);
}

/// The largest emergency slack Δv_sl (m/s): (a_brake − a_max) τ.
pub fn emergency_slack_max(params: &ControllerParams) -> f64 {
    (params.a_brake - params.a_max).max(0.0) * params.tau
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::feedback_linearization::{unicycle_command, velocity_of_p};
    use crate::qp::{check_solution, QpLayout};
    use clarabel::algebra::CscMatrix;
    use folla_types::Vec2;

    fn layout(horizon: usize) -> QpLayout {
        QpLayout {
            horizon,
            ped_slots: 0,
            virtual_box_slacks: 0,
            wall_slacks: 0,
        }
    }

    /// Positions X of P for the inputs `u` (X₀ = 0).
    fn positions(u: &[Vec2], tau: f64, n_vars: usize) -> Vec<f64> {
        let mut y = vec![0.0; n_vars];
        let mut x = Vec2::zeros();
        for (i, ui) in u.iter().enumerate() {
            x += ui * tau;
            y[2 * i] = x.x;
            y[2 * i + 1] = x.y;
        }
        y
    }

    /// The rows of [`push_rows`] alone as a QP (zero cost).
    fn rows_qp(
        l: QpLayout,
        params: &ControllerParams,
        headings: &[f64],
        twist0: Twist2,
        emergency: bool,
    ) -> crate::qp::QpData {
        let mut rows = RowBuilder::default();
        let scales = SlackScales::of(params);
        push_rows(&mut rows, &l, &scales, params, headings, twist0, emergency);
        let n = l.n_vars();
        let p = CscMatrix::new(n, n, vec![0; n + 1], vec![], vec![]);
        rows.finish(l, scales, params.tau, p, vec![0.0; n])
    }

    #[test]
    fn rows_hold_exactly_when_the_chair_keeps_within_its_limits() {
        let params = ControllerParams::default();
        let (tau, eps) = (params.tau, params.epsilon);
        let l = layout(3);
        // A chair at 0.2 m/s turning, then accelerating at 0.9 a_max and 0.9 α_max.
        let twist0 = Twist2::new(0.2, 0.1);
        let mut twists = Vec::new();
        let mut tw = twist0;
        for _ in 0..3 {
            tw = Twist2::new(
                tw.v + 0.9 * params.a_max * tau,
                tw.omega + 0.9 * params.alpha_max * tau,
            );
            twists.push(tw);
        }
        let mut theta: f64 = 0.4;
        let mut headings = Vec::new();
        let mut u = Vec::new();
        for tw in &twists {
            headings.push(theta);
            u.push(velocity_of_p(theta, eps, tw)); // eq. 4.3
            theta += tw.omega * tau;
        }
        let qp = rows_qp(l, &params, &headings, twist0, false);
        assert_eq!(qp.b.len(), 12);
        let y = positions(&u, tau, l.n_vars());
        assert!(check_solution(&qp, &y, 1e-12).is_empty());
        // The same inputs back through eq. 5.30 are the twists.
        for (i, tw) in twists.iter().enumerate() {
            let cmd = unicycle_command(headings[i], eps, u[i]);
            assert!((cmd.v - tw.v).abs() < 1e-12 && (cmd.omega - tw.omega).abs() < 1e-12);
        }
    }

    #[test]
    fn a_jump_in_omega_violates_exactly_the_angular_rows() {
        let params = ControllerParams::default();
        let (tau, eps) = (params.tau, params.epsilon);
        let l = layout(2);
        let theta: f64 = -1.0;
        // From (0.3, 0) to (0.3, 0.5): Δω/τ = 2.5 rad/s² > α_max; v unchanged.
        let turning = Twist2::new(0.3, 0.5);
        let headings = [theta, theta + 0.5 * tau];
        let u0 = velocity_of_p(headings[0], eps, &turning);
        let u1 = velocity_of_p(headings[1], eps, &turning);
        let qp = rows_qp(l, &params, &headings, Twist2::new(0.3, 0.0), false);
        let y = positions(&[u0, u1], tau, l.n_vars());
        let v = check_solution(&qp, &y, 1e-12);
        assert_eq!(v.len(), 1, "{v:?}");
        assert_eq!(
            v[0].kind,
            RowKind::ChairAcceleration {
                step: 0,
                angular: true
            }
        );
        let excess = (0.5 - params.alpha_max * tau) * tau * eps;
        assert!((v[0].excess - excess).abs() < 1e-12);
    }

    #[test]
    fn the_emergency_rows_brake_harder_down_to_a_stop_only() {
        let params = ControllerParams::default();
        let tau = params.tau;
        let l = layout(3);
        let theta: f64 = 0.3;
        let e = Vec2::new(theta.cos(), theta.sin());
        let headings = [theta; 3];
        let twist0 = Twist2::new(0.15, 0.0);
        let plain = rows_qp(l, &params, &headings, twist0, false);
        let emergency = rows_qp(l, &params, &headings, twist0, true);
        assert_eq!(emergency.b.len(), plain.b.len() + 3);
        let slack = |y: &mut Vec<f64>, dv: f64| y[l.slack_a(0)] = dv * SlackScales::of(&params).a;
        // 0.15 → 0.03 → 0 → 0 m/s: 0.6 m/s² at the first step, then a stop.
        let mut y = positions(&[e * 0.03, Vec2::zeros(), Vec2::zeros()], tau, l.n_vars());
        slack(&mut y, 0.06);
        assert!(!check_solution(&plain, &y, 1e-9).is_empty());
        assert!(check_solution(&emergency, &y, 1e-9).is_empty());
        // 0.15 → 0.03 → −0.09: braking on into reversing at 0.6 m/s² is refused.
        let mut y = positions(&[e * 0.03, e * -0.09, e * -0.09], tau, l.n_vars());
        slack(&mut y, 0.06);
        assert!(!check_solution(&emergency, &y, 1e-9).is_empty());
    }
}
