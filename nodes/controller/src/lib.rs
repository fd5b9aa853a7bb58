//! # folla_controller — the MPC controller of folla (thesis chapters 4–5, section 6.2)
//!
//! The wheelchair is feedback-linearised about a point P at ε = 0.25 m ahead of its axle
//! ([`feedback_linearization`], eq. 4.3–4.7), so that P is a single integrator `ṗ = u`. Every
//! τ = 0.2 s a condensed QP over N = 20 steps ([`mpc`], eq. 5.19–5.26) is built with
//!
//! - wheel-speed limits with the headings predicted from the previous solution
//!   ([`constraints::wheel_speed`], eq. 5.36–5.41);
//! - velocity-variation limits with two soft slacks ([`constraints::velocity_variation`],
//!   eq. 5.51, 5.73–5.74);
//! - for each pedestrian and step, the collision-cone test and a half-plane on the enlarged
//!   virtual box, with the personal-space margin softened by u_sl_p ∈ [0, 1] and the
//!   constraint memory of Algorithm 2 ([`constraints::pedestrian`], [`collision_cone`],
//!   [`personal_space`], eq. 5.3–5.11, 5.79–5.82); beyond the thesis, the hard part r_c is
//!   itself softened by an exact linear penalty ([`ControllerParams::s_c`]), so a pedestrian
//!   never makes the QP infeasible;
//! - wall half-planes from the map ([`constraints::walls`], beyond the thesis);
//!
//! and solved — by a warm-started dual active-set method, Clarabel as its fallback or alone
//! (`qp_solver`) — in the positions of P with only this tick's rows ([`qp`]: the same
//! optimum as the thesis's condensed form in 𝒰, a banded KKT system), the solver updated in
//! place while the sparsity pattern stays. The [`Controller`] wraps it with tracking-error
//! replanning, goal detection (C at the goal, [`arrival`], and the time law at its end) and a braking
//! fallback; it never returns a non-finite command.
//!
//! ```
//! use folla_controller::{Controller, ControllerParams};
//! use folla_types::{Pose2, Trajectory, TrajectoryPoint, Twist2, Vec2};
//!
//! let mut c = Controller::new(ControllerParams::default()).unwrap();
//! let pts = (0..=40)
//!     .map(|k| {
//!         let t = k as f64 * 0.2;
//!         TrajectoryPoint::new(t, Vec2::new(0.25 + 0.3 * t, 0.0), Vec2::new(0.3, 0.0))
//!     })
//!     .collect();
//! c.set_trajectory(Trajectory::new(pts).unwrap());
//! let out = c.step(0.0, Pose2::new(0.0, 0.0, 0.0), Twist2::new(0.0, 0.0), 0.0, &[]);
//! assert!(!out.status.is_braking()); // Solved, or Relaxed when starting needs the slacks
//! assert!(out.cmd.v > 0.0);
//! ```

pub mod arrival;
pub mod collision_cone;
pub mod constraints;
mod controller;
pub mod error;
pub mod feedback_linearization;
pub mod mpc;
pub mod node;
pub mod params;
pub mod personal_space;
pub mod qp;
pub mod ros_convert;
pub mod yielding;

pub use controller::{
    brake_command, limit_wheel_speeds, ConstraintLine, Controller, Diagnostics, LineSource,
    MpcOutcome, QpRecord, ReplanReason, ReplanRequest, SolveRecord, StepOutput, StepStatus,
};
pub use error::ControllerError;
pub use node::{CmdVel, ControllerInput, ControllerNode, ControllerOutput};
pub use params::{AccelerationLimits, ControllerParams};
