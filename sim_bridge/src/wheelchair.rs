//! The Degonda Twist t4 as a unicycle (eq. 4.2) driven by the last `/cmd_vel`, with
//! wheel-speed saturation, optional heading noise (section 4.1.1) and a command watchdog.

use crate::params::SimParams;
use folla_types::{normalize_angle, Pose2, Twist2, WheelchairGeometry};
use rand::Rng;
use rand_distr::{Distribution, Normal};

/// Slack on the watchdog comparison so that a step landing on the timeout within float
/// rounding (150 × 1/300 s) counts as timed out, s.
const WATCHDOG_EPS: f64 = 1e-9;

/// What happened to a command handed to [`Wheelchair::set_command`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum CommandOutcome {
    /// Within the wheel limits; applied as given.
    Accepted,
    /// A wheel would exceed ω̄_M = v_max/R: (v, ω) was scaled by `factor` < 1, which keeps the
    /// curvature ω/v, so the wheelchair drives the commanded arc, only slower.
    Saturated { applied: Twist2, factor: f64 },
    /// NaN or infinite: ignored; the previous command stays in force (its watchdog too).
    RejectedNonFinite,
}

/// Wheelchair state and command.
#[derive(Debug, Clone)]
pub struct Wheelchair {
    geometry: WheelchairGeometry,
    wheel_limit: f64,
    cmd_timeout: f64,
    heading_noise: Option<Normal<f64>>,
    pose: Pose2,
    /// The saturated command and the time it arrived.
    command: Option<(f64, Twist2)>,
    /// The twist of the last step (zero when stopped by the watchdog).
    applied: Twist2,
}

impl Wheelchair {
    /// A wheelchair at rest at `start`.
    pub fn new(start: Pose2, params: &SimParams) -> Self {
        let heading_noise = (params.heading_noise_sigma > 0.0)
            .then(|| Normal::new(0.0, params.heading_noise_sigma).ok())
            .flatten();
        Self {
            geometry: params.geometry(),
            wheel_limit: params.wheel_speed_limit(),
            cmd_timeout: params.cmd_timeout_s,
            heading_noise,
            pose: start,
            command: None,
            applied: Twist2::default(),
        }
    }

    pub fn pose(&self) -> Pose2 {
        self.pose
    }

    /// Twist applied during the last step (what odometry reports), base_link.
    pub fn twist(&self) -> Twist2 {
        self.applied
    }

    /// Wheel angular speeds (ω_R, ω_L) of the applied twist, rad/s (eq. 4.1).
    pub fn wheel_speeds(&self) -> (f64, f64) {
        self.geometry
            .wheel_speeds(self.applied.v, self.applied.omega)
    }

    pub fn geometry(&self) -> &WheelchairGeometry {
        &self.geometry
    }

    /// Scales `cmd` so that |ω_R|, |ω_L| ≤ ω̄_M (eq. 5.35), keeping its curvature.
    pub fn saturate(&self, cmd: Twist2) -> (Twist2, f64) {
        let (wr, wl) = self.geometry.wheel_speeds(cmd.v, cmd.omega);
        let worst = wr.abs().max(wl.abs());
        if worst <= self.wheel_limit {
            (cmd, 1.0)
        } else {
            let k = self.wheel_limit / worst;
            (Twist2::new(cmd.v * k, cmd.omega * k), k)
        }
    }

    /// A new command received at time `t`, s.
    pub fn set_command(&mut self, t: f64, cmd: Twist2) -> CommandOutcome {
        if !cmd.is_finite() || !t.is_finite() {
            return CommandOutcome::RejectedNonFinite;
        }
        let (applied, factor) = self.saturate(cmd);
        self.command = Some((t, applied));
        if factor < 1.0 {
            CommandOutcome::Saturated { applied, factor }
        } else {
            CommandOutcome::Accepted
        }
    }

    /// The command in force at time `t`: the last one, unless older than the watchdog timeout
    /// (or none ever came), then zero.
    pub fn command_at(&self, t: f64) -> Twist2 {
        match self.command {
            Some((tc, cmd)) if t - tc < self.cmd_timeout - WATCHDOG_EPS => cmd,
            _ => Twist2::default(),
        }
    }

    /// Whether the watchdog holds the wheelchair at time `t`.
    pub fn watchdog_stopped(&self, t: f64) -> bool {
        !matches!(self.command, Some((tc, _)) if t - tc < self.cmd_timeout - WATCHDOG_EPS)
    }

    /// Integrates eq. 4.2 from `t` to `t + dt` with the command in force at `t`, held constant
    /// over the step and integrated exactly (an arc), so the step size adds no error.
    /// With heading noise, θ̇ = ω + w_θ with one draw w_θ ~ N(0, σ²) per step.
    pub fn step<R: Rng>(&mut self, t: f64, dt: f64, rng: &mut R) {
        let cmd = self.command_at(t);
        let w_theta = self.heading_noise.map_or(0.0, |n| n.sample(rng));
        let v = cmd.v;
        let omega = cmd.omega + w_theta; // section 4.1.1: θ̇ = ω + w_θ
        let th = self.pose.yaw;
        let dth = omega * dt;
        // eq. 4.2 integrated over dt with constant (v, ω): exact arc; the straight-line limit
        // for |ω dt| → 0 through the sinc-like factors.
        let (dx, dy) = if dth.abs() < 1e-9 {
            let m = th + 0.5 * dth;
            (v * dt * m.cos(), v * dt * m.sin())
        } else {
            let r = v / omega;
            (
                r * ((th + dth).sin() - th.sin()),
                -r * ((th + dth).cos() - th.cos()),
            )
        };
        self.pose = Pose2::new(
            self.pose.x + dx,
            self.pose.y + dy,
            normalize_angle(th + dth),
        );
        self.applied = cmd;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;
    use std::f64::consts::PI;

    fn run(w: &mut Wheelchair, t0: f64, t1: f64, dt: f64, rng: &mut ChaCha8Rng) -> f64 {
        let n = ((t1 - t0) / dt).round() as usize;
        for k in 0..n {
            w.step(t0 + k as f64 * dt, dt, rng);
        }
        t0 + n as f64 * dt
    }

    #[test]
    fn constant_command_drives_the_closed_form_circle() {
        let p = SimParams::default();
        let mut rng = ChaCha8Rng::seed_from_u64(0);
        let start = Pose2::new(1.0, 2.0, 0.3);
        let mut w = Wheelchair::new(start, &p);
        let (v, om) = (0.3, 0.2);
        let dt = p.dt();
        // Keep the watchdog fed every 0.1 s, check the pose against the circle every second.
        let mut t = 0.0;
        for sec in 1..=10 {
            for _ in 0..10 {
                w.set_command(t, Twist2::new(v, om));
                t = run(&mut w, t, t + 0.1, dt, &mut rng);
            }
            let r = v / om;
            let th = start.yaw + om * t;
            let cx = start.x - r * start.yaw.sin();
            let cy = start.y + r * start.yaw.cos();
            let (ex, ey) = (cx + r * th.sin(), cy - r * th.cos());
            let pose = w.pose();
            assert!(
                (pose.x - ex).abs() < 1e-9 && (pose.y - ey).abs() < 1e-9,
                "t={sec}: {pose:?} vs ({ex}, {ey})"
            );
            assert!((normalize_angle(pose.yaw - th)).abs() < 1e-9);
            assert!(((pose.x - cx).hypot(pose.y - cy) - r).abs() < 1e-9);
        }
        assert_eq!(w.twist(), Twist2::new(v, om));
    }

    #[test]
    fn full_turn_in_place_and_straight_line() {
        let p = SimParams::default();
        let mut rng = ChaCha8Rng::seed_from_u64(0);
        let mut w = Wheelchair::new(Pose2::new(0.0, 0.0, 0.0), &p);
        let mut t = 0.0;
        // ω = 0.5 rad/s for 4π s is one full turn: back to yaw 0, no translation.
        while t < 4.0 * PI - 1e-9 {
            w.set_command(t, Twist2::new(0.0, 0.5));
            t = run(&mut w, t, (t + 0.1).min(4.0 * PI), p.dt(), &mut rng);
        }
        assert!(w.pose().x.abs() < 1e-12 && w.pose().y.abs() < 1e-12);
        let mut s = Wheelchair::new(Pose2::new(0.0, 0.0, PI / 2.0), &p);
        s.set_command(0.0, Twist2::new(0.4, 0.0));
        run(&mut s, 0.0, 0.4, p.dt(), &mut rng);
        assert!((s.pose().y - 0.16).abs() < 1e-12 && s.pose().x.abs() < 1e-12);
    }

    #[test]
    fn wheel_saturation_keeps_curvature() {
        let p = SimParams::default();
        let w = Wheelchair::new(Pose2::default(), &p);
        let limit = 0.6 / 0.17;
        // Within limits: unchanged.
        assert_eq!(w.saturate(Twist2::new(0.3, 0.2)).1, 1.0);
        // v = 1.0 m/s, ω = 1.0 rad/s: ω_R = (1 + 0.28)/0.17 = 7.53 > 3.53 rad/s.
        let (a, k) = w.saturate(Twist2::new(1.0, 1.0));
        assert!(k < 1.0);
        let (wr, wl) = p.geometry().wheel_speeds(a.v, a.omega);
        assert!((wr.abs().max(wl.abs()) - limit).abs() < 1e-12);
        assert!((a.omega / a.v - 1.0).abs() < 1e-12, "curvature preserved");
        // Turning in place too fast: ω limit = 2 R ω̄ / d.
        let (b, _) = w.saturate(Twist2::new(0.0, -10.0));
        assert!((b.omega + 2.0 * 0.17 * limit / 0.56).abs() < 1e-12);
        assert_eq!(b.v, 0.0);
        let mut w = w;
        assert!(matches!(
            w.set_command(0.0, Twist2::new(2.0, 0.0)),
            CommandOutcome::Saturated { .. }
        ));
        assert!((w.command_at(0.0).v - 0.6).abs() < 1e-12);
    }

    #[test]
    fn watchdog_stops_after_half_a_second_without_command() {
        let p = SimParams::default();
        let mut rng = ChaCha8Rng::seed_from_u64(0);
        let mut w = Wheelchair::new(Pose2::default(), &p);
        // No command yet: stands still.
        run(&mut w, 0.0, 1.0, p.dt(), &mut rng);
        assert_eq!(w.pose(), Pose2::default());
        w.set_command(1.0, Twist2::new(0.5, 0.0));
        let t = run(&mut w, 1.0, 3.0, p.dt(), &mut rng);
        // Moved for 0.5 s only.
        assert!((w.pose().x - 0.25).abs() < 1e-9, "{:?}", w.pose());
        assert!(w.watchdog_stopped(t));
        assert_eq!(w.twist(), Twist2::default());
        assert!(!w.watchdog_stopped(1.49));
    }

    #[test]
    fn non_finite_commands_are_ignored() {
        let p = SimParams::default();
        let mut w = Wheelchair::new(Pose2::default(), &p);
        w.set_command(0.0, Twist2::new(0.2, 0.1));
        assert_eq!(
            w.set_command(0.1, Twist2::new(f64::NAN, 0.0)),
            CommandOutcome::RejectedNonFinite
        );
        assert_eq!(
            w.set_command(0.1, Twist2::new(0.0, f64::INFINITY)),
            CommandOutcome::RejectedNonFinite
        );
        assert_eq!(w.command_at(0.2), Twist2::new(0.2, 0.1));
    }

    #[test]
    fn heading_noise_off_is_deterministic_and_on_depends_on_seed() {
        let drive = |sigma: f64, seed: u64| {
            let p = SimParams {
                heading_noise_sigma: sigma,
                ..SimParams::default()
            };
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let mut w = Wheelchair::new(Pose2::default(), &p);
            let mut t = 0.0;
            for _ in 0..50 {
                w.set_command(t, Twist2::new(0.4, 0.1));
                t = run(&mut w, t, t + 0.1, p.dt(), &mut rng);
            }
            w.pose()
        };
        assert_eq!(drive(0.0, 1), drive(0.0, 2));
        assert_eq!(drive(0.2, 1), drive(0.2, 1));
        assert_ne!(drive(0.2, 1), drive(0.2, 2));
        assert_ne!(drive(0.2, 1), drive(0.0, 1));
    }
}
