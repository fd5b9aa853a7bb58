//! Pedestrian position constraints: the collision-cone test and half-plane of each predicted
//! step (Algorithm 2 with *constraintComp* of Algorithm 4), the personal-space margin Δl
//! (Algorithm 1), and the constraint memory when a predicted position falls inside the
//! enlarged virtual box.

use super::PositionConstraint;
use crate::collision_cone::{
    collision_cone_test, constraint_coefficients, velocity_obstacle_constraint, ConeTest, HalfPlane,
};
use crate::mpc::Prediction;
use crate::params::ControllerParams;
use crate::personal_space::{safety_distance, PersonalSpace};
use folla_types::{Obstacle, Vec2};

/// Why a step got (or did not get) a constraint, for diagnostics and tests.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StepSource {
    /// Relative velocity inside the collision cone (thesis, Algorithm 2).
    Cone,
    /// Predicted position inside the virtual box: the last constraint reused (Algorithm 2).
    Memory,
    /// Deviation from the thesis: close to the virtual box but outside the cone, or inside
    /// it with nothing to remember: a separating half-plane through the nearest point.
    Proximity,
    /// A half-plane that no QP-feasible motion can reach by this step ([`is_unreachable`]):
    /// left out of the QP, which it could not change.
    Unreachable,
    /// No constraint at this step.
    None,
}

/// The constraints of one pedestrian over the horizon, index i−1 for step i = 1..N.
#[derive(Debug, Clone, PartialEq)]
pub struct PedestrianConstraints {
    pub id: u32,
    pub steps: Vec<Option<PositionConstraint>>,
    pub sources: Vec<StepSource>,
    /// The personal space at the first constrained step, for markers.
    pub personal_space: Option<PersonalSpace>,
}

impl PedestrianConstraints {
    pub fn active_steps(&self) -> usize {
        self.steps.iter().filter(|s| s.is_some()).count()
    }
}

/// Separating half-plane through the point of the enlarged circle nearest to `c`.
fn radial_plane(c: Vec2, center: Vec2, r_c: f64) -> Option<HalfPlane> {
    let d = c - center;
    let len = d.norm();
    if len.is_nan() || len <= 1e-9 {
        return None;
    }
    constraint_coefficients(center + d * (r_c / len), center)
}

/// A remembered line moved with the pedestrian (constant velocity), `l ← l + h·(P_ped,i −
/// P_ped,saved)`. Deviation from the thesis: Algorithm 2 reuses the line unchanged.
fn moved(pc: &PositionConstraint, at: Vec2, ped_i: Vec2) -> PositionConstraint {
    let plane = HalfPlane {
        h: pc.plane.h,
        l: pc.plane.l + pc.plane.h.dot(&(ped_i - at)),
    };
    PositionConstraint { plane, ..*pc }
}

/// The fastest P can move in any solution of the QP, m/s: the wheel rows of each step
/// (eq. 5.39–5.41) bound its input to `|v| + (d/2)|ω| ≤ v_max` with `u = v e(θ̂) + ε ω e⊥(θ̂)`
/// (eq. 4.5, 5.33), a rhombus in (v, ω) whose farthest points from the origin in u are its
/// vertices (v_max, 0) and (0, 2 v_max / d): `|u| ≤ v_max max(1, 2ε/d)`, whatever θ̂.
pub fn reachable_speed(params: &ControllerParams) -> f64 {
    params.v_max * (2.0 * params.epsilon / params.wheel_separation).max(1.0)
}

/// True when the row of `pc` at step i can be met by every motion the wheel rows allow, so
/// that leaving it out changes neither the feasible set nor the optimum (the QP is the same
/// problem without it; its σ would be 0 and the personal-space slack loses nothing).
///
/// The row is `h·X_i − Δl u_sl − σ ≤ l − Δl − h·ξ + ε h·e(θ̂_i)` (see
/// [`crate::mpc`]'s position rows), with `X_i = Σ_{j<i} τ u(k+j)` and `|u| ≤ ū =
/// [`reachable_speed`]: `h·X_i ≤ |h| i τ ū`, and `−Δl u_sl − σ ≤ max(0, −Δl)` for
/// `u_sl ∈ [0, 1]`, `σ ≥ 0`. So if `|h| i τ ū + max(0, −Δl)` stays 1 µm below the right-hand
/// side, no feasible point violates it, or even touches it: it is inactive at the optimum.
pub fn is_unreachable(
    pc: &PositionConstraint,
    step: usize,
    pred: &Prediction,
    params: &ControllerParams,
) -> bool {
    const MARGIN: f64 = 1e-6;
    let h = pc.plane.h;
    let th = pred.theta[step];
    let heading = Vec2::new(th.cos(), th.sin());
    let rhs = pc.plane.l - pc.delta_l - h.dot(&pred.p[0]) + params.epsilon * h.dot(&heading);
    let reach = h.norm() * step as f64 * params.tau * reachable_speed(params);
    reach + (-pc.delta_l).max(0.0) + MARGIN <= rhs
}

/// Algorithm 2 for one pedestrian, without the rows no feasible motion can reach
/// ([`is_unreachable`]). `pred` holds the predicted C positions and velocities (index 0 =
/// now). The virtual box is enlarged by the wheelchair radius, r_c = r + r_wc.
pub fn pedestrian_constraints(
    ped: &Obstacle,
    pred: &Prediction,
    params: &ControllerParams,
) -> PedestrianConstraints {
    let mut pc = algorithm_2(ped, pred, params);
    for (i, (step, source)) in pc.steps.iter_mut().zip(&mut pc.sources).enumerate() {
        if step.is_some_and(|row| is_unreachable(&row, i + 1, pred, params)) {
            *step = None;
            *source = StepSource::Unreachable;
        }
    }
    pc
}

/// Algorithm 2 for one pedestrian, every row it makes.
fn algorithm_2(
    ped: &Obstacle,
    pred: &Prediction,
    params: &ControllerParams,
) -> PedestrianConstraints {
    let n = params.horizon;
    // r_c of eq. 5.3 and a margin for what the rows do not see: perception's error and the
    // centre's motion between the predicted headings.
    let r_c = params.r_c(ped.radius);
    let mut steps = Vec::with_capacity(n);
    let mut sources = Vec::with_capacity(n);
    let mut personal_space = None;
    // (h_temp, l_temp) with the pedestrian position it was computed at.
    let mut memory: Option<(PositionConstraint, Vec2)> = None;
    // True once a predicted C has fallen inside the enlarged virtual box.
    let mut entered = false;
    for i in 1..=n {
        let ped_i = ped.predict(i as f64 * params.tau); // eq. 4.15
        let c_i = pred.c[i];
        let v_rel = pred.v_c[i] - ped.velocity; // eq. 5.2, 5.4
        let test = collision_cone_test(c_i, v_rel, ped_i, r_c); // findTangents, eq. 5.7
        entered |= test == ConeTest::Inside;
        let (step, source) = match test {
            ConeTest::Colliding { .. } => {
                match velocity_obstacle_constraint(c_i, v_rel, ped_i, r_c) {
                    Some((plane, p1)) => {
                        let ps = PersonalSpace::new(
                            ped_i,
                            ped.velocity,
                            v_rel,
                            params.personal_space_gain,
                            params.personal_space_front_ratio,
                            params.personal_space_floor,
                        );
                        let delta_l = safety_distance(p1, ped.radius, &ps, c_i); // Algorithm 1
                        personal_space.get_or_insert(ps);
                        let pc = PositionConstraint { plane, delta_l };
                        memory = Some((pc, ped_i));
                        (Some(pc), StepSource::Cone)
                    }
                    None => (None, StepSource::None),
                }
            }
            ConeTest::Inside => match memory {
                Some((pc, at)) => (Some(moved(&pc, at, ped_i)), StepSource::Memory),
                None => match radial_plane(c_i, ped_i, r_c) {
                    Some(plane) => {
                        let pc = PositionConstraint {
                            plane,
                            delta_l: 0.0,
                        };
                        memory = Some((pc, ped_i));
                        (Some(pc), StepSource::Proximity)
                    }
                    None => (None, StepSource::None),
                },
            },
            ConeTest::Free { .. }
                if entered && (c_i - ped_i).norm() < r_c + params.proximity_margin =>
            {
                // Deviation from the thesis: the prediction has gone through the virtual box
                // and comes out on the far side, where a plane through C_i would demand the
                // far side (the chair "passing through" the pedestrian; with soft r_c such
                // rows would pay for it). Keep the near-side line of memory instead.
                match memory {
                    Some((pc, at)) => (Some(moved(&pc, at, ped_i)), StepSource::Memory),
                    None => (None, StepSource::None),
                }
            }
            ConeTest::Free { .. } => {
                let near = (c_i - ped_i).norm() < r_c + params.proximity_margin;
                match (near, radial_plane(c_i, ped_i, r_c)) {
                    (true, Some(plane)) => {
                        let pc = PositionConstraint {
                            plane,
                            delta_l: 0.0,
                        };
                        memory = Some((pc, ped_i));
                        (Some(pc), StepSource::Proximity)
                    }
                    _ => (None, StepSource::None),
                }
            }
        };
        steps.push(step);
        sources.push(source);
    }
    PedestrianConstraints {
        id: ped.id,
        steps,
        sources,
        personal_space,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::constraints::{velocity_variation, wheel_speed};
    use crate::mpc::{assemble, predict, MpcInputs};
    use crate::qp::active_set::{ActiveSetSettings, ActiveSetSolver, ActiveSetStatus, WarmStart};
    use crate::qp::{QpLayout, QpSolver, RowBuilder, SlackScales};
    use clarabel::algebra::CscMatrix;
    use clarabel::solver::SolverStatus;
    use folla_types::Pose2;
    use nalgebra::DVector;

    /// A chair at 0.5 m/s along +x and pedestrians 2–7 m away, walking across its path.
    fn far_crowd() -> (Pose2, Prediction, Vec<Obstacle>, ControllerParams) {
        let params = ControllerParams::default();
        let pose = Pose2::new(0.0, 0.0, 0.1);
        let u = vec![Vec2::new(0.5, 0.05); params.horizon];
        let pred = predict(&pose, &u, &params);
        let peds = (0..8)
            .map(|j| {
                let x = 2.0 + 0.7 * j as f64;
                let y = if j % 2 == 0 { -1.5 } else { 1.8 };
                let vy = if j % 2 == 0 { 0.3 } else { -0.35 };
                Obstacle::new(j, Vec2::new(x, y), Vec2::new(-0.1, vy), 0.3)
            })
            .collect();
        (pose, pred, peds, params)
    }

    /// The largest `h·X_step` over the inputs the wheel rows allow (an LP for Clarabel).
    fn max_over_wheel_rows(
        h: Vec2,
        step: usize,
        pred: &Prediction,
        params: &ControllerParams,
    ) -> f64 {
        let layout = QpLayout {
            horizon: params.horizon,
            ped_slots: 0,
            virtual_box_slacks: 0,
            wall_slacks: 0,
        };
        let n = layout.n_vars();
        let scales = SlackScales::of(params);
        let mut rows = RowBuilder::default();
        wheel_speed::push_rows(&mut rows, &layout, params, &pred.theta);
        let sl = params.delta_v_sl_max();
        velocity_variation::push_slack_bounds(&mut rows, &layout, &scales, &[(0, sl), (1, sl)]);
        let mut q = vec![0.0; n];
        q[layout.x(step, 0)] = -h.x;
        q[layout.x(step, 1)] = -h.y;
        let p = CscMatrix::new(n, n, vec![0; n + 1], vec![], vec![]);
        let lp = rows.finish(layout, scales, params.tau, p, q);
        let sol = QpSolver::precise(200).solve(&lp).unwrap();
        assert_eq!(sol.status, SolverStatus::Solved);
        -lp.objective(&sol.y)
    }

    #[test]
    fn rows_out_of_reach_cannot_be_active() {
        // Every row left out is met, with room to spare, by the best motion the wheel rows
        // allow towards it (an LP), so it is inactive in every solution; and the QP with and
        // without those rows has the same solution.
        let (_, pred, peds, params) = far_crowd();
        let (mut dropped, mut kept) = (0, 0);
        for ped in &peds {
            let all = algorithm_2(ped, &pred, &params);
            let used = pedestrian_constraints(ped, &pred, &params);
            for (i, (a, u)) in all.steps.iter().zip(&used.steps).enumerate() {
                let (Some(row), None) = (a, u) else {
                    kept += usize::from(a.is_some());
                    continue;
                };
                dropped += 1;
                assert_eq!(used.sources[i], StepSource::Unreachable);
                let step = i + 1;
                let th = pred.theta[step];
                let heading = Vec2::new(th.cos(), th.sin());
                let rhs = row.plane.l - row.delta_l - row.plane.h.dot(&pred.p[0])
                    + params.epsilon * row.plane.h.dot(&heading);
                let best = max_over_wheel_rows(row.plane.h, step, &pred, &params);
                assert!(
                    best + row.delta_l.min(0.0).abs() < rhs,
                    "step {step}: {best} vs {rhs}"
                );
            }
        }
        assert!(
            dropped >= 10 && kept >= 10,
            "dropped {dropped}, kept {kept}"
        );

        let solve = |cs: &[PedestrianConstraints]| {
            let n = params.horizon;
            let layout = QpLayout {
                horizon: n,
                ped_slots: cs.len(),
                virtual_box_slacks: cs.iter().map(PedestrianConstraints::active_steps).sum(),
                wall_slacks: 0,
            };
            let inputs = MpcInputs {
                xi: pred.p[0],
                v0: Vec2::new(0.5, 0.05),
                twist0: crate::feedback_linearization::unicycle_command(
                    pred.theta[0],
                    params.epsilon,
                    Vec2::new(0.5, 0.05),
                ),
                emergency: false,
                xi_ref: DVector::from_fn(2 * n, |r, _| {
                    let t = (r / 2 + 1) as f64 * params.tau;
                    [pred.p[0].x + 0.5 * t, pred.p[0].y][r % 2]
                }),
                u_ref: DVector::from_fn(2 * n, |r, _| [0.5, 0.0][r % 2]),
                prediction: &pred,
                pedestrians: cs,
                walls: &[],
            };
            let qp = assemble(layout, &params, &inputs, &mut RowBuilder::default());
            let sol = ActiveSetSolver::new(ActiveSetSettings::default())
                .solve((&qp).into(), &WarmStart::default());
            assert_eq!(sol.status, Some(ActiveSetStatus::Solved));
            (qp.b.len(), sol.y[..2 * n].to_vec())
        };
        let all: Vec<_> = peds
            .iter()
            .map(|p| algorithm_2(p, &pred, &params))
            .collect();
        let used: Vec<_> = peds
            .iter()
            .map(|p| pedestrian_constraints(p, &pred, &params))
            .filter(|pc| pc.active_steps() > 0)
            .collect();
        let ((m_all, y_all), (m_used, y_used)) = (solve(&all), solve(&used));
        assert!(m_used < m_all);
        for (a, b) in y_all.iter().zip(&y_used) {
            assert!((a - b).abs() < 1e-9, "{a} vs {b}");
        }
    }

    #[test]
    fn a_prediction_through_the_pedestrian_keeps_the_near_side() {
        // Regression (soft r_c): the prediction at 0.6 m/s runs straight through a standing
        // pedestrian 0.9 m ahead (plus the r_c margin). Steps past it used to get radial
        // planes through the far side (C_x ≥ 1.65), which the chair's own position violates;
        // every row must leave the current position admissible and forbid the pedestrian's
        // centre.
        let params = ControllerParams::default();
        let pose = Pose2::new(0.0, 0.0, 0.0);
        let u = vec![Vec2::new(0.6, 0.0); params.horizon];
        let pred = predict(&pose, &u, &params);
        let m = params.r_c_margin;
        let ped = Obstacle::new(1, Vec2::new(0.9 + m, 0.0), Vec2::zeros(), 0.3);
        let pc = pedestrian_constraints(&ped, &pred, &params);
        assert!(pc.sources.contains(&StepSource::Cone));
        assert!(pc.sources.contains(&StepSource::Memory));
        let c_now = pred.c[0];
        let mut beyond = 0;
        for (i, step) in pc.steps.iter().enumerate() {
            let Some(s) = step else { continue };
            assert!(s.plane.residual(c_now) <= 1e-9, "step {}: {s:?}", i + 1);
            assert!(
                s.plane.residual(ped.position) > 0.0,
                "step {}: {s:?}",
                i + 1
            );
            beyond += usize::from(pred.c[i + 1].x > 1.65 + 2.0 * m);
        }
        assert!(beyond > 0, "no constrained step beyond the pedestrian");
    }
}
