//! What the monitor refuses in its inputs.

use thiserror::Error;

/// A scan the monitor cannot turn into points.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
pub enum ScanError {
    #[error("angle_min or angle_increment not finite, or angle_increment 0")]
    Angles,
    #[error("range_min or range_max not finite, or range_min > range_max")]
    Limits,
}
