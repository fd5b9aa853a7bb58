//! Occlusion on ray-cast scans (two TiM561 in a walled room): a pedestrian walking behind a
//! standing one stays published, with its id, for as long as they are hidden (up to
//! `occluded_coast_time`), while one who vanishes in plain view, the lidars seeing the wall
//! behind their place, is dropped after `publish_coast_time` as before.

mod common;

use common::{nearest, sweeps, visible_beams, Ped, SCAN_RATE};
use folla_perception::{Perception, PerceptionParams};
use folla_types::{Obstacle, Pose2, Vec2, World};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

const SEED: u64 = 5;

/// One run in a 14 × 12 m room with the chair standing at the origin. `shown(k, t)`: whether
/// pedestrian k is in the world at t (if not, the lidars see what is behind their place).
/// Returns per cycle the time, the published obstacles and the beams that hit pedestrian 0.
fn run(
    peds: &[Ped],
    duration: f64,
    params: &PerceptionParams,
    shown: impl Fn(usize, f64) -> bool,
) -> Vec<(f64, Vec<Obstacle>, usize)> {
    let world = World::new([-4.0, -5.0, 10.0, 7.0], vec![]).unwrap();
    let walls = world.segments();
    let mut perception = Perception::new(params.clone()).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(SEED);
    let base = Pose2::new(0.0, 0.0, 0.0);
    (0..(duration * SCAN_RATE) as usize)
        .map(|k| {
            let t = k as f64 / SCAN_RATE;
            let present: Vec<(Vec2, f64)> = peds
                .iter()
                .enumerate()
                .filter(|(i, _)| shown(*i, t))
                .map(|(_, p)| (p.at(t), p.radius))
                .collect();
            let beams = if shown(0, t) {
                visible_beams(&base, &present, &walls, 0)
            } else {
                0
            };
            let s = sweeps(&base, &present, &walls, 0.02, &mut rng);
            (t, perception.update(t, &s).unwrap(), beams)
        })
        .collect()
}

#[test]
fn a_pedestrian_walking_behind_another_stays_published_with_its_id() {
    // B stands 2.4 m ahead-left of the front lidar, where the rear one does not look; A
    // crosses behind B at 0.5 m/s, 5.5 m from that lidar, square to its line of sight.
    let peds = [
        Ped::new(6.46, 0.92, -0.2525, 0.4315),
        Ped::new(2.5, 1.5, 0.0, 0.0),
    ];
    let params = PerceptionParams::default();
    let log = run(&peds, 9.0, &params, |_, _| true);
    let hidden: Vec<f64> = log
        .iter()
        .filter(|(t, _, beams)| *t > 2.0 && *beams == 0)
        .map(|(t, _, _)| *t)
        .collect();
    let (from, to) = (hidden[0], hidden[hidden.len() - 1]);
    assert!(
        to - from > params.publish_coast_time + 0.3,
        "A is hidden from {from:.2} to {to:.2} s: too short to tell the rules apart"
    );
    assert!(
        to - from < params.occluded_coast_time,
        "A is hidden from {from:.2} to {to:.2} s: longer than occluded_coast_time"
    );
    let id = |t: f64, obs: &[Obstacle]| {
        nearest(obs, peds[0].at(t), 0.3)
            .unwrap_or_else(|| panic!("A not published at t = {t:.2} (hidden {from:.2}–{to:.2})"))
            .id
    };
    let ids: Vec<u32> = log
        .iter()
        .filter(|(t, _, _)| *t > 1.0 && *t < to + 1.0)
        .map(|(t, obs, _)| id(*t, obs))
        .collect();
    assert!(ids.iter().all(|&i| i == ids[0]), "A changed id: {ids:?}");
    eprintln!(
        "A hidden behind B from {from:.2} to {to:.2} s, published throughout as id {}",
        ids[0]
    );
    // Without the occlusion credit A drops out while still behind B.
    let blind = PerceptionParams {
        occluded_coast_time: params.publish_coast_time,
        ..params.clone()
    };
    let dropped = run(&peds, 9.0, &blind, |_, _| true)
        .iter()
        .filter(|(t, obs, _)| {
            (from..=to).contains(t) && nearest(obs, peds[0].at(*t), 0.3).is_none()
        })
        .count();
    assert!(dropped > 0, "the test cannot tell the rules apart");
}

#[test]
fn a_pedestrian_gone_in_plain_view_is_dropped_after_the_coast_time() {
    // A walks across 4 m ahead and is taken out of the world at 3 s: the wall behind shows.
    let peds = [Ped::new(4.0, -1.0, 0.0, 0.3)];
    let params = PerceptionParams::default();
    let gone_at = 3.0;
    let log = run(&peds, 6.0, &params, |_, t| t < gone_at);
    for (t, obs, _) in &log {
        let published = nearest(obs, peds[0].at(*t), 0.3).is_some();
        if *t > 1.0 && *t < gone_at + params.publish_coast_time - 0.1 {
            assert!(published, "A not coasting at t = {t:.2}");
        }
        if *t > gone_at + params.publish_coast_time + 0.1 {
            assert!(
                !published,
                "A, gone in plain view, still published at t = {t:.2}"
            );
        }
    }
}
