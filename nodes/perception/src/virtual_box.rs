//! A pedestrian's virtual box (thesis 4.2.2): the minimum enclosing circle of the cluster's
//! points (Welzl, "Smallest enclosing disks (balls and ellipsoids)", 1991, in its iterative
//! randomised-incremental form), never smaller than the body radius.

use folla_types::Vec2;

/// A circle in the plane.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Circle {
    /// Centre, m.
    pub center: Vec2,
    /// Radius, m.
    pub radius: f64,
}

impl Circle {
    pub fn new(center: Vec2, radius: f64) -> Self {
        Self { center, radius }
    }

    /// `p` inside or on the circle, with a 1e-9 m tolerance for rounding.
    pub fn contains(&self, p: Vec2) -> bool {
        let r = self.radius + CONTAINS_TOLERANCE;
        (p - self.center).norm_squared() <= r * r
    }
}

/// Absolute tolerance of [`Circle::contains`], m.
pub const CONTAINS_TOLERANCE: f64 = 1e-9;

/// The minimum enclosing circle and the points on its boundary that fix it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EnclosingCircle {
    pub circle: Circle,
    /// 1, 2 or 3 support points (a diameter's ends, or a triangle's corners).
    pub support: Support,
}

/// What fixes a minimum enclosing circle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Support {
    One(Vec2),
    Two(Vec2, Vec2),
    Three(Vec2, Vec2, Vec2),
}

/// Minimum enclosing circle of `points` (finite), `None` when empty.
///
/// Welzl's algorithm, iterative form (as in de Berg et al., *Computational Geometry*, 4.7):
/// expected O(n) after a random permutation. The permutation is a Fisher–Yates shuffle driven
/// by SplitMix64 with a fixed seed, so the result is deterministic for given input.
pub fn min_enclosing_circle(points: &[Vec2]) -> Option<EnclosingCircle> {
    let mut pts = points.to_vec();
    min_enclosing_circle_reordering(&mut pts)
}

/// [`min_enclosing_circle`] without the copy: shuffles `points` in place (same result).
pub fn min_enclosing_circle_reordering(points: &mut [Vec2]) -> Option<EnclosingCircle> {
    shuffle(points);
    min_enclosing_circle_in_order(points)
}

/// Same as [`min_enclosing_circle`] without the shuffle: points are inserted in the given
/// order (worst case O(n³) on adversarial orders; callers with scratch space shuffle first).
fn min_enclosing_circle_in_order(p: &[Vec2]) -> Option<EnclosingCircle> {
    let first = *p.first()?;
    let mut mec = EnclosingCircle {
        circle: Circle::new(first, 0.0),
        support: Support::One(first),
    };
    for i in 1..p.len() {
        if mec.circle.contains(p[i]) {
            continue;
        }
        // p[i] is on the boundary of the circle of p[..=i].
        mec = EnclosingCircle {
            circle: Circle::new(p[i], 0.0),
            support: Support::One(p[i]),
        };
        for j in 0..i {
            if mec.circle.contains(p[j]) {
                continue;
            }
            // p[i] and p[j] are on the boundary.
            mec = diameter(p[i], p[j]);
            for k in 0..j {
                if !mec.circle.contains(p[k]) {
                    mec = circumcircle(p[i], p[j], p[k]);
                }
            }
        }
    }
    Some(mec)
}

fn diameter(a: Vec2, b: Vec2) -> EnclosingCircle {
    EnclosingCircle {
        circle: Circle::new((a + b) * 0.5, (a - b).norm() * 0.5),
        support: Support::Two(a, b),
    }
}

/// Circle through three points; for (nearly) collinear ones, the circle on the farthest pair.
fn circumcircle(a: Vec2, b: Vec2, c: Vec2) -> EnclosingCircle {
    let (ab, ac) = (b - a, c - a);
    let d = 2.0 * (ab.x * ac.y - ab.y * ac.x);
    let scale = ab.norm_squared().max(ac.norm_squared());
    if d.abs() <= 1e-12 * scale {
        let pairs = [(a, b), (a, c), (b, c)];
        let (p, q) = pairs
            .into_iter()
            .max_by(|x, y| {
                (x.0 - x.1)
                    .norm_squared()
                    .total_cmp(&(y.0 - y.1).norm_squared())
            })
            .unwrap_or((a, b));
        return diameter(p, q);
    }
    let (b2, c2) = (ab.norm_squared(), ac.norm_squared());
    let u = Vec2::new(ac.y * b2 - ab.y * c2, ab.x * c2 - ac.x * b2) / d;
    EnclosingCircle {
        circle: Circle::new(a + u, u.norm()),
        support: Support::Three(a, b, c),
    }
}

/// Deterministic Fisher–Yates shuffle (SplitMix64, fixed seed).
fn shuffle(p: &mut [Vec2]) {
    let mut state: u64 = 0x9E37_79B9_7F4A_7C15;
    for i in (1..p.len()).rev() {
        state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        let j = (z % (i as u64 + 1)) as usize;
        p.swap(i, j);
    }
}

/// A pedestrian's virtual box.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VirtualBox {
    /// The box: centre and radius, m; radius ≥ the body radius.
    pub circle: Circle,
    /// The minimum enclosing circle of the points (thesis 4.2.2 as written).
    pub enclosing: Circle,
    /// How far the centre was moved away from the viewpoint, m (0 when the enclosing circle
    /// was already at least the body's size).
    pub push: f64,
}

/// The virtual box of one cluster seen from `viewpoint` (the sensor position, or the mean of
/// the sensors that saw the cluster): the minimum enclosing circle of `points`, enlarged to
/// `body_radius` when smaller.
///
/// Deviation from the thesis: the thesis takes the enclosing circle as is. A person seen from
/// one side shows only the arc facing the sensor, whose enclosing circle has the chord as
/// diameter and sits in front of the body. When that circle is smaller than the body, the box
/// gets the body radius `b` and its centre moves away from the viewpoint along the chord's
/// normal (the direction viewpoint → centre when three points fix the circle) by
/// `sqrt(b² − r²)`: the circle of radius `b` through the chord's ends, so the visible arc lies
/// on the body's surface and the centre is where the person's centre is. The move is clamped
/// so that no point of the cluster lies farther than `tolerance` (m, lidar noise) outside the
/// box. The centre is then refined by a least-squares fit of the body circle to the points
/// ([`fit_circle_fixed_radius`], kept when it stays behind the arc and within half a body
/// radius of the pushed centre): when an occluder hides one end of the arc the chord is no
/// longer the silhouette, the fit still is. Finally the radius grows, if needed, so that no
/// point lies farther than `tolerance` outside (with `tolerance = 0` the box contains every
/// point).
pub fn virtual_box(
    points: &[Vec2],
    viewpoint: Vec2,
    body_radius: f64,
    tolerance: f64,
) -> Option<VirtualBox> {
    let mec = min_enclosing_circle(points)?;
    Some(enlarge_to_body(
        &mec,
        points,
        viewpoint,
        body_radius,
        tolerance,
    ))
}

/// The enlargement step of [`virtual_box`], for a known enclosing circle of `points`.
pub fn enlarge_to_body(
    mec: &EnclosingCircle,
    points: &[Vec2],
    viewpoint: Vec2,
    body_radius: f64,
    tolerance: f64,
) -> VirtualBox {
    let c = mec.circle;
    if c.radius >= body_radius {
        return VirtualBox {
            circle: c,
            enclosing: c,
            push: 0.0,
        };
    }
    let away = c.center - viewpoint;
    let mut dir = match mec.support {
        Support::Two(a, b) => {
            let t = b - a;
            Vec2::new(-t.y, t.x)
        }
        Support::One(_) | Support::Three(..) => away,
    };
    if dir.dot(&away) < 0.0 {
        dir = -dir;
    }
    let norm = dir.norm();
    if norm.is_nan() || norm <= 1e-12 {
        // Viewpoint at the centre and a single point: no side to push to.
        return VirtualBox {
            circle: Circle::new(c.center, body_radius),
            enclosing: c,
            push: 0.0,
        };
    }
    let n = dir / norm;
    let want = (body_radius * body_radius - c.radius * c.radius).sqrt();
    // Largest t with |p − (c + t n)| ≤ b + tol for every p: t ≤ q·n + sqrt((b + tol)² − |q × n|²).
    let mut t_max = want;
    for p in points {
        let q = p - c.center;
        let along = q.dot(&n);
        let across2 = (q.norm_squared() - along * along).max(0.0);
        let reach = body_radius + tolerance;
        let room = (reach * reach - across2).max(0.0).sqrt();
        t_max = t_max.min(along + room);
    }
    let push = t_max.clamp(0.0, want);
    let pushed = c.center + n * push;
    // Refine: the body circle that best fits the visible arc (robust to an arc end cut off by
    // an occluder, where the chord is no longer the silhouette's). Kept only when it stays on
    // the far side and near the pushed centre; the radius then grows, if needed, so that no
    // point is farther than `tolerance` outside.
    let center = fit_circle_fixed_radius(points, pushed, body_radius, FIT_ITERATIONS)
        .filter(|f| (f - pushed).norm() <= 0.5 * body_radius && (f - c.center).dot(&n) >= 0.0)
        .unwrap_or(pushed);
    let reach = points
        .iter()
        .map(|p| (p - center).norm() - tolerance)
        .fold(body_radius, f64::max);
    VirtualBox {
        circle: Circle::new(center, reach),
        enclosing: c,
        push: (center - c.center).norm(),
    }
}

/// Gauss–Newton iterations of [`fit_circle_fixed_radius`] in [`enlarge_to_body`].
const FIT_ITERATIONS: usize = 2;

/// Centre `c` of the circle of radius `r` closest to `points` in least squares,
/// `min Σ (|p − c| − r)²`, by Gauss–Newton from `start`. `None` if the normal equations are
/// singular (fewer than 2 distinct directions) or the result is not finite.
pub fn fit_circle_fixed_radius(
    points: &[Vec2],
    start: Vec2,
    r: f64,
    iterations: usize,
) -> Option<Vec2> {
    let mut c = start;
    for _ in 0..iterations {
        // Residual e = |p − c| − r, Jacobian ∂e/∂c = −u with u = (p − c)/|p − c|.
        let (mut a11, mut a12, mut a22, mut b1, mut b2) = (0.0, 0.0, 0.0, 0.0, 0.0);
        for p in points {
            let d = p - c;
            let len = d.norm();
            if len < 1e-9 {
                continue;
            }
            let u = d / len;
            let e = len - r;
            a11 += u.x * u.x;
            a12 += u.x * u.y;
            a22 += u.y * u.y;
            // −Jᵀe = u e
            b1 += u.x * e;
            b2 += u.y * e;
        }
        let det = a11 * a22 - a12 * a12;
        if det.is_nan() || det.abs() <= 1e-12 {
            return None;
        }
        let step = Vec2::new((a22 * b1 - a12 * b2) / det, (a11 * b2 - a12 * b1) / det);
        c += step;
        if step.norm() < 1e-6 {
            break;
        }
    }
    (c.x.is_finite() && c.y.is_finite()).then_some(c)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// The smallest of all circles on 2 or 3 of the points that contain every point.
    fn brute_force(points: &[Vec2]) -> f64 {
        let n = points.len();
        if n == 1 {
            return 0.0;
        }
        let mut best = f64::INFINITY;
        let all = |c: &Circle| {
            points
                .iter()
                .all(|&p| (p - c.center).norm() <= c.radius + 1e-7)
        };
        for i in 0..n {
            for j in i + 1..n {
                let c = diameter(points[i], points[j]).circle;
                if c.radius < best && all(&c) {
                    best = c.radius;
                }
                for k in j + 1..n {
                    let c = circumcircle(points[i], points[j], points[k]).circle;
                    if c.radius < best && all(&c) {
                        best = c.radius;
                    }
                }
            }
        }
        best
    }

    #[test]
    fn matches_brute_force_on_random_sets() {
        let mut rng = ChaCha8Rng::seed_from_u64(42);
        for trial in 0..300 {
            let n = rng.gen_range(1..25);
            let pts: Vec<Vec2> = (0..n)
                .map(|_| Vec2::new(rng.gen_range(-2.0..2.0), rng.gen_range(-2.0..2.0)))
                .collect();
            let mec = min_enclosing_circle(&pts).unwrap();
            assert!(
                pts.iter().all(|&p| mec.circle.contains(p)),
                "trial {trial}: a point outside"
            );
            let want = brute_force(&pts);
            assert!(
                (mec.circle.radius - want).abs() < 1e-7,
                "trial {trial}: {} vs brute force {want}",
                mec.circle.radius
            );
        }
    }

    #[test]
    fn matches_brute_force_on_arcs_and_duplicates() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        for trial in 0..100 {
            // Lidar-like: points on an arc of a circle, with noise, some repeated.
            let c = Vec2::new(rng.gen_range(-5.0..5.0), rng.gen_range(-5.0..5.0));
            let a0 = rng.gen_range(0.0..6.0);
            let span = rng.gen_range(0.1..3.0);
            let mut pts: Vec<Vec2> = (0..20)
                .map(|i| {
                    let a = a0 + span * i as f64 / 19.0;
                    c + (0.3 + rng.gen_range(-0.02..0.02)) * Vec2::new(a.cos(), a.sin())
                })
                .collect();
            pts.push(pts[3]);
            pts.push(pts[7]);
            let mec = min_enclosing_circle(&pts).unwrap();
            assert!(
                (mec.circle.radius - brute_force(&pts)).abs() < 1e-7,
                "trial {trial}"
            );
        }
    }

    #[test]
    fn small_sets_and_collinear_points() {
        let a = Vec2::new(1.0, 1.0);
        let one = min_enclosing_circle(&[a]).unwrap();
        assert_eq!(one.circle, Circle::new(a, 0.0));
        let two = min_enclosing_circle(&[a, Vec2::new(3.0, 1.0)]).unwrap();
        assert!((two.circle.center - Vec2::new(2.0, 1.0)).norm() < 1e-12);
        assert!((two.circle.radius - 1.0).abs() < 1e-12);
        // Equilateral triangle of side 1: circumradius 1/√3.
        let tri = [
            Vec2::new(0.0, 0.0),
            Vec2::new(1.0, 0.0),
            Vec2::new(0.5, 3f64.sqrt() / 2.0),
        ];
        let m = min_enclosing_circle(&tri).unwrap();
        assert!((m.circle.radius - 1.0 / 3f64.sqrt()).abs() < 1e-12);
        assert!(matches!(m.support, Support::Three(..)));
        // Obtuse triangle: the longest side is the diameter.
        let obtuse = [
            Vec2::new(0.0, 0.0),
            Vec2::new(4.0, 0.0),
            Vec2::new(2.0, 0.5),
        ];
        let m = min_enclosing_circle(&obtuse).unwrap();
        assert!((m.circle.radius - 2.0).abs() < 1e-12);
        let line: Vec<Vec2> = (0..10)
            .map(|i| Vec2::new(i as f64, 2.0 * i as f64))
            .collect();
        let m = min_enclosing_circle(&line).unwrap();
        assert!((m.circle.radius - 0.5 * (81.0f64 + 324.0).sqrt()).abs() < 1e-9);
        assert!(min_enclosing_circle(&[]).is_none());
    }

    #[test]
    fn a_one_sided_view_recovers_the_body_centre() {
        // The front arc (±60°) of a 0.3 m body at (3, 0), seen from the origin.
        let c = Vec2::new(3.0, 0.0);
        let pts: Vec<Vec2> = (-6..=6)
            .map(|k| {
                let a = std::f64::consts::PI + k as f64 * 0.1745;
                c + 0.3 * Vec2::new(a.cos(), a.sin())
            })
            .collect();
        let vb = virtual_box(&pts, Vec2::zeros(), 0.3, 0.0).unwrap();
        assert!(vb.enclosing.radius < 0.3);
        assert!((vb.circle.radius - 0.3).abs() < 1e-12);
        assert!(
            (vb.circle.center - c).norm() < 1e-6,
            "{:?}",
            vb.circle.center
        );
        assert!(pts.iter().all(|&p| vb.circle.contains(p)));
        // A big cluster keeps its own circle.
        let big: Vec<Vec2> = (0..8)
            .map(|k| {
                let a = k as f64 * 0.785;
                Vec2::new(1.0, 1.0) + 0.6 * Vec2::new(a.cos(), a.sin())
            })
            .collect();
        let vb = virtual_box(&big, Vec2::zeros(), 0.3, 0.0).unwrap();
        assert_eq!(vb.push, 0.0);
        assert!((vb.circle.radius - 0.6).abs() < 1e-9);
    }

    #[test]
    fn the_fit_finds_a_body_whose_arc_end_is_hidden() {
        // Only the left 60 % of the front arc is visible (an occluder hides the rest): the
        // chord is not the silhouette any more, the fit still finds the centre.
        let c = Vec2::new(3.0, 0.0);
        let pts: Vec<Vec2> = (-8..=3)
            .map(|k| {
                let a = std::f64::consts::PI + k as f64 * 0.15;
                c + 0.3 * Vec2::new(a.cos(), a.sin())
            })
            .collect();
        let vb = virtual_box(&pts, Vec2::zeros(), 0.3, 0.02).unwrap();
        assert!(
            (vb.circle.center - c).norm() < 1e-4,
            "{:?}",
            vb.circle.center
        );
        assert!((vb.circle.radius - 0.3).abs() < 1e-6);
        let start = Vec2::new(2.9, 0.1);
        let fit = fit_circle_fixed_radius(&pts, start, 0.3, 10).unwrap();
        assert!((fit - c).norm() < 1e-6);
        assert!(fit_circle_fixed_radius(&[c], start, 0.3, 10).is_none());
    }

    #[test]
    fn the_box_never_leaves_a_point_outside() {
        // A small, strongly curved object (0.2 m) cannot lie on a 0.3 m body's surface: its
        // bulge towards the viewer stops the push early.
        let c = Vec2::new(2.0, 0.0);
        let pts: Vec<Vec2> = (-7..=7)
            .map(|k| {
                let a = std::f64::consts::PI + k as f64 * 0.2;
                c + 0.2 * Vec2::new(a.cos(), a.sin())
            })
            .collect();
        let vb = virtual_box(&pts, Vec2::zeros(), 0.3, 0.0).unwrap();
        assert!(pts.iter().all(|&p| vb.circle.contains(p)));
        assert!(vb.circle.radius >= 0.3 && vb.circle.center.x > 2.0 - 0.2);
        // A straight cluster: inside, radius at least the body's, centre behind it.
        let flat: Vec<Vec2> = (0..11)
            .map(|i| Vec2::new(2.0, -0.25 + 0.05 * i as f64))
            .collect();
        let vb = virtual_box(&flat, Vec2::zeros(), 0.3, 0.0).unwrap();
        assert!(flat.iter().all(|&p| vb.circle.contains(p)));
        assert!(vb.circle.radius >= 0.3 && vb.circle.center.x > 2.0);
        assert!(vb.circle.center.y.abs() < 1e-6);
        // A single point: the body is behind it as seen from the viewpoint.
        let vb = virtual_box(&[Vec2::new(0.0, 2.0)], Vec2::zeros(), 0.3, 0.0).unwrap();
        assert!((vb.circle.center - Vec2::new(0.0, 2.3)).norm() < 1e-12);
    }
}
