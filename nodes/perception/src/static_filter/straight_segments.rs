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

/// The infinite line through a wall piece, least-squares fitted to its points.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WallLine {
    /// Centroid of the piece's points, m.
    pub point: Vec2,
    /// Unit normal of the line.
    pub normal: Vec2,
    /// Length of the piece, m.
    pub length: f64,
}

impl WallLine {
    /// Least-squares line (principal axis) through `points`; `None` if fewer than 2.
    pub fn fit(points: &[Vec2]) -> Option<Self> {
        if points.len() < 2 {
            return None;
        }
        let n = points.len() as f64;
        let c = points.iter().sum::<Vec2>() / n;
        let (mut sxx, mut sxy, mut syy) = (0.0, 0.0, 0.0);
        for p in points {
            let d = p - c;
            sxx += d.x * d.x;
            sxy += d.x * d.y;
            syy += d.y * d.y;
        }
        let angle = 0.5 * (2.0 * sxy).atan2(sxx - syy);
        let dir = Vec2::new(angle.cos(), angle.sin());
        let (lo, hi) = points
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
                let s = (p - c).dot(&dir);
                (lo.min(s), hi.max(s))
            });
        Some(Self {
            point: c,
            normal: Vec2::new(-dir.y, dir.x),
            length: hi - lo,
        })
    }

    /// Distance from `p` to the (infinite) line, m.
    pub fn distance(&self, p: Vec2) -> f64 {
        (p - self.point).dot(&self.normal).abs()
    }
}

/// A straight piece too short to be a wall on its own: the visible bits of a wall between the
/// shadows of people standing in front of it. Collinear fragments that together span a wall
/// length are walls too ([`collinear_fragment_walls`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Fragment {
    pub line: WallLine,
    /// First and last point of the piece, m.
    pub ends: (Vec2, Vec2),
    /// Index range of its points, inclusive, in the caller's numbering.
    pub first: usize,
    pub last: usize,
}

/// Least points of a [`Fragment`].
pub const FRAGMENT_MIN_POINTS: usize = 4;
/// Least length of a [`Fragment`], m.
pub const FRAGMENT_MIN_LENGTH: f64 = 0.1;
/// Largest angle between two collinear fragments, rad (sin of it).
const FRAGMENT_MAX_SIN: f64 = 0.14;

/// Largest gap along a wall line between two fragments that are joined, m (a shadow on the
/// wall; people standing in a row further apart than this are not joined into a "wall").
pub const FRAGMENT_MAX_GAP: f64 = 1.0;

/// For every fragment, whether it lies on a wall: the chain of collinear fragments through it
/// (directions within 8°, each centroid within `tolerance` of the other's line, gaps along
/// the line at most [`FRAGMENT_MAX_GAP`]) spans at least `min_length`. A person's arc breaks
/// into pieces at clearly different angles, so a single person never qualifies.
pub fn collinear_fragment_walls(
    fragments: &[Fragment],
    tolerance: f64,
    min_length: f64,
) -> Vec<bool> {
    let mut intervals: Vec<(f64, f64)> = Vec::new();
    fragments
        .iter()
        .map(|f| {
            let dir = Vec2::new(f.line.normal.y, -f.line.normal.x);
            intervals.clear();
            for g in fragments {
                let g_dir = Vec2::new(g.line.normal.y, -g.line.normal.x);
                let collinear = f.line.normal.dot(&g_dir).abs() <= FRAGMENT_MAX_SIN
                    && f.line.distance(g.line.point) <= tolerance
                    && g.line.distance(f.line.point) <= tolerance;
                if collinear {
                    let (a, b) = (
                        (g.ends.0 - f.line.point).dot(&dir),
                        (g.ends.1 - f.line.point).dot(&dir),
                    );
                    intervals.push((a.min(b), a.max(b)));
                }
            }
            intervals.sort_by(|x, y| x.0.total_cmp(&y.0));
            // Merge into chains; keep the one holding f (which contains 0, its centroid).
            let (mut lo, mut hi) = (f64::NAN, f64::NAN);
            let mut best = 0.0;
            for &(a, b) in intervals.iter() {
                if lo.is_nan() || a > hi + FRAGMENT_MAX_GAP {
                    if lo <= 0.0 && 0.0 <= hi {
                        best = hi - lo;
                    }
                    (lo, hi) = (a, b);
                } else {
                    hi = hi.max(b);
                }
            }
            if lo <= 0.0 && 0.0 <= hi {
                best = hi - lo;
            }
            best >= min_length
        })
        .collect()
}

/// Sets `wall[i] = true` for every point `points[i]` lying on a straight piece that is a wall
/// (`wall` is resized to `points.len()`; other entries are false), and appends each wall
/// piece's fitted line to `lines` (so that the short pieces of the same wall between two
/// shadows, and the other sensor's view of it, can be removed too), and the shorter straight
/// pieces to `fragments` (indices offset by `offset`). `points` must be in beam order. `stack`
/// is scratch space, kept by the caller to avoid allocating.
pub fn straight_segment_mask(
    points: &[Vec2],
    filter: &SegmentFilter,
    wall: &mut Vec<bool>,
    lines: &mut Vec<WallLine>,
    fragments: &mut Vec<Fragment>,
    offset: usize,
    stack: &mut Vec<(usize, usize)>,
) {
    wall.clear();
    wall.resize(points.len(), false);
    let mut out = Pieces {
        wall,
        lines,
        fragments,
        offset,
    };
    if points.len() < FRAGMENT_MIN_POINTS.min(filter.min_points).max(2) {
        return;
    }
    let break2 = filter.break_distance * filter.break_distance;
    let mut start = 0;
    for i in 1..=points.len() {
        let run_ends = i == points.len() || (points[i] - points[i - 1]).norm_squared() > break2;
        if run_ends {
            split_run(points, start, i - 1, filter, &mut out, stack);
            start = i;
        }
    }
}

/// Where [`split_run`] writes.
struct Pieces<'a> {
    wall: &'a mut [bool],
    lines: &'a mut Vec<WallLine>,
    fragments: &'a mut Vec<Fragment>,
    offset: usize,
}

/// Iterative end-point fit on `points[first..=last]`.
fn split_run(
    points: &[Vec2],
    first: usize,
    last: usize,
    filter: &SegmentFilter,
    out: &mut Pieces<'_>,
    stack: &mut Vec<(usize, usize)>,
) {
    let least = FRAGMENT_MIN_POINTS.min(filter.min_points);
    if last + 1 - first < least {
        return;
    }
    stack.clear();
    stack.push((first, last));
    while let Some((i, j)) = stack.pop() {
        let count = j + 1 - i;
        if count < least {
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
        } else if len >= filter.min_length && count >= filter.min_points {
            out.wall[i..=j].iter_mut().for_each(|w| *w = true);
            out.lines.extend(WallLine::fit(&points[i..=j]));
        } else if len >= FRAGMENT_MIN_LENGTH && count >= FRAGMENT_MIN_POINTS {
            if let Some(line) = WallLine::fit(&points[i..=j]) {
                out.fragments.push(Fragment {
                    line,
                    ends: (a, b),
                    first: i + out.offset,
                    last: j + out.offset,
                });
            }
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
        let (mut wall, mut lines, mut frags, mut stack) =
            (Vec::new(), Vec::new(), Vec::new(), Vec::new());
        straight_segment_mask(
            points,
            &filter(),
            &mut wall,
            &mut lines,
            &mut frags,
            0,
            &mut stack,
        );
        assert_eq!(lines.is_empty(), !wall.iter().any(|&w| w));
        wall
    }

    #[test]
    fn fitted_lines_are_the_walls() {
        let pts: Vec<Vec2> = (0..=40)
            .map(|i| Vec2::new(1.0 + 0.05 * i as f64, 2.0 + 0.1 * i as f64))
            .collect();
        let (mut wall, mut lines, mut frags, mut stack) =
            (Vec::new(), Vec::new(), Vec::new(), Vec::new());
        straight_segment_mask(
            &pts,
            &filter(),
            &mut wall,
            &mut lines,
            &mut frags,
            0,
            &mut stack,
        );
        assert_eq!(lines.len(), 1);
        assert!(frags.is_empty());
        let l = lines[0];
        assert!((l.length - (2.0f64.powi(2) + 4.0f64.powi(2)).sqrt()).abs() < 1e-9);
        // On the line's extension, and off it.
        assert!(l.distance(Vec2::new(0.0, 0.0)) < 1e-9);
        assert!((l.distance(Vec2::new(1.0, 3.0)) - 1.0 / 5f64.sqrt()).abs() < 1e-9);
    }

    #[test]
    fn a_wall_is_removed_a_person_arc_is_kept() {
        // A wall along y = 2 from x = −2 to 2, 5 cm apart, then a person's front arc
        // (radius 0.3 m centred at (3, 1)) seen from the origin.
        let mut pts: Vec<Vec2> = (0..=80)
            .map(|i| Vec2::new(-2.0 + 0.05 * i as f64, 2.0))
            .collect();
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
    fn wall_bits_between_shadows_are_walls_person_pieces_are_not() {
        // A wall along y = 3 seen in three 0.3 m bits (shadows between them), and a person's
        // front arc in front of it.
        let mut pts = Vec::new();
        for x0 in [-1.5, -0.5, 0.5] {
            pts.extend((0..=6).map(|i| Vec2::new(x0 + 0.05 * i as f64, 3.0)));
        }
        let n_wall = pts.len();
        let c = Vec2::new(2.0, 1.5);
        let base = (-c).y.atan2((-c).x);
        pts.extend((-10..=10).map(|k| {
            let a = base + k as f64 * 0.12;
            c + 0.3 * Vec2::new(a.cos(), a.sin())
        }));
        let (mut wall, mut lines, mut frags, mut stack) =
            (Vec::new(), Vec::new(), Vec::new(), Vec::new());
        straight_segment_mask(
            &pts,
            &filter(),
            &mut wall,
            &mut lines,
            &mut frags,
            100,
            &mut stack,
        );
        assert!(lines.is_empty() && !wall.iter().any(|&w| w));
        let on_wall = collinear_fragment_walls(&frags, 0.07, 0.5);
        let mut marked = vec![false; pts.len()];
        for (f, w) in frags.iter().zip(&on_wall) {
            assert!(f.first >= 100);
            if *w {
                marked[f.first - 100..=f.last - 100]
                    .iter_mut()
                    .for_each(|m| *m = true);
            }
        }
        assert!(marked[..n_wall].iter().all(|&m| m), "wall bits kept");
        assert!(
            marked[n_wall..].iter().all(|&m| !m),
            "person pieces removed"
        );
    }

    #[test]
    fn collinear_bits_far_apart_are_not_joined() {
        // Three 0.3 m bits on one line, 1.5 m apart (people in a row, say): no wall.
        let frag = |x0: f64| {
            let pts: Vec<Vec2> = (0..=6)
                .map(|i| Vec2::new(x0 + 0.05 * i as f64, 3.0))
                .collect();
            Fragment {
                line: WallLine::fit(&pts).unwrap(),
                ends: (pts[0], pts[6]),
                first: 0,
                last: 6,
            }
        };
        let far = [frag(0.0), frag(1.8), frag(3.6)];
        assert_eq!(collinear_fragment_walls(&far, 0.07, 0.5), vec![false; 3]);
        let near = [frag(0.0), frag(0.8), frag(3.6)];
        assert_eq!(
            collinear_fragment_walls(&near, 0.07, 0.5),
            vec![true, true, false]
        );
    }

    #[test]
    fn an_l_shaped_corner_is_two_walls() {
        let mut pts: Vec<Vec2> = (0..=20)
            .map(|i| Vec2::new(1.0, -1.0 + 0.05 * i as f64))
            .collect();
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
