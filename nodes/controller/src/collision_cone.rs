//! Velocity obstacles (thesis 5.1): tangent points, the collision-cone test and the
//! half-plane through the relative velocity's hit on the enlarged virtual box.

use folla_types::Vec2;

fn cross(a: Vec2, b: Vec2) -> f64 {
    a.x * b.y - a.y * b.x
}

/// The two points Q₁, Q₂ where the lines from `p` touch the circle (`center`, `radius`)
/// (Figure 5.2). `None` when `p` lies inside or on the circle. Q₁ is on the left of the line
/// from `p` to the centre, Q₂ on the right.
pub fn tangent_points(p: Vec2, center: Vec2, radius: f64) -> Option<(Vec2, Vec2)> {
    let d = p - center;
    let dist = d.norm();
    if dist.is_nan() || dist <= radius || radius < 0.0 {
        return None;
    }
    // Angle at the centre between C→p and C→Q: cos γ = r / dist.
    let gamma = (radius / dist).acos();
    let phi = d.y.atan2(d.x);
    let q_left = center + Vec2::new((phi - gamma).cos(), (phi - gamma).sin()) * radius;
    let q_right = center + Vec2::new((phi + gamma).cos(), (phi + gamma).sin()) * radius;
    // Order them: Q₁ to the left of the line p → centre.
    let to_c = center - p;
    if cross(to_c, q_left - p) >= 0.0 {
        Some((q_left, q_right))
    } else {
        Some((q_right, q_left))
    }
}

/// Result of the collision-cone test (eq. 5.3–5.7).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ConeTest {
    /// `p` lies inside the (enlarged) virtual box: no tangents exist.
    Inside,
    /// The relative velocity lies strictly inside the cone: `α₁ > 0` and `α₂ > 0`.
    Colliding { alpha: [f64; 2] },
    /// The relative velocity points outside the cone (or is zero).
    Free { alpha: [f64; 2] },
}

/// Collision-cone test of relative velocity `v_rel` (eq. 5.4) from `p` against the circle:
/// `ν₁ = Q₁ − P_r`, `ν₂ = Q₂ − P_r` (eq. 5.3), `α₁₂ = V₁₂⁻¹ ν_R` (eq. 5.7).
#[allow(non_snake_case)]
pub fn collision_cone_test(p: Vec2, v_rel: Vec2, center: Vec2, radius: f64) -> ConeTest {
    let Some((q1, q2)) = tangent_points(p, center, radius) else {
        return ConeTest::Inside;
    };
    let nu1 = q1 - p; // eq. 5.3
    let nu2 = q2 - p;
    let det = cross(nu1, nu2); // det V₁₂, V₁₂ = [ν₁ ν₂] (eq. 5.6)
    if det.abs() < 1e-12 {
        // Degenerate cone (p on the circle or the circle a point): nothing to test.
        return ConeTest::Free { alpha: [0.0, 0.0] };
    }
    // eq. 5.7 by Cramer's rule
    let alpha = [cross(v_rel, nu2) / det, cross(nu1, v_rel) / det];
    if alpha[0] > 0.0 && alpha[1] > 0.0 {
        ConeTest::Colliding { alpha }
    } else {
        ConeTest::Free { alpha }
    }
}

/// Intersections of the line `p + s d` with the circle (eq. 5.8), ordered by `s` (nearest to
/// `p` along `d` first). `None` when the line misses the circle or `d` is zero.
pub fn line_circle_intersections(
    p: Vec2,
    d: Vec2,
    center: Vec2,
    radius: f64,
) -> Option<(Vec2, Vec2)> {
    let a = d.norm_squared();
    if a.is_nan() || a <= 0.0 {
        return None;
    }
    let f = p - center;
    let b = 2.0 * f.dot(&d);
    let c = f.norm_squared() - radius * radius;
    let disc = b * b - 4.0 * a * c;
    if disc < 0.0 {
        return None;
    }
    let sq = disc.sqrt();
    let s1 = (-b - sq) / (2.0 * a);
    let s2 = (-b + sq) / (2.0 * a);
    Some((p + d * s1, p + d * s2))
}

/// Of two points, the one closer to `p` (*findClosestPoint*).
pub fn closest_point(candidates: (Vec2, Vec2), p: Vec2) -> Vec2 {
    if (candidates.0 - p).norm_squared() <= (candidates.1 - p).norm_squared() {
        candidates.0
    } else {
        candidates.1
    }
}

/// A half-plane `h · x ≤ l` (eq. 5.9).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HalfPlane {
    pub h: Vec2,
    pub l: f64,
}

impl HalfPlane {
    /// `h · x − l`; ≤ 0 inside the admissible half.
    pub fn residual(&self, x: Vec2) -> f64 {
        self.h.dot(&x) - self.l
    }
}

/// *constraintCoefficients* (eq. 5.10) oriented as eq. 5.55–5.56 ask: the line through the
/// hit point P₁ perpendicular to P₁ − P_ped, with the pedestrian on the forbidden side.
/// 5.10 gives `h = P₁ − P_ped`, `l = h·P₁`, for which the pedestrian satisfies `h·x_ped < l`;
/// so the signs are always inverted (eq. 5.56): `−h·x ≤ −h·P₁`. `h` is normalised here, so
/// that `l` is in metres and Δl = Δl_sl (eq. 5.80 with |h| = 1).
pub fn constraint_coefficients(p1: Vec2, p_ped: Vec2) -> Option<HalfPlane> {
    let n = p1 - p_ped;
    let len = n.norm();
    if len.is_nan() || len <= 1e-12 {
        return None;
    }
    let n = n / len;
    Some(HalfPlane {
        h: -n,
        l: -n.dot(&p1),
    })
}

/// *constraintComp* (Algorithm 3): intersect the relative-velocity line from `p` with the
/// enlarged virtual box, take the nearest hit P₁ and build the half-plane there. Returns the
/// half-plane and P₁.
pub fn velocity_obstacle_constraint(
    p: Vec2,
    v_rel: Vec2,
    center: Vec2,
    radius: f64,
) -> Option<(HalfPlane, Vec2)> {
    let hits = line_circle_intersections(p, v_rel, center, radius)?;
    let p1 = closest_point(hits, p);
    constraint_coefficients(p1, center).map(|hp| (hp, p1))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: Vec2, b: Vec2) -> bool {
        (a - b).norm() < 1e-9
    }

    #[test]
    fn tangent_points_hand_case() {
        // p = (0,0), circle at (2,0), r = 1: sin β = 1/2, β = 30°, tangent length √3;
        // Q = (√3 cos 30°, ±√3 sin 30°) = (1.5, ±√3/2).
        let (q1, q2) = tangent_points(Vec2::zeros(), Vec2::new(2.0, 0.0), 1.0).unwrap();
        let h = 3f64.sqrt() / 2.0;
        assert!(close(q1, Vec2::new(1.5, h)), "{q1:?}");
        assert!(close(q2, Vec2::new(1.5, -h)), "{q2:?}");
        // Each tangent is perpendicular to its radius.
        for q in [q1, q2] {
            assert!((q - Vec2::new(2.0, 0.0)).dot(&q).abs() < 1e-9);
        }
        assert!(tangent_points(Vec2::new(2.5, 0.0), Vec2::new(2.0, 0.0), 1.0).is_none());
    }

    #[test]
    fn collision_cone_hand_cases() {
        let c = Vec2::new(2.0, 0.0);
        // Straight at the centre: α₁ = α₂ by symmetry, both positive.
        match collision_cone_test(Vec2::zeros(), Vec2::new(1.0, 0.0), c, 1.0) {
            ConeTest::Colliding { alpha } => {
                assert!((alpha[0] - alpha[1]).abs() < 1e-9);
                // ν₁ + ν₂ = (3, 0), so α = 1/3 each.
                assert!((alpha[0] - 1.0 / 3.0).abs() < 1e-9);
            }
            other => panic!("{other:?}"),
        }
        // 45° up: outside the ±30° cone.
        assert!(matches!(
            collision_cone_test(Vec2::zeros(), Vec2::new(1.0, 1.0), c, 1.0),
            ConeTest::Free { .. }
        ));
        // 20° up: inside.
        let a = 20f64.to_radians();
        assert!(matches!(
            collision_cone_test(Vec2::zeros(), Vec2::new(a.cos(), a.sin()), c, 1.0),
            ConeTest::Colliding { .. }
        ));
        // Moving away: outside.
        assert!(matches!(
            collision_cone_test(Vec2::zeros(), Vec2::new(-1.0, 0.0), c, 1.0),
            ConeTest::Free { .. }
        ));
        assert_eq!(
            collision_cone_test(Vec2::new(1.5, 0.0), Vec2::new(1.0, 0.0), c, 1.0),
            ConeTest::Inside
        );
    }

    #[test]
    fn line_circle_hand_case_and_constraint() {
        // Line y = 0.5 from (0, 0.5) along +x hits the unit circle at (2,0) at x = 2 ± √0.75.
        let hits = line_circle_intersections(
            Vec2::new(0.0, 0.5),
            Vec2::new(1.0, 0.0),
            Vec2::new(2.0, 0.0),
            1.0,
        )
        .unwrap();
        let s = 0.75f64.sqrt();
        assert!(close(hits.0, Vec2::new(2.0 - s, 0.5)));
        assert!(close(hits.1, Vec2::new(2.0 + s, 0.5)));
        let (hp, p1) = velocity_obstacle_constraint(
            Vec2::new(0.0, 0.5),
            Vec2::new(1.0, 0.0),
            Vec2::new(2.0, 0.0),
            1.0,
        )
        .unwrap();
        assert!(close(p1, hits.0));
        // Robot side admissible, pedestrian forbidden, P₁ on the line (eq. 5.55–5.56).
        assert!(hp.residual(Vec2::new(0.0, 0.5)) < 0.0);
        assert!(hp.residual(Vec2::new(2.0, 0.0)) > 0.0);
        assert!(hp.residual(p1).abs() < 1e-12);
        // The line is tangent to the circle at P₁: every point of the circle is forbidden or
        // on the line.
        for k in 0..64 {
            let a = k as f64 * std::f64::consts::TAU / 64.0;
            let q = Vec2::new(2.0 + a.cos(), a.sin());
            assert!(hp.residual(q) > -1e-9);
        }
        assert!(line_circle_intersections(
            Vec2::new(0.0, 1.5),
            Vec2::new(1.0, 0.0),
            Vec2::new(2.0, 0.0),
            1.0
        )
        .is_none());
    }
}
