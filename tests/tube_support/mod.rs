//! Test and benchmark support for the tube QP: a generator of tube-shaped
//! instances, an independent objective / KKT evaluation, and the reference
//! solve with clarabel (interior point, general sparse QP).
#![allow(dead_code)]
#![allow(clippy::needless_range_loop)]

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus, SupportedConeT,
};
use lab2car::config::L2C_MAX_TUBE_KNOTS;
use lab2car::tube_qp::{BoundSide, TubeProblem};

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
    /// Uniform integer in lo..=hi.
    pub fn int(&mut self, lo: usize, hi: usize) -> usize {
        (lo + (self.uniform() * (hi - lo + 1) as f64) as usize).min(hi)
    }
    pub fn chance(&mut self, p: f64) -> bool {
        self.uniform() < p
    }
}

/// Shape of a random tube instance.
#[derive(Clone, Copy, Debug)]
pub struct Shape {
    pub n: usize,
    pub smoothing: f64,
    /// Number of obstacle intervals.
    pub obstacles: usize,
    /// Varying weights in [0.2, 5] instead of all 1.
    pub varying_weights: bool,
    pub side: BoundSide,
}

/// A tube-shaped instance: the target is the tube cap (4 m, sometimes
/// narrowed to 3 m over a stretch), the bounds are +inf except on obstacle
/// intervals (runs of knots), where they are constant or ramp linearly
/// between -1 and 4 m (occasionally up to 6 m: a finite bound that is not
/// active). For `BoundSide::Lower` everything is mirrored (target -cap,
/// lower bounds -u).
pub fn tube_instance(rng: &mut Lcg, shape: Shape) -> TubeProblem {
    let n = shape.n;
    let s = match shape.side {
        BoundSide::Upper => 1.0,
        BoundSide::Lower => -1.0,
    };
    let mut p = TubeProblem::new(n as u32, shape.side);
    p.smoothing = shape.smoothing;
    let narrow = if rng.chance(0.3) {
        let a = rng.int(0, n - 1);
        (a, rng.int(a, n - 1))
    } else {
        (n, n)
    };
    let mut upper = [f64::INFINITY; L2C_MAX_TUBE_KNOTS];
    for _ in 0..shape.obstacles {
        let len = rng.int(1, (n / 4).max(1));
        let start = rng.int(0, n - 1);
        let top = if rng.chance(0.1) { 6.0 } else { 4.0 };
        let a = rng.range(-1.0, top);
        let b = if rng.chance(0.5) {
            a
        } else {
            rng.range(-1.0, top)
        };
        for k in 0..len {
            let j = start + k;
            if j >= n {
                break;
            }
            let f = if len > 1 {
                k as f64 / (len - 1) as f64
            } else {
                0.0
            };
            upper[j] = upper[j].min(a + (b - a) * f);
        }
    }
    for j in 0..n {
        let cap = if j >= narrow.0 && j <= narrow.1 {
            3.0
        } else {
            4.0
        };
        p.target[j] = s * cap;
        p.bound[j] = s * upper[j];
        p.weight[j] = if shape.varying_weights {
            rng.range(0.2, 5.0)
        } else {
            1.0
        };
    }
    p
}

/// A random shape for the accuracy tests: n in 5..=128, 0-5 obstacles,
/// lambda in [0, 50] (exactly 0 one time in ten), half with varying weights.
pub fn random_shape(rng: &mut Lcg, side: BoundSide) -> Shape {
    Shape {
        n: rng.int(5, L2C_MAX_TUBE_KNOTS),
        smoothing: if rng.chance(0.1) {
            0.0
        } else {
            rng.range(0.0, 50.0)
        },
        obstacles: rng.int(0, 5),
        varying_weights: rng.chance(0.5),
        side,
    }
}

/// The objective of the module documentation, evaluated directly.
pub fn objective(p: &TubeProblem, x: &[f64]) -> f64 {
    let n = p.n as usize;
    let mut f = 0.0;
    for j in 0..n {
        f += 0.5 * p.weight[j] * (x[j] - p.target[j]).powi(2);
    }
    for j in 0..n - 1 {
        f += 0.5 * p.smoothing * (x[j + 1] - x[j]).powi(2);
    }
    f
}

/// Largest bound violation of x (for either side).
pub fn violation(p: &TubeProblem, side: BoundSide, x: &[f64]) -> f64 {
    let mut v: f64 = 0.0;
    for j in 0..p.n as usize {
        let e = match side {
            BoundSide::Upper => x[j] - p.bound[j],
            BoundSide::Lower => p.bound[j] - x[j],
        };
        v = v.max(e);
    }
    v
}

/// The gradient H x + c = W (x - g) + lambda D^T D x, directly.
pub fn gradient(p: &TubeProblem, x: &[f64]) -> Vec<f64> {
    let n = p.n as usize;
    (0..n)
        .map(|j| {
            let mut r = p.weight[j] * (x[j] - p.target[j]);
            if j > 0 {
                r += p.smoothing * (x[j] - x[j - 1]);
            }
            if j + 1 < n {
                r += p.smoothing * (x[j] - x[j + 1]);
            }
            r
        })
        .collect()
}

/// Clarabel's solution of the same QP: P = H (upper triangle, CSC),
/// q = -W g, one row A x <= b per finite bound (x_j <= u_j, or -x_j <= -l_j),
/// NonnegativeConeT for the slacks b - A x. Tight tolerances.
pub struct Reference {
    pub x: Vec<f64>,
    pub status: SolverStatus,
    pub iterations: u32,
}

/// The clarabel problem data, built once (so that a benchmark can time the
/// solve including setup, as a fresh QP needs).
pub struct ClarabelData {
    pub p: CscMatrix<f64>,
    pub q: Vec<f64>,
    pub a: CscMatrix<f64>,
    pub b: Vec<f64>,
    pub cones: Vec<SupportedConeT<f64>>,
}

pub fn clarabel_data(p: &TubeProblem, side: BoundSide) -> ClarabelData {
    let n = p.n as usize;
    let lam = p.smoothing;
    let s = match side {
        BoundSide::Upper => 1.0,
        BoundSide::Lower => -1.0,
    };
    let (mut colptr, mut rowval, mut nzval) = (vec![0usize], vec![], vec![]);
    for j in 0..n {
        let neighbours = (j > 0) as usize + (j + 1 < n) as usize;
        if j > 0 && lam > 0.0 {
            rowval.push(j - 1);
            nzval.push(-lam);
        }
        rowval.push(j);
        nzval.push(p.weight[j] + lam * neighbours as f64);
        colptr.push(rowval.len());
    }
    let pm = CscMatrix::new(n, n, colptr, rowval, nzval);
    let q: Vec<f64> = (0..n).map(|j| -p.weight[j] * p.target[j]).collect();
    let (mut acol, mut arow, mut aval, mut b) = (vec![0usize], vec![], vec![], vec![]);
    for j in 0..n {
        if p.bound[j].is_finite() {
            arow.push(b.len());
            aval.push(s);
            b.push(s * p.bound[j]);
        }
        acol.push(arow.len());
    }
    let m = b.len();
    let a = CscMatrix::new(m, n, acol, arow, aval);
    let cones = if m > 0 {
        vec![NonnegativeConeT(m)]
    } else {
        vec![]
    };
    ClarabelData {
        p: pm,
        q,
        a,
        b,
        cones,
    }
}

pub fn clarabel_solve_data(d: &ClarabelData) -> Reference {
    let settings = DefaultSettingsBuilder::default()
        .verbose(false)
        .max_iter(200)
        .tol_gap_abs(1e-12)
        .tol_gap_rel(1e-12)
        .tol_feas(1e-12)
        .build()
        .unwrap();
    let mut solver = DefaultSolver::new(&d.p, &d.q, &d.a, &d.b, &d.cones, settings).unwrap();
    solver.solve();
    Reference {
        x: solver.solution.x.clone(),
        status: solver.solution.status,
        iterations: solver.solution.iterations,
    }
}

pub fn clarabel_solve(p: &TubeProblem, side: BoundSide) -> Reference {
    clarabel_solve_data(&clarabel_data(p, side))
}
