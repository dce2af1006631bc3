//! The MPC of Sec. IV (DESIGN.md, "mpc"): a kinematic bicycle in the
//! baseline's spline space (Frenet frame), discretised by RK4 with exact
//! Jacobians, and an SQP whose QPs the LQP solver ([`crate::lqp`]) solves.
//!
//! - [`curvature`]: kappa(s) and dkappa/ds of the baseline as a fixed-size,
//!   C1 table, so the model never touches the spline inside the SQP.
//! - [`model`]: state x = [s, n, omega, v, a, beta], control
//!   u = [jerk, steer rate], continuous dynamics, their Jacobians, the RK4
//!   step with its exact derivatives, and the map back to the map frame.
//! - [`ocp`]: stage cost and constraint rows on a maneuver.
//! - [`sqp`]: Gauss-Newton SQP with a merit line search.
//! - [`fallback`]: the braking trajectory.
//! - [`output`]: the C-visible result (`l2c_output`).
//! - [`solve`]: the stage driver (warm start, fallback, output).
//! - `scalar`: panic-free min / max / clip and the exact longitudinal chain step.

pub mod admissible;
pub mod curvature;
pub mod fallback;
pub mod model;
pub mod ocp;
pub mod output;
mod scalar;
pub mod solve;
pub mod sqp;
