//! Banded Cholesky factorisation for the normal equations of Eq. 2.
//!
//! The normal matrix A = B^T B + c_reg^2 R^T R is symmetric positive
//! definite with half-bandwidth 4 (five basis functions overlap, and the
//! second-difference R couples three neighbours), so A = L L^T costs
//! O(N * 4^2) and both right-hand sides (x and y) reuse the factor.

use crate::config::L2C_MAX_CONTROL_POINTS;
use crate::spline::basis::ACTIVE;
use crate::Real;

/// Half bandwidth of the normal matrix.
pub const HALF_BANDWIDTH: usize = ACTIVE - 1;

const _: () = assert!(HALF_BANDWIDTH == 4, "the offset list below assumes 4");

/// The band storage: row i holds A[i][i-k] (or L[i][i-k]) at offset k.
pub type Band = [[Real; ACTIVE]; L2C_MAX_CONTROL_POINTS];

/// Factorises the leading `n` x `n` band in place: on entry
/// `band[i][k] = A[i][i-k]`, on success `band[i][k] = L[i][i-k]`. Returns
/// `false` when a pivot is not positive (numerically singular or
/// indefinite, or NaN), leaving `band` partially overwritten.
///
/// L[i][j] = (A[i][j] - sum_{m<j} L[i][m] L[j][m]) / L[j][j] for j < i, and
/// L[i][i] = sqrt(A[i][i] - sum_{m<i} L[i][m]^2), every sum restricted to
/// the band. The loops index a fixed-size array with bounds the compiler
/// proves (n <= capacity, offsets <= 4), so no bounds check remains.
pub fn cholesky_in_place(band: &mut Band, n: usize) -> bool {
    let n = n.min(L2C_MAX_CONTROL_POINTS);
    for i in 0..n {
        let mut row = band[i];
        // Off-diagonal entries L[i][i-k], from the furthest in. Loops run
        // over the constant offsets 1..=4 and stop early, so that every
        // index is provably in bounds (no bounds-check panic path remains).
        for k in [4usize, 3, 2, 1] {
            // A no-op clamp that tells an optimiser which does not unroll
            // (opt-level "s") that row[k] is in bounds.
            let k = k.min(HALF_BANDWIDTH);
            if k > i {
                continue;
            }
            let j = i - k;
            let mut sum = row[k];
            // m = j - l: L[i][m] = row[k + l], L[j][m] = band[j][l].
            for l in 1..=HALF_BANDWIDTH {
                if k + l > HALF_BANDWIDTH || l > j {
                    break;
                }
                sum -= row[k + l] * band[j][l];
            }
            row[k] = sum / band[j][0];
        }
        let mut d = row[0];
        for (k, &v) in row.iter().enumerate().skip(1) {
            if k <= i {
                d -= v * v;
            }
        }
        if !(d > 0.0) || !d.is_finite() {
            return false;
        }
        row[0] = libm::sqrt(d);
        band[i] = row;
    }
    true
}

/// Solves L L^T x = b in place for the leading `n` entries, with the factor
/// from [`cholesky_in_place`].
pub fn solve_in_place(band: &Band, rhs: &mut [Real; L2C_MAX_CONTROL_POINTS], n: usize) {
    let n = n.min(L2C_MAX_CONTROL_POINTS);
    // Forward: L y = b, y_i = (b_i - sum_k L[i][i-k] y_{i-k}) / L[i][i].
    for i in 0..n {
        let mut sum = rhs[i];
        for k in 1..=HALF_BANDWIDTH {
            if k > i {
                break;
            }
            sum -= band[i][k] * rhs[i - k];
        }
        rhs[i] = sum / band[i][0];
    }
    // Backward: L^T x = y; L^T[i][i+k] = L[i+k][i] = band[i+k][k].
    for i in (0..n).rev() {
        let mut sum = rhs[i];
        for k in 1..=HALF_BANDWIDTH {
            if i + k >= n {
                break;
            }
            sum -= band[i + k][k] * rhs[i + k];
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
        let mut band: Band = [[0.0; ACTIVE]; L2C_MAX_CONTROL_POINTS];
        for i in 0..n {
            for k in 0..=HALF_BANDWIDTH.min(i) {
                band[i][k] = a[i][i - k];
            }
        }
        assert!(cholesky_in_place(&mut band, n));
        let mut x = [0.0; L2C_MAX_CONTROL_POINTS];
        x[..n].copy_from_slice(&b);
        solve_in_place(&band, &mut x, n);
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
        let mut band: Band = [[0.0; ACTIVE]; L2C_MAX_CONTROL_POINTS];
        band[0][0] = 1.0;
        band[1][0] = 1.0;
        band[1][1] = 2.0; // A = [[1,2],[2,1]] block: indefinite
        band[2][0] = 1.0;
        assert!(!cholesky_in_place(&mut band, 3));
        let mut nan: Band = [[Real::NAN; ACTIVE]; L2C_MAX_CONTROL_POINTS];
        assert!(!cholesky_in_place(&mut nan, 2));
    }
}
