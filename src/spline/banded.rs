//! Banded Cholesky factorisation for the normal equations of Eq. 2.
//!
//! The normal matrix A = B^T B + c_reg^2 R^T R is symmetric positive
//! definite with half-bandwidth 4 (five basis functions overlap, and the
//! second-difference R couples three neighbours), so A = L L^T costs
//! O(N * 4^2) and both right-hand sides (x and y) reuse the factor.

use crate::spline::basis::ACTIVE;
use crate::Real;

/// Half bandwidth of the normal matrix.
pub const HALF_BANDWIDTH: usize = ACTIVE - 1;

/// Entry `band[i][k]`, zero outside the stored band (never panics).
#[inline]
fn at(band: &[[Real; ACTIVE]], i: usize, k: usize) -> Real {
    band.get(i)
        .and_then(|row| row.get(k))
        .copied()
        .unwrap_or(0.0)
}

/// Factorises the lower band in place: on entry `band[i][k] = A[i][i-k]`,
/// on success `band[i][k] = L[i][i-k]`. Returns `false` when a pivot is not
/// positive (numerically singular or indefinite), leaving `band` partially
/// overwritten.
///
/// L[i][j] = (A[i][j] - sum_{m<j} L[i][m] L[j][m]) / L[j][j] for j < i, and
/// L[i][i] = sqrt(A[i][i] - sum_{m<i} L[i][m]^2), with every sum restricted
/// to the band.
pub fn cholesky_in_place(band: &mut [[Real; ACTIVE]]) -> bool {
    for i in 0..band.len() {
        let kmax = HALF_BANDWIDTH.min(i);
        // Row i is rebuilt from a copy, then stored: earlier rows are read only.
        let mut row = match band.get(i) {
            Some(r) => *r,
            None => return false,
        };
        // Off-diagonal entries L[i][i-k], from the furthest in.
        for k in (1..=kmax).rev() {
            let j = i - k;
            let mut sum = row.get(k).copied().unwrap_or(0.0);
            // m = j - l; L[i][m] = row[k + l], L[j][m] = band[j][l].
            for l in 1..=(HALF_BANDWIDTH - k).min(j) {
                sum -= row.get(k + l).copied().unwrap_or(0.0) * at(band, j, l);
            }
            if let Some(e) = row.get_mut(k) {
                *e = sum / at(band, j, 0);
            }
        }
        let mut d = row[0];
        for k in 1..=kmax {
            let v = row.get(k).copied().unwrap_or(0.0);
            d -= v * v;
        }
        if !(d > 0.0) || !d.is_finite() {
            return false;
        }
        row[0] = libm::sqrt(d);
        if let Some(r) = band.get_mut(i) {
            *r = row;
        }
    }
    true
}

/// Solves L L^T x = b in place with the factor from [`cholesky_in_place`].
/// Only the first `min(band.len(), rhs.len())` entries take part.
pub fn solve_in_place(band: &[[Real; ACTIVE]], rhs: &mut [Real]) {
    let n = band.len().min(rhs.len());
    let rhs = match rhs.get_mut(..n) {
        Some(r) => r,
        None => return,
    };
    // Forward: L y = b, y_i = (b_i - sum_k L[i][i-k] y_{i-k}) / L[i][i].
    for i in 0..n {
        let mut sum = rhs.get(i).copied().unwrap_or(0.0);
        for k in 1..=HALF_BANDWIDTH.min(i) {
            sum -= at(band, i, k) * rhs.get(i - k).copied().unwrap_or(0.0);
        }
        if let Some(r) = rhs.get_mut(i) {
            *r = sum / at(band, i, 0);
        }
    }
    // Backward: L^T x = y; L^T[i][i+k] = L[i+k][i] = band[i+k][k].
    for i in (0..n).rev() {
        let mut sum = rhs.get(i).copied().unwrap_or(0.0);
        for k in 1..=HALF_BANDWIDTH {
            if let Some(&x) = rhs.get(i + k) {
                sum -= at(band, i + k, k) * x;
            }
        }
        if let Some(r) = rhs.get_mut(i) {
            *r = sum / at(band, i, 0);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::vec::Vec;

    /// Dense reference: Gaussian elimination with partial pivoting.
    fn dense_solve(a: &mut [Vec<Real>], b: &mut [Real]) {
        let n = b.len();
        for c in 0..n {
            let piv = (c..n)
                .max_by(|&i, &j| a[i][c].abs().partial_cmp(&a[j][c].abs()).unwrap())
                .unwrap();
            a.swap(c, piv);
            b.swap(c, piv);
            for r in c + 1..n {
                let f = a[r][c] / a[c][c];
                for k in c..n {
                    a[r][k] -= f * a[c][k];
                }
                b[r] -= f * b[c];
            }
        }
        for r in (0..n).rev() {
            let mut s = b[r];
            for k in r + 1..n {
                s -= a[r][k] * b[k];
            }
            b[r] = s / a[r][r];
        }
    }

    #[test]
    fn banded_solve_matches_dense_gaussian_elimination() {
        // A = M M^T + I for a random lower-banded M: SPD with half-bandwidth 4
        // (M has half-bandwidth 2 so M M^T has 4).
        let n: usize = 23;
        let mut seed = 12345u64;
        let mut rnd = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((seed >> 11) as Real / (1u64 << 53) as Real) - 0.5
        };
        let mut m = vec![vec![0.0; n]; n];
        for i in 0..n {
            for j in i.saturating_sub(2)..=i {
                m[i][j] = rnd();
            }
        }
        let mut a = vec![vec![0.0; n]; n];
        for i in 0..n {
            a[i][i] += 1.0;
            for j in 0..n {
                for k in 0..n {
                    a[i][j] += m[i][k] * m[j][k];
                }
            }
        }
        let b: Vec<Real> = (0..n).map(|_| rnd()).collect();
        let mut band = vec![[0.0; ACTIVE]; n];
        for i in 0..n {
            for k in 0..=HALF_BANDWIDTH.min(i) {
                band[i][k] = a[i][i - k];
            }
        }
        assert!(cholesky_in_place(&mut band));
        let mut x = b.clone();
        solve_in_place(&band, &mut x);
        let mut a_dense = a.clone();
        let mut x_ref = b.clone();
        dense_solve(&mut a_dense, &mut x_ref);
        for i in 0..n {
            assert!(
                (x[i] - x_ref[i]).abs() < 1e-12,
                "{i}: {} vs {}",
                x[i],
                x_ref[i]
            );
        }
    }

    #[test]
    fn indefinite_matrix_is_rejected() {
        let mut band = vec![[0.0; ACTIVE]; 3];
        band[0][0] = 1.0;
        band[1][0] = 1.0;
        band[1][1] = 2.0; // A = [[1,2],[2,1]] block: indefinite
        band[2][0] = 1.0;
        assert!(!cholesky_in_place(&mut band));
        let mut nan = vec![[Real::NAN; ACTIVE]; 2];
        assert!(!cholesky_in_place(&mut nan));
    }
}
