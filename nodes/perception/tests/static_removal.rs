//! Static structure removal with and without a map: no tracks on walls or the pillar, people
//! next to walls still seen.

mod common;

use common::{sweeps, Ped, SCAN_RATE};
use folla_perception::{Perception, PerceptionParams};
use folla_types::{GridMap, Polygon, Pose2, Vec2, World};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

fn hallway_with_pillar() -> World {
    let pillar = Polygon::new(vec![
        Vec2::new(4.0, 0.0),
        Vec2::new(5.0, 0.0),
        Vec2::new(5.0, 1.0),
        Vec2::new(4.0, 1.0),
    ]);
    World::new([0.0, 0.0, 10.0, 5.0], vec![pillar]).unwrap()
}

/// Drives the wheelchair along the hallway for 4 s; returns the most tracks alive at once
/// and the most obstacles published at once.
fn empty_run(perception: &mut Perception, world: &World, peds: &[Ped]) -> (usize, usize) {
    let walls = world.segments();
    let mut rng = ChaCha8Rng::seed_from_u64(21);
    let (mut most_tracks, mut most_obs) = (0, 0);
    for k in 0..(4.0 * SCAN_RATE) as usize {
        let t = k as f64 / SCAN_RATE;
        let base = Pose2::new(
            0.6 + 0.4 * t,
            2.0 + 0.3 * (0.7 * t).sin(),
            0.2 * (0.5 * t).sin(),
        );
        let truth: Vec<(Vec2, f64)> = peds.iter().map(|p| (p.at(t), p.radius)).collect();
        let s = sweeps(&base, &truth, &walls, 0.02, &mut rng);
        let obs = perception.update(t, &s).unwrap();
        most_tracks = most_tracks.max(perception.tracks().len());
        most_obs = most_obs.max(obs.len());
    }
    (most_tracks, most_obs)
}

#[test]
fn with_the_map_walls_and_pillar_leave_nothing() {
    let world = hallway_with_pillar();
    let mut p = Perception::new(PerceptionParams::default()).unwrap();
    p.set_map(&GridMap::from_world(&world, 0.05).unwrap());
    let (tracks, obs) = empty_run(&mut p, &world, &[]);
    assert_eq!((tracks, obs), (0, 0));
    let s = p.stats();
    assert!(s.input_points > 1000);
    assert_eq!(s.candidate_points, 0, "{s:?}");
}

#[test]
fn with_the_map_and_the_segment_filter_walls_leave_nothing() {
    let world = hallway_with_pillar();
    let params = PerceptionParams {
        straight_segment_filter_with_map: true,
        ..PerceptionParams::default()
    };
    let mut p = Perception::new(params).unwrap();
    p.set_map(&GridMap::from_world(&world, 0.05).unwrap());
    assert_eq!(empty_run(&mut p, &world, &[]), (0, 0));
}

#[test]
fn without_a_map_long_walls_leave_nothing() {
    // No pillar: unoccluded, the pillar's faces are walls too, but see the known limitation
    // in tests/accuracy.rs when people hide most of it.
    let world = World::new([0.0, 0.0, 10.0, 5.0], vec![]).unwrap();
    let mut p = Perception::new(PerceptionParams::default()).unwrap();
    assert!(!p.has_map());
    assert_eq!(empty_run(&mut p, &world, &[]), (0, 0));
    let world = hallway_with_pillar();
    let mut p = Perception::new(PerceptionParams::default()).unwrap();
    assert_eq!(empty_run(&mut p, &world, &[]).1, 0, "the unoccluded pillar");
}

#[test]
fn without_any_static_filter_walls_do_make_ghosts() {
    // The test above can fail: with both filters off, the walls turn into tracks.
    let world = hallway_with_pillar();
    let params = PerceptionParams {
        straight_segment_filter: false,
        ..PerceptionParams::default()
    };
    let mut p = Perception::new(params).unwrap();
    let (_, obs) = empty_run(&mut p, &world, &[]);
    assert!(obs > 0);
}

#[test]
fn a_person_walking_along_a_wall_is_still_tracked() {
    // Centre 0.40 m from the wall y = 5 (bodies 0.10 m apart), walking +x.
    let world = hallway_with_pillar();
    let ped = Ped::new(2.0, 4.6, 0.3, 0.0);
    for with_map in [true, false] {
        let mut p = Perception::new(PerceptionParams::default()).unwrap();
        if with_map {
            p.set_map(&GridMap::from_world(&world, 0.05).unwrap());
        }
        let walls = world.segments();
        let mut rng = ChaCha8Rng::seed_from_u64(2);
        let mut seen = 0;
        for k in 0..(4.0 * SCAN_RATE) as usize {
            let t = k as f64 / SCAN_RATE;
            let s = sweeps(
                &Pose2::new(1.0, 2.0, 0.0),
                &[(ped.at(t), 0.3)],
                &walls,
                0.02,
                &mut rng,
            );
            let obs = p.update(t, &s).unwrap();
            assert!(
                obs.len() <= 1,
                "map {with_map}: ghosts at t = {t:.2}: {obs:?}"
            );
            if t >= 1.0 {
                let o = obs
                    .first()
                    .unwrap_or_else(|| panic!("map {with_map}: lost at {t:.2}"));
                assert!(
                    (o.position - ped.at(t)).norm() < 0.12,
                    "map {with_map}: {o:?}"
                );
                seen += 1;
            }
        }
        assert!(seen > 40);
    }
}
