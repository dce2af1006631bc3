//! A snapshot of one planning cycle for plots (paper Fig. 2 right and Fig. 3):
//! the map, the sketch, the baseline, the maneuver in spline space (tubes,
//! longitudinal bounds, references), the actors and their predictions, and
//! lab2car's trajectory. Built by the closed loop for chosen cycles.

use crate::geometry::OrientedBox;
use crate::planners::PlannerSketch;
use crate::world::{EgoShape, EgoState};

/// One time step of the maneuver in spline space.
#[derive(Clone, Debug, PartialEq)]
pub struct ManeuverStep {
    /// Time from the cycle start [s].
    pub t: f64,
    /// Lower bound on the rear bumper's arc length [m] (-inf when none).
    pub s_lower: f64,
    /// Upper bound on the front bumper's arc length [m] (+inf when none).
    pub s_upper: f64,
    /// Progress reference [m], when the sketch has timestamps.
    pub s_ref: Option<f64>,
    /// Tube knots (s [m], left hard, right hard, left soft, right soft) [m],
    /// lateral offsets signed (right negative), +-inf when unconstrained.
    pub tube: Vec<[f64; 5]>,
}

/// One trajectory point of lab2car's output.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FramePoint {
    /// Time from the cycle start [s].
    pub t: f64,
    /// Rear axle x [m].
    pub x: f64,
    /// Rear axle y [m].
    pub y: f64,
    /// Heading [rad].
    pub yaw: f64,
    /// Speed [m/s].
    pub v: f64,
    /// Arc length on the baseline [m].
    pub s: f64,
    /// Lateral offset from the baseline [m].
    pub n: f64,
}

/// An actor at the cycle's time and its prediction (the true future).
#[derive(Clone, Debug, PartialEq)]
pub struct FrameActor {
    /// Identifier.
    pub id: u32,
    /// Footprint now.
    pub footprint: OrientedBox,
    /// Predicted footprints at the maneuver's time steps (None: absent then).
    pub prediction: Vec<Option<OrientedBox>>,
}

/// Everything a plot of one cycle needs. The map is the scenario's (the
/// report draws it from the scenario, not from a copy here).
#[derive(Clone, Debug, PartialEq)]
pub struct Frame {
    /// Scenario name.
    pub scenario: String,
    /// Planner name.
    pub planner: String,
    /// Configuration label (`Mode::label`).
    pub mode: String,
    /// Scenario time of the cycle [s].
    pub time: f64,
    /// The ego now.
    pub ego: EgoState,
    /// Ego geometry.
    pub ego_shape: EgoShape,
    /// The planner's sketch.
    pub sketch: PlannerSketch,
    /// The baseline sampled along its valid domain: (s [m], x [m], y [m]).
    pub baseline: Vec<[f64; 3]>,
    /// The maneuver per time step (empty for the Sketch-only mode).
    pub maneuver: Vec<ManeuverStep>,
    /// lab2car's trajectory (empty when the plan failed or in Sketch-only mode).
    pub trajectory: Vec<FramePoint>,
    /// lab2car's status name for this cycle.
    pub status: String,
    /// Actors now and their predictions.
    pub actors: Vec<FrameActor>,
}
