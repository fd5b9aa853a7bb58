//! Test node for the runtime's DDS-facing parts. Start it with `-p use_sim_time:=true` next to
//! a `/clock` writer and a `/tf_static` publisher. It
//! 1. waits (≤ 15 s) for simulated time from `/clock` and prints `SIMTIME <s>`;
//! 2. waits for the tf listener to chain `laser_rear ← base_link → laser_front` (from
//!    `/tf_static`) and prints `TF <x> <y> <yaw>` of `laser_rear_T_laser_front`;
//! 3. logs `PROBE_LOG sim time <s>` through `tracing` (so it must reach `/rosout`);
//! 4. one second later sends itself SIGTERM, and on the shutdown signal prints `STOPPED` and
//!    leaves (exit 0), so peers can watch it leave the DDS graph.

use std::time::{Duration, Instant};

use anyhow::bail;
use folla_ros::{run_node_with_args, LookupTime};
use folla_system_tests::TestParams;

/// Test node for the runtime's DDS parts: sim time, tf listener, /rosout, clean leave.
#[derive(clap::Parser)]
#[command(version)]
struct Cli {}

fn main() -> std::process::ExitCode {
    run_node_with_args::<TestParams, Cli, _, _, anyhow::Error>(
        "runtime_probe",
        |mut rt, Cli {}| async move {
            let clock = rt.clock();
            let tf = rt.tf_listener()?;
            let start = Instant::now();
            while !clock.has_time() {
                if start.elapsed() > Duration::from_secs(15) {
                    bail!(
                        "no /clock within 15 s (use_sim_time={})",
                        clock.use_sim_time()
                    );
                }
                tokio::time::sleep(Duration::from_millis(20)).await;
            }
            let t = clock.now_secs();
            println!("SIMTIME {t}");
            let pose = loop {
                let r = tf
                    .lock()
                    .map_err(|_| anyhow::anyhow!("tf buffer poisoned"))?
                    .lookup_pose2("laser_rear", "laser_front", LookupTime::Latest);
                match r {
                    Ok(p) => break p,
                    Err(e) if start.elapsed() > Duration::from_secs(15) => bail!("tf: {e}"),
                    Err(_) => tokio::time::sleep(Duration::from_millis(20)).await,
                }
            };
            println!("TF {} {} {}", pose.x, pose.y, pose.yaw);
            tracing::info!("PROBE_LOG sim time {t}");
            tokio::time::sleep(Duration::from_secs(1)).await;
            let pid = std::process::id().to_string();
            std::process::Command::new("kill")
                .args(["-TERM", &pid])
                .status()?;
            let stop = rt.shutdown();
            tokio::select! {
                _ = stop.wait() => println!("STOPPED"),
                _ = tokio::time::sleep(Duration::from_secs(10)) => bail!("SIGTERM did not stop the node"),
            }
            Ok(())
        },
    )
}
