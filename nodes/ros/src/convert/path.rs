//! `nav_msgs/Path` ⇄ [`Trajectory`]: the planner's reference trajectory on `/plan` and in the
//! `/replan` response, read back by the controller.
//!
//! Each pose's `header.stamp` is the time law (when the wheelchair must be there). A Path
//! carries no velocities: the decoder rebuilds them from positions and stamps (central
//! differences inside, a forward difference at the first point, zero at the last: a plan ends
//! at rest at the goal), so every reader of `/plan` — the controller over DDS, headless, in
//! replay — tracks the same trajectory.

use super::{check_frame, ConvertError};
use folla_msgs::geometry_msgs::{Point, Pose, PoseStamped};
use folla_msgs::nav_msgs::Path;
use folla_msgs::std_msgs::Header;
use folla_msgs::{quaternion, Time};
use folla_types::{Trajectory, TrajectoryPoint, Vec2};

/// A trajectory as `/plan`: one pose per point, `header.stamp` its time-law time, the
/// orientation along the path (the velocity's direction, or the direction to the next
/// distinct point when the velocity is zero; the last pose keeps the previous orientation).
pub fn path(stamp: Time, frame: &str, trajectory: &Trajectory) -> Path {
    let pts = trajectory.points();
    let yaws = headings(pts);
    Path {
        header: Header::new(stamp, frame),
        poses: pts
            .iter()
            .zip(yaws)
            .map(|(p, yaw)| PoseStamped {
                header: Header::new(Time::from_seconds(p.t), frame),
                pose: Pose {
                    position: Point::new(p.position.x, p.position.y, 0.0),
                    orientation: quaternion::from_yaw(yaw),
                },
            })
            .collect(),
    }
}

/// The heading of each point (see [`path`]).
fn headings(pts: &[TrajectoryPoint]) -> Vec<f64> {
    let mut yaws = Vec::with_capacity(pts.len());
    let mut last_yaw = 0.0;
    for (k, p) in pts.iter().enumerate() {
        let yaw = if p.velocity.norm() > 1e-9 {
            Some(p.velocity.y.atan2(p.velocity.x))
        } else {
            pts[k + 1..]
                .iter()
                .map(|q| q.position - p.position)
                .find(|d| d.norm() > 1e-9)
                .map(|d| d.y.atan2(d.x))
        };
        last_yaw = yaw.unwrap_or(last_yaw);
        yaws.push(last_yaw);
    }
    // Poses before the first known heading take the first one found.
    if let Some(first) = pts.iter().position(|p| p.velocity.norm() > 1e-9) {
        let y0 = yaws[first];
        for y in yaws.iter_mut().take(first) {
            if *y == 0.0 {
                *y = y0;
            }
        }
    }
    yaws
}

/// `/plan` → trajectory. The path's frame (and a pose's own non-empty frame) must be `frame`.
/// Refused: wrong frame, non-finite positions, no pose, non-increasing stamps.
pub fn trajectory(msg: &Path, frame: &str) -> Result<Trajectory, ConvertError> {
    check_frame(&msg.header.frame_id, frame)?;
    if msg.poses.is_empty() {
        return Err(ConvertError::Invalid("empty path".into()));
    }
    let mut ts = Vec::with_capacity(msg.poses.len());
    let mut ps = Vec::with_capacity(msg.poses.len());
    for p in &msg.poses {
        if !p.header.frame_id.is_empty() {
            check_frame(&p.header.frame_id, frame)?;
        }
        let q = Vec2::new(p.pose.position.x, p.pose.position.y);
        if !(q.x.is_finite() && q.y.is_finite()) {
            return Err(ConvertError::NonFinite("path position"));
        }
        ts.push(p.header.stamp.as_seconds());
        ps.push(q);
    }
    if let Some(w) = ts.windows(2).find(|w| w[1] <= w[0]) {
        return Err(ConvertError::Invalid(format!(
            "non-increasing stamps in the path ({} then {})",
            w[0], w[1]
        )));
    }
    let points = (0..ps.len())
        .map(|i| TrajectoryPoint::new(ts[i], ps[i], velocity(&ts, &ps, i)))
        .collect();
    Trajectory::new(points).map_err(|e| ConvertError::Invalid(e.to_string()))
}

/// The velocity at point `i` rebuilt by finite differences (see the module doc).
fn velocity(ts: &[f64], ps: &[Vec2], i: usize) -> Vec2 {
    let n = ps.len();
    if n < 2 || i == n - 1 {
        Vec2::zeros()
    } else if i == 0 {
        (ps[1] - ps[0]) / (ts[1] - ts[0])
    } else {
        (ps[i + 1] - ps[i - 1]) / (ts[i + 1] - ts[i - 1])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn traj(points: &[(f64, f64, f64)]) -> Trajectory {
        Trajectory::new(
            points
                .iter()
                .map(|&(t, x, y)| TrajectoryPoint::new(t, Vec2::new(x, y), Vec2::zeros()))
                .collect(),
        )
        .unwrap()
    }

    #[test]
    fn velocities_are_rebuilt_by_differences() {
        let msg = path(
            Time::from_seconds(1.0),
            "map",
            &traj(&[(0.0, 0.0, 0.0), (1.0, 1.0, 0.0), (2.0, 3.0, 0.0)]),
        );
        let t = trajectory(&msg, "map").unwrap();
        let v: Vec<f64> = t.points().iter().map(|p| p.velocity.x).collect();
        assert_eq!(v, vec![1.0, 1.5, 0.0]);
    }

    #[test]
    fn refusals() {
        let good = path(
            Time::default(),
            "map",
            &traj(&[(0.0, 0.0, 0.0), (1.0, 1.0, 0.0)]),
        );
        assert!(matches!(
            trajectory(&good, "odom"),
            Err(ConvertError::WrongFrame { .. })
        ));
        let mut nan = good.clone();
        nan.poses[1].pose.position.x = f64::NAN;
        assert_eq!(
            trajectory(&nan, "map"),
            Err(ConvertError::NonFinite("path position"))
        );
        let mut same = good.clone();
        same.poses[1].header.stamp = same.poses[0].header.stamp;
        assert!(matches!(
            trajectory(&same, "map"),
            Err(ConvertError::Invalid(_))
        ));
        let empty = Path {
            header: good.header.clone(),
            poses: vec![],
        };
        assert!(trajectory(&empty, "map").is_err());
        // A pose in another frame refuses the path too.
        let mut pose_frame = good;
        pose_frame.poses[0].header.frame_id = "odom".into();
        assert!(trajectory(&pose_frame, "map").is_err());
    }

    proptest! {
        /// encode → decode keeps positions exactly and times to the nanosecond; a decoded
        /// path encodes back to the same positions and stamps, and decodes to the same
        /// trajectory (the rebuilt velocities are a fixed point).
        #[test]
        fn round_trip(steps in prop::collection::vec((0.01f64..1.0, -10.0f64..10.0, -10.0f64..10.0), 1..40),
                      t0 in 0.0f64..1e5) {
            let mut t = t0;
            let pts: Vec<(f64, f64, f64)> = steps.iter().map(|&(dt, x, y)| { t += dt; (t, x, y) }).collect();
            let tr = traj(&pts);
            let msg = path(Time::from_seconds(t0), "map", &tr);
            let back = trajectory(&msg, "map").unwrap();
            for (a, b) in tr.points().iter().zip(back.points()) {
                prop_assert_eq!(a.position, b.position);
                prop_assert!((a.t - b.t).abs() <= 1e-9 * a.t.abs().max(1.0));
            }
            let again = path(Time::from_seconds(t0), "map", &back);
            for (a, b) in msg.poses.iter().zip(&again.poses) {
                prop_assert_eq!(a.pose.position, b.pose.position);
                prop_assert_eq!(a.header.stamp, b.header.stamp);
            }
            prop_assert_eq!(trajectory(&again, "map").unwrap(), back);
        }
    }
}
