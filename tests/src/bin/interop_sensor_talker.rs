//! Test node: publishes the sensor topics of docs/interfaces.md with deterministic values
//! (`folla_system_tests::data`), for Cyclone DDS readers to check:
//! - `/tf_static` once at start (transient local, all static transforms in one message),
//! - `/scan_front` LaserScan with 811 beams and `/cloud` PointCloud2 with `POINTS` points
//!   (first user argument, default 2000, i.e. 32 000 bytes, several DDS fragments) every
//!   100 ms until SIGINT/SIGTERM.

use std::time::Duration;

use folla_msgs::{
    geometry_msgs::{Transform, TransformStamped, Vector3},
    point_cloud::{xyzi_cloud, CloudPoint},
    quaternion,
    sensor_msgs::{LaserScan, PointCloud2},
    std_msgs::Header,
    tf2_msgs::TFMessage,
    Time,
};
use folla_ros::{qos, run_node_with_args};
use folla_system_tests::{data, TestParams};

/// The static transforms: map → odom identity, the two lidars on base_link.
pub fn static_transforms() -> TFMessage {
    let tf = |parent: &str, child: &str, x: f64, y: f64, yaw: f64| TransformStamped {
        header: Header::new(Time::new(100, 5), parent),
        child_frame_id: child.into(),
        transform: Transform {
            translation: Vector3::new(x, y, 0.0),
            rotation: quaternion::from_yaw(yaw),
        },
    };
    TFMessage {
        transforms: vec![
            tf("map", "odom", 0.0, 0.0, 0.0),
            tf("base_link", "laser_front", 0.45, 0.30, 45f64.to_radians()),
            tf(
                "base_link",
                "laser_rear",
                -0.45,
                -0.30,
                (-135f64).to_radians(),
            ),
        ],
    }
}

fn scan(seq: u32) -> LaserScan {
    let n = 811;
    let angle_min = (-135f32).to_radians();
    let angle_max = 135f32.to_radians();
    LaserScan {
        header: Header::new(Time::new(7, seq), "laser_front"),
        angle_min,
        angle_max,
        angle_increment: (angle_max - angle_min) / (n - 1) as f32,
        time_increment: 1.0 / 15.0 / 1080.0,
        scan_time: 1.0 / 15.0,
        range_min: 0.05,
        range_max: 10.0,
        ranges: (0..n).map(data::scan_range).collect(),
        intensities: (0..n).map(data::scan_intensity).collect(),
    }
}

fn cloud(points: usize, seq: u32) -> PointCloud2 {
    let pts: Vec<CloudPoint> = (0..points)
        .map(|i| {
            let [x, y, z, intensity] = data::cloud_point(i).map(f64::from);
            CloudPoint { x, y, z, intensity }
        })
        .collect();
    xyzi_cloud(Header::new(Time::new(8, seq), "base_link"), &pts)
}

/// Test node: publishes /tf_static once, then /scan_front and /cloud every 100 ms.
#[derive(clap::Parser)]
#[command(version)]
struct Cli {
    /// Points per /cloud message.
    #[arg(default_value_t = 2000)]
    points: usize,
}

fn main() -> std::process::ExitCode {
    run_node_with_args::<TestParams, Cli, _, _, anyhow::Error>(
        "sensor_talker",
        |mut rt, cli| async move {
            let points = cli.points;
            let tf_static = rt.publisher::<TFMessage>("/tf_static", qos::tf_static())?;
            let scans = rt.publisher::<LaserScan>("/scan_front", qos::sensor_publisher())?;
            let clouds = rt.publisher::<PointCloud2>("/cloud", qos::sensor_publisher())?;
            tf_static
                .publish(static_transforms())
                .map_err(|e| anyhow::anyhow!("tf_static: {e}"))?;
            println!("READY");
            let stop = rt.shutdown();
            let mut tick = tokio::time::interval(Duration::from_millis(100));
            let mut seq = 0u32;
            loop {
                tokio::select! {
                    _ = stop.wait() => break,
                    _ = tick.tick() => {
                        if let Err(e) = scans.publish(scan(seq)) { tracing::warn!("scan: {e}"); }
                        if let Err(e) = clouds.publish(cloud(points, seq)) { tracing::warn!("cloud: {e}"); }
                        seq += 1;
                    }
                }
            }
            println!("SENT {seq}");
            Ok(())
        },
    )
}
