//! The `/map` occupancy grid inflated by the wheelchair radius: an O(1) point test from a
//! distance transform computed once, and straight-edge tests that skip the samples a free
//! cell's reach already clears.

use folla_types::{edt, GridMap, Vec2};

/// An occupancy grid inflated by a radius, through a Euclidean distance transform.
///
/// A cell is blocked when the distance between its centre and the centre of an occupied cell
/// is below `radius + resolution / 2` (the occupied cell counted as a disc of half a cell).
/// A point is tested by the cell holding it; outside the grid is blocked.
#[derive(Debug, Clone)]
pub struct InflatedGrid {
    resolution: f64,
    width: usize,
    height: usize,
    origin: Vec2,
    bounds: [f64; 4],
    /// Per free cell, how far (in cells) any point of the cell may move and still be in a
    /// free cell: the distance from its centre to the nearest blocked cell centre or to the
    /// grid's border, less a cell's diagonal and a margin (0 when that is not positive).
    /// Used by [`InflatedGrid::segment_free`] to skip samples that cannot be blocked.
    /// A blocked cell holds −1 (one array for both questions: one load per sample).
    reach: Vec<f32>,
    /// Per cell, the distance from its centre to the nearest occupied cell (counted as a
    /// disc of half a cell, as the inflation counts it), m: the wall distance the clearance
    /// cost reads ([`InflatedGrid::wall_distance`]).
    wall_distance: Vec<f32>,
}

/// Margin of [`InflatedGrid`]'s reach beyond the cell diagonal, cells.
const REACH_MARGIN: f64 = 0.05;

impl InflatedGrid {
    /// `map` inflated by `radius` (m): cells with value ≥ `threshold`, and unknown cells
    /// (−1) when `unknown_is_occupied`, are occupied.
    pub fn new(map: &GridMap, radius: f64, threshold: i8, unknown_is_occupied: bool) -> Self {
        let (w, h) = (map.width() as usize, map.height() as usize);
        let res = map.resolution();
        let d2 =
            map.squared_distance_transform(|v| v >= threshold || (v < 0 && unknown_is_occupied));
        let limit = (radius / res + 0.5).powi(2);
        let blocked: Vec<bool> = d2.iter().map(|&d| d < limit).collect();
        let wall_distance = d2
            .iter()
            .map(|&d| ((d.sqrt() - 0.5).max(0.0) * res) as f32)
            .collect();
        let origin = map.origin();
        Self {
            resolution: res,
            width: w,
            height: h,
            origin,
            bounds: [
                origin.x,
                origin.y,
                origin.x + w as f64 * res,
                origin.y + h as f64 * res,
            ],
            reach: reach(&blocked, w, h),
            wall_distance,
        }
    }

    /// Distance from `p` to the nearest occupied cell, read at `p`'s cell (to half a cell's
    /// diagonal), m; 0 outside the grid. Infinite on a grid without any occupied cell.
    pub fn wall_distance(&self, p: Vec2) -> f64 {
        self.cell(p)
            .map_or(0.0, |i| f64::from(self.wall_distance[i]))
    }

    /// The sampling region `[xmin, ymin, xmax, ymax]`: the grid's extent.
    pub fn bounds(&self) -> [f64; 4] {
        self.bounds
    }

    /// Area of the free cells, m².
    pub fn free_area(&self) -> f64 {
        let free = self.reach.iter().filter(|r| **r >= 0.0).count();
        free as f64 * self.resolution * self.resolution
    }

    fn cell(&self, p: Vec2) -> Option<usize> {
        let q = (p - self.origin) / self.resolution;
        if !(q.x >= 0.0 && q.y >= 0.0) {
            return None;
        }
        let (c, r) = (q.x as usize, q.y as usize);
        (c < self.width && r < self.height).then_some(r * self.width + c)
    }

    pub fn point_free(&self, p: Vec2) -> bool {
        self.cell(p).is_some_and(|i| self.reach[i] >= 0.0)
    }

    /// See [`StaticMap::free_radius`]: the reach of `p`'s cell, in metres (−1 when `p` is
    /// blocked or outside the grid). Every point within it of `p` lies in a free cell, so
    /// every sample [`InflatedGrid::segment_free`] would test is free.
    pub fn free_radius(&self, p: Vec2) -> f64 {
        self.cell(p)
            .map_or(-1.0, |i| f64::from(self.reach[i]) * self.resolution)
    }

    /// Tests points spaced at most half a cell along the segment, both ends included.
    ///
    /// The samples within a free cell's reach of a tested one are free by construction
    /// (their cells lie closer to it than any blocked cell), so they are skipped: the answer
    /// is the one of testing every sample, at a few lookups per edge in open space.
    pub fn segment_free(&self, a: Vec2, b: Vec2) -> bool {
        self.segment_free_within(a, b, -1.0, -1.0)
    }

    /// [`InflatedGrid::segment_free`] with the free radii `ra`, `rb` (m) of the ends known
    /// ([`InflatedGrid::free_radius`]; negative: unknown). The samples within `ra` of `a` or
    /// `rb` of `b` lie in free cells, so only those between are walked (with the same skips);
    /// when the two radii cover the segment nothing is. Same answer as testing every sample.
    pub fn segment_free_within(&self, a: Vec2, b: Vec2, ra: f64, rb: f64) -> bool {
        let d = b - a;
        let len = d.norm();
        if ra >= 0.0 && rb >= 0.0 && len <= ra + rb {
            return true;
        }
        let n = ceil_to_usize(len / (0.5 * self.resolution)).max(1);
        // m between samples, and the same in cells.
        let step = len / n as f64;
        let spacing = step / self.resolution;
        // Samples i ≤ ra / step are within ra of a; samples i ≥ n − rb / step within rb of b.
        // (Truncation is floor here, both operands being ≥ 0, without a libm call.)
        let covered = |r: f64| {
            if r >= 0.0 && step > 0.0 {
                ((r / step) as usize).saturating_add(1)
            } else {
                0
            }
        };
        let first = covered(ra);
        let Some(last) = (n + 1).checked_sub(covered(rb)) else {
            return true;
        };
        let mut i = first;
        while i < last {
            let Some(c) = self.cell(a + d * (i as f64 / n as f64)) else {
                return false;
            };
            let reach = self.reach[c];
            if reach < 0.0 {
                return false;
            }
            let skip = if spacing > 0.0 {
                (f64::from(reach) / spacing) as usize
            } else {
                n
            };
            i = i.saturating_add(skip).saturating_add(1);
        }
        true
    }

    /// [`InflatedGrid::segment_free`] testing every sample (the reference of the tests).
    #[cfg(test)]
    pub fn segment_free_every_sample(&self, a: Vec2, b: Vec2) -> bool {
        let len = (b - a).norm();
        let n = (len / (0.5 * self.resolution)).ceil().max(1.0) as usize;
        (0..=n).all(|i| self.point_free(a + (b - a) * (i as f64 / n as f64)))
    }
}

/// [`InflatedGrid`]'s reach of each cell (−1 where blocked), from the distance transform of
/// the blocked cells.
fn reach(blocked: &[bool], w: usize, h: usize) -> Vec<f32> {
    let clear2 = edt::squared_distance_transform(blocked, w, h);
    clear2
        .iter()
        .enumerate()
        .map(|(i, &d2)| {
            if blocked[i] {
                return -1.0;
            }
            let (c, r) = ((i % w) as f64 + 0.5, (i / w) as f64 + 0.5);
            let border = c.min(w as f64 - c).min(r).min(h as f64 - r);
            let d = d2.sqrt().min(border);
            (d - std::f64::consts::SQRT_2 - REACH_MARGIN).max(0.0) as f32
        })
        .collect()
}

/// `x.ceil() as usize` for `x ≥ 0` (0 for NaN), without a libm call.
fn ceil_to_usize(x: f64) -> usize {
    let t = x as usize;
    if (t as f64) < x {
        t + 1
    } else {
        t
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn v(x: f64, y: f64) -> Vec2 {
        Vec2::new(x, y)
    }

    #[test]
    fn segment_free_with_skips_matches_every_sample() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        let (w, h, res) = (120u32, 80u32, 0.05);
        let mut data = vec![0i8; (w * h) as usize];
        // Scattered occupied cells and a wall piece.
        for _ in 0..40 {
            let (c, r) = (rng.gen_range(0..w), rng.gen_range(0..h));
            data[(r * w + c) as usize] = 100;
        }
        for c in 30..70 {
            data[(40 * w + c) as usize] = 100;
        }
        let map = GridMap::new(res, w, h, v(-1.0, 0.5), data).unwrap();
        let g = InflatedGrid::new(&map, 0.3, 50, true);
        let (mut free, mut blocked) = (0, 0);
        for _ in 0..4000 {
            let a = v(rng.gen_range(-1.2..5.2), rng.gen_range(0.3..4.7));
            let d = v(rng.gen_range(-1.5..1.5), rng.gen_range(-1.5..1.5));
            let b = a + d * rng.gen_range(0.0..1.0);
            let want = g.segment_free_every_sample(a, b);
            assert_eq!(g.segment_free(a, b), want, "{a:?} → {b:?}");
            let (ra, rb) = (g.free_radius(a), g.free_radius(b));
            assert_eq!(g.segment_free_within(a, b, ra, rb), want, "{a:?} → {b:?}");
            assert_eq!(g.segment_free_within(a, b, ra, -1.0), want, "{a:?} → {b:?}");
            assert_eq!(g.segment_free_within(a, b, -1.0, rb), want, "{a:?} → {b:?}");
            if want {
                free += 1;
            } else {
                blocked += 1;
            }
        }
        assert!(
            free > 500 && blocked > 500,
            "{free} free, {blocked} blocked"
        );
    }
}
