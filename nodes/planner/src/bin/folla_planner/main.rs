//! `folla_planner` (node `/global_planner`): the RRTx global planner on ROS 2.
//!
//! ```text
//! folla_planner [--ros-args [--params-file FILE]... [-p name:=value]... [-r from:=to]...]
//! folla_planner --help
//! ```
//! Subscribes `/map` (nav_msgs/OccupancyGrid, transient local), `/obstacles`
//! (folla_msgs/ObstacleArray), `/goal_pose` (geometry_msgs/PoseStamped, best effort), `/odom`
//! (the wheelchair's speed), `/tf` + `/tf_static` (`map → base_link`, latest). Publishes
//! `/plan` (nav_msgs/Path, transient local, each pose stamped with the time law),
//! `~/diagnostics`, `~/markers` and, with `record_inputs`, `~/inputs`; serves `/replan`
//! (folla_msgs/srv/Replan). The behaviour is [`folla_planner::PlannerNode`]'s (its module
//! documentation says what the node does and what `~/diagnostics` carries): this file only
//! maps topics, the service and a `cycle_period` timer onto it and publishes what it returns.

use folla_msgs::diagnostic_msgs::DiagnosticArray;
use folla_msgs::folla_msgs::Replan;
use folla_msgs::nav_msgs::Path;
use folla_msgs::visualization_msgs::MarkerArray;
use folla_planner::{PlannerInput, PlannerNode, PlannerOutput, PlannerParams};
use folla_ros::driver::Received;
use folla_ros::ros2_client::Publisher;
use folla_ros::{qos, run_node_with_args, warn_throttled, NodeRuntime, Throttle};
use futures::stream::{self, StreamExt};
use std::process::ExitCode;
use std::time::Duration;

const NODE: &str = "global_planner";

/// The RRTx global planner of folla (node /global_planner).
///
/// Plans from the wheelchair's pose to the goal on /goal_pose around the walls of /map and
/// the pedestrians on /obstacles; publishes /plan (transient local, time-law stamps),
/// ~/diagnostics and ~/markers, and serves /replan. Parameters: params/global_planner.yaml.
#[derive(clap::Parser)]
#[command(version)]
struct Cli {}

fn main() -> ExitCode {
    run_node_with_args::<PlannerParams, Cli, _, _, anyhow::Error>(NODE, |rt, Cli {}| run(rt))
}

struct Outputs {
    plan: Publisher<Path>,
    markers: Publisher<MarkerArray>,
    diagnostics: Publisher<DiagnosticArray>,
    throttle: Throttle,
}

async fn run(mut rt: NodeRuntime<PlannerParams>) -> anyhow::Result<()> {
    let params = rt.params().clone();
    let mut core = PlannerNode::new(params.clone());
    let clock = rt.clock();
    let mut log = rt.input_log(params.record_inputs, &params)?;
    let outputs = Outputs {
        // Reliable, transient local, keep last 1: a controller started later gets the plan.
        plan: rt.publisher("/plan", qos::latched())?,
        // Reliable, volatile, keep last 1: only the newest drawing counts.
        markers: rt.publisher("~/markers", qos::command())?,
        diagnostics: rt.publisher("~/diagnostics", qos::diagnostics_queue())?,
        throttle: Throttle::new(Duration::from_secs(5)),
    };
    use PlannerInput as I;
    let mut inputs = stream::select_all([
        // Transient local: a map published before we started arrives.
        rt.input_stream("/map", qos::latched(), I::Map)?,
        // Reliable keep last 1 (perception publishes reliable; only the newest counts).
        rt.input_stream("/obstacles", qos::command_subscriber(), I::Obstacles)?,
        // Best effort keep last 1, matching RViz, `ros2 topic pub` and our CLI.
        rt.input_stream("/goal_pose", qos::goal_subscriber(), I::Goal)?,
        // Best effort: matches any odometry publisher (sensor data).
        rt.input_stream("/odom", qos::sensor_subscriber(), |m| I::Odom(Box::new(m)))?,
        rt.input_stream("/tf", qos::tf(), I::Tf)?,
        rt.input_stream("/tf_static", qos::tf_static(), I::TfStatic)?,
    ]);
    let replan = rt.service_server::<Replan>("/replan")?;
    let stop = rt.shutdown();
    let mut tick = tokio::time::interval(Duration::from_secs_f64(params.cycle_period));
    tick.set_missed_tick_behavior(tokio::time::MissedTickBehavior::Delay);
    tracing::info!(
        frame = %params.global_frame,
        max_nodes = params.max_nodes,
        epsilon = params.epsilon,
        "global planner started; waiting for /map"
    );
    // Request ids of the DDS service, by the core's call ids.
    let mut requests = Vec::new();
    let mut next_call: u64 = 1;

    loop {
        let input = tokio::select! {
            _ = stop.wait() => break,
            req = replan.next_request() => match req {
                Ok((id, request)) => {
                    requests.push((next_call, id));
                    next_call += 1;
                    I::Replan { call_id: next_call - 1, request }
                }
                Err(e) => {
                    warn_throttled!(outputs.throttle, "/replan", "/replan: {e}");
                    continue;
                }
            },
            r = inputs.next() => match r {
                Some(Received::Input(i)) => i,
                Some(Received::Error { topic, error }) => {
                    warn_throttled!(outputs.throttle, &topic, "{topic}: {error}");
                    continue;
                }
                None => break,
            },
            _ = tick.tick() => I::Tick,
        };
        for out in log.handle(&mut core, &clock, input) {
            match out {
                PlannerOutput::ReplanResponse { call_id, response } => {
                    let Some(k) = requests.iter().position(|(c, _)| *c == call_id) else {
                        continue;
                    };
                    let (_, id) = requests.swap_remove(k);
                    if let Err(e) = replan.respond(id, response).await {
                        warn_throttled!(
                            outputs.throttle,
                            "/replan",
                            "/replan: response not sent: {e}"
                        );
                    }
                }
                other => publish(&outputs, other),
            }
        }
    }
    for out in log.handle(&mut core, &clock, I::Shutdown) {
        publish(&outputs, out);
    }
    tracing::info!("global planner stopped");
    Ok(())
}

fn publish(o: &Outputs, out: PlannerOutput) {
    let result = match out {
        PlannerOutput::Plan(m) => o.plan.publish(m).map_err(|e| format!("/plan: {e:?}")),
        PlannerOutput::Diagnostics(m) => o
            .diagnostics
            .publish(m)
            .map_err(|e| format!("~/diagnostics: {e:?}")),
        PlannerOutput::Markers(m) => o
            .markers
            .publish(m)
            .map_err(|e| format!("~/markers: {e:?}")),
        PlannerOutput::Log(e) => {
            e.emit();
            Ok(())
        }
        PlannerOutput::ReplanResponse { .. } => Ok(()),
    };
    if let Err(e) = result {
        warn_throttled!(o.throttle, "publish", "{e}");
    }
}
