//! OSQP's ADMM on the inequality rows, with the Riccati primal step.
//!
//! # Iteration
//!
//! Per row i of stage k a penalty rho_i: 0 for a row whose cost psi is
//! zero (no constraint), `LQP_RHO_EQ_FACTOR` rho for a hard row with
//! lo = hi, rho otherwise. With (x, u) the current iterate (always satisfying the
//! dynamics), one iteration is (Stellato et al. 2020, Alg. 1):
//!
//! 1. (x~, u~) = argmin f + sigma/2 |(x, u) - (x, u)^j|^2 +
//!    sum_i rho_i/2 (c_i'x + d_i'u - z_i + y_i/rho_i)^2 subject to the
//!    dynamics: the Riccati problem of [`super::riccati`] with linear terms
//!    gx = q - sigma x^j + C'(y - rho z), gu = r - sigma u^j + D'(y - rho z)
//!    (the factorisation is reused until rho changes); z~ = C x~ + D u~.
//! 2. v = alpha z~ + (1 - alpha) z^j, z^{j+1} = prox(v + y/rho) =
//!    argmin_z psi(z) + rho/2 (z - v - y/rho)^2 (the projection onto lo..hi
//!    for a plain hard row; in general the closed form of [`super::penalty`]),
//!    y^{j+1} = y^j + rho (v - z^{j+1}) (so y^{j+1} is in the
//!    subdifferential of psi at z^{j+1}, |y| <= `weight_l1` on an L1 row
//!    without quadratic part), (x, u)^{j+1} = alpha (x~, u~) +
//!    (1 - alpha) (x, u)^j (an affine combination of dynamics-feasible
//!    trajectories stays feasible).
//!
//! Steps 2 and the linear terms of the next step 1 share one pass over the
//! rows: right after row i's z- and y-update, w_i = y_i - rho_i z_i enters
//! C'w and D'w (same operations in the same order as a separate pass, so
//! the same values). The terms are recomputed by a separate pass only
//! after a rho change or a polish. Delta y (for the infeasibility test) is
//! stored only at the iterations that run the test.
//!
//! # Row kinds
//!
//! Once per solve every row gets a kind byte: its prox shape (free: no
//! constraint, z = row value, y = 0; hard without quadratic part: the
//! projection; hard with quadratic part; exact-penalty box without
//! quadratic part; the upper or lower tube shape of [`super::penalty`];
//! any other penalised row: the breakpoint scan), so that the z-update
//! branches once instead of re-deriving the shape from the bounds and
//! weights, and its sparsity class: c_i and d_i dense, all zero, a single
//! nonzero entry of c_i or of d_i, or d_i = 0 with the nonzeros of c_i in
//! its first m entries (m = 2..=n_x; most MPC rows: box limits on one
//! state or control, tube and bumper rows on (s, n, omega)). The row value
//! c_i'x + d_i'u and the updates g += c_i w, h += d_i w then read only the
//! entries that can be nonzero; the skipped products are zero, so for
//! finite iterates the values are those of the dense products, up to the
//! sign of an exact zero. In the ADMM iteration the class selects one of
//! a few copies of the row update, specialised at compile time (one
//! dispatch per row, no loop over zero entries).
//!
//! # Residuals and termination
//!
//! Primal: r_p = max |C x + D u - z| over constrained rows, scale
//! max(|C x + D u|, |z|). Dual: the dynamics multipliers are eliminated by
//! the costate recursions lambda_N = grad_{x_N}, lambda_k = grad_{x_k} +
//! A_k'lambda_{k+1} (which make every x-gradient of the Lagrangian zero),
//! leaving the reduced u-gradient g_k = grad_{u_k} + B_k'lambda_{k+1}. It is
//! computed separately for f (g^f) and for y'(C x + D u) (g^y): r_d =
//! max |g^f + g^y|, scale max(|g^f|, |g^y|). Solved when r_p <= eps_abs +
//! eps_rel scale_p and r_d <= eps_abs + eps_rel scale_d.
//!
//! Schedule (OSQP's `check_termination` idea, without changing the
//! outcome): the primal residual comes for free with the z-update (the row
//! values of the averaged iterate are averaged like (x, u)); the full
//! residuals (one costate pass, row values recomputed exactly) are computed
//! only when that primal test passes or at a check (every
//! `adaptive_rho_interval` iterations and at the cap). Infeasibility, the
//! best-iterate store (for `MaxIterations`) and rho updates happen at the
//! checks.
//!
//! Primal infeasibility (OSQP's test in the reduced space): delta y =
//! y^{j+1} - y^j on the hard rows (penalised rows are always satisfiable:
//! their components are zero), with its components of sign incompatible
//! with an infinite bound zeroed, is a certificate when its reduced gradient
//! (costates of C'delta y as above) is below eps_pinf |delta y| and
//! hi'delta y+ + lo'delta y- - delta y'C psi < -eps_pinf |delta y|, where psi is
//! the free response (u = 0) of the dynamics; delta y'C psi = lambda_0'x_0 +
//! sum_k lambda_{k+1}'c_k by the same costates.
//!
//! Adaptive rho (OSQP): every `adaptive_rho_interval` iterations,
//! rho_new = rho sqrt((r_p / scale_p) / (r_d / scale_d)) limited to
//! [`LQP_RHO_MIN`, `LQP_RHO_MAX`]; refactor when it differs from rho by more
//! than `adaptive_rho_tolerance`, at most `max_refactorisations` times.
//!
//! # Polish
//!
//! After `Solved`, each row is put on a piece of its psi from the ADMM (z,
//! y) (see `classify`): on an open segment between breakpoints, where psi
//! is a v^2/2 + b v (a in {0, w2}: fixed multiplier a v + b, adding
//! curvature a c c' and the linear term b c to the problem), or on a kink
//! t (lo or hi: an active equality row v = t whose multiplier is to be
//! found; every equality row and every active hard bound is one). The
//! equality-constrained problem min f + sum_segments (a v^2/2 + b v) s.t.
//! dynamics, v_A = t_A is solved by the method of multipliers with the
//! Riccati step (penalty `polish_rho` on the kink rows, a on the segment
//! rows, proximal `polish_sigma`, centre updated each step:
//! `polish_iterations` steps, converging linearly with a factor of about
//! 1 / (1 + polish_rho * s_min)). Rows whose multiplier then lies outside
//! the subdifferential [psi'_-(t), psi'_+(t)] (beyond the dual tolerance)
//! move to the adjacent segment, rows whose value left their segment
//! (beyond 1/100 of the primal tolerance) move onto the kink or segment they
//! crossed, and the polish is repeated (at most `POLISH_PASSES` = 4 passes,
//! one factorisation each). The result is accepted only when no row
//! changes state and both residuals are no larger than ADMM's.
//!
//! Early polish: at a check from iteration `adaptive_rho_interval` on, when
//! the residuals are within `POLISH_EARLY_SCORE` of their tolerances, the
//! polish is tried on the current iterate (again each time the iteration
//! count has doubled); when the polished point passes the convergence test
//! itself the solve ends `Solved` there, otherwise ADMM goes on (its
//! factorisation restored). At the cap, a polished point that passes the
//! test turns `MaxIterations` into `Solved` (a single pass there,
//! `CAP_POLISH_PASSES`).
//!
//! # Fixed iterations
//!
//! With `fixed_iterations` every loop runs to its cap and every
//! per-iteration test takes its costliest path, so the work does not depend
//! on the data (beyond O(1) branches of the prox and projection): exactly
//! `max_iterations` iterations with the full residuals at each, the
//! infeasibility test and the best-iterate store at every check, an early
//! polish at every slot of its schedule whatever the residuals (ADMM then
//! goes on from its result), and `POLISH_PASSES` polish passes at the end
//! whatever the status (a pass that finds its row states consistent is repeated,
//! its method-of-multipliers iteration continuing, and only the last pass
//! may accept).

use super::penalty::{prox_l1, prox_nested, prox_quadratic, RowCost};
use super::riccati::{factor, rollout, solve_factored};
use super::{
    objective_parts, project, valid_problem, LqpInfo, LqpProblem, LqpSettings, LqpStage, LqpStatus,
    LqpWorkspace, LQP_RHO_EQ_FACTOR, LQP_RHO_MAX, LQP_RHO_MIN, N, NC, NU, NX,
};
use crate::Real;

/// Polish passes: after each, rows whose state is inconsistent change it
/// and the polish is repeated.
const POLISH_PASSES: u32 = 4;

/// Polish passes at the iteration cap: one (the cap's iterate is rough;
/// when its guessed active set is wrong, further passes rarely repair it
/// and each costs a factorisation).
const CAP_POLISH_PASSES: u32 = 1;

/// The first early polish is tried after this many rho-update intervals,
/// the next ones each time the iteration count has doubled.
const POLISH_EARLY_FACTOR: u32 = 1;

/// A polished row leaves its segment when its value is beyond it by more
/// than this fraction of the primal tolerance.
const POLISH_SEGMENT_TOLERANCE: Real = 1e-2;

/// An early polish is tried only when the residuals are within this factor
/// of their tolerances (the guessed active set is unreliable before).
const POLISH_EARLY_SCORE: Real = 100.0;

/// Added to residual ratios' denominators (OSQP's `DIVISION_TOL`).
const DIVISION_TOL: Real = 1e-30;

/// Residuals of one iterate (module documentation).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Residuals {
    pub(crate) prim: Real,
    pub(crate) prim_scale: Real,
    pub(crate) dual: Real,
    pub(crate) dual_scale: Real,
    /// False when anything computed was NaN or infinite.
    pub(crate) finite: bool,
}

impl Residuals {
    fn eps_prim(&self, s: &LqpSettings) -> Real {
        s.eps_abs + s.eps_rel * self.prim_scale
    }
    fn eps_dual(&self, s: &LqpSettings) -> Real {
        s.eps_abs + s.eps_rel * self.dual_scale
    }
    fn converged(&self, s: &LqpSettings) -> bool {
        self.prim <= self.eps_prim(s) && self.dual <= self.eps_dual(s)
    }
    /// max(r_p / eps_p, r_d / eps_d): below 1 means converged.
    fn score(&self, s: &LqpSettings) -> Real {
        let a = self.prim / (self.eps_prim(s) + DIVISION_TOL);
        let b = self.dual / (self.eps_dual(s) + DIVISION_TOL);
        if a > b {
            a
        } else {
            b
        }
    }
}

#[inline(always)]
fn max(a: Real, b: Real) -> Real {
    if b > a {
        b
    } else {
        a
    }
}

/// Row kinds of a problem, one byte per row (module documentation, "Row
/// kinds"): the prox shape in the low bits (`PROX_*`), the sparsity class
/// shifted by `CLASS_SHIFT` (`CLASS_*`).
pub(crate) type RowKinds = [[u8; NC]; N + 1];

/// Prox shape: psi = 0 (rho_i = 0; z = row value, y = 0).
const PROX_FREE: u8 = 0;
/// Prox shape: hard row without quadratic part (the projection onto
/// [lo, hi]).
const PROX_PROJECT: u8 = 1;
/// Prox shape: hard row with quadratic part.
const PROX_HARD_QUADRATIC: u8 = 2;
/// Prox shape: exact-penalty box without quadratic part
/// (`penalty::prox_l1`).
const PROX_L1: u8 = 3;
/// Prox shape: upper soft box nested in an upper L1 box
/// (`penalty::prox_nested`).
const PROX_NESTED_UPPER: u8 = 4;
/// Prox shape: the mirror image of `PROX_NESTED_UPPER`.
const PROX_NESTED_LOWER: u8 = 5;
/// Prox shape: any other penalised row (the breakpoint scan).
const PROX_GENERAL: u8 = 6;
/// Mask of the prox shape in a kind byte.
const PROX_MASK: u8 = 7;
/// The sparsity class is stored above the prox shape.
pub(crate) const CLASS_SHIFT: u32 = 3;
/// Sparsity class: c_i and d_i both read in full.
const CLASS_DENSE: u8 = 0;
/// Sparsity class: c_i = 0 and d_i = 0 (the row value is 0).
const CLASS_ZERO: u8 = 1;
/// Sparsity class: only entry j of c_i is nonzero: `CLASS_X0 + j`.
const CLASS_X0: u8 = 2;
const CLASS_X1: u8 = 3;
const CLASS_X2: u8 = 4;
const CLASS_X3: u8 = 5;
const CLASS_X4: u8 = 6;
const CLASS_X5: u8 = 7;
/// Sparsity class: only entry a of d_i is nonzero: `CLASS_U0 + a`.
const CLASS_U0: u8 = 8;
const CLASS_U1: u8 = 9;
/// Sparsity class: d_i = 0 (or the terminal stage) and c_i zero from entry
/// m on, 2 <= m <= n_x: `CLASS_PREFIX2 + m - 2` (the first m entries read;
/// m = n_x reads all of c_i).
const CLASS_PREFIX2: u8 = 10;
const CLASS_PREFIX3: u8 = 11;
const CLASS_PREFIX4: u8 = 12;
const CLASS_PREFIX5: u8 = 13;
const CLASS_PREFIX6: u8 = 14;
const _: () = assert!(NX == 6 && NU == 2 && (CLASS_PREFIX6 as u32) < (1 << (8 - CLASS_SHIFT)));

/// The prox shape of a row cost (module documentation, "Row kinds"),
/// following the case order of [`RowCost::prox`].
fn prox_shape(c: &RowCost) -> u8 {
    if c.is_free() {
        PROX_FREE
    } else if c.is_hard() {
        if !c.has_quadratic() {
            PROX_PROJECT
        } else {
            PROX_HARD_QUADRATIC
        }
    } else if c.weight_l2 == 0.0 {
        PROX_L1
    } else if c.is_upper_nested() {
        PROX_NESTED_UPPER
    } else if c.is_lower_nested() {
        PROX_NESTED_LOWER
    } else {
        PROX_GENERAL
    }
}

/// The sparsity class of a row with coefficients c (C_k row) and d (D_k
/// row; all zero for the terminal stage).
fn sparsity_class(c: &[Real; NX], d: &[Real; NU]) -> u8 {
    let nx = c.iter().filter(|v| **v != 0.0).count();
    let nu = d.iter().filter(|v| **v != 0.0).count();
    let first = |row: &[Real]| row.iter().position(|v| *v != 0.0).unwrap_or(0) as u8;
    // Length of the prefix of c holding its nonzeros (>= 2 here).
    let prefix = c.iter().rposition(|v| *v != 0.0).unwrap_or(0) as u8 + 1;
    match (nx, nu) {
        (0, 0) => CLASS_ZERO,
        (1, 0) => CLASS_X0 + first(c),
        (0, 1) => CLASS_U0 + first(d),
        (_, 0) => CLASS_PREFIX2 + prefix - 2,
        _ => CLASS_DENSE,
    }
}

/// Classifies every row of `p` (once per solve; module documentation).
/// Rows from `rows` on get `PROX_FREE` and `CLASS_ZERO`.
pub(crate) fn row_kinds(p: &LqpProblem, kinds: &mut RowKinds) {
    for k in 0..=N {
        let st = &p.stages[k];
        let rows = st.rows as usize;
        for i in 0..NC {
            kinds[k][i] = if i >= rows {
                PROX_FREE | CLASS_ZERO << CLASS_SHIFT
            } else {
                let d = if k < N { st.du(i) } else { [0.0; NU] };
                prox_shape(&RowCost::of(st, i)) | sparsity_class(&st.row_x[i], &d) << CLASS_SHIFT
            };
        }
    }
}

/// c'x + d'u for a row of sparsity class `class` (zero coefficients
/// skipped, the others summed in the dense order, so the value is the dense
/// one for finite (x, u)).
#[inline(always)]
fn sparse_dot(class: u8, c: &[Real; NX], d: &[Real; NU], x: &[Real; NX], u: &[Real; NU]) -> Real {
    /// c'x over the first M entries.
    #[inline(always)]
    fn prefix<const M: usize>(c: &[Real; NX], x: &[Real; NX]) -> Real {
        let mut v = 0.0;
        for j in 0..M.min(NX) {
            v += c[j] * x[j];
        }
        v
    }
    // One flat match (a jump table): constant indices only.
    match class {
        CLASS_DENSE => {
            let mut v = prefix::<NX>(c, x);
            for j in 0..NU {
                v += d[j] * u[j];
            }
            v
        }
        CLASS_X0 => 0.0 + c[0] * x[0],
        CLASS_X1 => 0.0 + c[1] * x[1],
        CLASS_X2 => 0.0 + c[2] * x[2],
        CLASS_X3 => 0.0 + c[3] * x[3],
        CLASS_X4 => 0.0 + c[4] * x[4],
        CLASS_X5 => 0.0 + c[5] * x[5],
        CLASS_U0 => 0.0 + d[0] * u[0],
        CLASS_U1 => 0.0 + d[1] * u[1],
        CLASS_PREFIX2 => prefix::<2>(c, x),
        CLASS_PREFIX3 => prefix::<3>(c, x),
        CLASS_PREFIX4 => prefix::<4>(c, x),
        CLASS_PREFIX5 => prefix::<5>(c, x),
        CLASS_PREFIX6 => prefix::<NX>(c, x),
        _ => 0.0,
    }
}

/// g += c w and h += d w for a row of sparsity class `class` (zero
/// coefficients skipped).
#[inline(always)]
pub(crate) fn sparse_add(
    class: u8,
    c: &[Real; NX],
    d: &[Real; NU],
    w: Real,
    g: &mut [Real; NX],
    h: &mut [Real; NU],
) {
    /// g += c w over the first M entries.
    #[inline(always)]
    fn prefix<const M: usize>(c: &[Real; NX], w: Real, g: &mut [Real; NX]) {
        for j in 0..M.min(NX) {
            g[j] += c[j] * w;
        }
    }
    match class {
        CLASS_DENSE => {
            prefix::<NX>(c, w, g);
            for j in 0..NU {
                h[j] += d[j] * w;
            }
        }
        CLASS_X0 => g[0] += c[0] * w,
        CLASS_X1 => g[1] += c[1] * w,
        CLASS_X2 => g[2] += c[2] * w,
        CLASS_X3 => g[3] += c[3] * w,
        CLASS_X4 => g[4] += c[4] * w,
        CLASS_X5 => g[5] += c[5] * w,
        CLASS_U0 => h[0] += d[0] * w,
        CLASS_U1 => h[1] += d[1] * w,
        CLASS_PREFIX2 => prefix::<2>(c, w, g),
        CLASS_PREFIX3 => prefix::<3>(c, w, g),
        CLASS_PREFIX4 => prefix::<4>(c, w, g),
        CLASS_PREFIX5 => prefix::<5>(c, w, g),
        CLASS_PREFIX6 => prefix::<NX>(c, w, g),
        _ => {}
    }
}

/// The controls of stage k, zero for the terminal stage (D_N = 0; never
/// read there, its rows being of a class without d: `CLASS_ZERO`, `CLASS_PREFIX*` or
/// `CLASS_X0 + j`).
pub(crate) const NO_CONTROLS: [Real; NU] = [0.0; NU];

/// Value of row i of stage k at (x, u) (D_N = 0).
#[inline(always)]
pub(crate) fn row_value(
    p: &LqpProblem,
    kinds: &RowKinds,
    k: usize,
    i: usize,
    x: &[Real; NX],
    u: Option<&[Real; NU]>,
) -> Real {
    let st = &p.stages[k.min(N)];
    let i = i.min(NC - 1);
    let class = kinds[k.min(N)][i] >> CLASS_SHIFT;
    sparse_dot(class, &st.row_x[i], &st.du(i), x, u.unwrap_or(&NO_CONTROLS))
}

/// Per-row penalties for rho (module documentation).
fn set_rho_rows(p: &LqpProblem, rho: Real, rho_row: &mut [[Real; NC]; N + 1]) {
    for k in 0..=N {
        let st = &p.stages[k];
        let rows = st.rows as usize;
        for i in 0..NC {
            let c = RowCost::of(st, i);
            rho_row[k][i] = if i >= rows || c.is_free() {
                0.0
            } else if c.is_hard() && c.lo == c.hi {
                LQP_RHO_EQ_FACTOR * rho
            } else {
                rho
            };
        }
    }
}

/// Costate pass of y'(C x + D u) (module documentation): the largest
/// |reduced u-gradient| and delta y'C psi = lambda_0'x_0 + sum lambda_{k+1}'c_k.
fn constraint_costates(p: &LqpProblem, kinds: &RowKinds, y: &[[Real; NC]; N + 1]) -> (Real, Real) {
    let mut lam = [0.0; NX];
    add_ct_y(p, kinds, N, &y[N], &mut lam);
    let mut gmax: Real = 0.0;
    let mut shift = 0.0;
    for k in (0..N).rev() {
        let st = &p.stages[k];
        let mut g = [0.0; NU];
        add_dt_y(p, kinds, k, &y[k], &mut g);
        for a in 0..NU {
            for t in 0..NX {
                g[a] += st.b[t][a] * lam[t];
            }
            gmax = max(gmax, libm::fabs(g[a]));
        }
        for t in 0..NX {
            shift += lam[t] * st.c[t];
        }
        lam = at_mul(p, k, &lam);
        add_ct_y(p, kinds, k, &y[k], &mut lam);
    }
    for t in 0..NX {
        shift += lam[t] * p.x0[t];
    }
    (gmax, shift)
}

/// A_k' v.
#[inline(always)]
pub(crate) fn at_mul(p: &LqpProblem, k: usize, v: &[Real; NX]) -> [Real; NX] {
    let st = &p.stages[k.min(N)];
    let mut out = [0.0; NX];
    for t in 0..NX {
        for i in 0..NX {
            out[i] += st.a[t][i] * v[t];
        }
    }
    out
}

/// out += C_k' y_k (zero coefficients skipped).
#[inline(always)]
pub(crate) fn add_ct_y(
    p: &LqpProblem,
    kinds: &RowKinds,
    k: usize,
    y: &[Real; NC],
    out: &mut [Real; NX],
) {
    let st = &p.stages[k.min(N)];
    let kinds = &kinds[k.min(N)];
    let rows = st.rows as usize;
    let mut unused = [0.0; NU];
    for i in 0..NC {
        if i >= rows {
            break;
        }
        let class = kinds[i] >> CLASS_SHIFT;
        if class == CLASS_DENSE {
            // Only the C part here (add_dt_y adds the D part).
            for j in 0..NX {
                out[j] += st.row_x[i][j] * y[i];
            }
        } else if !(class == CLASS_U0 || class == CLASS_U1) {
            sparse_add(class, &st.row_x[i], &NO_CONTROLS, y[i], out, &mut unused);
        }
    }
}

/// out += D_k' y_k (zero coefficients skipped; k < N).
#[inline(always)]
pub(crate) fn add_dt_y(
    p: &LqpProblem,
    kinds: &RowKinds,
    k: usize,
    y: &[Real; NC],
    out: &mut [Real; NU],
) {
    let st = &p.stages[k.min(N)];
    let kinds = &kinds[k.min(N)];
    let rows = st.rows as usize;
    for i in 0..NC {
        if i >= rows {
            break;
        }
        let class = kinds[i] >> CLASS_SHIFT;
        if class == CLASS_DENSE {
            for j in 0..NU {
                out[j] += st.du(i)[j] * y[i];
            }
        } else if class == CLASS_U0 || class == CLASS_U1 {
            let mut unused = [0.0; NX];
            sparse_add(class, &[0.0; NX], &st.du(i), y[i], &mut unused, out);
        }
    }
}

/// Residuals of the module documentation at (x, u, z, y).
pub(crate) fn residuals(
    p: &LqpProblem,
    kinds: &RowKinds,
    x: &[[Real; NX]; N + 1],
    u: &[[Real; NU]; N],
    z: &[[Real; NC]; N + 1],
    y: &[[Real; NC]; N + 1],
) -> Residuals {
    let mut prim: Real = 0.0;
    let mut prim_scale: Real = 0.0;
    let mut sum = 0.0;
    for k in 0..=N {
        let rows = p.stages[k].rows as usize;
        let uk = if k < N { Some(&u[k]) } else { None };
        for i in 0..NC {
            if i >= rows {
                break;
            }
            if kinds[k][i] & PROX_MASK == PROX_FREE {
                continue;
            }
            let v = row_value(p, kinds, k, i, &x[k], uk);
            let zi = z[k][i];
            prim = max(prim, libm::fabs(v - zi));
            prim_scale = max(prim_scale, max(libm::fabs(v), libm::fabs(zi)));
            sum += libm::fabs(v) + libm::fabs(y[k][i]);
        }
        // The sparse row values skip zero coefficients, so an overflowed
        // state or control is caught here.
        for v in x[k] {
            sum += libm::fabs(v);
        }
        if let Some(uk) = uk {
            for v in uk {
                sum += libm::fabs(*v);
            }
        }
    }
    // Costates of f (lf) and of y'(C x + D u) (ly).
    let mut lf = grad_x(p, N, &x[N], None);
    let mut ly = [0.0; NX];
    add_ct_y(p, kinds, N, &y[N], &mut ly);
    let mut dual: Real = 0.0;
    let mut dual_scale: Real = 0.0;
    for k in (0..N).rev() {
        let st = &p.stages[k];
        let xk = &x[k];
        let uk = &u[k];
        let mut gf = st.r_lin;
        let mut gy = [0.0; NU];
        add_dt_y(p, kinds, k, &y[k], &mut gy);
        for a in 0..NU {
            for j in 0..NU {
                gf[a] += 0.5 * (st.r[a][j] + st.r[j][a]) * uk[j];
            }
            for t in 0..NX {
                gf[a] += st.s[t][a] * xk[t] + st.b[t][a] * lf[t];
                gy[a] += st.b[t][a] * ly[t];
            }
            dual = max(dual, libm::fabs(gf[a] + gy[a]));
            dual_scale = max(dual_scale, max(libm::fabs(gf[a]), libm::fabs(gy[a])));
            sum += libm::fabs(gf[a]) + libm::fabs(gy[a]);
        }
        let mut nf = at_mul(p, k, &lf);
        let g = grad_x(p, k, xk, Some(uk));
        for t in 0..NX {
            nf[t] += g[t];
        }
        lf = nf;
        ly = at_mul(p, k, &ly);
        add_ct_y(p, kinds, k, &y[k], &mut ly);
    }
    Residuals {
        prim,
        prim_scale,
        dual,
        dual_scale,
        finite: sum.is_finite() && prim.is_finite() && dual.is_finite(),
    }
}

/// grad_{x_k} f = sym(Q_k) x_k + q_k (+ S_k u_k).
pub(crate) fn grad_x(
    p: &LqpProblem,
    k: usize,
    x: &[Real; NX],
    u: Option<&[Real; NU]>,
) -> [Real; NX] {
    let st = &p.stages[k.min(N)];
    let mut g = st.q_lin;
    for i in 0..NX {
        for j in 0..NX {
            g[i] += 0.5 * (st.q[i][j] + st.q[j][i]) * x[j];
        }
        if let Some(u) = u {
            for a in 0..NU {
                g[i] += st.s[i][a] * u[a];
            }
        }
    }
    g
}

/// Linear terms of the ADMM / polish primal step: gx = q - sigma x^j +
/// C'(y - rho z), gu = r - sigma u^j + D'(y - rho z), with `rho_row`
/// (rows with penalty 0 enter with w = y; zero coefficients skipped). The
/// ADMM iteration computes the same terms for its successor in its row
/// pass (see [`iterate`]); this is the standalone version.
#[allow(clippy::too_many_arguments)]
pub(crate) fn linear_terms(
    p: &LqpProblem,
    kinds: &RowKinds,
    sigma: Real,
    rho_row: &[[Real; NC]; N + 1],
    x: &[[Real; NX]; N + 1],
    u: &[[Real; NU]; N],
    z: &[[Real; NC]; N + 1],
    y: &[[Real; NC]; N + 1],
    gx: &mut [[Real; NX]; N + 1],
    gu: &mut [[Real; NU]; N],
) {
    for k in 0..=N {
        let st = &p.stages[k];
        let rows = st.rows as usize;
        let mut g = st.q_lin;
        for i in 0..NX {
            g[i] -= sigma * x[k][i];
        }
        let mut h = if k < N { st.r_lin } else { NO_CONTROLS };
        if let Some(uk) = u.get(k) {
            for a in 0..NU {
                h[a] -= sigma * uk[a];
            }
        }
        for i in 0..NC {
            if i >= rows {
                break;
            }
            let w = y[k][i] - rho_row[k][i] * z[k][i];
            let class = kinds[k][i] >> CLASS_SHIFT;
            sparse_add(class, &st.row_x[i], &st.du(i), w, &mut g, &mut h);
        }
        gx[k] = g;
        if let Some(guk) = gu.get_mut(k) {
            *guk = h;
        }
    }
}

/// The per-stage state of the fused row pass of [`iterate`]: the next
/// linear terms g (x part) and h (u part) being accumulated, and the primal
/// residual and its scale.
struct RowPass {
    g: [Real; NX],
    h: [Real; NU],
    prim: Real,
    prim_scale: Real,
}

/// The iterate's row values and row iterates of one row: (rv, z, y, dy).
type RowIterate<'a> = (&'a mut Real, &'a mut Real, &'a mut Real, &'a mut Real);

/// One row of [`iterate`], for sparsity class `CLASS` (a constant, so each
/// class gets its own copy without zero coefficients or a second
/// dispatch): row value of (x~, u~), relaxation, z- and y-update, delta y
/// at a `check`, and w = y - rho z into the next linear terms.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn admm_row<const CLASS: u8>(
    st: &LqpStage,
    i: usize,
    shape: u8,
    rho: Real,
    alpha: Real,
    check: bool,
    xt: &[Real; NX],
    ut: &[Real; NU],
    (rv, z, y, dy): RowIterate,
    pass: &mut RowPass,
) {
    let i = i.min(NC - 1);
    let (cx, du) = (&st.row_x[i], &st.du(i));
    let zt = sparse_dot(CLASS, cx, du, xt, ut);
    let vn = alpha * zt + (1.0 - alpha) * *rv;
    *rv = vn;
    if shape == PROX_FREE {
        // psi = 0: z follows the row, y = 0, and w = 0 adds nothing.
        *z = vn;
        *y = 0.0;
        if check {
            *dy = 0.0;
        }
        return;
    }
    let r = rho;
    let (lo, hi) = (st.lo[i], st.hi[i]);
    let v = alpha * zt + (1.0 - alpha) * *z;
    let y0 = *y;
    let pz = v + y0 / r;
    // z = prox_{psi / rho}(v + y / rho) (see `penalty`), by shape.
    let zn = match shape {
        PROX_PROJECT => project(pz, lo, hi),
        PROX_HARD_QUADRATIC => project(
            prox_quadratic(pz, r, st.soft_lo[i], st.soft_hi[i], st.weight_l2[i]),
            lo,
            hi,
        ),
        PROX_L1 => prox_l1(pz, r, lo, hi, st.weight_l1[i]),
        PROX_NESTED_UPPER => {
            prox_nested(pz, r, st.soft_hi[i], hi, st.weight_l1[i], st.weight_l2[i])
        }
        PROX_NESTED_LOWER => -prox_nested(
            -pz,
            r,
            -st.soft_lo[i],
            -lo,
            st.weight_l1[i],
            st.weight_l2[i],
        ),
        _ => RowCost::of(st, i).prox(pz, r),
    };
    let yn = y0 + r * (v - zn);
    if check {
        // Only hard rows enter the infeasibility certificate.
        let hard = shape == PROX_PROJECT || shape == PROX_HARD_QUADRATIC;
        let mut d = if hard { yn - y0 } else { 0.0 };
        if hi == Real::INFINITY && d > 0.0 {
            d = 0.0;
        }
        if lo == Real::NEG_INFINITY && d < 0.0 {
            d = 0.0;
        }
        *dy = d;
    }
    *z = zn;
    *y = yn;
    pass.prim = max(pass.prim, libm::fabs(vn - zn));
    pass.prim_scale = max(pass.prim_scale, max(libm::fabs(vn), libm::fabs(zn)));
    // The next linear terms: w = y - rho z.
    sparse_add(CLASS, cx, du, yn - r * zn, &mut pass.g, &mut pass.h);
}

/// One ADMM iteration (module documentation), starting from the linear
/// terms `ws.gx`, `ws.gu` of the current iterate and leaving those of the
/// new one (fused into the row pass: w = y - rho z enters C'w and D'w
/// right after the row's z- and y-update). At a `check`, delta y (hard
/// rows, signs of infinite bounds zeroed) goes to `ws.dy`. The row values
/// at the new iterate go to `ws.rv` (by the same affine combination as
/// (x, u), so no second pass over the rows). Returns the primal residual
/// and its scale computed from those values.
fn iterate(p: &LqpProblem, s: &LqpSettings, ws: &mut LqpWorkspace, check: bool) -> (Real, Real) {
    let alpha = s.alpha;
    let sigma = s.sigma;
    solve_factored(p, &mut ws.factor, &ws.gx, &ws.gu, &mut ws.xt, &mut ws.ut);
    let mut pass = RowPass {
        g: [0.0; NX],
        h: NO_CONTROLS,
        prim: 0.0,
        prim_scale: 0.0,
    };
    for k in 0..=N {
        let st = &p.stages[k];
        let rows = st.rows as usize;
        // (x, u)^{j+1} = alpha (x~, u~) + (1 - alpha) (x, u)^j, then the
        // first part of the next linear terms, q - sigma x^{j+1}.
        for i in 0..NX {
            ws.x[k][i] = alpha * ws.xt[k][i] + (1.0 - alpha) * ws.x[k][i];
        }
        pass.g = st.q_lin;
        for i in 0..NX {
            pass.g[i] -= sigma * ws.x[k][i];
        }
        pass.h = NO_CONTROLS;
        let mut ut = &NO_CONTROLS;
        if let (Some(uk), Some(utk)) = (ws.u.get_mut(k), ws.ut.get(k)) {
            for a in 0..NU {
                uk[a] = alpha * utk[a] + (1.0 - alpha) * uk[a];
            }
            pass.h = st.r_lin;
            for a in 0..NU {
                pass.h[a] -= sigma * uk[a];
            }
            ut = utk;
        }
        let xt = &ws.xt[k];
        for i in 0..NC {
            if i >= rows {
                break;
            }
            let kind = ws.kinds[k][i];
            let shape = kind & PROX_MASK;
            let row = (
                &mut ws.rv[k][i],
                &mut ws.z[k][i],
                &mut ws.y[k][i],
                &mut ws.dy[k][i],
            );
            let r = ws.rho_row[k][i];
            let pass = &mut pass;
            // One dispatch per row on the sparsity class.
            match kind >> CLASS_SHIFT {
                CLASS_DENSE => {
                    admm_row::<CLASS_DENSE>(st, i, shape, r, alpha, check, xt, ut, row, pass)
                }
                CLASS_X0 => admm_row::<CLASS_X0>(st, i, shape, r, alpha, check, xt, ut, row, pass),
                CLASS_X1 => admm_row::<CLASS_X1>(st, i, shape, r, alpha, check, xt, ut, row, pass),
                CLASS_X2 => admm_row::<CLASS_X2>(st, i, shape, r, alpha, check, xt, ut, row, pass),
                CLASS_X3 => admm_row::<CLASS_X3>(st, i, shape, r, alpha, check, xt, ut, row, pass),
                CLASS_X4 => admm_row::<CLASS_X4>(st, i, shape, r, alpha, check, xt, ut, row, pass),
                CLASS_X5 => admm_row::<CLASS_X5>(st, i, shape, r, alpha, check, xt, ut, row, pass),
                CLASS_U0 => admm_row::<CLASS_U0>(st, i, shape, r, alpha, check, xt, ut, row, pass),
                CLASS_U1 => admm_row::<CLASS_U1>(st, i, shape, r, alpha, check, xt, ut, row, pass),
                CLASS_PREFIX2 => {
                    admm_row::<CLASS_PREFIX2>(st, i, shape, r, alpha, check, xt, ut, row, pass)
                }
                CLASS_PREFIX3 => {
                    admm_row::<CLASS_PREFIX3>(st, i, shape, r, alpha, check, xt, ut, row, pass)
                }
                CLASS_PREFIX4 => {
                    admm_row::<CLASS_PREFIX4>(st, i, shape, r, alpha, check, xt, ut, row, pass)
                }
                CLASS_PREFIX5 => {
                    admm_row::<CLASS_PREFIX5>(st, i, shape, r, alpha, check, xt, ut, row, pass)
                }
                CLASS_PREFIX6 => {
                    admm_row::<CLASS_PREFIX6>(st, i, shape, r, alpha, check, xt, ut, row, pass)
                }
                _ => admm_row::<CLASS_ZERO>(st, i, shape, r, alpha, check, xt, ut, row, pass),
            }
        }
        ws.gx[k] = pass.g;
        if let Some(guk) = ws.gu.get_mut(k) {
            *guk = pass.h;
        }
    }
    (pass.prim, pass.prim_scale)
}

/// OSQP's primal infeasibility test on `ws.dy` (module documentation).
pub(crate) fn primal_infeasible(
    p: &LqpProblem,
    kinds: &RowKinds,
    eps: Real,
    dy: &[[Real; NC]; N + 1],
) -> bool {
    let mut norm: Real = 0.0;
    let mut support = 0.0;
    for k in 0..=N {
        let st = &p.stages[k];
        let rows = st.rows as usize;
        for i in 0..NC {
            if i >= rows {
                break;
            }
            let d = dy[k][i];
            norm = max(norm, libm::fabs(d));
            if d > 0.0 {
                support += st.hi[i] * d;
            } else if d < 0.0 {
                support += st.lo[i] * d;
            }
        }
    }
    if !(norm > DIVISION_TOL) {
        return false;
    }
    let (g, shift) = constraint_costates(p, kinds, dy);
    g <= eps * norm && support - shift < -eps * norm
}

/// OSQP's primal infeasibility test (module documentation) on a
/// multiplier vector delta y given by its norm max |delta y_i|, its support
/// hi'delta y+ + lo'delta y- and its products C_k'delta y_k (`cty`, k <= N)
/// and D_k'delta y_k (`dty`, k < N): the same test as [`primal_infeasible`]
/// for a caller that formed these in its own row pass (the interior-point
/// method, [`super::ipm`]).
pub(crate) fn farkas_test(
    p: &LqpProblem,
    eps: Real,
    norm: Real,
    support: Real,
    cty: &[[Real; NX]; N + 1],
    dty: &[[Real; NU]; N],
) -> bool {
    if !(norm > DIVISION_TOL) {
        return false;
    }
    // The costates of C'delta y (constraint_costates with the products given).
    let mut lam = cty[N];
    let mut gmax: Real = 0.0;
    let mut shift = 0.0;
    for k in (0..N).rev() {
        let st = &p.stages[k];
        let mut g = dty[k];
        for a in 0..NU {
            for t in 0..NX {
                g[a] += st.b[t][a] * lam[t];
            }
            gmax = max(gmax, libm::fabs(g[a]));
        }
        for t in 0..NX {
            shift += lam[t] * st.c[t];
        }
        lam = at_mul(p, k, &lam);
        for t in 0..NX {
            lam[t] += cty[k][t];
        }
    }
    for t in 0..NX {
        shift += lam[t] * p.x0[t];
    }
    gmax <= eps * norm && support - shift < -eps * norm
}

/// Row values rv = C x + D u, and z = Pi(rv) on hard rows (projection
/// onto [lo, hi]), z = rv on penalised and free ones (psi is finite there).
fn init_rows(
    p: &LqpProblem,
    kinds: &RowKinds,
    x: &[[Real; NX]; N + 1],
    u: &[[Real; NU]; N],
    rv: &mut [[Real; NC]; N + 1],
    z: &mut [[Real; NC]; N + 1],
) {
    for k in 0..=N {
        let st = &p.stages[k];
        let rows = st.rows as usize;
        let uk = if k < N { Some(&u[k]) } else { None };
        for i in 0..NC {
            if i >= rows {
                break;
            }
            let v = row_value(p, kinds, k, i, &x[k], uk);
            let c = RowCost::of(st, i);
            rv[k][i] = v;
            z[k][i] = if c.is_hard() {
                project(v, c.lo, c.hi)
            } else {
                v
            };
        }
    }
}

/// Stores the iterate (x, u, y) as the best one (`to_best`) or restores
/// it, with z and the row values from (x, u) (see `init_rows`).
fn copy_best(p: &LqpProblem, ws: &mut LqpWorkspace, to_best: bool) {
    if to_best {
        ws.best_x = ws.x;
        ws.best_u = ws.u;
        ws.best_y = ws.y;
    } else {
        ws.x = ws.best_x;
        ws.u = ws.best_u;
        ws.y = ws.best_y;
        init_rows(p, &ws.kinds, &ws.x, &ws.u, &mut ws.rv, &mut ws.z);
    }
}

/// Polish state of row (k, i) from its ADMM values (z, y) (module
/// documentation): 2j for the open segment j between breakpoints t_{j-1}
/// and t_j, 2j + 1 for the breakpoint t_j itself (a kink of psi: an active
/// equality row). A kink is taken when z is on it, within the primal
/// tolerance of it with y in its subdifferential widened by the dual
/// tolerance, or by OSQP's rule generalised to slopes (l, r) at t: z - t <
/// r - y right of t, t - z < y - l left of it; the nearest such kink wins.
fn classify(c: &RowCost, z: Real, y: Real, tol_p: Real, tol_d: Real) -> i8 {
    let bp = c.breakpoints();
    let mut best: Option<(usize, Real)> = None;
    let mut seg = 0usize;
    for (j, &t) in bp.t.iter().enumerate().take(bp.len) {
        if t < z {
            seg = j + 1;
        }
        let (l, r) = c.slopes(t);
        if !(l < r) {
            continue;
        }
        let d = libm::fabs(z - t);
        let hit = z == t
            || (d <= tol_p && y >= l - tol_d && y <= r + tol_d)
            || (z > t && z - t < r - y)
            || (z < t && t - z < y - l);
        let closer = match best {
            Some((_, bd)) => d < bd,
            None => true,
        };
        if hit && closer {
            best = Some((j, d));
        }
    }
    match best {
        Some((j, _)) => (2 * j + 1) as i8,
        None => (2 * seg) as i8,
    }
}

/// The state after row (k, i) of state `side` left it at value v with
/// multiplier y (module documentation), or None when it is consistent.
fn transition(c: &RowCost, side: i8, v: Real, y: Real, tol_p: Real, tol_d: Real) -> Option<i8> {
    let bp = c.breakpoints();
    let j = (side / 2) as usize;
    if side % 2 == 1 {
        let (l, r) = c.slopes(bp.point(j));
        if y > r + tol_d {
            return Some(side + 1);
        }
        if y < l - tol_d {
            return Some(side - 1);
        }
        return None;
    }
    let (lo, hi) = bp.segment(j);
    let kink = |t: Real| {
        let (l, r) = c.slopes(t);
        l < r
    };
    // A segment is left at a small fraction of the primal tolerance: a
    // polished point may not use the tolerance as slack.
    let tol_p = POLISH_SEGMENT_TOLERANCE * tol_p;
    if v > hi + tol_p {
        // Onto the breakpoint hi if it is a kink, else past it.
        return Some(if kink(hi) { side + 1 } else { side + 2 });
    }
    if v < lo - tol_p && side >= 2 {
        return Some(if kink(lo) { side - 1 } else { side - 2 });
    }
    None
}

/// The polish of the module documentation. On acceptance the workspace
/// iterate is replaced and the polished residuals returned; acceptance
/// means the convergence test when `strict`, otherwise residuals no larger
/// than ADMM's. Uses `xt`, `ut` (iterate), `yp` (multipliers), `dy`
/// (targets t, then z), `side` (row states) and `rho_row` as scratch, and
/// leaves the polish factorisation in the workspace.
fn polish(
    p: &LqpProblem,
    s: &LqpSettings,
    ws: &mut LqpWorkspace,
    admm: &Residuals,
    strict: bool,
    passes: u32,
) -> Option<Residuals> {
    let (tol_p, tol_d) = (admm.eps_prim(s), admm.eps_dual(s));
    for k in 0..=N {
        let st = &p.stages[k];
        let rows = st.rows as usize;
        for i in 0..NC {
            let c = RowCost::of(st, i);
            ws.side[k][i] = if i >= rows || c.is_free() {
                -1
            } else {
                classify(&c, ws.z[k][i], ws.y[k][i], tol_p, tol_d)
            };
            ws.yp[k][i] = ws.y[k][i];
        }
    }
    for pass in 0..passes {
        // Per state: a segment (a, b) adds curvature a (penalty a, target
        // 0) and the fixed multiplier b; a breakpoint is an active row with
        // penalty `polish_rho`, target t and a multiplier to be found.
        for k in 0..=N {
            let st = &p.stages[k];
            for i in 0..NC {
                let side = ws.side[k][i];
                ws.rho_row[k][i] = 0.0;
                ws.dy[k][i] = 0.0;
                if side < 0 {
                    ws.yp[k][i] = 0.0;
                    continue;
                }
                let c = RowCost::of(st, i);
                let bp = c.breakpoints();
                let j = (side / 2) as usize;
                if side % 2 == 1 {
                    ws.rho_row[k][i] = s.polish_rho;
                    ws.dy[k][i] = bp.point(j);
                } else {
                    let (l, r) = bp.segment(j);
                    let (a, b) = c.segment_slope(l, r);
                    if !b.is_finite() {
                        return None;
                    }
                    ws.rho_row[k][i] = a;
                    ws.yp[k][i] = b;
                }
            }
        }
        if !factor(p, s.polish_sigma, &ws.rho_row, &mut ws.factor) {
            return None;
        }
        ws.xt = ws.x;
        ws.ut = ws.u;
        for _ in 0..s.polish_iterations {
            linear_terms(
                p,
                &ws.kinds,
                s.polish_sigma,
                &ws.rho_row,
                &ws.xt,
                &ws.ut,
                &ws.dy,
                &ws.yp,
                &mut ws.gx,
                &mut ws.gu,
            );
            solve_factored(p, &mut ws.factor, &ws.gx, &ws.gu, &mut ws.xt, &mut ws.ut);
            for k in 0..=N {
                let rows = p.stages[k].rows as usize;
                let uk = if k < N { Some(&ws.ut[k]) } else { None };
                for i in 0..NC {
                    if i >= rows {
                        break;
                    }
                    let side = ws.side[k][i];
                    if side >= 0 && side % 2 == 1 {
                        let v = row_value(p, &ws.kinds, k, i, &ws.xt[k], uk);
                        ws.yp[k][i] += s.polish_rho * (v - ws.dy[k][i]);
                    }
                }
            }
        }
        // Rows whose multiplier left the subdifferential of their
        // breakpoint, or whose value left their segment, change state.
        let mut changed = false;
        for k in 0..=N {
            let st = &p.stages[k];
            let uk = if k < N { Some(&ws.ut[k]) } else { None };
            for i in 0..NC {
                let side = ws.side[k][i];
                if side < 0 {
                    continue;
                }
                let c = RowCost::of(st, i);
                let v = row_value(p, &ws.kinds, k, i, &ws.xt[k], uk);
                if let Some(next) = transition(&c, side, v, ws.yp[k][i], tol_p, tol_d) {
                    ws.side[k][i] = next;
                    if next % 2 == 1 {
                        ws.yp[k][i] = ws.y[k][i];
                    }
                    changed = true;
                }
            }
        }
        // With fixed iterations a consistent pass is repeated (its
        // multiplier iteration continuing) until the last pass, so that
        // every pass runs (module documentation).
        if changed || (s.fixed_iterations && pass + 1 < passes) {
            continue;
        }
        // Consistent: z on the state's piece, y in the subdifferential.
        for k in 0..=N {
            let st = &p.stages[k];
            let rows = st.rows as usize;
            let uk = if k < N { Some(&ws.ut[k]) } else { None };
            for i in 0..NC {
                if i >= rows {
                    break;
                }
                let v = row_value(p, &ws.kinds, k, i, &ws.xt[k], uk);
                let side = ws.side[k][i];
                ws.dy[k][i] = v;
                if side < 0 {
                    continue;
                }
                let c = RowCost::of(st, i);
                let bp = c.breakpoints();
                let j = (side / 2) as usize;
                if side % 2 == 1 {
                    ws.dy[k][i] = bp.point(j);
                } else {
                    let (l, r) = bp.segment(j);
                    let (a, b) = c.segment_slope(l, r);
                    let z = project(v, l, r);
                    ws.dy[k][i] = z;
                    ws.yp[k][i] = a * z + b;
                }
            }
        }
        let r = residuals(p, &ws.kinds, &ws.xt, &ws.ut, &ws.dy, &ws.yp);
        let ok = if strict {
            r.converged(s)
        } else {
            r.prim <= admm.prim && r.dual <= admm.dual
        };
        if !r.finite || !ok {
            return None;
        }
        ws.x = ws.xt;
        ws.u = ws.ut;
        ws.z = ws.dy;
        ws.y = ws.yp;
        return Some(r);
    }
    None
}

/// Solves the LQP of [`super`] with the settings `s` into `ws` (module
/// documentation). With `warm_start`, starts from `ws.u`, `ws.y` and
/// `ws.rho` (see [`LqpWorkspace`]); otherwise from u = 0, y = 0,
/// rho = `s.rho`. Never panics; every outcome is an [`LqpStatus`] in the
/// returned statistics. Cost per iteration O(N n_x^2 + the rows' nonzeros
/// (see "Row kinds")), plus O(N n_x^3) per factorisation.
pub fn solve(p: &LqpProblem, s: &LqpSettings, ws: &mut LqpWorkspace, warm_start: bool) -> LqpInfo {
    let mut info = LqpInfo::new(LqpStatus::InvalidInput);
    if !s.is_valid() || !valid_problem(p) {
        return info;
    }
    let mut rho = s.rho;
    if warm_start {
        let finite = ws.u.iter().all(|r| r.iter().all(|v| v.is_finite()))
            && ws.y.iter().all(|r| r.iter().all(|v| v.is_finite()));
        if !finite {
            return info;
        }
        if super::within(ws.rho, LQP_RHO_MIN, LQP_RHO_MAX) {
            rho = ws.rho;
        }
    } else {
        ws.u = [[0.0; NU]; N];
        ws.y = [[0.0; NC]; N + 1];
    }
    info.rho = rho;
    row_kinds(p, &mut ws.kinds);
    set_rho_rows(p, rho, &mut ws.rho_row);
    if !factor(p, s.sigma, &ws.rho_row, &mut ws.factor) {
        info.status = LqpStatus::NotConvex;
        return info;
    }
    rollout(p, &ws.u, &mut ws.x);
    init_rows(p, &ws.kinds, &ws.x, &ws.u, &mut ws.rv, &mut ws.z);
    // Multipliers of free and unused rows are zero.
    for k in 0..=N {
        for i in 0..NC {
            if ws.rho_row[k][i] == 0.0 {
                ws.y[k][i] = 0.0;
            }
        }
    }
    let mut status = LqpStatus::MaxIterations;
    let mut best_score = Real::INFINITY;
    let mut have_best = false;
    let interval = s.adaptive_rho_interval;
    let mut next_polish = interval.saturating_mul(POLISH_EARLY_FACTOR);
    let mut last = residuals(p, &ws.kinds, &ws.x, &ws.u, &ws.z, &ws.y);
    // True while ws.gx, ws.gu are the linear terms of the iterate (left by
    // `iterate`; stale after a rho change or a polish).
    let mut terms = false;
    for it in 1..=s.max_iterations {
        info.iterations = it;
        if !terms {
            linear_terms(
                p,
                &ws.kinds,
                s.sigma,
                &ws.rho_row,
                &ws.x,
                &ws.u,
                &ws.z,
                &ws.y,
                &mut ws.gx,
                &mut ws.gu,
            );
        }
        let check = it % interval == 0 || it == s.max_iterations;
        let (prim, prim_scale) = iterate(p, s, ws, check);
        terms = true;
        if !(prim.is_finite() && prim_scale.is_finite()) {
            status = LqpStatus::NonFinite;
            break;
        }
        // The full residuals (a costate pass) only when the primal test
        // passes or at a check (at every iteration with fixed iterations).
        if !check && !s.fixed_iterations && prim > s.eps_abs + s.eps_rel * prim_scale {
            continue;
        }
        last = residuals(p, &ws.kinds, &ws.x, &ws.u, &ws.z, &ws.y);
        if !last.finite {
            status = LqpStatus::NonFinite;
            break;
        }
        let converged = last.converged(s);
        if converged && !s.fixed_iterations {
            status = LqpStatus::Solved;
            break;
        }
        if !check {
            continue;
        }
        let infeasible = primal_infeasible(p, &ws.kinds, s.eps_prim_inf, &ws.dy);
        if it == s.max_iterations && s.fixed_iterations {
            status = if converged {
                LqpStatus::Solved
            } else if infeasible {
                LqpStatus::PrimalInfeasible
            } else {
                LqpStatus::MaxIterations
            };
            break;
        }
        if infeasible && !s.fixed_iterations {
            status = LqpStatus::PrimalInfeasible;
            break;
        }
        let score = last.score(s);
        if score < best_score && it < s.max_iterations {
            best_score = score;
            have_best = true;
            copy_best(p, ws, true);
        }
        if !check || it == s.max_iterations {
            continue;
        }
        let mut refactor = false;
        if s.adaptive_rho && info.refactorisations < s.max_refactorisations {
            let num = last.prim / (last.prim_scale + DIVISION_TOL);
            let den = last.dual / (last.dual_scale + DIVISION_TOL);
            let mut rho_new = rho * libm::sqrt(num / (den + DIVISION_TOL));
            if !(rho_new >= LQP_RHO_MIN) {
                rho_new = LQP_RHO_MIN;
            }
            if rho_new > LQP_RHO_MAX {
                rho_new = LQP_RHO_MAX;
            }
            let tol = s.adaptive_rho_tolerance;
            if rho_new > tol * rho || rho_new * tol < rho {
                rho = rho_new;
                info.refactorisations += 1;
                refactor = true;
            }
        }
        // Early polish (doubling schedule): accepted only when the polished
        // point passes the convergence test itself. With fixed iterations it
        // runs at every slot and ADMM goes on from an accepted point.
        if s.polish
            && it >= next_polish
            && (s.fixed_iterations || last.score(s) <= POLISH_EARLY_SCORE)
        {
            next_polish = it.saturating_mul(2);
            if let Some(r) = polish(p, s, ws, &last, true, POLISH_PASSES) {
                last = r;
                info.polished = true;
                if !s.fixed_iterations {
                    status = LqpStatus::Solved;
                    break;
                }
            }
            // The polish used the factorisation and the penalties.
            refactor = true;
        }
        if refactor {
            terms = false;
            set_rho_rows(p, rho, &mut ws.rho_row);
            if !factor(p, s.sigma, &ws.rho_row, &mut ws.factor) {
                status = LqpStatus::NotConvex;
                break;
            }
        }
    }
    if status == LqpStatus::MaxIterations && have_best {
        let cur = last.score(s);
        if best_score < cur || cur.is_nan() {
            copy_best(p, ws, false);
            last = residuals(p, &ws.kinds, &ws.x, &ws.u, &ws.z, &ws.y);
        }
    }
    if s.polish && (!info.polished || s.fixed_iterations) && status == LqpStatus::Solved {
        if let Some(r) = polish(p, s, ws, &last, false, POLISH_PASSES) {
            last = r;
            info.polished = true;
        }
    } else if s.polish && status == LqpStatus::MaxIterations {
        // A polished point that passes the test is a solution.
        let passes = if s.fixed_iterations {
            POLISH_PASSES
        } else {
            CAP_POLISH_PASSES
        };
        if let Some(r) = polish(p, s, ws, &last, true, passes) {
            last = r;
            info.polished = true;
            status = LqpStatus::Solved;
        }
    }
    ws.rho = rho;
    info.rho = rho;
    info.status = status;
    info.primal_residual = last.prim;
    info.dual_residual = last.dual;
    let (f, penalty, slack) = objective_parts(p, &ws.x, &ws.u);
    info.objective = f + penalty;
    if status == LqpStatus::Solved && !info.objective.is_finite() {
        // Residuals within tolerance, but the cost overflowed (data far out
        // of scale).
        info.status = LqpStatus::NonFinite;
    }
    info.penalty = penalty;
    info.max_slack = slack;
    info
}
