//! `folla_controller` (node `/mpc_controller`): the MPC controller of folla on ROS 2.
//!
//! ```text
//! folla_controller [--ros-args [--params-file FILE]... [-p name:=value]... [-r from:=to]...]
//! ```
//! One [`Controller::step`] every τ on the node's clock (with `use_sim_time`, steps follow
//! `/clock`). Inputs: the pose of `base_link` in `global_frame` from tf (latest), twist and
//! stamp from `/odom`, `/obstacles`, `/plan` (a new plan replaces the trajectory; a refused
//! one keeps the old), `/map` (wall constraints). Outputs: `/cmd_vel` (Twist, or TwistStamped
//! with `stamped_cmd_vel`), `~/diagnostics` (DiagnosticStatus "mpc"), `~/markers`.
//!
//! A replan request from the step calls `/replan` without blocking the loop (one call at a
//! time; a call unanswered after `replan_timeout` counts as failed and the last trajectory
//! is kept). Bad input is dropped with a throttled warning; without odometry, pose or
//! trajectory the command brakes (with stale or missing state, from the last command, so it
//! reaches zero within v / a_max); on shutdown a zero command is published.

use folla_controller::ros_convert::{self, NodeFigures};
use folla_controller::{Controller, ControllerParams, StepOutput};
use folla_msgs::diagnostic_msgs::{DiagnosticArray, DiagnosticStatus, KeyValue};
use folla_msgs::folla_msgs::{ObstacleArray, Replan, ReplanRequest, ReplanResponse};
use folla_msgs::geometry_msgs::{Twist, TwistStamped};
use folla_msgs::nav_msgs::{OccupancyGrid, Odometry, Path};
use folla_msgs::std_msgs::Header;
use folla_msgs::visualization_msgs::MarkerArray;
use folla_msgs::Time;
use folla_ros::ros2_client::Publisher;
use folla_ros::{qos, run_node, warn_throttled, LookupTime, NodeRuntime, RosError, Throttle};
use folla_types::{Obstacle, Twist2};
use futures::stream::{self, StreamExt};
use std::future::Future;
use std::pin::Pin;
use std::process::ExitCode;
use std::time::{Duration, Instant};

const NODE: &str = "mpc_controller";
/// How often the loop looks at the node clock for a due step (wall time).
const POLL: Duration = Duration::from_millis(5);

fn main() -> ExitCode {
    run_node::<ControllerParams, _, _, anyhow::Error>(NODE, run)
}

/// One received input.
enum Input {
    Odom(Box<Odometry>),
    Obstacles(ObstacleArray),
    Plan(Path),
    Map(OccupancyGrid),
    Error(&'static str, String),
}

/// `/cmd_vel` in the type the parameters ask for.
enum CmdPublisher {
    Plain(Publisher<Twist>),
    Stamped(Publisher<TwistStamped>),
}

impl CmdPublisher {
    fn publish(&self, stamp: Time, cmd: &Twist2) -> Result<(), String> {
        match self {
            CmdPublisher::Plain(p) => p
                .publish(ros_convert::twist(cmd))
                .map_err(|e| format!("{e:?}")),
            CmdPublisher::Stamped(p) => p
                .publish(ros_convert::twist_stamped(stamp, cmd))
                .map_err(|e| format!("{e:?}")),
        }
    }
}

/// What the step loop counts for the shutdown summary.
#[derive(Default)]
struct Summary {
    step_ms: Vec<f64>,
    replans: u64,
    braking: u64,
}

impl Summary {
    fn log(&mut self) {
        self.step_ms.sort_by(f64::total_cmp);
        let q = |p: f64| -> f64 {
            if self.step_ms.is_empty() {
                return 0.0;
            }
            let i = ((self.step_ms.len() - 1) as f64 * p).round() as usize;
            self.step_ms[i.min(self.step_ms.len() - 1)]
        };
        tracing::info!(
            steps = self.step_ms.len(),
            p50_ms = format!("{:.3}", q(0.5)),
            p99_ms = format!("{:.3}", q(0.99)),
            max_ms = format!("{:.3}", q(1.0)),
            replans = self.replans,
            braking_steps = self.braking,
            "controller stopped"
        );
    }
}

type ReplanCall<'a> = Pin<Box<dyn Future<Output = Result<ReplanResponse, String>> + 'a>>;

async fn run(mut rt: NodeRuntime<ControllerParams>) -> anyhow::Result<()> {
    let params = rt.params().clone();
    let mut controller = Controller::new(params.clone()).map_err(|e| anyhow::anyhow!("{e}"))?;
    let frame = params.global_frame.clone();
    let clock = rt.clock();

    // QoS as CONTRACT.md "Topics" says (reasons in folla_ros::qos):
    // publishers reliable, keep last 1: only the newest command / state counts.
    let cmd_pub = if params.stamped_cmd_vel {
        CmdPublisher::Stamped(rt.publisher::<TwistStamped>("/cmd_vel", qos::command())?)
    } else {
        CmdPublisher::Plain(rt.publisher::<Twist>("/cmd_vel", qos::command())?)
    };
    let diag_pub = rt.publisher::<DiagnosticArray>("~/diagnostics", qos::command())?;
    let markers_pub = rt.publisher::<MarkerArray>("~/markers", qos::command())?;
    // /odom: best effort reader, so it matches any odometry publisher (sensor data).
    let odom_sub = rt.subscription::<Odometry>("/odom", qos::sensor_subscriber())?;
    // /obstacles: reliable keep last 1, like its publisher; only the newest matters.
    let obstacles_sub =
        rt.subscription::<ObstacleArray>("/obstacles", qos::command_subscriber())?;
    // /plan, /map: reliable transient local, so a late start still gets the latest.
    let plan_sub = rt.subscription::<Path>("/plan", qos::latched())?;
    let map_sub = rt.subscription::<OccupancyGrid>("/map", qos::latched())?;
    let tf = rt.tf_listener()?;
    let replan_client = rt.service_client::<Replan>("/replan")?;
    let stop = rt.shutdown();
    let throttle = Throttle::new(Duration::from_secs(5));

    let inputs = vec![
        odom_sub
            .async_stream()
            .map(|m| match m {
                Ok((msg, _)) => Input::Odom(Box::new(msg)),
                Err(e) => Input::Error("/odom", e.to_string()),
            })
            .boxed_local(),
        obstacles_sub
            .async_stream()
            .map(|m| match m {
                Ok((msg, _)) => Input::Obstacles(msg),
                Err(e) => Input::Error("/obstacles", e.to_string()),
            })
            .boxed_local(),
        plan_sub
            .async_stream()
            .map(|m| match m {
                Ok((msg, _)) => Input::Plan(msg),
                Err(e) => Input::Error("/plan", e.to_string()),
            })
            .boxed_local(),
        map_sub
            .async_stream()
            .map(|m| match m {
                Ok((msg, _)) => Input::Map(msg),
                Err(e) => Input::Error("/map", e.to_string()),
            })
            .boxed_local(),
    ];
    let mut inputs = stream::select_all(inputs);
    let mut poll = tokio::time::interval(POLL);
    poll.set_missed_tick_behavior(tokio::time::MissedTickBehavior::Skip);
    tracing::info!(
        frame = %frame,
        tau = params.tau,
        use_sim_time = clock.use_sim_time(),
        stamped = params.stamped_cmd_vel,
        "mpc_controller started"
    );

    let mut odom: Option<(Twist2, f64)> = None;
    // The latest /obstacles and their header stamp (s, node clock).
    let mut obstacles: (Vec<Obstacle>, f64) = (Vec::new(), f64::NAN);
    let mut next_step: Option<f64> = None;
    let mut last_t = f64::NEG_INFINITY;
    let mut goal_logged = false;
    let mut summary = Summary::default();
    let mut replan: Option<ReplanCall<'_>> = None;
    let replan_timeout = Duration::from_secs_f64(params.replan_timeout);

    loop {
        tokio::select! {
            _ = stop.wait() => break,
            input = inputs.next() => {
                let Some(input) = input else { break };
                handle_input(input, &mut controller, &mut odom, &mut obstacles, &frame, &throttle);
            }
            result = async {
                match replan.as_mut() {
                    Some(call) => call.await,
                    None => std::future::pending().await,
                }
            } => {
                replan = None;
                finish_replan(&mut controller, result, &frame);
            }
            _ = poll.tick() => {
                if !clock.has_time() {
                    continue;
                }
                let t = clock.now_secs();
                if t < last_t {
                    tracing::warn!(t, last_t, "clock went backwards: step timing reset");
                    next_step = None;
                }
                last_t = t;
                let due = next_step.is_none_or(|n| t >= n);
                if !due {
                    continue;
                }
                let mut n = next_step.unwrap_or(t) + params.tau;
                if n <= t {
                    n = t + params.tau; // fell behind: keep the cadence from now
                }
                next_step = Some(n);

                let stamp = clock.now();
                let pose = match tf.lock() {
                    Ok(buf) => buf
                        .lookup_pose2(&frame, "base_link", LookupTime::Latest)
                        .map_err(|e| e.to_string()),
                    Err(_) => Err("tf buffer poisoned".to_string()),
                };
                let out = match (pose, odom) {
                    (Ok(pose), Some((twist, odom_stamp))) => {
                        let started = Instant::now();
                        // The pedestrians at the step time: /obstacles come at the perception
                        // rate and a little late, so each is moved on at its velocity (the
                        // constant-velocity model of eq. 4.15) from its message's stamp, by at
                        // most odom_timeout (an unstamped or stale message is not projected).
                        let age = t - obstacles.1;
                        let dt = if age.is_finite() {
                            age.clamp(0.0, params.odom_timeout)
                        } else {
                            0.0
                        };
                        let now: Vec<Obstacle> = obstacles
                            .0
                            .iter()
                            .map(|o| Obstacle {
                                position: o.predict(dt),
                                ..*o
                            })
                            .collect();
                        let out = controller.step(t, pose, twist, odom_stamp, &now);
                        summary.step_ms.push(started.elapsed().as_secs_f64() * 1e3);
                        Some(out)
                    }
                    (pose, odom) => {
                        // No pose or no odometry yet: brake.
                        let why = match (&pose, &odom) {
                            (Err(e), _) => format!("no pose of base_link in {frame}: {e}"),
                            _ => "no odometry yet".to_string(),
                        };
                        warn_throttled!(throttle, "no-state", "{why}: braking");
                        // Without a state, brake from the last command (the library keeps it).
                        let cmd = controller.brake_without_state();
                        summary.braking += 1;
                        if let Err(e) = cmd_pub.publish(stamp, &cmd) {
                            warn_throttled!(throttle, "/cmd_vel", "/cmd_vel: {e}");
                        }
                        publish_stale(&diag_pub, stamp, &why, &throttle);
                        None
                    }
                };
                let Some(out) = out else { continue };
                let solve_time_ms = summary.step_ms.last().copied().unwrap_or(0.0);
                if out.status.is_braking() {
                    summary.braking += 1;
                }
                if let Err(e) = cmd_pub.publish(stamp, &out.cmd) {
                    warn_throttled!(throttle, "/cmd_vel", "/cmd_vel: {e}");
                }
                if out.goal_reached && !goal_logged {
                    tracing::info!(t, "goal reached: stopping");
                }
                goal_logged = out.goal_reached;
                if let Some(req) = &out.replan_request {
                    if replan.is_none() {
                        summary.replans += 1;
                        tracing::info!(
                            tracking_error = req.tracking_error,
                            reason = req.reason.as_str(),
                            "calling /replan"
                        );
                        let request = ReplanRequest {
                            reason: req.reason.as_str().to_string(),
                            tracking_error: req.tracking_error,
                        };
                        let client = &replan_client;
                        replan = Some(Box::pin(async move {
                            match tokio::time::timeout(replan_timeout, client.call(request)).await {
                                Ok(r) => r.map_err(|e: RosError| e.to_string()),
                                Err(_) => Err(format!(
                                    "no answer within {} s",
                                    replan_timeout.as_secs_f64()
                                )),
                            }
                        }));
                    } else {
                        // The library never asks while one is pending; be safe anyway.
                        controller.replan_finished(Err("a /replan call is in flight".into()));
                    }
                }
                publish_step(
                    &diag_pub,
                    &markers_pub,
                    stamp,
                    &frame,
                    &out,
                    &NodeFigures {
                        solve_time_ms,
                        replans: summary.replans,
                        replan_pending: replan.is_some(),
                    },
                    &throttle,
                );
            }
        }
    }

    // Leave the wheelchair at rest: a zero command before going.
    if let Err(e) = cmd_pub.publish(clock.now(), &Twist2::new(0.0, 0.0)) {
        tracing::warn!("/cmd_vel (final zero): {e}");
    }
    summary.log();
    // Give the reliable writer a moment to deliver the final zero.
    tokio::time::sleep(Duration::from_millis(100)).await;
    Ok(())
}

fn handle_input(
    input: Input,
    controller: &mut Controller,
    odom: &mut Option<(Twist2, f64)>,
    obstacles: &mut (Vec<Obstacle>, f64),
    frame: &str,
    throttle: &Throttle,
) {
    match input {
        Input::Odom(msg) => match ros_convert::odometry(&msg) {
            Ok(o) => *odom = Some(o),
            Err(e) => warn_throttled!(throttle, "/odom", "/odom dropped: {e}"),
        },
        Input::Obstacles(msg) => match ros_convert::obstacles(&msg, frame) {
            Ok(o) => {
                let bad = o.iter().filter(|o| o.validate().is_err()).count();
                if bad > 0 {
                    warn_throttled!(
                        throttle,
                        "/obstacles-invalid",
                        "/obstacles: {bad} invalid obstacle(s) skipped"
                    );
                }
                *obstacles = (o, msg.header.stamp.as_seconds());
            }
            Err(e) => warn_throttled!(throttle, "/obstacles", "/obstacles dropped: {e}"),
        },
        Input::Plan(msg) => match ros_convert::trajectory_from_path(&msg, frame) {
            Ok(t) => {
                tracing::info!(
                    points = t.points().len(),
                    start = t.start_time(),
                    end = t.end_time(),
                    "new plan adopted"
                );
                controller.set_trajectory(t);
            }
            Err(e) => tracing::warn!("/plan refused, keeping the current trajectory: {e}"),
        },
        Input::Map(msg) => match ros_convert::grid_map(&msg, frame) {
            Ok(map) => controller.set_map(&map),
            Err(e) => warn_throttled!(throttle, "/map", "/map dropped: {e}"),
        },
        Input::Error(topic, e) => warn_throttled!(throttle, topic, "{topic}: {e}"),
    }
}

fn finish_replan(controller: &mut Controller, result: Result<ReplanResponse, String>, frame: &str) {
    let outcome = match result {
        Ok(resp) if resp.success => ros_convert::trajectory_from_path(&resp.trajectory, frame)
            .map_err(|e| format!("returned trajectory refused: {e}")),
        Ok(resp) => Err(format!("planner: {}", resp.message)),
        Err(e) => Err(format!("/replan: {e}")),
    };
    // Failure: the library logs it and keeps the last trajectory.
    controller.replan_finished(outcome);
}

#[allow(clippy::too_many_arguments)]
fn publish_step(
    diag_pub: &Publisher<DiagnosticArray>,
    markers_pub: &Publisher<MarkerArray>,
    stamp: Time,
    frame: &str,
    out: &StepOutput,
    figures: &NodeFigures,
    throttle: &Throttle,
) {
    if let Err(e) = diag_pub.publish(ros_convert::diagnostics(stamp, out, figures)) {
        warn_throttled!(throttle, "~/diagnostics", "~/diagnostics: {e:?}");
    }
    if let Err(e) = markers_pub.publish(ros_convert::markers(stamp, frame, &out.diagnostics)) {
        warn_throttled!(throttle, "~/markers", "~/markers: {e:?}");
    }
}

fn publish_stale(
    diag_pub: &Publisher<DiagnosticArray>,
    stamp: Time,
    why: &str,
    throttle: &Throttle,
) {
    let msg = DiagnosticArray {
        header: Header::new(stamp, ""),
        status: vec![DiagnosticStatus {
            level: DiagnosticStatus::STALE,
            name: "mpc".into(),
            message: why.to_string(),
            hardware_id: "mpc_controller".into(),
            values: vec![KeyValue::new(ros_convert::diag_keys::STATUS, "NoState")],
        }],
    };
    if let Err(e) = diag_pub.publish(msg) {
        warn_throttled!(throttle, "~/diagnostics", "~/diagnostics: {e:?}");
    }
}
