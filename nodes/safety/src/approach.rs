//! The monitor's two models on a set of points in the chair's frame (origin at C, x forward):
//!
//! - **stop**: a point inside the stop circle (the chair's circle plus `stop_margin`) that the
//!   commanded motion moves towards stops the chair at once (v = 0; the commanded turn rate
//!   stays, since a turn in place cannot hit anything the circle does not already touch);
//! - **approach**: the footprint (the chair's circle plus `footprint_margin`) is moved along
//!   the commanded (v, ω) arc for `time_before_collision`; the arc length it travels before a
//!   point enters it is the free distance d. Beyond the distance the command covers in that
//!   time nothing changes; within it the speed becomes d / `time_before_collision` (the point
//!   is then reached no sooner than that time), lowered no faster than `a_max` (what a
//!   passenger accepts) as long as the chair can still stop within d at `a_brake` (then
//!   faster, up to that stop: contact is worse). The command is scaled as a whole (v and ω by
//!   the same factor), so the chair stays on the arc the controller chose.
//!
//! A circle centred on C does not move when the chair turns in place, so a pure rotation is
//! never limited. Points the motion leaves behind (inside the footprint but moving away) are
//! not in the way: the chair can always back off a wall it stopped at.

use folla_types::{Twist2, Vec2};

use crate::MonitorParams;

/// A limit less than this below the command's speed lets it pass unchanged, m/s: no base
/// renders the difference, and it covers the rounding of a controller that itself brakes at
/// exactly `a_max` from the speed sent last (its command then equals the ramp).
pub const NEGLIGIBLE_SPEED: f64 = 1e-3;

/// Which model decided a command.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Model {
    /// Nothing within reach: the command passes unchanged.
    Pass,
    /// The approach model scaled the command down.
    Approach,
    /// The stop circle (or an approach scale below `stop_speed`) stopped the chair.
    Stop,
    /// A scan topic is stale (or the command is malformed): zero.
    Stale,
}

impl Model {
    pub fn name(self) -> &'static str {
        match self {
            Model::Pass => "none",
            Model::Approach => "approach",
            Model::Stop => "stop",
            Model::Stale => "stale",
        }
    }

    /// Whether the command was changed.
    pub fn is_active(self) -> bool {
        self != Model::Pass
    }
}

/// The point that limited a command, in the chair's frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limit {
    pub point: Vec2,
    /// Arc length the footprint travels before the point enters it, m (0 for a stop).
    pub free_distance: f64,
}

/// What the models make of one command.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Decision {
    pub model: Model,
    /// Output / input, in [0, 1].
    pub scale: f64,
    pub limit: Option<Limit>,
    /// The command to send (equal to the input when `model` is [`Model::Pass`]).
    pub cmd: Twist2,
    /// The chair must slow before the controller's next command: the stop circle, or the
    /// bound of a stop within the free distance at `a_brake`, set the speed.
    pub urgent: bool,
}

impl Decision {
    fn pass(cmd: Twist2) -> Self {
        Self {
            model: Model::Pass,
            scale: 1.0,
            limit: None,
            cmd,
            urgent: false,
        }
    }

    /// The approach model's command: v and ω by the same factor, on the commanded arc.
    fn scaled(scale: f64, limit: Limit, cmd: Twist2, urgent: bool) -> Self {
        Self {
            model: Model::Approach,
            scale,
            limit: Some(limit),
            cmd: Twist2::new(cmd.v * scale, cmd.omega * scale),
            urgent,
        }
    }

    /// A stop: no speed, the turn rate as commanded (a turn in place never moves the circle,
    /// and it is how the controller gets the chair out of a corner it stopped in).
    fn stop(limit: Limit, cmd: Twist2, urgent: bool) -> Self {
        Self {
            model: Model::Stop,
            scale: 0.0,
            limit: Some(limit),
            cmd: Twist2::new(0.0, cmd.omega),
            urgent,
        }
    }

    /// Zero, for a stale scan or a malformed command.
    pub fn stale() -> Self {
        Self {
            model: Model::Stale,
            scale: 0.0,
            limit: None,
            cmd: Twist2::new(0.0, 0.0),
            urgent: true,
        }
    }
}

/// The speed the chair may brake from: the last speed sent along the command's direction and
/// the seconds since it was sent (`None` before the first command).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BrakeFrom {
    pub speed: f64,
    pub elapsed: f64,
}

/// Centre C after a signed travel `u` along the arc of (v, ω), in the frame at the start.
pub fn centre_along(cmd: Twist2, u: f64) -> Vec2 {
    let kappa = cmd.omega / cmd.v;
    if !kappa.is_finite() || (kappa * u).abs() < 1e-9 {
        return Vec2::new(u, 0.0);
    }
    let a = kappa * u;
    Vec2::new(a.sin() / kappa, (1.0 - a.cos()) / kappa)
}

/// Decides one command against `points` (chair frame). `from` is what the chair is doing now
/// (for the braking rate).
pub fn decide(
    points: &[Vec2],
    cmd: Twist2,
    from: Option<BrakeFrom>,
    p: &MonitorParams,
) -> Decision {
    let speed = cmd.v.abs();
    if speed < 1e-9 {
        return Decision::pass(cmd);
    }
    let sign = cmd.v.signum();
    let reach = speed * p.time_before_collision;
    let steps = (reach / p.path_step).ceil() as usize;
    let ra = p.approach_radius();
    let rs = p.stop_radius();
    let first = centre_along(cmd, sign * p.path_step.min(reach));
    let mut nearest: Option<Limit> = None;
    for &q in points {
        let d0 = q.norm();
        if d0 > reach + ra {
            continue;
        }
        let approaching = (first - q).norm() < d0;
        if d0 < rs && approaching {
            return Decision::stop(
                Limit {
                    point: q,
                    free_distance: 0.0,
                },
                cmd,
                true,
            );
        }
        let free = if d0 < ra {
            if !approaching {
                continue;
            }
            Some(0.0)
        } else {
            entry_distance(q, cmd, sign, steps, p.path_step, ra)
        };
        if let Some(f) = free {
            if nearest.is_none_or(|n| f < n.free_distance) {
                nearest = Some(Limit {
                    point: q,
                    free_distance: f,
                });
            }
        }
    }
    match nearest {
        Some(limit) if limit.free_distance < reach => limited(cmd, limit, from, p),
        _ => Decision::pass(cmd),
    }
}

/// The arc length after which `q` (outside the footprint at the start) is inside it: the
/// first of `steps` steps that puts it inside, then bisected within that step to 1e-4 of it
/// (a free distance in whole steps would make the bound of a stop within it jump, and the
/// last step before a wall a stop from √(2 a_brake · step)); `None` within `steps` steps.
fn entry_distance(
    q: Vec2,
    cmd: Twist2,
    sign: f64,
    steps: usize,
    step: f64,
    radius: f64,
) -> Option<f64> {
    let inside = |u: f64| (centre_along(cmd, sign * u) - q).norm() < radius;
    let k = (1..=steps).find(|&k| inside(k as f64 * step))?;
    let (mut clear, mut hit) = ((k - 1) as f64 * step, k as f64 * step);
    while hit - clear > 1e-4 * step {
        let mid = 0.5 * (clear + hit);
        if inside(mid) {
            hit = mid;
        } else {
            clear = mid;
        }
    }
    Some(clear)
}

/// The approach law for a command whose footprint meets `limit` within its reach.
fn limited(cmd: Twist2, limit: Limit, from: Option<BrakeFrom>, p: &MonitorParams) -> Decision {
    let speed = cmd.v.abs();
    let d = limit.free_distance;
    let approach = d / p.time_before_collision;
    // Slowing at a_max from the speed sent last, while a stop within d at a_brake is left.
    let can_stop = (2.0 * p.a_brake * d).sqrt();
    let ramp = from.map_or(0.0, |f| (f.speed - p.a_max * f.elapsed).max(0.0));
    let allowed = approach.max(ramp.min(can_stop)).min(speed);
    let urgent = can_stop < ramp && allowed < speed;
    if allowed < p.stop_speed {
        return Decision::stop(limit, cmd, urgent);
    }
    if allowed >= speed - NEGLIGIBLE_SPEED {
        return Decision::pass(cmd);
    }
    Decision::scaled(allowed / speed, limit, cmd, urgent)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The figures below are worked out for these, whatever the defaults.
    fn params() -> MonitorParams {
        MonitorParams {
            footprint_margin: 0.05,
            stop_margin: 0.03,
            time_before_collision: 1.5,
            a_brake: 0.6,
            a_max: 0.3,
            ..MonitorParams::default()
        }
    }

    /// A wall across the path at x = `x`, points every 2 cm over |y| ≤ 2 m.
    fn wall_ahead(x: f64) -> Vec<Vec2> {
        (-100..=100)
            .map(|i| Vec2::new(x, i as f64 * 0.02))
            .collect()
    }

    #[test]
    fn nothing_within_reach_passes_the_command_unchanged() {
        let cmd = Twist2::new(0.6, 0.1);
        // 0.6 m/s for 1.5 s is 0.9 m, plus the 0.5 m footprint: a wall at 1.5 m is out of reach.
        let d = decide(&wall_ahead(1.5), cmd, None, &params());
        assert_eq!(d.model, Model::Pass);
        assert_eq!(d.cmd, cmd);
        assert_eq!(d.scale, 1.0);
    }

    #[test]
    fn a_wall_within_reach_scales_by_the_free_distance() {
        let cmd = Twist2::new(0.6, 0.0);
        // Free distance 0.8 − 0.5 = 0.3 m (to a step): speed 0.3 / 1.5 = 0.2 m/s.
        let d = decide(&wall_ahead(0.8), cmd, None, &params());
        assert_eq!(d.model, Model::Approach);
        let limit = d.limit.unwrap();
        assert!((limit.free_distance - 0.3).abs() <= 0.011, "{limit:?}");
        assert!((d.cmd.v - limit.free_distance / 1.5).abs() < 1e-12);
        assert!((d.scale - d.cmd.v / 0.6).abs() < 1e-12);
        // The point straight ahead, or one as near it as the path step tells.
        assert!(
            limit.point.x == 0.8 && limit.point.y.abs() < 0.15,
            "{limit:?}"
        );
    }

    #[test]
    fn the_brake_is_gradual_while_a_stop_is_still_possible() {
        let cmd = Twist2::new(0.6, 0.0);
        let from = BrakeFrom {
            speed: 0.6,
            elapsed: 0.1,
        };
        // d = 0.3 m: a stop at 0.6 m/s² needs ≤ 0.6 m/s; the ramp at a_max allows 0.57 m/s.
        let d = decide(&wall_ahead(0.8), cmd, Some(from), &params());
        assert_eq!(d.model, Model::Approach);
        assert!((d.cmd.v - 0.57).abs() < 1e-9, "{d:?}");
        assert!(!d.urgent, "the controller's next command may wait: {d:?}");
        // d ≈ 0.1 m: a stop at a_brake needs ≤ 0.35 m/s, so the ramp gives way.
        let d = decide(&wall_ahead(0.6), cmd, Some(from), &params());
        let f = d.limit.unwrap().free_distance;
        assert!((d.cmd.v - (2.0 * 0.6 * f).sqrt()).abs() < 1e-9, "{d:?}");
        assert!(d.urgent, "{d:?}");
    }

    #[test]
    fn a_controller_braking_at_a_max_is_not_braked_again() {
        // The controller sent 0.6 m/s 0.2 s ago and now 0.6 − a_max · 0.2: the ramp allows
        // exactly that (up to rounding), so the command passes as it came.
        let from = BrakeFrom {
            speed: 0.6,
            elapsed: 0.2,
        };
        let cmd = Twist2::new(0.6 - 0.3 * 0.2, 0.1);
        let d = decide(&wall_ahead(0.8), cmd, Some(from), &params());
        assert_eq!(
            (d.model, d.cmd, d.urgent),
            (Model::Pass, cmd, false),
            "{d:?}"
        );
        // 2 mm/s more is limited to the ramp.
        let cmd = Twist2::new(0.542, 0.1);
        let d = decide(&wall_ahead(0.8), cmd, Some(from), &params());
        assert_eq!(d.model, Model::Approach);
        assert!((d.cmd.v - 0.54).abs() < 1e-12, "{d:?}");
    }

    #[test]
    fn the_stop_circle_stops_only_what_moves_towards_it() {
        let near = vec![Vec2::new(0.47, 0.0)];
        let d = decide(&near, Twist2::new(0.3, 0.0), None, &params());
        assert_eq!((d.model, d.cmd), (Model::Stop, Twist2::new(0.0, 0.0)));
        // A stop keeps the turn: turning in place never moves the circle.
        let d = decide(&near, Twist2::new(0.3, 0.5), None, &params());
        assert_eq!((d.model, d.cmd), (Model::Stop, Twist2::new(0.0, 0.5)));
        // Backing off, or turning in place, is free.
        let d = decide(&near, Twist2::new(-0.3, 0.0), None, &params());
        assert_eq!(d.model, Model::Pass);
        let d = decide(&near, Twist2::new(0.0, 0.8), None, &params());
        assert_eq!(d.model, Model::Pass);
    }

    #[test]
    fn an_arc_misses_what_a_straight_line_hits() {
        // A post 1 m ahead: straight on it limits; on a tight left arc it is left aside.
        let post = vec![Vec2::new(1.0, 0.0)];
        let straight = decide(&post, Twist2::new(0.6, 0.0), None, &params());
        assert_eq!(straight.model, Model::Approach);
        let arc = decide(&post, Twist2::new(0.6, 1.2), None, &params());
        assert_eq!(arc.model, Model::Pass, "{arc:?}");
        // And the arc's own obstacle: on the left, where the arc goes.
        let c = centre_along(Twist2::new(0.6, 1.2), 0.8);
        let arc = decide(&[c], Twist2::new(0.6, 1.2), None, &params());
        assert_eq!(arc.model, Model::Approach, "{arc:?}");
    }

    #[test]
    fn reversing_looks_behind() {
        let behind = wall_ahead(-0.8);
        assert_eq!(
            decide(&behind, Twist2::new(0.6, 0.0), None, &params()).model,
            Model::Pass
        );
        let d = decide(&behind, Twist2::new(-0.6, 0.0), None, &params());
        assert_eq!(d.model, Model::Approach);
        assert!(d.cmd.v < 0.0 && d.cmd.v > -0.6);
    }

    #[test]
    fn the_arc_is_the_unicycles() {
        // Quarter circle of radius 0.5: after π/4 m of travel C is at (0.5, 0.5).
        let c = centre_along(Twist2::new(0.5, 1.0), std::f64::consts::FRAC_PI_4);
        assert!((c - Vec2::new(0.5, 0.5)).norm() < 1e-12);
        let c = centre_along(Twist2::new(-0.5, 0.0), -0.3);
        assert_eq!(c, Vec2::new(-0.3, 0.0));
    }
}
