//! Arc length s <-> progress p (DESIGN.md: downstream stages work in s).
//!
//! s(p) = integral from p_min to p of |C'(q)| dq. A table holds s at every
//! 1/`L2C_ARC_SUBDIVISIONS` of progress, each sub-interval integrated by
//! 6-point Gauss-Legendre (exact for polynomials of degree 11; |C'| is the
//! square root of a degree-6 polynomial and smooth wherever the baseline
//! does not stop). Between table entries the same rule integrates from the
//! entry to p; p(s) inverts it by safeguarded Newton steps.

use crate::config::{L2C_ARC_SUBDIVISIONS, L2C_ARC_TABLE_LEN};
use crate::spline::Baseline;
use crate::Real;

/// Gauss-Legendre abscissae on [-1, 1] (positive half).
const GL_X: [Real; 3] = [
    0.238_619_186_083_196_9,
    0.661_209_386_466_264_5,
    0.932_469_514_203_152,
];
/// Gauss-Legendre weights matching `GL_X`.
const GL_W: [Real; 3] = [
    0.467_913_934_572_691_05,
    0.360_761_573_048_138_6,
    0.171_324_492_379_170_35,
];

/// Newton iteration cap of [`Baseline::p_of_s`].
pub const P_OF_S_MAX_ITERATIONS: u32 = 12;

/// Width of one arc-table sub-interval in progress units.
pub const ARC_STEP: Real = 1.0 / L2C_ARC_SUBDIVISIONS as Real;

impl Baseline {
    /// Arc length of the baseline between progress a and b (b >= a) by one
    /// 6-point Gauss-Legendre rule.
    pub(crate) fn arc_between(&self, a: Real, b: Real) -> Real {
        let half = 0.5 * (b - a);
        let mid = 0.5 * (a + b);
        let mut acc = 0.0;
        for (x, w) in GL_X.iter().zip(GL_W.iter()) {
            acc += w * self.derivatives(mid - half * x).speed();
            acc += w * self.derivatives(mid + half * x).speed();
        }
        acc * half
    }

    /// Fills `arc_table`, `arc_table_len` and `length` from the control points.
    pub(crate) fn build_arc_table(&mut self) {
        let units = self.n().saturating_sub(4);
        let len = (units * L2C_ARC_SUBDIVISIONS + 1).min(L2C_ARC_TABLE_LEN);
        let mut s = 0.0;
        if let Some(first) = self.arc_table.first_mut() {
            *first = 0.0;
        }
        for k in 1..len {
            let a = self.p_min + (k - 1) as Real * ARC_STEP;
            let b = self.p_min + k as Real * ARC_STEP;
            s += self.arc_between(a, b);
            if let Some(e) = self.arc_table.get_mut(k) {
                *e = s;
            }
        }
        self.arc_table_len = len as u32;
        self.length = s;
    }

    fn table(&self) -> &[Real] {
        let len = (self.arc_table_len as usize).min(L2C_ARC_TABLE_LEN);
        self.arc_table.get(..len).unwrap_or(&[])
    }

    /// Arc length s [m] at progress p (clamped to the valid domain).
    pub fn s_of_p(&self, p: Real) -> Real {
        let p = self.clamp_p(p);
        let table = self.table();
        if table.len() < 2 {
            return 0.0;
        }
        let pos = (p - self.p_min) / ARC_STEP;
        let mut k = libm::floor(pos) as usize; // saturating cast, pos >= 0
        if k > table.len() - 2 {
            k = table.len() - 2;
        }
        let a = self.p_min + k as Real * ARC_STEP;
        table[k] + self.arc_between(a, p)
    }

    /// Progress p at arc length s [m] (s clamped to [0, length]).
    ///
    /// Newton's method on s(p) - s with ds/dp = |C'(p)|, started by linear
    /// interpolation in the bracketing table interval and safeguarded by
    /// bisection of that bracket; at most `P_OF_S_MAX_ITERATIONS` steps.
    pub fn p_of_s(&self, s: Real) -> Real {
        let table = self.table();
        if table.len() < 2 {
            return self.p_min;
        }
        let s = if !(s >= 0.0) {
            0.0
        } else if s > self.length {
            self.length
        } else {
            s
        };
        // Largest k with table[k] <= s, k <= len - 2.
        let mut lo = 0usize;
        let mut hi = table.len() - 1;
        while hi - lo > 1 {
            let mid = lo + (hi - lo) / 2;
            if table[mid] <= s {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let k = lo;
        let s_a = table[k];
        let s_b = table[k + 1];
        let mut p_lo = self.p_min + k as Real * ARC_STEP;
        let mut p_hi = p_lo + ARC_STEP;
        let a = p_lo;
        let mut p = if s_b > s_a {
            p_lo + (s - s_a) / (s_b - s_a) * ARC_STEP
        } else {
            p_lo
        };
        // Below this residual s(p) is as exact as its rounding allows.
        let f_tol = 8.0 * Real::EPSILON * (1.0 + s);
        for _ in 0..P_OF_S_MAX_ITERATIONS {
            let f = s_a + self.arc_between(a, p) - s;
            if f.abs() <= f_tol {
                break;
            }
            if f > 0.0 {
                p_hi = p;
            } else {
                p_lo = p;
            }
            let speed = self.derivatives(p).speed();
            let next = if speed > 0.0 { p - f / speed } else { p };
            if next > p_lo && next < p_hi {
                let step = next - p;
                p = next;
                if step.abs() <= 4.0 * Real::EPSILON * (1.0 + p.abs()) {
                    break;
                }
            } else {
                // Newton left the bracket: bisect it instead.
                p = 0.5 * (p_lo + p_hi);
            }
        }
        self.clamp_p(p)
    }
}
