//! A disc swept along a segment: a pedestrian's predicted area, and the part of an edge
//! inside it.

use super::ROUNDING_ALLOWANCE;
use folla_types::Vec2;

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

    /// True only when the segment `p0`–`p1` certainly stays outside the capsule, so that
    /// [`PreparedCapsule::clip_segment`] is `None`: both ends lie on the outer side of one
    /// face of the capsule's axis-aligned frame (beyond `±radius` across the axis, before
    /// `−radius` or after `length + radius` along it) by more than [`ROUNDING_ALLOWANCE`].
    /// Four dot products, for the many edges whose bounding box meets the capsule's but that
    /// pass beside a diagonal capsule or around its ends. False for a disc (a = b).
    #[inline]
    pub fn misses(&self, p0: Vec2, p1: Vec2) -> bool {
        let Some((u, n, len)) = self.axis else {
            return false;
        };
        let r = self.capsule.radius + ROUNDING_ALLOWANCE;
        let (f0, f1) = (p0 - self.capsule.a, p1 - self.capsule.a);
        let (along0, along1) = (f0.dot(&u), f1.dot(&u));
        let (across0, across1) = (f0.dot(&n), f1.dot(&n));
        (across0 > r && across1 > r)
            || (across0 < -r && across1 < -r)
            || (along0 < -r && along1 < -r)
            || (along0 > len + r && along1 > len + r)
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

#[cfg(test)]
mod tests {
    use super::*;

    fn v(x: f64, y: f64) -> Vec2 {
        Vec2::new(x, y)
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
    fn misses_only_segments_clear_of_the_capsule() {
        let c = PreparedCapsule::new(Capsule {
            a: v(0.0, 0.0),
            b: v(2.0, 2.0),
            radius: 0.5,
        });
        // Beside the diagonal capsule, inside its bounding box: missed.
        assert!(c.misses(v(1.8, -0.4), v(2.4, 0.3)));
        assert!(c.clip_segment(v(1.8, -0.4), v(2.4, 0.3)).is_none());
        // Beyond the far end along the axis.
        assert!(c.misses(v(2.6, 2.6), v(3.0, 2.7)));
        // Crossing: never missed.
        assert!(!c.misses(v(0.0, 2.0), v(2.0, 0.0)));
        // A disc is never pre-tested.
        let disc = PreparedCapsule::new(Capsule {
            a: v(0.0, 0.0),
            b: v(0.0, 0.0),
            radius: 0.5,
        });
        assert!(!disc.misses(v(3.0, 3.0), v(4.0, 3.0)));
    }

    #[test]
    fn misses_never_contradicts_the_clip() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(21);
        let mut missed = 0;
        for _ in 0..200_000 {
            let a = v(rng.gen_range(0.0..10.0), rng.gen_range(0.0..10.0));
            let b = a + v(rng.gen_range(-2.0..2.0), rng.gen_range(-2.0..2.0));
            let c = PreparedCapsule::new(Capsule {
                a,
                b,
                radius: rng.gen_range(0.3..1.0),
            });
            let p0 = v(rng.gen_range(0.0..10.0), rng.gen_range(0.0..10.0));
            let p1 = p0 + v(rng.gen_range(-1.0..1.0), rng.gen_range(-1.0..1.0));
            if c.misses(p0, p1) {
                missed += 1;
                assert!(c.clip_segment(p0, p1).is_none(), "{c:?} {p0:?} {p1:?}");
            }
        }
        assert!(missed > 10_000, "{missed}");
    }
}
