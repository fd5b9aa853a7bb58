//! `folla_link --host-a NETNS --host-b NETNS [--dev NAME] [--delay-ms 20] [--jitter-ms 10]
//! [--loss 0.02] [--seed 1]`: an impaired Ethernet link between two network namespaces.
//!
//! It creates a TAP device named `--dev` in each namespace (opening `/dev/net/tun` after
//! entering that namespace, so each device lives there while this process holds both file
//! descriptors) and copies every frame from one to the other, delayed and lost as
//! [`folla_tools::link`] says, each direction with its own seeded generator. Frames keep their
//! order (jitter without reordering). The devices vanish when it exits. The namespaces'
//! addresses and routes are the caller's (`launch_scripts/netns --two-hosts --link impaired`).
//!
//! SIGINT or SIGTERM ends it with one line per direction on stderr: frames, lost, mean and
//! largest delay. A frame the receiving device refuses (it is down) counts as refused.

use std::ffi::CString;
use std::fs::File;
use std::io::{Read, Write};
use std::os::fd::{AsRawFd, FromRawFd};
use std::process::ExitCode;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{mpsc, Arc, Mutex};
use std::time::{Duration, Instant};

use anyhow::{bail, Context};
use clap::Parser;
use folla_tools::link::{DirectionStats, Impairment, LinkDirection};

/// An impaired Ethernet link (TAP relay) between two network namespaces.
#[derive(Debug, Parser)]
#[command(version)]
struct Args {
    /// Network namespace of host A (a name under /run/netns, or a path).
    #[arg(long)]
    host_a: String,
    /// Network namespace of host B.
    #[arg(long)]
    host_b: String,
    /// Name of the TAP device made in each namespace.
    #[arg(long, default_value = "wan0")]
    dev: String,
    /// Mean one-way delay, ms.
    #[arg(long, default_value_t = 20.0)]
    delay_ms: f64,
    /// Delay spread: uniform in delay ± jitter, ms.
    #[arg(long, default_value_t = 10.0)]
    jitter_ms: f64,
    /// Probability that a frame is lost, each way.
    #[arg(long, default_value_t = 0.02)]
    loss: f64,
    /// Seed of A→B; B→A uses seed + 1.
    #[arg(long, default_value_t = 1)]
    seed: u64,
}

const TUNSETIFF: libc::c_ulong = 0x4004_54ca;
const IFF_TAP: libc::c_short = 0x0002;
const IFF_NO_PI: libc::c_short = 0x1000;
/// Largest frame read: MTU 1500 plus headers, with room to spare.
const FRAME_MAX: usize = 65_536;

#[repr(C)]
struct IfReq {
    name: [libc::c_char; libc::IFNAMSIZ],
    flags: libc::c_short,
    _pad: [u8; 22],
}

fn netns_path(ns: &str) -> String {
    if ns.contains('/') {
        ns.to_string()
    } else {
        format!("/run/netns/{ns}")
    }
}

/// Enters the network namespace at `path` (this thread).
fn enter(path: &str) -> anyhow::Result<()> {
    let ns = File::open(path).with_context(|| format!("opening network namespace {path}"))?;
    // SAFETY: setns on a namespace fd we own; it only changes this thread's namespace.
    if unsafe { libc::setns(ns.as_raw_fd(), libc::CLONE_NEWNET) } != 0 {
        return Err(std::io::Error::last_os_error())
            .with_context(|| format!("entering network namespace {path}"));
    }
    Ok(())
}

/// Opens a TAP device `dev` in the network namespace `ns`, then comes back.
fn open_tap(ns: &str, dev: &str) -> anyhow::Result<File> {
    let home = "/proc/thread-self/ns/net";
    let back = File::open(home).context("opening this thread's network namespace")?;
    enter(&netns_path(ns))?;
    let tap = create_tap(dev);
    // SAFETY: as in `enter`, back to where this thread was.
    if unsafe { libc::setns(back.as_raw_fd(), libc::CLONE_NEWNET) } != 0 {
        return Err(std::io::Error::last_os_error()).context("returning to the first namespace");
    }
    tap.with_context(|| format!("creating TAP device {dev} in {ns}"))
}

fn create_tap(dev: &str) -> anyhow::Result<File> {
    let name = CString::new(dev).context("device name")?;
    let bytes = name.as_bytes_with_nul();
    if bytes.len() > libc::IFNAMSIZ {
        bail!(
            "device name `{dev}` is longer than {} bytes",
            libc::IFNAMSIZ - 1
        );
    }
    let tun = File::options()
        .read(true)
        .write(true)
        .open("/dev/net/tun")
        .context("opening /dev/net/tun")?;
    let mut req = IfReq {
        name: [0; libc::IFNAMSIZ],
        flags: IFF_TAP | IFF_NO_PI,
        _pad: [0; 22],
    };
    for (d, s) in req.name.iter_mut().zip(bytes) {
        *d = *s as libc::c_char;
    }
    // SAFETY: TUNSETIFF reads and writes one ifreq, which `req` is (same layout and size).
    if unsafe { libc::ioctl(tun.as_raw_fd(), TUNSETIFF as _, &mut req) } != 0 {
        return Err(std::io::Error::last_os_error()).context("TUNSETIFF");
    }
    Ok(tun)
}

/// Frames the receiving device refused.
struct Refused(AtomicU64);

/// One direction: a reader thread admitting frames into a FIFO, a writer thread sending each
/// when due.
fn relay(
    name: &'static str,
    mut from: File,
    mut to: File,
    model: Arc<Mutex<LinkDirection>>,
    refused: Arc<Refused>,
    start: Instant,
) {
    let (tx, rx) = mpsc::channel::<(f64, Vec<u8>)>();
    std::thread::spawn(move || {
        let mut buf = vec![0u8; FRAME_MAX];
        loop {
            let n = match from.read(&mut buf) {
                Ok(n) => n,
                Err(e) if e.kind() == std::io::ErrorKind::Interrupted => continue,
                Err(e) => {
                    eprintln!("folla_link: {name}: read: {e}");
                    return;
                }
            };
            let now = start.elapsed().as_secs_f64();
            let due = model.lock().map(|mut m| m.admit(now)).unwrap_or(None);
            if let Some(due) = due {
                if tx.send((due, buf[..n].to_vec())).is_err() {
                    return;
                }
            }
        }
    });
    std::thread::spawn(move || {
        // The channel is the link's FIFO: frames leave in the order they entered.
        for (due, frame) in rx {
            let wait = due - start.elapsed().as_secs_f64();
            if wait > 0.0 {
                std::thread::sleep(Duration::from_secs_f64(wait));
            }
            // A device that is down refuses frames (EIO): the link is cut, they are gone.
            if to.write(&frame).is_err() {
                refused.0.fetch_add(1, Ordering::Relaxed);
            }
        }
    });
}

fn stats_line(name: &str, s: DirectionStats, refused: u64) -> String {
    let pct = if s.frames > 0 {
        100.0 * s.lost as f64 / s.frames as f64
    } else {
        0.0
    };
    format!(
        "folla_link: {name}: {} frames, {} lost ({pct:.1} %), {refused} refused, delay mean {:.1} ms max {:.1} ms",
        s.frames,
        s.lost,
        s.mean_delay() * 1e3,
        s.delay_max * 1e3
    )
}

/// Blocks SIGINT and SIGTERM in every thread (call before spawning any) and returns the set,
/// for `sigwait`.
fn block_stop_signals() -> libc::sigset_t {
    // SAFETY: plain signal-set manipulation on a local set.
    unsafe {
        let mut set: libc::sigset_t = std::mem::zeroed();
        libc::sigemptyset(&mut set);
        libc::sigaddset(&mut set, libc::SIGINT);
        libc::sigaddset(&mut set, libc::SIGTERM);
        libc::pthread_sigmask(libc::SIG_BLOCK, &set, std::ptr::null_mut());
        set
    }
}

fn run(args: Args) -> anyhow::Result<()> {
    let ms = |x: f64| x / 1e3;
    let imp = Impairment::new(ms(args.delay_ms), ms(args.jitter_ms), args.loss)?;
    let signals = block_stop_signals();
    let tap_a = open_tap(&args.host_a, &args.dev)?;
    let tap_b = open_tap(&args.host_b, &args.dev)?;
    let dup = |f: &File| -> anyhow::Result<File> {
        // SAFETY: dup of an fd we own; the new fd is owned by the File made from it.
        let fd = unsafe { libc::dup(f.as_raw_fd()) };
        if fd < 0 {
            return Err(std::io::Error::last_os_error()).context("dup");
        }
        Ok(unsafe { File::from_raw_fd(fd) })
    };
    let start = Instant::now();
    let ab = Arc::new(Mutex::new(LinkDirection::new(imp, args.seed)));
    let ba = Arc::new(Mutex::new(LinkDirection::new(
        imp,
        args.seed.wrapping_add(1),
    )));
    let refused_ab = Arc::new(Refused(AtomicU64::new(0)));
    let refused_ba = Arc::new(Refused(AtomicU64::new(0)));
    relay(
        "A→B",
        dup(&tap_a)?,
        dup(&tap_b)?,
        ab.clone(),
        refused_ab.clone(),
        start,
    );
    relay("B→A", tap_b, tap_a, ba.clone(), refused_ba.clone(), start);
    eprintln!(
        "folla_link: {} between {} and {}: delay {} ± {} ms, loss {}",
        args.dev, args.host_a, args.host_b, args.delay_ms, args.jitter_ms, args.loss
    );
    let mut sig: libc::c_int = 0;
    // SAFETY: waits for one of the blocked signals in `signals`.
    unsafe { libc::sigwait(&signals, &mut sig) };
    for (name, model, refused) in [("A→B", &ab, &refused_ab), ("B→A", &ba, &refused_ba)] {
        if let Ok(m) = model.lock() {
            eprintln!(
                "{}",
                stats_line(name, m.stats(), refused.0.load(Ordering::Relaxed))
            );
        }
    }
    Ok(())
}

fn main() -> ExitCode {
    let args = Args::parse();
    match run(args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("folla_link: {e:#}");
            ExitCode::FAILURE
        }
    }
}
