//! The soak: one long headless run of the four node cores in lockstep (what
//! [`crate::headless`] runs), in a room with social-force people who walk on to a new goal
//! whenever they reach one, and a new random goal for the chair each time it reaches one or
//! gives up on one. It checks what a short run cannot:
//! - **memory stays flat**: the process's resident set, sampled every `sample_period_s`, grows
//!   by no more than [`RSS_GROWTH_LIMIT_KIB`] after the warm-up (the first
//!   [`WARMUP_SHARE`] of the run); and every buffer has a bound it keeps — the planner's graph
//!   `max_nodes`, perception's tracks [`MAX_TRACKS_PER_PERSON`] per person, the run log and the
//!   simulator's record one leg (at most `leg_timeout_s` of steps and samples: both start afresh
//!   at each goal);
//! - **no NaN or infinity** in any `/cmd_vel`, `/plan` or `/obstacles` ([`NonFinite`]);
//! - **every goal ends**: reached (the chair's centre within `xy_goal_tolerance`, as the
//!   simulator counts it), or aborted with a reason — refused by the planner, or not reached
//!   within `leg_timeout_s`. The last goal may be unfinished when the time is up.
//!
//! A panic anywhere ends the run (and the test) with it.

use crate::cli::{apply_sets, SetOverride};
use crate::headless::{Cores, Lockstep, Msg, Variant, GOAL_TIME};
use crate::node_params::RunParams;
use crate::nonfinite::NonFinite;
use anyhow::Context as _;
use folla_planner::PlannerInput;
use folla_sim::scenario::{square, PedestrianModel, PedestrianSpec, Scenario};
use folla_types::{Pose2, Vec2, World};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::Path;
use std::time::Instant;

/// Growth of the resident set allowed after the warm-up, KiB.
pub const RSS_GROWTH_LIMIT_KIB: u64 = 16 * 1024;
/// The share of the run that is warm-up (allocator pools, the planner's graph filling).
pub const WARMUP_SHARE: f64 = 0.2;
/// Perception's bound on live tracks per person in the room (a person seen as two clusters
/// for a while, a track coasting after its person moved on).
pub const MAX_TRACKS_PER_PERSON: usize = 3;
/// Time the chair waits at a reached goal before the next one, s.
const DWELL_S: f64 = 2.0;
/// Least distance of a chair goal from walls and pillars, m: its radius 0.45 plus room to
/// turn.
const GOAL_WALL_CLEARANCE: f64 = 0.9;
/// Least distance of a new goal from where its walker stands, m.
const MIN_LEG_LENGTH: f64 = 3.0;
/// Least distance between the chair's goal and any person's goal or start, m (as the random
/// scenarios keep it: r_c plus room for point P).
const GOAL_CLEARANCE: f64 = folla_sim::scenario::GOAL_CLEARANCE;

/// What to run.
#[derive(Debug, Clone, Serialize)]
pub struct SoakOptions {
    /// Simulated time, s.
    pub duration_s: f64,
    pub seed: u64,
    /// People in the room.
    pub people: usize,
    /// A goal not reached after this long is aborted, s.
    pub leg_timeout_s: f64,
    /// Memory and sizes are sampled this often (simulated), s.
    pub sample_period_s: f64,
}

impl Default for SoakOptions {
    fn default() -> Self {
        Self {
            duration_s: 7200.0,
            seed: 1,
            people: 20,
            leg_timeout_s: 120.0,
            sample_period_s: 10.0,
        }
    }
}

/// How a goal ended.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "outcome", rename_all = "snake_case")]
pub enum Outcome {
    Reached {
        time_to_goal_s: f64,
    },
    Aborted {
        reason: String,
    },
    /// The run's time was up first.
    Unfinished,
}

/// One goal of the soak.
#[derive(Debug, Clone, Serialize)]
pub struct Leg {
    pub goal: [f64; 2],
    pub start_s: f64,
    pub end_s: f64,
    #[serde(flatten)]
    pub outcome: Outcome,
    pub collisions: u32,
    pub collisions_by_wheelchair: u32,
    pub wall_collisions: u32,
    pub min_distance_m: Option<f64>,
    pub replans: usize,
}

/// Memory and the sizes of the bounded buffers at one instant.
#[derive(Debug, Clone, Serialize)]
pub struct SizeSample {
    /// Simulated time, s, and the wall time since the start, s.
    pub t_s: f64,
    pub wall_s: f64,
    /// The process's resident set, KiB (None where /proc is not available).
    pub rss_kib: Option<u64>,
    pub planner_nodes: usize,
    pub planner_edges: usize,
    pub planner_queue: usize,
    pub tracks: usize,
    /// The current leg's controller steps and ground-truth samples kept.
    pub log_steps: usize,
    pub record_samples: usize,
}

/// The soak's figures.
#[derive(Debug, Clone, Serialize)]
pub struct SoakSummary {
    pub sim_s: f64,
    pub wall_s: f64,
    pub goals: usize,
    pub reached: usize,
    /// Aborted goals by reason (the reason's first words).
    pub aborted: BTreeMap<String, usize>,
    pub unfinished: usize,
    pub mean_time_to_goal_s: Option<f64>,
    pub collisions: u32,
    pub collisions_by_wheelchair: u32,
    pub wall_collisions: u32,
    pub rss_warm_kib: Option<u64>,
    pub rss_peak_kib: Option<u64>,
    pub rss_last_kib: Option<u64>,
    /// The least-squares slope of the resident set over the run's second half, KiB per hour
    /// of simulated time: what a longer run would add.
    pub rss_slope_kib_per_h: Option<f64>,
    pub max_planner_nodes: usize,
    pub max_tracks: usize,
    pub max_log_steps: usize,
    pub max_record_samples: usize,
}

/// The whole soak: options, every goal, the samples, the output check and the figures.
#[derive(Debug, Clone, Serialize)]
pub struct SoakReport {
    pub options: SoakOptions,
    pub summary: SoakSummary,
    pub nonfinite: NonFinite,
    /// The bounds the sizes were held to.
    pub bounds: Bounds,
    /// What failed; empty when the soak passed.
    pub failures: Vec<String>,
    pub legs: Vec<Leg>,
    pub samples: Vec<SizeSample>,
}

/// The bound of each buffer the soak watches.
#[derive(Debug, Clone, Serialize)]
pub struct Bounds {
    pub rss_growth_kib: u64,
    pub planner_nodes: usize,
    pub tracks: usize,
    pub log_steps: usize,
    pub record_samples: usize,
}

impl Bounds {
    fn of(params: &RunParams, opts: &SoakOptions) -> Self {
        // One leg lasts at most the timeout plus the dwell; a little over one period's worth
        // of slack for the instant the leg ends.
        let leg_s = opts.leg_timeout_s + DWELL_S + 1.0;
        Self {
            rss_growth_kib: RSS_GROWTH_LIMIT_KIB,
            planner_nodes: params.planner.max_nodes as usize,
            tracks: MAX_TRACKS_PER_PERSON * opts.people.max(1),
            log_steps: (leg_s / params.controller.tau).ceil() as usize,
            record_samples: (leg_s * params.sim.ground_truth_rate_hz).ceil() as usize + 1,
        }
    }
}

/// The soak's room: 14 × 10 m with two pillars, the chair at its west side, `people`
/// social-force walkers with goals, drawn for `seed` in free space.
pub fn soak_scenario(seed: u64, people: usize) -> anyhow::Result<Scenario> {
    let world = World::new(
        [0.0, 0.0, 14.0, 10.0],
        vec![
            square(Vec2::new(5.0, 6.5), 0.5),
            square(Vec2::new(9.5, 3.5), 0.4),
        ],
    )
    .context("the soak's room")?;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let start = Pose2::new(1.2, 5.0, 0.0);
    let goal = chair_goal(&world, &mut rng, start.position(), &[])
        .context("no free goal for the chair")?;
    let mut pedestrians: Vec<PedestrianSpec> = Vec::new();
    while pedestrians.len() < people {
        let p = free_point(&world, &mut rng, 0.5);
        let apart = pedestrians.iter().all(|q| (q.position - p).norm() > 0.9)
            && (p - start.position()).norm() > 2.0
            && (p - goal).norm() > GOAL_CLEARANCE;
        if apart {
            let g = person_goal(&world, &mut rng, p, goal);
            pedestrians.push(PedestrianSpec {
                position: p,
                velocity: Vec2::zeros(),
                radius: 0.3,
                goal: Some(g),
            });
        }
    }
    Ok(Scenario {
        name: format!("soak_{seed}"),
        description: format!("soak: {people} social-force walkers, a new goal at each arrival"),
        world,
        start,
        goal,
        pedestrian_model: PedestrianModel::SocialForce,
        pedestrians,
        parameters: Default::default(),
        // The soak ends the run itself; the simulator must not.
        duration: f64::MAX,
        hold_s: f64::MAX,
        seed,
    })
}

/// A uniformly drawn point at least `clearance` from every wall and pillar.
fn free_point(world: &World, rng: &mut ChaCha8Rng, clearance: f64) -> Vec2 {
    let [x0, y0, x1, y1] = world.bounds;
    loop {
        let p = Vec2::new(rng.gen_range(x0..x1), rng.gen_range(y0..y1));
        if world.clearance(p) >= clearance {
            return p;
        }
    }
}

/// The chair's next goal: free, a leg's length from `from`, away from the people's goals.
fn chair_goal(world: &World, rng: &mut ChaCha8Rng, from: Vec2, avoid: &[Vec2]) -> Option<Vec2> {
    (0..1000)
        .map(|_| free_point(world, rng, GOAL_WALL_CLEARANCE))
        .find(|g| {
            (g - from).norm() >= MIN_LEG_LENGTH
                && avoid.iter().all(|a| (a - g).norm() >= GOAL_CLEARANCE)
        })
}

/// A person's next goal: free, a leg's length away, not at the chair's goal.
fn person_goal(world: &World, rng: &mut ChaCha8Rng, from: Vec2, chair_goal: Vec2) -> Vec2 {
    loop {
        let g = free_point(world, rng, 0.5);
        if (g - from).norm() >= MIN_LEG_LENGTH && (g - chair_goal).norm() >= GOAL_CLEARANCE {
            return g;
        }
    }
}

/// The resident set of this process, KiB (Linux `/proc/self/status`).
pub fn rss_kib() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmRSS:"))?;
    line.split_whitespace().nth(1)?.parse().ok()
}

/// The current goal.
struct Current {
    goal: Vec2,
    start_s: f64,
}

/// Runs the soak with the nodes' parameters from `params_dir`
/// and `sets` on top (as `--set` does for a scenario).
pub fn run(
    opts: &SoakOptions,
    params_dir: &Path,
    sets: &[SetOverride],
) -> anyhow::Result<SoakReport> {
    anyhow::ensure!(
        opts.duration_s > GOAL_TIME && opts.leg_timeout_s > 0.0 && opts.sample_period_s > 0.0,
        "soak: duration must exceed {GOAL_TIME} s, leg timeout and sample period be positive"
    );
    let wall = Instant::now();
    let mut scenario = soak_scenario(opts.seed, opts.people)?;
    apply_sets(&mut scenario, sets);
    let params = RunParams::load(params_dir, &scenario, &scenario.name)?;
    let bounds = Bounds::of(&params, opts);
    let mut lockstep = Lockstep::new(&scenario, &params, Variant::Full)?;
    let mut rng = ChaCha8Rng::seed_from_u64(opts.seed ^ 0x5EED_50A4);
    let goal_tolerance = params.sim.sf_goal_tolerance + 0.2;
    let mut legs = Vec::new();
    let mut samples = Vec::new();
    let mut current: Option<Current> = None;
    let mut next_goal = Some(scenario.goal);
    let mut next_sample = 0.0;
    loop {
        let now = lockstep.step(|now, _| {
            let t = now.as_seconds();
            let g = next_goal.filter(|_| t >= GOAL_TIME - 1e-9)?;
            next_goal = None;
            Some(Msg::Planner(PlannerInput::Goal(goal_pose_at(t, g))))
        });
        let t = now.as_seconds();
        let cores = &mut lockstep.cores;
        // A goal just given becomes the current leg.
        if current.is_none() && next_goal.is_none() {
            let goal = cores.sim.simulation().record().goal();
            current = Some(Current { goal, start_s: t });
        }
        retarget_people(cores, &mut rng, goal_tolerance);
        if t >= next_sample {
            samples.push(sample(cores, t, wall.elapsed().as_secs_f64()));
            next_sample += opts.sample_period_s;
        }
        if t >= opts.duration_s {
            if let Some(c) = current.take() {
                legs.push(close_leg(cores, &c, t, Outcome::Unfinished, None));
            }
            break;
        }
        let Some(c) = &current else { continue };
        let Some(outcome) = leg_outcome(cores, c, t, opts.leg_timeout_s) else {
            continue;
        };
        let chair = cores.sim.simulation().wheelchair().pose().position();
        let avoid: Vec<Vec2> = people_goals_and_places(cores);
        let goal = chair_goal(&scenario.world, &mut rng, chair, &avoid)
            .context("no free goal for the chair")?;
        let c = current.take().expect("a current leg");
        legs.push(close_leg(cores, &c, t, outcome, Some(goal)));
        cores.log = cores.log.next_leg();
        next_goal = Some(goal);
    }
    let wall_s = wall.elapsed().as_secs_f64();
    let nonfinite = lockstep.cores.nonfinite.clone();
    let summary = summarise(&legs, &samples, opts, wall_s);
    let failures = failures(&summary, &samples, &nonfinite, &bounds, opts);
    Ok(SoakReport {
        options: opts.clone(),
        summary,
        nonfinite,
        bounds,
        failures,
        legs,
        samples,
    })
}

/// `/goal_pose` for `goal`, stamped `t`.
fn goal_pose_at(t: f64, goal: Vec2) -> folla_msgs::geometry_msgs::PoseStamped {
    folla_ros::convert::goal::goal_pose(folla_msgs::Time::from_seconds(t), "map", goal, None)
}

/// Whether the current goal has ended at `t`, and how.
fn leg_outcome(cores: &Cores, c: &Current, t: f64, timeout: f64) -> Option<Outcome> {
    if let Some(reached) = cores.sim.simulation().record().time_to_goal() {
        return (t >= reached + DWELL_S).then_some(Outcome::Reached {
            time_to_goal_s: reached - c.start_s,
        });
    }
    let failures = &cores.log.planner_failures;
    if let Some(f) = failures.iter().find(|f| f.event == "goal_refused") {
        return Some(Outcome::Aborted {
            reason: format!("goal refused: {}", f.message),
        });
    }
    (t - c.start_s >= timeout).then(|| Outcome::Aborted {
        reason: match failures.last() {
            Some(f) => format!("timeout after {timeout:.0} s (planner: {})", f.message),
            None => format!("timeout after {timeout:.0} s"),
        },
    })
}

/// The leg's figures; the simulator's record starts afresh for `next` (if any).
fn close_leg(cores: &mut Cores, c: &Current, t: f64, outcome: Outcome, next: Option<Vec2>) -> Leg {
    let sim = cores.sim.simulation_mut();
    let report = match next {
        Some(g) => sim.begin_leg(g),
        None => sim.report(),
    };
    Leg {
        goal: [c.goal.x, c.goal.y],
        start_s: c.start_s,
        end_s: t,
        outcome,
        collisions: report.collisions,
        collisions_by_wheelchair: report.collisions_by_wheelchair,
        wall_collisions: report.wall_collisions,
        min_distance_m: report.min_distance_m,
        replans: cores.log.replan_times.len(),
    }
}

/// Where the people stand and where they walk to (a chair goal keeps away from both).
fn people_goals_and_places(cores: &Cores) -> Vec<Vec2> {
    let peds = cores.sim.simulation().crowd().pedestrians();
    peds.iter()
        .flat_map(|p| std::iter::once(p.position).chain(p.goal))
        .collect()
}

/// Each person at their goal walks on to a new one.
fn retarget_people(cores: &mut Cores, rng: &mut ChaCha8Rng, tolerance: f64) {
    let sim = cores.sim.simulation();
    let chair_goal = sim.record().goal();
    let new_goals: Vec<(u32, Vec2)> = sim
        .crowd()
        .pedestrians()
        .iter()
        .filter(|p| p.goal.is_some_and(|g| (g - p.position).norm() < tolerance))
        .map(|p| (p.id, person_goal(sim.world(), rng, p.position, chair_goal)))
        .collect();
    for (id, g) in new_goals {
        cores.sim.simulation_mut().set_pedestrian_goal(id, g);
    }
}

fn sample(cores: &Cores, t: f64, wall_s: f64) -> SizeSample {
    let stats = cores.planner.planner().and_then(|p| p.stats());
    SizeSample {
        t_s: t,
        wall_s,
        rss_kib: rss_kib(),
        planner_nodes: stats.map_or(0, |s| s.nodes),
        planner_edges: stats.map_or(0, |s| s.edges),
        planner_queue: stats.map_or(0, |s| s.queue),
        tracks: cores.perception.perception().tracks().len(),
        log_steps: cores.log.steps.len(),
        record_samples: cores.sim.simulation().record().samples().len(),
    }
}

fn summarise(legs: &[Leg], samples: &[SizeSample], opts: &SoakOptions, wall_s: f64) -> SoakSummary {
    let times: Vec<f64> = legs
        .iter()
        .filter_map(|l| match l.outcome {
            Outcome::Reached { time_to_goal_s } => Some(time_to_goal_s),
            _ => None,
        })
        .collect();
    let mut aborted = BTreeMap::new();
    for l in legs {
        if let Outcome::Aborted { reason } = &l.outcome {
            let kind = reason.split(':').next().unwrap_or(reason);
            let kind = kind.split(" (").next().unwrap_or(kind).to_string();
            *aborted.entry(kind).or_insert(0) += 1;
        }
    }
    let warm = warm_index(samples, opts);
    let max = |f: fn(&SizeSample) -> usize| samples.iter().map(f).max().unwrap_or(0);
    SoakSummary {
        sim_s: samples.last().map_or(0.0, |s| s.t_s),
        wall_s,
        goals: legs.len(),
        reached: times.len(),
        aborted,
        unfinished: legs
            .iter()
            .filter(|l| l.outcome == Outcome::Unfinished)
            .count(),
        mean_time_to_goal_s: (!times.is_empty())
            .then(|| times.iter().sum::<f64>() / times.len() as f64),
        collisions: legs.iter().map(|l| l.collisions).sum(),
        collisions_by_wheelchair: legs.iter().map(|l| l.collisions_by_wheelchair).sum(),
        wall_collisions: legs.iter().map(|l| l.wall_collisions).sum(),
        rss_warm_kib: samples.get(warm).and_then(|s| s.rss_kib),
        rss_peak_kib: samples[warm.min(samples.len())..]
            .iter()
            .filter_map(|s| s.rss_kib)
            .max(),
        rss_last_kib: samples.last().and_then(|s| s.rss_kib),
        rss_slope_kib_per_h: rss_slope(&samples[samples.len() / 2..]),
        max_planner_nodes: max(|s| s.planner_nodes),
        max_tracks: max(|s| s.tracks),
        max_log_steps: max(|s| s.log_steps),
        max_record_samples: max(|s| s.record_samples),
    }
}

/// The least-squares slope of the resident set over `samples`, KiB per simulated hour.
fn rss_slope(samples: &[SizeSample]) -> Option<f64> {
    let pts: Vec<(f64, f64)> = samples
        .iter()
        .filter_map(|s| Some((s.t_s / 3600.0, s.rss_kib? as f64)))
        .collect();
    let n = pts.len() as f64;
    if pts.len() < 3 {
        return None;
    }
    let (mx, my) = pts
        .iter()
        .fold((0.0, 0.0), |(a, b), p| (a + p.0 / n, b + p.1 / n));
    let sxx: f64 = pts.iter().map(|p| (p.0 - mx).powi(2)).sum();
    let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    (sxx > 0.0).then(|| sxy / sxx)
}

/// The first sample after the warm-up.
fn warm_index(samples: &[SizeSample], opts: &SoakOptions) -> usize {
    let warm_t = opts.duration_s * WARMUP_SHARE;
    samples
        .iter()
        .position(|s| s.t_s >= warm_t)
        .unwrap_or(samples.len())
}

fn failures(
    s: &SoakSummary,
    samples: &[SizeSample],
    nonfinite: &NonFinite,
    b: &Bounds,
    opts: &SoakOptions,
) -> Vec<String> {
    let mut out = Vec::new();
    if !nonfinite.is_clean() {
        out.push(format!(
            "non-finite outputs: {} /cmd_vel, {} /plan, {} /obstacles (first {})",
            nonfinite.cmd_vel,
            nonfinite.plan,
            nonfinite.obstacles,
            nonfinite.first.as_deref().unwrap_or("?")
        ));
    }
    if let (Some(warm), Some(peak)) = (s.rss_warm_kib, s.rss_peak_kib) {
        let growth = peak.saturating_sub(warm);
        if growth > b.rss_growth_kib {
            out.push(format!(
                "resident set grew {growth} KiB after the warm-up ({warm} → {peak} KiB; \
                 bound {} KiB)",
                b.rss_growth_kib
            ));
        }
    } else if rss_kib().is_some() {
        out.push(format!(
            "too few memory samples after the warm-up ({} samples over {} s)",
            samples.len(),
            opts.duration_s
        ));
    }
    let checks = [
        ("planner graph nodes", s.max_planner_nodes, b.planner_nodes),
        ("perception tracks", s.max_tracks, b.tracks),
        ("run log steps of one leg", s.max_log_steps, b.log_steps),
        (
            "ground-truth samples of one leg",
            s.max_record_samples,
            b.record_samples,
        ),
    ];
    for (what, seen, bound) in checks {
        if seen > bound {
            out.push(format!("{what}: {seen} over the bound {bound}"));
        }
    }
    if s.goals == 0 {
        out.push("no goal was given".into());
    }
    out
}

impl SoakReport {
    /// The report's lines for a terminal.
    pub fn lines(&self) -> Vec<String> {
        let s = &self.summary;
        let kib =
            |k: Option<u64>| k.map_or("?".into(), |k| format!("{:.1} MiB", k as f64 / 1024.0));
        let mut v = vec![
            format!(
                "soak seed {}: {:.0} s simulated in {:.0} s ({:.0}× real time), {} people",
                self.options.seed,
                s.sim_s,
                s.wall_s,
                s.sim_s / s.wall_s.max(1e-9),
                self.options.people
            ),
            format!(
                "  goals {}: reached {}, aborted {} {:?}, unfinished {}; mean time to goal {}",
                s.goals,
                s.reached,
                s.aborted.values().sum::<usize>(),
                s.aborted,
                s.unfinished,
                s.mean_time_to_goal_s
                    .map_or("-".into(), |t| format!("{t:.1} s"))
            ),
            format!(
                "  contacts: {} with people ({} by the chair), {} with walls",
                s.collisions, s.collisions_by_wheelchair, s.wall_collisions
            ),
            format!(
                "  memory: RSS after warm-up {}, peak {}, last {} (growth bound {} MiB); \
                 second half's slope {}",
                kib(s.rss_warm_kib),
                kib(s.rss_peak_kib),
                kib(s.rss_last_kib),
                self.bounds.rss_growth_kib / 1024,
                s.rss_slope_kib_per_h
                    .map_or("?".into(), |k| format!("{:+.1} MiB/h", k / 1024.0))
            ),
            format!(
                "  buffers (max / bound): planner nodes {}/{}, tracks {}/{}, leg log steps {}/{}, \
                 leg samples {}/{}",
                s.max_planner_nodes,
                self.bounds.planner_nodes,
                s.max_tracks,
                self.bounds.tracks,
                s.max_log_steps,
                self.bounds.log_steps,
                s.max_record_samples,
                self.bounds.record_samples
            ),
            format!(
                "  non-finite outputs: {}",
                if self.nonfinite.is_clean() {
                    "none"
                } else {
                    "SOME"
                }
            ),
        ];
        if self.failures.is_empty() {
            v.push("  PASSED".into());
        } else {
            v.extend(self.failures.iter().map(|f| format!("  FAILED: {f}")));
        }
        v
    }

    /// Writes `soak.json` into `dir`.
    pub fn write_json(&self, dir: &Path) -> anyhow::Result<std::path::PathBuf> {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        let path = dir.join("soak.json");
        let text = serde_json::to_string_pretty(self)?;
        std::fs::write(&path, text + "\n")
            .with_context(|| format!("writing {}", path.display()))?;
        Ok(path)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_room_is_valid_and_its_goals_are_free() {
        let s = soak_scenario(3, 20).unwrap();
        assert_eq!(s.pedestrians.len(), 20);
        assert!(s.world.disc_is_free(s.start.position(), 0.45));
        assert!(s.world.clearance(s.goal) >= GOAL_WALL_CLEARANCE);
        for p in &s.pedestrians {
            assert!(s.world.clearance(p.position) >= 0.5);
            assert!((p.goal.unwrap() - s.goal).norm() >= GOAL_CLEARANCE);
        }
        assert_eq!(soak_scenario(3, 20).unwrap(), s, "deterministic for a seed");
    }

    fn samples(rss: &[u64], nodes: usize) -> Vec<SizeSample> {
        rss.iter()
            .enumerate()
            .map(|(i, &k)| SizeSample {
                t_s: i as f64 * 10.0,
                wall_s: 0.0,
                rss_kib: Some(k),
                planner_nodes: nodes,
                planner_edges: 0,
                planner_queue: 0,
                tracks: 5,
                log_steps: 10,
                record_samples: 10,
            })
            .collect()
    }

    #[test]
    fn growth_after_the_warm_up_and_a_broken_bound_fail_the_soak() {
        let opts = SoakOptions {
            duration_s: 100.0,
            ..SoakOptions::default()
        };
        let bounds = Bounds {
            rss_growth_kib: 1000,
            planner_nodes: 3000,
            tracks: 60,
            log_steps: 700,
            record_samples: 1300,
        };
        let clean = NonFinite::default();
        let legs = [Leg {
            goal: [1.0, 1.0],
            start_s: 0.0,
            end_s: 50.0,
            outcome: Outcome::Reached {
                time_to_goal_s: 40.0,
            },
            collisions: 0,
            collisions_by_wheelchair: 0,
            wall_collisions: 0,
            min_distance_m: None,
            replans: 0,
        }];
        let check = |rss: &[u64], nodes: usize, nonfinite: &NonFinite| {
            let s = samples(rss, nodes);
            let sum = summarise(&legs, &s, &opts, 1.0);
            failures(&sum, &s, nonfinite, &bounds, &opts)
        };
        // A big warm-up, then flat within the bound: passes.
        let flat = [
            1000, 50_000, 50_200, 50_100, 50_900, 50_400, 50_300, 50_800, 50_500, 50_600,
        ];
        assert!(check(&flat, 2500, &clean).is_empty());
        // Creeping past the bound after the warm-up: fails, naming the growth.
        let creeping = [
            1000, 50_000, 50_200, 50_400, 50_600, 50_800, 51_000, 51_200, 51_400,
        ];
        let f = check(&creeping, 2500, &clean);
        assert_eq!(f.len(), 1, "{f:?}");
        assert!(f[0].contains("grew 1200 KiB"), "{f:?}");
        // A graph over max_nodes, and a NaN command: each fails.
        let f = check(&flat, 3001, &clean);
        assert!(f[0].starts_with("planner graph nodes: 3001"), "{f:?}");
        let mut nan = NonFinite::default();
        nan.controller(
            3.0,
            &folla_controller::ControllerOutput::Cmd(folla_controller::CmdVel::Plain(
                folla_msgs::geometry_msgs::Twist {
                    linear: folla_msgs::geometry_msgs::Vector3::new(f64::NAN, 0.0, 0.0),
                    ..Default::default()
                },
            )),
        );
        let f = check(&flat, 2500, &nan);
        let rising = samples(&creeping, 2500);
        let slope = rss_slope(&rising[1..]).unwrap();
        assert!((slope - 200.0 * 360.0).abs() < 1e-6, "{slope}"); // 200 KiB per 10 s
        assert!(f[0].starts_with("non-finite outputs: 1 /cmd_vel"), "{f:?}");
    }

    #[test]
    fn rss_is_read_on_linux() {
        let k = rss_kib().expect("/proc/self/status has VmRSS");
        assert!(k > 100, "{k} KiB");
    }
}
