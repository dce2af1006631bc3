//! OSQP 0.6 data of a stacked QP (the parts of `tests/lqp.rs`'s `Stacked`:
//! the LQP's dynamics as equality rows, slacks for its penalised rows),
//! shared by the two binaries of this crate.
#![allow(dead_code)]

use osqp::CscMatrix as OsqpCsc;
use std::borrow::Cow;

/// CSC from (row, col, value) triplets (duplicates summed).
pub fn osqp_csc(nrows: usize, ncols: usize, mut t: Vec<(usize, usize, f64)>) -> OsqpCsc<'static> {
    t.sort_by_key(|&(r, c, _)| (c, r));
    let (mut indptr, mut indices, mut data) = (vec![0usize; ncols + 1], vec![], vec![]);
    let mut last = None;
    for (r, c, v) in t {
        if last == Some((r, c)) {
            *data.last_mut().unwrap() += v;
            continue;
        }
        last = Some((r, c));
        indices.push(r);
        data.push(v);
        indptr[c + 1] += 1;
    }
    for c in 0..ncols {
        indptr[c + 1] += indptr[c];
    }
    OsqpCsc {
        nrows,
        ncols,
        indptr: Cow::Owned(indptr),
        indices: Cow::Owned(indices),
        data: Cow::Owned(data),
    }
}

/// OSQP data (P upper, q, A, l, u) of a stacked QP; infinite bounds as
/// +-1e30 (OSQP's `OSQP_INFTY`).
pub struct OsqpData {
    pub p: OsqpCsc<'static>,
    pub q: Vec<f64>,
    pub a: OsqpCsc<'static>,
    pub l: Vec<f64>,
    pub u: Vec<f64>,
}

/// A sparse row (column, value) with its bounds (lo, hi).
pub type Row = (Vec<(usize, f64)>, f64, f64);

/// From `nv` variables, the upper triangle of P as triplets, q, and the rows.
pub fn osqp_data(nv: usize, p: &[(usize, usize, f64)], q: &[f64], rows: &[Row]) -> OsqpData {
    let mut at = vec![];
    let (mut l, mut u) = (vec![], vec![]);
    for (r, (row, lo, hi)) in rows.iter().enumerate() {
        for &(j, v) in row {
            at.push((r, j, v));
        }
        l.push(lo.max(-1e30));
        u.push(hi.min(1e30));
    }
    OsqpData {
        p: osqp_csc(nv, nv, p.to_vec()),
        q: q.to_vec(),
        a: osqp_csc(rows.len(), nv, at),
        l,
        u,
    }
}
