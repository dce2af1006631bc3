//! Polyline utilities over a scenario's route (the ego lane's centreline):
//! cumulative arc length, projection of a map point to (arc length s,
//! signed lateral offset), and the point and heading at an arc length.

use crate::geometry::Pose;

/// Segments searched either side of a projection hint.
const HINT_WINDOW: usize = 48;

/// A route polyline with its cumulative arc length. Consecutive duplicate
/// and non-finite points of the input are dropped.
#[derive(Clone, Debug, PartialEq)]
pub struct Route {
    /// Vertices, >= 2, consecutive ones distinct.
    points: Vec<[f64; 2]>,
    /// Arc length at each vertex [m], `cum[0] = 0`.
    cum: Vec<f64>,
}

/// See [`Route::key`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RouteKey([f64; 6]);

/// A projection hint (a segment index) remembered across planning cycles,
/// dropped when the route changes.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Hint(Option<(RouteKey, usize)>);

impl Hint {
    /// Projects `p` onto `route` with the remembered segment when it belongs
    /// to this route, and remembers the new one.
    pub fn project(&mut self, route: &Route, p: [f64; 2]) -> Projection {
        let key = route.key();
        let seg = match self.0 {
            Some((k, seg)) if k == key => Some(seg),
            _ => None,
        };
        let proj = route.project(p, seg);
        self.0 = Some((key, proj.segment));
        proj
    }
}

/// A map point expressed along a route.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Projection {
    /// Arc length of the foot point [m]. Points before the start (after the
    /// end) project onto the first (last) segment's extension, so `s` may be
    /// negative (or exceed the length).
    pub s: f64,
    /// Signed lateral offset [m], positive to the left of the route.
    pub lateral: f64,
    /// Index of the segment of the foot point (a hint for the next projection).
    pub segment: usize,
}

impl Route {
    /// The route through `points`, or `None` with fewer than two distinct
    /// finite points.
    pub fn new(points: &[[f64; 2]]) -> Option<Route> {
        let mut pts: Vec<[f64; 2]> = Vec::with_capacity(points.len());
        let mut cum: Vec<f64> = Vec::with_capacity(points.len());
        for p in points {
            if !(p[0].is_finite() && p[1].is_finite()) {
                continue;
            }
            match pts.last() {
                None => {
                    pts.push(*p);
                    cum.push(0.0);
                }
                Some(q) => {
                    let d = (p[0] - q[0]).hypot(p[1] - q[1]);
                    if d > 1e-9 {
                        let s = cum.last().copied().unwrap_or(0.0) + d;
                        pts.push(*p);
                        cum.push(s);
                    }
                }
            }
        }
        if pts.len() < 2 {
            return None;
        }
        Some(Route { points: pts, cum })
    }

    /// A cheap identity of the route (vertex count, ends, length), to tell
    /// whether a projection hint from an earlier cycle belongs to it.
    pub fn key(&self) -> RouteKey {
        let first = self.points[0];
        let last = self.points[self.points.len() - 1];
        RouteKey([
            self.points.len() as f64,
            first[0],
            first[1],
            last[0],
            last[1],
            self.length(),
        ])
    }

    /// The vertices.
    pub fn points(&self) -> &[[f64; 2]] {
        &self.points
    }

    /// Total arc length [m].
    pub fn length(&self) -> f64 {
        self.cum.last().copied().unwrap_or(0.0)
    }

    /// Number of segments.
    fn segments(&self) -> usize {
        self.points.len() - 1
    }

    /// Projects `p` onto the route. With a `hint` (a segment index from an
    /// earlier projection of a nearby point) only segments near it are
    /// searched, unless the best of them lies on the window's edge, in which
    /// case the whole route is searched.
    pub fn project(&self, p: [f64; 2], hint: Option<usize>) -> Projection {
        let n = self.segments();
        if let Some(h) = hint {
            let h = h.min(n - 1);
            let lo = h.saturating_sub(HINT_WINDOW);
            let hi = (h + HINT_WINDOW).min(n - 1);
            let (best, _) = self.project_range(p, lo, hi);
            let on_edge = (best.segment == lo && lo > 0) || (best.segment == hi && hi < n - 1);
            if !on_edge {
                return best;
            }
        }
        self.project_range(p, 0, n - 1).0
    }

    /// The closest foot point over segments `lo..=hi`, with its distance.
    fn project_range(&self, p: [f64; 2], lo: usize, hi: usize) -> (Projection, f64) {
        let last = self.segments() - 1;
        let mut best = Projection {
            s: 0.0,
            lateral: 0.0,
            segment: lo,
        };
        let mut best_d2 = f64::INFINITY;
        for i in lo..=hi {
            let a = self.points[i];
            let b = self.points[i + 1];
            let len = self.cum[i + 1] - self.cum[i];
            let (tx, ty) = ((b[0] - a[0]) / len, (b[1] - a[1]) / len);
            let (dx, dy) = (p[0] - a[0], p[1] - a[1]);
            let mut u = dx * tx + dy * ty;
            if i > 0 {
                u = u.max(0.0);
            }
            if i < last {
                u = u.min(len);
            }
            let (qx, qy) = (a[0] + u * tx, a[1] + u * ty);
            let d2 = (p[0] - qx).powi(2) + (p[1] - qy).powi(2);
            if d2 < best_d2 {
                best_d2 = d2;
                let cross = tx * dy - ty * dx;
                let dist = d2.sqrt();
                best = Projection {
                    s: self.cum[i] + u,
                    lateral: if cross < 0.0 { -dist } else { dist },
                    segment: i,
                };
            }
        }
        (best, best_d2.sqrt())
    }

    /// The segment containing arc length `s` (clamped to the route).
    fn segment_at(&self, s: f64) -> usize {
        let k = self.cum.partition_point(|&c| c <= s);
        k.saturating_sub(1).min(self.segments() - 1)
    }

    /// The point at arc length `s`, clamped to the route's ends.
    pub fn point_at(&self, s: f64) -> [f64; 2] {
        let s = if s.is_nan() {
            0.0
        } else {
            s.clamp(0.0, self.length())
        };
        let i = self.segment_at(s);
        let a = self.points[i];
        let b = self.points[i + 1];
        let f = ((s - self.cum[i]) / (self.cum[i + 1] - self.cum[i])).clamp(0.0, 1.0);
        [a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1])]
    }

    /// The heading [rad] of the segment at arc length `s`, clamped to the route's ends.
    pub fn heading_at(&self, s: f64) -> f64 {
        let s = if s.is_nan() {
            0.0
        } else {
            s.clamp(0.0, self.length())
        };
        let i = self.segment_at(s);
        let a = self.points[i];
        let b = self.points[i + 1];
        (b[1] - a[1]).atan2(b[0] - a[0])
    }

    /// The pose (point and heading) at arc length `s`, clamped to the route's ends.
    pub fn pose_at(&self, s: f64) -> Pose {
        let p = self.point_at(s);
        Pose {
            x: p[0],
            y: p[1],
            yaw: self.heading_at(s),
        }
    }

    /// The point at arc length `s` (clamped) shifted `lateral` metres to the
    /// left of the route.
    pub fn offset_point(&self, s: f64, lateral: f64) -> [f64; 2] {
        let p = self.point_at(s);
        let (sn, cs) = self.heading_at(s).sin_cos();
        [p[0] - lateral * sn, p[1] + lateral * cs]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn projects_and_interpolates_an_l_shaped_route() {
        let r = Route::new(&[[0.0, 0.0], [10.0, 0.0], [10.0, 0.0], [10.0, 10.0]]).unwrap();
        assert!((r.length() - 20.0).abs() < 1e-12);
        let p = r.project([4.0, 1.5], None);
        assert!((p.s - 4.0).abs() < 1e-12 && (p.lateral - 1.5).abs() < 1e-12);
        let q = r.project([11.0, 5.0], Some(0));
        assert!((q.s - 15.0).abs() < 1e-12 && (q.lateral + 1.0).abs() < 1e-12);
        let before = r.project([-3.0, -1.0], None);
        assert!((before.s + 3.0).abs() < 1e-12 && (before.lateral + 1.0).abs() < 1e-12);
        assert_eq!(r.point_at(-5.0), [0.0, 0.0]);
        assert_eq!(r.point_at(25.0), [10.0, 10.0]);
        assert_eq!(r.point_at(12.5), [10.0, 2.5]);
        assert!((r.heading_at(12.5) - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        let o = r.offset_point(5.0, 2.0);
        assert!((o[0] - 5.0).abs() < 1e-12 && (o[1] - 2.0).abs() < 1e-12);
        assert!(Route::new(&[[1.0, 1.0], [1.0, 1.0]]).is_none());
        assert!(Route::new(&[]).is_none());
    }
}
