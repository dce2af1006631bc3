//! Arc length s(p) of the baseline (`src/spline/arclength.rs`) against an
//! independent reference: the curve evaluated from its control points only
//! (`common::RefCurve`, the closed-form cardinal basis) and its speed
//! |C'(p)| integrated by adaptive Gauss-Kronrod (7-15 points, each knot
//! interval on its own, bisected until the Kronrod-Gauss difference is
//! below 1e-13 of the piece's length), over the whole accepted range of `dist_max` ([0.1, 50]
//! m) and `c_reg` ([L2C_MIN_C_REG = 1e-8, 1e3]).

// The Kronrod nodes and weights as published (30 digits).
#![allow(clippy::excessive_precision)]

mod common;
use common::*;
use lab2car::{fit_baseline, Params, Sketch, Status};

/// Gauss-Kronrod 7-15 nodes on [0, 1] of [-1, 1] (positive half, the
/// centre first) and weights; the Gauss 7-point rule uses every other node.
const XK: [f64; 8] = [
    0.0,
    0.207_784_955_007_898_467_600_689_403_773,
    0.405_845_151_377_397_166_906_606_412_077,
    0.586_087_235_467_691_130_294_144_845_694,
    0.741_531_185_599_394_439_863_864_773_281,
    0.864_864_423_359_769_072_789_712_788_641,
    0.949_107_912_342_758_524_526_189_684_048,
    0.991_455_371_120_812_639_206_854_697_526,
];
const WK: [f64; 8] = [
    0.209_482_141_084_727_828_012_999_174_892,
    0.204_432_940_075_298_892_414_161_999_235,
    0.190_350_578_064_785_409_913_256_402_421,
    0.169_004_726_639_267_902_826_583_426_599,
    0.140_653_259_715_525_918_745_189_590_510,
    0.104_790_010_322_250_183_839_876_322_542,
    0.063_092_092_629_978_553_290_700_663_189,
    0.022_935_322_010_529_224_963_732_008_059,
];
/// Gauss 7-point weights at XK[0], XK[2], XK[4], XK[6].
const WG: [f64; 4] = [
    0.417_959_183_673_469_387_755_102_040_816,
    0.381_830_050_505_118_944_950_369_775_489,
    0.279_705_391_489_276_667_901_467_771_424,
    0.129_484_966_168_869_693_270_611_432_679,
];

/// (Kronrod estimate, |Kronrod - Gauss|) of the integral of f over [a, b].
fn gk15(f: &dyn Fn(f64) -> f64, a: f64, b: f64) -> (f64, f64) {
    let (c, h) = (0.5 * (a + b), 0.5 * (b - a));
    let f0 = f(c);
    let (mut k, mut g) = (WK[0] * f0, WG[0] * f0);
    for i in 1..8 {
        let s = f(c - h * XK[i]) + f(c + h * XK[i]);
        k += WK[i] * s;
        if i % 2 == 0 {
            g += WG[i / 2] * s;
        }
    }
    (k * h, (k - g).abs() * h)
}

/// Adaptive Gauss-Kronrod: bisects each piece until its error estimate
/// is below 1e-13 of its own length in metres (at least 1e-13 m per unit
/// of progress; at most 24 levels), so the reference is within about 1e-11
/// m on a 100 m baseline.
fn adaptive(f: &dyn Fn(f64) -> f64, a: f64, b: f64, depth: u32) -> f64 {
    let (k, e) = gk15(f, a, b);
    if e <= 1e-13 * k.abs().max(b - a) || depth >= 24 {
        return k;
    }
    let m = 0.5 * (a + b);
    adaptive(f, a, m, depth + 1) + adaptive(f, m, b, depth + 1)
}

/// The reference s(p) at progress `ps` (ascending): each knot interval
/// [1.5 + i, 2.5 + i] (the curve is one polynomial on each) integrated
/// once, the partial one up to each p on its own.
fn reference_s(r: &RefCurve, ps: &[f64]) -> Vec<f64> {
    let f = |q: f64| r.speed(q);
    let (mut lo, mut s) = (r.p_min, 0.0);
    let mut out = Vec::with_capacity(ps.len());
    for &p in ps {
        while lo + 1.0 <= p {
            s += adaptive(&f, lo, lo + 1.0, 0);
            lo += 1.0;
        }
        out.push(s + if p > lo { adaptive(&f, lo, p, 0) } else { 0.0 });
    }
    out
}

/// Sketches: a U-turn of radius 5 m, a zigzag with 2 m kinks, random
/// road-like polylines (spacing 0.5-5 m, turns up to 0.5 and 1.5 rad a
/// step).
fn sketches() -> Vec<Sketch> {
    let uturn: Vec<(f64, f64)> = (0..30)
        .map(|k| {
            let a = std::f64::consts::PI * k as f64 / 29.0;
            (20.0 + 5.0 * a.sin(), 5.0 - 5.0 * a.cos())
        })
        .collect();
    let zigzag: Vec<(f64, f64)> = (0..25)
        .map(|k| (3.0 * k as f64, if k % 2 == 0 { 0.0 } else { 2.0 }))
        .collect();
    let mut v = vec![
        sketch_from_xy(&uturn, false),
        sketch_from_xy(&zigzag, false),
    ];
    let mut rng = Lcg(23);
    for i in 0..4 {
        let turn = if i % 2 == 0 { 0.5 } else { 1.5 };
        v.push(random_sketch(&mut rng, 40, (0.5, 5.0), turn));
    }
    v
}

/// The arc length's documented accuracy: `L2C_ARC_TOLERANCE` [m] on a
/// baseline up to `L2C_ARC_LONG` long, `L2C_ARC_RELATIVE` of the length
/// beyond.
const ARC_TOLERANCE: f64 = lab2car::spline::arclength::L2C_ARC_TOLERANCE;
const ARC_LONG: f64 = lab2car::spline::arclength::L2C_ARC_LONG;
const ARC_RELATIVE: f64 = lab2car::spline::arclength::L2C_ARC_RELATIVE;

/// s(p) at 9 points per progress unit (off the table's nodes too) and the
/// length, on 6 sketches at each of 7 x 7 (dist_max, c_reg) spanning the
/// accepted ranges.
#[test]
fn arc_length_matches_adaptive_gauss_kronrod_over_the_accepted_range() {
    let dists = [0.1, 0.3, 1.0, 3.0, 10.0, 30.0, 50.0];
    let c_regs = [1e-8, 1e-6, 1e-4, 1e-2, 1.0, 1e2, 1e3];
    let sketches = sketches();
    let mut worst: f64 = 0.0;
    let mut worst_rel: f64 = 0.0;
    let mut long = 0;
    let mut fitted = 0;
    for &dist in &dists {
        for &c_reg in &c_regs {
            let mut params = Params::default();
            params.baseline.dist_max = dist;
            params.baseline.c_reg = c_reg;
            for sk in &sketches {
                let mut b = new_baseline();
                if fit_baseline(&mut b, &params, sk, None) != Status::Ok {
                    continue;
                }
                fitted += 1;
                let r = RefCurve::from_baseline(&b);
                let m = ((r.p_max - r.p_min) * 9.0).ceil() as usize;
                let ps: Vec<f64> = (0..=m)
                    .map(|j| (r.p_min + j as f64 / 9.0).min(r.p_max))
                    .collect();
                let refs = reference_s(&r, &ps);
                let mut err = (b.length - refs[m]).abs();
                for (&p, &s_ref) in ps.iter().zip(refs.iter()) {
                    err = err.max((b.s_of_p(p) - s_ref).abs());
                }
                let bound = if b.length <= ARC_LONG {
                    worst = worst.max(err);
                    ARC_TOLERANCE
                } else {
                    long += 1;
                    worst_rel = worst_rel.max(err / b.length);
                    ARC_RELATIVE * b.length
                };
                assert!(
                    err <= bound,
                    "dist_max {dist} c_reg {c_reg}: length {} m, error {err:e} m",
                    b.length
                );
            }
        }
    }
    println!(
        "worst arc length error: {worst:.3e} m up to {ARC_LONG} m of length; {worst_rel:.3e} of the length on the {long} longer of {fitted} fits"
    );
    assert!(fitted >= 200, "only {fitted} fits");
}
