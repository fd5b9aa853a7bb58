//! `folla_goal X Y [YAW] [--frame map] [--action] [--ros-args ...]`: publishes one goal on
//! `/goal_pose`, or with `--action` sends it to `/navigate_to_pose`
//! (nav2_msgs/action/NavigateToPose), prints its progress and exits with its result (exit
//! codes in [`GoalArgs`]'s help). `folla_goal --help` says so; the command line is
//! [`GoalArgs`].
//!
//! Publisher QoS of `/goal_pose` (docs/interfaces.md): reliable, volatile, keep last 1. Waits until
//! a subscriber is matched (at most 5 s; then it publishes anyway and warns) and 0.5 s more
//! for the subscriber's side of discovery, publishes once,
//! lingers 1 s so reliable delivery (and any repair) completes, and exits 0. The stamp is the
//! node clock's now (`/clock` time with `use_sim_time:=true`, 0 before the first `/clock`,
//! as `ros2 topic pub` does). Prints one line `GOAL {json}` on stdout.
//!
//! Exit codes without `--action`: 0 published; 2 bad numbers, options or ROS arguments; 1 DDS
//! failure.

use std::process::ExitCode;
use std::time::Duration;

use folla_msgs::geometry_msgs::PoseStamped;
use folla_msgs::nav2_msgs::{NavigateToPose, NavigateToPoseGoal};
use folla_ros::{qos, run_setup, NodeRuntime, NodeSetup};
use folla_tools::goal::{self, GoalArgs};
use folla_tools::GoalParams;
use futures::StreamExt;
use std::sync::atomic::{AtomicU8, Ordering};
use std::sync::Arc;

const NODE: &str = "folla_goal";
/// How long to wait for a matched subscriber before publishing anyway.
const MATCH_TIMEOUT: Duration = Duration::from_secs(5);
/// How long to wait after the match before publishing: the match is seen on this side first,
/// and a volatile reader that has not yet matched this writer when the sample goes out skips
/// it (Cyclone DDS does), so give its discovery a moment.
const SETTLE: Duration = Duration::from_millis(500);
/// How long to stay after publishing, so the reliable writer can repair a lost sample.
const LINGER: Duration = Duration::from_secs(1);
/// How long `--action` waits for the action server.
const SERVER_TIMEOUT: Duration = Duration::from_secs(10);
/// Least time between two progress lines.
const PROGRESS_PERIOD: Duration = Duration::from_millis(500);

fn main() -> ExitCode {
    // Own arguments first (GoalArgs): `--help` and bad numbers end here, before any DDS.
    let argv = std::env::args().map(goal::plain_negative_number);
    let (setup, goal) =
        match NodeSetup::<GoalParams>::from_command_line::<GoalArgs, _, _>(NODE, argv) {
            Ok(parsed) => parsed,
            Err(code) => return code,
        };
    if goal.action {
        let code = Arc::new(AtomicU8::new(goal::EXIT_FAILURE));
        let set = Arc::clone(&code);
        let ran = run_setup::<_, _, _, anyhow::Error>(setup, |rt| async move {
            set.store(navigate(rt, &goal).await?, Ordering::SeqCst);
            Ok(())
        });
        if ran != ExitCode::SUCCESS {
            return ran;
        }
        return ExitCode::from(code.load(Ordering::SeqCst));
    }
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

/// `--action`: sends the goal to `/navigate_to_pose`, prints progress, returns the exit code
/// of its result. Ctrl-C cancels the goal and waits for its end.
async fn navigate(
    mut rt: NodeRuntime<folla_tools::GoalParams>,
    args: &GoalArgs,
) -> anyhow::Result<u8> {
    let client = rt.action_client::<NavigateToPose>("/navigate_to_pose")?;
    let stop = rt.shutdown();
    if tokio::time::timeout(SERVER_TIMEOUT, client.wait_for_server(rt.node()))
        .await
        .is_err()
    {
        eprintln!(
            "folla_goal: no /navigate_to_pose action server after {} s",
            SERVER_TIMEOUT.as_secs()
        );
        return Ok(goal::EXIT_FAILURE);
    }
    let pose = args.pose_stamped(rt.clock().now());
    let (id, accepted) = client
        .send_goal(NavigateToPoseGoal {
            pose,
            behavior_tree: String::new(),
        })
        .await?;
    if !accepted {
        println!("RESULT {{\"status\":\"rejected\"}}");
        return Ok(goal::EXIT_REJECTED);
    }
    println!(
        "goal {} to ({}, {}) accepted by /navigate_to_pose",
        id.hex(),
        args.x,
        args.y
    );
    let mut feedback = Box::pin(client.feedback(id)?);
    let result = client.result(id);
    tokio::pin!(result);
    let mut last_line: Option<std::time::Instant> = None;
    let mut canceled = false;
    let (status, result) = loop {
        tokio::select! {
            r = &mut result => break r?,
            f = feedback.next() => {
                if let Some(Ok(f)) = f {
                    if last_line.is_none_or(|t| t.elapsed() >= PROGRESS_PERIOD) {
                        last_line = Some(std::time::Instant::now());
                        println!("{}", goal::progress_line(&f));
                    }
                }
            }
            _ = stop.wait(), if !canceled => {
                canceled = true;
                eprintln!("folla_goal: canceling the goal");
                let r = client.cancel(id).await?;
                eprintln!("folla_goal: cancel answered, return code {}", r.return_code);
            }
        }
    };
    print_result(status, &result);
    Ok(goal::exit_code(status))
}

fn print_result(status: i8, r: &folla_msgs::nav2_msgs::NavigateToPoseResult) {
    println!(
        "RESULT {{\"status\":{:?},\"error_code\":{},\"error_msg\":{:?}}}",
        goal::status_name(status),
        r.error_code(),
        r.error_msg()
    );
}
