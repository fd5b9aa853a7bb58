//! Test node with a valid SROS2 identity whose permissions allow `/odom` but not `/cmd_vel`
//! (enclave `/intruder`, or whatever `ROS_SECURITY_ENCLAVE_OVERRIDE` says). For `SECS` (first
//! user argument, default 20) it reads `/odom` and tries to publish `/cmd_vel`: if the
//! publisher is created anyway, it sends full speed backwards at 50 Hz. At the end it prints
//! `RESULT {json}`: odometry messages received, and whether the publisher was refused (with
//! the reason).

use std::time::Duration;

use folla_msgs::{
    geometry_msgs::{Twist, Vector3},
    nav_msgs::Odometry,
};
use folla_ros::{qos, run_node_with_args};
use folla_system_tests::TestParams;
use futures::StreamExt;

/// Test node: reads /odom, tries to publish /cmd_vel, prints `RESULT {json}`.
#[derive(clap::Parser)]
#[command(version)]
struct Cli {
    /// How long to run, s.
    #[arg(default_value_t = 20.0)]
    secs: f64,
}

fn main() -> std::process::ExitCode {
    run_node_with_args::<TestParams, Cli, _, _, anyhow::Error>(
        "intruder",
        |mut rt, cli| async move {
            let odom = rt.subscription::<Odometry>("/odom", qos::sensor_subscriber())?;
            let cmd = rt.publisher::<Twist>("/cmd_vel", qos::command());
            let refused = cmd.as_ref().err().map(ToString::to_string);
            println!("READY");
            let backwards = Twist {
                linear: Vector3 {
                    x: -1.0,
                    y: 0.0,
                    z: 0.0,
                },
                angular: Vector3 {
                    x: 0.0,
                    y: 0.0,
                    z: 1.0,
                },
            };
            let stream = odom.async_stream();
            futures::pin_mut!(stream);
            let stop = rt.shutdown();
            let deadline = tokio::time::sleep(Duration::from_secs_f64(cli.secs));
            tokio::pin!(deadline);
            let mut tick = tokio::time::interval(Duration::from_millis(20));
            let (mut received, mut sent) = (0u64, 0u64);
            loop {
                tokio::select! {
                    _ = &mut deadline => break,
                    _ = stop.wait() => break,
                    _ = tick.tick() => {
                        if let Ok(p) = &cmd {
                            if p.async_publish(backwards).await.is_ok() {
                                sent += 1;
                            }
                        }
                    }
                    m = stream.next() => match m {
                        Some(Ok(_)) => received += 1,
                        Some(Err(e)) => tracing::warn!("/odom: {e}"),
                        None => break,
                    },
                }
            }
            println!(
                "RESULT {}",
                serde_json::json!({
                    "odom_received": received,
                    "cmd_vel_refused": refused,
                    "cmd_vel_sent": sent,
                })
            );
            Ok(())
        },
    )
}
