//! How much faster than real time the headless runner is (the target is ≥ 50×): every
//! `scenarios/*.yaml` run headless a few times; per scenario the simulated time, the run's
//! CPU time (of the thread running it: robust to other processes sharing the machine; the
//! median of the repetitions), the speed-up over real time and each phase's share of it
//! ([`PhaseTimes`]). Speed is printed here, never asserted in a test.
//!
//! `cargo bench -p folla_run --bench headless [-- NAME...]` (only the scenarios whose file
//! name contains one of the NAMEs); `FOLLA_BENCH_REPS=N` sets the repetitions (default 3).

use anyhow::Context as _;
use folla_run::headless::{self, PhaseTimes, Variant};
use folla_run::node_params::RunParams;
use folla_sim::scenario::Scenario;
use std::path::{Path, PathBuf};

fn main() -> anyhow::Result<()> {
    let repo = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..");
    let reps: usize = std::env::var("FOLLA_BENCH_REPS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(3)
        .max(1);
    // cargo bench passes `--bench`; everything else not starting with `-` is a filter.
    let filters: Vec<String> = std::env::args()
        .skip(1)
        .filter(|a| !a.starts_with('-'))
        .collect();
    let mut files: Vec<PathBuf> = std::fs::read_dir(repo.join("scenarios"))
        .context("scenarios/")?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "yaml"))
        .filter(|p| {
            let name = p.file_stem().map(|s| s.to_string_lossy().into_owned());
            filters.is_empty()
                || name.is_some_and(|n| filters.iter().any(|f| n.contains(f.as_str())))
        })
        .collect();
    files.sort();
    println!(
        "headless runner, {reps} run(s) per scenario, CPU time of the median run; phase shares \
         of that run's CPU time (%)"
    );
    println!(
        "{:<18} {:>7} {:>7} {:>6} | {:>5} {:>5} {:>5} {:>5} {:>5} {:>5}",
        "scenario", "sim s", "CPU s", "× real", "setup", "sim", "perc", "plan", "ctrl", "runnr"
    );
    let (mut sim_total, mut cpu_total) = (0.0, 0.0);
    for file in &files {
        let (sim_s, t) = bench_one(&repo, file, reps)?;
        let name = file
            .file_stem()
            .map_or_else(String::new, |s| s.to_string_lossy().into_owned());
        let cpu = t.total();
        sim_total += sim_s;
        cpu_total += cpu;
        let pct = |x: f64| 100.0 * x / cpu.max(1e-12);
        println!(
            "{:<18} {:>7.1} {:>7.3} {:>6.0} | {:>5.1} {:>5.1} {:>5.1} {:>5.1} {:>5.1} {:>5.1}",
            name,
            sim_s,
            cpu,
            sim_s / cpu.max(1e-12),
            pct(t.setup),
            pct(t.sim),
            pct(t.perception),
            pct(t.planner),
            pct(t.controller),
            pct(t.runner),
        );
    }
    if files.len() > 1 {
        println!(
            "{:<18} {:>7.1} {:>7.3} {:>6.0}",
            "all",
            sim_total,
            cpu_total,
            sim_total / cpu_total.max(1e-12)
        );
    }
    Ok(())
}

/// Runs one scenario `reps` times; returns its simulated time and the phases of the run of
/// median CPU time. Every repetition must give the same simulated time (determinism).
fn bench_one(repo: &Path, file: &Path, reps: usize) -> anyhow::Result<(f64, PhaseTimes)> {
    let scenario = Scenario::load(file).with_context(|| format!("{}", file.display()))?;
    let origin = file.display().to_string();
    let params = RunParams::load(&repo.join("params"), &scenario, &origin)?;
    let mut runs: Vec<(f64, PhaseTimes)> = Vec::with_capacity(reps);
    for _ in 0..reps {
        let (log, times) = headless::run_timed(&scenario, &params, Variant::Full)?;
        let report = log.report.as_ref().context("no report")?;
        runs.push((report.sim_time_s, times));
    }
    let sim_s = runs[0].0;
    if runs.iter().any(|r| r.0 != sim_s) {
        anyhow::bail!("{origin}: repetitions ended at different simulated times");
    }
    runs.sort_by(|a, b| a.1.total().total_cmp(&b.1.total()));
    Ok((sim_s, runs[reps / 2].1))
}
