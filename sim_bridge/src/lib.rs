//! `folla_sim`: the simulated driver — a Degonda Twist t4 wheelchair (unicycle, eq. 4.2), two
//! SICK TiM561 lidars, walls, static polygons and pedestrians — as a pure, deterministic
//! library. The `folla_sim` ROS 2 node (`/wheelchair_sim`, feature `ros`) drives [`SimNode`], the
//! headless runner [`Simulation`]; nothing here touches DDS or reads a clock.
//!
//! - [`scenario`]: the scenario YAML of docs/interfaces.md, with file/line/field/reason errors,
//!   and the `random:N:SEED` crowd generator;
//! - [`wheelchair`]: kinematics, wheel-speed saturation, heading noise, command watchdog;
//! - [`lidar`]: TiM561 ray casting (parry2d) against walls, polygons and people;
//! - [`pedestrians`]: `constant_velocity` and `social_force` crowds;
//! - [`map`]: `/map` as an occupancy grid;
//! - [`record`]: the run's ground truth and its report.json;
//! - [`node`]: [`SimNode`], the whole `/wheelchair_sim` node behaviour as a sans-IO core
//!   (inputs in, ready-to-publish messages out), and [`ros_convert`], its scan and cloud
//!   messages.
//!
//! ```
//! use folla_sim::{Scenario, SimEvent, SimParams, Simulation};
//! use folla_types::Twist2;
//!
//! let yaml = "name: demo\nworld: {bounds: [0, 0, 10, 5]}\n\
//!             wheelchair: {start: [1.0, 2.5, 0.0], goal: [8.0, 2.5]}\n\
//!             duration: 20.0\nseed: 1\n";
//! let scenario = Scenario::from_yaml_str(yaml, "demo.yaml").unwrap();
//! let mut sim = Simulation::new(&scenario, SimParams::default()).unwrap();
//! sim.set_command(0.0, Twist2::new(0.3, 0.0));
//! let outputs = sim.advance_to(0.2);
//! let scans = outputs.iter().filter(|o| matches!(o, SimEvent::Scan(_))).count();
//! assert_eq!(scans, 2 * 4); // t = 0, 1/15, 2/15, 3/15 s, front and rear
//! assert!((sim.wheelchair().pose().x - 1.06).abs() < 1e-9);
//! ```

pub mod comfort;
pub mod geometry;
pub mod lidar;
pub mod map;
pub mod node;
pub mod params;
pub mod pedestrians;
pub mod record;
pub mod ros_convert;
pub mod scenario;
pub mod simulation;
pub mod wheelchair;

pub use lidar::{LaserScan, Lidar};
pub use node::{SimInput, SimNode, SimOutput};
pub use params::SimParams;
pub use pedestrians::{Crowd, Pedestrian, RobotDisc};
pub use record::{EndReason, Percentiles, RunRecord, RunReport, Sample};
pub use scenario::{
    parse_random_spec, random_scenarios, PedestrianModel, PedestrianSpec, Scenario, ScenarioError,
    ScenarioErrorKind,
};
pub use simulation::{OdometrySample, SimError, SimEvent, Simulation, StaticTransform};
pub use wheelchair::{CommandOutcome, Wheelchair};
