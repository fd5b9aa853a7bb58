//! `random:N:SEED`: N generated crowd scenarios, deterministic for SEED (used by
//! `launch_scripts/evaluate`).
//!
//! Each scenario is a 10 × 10 m room or a 14 × 6 m hallway, with up to two square pillars,
//! a start near the left wall facing +x and a goal near the right wall, and 5–15 pedestrians of
//! one model (constant_velocity or social_force, drawn per scenario) whose starts and goals lie
//! in free space, apart from each other and at least 1.5 m from the wheelchair's start.
//!
//! Unsolvable draws are rejected and drawn again (the draws of a scenario without such a
//! pedestrian are unchanged): nobody starts within [`GOAL_CLEARANCE`] of the wheelchair's
//! goal, and no `social_force` pedestrian has its own goal there — it would walk to the
//! wheelchair's goal and stand on it for the rest of the run (before this rule, 169
//! pedestrians of `random:200:1` started or, with social_force, ended within 1.2 m of it).

use super::{PedestrianModel, PedestrianSpec, Scenario};
use folla_types::{Polygon, Pose2, Vec2, WheelchairGeometry, World};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Least distance from the wheelchair's goal of a pedestrian's start, and of a `social_force`
/// pedestrian's goal, m: r_c = 0.45 + 0.3 plus 0.5 m, so that point P can reach the goal
/// (C within `xy_goal_tolerance`) without touching anyone standing outside this disc.
pub const GOAL_CLEARANCE: f64 = 1.25;

/// A parsed `random:N:SEED` specification.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RandomSpec {
    pub count: u32,
    pub seed: u64,
}

/// Parses `random:N:SEED`; None when `spec` is not of that form.
pub fn parse_random_spec(spec: &str) -> Option<RandomSpec> {
    let rest = spec.strip_prefix("random:")?;
    let (n, seed) = rest.split_once(':')?;
    Some(RandomSpec {
        count: n.parse().ok()?,
        seed: seed.parse().ok()?,
    })
}

/// Parses `random:N:SEED#I`, one scenario of a random set as `evaluate` names it (its
/// `origin`), into (SEED, I); None when `spec` is not of that form or I is not below N.
pub fn parse_random_origin(spec: &str) -> Option<(u64, u32)> {
    let (set, index) = spec.split_once('#')?;
    let set = parse_random_spec(set)?;
    let index: u32 = index.parse().ok()?;
    (index < set.count).then_some((set.seed, index))
}

/// The scenarios of `random:N:SEED`, named `random_<SEED>_<i>`.
pub fn random_scenarios(spec: RandomSpec) -> Vec<Scenario> {
    (0..spec.count)
        .map(|i| random_scenario(spec.seed, i))
        .collect()
}

/// SplitMix64 finaliser: decorrelates (seed, index) pairs into scenario seeds.
fn mix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The axis-aligned square of half-side `half` around `c`, counter-clockwise (a pillar).
pub fn square(c: Vec2, half: f64) -> Polygon {
    Polygon::new(vec![
        Vec2::new(c.x - half, c.y - half),
        Vec2::new(c.x + half, c.y - half),
        Vec2::new(c.x + half, c.y + half),
        Vec2::new(c.x - half, c.y + half),
    ])
}

/// Scenario `index` of `random:N:seed`.
pub fn random_scenario(seed: u64, index: u32) -> Scenario {
    let scenario_seed = mix(seed ^ mix(u64::from(index)));
    let mut rng = ChaCha8Rng::seed_from_u64(scenario_seed);
    let robot_r = WheelchairGeometry::default().radius;
    let (w, h) = if rng.gen_bool(0.5) {
        (10.0, 10.0)
    } else {
        (14.0, 6.0)
    };
    let start = Pose2::new(0.8, rng.gen_range(1.5..h - 1.5), 0.0);
    let goal = Vec2::new(w - 1.0, rng.gen_range(1.5..h - 1.5));

    let mut pillars = Vec::new();
    for _ in 0..rng.gen_range(0..=2) {
        for _attempt in 0..50 {
            let half = rng.gen_range(0.3..0.6);
            let c = Vec2::new(rng.gen_range(2.5..w - 2.5), rng.gen_range(1.5..h - 1.5));
            let far_from = |p: Vec2| (p - c).norm() > half * std::f64::consts::SQRT_2 + 1.0;
            let apart = pillars
                .iter()
                .all(|q: &Polygon| (q.vertices[0] - c).norm() > 2.5);
            if far_from(start.position()) && far_from(goal) && apart {
                pillars.push(square(c, half));
                break;
            }
        }
    }
    // A fixed-size square set is always valid: counter-clockwise, inside the bounds.
    let world = World {
        bounds: [0.0, 0.0, w, h],
        obstacles: pillars,
    };

    let model = if rng.gen_bool(0.5) {
        PedestrianModel::SocialForce
    } else {
        PedestrianModel::ConstantVelocity
    };
    let n = rng.gen_range(5..=15);
    let mut peds: Vec<PedestrianSpec> = Vec::new();
    let radius = 0.3;
    let free_point = |rng: &mut ChaCha8Rng| -> Option<Vec2> {
        for _ in 0..200 {
            let p = Vec2::new(rng.gen_range(0.5..w - 0.5), rng.gen_range(0.5..h - 0.5));
            if world.clearance(p) > radius + 0.1 {
                return Some(p);
            }
        }
        None
    };
    for _ in 0..n {
        for _attempt in 0..100 {
            let Some(p) = free_point(&mut rng) else { break };
            let apart = peds
                .iter()
                .all(|q| (q.position - p).norm() > q.radius + radius + 0.3);
            if !apart
                || (p - start.position()).norm() < robot_r + radius + 1.5
                || (p - goal).norm() < GOAL_CLEARANCE
            {
                continue;
            }
            let Some(g) = free_point(&mut rng) else { break };
            if model == PedestrianModel::SocialForce && (g - goal).norm() < GOAL_CLEARANCE {
                continue;
            }
            let speed = rng.gen_range(0.1..0.8);
            let dir = g - p;
            let velocity = if dir.norm() > 1e-9 {
                dir / dir.norm() * speed
            } else {
                Vec2::zeros()
            };
            peds.push(PedestrianSpec {
                position: p,
                velocity,
                radius,
                goal: Some(g),
            });
            break;
        }
    }
    Scenario {
        name: format!("random_{seed}_{index}"),
        description: format!(
            "generated crowd {index} of seed {seed}: {} {} pedestrians, {} pillars",
            peds.len(),
            match model {
                PedestrianModel::SocialForce => "social_force",
                PedestrianModel::ConstantVelocity => "constant_velocity",
            },
            world.obstacles.len()
        ),
        world,
        start,
        goal,
        pedestrian_model: model,
        pedestrians: peds,
        parameters: Default::default(),
        duration: 90.0,
        hold_s: super::DEFAULT_HOLD_S,
        seed: scenario_seed,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_spec() {
        assert_eq!(
            parse_random_spec("random:20:7"),
            Some(RandomSpec { count: 20, seed: 7 })
        );
        assert_eq!(parse_random_spec("random:x:7"), None);
        assert_eq!(parse_random_spec("scenarios/a.yaml"), None);
    }

    #[test]
    fn generated_scenarios_are_valid_and_deterministic() {
        let a = random_scenarios(RandomSpec { count: 30, seed: 5 });
        let b = random_scenarios(RandomSpec { count: 30, seed: 5 });
        assert_eq!(a, b);
        let mut models = std::collections::BTreeSet::new();
        for s in &a {
            World::new(s.world.bounds, s.world.obstacles.clone()).unwrap();
            assert!(s.world.disc_is_free(s.start.position(), 0.45), "{}", s.name);
            assert!(s.world.in_bounds(s.goal));
            assert!((5..=15).contains(&s.pedestrians.len()), "{}", s.name);
            for (i, p) in s.pedestrians.iter().enumerate() {
                assert!(s.world.clearance(p.position) > p.radius, "{}", s.name);
                assert!(s.world.clearance(p.goal.unwrap()) > p.radius);
                assert!((p.position - s.start.position()).norm() > 0.75);
                assert!((p.position - s.goal).norm() >= GOAL_CLEARANCE, "{}", s.name);
                if s.pedestrian_model == PedestrianModel::SocialForce {
                    assert!(
                        (p.goal.unwrap() - s.goal).norm() >= GOAL_CLEARANCE,
                        "{}",
                        s.name
                    );
                }
                for q in &s.pedestrians[..i] {
                    assert!((p.position - q.position).norm() > p.radius + q.radius);
                }
            }
            models.insert(format!("{:?}", s.pedestrian_model));
        }
        assert_eq!(models.len(), 2, "both models appear");
        assert_ne!(a[0], random_scenario(6, 0));
    }

    /// Regression: `random:200:1` had pedestrians starting on the wheelchair's goal
    /// (0.05 m away) and `social_force` pedestrians walking to it to stand there for good.
    #[test]
    fn nobody_starts_on_or_heads_for_the_wheelchair_goal() {
        let all = random_scenarios(RandomSpec {
            count: 200,
            seed: 1,
        });
        let mut social = 0;
        for s in &all {
            assert!((5..=15).contains(&s.pedestrians.len()), "{}", s.name);
            for p in &s.pedestrians {
                let start_gap = (p.position - s.goal).norm();
                assert!(start_gap >= GOAL_CLEARANCE, "{}: {start_gap:.2} m", s.name);
                if s.pedestrian_model == PedestrianModel::SocialForce {
                    social += 1;
                    let goal_gap = (p.goal.unwrap() - s.goal).norm();
                    assert!(goal_gap >= GOAL_CLEARANCE, "{}: {goal_gap:.2} m", s.name);
                }
            }
        }
        assert!(
            social > 100,
            "the social_force rule was exercised: {social}"
        );
    }
}
