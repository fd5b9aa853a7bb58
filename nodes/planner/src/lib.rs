//! # folla_planner — the global planner (thesis chapter 3)
//!
//! RRTx (Otte & Frazzoli, IJRR 2016) rooted at the goal over the static map inflated by the
//! wheelchair radius; pedestrians block edges with their current enlarged virtual box and
//! inflate the cost of edges crossing their predicted area (eq. 3.9); a trapezoidal velocity
//! profile (section 3.2) turns the path from the wheelchair's actual position into a
//! time-stamped trajectory.
//!
//! The library is pure and deterministic for a seed: no DDS, no wall clock; growth budgets
//! are iteration counts. [`PlannerNode`] is the whole `/global_planner` node behaviour, sans
//! IO (messages with their time in, messages out); the `folla_planner` binary (feature
//! `ros`) only maps topics, the `/replan` server and a timer onto it.
//!
//! What the node core calls, all on [`Planner`]:
//! - [`Planner::from_occupancy`] (raw `/map` fields; a malformed map is a
//!   [`PlannerError::Map`]), [`Planner::from_grid`], or headless [`Planner::from_world`];
//! - [`Planner::set_goal_in_frame`] / [`Planner::set_goal`] for `/goal_pose` (re-roots the
//!   tree; a refused goal is a [`GoalRefused`] and the old goal stays);
//! - [`Planner::update_obstacles`] for each `/obstacles` message (incremental);
//! - [`Planner::grow_cycle`] (or [`Planner::grow`]) after each of them and on the cycle timer;
//! - [`Planner::plan`] for `/replan` and `/plan`: a [`PlanOutcome`] whose `Found` carries the
//!   [`folla_types::Trajectory`] (one stamped pose every τ) and [`PlanOutcome::message`] the
//!   service's `message`;
//! - [`Planner::markers`] for `~/markers`.
//!
//! ```
//! use folla_planner::{Planner, PlannerParams, PlanOutcome};
//! use folla_types::{Vec2, World};
//!
//! let world = World::new([0.0, 0.0, 10.0, 5.0], vec![]).unwrap();
//! let mut planner = Planner::from_world(PlannerParams::default(), world).unwrap();
//! planner.set_goal(Vec2::new(7.0, 2.0)).unwrap();
//! planner.grow(2000);
//! match planner.plan(0.0, Vec2::new(0.5, 2.0), 0.0).unwrap() {
//!     PlanOutcome::Found(path) => {
//!         assert!(path.length >= 6.5);
//!         assert!(path.trajectory.last().t > 0.0);
//!     }
//!     other => panic!("{}", other.message()),
//! }
//! ```

pub mod collision;
pub mod edge_cost;
pub mod error;
pub mod navigator;
pub mod node;
pub mod params;
pub mod planner;
pub mod ros_convert;
pub mod rrtx;
pub mod side;
pub mod tvp;
pub mod wall_cost;

pub use error::{GoalRefused, PlannerError};
pub use node::{PlannerInput, PlannerNode, PlannerOutput};
pub use params::{ObstacleRepair, PlannerKind, PlannerParams};
pub use planner::{Markers, NoPathReason, PlanOutcome, PlannedPath, Planner, RouteChoice};
pub use rrtx::{GrowReport, ObstacleUpdateReport, Rrtx, RrtxStats, Work};
pub use tvp::{time_law, Profile, TimedPath, TvpError, TvpLimits};
pub use wall_cost::WallCost;
