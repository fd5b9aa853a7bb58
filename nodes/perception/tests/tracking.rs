//! The tracker on synthetic lidar trajectories: crossing pedestrians keep their ids, a hidden
//! one gets its id back, velocity estimates converge.

mod common;

use common::{nearest, sweeps, Ped, SCAN_RATE};
use folla_perception::{Perception, PerceptionParams};
use folla_types::{Obstacle, Pose2, Vec2};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// Runs `peds` for `duration` s in free space; `hidden(k, t)` removes pedestrian k from the
/// lidars' view. Returns, per cycle, the time and the published obstacles.
fn run(
    peds: &[Ped],
    duration: f64,
    seed: u64,
    hidden: impl Fn(usize, f64) -> bool,
) -> Vec<(f64, Vec<Obstacle>)> {
    let mut perception = Perception::new(PerceptionParams::default()).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let base = Pose2::new(0.0, 0.0, 0.0);
    let steps = (duration * SCAN_RATE) as usize;
    (0..steps)
        .map(|k| {
            let t = k as f64 / SCAN_RATE;
            let visible: Vec<(Vec2, f64)> = peds
                .iter()
                .enumerate()
                .filter(|(i, _)| !hidden(*i, t))
                .map(|(_, p)| (p.at(t), p.radius))
                .collect();
            let s = sweeps(&base, &visible, &[], 0.02, &mut rng);
            (t, perception.update(t, &s).unwrap())
        })
        .collect()
}

#[test]
fn two_pedestrians_crossing_keep_their_ids() {
    // A walks +y along x = 3, B walks −x along y = 0; closest approach 0.71 m between centres
    // (0.11 m between bodies) at t = 5 s, where their points merge into one cluster.
    for seed in 0..4 {
        let peds = [Ped::new(3.0, -2.0, 0.0, 0.5), Ped::new(6.0, 0.0, -0.5, 0.0)];
        let log = run(&peds, 10.0, seed, |_, _| false);
        let mut ids: [Option<u32>; 2] = [None, None];
        let mut matched = [0usize; 2];
        let mut cycles = 0;
        for (t, obs) in &log {
            if *t < 0.5 {
                continue;
            }
            cycles += 1;
            for (k, p) in peds.iter().enumerate() {
                if let Some(o) = nearest(obs, p.at(*t), 0.3) {
                    matched[k] += 1;
                    match ids[k] {
                        None => ids[k] = Some(o.id),
                        Some(id) => assert_eq!(
                            id, o.id,
                            "seed {seed}: pedestrian {k} changed id at t = {t:.2}"
                        ),
                    }
                }
            }
        }
        assert_ne!(ids[0], ids[1], "seed {seed}");
        for (k, m) in matched.iter().enumerate() {
            assert!(
                *m as f64 >= 0.95 * cycles as f64,
                "seed {seed}: pedestrian {k} matched in {m} of {cycles} cycles"
            );
        }
    }
}

#[test]
fn two_pedestrians_passing_head_on_keep_their_ids() {
    // Opposite directions on lanes 0.7 m apart (thesis Sim 2 style).
    let peds = [Ped::new(1.5, 2.0, 0.4, 0.0), Ped::new(5.5, 2.7, -0.4, 0.0)];
    let log = run(&peds, 10.0, 9, |_, _| false);
    let mut ids: [Option<u32>; 2] = [None, None];
    for (t, obs) in log.iter().filter(|(t, _)| *t >= 0.5) {
        for (k, p) in peds.iter().enumerate() {
            let o = nearest(obs, p.at(*t), 0.3);
            let o = o.unwrap_or_else(|| panic!("pedestrian {k} lost at t = {t:.2}"));
            assert_eq!(*ids[k].get_or_insert(o.id), o.id, "id swap at t = {t:.2}");
        }
    }
    assert_ne!(ids[0], ids[1]);
}

#[test]
fn a_pedestrian_hidden_for_a_second_gets_its_id_back() {
    let peds = [Ped::new(-2.0, 3.0, 0.5, 0.0), Ped::new(2.0, -3.0, 0.0, 0.2)];
    let hidden = |k: usize, t: f64| k == 0 && (2.0..3.0).contains(&t);
    let log = run(&peds, 5.0, 1, hidden);
    let id_before = log
        .iter()
        .filter(|(t, _)| (1.5..2.0).contains(t))
        .map(|(t, obs)| nearest(obs, peds[0].at(*t), 0.2).expect("seen before").id)
        .collect::<Vec<_>>();
    let id_after = log
        .iter()
        .filter(|(t, _)| (3.2..5.0).contains(t))
        .map(|(t, obs)| nearest(obs, peds[0].at(*t), 0.2).expect("seen after").id)
        .collect::<Vec<_>>();
    assert!(!id_before.is_empty() && !id_after.is_empty());
    assert!(id_before
        .iter()
        .chain(&id_after)
        .all(|&id| id == id_before[0]));
    // While hidden, the track coasts on its prediction (published ≤ publish_coast_time).
    for (t, obs) in log.iter().filter(|(t, _)| (2.0..2.9).contains(t)) {
        let o = nearest(obs, peds[0].at(*t), 0.25);
        assert!(
            o.is_some_and(|o| o.id == id_before[0]),
            "not coasting at t = {t:.2}"
        );
    }
    // The other pedestrian was never disturbed and has another id.
    let other: Vec<u32> = log
        .iter()
        .filter(|(t, _)| *t > 0.5)
        .map(|(t, obs)| nearest(obs, peds[1].at(*t), 0.2).expect("seen").id)
        .collect();
    assert!(other.iter().all(|&id| id == other[0] && id != id_before[0]));
}

#[test]
fn velocity_estimates_converge() {
    let peds = [
        Ped::new(2.0, 1.0, 0.4, 0.0),
        Ped::new(-1.0, -3.0, 0.3, 0.3),
        Ped::new(-3.0, 2.0, 0.0, -0.15),
    ];
    let log = run(&peds, 6.0, 4, |_, _| false);
    for (k, p) in peds.iter().enumerate() {
        // (RMS, max) of the velocity error over a time window.
        let err_at = |from: f64, to: f64| -> (f64, f64) {
            let errs: Vec<f64> = log
                .iter()
                .filter(|(t, _)| (from..to).contains(t))
                .map(|(t, obs)| {
                    let o = nearest(obs, p.at(*t), 0.3).expect("tracked");
                    (o.velocity - p.velocity).norm()
                })
                .collect();
            let rms = (errs.iter().map(|e| e * e).sum::<f64>() / errs.len() as f64).sqrt();
            (rms, errs.iter().copied().fold(0.0, f64::max))
        };
        let (early, _) = err_at(1.0, 1.5);
        let (late, late_max) = err_at(4.0, 6.0);
        assert!(
            early < 0.12,
            "pedestrian {k}: velocity RMS error {early} m/s after 1 s"
        );
        assert!(
            late < 0.05,
            "pedestrian {k}: velocity RMS error {late} m/s after 4 s"
        );
        assert!(
            late_max < 0.1,
            "pedestrian {k}: velocity error {late_max} m/s after 4 s"
        );
    }
}
