//! The perception core shared by the ROS node and the headless runner: sweeps in, tracked
//! virtual boxes out.

use crate::clustering::{Clusterer, Clusters};
use crate::error::PerceptionError;
use crate::occlusion;
use crate::params::PerceptionParams;
use crate::scan::Sweep;
use crate::static_filter::{
    collinear_fragment_walls, straight_segment_mask, Fragment, SegmentFilter, StaticMap, WallLine,
};
use crate::tracker::{Detection, Track, Tracker, TrackerParams};
use crate::virtual_box::{enlarge_to_body, min_enclosing_circle_reordering, VirtualBox};
use folla_types::{GridMap, NodeParameters, Obstacle, ParamError, Vec2};

/// What one cycle did with its points (for logs and diagnostics).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct CycleStats {
    /// Points handed in, all sweeps.
    pub input_points: usize,
    /// Points with a non-finite coordinate, dropped.
    pub non_finite_points: usize,
    /// Points removed as static structure by the map.
    pub map_static_points: usize,
    /// Points dropped as redundant (closer than `decimation_distance` to their neighbour).
    pub decimated_points: usize,
    /// Points removed as walls by the straight-segment filter.
    pub wall_points: usize,
    /// Points left for clustering.
    pub candidate_points: usize,
    /// Clusters found.
    pub clusters: usize,
    /// Clusters split between tracks that passed close to each other.
    pub split_clusters: usize,
    /// Virtual boxes dropped as too large to be a pedestrian.
    pub too_large: usize,
    /// Virtual boxes handed to the tracker.
    pub detections: usize,
    /// Confirmed tracks coasting hidden (published beyond `publish_coast_time`).
    pub hidden_tracks: usize,
}

/// Lidar points → pedestrians. Call [`Perception::update`] once per cycle with the sweeps of
/// every sensor for that cycle (the two lidars' views merge before clustering, so a person
/// seen by both is one cluster).
#[derive(Debug, Clone)]
pub struct Perception {
    params: PerceptionParams,
    static_map: Option<StaticMap>,
    segment_filter: SegmentFilter,
    tracker: Tracker,
    clusterer: Clusterer,
    clusters: Clusters,
    boxes: Vec<VirtualBox>,
    stats: CycleStats,
    // Scratch, reused every cycle.
    sweep_kept: Vec<Vec2>,
    flat: Vec<Vec2>,
    flat_sweep: Vec<usize>,
    flat_wall: Vec<bool>,
    fragments: Vec<Fragment>,
    wall: Vec<bool>,
    lines: Vec<WallLine>,
    stack: Vec<(usize, usize)>,
    points: Vec<Vec2>,
    point_sweep: Vec<usize>,
    part: Vec<Vec2>,
    predicted: Vec<Vec2>,
    inside: Vec<Vec2>,
    owner: Vec<usize>,
    sub: Vec<usize>,
    detections: Vec<Detection>,
}

impl Perception {
    /// A perception core without a map. Refuses invalid parameters.
    pub fn new(params: PerceptionParams) -> Result<Self, ParamError> {
        params.validate()?;
        let segment_filter = SegmentFilter {
            break_distance: params.segment_break_distance,
            split_tolerance: params.segment_split_tolerance,
            min_length: params.wall_min_length,
            min_points: params.wall_min_points,
        };
        let tracker = Tracker::new(TrackerParams {
            process_noise: params.process_noise,
            measurement_noise: params.measurement_noise,
            initial_velocity_std: params.initial_velocity_std,
            gate_chi2: params.gate_chi2,
            gate_distance: params.gate_distance,
            birth_hits: params.birth_hits,
            birth_window: params.birth_window,
            track_timeout: params.track_timeout,
            publish_coast_time: params.publish_coast_time,
            occluded_coast_time: params.occluded_coast_time,
            occlusion_min_seen_time: params.occlusion_min_seen_time,
            coast_radius_growth: params.coast_radius_growth,
            radius_filter_gain: params.radius_filter_gain,
        });
        Ok(Self {
            params,
            static_map: None,
            segment_filter,
            tracker,
            clusterer: Clusterer::new(),
            clusters: Clusters::default(),
            boxes: Vec::new(),
            stats: CycleStats::default(),
            sweep_kept: Vec::new(),
            flat: Vec::new(),
            flat_sweep: Vec::new(),
            flat_wall: Vec::new(),
            fragments: Vec::new(),
            wall: Vec::new(),
            lines: Vec::new(),
            stack: Vec::new(),
            points: Vec::new(),
            point_sweep: Vec::new(),
            part: Vec::new(),
            predicted: Vec::new(),
            inside: Vec::new(),
            owner: Vec::new(),
            sub: Vec::new(),
            detections: Vec::new(),
        })
    }

    pub fn params(&self) -> &PerceptionParams {
        &self.params
    }

    /// Uses `map` for static structure removal from now on (computes its distance transform:
    /// O(cells), call it when `/map` arrives, not every cycle).
    pub fn set_map(&mut self, map: &GridMap) {
        let thr = self.params.occupied_threshold.clamp(1, 100) as i8;
        self.static_map = Some(StaticMap::new(map, self.params.static_margin, thr));
    }

    /// Forgets the map (only the straight-segment filter removes walls then).
    pub fn clear_map(&mut self) {
        self.static_map = None;
    }

    pub fn has_map(&self) -> bool {
        self.static_map.is_some()
    }

    /// Forgets every track (after time jumped backwards, e.g. a simulator reset).
    pub fn reset(&mut self) {
        self.tracker.reset();
        self.boxes.clear();
    }

    /// Live tracks, tentative ones included (for markers).
    pub fn tracks(&self) -> &[Track] {
        self.tracker.tracks()
    }

    /// The last cycle's virtual boxes, before tracking (for markers).
    pub fn virtual_boxes(&self) -> &[VirtualBox] {
        &self.boxes
    }

    /// What the last cycle did.
    pub fn stats(&self) -> &CycleStats {
        &self.stats
    }

    /// One cycle at `stamp` (s) with the sweeps of this cycle, already in the global frame.
    /// Returns the obstacles to publish: confirmed tracks recently updated, ordered by id.
    /// A non-finite stamp, or one before the previous cycle's, is refused and changes nothing.
    pub fn update(
        &mut self,
        stamp: f64,
        sweeps: &[Sweep],
    ) -> Result<Vec<Obstacle>, PerceptionError> {
        self.tracker.predict(stamp)?;
        let mut stats = CycleStats::default();

        // 1. Static structure removal, sweep by sweep (the wall filter needs beam order).
        // `flat` holds what the map left of every sweep, `flat_wall` what the wall filter
        // then takes.
        self.flat.clear();
        self.flat_sweep.clear();
        self.flat_wall.clear();
        self.lines.clear();
        self.fragments.clear();
        for (k, sweep) in sweeps.iter().enumerate() {
            stats.input_points += sweep.points.len();
            self.sweep_kept.clear();
            let (d2, brk2) = (
                self.params.decimation_distance.powi(2),
                self.params.cluster_distance.powi(2),
            );
            let n = sweep.points.len();
            for (i, &p) in sweep.points.iter().enumerate() {
                if !(p.x.is_finite() && p.y.is_finite()) {
                    stats.non_finite_points += 1;
                } else if self.static_map.as_ref().is_some_and(|m| m.is_static(p)) {
                    stats.map_static_points += 1;
                } else {
                    // Dense close-range beams: drop a point nearer than `decimation_distance`
                    // to the last kept one, unless it ends a run (an arc's end fixes the box).
                    let ends_run = i + 1 == n
                        || !sweep.ordered
                        || (sweep.points[i + 1] - p).norm_squared() > brk2;
                    let near_last = self
                        .sweep_kept
                        .last()
                        .is_some_and(|q| (p - q).norm_squared() < d2);
                    if near_last && !ends_run {
                        stats.decimated_points += 1;
                    } else {
                        self.sweep_kept.push(p);
                    }
                }
            }
            let segment_filter = if self.static_map.is_some() {
                self.params.straight_segment_filter_with_map
            } else {
                self.params.straight_segment_filter
            };
            if segment_filter && sweep.ordered {
                straight_segment_mask(
                    &self.sweep_kept,
                    &self.segment_filter,
                    &mut self.wall,
                    &mut self.lines,
                    &mut self.fragments,
                    self.flat.len(),
                    &mut self.stack,
                );
            } else {
                self.wall.clear();
                self.wall.resize(self.sweep_kept.len(), false);
            }
            self.flat.extend_from_slice(&self.sweep_kept);
            self.flat_wall.extend_from_slice(&self.wall);
            self.flat_sweep
                .extend(std::iter::repeat_n(k, self.sweep_kept.len()));
        }
        // Wall bits between shadows: collinear fragments spanning a wall length.
        let tol = self.params.segment_split_tolerance;
        if !self.fragments.is_empty() {
            let on_wall =
                collinear_fragment_walls(&self.fragments, tol, self.params.wall_min_length);
            for (f, w) in self.fragments.iter().zip(on_wall) {
                if w {
                    self.flat_wall[f.first..=f.last]
                        .iter_mut()
                        .for_each(|m| *m = true);
                }
            }
        }
        // Then every point on a wall's line: the short pieces of it and what the other sensor
        // saw of it.
        self.points.clear();
        self.point_sweep.clear();
        for i in 0..self.flat.len() {
            let p = self.flat[i];
            if self.flat_wall[i] || self.lines.iter().any(|l| l.distance(p) <= tol) {
                stats.wall_points += 1;
            } else {
                self.points.push(p);
                self.point_sweep.push(self.flat_sweep[i]);
            }
        }
        stats.candidate_points = self.points.len();

        // 2. Clustering.
        self.clusterer.cluster_into(
            &self.points,
            self.params.cluster_distance,
            self.params.cluster_min_points,
            &mut self.clusters,
        );
        stats.clusters = self.clusters.len();

        // 3. Virtual boxes; a cluster holding two confirmed tracks is split between them.
        self.boxes_of_clusters(sweeps, &mut stats);
        let max_r = self.params.max_obstacle_radius;
        let before = self.boxes.len();
        self.boxes.retain(|b| b.circle.radius <= max_r);
        stats.too_large = before - self.boxes.len();
        stats.detections = self.boxes.len();

        // 4. Tracking.
        self.detections.clear();
        self.detections.extend(self.boxes.iter().map(|b| Detection {
            center: b.circle.center,
            radius: b.circle.radius,
        }));
        self.tracker.correct_with(&self.detections, |t| {
            occlusion::hidden(t.position(), t.radius, sweeps)
        });
        stats.hidden_tracks = self.tracker.tracks().iter().filter(|t| t.hidden).count();
        self.stats = stats;
        Ok(self.tracker.obstacles())
    }

    /// Step 3 of [`Perception::update`]: one virtual box per cluster into `self.boxes`, or
    /// one per confirmed track inside a cluster that holds two or more (people walking close
    /// together merge into one cluster).
    fn boxes_of_clusters(&mut self, sweeps: &[Sweep], stats: &mut CycleStats) {
        self.boxes.clear();
        let body = self.params.body_radius;
        let box_tol = self.params.box_point_tolerance;
        self.predicted.clear();
        self.predicted.extend(
            self.tracker
                .tracks()
                .iter()
                .filter(|t| t.is_confirmed())
                .map(Track::position),
        );
        let Self {
            params,
            clusters,
            points,
            point_sweep,
            part,
            predicted,
            inside,
            owner,
            sub,
            boxes,
            ..
        } = self;
        for members in clusters.iter() {
            part.clear();
            part.extend(members.iter().map(|&i| points[i]));
            let Some(mec) = min_enclosing_circle_reordering(part) else {
                continue;
            };
            inside.clear();
            if mec.circle.radius > params.merged_cluster_factor * body {
                inside.extend(
                    predicted
                        .iter()
                        .copied()
                        .filter(|c| (c - mec.circle.center).norm() <= mec.circle.radius + body),
                );
            }
            if inside.len() < 2 {
                let view = viewpoint(point_sweep, members, sweeps);
                boxes.push(enlarge_to_body(&mec, part, view, body, box_tol));
                continue;
            }
            stats.split_clusters += 1;
            let nearest = |q: &Vec2| -> usize {
                let mut best = 0;
                for (m, c) in inside.iter().enumerate() {
                    if (q - c).norm_squared() < (q - inside[best]).norm_squared() {
                        best = m;
                    }
                }
                best
            };
            owner.clear();
            owner.extend(members.iter().map(|&i| nearest(&points[i])));
            for k in 0..inside.len() {
                sub.clear();
                sub.extend(
                    members
                        .iter()
                        .zip(owner.iter())
                        .filter(|(_, &o)| o == k)
                        .map(|(&i, _)| i),
                );
                if sub.len() < params.cluster_min_points {
                    continue;
                }
                part.clear();
                part.extend(sub.iter().map(|&i| points[i]));
                if let Some(m) = min_enclosing_circle_reordering(part) {
                    let view = viewpoint(point_sweep, sub, sweeps);
                    boxes.push(enlarge_to_body(&m, part, view, body, box_tol));
                }
            }
        }
    }
}

/// Mean position of the sensors that saw the points `members` (`point_sweep[i]`: the sweep
/// point `i` came from).
fn viewpoint(point_sweep: &[usize], members: &[usize], sweeps: &[Sweep]) -> Vec2 {
    let mut sum = Vec2::zeros();
    for &i in members {
        sum += sweeps[point_sweep[i]].origin;
    }
    sum / members.len().max(1) as f64
}
