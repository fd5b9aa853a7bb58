//! Test node: serves folla_msgs/srv/Replan on `replan` (remappable) until SIGINT/SIGTERM.
//! The answer is a function of the request, so the client can check it: success, message
//! `replanned: <reason> <tracking_error>`, and a 5-pose path along x stamped 0..4 s.

use folla_msgs::{
    folla_msgs::{Replan, ReplanResponse},
    geometry_msgs::{Pose, PoseStamped},
    nav_msgs::Path,
    std_msgs::Header,
    Time,
};
use folla_ros::run_node_with_args;
use folla_system_tests::TestParams;

/// The response the server gives to `(reason, tracking_error)`.
pub fn answer(reason: &str, tracking_error: f64) -> ReplanResponse {
    let poses = (0..5)
        .map(|k| {
            let mut pose = Pose::default();
            pose.position.x = f64::from(k) + tracking_error;
            PoseStamped {
                header: Header::new(Time::new(k, 0), "map"),
                pose,
            }
        })
        .collect();
    ReplanResponse {
        success: true,
        message: format!("replanned: {reason} {tracking_error}"),
        trajectory: Path {
            header: Header::new(Time::new(0, 0), "map"),
            poses,
        },
    }
}

/// Test node: serves Replan on `replan` until SIGINT/SIGTERM.
#[derive(clap::Parser)]
#[command(version)]
struct Cli {}

fn main() -> std::process::ExitCode {
    run_node_with_args::<TestParams, Cli, _, _, anyhow::Error>(
        "global_planner",
        |mut rt, Cli {}| async move {
            let server = rt.service_server::<Replan>("replan")?;
            println!("READY {}", rt.names().resolve("replan")?);
            let stop = rt.shutdown();
            let mut served = 0;
            loop {
                tokio::select! {
                    _ = stop.wait() => break,
                    r = server.next_request() => match r {
                        Ok((id, req)) => {
                            server.respond(id, answer(&req.reason, req.tracking_error)).await?;
                            served += 1;
                            println!("SERVED {served}");
                        }
                        Err(e) => tracing::warn!("bad request: {e}"),
                    },
                }
            }
            Ok(())
        },
    )
}
