//! The MPC's Frenet kinematic bicycle (Sec. IV, DESIGN.md "Model"): the
//! curvature table against the spline, the analytic Jacobians against
//! finite differences, closed-form solutions on a straight baseline, and an
//! independent Cartesian bicycle on curved baselines.
//!
//! Finite differences are central, x +- h e_j, with h = 1e-6 (1 + |x_j|):
//! truncation ~ h^2 |third derivative| < 1e-10 here, rounding
//! ~ eps |value| / h < 1e-7 for values up to a few hundred metres. Hence the
//! Jacobian tolerance 1e-6 (1 + |entry|).

mod common;
use common::*;
use lab2car::mpc::curvature::{CurvatureTable, L2C_MAX_CURVATURE_SAMPLES};
use lab2car::mpc::model::{
    cartesian_pose, Control, FrenetBicycle, MatXU, MatXX, State, L2C_MPC_CONTROLS, L2C_MPC_STATES,
};
use lab2car::{fit_baseline, Baseline, Params, Status};
use proptest::prelude::*;

const JAC_TOL: f64 = 1e-6;

fn model() -> FrenetBicycle {
    FrenetBicycle::new(&Params::default().vehicle)
}

/// A random curved baseline (`k` waypoints 3-5 m apart, heading changing by
/// up to 0.25 rad per waypoint: |kappa| up to about 0.1 1/m) and its table.
fn curved(rng: &mut Lcg, k: usize) -> (Box<Baseline>, Box<CurvatureTable>) {
    let sk = random_sketch(rng, k, (3.0, 5.0), 0.25);
    let mut b = new_baseline();
    let heading0 = libm_heading(&sk);
    assert!(fit_baseline(&mut b, &Params::default(), &sk, Some(heading0)).is_success());
    let mut t = Box::new(CurvatureTable::zeroed());
    assert_eq!(t.build(&b), Status::Ok);
    (b, t)
}

fn libm_heading(sk: &lab2car::Sketch) -> f64 {
    let (p0, p1) = (sk.points[0], sk.points[1]);
    (p1.y - p0.y).atan2(p1.x - p0.x)
}

fn random_state(rng: &mut Lcg, length: f64) -> State {
    [
        rng.range(0.1 * length, 0.6 * length),
        rng.range(-2.0, 2.0),
        rng.range(-0.5, 0.5),
        rng.range(0.0, 20.0),
        rng.range(-3.0, 3.0),
        rng.range(-0.4, 0.4),
    ]
}

fn random_control(rng: &mut Lcg) -> Control {
    [rng.range(-2.0, 2.0), rng.range(-0.3, 0.3)]
}

fn fd_step(x: f64) -> f64 {
    1e-6 * (1.0 + x.abs())
}

/// Worst |analytic - FD| / (1 + |analytic|) of df/dx, df/du and of A, B.
fn jacobian_errors(
    m: &FrenetBicycle,
    t: &CurvatureTable,
    x: &State,
    u: &Control,
    dt: f64,
) -> (f64, f64) {
    let (fx, fu) = m.jacobians(x, u, t);
    let (_, a, b) = m.step_with_jacobians(x, u, dt, t);
    let mut worst_f: f64 = 0.0;
    let mut worst_step: f64 = 0.0;
    let rel = |an: f64, fd: f64| (an - fd).abs() / (1.0 + an.abs());
    for j in 0..L2C_MPC_STATES {
        let h = fd_step(x[j]);
        let (mut xp, mut xm) = (*x, *x);
        xp[j] += h;
        xm[j] -= h;
        let (fp, fm) = (m.f(&xp, u, t), m.f(&xm, u, t));
        let (sp, sm) = (m.step(&xp, u, dt, t), m.step(&xm, u, dt, t));
        for i in 0..L2C_MPC_STATES {
            worst_f = worst_f.max(rel(fx[i][j], (fp[i] - fm[i]) / (2.0 * h)));
            worst_step = worst_step.max(rel(a[i][j], (sp[i] - sm[i]) / (2.0 * h)));
        }
    }
    for j in 0..L2C_MPC_CONTROLS {
        let h = fd_step(u[j]);
        let (mut up, mut um) = (*u, *u);
        up[j] += h;
        um[j] -= h;
        let (fp, fm) = (m.f(x, &up, t), m.f(x, &um, t));
        let (sp, sm) = (m.step(x, &up, dt, t), m.step(x, &um, dt, t));
        for i in 0..L2C_MPC_STATES {
            worst_f = worst_f.max(rel(fu[i][j], (fp[i] - fm[i]) / (2.0 * h)));
            worst_step = worst_step.max(rel(b[i][j], (sp[i] - sm[i]) / (2.0 * h)));
        }
    }
    (worst_f, worst_step)
}

/// Largest |kappa''| and |kappa'''| on [lo, hi] of a baseline, estimated
/// by first and second central differences (step 0.01 m) of the spline's
/// own dkappa/ds at 9 points.
fn kappa_derivative_bounds(b: &Baseline, lo: f64, hi: f64) -> (f64, f64) {
    let d = 0.01;
    let r = |s: f64| b.point_at_s(s.clamp(0.0, b.length)).unwrap().curvature_rate;
    let (mut m2, mut m3): (f64, f64) = (0.0, 0.0);
    for k in 0..9 {
        let s = (lo + (hi - lo) * k as f64 / 8.0).clamp(d, b.length - d);
        let (rp, r0, rm) = (r(s + d), r(s), r(s - d));
        m2 = m2.max(((rp - rm) / (2.0 * d)).abs());
        m3 = m3.max(((rp - 2.0 * r0 + rm) / (d * d)).abs());
    }
    (m2, m3)
}

/// Curvature table vs the spline's own curvature at random s.
///
/// Bounds (e = kappa - H on the sample interval [s_k, s_k + h] holding s).
/// The quartic is C3 in p, so kappa is C1 in s and kappa'' jumps at the
/// knots (p = k + 1/2). H reproduces cubics; with r the remainder of the
/// Taylor polynomial at s_k, e = r - H r, and the basis bounds |h01| <= 1,
/// |h11| <= 4/27, |h01'| <= 3/2, |h11'| <= 1:
/// - interval without a knot (M3 = max |kappa'''|, quadratic Taylor):
///   |e| <= (1/6 + 1/6 + 4/27 / 2) M3 h^3 < 0.41 M3 h^3,
///   |e'| <= (1/2 + 1/4 + 1/2) M3 h^2 = 1.25 M3 h^2;
/// - interval holding a knot (M2 = max |kappa''|, linear Taylor):
///   |e| <= (1/2 + 1/2 + 4/27) M2 h^2 < 1.15 M2 h^2,
///   |e'| <= (1 + 3/4 + 1) M2 h = 2.75 M2 h.
///
/// M2, M3 are finite-difference estimates (x 1.5 for their own error,
/// plus 1e-9 for rounding).
#[test]
fn curvature_table_matches_spline() {
    let mut rng = Lcg(11);
    let mut worst_k: f64 = 0.0;
    let mut worst_rate: f64 = 0.0;
    let mut worst_fd: f64 = 0.0;
    let mut worst_ratio_k: f64 = 0.0;
    let mut worst_ratio_rate: f64 = 0.0;
    for _ in 0..20 {
        let (b, t) = curved(&mut rng, 40);
        assert!(t.count >= 2 && t.count as usize <= L2C_MAX_CURVATURE_SAMPLES);
        assert!(t.spacing <= 0.25 + 1e-12);
        assert_eq!(t.length, b.length);
        let h = t.spacing;
        // Exact at the samples.
        for k in 0..t.count as usize {
            let s = (k as f64 * h).min(b.length);
            let pt = b.point_at_s(s).unwrap();
            assert!((t.eval(s).0 - pt.curvature).abs() <= 1e-12);
        }
        for _ in 0..500 {
            let s = rng.range(0.0, b.length);
            let pt = b.point_at_s(s).unwrap();
            let lo = (s / h).floor() * h;
            let hi = (lo + h).min(b.length);
            let (m2, m3) = kappa_derivative_bounds(&b, lo, hi);
            let (m2, m3) = (1.5 * m2 + 1e-9, 1.5 * m3 + 1e-9);
            let knot = (b.p_of_s(lo) - 0.5).floor() != (b.p_of_s(hi) - 0.5).floor();
            let (bound_k, bound_rate) = if knot {
                (1.15 * m2 * h * h, 2.75 * m2 * h)
            } else {
                (0.41 * m3 * h.powi(3), 1.25 * m3 * h * h)
            };
            let (k, dk) = t.eval(s);
            let (ek, er) = ((k - pt.curvature).abs(), (dk - pt.curvature_rate).abs());
            assert!(ek <= bound_k, "kappa error {ek:e} > {bound_k:e} at s={s}");
            assert!(
                er <= bound_rate,
                "rate error {er:e} > {bound_rate:e} at s={s}"
            );
            worst_k = worst_k.max(ek);
            worst_rate = worst_rate.max(er);
            worst_ratio_k = worst_ratio_k.max(ek / bound_k);
            worst_ratio_rate = worst_ratio_rate.max(er / bound_rate);
            // The returned derivative is the interpolant's own: central
            // differences (step 1e-5 m) agree to O(step x kappa'' jump).
            let d = 1e-5;
            if s > d && s < b.length - d {
                let fd = (t.eval(s + d).0 - t.eval(s - d).0) / (2.0 * d);
                assert!((fd - dk).abs() <= 1e-8, "fd {fd:e} vs {dk:e}");
                worst_fd = worst_fd.max((fd - dk).abs());
            }
        }
    }
    println!(
        "kappa err {worst_k:e} ({worst_ratio_k:.2} of bound), rate err {worst_rate:e} \
         ({worst_ratio_rate:.2} of bound), fd err {worst_fd:e}"
    );
}

/// Ends: constant extrapolation with zero derivative; NaN maps to the start;
/// an empty table is the straight baseline; invalid baselines are refused.
#[test]
fn curvature_table_ends_and_errors() {
    let mut rng = Lcg(5);
    let (b, t) = curved(&mut rng, 30);
    let k0 = b.point_at_s(0.0).unwrap().curvature;
    let k1 = b.point_at_s(b.length).unwrap().curvature;
    assert_eq!(t.eval(-3.0), (t.kappa[0], 0.0));
    assert!((t.eval(-3.0).0 - k0).abs() < 1e-12);
    assert!((t.eval(b.length + 5.0).0 - k1).abs() < 1e-12);
    assert_eq!(t.eval(b.length + 5.0).1, 0.0);
    assert_eq!(t.eval(f64::INFINITY).1, 0.0);
    assert_eq!(t.eval(f64::NAN), (t.kappa[0], 0.0));
    assert_eq!(CurvatureTable::zeroed().eval(3.0), (0.0, 0.0));

    let mut t2 = Box::new(*t);
    assert_eq!(t2.build(&Baseline::zeroed()), Status::ErrInvalidBaseline);
    assert_eq!(t2.count, 0);
    assert_eq!(t2.eval(1.0), (0.0, 0.0));
}

/// A baseline longer than 0.25 m x 767 stretches the spacing to
/// length / 767 and fills the table exactly.
#[test]
fn curvature_table_long_baseline_stretches() {
    let mut rng = Lcg(99);
    let sk = random_sketch(&mut rng, 64, (5.0, 6.0), 0.05);
    let mut b = new_baseline();
    assert!(fit_baseline(&mut b, &Params::default(), &sk, None).is_success());
    assert!(b.length > 0.25 * 767.0);
    let mut t = Box::new(CurvatureTable::zeroed());
    assert_eq!(t.build(&b), Status::Ok);
    assert_eq!(t.count as usize, L2C_MAX_CURVATURE_SAMPLES);
    assert!((t.spacing - b.length / 767.0).abs() < 1e-12);
    let last = b.point_at_s(b.length).unwrap().curvature;
    assert!((t.kappa[767] - last).abs() < 1e-15);
}

/// (a), (b): analytic df/dx, df/du and the RK4 Jacobians A, B against
/// central finite differences of f and of `step`, at random states on
/// random curved baselines (dt = 0.2 s, the default grid).
#[test]
fn jacobians_match_finite_differences() {
    let mut rng = Lcg(7);
    let m = model();
    let (mut worst_f, mut worst_step): (f64, f64) = (0.0, 0.0);
    for _ in 0..10 {
        let (b, t) = curved(&mut rng, 40);
        for _ in 0..50 {
            let x = random_state(&mut rng, b.length);
            let u = random_control(&mut rng);
            let (ef, es) = jacobian_errors(&m, &t, &x, &u, 0.2);
            assert!(ef <= JAC_TOL, "df error {ef:e} at {x:?} {u:?}");
            assert!(es <= JAC_TOL, "A/B error {es:e} at {x:?} {u:?}");
            worst_f = worst_f.max(ef);
            worst_step = worst_step.max(es);
        }
    }
    println!("worst df/dx,df/du rel err {worst_f:e}; worst A,B rel err {worst_step:e}");
}

/// A table of constant curvature `kappa` on [0, 100] m (fields are public).
fn constant_table(kappa: f64) -> Box<CurvatureTable> {
    let mut t = Box::new(CurvatureTable::zeroed());
    t.count = 401;
    t.spacing = 0.25;
    t.length = 100.0;
    for k in 0..401 {
        t.kappa[k] = kappa;
    }
    t
}

/// The guard: where 1 - kappa n < 0.1 the factor is the constant 0.1, and
/// the Jacobians (with zero factor derivatives) still match finite
/// differences; ds/dt is v cos(omega) / 0.1 there.
#[test]
fn guard_region_jacobians() {
    let m = model();
    let t = constant_table(0.2);
    let x = [50.0, 8.0, 0.1, 5.0, 0.5, 0.1]; // 1 - 0.2 * 8 = -0.6
    let u = [0.3, -0.1];
    let dx = m.f(&x, &u, &t);
    assert!((dx[0] - 5.0 * 0.1f64.cos() / 0.1).abs() < 1e-12);
    let (fx, _) = m.jacobians(&x, &u, &t);
    assert_eq!(fx[0][1], 0.0);
    assert_eq!(fx[0][0], 0.0);
    let (ef, es) = jacobian_errors(&m, &t, &x, &u, 0.2);
    assert!(ef <= JAC_TOL && es <= JAC_TOL, "{ef:e} {es:e}");
    // Active side of the same table.
    let x = [50.0, 2.0, 0.1, 5.0, 0.5, 0.1];
    let (ef, es) = jacobian_errors(&m, &t, &x, &u, 0.2);
    assert!(ef <= JAC_TOL && es <= JAC_TOL, "{ef:e} {es:e}");
}

/// (c) Straight baseline (kappa = 0): constant speed and steering follow the
/// circle of radius R = L / tan(beta). omega' = v / R is constant, so RK4
/// integrates omega exactly and reduces to Simpson's rule for s and n: the
/// error per step is at most dt^5 / 2880 max|d^4/dt^4 (v cos omega)| =
/// dt^5 v (v/R)^4 / 2880, and N steps add at most N times that.
#[test]
fn straight_baseline_circle_closed_form() {
    let m = model();
    let l = Params::default().vehicle.wheelbase;
    let t = CurvatureTable::zeroed();
    let mut rng = Lcg(3);
    let mut worst_ratio: f64 = 0.0;
    let mut worst: f64 = 0.0;
    for _ in 0..20 {
        let (v, beta) = (rng.range(1.0, 15.0), rng.range(-0.5, 0.5));
        let (s0, n0, o0) = (
            rng.range(0.0, 10.0),
            rng.range(-2.0, 2.0),
            rng.range(-1.0, 1.0),
        );
        let x0: State = [s0, n0, o0, v, 0.0, beta];
        let (dt, steps) = (0.2f64, 40);
        let c = v * beta.tan() / l; // omega rate = v / R
        let bound = steps as f64 * dt.powi(5) * v * c.powi(4) / 2880.0 + 1e-12 * (1.0 + v * 8.0);
        let mut x = x0;
        for k in 1..=steps {
            x = m.step(&x, &[0.0, 0.0], dt, &t);
            let time = k as f64 * dt;
            let o = o0 + c * time;
            let (s, n) = if c.abs() > 1e-12 {
                (
                    s0 + v / c * (o.sin() - o0.sin()),
                    n0 - v / c * (o.cos() - o0.cos()),
                )
            } else {
                (s0 + v * time * o0.cos(), n0 + v * time * o0.sin())
            };
            let err = (x[0] - s).abs().max((x[1] - n).abs());
            assert!(err <= bound, "err {err:e} > {bound:e}");
            assert!((x[2] - o).abs() <= 1e-12 * (1.0 + o.abs()));
            assert_eq!((x[3], x[4], x[5]), (v, 0.0, beta));
            worst = worst.max(err);
            worst_ratio = worst_ratio.max(err / bound);
        }
    }
    println!("circle: worst error {worst:e} m ({worst_ratio:.2} of the Simpson bound)");
}

/// (c) Constant jerk straight ahead (omega = beta = 0): a, v, s are
/// polynomials of degree 1, 2, 3 in t, which RK4 integrates exactly, so only
/// rounding remains (1e-12 relative).
#[test]
fn straight_baseline_constant_jerk_closed_form() {
    let m = model();
    let t = CurvatureTable::zeroed();
    let (s0, v0, a0, j) = (3.0, 4.0, 1.0, -0.4);
    let mut x: State = [s0, 0.5, 0.0, v0, a0, 0.0];
    let dt = 0.2;
    for k in 1..=40 {
        x = m.step(&x, &[j, 0.0], dt, &t);
        let time = k as f64 * dt;
        let a = a0 + j * time;
        let v = v0 + a0 * time + 0.5 * j * time * time;
        let s = s0 + v0 * time + 0.5 * a0 * time * time + j * time.powi(3) / 6.0;
        assert!((x[4] - a).abs() <= 1e-12 * (1.0 + a.abs()));
        assert!((x[3] - v).abs() <= 1e-12 * (1.0 + v.abs()));
        assert!(
            (x[0] - s).abs() <= 1e-12 * (1.0 + s.abs()),
            "{} vs {s}",
            x[0]
        );
        assert_eq!((x[1], x[2], x[5]), (0.5, 0.0, 0.0));
    }
    // The fitted straight baseline has zero curvature in its table.
    let pts: Vec<(f64, f64)> = (0..30).map(|k| (2.0 * k as f64, 0.0)).collect();
    let mut b = new_baseline();
    assert!(fit_baseline(
        &mut b,
        &Params::default(),
        &sketch_from_xy(&pts, false),
        Some(0.0)
    )
    .is_success());
    let mut tb = Box::new(CurvatureTable::zeroed());
    assert_eq!(tb.build(&b), Status::Ok);
    let n = tb.count as usize;
    assert!(tb.kappa[..n]
        .iter()
        .chain(&tb.dkappa_ds[..n])
        .all(|k| k.abs() < 1e-12));
}

/// The Cartesian kinematic bicycle of the rear axle, state
/// [X, Y, yaw, v, a, beta], written independently of the library.
fn cartesian_f(l: f64, z: &[f64; 6], u: &Control) -> [f64; 6] {
    let [_, _, yaw, v, a, beta] = *z;
    [
        v * yaw.cos(),
        v * yaw.sin(),
        v * beta.tan() / l,
        a,
        u[0],
        u[1],
    ]
}

fn cartesian_rk4(l: f64, z: &[f64; 6], u: &Control, dt: f64) -> [f64; 6] {
    let add = |z: &[f64; 6], c: f64, k: &[f64; 6]| {
        let mut o = *z;
        for i in 0..6 {
            o[i] += c * k[i];
        }
        o
    };
    let k1 = cartesian_f(l, z, u);
    let k2 = cartesian_f(l, &add(z, 0.5 * dt, &k1), u);
    let k3 = cartesian_f(l, &add(z, 0.5 * dt, &k2), u);
    let k4 = cartesian_f(l, &add(z, dt, &k3), u);
    let mut o = *z;
    for i in 0..6 {
        o[i] += dt / 6.0 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]);
    }
    o
}

/// (d) The Frenet model mapped through `cartesian_pose` against the
/// Cartesian bicycle (RK4, dt = 0.01 s) under the same zero-order-hold
/// controls, 40 steps of 0.2 s (8 s) on random curved baselines. Controls: a
/// gentle lane-keeping steer (from the Frenet state) plus random jerk and
/// steer-rate perturbations; the Cartesian model replays the same sequence.
///
/// Finding: one RK4 step per 0.2 s does NOT reach 1e-3 m on curved
/// baselines: kappa(s) of the quartic baseline is only C1 in s, and at
/// 8-10 m/s one step spans about one knot interval, so RK4 loses its order
/// (measured up to 2.3e-2 m; the same step on a straight baseline is within
/// 2e-4 m, the Cartesian bicycle's own RK4 error). Four substeps
/// (`step_substeps`, 0.05 s) stay below 1e-3 m (measured 5.7e-4 m).
#[test]
fn frenet_matches_cartesian_bicycle() {
    let m = model();
    let l = m.wheelbase;
    let mut rng = Lcg(21);
    let (mut worst1, mut worst4): (f64, f64) = (0.0, 0.0);
    for _ in 0..20 {
        let (b, t) = curved(&mut rng, 45);
        let mut x: State = [
            rng.range(3.0, 10.0),
            rng.range(-1.0, 1.0),
            rng.range(-0.2, 0.2),
            rng.range(4.0, 10.0),
            rng.range(-0.5, 0.5),
            rng.range(-0.05, 0.05),
        ];
        let mut x1 = x;
        let (px, py, yaw) = cartesian_pose(&b, &x).unwrap();
        let mut z = [px, py, yaw, x[3], x[4], x[5]];
        for _ in 0..40 {
            let (k, _) = t.eval(x[0]);
            let beta_des = (l * (k - 0.02 * x[1] - 0.15 * x[2])).atan();
            let u = [
                rng.range(-1.0, 1.0) - 0.5 * x[4],
                rng.range(-0.05, 0.05) + (beta_des - x[5]),
            ];
            x = m.step_substeps(&x, &u, 0.2, 4, &t);
            x1 = m.step(&x1, &u, 0.2, &t);
            for _ in 0..20 {
                z = cartesian_rk4(l, &z, &u, 0.01);
            }
            assert!(x[0] < b.length, "left the baseline");
            let (px, py, _) = cartesian_pose(&b, &x).unwrap();
            let err = (px - z[0]).hypot(py - z[1]);
            assert!(err <= 1e-3, "position error {err:e} m at {x:?}");
            let (qx, qy, _) = cartesian_pose(&b, &x1).unwrap();
            let err1 = (qx - z[0]).hypot(qy - z[1]);
            assert!(err1 <= 5e-2, "single-step position error {err1:e} m");
            worst4 = worst4.max(err);
            worst1 = worst1.max(err1);
        }
    }
    println!("frenet vs cartesian: 1 RK4 step {worst1:e} m, 4 substeps {worst4:e} m");
}

/// The substepped map's Jacobians are exact too.
#[test]
fn substep_jacobians_match_finite_differences() {
    let mut rng = Lcg(17);
    let m = model();
    let (b, t) = curved(&mut rng, 40);
    for _ in 0..50 {
        let x = random_state(&mut rng, b.length);
        let u = random_control(&mut rng);
        let (_, a, bm) = m.step_substeps_with_jacobians(&x, &u, 0.2, 4, &t);
        for j in 0..L2C_MPC_STATES + L2C_MPC_CONTROLS {
            let (mut xp, mut xm, mut up, mut um) = (x, x, u, u);
            let h;
            if j < L2C_MPC_STATES {
                h = fd_step(x[j]);
                xp[j] += h;
                xm[j] -= h;
            } else {
                h = fd_step(u[j - L2C_MPC_STATES]);
                up[j - L2C_MPC_STATES] += h;
                um[j - L2C_MPC_STATES] -= h;
            }
            let sp = m.step_substeps(&xp, &up, 0.2, 4, &t);
            let sm = m.step_substeps(&xm, &um, 0.2, 4, &t);
            for i in 0..L2C_MPC_STATES {
                let an = if j < L2C_MPC_STATES {
                    a[i][j]
                } else {
                    bm[i][j - L2C_MPC_STATES]
                };
                let fd = (sp[i] - sm[i]) / (2.0 * h);
                assert!(
                    (an - fd).abs() <= JAC_TOL * (1.0 + an.abs()),
                    "{an} vs {fd}"
                );
            }
        }
    }
    // substeps = 1 is `step`; 0 is clamped to 1.
    let x = random_state(&mut rng, b.length);
    let u = random_control(&mut rng);
    assert_eq!(m.step_substeps(&x, &u, 0.2, 0, &t), m.step(&x, &u, 0.2, &t));
    assert_eq!(
        m.step_substeps_with_jacobians(&x, &u, 0.2, 1, &t),
        m.step_with_jacobians(&x, &u, 0.2, &t)
    );
}

fn any_f64() -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => -1e3f64..1e3,
        1 => any::<u64>().prop_map(f64::from_bits),
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
        1 => Just(f64::NEG_INFINITY),
        1 => Just(0.0),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 512, ..ProptestConfig::default() })]

    /// (e) No panics on arbitrary (NaN, infinite, huge) inputs.
    #[test]
    fn no_panic_on_any_input(
        x in proptest::array::uniform6(any_f64()),
        u in proptest::array::uniform2(any_f64()),
        dt in any_f64(),
        wheelbase in any_f64(),
        kappa in any_f64(),
    ) {
        let t = constant_table(kappa);
        let m = FrenetBicycle { wheelbase };
        for table in [&*t, &CurvatureTable::zeroed()] {
            let _ = m.f(&x, &u, table);
            let (_fx, _fu): (MatXX, MatXU) = m.jacobians(&x, &u, table);
            let _ = m.step(&x, &u, dt, table);
            let _ = m.step_with_jacobians(&x, &u, dt, table);
            let _ = m.step_substeps_with_jacobians(&x, &u, dt, x[1].to_bits() as u32, table);
            let _ = table.eval(x[0]);
        }
        let mut rng = Lcg(x[0].to_bits());
        let (b, _) = curved(&mut rng, 8);
        let _ = cartesian_pose(&b, &x);
        let mut broken = Box::new(*t);
        broken.count = u32::MAX;
        broken.spacing = dt;
        broken.length = x[1];
        let _ = broken.eval(x[0]);
    }
}

/// `cartesian_pose` on a known point: yaw wraps, n moves along the left
/// normal, and s outside the domain is refused.
#[test]
fn cartesian_pose_basics() {
    let mut rng = Lcg(8);
    let (b, _) = curved(&mut rng, 20);
    let s = 0.5 * b.length;
    let pt = b.point_at_s(s).unwrap();
    let (x, y, yaw) = cartesian_pose(&b, &[s, 1.5, 3.0, 0.0, 0.0, 0.0]).unwrap();
    assert!((x - (pt.x - 1.5 * pt.tangent_y)).abs() < 1e-12);
    assert!((y - (pt.y + 1.5 * pt.tangent_x)).abs() < 1e-12);
    assert!(yaw.abs() <= std::f64::consts::PI);
    assert!(((yaw - pt.heading - 3.0).sin()).abs() < 1e-12);
    assert!(((yaw - pt.heading - 3.0).cos() - 1.0).abs() < 1e-12);
    assert!(cartesian_pose(&b, &[-1.0, 0.0, 0.0, 0.0, 0.0, 0.0]).is_none());
    assert!(cartesian_pose(&b, &[b.length + 1.0, 0.0, 0.0, 0.0, 0.0, 0.0]).is_none());
    assert!(cartesian_pose(&b, &[s, f64::NAN, 0.0, 0.0, 0.0, 0.0]).is_none());
}
