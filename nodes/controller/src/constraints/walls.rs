//! Wall and static-obstacle half-planes.
//!
//! Deviation from the thesis: the thesis has no wall constraints (its planned path avoids
//! walls, but the MPC may leave it while dodging people). Here, around each predicted centre
//! C_i, the occupied map cells within `wall_radius` are grouped into `wall_sectors` angular
//! sectors; the nearest cell of each sector gives a candidate half-plane perpendicular to
//! C_i − o, and the `wall_constraints_per_step` nearest candidates are kept. The plane stands
//! at d_target = r_wc + (cell half-diagonal) + `wall_margin` from the cell centre o; when C
//! (now) is inside that margin it may still be planned `wall_approach` closer, never closer
//! than d_floor = r_wc + half-diagonal (contact-free); below d_floor the plane passes through
//! C (see [`relaxed_distance`]). Only boundary cells (occupied with a non-occupied
//! 4-neighbour) are indexed. The rows are soft in the QP (`ControllerParams::s_w`).

use super::PositionConstraint;
use crate::collision_cone::HalfPlane;
use crate::params::ControllerParams;
use folla_types::{GridMap, Vec2};

/// Occupied boundary cells in coarse buckets for radius queries.
#[derive(Debug, Clone, PartialEq)]
pub struct WallMap {
    bucket: f64,
    origin: Vec2,
    cols: usize,
    rows: usize,
    buckets: Vec<Vec<Vec2>>,
    /// Cell half-diagonal, m.
    pub half_diagonal: f64,
    /// Where the planes stand ([`WallBand`]); the controller's parameters via
    /// [`WallMap::with_band`], else their defaults. Kept here rather than in
    /// [`WallSelection`] because `folla_run`'s incident analysis builds that one field by
    /// field; it should pass `WallBand::from_params` too.
    pub band: WallBand,
}

/// Placement of the wall planes beyond the contact-free distance d_floor, from
/// `ControllerParams::{wall_margin, wall_approach}`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WallBand {
    /// Margin beyond d_floor while C is outside the band, m.
    pub margin: f64,
    /// How much closer than now C may be planned inside the band, m.
    pub approach: f64,
}

impl WallBand {
    pub fn from_params(params: &ControllerParams) -> Self {
        Self {
            margin: params.wall_margin,
            approach: params.wall_approach,
        }
    }
}

impl Default for WallBand {
    /// The defaults of `ControllerParams` (the one place they live).
    fn default() -> Self {
        Self::from_params(&ControllerParams::default())
    }
}

impl WallMap {
    /// Indexes `map`'s occupied boundary cells (value ≥ `threshold`) in buckets of `bucket` m.
    pub fn from_grid(map: &GridMap, threshold: i8, bucket: f64) -> Self {
        let res = map.resolution();
        let bucket = bucket.max(res);
        let (w, h) = (map.width(), map.height());
        let size = Vec2::new(w as f64 * res, h as f64 * res);
        let cols = (size.x / bucket).ceil().max(1.0) as usize;
        let rows = (size.y / bucket).ceil().max(1.0) as usize;
        let mut buckets = vec![Vec::new(); cols * rows];
        let occ = |c: i64, r: i64| {
            c < 0
                || r < 0
                || c >= w as i64
                || r >= h as i64
                || map.value(c as u32, r as u32) >= threshold
        };
        for r in 0..h {
            for c in 0..w {
                if map.value(c, r) < threshold {
                    continue;
                }
                let (ci, ri) = (c as i64, r as i64);
                let boundary =
                    !occ(ci + 1, ri) || !occ(ci - 1, ri) || !occ(ci, ri + 1) || !occ(ci, ri - 1);
                if boundary {
                    let p = map.cell_center(c, r);
                    let bc = (((p.x - map.origin().x) / bucket) as usize).min(cols - 1);
                    let br = (((p.y - map.origin().y) / bucket) as usize).min(rows - 1);
                    buckets[br * cols + bc].push(p);
                }
            }
        }
        Self {
            bucket,
            origin: map.origin(),
            cols,
            rows,
            buckets,
            half_diagonal: res * std::f64::consts::FRAC_1_SQRT_2,
            band: WallBand::default(),
        }
    }

    /// The same index with the planes placed by `band`.
    pub fn with_band(self, band: WallBand) -> Self {
        Self { band, ..self }
    }

    /// Indexed cells within `radius` of `p`, in a deterministic order.
    pub fn near(&self, p: Vec2, radius: f64, out: &mut Vec<Vec2>) {
        out.clear();
        let q = (p - self.origin) / self.bucket;
        let reach = (radius / self.bucket).ceil() as i64;
        let (bc, br) = (q.x.floor() as i64, q.y.floor() as i64);
        let r2 = radius * radius;
        for r in (br - reach)..=(br + reach) {
            for c in (bc - reach)..=(bc + reach) {
                if r < 0 || c < 0 || r >= self.rows as i64 || c >= self.cols as i64 {
                    continue;
                }
                for &o in &self.buckets[r as usize * self.cols + c as usize] {
                    if (o - p).norm_squared() <= r2 {
                        out.push(o);
                    }
                }
            }
        }
    }

    /// Number of indexed cells.
    pub fn len(&self) -> usize {
        self.buckets.iter().map(Vec::len).sum()
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// Distance from a wall cell centre that the plane of one horizon step demands, given C's
/// distance `d_now` along the plane's normal: `d_target` (= d_floor + `wall_margin`) while C
/// is far enough, `max(d_now − approach, d_floor)` inside the band (`approach` =
/// `wall_approach`), `d_now` below `d_floor`.
///
/// Why: the planes used to stand at `d_floor` itself, passing through C once C was
/// closer (`min(d_floor, d_now)`), which forbids any approach: a wheelchair that reached them
/// while still moving towards the wall — the predicted headings and the executed arcs never
/// match exactly — made the QP infeasible, and the braking fallback (heading kept, a_max)
/// coasted 0.1–0.2 m into the wall (random:200:1: 23 of the full system's 35 wall contacts;
/// 9 of 23 with the margin band). Now the fallback starts 5 cm further out, and inside the
/// band the plane yields by at most `approach`, so the QP can plan its stop there.
pub fn relaxed_distance(d_now: f64, d_floor: f64, d_target: f64, approach: f64) -> f64 {
    d_target.min((d_now - approach).max(d_floor.min(d_now)))
}

/// The outward normal of a plane at cell o for the predicted centre C_i (`to_ci` = C_i − o,
/// of length `dist`): from o towards C_i, unless C now (`to_now` = C_now − o) lies on the
/// other side of it, i.e. the prediction has gone through the wall (after a brake the
/// prediction is the measured velocity held for the whole horizon): then from o towards C
/// now. A plane facing C_i there would demand the far side of the wall, which with hard rows
/// made the QP infeasible and with soft rows would pull the chair into the wall.
fn free_side_normal(to_ci: Vec2, dist: f64, to_now: Vec2) -> Vec2 {
    let n = to_ci / dist;
    let len = to_now.norm();
    if n.dot(&to_now) < 0.0 && len > 1e-9 {
        to_now / len
    } else {
        n
    }
}

/// Cosine above which two wall normals count as the same direction (about 25°).
const PARALLEL_COS: f64 = 0.9;

/// Settings of the wall selection (from [`crate::ControllerParams`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WallSelection {
    pub radius: f64,
    pub sectors: usize,
    pub per_step: usize,
    pub wheelchair_radius: f64,
}

/// Wall half-planes on C at one predicted centre `c_i`, nearest first; `c_now` is the
/// current centre (for the relaxation).
pub fn wall_constraints(
    map: &WallMap,
    sel: &WallSelection,
    c_i: Vec2,
    c_now: Vec2,
    scratch: &mut Vec<Vec2>,
) -> Vec<PositionConstraint> {
    if sel.per_step == 0 || sel.radius <= 0.0 {
        return Vec::new();
    }
    map.near(c_i, sel.radius, scratch);
    let k = sel.sectors.max(1);
    let mut best: Vec<Option<(f64, Vec2)>> = vec![None; k];
    for &o in scratch.iter() {
        let d = c_i - o;
        let dist = d.norm();
        if dist.is_nan() || dist <= 1e-9 {
            continue;
        }
        let ang = (-d).y.atan2((-d).x) + std::f64::consts::PI; // direction C → o, in [0, 2π]
        let s = ((ang / std::f64::consts::TAU * k as f64) as usize).min(k - 1);
        let better = match best[s] {
            None => true,
            Some((bd, bo)) => dist < bd || (dist == bd && (o.x, o.y) < (bo.x, bo.y)),
        };
        if better {
            best[s] = Some((dist, o));
        }
    }
    let mut cands: Vec<(f64, usize, Vec2)> = best
        .iter()
        .enumerate()
        .filter_map(|(s, b)| b.map(|(d, o)| (d, s, o)))
        .collect();
    cands.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    // One plane per wall direction: a candidate nearly parallel to a nearer one (the same
    // wall seen from two sectors) is dropped.
    let mut normals: Vec<Vec2> = Vec::with_capacity(sel.per_step);
    let mut chosen = Vec::with_capacity(sel.per_step);
    for &(dist, _, o) in &cands {
        if chosen.len() == sel.per_step {
            break;
        }
        let n = free_side_normal(c_i - o, dist, c_now - o);
        if normals.iter().any(|m| m.dot(&n) > PARALLEL_COS) {
            continue;
        }
        normals.push(n);
        chosen.push((n, o));
    }
    // d_floor: the contact-free distance from a cell centre (the cell may reach half a
    // diagonal towards C); d_target: where the planes stand while C is outside.
    let d_floor = sel.wheelchair_radius + map.half_diagonal;
    let d_target = d_floor + map.band.margin;
    chosen
        .iter()
        .map(|&(n, o)| {
            // n: outward normal, from the wall towards C
            let d_now = n.dot(&(c_now - o));
            let d_eff = relaxed_distance(d_now, d_floor, d_target, map.band.approach);
            // n·C ≥ n·o + d_eff  ⇔  (−n)·C ≤ −(n·o + d_eff)
            PositionConstraint {
                plane: HalfPlane {
                    h: -n,
                    l: -(n.dot(&o) + d_eff),
                },
                delta_l: 0.0,
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use folla_types::World;

    /// The walls of an empty 10 m × `height` room (5 cm cells) and the selection the tests
    /// use (radius 1.2 m, 8 sectors, `per_step` planes, wheelchair radius 0.45 m).
    fn room(height: f64, per_step: usize) -> (WallMap, WallSelection) {
        let world = World::new([0.0, 0.0, 10.0, height], vec![]).unwrap();
        let grid = GridMap::from_world(&world, 0.05).unwrap();
        let sel = WallSelection {
            radius: 1.2,
            sectors: 8,
            per_step,
            wheelchair_radius: 0.45,
        };
        (WallMap::from_grid(&grid, 50, 1.0), sel)
    }

    #[test]
    fn corridor_walls_give_parallel_planes() {
        let (map, sel) = room(2.0, 2);
        assert!(!map.is_empty());
        let c = Vec2::new(5.0, 0.9);
        let mut scratch = Vec::new();
        let cs = wall_constraints(&map, &sel, c, c, &mut scratch);
        assert_eq!(cs.len(), 2);
        // Nearest: the bottom wall at y = 0 (cell centres at y ≈ −0.025 and 0.025).
        let bottom = cs[0].plane;
        assert!(bottom.h.y < -0.99, "{bottom:?}");
        // Admissible: C itself; forbidden: within 0.45 of the wall.
        assert!(bottom.residual(c) <= 0.0);
        assert!(bottom.residual(Vec2::new(5.0, 0.4)) > 0.0);
        // Boundary ≈ y = cell centre + 0.45 + half-diagonal + margin (at x = 5).
        let expect = 0.025 + 0.45 + 0.05 * std::f64::consts::FRAC_1_SQRT_2 + map.band.margin;
        assert!(bottom.residual(Vec2::new(5.0, expect + 0.005)) < 0.0);
        assert!(bottom.residual(Vec2::new(5.0, expect - 0.005)) > 0.0);
        // The top wall (y = 2, 1.075 m away) is second, not the bottom wall again.
        assert!(cs[1].plane.h.y > 0.99);
        // Relaxation: already at y = 0.3, the plane passes through C.
        let close = Vec2::new(5.0, 0.3);
        let cs = wall_constraints(&map, &sel, close, close, &mut scratch);
        assert!(cs[0].plane.residual(close).abs() < 1e-9);
    }

    /// Regression: the planes stood at the contact-free distance itself, so the
    /// QP's infeasibility near a wall (a plane through C once inside) left the braking
    /// fallback no room before contact. Now they stand 5 cm further out, and C inside that
    /// margin — e.g. after the executed arc overshot the predicted one while still moving
    /// towards the wall — may be planned a little closer to stop (a plane through C would
    /// forbid that), but never into contact.
    #[test]
    fn inside_the_margin_the_plane_leaves_room_to_stop_but_not_to_touch() {
        let (map, sel) = room(4.0, 3);
        let hd = 0.05 * std::f64::consts::FRAC_1_SQRT_2;
        let floor = 0.025 + 0.45 + hd; // y of the contact-free boundary above the bottom wall
        let mut scratch = Vec::new();
        let bottom = |c_now: Vec2, c_i: Vec2, scratch: &mut Vec<Vec2>| {
            let cs = wall_constraints(&map, &sel, c_i, c_now, scratch);
            cs.into_iter()
                .find(|k| k.plane.h.y < -0.99)
                .expect("a plane for the bottom wall")
                .plane
        };
        // 2 cm inside the margin (y = floor + 0.03), predicted 1 cm further down.
        let c_now = Vec2::new(5.0, floor + 0.03);
        let plane = bottom(c_now, c_now - Vec2::new(0.0, 0.01), &mut scratch);
        // A plane through C (`min(d_target, d_now)`, the rule of the band's place before)
        // would forbid 1 cm further down: the QP had no way to stop.
        assert!(
            plane.residual(Vec2::new(5.0, floor + 0.02)) <= 0.0,
            "{plane:?}"
        );
        // Room to stop ends at the contact-free boundary.
        assert!(plane.residual(Vec2::new(5.0, floor + 0.001)) <= 0.0);
        assert!(plane.residual(Vec2::new(5.0, floor - 0.001)) > 0.0);
        // Whatever C's distance above the floor, no plane admits a contact (clearance < 0.45).
        for k in 0..60 {
            let c_now = Vec2::new(5.0, floor + 0.005 * k as f64);
            let plane = bottom(c_now, c_now, &mut scratch);
            let touching = Vec2::new(5.0, 0.45 - 1e-6);
            assert!(plane.residual(touching) > 0.0, "{c_now:?}: {plane:?}");
            // And far from the wall the 5 cm margin holds: nothing within floor + 0.05 (the
            // former planes stood at the floor itself, so a brake's coast began at contact).
            if c_now.y > floor + 0.1 {
                let in_margin = Vec2::new(5.0, floor + 0.05 - 0.001);
                assert!(plane.residual(in_margin) > 0.0, "{c_now:?}: {plane:?}");
            }
        }
    }

    /// Regression (soft walls): a prediction that runs through the wall (the measured
    /// velocity held over the horizon after a brake) gave planes facing the far side, which
    /// no motion of the chair can meet. Every plane keeps C now admissible, and the nearest
    /// one keeps the wall out.
    #[test]
    fn a_prediction_through_the_wall_keeps_the_chair_side() {
        let (map, sel) = room(4.0, 3);
        let c_now = Vec2::new(5.0, 0.6);
        let mut scratch = Vec::new();
        let mut planes = 0;
        for k in 0..12 {
            let c_i = Vec2::new(5.0, 0.6 - 0.1 * k as f64); // down to y = −0.5
            let cs = wall_constraints(&map, &sel, c_i, c_now, &mut scratch);
            for pc in &cs {
                planes += 1;
                assert!(pc.plane.residual(c_now) <= 1e-9, "{c_i:?}: {pc:?}");
            }
            let wall = Vec2::new(5.0, 0.0);
            assert!(cs[0].plane.residual(wall) > 0.0, "{c_i:?}: {:?}", cs[0]);
        }
        assert!(planes >= 12);
    }

    #[test]
    fn relaxed_distance_cases() {
        let (floor, target) = (0.485, 0.535);
        let approach = WallBand::default().approach;
        assert_eq!(relaxed_distance(1.0, floor, target, approach), target);
        // Just outside the target: may come `approach` closer than now, capped at target.
        assert!((relaxed_distance(0.56, floor, target, approach) - 0.51).abs() < 1e-12);
        // Inside the band: never below the floor.
        assert_eq!(relaxed_distance(0.50, floor, target, approach), floor);
        // Below the floor (pushed there): not closer than now.
        assert_eq!(relaxed_distance(0.40, floor, target, approach), 0.40);
        // The parameter is used: inside the band a smaller approach keeps C nearer to now.
        assert!((relaxed_distance(0.54, floor, target, 0.01) - 0.53).abs() < 1e-12);
        assert!((relaxed_distance(0.54, floor, target, approach) - 0.49).abs() < 1e-12);
    }
}
