//! SVG plots of one planning cycle ([`Frame`]), two panels side by side:
//!
//! * left, the map frame (paper Fig. 3): a window around the ego fitted to
//!   the trajectory and the sketch; the drivable raster (runs of drivable
//!   cells merged into rectangles, identical consecutive rows merged into
//!   one taller rectangle); the route; the sketch as grey arrowheads; the
//!   baseline (blue); the hard tubes (green) of a few time steps and the
//!   soft tube of the first, mapped back from spline space; the longitudinal
//!   bounds as short segments across the baseline (s_lower yellow, s_upper
//!   red); the actors now (filled) and their predictions (outlines every
//!   second, fading); lab2car's trajectory (crimson polyline, ego outlines
//!   every second); the ego now (purple); a legend and a scale bar.
//! * right, spline space (paper Fig. 2 right): n over s with the hard and
//!   soft tubes of the first step (and the hard tube of the last, dashed)
//!   and the trajectory's (s, n); below it, s over t with s_lower(t),
//!   s_upper(t), s_ref(t) and the trajectory's s(t) with the ego's extent.
//!
//! Numbers are written with 2 decimals; non-finite values (unconstrained
//! bounds, absent tube sides) are skipped, never written.

use crate::frame::{Frame, ManeuverStep};
use crate::geometry::{OrientedBox, Pose};
use crate::report::escape_xml;
use crate::world::{Grid, Scenario, SIM_DT};

/// Canvas width [px].
const WIDTH: f64 = 1500.0;
/// Canvas height [px].
const HEIGHT: f64 = 760.0;
/// Map panel (left, top, width, height) [px].
const MAP_PANEL: (f64, f64, f64, f64) = (10.0, 40.0, 840.0, 710.0);
/// n-s plot area [px].
const NS_PANEL: (f64, f64, f64, f64) = (935.0, 60.0, 545.0, 300.0);
/// s-t plot area [px].
const ST_PANEL: (f64, f64, f64, f64) = (935.0, 430.0, 545.0, 280.0);
/// Colour of the trajectory.
const TRAJ_COLOUR: &str = "#c2185b";

/// The point at arc length `s` (m) and lateral offset `n` (m) (left
/// positive) of a baseline sampled as (s, x, y) with increasing s: the
/// samples are interpolated by a cubic Hermite curve in s whose tangents
/// are 3-point finite differences (second order, also for uneven spacing),
/// and the offset is taken along the unit left normal of that curve at s.
/// `None` when s lies outside the sampled domain, when fewer than 2 samples
/// are given, or when an input is not finite.
pub fn baseline_point(baseline: &[[f64; 3]], s: f64, n: f64) -> Option<[f64; 2]> {
    let len = baseline.len();
    if len < 2 || !s.is_finite() || !n.is_finite() {
        return None;
    }
    let first = baseline[0][0];
    let last = baseline[len - 1][0];
    let eps = 1e-9 * (last - first).abs().max(1.0);
    if !(s >= first - eps && s <= last + eps) {
        return None;
    }
    let i = baseline
        .partition_point(|b| b[0] <= s)
        .saturating_sub(1)
        .min(len - 2);
    let (a, b) = (baseline[i], baseline[i + 1]);
    let h = b[0] - a[0];
    if !(h > 0.0) {
        return None;
    }
    let u = ((s - a[0]) / h).clamp(0.0, 1.0);
    let chord = [(b[1] - a[1]) / h, (b[2] - a[2]) / h];
    let m0 = tangent_at(baseline, i).unwrap_or(chord);
    let m1 = tangent_at(baseline, i + 1).unwrap_or(chord);
    let (u2, u3) = (u * u, u * u * u);
    let h00 = 2.0 * u3 - 3.0 * u2 + 1.0;
    let h10 = u3 - 2.0 * u2 + u;
    let h01 = -2.0 * u3 + 3.0 * u2;
    let h11 = u3 - u2;
    let d00 = 6.0 * u2 - 6.0 * u;
    let d10 = 3.0 * u2 - 4.0 * u + 1.0;
    let d01 = -6.0 * u2 + 6.0 * u;
    let d11 = 3.0 * u2 - 2.0 * u;
    let mut p = [0.0; 2];
    let mut d = [0.0; 2];
    for c in 0..2 {
        p[c] = h00 * a[c + 1] + h10 * h * m0[c] + h01 * b[c + 1] + h11 * h * m1[c];
        d[c] = (d00 * a[c + 1] + d10 * h * m0[c] + d01 * b[c + 1] + d11 * h * m1[c]) / h;
    }
    let mut norm = d[0].hypot(d[1]);
    if !(norm > 1e-12) {
        d = chord;
        norm = d[0].hypot(d[1]);
        if !(norm > 1e-12) {
            return None;
        }
    }
    let (tx, ty) = (d[0] / norm, d[1] / norm);
    let out = [p[0] - n * ty, p[1] + n * tx];
    if out[0].is_finite() && out[1].is_finite() {
        Some(out)
    } else {
        None
    }
}

/// d(x, y)/ds at sample j by the 3-point finite difference through the
/// sample and its neighbours (one-sided at the ends); `None` when fewer
/// than 3 samples or the spacing is degenerate.
fn tangent_at(b: &[[f64; 3]], j: usize) -> Option<[f64; 2]> {
    if b.len() < 3 {
        return None;
    }
    // The three samples used and the sample the derivative is taken at.
    let (k, at) = if j == 0 {
        (0, 0)
    } else if j == b.len() - 1 {
        (j - 2, 2)
    } else {
        (j - 1, 1)
    };
    let (p0, p1, p2) = (b[k], b[k + 1], b[k + 2]);
    let h1 = p1[0] - p0[0];
    let h2 = p2[0] - p1[0];
    if !(h1 > 0.0 && h2 > 0.0) {
        return None;
    }
    let w = match at {
        0 => [
            -(2.0 * h1 + h2) / (h1 * (h1 + h2)),
            (h1 + h2) / (h1 * h2),
            -h1 / (h2 * (h1 + h2)),
        ],
        1 => [
            -h2 / (h1 * (h1 + h2)),
            (h2 - h1) / (h1 * h2),
            h1 / (h2 * (h1 + h2)),
        ],
        _ => [
            h2 / (h1 * (h1 + h2)),
            -(h1 + h2) / (h1 * h2),
            (2.0 * h2 + h1) / (h2 * (h1 + h2)),
        ],
    };
    let t = [
        w[0] * p0[1] + w[1] * p1[1] + w[2] * p2[1],
        w[0] * p0[2] + w[1] * p1[2] + w[2] * p2[2],
    ];
    if t[0].is_finite() && t[1].is_finite() {
        Some(t)
    } else {
        None
    }
}

/// A coordinate with 2 decimals; non-finite values (never meant to reach
/// here) print as 0 and huge ones are clamped, so the output stays valid.
fn num(v: f64) -> String {
    let v = if v.is_finite() {
        v.clamp(-1e6, 1e6)
    } else {
        0.0
    };
    let s = format!("{v:.2}");
    if s == "-0.00" {
        "0.00".to_string()
    } else {
        s
    }
}

/// A `points` attribute value.
fn points_attr(pts: &[(f64, f64)]) -> String {
    let v: Vec<String> = pts
        .iter()
        .map(|(x, y)| format!("{},{}", num(*x), num(*y)))
        .collect();
    v.join(" ")
}

/// Appends one `<polyline>` per run of at least two consecutive `Some`
/// points (a `None` breaks the line); an isolated point becomes a small
/// `<circle>` of the same class.
fn broken_polyline(
    out: &mut String,
    pts: impl IntoIterator<Item = Option<(f64, f64)>>,
    attrs: &str,
) {
    let mut run: Vec<(f64, f64)> = Vec::new();
    let flush = |run: &mut Vec<(f64, f64)>, out: &mut String| {
        if run.len() == 1 {
            out.push_str(&format!(
                "<circle {attrs} cx=\"{}\" cy=\"{}\" r=\"1.5\"/>\n",
                num(run[0].0),
                num(run[0].1)
            ));
        } else if run.len() >= 2 {
            out.push_str(&format!(
                "<polyline {attrs} points=\"{}\"/>\n",
                points_attr(run)
            ));
        }
        run.clear();
    };
    for p in pts {
        match p {
            Some(p) => run.push(p),
            None => flush(&mut run, out),
        }
    }
    flush(&mut run, out);
}

/// The map panel's view: a map-frame window drawn at a uniform scale.
struct MapView {
    /// Window [x0, x1] x [y0, y1] [m].
    x0: f64,
    x1: f64,
    y0: f64,
    y1: f64,
    /// Pixels per metre.
    scale: f64,
    /// Panel left and top [px].
    left: f64,
    top: f64,
}

impl MapView {
    /// The window around the ego: 30 m behind to at least 20 m ahead along
    /// its heading, grown to hold the trajectory, the sketch (points within
    /// 120 m of the ego) and the ego, with an 8 m margin and at least 40 m
    /// across, then widened to the panel's aspect ratio.
    fn fit(frame: &Frame) -> MapView {
        let e = &frame.ego;
        let (ex, ey) = if e.x.is_finite() && e.y.is_finite() {
            (e.x, e.y)
        } else {
            (0.0, 0.0)
        };
        let yaw = if e.yaw.is_finite() { e.yaw } else { 0.0 };
        let (sn, cs) = yaw.sin_cos();
        let mut pts: Vec<[f64; 2]> = vec![
            [ex, ey],
            [ex - 30.0 * cs, ey - 30.0 * sn],
            [ex + 20.0 * cs, ey + 20.0 * sn],
        ];
        let near = |p: [f64; 2]| {
            p[0].is_finite() && p[1].is_finite() && (p[0] - ex).hypot(p[1] - ey) <= 120.0
        };
        pts.extend(
            frame
                .trajectory
                .iter()
                .map(|p| [p.x, p.y])
                .filter(|p| near(*p)),
        );
        pts.extend(
            frame
                .sketch
                .points
                .iter()
                .map(|p| [p[0], p[1]])
                .filter(|p| near(*p)),
        );
        let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
        for p in &pts {
            x0 = x0.min(p[0]);
            x1 = x1.max(p[0]);
            y0 = y0.min(p[1]);
            y1 = y1.max(p[1]);
        }
        let margin = 8.0;
        let (mut x0, mut x1, mut y0, mut y1) = (x0 - margin, x1 + margin, y0 - margin, y1 + margin);
        let grow = |lo: &mut f64, hi: &mut f64, span: f64| {
            if *hi - *lo < span {
                let c = 0.5 * (*lo + *hi);
                *lo = c - 0.5 * span;
                *hi = c + 0.5 * span;
            }
        };
        grow(&mut x0, &mut x1, 40.0);
        grow(&mut y0, &mut y1, 40.0);
        let (_, _, pw, ph) = MAP_PANEL;
        let scale = (pw / (x1 - x0)).min(ph / (y1 - y0));
        grow(&mut x0, &mut x1, pw / scale);
        grow(&mut y0, &mut y1, ph / scale);
        MapView {
            x0,
            x1,
            y0,
            y1,
            scale,
            left: MAP_PANEL.0,
            top: MAP_PANEL.1,
        }
    }

    /// Pixel coordinates of a map point (`None` if not finite).
    fn px(&self, p: [f64; 2]) -> Option<(f64, f64)> {
        if !(p[0].is_finite() && p[1].is_finite()) {
            return None;
        }
        let x = self.left + (p[0] - self.x0) * self.scale;
        let y = self.top + (self.y1 - p[1]) * self.scale;
        Some((x.clamp(-1e5, 1e5), y.clamp(-1e5, 1e5)))
    }

    /// Whether a map point lies in the window grown by `margin` [m].
    fn near(&self, p: [f64; 2], margin: f64) -> bool {
        p[0] >= self.x0 - margin
            && p[0] <= self.x1 + margin
            && p[1] >= self.y0 - margin
            && p[1] <= self.y1 + margin
    }

    /// Appends a map polyline restricted to the parts near the window (a
    /// point is kept when it or a neighbour lies within 10 m of it).
    fn polyline(&self, out: &mut String, pts: &[Option<[f64; 2]>], attrs: &str) {
        let inside: Vec<bool> = pts
            .iter()
            .map(|p| p.is_some_and(|p| self.near(p, 10.0)))
            .collect();
        let kept = pts.iter().enumerate().map(|(i, p)| {
            let keep =
                inside[i] || (i > 0 && inside[i - 1]) || (i + 1 < inside.len() && inside[i + 1]);
            if keep {
                p.and_then(|p| self.px(p))
            } else {
                None
            }
        });
        broken_polyline(out, kept, attrs);
    }

    /// Appends a polygon of map points, `None` if a corner is not finite.
    fn polygon(&self, out: &mut String, corners: &[[f64; 2]], attrs: &str) {
        let pts: Option<Vec<(f64, f64)>> = corners.iter().map(|c| self.px(*c)).collect();
        if let Some(pts) = pts {
            out.push_str(&format!(
                "<polygon {attrs} points=\"{}\"/>\n",
                points_attr(&pts)
            ));
        }
    }
}

/// The drivable cells of the window as rectangles: per row, runs of
/// drivable cells; consecutive rows with the same runs merged.
fn raster(out: &mut String, grid: &Grid, view: &MapView) {
    let r = grid.resolution;
    if !(r > 0.0) || grid.cells.len() < grid.width * grid.height {
        return;
    }
    let index = |v: f64, o: f64, n: usize| ((v - o) / r).floor().clamp(0.0, n as f64) as usize;
    let (i0, i1) = (
        index(view.x0, grid.origin_x, grid.width),
        (index(view.x1, grid.origin_x, grid.width) + 1).min(grid.width),
    );
    let (j0, j1) = (
        index(view.y0, grid.origin_y, grid.height),
        (index(view.y1, grid.origin_y, grid.height) + 1).min(grid.height),
    );
    let mut block: Option<(usize, Vec<(usize, usize)>)> = None;
    let emit = |out: &mut String, j_start: usize, j_end: usize, runs: &[(usize, usize)]| {
        for &(a, b) in runs {
            let x = grid.origin_x + a as f64 * r;
            let y_top = grid.origin_y + j_end as f64 * r;
            if let Some((px, py)) = view.px([x, y_top]) {
                out.push_str(&format!(
                    "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\"/>\n",
                    num(px),
                    num(py),
                    num((b - a) as f64 * r * view.scale),
                    num((j_end - j_start) as f64 * r * view.scale)
                ));
            }
        }
    };
    for j in j0..j1 {
        let row = &grid.cells[j * grid.width..(j + 1) * grid.width];
        let mut runs = Vec::new();
        let mut i = i0;
        while i < i1 {
            if row[i] != 0 {
                let a = i;
                while i < i1 && row[i] != 0 {
                    i += 1;
                }
                runs.push((a, i));
            } else {
                i += 1;
            }
        }
        match &block {
            Some((_, prev)) if *prev == runs => {}
            _ => {
                if let Some((start, prev)) = block.take() {
                    emit(out, start, j, &prev);
                }
                block = Some((j, runs));
            }
        }
    }
    if let Some((start, prev)) = block {
        emit(out, start, j1, &prev);
    }
}

/// The maneuver steps whose tubes and bounds the map shows: the first, the
/// middle and the last (distinct ones).
fn chosen_steps(n: usize) -> Vec<usize> {
    let mut v: Vec<usize> = Vec::new();
    if n > 0 {
        for k in [0, (n - 1) / 2, n - 1] {
            if !v.contains(&k) {
                v.push(k);
            }
        }
    }
    v
}

/// Indices k >= 1 of `times` at which a new whole second starts.
fn every_second(times: &[f64]) -> Vec<usize> {
    let mut v = Vec::new();
    for k in 1..times.len() {
        let (a, b) = (times[k - 1], times[k]);
        if a.is_finite() && b.is_finite() && (b + 1e-6).floor() > (a + 1e-6).floor() {
            v.push(k);
        }
    }
    v
}

/// The time of maneuver step / prediction index k.
fn step_time(frame: &Frame, k: usize) -> f64 {
    frame
        .maneuver
        .get(k)
        .map(|m| m.t)
        .unwrap_or(k as f64 * SIM_DT)
}

/// The grey arrowhead of sketch waypoint k, pointing along the sketch.
fn arrowhead(out: &mut String, view: &MapView, pts: &[[f64; 3]], k: usize, dir: &mut (f64, f64)) {
    let at = |i: usize| view.px([pts[i][0], pts[i][1]]);
    let Some(c) = at(k) else {
        return;
    };
    let forward = if k + 1 < pts.len() { at(k + 1) } else { None };
    let backward = if k > 0 { at(k - 1) } else { None };
    let cand = match (forward, backward) {
        (Some(f), _) if (f.0 - c.0).hypot(f.1 - c.1) > 1e-6 => Some((f.0 - c.0, f.1 - c.1)),
        (_, Some(b)) if (c.0 - b.0).hypot(c.1 - b.1) > 1e-6 => Some((c.0 - b.0, c.1 - b.1)),
        _ => None,
    };
    if let Some((dx, dy)) = cand {
        let l = dx.hypot(dy);
        *dir = (dx / l, dy / l);
    }
    let (ux, uy) = *dir;
    let size = 7.0;
    let tip = (c.0 + 0.6 * size * ux, c.1 + 0.6 * size * uy);
    let bl = (
        c.0 - 0.4 * size * ux - 0.4 * size * uy,
        c.1 - 0.4 * size * uy + 0.4 * size * ux,
    );
    let br = (
        c.0 - 0.4 * size * ux + 0.4 * size * uy,
        c.1 - 0.4 * size * uy - 0.4 * size * ux,
    );
    out.push_str(&format!(
        "<polygon class=\"sketch\" points=\"{}\"/>\n",
        points_attr(&[tip, bl, br])
    ));
}

/// The centre of a box.
fn centre(b: &OrientedBox) -> [f64; 2] {
    b.body_point(0.5 * (b.front - b.rear), 0.0)
}

/// The left (map) panel.
fn map_panel(out: &mut String, frame: &Frame, scenario: &Scenario) {
    let view = MapView::fit(frame);
    let (l, t, w, h) = MAP_PANEL;
    out.push_str(&format!(
        "<clipPath id=\"clip-map\"><rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\"/></clipPath>\n",
        num(l),
        num(t),
        num(w),
        num(h)
    ));
    out.push_str(&format!(
        "<rect class=\"offroad\" x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\"/>\n",
        num(l),
        num(t),
        num(w),
        num(h)
    ));
    out.push_str("<g clip-path=\"url(#clip-map)\">\n<g class=\"drivable\">\n");
    raster(out, &scenario.map, &view);
    out.push_str("</g>\n");

    let route: Vec<Option<[f64; 2]>> = scenario.route.iter().map(|p| Some(*p)).collect();
    view.polyline(out, &route, "class=\"route\"");

    // Tubes and longitudinal bounds of a few steps, mapped back to the map.
    let steps = chosen_steps(frame.maneuver.len());
    let bl = &frame.baseline;
    for (rank, &k) in steps.iter().enumerate() {
        let m = &frame.maneuver[k];
        let opacity = [1.0, 0.6, 0.35][rank.min(2)];
        for side in [1, 2] {
            let pts: Vec<Option<[f64; 2]>> = m
                .tube
                .iter()
                .map(|q| baseline_point(bl, q[0], q[side]))
                .collect();
            view.polyline(
                out,
                &pts,
                &format!("class=\"hard\" stroke-opacity=\"{opacity:.2}\""),
            );
        }
        if rank == 0 {
            for side in [3, 4] {
                let pts: Vec<Option<[f64; 2]>> = m
                    .tube
                    .iter()
                    .map(|q| baseline_point(bl, q[0], q[side]))
                    .collect();
                view.polyline(out, &pts, "class=\"soft\"");
            }
        }
        let half = 0.5 * frame.ego_shape.width + 1.0;
        for (s, class) in [(m.s_lower, "slower"), (m.s_upper, "supper")] {
            if let (Some(a), Some(b)) = (baseline_point(bl, s, -half), baseline_point(bl, s, half))
            {
                broken_polyline(
                    out,
                    [view.px(a), view.px(b)],
                    &format!("class=\"{class}\" stroke-opacity=\"{opacity:.2}\""),
                );
            }
        }
    }
    let base: Vec<Option<[f64; 2]>> = bl.iter().map(|b| Some([b[1], b[2]])).collect();
    view.polyline(out, &base, "class=\"baseline\"");

    // Sketch arrowheads.
    let mut dir = {
        let (s, c) = frame.ego.yaw.sin_cos();
        if s.is_finite() {
            (c, -s)
        } else {
            (1.0, 0.0)
        }
    };
    for k in 0..frame.sketch.points.len() {
        arrowhead(out, &view, &frame.sketch.points, k, &mut dir);
    }

    // Actors: predictions (fading outlines every second, centres joined), then now.
    for actor in &frame.actors {
        let centres: Vec<Option<[f64; 2]>> = actor
            .prediction
            .iter()
            .map(|p| p.as_ref().map(centre))
            .collect();
        view.polyline(out, &centres, "class=\"predline\"");
        let times: Vec<f64> = (0..actor.prediction.len())
            .map(|k| step_time(frame, k))
            .collect();
        let horizon = times.last().copied().unwrap_or(1.0).max(1.0);
        for k in every_second(&times) {
            if let Some(b) = &actor.prediction[k] {
                let o = 0.9 - 0.7 * (times[k] / horizon).clamp(0.0, 1.0);
                view.polygon(
                    out,
                    &b.corners(),
                    &format!("class=\"pred\" stroke-opacity=\"{o:.2}\""),
                );
            }
        }
    }
    for actor in &frame.actors {
        view.polygon(out, &actor.footprint.corners(), "class=\"actor\"");
        if let Some((x, y)) = view.px(centre(&actor.footprint)) {
            out.push_str(&format!(
                "<text class=\"id\" x=\"{}\" y=\"{}\">{}</text>\n",
                num(x),
                num(y - 8.0),
                actor.id
            ));
        }
    }

    // Trajectory with ego outlines every second, then the ego now.
    let traj: Vec<Option<[f64; 2]>> = frame.trajectory.iter().map(|p| Some([p.x, p.y])).collect();
    view.polyline(out, &traj, "class=\"traj\"");
    let times: Vec<f64> = frame.trajectory.iter().map(|p| p.t).collect();
    for k in every_second(&times) {
        let p = &frame.trajectory[k];
        let b = OrientedBox {
            pose: Pose {
                x: p.x,
                y: p.y,
                yaw: p.yaw,
            },
            front: frame.ego_shape.front,
            rear: frame.ego_shape.rear,
            width: frame.ego_shape.width,
        };
        view.polygon(out, &b.corners(), "class=\"trajfp\"");
    }
    view.polygon(
        out,
        &frame.ego_shape.footprint(&frame.ego).corners(),
        "class=\"ego\"",
    );
    out.push_str("</g>\n");
    out.push_str(&format!(
        "<rect class=\"frame\" x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\"/>\n",
        num(l),
        num(t),
        num(w),
        num(h)
    ));
    scale_bar(out, &view);
    map_legend(out);
}

/// A scale bar in the map panel's lower left corner.
fn scale_bar(out: &mut String, view: &MapView) {
    let target = 0.2 * (view.x1 - view.x0);
    let len = [1.0, 2.0, 5.0, 10.0, 20.0, 50.0, 100.0, 200.0, 500.0]
        .into_iter()
        .rfind(|&l| l <= target)
        .unwrap_or(1.0);
    let x = MAP_PANEL.0 + 15.0;
    let y = MAP_PANEL.1 + MAP_PANEL.3 - 15.0;
    let x2 = x + len * view.scale;
    out.push_str(&format!(
        "<polyline class=\"scalebar\" points=\"{},{} {},{} {},{} {},{}\"/>\n",
        num(x),
        num(y - 5.0),
        num(x),
        num(y),
        num(x2),
        num(y),
        num(x2),
        num(y - 5.0)
    ));
    out.push_str(&format!(
        "<text x=\"{}\" y=\"{}\">{len:.0} m</text>\n",
        num(x2 + 5.0),
        num(y)
    ));
}

/// How a legend entry is drawn.
enum Swatch {
    /// A filled square of a class.
    Patch(&'static str),
    /// A line of a class.
    Line(&'static str),
    /// An arrowhead of a class.
    Arrow(&'static str),
}

/// Appends a legend box at (x, y) [px].
fn legend(out: &mut String, x: f64, y: f64, entries: &[(Swatch, &str)]) {
    let w = 200.0;
    let h = 8.0 + 16.0 * entries.len() as f64;
    out.push_str(&format!(
        "<rect class=\"legend\" x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\"/>\n",
        num(x),
        num(y),
        num(w),
        num(h)
    ));
    for (i, (swatch, label)) in entries.iter().enumerate() {
        let cy = y + 12.0 + 16.0 * i as f64;
        let sx = x + 8.0;
        match swatch {
            Swatch::Patch(c) => out.push_str(&format!(
                "<rect class=\"{c}\" x=\"{}\" y=\"{}\" width=\"20\" height=\"10\"/>\n",
                num(sx),
                num(cy - 5.0)
            )),
            Swatch::Line(c) => out.push_str(&format!(
                "<polyline class=\"{c}\" points=\"{},{} {},{}\"/>\n",
                num(sx),
                num(cy),
                num(sx + 20.0),
                num(cy)
            )),
            Swatch::Arrow(c) => out.push_str(&format!(
                "<polygon class=\"{c}-key\" points=\"{},{} {},{} {},{}\"/>\n",
                num(sx + 14.0),
                num(cy),
                num(sx + 6.0),
                num(cy - 4.0),
                num(sx + 6.0),
                num(cy + 4.0)
            )),
        }
        out.push_str(&format!(
            "<text x=\"{}\" y=\"{}\">{}</text>\n",
            num(sx + 28.0),
            num(cy + 4.0),
            escape_xml(label)
        ));
    }
}

/// The map panel's legend.
fn map_legend(out: &mut String) {
    legend(
        out,
        MAP_PANEL.0 + MAP_PANEL.2 - 210.0,
        MAP_PANEL.1 + 10.0,
        &[
            (Swatch::Patch("drivable-key"), "Drivable"),
            (Swatch::Line("route"), "Route"),
            (Swatch::Arrow("sketch"), "Sketch"),
            (Swatch::Line("baseline"), "Baseline"),
            (Swatch::Line("hard"), "Hard tube (first, mid, last)"),
            (Swatch::Line("soft"), "Soft tube (first)"),
            (Swatch::Line("slower"), "s_lower"),
            (Swatch::Line("supper"), "s_upper"),
            (Swatch::Patch("actor"), "Actor now"),
            (Swatch::Line("pred"), "Prediction (1 s)"),
            (Swatch::Line("traj"), "Trajectory (ego every 1 s)"),
            (Swatch::Patch("ego"), "Ego now"),
        ],
    );
}

/// A plot area with data ranges.
struct Plot {
    /// Area (left, top, width, height) [px].
    area: (f64, f64, f64, f64),
    /// Data range along x.
    x: (f64, f64),
    /// Data range along y.
    y: (f64, f64),
}

impl Plot {
    /// Pixel coordinates of a data point, clamped to the area (`None` if
    /// not finite).
    fn px(&self, x: f64, y: f64) -> Option<(f64, f64)> {
        if !(x.is_finite() && y.is_finite()) {
            return None;
        }
        let (l, t, w, h) = self.area;
        let fx = ((x - self.x.0) / (self.x.1 - self.x.0)).clamp(0.0, 1.0);
        let fy = ((y - self.y.0) / (self.y.1 - self.y.0)).clamp(0.0, 1.0);
        Some((l + fx * w, t + h - fy * h))
    }

    /// The frame, grid lines, tick labels and axis labels.
    fn axes(&self, out: &mut String, xlabel: &str, ylabel: &str) {
        let (l, t, w, h) = self.area;
        for v in ticks(self.x.0, self.x.1) {
            if let Some((x, _)) = self.px(v, self.y.0) {
                out.push_str(&format!(
                    "<polyline class=\"grid\" points=\"{},{} {},{}\"/>\n<text class=\"tick\" x=\"{}\" y=\"{}\">{}</text>\n",
                    num(x),
                    num(t),
                    num(x),
                    num(t + h),
                    num(x),
                    num(t + h + 14.0),
                    tick_label(v)
                ));
            }
        }
        for v in ticks(self.y.0, self.y.1) {
            if let Some((_, y)) = self.px(self.x.0, v) {
                out.push_str(&format!(
                    "<polyline class=\"grid\" points=\"{},{} {},{}\"/>\n<text class=\"ytick\" x=\"{}\" y=\"{}\">{}</text>\n",
                    num(l),
                    num(y),
                    num(l + w),
                    num(y),
                    num(l - 5.0),
                    num(y + 4.0),
                    tick_label(v)
                ));
            }
        }
        out.push_str(&format!(
            "<rect class=\"frame\" x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\"/>\n",
            num(l),
            num(t),
            num(w),
            num(h)
        ));
        out.push_str(&format!(
            "<text class=\"tick\" x=\"{}\" y=\"{}\">{}</text>\n",
            num(l + 0.5 * w),
            num(t + h + 30.0),
            escape_xml(xlabel)
        ));
        out.push_str(&format!(
            "<text class=\"tick\" transform=\"translate({},{}) rotate(-90)\">{}</text>\n",
            num(l - 45.0),
            num(t + 0.5 * h),
            escape_xml(ylabel)
        ));
    }
}

/// Tick values: multiples of a 1-2-5 step giving about 6 ticks.
fn ticks(lo: f64, hi: f64) -> Vec<f64> {
    let span = hi - lo;
    if !(span > 0.0) || !span.is_finite() {
        return Vec::new();
    }
    let raw = span / 6.0;
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .map(|f| f * mag)
        .find(|s| *s >= raw)
        .unwrap_or(10.0 * mag);
    let mut v = Vec::new();
    let mut k = (lo / step).ceil();
    while k * step <= hi + 1e-9 * span && v.len() < 50 {
        v.push(k * step);
        k += 1.0;
    }
    v
}

/// A tick label: 2 decimals without trailing zeros ("0.5", "10").
fn tick_label(v: f64) -> String {
    num(v)
        .trim_end_matches('0')
        .trim_end_matches('.')
        .to_string()
}

/// The finite range of some values, padded by `pad` of the span (at least
/// `min_span` across); `None` without a finite value.
fn range(values: impl IntoIterator<Item = f64>, pad: f64, min_span: f64) -> Option<(f64, f64)> {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values {
        if v.is_finite() {
            lo = lo.min(v);
            hi = hi.max(v);
        }
    }
    if !(lo <= hi) {
        return None;
    }
    let p = pad * (hi - lo);
    let (mut lo, mut hi) = (lo - p, hi + p);
    if hi - lo < min_span {
        let c = 0.5 * (lo + hi);
        lo = c - 0.5 * min_span;
        hi = c + 0.5 * min_span;
    }
    Some((lo, hi))
}

/// A message in the middle of an empty plot area.
fn empty_plot(out: &mut String, area: (f64, f64, f64, f64), text: &str) {
    let (l, t, w, h) = area;
    out.push_str(&format!(
        "<rect class=\"frame\" x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\"/>\n<text class=\"tick\" x=\"{}\" y=\"{}\">{}</text>\n",
        num(l),
        num(t),
        num(w),
        num(h),
        num(l + 0.5 * w),
        num(t + 0.5 * h),
        escape_xml(text)
    ));
}

/// The n-s plot: tubes of the first step (hard, soft), the hard tube of the
/// last step (dashed), the baseline (n = 0) and the trajectory.
fn ns_panel(out: &mut String, frame: &Frame) {
    let first = frame.maneuver.first();
    let last = if frame.maneuver.len() > 1 {
        frame.maneuver.last()
    } else {
        None
    };
    let tubes: Vec<&ManeuverStep> = first.into_iter().chain(last).collect();
    let s_vals = tubes
        .iter()
        .flat_map(|m| m.tube.iter().map(|q| q[0]))
        .chain(frame.trajectory.iter().map(|p| p.s));
    let n_vals = tubes
        .iter()
        .flat_map(|m| m.tube.iter().flat_map(|q| q[1..].to_vec()))
        .chain(frame.trajectory.iter().map(|p| p.n))
        .filter(|v| v.is_finite())
        .map(|v| v.clamp(-15.0, 15.0))
        .chain([0.0]);
    let (Some(xr), Some(yr)) = (range(s_vals, 0.02, 1.0), range(n_vals, 0.1, 2.0)) else {
        empty_plot(out, NS_PANEL, "no maneuver");
        return;
    };
    if tubes.is_empty() && frame.trajectory.is_empty() {
        empty_plot(out, NS_PANEL, "no maneuver");
        return;
    }
    let plot = titled_plot(
        out,
        NS_PANEL,
        (xr, yr),
        "Spline space, n over s (first step; last step dashed)",
        ("s [m]", "n [m]"),
    );
    broken_polyline(
        out,
        [plot.px(xr.0, 0.0), plot.px(xr.1, 0.0)],
        "class=\"baseline\"",
    );
    for (rank, m) in tubes.iter().enumerate() {
        let sides: &[usize] = if rank == 0 { &[3, 4, 1, 2] } else { &[1, 2] };
        for &side in sides {
            let class = match (side, rank) {
                (1 | 2, 0) => "hard",
                (1 | 2, _) => "hard dashed",
                _ => "soft",
            };
            broken_polyline(
                out,
                m.tube.iter().map(|q| plot.px(q[0], q[side])),
                &format!("class=\"{class}\""),
            );
        }
    }
    broken_polyline(
        out,
        frame.trajectory.iter().map(|p| plot.px(p.s, p.n)),
        "class=\"traj\"",
    );
    legend(
        out,
        NS_PANEL.0 + NS_PANEL.2 - 205.0,
        NS_PANEL.1 + 5.0,
        &[
            (Swatch::Line("hard"), "Hard tube"),
            (Swatch::Line("soft"), "Soft tube"),
            (Swatch::Line("baseline"), "Baseline"),
            (Swatch::Line("traj"), "Trajectory"),
        ],
    );
}

/// A plot of `ranges` (x, y) in `area`, with its title above and its axes drawn.
fn titled_plot(
    out: &mut String,
    area: (f64, f64, f64, f64),
    ranges: ((f64, f64), (f64, f64)),
    title: &str,
    labels: (&str, &str),
) -> Plot {
    let plot = Plot {
        area,
        x: ranges.0,
        y: ranges.1,
    };
    out.push_str(&format!(
        "<text class=\"ptitle\" x=\"{}\" y=\"{}\">{title}</text>\n",
        num(area.0),
        num(area.1 - 8.0)
    ));
    plot.axes(out, labels.0, labels.1);
    plot
}

/// The s-t plot: s_lower(t), s_upper(t), s_ref(t), and the trajectory's
/// s(t) with the band from its rear to its front bumper.
fn st_panel(out: &mut String, frame: &Frame) {
    let shape = &frame.ego_shape;
    let t_vals = frame
        .maneuver
        .iter()
        .map(|m| m.t)
        .chain(frame.trajectory.iter().map(|p| p.t));
    let s_vals = frame
        .maneuver
        .iter()
        .flat_map(|m| [m.s_lower, m.s_upper, m.s_ref.unwrap_or(f64::NAN)])
        .chain(
            frame
                .trajectory
                .iter()
                .flat_map(|p| [p.s - shape.rear, p.s + shape.front]),
        );
    let (Some(xr), Some(yr)) = (range(t_vals, 0.0, 1.0), range(s_vals, 0.05, 5.0)) else {
        empty_plot(out, ST_PANEL, "no maneuver");
        return;
    };
    let plot = titled_plot(
        out,
        ST_PANEL,
        (xr, yr),
        "Longitudinal bounds, s over t",
        ("t [s]", "s [m]"),
    );
    let traj = &frame.trajectory;
    let band: Option<Vec<(f64, f64)>> = traj
        .iter()
        .map(|p| plot.px(p.t, p.s + shape.front))
        .chain(traj.iter().rev().map(|p| plot.px(p.t, p.s - shape.rear)))
        .collect();
    if let Some(band) = band {
        if band.len() >= 4 {
            out.push_str(&format!(
                "<polygon class=\"band\" points=\"{}\"/>\n",
                points_attr(&band)
            ));
        }
    }
    let m = &frame.maneuver;
    broken_polyline(
        out,
        m.iter().map(|q| plot.px(q.t, q.s_lower)),
        "class=\"slower\"",
    );
    broken_polyline(
        out,
        m.iter().map(|q| plot.px(q.t, q.s_upper)),
        "class=\"supper\"",
    );
    broken_polyline(
        out,
        m.iter().map(|q| q.s_ref.and_then(|s| plot.px(q.t, s))),
        "class=\"sref\"",
    );
    broken_polyline(
        out,
        traj.iter().map(|p| plot.px(p.t, p.s)),
        "class=\"traj\"",
    );
    legend(
        out,
        ST_PANEL.0 + 5.0,
        ST_PANEL.1 + 5.0,
        &[
            (Swatch::Line("supper"), "s_upper (front bumper)"),
            (Swatch::Line("slower"), "s_lower (rear bumper)"),
            (Swatch::Line("sref"), "s_ref"),
            (Swatch::Line("traj"), "Trajectory s (rear axle)"),
            (Swatch::Patch("band"), "Ego rear to front"),
        ],
    );
}

/// The style sheet (classes double as hooks for tests).
fn style() -> String {
    format!(
        "<style>\n\
text{{fill:#222}}\n\
.title{{font-size:16px;font-weight:bold}}\n\
.ptitle{{font-size:13px;font-weight:bold}}\n\
.tick{{text-anchor:middle;font-size:11px}}\n\
.ytick{{text-anchor:end;font-size:11px}}\n\
.id{{text-anchor:middle;font-size:9px}}\n\
.offroad{{fill:#c8c8c8}}\n\
.drivable rect,.drivable-key{{fill:#ffffff;stroke:none}}\n\
.drivable{{shape-rendering:crispEdges}}\n\
.drivable-key{{stroke:#999;stroke-width:0.5}}\n\
.frame{{fill:none;stroke:#444;stroke-width:1}}\n\
.legend{{fill:#ffffff;fill-opacity:0.85;stroke:#888;stroke-width:0.5}}\n\
.grid{{fill:none;stroke:#e0e0e0;stroke-width:0.7}}\n\
.route{{fill:none;stroke:#9e9e9e;stroke-width:1;stroke-dasharray:4 3}}\n\
.baseline{{fill:none;stroke:#1f77b4;stroke-width:2}}\n\
.hard{{fill:none;stroke:#2ca02c;stroke-width:1.6}}\n\
.dashed{{stroke-dasharray:6 4}}\n\
.soft{{fill:none;stroke:#98df8a;stroke-width:1.4}}\n\
.slower{{fill:none;stroke:#e6b800;stroke-width:2.5}}\n\
.supper{{fill:none;stroke:#d62728;stroke-width:2.5}}\n\
.sref{{fill:none;stroke:#1f77b4;stroke-width:1.5;stroke-dasharray:5 3}}\n\
.sketch,.sketch-key{{fill:#757575;stroke:none}}\n\
.actor{{fill:#2e7d32;fill-opacity:0.85;stroke:#1b5e20;stroke-width:1}}\n\
.pred{{fill:none;stroke:#1b5e20;stroke-width:1}}\n\
.predline{{fill:none;stroke:#1b5e20;stroke-width:1;stroke-opacity:0.5}}\n\
.traj{{fill:none;stroke:{TRAJ_COLOUR};stroke-width:2}}\n\
.trajfp{{fill:none;stroke:{TRAJ_COLOUR};stroke-width:1;stroke-opacity:0.7}}\n\
.band{{fill:{TRAJ_COLOUR};fill-opacity:0.15;stroke:none}}\n\
.ego{{fill:#6a1b9a;fill-opacity:0.9;stroke:#4a148c;stroke-width:1}}\n\
.scalebar{{fill:none;stroke:#222;stroke-width:1.5}}\n\
</style>\n"
    )
}

/// The SVG of one planning cycle: a title line (scenario, planner, mode,
/// time, status), the map panel on the left (paper Fig. 3) and the spline
/// space panels on the right (paper Fig. 2 right: n over s; s over t). A
/// standalone document (XML declaration, `xmlns`, `viewBox`), coordinates
/// with 2 decimals, no non-finite number written. `scenario` provides the
/// drivable raster and the route.
///
/// Hooks for checks: every sketch waypoint with a finite position gets one
/// `<polygon class="sketch">`, every actor one `<polygon class="actor">`
/// (its footprint now), the ego one `<polygon class="ego">`.
pub fn frame_svg(frame: &Frame, scenario: &Scenario) -> String {
    let mut out = String::new();
    out.push_str("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    out.push_str(&format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w:.0}\" height=\"{h:.0}\" viewBox=\"0 0 {w:.0} {h:.0}\" font-family=\"sans-serif\" font-size=\"12\">\n",
        w = WIDTH,
        h = HEIGHT
    ));
    let title = format!(
        "{} | {} | {} | t = {} s | {}",
        frame.scenario,
        frame.planner,
        frame.mode,
        num(frame.time),
        frame.status
    );
    out.push_str(&format!("<title>{}</title>\n", escape_xml(&title)));
    out.push_str(&style());
    out.push_str(&format!(
        "<rect x=\"0\" y=\"0\" width=\"{w:.0}\" height=\"{h:.0}\" fill=\"#ffffff\"/>\n",
        w = WIDTH,
        h = HEIGHT
    ));
    out.push_str(&format!(
        "<text class=\"title\" x=\"10\" y=\"26\">{}</text>\n",
        escape_xml(&title)
    ));
    map_panel(&mut out, frame, scenario);
    ns_panel(&mut out, frame);
    st_panel(&mut out, frame);
    out.push_str("</svg>\n");
    out
}
