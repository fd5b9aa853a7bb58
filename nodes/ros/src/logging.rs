//! Logging: `tracing` to stderr with a `RUST_LOG`-style filter, forwarded to `/rosout`
//! (throttled warnings: [`crate::Throttle`]).
//!
//! [`init_logging`] installs the subscriber once per process (later calls are no-ops). Events
//! go to stderr and, once [`attach_rosout`] has been given the node's logging handle, to
//! `/rosout` as `rcl_interfaces/msg/Log` (through ros2-client's rosout writer). Events from
//! ros2-client and RustDDS themselves are not forwarded (that would loop).

use std::{
    fmt::Write as _,
    sync::{Mutex, OnceLock},
};

use ros2_client::{log::LogLevel, rosout::RosoutRaw, NodeLoggingHandle};
use tracing::{field::Field, Event, Level, Subscriber};
use tracing_subscriber::{
    filter::filter_fn, layer::Context, prelude::*, EnvFilter, Layer, Registry,
};

/// The filter used when `RUST_LOG` is not set.
pub const DEFAULT_FILTER: &str = "info,rustdds=error";

static ROSOUT: OnceLock<Mutex<Option<NodeLoggingHandle>>> = OnceLock::new();

thread_local! {
    static IN_ROSOUT: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

fn own_target(target: &str) -> bool {
    target.starts_with("ros2_client") || target.starts_with("rustdds")
}

/// Installs the stderr + `/rosout` subscriber. `RUST_LOG` wins over `fallback` (e.g. from
/// `--log-level`), which wins over [`DEFAULT_FILTER`]. Safe to call more than once.
pub fn init_logging(fallback: Option<&str>) {
    let filter = std::env::var("RUST_LOG")
        .ok()
        .and_then(|s| EnvFilter::try_new(s).ok())
        .or_else(|| fallback.and_then(|f| EnvFilter::try_new(format!("{f},rustdds=error")).ok()))
        .unwrap_or_else(|| EnvFilter::new(DEFAULT_FILTER));
    let stderr = tracing_subscriber::fmt::layer()
        .with_writer(std::io::stderr)
        .with_target(true)
        // ros2-client echoes every rosout record as a tracing event; we printed it already.
        .with_filter(filter_fn(|m| {
            !m.target().starts_with("ros2_client::rosout")
        }));
    let _ = Registry::default()
        .with(filter)
        .with(stderr)
        .with(RosoutLayer)
        .try_init();
}

/// From now on, forward events to `/rosout` through this node's handle.
pub fn attach_rosout(handle: NodeLoggingHandle) {
    let slot = ROSOUT.get_or_init(|| Mutex::new(None));
    if let Ok(mut s) = slot.lock() {
        *s = Some(handle);
    }
}

/// Stop forwarding (the node is going away).
pub fn detach_rosout() {
    if let Some(slot) = ROSOUT.get() {
        if let Ok(mut s) = slot.lock() {
            *s = None;
        }
    }
}

/// Forwards `tracing` events to `/rosout`.
struct RosoutLayer;

struct MessageVisitor(String);

impl tracing::field::Visit for MessageVisitor {
    fn record_debug(&mut self, field: &Field, value: &dyn std::fmt::Debug) {
        if field.name() == "message" {
            let _ = write!(self.0, "{value:?}");
        } else {
            let _ = write!(self.0, " {}={value:?}", field.name());
        }
    }
    fn record_str(&mut self, field: &Field, value: &str) {
        if field.name() == "message" {
            self.0.push_str(value);
        } else {
            let _ = write!(self.0, " {}={value}", field.name());
        }
    }
}

fn level(l: &Level) -> LogLevel {
    match *l {
        Level::ERROR => LogLevel::Error,
        Level::WARN => LogLevel::Warn,
        Level::INFO => LogLevel::Info,
        _ => LogLevel::Debug,
    }
}

impl<S: Subscriber> Layer<S> for RosoutLayer {
    fn on_event(&self, event: &Event<'_>, _ctx: Context<'_, S>) {
        let meta = event.metadata();
        if own_target(meta.target()) || IN_ROSOUT.with(|f| f.get()) {
            return;
        }
        let Some(slot) = ROSOUT.get() else { return };
        let Ok(guard) = slot.try_lock() else { return };
        let Some(handle) = guard.as_ref() else { return };
        let mut v = MessageVisitor(String::new());
        event.record(&mut v);
        IN_ROSOUT.with(|f| f.set(true));
        handle.rosout_raw(
            ros2_client::builtin_interfaces::Time::now(),
            level(meta.level()),
            handle.base_name(),
            &v.0,
            meta.file().unwrap_or(""),
            meta.module_path().unwrap_or(""),
            meta.line().unwrap_or(0),
        );
        IN_ROSOUT.with(|f| f.set(false));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Throttle;
    use std::time::Duration;

    #[test]
    fn macro_compiles_and_logs() {
        init_logging(None);
        let t = Throttle::new(Duration::from_secs(60));
        for i in 0..3 {
            crate::warn_throttled!(t, "k", "bad message {i}");
        }
        assert_eq!(t.check("k"), None);
    }
}
