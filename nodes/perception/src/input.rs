//! Checks on when an input was measured, before its data is used: the node core
//! ([`crate::PerceptionNode`]) runs them on every scan and cloud against the node clock.
//!
//! - A stamp older than `max_input_age` is stale: the world has moved on since.
//! - A stamp ahead of the clock by more than `max_input_lead` comes from a sensor clock gone
//!   wrong; used, it would hold back every later scan (a cycle cannot go back in time).
//! - A cycle stamped before the previous one is dropped, unless the clock itself went back by
//!   more than [`CLOCK_RESTART`] (a simulator restart, a bag looping): then the tracks are
//!   reset and the cycle used.

/// A jump of the node clock backwards by more than this is a restart, s (as `folla_ros::Clock`
/// takes it).
pub const CLOCK_RESTART: f64 = 1.0;

/// What an input's stamp says about its data.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum StampVerdict {
    /// Recent enough to use (or no clock to compare with yet).
    Fresh,
    /// Older than the allowed age by the clock; `age` in s.
    Stale {
        /// now − stamp, s.
        age: f64,
    },
    /// Ahead of the clock by more than the allowed lead; `lead` in s.
    Ahead {
        /// stamp − now, s.
        lead: f64,
    },
}

/// Compares an input's `stamp` with the clock's `now` (s; `None` before the first `/clock`
/// under `use_sim_time`, when nothing can be judged): stale beyond `max_age`, ahead beyond
/// `max_lead`.
///
/// ```
/// use folla_perception::{check_stamp, StampVerdict};
/// assert_eq!(check_stamp(99.9, Some(100.0), 1.0, 0.5), StampVerdict::Fresh);
/// assert_eq!(check_stamp(70.0, Some(100.0), 1.0, 0.5), StampVerdict::Stale { age: 30.0 });
/// assert_eq!(check_stamp(70.0, None, 1.0, 0.5), StampVerdict::Fresh);
/// ```
pub fn check_stamp(stamp: f64, now: Option<f64>, max_age: f64, max_lead: f64) -> StampVerdict {
    let Some(now) = now else {
        return StampVerdict::Fresh;
    };
    let age = now - stamp;
    if age > max_age {
        StampVerdict::Stale { age }
    } else if -age > max_lead {
        StampVerdict::Ahead { lead: -age }
    } else {
        StampVerdict::Fresh
    }
}

/// What to do with a cycle stamped before the previous cycle.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BackwardsAction {
    /// Inputs arrived out of order: drop this cycle, keep the tracks.
    Drop,
    /// The clock went back (restart): reset the tracks and run the cycle.
    Reset,
}

/// The rule for a cycle stamped before the previous cycle's `previous` stamp, given the
/// clock's `now` (s; `None` when unknown).
///
/// ```
/// use folla_perception::{on_time_backwards, BackwardsAction};
/// assert_eq!(on_time_backwards(Some(100.0), 100.05), BackwardsAction::Drop);
/// assert_eq!(on_time_backwards(Some(0.3), 100.0), BackwardsAction::Reset);
/// ```
pub fn on_time_backwards(now: Option<f64>, previous: f64) -> BackwardsAction {
    match now {
        Some(now) if now + CLOCK_RESTART < previous => BackwardsAction::Reset,
        _ => BackwardsAction::Drop,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stamps_are_judged_against_the_clock() {
        let v = |stamp, now| check_stamp(stamp, now, 1.0, 0.5);
        assert_eq!(v(10.0, Some(10.0)), StampVerdict::Fresh);
        assert_eq!(v(9.0, Some(10.0)), StampVerdict::Fresh);
        assert_eq!(v(10.5, Some(10.0)), StampVerdict::Fresh);
        assert_eq!(v(8.5, Some(10.0)), StampVerdict::Stale { age: 1.5 });
        assert_eq!(v(12.0, Some(10.0)), StampVerdict::Ahead { lead: 2.0 });
        assert_eq!(v(-1e9, None), StampVerdict::Fresh);
    }

    #[test]
    fn only_a_clock_jump_resets() {
        assert_eq!(on_time_backwards(Some(10.0), 10.2), BackwardsAction::Drop);
        assert_eq!(on_time_backwards(Some(10.0), 10.9), BackwardsAction::Drop);
        assert_eq!(on_time_backwards(Some(10.0), 11.5), BackwardsAction::Reset);
        assert_eq!(on_time_backwards(None, 11.5), BackwardsAction::Drop);
    }
}
