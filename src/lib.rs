//! # lab2car
//!
//! A fixed-size, allocation-free implementation of the Lab2Car wrapper
//! (Heim et al., "Lab2Car: A Versatile Wrapper for Deploying Experimental
//! Planners in Complex Real-world Environments"). An experimental planner's
//! rough sketch becomes a baseline spline (Sec. III-A), obstacles and the map
//! are projected into the baseline's spline space (supplement Alg. 1), and
//! later stages build the maneuver and solve the MPC.
//!
//! The crate is `#![no_std]`, never links `alloc`, and keeps all `unsafe`
//! code in the C boundary `ffi` (feature `ffi`, on by default). Capacities
//! are compile-time constants in [`config`]; input beyond them is an error
//! [`Status`], never a silent truncation.
//!
//! ```
//! use lab2car::{fit_baseline, Baseline, Params, Sketch, Status, Waypoint};
//! let pts: Vec<Waypoint> = (0..10).map(|k| Waypoint { x: 2.0 * k as f64, y: 0.0, t: 0.0 }).collect();
//! let sketch = Sketch::from_points(&pts, false).unwrap();
//! let mut baseline = Box::new(Baseline::zeroed());
//! assert_eq!(fit_baseline(&mut baseline, &Params::default(), &sketch, Some(0.0)), Status::Ok);
//! let q = baseline.project(5.0, 1.0, 3);
//! assert!((q.n - 1.0).abs() < 1e-9);
//! ```
#![no_std]
#![deny(unsafe_code)]
#![warn(missing_docs)]
// `!(x > 0.0)` is deliberate throughout: it rejects NaN along with the
// out-of-range values, which `x <= 0.0` would let through.
#![allow(clippy::neg_cmp_op_on_partial_ord)]
// Index loops mirror the equations they implement (band matrices, basis
// rows); iterator rewrites would obscure the indices the comments cite.
#![allow(clippy::needless_range_loop)]

#[cfg(test)]
#[macro_use]
extern crate std;

pub mod config;
pub mod frenet;
pub mod lqp;
pub mod maneuver;
pub mod mpc;
pub mod obstacles;
pub mod plan;
pub mod raster;
pub mod sketch;
pub mod spline;
pub mod status;
pub mod tube_qp;
pub mod workspace;

#[cfg(feature = "ffi")]
#[allow(unsafe_code)]
pub mod ffi;

/// The one scalar type of the library: IEEE-754 double precision.
pub type Real = f64;

pub use config::Params;
pub use frenet::{DomainFlag, FrenetPoint};
pub use sketch::{Sketch, Waypoint};
pub use spline::fit::fit_baseline;
pub use spline::{Baseline, FitReport, SplinePoint};
pub use status::Status;

/// Library version, `major.minor.patch`.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");
