//! The DDS peer of the latency bench (`benches/dds_latency.rs`): the world of one node, fed
//! over DDS, and the wall-clock latencies it sees, one `SAMPLE <ms>` line each on stdout.
//! Runs only inside `launch_scripts/netns`, next to the node (the bench starts both).
//!
//! ```text
//! dds_latency_peer perception|controller|planner SAMPLES
//! ```
//!
//! - `perception`: `/tf_static`, `/tf`, `/map` (a 10 × 10 m room) and two TiM561 scans of 20
//!   walking people at 15 Hz, each stamped with the wall time at its publication. A sample:
//!   from just before `/scan_front` (the scan that runs a cycle) is published to the
//!   `/obstacles` of that cycle (matched by stamp) being received, on this process's
//!   monotonic clock.
//! - `controller` (started with `stamped_cmd_vel:=true`): `/tf_static`, `/tf` and `/odom` at
//!   50 Hz from a unicycle driven by the commands, a straight `/plan` at 0.3 m/s and four
//!   people on `/obstacles` at 15 Hz. A sample: the received `/cmd_vel_nav`'s stamp (the node
//!   clock, the wall clock, when its tick ran) to its reception (the same wall clock).
//! - `planner`: `/map`, `/tf_static`, `/tf`, `/odom`, a `/goal_pose` across the room, then
//!   `/replan` calls one at a time, 0.2 s apart. A sample: call to reply, monotonic clock.
//!
//! The first samples (discovery, tracks being born) are left out; `DONE` ends the output.
//! `FIRST <ms>` is printed once, when the first answer arrives (first `/obstacles`, `/cmd_vel`
//! or `/plan`): from this peer's start, so discovery (and, secured, the authentication
//! handshake) included.

use std::collections::HashMap;
use std::time::{Duration, Instant};

use anyhow::{bail, Context as _};
use folla_msgs::folla_msgs::{Obstacle as ObstacleMsg, ObstacleArray, Replan, ReplanRequest};
use folla_msgs::geometry_msgs::{
    Point, Pose, PoseStamped, PoseWithCovariance, Quaternion, Transform, TransformStamped, Twist,
    TwistStamped, TwistWithCovariance, Vector3,
};
use folla_msgs::nav_msgs::{Odometry, Path};
use folla_msgs::sensor_msgs::LaserScan;
use folla_msgs::std_msgs::Header;
use folla_msgs::tf2_msgs::TFMessage;
use folla_msgs::Time;
use folla_ros::clock::wall_nanos;
use folla_ros::convert::occupancy::occupancy_grid;
use folla_ros::ros2_client::qos::{History, QosProfile};
use folla_ros::{qos, run_node_with_args, NodeRuntime};
use folla_system_tests::bench_crowd::reference_crowd;
use folla_system_tests::TestParams;
use folla_types::{GridMap, Pose2, Vec2, World};
use futures::StreamExt;

/// Samples left out at the start of each mode.
const WARM_UP: usize = 30;
/// How long each mode may wait for its first answer, s (DDS discovery on a loaded machine).
const FIRST_ANSWER_TIMEOUT: f64 = 30.0;
/// The TiM561 (docs/thesis.md): 270°, 811 beams, 0.05–10 m, 15 Hz.
const BEAMS: usize = 811;
const FOV: f64 = 1.5 * std::f64::consts::PI;
const SCAN_RATE: f64 = 15.0;
/// The lidar mounts in base_link (docs/thesis.md, "Vehicle and sensors").
const FRONT: (f64, f64, f64) = (0.45, 0.30, std::f64::consts::FRAC_PI_4);
const REAR: (f64, f64, f64) = (-0.45, -0.30, -0.75 * std::f64::consts::PI);

#[derive(clap::Parser)]
#[command(version)]
struct Cli {
    /// perception | controller | planner
    mode: String,
    /// Samples to report after the warm-up.
    samples: usize,
}

fn main() -> std::process::ExitCode {
    run_node_with_args::<TestParams, Cli, _, _, anyhow::Error>(
        "dds_latency_peer",
        |mut rt, cli| async move {
            match cli.mode.as_str() {
                "perception" => perception(&mut rt, cli.samples).await?,
                "controller" => controller(&mut rt, cli.samples).await?,
                "planner" => planner(&mut rt, cli.samples).await?,
                m => bail!("unknown mode {m:?}"),
            }
            println!("DONE");
            Ok(())
        },
    )
}

fn deep(q: QosProfile, n: usize) -> QosProfile {
    q.history(History::KeepLast { depth: n })
}

fn vec3(x: f64, y: f64, z: f64) -> Vector3 {
    Vector3 { x, y, z }
}

fn transform(stamp: Time, parent: &str, child: &str, p: (f64, f64, f64)) -> TransformStamped {
    TransformStamped {
        header: Header::new(stamp, parent),
        child_frame_id: child.into(),
        transform: Transform {
            translation: vec3(p.0, p.1, 0.0),
            rotation: Quaternion::from_yaw(p.2),
        },
    }
}

fn now_stamp() -> Time {
    Time::from_nanos(wall_nanos())
}

/// A reported sample, ms.
fn sample(ms: f64) {
    println!("SAMPLE {ms:.4}");
}

/// The first answer, `since` the mode started.
fn first_answer(since: Instant) {
    println!("FIRST {:.1}", since.elapsed().as_secs_f64() * 1e3);
}

/// The 10 × 10 m room of the perception and planner modes.
fn room() -> anyhow::Result<World> {
    World::new([0.0, 0.0, 10.0, 10.0], vec![]).context("room")
}

/// Ranges of one scan from `sensor` (global pose) against people (circles) and walls, no
/// noise (the node's time does not depend on it).
fn cast(sensor: &Pose2, people: &[Vec2], walls: &[folla_types::Segment]) -> Vec<f32> {
    let inc = FOV / (BEAMS - 1) as f64;
    let o = sensor.position();
    (0..BEAMS)
        .map(|i| {
            let a = sensor.yaw - FOV / 2.0 + i as f64 * inc;
            let d = Vec2::new(a.cos(), a.sin());
            let mut best = f64::INFINITY;
            for c in people {
                let oc = c - o;
                let b = d.dot(&oc);
                let disc = b * b - (oc.norm_squared() - 0.09);
                if disc >= 0.0 && b - disc.sqrt() > 0.0 {
                    best = best.min(b - disc.sqrt());
                }
            }
            for s in walls {
                let e = s.b - s.a;
                let den = d.x * e.y - d.y * e.x;
                if den.abs() > 1e-12 {
                    let w = s.a - o;
                    let t = (w.x * e.y - w.y * e.x) / den;
                    let u = (w.x * d.y - w.y * d.x) / den;
                    if t > 0.0 && (0.0..=1.0).contains(&u) {
                        best = best.min(t);
                    }
                }
            }
            if best < 10.0 {
                best as f32
            } else {
                f32::INFINITY
            }
        })
        .collect()
}

fn scan_msg(stamp: Time, frame: &str, ranges: Vec<f32>) -> LaserScan {
    LaserScan {
        header: Header::new(stamp, frame),
        angle_min: (-FOV / 2.0) as f32,
        angle_max: (FOV / 2.0) as f32,
        angle_increment: (FOV / (BEAMS - 1) as f64) as f32,
        scan_time: (1.0 / SCAN_RATE) as f32,
        range_min: 0.05,
        range_max: 10.0,
        ranges,
        ..Default::default()
    }
}

/// The reference crowd (`folla_system_tests::bench_crowd`) at `t`, walking back and forth
/// over 4 s so that it stays in the room.
fn crowd(t: f64) -> Vec<Vec2> {
    let phase = (t % 8.0 - 4.0).abs() - 2.0;
    reference_crowd()
        .into_iter()
        .map(|(p, v)| p + v * phase)
        .collect()
}

/// Errors sending are the bench's failure, not a sample: said once and the mode ends.
fn sent<E: std::fmt::Debug>(topic: &str, r: Result<(), E>) -> anyhow::Result<()> {
    r.map_err(|e| anyhow::anyhow!("{topic}: {e:?}"))
}

async fn perception(rt: &mut NodeRuntime<TestParams>, samples: usize) -> anyhow::Result<()> {
    let tf_static = rt.publisher::<TFMessage>("/tf_static", qos::tf_static())?;
    let tf = rt.publisher::<TFMessage>("/tf", qos::tf())?;
    let map = rt.publisher("/map", qos::latched())?;
    let front = rt.publisher::<LaserScan>("/scan_front", qos::sensor_publisher())?;
    let rear = rt.publisher::<LaserScan>("/scan_rear", qos::sensor_publisher())?;
    let obstacles =
        rt.subscription::<ObstacleArray>("/obstacles", deep(qos::command_subscriber(), 50))?;
    let world = room()?;
    let walls = world.segments();
    let grid = GridMap::from_world(&world, 0.05).context("map")?;
    let t0 = now_stamp();
    sent("/map", map.publish(occupancy_grid(t0, "map", &grid)))?;
    sent(
        "/tf_static",
        tf_static.publish(TFMessage {
            transforms: vec![
                transform(t0, "map", "odom", (0.0, 0.0, 0.0)),
                transform(t0, "base_link", "laser_front", FRONT),
                transform(t0, "base_link", "laser_rear", REAR),
            ],
        }),
    )?;
    let base = Pose2::new(5.0, 5.0, 0.3);
    let mounts = [FRONT, REAR].map(|(x, y, a)| base.compose(&Pose2::new(x, y, a)));
    let stream = obstacles.async_stream();
    futures::pin_mut!(stream);
    let mut interval = tokio::time::interval(Duration::from_secs_f64(1.0 / SCAN_RATE));
    interval.set_missed_tick_behavior(tokio::time::MissedTickBehavior::Skip);
    let mut sent_at: HashMap<i64, Instant> = HashMap::new();
    let (mut seen, start) = (0usize, Instant::now());
    let stop = rt.shutdown();
    while seen < WARM_UP + samples {
        tokio::select! {
            _ = stop.wait() => bail!("stopped after {seen} samples"),
            m = stream.next() => {
                let Some(Ok((m, _))) = m else { continue };
                let received = Instant::now();
                if let Some(at) = sent_at.remove(&m.header.stamp.as_nanos()) {
                    if seen == 0 {
                        first_answer(start);
                    }
                    seen += 1;
                    if seen > WARM_UP {
                        sample((received - at).as_secs_f64() * 1e3);
                    }
                }
            }
            _ = interval.tick() => {
                if seen == 0 && start.elapsed().as_secs_f64() > FIRST_ANSWER_TIMEOUT {
                    bail!("no /obstacles within {FIRST_ANSWER_TIMEOUT} s");
                }
                let people = crowd(start.elapsed().as_secs_f64());
                let ranges = mounts.map(|m| cast(&m, &people, &walls));
                let [r_front, r_rear] = ranges;
                let stamp = now_stamp();
                sent("/tf", tf.publish(TFMessage {
                    transforms: vec![transform(stamp, "odom", "base_link", (base.x, base.y, base.yaw))],
                }))?;
                sent("/scan_rear", rear.publish(scan_msg(stamp, "laser_rear", r_rear)))?;
                let msg = scan_msg(stamp, "laser_front", r_front);
                sent_at.insert(stamp.as_nanos(), Instant::now());
                sent("/scan_front", front.publish(msg))?;
                // Cycles the node dropped are forgotten after a second.
                sent_at.retain(|_, at| at.elapsed() < Duration::from_secs(1));
            }
        }
    }
    Ok(())
}

/// The simulated wheelchair of the controller mode: a unicycle driven by the last command.
#[derive(Debug, Default, Clone, Copy)]
struct Unicycle {
    x: f64,
    y: f64,
    yaw: f64,
    v: f64,
    omega: f64,
}

impl Unicycle {
    fn advance(&mut self, dt: f64) {
        self.x += self.v * self.yaw.cos() * dt;
        self.y += self.v * self.yaw.sin() * dt;
        self.yaw += self.omega * dt;
    }
}

fn odometry(stamp: Time, c: &Unicycle) -> Odometry {
    Odometry {
        header: Header::new(stamp, "odom"),
        child_frame_id: "base_link".into(),
        pose: PoseWithCovariance {
            pose: Pose::from_xy_yaw(c.x, c.y, c.yaw),
            ..PoseWithCovariance::default()
        },
        twist: TwistWithCovariance {
            twist: Twist {
                linear: vec3(c.v, 0.0, 0.0),
                angular: vec3(0.0, 0.0, c.omega),
            },
            ..TwistWithCovariance::default()
        },
    }
}

/// A straight plan along +x from (0, 0) at 0.3 m/s from `t0` (s, wall clock), one pose every
/// 0.2 s, 60 s long.
fn straight_plan(t0: f64) -> Path {
    let pose = |k: usize| {
        let t = t0 + 0.2 * k as f64;
        PoseStamped {
            header: Header::new(Time::from_seconds(t), "map"),
            pose: Pose::from_xy_yaw(0.06 * k as f64, 0.0, 0.0),
        }
    };
    Path {
        header: Header::new(Time::from_seconds(t0), "map"),
        poses: (0..300).map(pose).collect(),
    }
}

async fn controller(rt: &mut NodeRuntime<TestParams>, samples: usize) -> anyhow::Result<()> {
    let tf_static = rt.publisher::<TFMessage>("/tf_static", qos::tf_static())?;
    let tf = rt.publisher::<TFMessage>("/tf", qos::tf())?;
    let odom = rt.publisher::<Odometry>("/odom", qos::odom())?;
    let plan = rt.publisher::<Path>("/plan", qos::latched())?;
    let obstacles = rt.publisher::<ObstacleArray>("/obstacles", qos::command())?;
    let cmd =
        rt.subscription::<TwistStamped>("/cmd_vel_nav", deep(qos::command_subscriber(), 50))?;
    let t0 = now_stamp();
    sent(
        "/tf_static",
        tf_static.publish(TFMessage {
            transforms: vec![transform(t0, "map", "odom", (0.0, 0.0, 0.0))],
        }),
    )?;
    sent("/plan", plan.publish(straight_plan(t0.as_seconds() + 2.0)))?;
    let stream = cmd.async_stream();
    futures::pin_mut!(stream);
    let mut interval = tokio::time::interval(Duration::from_millis(20));
    interval.set_missed_tick_behavior(tokio::time::MissedTickBehavior::Skip);
    let mut chair = Unicycle::default();
    let (mut seen, mut tick, start) = (0usize, 0u64, Instant::now());
    let mut last = Instant::now();
    let stop = rt.shutdown();
    while seen < WARM_UP + samples {
        tokio::select! {
            _ = stop.wait() => bail!("stopped after {seen} samples"),
            m = stream.next() => {
                let Some(Ok((m, _))) = m else { continue };
                let received = wall_nanos();
                if seen == 0 {
                    first_answer(start);
                }
                seen += 1;
                if seen > WARM_UP {
                    sample((received - m.header.stamp.as_nanos()) as f64 * 1e-6);
                }
                let (v, w) = (m.twist.linear.x, m.twist.angular.z);
                (chair.v, chair.omega) = if v.is_finite() && w.is_finite() { (v, w) } else { (0.0, 0.0) };
            }
            _ = interval.tick() => {
                if seen == 0 && start.elapsed().as_secs_f64() > FIRST_ANSWER_TIMEOUT {
                    bail!("no /cmd_vel_nav within {FIRST_ANSWER_TIMEOUT} s");
                }
                chair.advance(last.elapsed().as_secs_f64());
                last = Instant::now();
                tick += 1;
                let stamp = now_stamp();
                sent("/tf", tf.publish(TFMessage {
                    transforms: vec![transform(stamp, "odom", "base_link", (chair.x, chair.y, chair.yaw))],
                }))?;
                sent("/odom", odom.publish(odometry(stamp, &chair)))?;
                if tick % 3 == 0 {
                    sent("/obstacles", obstacles.publish(people_ahead(stamp)))?;
                }
            }
        }
    }
    Ok(())
}

/// Four people standing beside the plan's line.
fn people_ahead(stamp: Time) -> ObstacleArray {
    let at = |id: u32, x: f64, y: f64| ObstacleMsg {
        id,
        position: Point::new(x, y, 0.0),
        velocity: vec3(0.0, 0.0, 0.0),
        radius: 0.3,
    };
    ObstacleArray {
        header: Header::new(stamp, "map"),
        obstacles: vec![
            at(1, 3.0, 1.3),
            at(2, 5.0, -1.3),
            at(3, 7.0, 1.2),
            at(4, 9.0, -1.2),
        ],
    }
}

async fn planner(rt: &mut NodeRuntime<TestParams>, samples: usize) -> anyhow::Result<()> {
    let tf_static = rt.publisher::<TFMessage>("/tf_static", qos::tf_static())?;
    let tf = rt.publisher::<TFMessage>("/tf", qos::tf())?;
    let odom = rt.publisher::<Odometry>("/odom", qos::odom())?;
    let map = rt.publisher("/map", qos::latched())?;
    let goal = rt.publisher::<PoseStamped>("/goal_pose", qos::command())?;
    let plans = rt.subscription::<Path>("/plan", qos::latched())?;
    let client = rt.service_client::<Replan>("/replan")?;
    let grid = GridMap::from_world(&room()?, 0.05).context("map")?;
    let t0 = now_stamp();
    sent("/map", map.publish(occupancy_grid(t0, "map", &grid)))?;
    sent(
        "/tf_static",
        tf_static.publish(TFMessage {
            transforms: vec![transform(t0, "map", "odom", (0.0, 0.0, 0.0))],
        }),
    )?;
    let chair = Unicycle {
        x: 1.5,
        y: 2.0,
        ..Unicycle::default()
    };
    let pump = |stamp: Time| -> anyhow::Result<()> {
        sent(
            "/tf",
            tf.publish(TFMessage {
                transforms: vec![transform(
                    stamp,
                    "odom",
                    "base_link",
                    (chair.x, chair.y, chair.yaw),
                )],
            }),
        )?;
        sent("/odom", odom.publish(odometry(stamp, &chair)))
    };
    // The goal, again every second until a plan arrives (the reader may match late).
    let stream = plans.async_stream();
    futures::pin_mut!(stream);
    let start = Instant::now();
    let mut interval = tokio::time::interval(Duration::from_millis(50));
    let mut next_goal = Instant::now();
    loop {
        tokio::select! {
            m = stream.next() => if let Some(Ok(_)) = m {
                first_answer(start);
                break;
            },
            _ = interval.tick() => {
                if start.elapsed().as_secs_f64() > FIRST_ANSWER_TIMEOUT {
                    bail!("no /plan within {FIRST_ANSWER_TIMEOUT} s");
                }
                let stamp = now_stamp();
                pump(stamp)?;
                if Instant::now() >= next_goal {
                    next_goal += Duration::from_secs(1);
                    sent("/goal_pose", goal.publish(PoseStamped {
                        header: Header::new(stamp, "map"),
                        pose: Pose::from_xy_yaw(8.5, 8.0, 0.0),
                    }))?;
                }
            }
        }
    }
    client.wait_for_service(rt.node()).await;
    let request = ReplanRequest {
        reason: "tracking_error".into(),
        tracking_error: 1.25,
    };
    for k in 0..WARM_UP + samples {
        pump(now_stamp())?;
        let at = Instant::now();
        let reply = tokio::time::timeout(Duration::from_secs(10), client.call(request.clone()))
            .await
            .context("no /replan reply within 10 s")??;
        let ms = at.elapsed().as_secs_f64() * 1e3;
        if !reply.success {
            bail!("/replan failed: {}", reply.message);
        }
        if k >= WARM_UP {
            sample(ms);
        }
        pump(now_stamp())?;
        tokio::time::sleep(Duration::from_millis(200)).await;
    }
    Ok(())
}
