//! The one place `folla_sim` library values become `folla_msgs` messages.

use folla_msgs::folla_msgs::{Obstacle as ObstacleMsg, ObstacleArray};
use folla_msgs::geometry_msgs::{
    Point, Pose, PoseWithCovariance, Quaternion, Transform, TransformStamped, Twist,
    TwistWithCovariance, Vector3,
};
use folla_msgs::nav_msgs::{MapMetaData, OccupancyGrid, Odometry};
use folla_msgs::point_cloud::{xyzi_cloud, CloudPoint};
use folla_msgs::sensor_msgs::{LaserScan as LaserScanMsg, PointCloud2};
use folla_msgs::std_msgs::Header;
use folla_msgs::tf2_msgs::TFMessage;
use folla_msgs::Time;
use folla_sim::{LaserScan, OdometrySample, StaticTransform};
use folla_types::{GridMap, Obstacle, Pose2, Twist2};

pub fn stamp(t: f64) -> Time {
    Time::from_seconds(t)
}

fn transform(pose: &Pose2) -> Transform {
    Transform {
        translation: Vector3::new(pose.x, pose.y, 0.0),
        rotation: Quaternion::from_yaw(pose.yaw),
    }
}

/// `/cmd_vel` → unicycle command (linear.x, angular.z).
pub fn twist_in(msg: &Twist) -> Twist2 {
    Twist2::new(msg.linear.x, msg.angular.z)
}

pub fn odometry(o: &OdometrySample) -> Odometry {
    Odometry {
        header: Header::new(stamp(o.stamp), "odom"),
        child_frame_id: "base_link".into(),
        pose: PoseWithCovariance {
            pose: Pose::from_xy_yaw(o.pose.x, o.pose.y, o.pose.yaw),
            covariance: [0.0; 36],
        },
        twist: TwistWithCovariance {
            twist: Twist {
                linear: Vector3::new(o.twist.v, 0.0, 0.0),
                angular: Vector3::new(0.0, 0.0, o.twist.omega),
            },
            covariance: [0.0; 36],
        },
    }
}

/// `/tf`: odom → base_link.
pub fn odom_tf(o: &OdometrySample) -> TFMessage {
    TFMessage {
        transforms: vec![TransformStamped {
            header: Header::new(stamp(o.stamp), "odom"),
            child_frame_id: "base_link".into(),
            transform: transform(&o.pose),
        }],
    }
}

/// `/tf_static`: all static transforms in one message.
pub fn static_tf(t: f64, list: &[StaticTransform]) -> TFMessage {
    TFMessage {
        transforms: list
            .iter()
            .map(|s| TransformStamped {
                header: Header::new(stamp(t), s.parent),
                child_frame_id: s.child.clone(),
                transform: transform(&s.pose),
            })
            .collect(),
    }
}

pub fn scan(s: &LaserScan) -> LaserScanMsg {
    LaserScanMsg {
        header: Header::new(stamp(s.stamp), s.frame_id.clone()),
        angle_min: s.angle_min,
        angle_max: s.angle_max,
        angle_increment: s.angle_increment,
        time_increment: s.time_increment,
        scan_time: s.scan_time,
        range_min: s.range_min,
        range_max: s.range_max,
        ranges: s.ranges.clone(),
        intensities: s.intensities.clone(),
    }
}

/// `/cloud`: the finite returns of both scans, in base_link (each scan through its mount).
pub fn cloud(t: f64, scans: &[(Pose2, &LaserScan)]) -> PointCloud2 {
    let mut pts = Vec::new();
    for (mount, s) in scans {
        for (i, (r, inten)) in s.ranges.iter().zip(&s.intensities).enumerate() {
            if !r.is_finite() {
                continue;
            }
            let a = f64::from(s.angle_min) + i as f64 * f64::from(s.angle_increment);
            let local = folla_types::Vec2::new(f64::from(*r) * a.cos(), f64::from(*r) * a.sin());
            let p = mount.transform_point(local);
            pts.push(CloudPoint {
                x: p.x,
                y: p.y,
                z: 0.0,
                intensity: f64::from(*inten),
            });
        }
    }
    xyzi_cloud(Header::new(stamp(t), "base_link"), &pts)
}

pub fn pedestrians(t: f64, obstacles: &[Obstacle]) -> ObstacleArray {
    ObstacleArray {
        header: Header::new(stamp(t), "map"),
        obstacles: obstacles
            .iter()
            .map(|o| ObstacleMsg {
                id: o.id,
                position: Point::new(o.position.x, o.position.y, 0.0),
                velocity: Vector3::new(o.velocity.x, o.velocity.y, 0.0),
                radius: o.radius,
            })
            .collect(),
    }
}

pub fn map(t: f64, g: &GridMap) -> OccupancyGrid {
    OccupancyGrid {
        header: Header::new(stamp(t), "map"),
        info: MapMetaData {
            map_load_time: stamp(t),
            resolution: g.resolution() as f32,
            width: g.width(),
            height: g.height(),
            origin: Pose::from_xy_yaw(g.origin().x, g.origin().y, 0.0),
        },
        data: g.data().to_vec(),
    }
}
