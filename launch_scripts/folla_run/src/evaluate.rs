//! `evaluate`: many scenarios headless, each through the full system and the two baselines;
//! `summary.json` and a table per variant.

use crate::headless::{self, Variant};
use crate::node_params::RunParams;
use anyhow::Context as _;
use folla_sim::scenario::{parse_random_spec, random_scenarios, Scenario};
use folla_sim::RunReport;
use serde::Serialize;
use std::path::{Path, PathBuf};

/// A scenario and where it came from (for messages).
pub struct Source {
    pub origin: String,
    pub scenario: Scenario,
}

/// Expands files, folders (every `*.yaml` inside, sorted) and `random:N:SEED` specs.
pub fn collect(specs: &[String]) -> anyhow::Result<Vec<Source>> {
    let mut out = Vec::new();
    for spec in specs {
        if spec.starts_with("random:") {
            let rs = parse_random_spec(spec)
                .with_context(|| format!("`{spec}` is not random:N:SEED"))?;
            for (i, scenario) in random_scenarios(rs).into_iter().enumerate() {
                out.push(Source {
                    origin: format!("{spec}#{i}"),
                    scenario,
                });
            }
            continue;
        }
        let path = PathBuf::from(spec);
        if path.is_dir() {
            let mut files: Vec<PathBuf> = std::fs::read_dir(&path)
                .with_context(|| format!("reading {}", path.display()))?
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| p.extension().is_some_and(|x| x == "yaml" || x == "yml"))
                .collect();
            files.sort();
            for f in files {
                out.push(load(&f)?);
            }
        } else {
            out.push(load(&path)?);
        }
    }
    Ok(out)
}

fn load(path: &Path) -> anyhow::Result<Source> {
    let scenario = Scenario::load(path)?;
    Ok(Source {
        origin: path.display().to_string(),
        scenario,
    })
}

/// Aggregates of one variant over all scenarios.
#[derive(Debug, Clone, Serialize)]
pub struct VariantSummary {
    pub variant: Variant,
    pub runs: usize,
    pub success_rate: f64,
    pub collision_rate: f64,
    pub wall_collision_rate: f64,
    pub timeouts: usize,
    pub mean_time_to_goal_s: Option<f64>,
    pub mean_path_length_m: Option<f64>,
    /// Minimum centre distance per run: p5, p50, p95, min (m).
    pub min_distance_m: Option<[f64; 4]>,
    pub mean_personal_space_intrusion_s: f64,
    pub mean_replans: f64,
}

/// One run in summary.json.
#[derive(Debug, Clone, Serialize)]
pub struct RunEntry {
    pub origin: String,
    pub variant: Variant,
    pub report: RunReport,
}

#[derive(Debug, Clone, Serialize)]
pub struct Summary {
    pub variants: Vec<VariantSummary>,
    pub runs: Vec<RunEntry>,
}

/// Runs every source through every variant, `jobs` runs at a time.
pub fn evaluate(
    sources: &[Source],
    variants: &[Variant],
    params_dir: &Path,
    jobs: usize,
) -> anyhow::Result<Summary> {
    let work: Vec<(usize, Variant)> = (0..sources.len())
        .flat_map(|i| variants.iter().map(move |v| (i, *v)))
        .collect();
    let next = std::sync::atomic::AtomicUsize::new(0);
    let results = std::sync::Mutex::new(vec![None; work.len()]);
    std::thread::scope(|s| {
        for _ in 0..jobs.max(1) {
            s.spawn(|| loop {
                let w = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                let Some(&(i, variant)) = work.get(w) else {
                    break;
                };
                let src = &sources[i];
                let r = RunParams::load(params_dir, &src.scenario, &src.origin)
                    .and_then(|p| headless::run(&src.scenario, &p, variant))
                    .map(|log| log.report)
                    .map_err(|e| format!("{}: {e:#}", src.origin));
                if let Ok(mut g) = results.lock() {
                    g[w] = Some(r);
                }
            });
        }
    });
    let results = results
        .into_inner()
        .map_err(|_| anyhow::anyhow!("a worker panicked"))?;
    let mut runs = Vec::new();
    for ((i, variant), r) in work.iter().zip(results) {
        let report = r
            .ok_or_else(|| anyhow::anyhow!("run {i} missing"))?
            .map_err(anyhow::Error::msg)?
            .ok_or_else(|| anyhow::anyhow!("run {i} has no report"))?;
        runs.push(RunEntry {
            origin: sources[*i].origin.clone(),
            variant: *variant,
            report,
        });
    }
    let variants = variants.iter().map(|v| summarize(*v, &runs)).collect();
    Ok(Summary { variants, runs })
}

fn mean(v: &[f64]) -> Option<f64> {
    (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
}

fn summarize(variant: Variant, runs: &[RunEntry]) -> VariantSummary {
    let rs: Vec<&RunReport> = runs
        .iter()
        .filter(|r| r.variant == variant)
        .map(|r| &r.report)
        .collect();
    let n = rs.len().max(1) as f64;
    let reached: Vec<&&RunReport> = rs.iter().filter(|r| r.reached_goal).collect();
    let mut mins: Vec<f64> = rs.iter().filter_map(|r| r.min_distance_m).collect();
    mins.sort_by(f64::total_cmp);
    let q = |p: f64| mins[((p * (mins.len() - 1) as f64).round() as usize).min(mins.len() - 1)];
    VariantSummary {
        variant,
        runs: rs.len(),
        success_rate: reached.len() as f64 / n,
        collision_rate: rs.iter().filter(|r| r.collisions > 0).count() as f64 / n,
        wall_collision_rate: rs.iter().filter(|r| r.wall_collisions > 0).count() as f64 / n,
        timeouts: rs.iter().filter(|r| !r.reached_goal).count(),
        mean_time_to_goal_s: mean(
            &reached
                .iter()
                .filter_map(|r| r.time_to_goal_s)
                .collect::<Vec<_>>(),
        ),
        mean_path_length_m: mean(&reached.iter().map(|r| r.path_length_m).collect::<Vec<_>>()),
        min_distance_m: (!mins.is_empty()).then(|| [q(0.05), q(0.5), q(0.95), mins[0]]),
        mean_personal_space_intrusion_s: mean(
            &rs.iter()
                .map(|r| r.personal_space_intrusion_s)
                .collect::<Vec<_>>(),
        )
        .unwrap_or(0.0),
        mean_replans: mean(
            &rs.iter()
                .map(|r| r.replans.unwrap_or(0) as f64)
                .collect::<Vec<_>>(),
        )
        .unwrap_or(0.0),
    }
}

fn opt(v: Option<f64>, unit: &str) -> String {
    v.map_or("—".to_string(), |x| format!("{x:.2}{unit}"))
}

/// The summary as a Markdown table (printed, and pasted into the README).
pub fn table(summary: &Summary) -> String {
    let mut s = String::from(
        "| variant | runs | success | collisions | wall coll. | timeouts | mean time to goal | mean path | min dist p5 / p50 / min | intrusion (mean) | replans (mean) |\n|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for v in &summary.variants {
        let md = v.min_distance_m.map_or("—".to_string(), |m| {
            format!("{:.2} / {:.2} / {:.2} m", m[0], m[1], m[3])
        });
        s += &format!(
            "| {} | {} | {:.1} % | {:.1} % | {:.1} % | {} | {} | {} | {} | {:.2} s | {:.2} |\n",
            v.variant.name(),
            v.runs,
            100.0 * v.success_rate,
            100.0 * v.collision_rate,
            100.0 * v.wall_collision_rate,
            v.timeouts,
            opt(v.mean_time_to_goal_s, " s"),
            opt(v.mean_path_length_m, " m"),
            md,
            v.mean_personal_space_intrusion_s,
            v.mean_replans,
        );
    }
    s
}
