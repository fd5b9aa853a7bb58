//! The cost of an edge among pedestrians (thesis 3.1.3, eq. 3.9): ∞ through a current
//! virtual box, the length inflated by every predicted area it crosses otherwise.

use crate::collision::{distance_point_segment, PedestrianShape};
use folla_types::Vec2;

/// Cost d_π of the straight edge `a`–`b` among `peds`, from its static cost `len` (the
/// length, plus the wall clearance cost of [`crate::wall_cost`] in the planner): ∞ when a
/// current virtual box blocks it; otherwise `len` multiplied, for each predicted area it
/// crosses, by `1 + 1/d_pr` (eq. 3.9), d_pr being the distance from the pedestrian's current
/// position to the nearest point of the edge inside that area, floored at `d_pr_min`. (The
/// thesis multiplies the length; with the clearance cost off the static cost is the length.)
///
/// With several pedestrians eq. 3.9 is applied once per pedestrian, in id order (the
/// factors multiply); the thesis does not say how they combine.
pub fn edge_cost(len: f64, a: Vec2, b: Vec2, peds: &[PedestrianShape], d_pr_min: f64) -> f64 {
    let edge_box = [a.x.min(b.x), a.y.min(b.y), a.x.max(b.x), a.y.max(b.y)];
    let mut factor = 1.0;
    for p in peds {
        if p.predicted.bbox_disjoint(&edge_box) {
            continue;
        }
        match effect(p, a, b, d_pr_min) {
            Effect::None => {}
            Effect::Blocks => return f64::INFINITY,
            Effect::Inflates(f) => factor *= f,
        }
    }
    len * factor
}

/// [`edge_cost`] for many edges among the same pedestrians, `peds` with `boxes` built from
/// them: their predicted areas' bounding boxes are tested 64 at a time without branches,
/// then only those the edge's box meets are looked at, in id order as [`edge_cost`] does,
/// so the result is [`edge_cost`]'s, to the bit.
pub fn edge_cost_packed(
    len: f64,
    a: Vec2,
    b: Vec2,
    peds: &[PedestrianShape],
    boxes: &PackedBoxes,
    d_pr_min: f64,
) -> f64 {
    let edge_box = [a.x.min(b.x), a.y.min(b.y), a.x.max(b.x), a.y.max(b.y)];
    let mut factor = 1.0;
    for (k, chunk) in boxes.boxes.chunks(64).enumerate() {
        let mut meets = meeting(chunk, &edge_box);
        while meets != 0 {
            let p = &peds[k * 64 + meets.trailing_zeros() as usize];
            meets &= meets - 1;
            match effect(p, a, b, d_pr_min) {
                Effect::None => {}
                Effect::Blocks => return f64::INFINITY,
                Effect::Inflates(f) => factor *= f,
            }
        }
    }
    len * factor
}

/// The predicted areas' bounding boxes of a list of pedestrians, packed for
/// [`edge_cost_packed`].
#[derive(Debug, Clone, Default)]
pub struct PackedBoxes {
    boxes: Vec<[f64; 4]>,
}

impl PackedBoxes {
    /// The boxes of `peds`, in their order (the allocation is kept).
    pub fn rebuild(&mut self, peds: &[PedestrianShape]) {
        self.boxes.clear();
        self.boxes.extend(peds.iter().map(|p| p.predicted.bbox));
    }
}

/// Bit `j` set when `boxes[j]` (at most 64) meets `bb`.
#[inline]
fn meeting(boxes: &[[f64; 4]], bb: &[f64; 4]) -> u64 {
    boxes.iter().enumerate().fold(0, |m, (j, c)| {
        // `|`, not `||`: no branch per box.
        let disjoint = (bb[2] < c[0]) | (bb[0] > c[2]) | (bb[3] < c[1]) | (bb[1] > c[3]);
        m | (u64::from(!disjoint) << j)
    })
}

/// What one pedestrian does to an edge.
enum Effect {
    None,
    Blocks,
    /// The factor of eq. 3.9.
    Inflates(f64),
}

/// What `p` does to the edge `a`–`b`, whose bounding box meets that of `p`'s predicted area.
#[inline]
fn effect(p: &PedestrianShape, a: Vec2, b: Vec2, d_pr_min: f64) -> Effect {
    // The virtual box lies inside the predicted area: an edge clear of the area is neither
    // blocked nor inflated.
    if p.predicted.misses(a, b) {
        Effect::None
    } else if p.blocks(a, b) {
        Effect::Blocks
    } else {
        inflation(p, a, b, d_pr_min).map_or(Effect::None, Effect::Inflates)
    }
}

/// The factor `1 + 1/d_pr` of eq. 3.9 for the edge `a`–`b` crossing `p`'s predicted area,
/// `None` when it does not cross it.
fn inflation(p: &PedestrianShape, a: Vec2, b: Vec2, d_pr_min: f64) -> Option<f64> {
    let (s0, s1) = p.predicted.clip_segment(a, b)?;
    let (q0, q1) = (a + (b - a) * s0, a + (b - a) * s1);
    let d_pr = distance_point_segment(p.position, q0, q1).max(d_pr_min);
    Some(1.0 + 1.0 / d_pr) // eq. 3.9
}

#[cfg(test)]
mod tests {
    use super::*;
    use folla_types::Obstacle;
    use rand::{Rng, SeedableRng};

    fn ped(id: u32, x: f64, y: f64, vx: f64, vy: f64) -> PedestrianShape {
        PedestrianShape::new(
            &Obstacle::new(id, Vec2::new(x, y), Vec2::new(vx, vy), 0.3),
            0.45,
            2.0,
        )
    }

    /// Eq. 3.9 written plainly: one pass over every pedestrian, exact tests only.
    fn reference_cost(len: f64, a: Vec2, b: Vec2, peds: &[PedestrianShape], d_pr_min: f64) -> f64 {
        let edge_box = [a.x.min(b.x), a.y.min(b.y), a.x.max(b.x), a.y.max(b.y)];
        let mut factor = 1.0;
        for p in peds {
            if p.predicted.bbox_disjoint(&edge_box) {
                continue;
            }
            if p.blocks_exactly(a, b) {
                return f64::INFINITY;
            }
            if let Some((s0, s1)) = p.predicted.clip_segment(a, b) {
                let (q0, q1) = (a + (b - a) * s0, a + (b - a) * s1);
                let d_pr = distance_point_segment(p.position, q0, q1).max(d_pr_min);
                factor *= 1.0 + 1.0 / d_pr;
            }
        }
        len * factor
    }

    #[test]
    fn box_blocks_and_prediction_inflates_by_eq_3_9() {
        let p = ped(1, 0.0, 0.0, 1.0, 0.0); // box radius 0.75, predicted area to x = 2
        let (a, b) = (Vec2::new(-1.0, 0.5), Vec2::new(1.0, 0.5));
        assert_eq!(edge_cost(2.0, a, b, &[p], 0.1), f64::INFINITY);
        // A vertical edge at x = 1.5 crosses the area for y in [-0.75, 0.75]; the nearest
        // point inside to the pedestrian is (1.5, 0): d_pr = 1.5.
        let (a, b) = (Vec2::new(1.5, -2.0), Vec2::new(1.5, 2.0));
        let c = edge_cost(4.0, a, b, &[p], 0.1);
        assert!((c - 4.0 * (1.0 + 1.0 / 1.5)).abs() < 1e-12, "{c}");
        // An edge clear of the area keeps its length.
        let (a, b) = (Vec2::new(-1.0, 2.0), Vec2::new(1.0, 2.0));
        assert_eq!(edge_cost(2.0, a, b, &[p], 0.1), 2.0);
        // Two pedestrians multiply their factors.
        let q = ped(2, 3.0, 0.0, -1.0, 0.0);
        let (a, b) = (Vec2::new(1.5, -2.0), Vec2::new(1.5, 2.0));
        let c2 = edge_cost(4.0, a, b, &[p, q], 0.1);
        assert!(
            (c2 - 4.0 * (1.0f64 + 1.0 / 1.5).powi(2)).abs() < 1e-12,
            "{c2}"
        );
    }

    #[test]
    fn same_bits_as_the_plain_formula() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(17);
        let (mut blocked, mut inflated) = (0, 0);
        for _ in 0..2_000 {
            let peds: Vec<PedestrianShape> = (0..rng.gen_range(1..80))
                .map(|i| {
                    ped(
                        i,
                        rng.gen_range(0.0..6.0),
                        rng.gen_range(0.0..6.0),
                        rng.gen_range(-0.6..0.6),
                        rng.gen_range(-0.6..0.6),
                    )
                })
                .collect();
            let mut boxes = PackedBoxes::default();
            boxes.rebuild(&peds);
            for _ in 0..100 {
                let a = Vec2::new(rng.gen_range(0.0..6.0), rng.gen_range(0.0..6.0));
                let b = a + Vec2::new(rng.gen_range(-1.0..1.0), rng.gen_range(-1.0..1.0));
                let len = (b - a).norm();
                let want = reference_cost(len, a, b, &peds, 0.1);
                let got = edge_cost(len, a, b, &peds, 0.1);
                assert_eq!(got.to_bits(), want.to_bits(), "{a:?} {b:?} {peds:?}");
                let packed = edge_cost_packed(len, a, b, &peds, &boxes, 0.1);
                assert_eq!(packed.to_bits(), want.to_bits(), "{a:?} {b:?} {peds:?}");
                blocked += usize::from(want.is_infinite());
                inflated += usize::from(want.is_finite() && want > len);
            }
        }
        assert!(
            blocked > 10_000 && inflated > 10_000,
            "{blocked} {inflated}"
        );
    }
}
