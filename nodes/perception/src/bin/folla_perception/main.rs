//! `folla_perception` (node `/perception`): lidar scans and point clouds → tracked
//! pedestrians' virtual boxes on `/obstacles` (folla_msgs/ObstacleArray, frame
//! `global_frame`) and `~/markers` (circles, velocity arrows, ids).
//!
//! ```text
//! folla_perception [--ros-args [--params-file FILE]... [-p name:=value]... [-r from:=to]...]
//! ```
//! Subscribes every topic of `scan_topics` (LaserScan) and `cloud_topics` (PointCloud2), `/map`
//! (optional: without it long straight segments are taken for walls), `/tf`, `/tf_static`.
//! Each scan or cloud is moved into `global_frame` through tf at its own stamp. Bad input gets
//! a throttled warning (one per topic and kind of fault every 5 s, so one fault never hides
//! another) and the node keeps running: NaN or negative ranges are skipped and the valid ones
//! used (±inf are REP-117's "no return" / "too close" and skipped silently); a range count that
//! does not match the angles, a cloud without x/y or whose data length does not match its
//! layout, a frame tf does not know, a stamp older than `max_input_age` or ahead of the clock
//! by more than `max_input_lead` drop the message; a cycle stamped before the previous one is
//! dropped, unless the clock itself went back (simulator restart: tracks reset).
//!
//! Cycle: the sweeps received since the last cycle are merged (so the two lidars' views
//! cluster together); a cycle runs when a message of the first scan topic arrives (15 Hz for
//! a TiM561), or on any message when that topic has been silent for 0.2 s.

mod convert;

use folla_msgs::folla_msgs::ObstacleArray;
use folla_msgs::nav_msgs::OccupancyGrid;
use folla_msgs::point_cloud;
use folla_msgs::sensor_msgs::{LaserScan, PointCloud2};
use folla_msgs::visualization_msgs::MarkerArray;
use folla_msgs::Time;
use folla_perception::{
    check_stamp, on_time_backwards, points_to_sweep, scan_to_sweep, BackwardsAction, Perception,
    PerceptionError, PerceptionParams, StampVerdict, Sweep,
};
use folla_ros::{qos, run_node, warn_throttled, LookupTime, NodeRuntime, Throttle};
use folla_types::{Pose2, Vec2};
use futures::stream::{self, StreamExt};
use std::process::ExitCode;
use std::time::Duration;

const NODE: &str = "perception";
/// Without a message of the first scan topic for this long, any message starts a cycle, s.
const PRIMARY_SILENCE: f64 = 0.2;

fn main() -> ExitCode {
    run_node::<PerceptionParams, _, _, anyhow::Error>(NODE, run)
}

/// One received input, tagged with its source.
enum Input {
    Scan(usize, LaserScan),
    Cloud(usize, PointCloud2),
    Map(OccupancyGrid),
    Error(String, String),
}

async fn run(mut rt: NodeRuntime<PerceptionParams>) -> anyhow::Result<()> {
    let params = rt.params().clone();
    let mut perception = Perception::new(params.clone()).map_err(|e| anyhow::anyhow!("{e}"))?;
    let frame = params.global_frame.clone();

    // QoS as CONTRACT.md "Topics" says; each preset's reason is in folla_ros::qos.
    let obstacles_pub = rt.publisher::<ObstacleArray>("/obstacles", qos::command())?;
    let markers_pub = rt.publisher::<MarkerArray>("~/markers", qos::command())?;
    let map_sub = rt.subscription::<OccupancyGrid>("/map", qos::latched())?;
    let mut scan_subs = Vec::new();
    for t in &params.scan_topics {
        scan_subs.push((
            t.clone(),
            rt.subscription::<LaserScan>(t, qos::sensor_subscriber())?,
        ));
    }
    let mut cloud_subs = Vec::new();
    for t in &params.cloud_topics {
        cloud_subs.push((
            t.clone(),
            rt.subscription::<PointCloud2>(t, qos::sensor_subscriber())?,
        ));
    }
    let tf = rt.tf_listener()?;
    let stop = rt.shutdown();
    let throttle = Throttle::new(Duration::from_secs(5));

    let mut inputs = Vec::new();
    inputs.push(
        map_sub
            .async_stream()
            .map(|m| match m {
                Ok((msg, _)) => Input::Map(msg),
                Err(e) => Input::Error("/map".into(), e.to_string()),
            })
            .boxed_local(),
    );
    for (i, (topic, sub)) in scan_subs.iter().enumerate() {
        inputs.push(
            sub.async_stream()
                .map(move |m| match m {
                    Ok((msg, _)) => Input::Scan(i, msg),
                    Err(e) => Input::Error(topic.clone(), e.to_string()),
                })
                .boxed_local(),
        );
    }
    for (i, (topic, sub)) in cloud_subs.iter().enumerate() {
        inputs.push(
            sub.async_stream()
                .map(move |m| match m {
                    Ok((msg, _)) => Input::Cloud(i, msg),
                    Err(e) => Input::Error(topic.clone(), e.to_string()),
                })
                .boxed_local(),
        );
    }
    let mut inputs = stream::select_all(inputs);
    tracing::info!(
        scans = ?params.scan_topics,
        clouds = ?params.cloud_topics,
        frame = %frame,
        "perception started"
    );

    let clock = rt.clock();
    let now = || clock.has_time().then(|| clock.now_secs());
    let (max_age, max_lead) = (params.max_input_age, params.max_input_lead);
    // The stamp checks of every scan and cloud, before tf and conversion.
    let fresh = |topic: &str, stamp: Time| -> bool {
        let t = stamp.as_seconds();
        match check_stamp(t, now(), max_age, max_lead) {
            StampVerdict::Fresh => true,
            StampVerdict::Stale { age } => {
                warn_throttled!(
                    throttle,
                    &key(topic, "stale"),
                    "{topic}: stale input dropped: stamp {t:.3} s is {age:.3} s old (max_input_age {max_age} s)"
                );
                false
            }
            StampVerdict::Ahead { lead } => {
                warn_throttled!(
                    throttle,
                    &key(topic, "ahead"),
                    "{topic}: input from the future dropped: stamp {t:.3} s is {lead:.3} s ahead of the clock (max_input_lead {max_lead} s)"
                );
                false
            }
        }
    };

    let mut pending: Vec<Sweep> = Vec::new();
    let mut pending_stamp = f64::NEG_INFINITY;
    let mut last_primary = f64::NEG_INFINITY;
    loop {
        let input = tokio::select! {
            _ = stop.wait() => break,
            i = inputs.next() => match i {
                Some(i) => i,
                None => break,
            },
        };
        let (stamp, sweep, primary) = match input {
            Input::Map(msg) => {
                match convert::grid_map(&msg) {
                    Ok(map) => {
                        perception.set_map(&map);
                        tracing::info!(w = map.width(), h = map.height(), "map received");
                    }
                    Err(e) => warn_throttled!(throttle, "/map", "/map dropped: {e}"),
                }
                continue;
            }
            Input::Error(topic, e) => {
                warn_throttled!(throttle, &key(&topic, "receive"), "{topic}: {e}");
                continue;
            }
            Input::Scan(i, msg) => {
                let topic = &params.scan_topics[i];
                let stamp = msg.header.stamp;
                if !fresh(topic, stamp) {
                    continue;
                }
                let Some(pose) =
                    sensor_pose(&tf, &frame, &msg.header.frame_id, stamp, topic, &throttle)
                else {
                    continue;
                };
                match scan_to_sweep(&convert::raw_scan(&msg), &pose) {
                    Ok(s) => {
                        let k = s.skipped;
                        if k.invalid() > 0 {
                            warn_throttled!(
                                throttle,
                                &key(topic, "invalid_ranges"),
                                "{topic}: invalid ranges skipped ({} NaN, {} negative of {}), the valid ones used",
                                k.nan,
                                k.negative,
                                msg.ranges.len()
                            );
                        }
                        (stamp.as_seconds(), s, i == 0)
                    }
                    Err(e) => {
                        warn_throttled!(
                            throttle,
                            &key(topic, e.kind()),
                            "{topic}: scan dropped: {e}"
                        );
                        continue;
                    }
                }
            }
            Input::Cloud(i, msg) => {
                let topic = &params.cloud_topics[i];
                let points = match point_cloud::read_points(&msg) {
                    Ok(p) => p,
                    Err(e) => {
                        warn_throttled!(
                            throttle,
                            &key(topic, convert::cloud_error_kind(&e)),
                            "{topic}: cloud dropped: {e}"
                        );
                        continue;
                    }
                };
                let stamp = msg.header.stamp;
                if !fresh(topic, stamp) {
                    continue;
                }
                let Some(pose) =
                    sensor_pose(&tf, &frame, &msg.header.frame_id, stamp, topic, &throttle)
                else {
                    continue;
                };
                let xy: Vec<Vec2> = points.iter().map(|p| Vec2::new(p.x, p.y)).collect();
                // A single-row cloud (a 2-D lidar's) is in beam order; others are not.
                match points_to_sweep(&xy, &pose, msg.height == 1) {
                    Ok(s) => (stamp.as_seconds(), s, false),
                    Err(e) => {
                        warn_throttled!(
                            throttle,
                            &key(topic, e.kind()),
                            "{topic}: cloud dropped: {e}"
                        );
                        continue;
                    }
                }
            }
        };
        pending.push(sweep);
        pending_stamp = pending_stamp.max(stamp);
        if primary {
            last_primary = stamp;
        }
        let due = primary || pending_stamp - last_primary > PRIMARY_SILENCE;
        if !due {
            continue;
        }
        let cycle_stamp = pending_stamp;
        let mut result = perception.update(cycle_stamp, &pending);
        if let Err(PerceptionError::TimeWentBackwards { stamp, previous }) = result {
            match on_time_backwards(now(), previous) {
                BackwardsAction::Reset => {
                    tracing::warn!(stamp, previous, "the clock went back: tracks reset");
                    perception.reset();
                    last_primary = f64::NEG_INFINITY;
                    result = perception.update(cycle_stamp, &pending);
                }
                BackwardsAction::Drop => warn_throttled!(
                    throttle,
                    "cycle:out_of_order",
                    "inputs out of order: cycle at {stamp:.3} s is before the previous one at {previous:.3} s, dropped"
                ),
            }
        }
        pending.clear();
        pending_stamp = f64::NEG_INFINITY;
        match result {
            Ok(obstacles) => {
                let t = Time::from_seconds(cycle_stamp);
                if let Err(e) =
                    obstacles_pub.publish(convert::obstacle_array(t, &frame, &obstacles))
                {
                    warn_throttled!(throttle, "/obstacles", "/obstacles: {e:?}");
                }
                let markers = convert::markers(t, &frame, perception.tracks(), &obstacles);
                if let Err(e) = markers_pub.publish(markers) {
                    warn_throttled!(throttle, "~/markers", "~/markers: {e:?}");
                }
            }
            Err(PerceptionError::TimeWentBackwards { .. }) => {}
            Err(e) => warn_throttled!(throttle, "cycle", "cycle refused: {e}"),
        }
    }
    tracing::info!("perception stopped");
    Ok(())
}

/// The throttle key of one kind of fault on one topic: each kind is throttled on its own, so
/// one fault never hides another.
fn key(topic: &str, kind: &str) -> String {
    format!("{topic}:{kind}")
}

/// The sensor's pose in `frame` at `stamp` from tf, or `None` (throttled warning) when the
/// frame is unknown or not yet known at that time.
fn sensor_pose(
    tf: &std::sync::Arc<std::sync::Mutex<folla_ros::TfBuffer>>,
    frame: &str,
    sensor_frame: &str,
    stamp: Time,
    topic: &str,
    throttle: &Throttle,
) -> Option<Pose2> {
    let lookup = match tf.lock() {
        Ok(buf) => buf.lookup_pose2(frame, sensor_frame, LookupTime::At(stamp.as_nanos())),
        Err(_) => return None,
    };
    match lookup {
        Ok(p) => Some(p),
        Err(e) => {
            warn_throttled!(
                throttle,
                &key(topic, "tf"),
                "{topic}: dropped, no transform {frame} ← {sensor_frame:?} at {:.3} s: {e}",
                stamp.as_seconds()
            );
            None
        }
    }
}
