//! Faults of the controller library (normal non-successes are [`crate::MpcOutcome`] and
//! [`crate::StepStatus`], not errors).

use folla_types::{GridError, ParamError, TrajectoryError};
use thiserror::Error;

/// What the controller refuses.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum ControllerError {
    /// The parameters failed `validate()`.
    #[error(transparent)]
    Params(#[from] ParamError),
    /// A trajectory that is not one (empty, non-finite, non-increasing stamps); the previous
    /// trajectory is kept.
    #[error("trajectory refused: {0}")]
    Trajectory(#[from] TrajectoryError),
    /// A map that could not be rendered or indexed.
    #[error("map refused: {0}")]
    Map(#[from] GridError),
}
