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
//! (folla_msgs/srv/Replan) and the `/navigate_to_pose` action (nav2_msgs/action/NavigateToPose,
//! its three services polled every [`ACTION_POLL`]). The behaviour is [`folla_planner::PlannerNode`]'s (its module
//! documentation says what the node does and what `~/diagnostics` carries): this file only
//! maps topics, the service and a `cycle_period` timer onto it and publishes what it returns.

use folla_msgs::diagnostic_msgs::DiagnosticArray;
use folla_msgs::folla_msgs::Replan;
use folla_msgs::nav2_msgs::NavigateToPoseGetResultRequest;
use folla_msgs::nav2_msgs::{NavigateToPose, NavigateToPoseSendGoalRequest};
use folla_msgs::nav_msgs::Path;
use folla_msgs::visualization_msgs::MarkerArray;
use folla_planner::{PlannerInput, PlannerNode, PlannerOutput, PlannerParams};
use folla_ros::driver::Received;
use folla_ros::ros2_client::{Publisher, RmwRequestId};
use folla_ros::{qos, run_node_with_args, warn_throttled, ActionServer, NodeRuntime, Throttle};
use futures::stream::{self, StreamExt};
use std::collections::VecDeque;
use std::process::ExitCode;
use std::time::Duration;

const NODE: &str = "global_planner";
/// How often the action's services are polled for requests.
const ACTION_POLL: Duration = Duration::from_millis(50);

/// The RRTx global planner of folla (node /global_planner).
///
/// Plans from the wheelchair's pose to the goal on /goal_pose around the walls of /map and
/// the pedestrians on /obstacles; publishes /plan (transient local, time-law stamps),
/// ~/diagnostics and ~/markers, serves /replan and the /navigate_to_pose action
/// (nav2_msgs/action/NavigateToPose). Parameters: params/global_planner.yaml.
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
    action: ActionServer<NavigateToPose>,
    throttle: Throttle,
}

/// Requests of the DDS services awaiting the core's answer, by the core's call ids.
#[derive(Default)]
struct Calls {
    pending: Vec<(u64, RmwRequestId)>,
    next: u64,
}

impl Calls {
    fn add(&mut self, id: RmwRequestId) -> u64 {
        self.next += 1;
        self.pending.push((self.next, id));
        self.next
    }

    fn take(&mut self, call_id: u64) -> Option<RmwRequestId> {
        let k = self.pending.iter().position(|(c, _)| *c == call_id)?;
        Some(self.pending.swap_remove(k).1)
    }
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
        action: rt.action_server::<NavigateToPose>("/navigate_to_pose")?,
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
    let mut calls = Calls::default();
    let mut poll = tokio::time::interval(ACTION_POLL);
    poll.set_missed_tick_behavior(tokio::time::MissedTickBehavior::Delay);
    let mut queued = VecDeque::new();

    loop {
        let input = if let Some(i) = queued.pop_front() {
            i
        } else {
            tokio::select! {
            _ = stop.wait() => break,
            _ = poll.tick() => {
                poll_action(&outputs, &mut calls, &mut queued);
                continue;
            }
            req = replan.next_request() => match req {
                Ok((id, request)) => I::Replan { call_id: calls.add(id), request },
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
            }
        };
        for out in log.handle(&mut core, &clock, input) {
            match out {
                PlannerOutput::ReplanResponse { call_id, response } => {
                    let Some(id) = calls.take(call_id) else {
                        continue;
                    };
                    if let Err(e) = replan.respond(id, response).await {
                        warn_throttled!(
                            outputs.throttle,
                            "/replan",
                            "/replan: response not sent: {e}"
                        );
                    }
                }
                PlannerOutput::NavigateGoalResponse { call_id, response } => {
                    if let Some(id) = calls.take(call_id) {
                        let r = outputs
                            .action
                            .respond_goal(id, response.accepted, response.stamp);
                        warn_failed(&outputs, r);
                    }
                }
                PlannerOutput::NavigateCancelResponse { call_id, response } => {
                    if let Some(id) = calls.take(call_id) {
                        warn_failed(&outputs, outputs.action.respond_cancel(id, &response));
                    }
                }
                PlannerOutput::NavigateResultResponse { call_id, response } => {
                    if let Some(id) = calls.take(call_id) {
                        let r =
                            outputs
                                .action
                                .respond_result(id, response.status, &response.result);
                        warn_failed(&outputs, r);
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

/// Queues the action's waiting requests (goals first, then cancels, then result requests)
/// as core inputs.
fn poll_action(o: &Outputs, calls: &mut Calls, queued: &mut VecDeque<PlannerInput>) {
    use PlannerInput as I;
    loop {
        match o.action.try_goal() {
            Ok(Some((id, goal_id, goal))) => queued.push_back(I::NavigateGoal {
                call_id: calls.add(id),
                request: NavigateToPoseSendGoalRequest { goal_id, goal },
            }),
            Ok(None) => break,
            Err(e) => {
                warn_throttled!(o.throttle, "send_goal", "navigate_to_pose send_goal: {e}");
                break;
            }
        }
    }
    loop {
        match o.action.try_cancel() {
            Ok(Some((id, request))) => queued.push_back(I::NavigateCancel {
                call_id: calls.add(id),
                request,
            }),
            Ok(None) => break,
            Err(e) => {
                warn_throttled!(
                    o.throttle,
                    "cancel_goal",
                    "navigate_to_pose cancel_goal: {e}"
                );
                break;
            }
        }
    }
    loop {
        match o.action.try_result_request() {
            Ok(Some((id, goal_id))) => queued.push_back(I::NavigateResult {
                call_id: calls.add(id),
                request: NavigateToPoseGetResultRequest { goal_id },
            }),
            Ok(None) => break,
            Err(e) => {
                warn_throttled!(o.throttle, "get_result", "navigate_to_pose get_result: {e}");
                break;
            }
        }
    }
}

fn warn_failed(o: &Outputs, r: Result<(), folla_ros::RosError>) {
    if let Err(e) = r {
        warn_throttled!(o.throttle, "navigate_to_pose", "navigate_to_pose: {e}");
    }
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
        PlannerOutput::NavigateFeedback(m) => o
            .action
            .feedback(m.goal_id, m.feedback)
            .map_err(|e| format!("navigate_to_pose feedback: {e}")),
        PlannerOutput::NavigateStatus(m) => o
            .action
            .status(&m)
            .map_err(|e| format!("navigate_to_pose status: {e}")),
        PlannerOutput::ReplanResponse { .. }
        | PlannerOutput::NavigateGoalResponse { .. }
        | PlannerOutput::NavigateCancelResponse { .. }
        | PlannerOutput::NavigateResultResponse { .. } => Ok(()),
    };
    if let Err(e) = result {
        warn_throttled!(o.throttle, "publish", "{e}");
    }
}
