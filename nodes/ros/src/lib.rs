//! ROS 2 plumbing shared by folla's node binaries (the only crate besides the binaries that
//! touches DDS, through ros2-client).
//!
//! - [`args`]: the `--ros-args` subset of docs/interfaces.md; [`names`]: name expansion and
//!   remapping.
//! - [`params`]: ROS 2 YAML parameter files + `-p` into a typed
//!   [`folla_types::NodeParameters`] struct, with errors naming file, node, parameter and
//!   reason; no DDS ([`merge_parameters`] is what the headless runner calls).
//!   [`param_server`] serves the values (read-only) to `ros2 param`.
//! - [`qos`]: the QoS presets of docs/interfaces.md.
//! - [`convert`]: message ⇄ library type, one module per message, both directions.
//! - [`core`]: what every sans-IO node core shares (log events, a throttle on the node clock);
//!   [`input_record`]: a node's inputs as records on `~/inputs`, for replay.
//! - [`Clock`]: wall or `/clock` time; [`tf`]: the tf buffer (pure) and its listener.
//! - [`logging`]: `tracing` to stderr and `/rosout`, [`Throttle`]/[`warn_throttled!`].
//! - [`Shutdown`]: SIGINT/SIGTERM → one cancellation signal.
//! - [`security`]: the SROS2 variables (`ROS_SECURITY_*`) → the enclave the context uses.
//! - [`NodeRuntime`] / [`run_node`]: the fixed start-up order, so each `main.rs` stays thin.
//!
//! Feature `dds` (default) brings in ros2-client and everything that talks to DDS (runtime,
//! QoS, logging to `/rosout`, parameter services, signals). Without it (`default-features =
//! false`) the crate is the pure part only: args, names, parameter merge, tf buffer, clock
//! state, throttle — what the headless runner needs.
//!
//! ```no_run
//! # #[cfg(feature = "dds")] {
//! use folla_msgs::sensor_msgs::LaserScan;
//! use folla_ros::{qos, run_node};
//! # #[derive(Clone, Default, serde::Serialize, serde::Deserialize)]
//! # #[serde(deny_unknown_fields, default)]
//! # struct PerceptionParams { cluster_tolerance: f64 }
//! # impl folla_types::NodeParameters for PerceptionParams {
//! #     fn validate(&self) -> Result<(), folla_types::ParamError> {
//! #         folla_types::check_positive("cluster_tolerance", self.cluster_tolerance)
//! #     }
//! # }
//!
//! fn main() -> std::process::ExitCode {
//!     // args → params (exit 2 on error) → context → node → topics → loop → clean drop
//!     run_node::<PerceptionParams, _, _, anyhow::Error>("perception", |mut rt| async move {
//!         let tol = rt.params().cluster_tolerance;
//!         let scans = rt.subscription::<LaserScan>("/scan_front", qos::sensor_subscriber())?;
//!         let tf = rt.tf_listener()?;
//!         let stop = rt.shutdown();
//!         let stream = scans.async_stream();
//!         futures::pin_mut!(stream);
//!         loop {
//!             tokio::select! {
//!                 _ = stop.wait() => break,
//!                 Some(msg) = futures::StreamExt::next(&mut stream) => {
//!                     let Ok((scan, _)) = msg else { continue };
//!                     let t = folla_ros::tf::LookupTime::At(scan.header.stamp.as_nanos());
//!                     let pose = tf.lock().ok().map(|b| b.lookup_pose2("map", &scan.header.frame_id, t));
//!                     tracing::debug!(?pose, tol, n = scan.ranges.len(), "scan");
//!                 }
//!             }
//!         }
//!         Ok(())
//!     })
//! }
//! # }
//! ```

#[cfg(feature = "dds")]
pub mod action;
pub mod args;
pub mod cli;
pub mod clock;
pub mod convert;
pub mod core;
#[cfg(feature = "dds")]
pub mod driver;
pub mod input_record;
#[cfg(feature = "dds")]
pub mod logging;
pub mod names;
#[cfg(feature = "dds")]
pub mod param_server;
pub mod params;
#[cfg(feature = "dds")]
pub mod qos;
#[cfg(feature = "dds")]
mod runtime;
pub mod security;
#[cfg(feature = "dds")]
pub mod shutdown;
pub mod tf;
mod throttle;

#[cfg(feature = "dds")]
pub use action::{ActionClient, ActionServer};
pub use args::{parse_args, ParsedArgs, RosArgs};
pub use clock::Clock;
#[cfg(feature = "dds")]
pub use logging::init_logging;
pub use names::NameResolver;
pub use params::{
    load_parameters, merge_parameters, LoadedParams, Origin, ParamDoc, ParamLoadError,
    ParamOverride,
};
#[cfg(feature = "dds")]
pub use runtime::{
    context_from_env, domain_id_from_env, parse_domain_id, run_node, run_node_with_args, run_setup,
    NodeRuntime, NodeSetup, RosError, ServiceClient, ServiceServer, Wire,
};
#[cfg(feature = "dds")]
pub use shutdown::Shutdown;
pub use tf::{LookupTime, TfBuffer, TfError};
pub use throttle::Throttle;

/// Re-exported so node binaries name the same ros2-client as this crate.
#[cfg(feature = "dds")]
pub use ros2_client;
