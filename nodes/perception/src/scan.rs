//! Raw lidar data → map-frame points: one [`Sweep`] per scan (or per point cloud).
//!
//! Readings that are not points (NaN, ±inf, negative, outside `[range_min, range_max)`) are
//! skipped and counted in [`SkipCounts`], which tells REP-117's normal "no return" markers from
//! faults; malformed scans (a range count that does not match the angles,
//! non-finite geometry or sensor pose) are refused whole with a [`ScanError`].

use crate::error::ScanError;
use folla_types::{Pose2, Vec2};

/// One planar scan, the fields of `sensor_msgs/LaserScan` perception needs. Angles in rad, CCW
/// from the sensor's x axis; ranges in m.
#[derive(Debug, Clone, Copy)]
pub struct RawScan<'a> {
    /// Angle of the first range, rad.
    pub angle_min: f64,
    /// Angle of the last range, rad.
    pub angle_max: f64,
    /// Angle between two ranges, rad (negative for a clockwise scan).
    pub angle_increment: f64,
    /// Smallest valid range, m.
    pub range_min: f64,
    /// Ranges at or beyond this are "no return", m.
    pub range_max: f64,
    /// The ranges, m, one per beam.
    pub ranges: &'a [f32],
}

/// How many readings of one scan or cloud were skipped, by reason.
///
/// REP-117 gives ±inf a meaning (+inf: no return within `range_max`, −inf: closer than
/// `range_min`), so those, out-of-range values and a cloud's non-finite points (an organised
/// cloud's "no return") are normal and counted in [`SkipCounts::no_return`] and
/// [`SkipCounts::out_of_range`]; NaN ranges (REP-117: an erroneous measurement) and negative
/// ranges are faults ([`SkipCounts::invalid`]), which the node warns about.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct SkipCounts {
    /// NaN ranges (invalid).
    pub nan: usize,
    /// Negative finite ranges (invalid).
    pub negative: usize,
    /// ±inf ranges; non-finite points of a cloud.
    pub no_return: usize,
    /// Finite ranges below `range_min` or at/beyond `range_max`.
    pub out_of_range: usize,
}

impl SkipCounts {
    /// All skipped readings.
    pub fn total(&self) -> usize {
        self.nan + self.negative + self.no_return + self.out_of_range
    }

    /// Readings no sensor should produce (NaN, negative): worth a warning.
    pub fn invalid(&self) -> usize {
        self.nan + self.negative
    }
}

/// The points one sensor saw at one instant, already in the global frame.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Sweep {
    /// Sensor position in the global frame, m: the viewpoint the virtual box is pushed away
    /// from when a pedestrian is seen from one side.
    pub origin: Vec2,
    /// Points in the global frame, m.
    pub points: Vec<Vec2>,
    /// True when `points` follow the beam order (a scan, an organised 2-D lidar cloud); the
    /// straight-segment wall filter runs only on ordered sweeps.
    pub ordered: bool,
    /// Readings skipped while building the sweep.
    pub skipped: SkipCounts,
}

/// Beams between exact `sin_cos` evaluations; in between, the ray direction is rotated by the
/// increment (error after 32 rotations ≈ 1e-14 rad).
const RESYNC_EVERY: usize = 32;

/// Blocks of [`RESYNC_EVERY`] beams whose rotations run side by side: each block starts from
/// its own exact `sin_cos`, so blocks are independent, and four chains of dependent
/// multiply-adds in flight hide each other's latency. The directions are the same bits as
/// rotating block by block.
const LANES: usize = 4;

/// Moves a scan into the global frame: beam `i` at angle `angle_min + i·angle_increment` and
/// range `ranges[i]` becomes `sensor_pose.transform_point(r·(cos, sin))`.
///
/// The expected count is `round((angle_max − angle_min)/angle_increment) + 1`; any other
/// count is [`ScanError::CountMismatch`].
pub fn scan_to_sweep(scan: &RawScan<'_>, sensor_pose: &Pose2) -> Result<Sweep, ScanError> {
    let mut sweep = Sweep::default();
    scan_to_sweep_into(scan, sensor_pose, &mut sweep)?;
    Ok(sweep)
}

/// [`scan_to_sweep`] into `sweep`, reusing its point buffer (a node converting 30 scans a
/// second keeps a few sweeps instead of allocating one per scan). On error `sweep` is left
/// as it was.
pub fn scan_to_sweep_into(
    scan: &RawScan<'_>,
    sensor_pose: &Pose2,
    sweep: &mut Sweep,
) -> Result<(), ScanError> {
    check_scan(scan, sensor_pose)?;
    sweep.origin = sensor_pose.position();
    sweep.ordered = true;
    sweep.skipped = SkipCounts::default();
    sweep.points.clear();
    sweep.points.reserve(scan.ranges.len());
    let start = sensor_pose.yaw + scan.angle_min;
    let (s_inc, c_inc) = scan.angle_increment.sin_cos();
    let mut dirs = [(0.0, 0.0); RESYNC_EVERY * LANES];
    for (g, group) in scan.ranges.chunks(RESYNC_EVERY * LANES).enumerate() {
        let first = g * RESYNC_EVERY * LANES;
        let mut sc = [(0.0, 1.0); LANES];
        for (b, d) in sc.iter_mut().enumerate() {
            let i = first + b * RESYNC_EVERY;
            if i < scan.ranges.len() {
                *d = (start + i as f64 * scan.angle_increment).sin_cos();
            }
        }
        for j in 0..RESYNC_EVERY {
            for (b, d) in sc.iter_mut().enumerate() {
                if j > 0 {
                    let (s, c) = *d;
                    *d = (s * c_inc + c * s_inc, c * c_inc - s * s_inc);
                }
                dirs[b * RESYNC_EVERY + j] = *d;
            }
        }
        for (&r, &(s, c)) in group.iter().zip(&dirs) {
            let r = f64::from(r);
            if r.is_nan() {
                sweep.skipped.nan += 1;
            } else if r.is_infinite() {
                sweep.skipped.no_return += 1;
            } else if r < 0.0 {
                sweep.skipped.negative += 1;
            } else if r < scan.range_min || r >= scan.range_max {
                sweep.skipped.out_of_range += 1;
            } else {
                sweep
                    .points
                    .push(Vec2::new(sensor_pose.x + r * c, sensor_pose.y + r * s));
            }
        }
    }
    Ok(())
}

/// Refuses a malformed scan: non-finite geometry or pose, bad range limits or increment, a
/// range count that does not match the angles.
fn check_scan(scan: &RawScan<'_>, sensor_pose: &Pose2) -> Result<(), ScanError> {
    let finite = [
        scan.angle_min,
        scan.angle_max,
        scan.angle_increment,
        scan.range_min,
        scan.range_max,
    ]
    .iter()
    .all(|v| v.is_finite());
    if !finite {
        return Err(ScanError::NonFiniteGeometry);
    }
    if !sensor_pose.is_finite() {
        return Err(ScanError::BadSensorPose);
    }
    if scan.range_min < 0.0 || scan.range_min >= scan.range_max {
        return Err(ScanError::BadRangeLimits {
            min: scan.range_min,
            max: scan.range_max,
        });
    }
    let span = scan.angle_max - scan.angle_min;
    let steps = span / scan.angle_increment;
    if scan.angle_increment == 0.0 || !steps.is_finite() || steps < -1e-9 {
        return Err(ScanError::BadIncrement {
            min: scan.angle_min,
            max: scan.angle_max,
            increment: scan.angle_increment,
        });
    }
    // A scan with a single beam has angle_min == angle_max.
    // In f64: a huge span over a tiny increment must not overflow.
    let expected = steps.round().max(0.0) + 1.0;
    if scan.ranges.len() as f64 != expected {
        return Err(ScanError::CountMismatch {
            got: scan.ranges.len(),
            expected: expected.min(usize::MAX as f64) as usize,
        });
    }
    Ok(())
}

/// Moves already-converted points (e.g. x, y of a PointCloud2, in the sensor frame) into the
/// global frame; non-finite points (an organised cloud's "no return") are skipped and counted
/// in [`SkipCounts::no_return`]. `ordered` says whether they follow
/// the beam order (see [`Sweep::ordered`]).
pub fn points_to_sweep(
    sensor_frame_points: &[Vec2],
    sensor_pose: &Pose2,
    ordered: bool,
) -> Result<Sweep, ScanError> {
    if !sensor_pose.is_finite() {
        return Err(ScanError::BadSensorPose);
    }
    let mut sweep = Sweep {
        origin: sensor_pose.position(),
        points: Vec::with_capacity(sensor_frame_points.len()),
        ordered,
        skipped: SkipCounts::default(),
    };
    for p in sensor_frame_points {
        if p.x.is_finite() && p.y.is_finite() {
            sweep.points.push(sensor_pose.transform_point(*p));
        } else {
            sweep.skipped.no_return += 1;
        }
    }
    Ok(sweep)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::{FRAC_PI_2, PI};

    fn scan(ranges: &[f32]) -> RawScan<'_> {
        RawScan {
            angle_min: -FRAC_PI_2,
            angle_max: FRAC_PI_2,
            angle_increment: FRAC_PI_2,
            range_min: 0.05,
            range_max: 10.0,
            ranges,
        }
    }

    #[test]
    fn beams_land_where_the_pose_says() {
        let pose = Pose2::new(1.0, 2.0, FRAC_PI_2);
        let s = scan_to_sweep(&scan(&[1.0, 2.0, 3.0]), &pose).unwrap();
        // Beam −90° of a sensor facing +y points along +x, beam 0 along +y, +90° along −x.
        let want = [
            Vec2::new(2.0, 2.0),
            Vec2::new(1.0, 4.0),
            Vec2::new(-2.0, 2.0),
        ];
        assert_eq!(s.points.len(), 3);
        for (p, w) in s.points.iter().zip(want) {
            assert!((p - w).norm() < 1e-12, "{p:?} vs {w:?}");
        }
        assert_eq!(s.origin, Vec2::new(1.0, 2.0));
        assert!(s.ordered);
    }

    #[test]
    fn recurrence_matches_exact_angles_over_a_full_tim561_scan() {
        let n = 811;
        let inc = 1.5 * PI / (n - 1) as f64;
        let ranges = vec![5.0_f32; n];
        let raw = RawScan {
            angle_min: -0.75 * PI,
            angle_max: 0.75 * PI,
            angle_increment: inc,
            range_min: 0.05,
            range_max: 10.0,
            ranges: &ranges,
        };
        let pose = Pose2::new(0.45, 0.3, 0.25 * PI);
        let s = scan_to_sweep(&raw, &pose).unwrap();
        assert_eq!(s.points.len(), n);
        for (i, p) in s.points.iter().enumerate() {
            let a = pose.yaw - 0.75 * PI + i as f64 * inc;
            let w = pose.position() + 5.0 * Vec2::new(a.cos(), a.sin());
            assert!((p - w).norm() < 1e-12, "beam {i}");
        }
    }

    #[test]
    fn invalid_readings_are_skipped_and_counted() {
        let r = [
            f32::NAN,
            f32::INFINITY,
            -1.0,
            0.01,
            10.0,
            f32::NEG_INFINITY,
            2.0,
        ];
        let raw = RawScan {
            angle_min: 0.0,
            angle_max: 0.6,
            angle_increment: 0.1,
            ..scan(&r)
        };
        let s = scan_to_sweep(&raw, &Pose2::default()).unwrap();
        assert_eq!(s.points.len(), 1);
        assert_eq!(
            s.skipped,
            SkipCounts {
                nan: 1,
                negative: 1,
                no_return: 2,
                out_of_range: 2
            }
        );
        assert_eq!((s.skipped.invalid(), s.skipped.total()), (2, 6));
        assert!((s.points[0] - 2.0 * Vec2::new(0.6_f64.cos(), 0.6_f64.sin())).norm() < 1e-12);
    }

    #[test]
    fn malformed_scans_are_refused() {
        assert_eq!(
            scan_to_sweep(&scan(&[1.0, 2.0]), &Pose2::default()),
            Err(ScanError::CountMismatch {
                got: 2,
                expected: 3
            })
        );
        let mut raw = scan(&[1.0, 2.0, 3.0]);
        raw.angle_increment = 0.0;
        assert!(matches!(
            scan_to_sweep(&raw, &Pose2::default()),
            Err(ScanError::BadIncrement { .. })
        ));
        raw.angle_increment = -FRAC_PI_2;
        assert!(matches!(
            scan_to_sweep(&raw, &Pose2::default()),
            Err(ScanError::BadIncrement { .. })
        ));
        raw.angle_increment = f64::NAN;
        assert_eq!(
            scan_to_sweep(&raw, &Pose2::default()),
            Err(ScanError::NonFiniteGeometry)
        );
        let mut raw = scan(&[1.0, 2.0, 3.0]);
        raw.range_min = 20.0;
        assert!(matches!(
            scan_to_sweep(&raw, &Pose2::default()),
            Err(ScanError::BadRangeLimits { .. })
        ));
        let raw = scan(&[1.0, 2.0, 3.0]);
        assert_eq!(
            scan_to_sweep(&raw, &Pose2::new(f64::NAN, 0.0, 0.0)),
            Err(ScanError::BadSensorPose)
        );
    }

    #[test]
    fn clockwise_scans_and_single_beams_work() {
        let raw = RawScan {
            angle_min: FRAC_PI_2,
            angle_max: -FRAC_PI_2,
            angle_increment: -FRAC_PI_2,
            ..scan(&[1.0, 1.0, 1.0])
        };
        let s = scan_to_sweep(&raw, &Pose2::default()).unwrap();
        assert!((s.points[0] - Vec2::new(0.0, 1.0)).norm() < 1e-12);
        assert!((s.points[2] - Vec2::new(0.0, -1.0)).norm() < 1e-12);
        let one = RawScan {
            angle_min: 0.3,
            angle_max: 0.3,
            ..scan(&[1.0])
        };
        assert_eq!(
            scan_to_sweep(&one, &Pose2::default()).unwrap().points.len(),
            1
        );
    }

    #[test]
    fn cloud_points_are_transformed_and_nan_skipped() {
        let pose = Pose2::new(1.0, 0.0, PI);
        let pts = [
            Vec2::new(1.0, 0.0),
            Vec2::new(f64::NAN, 0.0),
            Vec2::new(0.0, 1.0),
        ];
        let s = points_to_sweep(&pts, &pose, false).unwrap();
        assert_eq!(s.points.len(), 2);
        assert_eq!(s.skipped.no_return, 1);
        assert_eq!(s.skipped.invalid(), 0);
        assert!((s.points[0] - Vec2::new(0.0, 0.0)).norm() < 1e-12);
        assert!((s.points[1] - Vec2::new(1.0, -1.0)).norm() < 1e-12);
        assert!(!s.ordered);
    }
}
