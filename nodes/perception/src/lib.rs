//! Perception: lidar points clustered into pedestrians' virtual boxes, tracked over time
//! (thesis 4.2: the constant-velocity pedestrian model and the virtual box).
//!
//! Pure and deterministic, no DDS. [`PerceptionNode`] ([`node`]) is the whole node sans IO:
//! messages with the node clock's time in, `/obstacles`, `~/markers` and log lines out; the
//! `folla_perception` binary, the headless scenario runner and the replay tool all drive it.
//! Under it, the pipeline, one module per step:
//!
//! 1. [`scan`]: a raw scan (or an already-converted point list) and the sensor's pose in the
//!    global frame → a [`Sweep`] of global-frame points; bad readings skipped and counted,
//!    malformed scans refused ([`ScanError`]).
//! 2. [`static_filter`]: points near occupied cells of `/map` ([`StaticMap`], a distance
//!    transform computed when the map arrives) and long straight runs of scan points (walls,
//!    with or without a map) are not people.
//! 3. [`clustering`]: DBSCAN with a grid hash.
//! 4. [`virtual_box`]: Welzl's minimum enclosing circle, never below the body radius.
//! 5. [`tracker`]: a constant-velocity Kalman filter per track, gated Hungarian association,
//!    M-of-N birth, timeout death, stable ids; [`occlusion`] tells a coasting track hidden
//!    behind someone (still published) from one whose place the lidars see through.
//!
//! [`input`] judges a message's stamp against the node clock (stale, ahead, out of order)
//! before the node uses it; [`ros_convert`] holds the node's own message conversions (a
//! `LaserScan` as a [`RawScan`], `~/markers`).
//!
//! [`Perception`] chains them: [`Perception::update`] takes one cycle's sweeps from every
//! sensor and returns the [`folla_types::Obstacle`]s to publish on `/obstacles`.
//!
//! ```
//! use folla_perception::{scan_to_sweep, Perception, PerceptionParams, RawScan};
//! use folla_types::{Pose2, Vec2};
//!
//! let mut perception = Perception::new(PerceptionParams::default()).unwrap();
//! // A sensor at the origin facing +x sees a person 2 m ahead (front arc of a 0.3 m body).
//! let n = 121;
//! let inc = 0.5_f64.to_radians();
//! let angle_min = -30.0_f64.to_radians();
//! let centre = Vec2::new(2.0, 0.0);
//! let ranges: Vec<f32> = (0..n)
//!     .map(|i| {
//!         let a = angle_min + i as f64 * inc;
//!         let d = Vec2::new(a.cos(), a.sin());
//!         // Ray–circle intersection, or no return.
//!         let b = d.dot(&centre);
//!         let disc = b * b - (centre.norm_squared() - 0.09);
//!         if disc >= 0.0 { (b - disc.sqrt()) as f32 } else { f32::INFINITY }
//!     })
//!     .collect();
//! let raw = RawScan {
//!     angle_min,
//!     angle_max: angle_min + (n - 1) as f64 * inc,
//!     angle_increment: inc,
//!     range_min: 0.05,
//!     range_max: 10.0,
//!     ranges: &ranges,
//! };
//! let sweep = scan_to_sweep(&raw, &Pose2::default()).unwrap();
//! let mut obstacles = Vec::new();
//! for k in 0..3 {
//!     obstacles = perception.update(k as f64 / 15.0, &[sweep.clone()]).unwrap();
//! }
//! assert_eq!(obstacles.len(), 1);
//! assert!((obstacles[0].position - centre).norm() < 0.02);
//! assert!((obstacles[0].radius - 0.3).abs() < 1e-9);
//! ```

pub mod clustering;
pub mod error;
pub mod input;
pub mod node;
pub mod occlusion;
pub mod params;
mod perception;
pub mod ros_convert;
pub mod scan;
pub mod static_filter;
pub mod tracker;
pub mod virtual_box;

pub use error::{PerceptionError, ScanError};
pub use input::{check_stamp, on_time_backwards, BackwardsAction, StampVerdict};
pub use node::{PerceptionInput, PerceptionNode, PerceptionOutput};
pub use params::PerceptionParams;
pub use perception::{CycleStats, Perception};
pub use scan::{points_to_sweep, scan_to_sweep, scan_to_sweep_into, RawScan, SkipCounts, Sweep};
pub use static_filter::StaticMap;
pub use tracker::{Detection, Track};
pub use virtual_box::{min_enclosing_circle, virtual_box, Circle, EnclosingCircle, VirtualBox};
