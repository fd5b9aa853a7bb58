//! Test node: calls folla_msgs/srv/Replan on `replan` (remappable) with reason
//! `tracking_error` and error 1.25, checks the answer, prints `REPLAN {json}`. Exits 1 if
//! no server answers within 20 s or the answer is wrong.

use std::time::Duration;

use anyhow::{bail, ensure};
use folla_msgs::folla_msgs::{Replan, ReplanRequest};
use folla_ros::run_node_with_args;
use folla_system_tests::TestParams;

/// Test node: calls Replan on `replan` once and checks the answer.
#[derive(clap::Parser)]
#[command(version)]
struct Cli {}

fn main() -> std::process::ExitCode {
    run_node_with_args::<TestParams, Cli, _, _, anyhow::Error>(
        "mpc_controller",
        |mut rt, Cli {}| async move {
            let client = rt.service_client::<Replan>("replan")?;
            let request = ReplanRequest {
                reason: "tracking_error".into(),
                tracking_error: 1.25,
            };
            let call = async {
                client.wait_for_service(rt.node()).await;
                client.call(request.clone()).await
            };
            let resp = match tokio::time::timeout(Duration::from_secs(20), call).await {
                Ok(r) => r?,
                Err(_) => bail!("no Replan answer within 20 s"),
            };
            ensure!(resp.success, "success is false");
            ensure!(
                resp.message == "replanned: tracking_error 1.25",
                "message {:?}",
                resp.message
            );
            ensure!(
                resp.trajectory.poses.len() == 5,
                "{} poses",
                resp.trajectory.poses.len()
            );
            for (k, p) in resp.trajectory.poses.iter().enumerate() {
                ensure!(p.header.stamp.sec == k as i32, "stamp of pose {k}");
                ensure!(
                    (p.pose.position.x - (k as f64 + 1.25)).abs() < 1e-12,
                    "x of pose {k}"
                );
            }
            println!(
                "REPLAN {}",
                serde_json::json!({"success": resp.success, "message": resp.message,
                               "poses": resp.trajectory.poses.len(),
                               "service": rt.names().resolve("replan")?})
            );
            Ok(())
        },
    )
}
