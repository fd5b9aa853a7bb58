//! The collision monitor of folla (node `/collision_monitor`), after Nav2's
//! collision_monitor: the last layer between the controller and the base, independent of
//! perception and of the MPC. It takes the controller's command (`/cmd_vel_nav`), checks it
//! against the raw lidar points (never `/obstacles`) and sends on `/cmd_vel` the command
//! unchanged, scaled down, or zero.
//!
//! Pure and deterministic, no DDS:
//!
//! - [`approach`]: the models on points in the chair's frame: "stop" (a point inside a circle
//!   just around the footprint, ahead of the motion) and "approach" (the footprint simulated
//!   along the commanded arc for `time_before_collision`, the command scaled so that no point
//!   enters it within that time, slowing at `a_max` while a stop within `a_brake` is left);
//! - [`node`]: [`MonitorNode`], the whole node sans IO (scans through the static transforms,
//!   stale scans, the re-check at each scan of a stop that cannot wait for the controller,
//!   `~/state`, `~/markers`); the `folla_safety`
//!   binary and the headless runner drive it;
//! - [`ros_convert`]: a `LaserScan` as points, `~/state`, `~/markers`.
//!
//! ```
//! use folla_safety::approach::{decide, Model};
//! use folla_safety::MonitorParams;
//! use folla_types::{Twist2, Vec2};
//!
//! let p = MonitorParams::default();
//! // A wall 1 m ahead, 0.55 m beyond the footprint: 0.6 m/s for 1 s would put the footprint
//! // into it, so the speed becomes the free distance over that second.
//! let wall: Vec<Vec2> = (-50..=50).map(|i| Vec2::new(1.0, i as f64 * 0.02)).collect();
//! let d = decide(&wall, Twist2::new(0.6, 0.0), None, &p);
//! assert_eq!(d.model, Model::Approach);
//! let free = 1.0 - p.approach_radius();
//! assert!((d.cmd.v - free / p.time_before_collision).abs() < 1e-3);
//! // Far away, the command passes unchanged.
//! let far: Vec<Vec2> = wall.iter().map(|q| q + Vec2::new(2.0, 0.0)).collect();
//! assert_eq!(decide(&far, Twist2::new(0.6, 0.0), None, &p).cmd, Twist2::new(0.6, 0.0));
//! ```

pub mod approach;
pub mod error;
pub mod node;
pub mod params;
pub mod ros_convert;

pub use error::ScanError;
pub use node::{Command, MonitorCounts, MonitorInput, MonitorNode, MonitorOutput};
pub use params::MonitorParams;
