//! The optimal control problem of Sec. IV on a maneuver: stage cost,
//! constraint rows and their exact first derivatives, evaluated at one
//! stage (x_k, u_k). The SQP ([`super::sqp`]) linearises these around its
//! iterate; the same functions evaluate the nonlinear merit on a rollout,
//! so the merit and the QP model agree to first order by construction.
//!
//! # Cost
//!
//! J = sum_{k=0}^{N} 1/2 sum_i w_i r_i(x_k, u_k)^2 with the residuals
//! (weights `MpcWeights`, N = `L2C_HORIZON`):
//!
//! ```text
//! stages k = 1..=N (state terms; x_0 is given):
//!   tracking configurations with references:  s - s_ref(t_k), v - v_ref(t_k), a - a_ref(t_k)
//!   otherwise:                                v - v_limit          (cruise to the speed limit)
//!   always:  n, omega, a, beta, v^2 tan(beta) / L                  (lateral, heading, comfort)
//! stages k = 0..N-1 (control terms):  jerk, steer rate
//! ```
//!
//! At k = N every state weight is multiplied by `terminal` (the terminal
//! cost l_f), and so is every exact-penalty weight w1 of that stage's rows
//! (its multipliers scale with its cost: with the weights of the other
//! stages the penalty was no longer exact there, and a stop 1 cm before a
//! stay-behind bound crept into it at the horizon's end). The lateral-acceleration term is nonlinear; the SQP uses its
//! Gauss-Newton Hessian.
//!
//! # Constraint rows (`ROWS` = 22 per stage, order fixed by `Row*` indices)
//!
//! Each row i is a scalar g_i(x_k, u_k) with a hard box [lo, hi], a soft box
//! [soft_lo, soft_hi] and the penalty (the LQP's row cost)
//! psi(g) = w2/2 dist(g, soft box)^2 + w1 dist(g, hard box), w1 = +inf
//! meaning "must hold". Exact-penalty slack (finite w1 = `hard_slack`)
//! keeps every QP feasible (DESIGN.md): a plan whose slack exceeds
//! `violation_tolerance` is reported as violated, never as success.
//!
//! ```text
//! jerk           (k < N)  jerk in [jerk_min, jerk_max]                       w1 = inf
//! steer rate     (k < N)  |steer rate| <= steer_rate_max                     w1 = inf
//! accel          (k >= 1) a in [A_lo(k), A_hi(k)]                            w1 = inf
//! steer          (k >= 1) beta in [B_lo(k), B_hi(k)]                         w1 = inf
//! speed dip      (k < N)  v_k + a_k t* + jerk_k t*^2 / 2 >= 0                slack
//!                         (t* = -a_k / jerk_k, the step's speed minimum; below)
//! speed          (k >= 1) v >= 0 (slack), v <= v_limit (soft, w2 = speed_limit)
//! lateral accel  (k >= 1) |v^2 tan(beta) / L| <= lateral_accel_max           slack
//! frenet factor  (k >= 1) kappa(s) n <= 1 - MIN_FRENET_FACTOR                slack
//! front bumper   (k >= 1) s + FL cos(omega) + W/2 |sin(omega)|~ <= s_upper(t_k) slack
//!                (|x|~ = sqrt(x^2 + 0.01^2), a smooth upper bound of |x|)
//!                (its leading corner; the rear likewise with its trailing corner)
//!                (k = N: + v^2 / (2 b), b = -fallback_accel: the bumper can
//!                 still stop before the bound, a terminal safe set)
//!                (s_upper from the domain end: s <= s_upper, the rear axle,
//!                 at 0.1 hard_slack: overrunning the baseline's end is
//!                 cheaper than reversing or any safety bound)
//! rear bumper    (k >= 1) s - RL cos(omega) - W/2 |sin(omega)|~ >= s_lower(t_k) slack
//! tube left  j   (k >= 1) n + d_j sin(omega) - gamma_l(s + d_j cos(omega)) <= -W/2
//!                         (soft: <= -W/2 - soft_clearance, w2 = soft_tube)    slack
//! tube right j   (k >= 1) n + d_j sin(omega) - gamma_r(s + d_j cos(omega)) >= W/2
//!                         (soft: >= W/2 + soft_clearance)                    slack
//! ```
//!
//! The tube rows are DESIGN.md's statement of the supplement's C(x) (the
//! printed version omits n and has sign slips) at the body offsets
//! d_j = -RL + j (FL + RL) / (m - 1), j < m, with m = `body_points`: both
//! bumpers and at most 1 m apart for vehicles up to 5 m long
//! (`MAX_BODY_POINTS` = 6; longer bodies get proportionally wider spacing).
//! gamma are the maneuver's hard tubes of step k, rounded to C1 (below); an
//! infinite tube value makes its row free.
//!
//! # C1 tubes
//!
//! The maneuver's tubes are piecewise linear in s (knots s_j = j h, h =
//! `knot_spacing`, the end values held beyond the knot range). Their kinks
//! made the tube rows' gradients jump, so that the SQP stalled where a body
//! point sat on a knot: the linearisation takes one side's slope and the
//! QP's step is rejected on the other (three of the 29 IPOPT reference
//! problems stopped 1-2.5 % above the optimum). `OcpContext::tube` rounds
//! every knot (the held ends included) within w = `TUBE_ROUNDING` h of it,
//! never towards the unsafe side: the C1 left tube is <= the piecewise-
//! linear one (an upper bound on n), the right tube >= it, equal to it
//! outside the windows and matching its value and slope at the window
//! ends (`round_corner`). The largest deviation is |dm| w / 4, dm the slope
//! change at the knot, and only at a corner where the free space peaks (a
//! left tube's local maximum): at a corner that narrows the space (an
//! obstacle's knot) the curve passes through the knot itself and deviates
//! by at most 2 |dm| w / 27 between it and the window's end.
//!
//! # Speed within a step
//!
//! Within step k the jerk is constant, so the speed is the quadratic
//! v(t) = v_k + a_k t + jerk_k t^2 / 2, t in [0, dt] (the integrator chain;
//! RK4 is exact on it). Bounding v at the grid points only let a plan that
//! brakes to rest and releases the brake (a_k < 0 < jerk_k) dip below 0
//! inside the step while v_k and v_{k+1} stay >= 0: a reversal the car
//! does not make (it stands until the acceleration turns positive), so the
//! plan's speeds left the vehicle's own motion by the dip's depth (1-14
//! mm/s, the "standstill dither" of the output checker). The set
//! {v(t) >= 0 for all t in [0, dt]} is convex in (v_k, a_k, jerk_k) (an
//! intersection of half-spaces), and its boundary at an interior minimum
//! t* = -a_k / jerk_k is the half-space v_k + t* a_k + t*^2 / 2 jerk_k >= 0
//! (the minimum's value is concave: its tangent plane at t* is that
//! half-space): the speed-dip row, with t* taken at the point of
//! evaluation, so the SQP's linearisation is the supporting half-space at
//! its iterate and the merit prices the true minimum. At a minimum on a
//! grid point (or within `DIP_MARGIN` dt of one) the row is free and the
//! grid's speed row holds it.
//!
//! Acceleration and steering limits are linear in u under the exact
//! integrator chain a_{k+1} = a_k + dt jerk_k (RK4 is exact on it), so
//! they stay hard. Their boxes are widened only as far as the initial state
//! forces: A_hi(k) = max(accel_max, a_0 + k dt jerk_min) and
//! A_lo(k) = min(accel_min, a_0 + k dt jerk_max) (likewise B with the steer
//! rate), so the QP is feasible from any measured state and the limits hold
//! from the first step at which they can be reached.

use super::curvature::CurvatureTable;
use super::model::{
    Control, State, IDX_A, IDX_BETA, IDX_JERK, IDX_N, IDX_OMEGA, IDX_S, IDX_STEER_RATE, IDX_V,
    L2C_MPC_CONTROLS, L2C_MPC_STATES, MIN_FRENET_FACTOR,
};
use super::scalar::{max, min};
use crate::config::{MpcParams, Params, L2C_HORIZON, L2C_MAX_TUBE_KNOTS};
use crate::lqp::RowCost;
use crate::maneuver::{Maneuver, L2C_SOURCE_DOMAIN};
use crate::Real;

/// Largest number of body points at which the tubes are checked.
///
/// cbindgen:ignore
pub const MAX_BODY_POINTS: usize = 6;

/// Factor on `hard_slack` for the v >= 0 rows (at the grid points and
/// within the steps): reversing costs ten times any other slack, so no
/// other row's slack is bought by reversing.
///
/// cbindgen:ignore
pub const SPEED_SLACK_FACTOR: Real = 10.0;

/// The speed-dip row of a step is on only while its minimum lies in
/// [`DIP_MARGIN` dt, (1 - `DIP_MARGIN`) dt]: nearer a grid point the
/// grid's own speed row holds the minimum to within jerk (`DIP_MARGIN`
/// dt)^2 / 2 (0.25 mm/s at jerk 5 m/s^3 and dt = 0.2 s), and the two rows
/// would be nearly parallel (a degenerate active set for the QP).
///
/// cbindgen:ignore
pub const DIP_MARGIN: Real = 0.05;

/// Factor on `hard_slack` for the end of the baseline's domain (an upper
/// bound on the rear axle, not on anything physical): overrunning it is
/// cheaper than reversing (v >= 0) or any safety bound.
///
/// cbindgen:ignore
pub const DOMAIN_SLACK_FACTOR: Real = 0.1;

/// Row index: jerk bounds.
///
/// cbindgen:ignore
pub const ROW_JERK: usize = 0;
/// Row index: steering-rate bounds.
///
/// cbindgen:ignore
pub const ROW_STEER_RATE: usize = 1;
/// Row index: the speed's minimum within step k, v(t) >= 0 for t in
/// (0, dt) (module documentation, "Speed within a step").
///
/// cbindgen:ignore
pub const ROW_SPEED_DIP: usize = 2;
/// Row index: acceleration bounds.
///
/// cbindgen:ignore
pub const ROW_ACCEL: usize = 3;
/// Row index: steering-angle bounds.
///
/// cbindgen:ignore
pub const ROW_STEER: usize = 4;
/// Row index: speed at the grid point (v >= 0 slack, v <= limit soft).
///
/// cbindgen:ignore
pub const ROW_SPEED: usize = 5;
/// Row index: lateral acceleration.
///
/// cbindgen:ignore
pub const ROW_LATERAL_ACCEL: usize = 6;
/// Row index: Frenet factor 1 - kappa n >= 0.1.
///
/// cbindgen:ignore
pub const ROW_FRENET: usize = 7;
/// Row index: front bumper <= s_upper.
///
/// cbindgen:ignore
pub const ROW_FRONT: usize = 8;
/// Row index: rear bumper >= s_lower.
///
/// cbindgen:ignore
pub const ROW_REAR: usize = 9;
/// Row index of the first tube row: left tube at body point j is
/// `ROW_TUBE + 2 j`, right tube `ROW_TUBE + 2 j + 1`.
///
/// cbindgen:ignore
pub const ROW_TUBE: usize = 10;
/// Rows per stage.
///
/// cbindgen:ignore
pub const ROWS: usize = ROW_TUBE + 2 * MAX_BODY_POINTS;

// The rows with control coefficients come first: the LQP stores D_k for
// its first `LQP_NCU` rows only.
const _: () = assert!(
    ROW_JERK < crate::lqp::LQP_NCU
        && ROW_STEER_RATE < crate::lqp::LQP_NCU
        && ROW_SPEED_DIP < crate::lqp::LQP_NCU
        && ROW_ACCEL >= crate::lqp::LQP_NCU
);

/// One linearised constraint row: value g at the evaluation point, its
/// gradient, boxes and weights (module documentation).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Row {
    /// g(x, u).
    pub value: Real,
    /// dg/dx.
    pub dx: [Real; L2C_MPC_STATES],
    /// dg/du.
    pub du: [Real; L2C_MPC_CONTROLS],
    /// Hard box.
    pub lo: Real,
    /// Hard box.
    pub hi: Real,
    /// Soft box.
    pub soft_lo: Real,
    /// Soft box.
    pub soft_hi: Real,
    /// Exact-penalty weight (+inf: hard).
    pub w1: Real,
    /// Quadratic weight of the soft box.
    pub w2: Real,
}

impl Row {
    /// A free row (no constraint, no penalty).
    pub const FREE: Row = Row {
        value: 0.0,
        dx: [0.0; L2C_MPC_STATES],
        du: [0.0; L2C_MPC_CONTROLS],
        lo: Real::NEG_INFINITY,
        hi: Real::INFINITY,
        soft_lo: Real::NEG_INFINITY,
        soft_hi: Real::INFINITY,
        w1: Real::INFINITY,
        w2: 0.0,
    };

    /// The row's cost as the QP solver sees it (one definition of psi, the
    /// LQP's `RowCost`).
    pub fn cost(&self) -> RowCost {
        RowCost {
            lo: self.lo,
            hi: self.hi,
            soft_lo: self.soft_lo,
            soft_hi: self.soft_hi,
            weight_l1: self.w1,
            weight_l2: self.w2,
        }
    }

    /// True when the row constrains or penalises anything.
    pub fn is_active(&self) -> bool {
        !self.cost().is_free()
    }

    /// Distance of `g` from the hard box (the slack it needs); NaN for NaN.
    pub fn slack(&self, g: Real) -> Real {
        if g.is_nan() {
            Real::NAN
        } else {
            self.cost().slack(g)
        }
    }

    /// The row penalty psi(g) for a slack row (a hard row's violation is not
    /// priced: the SQP enforces those rows by projection); NaN for NaN, so a
    /// non-finite rollout never passes the line search.
    pub fn penalty(&self, g: Real) -> Real {
        if g.is_nan() {
            Real::NAN
        } else {
            self.cost().penalty(g)
        }
    }
}

/// Gauss-Newton blocks of one stage's cost: 1/2 sum w r^2 has gradient
/// sum w r J and Hessian approximation sum w J'J.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StageCost {
    /// The cost value 1/2 sum w r^2.
    pub value: Real,
    /// Hessian block d2/dx2 (`nx x nx`).
    pub qxx: [[Real; L2C_MPC_STATES]; L2C_MPC_STATES],
    /// Hessian block d2/du2 (`nu x nu`).
    pub ruu: [[Real; L2C_MPC_CONTROLS]; L2C_MPC_CONTROLS],
    /// Cross block d2/dxdu (`nx x nu`).
    pub sxu: [[Real; L2C_MPC_CONTROLS]; L2C_MPC_STATES],
    /// Gradient in x.
    pub gx: [Real; L2C_MPC_STATES],
    /// Gradient in u.
    pub gu: [Real; L2C_MPC_CONTROLS],
}

impl StageCost {
    const ZERO: StageCost = StageCost {
        value: 0.0,
        qxx: [[0.0; L2C_MPC_STATES]; L2C_MPC_STATES],
        ruu: [[0.0; L2C_MPC_CONTROLS]; L2C_MPC_CONTROLS],
        sxu: [[0.0; L2C_MPC_CONTROLS]; L2C_MPC_STATES],
        gx: [0.0; L2C_MPC_STATES],
        gu: [0.0; L2C_MPC_CONTROLS],
    };

    /// Adds w/2 r^2 for a residual r with gradient (jx, ju).
    fn add(
        &mut self,
        w: Real,
        r: Real,
        jx: &[Real; L2C_MPC_STATES],
        ju: &[Real; L2C_MPC_CONTROLS],
    ) {
        if w == 0.0 {
            return;
        }
        self.value += 0.5 * w * r * r;
        for i in 0..L2C_MPC_STATES {
            self.gx[i] += w * r * jx[i];
            for j in 0..L2C_MPC_STATES {
                self.qxx[i][j] += w * jx[i] * jx[j];
            }
            for j in 0..L2C_MPC_CONTROLS {
                self.sxu[i][j] += w * jx[i] * ju[j];
            }
        }
        for i in 0..L2C_MPC_CONTROLS {
            self.gu[i] += w * r * ju[i];
            for j in 0..L2C_MPC_CONTROLS {
                self.ruu[i][j] += w * ju[i] * ju[j];
            }
        }
    }

    /// Adds w/2 (x_idx - target)^2.
    fn add_state(&mut self, w: Real, x: &State, idx: usize, target: Real) {
        let mut jx = [0.0; L2C_MPC_STATES];
        if let Some(e) = jx.get_mut(idx) {
            *e = 1.0;
        }
        let r = x.get(idx).copied().unwrap_or(0.0) - target;
        self.add(w, r, &jx, &[0.0; L2C_MPC_CONTROLS]);
    }

    /// Adds w/2 (u_idx)^2.
    fn add_control(&mut self, w: Real, u: &Control, idx: usize) {
        let mut ju = [0.0; L2C_MPC_CONTROLS];
        if let Some(e) = ju.get_mut(idx) {
            *e = 1.0;
        }
        let r = u.get(idx).copied().unwrap_or(0.0);
        self.add(w, r, &[0.0; L2C_MPC_STATES], &ju);
    }
}

/// Everything the stage functions read: the maneuver, the curvature table,
/// the parameters and the initial state (for the widened limit boxes).
#[derive(Clone, Copy)]
pub struct OcpContext<'a> {
    /// The maneuver being solved.
    pub maneuver: &'a Maneuver,
    /// kappa(s) of its baseline.
    pub curvature: &'a CurvatureTable,
    /// All parameters (vehicle, maneuver, MPC).
    pub params: &'a Params,
    /// x_0.
    pub x0: State,
    /// Number of body points m used for the tube rows.
    pub body_points: usize,
}

impl<'a> OcpContext<'a> {
    /// The context for a maneuver and initial state.
    pub fn new(
        maneuver: &'a Maneuver,
        curvature: &'a CurvatureTable,
        params: &'a Params,
        x0: State,
    ) -> OcpContext<'a> {
        OcpContext {
            maneuver,
            curvature,
            params,
            x0,
            body_points: body_points(params),
        }
    }

    /// True when the tracking cost terms are on (configuration tracks and
    /// the sketch had timestamps).
    pub fn tracks(&self) -> bool {
        self.maneuver.tracking != 0 && self.maneuver.has_references != 0
    }

    /// Body offset d_j [m] of body point j (rear bumper -RL to front bumper FL).
    pub fn body_offset(&self, j: usize) -> Real {
        let v = &self.params.vehicle;
        let m = self.body_points.max(2);
        -v.rear_length + (v.front_length + v.rear_length) * (j as Real) / ((m - 1) as Real)
    }

    /// Stage cost of (x_k, u_k) at time step k (u ignored at k = N).
    pub fn stage_cost(&self, k: usize, x: &State, u: &Control) -> StageCost {
        let w = &self.params.mpc.weights;
        let mut c = StageCost::ZERO;
        if k >= 1 {
            let f = if k >= L2C_HORIZON { w.terminal } else { 1.0 };
            let m = self.maneuver;
            let kk = k.min(L2C_HORIZON);
            if self.tracks() {
                let s_ref = m.s_ref.get(kk).copied().unwrap_or(0.0);
                let v_ref = m.v_ref.get(kk).copied().unwrap_or(0.0);
                let a_ref = m.a_ref.get(kk).copied().unwrap_or(0.0);
                c.add_state(f * w.progress, x, IDX_S, s_ref);
                c.add_state(f * w.speed_ref, x, IDX_V, v_ref);
                c.add_state(f * w.accel_ref, x, IDX_A, a_ref);
            } else {
                c.add_state(f * w.cruise, x, IDX_V, m.speed_limit);
            }
            c.add_state(f * w.lateral, x, IDX_N, 0.0);
            c.add_state(f * w.heading, x, IDX_OMEGA, 0.0);
            c.add_state(f * w.accel, x, IDX_A, 0.0);
            c.add_state(f * w.steer, x, IDX_BETA, 0.0);
            let (r, jx) = self.lateral_accel(x);
            c.add(f * w.lateral_accel, r, &jx, &[0.0; L2C_MPC_CONTROLS]);
        }
        if k < L2C_HORIZON {
            c.add_control(w.jerk, u, IDX_JERK);
            c.add_control(w.steer_rate, u, IDX_STEER_RATE);
        }
        c
    }

    /// v^2 tan(beta) / L and its gradient in x.
    pub fn lateral_accel(&self, x: &State) -> (Real, [Real; L2C_MPC_STATES]) {
        let l = self.params.vehicle.wheelbase;
        let v = x[IDX_V];
        let t = libm::tan(x[IDX_BETA]);
        let mut jx = [0.0; L2C_MPC_STATES];
        jx[IDX_V] = 2.0 * v * t / l;
        jx[IDX_BETA] = v * v * (1.0 + t * t) / l;
        (v * v * t / l, jx)
    }

    /// The widened acceleration box of step k (module documentation).
    pub fn accel_box(&self, k: usize) -> (Real, Real) {
        let p: &MpcParams = &self.params.mpc;
        let t = k as Real * self.maneuver.dt;
        let a0 = self.x0[IDX_A];
        (
            min(p.accel_min, a0 + t * p.jerk_max),
            max(p.accel_max, a0 + t * p.jerk_min),
        )
    }

    /// The widened steering box of step k (module documentation).
    pub fn steer_box(&self, k: usize) -> (Real, Real) {
        let p: &MpcParams = &self.params.mpc;
        let t = k as Real * self.maneuver.dt;
        let b0 = self.x0[IDX_BETA];
        (
            min(-p.steer_max, b0 + t * p.steer_rate_max),
            max(p.steer_max, b0 - t * p.steer_rate_max),
        )
    }

    /// All rows of stage k at (x, u), with gradients. Rows that do not
    /// apply at k (state rows at k = 0, control rows at k = N, unused body
    /// points, infinite tubes or bounds) are [`Row::FREE`].
    pub fn stage_rows(&self, k: usize, x: &State, u: &Control, rows: &mut [Row; ROWS]) {
        *rows = [Row::FREE; ROWS];
        let p = &self.params.mpc;
        let w = &p.weights;
        let veh = &self.params.vehicle;
        if k < L2C_HORIZON {
            let r = &mut rows[ROW_JERK];
            r.value = u[IDX_JERK];
            r.du[IDX_JERK] = 1.0;
            r.lo = p.jerk_min;
            r.hi = p.jerk_max;
            let r = &mut rows[ROW_STEER_RATE];
            r.value = u[IDX_STEER_RATE];
            r.du[IDX_STEER_RATE] = 1.0;
            r.lo = -p.steer_rate_max;
            r.hi = p.steer_rate_max;
        }
        if k < L2C_HORIZON {
            if let Some(t) = dip_time(x[IDX_A], u[IDX_JERK], self.maneuver.dt) {
                let r = &mut rows[ROW_SPEED_DIP];
                r.value = x[IDX_V] + x[IDX_A] * t + 0.5 * u[IDX_JERK] * t * t;
                r.dx[IDX_V] = 1.0;
                r.dx[IDX_A] = t;
                r.du[IDX_JERK] = 0.5 * t * t;
                r.lo = 0.0;
                r.w1 = SPEED_SLACK_FACTOR * w.hard_slack;
            }
        }
        if k == 0 {
            return;
        }
        let kk = k.min(L2C_HORIZON);
        let (s, n, omega) = (x[IDX_S], x[IDX_N], x[IDX_OMEGA]);
        let (sin_o, cos_o) = (libm::sin(omega), libm::cos(omega));

        let (lo, hi) = self.accel_box(kk);
        let r = &mut rows[ROW_ACCEL];
        r.value = x[IDX_A];
        r.dx[IDX_A] = 1.0;
        r.lo = lo;
        r.hi = hi;

        let (lo, hi) = self.steer_box(kk);
        let r = &mut rows[ROW_STEER];
        r.value = x[IDX_BETA];
        r.dx[IDX_BETA] = 1.0;
        r.lo = lo;
        r.hi = hi;

        let r = &mut rows[ROW_SPEED];
        r.value = x[IDX_V];
        r.dx[IDX_V] = 1.0;
        r.lo = 0.0;
        r.w1 = SPEED_SLACK_FACTOR * w.hard_slack;
        r.soft_hi = self.maneuver.speed_limit;
        r.w2 = w.speed_limit;

        let (g, jx) = self.lateral_accel(x);
        let r = &mut rows[ROW_LATERAL_ACCEL];
        r.value = g;
        r.dx = jx;
        r.lo = -p.lateral_accel_max;
        r.hi = p.lateral_accel_max;
        r.w1 = w.hard_slack;

        let (kappa, dkappa) = self.curvature.eval(s);
        let r = &mut rows[ROW_FRENET];
        r.value = kappa * n;
        r.dx[IDX_S] = dkappa * n;
        r.dx[IDX_N] = kappa;
        r.hi = 1.0 - MIN_FRENET_FACTOR;
        r.w1 = w.hard_slack;

        let half_w = 0.5 * veh.width;
        let upper = self
            .maneuver
            .s_upper
            .get(kk)
            .copied()
            .unwrap_or(Real::INFINITY);
        let source = self.maneuver.upper_source.get(kk).copied().unwrap_or(0);
        if upper.is_finite() {
            let r = &mut rows[ROW_FRONT];
            r.hi = upper;
            r.w1 = w.hard_slack;
            r.dx[IDX_S] = 1.0;
            if source == L2C_SOURCE_DOMAIN {
                // The end of the valid domain bounds the model's reference
                // point (the rear axle), where s must stay defined.
                r.value = s;
                r.w1 = DOMAIN_SLACK_FACTOR * w.hard_slack;
            } else {
                // The leading front corner: s + FL cos(omega) + W/2 |sin(omega)|
                // (the bumper's centre alone would let a yawed car reach
                // further with a corner), with |sin| smoothed from above.
                let (abs_sin, slope) = smooth_abs(sin_o);
                r.value = s + veh.front_length * cos_o + half_w * abs_sin;
                r.dx[IDX_OMEGA] = -veh.front_length * sin_o + half_w * slope * cos_o;
                if k >= L2C_HORIZON {
                    // Terminal safe set: the front bumper can still stop
                    // before the bound at the fallback deceleration b.
                    let b = -p.fallback_accel;
                    let v = x[IDX_V];
                    r.value += v * v / (2.0 * b);
                    r.dx[IDX_V] = v / b;
                }
            }
        }
        let lower = self
            .maneuver
            .s_lower
            .get(kk)
            .copied()
            .unwrap_or(Real::NEG_INFINITY);
        if lower.is_finite() {
            let r = &mut rows[ROW_REAR];
            // The trailing rear corner: s - RL cos(omega) - W/2 |sin(omega)|.
            let (abs_sin, slope) = smooth_abs(sin_o);
            r.value = s - veh.rear_length * cos_o - half_w * abs_sin;
            r.dx[IDX_S] = 1.0;
            r.dx[IDX_OMEGA] = veh.rear_length * sin_o - half_w * slope * cos_o;
            r.lo = lower;
            r.w1 = w.hard_slack;
        }

        let clearance = self.params.maneuver.soft_clearance;
        for j in 0..self.body_points.min(MAX_BODY_POINTS) {
            let d = self.body_offset(j);
            let at = s + d * cos_o;
            let lateral = n + d * sin_o;
            for side in 0..2 {
                let (gamma, slope) = self.tube(kk, side, at);
                if !gamma.is_finite() {
                    continue;
                }
                let Some(r) = rows.get_mut(ROW_TUBE + 2 * j + side) else {
                    continue;
                };
                r.value = lateral - gamma;
                r.dx[IDX_S] = -slope;
                r.dx[IDX_N] = 1.0;
                r.dx[IDX_OMEGA] = d * cos_o + slope * d * sin_o;
                r.w1 = w.hard_slack;
                r.w2 = w.soft_tube;
                if side == 0 {
                    r.hi = -half_w;
                    r.soft_hi = -half_w - clearance;
                } else {
                    r.lo = half_w;
                    r.soft_lo = half_w + clearance;
                }
            }
        }
        if k >= L2C_HORIZON {
            // The terminal stage's cost weights are `terminal` times the
            // others', and so are its multipliers: its exact-penalty weights
            // follow, so that they stay above them (an exact penalty).
            let f = max(w.terminal, 1.0);
            for r in rows.iter_mut() {
                if r.w1 < Real::INFINITY {
                    r.w1 *= f;
                }
            }
        }
    }

    /// d^2 g / d omega^2 of the bumper-corner rows of stage k at x: (front,
    /// rear), 0 where the row is free or bounds the rear axle (the domain's
    /// end). g_front = s + FL cos(omega) + W/2 |sin(omega)|~ gives -FL
    /// cos(omega) + W/2 f''(omega), g_rear = s - RL cos(omega) - W/2
    /// |sin(omega)|~ gives RL cos(omega) - W/2 f''(omega), f =
    /// sqrt(sin^2 + eps^2) (`smooth_abs_curvature`). The SQP weights them by
    /// the rows' multipliers in its Hessian (`sqp`, "Hessian").
    pub fn corner_curvature(&self, k: usize, x: &State) -> (Real, Real) {
        if k == 0 {
            return (0.0, 0.0);
        }
        let kk = k.min(L2C_HORIZON);
        let veh = &self.params.vehicle;
        let omega = x[IDX_OMEGA];
        let (sin_o, cos_o) = (libm::sin(omega), libm::cos(omega));
        let f2 = 0.5 * veh.width * smooth_abs_curvature(sin_o, cos_o);
        let upper = self.maneuver.s_upper.get(kk).copied();
        let source = self.maneuver.upper_source.get(kk).copied().unwrap_or(0);
        let front = match upper {
            Some(u) if u.is_finite() && source != L2C_SOURCE_DOMAIN => {
                -veh.front_length * cos_o + f2
            }
            _ => 0.0,
        };
        let lower = self.maneuver.s_lower.get(kk).copied();
        let rear = match lower {
            Some(l) if l.is_finite() => veh.rear_length * cos_o - f2,
            _ => 0.0,
        };
        (front, rear)
    }

    /// Hard tube `side` (0 left, 1 right) of step k at arc length s and its
    /// slope d gamma / ds: the C1 rounding of the piecewise-linear
    /// interpolant of the knots (the value held beyond the knot range) by
    /// [`round_corner`] within `TUBE_ROUNDING` knot spacings of every knot,
    /// on the safe side of the piecewise-linear tube (module documentation,
    /// "C1 tubes"). Infinite when a knot of the segment at s is infinite
    /// (unconstrained); next to an infinite knot the corner is not rounded.
    pub fn tube(&self, k: usize, side: usize, s: Real) -> (Real, Real) {
        let m = self.maneuver;
        let count = (m.knot_count as usize).min(L2C_MAX_TUBE_KNOTS);
        let Some(row) = m.tubes.get(k).and_then(|t| t.get(side)) else {
            return (Real::INFINITY, 0.0);
        };
        let h = m.knot_spacing;
        if count == 0 || !(h > 0.0) || !s.is_finite() {
            return (Real::INFINITY, 0.0);
        }
        if count == 1 {
            return (row.first().copied().unwrap_or(Real::INFINITY), 0.0);
        }
        let knot = |j: usize| row.get(j).copied().unwrap_or(Real::INFINITY);
        let pos = s / h;
        let last = count - 1;
        // The nearest knot j and the offset r = s - s_j [m].
        let near = libm::floor(pos + 0.5);
        let j = if near <= 0.0 {
            0
        } else {
            (near as usize).min(last)
        };
        let r = s - j as Real * h;
        let w = TUBE_ROUNDING * h;
        if r.abs() < w {
            // Segment slopes on either side of knot j; 0 outside the knot
            // range, where the end value is held.
            let g = knot(j);
            let left = if j == 0 { g } else { knot(j - 1) };
            let right = if j == last { g } else { knot(j + 1) };
            if g.is_finite() && left.is_finite() && right.is_finite() {
                let upper = side == 0;
                return round_corner(g, (g - left) / h, (right - g) / h, w, r, upper);
            }
        }
        // Piecewise linear.
        let (j, t, inside) = if pos <= 0.0 {
            (0usize, 0.0, false)
        } else if pos >= last as Real {
            (count - 2, 1.0, false)
        } else {
            let j = (pos as usize).min(count - 2);
            (j, pos - j as Real, true)
        };
        let (a, b) = (knot(j), knot(j + 1));
        if !a.is_finite() || !b.is_finite() {
            return (Real::INFINITY, 0.0);
        }
        let slope = if inside { (b - a) / h } else { 0.0 };
        (a + (b - a) * t, slope)
    }
}

/// Half-width of the corner rounding of the tubes at each knot, as a
/// fraction of the knot spacing (at most 1/2, so windows never overlap).
///
/// cbindgen:ignore
pub const TUBE_ROUNDING: Real = 0.25;

/// The C1 corner of a tube at a knot (module documentation, "C1 tubes"):
/// value and slope at offset `r` in (-w, w) from the knot, where the
/// piecewise-linear tube is g + m_l r (r <= 0) and g + m_r r (r > 0).
/// `upper`: the tube is an upper bound (left tube; the curve stays at or
/// below the lines), else a lower bound (right tube; at or above). Both
/// ends match the lines' values and slopes.
///
/// * A corner that the rounding cuts on the safe side (upper bound with
///   m_r <= m_l, lower bound with m_r >= m_l): the parabola tangent to both
///   lines at r = -w and r = w, q(t) = g - m_l w + m_l t + (m_r - m_l)
///   t^2 / (4 w), t = r + w; at most |m_r - m_l| w / 4 from the lines (at
///   the knot).
/// * The other corner: the curve through (0, g) with slope (m_l + m_r) / 2
///   there, a cubic Hermite piece on each side that meets the line of its
///   side with value and slope at r = -w (r = w): g + m_l r + w (m - m_l)
///   (t^3 - t^2), t = (r + w) / w on the left, g + m_r r + w (m - m_r)
///   t (1 - t)^2, t = r / w on the right, m = (m_l + m_r) / 2; at most
///   2 |m_r - m_l| w / 27 from the lines (at t = 2/3, resp. 1/3), on the
///   safe side.
fn round_corner(g: Real, m_l: Real, m_r: Real, w: Real, r: Real, upper: bool) -> (Real, Real) {
    let dm = m_r - m_l;
    let cuts = if upper { dm <= 0.0 } else { dm >= 0.0 };
    if cuts {
        let t = r + w;
        (
            g - m_l * w + m_l * t + dm * t * t / (4.0 * w),
            m_l + dm * t / (2.0 * w),
        )
    } else {
        let mid = 0.5 * (m_l + m_r);
        if r <= 0.0 {
            let t = (r + w) / w;
            let e = mid - m_l;
            (
                g + m_l * r + w * e * (t * t * t - t * t),
                m_l + e * (3.0 * t * t - 2.0 * t),
            )
        } else {
            let t = r / w;
            let e = mid - m_r;
            let u = 1.0 - t;
            (
                g + m_r * r + w * e * t * u * u,
                m_r + e * u * (1.0 - 3.0 * t),
            )
        }
    }
}

/// Number of body points for the vehicle: both bumpers and at most 1 m
/// apart, capped at `MAX_BODY_POINTS`.
pub fn body_points(params: &Params) -> usize {
    let len = params.vehicle.front_length + params.vehicle.rear_length;
    let intervals = libm::ceil(len / 1.0);
    let m = if intervals.is_finite() && intervals >= 1.0 {
        intervals as usize + 1
    } else {
        2
    };
    m.clamp(2, MAX_BODY_POINTS)
}

/// The time t* [s] of the speed's minimum within a step of `dt` from
/// acceleration `a` under `jerk`, when it lies inside the step by at least
/// `DIP_MARGIN` dt (module documentation, "Speed within a step"): a < 0 <
/// jerk and t* = -a / jerk in [`DIP_MARGIN` dt, (1 - `DIP_MARGIN`) dt];
/// otherwise None (the minimum is at, or next to, a grid point).
pub fn dip_time(a: Real, jerk: Real, dt: Real) -> Option<Real> {
    if !(a < 0.0 && jerk > 0.0 && dt > 0.0) {
        return None;
    }
    let t = -a / jerk;
    (t >= DIP_MARGIN * dt && t <= (1.0 - DIP_MARGIN) * dt).then_some(t)
}

/// d^2/domega^2 of f = sqrt(sin^2(omega) + eps^2), eps = `CORNER_SMOOTHING`:
/// f' = sin cos / f, f'' = (cos^2 - sin^2) / f - (sin cos)^2 / f^3; 1 / eps
/// = 100 at omega = 0, about cos^2 / |sin| - |sin| beyond a few eps.
#[inline]
fn smooth_abs_curvature(sin_o: Real, cos_o: Real) -> Real {
    let f = libm::sqrt(sin_o * sin_o + CORNER_SMOOTHING * CORNER_SMOOTHING);
    let sc = sin_o * cos_o;
    (cos_o * cos_o - sin_o * sin_o) / f - sc * sc / (f * f * f)
}

/// Smoothing of |sin(omega)| in the bumper-corner rows.
///
/// cbindgen:ignore
pub const CORNER_SMOOTHING: Real = 0.01;

/// sqrt(x^2 + eps^2) and its derivative, eps = `CORNER_SMOOTHING`: a smooth
/// upper bound of |x| (at most eps above it, i.e. a corner margin of at
/// most W/2 eps = 9 mm for a 1.85 m wide car), so the corner rows keep the
/// SQP's and a reference NLP solver's derivatives continuous.
#[inline]
fn smooth_abs(x: Real) -> (Real, Real) {
    let r = libm::sqrt(x * x + CORNER_SMOOTHING * CORNER_SMOOTHING);
    (r, x / r)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Left knots 2, 2, 1, 1, 2 (h = 1 m, w = 0.25 m), right knots their
    /// negatives, at every step.
    fn maneuver() -> Maneuver {
        let mut m = Maneuver::ZEROED;
        m.knot_count = 5;
        m.knot_spacing = 1.0;
        for k in 0..m.tubes.len() {
            for (j, g) in [2.0, 2.0, 1.0, 1.0, 2.0].iter().enumerate() {
                m.tubes[k][0][j] = *g;
                m.tubes[k][1][j] = -*g;
            }
        }
        m
    }

    /// The piecewise-linear tube of `maneuver`'s left side, held at the ends.
    fn linear(s: Real) -> Real {
        let g = [2.0, 2.0, 1.0, 1.0, 2.0];
        let p = s.clamp(0.0, 4.0);
        let j = (p as usize).min(3);
        g[j] + (g[j + 1] - g[j]) * (p - j as Real)
    }

    #[test]
    fn c1_tube_by_hand() {
        assert_eq!(TUBE_ROUNDING, 0.25, "the values below are for w = h / 4");
        let m = maneuver();
        let table = CurvatureTable::zeroed();
        let params = Params::defaults();
        let ctx = OcpContext::new(&m, &table, &params, [0.0; L2C_MPC_STATES]);
        let left = |s: Real| ctx.tube(3, 0, s);
        let right = |s: Real| ctx.tube(3, 1, s);
        let close = |a: (Real, Real), b: (Real, Real)| {
            (a.0 - b.0).abs() <= 1e-12 && (a.1 - b.1).abs() <= 1e-12
        };
        // Outside the windows: the piecewise-linear tube.
        assert!(close(left(0.5), (2.0, 0.0)));
        assert!(close(left(1.5), (1.5, -1.0)));
        assert!(close(left(3.5), (1.5, 1.0)));
        assert!(close(left(7.0), (2.0, 0.0)));
        assert!(close(left(-3.0), (2.0, 0.0)));
        // Knot 1, slopes 0 -> -1, a corner of the free space: the parabola
        // 2 - (s - 0.75)^2 / 1, at the knot 2 - 1/16 with slope -1/2.
        assert!(close(left(1.0), (1.9375, -0.5)));
        assert!(close(left(1.125), (2.0 - 0.140625, -0.75)));
        // Knot 2, slopes -1 -> 0, an obstacle's corner: through the knot
        // with slope -1/2; at t = 2/3 of the left piece (s = 2 - 1/12) the
        // Hermite deviation w (1/2) (8/27 - 12/27) = -1/54 below the line.
        assert!(close(left(2.0), (1.0, -0.5)));
        let (v, d) = left(2.0 - 1.0 / 12.0);
        assert!((v - (1.0 + 1.0 / 12.0 - 1.0 / 54.0)).abs() <= 1e-12, "{v}");
        assert!((d - (-1.0 + 0.5 * (3.0 * 4.0 / 9.0 - 4.0 / 3.0))).abs() <= 1e-12);
        // The held end at knot 4 (slopes 1 -> 0) is rounded like knot 1.
        assert!(close(left(4.0), (1.9375, 0.5)));
        // The right tube (a lower bound) is the mirror image: its knot 1 is
        // the obstacle-free corner, rounded by the parabola, above the line.
        for i in 0..=600 {
            let s = -1.0 + 0.01 * i as Real;
            let (l, r) = (left(s), right(s));
            assert!(close((l.0, l.1), (-r.0, -r.1)), "s {s}");
            // Safe side, within |dm| w / 4 = 1/16 of the linear tube.
            let gap = linear(s) - l.0;
            assert!((-1e-15..=0.0625 + 1e-15).contains(&gap), "s {s}: {gap}");
            // The slope is the derivative (central differences; where the
            // curvature jumps by c, at a window end or the knot, their
            // error is e c / 4 <= 1e-7 for |c| <= 4 here).
            let e = 1e-7;
            let fd = (left(s + e).0 - left(s - e).0) / (2.0 * e);
            assert!((fd - l.1).abs() <= 1e-6, "s {s}: slope {} vs {fd}", l.1);
        }
        // C1 at every window end: value and slope from both sides.
        for knot in 0..5 {
            for end in [-0.25, 0.25] {
                let s = knot as Real + end;
                let (a, b) = (left(s - 1e-9), left(s + 1e-9));
                assert!((a.0 - b.0).abs() <= 1e-8, "s {s}");
                assert!((a.1 - b.1).abs() <= 1e-7, "s {s}: {} {}", a.1, b.1);
                assert!((a.0 - linear(s)).abs() <= 1e-8, "s {s}");
            }
        }
        // An infinite knot frees its segments and leaves the neighbouring
        // corner unrounded (the tube is not continuous there anyway).
        let mut m = maneuver();
        m.tubes[3][0][3] = Real::INFINITY;
        let ctx = OcpContext::new(&m, &table, &params, [0.0; L2C_MPC_STATES]);
        assert_eq!(ctx.tube(3, 0, 3.5).0, Real::INFINITY);
        assert_eq!(ctx.tube(3, 0, 2.5).0, Real::INFINITY);
        assert!(close(ctx.tube(3, 0, 1.9), (1.1, -1.0)));
    }
}
