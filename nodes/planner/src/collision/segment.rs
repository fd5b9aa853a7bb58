//! Distances and intersections of points and closed segments in the plane.

use folla_types::Vec2;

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

#[cfg(test)]
mod tests {
    use super::*;

    fn v(x: f64, y: f64) -> Vec2 {
        Vec2::new(x, y)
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
}
