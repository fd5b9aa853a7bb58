//! `folla_run` — the engine behind `launch_scripts/run_scenario` and `launch_scripts/evaluate`.
//!
//! ```text
//! folla_run scenario FILE --out DIR [--headless] [--params-dir DIR] [--set node.name=value]...
//!                    [--variant NAME] [--bin-dir DIR] [--no-record] [--no-progress]
//!                    [--fault NODE@T[:T2]]... [--no-collision-monitor]
//! folla_run evaluate SPEC... --out DIR [--params-dir DIR] [--jobs N] [--variants A,B,...]
//!                    [--set node.name=value]... [--no-collision-monitor]
//! folla_run replay RUN.mcap --out DIR
//! folla_run defaults
//! ```
//! The options are [`folla_run::cli`]'s (`folla_run SUBCOMMAND --help`).

use anyhow::{bail, Context as _};
use clap::Parser as _;
use folla_run::cli::{apply_sets, Cli, Command, EvaluateArgs, ReplayArgs, ScenarioArgs, SoakArgs};
use folla_run::dds::{self, DdsOptions, Progress};
use folla_run::evaluate;
use folla_run::headless::{self, Variant};
use folla_run::node_params::RunParams;
use folla_run::report;
use folla_sim::scenario::{parse_random_origin, random_scenario, Scenario};
use std::path::PathBuf;
use std::process::ExitCode;

fn scenario_cmd(o: ScenarioArgs) -> anyhow::Result<()> {
    let file = &o.file;
    let out = o.common.out.clone();
    let mut scenario = match parse_random_origin(file) {
        Some((seed, index)) => random_scenario(seed, index),
        None if file.starts_with("random:") => {
            bail!("`{file}` is not random:N:SEED#I with I < N (one scenario of a random set)")
        }
        None => Scenario::load(file.as_ref())?,
    };
    apply_sets(&mut scenario, &o.common.sets);
    let params = RunParams::load(&o.common.params_dir, &scenario, file)?
        .with_collision_monitor(!o.common.no_collision_monitor);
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
    o: &ScenarioArgs,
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
        params_dir: o.common.params_dir.clone(),
        out: out.to_path_buf(),
        record: !o.no_record,
        progress: if !o.no_progress {
            Progress::auto()
        } else {
            Progress::Off
        },
        faults: o.faults.clone(),
        keystore: if o.secure {
            Some(dds::make_keystore(&out.join("keystore"))?)
        } else {
            None
        },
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

fn evaluate_cmd(o: EvaluateArgs) -> anyhow::Result<()> {
    let out = o.common.out.clone();
    let variants = if o.variants.is_empty() {
        vec![
            Variant::Full,
            Variant::MpcStraightLine,
            Variant::RrtxNoPedestrianConstraints,
        ]
    } else {
        o.variants
    };
    let mut sources = evaluate::collect(&o.specs)?;
    for s in &mut sources {
        apply_sets(&mut s.scenario, &o.common.sets);
    }
    eprintln!(
        "evaluate: {} scenarios × {} variants, {} jobs",
        sources.len(),
        variants.len(),
        o.jobs
    );
    let summary = evaluate::evaluate(
        &sources,
        &variants,
        &o.common.params_dir,
        o.jobs,
        !o.common.no_collision_monitor,
    )?;
    std::fs::create_dir_all(&out).with_context(|| format!("creating {}", out.display()))?;
    let path = out.join("summary.json");
    std::fs::write(&path, serde_json::to_string_pretty(&summary)? + "\n")
        .with_context(|| format!("writing {}", path.display()))?;
    print!("{}", evaluate::table(&summary));
    println!("wrote {}", path.display());
    Ok(())
}

/// Replays a recorded DDS run through the node cores; fails when an output differs.
fn replay_cmd(o: ReplayArgs) -> anyhow::Result<()> {
    let out = o.out;
    let report = folla_run::replay::replay(o.file.as_ref(), &out)?;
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

/// The soak: prints its figures, writes soak.json and soak.png; fails when a check failed.
fn soak_cmd(o: SoakArgs) -> anyhow::Result<()> {
    let opts = folla_run::soak::SoakOptions {
        duration_s: o.duration,
        seed: o.seed,
        people: o.people,
        leg_timeout_s: o.leg_timeout,
        sample_period_s: o.sample_period,
    };
    eprintln!(
        "soak: {:.0} s simulated, {} people, seed {}",
        opts.duration_s, opts.people, opts.seed
    );
    let report = folla_run::soak::run(&opts, &o.common.params_dir, &o.common.sets)?;
    for line in report.lines() {
        println!("{line}");
    }
    let json = report.write_json(&o.common.out)?;
    let png = folla_run::plots::write_soak(&report, &o.common.out)?;
    println!("wrote {} and {}", json.display(), png.display());
    if !report.failures.is_empty() {
        bail!("the soak failed {} check(s)", report.failures.len());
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
        "collision_monitor": folla_safety::MonitorParams::default(),
    });
    println!("{}", serde_json::to_string_pretty(&all)?);
    Ok(())
}

fn main() -> ExitCode {
    // Usage errors exit 2 and --help 0, as the hand-written parser before clap did.
    let command = Cli::parse().command;
    // Warnings by default, the node cores' own (headless) among them; `evaluate` runs hundreds
    // of crowds and `soak` hours of them, so they leave those lines out unless RUST_LOG asks.
    let default_filter = match command {
        Command::Evaluate(_) | Command::Soak(_) => format!(
            "warn,rustdds=off,ros2_client=off,{}=off",
            headless::NODE_LOG_TARGET
        ),
        _ => "warn,rustdds=off,ros2_client=off".to_string(),
    };
    tracing_subscriber::fmt()
        .with_env_filter(
            tracing_subscriber::EnvFilter::try_from_default_env()
                .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new(default_filter)),
        )
        .with_writer(std::io::stderr)
        .init();
    let result = match command {
        Command::Scenario(o) => scenario_cmd(o),
        Command::Evaluate(o) => evaluate_cmd(o),
        Command::Replay(o) => replay_cmd(o),
        Command::Soak(o) => soak_cmd(o),
        Command::Defaults => defaults_cmd(),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("folla_run: {e:#}");
            ExitCode::from(2)
        }
    }
}
