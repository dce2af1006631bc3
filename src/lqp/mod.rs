//! Linear-quadratic program (LQP) solver for the QP subproblems of the MPC's
//! SQP (paper Sec. IV): ADMM in the OSQP splitting whose equality-constrained
//! step is a Riccati recursion over the horizon.
//!
//! # Problem
//!
//! With states x_k in R^[`LQP_NX`], controls u_k in R^[`LQP_NU`] and horizon
//! N = [`LQP_N`] (= `L2C_HORIZON`):
//!
//! ```text
//! minimise   sum_{k<N} [ 1/2 x_k'Q_k x_k + q_k'x_k + 1/2 u_k'R_k u_k + r_k'u_k + x_k'S_k u_k ]
//!            + 1/2 x_N'Q_N x_N + q_N'x_N
//!            + sum_{k<=N} sum_i psi_ki(c_ki'x_k + d_ki'u_k)                   (D_N = 0)
//! subject to x_0 = given,   x_{k+1} = A_k x_k + B_k u_k + c_k        (k < N)
//! ```
//!
//! with at most [`LQP_NC`] rows per stage. Row i of stage k, with value
//! v = c'x + d'u, costs
//!
//! ```text
//! psi(v) = weight_l2/2 dist(v, [soft_lo, soft_hi])^2 + weight_l1 dist(v, [lo, hi])
//! ```
//!
//! where `weight_l1 = +inf` (the default of [`LqpStage::zeroed`]) makes
//! lo <= v <= hi a hard constraint, a finite `weight_l1` makes it an exact
//! L1 penalty (slack without extra variables), and `weight_l2` adds a
//! quadratic penalty outside the second ("soft") box, which need not lie
//! inside [lo, hi]. Infinite bounds are allowed (a row with psi = 0, e.g.
//! both hard bounds infinite and no quadratic part, is no constraint), and
//! lo = hi with `weight_l1 = +inf` makes an equality row. Only hard rows can
//! make the problem infeasible. Only the symmetric parts of Q_k and R_k
//! enter.
//! Convexity requirement: every stage Hessian [[Q_k, S_k], [S_k', R_k]] PSD,
//! Q_N PSD and R_k PD (Gauss-Newton Hessians). The condensed problem in u is
//! then strongly convex, so the QP is never dual infeasible (unbounded); it
//! is either solvable with a unique minimiser or primal infeasible.
//!
//! # Algorithm ([`admm`])
//!
//! OSQP's ADMM (Stellato et al. 2020, Alg. 1) applied to the inequality rows
//! only: z_k = C_k x_k + D_k u_k, while the dynamics stay equality
//! constraints of the primal step, which therefore is an equality-constrained
//! LQ problem solved exactly by [`riccati`] (backward Riccati recursion +
//! forward rollout). Every iterate satisfies the dynamics to rounding.
//!
//! # Memory
//!
//! All data lives in the caller-owned [`LqpProblem`] (about 134 KB) and all
//! solver memory in the caller-owned [`LqpWorkspace`] (about 80 KB, of which
//! one byte per row holds the row's kind, see [`admm`]); the
//! solver allocates nothing and uses a few hundred bytes of stack per call
//! level. `size_of` is reported by the tests.

pub mod admm;
pub mod ipm;
pub mod penalty;
pub mod riccati;

use crate::config::L2C_HORIZON;
use crate::Real;

pub use admm::solve;
pub use ipm::{solve as solve_ipm, IpmSettings};
pub use penalty::RowCost;
pub use riccati::{solve_lq, RiccatiFactor};

/// Number of states n_x.
pub const LQP_NX: usize = 6;
/// Number of controls n_u.
pub const LQP_NU: usize = 2;
/// Capacity of rows per stage (the MPC uses 10 + 12 tube rows).
pub const LQP_NC: usize = crate::config::L2C_MPC_ROWS;
/// Rows 0..`LQP_NCU` of a stage may have control coefficients (a row of
/// D_k); rows from `LQP_NCU` on are state rows (d = 0). The MPC's control
/// rows (jerk, steering rate and the speed dip of a step) come first, so
/// that D_k is stored for 3 of its 22 rows (5.3 KB of the QP instead of
/// 14.8 KB).
pub const LQP_NCU: usize = 3;
/// Largest accepted `weight_l2` of a row.
pub const LQP_WEIGHT_L2_MAX: Real = 1e12;
/// Horizon N (stages 0..N-1 have (x_k, u_k), x_N is terminal).
pub const LQP_N: usize = L2C_HORIZON;

pub(crate) const NX: usize = LQP_NX;
pub(crate) const NU: usize = LQP_NU;
pub(crate) const NC: usize = LQP_NC;
pub(crate) const NCU: usize = LQP_NCU;
pub(crate) const N: usize = LQP_N;

/// Smallest accepted ADMM penalty rho (OSQP's `RHO_MIN`); adaptive rho stays
/// in [`LQP_RHO_MIN`, `LQP_RHO_MAX`].
pub const LQP_RHO_MIN: Real = 1e-6;
/// Largest accepted ADMM penalty rho (OSQP's `RHO_MAX`).
pub const LQP_RHO_MAX: Real = 1e6;
/// Factor of the penalty of equality rows (lo = hi) over rho (OSQP's
/// `RHO_EQ_OVER_RHO_INEQ`).
pub const LQP_RHO_EQ_FACTOR: Real = 1e3;

/// Outcome of [`solve`] / [`solve_lq`].
#[repr(u32)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LqpStatus {
    /// The OSQP residual test holds: primal residual <= eps_abs + eps_rel *
    /// scale and dual residual likewise (see [`LqpInfo`]).
    Solved = 0,
    /// The iteration cap was reached first. The workspace holds the best
    /// iterate among the checks (every `adaptive_rho_interval` iterations;
    /// smallest max of the two residual-to-tolerance ratios) and the last
    /// one.
    MaxIterations = 1,
    /// The dual increment delta y is an (approximate) Farkas certificate of
    /// primal infeasibility (OSQP's test, in the reduced space of the
    /// dynamics; see [`admm`]). The workspace holds the last iterate.
    PrimalInfeasible = 2,
    /// A problem value is NaN or infinite (bounds and `weight_l1` excepted),
    /// a bound is NaN, lo > hi, lo = +inf or hi = -inf (likewise for the soft
    /// box), `weight_l1` is not in [0, +inf], `weight_l2` is not in [0,
    /// [`LQP_WEIGHT_L2_MAX`]], a row count exceeds [`LQP_NC`], a
    /// setting is out of its documented range, or a warm start is not
    /// finite. Nothing is solved.
    InvalidInput = 100,
    /// A Riccati pivot R_k + sigma I + D'rho D + B'P B was not positive
    /// definite: R_k not PD, or a stage Hessian not PSD.
    NotConvex = 101,
    /// The iterates overflowed to infinity or NaN (data far out of scale).
    NonFinite = 102,
}

/// One stage k of the problem. For the terminal stage N only `q`, `q_lin`,
/// `rows`, `row_x` and the row bounds and weights are read (the rest is
/// ignored, D_N = 0). Rows from index `rows` on are ignored.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LqpStage {
    /// Q_k (n_x x n_x), PSD; only its symmetric part enters.
    pub q: [[Real; NX]; NX],
    /// q_k.
    pub q_lin: [Real; NX],
    /// R_k (n_u x n_u), PD; only its symmetric part enters.
    pub r: [[Real; NU]; NU],
    /// r_k.
    pub r_lin: [Real; NU],
    /// S_k (n_x x n_u), the cross term x_k'S_k u_k.
    pub s: [[Real; NU]; NX],
    /// A_k (n_x x n_x).
    pub a: [[Real; NX]; NX],
    /// B_k (n_x x n_u).
    pub b: [[Real; NU]; NX],
    /// c_k (affine dynamics term).
    pub c: [Real; NX],
    /// Number of inequality rows, 0..=[`LQP_NC`].
    pub rows: u32,
    /// C_k, one row per inequality.
    pub row_x: [[Real; NX]; NC],
    /// D_k: rows 0..[`LQP_NCU`] (the rows from `LQP_NCU` on have d = 0;
    /// ignored for the terminal stage). Read it through [`LqpStage::du`].
    pub row_u: [[Real; NU]; NCU],
    /// Lower bounds lo_k (may be -inf).
    pub lo: [Real; NC],
    /// Upper bounds hi_k (may be +inf).
    pub hi: [Real; NC],
    /// Lower ends of the soft boxes (may be -inf): the quadratic penalty
    /// `weight_l2`/2 dist(v, [soft_lo, soft_hi])^2 of each row.
    pub soft_lo: [Real; NC],
    /// Upper ends of the soft boxes (may be +inf).
    pub soft_hi: [Real; NC],
    /// Weight of the exact penalty `weight_l1` dist(v, [lo, hi]), in
    /// [0, +inf]; +inf (the default) makes [lo, hi] a hard constraint.
    pub weight_l1: [Real; NC],
    /// Weight of the quadratic penalty outside the soft box, in
    /// [0, [`LQP_WEIGHT_L2_MAX`]] (0 = none, the default).
    pub weight_l2: [Real; NC],
}

impl LqpStage {
    /// Row i of D_k (zero for a state row, i >= [`LQP_NCU`]).
    #[inline(always)]
    pub fn du(&self, i: usize) -> [Real; NU] {
        self.row_u.get(i).copied().unwrap_or([0.0; NU])
    }

    /// All zero, no rows; every row hard (`weight_l1` = +inf) without
    /// quadratic penalty (soft box (-inf, +inf), `weight_l2` = 0).
    pub const fn zeroed() -> LqpStage {
        LqpStage {
            q: [[0.0; NX]; NX],
            q_lin: [0.0; NX],
            r: [[0.0; NU]; NU],
            r_lin: [0.0; NU],
            s: [[0.0; NU]; NX],
            a: [[0.0; NX]; NX],
            b: [[0.0; NU]; NX],
            c: [0.0; NX],
            rows: 0,
            row_x: [[0.0; NX]; NC],
            row_u: [[0.0; NU]; NCU],
            lo: [0.0; NC],
            hi: [0.0; NC],
            soft_lo: [Real::NEG_INFINITY; NC],
            soft_hi: [Real::INFINITY; NC],
            weight_l1: [Real::INFINITY; NC],
            weight_l2: [0.0; NC],
        }
    }
}

/// The whole LQP: initial state and N + 1 stages (index N terminal).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LqpProblem {
    /// x_0.
    pub x0: [Real; NX],
    /// Stages 0..=N.
    pub stages: [LqpStage; N + 1],
}

impl LqpProblem {
    /// All zero (x_0 = 0, zero matrices, no rows): not solvable until R_k
    /// is made PD.
    pub const fn zeroed() -> LqpProblem {
        LqpProblem {
            x0: [0.0; NX],
            stages: [LqpStage::zeroed(); N + 1],
        }
    }
}

/// Solver settings (OSQP names and defaults where they exist).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LqpSettings {
    /// Iteration cap, >= 1.
    pub max_iterations: u32,
    /// Absolute tolerance eps_abs >= 0.
    pub eps_abs: Real,
    /// Relative tolerance eps_rel >= 0.
    pub eps_rel: Real,
    /// Primal infeasibility tolerance eps_pinf > 0.
    pub eps_prim_inf: Real,
    /// Initial penalty rho in [`LQP_RHO_MIN`, `LQP_RHO_MAX`] (ignored on a
    /// warm start whose workspace `rho` is in that range).
    pub rho: Real,
    /// Proximal weight sigma in [0, 1e6] (sigma = 0 is allowed because R PD
    /// makes every primal step unique).
    pub sigma: Real,
    /// Over-relaxation alpha in (0, 2).
    pub alpha: Real,
    /// Adapt rho (OSQP's rule) every `adaptive_rho_interval` iterations.
    pub adaptive_rho: bool,
    /// Iterations between rho updates, >= 1.
    pub adaptive_rho_interval: u32,
    /// Refactor only when the new rho differs by more than this factor
    /// (>= 1).
    pub adaptive_rho_tolerance: Real,
    /// Cap on rho-update refactorisations per solve.
    pub max_refactorisations: u32,
    /// Run exactly `max_iterations` iterations and every polish pass (no
    /// early exit, the costliest path of every per-iteration test: constant
    /// work, see [`admm`]); the status describes the returned iterate.
    pub fixed_iterations: bool,
    /// After `Solved`, polish on the guessed active set (see [`admm`]).
    pub polish: bool,
    /// Penalty of the polish's method of multipliers, in [1, 1e12].
    pub polish_rho: Real,
    /// Proximal weight of the polish, in [0, 1].
    pub polish_sigma: Real,
    /// Method-of-multipliers steps of the polish, 1..=100.
    pub polish_iterations: u32,
}

impl LqpSettings {
    /// OSQP-like defaults: 4000 iterations, eps 1e-3, rho 0.1, sigma 1e-6,
    /// alpha 1.6, adaptive rho every 25 iterations with tolerance 5 and at
    /// most 20 refactorisations, polish on (rho 1e6, sigma 1e-6, 5 steps).
    pub const fn defaults() -> LqpSettings {
        LqpSettings {
            max_iterations: 4000,
            eps_abs: 1e-3,
            eps_rel: 1e-3,
            eps_prim_inf: 1e-5,
            rho: 0.1,
            sigma: 1e-6,
            alpha: 1.6,
            adaptive_rho: true,
            adaptive_rho_interval: 25,
            adaptive_rho_tolerance: 5.0,
            max_refactorisations: 20,
            fixed_iterations: false,
            polish: true,
            polish_rho: 1e6,
            polish_sigma: 1e-6,
            polish_iterations: 5,
        }
    }

    /// True when every field is in its documented range (false for NaN).
    pub fn is_valid(&self) -> bool {
        self.max_iterations >= 1
            && within(self.eps_abs, 0.0, 1e10)
            && within(self.eps_rel, 0.0, 1e10)
            && within(self.eps_prim_inf, 1e-300, 1e10)
            && within(self.rho, LQP_RHO_MIN, LQP_RHO_MAX)
            && within(self.sigma, 0.0, 1e6)
            && self.alpha > 0.0
            && self.alpha < 2.0
            && self.adaptive_rho_interval >= 1
            && within(self.adaptive_rho_tolerance, 1.0, 1e10)
            && within(self.polish_rho, 1.0, 1e12)
            && within(self.polish_sigma, 0.0, 1.0)
            && self.polish_iterations >= 1
            && self.polish_iterations <= 100
    }
}

impl Default for LqpSettings {
    fn default() -> LqpSettings {
        LqpSettings::defaults()
    }
}

/// Statistics of a solve.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LqpInfo {
    /// Outcome.
    pub status: LqpStatus,
    /// ADMM iterations run.
    pub iterations: u32,
    /// Refactorisations after a rho change (the initial factorisation and
    /// the polish's are not counted).
    pub refactorisations: u32,
    /// Primal residual max_{k,i} |C_k x_k + D_k u_k - z_k| over constrained
    /// rows at the returned iterate.
    pub primal_residual: Real,
    /// Dual residual: max norm of the reduced gradient of the Lagrangian
    /// with respect to u (x-stationarity holds by the choice of the dynamics
    /// costates; see [`admm`]).
    pub dual_residual: Real,
    /// Penalised objective f + sum psi (see [`penalised_objective`]) at the
    /// returned (x, u), evaluated at the row values C x + D u.
    pub objective: Real,
    /// The penalty part sum psi of `objective` (hard constraints excluded).
    pub penalty: Real,
    /// Largest dist(C x + D u, [lo, hi]) over rows with finite `weight_l1`
    /// (the L1 slack used; 0 when there are none).
    pub max_slack: Real,
    /// rho at the end of the ADMM iterations.
    pub rho: Real,
    /// True when the polished solution was accepted.
    pub polished: bool,
}

impl LqpInfo {
    /// Nothing done yet, with `status`.
    pub const fn new(status: LqpStatus) -> LqpInfo {
        LqpInfo {
            status,
            iterations: 0,
            refactorisations: 0,
            primal_residual: Real::NAN,
            dual_residual: Real::NAN,
            objective: Real::NAN,
            penalty: Real::NAN,
            max_slack: Real::NAN,
            rho: Real::NAN,
            polished: false,
        }
    }
}

/// All solver memory. The public arrays are the iterate: on a warm start
/// [`solve`] reads `u`, `y` and `rho` (x is rolled out from u so that the
/// dynamics hold exactly, and z = Pi(C x + D u) for hard rows, C x + D u
/// for penalised ones); after a solve they hold the solution (y: the row
/// multipliers, an element of the subdifferential of psi at z: negative at
/// an active lower bound, positive at an active upper bound, |y| <=
/// `weight_l1` plus the quadratic part's slope on penalised rows).
#[derive(Clone, Debug)]
pub struct LqpWorkspace {
    /// States x_0..x_N.
    pub x: [[Real; NX]; N + 1],
    /// Controls u_0..u_{N-1}.
    pub u: [[Real; NU]; N],
    /// Split variables z_k (rows from `rows` on unused).
    pub z: [[Real; NC]; N + 1],
    /// Inequality multipliers y_k.
    pub y: [[Real; NC]; N + 1],
    /// Penalty rho at the end of the last solve.
    pub rho: Real,
    pub(crate) factor: RiccatiFactor,
    pub(crate) rho_row: [[Real; NC]; N + 1],
    pub(crate) gx: [[Real; NX]; N + 1],
    pub(crate) gu: [[Real; NU]; N],
    pub(crate) xt: [[Real; NX]; N + 1],
    pub(crate) ut: [[Real; NU]; N],
    pub(crate) dy: [[Real; NC]; N + 1],
    pub(crate) side: [[i8; NC]; N + 1],
    /// Row kinds (prox shape and sparsity class, see [`admm`]), set once
    /// per solve.
    pub(crate) kinds: admm::RowKinds,
    pub(crate) rv: [[Real; NC]; N + 1],
    pub(crate) yp: [[Real; NC]; N + 1],
    pub(crate) best_x: [[Real; NX]; N + 1],
    pub(crate) best_u: [[Real; NU]; N],
    pub(crate) best_y: [[Real; NC]; N + 1],
}

impl LqpWorkspace {
    /// Zero iterate, rho = NaN (a warm start then uses `settings.rho`).
    pub const fn new() -> LqpWorkspace {
        LqpWorkspace {
            x: [[0.0; NX]; N + 1],
            u: [[0.0; NU]; N],
            z: [[0.0; NC]; N + 1],
            y: [[0.0; NC]; N + 1],
            rho: Real::NAN,
            factor: RiccatiFactor::zeroed(),
            rho_row: [[0.0; NC]; N + 1],
            gx: [[0.0; NX]; N + 1],
            gu: [[0.0; NU]; N],
            xt: [[0.0; NX]; N + 1],
            ut: [[0.0; NU]; N],
            dy: [[0.0; NC]; N + 1],
            side: [[0; NC]; N + 1],
            kinds: [[0; NC]; N + 1],
            rv: [[0.0; NC]; N + 1],
            yp: [[0.0; NC]; N + 1],
            best_x: [[0.0; NX]; N + 1],
            best_u: [[0.0; NU]; N],
            best_y: [[0.0; NC]; N + 1],
        }
    }
}

impl Default for LqpWorkspace {
    fn default() -> LqpWorkspace {
        LqpWorkspace::new()
    }
}

/// `lo <= x <= hi`, false for NaN.
pub(crate) fn within(x: Real, lo: Real, hi: Real) -> bool {
    x >= lo && x <= hi
}

/// Projection of v onto [lo, hi] (lo <= hi validated; no `f64::clamp`,
/// which panics on bad bounds).
#[inline(always)]
pub(crate) fn project(v: Real, lo: Real, hi: Real) -> Real {
    if v < lo {
        lo
    } else if v > hi {
        hi
    } else {
        v
    }
}

fn all_finite<const R: usize, const C: usize>(m: &[[Real; C]; R]) -> bool {
    m.iter().all(|row| row.iter().all(|v| v.is_finite()))
}

/// Checks the documented input ranges (see [`LqpStatus::InvalidInput`]).
pub(crate) fn valid_problem(p: &LqpProblem) -> bool {
    if !p.x0.iter().all(|v| v.is_finite()) {
        return false;
    }
    for (k, st) in p.stages.iter().enumerate() {
        let rows = st.rows as usize;
        if rows > NC
            || !all_finite(&st.q)
            || !st.q_lin.iter().all(|v| v.is_finite())
            || !all_finite(&st.row_x)
        {
            return false;
        }
        if k < N
            && !(all_finite(&st.r)
                && st.r_lin.iter().all(|v| v.is_finite())
                && all_finite(&st.s)
                && all_finite(&st.a)
                && all_finite(&st.b)
                && st.c.iter().all(|v| v.is_finite())
                && all_finite(&st.row_u))
        {
            return false;
        }
        for i in 0..NC {
            if i >= rows {
                break;
            }
            // Rejects NaN, lo > hi, lo = +inf, hi = -inf, bad weights.
            if !RowCost::of(st, i).is_valid() {
                return false;
            }
        }
    }
    true
}

/// The penalised objective of the module documentation at (x, u): f +
/// sum psi(C x + D u), where hard rows contribute only their quadratic part
/// (their violation is a residual, not a cost).
pub fn penalised_objective(p: &LqpProblem, x: &[[Real; NX]; N + 1], u: &[[Real; NU]; N]) -> Real {
    let (f, penalty, _) = objective_parts(p, x, u);
    f + penalty
}

/// (f, sum psi, max L1 slack) at (x, u): see [`LqpInfo`].
pub(crate) fn objective_parts(
    p: &LqpProblem,
    x: &[[Real; NX]; N + 1],
    u: &[[Real; NU]; N],
) -> (Real, Real, Real) {
    let mut penalty = 0.0;
    let mut slack: Real = 0.0;
    for (k, st) in p.stages.iter().enumerate() {
        let rows = st.rows as usize;
        let xk = &x[k.min(N)];
        for i in 0..NC {
            if i >= rows {
                break;
            }
            let c = RowCost::of(st, i);
            if c.is_free() {
                continue;
            }
            let mut v = 0.0;
            for j in 0..NX {
                v += st.row_x[i][j] * xk[j];
            }
            if let Some(uk) = u.get(k) {
                let du = st.du(i);
                for j in 0..NU {
                    v += du[j] * uk[j];
                }
            }
            penalty += c.penalty(v);
            if !c.is_hard() {
                let d = c.slack(v);
                if d > slack {
                    slack = d;
                }
            }
        }
    }
    (objective(p, x, u), penalty, slack)
}

/// The quadratic objective f of the module documentation at (x, u),
/// without the row costs psi (see [`penalised_objective`]).
pub fn objective(p: &LqpProblem, x: &[[Real; NX]; N + 1], u: &[[Real; NU]; N]) -> Real {
    let mut f = 0.0;
    for k in 0..=N {
        let st = &p.stages[k];
        let xk = &x[k];
        for i in 0..NX {
            let mut qx = 0.0;
            for j in 0..NX {
                qx += st.q[i][j] * xk[j];
            }
            f += xk[i] * (0.5 * qx + st.q_lin[i]);
        }
        if k < N {
            let uk = &u[k];
            for i in 0..NU {
                let mut ru = 0.0;
                for j in 0..NU {
                    ru += st.r[i][j] * uk[j];
                }
                f += uk[i] * (0.5 * ru + st.r_lin[i]);
            }
            for i in 0..NX {
                for j in 0..NU {
                    f += xk[i] * st.s[i][j] * uk[j];
                }
            }
        }
    }
    f
}
