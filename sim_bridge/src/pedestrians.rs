//! Pedestrian models: `constant_velocity` (the thesis, section 3.1.3 and ch. 6) and
//! `social_force` (Helbing & Molnár, "Social force model for pedestrian dynamics", Phys. Rev. E
//! 51, 1995; body force and parameters from Helbing, Farkas & Vicsek, Nature 407, 2000).
//!
//! Social force on pedestrian i (per unit mass, m/s²):
//! `f_i = (v0_i e_i − v_i)/τ + Σ_j w(φ_ij) A exp((r_ij − d_ij)/B) ñ_ij + Σ_W A_W exp((r_i − d_iW)/B_W) n_iW
//!        + w(φ_iR) A_R exp((r_iR − d_iR)/B_R) ñ_iR + k (r − d)⁺ n` (body compression),
//! with anisotropy `w(φ) = λ + (1 − λ)(1 + cos φ)/2`, φ the angle between i's walking
//! direction and the direction to the other, and ñ = n plus a sideways share (`sf_sidestep`) to
//! the right of the walking direction for someone ahead. Distances to other people and to the
//! wheelchair are taken at the predicted closest approach within `sf_anticipation_s`
//! (collision prediction, Zanlungo et al. 2011), not at the current positions. The wheelchair (R) is one more body
//! people react to, with its own strength and range. Speeds are capped at `sf_max_speed`.
//! Integration is semi-implicit Euler at the simulator's step.

use crate::params::SimParams;
use crate::scenario::{PedestrianModel, Scenario};
use folla_types::{Obstacle, Segment, Vec2, World};

/// One simulated pedestrian.
#[derive(Debug, Clone, PartialEq)]
pub struct Pedestrian {
    /// Ground-truth id (its index in the scenario list).
    pub id: u32,
    pub position: Vec2,
    pub velocity: Vec2,
    pub radius: f64,
    /// Social force goal.
    pub goal: Option<Vec2>,
    /// Desired speed v0, m/s.
    pub desired_speed: f64,
    /// Desired velocity without a goal (the scenario velocity).
    pub cruise_velocity: Vec2,
}

impl Pedestrian {
    pub fn obstacle(&self) -> Obstacle {
        Obstacle::new(self.id, self.position, self.velocity, self.radius)
    }
}

/// The wheelchair as pedestrians see it: a moving disc.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RobotDisc {
    pub position: Vec2,
    pub velocity: Vec2,
    pub radius: f64,
}

#[derive(Debug, Clone)]
struct SocialForce {
    tau: f64,
    a_ped: f64,
    b_ped: f64,
    a_wall: f64,
    b_wall: f64,
    a_robot: f64,
    b_robot: f64,
    lambda: f64,
    k_body: f64,
    sidestep: f64,
    anticipation: f64,
    v_cap: f64,
    goal_tol: f64,
    cutoff: f64,
    /// v0 of a pedestrian given a goal without a speed of its own, m/s.
    default_speed: f64,
}

/// All pedestrians of a run.
#[derive(Debug, Clone)]
pub struct Crowd {
    model: PedestrianModel,
    peds: Vec<Pedestrian>,
    sf: SocialForce,
    walls: Vec<Segment>,
}

impl Crowd {
    /// The scenario's pedestrians at t = 0.
    pub fn new(scenario: &Scenario, params: &SimParams) -> Self {
        let peds = scenario
            .pedestrians
            .iter()
            .enumerate()
            .map(|(i, p)| {
                let speed = p.velocity.norm();
                Pedestrian {
                    id: i as u32,
                    position: p.position,
                    velocity: p.velocity,
                    radius: p.radius,
                    goal: p.goal,
                    desired_speed: if speed > 0.0 || p.goal.is_none() {
                        speed.min(params.sf_max_speed)
                    } else {
                        params.sf_default_speed
                    },
                    cruise_velocity: p.velocity,
                }
            })
            .collect();
        Self::from_parts(scenario.pedestrian_model, peds, &scenario.world, params)
    }

    /// A crowd of explicit pedestrians in `world`.
    pub fn from_parts(
        model: PedestrianModel,
        peds: Vec<Pedestrian>,
        world: &World,
        params: &SimParams,
    ) -> Self {
        Self {
            model,
            peds,
            sf: SocialForce {
                tau: params.sf_relaxation_time,
                a_ped: params.sf_ped_strength,
                b_ped: params.sf_ped_range,
                a_wall: params.sf_wall_strength,
                b_wall: params.sf_wall_range,
                a_robot: params.sf_robot_strength,
                b_robot: params.sf_robot_range,
                lambda: params.sf_anisotropy,
                k_body: params.sf_body_stiffness,
                sidestep: params.sf_sidestep,
                anticipation: params.sf_anticipation_s,
                v_cap: params.sf_max_speed,
                goal_tol: params.sf_goal_tolerance,
                cutoff: params.sf_interaction_cutoff,
                default_speed: params.sf_default_speed,
            },
            walls: world.segments(),
        }
    }

    pub fn model(&self) -> PedestrianModel {
        self.model
    }

    pub fn pedestrians(&self) -> &[Pedestrian] {
        &self.peds
    }

    /// Ground truth as obstacles (id, position, velocity, body radius).
    pub fn obstacles(&self) -> Vec<Obstacle> {
        self.peds.iter().map(Pedestrian::obstacle).collect()
    }

    /// Sets pedestrian `id`'s social-force goal; false when there is no such pedestrian.
    pub fn set_goal(&mut self, id: u32, goal: Vec2) -> bool {
        match self.peds.iter_mut().find(|p| p.id == id) {
            Some(p) => {
                p.goal = Some(goal);
                if p.desired_speed <= 0.0 {
                    p.desired_speed = self.sf.default_speed;
                }
                true
            }
            None => false,
        }
    }

    /// Advances every pedestrian by `dt` seconds.
    pub fn step(&mut self, dt: f64, robot: &RobotDisc) {
        match self.model {
            PedestrianModel::ConstantVelocity => {
                for p in &mut self.peds {
                    p.position += p.velocity * dt; // eq. 4.14–4.15: x(t + dt) = x(t) + v dt
                }
            }
            PedestrianModel::SocialForce => {
                let pairs = self.pair_terms();
                let forces: Vec<Vec2> = (0..self.peds.len())
                    .map(|i| self.social_force(i, robot, &pairs))
                    .collect();
                for (p, f) in self.peds.iter_mut().zip(forces) {
                    let mut v = p.velocity + f * dt;
                    let speed = v.norm();
                    if speed > self.sf.v_cap {
                        v *= self.sf.v_cap / speed;
                    }
                    p.velocity = v;
                    p.position += v * dt;
                }
            }
        }
    }

    /// Desired velocity v0 e of pedestrian `p`.
    fn desired_velocity(&self, p: &Pedestrian) -> Vec2 {
        match p.goal {
            Some(g) => {
                let to = g - p.position;
                let d = to.norm();
                if d < self.sf.goal_tol {
                    Vec2::zeros()
                } else {
                    to * (p.desired_speed / d)
                }
            }
            None => p.cruise_velocity,
        }
    }

    /// Anisotropic repulsion direction and weight for an interaction whose unit normal (from
    /// the other toward `p`) is `n`, given p's walking direction `e` (zero when standing: then
    /// p faces the other, so it steps to its right too).
    fn steer(&self, n: Vec2, e: Vec2) -> (Vec2, f64) {
        // Someone standing faces what comes at them.
        let e = if e == Vec2::zeros() { -n } else { e };
        let cos_phi = -n.dot(&e); // the other lies ahead when cos φ > 0
        let w = self.sf.lambda + (1.0 - self.sf.lambda) * 0.5 * (1.0 + cos_phi);
        let right = Vec2::new(e.y, -e.x);
        let dir = if cos_phi > 0.0 {
            n + right * (self.sf.sidestep * cos_phi)
        } else {
            n
        };
        (dir, w)
    }

    /// The pedestrian–pedestrian terms that do not depend on who pushes whom, once per pair
    /// `i < j` (row-major, `i * n + j`), seen from `i`: from `j`'s side every vector is the
    /// exact negation (IEEE arithmetic is symmetric under sign change), and the distances,
    /// the exponential and the body force are the same numbers. Halves the square roots,
    /// divisions and exponentials of a step without changing any result.
    fn pair_terms(&self) -> Vec<Option<PairTerm>> {
        let n = self.peds.len();
        let mut pairs = vec![None; n * n];
        for (i, p) in self.peds.iter().enumerate() {
            for (j, q) in self.peds.iter().enumerate().skip(i + 1) {
                pairs[i * n + j] = pair_term(
                    &self.sf,
                    p.position - q.position,
                    p.velocity - q.velocity,
                    p.radius + q.radius,
                    self.sf.b_ped,
                );
            }
        }
        pairs
    }

    fn social_force(&self, i: usize, robot: &RobotDisc, pairs: &[Option<PairTerm>]) -> Vec2 {
        let sf = &self.sf;
        let p = &self.peds[i];
        let v0 = self.desired_velocity(p);
        // Walking direction e; a pedestrian who wants to stand (v0 = 0) has none and faces
        // whoever comes (see `steer`), even while being pushed.
        let heading = if v0.norm() > 1e-9 {
            v0 / v0.norm()
        } else {
            Vec2::zeros()
        };
        // Goal attraction with relaxation time τ.
        let mut f = (v0 - p.velocity) / sf.tau;
        // Collision prediction (Zanlungo, Ikeda & Kanda, EPL 93, 2011): the repulsion acts at
        // the relative position of closest approach within the anticipation horizon, so people
        // start avoiding before they are close. Body compression uses the current distance.
        let push = |term: Option<PairTerm>, a: f64| -> Vec2 {
            match term {
                None => Vec2::zeros(),
                Some(t) => {
                    let (dir, w) = self.steer(t.n_star, heading);
                    dir * (w * a * t.repulsion) + t.n * t.body
                }
            }
        };
        let n = self.peds.len();
        for j in 0..n {
            if j != i {
                let term = if i < j {
                    pairs[i * n + j]
                } else {
                    pairs[j * n + i].map(PairTerm::reversed)
                };
                f += push(term, sf.a_ped);
            }
        }
        let body = |other: Vec2, other_v: Vec2, r_sum: f64, a: f64, b: f64| -> Vec2 {
            push(
                pair_term(sf, p.position - other, p.velocity - other_v, r_sum, b),
                a,
            )
        };
        f += body(
            robot.position,
            robot.velocity,
            p.radius + robot.radius,
            sf.a_robot,
            sf.b_robot,
        );
        for w in &self.walls {
            let c = w.closest_point(p.position);
            let diff = p.position - c;
            let d = diff.norm();
            if d > sf.cutoff || d < 1e-9 {
                continue;
            }
            let n = diff / d;
            f += n
                * (sf.a_wall * ((p.radius - d) / sf.b_wall).exp()
                    + sf.k_body * (p.radius - d).max(0.0));
        }
        f
    }
}

/// The direction-free part of one interaction of the social force, seen from the pushed
/// body: unit normal `n` (from the other toward it), unit normal at the predicted closest
/// approach `n_star`, the exponential repulsion `exp((r_sum − d*)/B)` and the body
/// compression `k (r_sum − d)⁺`.
#[derive(Debug, Clone, Copy, PartialEq)]
struct PairTerm {
    n: Vec2,
    n_star: Vec2,
    repulsion: f64,
    body: f64,
}

impl PairTerm {
    /// The same interaction seen from the other body.
    fn reversed(self) -> Self {
        Self {
            n: -self.n,
            n_star: -self.n_star,
            ..self
        }
    }
}

/// [`PairTerm`] for relative position `diff` (pushed − other), relative velocity `u` and
/// radius sum `r_sum`, with range `b`; `None` beyond the interaction cutoff or at contact.
fn pair_term(sf: &SocialForce, diff: Vec2, u: Vec2, r_sum: f64, b: f64) -> Option<PairTerm> {
    let d = diff.norm();
    if d > sf.cutoff || d < 1e-9 {
        return None;
    }
    let n = diff / d;
    let uu = u.norm_squared();
    let t_star = if uu > 1e-12 {
        (-diff.dot(&u) / uu).clamp(0.0, sf.anticipation)
    } else {
        0.0
    };
    let x_star = diff + u * t_star;
    let d_star = x_star.norm();
    let n_star = if d_star > 1e-6 { x_star / d_star } else { n };
    Some(PairTerm {
        n,
        n_star,
        repulsion: ((r_sum - d_star) / b).exp(),
        body: sf.k_body * (r_sum - d).max(0.0),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ped(id: u32, x: f64, y: f64, vx: f64, goal: Option<Vec2>) -> Pedestrian {
        Pedestrian {
            id,
            position: Vec2::new(x, y),
            velocity: Vec2::new(vx, 0.0),
            radius: 0.3,
            goal,
            desired_speed: vx.abs().max(if goal.is_some() { 1.0 } else { 0.0 }),
            cruise_velocity: Vec2::new(vx, 0.0),
        }
    }

    fn far_robot() -> RobotDisc {
        RobotDisc {
            position: Vec2::new(-100.0, -100.0),
            velocity: Vec2::zeros(),
            radius: 0.45,
        }
    }

    #[test]
    fn constant_velocity_walks_straight_through_everything() {
        let w = World::new([0.0, 0.0, 10.0, 5.0], vec![]).unwrap();
        let p = SimParams::default();
        let mut c = Crowd::from_parts(
            PedestrianModel::ConstantVelocity,
            vec![ped(0, 3.0, 1.5, 0.4, None), ped(1, 3.2, 1.5, 0.0, None)],
            &w,
            &p,
        );
        for _ in 0..3000 {
            c.step(p.dt(), &far_robot());
        }
        // 10 s at 0.4 m/s: x = 7, whatever stands in the way.
        assert!((c.pedestrians()[0].position.x - 7.0).abs() < 1e-9);
        assert_eq!(c.pedestrians()[1].position, Vec2::new(3.2, 1.5));
    }

    #[test]
    fn social_force_pedestrians_reach_goals_and_pass_head_on() {
        let w = World::new([0.0, 0.0, 10.0, 4.0], vec![]).unwrap();
        let p = SimParams::default();
        let mut c = Crowd::from_parts(
            PedestrianModel::SocialForce,
            vec![
                ped(0, 1.0, 2.0, 1.0, Some(Vec2::new(9.0, 2.0))),
                ped(1, 9.0, 2.0, -1.0, Some(Vec2::new(1.0, 2.0))),
            ],
            &w,
            &p,
        );
        let mut min_d = f64::INFINITY;
        for _ in 0..(20.0 * p.integration_rate_hz) as usize {
            c.step(p.dt(), &far_robot());
            let [a, b] = [&c.pedestrians()[0], &c.pedestrians()[1]];
            min_d = min_d.min((a.position - b.position).norm());
            for q in [a, b] {
                assert!(w.clearance(q.position) > 0.2, "in the wall: {q:?}");
                assert!(q.velocity.norm() <= p.sf_max_speed + 1e-12);
            }
        }
        assert!(min_d > 0.6, "overlap: min centre distance {min_d}");
        for (q, goal) in c.pedestrians().iter().zip([9.0, 1.0]) {
            assert!((q.position - Vec2::new(goal, 2.0)).norm() < 0.5, "{q:?}");
        }
    }

    #[test]
    fn social_force_pedestrian_steps_aside_for_the_wheelchair() {
        let w = World::new([0.0, 0.0, 10.0, 10.0], vec![]).unwrap();
        let p = SimParams::default();
        // A person standing in the wheelchair's way.
        let mut c = Crowd::from_parts(
            PedestrianModel::SocialForce,
            vec![ped(0, 5.0, 5.0, 0.0, None)],
            &w,
            &p,
        );
        let mut robot = RobotDisc {
            position: Vec2::new(1.0, 5.0),
            velocity: Vec2::new(0.5, 0.0),
            radius: 0.45,
        };
        let mut min_d = f64::INFINITY;
        for _ in 0..(16.0 * p.integration_rate_hz) as usize {
            c.step(p.dt(), &robot);
            robot.position += robot.velocity * p.dt();
            min_d = min_d.min((c.pedestrians()[0].position - robot.position).norm());
        }
        assert!(min_d > 0.75, "wheelchair ran into the person: {min_d}");
        assert!(robot.position.x > 8.0);
    }
}
