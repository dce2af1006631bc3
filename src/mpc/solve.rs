//! The MPC stage of the pipeline: from a maneuver and the ego state to the
//! output trajectory (Sec. IV). Builds the curvature table, warm-starts
//! from the previous cycle, runs the SQP, falls back to a controlled stop
//! when the solve fails, and writes the trajectory, statistics and
//! deviation report.
//!
//! Warm start across cycles: the SQP's iterate is the control sequence
//! (jerk, steer rate), which does not depend on the baseline's frame, so
//! the previous cycle's plan is carried over by interpolating its controls
//! in time (the planning cycle need not equal dt) and rolling them out from
//! the new state on the new baseline; the states of the previous plan are
//! thereby re-expressed on the new baseline exactly, not approximately.

use super::admissible::{self, L2C_FALLBACK_NONE, L2C_FALLBACK_SOLVER_FAILED};
use super::curvature::CurvatureTable;
use super::fallback::{braking_controls, guard_standstill, rollout_standstill, MapPose};
use super::model::{
    cartesian_pose, Control, State, IDX_A, IDX_BETA, IDX_JERK, IDX_N, IDX_OMEGA, IDX_S,
    IDX_STEER_RATE, IDX_V, L2C_MPC_CONTROLS,
};
use super::ocp::{
    OcpContext, ROWS, ROW_ACCEL, ROW_FRENET, ROW_FRONT, ROW_JERK, ROW_LATERAL_ACCEL, ROW_REAR,
    ROW_SPEED, ROW_SPEED_DIP, ROW_STEER, ROW_STEER_RATE, ROW_TUBE,
};
use super::output::*;
use super::scalar::min;
use super::sqp::{self, rollout, SqpOutcome, SqpScratch};
use crate::config::{
    Params, L2C_HORIZON, L2C_MAX_ABS_TIME, L2C_MAX_WAYPOINTS, L2C_MPC_ROWS, L2C_TIME_POINTS,
};
use crate::lqp::{LqpStatus, LQP_NC, LQP_RHO_MAX, LQP_RHO_MIN};
use crate::maneuver::{EgoState, Maneuver};
use crate::mpc::model::FrenetBicycle;
use crate::sketch::Sketch;
use crate::spline::Baseline;
use crate::status::Status;
use crate::Real;

const N: usize = L2C_HORIZON;

/// The previous cycle's controls, for the warm start.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WarmStart {
    /// 1 when `u` holds a plan (a u32, not a bool, so that every bit
    /// pattern of the workspace's opaque MPC storage is a valid value).
    pub valid: u32,
    /// Time of its first point [s].
    pub time: Real,
    /// Its time step [s].
    pub dt: Real,
    /// Its controls.
    pub u: [Control; N],
}

/// Memory of the MPC stage (part of the workspace).
#[derive(Clone, Debug)]
pub struct MpcScratch {
    /// The SQP and its QP.
    pub sqp: SqpScratch,
    /// kappa(s) of the current baseline.
    pub curvature: CurvatureTable,
    /// The previous cycle's plan.
    pub warm: WarmStart,
    /// The sketch's waypoints in spline space (s, n), for the deviation report.
    pub sketch_sn: [[Real; 2]; L2C_MAX_WAYPOINTS],
    /// Number of entries of `sketch_sn` (0: no sketch, lateral deviation = n).
    pub sketch_count: usize,
}

/// The state `l2c_plan` carries from one cycle to the next: the previous
/// plan's controls and its last QP's multipliers and ADMM penalty, which
/// warm-start the next solve (Sec. IV; shifted by the elapsed time).
/// Everything else a cycle computes comes from its `l2c_input` and the
/// parameters, so an `l2c_input` plus this state is a complete record of a
/// cycle: replaying both into a workspace initialised with the same
/// parameters reproduces the cycle's output bit for bit. About 7.6 KB.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WarmStartState {
    /// 1 when the fields hold a plan, 0 for none (the next plan is a cold
    /// start).
    pub valid: u32,
    /// Always 0 (keeps the struct free of padding bytes).
    pub reserved: u32,
    /// Time of the plan's first point [s] (the `time` of its cycle).
    pub time: Real,
    /// The plan's time step [s].
    pub dt: Real,
    /// The ADMM penalty rho of the plan's last QP.
    pub rho: Real,
    /// The plan's controls per step k = 0..`L2C_HORIZON`-1: jerk [m/s^3]
    /// and steering rate [rad/s].
    pub controls: [[Real; 2]; L2C_HORIZON],
    /// The multipliers of the plan's last QP, per step k =
    /// 0..=`L2C_HORIZON` and QP row (`L2C_MPC_ROWS` per step; units of the
    /// cost per unit of the row).
    pub multipliers: [[Real; L2C_MPC_ROWS]; L2C_TIME_POINTS],
}

const _: () = assert!(L2C_MPC_CONTROLS == 2 && L2C_MPC_ROWS == LQP_NC);

/// Largest accepted |multiplier| of a warm start set from outside.
const WARM_MULTIPLIER_MAX: Real = 1e15;

impl MpcScratch {
    /// Empty scratch, no warm start.
    pub const fn new() -> MpcScratch {
        MpcScratch {
            sqp: SqpScratch::new(),
            curvature: CurvatureTable::zeroed(),
            warm: WarmStart {
                valid: 0,
                time: 0.0,
                dt: 0.0,
                u: [[0.0; L2C_MPC_CONTROLS]; N],
            },
            sketch_sn: [[0.0; 2]; L2C_MAX_WAYPOINTS],
            sketch_count: 0,
        }
    }

    /// The warm start the next solve will use (see [`WarmStartState`]).
    pub fn warm_start_state(&self) -> WarmStartState {
        WarmStartState {
            valid: u32::from(self.warm.valid == 1),
            reserved: 0,
            time: self.warm.time,
            dt: self.warm.dt,
            rho: self.sqp.lqp.rho,
            controls: self.warm.u,
            multipliers: self.sqp.lqp.y,
        }
    }

    /// Replaces the warm start (for replaying a recorded cycle, or a cold
    /// start with `valid = 0`), validated as `l2c_set_warm_start` documents;
    /// on an error nothing changes.
    pub fn set_warm_start_state(&mut self, warm: &WarmStartState) -> Status {
        if warm.valid > 1 || warm.reserved != 0 {
            return Status::ErrInvalidArgument;
        }
        if warm.valid == 0 {
            self.warm.valid = 0;
            return Status::Ok;
        }
        let finite = warm.time.is_finite()
            && warm.dt.is_finite()
            && warm.rho.is_finite()
            && warm.controls.iter().flatten().all(|c| c.is_finite())
            && warm.multipliers.iter().flatten().all(|y| y.is_finite());
        if !finite {
            return Status::ErrNonFinite;
        }
        let in_range = warm.time.abs() <= L2C_MAX_ABS_TIME
            && (0.01..=1.0).contains(&warm.dt)
            && (LQP_RHO_MIN..=LQP_RHO_MAX).contains(&warm.rho)
            && warm.controls.iter().flatten().all(|c| c.abs() <= 1e3)
            && warm
                .multipliers
                .iter()
                .flatten()
                .all(|y| y.abs() <= WARM_MULTIPLIER_MAX);
        if !in_range {
            return Status::ErrOutOfRange;
        }
        self.warm = WarmStart {
            valid: 1,
            time: warm.time,
            dt: warm.dt,
            u: warm.controls,
        };
        self.sqp.lqp.rho = warm.rho;
        self.sqp.lqp.y = warm.multipliers;
        Status::Ok
    }

    /// Projects the sketch's waypoints onto `baseline` for the deviation report.
    pub fn set_sketch(&mut self, baseline: &Baseline, sketch: &Sketch) {
        let it = baseline.projection_iterations.max(1);
        let mut count = 0;
        for (w, slot) in sketch.valid_points().iter().zip(self.sketch_sn.iter_mut()) {
            let q = baseline.project(w.x, w.y, it);
            *slot = [q.s, q.n];
            count += 1;
        }
        self.sketch_count = count;
    }
}

/// The sketch's lateral offset at arc length s (piecewise linear between
/// consecutive waypoints `pts` = (s, n), held beyond the ends); 0 without a sketch.
fn sketch_n(pts: &[[Real; 2]], s: Real) -> Real {
    {
        let (Some(first), Some(last)) = (pts.first(), pts.last()) else {
            return 0.0;
        };
        if s <= first[0] {
            return first[1];
        }
        for w in pts.windows(2) {
            let (a, b) = (w[0], w[1]);
            if s >= a[0] && s <= b[0] {
                let len = b[0] - a[0];
                return if len > 1e-12 {
                    a[1] + (b[1] - a[1]) * (s - a[0]) / len
                } else {
                    a[1]
                };
            }
        }
        last[1]
    }
}

impl Default for MpcScratch {
    fn default() -> Self {
        MpcScratch::new()
    }
}

/// The initial guess: the previous plan's controls shifted by the elapsed
/// time (zero-order hold sampled at each new step's midpoint; beyond its
/// end, jerk and steer rate 0), or zeros. Returns true for the former (a
/// warm start).
fn initial_controls(warm: &WarmStart, time: Real, dt: Real, u: &mut [Control; N]) -> bool {
    *u = [[0.0; L2C_MPC_CONTROLS]; N];
    if warm.valid == 0 || !(warm.dt > 0.0) {
        return false;
    }
    let elapsed = time - warm.time;
    if !(elapsed >= 0.0) || elapsed > N as Real * warm.dt {
        return false;
    }
    for (k, uk) in u.iter_mut().enumerate() {
        let t = elapsed + (k as Real + 0.5) * dt;
        let idx = libm::floor(t / warm.dt);
        if idx >= 0.0 && idx < N as Real {
            if let Some(p) = warm.u.get(idx as usize) {
                *uk = *p;
            }
        }
    }
    true
}

/// The previous plan's QP multipliers (rows of stage k at its time
/// warm.time + k warm.dt) moved in place onto this cycle's grid (time +
/// k dt): stage k < N takes the linear interpolation of the previous
/// stages around its time (at most N - 1, the terminal stage's rows mean
/// something else), the terminal stage keeps the previous terminal's.
/// False (nothing moved) unless the grids have the same step and this
/// cycle is not earlier (so every source stage is at or after its target
/// and the in-place pass reads nothing it wrote).
fn shift_multipliers(
    warm: &WarmStart,
    time: Real,
    dt: Real,
    y: &mut [[Real; LQP_NC]; N + 1],
) -> bool {
    let elapsed = time - warm.time;
    if warm.dt != dt || !(elapsed >= 0.0) || elapsed > N as Real * dt {
        return false;
    }
    let shift = elapsed / dt;
    for k in 0..N {
        let f = min(k as Real + shift, (N - 1) as Real);
        let i0 = libm::floor(f);
        let w = f - i0;
        let i0 = i0 as usize;
        let i1 = (i0 + 1).min(N - 1);
        let (Some(a), Some(b)) = (y.get(i0).copied(), y.get(i1).copied()) else {
            return false;
        };
        if let Some(row) = y.get_mut(k) {
            for i in 0..LQP_NC {
                row[i] = a[i] + w * (b[i] - a[i]);
            }
        }
    }
    true
}

/// Solves the MPC on `maneuver` (extracted on `baseline`) from `ego` at
/// `time` [s] and writes `out`. `stationary`: the sketch was stationary,
/// the plan is a stop. On an input error `out` is untouched.
#[allow(clippy::too_many_arguments)]
pub fn solve_maneuver(
    baseline: &Baseline,
    params: &Params,
    maneuver: &Maneuver,
    ego: &EgoState,
    time: Real,
    stationary: bool,
    scratch: &mut MpcScratch,
    out: &mut Output,
) -> Status {
    let st = params.validate();
    if st != Status::Ok {
        return st;
    }
    if maneuver.valid != 1 || !baseline.is_valid() || !(maneuver.dt > 0.0) {
        return Status::ErrInvalidArgument;
    }
    let st = ego.validate_for(params);
    if st != Status::Ok {
        return st;
    }
    if !time.is_finite() {
        return Status::ErrNonFinite;
    }
    if time.abs() > L2C_MAX_ABS_TIME {
        return Status::ErrOutOfRange;
    }
    let st = scratch.curvature.build(baseline);
    if st != Status::Ok {
        return st;
    }
    let x0: State = [
        maneuver.ego.s,
        maneuver.ego.n,
        maneuver.ego_heading_error,
        ego.v,
        ego.a,
        ego.steer,
    ];
    if !x0.iter().all(|v| v.is_finite()) {
        return Status::ErrNonFinite;
    }
    let ctx = OcpContext::new(maneuver, &scratch.curvature, params, x0);
    let model = FrenetBicycle::new(&params.vehicle);
    let sq = &mut scratch.sqp;
    let sketch_pts = scratch.sketch_sn.get(..scratch.sketch_count).unwrap_or(&[]);
    let (outcome, info) = if stationary {
        braking_controls(&ctx, &mut sq.u);
        (L2C_OUTCOME_STOP, None)
    } else {
        let warm = initial_controls(&scratch.warm, time, maneuver.dt, &mut sq.u)
            && shift_multipliers(&scratch.warm, time, maneuver.dt, &mut sq.lqp.y);
        let mut info = sqp::solve(&ctx, sq, !warm);
        // Exact v >= 0 at standstill (`fallback::guard_standstill`); the
        // merit and violation then describe the guarded trajectory.
        if info.outcome != SqpOutcome::Failed && guard_standstill(&ctx, &mut sq.u) {
            // The release changes the speeds: the steering is projected
            // onto the lateral-acceleration limit at the new ones (its
            // jerks are within the limit boxes, which the projection keeps).
            sqp::project_limits(&ctx, &mut sq.u);
            rollout(&ctx, &model, &sq.u, &mut sq.x);
            let (c, p, w, t) = sqp::merit(&ctx, &sq.x, &sq.u);
            info.cost = c;
            info.merit = c + p;
            info.max_violation = w;
            info.slack = t;
        }
        // The returned states follow the vehicle's standstill: a step whose
        // speed crosses 0 stands at the crossing rather than reverse. The
        // speed rows keep v >= 0 within every step where the jerk limits
        // allow it, so this is the SQP's own rollout bit for bit except
        // where they cannot (braking hard just above rest: the slack they
        // pay) and within the rows' `DIP_MARGIN` windows (dips below 0.3
        // mm/s). The merit and violation stay the SQP's (its reversal is
        // the reported speed slack; the states at rest would price a brake
        // held at rest as a dip).
        if info.outcome != SqpOutcome::Failed {
            rollout_standstill(&ctx, &model, &sq.u, &mut sq.x);
        }
        let finite = sq.x.iter().all(|x| x.iter().all(|v| v.is_finite()))
            && sq.u.iter().all(|u| u.iter().all(|v| v.is_finite()));
        if info.outcome == SqpOutcome::Failed || !finite || !info.merit.is_finite() {
            braking_controls(&ctx, &mut sq.u);
            (L2C_OUTCOME_FALLBACK, Some(info))
        } else if info.max_violation > params.mpc.violation_tolerance {
            (L2C_OUTCOME_CONSTRAINT_VIOLATED, Some(info))
        } else if info.outcome == SqpOutcome::Converged {
            (L2C_OUTCOME_CONVERGED, Some(info))
        } else {
            (L2C_OUTCOME_MAX_ITERATIONS, Some(info))
        }
    };
    // The physical-limits gate (`admissible`): an SQP plan the vehicle
    // cannot drive is replaced by the braking fallback.
    let (outcome, fallback_reason) = match outcome {
        L2C_OUTCOME_FALLBACK => match info {
            Some(i) if i.last_qp == LqpStatus::PrimalInfeasible => {
                (outcome, admissible::L2C_FALLBACK_QP_INFEASIBLE)
            }
            _ => (outcome, L2C_FALLBACK_SOLVER_FAILED),
        },
        L2C_OUTCOME_STOP => (outcome, L2C_FALLBACK_NONE),
        _ => match admissible::check(params, &sq.x, &sq.u) {
            L2C_FALLBACK_NONE => {
                let frame = match admissible::check_frame(params, maneuver.dt, &sq.x, |x| {
                    pose(baseline, x)
                }) {
                    L2C_FALLBACK_NONE => {
                        map_frame_divergence(baseline, params, ego, maneuver.dt, sq)
                    }
                    reason => reason,
                };
                match frame {
                    L2C_FALLBACK_NONE => (outcome, L2C_FALLBACK_NONE),
                    reason => {
                        braking_controls(&ctx, &mut sq.u);
                        (L2C_OUTCOME_FALLBACK, reason)
                    }
                }
            }
            reason => {
                braking_controls(&ctx, &mut sq.u);
                (L2C_OUTCOME_FALLBACK, reason)
            }
        },
    };
    let stopping = matches!(outcome, L2C_OUTCOME_STOP | L2C_OUTCOME_FALLBACK);
    if stopping {
        // The stop's jerks satisfy the limits by construction; its steering
        // is held unless the lateral-acceleration limit needs less (the
        // projection); its rollout stands still rather than reverse
        // (`fallback::rollout_standstill`), and is finite for finite inputs
        // (1 - kappa n is guarded).
        sqp::project_limits(&ctx, &mut sq.u);
        rollout_standstill(&ctx, &model, &sq.u, &mut sq.x);
    }
    // Merit of the returned trajectory: the SQP's own for its iterate, a
    // fresh evaluation for a stop or fallback rollout.
    let (cost, merit, worst, total) = match info {
        Some(i) if outcome != L2C_OUTCOME_FALLBACK => (i.cost, i.merit, i.max_violation, i.slack),
        _ => {
            let (c, p, w, t) = sqp::merit(&ctx, &sq.x, &sq.u);
            (c, c + p, w, t)
        }
    };
    // A stop that still needs slack (other than running past a stationary
    // sketch's short baseline) is never reported as success.
    let is_stop = outcome == L2C_OUTCOME_STOP;
    let stop_worst = if is_stop {
        stop_violation(&ctx, &sq.x, &sq.u)
    } else {
        0.0
    };
    let outcome = if is_stop && !(stop_worst <= params.mpc.violation_tolerance) {
        L2C_OUTCOME_CONSTRAINT_VIOLATED
    } else {
        outcome
    };

    // Output (all inputs validated: from here on `out` is written in full).
    out.valid = 1;
    out.outcome = outcome;
    out.count = (N + 1) as u32;
    out.fallback_reason = fallback_reason;
    out.dt = maneuver.dt;
    let wheelbase = params.vehicle.wheelbase;
    let use_multipliers = matches!(
        outcome,
        L2C_OUTCOME_CONVERGED | L2C_OUTCOME_MAX_ITERATIONS | L2C_OUTCOME_CONSTRAINT_VIOLATED
    );
    // Every plan's poses come from the map-frame bicycle from the ego's own
    // pose (`fallback::MapPose`): an SQP plan's lie within
    // `L2C_FRAME_DIVERGENCE` of its spline-space states (checked above),
    // a stop's or fallback's follow the ego's own arc.
    let mut map_pose = MapPose {
        x: ego.x,
        y: ego.y,
        yaw: ego.heading,
    };
    for k in 0..=N {
        let x = sq.x[k];
        let u = sq.u.get(k).copied().unwrap_or([0.0; L2C_MPC_CONTROLS]);
        let (px, py) = (map_pose.x, map_pose.y);
        let yaw = libm::remainder(map_pose.yaw, 2.0 * core::f64::consts::PI);
        map_pose.advance(&x, &u, maneuver.dt, wheelbase, params.mpc.rk4_substeps);
        if let Some(p) = out.points.get_mut(k) {
            *p = TrajectoryPoint {
                t: time + k as Real * maneuver.dt,
                x: px,
                y: py,
                yaw,
                // The stop's rollout can end at v = -5e-15: rounding, not
                // reversing; report 0 so the state can be fed back as input.
                v: if x[IDX_V] < 0.0 && x[IDX_V] > -1e-9 {
                    0.0
                } else {
                    x[IDX_V]
                },
                a: x[IDX_A],
                steer: x[IDX_BETA],
                jerk: u[IDX_JERK],
                steer_rate: u[IDX_STEER_RATE],
                curvature: libm::tan(x[IDX_BETA]) / wheelbase,
                s: x[IDX_S],
                n: x[IDX_N],
            };
        }
        let refs = maneuver.has_references != 0;
        let (cause, source) = if use_multipliers {
            cause_of(&ctx, &sq.lqp.y, k, &x)
        } else {
            (L2C_CAUSE_NONE, 0)
        };
        if let Some(d) = out.deviation.get_mut(k) {
            *d = Deviation {
                lateral: x[IDX_N] - sketch_n(sketch_pts, x[IDX_S]),
                longitudinal: if refs {
                    x[IDX_S] - maneuver.s_ref.get(k).copied().unwrap_or(Real::NAN)
                } else {
                    Real::NAN
                },
                speed: if refs {
                    x[IDX_V] - maneuver.v_ref.get(k).copied().unwrap_or(Real::NAN)
                } else {
                    Real::NAN
                },
                cause,
                source,
            };
        }
    }
    out.stats = SolveStats {
        sqp_iterations: info.map_or(0, |i| i.iterations),
        admm_iterations: info.map_or(0, |i| i.admm_iterations),
        primal_residual: info.map_or(0.0, |i| i.primal_residual),
        dual_residual: info.map_or(0.0, |i| i.dual_residual),
        // For a stop, without the stub baseline's domain end (`stop_violation`).
        max_violation: if is_stop { stop_worst } else { worst },
        slack: total,
        cost,
        merit,
    };
    scratch.warm = WarmStart {
        valid: u32::from(!matches!(outcome, L2C_OUTCOME_STOP | L2C_OUTCOME_FALLBACK)),
        time,
        dt: maneuver.dt,
        u: sq.u,
    };
    match outcome {
        L2C_OUTCOME_CONSTRAINT_VIOLATED => Status::ConstraintViolated,
        L2C_OUTCOME_FALLBACK => Status::Fallback,
        L2C_OUTCOME_STOP => Status::StationarySketch,
        _ => Status::Ok,
    }
}

/// Largest distance [m] between an SQP plan's map-frame points integrated
/// by the bicycle from the ego's pose (what is returned, exactly
/// kinematic) and the map-frame points of its spline-space states (what
/// its constraints were checked on). Beyond it the spline-space model and
/// the map disagree (a curvature the table does not resolve, a state near
/// the frame's 1 - kappa n guard), and the plan is replaced by the
/// fallback (`L2C_FALLBACK_FRAME`).
pub const L2C_FRAME_DIVERGENCE: Real = 0.05;

/// `L2C_FALLBACK_FRAME` when the map-frame integration of the SQP plan in
/// `sq` leaves its spline-space points by more than `L2C_FRAME_DIVERGENCE`.
fn map_frame_divergence(
    baseline: &Baseline,
    params: &Params,
    ego: &EgoState,
    dt: Real,
    sq: &SqpScratch,
) -> u32 {
    let mut p = MapPose {
        x: ego.x,
        y: ego.y,
        yaw: ego.heading,
    };
    for k in 0..N {
        let (Some(xk), Some(uk), Some(next)) = (sq.x.get(k), sq.u.get(k), sq.x.get(k + 1)) else {
            return admissible::L2C_FALLBACK_FRAME;
        };
        p.advance(
            xk,
            uk,
            dt,
            params.vehicle.wheelbase,
            params.mpc.rk4_substeps,
        );
        let (px, py, _) = pose(baseline, next);
        if !(libm::hypot(p.x - px, p.y - py) <= L2C_FRAME_DIVERGENCE) {
            return admissible::L2C_FALLBACK_FRAME;
        }
    }
    L2C_FALLBACK_NONE
}

/// Map-frame pose of a Frenet state; beyond the baseline's ends the end
/// tangent is extended (a violated plan can run past s_end).
fn pose(baseline: &Baseline, x: &State) -> (Real, Real, Real) {
    if let Some(p) = cartesian_pose(baseline, x) {
        return p;
    }
    let len = baseline.length;
    let s_end = if x[IDX_S] > len { len } else { 0.0 };
    let mut y = *x;
    y[IDX_S] = s_end;
    match cartesian_pose(baseline, &y) {
        Some((px, py, yaw)) => {
            let ds = x[IDX_S] - s_end;
            let heading = yaw - x[IDX_OMEGA];
            (
                px + ds * libm::cos(heading),
                py + ds * libm::sin(heading),
                yaw,
            )
        }
        None => (Real::NAN, Real::NAN, Real::NAN),
    }
}

/// The row with the largest multiplier at step k (1e-6 threshold) as a cause code and source.
fn cause_of(
    ctx: &OcpContext,
    y: &[[Real; crate::lqp::LQP_NC]; N + 1],
    k: usize,
    x: &State,
) -> (u32, u32) {
    let Some(yk) = y.get(k) else {
        return (L2C_CAUSE_NONE, 0);
    };
    let mut best = 1e-6;
    let mut row = usize::MAX;
    for (i, v) in yk.iter().enumerate().take(ROWS) {
        if v.abs() > best {
            best = v.abs();
            row = i;
        }
    }
    let m = ctx.maneuver;
    let kk = k.min(N);
    match row {
        ROW_JERK => (L2C_CAUSE_JERK_LIMIT, 0),
        ROW_STEER_RATE => (L2C_CAUSE_STEER_RATE_LIMIT, 0),
        ROW_ACCEL => (L2C_CAUSE_ACCEL_LIMIT, 0),
        ROW_STEER => (L2C_CAUSE_STEER_LIMIT, 0),
        ROW_SPEED | ROW_SPEED_DIP => (L2C_CAUSE_SPEED, 0),
        ROW_LATERAL_ACCEL => (L2C_CAUSE_LATERAL_ACCEL_LIMIT, 0),
        ROW_FRENET => (L2C_CAUSE_FRENET, 0),
        ROW_FRONT => (
            L2C_CAUSE_UPPER_BOUND,
            m.upper_source.get(kk).copied().unwrap_or(0),
        ),
        ROW_REAR => (
            L2C_CAUSE_LOWER_BOUND,
            m.lower_source.get(kk).copied().unwrap_or(0),
        ),
        r if (ROW_TUBE..ROWS).contains(&r) => {
            let j = (r - ROW_TUBE) / 2;
            let side = (r - ROW_TUBE) % 2;
            let d = ctx.body_offset(j);
            let at = x[IDX_S] + d * libm::cos(x[IDX_OMEGA]);
            let h = m.knot_spacing;
            let knot = if h > 0.0 && at > 0.0 {
                libm::round(at / h) as usize
            } else {
                0
            };
            let source = m
                .tube_source
                .get(kk)
                .and_then(|t| t.get(side))
                .and_then(|t| t.get(knot.min(crate::config::L2C_MAX_TUBE_KNOTS - 1)))
                .map_or(0, |&v| u32::from(v));
            let cause = if side == 0 {
                L2C_CAUSE_TUBE_LEFT
            } else {
                L2C_CAUSE_TUBE_RIGHT
            };
            (cause, source)
        }
        _ => (L2C_CAUSE_NONE, 0),
    }
}

/// Largest hard-row slack of a stop, leaving out the domain-end bound: a
/// stationary sketch's baseline is a short stub, and a stop from speed
/// may run past its end without meeting anything (tubes and obstacle
/// bounds still count).
fn stop_violation(ctx: &OcpContext, x: &[State; N + 1], u: &[Control; N]) -> Real {
    let mut worst: Real = 0.0;
    let mut rows = [super::ocp::Row::FREE; ROWS];
    for k in 1..=N {
        let uk = u.get(k).copied().unwrap_or([0.0; L2C_MPC_CONTROLS]);
        ctx.stage_rows(k, &x[k], &uk, &mut rows);
        let domain =
            ctx.maneuver.upper_source.get(k).copied() == Some(crate::maneuver::L2C_SOURCE_DOMAIN);
        for (i, r) in rows.iter().enumerate() {
            if r.w1 == Real::INFINITY || (i == ROW_FRONT && domain) {
                continue;
            }
            let sl = r.slack(r.value);
            if sl > worst || sl.is_nan() {
                worst = sl;
            }
        }
    }
    worst
}

#[cfg(test)]
mod tests {
    use super::*;

    fn warm_at(time: Real, dt: Real) -> WarmStart {
        WarmStart {
            valid: 1,
            time,
            dt,
            u: [[0.0; L2C_MPC_CONTROLS]; N],
        }
    }

    /// y[k][i] = k + 100 i, linear in k: the shift is exact, by hand.
    fn ramp() -> [[Real; LQP_NC]; N + 1] {
        let mut y = [[0.0; LQP_NC]; N + 1];
        for (k, row) in y.iter_mut().enumerate() {
            for (i, v) in row.iter_mut().enumerate() {
                *v = k as Real + 100.0 * i as Real;
            }
        }
        y
    }

    #[test]
    fn multipliers_move_onto_the_new_grid() {
        // Half a step later: stage k takes the value at k + 1/2, capped at
        // the last non-terminal stage; the terminal stage keeps its own.
        let mut y = ramp();
        assert!(shift_multipliers(&warm_at(1.0, 0.2), 1.1, 0.2, &mut y));
        for k in 0..N {
            let expect = (k as Real + 0.5).min((N - 1) as Real);
            for i in 0..LQP_NC {
                let e = expect + 100.0 * i as Real;
                assert!(
                    (y[k][i] - e).abs() <= 1e-9,
                    "k {k} i {i}: {} vs {e}",
                    y[k][i]
                );
            }
        }
        assert_eq!(y[N], ramp()[N]);
        // Two whole steps: an exact copy from k + 2.
        let mut y = ramp();
        assert!(shift_multipliers(&warm_at(0.0, 0.2), 0.4, 0.2, &mut y));
        assert_eq!(y[0], ramp()[2]);
        assert_eq!(y[N - 3], ramp()[N - 1]);
        assert_eq!(y[N - 1], ramp()[N - 1]);
    }

    #[test]
    fn multipliers_stay_when_the_grids_do_not_match() {
        for (warm, time, dt) in [
            (warm_at(1.0, 0.2), 0.9, 0.2),       // earlier cycle
            (warm_at(1.0, 0.1), 1.1, 0.2),       // other step
            (warm_at(0.0, 0.2), 8.5, 0.2),       // beyond the horizon
            (warm_at(0.0, 0.2), Real::NAN, 0.2), // no time
        ] {
            let mut y = ramp();
            assert!(!shift_multipliers(&warm, time, dt, &mut y));
            assert_eq!(y, ramp());
        }
    }
}
