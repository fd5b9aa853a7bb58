//! Faults the planner refuses, each with its reason.

use folla_types::{GridError, ObstacleError, ParamError, WorldError};
use thiserror::Error;

/// Why a goal is refused (the node logs it as a warning and keeps the previous goal).
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum GoalRefused {
    /// A coordinate is NaN or infinite.
    #[error("goal ({x}, {y}) is not a finite point")]
    NotFinite { x: f64, y: f64 },
    /// Outside the map (the grid's extent or the world's bounds).
    #[error("goal ({x}, {y}) is outside the map")]
    OutsideMap { x: f64, y: f64 },
    /// Inside a static obstacle inflated by the wheelchair radius, with no point the
    /// wheelchair fits within `tolerance` (m, the `goal_tolerance` parameter).
    #[error(
        "goal ({x}, {y}) is inside an obstacle (inflated by the wheelchair radius) and no \
         free point lies within goal_tolerance {tolerance} m of it"
    )]
    InObstacle { x: f64, y: f64, tolerance: f64 },
    /// Not expressed in the planner's global frame.
    #[error("goal frame {got:?} is not the global frame {expected:?}")]
    WrongFrame { got: String, expected: String },
}

/// The planner's faults.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum PlannerError {
    /// A parameter is out of range.
    #[error(transparent)]
    Param(#[from] ParamError),
    /// The occupancy grid is malformed (zero resolution, data size ≠ width × height, …).
    #[error("map refused: {0}")]
    Map(#[from] GridError),
    /// The static world description is malformed.
    #[error("world refused: {0}")]
    World(#[from] WorldError),
    /// A pedestrian in an obstacle update is malformed (the whole update is refused).
    #[error("obstacle update refused: {0}")]
    Obstacle(#[from] ObstacleError),
    /// Two pedestrians of one update share a track id.
    #[error("obstacle update refused: track id {0} appears twice")]
    DuplicateObstacleId(u32),
    /// A goal is refused.
    #[error("goal refused: {0}")]
    Goal(#[from] GoalRefused),
    /// The time law could not be made (non-finite path or limits).
    #[error("time law: {0}")]
    TimeLaw(#[from] crate::tvp::TvpError),
    /// A replan input (time, position, speed) is not finite.
    #[error("replan refused: {what} is not finite")]
    NonFiniteInput { what: &'static str },
}
