//! The whole controller step (constraints + Clarabel solve) at 0, 5, 10 and 20 pedestrians.
//!
//! First a closed-loop run per crowd size is timed step by step and p50/p99/max printed (the
//! figures the report quotes), then criterion measures one step on a fixed state.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use folla_controller::{Controller, ControllerParams, MpcOutcome, StepStatus};
use folla_types::{Obstacle, Pose2, Trajectory, TrajectoryPoint, Twist2, Vec2, World};
use std::time::Instant;

fn trajectory() -> Trajectory {
    let pts = (0..=150)
        .map(|k| {
            let t = k as f64 * 0.2;
            let v = (0.25 * t).min(0.5);
            let x = if t < 2.0 {
                0.125 * t * t
            } else {
                0.5 + 0.5 * (t - 2.0)
            };
            TrajectoryPoint::new(t, Vec2::new(0.75 + x, 4.0), Vec2::new(v, 0.0))
        })
        .collect();
    Trajectory::new(pts).unwrap()
}

/// `n` pedestrians spread over the room, walking slowly across the wheelchair's path.
fn crowd(n: usize) -> Vec<Obstacle> {
    (0..n)
        .map(|j| {
            let col = (j / 4) as f64;
            let row = (j % 4) as f64;
            let x = 2.5 + 1.6 * col;
            let y = 1.0 + 2.0 * row + 0.3 * (j % 3) as f64;
            let vy = if j % 2 == 0 { 0.15 } else { -0.15 };
            Obstacle::new(j as u32, Vec2::new(x, y), Vec2::new(-0.05, vy), 0.3)
        })
        .collect()
}

fn controller() -> Controller {
    controller_with(ControllerParams::default())
}

fn controller_with(params: ControllerParams) -> Controller {
    let mut c = Controller::new(params).unwrap();
    let world = World::new([0.0, 0.0, 14.0, 8.0], vec![]).unwrap();
    c.set_world(&world, 0.05).unwrap();
    c.set_trajectory(trajectory());
    c
}

/// CPU time of this thread, s (immune to other processes competing for the cores).
fn thread_cpu_time() -> f64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: clock_gettime writes one timespec into the pointer we pass.
    unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
    ts.tv_sec as f64 + ts.tv_nsec as f64 * 1e-9
}

fn percentile(sorted: &[f64], p: f64) -> f64 {
    let i = ((sorted.len() as f64 - 1.0) * p).round() as usize;
    sorted[i]
}

fn closed_loop_figures() {
    println!("controller step, closed loop 30 s (150 steps), per-thread CPU:");
    for &n in &[0usize, 5, 10, 20] {
        closed_loop(n, ControllerParams::default());
    }
    // Sensitivity: the thesis's hard r_c (no virtual-box slacks).
    println!("same crowds with the thesis's hard r_c (s_c = 0):");
    for &n in &[10usize, 20] {
        closed_loop(
            n,
            ControllerParams {
                s_c: 0.0,
                ..Default::default()
            },
        );
    }
    // Sensitivity: soft wall rows (one slack per wall row; the default is hard, s_w = 0).
    println!("same crowds with soft walls (s_w = 1e12):");
    for &n in &[10usize, 20] {
        closed_loop(
            n,
            ControllerParams {
                s_w: 1e12,
                ..Default::default()
            },
        );
    }
}

fn closed_loop(n: usize, params: ControllerParams) {
    let mut c = controller_with(params);
    let peds0 = crowd(n);
    let mut pose = Pose2::new(0.5, 4.0, 0.0);
    let mut tw = Twist2::new(0.0, 0.0);
    let mut ms = Vec::new();
    let mut cpu = Vec::new();
    let (mut braking, mut relaxed, mut rebuilt, mut soft_rc, mut soft_wall) = (0, 0, 0, 0, 0);
    let (mut iters, mut rows) = (Vec::new(), Vec::new());
    let mut statuses = std::collections::BTreeMap::<String, usize>::new();
    for k in 0..150 {
        let t = k as f64 * 0.2;
        let peds: Vec<Obstacle> = peds0
            .iter()
            .map(|o| Obstacle {
                position: o.predict(t),
                ..*o
            })
            .collect();
        let t0 = Instant::now();
        let c0 = thread_cpu_time();
        let out = c.step(t, pose, tw, t, &peds);
        cpu.push((thread_cpu_time() - c0) * 1e3);
        ms.push(t0.elapsed().as_secs_f64() * 1e3);
        let d = &out.diagnostics;
        braking += usize::from(out.status.is_braking());
        relaxed += usize::from(out.status == StepStatus::Mpc(MpcOutcome::Relaxed));
        rebuilt += usize::from(d.solver_rebuilt);
        soft_rc += usize::from(d.slack_virtual_box.iter().any(|s| s.1 > 1e-4));
        soft_wall += usize::from(d.slack_wall > 1e-4);
        iters.push(d.solver_iterations as f64);
        rows.push(d.qp_rows as f64);
        let key = format!("{:?}", d.solver_status);
        *statuses.entry(key).or_default() += 1;
        tw = out.cmd;
        for _ in 0..20 {
            pose.x += tw.v * pose.yaw.cos() * 0.01;
            pose.y += tw.v * pose.yaw.sin() * 0.01;
            pose.yaw += tw.omega * 0.01;
        }
    }
    ms.sort_by(f64::total_cmp);
    cpu.sort_by(f64::total_cmp);
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len().max(1) as f64;
    let max = |v: &[f64]| v.iter().copied().fold(0.0, f64::max);
    println!(
        "  {n:2} pedestrians: CPU p50 {:.3} ms p99 {:.3} ms max {:.3} ms | wall p50 {:.3} ms \
         p99 {:.3} ms | iterations mean {:.1} max {} | rows mean {:.0} max {} | solver built \
         {rebuilt} times | relaxed {relaxed} (σ > 0: {soft_rc}, wall σ > 0: {soft_wall}) | \
         braking {braking}",
        percentile(&cpu, 0.5),
        percentile(&cpu, 0.99),
        cpu[cpu.len() - 1],
        percentile(&ms, 0.5),
        percentile(&ms, 0.99),
        mean(&iters),
        max(&iters),
        mean(&rows),
        max(&rows),
    );
    println!("      solver statuses: {statuses:?}");
}

fn bench_step(cr: &mut Criterion) {
    closed_loop_figures();
    let mut g = cr.benchmark_group("controller_step");
    g.sample_size(30);
    g.measurement_time(std::time::Duration::from_secs(3));
    for &n in &[0usize, 5, 10, 20] {
        let peds: Vec<Obstacle> = crowd(n)
            .iter()
            .map(|o| Obstacle {
                position: o.predict(6.0),
                ..*o
            })
            .collect();
        let pose = Pose2::new(2.0, 4.0, 0.0);
        let tw = Twist2::new(0.5, 0.0);
        let mut c = controller();
        g.bench_with_input(BenchmarkId::new("step", n), &n, |b, _| {
            b.iter(|| c.step(6.0, pose, tw, 6.0, &peds))
        });
    }
    g.finish();
}

criterion_group!(benches, bench_step);
criterion_main!(benches);
