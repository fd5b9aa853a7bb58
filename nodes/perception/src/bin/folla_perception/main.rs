//! `folla_perception` (node `/perception`): lidar scans and point clouds → tracked
//! pedestrians' virtual boxes on `/obstacles` (folla_msgs/ObstacleArray, frame
//! `global_frame`) and `~/markers` (circles, velocity arrows, ids).
//!
//! ```text
//! folla_perception [--ros-args [--params-file FILE]... [-p name:=value]... [-r from:=to]...]
//! folla_perception --help
//! ```
//! Subscribes every topic of `scan_topics` (LaserScan) and `cloud_topics` (PointCloud2), `/map`
//! (optional: without it long straight segments are taken for walls), `/tf`, `/tf_static`;
//! publishes `/obstacles`, `~/markers` and, with `record_inputs`, `~/inputs`. The behaviour
//! (stamp checks, tf at each scan's stamp, bad-input warnings, when a cycle runs) is
//! [`folla_perception::PerceptionNode`]'s: this file only maps topics onto it and publishes
//! what it returns.

use folla_msgs::folla_msgs::ObstacleArray;
use folla_msgs::visualization_msgs::MarkerArray;
use folla_perception::{PerceptionInput, PerceptionNode, PerceptionOutput, PerceptionParams};
use folla_ros::driver::Received;
use folla_ros::ros2_client::Publisher;
use folla_ros::{qos, run_node_with_args, warn_throttled, NodeRuntime, Throttle};
use futures::stream::{self, StreamExt};
use std::process::ExitCode;
use std::time::Duration;

const NODE: &str = "perception";

/// The perception of folla (node /perception): lidar scans to tracked pedestrians.
///
/// Subscribes the LaserScan topics of `scan_topics`, the PointCloud2 topics of
/// `cloud_topics`, /map, /tf and /tf_static; publishes each tracked pedestrian's virtual box
/// on /obstacles (folla_msgs/ObstacleArray) and ~/markers. Parameters: params/perception.yaml.
#[derive(clap::Parser)]
#[command(version)]
struct Cli {}

fn main() -> ExitCode {
    run_node_with_args::<PerceptionParams, Cli, _, _, anyhow::Error>(NODE, |rt, Cli {}| run(rt))
}

struct Outputs {
    obstacles: Publisher<ObstacleArray>,
    markers: Publisher<MarkerArray>,
    throttle: Throttle,
}

async fn run(mut rt: NodeRuntime<PerceptionParams>) -> anyhow::Result<()> {
    let params = rt.params().clone();
    let mut core = PerceptionNode::new(params.clone())?;
    let clock = rt.clock();
    let mut log = rt.input_log(params.record_inputs, &params)?;
    // Reliable, keep last 1: only the newest obstacles count.
    let outputs = Outputs {
        obstacles: rt.publisher("/obstacles", qos::command())?,
        markers: rt.publisher("~/markers", qos::command())?,
        throttle: Throttle::new(Duration::from_secs(5)),
    };
    use PerceptionInput as I;
    let mut streams = vec![
        // Transient local: a late start still gets the map.
        rt.input_stream("/map", qos::latched(), I::Map)?,
        // Keep last 100: bursts of transforms must not be dropped before the core has them.
        rt.input_stream("/tf", qos::tf(), I::Tf)?,
        // Transient local: one message holds every static transform; late joiners get it.
        rt.input_stream("/tf_static", qos::tf_static(), I::TfStatic)?,
    ];
    // Best effort: matches any lidar driver (sick_scan_xd publishes best effort).
    for topic in params.scan_topics.clone() {
        let t = topic.clone();
        let wrap = move |msg| I::Scan {
            topic: t.clone(),
            msg,
        };
        streams.push(rt.input_stream(&topic, qos::sensor_subscriber(), wrap)?);
    }
    for topic in params.cloud_topics.clone() {
        let t = topic.clone();
        let wrap = move |msg| I::Cloud {
            topic: t.clone(),
            msg,
        };
        streams.push(rt.input_stream(&topic, qos::sensor_subscriber(), wrap)?);
    }
    let mut inputs = stream::select_all(streams);
    let stop = rt.shutdown();
    tracing::info!(
        scans = ?params.scan_topics,
        clouds = ?params.cloud_topics,
        frame = %params.global_frame,
        "perception started"
    );

    loop {
        let input = tokio::select! {
            _ = stop.wait() => break,
            r = inputs.next() => match r {
                Some(Received::Input(i)) => i,
                Some(Received::Error { topic, error }) => {
                    let key = format!("{topic}:receive");
                    warn_throttled!(outputs.throttle, &key, "{topic}: {error}");
                    continue;
                }
                None => break,
            },
        };
        for out in log.handle(&mut core, &clock, input) {
            publish(&outputs, out);
        }
    }
    for out in log.handle(&mut core, &clock, I::Shutdown) {
        publish(&outputs, out);
    }
    Ok(())
}

fn publish(o: &Outputs, out: PerceptionOutput) {
    let (topic, result) = match out {
        PerceptionOutput::Obstacles(m) => (
            "/obstacles",
            o.obstacles.publish(m).map_err(|e| format!("{e:?}")),
        ),
        PerceptionOutput::Markers(m) => (
            "~/markers",
            o.markers.publish(m).map_err(|e| format!("{e:?}")),
        ),
        PerceptionOutput::Log(e) => return e.emit(),
    };
    if let Err(e) = result {
        warn_throttled!(o.throttle, topic, "{topic}: {e}");
    }
}
