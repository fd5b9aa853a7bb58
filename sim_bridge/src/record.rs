//! The ground truth of a run and the report.json it produces (docs/interfaces.md, "Report
//! file").
//!
//! Every integration step feeds [`RunRecord::observe`], so distances and episodes are measured
//! at the full rate; the time series keeps one [`Sample`] per ground-truth period for plots.
//!
//! Definitions (all centre distances are between the wheelchair's point C and a pedestrian's
//! centre):
//! - `min_distance_m`: least centre distance to any pedestrian over the run (null without any).
//! - `collisions`: episodes (entries) of a centre distance below robot_radius + pedestrian
//!   radius, counted per pedestrian.
//! - `wall_collisions`: episodes of the wheelchair's circle crossing a wall or static polygon
//!   (clearance of C below robot_radius).
//! - `personal_space_intrusion_s`: time during which some centre distance is below
//!   r_c + `personal_space_floor`, r_c = robot_radius + pedestrian radius (docs/thesis.md,
//!   "Personal space": the personal space of eq. 4.16–4.18 vanishes for a standing person;
//!   its floor, Hall's intimate distance 0.45 m by default, is what every pedestrian is owed
//!   at least).
//! - `path_length_m`: length of C's path; `time_to_goal_s`: first time the chair's centre C is
//!   within `xy_goal_tolerance` of the goal. The run goes on for the scenario's `hold_s` after
//!   that, and every figure above includes that time.
//!
//! Extra fields (folla's own, beside the standard ones of docs/interfaces.md; `collisions`
//! keeps its definition):
//! - `contacts`: every collision and wall-collision episode, with the speeds at its entry;
//! - `collisions_by_wheelchair` / `collisions_by_pedestrian`: `collisions` split by who closed
//!   the gap at the entry. The wheelchair "drove in" when its own velocity toward the
//!   pedestrian exceeded [`CLOSING_SPEED_MIN`]; otherwise it stood, moved away or sideways, and
//!   the pedestrian walked into it (a `constant_velocity` pedestrian walks through everything,
//!   a standing wheelchair included). The two always add up to `collisions`.

use crate::comfort::{Comfort, ComfortMeter};
use folla_types::{Obstacle, Pose2, Twist2, Vec2, World};
use serde::{Deserialize, Serialize};

/// Why a run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum EndReason {
    GoalReached,
    DurationElapsed,
    /// Stopped from outside (SIGINT, the runner).
    Stopped,
}

/// One time-series sample.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Sample {
    /// s
    pub t: f64,
    /// Pose of C: x, y, yaw.
    pub pose: [f64; 3],
    /// Point P = C + ε (cos θ, sin θ).
    pub p: [f64; 2],
    /// Applied command: v (m/s), ω (rad/s).
    pub cmd: [f64; 2],
    /// Wheel speeds ω_R, ω_L, rad/s.
    pub wheels: [f64; 2],
    /// Pedestrians: id, x, y, vx, vy, radius.
    pub pedestrians: Vec<(u32, f64, f64, f64, f64, f64)>,
}

/// p50/p99/max of a timing, ms (filled by the runner from the nodes' figures).
pub use folla_types::stats::Percentiles;

/// report.json of one run. The simulator fills the ground-truth fields; `replans`,
/// `max_tracking_error_m`, `controller_step_ms` and `planner_replan_ms` come from the
/// navigation nodes and stay null until the runner sets them.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunReport {
    pub scenario: String,
    pub reached_goal: bool,
    pub time_to_goal_s: Option<f64>,
    pub path_length_m: f64,
    pub min_distance_m: Option<f64>,
    pub collisions: u32,
    pub wall_collisions: u32,
    pub personal_space_intrusion_s: f64,
    pub replans: Option<u32>,
    pub max_tracking_error_m: Option<f64>,
    pub controller_step_ms: Option<Percentiles>,
    pub planner_replan_ms: Option<Percentiles>,
    /// Extra: why the run ended, and when (sim time, s).
    pub end_reason: Option<EndReason>,
    pub sim_time_s: f64,
    /// Extra: least clearance of C to walls and polygons, m.
    pub min_wall_clearance_m: f64,
    /// Extra: the seed of the run.
    pub seed: u64,
    /// Extra: collisions the wheelchair drove into (its closing speed above
    /// [`CLOSING_SPEED_MIN`] at the entry).
    #[serde(default)]
    pub collisions_by_wheelchair: u32,
    /// Extra: collisions a pedestrian walked into (the rest of `collisions`).
    #[serde(default)]
    pub collisions_by_pedestrian: u32,
    /// Extra: every collision and wall-collision episode, in time order.
    #[serde(default)]
    pub contacts: Vec<Contact>,
    /// Extra: the contacts (collisions and wall collisions) that began after the goal was
    /// reached, while the chair waited.
    #[serde(default)]
    pub collisions_after_arrival: u32,
    /// Extra: what the passenger felt (see [`crate::comfort`] for the definitions).
    #[serde(default)]
    pub comfort: Comfort,
    /// Extra: plans whose route passed a pedestrian on the other side than the plan before
    /// (the global planner's count, from its diagnostics; null until the runner sets it).
    #[serde(default)]
    pub side_changes: Option<u32>,
}

/// Speed toward the other body, m/s, above which the wheelchair counts as closing in.
pub const CLOSING_SPEED_MIN: f64 = 0.05;

/// One collision episode (pedestrian or wall), measured at the simulator's full rate.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Contact {
    /// Entry time, s.
    pub t: f64,
    /// How long it lasted, s (until the end of the run when it never ended).
    pub duration_s: f64,
    /// The pedestrian's id; None for a wall or static polygon.
    pub pedestrian_id: Option<u32>,
    /// Least centre distance to the pedestrian, or least wall clearance of C, during the
    /// episode, m.
    pub min_distance_m: f64,
    /// Position of C at the entry (x, y), m.
    pub position: [f64; 2],
    /// Speed of C at the entry, m/s (from its displacement over the last step).
    pub wheelchair_speed: f64,
    /// Component of C's velocity toward the pedestrian (or the nearest wall point) at the
    /// entry, m/s; positive when closing in.
    pub wheelchair_closing_speed: f64,
    /// Component of the pedestrian's velocity toward C at the entry, m/s (0 for walls).
    pub pedestrian_closing_speed: f64,
}

impl Contact {
    /// The wheelchair closed in faster than [`CLOSING_SPEED_MIN`] at the entry.
    pub fn by_wheelchair(&self) -> bool {
        self.wheelchair_closing_speed > CLOSING_SPEED_MIN
    }

    /// One more step inside the episode at time `t`, `d` away (distance or clearance).
    fn continue_at(&mut self, t: f64, d: f64) {
        self.min_distance_m = self.min_distance_m.min(d);
        self.duration_s = t - self.t;
    }
}

impl RunReport {
    /// The report as pretty JSON.
    pub fn to_json(&self) -> Result<String, serde_json::Error> {
        serde_json::to_string_pretty(self)
    }

    /// Writes the report to `path` (e.g. `DIR/report.json`).
    pub fn write_json(&self, path: &std::path::Path) -> std::io::Result<()> {
        let text = self.to_json().map_err(std::io::Error::other)?;
        std::fs::write(path, text + "\n")
    }
}

/// Rules of the record, from the simulator's parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RecordRules {
    pub robot_radius: f64,
    pub epsilon: f64,
    pub personal_space_floor: f64,
    pub xy_goal_tolerance: f64,
    /// Comfort limit of the chair's linear acceleration, m/s²: braking harder than 1.05 × it
    /// counts as an emergency stop.
    pub comfort_accel_limit: f64,
}

/// The ground truth of one run, accumulated step by step.
#[derive(Debug, Clone)]
pub struct RunRecord {
    scenario: String,
    seed: u64,
    goal: Vec2,
    rules: RecordRules,
    samples: Vec<Sample>,
    min_distance: Option<f64>,
    /// Per pedestrian id: the index in `contacts` of its open collision episode.
    in_collision: Vec<(u32, Option<usize>)>,
    /// Index in `contacts` of the open wall episode.
    in_wall: Option<usize>,
    /// Every episode; the report's collision counts are counted from it.
    contacts: Vec<Contact>,
    min_clearance: f64,
    intrusion_s: f64,
    path_length: f64,
    last_c: Option<Vec2>,
    time_to_goal: Option<f64>,
    end: Option<(f64, EndReason)>,
    last_t: f64,
    comfort: ComfortMeter,
}

impl RunRecord {
    pub fn new(scenario: &str, seed: u64, goal: Vec2, rules: RecordRules) -> Self {
        Self {
            scenario: scenario.to_string(),
            seed,
            goal,
            rules,
            samples: Vec::new(),
            min_distance: None,
            in_collision: Vec::new(),
            in_wall: None,
            contacts: Vec::new(),
            min_clearance: f64::INFINITY,
            intrusion_s: 0.0,
            path_length: 0.0,
            last_c: None,
            time_to_goal: None,
            end: None,
            last_t: 0.0,
            comfort: ComfortMeter::new(rules.comfort_accel_limit),
        }
    }

    /// A fresh record for the next leg of a continuing run (see
    /// [`crate::Simulation::begin_leg`]): same scenario, seed and rules, a new goal.
    pub fn next_leg(&self, goal: Vec2) -> Self {
        Self::new(&self.scenario, self.seed, goal, self.rules)
    }

    /// The goal this record counts arrival at.
    pub fn goal(&self) -> Vec2 {
        self.goal
    }

    /// Point P = C + ε (cos θ, sin θ) (section 4.1.2).
    pub fn point_p(&self, pose: &Pose2) -> Vec2 {
        pose.position() + pose.heading() * self.rules.epsilon
    }

    /// Feeds the state at time `t`, `dt` after the previous observation. Returns true when this
    /// observation reaches the goal for the first time.
    pub fn observe(
        &mut self,
        t: f64,
        dt: f64,
        pose: &Pose2,
        world: &World,
        pedestrians: &[Obstacle],
    ) -> bool {
        let c = pose.position();
        self.last_t = t;
        // C's velocity over the last step (zero at the first observation).
        let mut v_c = Vec2::zeros();
        if let Some(prev) = self.last_c {
            self.path_length += (c - prev).norm();
            if dt > 0.0 {
                v_c = (c - prev) / dt;
            }
        }
        self.last_c = Some(c);
        let entry = |pedestrian_id, d: f64, toward: Vec2, other_v: Vec2| {
            let n = if toward.norm() > 1e-12 {
                toward / toward.norm()
            } else {
                Vec2::zeros()
            };
            Contact {
                t,
                duration_s: 0.0,
                pedestrian_id,
                min_distance_m: d,
                position: [c.x, c.y],
                wheelchair_speed: v_c.norm(),
                wheelchair_closing_speed: v_c.dot(&n),
                pedestrian_closing_speed: -other_v.dot(&n),
            }
        };

        let clearance = world.clearance(c);
        self.min_clearance = self.min_clearance.min(clearance);
        let hit_wall = clearance < self.rules.robot_radius;
        self.in_wall = match (hit_wall, self.in_wall) {
            (true, None) => {
                let nearest = world
                    .segments()
                    .iter()
                    .map(|s| s.closest_point(c))
                    .min_by(|a, b| (a - c).norm().total_cmp(&(b - c).norm()))
                    .unwrap_or(c);
                self.contacts
                    .push(entry(None, clearance, nearest - c, Vec2::zeros()));
                Some(self.contacts.len() - 1)
            }
            (true, Some(i)) => {
                self.contacts[i].continue_at(t, clearance);
                Some(i)
            }
            (false, _) => None,
        };

        let mut intruding = false;
        for o in pedestrians {
            let d = (o.position - c).norm();
            self.min_distance = Some(self.min_distance.map_or(d, |m| m.min(d)));
            let r_c = self.rules.robot_radius + o.radius;
            intruding |= d < r_c + self.rules.personal_space_floor;
            let colliding = d < r_c;
            let slot = match self.in_collision.iter().position(|(id, _)| *id == o.id) {
                Some(i) => i,
                None => {
                    self.in_collision.push((o.id, None));
                    self.in_collision.len() - 1
                }
            };
            self.in_collision[slot].1 = match (colliding, self.in_collision[slot].1) {
                (true, None) => {
                    self.contacts
                        .push(entry(Some(o.id), d, o.position - c, o.velocity));
                    Some(self.contacts.len() - 1)
                }
                (true, Some(i)) => {
                    self.contacts[i].continue_at(t, d);
                    Some(i)
                }
                (false, _) => None,
            };
        }
        if intruding {
            self.intrusion_s += dt;
        }
        let reached = self.time_to_goal.is_none()
            && (pose.position() - self.goal).norm() <= self.rules.xy_goal_tolerance;
        if reached {
            self.time_to_goal = Some(t);
        }
        reached
    }

    /// Feeds the twist C moved with over the step that ended at `t` (`dt` long), for the
    /// comfort figures.
    pub fn observe_twist(&mut self, t: f64, dt: f64, twist: Twist2) {
        self.comfort.observe(t, dt, twist.v, twist.omega);
    }

    /// Appends a time-series sample.
    pub fn sample(
        &mut self,
        t: f64,
        pose: &Pose2,
        cmd: Twist2,
        wheels: (f64, f64),
        pedestrians: &[Obstacle],
    ) {
        let p = self.point_p(pose);
        self.samples.push(Sample {
            t,
            pose: [pose.x, pose.y, pose.yaw],
            p: [p.x, p.y],
            cmd: [cmd.v, cmd.omega],
            wheels: [wheels.0, wheels.1],
            pedestrians: pedestrians
                .iter()
                .map(|o| {
                    (
                        o.id,
                        o.position.x,
                        o.position.y,
                        o.velocity.x,
                        o.velocity.y,
                        o.radius,
                    )
                })
                .collect(),
        });
    }

    /// Marks the end of the run (first call wins).
    pub fn end(&mut self, t: f64, reason: EndReason) {
        if self.end.is_none() {
            self.end = Some((t, reason));
        }
    }

    pub fn end_reason(&self) -> Option<EndReason> {
        self.end.map(|e| e.1)
    }

    pub fn samples(&self) -> &[Sample] {
        &self.samples
    }

    pub fn time_to_goal(&self) -> Option<f64> {
        self.time_to_goal
    }

    /// Contacts that began after the goal was reached.
    fn contacts_after_arrival(&self) -> u32 {
        self.time_to_goal.map_or(0, |tg| {
            self.contacts.iter().filter(|k| k.t > tg).count() as u32
        })
    }

    /// report.json as far as the simulator knows it.
    pub fn report(&self) -> RunReport {
        let count =
            |f: &dyn Fn(&Contact) -> bool| self.contacts.iter().filter(|k| f(k)).count() as u32;
        let collisions = count(&|k| k.pedestrian_id.is_some());
        let collisions_by_wheelchair = count(&|k| k.pedestrian_id.is_some() && k.by_wheelchair());
        RunReport {
            scenario: self.scenario.clone(),
            reached_goal: self.time_to_goal.is_some(),
            time_to_goal_s: self.time_to_goal,
            path_length_m: self.path_length,
            min_distance_m: self.min_distance,
            collisions,
            wall_collisions: count(&|k| k.pedestrian_id.is_none()),
            personal_space_intrusion_s: self.intrusion_s,
            replans: None,
            side_changes: None,
            max_tracking_error_m: None,
            controller_step_ms: None,
            planner_replan_ms: None,
            end_reason: self.end_reason(),
            sim_time_s: self.end.map_or(self.last_t, |e| e.0),
            min_wall_clearance_m: self.min_clearance,
            seed: self.seed,
            collisions_by_wheelchair,
            collisions_by_pedestrian: collisions - collisions_by_wheelchair,
            contacts: self.contacts.clone(),
            collisions_after_arrival: self.contacts_after_arrival(),
            comfort: self.comfort.comfort(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rules() -> RecordRules {
        RecordRules {
            robot_radius: 0.45,
            epsilon: 0.25,
            personal_space_floor: 0.45,
            xy_goal_tolerance: 0.25,
            comfort_accel_limit: 0.3,
        }
    }

    #[test]
    fn episodes_intrusion_and_goal() {
        let world = World::new([0.0, 0.0, 10.0, 5.0], vec![]).unwrap();
        let mut r = RunRecord::new("t", 1, Vec2::new(5.2, 2.5), rules());
        let dt = 0.1;
        // C moves along y = 2.5 from x = 1 to x = 5 at 1 m/s; a pedestrian stands at (3, 2.5)
        // but steps away during [1.9, 2.1) while C passes it (two collision episodes).
        let mut reached_at = None;
        for k in 0..=40 {
            let t = k as f64 * dt;
            let pose = Pose2::new(1.0 + t, 2.5, 0.0);
            let ped_y = if (1.85..2.05).contains(&t) { 4.5 } else { 2.5 };
            let ped = Obstacle::new(7, Vec2::new(3.0, ped_y), Vec2::zeros(), 0.3);
            if r.observe(t, dt, &pose, &world, &[ped]) {
                reached_at = Some(t);
            }
        }
        let rep = r.report();
        assert_eq!(rep.collisions, 2);
        // C drove into the standing person first; the second time the person stepped back
        // in (at x = 3) just behind C (at x = 3.05), which was driving away from them.
        assert_eq!(rep.collisions_by_wheelchair, 1);
        assert_eq!(rep.collisions_by_pedestrian, 1);
        assert_eq!(rep.contacts.len(), 2);
        for k in &rep.contacts {
            assert_eq!(k.pedestrian_id, Some(7));
            assert!((k.wheelchair_speed - 1.0).abs() < 1e-9, "{k:?}");
        }
        assert!((rep.contacts[0].wheelchair_closing_speed - 1.0).abs() < 1e-9);
        assert!((rep.contacts[1].wheelchair_closing_speed + 1.0).abs() < 1e-9);
        // First entry: C at x = 1 + t within 0.75 of x = 3, i.e. t = 1.3.
        assert!(
            (rep.contacts[0].t - 1.3).abs() < 1e-9,
            "{:?}",
            rep.contacts[0]
        );
        // Closest: t = 2.1, C at x = 3.1, 0.1 m from the pedestrian.
        assert!((rep.min_distance_m.unwrap() - 0.1).abs() < 1e-9);
        assert_eq!(rep.wall_collisions, 0);
        assert!((rep.path_length_m - 4.0).abs() < 1e-9);
        // Goal (5.2, 2.5) reached by C within 0.25 m from t = 4.0 (C.x = 5.0); P, 0.25 m
        // ahead, was within that tolerance from t = 3.7 already.
        assert!((reached_at.unwrap() - 4.0).abs() < 1e-9);
        assert_eq!(rep.collisions_after_arrival, 0);
        assert!(rep.reached_goal);
        // Intrusion: |x_C − 3| < 1.2 except while the pedestrian is away; steps of 0.1 s.
        let expected: f64 = (0..=40)
            .map(|k| k as f64 * dt)
            .filter(|t| !(1.85..2.05).contains(t) && (1.0 + t - 3.0f64).abs() < 1.2)
            .count() as f64
            * dt;
        assert!((rep.personal_space_intrusion_s - expected).abs() < 1e-9);
        let json = rep.to_json().unwrap();
        for key in [
            "\"scenario\"",
            "\"reached_goal\"",
            "\"time_to_goal_s\"",
            "\"path_length_m\"",
            "\"min_distance_m\"",
            "\"collisions\"",
            "\"wall_collisions\"",
            "\"personal_space_intrusion_s\"",
            "\"replans\"",
            "\"max_tracking_error_m\"",
            "\"controller_step_ms\"",
            "\"planner_replan_ms\"",
        ] {
            assert!(json.contains(key), "{key} missing from {json}");
        }
    }

    #[test]
    fn a_pedestrian_walking_into_a_standing_wheelchair_is_counted_apart() {
        let world = World::new([0.0, 0.0, 10.0, 5.0], vec![]).unwrap();
        let mut r = RunRecord::new("t", 1, Vec2::new(9.0, 4.0), rules());
        let dt = 0.01;
        let pose = Pose2::new(5.0, 2.5, 0.0);
        // A pedestrian walks at 0.5 m/s from x = 2 through the standing wheelchair at x = 5,
        // then the wheelchair drives at 0.4 m/s into a second, standing one at (8, 2.5).
        for k in 0..=1500 {
            let t = k as f64 * dt;
            let pose = if t < 8.0 {
                pose
            } else {
                Pose2::new(5.0 + 0.4 * (t - 8.0), 2.5, 0.0)
            };
            let walker = Obstacle::new(1, Vec2::new(2.0 + 0.5 * t, 2.5), Vec2::new(0.5, 0.0), 0.3);
            let stander = Obstacle::new(2, Vec2::new(8.0, 2.5), Vec2::zeros(), 0.3);
            r.observe(
                t,
                if k == 0 { 0.0 } else { dt },
                &pose,
                &world,
                &[walker, stander],
            );
        }
        let rep = r.report();
        assert_eq!(rep.collisions, 2, "{:?}", rep.contacts);
        assert_eq!(rep.collisions_by_pedestrian, 1);
        assert_eq!(rep.collisions_by_wheelchair, 1);
        let walked = &rep.contacts[0];
        assert_eq!(walked.pedestrian_id, Some(1));
        assert!(walked.wheelchair_speed < 1e-9 && walked.wheelchair_closing_speed.abs() < 1e-9);
        assert!((walked.pedestrian_closing_speed - 0.5).abs() < 1e-9);
        // Entered at x_ped = 5 − 0.75, i.e. t = 4.5; left at x_ped = 5.75, t = 7.5.
        assert!((walked.t - 4.5).abs() < 0.011, "{walked:?}");
        assert!((walked.duration_s - 3.0).abs() < 0.03, "{walked:?}");
        assert!(walked.min_distance_m < 0.01);
        let driven = &rep.contacts[1];
        assert_eq!(driven.pedestrian_id, Some(2));
        assert!(
            (driven.wheelchair_closing_speed - 0.4).abs() < 1e-6,
            "{driven:?}"
        );
        assert_eq!(driven.pedestrian_closing_speed, 0.0);
    }

    #[test]
    fn wall_episodes_count_entries() {
        let world = World::new([0.0, 0.0, 10.0, 5.0], vec![]).unwrap();
        let mut r = RunRecord::new("t", 1, Vec2::new(9.0, 9.0), rules());
        for (k, y) in [2.5, 0.3, 0.2, 2.0, 4.8, 2.5].iter().enumerate() {
            r.observe(k as f64, 1.0, &Pose2::new(5.0, *y, 0.0), &world, &[]);
        }
        let rep = r.report();
        assert_eq!(rep.wall_collisions, 2);
        assert_eq!(rep.contacts.len(), 2);
        let [bottom, top] = [&rep.contacts[0], &rep.contacts[1]];
        assert_eq!(bottom.pedestrian_id, None);
        // y 2.5 → 0.3 in 1 s: 2.2 m/s toward the bottom wall; then 0.2 (deepest), 1 s long.
        assert!(
            (bottom.wheelchair_closing_speed - 2.2).abs() < 1e-9,
            "{bottom:?}"
        );
        assert!((bottom.min_distance_m - 0.2).abs() < 1e-12);
        assert!((bottom.duration_s - 1.0).abs() < 1e-12);
        // y 2.0 → 4.8 toward the top wall (clearance 0.2).
        assert!((top.wheelchair_closing_speed - 2.8).abs() < 1e-9, "{top:?}");
        assert!((top.t - 4.0).abs() < 1e-12);
        assert!((rep.min_wall_clearance_m - 0.2).abs() < 1e-12);
        assert_eq!(rep.min_distance_m, None);
        assert!(!rep.reached_goal && rep.time_to_goal_s.is_none());
    }
}
