//! Test node: starts like every folla node (args → params → DDS node) with
//! [`folla_system_tests::TestParams`], prints `PARAMS {json}` (the merged values,
//! `use_sim_time` and the node's name), then stays up for `SECS` seconds (first user
//! argument, default 0) so parameter clients can query it.

use std::time::Duration;

use anyhow::Context as _;
use folla_ros::run_node;
use folla_system_tests::TestParams;

fn main() -> std::process::ExitCode {
    run_node::<TestParams, _, _, anyhow::Error>("probe", |rt| async move {
        let secs: f64 = match rt.user_args().first() {
            Some(s) => s.parse().context("SECS must be a number")?,
            None => 0.0,
        };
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
