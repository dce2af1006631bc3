//! Compile-time capacities and run-time parameters (DESIGN.md, "Fixed size").
//!
//! Every capacity is a `pub const` here and reaches C as a `#define` of the
//! same name. Every parameter default is a named constant, and
//! [`Params::default`] is the one place that assembles them (the OSQP habit).

use crate::status::Status;
use crate::Real;
use core::ffi::CStr;

/// Maximum number of waypoints in a sketch.
pub const L2C_MAX_WAYPOINTS: usize = 64;
/// Maximum number of baseline control points N.
pub const L2C_MAX_CONTROL_POINTS: usize = 128;
/// Maximum number of synthetic points of the straight extension behind the
/// first waypoint, or behind the ego when the sketch starts ahead of it
/// (their spacing grows when the extension is long).
pub const L2C_MAX_BEHIND_POINTS: usize = 8;
/// Maximum number of synthetic points of the connection from the ego to a
/// sketch that starts ahead of it (spacing grows beyond `dist_max` when
/// the gap is longer than this many `dist_max`).
pub const L2C_MAX_CONNECTION_POINTS: usize = 24;
/// Maximum number of synthetic points before the first waypoint (the
/// extension behind plus the connection from the ego).
pub const L2C_MAX_EXTENSION_POINTS: usize = L2C_MAX_BEHIND_POINTS + L2C_MAX_CONNECTION_POINTS;
/// Maximum number of synthetic points that continue the baseline beyond the
/// last waypoint (their spacing grows when the continuation is long).
pub const L2C_MAX_END_EXTENSION_POINTS: usize = 16;
/// Maximum number of points in the least-squares fit (sketch + extensions).
pub const L2C_MAX_FIT_POINTS: usize =
    L2C_MAX_WAYPOINTS + L2C_MAX_EXTENSION_POINTS + L2C_MAX_END_EXTENSION_POINTS;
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

/// Number of time steps of the maneuver and the MPC horizon; the time grid
/// has `L2C_HORIZON + 1` points t_k = k dt.
pub const L2C_HORIZON: usize = 40;
/// Number of time points of the grid, `L2C_HORIZON + 1`.
pub const L2C_TIME_POINTS: usize = L2C_HORIZON + 1;
/// Maximum number of dynamic obstacles of one plan (real scenes exceed 32
/// predicted actors in about 9 % of cycles). The predictions stay in the
/// caller's memory (`l2c_input.obstacles`), so the capacity does not grow
/// the input struct.
pub const L2C_MAX_OBSTACLES: usize = 64;
/// Maximum number of convex-hull points per obstacle and time step.
pub const L2C_MAX_HULL_POINTS: usize = 8;
/// Maximum number of knots of one lateral tube along the baseline.
pub const L2C_MAX_TUBE_KNOTS: usize = 128;
/// Maximum number of ray-cast stations along the baseline.
pub const L2C_MAX_RAY_SAMPLES: usize = 1024;

/// Smallest accepted regularisation coefficient `c_reg` of Eq. 2. The fit
/// solves its least squares by an orthogonal factorisation, whose error
/// grows like 1 / c_reg; at this bound it stays within 1e-5 m of an
/// independent dense Householder solution on sketches of ~150 m, and a
/// straight sketch is reproduced to 1e-12 m (the library's tests).
pub const L2C_MIN_C_REG: Real = 1e-8;

/// Smallest accepted raster cell edge [m] (`l2c_map_input.resolution`).
/// The rays are cast from stations half a cell apart; below 1 mm a raster
/// of practical extent needs more stations than `L2C_MAX_RAY_SAMPLES` and
/// more cell steps per ray than `L2C_MAX_RAY_STEPS`.
pub const L2C_MIN_RASTER_RESOLUTION: Real = 1e-3;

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

/// Default time step of the maneuver grid [s] (an 8 s horizon, as in the paper).
pub const DEFAULT_DT: Real = 0.2;
/// Default lateral threshold [m]: actors farther from the baseline are
/// ignored, and tubes never extend beyond it (supplement "Ablations": 4 m).
pub const DEFAULT_LATERAL_THRESHOLD: Real = 4.0;
/// Default longitudinal threshold [m]: an obstacle point closer to the
/// baseline constrains longitudinally (supplement: 2 m; about the ego's half
/// width, 0.925 m, plus a 1.075 m margin).
pub const DEFAULT_LONGITUDINAL_THRESHOLD: Real = 2.0;
/// Default narrowest tube [m]: a narrower drivable tube becomes a
/// longitudinal constraint (supplement, `Map`: 2 m).
pub const DEFAULT_MIN_TUBE_WIDTH: Real = 2.0;
/// Default gap kept between a bumper and a longitudinal bound's obstacle point [m].
pub const DEFAULT_LONGITUDINAL_MARGIN: Real = 1.0;
/// Default spacing of tube knots along the baseline [m].
pub const DEFAULT_TUBE_KNOT_SPACING: Real = 1.0;
/// Default first-difference regularisation of the tube fit (supplement R), [dimensionless].
pub const DEFAULT_TUBE_SMOOTHING: Real = 4.0;
/// Default clearance of the soft tubes inside the hard ones [m].
pub const DEFAULT_SOFT_CLEARANCE: Real = 0.5;
/// Default spacing of the map ray-cast stations along the baseline [m].
pub const DEFAULT_RAY_SPACING: Real = 0.5;
/// Default largest spacing of densified hull points [m].
pub const DEFAULT_HULL_SPACING: Real = 0.25;
/// Default jerk lower limit [m/s^3].
pub const DEFAULT_JERK_MIN: Real = -6.0;
/// Default jerk upper limit [m/s^3].
pub const DEFAULT_JERK_MAX: Real = 4.0;
/// Default steering-rate limit [rad/s] (symmetric).
pub const DEFAULT_STEER_RATE_MAX: Real = 0.5;
/// Default steering-angle limit [rad] (symmetric).
pub const DEFAULT_STEER_MAX: Real = 0.6;
/// Default acceleration lower limit (strongest braking) [m/s^2].
pub const DEFAULT_ACCEL_MIN: Real = -6.0;
/// Default acceleration upper limit [m/s^2].
pub const DEFAULT_ACCEL_MAX: Real = 3.0;
/// Default lateral-acceleration limit [m/s^2] (symmetric).
pub const DEFAULT_LATERAL_ACCEL_MAX: Real = 4.0;
/// Default deceleration of the fallback (braking) trajectory [m/s^2], negative.
pub const DEFAULT_FALLBACK_ACCEL: Real = -4.0;
/// Weakest deceleration [m/s^2] a braking fallback may be given
/// (`fallback_accel <= -L2C_MIN_FALLBACK_DECEL`): a "fallback" braking at
/// -1e-12 m/s^2 keeps the speed over the horizon, and its terminal
/// stopping distance v^2 / (2 b) is unbounded (5e13 m at -1e-12; NaN and
/// infinite statistics below), so weaker values are refused.
pub const L2C_MIN_FALLBACK_DECEL: Real = 0.5;
/// Band beyond the vehicle's limits within which an ego state is accepted
/// and planned back inside them at the rate limits (a fraction: of the
/// acceleration range above `accel_max`, of `steer_max`). Beyond it
/// `l2c_plan`, `l2c_extract_maneuver` and `l2c_solve_mpc` return
/// `L2C_ERR_EGO_ACCEL` or `L2C_ERR_EGO_STEER`. It equals
/// `L2C_ADMISSIBLE_RELATIVE`, the band a plan's own points may use.
pub const L2C_EGO_LIMIT_RELATIVE: Real = 0.1;
/// Band of the ego's lateral acceleration v^2 tan|steer| / wheelbase
/// above `lateral_accel_max` (a fraction of it) within which the ego is
/// accepted and planned back inside the limit; beyond it the calls return
/// `L2C_ERR_EGO_LATERAL_ACCEL`. Wider than `L2C_EGO_LIMIT_RELATIVE`:
/// `lateral_accel_max` is a comfort limit (4 m/s^2 by default), and
/// recorded drivers turn above it (4.4-5.3 m/s^2 on 55 cycles of one
/// real-traffic file, refused with the narrower band); up to twice the
/// default, about 0.8 g, the tyres still hold and the kinematic bicycle
/// describes the car.
pub const L2C_EGO_LATERAL_RELATIVE: Real = 1.0;
const _: () = assert!(L2C_EGO_LIMIT_RELATIVE == crate::mpc::admissible::L2C_ADMISSIBLE_RELATIVE);
/// Default SQP iteration cap: real-time iterations. Each cycle starts from
/// the previous plan, so a few SQP iterations per 10 Hz cycle track the
/// optimum (the closed-loop tables of the README were measured with these
/// defaults); raise it (and the ADMM cap) for a converged solve.
pub const DEFAULT_SQP_MAX_ITERATIONS: u32 = 3;
/// Default ADMM iteration cap per QP. ADMM converges linearly and slowly on
/// the MPC's QPs (hundreds to thousands of iterations to 1e-4, OSQP 0.6
/// likewise), so the real-time default caps each QP and lets the SQP's line
/// search and the next cycles refine the plan.
pub const DEFAULT_ADMM_MAX_ITERATIONS: u32 = 50;
/// QP rows per MPC stage (actuator limits, the speed within the step,
/// state and lateral-acceleration limits, Frenet factor, bumper bounds, 12
/// tube rows): the second dimension of `l2c_warm_start.multipliers`.
pub const L2C_MPC_ROWS: usize = 22;
/// Factor on `sqp_max_iterations` for a cold start: a plan without a
/// previous plan to refine (the first after `l2c_init`, or after a stop or
/// a fallback) runs up to this many times the SQP cap (its QPs up to
/// `L2C_COLD_START_ADMM_FACTOR` times the ADMM cap). The worst case of a
/// plan is therefore the cold start's.
pub const L2C_COLD_START_SQP_FACTOR: u32 = 3;
/// Factor on `admm_max_iterations` for a cold start (see
/// `L2C_COLD_START_SQP_FACTOR`).
pub const L2C_COLD_START_ADMM_FACTOR: u32 = 8;
/// `qp_solver`: the Riccati-based primal-dual interior-point method
/// on the horizon's stage structure: converges on the MPC's QPs in 10-30
/// iterations; a warm cycle costs 0.8-1.4 times the ADMM's instructions.
pub const L2C_QP_SOLVER_IPM: u32 = 0;
/// `qp_solver`: ADMM with a Riccati primal step on the horizon's stage
/// structure (OSQP's splitting; first-order: its QPs stop at the cap
/// before they converge far more often than the IPM's).
pub const L2C_QP_SOLVER_ADMM: u32 = 1;
/// Default QP solver of the SQP: the interior-point method (issue 12: it
/// converges where the ADMM stops at its cap, and its worst case is the
/// smaller; the ADMM stays selectable).
pub const DEFAULT_QP_SOLVER: u32 = L2C_QP_SOLVER_IPM;
/// Default interior-point iteration cap per QP (one Riccati factorisation
/// each). The MPC's QPs converge in 10-30 iterations to 1e-8 (tests/lqp.rs
/// against clarabel); a cold start uses this cap too (its multipliers
/// start afresh, the warm start of the SQP's later QPs only shortens the
/// solve).
pub const DEFAULT_IPM_MAX_ITERATIONS: u32 = 30;
/// Default interior-point tolerance (absolute and relative; see
/// `lqp::ipm`): 1e-5 relative is 1 mm on a 100 m arc-length row, the
/// amount at which a hard row's slack is reported as a violation. On the
/// plan bench's loops (300 cycles) it needs 20-35 % fewer iterations than
/// 1e-7 (with the multiplier warm start of the SQP's QPs) with the same
/// outcome counts up to the loops' sensitivity.
pub const DEFAULT_IPM_TOLERANCE: Real = 1e-5;
/// Default RK4 substeps per time step of the MPC model.
pub const DEFAULT_RK4_SUBSTEPS: u32 = 2;
/// Default ADMM tolerance (absolute and relative).
pub const DEFAULT_ADMM_TOLERANCE: Real = 1e-4;
/// Default SQP step tolerance: max |delta u| over the horizon [control units].
pub const DEFAULT_SQP_TOLERANCE: Real = 1e-3;
/// Default hard-constraint slack above which a plan reports a violated constraint [m].
pub const DEFAULT_VIOLATION_TOLERANCE: Real = 1e-3;
/// Default weights of the MPC cost (Sec. IV; see `MpcParams`).
pub const DEFAULT_MPC_WEIGHTS: MpcWeights = MpcWeights {
    progress: 0.5,
    speed_ref: 1.0,
    accel_ref: 0.1,
    cruise: 0.5,
    speed_limit: 50.0,
    lateral: 0.2,
    heading: 2.0,
    accel: 0.5,
    jerk: 0.2,
    steer: 1.0,
    steer_rate: 5.0,
    lateral_accel: 0.2,
    terminal: 5.0,
    hard_slack: 1e3,
    soft_tube: 20.0,
};

/// Default iteration cap of one tube QP.
pub const DEFAULT_TUBE_QP_MAX_ITERATIONS: u32 = 64;

/// Lab2Car configurations (supplement "Ablations", Table II), each enabling
/// a superset of the components of the one before (except the last, which
/// is `StayAhead` without the tracking cost).
#[repr(u32)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Configuration {
    /// Baseline fit only: no constraints, no tracking cost, speed limit.
    Baseline = 0,
    /// Plus longitudinal tracking costs at the waypoint projections.
    Tracking = 1,
    /// Plus lateral tubes from the drivable map; narrow tubes become longitudinal bounds.
    Map = 2,
    /// Plus obstacles: lateral within the lateral threshold, stay-behind
    /// longitudinal bounds closer than the longitudinal threshold.
    StayBehind = 3,
    /// Longitudinal bounds decided at the reference position at t (stay
    /// behind or stay ahead); needs a trajectory sketch (timestamps).
    StayAhead = 4,
    /// `StayAhead` without the tracking cost (Table II).
    StayAheadNoTracking = 5,
}

impl Configuration {
    /// The configuration for a `u32` from C, or `None` when out of range.
    pub fn from_u32(v: u32) -> Option<Configuration> {
        match v {
            0 => Some(Configuration::Baseline),
            1 => Some(Configuration::Tracking),
            2 => Some(Configuration::Map),
            3 => Some(Configuration::StayBehind),
            4 => Some(Configuration::StayAhead),
            5 => Some(Configuration::StayAheadNoTracking),
            _ => None,
        }
    }
    /// Whether the MPC tracks s_ref / v_ref / a_ref.
    pub fn tracks(self) -> bool {
        matches!(
            self,
            Configuration::Tracking
                | Configuration::Map
                | Configuration::StayBehind
                | Configuration::StayAhead
        )
    }
    /// Whether the drivable map constrains the plan.
    pub fn uses_map(self) -> bool {
        !matches!(self, Configuration::Baseline | Configuration::Tracking)
    }
    /// Whether dynamic obstacles constrain the plan.
    pub fn uses_obstacles(self) -> bool {
        matches!(
            self,
            Configuration::StayBehind
                | Configuration::StayAhead
                | Configuration::StayAheadNoTracking
        )
    }
    /// Whether longitudinal bounds are decided at the reference position (stay-ahead).
    pub fn stays_ahead(self) -> bool {
        matches!(
            self,
            Configuration::StayAhead | Configuration::StayAheadNoTracking
        )
    }
}

/// Maneuver extraction parameters (Sec. III-B to III-E).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ManeuverParams {
    /// A `Configuration` value, 0..=5 (default 4, `StayAhead`).
    pub configuration: u32,
    /// Iteration cap of one tube QP, in 1..=1000 (next to `configuration`,
    /// so the struct has no padding bytes).
    pub tube_qp_max_iterations: u32,
    /// Time step of the grid [s], in [0.01, 1].
    pub dt: Real,
    /// Lateral threshold [m], in [0.5, 50].
    pub lateral_threshold: Real,
    /// Longitudinal threshold [m], in [0, lateral_threshold].
    pub longitudinal_threshold: Real,
    /// Narrowest drivable tube before it becomes a longitudinal bound [m], in [0, 20].
    pub min_tube_width: Real,
    /// Gap between a bumper and the obstacle point that bounds it [m], in [0, 20].
    pub longitudinal_margin: Real,
    /// Tube knot spacing along the baseline [m], in [0.1, 10] (stretched when
    /// the baseline needs more than `L2C_MAX_TUBE_KNOTS`).
    pub tube_knot_spacing: Real,
    /// First-difference regularisation weight of the tube QP, in [0, 1e4].
    pub tube_smoothing: Real,
    /// Clearance of the soft tubes inside the hard tubes [m], in [0, 5].
    pub soft_clearance: Real,
    /// Map ray-cast station spacing [m], in [0.05, 10]; the extraction uses
    /// at most the raster resolution, so that no cell fits between two rays
    /// (stretched when the baseline needs more than `L2C_MAX_RAY_SAMPLES`).
    pub ray_spacing: Real,
    /// Largest spacing of densified obstacle hull points [m], in [0.01, 2].
    pub hull_spacing: Real,
}

/// Weights of the MPC cost (Sec. IV). The cost is the sum over the stages
/// of 1/2 sum_i w_i r_i^2 (residuals r_i below).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MpcWeights {
    /// (s - s_ref(t_k)) [1/m^2], when the configuration tracks.
    pub progress: Real,
    /// (v - v_ref(t_k)) [s^2/m^2], when the configuration tracks.
    pub speed_ref: Real,
    /// (a - a_ref(t_k)), when the configuration tracks.
    pub accel_ref: Real,
    /// (v - speed limit), when the configuration does not track (the paper's
    /// Baseline: "allowed to accelerate to the speed limit").
    pub cruise: Real,
    /// Quadratic penalty on speed above the limit.
    pub speed_limit: Real,
    /// Lateral offset n from the baseline.
    pub lateral: Real,
    /// Heading omega relative to the baseline.
    pub heading: Real,
    /// Acceleration a (comfort).
    pub accel: Real,
    /// Jerk (comfort), > 0.
    pub jerk: Real,
    /// Steering angle beta.
    pub steer: Real,
    /// Steering rate (comfort), > 0.
    pub steer_rate: Real,
    /// Lateral acceleration v^2 tan(beta) / L (comfort).
    pub lateral_accel: Real,
    /// Factor on the state terms at the last time step (terminal cost), >= 0.
    pub terminal: Real,
    /// Exact (L1) penalty per metre of slack on hard constraints (tubes,
    /// bumpers, v >= 0, lateral acceleration, 1 - kappa n >= 0.1); large
    /// enough that slack is used only when nothing else is feasible.
    pub hard_slack: Real,
    /// Quadratic penalty on entering the soft clearance inside a hard tube.
    pub soft_tube: Real,
}

/// MPC limits, weights and solver settings (Sec. IV).
///
/// Worst-case cost, for budgeting a cycle. A plan runs at most S SQP
/// iterations (`sqp_max_iterations`, times `L2C_COLD_START_SQP_FACTOR` = 3
/// on a cold start) of at most Q QP iterations each (`ipm_max_iterations`;
/// or `admm_max_iterations`, times `L2C_COLD_START_ADMM_FACTOR` = 8 cold).
/// With `fixed_iterations` = 1 every cap runs in full (constant work) and
/// a plan costs about E + S (L + Q C) instructions, measured on x86-64
/// (callgrind, the reference problem: 16 obstacles, an 800 x 160 raster):
/// interior-point QP E = 10.5 M, L = 5.2 M + 0.73 M per `rk4_substeps`
/// above 2, C = 1.25 M; ADMM E = 11.4 M, L = 11.0 M + 0.75 M per substep
/// above 2, C = 0.27 M (at 57ee3fd). So the defaults' worst case (a cold
/// start) is about 381 M instructions with the interior-point QP and
/// 1,036 M with the ADMM, and the largest accepted caps (50 x 3 SQP
/// iterations, 200 interior-point or 10,000 x 8 ADMM iterations, 16
/// substeps) about 40 G and 3,250 G. E is
/// the reference problem's fit and extraction (6.0 M of it; the exact arc
/// length merged after 57ee3fd adds about 3 M); an extraction
/// at full capacity (64 obstacles, the largest raster) costs more and is
/// not part of these figures. Convert to time with a measurement on the
/// target core; the instruction mix is the same code, but cycles per
/// instruction differ.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MpcParams {
    /// Cost weights.
    pub weights: MpcWeights,
    /// Jerk lower limit [m/s^3], in [-50, 0).
    pub jerk_min: Real,
    /// Jerk upper limit [m/s^3], in (0, 50].
    pub jerk_max: Real,
    /// Steering-rate limit [rad/s], in (0, 5].
    pub steer_rate_max: Real,
    /// Steering-angle limit [rad], in (0, 1.2].
    pub steer_max: Real,
    /// Acceleration lower limit [m/s^2], in [-15, 0).
    pub accel_min: Real,
    /// Acceleration upper limit [m/s^2], in (0, 10].
    pub accel_max: Real,
    /// Lateral-acceleration limit [m/s^2], in (0, 15].
    pub lateral_accel_max: Real,
    /// Deceleration of the fallback trajectory [m/s^2], in [accel_min,
    /// -`L2C_MIN_FALLBACK_DECEL`] (at most -0.5: a fallback that brakes).
    pub fallback_accel: Real,
    /// ADMM tolerance eps_abs = eps_rel, in [1e-9, 1e-1].
    pub admm_tolerance: Real,
    /// SQP stops when max |delta u| falls below this, in [1e-9, 1].
    pub sqp_tolerance: Real,
    /// Slack of a hard constraint above this is a violation [m], in [1e-6, 1].
    pub violation_tolerance: Real,
    /// SQP iteration cap of a warm-started plan, 1..=50 (a cold start: times
    /// `L2C_COLD_START_SQP_FACTOR`).
    pub sqp_max_iterations: u32,
    /// ADMM iteration cap per QP of a warm-started plan, 1..=10000 (a cold
    /// start: times `L2C_COLD_START_ADMM_FACTOR`).
    pub admm_max_iterations: u32,
    /// RK4 substeps per time step, 1..=16.
    pub rk4_substeps: u32,
    /// 1: constant work (every SQP, ADMM, polish and line-search loop runs to
    /// its cap, every per-iteration test takes its costliest path; a cold
    /// start runs the cold caps), 0: stop early.
    pub fixed_iterations: u32,
    /// QP solver of the SQP: `L2C_QP_SOLVER_ADMM` (the default) or
    /// `L2C_QP_SOLVER_IPM`.
    pub qp_solver: u32,
    /// Interior-point iteration cap per QP, 1..=200 (cold and warm starts
    /// alike).
    pub ipm_max_iterations: u32,
    /// Interior-point tolerance eps_abs = eps_rel, in [1e-12, 1e-2].
    pub ipm_tolerance: Real,
}

/// Vehicle geometry. The reference point is the rear axle.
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
    /// |B C - W|^2 + c_reg^2 |R C|^2), in [L2C_MIN_C_REG = 1e-8, 1e3].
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
    /// 1: an untimed path ends in a stop (the rear axle stops at most 1 m,
    /// plus up to one `dist_max`, past its last waypoint); 0 (default): the
    /// baseline continues beyond the path's end along its end tangent for
    /// the horizon's reach, so the end of a path is not a wall. A timed
    /// sketch asks for a stop by itself (its last segment slower than
    /// `L2C_SKETCH_STOP_SPEED`). Only the plan's ego-anchored fit uses it.
    pub stop_at_path_end: u32,
    /// Always 0 (keeps the struct free of padding bytes).
    pub reserved: u32,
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
    /// Maneuver extraction.
    pub maneuver: ManeuverParams,
    /// MPC (Sec. IV).
    pub mpc: MpcParams,
}

impl Default for Params {
    fn default() -> Self {
        Params::defaults()
    }
}

impl Params {
    /// The default parameters (named constants above), usable in `const` contexts.
    pub const fn defaults() -> Params {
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
                stop_at_path_end: 0,
                reserved: 0,
            },
            maneuver: ManeuverParams {
                configuration: Configuration::StayAhead as u32,
                tube_qp_max_iterations: DEFAULT_TUBE_QP_MAX_ITERATIONS,
                dt: DEFAULT_DT,
                lateral_threshold: DEFAULT_LATERAL_THRESHOLD,
                longitudinal_threshold: DEFAULT_LONGITUDINAL_THRESHOLD,
                min_tube_width: DEFAULT_MIN_TUBE_WIDTH,
                longitudinal_margin: DEFAULT_LONGITUDINAL_MARGIN,
                tube_knot_spacing: DEFAULT_TUBE_KNOT_SPACING,
                tube_smoothing: DEFAULT_TUBE_SMOOTHING,
                soft_clearance: DEFAULT_SOFT_CLEARANCE,
                ray_spacing: DEFAULT_RAY_SPACING,
                hull_spacing: DEFAULT_HULL_SPACING,
            },
            mpc: MpcParams {
                weights: DEFAULT_MPC_WEIGHTS,
                jerk_min: DEFAULT_JERK_MIN,
                jerk_max: DEFAULT_JERK_MAX,
                steer_rate_max: DEFAULT_STEER_RATE_MAX,
                steer_max: DEFAULT_STEER_MAX,
                accel_min: DEFAULT_ACCEL_MIN,
                accel_max: DEFAULT_ACCEL_MAX,
                lateral_accel_max: DEFAULT_LATERAL_ACCEL_MAX,
                fallback_accel: DEFAULT_FALLBACK_ACCEL,
                admm_tolerance: DEFAULT_ADMM_TOLERANCE,
                sqp_tolerance: DEFAULT_SQP_TOLERANCE,
                violation_tolerance: DEFAULT_VIOLATION_TOLERANCE,
                sqp_max_iterations: DEFAULT_SQP_MAX_ITERATIONS,
                admm_max_iterations: DEFAULT_ADMM_MAX_ITERATIONS,
                rk4_substeps: DEFAULT_RK4_SUBSTEPS,
                fixed_iterations: 0,
                qp_solver: DEFAULT_QP_SOLVER,
                ipm_max_iterations: DEFAULT_IPM_MAX_ITERATIONS,
                ipm_tolerance: DEFAULT_IPM_TOLERANCE,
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
        self.check().0
    }

    /// [`Params::validate`], naming the offending field: `(status, name)`,
    /// where `name` is the dotted C name of the first field found NaN or
    /// infinite (`Status::ErrNonFinite`) or, if all are finite, the first
    /// field outside its documented range (`Status::ErrInvalidParams`), in
    /// declaration order; `(Status::Ok, c"")` when every field is valid.
    /// The non-MPC fields are checked before the MPC's.
    pub fn check(&self) -> (Status, &'static CStr) {
        let v = &self.vehicle;
        let b = &self.baseline;
        let m = &self.maneuver;
        let checks = [
            real(c"vehicle.front_length", v.front_length, 0.1, 20.0),
            real(c"vehicle.rear_length", v.rear_length, 0.0, 10.0),
            real(c"vehicle.width", v.width, 0.1, 5.0),
            Check {
                ok: within(v.wheelbase, 0.1, 10.0) && v.wheelbase <= v.front_length,
                ..real(c"vehicle.wheelbase", v.wheelbase, 0.0, 0.0)
            },
            real(c"baseline.dist_max", b.dist_max, 0.1, 50.0),
            real(c"baseline.c_reg", b.c_reg, L2C_MIN_C_REG, 1e3),
            real(c"baseline.extension_behind", b.extension_behind, 0.0, 100.0),
            real(c"baseline.merge_distance", b.merge_distance, 1e-9, 1.0),
            cond(
                c"baseline.projection_samples_per_unit",
                b.projection_samples_per_unit >= 1
                    && b.projection_samples_per_unit as usize <= L2C_MAX_SAMPLES_PER_UNIT,
            ),
            cond(
                c"baseline.projection_iterations",
                b.projection_iterations >= 1
                    && b.projection_iterations <= L2C_MAX_PROJECTION_ITERATIONS,
            ),
            cond(c"baseline.stop_at_path_end", b.stop_at_path_end <= 1),
            cond(c"baseline.reserved", b.reserved == 0),
            cond(
                c"maneuver.configuration",
                Configuration::from_u32(m.configuration).is_some(),
            ),
            real(c"maneuver.dt", m.dt, 0.01, 1.0),
            real(
                c"maneuver.lateral_threshold",
                m.lateral_threshold,
                0.5,
                50.0,
            ),
            real(
                c"maneuver.longitudinal_threshold",
                m.longitudinal_threshold,
                0.0,
                m.lateral_threshold,
            ),
            real(c"maneuver.min_tube_width", m.min_tube_width, 0.0, 20.0),
            real(
                c"maneuver.longitudinal_margin",
                m.longitudinal_margin,
                0.0,
                20.0,
            ),
            real(
                c"maneuver.tube_knot_spacing",
                m.tube_knot_spacing,
                0.1,
                10.0,
            ),
            real(c"maneuver.tube_smoothing", m.tube_smoothing, 0.0, 1e4),
            real(c"maneuver.soft_clearance", m.soft_clearance, 0.0, 5.0),
            real(c"maneuver.ray_spacing", m.ray_spacing, 0.05, 10.0),
            real(c"maneuver.hull_spacing", m.hull_spacing, 0.01, 2.0),
            cond(
                c"maneuver.tube_qp_max_iterations",
                (1..=1000).contains(&m.tube_qp_max_iterations),
            ),
        ];
        match first_failure(&checks) {
            Some(failure) => failure,
            None => self.mpc.check(),
        }
    }
}

/// One field's check: its dotted C name, whether it is finite, and whether
/// it lies in its documented range.
#[derive(Clone, Copy)]
struct Check {
    name: &'static CStr,
    finite: bool,
    ok: bool,
}

/// A real field in [lo, hi].
fn real(name: &'static CStr, x: Real, lo: Real, hi: Real) -> Check {
    Check {
        name,
        finite: x.is_finite(),
        ok: within(x, lo, hi),
    }
}

/// An integer or derived condition.
fn cond(name: &'static CStr, ok: bool) -> Check {
    Check {
        name,
        finite: true,
        ok,
    }
}

/// The first non-finite field (`ErrNonFinite`), else the first field out of
/// range (`ErrInvalidParams`), else None.
fn first_failure(checks: &[Check]) -> Option<(Status, &'static CStr)> {
    if let Some(c) = checks.iter().find(|c| !c.finite) {
        return Some((Status::ErrNonFinite, c.name));
    }
    checks
        .iter()
        .find(|c| !c.ok)
        .map(|c| (Status::ErrInvalidParams, c.name))
}

impl MpcParams {
    /// Checks every field against its documented range (`Status::ErrNonFinite`
    /// for NaN or infinite values, `Status::ErrInvalidParams` otherwise).
    pub fn validate(&self) -> Status {
        self.check().0
    }

    /// [`MpcParams::validate`] naming the offending field (as
    /// [`Params::check`], names prefixed `mpc.`).
    pub fn check(&self) -> (Status, &'static CStr) {
        let w = &self.weights;
        let weight = |name, x| real(name, x, 0.0, 1e6);
        let checks = [
            weight(c"mpc.weights.progress", w.progress),
            weight(c"mpc.weights.speed_ref", w.speed_ref),
            weight(c"mpc.weights.accel_ref", w.accel_ref),
            weight(c"mpc.weights.cruise", w.cruise),
            weight(c"mpc.weights.speed_limit", w.speed_limit),
            weight(c"mpc.weights.lateral", w.lateral),
            weight(c"mpc.weights.heading", w.heading),
            weight(c"mpc.weights.accel", w.accel),
            Check {
                ok: within(w.jerk, 0.0, 1e6) && w.jerk > 0.0,
                ..weight(c"mpc.weights.jerk", w.jerk)
            },
            weight(c"mpc.weights.steer", w.steer),
            Check {
                ok: within(w.steer_rate, 0.0, 1e6) && w.steer_rate > 0.0,
                ..weight(c"mpc.weights.steer_rate", w.steer_rate)
            },
            weight(c"mpc.weights.lateral_accel", w.lateral_accel),
            weight(c"mpc.weights.terminal", w.terminal),
            weight(c"mpc.weights.hard_slack", w.hard_slack),
            weight(c"mpc.weights.soft_tube", w.soft_tube),
            open_below(c"mpc.jerk_min", self.jerk_min, -50.0),
            open_above(c"mpc.jerk_max", self.jerk_max, 50.0),
            open_above(c"mpc.steer_rate_max", self.steer_rate_max, 5.0),
            open_above(c"mpc.steer_max", self.steer_max, 1.2),
            open_below(c"mpc.accel_min", self.accel_min, -15.0),
            open_above(c"mpc.accel_max", self.accel_max, 10.0),
            open_above(c"mpc.lateral_accel_max", self.lateral_accel_max, 15.0),
            Check {
                ok: within(self.fallback_accel, self.accel_min, -L2C_MIN_FALLBACK_DECEL),
                ..real(c"mpc.fallback_accel", self.fallback_accel, 0.0, 0.0)
            },
            real(c"mpc.admm_tolerance", self.admm_tolerance, 1e-9, 1e-1),
            real(c"mpc.sqp_tolerance", self.sqp_tolerance, 1e-9, 1.0),
            real(
                c"mpc.violation_tolerance",
                self.violation_tolerance,
                1e-6,
                1.0,
            ),
            cond(
                c"mpc.sqp_max_iterations",
                (1..=50).contains(&self.sqp_max_iterations),
            ),
            cond(
                c"mpc.admm_max_iterations",
                (1..=10_000).contains(&self.admm_max_iterations),
            ),
            cond(c"mpc.rk4_substeps", (1..=16).contains(&self.rk4_substeps)),
            cond(c"mpc.fixed_iterations", self.fixed_iterations <= 1),
            cond(c"mpc.qp_solver", self.qp_solver <= L2C_QP_SOLVER_ADMM),
            cond(
                c"mpc.ipm_max_iterations",
                (1..=200).contains(&self.ipm_max_iterations),
            ),
            real(c"mpc.ipm_tolerance", self.ipm_tolerance, 1e-12, 1e-2),
        ];
        first_failure(&checks).unwrap_or((Status::Ok, c""))
    }
}

/// A real field in [lo, 0) (a strictly negative limit).
fn open_below(name: &'static CStr, x: Real, lo: Real) -> Check {
    Check {
        ok: within(x, lo, 0.0) && x < 0.0,
        ..real(name, x, lo, 0.0)
    }
}

/// A real field in (0, hi] (a strictly positive limit).
fn open_above(name: &'static CStr, x: Real, hi: Real) -> Check {
    Check {
        ok: within(x, 0.0, hi) && x > 0.0,
        ..real(name, x, 0.0, hi)
    }
}
