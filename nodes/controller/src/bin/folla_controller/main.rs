//! `folla_controller` (node `/mpc_controller`): the MPC controller of folla on ROS 2.
//!
//! ```text
//! folla_controller [--ros-args [--params-file FILE]... [-p name:=value]... [-r from:=to]...]
//! folla_controller --help
//! ```
//! Subscribes `/odom`, `/obstacles`, `/plan`, `/map`, `/tf`, `/tf_static`; publishes
//! `/cmd_vel_nav` (Twist, or TwistStamped with `stamped_cmd_vel`; the collision monitor
//! turns it into `/cmd_vel`), `~/diagnostics`, `~/markers`
//! and, with `record_inputs`, `~/inputs`; calls `/replan`. The behaviour is
//! [`folla_controller::ControllerNode`]'s: this file only maps topics, the service client and
//! a 5 ms timer onto it and publishes what it returns.

use folla_controller::{
    CmdVel, ControllerInput, ControllerNode, ControllerOutput, ControllerParams,
};
use folla_msgs::diagnostic_msgs::DiagnosticArray;
use folla_msgs::folla_msgs::{Replan, ReplanResponse};
use folla_msgs::geometry_msgs::{Twist, TwistStamped};
use folla_msgs::visualization_msgs::MarkerArray;
use folla_ros::driver::Received;
use folla_ros::ros2_client::Publisher;
use folla_ros::{qos, run_node_with_args, warn_throttled, NodeRuntime, ServiceClient, Throttle};
use futures::stream::{self, FuturesUnordered, StreamExt};
use std::future::Future;
use std::pin::Pin;
use std::process::ExitCode;
use std::time::Duration;

const NODE: &str = "mpc_controller";
/// How often the loop asks the core whether a step is due (wall time).
const POLL: Duration = Duration::from_millis(5);

/// The MPC controller of folla (node /mpc_controller): tracks /plan around pedestrians.
///
/// Subscribes /odom, /obstacles, /plan, /map, /tf and /tf_static; publishes /cmd_vel_nav (Twist,
/// or TwistStamped with `stamped_cmd_vel`), ~/diagnostics and ~/markers; calls /replan when
/// the tracking error grows. Parameters: params/mpc_controller.yaml.
#[derive(clap::Parser)]
#[command(version)]
struct Cli {}

fn main() -> ExitCode {
    run_node_with_args::<ControllerParams, Cli, _, _, anyhow::Error>(NODE, |rt, Cli {}| run(rt))
}

/// `/cmd_vel_nav` in the type the parameters ask for.
enum CmdPublisher {
    Plain(Publisher<Twist>),
    Stamped(Publisher<TwistStamped>),
}

struct Outputs {
    cmd: CmdPublisher,
    diagnostics: Publisher<DiagnosticArray>,
    markers: Publisher<MarkerArray>,
    throttle: Throttle,
}

type Call<'a> = Pin<Box<dyn Future<Output = (u64, Result<ReplanResponse, String>)> + 'a>>;

async fn run(mut rt: NodeRuntime<ControllerParams>) -> anyhow::Result<()> {
    let params = rt.params().clone();
    let mut core = ControllerNode::new(params.clone())?;
    let clock = rt.clock();
    let mut log = rt.input_log(params.record_inputs, &params)?;
    // Publishers reliable, keep last 1: only the newest command / state counts.
    let outputs = Outputs {
        cmd: if params.stamped_cmd_vel {
            CmdPublisher::Stamped(rt.publisher("/cmd_vel_nav", qos::command())?)
        } else {
            CmdPublisher::Plain(rt.publisher("/cmd_vel_nav", qos::command())?)
        },
        diagnostics: rt.publisher("~/diagnostics", qos::command())?,
        markers: rt.publisher("~/markers", qos::command())?,
        throttle: Throttle::new(Duration::from_secs(5)),
    };
    use ControllerInput as I;
    let mut inputs = stream::select_all([
        // Best effort: matches any odometry publisher (sensor data).
        rt.input_stream("/odom", qos::sensor_subscriber(), |m| I::Odom(Box::new(m)))?,
        // Reliable keep last 1, like its publisher: only the newest matters.
        rt.input_stream("/obstacles", qos::command_subscriber(), I::Obstacles)?,
        // Transient local: a late start still gets the latest plan and map.
        rt.input_stream("/plan", qos::latched(), I::Plan)?,
        rt.input_stream("/map", qos::latched(), I::Map)?,
        rt.input_stream("/tf", qos::tf(), I::Tf)?,
        rt.input_stream("/tf_static", qos::tf_static(), I::TfStatic)?,
    ]);
    let replan: ServiceClient<Replan> = rt.service_client("/replan")?;
    // The core times calls out on the node clock; this wall-time cap only frees a call that
    // never returns.
    let wall_cap = Duration::from_secs_f64(2.0 * params.replan_timeout + 1.0);
    let mut calls: FuturesUnordered<Call<'_>> = FuturesUnordered::new();
    let stop = rt.shutdown();
    let mut poll = tokio::time::interval(POLL);
    poll.set_missed_tick_behavior(tokio::time::MissedTickBehavior::Skip);
    tracing::info!(frame = %params.global_frame, tau = params.tau, "mpc_controller started");

    loop {
        let input = tokio::select! {
            _ = stop.wait() => break,
            r = inputs.next() => match r {
                Some(Received::Input(i)) => i,
                Some(Received::Error { topic, error }) => {
                    warn_throttled!(outputs.throttle, &topic, "{topic}: {error}");
                    continue;
                }
                None => break,
            },
            Some((call_id, reply)) = calls.next() => I::ReplanReply { call_id, reply },
            _ = poll.tick() => match clock.now_opt() {
                Some(now) if core.tick_due(now) => I::Tick,
                _ => continue,
            },
        };
        for out in log.handle(&mut core, &clock, input) {
            match out {
                ControllerOutput::ReplanCall { call_id, request } => {
                    let client = &replan;
                    calls.push(Box::pin(async move {
                        let reply = match tokio::time::timeout(wall_cap, client.call(request)).await
                        {
                            Ok(r) => r.map_err(|e| e.to_string()),
                            Err(_) => Err(format!("no answer within {} s", wall_cap.as_secs_f64())),
                        };
                        (call_id, reply)
                    }));
                }
                other => publish(&outputs, other),
            }
        }
    }
    for out in log.handle(&mut core, &clock, I::Shutdown) {
        publish(&outputs, out);
    }
    // Give the reliable writer a moment to deliver the final zero.
    tokio::time::sleep(Duration::from_millis(100)).await;
    Ok(())
}

fn publish(o: &Outputs, out: ControllerOutput) {
    let result = match out {
        ControllerOutput::Cmd(CmdVel::Plain(m)) => match &o.cmd {
            CmdPublisher::Plain(p) => p.publish(m).map_err(|e| format!("/cmd_vel_nav: {e:?}")),
            CmdPublisher::Stamped(_) => Err("/cmd_vel_nav: publisher type mismatch".into()),
        },
        ControllerOutput::Cmd(CmdVel::Stamped(m)) => match &o.cmd {
            CmdPublisher::Stamped(p) => p.publish(m).map_err(|e| format!("/cmd_vel_nav: {e:?}")),
            CmdPublisher::Plain(_) => Err("/cmd_vel_nav: publisher type mismatch".into()),
        },
        ControllerOutput::Diagnostics(m) => o
            .diagnostics
            .publish(m)
            .map_err(|e| format!("~/diagnostics: {e:?}")),
        ControllerOutput::Markers(m) => o
            .markers
            .publish(m)
            .map_err(|e| format!("~/markers: {e:?}")),
        ControllerOutput::Log(e) => {
            e.emit();
            Ok(())
        }
        ControllerOutput::ReplanCall { .. } => Ok(()),
    };
    if let Err(e) = result {
        warn_throttled!(o.throttle, "publish", "{e}");
    }
}
