//! Test peer of `tests/record.rs` (node `/test_talker`): publishes known messages on the
//! topics of docs/interfaces.md with their QoS, for the recorder to record.
//!
//! ```text
//! folla_tools_test_talker [N] [--ros-args ...]
//! ```
//! 1. at once: one `/tf_static` (3 transforms) and one `/plan` (4 poses), both latched, so a
//!    recorder started later must still get them;
//! 2. waits (at most 20 s) until every publisher has a matched subscriber;
//! 3. N times (default 5), 50 ms apart: `/scan_front` (811 beams), `/odom`, `/obstacles`
//!    (2 obstacles), `/cmd_vel` (Twist, no header);
//! 4. prints `SENT N`, lingers 1 s, exits 0.
//!
//! `tests/record.rs` checks the Python reader's output against the values written here.

use std::time::Duration;

use anyhow::Context as _;
use folla_msgs::{
    folla_msgs::{Obstacle, ObstacleArray},
    geometry_msgs::{
        Point, Pose, PoseStamped, PoseWithCovariance, Transform, TransformStamped, Twist, Vector3,
    },
    nav_msgs::{Odometry, Path},
    quaternion,
    sensor_msgs::LaserScan,
    std_msgs::Header,
    tf2_msgs::TFMessage,
    Time,
};
use folla_ros::{qos, run_node_with_args};
use folla_tools::GoalParams;

/// Beams per scan (a TiM561's 270° at 1/3°).
const BEAMS: usize = 811;

fn scan(i: u32) -> LaserScan {
    LaserScan {
        header: Header::new(Time::new(10, i * 1000), "laser_front"),
        angle_min: -2.356_194_5,
        angle_max: 2.356_194_5,
        angle_increment: 0.005_817_764,
        time_increment: 0.0,
        scan_time: 1.0 / 15.0,
        range_min: 0.05,
        range_max: 10.0,
        // beam b of scan i: 1 + b/1000 + i m (float32; the test compares with a tolerance)
        ranges: (0..BEAMS)
            .map(|b| 1.0 + b as f32 / 1000.0 + i as f32)
            .collect(),
        intensities: Vec::new(),
    }
}

fn odom(i: u32) -> Odometry {
    Odometry {
        header: Header::new(Time::new(20 + i as i32, 0), "odom"),
        child_frame_id: "base_link".into(),
        pose: PoseWithCovariance {
            pose: Pose {
                position: Point {
                    x: 0.25 * f64::from(i),
                    y: -1.0,
                    z: 0.0,
                },
                orientation: quaternion::from_yaw(0.5),
            },
            ..PoseWithCovariance::default()
        },
        ..Odometry::default()
    }
}

fn obstacles(i: u32) -> ObstacleArray {
    let ob = |id: u32, x: f64| Obstacle {
        id,
        position: Point { x, y: 2.0, z: 0.0 },
        velocity: Vector3::new(0.5, 0.0, 0.0),
        radius: 0.3,
    };
    ObstacleArray {
        header: Header::new(Time::new(30, i), "map"),
        obstacles: vec![ob(i, 1.0), ob(100 + i, 2.0)],
    }
}

fn tf_static() -> TFMessage {
    let tf = |parent: &str, child: &str, x: f64| TransformStamped {
        header: Header::new(Time::new(1, 0), parent),
        child_frame_id: child.into(),
        transform: Transform {
            translation: Vector3::new(x, 0.0, 0.0),
            rotation: quaternion::from_yaw(0.0),
        },
    };
    TFMessage {
        transforms: vec![
            tf("map", "odom", 0.0),
            tf("base_link", "laser_front", 0.45),
            tf("base_link", "laser_rear", -0.45),
        ],
    }
}

fn plan() -> Path {
    Path {
        header: Header::new(Time::new(2, 0), "map"),
        poses: (0..4)
            .map(|k| PoseStamped {
                header: Header::new(Time::new(2 + k, 0), "map"),
                pose: Pose {
                    position: Point {
                        x: f64::from(k),
                        y: 0.5,
                        z: 0.0,
                    },
                    orientation: quaternion::from_yaw(0.0),
                },
            })
            .collect(),
    }
}

/// Test peer of the recorder's test: publishes known messages on folla's topics.
#[derive(clap::Parser)]
#[command(version)]
struct Cli {
    /// How many scans, odometries, obstacle arrays and commands to send.
    #[arg(default_value_t = 5)]
    n: u32,
}

fn main() -> std::process::ExitCode {
    run_node_with_args::<GoalParams, Cli, _, _, anyhow::Error>(
        "test_talker",
        |mut rt, Cli { n }| async move {
            let p_tf = rt.publisher::<TFMessage>("/tf_static", qos::tf_static())?;
            let p_plan = rt.publisher::<Path>("/plan", qos::latched())?;
            let p_scan = rt.publisher::<LaserScan>("/scan_front", qos::sensor_publisher())?;
            let p_odom = rt.publisher::<Odometry>("/odom", qos::odom())?;
            let p_obs = rt.publisher::<ObstacleArray>("/obstacles", qos::command())?;
            let p_cmd = rt.publisher::<Twist>("/cmd_vel", qos::command())?;
            let err = |t: &str, e: String| anyhow::anyhow!("{t}: {e}");
            p_tf.publish(tf_static())
                .map_err(|e| err("tf_static", e.to_string()))?;
            p_plan
                .publish(plan())
                .map_err(|e| err("plan", e.to_string()))?;
            println!("LATCHED");
            let node = rt.node();
            let all = async {
                p_tf.wait_for_subscription(node).await;
                p_plan.wait_for_subscription(node).await;
                p_scan.wait_for_subscription(node).await;
                p_odom.wait_for_subscription(node).await;
                p_obs.wait_for_subscription(node).await;
                p_cmd.wait_for_subscription(node).await;
            };
            tokio::time::timeout(Duration::from_secs(20), all)
                .await
                .context("no recorder matched within 20 s")?;
            // Matching is seen by this side first; give the reader side a moment too.
            tokio::time::sleep(Duration::from_millis(300)).await;
            println!("MATCHED");
            for i in 0..n {
                p_scan
                    .publish(scan(i))
                    .map_err(|e| err("scan", e.to_string()))?;
                p_odom
                    .publish(odom(i))
                    .map_err(|e| err("odom", e.to_string()))?;
                p_obs
                    .publish(obstacles(i))
                    .map_err(|e| err("obstacles", e.to_string()))?;
                let cmd = Twist {
                    linear: Vector3::new(0.1 * f64::from(i), 0.0, 0.0),
                    angular: Vector3::new(0.0, 0.0, -0.2),
                };
                p_cmd
                    .publish(cmd)
                    .map_err(|e| err("cmd_vel", e.to_string()))?;
                tokio::time::sleep(Duration::from_millis(50)).await;
            }
            println!("SENT {n}");
            tokio::time::sleep(Duration::from_secs(1)).await;
            Ok(())
        },
    )
}
