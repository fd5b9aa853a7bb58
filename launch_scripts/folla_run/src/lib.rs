//! # folla_run — runs folla on scenarios
//!
//! - [`headless`]: the simulator and the perception, planner and controller cores stepped in
//!   lockstep in one process, deterministic for a seed (`run_scenario --headless`,
//!   `evaluate`).
//! - [`dds`]: every node its own process over DDS (`run_scenario` without `--headless`),
//!   with the recorder, the goal at 1 s, a progress line and fault injection.
//! - [`node_params`]: every node's parameters merged as the nodes merge them.
//! - [`log`]: what a run leaves behind; [`report`] writes report.json and the plots.
//! - [`evaluate`]: many scenarios and the two baselines, summary.json and a table.
//! - [`soak`]: one long headless run, a new goal each time one is reached, with memory and
//!   output checks.
//! - [`nonfinite`]: the check that no core publishes a NaN or an infinity.
//! - [`cli`]: the `folla_run` command line.
//!
//! ```no_run
//! use folla_run::{headless, node_params::RunParams};
//! use folla_sim::scenario::Scenario;
//! let scenario = Scenario::load("scenarios/thesis_sim1.yaml".as_ref()).unwrap();
//! let params = RunParams::load("params".as_ref(), &scenario, "thesis_sim1").unwrap();
//! let log = headless::run(&scenario, &params, headless::Variant::Full).unwrap();
//! println!("{:?}", log.report);
//! ```

pub mod cli;
pub mod dds;
pub mod evaluate;
pub mod headless;
pub mod log;
pub mod node_params;
pub mod nonfinite;
pub mod plots;
pub mod replay;
pub mod report;
pub mod soak;
