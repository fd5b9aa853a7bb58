//! The static world: a rectangle of border walls and static polygons (scenario `world:`).

use crate::Vec2;
use serde::{Deserialize, Serialize};
use thiserror::Error;

/// A straight wall piece from `a` to `b`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Segment {
    pub a: Vec2,
    pub b: Vec2,
}

impl Segment {
    pub fn new(a: Vec2, b: Vec2) -> Self {
        Self { a, b }
    }

    /// Closest point of the segment to `p`.
    pub fn closest_point(&self, p: Vec2) -> Vec2 {
        let ab = self.b - self.a;
        let len2 = ab.norm_squared();
        if len2 == 0.0 {
            return self.a;
        }
        let s = ((p - self.a).dot(&ab) / len2).clamp(0.0, 1.0);
        self.a + ab * s
    }

    pub fn distance_to(&self, p: Vec2) -> f64 {
        (p - self.closest_point(p)).norm()
    }
}

/// A simple polygon, vertices counter-clockwise, implicitly closed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Polygon {
    pub vertices: Vec<Vec2>,
}

impl Polygon {
    pub fn new(vertices: Vec<Vec2>) -> Self {
        Self { vertices }
    }

    pub fn edges(&self) -> impl Iterator<Item = Segment> + '_ {
        let n = self.vertices.len();
        (0..n).map(move |i| Segment::new(self.vertices[i], self.vertices[(i + 1) % n]))
    }

    /// Signed area, positive for counter-clockwise vertices (shoelace formula).
    pub fn signed_area(&self) -> f64 {
        self.edges()
            .map(|e| e.a.x * e.b.y - e.b.x * e.a.y)
            .sum::<f64>()
            * 0.5
    }

    /// Point-in-polygon by the even-odd crossing rule.
    pub fn contains(&self, p: Vec2) -> bool {
        let mut inside = false;
        for e in self.edges() {
            if (e.a.y > p.y) != (e.b.y > p.y) {
                let x = e.a.x + (p.y - e.a.y) * (e.b.x - e.a.x) / (e.b.y - e.a.y);
                if p.x < x {
                    inside = !inside;
                }
            }
        }
        inside
    }

    /// Distance from `p` to the polygon's boundary (0 inside counts as the boundary distance).
    pub fn boundary_distance(&self, p: Vec2) -> f64 {
        self.edges()
            .map(|e| e.distance_to(p))
            .fold(f64::INFINITY, f64::min)
    }
}

/// Why a world description is unusable.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum WorldError {
    #[error(
        "bounds [{0}, {1}, {2}, {3}] are not a finite rectangle with xmin < xmax, ymin < ymax"
    )]
    BadBounds(f64, f64, f64, f64),
    #[error("obstacle {index} has {count} vertices; a polygon needs at least 3")]
    TooFewVertices { index: usize, count: usize },
    #[error("obstacle {index} has a non-finite vertex")]
    NonFiniteVertex { index: usize },
    #[error("obstacle {index} is not counter-clockwise (or has zero area)")]
    NotCounterClockwise { index: usize },
}

/// The static world: the rectangle `bounds = [xmin, ymin, xmax, ymax]` whose border is walls,
/// plus static polygons. Everything in `map` coordinates.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct World {
    pub bounds: [f64; 4],
    pub obstacles: Vec<Polygon>,
}

impl World {
    /// Builds and validates a world.
    pub fn new(bounds: [f64; 4], obstacles: Vec<Polygon>) -> Result<Self, WorldError> {
        let [x0, y0, x1, y1] = bounds;
        if !(bounds.iter().all(|v| v.is_finite()) && x0 < x1 && y0 < y1) {
            return Err(WorldError::BadBounds(x0, y0, x1, y1));
        }
        for (index, poly) in obstacles.iter().enumerate() {
            if poly.vertices.len() < 3 {
                return Err(WorldError::TooFewVertices {
                    index,
                    count: poly.vertices.len(),
                });
            }
            if !poly
                .vertices
                .iter()
                .all(|v| v.x.is_finite() && v.y.is_finite())
            {
                return Err(WorldError::NonFiniteVertex { index });
            }
            if poly.signed_area() <= 0.0 {
                return Err(WorldError::NotCounterClockwise { index });
            }
        }
        Ok(Self { bounds, obstacles })
    }

    /// The four border walls, counter-clockwise from the lower-left corner.
    pub fn border(&self) -> [Segment; 4] {
        let [x0, y0, x1, y1] = self.bounds;
        let (a, b, c, d) = (
            Vec2::new(x0, y0),
            Vec2::new(x1, y0),
            Vec2::new(x1, y1),
            Vec2::new(x0, y1),
        );
        [
            Segment::new(a, b),
            Segment::new(b, c),
            Segment::new(c, d),
            Segment::new(d, a),
        ]
    }

    /// Every wall piece: the border, then each polygon's edges.
    pub fn segments(&self) -> Vec<Segment> {
        let mut segs: Vec<Segment> = self.border().to_vec();
        for poly in &self.obstacles {
            segs.extend(poly.edges());
        }
        segs
    }

    /// Inside the border rectangle (strictly)?
    pub fn in_bounds(&self, p: Vec2) -> bool {
        let [x0, y0, x1, y1] = self.bounds;
        p.x > x0 && p.x < x1 && p.y > y0 && p.y < y1
    }

    /// Distance from `p` to the nearest wall or polygon edge; 0 inside a polygon or outside
    /// the bounds.
    pub fn clearance(&self, p: Vec2) -> f64 {
        if !self.in_bounds(p) || self.obstacles.iter().any(|o| o.contains(p)) {
            return 0.0;
        }
        self.segments()
            .iter()
            .map(|s| s.distance_to(p))
            .fold(f64::INFINITY, f64::min)
    }

    /// A disc of `radius` at `p` lies entirely in free space.
    pub fn disc_is_free(&self, p: Vec2, radius: f64) -> bool {
        self.clearance(p) >= radius
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square(x: f64, y: f64, s: f64) -> Polygon {
        Polygon::new(vec![
            Vec2::new(x, y),
            Vec2::new(x + s, y),
            Vec2::new(x + s, y + s),
            Vec2::new(x, y + s),
        ])
    }

    #[test]
    fn validates_bounds_and_orientation() {
        assert!(World::new([0.0, 0.0, 10.0, 5.0], vec![square(4.0, 0.0, 1.0)]).is_ok());
        assert!(matches!(
            World::new([1.0, 0.0, 1.0, 5.0], vec![]),
            Err(WorldError::BadBounds(..))
        ));
        let mut cw = square(4.0, 0.0, 1.0);
        cw.vertices.reverse();
        assert_eq!(
            World::new([0.0, 0.0, 10.0, 5.0], vec![cw]),
            Err(WorldError::NotCounterClockwise { index: 0 })
        );
    }

    #[test]
    fn clearance_sees_walls_and_polygons() {
        let w = World::new([0.0, 0.0, 10.0, 5.0], vec![square(4.0, 2.0, 1.0)]).unwrap();
        assert!((w.clearance(Vec2::new(1.0, 2.5)) - 1.0).abs() < 1e-12);
        assert!((w.clearance(Vec2::new(3.0, 2.5)) - 1.0).abs() < 1e-12);
        assert_eq!(w.clearance(Vec2::new(4.5, 2.5)), 0.0);
        assert_eq!(w.clearance(Vec2::new(-1.0, 2.5)), 0.0);
        assert!(w.disc_is_free(Vec2::new(2.0, 2.5), 0.45));
        assert!(!w.disc_is_free(Vec2::new(0.3, 2.5), 0.45));
    }
}
