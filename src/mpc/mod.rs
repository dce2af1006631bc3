//! The MPC of Sec. IV (DESIGN.md, "mpc"): a kinematic bicycle in the
//! baseline's spline space (Frenet frame), discretised by RK4 with exact
//! Jacobians for the SQP.
//!
//! - [`curvature`]: kappa(s) and dkappa/ds of the baseline as a fixed-size,
//!   C1 table, so the model never touches the spline inside the SQP.
//! - [`model`]: state x = [s, n, omega, v, a, beta], control
//!   u = [jerk, steer rate], continuous dynamics, their Jacobians, the RK4
//!   step with its exact derivatives, and the map back to the map frame.
//!
//! No C function uses these modules yet, so their constants carry
//! `cbindgen:ignore` and stay out of `include/lab2car.h`; drop the
//! annotation (and regenerate the header) when `l2c_solve_mpc` exports them.

pub mod curvature;
pub mod model;
