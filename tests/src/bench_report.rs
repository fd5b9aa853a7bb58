//! The benches' one report format: a table on stdout and the same figures in
//! `$CARGO_TARGET_DIR/folla-bench/<name>.json` as `{name, unit, cases: [{case, p50, p99,
//! max, n}]}`, percentiles by [`folla_types::stats::Percentiles`] (nearest rank), so tools
//! and reviewers read every bench the same way.
//!
//! ```no_run
//! use folla_system_tests::bench_report::BenchReport;
//! let mut report = BenchReport::new("perception_update", "µs (thread CPU)");
//! report.add("update/20 people", &[80.0, 82.5, 91.0]);
//! report.print();
//! report.write();
//! ```

use folla_types::stats::Percentiles;
use serde::Serialize;
use std::path::PathBuf;

/// One row: a case's percentiles over its `n` samples.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BenchCase {
    pub case: String,
    pub p50: f64,
    pub p99: f64,
    pub max: f64,
    pub n: usize,
}

/// A bench's cases, in the order they were measured.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BenchReport {
    pub name: String,
    pub unit: String,
    pub cases: Vec<BenchCase>,
}

impl BenchReport {
    /// An empty report; `name` is also the JSON file's stem.
    pub fn new(name: &str, unit: &str) -> Self {
        Self {
            name: name.to_string(),
            unit: unit.to_string(),
            cases: Vec::new(),
        }
    }

    /// Adds a case from its samples (in `unit`); a case without samples is left out and said
    /// so on stderr, never written as zeros.
    pub fn add(&mut self, case: &str, samples: &[f64]) -> Option<&BenchCase> {
        let Some(p) = Percentiles::of(samples) else {
            eprintln!("{}: case {case} has no samples, left out", self.name);
            return None;
        };
        self.cases.push(BenchCase {
            case: case.to_string(),
            p50: p.p50,
            p99: p.p99,
            max: p.max,
            n: samples.len(),
        });
        self.cases.last()
    }

    /// The table: one line per case, with the load average when it was printed (the figures
    /// of a loaded machine are only comparable with the load beside them).
    pub fn table(&self) -> String {
        let width = self.cases.iter().map(|c| c.case.len()).max().unwrap_or(4);
        let mut s = format!(
            "{} ({}), load average {}\n{:width$}  {:>10} {:>10} {:>10} {:>7}\n",
            self.name,
            self.unit,
            load_average(),
            "case",
            "p50",
            "p99",
            "max",
            "n"
        );
        for c in &self.cases {
            s += &format!(
                "{:width$}  {:>10.3} {:>10.3} {:>10.3} {:>7}\n",
                c.case, c.p50, c.p99, c.max, c.n
            );
        }
        s
    }

    /// Prints [`BenchReport::table`] on stdout.
    pub fn print(&self) {
        print!("{}", self.table());
    }

    /// Writes `folla-bench/<name>.json` under the target directory and says where (or why
    /// not) on stdout / stderr; returns the path written.
    pub fn write(&self) -> Option<PathBuf> {
        let Some(dir) = bench_dir() else {
            eprintln!("no target directory found: {}.json not written", self.name);
            return None;
        };
        let path = dir.join(format!("{}.json", self.name));
        let written = std::fs::create_dir_all(&dir).and_then(|()| {
            let json = serde_json::to_string_pretty(self).map_err(std::io::Error::other)?;
            std::fs::write(&path, json)
        });
        match written {
            Ok(()) => {
                println!("wrote {}", path.display());
                Some(path)
            }
            Err(e) => {
                eprintln!("{} not written: {e}", path.display());
                None
            }
        }
    }
}

/// `$CARGO_TARGET_DIR/folla-bench`, or, without that variable, `folla-bench` in the target
/// directory this executable was built into (`<target>/release/deps/<bench>`).
pub fn bench_dir() -> Option<PathBuf> {
    let target = std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .or_else(|| {
            let exe = std::env::current_exe().ok()?;
            Some(exe.parent()?.parent()?.parent()?.to_path_buf())
        })?;
    Some(target.join("folla-bench"))
}

/// The 1, 5 and 15 minute load averages (`/proc/loadavg`), or "unknown".
pub fn load_average() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .ok()
        .map(|s| s.split_whitespace().take(3).collect::<Vec<_>>().join(" "))
        .unwrap_or_else(|| "unknown".into())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cases_carry_nearest_rank_percentiles_and_empty_ones_are_left_out() {
        let mut r = BenchReport::new("t", "ms");
        let samples: Vec<f64> = (1..=200).map(f64::from).collect();
        let c = r.add("a", &samples).cloned();
        assert_eq!(
            c,
            Some(BenchCase {
                case: "a".into(),
                p50: 100.0,
                p99: 198.0,
                max: 200.0,
                n: 200
            })
        );
        assert!(r.add("empty", &[]).is_none());
        assert_eq!(r.cases.len(), 1);
        let json = serde_json::to_value(&r).unwrap();
        assert_eq!(json["cases"][0]["p99"], 198.0);
        assert_eq!(json["unit"], "ms");
        assert!(r.table().contains("load average"));
    }
}
