//! `nav_msgs/OccupancyGrid` → [`GridMap`], the one conversion every node reading `/map` uses.
//! Pure (no DDS). The frame is the caller's check: each node knows which frame it plans in.

use folla_msgs::nav_msgs::OccupancyGrid;
use folla_msgs::quaternion;
use folla_types::{GridError, GridMap, Vec2};
use thiserror::Error;

/// Largest |yaw| of a map origin still taken as "not rotated", rad.
pub const ORIGIN_YAW_TOLERANCE: f64 = 1e-6;

/// Why a `/map` message is refused.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum MapError {
    #[error("map origin is rotated (yaw {0} rad): not supported")]
    Rotated(f64),
    /// What [`GridMap::new`] refuses: resolution, origin, size.
    #[error(transparent)]
    Grid(#[from] GridError),
}

/// The grid of `msg`. Refused: a rotated origin (not supported), and whatever
/// [`GridMap::new`] refuses (zero or non-finite resolution, non-finite origin, data size ≠
/// width × height).
pub fn grid_map(msg: &OccupancyGrid) -> Result<GridMap, MapError> {
    let o = &msg.info.origin;
    let yaw = quaternion::to_yaw(&o.orientation);
    if !yaw.is_finite() || yaw.abs() >= ORIGIN_YAW_TOLERANCE {
        return Err(MapError::Rotated(yaw));
    }
    Ok(GridMap::new(
        f64::from(msg.info.resolution),
        msg.info.width,
        msg.info.height,
        Vec2::new(o.position.x, o.position.y),
        msg.data.clone(),
    )?)
}
