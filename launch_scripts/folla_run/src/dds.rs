//! The DDS run (`run_scenario` without `--headless`): every node its own process — the
//! simulated driver, perception, planner, controller and the MCAP recorder — talking over DDS,
//! started with `params/<node>.yaml` plus the scenario's overrides and `use_sim_time:=true`.
//!
//! The runner itself is one more ROS 2 node (`/run_scenario`): it waits until the navigation
//! nodes are on the graph, starts the simulator, publishes the goal on `/goal_pose` at
//! [`GOAL_TIME`] of sim time, prints a progress line, injects the faults it was asked for
//! (kill a node, restart it), and records what the nodes report (`/plan`, the controller's and
//! the planner's `~/diagnostics`) into the same [`RunLog`] the headless runner fills, so
//! report.json and the plots are made by the same code. Ground truth (collisions, distances,
//! time to goal) comes from the simulator's own record, written when its run ends.
//!
//! Isolation is the caller's: `launch_scripts/run_scenario` runs this inside
//! `launch_scripts/netns` (a private network namespace), so all of these processes share a
//! loopback-only network.

use crate::headless::{Variant, GOAL_TIME};
use crate::log::{Limits, RunLog};
use crate::node_params::{self, RunParams};
use anyhow::{bail, Context as _};
use folla_msgs::diagnostic_msgs::DiagnosticArray;
use folla_msgs::folla_msgs::ObstacleArray;
use folla_msgs::geometry_msgs::PoseStamped;
use folla_msgs::nav_msgs::{Odometry, Path as PathMsg};
use folla_msgs::RosMessage;
use folla_ros::ros2_client::{Publisher, Subscription};
use folla_ros::{convert, qos, NodeRuntime, NodeSetup};
use folla_sim::{scenario::Scenario, RunReport, Sample};
use folla_types::{NodeParameters, ParamError};
use futures::StreamExt;
use serde::{Deserialize, Serialize};
use std::ffi::OsString;
use std::fs::File;
use std::io::{IsTerminal, Write as _};
use std::path::{Path, PathBuf};
use std::process::{Command, ExitStatus, Stdio};
use std::time::{Duration, Instant};

/// The runner's node name.
pub const NODE: &str = "run_scenario";

/// How long the runner waits for the navigation nodes to appear on the graph, wall s.
const STARTUP_TIMEOUT: Duration = Duration::from_secs(60);
/// The goal is published again when no `/plan` answered it within this much sim time, s
/// (`/goal_pose` is volatile: a planner that matched late has not seen it).
const GOAL_RETRY: f64 = 3.0;
/// Wall time a node gets to stop after SIGINT before SIGKILL.
const STOP_GRACE: Duration = Duration::from_secs(5);

/// One of the processes of a run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Role {
    Perception,
    Planner,
    Controller,
    /// The collision monitor (unless the run has none).
    Monitor,
    Recorder,
    Sim,
}

impl Role {
    /// The executable.
    pub fn binary(self) -> &'static str {
        match self {
            Role::Perception => "folla_perception",
            Role::Planner => "folla_planner",
            Role::Controller => "folla_controller",
            Role::Monitor => "folla_safety",
            Role::Recorder => "folla_record",
            Role::Sim => "folla_sim",
        }
    }

    /// The ROS node name (and the parameter file's stem).
    pub fn node(self) -> &'static str {
        match self {
            Role::Perception => node_params::PERCEPTION_NODE.0,
            Role::Planner => node_params::PLANNER_NODE.0,
            Role::Controller => node_params::CONTROLLER_NODE.0,
            Role::Monitor => node_params::MONITOR_NODE.0,
            Role::Recorder => "recorder",
            Role::Sim => node_params::SIM_NODE.0,
        }
    }

    fn params_file(self) -> Option<&'static str> {
        match self {
            Role::Perception => Some(node_params::PERCEPTION_NODE.1),
            Role::Planner => Some(node_params::PLANNER_NODE.1),
            Role::Controller => Some(node_params::CONTROLLER_NODE.1),
            Role::Monitor => Some(node_params::MONITOR_NODE.1),
            Role::Sim => Some(node_params::SIM_NODE.1),
            Role::Recorder => None,
        }
    }

    /// `perception`, `planner`, `controller` (what `--kill` takes).
    pub fn parse(s: &str) -> Option<Role> {
        match s {
            "perception" => Some(Role::Perception),
            "planner" | "global_planner" => Some(Role::Planner),
            "controller" | "mpc_controller" => Some(Role::Controller),
            _ => None,
        }
    }
}

/// A fault to inject: kill a navigation node at a sim time (SIGKILL: it dies, it does not
/// shut down), and optionally start it again later.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Fault {
    pub node: Role,
    /// Sim time of the kill, s.
    pub kill_at: f64,
    /// Sim time of the restart, s (None: it stays dead).
    pub restart_at: Option<f64>,
}

impl Fault {
    /// `NODE@T` or `NODE@T:RESTART`, e.g. `planner@8` or `controller@6:8`.
    pub fn parse(text: &str) -> anyhow::Result<Fault> {
        let (node, times) = text
            .split_once('@')
            .context("a fault is NODE@T or NODE@T:RESTART_T")?;
        let node = Role::parse(node)
            .with_context(|| format!("`{node}`: perception, planner or controller"))?;
        let time = |s: &str| -> anyhow::Result<f64> {
            s.parse::<f64>()
                .ok()
                .filter(|t| t.is_finite() && *t >= 0.0)
                .with_context(|| format!("`{s}`: a time in s (≥ 0)"))
        };
        let (kill_at, restart_at) = match times.split_once(':') {
            Some((k, r)) => (time(k)?, Some(time(r)?)),
            None => (time(times)?, None),
        };
        if restart_at.is_some_and(|r| r <= kill_at) {
            bail!("`{text}`: the restart must come after the kill");
        }
        Ok(Fault {
            node,
            kill_at,
            restart_at,
        })
    }
}

/// How the progress line is shown.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Progress {
    Off,
    /// One line every few seconds (logs, CI).
    Lines,
    /// One line rewritten in place (a terminal).
    Tty,
}

impl Progress {
    /// `Tty` when stderr is a terminal, else `Lines`.
    pub fn auto() -> Self {
        if std::io::stderr().is_terminal() {
            Progress::Tty
        } else {
            Progress::Lines
        }
    }
}

/// Options of a DDS run.
#[derive(Debug, Clone)]
pub struct DdsOptions {
    /// Where the five executables are.
    pub bin_dir: PathBuf,
    /// `params/`.
    pub params_dir: PathBuf,
    /// The run's folder (logs, run.mcap, the simulator's record).
    pub out: PathBuf,
    /// Write `out/run.mcap`.
    pub record: bool,
    pub progress: Progress,
    pub faults: Vec<Fault>,
    /// Secured run: every node (and the runner) uses its enclave of this SROS2 keystore,
    /// with `ROS_SECURITY_STRATEGY=Enforce`.
    pub keystore: Option<PathBuf>,
}

/// The keystore script (`launch_scripts/keystore`): `FOLLA_KEYSTORE_SCRIPT`, else the one of
/// the source tree this runner was built from.
fn keystore_script() -> PathBuf {
    std::env::var_os("FOLLA_KEYSTORE_SCRIPT").map_or_else(
        || Path::new(env!("CARGO_MANIFEST_DIR")).join("../keystore"),
        PathBuf::from,
    )
}

/// Creates (or completes) an SROS2 keystore with an enclave for every node in `dir`, with
/// `launch_scripts/keystore` (openssl), and returns its absolute path.
pub fn make_keystore(dir: &Path) -> anyhow::Result<PathBuf> {
    let script = keystore_script();
    let out = Command::new(&script)
        .arg(dir)
        .output()
        .with_context(|| format!("running {}", script.display()))?;
    if !out.status.success() {
        bail!(
            "{} {} failed ({}): {}",
            script.display(),
            dir.display(),
            out.status,
            String::from_utf8_lossy(&out.stderr).trim()
        );
    }
    std::fs::canonicalize(dir).with_context(|| format!("keystore {}", dir.display()))
}

/// Turns SROS2 security on for this process and the nodes it starts: each node's enclave
/// is its own name (any enclave override of the caller's environment is dropped).
fn secure_environment(keystore: &Path) {
    use folla_ros::security::{ENV_ENABLE, ENV_ENCLAVE_OVERRIDE, ENV_KEYSTORE, ENV_STRATEGY};
    // Called before the runner starts any thread (its tokio runtime comes next).
    std::env::set_var(ENV_ENABLE, "true");
    std::env::set_var(ENV_STRATEGY, "Enforce");
    std::env::set_var(ENV_KEYSTORE, keystore);
    std::env::remove_var(ENV_ENCLAVE_OVERRIDE);
}

/// What a DDS run leaves besides the log.
#[derive(Debug, Clone, Serialize)]
pub struct DdsRun {
    pub log: RunLog,
    /// `out/run.mcap` when recorded.
    pub mcap: Option<PathBuf>,
    /// Every process's exit, in start order: (role, exit code, None when killed by a signal).
    pub exits: Vec<(Role, Option<i32>)>,
    /// What the runner did and saw, with sim times ("kill planner", "goal sent", ...).
    pub events: Vec<(f64, String)>,
    /// Wall time of the whole run, s.
    pub wall_s: f64,
}

/// The runner node's parameters: none of its own (it has `use_sim_time`).
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RunnerParams {}

impl NodeParameters for RunnerParams {
    fn validate(&self) -> Result<(), ParamError> {
        Ok(())
    }
}

/// One child process, its command line kept for a restart.
struct Proc {
    role: Role,
    argv: Vec<OsString>,
    log: PathBuf,
    child: Option<std::process::Child>,
    exits: Vec<Option<i32>>,
}

impl Proc {
    fn spawn(role: Role, argv: Vec<OsString>, log: PathBuf) -> anyhow::Result<Proc> {
        let mut p = Proc {
            role,
            argv,
            log,
            child: None,
            exits: Vec::new(),
        };
        p.start()?;
        Ok(p)
    }

    fn start(&mut self) -> anyhow::Result<()> {
        use std::os::unix::process::CommandExt as _;
        let log = File::options()
            .create(true)
            .append(true)
            .open(&self.log)
            .with_context(|| format!("opening {}", self.log.display()))?;
        let (program, args) = self.argv.split_first().context("empty command line")?;
        let mut cmd = Command::new(program);
        cmd.args(args)
            .stdin(Stdio::null())
            .stdout(log.try_clone()?)
            .stderr(log)
            .env(
                "RUST_LOG",
                std::env::var("FOLLA_NODE_LOG")
                    .unwrap_or_else(|_| "info,rustdds=off,ros2_client=error".into()),
            );
        // SAFETY: prctl is async-signal-safe; it only asks the kernel to kill the child when
        // the runner dies, so no node outlives a crashed or killed runner.
        unsafe {
            cmd.pre_exec(|| {
                if libc::prctl(libc::PR_SET_PDEATHSIG, libc::SIGKILL) != 0 {
                    return Err(std::io::Error::last_os_error());
                }
                Ok(())
            });
        }
        let child = cmd
            .spawn()
            .with_context(|| format!("starting {}", Path::new(program).display()))?;
        self.child = Some(child);
        Ok(())
    }

    fn signal(&self, sig: libc::c_int) {
        if let Some(c) = &self.child {
            if let Ok(pid) = libc::pid_t::try_from(c.id()) {
                // SAFETY: kill(2) on our own child's pid.
                unsafe {
                    libc::kill(pid, sig);
                }
            }
        }
    }

    /// Has it exited on its own? Records the exit.
    fn poll(&mut self) -> Option<ExitStatus> {
        let status = self.child.as_mut()?.try_wait().ok()??;
        self.child = None;
        self.exits.push(status.code());
        Some(status)
    }

    fn is_running(&mut self) -> bool {
        self.poll();
        self.child.is_some()
    }

    /// SIGKILL and reap (a fault).
    fn kill(&mut self) {
        if let Some(mut c) = self.child.take() {
            let _ = c.kill();
            let status = c.wait().ok();
            self.exits.push(status.and_then(|s| s.code()));
        }
    }

    /// SIGINT, wait up to `grace`, then SIGKILL.
    async fn stop(&mut self, grace: Duration) {
        if !self.is_running() {
            return;
        }
        self.signal(libc::SIGINT);
        let until = Instant::now() + grace;
        while Instant::now() < until {
            if !self.is_running() {
                return;
            }
            tokio::time::sleep(Duration::from_millis(50)).await;
        }
        tracing::warn!(
            "{} did not stop within {grace:?}: killed",
            self.role.binary()
        );
        self.kill();
    }
}

/// `out/params.yaml`: `use_sim_time` (and `record_inputs` when recording) for the nodes the
/// simulator drives, and the scenario's
/// `parameters:` (with `--set` applied) for every node, in the ROS 2 parameter file format.
fn write_overrides(scenario: &Scenario, path: &Path, record: bool) -> anyhow::Result<()> {
    let mut doc = serde_yaml_ng::Mapping::new();
    for role in [
        Role::Perception,
        Role::Planner,
        Role::Controller,
        Role::Monitor,
        Role::Sim,
    ] {
        let mut params = serde_yaml_ng::Mapping::new();
        if role != Role::Sim {
            params.insert("use_sim_time".into(), true.into());
            // What replay needs: every input as the node handled it, in run.mcap.
            params.insert("record_inputs".into(), record.into());
        }
        for (name, value) in scenario.parameters.get(role.node()).into_iter().flatten() {
            params.insert(name.as_str().into(), value.clone());
        }
        let mut section = serde_yaml_ng::Mapping::new();
        section.insert("ros__parameters".into(), params.into());
        doc.insert(role.node().into(), section.into());
    }
    let text = format!(
        "# Written by run_scenario: use_sim_time and the scenario's overrides, applied after \
         params/<node>.yaml.\n{}",
        serde_yaml_ng::to_string(&doc)?
    );
    std::fs::write(path, text).with_context(|| format!("writing {}", path.display()))
}

/// The command line of one process.
fn command_line(
    role: Role,
    scenario_file: &Path,
    opts: &DdsOptions,
    overrides: &Path,
    collision_monitor: bool,
) -> Vec<OsString> {
    let mut argv: Vec<OsString> = vec![opts.bin_dir.join(role.binary()).into()];
    match role {
        Role::Sim => {
            argv.push(scenario_file.into());
            argv.push("--report".into());
            argv.push(opts.out.join("sim_report.json").into());
            argv.push("--record".into());
            argv.push(opts.out.join("ground_truth.json").into());
        }
        Role::Recorder => {
            argv.push("--out".into());
            argv.push(opts.out.join("run.mcap").into());
        }
        _ => {}
    }
    argv.push("--ros-args".into());
    if let Some(f) = role.params_file() {
        let file = opts.params_dir.join(f);
        if file.exists() {
            argv.push("--params-file".into());
            argv.push(file.into());
        }
    }
    if role == Role::Recorder {
        argv.push("-p".into());
        argv.push("use_sim_time:=true".into());
    } else {
        argv.push("--params-file".into());
        argv.push(overrides.into());
    }
    if role == Role::Controller && !collision_monitor {
        // Without the monitor the controller's command goes straight to the base.
        argv.push("-r".into());
        argv.push("/cmd_vel_nav:=/cmd_vel".into());
    }
    argv
}

/// What the runner hears from the nodes.
enum Heard {
    Plan(Box<PathMsg>),
    ControllerDiag(DiagnosticArray),
    PlannerDiag(DiagnosticArray),
    MonitorState(DiagnosticArray),
    Odom(Box<Odometry>),
    Pedestrians(ObstacleArray),
}

/// `sub`'s messages as [`Heard`] (unreadable samples skipped).
fn tagged<M: RosMessage + Send + Sync + 'static>(
    sub: &Subscription<M>,
    tag: fn(M) -> Heard,
) -> futures::stream::BoxStream<'_, Heard> {
    sub.async_stream()
        .filter_map(move |m| async move { m.ok().map(|(x, _)| tag(x)) })
        .boxed()
}

/// The live state the progress line shows.
#[derive(Default)]
struct Live {
    t: f64,
    position: Option<(f64, f64)>,
    closest: Option<f64>,
    last_print: Option<Instant>,
}

impl Live {
    fn line(&self, goal: (f64, f64), replans: usize) -> String {
        let to_goal = self.position.map_or("   ?  ".to_string(), |(x, y)| {
            format!("{:5.2} m", (goal.0 - x).hypot(goal.1 - y))
        });
        let closest = self
            .closest
            .map_or("   ?  ".to_string(), |d| format!("{d:5.2} m"));
        format!(
            "t {:6.1} s | to goal {to_goal} | closest pedestrian so far {closest} | replans {}",
            self.t, replans
        )
    }
}

/// Runs `scenario` (loaded from `scenario_file`, `--set` already applied) over DDS.
pub fn run(
    scenario_file: &Path,
    scenario: &Scenario,
    params: &RunParams,
    opts: &DdsOptions,
) -> anyhow::Result<DdsRun> {
    let monitor = params.collision_monitor.is_some().then_some(Role::Monitor);
    for role in [
        Role::Perception,
        Role::Planner,
        Role::Controller,
        Role::Sim,
        Role::Recorder,
    ]
    .into_iter()
    .chain(monitor)
    {
        let bin = opts.bin_dir.join(role.binary());
        if !bin.is_file() {
            bail!(
                "{} not found: build it (cargo build --release -p folla_perception -p \
                 folla_planner -p folla_controller -p folla_safety -p folla_sim -p folla_tools) \
                 or pass --bin-dir",
                bin.display()
            );
        }
    }
    std::fs::create_dir_all(opts.out.join("logs"))
        .with_context(|| format!("creating {}", opts.out.display()))?;
    if let Some(k) = &opts.keystore {
        secure_environment(k);
    }
    let rt = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()
        .context("tokio runtime")?;
    let result = rt.block_on(run_async(scenario_file, scenario, params, opts));
    rt.shutdown_timeout(Duration::from_millis(200));
    result
}

async fn run_async(
    scenario_file: &Path,
    scenario: &Scenario,
    params: &RunParams,
    opts: &DdsOptions,
) -> anyhow::Result<DdsRun> {
    let started = Instant::now();
    let overrides = opts.out.join("params.yaml");
    write_overrides(scenario, &overrides, opts.record)?;
    for f in ["sim_report.json", "ground_truth.json", "run.mcap"] {
        let _ = std::fs::remove_file(opts.out.join(f));
    }

    let setup =
        NodeSetup::<RunnerParams>::from_args(NODE, ["--ros-args", "-p", "use_sim_time:=true"])?;
    let node = NodeRuntime::start(setup)?;
    let collision_monitor = params.collision_monitor.is_some();
    let io = RunnerIo::new(node, opts.record, collision_monitor)?;
    let mut procs = Processes::new(opts, scenario_file, &overrides, collision_monitor);
    let mut events: Vec<(f64, String)> = Vec::new();
    let mut order = vec![Role::Perception, Role::Planner, Role::Controller];
    if collision_monitor {
        order.push(Role::Monitor);
    }
    if opts.record {
        order.insert(0, Role::Recorder);
    }
    for role in order {
        procs.spawn(role)?;
    }
    let waited = wait_for_graph(&io, &mut procs, opts).await?;
    events.push((0.0, format!("nodes up after {waited:.1} s")));
    procs.spawn(Role::Sim)?;

    let mut listener = Listener {
        log: RunLog::new(scenario, Variant::Full, Limits::of(params)),
        live: Live::default(),
        frame: params.controller.global_frame.clone(),
    };
    let goal = (scenario.goal.x, scenario.goal.y);
    let mut goal_sender = GoalSender::default();
    let mut faults = FaultPlan::new(&opts.faults);
    let deadline = Instant::now() + Duration::from_secs_f64(scenario.duration * 2.0 + 60.0);
    let mut tick = tokio::time::interval(Duration::from_millis(20));
    tick.set_missed_tick_behavior(tokio::time::MissedTickBehavior::Skip);
    let mut interrupted = false;
    let stop = io.node.shutdown();
    let clock = io.node.clock();
    let mut heard = io.heard();

    loop {
        tokio::select! {
            _ = stop.wait() => {
                interrupted = true;
                events.push((listener.live.t, "interrupted (SIGINT/SIGTERM)".into()));
                break;
            }
            h = heard.next() => {
                let Some(h) = h else { break };
                listener.on(h, clock.now_secs(), &mut events);
            }
            _ = tick.tick() => {
                if clock.has_time() {
                    let t = clock.now_secs();
                    listener.live.t = t;
                    let plans = listener.log.plans.len();
                    let readers = io.goal_readers();
                    if goal_sender.due(t, readers >= io.want_goal_readers, plans) {
                        let position = folla_types::Vec2::new(goal.0, goal.1);
                        let msg = convert::goal::goal_pose(clock.now(), &listener.frame, position, None);
                        match io.goal_pub.publish(msg) {
                            Ok(()) => {
                                goal_sender.sent(t, plans);
                                events.push((t, format!("goal ({:.2}, {:.2}) sent", goal.0, goal.1)));
                            }
                            Err(e) => events.push((t, format!("/goal_pose: {e:?}"))),
                        }
                    }
                    faults.apply(t, &mut procs, &mut goal_sender, &mut events)?;
                }
                let replans = listener.log.replan_times.len();
                print_progress(opts.progress, &mut listener.live, goal, replans);
                if procs.sim_done() {
                    events.push((listener.live.t, "simulator finished".into()));
                    break;
                }
                if Instant::now() > deadline {
                    events.push((listener.live.t, "runner deadline passed".into()));
                    break;
                }
            }
        }
    }
    if opts.progress == Progress::Tty {
        eprintln!();
    }
    procs.stop_all().await;
    drop(heard);
    let exits = procs.exits();

    let report_path = opts.out.join("sim_report.json");
    let report: RunReport = read_json(&report_path).with_context(|| {
        format!(
            "the simulator left no record{} (see {})",
            if interrupted { " (interrupted)" } else { "" },
            procs.log_of(Role::Sim).display()
        )
    })?;
    let samples: Vec<Sample> = read_json(&opts.out.join("ground_truth.json"))?;
    let mut log = listener.log;
    log.finish_with(report, samples);
    let mcap = opts.out.join("run.mcap");
    Ok(DdsRun {
        log,
        mcap: (opts.record && mcap.exists()).then_some(mcap),
        exits,
        events,
        wall_s: started.elapsed().as_secs_f64(),
    })
}

/// The runner node's publishers and readers.
struct RunnerIo {
    node: NodeRuntime<RunnerParams>,
    /// The goal: reliable (it matches the planner's best-effort reader too), keep last 1.
    goal_pub: Publisher<PoseStamped>,
    plan_sub: Subscription<PathMsg>,
    ctrl_sub: Subscription<DiagnosticArray>,
    plan_diag_sub: Subscription<DiagnosticArray>,
    /// The collision monitor's `~/state` (its counts), when the run has one.
    monitor_sub: Option<Subscription<DiagnosticArray>>,
    odom_sub: Subscription<Odometry>,
    peds_sub: Subscription<ObstacleArray>,
    /// Only to see perception on the graph.
    obstacles_probe: Subscription<ObstacleArray>,
    /// `/goal_pose` readers expected: the planner, and the recorder when recording.
    want_goal_readers: usize,
}

impl RunnerIo {
    fn new(
        mut node: NodeRuntime<RunnerParams>,
        record: bool,
        collision_monitor: bool,
    ) -> anyhow::Result<Self> {
        let monitor_sub = if collision_monitor {
            Some(node.subscription("/collision_monitor/state", qos::diagnostics_reader())?)
        } else {
            None
        };
        Ok(Self {
            monitor_sub,
            goal_pub: node.publisher::<PoseStamped>("/goal_pose", qos::command())?,
            // What the nodes report: reliable readers, deep enough not to lose a step.
            plan_sub: node.subscription::<PathMsg>("/plan", qos::latched())?,
            ctrl_sub: node
                .subscription("/mpc_controller/diagnostics", qos::diagnostics_reader())?,
            plan_diag_sub: node
                .subscription("/global_planner/diagnostics", qos::diagnostics_reader())?,
            odom_sub: node.subscription::<Odometry>("/odom", qos::sensor_subscriber())?,
            peds_sub: node.subscription("/sim/pedestrians", qos::sensor_subscriber())?,
            obstacles_probe: node.subscription("/obstacles", qos::sensor_subscriber())?,
            want_goal_readers: if record { 2 } else { 1 },
            node,
        })
    }

    fn goal_readers(&self) -> usize {
        self.goal_pub.get_subscription_count(self.node.node())
    }

    /// Whether the navigation nodes are on the graph: the planner (and the recorder) read
    /// /goal_pose, the controller writes its diagnostics, perception writes /obstacles.
    fn nodes_up(&self) -> Result<(), String> {
        let goal_readers = self.goal_readers();
        let ctrl = self.ctrl_sub.get_publisher_count(self.node.node());
        let perc = self.obstacles_probe.get_publisher_count(self.node.node());
        if goal_readers >= self.want_goal_readers && ctrl >= 1 && perc >= 1 {
            return Ok(());
        }
        Err(format!(
            "/goal_pose readers {goal_readers}/{}, controller diagnostics {ctrl}/1, \
             /obstacles {perc}/1",
            self.want_goal_readers
        ))
    }

    fn heard(&self) -> futures::stream::SelectAll<futures::stream::BoxStream<'_, Heard>> {
        let monitor = self
            .monitor_sub
            .as_ref()
            .map(|s| tagged(s, Heard::MonitorState));
        futures::stream::select_all(
            [
                tagged(&self.plan_sub, |p| Heard::Plan(Box::new(p))),
                tagged(&self.ctrl_sub, Heard::ControllerDiag),
                tagged(&self.plan_diag_sub, Heard::PlannerDiag),
                tagged(&self.odom_sub, |o| Heard::Odom(Box::new(o))),
                tagged(&self.peds_sub, Heard::Pedestrians),
            ]
            .into_iter()
            .chain(monitor),
        )
    }
}

/// Waits until the navigation nodes are on the graph; the wall seconds it took.
async fn wait_for_graph(
    io: &RunnerIo,
    procs: &mut Processes<'_>,
    opts: &DdsOptions,
) -> anyhow::Result<f64> {
    let started = Instant::now();
    let stop = io.node.shutdown();
    loop {
        let missing = match io.nodes_up() {
            Ok(()) => return Ok(started.elapsed().as_secs_f64()),
            Err(m) => m,
        };
        procs.check_alive()?;
        if started.elapsed() > STARTUP_TIMEOUT || stop.is_triggered() {
            procs.stop_all().await;
            bail!(
                "the nodes did not appear on the graph within {STARTUP_TIMEOUT:?} ({missing}); \
                 logs in {}",
                opts.out.join("logs").display()
            );
        }
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
}

/// The run's child processes.
struct Processes<'a> {
    opts: &'a DdsOptions,
    scenario_file: &'a Path,
    overrides: &'a Path,
    collision_monitor: bool,
    procs: Vec<Proc>,
}

impl<'a> Processes<'a> {
    fn new(
        opts: &'a DdsOptions,
        scenario_file: &'a Path,
        overrides: &'a Path,
        collision_monitor: bool,
    ) -> Self {
        Self {
            opts,
            scenario_file,
            overrides,
            collision_monitor,
            procs: Vec::new(),
        }
    }

    fn log_of(&self, role: Role) -> PathBuf {
        self.opts
            .out
            .join("logs")
            .join(format!("{}.log", role.node()))
    }

    fn spawn(&mut self, role: Role) -> anyhow::Result<()> {
        let argv = command_line(
            role,
            self.scenario_file,
            self.opts,
            self.overrides,
            self.collision_monitor,
        );
        self.procs.push(Proc::spawn(role, argv, self.log_of(role))?);
        Ok(())
    }

    fn get(&mut self, role: Role) -> Option<&mut Proc> {
        self.procs.iter_mut().find(|p| p.role == role)
    }

    /// An error naming the first process that has exited (during start-up, all must run).
    fn check_alive(&mut self) -> anyhow::Result<()> {
        for p in &mut self.procs {
            if !p.is_running() {
                bail!(
                    "{} exited during start-up (see {})",
                    p.role.binary(),
                    p.log.display()
                );
            }
        }
        Ok(())
    }

    fn sim_done(&mut self) -> bool {
        self.get(Role::Sim).is_some_and(|p| !p.is_running())
    }

    /// Stops everyone: the simulator first (it writes its record), the navigation nodes, then
    /// the recorder, which finishes the MCAP file.
    async fn stop_all(&mut self) {
        for role in [
            Role::Sim,
            Role::Controller,
            Role::Monitor,
            Role::Planner,
            Role::Perception,
            Role::Recorder,
        ] {
            let grace = if role == Role::Recorder {
                STOP_GRACE * 3
            } else {
                STOP_GRACE
            };
            if let Some(p) = self.get(role) {
                p.stop(grace).await;
            }
        }
    }

    /// Every process's exits, in start order.
    fn exits(&self) -> Vec<(Role, Option<i32>)> {
        self.procs
            .iter()
            .flat_map(|p| p.exits.iter().map(move |c| (p.role, *c)))
            .collect()
    }
}

/// When the goal goes out: at [`GOAL_TIME`] once the planner reads `/goal_pose`, again after
/// [`GOAL_RETRY`] while no `/plan` answered it (at most 5 times), and anew to a restarted
/// planner.
#[derive(Debug, Default)]
struct GoalSender {
    sent_at: Option<f64>,
    sends: u32,
    /// Plans seen when the goal was last sent.
    plans_at_goal: usize,
}

impl GoalSender {
    fn due(&self, t: f64, readers_matched: bool, plans: usize) -> bool {
        match self.sent_at {
            None => t >= GOAL_TIME && readers_matched,
            Some(at) => plans == self.plans_at_goal && t >= at + GOAL_RETRY && self.sends < 5,
        }
    }

    fn sent(&mut self, t: f64, plans: usize) {
        self.sends += 1;
        self.sent_at = Some(t);
        self.plans_at_goal = plans;
    }

    /// A new planner has no goal (`/goal_pose` is volatile): give it again.
    fn reset(&mut self) {
        *self = Self::default();
    }
}

/// The `--fault` kills and restarts, each done once when its sim time comes.
struct FaultPlan(Vec<(Fault, bool, bool)>);

impl FaultPlan {
    fn new(faults: &[Fault]) -> Self {
        Self(faults.iter().map(|f| (*f, false, false)).collect())
    }

    fn apply(
        &mut self,
        t: f64,
        procs: &mut Processes<'_>,
        goal: &mut GoalSender,
        events: &mut Vec<(f64, String)>,
    ) -> anyhow::Result<()> {
        for (f, killed, restarted) in self.0.iter_mut() {
            if !*killed && t >= f.kill_at {
                if let Some(p) = procs.get(f.node) {
                    p.kill();
                }
                *killed = true;
                events.push((t, format!("killed {}", f.node.binary())));
            }
            if *killed && !*restarted && f.restart_at.is_some_and(|r| t >= r) {
                if let Some(p) = procs.get(f.node) {
                    p.start()?;
                }
                *restarted = true;
                events.push((t, format!("restarted {}", f.node.binary())));
                if f.node == Role::Planner {
                    goal.reset();
                }
            }
        }
        Ok(())
    }
}

/// What the runner does with what it hears: the run log and the progress line.
struct Listener {
    log: RunLog,
    live: Live,
    frame: String,
}

impl Listener {
    fn on(&mut self, h: Heard, t: f64, events: &mut Vec<(f64, String)>) {
        match h {
            Heard::Plan(p) => {
                if let Err(e) = self.log.on_plan(t, &p, &self.frame) {
                    events.push((t, format!("/plan not readable: {e}")));
                }
            }
            Heard::ControllerDiag(d) => self.log.on_controller_diagnostics(&d),
            Heard::PlannerDiag(d) => self.log.on_planner_diagnostics(&d),
            Heard::MonitorState(d) => {
                if let Some(c) = folla_safety::ros_convert::counts_of(&d) {
                    self.log.collision_monitor = Some(c);
                }
            }
            Heard::Odom(o) => {
                // map → odom is the identity in the simulator.
                let p = &o.pose.pose.position;
                self.live.position = Some((p.x, p.y));
            }
            Heard::Pedestrians(a) => {
                if let Some((x, y)) = self.live.position {
                    for o in &a.obstacles {
                        let d = (o.position.x - x).hypot(o.position.y - y);
                        self.live.closest = Some(self.live.closest.map_or(d, |c: f64| c.min(d)));
                    }
                }
            }
        }
    }
}

fn read_json<T: serde::de::DeserializeOwned>(path: &Path) -> anyhow::Result<T> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    serde_json::from_str(&text).with_context(|| format!("parsing {}", path.display()))
}

fn print_progress(mode: Progress, live: &mut Live, goal: (f64, f64), replans: usize) {
    let every = match mode {
        Progress::Off => return,
        Progress::Tty => Duration::from_millis(250),
        Progress::Lines => Duration::from_secs(5),
    };
    if live.last_print.is_some_and(|p| p.elapsed() < every) {
        return;
    }
    live.last_print = Some(Instant::now());
    let line = live.line(goal, replans);
    let mut err = std::io::stderr().lock();
    let _ = match mode {
        Progress::Tty => write!(err, "\r{line}  "),
        _ => writeln!(err, "{line}"),
    };
    let _ = err.flush();
}
