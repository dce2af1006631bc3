//! Tracking references (Sec. III-D): each waypoint projected onto the
//! baseline gives s_ref(t_k); resampled to the time grid, with v_ref and
//! a_ref by finite differences. None when the sketch is a path.

use crate::config::L2C_TIME_POINTS;
use crate::spline::Baseline;
use crate::Real;

/// Fills `s_ref`, `v_ref`, `a_ref` on the grid t_k = k dt and returns true,
/// or returns false (leaving them zero) when the sketch has no timestamps.
///
/// Waypoints are projected in sketch order, each warm-started from the
/// previous one, so that a self-crossing sketch keeps its order. Between
/// waypoint times s_ref is linear in t. Before the first waypoint's time
/// t_0 > 0 it runs from the ego: the cubic Hermite in t from (0, s_ego,
/// v_ego) to (t_0, s_0, v_0), v_0 the first segment's speed, never
/// backwards (an ML planner's sketch starts at t = 0.5 s, metres ahead of
/// the ego). After the last waypoint it continues at the last segment's
/// speed (never backwards), clamped to the baseline's end. v_ref uses
/// central differences (one-sided at the ends), a_ref the same on v_ref.
///
/// `ego`: the ego's (arc length s [m], speed [m/s]) at t = 0.
pub fn tracking_references(
    baseline: &Baseline,
    ego: (Real, Real),
    dt: Real,
    s_ref: &mut [Real; L2C_TIME_POINTS],
    v_ref: &mut [Real; L2C_TIME_POINTS],
    a_ref: &mut [Real; L2C_TIME_POINTS],
) -> bool {
    *s_ref = [0.0; L2C_TIME_POINTS];
    *v_ref = [0.0; L2C_TIME_POINTS];
    *a_ref = [0.0; L2C_TIME_POINTS];
    let sketch = &baseline.sketch;
    if sketch.has_timestamps != 1 {
        return false;
    }
    let pts = sketch.valid_points();
    let mut wp_s = [0.0; crate::config::L2C_MAX_WAYPOINTS];
    let iterations = baseline.projection_iterations.max(1);
    // Each waypoint starts from the previous one moved along the tangent
    // (`project_near`): waypoints metres apart (16 at 2 Hz at speed) are
    // reached in one linear step, which the limited circle steps of a
    // plain `refine` would not do.
    let mut from: Option<(Real, Real, Real)> = None;
    for (dst, w) in wp_s.iter_mut().zip(pts) {
        let f = match from {
            Some(prev) => baseline.project_near(w.x, w.y, prev, iterations),
            None => baseline.refine(w.x, w.y, baseline.report.first_waypoint_p, iterations),
        };
        from = Some((w.x, w.y, f.p));
        *dst = f.s;
    }
    let n = pts.len().min(wp_s.len());
    if n == 0 {
        return false;
    }
    let (first_t, first_s) = match (pts.first(), wp_s.first()) {
        (Some(w), Some(&s)) => (w.t, s),
        _ => return false,
    };
    let (last_t, last_s) = match (pts.get(n - 1), wp_s.get(n - 1)) {
        (Some(w), Some(&s)) => (w.t, s),
        _ => return false,
    };
    // Speed of the last segment, for extrapolation (zero for a single waypoint).
    let tail_speed = if n >= 2 {
        match (pts.get(n - 2), wp_s.get(n - 2)) {
            (Some(w), Some(&s)) if last_t > w.t => ((last_s - s) / (last_t - w.t)).max(0.0),
            _ => 0.0,
        }
    } else {
        0.0
    };
    // Speed of the first segment (for the approach from the ego).
    let head_speed = match (pts.get(1), wp_s.get(1)) {
        (Some(w), Some(&s)) if n >= 2 && w.t > first_t => {
            ((s - first_s) / (w.t - first_t)).max(0.0)
        }
        _ => tail_speed,
    };
    let (ego_s, ego_v) = ego;
    let mut seg = 0usize;
    let mut previous = Real::NEG_INFINITY;
    for (k, out) in s_ref.iter_mut().enumerate() {
        let t = k as Real * dt;
        let s = if t <= first_t && first_t > 0.0 {
            // Hermite basis on u = t / t_0, tangents scaled by t_0.
            let u = t / first_t;
            let (u2, u3) = (u * u, u * u * u);
            let h = (2.0 * u3 - 3.0 * u2 + 1.0) * ego_s
                + (u3 - 2.0 * u2 + u) * first_t * ego_v
                + (-2.0 * u3 + 3.0 * u2) * first_s
                + (u3 - u2) * first_t * head_speed;
            h.max(previous)
        } else if t <= first_t {
            first_s
        } else if t >= last_t {
            last_s + tail_speed * (t - last_t)
        } else {
            // Advance to the segment [t_seg, t_seg+1] containing t.
            while seg + 2 < n && pts.get(seg + 1).is_some_and(|w| w.t < t) {
                seg += 1;
            }
            match (
                pts.get(seg),
                pts.get(seg + 1),
                wp_s.get(seg),
                wp_s.get(seg + 1),
            ) {
                (Some(a), Some(b), Some(&sa), Some(&sb)) if b.t > a.t => {
                    sa + (sb - sa) * (t - a.t) / (b.t - a.t)
                }
                _ => last_s,
            }
        };
        previous = s;
        // Manual clamp: f64::clamp asserts its bounds are ordered.
        *out = if !(s >= 0.0) {
            0.0
        } else if s > baseline.length {
            baseline.length
        } else {
            s
        };
    }
    differentiate(s_ref, dt, v_ref);
    differentiate(v_ref, dt, a_ref);
    true
}

/// Central differences inside, one-sided at both ends.
fn differentiate(f: &[Real; L2C_TIME_POINTS], dt: Real, out: &mut [Real; L2C_TIME_POINTS]) {
    let n = L2C_TIME_POINTS;
    for k in 0..n {
        let (lo, hi) = (k.saturating_sub(1), (k + 1).min(n - 1));
        out[k] = (f[hi] - f[lo]) / ((hi - lo) as Real * dt);
    }
}
