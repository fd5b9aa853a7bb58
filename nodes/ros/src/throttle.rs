//! [`Throttle`] and [`warn_throttled!`](crate::warn_throttled): rate-limited warnings for bad
//! input (a node must not flood its log with one line per malformed scan).
//!
//! Uses the monotonic clock only to decide what to log; nothing it does reaches an output.

use std::{
    collections::BTreeMap,
    sync::Mutex,
    time::{Duration, Instant},
};

/// Rate-limits repeated messages per key: at most one per `period`, counting the rest.
///
/// ```
/// use folla_ros::Throttle;
/// use std::time::Duration;
/// let t = Throttle::new(Duration::from_secs(5));
/// if let Some(suppressed) = t.check("bad_scan") {
///     tracing::warn!("scan with NaN ranges dropped ({suppressed} similar suppressed)");
/// }
/// ```
#[derive(Debug)]
pub struct Throttle {
    period: Duration,
    state: Mutex<BTreeMap<String, (Instant, u64)>>,
}

impl Throttle {
    /// A throttle letting one message per key through every `period`.
    pub fn new(period: Duration) -> Self {
        Self {
            period,
            state: Mutex::new(BTreeMap::new()),
        }
    }

    /// `Some(n)` if a message for `key` may be logged now (`n` were suppressed since the last
    /// one), `None` if it must be suppressed.
    pub fn check(&self, key: &str) -> Option<u64> {
        self.check_at(key, Instant::now())
    }

    /// [`Self::check`] at a given instant (for tests).
    pub fn check_at(&self, key: &str, now: Instant) -> Option<u64> {
        let Ok(mut s) = self.state.lock() else {
            return Some(0);
        };
        match s.get_mut(key) {
            Some((last, suppressed)) if now.saturating_duration_since(*last) < self.period => {
                *suppressed += 1;
                None
            }
            Some((last, suppressed)) => {
                let n = *suppressed;
                *last = now;
                *suppressed = 0;
                Some(n)
            }
            None => {
                s.insert(key.to_string(), (now, 0));
                Some(0)
            }
        }
    }
}

/// `warn_throttled!(throttle, "key", "format {}", args…)`: a `tracing::warn!` through a
/// [`Throttle`], noting how many were suppressed.
#[macro_export]
macro_rules! warn_throttled {
    ($throttle:expr, $key:expr, $($arg:tt)+) => {
        if let Some(suppressed) = $throttle.check($key) {
            if suppressed > 0 {
                tracing::warn!("{} ({} similar suppressed)", format!($($arg)+), suppressed);
            } else {
                tracing::warn!($($arg)+);
            }
        }
    };
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn throttle_lets_one_through_per_period_and_counts() {
        let t = Throttle::new(Duration::from_secs(1));
        let t0 = Instant::now();
        assert_eq!(t.check_at("a", t0), Some(0));
        assert_eq!(t.check_at("a", t0 + Duration::from_millis(100)), None);
        assert_eq!(t.check_at("a", t0 + Duration::from_millis(200)), None);
        // Other keys are independent.
        assert_eq!(t.check_at("b", t0 + Duration::from_millis(200)), Some(0));
        assert_eq!(t.check_at("a", t0 + Duration::from_millis(1100)), Some(2));
        assert_eq!(t.check_at("a", t0 + Duration::from_millis(1200)), None);
    }
}
