//! The cost of one row: hard box, exact L1 penalty and quadratic penalty,
//! and its proximal operator (the z-update of [`super::admm`]).
//!
//! # Row cost
//!
//! ```text
//! psi(v) = w2/2 dist(v, [sl, sh])^2 + w1 dist(v, [lo, hi])
//! ```
//!
//! (w1 = `weight_l1`, w2 = `weight_l2`, [sl, sh] the soft box). With
//! w1 = +inf the second term is the indicator of [lo, hi]. psi is convex
//! and piecewise quadratic; its breakpoints are the finite ones among lo,
//! hi (when w1 > 0) and sl, sh (when w2 > 0), at most 4. Between two
//! consecutive breakpoints psi'(v) = a v + b with a in {0, w2}; at a
//! breakpoint t the subdifferential is [psi'_-(t), psi'_+(t)], an interval
//! of positive length (a kink) only at lo or hi.
//!
//! # Proximal operator
//!
//! prox(p) = argmin_z psi(z) + rho/2 (z - p)^2, the unique zero of the
//! increasing (set-valued) phi(z) = dpsi(z) + rho (z - p). For a hard row
//! it is the projection onto [lo, hi] of the unconstrained minimiser of
//! the quadratic part (1-D convexity). Otherwise the sorted breakpoints are
//! scanned: the first t with phi'_-(t) > 0 means the zero lies in the open
//! segment before t, where (rho + a) z = rho p - b in closed form; the first
//! t with phi'_-(t) <= 0 <= phi'_+(t) is the minimiser itself.

use super::{LqpStage, NC};
use crate::Real;

const INF: Real = Real::INFINITY;
const NEG_INF: Real = Real::NEG_INFINITY;

/// The cost psi of one row (module documentation): bounds and weights as
/// in [`LqpStage`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RowCost {
    /// Lower end of the hard box (may be -inf).
    pub lo: Real,
    /// Upper end of the hard box (may be +inf).
    pub hi: Real,
    /// Lower end of the soft box (may be -inf).
    pub soft_lo: Real,
    /// Upper end of the soft box (may be +inf).
    pub soft_hi: Real,
    /// Weight of dist(v, [lo, hi]), in [0, +inf] (+inf = hard).
    pub weight_l1: Real,
    /// Weight of dist(v, [soft_lo, soft_hi])^2 / 2, finite, >= 0.
    pub weight_l2: Real,
}

/// Sorted distinct breakpoints of a row (the first `len` entries).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Breakpoints {
    pub(crate) t: [Real; 4],
    pub(crate) len: usize,
}

impl Breakpoints {
    /// The segment j = (t_{j-1}, t_j), with t_{-1} = -inf, t_len = +inf.
    #[inline]
    pub(crate) fn segment(&self, j: usize) -> (Real, Real) {
        let l = if j == 0 { NEG_INF } else { self.point(j - 1) };
        let r = if j >= self.len { INF } else { self.point(j) };
        (l, r)
    }
    /// t_j (+inf past the end).
    #[inline]
    pub(crate) fn point(&self, j: usize) -> Real {
        if j < self.len {
            self.t.get(j).copied().unwrap_or(INF)
        } else {
            INF
        }
    }
}

impl RowCost {
    /// Row i of stage `st` (i limited to the capacity).
    #[inline(always)]
    pub(crate) fn of(st: &LqpStage, i: usize) -> RowCost {
        let i = i.min(NC - 1);
        RowCost {
            lo: st.lo[i],
            hi: st.hi[i],
            soft_lo: st.soft_lo[i],
            soft_hi: st.soft_hi[i],
            weight_l1: st.weight_l1[i],
            weight_l2: st.weight_l2[i],
        }
    }

    /// True when the ranges of [`super::LqpStatus::InvalidInput`] hold
    /// (false for NaN).
    pub fn is_valid(&self) -> bool {
        let box_ok = |lo: Real, hi: Real| lo <= hi && lo != INF && hi != NEG_INF;
        box_ok(self.lo, self.hi)
            && box_ok(self.soft_lo, self.soft_hi)
            && self.weight_l1 >= 0.0
            && self.weight_l2 >= 0.0
            && self.weight_l2 <= super::LQP_WEIGHT_L2_MAX
    }

    /// True for a hard row (`weight_l1` = +inf).
    #[inline(always)]
    pub fn is_hard(&self) -> bool {
        self.weight_l1 == INF
    }

    /// True when the quadratic part is present (w2 > 0, soft box not the
    /// whole line).
    #[inline(always)]
    pub(crate) fn has_quadratic(&self) -> bool {
        self.weight_l2 > 0.0 && (self.soft_lo > NEG_INF || self.soft_hi < INF)
    }

    /// True when the L1 / hard part is present (w1 > 0, box not the whole
    /// line).
    #[inline(always)]
    pub(crate) fn has_box(&self) -> bool {
        self.weight_l1 > 0.0 && (self.lo > NEG_INF || self.hi < INF)
    }

    /// True when psi = 0 everywhere (the row constrains nothing).
    #[inline(always)]
    pub fn is_free(&self) -> bool {
        !self.has_box() && !self.has_quadratic()
    }

    /// dist(v, [lo, hi]).
    #[inline(always)]
    pub fn slack(&self, v: Real) -> Real {
        dist(v, self.lo, self.hi)
    }

    /// psi(v) without the indicator of a hard row (a hard row contributes
    /// only its quadratic part; its violation is a residual, not a cost).
    pub fn penalty(&self, v: Real) -> Real {
        let mut f = 0.0;
        if self.has_quadratic() {
            let d = dist(v, self.soft_lo, self.soft_hi);
            f += 0.5 * self.weight_l2 * d * d;
        }
        if !self.is_hard() && self.has_box() {
            f += self.weight_l1 * dist(v, self.lo, self.hi);
        }
        f
    }

    /// Derivative of the quadratic part at v (continuous).
    #[inline(always)]
    fn quadratic_slope(&self, v: Real) -> Real {
        if !self.has_quadratic() {
            0.0
        } else if v > self.soft_hi {
            self.weight_l2 * (v - self.soft_hi)
        } else if v < self.soft_lo {
            self.weight_l2 * (v - self.soft_lo)
        } else {
            0.0
        }
    }

    /// One-sided derivatives (psi'_-(t), psi'_+(t)) at t (+-inf outside or
    /// at the ends of a hard box).
    pub(crate) fn slopes(&self, t: Real) -> (Real, Real) {
        let q = self.quadratic_slope(t);
        let (mut l, mut r) = (q, q);
        if self.has_box() {
            let w = self.weight_l1;
            if t > self.hi {
                l += w;
            }
            if t >= self.hi {
                r += w;
            }
            if t <= self.lo {
                l -= w;
            }
            if t < self.lo {
                r -= w;
            }
        }
        (l, r)
    }

    /// psi'(v) = a v + b on the open segment (l, r) between consecutive
    /// breakpoints: (a, b). Outside a hard box b is +-inf.
    pub(crate) fn segment_slope(&self, l: Real, r: Real) -> (Real, Real) {
        let (mut a, mut b) = (0.0, 0.0);
        if self.has_quadratic() {
            if l >= self.soft_hi {
                a = self.weight_l2;
                b = -self.weight_l2 * self.soft_hi;
            } else if r <= self.soft_lo {
                a = self.weight_l2;
                b = -self.weight_l2 * self.soft_lo;
            }
        }
        if self.has_box() {
            if l >= self.hi {
                b += self.weight_l1;
            } else if r <= self.lo {
                b -= self.weight_l1;
            }
        }
        (a, b)
    }

    /// The sorted distinct finite breakpoints.
    pub(crate) fn breakpoints(&self) -> Breakpoints {
        if !self.has_quadratic() {
            // Only the box: lo <= hi, already sorted.
            let mut out = Breakpoints {
                t: [INF; 4],
                len: 0,
            };
            if self.has_box() {
                if self.lo > NEG_INF {
                    out.t[0] = self.lo;
                    out.len = 1;
                }
                if self.hi < INF && self.hi != self.lo {
                    if out.len == 0 {
                        out.t[0] = self.hi;
                    } else {
                        out.t[1] = self.hi;
                    }
                    out.len += 1;
                }
            }
            return out;
        }
        let fin = |v: Real| if v.is_finite() { v } else { INF };
        let mut t = [INF; 4];
        if self.has_box() {
            t[0] = fin(self.lo);
            t[1] = fin(self.hi);
        }
        if self.has_quadratic() {
            t[2] = fin(self.soft_lo);
            t[3] = fin(self.soft_hi);
        }
        // Sorting network for 4 (infinite entries go last), written out
        // with constant indices so that no bounds check survives at any
        // optimisation level (the firmware's no-panic link proof).
        let [mut t0, mut t1, mut t2, mut t3] = t;
        if t1 < t0 {
            core::mem::swap(&mut t0, &mut t1);
        }
        if t3 < t2 {
            core::mem::swap(&mut t2, &mut t3);
        }
        if t2 < t0 {
            core::mem::swap(&mut t0, &mut t2);
        }
        if t3 < t1 {
            core::mem::swap(&mut t1, &mut t3);
        }
        if t2 < t1 {
            core::mem::swap(&mut t1, &mut t2);
        }
        let t = [t0, t1, t2, t3];
        let mut out = Breakpoints {
            t: [INF; 4],
            len: 0,
        };
        let mut last = NEG_INF;
        for v in t {
            if v < INF && v != last {
                if let Some(slot) = out.t.get_mut(out.len) {
                    *slot = v;
                    out.len += 1;
                }
                last = v;
            }
        }
        out
    }

    /// Unconstrained minimiser of w2/2 dist(z, S)^2 + rho/2 (z - p)^2.
    #[inline(always)]
    fn quadratic_prox(&self, p: Real, rho: Real) -> Real {
        if !self.has_quadratic() {
            p
        } else {
            prox_quadratic(p, rho, self.soft_lo, self.soft_hi, self.weight_l2)
        }
    }

    /// A one-sided soft box nested in a one-sided hard box, both upper:
    /// psi = w2/2 (z - soft_hi)+^2 + w1 (z - hi)+ with soft_hi <= hi < inf
    /// (a left tube row).
    #[inline(always)]
    pub(crate) fn is_upper_nested(&self) -> bool {
        self.lo == NEG_INF && self.soft_lo == NEG_INF && self.soft_hi <= self.hi && self.hi < INF
    }

    /// The mirror image of [`RowCost::is_upper_nested`]: psi = w2/2
    /// (soft_lo - z)+^2 + w1 (lo - z)+ with -inf < lo <= soft_lo (a right
    /// tube row).
    #[inline(always)]
    pub(crate) fn is_lower_nested(&self) -> bool {
        self.hi == INF && self.soft_hi == INF && self.soft_lo >= self.lo && self.lo > NEG_INF
    }

    /// argmin_z psi(z) + rho/2 (z - p)^2 for rho > 0 (module
    /// documentation).
    ///
    /// Closed forms for the shapes the MPC uses most (same result as the
    /// breakpoint scan, [`RowCost::prox_general`]; `tests/lqp.rs` checks it):
    /// a pure exact-penalty box (w2 = 0) shrinks p towards the box by at most
    /// w1 / rho; a one-sided soft box nested in a one-sided hard box on the
    /// same side (a tube row: psi = w2/2 (z - a)+^2 + w1 (z - b)+, a <= b)
    /// takes the quadratic step, then the L1 step beyond b, else stops at b.
    pub fn prox(&self, p: Real, rho: Real) -> Real {
        if self.is_hard() {
            return super::project(self.quadratic_prox(p, rho), self.lo, self.hi);
        }
        let (w1, w2) = (self.weight_l1, self.weight_l2);
        if w2 == 0.0 {
            return prox_l1(p, rho, self.lo, self.hi, w1);
        }
        if self.is_upper_nested() {
            return prox_nested(p, rho, self.soft_hi, self.hi, w1, w2);
        }
        if self.is_lower_nested() {
            // Mirrored onto the upper case: z -> -z.
            return -prox_nested(-p, rho, -self.soft_lo, -self.lo, w1, w2);
        }
        self.prox_general(p, rho)
    }

    /// The breakpoint scan of the module documentation, for every row shape
    /// (the reference of the closed forms in [`RowCost::prox`]).
    pub fn prox_general(&self, p: Real, rho: Real) -> Real {
        if self.is_hard() {
            return super::project(self.quadratic_prox(p, rho), self.lo, self.hi);
        }
        let bp = self.breakpoints();
        let mut left = NEG_INF;
        for &t in bp.t.iter().take(bp.len) {
            let (dl, dr) = self.slopes(t);
            let g = rho * (t - p);
            if dl + g > 0.0 {
                return self.segment_prox(left, t, p, rho);
            }
            if dr + g >= 0.0 {
                return t;
            }
            left = t;
        }
        self.segment_prox(left, INF, p, rho)
    }

    /// The zero of psi'(z) + rho (z - p) on the segment (l, r), limited to
    /// [l, r] against rounding.
    #[inline]
    fn segment_prox(&self, l: Real, r: Real, p: Real, rho: Real) -> Real {
        let (a, b) = self.segment_slope(l, r);
        super::project((rho * p - b) / (rho + a), l, r)
    }
}

/// Unconstrained minimiser of w2/2 dist(z, [sl, sh])^2 + rho/2 (z - p)^2
/// (the quadratic part present; see [`RowCost::prox`]).
#[inline(always)]
pub(crate) fn prox_quadratic(p: Real, rho: Real, sl: Real, sh: Real, w2: Real) -> Real {
    if p > sh {
        (rho * p + w2 * sh) / (rho + w2)
    } else if p < sl {
        (rho * p + w2 * sl) / (rho + w2)
    } else {
        p
    }
}

/// The prox of a pure exact-penalty box psi = w1 dist(z, [lo, hi]) (w1
/// finite, w2 = 0): p shrunk towards the box by at most w1 / rho
/// (see [`RowCost::prox`]).
#[inline(always)]
pub(crate) fn prox_l1(p: Real, rho: Real, lo: Real, hi: Real, w1: Real) -> Real {
    let step = w1 / rho;
    if p > hi {
        let z = p - step;
        if z > hi {
            z
        } else {
            hi
        }
    } else if p < lo {
        let z = p + step;
        if z < lo {
            z
        } else {
            lo
        }
    } else {
        p
    }
}

/// The prox of the upper nested shape psi = w2/2 (z - a)+^2 + w1 (z - b)+,
/// a <= b (see [`RowCost::prox`]): the quadratic step, then the L1 step
/// beyond b, else b.
#[inline(always)]
pub(crate) fn prox_nested(q: Real, rho: Real, a: Real, b: Real, w1: Real, w2: Real) -> Real {
    if q <= a {
        q
    } else {
        let quad = (rho * q + w2 * a) / (rho + w2);
        if quad <= b {
            quad
        } else {
            let beyond = (rho * q + w2 * a - w1) / (rho + w2);
            if beyond > b {
                beyond
            } else {
                b
            }
        }
    }
}

/// dist(v, [lo, hi]) (0 inside; lo <= hi).
#[inline(always)]
pub(crate) fn dist(v: Real, lo: Real, hi: Real) -> Real {
    if v < lo {
        lo - v
    } else if v > hi {
        v - hi
    } else {
        0.0
    }
}
