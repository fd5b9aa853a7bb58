//! Prints a fingerprint of the planner's whole state (node positions, parents, g, lmc, edge
//! counts, queue size, plans) after a scripted run: initial growth, pedestrians moving
//! (immediate and deferred repair), background growth, replans, a new goal. Two builds that
//! compute the same thing print the same lines; used to check that a speed-up changed no
//! result.
//!
//! `cargo run --release -p folla_planner --no-default-features --example fingerprint`

use folla_planner::{PlanOutcome, Planner, PlannerParams};
use folla_types::{GridMap, Obstacle, Polygon, Vec2, World};
use rand::{Rng, SeedableRng};

/// FNV-1a over 64-bit words.
struct Fnv(u64);

impl Fnv {
    fn word(&mut self, w: u64) {
        for b in w.to_le_bytes() {
            self.0 ^= u64::from(b);
            self.0 = self.0.wrapping_mul(0x100_0000_01b3);
        }
    }
    fn f(&mut self, x: f64) {
        self.word(x.to_bits());
    }
}

fn state(p: &Planner) -> String {
    let Some(r) = p.rrtx() else {
        return "no graph".into();
    };
    let mut h = Fnv(0xcbf2_9ce4_8422_2325);
    for v in 0..r.node_count() as u32 {
        let q = r.position(v);
        h.f(q.x);
        h.f(q.y);
        let (g, lmc) = r.costs(v);
        h.f(g);
        h.f(lmc);
        h.word(r.parent(v).map_or(u64::MAX, u64::from));
    }
    let s = r.stats();
    format!(
        "nodes {} edges {} queue {} pops {} scans {} hash {:016x}",
        s.nodes, s.edges, s.queue, s.work.pops, s.work.scans, h.0
    )
}

fn plan_line(p: &mut Planner, t: f64, at: Vec2) -> (String, Option<Vec2>) {
    match p.plan(t, at, 0.3).expect("plan") {
        PlanOutcome::Found(path) => {
            let mut h = Fnv(0xcbf2_9ce4_8422_2325);
            for w in &path.waypoints {
                h.f(w.x);
                h.f(w.y);
            }
            for q in path.trajectory.points() {
                h.f(q.t);
                h.f(q.position.x);
                h.f(q.position.y);
            }
            let next = path.trajectory.sample(t + 0.5).position;
            (
                format!(
                    "plan {} wp cost {:.12} hash {:016x}",
                    path.waypoints.len(),
                    path.cost,
                    h.0
                ),
                Some(next),
            )
        }
        other => (other.message(), None),
    }
}

fn script(name: &str, mut p: Planner, size: f64, deferred: bool) {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    p.set_goal(Vec2::new(size - 1.0, size / 2.0)).expect("goal");
    p.grow_initial();
    println!("{name}: initial {}", state(&p));
    let mut peds: Vec<Obstacle> = (0..10)
        .map(|i| {
            let a: f64 = rng.gen_range(0.0..std::f64::consts::TAU);
            let s: f64 = rng.gen_range(0.1..0.5);
            Obstacle::new(
                i,
                Vec2::new(
                    rng.gen_range(1.5..size - 1.5),
                    rng.gen_range(1.5..size - 1.5),
                ),
                Vec2::new(a.cos(), a.sin()) * s,
                0.3,
            )
        })
        .collect();
    let dt = 1.0 / 15.0;
    let mut robot = Vec2::new(0.6, size / 2.0);
    for k in 0..150 {
        for o in peds.iter_mut() {
            o.position += o.velocity * dt;
            if !(0.8..size - 0.8).contains(&o.position.x) {
                o.velocity.x = -o.velocity.x;
            }
            if !(0.8..size - 0.8).contains(&o.position.y) {
                o.velocity.y = -o.velocity.y;
            }
        }
        // Pedestrians come and go: the last one is seen only half of the time.
        let seen = if (k / 20) % 2 == 0 { 10 } else { 9 };
        if deferred {
            p.defer_obstacles(&peds[..seen]).expect("update");
        } else {
            let rep = p.update_obstacles(&peds[..seen]).expect("update");
            if k % 30 == 0 {
                println!("{name}: update {k} {rep:?}");
            }
        }
        p.grow_cycle();
        if k % 10 == 0 {
            let (line, next) = plan_line(&mut p, k as f64 * dt, robot);
            println!("{name}: k {k} {line} | {}", state(&p));
            if let Some(n) = next {
                robot = n;
            }
        }
    }
    p.set_goal(Vec2::new(1.0, 1.0)).expect("second goal");
    p.grow(500);
    let (line, _) = plan_line(&mut p, 20.0, robot);
    println!("{name}: new goal {line} | {}", state(&p));
}

fn main() {
    let room = World::new([0.0, 0.0, 10.0, 10.0], vec![]).expect("room");
    let grid = GridMap::from_world(&room, 0.05).expect("grid");
    for deferred in [false, true] {
        let tag = if deferred { "deferred" } else { "immediate" };
        let p = Planner::from_grid(PlannerParams::default(), &grid).expect("planner");
        script(&format!("grid room {tag}"), p, 10.0, deferred);
    }
    let pillar = Polygon::new(vec![
        Vec2::new(4.0, 4.0),
        Vec2::new(5.0, 4.0),
        Vec2::new(5.0, 6.5),
        Vec2::new(4.0, 6.5),
    ]);
    let world = World::new([0.0, 0.0, 10.0, 10.0], vec![pillar]).expect("world");
    let grid = GridMap::from_world(&world, 0.05).expect("grid");
    let p = Planner::from_grid(PlannerParams::default(), &grid).expect("planner");
    script("grid pillar immediate", p, 10.0, false);
    let p = Planner::from_world(PlannerParams::default(), world).expect("planner");
    script("world pillar immediate", p, 10.0, false);
}
