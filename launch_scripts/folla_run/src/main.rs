//! `folla_run` — the engine behind `launch_scripts/run_scenario` and `launch_scripts/evaluate`.
//!
//! ```text
//! folla_run scenario FILE --out DIR [--headless] [--params-dir DIR] [--variant NAME]
//!                      [--bin-dir DIR] [--no-record] [--no-progress] [--fault NODE@T[:T2]]...
//! folla_run evaluate SPEC... --out DIR [--params-dir DIR] [--jobs N] [--variants A,B,...]
//! folla_run replay RUN.mcap --out DIR
//! ```
//! SPEC is a scenario file, a folder of them, or `random:N:SEED`. Variants: `full`,
//! `mpc_straight_line`, `rrtx_no_pedestrian_constraints`.

use anyhow::{bail, Context as _};
use folla_run::dds::{self, DdsOptions, Fault, Progress};
use folla_run::evaluate;
use folla_run::headless::{self, Variant};
use folla_run::node_params::RunParams;
use folla_run::report;
use folla_sim::scenario::Scenario;
use std::path::PathBuf;
use std::process::ExitCode;

const USAGE: &str = "usage:
  folla_run scenario FILE --out DIR [--headless] [--params-dir DIR] [--set node.name=value]...
            headless only:   [--variant NAME]
            over DDS only:   [--bin-dir DIR] [--no-record] [--no-progress] [--fault NODE@T[:T2]]...
  folla_run evaluate SPEC... --out DIR [--params-dir DIR] [--jobs N] [--variants A,B,...]
  folla_run replay RUN.mcap --out DIR   (a DDS run's inputs through the node cores again)
  folla_run defaults        (every node's default parameters, JSON)
SPEC: a scenario file, a folder of them, or random:N:SEED.
NAME: full | mpc_straight_line | rrtx_no_pedestrian_constraints
Without --headless every node is its own process over DDS (run it inside launch_scripts/netns);
--fault kills NODE (perception, planner, controller) at sim time T and restarts it at T2.";

struct Options {
    positional: Vec<String>,
    out: Option<PathBuf>,
    params_dir: PathBuf,
    headless: bool,
    jobs: usize,
    variants: Vec<Variant>,
    /// `--set node.name=value` overrides, applied over the scenario's `parameters:`.
    sets: Vec<(String, String, serde_yaml_ng::Value)>,
    bin_dir: Option<PathBuf>,
    record: bool,
    progress: bool,
    faults: Vec<Fault>,
}

fn parse_variant(s: &str) -> anyhow::Result<Variant> {
    Ok(match s {
        "full" => Variant::Full,
        "mpc_straight_line" => Variant::MpcStraightLine,
        "rrtx_no_pedestrian_constraints" => Variant::RrtxNoPedestrianConstraints,
        other => bail!("unknown variant `{other}`\n{USAGE}"),
    })
}

/// `node.name=value`, the value read as a YAML scalar (as `-p name:=value` is).
fn parse_set(text: &str) -> anyhow::Result<(String, String, serde_yaml_ng::Value)> {
    let (key, value) = text
        .split_once('=')
        .context("--set takes node.name=value")?;
    let (node, name) = key.split_once('.').context("--set takes node.name=value")?;
    Ok((
        node.to_string(),
        name.to_string(),
        folla_ros::params::parse_scalar(value),
    ))
}

/// Applies `--set` overrides to a scenario's `parameters:` section.
fn apply_sets(scenario: &mut Scenario, sets: &[(String, String, serde_yaml_ng::Value)]) {
    for (node, name, value) in sets {
        scenario
            .parameters
            .entry(node.clone())
            .or_default()
            .insert(name.clone(), value.clone());
    }
}

fn parse(args: &[String]) -> anyhow::Result<Options> {
    let mut o = Options {
        positional: Vec::new(),
        out: None,
        params_dir: PathBuf::from("params"),
        headless: false,
        jobs: std::thread::available_parallelism().map_or(1, |n| n.get()),
        variants: Vec::new(),
        sets: Vec::new(),
        bin_dir: None,
        record: true,
        progress: true,
        faults: Vec::new(),
    };
    let mut it = args.iter();
    while let Some(a) = it.next() {
        let mut value = |name: &str| {
            it.next()
                .cloned()
                .with_context(|| format!("{name} needs a value\n{USAGE}"))
        };
        match a.as_str() {
            "--out" => o.out = Some(PathBuf::from(value("--out")?)),
            "--params-dir" => o.params_dir = PathBuf::from(value("--params-dir")?),
            "--headless" => o.headless = true,
            "--bin-dir" => o.bin_dir = Some(PathBuf::from(value("--bin-dir")?)),
            "--no-record" => o.record = false,
            "--no-progress" => o.progress = false,
            "--fault" => o.faults.push(Fault::parse(&value("--fault")?)?),
            "--set" => o.sets.push(parse_set(&value("--set")?)?),
            "--jobs" => o.jobs = value("--jobs")?.parse().context("--jobs takes a number")?,
            "--variant" | "--variants" => {
                for v in value(a)?.split(',') {
                    o.variants.push(parse_variant(v.trim())?);
                }
            }
            "-h" | "--help" => {
                println!("{USAGE}");
                std::process::exit(0);
            }
            s if s.starts_with("--") => bail!("unknown option `{s}`\n{USAGE}"),
            s => o.positional.push(s.to_string()),
        }
    }
    Ok(o)
}

fn scenario_cmd(o: Options) -> anyhow::Result<()> {
    let [file] = o.positional.as_slice() else {
        bail!("scenario takes one FILE\n{USAGE}")
    };
    let out = o.out.clone().context("--out DIR is required")?;
    let mut scenario = Scenario::load(file.as_ref())?;
    apply_sets(&mut scenario, &o.sets);
    let params = RunParams::load(&o.params_dir, &scenario, file)?;
    if !o.headless {
        return dds_scenario(file.as_ref(), &scenario, &params, &o, &out);
    }
    if !o.faults.is_empty() {
        bail!("--fault needs the DDS mode (no --headless)");
    }
    let variant = o.variants.first().copied().unwrap_or(Variant::Full);
    let started = std::time::Instant::now();
    let log = headless::run(&scenario, &params, variant)?;
    let wall = started.elapsed().as_secs_f64();
    let files = report::write_run(&log, &out)?;
    let r = log.report.as_ref().context("no report")?;
    println!(
        "{} ({:.1} s simulated in {:.2} s, {:.0}× real time)",
        outcome(r),
        r.sim_time_s,
        wall,
        r.sim_time_s / wall.max(1e-9),
    );
    for f in files {
        println!("  wrote {}", f.display());
    }
    Ok(())
}

/// The one-line outcome both modes print first.
fn outcome(r: &folla_sim::RunReport) -> String {
    format!(
        "{}: reached_goal={} time_to_goal={} min_distance={} collisions={} replans={}",
        r.scenario,
        r.reached_goal,
        r.time_to_goal_s
            .map_or("null".into(), |t| format!("{t:.1} s")),
        r.min_distance_m
            .map_or("null".into(), |d| format!("{d:.2} m")),
        r.collisions,
        r.replans.unwrap_or(0),
    )
}

/// The directory of the running executable (where cargo puts the other binaries too).
fn own_bin_dir() -> anyhow::Result<PathBuf> {
    let exe = std::env::current_exe().context("locating folla_run")?;
    Ok(exe
        .parent()
        .context("folla_run has no directory")?
        .to_path_buf())
}

fn dds_scenario(
    file: &std::path::Path,
    scenario: &Scenario,
    params: &RunParams,
    o: &Options,
    out: &std::path::Path,
) -> anyhow::Result<()> {
    if !o.variants.is_empty() {
        bail!("--variant needs --headless");
    }
    let opts = DdsOptions {
        bin_dir: match &o.bin_dir {
            Some(d) => d.clone(),
            None => own_bin_dir()?,
        },
        params_dir: o.params_dir.clone(),
        out: out.to_path_buf(),
        record: o.record,
        progress: if o.progress {
            Progress::auto()
        } else {
            Progress::Off
        },
        faults: o.faults.clone(),
    };
    let run = dds::run(file, scenario, params, &opts)?;
    let mut files = report::write_run(&run.log, out)?;
    let run_path = out.join("dds_run.json");
    let summary = serde_json::json!({
        "exits": run.exits, "events": run.events, "wall_s": run.wall_s,
        "mcap": run.mcap,
    });
    std::fs::write(&run_path, serde_json::to_string_pretty(&summary)? + "\n")
        .with_context(|| format!("writing {}", run_path.display()))?;
    files.push(run_path);
    if let Some(m) = &run.mcap {
        files.push(m.clone());
    }
    let r = run.log.report.as_ref().context("no report")?;
    println!(
        "{} (over DDS, {:.1} s simulated in {:.1} s)",
        outcome(r),
        r.sim_time_s,
        run.wall_s,
    );
    for (t, e) in &run.events {
        println!("  [{t:6.2} s] {e}");
    }
    for f in files {
        println!("  wrote {}", f.display());
    }
    Ok(())
}

fn evaluate_cmd(o: Options) -> anyhow::Result<()> {
    if o.positional.is_empty() {
        bail!("evaluate needs at least one SPEC\n{USAGE}");
    }
    let out = o.out.context("--out DIR is required")?;
    let variants = if o.variants.is_empty() {
        vec![
            Variant::Full,
            Variant::MpcStraightLine,
            Variant::RrtxNoPedestrianConstraints,
        ]
    } else {
        o.variants
    };
    let mut sources = evaluate::collect(&o.positional)?;
    for s in &mut sources {
        apply_sets(&mut s.scenario, &o.sets);
    }
    eprintln!(
        "evaluate: {} scenarios × {} variants, {} jobs",
        sources.len(),
        variants.len(),
        o.jobs
    );
    let summary = evaluate::evaluate(&sources, &variants, &o.params_dir, o.jobs)?;
    std::fs::create_dir_all(&out).with_context(|| format!("creating {}", out.display()))?;
    let path = out.join("summary.json");
    std::fs::write(&path, serde_json::to_string_pretty(&summary)? + "\n")
        .with_context(|| format!("writing {}", path.display()))?;
    print!("{}", evaluate::table(&summary));
    println!("wrote {}", path.display());
    Ok(())
}

/// Replays a recorded DDS run through the node cores; fails when an output differs.
fn replay_cmd(o: Options) -> anyhow::Result<()> {
    let [file] = o.positional.as_slice() else {
        bail!("replay takes one RUN.mcap\n{USAGE}")
    };
    let out = o.out.context("--out DIR is required")?;
    let report = folla_run::replay::replay(file.as_ref(), &out)?;
    for n in &report.nodes {
        println!(
            "{}: {} run(s), {} inputs replayed",
            n.node, n.runs, n.inputs
        );
    }
    for t in &report.topics {
        println!(
            "{}: {} recorded, {} replayed, {} identical, {} differing{}",
            t.topic,
            t.recorded,
            t.replayed,
            t.identical,
            t.differing,
            t.largest_difference
                .map_or(String::new(), |d| format!(" (largest difference {d:.3e})"))
        );
    }
    println!(
        "wrote {} and {}",
        out.join("replay.mcap").display(),
        out.join("replay.json").display()
    );
    if !report.all_identical() {
        bail!("the replayed outputs differ from the recorded ones");
    }
    Ok(())
}

/// Prints every node's default parameters as JSON (what `params/tools/make_params.py` turns
/// into the commented parameter files).
fn defaults_cmd() -> anyhow::Result<()> {
    let all = serde_json::json!({
        "wheelchair_sim": folla_sim::SimParams::default(),
        "perception": folla_perception::PerceptionParams::default(),
        "global_planner": folla_planner::PlannerParams::default(),
        "mpc_controller": folla_controller::ControllerParams::default(),
    });
    println!("{}", serde_json::to_string_pretty(&all)?);
    Ok(())
}

fn main() -> ExitCode {
    tracing_subscriber::fmt()
        .with_env_filter(
            tracing_subscriber::EnvFilter::try_from_default_env().unwrap_or_else(|_| {
                tracing_subscriber::EnvFilter::new("warn,rustdds=off,ros2_client=off")
            }),
        )
        .with_writer(std::io::stderr)
        .init();
    let args: Vec<String> = std::env::args().skip(1).collect();
    let Some((cmd, rest)) = args.split_first() else {
        eprintln!("{USAGE}");
        return ExitCode::from(2);
    };
    let result = parse(rest).and_then(|o| match cmd.as_str() {
        "scenario" => scenario_cmd(o),
        "evaluate" => evaluate_cmd(o),
        "replay" => replay_cmd(o),
        "defaults" => defaults_cmd(),
        other => bail!("unknown command `{other}`\n{USAGE}"),
    });
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("folla_run: {e:#}");
            ExitCode::from(2)
        }
    }
}
