//! Replay (`launch_scripts/replay RUN.mcap --out DIR`): a DDS run's recorded inputs fed again
//! to the same node cores, headless, and their outputs compared with what the nodes published.
//!
//! A DDS run records every navigation node's inputs as the node handled them (its
//! `~/inputs` records: parameters, messages, ticks, service requests and replies, each with the
//! node clock; see `folla_ros::input_record`) next to the topics. For each node, each run of
//! the node (a restarted node is a new run) is rebuilt from its parameters record and fed its
//! inputs in order; its `/obstacles`, `/plan`, `/cmd_vel_nav` (the controller's) and
//! `/cmd_vel` (the collision monitor's) are compared, message by message
//! in publication order, with the recorded ones, byte for byte (the CDR the node published).
//! Since a core is deterministic, every message must be identical: a difference means some
//! behaviour of the node is not in its core, or the recording is incomplete.
//!
//! Writes `DIR/replay.mcap` (the replayed outputs) and `DIR/replay.json` ([`ReplayReport`]).

use anyhow::{bail, Context as _};
use folla_controller::{CmdVel, ControllerNode, ControllerOutput, ControllerParams};
use folla_msgs::folla_msgs::{InputRecord, ObstacleArray};
use folla_msgs::geometry_msgs::{Twist, TwistStamped};
use folla_msgs::nav_msgs::Path as PathMsg;
use folla_msgs::{cdr, Time};
use folla_perception::{PerceptionNode, PerceptionOutput, PerceptionParams};
use folla_planner::{PlannerNode, PlannerOutput, PlannerParams};
use folla_ros::core::NodeCore;
use folla_ros::input_record::{split_runs, Payload, RecordedInput, RecordedRun};
use folla_safety::{Command, MonitorNode, MonitorOutput, MonitorParams};
use folla_tools::McapRecorder;
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The compared output topics.
pub const OBSTACLES: &str = "/obstacles";
pub const PLAN: &str = "/plan";
pub const CMD_VEL_NAV: &str = "/cmd_vel_nav";
pub const CMD_VEL: &str = "/cmd_vel";

/// One compared topic.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TopicComparison {
    pub topic: String,
    /// Messages in the recording.
    pub recorded: usize,
    /// Messages the cores published in replay.
    pub replayed: usize,
    /// Pairs (in publication order) with the same bytes.
    pub identical: usize,
    /// Pairs with other bytes.
    pub differing: usize,
    /// The index of the first differing pair.
    pub first_difference: Option<usize>,
    /// The largest difference of a differing pair in the message's own units (m, m/s, rad/s,
    /// s; infinite when the shapes differ, e.g. another number of poses).
    pub largest_difference: Option<f64>,
}

/// One node's replay.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct NodeReplay {
    pub node: String,
    /// Runs of the node in the recording (a restart starts a new one).
    pub runs: usize,
    /// Inputs fed.
    pub inputs: usize,
}

/// `replay.json`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ReplayReport {
    pub recording: PathBuf,
    pub nodes: Vec<NodeReplay>,
    pub topics: Vec<TopicComparison>,
}

impl ReplayReport {
    /// The comparison of `topic`.
    pub fn topic(&self, topic: &str) -> Option<&TopicComparison> {
        self.topics.iter().find(|t| t.topic == topic)
    }

    /// Every compared message identical, and as many replayed as recorded.
    pub fn all_identical(&self) -> bool {
        self.topics
            .iter()
            .all(|t| t.differing == 0 && t.recorded == t.replayed && t.identical == t.recorded)
    }
}

/// A node core as replay drives it: built from its run's parameters record, fed each
/// recorded input through [`NodeCore::handle`], its compared outputs picked out.
trait ReplayCore: NodeCore + Sized {
    /// The node name (its records are on `/<NODE>/inputs`).
    const NODE: &'static str;
    fn start(run: &RecordedRun) -> anyhow::Result<Self>;
    /// The compared message of an output, as `(topic, CDR bytes)`; `None` for the others.
    fn compared(out: Self::Output) -> anyhow::Result<Option<(&'static str, Vec<u8>)>>;
}

/// Feeds one recorded input; returns the compared outputs.
fn feed<C: ReplayCore>(
    core: &mut C,
    now: Option<Time>,
    p: &Payload,
) -> anyhow::Result<Vec<(&'static str, Vec<u8>)>> {
    let input = C::Input::from_payload(p)?;
    core.handle(now, input)
        .into_iter()
        .filter_map(|o| C::compared(o).transpose())
        .collect()
}

impl ReplayCore for ControllerNode {
    const NODE: &'static str = "mpc_controller";

    fn start(run: &RecordedRun) -> anyhow::Result<Self> {
        let params: ControllerParams = run.parameters_as()?;
        Ok(ControllerNode::new(params)?)
    }

    fn compared(out: ControllerOutput) -> anyhow::Result<Option<(&'static str, Vec<u8>)>> {
        Ok(match out {
            ControllerOutput::Cmd(CmdVel::Plain(m)) => Some((CMD_VEL_NAV, cdr::to_vec(&m)?)),
            ControllerOutput::Cmd(CmdVel::Stamped(m)) => Some((CMD_VEL_NAV, cdr::to_vec(&m)?)),
            _ => None,
        })
    }
}

impl ReplayCore for MonitorNode {
    const NODE: &'static str = "collision_monitor";

    fn start(run: &RecordedRun) -> anyhow::Result<Self> {
        let params: MonitorParams = run.parameters_as()?;
        Ok(MonitorNode::new(params)?)
    }

    fn compared(out: MonitorOutput) -> anyhow::Result<Option<(&'static str, Vec<u8>)>> {
        Ok(match out {
            MonitorOutput::Cmd(Command::Plain(m)) => Some((CMD_VEL, cdr::to_vec(&m)?)),
            MonitorOutput::Cmd(Command::Stamped(m)) => Some((CMD_VEL, cdr::to_vec(&m)?)),
            _ => None,
        })
    }
}

impl ReplayCore for PlannerNode {
    const NODE: &'static str = "global_planner";

    fn start(run: &RecordedRun) -> anyhow::Result<Self> {
        let params: PlannerParams = run.parameters_as()?;
        Ok(PlannerNode::new(params))
    }

    fn compared(out: PlannerOutput) -> anyhow::Result<Option<(&'static str, Vec<u8>)>> {
        Ok(match out {
            PlannerOutput::Plan(m) => Some((PLAN, cdr::to_vec(&m)?)),
            _ => None,
        })
    }
}

impl ReplayCore for PerceptionNode {
    const NODE: &'static str = "perception";

    fn start(run: &RecordedRun) -> anyhow::Result<Self> {
        let params: PerceptionParams = run.parameters_as()?;
        Ok(PerceptionNode::new(params)?)
    }

    fn compared(out: PerceptionOutput) -> anyhow::Result<Option<(&'static str, Vec<u8>)>> {
        Ok(match out {
            PerceptionOutput::Obstacles(m) => Some((OBSTACLES, cdr::to_vec(&m)?)),
            _ => None,
        })
    }
}

/// What a recording holds: each node's input records, each output topic's messages.
#[derive(Default)]
struct Recording {
    inputs: BTreeMap<String, Vec<InputRecord>>,
    outputs: BTreeMap<&'static str, Vec<Vec<u8>>>,
    /// The recorded type of `/cmd_vel` (Twist or TwistStamped).
    cmd_vel_type: Option<String>,
}

fn read_recording(path: &Path) -> anyhow::Result<Recording> {
    let bytes = std::fs::read(path).with_context(|| format!("reading {}", path.display()))?;
    let mut rec = Recording::default();
    let stream = mcap::MessageStream::new(&bytes)
        .with_context(|| format!("{}: not an MCAP file", path.display()))?;
    for m in stream {
        let m = m.with_context(|| format!("{}: unreadable record", path.display()))?;
        let topic = m.channel.topic.as_str();
        if let Some(node) = topic
            .strip_suffix("/inputs")
            .map(|n| n.trim_start_matches('/'))
        {
            let r: InputRecord = cdr::from_slice(&m.data)
                .with_context(|| format!("{topic}: an input record does not decode"))?;
            rec.inputs.entry(node.to_string()).or_default().push(r);
            continue;
        }
        let key = match topic {
            OBSTACLES => OBSTACLES,
            PLAN => PLAN,
            CMD_VEL | CMD_VEL_NAV => {
                if let Some(s) = &m.channel.schema {
                    rec.cmd_vel_type = Some(s.name.clone());
                }
                if topic == CMD_VEL {
                    CMD_VEL
                } else {
                    CMD_VEL_NAV
                }
            }
            _ => continue,
        };
        rec.outputs.entry(key).or_default().push(m.data.to_vec());
    }
    Ok(rec)
}

/// Replays one node's records; `None` when the recording has none of it.
/// The replayed messages of each compared topic, with the node time they were output at, ns.
type Replayed = BTreeMap<&'static str, Vec<(u64, Vec<u8>)>>;

fn replay_node<C: ReplayCore>(
    rec: &Recording,
    outputs: &mut Replayed,
) -> anyhow::Result<Option<NodeReplay>> {
    let Some(records) = rec.inputs.get(C::NODE) else {
        return Ok(None);
    };
    let runs =
        split_runs(records.iter().cloned()).with_context(|| format!("/{}/inputs", C::NODE))?;
    let mut fed = 0;
    for run in &runs {
        let mut core = C::start(run).with_context(|| format!("{}: parameters", C::NODE))?;
        for (now, p) in &run.inputs {
            let out = feed(&mut core, *now, p)
                .with_context(|| format!("{}: input {fed} ({})", C::NODE, p.input))?;
            let stamp = now.map_or(0, |t| t.as_nanos().max(0) as u64);
            for (topic, data) in out {
                outputs.entry(topic).or_default().push((stamp, data));
            }
            fed += 1;
        }
    }
    Ok(Some(NodeReplay {
        node: C::NODE.to_string(),
        runs: runs.len(),
        inputs: fed,
    }))
}

/// Replays `mcap` and writes `out/replay.mcap` and `out/replay.json`.
pub fn replay(mcap: &Path, out: &Path) -> anyhow::Result<ReplayReport> {
    let rec = read_recording(mcap)?;
    if rec.inputs.is_empty() {
        bail!(
            "{}: no input records (/<node>/inputs): the run was recorded without \
             record_inputs (run_scenario sets it when it records)",
            mcap.display()
        );
    }
    let mut outputs = Replayed::new();
    let mut nodes = Vec::new();
    nodes.extend(replay_node::<PerceptionNode>(&rec, &mut outputs)?);
    nodes.extend(replay_node::<PlannerNode>(&rec, &mut outputs)?);
    nodes.extend(replay_node::<ControllerNode>(&rec, &mut outputs)?);
    nodes.extend(replay_node::<MonitorNode>(&rec, &mut outputs)?);
    let topics = [OBSTACLES, PLAN, CMD_VEL_NAV, CMD_VEL]
        .into_iter()
        .filter(|t| rec.outputs.contains_key(t) || outputs.contains_key(t))
        .map(|t| {
            let replayed: Vec<&[u8]> = outputs
                .get(t)
                .map_or_else(Vec::new, |v| v.iter().map(|(_, d)| d.as_slice()).collect());
            let recorded: Vec<&[u8]> = rec
                .outputs
                .get(t)
                .map_or_else(Vec::new, |v| v.iter().map(Vec::as_slice).collect());
            compare(t, &recorded, &replayed)
        })
        .collect();
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    write_mcap(&out.join("replay.mcap"), &rec, &outputs)?;
    let report = ReplayReport {
        recording: mcap.to_path_buf(),
        nodes,
        topics,
    };
    let json = serde_json::to_string_pretty(&report)?;
    std::fs::write(out.join("replay.json"), json + "\n")
        .with_context(|| format!("writing {}", out.join("replay.json").display()))?;
    Ok(report)
}

fn write_mcap(path: &Path, rec: &Recording, outputs: &Replayed) -> anyhow::Result<()> {
    let cmd_type = rec
        .cmd_vel_type
        .clone()
        .unwrap_or_else(|| "geometry_msgs/msg/Twist".to_string());
    let types = [
        (OBSTACLES, "folla_msgs/msg/ObstacleArray".to_string()),
        (PLAN, "nav_msgs/msg/Path".to_string()),
        (CMD_VEL_NAV, cmd_type.clone()),
        (CMD_VEL, cmd_type),
    ];
    let file =
        std::fs::File::create(path).with_context(|| format!("creating {}", path.display()))?;
    let channels = types.iter().map(|(t, ty)| (*t, ty.as_str()));
    let mut w = McapRecorder::with_channels(std::io::BufWriter::new(file), channels)?;
    for (topic, msgs) in outputs {
        let ch = w.channel(topic).context("replay channel")?;
        for (t, data) in msgs {
            w.write(ch, *t, *t, data)?;
        }
    }
    w.finish()?;
    Ok(())
}

/// Compares one topic's recorded and replayed messages pair by pair.
fn compare(topic: &str, a: &[&[u8]], b: &[&[u8]]) -> TopicComparison {
    let mut c = TopicComparison {
        topic: topic.to_string(),
        recorded: a.len(),
        replayed: b.len(),
        identical: 0,
        differing: 0,
        first_difference: None,
        largest_difference: None,
    };
    for (i, (x, y)) in a.iter().zip(b).enumerate() {
        if x == y {
            c.identical += 1;
            continue;
        }
        c.differing += 1;
        c.first_difference.get_or_insert(i);
        let d = difference(topic, x, y);
        c.largest_difference = Some(c.largest_difference.map_or(d, |m| m.max(d)));
    }
    c
}

/// How far apart two messages of `topic` are, in the message's units (see
/// [`TopicComparison::largest_difference`]).
fn difference(topic: &str, a: &[u8], b: &[u8]) -> f64 {
    let d = match topic {
        CMD_VEL | CMD_VEL_NAV => twist_difference(a, b),
        PLAN => path_difference(a, b),
        OBSTACLES => obstacles_difference(a, b),
        _ => None,
    };
    d.unwrap_or(f64::INFINITY)
}

fn twist_of(data: &[u8]) -> Option<Twist> {
    cdr::from_slice::<Twist>(data)
        .ok()
        .or_else(|| cdr::from_slice::<TwistStamped>(data).ok().map(|s| s.twist))
}

fn twist_difference(a: &[u8], b: &[u8]) -> Option<f64> {
    let (a, b) = (twist_of(a)?, twist_of(b)?);
    Some(
        (a.linear.x - b.linear.x)
            .abs()
            .max((a.angular.z - b.angular.z).abs()),
    )
}

fn path_difference(a: &[u8], b: &[u8]) -> Option<f64> {
    let (a, b): (PathMsg, PathMsg) = (cdr::from_slice(a).ok()?, cdr::from_slice(b).ok()?);
    if a.poses.len() != b.poses.len() {
        return Some(f64::INFINITY);
    }
    let stamps = (a.header.stamp.as_seconds() - b.header.stamp.as_seconds()).abs();
    Some(a.poses.iter().zip(&b.poses).fold(stamps, |m, (p, q)| {
        let (u, v) = (&p.pose.position, &q.pose.position);
        let dt = (p.header.stamp.as_seconds() - q.header.stamp.as_seconds()).abs();
        m.max((u.x - v.x).hypot(u.y - v.y)).max(dt)
    }))
}

fn obstacles_difference(a: &[u8], b: &[u8]) -> Option<f64> {
    let (a, b): (ObstacleArray, ObstacleArray) =
        (cdr::from_slice(a).ok()?, cdr::from_slice(b).ok()?);
    if a.obstacles.len() != b.obstacles.len() {
        return Some(f64::INFINITY);
    }
    Some(
        a.obstacles
            .iter()
            .zip(&b.obstacles)
            .fold(0.0, |m: f64, (o, p)| {
                if o.id != p.id {
                    return f64::INFINITY;
                }
                let dp = (o.position.x - p.position.x).hypot(o.position.y - p.position.y);
                let dv = (o.velocity.x - p.velocity.x).hypot(o.velocity.y - p.velocity.y);
                m.max(dp).max(dv).max((o.radius - p.radius).abs())
            }),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use folla_types::Twist2;

    fn slices(v: &[Vec<u8>]) -> Vec<&[u8]> {
        v.iter().map(Vec::as_slice).collect()
    }

    #[test]
    fn comparison_counts_pairs_and_measures_the_largest_difference() {
        let tw =
            |v: f64| cdr::to_vec(&folla_ros::convert::twist::twist(&Twist2::new(v, 0.0))).unwrap();
        let rec = vec![tw(0.1), tw(0.2), tw(0.3)];
        let rep = vec![tw(0.1), tw(0.25), tw(0.3), tw(0.4)];
        let (rec, rep) = (slices(&rec), slices(&rep));
        let c = compare(CMD_VEL, &rec, &rep);
        assert_eq!(
            (c.recorded, c.replayed, c.identical, c.differing),
            (3, 4, 2, 1)
        );
        assert_eq!(c.first_difference, Some(1));
        assert!((c.largest_difference.unwrap() - 0.05).abs() < 1e-12);
        let same = compare(CMD_VEL, &rec, &rec);
        let report = ReplayReport {
            recording: PathBuf::new(),
            nodes: vec![],
            topics: vec![same],
        };
        assert!(report.all_identical());
    }
}
