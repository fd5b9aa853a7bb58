//! The time law (thesis 3.2): a trapezoidal velocity profile along the whole waypoint
//! polyline — accelerate, cruise, decelerate to rest at the goal — starting from the
//! wheelchair's current speed, sampled at τ into a time-stamped [`Trajectory`].
//!
//! Cases: from `v0 ≤ v_c` accelerate to the cruise speed `v_c`, cruise, brake (a triangle
//! with peak `v_p = √((2aL + v0²)/2)` when the path is too short to reach `v_c`); from
//! `v0 > v_c` brake to `v_c` first. When even braking at once cannot stop within the path
//! (`v0² / 2a > L`), the profile brakes uniformly at `v0² / 2L` and says that the limit was
//! exceeded.

use folla_types::{Trajectory, TrajectoryError, TrajectoryPoint, Vec2};
use thiserror::Error;

/// Speed and acceleration limits of the profile.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TvpLimits {
    /// Cruise speed v_c, m/s (> 0).
    pub cruise_speed: f64,
    /// Acceleration and deceleration limit a, m/s² (> 0).
    pub acceleration: f64,
}

/// Why no profile can be made.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum TvpError {
    #[error("path has no waypoint")]
    NoWaypoint,
    #[error("non-finite input: {0}")]
    NonFinite(&'static str),
    #[error("limits must be finite and > 0 (cruise {cruise} m/s, acceleration {accel} m/s²)")]
    BadLimits { cruise: f64, accel: f64 },
    #[error("sampling period τ = {0} s must be finite and > 0")]
    BadPeriod(f64),
    #[error(transparent)]
    Trajectory(#[from] TrajectoryError),
}

/// One phase of constant acceleration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Phase {
    /// Start time from the profile's start, s.
    pub t0: f64,
    /// Arc length at the start, m.
    pub s0: f64,
    /// Speed at the start, m/s.
    pub v0: f64,
    /// Acceleration, m/s².
    pub a: f64,
    /// Duration, s.
    pub duration: f64,
}

/// A speed profile over arc length `[0, length]`.
#[derive(Debug, Clone, PartialEq)]
pub struct Profile {
    pub phases: Vec<Phase>,
    pub length: f64,
    pub duration: f64,
    /// Highest speed reached, m/s.
    pub peak_speed: f64,
    /// The path was too short to reach the cruise speed (triangular profile).
    pub triangular: bool,
    /// The path was too short to stop within the acceleration limit; the profile brakes
    /// harder (`v0² / 2L`).
    pub decel_limit_exceeded: bool,
}

impl Profile {
    /// Plans the profile for a path of `length` starting at speed `v0` (negative speeds are
    /// taken as 0: the profile only moves forward along the path).
    pub fn new(length: f64, v0: f64, lim: TvpLimits) -> Result<Self, TvpError> {
        if !length.is_finite() || length < 0.0 {
            return Err(TvpError::NonFinite("path length"));
        }
        if !v0.is_finite() {
            return Err(TvpError::NonFinite("start speed"));
        }
        let (vc, a) = (lim.cruise_speed, lim.acceleration);
        if !(vc.is_finite() && vc > 0.0 && a.is_finite() && a > 0.0) {
            return Err(TvpError::BadLimits {
                cruise: vc,
                accel: a,
            });
        }
        let v0 = v0.max(0.0);
        let mut b = Builder::default();
        let mut triangular = false;
        let mut exceeded = false;
        if length <= 0.0 {
            // Nothing to travel.
        } else if v0 * v0 / (2.0 * a) >= length {
            let dec = v0 * v0 / (2.0 * length);
            exceeded = dec > a * (1.0 + 1e-12);
            b.push(v0, -dec, v0 / dec);
        } else if v0 <= vc {
            let d_acc = (vc * vc - v0 * v0) / (2.0 * a);
            let d_dec = vc * vc / (2.0 * a);
            if d_acc + d_dec <= length {
                b.push(v0, a, (vc - v0) / a);
                b.push(vc, 0.0, (length - d_acc - d_dec) / vc);
                b.push(vc, -a, vc / a);
            } else {
                triangular = true;
                let vp = ((2.0 * a * length + v0 * v0) / 2.0).sqrt();
                b.push(v0, a, (vp - v0) / a);
                b.push(vp, -a, vp / a);
            }
        } else {
            let d_dec1 = (v0 * v0 - vc * vc) / (2.0 * a);
            let d_dec2 = vc * vc / (2.0 * a);
            b.push(v0, -a, (v0 - vc) / a);
            b.push(vc, 0.0, ((length - d_dec1 - d_dec2) / vc).max(0.0));
            b.push(vc, -a, vc / a);
        }
        let peak = b
            .phases
            .iter()
            .map(|p| p.v0.max(p.v0 + p.a * p.duration))
            .fold(v0, f64::max);
        Ok(Self {
            duration: b.t,
            phases: b.phases,
            length,
            peak_speed: peak,
            triangular,
            decel_limit_exceeded: exceeded,
        })
    }

    /// The time at which the profile reaches arc length `s` (clamped to `[0, length]`): the
    /// inverse of [`Profile::at`]'s arc length, s from the profile's start.
    pub fn time_at(&self, s: f64) -> f64 {
        let s = s.clamp(0.0, self.length);
        let i = self.phases.partition_point(|p| p.s0 <= s).saturating_sub(1);
        let Some(p) = self.phases.get(i) else {
            return 0.0;
        };
        // s − s0 = v0 dt + a dt²/2, solved in the form that stays exact for a = 0 and for
        // braking (no cancellation of v0 against the square root).
        let ds = s - p.s0;
        let root = (p.v0 * p.v0 + 2.0 * p.a * ds).max(0.0).sqrt();
        let dt = if p.v0 + root > 0.0 {
            2.0 * ds / (p.v0 + root)
        } else {
            0.0
        };
        p.t0 + dt.clamp(0.0, p.duration)
    }

    /// Arc length and speed at time `t` (clamped to `[0, duration]`).
    pub fn at(&self, t: f64) -> (f64, f64) {
        if self.phases.is_empty() || t >= self.duration {
            return (self.length, 0.0);
        }
        let t = t.max(0.0);
        let i = self.phases.partition_point(|p| p.t0 <= t).saturating_sub(1);
        let p = &self.phases[i];
        let dt = (t - p.t0).clamp(0.0, p.duration);
        let s = p.s0 + p.v0 * dt + 0.5 * p.a * dt * dt;
        let v = (p.v0 + p.a * dt).max(0.0);
        (s.min(self.length), v)
    }
}

#[derive(Default)]
struct Builder {
    phases: Vec<Phase>,
    t: f64,
    s: f64,
}

impl Builder {
    fn push(&mut self, v0: f64, a: f64, duration: f64) {
        if duration <= 0.0 {
            return;
        }
        self.phases.push(Phase {
            t0: self.t,
            s0: self.s,
            v0,
            a,
            duration,
        });
        self.t += duration;
        self.s += v0 * duration + 0.5 * a * duration * duration;
    }
}

/// A polyline parametrised by arc length.
struct Polyline {
    pts: Vec<Vec2>,
    /// Cumulative length at each point.
    cum: Vec<f64>,
}

impl Polyline {
    fn new(waypoints: &[Vec2]) -> Self {
        let mut pts: Vec<Vec2> = Vec::with_capacity(waypoints.len());
        for &p in waypoints {
            if pts.last().is_none_or(|q: &Vec2| (p - q).norm() > 1e-12) {
                pts.push(p);
            }
        }
        let mut cum = vec![0.0];
        for w in pts.windows(2) {
            let l = cum[cum.len() - 1] + (w[1] - w[0]).norm();
            cum.push(l);
        }
        Self { pts, cum }
    }

    fn length(&self) -> f64 {
        self.cum[self.cum.len() - 1]
    }

    /// Arc lengths of the interior vertices (the corners between consecutive segments).
    fn corner_lengths(&self) -> &[f64] {
        let n = self.cum.len();
        if n > 2 {
            &self.cum[1..n - 1]
        } else {
            &[]
        }
    }

    /// Point and unit tangent at arc length `s`.
    fn at(&self, s: f64) -> (Vec2, Vec2) {
        if self.pts.len() < 2 {
            return (self.pts[0], Vec2::zeros());
        }
        let last_seg = self.pts.len() - 2;
        let i = self
            .cum
            .partition_point(|&c| c <= s)
            .saturating_sub(1)
            .min(last_seg);
        let (a, b) = (self.pts[i], self.pts[i + 1]);
        let seg = self.cum[i + 1] - self.cum[i];
        let u = (b - a) / seg;
        let f = ((s - self.cum[i]) / seg).clamp(0.0, 1.0);
        (a + (b - a) * f, u)
    }
}

/// What the time law came to.
#[derive(Debug, Clone, PartialEq)]
pub struct TimedPath {
    pub trajectory: Trajectory,
    pub profile: Profile,
}

/// Two poses closer in time than this, s, are one: a corner this close to a τ sample
/// moves the sample onto the corner instead of adding a pose (stamps must increase).
const SAME_INSTANT: f64 = 1e-9;

/// The time law along `waypoints` starting at time `t0` with speed `v0`, sampled every
/// `tau`, at every corner of the polyline and at the end of the profile: positions along
/// the polyline and velocities (speed × tangent of the segment being travelled; zero at the
/// end).
///
/// Deviation from the thesis (which samples at τ only): a pose at each corner. The straight
/// line between two τ samples on either side of a corner cuts it, and around a wall's end
/// that chord runs closer to the wall than the edges the planner checked. With the corners
/// as poses every segment between consecutive poses lies on one path segment, so it keeps
/// the clearance that segment was checked for.
pub fn time_law(
    waypoints: &[Vec2],
    t0: f64,
    v0: f64,
    lim: TvpLimits,
    tau: f64,
) -> Result<TimedPath, TvpError> {
    if waypoints.is_empty() {
        return Err(TvpError::NoWaypoint);
    }
    if !t0.is_finite() {
        return Err(TvpError::NonFinite("start time"));
    }
    if waypoints
        .iter()
        .any(|p| !(p.x.is_finite() && p.y.is_finite()))
    {
        return Err(TvpError::NonFinite("waypoint"));
    }
    if !(tau.is_finite() && tau > 0.0) {
        return Err(TvpError::BadPeriod(tau));
    }
    let line = Polyline::new(waypoints);
    let profile = Profile::new(line.length(), v0, lim)?;
    let mut points = Vec::new();
    for (t, corner) in pose_times(&profile, &line, tau) {
        let (s, v) = profile.at(t);
        // A pose moved onto a corner takes the corner's exact position.
        let (p, u) = line.at(corner.unwrap_or(s));
        points.push(TrajectoryPoint::new(t0 + t, p, u * v));
    }
    if profile.duration > 0.0 {
        let (p, _) = line.at(profile.length);
        points.push(TrajectoryPoint::new(
            t0 + profile.duration,
            p,
            Vec2::zeros(),
        ));
    }
    Ok(TimedPath {
        trajectory: Trajectory::new(points)?,
        profile,
    })
}

/// The times of the poses before the end, from the profile's start, in increasing order:
/// every τ (the last one kept clear of the end) merged with the times the profile reaches
/// the polyline's corners, each with the corner's arc length when it is a corner. A corner
/// within [`SAME_INSTANT`] of a τ sample replaces it.
fn pose_times(profile: &Profile, line: &Polyline, tau: f64) -> Vec<(f64, Option<f64>)> {
    let n = (profile.duration / tau).floor() as usize;
    // Keep the final sample at the exact end and never crowd it.
    let before_end = |t: f64| t <= profile.duration - 1e-6 * tau;
    let samples = (0..=n)
        .map(|k| k as f64 * tau)
        .filter(|&t| t == 0.0 || before_end(t));
    let corners: Vec<(f64, f64)> = line
        .corner_lengths()
        .iter()
        .map(|&s| (profile.time_at(s), s))
        .filter(|&(t, _)| t > 0.0 && before_end(t))
        .collect();
    let mut out: Vec<(f64, Option<f64>)> = Vec::with_capacity(n + 1 + corners.len());
    let mut next = corners.iter().peekable();
    for t in samples {
        while let Some(&&(tc, s)) = next.peek() {
            if tc > t + SAME_INSTANT {
                break;
            }
            next.next();
            if tc < t - SAME_INSTANT {
                push_increasing(&mut out, tc, Some(s));
            } else {
                // The corner is this sample's instant: the sample goes onto the corner.
                push_increasing(&mut out, t, Some(s));
            }
        }
        push_increasing(&mut out, t, None);
    }
    for &(tc, s) in next {
        push_increasing(&mut out, tc, Some(s));
    }
    out
}

/// Appends `(t, corner)` unless it is within [`SAME_INSTANT`] of the last time; then a
/// corner replaces a plain sample (the pose lands on the corner).
fn push_increasing(out: &mut Vec<(f64, Option<f64>)>, t: f64, corner: Option<f64>) {
    match out.last_mut() {
        Some(last) if t <= last.0 + SAME_INSTANT => {
            if last.1.is_none() {
                last.1 = corner;
            }
        }
        _ => out.push((t, corner)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const LIM: TvpLimits = TvpLimits {
        cruise_speed: 0.5,
        acceleration: 0.25,
    };

    #[test]
    fn trapezoid_by_hand() {
        // 0 → 0.5 m/s in 2 s (0.5 m), brake 2 s (0.5 m): 4 m leaves 3 m cruise = 6 s.
        let p = Profile::new(4.0, 0.0, LIM).unwrap();
        assert_eq!(p.phases.len(), 3);
        assert!((p.duration - 10.0).abs() < 1e-12);
        assert!(!p.triangular && !p.decel_limit_exceeded);
        let (s, v) = p.at(1.0);
        assert!((s - 0.125).abs() < 1e-12 && (v - 0.25).abs() < 1e-12);
        assert_eq!(p.at(10.0), (4.0, 0.0));
    }

    #[test]
    fn triangle_when_too_short() {
        // L = 0.5 m from rest: v_p = sqrt(0.25 * 0.5) = 0.3536 m/s.
        let p = Profile::new(0.5, 0.0, LIM).unwrap();
        assert!(p.triangular);
        assert!((p.peak_speed - (0.125f64).sqrt()).abs() < 1e-12);
        assert!((p.duration - 2.0 * (0.125f64).sqrt() / 0.25).abs() < 1e-12);
    }

    #[test]
    fn from_above_cruise_brakes_first() {
        let p = Profile::new(5.0, 0.7, LIM).unwrap();
        assert!((p.phases[0].a + 0.25).abs() < 1e-12);
        assert!((p.peak_speed - 0.7).abs() < 1e-12);
        assert!((p.at(p.duration).0 - 5.0).abs() < 1e-12);
    }

    #[test]
    fn too_short_to_stop_brakes_harder_and_says_so() {
        let p = Profile::new(0.1, 0.5, LIM).unwrap();
        assert!(p.decel_limit_exceeded);
        assert!((p.phases[0].a + 0.25 / 0.2).abs() < 1e-12);
    }

    #[test]
    fn samples_follow_the_polyline_at_tau() {
        let wp = [
            Vec2::new(0.0, 0.0),
            Vec2::new(2.0, 0.0),
            Vec2::new(2.0, 2.0),
        ];
        let tl = time_law(&wp, 100.0, 0.0, LIM, 0.2).unwrap();
        let pts = tl.trajectory.points();
        assert_eq!(pts[0].t, 100.0);
        assert!((pts[1].t - 100.2).abs() < 1e-12);
        let last = pts[pts.len() - 1];
        assert!((last.position - Vec2::new(2.0, 2.0)).norm() < 1e-12);
        assert_eq!(last.velocity, Vec2::zeros());
        assert!((last.t - 100.0 - tl.profile.duration).abs() < 1e-12);
        // At t = 6 s the chair is 0.5 + 0.5·4 = 2.5 m along: on the second leg, moving +y.
        let mid = tl.trajectory.sample(106.0);
        assert!((mid.position - Vec2::new(2.0, 0.5)).norm() < 1e-9);
    }

    /// Whether `q` lies on the segment `a`–`b` (to rounding).
    fn on_segment(q: Vec2, a: Vec2, b: Vec2) -> bool {
        crate::collision::distance_point_segment(q, a, b) < 1e-9
    }

    #[test]
    fn every_corner_is_a_pose_and_no_chord_cuts_one() {
        // Corners at arc lengths 0.93 and 1.71: neither is a τ sample's (0.1 m apart when
        // cruising); the second turn is sharp, as around a wall's end.
        let wp = [
            Vec2::new(0.0, 0.0),
            Vec2::new(0.93, 0.0),
            Vec2::new(0.93, 0.78),
            Vec2::new(0.2, 0.5),
        ];
        for v0 in [0.0, 0.3, 0.7] {
            let tl = time_law(&wp, 5.0, v0, LIM, 0.2).unwrap();
            let pts = tl.trajectory.points();
            for c in &wp[1..3] {
                assert!(
                    pts.iter().any(|p| (p.position - c).norm() < 1e-9),
                    "corner {c:?} is not a pose (v0 {v0})"
                );
            }
            // Each pair of consecutive poses lies on one segment of the polyline.
            for w in pts.windows(2) {
                let (a, b) = (w[0].position, w[1].position);
                assert!(
                    wp.windows(2)
                        .any(|s| on_segment(a, s[0], s[1]) && on_segment(b, s[0], s[1])),
                    "{a:?} → {b:?} leaves the polyline (v0 {v0})"
                );
                assert!(w[1].t > w[0].t);
            }
            // The corner poses are where the profile puts the corners.
            let corner_t = 5.0 + tl.profile.time_at(0.93);
            assert!((tl.trajectory.sample(corner_t).position - wp[1]).norm() < 1e-9);
        }
    }

    #[test]
    fn time_at_inverts_the_profile() {
        for (len, v0) in [(4.0, 0.0), (0.5, 0.0), (5.0, 0.7), (0.1, 0.5), (3.0, 0.2)] {
            let p = Profile::new(len, v0, LIM).unwrap();
            for k in 0..=20 {
                let s = len * k as f64 / 20.0;
                let t = p.time_at(s);
                assert!((p.at(t).0 - s).abs() < 1e-9, "len {len} v0 {v0} s {s}");
            }
        }
    }

    #[test]
    fn single_point_path_is_one_sample() {
        let tl = time_law(&[Vec2::new(1.0, 1.0)], 3.0, 0.2, LIM, 0.2).unwrap();
        assert_eq!(tl.trajectory.points().len(), 1);
        assert_eq!(tl.trajectory.first().velocity, Vec2::zeros());
    }
}
