//! Arc length s <-> progress p (DESIGN.md: downstream stages work in s).
//!
//! s(p) = integral from p_min to p of |C'(q)| dq. A table holds, at every
//! 1/`L2C_ARC_SUBDIVISIONS` of progress, s, ds/dp and d2s/dp2. Each table
//! sub-interval (inside one knot interval, where the integrand, the square
//! root of a degree-6 polynomial, is smooth) is integrated by composite
//! 8-point Gauss-Legendre on 1, 2, 4, ... 2^`ARC_MAX_LEVEL` pieces until
//! two levels agree to `ARC_REL_TOL` of the sub-interval's length. s(p)
//! between table entries is the table entry plus the same adaptive
//! quadrature from the entry to p, so s(p) is accurate to
//! [`L2C_ARC_TOLERANCE`] on a baseline up to [`L2C_ARC_LONG`], to
//! [`L2C_ARC_RELATIVE`] of the length beyond (tests/arclength.rs: against
//! an independent adaptive Gauss-Kronrod over the accepted range of
//! `dist_max` and `c_reg`). p(s) starts from the quintic Hermite
//! interpolant of the table's six values on the bracketing sub-interval
//! (inverted by Newton steps safeguarded by bisection) and corrects it by
//! Newton steps on the quadrature's s(p), whose derivative |C'(p)| is
//! exact, so s(p(s)) = s to the quadrature's accuracy.

use crate::config::{L2C_ARC_SUBDIVISIONS, L2C_ARC_TABLE_LEN, L2C_MAX_SPLINE_UNITS};
use crate::spline::segments::{slope, speed_and_rate};
use crate::spline::Baseline;
use crate::Real;

/// Positive 8-point Gauss-Legendre abscissae on [-1, 1] (exact for degree 15).
const GAUSS_X: [Real; 4] = [
    0.183_434_642_495_649_8,
    0.525_532_409_916_329,
    0.796_666_477_413_626_7,
    0.960_289_856_497_536_2,
];
/// Their weights.
const GAUSS_W: [Real; 4] = [
    0.362_683_783_378_362,
    0.313_706_645_877_887_3,
    0.222_381_034_453_374_5,
    0.101_228_536_290_376_3,
];

/// Most halvings of the adaptive quadrature of one sub-interval: at most
/// 2^`ARC_MAX_LEVEL` pieces of 8 Gauss points.
pub const ARC_MAX_LEVEL: u32 = 6;

/// Two quadrature levels agreeing to this fraction of the sub-interval's
/// length (or of its progress width, for a nearly stationary curve) end
/// the refinement.
pub const ARC_REL_TOL: Real = 1e-13;

/// Documented accuracy of s(p) [m] against the exact arc length of the
/// fitted curve, on a baseline up to [`L2C_ARC_LONG`] long (any accepted
/// `dist_max`, `c_reg`; tests/arclength.rs measures 1.3e-11 m).
pub const L2C_ARC_TOLERANCE: Real = 1e-6;

/// Length [m] up to which [`L2C_ARC_TOLERANCE`] holds.
pub const L2C_ARC_LONG: Real = 1e4;

/// Relative accuracy of s(p) on a longer baseline. Only fits that leave
/// their sketch by kilometres are that long for a sketch of the capacity's
/// size: at the smallest `c_reg` with control points that no waypoint
/// constrains (measured: 11-1,562 km from ~111 m sketches at `dist_max` 3,
/// `c_reg` <= 1e-6, within 5.6e-8 of their length), where the speed
/// nearly vanishes inside a sub-interval and the quadrature reaches its
/// level cap.
pub const L2C_ARC_RELATIVE: Real = 1e-7;

/// Newton corrections of [`Baseline::p_of_s`] on the quadrature's s(p).
pub const P_OF_S_CORRECTIONS: u32 = 4;

/// Newton iteration cap of [`Baseline::p_of_s`].
pub const P_OF_S_MAX_ITERATIONS: u32 = 12;

/// Width of one arc-table sub-interval in progress units.
pub const ARC_STEP: Real = 1.0 / L2C_ARC_SUBDIVISIONS as Real;

/// Quintic Hermite polynomial s(tau) - s_k = sum_{m=1..5} b_m tau^m on one
/// sub-interval, tau = (p - p_k) / h.
#[derive(Clone, Copy)]
struct Hermite {
    b: [Real; 5],
}

impl Hermite {
    /// From the increment `delta` = s_{k+1} - s_k and the end slopes d0, d1
    /// (ds/dp) and curvatures e0, e1 (d2s/dp2), with step h.
    fn new(delta: Real, d0: Real, d1: Real, e0: Real, e1: Real, h: Real) -> Hermite {
        let (hd0, hd1) = (h * d0, h * d1);
        let (he0, he1) = (h * h * e0, h * h * e1);
        Hermite {
            b: [
                hd0,
                0.5 * he0,
                10.0 * delta - 6.0 * hd0 - 4.0 * hd1 - 1.5 * he0 + 0.5 * he1,
                -15.0 * delta + 8.0 * hd0 + 7.0 * hd1 + 1.5 * he0 - he1,
                6.0 * delta - 3.0 * hd0 - 3.0 * hd1 - 0.5 * he0 + 0.5 * he1,
            ],
        }
    }
    fn value(&self, t: Real) -> Real {
        let b = &self.b;
        t * (b[0] + t * (b[1] + t * (b[2] + t * (b[3] + t * b[4]))))
    }
    fn slope(&self, t: Real) -> Real {
        let b = &self.b;
        b[0] + t * (2.0 * b[1] + t * (3.0 * b[2] + t * (4.0 * b[3] + t * 5.0 * b[4])))
    }
}

impl Baseline {
    /// Fills the arc tables, `arc_table_len` and `length` from the segments:
    /// each knot interval (segment) is split into `L2C_ARC_SUBDIVISIONS`
    /// sub-intervals, each integrated by the adaptive Gauss-Legendre of
    /// [`speed_integral`] in the segment's local u.
    pub(crate) fn build_arc_table(&mut self) {
        let units = self.n().saturating_sub(4).min(L2C_MAX_SPLINE_UNITS);
        let len = (units * L2C_ARC_SUBDIVISIONS + 1).min(L2C_ARC_TABLE_LEN);
        let mut s = 0.0;
        let mut k = 0usize;
        for j in 0..units {
            let (cx, cy) = (self.seg_x[j], self.seg_y[j]);
            // Entries at segment starts use this segment's u = 0.
            let mut start = speed_and_rate(&cx, &cy, 0.0);
            for m in 0..L2C_ARC_SUBDIVISIONS {
                let u0 = m as Real * ARC_STEP;
                if k < len {
                    self.arc_table[k] = s;
                    self.arc_speed[k] = start.0;
                    self.arc_rate[k] = start.1;
                }
                s += speed_integral(&cx, &cy, u0, u0 + ARC_STEP);
                start = speed_and_rate(&cx, &cy, u0 + ARC_STEP);
                k += 1;
            }
            // The end of the domain: u = 1 on the last segment.
            if j + 1 == units && k < len {
                self.arc_table[k] = s;
                self.arc_speed[k] = start.0;
                self.arc_rate[k] = start.1;
            }
        }
        self.arc_table_len = len as u32;
        self.length = s;
    }

    /// s from table entry k to the fraction `tau` in [0, 1] of its
    /// sub-interval (the adaptive quadrature on its segment).
    fn partial(&self, k: usize, tau: Real) -> Real {
        let j = k / L2C_ARC_SUBDIVISIONS;
        let u0 = (k % L2C_ARC_SUBDIVISIONS) as Real * ARC_STEP;
        match (self.seg_x.get(j), self.seg_y.get(j)) {
            (Some(cx), Some(cy)) => speed_integral(cx, cy, u0, u0 + tau * ARC_STEP),
            _ => 0.0,
        }
    }

    /// ds/dp at the fraction `tau` of table sub-interval k.
    fn partial_speed(&self, k: usize, tau: Real) -> Real {
        let j = k / L2C_ARC_SUBDIVISIONS;
        let u = ((k % L2C_ARC_SUBDIVISIONS) as Real + tau) * ARC_STEP;
        match (self.seg_x.get(j), self.seg_y.get(j)) {
            (Some(cx), Some(cy)) => speed(cx, cy, u),
            _ => 0.0,
        }
    }

    fn table_len(&self) -> usize {
        (self.arc_table_len as usize).min(L2C_ARC_TABLE_LEN)
    }

    /// Hermite interpolant on table interval k (requires k + 1 < table_len).
    fn hermite(&self, k: usize) -> Option<(Real, Hermite)> {
        let s0 = *self.arc_table.get(k)?;
        let s1 = *self.arc_table.get(k + 1)?;
        let d0 = *self.arc_speed.get(k)?;
        let d1 = *self.arc_speed.get(k + 1)?;
        let e0 = *self.arc_rate.get(k)?;
        // The curve is C3 at knots, so |C'| and its derivative are continuous
        // there: one table value serves both neighbouring intervals.
        let e1 = *self.arc_rate.get(k + 1)?;
        Some((s0, Hermite::new(s1 - s0, d0, d1, e0, e1, ARC_STEP)))
    }

    /// Arc length s [m] at progress p (clamped to the valid domain).
    pub fn s_of_p(&self, p: Real) -> Real {
        let p = self.clamp_p(p);
        let len = self.table_len();
        if len < 2 {
            return 0.0;
        }
        let pos = (p - self.p_min) / ARC_STEP;
        // pos >= 0: truncation is floor; the cast saturates (through u32,
        // cheaper than to a 64-bit usize; k is capped at len - 2 below).
        let mut k = pos as u32 as usize;
        if k > len - 2 {
            k = len - 2;
        }
        let tau = pos - k as Real;
        let (Some(&s0), Some(&s1)) = (self.arc_table.get(k), self.arc_table.get(k + 1)) else {
            return 0.0;
        };
        if !(tau > 0.0) {
            return s0;
        }
        if tau >= 1.0 {
            return s1;
        }
        // Clamped to the interval's table values: exact at the nodes and
        // never outside [0, length], whatever the rounding.
        let s = s0 + self.partial(k, tau);
        if s < s0 {
            s0
        } else if s > s1 {
            s1
        } else {
            s
        }
    }

    /// Progress p at arc length s [m] (s clamped to [0, length]).
    ///
    /// Inverts the same Hermite polynomial that [`Baseline::s_of_p`]
    /// evaluates: Newton steps in the bracketing table interval, safeguarded
    /// by bisection, at most `P_OF_S_MAX_ITERATIONS`.
    pub fn p_of_s(&self, s: Real) -> Real {
        let len = self.table_len();
        if len < 2 {
            return self.p_min;
        }
        let table = match self.arc_table.get(..len) {
            Some(t) => t,
            None => return self.p_min,
        };
        let s = if !(s >= 0.0) {
            0.0
        } else if s > self.length {
            self.length
        } else {
            s
        };
        // Largest k <= len - 2 with table[k] <= s (table is non-decreasing).
        let k = table
            .partition_point(|&v| v <= s)
            .saturating_sub(1)
            .min(len - 2);
        let (s0, h) = match self.hermite(k) {
            Some(v) => v,
            None => return self.p_min,
        };
        let target = s - s0;
        let total = h.value(1.0);
        let (mut t_lo, mut t_hi) = (0.0, 1.0);
        let mut t = if total > 0.0 {
            (target / total).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let f_tol = 4.0 * Real::EPSILON * (1.0 + s);
        for _ in 0..P_OF_S_MAX_ITERATIONS {
            let f = h.value(t) - target;
            if f.abs() <= f_tol {
                break;
            }
            if f > 0.0 {
                t_hi = t;
            } else {
                t_lo = t;
            }
            let slope = h.slope(t);
            let next = if slope > 0.0 { t - f / slope } else { t };
            if next > t_lo && next < t_hi {
                let step = next - t;
                t = next;
                if step.abs() <= 4.0 * Real::EPSILON {
                    break;
                }
            } else {
                t = 0.5 * (t_lo + t_hi);
            }
        }
        // Newton corrections on the quadrature's s(p) (derivative |C'|,
        // exact): the Hermite start is within its interpolation error, so
        // one or two steps reach the rounding of the quadrature.
        let f_tol = 8.0 * Real::EPSILON * (1.0 + s);
        for _ in 0..P_OF_S_CORRECTIONS {
            let f = s0 + self.partial(k, t) - s;
            if !(libm::fabs(f) > f_tol) {
                break;
            }
            let d = self.partial_speed(k, t) * ARC_STEP;
            if !(d > 0.0) {
                break;
            }
            let next = (t - f / d).clamp(0.0, 1.0);
            t = next;
            // Quadratic convergence: a step from within 1e-7 m leaves an
            // error far below the tolerance; no further evaluation.
            if libm::fabs(f) < 1e-7 {
                break;
            }
        }
        self.clamp_p(self.p_min + (k as Real + t) * ARC_STEP)
    }
}

/// |C'(u)| on one segment at local u.
fn speed(cx: &[Real; 5], cy: &[Real; 5], u: Real) -> Real {
    let dx = slope(cx, u);
    let dy = slope(cy, u);
    libm::sqrt(dx * dx + dy * dy)
}

/// Composite 8-point Gauss-Legendre of |C'| over [a, b] (local u of one
/// segment) on `pieces` equal pieces.
fn gauss(cx: &[Real; 5], cy: &[Real; 5], a: Real, b: Real, pieces: u32) -> Real {
    let h = (b - a) / pieces as Real;
    let half = 0.5 * h;
    let mut acc = 0.0;
    for i in 0..pieces {
        let mid = a + (i as Real + 0.5) * h;
        let mut q = 0.0;
        for (x, w) in GAUSS_X.iter().zip(GAUSS_W.iter()) {
            q += w * (speed(cx, cy, mid - half * x) + speed(cx, cy, mid + half * x));
        }
        acc += q * half;
    }
    acc
}

/// The arc length of one segment from local u = a to b (a <= b within one
/// table sub-interval): composite Gauss-Legendre on 1, 2, 4, ...
/// 2^`ARC_MAX_LEVEL` pieces until two successive levels agree to
/// `ARC_REL_TOL` of the larger of the length and b - a; the finer one.
fn speed_integral(cx: &[Real; 5], cy: &[Real; 5], a: Real, b: Real) -> Real {
    if !(b > a) {
        return 0.0;
    }
    let mut prev = gauss(cx, cy, a, b, 1);
    let mut pieces = 1u32;
    for _ in 0..ARC_MAX_LEVEL {
        pieces *= 2;
        let next = gauss(cx, cy, a, b, pieces);
        let scale = if libm::fabs(next) > b - a {
            libm::fabs(next)
        } else {
            b - a
        };
        let done = libm::fabs(next - prev) <= ARC_REL_TOL * scale;
        prev = next;
        if done {
            break;
        }
    }
    prev
}
