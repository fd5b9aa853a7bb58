//! `nav_msgs/Odometry` ⇄ the wheelchair's pose and twist: the simulator (or a base driver)
//! out, the controller and the planner in. The twist is in `base_link` (REP-105): `linear.x`
//! is the forward speed v, `angular.z` the turn rate ω.

use super::ConvertError;
use folla_msgs::geometry_msgs::{Pose, PoseWithCovariance, Twist, TwistWithCovariance, Vector3};
use folla_msgs::nav_msgs::Odometry;
use folla_msgs::std_msgs::Header;
use folla_msgs::Time;
use folla_types::{Pose2, Twist2};

/// Odometry of `base_link` in `odom` (zero covariances: the simulator's is exact).
pub fn odometry(stamp: Time, pose: &Pose2, twist: &Twist2) -> Odometry {
    Odometry {
        header: Header::new(stamp, "odom"),
        child_frame_id: "base_link".into(),
        pose: PoseWithCovariance {
            pose: Pose::from_xy_yaw(pose.x, pose.y, pose.yaw),
            covariance: [0.0; 36],
        },
        twist: TwistWithCovariance {
            twist: Twist {
                linear: Vector3::new(twist.v, 0.0, 0.0),
                angular: Vector3::new(0.0, 0.0, twist.omega),
            },
            covariance: [0.0; 36],
        },
    }
}

/// The twist and the stamp (s) of odometry. Refused: a non-finite twist or stamp.
pub fn twist(msg: &Odometry) -> Result<(Twist2, f64), ConvertError> {
    let t = &msg.twist.twist;
    let twist = Twist2::new(t.linear.x, t.angular.z);
    let stamp = msg.header.stamp.as_seconds();
    if !(twist.v.is_finite() && twist.omega.is_finite() && stamp.is_finite()) {
        return Err(ConvertError::NonFinite("odometry twist or stamp"));
    }
    Ok((twist, stamp))
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn a_non_finite_twist_is_refused() {
        let mut m = odometry(
            Time::default(),
            &Pose2::new(0.0, 0.0, 0.0),
            &Twist2::new(1.0, 0.0),
        );
        m.twist.twist.angular.z = f64::INFINITY;
        assert!(twist(&m).is_err());
    }

    proptest! {
        #[test]
        fn round_trip(v in -2.0f64..2.0, w in -3.0f64..3.0, ns in 0i64..1_000_000_000_000) {
            let stamp = Time::from_nanos(ns);
            let m = odometry(stamp, &Pose2::new(1.0, 2.0, 0.5), &Twist2::new(v, w));
            let (tw, t) = twist(&m).unwrap();
            prop_assert_eq!(tw, Twist2::new(v, w));
            prop_assert_eq!(t, stamp.as_seconds());
        }
    }
}
