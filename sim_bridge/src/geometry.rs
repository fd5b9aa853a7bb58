//! The boundary to parry2d (glam-based, f32): the only module that spells parry's and glam's
//! types. Everything else speaks `folla_types::Vec2` (nalgebra, f64).

use folla_types::{Vec2, World};
use parry2d::math::Vector as PVec;
use parry2d::query::{Ray, RayCast};
use parry2d::shape::{Ball, Polyline};

fn to_parry(v: Vec2) -> PVec {
    PVec::new(v.x as f32, v.y as f32)
}

/// The static part of a world, built once: every border wall and polygon edge in one parry
/// polyline, whose bounding-volume hierarchy the ray casts traverse.
#[derive(Clone)]
pub struct StaticScene {
    polyline: Polyline,
}

impl std::fmt::Debug for StaticScene {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("StaticScene")
            .field("segments", &self.polyline.num_segments())
            .finish()
    }
}

impl StaticScene {
    /// Builds the acceleration structure of `world`'s walls and polygons.
    pub fn new(world: &World) -> Self {
        let segments = world.segments();
        let mut vertices = Vec::with_capacity(2 * segments.len());
        let mut indices = Vec::with_capacity(segments.len());
        for s in &segments {
            let i = vertices.len() as u32;
            vertices.push(to_parry(s.a));
            vertices.push(to_parry(s.b));
            indices.push([i, i + 1]);
        }
        Self {
            polyline: Polyline::new(vertices, Some(indices)),
        }
    }

    /// Distance along the unit direction `dir` from `origin` to the first wall or polygon edge,
    /// if one lies within `max` m.
    pub fn cast(&self, origin: Vec2, dir: Vec2, max: f64) -> Option<f64> {
        let ray = Ray::new(to_parry(origin), to_parry(dir));
        self.polyline
            .cast_local_ray(&ray, max as f32, true)
            .map(f64::from)
    }
}

/// Distance along the unit direction `dir` from `origin` to the circle of `radius` at `center`,
/// if within `max` m; 0 when `origin` is inside the disc.
pub fn cast_disc(center: Vec2, radius: f64, origin: Vec2, dir: Vec2, max: f64) -> Option<f64> {
    // Ball-local ray: parry's ball is centred on the origin. Subtracting in f64 first keeps the
    // f32 coordinates small.
    let ray = Ray::new(to_parry(origin - center), to_parry(dir));
    Ball::new(radius as f32)
        .cast_local_ray(&ray, max as f32, true)
        .map(f64::from)
}

#[cfg(test)]
mod tests {
    use super::*;
    use folla_types::Polygon;

    #[test]
    fn casts_against_walls_polygons_and_discs() {
        let pillar = Polygon::new(vec![
            Vec2::new(4.0, 2.0),
            Vec2::new(5.0, 2.0),
            Vec2::new(5.0, 3.0),
            Vec2::new(4.0, 3.0),
        ]);
        let w = World::new([0.0, 0.0, 10.0, 5.0], vec![pillar]).unwrap();
        let s = StaticScene::new(&w);
        let o = Vec2::new(1.0, 1.0);
        let d = s.cast(o, Vec2::new(1.0, 0.0), 20.0).unwrap();
        assert!((d - 9.0).abs() < 1e-5);
        assert_eq!(s.cast(o, Vec2::new(1.0, 0.0), 5.0), None);
        let d = s
            .cast(Vec2::new(1.0, 2.5), Vec2::new(1.0, 0.0), 20.0)
            .unwrap();
        assert!((d - 3.0).abs() < 1e-5);
        let d = cast_disc(Vec2::new(3.0, 1.0), 0.3, o, Vec2::new(1.0, 0.0), 10.0).unwrap();
        assert!((d - 1.7).abs() < 1e-5);
        assert_eq!(
            cast_disc(Vec2::new(3.0, 2.0), 0.3, o, Vec2::new(1.0, 0.0), 10.0),
            None
        );
    }
}
