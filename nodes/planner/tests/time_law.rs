//! The time law on planner paths: limits respected, continuous, correct from a non-zero
//! start speed and on paths too short to reach the cruise speed.

use folla_planner::{time_law, PlanOutcome, Planner, PlannerParams, TvpLimits};
use folla_types::{Vec2, World};
use proptest::prelude::*;

const LIM: TvpLimits = TvpLimits {
    cruise_speed: 0.5,
    acceleration: 0.25,
};
const TAU: f64 = 0.2;

fn polyline() -> impl Strategy<Value = Vec<Vec2>> {
    prop::collection::vec((-5.0..5.0f64, -5.0..5.0f64), 1..8)
        .prop_map(|v| v.into_iter().map(|(x, y)| Vec2::new(x, y)).collect())
}

fn length(w: &[Vec2]) -> f64 {
    w.windows(2).map(|p| (p[1] - p[0]).norm()).sum()
}

proptest! {
    #[test]
    fn limits_continuity_and_end(wp in polyline(), v0 in 0.0..0.9f64, t0 in -10.0..1000.0f64) {
        let tl = time_law(&wp, t0, v0, LIM, TAU).unwrap();
        let pts = tl.trajectory.points();
        let l = length(&wp);
        let a = LIM.acceleration;
        // Starts at the first waypoint, at t0, with the current speed (if the path is long
        // enough to move at all).
        prop_assert!((pts[0].position - wp[0]).norm() < 1e-9);
        prop_assert!((pts[0].t - t0).abs() < 1e-9);
        if l > 1e-6 {
            prop_assert!((pts[0].velocity.norm() - v0).abs() < 1e-9);
        }
        // Ends at rest at the last waypoint.
        let last = pts[pts.len() - 1];
        prop_assert!((last.position - wp[wp.len() - 1]).norm() < 1e-6);
        prop_assert_eq!(last.velocity, Vec2::zeros());
        let stop_ok = v0 * v0 / (2.0 * a) <= l;
        let a_max = if stop_ok { a } else { v0 * v0 / (2.0 * l.max(1e-12)) };
        let v_max = LIM.cruise_speed.max(v0);
        for w in pts.windows(2) {
            let dt = w[1].t - w[0].t;
            prop_assert!(dt > 0.0 && dt <= TAU + 1e-9);
            let (s0, s1) = (w[0].velocity.norm(), w[1].velocity.norm());
            prop_assert!(s1 <= v_max + 1e-9, "speed {} above {}", s1, v_max);
            // Speed changes by at most a·dt (continuous speed, bounded acceleration).
            prop_assert!((s1 - s0).abs() <= a_max * dt + 1e-9, "Δv {} over {} s", s1 - s0, dt);
            // Positions move continuously, never faster than the top speed.
            prop_assert!((w[1].position - w[0].position).norm() <= v_max * dt + 1e-9);
        }
        prop_assert_eq!(tl.profile.decel_limit_exceeded, !stop_ok && v0 * v0 / (2.0 * l) > a * (1.0 + 1e-12));
    }

    #[test]
    fn short_paths_are_triangles(l in 0.01..0.99f64) {
        // From rest, reaching 0.5 m/s and stopping needs 2 · 0.5²/(2 · 0.25) = 1 m.
        let wp = [Vec2::zeros(), Vec2::new(l, 0.0)];
        let tl = time_law(&wp, 0.0, 0.0, LIM, TAU).unwrap();
        prop_assert!(tl.profile.triangular);
        let vp = (LIM.acceleration * l).sqrt();
        prop_assert!((tl.profile.peak_speed - vp).abs() < 1e-9);
        prop_assert!((tl.profile.duration - 2.0 * vp / LIM.acceleration).abs() < 1e-9);
        let top = tl.trajectory.points().iter().map(|p| p.velocity.norm()).fold(0.0, f64::max);
        prop_assert!(top <= vp + 1e-9 && top < LIM.cruise_speed);
    }

    #[test]
    fn from_a_speed_above_cruise_it_brakes_to_cruise(v0 in 0.51..0.9f64) {
        let wp = [Vec2::zeros(), Vec2::new(10.0, 0.0)];
        let tl = time_law(&wp, 0.0, v0, LIM, TAU).unwrap();
        let pts = tl.trajectory.points();
        // Speed never rises, reaches cruise after (v0 - vc)/a.
        for w in pts.windows(2) {
            prop_assert!(w[1].velocity.norm() <= w[0].velocity.norm() + 1e-9);
        }
        let t_c = (v0 - LIM.cruise_speed) / LIM.acceleration;
        let at = tl.trajectory.sample(t_c + 0.5).velocity.norm();
        prop_assert!((at - LIM.cruise_speed).abs() < 1e-6);
    }
}

#[test]
fn replan_from_a_moving_wheelchair_keeps_its_speed() {
    let world = World::new([0.0, 0.0, 10.0, 5.0], vec![]).unwrap();
    let mut p = Planner::from_world(PlannerParams::default(), world).unwrap();
    p.set_goal(Vec2::new(7.0, 2.0)).unwrap();
    p.grow(1500);
    let PlanOutcome::Found(path) = p.plan(12.0, Vec2::new(0.5, 2.0), 0.4).unwrap() else {
        panic!()
    };
    let pts = path.trajectory.points();
    assert_eq!(pts[0].t, 12.0);
    assert!((pts[0].velocity.norm() - 0.4).abs() < 1e-9);
    assert!((pts[0].position - Vec2::new(0.5, 2.0)).norm() < 1e-12);
    assert!(
        (pts[1].velocity.norm() - 0.45).abs() < 1e-9,
        "accelerates at 0.25 m/s²"
    );
    assert!((pts[pts.len() - 1].position - Vec2::new(7.0, 2.0)).norm() < 1e-9);
    assert!((path.trajectory.length() - path.length).abs() < 0.05);
}
