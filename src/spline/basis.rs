//! Quartic cardinal B-spline basis (Sec. II, "The baseline").
//!
//! Control point i is centred at progress p = i; its basis function is the
//! uniform degree-4 B-spline with knots at i - 2.5, ..., i + 2.5. With the
//! shifted parameter t = p + 2.5 the knots are the integers, and on the knot
//! interval [j, j + 1) the five active functions belong to control points
//! j - 4 ..= j. The spline is valid (the five functions sum to one) on
//! p in [1.5, N - 2.5], i.e. t in [4, N].

use crate::Real;

/// Degree of the baseline spline.
pub const DEGREE: usize = 4;
/// Number of basis functions active on one knot interval.
pub const ACTIVE: usize = crate::config::L2C_BASIS_FUNCTIONS;
const _: () = assert!(ACTIVE == DEGREE + 1);
/// Shift from progress p to the integer-knot parameter t = p + SHIFT.
pub const KNOT_SHIFT: Real = 2.5;

/// The five active basis values and their first three derivatives with
/// respect to p at one parameter. `value[r]` belongs to control point
/// `first + r`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BasisEval {
    /// Index of the control point of `value[0]`.
    pub first: usize,
    /// B_i(p).
    pub value: [Real; ACTIVE],
    /// dB_i/dp.
    pub d1: [Real; ACTIVE],
    /// d2B_i/dp2.
    pub d2: [Real; ACTIVE],
    /// d3B_i/dp3.
    pub d3: [Real; ACTIVE],
}

/// Locates p on the knot grid of a spline with `n_ctrl` control points.
///
/// Returns the first active control point and the local coordinate
/// u in [0, 1]. `p` is clamped to the valid domain first; the last interval
/// is closed so that p = N - 2.5 evaluates with u = 1.
pub fn locate(p: Real, n_ctrl: usize) -> (usize, Real) {
    let t_max = n_ctrl as Real;
    let mut t = p + KNOT_SHIFT;
    // `!(t >= 4)` also catches NaN, which evaluates at the domain start.
    if !(t >= 4.0) {
        t = 4.0;
    }
    if t > t_max {
        t = t_max;
    }
    // t is in [4, n_ctrl] here, so truncation is floor (and much cheaper
    // than a software floor); the cast saturates, it never panics. (Through
    // u32, which holds every index here: a cheaper saturating conversion
    // than straight to a 64-bit usize.)
    let mut j = t as u32 as usize;
    let last = n_ctrl.saturating_sub(1).max(DEGREE);
    if j > last {
        j = last;
    }
    if j < DEGREE {
        j = DEGREE;
    }
    let u = t - j as Real;
    (j - DEGREE, u)
}

/// Basis values of degree 0..=4 on one knot interval by the uniform Cox-de
/// Boor recursion: with k the index of the function within the interval,
/// N^d_k(u) = ((u + d - k) N^{d-1}_{k-1}(u) + (k + 1 - u) N^{d-1}_k(u)) / d.
/// Row d holds d + 1 values.
fn triangle(u: Real) -> [[Real; ACTIVE]; ACTIVE] {
    let mut tri = [[0.0; ACTIVE]; ACTIVE];
    tri[0][0] = 1.0;
    for d in 1..ACTIVE {
        let inv_d = 1.0 / d as Real;
        for k in 0..=d {
            let left = if k >= 1 { tri[d - 1][k - 1] } else { 0.0 };
            let right = if k < d { tri[d - 1][k] } else { 0.0 };
            let dr = d as Real;
            let kr = k as Real;
            tri[d][k] = ((u + dr - kr) * left + (kr + 1.0 - u) * right) * inv_d;
        }
    }
    tri
}

/// Degree-(4 - order) value `k` of the triangle, zero outside its row.
fn lower(tri: &[[Real; ACTIVE]; ACTIVE], degree: usize, k: isize) -> Real {
    if k < 0 || k as usize > degree {
        0.0
    } else {
        tri[degree][k as usize]
    }
}

/// Evaluates the active basis functions and three derivatives at progress p
/// (clamped to the valid domain) for a spline with `n_ctrl >= 5` control points.
///
/// Derivatives use the uniform-knot identity dN^d_k/dt = N^{d-1}_{k-1} - N^{d-1}_k
/// applied one, two and three times (binomial differences of lower degrees).
pub fn eval_basis(p: Real, n_ctrl: usize) -> BasisEval {
    let (first, u) = locate(p, n_ctrl);
    let tri = triangle(u);
    let mut out = BasisEval {
        first,
        ..BasisEval::default()
    };
    for k in 0..ACTIVE {
        let ki = k as isize;
        out.value[k] = tri[DEGREE][k];
        out.d1[k] = lower(&tri, 3, ki - 1) - lower(&tri, 3, ki);
        out.d2[k] = lower(&tri, 2, ki - 2) - 2.0 * lower(&tri, 2, ki - 1) + lower(&tri, 2, ki);
        out.d3[k] = lower(&tri, 1, ki - 3) - 3.0 * lower(&tri, 1, ki - 2)
            + 3.0 * lower(&tri, 1, ki - 1)
            - lower(&tri, 1, ki);
    }
    out
}

/// Basis values only (no derivatives), for the least-squares assembly.
///
/// Written out from the uniform quartic basis matrix (see
/// `spline::segments`): 24 N_0 = (1 - u)^4, 24 N_4 = u^4,
/// 24 N_1 = 11 - 12u - 6u^2 + 12u^3 - 4u^4, 24 N_3 = 1 + 4u + 6u^2 + 4u^3 - 4u^4,
/// and N_2 = 1 - N_0 - N_1 - N_3 - N_4 would cancel, so it is written out
/// too: 24 N_2 = 11 + 12u - 6u^2 - 12u^3 + 6u^4.
pub fn eval_values(p: Real, n_ctrl: usize) -> (usize, [Real; ACTIVE]) {
    let (first, u) = locate(p, n_ctrl);
    let k = 1.0 / 24.0;
    let v = 1.0 - u;
    let (v2, u2) = (v * v, u * u);
    let n0 = v2 * v2 * k;
    let n4 = u2 * u2 * k;
    let n1 = (11.0 + u * (-12.0 + u * (-6.0 + u * (12.0 - 4.0 * u)))) * k;
    let n2 = (11.0 + u * (12.0 + u * (-6.0 + u * (-12.0 + 6.0 * u)))) * k;
    let n3 = (1.0 + u * (4.0 + u * (6.0 + u * (4.0 - 4.0 * u)))) * k;
    (first, [n0, n1, n2, n3, n4])
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Independent reference: the closed-form centred cardinal B-spline of
    /// order 5, M(x) = (1/24) sum_k (-1)^k C(5,k) (x + 2.5 - k)_+^4.
    fn cardinal(x: Real) -> Real {
        let binom = [1.0, 5.0, 10.0, 10.0, 5.0, 1.0];
        let mut acc = 0.0;
        for (k, c) in binom.iter().enumerate() {
            let z = x + 2.5 - k as Real;
            if z > 0.0 {
                let sign = if k % 2 == 0 { 1.0 } else { -1.0 };
                acc += sign * c * z * z * z * z;
            }
        }
        acc / 24.0
    }

    #[test]
    fn values_match_closed_form_and_sum_to_one() {
        let n = 9;
        let mut p = 1.5;
        while p <= n as Real - 2.5 {
            let b = eval_basis(p, n);
            let sum: Real = b.value.iter().sum();
            assert!((sum - 1.0).abs() < 1e-14, "partition of unity at {p}");
            for r in 0..ACTIVE {
                let i = (b.first + r) as Real;
                // The truncated-power reference cancels terms of size ~600: 1e-11.
                assert!((b.value[r] - cardinal(p - i)).abs() < 1e-11, "p={p} r={r}");
            }
            let d1: Real = b.d1.iter().sum();
            assert!(d1.abs() < 1e-13);
            p += 0.037;
        }
    }

    #[test]
    fn derivatives_match_finite_differences() {
        let n = 10;
        let h = 1e-4;
        let mut p = 1.6;
        while p < n as Real - 2.6 {
            let b = eval_basis(p, n);
            for r in 0..ACTIVE {
                let i = (b.first + r) as Real;
                let f = |x: Real| cardinal(x - i);
                let fd1 = (f(p + h) - f(p - h)) / (2.0 * h);
                let fd2 = (f(p + h) - 2.0 * f(p) + f(p - h)) / (h * h);
                // Exact on each polynomial piece (the fifth derivative vanishes),
                // so a larger step only reduces rounding: h3 = 1e-2.
                let h3 = 1e-2;
                let fd3 = (f(p + 2.0 * h3) - 2.0 * f(p + h3) + 2.0 * f(p - h3) - f(p - 2.0 * h3))
                    / (2.0 * h3 * h3 * h3);
                assert!((b.d1[r] - fd1).abs() < 1e-7, "d1 p={p}");
                assert!((b.d2[r] - fd2).abs() < 1e-5, "d2 p={p}");
                // d3 is piecewise linear with kinks at knots: skip knot neighbourhoods.
                let frac = (p + 2.5) - (p + 2.5).floor();
                if frac > 0.03 && frac < 1.0 - 0.03 {
                    assert!(
                        (b.d3[r] - fd3).abs() < 1e-7,
                        "d3 p={p}: {} vs {}",
                        b.d3[r],
                        fd3
                    );
                }
            }
            p += 0.0713;
        }
    }

    #[test]
    fn written_out_values_equal_the_recursion() {
        let n = 12;
        let mut p = 1.5;
        while p <= n as Real - 2.5 {
            let (first, v) = eval_values(p, n);
            let b = eval_basis(p, n);
            assert_eq!(first, b.first);
            for r in 0..ACTIVE {
                assert!((v[r] - b.value[r]).abs() < 1e-15, "p={p} r={r}");
            }
            p += 0.0173;
        }
    }

    #[test]
    fn locate_clamps_and_closes_last_interval() {
        assert_eq!(locate(1.5, 5), (0, 0.0));
        assert_eq!(locate(2.5, 5), (0, 1.0));
        assert_eq!(locate(-7.0, 8), (0, 0.0));
        assert_eq!(locate(100.0, 8), (3, 1.0));
        assert_eq!(locate(Real::NAN, 8), (0, 0.0));
    }
}
