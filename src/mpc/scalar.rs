//! Panic-free scalar helpers of the MPC (`f64::clamp` panics when its
//! bounds are NaN or out of order, which the no-panic link proof rejects),
//! and the exact step of the longitudinal integrator chain v' = a, a' = jerk.

use crate::Real;

/// `lo` when v < lo, `hi` when v > hi, 0 for NaN, else v.
#[inline]
pub(crate) fn clip(v: Real, lo: Real, hi: Real) -> Real {
    if v < lo {
        lo
    } else if v > hi {
        hi
    } else if v.is_nan() {
        0.0
    } else {
        v
    }
}

/// The smaller of a and b (a when b is NaN).
#[inline]
pub(crate) fn min(a: Real, b: Real) -> Real {
    if b < a {
        b
    } else {
        a
    }
}

/// The larger of a and b (a when b is NaN).
#[inline]
pub(crate) fn max(a: Real, b: Real) -> Real {
    if b > a {
        b
    } else {
        a
    }
}

/// (v, a) after one step dt of constant jerk j on the exact chain, with
/// values within 1e-12 of zero snapped to zero (a stop lands on rest).
#[inline]
pub(crate) fn chain_step(v: Real, a: Real, j: Real, dt: Real) -> (Real, Real) {
    let mut v = v + (a * dt + 0.5 * j * dt * dt);
    let mut a = a + j * dt;
    if v.abs() < 1e-12 {
        v = 0.0;
    }
    if a.abs() < 1e-12 {
        a = 0.0;
    }
    (v, a)
}
