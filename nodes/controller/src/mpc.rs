//! The condensed MPC problem of chapter 5: prediction matrices (eq. 5.19–5.22), cost (eq.
//! 5.16, 5.23–5.26, 5.68–5.71), the prediction from the previous solution (eq. 5.58–5.61) and
//! the assembly of all constraint rows into one [`QpData`].

use crate::constraints::PositionConstraint;
use crate::constraints::{pedestrian::PedestrianConstraints, velocity_variation, wheel_speed};
use crate::feedback_linearization::{point_c, unicycle_command};
use crate::params::ControllerParams;
use crate::qp::{QpData, QpLayout};
use folla_types::{Pose2, Vec2};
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

/// The fixed parts of the cost: ℬ, 𝒜, 𝒬 and Clarabel's P for a layout.
#[derive(Debug, Clone, PartialEq)]
#[allow(non_snake_case)]
pub struct CostModel {
    pub cal_a: DMatrix<f64>,
    pub cal_b: DMatrix<f64>,
    pub Q: DMatrix<f64>,
    /// H = ℬᵀ𝒬ℬ + ℛ (eq. 5.26).
    pub H: DMatrix<f64>,
    /// ℬᵀ𝒬, cached for the gradient.
    pub btq: DMatrix<f64>,
}

impl CostModel {
    #[allow(non_snake_case)]
    pub fn new(params: &ControllerParams) -> Self {
        let (cal_a, cal_b) = prediction_matrices(params.horizon, params.tau);
        let (Q, R) = weight_matrices(params);
        let btq = cal_b.transpose() * &Q;
        let H = &btq * &cal_b + R; // eq. 5.26
        Self {
            cal_a,
            cal_b,
            Q,
            H,
            btq,
        }
    }

    /// f = ℬᵀ𝒬(𝒜ξ(k) − Ξ_ref) (eq. 5.26, transposed).
    pub fn gradient(&self, xi: Vec2, xi_ref: &DVector<f64>) -> DVector<f64> {
        let x0 = DVector::from_column_slice(&[xi.x, xi.y]);
        &self.btq * (&self.cal_a * x0 - xi_ref)
    }

    /// Clarabel's P = 2 blkdiag(H, S_p, S_a) (eq. 5.71 with our scaling).
    pub fn clarabel_p(&self, layout: &QpLayout, params: &ControllerParams) -> DMatrix<f64> {
        let n2 = 2 * layout.horizon;
        let nv = layout.n_vars();
        let mut p = DMatrix::zeros(nv, nv);
        p.view_mut((0, 0), (n2, n2)).copy_from(&(&self.H * 2.0));
        for j in 0..layout.ped_slots {
            p[(layout.slack_p(j), layout.slack_p(j))] = 2.0 * params.s_p;
        }
        for axis in 0..2 {
            p[(layout.slack_a(axis), layout.slack_a(axis))] = 2.0 * params.s_a;
        }
        p
    }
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
    /// Reference Ξ_ref: P positions at k+1..k+N, stacked (2N).
    pub xi_ref: DVector<f64>,
    /// Reference inputs u_ref(k..k+N−1) (trajectory velocity), stacked (2N); zero for the
    /// thesis cost.
    pub u_ref: DVector<f64>,
    /// Prediction from the previous solution.
    pub prediction: &'a Prediction,
    /// Pedestrian constraints in slot order (len ≤ layout.ped_slots).
    pub pedestrians: &'a [PedestrianConstraints],
    /// Wall constraints per step i = 1..N (index i−1), each ≤ layout.wall_slots long.
    pub walls: &'a [Vec<PositionConstraint>],
}

/// Fills a position row on C at step i: `h·C_i ≤ l − Δl (1 − u_sl)` with C_i = P_i − ε e(θ̂_i)
/// and P_i = 𝒜_i ξ + ℬ_i 𝒰 (eq. 5.63–5.66, 5.79, 5.88–5.89).
///
/// Deviation from the thesis: the thesis constrains ξ = P while computing the lines for the
/// centre; here the row constrains the centre itself using the predicted heading, so that the
/// distance C ↔ pedestrian (what r_c protects) is what the QP bounds.
#[allow(clippy::too_many_arguments)]
fn fill_position_row(
    qp: &mut QpData,
    cost: &CostModel,
    row: usize,
    step: usize,
    pc: &PositionConstraint,
    slack_col: Option<usize>,
    inputs: &MpcInputs<'_>,
    epsilon: f64,
) {
    let h = pc.plane.h;
    let r0 = 2 * (step - 1);
    for col in 0..2 * step {
        qp.a[(row, col)] = h.x * cost.cal_b[(r0, col)] + h.y * cost.cal_b[(r0 + 1, col)];
    }
    let th = inputs.prediction.theta[step];
    let heading = Vec2::new(th.cos(), th.sin());
    let a_xi = Vec2::new(
        cost.cal_a[(r0, 0)] * inputs.xi.x + cost.cal_a[(r0, 1)] * inputs.xi.y,
        cost.cal_a[(r0 + 1, 0)] * inputs.xi.x + cost.cal_a[(r0 + 1, 1)] * inputs.xi.y,
    );
    let mut b = pc.plane.l - h.dot(&a_xi) + epsilon * h.dot(&heading);
    b -= pc.delta_l; // L̄_obs (eq. 5.86)
    if let Some(sc) = slack_col {
        qp.a[(row, sc)] = -pc.delta_l; // E^(j) (eq. 5.81)
    }
    qp.b[row] = b;
}

/// Assembles the QP of one tick into `qp` (whose layout and P are already set): every row is
/// rewritten, so a reused instance keeps its pattern.
pub fn assemble(
    qp: &mut QpData,
    cost: &CostModel,
    params: &ControllerParams,
    inputs: &MpcInputs<'_>,
) {
    let l = qp.layout;
    qp.a.fill(0.0);
    qp.b.fill(1.0);
    // ‖u − u_ref‖²_R adds −ℛ u_ref to f (ℛ = r I).
    let f = cost.gradient(inputs.xi, &inputs.xi_ref) - &inputs.u_ref * params.r;
    qp.q.fill(0.0);
    for i in 0..2 * l.horizon {
        qp.q[i] = 2.0 * f[i]; // 2 f̄ (eq. 5.71)
    }
    wheel_speed::fill(qp, params, &inputs.prediction.theta);
    velocity_variation::fill(qp, params, inputs.v0);
    velocity_variation::fill_slack_bounds(qp, params);
    for (slot, ped) in inputs.pedestrians.iter().enumerate().take(l.ped_slots) {
        for (k, step) in ped.steps.iter().enumerate() {
            if let Some(pc) = step {
                let row = l.ped_row(slot, k + 1);
                fill_position_row(
                    qp,
                    cost,
                    row,
                    k + 1,
                    pc,
                    Some(l.slack_p(slot)),
                    inputs,
                    params.epsilon,
                );
            }
        }
    }
    for (k, walls) in inputs.walls.iter().enumerate().take(l.horizon) {
        for (slot, pc) in walls.iter().enumerate().take(l.wall_slots) {
            let row = l.wall_row(slot, k + 1);
            fill_position_row(qp, cost, row, k + 1, pc, None, inputs, params.epsilon);
        }
    }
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
    fn cost_matches_direct_evaluation() {
        // 𝒰ᵀH𝒰 + 2fᵀ𝒰 + const = Σ‖ξ − ξ_ref‖²_{Q,S} + ‖u‖²_R (eq. 5.16 vs 5.26).
        let params = ControllerParams {
            horizon: 20,
            ..Default::default()
        };
        let cost = CostModel::new(&params);
        let n = params.horizon;
        let xi = Vec2::new(1.0, 2.0);
        let xi_ref = DVector::from_fn(2 * n, |i, _| 1.0 + 0.05 * i as f64);
        let f = cost.gradient(xi, &xi_ref);
        let direct = |u: &DVector<f64>| {
            let mut x = xi;
            let mut j = 0.0;
            for i in 0..n {
                let ui = Vec2::new(u[2 * i], u[2 * i + 1]);
                x += ui * params.tau;
                let e = x - Vec2::new(xi_ref[2 * i], xi_ref[2 * i + 1]);
                let w = if i == n - 1 { params.s } else { params.q };
                j += w * e.norm_squared() + params.r * ui.norm_squared();
            }
            j
        };
        let u0 = DVector::zeros(2 * n);
        let c = direct(&u0);
        let u1 = DVector::from_fn(2 * n, |i, _| (i as f64 * 0.37).sin() * 0.4);
        let quad = (u1.transpose() * &cost.H * &u1)[(0, 0)] + 2.0 * f.dot(&u1) + c;
        assert!(
            (quad - direct(&u1)).abs() < 1e-9,
            "{quad} vs {}",
            direct(&u1)
        );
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
}
