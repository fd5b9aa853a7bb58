//! Each node's parameters for a run, merged exactly as the nodes merge theirs:
//! `Default` ← `params/<node_name>.yaml` ← the scenario's `parameters: {node: {...}}` section.

use anyhow::Context as _;
use folla_controller::ControllerParams;
use folla_perception::PerceptionParams;
use folla_planner::PlannerParams;
use folla_ros::{merge_parameters, Origin, ParamDoc, ParamOverride};
use folla_safety::MonitorParams;
use folla_sim::{scenario::Scenario, SimParams};
use folla_types::NodeParameters;
use std::path::Path;

/// Node names (docs/interfaces.md, "Nodes") and their parameter files under `params/`.
pub const SIM_NODE: (&str, &str) = ("wheelchair_sim", "wheelchair_sim.yaml");
pub const PERCEPTION_NODE: (&str, &str) = ("perception", "perception.yaml");
pub const PLANNER_NODE: (&str, &str) = ("global_planner", "global_planner.yaml");
pub const CONTROLLER_NODE: (&str, &str) = ("mpc_controller", "mpc_controller.yaml");
pub const MONITOR_NODE: (&str, &str) = ("collision_monitor", "collision_monitor.yaml");

/// The nodes' parameters for one run.
#[derive(Debug, Clone)]
pub struct RunParams {
    pub sim: SimParams,
    pub perception: PerceptionParams,
    pub planner: PlannerParams,
    pub controller: ControllerParams,
    /// The collision monitor's, or `None` to run without it (the controller's command goes
    /// straight to the base).
    pub collision_monitor: Option<MonitorParams>,
}

impl RunParams {
    /// Merges `params_dir/<node>.yaml` (when present) and the scenario's overrides.
    pub fn load(params_dir: &Path, scenario: &Scenario, origin: &str) -> anyhow::Result<Self> {
        Ok(Self {
            sim: load(SIM_NODE, params_dir, scenario, origin)?,
            perception: load(PERCEPTION_NODE, params_dir, scenario, origin)?,
            planner: load(PLANNER_NODE, params_dir, scenario, origin)?,
            controller: load(CONTROLLER_NODE, params_dir, scenario, origin)?,
            collision_monitor: Some(load(MONITOR_NODE, params_dir, scenario, origin)?),
        })
    }

    /// The same parameters, with or without the collision monitor.
    pub fn with_collision_monitor(mut self, on: bool) -> Self {
        if !on {
            self.collision_monitor = None;
        }
        self
    }
}

/// One node's parameters. `origin` names the scenario in errors.
pub fn load<P: NodeParameters>(
    (node, file): (&str, &str),
    params_dir: &Path,
    scenario: &Scenario,
    origin: &str,
) -> anyhow::Result<P> {
    let path = params_dir.join(file);
    let docs = if path.exists() {
        vec![ParamDoc::read(&path)?]
    } else {
        Vec::new()
    };
    let overrides: Vec<ParamOverride> = scenario
        .parameters
        .get(node)
        .into_iter()
        .flatten()
        .map(|(name, value)| ParamOverride {
            name: name.clone(),
            value: value.clone(),
            origin: Origin::Other(format!("{origin}: parameters.{node}.{name}")),
        })
        .collect();
    let loaded = merge_parameters::<P>(&format!("/{node}"), &docs, &overrides)
        .with_context(|| format!("parameters of /{node}"))?;
    Ok(loaded.params)
}
