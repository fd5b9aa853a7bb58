//! A small lidar simulator for the tests and the bench: two SICK TiM561 (docs/thesis.md: 270°,
//! 811 beams, 0.05–10 m, 1σ 0.02 m) on the wheelchair, casting rays against pedestrians
//! (circles) and walls (segments).
#![allow(dead_code)]

use folla_perception::{scan_to_sweep, RawScan, Sweep};
use folla_types::{Obstacle, Pose2, Segment, Vec2};
use rand::Rng;
use rand_distr::{Distribution, Normal};

pub const BEAMS: usize = 811;
pub const FOV: f64 = 1.5 * std::f64::consts::PI;
pub const RANGE_MIN: f64 = 0.05;
pub const RANGE_MAX: f64 = 10.0;
pub const SCAN_RATE: f64 = 15.0;

/// The two lidar mounts in base_link (docs/thesis.md, "Vehicle and sensors").
pub fn mounts() -> [Pose2; 2] {
    [
        Pose2::new(0.45, 0.30, std::f64::consts::FRAC_PI_4),
        Pose2::new(-0.45, -0.30, -0.75 * std::f64::consts::PI),
    ]
}

/// A pedestrian moving at constant velocity.
#[derive(Debug, Clone, Copy)]
pub struct Ped {
    pub start: Vec2,
    pub velocity: Vec2,
    pub radius: f64,
}

impl Ped {
    pub fn new(x: f64, y: f64, vx: f64, vy: f64) -> Self {
        Self {
            start: Vec2::new(x, y),
            velocity: Vec2::new(vx, vy),
            radius: 0.3,
        }
    }
    pub fn at(&self, t: f64) -> Vec2 {
        self.start + self.velocity * t
    }
}

/// Distance along the unit ray (o, d) to a circle, if hit from outside.
fn ray_circle(o: Vec2, d: Vec2, c: Vec2, r: f64) -> Option<f64> {
    let oc = c - o;
    let b = d.dot(&oc);
    let disc = b * b - (oc.norm_squared() - r * r);
    if disc < 0.0 {
        return None;
    }
    let t = b - disc.sqrt();
    (t > 0.0).then_some(t)
}

fn ray_segment(o: Vec2, d: Vec2, s: &Segment) -> Option<f64> {
    let e = s.b - s.a;
    let denom = d.x * e.y - d.y * e.x;
    if denom.abs() < 1e-12 {
        return None;
    }
    let w = s.a - o;
    let t = (w.x * e.y - w.y * e.x) / denom;
    let u = (w.x * d.y - w.y * d.x) / denom;
    (t > 0.0 && (0.0..=1.0).contains(&u)).then_some(t)
}

/// Ranges of one scan from `sensor` (global pose) with Gaussian noise `sigma`.
pub fn cast_ranges<R: Rng>(
    sensor: &Pose2,
    peds: &[(Vec2, f64)],
    walls: &[Segment],
    sigma: f64,
    rng: &mut R,
) -> Vec<f32> {
    cast_beams(sensor, peds, walls, sigma, BEAMS, rng)
}

/// [`cast_ranges`] with `beams` beams over the same field of view (denser or sparser scans).
pub fn cast_beams<R: Rng>(
    sensor: &Pose2,
    peds: &[(Vec2, f64)],
    walls: &[Segment],
    sigma: f64,
    beams: usize,
    rng: &mut R,
) -> Vec<f32> {
    let noise = Normal::new(0.0, sigma.max(1e-12)).unwrap();
    let inc = FOV / (beams - 1) as f64;
    (0..beams)
        .map(|i| {
            let a = sensor.yaw - FOV / 2.0 + i as f64 * inc;
            let d = Vec2::new(a.cos(), a.sin());
            let o = sensor.position();
            let mut best = f64::INFINITY;
            for &(c, r) in peds {
                if let Some(t) = ray_circle(o, d, c, r) {
                    best = best.min(t);
                }
            }
            for s in walls {
                if let Some(t) = ray_segment(o, d, s) {
                    best = best.min(t);
                }
            }
            if best.is_finite() && best < RANGE_MAX {
                let n = if sigma > 0.0 { noise.sample(rng) } else { 0.0 };
                (best + n) as f32
            } else {
                f32::INFINITY
            }
        })
        .collect()
}

/// The raw scan around `ranges` (angles in the sensor frame; always the TiM561's 811-beam
/// geometry, so other lengths are count mismatches).
pub fn raw(ranges: &[f32]) -> RawScan<'_> {
    raw_beams(ranges, BEAMS)
}

/// The raw scan around `ranges` with the TiM561's field of view over `beams` beams.
pub fn raw_beams(ranges: &[f32], beams: usize) -> RawScan<'_> {
    let inc = FOV / (beams.max(2) - 1) as f64;
    RawScan {
        angle_min: -FOV / 2.0,
        angle_max: FOV / 2.0,
        angle_increment: inc,
        range_min: RANGE_MIN,
        range_max: RANGE_MAX,
        ranges,
    }
}

/// The two sweeps the wheelchair at `base` sees.
pub fn sweeps<R: Rng>(
    base: &Pose2,
    peds: &[(Vec2, f64)],
    walls: &[Segment],
    sigma: f64,
    rng: &mut R,
) -> Vec<Sweep> {
    mounts()
        .iter()
        .map(|m| {
            let pose = base.compose(m);
            let ranges = cast_ranges(&pose, peds, walls, sigma, rng);
            scan_to_sweep(&raw(&ranges), &pose).unwrap()
        })
        .collect()
}

/// Number of beams of either lidar that hit pedestrian `k` first.
pub fn visible_beams(base: &Pose2, peds: &[(Vec2, f64)], walls: &[Segment], k: usize) -> usize {
    let inc = FOV / (BEAMS - 1) as f64;
    let mut count = 0;
    for m in mounts() {
        let sensor = base.compose(&m);
        for i in 0..BEAMS {
            let a = sensor.yaw - FOV / 2.0 + i as f64 * inc;
            let d = Vec2::new(a.cos(), a.sin());
            let o = sensor.position();
            let mut best = (f64::INFINITY, usize::MAX);
            for (j, &(c, r)) in peds.iter().enumerate() {
                if let Some(t) = ray_circle(o, d, c, r) {
                    if t < best.0 {
                        best = (t, j);
                    }
                }
            }
            for s in walls {
                if let Some(t) = ray_segment(o, d, s) {
                    if t < best.0 {
                        best = (t, usize::MAX);
                    }
                }
            }
            if best.1 == k && best.0 < RANGE_MAX {
                count += 1;
            }
        }
    }
    count
}

/// The obstacle nearest to `p` within `within` m, if any.
pub fn nearest(obs: &[Obstacle], p: Vec2, within: f64) -> Option<&Obstacle> {
    obs.iter()
        .filter(|o| (o.position - p).norm() <= within)
        .min_by(|a, b| (a.position - p).norm().total_cmp(&(b.position - p).norm()))
}

/// p-th percentile (0..=100) by nearest rank.
pub fn percentile(values: &[f64], p: f64) -> f64 {
    folla_types::stats::percentile(values, p / 100.0).unwrap_or(f64::NAN)
}

/// A `sensor_msgs/LaserScan` of `ranges` with the geometry of [`raw`], in `frame` at `stamp`.
pub fn scan_msg(
    stamp: folla_msgs::Time,
    frame: &str,
    ranges: Vec<f32>,
) -> folla_msgs::sensor_msgs::LaserScan {
    let inc = FOV / (BEAMS - 1) as f64;
    folla_msgs::sensor_msgs::LaserScan {
        header: folla_msgs::std_msgs::Header::new(stamp, frame),
        angle_min: (-FOV / 2.0) as f32,
        angle_max: (FOV / 2.0) as f32,
        angle_increment: inc as f32,
        scan_time: (1.0 / SCAN_RATE) as f32,
        range_min: RANGE_MIN as f32,
        range_max: RANGE_MAX as f32,
        ranges,
        ..Default::default()
    }
}

/// The returns of `ranges` (geometry of [`raw`]) as points in the sensor frame: what a 2-D
/// lidar driver puts in a PointCloud2.
pub fn scan_points(ranges: &[f32]) -> Vec<folla_msgs::point_cloud::CloudPoint> {
    let inc = FOV / (BEAMS - 1) as f64;
    ranges
        .iter()
        .enumerate()
        .filter(|(_, r)| r.is_finite())
        .map(|(i, &r)| {
            let a = -FOV / 2.0 + i as f64 * inc;
            folla_msgs::point_cloud::CloudPoint {
                x: f64::from(r) * a.cos(),
                y: f64::from(r) * a.sin(),
                z: 0.0,
                intensity: 0.0,
            }
        })
        .collect()
}
