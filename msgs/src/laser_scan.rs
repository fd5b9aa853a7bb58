//! LaserScan → points in the sensor frame.
//!
//! Ray `i` has angle `angle_min + i·angle_increment`; a range is used when it is finite and
//! within `[range_min, range_max]` (REP-117: NaN/inf mean no return). The number of ranges
//! must be `round((angle_max − angle_min) / angle_increment) + 1`.

use crate::sensor_msgs::LaserScan;

/// One valid return, in the scan's frame (`header.frame_id`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScanPoint {
    /// Index of the ray in `ranges`.
    pub index: usize,
    /// Angle of the ray, rad.
    pub angle: f64,
    /// Measured range, m.
    pub range: f64,
    /// x = range·cos(angle), m.
    pub x: f64,
    /// y = range·sin(angle), m.
    pub y: f64,
}

/// Why a LaserScan cannot be turned into points.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum LaserScanError {
    /// The angles do not define a ray count (zero/non-finite increment, or the sweep runs
    /// against the increment's sign).
    #[error("scan angles do not define rays: angle_min {angle_min}, angle_max {angle_max}, angle_increment {angle_increment}")]
    BadAngles {
        /// angle_min, rad.
        angle_min: f32,
        /// angle_max, rad.
        angle_max: f32,
        /// angle_increment, rad.
        angle_increment: f32,
    },
    /// `ranges.len()` differs from the count the angles give.
    #[error("scan has {actual} ranges, its angles give {expected}")]
    RangeCount {
        /// `round((angle_max − angle_min)/angle_increment) + 1`.
        expected: usize,
        /// `ranges.len()`.
        actual: usize,
    },
}

/// Number of rays the scan's angles describe: `round((max − min)/increment) + 1`.
pub fn expected_ray_count(scan: &LaserScan) -> Result<usize, LaserScanError> {
    let bad = || LaserScanError::BadAngles {
        angle_min: scan.angle_min,
        angle_max: scan.angle_max,
        angle_increment: scan.angle_increment,
    };
    let span = f64::from(scan.angle_max) - f64::from(scan.angle_min);
    let inc = f64::from(scan.angle_increment);
    let steps = (span / inc).round();
    // A single-ray scan may have a zero span; otherwise the increment must be usable.
    if !span.is_finite() || !inc.is_finite() {
        return Err(bad());
    }
    if span == 0.0 {
        return Ok(1);
    }
    if inc == 0.0 || !steps.is_finite() || steps < 0.0 || steps > u32::MAX as f64 {
        return Err(bad());
    }
    Ok(steps as usize + 1)
}

/// The valid returns of `scan` as points in its frame, in ray order.
pub fn scan_to_points(scan: &LaserScan) -> Result<Vec<ScanPoint>, LaserScanError> {
    let expected = expected_ray_count(scan)?;
    if scan.ranges.len() != expected {
        return Err(LaserScanError::RangeCount {
            expected,
            actual: scan.ranges.len(),
        });
    }
    let (rmin, rmax) = (f64::from(scan.range_min), f64::from(scan.range_max));
    let (a0, inc) = (f64::from(scan.angle_min), f64::from(scan.angle_increment));
    Ok(scan
        .ranges
        .iter()
        .enumerate()
        .filter_map(|(index, &r)| {
            let range = f64::from(r);
            if !range.is_finite() || range < rmin || range > rmax {
                return None;
            }
            let angle = a0 + index as f64 * inc;
            Some(ScanPoint {
                index,
                angle,
                range,
                x: range * angle.cos(),
                y: range * angle.sin(),
            })
        })
        .collect())
}
