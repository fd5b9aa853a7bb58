//! `tf2_msgs/TFMessage` from planar poses: the simulator's `/tf` (odom → base_link) and
//! `/tf_static`. Reading them is the tf buffer's job ([`crate::tf::TfBuffer::insert_msgs`]).

use folla_msgs::geometry_msgs::{Quaternion, Transform, TransformStamped, Vector3};
use folla_msgs::std_msgs::Header;
use folla_msgs::tf2_msgs::TFMessage;
use folla_msgs::Time;
use folla_types::Pose2;

/// One planar transform `parent → child`.
pub fn transform_stamped(stamp: Time, parent: &str, child: &str, pose: &Pose2) -> TransformStamped {
    TransformStamped {
        header: Header::new(stamp, parent),
        child_frame_id: child.to_string(),
        transform: Transform {
            translation: Vector3::new(pose.x, pose.y, 0.0),
            rotation: Quaternion::from_yaw(pose.yaw),
        },
    }
}

/// A TFMessage of planar transforms `(parent, child, pose)`, all at `stamp`.
pub fn tf_message<'a>(
    stamp: Time,
    transforms: impl IntoIterator<Item = (&'a str, &'a str, &'a Pose2)>,
) -> TFMessage {
    TFMessage {
        transforms: transforms
            .into_iter()
            .map(|(p, c, pose)| transform_stamped(stamp, p, c, pose))
            .collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tf::{LookupTime, TfBuffer};

    #[test]
    fn a_message_reads_back_through_the_buffer() {
        let pose = Pose2::new(1.0, -2.0, 0.75);
        let msg = tf_message(Time::from_seconds(3.0), [("odom", "base_link", &pose)]);
        let mut buf = TfBuffer::new(10.0, 0.05);
        assert!(buf.insert_msgs(&msg.transforms, false).is_empty());
        let back = buf
            .lookup_pose2("odom", "base_link", LookupTime::Latest)
            .unwrap();
        assert!((back.x - 1.0).abs() < 1e-12 && (back.y + 2.0).abs() < 1e-12);
        assert!((back.yaw - 0.75).abs() < 1e-12);
    }
}
