//! Scenario files (docs/interfaces.md, "Scenario file"): loading into typed structs, with
//! errors that name the file, line, field and reason, and the `random:N:SEED` crowd generator.
//!
//! Loading has two passes. serde_yaml_ng parses the text into raw structs (`deny_unknown_fields`):
//! syntax errors, wrong types, missing and unknown keys and unknown pedestrian models come back
//! with serde_yaml_ng's own line, column and key path. The typed checks that follow (start inside a
//! wall, goal outside the bounds, negative radius, clockwise polygon, …) know the key path of
//! the offending value; [`locate`] finds its line by running serde_yaml_ng once more over the text
//! with a seed that fails exactly at that path, so serde_yaml_ng reports where it stood.

mod error;
mod locate;
mod random;

pub use error::{ScenarioError, ScenarioErrorKind};
pub use locate::locate;
pub use random::{
    parse_random_origin, parse_random_spec, random_scenario, random_scenarios, square, RandomSpec,
    GOAL_CLEARANCE,
};

use folla_types::{Polygon, Pose2, Vec2, WheelchairGeometry, World, WorldError};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::Path;

/// How the scenario's pedestrians move.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PedestrianModel {
    /// Straight lines at the given velocity, as in the thesis (section 3.1.3, ch. 6). People
    /// walk through walls and each other.
    ConstantVelocity,
    /// Helbing–Molnár social force: goal attraction, repulsion from each other, from walls and
    /// polygons, and from the wheelchair.
    SocialForce,
}

/// One pedestrian as the scenario describes it at t = 0.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PedestrianSpec {
    /// Initial position, m, `map`.
    pub position: Vec2,
    /// Velocity, m/s: the constant velocity, or for `social_force` the initial velocity whose
    /// norm is the desired speed.
    pub velocity: Vec2,
    /// Body radius, m (0.30 in the thesis's scenarios).
    pub radius: f64,
    /// Goal for `social_force`; without one the pedestrian keeps its initial velocity as the
    /// desired velocity (zero: stands).
    pub goal: Option<Vec2>,
}

/// Per-node parameter overrides: node name → parameter name → YAML value.
pub type ParameterOverrides = BTreeMap<String, BTreeMap<String, serde_yaml_ng::Value>>;

/// A validated scenario.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Scenario {
    pub name: String,
    pub description: String,
    /// Border walls and static polygons.
    pub world: World,
    /// Initial wheelchair pose (point C, base_link), `map`.
    pub start: Pose2,
    /// Goal position, `map` (reached by the chair's centre C within `xy_goal_tolerance`).
    pub goal: Vec2,
    pub pedestrian_model: PedestrianModel,
    pub pedestrians: Vec<PedestrianSpec>,
    /// `parameters:` overrides for the runner, kept as YAML values.
    pub parameters: ParameterOverrides,
    /// Simulated time before the run gives up, s.
    pub duration: f64,
    /// Simulated time the run goes on after the goal is reached, s: what happens to the
    /// people around a waiting chair counts too.
    pub hold_s: f64,
    /// Seed of every random stream of the run.
    pub seed: u64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawScenario {
    name: String,
    #[serde(default)]
    description: String,
    world: RawWorld,
    wheelchair: RawWheelchair,
    #[serde(default)]
    pedestrians: Option<RawPedestrians>,
    #[serde(default)]
    parameters: ParameterOverrides,
    duration: f64,
    #[serde(default = "default_hold_s")]
    hold_s: f64,
    seed: u64,
}

/// The scenarios' default `hold_s`, s.
pub const DEFAULT_HOLD_S: f64 = 10.0;

fn default_hold_s() -> f64 {
    DEFAULT_HOLD_S
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawWorld {
    bounds: [f64; 4],
    #[serde(default)]
    obstacles: Vec<Vec<[f64; 2]>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawWheelchair {
    start: [f64; 3],
    goal: [f64; 2],
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawPedestrians {
    model: PedestrianModel,
    #[serde(default)]
    list: Vec<RawPedestrian>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawPedestrian {
    position: [f64; 2],
    #[serde(default)]
    velocity: [f64; 2],
    radius: f64,
    #[serde(default)]
    goal: Option<[f64; 2]>,
}

fn v2(a: [f64; 2]) -> Vec2 {
    Vec2::new(a[0], a[1])
}

fn fmt_pt(p: Vec2) -> String {
    format!("({}, {})", p.x, p.y)
}

impl Scenario {
    /// Reads and validates a scenario file; the wheelchair radius is the default one (0.45 m,
    /// [`WheelchairGeometry::default`]).
    pub fn load(path: &Path) -> Result<Self, ScenarioError> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| ScenarioError::io(&file, &e))?;
        Self::from_yaml_str(&text, &file)
    }

    /// Parses and validates scenario text; `file` names it in errors.
    pub fn from_yaml_str(text: &str, file: &str) -> Result<Self, ScenarioError> {
        Self::from_yaml_str_with_radius(text, file, WheelchairGeometry::default().radius)
    }

    /// As [`Scenario::from_yaml_str`], checking the start against a wheelchair of `robot_radius`.
    pub fn from_yaml_str_with_radius(
        text: &str,
        file: &str,
        robot_radius: f64,
    ) -> Result<Self, ScenarioError> {
        let raw: RawScenario =
            serde_yaml_ng::from_str(text).map_err(|e| ScenarioError::from_yaml(file, &e))?;
        Self::from_raw(raw, robot_radius)
            .map_err(|(field, reason)| ScenarioError::semantic(file, text, &field, reason))
    }

    fn from_raw(raw: RawScenario, robot_radius: f64) -> Result<Self, (String, String)> {
        let bad = |field: &str, reason: String| Err((field.to_string(), reason));
        if raw.name.trim().is_empty() {
            return bad("name", "must not be empty".into());
        }
        if !(raw.duration.is_finite() && raw.duration > 0.0) {
            return bad(
                "duration",
                format!(
                    "must be a finite number of seconds > 0 (got {})",
                    raw.duration
                ),
            );
        }
        if !(raw.hold_s.is_finite() && raw.hold_s >= 0.0) {
            return bad(
                "hold_s",
                format!(
                    "must be a finite number of seconds >= 0 (got {})",
                    raw.hold_s
                ),
            );
        }
        let polygons: Vec<Polygon> = raw
            .world
            .obstacles
            .iter()
            .map(|vs| Polygon::new(vs.iter().copied().map(v2).collect()))
            .collect();
        let world = World::new(raw.world.bounds, polygons).map_err(|e| match e {
            WorldError::BadBounds(..) => ("world.bounds".to_string(), e.to_string()),
            WorldError::TooFewVertices { index, .. }
            | WorldError::NonFiniteVertex { index }
            | WorldError::NotCounterClockwise { index } => {
                (format!("world.obstacles[{index}]"), e.to_string())
            }
        })?;

        let [sx, sy, syaw] = raw.wheelchair.start;
        let start = Pose2::new(sx, sy, syaw);
        if !start.is_finite() {
            return bad("wheelchair.start", "x, y and yaw must be finite".into());
        }
        let clearance = world.clearance(start.position());
        if clearance < robot_radius {
            let what = if !world.in_bounds(start.position()) {
                "outside the bounds".to_string()
            } else if let Some(i) = world
                .obstacles
                .iter()
                .position(|o| o.contains(start.position()))
            {
                format!("inside static polygon world.obstacles[{i}]")
            } else {
                format!("{clearance:.3} m from a wall or polygon")
            };
            return bad(
                "wheelchair.start",
                format!(
                    "the start {} is {what}: the wheelchair disc of radius {robot_radius} m \
                     must lie in free space",
                    fmt_pt(start.position())
                ),
            );
        }
        let goal = v2(raw.wheelchair.goal);
        check_point_free(&world, goal).map_err(|r| {
            (
                "wheelchair.goal".to_string(),
                format!("the goal {} is {r}", fmt_pt(goal)),
            )
        })?;

        let (pedestrian_model, raw_peds) = match raw.pedestrians {
            Some(p) => (p.model, p.list),
            None => (PedestrianModel::ConstantVelocity, Vec::new()),
        };
        let mut pedestrians = Vec::with_capacity(raw_peds.len());
        for (i, p) in raw_peds.into_iter().enumerate() {
            let at = |f: &str| format!("pedestrians.list[{i}].{f}");
            if !(p.radius.is_finite() && p.radius > 0.0) {
                return Err((
                    at("radius"),
                    format!("must be a finite radius > 0 m (got {})", p.radius),
                ));
            }
            let position = v2(p.position);
            check_point_free(&world, position).map_err(|r| {
                (
                    at("position"),
                    format!("the pedestrian position {} is {r}", fmt_pt(position)),
                )
            })?;
            let velocity = v2(p.velocity);
            if !(velocity.x.is_finite() && velocity.y.is_finite()) {
                return Err((at("velocity"), "must be finite".into()));
            }
            let goal = p.goal.map(v2);
            if let Some(g) = goal {
                check_point_free(&world, g).map_err(|r| {
                    (
                        at("goal"),
                        format!("the pedestrian goal {} is {r}", fmt_pt(g)),
                    )
                })?;
            }
            pedestrians.push(PedestrianSpec {
                position,
                velocity,
                radius: p.radius,
                goal,
            });
        }
        Ok(Self {
            name: raw.name,
            description: raw.description,
            world,
            start,
            goal,
            pedestrian_model,
            pedestrians,
            parameters: raw.parameters,
            duration: raw.duration,
            hold_s: raw.hold_s,
            seed: raw.seed,
        })
    }
}

/// Ok when `p` is finite, strictly inside the bounds and outside every polygon; else why not.
fn check_point_free(world: &World, p: Vec2) -> Result<(), String> {
    if !(p.x.is_finite() && p.y.is_finite()) {
        return Err("not finite".into());
    }
    if !world.in_bounds(p) {
        let [x0, y0, x1, y1] = world.bounds;
        return Err(format!("outside the bounds [{x0}, {y0}, {x1}, {y1}]"));
    }
    if let Some(i) = world.obstacles.iter().position(|o| o.contains(p)) {
        return Err(format!("inside static polygon world.obstacles[{i}]"));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    const GOOD: &str = "\
name: t
description: d
world:
  bounds: [0.0, 0.0, 10.0, 5.0]
  obstacles:
    - [[4.0, 0.0], [5.0, 0.0], [5.0, 1.0], [4.0, 1.0]]
wheelchair:
  start: [0.5, 2.0, 0.0]
  goal: [7.0, 2.0]
pedestrians:
  model: constant_velocity
  list:
    - {position: [3.0, 1.5], velocity: [0.1, 0.0], radius: 0.3}
    - {position: [3.0, 2.5], velocity: [0.1, 0.0], radius: 0.3, goal: [9.0, 2.5]}
parameters:
  mpc_controller: {epsilon_max: 1.0}
duration: 60.0
seed: 1
";

    #[test]
    fn contract_example_loads() {
        let s = Scenario::from_yaml_str(GOOD, "good.yaml").unwrap();
        assert_eq!(s.name, "t");
        assert_eq!(s.world.obstacles.len(), 1);
        assert_eq!(s.start, Pose2::new(0.5, 2.0, 0.0));
        assert_eq!(s.pedestrians.len(), 2);
        assert_eq!(s.pedestrians[1].goal, Some(Vec2::new(9.0, 2.5)));
        assert_eq!(s.pedestrian_model, PedestrianModel::ConstantVelocity);
        let eps = &s.parameters["mpc_controller"]["epsilon_max"];
        assert_eq!(eps.as_f64(), Some(1.0));
        assert_eq!(s.seed, 1);
    }

    #[test]
    fn pedestrians_section_is_optional() {
        let text =
            GOOD.split("pedestrians:").next().unwrap().to_string() + "duration: 10.0\nseed: 3\n";
        let s = Scenario::from_yaml_str(&text, "x.yaml").unwrap();
        assert!(s.pedestrians.is_empty());
    }
}
