//! `folla_sim` (node `/wheelchair_sim`): the simulated driver — wheelchair, two TiM561 lidars,
//! walls and pedestrians — on the topics, frames and QoS of docs/interfaces.md.
//!
//! ```text
//! folla_sim SCENARIO.yaml [--rate X] [--report FILE] [--record FILE] [--ros-args ...]
//! ```
//! The options are [`Cli`]'s (`folla_sim --help`); the scenario file is docs/interfaces.md's
//! "Scenario file". `--record` writes every sample of the run record (pose of C, point P,
//! command, wheel speeds, pedestrians) as JSON, for plots.
//!
//! Publishes `/odom`, `/tf` (odom → base_link), `/tf_static` (base_link → laser_front,
//! laser_rear, map → odom), `/clock`, `/map`, `/scan_front`, `/scan_rear`, `/cloud` and
//! `/sim/pedestrians`; subscribes `/cmd_vel` (Twist, or TwistStamped with `stamped_cmd_vel`).
//! Stamps are simulated time from 0 s, also on `/clock`: nodes run with `use_sim_time:=true`.
//! The behaviour is [`folla_sim::SimNode`]'s: this file only maps `/cmd_vel` and a wall-clock
//! timer onto it, publishes what it returns and writes the report files.

use anyhow::Context as _;
use folla_msgs::folla_msgs::ObstacleArray;
use folla_msgs::geometry_msgs::{Twist, TwistStamped};
use folla_msgs::nav_msgs::{OccupancyGrid, Odometry};
use folla_msgs::rosgraph_msgs::Clock;
use folla_msgs::sensor_msgs::{LaserScan, PointCloud2};
use folla_msgs::tf2_msgs::TFMessage;
use folla_msgs::Time;
use folla_ros::driver::Received;
use folla_ros::ros2_client::Publisher;
use folla_ros::{logging, qos, run_setup, NodeRuntime, NodeSetup};
use folla_sim::node::{SCAN_FRONT, SCAN_REAR};
use folla_sim::{RunReport, Scenario, SimInput, SimNode, SimOutput, SimParams};
use futures::StreamExt;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::{Duration, Instant};

const NODE: &str = "wheelchair_sim";

/// The simulated driver of folla (node /wheelchair_sim): wheelchair, lidars, walls, people.
///
/// Publishes /odom, /tf, /tf_static, /clock, /map, /scan_front, /scan_rear, /cloud and
/// /sim/pedestrians; subscribes /cmd_vel (Twist, or TwistStamped with `stamped_cmd_vel`).
/// Stamps are simulated time from 0 s, also on /clock: run the nodes with
/// `-p use_sim_time:=true`. The run ends when the goal is reached, the scenario's duration has
/// elapsed or on SIGINT/SIGTERM; then the run record is written.
#[derive(Debug, clap::Parser)]
#[command(version, args_override_self = true)]
struct Cli {
    /// The scenario file; an invalid one exits with code 2 naming file, line, field and
    /// reason.
    #[arg(value_name = "SCENARIO.yaml")]
    scenario: PathBuf,
    /// Simulated seconds per wall second (1: real time).
    #[arg(long, value_name = "X", default_value_t = 1.0, value_parser = positive_rate)]
    rate: f64,
    /// Where the run record goes when the run ends.
    #[arg(long, value_name = "FILE", default_value = "report.json")]
    report: PathBuf,
    /// Also write the ground-truth time series (every sample of the run record) as JSON.
    #[arg(long, value_name = "FILE")]
    record: Option<PathBuf>,
}

fn positive_rate(s: &str) -> Result<f64, String> {
    s.parse::<f64>()
        .ok()
        .filter(|r| r.is_finite() && *r > 0.0)
        .ok_or_else(|| "must be a number > 0".into())
}

/// The scenario and the node core; `Err` is the message of an exit with code 2.
fn load(setup: &NodeSetup<SimParams>, cli: &Cli) -> Result<SimNode, String> {
    let scenario = Scenario::load(&cli.scenario).map_err(|e| e.to_string())?;
    // The scenario's `parameters: {wheelchair_sim: {...}}` apply on top of the node's.
    let params = match scenario.parameters.get(NODE) {
        Some(o) => setup
            .params
            .params
            .with_overrides(o)
            .map_err(|e| format!("{}: parameters.{NODE}: {e}", cli.scenario.display()))?,
        None => setup.params.params.clone(),
    };
    SimNode::new(&scenario, params).map_err(|e| e.to_string())
}

fn main() -> ExitCode {
    let (setup, cli) =
        match NodeSetup::<SimParams>::from_command_line::<Cli, _, _>(NODE, std::env::args()) {
            Ok(parsed) => parsed,
            Err(code) => return code,
        };
    // Logging before the scenario is loaded: the core may warn about it.
    logging::init_logging(setup.args.ros.log_level.as_deref());
    let core = match load(&setup, &cli) {
        Ok(core) => core,
        Err(e) => {
            eprintln!("{NODE}: {e}");
            return ExitCode::from(2);
        }
    };
    // `{:#}`: the whole anyhow context chain in the one error line.
    run_setup(setup, |node| async move {
        run(node, core, &cli).await.map_err(|e| format!("{e:#}"))
    })
}

/// One publisher per output topic.
struct Publishers {
    odom: Publisher<Odometry>,
    tf: Publisher<TFMessage>,
    tf_static: Publisher<TFMessage>,
    clock: Publisher<Clock>,
    map: Publisher<OccupancyGrid>,
    front: Publisher<LaserScan>,
    rear: Publisher<LaserScan>,
    cloud: Publisher<PointCloud2>,
    peds: Publisher<ObstacleArray>,
}

impl Publishers {
    /// QoS as docs/interfaces.md "Topics" says; each preset's reason is in folla_ros::qos.
    fn new(rt: &mut NodeRuntime<SimParams>) -> anyhow::Result<Self> {
        Ok(Self {
            odom: rt.publisher("/odom", qos::odom())?,
            tf: rt.publisher("/tf", qos::tf())?,
            tf_static: rt.publisher("/tf_static", qos::tf_static())?,
            clock: rt.publisher("/clock", qos::clock())?,
            map: rt.publisher("/map", qos::latched())?,
            front: rt.publisher(SCAN_FRONT, qos::sensor_publisher())?,
            rear: rt.publisher(SCAN_REAR, qos::sensor_publisher())?,
            cloud: rt.publisher("/cloud", qos::sensor_publisher())?,
            peds: rt.publisher("/sim/pedestrians", qos::command())?,
        })
    }

    /// Publishes a message output, logs a log output; `Err` names the topic that failed.
    fn publish(&self, out: SimOutput) -> Result<(), String> {
        fn send<M: serde::Serialize + std::fmt::Debug>(
            p: &Publisher<M>,
            m: M,
            topic: &str,
        ) -> Result<(), String> {
            p.publish(m).map_err(|e| format!("{topic}: {e:?}"))
        }
        match out {
            SimOutput::Odom(m) => send(&self.odom, *m, "/odom"),
            SimOutput::Tf(m) => send(&self.tf, m, "/tf"),
            SimOutput::TfStatic(m) => send(&self.tf_static, m, "/tf_static"),
            SimOutput::Clock(m) => send(&self.clock, m, "/clock"),
            SimOutput::Map(m) => send(&self.map, m, "/map"),
            SimOutput::Scan { topic, msg } if topic == SCAN_FRONT => send(&self.front, msg, topic),
            SimOutput::Scan { topic, msg } => send(&self.rear, msg, topic),
            SimOutput::Cloud(m) => send(&self.cloud, m, "/cloud"),
            SimOutput::Pedestrians(m) => send(&self.peds, m, "/sim/pedestrians"),
            SimOutput::Log(e) => {
                e.emit();
                Ok(())
            }
            SimOutput::Ended { .. } | SimOutput::Report(_) => Ok(()),
        }
    }
}

async fn run(mut rt: NodeRuntime<SimParams>, mut core: SimNode, cli: &Cli) -> anyhow::Result<()> {
    let pubs = Publishers::new(&mut rt)?;
    let mut cmds = if rt.params().stamped_cmd_vel {
        rt.input_stream::<TwistStamped, _>(
            "/cmd_vel",
            qos::command_subscriber(),
            SimInput::CmdVelStamped,
        )?
    } else {
        rt.input_stream::<Twist, _>("/cmd_vel", qos::command_subscriber(), SimInput::CmdVel)?
    };
    for out in core.start() {
        pubs.publish(out).map_err(|e| anyhow::anyhow!(e))?;
    }
    tracing::info!(rate = cli.rate, "simulated seconds per wall second");

    let stop = rt.shutdown();
    let start = Instant::now();
    // Wall-clock tick: simulated time advances in steps of at most one odometry period.
    let tick = Duration::from_secs_f64((1.0 / core.params().odom_rate_hz / cli.rate).max(0.002));
    let mut interval = tokio::time::interval(tick);
    interval.set_missed_tick_behavior(tokio::time::MissedTickBehavior::Skip);
    while !core.ended() {
        let input = tokio::select! {
            _ = stop.wait() => {
                tracing::info!("stopped by signal");
                break;
            }
            Some(r) = cmds.next() => match r {
                Received::Input(i) => i,
                Received::Error { topic, error } => {
                    tracing::warn!("{topic}: {error}");
                    continue;
                }
            },
            _ = interval.tick() => {
                SimInput::Advance(Time::from_seconds(start.elapsed().as_secs_f64() * cli.rate))
            }
        };
        publish_all(&pubs, core.handle(input));
    }
    for out in core.handle(SimInput::Shutdown) {
        match out {
            SimOutput::Report(report) => write_report(&report, &cli.report)?,
            other => publish_all(&pubs, vec![other]),
        }
    }
    if let Some(path) = &cli.record {
        let text = serde_json::to_string(core.record().samples())?;
        std::fs::write(path, text).with_context(|| format!("writing {}", path.display()))?;
        tracing::info!(file = %path.display(), "ground-truth samples written");
    }
    Ok(())
}

fn publish_all(pubs: &Publishers, outputs: Vec<SimOutput>) {
    for out in outputs {
        if let Err(e) = pubs.publish(out) {
            tracing::warn!("{e}: publish failed");
        }
    }
}

fn write_report(report: &RunReport, path: &std::path::Path) -> anyhow::Result<()> {
    report
        .write_json(path)
        .with_context(|| format!("writing {}", path.display()))?;
    tracing::info!(
        file = %path.display(),
        reached_goal = report.reached_goal,
        collisions = report.collisions,
        "run record written"
    );
    Ok(())
}
