//! Social-force pedestrians keep apart from each other and from the wheelchair, in crowds.

use folla_sim::{Scenario, SimEvent, SimParams, Simulation};
use folla_types::Twist2;
use std::path::Path;

struct Separation {
    min_pair_gap: f64,
    min_robot_gap: f64,
    min_wall_gap: f64,
}

/// Drives the wheelchair straight along +x at `v` through `scenario` for `secs` seconds and
/// measures, every 0.1 s, the least gap (centre distance minus radii) between pedestrians,
/// to the wheelchair and to the walls.
fn drive_through(scenario: &Scenario, v: f64, secs: f64) -> Separation {
    let params = SimParams::default();
    let mut sim = Simulation::new(scenario, params.clone()).unwrap();
    let mut sep = Separation {
        min_pair_gap: f64::INFINITY,
        min_robot_gap: f64::INFINITY,
        min_wall_gap: f64::INFINITY,
    };
    let steps = (secs * 10.0) as usize;
    for k in 0..steps {
        let t = k as f64 * 0.1;
        sim.set_command(t, Twist2::new(v, 0.0));
        let outs = sim.advance_to(t + 0.1);
        if outs.iter().any(|o| matches!(o, SimEvent::Ended { .. })) {
            break;
        }
        let peds = sim.crowd().obstacles();
        let c = sim.wheelchair().pose().position();
        for (i, a) in peds.iter().enumerate() {
            sep.min_robot_gap = sep
                .min_robot_gap
                .min((a.position - c).norm() - a.radius - params.robot_radius);
            sep.min_wall_gap = sep
                .min_wall_gap
                .min(sim.world().clearance(a.position) - a.radius);
            for b in &peds[..i] {
                sep.min_pair_gap = sep
                    .min_pair_gap
                    .min((a.position - b.position).norm() - a.radius - b.radius);
            }
        }
    }
    sep
}

fn scenario(name: &str) -> Scenario {
    let p = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../scenarios")
        .join(format!("{name}.yaml"));
    Scenario::load(&p).unwrap()
}

#[test]
fn dense_crowd_keeps_apart_while_the_wheelchair_drives_through() {
    let s = scenario("dense_crowd");
    assert!(s.pedestrians.len() >= 15);
    let sep = drive_through(&s, 0.5, 20.0);
    println!(
        "dense_crowd: pair gap {:.3} m, wheelchair gap {:.3} m, wall gap {:.3} m",
        sep.min_pair_gap, sep.min_robot_gap, sep.min_wall_gap
    );
    assert!(
        sep.min_pair_gap > 0.0,
        "pedestrians overlap: {}",
        sep.min_pair_gap
    );
    assert!(
        sep.min_robot_gap > 0.0,
        "wheelchair hit someone: {}",
        sep.min_robot_gap
    );
    assert!(
        sep.min_wall_gap > 0.0,
        "someone in a wall: {}",
        sep.min_wall_gap
    );
}

#[test]
fn crossing_flows_and_standing_group_make_way() {
    for name in ["crossing_flows", "standing_group", "pillar_people"] {
        let s = scenario(name);
        let sep = drive_through(&s, 0.5, 20.0);
        println!(
            "{name}: pair gap {:.3} m, wheelchair gap {:.3} m, wall gap {:.3} m",
            sep.min_pair_gap, sep.min_robot_gap, sep.min_wall_gap
        );
        assert!(
            sep.min_pair_gap > 0.0,
            "{name}: overlap {}",
            sep.min_pair_gap
        );
        assert!(sep.min_robot_gap > 0.0, "{name}: hit {}", sep.min_robot_gap);
    }
}

#[test]
fn random_social_force_crowds_keep_apart() {
    let specs = folla_sim::random_scenarios(folla_sim::scenario::RandomSpec { count: 12, seed: 3 });
    let mut checked = 0;
    for s in specs
        .iter()
        .filter(|s| s.pedestrian_model == folla_sim::PedestrianModel::SocialForce)
    {
        let sep = drive_through(s, 0.5, 15.0);
        assert!(
            sep.min_pair_gap > 0.0,
            "{}: overlap {}",
            s.name,
            sep.min_pair_gap
        );
        assert!(
            sep.min_robot_gap > 0.0,
            "{}: hit {}",
            s.name,
            sep.min_robot_gap
        );
        checked += 1;
    }
    assert!(checked >= 3, "only {checked} social-force crowds generated");
}
