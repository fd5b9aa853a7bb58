//! `folla_goal X Y [YAW] [--frame map] [--ros-args ...]`: publishes one goal on `/goal_pose`.
//! `folla_goal --help` says so; the command line is [`GoalArgs`].
//!
//! Publisher QoS of `/goal_pose` (docs/interfaces.md): reliable, volatile, keep last 1. Waits until
//! a subscriber is matched (at most 5 s; then it publishes anyway and warns) and 0.5 s more
//! for the subscriber's side of discovery, publishes once,
//! lingers 1 s so reliable delivery (and any repair) completes, and exits 0. The stamp is the
//! node clock's now (`/clock` time with `use_sim_time:=true`, 0 before the first `/clock`,
//! as `ros2 topic pub` does). Prints one line `GOAL {json}` on stdout.
//!
//! Exit codes: 0 published; 2 bad numbers, options or ROS arguments; 1 DDS failure.

use std::process::ExitCode;
use std::time::Duration;

use folla_msgs::geometry_msgs::PoseStamped;
use folla_ros::{qos, run_setup, NodeSetup};
use folla_tools::goal::{self, GoalArgs};
use folla_tools::GoalParams;

const NODE: &str = "folla_goal";
/// How long to wait for a matched subscriber before publishing anyway.
const MATCH_TIMEOUT: Duration = Duration::from_secs(5);
/// How long to wait after the match before publishing: the match is seen on this side first,
/// and a volatile reader that has not yet matched this writer when the sample goes out skips
/// it (Cyclone DDS does), so give its discovery a moment.
const SETTLE: Duration = Duration::from_millis(500);
/// How long to stay after publishing, so the reliable writer can repair a lost sample.
const LINGER: Duration = Duration::from_secs(1);

fn main() -> ExitCode {
    // Own arguments first (GoalArgs): `--help` and bad numbers end here, before any DDS.
    let argv = std::env::args().map(goal::plain_negative_number);
    let (setup, goal) =
        match NodeSetup::<GoalParams>::from_command_line::<GoalArgs, _, _>(NODE, argv) {
            Ok(parsed) => parsed,
            Err(code) => return code,
        };
    run_setup::<_, _, _, anyhow::Error>(setup, |mut rt| async move {
        let publisher = rt.publisher::<PoseStamped>("/goal_pose", qos::command())?;
        let topic = rt.names().resolve("/goal_pose")?;
        let stop = rt.shutdown();
        let matched = tokio::select! {
            _ = stop.wait() => return Ok(()),
            r = tokio::time::timeout(MATCH_TIMEOUT, publisher.wait_for_subscription(rt.node())) => r.is_ok(),
        };
        if matched {
            tokio::time::sleep(SETTLE).await;
        } else {
            tracing::warn!(
                "no subscriber on {topic} after {} s; publishing anyway",
                MATCH_TIMEOUT.as_secs()
            );
        }
        let msg = goal.pose_stamped(rt.clock().now());
        publisher
            .publish(msg.clone())
            .map_err(|e| anyhow::anyhow!("publishing on {topic}: {e}"))?;
        let subscribers = publisher.get_subscription_count(rt.node());
        println!(
            "GOAL {{\"topic\":{topic:?},\"frame\":{:?},\"x\":{},\"y\":{},\"yaw\":{},\"subscribers\":{subscribers}}}",
            msg.header.frame_id, goal.x, goal.y, goal.yaw
        );
        tracing::info!(x = goal.x, y = goal.y, yaw = goal.yaw, frame = %goal.frame, subscribers, "goal published on {topic}");
        tokio::select! {
            _ = stop.wait() => {}
            _ = tokio::time::sleep(LINGER) => {}
        }
        Ok(())
    })
}
