//! The personal-space function (thesis 4.2.3, eq. 4.16–4.18) and the safety distance Δl_sl of
//! Algorithm 1.

use crate::collision_cone::{closest_point, line_circle_intersections};
use folla_types::Vec2;

/// A pedestrian's personal space: a half ellipse in front (semi-axes σ_x across, σ_y along
/// the motion) and a half circle of radius σ_x behind (eq. 4.18).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PersonalSpace {
    /// Pedestrian centre, m.
    pub center: Vec2,
    /// Unit direction of the pedestrian's motion; `None` for a standing pedestrian (a circle).
    pub forward: Option<Vec2>,
    /// σ_x, m (eq. 4.16).
    pub sigma_x: f64,
    /// σ_y, m (eq. 4.17); equal to σ_x for a standing pedestrian.
    pub sigma_y: f64,
}

/// Speeds below this count as standing, m/s.
const STANDING_SPEED: f64 = 1e-3;

impl PersonalSpace {
    /// `σ_x = gain · |v_rel|` (eq. 4.16, gain 3), floored; `σ_y = ratio σ_x` in front (eq.
    /// 4.17, ratio 1.5). A standing pedestrian's space is the circle σ_x (4.2.3).
    ///
    /// Deviation from the thesis: σ_x is floored at `floor` (docs/thesis.md, "Personal
    /// space"), so that the space does not vanish at zero relative speed.
    pub fn new(
        center: Vec2,
        v_ped: Vec2,
        v_rel: Vec2,
        gain: f64,
        front_ratio: f64,
        floor: f64,
    ) -> Self {
        let sigma_x = (gain * v_rel.norm()).max(floor); // eq. 4.16
        let speed = v_ped.norm();
        if speed > STANDING_SPEED {
            Self {
                center,
                forward: Some(v_ped / speed),
                sigma_x,
                sigma_y: front_ratio * sigma_x, // eq. 4.17
            }
        } else {
            Self {
                center,
                forward: None,
                sigma_x,
                sigma_y: sigma_x,
            }
        }
    }

    /// Intersections of the line `p + s d` with the circle part and with the ellipse part
    /// (each may miss), before selecting the valid ones (*findIntersection* on the PSf).
    pub fn raw_intersections(&self, p: Vec2, d: Vec2) -> [Option<(Vec2, Vec2)>; 2] {
        let circle = line_circle_intersections(p, d, self.center, self.sigma_x);
        let ellipse = match self.forward {
            None => circle,
            Some(f) => {
                // Ellipse frame: x across the motion (σ_x), y along it (σ_y).
                let lat = Vec2::new(f.y, -f.x);
                let to_local =
                    |v: Vec2| Vec2::new(v.dot(&lat) / self.sigma_x, v.dot(&f) / self.sigma_y);
                let pl = to_local(p - self.center);
                let dl = to_local(d);
                line_circle_intersections(pl, dl, Vec2::zeros(), 1.0).map(|(a, b)| {
                    let back = |q: Vec2| {
                        self.center + lat * (q.x * self.sigma_x) + f * (q.y * self.sigma_y)
                    };
                    (back(a), back(b))
                })
            }
        };
        [circle, ellipse]
    }

    /// Is `q` in front of the pedestrian (0 ≤ α ≤ π in eq. 4.18)?
    fn in_front(&self, q: Vec2) -> bool {
        self.forward
            .is_some_and(|f| (q - self.center).dot(&f) >= 0.0)
    }

    /// *getIntersectionsPsf*: of the four candidate points, keep the ellipse hits in front and
    /// the circle hits behind (eq. 4.18). For a line through the centre exactly two remain.
    pub fn intersections(&self, p: Vec2, d: Vec2) -> Vec<Vec2> {
        let [circle, ellipse] = self.raw_intersections(p, d);
        let mut out = Vec::with_capacity(2);
        if let Some((a, b)) = ellipse {
            for q in [a, b] {
                if self.forward.is_none() || self.in_front(q) {
                    out.push(q);
                }
            }
        }
        if self.forward.is_some() {
            if let Some((a, b)) = circle {
                for q in [a, b] {
                    if !self.in_front(q) {
                        out.push(q);
                    }
                }
            }
        }
        out
    }

    /// Distance from the centre to the boundary along the unit direction `u`.
    pub fn radius_along(&self, u: Vec2) -> f64 {
        match self.forward {
            Some(f) if u.dot(&f) >= 0.0 => {
                let lat = Vec2::new(f.y, -f.x);
                let (a, b) = (u.dot(&lat) / self.sigma_x, u.dot(&f) / self.sigma_y);
                1.0 / (a * a + b * b).sqrt()
            }
            _ => self.sigma_x,
        }
    }
}

/// *safetyDistance* (Algorithm 1): along the line l₂ from the pedestrian centre through P₁
/// (the hit on the enlarged virtual box), the distance between the hit P₂ on the pedestrian's
/// own (reduced) virtual box and the hit P₃ on its personal space, both the ones nearer the
/// robot at `p_r`. Zero when the personal space lies inside the body circle.
pub fn safety_distance(p1: Vec2, ped_radius: f64, space: &PersonalSpace, p_r: Vec2) -> f64 {
    let d = p1 - space.center; // l₂ = lineParameters(P₁, P_ped)
    if d.norm().is_nan() || d.norm() <= 1e-12 {
        return 0.0;
    }
    let Some(p2_pair) = line_circle_intersections(space.center, d, space.center, ped_radius) else {
        return 0.0;
    };
    let p2 = closest_point(p2_pair, p_r);
    let hits = space.intersections(space.center, d);
    let Some(p3) = hits.iter().copied().min_by(|a, b| {
        (a - p_r)
            .norm_squared()
            .total_cmp(&(b - p_r).norm_squared())
    }) else {
        return 0.0;
    };
    // Both points lie on the same ray from the centre: the margin only counts outward.
    let outward = (p3 - space.center).norm() - (p2 - space.center).norm();
    if outward > 0.0 {
        (p3 - p2).norm()
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: Vec2, b: Vec2) -> bool {
        (a - b).norm() < 1e-9
    }

    #[test]
    fn two_part_function_hand_case() {
        // Pedestrian at the origin walking along +y; relative speed 1 m/s ⇒ σ_x = 3, σ_y = 4.5
        // (Figure 4.10).
        let ps = PersonalSpace::new(
            Vec2::zeros(),
            Vec2::new(0.0, 1.0),
            Vec2::new(0.0, 1.0),
            3.0,
            1.5,
            0.45,
        );
        assert_eq!((ps.sigma_x, ps.sigma_y), (3.0, 4.5));
        // The y axis: ellipse in front at (0, 4.5), circle behind at (0, −3).
        let hits = ps.intersections(Vec2::new(0.0, -10.0), Vec2::new(0.0, 1.0));
        assert_eq!(hits.len(), 2);
        assert!(hits.iter().any(|&q| close(q, Vec2::new(0.0, 4.5))));
        assert!(hits.iter().any(|&q| close(q, Vec2::new(0.0, -3.0))));
        // The raw ellipse also hits (0, −4.5) behind and the circle (0, 3) in front; both are
        // discarded.
        let [c, e] = ps.raw_intersections(Vec2::new(0.0, -10.0), Vec2::new(0.0, 1.0));
        assert!(c.is_some() && e.is_some());
        // The x axis (α = 0) belongs to both halves: every hit is at distance σ_x = 3.
        for q in ps.intersections(Vec2::new(-10.0, 0.0), Vec2::new(1.0, 0.0)) {
            assert!((q.norm() - 3.0).abs() < 1e-9);
        }
        // 45° in front: 1/r² = (cos²/9 + sin²/20.25) ⇒ r = 1/√(0.5/9 + 0.5/20.25).
        let u = Vec2::new(1.0, 1.0).normalize();
        let r = 1.0 / (0.5 / 9.0 + 0.5 / 20.25f64).sqrt();
        assert!((ps.radius_along(u) - r).abs() < 1e-9);
        let hits = ps.intersections(Vec2::zeros(), u);
        assert!(hits.iter().any(|&q| close(q, u * r)), "{hits:?}");
    }

    #[test]
    fn standing_pedestrian_floor() {
        let ps = PersonalSpace::new(
            Vec2::new(1.0, 1.0),
            Vec2::zeros(),
            Vec2::zeros(),
            3.0,
            1.5,
            0.45,
        );
        assert_eq!(ps.forward, None);
        assert_eq!((ps.sigma_x, ps.sigma_y), (0.45, 0.45));
    }

    #[test]
    fn safety_distance_hand_cases() {
        // Pedestrian at origin, radius 0.3, walking +y at relative speed 0.2 ⇒ σ_x = 0.6,
        // σ_y = 0.9. Robot in front on +y: Δl_sl = 0.9 − 0.3 = 0.6.
        let ps = PersonalSpace::new(
            Vec2::zeros(),
            Vec2::new(0.0, 0.2),
            Vec2::new(0.0, -0.2),
            3.0,
            1.5,
            0.45,
        );
        let p_r = Vec2::new(0.0, 3.0);
        let p1 = Vec2::new(0.0, 0.75);
        assert!((safety_distance(p1, 0.3, &ps, p_r) - 0.6).abs() < 1e-9);
        // Robot behind on −y: circle σ_x = 0.6 ⇒ Δl_sl = 0.3.
        let d = safety_distance(Vec2::new(0.0, -0.75), 0.3, &ps, Vec2::new(0.0, -3.0));
        assert!((d - 0.3).abs() < 1e-9, "{d}");
        // Robot to the side (+x): σ_x ⇒ 0.3.
        let d = safety_distance(Vec2::new(0.75, 0.0), 0.3, &ps, Vec2::new(3.0, 0.0));
        assert!((d - 0.3).abs() < 1e-9, "{d}");
        // Personal space inside the body: no margin.
        let tiny = PersonalSpace::new(Vec2::zeros(), Vec2::zeros(), Vec2::zeros(), 3.0, 1.5, 0.1);
        assert_eq!(
            safety_distance(Vec2::new(0.75, 0.0), 0.3, &tiny, Vec2::new(3.0, 0.0)),
            0.0
        );
    }
}
