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

/// Factorises the lower band in place: on entry `band[i][k] = A[i][i-k]`,
/// on success `band[i][k] = L[i][i-k]`. Returns `false` when a pivot is not
/// positive (numerically singular or indefinite), leaving `band` partially
/// overwritten.
pub fn cholesky_in_place(band: &mut [[Real; ACTIVE]]) -> bool {
    let n = band.len();
    for i in 0..n {
        let kmax = HALF_BANDWIDTH.min(i);
        // Off-diagonal entries L[i][j], j = i - k, from the furthest in.
        for k in (1..=kmax).rev() {
            let j = i - k;
            let mut sum = band[i][k];
            // sum over m < j of L[i][m] L[j][m], within both bands.
            for l in 1..=(HALF_BANDWIDTH - k).min(j) {
                // L[i][j-l] = band[i][k+l], L[j][j-l] = band[j][l]
                sum -= band[i][k + l] * band[j][l];
            }
            let diag = band[j][0];
            band[i][k] = sum / diag;
        }
        let mut d = band[i][0];
        for k in 1..=kmax {
            d -= band[i][k] * band[i][k];
        }
        // Relative pivot check: rejects NaN and loss of positive definiteness.
        if !(d > 0.0) || !d.is_finite() {
            return false;
        }
        band[i][0] = libm::sqrt(d);
    }
    true
}

/// Solves L L^T x = b in place with the factor from [`cholesky_in_place`].
/// `rhs` must have the same length as `band`; extra entries are untouched.
pub fn solve_in_place(band: &[[Real; ACTIVE]], rhs: &mut [Real]) {
    let n = band.len().min(rhs.len());
    // Forward: L y = b.
    for i in 0..n {
        let mut sum = rhs[i];
        for k in 1..=HALF_BANDWIDTH.min(i) {
            sum -= band[i][k] * rhs[i - k];
        }
        rhs[i] = sum / band[i][0];
    }
    // Backward: L^T x = y; L^T[i][i+k] = L[i+k][i] = band[i+k][k].
    for i in (0..n).rev() {
        let mut sum = rhs[i];
        for k in 1..=HALF_BANDWIDTH {
            if i + k < n {
                sum -= band[i + k][k] * rhs[i + k];
            }
        }
        rhs[i] = sum / band[i][0];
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
