//! `evaluate`: many scenarios headless, each through the full system and the two baselines;
//! `summary.json` and a table per variant.

use crate::headless::{self, Variant};
use crate::log::RunLog;
use crate::node_params::RunParams;
use anyhow::Context as _;
use folla_controller::constraints::walls::{wall_constraints, WallBand, WallMap, WallSelection};
use folla_safety::MonitorCounts;
use folla_sim::comfort::Comfort;
use folla_sim::record::Contact;
use folla_sim::scenario::{parse_random_spec, random_scenarios, Scenario};
use folla_sim::RunReport;
use folla_types::{GridMap, Vec2};
use serde::Serialize;
use std::collections::BTreeMap;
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
    /// Extra: runs with a collision the wheelchair drove into (`collisions_by_wheelchair`).
    pub collision_rate_by_wheelchair: f64,
    /// Extra: every incident of the variant's runs, counted per cause.
    pub incident_causes: BTreeMap<IncidentCause, usize>,
    /// Extra: each run's report.json `comfort`, across the variant's runs: p50 and p95
    /// (nearest rank) of every figure.
    pub comfort_p50: Comfort,
    pub comfort_p95: Comfort,
    /// The collision monitor (`None` when the runs had none): runs in which it changed at
    /// least one command, and its activations (passing → changing) per run, mean and max.
    pub collision_monitor: Option<MonitorSummary>,
}

/// The collision monitor's activity over one variant's runs.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct MonitorSummary {
    pub runs_active: usize,
    pub mean_activations: f64,
    pub max_activations: u64,
    /// Commands it changed, over all commands, across the runs.
    pub limited_fraction: f64,
}

fn monitor_summary(runs: &[&RunEntry]) -> Option<MonitorSummary> {
    let counts: Vec<MonitorCounts> = runs.iter().filter_map(|r| r.collision_monitor).collect();
    if counts.is_empty() {
        return None;
    }
    let total: u64 = counts.iter().map(|c| c.commands).sum();
    let limited: u64 = counts.iter().map(|c| c.limited).sum();
    Some(MonitorSummary {
        runs_active: counts.iter().filter(|c| c.activations > 0).count(),
        mean_activations: counts.iter().map(|c| c.activations as f64).sum::<f64>()
            / counts.len() as f64,
        max_activations: counts.iter().map(|c| c.activations).max().unwrap_or(0),
        limited_fraction: limited as f64 / total.max(1) as f64,
    })
}

/// The `q`-quantile across runs of each figure of their `comfort`.
fn comfort_quantile(rs: &[&RunReport], q: f64) -> Comfort {
    let of = |f: &dyn Fn(&Comfort) -> f64| {
        let v: Vec<f64> = rs.iter().map(|r| f(&r.comfort)).collect();
        folla_types::stats::percentile(&v, q).unwrap_or(0.0)
    };
    Comfort {
        accel_p95: of(&|c| c.accel_p95),
        accel_max: of(&|c| c.accel_max),
        angular_accel_p95: of(&|c| c.angular_accel_p95),
        angular_accel_max: of(&|c| c.angular_accel_max),
        jerk_p95: of(&|c| c.jerk_p95),
        omega_reversals: of(&|c| f64::from(c.omega_reversals)) as u32,
        reverse_s: of(&|c| c.reverse_s),
        emergency_stops: of(&|c| f64::from(c.emergency_stops)) as u32,
    }
}

/// One run in summary.json.
#[derive(Debug, Clone, Serialize)]
pub struct RunEntry {
    pub origin: String,
    pub variant: Variant,
    pub report: RunReport,
    /// Every contact of the report, with what the controller was doing (see [`incidents`]).
    pub incidents: Vec<Incident>,
    /// Controller steps per status (`Mpc(Solved)`, `Mpc(Infeasible)`, `GoalReached`, …).
    pub controller_statuses: BTreeMap<String, usize>,
    /// What the collision monitor counted in the run (`None` without one); also in the run's
    /// report.json.
    pub collision_monitor: Option<MonitorCounts>,
}

/// Why a contact happened, as far as the run's log tells.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum IncidentCause {
    /// The wheelchair stood, backed off or moved sideways; the pedestrian closed the gap.
    PedestrianWalkedIn,
    /// The wheelchair closed in while the MPC was solving.
    WheelchairDroveIn,
    /// The wheelchair closed in while braking (no MPC command) during the last second.
    WheelchairDroveInBraking,
    /// Wall: the controller was braking during the last second before the entry (the brake
    /// keeps the heading and needs up to v / a_max to stop).
    WallWhileBraking,
    /// Wall: the MPC was solving, and the wall half-planes one step before the entry did not
    /// exclude the entry point (a selection gap).
    WallPlanesMissed,
    /// Wall: the MPC was solving and its wall half-planes excluded the entry point, yet the
    /// wheelchair got there (the motion differed from the prediction the rows were built on).
    WallPlanesViolated,
}

/// One contact (collision or wall collision) of a run, classified.
#[derive(Debug, Clone, Serialize)]
pub struct Incident {
    pub contact: Contact,
    /// Controller status of the last step at or before the entry.
    pub status: String,
    /// Braking steps among the controller steps of the 2 s before the entry.
    pub braking_steps_before: usize,
    pub steps_before: usize,
    /// Walls only: half-planes the controller's wall selection gives at C one step before
    /// the entry, and whether one of them excludes the entry point.
    pub wall_planes: Option<usize>,
    pub planes_exclude_entry: Option<bool>,
    pub cause: IncidentCause,
}

/// Window before an entry in which a braking step makes the brake the cause, s.
const BRAKING_WINDOW_S: f64 = 1.0;
/// Window of `braking_steps_before`, s.
const STATUS_WINDOW_S: f64 = 2.0;

/// The contacts of a finished run, each with the controller's status before it and, for
/// walls, what the wall half-planes said one step earlier.
pub fn incidents(log: &RunLog, params: &RunParams) -> Vec<Incident> {
    let Some(report) = &log.report else {
        return Vec::new();
    };
    let c = &params.controller;
    let walls = if report.contacts.iter().any(|k| k.pedestrian_id.is_none()) {
        GridMap::from_world(&log.scenario.world, params.sim.map_resolution)
            .ok()
            .map(|g| {
                WallMap::from_grid(&g, c.map_occupied_threshold, c.wall_radius.max(0.5))
                    .with_band(WallBand::from_params(c))
            })
    } else {
        None
    };
    let sel = WallSelection {
        radius: c.wall_radius,
        sectors: c.wall_sectors,
        per_step: c.wall_constraints_per_step,
        wheelchair_radius: c.wheelchair_radius,
    };
    let mut scratch = Vec::new();
    report
        .contacts
        .iter()
        .map(|k| {
            let before: Vec<_> = log
                .steps
                .iter()
                .filter(|s| s.t <= k.t + 1e-9 && s.t > k.t - STATUS_WINDOW_S)
                .collect();
            let status = before
                .last()
                .map_or("none".to_string(), |s| s.status.clone());
            let braking_recently = before
                .iter()
                .any(|s| s.braking && s.t > k.t - BRAKING_WINDOW_S);
            let (wall_planes, planes_exclude_entry) = match (&walls, k.pedestrian_id) {
                (Some(map), None) => {
                    // C one controller step before the entry (ground-truth samples).
                    let t_prev = k.t - c.tau;
                    let c_prev = log
                        .samples
                        .iter()
                        .take_while(|s| s.t <= t_prev + 1e-9)
                        .last()
                        .map(|s| Vec2::new(s.pose[0], s.pose[1]));
                    match c_prev {
                        Some(cp) => {
                            let planes = wall_constraints(map, &sel, cp, cp, &mut scratch);
                            let entry = Vec2::new(k.position[0], k.position[1]);
                            let excluded = planes.iter().any(|p| p.plane.residual(entry) > 0.0);
                            (Some(planes.len()), Some(excluded))
                        }
                        None => (None, None),
                    }
                }
                _ => (None, None),
            };
            let cause = match k.pedestrian_id {
                Some(_) if !k.by_wheelchair() => IncidentCause::PedestrianWalkedIn,
                Some(_) if braking_recently => IncidentCause::WheelchairDroveInBraking,
                Some(_) => IncidentCause::WheelchairDroveIn,
                None if braking_recently => IncidentCause::WallWhileBraking,
                None if planes_exclude_entry == Some(true) => IncidentCause::WallPlanesViolated,
                None => IncidentCause::WallPlanesMissed,
            };
            Incident {
                contact: k.clone(),
                status,
                braking_steps_before: before.iter().filter(|s| s.braking).count(),
                steps_before: before.len(),
                wall_planes,
                planes_exclude_entry,
                cause,
            }
        })
        .collect()
}

#[derive(Debug, Clone, Serialize)]
pub struct Summary {
    pub variants: Vec<VariantSummary>,
    pub runs: Vec<RunEntry>,
}

/// Runs every source through every variant, `jobs` runs at a time, with or without the
/// collision monitor.
pub fn evaluate(
    sources: &[Source],
    variants: &[Variant],
    params_dir: &Path,
    jobs: usize,
    collision_monitor: bool,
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
                    .and_then(|p| {
                        let p = p.with_collision_monitor(collision_monitor);
                        let log = headless::run(&src.scenario, &p, variant)?;
                        let inc = incidents(&log, &p);
                        let statuses = tally(log.steps.iter().map(|st| st.status.clone()));
                        let monitor = log.collision_monitor;
                        Ok(log.report.map(|r| (r, inc, statuses, monitor)))
                    })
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
        let (report, incidents, controller_statuses, collision_monitor) = r
            .ok_or_else(|| anyhow::anyhow!("run {i} missing"))?
            .map_err(anyhow::Error::msg)?
            .ok_or_else(|| anyhow::anyhow!("run {i} has no report"))?;
        runs.push(RunEntry {
            origin: sources[*i].origin.clone(),
            variant: *variant,
            report,
            incidents,
            controller_statuses,
            collision_monitor,
        });
    }
    let variants = variants.iter().map(|v| summarize(*v, &runs)).collect();
    Ok(Summary { variants, runs })
}

fn mean(v: &[f64]) -> Option<f64> {
    (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
}

/// How often each key occurs.
fn tally<K: Ord>(keys: impl IntoIterator<Item = K>) -> BTreeMap<K, usize> {
    let mut counts = BTreeMap::new();
    for k in keys {
        *counts.entry(k).or_insert(0) += 1;
    }
    counts
}

fn summarize(variant: Variant, runs: &[RunEntry]) -> VariantSummary {
    let runs: Vec<&RunEntry> = runs.iter().filter(|r| r.variant == variant).collect();
    let incident_causes = tally(
        runs.iter()
            .flat_map(|r| r.incidents.iter().map(|i| i.cause)),
    );
    let rs: Vec<&RunReport> = runs.iter().map(|r| &r.report).collect();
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
        collision_rate_by_wheelchair: rs.iter().filter(|r| r.collisions_by_wheelchair > 0).count()
            as f64
            / n,
        incident_causes,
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
        comfort_p50: comfort_quantile(&rs, 0.5),
        comfort_p95: comfort_quantile(&rs, 0.95),
        collision_monitor: monitor_summary(&runs),
    }
}

fn opt(v: Option<f64>, unit: &str) -> String {
    v.map_or("—".to_string(), |x| format!("{x:.2}{unit}"))
}

/// The summary as a Markdown table (printed, and pasted into the README).
pub fn table(summary: &Summary) -> String {
    let mut s = String::from(
        "| variant | runs | success | collisions | by the chair | wall coll. | timeouts | mean time to goal | mean path | min dist p5 / p50 / min | intrusion (mean) | replans (mean) |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for v in &summary.variants {
        let md = v.min_distance_m.map_or("—".to_string(), |m| {
            format!("{:.2} / {:.2} / {:.2} m", m[0], m[1], m[3])
        });
        s += &format!(
            "| {} | {} | {:.1} % | {:.1} % | {:.1} % | {:.1} % | {} | {} | {} | {} | {:.2} s | {:.2} |\n",
            v.variant.name(),
            v.runs,
            100.0 * v.success_rate,
            100.0 * v.collision_rate,
            100.0 * v.collision_rate_by_wheelchair,
            100.0 * v.wall_collision_rate,
            v.timeouts,
            opt(v.mean_time_to_goal_s, " s"),
            opt(v.mean_path_length_m, " m"),
            md,
            v.mean_personal_space_intrusion_s,
            v.mean_replans,
        );
    }
    s += "\nComfort of the chair (report.json `comfort`; each cell: p50 / p95 across runs):\n\n\
          | variant | accel p95 | accel max | ang. accel p95 | ang. accel max | jerk p95 | ω reversals | reversing | emergency stops |\n\
          |---|---|---|---|---|---|---|---|---|\n";
    for v in &summary.variants {
        let (a, b) = (&v.comfort_p50, &v.comfort_p95);
        s += &format!(
            "| {} | {:.2} / {:.2} m/s² | {:.2} / {:.2} m/s² | {:.2} / {:.2} rad/s² | {:.2} / {:.2} rad/s² | {:.2} / {:.2} m/s³ | {} / {} | {:.1} / {:.1} s | {} / {} |\n",
            v.variant.name(),
            a.accel_p95,
            b.accel_p95,
            a.accel_max,
            b.accel_max,
            a.angular_accel_p95,
            b.angular_accel_p95,
            a.angular_accel_max,
            b.angular_accel_max,
            a.jerk_p95,
            b.jerk_p95,
            a.omega_reversals,
            b.omega_reversals,
            a.reverse_s,
            b.reverse_s,
            a.emergency_stops,
            b.emergency_stops,
        );
    }
    s += "\nCollision monitor (runs in which it changed a command; activations per run, mean / \
          max; commands changed):\n\n\
          | variant | runs active | activations | commands changed |\n|---|---|---|---|\n";
    for v in &summary.variants {
        s += &match v.collision_monitor {
            Some(m) => format!(
                "| {} | {} of {} | {:.2} / {} | {:.2} % |\n",
                v.variant.name(),
                m.runs_active,
                v.runs,
                m.mean_activations,
                m.max_activations,
                100.0 * m.limited_fraction
            ),
            None => format!("| {} | off | — | — |\n", v.variant.name()),
        };
    }
    s += &format!(
        "\nNotes: `collisions` as docs/interfaces.md defines it (runs with a centre distance below \
         r_c); `by the chair`: runs with a collision the wheelchair closed in on (its own speed \
         toward the person above {} m/s at the entry), the rest were pedestrians walking into a \
         standing or retreating chair. `random:N:SEED` redraws pedestrians that would start \
         within {} m of the wheelchair's goal or, with social_force, walk to it and stand there \
         (unsolvable runs). Per-contact causes: `incidents` in summary.json.\n",
        folla_sim::record::CLOSING_SPEED_MIN,
        folla_sim::scenario::GOAL_CLEARANCE,
    );
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::log::{Limits, StepRecord};
    use folla_sim::record::{RecordRules, RunRecord};
    use folla_types::{Obstacle, Pose2, Twist2};

    const ROOM: &str = "name: room\nworld: {bounds: [0, 0, 10, 5]}\n\
                        wheelchair: {start: [5.0, 2.5, 0.0], goal: [9.0, 4.0]}\n\
                        duration: 10.0\nseed: 1\n";

    /// A log of C moving along `path(t)` for 6 s past `peds(t)`, with the controller status
    /// `status(t)` every 0.2 s (the record at 100 Hz, samples at 10 Hz).
    fn log_of(
        path: impl Fn(f64) -> Pose2,
        peds: impl Fn(f64) -> Vec<Obstacle>,
        status: impl Fn(f64) -> &'static str,
    ) -> (RunLog, RunParams) {
        let scenario = Scenario::from_yaml_str(ROOM, "room.yaml").unwrap();
        let params = RunParams::load(Path::new("no-such-dir"), &scenario, "test").unwrap();
        let limits = Limits {
            epsilon_max: 1.0,
            v_max: 0.6,
            wheel_speed_max: 3.5,
            robot_radius: 0.45,
            a_max: 0.3,
            alpha_max: 1.2,
            a_brake: 0.6,
        };
        let mut log = RunLog::new(&scenario, Variant::Full, limits);
        let rules = RecordRules {
            robot_radius: 0.45,
            epsilon: 0.25,
            personal_space_floor: 0.45,
            xy_goal_tolerance: 0.25,
            comfort_accel_limit: 0.3,
        };
        let mut rec = RunRecord::new("room", 1, scenario.goal, rules);
        for k in 0..=600 {
            let t = k as f64 * 0.01;
            let pose = path(t);
            let ps = peds(t);
            rec.observe(
                t,
                if k == 0 { 0.0 } else { 0.01 },
                &pose,
                &scenario.world,
                &ps,
            );
            if k % 10 == 0 {
                rec.sample(t, &pose, Twist2::new(0.0, 0.0), (0.0, 0.0), &ps);
            }
            if k % 20 == 0 {
                let s = status(t);
                log.steps.push(StepRecord {
                    t,
                    tracking_error: None,
                    v: 0.0,
                    omega: 0.0,
                    braking: !matches!(s, "Mpc(Solved)" | "Mpc(Relaxed)"),
                    status: s.to_string(),
                    slack_personal_space_max: 0.0,
                    constrained_pedestrians: 0,
                });
            }
        }
        log.finish_with(rec.report(), rec.samples().to_vec());
        (log, params)
    }

    /// C drives from y = 2.5 down at 0.5 m/s: clearance 0.45 (contact) at t = 4.1 s.
    fn down(t: f64) -> Pose2 {
        Pose2::new(5.0, 2.5 - 0.5 * t, -std::f64::consts::FRAC_PI_2)
    }

    #[test]
    fn a_wall_contact_after_braking_is_the_brakes() {
        let (log, params) = log_of(
            down,
            |_| vec![],
            |t| {
                if t > 3.5 {
                    "Mpc(Infeasible)"
                } else {
                    "Mpc(Solved)"
                }
            },
        );
        let inc = incidents(&log, &params);
        assert_eq!(inc.len(), 1, "{inc:?}");
        let i = &inc[0];
        assert!((i.contact.t - 4.11).abs() < 0.011, "{i:?}");
        assert!((i.contact.wheelchair_closing_speed - 0.5).abs() < 1e-6);
        assert_eq!(i.cause, IncidentCause::WallWhileBraking);
        assert_eq!(i.status, "Mpc(Infeasible)");
        // Steps in (2.11, 4.11]: 2.2 … 4.0, of which 3.6, 3.8, 4.0 braked.
        assert_eq!((i.braking_steps_before, i.steps_before), (3, 10));
    }

    #[test]
    fn a_wall_contact_while_solving_tells_whether_the_planes_held() {
        let solved = |_: f64| "Mpc(Solved)";
        let (log, params) = log_of(down, |_| vec![], solved);
        let inc = incidents(&log, &params);
        assert_eq!(inc.len(), 1, "{inc:?}");
        // The planes at C 0.2 s earlier (clearance 0.55) stood at ≈ 0.56 above the wall.
        assert_eq!(inc[0].planes_exclude_entry, Some(true));
        assert!(inc[0].wall_planes.is_some_and(|n| n >= 1));
        assert_eq!(inc[0].cause, IncidentCause::WallPlanesViolated);
        // Walls looked for only within 0.3 m of C: no plane one step before the entry.
        let mut narrow = params.clone();
        narrow.controller.wall_radius = 0.3;
        let inc = incidents(&log, &narrow);
        assert_eq!(inc[0].wall_planes, Some(0));
        assert_eq!(inc[0].cause, IncidentCause::WallPlanesMissed);
    }

    #[test]
    fn pedestrians_walking_into_a_standing_chair_are_told_apart() {
        let still = |_: f64| Pose2::new(5.0, 2.5, 0.0);
        // Walks at 0.6 m/s from x = 2 through the chair at x = 5: contact at x = 4.25 (1.25 s).
        let walker = |t: f64| {
            vec![Obstacle::new(
                3,
                Vec2::new(2.0 + 0.6 * t, 2.5),
                Vec2::new(0.6, 0.0),
                0.3,
            )]
        };
        let (log, params) = log_of(still, walker, |_| "Mpc(Infeasible)");
        let inc = incidents(&log, &params);
        assert_eq!(inc.len(), 1, "{inc:?}");
        assert_eq!(inc[0].contact.pedestrian_id, Some(3));
        assert_eq!(inc[0].cause, IncidentCause::PedestrianWalkedIn);
        assert_eq!(log.report.as_ref().unwrap().collisions_by_pedestrian, 1);
        // The chair driving at 0.5 m/s into a standing one.
        let drive = |t: f64| Pose2::new(2.0 + 0.5 * t, 2.5, 0.0);
        let stander = |_: f64| vec![Obstacle::new(4, Vec2::new(4.0, 2.5), Vec2::zeros(), 0.3)];
        let (log, params) = log_of(drive, stander, |_| "Mpc(Relaxed)");
        let inc = incidents(&log, &params);
        assert_eq!(inc[0].cause, IncidentCause::WheelchairDroveIn);
        let runs = vec![RunEntry {
            origin: "t".into(),
            variant: Variant::Full,
            report: log.report.clone().unwrap(),
            incidents: inc,
            controller_statuses: BTreeMap::new(),
            collision_monitor: None,
        }];
        let s = summarize(Variant::Full, &runs);
        assert_eq!(s.collision_rate_by_wheelchair, 1.0);
        assert_eq!(s.incident_causes[&IncidentCause::WheelchairDroveIn], 1);
    }
}
