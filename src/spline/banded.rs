//! Banded orthogonal (Givens) QR factorisation for the least squares of Eq. 2.
//!
//! The fit minimises |B C - W|^2 + c_reg^2 |R C|^2 over the control points
//! C, i.e. the stacked problem |[B; c_reg R] C - [W; 0]|^2. Each row of the
//! stacked matrix has at most five consecutive nonzeros (five basis
//! functions overlap; a row of R is (-1, 2, -1) on three neighbours). The
//! rows are rotated one by one into an upper-triangular U with upper
//! half-bandwidth 4 (sequential Givens QR, Lawson and Hanson, "Solving
//! Least Squares Problems", ch. 27), and U C = Q^T W is solved by back
//! substitution.
//!
//! Unlike the normal equations B^T B + c_reg^2 R^T R, whose condition number
//! is the square of the stacked matrix's, the orthogonal factorisation works
//! on the stacked matrix itself, so a small `c_reg` (a nearly rank-deficient
//! B) costs accuracy in proportion to the condition number, not to its square.
//!
//! Rows must be added in nondecreasing order of their first column: then no
//! rotation creates a nonzero beyond the first column + 4 (every nonzero of U
//! so far lies in columns <= that bound), and each row takes at most five
//! rotations, O(rows * 25) in all.

use crate::config::L2C_MAX_CONTROL_POINTS;
use crate::spline::basis::ACTIVE;
use crate::Real;

/// Upper half bandwidth of the triangular factor.
pub const HALF_BANDWIDTH: usize = ACTIVE - 1;

const _: () = assert!(HALF_BANDWIDTH == 4, "the window shifts below assume 4");

/// The band storage: row i holds U[i][i+k] at offset k (k = 0..=4).
pub type Band = [[Real; ACTIVE]; L2C_MAX_CONTROL_POINTS];

/// Right-hand sides Q^T W, one column per coordinate (x and y).
pub type Rhs = [Real; L2C_MAX_CONTROL_POINTS];

/// The state of a sequential banded QR over `n` unknowns and two
/// right-hand sides, borrowing its storage.
pub struct BandedQr<'a> {
    u: &'a mut Band,
    rhs_x: &'a mut Rhs,
    rhs_y: &'a mut Rhs,
    n: usize,
    last_first: usize,
    ordered: bool,
}

impl<'a> BandedQr<'a> {
    /// Starts an empty factorisation (U = 0, Q^T W = 0) of `n` unknowns
    /// (clamped to the capacity).
    pub fn new(u: &'a mut Band, rhs_x: &'a mut Rhs, rhs_y: &'a mut Rhs, n: usize) -> Self {
        let n = n.min(L2C_MAX_CONTROL_POINTS);
        for row in u.iter_mut().take(n) {
            *row = [0.0; ACTIVE];
        }
        for v in rhs_x.iter_mut().take(n) {
            *v = 0.0;
        }
        for v in rhs_y.iter_mut().take(n) {
            *v = 0.0;
        }
        BandedQr {
            u,
            rhs_x,
            rhs_y,
            n,
            last_first: 0,
            ordered: true,
        }
    }

    /// Rotates the row `coeffs` (coefficient of column `first + c` at index
    /// c; columns >= n must have zero coefficients and are ignored) with
    /// right-hand sides (`bx`, `by`) into the factor. Each rotation
    /// [c s; -s c] with c = u / r, s = w / r, r = hypot(u, w) zeroes the
    /// row's leading entry against U's diagonal; what is left of the
    /// right-hand sides after the last rotation is residual.
    ///
    /// A row whose first column is below the previous row's is not added
    /// and makes [`BandedQr::solve`] fail.
    pub fn add_row(&mut self, first: usize, coeffs: [Real; ACTIVE], bx: Real, by: Real) {
        if first < self.last_first {
            self.ordered = false;
            return;
        }
        self.last_first = first;
        let mut w = coeffs;
        let (mut bx, mut by) = (bx, by);
        // Window: w[k] is the coefficient of column j + k.
        for j in first..(first + ACTIVE).min(self.n) {
            let lead = w[0];
            if let (true, Some(row), Some(rx), Some(ry)) = (
                lead != 0.0,
                self.u.get_mut(j),
                self.rhs_x.get_mut(j),
                self.rhs_y.get_mut(j),
            ) {
                let d = row[0];
                let r = libm::hypot(d, lead);
                let (c, s) = (d / r, lead / r);
                for (uk, wk) in row.iter_mut().zip(w.iter_mut()) {
                    let (a, b) = (*uk, *wk);
                    *uk = c * a + s * b;
                    *wk = c * b - s * a;
                }
                row[0] = r;
                let (a, b) = (*rx, bx);
                *rx = c * a + s * b;
                bx = c * b - s * a;
                let (a, b) = (*ry, by);
                *ry = c * a + s * b;
                by = c * b - s * a;
            }
            // Column j is eliminated from the row: shift the window by one.
            w = [w[1], w[2], w[3], w[4], 0.0];
        }
    }

    /// Back substitution U C = Q^T W, in place in the right-hand sides
    /// (x and y). Returns `false`, with the right-hand sides partially
    /// overwritten, when the rows were not ordered, or a diagonal entry of U
    /// is not finite or is below `rel_tol` times the largest one (the
    /// stacked matrix is numerically rank deficient), or a solution entry is
    /// not finite.
    pub fn solve(self, rel_tol: Real) -> bool {
        let n = self.n;
        if !self.ordered || n == 0 {
            return false;
        }
        let mut max_diag: Real = 0.0;
        for row in self.u.iter().take(n) {
            let d = row[0].abs();
            if !d.is_finite() {
                return false;
            }
            max_diag = max_diag.max(d);
        }
        let floor = rel_tol * max_diag;
        for i in (0..n).rev() {
            let (row, sx, sy) = match (self.u.get(i), self.rhs_x.get(i), self.rhs_y.get(i)) {
                (Some(r), Some(&x), Some(&y)) => (r, x, y),
                _ => return false,
            };
            if !(row[0].abs() > floor) {
                return false;
            }
            let (mut sx, mut sy) = (sx, sy);
            for (k, &ukk) in row.iter().enumerate().skip(1) {
                if i + k >= n {
                    break;
                }
                sx -= ukk * self.rhs_x.get(i + k).copied().unwrap_or(0.0);
                sy -= ukk * self.rhs_y.get(i + k).copied().unwrap_or(0.0);
            }
            let (x, y) = (sx / row[0], sy / row[0]);
            if !(x.is_finite() && y.is_finite()) {
                return false;
            }
            if let (Some(dx), Some(dy)) = (self.rhs_x.get_mut(i), self.rhs_y.get_mut(i)) {
                *dx = x;
                *dy = y;
            }
        }
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::vec;
    use std::vec::Vec;

    /// Dense reference: Householder QR least squares of an m x n matrix.
    fn dense_lsq(mut a: Vec<Vec<Real>>, mut b: Vec<Real>) -> Vec<Real> {
        let (m, n) = (a.len(), a[0].len());
        for j in 0..n {
            let norm = (j..m).map(|i| a[i][j] * a[i][j]).sum::<Real>().sqrt();
            let alpha = if a[j][j] > 0.0 { -norm } else { norm };
            let mut v: Vec<Real> = (j..m).map(|i| a[i][j]).collect();
            v[0] -= alpha;
            let vv: Real = v.iter().map(|x| x * x).sum();
            if vv == 0.0 {
                continue;
            }
            for k in j..n {
                let f = 2.0 * (j..m).map(|i| v[i - j] * a[i][k]).sum::<Real>() / vv;
                for i in j..m {
                    a[i][k] -= f * v[i - j];
                }
            }
            let f = 2.0 * (j..m).map(|i| v[i - j] * b[i]).sum::<Real>() / vv;
            for i in j..m {
                b[i] -= f * v[i - j];
            }
        }
        let mut x = vec![0.0; n];
        for i in (0..n).rev() {
            let s: Real = b[i] - (i + 1..n).map(|k| a[i][k] * x[k]).sum::<Real>();
            x[i] = s / a[i][i];
        }
        x
    }

    #[test]
    fn banded_qr_matches_dense_householder() {
        let n: usize = 23;
        let mut seed = 12345u64;
        let mut rnd = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((seed >> 11) as Real / (1u64 << 53) as Real) - 0.5
        };
        // 60 rows, first columns nondecreasing, five-wide windows.
        let mut rows = Vec::new();
        for r in 0..60 {
            let first = (r * (n - ACTIVE)) / 59;
            let mut c = [0.0; ACTIVE];
            for v in c.iter_mut() {
                *v = rnd();
            }
            rows.push((first, c, rnd(), rnd()));
        }
        let mut u: Band = [[0.0; ACTIVE]; L2C_MAX_CONTROL_POINTS];
        let mut rx: Rhs = [0.0; L2C_MAX_CONTROL_POINTS];
        let mut ry: Rhs = [0.0; L2C_MAX_CONTROL_POINTS];
        let mut qr = BandedQr::new(&mut u, &mut rx, &mut ry, n);
        for &(f, c, bx, by) in &rows {
            qr.add_row(f, c, bx, by);
        }
        assert!(qr.solve(1e-14));
        let dense: Vec<Vec<Real>> = rows
            .iter()
            .map(|&(f, c, _, _)| {
                let mut row = vec![0.0; n];
                row[f..f + ACTIVE].copy_from_slice(&c);
                row
            })
            .collect();
        let x_ref = dense_lsq(dense.clone(), rows.iter().map(|r| r.2).collect());
        let y_ref = dense_lsq(dense, rows.iter().map(|r| r.3).collect());
        for i in 0..n {
            assert!(
                (rx[i] - x_ref[i]).abs() < 1e-11,
                "{i}: {} vs {}",
                rx[i],
                x_ref[i]
            );
            assert!(
                (ry[i] - y_ref[i]).abs() < 1e-11,
                "{i}: {} vs {}",
                ry[i],
                y_ref[i]
            );
        }
    }

    #[test]
    fn rank_deficient_or_unordered_rows_are_rejected() {
        let mut u: Band = [[0.0; ACTIVE]; L2C_MAX_CONTROL_POINTS];
        let mut rx: Rhs = [0.0; L2C_MAX_CONTROL_POINTS];
        let mut ry: Rhs = [0.0; L2C_MAX_CONTROL_POINTS];
        // Two unknowns, one equation: rank 1.
        let mut qr = BandedQr::new(&mut u, &mut rx, &mut ry, 2);
        qr.add_row(0, [1.0, 1.0, 0.0, 0.0, 0.0], 1.0, 1.0);
        assert!(!qr.solve(1e-14));
        let mut qr = BandedQr::new(&mut u, &mut rx, &mut ry, 6);
        qr.add_row(1, [1.0; ACTIVE], 1.0, 1.0);
        qr.add_row(0, [1.0; ACTIVE], 1.0, 1.0);
        assert!(!qr.solve(1e-14));
        let mut qr = BandedQr::new(&mut u, &mut rx, &mut ry, 1);
        qr.add_row(0, [Real::NAN, 0.0, 0.0, 0.0, 0.0], 1.0, 1.0);
        assert!(!qr.solve(1e-14));
    }
}
