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

impl ScanError {
    /// A short stable name of the kind of fault (`"count_mismatch"`, ...), for log keys: the
    /// node throttles each kind on its own, so one fault never hides another.
    pub fn kind(&self) -> &'static str {
        match self {
            ScanError::NonFiniteGeometry => "non_finite_geometry",
            ScanError::BadIncrement { .. } => "bad_increment",
            ScanError::CountMismatch { .. } => "count_mismatch",
            ScanError::BadRangeLimits { .. } => "bad_range_limits",
            ScanError::BadSensorPose => "bad_sensor_pose",
        }
    }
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_kind_has_its_own_name() {
        let all = [
            ScanError::NonFiniteGeometry,
            ScanError::BadIncrement {
                min: 0.0,
                max: 1.0,
                increment: 0.0,
            },
            ScanError::CountMismatch {
                got: 1,
                expected: 2,
            },
            ScanError::BadRangeLimits { min: 1.0, max: 0.0 },
            ScanError::BadSensorPose,
        ];
        let names: std::collections::BTreeSet<&str> = all.iter().map(ScanError::kind).collect();
        assert_eq!(names.len(), all.len());
    }
}
