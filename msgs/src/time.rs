//! Time ⇄ seconds (f64) and nanoseconds, Duration likewise, with nanosec normalisation.
//!
//! A ROS time is `sec + nanosec·1e-9` with `nanosec ∈ [0, 1e9)`; negative times have a
//! negative `sec` and a positive `nanosec` (−0.25 s is `{sec: -1, nanosec: 750_000_000}`).
//! Values beyond the int32 seconds range saturate.

use crate::builtin_interfaces::{Duration, Time};

const NANOS_PER_SEC: i64 = 1_000_000_000;

/// Splits nanoseconds into (sec, nanosec) with nanosec in [0, 1e9), saturating sec to i32.
fn split_nanos(nanos: i64) -> (i32, u32) {
    let sec = nanos.div_euclid(NANOS_PER_SEC);
    let nsec = nanos.rem_euclid(NANOS_PER_SEC);
    if sec > i64::from(i32::MAX) {
        (i32::MAX, 999_999_999)
    } else if sec < i64::from(i32::MIN) {
        (i32::MIN, 0)
    } else {
        // Both casts are in range by the checks above and rem_euclid.
        (sec as i32, nsec as u32)
    }
}

/// Rounds seconds to nanoseconds; NaN maps to 0, ±inf and huge values saturate.
fn seconds_to_nanos(seconds: f64) -> i64 {
    if seconds.is_nan() {
        return 0;
    }
    // `as` saturates for out-of-range floats.
    (seconds * 1e9).round() as i64
}

fn join_nanos(sec: i32, nanosec: u32) -> i64 {
    i64::from(sec) * NANOS_PER_SEC + i64::from(nanosec)
}

impl Time {
    /// A time from its parts, carrying whole seconds out of `nanosec`.
    pub fn new(sec: i32, nanosec: u32) -> Self {
        Self::from_nanos(join_nanos(sec, nanosec))
    }

    /// A time from seconds, rounded to the nanosecond.
    pub fn from_seconds(seconds: f64) -> Self {
        Self::from_nanos(seconds_to_nanos(seconds))
    }

    /// A time from nanoseconds (saturating outside the int32 seconds range).
    pub fn from_nanos(nanos: i64) -> Self {
        let (sec, nanosec) = split_nanos(nanos);
        Self { sec, nanosec }
    }

    /// This time in seconds.
    pub fn as_seconds(&self) -> f64 {
        f64::from(self.sec) + f64::from(self.nanosec) * 1e-9
    }

    /// This time in nanoseconds (exact; a non-normalised `nanosec` is carried).
    pub fn as_nanos(&self) -> i64 {
        join_nanos(self.sec, self.nanosec)
    }

    /// The same instant with `nanosec` in `[0, 1e9)`.
    pub fn normalized(&self) -> Self {
        Self::from_nanos(self.as_nanos())
    }

    /// `self − other` as a duration (saturating); also `self - other`.
    pub fn since(&self, other: Time) -> Duration {
        Duration::from_nanos(self.as_nanos().saturating_sub(other.as_nanos()))
    }
}

impl Duration {
    /// A duration from its parts, carrying whole seconds out of `nanosec`.
    pub fn new(sec: i32, nanosec: u32) -> Self {
        Self::from_nanos(join_nanos(sec, nanosec))
    }

    /// A duration from seconds, rounded to the nanosecond.
    pub fn from_seconds(seconds: f64) -> Self {
        Self::from_nanos(seconds_to_nanos(seconds))
    }

    /// A duration from nanoseconds (saturating outside the int32 seconds range).
    pub fn from_nanos(nanos: i64) -> Self {
        let (sec, nanosec) = split_nanos(nanos);
        Self { sec, nanosec }
    }

    /// This duration in seconds.
    pub fn as_seconds(&self) -> f64 {
        f64::from(self.sec) + f64::from(self.nanosec) * 1e-9
    }

    /// This duration in nanoseconds.
    pub fn as_nanos(&self) -> i64 {
        join_nanos(self.sec, self.nanosec)
    }

    /// The same span with `nanosec` in `[0, 1e9)`.
    pub fn normalized(&self) -> Self {
        Self::from_nanos(self.as_nanos())
    }
}

impl From<std::time::Duration> for Duration {
    fn from(d: std::time::Duration) -> Self {
        Self::from_nanos(i64::try_from(d.as_nanos()).unwrap_or(i64::MAX))
    }
}

impl std::ops::Add<Duration> for Time {
    type Output = Time;
    /// `self + d` (saturating).
    fn add(self, d: Duration) -> Time {
        Time::from_nanos(self.as_nanos().saturating_add(d.as_nanos()))
    }
}

impl std::ops::Sub<Time> for Time {
    type Output = Duration;
    /// `self − other` (saturating).
    fn sub(self, other: Time) -> Duration {
        self.since(other)
    }
}
