//! The node clock: wall time, or simulated time from `/clock` when `use_sim_time` is true.
//!
//! ROS 2 semantics: with `use_sim_time`, time is whatever the last `rosgraph_msgs/Clock`
//! said, and zero before the first one arrives ([`Clock::has_time`] tells them apart). The
//! `/clock` subscription itself is made by [`crate::NodeRuntime`] (best effort, keep last 1);
//! this type is the shared state it feeds, so it can be tested without DDS.
//!
//! We do not use ros2-client's built-in sim time: its spinner subscribes `/clock` with type
//! `builtin_interfaces/Time`, which Cyclone DDS and rclpy publishers never match.

use std::sync::{
    atomic::{AtomicBool, AtomicI64, Ordering},
    Arc,
};

use folla_msgs::Time;

/// Shared node clock; clones see the same time.
#[derive(Debug, Clone)]
pub struct Clock {
    inner: Arc<Inner>,
}

#[derive(Debug)]
struct Inner {
    use_sim_time: bool,
    sim_nanos: AtomicI64,
    has_sim: AtomicBool,
}

impl Clock {
    /// A clock; `use_sim_time` as the parameter says.
    pub fn new(use_sim_time: bool) -> Self {
        Self {
            inner: Arc::new(Inner {
                use_sim_time,
                sim_nanos: AtomicI64::new(0),
                has_sim: AtomicBool::new(false),
            }),
        }
    }

    /// Does this clock follow `/clock`?
    pub fn use_sim_time(&self) -> bool {
        self.inner.use_sim_time
    }

    /// Feeds one `/clock` sample. Simulated time never runs backwards here: an older sample
    /// (reordered best-effort delivery) is ignored, except that a jump back by more than
    /// 1 s is taken as a simulator restart and accepted.
    pub fn update(&self, t: Time) {
        let n = t.as_nanos();
        let cur = self.inner.sim_nanos.load(Ordering::Acquire);
        if !self.inner.has_sim.load(Ordering::Acquire) || n >= cur || cur - n > 1_000_000_000 {
            self.inner.sim_nanos.store(n, Ordering::Release);
            self.inner.has_sim.store(true, Ordering::Release);
        }
    }

    /// Is there a time to give: always with wall time, after the first `/clock` with sim time.
    pub fn has_time(&self) -> bool {
        !self.inner.use_sim_time || self.inner.has_sim.load(Ordering::Acquire)
    }

    /// Now, in nanoseconds since the epoch (or since the simulation's zero).
    pub fn now_nanos(&self) -> i64 {
        if self.inner.use_sim_time {
            self.inner.sim_nanos.load(Ordering::Acquire)
        } else {
            wall_nanos()
        }
    }

    /// Now, as a message stamp.
    pub fn now(&self) -> Time {
        Time::from_nanos(self.now_nanos())
    }

    /// Now, or `None` while the clock has no time (sim time before the first `/clock`): the
    /// time handed to a node core with each input.
    pub fn now_opt(&self) -> Option<Time> {
        self.has_time().then(|| self.now())
    }

    /// Now, in seconds.
    pub fn now_secs(&self) -> f64 {
        self.now_nanos() as f64 * 1e-9
    }
}

/// Wall-clock nanoseconds since the Unix epoch (0 if the system clock is before it).
pub fn wall_nanos() -> i64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| i64::try_from(d.as_nanos()).unwrap_or(i64::MAX))
        .unwrap_or(0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sim_time_follows_clock_messages() {
        let c = Clock::new(true);
        assert!(!c.has_time());
        assert_eq!(c.now_nanos(), 0);
        c.update(Time::from_seconds(12.5));
        assert!(c.has_time());
        assert_eq!(c.now(), Time::from_seconds(12.5));
        assert!((c.now_secs() - 12.5).abs() < 1e-9);
        // A slightly older sample is ignored, a restart is taken.
        c.update(Time::from_seconds(12.4));
        assert_eq!(c.now(), Time::from_seconds(12.5));
        c.update(Time::from_seconds(0.1));
        assert_eq!(c.now(), Time::from_seconds(0.1));
    }

    #[test]
    fn wall_time_ignores_clock_messages() {
        let c = Clock::new(false);
        assert!(c.has_time());
        c.update(Time::from_seconds(5.0));
        // Some time after 2020-01-01.
        assert!(c.now_secs() > 1.577e9);
        let clone = c.clone();
        assert!(!clone.use_sim_time());
    }
}
