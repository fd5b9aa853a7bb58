//! `folla_sim` (node `/wheelchair_sim`): the simulated driver — wheelchair, two TiM561 lidars,
//! walls and pedestrians — speaking the contract's topics, frames and QoS.
//!
//! ```text
//! folla_sim SCENARIO.yaml [--rate X] [--report FILE] [--record FILE] [--ros-args ...]
//! ```
//! - `SCENARIO.yaml`: a scenario file (CONTRACT.md); an invalid one exits with code 2 and a
//!   message naming file, line, field and reason.
//! - `--rate X`: simulated seconds per wall second (default 1, real time).
//! - `--report FILE`: where the run record goes when the run ends (goal reached, duration
//!   elapsed, SIGINT/SIGTERM); default `report.json`.
//! - `--record FILE`: also write the ground-truth time series (every sample of the run
//!   record: pose of C, point P, command, wheel speeds, pedestrians) as JSON, for plots.
//!
//! Publishes `/odom`, `/tf` (odom → base_link), `/tf_static` (base_link → laser_front,
//! laser_rear, map → odom), `/clock`, `/map`, `/scan_front`, `/scan_rear`, `/cloud` and
//! `/sim/pedestrians`; subscribes `/cmd_vel` (NaN/inf commands are ignored with a warning).
//! Stamps are simulated time from 0 s, also on `/clock`: nodes run with `use_sim_time:=true`.

mod convert;

use anyhow::Context as _;
use folla_msgs::folla_msgs::ObstacleArray;
use folla_msgs::geometry_msgs::Twist;
use folla_msgs::nav_msgs::{OccupancyGrid, Odometry};
use folla_msgs::rosgraph_msgs::Clock;
use folla_msgs::sensor_msgs::{LaserScan, PointCloud2};
use folla_msgs::tf2_msgs::TFMessage;
use folla_ros::{logging, qos, warn_throttled, NodeRuntime, NodeSetup, Throttle};
use folla_sim::{CommandOutcome, Scenario, SimOutput, SimParams, Simulation};
use futures::StreamExt;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::{Duration, Instant};

const NODE: &str = "wheelchair_sim";

/// The binary's own arguments.
#[derive(Debug)]
struct Cli {
    scenario: PathBuf,
    rate: f64,
    report: PathBuf,
    record: Option<PathBuf>,
}

fn parse_cli(args: &[String]) -> Result<Cli, String> {
    let mut scenario = None;
    let mut rate = 1.0;
    let mut report = PathBuf::from("report.json");
    let mut record = None;
    let mut it = args.iter();
    while let Some(a) = it.next() {
        match a.as_str() {
            "--rate" => {
                let v = it.next().ok_or("--rate needs a value")?;
                rate = v
                    .parse::<f64>()
                    .ok()
                    .filter(|r| r.is_finite() && *r > 0.0)
                    .ok_or(format!("--rate {v}: must be a number > 0"))?;
            }
            "--report" => report = PathBuf::from(it.next().ok_or("--report needs a file")?),
            "--record" => record = Some(PathBuf::from(it.next().ok_or("--record needs a file")?)),
            "-h" | "--help" => {
                return Err("usage: folla_sim SCENARIO.yaml [--rate X] [--report FILE] \
                            [--record FILE] [--ros-args ...]"
                    .into())
            }
            s if s.starts_with('-') => return Err(format!("unknown option {s}")),
            s => {
                if scenario.replace(PathBuf::from(s)).is_some() {
                    return Err("only one scenario file".into());
                }
            }
        }
    }
    Ok(Cli {
        scenario: scenario.ok_or("missing SCENARIO.yaml")?,
        rate,
        report,
        record,
    })
}

fn main() -> ExitCode {
    let setup = match NodeSetup::<SimParams>::from_args(NODE, std::env::args().skip(1)) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("{NODE}: {e}");
            return ExitCode::from(e.exit_code());
        }
    };
    logging::init_logging(setup.args.ros.log_level.as_deref());
    let cli = match parse_cli(&setup.user_args) {
        Ok(c) => c,
        Err(e) => {
            eprintln!("{NODE}: {e}");
            return ExitCode::from(2);
        }
    };
    let scenario = match Scenario::load(&cli.scenario) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("{NODE}: {e}");
            return ExitCode::from(2);
        }
    };
    // The scenario's `parameters: {wheelchair_sim: {...}}` apply on top of the node's.
    let params = match scenario.parameters.get(NODE) {
        Some(o) => match setup.params.params.with_overrides(o) {
            Ok(p) => p,
            Err(e) => {
                eprintln!("{NODE}: {}: parameters.{NODE}: {e}", cli.scenario.display());
                return ExitCode::from(2);
            }
        },
        None => setup.params.params.clone(),
    };
    let sim = match Simulation::new(&scenario, params) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("{NODE}: {e}");
            return ExitCode::from(2);
        }
    };
    let rt = match tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()
    {
        Ok(rt) => rt,
        Err(e) => {
            eprintln!("{NODE}: cannot start tokio: {e}");
            return ExitCode::from(1);
        }
    };
    let code = rt.block_on(async move {
        let node = match NodeRuntime::start(setup) {
            Ok(n) => n,
            Err(e) => {
                eprintln!("{NODE}: {e}");
                return ExitCode::from(e.exit_code());
            }
        };
        match run(node, sim, &cli).await {
            Ok(()) => ExitCode::SUCCESS,
            Err(e) => {
                tracing::error!("{e:#}");
                ExitCode::from(1)
            }
        }
    });
    rt.shutdown_timeout(Duration::from_millis(200));
    code
}

async fn run(mut rt: NodeRuntime<SimParams>, mut sim: Simulation, cli: &Cli) -> anyhow::Result<()> {
    // QoS as CONTRACT.md "Topics" says; each preset's reason is documented in folla_ros::qos.
    let odom_pub = rt.publisher::<Odometry>("/odom", qos::odom())?;
    let tf_pub = rt.publisher::<TFMessage>("/tf", qos::tf())?;
    let tf_static_pub = rt.publisher::<TFMessage>("/tf_static", qos::tf_static())?;
    let clock_pub = rt.publisher::<Clock>("/clock", qos::clock())?;
    let map_pub = rt.publisher::<OccupancyGrid>("/map", qos::latched())?;
    let front_pub = rt.publisher::<LaserScan>("/scan_front", qos::sensor_publisher())?;
    let rear_pub = rt.publisher::<LaserScan>("/scan_rear", qos::sensor_publisher())?;
    let cloud_pub = rt.publisher::<PointCloud2>("/cloud", qos::sensor_publisher())?;
    let peds_pub = rt.publisher::<ObstacleArray>("/sim/pedestrians", qos::command())?;
    let cmd_sub = rt.subscription::<Twist>("/cmd_vel", qos::command_subscriber())?;

    tf_static_pub
        .publish(convert::static_tf(0.0, &sim.static_transforms()))
        .map_err(|e| anyhow::anyhow!("/tf_static: {e:?}"))?;
    map_pub
        .publish(convert::map(0.0, sim.map()))
        .map_err(|e| anyhow::anyhow!("/map: {e:?}"))?;
    tracing::info!(
        scenario = sim.scenario_name(),
        rate = cli.rate,
        "simulation started"
    );

    let mounts: Vec<_> = sim.lidars().iter().map(|l| l.mount).collect();
    let stop = rt.shutdown();
    let throttle = Throttle::new(Duration::from_secs(2));
    let start = Instant::now();
    let sim_now = |start: Instant| start.elapsed().as_secs_f64() * cli.rate;
    // Wall-clock tick: simulated time advances in steps of at most one odometry period.
    let tick = Duration::from_secs_f64((1.0 / sim.params().odom_rate_hz / cli.rate).max(0.002));
    let mut interval = tokio::time::interval(tick);
    interval.set_missed_tick_behavior(tokio::time::MissedTickBehavior::Skip);
    let cmds = cmd_sub.async_stream();
    futures::pin_mut!(cmds);
    let mut scans_pending: Vec<folla_sim::LaserScan> = Vec::new();
    loop {
        tokio::select! {
            _ = stop.wait() => {
                sim.stop(sim_now(start));
                tracing::info!("stopped by signal");
                break;
            }
            msg = cmds.next() => match msg {
                Some(Ok((twist, _))) => {
                    let t = sim.time();
                    match sim.set_command(t, convert::twist_in(&twist)) {
                        CommandOutcome::RejectedNonFinite => {
                            warn_throttled!(throttle, "cmd_nan",
                                "/cmd_vel ignored: non-finite value (linear.x {}, angular.z {})",
                                twist.linear.x, twist.angular.z);
                        }
                        CommandOutcome::Saturated { factor, .. } => {
                            warn_throttled!(throttle, "cmd_sat",
                                "/cmd_vel exceeds the wheel limit: scaled by {factor:.3}");
                        }
                        CommandOutcome::Accepted => {}
                    }
                }
                Some(Err(e)) => tracing::warn!("/cmd_vel: {e}"),
                None => break,
            },
            _ = interval.tick() => {
                let outputs = sim.advance_to(sim_now(start));
                let mut ended = false;
                for o in outputs {
                    match o {
                        SimOutput::Odometry(od) => {
                            publish(&odom_pub, convert::odometry(&od), "/odom");
                            publish(&tf_pub, convert::odom_tf(&od), "/tf");
                        }
                        SimOutput::Scan(s) => {
                            let msg = convert::scan(&s);
                            if s.frame_id == "laser_front" {
                                publish(&front_pub, msg, "/scan_front");
                            } else {
                                publish(&rear_pub, msg, "/scan_rear");
                            }
                            scans_pending.push(s);
                            if scans_pending.len() == 2 {
                                let pair: Vec<_> =
                                    mounts.iter().copied().zip(scans_pending.iter()).collect();
                                publish(&cloud_pub, convert::cloud(pair[0].1.stamp, &pair), "/cloud");
                                scans_pending.clear();
                            }
                        }
                        SimOutput::Pedestrians { stamp, obstacles } => {
                            publish(&peds_pub, convert::pedestrians(stamp, &obstacles), "/sim/pedestrians");
                        }
                        SimOutput::Ended { stamp, reason } => {
                            tracing::info!(t = stamp, ?reason, "run ended");
                            ended = true;
                        }
                    }
                }
                publish(&clock_pub, Clock { clock: convert::stamp(sim.time()) }, "/clock");
                if ended {
                    break;
                }
            }
        }
    }
    let report = sim.report();
    report
        .write_json(&cli.report)
        .with_context(|| format!("writing {}", cli.report.display()))?;
    tracing::info!(
        file = %cli.report.display(),
        reached_goal = report.reached_goal,
        collisions = report.collisions,
        "run record written"
    );
    if let Some(path) = &cli.record {
        let text = serde_json::to_string(sim.record().samples())?;
        std::fs::write(path, text).with_context(|| format!("writing {}", path.display()))?;
        tracing::info!(file = %path.display(), "ground-truth samples written");
    }
    Ok(())
}

fn publish<M: serde::Serialize + std::fmt::Debug>(
    p: &ros2_client::Publisher<M>,
    msg: M,
    topic: &str,
) {
    if let Err(e) = p.publish(msg) {
        tracing::warn!("{topic}: publish failed: {e:?}");
    }
}
