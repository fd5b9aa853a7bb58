//! Prints a fingerprint of the controller's closed-loop behaviour: for each crowd size and
//! parameter variant, a hash of every command's bits, statuses and solver figures over a
//! 150-step closed loop (the bench's). Two builds that compute the same thing print the same
//! lines; used to check that a refactor or a speed-up changed no result.
//!
//! `cargo run --release -p folla_controller --no-default-features --example controller_fingerprint`

use folla_controller::{Controller, ControllerParams};
use folla_types::{Obstacle, Pose2, Twist2, World};

#[path = "../benches/scene/room_crowd.rs"]
mod room_crowd;
use room_crowd::{crowd, trajectory};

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

fn closed_loop(n: usize, params: ControllerParams) -> String {
    let mut c = Controller::new(params).expect("params");
    let world = World::new([0.0, 0.0, 14.0, 8.0], vec![]).expect("world");
    c.set_world(&world, 0.05).expect("map");
    c.set_trajectory(trajectory());
    let peds0 = crowd(n);
    let mut pose = Pose2::new(0.5, 4.0, 0.0);
    let mut tw = Twist2::new(0.0, 0.0);
    let mut h = Fnv(0xcbf2_9ce4_8422_2325);
    let mut braking = 0;
    for k in 0..150 {
        let t = k as f64 * 0.2;
        let peds: Vec<Obstacle> = peds0
            .iter()
            .map(|o| Obstacle {
                position: o.predict(t),
                ..*o
            })
            .collect();
        let out = c.step(t, pose, tw, t, &peds);
        h.f(out.cmd.v);
        h.f(out.cmd.omega);
        h.word(out.diagnostics.solver_iterations.into());
        h.word(out.diagnostics.qp_rows as u64);
        h.word(u64::from(out.replan_request.is_some()));
        for s in format!("{:?}", out.status).bytes() {
            h.word(s.into());
        }
        braking += usize::from(out.status.is_braking());
        tw = out.cmd;
        for _ in 0..20 {
            pose.x += tw.v * pose.yaw.cos() * 0.01;
            pose.y += tw.v * pose.yaw.sin() * 0.01;
            pose.yaw += tw.omega * 0.01;
        }
    }
    format!(
        "{:016x} braking {braking} end ({:.6}, {:.6})",
        h.0, pose.x, pose.y
    )
}

fn main() {
    for n in [0usize, 5, 10, 20] {
        println!(
            "default, {n:2} pedestrians: {}",
            closed_loop(n, ControllerParams::default())
        );
    }
    for n in [10usize, 20] {
        let hard = ControllerParams {
            s_c: 0.0,
            ..Default::default()
        };
        println!("s_c = 0,  {n:2} pedestrians: {}", closed_loop(n, hard));
        let soft_walls = ControllerParams {
            s_w: 1e12,
            ..Default::default()
        };
        println!(
            "s_w = 1e12, {n:2} pedestrians: {}",
            closed_loop(n, soft_walls)
        );
    }
}
