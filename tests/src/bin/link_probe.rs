//! Test peer of `tests/two_hosts.rs`: measures a link with UDP datagrams, both ways at once.
//!
//! - `link_probe echo PORT SECS`: answers every datagram on PORT with its own sequence
//!   number, the number of datagrams received so far and the sender's send time; exits after
//!   SECS.
//! - `link_probe ping ADDR:PORT COUNT INTERVAL_MS`: sends COUNT datagrams, one every
//!   INTERVAL_MS, waits 1 s for the last answers and prints one line `LINK {json}`: `sent`,
//!   `received_there` (the echo's count, from the last answer), `answered`, the round-trip
//!   times (`rtt_ms`: `min`, `mean`, `max`) and `reordered` (answers that came before one
//!   with a lower sequence number). The one-way losses follow: there
//!   `1 − received_there / sent`, back `1 − answered / received_there`.

use std::net::UdpSocket;
use std::time::{Duration, Instant};

use anyhow::{bail, Context};
use serde_json::json;

const PACKET: usize = 24;

fn word(b: &[u8], i: usize) -> u64 {
    let mut w = [0u8; 8];
    w.copy_from_slice(&b[i * 8..i * 8 + 8]);
    u64::from_le_bytes(w)
}

fn echo(port: u16, secs: f64) -> anyhow::Result<()> {
    let sock = UdpSocket::bind(("0.0.0.0", port)).context("binding the echo port")?;
    sock.set_read_timeout(Some(Duration::from_millis(100)))?;
    let until = Instant::now() + Duration::from_secs_f64(secs);
    let mut received = 0u64;
    let mut buf = [0u8; 64];
    while Instant::now() < until {
        let Ok((n, from)) = sock.recv_from(&mut buf) else {
            continue;
        };
        if n != PACKET {
            continue;
        }
        received += 1;
        let mut out = [0u8; PACKET];
        out[..8].copy_from_slice(&buf[..8]);
        out[8..16].copy_from_slice(&received.to_le_bytes());
        out[16..].copy_from_slice(&buf[16..24]);
        let _ = sock.send_to(&out, from);
    }
    Ok(())
}

fn ping(to: &str, count: u64, interval_ms: u64) -> anyhow::Result<()> {
    let sock = UdpSocket::bind("0.0.0.0:0")?;
    sock.connect(to)
        .with_context(|| format!("connecting to {to}"))?;
    let reader = sock.try_clone()?;
    reader.set_read_timeout(Some(Duration::from_millis(50)))?;
    let start = Instant::now();
    let sent_all = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
    let done = sent_all.clone();
    let answers = std::thread::spawn(move || {
        let mut got: Vec<(u64, u64, f64)> = Vec::new();
        let mut buf = [0u8; 64];
        let mut quiet_since: Option<Instant> = None;
        loop {
            if let Ok(n) = reader.recv(&mut buf) {
                if n == PACKET {
                    let now = start.elapsed().as_nanos() as u64;
                    let rtt = (now.saturating_sub(word(&buf, 2))) as f64 / 1e6;
                    got.push((word(&buf, 0), word(&buf, 1), rtt));
                }
                continue;
            }
            if done.load(std::sync::atomic::Ordering::SeqCst) {
                let q = *quiet_since.get_or_insert_with(Instant::now);
                if q.elapsed() > Duration::from_secs(1) {
                    return got;
                }
            }
        }
    });
    for seq in 0..count {
        let due = start + Duration::from_millis(seq * interval_ms);
        if let Some(wait) = due.checked_duration_since(Instant::now()) {
            std::thread::sleep(wait);
        }
        let mut out = [0u8; PACKET];
        out[..8].copy_from_slice(&seq.to_le_bytes());
        let now = start.elapsed().as_nanos() as u64;
        out[16..].copy_from_slice(&now.to_le_bytes());
        // A refused send (the link is down) is a lost datagram.
        let _ = sock.send(&out);
    }
    sent_all.store(true, std::sync::atomic::Ordering::SeqCst);
    let got = answers
        .join()
        .map_err(|_| anyhow::anyhow!("reader panicked"))?;
    let rtts: Vec<f64> = got.iter().map(|g| g.2).collect();
    let reordered = got.windows(2).filter(|w| w[1].0 < w[0].0).count();
    let received_there = got.iter().map(|g| g.1).max().unwrap_or(0);
    let (min, max) = rtts.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), r| {
        (lo.min(*r), hi.max(*r))
    });
    let mean = if rtts.is_empty() {
        f64::NAN
    } else {
        rtts.iter().sum::<f64>() / rtts.len() as f64
    };
    let line = json!({
        "sent": count,
        "received_there": received_there,
        "answered": got.len(),
        "rtt_ms": {"min": min, "mean": mean, "max": max},
        "reordered": reordered,
    });
    println!("LINK {line}");
    Ok(())
}

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let num = |i: usize| -> anyhow::Result<f64> {
        args.get(i)
            .and_then(|s| s.parse::<f64>().ok())
            .with_context(|| format!("argument {i}: a number"))
    };
    match args.first().map(String::as_str) {
        Some("echo") => echo(num(1)? as u16, num(2)?),
        Some("ping") => {
            let to = args.get(1).context("ping ADDR:PORT COUNT INTERVAL_MS")?;
            ping(to, num(2)? as u64, num(3)? as u64)
        }
        _ => {
            bail!("usage: link_probe echo PORT SECS | link_probe ping ADDR:PORT COUNT INTERVAL_MS")
        }
    }
}
