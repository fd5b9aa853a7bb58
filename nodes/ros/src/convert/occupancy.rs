//! `nav_msgs/OccupancyGrid` ⇄ [`GridMap`]: the simulator's (or map_server's) `/map` out, every
//! node's map in.

use super::{check_frame, ConvertError};
use folla_msgs::geometry_msgs::Pose;
use folla_msgs::nav_msgs::{MapMetaData, OccupancyGrid};
use folla_msgs::std_msgs::Header;
use folla_msgs::{quaternion, Time};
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

/// `/map` read in `frame`: [`grid_map`] after the frame check.
pub fn grid_map_in(msg: &OccupancyGrid, frame: &str) -> Result<GridMap, ConvertError> {
    check_frame(&msg.header.frame_id, frame)?;
    grid_map(msg).map_err(|e| ConvertError::Invalid(e.to_string()))
}

/// A grid as `/map` in `frame` (loaded at `stamp`).
pub fn occupancy_grid(stamp: Time, frame: &str, g: &GridMap) -> OccupancyGrid {
    OccupancyGrid {
        header: Header::new(stamp, frame),
        info: MapMetaData {
            map_load_time: stamp,
            resolution: g.resolution() as f32,
            width: g.width(),
            height: g.height(),
            origin: Pose::from_xy_yaw(g.origin().x, g.origin().y, 0.0),
        },
        data: g.data().to_vec(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        /// Resolutions that are exact in f32 round-trip exactly.
        #[test]
        fn round_trip(w in 1u32..30, h in 1u32..30, k in 1u32..8, ox in -10.0f64..10.0, cells in prop::collection::vec(-1i8..=100, 900)) {
            let res = f64::from(k) * 0.125;
            let data: Vec<i8> = cells.into_iter().take((w * h) as usize).collect();
            let g = GridMap::new(res, w, h, Vec2::new(ox, 0.5), data).unwrap();
            let msg = occupancy_grid(Time::default(), "map", &g);
            let back = grid_map_in(&msg, "map").unwrap();
            prop_assert_eq!(back.data(), g.data());
            prop_assert_eq!((back.width(), back.height(), back.resolution()), (w, h, res));
            prop_assert_eq!(back.origin(), g.origin());
            prop_assert!(grid_map_in(&msg, "odom").is_err());
        }
    }

    #[test]
    fn a_rotated_origin_is_refused() {
        let g = GridMap::new(0.5, 2, 2, Vec2::zeros(), vec![0; 4]).unwrap();
        let mut msg = occupancy_grid(Time::default(), "map", &g);
        msg.info.origin.orientation = quaternion::from_yaw(0.3);
        assert!(matches!(grid_map(&msg), Err(MapError::Rotated(_))));
    }
}
