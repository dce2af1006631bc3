//! Sequential quadratic programming on the OCP of [`super::ocp`] (Sec. IV):
//! Gauss-Newton Hessian with two curvature terms ("Hessian"), QPs solved
//! on the horizon's Riccati structure ([`crate::lqp`]: ADMM by default, the
//! primal-dual interior-point method selectable by the `qp_solver`
//! parameter, see [`QpSolver`]), globalised by a backtracking line search
//! on the exact-penalty merit function.
//!
//! # Iteration (single shooting in the controls)
//!
//! The iterate is the control sequence u_0..u_{N-1}; the states are always
//! its nonlinear rollout x_{k+1} = F(x_k, u_k) (RK4 with `rk4_substeps`
//! substeps, [`super::model`]), so every iterate, and the returned plan,
//! obeys the dynamics exactly. Per iteration:
//!
//! 1. Linearise at (x, u): A_k, B_k (exact derivatives of the RK4 map), the
//!    Gauss-Newton cost blocks and the constraint rows of every stage.
//! 2. Solve the QP in the deltas (dx_0 = 0, dx_{k+1} = A_k dx_k + B_k du_k,
//!    rows g + G d within their boxes, row penalties psi): the LQP with the
//!    slack rows and the speed rows as exact penalties (always feasible:
//!    the hard limit rows' boxes contain the zero step), warm-started from
//!    the previous iteration's multipliers (the first QP of a solve starts
//!    from zero).
//! 3. Line search: u(alpha) = P(u + alpha du), alpha = 1, 1/2, ...
//!    (`LINE_SEARCH_STEPS`), P the limit projection below; accept the first
//!    alpha with phi(u(alpha)) <= phi(u) + `ARMIJO` alpha (m(du) - m(0)),
//!    where phi is the merit (cost + row penalties of the rollout) and m the
//!    QP's model of it.
//! 4. Stop when max |alpha du| < `sqp_tolerance`, the model predicts no
//!    decrease, or the iteration cap is reached (`fixed_iterations` runs
//!    every cap in full).
//!
//! # Hessian
//!
//! Gauss-Newton for the cost ([`super::ocp`]), plus two terms of the
//! Lagrangian's Hessian where a row's curvature decides what a step does,
//! each the row's multiplier y from the previous QP (the warm start's on a
//! cycle's first iteration) times d2g, kept only where it is convex (y d2g
//! >= 0), so every QP stays convex:
//!
//! * the terminal safe-set row (s_front + v^2 / (2 b) <= s_upper):
//!   y / b on Q[v][v];
//! * the speed-dip row (`ROW_SPEED_DIP`, v - a^2 / (2 jerk) >= 0 at an
//!   interior minimum): -y / jerk (1, t*)(1, t*)' on the (a, jerk) block;
//! * the bumper-corner rows (`ROW_FRONT`, `ROW_REAR`), whose smoothed
//!   |sin(omega)| has the curvature 1 / eps = 100 at omega = 0
//!   (`OcpContext::corner_curvature`): y d2g/domega2 on Q[omega][omega].
//!   Seen as linear, these rows make the QP's full step cross the corner
//!   and the merit reject it (a Maratos-type effect: in the plan bench's
//!   lead-car loop the line search halved the step 4-6 times on end, then
//!   one full step dropped the merit, 10-30 SQP iterations for 1 mm); with
//!   the term the first 40 cycles of that loop converge in 2-3 iterations.
//!
//! # Limit projection P
//!
//! Jerk and steer-rate limits and the (widened) acceleration and steering
//! boxes are linear in u on the exact integrator chains a_{k+1} = a_k +
//! dt jerk_k, beta_{k+1} = beta_k + dt rate_k. P clips each control, in
//! time order, to the interval that keeps the next a (beta) in its box; the
//! interval is never empty by the widening of [`super::ocp`]. The steering
//! box of step k+1 is also narrowed to the lateral-acceleration limit at
//! the speed v_{k+1} the clipped jerks give on the exact chain (v_{k+1} =
//! v_k + dt a_k + dt^2 jerk_k / 2): |beta| <= atan(a_lat,max L / v^2), so
//! no plan buys its other rows with an acceleration the tyres cannot give
//! (issue 11, item 4). The speed is coupled in: the steering returns at
//! most at its rate limit, so the bound at k+1 is the smallest over the
//! speeds that follow while the car brakes as hard as it may (the speed
//! keeps rising while a > 0), widened by the rate limit's return, and a
//! jerk whose speeds the steering cannot follow is lowered (bisection) to
//! one it can. Every trial point is projected, so every iterate
//! satisfies these rows exactly and the merit leaves the linear ones out
//! (the lateral row stays in it, and is zero at the grid points).

use super::fallback::standstill_speed;
use super::model::{
    Control, FrenetBicycle, State, IDX_A, IDX_BETA, IDX_JERK, IDX_OMEGA, IDX_STEER_RATE, IDX_V,
    L2C_MPC_CONTROLS, L2C_MPC_STATES,
};
use super::ocp::{
    dip_time, OcpContext, Row, ROWS, ROW_ACCEL, ROW_FRONT, ROW_JERK, ROW_REAR, ROW_SPEED_DIP,
    ROW_STEER, ROW_STEER_RATE,
};
use super::scalar::{clip, max, min};
use crate::config::{
    L2C_COLD_START_ADMM_FACTOR, L2C_COLD_START_SQP_FACTOR, L2C_HORIZON, L2C_QP_SOLVER_ADMM,
};
use crate::lqp::{self, IpmSettings, LqpProblem, LqpSettings, LqpStatus, LqpWorkspace, LQP_NC};
use crate::Real;

const N: usize = L2C_HORIZON;
const NX: usize = L2C_MPC_STATES;
const NU: usize = L2C_MPC_CONTROLS;

/// Backtracking steps of the line search (alpha down to 2^-7).
pub const LINE_SEARCH_STEPS: u32 = 8;
/// Armijo fraction of the predicted decrease.
pub const ARMIJO: Real = 1e-4;

const _: () = assert!(ROWS <= LQP_NC, "the LQP must hold every OCP row");

/// Outcome of [`solve`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SqpOutcome {
    /// The step fell below the tolerance (or no further decrease is possible).
    Converged,
    /// The SQP iteration cap was reached first; the best (last accepted)
    /// iterate is returned.
    MaxIterations,
    /// A QP failed or a value became non-finite; the iterate is not usable.
    Failed,
}

/// Statistics of one SQP solve.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SqpInfo {
    /// Outcome.
    pub outcome: SqpOutcome,
    /// SQP iterations run.
    pub iterations: u32,
    /// QP iterations (ADMM or interior-point, by `qp_solver`) summed over
    /// the QPs.
    pub admm_iterations: u32,
    /// Primal residual of the last QP.
    pub primal_residual: Real,
    /// Dual residual of the last QP.
    pub dual_residual: Real,
    /// Cost J of the returned iterate (without penalties).
    pub cost: Real,
    /// Merit (cost + penalties) of the returned iterate.
    pub merit: Real,
    /// Largest slack of a hard row (distance outside its hard box) [m or
    /// row units] over the horizon.
    pub max_violation: Real,
    /// Sum of the slacks of the hard rows.
    pub slack: Real,
    /// Last LQP status.
    pub last_qp: LqpStatus,
    /// Why the iteration stopped (`STOP_*`).
    pub stop: u32,
}

/// [`SqpInfo::stop`]: the iteration cap.
pub const STOP_CAP: u32 = 0;
/// [`SqpInfo::stop`]: a full step below `sqp_tolerance`.
pub const STOP_SMALL_STEP: u32 = 1;
/// [`SqpInfo::stop`]: the QP model predicts no decrease.
pub const STOP_NO_DECREASE: u32 = 2;
/// [`SqpInfo::stop`]: no step length passed the line search.
pub const STOP_LINE_SEARCH: u32 = 3;
/// [`SqpInfo::stop`]: a QP failed.
pub const STOP_QP_FAILED: u32 = 4;

/// The SQP's memory (part of the workspace; all-zero-equivalent values
/// from [`SqpScratch::new`]).
#[derive(Clone, Debug)]
pub struct SqpScratch {
    /// The QP of the current iteration.
    pub problem: LqpProblem,
    /// Its solver memory (multipliers carry over as the warm start).
    pub lqp: LqpWorkspace,
    /// Current iterate: states.
    pub x: [State; N + 1],
    /// Current iterate: controls.
    pub u: [Control; N],
    /// Line-search trial: states.
    pub x_trial: [State; N + 1],
    /// Line-search trial: controls.
    pub u_trial: [Control; N],
    /// One stage's rows during the linearisation (here, not on the stack:
    /// the stack budget is 16 KiB on the MCU).
    pub rows: [Row; ROWS],
}

impl SqpScratch {
    /// Zero iterate.
    pub const fn new() -> SqpScratch {
        SqpScratch {
            problem: LqpProblem::zeroed(),
            lqp: LqpWorkspace::new(),
            x: [[0.0; NX]; N + 1],
            u: [[0.0; NU]; N],
            x_trial: [[0.0; NX]; N + 1],
            u_trial: [[0.0; NU]; N],
            rows: [Row::FREE; ROWS],
        }
    }
}

impl Default for SqpScratch {
    fn default() -> Self {
        SqpScratch::new()
    }
}

/// Floor of the interior-point method's multiplier warm start of every QP
/// but a cold plan's first (see [`IpmSettings::warm_floor`]): 0.1 cut the
/// IPM iterations of the plan bench's loops by 20-35 % against a fresh
/// start (0.01: 5-10 %, 0.001: erratic).
const IPM_WARM_FLOOR: Real = 1e-1;

/// The QP solver of the SQP, with its settings (`qp_solver` parameter).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum QpSolver {
    /// The Riccati-based interior-point method ([`lqp::ipm`]).
    Ipm(IpmSettings),
    /// ADMM with the Riccati primal step ([`lqp::admm`]; the default,
    /// `DEFAULT_QP_SOLVER`).
    Admm(LqpSettings),
}

impl QpSolver {
    /// The solver and settings of the MPC parameters (caps of a warm start).
    pub fn of(ctx: &OcpContext) -> QpSolver {
        let p = &ctx.params.mpc;
        if p.qp_solver == L2C_QP_SOLVER_ADMM {
            QpSolver::Admm(qp_settings(ctx))
        } else {
            QpSolver::Ipm(IpmSettings {
                max_iterations: p.ipm_max_iterations,
                eps_abs: p.ipm_tolerance,
                eps_rel: p.ipm_tolerance,
                fixed_iterations: p.fixed_iterations != 0,
                warm_floor: IPM_WARM_FLOOR,
                ..IpmSettings::defaults()
            })
        }
    }

    /// The caps of a cold start: the ADMM's times
    /// [`L2C_COLD_START_ADMM_FACTOR`]; the IPM's unchanged (it starts its
    /// multipliers afresh on every QP anyway).
    fn cold(self) -> QpSolver {
        match self {
            QpSolver::Admm(mut s) => {
                s.max_iterations = s.max_iterations.saturating_mul(L2C_COLD_START_ADMM_FACTOR);
                QpSolver::Admm(s)
            }
            ipm => ipm,
        }
    }

    /// Solves `p` into `ws` (`warm_start` as for [`lqp::solve`]; the IPM
    /// takes its primal start from `ws.u` and always starts its
    /// multipliers afresh).
    fn solve(&self, p: &LqpProblem, ws: &mut LqpWorkspace, warm_start: bool) -> lqp::LqpInfo {
        match self {
            QpSolver::Admm(s) => lqp::solve(p, s, ws, warm_start),
            QpSolver::Ipm(s) => lqp::solve_ipm(p, s, ws, warm_start),
        }
    }
}

/// The ADMM settings of the SQP's QPs, from the MPC parameters.
pub fn qp_settings(ctx: &OcpContext) -> LqpSettings {
    let p = &ctx.params.mpc;
    let mut s = LqpSettings::defaults();
    s.max_iterations = p.admm_max_iterations;
    s.eps_abs = p.admm_tolerance;
    s.eps_rel = p.admm_tolerance;
    s.fixed_iterations = p.fixed_iterations != 0;
    s
}

/// Clips `u` in place so that the limit rows hold exactly (module
/// documentation, "Limit projection"), the lateral acceleration included.
pub fn project_limits(ctx: &OcpContext, u: &mut [Control; N]) {
    let p = &ctx.params.mpc;
    let dt = ctx.maneuver.dt;
    let mut v = ctx.x0[IDX_V];
    let mut a = ctx.x0[IDX_A];
    let mut beta = ctx.x0[IDX_BETA];
    for (k, uk) in u.iter_mut().enumerate() {
        let (j_lo, j_hi) = jerk_box(ctx, k, a);
        let jerk = clip(uk[IDX_JERK], j_lo, j_hi);
        // The jerk also keeps the steering within reach of the lateral
        // limit: the closest |beta_{k+1}| the rate limit allows must be
        // within the bound of the speeds that follow (`lateral_reach`).
        let reach = max(libm::fabs(beta) - dt * p.steer_rate_max, 0.0);
        uk[IDX_JERK] = speed_bounded_jerk(ctx, k, v, a, reach, jerk, j_lo);
        // The speed the step ends at, on the exact chain v' = a, a' = jerk,
        // standing where it reaches 0 (the returned states' standstill).
        v = standstill_speed(v, a, uk[IDX_JERK], dt);
        a += dt * uk[IDX_JERK];
        let (b_lo, b_hi) = ctx.steer_box(k + 1);
        let lateral = lateral_reach(ctx, k + 1, v, a);
        let (b_lo, b_hi) = (max(b_lo, -lateral), min(b_hi, lateral));
        let r_lo = max(-p.steer_rate_max, (b_lo - beta) / dt);
        let r_hi = min(p.steer_rate_max, (b_hi - beta) / dt);
        uk[IDX_STEER_RATE] = if r_lo <= r_hi {
            clip(uk[IDX_STEER_RATE], r_lo, r_hi)
        } else if beta > b_hi {
            // Out of reach within one step (the ego starts beyond the
            // limits, or even the hardest braking cannot slow the car
            // enough): turn back at the rate limit.
            -p.steer_rate_max
        } else {
            p.steer_rate_max
        };
        beta += dt * uk[IDX_STEER_RATE];
    }
}

/// Bisections of [`speed_bounded_jerk`] (a fixed count: the interval
/// shrinks to 2^-32 of the jerk range, below 1e-9 m/s^3).
const JERK_BISECTIONS: usize = 32;

/// The jerk interval of step k from acceleration `a`: the jerk limits
/// narrowed so that a_{k+1} stays in the (widened) acceleration box.
fn jerk_box(ctx: &OcpContext, k: usize, a: Real) -> (Real, Real) {
    let p = &ctx.params.mpc;
    let dt = ctx.maneuver.dt;
    let (a_lo, a_hi) = ctx.accel_box(k + 1);
    (
        max(p.jerk_min, (a_lo - a) / dt),
        min(p.jerk_max, (a_hi - a) / dt),
    )
}

/// The jerk of step k (from v, a): `jerk` when the steering can reach the
/// lateral bound of the speeds it leads to, |beta_{k+1}| >= `reach` within
/// [`lateral_reach`] of (v_{k+1}, a_{k+1}); otherwise the largest jerk in
/// [`j_lo`, `jerk`] that keeps it reachable (bisection; the bound falls
/// with the speed, which rises with the jerk), or `j_lo` (the hardest
/// braking the boxes allow) when none does. A plan accelerating while its
/// steering returns from the limit at the rate limit so slows down to the
/// speed the steering can follow, rather than exceed the lateral limit
/// (fuzz finding `plan-lateral-rate-8d495264`).
fn speed_bounded_jerk(
    ctx: &OcpContext,
    k: usize,
    v: Real,
    a: Real,
    reach: Real,
    jerk: Real,
    j_lo: Real,
) -> Real {
    let dt = ctx.maneuver.dt;
    let reachable = |j: Real| {
        let v1 = standstill_speed(v, a, j, dt);
        let a1 = a + dt * j;
        reach <= lateral_reach(ctx, k + 1, v1, a1)
    };
    if !(jerk > j_lo) || reachable(jerk) {
        return jerk;
    }
    if !reachable(j_lo) {
        return j_lo;
    }
    let (mut lo, mut hi) = (j_lo, jerk);
    for _ in 0..JERK_BISECTIONS {
        let mid = 0.5 * (lo + hi);
        if reachable(mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    lo
}

/// The largest |beta_k| at grid point k (state v, a) from which the
/// steering, turning back at the rate limit, keeps the lateral limit at
/// every later grid point while the car brakes as hard as the jerk and
/// acceleration boxes allow: the minimum over i >= k of
/// `lateral_steer_bound(i, v_i) + (i - k) dt steer_rate_max` on that
/// braking chain. The chain is followed while a > 0 (the speed still
/// rising); from a <= 0 on the speed falls and the bound only widens.
/// At most N - k steps.
fn lateral_reach(ctx: &OcpContext, k: usize, v: Real, a: Real) -> Real {
    let p = &ctx.params.mpc;
    let dt = ctx.maneuver.dt;
    let turn = dt * p.steer_rate_max;
    let mut bound = lateral_steer_bound(ctx, k, v);
    let (mut v, mut a) = (v, a);
    let mut back = 0.0;
    for i in k..N {
        if !(a > 0.0) {
            break;
        }
        let (j_lo, j_hi) = jerk_box(ctx, i, a);
        let j = clip(p.jerk_min, j_lo, j_hi);
        v += dt * a + 0.5 * dt * dt * j;
        a += dt * j;
        back += turn;
        bound = min(bound, lateral_steer_bound(ctx, i + 1, v) + back);
    }
    bound
}

/// The largest |beta| at step k whose lateral acceleration v^2 tan|beta| /
/// L stays within `lateral_accel_max` at speed `v` (the row
/// `ROW_LATERAL_ACCEL` of [`super::ocp`] at the grid point), widened like
/// the steering box for an ego that starts beyond it: never below |beta_0|
/// - t steer_rate_max, so the bound is reachable from the ego's steering.
fn lateral_steer_bound(ctx: &OcpContext, k: usize, v: Real) -> Real {
    let p = &ctx.params.mpc;
    let wheelbase = ctx.params.vehicle.wheelbase;
    let v2 = v * v;
    let bound = if v2 > 0.0 {
        libm::atan(p.lateral_accel_max * wheelbase / v2)
    } else {
        core::f64::consts::FRAC_PI_2
    };
    let from_ego = ctx.x0[IDX_BETA].abs() - k as Real * ctx.maneuver.dt * p.steer_rate_max;
    let bound = max(bound, from_ego);
    // NaN (a non-finite speed) gives no bound: the rollout's finiteness
    // check rejects such a plan.
    if bound.is_nan() {
        core::f64::consts::FRAC_PI_2
    } else {
        bound
    }
}

/// x_0 and the rollout of `u` into `x`. Returns false when a state is not finite.
pub fn rollout(
    ctx: &OcpContext,
    model: &FrenetBicycle,
    u: &[Control; N],
    x: &mut [State; N + 1],
) -> bool {
    let dt = ctx.maneuver.dt;
    let sub = ctx.params.mpc.rk4_substeps;
    x[0] = ctx.x0;
    let mut ok = ctx.x0.iter().all(|v| v.is_finite());
    for k in 0..N {
        let next = model.step_substeps(&x[k], &u[k], dt, sub, ctx.curvature);
        ok &= next.iter().all(|v| v.is_finite());
        x[k + 1] = next;
    }
    ok
}

/// True for the rows the limit projection enforces (left out of the merit).
fn projected_row(i: usize) -> bool {
    matches!(i, ROW_JERK | ROW_STEER_RATE | ROW_ACCEL | ROW_STEER)
}

/// Merit parts of a rollout: (cost, penalty, max slack, slack sum) over
/// the rows not enforced by the projection.
pub fn merit(ctx: &OcpContext, x: &[State; N + 1], u: &[Control; N]) -> (Real, Real, Real, Real) {
    let mut cost = 0.0;
    let mut penalty = 0.0;
    let mut worst: Real = 0.0;
    let mut total = 0.0;
    let mut rows = [Row::FREE; ROWS];
    for k in 0..=N {
        let uk = u.get(k).copied().unwrap_or([0.0; NU]);
        cost += ctx.stage_cost(k, &x[k], &uk).value;
        ctx.stage_rows(k, &x[k], &uk, &mut rows);
        for (i, r) in rows.iter().enumerate() {
            if projected_row(i) {
                continue;
            }
            if r.is_active() {
                penalty += r.penalty(r.value);
            }
            // The violation of a softened hard row is measured from its box,
            // whatever its weight: a zero `hard_slack` prices the slack at
            // nothing but must not make a violated row look satisfied.
            if r.w1 < Real::INFINITY && (r.lo > Real::NEG_INFINITY || r.hi < Real::INFINITY) {
                let sl = r.slack(r.value);
                total += sl;
                if sl > worst || sl.is_nan() {
                    worst = sl;
                }
            }
        }
    }
    (cost, penalty, worst, total)
}

/// Fills the QP in the deltas at the iterate (scratch.x, scratch.u).
fn linearise(ctx: &OcpContext, model: &FrenetBicycle, scratch: &mut SqpScratch) {
    let dt = ctx.maneuver.dt;
    let sub = ctx.params.mpc.rk4_substeps;
    let rows = &mut scratch.rows;
    scratch.problem.x0 = [0.0; NX];
    for k in 0..=N {
        let xk = scratch.x[k];
        let uk = scratch.u.get(k).copied().unwrap_or([0.0; NU]);
        let c = ctx.stage_cost(k, &xk, &uk);
        ctx.stage_rows(k, &xk, &uk, rows);
        let st = &mut scratch.problem.stages[k];
        st.q = c.qxx;
        if k == N {
            // Curvature of the terminal safe-set row (s_front + v^2 / (2 b)
            // <= s_upper, `ocp`): its multiplier from the previous QP times
            // d2g/dv2 = 1 / b. Convex (y >= 0 at an upper bound), so the
            // Hessian stays PSD; without it the SQP converges only linearly
            // on that curved constraint.
            let y = scratch.lqp.y[N][ROW_FRONT];
            let b = -ctx.params.mpc.fallback_accel;
            if y > 0.0 && y.is_finite() && rows[ROW_FRONT].dx[IDX_V] != 0.0 {
                st.q[IDX_V][IDX_V] += y / b;
            }
        }
        // The bumper-corner rows' curvature in omega (module documentation,
        // "Hessian"): y d2g/domega2 with the previous QP's multipliers, each
        // row's term only where it is convex, so Q stays PSD.
        let (front, rear) = ctx.corner_curvature(k, &xk);
        let h = max(scratch.lqp.y[k][ROW_FRONT] * front, 0.0)
            + max(scratch.lqp.y[k][ROW_REAR] * rear, 0.0);
        if h.is_finite() {
            st.q[IDX_OMEGA][IDX_OMEGA] += h;
        }
        st.q_lin = c.gx;
        st.r = c.ruu;
        st.r_lin = c.gu;
        st.s = c.sxu;
        // The speed-dip row's curvature (module documentation, "Hessian"):
        // g = v - a^2 / (2 jerk) at an interior minimum has d2g = -(1 /
        // jerk) w w' in (a, jerk), w = (1, t*); with the previous QP's
        // multiplier y <= 0 (a lower bound) y d2g = (-y / jerk) w w' is PSD.
        if k < N {
            let dt = ctx.maneuver.dt;
            if let Some(t) = dip_time(xk[IDX_A], uk[IDX_JERK], dt) {
                let y = scratch.lqp.y[k][ROW_SPEED_DIP];
                let h = -y / uk[IDX_JERK];
                if h > 0.0 && h.is_finite() {
                    st.q[IDX_A][IDX_A] += h;
                    st.s[IDX_A][IDX_JERK] += h * t;
                    st.r[IDX_JERK][IDX_JERK] += h * t * t;
                }
            }
        }
        if k < N {
            let (_, a, b) = model.step_substeps_with_jacobians(&xk, &uk, dt, sub, ctx.curvature);
            st.a = a;
            st.b = b;
        } else {
            st.a = [[0.0; NX]; NX];
            st.b = [[0.0; NU]; NX];
        }
        st.c = [0.0; NX];
        st.rows = ROWS as u32;
        for (i, r) in rows.iter().enumerate() {
            let active = r.is_active();
            st.row_x[i] = if active { r.dx } else { [0.0; NX] };
            // D_k is stored for the control rows only (`LQP_NCU`, the
            // first rows of `ocp`); the others have du = 0 by construction.
            if let Some(d) = st.row_u.get_mut(i) {
                *d = if active && k < N { r.du } else { [0.0; NU] };
            }
            // Bounds on the delta: box - g (infinities stay infinite).
            st.lo[i] = r.lo - r.value;
            st.hi[i] = r.hi - r.value;
            st.soft_lo[i] = r.soft_lo - r.value;
            st.soft_hi[i] = r.soft_hi - r.value;
            // The slack rows keep their exact-penalty weights, the speed
            // rows (v >= 0 at the grid points and within the steps) theirs
            // too (`SPEED_SLACK_FACTOR` times the others', so no slack
            // elsewhere is bought by reversing): a state the car cannot stop
            // from without reversing (braking hard just above rest, when no
            // jerk within the limits releases the brake in time) makes the
            // QP pay slack, never infeasible. The hard rows left are the
            // limit rows, whose shifted boxes contain 0: every QP is feasible.
            st.weight_l1[i] = r.w1;
            st.weight_l2[i] = r.w2;
            if !active {
                st.lo[i] = Real::NEG_INFINITY;
                st.hi[i] = Real::INFINITY;
                st.soft_lo[i] = Real::NEG_INFINITY;
                st.soft_hi[i] = Real::INFINITY;
                st.weight_l1[i] = Real::INFINITY;
                st.weight_l2[i] = 0.0;
            }
            if projected_row(i) && active {
                // The iterate satisfies these exactly up to rounding: keep
                // the shifted box containing 0 so the QP stays feasible.
                st.lo[i] = min(st.lo[i], 0.0);
                st.hi[i] = max(st.hi[i], 0.0);
            }
        }
    }
}

/// The QP model's predicted merit change m(d) - m(0) for the solution in
/// `scratch.lqp` (rows enforced by the projection left out, as in the merit).
fn predicted_change(scratch: &SqpScratch) -> Real {
    let p = &scratch.problem;
    let w = &scratch.lqp;
    let mut change = lqp::objective(p, &w.x, &w.u);
    for k in 0..=N {
        let st = &p.stages[k];
        let dx = &w.x[k];
        let du = w.u.get(k).copied().unwrap_or([0.0; NU]);
        for i in 0..ROWS {
            if projected_row(i) {
                continue;
            }
            let mut g = 0.0;
            for j in 0..NX {
                g += st.row_x[i][j] * dx[j];
            }
            let d = st.du(i);
            for j in 0..NU {
                g += d[j] * du[j];
            }
            let row = lqp::RowCost {
                lo: st.lo[i],
                hi: st.hi[i],
                soft_lo: st.soft_lo[i],
                soft_hi: st.soft_hi[i],
                weight_l1: st.weight_l1[i],
                weight_l2: st.weight_l2[i],
            };
            if !row.is_free() {
                change += row.penalty(g) - row.penalty(0.0);
            }
        }
    }
    change
}

/// The backtracking line search of the module documentation along the QP
/// step in `scratch.lqp.u` from the iterate (merit `phi`, predicted change
/// `predicted` < 0): the largest alpha of 1, 1/2, ... (`LINE_SEARCH_STEPS`)
/// that passes the Armijo test, with its merit parts (cost, penalty, max
/// slack, slack sum), its controls and rollout left in `scratch.u_trial`,
/// `scratch.x_trial`. `exhaustive` (fixed iterations): every trial runs,
/// and the accepted one is evaluated again at the end (constant work).
fn line_search(
    ctx: &OcpContext,
    model: &FrenetBicycle,
    scratch: &mut SqpScratch,
    phi: Real,
    predicted: Real,
    exhaustive: bool,
) -> Option<(Real, Real, Real, Real, Real)> {
    let mut alpha = 1.0;
    let mut accepted: Option<(Real, Real, Real, Real, Real)> = None;
    for _ in 0..LINE_SEARCH_STEPS {
        if let Some(t) = trial(ctx, model, scratch, alpha) {
            if accepted.is_none() && t.0 + t.1 <= phi + ARMIJO * alpha * predicted {
                accepted = Some((alpha, t.0, t.1, t.2, t.3));
                if !exhaustive {
                    return accepted;
                }
            }
        }
        alpha *= 0.5;
    }
    if exhaustive {
        // The trial buffers hold the last trial: evaluate the accepted one
        // again (or a dummy trial, for the same work).
        let again = accepted.map_or(1.0, |a| a.0);
        let _ = trial(ctx, model, scratch, again);
    }
    accepted
}

/// The trial point u + alpha du (projected) and its rollout into
/// `scratch.u_trial`, `scratch.x_trial`; its merit parts, or None when the
/// rollout or the merit is not finite.
fn trial(
    ctx: &OcpContext,
    model: &FrenetBicycle,
    scratch: &mut SqpScratch,
    alpha: Real,
) -> Option<(Real, Real, Real, Real)> {
    for k in 0..N {
        for j in 0..NU {
            scratch.u_trial[k][j] = scratch.u[k][j] + alpha * scratch.lqp.u[k][j];
        }
    }
    project_limits(ctx, &mut scratch.u_trial);
    if !rollout(ctx, model, &scratch.u_trial, &mut scratch.x_trial) {
        return None;
    }
    let (c, p, w, t) = merit(ctx, &scratch.x_trial, &scratch.u_trial);
    if (c + p).is_finite() {
        Some((c, p, w, t))
    } else {
        None
    }
}

/// Runs the SQP from the initial controls in `scratch.u` (projected first).
/// `cold`: there is no previous plan in `scratch.u` (the caps are then
/// multiplied by [`L2C_COLD_START_SQP_FACTOR`] and, for the ADMM,
/// [`L2C_COLD_START_ADMM_FACTOR`]). On return `scratch.x`, `scratch.u`
/// hold the best iterate (a rollout).
pub fn solve(ctx: &OcpContext, scratch: &mut SqpScratch, cold: bool) -> SqpInfo {
    let model = FrenetBicycle::new(&ctx.params.vehicle);
    let mut solver = QpSolver::of(ctx);
    let mut sqp_cap = ctx.params.mpc.sqp_max_iterations;
    if cold {
        solver = solver.cold();
        sqp_cap = sqp_cap.saturating_mul(L2C_COLD_START_SQP_FACTOR);
    }
    let fixed = ctx.params.mpc.fixed_iterations != 0;
    let tol = ctx.params.mpc.sqp_tolerance;
    let mut info = SqpInfo {
        outcome: SqpOutcome::Failed,
        iterations: 0,
        admm_iterations: 0,
        primal_residual: Real::NAN,
        dual_residual: Real::NAN,
        cost: Real::NAN,
        merit: Real::NAN,
        max_violation: Real::NAN,
        slack: Real::NAN,
        last_qp: LqpStatus::InvalidInput,
        stop: STOP_CAP,
    };
    // A cold start has no multiplier estimate; a warm one starts from the
    // previous plan's multipliers, shifted to this cycle's time grid by the
    // caller (part of the documented warm start, so replay stays exact).
    if cold {
        scratch.lqp.y = [[0.0; LQP_NC]; N + 1];
    }
    project_limits(ctx, &mut scratch.u);
    if !rollout(ctx, &model, &scratch.u, &mut scratch.x) {
        return info;
    }
    let (mut cost, pen, mut worst, mut total) = merit(ctx, &scratch.x, &scratch.u);
    let mut phi = cost + pen;
    if !phi.is_finite() {
        return info;
    }
    let mut converged = false;
    for it in 0..sqp_cap {
        info.iterations = it + 1;
        linearise(ctx, &model, scratch);
        // The exact-penalty QP (always feasible; with a feasible
        // linearisation and weights above the multipliers its solution is
        // the hard-constrained one), warm-started from the previous
        // iteration's multipliers (the rows keep their meaning).
        scratch.lqp.u = [[0.0; NU]; N];
        let qp = solver.solve(&scratch.problem, &mut scratch.lqp, it > 0 || !cold);
        info.admm_iterations = info.admm_iterations.saturating_add(qp.iterations);
        info.primal_residual = qp.primal_residual;
        info.dual_residual = qp.dual_residual;
        info.last_qp = qp.status;
        if !matches!(qp.status, LqpStatus::Solved | LqpStatus::MaxIterations) {
            info.stop = STOP_QP_FAILED;
            if it == 0 {
                return info;
            }
            break;
        }
        let predicted = predicted_change(scratch);
        if !predicted.is_finite() {
            info.stop = STOP_QP_FAILED;
            break;
        }
        let no_decrease = predicted >= -1e-12 * (1.0 + phi.abs());
        if no_decrease && !fixed {
            info.stop = STOP_NO_DECREASE;
            converged = true;
            break;
        }
        // With fixed iterations the line search runs even without a
        // predicted decrease (its trials then decide nothing): constant work.
        let accepted = line_search(ctx, &model, scratch, phi, predicted, fixed);
        let accepted = if no_decrease { None } else { accepted };
        let Some((alpha, c, p, w, t)) = accepted else {
            // No decrease along the QP direction: the iterate is (numerically) stationary.
            info.stop = if no_decrease {
                STOP_NO_DECREASE
            } else {
                STOP_LINE_SEARCH
            };
            converged = true;
            if !fixed {
                break;
            }
            continue;
        };
        let mut step: Real = 0.0;
        for k in 0..N {
            for j in 0..NU {
                let d = (scratch.u_trial[k][j] - scratch.u[k][j]).abs();
                if d > step {
                    step = d;
                }
            }
        }
        scratch.u = scratch.u_trial;
        scratch.x = scratch.x_trial;
        (cost, worst, total) = (c, w, t);
        phi = c + p;
        converged = alpha == 1.0 && step < tol;
        info.stop = if converged { STOP_SMALL_STEP } else { STOP_CAP };
        if converged && !fixed {
            break;
        }
    }
    info.outcome = if converged {
        SqpOutcome::Converged
    } else {
        SqpOutcome::MaxIterations
    };
    info.cost = cost;
    info.merit = phi;
    info.max_violation = worst;
    info.slack = total;
    info
}
