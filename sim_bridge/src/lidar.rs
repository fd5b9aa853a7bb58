//! Two SICK TiM561 laser scanners (docs/thesis.md, "Vehicle and sensors"): 811 beams over
//! 270°, 15 Hz, 0.05–10 m, 1σ 0.02 m range noise, ray cast against walls, static polygons and
//! pedestrians' bodies.
//!
//! The scan metadata is what a TiM5xx driver (sick_scan_xd, sick_tim) reports:
//! `angle_min` = −135°, `angle_max` = +135°, `angle_increment` = 270°/810 (0.3333°),
//! `scan_time` = 1/15 s and `time_increment` = 1/(15 Hz × 1080) ≈ 61.7 µs, because the mirror
//! sweeps 1080 angular steps per revolution of which 811 fall in the 270° window.
//!
//! Deviation from a real sensor: all beams of a scan are cast from the pose at the scan stamp
//! (no motion distortion within the 50 ms sweep), and the wheelchair's own body is not in the
//! scene (the real mounts see past it: each covers its 270° away from the chair).

use crate::geometry::{cast_disc, StaticScene};
use crate::params::SimParams;
use folla_types::{Obstacle, Pose2, Vec2};
use rand::Rng;
use rand_distr::{Distribution, Normal};
use std::f64::consts::{PI, TAU};

/// Beams per TiM561 scan.
pub const TIM561_BEAMS: usize = 811;
/// Angular steps of one full mirror revolution (360° / 0.3333°).
pub const TIM561_STEPS_PER_REVOLUTION: f64 = 1080.0;
/// First beam angle, rad (−135°).
pub const TIM561_ANGLE_MIN: f64 = -0.75 * PI;
/// Last beam angle, rad (+135°).
pub const TIM561_ANGLE_MAX: f64 = 0.75 * PI;

/// Angle between beams, rad: 270° / 810 exactly.
pub fn tim561_angle_increment() -> f64 {
    (TIM561_ANGLE_MAX - TIM561_ANGLE_MIN) / (TIM561_BEAMS - 1) as f64
}

/// Intensity reported for a return from a wall or polygon (RSSI-like, arbitrary units).
pub const INTENSITY_WALL: f32 = 200.0;
/// Intensity reported for a return from a pedestrian.
pub const INTENSITY_PEDESTRIAN: f32 = 120.0;

/// One `sensor_msgs/LaserScan`, with the message's f32 fields. Beam `i` points at
/// `angle_min + i · angle_increment` in `frame_id`, counter-clockwise from the sensor's x axis.
#[derive(Debug, Clone, PartialEq)]
pub struct LaserScan {
    /// Acquisition time of the first beam, s (sim clock).
    pub stamp: f64,
    pub frame_id: String,
    pub angle_min: f32,
    pub angle_max: f32,
    pub angle_increment: f32,
    pub time_increment: f32,
    pub scan_time: f32,
    pub range_min: f32,
    pub range_max: f32,
    /// m; +inf: no return within range_max; −inf: closer than range_min (REP-117).
    pub ranges: Vec<f32>,
    pub intensities: Vec<f32>,
}

/// One mounted TiM561.
#[derive(Debug, Clone)]
pub struct Lidar {
    /// Frame id, `laser_front` or `laser_rear`.
    pub frame_id: String,
    /// Mount pose in base_link.
    pub mount: Pose2,
    range_min: f64,
    range_max: f64,
    scan_rate_hz: f64,
    noise: Option<Normal<f64>>,
    /// (cos, sin) of every beam angle in the sensor frame, computed once.
    beam_dirs: Vec<(f64, f64)>,
}

impl Lidar {
    pub fn new(frame_id: &str, mount: Pose2, params: &SimParams) -> Self {
        let inc = tim561_angle_increment();
        let beam_dirs = (0..TIM561_BEAMS)
            .map(|i| {
                let (s, c) = (TIM561_ANGLE_MIN + i as f64 * inc).sin_cos();
                (c, s)
            })
            .collect();
        Self {
            frame_id: frame_id.to_string(),
            mount,
            range_min: params.range_min,
            range_max: params.range_max,
            scan_rate_hz: params.scan_rate_hz,
            noise: (params.range_noise_sigma > 0.0)
                .then(|| Normal::new(0.0, params.range_noise_sigma).ok())
                .flatten(),
            beam_dirs,
        }
    }

    /// The front (left) and rear (right) scanners, mounted as `params` say.
    pub fn pair(params: &SimParams) -> [Lidar; 2] {
        [
            Lidar::new(
                "laser_front",
                Pose2::new(
                    params.laser_front_x,
                    params.laser_front_y,
                    params.laser_front_yaw,
                ),
                params,
            ),
            Lidar::new(
                "laser_rear",
                Pose2::new(
                    params.laser_rear_x,
                    params.laser_rear_y,
                    params.laser_rear_yaw,
                ),
                params,
            ),
        ]
    }

    /// Noise-free distances (m, f64; +inf for no return within range_max) of every beam from
    /// the sensor at world pose `sensor`. People hide walls and each other: each beam keeps its
    /// nearest hit. Also returns which beams hit a pedestrian.
    pub fn cast(
        &self,
        scene: &StaticScene,
        sensor: Pose2,
        people: &[Obstacle],
    ) -> (Vec<f64>, Vec<bool>) {
        let origin = sensor.position();
        let (sy, cy) = sensor.yaw.sin_cos();
        let dirs: Vec<Vec2> = self
            .beam_dirs
            .iter()
            .map(|&(c, s)| Vec2::new(cy * c - sy * s, sy * c + cy * s))
            .collect();
        let dir = |i: usize| dirs[i];
        let inc = tim561_angle_increment();
        let mut ranges = vec![f64::INFINITY; TIM561_BEAMS];
        scene.cast_fan(
            origin,
            sensor.yaw + TIM561_ANGLE_MIN,
            inc,
            &dirs,
            self.range_max,
            &mut ranges,
        );
        let mut person = vec![false; TIM561_BEAMS];
        for p in people {
            let q = p.position - origin;
            let dist = q.norm();
            if dist - p.radius > self.range_max {
                continue;
            }
            if dist <= p.radius {
                // The sensor is inside this body: every beam starts blocked.
                ranges.iter_mut().for_each(|r| *r = 0.0);
                person.iter_mut().for_each(|b| *b = true);
                continue;
            }
            // Beams whose angle lies within the disc's angular half-width α of its bearing.
            let alpha = (p.radius / dist).asin();
            let bearing = (q.y.atan2(q.x) - sensor.yaw - TIM561_ANGLE_MIN).rem_euclid(TAU);
            for wrap in [-TAU, 0.0, TAU] {
                let lo = ((bearing - alpha + wrap) / inc).ceil().max(0.0);
                let hi = ((bearing + alpha + wrap) / inc)
                    .floor()
                    .min((TIM561_BEAMS - 1) as f64);
                if lo > hi {
                    continue;
                }
                for i in lo as usize..=hi as usize {
                    let max = ranges[i].min(self.range_max);
                    if let Some(d) = cast_disc(p.position, p.radius, origin, dir(i), max) {
                        if d < ranges[i] {
                            ranges[i] = d;
                            person[i] = true;
                        }
                    }
                }
            }
        }
        (ranges, person)
    }

    /// A scan at time `stamp` from the wheelchair at `base` (world pose of base_link), with
    /// Gaussian range noise drawn from `rng`.
    pub fn scan<R: Rng>(
        &self,
        scene: &StaticScene,
        base: Pose2,
        people: &[Obstacle],
        stamp: f64,
        rng: &mut R,
    ) -> LaserScan {
        let sensor = base.compose(&self.mount);
        let (truth, person) = self.cast(scene, sensor, people);
        let mut ranges = Vec::with_capacity(TIM561_BEAMS);
        let mut intensities = Vec::with_capacity(TIM561_BEAMS);
        for (d, is_person) in truth.into_iter().zip(person) {
            if d.is_nan() || d > self.range_max {
                ranges.push(f32::INFINITY);
                intensities.push(0.0);
            } else if d < self.range_min {
                ranges.push(f32::NEG_INFINITY);
                intensities.push(0.0);
            } else {
                let noisy = d + self.noise.map_or(0.0, |n| n.sample(rng));
                ranges.push(noisy.clamp(self.range_min, self.range_max) as f32);
                intensities.push(if is_person {
                    INTENSITY_PEDESTRIAN
                } else {
                    INTENSITY_WALL
                });
            }
        }
        let scan_time = 1.0 / self.scan_rate_hz;
        LaserScan {
            stamp,
            frame_id: self.frame_id.clone(),
            angle_min: TIM561_ANGLE_MIN as f32,
            angle_max: TIM561_ANGLE_MAX as f32,
            angle_increment: tim561_angle_increment() as f32,
            time_increment: (scan_time / TIM561_STEPS_PER_REVOLUTION) as f32,
            scan_time: scan_time as f32,
            range_min: self.range_min as f32,
            range_max: self.range_max as f32,
            ranges,
            intensities,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use folla_types::{Polygon, World};
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    fn room() -> World {
        World::new([0.0, 0.0, 10.0, 10.0], vec![]).unwrap()
    }

    fn noiseless() -> SimParams {
        SimParams {
            range_noise_sigma: 0.0,
            ..SimParams::default()
        }
    }

    /// A lidar at the origin of base_link facing +x, so beam angles are world angles.
    fn bare(params: &SimParams) -> Lidar {
        Lidar::new("laser_front", Pose2::default(), params)
    }

    fn beam_of(angle: f64) -> usize {
        ((angle - TIM561_ANGLE_MIN) / tim561_angle_increment()).round() as usize
    }

    #[test]
    fn metadata_is_what_a_tim561_driver_reports() {
        let p = SimParams::default();
        let [front, rear] = Lidar::pair(&p);
        let scene = StaticScene::new(&room());
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let s = front.scan(&scene, Pose2::new(5.0, 5.0, 0.0), &[], 2.0, &mut rng);
        assert_eq!(s.ranges.len(), 811);
        assert_eq!(s.intensities.len(), 811);
        assert_eq!(s.angle_min, (-135f64).to_radians() as f32);
        assert_eq!(s.angle_max, 135f64.to_radians() as f32);
        assert_eq!(s.angle_increment, (270f64 / 810.0).to_radians() as f32);
        // angle_min + 810 increments lands on angle_max.
        let last = s.angle_min as f64 + 810.0 * s.angle_increment as f64;
        assert!((last - s.angle_max as f64).abs() < 1e-5);
        assert_eq!(s.scan_time, (1.0f64 / 15.0) as f32);
        // sick_tim's TiM5xx override value is 0.000061722 (= 1 / 16200 s, rounded).
        assert!((s.time_increment as f64 - 0.000061722).abs() < 1e-8);
        assert_eq!(s.time_increment, (1.0f64 / (15.0 * 1080.0)) as f32);
        assert_eq!((s.range_min, s.range_max), (0.05, 10.0));
        assert_eq!(s.frame_id, "laser_front");
        assert_eq!(rear.frame_id, "laser_rear");
        assert_eq!(rear.mount, Pose2::new(-0.45, -0.30, (-135f64).to_radians()));
        // A 10 × 10 room seen from its middle: every beam returns, within noise of the wall.
        assert!(s.ranges.iter().all(|r| r.is_finite() && *r <= 10.0));
    }

    #[test]
    fn wall_distances_are_analytic() {
        let p = noiseless();
        let l = bare(&p);
        let scene = StaticScene::new(&room());
        let pose = Pose2::new(3.0, 4.0, 0.0);
        let (r, _) = l.cast(&scene, pose, &[]);
        // Straight ahead (beam 405, angle 0): wall x = 10 at 7 m.
        assert_eq!(beam_of(0.0), 405);
        assert!((r[405] - 7.0).abs() < 1e-5);
        // +90°: wall y = 10 at 6 m; −90°: wall y = 0 at 4 m.
        assert!((r[beam_of(PI / 2.0)] - 6.0).abs() < 1e-5);
        assert!((r[beam_of(-PI / 2.0)] - 4.0).abs() < 1e-5);
        // Any beam at angle a toward the right wall: 7 / cos a (while it hits that wall).
        for i in (300..=500).step_by(7) {
            let a = TIM561_ANGLE_MIN + i as f64 * tim561_angle_increment();
            let side = if a > 0.0 {
                6.0 / a.sin()
            } else if a < 0.0 {
                4.0 / -a.sin()
            } else {
                f64::INFINITY
            };
            let expect = (7.0 / a.cos()).min(side);
            assert!(
                (r[i] - expect).abs() < 1e-4,
                "beam {i}: {} vs {expect}",
                r[i]
            );
        }
        // Far beyond range: +inf in the published scan.
        let big = World::new([0.0, 0.0, 30.0, 30.0], vec![]).unwrap();
        let s = l.scan(
            &StaticScene::new(&big),
            Pose2::new(15.0, 15.0, 0.0),
            &[],
            0.0,
            &mut ChaCha8Rng::seed_from_u64(0),
        );
        assert!(s.ranges.iter().all(|r| *r == f32::INFINITY));
    }

    #[test]
    fn pedestrian_circle_is_hit_at_its_analytic_distance() {
        let p = noiseless();
        let l = bare(&p);
        let scene = StaticScene::new(&room());
        let person = Obstacle::new(0, Vec2::new(5.0, 2.0), Vec2::zeros(), 0.3);
        let pose = Pose2::new(2.0, 2.0, 0.0);
        let (r, who) = l.cast(&scene, pose, &[person]);
        assert!((r[405] - 2.7).abs() < 1e-5);
        assert!(who[405]);
        // A beam at angle a hits the circle at d = x cos a − sqrt(ρ² − x² sin² a), x = 3.
        let inc = tim561_angle_increment();
        let half = (0.3f64 / 3.0).asin();
        let mut hits = 0;
        for i in 380..430 {
            let a = TIM561_ANGLE_MIN + i as f64 * inc;
            let disc = 0.09 - 9.0 * a.sin().powi(2);
            if disc > 1e-9 {
                let d = 3.0 * a.cos() - disc.sqrt();
                assert!((r[i] - d).abs() < 1e-4, "beam {i}: {} vs {d}", r[i]);
                hits += 1;
            } else if a.abs() > half + 1e-6 {
                assert!((r[i] - 8.0 / a.cos()).abs() < 1e-3, "beam {i} passes by");
                assert!(!who[i]);
            }
        }
        // 2α / inc beams see the person.
        assert_eq!(hits, ((2.0 * half) / inc).floor() as i32 + 1);
    }

    #[test]
    fn polygon_corner_distance_is_analytic() {
        let p = noiseless();
        let l = bare(&p);
        // A square pillar with a corner at (6, 6), seen from (2, 2) along the diagonal.
        let pillar = Polygon::new(vec![
            Vec2::new(6.0, 6.0),
            Vec2::new(7.0, 6.0),
            Vec2::new(7.0, 7.0),
            Vec2::new(6.0, 7.0),
        ]);
        let w = World::new([0.0, 0.0, 10.0, 10.0], vec![pillar]).unwrap();
        let scene = StaticScene::new(&w);
        let (r, _) = l.cast(&scene, Pose2::new(2.0, 2.0, 0.0), &[]);
        // Beam at exactly 45° (index 540) hits the corner at 4√2.
        assert_eq!(beam_of(PI / 4.0), 540);
        let a = TIM561_ANGLE_MIN + 540.0 * tim561_angle_increment();
        assert!((a - PI / 4.0).abs() < 1e-12);
        assert!((r[540] - 4.0 * 2f64.sqrt()).abs() < 1e-4, "{}", r[540]);
        // Its neighbours hit the two faces: below 45° the face y = 6, above it x = 6.
        let a1 = a + tim561_angle_increment();
        assert!((r[541] - 4.0 / a1.cos()).abs() < 1e-4);
        let a0 = a - tim561_angle_increment();
        assert!((r[539] - 4.0 / a0.sin()).abs() < 1e-4);
    }

    #[test]
    fn a_pedestrian_hides_another() {
        let p = noiseless();
        let l = bare(&p);
        let scene = StaticScene::new(&room());
        let near = Obstacle::new(1, Vec2::new(4.0, 5.0), Vec2::zeros(), 0.3);
        let far = Obstacle::new(2, Vec2::new(7.0, 5.0), Vec2::zeros(), 0.3);
        let pose = Pose2::new(2.0, 5.0, 0.0);
        let (alone, _) = l.cast(&scene, pose, &[far]);
        assert!((alone[405] - 4.7).abs() < 1e-5);
        // Order in the list must not matter.
        for people in [[near, far], [far, near]] {
            let (r, _) = l.cast(&scene, pose, &people);
            assert!((r[405] - 1.7).abs() < 1e-5);
            // The far person's silhouette (±3.4°) lies inside the near one's (±8.6°): no
            // beam reaches it.
            for (i, ri) in r.iter().enumerate().take(421).skip(390) {
                assert!(*ri < 2.0, "beam {i} sees past the near person: {ri}");
            }
        }
    }

    #[test]
    fn mounted_pair_sees_walls_where_they_are_and_noise_is_seeded() {
        let p = SimParams::default();
        let [front, rear] = Lidar::pair(&p);
        let scene = StaticScene::new(&room());
        let base = Pose2::new(5.0, 5.0, 0.0);
        let s1 = front.scan(&scene, base, &[], 0.0, &mut ChaCha8Rng::seed_from_u64(3));
        let s2 = front.scan(&scene, base, &[], 0.0, &mut ChaCha8Rng::seed_from_u64(3));
        let s3 = front.scan(&scene, base, &[], 0.0, &mut ChaCha8Rng::seed_from_u64(4));
        assert_eq!(s1, s2);
        assert_ne!(s1.ranges, s3.ranges);
        // Front sensor at (5.45, 5.30) yaw 45°: its beam at −45° (world 0°) hits x = 10 at 4.55.
        let i = beam_of(-PI / 4.0);
        assert!((s1.ranges[i] as f64 - 4.55).abs() < 0.1);
        // Noise statistics over the whole scan: residual std ≈ 0.02 m.
        let (truth, _) = front.cast(&scene, base.compose(&front.mount), &[]);
        let res: Vec<f64> = s1
            .ranges
            .iter()
            .zip(&truth)
            .map(|(r, t)| *r as f64 - t)
            .collect();
        let sd = (res.iter().map(|e| e * e).sum::<f64>() / res.len() as f64).sqrt();
        assert!((sd - 0.02).abs() < 0.003, "noise sd {sd}");
        // Rear sensor at (4.55, 4.70) yaw −135°: its beam at +135° (world 0°) hits x = 10.
        let s = rear.scan(&scene, base, &[], 0.0, &mut ChaCha8Rng::seed_from_u64(3));
        assert!((s.ranges[810] as f64 - 5.45).abs() < 0.1);
    }
}
