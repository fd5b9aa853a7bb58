//! The command line of `folla_run`, the engine behind `launch_scripts/run_scenario`,
//! `evaluate` and `replay`. Its options are a published interface (scripts call them), so
//! they keep the names, defaults and repetition rules of the hand-written parser clap
//! replaced: repeated single-value options let the last one win, `--set`, `--fault` and
//! `--variant(s)` add up, and `--variant`/`--variants` are one option taking comma lists.

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand};
use folla_sim::scenario::Scenario;

use crate::dds::Fault;
use crate::headless::Variant;

/// Runs folla on scenarios: headless in lockstep, or every node its own process over DDS.
#[derive(Debug, Parser)]
#[command(
    name = "folla_run",
    version,
    args_override_self = true,
    subcommand_required = true,
    arg_required_else_help = true,
    after_help = "Without --headless every node is its own process over DDS: run it inside \
                  launch_scripts/netns.\nEnvironment: RUST_LOG (this process), FOLLA_NODE_LOG \
                  (RUST_LOG of the node processes)."
)]
pub struct Cli {
    /// What to run.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// One scenario: over DDS (every node its own process) or --headless.
    Scenario(ScenarioArgs),
    /// Many scenarios headless, each through the full system and the baselines.
    Evaluate(EvaluateArgs),
    /// A DDS run's recorded inputs through the node cores again; fails when an output differs.
    Replay(ReplayArgs),
    /// One long headless run: a new goal each time one is reached, memory and outputs checked.
    Soak(SoakArgs),
    /// Every node's default parameters, as JSON.
    Defaults,
}

/// Options of `scenario` and `evaluate` both.
#[derive(Debug, Clone, Args)]
pub struct Common {
    /// Where the results go.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// The folder of the nodes' parameter files (<node>.yaml).
    #[arg(long, value_name = "DIR", default_value = "params")]
    pub params_dir: PathBuf,
    /// A parameter override on top of params/<node>.yaml and the scenario's `parameters:`,
    /// the value read as YAML (e.g. mpc_controller.epsilon_max=0.5); repeatable.
    #[arg(long = "set", value_name = "NODE.NAME=VALUE", value_parser = parse_set)]
    pub sets: Vec<SetOverride>,
    /// Without the collision monitor: the controller's command goes straight to the base
    /// (for comparisons; never on a chair with a person in it).
    #[arg(long)]
    pub no_collision_monitor: bool,
}

/// `folla_run scenario`.
#[derive(Debug, Clone, Args)]
#[command(after_help = "NAME: full | mpc_straight_line | rrtx_no_pedestrian_constraints")]
pub struct ScenarioArgs {
    /// The scenario file, or one scenario of a random set as `evaluate` names it
    /// (`random:N:SEED#I`, its `origin` in summary.json).
    #[arg(value_name = "FILE")]
    pub file: String,
    #[command(flatten)]
    pub common: Common,
    /// The node cores in lockstep in one process, deterministic for the scenario's seed.
    #[arg(long)]
    pub headless: bool,
    /// Headless only: the baseline to run (default full); comma lists and repeats allowed,
    /// the first one runs.
    #[arg(long = "variant", visible_alias = "variants", value_name = "NAME",
          value_delimiter = ',', value_parser = parse_variant)]
    pub variants: Vec<Variant>,
    /// Over DDS only: where the node binaries are (default: next to folla_run).
    #[arg(long, value_name = "DIR")]
    pub bin_dir: Option<PathBuf>,
    /// Over DDS only: no run.mcap.
    #[arg(long)]
    pub no_record: bool,
    /// Over DDS only: no progress line.
    #[arg(long)]
    pub no_progress: bool,
    /// Over DDS only: SROS2 security on for every node (ROS_SECURITY_STRATEGY=Enforce), with a
    /// keystore made in OUT/keystore by launch_scripts/keystore.
    #[arg(long)]
    pub secure: bool,
    /// Over DDS only: kill NODE (perception, planner, controller) at sim time T and restart
    /// it at T2; repeatable.
    #[arg(long = "fault", value_name = "NODE@T[:T2]", value_parser = parse_fault)]
    pub faults: Vec<Fault>,
    /// Accepted and ignored, as before (a scenario is one job).
    #[arg(long, value_name = "N", hide = true)]
    pub jobs: Option<usize>,
}

/// `folla_run evaluate`.
#[derive(Debug, Clone, Args)]
#[command(
    after_help = "SPEC: a scenario file, a folder of them, or random:N:SEED.\n\
                        NAME: full | mpc_straight_line | rrtx_no_pedestrian_constraints"
)]
pub struct EvaluateArgs {
    /// The scenarios.
    #[arg(value_name = "SPEC", required = true)]
    pub specs: Vec<String>,
    #[command(flatten)]
    pub common: Common,
    /// Runs at a time.
    #[arg(long, value_name = "N", default_value_t = default_jobs())]
    pub jobs: usize,
    /// The variants to run (default: all three); comma lists and repeats allowed.
    #[arg(long = "variants", visible_alias = "variant", value_name = "A,B,...",
          value_delimiter = ',', value_parser = parse_variant)]
    pub variants: Vec<Variant>,
    /// Accepted and ignored, as before (evaluate is always headless).
    #[arg(long, hide = true)]
    pub headless: bool,
}

/// `folla_run soak`.
#[derive(Debug, Clone, Args)]
pub struct SoakArgs {
    #[command(flatten)]
    pub common: Common,
    /// Simulated time, s (7200: two hours).
    #[arg(long, value_name = "S", default_value_t = 7200.0)]
    pub duration: f64,
    /// Seed of the room's people, their goals and the chair's goals.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// People in the room (social force).
    #[arg(long, value_name = "N", default_value_t = 20)]
    pub people: usize,
    /// A goal not reached after this long is aborted, s.
    #[arg(long, value_name = "S", default_value_t = 120.0)]
    pub leg_timeout: f64,
    /// Memory and buffer sizes are sampled this often (simulated time), s.
    #[arg(long, value_name = "S", default_value_t = 10.0)]
    pub sample_period: f64,
}

/// `folla_run replay`.
#[derive(Debug, Clone, Args)]
pub struct ReplayArgs {
    /// The run.mcap a DDS run recorded.
    #[arg(value_name = "RUN.mcap")]
    pub file: String,
    /// Where replay.mcap and replay.json go.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
}

/// One `--set node.name=value`.
#[derive(Debug, Clone, PartialEq)]
pub struct SetOverride {
    /// The node's parameter section, e.g. `mpc_controller`.
    pub node: String,
    /// The parameter, nested names joined with `.`.
    pub name: String,
    /// The value, read as a YAML scalar (as `-p name:=value` is).
    pub value: serde_yaml_ng::Value,
}

/// `node.name=value`, the value read as a YAML scalar (as `-p name:=value` is).
pub fn parse_set(text: &str) -> Result<SetOverride, String> {
    let usage = || "--set takes node.name=value".to_string();
    let (key, value) = text.split_once('=').ok_or_else(usage)?;
    let (node, name) = key.split_once('.').ok_or_else(usage)?;
    Ok(SetOverride {
        node: node.to_string(),
        name: name.to_string(),
        value: folla_ros::params::parse_scalar(value),
    })
}

/// A variant's name; blanks around it (`--variants "full, mpc_straight_line"`) are ignored.
pub fn parse_variant(s: &str) -> Result<Variant, String> {
    Ok(match s.trim() {
        "full" => Variant::Full,
        "mpc_straight_line" => Variant::MpcStraightLine,
        "rrtx_no_pedestrian_constraints" => Variant::RrtxNoPedestrianConstraints,
        other => {
            return Err(format!(
                "unknown variant `{other}` (full | mpc_straight_line | \
                 rrtx_no_pedestrian_constraints)"
            ))
        }
    })
}

fn parse_fault(s: &str) -> Result<Fault, String> {
    Fault::parse(s).map_err(|e| format!("{e:#}"))
}

/// One job per core.
fn default_jobs() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

/// Applies `--set` overrides to a scenario's `parameters:` section.
pub fn apply_sets(scenario: &mut Scenario, sets: &[SetOverride]) {
    for s in sets {
        scenario
            .parameters
            .entry(s.node.clone())
            .or_default()
            .insert(s.name.clone(), s.value.clone());
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dds::Role;
    use clap::error::ErrorKind;

    fn parse(line: &str) -> Result<Cli, clap::Error> {
        Cli::try_parse_from(std::iter::once("folla_run").chain(line.split_whitespace()))
    }

    fn scenario(line: &str) -> ScenarioArgs {
        match parse(line)
            .unwrap_or_else(|e| panic!("{line}: {e}"))
            .command
        {
            Command::Scenario(a) => a,
            other => panic!("{line}: {other:?}"),
        }
    }

    fn evaluate(line: &str) -> EvaluateArgs {
        match parse(line)
            .unwrap_or_else(|e| panic!("{line}: {e}"))
            .command
        {
            Command::Evaluate(a) => a,
            other => panic!("{line}: {other:?}"),
        }
    }

    fn set(node: &str, name: &str, value: serde_yaml_ng::Value) -> SetOverride {
        SetOverride {
            node: node.into(),
            name: name.into(),
            value,
        }
    }

    #[test]
    fn scenario_defaults() {
        let a = scenario("scenario s.yaml --out out/x");
        assert_eq!(a.file, "s.yaml");
        assert_eq!(a.common.out, PathBuf::from("out/x"));
        assert_eq!(a.common.params_dir, PathBuf::from("params"));
        assert!(a.common.sets.is_empty());
        assert!(!a.headless && !a.no_record && !a.no_progress);
        assert!(a.variants.is_empty() && a.faults.is_empty());
        assert_eq!(a.bin_dir, None);
    }

    #[test]
    fn scenario_every_option_as_the_scripts_and_tests_write_them() {
        let a = scenario(
            "scenario s.yaml --out o --params-dir /p --bin-dir /b --no-progress --no-record \
             --fault planner@8 --fault controller@6:8 --set mpc_controller.epsilon_max=0.5 \
             --set global_planner.frame=map --set perception.on=true",
        );
        assert_eq!(a.common.params_dir, PathBuf::from("/p"));
        assert_eq!(a.bin_dir, Some(PathBuf::from("/b")));
        assert!(a.no_progress && a.no_record && !a.headless);
        assert_eq!(
            a.faults,
            vec![
                Fault {
                    node: Role::Planner,
                    kill_at: 8.0,
                    restart_at: None
                },
                Fault {
                    node: Role::Controller,
                    kill_at: 6.0,
                    restart_at: Some(8.0)
                },
            ]
        );
        assert_eq!(
            a.common.sets,
            vec![
                set("mpc_controller", "epsilon_max", 0.5.into()),
                set("global_planner", "frame", "map".into()),
                set("perception", "on", true.into()),
            ]
        );
    }

    #[test]
    fn options_before_the_file_and_last_single_value_wins() {
        let a = scenario("scenario --headless --out a --variant mpc_straight_line s.yaml --out b");
        assert_eq!(a.file, "s.yaml");
        assert_eq!(a.common.out, PathBuf::from("b"));
        assert!(a.headless);
        assert_eq!(a.variants, vec![Variant::MpcStraightLine]);
    }

    #[test]
    fn variant_and_variants_are_one_repeatable_comma_list() {
        let a = scenario("scenario s --out o --headless --variants full,mpc_straight_line --variant rrtx_no_pedestrian_constraints");
        assert_eq!(
            a.variants,
            vec![
                Variant::Full,
                Variant::MpcStraightLine,
                Variant::RrtxNoPedestrianConstraints
            ]
        );
        let e = evaluate("evaluate a b --out o --variant full --variants mpc_straight_line");
        assert_eq!(e.variants, vec![Variant::Full, Variant::MpcStraightLine]);
        let e = Cli::try_parse_from([
            "folla_run",
            "evaluate",
            "a",
            "--out",
            "o",
            "--variants",
            "full, rrtx_no_pedestrian_constraints",
        ])
        .unwrap();
        let Command::Evaluate(e) = e.command else {
            panic!("not evaluate")
        };
        assert_eq!(
            e.variants,
            vec![Variant::Full, Variant::RrtxNoPedestrianConstraints]
        );
    }

    #[test]
    fn evaluate_defaults_and_options() {
        let e = evaluate("evaluate scenarios random:200:1 --out out/eval");
        assert_eq!(e.specs, vec!["scenarios", "random:200:1"]);
        assert_eq!(e.jobs, default_jobs());
        assert_eq!(e.common.params_dir, PathBuf::from("params"));
        assert!(e.variants.is_empty() && e.common.sets.is_empty());
        let e = evaluate(
            "evaluate x.yaml --jobs 2 --out o --params-dir q y.yaml --set a.b=1 --set a.c=[1,2]",
        );
        assert_eq!(e.specs, vec!["x.yaml", "y.yaml"]);
        assert_eq!(e.jobs, 2);
        assert_eq!(e.common.params_dir, PathBuf::from("q"));
        assert_eq!(e.common.sets.len(), 2);
        assert_eq!(e.common.sets[0], set("a", "b", 1.into()));
    }

    #[test]
    fn soak_defaults_and_options() {
        let Command::Soak(d) = parse("soak --out o").unwrap().command else {
            panic!("not soak")
        };
        assert_eq!((d.duration, d.seed, d.people), (7200.0, 1, 20));
        assert_eq!((d.leg_timeout, d.sample_period), (120.0, 10.0));
        let line = "soak --out o --duration 600 --seed 4 --people 12 --leg-timeout 90 \
                    --sample-period 5 --set mpc_controller.epsilon_max=0.5";
        let Command::Soak(a) = parse(line).unwrap().command else {
            panic!("not soak")
        };
        assert_eq!((a.duration, a.seed, a.people), (600.0, 4, 12));
        assert_eq!((a.leg_timeout, a.sample_period), (90.0, 5.0));
        assert_eq!(a.common.sets.len(), 1);
        assert!(parse("soak").is_err(), "--out is required");
    }

    #[test]
    fn replay_and_defaults() {
        let Command::Replay(r) = parse("replay out/run.mcap --out out/replay")
            .unwrap()
            .command
        else {
            panic!("not replay")
        };
        assert_eq!(r.file, "out/run.mcap");
        assert_eq!(r.out, PathBuf::from("out/replay"));
        assert!(matches!(
            parse("defaults").unwrap().command,
            Command::Defaults
        ));
    }

    #[test]
    fn errors_are_usage_errors() {
        for (line, kind) in [
            ("", ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand),
            ("bogus", ErrorKind::InvalidSubcommand),
            ("scenario s.yaml", ErrorKind::MissingRequiredArgument),
            ("scenario --out o", ErrorKind::MissingRequiredArgument),
            ("scenario a b --out o", ErrorKind::UnknownArgument),
            ("scenario s --out o --bogus", ErrorKind::UnknownArgument),
            (
                "scenario s --out o --variant fast",
                ErrorKind::ValueValidation,
            ),
            (
                "scenario s --out o --fault planner",
                ErrorKind::ValueValidation,
            ),
            (
                "scenario s --out o --fault wheels@3",
                ErrorKind::ValueValidation,
            ),
            (
                "scenario s --out o --fault planner@5:2",
                ErrorKind::ValueValidation,
            ),
            (
                "scenario s --out o --set epsilon=1",
                ErrorKind::ValueValidation,
            ),
            ("scenario s --out o --set a.b", ErrorKind::ValueValidation),
            ("scenario s --out", ErrorKind::InvalidValue),
            ("evaluate --out o", ErrorKind::MissingRequiredArgument),
            ("evaluate a --out o --jobs many", ErrorKind::ValueValidation),
            ("replay --out o", ErrorKind::MissingRequiredArgument),
            ("replay r.mcap", ErrorKind::MissingRequiredArgument),
            ("defaults extra", ErrorKind::UnknownArgument),
        ] {
            let e = parse(line).expect_err(line);
            assert_eq!(e.kind(), kind, "{line}: {e}");
            assert_eq!(e.exit_code(), 2, "{line}");
        }
        let e = parse("scenario s --out o --variant fast").unwrap_err();
        assert!(e.to_string().contains("unknown variant `fast`"), "{e}");
    }

    #[test]
    fn help_names_every_option() {
        let help = |line: &str| parse(line).unwrap_err().render().to_string();
        let h = help("scenario --help");
        for o in [
            "--out <DIR>",
            "--headless",
            "--params-dir <DIR>",
            "[default: params]",
            "--set <NODE.NAME=VALUE>",
            "--variant <NAME>",
            "variants",
            "--bin-dir <DIR>",
            "--no-record",
            "--no-progress",
            "--fault <NODE@T[:T2]>",
        ] {
            assert!(h.contains(o), "`{o}` missing:\n{h}");
        }
        let h = help("evaluate --help");
        for o in [
            "<SPEC>...",
            "--jobs <N>",
            "--variants <A,B,...>",
            "--set",
            "random:N:SEED",
        ] {
            assert!(h.contains(o), "`{o}` missing:\n{h}");
        }
        let h = help("--help");
        for o in ["scenario", "evaluate", "replay", "defaults"] {
            assert!(h.contains(o), "`{o}` missing:\n{h}");
        }
    }

    #[test]
    fn sets_apply_to_the_scenario_parameters() {
        let mut s = Scenario::load(
            &std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("../../scenarios/thesis_sim1.yaml"),
        )
        .unwrap();
        apply_sets(&mut s, &[set("mpc_controller", "epsilon_max", 0.5.into())]);
        assert_eq!(
            s.parameters["mpc_controller"]["epsilon_max"],
            serde_yaml_ng::Value::from(0.5)
        );
    }
}
