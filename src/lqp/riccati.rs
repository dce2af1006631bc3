//! Exact solution of the equality-constrained LQ problem by a backward
//! Riccati recursion and a forward rollout (the primal step of [`super::admm`]).
//!
//! # Problem
//!
//! ```text
//! minimise   sum_{k<N} [ 1/2 x_k'Hxx_k x_k + x_k'Hxu_k u_k + 1/2 u_k'Huu_k u_k + gx_k'x_k + gu_k'u_k ]
//!            + 1/2 x_N'Hxx_N x_N + gx_N'x_N
//! subject to x_0 given,  x_{k+1} = A_k x_k + B_k u_k + c_k
//! ```
//!
//! with the augmented Hessians of the ADMM step (rho_i the per-row
//! penalties, c_i', d_i' the rows of C_k, D_k, sym(M) = (M + M')/2):
//! `Hxx = sym(Q) + sigma I + sum_i rho_i c_i c_i'`,
//! `Huu = sym(R) + sigma I + sum_i rho_i d_i d_i'`,
//! `Hxu = S + sum_i rho_i c_i d_i'`.
//!
//! # Recursion
//!
//! The value function V_k(x) = 1/2 x'P_k x + p_k'x. From P_N = Hxx_N,
//! p_N = gx_N, for k = N-1..0 (P = P_{k+1}, p = p_{k+1}):
//!
//! ```text
//! Quu = Huu + B'P B,  Qux = Hxu' + B'P A,  Qxx = Hxx + A'P A       (factorisation)
//! K_k = -Quu^{-1} Qux,  P_k = Qxx + Qux'K_k   (symmetrised),  Quu = L L'
//! w = P c + p,  qu = gu + B'w,  qx = gx + A'w                     (linear pass)
//! d_k = -Quu^{-1} qu,  p_k = qx + K_k'qu
//! ```
//!
//! then u_k = K_k x_k + d_k, x_{k+1} = A_k x_k + B_k u_k + c_k. The
//! factorisation (P_k, K_k, the Cholesky factor L_k of Quu and P_{k+1} c_k)
//! depends only on the matrices, sigma and rho, so [`factor`] runs once per
//! rho and [`solve_factored`] once per ADMM iteration: O(N n_x^2) with no
//! division but the 2 n_u of the triangular solves.

use super::{LqpProblem, LqpStatus, LqpWorkspace, N, NC, NU, NX};
use crate::Real;

/// A Cholesky pivot must exceed this times the original diagonal entry.
const PIVOT_RELATIVE_TOLERANCE: Real = 1e-13;

/// The Riccati factorisation for one (sigma, rho) and the feed-forward
/// terms of the last linear pass. About 19.5 KB.
#[derive(Clone, Debug)]
pub struct RiccatiFactor {
    /// P_k, k = 0..=N.
    p: [[[Real; NX]; NX]; N + 1],
    /// P_{k+1} c_k.
    pc: [[Real; NX]; N],
    /// Feedback gains K_k (n_u x n_x).
    k: [[[Real; NX]; NU]; N],
    /// Lower Cholesky factor L_k of Quu_k.
    l: [[[Real; NU]; NU]; N],
    /// Feed-forward d_k of the last linear pass.
    d: [[Real; NU]; N],
}

impl RiccatiFactor {
    /// All zero (no factorisation).
    pub const fn zeroed() -> RiccatiFactor {
        RiccatiFactor {
            p: [[[0.0; NX]; NX]; N + 1],
            pc: [[0.0; NX]; N],
            k: [[[0.0; NX]; NU]; N],
            l: [[[0.0; NU]; NU]; N],
            d: [[0.0; NU]; N],
        }
    }
}

/// (Hxx, Huu, Hxu) of one stage.
type StageHessian = ([[Real; NX]; NX], [[Real; NU]; NU], [[Real; NU]; NX]);

/// The augmented stage Hessians (Hxx, Huu, Hxu) of the module
/// documentation; rows with rho_i = 0 do not enter. For the terminal stage
/// only Hxx is meaningful.
fn stage_hessian(p: &LqpProblem, k: usize, sigma: Real, rho: &[Real; NC]) -> StageHessian {
    let st = &p.stages[k.min(N)];
    let terminal = k >= N;
    let mut hxx = [[0.0; NX]; NX];
    let mut huu = [[0.0; NU]; NU];
    let mut hxu = [[0.0; NU]; NX];
    for i in 0..NX {
        for j in 0..NX {
            hxx[i][j] = 0.5 * (st.q[i][j] + st.q[j][i]);
        }
        hxx[i][i] += sigma;
    }
    if !terminal {
        for i in 0..NU {
            for j in 0..NU {
                huu[i][j] = 0.5 * (st.r[i][j] + st.r[j][i]);
            }
            huu[i][i] += sigma;
        }
        hxu = st.s;
    }
    let rows = st.rows as usize;
    for row in 0..NC {
        if row >= rows {
            break;
        }
        let r = rho[row];
        if r == 0.0 {
            continue;
        }
        // Rank-one updates rho_i c c', rho_i d d', rho_i c d'; a zero
        // coefficient's row / column is skipped (its products are zero: the
        // MPC's rows touch 1-3 of the n_x + n_u entries).
        let cx = &st.row_x[row];
        for i in 0..NX {
            if cx[i] == 0.0 {
                continue;
            }
            let rc = r * cx[i];
            for j in 0..NX {
                hxx[i][j] += rc * cx[j];
            }
        }
        if !terminal {
            let du = &st.du(row);
            for i in 0..NU {
                if du[i] == 0.0 {
                    continue;
                }
                let rd = r * du[i];
                for j in 0..NU {
                    huu[i][j] += rd * du[j];
                }
                for j in 0..NX {
                    hxu[j][i] += rd * cx[j];
                }
            }
        }
    }
    (hxx, huu, hxu)
}

/// In-place lower Cholesky factor of the symmetric `a`; false unless every
/// pivot exceeds `PIVOT_RELATIVE_TOLERANCE` times its original diagonal
/// entry (and is finite).
fn cholesky(a: &mut [[Real; NU]; NU]) -> bool {
    for j in 0..NU {
        let diag = a[j][j];
        let mut s = diag;
        for t in 0..j {
            s -= a[j][t] * a[j][t];
        }
        if !(s > PIVOT_RELATIVE_TOLERANCE * diag) || !s.is_finite() {
            return false;
        }
        let ljj = libm::sqrt(s);
        a[j][j] = ljj;
        for i in (j + 1)..NU {
            let mut s = a[i][j];
            for t in 0..j {
                s -= a[i][t] * a[j][t];
            }
            a[i][j] = s / ljj;
        }
        for i in 0..j {
            a[i][j] = 0.0;
        }
    }
    true
}

/// Solves L L' v = b.
fn cholesky_solve(l: &[[Real; NU]; NU], b: &[Real; NU]) -> [Real; NU] {
    let mut v = *b;
    for i in 0..NU {
        let mut s = v[i];
        for t in 0..i {
            s -= l[i][t] * v[t];
        }
        v[i] = s / l[i][i];
    }
    for i in (0..NU).rev() {
        let mut s = v[i];
        for t in (i + 1)..NU {
            s -= l[t][i] * v[t];
        }
        v[i] = s / l[i][i];
    }
    v
}

/// Computes the factorisation of the module documentation for proximal
/// weight `sigma` and per-row penalties `rho` (0 = row absent). False when a
/// pivot Quu_k is not positive definite (see [`LqpStatus::NotConvex`]).
pub fn factor(
    p: &LqpProblem,
    sigma: Real,
    rho: &[[Real; NC]; N + 1],
    f: &mut RiccatiFactor,
) -> bool {
    f.p[N] = stage_hessian(p, N, sigma, &rho[N]).0;
    for k in (0..N).rev() {
        let st = &p.stages[k];
        let pn = f.p[k + 1];
        let (hxx, huu, hxu) = stage_hessian(p, k, sigma, &rho[k]);
        // PA = P A, PB = P B, Pc = P c.
        let mut pa = [[0.0; NX]; NX];
        let mut pb = [[0.0; NU]; NX];
        let mut pc = [0.0; NX];
        for i in 0..NX {
            for t in 0..NX {
                let v = pn[i][t];
                for j in 0..NX {
                    pa[i][j] += v * st.a[t][j];
                }
                for j in 0..NU {
                    pb[i][j] += v * st.b[t][j];
                }
                pc[i] += v * st.c[t];
            }
        }
        let mut quu = huu;
        let mut qux = [[0.0; NX]; NU];
        for a in 0..NU {
            for j in 0..NU {
                let mut s = 0.0;
                for t in 0..NX {
                    s += st.b[t][a] * pb[t][j];
                }
                quu[a][j] += s;
            }
            for j in 0..NX {
                let mut s = hxu[j][a];
                for t in 0..NX {
                    s += st.b[t][a] * pa[t][j];
                }
                qux[a][j] = s;
            }
        }
        // Symmetrise Quu against rounding before factoring.
        for a in 0..NU {
            for j in 0..a {
                let m = 0.5 * (quu[a][j] + quu[j][a]);
                quu[a][j] = m;
                quu[j][a] = m;
            }
        }
        if !cholesky(&mut quu) {
            return false;
        }
        // K = -Quu^{-1} Qux, column by column.
        let mut kk = [[0.0; NX]; NU];
        for j in 0..NX {
            let mut col = [0.0; NU];
            for a in 0..NU {
                col[a] = qux[a][j];
            }
            let v = cholesky_solve(&quu, &col);
            for a in 0..NU {
                kk[a][j] = -v[a];
            }
        }
        // P_k = Hxx + A'P A + Qux'K, symmetrised.
        let mut pk = hxx;
        for i in 0..NX {
            for j in 0..NX {
                let mut s = 0.0;
                for t in 0..NX {
                    s += st.a[t][i] * pa[t][j];
                }
                for a in 0..NU {
                    s += qux[a][i] * kk[a][j];
                }
                pk[i][j] += s;
            }
        }
        for i in 0..NX {
            for j in 0..i {
                let m = 0.5 * (pk[i][j] + pk[j][i]);
                pk[i][j] = m;
                pk[j][i] = m;
            }
        }
        f.p[k] = pk;
        f.pc[k] = pc;
        f.k[k] = kk;
        f.l[k] = quu;
    }
    true
}

/// x_0 = `x0`, x_{k+1} = A_k x_k + B_k u_k + c_k.
pub fn rollout(p: &LqpProblem, u: &[[Real; NU]; N], x: &mut [[Real; NX]; N + 1]) {
    x[0] = p.x0;
    for k in 0..N {
        x[k + 1] = step(p, k, &x[k], &u[k]);
    }
}

/// A_k x + B_k u + c_k.
#[inline(always)]
fn step(p: &LqpProblem, k: usize, x: &[Real; NX], u: &[Real; NU]) -> [Real; NX] {
    let st = &p.stages[k.min(N)];
    let mut xn = st.c;
    for i in 0..NX {
        let mut s = 0.0;
        for j in 0..NX {
            s += st.a[i][j] * x[j];
        }
        for j in 0..NU {
            s += st.b[i][j] * u[j];
        }
        xn[i] += s;
    }
    xn
}

/// The linear pass and rollout of the module documentation with a
/// factorisation from [`factor`] and linear terms `gx`, `gu`: writes the
/// exact minimiser to `x`, `u`.
pub fn solve_factored(
    p: &LqpProblem,
    f: &mut RiccatiFactor,
    gx: &[[Real; NX]; N + 1],
    gu: &[[Real; NU]; N],
    x: &mut [[Real; NX]; N + 1],
    u: &mut [[Real; NU]; N],
) {
    linear_pass::<false>(p, f, gx, gu, x, u);
}

/// [`solve_factored`] for the homogeneous dynamics x_0 = 0, x_{k+1} = A_k
/// x_k + B_k u_k (c_k = 0): the step (dx, du) of a method whose iterates
/// stay on the dynamics (the interior-point method's Newton step,
/// [`super::ipm`]), computed without the cancellation of solving for the
/// new point.
pub fn solve_factored_step(
    p: &LqpProblem,
    f: &mut RiccatiFactor,
    gx: &[[Real; NX]; N + 1],
    gu: &[[Real; NU]; N],
    dx: &mut [[Real; NX]; N + 1],
    du: &mut [[Real; NU]; N],
) {
    linear_pass::<true>(p, f, gx, gu, dx, du);
}

/// The linear pass and rollout; `HOMOGENEOUS`: x_0 = 0 and c_k = 0.
fn linear_pass<const HOMOGENEOUS: bool>(
    p: &LqpProblem,
    f: &mut RiccatiFactor,
    gx: &[[Real; NX]; N + 1],
    gu: &[[Real; NU]; N],
    x: &mut [[Real; NX]; N + 1],
    u: &mut [[Real; NU]; N],
) {
    let mut pl = gx[N];
    for k in (0..N).rev() {
        let st = &p.stages[k];
        let mut w = [0.0; NX];
        for i in 0..NX {
            w[i] = if HOMOGENEOUS {
                pl[i]
            } else {
                f.pc[k][i] + pl[i]
            };
        }
        let mut qu = gu[k];
        for a in 0..NU {
            let mut s = 0.0;
            for t in 0..NX {
                s += st.b[t][a] * w[t];
            }
            qu[a] += s;
        }
        let v = cholesky_solve(&f.l[k], &qu);
        for a in 0..NU {
            f.d[k][a] = -v[a];
        }
        let kk = &f.k[k];
        for i in 0..NX {
            let mut s = gx[k][i];
            for t in 0..NX {
                s += st.a[t][i] * w[t];
            }
            for a in 0..NU {
                s += kk[a][i] * qu[a];
            }
            pl[i] = s;
        }
    }
    x[0] = if HOMOGENEOUS { [0.0; NX] } else { p.x0 };
    for k in 0..N {
        let mut uk = f.d[k];
        for a in 0..NU {
            let mut s = 0.0;
            for j in 0..NX {
                s += f.k[k][a][j] * x[k][j];
            }
            uk[a] += s;
        }
        u[k] = uk;
        x[k + 1] = if HOMOGENEOUS {
            let mut xn = [0.0; NX];
            let st = &p.stages[k];
            for i in 0..NX {
                let mut s = 0.0;
                for j in 0..NX {
                    s += st.a[i][j] * x[k][j];
                }
                for j in 0..NU {
                    s += st.b[i][j] * uk[j];
                }
                xn[i] = s;
            }
            xn
        } else {
            step(p, k, &x[k], &uk)
        };
    }
}

/// Solves the problem of [`super`] WITHOUT its inequality rows (the
/// equality-constrained LQ problem: sigma = 0, no penalties) exactly,
/// writing the minimiser to `ws.x`, `ws.u` (z and y are set to zero).
/// Returns `Solved`, `InvalidInput`, `NotConvex` or `NonFinite`.
pub fn solve_lq(p: &LqpProblem, ws: &mut LqpWorkspace) -> LqpStatus {
    if !super::valid_problem(p) {
        return LqpStatus::InvalidInput;
    }
    ws.rho_row = [[0.0; NC]; N + 1];
    if !factor(p, 0.0, &ws.rho_row, &mut ws.factor) {
        return LqpStatus::NotConvex;
    }
    for k in 0..=N {
        ws.gx[k] = p.stages[k].q_lin;
        if k < N {
            ws.gu[k] = p.stages[k].r_lin;
        }
    }
    solve_factored(p, &mut ws.factor, &ws.gx, &ws.gu, &mut ws.x, &mut ws.u);
    ws.z = [[0.0; NC]; N + 1];
    ws.y = [[0.0; NC]; N + 1];
    let finite = ws.x.iter().all(|r| r.iter().all(|v| v.is_finite()))
        && ws.u.iter().all(|r| r.iter().all(|v| v.is_finite()));
    if finite {
        LqpStatus::Solved
    } else {
        LqpStatus::NonFinite
    }
}
