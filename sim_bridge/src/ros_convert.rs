//! The simulator's own message conversions: the lidar scans and the merged `/cloud`. Every
//! other message the simulator publishes (odometry, tf, map, pedestrians) and the command it
//! reads go through the shared `folla_ros::convert` modules, so each message type has one
//! conversion in the workspace.

use crate::lidar::LaserScan;
use folla_msgs::point_cloud::{xyzi_cloud, CloudPoint};
use folla_msgs::sensor_msgs::{LaserScan as LaserScanMsg, PointCloud2};
use folla_msgs::std_msgs::Header;
use folla_msgs::Time;
use folla_types::{Pose2, Vec2};

/// A simulated TiM561 sweep as `sensor_msgs/LaserScan` in its lidar's frame (its ranges moved,
/// not copied).
pub fn scan(s: LaserScan) -> LaserScanMsg {
    LaserScanMsg {
        header: Header::new(Time::from_seconds(s.stamp), s.frame_id),
        angle_min: s.angle_min,
        angle_max: s.angle_max,
        angle_increment: s.angle_increment,
        time_increment: s.time_increment,
        scan_time: s.scan_time,
        range_min: s.range_min,
        range_max: s.range_max,
        ranges: s.ranges,
        intensities: s.intensities,
    }
}

/// `/cloud` at `stamp`: the finite returns of the scans, in base_link (each scan through its
/// lidar's mount), in the order the scans are given.
pub fn cloud(stamp: f64, scans: &[(Pose2, &LaserScan)]) -> PointCloud2 {
    let pts: Vec<CloudPoint> = scans
        .iter()
        .flat_map(|(mount, s)| scan_points(mount, s))
        .collect();
    xyzi_cloud(Header::new(Time::from_seconds(stamp), "base_link"), &pts)
}

/// The finite returns of one scan as base_link points.
fn scan_points<'a>(mount: &'a Pose2, s: &'a LaserScan) -> impl Iterator<Item = CloudPoint> + 'a {
    s.ranges
        .iter()
        .zip(&s.intensities)
        .enumerate()
        .filter(|(_, (r, _))| r.is_finite())
        .map(move |(i, (r, inten))| {
            let a = f64::from(s.angle_min) + i as f64 * f64::from(s.angle_increment);
            let local = Vec2::new(f64::from(*r) * a.cos(), f64::from(*r) * a.sin());
            let p = mount.transform_point(local);
            CloudPoint {
                x: p.x,
                y: p.y,
                z: 0.0,
                intensity: f64::from(*inten),
            }
        })
}
