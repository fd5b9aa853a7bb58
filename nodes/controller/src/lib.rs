//! MPC controller: feedback-linearised unicycle, velocity-obstacle and personal-space constraints, Clarabel QP.
