//! Primal-dual interior-point method (Mehrotra predictor-corrector) on the
//! LQP of [`super`], with one Riccati factorisation per iteration: the
//! structure-exploiting IPM of HPIPM (Frison & Diehl 2020, "HPIPM: a
//! high-performance quadratic programming framework for model predictive
//! control", Sec. 3-4), written for this crate's row costs.
//!
//! # Sides
//!
//! Each row i of stage k, with value v = c_i'x_k + d_i'u_k, is split into
//! at most four one-sided inequalities ("sides"), one per finite end of its
//! boxes (module documentation of [`super`]: psi(v) = w2/2 dist(v, [sl,
//! sh])^2 + w1 dist(v, [lo, hi])). With sign s = -1 for a lower end and
//! s = +1 for an upper end b, a side is
//!
//! ```text
//! s (v - b) - e + t = 0,   t >= 0,   multiplier lambda >= 0,   t lambda = mu
//! ```
//!
//! with the side's slack e:
//!
//! * hard (w1 = +inf, ends lo / hi): e = 0;
//! * exact penalty (finite w1 > 0, ends lo / hi): e = t2 >= 0 with cost
//!   w1 e; the stationarity of the Lagrangian in e, w1 = lambda + lambda2
//!   (lambda2 >= 0 the multiplier of e >= 0), is kept exact by
//!   lambda2 = w1 - lambda, so 0 <= lambda <= w1 (the L1 weight bounds the
//!   multiplier), with t2 lambda2 = mu;
//! * quadratic (w2 > 0, ends sl / sh): e free with cost w2/2 e^2; its
//!   stationarity w2 e = lambda is kept exact by e = lambda / w2 (then
//!   min_e over e >= s (v - b) gives w2/2 (s (v - b))+^2, the row's
//!   quadratic part). Such a side can never be infeasible, so it is kept
//!   on its equation (r_p = 0): t = lambda / w2 - s (v - b) follows from
//!   lambda and v.
//!
//! Every slack is thus eliminated in closed form: no extra variable enters
//! the Riccati recursion (HPIPM's soft constraints, Sec. 4.2 there).
//!
//! # Newton step (one side)
//!
//! Residuals r_p = t + s (v - b) - e and r_c = t lambda - target (r_c2 =
//! t2 lambda2 - target for an exact-penalty side). Linearising the side's
//! equations in (dv, dt, dlambda, dt2) and eliminating all but dv gives
//!
//! ```text
//! dlambda = Sigma s dv + g,   Sigma = lambda / D,   g = (lambda r_p - r_c + lambda rho) / D
//! D = t + lambda eps,   (eps, rho) = (0, 0) hard, (1/w2, 0) quadratic,
//!                                    (t2/lambda2, r_c2/lambda2) exact penalty
//! dt = -r_p - s dv + de,   de = 0, dlambda/w2, dt2 = (t2 dlambda - r_c2)/lambda2
//! ```
//!
//! (for the exact penalty Sigma = 1/(t/lambda + t2/lambda2): the two
//! barrier weights in series). The row's multiplier y_i = sum_sides s
//! lambda then moves by Sigma_i dv + sum_sides s g with Sigma_i = sum
//! Sigma over its sides.
//!
//! # Riccati step (the whole horizon)
//!
//! With every iterate on the dynamics (x rolled out from u, so the step
//! obeys the homogeneous dynamics), the Newton system is the
//! equality-constrained LQ problem of [`super::riccati`] for the new point
//! (x+, u+) = (x, u) + (dx, du): stage Hessians augmented by Sigma_i c_i
//! c_i' (the barrier's diagonal weights in place of ADMM's rho_i, sigma
//! = 0) and linear terms q + C'(y + sum s g - Sigma v), r + D'(...) (the
//! linearised stationarity at (x+, u+); [`super::admm::linear_terms`] with
//! z = v). The factorisation depends on Sigma only, so the predictor and
//! the corrector share it: one [`super::riccati::factor`] and two
//! [`super::riccati::solve_factored`] per iteration.
//!
//! # Iteration (Mehrotra 1992; Nocedal & Wright, Alg. 16.4)
//!
//! 1. mu = (sum t lambda + sum t2 lambda2) / m over the m complementarity
//!    pairs; test convergence and infeasibility at the current iterate.
//! 2. Predictor: target 0; step to the largest alpha_aff <= 1 keeping
//!    every t, lambda, t2, lambda2 >= 0; mu_aff the mean complementarity
//!    there; centring sigma = (mu_aff / mu)^3.
//! 3. Corrector: target sigma mu - dt_aff dlambda_aff (per pair), same
//!    factorisation; step alpha = min(1, `FRACTION_TO_BOUNDARY` alpha_max)
//!    for the primal and dual variables alike ((x, u) moves by alpha on the
//!    segment to (x+, u+), so the dynamics still hold).
//!
//! # Passes over the sides (the cost of an iteration)
//!
//! Four per iteration, each side's factors (1/D, Sigma, 1/lambda2) formed
//! once per pass: (a) at the current iterate, the measures of step 1, the
//! weights Sigma_i and the predictor's linear terms together; (b) along
//! the predictor's step, alpha_aff and mu_aff, and the corrector's linear
//! terms by linearity in r_c (g is affine in r_c, so the corrector's terms
//! are the predictor's plus C'(w1 + sigma mu w2), with w1, w2 per row from
//! the affine direction: see `predictor_pass`), so the corrector needs no
//! pass of its own before its Riccati solve; (c) along the corrector's
//! step, alpha; (d) the update by alpha.
//!
//! # Termination
//!
//! Solved when |r_p| <= eps_abs + eps_rel max(|v|, |b - s (t - e)|) on every side,
//! the dual residual (the reduced u-gradient of the Lagrangian, as in
//! [`super::admm`]) <= eps_abs + eps_rel scale, and the duality gap m mu
//! <= eps_abs + eps_rel |f + sum psi| (Clarabel's gap test: relative for
//! the large multipliers of exact-penalty rows, absolute near a zero
//! objective, as the SQP's QPs in the deltas have near convergence).
//!
//! Primal infeasibility: the last step's multiplier direction of the hard
//! sides (row by row), or y_hard itself (their multipliers), is OSQP's
//! Farkas certificate in the reduced space of the dynamics (the test of
//! [`super::admm`]): on an infeasible problem the interior-point
//! multipliers grow without bound along such a direction. Tested at each
//! iteration while the primal residual is above its tolerance.
//!
//! # Fixed iterations
//!
//! With `fixed_iterations` exactly `max_iterations` iterations run, each
//! with the same passes (factorisation, two Riccati solves, every side
//! visited the same number of times); after the iterate has converged or
//! been certified infeasible the remaining steps are computed and applied
//! with alpha = 0, so the returned iterate is the certified one.
//!
//! # Memory
//!
//! The IPM adds no memory to [`LqpWorkspace`]: it keeps its iterate in the
//! ADMM's per-row arrays. Every row has at most one side per end of each
//! box, in fixed slots: the box's lower / upper end (hard or exact
//! penalty: t in `z` / `dy`, lambda in `yp` / `best_y`) and the soft box's
//! lower / upper end (lambda in `rv` / `y`; t follows from lambda, and
//! from the exact-penalty side t2 = t + s (v - b) likewise: both kept at
//! r_p = 0). `side` holds each row's slot flags, `rho_row` the row weight
//! Sigma_i, `best_x`, `best_u` the predictor's Riccati step (before it,
//! C_k'y_hard, D_k'y_hard for the infeasibility test), `xt`, `ut` the
//! corrector's (before it, C_k'y, D_k'y for the dual residual, then the
//! corrector's shift C'w2 of the linear terms), `gx`, `gu` the linear
//! terms (after the update: C_k'dy_hard, D_k'dy_hard of the step's
//! hard-side multiplier direction, for the next iteration's infeasibility
//! test), `factor` the factorisation. The row multipliers y are written
//! to `y` at the end. Row values are recomputed from (x, u) where needed
//! (sparse rows: 1-3 products).

use super::admm::{
    at_mul, farkas_test, grad_x, row_kinds, row_value, sparse_add, CLASS_SHIFT, NO_CONTROLS,
};
use super::penalty::RowCost;
use super::riccati::{factor, rollout, solve_factored_step};
use super::{
    objective_parts, valid_problem, LqpInfo, LqpProblem, LqpSettings, LqpStage, LqpStatus,
    LqpWorkspace, N, NC, NU, NX,
};
use crate::Real;

/// Fraction of the step to the boundary taken by the corrector (HPIPM and
/// most IPMs: 0.995).
const FRACTION_TO_BOUNDARY: Real = 0.995;

/// Largest barrier weight Sigma of a side: beyond it the pivots of the
/// Riccati recursion lose the other directions' digits. A capped side
/// uses the capped value in its direction too (dlambda = Sigma s dv + g),
/// so the step solves the linearised stationarity and primal equations
/// exactly and the complementarity approximately (an inexact Newton step,
/// which the residual tests still judge).
const SIGMA_MAX: Real = 1e14;

/// Primal regularisation delta of the factorisation (delta I added to
/// the stage Hessians, as sigma in [`super::riccati`]): keeps the
/// recursion's P_k positive definite against the rounding of large
/// weights. The step solves the regularised system (a proximal Newton
/// step; the residual tests judge the iterate itself).
const REGULARISATION: Real = 1e-9;

/// Initial slack of the box sides (t >= 1, t2 >= 1); multipliers start at
/// 1 (at most half the L1 weight), a quadratic side's so that t >= 1 / w2.
const INITIAL_SLACK: Real = 1.0;

/// Slot flags of a row (stored in `LqpWorkspace::side`): the box's lower
/// end, its upper end, the soft box's lower end, its upper end; `L1`: the
/// box is an exact penalty (else hard).
const SLOT_LO: u8 = 1;
const SLOT_HI: u8 = 2;
const SLOT_SOFT_LO: u8 = 4;
const SLOT_SOFT_HI: u8 = 8;
const L1: u8 = 16;

/// Side kind: hard end (e = 0).
const KIND_HARD: u8 = 0;
/// Side kind: exact-penalty end (e = t2 = t + s (v - b), lambda2 = w1 - lambda).
const KIND_L1: u8 = 1;
/// Side kind: quadratic end (e = lambda / w2, t = e - s (v - b)).
const KIND_QUAD: u8 = 2;

/// Settings of [`solve`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IpmSettings {
    /// Iteration cap (one Riccati factorisation each), >= 1.
    pub max_iterations: u32,
    /// Absolute tolerance eps_abs > 0 (also the tolerance on mu).
    pub eps_abs: Real,
    /// Relative tolerance eps_rel >= 0.
    pub eps_rel: Real,
    /// Primal infeasibility tolerance eps_pinf > 0 (the test of
    /// [`super::admm`]).
    pub eps_prim_inf: Real,
    /// Run exactly `max_iterations` iterations of constant work (module
    /// documentation); the status describes the returned iterate.
    pub fixed_iterations: bool,
    /// Floor delta of the multiplier warm start, in [0, 1]: on a warm
    /// start with delta > 0 the sides start from the row multipliers
    /// `ws.y` (see [`solve`]); 0 starts them afresh.
    pub warm_floor: Real,
}

impl IpmSettings {
    /// 50 iterations, eps 1e-8, eps_pinf 1e-4.
    pub const fn defaults() -> IpmSettings {
        IpmSettings {
            max_iterations: 50,
            eps_abs: 1e-8,
            eps_rel: 1e-8,
            eps_prim_inf: 1e-4,
            fixed_iterations: false,
            warm_floor: 0.0,
        }
    }

    /// True when every field is in its documented range (false for NaN).
    pub fn is_valid(&self) -> bool {
        self.max_iterations >= 1
            && super::within(self.eps_abs, 1e-300, 1e10)
            && super::within(self.eps_rel, 0.0, 1e10)
            && super::within(self.eps_prim_inf, 1e-300, 1e10)
            && super::within(self.warm_floor, 0.0, 1.0)
    }
}

impl Default for IpmSettings {
    fn default() -> IpmSettings {
        IpmSettings::defaults()
    }
}

/// One side's data: sign s, end b, weight (w1 or w2) and kind.
#[derive(Clone, Copy)]
struct Side {
    s: Real,
    b: Real,
    w: Real,
    kind: u8,
}

/// The side in `slot` (0..4: box lower, box upper, soft lower, soft upper)
/// of row `row` of `st` with flags `flags`.
#[inline(always)]
fn side_of(st: &LqpStage, row: usize, flags: u8, slot: usize) -> Side {
    let pick = |a: &[Real; NC]| a.get(row).copied().unwrap_or(0.0);
    let box_kind = if flags & L1 != 0 { KIND_L1 } else { KIND_HARD };
    match slot {
        0 => Side {
            s: -1.0,
            b: pick(&st.lo),
            w: pick(&st.weight_l1),
            kind: box_kind,
        },
        1 => Side {
            s: 1.0,
            b: pick(&st.hi),
            w: pick(&st.weight_l1),
            kind: box_kind,
        },
        2 => Side {
            s: -1.0,
            b: pick(&st.soft_lo),
            w: pick(&st.weight_l2),
            kind: KIND_QUAD,
        },
        _ => Side {
            s: 1.0,
            b: pick(&st.soft_hi),
            w: pick(&st.weight_l2),
            kind: KIND_QUAD,
        },
    }
}

/// True when `flags` has the side of `slot`.
#[inline(always)]
fn has(flags: u8, slot: usize) -> bool {
    flags & (1u8 << (slot & 3)) != 0
}

/// Runs `body` on every side of row i of `st` with slot flags `flags`
/// (binding the slot and the side), the common flag patterns of the MPC's
/// rows (hard box, exact-penalty ends, the speed row, the tube rows)
/// expanded with constant flags so that the slot loop, the slot lookups
/// and the side kinds fold away at compile time; any other pattern takes
/// the general path. A macro, not a closure: the body is inlined into
/// every pattern's copy.
macro_rules! for_sides {
    ($st:expr, $i:expr, $flags:expr, |$slot:ident, $sd:ident| $body:block) => {{
        macro_rules! with_flags {
            ($f:expr) => {{
                let f: u8 = $f;
                for $slot in 0..4usize {
                    if has(f, $slot) {
                        let $sd = side_of($st, $i, f, $slot);
                        $body
                    }
                }
            }};
        }
        let flags: u8 = $flags;
        match flags {
            HARD_BOX => with_flags!(HARD_BOX),
            L1_LO => with_flags!(L1_LO),
            L1_HI => with_flags!(L1_HI),
            L1_BOX => with_flags!(L1_BOX),
            L1_LO_SOFT_LO => with_flags!(L1_LO_SOFT_LO),
            L1_LO_SOFT_HI => with_flags!(L1_LO_SOFT_HI),
            L1_HI_SOFT_HI => with_flags!(L1_HI_SOFT_HI),
            _ => with_flags!(flags),
        }
    }};
}

/// Flag patterns of the MPC's rows ([`for_sides`]): hard box (actuator
/// and state limits), one exact-penalty end (Frenet factor, bumpers),
/// exact-penalty box (lateral acceleration), the right and left tube rows
/// (exact-penalty end with the soft end on the same side) and the speed
/// row (exact-penalty v >= 0, soft speed limit).
const HARD_BOX: u8 = SLOT_LO | SLOT_HI;
const L1_LO: u8 = L1 | SLOT_LO;
const L1_HI: u8 = L1 | SLOT_HI;
const L1_BOX: u8 = L1 | SLOT_LO | SLOT_HI;
const L1_LO_SOFT_LO: u8 = L1 | SLOT_LO | SLOT_SOFT_LO;
const L1_LO_SOFT_HI: u8 = L1 | SLOT_LO | SLOT_SOFT_HI;
const L1_HI_SOFT_HI: u8 = L1 | SLOT_HI | SLOT_SOFT_HI;

/// One side at the current iterate: t, lambda, t2 (exact penalty) and r_p
/// (module documentation; t and t2 of the sides kept at r_p = 0 follow
/// from lambda, t and v, floored at the smallest positive number against
/// rounding, which leaves a residual of that size).
#[derive(Clone, Copy)]
struct Point {
    t: Real,
    lam: Real,
    t2: Real,
    rp: Real,
}

/// The floor of a derived slack.
#[inline(always)]
fn floor(v: Real) -> Real {
    if v > Real::MIN_POSITIVE {
        v
    } else {
        Real::MIN_POSITIVE
    }
}

#[inline(always)]
fn point(sd: &Side, t: Real, lam: Real, v: Real) -> Point {
    let g = sd.s * (v - sd.b);
    match sd.kind {
        KIND_L1 => {
            let t2 = floor(t + g);
            Point {
                t,
                lam,
                t2,
                rp: t + g - t2,
            }
        }
        KIND_QUAD => {
            let tq = floor(lam / sd.w - g);
            Point {
                t: tq,
                lam,
                t2: 0.0,
                rp: tq + g - lam / sd.w,
            }
        }
        _ => Point {
            t,
            lam,
            t2: 0.0,
            rp: t + g,
        },
    }
}

/// One side at the current iterate with the factors of its reduced Newton
/// equations (module documentation, "Newton step"), formed once per side
/// and pass: 1/D (D = t + lambda eps), Sigma = lambda / D (capped at
/// `SIGMA_MAX`; the side's direction uses the same value, so that the
/// step stays consistent with the factorisation), 1/lambda2 of an
/// exact-penalty side, 1/w2 of a quadratic one, and the predictor's
/// complementarity residuals r_c = t lambda, r_c2 = t2 lambda2.
#[derive(Clone, Copy)]
struct Local {
    pt: Point,
    s: Real,
    kind: u8,
    inv_d: Real,
    sigma: Real,
    /// 1 / lambda2 (exact penalty; 0 otherwise).
    inv_lam2: Real,
    /// 1 / w2 (quadratic; 0 otherwise).
    inv_w: Real,
    /// The predictor's r_c.
    rc: Real,
    /// The predictor's r_c2 (exact penalty; 0 otherwise).
    rc2: Real,
}

#[inline(always)]
fn local(sd: &Side, t: Real, lam: Real, v: Real) -> Local {
    let pt = point(sd, t, lam, v);
    // eps = t2 / lambda2 (exact penalty), 1 / w2 (quadratic), 0 (hard).
    let (eps, inv_lam2, inv_w, rc2) = match sd.kind {
        KIND_L1 => {
            let lam2 = sd.w - lam;
            let inv = 1.0 / lam2;
            (pt.t2 * inv, inv, 0.0, pt.t2 * lam2)
        }
        KIND_QUAD => {
            let inv = 1.0 / sd.w;
            (inv, 0.0, inv, 0.0)
        }
        _ => (0.0, 0.0, 0.0, 0.0),
    };
    let inv_d = 1.0 / (pt.t + lam * eps);
    let sigma = lam * inv_d;
    Local {
        pt,
        s: sd.s,
        kind: sd.kind,
        inv_d,
        sigma: if sigma < SIGMA_MAX { sigma } else { SIGMA_MAX },
        inv_lam2,
        inv_w,
        rc: pt.t * lam,
        rc2,
    }
}

impl Local {
    /// g = (lambda r_p - r_c + lambda r_c2 / lambda2) / D for the
    /// complementarity residuals (r_c, r_c2) (module documentation: rho =
    /// r_c2 / lambda2 of an exact-penalty side, 0 otherwise).
    #[inline(always)]
    fn g(&self, rc: Real, rc2: Real) -> Real {
        let lam = self.pt.lam;
        (lam * self.pt.rp - rc + lam * (rc2 * self.inv_lam2)) * self.inv_d
    }

    /// The side's direction (dt, dlambda, dt2) for the row step dv and the
    /// residuals (r_c, r_c2) (module documentation, "Newton step").
    #[inline(always)]
    fn direction(&self, dv: Real, rc: Real, rc2: Real) -> (Real, Real, Real) {
        let dlam = self.sigma * self.s * dv + self.g(rc, rc2);
        let (de, dt2) = match self.kind {
            KIND_L1 => {
                let dt2 = (self.pt.t2 * dlam - rc2) * self.inv_lam2;
                (dt2, dt2)
            }
            KIND_QUAD => (dlam * self.inv_w, 0.0),
            _ => (0.0, 0.0),
        };
        (-self.pt.rp - self.s * dv + de, dlam, dt2)
    }

    /// The corrector's residuals (Mehrotra): r_c = t lambda + dt_aff
    /// dlambda_aff - sigma mu, r_c2 = t2 lambda2 - dt2_aff dlambda_aff -
    /// sigma mu (exact penalty; 0 otherwise), with the affine direction of
    /// the predictor's row step `dv_aff`.
    #[inline(always)]
    fn corrector(&self, dv_aff: Real, sigma_mu: Real) -> (Real, Real) {
        let (dt, dl, dt2) = self.direction(dv_aff, self.rc, self.rc2);
        let rc2 = if self.kind == KIND_L1 {
            self.rc2 - (dt2 * dl + sigma_mu)
        } else {
            0.0
        };
        (self.rc + dt * dl - sigma_mu, rc2)
    }
}

/// Largest alpha in (0, `limit`] with z + alpha dz >= 0 (z >= 0).
#[inline(always)]
fn max_step(limit: Real, z: Real, dz: Real) -> Real {
    if dz < 0.0 {
        let a = -z / dz;
        if a < limit {
            return a;
        }
    }
    limit
}

#[inline(always)]
fn max(a: Real, b: Real) -> Real {
    if b > a {
        b
    } else {
        a
    }
}

/// (t, lambda) of the side in `slot` of row i, stage k (module
/// documentation, "Memory"; t of a quadratic side is not stored: 0).
#[inline(always)]
fn get(ws: &LqpWorkspace, slot: usize, k: usize, i: usize) -> (Real, Real) {
    match slot {
        0 => (ws.z[k][i], ws.yp[k][i]),
        1 => (ws.dy[k][i], ws.best_y[k][i]),
        2 => (0.0, ws.rv[k][i]),
        _ => (0.0, ws.y[k][i]),
    }
}

/// Stores (t, lambda) of the side in `slot` of row i, stage k.
#[inline(always)]
fn set(ws: &mut LqpWorkspace, slot: usize, k: usize, i: usize, t: Real, lam: Real) {
    match slot {
        0 => {
            ws.z[k][i] = t;
            ws.yp[k][i] = lam;
        }
        1 => {
            ws.dy[k][i] = t;
            ws.best_y[k][i] = lam;
        }
        2 => ws.rv[k][i] = lam,
        _ => ws.y[k][i] = lam,
    }
}

/// Value of row i of stage k at (x, u) (D_N = 0).
#[inline(always)]
fn value(
    p: &LqpProblem,
    ws: &LqpWorkspace,
    k: usize,
    i: usize,
    x: &[[Real; NX]; N + 1],
    u: &[[Real; NU]; N],
) -> Real {
    row_value(p, &ws.kinds, k, i, &x[k], u.get(k))
}

/// The slot flags of every row into `ws.side` (module documentation).
fn build_sides(p: &LqpProblem, ws: &mut LqpWorkspace) {
    for k in 0..=N {
        let st = &p.stages[k];
        let rows = st.rows as usize;
        for i in 0..NC {
            let mut f = 0u8;
            if i < rows {
                let c = RowCost::of(st, i);
                if c.has_box() {
                    if !c.is_hard() {
                        f |= L1;
                    }
                    if c.lo > Real::NEG_INFINITY {
                        f |= SLOT_LO;
                    }
                    if c.hi < Real::INFINITY {
                        f |= SLOT_HI;
                    }
                }
                if c.has_quadratic() {
                    if c.soft_lo > Real::NEG_INFINITY {
                        f |= SLOT_SOFT_LO;
                    }
                    if c.soft_hi < Real::INFINITY {
                        f |= SLOT_SOFT_HI;
                    }
                }
            }
            ws.side[k][i] = f as i8;
        }
    }
}

/// Starting slacks and multipliers at (x, u) (`INITIAL_SLACK`).
fn initialise(p: &LqpProblem, ws: &mut LqpWorkspace, warm_floor: Real) {
    for k in 0..=N {
        let st = &p.stages[k];
        for i in 0..NC {
            // The row multiplier of the warm start (read before the slots,
            // `y` among them, are cleared).
            let y = ws.y[k][i];
            for slot in 0..4 {
                set(ws, slot, k, i, 0.0, 0.0);
            }
            let flags = ws.side[k][i] as u8;
            if flags == 0 {
                continue;
            }
            let v = value(p, ws, k, i, &ws.x, &ws.u);
            if warm_floor > 0.0 {
                // Warm start: the quadratic sides at their stationarity
                // (lambda = w2 (g)+ + delta); each end's box side takes the
                // rest of the row multiplier's share of its sign, floored
                // at delta (exact penalty: within [delta, w1 - delta]);
                // slacks t = (-g)+ + delta.
                let d = warm_floor;
                let (mut quad_lo, mut quad_hi) = (0.0, 0.0);
                for_sides!(st, i, flags, |slot, sd| {
                    if sd.kind == KIND_QUAD {
                        let g = sd.s * (v - sd.b);
                        let lam = sd.w * max(g, 0.0) + d;
                        if sd.s < 0.0 {
                            quad_lo = lam;
                        } else {
                            quad_hi = lam;
                        }
                        set(ws, slot, k, i, 0.0, lam);
                    }
                });
                for_sides!(st, i, flags, |slot, sd| {
                    if sd.kind != KIND_QUAD {
                        let g = sd.s * (v - sd.b);
                        let share = if sd.s < 0.0 {
                            -y - quad_lo
                        } else {
                            y - quad_hi
                        };
                        let mut lam = max(share, d);
                        if sd.kind == KIND_L1 && lam > sd.w - d {
                            lam = max(sd.w - d, 0.5 * sd.w);
                        }
                        set(ws, slot, k, i, max(-g, 0.0) + d, lam);
                    }
                });
                continue;
            }
            for_sides!(st, i, flags, |slot, sd| {
                let g = sd.s * (v - sd.b);
                let (t, lam) = match sd.kind {
                    // t2 = t + g >= 1.
                    KIND_L1 => (
                        INITIAL_SLACK + max(-g, 0.0),
                        if sd.w < 2.0 { 0.5 * sd.w } else { 1.0 },
                    ),
                    // t = lambda / w2 - g >= 1 / w2.
                    KIND_QUAD => (0.0, sd.w * max(g, 0.0) + 1.0),
                    _ => (max(-g, INITIAL_SLACK), 1.0),
                };
                set(ws, slot, k, i, t, lam);
            });
        }
    }
}

/// The row multipliers y_i = sum s lambda of stage k (`hard_only`: of the
/// hard sides only).
#[inline(always)]
fn stage_multipliers(p: &LqpProblem, ws: &LqpWorkspace, k: usize, hard_only: bool) -> [Real; NC] {
    let st = &p.stages[k];
    let mut y = [0.0; NC];
    for i in 0..NC {
        let flags = ws.side[k][i] as u8;
        if flags == 0 || (hard_only && flags & L1 != 0) {
            continue;
        }
        let last = if hard_only { 2 } else { 4 };
        for slot in 0..last {
            if has(flags, slot) {
                y[i] += side_of(st, i, flags, slot).s * get(ws, slot, k, i).1;
            }
        }
    }
    y
}

/// Measures of the current iterate (step 1 of the iteration).
struct Measures {
    /// max |r_p|.
    prim: Real,
    /// |r_p| <= eps_abs + eps_rel max(|v|, |b - s (t - e)|) on every side
    /// (the primal test).
    prim_ok: bool,
    /// Mean complementarity mu (0 without sides).
    mu: Real,
    /// Number of complementarity pairs m.
    pairs: usize,
    /// Dual residual (the reduced u-gradient of the Lagrangian).
    dual: Real,
    /// Its scale.
    dual_scale: Real,
    /// False when anything computed was NaN or infinite.
    finite: bool,
    /// max |y_hard| (the hard sides' row multipliers, "Termination").
    hard_norm: Real,
    /// hi'y_hard+ + lo'y_hard-.
    hard_support: Real,
}

/// The current iterate's pass (step 1 and the predictor's linear terms in
/// one pass over the rows): the measures, the row weights Sigma_i into
/// `ws.rho_row`, the predictor's linear terms into `ws.gx`, `ws.gu`
/// (module documentation, "Riccati step"), C_k'y_k, D_k'y_k of the row
/// multipliers into `ws.xt`, `ws.ut` (the dual residual's costates) and
/// C_k'y_hard, D_k'y_hard into `ws.best_x`, `ws.best_u` (the second
/// infeasibility test). Then the dual residual from these.
fn current(p: &LqpProblem, ws: &mut LqpWorkspace, s: &IpmSettings) -> Measures {
    let (eps_abs, eps_rel) = (s.eps_abs, s.eps_rel);
    let mut m = Measures {
        prim: 0.0,
        prim_ok: true,
        mu: 0.0,
        pairs: 0,
        dual: 0.0,
        dual_scale: 0.0,
        finite: true,
        hard_norm: 0.0,
        hard_support: 0.0,
    };
    let mut comp = 0.0;
    let mut sum = 0.0;
    for k in 0..=N {
        let st = &p.stages[k];
        // The gradient of f at (x, u) (grad_u: sym(R) u + r + S'x).
        let mut g = grad_x(p, k, &ws.x[k], ws.u.get(k));
        let mut h = NO_CONTROLS;
        if let Some(uk) = ws.u.get(k) {
            h = st.r_lin;
            for a in 0..NU {
                for j in 0..NU {
                    h[a] += 0.5 * (st.r[a][j] + st.r[j][a]) * uk[j];
                }
                for t in 0..NX {
                    h[a] += st.s[t][a] * ws.x[k][t];
                }
            }
        }
        let (mut cy, mut dy) = ([0.0; NX], [0.0; NU]);
        let (mut cyh, mut dyh) = ([0.0; NX], [0.0; NU]);
        for i in 0..NC {
            ws.rho_row[k][i] = 0.0;
            let flags = ws.side[k][i] as u8;
            if flags == 0 {
                continue;
            }
            let v = value(p, ws, k, i, &ws.x, &ws.u);
            sum += libm::fabs(v);
            let (mut sigma_row, mut w, mut y, mut yh) = (0.0, 0.0, 0.0, 0.0);
            for_sides!(st, i, flags, |slot, sd| {
                let (t, lam) = get(ws, slot, k, i);
                let l = local(&sd, t, lam, v);
                let pt = &l.pt;
                let e = pt.t + sd.s * (v - sd.b) - pt.rp;
                m.prim = max(m.prim, libm::fabs(pt.rp));
                // Side by side: |r_p| against eps_abs + eps_rel times the
                // side's own scale (a far bound elsewhere does not loosen it).
                let scale = max(libm::fabs(v), libm::fabs(sd.b - sd.s * (pt.t - e)));
                m.prim_ok &= libm::fabs(pt.rp) <= eps_abs + eps_rel * scale;
                comp += pt.t * lam;
                m.pairs += 1;
                if sd.kind == KIND_L1 {
                    comp += pt.t2 * (sd.w - lam);
                    m.pairs += 1;
                }
                sigma_row += l.sigma;
                w += sd.s * (lam + l.g(l.rc, l.rc2));
                y += sd.s * lam;
                if sd.kind == KIND_HARD {
                    yh += sd.s * lam;
                }
            });
            ws.rho_row[k][i] = sigma_row;
            let class = ws.kinds[k][i] >> CLASS_SHIFT;
            sparse_add(class, &st.row_x[i], &st.du(i), w, &mut g, &mut h);
            sparse_add(class, &st.row_x[i], &st.du(i), y, &mut cy, &mut dy);
            if yh != 0.0 {
                m.hard_norm = max(m.hard_norm, libm::fabs(yh));
                m.hard_support += if yh > 0.0 { st.hi[i] } else { st.lo[i] } * yh;
                sparse_add(class, &st.row_x[i], &st.du(i), yh, &mut cyh, &mut dyh);
            }
        }
        ws.gx[k] = g;
        ws.xt[k] = cy;
        ws.best_x[k] = cyh;
        if k < N {
            ws.gu[k] = h;
            ws.ut[k] = dy;
            ws.best_u[k] = dyh;
        }
    }
    if m.pairs > 0 {
        m.mu = comp / m.pairs as Real;
    }
    // Dual residual (the costate pass of `super::admm`'s residuals): the
    // costates of f (lf) and of y'(C x + D u) (ly) make every x-gradient
    // of the Lagrangian zero; the reduced u-gradient remains.
    let mut lf = grad_x(p, N, &ws.x[N], None);
    let mut ly = ws.xt[N];
    for k in (0..N).rev() {
        let st = &p.stages[k];
        let (xk, uk) = (&ws.x[k], &ws.u[k]);
        let mut gf = st.r_lin;
        let mut gy = ws.ut[k];
        for a in 0..NU {
            for j in 0..NU {
                gf[a] += 0.5 * (st.r[a][j] + st.r[j][a]) * uk[j];
            }
            for t in 0..NX {
                gf[a] += st.s[t][a] * xk[t] + st.b[t][a] * lf[t];
                gy[a] += st.b[t][a] * ly[t];
            }
            m.dual = max(m.dual, libm::fabs(gf[a] + gy[a]));
            m.dual_scale = max(m.dual_scale, max(libm::fabs(gf[a]), libm::fabs(gy[a])));
            sum += libm::fabs(gf[a]) + libm::fabs(gy[a]);
        }
        let mut nf = at_mul(p, k, &lf);
        let g = grad_x(p, k, xk, Some(uk));
        for t in 0..NX {
            nf[t] += g[t];
        }
        lf = nf;
        ly = at_mul(p, k, &ly);
        for t in 0..NX {
            ly[t] += ws.xt[k][t];
        }
    }
    for row in ws.x.iter() {
        for v in row {
            sum += libm::fabs(*v);
        }
    }
    m.finite = sum.is_finite() && comp.is_finite() && m.prim.is_finite() && m.dual.is_finite();
    m
}

/// The predictor's pass along its Riccati step (`ws.best_x`, `ws.best_u`):
/// returns (alpha_aff, the largest step <= 1 to the boundary, and mu_aff,
/// the mean complementarity over `pairs` there). By linearity in r_c the
/// corrector's linear terms are the predictor's plus C'(w1 + sigma mu w2)
/// (D' likewise), w1 = sum s (-dt_aff dl_aff - lambda/lambda2 dt2_aff
/// dl_aff) / D and w2 = sum s (1 - lambda/lambda2) / D per row (lambda /
/// lambda2 = 0 on a side without exact penalty): the C'w1 part is added
/// to `ws.gx`, `ws.gu` here, C'w2 written to `ws.xt`, `ws.ut` (the
/// caller adds sigma mu times it once mu_aff fixes sigma).
fn predictor_pass(p: &LqpProblem, ws: &mut LqpWorkspace, pairs: usize) -> (Real, Real) {
    let mut alpha: Real = 1.0;
    let mut comp = [0.0; 3];
    for k in 0..=N {
        let st = &p.stages[k];
        let mut g = ws.gx[k];
        let mut h = ws.gu.get(k).copied().unwrap_or(NO_CONTROLS);
        let (mut g2, mut h2) = ([0.0; NX], [0.0; NU]);
        for i in 0..NC {
            let flags = ws.side[k][i] as u8;
            if flags == 0 {
                continue;
            }
            let v = value(p, ws, k, i, &ws.x, &ws.u);
            let dv = value(p, ws, k, i, &ws.best_x, &ws.best_u);
            let (mut w1, mut w2) = (0.0, 0.0);
            for_sides!(st, i, flags, |slot, sd| {
                let (t, lam) = get(ws, slot, k, i);
                let l = local(&sd, t, lam, v);
                let (dt, dl, dt2) = l.direction(dv, l.rc, l.rc2);
                let pt = &l.pt;
                alpha = max_step(alpha, pt.t, dt);
                alpha = max_step(alpha, lam, dl);
                // sum (t + a dt)(lambda + a dl) = c0 + a c1 + a^2 c2.
                comp[0] += pt.t * lam;
                comp[1] += pt.t * dl + lam * dt;
                comp[2] += dt * dl;
                let (mut a1, mut a2) = (-dt * dl, 1.0);
                if sd.kind == KIND_L1 {
                    let lam2 = sd.w - lam;
                    alpha = max_step(alpha, pt.t2, dt2);
                    alpha = max_step(alpha, lam2, -dl);
                    comp[0] += pt.t2 * lam2;
                    comp[1] -= pt.t2 * dl - lam2 * dt2;
                    comp[2] -= dt2 * dl;
                    let r = lam * l.inv_lam2;
                    a1 -= r * (dt2 * dl);
                    a2 -= r;
                }
                w1 += sd.s * (a1 * l.inv_d);
                w2 += sd.s * (a2 * l.inv_d);
            });
            let class = ws.kinds[k][i] >> CLASS_SHIFT;
            sparse_add(class, &st.row_x[i], &st.du(i), w1, &mut g, &mut h);
            sparse_add(class, &st.row_x[i], &st.du(i), w2, &mut g2, &mut h2);
        }
        ws.gx[k] = g;
        ws.xt[k] = g2;
        if k < N {
            ws.gu[k] = h;
            ws.ut[k] = h2;
        }
    }
    let mu_aff = if pairs > 0 {
        (comp[0] + alpha * (comp[1] + alpha * comp[2])) / pairs as Real
    } else {
        0.0
    };
    (alpha, mu_aff)
}

/// One pass over every side along the corrector's direction (row step dv
/// of `ws.xt`, `ws.ut`; the affine one of `ws.best_x`, `ws.best_u` for the
/// residuals): `apply = None` returns the largest step alpha <= 1 to the
/// boundary; `Some(alpha)` moves the sides by alpha and forms the first
/// infeasibility test's vector (module documentation, "Termination"): the
/// hard sides' multiplier direction dy_hard, whose C_k'dy_hard and
/// D_k'dy_hard it writes to `ws.gx`, `ws.gu` (the linear terms are no
/// longer needed) and whose norm and support it returns after alpha.
fn corrector_pass(
    p: &LqpProblem,
    ws: &mut LqpWorkspace,
    sigma_mu: Real,
    apply: Option<Real>,
) -> (Real, Real, Real) {
    let mut alpha: Real = 1.0;
    let (mut norm, mut support): (Real, Real) = (0.0, 0.0);
    for k in 0..=N {
        let st = &p.stages[k];
        let (mut g, mut h) = ([0.0; NX], [0.0; NU]);
        for i in 0..NC {
            let flags = ws.side[k][i] as u8;
            if flags == 0 {
                continue;
            }
            let v = value(p, ws, k, i, &ws.x, &ws.u);
            let dv_aff = value(p, ws, k, i, &ws.best_x, &ws.best_u);
            let dv = value(p, ws, k, i, &ws.xt, &ws.ut);
            let mut dyh = 0.0;
            for_sides!(st, i, flags, |slot, sd| {
                let (t, lam) = get(ws, slot, k, i);
                let l = local(&sd, t, lam, v);
                let (rc, rc2) = l.corrector(dv_aff, sigma_mu);
                let (dt, dl, dt2) = l.direction(dv, rc, rc2);
                match apply {
                    None => {
                        alpha = max_step(alpha, l.pt.t, dt);
                        alpha = max_step(alpha, lam, dl);
                        if sd.kind == KIND_L1 {
                            alpha = max_step(alpha, l.pt.t2, dt2);
                            alpha = max_step(alpha, sd.w - lam, -dl);
                        }
                    }
                    Some(a) => {
                        set(ws, slot, k, i, t + a * dt, lam + a * dl);
                        if sd.kind == KIND_HARD {
                            dyh += sd.s * dl;
                        }
                    }
                }
            });
            if dyh != 0.0 {
                norm = max(norm, libm::fabs(dyh));
                support += if dyh > 0.0 { st.hi[i] } else { st.lo[i] } * dyh;
                let class = ws.kinds[k][i] >> CLASS_SHIFT;
                sparse_add(class, &st.row_x[i], &st.du(i), dyh, &mut g, &mut h);
            }
        }
        if apply.is_some() {
            ws.gx[k] = g;
            if k < N {
                ws.gu[k] = h;
            }
        }
    }
    (alpha, norm, support)
}

/// Solves the LQP of [`super`] by the interior-point method of the module
/// documentation. `warm_start`: the primal start is `ws.u` (x rolled out
/// from it); otherwise u = 0. Slacks and multipliers start from the rule
/// of `INITIAL_SLACK` (t >= 1, lambda = 1), or on a warm start with
/// `warm_floor` delta > 0 from the row multipliers `ws.y` (the previous
/// QP's, or a plan's warm start): a quadratic side at its stationarity
/// lambda = w2 (s (v - b))+ + delta, each box side the rest of its end's
/// share of y_i (the part of the sign of s), floored at delta (at most
/// w1 - delta on an exact-penalty side), its slack t = (-s (v - b))+ +
/// delta. Near the boundary, but not on it: on the plan bench's loops this
/// saves 20-35 % of the iterations. On return `ws.x`, `ws.u` hold the
/// iterate (always on the dynamics) and `ws.y` the row multipliers (sum
/// over a row's sides of s lambda: negative at an active lower end,
/// positive at an upper one, |y| <= w1 on an exact-penalty row without
/// quadratic part); the ADMM's other arrays hold the IPM's iterate (module
/// documentation, "Memory"): `ws.z` is not the row values, and `ws.rho`
/// is left as it was (the ADMM's warm start; set to the ADMM's default
/// rho when it is not in [`super::LQP_RHO_MIN`, `super::LQP_RHO_MAX`]).
///
/// Statuses: `Solved`, `MaxIterations` (the last iterate),
/// `PrimalInfeasible` (the certificate of the module documentation held;
/// the last iterate), `InvalidInput` (as for [`super::solve`]),
/// `NotConvex`, `NonFinite`. `LqpInfo::rho` reports the final mu,
/// `refactorisations` is 0 (one factorisation per iteration).
pub fn solve(p: &LqpProblem, s: &IpmSettings, ws: &mut LqpWorkspace, warm_start: bool) -> LqpInfo {
    let mut info = LqpInfo::new(LqpStatus::InvalidInput);
    if !s.is_valid() || !valid_problem(p) {
        return info;
    }
    if warm_start {
        if !ws.u.iter().all(|r| r.iter().all(|v| v.is_finite())) {
            return info;
        }
        if s.warm_floor > 0.0 && !ws.y.iter().all(|r| r.iter().all(|v| v.is_finite())) {
            return info;
        }
    } else {
        ws.u = [[0.0; NU]; N];
    }
    // ws.rho is the ADMM's warm start (recorded with a plan): left as it
    // was, or the ADMM's default when it holds none yet.
    if !super::within(ws.rho, super::LQP_RHO_MIN, super::LQP_RHO_MAX) {
        ws.rho = LqpSettings::defaults().rho;
    }
    build_sides(p, ws);
    row_kinds(p, &mut ws.kinds);
    rollout(p, &ws.u, &mut ws.x);
    initialise(p, ws, if warm_start { s.warm_floor } else { 0.0 });
    let mut status = LqpStatus::MaxIterations;
    // Set once the iterate is certified (converged or infeasible): later
    // fixed iterations then step with alpha = 0.
    let mut frozen: Option<LqpStatus> = None;
    let mut it = 0u32;
    // Norm and support of the last step's hard-side multiplier direction
    // (none yet).
    let mut last: (Real, Real) = (0.0, 0.0);
    loop {
        // Step 1: the first infeasibility test on the last step's hard-side
        // multiplier direction (its products in gx, gu, see
        // `corrector_pass`), then
        // the measures and the predictor's terms at the current iterate.
        let certified = farkas_test(p, s.eps_prim_inf, last.0, last.1, &ws.gx, &ws.gu);
        let m = current(p, ws, s);
        info.primal_residual = m.prim;
        info.dual_residual = m.dual;
        info.rho = m.mu;
        if !m.finite {
            status = LqpStatus::NonFinite;
            break;
        }
        if frozen.is_none() {
            let prim_ok = m.prim_ok;
            let dual_ok = m.dual <= s.eps_abs + s.eps_rel * m.dual_scale;
            // The gap test (its objective) only when the others pass, or
            // always under fixed iterations (constant work).
            let gap_ok = (prim_ok && dual_ok || s.fixed_iterations) && {
                let (f, penalty, _) = objective_parts(p, &ws.x, &ws.u);
                m.mu * m.pairs as Real <= s.eps_abs + s.eps_rel * libm::fabs(f + penalty)
            };
            if prim_ok && dual_ok && gap_ok {
                frozen = Some(LqpStatus::Solved);
            } else if !prim_ok
                && (certified
                    || farkas_test(
                        p,
                        s.eps_prim_inf,
                        m.hard_norm,
                        m.hard_support,
                        &ws.best_x,
                        &ws.best_u,
                    ))
            {
                frozen = Some(LqpStatus::PrimalInfeasible);
            }
        }
        if let Some(done) = frozen {
            status = done;
            if !s.fixed_iterations {
                break;
            }
        }
        if it >= s.max_iterations {
            break;
        }
        it += 1;
        info.iterations = it;
        // Step 2: predictor, on the factorisation with the weights Sigma.
        if !factor(p, REGULARISATION, &ws.rho_row, &mut ws.factor) {
            // At the first iteration (weights about 1) the Hessian is not
            // convex; later the weights of the active sides have grown
            // (Sigma = lambda / t -> inf) beyond what the pivots resolve:
            // the iterate is as accurate as this arithmetic allows, and is
            // returned (its status from the tests above).
            if it == 1 {
                status = LqpStatus::NotConvex;
            }
            break;
        }
        solve_factored_step(
            p,
            &mut ws.factor,
            &ws.gx,
            &ws.gu,
            &mut ws.best_x,
            &mut ws.best_u,
        );
        let (_, mu_aff) = predictor_pass(p, ws, m.pairs);
        let mut ratio = if m.mu > 0.0 { mu_aff / m.mu } else { 0.0 };
        if !(ratio <= 1.0) {
            ratio = 1.0;
        }
        if ratio < 0.0 {
            ratio = 0.0;
        }
        // Step 3: corrector on the same factorisation; its linear terms
        // are the predictor's plus the shift of `predictor_pass`.
        let sigma_mu = ratio * ratio * ratio * m.mu;
        for k in 0..=N {
            for j in 0..NX {
                ws.gx[k][j] += sigma_mu * ws.xt[k][j];
            }
            if k < N {
                for j in 0..NU {
                    ws.gu[k][j] += sigma_mu * ws.ut[k][j];
                }
            }
        }
        solve_factored_step(p, &mut ws.factor, &ws.gx, &ws.gu, &mut ws.xt, &mut ws.ut);
        let mut alpha = FRACTION_TO_BOUNDARY * corrector_pass(p, ws, sigma_mu, None).0;
        if frozen.is_some() || !(alpha > 0.0) {
            alpha = 0.0;
        }
        let (_, norm, support) = corrector_pass(p, ws, sigma_mu, Some(alpha));
        last = (norm, support);
        for k in 0..N {
            for j in 0..NU {
                ws.u[k][j] += alpha * ws.ut[k][j];
            }
        }
        // x from u (on the dynamics to rounding; x + alpha dx in exact
        // arithmetic).
        rollout(p, &ws.u, &mut ws.x);
    }
    // The row multipliers (the soft upper sides' lambda, stored in y, is
    // read before its row is overwritten).
    for k in 0..=N {
        ws.y[k] = stage_multipliers(p, ws, k, false);
    }
    info.status = status;
    if matches!(status, LqpStatus::NotConvex | LqpStatus::NonFinite) {
        return info;
    }
    let (f, penalty, slack) = objective_parts(p, &ws.x, &ws.u);
    info.objective = f + penalty;
    if status == LqpStatus::Solved && !info.objective.is_finite() {
        info.status = LqpStatus::NonFinite;
    }
    info.penalty = penalty;
    info.max_slack = slack;
    info
}
