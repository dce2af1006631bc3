//! Spline space: Cartesian (x, y) <-> (p, s, n) on the baseline (supplement
//! Alg. 1, "Iterative closest point search on spline").
//!
//! The sampled argmin of Alg. 1 (line 4) is exact over the precomputed
//! samples but avoids visiting most of them: samples are grouped in chunks
//! with bounding circles, and only chunks that may hold a sample as close
//! as the best found so far are scanned, so the result (ties to the lowest
//! progress) equals a brute-force scan. Then a fixed number of
//! circle-approximation steps (lines 5-9) refine p.

use crate::config::{L2C_MAX_PROJECTION_SAMPLES, L2C_MAX_SAMPLES_PER_UNIT, L2C_MAX_SPLINE_UNITS};
use crate::spline::segments::{slope, value, value_slope_curve};
use crate::spline::Baseline;
use crate::Real;

/// Projection samples per chunk of the sampled argmin.
pub const L2C_PROJECTION_CHUNK: usize = 16;
/// Maximum number of sample chunks on a baseline.
// Written out (not `div_ceil`) so that cbindgen can translate it to C.
#[allow(clippy::manual_div_ceil)]
pub const L2C_MAX_PROJECTION_CHUNKS: usize =
    (L2C_MAX_PROJECTION_SAMPLES + L2C_PROJECTION_CHUNK - 1) / L2C_PROJECTION_CHUNK;

/// The baseline's position and first two derivatives (with respect to p)
/// at progress p: what one circle step needs (internal).
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct LocalFrame {
    /// Progress p (in the valid domain).
    pub p: Real,
    /// C(p), x.
    pub x: Real,
    /// C(p), y.
    pub y: Real,
    /// C'(p), x.
    pub dx: Real,
    /// C'(p), y.
    pub dy: Real,
    /// C''(p), x.
    pub ddx: Real,
    /// C''(p), y.
    pub ddy: Real,
}

/// Where a projected point fell relative to the valid domain.
#[repr(u32)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DomainFlag {
    /// The closest point lies inside the valid domain.
    Inside = 0,
    /// The point lies behind the start: p was clamped to p_min.
    BeforeStart = 1,
    /// The point lies beyond the end: p was clamped to p_max.
    AfterEnd = 2,
}

/// A point in spline space, as returned by `l2c_spline_project`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FrenetPoint {
    /// Progress p of the closest baseline point.
    pub p: Real,
    /// Arc length s of the closest baseline point [m].
    pub s: Real,
    /// Signed lateral offset n [m], > 0 left of the baseline.
    pub n: Real,
    /// A `DomainFlag` value: 0 inside, 1 clamped at the start, 2 clamped at the end.
    pub domain: u32,
    /// Always 0 (keeps the struct free of padding bytes).
    pub reserved: u32,
}

/// Distance past an end of the valid domain [m] below which a point still
/// counts as inside (its closest point is the end point itself).
pub const DOMAIN_TOLERANCE: Real = 1e-9;

/// Early stop [m] of the refinement of obstacle vertices: a circle step
/// this short leaves an error of the order of its square times the
/// curvature (the steps converge at least quadratically), far below
/// rounding, so the steps left would change p only at the rounding level.
pub(crate) const CONVERGED_STEP: Real = 1e-9;

/// Largest step of one circle-approximation update, in sample spacings
/// (keeps a far point near the osculating centre from jumping across the baseline).
const MAX_STEP_SAMPLES: Real = 2.0;

/// Arc length from the foot C(p) to the point of the osculating circle
/// closest to q, with q - C = a t + b m in the local frame (t tangent, m left
/// normal) and signed curvature kappa: the circle's centre is at
/// (0, 1/kappa), so delta_s = atan2(kappa a, 1 - kappa b) / kappa.
///
/// With r = kappa a / (1 - kappa b), delta_s = a / (1 - kappa b) * atan(r) / r;
/// for |r| < 0.01 the series atan(r) / r = 1 - r^2/3 + r^4/5 (relative error
/// below r^6 / 7 < 2e-13) replaces the atan2 call, which after the first
/// step is the common case. kappa = 0 gives the straight-line step a.
pub(crate) fn circle_step(a: Real, b: Real, kappa: Real) -> Real {
    let denom = 1.0 - kappa * b;
    if denom > 0.0 {
        let q = a / denom;
        let r = kappa * q;
        if r.abs() < 0.01 {
            let r2 = r * r;
            return q * (1.0 - r2 * (1.0 / 3.0 - r2 * 0.2));
        }
    }
    if kappa == 0.0 {
        a
    } else {
        libm::atan2(kappa * a, denom) / kappa
    }
}

impl Baseline {
    /// Fills the projection samples (`per_unit` per segment, evaluated in
    /// each segment's local u, plus the end point) and the chunk bounding circles.
    pub(crate) fn build_projection_samples(&mut self, per_unit: u32) {
        let per_unit = (per_unit as usize).clamp(1, L2C_MAX_SAMPLES_PER_UNIT);
        let units = self.n().saturating_sub(4).min(L2C_MAX_SPLINE_UNITS);
        let count = (units * per_unit + 1).min(L2C_MAX_PROJECTION_SAMPLES);
        let step = 1.0 / per_unit as Real;
        self.sample_step = step;
        let mut k = 0usize;
        let segments = self.seg_x.iter().zip(self.seg_y.iter()).take(units);
        let mut samples = self.sample_x.iter_mut().zip(self.sample_y.iter_mut());
        let mut last = (0.0, 0.0);
        for (cx, cy) in segments {
            for m in 0..per_unit {
                let u = m as Real * step;
                if let Some((sx, sy)) = samples.next() {
                    *sx = value(cx, u);
                    *sy = value(cy, u);
                    k += 1;
                }
            }
            last = (value(cx, 1.0), value(cy, 1.0));
        }
        if let Some((sx, sy)) = samples.next() {
            *sx = last.0;
            *sy = last.1;
            k += 1;
        }
        let count = count.min(k);
        self.n_samples = count as u32;
        let n_chunks = count
            .div_ceil(L2C_PROJECTION_CHUNK)
            .min(L2C_MAX_PROJECTION_CHUNKS);
        let xs_all = self.sample_x.get(..count).unwrap_or(&[]);
        let ys_all = self.sample_y.get(..count).unwrap_or(&[]);
        let chunks = xs_all
            .chunks(L2C_PROJECTION_CHUNK)
            .zip(ys_all.chunks(L2C_PROJECTION_CHUNK));
        for ((xs, ys), circle) in chunks.zip(self.chunks.iter_mut()) {
            let (mut x0, mut x1) = (Real::INFINITY, Real::NEG_INFINITY);
            let (mut y0, mut y1) = (Real::INFINITY, Real::NEG_INFINITY);
            for (&x, &y) in xs.iter().zip(ys) {
                // Plain comparisons: the samples are finite, and these are
                // cheaper than the NaN-aware f64::min / f64::max.
                if x < x0 {
                    x0 = x;
                }
                if x > x1 {
                    x1 = x;
                }
                if y < y0 {
                    y0 = y;
                }
                if y > y1 {
                    y1 = y;
                }
            }
            let cx = 0.5 * (x0 + x1);
            let cy = 0.5 * (y0 + y1);
            let mut r2: Real = 0.0;
            for (&x, &y) in xs.iter().zip(ys) {
                let d2 = (x - cx) * (x - cx) + (y - cy) * (y - cy);
                if d2 > r2 {
                    r2 = d2;
                }
            }
            // The radius is inflated so rounding can never make a bound optimistic.
            *circle = [cx, cy, libm::sqrt(r2) * (1.0 + 1e-12) + 1e-9];
        }
        self.n_chunks = n_chunks as u32;
    }

    /// Index of the sample closest to (qx, qy); ties resolve to the lowest
    /// index, exactly as a brute-force scan in index order would.
    ///
    /// Pass 1 finds the chunk whose centre is nearest and scans it, which
    /// gives a tight bound d on the distance. Pass 2 visits the other chunks
    /// and skips every chunk with |q - centre| > d + radius (squared, so no
    /// square root per chunk); a chunk that may hold an equally close sample
    /// is scanned, and equal distances keep the lower index.
    pub fn nearest_sample(&self, qx: Real, qy: Real) -> usize {
        let count = (self.n_samples as usize).min(L2C_MAX_PROJECTION_SAMPLES);
        let n_chunks = (self.n_chunks as usize)
            .min(L2C_MAX_PROJECTION_CHUNKS)
            .min(count.div_ceil(L2C_PROJECTION_CHUNK));
        let xs = self.sample_x.get(..count).unwrap_or(&[]);
        let ys = self.sample_y.get(..count).unwrap_or(&[]);
        let circles = self.chunks.get(..n_chunks).unwrap_or(&[]);
        let centre_d2 = |circle: &[Real; 3]| {
            let (dx, dy) = (qx - circle[0], qy - circle[1]);
            dx * dx + dy * dy
        };
        let mut first = 0usize;
        let mut first_d2 = Real::INFINITY;
        for (c, circle) in circles.iter().enumerate() {
            let d2 = centre_d2(circle);
            if d2 < first_d2 {
                first_d2 = d2;
                first = c;
            }
        }
        let scan = |c: usize, best: &mut usize, best_d2: &mut Real| {
            let lo = c * L2C_PROJECTION_CHUNK;
            let hi = (lo + L2C_PROJECTION_CHUNK).min(count);
            if let (Some(cx), Some(cy)) = (xs.get(lo..hi), ys.get(lo..hi)) {
                for (i, (&x, &y)) in cx.iter().zip(cy).enumerate() {
                    let d2 = (qx - x) * (qx - x) + (qy - y) * (qy - y);
                    let k = lo + i;
                    if d2 < *best_d2 || (d2 == *best_d2 && k < *best) {
                        *best_d2 = d2;
                        *best = k;
                    }
                }
            }
        };
        if n_chunks == 0 {
            return 0;
        }
        let mut best = usize::MAX;
        let mut best_d2 = Real::INFINITY;
        scan(first, &mut best, &mut best_d2);
        let mut best_d = libm::sqrt(best_d2);
        for (c, circle) in circles.iter().enumerate() {
            let reach = best_d + circle[2];
            if c == first || centre_d2(circle) > reach * reach {
                continue;
            }
            let before = best_d2;
            scan(c, &mut best, &mut best_d2);
            if best_d2 < before {
                best_d = libm::sqrt(best_d2);
            }
        }
        if best == usize::MAX {
            0
        } else {
            best
        }
    }

    /// Progress of sample `k`.
    pub(crate) fn sample_p(&self, k: usize) -> Real {
        if k + 1 >= self.n_samples as usize {
            self.p_max
        } else {
            self.p_min + k as Real * self.sample_step
        }
    }

    /// Closest point on the baseline to (qx, qy): Alg. 1 from the sampled
    /// argmin. Non-finite queries give p_min with n = NaN; callers validate.
    pub fn project(&self, qx: Real, qy: Real, iterations: u32) -> FrenetPoint {
        let k = self.nearest_sample(qx, qy);
        let mut at = self.local_frame(self.clamp_p(self.sample_p(k)));
        self.refine_from::<false>(qx, qy, &mut at, iterations, 0.0)
    }

    /// [`Baseline::project`], also returning the local frame at the result.
    pub(crate) fn project_framed(
        &self,
        qx: Real,
        qy: Real,
        iterations: u32,
    ) -> (FrenetPoint, LocalFrame) {
        let k = self.nearest_sample(qx, qy);
        let mut at = self.local_frame(self.clamp_p(self.sample_p(k)));
        (
            self.refine_from::<true>(qx, qy, &mut at, iterations, 0.0),
            at,
        )
    }

    /// Position and first two derivatives at progress p (in the valid domain).
    #[inline]
    pub(crate) fn local_frame(&self, p: Real) -> LocalFrame {
        let (sx, sy, u) = self.segment_at(p);
        let (x, dx, ddx) = value_slope_curve(sx, u);
        let (y, dy, ddy) = value_slope_curve(sy, u);
        LocalFrame {
            p,
            x,
            y,
            dx,
            dy,
            ddx,
            ddy,
        }
    }

    /// Alg. 1 lines 5-9 from a given starting progress (a warm start): each
    /// step replaces the baseline near p by its osculating circle and moves
    /// p to the circle point closest to q.
    ///
    /// In the local frame at C(p) (tangent t, left normal m), with
    /// a = (q - C)·t, b = (q - C)·m and curvature kappa, the circle's centre
    /// is at (0, 1/kappa) and the closest circle point is the arc
    /// delta_s = atan2(kappa a, 1 - kappa b) / kappa away (delta_s = a on a
    /// straight line); delta_p = delta_s / |C'(p)|.
    pub fn refine(&self, qx: Real, qy: Real, p_start: Real, iterations: u32) -> FrenetPoint {
        let mut at = self.local_frame(self.clamp_p(p_start));
        self.refine_from::<false>(qx, qy, &mut at, iterations, 0.0)
    }

    /// [`Baseline::refine`] from the local frame `at`, already evaluated at
    /// its progress (which must lie in the valid domain); on return `at` is
    /// the frame at the result's progress. A chain of nearby points (a
    /// densified hull edge) passes one point's frame on to the next, which
    /// saves one evaluation per point and gives the same bits as `refine`
    /// from the previous result's p.
    ///
    /// `CHAIN`: whether the caller passes `at` on (else its curvature terms
    /// are not evaluated at the result, NaN, which saves a little).
    #[inline(always)]
    ///
    /// `stop` [m]: a circle step no longer than this ends the refinement
    /// early. 0 stops only at a zero step, after which every further step
    /// would be zero too (the same bits as running all `iterations`).
    pub(crate) fn refine_from<const CHAIN: bool>(
        &self,
        qx: Real,
        qy: Real,
        at: &mut LocalFrame,
        iterations: u32,
        stop: Real,
    ) -> FrenetPoint {
        let max_step = MAX_STEP_SAMPLES * self.sample_step;
        let mut p = at.p;
        // Whether `at` is the frame at p.
        let mut fresh = true;
        let iterations = iterations.min(crate::config::L2C_MAX_PROJECTION_ITERATIONS);
        for _ in 0..iterations {
            if !fresh {
                if p.to_bits() == at.p.to_bits() {
                    // The last step left p where it was (clamped at an end
                    // of the domain, or below p's rounding): `at` is still
                    // the frame at p, and every step left would repeat that
                    // one exactly. The same bits as running them all.
                    fresh = true;
                    break;
                }
                *at = self.local_frame(p);
                fresh = true;
            }
            let LocalFrame {
                x,
                y,
                dx,
                dy,
                ddx,
                ddy,
                ..
            } = *at;
            let speed2 = dx * dx + dy * dy;
            if !(speed2 > 0.0) {
                break;
            }
            let inv_speed = 1.0 / libm::sqrt(speed2);
            let (ex, ey) = (qx - x, qy - y);
            // a, b: q - C in the local (tangent, left normal) frame [m].
            let a = (ex * dx + ey * dy) * inv_speed;
            let b = (ey * dx - ex * dy) * inv_speed;
            let kappa = (dx * ddy - dy * ddx) * (inv_speed * inv_speed * inv_speed);
            let ds = circle_step(a, b, kappa);
            let mut dp = ds * inv_speed;
            if dp > max_step {
                dp = max_step;
            } else if dp < -max_step {
                dp = -max_step;
            }
            p = self.clamp_p(p + dp);
            fresh = false;
            if ds.abs() <= stop {
                break;
            }
        }
        if !fresh {
            *at = if CHAIN {
                self.local_frame(p)
            } else {
                let (sx, sy, u) = self.segment_at(p);
                LocalFrame {
                    p,
                    x: value(sx, u),
                    y: value(sy, u),
                    dx: slope(sx, u),
                    dy: slope(sy, u),
                    ddx: Real::NAN,
                    ddy: Real::NAN,
                }
            };
        }
        let (x, y, dx, dy) = (at.x, at.y, at.dx, at.dy);
        let speed = libm::sqrt(dx * dx + dy * dy);
        let (tx, ty) = if speed > 0.0 {
            (dx / speed, dy / speed)
        } else {
            (1.0, 0.0)
        };
        let ex = qx - x;
        let ey = qy - y;
        let along = ex * tx + ey * ty;
        // A point counts as beyond an end only when it is measurably so.
        let domain = if p <= self.p_min && along < -DOMAIN_TOLERANCE {
            DomainFlag::BeforeStart
        } else if p >= self.p_max && along > DOMAIN_TOLERANCE {
            DomainFlag::AfterEnd
        } else {
            DomainFlag::Inside
        };
        FrenetPoint {
            p,
            s: self.s_of_p(p),
            n: -ex * ty + ey * tx,
            domain: domain as u32,
            reserved: 0,
        }
    }

    /// Projection warm-started from a nearby point already projected:
    /// (x0, y0) at progress p0. The start is moved by the displacement's
    /// component along the tangent at p0 (one linear step, any distance)
    /// before the circle steps, so that a start metres away still converges
    /// (the circle steps themselves are limited to two sample spacings each).
    pub fn project_near(
        &self,
        qx: Real,
        qy: Real,
        from: (Real, Real, Real),
        iterations: u32,
    ) -> FrenetPoint {
        self.project_near_framed(qx, qy, from, iterations, 0.0).0
    }

    /// [`Baseline::project_near`], also returning the local frame at the
    /// result, with the early stop of [`Baseline::refine_from`].
    pub(crate) fn project_near_framed(
        &self,
        qx: Real,
        qy: Real,
        from: (Real, Real, Real),
        iterations: u32,
        stop: Real,
    ) -> (FrenetPoint, LocalFrame) {
        let (x0, y0, p0) = from;
        let (sx, sy, u) = self.segment_at(p0);
        let (dx, dy) = (slope(sx, u), slope(sy, u));
        self.project_near_tangent(qx, qy, (x0, y0, p0), (dx, dy), iterations, stop)
    }

    /// [`Baseline::project_near_framed`] from a point (x0, y0) whose result's
    /// local frame is `frame` (its p and tangent, the same bits as
    /// evaluating them again).
    pub(crate) fn project_near_frame(
        &self,
        qx: Real,
        qy: Real,
        from: (Real, Real),
        frame: &LocalFrame,
        iterations: u32,
        stop: Real,
    ) -> (FrenetPoint, LocalFrame) {
        let start = (from.0, from.1, frame.p);
        self.project_near_tangent(qx, qy, start, (frame.dx, frame.dy), iterations, stop)
    }

    /// The tangent step from (x0, y0) at progress p0 with C'(p0) = (dx, dy),
    /// then the circle steps.
    fn project_near_tangent(
        &self,
        qx: Real,
        qy: Real,
        from: (Real, Real, Real),
        tangent: (Real, Real),
        iterations: u32,
        stop: Real,
    ) -> (FrenetPoint, LocalFrame) {
        let (x0, y0, p0) = from;
        // A start clamped to an end of the domain is no guide: the start
        // point lies beyond the end, so its displacement along the end's
        // tangent is not the foot's (it would carry a point that is still
        // beyond the end back inside). The exact projection instead.
        if !(p0 > self.p_min && p0 < self.p_max) {
            return self.project_framed(qx, qy, iterations);
        }
        let (dx, dy) = tangent;
        let speed2 = dx * dx + dy * dy;
        let guess = if speed2 > 0.0 {
            p0 + ((qx - x0) * dx + (qy - y0) * dy) / speed2
        } else {
            p0
        };
        let mut at = self.local_frame(self.clamp_p(guess));
        (
            self.refine_from::<true>(qx, qy, &mut at, iterations, stop),
            at,
        )
    }

    /// Spline space to Cartesian: the point at arc length s [m] (clamped to
    /// [0, length]) offset by n [m] along the left normal.
    pub fn to_cartesian(&self, s: Real, n: Real) -> (Real, Real) {
        let p = self.p_of_s(s);
        let d = self.derivatives(p);
        let speed = d.speed();
        let (tx, ty) = if speed > 0.0 {
            (d.dx / speed, d.dy / speed)
        } else {
            (1.0, 0.0)
        };
        (d.x - n * ty, d.y + n * tx)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The series branch agrees with the exact atan2 form on both sides of
    /// its threshold, for both curvature signs and both sides of the baseline.
    #[test]
    fn circle_step_series_matches_atan2() {
        for &kappa in &[1e-6 as Real, 0.01, 0.2, -0.05, -0.3] {
            for &b in &[-8.0, -1.0, 0.0, 0.5, 2.0] {
                for k in -40..=40 {
                    let a = k as Real * 0.01 / (1.0 + kappa.abs() * 10.0);
                    let exact = libm::atan2(kappa * a, 1.0 - kappa * b) / kappa;
                    let got = circle_step(a, b, kappa);
                    assert!(
                        (got - exact).abs() <= 1e-12 * (1.0 + exact.abs()),
                        "kappa={kappa} a={a} b={b}: {got} vs {exact}"
                    );
                }
            }
        }
        assert_eq!(circle_step(0.7, 3.0, 0.0), 0.7);
    }
}
