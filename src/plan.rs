//! The whole pipeline behind `l2c_plan` (DESIGN.md, "The pipeline"): fit
//! the baseline to the sketch, extract the maneuver, solve the MPC, write
//! the trajectory. Data flows one way; each stage writes only its own
//! buffers.

use crate::config::Params;
use crate::maneuver::{extract_maneuver, validate_input, Maneuver, ManeuverInput, ManeuverScratch};
use crate::mpc::output::Output;
use crate::mpc::solve::{solve_maneuver, MpcScratch};
use crate::sketch::Sketch;
use crate::spline::anchor::FitAnchor;
use crate::spline::fit::fit_baseline_anchored;
use crate::spline::Baseline;
use crate::status::Status;
use crate::Real;

/// The buffers one planner instance owns (the workspace's parts, borrowed
/// separately so that the Rust API needs no `unsafe`).
pub struct PlanBuffers<'a> {
    /// Validated parameters.
    pub params: &'a Params,
    /// The baseline (refitted each cycle).
    pub baseline: &'a mut Baseline,
    /// Scratch of the maneuver extraction.
    pub maneuver_scratch: &'a mut ManeuverScratch,
    /// The maneuver of the last cycle (valid after a successful plan).
    pub maneuver: &'a mut Maneuver,
    /// MPC memory, including the warm start carried between cycles.
    pub mpc: &'a mut MpcScratch,
}

/// One planning cycle: `sketch` and `input` at `time` [s] -> `out`.
///
/// Returns `Status::Ok` (converged or iteration cap with an admissible
/// plan), `Status::StationarySketch` (a stop), `Status::ConstraintViolated`,
/// `Status::Fallback`, or an error code (`ErrSketchNotConnected` for a
/// sketch no baseline through the ego can follow); on an error `out` is
/// untouched. The baseline is fitted from the ego (`fit_baseline_anchored`),
/// so plan point 0 is the ego state.
pub fn plan(
    buffers: &mut PlanBuffers,
    sketch: &Sketch,
    input: &ManeuverInput,
    time: Real,
    out: &mut Output,
) -> Status {
    if !time.is_finite() {
        return Status::ErrNonFinite;
    }
    if time.abs() > crate::config::L2C_MAX_ABS_TIME {
        return Status::ErrOutOfRange;
    }
    let st = validate_input(buffers.params, input);
    if st != Status::Ok {
        return st;
    }
    let anchor = FitAnchor {
        x: input.ego.x,
        y: input.ego.y,
        heading: input.ego.heading,
        speed: input.ego.v,
        speed_limit: input.speed_limit,
    };
    let fit = fit_baseline_anchored(buffers.baseline, buffers.params, sketch, &anchor);
    if !fit.is_success() {
        return fit;
    }
    let st = extract_maneuver(
        buffers.baseline,
        buffers.params,
        input,
        buffers.maneuver_scratch,
        buffers.maneuver,
    );
    if st != Status::Ok {
        return st;
    }
    buffers.mpc.set_sketch(buffers.baseline, sketch);
    solve_maneuver(
        buffers.baseline,
        buffers.params,
        buffers.maneuver,
        &input.ego,
        time,
        fit == Status::StationarySketch,
        buffers.mpc,
        out,
    )
}
