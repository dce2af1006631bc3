//! Plane geometry of the checker: the ego's footprint rectangle, convex
//! hulls, the separating-axis overlap test with its penetration depth, and
//! the distance between separated convex polygons. All lengths in metres,
//! map frame.

/// A point (x, y) in the map frame [m].
pub type Point = [f64; 2];

/// The four corners of the ego's footprint at a rear-axle pose, counter-clockwise
/// starting at the front right corner.
///
/// * `x`, `y`: rear axle [m]; `yaw`: heading [rad], counter-clockwise from +x.
/// * `front_length`: rear axle to front bumper [m]; `rear_length`: rear
///   axle to rear bumper [m]; `width`: body width [m].
pub fn footprint(
    x: f64,
    y: f64,
    yaw: f64,
    front_length: f64,
    rear_length: f64,
    width: f64,
) -> [Point; 4] {
    let (c, s) = (yaw.cos(), yaw.sin());
    let hw = 0.5 * width;
    let body = [
        (front_length, -hw),
        (front_length, hw),
        (-rear_length, hw),
        (-rear_length, -hw),
    ];
    body.map(|(lon, lat)| [x + c * lon - s * lat, y + s * lon + c * lat])
}

/// The convex hull of `points` (Andrew's monotone chain), counter-clockwise,
/// without collinear points. One point gives one point, collinear points
/// give the two ends of their segment, no points give an empty hull.
/// Non-finite points are dropped.
pub fn convex_hull(points: &[Point]) -> Vec<Point> {
    let mut pts: Vec<Point> = points
        .iter()
        .copied()
        .filter(|p| p[0].is_finite() && p[1].is_finite())
        .collect();
    pts.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    pts.dedup();
    if pts.len() <= 2 {
        return pts;
    }
    let cross = |o: Point, a: Point, b: Point| {
        (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
    };
    let chain = |iter: &mut dyn Iterator<Item = Point>| {
        let mut c: Vec<Point> = Vec::new();
        for p in iter {
            while c.len() >= 2 && cross(c[c.len() - 2], c[c.len() - 1], p) <= 0.0 {
                c.pop();
            }
            c.push(p);
        }
        // The last point of each chain is the first of the other.
        c.pop();
        c
    };
    let mut hull = chain(&mut pts.iter().copied());
    hull.extend(chain(&mut pts.iter().rev().copied()));
    hull
}

/// Projection interval [lo, hi] of `poly` on the unit `axis`.
fn project(poly: &[Point], axis: Point) -> (f64, f64) {
    poly.iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
            let d = p[0] * axis[0] + p[1] * axis[1];
            (lo.min(d), hi.max(d))
        })
}

/// Unit edge normals of a convex polygon (zero-length edges skipped).
fn axes(poly: &[Point]) -> Vec<Point> {
    let n = poly.len();
    let mut out = Vec::with_capacity(n);
    for i in 0..n {
        let p = poly[i];
        let q = poly[(i + 1) % n];
        let (ex, ey) = (q[0] - p[0], q[1] - p[1]);
        let len = ex.hypot(ey);
        if len > 0.0 {
            out.push([ey / len, -ex / len]);
        }
    }
    out
}

/// Separating-axis test of two convex polygons (either orientation; a
/// single point or a segment is a degenerate polygon).
///
/// Returns the penetration depth [m]: the smallest translation, along one
/// of the edge normals of either polygon, that separates them (for convex
/// polygons this is the exact minimum translation distance). A value <= 0
/// means a separating axis exists; the polygons overlap when it is > 0.
/// Empty polygons give -infinity.
pub fn penetration_depth(a: &[Point], b: &[Point]) -> f64 {
    if a.is_empty() || b.is_empty() {
        return f64::NEG_INFINITY;
    }
    let mut depth = f64::INFINITY;
    let mut any_axis = false;
    for axis in axes(a).into_iter().chain(axes(b)) {
        any_axis = true;
        let (alo, ahi) = project(a, axis);
        let (blo, bhi) = project(b, axis);
        let overlap = (ahi - blo).min(bhi - alo);
        depth = depth.min(overlap);
    }
    if !any_axis {
        // Two points: they overlap only when equal (depth 0 either way).
        return -point_distance(a[0], b[0]);
    }
    depth
}

fn point_distance(p: Point, q: Point) -> f64 {
    (p[0] - q[0]).hypot(p[1] - q[1])
}

/// Distance [m] from point `p` to the segment from `a` to `b`.
pub fn point_segment_distance(p: Point, a: Point, b: Point) -> f64 {
    let (ex, ey) = (b[0] - a[0], b[1] - a[1]);
    let len2 = ex * ex + ey * ey;
    if len2 == 0.0 {
        return point_distance(p, a);
    }
    let t = (((p[0] - a[0]) * ex + (p[1] - a[1]) * ey) / len2).clamp(0.0, 1.0);
    point_distance(p, [a[0] + t * ex, a[1] + t * ey])
}

/// Smallest distance [m] between the boundaries of two convex polygons:
/// for separated polygons the distance between them (it is attained between
/// a vertex of one and an edge of the other).
fn boundary_distance(a: &[Point], b: &[Point]) -> f64 {
    let mut d = f64::INFINITY;
    for (p, q) in [(a, b), (b, a)] {
        let n = q.len();
        for &v in p {
            for i in 0..n {
                d = d.min(point_segment_distance(v, q[i], q[(i + 1) % n]));
            }
        }
    }
    d
}

/// Signed distance [m] between two convex polygons: the distance between
/// them when separated (>= 0), minus the penetration depth when they
/// overlap (< 0). Empty polygons give +infinity.
pub fn signed_distance(a: &[Point], b: &[Point]) -> f64 {
    if a.is_empty() || b.is_empty() {
        return f64::INFINITY;
    }
    let depth = penetration_depth(a, b);
    if depth > 0.0 {
        -depth
    } else {
        boundary_distance(a, b)
    }
}
