//! `folla_safety` (node `/collision_monitor`): the controller's command checked against the
//! raw scans before it reaches the base.
//!
//! ```text
//! folla_safety [--ros-args [--params-file FILE]... [-p name:=value]... [-r from:=to]...]
//! folla_safety --help
//! ```
//! Subscribes `/cmd_vel_nav` (Twist, or TwistStamped with `stamped_cmd_vel`), every topic of
//! `scan_topics` (LaserScan) and `cloud_topics` (PointCloud2), `/odom`, `/tf_static`;
//! publishes `/cmd_vel`, `~/state`, `~/markers` and, with `record_inputs`, `~/inputs`. The
//! behaviour is [`folla_safety::MonitorNode`]'s: this file only maps topics and a 50 ms timer
//! onto it and publishes what it returns.

use folla_msgs::diagnostic_msgs::DiagnosticArray;
use folla_msgs::geometry_msgs::{Twist, TwistStamped};
use folla_msgs::visualization_msgs::MarkerArray;
use folla_ros::driver::Received;
use folla_ros::ros2_client::Publisher;
use folla_ros::{qos, run_node_with_args, warn_throttled, NodeRuntime, Throttle};
use folla_safety::{Command, MonitorInput, MonitorNode, MonitorOutput, MonitorParams};
use futures::stream::{self, StreamExt};
use std::process::ExitCode;
use std::time::Duration;

const NODE: &str = "collision_monitor";
/// How often the core is asked whether its scans went stale between commands (wall time).
const TICK: Duration = Duration::from_millis(50);

/// The collision monitor of folla (node /collision_monitor): /cmd_vel_nav checked against the
/// raw scans, sent on /cmd_vel unchanged, scaled down or zero.
///
/// Subscribes /cmd_vel_nav, the LaserScan topics of `scan_topics`, the PointCloud2 topics of
/// `cloud_topics`, /odom and /tf_static; publishes /cmd_vel, ~/state and ~/markers.
/// Parameters: params/collision_monitor.yaml.
#[derive(clap::Parser)]
#[command(version)]
struct Cli {}

fn main() -> ExitCode {
    run_node_with_args::<MonitorParams, Cli, _, _, anyhow::Error>(NODE, |rt, Cli {}| run(rt))
}

/// `/cmd_vel` in the type the parameters ask for.
enum CmdPublisher {
    Plain(Publisher<Twist>),
    Stamped(Publisher<TwistStamped>),
}

struct Outputs {
    cmd: CmdPublisher,
    state: Publisher<DiagnosticArray>,
    markers: Publisher<MarkerArray>,
    throttle: Throttle,
}

async fn run(mut rt: NodeRuntime<MonitorParams>) -> anyhow::Result<()> {
    let params = rt.params().clone();
    let mut core = MonitorNode::new(params.clone())?;
    let clock = rt.clock();
    let mut log = rt.input_log(params.record_inputs, &params)?;
    // Reliable, keep last 1: only the newest command counts.
    let outputs = Outputs {
        cmd: if params.stamped_cmd_vel {
            CmdPublisher::Stamped(rt.publisher("/cmd_vel", qos::command())?)
        } else {
            CmdPublisher::Plain(rt.publisher("/cmd_vel", qos::command())?)
        },
        state: rt.publisher("~/state", qos::command())?,
        markers: rt.publisher("~/markers", qos::command())?,
        throttle: Throttle::new(Duration::from_secs(5)),
    };
    use MonitorInput as I;
    let cmd_in = if params.stamped_cmd_vel {
        rt.input_stream("/cmd_vel_nav", qos::command_subscriber(), |m| {
            I::Cmd(Command::Stamped(m))
        })?
    } else {
        rt.input_stream("/cmd_vel_nav", qos::command_subscriber(), |m| {
            I::Cmd(Command::Plain(m))
        })?
    };
    let mut streams = vec![
        cmd_in,
        // Best effort: matches any odometry publisher (sensor data).
        rt.input_stream("/odom", qos::sensor_subscriber(), |m| I::Odom(Box::new(m)))?,
        // Transient local: one message holds every static transform; late joiners get it.
        rt.input_stream("/tf_static", qos::tf_static(), I::TfStatic)?,
    ];
    // Best effort: matches any lidar driver.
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
    let mut tick = tokio::time::interval(TICK);
    tick.set_missed_tick_behavior(tokio::time::MissedTickBehavior::Skip);
    tracing::info!(
        scans = ?params.scan_topics,
        clouds = ?params.cloud_topics,
        time_before_collision = params.time_before_collision,
        "collision_monitor started"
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
            _ = tick.tick() => match clock.now_opt() {
                Some(now) if core.tick_due(now) => I::Tick,
                _ => continue,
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

fn publish(o: &Outputs, out: MonitorOutput) {
    let result = match out {
        MonitorOutput::Cmd(Command::Plain(m)) => match &o.cmd {
            CmdPublisher::Plain(p) => p.publish(m).map_err(|e| format!("/cmd_vel: {e:?}")),
            CmdPublisher::Stamped(_) => Err("/cmd_vel: publisher type mismatch".into()),
        },
        MonitorOutput::Cmd(Command::Stamped(m)) => match &o.cmd {
            CmdPublisher::Stamped(p) => p.publish(m).map_err(|e| format!("/cmd_vel: {e:?}")),
            CmdPublisher::Plain(_) => Err("/cmd_vel: publisher type mismatch".into()),
        },
        MonitorOutput::State(m) => o.state.publish(m).map_err(|e| format!("~/state: {e:?}")),
        MonitorOutput::Markers(m) => o
            .markers
            .publish(m)
            .map_err(|e| format!("~/markers: {e:?}")),
        MonitorOutput::Log(e) => {
            e.emit();
            Ok(())
        }
    };
    if let Err(e) = result {
        warn_throttled!(o.throttle, "publish", "{e}");
    }
}
