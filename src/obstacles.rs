//! Dynamic obstacles into spline space (Sec. III-B).
//!
//! Predictions arrive on the maneuver's time grid: per obstacle and step, up
//! to `L2C_MAX_HULL_POINTS` points of the convex hull in the map frame
//! (zero points: not present at that step). The hull's edges are densified
//! so that no tube can bulge into the obstacle between vertices, and every
//! point is projected onto the baseline, warm-started from its neighbour
//! (and the first point from the same obstacle one step earlier), after a
//! cheap lower bound on the distance has rejected obstacles that are too far.

use crate::config::{coordinate_in_range, L2C_MAX_HULL_POINTS, L2C_MAX_OBSTACLES, L2C_TIME_POINTS};
use crate::frenet::{DomainFlag, LocalFrame};
use crate::spline::segments::{slope, value};
use crate::spline::Baseline;
use crate::status::Status;
use crate::Real;

/// Maximum number of spline-space samples of one obstacle at one step; a
/// hull whose perimeter needs more at `hull_spacing` is sampled more coarsely.
pub const L2C_MAX_OBSTACLE_SAMPLES: usize = 256;

/// Largest distance [m] from an already projected point at which a hull
/// vertex is projected warm (`Baseline::project_near`) instead of cold.
pub const WARM_START_RADIUS: Real = 5.0;

/// Kind of a dynamic obstacle, as a `uint32_t` in the input.
#[repr(u32)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ObstacleClass {
    /// A car, truck or bus.
    Vehicle = 0,
    /// A pedestrian.
    Pedestrian = 1,
    /// A cyclist.
    Cyclist = 2,
    /// A static object (cone, barrier, parked object).
    StaticObject = 3,
}

/// An obstacle's convex hull at one time step.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HullStep {
    /// Number of valid points, 0..=`L2C_MAX_HULL_POINTS` (0: absent at this step).
    pub count: u32,
    /// Hull points in the map frame [m], as (x, y), in order around the hull.
    pub points: [[Real; 2]; L2C_MAX_HULL_POINTS],
}

/// One obstacle's prediction over the time grid t_k = k dt, k = 0..=`L2C_HORIZON`.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Obstacle {
    /// Caller's identifier, reported back in the maneuver's constraint sources.
    pub id: u32,
    /// An `ObstacleClass` value (0..=3).
    pub class: u32,
    /// Hull per time step.
    pub steps: [HullStep; L2C_TIME_POINTS],
}

/// All dynamic obstacles of one planning cycle.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ObstacleSet {
    /// Number of valid obstacles, 0..=`L2C_MAX_OBSTACLES`.
    pub count: u32,
    /// Obstacles `[0, count)`.
    pub obstacles: [Obstacle; L2C_MAX_OBSTACLES],
}

impl HullStep {
    /// An absent hull (no points).
    pub const EMPTY: HullStep = HullStep {
        count: 0,
        points: [[0.0; 2]; L2C_MAX_HULL_POINTS],
    };

    /// The valid points (empty when `count` exceeds the capacity; validation reports that).
    pub fn valid_points(&self) -> &[[Real; 2]] {
        self.points.get(..self.count as usize).unwrap_or(&[])
    }
}

impl Obstacle {
    /// An obstacle absent at every step.
    pub const EMPTY: Obstacle = Obstacle {
        id: 0,
        class: ObstacleClass::Vehicle as u32,
        steps: [HullStep::EMPTY; L2C_TIME_POINTS],
    };
}

impl ObstacleSet {
    /// No obstacles.
    pub const EMPTY: ObstacleSet = ObstacleSet {
        count: 0,
        obstacles: [Obstacle::EMPTY; L2C_MAX_OBSTACLES],
    };

    /// The valid obstacles (empty when `count` exceeds the capacity).
    pub fn valid(&self) -> &[Obstacle] {
        self.obstacles.get(..self.count as usize).unwrap_or(&[])
    }

    /// Checks counts, classes and coordinates without writing anything.
    pub fn validate(&self) -> Status {
        if self.count as usize > L2C_MAX_OBSTACLES {
            return Status::ErrInvalidArgument;
        }
        validate_obstacles(self.valid())
    }
}

/// Checks a list of obstacles (the maneuver's input) without writing
/// anything: at most `L2C_MAX_OBSTACLES` (else `ErrInvalidArgument`), known
/// classes, hull counts within `L2C_MAX_HULL_POINTS`, finite coordinates
/// within `L2C_MAX_ABS_COORDINATE`.
pub fn validate_obstacles(obstacles: &[Obstacle]) -> Status {
    if obstacles.len() > L2C_MAX_OBSTACLES {
        return Status::ErrInvalidArgument;
    }
    for ob in obstacles {
        if ob.class > ObstacleClass::StaticObject as u32 {
            return Status::ErrInvalidArgument;
        }
        for step in ob.steps.iter() {
            if step.count as usize > L2C_MAX_HULL_POINTS {
                return Status::ErrInvalidArgument;
            }
            for pt in step.valid_points() {
                // In range implies finite: one test per coordinate in
                // the common case; otherwise the first failing check.
                if coordinate_in_range(pt[0]) && coordinate_in_range(pt[1]) {
                    continue;
                }
                if !pt[0].is_finite() || !pt[1].is_finite() {
                    return Status::ErrNonFinite;
                }
                return Status::ErrOutOfRange;
            }
        }
    }
    Status::Ok
}

/// Spline-space samples of one obstacle at one time step (internal scratch).
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct ObstacleSamples {
    /// Number of valid samples.
    pub count: usize,
    /// Arc length s [m] of each sample (beyond an end of the baseline:
    /// continued along the end's tangent, so below 0 or above the length).
    pub s: [Real; L2C_MAX_OBSTACLE_SAMPLES],
    /// Lateral offset n [m] of each sample (> 0 left).
    pub n: [Real; L2C_MAX_OBSTACLE_SAMPLES],
    /// Smallest |n| over the samples [m].
    pub min_abs_n: Real,
    /// Progress of the first sample (warm start for the next step).
    pub first_p: Real,
    /// Map-frame position of the first sample [m] (x, y), with `first_p`.
    pub first_xy: [Real; 2],
    /// 1 when some sample's closest point was clamped to an end of the baseline.
    pub clamped: u32,
}

impl ObstacleSamples {
    /// No samples.
    pub const EMPTY: ObstacleSamples = ObstacleSamples {
        count: 0,
        s: [0.0; L2C_MAX_OBSTACLE_SAMPLES],
        n: [0.0; L2C_MAX_OBSTACLE_SAMPLES],
        min_abs_n: Real::INFINITY,
        first_p: 0.0,
        first_xy: [0.0; 2],
        clamped: 0,
    };

    /// The valid (s, n) pairs.
    pub fn pairs(&self) -> impl Iterator<Item = (Real, Real)> + '_ {
        self.s
            .iter()
            .copied()
            .zip(self.n.iter().copied())
            .take(self.count)
    }
}

/// A lower bound on the distance from (x, y) to the baseline [m]: the
/// distance to the nearest projection-sample chunk circle minus the
/// largest gap between the curve and its samples (a sagitta bound).
pub fn distance_lower_bound(baseline: &Baseline, x: Real, y: Real) -> Real {
    let n_chunks = (baseline.n_chunks as usize).min(baseline.chunks.len());
    let mut best = Real::INFINITY;
    for c in baseline.chunks.get(..n_chunks).unwrap_or(&[]) {
        let (dx, dy) = (x - c[0], y - c[1]);
        let d = libm::sqrt(dx * dx + dy * dy) - c[2];
        if d < best {
            best = d;
        }
    }
    // Between two samples the curve leaves their chord by at most
    // h^2 kappa / 8; a generous 0.5 m covers sample gaps of a few metres on
    // curves down to a few metres radius, and the cap rejects only beyond it.
    best - 0.5
}

/// Whether hull edge (a, b) can be the part of the hull nearest to the
/// baseline, judged in spline space from the projected vertices: when the
/// whole hull lies on one side, only the chain facing the baseline (for the
/// left side the lower chain in (s, n), every other vertex on or above the
/// edge's line; for the right side the upper chain) can bound a tube more
/// tightly than its own vertices. A hull with vertices on both sides, and
/// hulls of fewer than three points, count every edge. `one_side` is the
/// hull's side, `Some(left)` when every vertex has n > 0 (left) or every
/// vertex n <= 0, else `None` (see `hull_side`; the same for every edge, so
/// the caller decides it once per hull).
fn faces_baseline(
    vs: &[Real],
    vn: &[Real],
    m: usize,
    one_side: Option<bool>,
    a: usize,
    b: usize,
) -> bool {
    if m < 3 {
        return true;
    }
    let left = match one_side {
        Some(left) => left,
        None => return true,
    };
    let (sa, na, sb, nb) = match (vs.get(a), vn.get(a), vs.get(b), vn.get(b)) {
        (Some(&sa), Some(&na), Some(&sb), Some(&nb)) => (sa, na, sb, nb),
        _ => return true,
    };
    let (ds, dn) = (sb - sa, nb - na);
    let len = libm::sqrt(ds * ds + dn * dn);
    if !(len > 0.0) {
        return true;
    }
    // Signed distance of every other vertex from the edge's line, positive
    // away from the baseline (up for the left side, down for the right).
    let sign = if ds >= 0.0 { 1.0 } else { -1.0 };
    let side = if left { 1.0 } else { -1.0 };
    let tol = 1e-9 * (1.0 + len);
    for (i, (&s, &n)) in vs.iter().zip(vn.iter()).enumerate().take(m) {
        if i == a || i == b {
            continue;
        }
        let cross = (ds * (n - na) - dn * (s - sa)) / len;
        if sign * side * cross < -tol {
            return false;
        }
    }
    // A nearly vertical edge (along n) is never nearer than its lower vertex.
    ds.abs() > 1e-9
}

/// The side of the first m projected vertices: `Some(true)` when all have
/// n > 0 (left), `Some(false)` when none has, `None` for both sides.
fn hull_side(vn: &[Real], m: usize) -> Option<bool> {
    let left = vn.first().is_some_and(|&n| n > 0.0);
    if vn.iter().take(m).any(|&n| (n > 0.0) != left) {
        None
    } else {
        Some(left)
    }
}

/// The baseline's position, unit tangent and arc length at an end of its
/// valid domain, where samples beyond the end are continued along the
/// tangent (see `project_hull`).
#[derive(Clone, Copy, Debug)]
struct EndFrame {
    /// C(p), x [m].
    x: Real,
    /// C(p), y [m].
    y: Real,
    /// Unit tangent, x.
    tx: Real,
    /// Unit tangent, y.
    ty: Real,
    /// s(p) [m].
    s: Real,
}

impl EndFrame {
    /// The values `Baseline::point_at_p` gives at p, bit for bit (the same
    /// polynomial forms and normalisation), without its heading and
    /// curvature terms, which the samples do not need.
    fn at(baseline: &Baseline, p: Real) -> EndFrame {
        let p = baseline.clamp_p(p);
        let (sx, sy, u) = baseline.segment_at(p);
        let (dx, dy) = (slope(sx, u), slope(sy, u));
        let speed = libm::sqrt(dx * dx + dy * dy);
        let (tx, ty) = if speed > 0.0 {
            (dx / speed, dy / speed)
        } else {
            (1.0, 0.0)
        };
        EndFrame {
            x: value(sx, u),
            y: value(sy, u),
            tx,
            ty,
            s: baseline.s_of_p(p),
        }
    }
}

/// Projects one hull into spline space (Sec. III-B).
///
/// The vertices are projected first, each warm-started from the previous
/// one (the first from `warm` = (x, y, p) of an earlier projection, e.g. the
/// same obstacle's first vertex one step earlier, or cold when `None`), see
/// `Baseline::project_near`. Then each edge that can constrain a tube is densified
/// to at most `hull_spacing` (closed polygon; one point is a point, two a
/// segment). An edge whose two vertices lie on the same side beyond
/// `lateral_threshold`, or both on the same side within
/// `longitudinal_threshold`, is not densified: its interior then lies beyond
/// the threshold, or inside the longitudinal band whose bound only the
/// vertices decide (the extreme s of a segment are at its ends); nor is an
/// edge on the side of the hull that faces away from the baseline (see
/// `faces_baseline`). Interior points are warm-started from their
/// neighbour, one circle step each.
/// Returns `false` (and no samples) when the hull is absent.
pub fn project_hull(
    baseline: &Baseline,
    hull: &HullStep,
    hull_spacing: Real,
    thresholds: (Real, Real),
    warm: Option<(Real, Real, Real)>,
    out: &mut ObstacleSamples,
) -> bool {
    let (longitudinal, lateral) = thresholds;
    out.count = 0;
    out.min_abs_n = Real::INFINITY;
    out.clamped = 0;
    let pts = hull.valid_points();
    let m = pts.len();
    if m == 0 {
        return false;
    }
    let iterations = baseline.projection_iterations.max(1);
    // A point beyond an end of the baseline projects onto that end; its
    // sample is placed along the end's tangent instead (s below 0 or above
    // the length), so that a longitudinal bound sits where the obstacle is
    // and not at the end of a short baseline (a stop's stub, say).
    let record = |f: crate::frenet::FrenetPoint, q: [Real; 2], out: &mut ObstacleSamples| {
        let mut s_sample = f.s;
        if f.domain != DomainFlag::Inside as u32 {
            out.clamped = 1;
            // f.p is the end's progress.
            let end = EndFrame::at(baseline, f.p);
            let along = (q[0] - end.x) * end.tx + (q[1] - end.y) * end.ty;
            if along.is_finite() {
                s_sample = end.s + along;
            }
        }
        if let (Some(s), Some(n)) = (out.s.get_mut(out.count), out.n.get_mut(out.count)) {
            *s = s_sample;
            *n = f.n;
            out.count += 1;
            if f.n.abs() < out.min_abs_n {
                out.min_abs_n = f.n.abs();
            }
        }
    };
    // 1. Vertices.
    let mut vs = [0.0; L2C_MAX_HULL_POINTS];
    let mut vn = [0.0; L2C_MAX_HULL_POINTS];
    // The local frame at each vertex's result, where its edge's chain starts.
    let mut frames = [LocalFrame::default(); L2C_MAX_HULL_POINTS];
    let mut from = warm;
    // Warm-started vertices stop once converged (see `CONVERGED_STEP`).
    let stop = crate::frenet::CONVERGED_STEP;
    for (i, pt) in pts.iter().enumerate() {
        // Warm only from a point near enough for the tangent step and the
        // circle steps to converge; otherwise the exact sampled argmin.
        let near = from.filter(|w| {
            let (dx, dy) = (pt[0] - w.0, pt[1] - w.1);
            dx * dx + dy * dy <= WARM_START_RADIUS * WARM_START_RADIUS
        });
        // The previous vertex's frame is at its result's p (i > 0): its
        // tangent is the one `project_near` would evaluate there.
        let previous = if i > 0 { frames.get(i - 1) } else { None };
        let (f, at) = match (near, previous) {
            (Some(w), Some(frame)) => {
                baseline.project_near_frame(pt[0], pt[1], (w.0, w.1), frame, iterations, stop)
            }
            (Some(w), None) => baseline.project_near_framed(pt[0], pt[1], w, iterations, stop),
            (None, _) => baseline.project_framed(pt[0], pt[1], iterations),
        };
        if let Some(slot) = frames.get_mut(i) {
            *slot = at;
        }
        if i == 0 {
            out.first_p = f.p;
            out.first_xy = *pt;
        }
        if let (Some(b), Some(c)) = (vn.get_mut(i), vs.get_mut(i)) {
            *b = f.n;
            *c = f.s;
        }
        from = Some((pt[0], pt[1], f.p));
        record(f, *pt, out);
    }
    // 2. Interior points of the edges that need them.
    let edges = if m <= 2 { m - 1 } else { m };
    let mut perimeter = 0.0;
    for e in 0..edges {
        if let (Some(a), Some(b)) = (pts.get(e), pts.get((e + 1) % m)) {
            perimeter += libm::sqrt((b[0] - a[0]) * (b[0] - a[0]) + (b[1] - a[1]) * (b[1] - a[1]));
        }
    }
    let one_side = hull_side(&vn, m);
    let budget = (L2C_MAX_OBSTACLE_SAMPLES - m) as Real;
    let spacing = if perimeter / hull_spacing > budget {
        perimeter / budget
    } else {
        hull_spacing
    };
    for e in 0..edges {
        let j = (e + 1) % m;
        let (a, b, start, na, nb) =
            match (pts.get(e), pts.get(j), frames.get(e), vn.get(e), vn.get(j)) {
                (Some(a), Some(b), Some(&start), Some(&na), Some(&nb)) => (*a, *b, start, na, nb),
                _ => continue,
            };
        let same_side = (na > 0.0) == (nb > 0.0);
        let beyond = same_side && na.abs() > lateral && nb.abs() > lateral;
        let inside_band = same_side && na.abs() < longitudinal && nb.abs() < longitudinal;
        if beyond || inside_band {
            continue;
        }
        if !faces_baseline(&vs, &vn, m, one_side, e, j) {
            continue;
        }
        let len = libm::sqrt((b[0] - a[0]) * (b[0] - a[0]) + (b[1] - a[1]) * (b[1] - a[1]));
        let pieces =
            libm::ceil(len / spacing).clamp(1.0, L2C_MAX_OBSTACLE_SAMPLES as Real) as usize;
        // Each point starts from its neighbour's result (and its local frame).
        let mut at = start;
        for i in 1..pieces {
            let t = i as Real / pieces as Real;
            // Neighbours are at most `spacing` apart: one circle step suffices.
            let q = [a[0] + (b[0] - a[0]) * t, a[1] + (b[1] - a[1]) * t];
            let f = baseline.refine_from::<true>(q[0], q[1], &mut at, 1, 0.0);
            record(f, q, out);
        }
    }
    true
}
