//! System tests of folla and the small harness they share.
//!
//! Every test that starts DDS participants runs them inside one private network namespace
//! (`launch_scripts/netns`): [`NetnsRun`] takes a list of [`Peer`]s (Rust test binaries,
//! Python Cyclone DDS peers from `tests/interop/`, node binaries), starts them in that
//! namespace with optional delays, waits for the foreground ones, stops the background ones
//! with SIGINT, and returns every peer's exit code, stdout and stderr. A run that exceeds its
//! timeout is killed as a whole (process group) and reported as such.
//!
//! [`NetnsRun::two_hosts`] runs the peers in the two-host topology of
//! `launch_scripts/netns --two-hosts` instead (host A and host B joined by a clean or an
//! impaired [`Link`]); each peer then runs on the [`Host`] it names with [`Peer::on`], or in
//! the loopback-only control namespace (where `launch_scripts/netns --link down|up` cuts and
//! restores the link).
//!
//! Test node binaries live in `src/bin/`; the parameters struct they share is
//! [`TestParams`]. Test files: `tests/interop.rs` (Cyclone DDS both ways, services),
//! `tests/params.rs` (parameter files, overrides and the three refusals), `tests/two_hosts.rs`
//! (the two-host link and Sim 1 across it, link loss), `tests/fastdds.rs` (the node binaries
//! against the Fast DDS peer of `tests/fastdds/`). Further end-to-end tests go into more files
//! under `tests/`.
//!
//! [`bench_report`] is the benches' shared report (table and `folla-bench/<name>.json`),
//! [`bench_crowd`] their reference crowd.

pub mod bench_crowd;
pub mod bench_report;

use std::{
    fmt::Write as _,
    io::Read,
    path::{Path, PathBuf},
    process::{Command, Stdio},
    sync::atomic::{AtomicU32, Ordering},
    time::{Duration, Instant},
};

use folla_types::{check_range, NodeParameters, ParamError};
use serde::{Deserialize, Serialize};

/// The workspace root.
pub fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .map(Path::to_path_buf)
        .unwrap_or_else(|| PathBuf::from("."))
}

/// `dir`, the folder of the workspace's binaries, after checking that each of `names` is
/// there (the DDS tests run the real node binaries, which `cargo test -p X` alone may not
/// have built).
pub fn binaries_in(dir: PathBuf, names: &[&str]) -> PathBuf {
    for b in names {
        assert!(
            dir.join(b).is_file(),
            "{} missing: build the workspace first (cargo build --workspace)",
            dir.join(b).display()
        );
    }
    dir
}

/// The Python of the project's virtual environment (`.venv`, made by
/// `launch_scripts/setup`).
pub fn venv_python() -> PathBuf {
    workspace_root().join(".venv/bin/python")
}

/// A Python peer script under `tests/interop/`.
pub fn interop_script(name: &str) -> PathBuf {
    workspace_root().join("tests/interop").join(name)
}

/// How the harness treats a peer.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Role {
    /// The run ends when every foreground peer has exited.
    Foreground,
    /// Runs until the foreground peers are done, then gets SIGINT (and is waited for).
    Background,
}

/// One process of a run.
#[derive(Debug, Clone)]
pub struct Peer {
    /// Label (unique in the run), used for the output files.
    pub name: String,
    /// Program and arguments.
    pub argv: Vec<String>,
    /// Extra environment variables.
    pub env: Vec<(String, String)>,
    /// Seconds to wait, after the previous peer was started, before starting this one.
    pub delay: f64,
    /// Foreground or background.
    pub role: Role,
    /// In a two-host run: the host it runs on (`None`: the control namespace).
    pub host: Option<Host>,
}

/// A host of a two-host run (`launch_scripts/netns --two-hosts`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Host {
    /// The wheelchair's computer, 10.77.0.1.
    A,
    /// The base station, 10.77.0.2.
    B,
}

impl Host {
    fn flag(self) -> &'static str {
        match self {
            Host::A => "a",
            Host::B => "b",
        }
    }
}

/// The link between the two hosts.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Link {
    /// A veth pair.
    Clean,
    /// The `folla_link` TAP relay (20 ms ± 10 ms, 2 % loss each way), seeded.
    Impaired { seed: u64 },
}

impl Peer {
    /// A foreground peer.
    pub fn new<S: AsRef<str>>(name: &str, argv: &[S]) -> Self {
        Self {
            name: name.to_string(),
            argv: argv.iter().map(|s| s.as_ref().to_string()).collect(),
            env: Vec::new(),
            delay: 0.0,
            role: Role::Foreground,
            host: None,
        }
    }

    /// Runs it on `host` (two-host runs only).
    pub fn on(mut self, host: Host) -> Self {
        self.host = Some(host);
        self
    }

    /// Makes it a background peer.
    pub fn background(mut self) -> Self {
        self.role = Role::Background;
        self
    }

    /// Starts it `secs` after the previous peer.
    pub fn delay(mut self, secs: f64) -> Self {
        self.delay = secs;
        self
    }

    /// Sets an environment variable for it.
    pub fn env(mut self, k: &str, v: &str) -> Self {
        self.env.push((k.to_string(), v.to_string()));
        self
    }
}

/// What one peer did.
#[derive(Debug, Clone)]
pub struct PeerOutput {
    /// The peer's label.
    pub name: String,
    /// Exit code (`None` if it was never started or the run timed out before it ended;
    /// 128+n when killed by signal n).
    pub code: Option<i32>,
    /// Its stdout.
    pub stdout: String,
    /// Its stderr.
    pub stderr: String,
}

/// The result of a run.
#[derive(Debug, Clone)]
pub struct RunOutput {
    /// Peers in the order given.
    pub peers: Vec<PeerOutput>,
    /// Whether the run hit its timeout and was killed.
    pub timed_out: bool,
    /// The namespace shell's own stderr (setup problems show up here).
    pub shell_stderr: String,
}

impl RunOutput {
    /// The output of peer `name`. Panics if there is none (a test bug).
    pub fn peer(&self, name: &str) -> &PeerOutput {
        self.peers
            .iter()
            .find(|p| p.name == name)
            .unwrap_or_else(|| panic!("no peer `{name}` in run"))
    }

    /// Everything, for assertion messages.
    pub fn dump(&self) -> String {
        let mut s = format!(
            "timed_out={} shell_stderr={}\n",
            self.timed_out, self.shell_stderr
        );
        for p in &self.peers {
            let _ = writeln!(
                s,
                "--- {} (code {:?})\n[stdout]\n{}\n[stderr]\n{}",
                p.name,
                p.code,
                p.stdout,
                tail(&p.stderr, 4000)
            );
        }
        s
    }
}

fn tail(s: &str, n: usize) -> &str {
    let start = s.len().saturating_sub(n);
    let start = (start..s.len())
        .find(|i| s.is_char_boundary(*i))
        .unwrap_or(s.len());
    &s[start..]
}

fn shell_quote(s: &str) -> String {
    format!("'{}'", s.replace('\'', "'\\''"))
}

/// A set of peers run together inside one fresh network namespace.
#[derive(Debug, Clone)]
pub struct NetnsRun {
    peers: Vec<Peer>,
    timeout: Duration,
    /// Two hosts joined by this link, instead of one namespace.
    two_hosts: Option<Link>,
    /// Environment of the namespace script itself (and so of every peer).
    env: Vec<(String, String)>,
}

static RUN_COUNTER: AtomicU32 = AtomicU32::new(0);

impl NetnsRun {
    /// An empty run with a timeout.
    pub fn new(timeout: Duration) -> Self {
        Self {
            peers: Vec::new(),
            timeout,
            two_hosts: None,
            env: Vec::new(),
        }
    }

    /// Runs the peers on two hosts joined by `link` (needs root).
    pub fn two_hosts(mut self, link: Link) -> Self {
        self.two_hosts = Some(link);
        self
    }

    /// Sets an environment variable of the namespace script and every peer (e.g.
    /// `FOLLA_BIN_DIR`, where the script finds `folla_link`).
    pub fn env(mut self, k: &str, v: &str) -> Self {
        self.env.push((k.to_string(), v.to_string()));
        self
    }

    /// Adds a peer.
    pub fn peer(mut self, p: Peer) -> Self {
        self.peers.push(p);
        self
    }

    fn script(&self) -> String {
        let mut s = String::from("set +e\n");
        for (i, p) in self.peers.iter().enumerate() {
            if p.delay > 0.0 {
                let _ = writeln!(s, "sleep {}", p.delay);
            }
            let env: String = p
                .env
                .iter()
                .map(|(k, v)| format!("{k}={} ", shell_quote(v)))
                .collect();
            let on_host = p.host.map(|h| {
                let netns = workspace_root().join("launch_scripts/netns");
                format!(
                    "{} --host {} ",
                    shell_quote(&netns.to_string_lossy()),
                    h.flag()
                )
            });
            let argv: Vec<String> = p.argv.iter().map(|a| shell_quote(a)).collect();
            let _ = writeln!(
                s,
                "{}env {env}{} >p{i}.out 2>p{i}.err </dev/null &\nP{i}=$!",
                on_host.unwrap_or_default(),
                argv.join(" ")
            );
        }
        for (i, p) in self.peers.iter().enumerate() {
            if p.role == Role::Foreground {
                let _ = writeln!(s, "wait $P{i}; echo $? >p{i}.rc");
            }
        }
        for (i, p) in self.peers.iter().enumerate() {
            if p.role == Role::Background {
                let _ = writeln!(s, "kill -INT $P{i} 2>/dev/null");
            }
        }
        for (i, p) in self.peers.iter().enumerate() {
            if p.role == Role::Background {
                let _ = writeln!(s, "wait $P{i}; echo $? >p{i}.rc");
            }
        }
        s
    }

    /// Runs the peers; errors only when the namespace shell cannot be started at all.
    pub fn run(self) -> std::io::Result<RunOutput> {
        let n = RUN_COUNTER.fetch_add(1, Ordering::SeqCst);
        let dir = std::env::temp_dir().join(format!("folla-netns-{}-{n}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir)?;
        std::fs::write(dir.join("run.sh"), self.script())?;
        let netns = workspace_root().join("launch_scripts/netns");
        let mut cmd = Command::new(netns);
        match self.two_hosts {
            None => {}
            Some(Link::Clean) => {
                cmd.args(["--two-hosts", "--link", "clean"]);
            }
            Some(Link::Impaired { seed }) => {
                cmd.args([
                    "--two-hosts",
                    "--link",
                    "impaired",
                    "--seed",
                    &seed.to_string(),
                ]);
            }
        }
        cmd.envs(self.env.iter().map(|(k, v)| (k, v)));
        cmd.arg("sh")
            .arg("run.sh")
            .current_dir(&dir)
            .env_remove("FOLLA_NETNS")
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(Stdio::piped());
        {
            use std::os::unix::process::CommandExt;
            cmd.process_group(0);
        }
        let mut child = cmd.spawn()?;
        let start = Instant::now();
        let mut timed_out = false;
        loop {
            if child.try_wait()?.is_some() {
                break;
            }
            if start.elapsed() > self.timeout {
                timed_out = true;
                let pgid = format!("-{}", child.id());
                let _ = Command::new("kill").args(["-KILL", "--", &pgid]).status();
                let _ = child.wait();
                break;
            }
            std::thread::sleep(Duration::from_millis(50));
        }
        let mut shell_stderr = String::new();
        if let Some(mut e) = child.stderr.take() {
            let _ = e.read_to_string(&mut shell_stderr);
        }
        let read = |f: String| std::fs::read_to_string(dir.join(f)).unwrap_or_default();
        let peers = self
            .peers
            .iter()
            .enumerate()
            .map(|(i, p)| PeerOutput {
                name: p.name.clone(),
                code: read(format!("p{i}.rc")).trim().parse().ok(),
                stdout: read(format!("p{i}.out")),
                stderr: read(format!("p{i}.err")),
            })
            .collect();
        let _ = std::fs::remove_dir_all(&dir);
        Ok(RunOutput {
            peers,
            timed_out,
            shell_stderr,
        })
    }
}

/// What every executable's command line must do, checked inside one network namespace with
/// `RUST_LOG=trace` (so a DDS participant would log ros2-client's "Creating topic"):
/// `--help` exits 0 at once and prints a usage naming `needles` (its options; for a node
/// also the ROS arguments and the environment), `--version` exits 0, and an unknown option
/// exits 2 with clap's error, all three without creating a DDS participant (a node that
/// started would run until the timeout). `argv` is the program and the arguments that come
/// before the option under test (e.g. a subcommand).
pub fn assert_help_without_dds<S: AsRef<str>>(argv: &[&str], needles: &[S]) {
    let with = |extra: &'static str| {
        let mut a = argv.to_vec();
        a.push(extra);
        a
    };
    let started = Instant::now();
    let out = NetnsRun::new(Duration::from_secs(20))
        .peer(Peer::new("help", &with("--help")).env("RUST_LOG", "trace"))
        .peer(Peer::new("version", &with("--version")).env("RUST_LOG", "trace"))
        .peer(Peer::new("bad", &with("--no-such-option")).env("RUST_LOG", "trace"))
        .run()
        .expect("launch_scripts/netns runs");
    let elapsed = started.elapsed();
    assert!(!out.timed_out, "a DDS node started?\n{}", out.dump());
    assert!(
        elapsed < Duration::from_secs(10),
        "took {elapsed:?}\n{}",
        out.dump()
    );
    for p in &out.peers {
        let all = format!("{}{}", p.stdout, p.stderr);
        assert!(
            !all.contains("Creating topic"),
            "DDS in `{}`:\n{}",
            p.name,
            out.dump()
        );
    }
    let help = out.peer("help");
    assert_eq!(help.code, Some(0), "{}", out.dump());
    assert!(help.stdout.contains("Usage: "), "{}", out.dump());
    for n in needles.iter().map(AsRef::as_ref) {
        assert!(
            help.stdout.contains(n),
            "`{n}` not in the help:\n{}",
            out.dump()
        );
    }
    let version = out.peer("version");
    assert_eq!(version.code, Some(0), "{}", out.dump());
    assert!(
        version.stdout.contains(env!("CARGO_PKG_VERSION")),
        "{}",
        out.dump()
    );
    let bad = out.peer("bad");
    assert_eq!(bad.code, Some(2), "{}", out.dump());
    assert!(
        bad.stderr
            .contains("error: unexpected argument '--no-such-option' found"),
        "{}",
        out.dump()
    );
}

/// The help lines every node binary prints about the ROS arguments and the environment,
/// the name of its node, and `own` (its own options).
pub fn node_help_needles(node: &str, own: &[&str]) -> Vec<String> {
    [
        format!("ROS node: /{node}"),
        "[--ros-args ...]".into(),
        "--params-file FILE".into(),
        "-p, --param".into(),
        "-r, --remap".into(),
        "__ns".into(),
        "__node".into(),
        "--log-level".into(),
        "ROS_DOMAIN_ID".into(),
        "RUST_LOG".into(),
    ]
    .into_iter()
    .chain(own.iter().map(|s| s.to_string()))
    .collect()
}

/// Lines of `text` that start with `prefix`, without it.
pub fn lines_with<'a>(text: &'a str, prefix: &'a str) -> impl Iterator<Item = &'a str> + 'a {
    text.lines().filter_map(move |l| l.strip_prefix(prefix))
}

/// A nested group of [`TestParams`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TestGroup {
    /// A double in [0, 1].
    pub c: f64,
    /// A frame name.
    pub frame: String,
}

impl Default for TestGroup {
    fn default() -> Self {
        Self {
            c: 0.5,
            frame: "map".into(),
        }
    }
}

/// The small parameters struct of the test nodes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TestParams {
    /// An integer in [0, 10].
    pub a: i64,
    /// A positive double.
    pub b: f64,
    /// A bool.
    pub enabled: bool,
    /// A list of doubles.
    pub weights: Vec<f64>,
    /// A nested group (`group.c`, `group.frame`).
    pub group: TestGroup,
}

impl Default for TestParams {
    fn default() -> Self {
        Self {
            a: 1,
            b: 2.0,
            enabled: false,
            weights: vec![1.0, 1.0],
            group: TestGroup::default(),
        }
    }
}

impl NodeParameters for TestParams {
    fn validate(&self) -> Result<(), ParamError> {
        check_range("a", self.a as f64, 0.0, 10.0)?;
        folla_types::check_positive("b", self.b)?;
        check_range("group.c", self.group.c, 0.0, 1.0)
    }
}

/// Deterministic test data shared by the Rust talkers and the Python checkers (which use the
/// same formulas, see `tests/interop/ros_types.py`).
pub mod data {
    /// Range of LaserScan beam `i`, m.
    pub fn scan_range(i: usize) -> f32 {
        0.05 + (i % 100) as f32 * 0.09
    }

    /// Intensity of LaserScan beam `i`.
    pub fn scan_intensity(i: usize) -> f32 {
        (i * 7 % 256) as f32
    }

    /// Point `i` of the test cloud: x, y, z, intensity.
    pub fn cloud_point(i: usize) -> [f32; 4] {
        [
            i as f32 * 0.01,
            -(i as f32) * 0.02,
            (i % 10) as f32 * 0.5,
            (i % 255) as f32,
        ]
    }
}
