//! `folla_record` (node `/recorder`): records every topic of docs/interfaces.md into an MCAP file.
//!
//! ```text
//! folla_record --out FILE.mcap [--ros-args [-p stamped_cmd_vel:=true] [-r from:=to] ...]
//! ```
//! One channel per topic (remapped names as resolved), schema encoding `ros2msg` with the
//! definition text, message encoding `cdr`: the payload is the message re-serialised with
//! `folla_msgs::cdr::to_vec`, byte-identical to what the publisher sent. `log_time` is the
//! receive time on the node clock (sim time with `use_sim_time:=true`; before the first
//! `/clock` the message's own stamp), `publish_time` the header stamp where there is one,
//! else `log_time`. SIGINT/SIGTERM stop it; the file is then finished (last chunk, summary,
//! indexes, footer) and one `RECORDED <topic> <count>` line per topic is printed.
//!
//! Exit codes: 0 recorded; 2 bad command line or parameters; 1 the file could not be
//! written.

use std::io::BufWriter;
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::mpsc;

use anyhow::{bail, Context as _};
use folla_msgs::{
    action_msgs::GoalStatusArray,
    cdr,
    diagnostic_msgs::DiagnosticArray,
    folla_msgs::{InputRecord, ObstacleArray},
    geometry_msgs::{PoseStamped, Twist, TwistStamped},
    nav_msgs::{OccupancyGrid, Odometry, Path},
    rosgraph_msgs::Clock as ClockMsg,
    sensor_msgs::{LaserScan, PointCloud2},
    tf2_msgs::TFMessage,
    visualization_msgs::MarkerArray,
    RosMessage,
};
use folla_ros::ros2_client::qos::{Durability, History, QosProfile, Reliability, WhenFull};
use folla_ros::{run_node_with_args, warn_throttled, Clock, NodeRuntime, Shutdown, Throttle};
use folla_tools::stamp::mcap_nanos;
use folla_tools::{
    log_msg::Log, topics::with_stamped_cmd_vel, ChannelId, McapRecorder, QosKind, RecorderParams,
    Stamped,
};
use futures::{pin_mut, StreamExt};

const NODE: &str = "recorder";

/// Reader history depth: the recorder drains its readers continuously; 100 samples bridge a
/// stall of the writer thread (a disk hiccup) at the highest topic rate (50 Hz odom).
const DEPTH: usize = 100;

/// The reader QoS of each kind (see `QosKind` for the reasons).
fn profile(kind: QosKind) -> QosProfile {
    let reliable = Reliability::Reliable {
        when_full: WhenFull::DEFAULT,
    };
    let base = QosProfile::subscription_default().history(History::KeepLast { depth: DEPTH });
    match kind {
        QosKind::BestEffort => base
            .reliability(Reliability::BestEffort)
            .durability(Durability::Volatile),
        QosKind::Reliable => base.reliability(reliable).durability(Durability::Volatile),
        QosKind::Latched => base
            .reliability(reliable)
            .durability(Durability::TransientLocal),
        // As deep as the nodes' `~/inputs` history (folla_ros::qos::input_log).
        QosKind::InputLog => base
            .reliability(reliable)
            .durability(Durability::TransientLocal)
            .history(History::KeepLast { depth: 1000 }),
    }
}

/// One received message on its way to the writer thread.
struct Sample {
    channel: ChannelId,
    log_time: u64,
    publish_time: u64,
    data: Vec<u8>,
}

/// Records every topic of folla's interfaces into an MCAP file, until SIGINT/SIGTERM.
///
/// One channel per topic (remapped names as resolved), schema encoding `ros2msg`, message
/// encoding `cdr`, byte-identical to what the publisher sent. On SIGINT/SIGTERM the file is
/// finished and one `RECORDED <topic> <count>` line per topic is printed.
#[derive(Debug, clap::Parser)]
#[command(version, args_override_self = true)]
struct Cli {
    /// The MCAP file to write.
    #[arg(long, short = 'o', value_name = "FILE.mcap", value_parser = non_empty_path)]
    out: PathBuf,
}

fn non_empty_path(s: &str) -> Result<PathBuf, String> {
    if s.is_empty() {
        return Err("a file name is not empty".into());
    }
    Ok(PathBuf::from(s))
}

/// Receive time on the node clock; with sim time and no `/clock` yet, the message's stamp.
fn log_time(clock: &Clock, stamp: Option<u64>) -> u64 {
    if clock.has_time() {
        u64::try_from(clock.now_nanos()).unwrap_or(0)
    } else {
        stamp.unwrap_or(0)
    }
}

/// Subscribes to `topic` as `M` and forwards every message, re-serialised, to the writer.
fn record<M, P>(
    rt: &mut NodeRuntime<P>,
    topic: &str,
    kind: QosKind,
    channel: ChannelId,
    tx: mpsc::Sender<Sample>,
) -> Result<tokio::task::JoinHandle<()>, folla_ros::RosError>
where
    M: RosMessage + Stamped + Send + Sync + 'static,
{
    let sub = rt.subscription::<M>(topic, profile(kind))?;
    let clock = rt.clock();
    let stop: Shutdown = rt.shutdown();
    let topic = topic.to_string();
    Ok(tokio::spawn(async move {
        let throttle = Throttle::new(std::time::Duration::from_secs(5));
        let stream = sub.async_stream();
        pin_mut!(stream);
        loop {
            tokio::select! {
                _ = stop.wait() => break,
                m = stream.next() => match m {
                    Some(Ok((msg, _info))) => {
                        let stamp = msg.stamp().and_then(mcap_nanos);
                        let log_time = log_time(&clock, stamp);
                        let data = match cdr::to_vec(&msg) {
                            Ok(d) => d,
                            Err(e) => {
                                warn_throttled!(throttle, &topic, "{topic}: {e}");
                                continue;
                            }
                        };
                        let s = Sample { channel, log_time, publish_time: stamp.unwrap_or(log_time), data };
                        if tx.send(s).is_err() {
                            // The writer thread is gone (write error): stop recording.
                            stop.trigger();
                            break;
                        }
                    }
                    Some(Err(e)) => warn_throttled!(throttle, &topic, "{topic}: {e}"),
                    None => break,
                },
            }
        }
    }))
}

fn main() -> ExitCode {
    run_node_with_args::<RecorderParams, Cli, _, _, anyhow::Error>(
        NODE,
        |mut rt, Cli { out }| async move {
            let topics = with_stamped_cmd_vel(rt.params().stamped_cmd_vel);
            let mut names = Vec::with_capacity(topics.len());
            for s in &topics {
                names.push((rt.names().resolve(s.name)?, s.ros_type));
            }
            let file = std::fs::File::create(&out)
                .with_context(|| format!("cannot create {}", out.display()))?;
            let mut rec = McapRecorder::with_channels(
                BufWriter::new(file),
                names.iter().map(|(n, t)| (n.as_str(), *t)),
            )?;
            let (tx, rx) = mpsc::channel::<Sample>();
            let channels: Vec<ChannelId> =
                names.iter().filter_map(|(n, _)| rec.channel(n)).collect();
            let mut tasks = Vec::new();
            for ((spec, (name, _)), ch) in topics.iter().zip(&names).zip(channels) {
                let tx = tx.clone();
                let r = match spec.ros_type {
                    "sensor_msgs/msg/LaserScan" => {
                        record::<LaserScan, _>(&mut rt, name, spec.qos, ch, tx)
                    }
                    "sensor_msgs/msg/PointCloud2" => {
                        record::<PointCloud2, _>(&mut rt, name, spec.qos, ch, tx)
                    }
                    "nav_msgs/msg/Odometry" => {
                        record::<Odometry, _>(&mut rt, name, spec.qos, ch, tx)
                    }
                    "nav_msgs/msg/OccupancyGrid" => {
                        record::<OccupancyGrid, _>(&mut rt, name, spec.qos, ch, tx)
                    }
                    "nav_msgs/msg/Path" => record::<Path, _>(&mut rt, name, spec.qos, ch, tx),
                    "tf2_msgs/msg/TFMessage" => {
                        record::<TFMessage, _>(&mut rt, name, spec.qos, ch, tx)
                    }
                    "rosgraph_msgs/msg/Clock" => {
                        record::<ClockMsg, _>(&mut rt, name, spec.qos, ch, tx)
                    }
                    "geometry_msgs/msg/Twist" => {
                        record::<Twist, _>(&mut rt, name, spec.qos, ch, tx)
                    }
                    "geometry_msgs/msg/TwistStamped" => {
                        record::<TwistStamped, _>(&mut rt, name, spec.qos, ch, tx)
                    }
                    "geometry_msgs/msg/PoseStamped" => {
                        record::<PoseStamped, _>(&mut rt, name, spec.qos, ch, tx)
                    }
                    "folla_msgs/msg/ObstacleArray" => {
                        record::<ObstacleArray, _>(&mut rt, name, spec.qos, ch, tx)
                    }
                    "visualization_msgs/msg/MarkerArray" => {
                        record::<MarkerArray, _>(&mut rt, name, spec.qos, ch, tx)
                    }
                    "rcl_interfaces/msg/Log" => record::<Log, _>(&mut rt, name, spec.qos, ch, tx),
                    "folla_msgs/msg/InputRecord" => {
                        record::<InputRecord, _>(&mut rt, name, spec.qos, ch, tx)
                    }
                    "diagnostic_msgs/msg/DiagnosticArray" => {
                        record::<DiagnosticArray, _>(&mut rt, name, spec.qos, ch, tx)
                    }
                    "action_msgs/msg/GoalStatusArray" => {
                        record::<GoalStatusArray, _>(&mut rt, name, spec.qos, ch, tx)
                    }
                    other => bail!("no subscriber for type {other}"),
                };
                match r {
                    Ok(task) => tasks.push(task),
                    // One topic that cannot be subscribed must not lose the others.
                    Err(e) => tracing::warn!("not recording {name}: {e}"),
                }
            }
            drop(tx);
            // The writer thread: owns the file; ends when every sender is gone.
            let writer = std::thread::spawn(move || {
                for s in rx {
                    rec.write(s.channel, s.log_time, s.publish_time, &s.data)?;
                }
                rec.finish()
            });
            tracing::info!(file = %out.display(), topics = tasks.len(), "recording");
            println!("RECORDING {} topics to {}", tasks.len(), out.display());
            rt.shutdown().wait().await;
            for t in tasks {
                let _ = t.await;
            }
            let counts = tokio::task::spawn_blocking(move || writer.join())
                .await
                .context("writer thread")?
                .map_err(|_| anyhow::anyhow!("the writer thread panicked"))?
                .with_context(|| format!("writing {}", out.display()))?;
            for (topic, n, _) in &counts.topics {
                println!("RECORDED {topic} {n}");
            }
            println!("WROTE {} messages to {}", counts.total(), out.display());
            tracing::info!(messages = counts.total(), file = %out.display(), "recording finished");
            Ok(())
        },
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(a: &[&str]) -> Result<Cli, clap::Error> {
        <Cli as clap::Parser>::try_parse_from(
            std::iter::once("folla_record").chain(a.iter().copied()),
        )
    }

    #[test]
    fn out_is_required_and_alone() {
        assert_eq!(
            parse(&["--out", "a.mcap"]).unwrap().out,
            PathBuf::from("a.mcap")
        );
        assert_eq!(
            parse(&["--out=b.mcap"]).unwrap().out,
            PathBuf::from("b.mcap")
        );
        assert_eq!(
            parse(&["-o", "c.mcap"]).unwrap().out,
            PathBuf::from("c.mcap")
        );
        // As before clap: the last --out wins.
        assert_eq!(
            parse(&["-o", "a", "--out", "d"]).unwrap().out,
            PathBuf::from("d")
        );
        assert_eq!(parse(&["-h"]).unwrap_err().exit_code(), 0);
        for bad in [&[][..], &["--out"], &["--out="], &["--out", "a", "extra"]] {
            assert_eq!(parse(bad).unwrap_err().exit_code(), 2, "{bad:?}");
        }
    }

    #[test]
    fn latched_topics_get_a_transient_local_reliable_reader() {
        let q = profile(QosKind::Latched);
        assert_eq!(q.durability, Durability::TransientLocal);
        assert!(matches!(q.reliability, Reliability::Reliable { .. }));
        let q = profile(QosKind::BestEffort);
        assert!(matches!(q.reliability, Reliability::BestEffort));
        assert_eq!(q.durability, Durability::Volatile);
    }
}
