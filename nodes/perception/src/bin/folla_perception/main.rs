//! `folla_perception` (node `/perception`): lidar scans and point clouds → tracked
//! pedestrians' virtual boxes on `/obstacles` (folla_msgs/ObstacleArray, frame
//! `global_frame`) and `~/markers` (circles, velocity arrows, ids).
//!
//! ```text
//! folla_perception [--ros-args [--params-file FILE]... [-p name:=value]... [-r from:=to]...]
//! ```
//! Subscribes every topic of `scan_topics` (LaserScan) and `cloud_topics` (PointCloud2), `/map`
//! (optional: without it long straight segments are taken for walls), `/tf`, `/tf_static`.
//! Each scan or cloud is moved into `global_frame` through tf at its own stamp; bad input (NaN
//! or negative ranges are skipped; a range count that does not match the angles, a cloud
//! without x/y or with a wrong data length, an unknown frame are dropped) gets a throttled
//! warning and the node keeps running.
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
    points_to_sweep, scan_to_sweep, Perception, PerceptionError, PerceptionParams, Sweep,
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
        let (topic, stamp, sweep, primary) = match input {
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
                warn_throttled!(throttle, &topic, "{topic}: {e}");
                continue;
            }
            Input::Scan(i, msg) => {
                let topic = &params.scan_topics[i];
                let stamp = msg.header.stamp;
                let Some(pose) =
                    sensor_pose(&tf, &frame, &msg.header.frame_id, stamp, topic, &throttle)
                else {
                    continue;
                };
                match scan_to_sweep(&convert::raw_scan(&msg), &pose) {
                    Ok(s) => {
                        if s.skipped.total() > 0 {
                            tracing::debug!(topic = %topic, skipped = ?s.skipped, "invalid ranges skipped");
                        }
                        (topic.clone(), stamp.as_seconds(), s, i == 0)
                    }
                    Err(e) => {
                        warn_throttled!(throttle, topic, "{topic}: scan dropped: {e}");
                        continue;
                    }
                }
            }
            Input::Cloud(i, msg) => {
                let topic = &params.cloud_topics[i];
                let points = match point_cloud::read_points(&msg) {
                    Ok(p) => p,
                    Err(e) => {
                        warn_throttled!(throttle, topic, "{topic}: cloud dropped: {e}");
                        continue;
                    }
                };
                let stamp = msg.header.stamp;
                let Some(pose) =
                    sensor_pose(&tf, &frame, &msg.header.frame_id, stamp, topic, &throttle)
                else {
                    continue;
                };
                let xy: Vec<Vec2> = points.iter().map(|p| Vec2::new(p.x, p.y)).collect();
                // A single-row cloud (a 2-D lidar's) is in beam order; others are not.
                match points_to_sweep(&xy, &pose, msg.height == 1) {
                    Ok(s) => (topic.clone(), stamp.as_seconds(), s, false),
                    Err(e) => {
                        warn_throttled!(throttle, topic, "{topic}: cloud dropped: {e}");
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
        let result = perception.update(cycle_stamp, &pending);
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
            Err(PerceptionError::TimeWentBackwards { stamp, previous }) => {
                tracing::warn!(
                    stamp,
                    previous,
                    "time went backwards ({topic}): tracks reset"
                );
                perception.reset();
                last_primary = f64::NEG_INFINITY;
            }
            Err(e) => warn_throttled!(throttle, "cycle", "cycle refused: {e}"),
        }
    }
    tracing::info!("perception stopped");
    Ok(())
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
                topic,
                "{topic}: dropped, no transform {frame} ← {sensor_frame:?} at {:.3} s: {e}",
                stamp.as_seconds()
            );
            None
        }
    }
}
