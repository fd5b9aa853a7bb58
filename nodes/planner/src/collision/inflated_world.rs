//! A scenario world's walls and polygons inflated by a radius, tested exactly (headless).

use super::segment::{distance_point_segment, distance_segment_segment};
use folla_types::{Vec2, World};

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

    /// The bounds' area less the obstacles', m².
    pub fn free_area(&self) -> f64 {
        let [x0, y0, x1, y1] = self.world.bounds;
        let holes: f64 = self.world.obstacles.iter().map(|p| p.signed_area()).sum();
        ((x1 - x0) * (y1 - y0) - holes).max(0.0)
    }

    pub fn point_free(&self, p: Vec2) -> bool {
        self.world.in_bounds(p)
            && !self.world.obstacles.iter().any(|o| o.contains(p))
            && self
                .walls
                .iter()
                .all(|(a, b, _)| distance_point_segment(p, *a, *b) > self.radius)
    }

    /// Distance from `p` to the nearest wall piece (border or polygon edge), or `cap` when
    /// none is nearer than `cap`, m. Wall pieces whose box lies farther than `cap` are not
    /// measured.
    pub fn wall_distance(&self, p: Vec2, cap: f64) -> f64 {
        // The stored boxes are grown by `radius`; grown by `cap` instead they bound every
        // point nearer than `cap`.
        let grow = cap - self.radius;
        self.walls
            .iter()
            .filter(|(_, _, bb)| {
                p.x >= bb[0] - grow
                    && p.x <= bb[2] + grow
                    && p.y >= bb[1] - grow
                    && p.y <= bb[3] + grow
            })
            .map(|(a, b, _)| distance_point_segment(p, *a, *b))
            .fold(cap, f64::min)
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
