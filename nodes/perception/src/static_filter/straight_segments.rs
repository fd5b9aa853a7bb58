//! Walls without a map: long straight runs of ordered scan points, by split-and-merge
//! (Nguyen et al., "A comparison of line extraction algorithms using 2D laser rangefinder",
//! IROS 2005: the "split" half, iterative end-point fit).
//!
//! A person's visible arc is curved: with a 0.30 m body and a split tolerance t, the
//! straight pieces an arc breaks into are at most `2·sqrt(r² − (r − t)²)` long (0.39 m at
//! t = 0.07 m), below the wall length, so people survive the filter.

use folla_types::Vec2;

/// Settings of the straight-segment filter (from [`crate::PerceptionParams`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SegmentFilter {
    /// Consecutive points farther apart than this start a new run, m.
    pub break_distance: f64,
    /// A run is split at its point farthest from the chord when that is farther than this, m.
    pub split_tolerance: f64,
    /// A straight piece at least this long is a wall, m.
    pub min_length: f64,
    /// A straight piece needs at least this many points to be a wall.
    pub min_points: usize,
}

/// Sets `wall[i] = true` for every point `points[i]` lying on a straight piece that is a wall
/// (`wall` is resized to `points.len()`; other entries are false). `points` must be in beam
/// order. `stack` is scratch space, kept by the caller to avoid allocating.
pub fn straight_segment_mask(
    points: &[Vec2],
    filter: &SegmentFilter,
    wall: &mut Vec<bool>,
    stack: &mut Vec<(usize, usize)>,
) {
    wall.clear();
    wall.resize(points.len(), false);
    if points.len() < filter.min_points.max(2) {
        return;
    }
    let break2 = filter.break_distance * filter.break_distance;
    let mut start = 0;
    for i in 1..=points.len() {
        let run_ends = i == points.len() || (points[i] - points[i - 1]).norm_squared() > break2;
        if run_ends {
            split_run(points, start, i - 1, filter, wall, stack);
            start = i;
        }
    }
}

/// Iterative end-point fit on `points[first..=last]`.
fn split_run(
    points: &[Vec2],
    first: usize,
    last: usize,
    filter: &SegmentFilter,
    wall: &mut [bool],
    stack: &mut Vec<(usize, usize)>,
) {
    if last + 1 - first < filter.min_points {
        return;
    }
    stack.clear();
    stack.push((first, last));
    while let Some((i, j)) = stack.pop() {
        let count = j + 1 - i;
        if count < filter.min_points {
            continue;
        }
        let (a, b) = (points[i], points[j]);
        let chord = b - a;
        let len = chord.norm();
        // Deviation from the chord; from the first point when the run closes on itself.
        let normal = if len > 1e-9 {
            Vec2::new(-chord.y, chord.x) / len
        } else {
            Vec2::zeros()
        };
        let (mut worst, mut worst_d) = (i, 0.0);
        for (k, p) in points.iter().enumerate().take(j).skip(i + 1) {
            let d = if len > 1e-9 {
                (p - a).dot(&normal).abs()
            } else {
                (p - a).norm()
            };
            if d > worst_d {
                (worst, worst_d) = (k, d);
            }
        }
        if worst_d > filter.split_tolerance {
            stack.push((i, worst));
            stack.push((worst, j));
        } else if len >= filter.min_length {
            wall[i..=j].iter_mut().for_each(|w| *w = true);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn filter() -> SegmentFilter {
        SegmentFilter {
            break_distance: 0.25,
            split_tolerance: 0.07,
            min_length: 0.5,
            min_points: 6,
        }
    }

    fn mask(points: &[Vec2]) -> Vec<bool> {
        let (mut wall, mut stack) = (Vec::new(), Vec::new());
        straight_segment_mask(points, &filter(), &mut wall, &mut stack);
        wall
    }

    #[test]
    fn a_wall_is_removed_a_person_arc_is_kept() {
        // A wall along y = 2 from x = −2 to 2, 5 cm apart, then a person's front arc
        // (radius 0.3 m centred at (3, 1)) seen from the origin.
        let mut pts: Vec<Vec2> = (0..=80).map(|i| Vec2::new(-2.0 + 0.05 * i as f64, 2.0)).collect();
        let n_wall = pts.len();
        let c = Vec2::new(3.0, 1.0);
        let towards = -c.normalize();
        let base = towards.y.atan2(towards.x);
        for k in -8..=8 {
            let a = base + k as f64 * 0.15;
            pts.push(c + 0.3 * Vec2::new(a.cos(), a.sin()));
        }
        let m = mask(&pts);
        assert!(m[..n_wall].iter().all(|&w| w), "wall points kept");
        assert!(m[n_wall..].iter().all(|&w| !w), "person points removed");
    }

    #[test]
    fn an_l_shaped_corner_is_two_walls() {
        let mut pts: Vec<Vec2> = (0..=20).map(|i| Vec2::new(1.0, -1.0 + 0.05 * i as f64)).collect();
        pts.extend((1..=20).map(|i| Vec2::new(1.0 - 0.05 * i as f64, 0.0)));
        assert!(mask(&pts).iter().all(|&w| w));
    }

    #[test]
    fn short_pieces_and_gaps_are_not_walls() {
        // 0.4 m straight pieces separated by 0.5 m gaps: each shorter than a wall.
        let mut pts = Vec::new();
        for piece in 0..3 {
            let x0 = piece as f64 * 0.9;
            pts.extend((0..=8).map(|i| Vec2::new(x0 + 0.05 * i as f64, 3.0)));
        }
        assert!(mask(&pts).iter().all(|&w| !w));
        assert!(mask(&[]).is_empty());
    }
}
