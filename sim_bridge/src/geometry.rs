//! The boundary to parry2d (glam-based, f32): the only module that spells parry's and glam's
//! types. Everything else speaks `folla_types::Vec2` (nalgebra, f64).

use folla_types::{Vec2, World};
use parry2d::math::Vector as PVec;
use parry2d::query::{Ray, RayCast};
use parry2d::shape::{Ball, Polyline, Segment as PSegment};
use std::f64::consts::{PI, TAU};

fn to_parry(v: Vec2) -> PVec {
    PVec::new(v.x as f32, v.y as f32)
}

/// The static part of a world, built once: every border wall and polygon edge, both as one
/// parry polyline (whose bounding-volume hierarchy single rays traverse, [`StaticScene::cast`])
/// and as a segment list for fans of beams ([`StaticScene::cast_fan`]).
#[derive(Clone)]
pub struct StaticScene {
    polyline: Polyline,
    segments: Vec<(Vec2, Vec2)>,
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
            segments: segments.iter().map(|s| (s.a, s.b)).collect(),
        }
    }

    /// Distances along a fan of beams from `origin`: beam i points at world angle
    /// `first + i · inc` with unit direction `dirs[i]`; `out[i]` becomes the distance to the
    /// nearest wall or polygon edge within `max`, else +inf.
    ///
    /// An angular sweep instead of one BVH traversal per beam: each segment is tested only
    /// against the beams inside the angle it subtends from `origin` (in a room, each beam
    /// meets about one wall), in coordinates relative to `origin` so f32 keeps its precision.
    pub fn cast_fan(
        &self,
        origin: Vec2,
        first: f64,
        inc: f64,
        dirs: &[Vec2],
        max: f64,
        out: &mut [f64],
    ) {
        let n = dirs.len().min(out.len());
        out[..n].iter_mut().for_each(|r| *r = f64::INFINITY);
        if n == 0 {
            return;
        }
        let last = (n - 1) as f64;
        for &(a, b) in &self.segments {
            let (ra, rb) = (a - origin, b - origin);
            let seg = folla_types::Segment::new(ra, rb);
            if seg.distance_to(Vec2::zeros()) > max {
                continue;
            }
            let ang_a = ra.y.atan2(ra.x);
            let mut span = rb.y.atan2(rb.x) - ang_a;
            if span > PI {
                span -= TAU;
            } else if span <= -PI {
                span += TAU;
            }
            let start = if span >= 0.0 { ang_a } else { ang_a + span };
            let lo0 = (start - first).rem_euclid(TAU);
            let shape = PSegment::new(to_parry(ra), to_parry(rb));
            // A tiny margin so a beam through an endpoint is tested against both segments.
            const MARGIN: f64 = 1e-9;
            for wrap in [0.0, -TAU] {
                let lo = ((lo0 + wrap - MARGIN) / inc).ceil().max(0.0);
                let hi = ((lo0 + wrap + span.abs() + MARGIN) / inc).floor().min(last);
                if lo > hi {
                    continue;
                }
                for i in lo as usize..=hi as usize {
                    let ray = Ray::new(PVec::ZERO, to_parry(dirs[i]));
                    let cap = out[i].min(max) as f32;
                    if let Some(d) = shape.cast_local_ray(&ray, cap, true) {
                        out[i] = out[i].min(f64::from(d));
                    }
                }
            }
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

    #[test]
    fn fan_sweep_agrees_with_single_ray_bvh_casts() {
        // Both are f32 casts; at grazing incidence (a beam 86° off a wall's normal) they differ
        // by up to ~2e-4 m (the fan, in sensor-relative coordinates, is the closer one), hence
        // the 1 mm tolerance. Analytic accuracy is tested in `lidar`.
        let pillars = vec![
            Polygon::new(vec![
                Vec2::new(4.0, 2.0),
                Vec2::new(5.0, 2.0),
                Vec2::new(5.0, 3.0),
                Vec2::new(4.0, 3.0),
            ]),
            Polygon::new(vec![
                Vec2::new(7.0, 3.5),
                Vec2::new(8.0, 4.2),
                Vec2::new(6.8, 4.6),
            ]),
        ];
        let w = World::new([0.0, 0.0, 10.0, 5.0], pillars).unwrap();
        let s = StaticScene::new(&w);
        let n = 1081;
        let inc = TAU / 1080.0;
        for (o, first, max) in [
            (Vec2::new(1.0, 1.0), -PI, 20.0),
            (Vec2::new(6.0, 4.0), 0.3, 20.0),
            (Vec2::new(4.5, 1.5), -2.0, 3.0),
            (Vec2::new(9.9, 4.9), 1.0, 20.0),
        ] {
            let dirs: Vec<Vec2> = (0..n)
                .map(|i| {
                    let a = first + i as f64 * inc;
                    Vec2::new(a.cos(), a.sin())
                })
                .collect();
            let mut fan = vec![0.0; n];
            s.cast_fan(o, first, inc, &dirs, max, &mut fan);
            for i in 0..n {
                let single = s.cast(o, dirs[i], max).unwrap_or(f64::INFINITY);
                assert!(
                    (fan[i] - single).abs() < 1e-3
                        || (fan[i].is_infinite() && single.is_infinite()),
                    "origin {o:?} beam {i}: fan {} vs bvh {single}",
                    fan[i]
                );
            }
        }
    }
}
