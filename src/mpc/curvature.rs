//! Curvature of the baseline as a function of arc length, tabulated for the
//! MPC's vehicle model (Sec. IV; DESIGN.md, "Model": kappa(s) enters ds/dt
//! and domega/dt).
//!
//! The table samples kappa and dkappa/ds (from [`Baseline::point_at_s`])
//! uniformly in s over [0, length]. Between samples, kappa is the cubic
//! Hermite interpolant of the two end values and end slopes, and the
//! returned derivative is that polynomial's exact derivative, so the model's
//! Jacobians are the exact derivatives of the model actually integrated.
//! The interpolant is C1 in s. Outside [0, length], kappa is held at the end
//! value and its derivative is 0 (the MPC keeps s inside the domain with its
//! s_upper <= s_end constraint, DESIGN.md "Longitudinal constraints").
//!
//! Accuracy: the quartic baseline is C3 in p, so kappa is C1 in s and
//! kappa'' jumps at the spline's knots. On a sample interval without a knot
//! the error is at most 0.41 h^3 max|kappa'''| (0.25 h^4 max|kappa''''|/96
//! asymptotically), on one holding a knot at most 1.15 h^2 max|kappa''|; the
//! slope error is one power of h larger (`tests/mpc_model.rs` derives and
//! checks both: on random sketches with |kappa| up to 0.1 1/m the measured
//! worst errors are 2.3e-5 1/m in kappa and 3.8e-4 1/m^2 in dkappa/ds).

use crate::spline::Baseline;
use crate::status::Status;
use crate::Real;

/// Capacity of a [`CurvatureTable`]: number of arc-length samples.
///
/// cbindgen:ignore
pub const L2C_MAX_CURVATURE_SAMPLES: usize = 768;

/// Target sample spacing of a [`CurvatureTable`] [m]; stretched to
/// length / (`L2C_MAX_CURVATURE_SAMPLES` - 1) on baselines longer than
/// 0.25 m * 767 = 191.75 m (longer baselines get a proportionally wider spacing).
///
/// cbindgen:ignore
pub const CURVATURE_SAMPLE_SPACING: Real = 0.25;

/// kappa(s) and dkappa/ds of a baseline, uniformly sampled in arc length.
///
/// Owned by the caller (about 16 KiB); written only by
/// [`CurvatureTable::build`], read by [`CurvatureTable::eval`]. Treat every
/// field as read-only.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CurvatureTable {
    /// Number of used samples, 0 (not built) or 2..=`L2C_MAX_CURVATURE_SAMPLES`.
    pub count: u32,
    /// Always 0 (keeps the struct free of padding bytes).
    pub reserved: u32,
    /// Sample spacing h [m]: sample k lies at s = k h, the last at s = length.
    pub spacing: Real,
    /// Arc length of the baseline [m] (the table covers [0, length]).
    pub length: Real,
    /// Curvature kappa at the samples [1/m], entries 0..count.
    pub kappa: [Real; L2C_MAX_CURVATURE_SAMPLES],
    /// dkappa/ds at the samples [1/m^2], entries 0..count.
    pub dkappa_ds: [Real; L2C_MAX_CURVATURE_SAMPLES],
}

impl Default for CurvatureTable {
    fn default() -> Self {
        CurvatureTable::zeroed()
    }
}

impl CurvatureTable {
    /// An empty table (`count = 0`): [`CurvatureTable::eval`] returns (0, 0),
    /// the straight baseline.
    pub const fn zeroed() -> CurvatureTable {
        CurvatureTable {
            count: 0,
            reserved: 0,
            spacing: 0.0,
            length: 0.0,
            kappa: [0.0; L2C_MAX_CURVATURE_SAMPLES],
            dkappa_ds: [0.0; L2C_MAX_CURVATURE_SAMPLES],
        }
    }

    /// Samples `baseline` at m + 1 points s_k = k length / m, with
    /// m = ceil(length / `CURVATURE_SAMPLE_SPACING`) capped at
    /// `L2C_MAX_CURVATURE_SAMPLES` - 1, so the spacing is at most
    /// max(0.25 m, length / 767) and the last sample lies exactly at the
    /// end of the domain.
    ///
    /// Returns `Status::ErrInvalidBaseline` (table left empty, `count = 0`)
    /// when the baseline is not a valid fit or its length is not positive
    /// and finite, and `Status::ErrNumerical` (table left empty) when a
    /// sampled curvature is not finite.
    pub fn build(&mut self, baseline: &Baseline) -> Status {
        self.count = 0;
        self.reserved = 0;
        self.spacing = 0.0;
        self.length = 0.0;
        let length = baseline.length;
        if !baseline.is_valid() || !(length > 0.0) || !length.is_finite() {
            return Status::ErrInvalidBaseline;
        }
        let cap = L2C_MAX_CURVATURE_SAMPLES - 1;
        let wanted = libm::ceil(length / CURVATURE_SAMPLE_SPACING);
        // `wanted` is >= 1 (length > 0) and finite; the cast saturates.
        let intervals = if wanted >= cap as Real {
            cap
        } else if wanted >= 1.0 {
            wanted as usize
        } else {
            1
        };
        let h = length / intervals as Real;
        for k in 0..=intervals {
            let s = if k == intervals {
                length
            } else {
                k as Real * h
            };
            let (kappa, rate) = match baseline.point_at_s(s) {
                Some(pt) => (pt.curvature, pt.curvature_rate),
                None => return Status::ErrNumerical,
            };
            if !kappa.is_finite() || !rate.is_finite() {
                return Status::ErrNumerical;
            }
            match (self.kappa.get_mut(k), self.dkappa_ds.get_mut(k)) {
                (Some(a), Some(b)) => {
                    *a = kappa;
                    *b = rate;
                }
                _ => return Status::ErrNumerical,
            }
        }
        self.spacing = h;
        self.length = length;
        self.count = (intervals + 1) as u32;
        Status::Ok
    }

    /// Number of used samples, bounded by the capacity.
    fn len(&self) -> usize {
        (self.count as usize).min(L2C_MAX_CURVATURE_SAMPLES)
    }

    /// Curvature kappa(s) [1/m] and its derivative dkappa/ds [1/m^2].
    ///
    /// Cubic Hermite interpolation of the samples (values and sampled
    /// slopes); the derivative is the interpolant's exact derivative.
    /// s < 0 (and NaN) gives (kappa(0), 0), s > length gives
    /// (kappa(length), 0). An empty table gives (0, 0).
    pub fn eval(&self, s: Real) -> (Real, Real) {
        let len = self.len();
        let h = self.spacing;
        if len < 2 || !(h > 0.0) {
            return (0.0, 0.0);
        }
        let last = len - 1;
        if !(s > 0.0) {
            return (self.kappa.first().copied().unwrap_or(0.0), 0.0);
        }
        if !(s < self.length) {
            return (self.kappa.get(last).copied().unwrap_or(0.0), 0.0);
        }
        let pos = s / h;
        // pos > 0 and finite: truncation is floor; the cast saturates.
        let mut k = pos as usize;
        if k > last - 1 {
            k = last - 1;
        }
        let t = pos - k as Real;
        let (k0, k1, d0, d1) = match (
            self.kappa.get(k),
            self.kappa.get(k + 1),
            self.dkappa_ds.get(k),
            self.dkappa_ds.get(k + 1),
        ) {
            (Some(&k0), Some(&k1), Some(&d0), Some(&d1)) => (k0, k1, d0, d1),
            _ => return (0.0, 0.0),
        };
        // Hermite basis on t in [0, 1]: h00 = 2t^3 - 3t^2 + 1,
        // h10 = t^3 - 2t^2 + t, h01 = -2t^3 + 3t^2, h11 = t^3 - t^2.
        let t2 = t * t;
        let t3 = t2 * t;
        let h00 = 2.0 * t3 - 3.0 * t2 + 1.0;
        let h10 = t3 - 2.0 * t2 + t;
        let h01 = -2.0 * t3 + 3.0 * t2;
        let h11 = t3 - t2;
        let kappa = h00 * k0 + h10 * h * d0 + h01 * k1 + h11 * h * d1;
        // d/ds = (1/h) d/dt.
        let g00 = 6.0 * t2 - 6.0 * t;
        let g10 = 3.0 * t2 - 4.0 * t + 1.0;
        let g11 = 3.0 * t2 - 2.0 * t;
        let dkappa = g00 * (k0 - k1) / h + g10 * d0 + g11 * d1;
        (kappa, dkappa)
    }
}
