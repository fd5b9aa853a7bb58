//! Plain data shared by folla's node libraries.
//!
//! Every node crate (`folla_perception`, `folla_planner`, `folla_controller`, `folla_sim`)
//! speaks these types at its library boundary, so that the ROS 2 binaries and the headless
//! scenario runner feed the algorithms the very same values. Nothing here knows about DDS or
//! ROS messages; conversions to `folla_msgs` live in `folla_ros::convert`.
//!
//! Units are SI, angles in radians, positions in the `map` frame unless a doc says otherwise.
//!
//! ```
//! use folla_types::{Trajectory, TrajectoryPoint, Vec2};
//! let traj = Trajectory::new(vec![
//!     TrajectoryPoint::new(0.0, Vec2::new(0.0, 0.0), Vec2::new(1.0, 0.0)),
//!     TrajectoryPoint::new(1.0, Vec2::new(1.0, 0.0), Vec2::new(1.0, 0.0)),
//! ]).unwrap();
//! assert!((traj.sample(0.5).position.x - 0.5).abs() < 1e-12);
//! ```

mod grid;
mod obstacle;
mod params;
mod pose;
pub mod stats;
mod trajectory;
mod vehicle;
mod world;

pub use grid::{edt, GridError, GridMap};
pub use obstacle::{Obstacle, ObstacleError};
pub use params::{check_positive, check_range, NodeParameters, ParamError};
pub use pose::{normalize_angle, Pose2, Twist2};
pub use trajectory::{Trajectory, TrajectoryError, TrajectoryPoint};
pub use vehicle::WheelchairGeometry;
pub use world::{Polygon, Segment, World, WorldError};

/// A 2-D vector or point in the plane (nalgebra, f64).
pub type Vec2 = nalgebra::Vector2<f64>;
