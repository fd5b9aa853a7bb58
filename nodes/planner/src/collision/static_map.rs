//! The static obstacles inflated by the wheelchair radius, behind one interface for its two
//! backends.

use super::{InflatedGrid, InflatedWorld};
use folla_types::Vec2;

/// The static obstacles, inflated by the wheelchair radius.
#[derive(Debug, Clone)]
pub enum StaticMap {
    Grid(InflatedGrid),
    World(InflatedWorld),
}

impl StaticMap {
    /// The sampling region `[xmin, ymin, xmax, ymax]`.
    pub fn bounds(&self) -> [f64; 4] {
        match self {
            StaticMap::Grid(g) => g.bounds(),
            StaticMap::World(w) => w.world().bounds,
        }
    }

    /// Inside the region?
    pub fn contains(&self, p: Vec2) -> bool {
        let [x0, y0, x1, y1] = self.bounds();
        p.x > x0 && p.x < x1 && p.y > y0 && p.y < y1
    }

    /// The wheelchair's circle centred at `p` is clear of static obstacles.
    pub fn point_free(&self, p: Vec2) -> bool {
        match self {
            StaticMap::Grid(g) => g.point_free(p),
            StaticMap::World(w) => w.point_free(p),
        }
    }

    /// The wheelchair's circle moving straight from `a` to `b` stays clear.
    pub fn segment_free(&self, a: Vec2, b: Vec2) -> bool {
        match self {
            StaticMap::Grid(g) => g.segment_free(a, b),
            StaticMap::World(w) => w.segment_free(a, b),
        }
    }

    /// Distance from `p` to the nearest static obstacle's boundary, m, or `cap` when that is
    /// farther (the grid reads it at `p`'s cell, to half a cell's diagonal; the world is
    /// exact). For points the wheelchair may occupy: inside an obstacle it is not defined.
    pub fn wall_distance(&self, p: Vec2, cap: f64) -> f64 {
        match self {
            StaticMap::Grid(g) => g.wall_distance(p).min(cap),
            StaticMap::World(w) => w.wall_distance(p, cap),
        }
    }

    /// A radius ρ around `p` (m) such that every straight segment from `p` no longer than ρ
    /// is free ([`StaticMap::segment_free`] would say so); negative when nothing is known.
    /// The planner keeps it per node, to test a new node's ~100 edges cheaply.
    pub fn free_radius(&self, p: Vec2) -> f64 {
        match self {
            StaticMap::Grid(g) => g.free_radius(p),
            StaticMap::World(_) => -1.0,
        }
    }

    /// [`StaticMap::segment_free`] knowing the free radii `ra`, `rb` of the ends
    /// ([`StaticMap::free_radius`], negative when unknown): the same answer, without testing
    /// the parts of the segment those radii already clear.
    pub fn segment_free_within(&self, a: Vec2, b: Vec2, ra: f64, rb: f64) -> bool {
        match self {
            StaticMap::Grid(g) => g.segment_free_within(a, b, ra, rb),
            StaticMap::World(w) => w.segment_free(a, b),
        }
    }

    /// Free area estimate, m² (for choosing γ): the bounds' area times the free fraction.
    pub fn free_area(&self) -> f64 {
        match self {
            StaticMap::Grid(g) => g.free_area(),
            StaticMap::World(w) => w.free_area(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use folla_types::{GridMap, Polygon, World};

    fn v(x: f64, y: f64) -> Vec2 {
        Vec2::new(x, y)
    }

    #[test]
    fn inflated_grid_and_world_agree_on_a_pillar() {
        let pillar = Polygon::new(vec![v(2.0, 2.0), v(3.0, 2.0), v(3.0, 3.0), v(2.0, 3.0)]);
        let world = World::new([0.0, 0.0, 5.0, 5.0], vec![pillar]).unwrap();
        let grid = GridMap::from_world(&world, 0.05).unwrap();
        let g = InflatedGrid::new(&grid, 0.45, 50, true);
        let w = InflatedWorld::new(world, 0.45);
        for p in [
            v(1.4, 2.5),
            v(2.5, 1.4),
            v(1.0, 1.0),
            v(0.3, 2.5),
            v(4.7, 4.7),
        ] {
            assert_eq!(g.point_free(p), w.point_free(p), "{p:?}");
        }
        assert!(!g.point_free(v(1.7, 2.5)) && !w.point_free(v(1.7, 2.5)));
        assert!(g.segment_free(v(1.0, 1.0), v(4.0, 1.0)));
        assert!(w.segment_free(v(1.0, 1.0), v(4.0, 1.0)));
        assert!(!g.segment_free(v(1.0, 2.5), v(4.0, 2.5)));
        assert!(!w.segment_free(v(1.0, 2.5), v(4.0, 2.5)));
        assert!(!g.point_free(v(-1.0, 1.0)));
    }
}
