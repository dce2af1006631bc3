//! OSQP's ADMM on the inequality rows, with the Riccati primal step.
//!
//! # Iteration
//!
//! Per row i of stage k a penalty rho_i: 0 for a row with both bounds
//! infinite (no constraint), `LQP_RHO_EQ_FACTOR` rho for lo = hi, rho
//! otherwise. With (x, u) the current iterate (always satisfying the
//! dynamics), one iteration is (Stellato et al. 2020, Alg. 1):
//!
//! 1. (x~, u~) = argmin f + sigma/2 |(x, u) - (x, u)^j|^2 +
//!    sum_i rho_i/2 (c_i'x + d_i'u - z_i + y_i/rho_i)^2 subject to the
//!    dynamics: the Riccati problem of [`super::riccati`] with linear terms
//!    gx = q - sigma x^j + C'(y - rho z), gu = r - sigma u^j + D'(y - rho z)
//!    (the factorisation is reused until rho changes); z~ = C x~ + D u~.
//! 2. v = alpha z~ + (1 - alpha) z^j, z^{j+1} = Pi(v + y/rho) (projection onto lo..hi),
//!    y^{j+1} = y^j + rho (v - z^{j+1}), (x, u)^{j+1} = alpha (x~, u~) +
//!    (1 - alpha) (x, u)^j (an affine combination of dynamics-feasible
//!    trajectories stays feasible).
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
//! Primal infeasibility (OSQP's test in the reduced space): delta y =
//! y^{j+1} - y^j, with its components of sign incompatible with an
//! infinite bound zeroed, is a certificate when its reduced gradient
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
//! After `Solved`, rows with z - lo < -y (lower) or hi - z < y (upper), or
//! within the primal tolerance of a bound with a multiplier not of the
//! wrong sign beyond the dual tolerance, and all equality rows, are taken as
//! active with bound b. The equality-
//! constrained problem min f s.t. dynamics, C_A x + D_A u = b is solved by
//! the method of multipliers with the Riccati step (penalty `polish_rho` on
//! the active rows, 0 elsewhere, proximal `polish_sigma`, centre updated
//! each step: `polish_iterations` steps, converging linearly with a factor
//! of about 1 / (1 + polish_rho * s_min)). Rows whose multiplier then has
//! the wrong sign (beyond the dual tolerance) leave the active set and the
//! polish is repeated (at most `POLISH_PASSES` = 4 passes, one
//! factorisation each). The result is accepted only when all signs are
//! right and both residuals are no larger than ADMM's.

use super::riccati::{factor, rollout, solve_factored};
use super::{
    constrained, objective, project, valid_problem, LqpInfo, LqpProblem, LqpSettings, LqpStatus,
    LqpWorkspace, LQP_RHO_EQ_FACTOR, LQP_RHO_MAX, LQP_RHO_MIN, N, NC, NU, NX,
};
use crate::Real;

/// Polish passes: after each, rows with wrong-sign multipliers leave the
/// active set and the polish is repeated.
const POLISH_PASSES: u32 = 4;

/// Added to residual ratios' denominators (OSQP's `DIVISION_TOL`).
const DIVISION_TOL: Real = 1e-30;

/// Residuals of one iterate (module documentation).
#[derive(Clone, Copy, Debug)]
struct Residuals {
    prim: Real,
    prim_scale: Real,
    dual: Real,
    dual_scale: Real,
    /// False when anything computed was NaN or infinite.
    finite: bool,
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

/// Value of row i of stage k at (x, u) (D_N = 0).
#[inline(always)]
fn row_value(p: &LqpProblem, k: usize, i: usize, x: &[Real; NX], u: Option<&[Real; NU]>) -> Real {
    let st = &p.stages[k.min(N)];
    let i = i.min(NC - 1);
    let mut v = 0.0;
    for j in 0..NX {
        v += st.row_x[i][j] * x[j];
    }
    if let Some(u) = u {
        for j in 0..NU {
            v += st.row_u[i][j] * u[j];
        }
    }
    v
}

/// Per-row penalties for rho (module documentation).
fn set_rho_rows(p: &LqpProblem, rho: Real, rho_row: &mut [[Real; NC]; N + 1]) {
    for k in 0..=N {
        let st = &p.stages[k];
        let rows = st.rows as usize;
        for i in 0..NC {
            rho_row[k][i] = if i >= rows || !constrained(st.lo[i], st.hi[i]) {
                0.0
            } else if st.lo[i] == st.hi[i] {
                LQP_RHO_EQ_FACTOR * rho
            } else {
                rho
            };
        }
    }
}

/// Costate pass of y'(C x + D u) (module documentation): the largest
/// |reduced u-gradient| and delta y'C psi = lambda_0'x_0 + sum lambda_{k+1}'c_k.
fn constraint_costates(p: &LqpProblem, y: &[[Real; NC]; N + 1]) -> (Real, Real) {
    let mut lam = [0.0; NX];
    add_ct_y(p, N, &y[N], &mut lam);
    let mut gmax: Real = 0.0;
    let mut shift = 0.0;
    for k in (0..N).rev() {
        let st = &p.stages[k];
        let mut g = [0.0; NU];
        add_dt_y(p, k, &y[k], &mut g);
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
        add_ct_y(p, k, &y[k], &mut lam);
    }
    for t in 0..NX {
        shift += lam[t] * p.x0[t];
    }
    (gmax, shift)
}

/// A_k' v.
#[inline(always)]
fn at_mul(p: &LqpProblem, k: usize, v: &[Real; NX]) -> [Real; NX] {
    let st = &p.stages[k.min(N)];
    let mut out = [0.0; NX];
    for t in 0..NX {
        for i in 0..NX {
            out[i] += st.a[t][i] * v[t];
        }
    }
    out
}

/// out += C_k' y_k.
#[inline(always)]
fn add_ct_y(p: &LqpProblem, k: usize, y: &[Real; NC], out: &mut [Real; NX]) {
    let st = &p.stages[k.min(N)];
    let rows = st.rows as usize;
    for i in 0..NC {
        if i >= rows {
            break;
        }
        let yi = y[i];
        for j in 0..NX {
            out[j] += st.row_x[i][j] * yi;
        }
    }
}

/// out += D_k' y_k.
#[inline(always)]
fn add_dt_y(p: &LqpProblem, k: usize, y: &[Real; NC], out: &mut [Real; NU]) {
    let st = &p.stages[k.min(N)];
    let rows = st.rows as usize;
    for i in 0..NC {
        if i >= rows {
            break;
        }
        let yi = y[i];
        for j in 0..NU {
            out[j] += st.row_u[i][j] * yi;
        }
    }
}

/// Residuals of the module documentation at (x, u, z, y).
fn residuals(
    p: &LqpProblem,
    x: &[[Real; NX]; N + 1],
    u: &[[Real; NU]; N],
    z: &[[Real; NC]; N + 1],
    y: &[[Real; NC]; N + 1],
) -> Residuals {
    let mut prim: Real = 0.0;
    let mut prim_scale: Real = 0.0;
    let mut sum = 0.0;
    for k in 0..=N {
        let st = &p.stages[k];
        let rows = st.rows as usize;
        let uk = if k < N { Some(&u[k]) } else { None };
        for i in 0..NC {
            if i >= rows {
                break;
            }
            if !constrained(st.lo[i], st.hi[i]) {
                continue;
            }
            let v = row_value(p, k, i, &x[k], uk);
            let zi = z[k][i];
            prim = max(prim, libm::fabs(v - zi));
            prim_scale = max(prim_scale, max(libm::fabs(v), libm::fabs(zi)));
            sum += libm::fabs(v) + libm::fabs(y[k][i]);
        }
    }
    // Costates of f (lf) and of y'(C x + D u) (ly).
    let mut lf = grad_x(p, N, &x[N], None);
    let mut ly = [0.0; NX];
    add_ct_y(p, N, &y[N], &mut ly);
    let mut dual: Real = 0.0;
    let mut dual_scale: Real = 0.0;
    for k in (0..N).rev() {
        let st = &p.stages[k];
        let xk = &x[k];
        let uk = &u[k];
        let mut gf = st.r_lin;
        let mut gy = [0.0; NU];
        add_dt_y(p, k, &y[k], &mut gy);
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
        add_ct_y(p, k, &y[k], &mut ly);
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
fn grad_x(p: &LqpProblem, k: usize, x: &[Real; NX], u: Option<&[Real; NU]>) -> [Real; NX] {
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
/// (rows with penalty 0 do not enter).
#[allow(clippy::too_many_arguments)]
fn linear_terms(
    p: &LqpProblem,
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
        let mut w = [0.0; NC];
        for i in 0..NC {
            if i >= rows {
                break;
            }
            if rho_row[k][i] != 0.0 {
                w[i] = y[k][i] - rho_row[k][i] * z[k][i];
            }
        }
        let mut g = st.q_lin;
        for i in 0..NX {
            g[i] -= sigma * x[k][i];
        }
        add_ct_y(p, k, &w, &mut g);
        gx[k] = g;
        if k < N {
            let mut h = st.r_lin;
            for a in 0..NU {
                h[a] -= sigma * u[k][a];
            }
            add_dt_y(p, k, &w, &mut h);
            gu[k] = h;
        }
    }
}

/// One ADMM iteration (module documentation); delta y (projected) goes to
/// `ws.dy`.
fn iterate(p: &LqpProblem, s: &LqpSettings, ws: &mut LqpWorkspace) {
    let alpha = s.alpha;
    linear_terms(
        p,
        s.sigma,
        &ws.rho_row,
        &ws.x,
        &ws.u,
        &ws.z,
        &ws.y,
        &mut ws.gx,
        &mut ws.gu,
    );
    solve_factored(p, &mut ws.factor, &ws.gx, &ws.gu, &mut ws.xt, &mut ws.ut);
    for k in 0..=N {
        let st = &p.stages[k];
        let rows = st.rows as usize;
        let uk = if k < N { Some(&ws.ut[k]) } else { None };
        for i in 0..NC {
            if i >= rows {
                break;
            }
            let zt = row_value(p, k, i, &ws.xt[k], uk);
            let r = ws.rho_row[k][i];
            if r == 0.0 {
                ws.z[k][i] = zt;
                ws.y[k][i] = 0.0;
                ws.dy[k][i] = 0.0;
                continue;
            }
            let (lo, hi) = (st.lo[i], st.hi[i]);
            let v = alpha * zt + (1.0 - alpha) * ws.z[k][i];
            let y0 = ws.y[k][i];
            let zn = project(v + y0 / r, lo, hi);
            let yn = y0 + r * (v - zn);
            let mut d = yn - y0;
            if hi == Real::INFINITY && d > 0.0 {
                d = 0.0;
            }
            if lo == Real::NEG_INFINITY && d < 0.0 {
                d = 0.0;
            }
            ws.z[k][i] = zn;
            ws.y[k][i] = yn;
            ws.dy[k][i] = d;
        }
    }
    for k in 0..=N {
        for i in 0..NX {
            ws.x[k][i] = alpha * ws.xt[k][i] + (1.0 - alpha) * ws.x[k][i];
        }
        if k < N {
            for a in 0..NU {
                ws.u[k][a] = alpha * ws.ut[k][a] + (1.0 - alpha) * ws.u[k][a];
            }
        }
    }
}

/// OSQP's primal infeasibility test on `ws.dy` (module documentation).
fn primal_infeasible(p: &LqpProblem, eps: Real, dy: &[[Real; NC]; N + 1]) -> bool {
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
    let (g, shift) = constraint_costates(p, dy);
    g <= eps * norm && support - shift < -eps * norm
}

/// z = Pi(C x + D u) on constrained rows, C x + D u on free ones.
fn project_z(
    p: &LqpProblem,
    x: &[[Real; NX]; N + 1],
    u: &[[Real; NU]; N],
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
            z[k][i] = project(row_value(p, k, i, &x[k], uk), st.lo[i], st.hi[i]);
        }
    }
}

/// Copies the iterate to the best-iterate store (`to_best`) or back.
fn copy_best(ws: &mut LqpWorkspace, to_best: bool) {
    if to_best {
        ws.best_x = ws.x;
        ws.best_u = ws.u;
        ws.best_z = ws.z;
        ws.best_y = ws.y;
    } else {
        ws.x = ws.best_x;
        ws.u = ws.best_u;
        ws.z = ws.best_z;
        ws.y = ws.best_y;
    }
}

/// The polish of the module documentation. On acceptance the workspace
/// iterate is replaced and the polished residuals returned. Uses `best_*`,
/// `xt`, `ut`, `dy` (bounds b) and `side` as scratch, and leaves the polish
/// factorisation in the workspace.
fn polish(
    p: &LqpProblem,
    s: &LqpSettings,
    ws: &mut LqpWorkspace,
    admm: &Residuals,
) -> Option<Residuals> {
    // Active set, bounds b (in dy) and polish penalties. Rows within the
    // primal tolerance of a bound whose multiplier is not of the wrong sign
    // (beyond the dual tolerance) count as active too: a weakly active row
    // left out would be violated by the polished solution.
    let (tol_p, tol_d) = (admm.eps_prim(s), admm.eps_dual(s));
    let mut any = false;
    for k in 0..=N {
        let st = &p.stages[k];
        let rows = st.rows as usize;
        for i in 0..NC {
            ws.side[k][i] = 0;
            ws.rho_row[k][i] = 0.0;
            ws.dy[k][i] = 0.0;
            ws.best_y[k][i] = 0.0;
            if i >= rows || !constrained(st.lo[i], st.hi[i]) {
                continue;
            }
            let (lo, hi, z, y) = (st.lo[i], st.hi[i], ws.z[k][i], ws.y[k][i]);
            let (dl, du) = (z - lo, hi - z);
            let (side, b) = if lo == hi {
                (2, lo)
            } else if dl < -y || (dl <= tol_p && y <= tol_d && dl <= du) {
                (-1, lo)
            } else if du < y || (du <= tol_p && y >= -tol_d) {
                (1, hi)
            } else {
                continue;
            };
            ws.side[k][i] = side;
            ws.rho_row[k][i] = s.polish_rho;
            ws.dy[k][i] = b;
            ws.best_y[k][i] = y;
            any = true;
        }
    }
    let tol = tol_d;
    for _pass in 0..POLISH_PASSES {
        if !factor(p, s.polish_sigma, &ws.rho_row, &mut ws.factor) {
            return None;
        }
        ws.best_x = ws.x;
        ws.best_u = ws.u;
        for _ in 0..s.polish_iterations {
            linear_terms(
                p,
                s.polish_sigma,
                &ws.rho_row,
                &ws.best_x,
                &ws.best_u,
                &ws.dy,
                &ws.best_y,
                &mut ws.gx,
                &mut ws.gu,
            );
            solve_factored(p, &mut ws.factor, &ws.gx, &ws.gu, &mut ws.xt, &mut ws.ut);
            if any {
                for k in 0..=N {
                    let rows = p.stages[k].rows as usize;
                    let uk = if k < N { Some(&ws.ut[k]) } else { None };
                    for i in 0..NC {
                        if i >= rows {
                            break;
                        }
                        if ws.side[k][i] != 0 {
                            let v = row_value(p, k, i, &ws.xt[k], uk);
                            ws.best_y[k][i] += s.polish_rho * (v - ws.dy[k][i]);
                        }
                    }
                }
            }
            ws.best_x = ws.xt;
            ws.best_u = ws.ut;
        }
        // Rows whose multiplier has the wrong sign leave the active set.
        let mut wrong = false;
        for k in 0..=N {
            for i in 0..NC {
                let y = ws.best_y[k][i];
                let side = ws.side[k][i];
                if (side == -1 && y > tol) || (side == 1 && y < -tol) {
                    ws.side[k][i] = 0;
                    ws.rho_row[k][i] = 0.0;
                    ws.best_y[k][i] = 0.0;
                    wrong = true;
                }
            }
        }
        if !wrong {
            project_z(p, &ws.best_x, &ws.best_u, &mut ws.best_z);
            let r = residuals(p, &ws.best_x, &ws.best_u, &ws.best_z, &ws.best_y);
            if !r.finite || !(r.prim <= admm.prim) || !(r.dual <= admm.dual) {
                return None;
            }
            copy_best(ws, false);
            return Some(r);
        }
    }
    None
}

/// Solves the LQP of [`super`] with the settings `s` into `ws` (module
/// documentation). With `warm_start`, starts from `ws.u`, `ws.y` and
/// `ws.rho` (see [`LqpWorkspace`]); otherwise from u = 0, y = 0,
/// rho = `s.rho`. Never panics; every outcome is an [`LqpStatus`] in the
/// returned statistics. Cost per iteration O(N (n_x^2 + n_c (n_x + n_u))),
/// plus O(N n_x^3) per factorisation.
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
    set_rho_rows(p, rho, &mut ws.rho_row);
    if !factor(p, s.sigma, &ws.rho_row, &mut ws.factor) {
        info.status = LqpStatus::NotConvex;
        return info;
    }
    rollout(p, &ws.u, &mut ws.x);
    project_z(p, &ws.x, &ws.u, &mut ws.z);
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
    let mut last = residuals(p, &ws.x, &ws.u, &ws.z, &ws.y);
    for it in 1..=s.max_iterations {
        info.iterations = it;
        iterate(p, s, ws);
        last = residuals(p, &ws.x, &ws.u, &ws.z, &ws.y);
        if !last.finite {
            status = LqpStatus::NonFinite;
            break;
        }
        let converged = last.converged(s);
        if s.fixed_iterations {
            if it == s.max_iterations {
                status = if converged {
                    LqpStatus::Solved
                } else if primal_infeasible(p, s.eps_prim_inf, &ws.dy) {
                    LqpStatus::PrimalInfeasible
                } else {
                    LqpStatus::MaxIterations
                };
                break;
            }
        } else {
            if converged {
                status = LqpStatus::Solved;
                break;
            }
            if primal_infeasible(p, s.eps_prim_inf, &ws.dy) {
                status = LqpStatus::PrimalInfeasible;
                break;
            }
            let score = last.score(s);
            if score < best_score && it < s.max_iterations {
                best_score = score;
                have_best = true;
                copy_best(ws, true);
            }
        }
        if s.adaptive_rho
            && it % s.adaptive_rho_interval == 0
            && info.refactorisations < s.max_refactorisations
            && it < s.max_iterations
        {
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
                set_rho_rows(p, rho, &mut ws.rho_row);
                info.refactorisations += 1;
                if !factor(p, s.sigma, &ws.rho_row, &mut ws.factor) {
                    status = LqpStatus::NotConvex;
                    break;
                }
            }
        }
    }
    if status == LqpStatus::MaxIterations && !s.fixed_iterations && have_best {
        let cur = last.score(s);
        if best_score < cur || cur.is_nan() {
            copy_best(ws, false);
            last = residuals(p, &ws.x, &ws.u, &ws.z, &ws.y);
        }
    }
    if status == LqpStatus::Solved && s.polish {
        if let Some(r) = polish(p, s, ws, &last) {
            last = r;
            info.polished = true;
        }
    }
    ws.rho = rho;
    info.rho = rho;
    info.status = status;
    info.primal_residual = last.prim;
    info.dual_residual = last.dual;
    info.objective = objective(p, &ws.x, &ws.u);
    info
}
