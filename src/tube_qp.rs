//! Lateral-tube QP (Sec. III-E): the offset of one side of the drivable
//! tube at `n` uniformly spaced knots along the baseline, for one side and
//! one time step.
//!
//! # Problem
//!
//! For the upper side ([`BoundSide::Upper`], the tube's left edge when the
//! lateral offset is positive to the left):
//!
//! ```text
//! minimise   f(gamma) = 1/2 sum_j w_j (gamma_j - g_j)^2
//!                     + 1/2 lambda sum_{j=0}^{n-2} (gamma_{j+1} - gamma_j)^2
//! subject to gamma_j <= u_j            (u_j = +inf: no bound)
//! ```
//!
//! with weights `w_j > 0`, targets `g_j` and the supplement's
//! first-difference regularisation `lambda >= 0` (its matrix R = D, the
//! (n-1) x n first-difference matrix). In matrix form
//! f = 1/2 gamma^T H gamma + c^T gamma + const with H = W + lambda D^T D,
//! W = diag(w), c = -W g:
//! H_jj = w_j + lambda * (number of neighbours of j), H_{j,j+1} = -lambda.
//! H is tridiagonal, symmetric, strictly diagonally dominant with positive
//! diagonal (row sums H 1 = w > 0) and non-positive off-diagonals: a Stieltjes
//! matrix, so every principal submatrix is again one and has an entrywise
//! non-negative inverse. [`BoundSide::Lower`] (gamma_j >= l_j, the right
//! edge) is the same problem for -gamma, -g, -l; negation is exact, so the
//! two sides are bit-for-bit mirror images.
//!
//! # Optimality conditions
//!
//! With multipliers mu_j for gamma_j - u_j <= 0, stationarity of the
//! Lagrangian f + sum mu_j (gamma_j - u_j) gives
//! `mu = -(H gamma + c) = W (g - gamma) - lambda D^T D gamma`, componentwise
//!
//! ```text
//! mu_j = w_j (g_j - gamma_j) + lambda (gamma_{j-1} - gamma_j) + lambda (gamma_{j+1} - gamma_j)
//! ```
//!
//! (terms of missing neighbours omitted). gamma is the unique minimiser iff
//! gamma <= u, mu >= 0 and mu_j (u_j - gamma_j) = 0. A working set A (the
//! knots held at their bound) determines gamma(A): gamma_A = u_A, and
//! gamma_F on the free knots F solves H_FF gamma_F = -c_F - H_FA u_A, which
//! is mu_F = 0.
//!
//! # Algorithm and termination
//!
//! Two phases, each monotone because H_FF^{-1} >= 0:
//!
//! 1. *Fix violators.* From any working set A (a warm start, or empty), let
//!    V = {j free: gamma_j(A) > u_j} and A' = A + V. With delta = gamma(A') -
//!    gamma(A): delta_V = u_V - gamma_V < 0, delta_A = 0 and, because
//!    gamma(A) already solved the rows F' = F - V,
//!    H_F'F' delta_F' = -H_F'V delta_V <= 0, so delta_F' <= 0. Every knot
//!    that was feasible stays feasible: in exact arithmetic one fixing step
//!    yields a feasible iterate. (Fixing alone is not optimal: the fixed
//!    knots' multipliers can be negative. Example: n = 2, w = 1,
//!    lambda = 2, g = (10, 10), u = (5, 0): fixing both gives mu_0 = -5; the
//!    optimum is (10/3, 0).)
//! 2. *Release negative multipliers* (Chandrasekaran's algorithm for
//!    Z-matrix LCPs, in the slack z = u - gamma >= 0). From a feasible
//!    gamma(A), let R be a non-empty subset of {j in A: mu_j < 0} and
//!    A' = A - R. On the new free set F' = F + R,
//!    H_F'F' (gamma(A') - gamma(A))_F' equals mu(A) restricted to F' (0 on
//!    F, mu_R < 0 on R), so gamma decreases on F': released knots move below
//!    their bounds and free knots stay feasible. Every iterate is feasible
//!    and the objective never increases. Releasing one knot can turn its
//!    fixed neighbour's multiplier negative (a cascade along a fixed run);
//!    so each step releases single knots in a sweep to the right and then
//!    one to the left, each with its multiplier for the current working set
//!    (see `Filters::release_sweeps`): a cascade completes within one step
//!    instead of taking one step per knot.
//!
//! Phase 1 runs while there are violators (rounding can leave a violation of
//! a few ulps, which is fixed too); phase 2 then never fixes again (a
//! rounding-level violation of a released knot is clamped at the end). The
//! working set only grows in phase 1 and only shrinks in phase 2, so with
//! n_b bounded knots there are at most 1 + n_b + n_b linear solves, in
//! floating point as well as in exact arithmetic: the default iteration cap
//! 2n + 2 is never reached. At termination gamma_F solves mu_F = 0, gamma <=
//! u and mu_A >= 0, the KKT conditions: the result is the exact minimiser up
//! to the rounding of the last linear solve. From an empty working set the
//! first solve is the unconstrained minimiser gamma^0 >= gamma* (H (gamma* -
//! gamma^0) = -mu* <= 0), so phase 1 fixes a superset of the optimal active
//! set and phase 2 only trims it. Typical tube problems take 2 or 3 solves
//! (at most 4 in the tests, against 65 for a ridge-shaped bound with
//! whole-set releases), a correct warm start exactly 1.
//!
//! # Linear solves
//!
//! H_FF splits into independent tridiagonal blocks between fixed knots; a
//! fixed neighbour u_k enters its block's end row as lambda u_k. gamma(A)
//! comes from the two-filter form of the Thomas algorithm (an
//! information-form Kalman filter run from both ends of the chain): every
//! knot j receives a prior (P, m) from each side, (fp_j, fm_j) from the left
//! and (bp_j, bm_j) from the right:
//!
//! ```text
//! from a fixed neighbour k:   (P, m) = (lambda, u_k)        (beyond an end: P = 0)
//! from a free neighbour k with its own prior (p, m) from the far side:
//!     e = w_k + p,  P = lambda e / (e + lambda),  m' = g_k + (p / e) (m - g_k)
//! free j:   gamma_j = g_j + (fp_j (fm_j - g_j) + bp_j (bm_j - g_j)) / (fp_j + w_j + bp_j)
//! fixed j:  mu_j = w_j (g_j - u_j) + fp_j (fm_j - u_j) + bp_j (bm_j - u_j)
//! ```
//!
//! (P is the Schur complement of the part of the chain beyond the neighbour,
//! so the first line is row j of H_FF gamma_F = rhs; the second uses
//! lambda (gamma_{j-1} - u_j) = fp_j (fm_j - u_j).) The forward pivots
//! e_j + lambda are the Thomas pivots, but formed from positive terms only:
//! no cancellation for any lambda / w, and every mean is a convex
//! combination of targets and bounds. For lambda = 0 and for constant g
//! without active bounds the result is exactly gamma = g. Multipliers from
//! the priors carry the rounding of the data; from differences of gamma it
//! would be multiplied by lambda, and their signs would be noise for
//! lambda >> w.
//!
//! One solve is O(n) (two interleaved dependency chains of one division
//! each per knot). After a change of the working set only the priors from a
//! changed knot to the next fixed knot (in each direction) are recomputed,
//! as a change does not travel past a fixed knot; the stored values are
//! those of a full pass bit for bit, so the result depends only on the final
//! working set (a warm start that ends at the same set gives the same bits).

use crate::config::{L2C_MAX_ABS_COORDINATE, L2C_MAX_TUBE_KNOTS};
use crate::Real;

/// Capacity of the per-knot arrays, [`L2C_MAX_TUBE_KNOTS`].
const CAP: usize = L2C_MAX_TUBE_KNOTS;

/// Smallest accepted knot weight w_j.
pub const L2C_TUBE_MIN_WEIGHT: Real = 1e-100;
/// Largest accepted knot weight w_j and smoothing lambda. Together with
/// `|g_j|, |u_j| <= L2C_MAX_ABS_COORDINATE` this keeps every intermediate
/// (multipliers w_j (g_j - gamma_j), objective) far from overflow.
pub const L2C_TUBE_MAX_WEIGHT: Real = 1e100;

/// Which inequality the bounds of a [`TubeProblem`] express.
#[repr(u32)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BoundSide {
    /// gamma_j <= bound_j; `+INFINITY` (or anything above
    /// `L2C_MAX_ABS_COORDINATE`) means no bound. The left tube edge.
    Upper = 0,
    /// gamma_j >= bound_j; `-INFINITY` (or anything below
    /// `-L2C_MAX_ABS_COORDINATE`) means no bound. The right tube edge;
    /// solved as the upper problem of -gamma.
    Lower = 1,
}

impl BoundSide {
    /// The bound value meaning "no bound": +inf for `Upper`, -inf for `Lower`.
    pub const fn unbounded(self) -> Real {
        match self {
            BoundSide::Upper => Real::INFINITY,
            BoundSide::Lower => Real::NEG_INFINITY,
        }
    }

    /// The sign s with which the side becomes an upper-bound problem in
    /// s * gamma.
    const fn sign(self) -> Real {
        match self {
            BoundSide::Upper => 1.0,
            BoundSide::Lower => -1.0,
        }
    }
}

/// Outcome of [`solve_tube`].
#[repr(u32)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TubeStatus {
    /// The KKT conditions hold: `gamma` is the minimiser (to the rounding of
    /// one tridiagonal solve; see `kkt_residual`).
    Solved = 0,
    /// `max_iterations` linear solves were not enough. `gamma` is the last
    /// (best) iterate made feasible: knots above their bound are clamped to
    /// it and marked active, so `active` is a good warm start to resume.
    IterationLimit = 1,
    /// n = 0 or n > `L2C_MAX_TUBE_KNOTS`, a weight outside
    /// [`L2C_TUBE_MIN_WEIGHT`, `L2C_TUBE_MAX_WEIGHT`] or NaN, a target
    /// outside +-`L2C_MAX_ABS_COORDINATE` or NaN, a smoothing outside
    /// [0, `L2C_TUBE_MAX_WEIGHT`] or NaN, or a bound that is NaN or excludes
    /// everything beyond `L2C_MAX_ABS_COORDINATE` (an upper bound below
    /// -`L2C_MAX_ABS_COORDINATE`, a lower bound above +). Only `status`,
    /// `iterations` (0), `active_count` (0), `objective` and `kkt_residual`
    /// (NaN) of the solution are written.
    InvalidInput = 100,
}

/// One tube QP: n knots, their weights w, targets g and bounds, and the
/// smoothing lambda. Entries from index n on are ignored.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TubeProblem {
    /// Number of knots n, in 1..=`L2C_MAX_TUBE_KNOTS`.
    pub n: u32,
    /// First-difference smoothing lambda >= 0 (the supplement's R).
    pub smoothing: Real,
    /// Knot weights w_j > 0.
    pub weight: [Real; L2C_MAX_TUBE_KNOTS],
    /// Targets g_j (for example the maximum tube half-width).
    pub target: [Real; L2C_MAX_TUBE_KNOTS],
    /// Bounds: u_j for [`BoundSide::Upper`], l_j for [`BoundSide::Lower`];
    /// infinite means none.
    pub bound: [Real; L2C_MAX_TUBE_KNOTS],
}

impl TubeProblem {
    /// n knots, unit weights, target 0, no bounds for `side`, no smoothing.
    pub const fn new(n: u32, side: BoundSide) -> TubeProblem {
        TubeProblem {
            n,
            smoothing: 0.0,
            weight: [1.0; CAP],
            target: [0.0; CAP],
            bound: [side.unbounded(); CAP],
        }
    }
}

/// Result of [`solve_tube`]. Entries from index n on are zero.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TubeSolution {
    /// Outcome (also the return value of [`solve_tube`]).
    pub status: TubeStatus,
    /// Number of solves: the first one, then one per working-set update
    /// (fixing the violators, or a pair of release sweeps), each O(n) and
    /// recomputing only what the update changed.
    pub iterations: u32,
    /// Number of knots in the final working set (held at their bound).
    pub active_count: u32,
    /// f(gamma) at the returned gamma.
    pub objective: Real,
    /// Largest violation of the KKT conditions at the returned gamma, as a
    /// length (the units of gamma): the largest of the stationarity error
    /// |mu_j| of free knots (mu_j from the differences of gamma) and the
    /// dual infeasibility max(-mu_j, 0) of active ones, each divided by
    /// H_jj, i.e. how far knot j alone would have to move to satisfy its
    /// own condition. Primal feasibility gamma_j <= u_j and complementarity
    /// (active knots sit exactly at their bound) hold by construction.
    pub kkt_residual: Real,
    /// Tube offsets gamma_j.
    pub gamma: [Real; L2C_MAX_TUBE_KNOTS],
    /// Bound multipliers mu_j >= 0 (0 for free knots): relaxing bound j by
    /// delta lowers f by about mu_j delta. For either side, the multiplier of
    /// the bound as written (f's Lagrangian is f + mu (gamma - u) for `Upper`,
    /// f - mu (gamma - l) for `Lower`).
    pub multiplier: [Real; L2C_MAX_TUBE_KNOTS],
    /// 1 where knot j is held at its bound (the working set), else 0. Pass it
    /// as the next solve's warm start.
    pub active: [u8; L2C_MAX_TUBE_KNOTS],
}

impl TubeSolution {
    /// All zero, status `InvalidInput` (nothing solved yet).
    pub const fn zeroed() -> TubeSolution {
        TubeSolution {
            status: TubeStatus::InvalidInput,
            iterations: 0,
            active_count: 0,
            objective: 0.0,
            kkt_residual: 0.0,
            gamma: [0.0; CAP],
            multiplier: [0.0; CAP],
            active: [0; CAP],
        }
    }
}

/// The problem seen as an upper-bound problem in s * gamma (s = +-1):
/// targets s g_j, bounds s * bound_j, with bounds above
/// `L2C_MAX_ABS_COORDINATE` replaced by +inf. That replacement is exact: the
/// minimiser never exceeds max_j g_j (it lies below the unconstrained one,
/// a convex combination of the targets since H^{-1} W >= 0 and H^{-1} W 1 =
/// 1), so such a bound is never active.
struct Signed<'a> {
    p: &'a TubeProblem,
    s: Real,
    n: usize,
    /// The signed bounds u_j, computed once per solve (+inf from n on).
    u: [Real; CAP],
}

impl<'a> Signed<'a> {
    fn new(p: &'a TubeProblem, s: Real, n: usize) -> Signed<'a> {
        let mut u = [Real::INFINITY; CAP];
        for (u, &b) in u.iter_mut().zip(p.bound.iter()).take(n) {
            let v = s * b;
            *u = if v > L2C_MAX_ABS_COORDINATE {
                Real::INFINITY
            } else {
                v
            };
        }
        Signed { p, s, n, u }
    }

    #[inline(always)]
    fn g(&self, j: usize) -> Real {
        self.s * self.p.target[j]
    }

    #[inline(always)]
    fn u(&self, j: usize) -> Real {
        self.u[j]
    }

    /// -(H gamma + c)_j, i.e. mu_j = w_j (g_j - gamma_j) +
    /// lambda (gamma_{j-1} - gamma_j) + lambda (gamma_{j+1} - gamma_j).
    #[inline(always)]
    fn neg_gradient(&self, gamma: &[Real; CAP], j: usize) -> Real {
        let n = self.n.min(CAP);
        let lam = self.p.smoothing;
        let x = gamma[j];
        let mut mu = self.p.weight[j] * (self.g(j) - x);
        if j > 0 {
            mu += lam * (gamma[j - 1] - x);
        }
        if j + 1 < n {
            // (`get`: in bounds, but not provably so at every opt-level.)
            mu += lam * (gamma.get(j + 1).copied().unwrap_or(x) - x);
        }
        mu
    }
}

/// `lo <= x <= hi`, false for NaN.
fn within(x: Real, lo: Real, hi: Real) -> bool {
    x >= lo && x <= hi
}

/// Checks the documented input ranges (see [`TubeStatus::InvalidInput`]).
fn valid(p: &TubeProblem, s: Real) -> bool {
    let n = p.n as usize;
    if n == 0 || n > CAP || !within(p.smoothing, 0.0, L2C_TUBE_MAX_WEIGHT) {
        return false;
    }
    for j in 0..n.min(CAP) {
        if !within(p.weight[j], L2C_TUBE_MIN_WEIGHT, L2C_TUBE_MAX_WEIGHT)
            || !within(p.target[j], -L2C_MAX_ABS_COORDINATE, L2C_MAX_ABS_COORDINATE)
            // Rejects NaN and bounds that exclude every admissible value.
            || !(s * p.bound[j] >= -L2C_MAX_ABS_COORDINATE)
        {
            return false;
        }
    }
    true
}

/// Bit of a working-set flag: the knot is held at its bound.
const FIXED: u8 = 1;
/// Bit of a working-set flag: the prior that the knot passes to the right
/// changed (it was fixed or released) since the last [`Filters::update`],
/// which clears it.
const CHANGED_F: u8 = 2;
/// Bit of a working-set flag: as [`CHANGED_F`], for the prior passed to the
/// left.
const CHANGED_B: u8 = 4;
/// Both change bits.
const CHANGED: u8 = CHANGED_F | CHANGED_B;

/// The forward and backward filters of the module documentation for the
/// current working set, stored as the priors each knot receives: from the
/// left (fp_j, fm_j) and from the right (bp_j, bm_j). The means live in the
/// caller's `gamma` and `multiplier` arrays until the end of the solve, which
/// keeps the stack at two arrays.
struct Filters<'a> {
    q: &'a Signed<'a>,
    /// Working-set flags (FIXED, CHANGED) per knot.
    active: &'a mut [u8; CAP],
    /// P^F_j, the forward prior precision at knot j.
    fp: [Real; CAP],
    /// m^F_j, the forward prior mean at knot j.
    fm: &'a mut [Real; CAP],
    /// P^B_j, the backward prior precision at knot j.
    bp: [Real; CAP],
    /// m^B_j, the backward prior mean at knot j.
    bm: &'a mut [Real; CAP],
}

impl Filters<'_> {
    /// The prior that knot j passes on to its neighbour, from the prior
    /// (p, m) it receives from the other side: (lambda, u_j) if fixed, else
    /// with e = w_j + p, ((lambda e) / (e + lambda), g_j + (p / e) (m - g_j)).
    /// (lambda e and e + lambda are formed side by side, so the precision
    /// chain from knot to knot is two additions and one division long; with
    /// the documented ranges lambda e cannot overflow.)
    #[inline(always)]
    fn propagate(&self, j: usize, p: Real, m: Real) -> (Real, Real) {
        let lam = self.q.p.smoothing;
        if self.active[j] & FIXED != 0 {
            (lam, self.q.u(j))
        } else {
            let g = self.q.g(j);
            let e = self.q.p.weight[j] + p;
            ((lam * e) / (e + lam), g + (p / e) * (m - g))
        }
    }

    /// The first [`Filters::update`] of a solve, when every knot is flagged
    /// CHANGED: every prior is recomputed, so the flag tests are left out.
    /// The same `propagate` calls on the same inputs in the same order as
    /// that update: the same bits.
    fn full_pass(&mut self) {
        let n = self.q.n.min(CAP);
        for k in 1..n {
            // (The `min`s as in `update`.)
            let j = (k - 1).min(CAP - 1);
            let to = k.min(CAP - 1);
            let (p, m) = self.propagate(j, self.fp[j], self.fm[j]);
            self.fp[to] = p;
            self.fm[to] = m;
            let i = (n - k).min(CAP - 1);
            let to = i.saturating_sub(1);
            let (p, m) = self.propagate(i, self.bp[i], self.bm[i]);
            self.bp[to] = p;
            self.bm[to] = m;
        }
        for a in self.active.iter_mut() {
            *a &= FIXED;
        }
    }

    /// Recomputes the priors that changed with the knots flagged CHANGED_F
    /// (forward) and CHANGED_B (backward), all of them for a fresh start,
    /// and clears the flags. The prior into knot j + 1 changes iff knot j
    /// changed or is free and its own prior changed, so a change travels to
    /// the next fixed knot and no further. Each stored prior is a fixed
    /// function of the working set and the data, so the values are those of
    /// a full pass, bit for bit. Only the runs from flagged knots are
    /// visited (flags found eight at a time), not every knot.
    fn update(&mut self) {
        let n = self.q.n.min(CAP);
        if n == 0 {
            return;
        }
        // Forward, into j + 1 for j in 0..n-1: a run starts at each knot
        // flagged CHANGED_F and goes on through free (or flagged) knots; a
        // fixed unflagged knot passes on (lambda, u_j), as stored, and ends
        // it. Each round starts past the previous run: at most n rounds.
        let mut j = 0usize;
        for _ in 0..n {
            j = match next_flagged(self.active, j, n - 1, CHANGED_F) {
                Some(c) => c,
                None => break,
            };
            for _ in 0..n {
                // (The `min`s are no-ops that let an optimiser which does
                // not unroll prove every index in bounds.)
                let at = j.min(CAP - 1);
                let (p, m) = self.propagate(at, self.fp[at], self.fm[at]);
                let to = (at + 1).min(CAP - 1);
                self.fp[to] = p;
                self.fm[to] = m;
                j += 1;
                if j + 1 >= n {
                    break;
                }
                let a = self.active[j.min(CAP - 1)];
                if a & FIXED != 0 && a & CHANGED_F == 0 {
                    break;
                }
            }
        }
        // Backward, into i - 1 for i in n-1 down to 1, the same way.
        let mut i = n - 1;
        for _ in 0..n {
            i = match prev_flagged(self.active, 1, i + 1, CHANGED_B) {
                Some(c) => c,
                None => break,
            };
            for _ in 0..n {
                let at = i.min(CAP - 1);
                let (p, m) = self.propagate(at, self.bp[at], self.bm[at]);
                let to = at.saturating_sub(1);
                self.bp[to] = p;
                self.bm[to] = m;
                i = i.saturating_sub(1);
                if i == 0 {
                    break;
                }
                let a = self.active[i.min(CAP - 1)];
                if a & FIXED != 0 && a & CHANGED_B == 0 {
                    break;
                }
            }
            if i == 0 {
                break;
            }
        }
        for a in self.active.iter_mut() {
            *a &= FIXED;
        }
    }

    /// One phase-2 step: releases fixed knots with negative multipliers, one
    /// at a time, in a sweep to the right and then one to the left, and
    /// leaves every prior consistent with the new working set.
    ///
    /// Sweeping to the right, the forward prior into knot j is carried
    /// (recomputed past every release, up to the next fixed knot) and the
    /// backward prior into j is still exact, as nothing right of j has
    /// changed yet; so mu_j is that of the current working set, and each
    /// release is a single-knot step of phase 2 (Chandrasekaran): monotone
    /// and feasible. A release cascade (the next fixed knot's multiplier
    /// turning negative once its neighbour is free) thus completes within
    /// one sweep; the sweep to the left does the same for cascades the other
    /// way, with the roles of the priors exchanged, and the forward priors
    /// right of its releases are recomputed afterwards. A knot whose
    /// multiplier was negative at the start is released by the first sweep
    /// at the latest: until the first release its priors are bit for bit
    /// unchanged.
    fn release_sweeps(&mut self) {
        let n = self.q.n.min(CAP);
        let mut dirty = false;
        for j in 0..n {
            let j = j.min(CAP - 1); // no-op, as in `update`
            if self.active[j] & FIXED != 0 {
                if self.multiplier(j) < 0.0 {
                    // Free now: its prior to the left changes as well.
                    self.active[j] = CHANGED_B;
                } else {
                    // Passes on (lambda, u_j), as stored.
                    dirty = false;
                    continue;
                }
                dirty = true;
            }
            if dirty && j + 1 < n {
                let (p, m) = self.propagate(j, self.fp[j], self.fm[j]);
                // (`get_mut`: in bounds, but not provably so at every
                // opt-level.)
                if let (Some(fp), Some(fm)) = (self.fp.get_mut(j + 1), self.fm.get_mut(j + 1)) {
                    *fp = p;
                    *fm = m;
                }
            }
        }
        dirty = false;
        for i in (0..n).rev() {
            let i = i.min(CAP - 1); // no-op, as in `update`
            let a = self.active[i];
            if a & FIXED != 0 {
                if self.multiplier(i) < 0.0 {
                    self.active[i] = CHANGED_F;
                } else {
                    dirty = false;
                    continue;
                }
                dirty = true;
            } else if a & CHANGED_B != 0 {
                dirty = true;
            }
            if dirty && i > 0 {
                let to = (i - 1).min(CAP - 1);
                let (p, m) = self.propagate(i, self.bp[i], self.bm[i]);
                self.bp[to] = p;
                self.bm[to] = m;
            }
        }
        // The backward priors are current; the forward ones are stale right
        // of the releases of the second sweep (flagged CHANGED_F).
        for a in self.active.iter_mut() {
            *a &= FIXED | CHANGED_F;
        }
        self.update();
    }

    /// True when free knot j lies above its bound: [`Self::gamma`] > u_j,
    /// decided without the division (N > (u_j - g_j) D for gamma_j = g_j +
    /// N / D, D > 0).
    #[inline(always)]
    fn violates(&self, j: usize) -> bool {
        let g = self.q.g(j);
        let (pf, pb) = (self.fp[j], self.bp[j]);
        let num = pf * (self.fm[j] - g) + pb * (self.bm[j] - g);
        num > (self.q.u(j) - g) * (pf + self.q.p.weight[j] + pb)
    }

    /// gamma_j of a free knot: the mean of its left prior, its target and
    /// its right prior, weighted by fp_j, w_j and bp_j:
    /// g_j + (fp_j (fm_j - g_j) + bp_j (bm_j - g_j)) / (fp_j + w_j + bp_j).
    #[inline(always)]
    fn gamma(&self, j: usize) -> Real {
        let g = self.q.g(j);
        let (pf, pb) = (self.fp[j], self.bp[j]);
        g + (pf * (self.fm[j] - g) + pb * (self.bm[j] - g)) / (pf + self.q.p.weight[j] + pb)
    }

    /// mu_j of a fixed knot: w_j (g_j - u_j) + fp_j (fm_j - u_j) + bp_j (bm_j - u_j).
    #[inline(always)]
    fn multiplier(&self, j: usize) -> Real {
        let u = self.q.u(j);
        self.q.p.weight[j] * (self.q.g(j) - u)
            + self.fp[j] * (self.fm[j] - u)
            + self.bp[j] * (self.bm[j] - u)
    }
}

/// Eight working-set flags as one word (`None` past the end).
#[inline(always)]
fn flag_word(active: &[u8; CAP], at: usize) -> Option<u64> {
    let bytes = active.get(at..at.wrapping_add(8))?;
    <[u8; 8]>::try_from(bytes).ok().map(u64::from_ne_bytes)
}

/// The first index in from..to whose flag has `bit`, eight flags at a time
/// where aligned (the flags changed by one update are few).
fn next_flagged(active: &[u8; CAP], from: usize, to: usize, bit: u8) -> Option<usize> {
    let mask = u64::from_ne_bytes([bit; 8]);
    let mut i = from;
    // Every round advances i by at least one.
    for _ in 0..CAP {
        if i >= to {
            return None;
        }
        if i % 8 == 0 && i + 8 <= to {
            if let Some(w) = flag_word(active, i) {
                if w & mask == 0 {
                    i += 8;
                    continue;
                }
            }
        }
        if active.get(i).is_some_and(|&a| a & bit != 0) {
            return Some(i);
        }
        i += 1;
    }
    None
}

/// The last index in lo..hi whose flag has `bit` (as [`next_flagged`]).
fn prev_flagged(active: &[u8; CAP], lo: usize, hi: usize, bit: u8) -> Option<usize> {
    let mask = u64::from_ne_bytes([bit; 8]);
    let mut i = hi;
    for _ in 0..CAP {
        if i <= lo {
            return None;
        }
        if i % 8 == 0 && i >= lo + 8 {
            if let Some(w) = flag_word(active, i - 8) {
                if w & mask == 0 {
                    i -= 8;
                    continue;
                }
            }
        }
        let j = i - 1;
        if active.get(j).is_some_and(|&a| a & bit != 0) {
            return Some(j);
        }
        i = j;
    }
    None
}

/// The default iteration cap, 2n + 2 (above the proven bound 2 n_b + 1).
pub const fn default_max_iterations(n: u32) -> u32 {
    n.saturating_mul(2).saturating_add(2)
}

/// Solves the tube QP of the module documentation for `side`: gamma <=
/// bound for [`BoundSide::Upper`], gamma >= bound for [`BoundSide::Lower`]
/// (solved as the upper problem of -gamma; the caller does not negate).
///
/// `warm_start`: an initial working set (nonzero = held at the bound), for
/// example the previous cycle's or time step's `active`; it may be wrong
/// (wrong entries cost iterations, never correctness); entries of unbounded
/// knots are ignored. `None` starts from the unconstrained minimiser.
/// `max_iterations`: cap on the solves counted in
/// [`TubeSolution::iterations`], 0 for [`default_max_iterations`] (never
/// reached).
///
/// Allocation-free, panic-free and deterministic; about 3 KiB of stack.
/// Writes `out` (see [`TubeSolution`]) and returns its status.
pub fn solve_tube(
    problem: &TubeProblem,
    side: BoundSide,
    warm_start: Option<&[u8; CAP]>,
    max_iterations: u32,
    out: &mut TubeSolution,
) -> TubeStatus {
    solve(problem, side, warm_start, max_iterations, out, true)
}

/// [`solve_tube`] without the final KKT check and objective: the same
/// `status`, `iterations`, `active_count`, `gamma`, `multiplier` and
/// `active`, bit for bit, but `objective` and `kkt_residual` are NaN (not
/// computed). For callers that use only the minimiser (the maneuver's tubes).
pub(crate) fn solve_tube_unreported(
    problem: &TubeProblem,
    side: BoundSide,
    warm_start: Option<&[u8; CAP]>,
    max_iterations: u32,
    out: &mut TubeSolution,
) -> TubeStatus {
    solve(problem, side, warm_start, max_iterations, out, false)
}

fn solve(
    problem: &TubeProblem,
    side: BoundSide,
    warm_start: Option<&[u8; CAP]>,
    max_iterations: u32,
    out: &mut TubeSolution,
    report: bool,
) -> TubeStatus {
    let s = side.sign();
    if !valid(problem, s) {
        out.status = TubeStatus::InvalidInput;
        out.iterations = 0;
        out.active_count = 0;
        out.objective = Real::NAN;
        out.kkt_residual = Real::NAN;
        return TubeStatus::InvalidInput;
    }
    let n = (problem.n as usize).min(CAP);
    let q = Signed::new(problem, s, n);
    let cap = if max_iterations == 0 {
        default_max_iterations(problem.n)
    } else {
        max_iterations
    };

    // Initial working set: the warm start restricted to bounded knots, all
    // flagged CHANGED so that the first update is a full pass.
    // (Entries from n on stay 0; the others are all written by the solve.)
    for j in 0..n {
        let fixed = q.u(j) < Real::INFINITY && warm_start.is_some_and(|w| w[j] != 0);
        out.active[j] = if fixed { FIXED | CHANGED } else { CHANGED };
        out.gamma[j] = 0.0;
        out.multiplier[j] = 0.0;
    }
    for a in out.active.iter_mut().skip(n) {
        *a = 0;
    }
    for (g, m) in out.gamma.iter_mut().zip(out.multiplier.iter_mut()).skip(n) {
        *g = 0.0;
        *m = 0.0;
    }
    // No prior beyond the ends (weight 0; the mean is any finite value).
    let end = n.saturating_sub(1); // n >= 1 (validated)
    let (first, last) = (q.g(0), q.g(end));
    let mut f = Filters {
        q: &q,
        active: &mut out.active,
        fp: [0.0; CAP],
        fm: &mut out.gamma,
        bp: [0.0; CAP],
        bm: &mut out.multiplier,
    };
    f.fm[0] = first;
    f.bm[end] = last;
    // Every knot is flagged CHANGED: the first update is a full pass.
    f.full_pass();

    let mut iterations: u32 = 1;
    let mut releasing = false;
    // Set when the cap stops phase 1: the violators are then held at their
    // bounds without a solve, so the filters no longer match the set.
    let mut stale = false;
    let status = loop {
        let more = iterations < cap;
        // One pass: in phase 1 fix every free knot above its bound; note
        // whether a fixed knot has a negative multiplier.
        let mut violated = false;
        let mut negative = false;
        for j in 0..n {
            let a = f.active[j];
            if a == 0 {
                if !releasing && f.violates(j) {
                    f.active[j] = FIXED | CHANGED;
                    violated = true;
                }
            } else if a == FIXED {
                negative |= f.multiplier(j) < 0.0;
            }
        }
        if violated {
            if !more {
                stale = true;
                break TubeStatus::IterationLimit;
            }
            f.update();
            iterations += 1;
            continue;
        }
        // Phase 2: release fixed knots with negative multipliers.
        if !negative {
            break TubeStatus::Solved;
        }
        if !more {
            break TubeStatus::IterationLimit;
        }
        f.release_sweeps();
        iterations += 1;
        releasing = true;
    };

    // gamma and mu from the filters, in place of the means (index j only
    // reads index j). Free knots above their bound (by rounding: phase 2
    // keeps them feasible in exact arithmetic) are clamped.
    for j in 0..n {
        let u = f.q.u(j);
        let (x, mu) = if f.active[j] & FIXED != 0 {
            (u, if stale { 0.0 } else { f.multiplier(j) })
        } else {
            let x = f.gamma(j);
            (if x > u { u } else { x }, 0.0)
        };
        f.active[j] &= FIXED;
        f.fm[j] = x;
        f.bm[j] = mu;
    }
    if stale {
        // The multipliers of this set need another solve; those from the
        // differences of gamma are reported.
        for j in 0..n {
            if out.active[j] != 0 {
                out.multiplier[j] = q.neg_gradient(&out.gamma, j);
            }
        }
    }

    if !report {
        let mut count: u32 = 0;
        for (x, &a) in out.gamma.iter_mut().zip(out.active.iter()).take(n) {
            count += u32::from(a != 0);
            *x *= s;
        }
        out.status = status;
        out.iterations = iterations;
        out.active_count = count;
        out.objective = Real::NAN;
        out.kkt_residual = Real::NAN;
        return status;
    }

    // KKT check and objective at the returned gamma (still signed: the
    // loop unsigns knot j after its last use, carrying it as `prev`).
    let lam = problem.smoothing;
    let mut residual: Real = 0.0;
    let mut fit: Real = 0.0;
    let mut smooth: Real = 0.0;
    let mut count: u32 = 0;
    let mut prev: Real = 0.0;
    for j in 0..n {
        let x = out.gamma[j];
        let next = if j + 1 < n {
            // (`get`: in bounds, but not provably so at every opt-level.)
            out.gamma.get(j + 1).copied().unwrap_or(x)
        } else {
            x
        };
        let w = problem.weight[j];
        let d = x - q.g(j);
        let mut h = w;
        // -mu_j = w_j (gamma_j - g_j) + lambda (gamma_j - gamma_{j-1})
        //       + lambda (gamma_j - gamma_{j+1}), as in `neg_gradient`.
        let mut grad = w * d;
        if j > 0 {
            grad += lam * (x - prev);
            h += lam;
        }
        if j + 1 < n {
            let dx = next - x;
            grad -= lam * dx;
            smooth += dx * dx;
            h += lam;
        }
        // Dual infeasibility of fixed knots, stationarity error of free
        // ones (gamma <= u holds exactly after the clamp above), as lengths.
        let error = if out.active[j] != 0 {
            count += 1;
            -out.multiplier[j]
        } else {
            grad.abs()
        };
        if error > residual * h {
            residual = error / h;
        }
        fit += w * d * d;
        prev = x;
        out.gamma[j] = s * x;
    }
    out.status = status;
    out.iterations = iterations;
    out.active_count = count;
    out.objective = 0.5 * fit + 0.5 * lam * smooth;
    out.kkt_residual = residual;
    status
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The unreported variant returns the same minimiser, working set,
    /// multipliers and counts as `solve_tube`, bit for bit, on both sides.
    #[test]
    fn unreported_solve_matches_solve_tube() {
        let mut seed: u64 = 12345;
        let mut uniform = || {
            seed = seed
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            (seed >> 11) as Real / (1u64 << 53) as Real
        };
        let (mut a, mut b) = (TubeSolution::zeroed(), TubeSolution::zeroed());
        for case in 0..200 {
            let n = 1 + (uniform() * (CAP - 1) as Real) as usize;
            let side = if case % 2 == 0 {
                BoundSide::Upper
            } else {
                BoundSide::Lower
            };
            let sign = if case % 2 == 0 { 1.0 } else { -1.0 };
            let mut p = TubeProblem::new(n as u32, side);
            p.smoothing = 10.0 * uniform();
            for j in 0..n {
                p.weight[j] = 0.1 + uniform();
                p.target[j] = sign * 4.0;
                if uniform() < 0.4 {
                    p.bound[j] = sign * 4.0 * uniform();
                }
            }
            let warm = [1u8; CAP];
            let w = if case % 3 == 0 { Some(&warm) } else { None };
            let sa = solve_tube(&p, side, w, 0, &mut a);
            let sb = solve_tube_unreported(&p, side, w, 0, &mut b);
            assert_eq!(sa, sb);
            assert_eq!(
                (a.iterations, a.active_count),
                (b.iterations, b.active_count)
            );
            assert_eq!(a.active, b.active);
            for j in 0..CAP {
                assert_eq!(a.gamma[j].to_bits(), b.gamma[j].to_bits());
                assert_eq!(a.multiplier[j].to_bits(), b.multiplier[j].to_bits());
            }
            assert!(b.objective.is_nan() && b.kkt_residual.is_nan());
        }
    }
}
