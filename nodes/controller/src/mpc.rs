//! The MPC problem of chapter 5: the condensed prediction (eq. 5.19–5.22) and cost (eq. 5.16,
//! 5.23–5.26), the same cost in the positions of P that the solver uses (eq. 5.68–5.71 with
//! the change of variables of [`crate::qp`]), the prediction from the previous solution (eq.
//! 5.58–5.61) and the assembly of all constraint rows into one [`QpData`].
//!
//! The condensed matrices 𝒜, ℬ, 𝒬, ℛ are not used to build the QP; they are the thesis's
//! form, against which the tests check the positions form (same objective, same inputs).

use crate::constraints::PositionConstraint;
use crate::constraints::{
    chair_acceleration, pedestrian::PedestrianConstraints, velocity_variation, wheel_speed,
};
use crate::feedback_linearization::{point_c, unicycle_command};
use crate::params::{AccelerationLimits, ControllerParams};
use crate::qp::{QpData, QpLayout, RowBuilder, RowKind, SlackScales};
use clarabel::algebra::CscMatrix;
use folla_types::{Pose2, Twist2, Vec2};
use nalgebra::{DMatrix, DVector};

/// 𝒜 (2N × 2) and ℬ (2N × 2N) of eq. 5.20 for A = I, B = τ I (eq. 5.15).
#[allow(non_snake_case)]
pub fn prediction_matrices(horizon: usize, tau: f64) -> (DMatrix<f64>, DMatrix<f64>) {
    let A = DMatrix::<f64>::identity(2, 2);
    let B = DMatrix::<f64>::identity(2, 2) * tau;
    let mut cal_a = DMatrix::zeros(2 * horizon, 2);
    let mut cal_b = DMatrix::zeros(2 * horizon, 2 * horizon);
    let mut a_pow = A.clone(); // A^i
    for i in 0..horizon {
        cal_a.view_mut((2 * i, 0), (2, 2)).copy_from(&a_pow);
        // Row block i (state k+i+1): A^{i−j} B in column block j ≤ i (eq. 5.19).
        let mut p = B.clone();
        for j in (0..=i).rev() {
            cal_b.view_mut((2 * i, 2 * j), (2, 2)).copy_from(&p);
            p = &A * p;
        }
        a_pow = &A * a_pow;
    }
    (cal_a, cal_b)
}

/// 𝒬 = blkdiag(Q, …, Q, S) and ℛ = blkdiag(R, …, R) (eq. 5.24) with Q = qI, R = rI, S = sI.
#[allow(non_snake_case)]
pub fn weight_matrices(params: &ControllerParams) -> (DMatrix<f64>, DMatrix<f64>) {
    let n = params.horizon;
    let mut Q = DMatrix::zeros(2 * n, 2 * n);
    for i in 0..2 * n {
        Q[(i, i)] = if i >= 2 * (n - 1) { params.s } else { params.q };
    }
    let R = DMatrix::identity(2 * n, 2 * n) * params.r;
    (Q, R)
}

/// Clarabel's P = ∇²J in the positions (module doc of [`crate::qp`]), upper triangle.
///
/// With `u(k+i) = (X_{i+1} − X_i)/τ`, `J = Σ_i w_i‖X_i − (ξ_ref,i − ξ)‖² + r Σ_i ‖u(k+i) −
/// u_ref,i‖² + …` (eq. 5.16, w_i = q for i < N and s for i = N, eq. 5.24) has the
/// block-tridiagonal Hessian `2 𝒬 + 2 Tᵀℛ T`: diagonal `2 w_i + 2r/τ² (2 for i < N, 1 for
/// i = N)`, next-step coupling `−2r/τ²`. The slack diagonals are `2 s_p / k_p²` and `2 s_a /
/// k_a²` ([`SlackScales`]); the σ of pedestrian and wall rows have a linear cost only.
pub fn position_hessian(layout: &QpLayout, params: &ControllerParams) -> CscMatrix<f64> {
    let n = layout.horizon;
    let nv = layout.n_vars();
    let rt = 2.0 * params.r / (params.tau * params.tau);
    let mut colptr = Vec::with_capacity(nv + 1);
    let mut rowval = Vec::with_capacity(3 * nv);
    let mut nzval = Vec::with_capacity(3 * nv);
    colptr.push(0);
    for step in 1..=n {
        let w = if step == n { params.s } else { params.q };
        let uses = if step == n { 1.0 } else { 2.0 };
        for axis in 0..2 {
            if step >= 2 {
                rowval.push(layout.x(step - 1, axis));
                nzval.push(-rt);
            }
            rowval.push(layout.x(step, axis));
            nzval.push(2.0 * w + uses * rt);
            colptr.push(rowval.len());
        }
    }
    let k = SlackScales::of(params);
    for c in 2 * n..nv {
        if c < layout.slack_c(0) {
            rowval.push(c);
            nzval.push(2.0 * params.s_p / (k.p * k.p)); // s_p u_sl² = (s_p / k_p²) w_p²
        } else if c >= layout.slack_a(0) {
            rowval.push(c);
            nzval.push(2.0 * params.s_a / (k.a * k.a));
        }
        colptr.push(rowval.len());
    }
    CscMatrix::new(nv, nv, colptr, rowval, nzval)
}

/// Beyond the thesis: the steering cost `s_ω Σ_{i=0}^{N−1} (ω(k+i) − ω(k+i−1))²`, ω of each
/// input at its predicted heading and ω(k−1) the measured one (as in
/// [`chair_acceleration`]), added to P (upper triangle) and q. Each term is `(aᵀX − c)²`
/// with `a` the coefficients of `ω_i − ω_{i−1}`: `2 s_ω a aᵀ` on P, `−2 s_ω c a` on q. It
/// couples x and y of three consecutive steps, so P's band widens from 2 to 5.
fn add_steering_cost(
    p: CscMatrix<f64>,
    q: &mut [f64],
    layout: &QpLayout,
    params: &ControllerParams,
    inputs: &MpcInputs<'_>,
) -> CscMatrix<f64> {
    let scale = 1.0 / (params.epsilon * params.tau);
    let mut upper: std::collections::BTreeMap<(usize, usize), f64> =
        std::collections::BTreeMap::new();
    for c in 0..p.n {
        for k in p.colptr[c]..p.colptr[c + 1] {
            upper.insert((c, p.rowval[k]), p.nzval[k]);
        }
    }
    let mut coefs = Vec::with_capacity(6);
    let theta = &inputs.prediction.theta;
    for i in 0..layout.horizon.min(theta.len()) {
        chair_acceleration::omega_change(layout, theta, i, &mut coefs);
        let c = if i == 0 { inputs.twist0.omega } else { 0.0 };
        for &(ca, va) in &coefs {
            q[ca] -= 2.0 * params.s_omega * c * va * scale;
            for &(cb, vb) in &coefs {
                if cb <= ca {
                    // (column, row) with row ≤ column: the upper triangle.
                    *upper.entry((ca, cb)).or_insert(0.0) +=
                        2.0 * params.s_omega * va * vb * scale * scale;
                }
            }
        }
    }
    let n = p.n;
    let mut colptr = vec![0usize; n + 1];
    let (mut rowval, mut nzval) = (
        Vec::with_capacity(upper.len()),
        Vec::with_capacity(upper.len()),
    );
    for (&(c, r), &v) in &upper {
        colptr[c + 1] += 1;
        rowval.push(r);
        nzval.push(v);
    }
    for c in 0..n {
        colptr[c + 1] += colptr[c];
    }
    CscMatrix::new(n, n, colptr, rowval, nzval)
}

/// Clarabel's q: the gradient of J at y = 0. From `w_i‖X_i − e_i‖²` with `e_i = ξ_ref,i −
/// ξ`: `−2 w_i e_i`; from `r‖(X_{i+1} − X_i)/τ − u_ref,i‖²`: `−2r u_ref,i/τ` on X_{i+1} and
/// `+2r u_ref,i/τ` on X_i; σ: `s_c / k_c` (pedestrian rows), `s_w / k_w` (wall rows).
pub fn position_gradient(
    layout: &QpLayout,
    params: &ControllerParams,
    xi: Vec2,
    xi_ref: &DVector<f64>,
    u_ref: &DVector<f64>,
) -> Vec<f64> {
    let n = layout.horizon;
    let mut q = vec![0.0; layout.n_vars()];
    let ru = 2.0 * params.r / params.tau;
    for step in 1..=n {
        let w = if step == n { params.s } else { params.q };
        for axis in 0..2 {
            let e = xi_ref[2 * (step - 1) + axis] - xi[axis];
            q[layout.x(step, axis)] -= 2.0 * w * e;
            // u(k+step−1) = (X_step − X_{step−1}) / τ
            q[layout.x(step, axis)] -= ru * u_ref[2 * (step - 1) + axis];
            if step < n {
                q[layout.x(step, axis)] += ru * u_ref[2 * step + axis];
            }
        }
    }
    let k = SlackScales::of(params);
    for c in 0..layout.virtual_box_slacks {
        q[layout.slack_c(c)] = params.s_c / k.c; // s_c σ = (s_c / k_c) t_c
    }
    for w in 0..layout.wall_slacks {
        q[layout.slack_w(w)] = params.s_w / k.w; // s_w σ = (s_w / k_w) t_w
    }
    q
}

/// The previous optimal sequence shifted by one step, its last input repeated (eq. 5.59–5.61).
pub fn shift_solution(prev: &[Vec2]) -> Vec<Vec2> {
    if prev.is_empty() {
        return Vec::new();
    }
    let mut out: Vec<Vec2> = prev[1..].to_vec();
    out.push(prev[prev.len() - 1]);
    out
}

/// The predicted motion along the horizon, index i = 0..=N (0 = now).
#[derive(Debug, Clone, PartialEq)]
pub struct Prediction {
    /// Inputs u(k+i) used, i = 0..N−1.
    pub u: Vec<Vec2>,
    /// Point P, eq. 5.58 (from the measured ξ(k)).
    pub p: Vec<Vec2>,
    /// Heading θ̂(k+i|k−1), integrated with ω of eq. 5.30.
    pub theta: Vec<f64>,
    /// Centre C = P − ε (cos θ̂, sin θ̂) (eq. 4.3).
    pub c: Vec<Vec2>,
    /// Velocity of C, v (cos θ̂, sin θ̂), with v of eq. 5.30.
    pub v_c: Vec<Vec2>,
}

/// Predicts P, θ and C over the horizon from the current pose under the inputs `u`
/// (Algorithm 2's *prediction*).
///
/// Deviation from the thesis: eq. 5.58 starts from ξ(k−1) with 𝒰(k−1); we start from the
/// measured ξ(k) with the shifted sequence (5.61), which is the same prediction corrected by
/// the latest measurement.
pub fn predict(pose: &Pose2, u: &[Vec2], params: &ControllerParams) -> Prediction {
    let n = u.len();
    let eps = params.epsilon;
    let mut p = Vec::with_capacity(n + 1);
    let mut theta = Vec::with_capacity(n + 1);
    let mut c = Vec::with_capacity(n + 1);
    let mut v_c = Vec::with_capacity(n + 1);
    let mut pi = crate::feedback_linearization::point_p(pose, eps);
    let mut th = pose.yaw;
    for i in 0..=n {
        p.push(pi);
        theta.push(th);
        c.push(point_c(pi, th, eps));
        let ui = u[i.min(n.saturating_sub(1))];
        let cmd = unicycle_command(th, eps, ui);
        v_c.push(Vec2::new(th.cos(), th.sin()) * cmd.v);
        if i < n {
            pi += ui * params.tau; // eq. 4.9
            th += cmd.omega * params.tau;
        }
    }
    Prediction {
        u: u.to_vec(),
        p,
        theta,
        c,
        v_c,
    }
}

/// Everything the QP of one tick depends on.
#[derive(Debug, Clone)]
pub struct MpcInputs<'a> {
    /// ξ(k), position of P now.
    pub xi: Vec2,
    /// v₀ = u(k−1), measured velocity of P.
    pub v0: Vec2,
    /// The chair's measured twist (the chair's acceleration rows start from it).
    pub twist0: Twist2,
    /// The emergency QP: the chair may brake at up to `a_brake`
    /// ([`crate::ControllerParams::a_brake`]).
    pub emergency: bool,
    /// Reference Ξ_ref: P positions at k+1..k+N, stacked (2N).
    pub xi_ref: DVector<f64>,
    /// Reference inputs u_ref(k..k+N−1) (trajectory velocity), stacked (2N); zero for the
    /// thesis cost.
    pub u_ref: DVector<f64>,
    /// Prediction from the previous solution.
    pub prediction: &'a Prediction,
    /// Pedestrian constraints in slot order (len = layout.ped_slots).
    pub pedestrians: &'a [PedestrianConstraints],
    /// Wall constraints per step i = 1..N (index i−1), the first `wall_constraints_per_step`
    /// of each used.
    pub walls: &'a [Vec<PositionConstraint>],
}

/// The coefficients and bound of a position row on C at step i,
/// `h·C_i ≤ l − Δl (1 − u_sl) + σ` with `C_i = ξ + X_i − ε e(θ̂_i)` (eq. 5.63–5.66, 5.79,
/// 5.88–5.89), i.e. `h·X_i − Δl u_sl − σ ≤ l − Δl − h·ξ + ε h·e(θ̂_i)`, the slacks in their
/// scaled variables. `personal_space`: the pedestrian slot j of u_sl (walls: none); `soft`:
/// the column and scale of this row's σ (soft r_c when `s_c > 0`, soft walls when `s_w > 0`).
///
/// Deviation from the thesis: the thesis constrains ξ = P while computing the lines for the
/// centre; here the row constrains the centre itself using the predicted heading, so that the
/// distance C ↔ pedestrian (what r_c protects) is what the QP bounds.
#[allow(clippy::too_many_arguments)]
fn position_row(
    layout: &QpLayout,
    scales: &SlackScales,
    step: usize,
    pc: &PositionConstraint,
    personal_space: Option<usize>,
    soft: Option<(usize, f64)>,
    inputs: &MpcInputs<'_>,
    epsilon: f64,
    coefs: &mut Vec<(usize, f64)>,
) -> f64 {
    let h = pc.plane.h;
    coefs.clear();
    coefs.push((layout.x(step, 0), h.x));
    coefs.push((layout.x(step, 1), h.y));
    if let Some(j) = personal_space {
        if pc.delta_l != 0.0 {
            coefs.push((layout.slack_p(j), -pc.delta_l / scales.p)); // E^(j) (eq. 5.81)
        }
    }
    if let Some((col, k)) = soft {
        // Deviation from the thesis: soft r_c (and, beyond it, soft walls). The hard part
        // `h·C ≤ l` of eq. 5.79 (or a wall's half-plane) gets its own σ ≥ 0 at the exact
        // linear penalty s_c σ (s_w σ for walls; ControllerParams::s_c, s_w), so neither a
        // pedestrian nor a wall makes the QP infeasible; where the hard QP is feasible
        // (multipliers below s_c, s_w) the optimum is unchanged and σ = 0.
        coefs.push((col, -1.0 / k));
    }
    let th = inputs.prediction.theta[step];
    let heading = Vec2::new(th.cos(), th.sin());
    // L̄_obs (eq. 5.86): the personal-space margin moves to the right-hand side.
    pc.plane.l - pc.delta_l - h.dot(&inputs.xi) + epsilon * h.dot(&heading)
}

/// Assembles the QP of one tick (all rows rebuilt; `rows` is scratch).
pub fn assemble(
    layout: QpLayout,
    params: &ControllerParams,
    inputs: &MpcInputs<'_>,
    rows: &mut RowBuilder,
) -> QpData {
    let scales = SlackScales::of(params);
    rows.clear();
    wheel_speed::push_rows(rows, &layout, params, &inputs.prediction.theta);
    let accel_slack_max: Vec<(usize, f64)> = match params.acceleration_limits {
        AccelerationLimits::Chair => {
            chair_acceleration::push_rows(
                rows,
                &layout,
                &scales,
                params,
                &inputs.prediction.theta,
                inputs.twist0,
                inputs.emergency,
            );
            let max = chair_acceleration::emergency_slack_max(params);
            if inputs.emergency {
                vec![(0, max)]
            } else {
                Vec::new()
            }
        }
        AccelerationLimits::PointP => {
            velocity_variation::push_rows(rows, &layout, &scales, params, inputs.v0);
            let max = params.delta_v_sl_max();
            if max > 0.0 {
                vec![(0, max), (1, max)]
            } else {
                Vec::new()
            }
        }
    };
    velocity_variation::push_slack_bounds(rows, &layout, &scales, &accel_slack_max);
    let mut coefs = Vec::with_capacity(4);
    let mut vb = 0; // σ of the next pedestrian row
    for (slot, ped) in inputs.pedestrians.iter().enumerate().take(layout.ped_slots) {
        for (k, step) in ped.steps.iter().enumerate() {
            if let Some(pc) = step {
                let soft = (vb < layout.virtual_box_slacks).then(|| (layout.slack_c(vb), scales.c));
                vb += 1;
                let b = position_row(
                    &layout,
                    &scales,
                    k + 1,
                    pc,
                    Some(slot),
                    soft,
                    inputs,
                    params.epsilon,
                    &mut coefs,
                );
                rows.push(RowKind::Pedestrian { slot, step: k + 1 }, &coefs, b);
            }
        }
    }
    let mut ws = 0; // σ of the next wall row
    for (k, walls) in inputs.walls.iter().enumerate().take(layout.horizon) {
        for pc in walls.iter().take(params.wall_constraints_per_step) {
            let soft = (ws < layout.wall_slacks).then(|| (layout.slack_w(ws), scales.w));
            ws += 1;
            let b = position_row(
                &layout,
                &scales,
                k + 1,
                pc,
                None,
                soft,
                inputs,
                params.epsilon,
                &mut coefs,
            );
            rows.push(RowKind::Wall { step: k + 1 }, &coefs, b);
        }
    }
    let mut p = position_hessian(&layout, params);
    let mut q = position_gradient(&layout, params, inputs.xi, &inputs.xi_ref, &inputs.u_ref);
    if params.s_omega > 0.0 && params.acceleration_limits == AccelerationLimits::Chair {
        p = add_steering_cost(p, &mut q, &layout, params, inputs);
    }
    let mut qp = rows.finish(layout, scales, params.tau, p, q);
    qp.pedestrian_ids = inputs
        .pedestrians
        .iter()
        .take(layout.ped_slots)
        .map(|p| p.id)
        .collect();
    qp
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn condensed_prediction_matches_step_by_step() {
        // eq. 5.22 against eq. 4.10 iterated step by step.
        let (n, tau) = (7, 0.2);
        let (ca, cb) = prediction_matrices(n, tau);
        let xi0 = DVector::from_column_slice(&[0.3, -1.2]);
        let u = DVector::from_fn(2 * n, |i, _| ((i * 7 % 5) as f64 - 2.0) * 0.1);
        let big = &ca * &xi0 + &cb * &u;
        let mut x = xi0.clone();
        for i in 0..n {
            let ui = DVector::from_column_slice(&[u[2 * i], u[2 * i + 1]]);
            x = &x + ui * tau; // ξ(k+1) = A ξ(k) + B u(k), A = I, B = τ I
            assert!((big[2 * i] - x[0]).abs() < 1e-12);
            assert!((big[2 * i + 1] - x[1]).abs() < 1e-12);
        }
        // ℬ is block lower triangular with τ I blocks.
        assert_eq!(cb[(0, 2)], 0.0);
        assert_eq!(cb[(4, 2)], tau);
    }

    #[test]
    fn positions_cost_is_the_condensed_cost() {
        // ½ XᵀP X + qᵀX (positions) = 𝒰ᵀH𝒰 + 2fᵀ𝒰 (eq. 5.26, H = ℬᵀ𝒬ℬ + ℛ) for 𝒰 = T X,
        // and both equal the direct sum of eq. 5.16 up to one constant.
        let params = ControllerParams::default();
        let n = params.horizon;
        let layout = QpLayout {
            horizon: n,
            ped_slots: 0,
            virtual_box_slacks: 0,
            wall_slacks: 0,
        };
        let (ca, cb) = prediction_matrices(n, params.tau);
        let (qm, rm) = weight_matrices(&params);
        let h = cb.transpose() * &qm * &cb + &rm;
        let xi = Vec2::new(1.0, 2.0);
        let xi_ref = DVector::from_fn(2 * n, |i, _| 1.0 + 0.05 * i as f64);
        let u_ref = DVector::from_fn(2 * n, |i, _| 0.3 * ((i % 2) as f64));
        let x0 = DVector::from_column_slice(&[xi.x, xi.y]);
        let f = cb.transpose() * &qm * (&ca * x0 - &xi_ref) - &rm * &u_ref;
        let p = position_hessian(&layout, &params);
        let q = position_gradient(&layout, &params, xi, &xi_ref, &u_ref);
        let qp = RowBuilder::default().finish(
            layout,
            SlackScales::new(1.0, 1.0, 1.0, 1.0),
            params.tau,
            p,
            q,
        );
        let direct = |u: &DVector<f64>| {
            let mut x = xi;
            let mut j = 0.0;
            for i in 0..n {
                let ui = Vec2::new(u[2 * i], u[2 * i + 1]);
                let ur = Vec2::new(u_ref[2 * i], u_ref[2 * i + 1]);
                x += ui * params.tau;
                let e = x - Vec2::new(xi_ref[2 * i], xi_ref[2 * i + 1]);
                let w = if i == n - 1 { params.s } else { params.q };
                j += w * e.norm_squared() + params.r * (ui - ur).norm_squared();
            }
            j
        };
        let mut offsets = Vec::new();
        for trial in 0..4 {
            let u = DVector::from_fn(2 * n, |i, _| ((i + 3 * trial) as f64 * 0.37).sin() * 0.4);
            // X = ℬ 𝒰 (eq. 5.22 relative to ξ), plus the slack entries.
            let x = &cb * &u;
            let mut y: Vec<f64> = x.iter().copied().collect();
            y.extend([0.0, 0.0]);
            let condensed = (u.transpose() * &h * &u)[(0, 0)] + 2.0 * f.dot(&u);
            let positions = qp.objective(&y);
            assert!(
                (condensed - positions).abs() < 1e-9 * (1.0 + condensed.abs()),
                "{condensed} vs {positions}"
            );
            offsets.push(direct(&u) - positions);
            // The inputs recovered from the positions are 𝒰.
            let back = qp.inputs(&y);
            for i in 0..n {
                assert!((back[i][0] - u[2 * i]).abs() < 1e-12);
                assert!((back[i][1] - u[2 * i + 1]).abs() < 1e-12);
            }
        }
        for o in &offsets {
            assert!((o - offsets[0]).abs() < 1e-9, "{offsets:?}");
        }
    }

    #[test]
    fn shift_repeats_last() {
        let v = vec![
            Vec2::new(1.0, 0.0),
            Vec2::new(2.0, 0.0),
            Vec2::new(3.0, 0.0),
        ];
        let s = shift_solution(&v);
        assert_eq!(
            s,
            vec![
                Vec2::new(2.0, 0.0),
                Vec2::new(3.0, 0.0),
                Vec2::new(3.0, 0.0)
            ]
        );
    }

    #[test]
    fn steering_cost_is_the_sum_of_squared_turn_rate_changes() {
        // ½ yᵀPy + qᵀy gains s_ω Σ (ω_i − ω_{i−1})² (ω at the predicted headings, ω_{−1} the
        // measured one) minus the constant s_ω ω_{−1}².
        let params = ControllerParams {
            s_omega: 5.0,
            ..ControllerParams::default()
        };
        let (n, eps, tau) = (params.horizon, params.epsilon, params.tau);
        let layout = QpLayout {
            horizon: n,
            ped_slots: 0,
            virtual_box_slacks: 0,
            wall_slacks: 0,
        };
        let pose = Pose2::new(0.5, -0.2, 0.7);
        let u_pred: Vec<Vec2> = (0..n)
            .map(|i| Vec2::new(0.4, 0.1 * (i as f64 * 0.3).sin()))
            .collect();
        let prediction = predict(&pose, &u_pred, &params);
        let xi_ref = DVector::zeros(2 * n);
        let u_ref = DVector::zeros(2 * n);
        let twist0 = Twist2::new(0.3, -0.25);
        let inputs = MpcInputs {
            xi: prediction.p[0],
            v0: u_pred[0],
            twist0,
            emergency: false,
            xi_ref: xi_ref.clone(),
            u_ref: u_ref.clone(),
            prediction: &prediction,
            pedestrians: &[],
            walls: &[],
        };
        let plain =
            |p, q| RowBuilder::default().finish(layout, SlackScales::of(&params), tau, p, q);
        let base = plain(
            position_hessian(&layout, &params),
            position_gradient(&layout, &params, inputs.xi, &xi_ref, &u_ref),
        );
        let mut q = base.q.clone();
        let p = add_steering_cost(base.p.clone(), &mut q, &layout, &params, &inputs);
        let steered = plain(p, q);
        for trial in 0..4 {
            let y: Vec<f64> = (0..layout.n_vars())
                .map(|i| {
                    if i < 2 * n {
                        ((i + 5 * trial) as f64 * 0.61).sin() * 0.3 + 0.02 * i as f64
                    } else {
                        0.0
                    }
                })
                .collect();
            let x = |i: usize| {
                if i == 0 {
                    Vec2::zeros()
                } else {
                    Vec2::new(y[layout.x(i, 0)], y[layout.x(i, 1)])
                }
            };
            let mut direct = 0.0;
            let mut prev = twist0.omega;
            for i in 0..n {
                let th = prediction.theta[i];
                let u = (x(i + 1) - x(i)) / tau;
                let omega = (-th.sin() * u.x + th.cos() * u.y) / eps;
                direct += params.s_omega * (omega - prev).powi(2);
                prev = omega;
            }
            let gained = steered.objective(&y) - base.objective(&y);
            let constant = params.s_omega * twist0.omega.powi(2);
            assert!(
                (gained - (direct - constant)).abs() < 1e-9 * (1.0 + direct),
                "{gained} vs {direct} − {constant}"
            );
        }
    }
}
