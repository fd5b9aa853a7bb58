//! The simulation core that both the `folla_sim` node (real time, `--rate X`) and the headless
//! runner (lockstep) drive. Time comes in as an argument; nothing here reads a clock.
//!
//! State advances in fixed steps of 1/`integration_rate_hz`; step k is at t = k·dt exactly
//! (no accumulated float drift). Outputs become due at multiples of their periods — odometry at
//! `odom_rate_hz`, both scans at `scan_rate_hz`, ground truth at `ground_truth_rate_hz` — and
//! are emitted, stamped with the step time, by the first step at or after their due time.

use crate::geometry::StaticScene;
use crate::lidar::{LaserScan, Lidar};
use crate::params::SimParams;
use crate::pedestrians::{Crowd, RobotDisc};
use crate::record::{EndReason, RecordRules, RunRecord, RunReport};
use crate::scenario::Scenario;
use crate::wheelchair::{CommandOutcome, Wheelchair};
use folla_types::{
    GridError, GridMap, NodeParameters, Obstacle, ParamError, Pose2, Twist2, Vec2, World,
};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use thiserror::Error;

/// Why a simulation cannot start.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum SimError {
    #[error(transparent)]
    Params(#[from] ParamError),
    #[error("cannot render /map: {0}")]
    Map(#[from] GridError),
}

/// Odometry as a base driver reports it: odom ≡ map here (map → odom is the identity).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OdometrySample {
    pub stamp: f64,
    /// Pose of base_link (point C) in odom.
    pub pose: Pose2,
    /// Twist in base_link.
    pub twist: Twist2,
    /// (ω_R, ω_L), rad/s.
    pub wheel_speeds: (f64, f64),
}

/// Something that became due while advancing.
#[derive(Debug, Clone, PartialEq)]
pub enum SimEvent {
    /// `/odom` and the `/tf` odom → base_link.
    Odometry(OdometrySample),
    /// `/scan_front` or `/scan_rear` (by `frame_id`).
    Scan(LaserScan),
    /// `/sim/pedestrians`.
    Pedestrians {
        stamp: f64,
        obstacles: Vec<Obstacle>,
    },
    /// The run ended; nothing follows.
    Ended { stamp: f64, reason: EndReason },
}

/// A static transform for `/tf_static`.
#[derive(Debug, Clone, PartialEq)]
pub struct StaticTransform {
    pub parent: &'static str,
    pub child: String,
    pub pose: Pose2,
}

/// Index of the RNG streams (ChaCha8 stream ids), one per consumer, so that turning one noise
/// source on or off leaves the others' draws unchanged.
const STREAM_HEADING: u64 = 1;
const STREAM_LIDAR_FRONT: u64 = 2;
const STREAM_LIDAR_REAR: u64 = 3;

/// One simulated run.
#[derive(Debug)]
pub struct Simulation {
    params: SimParams,
    scenario_name: String,
    duration: f64,
    /// Time the run goes on after the goal is reached, s.
    hold_s: f64,
    world: World,
    scene: StaticScene,
    map: GridMap,
    wheelchair: Wheelchair,
    crowd: Crowd,
    lidars: [Lidar; 2],
    rng_heading: ChaCha8Rng,
    rng_lidar: [ChaCha8Rng; 2],
    record: RunRecord,
    dt: f64,
    step: u64,
    started: bool,
    next_odom: u64,
    next_scan: u64,
    next_truth: u64,
    ended: Option<EndReason>,
}

fn stream(seed: u64, id: u64) -> ChaCha8Rng {
    let mut r = ChaCha8Rng::seed_from_u64(seed);
    r.set_stream(id);
    r
}

impl Simulation {
    /// A run of `scenario` with its own seed.
    pub fn new(scenario: &Scenario, params: SimParams) -> Result<Self, SimError> {
        Self::with_seed(scenario, params, scenario.seed)
    }

    /// A run of `scenario` with an explicit seed (overriding the scenario's).
    pub fn with_seed(scenario: &Scenario, params: SimParams, seed: u64) -> Result<Self, SimError> {
        params.validate()?;
        let map = GridMap::from_world(&scenario.world, params.map_resolution)?;
        let rules = RecordRules {
            robot_radius: params.robot_radius,
            epsilon: params.epsilon,
            personal_space_floor: params.personal_space_floor,
            xy_goal_tolerance: params.xy_goal_tolerance,
            comfort_accel_limit: params.comfort_accel_limit,
        };
        Ok(Self {
            scenario_name: scenario.name.clone(),
            duration: scenario.duration,
            hold_s: scenario.hold_s,
            world: scenario.world.clone(),
            scene: StaticScene::new(&scenario.world),
            map,
            wheelchair: Wheelchair::new(scenario.start, &params),
            crowd: Crowd::new(scenario, &params),
            lidars: Lidar::pair(&params),
            rng_heading: stream(seed, STREAM_HEADING),
            rng_lidar: [
                stream(seed, STREAM_LIDAR_FRONT),
                stream(seed, STREAM_LIDAR_REAR),
            ],
            record: RunRecord::new(&scenario.name, seed, scenario.goal, rules),
            dt: params.dt(),
            step: 0,
            started: false,
            next_odom: 0,
            next_scan: 0,
            next_truth: 0,
            ended: None,
            params,
        })
    }

    /// Current simulated time, s.
    pub fn time(&self) -> f64 {
        self.step as f64 * self.dt
    }

    pub fn params(&self) -> &SimParams {
        &self.params
    }

    pub fn scenario_name(&self) -> &str {
        &self.scenario_name
    }

    pub fn world(&self) -> &World {
        &self.world
    }

    /// The `/map` grid (rendered once).
    pub fn map(&self) -> &GridMap {
        &self.map
    }

    pub fn wheelchair(&self) -> &Wheelchair {
        &self.wheelchair
    }

    pub fn crowd(&self) -> &Crowd {
        &self.crowd
    }

    pub fn lidars(&self) -> &[Lidar; 2] {
        &self.lidars
    }

    pub fn scene(&self) -> &StaticScene {
        &self.scene
    }

    pub fn record(&self) -> &RunRecord {
        &self.record
    }

    /// report.json as far as the simulator knows it.
    pub fn report(&self) -> RunReport {
        self.record.report()
    }

    /// Ends the current leg of a continuing run (a soak: one goal after another) and starts
    /// the next, towards `goal`, at the current time: the world, the chair and the crowd go
    /// on, the record starts afresh. Returns the finished leg's report (its times are the
    /// run's). Keeps memory bounded by the longest leg, whatever the run's length.
    pub fn begin_leg(&mut self, goal: Vec2) -> RunReport {
        let next = self.record.next_leg(goal);
        std::mem::replace(&mut self.record, next).report()
    }

    /// Gives pedestrian `id` a new goal (social force walks to it; a constant-velocity
    /// pedestrian ignores goals). False when there is no such pedestrian.
    pub fn set_pedestrian_goal(&mut self, id: u32, goal: Vec2) -> bool {
        self.crowd.set_goal(id, goal)
    }

    /// Why the run ended, if it did.
    pub fn ended(&self) -> Option<EndReason> {
        self.ended
    }

    /// `/tf_static`: base_link → laser_front, base_link → laser_rear, map → odom (identity).
    pub fn static_transforms(&self) -> Vec<StaticTransform> {
        let mut v: Vec<StaticTransform> = self
            .lidars
            .iter()
            .map(|l| StaticTransform {
                parent: "base_link",
                child: l.frame_id.clone(),
                pose: l.mount,
            })
            .collect();
        v.push(StaticTransform {
            parent: "map",
            child: "odom".to_string(),
            pose: Pose2::default(),
        });
        v
    }

    /// A `/cmd_vel` received at time `t`. NaN/inf commands are refused (the caller logs the
    /// warning); the previous command stays in force.
    pub fn set_command(&mut self, t: f64, cmd: Twist2) -> CommandOutcome {
        self.wheelchair.set_command(t, cmd)
    }

    /// Ends the run from outside (SIGINT, the runner) at time `t`.
    pub fn stop(&mut self, t: f64) {
        if self.ended.is_none() {
            self.ended = Some(EndReason::Stopped);
            self.record.end(t, EndReason::Stopped);
        }
    }

    /// Advances to time `t` (no-op when `t` is not ahead) and returns the outputs that became
    /// due, in time order. After the run ends (goal, duration) the last output is `Ended` and
    /// later calls return nothing.
    pub fn advance_to(&mut self, t: f64) -> Vec<SimEvent> {
        let mut out = Vec::new();
        if self.ended.is_some() {
            return out;
        }
        if !self.started {
            self.started = true;
            self.observe(0.0);
            self.emit_due(&mut out);
            if self.check_end(&mut out) {
                return out;
            }
        }
        while ((self.step + 1) as f64) * self.dt <= t + 1e-9 {
            let t0 = self.time();
            let pose = self.wheelchair.pose();
            let twist = self.wheelchair.command_at(t0);
            let robot = RobotDisc {
                position: pose.position(),
                velocity: pose.heading() * twist.v,
                radius: self.params.robot_radius,
            };
            self.crowd.step(self.dt, &robot);
            self.wheelchair.step(t0, self.dt, &mut self.rng_heading);
            self.step += 1;
            self.observe(self.dt);
            self.emit_due(&mut out);
            if self.check_end(&mut out) {
                break;
            }
        }
        out
    }

    fn observe(&mut self, dt: f64) {
        let t = self.time();
        let pose = self.wheelchair.pose();
        let peds = self.crowd.obstacles();
        self.record.observe(t, dt, &pose, &self.world, &peds);
        self.record.observe_twist(t, dt, self.wheelchair.twist());
    }

    fn check_end(&mut self, out: &mut Vec<SimEvent>) -> bool {
        let t = self.time();
        let reason = if let Some(reached) = self.record.time_to_goal() {
            (t >= reached + self.hold_s - 1e-9).then_some(EndReason::GoalReached)
        } else if t >= self.duration - 1e-9 {
            Some(EndReason::DurationElapsed)
        } else {
            None
        };
        if let Some(reason) = reason {
            self.ended = Some(reason);
            self.record.end(t, reason);
            out.push(SimEvent::Ended { stamp: t, reason });
            true
        } else {
            false
        }
    }

    /// Whether event `n` of a `rate_hz` stream is due at the current step.
    fn due(&self, n: u64, rate_hz: f64) -> bool {
        n as f64 / rate_hz <= self.time() + 1e-9
    }

    fn emit_due(&mut self, out: &mut Vec<SimEvent>) {
        let t = self.time();
        let pose = self.wheelchair.pose();
        if self.due(self.next_odom, self.params.odom_rate_hz) {
            while self.due(self.next_odom, self.params.odom_rate_hz) {
                self.next_odom += 1;
            }
            out.push(SimEvent::Odometry(OdometrySample {
                stamp: t,
                pose,
                twist: self.wheelchair.twist(),
                wheel_speeds: self.wheelchair.wheel_speeds(),
            }));
        }
        let truth_due = self.due(self.next_truth, self.params.ground_truth_rate_hz);
        let scan_due = self.due(self.next_scan, self.params.scan_rate_hz);
        if !(truth_due || scan_due) {
            return;
        }
        let peds = self.crowd.obstacles();
        if scan_due {
            while self.due(self.next_scan, self.params.scan_rate_hz) {
                self.next_scan += 1;
            }
            for (lidar, rng) in self.lidars.iter().zip(self.rng_lidar.iter_mut()) {
                out.push(SimEvent::Scan(lidar.scan(&self.scene, pose, &peds, t, rng)));
            }
        }
        if truth_due {
            while self.due(self.next_truth, self.params.ground_truth_rate_hz) {
                self.next_truth += 1;
            }
            let cmd = self.wheelchair.twist();
            let wheels = self.wheelchair.wheel_speeds();
            self.record.sample(t, &pose, cmd, wheels, &peds);
            out.push(SimEvent::Pedestrians {
                stamp: t,
                obstacles: peds,
            });
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::{Scenario, DEFAULT_HOLD_S};
    use folla_types::Vec2;

    const HALL: &str = "\
name: hall
world: {bounds: [0.0, 0.0, 10.0, 5.0]}
wheelchair: {start: [1.0, 2.5, 0.0], goal: [8.0, 2.5]}
pedestrians:
  model: constant_velocity
  list:
    - {position: [6.0, 1.0], velocity: [0.1, 0.0], radius: 0.3}
duration: 30.0
seed: 4
";

    #[test]
    fn outputs_come_at_their_rates_with_exact_stamps() {
        let s = Scenario::from_yaml_str(HALL, "hall.yaml").unwrap();
        let mut sim = Simulation::new(&s, SimParams::default()).unwrap();
        let out = sim.advance_to(1.0);
        let odom: Vec<f64> = out
            .iter()
            .filter_map(|o| match o {
                SimEvent::Odometry(s) => Some(s.stamp),
                _ => None,
            })
            .collect();
        assert_eq!(odom.len(), 51); // 0, 0.02, …, 1.0
        let scans: Vec<(f64, String)> = out
            .iter()
            .filter_map(|o| match o {
                SimEvent::Scan(s) => Some((s.stamp, s.frame_id.clone())),
                _ => None,
            })
            .collect();
        assert_eq!(scans.len(), 2 * 16); // 0, 1/15, …, 15/15 for both lidars
        for (k, pair) in scans.chunks(2).enumerate() {
            assert!((pair[0].0 - k as f64 / 15.0).abs() < 1e-9, "{pair:?}");
            assert_eq!(pair[0].1, "laser_front");
            assert_eq!(pair[1].1, "laser_rear");
        }
        let truth = out
            .iter()
            .filter(|o| matches!(o, SimEvent::Pedestrians { .. }))
            .count();
        assert_eq!(truth, 11);
        assert!((sim.time() - 1.0).abs() < 1e-9);
        // Nothing repeats on a second call for the same time.
        assert!(sim.advance_to(1.0).is_empty());
        assert_eq!(sim.static_transforms().len(), 3);
        assert_eq!(sim.map().resolution(), 0.05);
    }

    #[test]
    fn a_new_leg_starts_a_fresh_record_and_people_take_new_goals() {
        let text = HALL.replace("goal: [8.0, 2.5]", "goal: [3.0, 2.5]");
        let mut s = Scenario::from_yaml_str(&text, "hall.yaml").unwrap();
        s.hold_s = 1e9;
        s.pedestrian_model = crate::scenario::PedestrianModel::SocialForce;
        s.pedestrians = vec![crate::scenario::PedestrianSpec {
            position: Vec2::new(8.0, 4.0),
            velocity: Vec2::zeros(),
            radius: 0.3,
            goal: None,
        }];
        let mut sim = Simulation::new(&s, SimParams::default()).unwrap();
        let mut t = 0.0;
        while !sim.report().reached_goal && t < 10.0 {
            sim.set_command(t, Twist2::new(0.5, 0.0));
            t += 0.1;
            sim.advance_to(t);
        }
        let first = sim.begin_leg(Vec2::new(6.0, 2.5));
        assert!(first.reached_goal, "{first:?}");
        assert!(first.time_to_goal_s.unwrap() < t + 1e-9);
        // The chair, the clock and the crowd go on; the record starts afresh.
        assert!(!sim.report().reached_goal);
        assert_eq!(sim.record().goal(), Vec2::new(6.0, 2.5));
        assert!(sim.record().samples().is_empty());
        assert!(sim.set_pedestrian_goal(0, Vec2::new(8.0, 1.0)));
        assert!(!sim.set_pedestrian_goal(7, Vec2::new(8.0, 1.0)));
        while !sim.report().reached_goal && t < 20.0 {
            sim.set_command(t, Twist2::new(0.5, 0.0));
            t += 0.1;
            sim.advance_to(t);
        }
        let second = sim.report();
        assert!(second.reached_goal, "{second:?}");
        assert!(
            second.time_to_goal_s.unwrap() > first.time_to_goal_s.unwrap() + 5.0,
            "{second:?}"
        );
        assert!(sim.ended().is_none());
        // The person walked towards the new goal.
        let p = &sim.crowd().pedestrians()[0];
        assert!(p.position.y < 3.0, "{:?}", p.position);
    }

    #[test]
    fn drives_to_the_goal_holds_there_and_ends() {
        let s = Scenario::from_yaml_str(HALL, "hall.yaml").unwrap();
        assert_eq!(s.hold_s, DEFAULT_HOLD_S);
        let mut sim = Simulation::new(&s, SimParams::default()).unwrap();
        let mut ended = None;
        let mut t = 0.0;
        while ended.is_none() && t < 40.0 {
            // Drive on until the goal counts as reached, then wait there.
            let v = if sim.report().reached_goal { 0.0 } else { 0.5 };
            sim.set_command(t, Twist2::new(v, 0.0));
            t += 0.1;
            for o in sim.advance_to(t) {
                if let SimEvent::Ended { stamp, reason } = o {
                    ended = Some((stamp, reason));
                }
            }
        }
        let rep = sim.report();
        assert!(rep.reached_goal);
        // C within 0.25 m of x = 8.0 at 7.75: (7.75 − 1.0) / 0.5 = 13.5 s (P, 0.25 m ahead, was
        // at the goal 0.5 s earlier).
        let reached = rep.time_to_goal_s.unwrap();
        assert!((reached - 13.5).abs() < 0.01, "{reached}");
        // The run goes on for hold_s after arrival, then ends.
        let (stamp, reason) = ended.unwrap();
        assert_eq!(reason, EndReason::GoalReached);
        assert!((stamp - (reached + DEFAULT_HOLD_S)).abs() < 0.01, "{stamp}");
        assert!(
            (rep.path_length_m - 6.75).abs() < 0.06,
            "{}",
            rep.path_length_m
        );
        assert_eq!(rep.collisions, 0);
        assert_eq!(rep.collisions_after_arrival, 0);
        assert!(sim.advance_to(50.0).is_empty());
    }

    #[test]
    fn a_pedestrian_walking_into_the_waiting_chair_counts() {
        // The chair stands on its goal from the start; a person walks into it 3 s later.
        let text = HALL.replace("goal: [8.0, 2.5]", "goal: [1.2, 2.5]");
        let s = Scenario::from_yaml_str(&text, "hall.yaml").unwrap();
        let s = Scenario {
            pedestrians: vec![crate::scenario::PedestrianSpec {
                position: Vec2::new(4.0, 2.5),
                velocity: Vec2::new(-1.0, 0.0),
                radius: 0.3,
                goal: None,
            }],
            pedestrian_model: crate::scenario::PedestrianModel::ConstantVelocity,
            ..s
        };
        let mut sim = Simulation::new(&s, SimParams::default()).unwrap();
        let mut t = 0.0;
        while sim.ended().is_none() && t < 40.0 {
            sim.set_command(t, Twist2::new(0.0, 0.0));
            t += 0.1;
            sim.advance_to(t);
        }
        let rep = sim.report();
        assert!(rep.reached_goal && rep.time_to_goal_s.unwrap() < 0.1);
        assert_eq!(rep.collisions, 1);
        assert_eq!(rep.collisions_after_arrival, 1);
    }

    #[test]
    fn same_seed_same_run() {
        let s = Scenario::from_yaml_str(HALL, "hall.yaml").unwrap();
        let params = SimParams {
            heading_noise_sigma: 0.1,
            ..SimParams::default()
        };
        let run = |seed: u64| {
            let mut sim = Simulation::with_seed(&s, params.clone(), seed).unwrap();
            let mut outs = Vec::new();
            for k in 0..30 {
                sim.set_command(k as f64 * 0.1, Twist2::new(0.4, 0.2));
                outs.extend(sim.advance_to((k + 1) as f64 * 0.1));
            }
            outs
        };
        assert_eq!(run(9), run(9));
        assert_ne!(run(9), run(10));
    }
}
