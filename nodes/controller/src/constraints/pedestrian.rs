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
    for i in 1..=n {
        let ped_i = ped.predict(i as f64 * params.tau); // eq. 4.15
        let c_i = pred.c[i];
        let v_rel = pred.v_c[i] - ped.velocity; // eq. 5.2, 5.4
        let test = collision_cone_test(c_i, v_rel, ped_i, r_c); // findTangents, eq. 5.7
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
                Some((pc, at)) => {
                    // Deviation from the thesis: the remembered line moves with the
                    // pedestrian (constant velocity), l ← l + h·(P_ped,i − P_ped,saved).
                    let plane = HalfPlane {
                        h: pc.plane.h,
                        l: pc.plane.l + pc.plane.h.dot(&(ped_i - at)),
                    };
                    (Some(PositionConstraint { plane, ..pc }), StepSource::Memory)
                }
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
