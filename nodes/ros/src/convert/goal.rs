//! `geometry_msgs/PoseStamped` ⇄ a navigation goal: `/goal_pose` from RViz's "2D Goal Pose",
//! `ros2 topic pub`, `launch_scripts/goal` or the runner, read by the planner.

use super::ConvertError;
use folla_msgs::geometry_msgs::{Point, Pose, PoseStamped, Quaternion};
use folla_msgs::std_msgs::Header;
use folla_msgs::{quaternion, Time};
use folla_types::Vec2;

/// A goal as received: where, in which frame, and facing where.
#[derive(Debug, Clone, PartialEq)]
pub struct Goal {
    pub frame: String,
    pub position: Vec2,
    /// The yaw of the pose's orientation; `None` when the orientation is not a rotation (all
    /// zero or non-finite), as some command-line tools send.
    pub yaw: Option<f64>,
}

/// The goal pose message (`yaw` `None`: the identity orientation).
pub fn goal_pose(stamp: Time, frame: &str, position: Vec2, yaw: Option<f64>) -> PoseStamped {
    PoseStamped {
        header: Header::new(stamp, frame),
        pose: Pose {
            position: Point::new(position.x, position.y, 0.0),
            orientation: yaw.map_or(Quaternion::IDENTITY, quaternion::from_yaw),
        },
    }
}

/// `/goal_pose` → goal. Only its shape is checked here (a finite position); the frame, the
/// map's extent and obstacles are the planner's checks.
pub fn goal(msg: &PoseStamped) -> Result<Goal, ConvertError> {
    let p = &msg.pose.position;
    if !(p.x.is_finite() && p.y.is_finite()) {
        return Err(ConvertError::Invalid(format!(
            "goal ({}, {}) is not a finite point",
            p.x, p.y
        )));
    }
    let q = &msg.pose.orientation;
    let n2 = q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w;
    let yaw = (n2.is_finite() && n2 > 1e-12).then(|| quaternion::to_yaw(q));
    Ok(Goal {
        frame: msg.header.frame_id.clone(),
        position: Vec2::new(p.x, p.y),
        yaw,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn a_goal_must_be_a_finite_point_and_a_zero_orientation_has_no_yaw() {
        let mut m = goal_pose(Time::default(), "map", Vec2::new(1.0, 2.0), None);
        assert_eq!(goal(&m).unwrap().yaw, Some(0.0));
        m.pose.orientation = Quaternion {
            x: 0.0,
            y: 0.0,
            z: 0.0,
            w: 0.0,
        };
        assert_eq!(goal(&m).unwrap().yaw, None);
        m.pose.position.y = f64::NAN;
        assert!(goal(&m).is_err());
    }

    proptest! {
        #[test]
        fn round_trip(x in -50.0f64..50.0, y in -50.0f64..50.0, yaw in -3.1f64..3.1) {
            let g = goal(&goal_pose(Time::default(), "map", Vec2::new(x, y), Some(yaw))).unwrap();
            prop_assert_eq!(g.position, Vec2::new(x, y));
            prop_assert_eq!(g.frame.as_str(), "map");
            prop_assert!((g.yaw.unwrap() - yaw).abs() < 1e-12);
        }
    }
}
