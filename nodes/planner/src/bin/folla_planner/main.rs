//! `folla_planner` (node `/global_planner`): the RRTx global planner on ROS 2.
//!
//! ```text
//! folla_planner [--ros-args [--params-file FILE]... [-p name:=value]... [-r from:=to]...]
//! ```
//! Subscribes `/map` (nav_msgs/OccupancyGrid, transient local), `/obstacles`
//! (folla_msgs/ObstacleArray), `/goal_pose` (geometry_msgs/PoseStamped, best effort), `/odom`
//! (the wheelchair's speed), `/tf` + `/tf_static` (`map → base_link`, latest). Publishes
//! `/plan` (nav_msgs/Path, transient local, each pose stamped with the time law) and
//! `~/markers`; serves `/replan` (folla_msgs/srv/Replan).
//!
//! - A map refused (wrong frame, rotated origin, zero resolution, data size ≠ width × height)
//!   keeps the previous one; a new map rebuilds the planner and re-applies goal and
//!   pedestrians.
//! - A new goal re-roots the tree, grows `initial_iterations` (capped at `max_nodes`), and
//!   publishes `/plan` from point P = C + ε (cos θ, sin θ) (the point the controller tracks)
//!   at the speed `/odom` reports. A goal that arrives before the map waits for it.
//! - Every `cycle_period` the graph grows by `iterations_per_cycle` in chunks, stopping at
//!   `cycle_time_cap` of wall time or at `max_nodes` nodes.
//! - `/replan` answers the current best path from P with a time law from the current speed
//!   (`success: false` + the reason otherwise) and republishes it on `/plan`. Each replan's
//!   latency is logged; p50/p99/max at shutdown.

mod convert;

use folla_msgs::folla_msgs::{ObstacleArray, Replan, ReplanResponse};
use folla_msgs::geometry_msgs::PoseStamped;
use folla_msgs::nav_msgs::{OccupancyGrid, Odometry, Path};
use folla_msgs::visualization_msgs::MarkerArray;
use folla_planner::{PlanOutcome, Planner, PlannerParams};
use folla_ros::{
    qos, run_node, warn_throttled, Clock, LookupTime, NodeRuntime, TfBuffer, Throttle,
};
use folla_types::{GridMap, Obstacle, Vec2};
use futures::stream::{self, StreamExt};
use std::process::ExitCode;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

const NODE: &str = "global_planner";
/// Iterations per growth chunk: the wall-clock cap is checked between chunks (≈ 1 ms each at
/// a few thousand nodes).
const GROW_CHUNK: u32 = 25;
/// `~/markers` is refreshed every this many cycles (and after each plan).
const MARKER_EVERY: u32 = 10;

fn main() -> ExitCode {
    run_node::<PlannerParams, _, _, anyhow::Error>(NODE, run)
}

/// One received message, tagged with its source.
enum Input {
    Map(OccupancyGrid),
    Obstacles(ObstacleArray),
    Goal(PoseStamped),
    Odom(Box<Odometry>),
    Error(&'static str, String),
}

/// The node's state besides the library's planner.
struct State {
    params: PlannerParams,
    planner: Option<Planner>,
    /// The last accepted pedestrians (re-applied when a new map rebuilds the planner).
    obstacles: Vec<Obstacle>,
    /// A goal received before any map, applied when the map arrives.
    pending_goal: Option<(String, Vec2)>,
    /// A new goal whose first plan could not be made yet (no pose / clock): retried each cycle.
    plan_pending: bool,
    /// Last forward speed from `/odom`, m/s.
    speed: f64,
    replan_ms: Vec<f64>,
    said_no_map: bool,
}

/// Why no plan could be made (the `/replan` message).
enum NoPlan {
    NoMap,
    NoPose(String),
    NoClock,
    Outcome(String),
}

impl NoPlan {
    fn message(&self) -> String {
        match self {
            NoPlan::NoMap => "no map received yet".into(),
            NoPlan::NoPose(e) => format!("no wheelchair pose (tf map → base_link): {e}"),
            NoPlan::NoClock => "no /clock received yet (use_sim_time)".into(),
            NoPlan::Outcome(m) => m.clone(),
        }
    }
}

async fn run(mut rt: NodeRuntime<PlannerParams>) -> anyhow::Result<()> {
    let params = rt.params().clone();
    let frame = params.global_frame.clone();

    // QoS as CONTRACT.md "Topics" says (the reasons are in folla_ros::qos):
    // /plan: reliable, transient local, keep last 1 — a controller started later gets it.
    let plan_pub = rt.publisher::<Path>("/plan", qos::latched())?;
    // ~/markers: reliable, volatile, keep last 1 — only the newest drawing counts.
    let markers_pub = rt.publisher::<MarkerArray>("~/markers", qos::command())?;
    // /map: reliable transient local reader, so a map published before we started arrives.
    let map_sub = rt.subscription::<OccupancyGrid>("/map", qos::latched())?;
    // /obstacles: reliable keep last 1 (perception publishes reliable; only the newest counts).
    let obstacles_sub =
        rt.subscription::<ObstacleArray>("/obstacles", qos::command_subscriber())?;
    // /goal_pose: best effort keep last 1, matching RViz, `ros2 topic pub` and our CLI.
    let goal_sub = rt.subscription::<PoseStamped>("/goal_pose", qos::goal_subscriber())?;
    // /odom: reliable keep last 10 as the driver publishes it.
    let odom_sub = rt.subscription::<Odometry>("/odom", qos::odom())?;
    let tf = rt.tf_listener()?;
    let replan_srv = rt.service_server::<Replan>("/replan")?;
    let clock = rt.clock();
    let stop = rt.shutdown();
    let throttle = Throttle::new(Duration::from_secs(5));

    let inputs = vec![
        map_sub
            .async_stream()
            .map(|m| match m {
                Ok((msg, _)) => Input::Map(msg),
                Err(e) => Input::Error("/map", e.to_string()),
            })
            .boxed(),
        obstacles_sub
            .async_stream()
            .map(|m| match m {
                Ok((msg, _)) => Input::Obstacles(msg),
                Err(e) => Input::Error("/obstacles", e.to_string()),
            })
            .boxed(),
        goal_sub
            .async_stream()
            .map(|m| match m {
                Ok((msg, _)) => Input::Goal(msg),
                Err(e) => Input::Error("/goal_pose", e.to_string()),
            })
            .boxed(),
        odom_sub
            .async_stream()
            .map(|m| match m {
                Ok((msg, _)) => Input::Odom(Box::new(msg)),
                Err(e) => Input::Error("/odom", e.to_string()),
            })
            .boxed(),
    ];
    let mut inputs = stream::select_all(inputs);
    let mut tick = tokio::time::interval(Duration::from_secs_f64(params.cycle_period));
    tick.set_missed_tick_behavior(tokio::time::MissedTickBehavior::Delay);

    let mut st = State {
        params: params.clone(),
        planner: None,
        obstacles: Vec::new(),
        pending_goal: None,
        plan_pending: false,
        speed: 0.0,
        replan_ms: Vec::new(),
        said_no_map: false,
    };
    tracing::info!(
        frame = %frame,
        max_nodes = params.max_nodes,
        epsilon = params.epsilon,
        "global planner started; waiting for /map"
    );

    let mut cycles: u32 = 0;
    loop {
        tokio::select! {
            _ = stop.wait() => break,
            req = replan_srv.next_request() => {
                let (id, req) = match req {
                    Ok(r) => r,
                    Err(e) => {
                        warn_throttled!(throttle, "/replan", "/replan: {e}");
                        continue;
                    }
                };
                let started = Instant::now();
                let result = st.plan_now(&tf, &clock);
                let ms = started.elapsed().as_secs_f64() * 1e3;
                st.replan_ms.push(ms);
                let response = match result {
                    Ok((path, msg)) => {
                        tracing::info!(reason = %req.reason, tracking_error = req.tracking_error,
                            latency_ms = ms, "replan: {msg}");
                        publish_plan(&plan_pub, &path, &throttle);
                        publish_markers(&markers_pub, &st, &clock, &frame, &throttle);
                        ReplanResponse { success: true, message: msg, trajectory: path }
                    }
                    Err(e) => {
                        let msg = e.message();
                        tracing::warn!(reason = %req.reason, latency_ms = ms, "replan failed: {msg}");
                        ReplanResponse { success: false, message: msg, trajectory: Path::default() }
                    }
                };
                if let Err(e) = replan_srv.respond(id, response).await {
                    warn_throttled!(throttle, "/replan", "/replan: response not sent: {e}");
                }
            }
            i = inputs.next() => {
                let Some(input) = i else { break };
                let published = st.handle(input, &throttle);
                if published {
                    // A new goal: plan at once from the wheelchair's actual state.
                    st.first_plan(&tf, &clock, &plan_pub, &throttle);
                    publish_markers(&markers_pub, &st, &clock, &frame, &throttle);
                }
            }
            _ = tick.tick() => {
                cycles = cycles.wrapping_add(1);
                st.grow_cycle();
                if st.plan_pending {
                    st.first_plan(&tf, &clock, &plan_pub, &throttle);
                }
                if cycles.is_multiple_of(MARKER_EVERY) {
                    publish_markers(&markers_pub, &st, &clock, &frame, &throttle);
                }
            }
        }
    }
    log_latencies(&st.replan_ms);
    tracing::info!("global planner stopped");
    Ok(())
}

impl State {
    /// Applies one message; true when a new goal was accepted (so a plan is due).
    fn handle(&mut self, input: Input, throttle: &Throttle) -> bool {
        let frame = self.params.global_frame.clone();
        match input {
            Input::Error(topic, e) => {
                warn_throttled!(throttle, topic, "{topic}: {e}");
                false
            }
            Input::Odom(msg) => {
                match convert::odom_speed(&msg) {
                    Ok(v) => self.speed = v,
                    Err(e) => warn_throttled!(throttle, "/odom", "/odom dropped: {e}"),
                }
                false
            }
            Input::Map(msg) => match convert::grid_map(&msg, &frame) {
                Ok(map) => self.set_map(&map),
                Err(e) => {
                    warn_throttled!(throttle, "/map", "/map refused (previous map kept): {e}");
                    false
                }
            },
            Input::Obstacles(msg) => {
                match convert::obstacles(&msg, &frame) {
                    Ok(obs) => match self.planner.as_mut().map(|p| p.update_obstacles(&obs)) {
                        Some(Err(e)) => {
                            warn_throttled!(throttle, "/obstacles", "/obstacles dropped: {e}");
                        }
                        Some(Ok(rep)) => {
                            tracing::trace!(?rep, "obstacle update");
                            self.obstacles = obs;
                        }
                        None => self.obstacles = obs,
                    },
                    Err(e) => warn_throttled!(throttle, "/obstacles", "/obstacles dropped: {e}"),
                }
                false
            }
            Input::Goal(msg) => {
                let (gframe, g) = match convert::goal(&msg) {
                    Ok(g) => g,
                    Err(e) => {
                        tracing::warn!("/goal_pose refused: {e}");
                        return false;
                    }
                };
                match self.planner.as_ref() {
                    None => {
                        tracing::warn!(
                            x = g.x,
                            y = g.y,
                            "/goal_pose received before /map: it is kept and applied when the map arrives"
                        );
                        self.pending_goal = Some((gframe, g));
                        false
                    }
                    Some(_) => self.accept_goal(&gframe, g),
                }
            }
        }
    }

    /// Sets a goal on the planner (re-root + initial budget); true when accepted.
    fn accept_goal(&mut self, gframe: &str, g: Vec2) -> bool {
        let Some(p) = self.planner.as_mut() else {
            return false;
        };
        match p.set_goal_in_frame(gframe, g) {
            Ok(()) => {
                let started = Instant::now();
                let rep = p.grow_initial();
                tracing::info!(
                    x = g.x,
                    y = g.y,
                    nodes = p.stats().map_or(0, |s| s.nodes),
                    added = rep.added,
                    ms = started.elapsed().as_secs_f64() * 1e3,
                    "new goal: tree re-rooted"
                );
                true
            }
            Err(e) => {
                tracing::warn!("/goal_pose refused (previous goal kept): {e}");
                false
            }
        }
    }

    /// A new map: rebuild the planner, re-apply pedestrians and the goal (pending or current).
    fn set_map(&mut self, map: &GridMap) -> bool {
        let goal = self
            .planner
            .as_ref()
            .and_then(|p| p.goal())
            .map(|g| (self.params.global_frame.clone(), g))
            .or_else(|| self.pending_goal.take());
        let mut planner = match Planner::from_grid(self.params.clone(), map) {
            Ok(p) => p,
            Err(e) => {
                tracing::warn!("/map refused (previous map kept): {e}");
                return false;
            }
        };
        if let Err(e) = planner.update_obstacles(&self.obstacles) {
            tracing::warn!("pedestrians not re-applied to the new map: {e}");
        }
        tracing::info!(
            width = map.width(),
            height = map.height(),
            resolution = map.resolution(),
            "map received"
        );
        self.planner = Some(planner);
        self.said_no_map = false;
        match goal {
            Some((f, g)) => self.accept_goal(&f, g),
            None => false,
        }
    }

    /// One background cycle: grow in chunks until the budget, the wall cap or `max_nodes`.
    fn grow_cycle(&mut self) {
        let Some(p) = self.planner.as_mut() else {
            if !self.said_no_map {
                tracing::info!("no /map yet: cannot plan");
                self.said_no_map = true;
            }
            return;
        };
        if p.goal().is_none() || p.is_full() {
            return;
        }
        let deadline = Instant::now() + Duration::from_secs_f64(self.params.cycle_time_cap);
        let mut left = self.params.iterations_per_cycle;
        while left > 0 && Instant::now() < deadline && !p.is_full() {
            let n = left.min(GROW_CHUNK);
            p.grow_capped(n);
            left -= n;
        }
    }

    /// The path from point P at the current speed, as a `/plan` message.
    fn plan_now(
        &mut self,
        tf: &Arc<Mutex<TfBuffer>>,
        clock: &Clock,
    ) -> Result<(Path, String), NoPlan> {
        let frame = self.params.global_frame.clone();
        let eps = self.params.epsilon;
        let speed = self.speed;
        let Some(p) = self.planner.as_mut() else {
            return Err(NoPlan::NoMap);
        };
        if !clock.has_time() {
            return Err(NoPlan::NoClock);
        }
        let pose = match tf.lock() {
            Ok(b) => b
                .lookup_pose2(&frame, "base_link", LookupTime::Latest)
                .map_err(|e| NoPlan::NoPose(e.to_string()))?,
            Err(_) => return Err(NoPlan::NoPose("tf buffer poisoned".into())),
        };
        // The controller tracks P, ε ahead of the axle (section 4.1).
        let point_p = pose.position() + pose.heading() * eps;
        let now = clock.now_secs();
        match p.plan(now, point_p, speed) {
            Ok(PlanOutcome::Found(path)) => {
                let msg = PlanOutcome::Found(path.clone()).message();
                Ok((convert::path(clock.now(), &frame, &path.trajectory), msg))
            }
            Ok(other) => Err(NoPlan::Outcome(other.message())),
            Err(e) => Err(NoPlan::Outcome(e.to_string())),
        }
    }

    /// The first plan after a new goal; retried each cycle until a pose and clock exist.
    fn first_plan(
        &mut self,
        tf: &Arc<Mutex<TfBuffer>>,
        clock: &Clock,
        plan_pub: &ros2_client::Publisher<Path>,
        throttle: &Throttle,
    ) {
        match self.plan_now(tf, clock) {
            Ok((path, msg)) => {
                tracing::info!("plan published: {msg}");
                publish_plan(plan_pub, &path, throttle);
                self.plan_pending = false;
            }
            Err(e @ (NoPlan::NoPose(_) | NoPlan::NoClock)) => {
                warn_throttled!(throttle, "first_plan", "plan waits: {}", e.message());
                self.plan_pending = true;
            }
            Err(e) => {
                // No path now (e.g. still growing): keep trying each cycle.
                warn_throttled!(throttle, "first_plan", "no plan yet: {}", e.message());
                self.plan_pending = true;
            }
        }
    }
}

fn publish_plan(plan_pub: &ros2_client::Publisher<Path>, path: &Path, throttle: &Throttle) {
    if let Err(e) = plan_pub.publish(path.clone()) {
        warn_throttled!(throttle, "/plan", "/plan: {e:?}");
    }
}

fn publish_markers(
    markers_pub: &ros2_client::Publisher<MarkerArray>,
    st: &State,
    clock: &Clock,
    frame: &str,
    throttle: &Throttle,
) {
    let Some(p) = st.planner.as_ref() else {
        return;
    };
    if let Err(e) = markers_pub.publish(convert::markers(clock.now(), frame, &p.markers())) {
        warn_throttled!(throttle, "~/markers", "~/markers: {e:?}");
    }
}

/// Logs p50 / p99 / max of the replan latencies.
fn log_latencies(ms: &[f64]) {
    if ms.is_empty() {
        tracing::info!("no replans served");
        return;
    }
    let mut v = ms.to_vec();
    v.sort_by(f64::total_cmp);
    let q = |f: f64| v[((v.len() - 1) as f64 * f).round() as usize];
    tracing::info!(
        replans = v.len(),
        p50_ms = q(0.5),
        p99_ms = q(0.99),
        max_ms = v[v.len() - 1],
        "replan latency"
    );
}
