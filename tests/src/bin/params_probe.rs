//! Test node: starts like every folla node (args → params → DDS node) with
//! [`folla_system_tests::TestParams`], prints `PARAMS {json}` (the merged values,
//! `use_sim_time` and the node's name), then stays up for `SECS` seconds (first user
//! argument, default 0) so parameter clients can query it.

use std::time::Duration;

use folla_ros::run_node_with_args;
use folla_system_tests::TestParams;

/// Test node: prints its merged parameters as `PARAMS {json}`, then stays up SECS seconds.
#[derive(clap::Parser)]
#[command(version)]
struct Cli {
    /// How long to stay up after printing, s.
    #[arg(default_value_t = 0.0)]
    secs: f64,
}

fn main() -> std::process::ExitCode {
    run_node_with_args::<TestParams, Cli, _, _, anyhow::Error>("probe", |rt, cli| async move {
        let secs = cli.secs;
        println!(
            "PARAMS {}",
            serde_json::json!({
                "params": rt.params(),
                "use_sim_time": rt.use_sim_time(),
                "node": rt.names().fully_qualified_node_name(),
            })
        );
        let stop = rt.shutdown();
        tokio::select! {
            _ = stop.wait() => {}
            _ = tokio::time::sleep(Duration::from_secs_f64(secs)) => {}
        }
        Ok(())
    })
}
