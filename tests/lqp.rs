//! LQP solver (src/lqp): the Riccati step against a dense KKT solve, ADMM
//! against clarabel on random MPC-like problems, warm start, fixed
//! iterations, and robustness to invalid input. The generator and the
//! clarabel reference are shared with benches/lqp.rs.
#![allow(clippy::needless_range_loop)]
#![allow(dead_code)]

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus, ZeroConeT,
};
use lab2car::lqp::{
    objective, penalised_objective, solve, solve_lq, LqpProblem, LqpSettings, LqpStatus,
    LqpWorkspace, RowCost, LQP_N, LQP_NC, LQP_NCU, LQP_NU, LQP_NX,
};

const N: usize = LQP_N;
const NX: usize = LQP_NX;
const NU: usize = LQP_NU;
/// Number of stacked variables x_0..x_N, u_0..u_{N-1}.
const NV: usize = (N + 1) * NX + N * NU;

/// Small deterministic generator (64-bit LCG, top 53 bits).
pub struct Lcg(pub u64);
impl Lcg {
    pub fn uniform(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.uniform()
    }
    pub fn int(&mut self, lo: usize, hi: usize) -> usize {
        (lo + (self.uniform() * (hi - lo + 1) as f64) as usize).min(hi)
    }
    pub fn chance(&mut self, p: f64) -> bool {
        self.uniform() < p
    }
}

fn xi(k: usize, i: usize) -> usize {
    k * NX + i
}
fn ui(k: usize, a: usize) -> usize {
    (N + 1) * NX + k * NU + a
}

/// A random MPC-like LQP: dynamics near identity + dt * random, a random PSD
/// stage Hessian [[Q, S], [S', R]] (R + 0.1 I), a random PSD terminal Q_N,
/// and `rows_per_stage` rows (0 = random 0..=10): control boxes, state
/// boxes and general rows, with bounds placed around a random feasible
/// trajectory (so the problem is feasible), often tight enough to be active;
/// a few equality rows (involving u) and one-sided rows.
pub fn random_problem(rng: &mut Lcg, rows_per_stage: usize) -> Box<LqpProblem> {
    let mut p = Box::new(LqpProblem::zeroed());
    let dt = 0.1;
    for i in 0..NX {
        p.x0[i] = rng.range(-1.0, 1.0);
    }
    for k in 0..=N {
        let st = &mut p.stages[k];
        // Stage Hessian G G' (PSD) of size NX + NU, rank sometimes deficient.
        let rank = rng.int(2, NX + NU);
        let mut g = [[0.0; NX + NU]; NX + NU];
        for i in 0..NX + NU {
            for j in 0..rank {
                g[i][j] = rng.range(-1.0, 1.0);
            }
        }
        let cross = rng.chance(0.5);
        for i in 0..NX + NU {
            for j in 0..NX + NU {
                let mut h = 0.0;
                for t in 0..NX + NU {
                    h += g[i][t] * g[j][t];
                }
                h /= rank as f64;
                if i < NX && j < NX {
                    st.q[i][j] = h;
                } else if i >= NX && j >= NX {
                    st.r[i - NX][j - NX] = h + if i == j { 0.1 } else { 0.0 };
                } else if i < NX && cross {
                    st.s[i][j - NX] = h;
                }
            }
        }
        if !cross {
            // Without the cross term the blocks alone must be PSD: they are
            // (principal submatrices of a PSD matrix).
        }
        for i in 0..NX {
            st.q_lin[i] = rng.range(-1.0, 1.0);
            st.c[i] = dt * rng.range(-0.2, 0.2);
            for j in 0..NX {
                st.a[i][j] = if i == j { 1.0 } else { 0.0 } + dt * rng.range(-1.0, 1.0);
            }
            for a in 0..NU {
                st.b[i][a] = dt * rng.range(-1.0, 1.0);
            }
        }
        for a in 0..NU {
            st.r_lin[a] = rng.range(-1.0, 1.0);
        }
    }
    // A feasible trajectory.
    let mut uf = [[0.0; NU]; N];
    for k in 0..N {
        for a in 0..NU {
            uf[k][a] = rng.range(-0.5, 0.5);
        }
    }
    let mut xf = [[0.0; NX]; N + 1];
    xf[0] = p.x0;
    for k in 0..N {
        let st = &p.stages[k];
        for i in 0..NX {
            let mut v = st.c[i];
            for j in 0..NX {
                v += st.a[i][j] * xf[k][j];
            }
            for a in 0..NU {
                v += st.b[i][a] * uf[k][a];
            }
            xf[k + 1][i] = v;
        }
    }
    let tight = rng.range(0.02, 1.0);
    for k in 0..=N {
        let rows = if rows_per_stage > 0 {
            rows_per_stage
        } else {
            // D_k is stored for the first LQP_NCU rows: the state rows
            // after them stay fewer than n_x (more would make near-equality
            // boxes on the 6 states overdetermined, a degenerate dual).
            rng.int(0, LQP_NCU + NX - 1)
        };
        let st = &mut p.stages[k];
        st.rows = rows as u32;
        for i in 0..rows {
            let kind = rng.int(0, 3);
            let mut cx = [0.0; NX];
            let mut du = [0.0; NU];
            match kind {
                // D_k exists for the first LQP_NCU rows only.
                0 if k < N && i < LQP_NCU => du[rng.int(0, NU - 1)] = 1.0,
                0 | 1 => cx[rng.int(0, NX - 1)] = 1.0,
                _ => {
                    for j in 0..NX {
                        cx[j] = rng.range(-1.0, 1.0);
                    }
                    if k < N && i < LQP_NCU {
                        for a in 0..NU {
                            du[a] = rng.range(-1.0, 1.0);
                        }
                    }
                }
            }
            let mut v = 0.0;
            for j in 0..NX {
                v += cx[j] * xf[k][j];
            }
            if k < N {
                for a in 0..NU {
                    v += du[a] * uf[k][a];
                }
            }
            let (mut lo, mut hi) = (
                v - tight * rng.range(0.05, 1.0),
                v + tight * rng.range(0.05, 1.0),
            );
            let r = rng.uniform();
            if r < 0.1 {
                lo = f64::NEG_INFINITY;
            } else if r < 0.2 {
                hi = f64::INFINITY;
            } else if r < 0.23 && k < N && k > 0 && du.iter().any(|&d| d != 0.0) && i == 0 {
                lo = v;
                hi = v;
            } else if r < 0.25 {
                lo = f64::NEG_INFINITY;
                hi = f64::INFINITY;
            }
            st.row_x[i] = cx;
            if let Some(d) = st.row_u.get_mut(i) {
                *d = du;
            }
            st.lo[i] = lo;
            st.hi[i] = hi;
        }
    }
    p
}

/// Stacked (x, u) of a workspace.
pub fn stack(ws: &LqpWorkspace) -> Vec<f64> {
    let mut v = vec![0.0; NV];
    for k in 0..=N {
        for i in 0..NX {
            v[xi(k, i)] = ws.x[k][i];
        }
    }
    for k in 0..N {
        for a in 0..NU {
            v[ui(k, a)] = ws.u[k][a];
        }
    }
    v
}

/// A state trajectory and a control trajectory.
pub type Trajectory = (Box<[[f64; NX]; N + 1]>, Box<[[f64; NU]; N]>);

pub fn unstack(v: &[f64]) -> Trajectory {
    let mut x = Box::new([[0.0; NX]; N + 1]);
    let mut u = Box::new([[0.0; NU]; N]);
    for k in 0..=N {
        for i in 0..NX {
            x[k][i] = v[xi(k, i)];
        }
    }
    for k in 0..N {
        for a in 0..NU {
            u[k][a] = v[ui(k, a)];
        }
    }
    (x, u)
}

/// Dense Hessian (symmetric) and gradient of the stacked objective.
fn dense_cost(p: &LqpProblem) -> (Vec<Vec<f64>>, Vec<f64>) {
    let mut h = vec![vec![0.0; NV]; NV];
    let mut g = vec![0.0; NV];
    for k in 0..=N {
        let st = &p.stages[k];
        for i in 0..NX {
            g[xi(k, i)] = st.q_lin[i];
            for j in 0..NX {
                h[xi(k, i)][xi(k, j)] = 0.5 * (st.q[i][j] + st.q[j][i]);
            }
        }
        if k < N {
            for a in 0..NU {
                g[ui(k, a)] = st.r_lin[a];
                for b in 0..NU {
                    h[ui(k, a)][ui(k, b)] = 0.5 * (st.r[a][b] + st.r[b][a]);
                }
                for i in 0..NX {
                    h[xi(k, i)][ui(k, a)] = st.s[i][a];
                    h[ui(k, a)][xi(k, i)] = st.s[i][a];
                }
            }
        }
    }
    (h, g)
}

/// Equality rows E v = e: x_0 = x0, x_{k+1} - A x_k - B u_k = c_k.
fn dense_dynamics(p: &LqpProblem) -> (Vec<Vec<f64>>, Vec<f64>) {
    let mut e = vec![];
    let mut rhs = vec![];
    for i in 0..NX {
        let mut row = vec![0.0; NV];
        row[xi(0, i)] = 1.0;
        e.push(row);
        rhs.push(p.x0[i]);
    }
    for k in 0..N {
        let st = &p.stages[k];
        for i in 0..NX {
            let mut row = vec![0.0; NV];
            row[xi(k + 1, i)] = 1.0;
            for j in 0..NX {
                row[xi(k, j)] -= st.a[i][j];
            }
            for a in 0..NU {
                row[ui(k, a)] -= st.b[i][a];
            }
            e.push(row);
            rhs.push(st.c[i]);
        }
    }
    (e, rhs)
}

/// Inequality rows as (row over v, lo, hi).
fn dense_rows(p: &LqpProblem) -> Vec<(Vec<f64>, f64, f64)> {
    let mut out = vec![];
    for k in 0..=N {
        let st = &p.stages[k];
        for i in 0..st.rows as usize {
            let mut row = vec![0.0; NV];
            for j in 0..NX {
                row[xi(k, j)] = st.row_x[i][j];
            }
            if k < N {
                for a in 0..NU {
                    row[ui(k, a)] = st.du(i)[a];
                }
            }
            out.push((row, st.lo[i], st.hi[i]));
        }
    }
    out
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// Largest violation of dynamics and inequality rows at v.
pub fn violation(p: &LqpProblem, v: &[f64]) -> f64 {
    let (e, rhs) = dense_dynamics(p);
    let mut m: f64 = 0.0;
    for (row, r) in e.iter().zip(&rhs) {
        m = m.max((dot(row, v) - r).abs());
    }
    for (row, lo, hi) in dense_rows(p) {
        let a = dot(&row, v);
        m = m.max(a - hi).max(lo - a);
    }
    m
}

/// Number of inequality rows active (within 1e-6) at v.
pub fn active_rows(p: &LqpProblem, v: &[f64]) -> usize {
    dense_rows(p)
        .iter()
        .filter(|(row, lo, hi)| {
            let a = dot(row, v);
            (a - lo).abs() < 1e-6 || (a - hi).abs() < 1e-6
        })
        .count()
}

/// Solve the dense system M s = rhs by Gaussian elimination with partial
/// pivoting.
fn gauss(mut m: Vec<Vec<f64>>, mut rhs: Vec<f64>) -> Vec<f64> {
    let n = rhs.len();
    for c in 0..n {
        let piv = (c..n)
            .max_by(|&a, &b| m[a][c].abs().partial_cmp(&m[b][c].abs()).unwrap())
            .unwrap();
        m.swap(c, piv);
        rhs.swap(c, piv);
        let d = m[c][c];
        assert!(d.abs() > 1e-14, "singular KKT");
        for r in c + 1..n {
            let f = m[r][c] / d;
            if f != 0.0 {
                for j in c..n {
                    m[r][j] -= f * m[c][j];
                }
                rhs[r] -= f * rhs[c];
            }
        }
    }
    let mut s = vec![0.0; n];
    for r in (0..n).rev() {
        let mut v = rhs[r];
        for j in r + 1..n {
            v -= m[r][j] * s[j];
        }
        s[r] = v / m[r][r];
    }
    s
}

/// The equality-constrained minimiser from the full KKT system
/// [H E'; E 0] [v; mu] = [-g; e].
fn dense_kkt(p: &LqpProblem) -> Vec<f64> {
    let (h, g) = dense_cost(p);
    let (e, rhs) = dense_dynamics(p);
    let ne = rhs.len();
    let n = NV + ne;
    let mut m = vec![vec![0.0; n]; n];
    let mut b = vec![0.0; n];
    for i in 0..NV {
        m[i][..NV].copy_from_slice(&h[i]);
        b[i] = -g[i];
    }
    for (r, row) in e.iter().enumerate() {
        for j in 0..NV {
            m[NV + r][j] = row[j];
            m[j][NV + r] = row[j];
        }
        b[NV + r] = rhs[r];
    }
    gauss(m, b)[..NV].to_vec()
}

fn csc(rows: &[Vec<f64>], ncols: usize, upper: bool) -> CscMatrix<f64> {
    let (mut colptr, mut rowval, mut nzval) = (vec![0usize], vec![], vec![]);
    for j in 0..ncols {
        for (i, row) in rows.iter().enumerate() {
            if upper && i > j {
                break;
            }
            if row[j] != 0.0 {
                rowval.push(i);
                nzval.push(row[j]);
            }
        }
        colptr.push(rowval.len());
    }
    CscMatrix::new(rows.len(), ncols, colptr, rowval, nzval)
}

/// The clarabel problem data (built once, so that a benchmark can time the
/// solve including setup).
pub struct ClarabelData {
    pub p: CscMatrix<f64>,
    pub q: Vec<f64>,
    pub a: CscMatrix<f64>,
    pub b: Vec<f64>,
    pub cones: Vec<clarabel::solver::SupportedConeT<f64>>,
}

/// Variables stacked x_0..x_N, u_0..u_{N-1}; ZeroConeT rows: x_0 = x0, the
/// dynamics and equality rows (lo = hi); NonnegativeConeT rows: b - A v >= 0
/// for every finite bound.
pub fn clarabel_data(p: &LqpProblem) -> ClarabelData {
    let (h, g) = dense_cost(p);
    let (mut a, mut b) = dense_dynamics(p);
    let rows = dense_rows(p);
    for (row, lo, hi) in &rows {
        if lo == hi {
            a.push(row.clone());
            b.push(*hi);
        }
    }
    let neq = b.len();
    for (row, lo, hi) in &rows {
        if lo == hi {
            continue;
        }
        if hi.is_finite() {
            a.push(row.clone());
            b.push(*hi);
        }
        if lo.is_finite() {
            a.push(row.iter().map(|v| -v).collect());
            b.push(-lo);
        }
    }
    let nin = b.len() - neq;
    let mut cones = vec![ZeroConeT(neq)];
    if nin > 0 {
        cones.push(NonnegativeConeT(nin));
    }
    ClarabelData {
        p: csc(&h, NV, true),
        q: g,
        a: csc(&a, NV, false),
        b,
        cones,
    }
}

pub fn clarabel_solve_data(d: &ClarabelData) -> (Vec<f64>, SolverStatus, u32) {
    // Where clarabel meets only its reduced tolerances at 1e-10 (its own
    // numerics stall, e.g. on exact-penalty slacks weighted 5e4 next to
    // costs of 1), the reference is its solve at the next tolerance that
    // it meets in full (1e-8, then 1e-7: still 10x below the comparisons'
    // 1e-6).
    let mut solved = clarabel_solve_at(d, 1e-10);
    for tol in [1e-8, 1e-7] {
        if solved.1 != SolverStatus::AlmostSolved {
            break;
        }
        solved = clarabel_solve_at(d, tol);
    }
    solved
}

fn clarabel_solve_at(d: &ClarabelData, tol: f64) -> (Vec<f64>, SolverStatus, u32) {
    let settings = DefaultSettingsBuilder::default()
        .verbose(false)
        .max_iter(200)
        .tol_gap_abs(tol)
        .tol_gap_rel(tol)
        .tol_feas(tol)
        .build()
        .unwrap();
    let mut solver = DefaultSolver::new(&d.p, &d.q, &d.a, &d.b, &d.cones, settings).unwrap();
    solver.solve();
    (
        solver.solution.x.clone(),
        solver.solution.status,
        solver.solution.iterations,
    )
}

/// A QP over stacked variables v = (x_0..x_N, u_0..u_{N-1}, slacks) in
/// OSQP's form: min 1/2 v'P v + q'v s.t. l <= A v <= u (rows sparse,
/// equality rows l = u, infinite bounds allowed).
pub struct Stacked {
    /// Number of variables (NV plus the slacks).
    pub nv: usize,
    /// Upper triangle of P as (row, col, value).
    pub p: Vec<(usize, usize, f64)>,
    pub q: Vec<f64>,
    pub rows: Vec<SparseRow>,
}

/// A sparse row (column, value) with its bounds (lo, hi).
pub type SparseRow = (Vec<(usize, f64)>, f64, f64);

/// The stacked form of `p`: the dynamics as equality rows, every hard row
/// as it is, and for every penalised row explicit slacks: t >= 0,
/// t >= v - hi, t >= lo - v with cost weight_l1 t for a finite weight_l1,
/// and s >= 0, s >= v - soft_hi, s >= soft_lo - v with cost weight_l2/2 s^2
/// for the quadratic part. Its optimal value is the penalised objective.
pub fn stacked(p: &LqpProblem) -> Stacked {
    let (h, g) = dense_cost(p);
    let mut out = Stacked {
        nv: NV,
        p: vec![],
        q: g,
        rows: vec![],
    };
    for i in 0..NV {
        for j in i..NV {
            if h[i][j] != 0.0 {
                out.p.push((i, j, h[i][j]));
            }
        }
    }
    let (e, rhs) = dense_dynamics(p);
    for (row, r) in e.iter().zip(&rhs) {
        let sparse = row
            .iter()
            .enumerate()
            .filter(|(_, v)| **v != 0.0)
            .map(|(j, v)| (j, *v))
            .collect();
        out.rows.push((sparse, *r, *r));
    }
    let inf = f64::INFINITY;
    for k in 0..=N {
        let st = &p.stages[k];
        for i in 0..st.rows as usize {
            let mut row = vec![];
            for j in 0..NX {
                if st.row_x[i][j] != 0.0 {
                    row.push((xi(k, j), st.row_x[i][j]));
                }
            }
            if k < N {
                for a in 0..NU {
                    if st.du(i)[a] != 0.0 {
                        row.push((ui(k, a), st.du(i)[a]));
                    }
                }
            }
            let (lo, hi, sl, sh, w1, w2) = (
                st.lo[i],
                st.hi[i],
                st.soft_lo[i],
                st.soft_hi[i],
                st.weight_l1[i],
                st.weight_l2[i],
            );
            let boxed = lo > -inf || hi < inf;
            if w1 == inf {
                if boxed {
                    out.rows.push((row.clone(), lo, hi));
                }
            } else if w1 > 0.0 && boxed {
                let t = out.nv;
                out.nv += 1;
                out.q.push(w1);
                out.rows.push((vec![(t, 1.0)], 0.0, inf));
                let mut r = row.clone();
                r.push((t, -1.0));
                if hi < inf {
                    out.rows.push((r.clone(), -inf, hi));
                }
                let mut r = row.clone();
                r.push((t, 1.0));
                if lo > -inf {
                    out.rows.push((r, lo, inf));
                }
            }
            if w2 > 0.0 && (sl > -inf || sh < inf) {
                let sv = out.nv;
                out.nv += 1;
                out.q.push(0.0);
                out.p.push((sv, sv, w2));
                out.rows.push((vec![(sv, 1.0)], 0.0, inf));
                let mut r = row.clone();
                r.push((sv, -1.0));
                if sh < inf {
                    out.rows.push((r, -inf, sh));
                }
                let mut r = row;
                r.push((sv, 1.0));
                if sl > -inf {
                    out.rows.push((r, sl, inf));
                }
            }
        }
    }
    out
}

/// Clarabel data of a [`Stacked`] QP: equality rows in a ZeroConeT, every
/// finite side of the others as b - A v >= 0.
pub fn clarabel_stacked(q: &Stacked) -> ClarabelData {
    let (mut ai, mut aj, mut av, mut b) = (vec![], vec![], vec![], vec![]);
    let mut push = |row: &[(usize, f64)], sign: f64, rhs: f64, b: &mut Vec<f64>| {
        let r = b.len();
        for &(j, v) in row {
            ai.push(r);
            aj.push(j);
            av.push(sign * v);
        }
        b.push(sign * rhs);
    };
    for (row, lo, hi) in &q.rows {
        if lo == hi {
            push(row, 1.0, *hi, &mut b);
        }
    }
    let neq = b.len();
    for (row, lo, hi) in &q.rows {
        if lo == hi {
            continue;
        }
        if hi.is_finite() {
            push(row, 1.0, *hi, &mut b);
        }
        if lo.is_finite() {
            push(row, -1.0, *lo, &mut b);
        }
    }
    let nin = b.len() - neq;
    let mut cones = vec![ZeroConeT(neq)];
    if nin > 0 {
        cones.push(NonnegativeConeT(nin));
    }
    let (pi, pj, pv) = (
        q.p.iter().map(|t| t.0).collect(),
        q.p.iter().map(|t| t.1).collect(),
        q.p.iter().map(|t| t.2).collect(),
    );
    ClarabelData {
        p: CscMatrix::new_from_triplets(q.nv, q.nv, pi, pj, pv),
        q: q.q.clone(),
        a: CscMatrix::new_from_triplets(b.len(), q.nv, ai, aj, av),
        b,
        cones,
    }
}

/// Jacobian of the Frenet kinematic bicycle (DESIGN.md) at (n, omega, v,
/// beta) with curvature kappa and wheelbase l, state [s, n, omega, v, a,
/// beta]: (J_x, J_u).
fn bicycle_jacobian(
    n: f64,
    om: f64,
    v: f64,
    be: f64,
    kappa: f64,
    l: f64,
) -> ([[f64; NX]; NX], [[f64; NU]; NX]) {
    let den = 1.0 - kappa * n;
    let (c, s) = (om.cos(), om.sin());
    let mut j = [[0.0; NX]; NX];
    // ds/dt = v cos(om) / den.
    j[0][1] = v * c * kappa / (den * den);
    j[0][2] = -v * s / den;
    j[0][3] = c / den;
    // dn/dt = v sin(om).
    j[1][2] = v * c;
    j[1][3] = s;
    // domega/dt = v tan(beta) / l - kappa ds/dt.
    j[2][1] = -kappa * j[0][1];
    j[2][2] = -kappa * j[0][2];
    j[2][3] = be.tan() / l - kappa * j[0][3];
    j[2][5] = v / (l * be.cos() * be.cos());
    // dv/dt = a.
    j[3][4] = 1.0;
    let mut b = [[0.0; NU]; NX];
    b[4][0] = 1.0;
    b[5][1] = 1.0;
    (j, b)
}

/// How the rows of [`mpc_problem`] are penalised.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Rows {
    /// Every row hard, bounds feasible (the tube contains the start with a
    /// margin): the problem OSQP and clarabel can take as it is.
    Hard,
    /// The MPC's mix: actuator boxes hard; speed row with an L1 lower bound
    /// and a quadratic speed limit; L1 stop row; hard tube rows as L1 rows
    /// (sometimes narrower than the car, or excluding the start); soft tube
    /// rows quadratic.
    Penalised,
}

/// A random SQP subproblem of the MPC (N = 40, dt = 0.2, deviations from a
/// nominal trajectory): the bicycle linearised at a random nominal state
/// (Euler), tracking costs with a lateral and speed reference, jerk and
/// steer-rate costs, and up to 21 rows per stage: jerk, steer rate,
/// acceleration and steering boxes (hard), a speed row, a stop row on s,
/// three rows on combinations of omega and beta (lateral comfort, quadratic
/// when penalised), and 12 tube rows n + d omega for 6 body offsets d
/// (left and right).
pub fn mpc_problem(rng: &mut Lcg, rows: Rows) -> Box<LqpProblem> {
    let mut p = Box::new(LqpProblem::zeroed());
    let dt = 0.2;
    let wheelbase = 2.85;
    let v_nom = rng.range(3.0, 15.0);
    let kappa = rng.range(-0.05, 0.05);
    let om_nom = rng.range(-0.1, 0.1);
    let be_nom = rng.range(-0.05, 0.05);
    let n_nom = rng.range(-0.5, 0.5);
    let penal = rows == Rows::Penalised;
    p.x0 = [
        0.0,
        rng.range(-0.5, 0.5),
        rng.range(-0.05, 0.05),
        rng.range(-1.0, 1.0),
        rng.range(-0.5, 0.5),
        rng.range(-0.03, 0.03),
    ];
    let qw = [
        rng.range(0.0, 0.05),
        rng.range(0.5, 2.0),
        rng.range(0.1, 1.0),
        rng.range(0.2, 1.0),
        rng.range(0.0, 0.2),
        rng.range(0.0, 0.5),
    ];
    let rw = [rng.range(0.05, 0.2), rng.range(0.5, 2.0)];
    let n_amp = rng.range(0.0, 2.0);
    let n_phase = rng.range(0.0, 6.0);
    let v_ref = rng.range(-2.0, 2.0);
    // Tube: base width and an obstacle bump from one side over a window.
    let (half, bump) = if penal {
        (rng.range(1.8, 3.0), rng.range(0.0, 3.5))
    } else {
        (rng.range(2.5, 3.0), rng.range(0.0, 1.0))
    };
    let (w0, w1) = {
        let a = rng.int(2, N - 5);
        (a, rng.int(a + 2, N))
    };
    let bump_left = rng.chance(0.5);
    let car_half = 0.95;
    let l1_tube = rng.range(10.0, 1000.0);
    let l2_tube = rng.range(0.5, 50.0);
    let start_outside = penal && rng.chance(0.3);
    let stop_at = if rng.chance(0.5) {
        rng.range(10.0, 120.0)
    } else {
        f64::INFINITY
    };
    for k in 0..=N {
        let st = &mut p.stages[k];
        let ka = kappa + 0.01 * (0.3 * k as f64).sin();
        let (j, bu) = bicycle_jacobian(n_nom, om_nom, v_nom, be_nom, ka, wheelbase);
        for i in 0..NX {
            for t in 0..NX {
                st.a[i][t] = if i == t { 1.0 } else { 0.0 } + dt * j[i][t];
            }
            for a in 0..NU {
                st.b[i][a] = dt * bu[i][a];
            }
            st.c[i] = dt * rng.range(-0.02, 0.02);
        }
        let terminal = if k == N { 5.0 } else { 1.0 };
        let mut xref = [0.0; NX];
        xref[1] = n_amp * (0.15 * k as f64 + n_phase).sin();
        xref[3] = v_ref;
        for i in 0..NX {
            st.q[i][i] = terminal * qw[i];
            st.q_lin[i] = -terminal * qw[i] * xref[i];
        }
        st.r = [[rw[0], 0.0], [0.0, rw[1]]];
        let mut row = 0;
        let mut add = |st: &mut lab2car::lqp::LqpStage, cx: [f64; NX], du: [f64; NU], lo, hi| {
            st.row_x[row] = cx;
            match st.row_u.get_mut(row) {
                Some(d) => *d = du,
                None => assert!(du == [0.0; NU], "control coefficients past LQP_NCU"),
            }
            st.lo[row] = lo;
            st.hi[row] = hi;
            row += 1;
            row - 1
        };
        let e = |i: usize| {
            let mut v = [0.0; NX];
            v[i] = 1.0;
            v
        };
        if k < N {
            add(st, [0.0; NX], [1.0, 0.0], -2.0, 2.0);
            add(st, [0.0; NX], [0.0, 1.0], -0.3, 0.3);
        }
        add(st, e(4), [0.0; NU], -3.0, 2.0);
        add(st, e(5), [0.0; NU], -0.5 - be_nom, 0.5 - be_nom);
        // Speed: v_nom + dv >= 0; when penalised L1 there, quadratic above
        // the limit.
        let i = add(st, e(3), [0.0; NU], -v_nom, f64::INFINITY);
        if penal {
            st.weight_l1[i] = 100.0;
            st.soft_hi[i] = rng.range(-1.0, 2.0);
            st.weight_l2[i] = 10.0;
        }
        // Stop row: s <= stop - nominal progress.
        let s_nom = v_nom * dt * k as f64;
        let i = add(st, e(0), [0.0; NU], f64::NEG_INFINITY, stop_at - s_nom);
        if penal {
            st.weight_l1[i] = 50.0;
        } else if stop_at < v_nom * dt * N as f64 {
            // Hard: only a stop beyond the nominal end (always reachable).
            st.hi[i] = f64::INFINITY;
        }
        // Lateral comfort rows on omega and beta.
        for (cx, lim) in [
            ([0.0, 0.0, 1.0, 0.0, 0.0, 0.0], 0.3),
            ([0.0, 0.0, 0.0, 0.0, 0.0, v_nom / wheelbase], 0.6),
            ([0.0, 0.0, 1.0, 0.0, 0.0, 0.5], 0.4),
        ] {
            let i = add(st, cx, [0.0; NU], -lim, lim);
            if penal && rng.chance(0.5) {
                st.lo[i] = f64::NEG_INFINITY;
                st.hi[i] = f64::INFINITY;
                st.soft_lo[i] = -0.5 * lim;
                st.soft_hi[i] = 0.5 * lim;
                st.weight_l2[i] = rng.range(1.0, 100.0);
            }
        }
        // Tube rows n + d omega (d from rear to front bumper), deviations.
        let mut left = half - n_nom;
        let mut right = -half - n_nom;
        if k >= w0 && k <= w1 {
            if bump_left {
                left -= bump;
            } else {
                right += bump;
            }
        }
        if start_outside && k <= 2 {
            if p.x0[1] > 0.0 {
                left = p.x0[1] - 0.5 + car_half;
            } else {
                right = p.x0[1] + 0.5 - car_half;
            }
        }
        for d in [-1.0, 0.0, 1.0, 2.0, 3.0, 3.9] {
            let cx = [0.0, 1.0, d, 0.0, 0.0, 0.0];
            let a = add(st, cx, [0.0; NU], f64::NEG_INFINITY, left - car_half);
            let b = add(st, cx, [0.0; NU], right + car_half, f64::INFINITY);
            if penal {
                for i in [a, b] {
                    st.weight_l1[i] = l1_tube;
                    // Soft tube: 0.3 m inside the hard one.
                    st.soft_lo[i] = right + car_half + 0.3;
                    st.soft_hi[i] = left - car_half - 0.3;
                    st.weight_l2[i] = if st.soft_lo[i] <= st.soft_hi[i] {
                        l2_tube
                    } else {
                        st.soft_lo[i] = f64::NEG_INFINITY;
                        st.soft_hi[i] = f64::INFINITY;
                        0.0
                    };
                }
            }
        }
        st.rows = row as u32;
    }
    p
}

/// The penalised objective and the largest penalised-row slack of a
/// stacked solution.
pub fn penalised_reference(p: &LqpProblem, v: &[f64]) -> f64 {
    let (x, u) = unstack(&v[..NV]);
    penalised_objective(p, &x, &u)
}

/// Settings of the accuracy tests: eps 1e-5 and polish.
pub fn tight_settings() -> LqpSettings {
    LqpSettings {
        eps_abs: 1e-5,
        eps_rel: 1e-5,
        max_iterations: 20000,
        ..LqpSettings::defaults()
    }
}

#[test]
fn riccati_matches_dense_kkt() {
    let mut rng = Lcg(0x1a9);
    let mut ws = Box::new(LqpWorkspace::new());
    for case in 0..3 {
        let mut p = random_problem(&mut rng, 0);
        if case == 2 {
            // Asymmetric Q and R: only the symmetric parts matter.
            for st in p.stages.iter_mut() {
                st.q[0][1] += 0.3;
                st.q[1][0] -= 0.3;
                st.r[0][1] += 0.2;
                st.r[1][0] -= 0.2;
            }
        }
        assert_eq!(solve_lq(&p, &mut ws), LqpStatus::Solved);
        let ours = stack(&ws);
        let dense = dense_kkt(&p);
        let scale = dense.iter().fold(1.0f64, |m, v| m.max(v.abs()));
        let err = ours
            .iter()
            .zip(&dense)
            .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()))
            / scale;
        println!("case {case}: Riccati vs dense KKT max rel error {err:.2e}");
        assert!(err < 1e-9, "error {err}");
        // ADMM with every row removed is the same problem.
        for st in p.stages.iter_mut() {
            st.rows = 0;
        }
        let info = solve(&p, &tight_settings(), &mut ws, false);
        assert_eq!(info.status, LqpStatus::Solved);
        let admm = stack(&ws);
        let err2 = admm
            .iter()
            .zip(&dense)
            .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()))
            / scale;
        assert!(err2 < 1e-6, "ADMM without rows: error {err2}");
    }
}

#[test]
fn admm_matches_clarabel_on_random_problems() {
    let mut rng = Lcg(0xc0ffee);
    let mut ws = Box::new(LqpWorkspace::new());
    let s = tight_settings();
    let (mut worst_obj, mut worst_viol) = (0.0f64, 0.0f64);
    let (mut with_active, mut iters, mut max_iters, mut polished, mut refac) = (0, 0u64, 0, 0, 0);
    let mut total_active = 0usize;
    let mut total_rows = 0usize;
    let cases = 200;
    let mut unpolished = 0;
    for case in 0..cases {
        let p = random_problem(&mut rng, 0);
        let (xr, st, _) = clarabel_solve_data(&clarabel_data(&p));
        assert_eq!(st, SolverStatus::Solved, "clarabel failed on case {case}");
        let info = solve(&p, &s, &mut ws, false);
        assert_eq!(info.status, LqpStatus::Solved, "case {case}: {info:?}");
        let ours = stack(&ws);
        let (xc, uc) = unstack(&xr);
        let f_ref = objective(&p, &xc, &uc);
        let f = objective(&p, &ws.x, &ws.u);
        assert_eq!(f, info.objective);
        assert_eq!(f, penalised_objective(&p, &ws.x, &ws.u));
        assert_eq!((info.penalty, info.max_slack), (0.0, 0.0));
        let rel = (f - f_ref).abs() / f_ref.abs().max(1.0);
        let viol = violation(&p, &ours);
        worst_obj = worst_obj.max(rel);
        worst_viol = worst_viol.max(viol);
        let act = active_rows(&p, &xr);
        total_active += act;
        total_rows += dense_rows(&p).len();
        with_active += (act > 0) as usize;
        iters += info.iterations as u64;
        max_iters = max_iters.max(info.iterations);
        polished += info.polished as usize;
        refac += info.refactorisations;
        if info.polished {
            assert!(viol < 1e-6, "case {case}: violation {viol} ({info:?})");
            assert!(
                rel < 1e-6,
                "case {case}: objective {f} vs {f_ref} ({info:?})"
            );
        } else {
            // The polish gave out (a degenerate guessed active set: state
            // rows only beyond the first LQP_NCU, several on one state):
            // the iterate is ADMM's own, accurate to its residual test
            // (eps 1e-5 absolute and relative).
            unpolished += 1;
            assert!(viol < 1e-4, "case {case}: violation {viol} ({info:?})");
            assert!(
                rel < 1e-4,
                "case {case}: objective {f} vs {f_ref} ({info:?})"
            );
        }
    }
    println!(
        "{cases} problems: worst objective rel error {worst_obj:.2e}, worst violation {worst_viol:.2e}, \
         mean iterations {:.1}, max {max_iters}, polished {polished}, refactorisations {refac}, \
         problems with active rows {with_active} ({:.0} %), active rows {total_active} / {total_rows}",
        iters as f64 / cases as f64,
        100.0 * with_active as f64 / cases as f64
    );
    println!("{unpolished} of {cases} unpolished (checked at the ADMM's own tolerance)");
    assert!(with_active * 10 >= cases * 3);
    assert!(
        unpolished * 50 <= cases,
        "{unpolished} of {cases} unpolished"
    );
}

#[test]
fn default_tolerance_is_close_to_clarabel() {
    let mut rng = Lcg(0xd1f);
    let mut ws = Box::new(LqpWorkspace::new());
    let mut no_polish = LqpSettings::defaults();
    no_polish.polish = false;
    for _ in 0..20 {
        let p = random_problem(&mut rng, 10);
        let (xr, _, _) = clarabel_solve_data(&clarabel_data(&p));
        let (xc, uc) = unstack(&xr);
        let f_ref = objective(&p, &xc, &uc);
        let info = solve(&p, &no_polish, &mut ws, false);
        assert_eq!(info.status, LqpStatus::Solved);
        let rel = (info.objective - f_ref).abs() / f_ref.abs().max(1.0);
        assert!(rel < 0.1, "{rel}");
    }
}

#[test]
fn warm_start_from_solution_converges_at_once() {
    let mut rng = Lcg(0x3a3);
    let mut ws = Box::new(LqpWorkspace::new());
    let s = tight_settings();
    let mut worst = 0;
    for _ in 0..20 {
        let p = random_problem(&mut rng, 10);
        let cold = solve(&p, &s, &mut ws, false);
        assert_eq!(cold.status, LqpStatus::Solved);
        let f_cold = cold.objective;
        let warm = solve(&p, &s, &mut ws, true);
        assert_eq!(warm.status, LqpStatus::Solved);
        // Within the tolerance (an unpolished cold solution moves a little).
        assert!((warm.objective - f_cold).abs() <= 1e-4 * f_cold.abs().max(1.0));
        assert!(warm.iterations * 5 <= cold.iterations.max(5));
        worst = worst.max(warm.iterations);
    }
    println!("warm start from the solution: at most {worst} iterations");
    assert!(worst <= 3);
}

#[test]
fn fixed_iterations_runs_the_cap() {
    let mut rng = Lcg(0xf1);
    let mut ws = Box::new(LqpWorkspace::new());
    let p = random_problem(&mut rng, 10);
    let free = solve(&p, &LqpSettings::defaults(), &mut ws, false);
    assert_eq!(free.status, LqpStatus::Solved);
    for cap in [1, 7, free.iterations + 50] {
        let s = LqpSettings {
            max_iterations: cap,
            fixed_iterations: true,
            ..LqpSettings::defaults()
        };
        let info = solve(&p, &s, &mut ws, false);
        assert_eq!(info.iterations, cap);
        if cap > free.iterations + 10 {
            assert_eq!(info.status, LqpStatus::Solved);
        }
    }
    // Without the flag a cap below the need returns MaxIterations.
    let s = LqpSettings {
        max_iterations: 3,
        ..LqpSettings::defaults()
    };
    let info = solve(&p, &s, &mut ws, false);
    assert_eq!(
        (info.status, info.iterations),
        (LqpStatus::MaxIterations, 3)
    );
    assert!(info.objective.is_finite());
}

#[test]
fn deterministic() {
    let mut rng = Lcg(0xde7);
    let p = random_problem(&mut rng, 10);
    let mut a = Box::new(LqpWorkspace::new());
    let mut b = Box::new(LqpWorkspace::new());
    let ia = solve(&p, &LqpSettings::defaults(), &mut a, false);
    let ib = solve(&p, &LqpSettings::defaults(), &mut b, false);
    assert_eq!(ia.objective.to_bits(), ib.objective.to_bits());
    assert_eq!(stack(&a), stack(&b));
}

#[test]
fn infeasible_problem_is_detected() {
    let mut rng = Lcg(0x1f);
    let mut p = random_problem(&mut rng, 0);
    // u_5[0] in [1, 2] and in [-2, -1].
    let st = &mut p.stages[5];
    st.rows = 2;
    st.row_x[0] = [0.0; NX];
    st.row_x[1] = [0.0; NX];
    st.row_u[0] = [1.0, 0.0];
    st.row_u[1] = [1.0, 0.0];
    (st.lo[0], st.hi[0]) = (1.0, 2.0);
    (st.lo[1], st.hi[1]) = (-2.0, -1.0);
    let mut ws = Box::new(LqpWorkspace::new());
    let info = solve(&p, &LqpSettings::defaults(), &mut ws, false);
    assert_eq!(info.status, LqpStatus::PrimalInfeasible, "{info:?}");
}

#[test]
fn invalid_inputs_give_statuses() {
    let mut rng = Lcg(0xbad);
    let base = random_problem(&mut rng, 10);
    let s = LqpSettings::defaults();
    let mut ws = Box::new(LqpWorkspace::new());
    let check = |p: &LqpProblem, s: &LqpSettings, want: LqpStatus, ws: &mut LqpWorkspace| {
        let info = solve(p, s, ws, false);
        assert_eq!(info.status, want);
    };
    let mut p = base.clone();
    p.x0[3] = f64::NAN;
    check(&p, &s, LqpStatus::InvalidInput, &mut ws);
    assert_eq!(solve_lq(&p, &mut ws), LqpStatus::InvalidInput);
    let mut p = base.clone();
    p.stages[7].a[1][2] = f64::INFINITY;
    check(&p, &s, LqpStatus::InvalidInput, &mut ws);
    let mut p = base.clone();
    p.stages[3].lo[0] = 2.0;
    p.stages[3].hi[0] = 1.0;
    check(&p, &s, LqpStatus::InvalidInput, &mut ws);
    let mut p = base.clone();
    p.stages[3].hi[1] = f64::NAN;
    check(&p, &s, LqpStatus::InvalidInput, &mut ws);
    for edit in 0..5 {
        let mut p = base.clone();
        let st = &mut p.stages[4];
        match edit {
            0 => (st.soft_lo[1], st.soft_hi[1]) = (1.0, 0.0),
            1 => st.weight_l1[2] = -1.0,
            2 => st.weight_l2[0] = f64::NAN,
            3 => st.weight_l2[0] = 1e13,
            _ => st.soft_lo[3] = f64::INFINITY,
        }
        check(&p, &s, LqpStatus::InvalidInput, &mut ws);
    }
    let mut p = base.clone();
    p.stages[N].rows = LQP_NC as u32 + 1;
    check(&p, &s, LqpStatus::InvalidInput, &mut ws);
    let mut p = base.clone();
    p.stages[9].r = [[0.0; NU]; NU];
    p.stages[9].s = [[0.0; NU]; NX];
    p.stages[9].b = [[0.0; NU]; NX];
    for st in p.stages.iter_mut() {
        st.rows = 0;
    }
    let bad_sigma = LqpSettings { sigma: 0.0, ..s };
    check(&p, &bad_sigma, LqpStatus::NotConvex, &mut ws);
    assert_eq!(solve_lq(&p, &mut ws), LqpStatus::NotConvex);
    let mut p = base.clone();
    p.stages[0].r[1][1] = -5.0;
    check(&p, &s, LqpStatus::NotConvex, &mut ws);
    for bad in [
        LqpSettings { alpha: 2.0, ..s },
        LqpSettings { rho: 0.0, ..s },
        LqpSettings {
            eps_abs: f64::NAN,
            ..s
        },
        LqpSettings {
            max_iterations: 0,
            ..s
        },
        LqpSettings { sigma: -1.0, ..s },
    ] {
        check(&base, &bad, LqpStatus::InvalidInput, &mut ws);
    }
    ws.y[4][2] = f64::NAN;
    assert_eq!(
        solve(&base, &s, &mut ws, true).status,
        LqpStatus::InvalidInput
    );
    // Huge data: some status, never a panic.
    let mut p = base.clone();
    p.stages[2].q_lin[0] = 1e300;
    p.stages[2].q[0][0] = 1e300;
    let info = solve(&p, &s, &mut ws, false);
    println!("huge data: {:?}", info.status);
}

#[test]
fn sizes() {
    println!(
        "size_of LqpProblem {} B, LqpWorkspace {} B",
        std::mem::size_of::<LqpProblem>(),
        std::mem::size_of::<LqpWorkspace>()
    );
}

mod robustness {
    use super::*;
    use proptest::prelude::*;

    fn value() -> impl Strategy<Value = f64> {
        prop_oneof![
            Just(f64::NAN),
            Just(f64::INFINITY),
            Just(f64::NEG_INFINITY),
            Just(0.0),
            Just(1e300),
            Just(-1e300),
            -1e6..1e6f64,
        ]
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(48))]
        #[test]
        fn arbitrary_values_never_panic(
            seed in 0u64..1000,
            edits in proptest::collection::vec((0usize..=N, 0usize..16, 0usize..LQP_NC, 0usize..16, value()), 1..6),
            rows in 0u32..20,
            warm in any::<bool>(),
        ) {
            let mut rng = Lcg(seed);
            let mut p = if seed % 2 == 0 {
                random_problem(&mut rng, 4)
            } else {
                mpc_problem(&mut rng, Rows::Penalised)
            };
            p.stages[seed as usize % (N + 1)].rows = rows;
            for (k, field, i, j, v) in edits {
                let st = &mut p.stages[k];
                let (i6, j6, i2, j2) = (i % NX, j % NX, i % NU, j % NU);
                match field {
                    0 => st.q[i6][j6] = v,
                    1 => st.q_lin[i6] = v,
                    2 => st.r[i2][j2] = v,
                    3 => st.r_lin[i2] = v,
                    4 => st.s[i6][j2] = v,
                    5 => st.a[i6][j6] = v,
                    6 => st.b[i6][j2] = v,
                    7 => st.c[i6] = v,
                    8 => st.row_x[i][j6] = v,
                    9 => st.row_u[i % LQP_NCU][j2] = v,
                    10 => st.lo[i] = v,
                    11 => st.hi[i] = v,
                    12 => st.soft_lo[i] = v,
                    13 => st.soft_hi[i] = v,
                    14 => st.weight_l1[i] = v.abs(),
                    _ => st.weight_l2[i] = v,
                }
            }
            let s = LqpSettings { max_iterations: 300, ..LqpSettings::defaults() };
            let mut ws = Box::new(LqpWorkspace::new());
            let info = solve(&p, &s, &mut ws, warm);
            if info.status == LqpStatus::Solved {
                prop_assert!(info.objective.is_finite());
            }
            let _ = solve_lq(&p, &mut ws);
        }
    }
}

/// Settings of the penalised accuracy tests: eps 1e-7 and polish.
pub fn tighter_settings() -> LqpSettings {
    LqpSettings {
        eps_abs: 1e-7,
        eps_rel: 1e-7,
        max_iterations: 40000,
        ..LqpSettings::defaults()
    }
}

#[test]
fn penalised_rows_match_clarabel_with_explicit_slacks() {
    let mut rng = Lcg(0x5_1ac);
    let mut ws = Box::new(LqpWorkspace::new());
    let s = tighter_settings();
    let cases = 200;
    let (mut worst_obj, mut worst_x, mut worst_viol) = (0.0f64, 0.0f64, 0.0f64);
    let (mut with_slack, mut polished, mut iters, mut max_iters) = (0, 0, 0u64, 0);
    let mut failed = 0;
    for case in 0..cases {
        let p = mpc_problem(&mut rng, Rows::Penalised);
        let q = stacked(&p);
        let (xr, st, _) = clarabel_solve_data(&clarabel_stacked(&q));
        assert_eq!(st, SolverStatus::Solved, "clarabel failed on case {case}");
        let f_ref = penalised_reference(&p, &xr);
        let info = solve(&p, &s, &mut ws, false);
        assert_eq!(info.objective, penalised_objective(&p, &ws.x, &ws.u));
        if info.status != LqpStatus::Solved {
            // ADMM stalls on a few degenerate instances (several of the 6
            // nearly collinear tube rows of a stage on a kink at once, where
            // the polish's equality system is inconsistent): the best
            // iterate at the cap must still be close.
            assert_eq!(
                info.status,
                LqpStatus::MaxIterations,
                "case {case}: {info:?}"
            );
            let rel = (info.objective - f_ref).abs() / f_ref.abs().max(1.0);
            println!(
                "case {case}: not converged at the cap: objective rel error {rel:.1e}, \
                 residuals {:.1e} {:.1e}",
                info.primal_residual, info.dual_residual
            );
            assert!(rel <= 1e-4, "case {case}: {info:?} vs {f_ref}");
            failed += 1;
            continue;
        }
        let ours = stack(&ws);
        let rel = (info.objective - f_ref).abs() / f_ref.abs().max(1.0);
        let scale = xr[..NV].iter().fold(1.0f64, |m, v| m.max(v.abs()));
        let dx = ours
            .iter()
            .zip(&xr[..NV])
            .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()))
            / scale;
        // Hard rows (weight_l1 = inf) only.
        let mut viol: f64 = 0.0;
        for k in 0..=N {
            let st = &p.stages[k];
            for i in 0..st.rows as usize {
                if st.weight_l1[i] != f64::INFINITY {
                    continue;
                }
                let mut v: f64 = (0..NX).map(|j| st.row_x[i][j] * ws.x[k][j]).sum();
                if k < N {
                    v += (0..NU).map(|a| st.du(i)[a] * ws.u[k][a]).sum::<f64>();
                }
                viol = viol.max(v - st.hi[i]).max(st.lo[i] - v);
            }
        }
        worst_obj = worst_obj.max(rel);
        worst_x = worst_x.max(dx);
        worst_viol = worst_viol.max(viol);
        with_slack += (info.max_slack > 1e-6) as usize;
        polished += info.polished as usize;
        iters += info.iterations as u64;
        max_iters = max_iters.max(info.iterations);
        assert!(
            rel <= 1e-6,
            "case {case}: objective {} vs {f_ref}",
            info.objective
        );
        assert!(dx <= 1e-4, "case {case}: solution distance {dx}");
        assert!(viol <= 1e-6, "case {case}: hard violation {viol}");
    }
    println!(
        "{cases} penalised MPC problems: worst objective rel error {worst_obj:.2e}, worst solution \
         distance {worst_x:.2e}, worst hard violation {worst_viol:.2e}, with slack > 0 {with_slack} \
         ({:.0} %), polished {polished}, mean iterations {:.1}, max {max_iters}, not converged \
         {failed}",
        100.0 * with_slack as f64 / cases as f64,
        iters as f64 / cases as f64
    );
    assert!(with_slack * 10 >= cases * 3);
    assert!(failed * 50 <= cases, "{failed} not converged");
}

#[test]
fn hard_mpc_problems_match_clarabel() {
    let mut rng = Lcg(0x4a7d);
    let mut ws = Box::new(LqpWorkspace::new());
    let s = tighter_settings();
    let mut worst: f64 = 0.0;
    for case in 0..20 {
        let p = mpc_problem(&mut rng, Rows::Hard);
        let (xr, st, _) = clarabel_solve_data(&clarabel_stacked(&stacked(&p)));
        assert_eq!(st, SolverStatus::Solved, "clarabel failed on case {case}");
        let f_ref = penalised_reference(&p, &xr);
        let info = solve(&p, &s, &mut ws, false);
        assert_eq!(info.status, LqpStatus::Solved, "case {case}: {info:?}");
        assert_eq!((info.penalty, info.max_slack), (0.0, 0.0));
        let rel = (info.objective - f_ref).abs() / f_ref.abs().max(1.0);
        worst = worst.max(rel);
        assert!(rel <= 1e-6, "case {case}: {} vs {f_ref}", info.objective);
    }
    println!("hard MPC problems: worst objective rel error {worst:.2e}");
}

/// min sum_k 1/2 |u_k|^2 with x = 0 (A = I, B = 0, c = 0, Q = 0) and two
/// rows on u_5[0] at stage 5.
fn tiny_two_row_problem(rows: [(f64, f64); 2]) -> Box<LqpProblem> {
    let mut p = Box::new(LqpProblem::zeroed());
    for st in p.stages.iter_mut() {
        st.r = [[1.0, 0.0], [0.0, 1.0]];
        for i in 0..NX {
            st.a[i][i] = 1.0;
        }
    }
    let st = &mut p.stages[5];
    st.rows = 2;
    for (i, (lo, hi)) in rows.into_iter().enumerate() {
        st.row_u[i] = [1.0, 0.0];
        st.lo[i] = lo;
        st.hi[i] = hi;
    }
    p
}

#[test]
fn exact_penalty_makes_an_infeasible_problem_solvable() {
    let s = LqpSettings {
        eps_abs: 1e-8,
        eps_rel: 1e-8,
        ..LqpSettings::defaults()
    };
    let mut ws = Box::new(LqpWorkspace::new());
    // u in [1, 2] and u in [-2, -1]: infeasible when hard.
    let mut p = tiny_two_row_problem([(1.0, 2.0), (-2.0, -1.0)]);
    let info = solve(&p, &s, &mut ws, false);
    assert_eq!(info.status, LqpStatus::PrimalInfeasible, "{info:?}");
    // Weights 3 and 1: min u^2/2 + 3 dist(u, [1, 2]) + dist(u, [-2, -1]).
    // On (-1, 1) the derivative is u - 3 + 1 < 0, at u = 1 the
    // subdifferential [1 - 3 + 1, 1 + 1] contains 0: u = 1, slack 2
    // (second row), objective 1/2 + 2.
    p.stages[5].weight_l1[0] = 3.0;
    p.stages[5].weight_l1[1] = 1.0;
    let info = solve(&p, &s, &mut ws, false);
    assert_eq!(info.status, LqpStatus::Solved, "{info:?}");
    println!("L1 case: {info:?}, u = {:?}", ws.u[5]);
    assert!((ws.u[5][0] - 1.0).abs() < 1e-9, "u = {:?}", ws.u[5]);
    assert!((info.max_slack - 2.0).abs() < 1e-9, "{info:?}");
    assert!((info.objective - 2.5).abs() < 1e-9, "{info:?}");
    assert!((info.penalty - 2.0).abs() < 1e-9, "{info:?}");
    // Only the first row hard: u = 1 is still the minimiser; the
    // multiplier of the hard row (u >= 1) is u - 1 + ... = -(1 + 1) + 0:
    // grad u + y_hard + y_l1 = 1 + y_hard + 1 = 0.
    p.stages[5].weight_l1[0] = f64::INFINITY;
    let info = solve(&p, &s, &mut ws, false);
    assert_eq!(info.status, LqpStatus::Solved, "{info:?}");
    assert!((ws.u[5][0] - 1.0).abs() < 1e-9);
    assert!((info.max_slack - 2.0).abs() < 1e-9);
    assert!((ws.y[5][0] + 2.0).abs() < 1e-6, "y = {:?}", &ws.y[5][..2]);
    assert!((ws.y[5][1] - 1.0).abs() < 1e-6, "y = {:?}", &ws.y[5][..2]);
    // First row L1 (3), second quadratic only (4/2 dist(u, [-2, -1])^2):
    // on (-1, 1) u - 3 + 4 (u + 1) = 0 gives u = -0.2, slack 1.2,
    // objective 0.02 + 3.6 + 2 * 0.64.
    p.stages[5].weight_l1[0] = 3.0;
    let st = &mut p.stages[5];
    (st.soft_lo[1], st.soft_hi[1]) = (st.lo[1], st.hi[1]);
    (st.lo[1], st.hi[1]) = (f64::NEG_INFINITY, f64::INFINITY);
    st.weight_l2[1] = 4.0;
    let info = solve(&p, &s, &mut ws, false);
    assert_eq!(info.status, LqpStatus::Solved, "{info:?}");
    assert!((ws.u[5][0] + 0.2).abs() < 1e-9, "u = {:?}", ws.u[5]);
    assert!((info.max_slack - 1.2).abs() < 1e-9, "{info:?}");
    assert!((info.objective - 4.9).abs() < 1e-9, "{info:?}");
}

/// psi(z) + rho/2 (z - p)^2, +inf outside a hard box.
fn prox_cost(c: &RowCost, p: f64, rho: f64, z: f64) -> f64 {
    if c.is_hard() && (z < c.lo || z > c.hi) {
        return f64::INFINITY;
    }
    c.penalty(z) + 0.5 * rho * (z - p) * (z - p)
}

/// Brute-force minimiser: dense grid, then golden section around the best
/// grid point.
fn brute_prox(c: &RowCost, p: f64, rho: f64) -> f64 {
    let pts: Vec<f64> = [c.lo, c.hi, c.soft_lo, c.soft_hi, p]
        .into_iter()
        .filter(|v| v.is_finite())
        .collect();
    let lo = pts.iter().cloned().fold(f64::INFINITY, f64::min);
    let hi = pts.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    let span = (hi - lo).max(1.0);
    let (a0, b0) = (lo - span, hi + span);
    let m = 20000;
    let h = (b0 - a0) / m as f64;
    let mut best = (f64::INFINITY, a0);
    for i in 0..=m {
        let z = a0 + h * i as f64;
        let f = prox_cost(c, p, rho, z);
        if f < best.0 {
            best = (f, z);
        }
    }
    let (mut a, mut b) = (best.1 - h, best.1 + h);
    if c.is_hard() {
        a = a.max(c.lo);
        b = b.min(c.hi);
    }
    let g = (5f64.sqrt() - 1.0) / 2.0;
    for _ in 0..200 {
        let (x1, x2) = (b - g * (b - a), a + g * (b - a));
        if prox_cost(c, p, rho, x1) <= prox_cost(c, p, rho, x2) {
            b = x2;
        } else {
            a = x1;
        }
    }
    0.5 * (a + b)
}

#[test]
fn prox_matches_brute_force() {
    let mut rng = Lcg(0x9_05);
    let mut worst: f64 = 0.0;
    let inf = f64::INFINITY;
    for case in 0..3000 {
        let bound = |rng: &mut Lcg| {
            let a = rng.range(-3.0, 3.0);
            let b = if rng.chance(0.1) {
                a
            } else {
                rng.range(-3.0, 3.0)
            };
            let (mut lo, mut hi) = (a.min(b), a.max(b));
            if rng.chance(0.2) {
                lo = -inf;
            }
            if rng.chance(0.2) {
                hi = inf;
            }
            (lo, hi)
        };
        let (lo, hi) = bound(&mut rng);
        let (mut soft_lo, mut soft_hi) = bound(&mut rng);
        if rng.chance(0.1) {
            // Shared breakpoints.
            soft_lo = lo;
            soft_hi = if hi.is_finite() {
                hi
            } else {
                soft_hi.max(soft_lo)
            };
        }
        let weight_l1 = match rng.int(0, 3) {
            0 => inf,
            1 => 0.0,
            _ => 10f64.powf(rng.range(-2.0, 2.0)),
        };
        let weight_l2 = if rng.chance(0.3) {
            0.0
        } else {
            10f64.powf(rng.range(-2.0, 2.0))
        };
        let c = RowCost {
            lo,
            hi,
            soft_lo,
            soft_hi,
            weight_l1,
            weight_l2,
        };
        assert!(c.is_valid(), "{c:?}");
        let rho = 10f64.powf(rng.range(-3.0, 3.0));
        let p = rng.range(-8.0, 8.0);
        let z = c.prox(p, rho);
        let zb = brute_prox(&c, p, rho);
        let (fz, fb) = (prox_cost(&c, p, rho, z), prox_cost(&c, p, rho, zb));
        let scale = 1.0 + fb.abs();
        assert!(
            fz <= fb + 1e-10 * scale,
            "case {case}: {c:?} p {p} rho {rho}: {z} ({fz}) vs {zb} ({fb})"
        );
        // Strong convexity: F(z) - F(z*) >= rho/2 (z - z*)^2.
        worst = worst.max((z - zb).abs());
        assert!(
            (z - zb).abs() <= 1e-5,
            "case {case}: {c:?} p {p} rho {rho}: {z} vs {zb}"
        );
    }
    println!("prox vs brute force: worst |z - z_brute| {worst:.2e}");
}

#[test]
fn warm_start_on_penalised_problems() {
    let mut rng = Lcg(0x3a4);
    let mut ws = Box::new(LqpWorkspace::new());
    let s = tight_settings();
    let mut worst = 0;
    for _ in 0..10 {
        let p = mpc_problem(&mut rng, Rows::Penalised);
        let cold = solve(&p, &s, &mut ws, false);
        assert_eq!(cold.status, LqpStatus::Solved);
        let warm = solve(&p, &s, &mut ws, true);
        assert_eq!(warm.status, LqpStatus::Solved);
        assert!((warm.objective - cold.objective).abs() <= 1e-4 * cold.objective.abs().max(1.0));
        println!(
            "cold {} iterations (polished {}), warm {} (polished {})",
            cold.iterations, cold.polished, warm.iterations, warm.polished
        );
        worst = worst.max(warm.iterations);
    }
    println!("penalised warm start from the solution: at most {worst} iterations");
    assert!(worst <= 50);
}

/// The closed forms of `RowCost::prox` (pure exact-penalty boxes, nested
/// one-sided soft/hard boxes) against its breakpoint scan, on random rows of
/// those shapes and on the general shapes (which take the scan).
#[test]
fn prox_closed_forms_match_the_breakpoint_scan() {
    use lab2car::lqp::RowCost;
    let mut state: u64 = 0x9e37_79b9_7f4a_7c15;
    let mut next = move || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut checked = 0;
    for i in 0..20_000 {
        let a = 4.0 * next() - 2.0;
        let b = a + 2.0 * next() * f64::from(u8::from(i % 7 != 0));
        let w1 = 10f64.powf(4.0 * next() - 1.0);
        let w2 = if i % 3 == 0 {
            0.0
        } else {
            10f64.powf(4.0 * next() - 1.0)
        };
        let rho = 10f64.powf(6.0 * next() - 3.0);
        let p = 8.0 * next() - 4.0;
        let rows = [
            // Upper nested (a tube's left row), lower nested (right row), a pure box.
            RowCost {
                lo: f64::NEG_INFINITY,
                hi: b,
                soft_lo: f64::NEG_INFINITY,
                soft_hi: a,
                weight_l1: w1,
                weight_l2: w2,
            },
            RowCost {
                lo: -b,
                hi: f64::INFINITY,
                soft_lo: -a,
                soft_hi: f64::INFINITY,
                weight_l1: w1,
                weight_l2: w2,
            },
            RowCost {
                lo: a.min(b),
                hi: a.max(b),
                soft_lo: f64::NEG_INFINITY,
                soft_hi: f64::INFINITY,
                weight_l1: w1,
                weight_l2: 0.0,
            },
        ];
        for r in rows {
            assert!(r.is_valid());
            let fast = r.prox(p, rho);
            let slow = r.prox_general(p, rho);
            assert!(
                (fast - slow).abs() <= 1e-12 * (1.0 + p.abs()),
                "{r:?} p {p} rho {rho}: {fast} vs {slow}"
            );
            checked += 1;
        }
    }
    assert_eq!(checked, 60_000);
}

// ---------------------------------------------------------------------------
// The interior-point method (src/lqp/ipm.rs) against clarabel.

use lab2car::lqp::{solve_ipm, IpmSettings};

/// Settings of the IPM accuracy tests: eps 1e-8.
pub fn ipm_tight() -> IpmSettings {
    IpmSettings {
        eps_abs: 1e-8,
        eps_rel: 1e-8,
        max_iterations: 100,
        ..IpmSettings::defaults()
    }
}

/// Largest violation of a hard row (weight_l1 = inf) at (ws.x, ws.u).
fn hard_violation(p: &LqpProblem, ws: &LqpWorkspace) -> f64 {
    let mut viol: f64 = 0.0;
    for k in 0..=N {
        let st = &p.stages[k];
        for i in 0..st.rows as usize {
            if st.weight_l1[i] != f64::INFINITY {
                continue;
            }
            let mut v: f64 = (0..NX).map(|j| st.row_x[i][j] * ws.x[k][j]).sum();
            if k < N {
                v += (0..NU).map(|a| st.du(i)[a] * ws.u[k][a]).sum::<f64>();
            }
            viol = viol.max(v - st.hi[i]).max(st.lo[i] - v);
        }
    }
    viol
}

/// The IPM on `p` against clarabel on the stacked form (explicit slacks):
/// (objective rel error, hard violation, IPM iterations, clarabel
/// iterations); asserts both solved.
fn ipm_vs_clarabel(p: &LqpProblem, ws: &mut LqpWorkspace, what: &str) -> (f64, f64, u32, u32) {
    let (xr, st, cit) = clarabel_solve_data(&clarabel_stacked(&stacked(p)));
    assert_eq!(st, SolverStatus::Solved, "clarabel failed on {what}");
    let f_ref = penalised_reference(p, &xr);
    let info = solve_ipm(p, &ipm_tight(), ws, false);
    assert_eq!(info.objective, penalised_objective(p, &ws.x, &ws.u));
    let rel = (info.objective - f_ref).abs() / f_ref.abs().max(1.0);
    if info.status != LqpStatus::Solved {
        // A few problems end before the tolerance: the Riccati pivots
        // give out as the barrier weights of the active sides grow (mu
        // 1e-11..1e-9), or the complementarity stalls (mu ~ 1e-7..1e-5,
        // exact-penalty multipliers at their weights): the iterate must
        // still be close.
        assert_eq!(info.status, LqpStatus::MaxIterations, "{what}: {info:?}");
        println!(
            "{what}: not converged, objective rel error {rel:.1e}, mu {:.1e}",
            info.rho
        );
        assert!(rel <= 1e-5, "{what}: {info:?} vs {f_ref}");
        return (rel, hard_violation(p, ws), u32::MAX, cit);
    }
    (rel, hard_violation(p, ws), info.iterations, cit)
}

#[test]
fn ipm_matches_clarabel_on_random_and_mpc_problems() {
    let mut rng = Lcg(0x19a);
    let mut ws = Box::new(LqpWorkspace::new());
    for (name, kind) in [("random", 0), ("hard MPC", 1), ("penalised MPC", 2)] {
        let cases = if kind == 1 { 50 } else { 300 };
        let (mut worst, mut worst_viol, mut iters, mut max_it, mut citers) =
            (0.0f64, 0.0f64, 0u64, 0, 0u64);
        let mut stalled = 0;
        for case in 0..cases {
            let p = match kind {
                0 => random_problem(&mut rng, 0),
                1 => mpc_problem(&mut rng, Rows::Hard),
                _ => mpc_problem(&mut rng, Rows::Penalised),
            };
            let (rel, viol, it, cit) = ipm_vs_clarabel(&p, &mut ws, &format!("{name} {case}"));
            if it == u32::MAX {
                stalled += 1;
                continue;
            }
            assert!(rel <= 1e-6, "{name} {case}: objective rel error {rel}");
            assert!(viol <= 1e-6, "{name} {case}: hard violation {viol}");
            worst = worst.max(rel);
            worst_viol = worst_viol.max(viol);
            iters += it as u64;
            citers += cit as u64;
            max_it = max_it.max(it);
        }
        println!(
            "{cases} {name} problems: worst objective rel error {worst:.2e}, worst hard violation \
             {worst_viol:.2e}, IPM iterations mean {:.1} max {max_it} (clarabel mean {:.1})",
            iters as f64 / (cases - stalled) as f64,
            citers as f64 / cases as f64
        );
        println!("{name}: {stalled} not converged at the cap");
        // At most 5 %: the random problems have state rows only beyond the
        // first LQP_NCU rows (the MPC's structure), several of them often
        // on one state, where the pivots give out first (11 of 300 stop at
        // the cap with the objective within 1e-7).
        assert!(stalled * 20 <= cases, "{stalled} of {cases} not converged");
    }
}

/// The multiplier warm start (`IpmSettings::warm_floor`) reaches clarabel's
/// solution from the problem's own multipliers (a good start, as for the
/// SQP's later QPs) and from the previous problem's (a poor one, rows of
/// another problem), with the tolerances of the cold start.
#[test]
fn ipm_warm_start_matches_clarabel() {
    let mut rng = Lcg(0x5eed);
    let mut ws = Box::new(LqpWorkspace::new());
    let warm = IpmSettings {
        warm_floor: 0.1,
        ..ipm_tight()
    };
    let (mut stalled, mut cases, mut cold_it, mut warm_it) = (0, 0, 0u64, 0u64);
    for case in 0..120 {
        let p = match case % 3 {
            0 => random_problem(&mut rng, 0),
            1 => mpc_problem(&mut rng, Rows::Hard),
            _ => mpc_problem(&mut rng, Rows::Penalised),
        };
        let (xr, st, _) = clarabel_solve_data(&clarabel_stacked(&stacked(&p)));
        assert_eq!(st, SolverStatus::Solved, "clarabel failed on case {case}");
        let f_ref = penalised_reference(&p, &xr);
        // Own multipliers: a cold solve first (its y), then the warm one.
        // Odd cases keep the previous problem's y (another problem's rows).
        if case % 2 == 0 {
            let info = solve_ipm(&p, &ipm_tight(), &mut ws, false);
            cold_it += info.iterations as u64;
        }
        ws.u = [[0.0; LQP_NU]; LQP_N];
        let info = solve_ipm(&p, &warm, &mut ws, true);
        cases += 1;
        if info.status != LqpStatus::Solved {
            assert_eq!(
                info.status,
                LqpStatus::MaxIterations,
                "case {case}: {info:?}"
            );
            stalled += 1;
            continue;
        }
        if case % 2 == 0 {
            warm_it += info.iterations as u64;
        }
        let rel = (info.objective - f_ref).abs() / f_ref.abs().max(1.0);
        assert!(rel <= 1e-6, "case {case}: objective rel error {rel}");
        let viol = hard_violation(&p, &ws);
        assert!(viol <= 1e-6, "case {case}: hard violation {viol}");
    }
    println!(
        "{cases} warm starts: {stalled} not converged; on the own multipliers {warm_it} \
         iterations against {cold_it} cold"
    );
    assert!(stalled * 50 <= cases, "{stalled} of {cases} not converged");
}

#[test]
fn ipm_hand_derived_tiny_cases() {
    let s = IpmSettings {
        eps_abs: 1e-11,
        eps_rel: 1e-11,
        ..ipm_tight()
    };
    let mut ws = Box::new(LqpWorkspace::new());
    // Without rows: min sum 1/2 |u|^2 is u = 0, objective 0.
    let mut p = tiny_two_row_problem([(f64::NEG_INFINITY, f64::INFINITY); 2]);
    p.stages[5].rows = 0;
    let info = solve_ipm(&p, &s, &mut ws, false);
    assert_eq!(info.status, LqpStatus::Solved, "{info:?}");
    assert!(info.objective.abs() < 1e-12);
    // One hard row u in [1, 2]: u = 1, multiplier y = -1 (grad u + y = 0).
    let mut p = tiny_two_row_problem([(1.0, 2.0), (f64::NEG_INFINITY, f64::INFINITY)]);
    let info = solve_ipm(&p, &s, &mut ws, false);
    assert_eq!(info.status, LqpStatus::Solved, "{info:?}");
    assert!((ws.u[5][0] - 1.0).abs() < 1e-8, "u = {:?}", ws.u[5]);
    assert!((ws.y[5][0] + 1.0).abs() < 1e-6, "y = {:?}", &ws.y[5][..2]);
    assert!((info.objective - 0.5).abs() < 1e-8);
    // An equality row u = 1.5: y = -1.5.
    (p.stages[5].lo[0], p.stages[5].hi[0]) = (1.5, 1.5);
    let info = solve_ipm(&p, &s, &mut ws, false);
    assert_eq!(info.status, LqpStatus::Solved, "{info:?}");
    assert!((ws.u[5][0] - 1.5).abs() < 1e-8, "u = {:?}", ws.u[5]);
    assert!((ws.y[5][0] + 1.5).abs() < 1e-6, "y = {:?}", &ws.y[5][..2]);
    // u in [1, 2] (L1, weight 3) and u in [-2, -1] (L1, weight 1): u = 1,
    // slack 2, objective 1/2 + 2 (see exact_penalty_makes_an_infeasible_problem_solvable);
    // the multipliers are -2 (within [-3, 0]) and 1 (= the weight: the
    // second row is violated).
    let mut p = tiny_two_row_problem([(1.0, 2.0), (-2.0, -1.0)]);
    p.stages[5].weight_l1[0] = 3.0;
    p.stages[5].weight_l1[1] = 1.0;
    let info = solve_ipm(&p, &s, &mut ws, false);
    assert_eq!(info.status, LqpStatus::Solved, "{info:?}");
    assert!((ws.u[5][0] - 1.0).abs() < 1e-8, "u = {:?}", ws.u[5]);
    assert!((info.max_slack - 2.0).abs() < 1e-8, "{info:?}");
    assert!((info.objective - 2.5).abs() < 1e-8, "{info:?}");
    assert!((ws.y[5][0] + 2.0).abs() < 1e-6, "y = {:?}", &ws.y[5][..2]);
    assert!((ws.y[5][1] - 1.0).abs() < 1e-6, "y = {:?}", &ws.y[5][..2]);
    // Weight 0.5 on the first row: on (-1, 1) the derivative is
    // u - 0.5 + 1, zero at u = -0.5: objective 0.125 + 0.5 * 1.5 + 0.5,
    // multipliers -0.5 and 1 (both rows violated: their weights).
    p.stages[5].weight_l1[0] = 0.5;
    let info = solve_ipm(&p, &s, &mut ws, false);
    assert_eq!(info.status, LqpStatus::Solved, "{info:?}");
    assert!((ws.u[5][0] + 0.5).abs() < 1e-8, "u = {:?}", ws.u[5]);
    assert!((info.objective - 1.375).abs() < 1e-8, "{info:?}");
    assert!((ws.y[5][0] + 0.5).abs() < 1e-6, "y = {:?}", &ws.y[5][..2]);
    assert!((ws.y[5][1] - 1.0).abs() < 1e-6, "y = {:?}", &ws.y[5][..2]);
    // First row L1 (3), second quadratic only (4/2 dist(u, [-2, -1])^2):
    // u = -0.2, slack 1.2, objective 0.02 + 3.6 + 2 * 0.64.
    p.stages[5].weight_l1[0] = 3.0;
    let st = &mut p.stages[5];
    (st.soft_lo[1], st.soft_hi[1]) = (st.lo[1], st.hi[1]);
    (st.lo[1], st.hi[1]) = (f64::NEG_INFINITY, f64::INFINITY);
    st.weight_l2[1] = 4.0;
    let info = solve_ipm(&p, &s, &mut ws, false);
    assert_eq!(info.status, LqpStatus::Solved, "{info:?}");
    assert!((ws.u[5][0] + 0.2).abs() < 1e-8, "u = {:?}", ws.u[5]);
    assert!((info.max_slack - 1.2).abs() < 1e-8, "{info:?}");
    assert!((info.objective - 4.9).abs() < 1e-8, "{info:?}");
    // The quadratic row's multiplier is its slope 4 (u - (-1)) = 3.2.
    assert!((ws.y[5][1] - 3.2).abs() < 1e-6, "y = {:?}", &ws.y[5][..2]);
}

#[test]
fn ipm_certifies_infeasibility() {
    let s = IpmSettings::defaults();
    let mut ws = Box::new(LqpWorkspace::new());
    // u_5 in [1, 2] and in [-2, -1], both hard.
    let p = tiny_two_row_problem([(1.0, 2.0), (-2.0, -1.0)]);
    let info = solve_ipm(&p, &s, &mut ws, false);
    assert_eq!(info.status, LqpStatus::PrimalInfeasible, "{info:?}");
    println!(
        "tiny infeasible: certified in {} iterations",
        info.iterations
    );
    // The same on random problems (clarabel agrees).
    let mut rng = Lcg(0x1f);
    let mut worst = 0;
    for case in 0..20 {
        let mut p = random_problem(&mut rng, 0);
        let k = 3 + case % 30;
        let st = &mut p.stages[k];
        st.rows = 2;
        st.row_x[0] = [0.0; NX];
        st.row_x[1] = [0.0; NX];
        st.row_u[0] = [1.0, 0.5];
        st.row_u[1] = [1.0, 0.5];
        (st.lo[0], st.hi[0]) = (1.0, 2.0);
        (st.lo[1], st.hi[1]) = (f64::NEG_INFINITY, 0.5);
        let (_, cst, _) = clarabel_solve_data(&clarabel_data(&p));
        assert_eq!(cst, SolverStatus::PrimalInfeasible, "case {case}");
        let info = solve_ipm(&p, &s, &mut ws, false);
        assert_eq!(
            info.status,
            LqpStatus::PrimalInfeasible,
            "case {case}: {info:?}"
        );
        worst = worst.max(info.iterations);
        // A state row that no control can meet: x_N[0] >= 1e3 is
        // reachable, so make it contradict a hard control box instead.
    }
    println!("random infeasible: certified in at most {worst} iterations");
    // Feasible problems are never certified infeasible (see the clarabel test).
}

#[test]
fn ipm_fixed_iterations_runs_the_cap_and_returns_the_certified_iterate() {
    let mut rng = Lcg(0xf1);
    let mut ws = Box::new(LqpWorkspace::new());
    let p = mpc_problem(&mut rng, Rows::Penalised);
    let free = solve_ipm(&p, &IpmSettings::defaults(), &mut ws, false);
    assert_eq!(free.status, LqpStatus::Solved);
    let u_free = ws.u;
    for cap in [1, 5, free.iterations + 20] {
        let s = IpmSettings {
            max_iterations: cap,
            fixed_iterations: true,
            ..IpmSettings::defaults()
        };
        let info = solve_ipm(&p, &s, &mut ws, false);
        assert_eq!(info.iterations, cap);
        if cap > free.iterations {
            assert_eq!(info.status, LqpStatus::Solved);
            assert_eq!(info.objective.to_bits(), free.objective.to_bits());
            assert_eq!(ws.u, u_free);
        } else {
            assert_eq!(info.status, LqpStatus::MaxIterations);
        }
    }
    // Without the flag a cap below the need returns MaxIterations.
    let s = IpmSettings {
        max_iterations: 3,
        ..IpmSettings::defaults()
    };
    let info = solve_ipm(&p, &s, &mut ws, false);
    assert_eq!(
        (info.status, info.iterations),
        (LqpStatus::MaxIterations, 3)
    );
    assert!(info.objective.is_finite());
}

#[test]
fn ipm_deterministic_and_invalid_inputs() {
    let mut rng = Lcg(0xde7);
    let p = mpc_problem(&mut rng, Rows::Penalised);
    let mut a = Box::new(LqpWorkspace::new());
    let mut b = Box::new(LqpWorkspace::new());
    let ia = solve_ipm(&p, &IpmSettings::defaults(), &mut a, false);
    let ib = solve_ipm(&p, &IpmSettings::defaults(), &mut b, false);
    assert_eq!(ia.objective.to_bits(), ib.objective.to_bits());
    assert_eq!(stack(&a), stack(&b));
    // A NaN weight.
    let mut q = p.clone();
    q.stages[4].weight_l2[0] = f64::NAN;
    let info = solve_ipm(&q, &IpmSettings::defaults(), &mut a, false);
    assert_eq!(info.status, LqpStatus::InvalidInput);
    // Bad settings.
    for s in [
        IpmSettings {
            max_iterations: 0,
            ..IpmSettings::defaults()
        },
        IpmSettings {
            eps_abs: 0.0,
            ..IpmSettings::defaults()
        },
        IpmSettings {
            eps_rel: f64::NAN,
            ..IpmSettings::defaults()
        },
    ] {
        assert_eq!(
            solve_ipm(&p, &s, &mut a, false).status,
            LqpStatus::InvalidInput
        );
    }
    // A non-convex stage: R = -I.
    let mut q = p.clone();
    q.stages[7].r = [[-10.0, 0.0], [0.0, -10.0]];
    assert_eq!(
        solve_ipm(&q, &IpmSettings::defaults(), &mut a, false).status,
        LqpStatus::NotConvex
    );
}

#[path = "../benches/closed_loop.rs"]
pub mod closed_loop;
#[path = "../benches/reference_scene.rs"]
pub mod reference_scene;

/// The last SQP QP of every cycle of the plan benchmark's two closed loops
/// (`benches/closed_loop.rs`: the reference problem, StayAhead, and the
/// braking lead car, StayBehind; 40 cycles each, with the IPM as the QP solver):
/// the IPM against clarabel on each (feasible: objective within 1e-6;
/// clarabel infeasible: certified by the IPM too).
#[test]
fn ipm_matches_clarabel_on_closed_loop_qps() {
    use lab2car::config::Configuration;
    use lab2car::raster::RasterView;
    let r = reference_scene::reference();
    let map = RasterView::new(&r.cells, 800, 160, 0.25, -50.0, -20.0).unwrap();
    let mut ws = Box::new(LqpWorkspace::new());
    let (mut qps, mut infeasible, mut worst, mut max_it, mut stalled) = (0, 0, 0.0f64, 0, 0);
    for lead in [false, true] {
        let mut params =
            closed_loop::loop_params(r.params, lead.then_some(Configuration::StayBehind));
        // The loops as the IPM drives them (the QPs it is asked to solve).
        params.mpc.qp_solver = lab2car::config::L2C_QP_SOLVER_IPM;
        let mut b = closed_loop::Buffers::new();
        let mut ego = r.ego;
        for cycle in 0..40 {
            let t = 0.1 * cycle as f64;
            let obstacles = if lead {
                closed_loop::lead_car_at(t)
            } else {
                reference_scene::reference_obstacles_at(t)
            };
            let st = b.plan_cycle(&params, map, ego, t, &obstacles);
            assert!(
                st.is_success(),
                "lead {lead} cycle {cycle}: {st:?} ego {ego:?}"
            );
            ego = closed_loop::advance(&b.out, 0.1);
            let p = Box::new(b.mpc.sqp.problem);
            let what = format!("lead {lead} cycle {cycle}");
            let (_, cst, _) = clarabel_solve_data(&clarabel_stacked(&stacked(&p)));
            qps += 1;
            if cst == SolverStatus::PrimalInfeasible {
                let info = solve_ipm(&p, &ipm_tight(), &mut ws, false);
                assert_eq!(info.status, LqpStatus::PrimalInfeasible, "{what}: {info:?}");
                infeasible += 1;
                continue;
            }
            let (rel, viol, it, cit) = ipm_vs_clarabel(&p, &mut ws, &what);
            println!("{what}: IPM {it} clarabel {cit} iterations, objective rel error {rel:.1e}");
            assert!(viol <= 1e-6, "{what}: hard violation {viol}");
            if it == u32::MAX {
                stalled += 1;
                continue;
            }
            assert!(rel <= 1e-6, "{what}: objective rel error {rel}");
            worst = worst.max(rel);
            max_it = max_it.max(it);
        }
    }
    println!(
        "{qps} closed-loop QPs: {infeasible} infeasible (certified), {stalled} not converged at \
         the cap (objective within 1e-5), worst objective rel error {worst:.2e}, IPM iterations \
         max {max_it}"
    );
    // Known limitation (issue 12, open): at these tight test settings some
    // QPs end at the cap: the upper end of the hard steering row blocks
    // the predictor's step at many consecutive stages and the
    // complementarity stalls near mu ~ 2e-5 (2 of 80 on the first core, 12
    // on the ego-anchored one, 15 with the warm-started IPM, 19 since the
    // SQP's iterates hold the lateral-acceleration limit). Each is still
    // within 1e-5 of clarabel (`ipm_vs_clarabel`), and at the IPM's
    // default tolerance (1e-5) they converge; more than a quarter not
    // converging is a regression.
    assert!(stalled * 4 <= qps, "{stalled} of {qps} not converged");
}
