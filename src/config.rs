//! Compile-time capacities and run-time parameters (DESIGN.md, "Fixed size").
//!
//! Every capacity is a `pub const` here and reaches C as a `#define` of the
//! same name. Every parameter default is a named constant, and
//! [`Params::default`] is the one place that assembles them (the OSQP habit).

use crate::status::Status;
use crate::Real;

/// Maximum number of waypoints in a sketch.
pub const L2C_MAX_WAYPOINTS: usize = 64;
/// Maximum number of baseline control points N.
pub const L2C_MAX_CONTROL_POINTS: usize = 128;
/// Maximum number of synthetic points that extend the baseline behind the
/// first waypoint (their spacing grows when the extension is long).
pub const L2C_MAX_EXTENSION_POINTS: usize = 16;
/// Maximum number of points in the least-squares fit (sketch + extension).
pub const L2C_MAX_FIT_POINTS: usize = L2C_MAX_WAYPOINTS + L2C_MAX_EXTENSION_POINTS;
/// Maximum number of unit progress intervals on the valid domain (N - 4).
pub const L2C_MAX_SPLINE_UNITS: usize = L2C_MAX_CONTROL_POINTS - 4;
/// Maximum projection samples per unit of progress (`projection_samples_per_unit`).
pub const L2C_MAX_SAMPLES_PER_UNIT: usize = 8;
/// Maximum number of precomputed projection samples on a baseline.
pub const L2C_MAX_PROJECTION_SAMPLES: usize = L2C_MAX_SPLINE_UNITS * L2C_MAX_SAMPLES_PER_UNIT + 1;
/// Maximum circle-approximation steps of a projection (`projection_iterations`).
pub const L2C_MAX_PROJECTION_ITERATIONS: u32 = 8;
/// Number of basis functions active at one progress (degree 4 + 1).
pub const L2C_BASIS_FUNCTIONS: usize = 5;
/// Arc-length table resolution: sub-intervals per unit of progress.
pub const L2C_ARC_SUBDIVISIONS: usize = 4;
/// Length of the arc-length table (one entry per sub-interval boundary).
pub const L2C_ARC_TABLE_LEN: usize = L2C_MAX_SPLINE_UNITS * L2C_ARC_SUBDIVISIONS + 1;

/// Largest accepted magnitude of a map-frame coordinate or lateral offset
/// [m]. Larger values are `L2C_ERR_OUT_OF_RANGE`: they are not places on
/// Earth, and they would overflow squared distances.
pub const L2C_MAX_ABS_COORDINATE: Real = 1e8;
/// Largest accepted magnitude of a timestamp [s].
pub const L2C_MAX_ABS_TIME: Real = 1e6;

/// True when `|v| <= L2C_MAX_ABS_COORDINATE` (false for NaN).
pub fn coordinate_in_range(v: Real) -> bool {
    v.abs() <= L2C_MAX_ABS_COORDINATE
}

/// Default distance from the rear axle (the ego reference point) to the front bumper [m].
pub const DEFAULT_FRONT_LENGTH: Real = 3.85;
/// Default distance from the rear axle to the rear bumper [m].
pub const DEFAULT_REAR_LENGTH: Real = 1.0;
/// Default vehicle width without mirrors [m] (a mid-size sedan).
pub const DEFAULT_WIDTH: Real = 1.85;
/// Default wheelbase [m].
pub const DEFAULT_WHEELBASE: Real = 2.85;
/// Default target spacing of control points along the baseline, `dist_max` in Eq. 1 [m].
pub const DEFAULT_DIST_MAX: Real = 2.0;
/// Default regularisation coefficient `c_reg` of Eq. 2 [dimensionless].
pub const DEFAULT_C_REG: Real = 0.5;
/// Default extra length of the baseline behind the first waypoint beyond the rear overhang [m].
pub const DEFAULT_EXTENSION_MARGIN: Real = 1.0;
/// Default distance under which consecutive waypoints are merged [m].
pub const DEFAULT_MERGE_DISTANCE: Real = 1e-3;
/// Default projection samples per unit of progress (supplement Alg. 1, line 3).
pub const DEFAULT_PROJECTION_SAMPLES_PER_UNIT: u32 = 4;
/// Default circle-approximation steps (supplement Alg. 1, lines 5-9).
pub const DEFAULT_PROJECTION_ITERATIONS: u32 = 3;

/// Vehicle geometry. The reference point is the rear axle (DESIGN.md).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VehicleParams {
    /// Rear axle to front bumper, FL [m], in [0.1, 20].
    pub front_length: Real,
    /// Rear axle to rear bumper, RL [m], in [0, 10].
    pub rear_length: Real,
    /// Body width W [m], in [0.1, 5].
    pub width: Real,
    /// Wheelbase L [m], in [0.1, 10] and <= front_length.
    pub wheelbase: Real,
}

/// Baseline fitting and projection parameters (Sec. III-A, supplement Alg. 1).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BaselineParams {
    /// Target control point spacing `dist_max` [m], in [0.1, 50].
    pub dist_max: Real,
    /// Regularisation coefficient `c_reg` of Eq. 2 (the fit minimises
    /// |B C - W|^2 + c_reg^2 |R C|^2), in (0, 1e3].
    pub c_reg: Real,
    /// Length of the baseline extension behind the first waypoint [m], in
    /// [0, 100]. Default: rear overhang + 1 m, so the whole ego footprint
    /// lies on the valid domain.
    pub extension_behind: Real,
    /// Consecutive waypoints closer than this are merged [m], in [1e-9, 1].
    pub merge_distance: Real,
    /// Samples per unit of progress for the sampled argmin of Alg. 1,
    /// in 1..=`L2C_MAX_SAMPLES_PER_UNIT`.
    pub projection_samples_per_unit: u32,
    /// Circle-approximation steps after the sampled argmin (Alg. 1 uses 3),
    /// in 1..=`L2C_MAX_PROJECTION_ITERATIONS`.
    pub projection_iterations: u32,
}

/// All run-time parameters. Fill with `l2c_params_default`, change what you
/// need, check with `l2c_params_validate`.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Params {
    /// Ego vehicle geometry.
    pub vehicle: VehicleParams,
    /// Baseline fit and projection.
    pub baseline: BaselineParams,
}

impl Default for Params {
    fn default() -> Self {
        Params {
            vehicle: VehicleParams {
                front_length: DEFAULT_FRONT_LENGTH,
                rear_length: DEFAULT_REAR_LENGTH,
                width: DEFAULT_WIDTH,
                wheelbase: DEFAULT_WHEELBASE,
            },
            baseline: BaselineParams {
                dist_max: DEFAULT_DIST_MAX,
                c_reg: DEFAULT_C_REG,
                extension_behind: DEFAULT_REAR_LENGTH + DEFAULT_EXTENSION_MARGIN,
                merge_distance: DEFAULT_MERGE_DISTANCE,
                projection_samples_per_unit: DEFAULT_PROJECTION_SAMPLES_PER_UNIT,
                projection_iterations: DEFAULT_PROJECTION_ITERATIONS,
            },
        }
    }
}

/// `lo <= x <= hi`, false for NaN.
fn within(x: Real, lo: Real, hi: Real) -> bool {
    x >= lo && x <= hi
}

impl Params {
    /// Checks every field against its documented range.
    ///
    /// Returns `Status::ErrNonFinite` for NaN or infinite values and
    /// `Status::ErrInvalidParams` for finite values out of range.
    pub fn validate(&self) -> Status {
        let v = &self.vehicle;
        let b = &self.baseline;
        let reals = [
            v.front_length,
            v.rear_length,
            v.width,
            v.wheelbase,
            b.dist_max,
            b.c_reg,
            b.extension_behind,
            b.merge_distance,
        ];
        if reals.iter().any(|x| !x.is_finite()) {
            return Status::ErrNonFinite;
        }
        let ok = within(v.front_length, 0.1, 20.0)
            && within(v.rear_length, 0.0, 10.0)
            && within(v.width, 0.1, 5.0)
            && within(v.wheelbase, 0.1, 10.0)
            && v.wheelbase <= v.front_length
            && within(b.dist_max, 0.1, 50.0)
            && b.c_reg > 0.0
            && b.c_reg <= 1e3
            && within(b.extension_behind, 0.0, 100.0)
            && within(b.merge_distance, 1e-9, 1.0)
            && b.projection_samples_per_unit >= 1
            && b.projection_samples_per_unit as usize <= L2C_MAX_SAMPLES_PER_UNIT
            && b.projection_iterations >= 1
            && b.projection_iterations <= L2C_MAX_PROJECTION_ITERATIONS;
        if ok {
            Status::Ok
        } else {
            Status::ErrInvalidParams
        }
    }
}
