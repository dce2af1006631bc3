//! Baseline fitting (Sec. III-A): progress by Eq. 1, control points by the
//! regularised least squares of Eq. 2-3 with the second-order R of the
//! supplement, solved by a banded orthogonal (Givens QR) factorisation.

use crate::config::{
    coordinate_in_range, Params, L2C_MAX_ABS_TIME, L2C_MAX_BEHIND_POINTS,
    L2C_MAX_CONNECTION_POINTS, L2C_MAX_CONTROL_POINTS, L2C_MAX_END_EXTENSION_POINTS,
    L2C_MAX_FIT_POINTS, L2C_MAX_WAYPOINTS,
};
use crate::sketch::Sketch;
use crate::spline::anchor::{
    end_extension, hermite, locate_ego, sketch_ends_in_stop, EgoConnection, FitAnchor,
};
use crate::spline::banded::BandedQr;
use crate::spline::basis::eval_values;
use crate::spline::{Baseline, ExtensionDirection, P_MIN};
use crate::spline::{L2C_EGO_CONNECTED, L2C_EGO_NOT_GIVEN, L2C_EGO_ON_SKETCH};
use crate::status::Status;
use crate::Real;

/// Smallest accepted ratio of the triangular factor's smallest to largest
/// diagonal entry: below it the fit reports `ErrNumerical` (for every
/// accepted `c_reg` the stacked matrix is far from this, see
/// `config::L2C_MIN_C_REG`).
const QR_RANK_TOLERANCE: Real = 1e-13;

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
        if h.abs() > L2C_MAX_ABS_TIME {
            // A heading of a million radians is a unit error, not an angle.
            return Status::ErrOutOfRange;
        }
    }
    if points.iter().any(|w| {
        !coordinate_in_range(w.x)
            || !coordinate_in_range(w.y)
            || (timed && !(w.t.abs() <= L2C_MAX_ABS_TIME))
    }) {
        return Status::ErrOutOfRange;
    }
    if timed
        && points
            .iter()
            .zip(points.iter().skip(1))
            .any(|(a, b)| !(b.t > a.t))
    {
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
/// without it the first segment does. The baseline covers the sketch and
/// `extension_behind` metres behind its first waypoint, nothing more: for
/// planning from an ego state use [`fit_baseline_anchored`].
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
    let mut merged = [[0.0; 2]; L2C_MAX_WAYPOINTS];
    let (count, merged_count) =
        merge_waypoints(sketch, params.baseline.merge_distance, &mut merged);
    let poly = merged.get(..count).unwrap_or(&[]);
    out.valid = 0;
    let status = fit_validated(out, params, sketch, (poly, merged_count), ego_heading, None);
    if status.is_success() {
        out.valid = 1;
    }
    status
}

/// Fits the baseline a plan from `anchor` (the ego) runs on (DESIGN.md,
/// "Conventions"): the sketch, connected back to the ego and past its rear
/// bumper wherever the sketch starts, and continued beyond the last
/// waypoint along the end tangent (`spline::anchor::end_extension`).
///
/// Returns `ErrSketchNotConnected`, with `out` untouched, when the sketch
/// cannot be connected to the ego (it starts behind the ego and never
/// passes within the lateral threshold of it, starts far beside it, or
/// leaves its first waypoint backwards); the other statuses as
/// [`fit_baseline`]. `report.ego_p` is the ego's progress.
pub fn fit_baseline_anchored(
    out: &mut Baseline,
    params: &Params,
    sketch: &Sketch,
    anchor: &FitAnchor,
) -> Status {
    let st = params.validate();
    if st != Status::Ok {
        return st;
    }
    let st = validate_sketch(sketch, Some(anchor.heading));
    if st != Status::Ok {
        return st;
    }
    let reals = [anchor.x, anchor.y, anchor.speed, anchor.speed_limit];
    if reals.iter().any(|v| !v.is_finite()) {
        return Status::ErrNonFinite;
    }
    if !coordinate_in_range(anchor.x)
        || !coordinate_in_range(anchor.y)
        || !(0.0..=100.0).contains(&anchor.speed)
        || !(0.0..=100.0).contains(&anchor.speed_limit)
    {
        return Status::ErrOutOfRange;
    }
    let mut merged = [[0.0; 2]; L2C_MAX_WAYPOINTS];
    let (count, merged_count) =
        merge_waypoints(sketch, params.baseline.merge_distance, &mut merged);
    let poly = merged.get(..count).unwrap_or(&[]);
    let connection = locate_ego(poly, anchor, params.maneuver.lateral_threshold);
    if connection == EgoConnection::NotConnected {
        return Status::ErrSketchNotConnected;
    }
    out.valid = 0;
    let status = fit_validated(
        out,
        params,
        sketch,
        (poly, merged_count),
        Some(anchor.heading),
        Some((anchor, connection)),
    );
    if status.is_success() {
        out.valid = 1;
    }
    status
}

/// The sketch's waypoints with consecutive near-duplicates (closer than
/// `merge_distance`) merged into `out`: (count, number merged).
fn merge_waypoints(
    sketch: &Sketch,
    merge_distance: Real,
    out: &mut [[Real; 2]; L2C_MAX_WAYPOINTS],
) -> (usize, u32) {
    let mut count = 0usize;
    let mut merged = 0u32;
    let mut last: Option<[Real; 2]> = None;
    for w in sketch.valid_points() {
        let is_new = match last {
            Some(l) => hypot(w.x - l[0], w.y - l[1]) >= merge_distance,
            None => true,
        };
        if is_new {
            if let Some(slot) = out.get_mut(count) {
                *slot = [w.x, w.y];
                count += 1;
            }
            last = Some([w.x, w.y]);
        } else {
            merged += 1;
        }
    }
    (count, merged)
}

/// Appends a fit point to the scratch arrays (ignored beyond capacity,
/// which the validated sketch size rules out).
fn push_point(scratch: &mut crate::spline::FitScratch, count: &mut usize, x: Real, y: Real) {
    if let (Some(px), Some(py)) = (scratch.x.get_mut(*count), scratch.y.get_mut(*count)) {
        *px = x;
        *py = y;
        *count += 1;
    }
}

/// Number of points (>= 1, <= `cap`) that split `length` into pieces of at
/// most `spacing` (more spacing when the cap binds).
fn pieces(length: Real, spacing: Real, cap: usize) -> usize {
    (libm::ceil(length / spacing) as usize).clamp(1, cap)
}

/// The fit of a validated sketch whose waypoints `merge_waypoints` merged
/// into `poly` (`merged` of them dropped as near-duplicates).
fn fit_validated(
    out: &mut Baseline,
    params: &Params,
    sketch: &Sketch,
    (poly, merged): (&[[Real; 2]], u32),
    ego_heading: Option<Real>,
    anchor: Option<(&FitAnchor, EgoConnection)>,
) -> Status {
    let bp = &params.baseline;
    let first = match poly.first() {
        Some(w) => *w,
        None => return Status::ErrEmptySketch,
    };
    let last = poly.last().copied().unwrap_or(first);
    let stationary = poly.len() < 2;

    // 1. Direction of the extension (and of a stationary baseline): the ego
    //    heading, else towards the first waypoint that is not merged into the first.
    let (dir_x, dir_y, dir_src) = match (ego_heading, poly.get(1)) {
        (Some(h), _) => (libm::cos(h), libm::sin(h), ExtensionDirection::EgoHeading),
        (None, Some(w)) => {
            let d = hypot(w[0] - first[0], w[1] - first[1]);
            (
                (w[0] - first[0]) / d,
                (w[1] - first[1]) / d,
                ExtensionDirection::FirstSegment,
            )
        }
        (None, None) => (1.0, 0.0, ExtensionDirection::MapXAxis),
    };
    let poly_len: Real = poly
        .windows(2)
        .map(|w| match (w.first(), w.get(1)) {
            (Some(a), Some(b)) => hypot(b[0] - a[0], b[1] - a[1]),
            _ => 0.0,
        })
        .sum();

    // 2. Behind the sketch: either `extension_behind` metres behind the
    //    first waypoint (the ego is on the sketch, or no ego is given), or,
    //    when the sketch starts ahead of the ego, the same length behind the
    //    ego followed by a cubic Hermite connection from the ego (along its
    //    heading) to the first waypoint (along the first segment), m points
    //    at spacing <= dist_max each (farthest first).
    let scratch = &mut out.scratch;
    let mut n_fit = 0usize;
    let ext = bp.extension_behind;
    let ahead = matches!(anchor, Some((_, EgoConnection::Ahead)));
    let (origin_x, origin_y) = match anchor {
        Some((a, EgoConnection::Ahead)) => (a.x, a.y),
        _ => (first[0], first[1]),
    };
    let m = if ext > 0.0 {
        pieces(ext, bp.dist_max, L2C_MAX_BEHIND_POINTS)
    } else {
        0
    };
    for j in 0..m {
        let back = ext * (m - j) as Real / m as Real;
        push_point(
            scratch,
            &mut n_fit,
            origin_x - back * dir_x,
            origin_y - back * dir_y,
        );
    }
    let ego_index = n_fit;
    let mut connection_len = 0.0;
    if let Some((a, EgoConnection::Ahead)) = anchor {
        let chord = hypot(first[0] - a.x, first[1] - a.y);
        let (tx, ty) = match poly.get(1) {
            Some(w) => {
                let d = hypot(w[0] - first[0], w[1] - first[1]);
                ((w[0] - first[0]) / d, (w[1] - first[1]) / d)
            }
            None => ((first[0] - a.x) / chord, (first[1] - a.y) / chord),
        };
        let mc = pieces(chord, bp.dist_max, L2C_MAX_CONNECTION_POINTS);
        for j in 0..mc {
            let u = j as Real / mc as Real;
            let q = hermite(
                [a.x, a.y],
                [chord * dir_x, chord * dir_y],
                first,
                [chord * tx, chord * ty],
                u,
            );
            push_point(scratch, &mut n_fit, q[0], q[1]);
        }
        connection_len = chord;
    }
    let first_index = n_fit;

    // 3. The sketch, with consecutive near-duplicates merged.
    for w in poly {
        push_point(scratch, &mut n_fit, w[0], w[1]);
    }
    let mut end_extension_len = 0.0;
    if stationary {
        // A straight stub ahead of the single point, so that the baseline has
        // a valid domain; the planner stops on it.
        push_point(
            scratch,
            &mut n_fit,
            first[0] + 2.0 * bp.dist_max * dir_x,
            first[1] + 2.0 * bp.dist_max * dir_y,
        );
    } else if let Some((a, conn)) = anchor {
        // 3b. Beyond the last waypoint, along the last segment.
        let ahead_of_ego = match conn {
            EgoConnection::OnSketch { progress } => poly_len - progress,
            _ => connection_len + poly_len,
        };
        let stops = sketch_ends_in_stop(sketch, bp.stop_at_path_end == 1);
        let len = end_extension(params, a, ahead_of_ego, stops);
        let before = poly.len().checked_sub(2).and_then(|i| poly.get(i));
        if let Some(b) = before {
            let d = hypot(last[0] - b[0], last[1] - b[1]);
            let (ex, ey) = ((last[0] - b[0]) / d, (last[1] - b[1]) / d);
            let me = pieces(len, bp.dist_max, L2C_MAX_END_EXTENSION_POINTS);
            for j in 1..=me {
                let f = len * j as Real / me as Real;
                push_point(scratch, &mut n_fit, last[0] + f * ex, last[1] + f * ey);
            }
            end_extension_len = len;
        }
    }
    let n_fit = n_fit.min(L2C_MAX_FIT_POINTS);
    let (fx, fy, sp) = match (
        scratch.x.get(..n_fit),
        scratch.y.get(..n_fit),
        scratch.p.get_mut(..n_fit),
    ) {
        (Some(x), Some(y), Some(p)) => (x, y, p),
        _ => return Status::ErrNumerical,
    };

    // 4. Eq. 1: cumulative distance / dist_max, shifted to start at p = 1.5.
    let mut total = 0.0;
    let mut prev = (
        fx.first().copied().unwrap_or(0.0),
        fy.first().copied().unwrap_or(0.0),
    );
    for ((p, &x), &y) in sp.iter_mut().zip(fx).zip(fy) {
        total += hypot(x - prev.0, y - prev.1);
        *p = total;
        prev = (x, y);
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
    for v in sp.iter_mut() {
        let p = P_MIN + *v / dist;
        *v = if p > p_max { p_max } else { p };
    }

    // 5. The stacked least squares |[B; c_reg R] C - [W; 0]|^2 by banded
    //    Givens QR (`spline::banded`): the rows are added in nondecreasing
    //    order of their first column (the fit points' progress is
    //    nondecreasing; R row r starts at column r). The fit runs in
    //    coordinates relative to the first waypoint, so its rounding scales
    //    with the sketch's extent, not with the map frame's (UTM
    //    coordinates are ~1e6 m).
    let (ox, oy) = (first[0], first[1]);
    let mut rhs_x = [0.0; L2C_MAX_CONTROL_POINTS];
    let mut rhs_y = [0.0; L2C_MAX_CONTROL_POINTS];
    let c = bp.c_reg;
    let reg_row = [-c, 2.0 * c, -c, 0.0, 0.0];
    let reg_rows = n_ctrl.saturating_sub(2);
    let mut qr = BandedQr::new(&mut scratch.band, &mut rhs_x, &mut rhs_y, n_ctrl);
    let mut next_reg = 0usize;
    for ((&p, &x), &y) in sp.iter().zip(fx).zip(fy) {
        let (first_ctrl, b) = eval_values(p, n_ctrl);
        while next_reg < reg_rows && next_reg <= first_ctrl {
            qr.add_row(next_reg, reg_row, 0.0, 0.0);
            next_reg += 1;
        }
        qr.add_row(first_ctrl, b, x - ox, y - oy);
    }
    while next_reg < reg_rows {
        qr.add_row(next_reg, reg_row, 0.0, 0.0);
        next_reg += 1;
    }
    if !qr.solve(QR_RANK_TOLERANCE) {
        return Status::ErrNumerical;
    }
    let (cx, cy) = match (rhs_x.get(..n_ctrl), rhs_y.get(..n_ctrl)) {
        (Some(x), Some(y)) => (x, y),
        _ => return Status::ErrNumerical,
    };
    if cx.iter().chain(cy.iter()).any(|v| !v.is_finite()) {
        return Status::ErrNumerical;
    }

    // 6. Store the spline and its precomputed tables.
    out.n_ctrl = n_ctrl as u32;
    // Every entry written: the solution, then zeros past N.
    for (i, dst) in out.ctrl_x.iter_mut().enumerate() {
        *dst = cx.get(i).map_or(0.0, |&v| v + ox);
    }
    for (i, dst) in out.ctrl_y.iter_mut().enumerate() {
        *dst = cy.get(i).map_or(0.0, |&v| v + oy);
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
    let scratch = &out.scratch;
    for ((&p, &x), &y) in scratch.p.iter().zip(&scratch.x).zip(&scratch.y).take(n_fit) {
        let (ex, ey) = out.position(p);
        let r = hypot(ex - x, ey - y);
        max_res = max_res.max(r);
        sum_sq += r * r;
    }
    let first_p = scratch.p.get(first_index).copied().unwrap_or(P_MIN);
    let (ego_p, ego_connection) = match anchor {
        None => (first_p, L2C_EGO_NOT_GIVEN),
        Some((_, EgoConnection::OnSketch { progress })) => {
            let p = first_p + progress / dist;
            (if p > p_max { p_max } else { p }, L2C_EGO_ON_SKETCH)
        }
        Some(_) => (
            scratch.p.get(ego_index).copied().unwrap_or(P_MIN),
            L2C_EGO_CONNECTED,
        ),
    };
    debug_assert!(ahead == (ego_connection == L2C_EGO_CONNECTED));
    out.report = crate::spline::FitReport {
        effective_dist_max: dist,
        stretched,
        merged_waypoints: merged,
        extension_points: m as u32,
        fit_points: n_fit as u32,
        extension_direction: dir_src as u32,
        ego_connection,
        first_waypoint_p: first_p,
        first_waypoint_s: out.s_of_p(first_p),
        max_residual: max_res,
        rms_residual: libm::sqrt(sum_sq / n_fit.max(1) as Real),
        ego_p,
        ego_s: out.s_of_p(ego_p),
        connection_points: (first_index - ego_index) as u32,
        reserved: 0,
        end_extension: end_extension_len,
    };
    if stationary {
        Status::StationarySketch
    } else {
        Status::Ok
    }
}
