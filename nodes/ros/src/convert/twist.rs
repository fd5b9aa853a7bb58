//! `geometry_msgs/Twist` and `TwistStamped` ⇄ the unicycle command (v, ω): the controller's
//! `/cmd_vel` out, the simulator's (or base driver's) command in.

use folla_msgs::geometry_msgs::{Twist, TwistStamped, Vector3};
use folla_msgs::std_msgs::Header;
use folla_msgs::Time;
use folla_types::Twist2;

/// The command as `Twist`; a non-finite command (never produced by the controller) becomes
/// zero, so nothing but a number reaches the wheels.
pub fn twist(cmd: &Twist2) -> Twist {
    let (v, w) = if cmd.v.is_finite() && cmd.omega.is_finite() {
        (cmd.v, cmd.omega)
    } else {
        (0.0, 0.0)
    };
    Twist {
        linear: Vector3::new(v, 0.0, 0.0),
        angular: Vector3::new(0.0, 0.0, w),
    }
}

/// The command as `TwistStamped` in `base_link`.
pub fn twist_stamped(stamp: Time, cmd: &Twist2) -> TwistStamped {
    TwistStamped {
        header: Header::new(stamp, "base_link"),
        twist: twist(cmd),
    }
}

/// A received command: `linear.x`, `angular.z` (the other components mean nothing to a
/// unicycle). Whether it is finite is the receiver's check.
pub fn command(msg: &Twist) -> Twist2 {
    Twist2::new(msg.linear.x, msg.angular.z)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn a_non_finite_command_is_sent_as_zero() {
        assert_eq!(
            command(&twist(&Twist2::new(f64::NAN, 1.0))),
            Twist2::new(0.0, 0.0)
        );
    }

    proptest! {
        #[test]
        fn round_trip(v in -2.0f64..2.0, w in -3.0f64..3.0) {
            let c = Twist2::new(v, w);
            prop_assert_eq!(command(&twist(&c)), c);
            prop_assert_eq!(command(&twist_stamped(Time::default(), &c).twist), c);
        }
    }
}
