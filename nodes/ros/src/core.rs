//! The vocabulary every node core shares: log events as outputs, and a warning throttle on
//! the node's own clock.
//!
//! A node core (`ControllerNode`, `PlannerNode`, `PerceptionNode`, `SimNode`) is sans-IO:
//! typed inputs with the node clock's time in, typed outputs out, nothing read from a wall
//! clock for a decision. What it has to say about its inputs (a dropped message, a refused
//! goal) is one of its outputs, a [`LogEvent`], so that the same core logs the same lines
//! over DDS, headless and in replay, and tests can assert on them. The binaries hand each
//! event to `tracing` ([`LogEvent::emit`]), which also mirrors it to `/rosout`.
//!
//! See `docs/architecture.md` for how the cores, the binaries and the headless runner fit.

use crate::input_record::RecordedInput;
use crate::tf::TfBuffer;
use folla_msgs::tf2_msgs::TFMessage;
use folla_msgs::Time;
use std::collections::BTreeMap;

/// A node's sans-IO core as its binary, the headless runner and replay drive it: one input at
/// the node clock's time in (`None` before the clock has one), what to publish, call and log
/// out. Its inputs are recordable, so a run can be replayed through the same core.
pub trait NodeCore {
    type Input: RecordedInput;
    type Output;
    fn handle(&mut self, now: Option<Time>, input: Self::Input) -> Vec<Self::Output>;
}

/// The input names of the two tf topics (their standard names, whatever the remapping).
pub const TF: &str = "/tf";
pub const TF_STATIC: &str = "/tf_static";

/// Inserts a `/tf` (or, `is_static`, `/tf_static`) message into `tf`: each transform refused
/// is a warning, throttled per topic, the rule every core follows.
pub fn insert_tf(
    tf: &mut TfBuffer,
    throttle: &mut LogThrottle,
    t: Option<f64>,
    msg: &TFMessage,
    is_static: bool,
) -> Vec<LogEvent> {
    let topic = if is_static { TF_STATIC } else { TF };
    tf.insert_msgs(&msg.transforms, is_static)
        .into_iter()
        .filter_map(|e| throttle.warn(topic, t, format!("{topic}: {e}")))
        .collect()
}

/// Severity of a [`LogEvent`] (the `tracing` levels a node uses).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Level {
    Debug,
    Info,
    Warn,
    Error,
}

/// One line a node core wants logged.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LogEvent {
    pub level: Level,
    pub message: String,
}

impl LogEvent {
    pub fn new(level: Level, message: impl Into<String>) -> Self {
        Self {
            level,
            message: message.into(),
        }
    }

    pub fn info(message: impl Into<String>) -> Self {
        Self::new(Level::Info, message)
    }

    pub fn warn(message: impl Into<String>) -> Self {
        Self::new(Level::Warn, message)
    }

    /// Logs the event through `tracing` (and so to stderr and `/rosout` in a node).
    pub fn emit(&self) {
        let m = &self.message;
        match self.level {
            Level::Debug => tracing::debug!("{m}"),
            Level::Info => tracing::info!("{m}"),
            Level::Warn => tracing::warn!("{m}"),
            Level::Error => tracing::error!("{m}"),
        }
    }
}

/// The node clock's time as seconds (`None` before the clock has a time), the one conversion
/// every core uses, so a time gives the same `f64` in every mode.
pub fn seconds(now: Option<Time>) -> Option<f64> {
    now.map(|t| t.as_seconds())
}

/// Rate-limits repeated warnings per key on the node clock: the first is let through, then
/// at most one per `period` seconds of node time, with the number suppressed in between.
/// Deterministic (no wall clock), so a replayed core logs exactly what the node logged.
#[derive(Debug, Clone)]
pub struct LogThrottle {
    period: f64,
    /// key → (node time of the last admitted warning, warnings suppressed since).
    keys: BTreeMap<String, (f64, u64)>,
    /// The last time seen; a call without a time uses it.
    last_t: f64,
}

impl LogThrottle {
    /// A throttle admitting one warning per key every `period` s of node time.
    pub fn new(period: f64) -> Self {
        Self {
            period,
            keys: BTreeMap::new(),
            last_t: 0.0,
        }
    }

    /// `Some(suppressed)` when a warning of `key` at `now` is to be logged, else `None`. A
    /// clock that went back admits at once (a restarted simulation).
    pub fn admit(&mut self, key: &str, now: Option<f64>) -> Option<u64> {
        if let Some(t) = now.filter(|t| t.is_finite()) {
            self.last_t = t;
        }
        let t = self.last_t;
        match self.keys.get_mut(key) {
            None => {
                self.keys.insert(key.to_string(), (t, 0));
                Some(0)
            }
            Some((last, suppressed)) if t - *last >= self.period || t < *last => {
                let n = *suppressed;
                *last = t;
                *suppressed = 0;
                Some(n)
            }
            Some((_, suppressed)) => {
                *suppressed += 1;
                None
            }
        }
    }

    /// A warning event for `key`, or `None` when throttled; the message says how many were
    /// suppressed since the last one.
    pub fn warn(&mut self, key: &str, now: Option<f64>, message: String) -> Option<LogEvent> {
        self.admit(key, now).map(|n| {
            if n > 0 {
                LogEvent::warn(format!(
                    "{message} ({n} more like it since the last report)"
                ))
            } else {
                LogEvent::warn(message)
            }
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn throttle_admits_the_first_then_one_per_period_with_the_count() {
        let mut t = LogThrottle::new(5.0);
        assert_eq!(t.admit("a", Some(10.0)), Some(0));
        assert_eq!(t.admit("a", Some(11.0)), None);
        assert_eq!(t.admit("a", Some(14.9)), None);
        // Another key is throttled on its own.
        assert_eq!(t.admit("b", Some(12.0)), Some(0));
        assert_eq!(t.admit("a", Some(15.0)), Some(2));
        assert_eq!(t.admit("a", Some(15.1)), None);
        // The clock went back (a restarted simulation): admitted at once.
        assert_eq!(t.admit("a", Some(1.0)), Some(1));
    }

    #[test]
    fn a_call_without_a_time_uses_the_last_one() {
        let mut t = LogThrottle::new(5.0);
        assert_eq!(t.admit("a", None), Some(0));
        assert_eq!(t.admit("a", None), None);
        assert_eq!(t.admit("a", Some(6.0)), Some(1));
        let e = t.warn("b", None, "bad".into()).unwrap();
        assert_eq!(e.level, Level::Warn);
        assert_eq!(e.message, "bad");
        assert!(t.warn("b", Some(6.5), "bad".into()).is_none());
        let e = t.warn("b", Some(20.0), "bad".into()).unwrap();
        assert_eq!(e.message, "bad (1 more like it since the last report)");
    }

    #[test]
    fn seconds_is_the_message_conversion() {
        let t = Time::new(3, 250_000_000);
        assert_eq!(seconds(Some(t)), Some(t.as_seconds()));
        assert_eq!(seconds(None), None);
    }
}
