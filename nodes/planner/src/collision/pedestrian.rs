//! A pedestrian as the planner sees it (thesis 3.1.3): the current enlarged virtual box,
//! which blocks the edges through it, and the predicted area, which inflates the cost of
//! the edges crossing it (eq. 3.9, [`crate::edge_cost`]).

use super::segment::distance_point_segment;
use super::{Capsule, PreparedCapsule, ROUNDING_ALLOWANCE};
use folla_types::{Obstacle, Vec2};

/// One pedestrian's shapes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PedestrianShape {
    pub id: u32,
    /// Current centre, m.
    pub position: Vec2,
    /// Velocity, m/s.
    pub velocity: Vec2,
    /// Radius of the enlarged virtual box: pedestrian radius + wheelchair radius, m.
    pub box_radius: f64,
    /// The box swept from the current position over the prediction horizon (with its
    /// bounding box and axis computed once, for the many edges clipped against it).
    pub predicted: PreparedCapsule,
}

impl PedestrianShape {
    /// The shapes of a (validated) obstacle.
    pub fn new(o: &Obstacle, wheelchair_radius: f64, horizon: f64) -> Self {
        let box_radius = o.radius + wheelchair_radius;
        Self {
            id: o.id,
            position: o.position,
            velocity: o.velocity,
            box_radius,
            predicted: PreparedCapsule::new(Capsule {
                a: o.position,
                b: o.predict(horizon),
                radius: box_radius,
            }),
        }
    }

    /// Does the current virtual box block the straight edge `a`–`b`: is the edge closer
    /// than the box radius to the centre?
    ///
    /// Two shortcuts answer the clear cases without the exact distance (a division and a
    /// square root), each only when it clears the boundary by [`ROUNDING_ALLOWANCE`], so the
    /// answer is the exact test's: an end well inside the box blocks (the edge is no farther
    /// than its ends), and an edge whose bounding box misses the box's does not.
    #[inline]
    pub fn blocks(&self, a: Vec2, b: Vec2) -> bool {
        if self.holds_deeply(a) || self.holds_deeply(b) {
            return true;
        }
        let (c, r) = (self.position, self.box_radius);
        let outer = r + ROUNDING_ALLOWANCE;
        if a.x.max(b.x) < c.x - outer
            || a.x.min(b.x) > c.x + outer
            || a.y.max(b.y) < c.y - outer
            || a.y.min(b.y) > c.y + outer
        {
            return false;
        }
        self.blocks_exactly(a, b)
    }

    /// Is `p` inside the virtual box by more than [`ROUNDING_ALLOWANCE`]? Then every edge
    /// from `p` is blocked, and [`PedestrianShape::blocks`] says so.
    #[inline]
    pub fn holds_deeply(&self, p: Vec2) -> bool {
        let inner = self.box_radius - ROUNDING_ALLOWANCE;
        inner > 0.0 && (p - self.position).norm_squared() < inner * inner
    }

    /// [`PedestrianShape::blocks`] without the shortcuts.
    pub fn blocks_exactly(&self, a: Vec2, b: Vec2) -> bool {
        distance_point_segment(self.position, a, b) < self.box_radius
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    #[test]
    fn blocks_by_hand() {
        let p = PedestrianShape::new(
            &Obstacle::new(1, Vec2::new(0.0, 0.0), Vec2::new(1.0, 0.0), 0.3),
            0.45,
            2.0,
        );
        assert_eq!(p.box_radius, 0.75);
        // An end inside, an edge passing 0.5 m from the centre, one 0.8 m away, one far off.
        assert!(p.blocks(Vec2::new(0.2, 0.1), Vec2::new(3.0, 0.0)));
        assert!(p.blocks(Vec2::new(-1.0, 0.5), Vec2::new(1.0, 0.5)));
        assert!(!p.blocks(Vec2::new(-1.0, 0.8), Vec2::new(1.0, 0.8)));
        assert!(!p.blocks(Vec2::new(3.0, 3.0), Vec2::new(4.0, 3.0)));
    }

    #[test]
    fn shortcuts_give_the_exact_answers() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(8);
        let p = PedestrianShape::new(
            &Obstacle::new(1, Vec2::new(5.0, 5.0), Vec2::new(0.3, -0.2), 0.3),
            0.45,
            3.0,
        );
        let mut blocked = 0;
        for i in 0..200_000 {
            // Every fourth edge grazes the box: tangent to a circle within 2e-9 m of its edge.
            let (a, b) = if i % 4 == 0 {
                let angle: f64 = rng.gen_range(0.0..std::f64::consts::TAU);
                let dir = Vec2::new(angle.cos(), angle.sin());
                let tangent = Vec2::new(-dir.y, dir.x);
                let foot = p.position + dir * (0.75 + rng.gen_range(-2e-9..2e-9));
                (
                    foot - tangent * rng.gen_range(0.0..0.5),
                    foot + tangent * rng.gen_range(0.0..0.5),
                )
            } else {
                let a = Vec2::new(rng.gen_range(3.5..6.5), rng.gen_range(3.5..6.5));
                (
                    a,
                    a + Vec2::new(rng.gen_range(-1.0..1.0), rng.gen_range(-1.0..1.0)),
                )
            };
            let exact = p.blocks_exactly(a, b);
            assert_eq!(p.blocks(a, b), exact, "{a:?} {b:?}");
            blocked += usize::from(exact);
        }
        assert!(blocked > 20_000, "{blocked}");
    }
}
