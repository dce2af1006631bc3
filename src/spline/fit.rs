//! Baseline fitting (Sec. III-A): progress by Eq. 1, control points by the
//! regularised least squares of Eq. 2-3 with the second-order R of the
//! supplement, solved through the banded normal equations.

use crate::config::{
    Params, L2C_MAX_CONTROL_POINTS, L2C_MAX_EXTENSION_POINTS, L2C_MAX_FIT_POINTS, L2C_MAX_WAYPOINTS,
};
use crate::sketch::Sketch;
use crate::spline::banded::{cholesky_in_place, solve_in_place};
use crate::spline::basis::{eval_values, ACTIVE};
use crate::spline::{Baseline, ExtensionDirection, P_MIN};
use crate::status::Status;
use crate::Real;

/// Rows of the second-order regularisation matrix R (supplement): each row
/// is (-1, 2, -1) on three consecutive control points.
const SECOND_DIFFERENCE: [Real; 3] = [-1.0, 2.0, -1.0];

/// Checks the sketch and the optional ego heading without writing anything.
pub fn validate_sketch(sketch: &Sketch, ego_heading: Option<Real>) -> Status {
    let count = sketch.count as usize;
    if count == 0 {
        return Status::ErrEmptySketch;
    }
    if count > L2C_MAX_WAYPOINTS {
        return Status::ErrTooManyWaypoints;
    }
    if sketch.has_timestamps > 1 {
        return Status::ErrInvalidArgument;
    }
    let timed = sketch.has_timestamps == 1;
    let points = sketch.valid_points();
    if points
        .iter()
        .any(|w| !w.x.is_finite() || !w.y.is_finite() || (timed && !w.t.is_finite()))
    {
        return Status::ErrNonFinite;
    }
    if let Some(h) = ego_heading {
        if !h.is_finite() {
            return Status::ErrNonFinite;
        }
    }
    if timed && points.windows(2).any(|w| !(w[1].t > w[0].t)) {
        return Status::ErrUnsortedTimestamps;
    }
    Status::Ok
}

fn hypot(dx: Real, dy: Real) -> Real {
    libm::sqrt(dx * dx + dy * dy)
}

/// Fits `out` to the sketch. On an input error (returned before anything is
/// written) `out` is untouched; on `ErrNumerical` it is marked invalid.
///
/// `ego_heading` [rad] orients the extension behind the first waypoint;
/// without it the first segment does.
pub fn fit_baseline(
    out: &mut Baseline,
    params: &Params,
    sketch: &Sketch,
    ego_heading: Option<Real>,
) -> Status {
    let st = params.validate();
    if st != Status::Ok {
        return st;
    }
    let st = validate_sketch(sketch, ego_heading);
    if st != Status::Ok {
        return st;
    }
    out.valid = 0;
    let status = fit_validated(out, params, sketch, ego_heading);
    if status.is_success() {
        out.valid = 1;
    }
    status
}

fn fit_validated(
    out: &mut Baseline,
    params: &Params,
    sketch: &Sketch,
    ego_heading: Option<Real>,
) -> Status {
    let bp = &params.baseline;
    let points = sketch.valid_points();
    let first = match points.first() {
        Some(w) => *w,
        None => return Status::ErrEmptySketch,
    };

    // 1. Merge consecutive near-duplicates; the distinct points go after the
    //    extension slots of the scratch arrays.
    let sx = &mut out.scratch.x;
    let sy = &mut out.scratch.y;
    let base = L2C_MAX_EXTENSION_POINTS;
    let mut distinct = 0usize;
    let mut merged = 0u32;
    for w in points {
        if distinct > 0 {
            let (lx, ly) = (sx[base + distinct - 1], sy[base + distinct - 1]);
            if hypot(w.x - lx, w.y - ly) < bp.merge_distance {
                merged += 1;
                continue;
            }
        }
        if base + distinct < L2C_MAX_FIT_POINTS {
            sx[base + distinct] = w.x;
            sy[base + distinct] = w.y;
            distinct += 1;
        }
    }

    // 2. Direction of the extension (and of a stationary baseline).
    let stationary = distinct < 2;
    let (dir_x, dir_y, dir_src) = match ego_heading {
        Some(h) => (libm::cos(h), libm::sin(h), ExtensionDirection::EgoHeading),
        None if !stationary => {
            let dx = sx[base + 1] - sx[base];
            let dy = sy[base + 1] - sy[base];
            let d = hypot(dx, dy);
            (dx / d, dy / d, ExtensionDirection::FirstSegment)
        }
        None => (1.0, 0.0, ExtensionDirection::MapXAxis),
    };
    if stationary {
        // A straight stub ahead of the single point, so that the baseline has
        // a valid domain; the planner stops on it.
        sx[base + 1] = first.x + 2.0 * bp.dist_max * dir_x;
        sy[base + 1] = first.y + 2.0 * bp.dist_max * dir_y;
        distinct = 2;
    }

    // 3. Extension behind the first waypoint: m points at spacing ext/m <= dist_max.
    let ext = bp.extension_behind;
    let m = if ext > 0.0 {
        let want = libm::ceil(ext / bp.dist_max);
        (want as usize).clamp(1, L2C_MAX_EXTENSION_POINTS)
    } else {
        0
    };
    let start = base - m;
    for j in 0..m {
        // j = 0 is the farthest behind.
        let back = ext * (m - j) as Real / m as Real;
        sx[start + j] = first.x - back * dir_x;
        sy[start + j] = first.y - back * dir_y;
    }
    let n_fit = m + distinct;
    let fx = &sx[start..start + n_fit];
    let fy = &sy[start..start + n_fit];

    // 4. Eq. 1: cumulative distance / dist_max, shifted to start at p = 1.5.
    let mut total = 0.0;
    let sp = &mut out.scratch.p;
    sp[0] = 0.0;
    for k in 1..n_fit {
        total += hypot(fx[k] - fx[k - 1], fy[k] - fy[k - 1]);
        sp[k] = total;
    }
    let max_units = (L2C_MAX_CONTROL_POINTS - 4) as Real;
    let mut dist = bp.dist_max;
    let mut stretched = 0;
    if total / dist > max_units {
        dist = total / max_units;
        stretched = 1;
    }
    let n_ctrl = ((libm::ceil(total / dist) as usize) + 4).clamp(5, L2C_MAX_CONTROL_POINTS);
    let p_max = n_ctrl as Real - 2.5;
    for v in sp.iter_mut().take(n_fit) {
        let p = P_MIN + *v / dist;
        *v = if p > p_max { p_max } else { p };
    }

    // 5. Normal equations (B^T B + c_reg^2 R^T R) C = B^T W, lower band.
    let band = &mut out.scratch.band[..n_ctrl];
    for row in band.iter_mut() {
        *row = [0.0; ACTIVE];
    }
    // The fit runs in coordinates relative to the first waypoint, so its
    // rounding scales with the sketch's extent, not with the map frame's
    // (UTM coordinates are ~1e6 m).
    let (ox, oy) = (first.x, first.y);
    let mut rhs_x = [0.0; L2C_MAX_CONTROL_POINTS];
    let mut rhs_y = [0.0; L2C_MAX_CONTROL_POINTS];
    for k in 0..n_fit {
        let (first_ctrl, b) = eval_values(sp[k], n_ctrl);
        for r in 0..ACTIVE {
            let i = first_ctrl + r;
            rhs_x[i] += b[r] * (fx[k] - ox);
            rhs_y[i] += b[r] * (fy[k] - oy);
            for c in 0..=r {
                band[i][r - c] += b[r] * b[c];
            }
        }
    }
    let c2 = bp.c_reg * bp.c_reg;
    for row in 0..n_ctrl - 2 {
        for a in 0..3 {
            for b in 0..=a {
                band[row + a][a - b] += c2 * SECOND_DIFFERENCE[a] * SECOND_DIFFERENCE[b];
            }
        }
    }
    if !cholesky_in_place(band) {
        return Status::ErrNumerical;
    }
    solve_in_place(band, &mut rhs_x[..n_ctrl]);
    solve_in_place(band, &mut rhs_y[..n_ctrl]);
    if rhs_x[..n_ctrl]
        .iter()
        .chain(rhs_y[..n_ctrl].iter())
        .any(|v| !v.is_finite())
    {
        return Status::ErrNumerical;
    }

    // 6. Store the spline and its precomputed tables.
    out.n_ctrl = n_ctrl as u32;
    out.ctrl_x = [0.0; L2C_MAX_CONTROL_POINTS];
    out.ctrl_y = [0.0; L2C_MAX_CONTROL_POINTS];
    for i in 0..n_ctrl {
        out.ctrl_x[i] = rhs_x[i] + ox;
        out.ctrl_y[i] = rhs_y[i] + oy;
    }
    out.p_min = P_MIN;
    out.p_max = p_max;
    out.sketch = *sketch;
    out.build_segments();
    out.build_arc_table();
    out.build_projection_samples(bp.projection_samples_per_unit);
    out.projection_iterations = bp.projection_iterations;

    let mut max_res: Real = 0.0;
    let mut sum_sq = 0.0;
    for k in 0..n_fit {
        let (x, y) = out.position(out.scratch.p[k]);
        let r = hypot(x - out.scratch.x[start + k], y - out.scratch.y[start + k]);
        max_res = max_res.max(r);
        sum_sq += r * r;
    }
    let first_p = out.scratch.p[m];
    out.report = crate::spline::FitReport {
        effective_dist_max: dist,
        stretched,
        merged_waypoints: merged,
        extension_points: m as u32,
        fit_points: n_fit as u32,
        extension_direction: dir_src as u32,
        first_waypoint_p: first_p,
        first_waypoint_s: out.s_of_p(first_p),
        max_residual: max_res,
        rms_residual: libm::sqrt(sum_sq / n_fit as Real),
    };
    if stationary {
        Status::StationarySketch
    } else {
        Status::Ok
    }
}
