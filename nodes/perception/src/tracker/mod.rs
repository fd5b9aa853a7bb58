//! Multi-target tracking of virtual boxes: one constant-velocity Kalman filter per track,
//! gated global-nearest-neighbour association (Hungarian), birth after M hits in N cycles,
//! death after a timeout, stable monotonic ids.
//!
//! Association: optimal assignment (Hungarian) rather than greedy nearest neighbour, because
//! greedy swaps ids when two pedestrians pass close (the first track served takes the
//! detection the second needed); with ≤ 30 tracks it costs a few µs. The cost of pairing a
//! track with a detection is the negative log-likelihood of the innovation,
//! `νᵀS⁻¹ν + ln det S` (so a coasting track with a wide covariance does not steal detections
//! from a tight one), and a pair is allowed only inside both gates: `νᵀS⁻¹ν ≤ gate_chi2` and
//! `|ν| ≤ gate_distance`. Confirmed tracks are served first, tentative ones from the
//! detections left over, so clutter cannot take a pedestrian's detection.
//!
//! Out of range or occluded means not seen: a track without a detection coasts on its
//! prediction. It stays alive for `track_timeout` (so a pedestrian hidden for a second keeps
//! its id), but is published only while confirmed and updated within `publish_coast_time`.
//! A confirmed track the caller finds *hidden* (no lidar saw through its predicted place,
//! [`crate::occlusion`]) is published and kept alive longer, up to `occluded_coast_time`: a
//! person walking behind another for two seconds is still there, and the controller must
//! still see them. Only tracks seen for `occlusion_min_seen_time` get that credit.

mod hungarian;
mod kalman;

pub use hungarian::assign;
pub use kalman::{ConstantVelocityKf, Innovation};

use crate::error::PerceptionError;
use folla_types::{Obstacle, Vec2};

/// A cost no allowed pairing reaches: marks a gated-out pair for the Hungarian solver.
const FORBIDDEN: f64 = 1e9;

/// Tracker settings (from [`crate::PerceptionParams`]; units as documented there).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackerParams {
    pub process_noise: f64,
    pub measurement_noise: f64,
    pub initial_velocity_std: f64,
    pub gate_chi2: f64,
    pub gate_distance: f64,
    pub birth_hits: u32,
    pub birth_window: u32,
    pub track_timeout: f64,
    pub publish_coast_time: f64,
    pub occluded_coast_time: f64,
    pub occlusion_min_seen_time: f64,
    pub coast_radius_growth: f64,
    pub radius_filter_gain: f64,
}

/// One measured virtual box handed to the tracker.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Detection {
    /// Centre, m, global frame.
    pub center: Vec2,
    /// Radius, m.
    pub radius: f64,
}

/// One track.
#[derive(Debug, Clone, PartialEq)]
pub struct Track {
    /// Public id, given when the track is confirmed (monotonic, never reused); `None` while
    /// tentative.
    pub id: Option<u32>,
    /// The filter, predicted to the last cycle's stamp (and corrected if it was updated).
    pub kf: ConstantVelocityKf,
    /// Low-pass filtered virtual-box radius, m.
    pub radius: f64,
    /// Stamp of the first detection, s.
    pub born: f64,
    /// Stamp of the last detection, s.
    pub last_update: f64,
    /// Whether the last cycle updated it.
    pub updated: bool,
    /// Whether the last cycle found it coasting out of every lidar's clear view (only judged
    /// for confirmed tracks coasting beyond `publish_coast_time`).
    pub hidden: bool,
    /// Hit history, one bit per cycle, newest in bit 0.
    hits: u32,
    /// Cycles lived, saturating.
    cycles: u32,
}

impl Track {
    pub fn is_confirmed(&self) -> bool {
        self.id.is_some()
    }

    pub fn position(&self) -> Vec2 {
        self.kf.position()
    }

    pub fn velocity(&self) -> Vec2 {
        self.kf.velocity()
    }

    /// The track as an obstacle (id 0 while tentative).
    pub fn obstacle(&self) -> Obstacle {
        Obstacle::new(
            self.id.unwrap_or(0),
            self.position(),
            self.velocity(),
            self.radius,
        )
    }
}

/// The set of tracks and the rules of their lives.
#[derive(Debug, Clone)]
pub struct Tracker {
    params: TrackerParams,
    tracks: Vec<Track>,
    next_id: u32,
    stamp: Option<f64>,
}

impl Tracker {
    pub fn new(params: TrackerParams) -> Self {
        Self {
            params,
            tracks: Vec::new(),
            next_id: 1,
            stamp: None,
        }
    }

    /// All live tracks, tentative ones included, in creation order.
    pub fn tracks(&self) -> &[Track] {
        &self.tracks
    }

    /// Stamp of the last cycle, s.
    pub fn stamp(&self) -> Option<f64> {
        self.stamp
    }

    /// Forgets every track (ids keep counting up).
    pub fn reset(&mut self) {
        self.tracks.clear();
        self.stamp = None;
    }

    /// First half of a cycle: predicts every track to `stamp`. Refuses a non-finite stamp or
    /// one before the previous cycle's, leaving the tracks as they were.
    pub fn predict(&mut self, stamp: f64) -> Result<(), PerceptionError> {
        if !stamp.is_finite() {
            return Err(PerceptionError::NonFiniteStamp(stamp));
        }
        if let Some(previous) = self.stamp {
            if stamp < previous {
                return Err(PerceptionError::TimeWentBackwards { stamp, previous });
            }
            let dt = stamp - previous;
            for t in &mut self.tracks {
                t.kf.predict(dt, self.params.process_noise);
            }
        }
        self.stamp = Some(stamp);
        Ok(())
    }

    /// Second half of a cycle (after [`Tracker::predict`]): associates `detections`, updates,
    /// gives birth, confirms and buries tracks. No track counts as hidden.
    pub fn correct(&mut self, detections: &[Detection]) {
        self.correct_with(detections, |_| false);
    }

    /// [`Tracker::correct`], with `hidden(track)` judging each confirmed track that coasts
    /// beyond `publish_coast_time` (but within `occluded_coast_time`) after being seen for at
    /// least `occlusion_min_seen_time`: a hidden one stays published and alive. (A short-lived
    /// track is more likely clutter, or a duplicate of a person, than a person.)
    pub fn correct_with(
        &mut self,
        detections: &[Detection],
        mut hidden: impl FnMut(&Track) -> bool,
    ) {
        let Some(stamp) = self.stamp else {
            return;
        };
        let p = self.params;
        let r = p.measurement_noise * p.measurement_noise;
        for t in &mut self.tracks {
            t.hits <<= 1;
            t.cycles = t.cycles.saturating_add(1);
            t.updated = false;
        }

        let mut taken = vec![false; detections.len()];
        for confirmed in [true, false] {
            let rows: Vec<usize> = (0..self.tracks.len())
                .filter(|&i| self.tracks[i].is_confirmed() == confirmed)
                .collect();
            let cols: Vec<usize> = (0..detections.len()).filter(|&j| !taken[j]).collect();
            if rows.is_empty() || cols.is_empty() {
                continue;
            }
            let cost: Vec<Vec<f64>> = rows
                .iter()
                .map(|&i| {
                    cols.iter()
                        .map(|&j| pair_cost(&self.tracks[i].kf, &detections[j], r, &p))
                        .collect()
                })
                .collect();
            for (row, col) in assign(&cost).into_iter().enumerate() {
                let Some(col) = col else { continue };
                if cost[row][col] >= FORBIDDEN {
                    continue;
                }
                let (i, j) = (rows[row], cols[col]);
                taken[j] = true;
                let t = &mut self.tracks[i];
                if t.kf.update(detections[j].center, r) {
                    let g = p.radius_filter_gain;
                    t.radius += g * (detections[j].radius - t.radius);
                    t.last_update = stamp;
                    t.updated = true;
                    t.hits |= 1;
                }
            }
        }

        for (j, d) in detections.iter().enumerate() {
            if !taken[j] {
                self.tracks.push(Track {
                    id: None,
                    kf: ConstantVelocityKf::new(
                        d.center,
                        r,
                        p.initial_velocity_std * p.initial_velocity_std,
                    ),
                    radius: d.radius,
                    born: stamp,
                    last_update: stamp,
                    updated: true,
                    hidden: false,
                    hits: 1,
                    cycles: 1,
                });
            }
        }

        for t in &mut self.tracks {
            let age = stamp - t.last_update;
            t.hidden = t.is_confirmed()
                && t.last_update - t.born >= p.occlusion_min_seen_time
                && age > p.publish_coast_time
                && age <= p.occluded_coast_time
                && hidden(t);
        }

        let window = if p.birth_window >= 32 {
            u32::MAX
        } else {
            (1u32 << p.birth_window) - 1
        };
        let next_id = &mut self.next_id;
        self.tracks.retain_mut(|t| {
            if stamp - t.last_update > p.track_timeout && !t.hidden {
                return false;
            }
            if t.id.is_none() {
                if (t.hits & window).count_ones() >= p.birth_hits {
                    t.id = Some(*next_id);
                    *next_id = next_id.wrapping_add(1).max(1);
                } else if t.cycles >= p.birth_window {
                    return false;
                }
            }
            true
        });
    }

    /// Convenience: [`Tracker::predict`] then [`Tracker::correct`].
    pub fn step(&mut self, stamp: f64, detections: &[Detection]) -> Result<(), PerceptionError> {
        self.predict(stamp)?;
        self.correct(detections);
        Ok(())
    }

    /// What is published: confirmed tracks updated within `publish_coast_time`, or hidden
    /// (and so within `occluded_coast_time`), by id. A coasting track's radius grows by
    /// `coast_radius_growth` per second unseen: its prediction's error grows too, and the
    /// controller keeps its distance from the radius.
    pub fn obstacles(&self) -> Vec<Obstacle> {
        let Some(stamp) = self.stamp else {
            return Vec::new();
        };
        let coast = self.params.publish_coast_time;
        let mut out: Vec<Obstacle> = self
            .tracks
            .iter()
            .filter(|t| t.is_confirmed() && (t.hidden || stamp - t.last_update <= coast))
            .map(|t| {
                let unseen = (stamp - t.last_update).max(0.0);
                let mut o = t.obstacle();
                o.radius += self.params.coast_radius_growth * unseen;
                o
            })
            .collect();
        out.sort_by_key(|o| o.id);
        out
    }
}

/// Negative log-likelihood of pairing (up to a constant), or [`FORBIDDEN`] outside the gates.
fn pair_cost(kf: &ConstantVelocityKf, d: &Detection, r: f64, p: &TrackerParams) -> f64 {
    let inn = kf.innovation(d.center, r);
    // The distance gate first: it rejects most pairs of a crowd without inverting S.
    if inn.residual.norm() > p.gate_distance {
        return FORBIDDEN;
    }
    let m2 = inn.mahalanobis2();
    if m2.is_nan() || m2 > p.gate_chi2 {
        return FORBIDDEN;
    }
    let det = inn.covariance.determinant();
    if det > 0.0 {
        m2 + det.ln()
    } else {
        FORBIDDEN
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn params() -> TrackerParams {
        TrackerParams {
            process_noise: 0.5,
            measurement_noise: 0.05,
            initial_velocity_std: 1.0,
            gate_chi2: 9.21,
            gate_distance: 1.0,
            birth_hits: 3,
            birth_window: 5,
            track_timeout: 2.0,
            publish_coast_time: 1.0,
            occluded_coast_time: 3.0,
            occlusion_min_seen_time: 0.3,
            coast_radius_growth: 0.0,
            radius_filter_gain: 0.3,
        }
    }

    fn det(x: f64, y: f64) -> Detection {
        Detection {
            center: Vec2::new(x, y),
            radius: 0.3,
        }
    }

    #[test]
    fn birth_needs_m_hits_in_n_cycles() {
        let mut tr = Tracker::new(params());
        tr.step(0.0, &[det(1.0, 1.0)]).unwrap();
        tr.step(0.1, &[det(1.0, 1.0)]).unwrap();
        assert!(tr.obstacles().is_empty(), "confirmed after 2 hits");
        tr.step(0.2, &[det(1.0, 1.0)]).unwrap();
        let obs = tr.obstacles();
        assert_eq!(obs.len(), 1);
        assert_eq!(obs[0].id, 1);
        // A blip seen once, then never: dropped after N cycles, never published.
        tr.step(0.3, &[det(1.0, 1.0), det(4.0, 4.0)]).unwrap();
        for k in 4..9 {
            tr.step(0.1 * k as f64, &[det(1.0, 1.0)]).unwrap();
            assert_eq!(tr.obstacles().len(), 1);
        }
        assert_eq!(tr.tracks().len(), 1);
    }

    #[test]
    fn coasting_then_death() {
        let mut tr = Tracker::new(params());
        for k in 0..5 {
            tr.step(0.1 * k as f64, &[det(1.0 + 0.05 * k as f64, 0.0)])
                .unwrap();
        }
        assert_eq!(tr.obstacles().len(), 1);
        // Unseen: published while the last update is ≤ 1 s old, alive until 2 s.
        tr.step(0.4 + 0.9, &[]).unwrap();
        assert_eq!(tr.obstacles().len(), 1);
        tr.step(0.4 + 1.5, &[]).unwrap();
        assert!(tr.obstacles().is_empty());
        assert_eq!(tr.tracks().len(), 1);
        tr.step(0.4 + 2.1, &[]).unwrap();
        assert!(tr.tracks().is_empty());
    }

    /// Five cycles 0.1 s apart with `at(k)` the detection: a confirmed track, last updated at
    /// 0.4 s.
    fn confirm(tr: &mut Tracker, at: impl Fn(usize) -> Detection) {
        for k in 0..5 {
            tr.step(0.1 * k as f64, &[at(k)]).unwrap();
        }
    }

    #[test]
    fn a_hidden_track_stays_published_and_alive_up_to_the_occluded_coast_time() {
        let mut tr = Tracker::new(params());
        confirm(&mut tr, |k| det(1.0 + 0.05 * k as f64, 0.0));
        let hidden_step = |tr: &mut Tracker, t: f64, hidden: bool| {
            tr.predict(t).unwrap();
            let mut judged = 0;
            tr.correct_with(&[], |_| {
                judged += 1;
                hidden
            });
            judged
        };
        // Within publish_coast_time nothing needs judging.
        assert_eq!(hidden_step(&mut tr, 0.4 + 0.9, true), 0);
        // Hidden: published past publish_coast_time and alive past track_timeout.
        for t in [1.5, 2.1, 2.9] {
            assert_eq!(hidden_step(&mut tr, 0.4 + t, true), 1);
            assert_eq!(tr.obstacles().len(), 1, "hidden at {t} s");
        }
        // Seen through at last: unpublished, and dead (older than track_timeout).
        assert_eq!(hidden_step(&mut tr, 0.4 + 2.95, false), 1);
        assert!(tr.obstacles().is_empty());
        assert!(tr.tracks().is_empty());
    }

    #[test]
    fn a_coasting_track_grows_by_the_coast_radius_growth() {
        let mut p = params();
        p.coast_radius_growth = 0.05;
        let mut tr = Tracker::new(p);
        confirm(&mut tr, |_| det(1.0, 0.0));
        let seen = tr.obstacles()[0].radius;
        tr.step(0.4 + 0.8, &[]).unwrap();
        let unseen = tr.obstacles()[0].radius;
        assert!(
            (unseen - seen - 0.05 * 0.8).abs() < 1e-12,
            "{seen} → {unseen}"
        );
        tr.step(0.4 + 0.9, &[det(1.0, 0.0)]).unwrap();
        assert!(
            tr.obstacles()[0].radius < seen + 1e-9,
            "seen again: back to the box"
        );
    }

    #[test]
    fn a_short_lived_track_gets_no_occlusion_credit() {
        let mut p = params();
        p.occlusion_min_seen_time = 1.0;
        let mut tr = Tracker::new(p);
        confirm(&mut tr, |_| det(1.0, 0.0));
        tr.predict(0.4 + 1.5).unwrap();
        tr.correct_with(&[], |_| true);
        assert!(tr.obstacles().is_empty());
        assert!(!tr.tracks()[0].hidden);
    }

    #[test]
    fn a_hidden_track_dies_after_the_occluded_coast_time() {
        let mut tr = Tracker::new(params());
        confirm(&mut tr, |_| det(1.0, 0.0));
        tr.predict(0.4 + 2.5).unwrap();
        tr.correct_with(&[], |_| true);
        assert_eq!(tr.obstacles().len(), 1);
        tr.predict(0.4 + 3.1).unwrap();
        tr.correct_with(&[], |_| true);
        assert!(tr.obstacles().is_empty());
        assert!(tr.tracks().is_empty());
    }

    #[test]
    fn time_going_backwards_is_refused_without_harm() {
        let mut tr = Tracker::new(params());
        tr.step(1.0, &[det(0.0, 0.0)]).unwrap();
        assert_eq!(
            tr.step(0.5, &[det(0.0, 0.0)]),
            Err(PerceptionError::TimeWentBackwards {
                stamp: 0.5,
                previous: 1.0
            })
        );
        assert!(matches!(
            tr.step(f64::NAN, &[]),
            Err(PerceptionError::NonFiniteStamp(_))
        ));
        assert_eq!(tr.stamp(), Some(1.0));
        assert_eq!(tr.tracks().len(), 1);
    }

    #[test]
    fn far_detections_are_gated_out() {
        let mut tr = Tracker::new(params());
        for k in 0..4 {
            tr.step(0.1 * k as f64, &[det(0.0, 0.0)]).unwrap();
        }
        // A jump of 1.5 m in 0.1 s: a new track, not an update.
        tr.step(0.4, &[det(1.5, 0.0)]).unwrap();
        assert_eq!(tr.tracks().len(), 2);
        assert!(tr.tracks()[0].position().norm() < 0.1);
    }
}
