//! Per-segment power-basis form of the baseline, for fast evaluation.
//!
//! On knot interval j (control points j ..= j + 4, local u in [0, 1]) the
//! quartic B-spline is a polynomial sum_m c_m u^m whose coefficients are
//! the control points times the uniform quartic basis matrix
//! (1/24) [[1,-4,6,-4,1],[11,-12,-6,12,-4],[11,12,-6,-12,6],[1,4,6,4,-4],[0,0,0,0,1]]
//! (row r: basis function r in powers u^0..u^4). Evaluating position and
//! three derivatives is then one Horner scheme per coordinate.

use crate::config::L2C_BASIS_FUNCTIONS;
use crate::spline::basis::locate;
use crate::spline::{Baseline, Derivatives};
use crate::Real;

/// Power-basis coefficients of one coordinate on one segment from its five
/// control values.
pub fn segment_coefficients(ctrl: &[Real; L2C_BASIS_FUNCTIONS]) -> [Real; L2C_BASIS_FUNCTIONS] {
    // Column m of BASIS_MATRIX_24 dotted with the control values, written
    // out (zeros skipped); `power_basis_matrix_matches_table` checks it.
    let [p0, p1, p2, p3, p4] = *ctrl;
    let k = 1.0 / 24.0;
    [
        (p0 + 11.0 * (p1 + p2) + p3) * k,
        (4.0 * (p3 - p0) + 12.0 * (p2 - p1)) * k,
        (6.0 * (p0 - p1 - p2 + p3)) * k,
        (4.0 * (p3 - p0) + 12.0 * (p1 - p2)) * k,
        (p0 - 4.0 * (p1 + p3) + 6.0 * p2 + p4) * k,
    ]
}

/// Value of sum_m c_m u^m.
#[inline]
pub(crate) fn value(c: &[Real; L2C_BASIS_FUNCTIONS], u: Real) -> Real {
    c[0] + u * (c[1] + u * (c[2] + u * (c[3] + u * c[4])))
}

/// First derivative in u of sum_m c_m u^m.
#[inline]
pub(crate) fn slope(c: &[Real; L2C_BASIS_FUNCTIONS], u: Real) -> Real {
    c[1] + u * (2.0 * c[2] + u * (3.0 * c[3] + u * (4.0 * c[4])))
}

/// Value, first and second derivative in u of sum_m c_m u^m.
#[inline]
pub(crate) fn value_slope_curve(c: &[Real; L2C_BASIS_FUNCTIONS], u: Real) -> (Real, Real, Real) {
    let d2 = 2.0 * c[2] + u * (6.0 * c[3] + u * (12.0 * c[4]));
    (value(c, u), slope(c, u), d2)
}

/// Value and first three derivatives in u of sum_m c_m u^m.
#[inline]
fn horner(c: &[Real; L2C_BASIS_FUNCTIONS], u: Real) -> (Real, Real, Real, Real) {
    let v = c[0] + u * (c[1] + u * (c[2] + u * (c[3] + u * c[4])));
    let d1 = c[1] + u * (2.0 * c[2] + u * (3.0 * c[3] + u * (4.0 * c[4])));
    let d2 = 2.0 * c[2] + u * (6.0 * c[3] + u * (12.0 * c[4]));
    let d3 = 6.0 * c[3] + u * (24.0 * c[4]);
    (v, d1, d2, d3)
}

impl Baseline {
    /// Fills `seg_x` and `seg_y` from the control points.
    pub(crate) fn build_segments(&mut self) {
        let n = self.n();
        for j in 0..n.saturating_sub(4) {
            let mut cx = [0.0; L2C_BASIS_FUNCTIONS];
            let mut cy = [0.0; L2C_BASIS_FUNCTIONS];
            for r in 0..L2C_BASIS_FUNCTIONS {
                cx[r] = self.ctrl_x.get(j + r).copied().unwrap_or(0.0);
                cy[r] = self.ctrl_y.get(j + r).copied().unwrap_or(0.0);
            }
            if let (Some(sx), Some(sy)) = (self.seg_x.get_mut(j), self.seg_y.get_mut(j)) {
                *sx = segment_coefficients(&cx);
                *sy = segment_coefficients(&cy);
            }
        }
    }

    /// Segment coefficients and local u at p (clamped to the valid domain).
    #[inline]
    pub(crate) fn segment_at(&self, p: Real) -> (&[Real; 5], &[Real; 5], Real) {
        let (j, u) = locate(p, self.n());
        match (self.seg_x.get(j), self.seg_y.get(j)) {
            (Some(sx), Some(sy)) => (sx, sy, u),
            _ => (&ZERO5, &ZERO5, 0.0),
        }
    }

    /// Position and first three derivatives with respect to p, at p clamped
    /// to the valid domain (dp = du on every segment).
    pub fn derivatives(&self, p: Real) -> Derivatives {
        let (sx, sy, u) = self.segment_at(p);
        let (x, dx, ddx, dddx) = horner(sx, u);
        let (y, dy, ddy, dddy) = horner(sy, u);
        Derivatives {
            x,
            y,
            dx,
            dy,
            ddx,
            ddy,
            dddx,
            dddy,
        }
    }

    /// Position only, at p clamped to the valid domain.
    pub fn position(&self, p: Real) -> (Real, Real) {
        let (sx, sy, u) = self.segment_at(p);
        (value(sx, u), value(sy, u))
    }
}

/// ds/dp and its derivative d2s/dp2 on one segment at local u.
pub(crate) fn speed_and_rate(sx: &[Real; 5], sy: &[Real; 5], u: Real) -> (Real, Real) {
    let dx = slope(sx, u);
    let dy = slope(sy, u);
    let ddx = 2.0 * sx[2] + u * (6.0 * sx[3] + u * (12.0 * sx[4]));
    let ddy = 2.0 * sy[2] + u * (6.0 * sy[3] + u * (12.0 * sy[4]));
    let speed = libm::sqrt(dx * dx + dy * dy);
    let rate = if speed > 0.0 {
        (dx * ddx + dy * ddy) / speed
    } else {
        0.0
    };
    (speed, rate)
}

const ZERO5: [Real; 5] = [0.0; 5];

#[cfg(test)]
mod tests {
    use super::*;

    /// Uniform quartic B-spline basis matrix times 24, row r = basis function r.
    const BASIS_MATRIX_24: [[Real; 5]; 5] = [
        [1.0, -4.0, 6.0, -4.0, 1.0],
        [11.0, -12.0, -6.0, 12.0, -4.0],
        [11.0, 12.0, -6.0, -12.0, 6.0],
        [1.0, 4.0, 6.0, 4.0, -4.0],
        [0.0, 0.0, 0.0, 0.0, 1.0],
    ];

    use crate::spline::basis::eval_basis;

    #[test]
    fn power_basis_matrix_matches_table() {
        for r in 0..5 {
            let mut unit = [0.0; 5];
            unit[r] = 1.0;
            let c = segment_coefficients(&unit);
            for m in 0..5 {
                assert!(
                    (c[m] * 24.0 - BASIS_MATRIX_24[r][m]).abs() < 1e-13,
                    "r={r} m={m}"
                );
            }
        }
    }

    #[test]
    fn power_basis_equals_cox_de_boor() {
        let ctrl = [0.3, -1.2, 2.5, 0.7, -0.4, 1.9, 3.3];
        for seg in 0..3 {
            let mut c5 = [0.0; 5];
            c5.copy_from_slice(&ctrl[seg..seg + 5]);
            let c = segment_coefficients(&c5);
            for k in 0..=20 {
                let u = k as Real / 20.0;
                let p = seg as Real + 1.5 + u;
                let b = eval_basis(p, ctrl.len());
                let dot =
                    |w: &[Real; 5]| -> Real { (0..5).map(|r| w[r] * ctrl[b.first + r]).sum() };
                let (v, d1, d2, d3) = horner(&c, u);
                if b.first == seg {
                    assert!((v - dot(&b.value)).abs() < 1e-14);
                    assert!((d1 - dot(&b.d1)).abs() < 1e-13);
                    assert!((d2 - dot(&b.d2)).abs() < 1e-13);
                    assert!((d3 - dot(&b.d3)).abs() < 1e-12);
                }
            }
        }
    }
}
