//! Writes a run's outputs into its directory: report.json (docs/interfaces.md, "Report
//! file"), log.json (the whole run, for other tools) and the PNG plots.

use crate::log::RunLog;
use anyhow::Context as _;
use std::path::{Path, PathBuf};

/// Writes `report.json`, `log.json` and the plots; returns the files written.
pub fn write_run(log: &RunLog, dir: &Path) -> anyhow::Result<Vec<PathBuf>> {
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let report = log.report.as_ref().context("the run has no report")?;
    let report_path = dir.join("report.json");
    let mut json = serde_json::to_value(report).context("serialising the report")?;
    // The collision monitor's counts, when the run had one.
    if let (Some(c), Some(map)) = (&log.collision_monitor, json.as_object_mut()) {
        map.insert("collision_monitor".into(), serde_json::to_value(c)?);
    }
    let text = serde_json::to_string_pretty(&json).context("serialising the report")?;
    std::fs::write(&report_path, text + "\n")
        .with_context(|| format!("writing {}", report_path.display()))?;
    let log_path = dir.join("log.json");
    let text = serde_json::to_string(log).context("serialising the run log")?;
    std::fs::write(&log_path, text).with_context(|| format!("writing {}", log_path.display()))?;
    let mut files = vec![report_path, log_path];
    files.extend(crate::plots::write_all(log, dir)?);
    Ok(files)
}
