//! Bad input never panics: invalid readings are skipped, malformed scans refused, bad stamps
//! refused without harm.

mod common;

use common::{cast_ranges, raw, sweeps, SCAN_RATE};
use folla_perception::{
    points_to_sweep, scan_to_sweep, Perception, PerceptionError, PerceptionParams, ScanError, Sweep,
};
use folla_types::{Pose2, Vec2};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn person_scan(rng: &mut ChaCha8Rng) -> Vec<f32> {
    cast_ranges(
        &Pose2::default(),
        &[(Vec2::new(2.0, 0.5), 0.3)],
        &[],
        0.02,
        rng,
    )
}

#[test]
fn nan_inf_and_negative_ranges_are_skipped_and_the_person_still_found() {
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let mut p = Perception::new(PerceptionParams::default()).unwrap();
    let mut obs = Vec::new();
    for k in 0..10 {
        let mut ranges = person_scan(&mut rng);
        // Spoil a third of the beams, person included.
        for r in ranges.iter_mut() {
            match rng.gen_range(0..9) {
                0 => *r = f32::NAN,
                1 => *r = f32::NEG_INFINITY,
                2 => *r = -rng.gen_range(0.0..5.0),
                _ => {}
            }
        }
        let sweep = scan_to_sweep(&raw(&ranges), &Pose2::default()).unwrap();
        assert!(sweep.skipped.nan > 0 && sweep.skipped.negative > 0 && sweep.skipped.no_return > 0);
        assert_eq!(
            sweep.skipped.invalid(),
            sweep.skipped.nan + sweep.skipped.negative
        );
        assert!(sweep
            .points
            .iter()
            .all(|q| q.x.is_finite() && q.y.is_finite()));
        obs = p.update(k as f64 / SCAN_RATE, &[sweep]).unwrap();
    }
    assert_eq!(obs.len(), 1);
    assert!((obs[0].position - Vec2::new(2.0, 0.5)).norm() < 0.1);
}

#[test]
fn a_count_mismatch_is_a_typed_error() {
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    let ranges = person_scan(&mut rng);
    let short = &ranges[..ranges.len() - 1];
    assert_eq!(
        scan_to_sweep(&raw(short), &Pose2::default()),
        Err(ScanError::CountMismatch {
            got: 810,
            expected: 811
        })
    );
    let mut long = ranges.clone();
    long.push(1.0);
    assert!(matches!(
        scan_to_sweep(&raw(&long), &Pose2::default()),
        Err(ScanError::CountMismatch { got: 812, .. })
    ));
    assert!(matches!(
        scan_to_sweep(&raw(&[]), &Pose2::default()),
        Err(ScanError::CountMismatch { got: 0, .. })
    ));
}

#[test]
fn garbage_scans_never_panic() {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let specials = [
        f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
        0.0,
        -0.0,
        1e-300,
        -1e300,
        1e300,
        f64::MIN_POSITIVE,
    ];
    let mut p = Perception::new(PerceptionParams::default()).unwrap();
    for k in 0..500 {
        let pick = |rng: &mut ChaCha8Rng| {
            if rng.gen_bool(0.3) {
                specials[rng.gen_range(0..specials.len())]
            } else {
                rng.gen_range(-10.0..10.0)
            }
        };
        let n = rng.gen_range(0..50);
        let ranges: Vec<f32> = (0..n).map(|_| pick(&mut rng) as f32).collect();
        let scan = folla_perception::RawScan {
            angle_min: pick(&mut rng),
            angle_max: pick(&mut rng),
            angle_increment: pick(&mut rng),
            range_min: pick(&mut rng),
            range_max: pick(&mut rng),
            ranges: &ranges,
        };
        let pose = Pose2::new(pick(&mut rng), pick(&mut rng), pick(&mut rng));
        if let Ok(sweep) = scan_to_sweep(&scan, &pose) {
            // Whatever came through is finite and usable.
            assert!(sweep
                .points
                .iter()
                .all(|q| q.x.is_finite() && q.y.is_finite()));
            let obs = p.update(k as f64 * 0.01, &[sweep]).unwrap();
            assert!(obs.iter().all(|o| o.validate().is_ok()));
        }
    }
}

#[test]
fn non_finite_points_in_a_sweep_are_dropped() {
    let pts = [
        Vec2::new(f64::NAN, 1.0),
        Vec2::new(1.0, f64::INFINITY),
        Vec2::new(2.0, 0.0),
    ];
    let s = points_to_sweep(&pts, &Pose2::default(), false).unwrap();
    assert_eq!((s.points.len(), s.skipped.no_return), (1, 2));
    assert_eq!(
        points_to_sweep(&pts, &Pose2::new(0.0, f64::NAN, 0.0), false),
        Err(ScanError::BadSensorPose)
    );
    // A hand-built sweep with NaN points (the library's own converters never make one).
    let bad = Sweep {
        origin: Vec2::new(f64::NAN, 0.0),
        points: pts.to_vec(),
        ordered: true,
        ..Sweep::default()
    };
    let mut p = Perception::new(PerceptionParams::default()).unwrap();
    for k in 0..5 {
        let obs = p
            .update(k as f64, &[bad.clone(), Sweep::default()])
            .unwrap();
        assert!(obs.iter().all(|o| o.validate().is_ok()));
    }
    assert_eq!(p.stats().non_finite_points, 2);
    assert!(p.update(6.0, &[]).unwrap().is_empty());
}

#[test]
fn bad_stamps_are_refused_and_the_core_keeps_working() {
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    let mut p = Perception::new(PerceptionParams::default()).unwrap();
    let base = Pose2::default();
    let person = [(Vec2::new(2.0, 1.0), 0.3)];
    for k in 0..5 {
        p.update(
            1.0 + k as f64 / SCAN_RATE,
            &sweeps(&base, &person, &[], 0.02, &mut rng),
        )
        .unwrap();
    }
    let s = sweeps(&base, &person, &[], 0.02, &mut rng);
    assert!(matches!(
        p.update(0.5, &s),
        Err(PerceptionError::TimeWentBackwards { .. })
    ));
    assert!(matches!(
        p.update(f64::NAN, &s),
        Err(PerceptionError::NonFiniteStamp(_))
    ));
    let obs = p.update(1.4, &s).unwrap();
    assert_eq!(obs.len(), 1);
    let id = obs[0].id;
    // After a reset (simulator restarted), time may start over.
    p.reset();
    assert!(p.tracks().is_empty());
    let mut obs = Vec::new();
    for k in 0..4 {
        obs = p
            .update(
                k as f64 / SCAN_RATE,
                &sweeps(&base, &person, &[], 0.02, &mut rng),
            )
            .unwrap();
    }
    assert_eq!(obs.len(), 1);
    assert!(obs[0].id > id, "ids never reused");
}
