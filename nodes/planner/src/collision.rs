//! Static collision checking: the map inflated by the wheelchair radius, and the small pieces
//! of plane geometry the planner needs (segment distances, capsules).
//!
//! Two backends answer the same two questions (is a point free, is a straight edge free):
//! - [`InflatedGrid`], from a `/map` occupancy grid: a Euclidean distance transform computed
//!   once gives an O(1) point test; an edge is tested at points spaced at most half a cell.
//! - [`InflatedWorld`], headless, from a scenario's walls and polygons: exact tests.

use folla_types::{GridMap, Vec2, World};

/// Distance from `p` to the segment `a`–`b`.
pub fn distance_point_segment(p: Vec2, a: Vec2, b: Vec2) -> f64 {
    let ab = b - a;
    let len2 = ab.norm_squared();
    if len2 == 0.0 {
        return (p - a).norm();
    }
    let s = ((p - a).dot(&ab) / len2).clamp(0.0, 1.0);
    (p - (a + ab * s)).norm()
}

fn cross(a: Vec2, b: Vec2) -> f64 {
    a.x * b.y - a.y * b.x
}

/// Whether the closed segments `a0`–`a1` and `b0`–`b1` share a point.
pub fn segments_intersect(a0: Vec2, a1: Vec2, b0: Vec2, b1: Vec2) -> bool {
    let d1 = cross(a1 - a0, b0 - a0);
    let d2 = cross(a1 - a0, b1 - a0);
    let d3 = cross(b1 - b0, a0 - b0);
    let d4 = cross(b1 - b0, a1 - b0);
    if ((d1 > 0.0 && d2 < 0.0) || (d1 < 0.0 && d2 > 0.0))
        && ((d3 > 0.0 && d4 < 0.0) || (d3 < 0.0 && d4 > 0.0))
    {
        return true;
    }
    // Collinear or touching cases: an endpoint lies on the other segment.
    (d1 == 0.0 && distance_point_segment(b0, a0, a1) == 0.0)
        || (d2 == 0.0 && distance_point_segment(b1, a0, a1) == 0.0)
        || (d3 == 0.0 && distance_point_segment(a0, b0, b1) == 0.0)
        || (d4 == 0.0 && distance_point_segment(a1, b0, b1) == 0.0)
}

/// Least distance between the segments `a0`–`a1` and `b0`–`b1` (0 when they cross).
pub fn distance_segment_segment(a0: Vec2, a1: Vec2, b0: Vec2, b1: Vec2) -> f64 {
    if segments_intersect(a0, a1, b0, b1) {
        return 0.0;
    }
    distance_point_segment(a0, b0, b1)
        .min(distance_point_segment(a1, b0, b1))
        .min(distance_point_segment(b0, a0, a1))
        .min(distance_point_segment(b1, a0, a1))
}

/// A disc of `radius` swept from `a` to `b`: a pedestrian's predicted area (section 3.1.3,
/// figure 3.11: the circle at its current position propagated along its predicted positions).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Capsule {
    pub a: Vec2,
    pub b: Vec2,
    pub radius: f64,
}

impl Capsule {
    /// Axis-aligned bounding box `[xmin, ymin, xmax, ymax]`.
    pub fn bbox(&self) -> [f64; 4] {
        let r = self.radius;
        [
            self.a.x.min(self.b.x) - r,
            self.a.y.min(self.b.y) - r,
            self.a.x.max(self.b.x) + r,
            self.a.y.max(self.b.y) + r,
        ]
    }

    /// Parameter interval `[s0, s1] ⊂ [0, 1]` of the points `p0 + s (p1 − p0)` inside the
    /// (closed) capsule, or `None`. The capsule is convex, so the part of a line inside it is
    /// one interval: the union of the line's intervals in the two end discs and the slab.
    pub fn clip_segment(&self, p0: Vec2, p1: Vec2) -> Option<(f64, f64)> {
        PreparedCapsule::new(*self).clip_segment(p0, p1)
    }
}

/// A [`Capsule`] with what its tests need computed once: its bounding box and its axis
/// frame. Tests against it give the same answers, to the bit, as the capsule's own methods
/// (the same operations in the same order); the planner keeps one per pedestrian, since an
/// obstacle update clips tens of thousands of edges against the same few capsules.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PreparedCapsule {
    pub capsule: Capsule,
    /// [`Capsule::bbox`].
    pub bbox: [f64; 4],
    /// Unit axis `u = (b − a) / ‖b − a‖`, its normal `n` and the length ‖b − a‖; `None` for a
    /// disc (a = b).
    axis: Option<(Vec2, Vec2, f64)>,
}

impl PreparedCapsule {
    pub fn new(capsule: Capsule) -> Self {
        let axis = capsule.b - capsule.a;
        let len = axis.norm();
        let axis = (len > 0.0).then(|| {
            let u = axis / len;
            (u, Vec2::new(-u.y, u.x), len)
        });
        Self {
            bbox: capsule.bbox(),
            capsule,
            axis,
        }
    }

    /// Whether the box `[xmin, ymin, xmax, ymax]` misses the capsule's bounding box.
    #[inline]
    pub fn bbox_disjoint(&self, bb: &[f64; 4]) -> bool {
        bb[2] < self.bbox[0] || bb[0] > self.bbox[2] || bb[3] < self.bbox[1] || bb[1] > self.bbox[3]
    }

    /// [`Capsule::clip_segment`].
    pub fn clip_segment(&self, p0: Vec2, p1: Vec2) -> Option<(f64, f64)> {
        let c = &self.capsule;
        let d = p1 - p0;
        let r = c.radius;
        let mut lo = f64::INFINITY;
        let mut hi = f64::NEG_INFINITY;
        let mut merge = |iv: Option<(f64, f64)>| {
            if let Some((l, h)) = iv {
                lo = lo.min(l);
                hi = hi.max(h);
            }
        };
        merge(line_disc_interval(p0, d, c.a, r));
        merge(line_disc_interval(p0, d, c.b, r));
        if let Some((u, n, len)) = self.axis {
            let along = line_slab_interval((p0 - c.a).dot(&u), d.dot(&u), 0.0, len);
            let across = line_slab_interval((p0 - c.a).dot(&n), d.dot(&n), -r, r);
            if let (Some((a0, a1)), Some((c0, c1))) = (along, across) {
                let (l, h) = (a0.max(c0), a1.min(c1));
                if l <= h {
                    merge(Some((l, h)));
                }
            }
        }
        let (l, h) = (lo.max(0.0), hi.min(1.0));
        (l <= h).then_some((l, h))
    }
}

/// Interval of `s ∈ ℝ` with `|p + s d − c| ≤ r`.
fn line_disc_interval(p: Vec2, d: Vec2, c: Vec2, r: f64) -> Option<(f64, f64)> {
    let f = p - c;
    let a = d.norm_squared();
    let cc = f.norm_squared() - r * r;
    if a == 0.0 {
        return (cc <= 0.0).then_some((f64::NEG_INFINITY, f64::INFINITY));
    }
    let b = 2.0 * d.dot(&f);
    let disc = b * b - 4.0 * a * cc;
    if disc < 0.0 {
        return None;
    }
    let sq = disc.sqrt();
    Some(((-b - sq) / (2.0 * a), (-b + sq) / (2.0 * a)))
}

/// Interval of `s ∈ ℝ` with `lo ≤ alpha + s beta ≤ hi`.
fn line_slab_interval(alpha: f64, beta: f64, lo: f64, hi: f64) -> Option<(f64, f64)> {
    if beta == 0.0 {
        return (alpha >= lo && alpha <= hi).then_some((f64::NEG_INFINITY, f64::INFINITY));
    }
    let (s0, s1) = ((lo - alpha) / beta, (hi - alpha) / beta);
    Some((s0.min(s1), s0.max(s1)))
}

/// The static obstacles, inflated by the wheelchair radius.
#[derive(Debug, Clone)]
pub enum StaticMap {
    Grid(InflatedGrid),
    World(InflatedWorld),
}

impl StaticMap {
    /// The sampling region `[xmin, ymin, xmax, ymax]`.
    pub fn bounds(&self) -> [f64; 4] {
        match self {
            StaticMap::Grid(g) => g.bounds,
            StaticMap::World(w) => w.world.bounds,
        }
    }

    /// Inside the region?
    pub fn contains(&self, p: Vec2) -> bool {
        let [x0, y0, x1, y1] = self.bounds();
        p.x > x0 && p.x < x1 && p.y > y0 && p.y < y1
    }

    /// The wheelchair's circle centred at `p` is clear of static obstacles.
    pub fn point_free(&self, p: Vec2) -> bool {
        match self {
            StaticMap::Grid(g) => g.point_free(p),
            StaticMap::World(w) => w.point_free(p),
        }
    }

    /// The wheelchair's circle moving straight from `a` to `b` stays clear.
    pub fn segment_free(&self, a: Vec2, b: Vec2) -> bool {
        match self {
            StaticMap::Grid(g) => g.segment_free(a, b),
            StaticMap::World(w) => w.segment_free(a, b),
        }
    }

    /// A radius ρ around `p` (m) such that every straight segment from `p` no longer than ρ
    /// is free ([`StaticMap::segment_free`] would say so); negative when nothing is known.
    /// The planner keeps it per node, to test a new node's ~100 edges cheaply.
    pub fn free_radius(&self, p: Vec2) -> f64 {
        match self {
            StaticMap::Grid(g) => g.free_radius(p),
            StaticMap::World(_) => -1.0,
        }
    }

    /// [`StaticMap::segment_free`] knowing the free radii `ra`, `rb` of the ends
    /// ([`StaticMap::free_radius`], negative when unknown): the same answer, without testing
    /// the parts of the segment those radii already clear.
    pub fn segment_free_within(&self, a: Vec2, b: Vec2, ra: f64, rb: f64) -> bool {
        match self {
            StaticMap::Grid(g) => g.segment_free_within(a, b, ra, rb),
            StaticMap::World(w) => w.segment_free(a, b),
        }
    }

    /// Free area estimate, m² (for choosing γ): the bounds' area times the free fraction.
    pub fn free_area(&self) -> f64 {
        match self {
            StaticMap::Grid(g) => {
                let free = g.reach.iter().filter(|r| **r >= 0.0).count();
                free as f64 * g.resolution * g.resolution
            }
            StaticMap::World(w) => {
                let [x0, y0, x1, y1] = w.world.bounds;
                let holes: f64 = w.world.obstacles.iter().map(|p| p.signed_area()).sum();
                ((x1 - x0) * (y1 - y0) - holes).max(0.0)
            }
        }
    }
}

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
}

/// Margin of [`InflatedGrid`]'s reach beyond the cell diagonal, cells.
const REACH_MARGIN: f64 = 0.05;

impl InflatedGrid {
    pub fn new(map: &GridMap, radius: f64, threshold: i8, unknown_is_occupied: bool) -> Self {
        let (w, h) = (map.width() as usize, map.height() as usize);
        let res = map.resolution();
        let occupied: Vec<bool> = map
            .data()
            .iter()
            .map(|&v| v >= threshold || (v < 0 && unknown_is_occupied))
            .collect();
        let d2 = squared_distance_transform(&occupied, w, h);
        let limit = (radius / res + 0.5).powi(2);
        let blocked: Vec<bool> = d2.iter().map(|&d| d < limit).collect();
        let clear2 = squared_distance_transform(&blocked, w, h);
        let reach = clear2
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
            reach,
        }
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

/// `x.ceil() as usize` for `x ≥ 0` (0 for NaN), without a libm call.
fn ceil_to_usize(x: f64) -> usize {
    let t = x as usize;
    if (t as f64) < x {
        t + 1
    } else {
        t
    }
}

/// Squared Euclidean distance (in cells) from each cell centre to the nearest occupied cell
/// centre (Felzenszwalb & Huttenlocher's two-pass transform). With no occupied cell the
/// value is larger than any in-grid distance.
fn squared_distance_transform(occupied: &[bool], w: usize, h: usize) -> Vec<f64> {
    let far = ((w * w + h * h) * 4 + 1) as f64;
    let mut grid: Vec<f64> = occupied
        .iter()
        .map(|&o| if o { 0.0 } else { far })
        .collect();
    let n = w.max(h);
    let (mut f, mut d) = (vec![0.0; n], vec![0.0; n]);
    let (mut v, mut z) = (vec![0usize; n], vec![0.0; n + 1]);
    for r in 0..h {
        f[..w].copy_from_slice(&grid[r * w..(r + 1) * w]);
        edt_1d(&f[..w], &mut d[..w], &mut v, &mut z);
        grid[r * w..(r + 1) * w].copy_from_slice(&d[..w]);
    }
    for c in 0..w {
        for r in 0..h {
            f[r] = grid[r * w + c];
        }
        edt_1d(&f[..h], &mut d[..h], &mut v, &mut z);
        for r in 0..h {
            grid[r * w + c] = d[r];
        }
    }
    grid
}

fn edt_1d(f: &[f64], d: &mut [f64], v: &mut [usize], z: &mut [f64]) {
    let n = f.len();
    if n == 0 {
        return;
    }
    let sep = |q: usize, p: usize| {
        let (qf, pf) = (q as f64, p as f64);
        ((f[q] + qf * qf) - (f[p] + pf * pf)) / (2.0 * qf - 2.0 * pf)
    };
    let mut k = 0usize;
    v[0] = 0;
    z[0] = f64::NEG_INFINITY;
    z[1] = f64::INFINITY;
    for q in 1..n {
        let mut s = sep(q, v[k]);
        while s <= z[k] {
            k -= 1;
            s = sep(q, v[k]);
        }
        k += 1;
        v[k] = q;
        z[k] = s;
        z[k + 1] = f64::INFINITY;
    }
    k = 0;
    for (q, dq) in d.iter_mut().enumerate() {
        while z[k + 1] < q as f64 {
            k += 1;
        }
        let dx = q as f64 - v[k] as f64;
        *dq = dx * dx + f[v[k]];
    }
}

/// A scenario world whose walls and polygons are inflated by a radius; exact tests.
///
/// A point is free when it is strictly inside the bounds, outside every polygon and farther
/// than `radius` from every wall piece; a segment when both ends are free and it stays
/// farther than `radius` from every wall piece (with radius 0, touching a wall is a contact).
#[derive(Debug, Clone)]
pub struct InflatedWorld {
    world: World,
    radius: f64,
    walls: Vec<(Vec2, Vec2, [f64; 4])>,
}

impl InflatedWorld {
    pub fn new(world: World, radius: f64) -> Self {
        let walls = world
            .segments()
            .iter()
            .map(|s| {
                let bb = [
                    s.a.x.min(s.b.x) - radius,
                    s.a.y.min(s.b.y) - radius,
                    s.a.x.max(s.b.x) + radius,
                    s.a.y.max(s.b.y) + radius,
                ];
                (s.a, s.b, bb)
            })
            .collect();
        Self {
            world,
            radius,
            walls,
        }
    }

    pub fn world(&self) -> &World {
        &self.world
    }

    pub fn point_free(&self, p: Vec2) -> bool {
        self.world.in_bounds(p)
            && !self.world.obstacles.iter().any(|o| o.contains(p))
            && self
                .walls
                .iter()
                .all(|(a, b, _)| distance_point_segment(p, *a, *b) > self.radius)
    }

    pub fn segment_free(&self, a: Vec2, b: Vec2) -> bool {
        if !(self.point_free(a) && self.point_free(b)) {
            return false;
        }
        let bb = [a.x.min(b.x), a.y.min(b.y), a.x.max(b.x), a.y.max(b.y)];
        self.walls.iter().all(|(w0, w1, wb)| {
            let disjoint = bb[2] < wb[0] || bb[0] > wb[2] || bb[3] < wb[1] || bb[1] > wb[3];
            disjoint || distance_segment_segment(a, b, *w0, *w1) > self.radius
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use folla_types::Polygon;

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

    #[test]
    fn segment_distances_by_hand() {
        assert_eq!(
            distance_segment_segment(v(0.0, 0.0), v(2.0, 2.0), v(0.0, 2.0), v(2.0, 0.0)),
            0.0
        );
        let d = distance_segment_segment(v(0.0, 0.0), v(1.0, 0.0), v(0.0, 1.0), v(1.0, 1.0));
        assert!((d - 1.0).abs() < 1e-12);
        let d = distance_segment_segment(v(0.0, 0.0), v(1.0, 0.0), v(2.0, 1.0), v(3.0, 1.0));
        assert!((d - 2f64.sqrt()).abs() < 1e-12);
        assert!(segments_intersect(
            v(0.0, 0.0),
            v(1.0, 0.0),
            v(1.0, 0.0),
            v(1.0, 1.0)
        ));
    }

    #[test]
    fn capsule_clip_by_hand() {
        let c = Capsule {
            a: v(0.0, 0.0),
            b: v(2.0, 0.0),
            radius: 0.5,
        };
        // A horizontal line through the axis, from x = -2 to x = 4: inside for x in [-0.5, 2.5].
        let (s0, s1) = c.clip_segment(v(-2.0, 0.0), v(4.0, 0.0)).unwrap();
        assert!((s0 - 0.25).abs() < 1e-12 && (s1 - 0.75).abs() < 1e-12);
        // A vertical line at x = 1 crosses the slab for y in [-0.5, 0.5].
        let (s0, s1) = c.clip_segment(v(1.0, -1.0), v(1.0, 1.0)).unwrap();
        assert!((s0 - 0.25).abs() < 1e-12 && (s1 - 0.75).abs() < 1e-12);
        assert!(c.clip_segment(v(1.0, 0.6), v(3.0, 0.6)).is_none());
        // Entirely inside.
        assert_eq!(c.clip_segment(v(0.5, 0.1), v(1.5, 0.1)), Some((0.0, 1.0)));
    }

    #[test]
    fn distance_transform_matches_brute_force() {
        let (w, h) = (13, 7);
        let occ: Vec<bool> = (0..w * h).map(|i| i % 17 == 3 || i == 50).collect();
        let d2 = squared_distance_transform(&occ, w, h);
        for r in 0..h {
            for c in 0..w {
                let mut best = f64::INFINITY;
                for rr in 0..h {
                    for cc in 0..w {
                        if occ[rr * w + cc] {
                            let dx = c as f64 - cc as f64;
                            let dy = r as f64 - rr as f64;
                            best = best.min(dx * dx + dy * dy);
                        }
                    }
                }
                assert!((d2[r * w + c] - best).abs() < 1e-9, "cell {c},{r}");
            }
        }
    }

    #[test]
    fn inflated_grid_and_world_agree_on_a_pillar() {
        let pillar = Polygon::new(vec![v(2.0, 2.0), v(3.0, 2.0), v(3.0, 3.0), v(2.0, 3.0)]);
        let world = World::new([0.0, 0.0, 5.0, 5.0], vec![pillar]).unwrap();
        let grid = GridMap::from_world(&world, 0.05).unwrap();
        let g = InflatedGrid::new(&grid, 0.45, 50, true);
        let w = InflatedWorld::new(world, 0.45);
        for p in [
            v(1.4, 2.5),
            v(2.5, 1.4),
            v(1.0, 1.0),
            v(0.3, 2.5),
            v(4.7, 4.7),
        ] {
            assert_eq!(g.point_free(p), w.point_free(p), "{p:?}");
        }
        assert!(!g.point_free(v(1.7, 2.5)) && !w.point_free(v(1.7, 2.5)));
        assert!(g.segment_free(v(1.0, 1.0), v(4.0, 1.0)));
        assert!(w.segment_free(v(1.0, 1.0), v(4.0, 1.0)));
        assert!(!g.segment_free(v(1.0, 2.5), v(4.0, 2.5)));
        assert!(!w.segment_free(v(1.0, 2.5), v(4.0, 2.5)));
        assert!(!g.point_free(v(-1.0, 1.0)));
    }
}
