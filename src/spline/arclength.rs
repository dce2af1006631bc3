//! Arc length s <-> progress p (DESIGN.md: downstream stages work in s).
//!
//! s(p) = integral from p_min to p of |C'(q)| dq. A table holds, at every
//! 1/`L2C_ARC_SUBDIVISIONS` of progress, s (each sub-interval integrated by
//! 4-point Gauss-Lobatto, exact for degree 5; the integrand is the square
//! root of a degree-6 polynomial, smooth inside a knot interval, and every
//! sub-interval lies inside one), ds/dp and d2s/dp2. Between entries s(p) is
//! the quintic Hermite interpolant of those six values, so s(p) costs one
//! Horner scheme and p(s) inverts the same polynomial exactly (Newton steps
//! safeguarded by bisection), making s(p(s)) = s to rounding.

use crate::config::{L2C_ARC_SUBDIVISIONS, L2C_ARC_TABLE_LEN, L2C_MAX_SPLINE_UNITS};
use crate::spline::segments::{slope, speed_and_rate};
use crate::spline::Baseline;
use crate::Real;

/// Interior Gauss-Lobatto abscissa on [-1, 1], 4 points: 1/sqrt(5).
const LOBATTO_X: Real = 0.447_213_595_499_957_9;
/// Gauss-Lobatto weights: end points 1/6, interior points 5/6.
const LOBATTO_W: [Real; 2] = [1.0 / 6.0, 5.0 / 6.0];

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
    /// sub-intervals integrated by 4-point Gauss-Lobatto in its local u
    /// (nodes -1, -1/sqrt 5, 1/sqrt 5, 1 with weights 1/6, 5/6, 5/6, 1/6;
    /// exact for degree 5, like 3-point Gauss-Legendre). Its end nodes are
    /// the table's own ds/dp samples, so each sub-interval costs two new
    /// speed evaluations besides the one at its end.
    pub(crate) fn build_arc_table(&mut self) {
        let units = self.n().saturating_sub(4).min(L2C_MAX_SPLINE_UNITS);
        let len = (units * L2C_ARC_SUBDIVISIONS + 1).min(L2C_ARC_TABLE_LEN);
        let half = 0.5 * ARC_STEP;
        let mut s = 0.0;
        let mut k = 0usize;
        for j in 0..units {
            let (cx, cy) = (self.seg_x[j], self.seg_y[j]);
            let speed = |u: Real| {
                let dx = slope(&cx, u);
                let dy = slope(&cy, u);
                libm::sqrt(dx * dx + dy * dy)
            };
            // Entries at segment starts use this segment's u = 0.
            let mut start = speed_and_rate(&cx, &cy, 0.0);
            for m in 0..L2C_ARC_SUBDIVISIONS {
                let u0 = m as Real * ARC_STEP;
                if k < len {
                    self.arc_table[k] = s;
                    self.arc_speed[k] = start.0;
                    self.arc_rate[k] = start.1;
                }
                let end = speed_and_rate(&cx, &cy, u0 + ARC_STEP);
                let mid = u0 + half;
                let acc = LOBATTO_W[0] * (start.0 + end.0)
                    + LOBATTO_W[1]
                        * (speed(mid - half * LOBATTO_X) + speed(mid + half * LOBATTO_X));
                s += acc * half;
                start = end;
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
        match (self.hermite(k), self.arc_table.get(k + 1)) {
            // Clamped to the interval's table values: exact at the nodes and
            // never outside [0, length], whatever the rounding of the quintic.
            (Some((s0, h)), Some(&s1)) => {
                let s = s0 + h.value(tau);
                if s < s0 {
                    s0
                } else if s > s1 {
                    s1
                } else {
                    s
                }
            }
            _ => 0.0,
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
        self.clamp_p(self.p_min + (k as Real + t) * ARC_STEP)
    }
}
