//! Lateral tubes (Sec. III-E, supplement "Lateral constraint fitting").
//!
//! A tube is piecewise linear in s over knots s_j = j h. Each laterally
//! constraining sample (s, d) (d = |n| on its side) bounds the two knots of
//! the interval that contains s, so the tube's linear interpolation stays
//! at or below d there; every knot inside an obstacle's s-interval is also
//! bounded by that obstacle's nearest lateral distance, and every knot by
//! the lateral threshold. The fitted tube maximises the free space in the
//! least-squares sense, minimise 1/2 sum (gamma_j - cap)^2 + lambda/2 sum
//! (gamma_{j+1} - gamma_j)^2 subject to gamma_j <= bound_j (the supplement's
//! first-difference R as regulariser), solved exactly by `tube_qp`. The
//! soft tubes are not fitted: they are the hard tubes moved
//! `soft_clearance` inwards (see `Maneuver::tubes`).

use crate::config::{Params, L2C_MAX_TUBE_KNOTS};
use crate::maneuver::{
    Maneuver, ManeuverScratch, L2C_SOURCE_NONE, L2C_TUBE_LEFT_HARD, L2C_TUBE_RIGHT_HARD,
};
use crate::tube_qp::{solve_tube_unreported, BoundSide, TubeStatus};
use crate::Real;

/// Index of the knot interval [s_j, s_{j+1}] containing s, clamped to the grid.
fn interval(s: Real, spacing: Real, knots: usize) -> usize {
    let pos = s / spacing;
    let last = knots.saturating_sub(2);
    if !(pos >= 0.0) {
        0
    } else {
        // (Saturating, through u32: cheaper than to a 64-bit usize.)
        (pos as u32 as usize).min(last)
    }
}

/// Bounds the two knots around s by d (no source bookkeeping).
pub fn bound_window(
    bound: &mut [Real; L2C_MAX_TUBE_KNOTS],
    s: Real,
    d: Real,
    spacing: Real,
    knots: usize,
) {
    let j = interval(s, spacing, knots);
    for b in bound.iter_mut().skip(j).take(2) {
        if d < *b {
            *b = d;
        }
    }
}

/// Bounds the two knots around s by d and records the source where it tightens.
pub fn bound_window_sourced(
    bound: &mut [Real; L2C_MAX_TUBE_KNOTS],
    source: &mut [u16; L2C_MAX_TUBE_KNOTS],
    s: Real,
    d: Real,
    spacing: Real,
    knots: usize,
    src: u16,
) {
    let j = interval(s, spacing, knots);
    for (b, o) in bound.iter_mut().zip(source.iter_mut()).skip(j).take(2) {
        if d < *b {
            *b = d;
            *o = src;
        }
    }
}

/// Bounds every knot with s_j in [s_min, s_max] by d.
#[allow(clippy::too_many_arguments)]
pub fn bound_range(
    bound: &mut [Real; L2C_MAX_TUBE_KNOTS],
    source: &mut [u16; L2C_MAX_TUBE_KNOTS],
    s_min: Real,
    s_max: Real,
    d: Real,
    spacing: Real,
    knots: usize,
    src: u16,
) {
    let first = libm::ceil(s_min / spacing).max(0.0) as usize;
    for (j, (b, o)) in bound
        .iter_mut()
        .zip(source.iter_mut())
        .enumerate()
        .take(knots)
        .skip(first)
    {
        if j as Real * spacing > s_max {
            break;
        }
        if d < *b {
            *b = d;
            *o = src;
        }
    }
}

/// Sets the parts of the tube QP that are the same for every tube of one
/// extraction: unit weights, the cap as target, the smoothing, the knots.
pub fn prepare_problem(params: &Params, knots: usize, scratch: &mut ManeuverScratch) {
    let problem = &mut scratch.problem;
    problem.n = knots as u32;
    problem.smoothing = params.maneuver.tube_smoothing;
    problem.weight = [1.0; L2C_MAX_TUBE_KNOTS];
    problem.target = [params.maneuver.lateral_threshold; L2C_MAX_TUBE_KNOTS];
}

/// Fits the four tubes of step k from the per-knot distance bounds in
/// `out.tube_bound[k]` (side 0 left, side 1 right, both as distances >= 0)
/// into `out.tubes[k]`, and stores the right bounds signed (<= 0) as
/// documented; or sets everything to +-INFINITY when nothing constrains
/// laterally. A side whose bounds equal the previous step's bit for bit
/// (the QP data are the same for every step) takes the previous step's tube:
/// the same problem's exact minimiser.
pub fn fit_step_tubes(
    params: &Params,
    constrained: bool,
    knots: usize,
    k: usize,
    scratch: &mut ManeuverScratch,
    out: &mut Maneuver,
) {
    let mp = &params.maneuver;
    if out.tubes.get(k).is_none() || out.tube_source.get(k).is_none() {
        return;
    }
    if !constrained {
        let (tubes, sources) = match (out.tubes.get_mut(k), out.tube_source.get_mut(k)) {
            (Some(t), Some(s)) => (t, s),
            _ => return,
        };
        tubes[L2C_TUBE_LEFT_HARD] = [Real::INFINITY; L2C_MAX_TUBE_KNOTS];
        tubes[L2C_TUBE_RIGHT_HARD] = [Real::NEG_INFINITY; L2C_MAX_TUBE_KNOTS];
        *sources = [[L2C_SOURCE_NONE as u16; L2C_MAX_TUBE_KNOTS]; 2];
        if let Some(b) = out.tube_bound.get_mut(k) {
            b[0] = [Real::INFINITY; L2C_MAX_TUBE_KNOTS];
            b[1] = [Real::NEG_INFINITY; L2C_MAX_TUBE_KNOTS];
        }
        return;
    }
    let cap = mp.lateral_threshold;
    // The hard tubes are fitted; the soft tubes follow from them (see
    // `Maneuver::tubes`).
    let jobs = [
        (L2C_TUBE_LEFT_HARD, 0usize, 1.0),
        (L2C_TUBE_RIGHT_HARD, 1, -1.0),
    ];
    for (tube, side, sign) in jobs {
        let bounds = match out.tube_bound.get(k).and_then(|b| b.get(side)) {
            Some(b) => b,
            None => continue,
        };
        let (previous, problem) = match scratch.previous_bound.get_mut(side) {
            Some(p) => (p, &mut scratch.problem),
            None => continue,
        };
        let same = k > 0
            && bounds
                .iter()
                .zip(previous.iter())
                .take(knots)
                .all(|(a, b)| a.to_bits() == b.to_bits());
        if same {
            out.stats.reused_tubes += 1;
            if let Some([before, now]) = out.tubes.get_mut(k - 1..=k) {
                if let (Some(b), Some(n)) = (before.get(tube), now.get_mut(tube)) {
                    *n = *b;
                }
            }
        } else if bounds.iter().take(knots).all(|&b| b >= cap) {
            // Nothing below the cap: the minimiser is gamma = cap at every
            // knot (zero fit and smoothing terms), no QP needed.
            *previous = *bounds;
            if let Some(row) = out.tubes.get_mut(k).and_then(|t| t.get_mut(tube)) {
                for (j, v) in row.iter_mut().enumerate() {
                    *v = if j < knots { sign * cap } else { 0.0 };
                }
            }
        } else {
            *previous = *bounds;
            // Weights and targets are the same for every tube of the cycle:
            // `extract_maneuver` sets them once (see `prepare_problem`).
            problem.bound = *bounds;
            // Right tubes are fitted as distances to the right (upper bounds
            // on -n), so both sides share one formulation.
            //
            // Initial working set: every knot bounded below the target. Every
            // target is the cap and every weight 1, so the unconstrained
            // minimiser is gamma = cap exactly (see `tube_qp`, "Linear
            // solves"), and a cold start's first fixing step holds exactly
            // these knots: starting from them skips that first solve and
            // takes the same path from there, bit for bit (phase 2 then
            // releases what the optimum leaves free). The step before's
            // working set is no better a start: obstacles move by metres
            // per step, and on the reference problem it takes 3 solves
            // per QP like a cold start, against 2 from this set.
            let warm = match scratch.warm.get_mut(tube) {
                Some(w) => w,
                None => continue,
            };
            for (w, &b) in warm.iter_mut().zip(bounds.iter()) {
                *w = u8::from(b < cap);
            }
            for w in warm.iter_mut().skip(knots) {
                *w = 0;
            }
            let status = solve_tube_unreported(
                problem,
                BoundSide::Upper,
                Some(&*warm),
                mp.tube_qp_max_iterations,
                &mut scratch.solution,
            );
            out.stats.tube_qp_iterations += scratch.solution.iterations;
            if status != TubeStatus::Solved {
                out.stats.tube_qp_failures += 1;
            }
            if let Some(row) = out.tubes.get_mut(k).and_then(|t| t.get_mut(tube)) {
                for (v, &g) in row
                    .iter_mut()
                    .zip(scratch.solution.gamma.iter())
                    .take(knots)
                {
                    *v = sign * g;
                }
                for v in row.iter_mut().skip(knots) {
                    *v = 0.0;
                }
            }
        }
    }
    // The right bounds as documented: signed (negative to the right).
    if let Some(b) = out.tube_bound.get_mut(k) {
        for d in b[1].iter_mut() {
            *d = -*d;
        }
    }
}
