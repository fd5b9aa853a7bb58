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

/// Algorithm 2 for one pedestrian. `pred` holds the predicted C positions and velocities
/// (index 0 = now). The virtual box is enlarged by the wheelchair radius, r_c = r + r_wc.
pub fn pedestrian_constraints(
    ped: &Obstacle,
    pred: &Prediction,
    params: &ControllerParams,
) -> PedestrianConstraints {
    let n = params.horizon;
    let r_c = ped.radius + params.wheelchair_radius;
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
    use crate::mpc::predict;
    use folla_types::Pose2;

    #[test]
    fn a_prediction_through_the_pedestrian_keeps_the_near_side() {
        // Regression (soft r_c): the prediction at 0.6 m/s runs straight through a standing
        // pedestrian 0.9 m ahead. Steps past it used to get radial planes through the far
        // side (C_x ≥ 1.65), which the chair's own position violates; every row must leave
        // the current position admissible and forbid the pedestrian's centre.
        let params = ControllerParams::default();
        let pose = Pose2::new(0.0, 0.0, 0.0);
        let u = vec![Vec2::new(0.6, 0.0); params.horizon];
        let pred = predict(&pose, &u, &params);
        let ped = Obstacle::new(1, Vec2::new(0.9, 0.0), Vec2::zeros(), 0.3);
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
            beyond += usize::from(pred.c[i + 1].x > 1.65);
        }
        assert!(beyond > 0, "no constrained step beyond the pedestrian");
    }
}
