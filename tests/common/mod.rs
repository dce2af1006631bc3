//! Test-only references, written independently of the library's code paths:
//! the quartic cardinal B-spline in closed (truncated-power) form, a dense
//! Householder least-squares solve, golden-section closest-point search and
//! composite Simpson arc length.
#![allow(dead_code)]
#![allow(clippy::needless_range_loop)]

pub mod check;

use lab2car::{Baseline, Sketch, Waypoint};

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
}

/// Centred order-5 cardinal B-spline M(x) and its first two derivatives,
/// from its symmetric piecewise form (no cancellation):
/// |x| <= 1/2: (115 - 120 x^2 + 48 x^4) / 192,
/// 1/2 <= |x| <= 3/2: (55 + 20 |x| - 120 x^2 + 80 |x|^3 - 16 x^4) / 96,
/// 3/2 <= |x| <= 5/2: (5 - 2 |x|)^4 / 384.
pub fn cardinal(x: f64, deriv: u32) -> f64 {
    let a = x.abs();
    let sg = if x < 0.0 { -1.0 } else { 1.0 };
    if a >= 2.5 {
        return 0.0;
    }
    match deriv {
        0 => {
            if a <= 0.5 {
                (115.0 - 120.0 * a * a + 48.0 * a.powi(4)) / 192.0
            } else if a <= 1.5 {
                (55.0 + 20.0 * a - 120.0 * a * a + 80.0 * a.powi(3) - 16.0 * a.powi(4)) / 96.0
            } else {
                (5.0 - 2.0 * a).powi(4) / 384.0
            }
        }
        1 => {
            sg * if a <= 0.5 {
                (-240.0 * a + 192.0 * a.powi(3)) / 192.0
            } else if a <= 1.5 {
                (20.0 - 240.0 * a + 240.0 * a * a - 64.0 * a.powi(3)) / 96.0
            } else {
                -8.0 * (5.0 - 2.0 * a).powi(3) / 384.0
            }
        }
        _ => {
            if a <= 0.5 {
                (-240.0 + 576.0 * a * a) / 192.0
            } else if a <= 1.5 {
                (-240.0 + 480.0 * a - 192.0 * a * a) / 96.0
            } else {
                48.0 * (5.0 - 2.0 * a).powi(2) / 384.0
            }
        }
    }
}

/// Reference evaluation of a baseline's curve from its control points only.
pub struct RefCurve {
    pub cx: Vec<f64>,
    pub cy: Vec<f64>,
    pub p_min: f64,
    pub p_max: f64,
}

impl RefCurve {
    pub fn from_baseline(b: &Baseline) -> RefCurve {
        let n = b.n_ctrl as usize;
        RefCurve {
            cx: b.ctrl_x[..n].to_vec(),
            cy: b.ctrl_y[..n].to_vec(),
            p_min: 1.5,
            p_max: n as f64 - 2.5,
        }
    }
    /// Position (deriv 0) or derivative w.r.t. p.
    pub fn eval(&self, p: f64, deriv: u32) -> (f64, f64) {
        let mut x = 0.0;
        let mut y = 0.0;
        let lo = (p - 2.5).floor().max(0.0) as usize;
        let hi = ((p + 2.5).ceil() as usize).min(self.cx.len() - 1);
        for i in lo..=hi {
            let w = cardinal(p - i as f64, deriv);
            x += w * self.cx[i];
            y += w * self.cy[i];
        }
        (x, y)
    }
    pub fn speed(&self, p: f64) -> f64 {
        let (dx, dy) = self.eval(p, 1);
        dx.hypot(dy)
    }
    /// Arc length from p_min to p by composite Simpson with step <= 1e-3.
    pub fn arc_length(&self, p: f64) -> f64 {
        let m = (((p - self.p_min) / 1e-3).ceil() as usize).max(2) & !1usize;
        let m = m.max(2);
        let h = (p - self.p_min) / m as f64;
        let mut acc = self.speed(self.p_min) + self.speed(p);
        for k in 1..m {
            let w = if k % 2 == 1 { 4.0 } else { 2.0 };
            acc += w * self.speed(self.p_min + k as f64 * h);
        }
        acc * h / 3.0
    }
    pub fn dist2(&self, p: f64, qx: f64, qy: f64) -> f64 {
        let (x, y) = self.eval(p, 0);
        (x - qx).powi(2) + (y - qy).powi(2)
    }
    /// All local minima of the squared distance over the domain: dense
    /// sampling (step 2e-3) refined by golden-section search. Sorted by distance.
    pub fn local_minima(&self, qx: f64, qy: f64) -> Vec<(f64, f64)> {
        let step = 2e-3;
        let m = ((self.p_max - self.p_min) / step).ceil() as usize;
        let ps: Vec<f64> = (0..=m)
            .map(|k| (self.p_min + k as f64 * step).min(self.p_max))
            .collect();
        let ds: Vec<f64> = ps.iter().map(|&p| self.dist2(p, qx, qy)).collect();
        let mut out = Vec::new();
        for k in 0..ds.len() {
            let left = if k == 0 { f64::INFINITY } else { ds[k - 1] };
            let right = if k + 1 == ds.len() {
                f64::INFINITY
            } else {
                ds[k + 1]
            };
            if ds[k] <= left && ds[k] <= right {
                let a = ps[k.saturating_sub(1)];
                let b = ps[(k + 1).min(ps.len() - 1)];
                let p = self.golden(a, b, qx, qy);
                let p = self.polish(p, a, b, qx, qy);
                out.push((p, self.dist2(p, qx, qy).sqrt()));
            }
        }
        out.sort_by(|a, b| a.1.partial_cmp(&b.1).unwrap());
        out
    }
    fn golden(&self, mut a: f64, mut b: f64, qx: f64, qy: f64) -> f64 {
        let g = (5f64.sqrt() - 1.0) / 2.0;
        for _ in 0..200 {
            if b - a < 1e-13 {
                break;
            }
            let c = b - g * (b - a);
            let d = a + g * (b - a);
            if self.dist2(c, qx, qy) < self.dist2(d, qx, qy) {
                b = d;
            } else {
                a = c;
            }
        }
        0.5 * (a + b)
    }
    /// Golden section compares distances, which are flat at a minimum (it
    /// resolves p only to ~sqrt(eps)). Polish by bisection on the
    /// orthogonality condition g(p) = (C(p) - q) . C'(p) = 0, which is
    /// resolved to rounding, within a small bracket around the golden result.
    fn polish(&self, p: f64, a: f64, b: f64, qx: f64, qy: f64) -> f64 {
        let g = |p: f64| {
            let (x, y) = self.eval(p, 0);
            let (dx, dy) = self.eval(p, 1);
            (x - qx) * dx + (y - qy) * dy
        };
        let mut lo = (p - 1e-4).max(a);
        let mut hi = (p + 1e-4).min(b);
        let (glo, ghi) = (g(lo), g(hi));
        if !(glo < 0.0 && ghi > 0.0) {
            return p; // no sign change: keep the golden-section answer
        }
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if mid <= lo || mid >= hi {
                break;
            }
            if g(mid) < 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        0.5 * (lo + hi)
    }

    /// Signed lateral offset of q from the curve point at p (left positive).
    pub fn lateral(&self, p: f64, qx: f64, qy: f64) -> f64 {
        let (x, y) = self.eval(p, 0);
        let (dx, dy) = self.eval(p, 1);
        let sp = dx.hypot(dy);
        (-(qx - x) * dy + (qy - y) * dx) / sp
    }
}

/// Householder QR least squares: minimises ||A x - b|| for a dense m x n A (m >= n).
pub fn least_squares(mut a: Vec<Vec<f64>>, mut b: Vec<f64>) -> Vec<f64> {
    let m = a.len();
    let n = a[0].len();
    for j in 0..n {
        let norm: f64 = (j..m).map(|i| a[i][j] * a[i][j]).sum::<f64>().sqrt();
        if norm == 0.0 {
            continue;
        }
        let alpha = if a[j][j] > 0.0 { -norm } else { norm };
        let mut v: Vec<f64> = (j..m).map(|i| a[i][j]).collect();
        v[0] -= alpha;
        let vnorm2: f64 = v.iter().map(|x| x * x).sum();
        if vnorm2 == 0.0 {
            continue;
        }
        for k in j..n {
            let dot: f64 = (j..m).map(|i| v[i - j] * a[i][k]).sum();
            let f = 2.0 * dot / vnorm2;
            for i in j..m {
                a[i][k] -= f * v[i - j];
            }
        }
        let dot: f64 = (j..m).map(|i| v[i - j] * b[i]).sum();
        let f = 2.0 * dot / vnorm2;
        for i in j..m {
            b[i] -= f * v[i - j];
        }
    }
    let mut x = vec![0.0; n];
    for i in (0..n).rev() {
        let mut s = b[i];
        for k in i + 1..n {
            s -= a[i][k] * x[k];
        }
        x[i] = s / a[i][i];
    }
    x
}

/// A random smooth sketch: `k` waypoints, spacing in [spacing_lo, spacing_hi],
/// heading changing by at most `turn` per step. With timestamps at 0.5 s.
pub fn random_sketch(rng: &mut Lcg, k: usize, spacing: (f64, f64), turn: f64) -> Sketch {
    let mut x = rng.range(-50.0, 50.0);
    let mut y = rng.range(-50.0, 50.0);
    let mut h = rng.range(-3.0, 3.0);
    let mut pts = Vec::with_capacity(k);
    for i in 0..k {
        pts.push(Waypoint {
            x,
            y,
            t: 0.5 * i as f64,
        });
        h += rng.range(-turn, turn);
        let d = rng.range(spacing.0, spacing.1);
        x += d * h.cos();
        y += d * h.sin();
    }
    Sketch::from_points(&pts, true).unwrap()
}

pub fn sketch_from_xy(xy: &[(f64, f64)], timed: bool) -> Sketch {
    let pts: Vec<Waypoint> = xy
        .iter()
        .enumerate()
        .map(|(i, &(x, y))| Waypoint {
            x,
            y,
            t: 0.5 * i as f64,
        })
        .collect();
    Sketch::from_points(&pts, timed).unwrap()
}

pub fn new_baseline() -> Box<Baseline> {
    Box::new(Baseline::zeroed())
}

/// The baseline of the path `xy` (no timestamps) with the default
/// parameters and ego heading `heading`; the fit must succeed.
pub fn fitted_path(xy: &[(f64, f64)], heading: f64) -> Box<Baseline> {
    let mut b = new_baseline();
    let st = lab2car::fit_baseline(
        &mut b,
        &lab2car::Params::default(),
        &sketch_from_xy(xy, false),
        Some(heading),
    );
    assert_eq!(st, lab2car::Status::Ok);
    b
}
