//! Test node: waits for one geometry_msgs/PoseStamped on `/goal_pose` (best effort, as the
//! planner's goal subscriber) and prints it as `GOAL {json}`. Exits 1 after `SECS` (first
//! user argument, default 20) without a goal.

use std::time::Duration;

use anyhow::bail;
use folla_msgs::geometry_msgs::PoseStamped;
use folla_ros::{qos, run_node_with_args};
use folla_system_tests::TestParams;
use futures::StreamExt;

/// Test node: prints the first goal on /goal_pose as `GOAL {json}`.
#[derive(clap::Parser)]
#[command(version)]
struct Cli {
    /// How long to wait for a goal before exiting 1, s.
    #[arg(default_value_t = 20.0)]
    secs: f64,
}

fn main() -> std::process::ExitCode {
    run_node_with_args::<TestParams, Cli, _, _, anyhow::Error>(
        "goal_listener",
        |mut rt, cli| async move {
            let secs = cli.secs;
            let sub = rt.subscription::<PoseStamped>("/goal_pose", qos::goal_subscriber())?;
            println!("READY");
            let stream = sub.async_stream();
            futures::pin_mut!(stream);
            let stop = rt.shutdown();
            let deadline = tokio::time::sleep(Duration::from_secs_f64(secs));
            tokio::pin!(deadline);
            loop {
                tokio::select! {
                    _ = &mut deadline => bail!("no goal within {secs} s"),
                    _ = stop.wait() => bail!("stopped before a goal arrived"),
                    m = stream.next() => match m {
                        Some(Ok((g, _))) => {
                            let p = &g.pose.position;
                            let q = &g.pose.orientation;
                            println!(
                                "GOAL {}",
                                serde_json::json!({
                                    "frame": g.header.frame_id,
                                    "sec": g.header.stamp.sec, "nanosec": g.header.stamp.nanosec,
                                    "x": p.x, "y": p.y, "z": p.z,
                                    "qx": q.x, "qy": q.y, "qz": q.z, "qw": q.w,
                                })
                            );
                            return Ok(());
                        }
                        Some(Err(e)) => tracing::warn!("bad goal: {e}"),
                        None => bail!("subscription ended"),
                    },
                }
            }
        },
    )
}
