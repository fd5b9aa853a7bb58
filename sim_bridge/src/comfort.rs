//! What the passenger feels: the chair's (point C's) accelerations, jerk, steering reversals,
//! reversing and emergency stops, from the simulator's ground truth — the twist it integrates
//! at every step, not the commands nor point P.
//!
//! Definitions (the README's "Comfort" and docs/interfaces.md's report table repeat them):
//! - every derivative is a difference over the window W = [`COMFORT_WINDOW_S`] (0.2 s, the
//!   controller's period) of the twist's means over the last W, `v̄(t)` and `ω̄(t)`:
//!   `a(t) = (v̄(t) − v̄(t − W)) / W`, `α(t) = (ω̄(t) − ω̄(t − W)) / W`,
//!   `j(t) = (a(t) − a(t − W)) / W`, evaluated at every integration step from t = W (2W for
//!   j). A chair driven by 5 Hz commands changes speed in steps; a step of Δv reads Δv / W at
//!   its peak, the acceleration the command asked for, not an impulse of the integration
//!   step, and a staircase of such steps reads its slope. The means make the reading depend
//!   on the steps' average rate only: with plain differences, two steps of a_max τ that land
//!   a little less than W apart (a command late by one odometry period, or DDS jitter) read
//!   as 2 a_max;
//! - `accel_p95`, `accel_max`: nearest-rank p95 and maximum of |a|, m/s²;
//!   `angular_accel_p95`, `angular_accel_max`: the same of |α|, rad/s²; `jerk_p95`: of |j|,
//!   m/s³;
//! - `omega_reversals`: ω read every W from t = 0; a reversal is two consecutive changes of
//!   opposite sign, each larger than [`REVERSAL_STEP`] (0.2 rad/s) — a zigzag of the steering;
//! - `reverse_s`: time with v below −[`REVERSE_SPEED`] (driving backwards), s;
//! - `emergency_stops`: braking episodes (a·v < 0) in which |a| exceeds 1.05 × the comfort
//!   limit `a_limit` (the controller's `a_max`); an episode ends when |a| is back within the
//!   limit.

use folla_types::stats::percentile;
use serde::{Deserialize, Serialize};
use std::collections::VecDeque;

/// Window of every difference quotient, s.
pub const COMFORT_WINDOW_S: f64 = 0.2;
/// Least change of ω, each way, that makes a reversal, rad/s.
pub const REVERSAL_STEP: f64 = 0.2;
/// Speed below which (negative) the chair counts as reversing, m/s.
pub const REVERSE_SPEED: f64 = 0.01;
/// Factor over the comfort limit that makes a braking an emergency stop.
pub const EMERGENCY_FACTOR: f64 = 1.05;

/// report.json `comfort`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Comfort {
    pub accel_p95: f64,
    pub accel_max: f64,
    pub angular_accel_p95: f64,
    pub angular_accel_max: f64,
    pub jerk_p95: f64,
    pub omega_reversals: u32,
    pub reverse_s: f64,
    pub emergency_stops: u32,
}

/// One integration step's window means and the acceleration derived at it.
#[derive(Debug, Clone, Copy)]
struct Entry {
    t: f64,
    /// v̄ and ω̄ over the window ending here.
    v: f64,
    omega: f64,
    /// a at this step, once a window of history exists.
    a: Option<f64>,
}

/// One integration step's twist, held for `dt` before `t`.
#[derive(Debug, Clone, Copy)]
struct Sample {
    t: f64,
    dt: f64,
    v: f64,
    omega: f64,
}

/// The time-weighted means of v and ω over the last W.
#[derive(Debug, Clone, Default)]
struct WindowMean {
    samples: VecDeque<Sample>,
    sum_dt: f64,
    sum_v: f64,
    sum_omega: f64,
}

impl WindowMean {
    fn push(&mut self, s: Sample) -> (f64, f64) {
        while self
            .samples
            .front()
            .is_some_and(|f| f.t <= s.t - COMFORT_WINDOW_S + TIME_EPS)
        {
            if let Some(f) = self.samples.pop_front() {
                self.sum_dt -= f.dt;
                self.sum_v -= f.v * f.dt;
                self.sum_omega -= f.omega * f.dt;
            }
        }
        self.samples.push_back(s);
        self.sum_dt += s.dt;
        self.sum_v += s.v * s.dt;
        self.sum_omega += s.omega * s.dt;
        if self.sum_dt > TIME_EPS {
            (self.sum_v / self.sum_dt, self.sum_omega / self.sum_dt)
        } else {
            (s.v, s.omega)
        }
    }
}

/// Accumulates [`Comfort`] from the twist at every integration step.
#[derive(Debug, Clone)]
pub struct ComfortMeter {
    a_limit: f64,
    means: WindowMean,
    /// The last window and a step of window means (oldest first).
    history: VecDeque<Entry>,
    accel: Vec<f64>,
    angular: Vec<f64>,
    jerk: Vec<f64>,
    /// ω read every W, and the index of the next reading.
    omega_grid: Vec<f64>,
    next_grid: u64,
    reverse_s: f64,
    emergency_stops: u32,
    in_emergency: bool,
}

/// Slack on time comparisons (integration steps of 1/300 s add up with rounding), s.
const TIME_EPS: f64 = 1e-9;

impl ComfortMeter {
    /// `a_limit`: the comfort limit of linear acceleration (the controller's `a_max`), m/s².
    pub fn new(a_limit: f64) -> Self {
        Self {
            a_limit,
            means: WindowMean::default(),
            history: VecDeque::new(),
            accel: Vec::new(),
            angular: Vec::new(),
            jerk: Vec::new(),
            omega_grid: Vec::new(),
            next_grid: 0,
            reverse_s: 0.0,
            emergency_stops: 0,
            in_emergency: false,
        }
    }

    /// The twist (v, ω) of C at time `t`, `dt` after the previous call; returns the signed
    /// accelerations (a, α) read at `t`, once a window has passed (plots).
    pub fn observe(&mut self, t: f64, dt: f64, v: f64, omega: f64) -> Option<(f64, f64)> {
        if v < -REVERSE_SPEED {
            self.reverse_s += dt;
        }
        while self.next_grid as f64 * COMFORT_WINDOW_S <= t + TIME_EPS {
            self.omega_grid.push(omega);
            self.next_grid += 1;
        }
        let v_raw = v;
        let (v, omega) = self.means.push(Sample { t, dt, v, omega });
        // Drop what is older than one window, keeping the entry at t − W.
        while self
            .history
            .get(1)
            .is_some_and(|e| e.t <= t - COMFORT_WINDOW_S + TIME_EPS)
        {
            self.history.pop_front();
        }
        let back = self
            .history
            .front()
            .filter(|e| e.t <= t - COMFORT_WINDOW_S + TIME_EPS)
            .copied();
        let a = back.map(|e| (v - e.v) / COMFORT_WINDOW_S);
        let mut read = None;
        if let (Some(e), Some(a)) = (back, a) {
            let alpha = (omega - e.omega) / COMFORT_WINDOW_S;
            self.accel.push(a.abs());
            self.angular.push(alpha.abs());
            if let Some(a0) = e.a {
                self.jerk.push(((a - a0) / COMFORT_WINDOW_S).abs());
            }
            self.track_emergency(a, v_raw);
            read = Some((a, alpha));
        }
        self.history.push_back(Entry { t, v, omega, a });
        read
    }

    fn track_emergency(&mut self, a: f64, v: f64) {
        let braking = a * v < 0.0 || (v == 0.0 && a != 0.0);
        if !self.in_emergency && braking && a.abs() > EMERGENCY_FACTOR * self.a_limit {
            self.in_emergency = true;
            self.emergency_stops += 1;
        } else if self.in_emergency && a.abs() <= self.a_limit {
            self.in_emergency = false;
        }
    }

    /// The figures so far.
    pub fn comfort(&self) -> Comfort {
        let p95 = |v: &[f64]| percentile(v, 0.95).unwrap_or(0.0);
        let max = |v: &[f64]| v.iter().copied().fold(0.0, f64::max);
        Comfort {
            accel_p95: p95(&self.accel),
            accel_max: max(&self.accel),
            angular_accel_p95: p95(&self.angular),
            angular_accel_max: max(&self.angular),
            jerk_p95: p95(&self.jerk),
            omega_reversals: reversals(&self.omega_grid),
            reverse_s: self.reverse_s,
            emergency_stops: self.emergency_stops,
        }
    }
}

/// Pairs of consecutive changes of `omega` of opposite sign, each over [`REVERSAL_STEP`].
fn reversals(omega: &[f64]) -> u32 {
    let steps: Vec<f64> = omega.windows(2).map(|w| w[1] - w[0]).collect();
    steps
        .windows(2)
        .filter(|d| d[0].abs() > REVERSAL_STEP && d[1].abs() > REVERSAL_STEP && d[0] * d[1] < 0.0)
        .count() as u32
}

#[cfg(test)]
mod tests {
    use super::*;

    const DT: f64 = 1.0 / 300.0;

    /// Feeds `twist(t)` for `seconds` at 300 Hz.
    fn run(a_limit: f64, seconds: f64, twist: impl Fn(f64) -> (f64, f64)) -> Comfort {
        let mut m = ComfortMeter::new(a_limit);
        let n = (seconds / DT).round() as usize;
        for k in 0..=n {
            let t = k as f64 * DT;
            let (v, w) = twist(t);
            m.observe(t, if k == 0 { 0.0 } else { DT }, v, w);
        }
        m.comfort()
    }

    /// The value at the start of the 0.2 s command period holding `t`.
    fn held(t: f64, f: impl Fn(f64) -> f64) -> f64 {
        f((t / 0.2 + 1e-9).floor() * 0.2)
    }

    #[test]
    fn a_ramp_in_command_steps_reads_as_its_slope() {
        // 0.3 m/s² in 5 Hz steps up to 0.6 m/s, then cruise: a = 0.3, never more.
        let c = run(0.3, 6.0, |t| (held(t, |s| (0.3 * s).min(0.6)), 0.0));
        assert!((c.accel_max - 0.3).abs() < 1e-9, "{c:?}");
        assert!(c.accel_p95 <= 0.3 + 1e-9, "{c:?}");
        assert_eq!(c.emergency_stops, 0);
        assert_eq!(c.omega_reversals, 0);
        assert_eq!(c.reverse_s, 0.0);
        assert_eq!(c.angular_accel_max, 0.0);
    }

    #[test]
    fn a_hard_stop_is_one_emergency_stop() {
        // Cruise at 0.6 m/s, then zero at once at 3 s: a = 3 m/s² over the window.
        let c = run(0.3, 5.0, |t| (if t < 3.0 { 0.6 } else { 0.0 }, 0.0));
        assert!((c.accel_max - 3.0).abs() < 1e-9, "{c:?}");
        assert_eq!(c.emergency_stops, 1, "{c:?}");
        // Jerk: a goes 0 → −3 → 0 m/s² in a triangle two windows wide, so j runs 0 → −15 → 15
        // → 0 m/s³ linearly over three windows (0.6 s); |j| exceeds x for 0.6 (1 − x/15) s, and
        // the p95 of the 4.6 s with a jerk reading is where that is 0.23 s: 9.25 m/s³.
        assert!((c.jerk_p95 - 9.25).abs() < 1e-6, "{c:?}");
    }

    #[test]
    fn a_command_late_by_one_odometry_period_is_not_a_jolt() {
        // 0.3 m/s² in steps of 0.06 m/s every 0.2 s, except one step 20 ms late (the next on
        // time): the steps around it are 0.22 and 0.18 s apart. Plain differences over W read
        // two steps (0.6 m/s²) there; the means read the average rate, 0.06 / 0.18 s.
        let at = |s: f64| if (1.0..1.02).contains(&s) { s - 0.2 } else { s };
        let c = run(0.3, 3.0, |t| {
            (0.06 * ((at(t) / 0.2 + 1e-9).floor()).min(10.0), 0.0)
        });
        assert!(c.accel_max < 0.06 / 0.18 + 1e-9, "{c:?}");
        assert_eq!(c.emergency_stops, 0, "{c:?}");
    }

    #[test]
    fn a_zigzag_counts_its_reversals_and_smooth_steering_none() {
        // ω alternating ±0.3 rad/s every 0.2 s, read at 0, 0.2, …, 1.8 s: 10 readings, 9 changes of 0.6 each
        // way, so 8 pairs of opposite changes.
        let c = run(0.3, 1.9, |t| {
            (
                0.3,
                if held(t, |s| s) / 0.2 % 2.0 < 0.5 {
                    0.3
                } else {
                    -0.3
                },
            )
        });
        assert_eq!(c.omega_reversals, 8, "{c:?}");
        assert!((c.angular_accel_max - 3.0).abs() < 1e-9, "{c:?}");
        // A slow turn in and out (one change each way, of 0.1 rad/s): none.
        let c = run(0.3, 3.0, |t| {
            (0.3, if (1.0..2.0).contains(&t) { 0.1 } else { 0.0 })
        });
        assert_eq!(c.omega_reversals, 0);
    }

    #[test]
    fn reversing_time_is_counted() {
        let c = run(0.3, 4.0, |t| {
            (if (1.0..2.5).contains(&t) { -0.2 } else { 0.0 }, 0.0)
        });
        assert!((c.reverse_s - 1.5).abs() < 2.0 * DT, "{c:?}");
    }
}
