//! Faults the perception library reports (normal non-results, like "no pedestrian", are
//! empty lists, not errors).

use thiserror::Error;

/// Why a scan could not be turned into points. The scan is dropped whole; the node logs a
/// throttled warning and keeps running.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum ScanError {
    /// `angle_min`, `angle_max`, `angle_increment`, `range_min` or `range_max` is NaN or ±inf.
    #[error("scan geometry is not finite (angles or range limits)")]
    NonFiniteGeometry,
    /// `angle_increment` is zero, or its sign disagrees with `angle_max − angle_min`.
    #[error("angle increment {increment} rad cannot step from {min} to {max} rad")]
    BadIncrement { min: f64, max: f64, increment: f64 },
    /// The number of ranges is not `(angle_max − angle_min) / angle_increment + 1`.
    #[error("scan has {got} ranges but its angles call for {expected}")]
    CountMismatch { got: usize, expected: usize },
    /// `range_min < 0` or `range_min ≥ range_max`.
    #[error("range limits [{min}, {max}] m are not an interval of non-negative ranges")]
    BadRangeLimits { min: f64, max: f64 },
    /// The sensor pose (from tf, or the simulator) is not finite.
    #[error("sensor pose is not finite")]
    BadSensorPose,
}

/// Why a perception cycle was refused; the state is left as it was.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum PerceptionError {
    /// The cycle's stamp is NaN or infinite.
    #[error("stamp {0} s is not finite")]
    NonFiniteStamp(f64),
    /// The cycle's stamp is older than the previous one (a bag looped, the simulator was
    /// reset); call [`crate::Perception::reset`] to start over.
    #[error("stamp {stamp} s is before the previous cycle's {previous} s")]
    TimeWentBackwards { stamp: f64, previous: f64 },
}
