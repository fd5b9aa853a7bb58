//! The time a message says it is about, used as MCAP `publish_time`.

use folla_msgs::{
    action_msgs::GoalStatusArray,
    diagnostic_msgs::DiagnosticArray,
    folla_msgs::{InputRecord, ObstacleArray},
    geometry_msgs::{PoseStamped, Twist, TwistStamped},
    nav_msgs::{OccupancyGrid, Odometry, Path},
    rosgraph_msgs::Clock,
    sensor_msgs::{LaserScan, PointCloud2},
    tf2_msgs::TFMessage,
    visualization_msgs::MarkerArray,
    Time,
};

use crate::log_msg::Log;

/// A message's own stamp, if it has one.
pub trait Stamped {
    /// The header stamp (or the equivalent: the first transform's or marker's, a clock's
    /// time, a log record's stamp); `None` for messages without one (`Twist`, empty arrays).
    fn stamp(&self) -> Option<Time>;
}

macro_rules! header_stamped {
    ($($ty:ty),*) => {
        $(impl Stamped for $ty {
            fn stamp(&self) -> Option<Time> {
                Some(self.header.stamp)
            }
        })*
    };
}

header_stamped!(
    LaserScan,
    PointCloud2,
    Odometry,
    OccupancyGrid,
    Path,
    PoseStamped,
    TwistStamped,
    ObstacleArray,
    DiagnosticArray
);

impl Stamped for TFMessage {
    fn stamp(&self) -> Option<Time> {
        self.transforms.first().map(|t| t.header.stamp)
    }
}

impl Stamped for MarkerArray {
    fn stamp(&self) -> Option<Time> {
        self.markers.first().map(|m| m.header.stamp)
    }
}

impl Stamped for Clock {
    fn stamp(&self) -> Option<Time> {
        Some(self.clock)
    }
}

impl Stamped for GoalStatusArray {
    /// No stamp of its own: the goals' acceptance times say nothing of when it was sent.
    fn stamp(&self) -> Option<Time> {
        None
    }
}

impl Stamped for InputRecord {
    /// The node clock when the node handled the input.
    fn stamp(&self) -> Option<Time> {
        self.has_time.then_some(self.received)
    }
}

impl Stamped for Log {
    fn stamp(&self) -> Option<Time> {
        Some(self.stamp)
    }
}

impl Stamped for Twist {
    fn stamp(&self) -> Option<Time> {
        None
    }
}

/// A stamp as MCAP nanoseconds; `None` for negative times, which MCAP cannot hold.
pub fn mcap_nanos(t: Time) -> Option<u64> {
    u64::try_from(t.as_nanos()).ok()
}

#[cfg(test)]
mod tests {
    use super::*;
    use folla_msgs::{geometry_msgs::TransformStamped, std_msgs::Header};

    #[test]
    fn stamps_come_from_the_header_or_its_equivalent() {
        let scan = LaserScan {
            header: Header::new(Time::new(3, 4), "laser_front"),
            ..LaserScan::default()
        };
        assert_eq!(scan.stamp(), Some(Time::new(3, 4)));
        assert_eq!(TFMessage::default().stamp(), None);
        let tf = TFMessage {
            transforms: vec![TransformStamped {
                header: Header::new(Time::new(9, 1), "odom"),
                ..TransformStamped::default()
            }],
        };
        assert_eq!(tf.stamp(), Some(Time::new(9, 1)));
        assert_eq!(Twist::default().stamp(), None);
        assert_eq!(mcap_nanos(Time::new(2, 5)), Some(2_000_000_005));
        assert_eq!(mcap_nanos(Time::from_nanos(-1)), None);
    }
}
