//! What a plan returns (`l2c_output`): the trajectory in the map frame at
//! every time step, the solve outcome and statistics, and the deviation
//! report (how far the plan departs from the sketch and which constraint
//! forced it).

use crate::config::L2C_TIME_POINTS;
use crate::Real;

/// Solve outcome: the SQP converged (step below `sqp_tolerance`).
pub const L2C_OUTCOME_CONVERGED: u32 = 0;
/// Solve outcome: the SQP iteration cap was reached; the best iterate is returned.
pub const L2C_OUTCOME_MAX_ITERATIONS: u32 = 1;
/// Solve outcome: a hard constraint needed slack above `violation_tolerance`;
/// the trajectory obeys the dynamics and limits but is not safe.
pub const L2C_OUTCOME_CONSTRAINT_VIOLATED: u32 = 2;
/// Solve outcome: the solve failed; the trajectory is the braking fallback.
pub const L2C_OUTCOME_FALLBACK: u32 = 3;
/// Solve outcome: the sketch is stationary; the trajectory is a stop.
pub const L2C_OUTCOME_STOP: u32 = 4;

/// Deviation cause: nothing constrained this step.
pub const L2C_CAUSE_NONE: u32 = 0;
/// Deviation cause: a jerk limit.
pub const L2C_CAUSE_JERK_LIMIT: u32 = 1;
/// Deviation cause: the steering-rate limit.
pub const L2C_CAUSE_STEER_RATE_LIMIT: u32 = 2;
/// Deviation cause: an acceleration limit.
pub const L2C_CAUSE_ACCEL_LIMIT: u32 = 3;
/// Deviation cause: the steering-angle limit.
pub const L2C_CAUSE_STEER_LIMIT: u32 = 4;
/// Deviation cause: the speed limit, or v >= 0.
pub const L2C_CAUSE_SPEED: u32 = 5;
/// Deviation cause: the lateral-acceleration limit.
pub const L2C_CAUSE_LATERAL_ACCEL_LIMIT: u32 = 6;
/// Deviation cause: the Frenet factor 1 - kappa n >= 0.1 (near the baseline's centre of curvature).
pub const L2C_CAUSE_FRENET: u32 = 7;
/// Deviation cause: the upper longitudinal bound (stay behind; `source` says whose).
pub const L2C_CAUSE_UPPER_BOUND: u32 = 8;
/// Deviation cause: the lower longitudinal bound (stay ahead; `source` says whose).
pub const L2C_CAUSE_LOWER_BOUND: u32 = 9;
/// Deviation cause: the left tube (`source` says what shaped it).
pub const L2C_CAUSE_TUBE_LEFT: u32 = 10;
/// Deviation cause: the right tube (`source` says what shaped it).
pub const L2C_CAUSE_TUBE_RIGHT: u32 = 11;

/// One point of the planned trajectory (rear axle, map frame).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TrajectoryPoint {
    /// Time [s]: the input's `time` plus k dt.
    pub t: Real,
    /// Rear axle x [m].
    pub x: Real,
    /// Rear axle y [m].
    pub y: Real,
    /// Heading [rad], counter-clockwise from +x, in [-pi, pi].
    pub yaw: Real,
    /// Speed [m/s].
    pub v: Real,
    /// Longitudinal acceleration [m/s^2].
    pub a: Real,
    /// Steering angle [rad].
    pub steer: Real,
    /// Jerk held from t to t + dt [m/s^3] (0 at the last point).
    pub jerk: Real,
    /// Steering rate held from t to t + dt [rad/s] (0 at the last point).
    pub steer_rate: Real,
    /// Path curvature tan(steer) / wheelbase [1/m].
    pub curvature: Real,
    /// Arc length along the baseline [m].
    pub s: Real,
    /// Lateral offset from the baseline [m], > 0 left.
    pub n: Real,
}

/// How far one trajectory point departs from the sketch, and why.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Deviation {
    /// n minus the sketch's lateral offset at the same arc length
    /// (interpolated between the projected waypoints) [m].
    pub lateral: Real,
    /// s minus the tracking reference s_ref(t) [m]; NaN for a path sketch.
    pub longitudinal: Real,
    /// v minus the speed reference v_ref(t) [m/s]; NaN for a path sketch.
    pub speed: Real,
    /// The constraint with the largest multiplier at this step
    /// (`L2C_CAUSE_*`), `L2C_CAUSE_NONE` when none is active.
    pub cause: u32,
    /// For bounds and tubes, the maneuver's source code (`L2C_SOURCE_*`:
    /// map, domain end, narrow tube, or `L2C_SOURCE_OBSTACLE` + index); 0 otherwise.
    pub source: u32,
}

/// Solve statistics.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SolveStats {
    /// SQP iterations.
    pub sqp_iterations: u32,
    /// ADMM iterations summed over all QPs.
    pub admm_iterations: u32,
    /// Primal residual of the last QP.
    pub primal_residual: Real,
    /// Dual residual of the last QP.
    pub dual_residual: Real,
    /// Largest hard-constraint slack over the horizon (m for tubes and bounds).
    pub max_violation: Real,
    /// Sum of hard-constraint slacks.
    pub slack: Real,
    /// Cost J of the returned trajectory (without penalties).
    pub cost: Real,
    /// Merit: cost plus constraint penalties.
    pub merit: Real,
}

/// The result of `l2c_plan` / `l2c_solve_mpc`. Caller-owned (about 5.3 KB).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Output {
    /// 1 when `points` hold a trajectory (every success and outcome code), 0 after an error.
    pub valid: u32,
    /// `L2C_OUTCOME_*`.
    pub outcome: u32,
    /// Number of points, `L2C_TIME_POINTS` when valid.
    pub count: u32,
    /// Why the trajectory is the braking fallback (`L2C_FALLBACK_*`): 0
    /// unless `outcome` is `L2C_OUTCOME_FALLBACK`. A plan outside the
    /// vehicle's physical limits is never returned: the fallback replaces it.
    pub fallback_reason: u32,
    /// Time step [s].
    pub dt: Real,
    /// The trajectory at t_k = time + k dt, k = 0..`L2C_HORIZON`.
    pub points: [TrajectoryPoint; L2C_TIME_POINTS],
    /// The deviation report per point.
    pub deviation: [Deviation; L2C_TIME_POINTS],
    /// Statistics.
    pub stats: SolveStats,
}

impl Output {
    /// An invalid, zeroed output.
    pub const ZEROED: Output = Output {
        valid: 0,
        outcome: 0,
        count: 0,
        fallback_reason: 0,
        dt: 0.0,
        points: [TrajectoryPoint {
            t: 0.0,
            x: 0.0,
            y: 0.0,
            yaw: 0.0,
            v: 0.0,
            a: 0.0,
            steer: 0.0,
            jerk: 0.0,
            steer_rate: 0.0,
            curvature: 0.0,
            s: 0.0,
            n: 0.0,
        }; L2C_TIME_POINTS],
        deviation: [Deviation {
            lateral: 0.0,
            longitudinal: 0.0,
            speed: 0.0,
            cause: 0,
            source: 0,
        }; L2C_TIME_POINTS],
        stats: SolveStats {
            sqp_iterations: 0,
            admm_iterations: 0,
            primal_residual: 0.0,
            dual_residual: 0.0,
            max_violation: 0.0,
            slack: 0.0,
            cost: 0.0,
            merit: 0.0,
        },
    };
}
