//! # lab2car-sim
//!
//! Host-side closed-loop evaluation of lab2car (paper Sec. V, supplement
//! "Scenarios", "Metrics", "Ablations"). Scenarios (procedural or read from
//! CommonRoad files) are driven by an experimental planner whose sketch
//! lab2car turns into a trajectory; a plant follows it at 10 Hz, and the
//! metrics of the supplement are collected per scenario and averaged per
//! planner x configuration.
//!
//! The crate uses the library only through its public API.
// `!(x > 0.0)` rejects NaN along with out-of-range values (as in the core).
#![allow(clippy::neg_cmp_op_on_partial_ord)]
// Index loops mirror the formulas (finite differences, polygon edges).
#![allow(clippy::needless_range_loop)]

pub mod capi;
pub mod check;
pub mod closed_loop;
pub mod commonroad;
pub mod eval;
pub mod frame;
pub mod geometry;
pub mod metrics;
pub mod planners;
pub mod plant;
pub mod record;
pub mod report;
pub mod results;
pub mod rng;
pub mod scenarios;
pub mod world;
