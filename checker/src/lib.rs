//! # lab2car-check
//!
//! An independent checker of planned trajectories (issues 11 and 16): given
//! the ego state, the vehicle's geometry and limits, the plan's points, the
//! obstacle predictions and optionally the drivable raster, it measures
//! whether the plan
//!
//! * starts at the ego (point 0 equals the ego state),
//! * stays within the vehicle's limits (speed, steering, acceleration, jerk,
//!   steering rate, lateral acceleration from the model and from the path's
//!   own geometry, no loop),
//! * is kinematically consistent (each point follows from the one before
//!   under the kinematic bicycle with the reported controls, so a plan
//!   cannot teleport),
//! * keeps the ego's footprint off the obstacles (separating-axis test,
//!   penetration depth, clearance) and off the blocked raster cells.
//!
//! It deliberately shares no code with lab2car: its inputs are its own
//! plain types. The optional feature `lab2car` (off by default) adds the
//! one adapter from lab2car's types ([`lab2car`] module), which the tests,
//! the simulation and the fuzz targets use; the checks never call lab2car. Units are SI (m, s, rad), angles counter-clockwise from
//! +x, one map frame, the ego's reference point at the rear axle.
//!
//! ```
//! use lab2car_check::*;
//! let ego = EgoState { x: 0.0, y: 0.0, heading: 0.0, v: 10.0, a: 0.0, steer: 0.0 };
//! let plan: Vec<PlanPoint> = (0..41)
//!     .map(|k| {
//!         let t = 0.2 * k as f64;
//!         PlanPoint { t, x: 10.0 * t, v: 10.0, ..PlanPoint::default() }
//!     })
//!     .collect();
//! let scene = Scene {
//!     ego,
//!     vehicle: Vehicle::EXAMPLE,
//!     limits: Limits::EXAMPLE,
//!     obstacles: &[],
//!     raster: None,
//! };
//! let report = check(&scene, &plan, &Tolerances::default());
//! assert!(report.passed(), "{report}");
//! ```

// `!(x > 0.0)` rejects NaN along with out-of-range values.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod geometry;
#[cfg(feature = "lab2car")]
pub mod lab2car;

use core::f64::consts::PI;
use core::fmt;

pub use geometry::Point;
use geometry::{convex_hull, footprint, penetration_depth, signed_distance};

/// The ego state the plan must start from (rear axle, map frame).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct EgoState {
    /// Rear axle x [m].
    pub x: f64,
    /// Rear axle y [m].
    pub y: f64,
    /// Heading [rad], counter-clockwise from +x (any multiple of 2 pi).
    pub heading: f64,
    /// Longitudinal speed [m/s].
    pub v: f64,
    /// Longitudinal acceleration [m/s^2].
    pub a: f64,
    /// Steering angle [rad].
    pub steer: f64,
}

/// Vehicle geometry (reference point: the rear axle).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Vehicle {
    /// Rear axle to front bumper [m].
    pub front_length: f64,
    /// Rear axle to rear bumper [m].
    pub rear_length: f64,
    /// Body width [m].
    pub width: f64,
    /// Wheelbase L [m] of the kinematic bicycle (yaw rate v tan(steer) / L).
    pub wheelbase: f64,
}

impl Vehicle {
    /// A mid-size sedan (3.85 m front, 1.0 m rear, 1.85 m wide, 2.85 m
    /// wheelbase), for examples and tests.
    pub const EXAMPLE: Vehicle = Vehicle {
        front_length: 3.85,
        rear_length: 1.0,
        width: 1.85,
        wheelbase: 2.85,
    };
}

/// The vehicle's limits. State limits (speed, acceleration, steering,
/// lateral acceleration) apply to every point, controls (jerk, steering
/// rate) to every point but the last (they are held from t_k to t_{k+1}).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Limits {
    /// Strongest braking [m/s^2], < 0.
    pub accel_min: f64,
    /// Largest acceleration [m/s^2], > 0.
    pub accel_max: f64,
    /// Jerk lower limit [m/s^3], < 0.
    pub jerk_min: f64,
    /// Jerk upper limit [m/s^3], > 0.
    pub jerk_max: f64,
    /// Steering-angle limit [rad] (symmetric).
    pub steer_max: f64,
    /// Steering-rate limit [rad/s] (symmetric).
    pub steer_rate_max: f64,
    /// Lateral-acceleration limit [m/s^2] (symmetric).
    pub lateral_accel_max: f64,
    /// Highest speed [m/s]; `f64::INFINITY` when not checked.
    pub speed_max: f64,
}

impl Limits {
    /// lab2car's default limits (jerk [-6, 4], steering rate 0.5, steering
    /// 0.6, acceleration [-6, 3], lateral acceleration 4), no speed limit;
    /// for examples and tests.
    pub const EXAMPLE: Limits = Limits {
        accel_min: -6.0,
        accel_max: 3.0,
        jerk_min: -6.0,
        jerk_max: 4.0,
        steer_max: 0.6,
        steer_rate_max: 0.5,
        lateral_accel_max: 4.0,
        speed_max: f64::INFINITY,
    };
}

/// One point of the plan (rear axle, map frame).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PlanPoint {
    /// Time [s], strictly increasing along the plan.
    pub t: f64,
    /// Rear axle x [m].
    pub x: f64,
    /// Rear axle y [m].
    pub y: f64,
    /// Heading [rad], counter-clockwise from +x.
    pub yaw: f64,
    /// Speed [m/s].
    pub v: f64,
    /// Longitudinal acceleration [m/s^2].
    pub a: f64,
    /// Steering angle [rad].
    pub steer: f64,
    /// Jerk held from t to the next point's t [m/s^3] (ignored at the last point).
    pub jerk: f64,
    /// Steering rate held from t to the next point's t [rad/s] (ignored at the last point).
    pub steer_rate: f64,
}

/// One obstacle's predicted footprint per plan point.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Obstacle {
    /// The caller's identifier, reported back with the worst overlap.
    pub id: u32,
    /// `steps[k]`: the obstacle's polygon [m] (map frame) at the time of
    /// plan point k. The checker uses the convex hull of the points (any
    /// order); an empty entry, or k beyond the vector, means absent.
    pub steps: Vec<Vec<Point>>,
}

/// A borrowed occupancy raster (the lab2car convention, `src/raster.rs`).
///
/// Cell (column i, row j) covers x in [origin_x + i res, origin_x + (i+1) res)
/// and y in [origin_y + j res, origin_y + (j+1) res) and is stored at index
/// `j * width + i` of `cells` (row-major, rows along y). A value != 0 means
/// drivable, 0 blocked. Everything outside the raster, and any index beyond
/// `cells`, counts as blocked.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Raster<'a> {
    /// Cell values, row-major.
    pub cells: &'a [u8],
    /// Number of columns (along x).
    pub width: usize,
    /// Number of rows (along y).
    pub height: usize,
    /// Cell edge length [m], > 0.
    pub resolution: f64,
    /// Map-frame x of the lower-left corner of cell (0, 0) [m].
    pub origin_x: f64,
    /// Map-frame y of the lower-left corner of cell (0, 0) [m].
    pub origin_y: f64,
}

impl Raster<'_> {
    /// True when cell (i, j) (column, row; may be outside) is blocked.
    pub fn blocked(&self, i: i64, j: i64) -> bool {
        if i < 0 || j < 0 || i as u64 >= self.width as u64 || j as u64 >= self.height as u64 {
            return true;
        }
        let idx = (j as usize)
            .checked_mul(self.width)
            .and_then(|r| r.checked_add(i as usize));
        !matches!(idx.and_then(|k| self.cells.get(k)), Some(&c) if c != 0)
    }

    /// The square of cell (i, j) [m], counter-clockwise.
    pub fn cell_square(&self, i: i64, j: i64) -> [Point; 4] {
        let r = self.resolution;
        let x0 = self.origin_x + i as f64 * r;
        let y0 = self.origin_y + j as f64 * r;
        [[x0, y0], [x0 + r, y0], [x0 + r, y0 + r], [x0, y0 + r]]
    }
}

/// Everything the plan is checked against.
#[derive(Clone, Copy, Debug)]
pub struct Scene<'a> {
    /// The state the plan must start from.
    pub ego: EgoState,
    /// Geometry.
    pub vehicle: Vehicle,
    /// Limits.
    pub limits: Limits,
    /// Obstacle predictions, indexed by plan point.
    pub obstacles: &'a [Obstacle],
    /// The drivable raster, if the footprint is to be checked against it.
    pub raster: Option<Raster<'a>>,
}

/// The tolerance of each check, in the check's unit: a check passes when
/// its excess is at most this.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tolerances {
    /// Point 0 position vs the ego's [m] (default 1e-6).
    pub start_position: f64,
    /// Point 0 heading vs the ego's, modulo 2 pi [rad] (default 1e-6).
    pub start_heading: f64,
    /// Point 0 speed [m/s], acceleration [m/s^2] and steering [rad] vs the
    /// ego's (default 1e-6 each).
    pub start_state: f64,
    /// Speed, acceleration, jerk, steering and steering rate beyond their
    /// limits, in their units (default 1e-6).
    pub limits: f64,
    /// Lateral acceleration v^2 tan(steer) / L beyond its limit [m/s^2] (default 1e-3).
    pub lateral_accel: f64,
    /// Lateral acceleration from the path's geometry beyond its limit, as
    /// a fraction of the limit (default 0.1: finite differences over one
    /// time step smooth and shift the curvature).
    pub lateral_accel_path_rel: f64,
    /// ... plus this absolute part [m/s^2] (default 0.1).
    pub lateral_accel_path_abs: f64,
    /// Largest net heading change between any two points [rad] (default
    /// pi; the check's excess is the change minus pi, tolerance 0).
    pub heading_range: f64,
    /// Position of point k+1 vs the bicycle integrated from point k [m]
    /// (default 0.01).
    pub kinematic_position: f64,
    /// Heading of point k+1 vs the integrated one [rad] (default 1e-3).
    pub kinematic_heading: f64,
    /// Speed of point k+1 vs the integrated one [m/s] (default 1e-3).
    pub kinematic_speed: f64,
    /// Acceleration [m/s^2] and steering [rad] of point k+1 vs the
    /// integrated ones (default 1e-6).
    pub kinematic_actuator: f64,
    /// Penetration of the footprint into an obstacle [m] (default 0).
    pub obstacle_penetration: f64,
    /// Penetration of the footprint into a blocked cell [m] (default 0).
    pub map_penetration: f64,
}

impl Tolerances {
    /// The defaults, with the loop bound relative to the path the plan
    /// follows: a plan may turn as much as the planner's sketch does (a
    /// U-turn on an A* path is no loop) plus a quarter turn, and at least
    /// pi: `heading_range = max(pi, path_turn(sketch) + pi / 2)`.
    pub fn following(sketch: &[Point]) -> Tolerances {
        Tolerances {
            heading_range: PI.max(path_turn(sketch) + 0.5 * PI),
            ..Tolerances::default()
        }
    }
}

impl Default for Tolerances {
    fn default() -> Self {
        Tolerances {
            start_position: 1e-6,
            start_heading: 1e-6,
            start_state: 1e-6,
            limits: 1e-6,
            lateral_accel: 1e-3,
            lateral_accel_path_rel: 0.1,
            lateral_accel_path_abs: 0.1,
            heading_range: PI,
            kinematic_position: 0.01,
            kinematic_heading: 1e-3,
            kinematic_speed: 1e-3,
            kinematic_actuator: 1e-6,
            obstacle_penetration: 0.0,
            map_penetration: 0.0,
        }
    }
}

/// The outcome of one check over the whole plan.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Check {
    /// The largest excess over the bound, in the check's unit (<= 0 when
    /// every point is within the bound; +infinity for a non-finite value).
    /// `NEG_INFINITY` when there was nothing to check.
    pub excess: f64,
    /// The checked quantity itself at the worst point (e.g. the jerk [m/s^3]).
    pub value: f64,
    /// Index of the worst plan point (for per-step checks, the step's first point).
    pub at: Option<usize>,
    /// The tolerance the excess was compared with.
    pub tolerance: f64,
    /// `excess <= tolerance`.
    pub pass: bool,
}

impl Check {
    fn new(tolerance: f64) -> Check {
        Check {
            excess: f64::NEG_INFINITY,
            value: f64::NAN,
            at: None,
            tolerance,
            pass: true,
        }
    }

    /// Records the excess `excess` of the quantity `value` at point `k`.
    fn update(&mut self, excess: f64, value: f64, k: usize) {
        let excess = if excess.is_nan() {
            f64::INFINITY
        } else {
            excess
        };
        if excess > self.excess || self.at.is_none() {
            self.excess = excess;
            self.value = value;
            self.at = Some(k);
        }
        self.pass = self.excess <= self.tolerance;
    }
}

/// The result of [`check`]: every check's worst value and verdict.
#[derive(Clone, Debug, PartialEq)]
pub struct Report {
    /// Number of plan points checked.
    pub points: usize,
    /// Non-finite fields in the plan (excess = their count).
    pub finite: Check,
    /// |point 0 - ego position| [m].
    pub start_position: Check,
    /// |point 0 yaw - ego heading| modulo 2 pi [rad].
    pub start_heading: Check,
    /// |point 0 v - ego v| [m/s].
    pub start_speed: Check,
    /// |point 0 a - ego a| [m/s^2].
    pub start_accel: Check,
    /// |point 0 steer - ego steer| [rad].
    pub start_steer: Check,
    /// -v [m/s]: speed below 0.
    pub speed_min: Check,
    /// v - speed_max [m/s]; for an ego above speed_max (or accelerating
    /// towards it) the bound at t is widened to the ego's speed plus what
    /// releasing its acceleration at jerk_min gains by t.
    pub speed_max: Check,
    /// Acceleration beyond [accel_min, accel_max] [m/s^2]. An ego state
    /// outside the limits is allowed to return at the jerk limits: the bound
    /// at t is widened to ego.a + jerk_min (t - t0) above / jerk_max below.
    pub accel: Check,
    /// Jerk beyond [jerk_min, jerk_max] [m/s^3].
    pub jerk: Check,
    /// |steer| beyond steer_max [rad], widened for an ego beyond it to
    /// |ego.steer| - steer_rate_max (t - t0).
    pub steer: Check,
    /// |steer_rate| beyond steer_rate_max [rad/s].
    pub steer_rate: Check,
    /// |v^2 tan(steer) / L| beyond lateral_accel_max [m/s^2], points 1..
    /// (point 0 is the ego's); for an ego beyond it the bound at t and
    /// speed v is widened to v^2 tan(|ego.steer| - steer_rate_max t) / L
    /// (the steering returning at its rate limit).
    pub lateral_accel: Check,
    /// |v_k^2 kappa_k| beyond lateral_accel_max [m/s^2], kappa_k the heading
    /// change between the chords (k-1, k) and (k, k+1) over their mean
    /// length (chords shorter than `MIN_CHORD` are skipped; a chord
    /// pointing against the yaw at its start counts turned by pi); widened
    /// for an ego beyond the limit as `lateral_accel` is.
    pub lateral_accel_path: Check,
    /// Net heading change between any two points (max - min of the
    /// unwrapped yaw and of the unwrapped chord heading) minus
    /// `Tolerances::heading_range` [rad]: a loop.
    pub heading_range: Check,
    /// Position of point k+1 vs the bicycle integrated from point k with its
    /// controls [m].
    pub kinematic_position: Check,
    /// Heading of point k+1 vs the integrated one [rad].
    pub kinematic_heading: Check,
    /// Speed of point k+1 vs the integrated one [m/s].
    pub kinematic_speed: Check,
    /// Acceleration and steering of point k+1 vs the integrated ones
    /// (the larger, in m/s^2 or rad) and a time step <= 0 (infinite).
    pub kinematic_actuator: Check,
    /// Penetration depth of the footprint into an obstacle polygon at the
    /// same point [m]; `value` is the signed distance (negative: overlap).
    pub obstacle: Check,
    /// Smallest signed distance footprint - obstacle over the plan [m]
    /// (+infinity without obstacles).
    pub obstacle_clearance: f64,
    /// `id` of the obstacle with the worst penetration.
    pub obstacle_id: Option<u32>,
    /// Number of (point, obstacle) pairs that overlap (penetration > 0).
    pub obstacle_overlaps: u32,
    /// Largest penetration depth of the footprint into a blocked cell [m]
    /// (`NEG_INFINITY` when no blocked cell overlaps; infinite when a
    /// footprint spans more than `MAX_CELLS_PER_FOOTPRINT` cells).
    pub map: Check,
    /// Number of (point, blocked cell) pairs whose overlap is > 0.
    pub map_blocked_cells: u32,
    /// Largest number of blocked cells under one footprint.
    pub map_blocked_cells_max: u32,
}

/// Number of checks in a [`Report`] ([`Report::checks`]).
pub const CHECK_COUNT: usize = 21;

/// A footprint's bounding box spanning more cells than this is not
/// enumerated: the map check fails with an infinite excess.
pub const MAX_CELLS_PER_FOOTPRINT: u64 = 1 << 20;

/// Shortest chord [m] that defines a heading in the geometric checks.
pub const MIN_CHORD: f64 = 1e-3;

/// Substeps of the RK4 integration of one plan step in the kinematic check.
pub const KINEMATIC_SUBSTEPS: usize = 20;

impl Report {
    /// Every check by name, in report order.
    pub fn checks(&self) -> [(&'static str, &Check); CHECK_COUNT] {
        let checks = [
            &self.finite,
            &self.start_position,
            &self.start_heading,
            &self.start_speed,
            &self.start_accel,
            &self.start_steer,
            &self.speed_min,
            &self.speed_max,
            &self.accel,
            &self.jerk,
            &self.steer,
            &self.steer_rate,
            &self.lateral_accel,
            &self.lateral_accel_path,
            &self.heading_range,
            &self.kinematic_position,
            &self.kinematic_heading,
            &self.kinematic_speed,
            &self.kinematic_actuator,
            &self.obstacle,
            &self.map,
        ];
        let names = Self::check_names();
        core::array::from_fn(|i| (names[i], checks[i]))
    }

    /// The names of [`Report::checks`], in the same order.
    pub fn check_names() -> [&'static str; CHECK_COUNT] {
        [
            "finite",
            "start_position",
            "start_heading",
            "start_speed",
            "start_accel",
            "start_steer",
            "speed_min",
            "speed_max",
            "accel",
            "jerk",
            "steer",
            "steer_rate",
            "lateral_accel",
            "lateral_accel_path",
            "heading_range",
            "kinematic_position",
            "kinematic_heading",
            "kinematic_speed",
            "kinematic_actuator",
            "obstacle",
            "map",
        ]
    }

    /// Names of the failed checks.
    pub fn failures(&self) -> Vec<&'static str> {
        self.checks()
            .iter()
            .filter(|(_, c)| !c.pass)
            .map(|(n, _)| *n)
            .collect()
    }

    /// Every check passed.
    pub fn passed(&self) -> bool {
        self.checks().iter().all(|(_, c)| c.pass)
    }

    /// Point 0 equals the ego state (position, heading, speed, acceleration,
    /// steering) and the plan is finite.
    pub fn starts_at_ego(&self) -> bool {
        self.finite.pass
            && self.start_position.pass
            && self.start_heading.pass
            && self.start_speed.pass
            && self.start_accel.pass
            && self.start_steer.pass
    }

    /// Every vehicle limit holds (speed, acceleration, jerk, steering,
    /// steering rate, both lateral accelerations, no loop) and the plan is finite.
    pub fn within_limits(&self) -> bool {
        self.limit_failures().is_empty()
    }

    /// Names of the failed vehicle-limit checks (see [`Report::within_limits`]).
    pub fn limit_failures(&self) -> Vec<&'static str> {
        let limits = [
            ("finite", &self.finite),
            ("speed_min", &self.speed_min),
            ("speed_max", &self.speed_max),
            ("accel", &self.accel),
            ("jerk", &self.jerk),
            ("steer", &self.steer),
            ("steer_rate", &self.steer_rate),
            ("lateral_accel", &self.lateral_accel),
            ("lateral_accel_path", &self.lateral_accel_path),
            ("heading_range", &self.heading_range),
        ];
        limits
            .iter()
            .filter(|(_, c)| !c.pass)
            .map(|(n, _)| *n)
            .collect()
    }

    /// Each point follows from the one before under the kinematic bicycle.
    pub fn kinematically_consistent(&self) -> bool {
        self.kinematic_position.pass
            && self.kinematic_heading.pass
            && self.kinematic_speed.pass
            && self.kinematic_actuator.pass
    }

    /// No overlap with an obstacle or a blocked cell beyond the tolerances.
    pub fn collision_free(&self) -> bool {
        self.obstacle.pass && self.map.pass
    }
}

impl fmt::Display for Report {
    /// One line per check: name, verdict, excess, value, point index.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (name, c) in self.checks() {
            writeln!(
                f,
                "{name:>20} {} excess {:+.3e} (tol {:.1e}) value {:.6e} at {:?}",
                if c.pass { "ok  " } else { "FAIL" },
                c.excess,
                c.tolerance,
                c.value,
                c.at
            )?;
        }
        write!(
            f,
            "obstacle clearance {:.3} m (id {:?}, {} overlaps), blocked cells {} (max {} per point)",
            self.obstacle_clearance,
            self.obstacle_id,
            self.obstacle_overlaps,
            self.map_blocked_cells,
            self.map_blocked_cells_max
        )
    }
}

/// `a` wrapped to (-pi, pi].
/// max - min of a sequence of headings [rad] unwrapped step by step (each
/// step taken as the shortest turn); 0 for fewer than one heading.
fn unwrapped_range(headings: &mut dyn Iterator<Item = f64>) -> f64 {
    let mut prev: Option<f64> = None;
    let mut unwrapped = 0.0;
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for h in headings {
        unwrapped = match prev {
            Some(ph) => unwrapped + wrap(h - ph),
            None => h,
        };
        prev = Some(h);
        lo = lo.min(unwrapped);
        hi = hi.max(unwrapped);
    }
    if hi >= lo {
        hi - lo
    } else {
        0.0
    }
}

/// Net turn of a polyline [rad]: max - min of its unwrapped chord headings
/// (chords shorter than `MIN_CHORD` skipped). A semicircle gives pi.
pub fn path_turn(points: &[Point]) -> f64 {
    let mut headings = points.windows(2).filter_map(|w| {
        let (dx, dy) = (w[1][0] - w[0][0], w[1][1] - w[0][1]);
        (dx.hypot(dy) >= MIN_CHORD).then(|| dy.atan2(dx))
    });
    unwrapped_range(&mut headings)
}

fn wrap(a: f64) -> f64 {
    let r = a.rem_euclid(2.0 * PI);
    if r > PI {
        r - 2.0 * PI
    } else {
        r
    }
}

/// Kinematic bicycle at the rear axle: state [x, y, yaw, v, a, steer],
/// controls (jerk, steer rate) held.
fn bicycle(s: [f64; 6], jerk: f64, steer_rate: f64, wheelbase: f64) -> [f64; 6] {
    let [_, _, yaw, v, a, steer] = s;
    [
        v * yaw.cos(),
        v * yaw.sin(),
        v * steer.tan() / wheelbase,
        a,
        jerk,
        steer_rate,
    ]
}

/// Integrates the bicycle from `p` over `dt` with `p`'s controls (RK4,
/// `KINEMATIC_SUBSTEPS` substeps per moving phase), with the standstill of
/// a braking car: in a step from v >= 0 whose integrator chain would end
/// below 0, the car moves on the chain up to the chain's first zero
/// crossing (`first_stop`, in closed form), stands there (the brakes hold
/// it; only the acceleration and the steering follow their controls) while
/// the acceleration a + jerk t is <= 0, and, when the acceleration turns
/// positive within the step, moves again from rest. A plan whose own speed
/// is below 0 is not made one that stands: `speed_min` reports it.
fn integrate(p: &PlanPoint, dt: f64, wheelbase: f64) -> [f64; 6] {
    let s = [p.x, p.y, p.yaw, p.v, p.a, p.steer];
    // The standstill applies to a step whose chain ends below 0 (a brake
    // that would reverse the car by the end of the step); a dip below 0
    // between two grid points that both keep v >= 0 (an iterative
    // solution's dither at rest, sub-millimetre) is integrated on the
    // plain chain, as the plan was computed.
    let chain_end = p.v + p.a * dt + 0.5 * p.jerk * dt * dt;
    if !(p.v >= 0.0 && chain_end < 0.0) {
        return rk4(s, p.jerk, p.steer_rate, dt, wheelbase);
    }
    // Phase 1: moving on the chain until it reaches 0 at t_stop.
    let t_stop = first_stop(p.v, p.a, p.jerk, dt);
    let mut s = rk4(s, p.jerk, p.steer_rate, t_stop, wheelbase);
    s[3] = 0.0;
    s[4] = p.a + p.jerk * t_stop;
    s[5] = p.steer + p.steer_rate * t_stop;
    // Phase 2: standing until the acceleration turns positive, at
    // -a / jerk (a jerk > 0 releasing the brake), or to the step's end.
    let t_go = if p.jerk > 0.0 {
        (-p.a / p.jerk).clamp(t_stop, dt)
    } else {
        dt
    };
    s[4] = p.a + p.jerk * t_go;
    s[5] = p.steer + p.steer_rate * t_go;
    if !(t_go < dt) {
        return s;
    }
    // Phase 3: moving again from rest (a = 0 at t_go) to the step's end.
    let mut s = rk4(s, p.jerk, p.steer_rate, dt - t_go, wheelbase);
    s[4] = p.a + p.jerk * dt;
    s[5] = p.steer + p.steer_rate * dt;
    s
}

/// RK4 of the bicycle from `s` over `span` [s] in `KINEMATIC_SUBSTEPS`
/// substeps (nothing for `span` <= 0).
fn rk4(mut s: [f64; 6], jerk: f64, steer_rate: f64, span: f64, wheelbase: f64) -> [f64; 6] {
    if !(span > 0.0) {
        return s;
    }
    let h = span / KINEMATIC_SUBSTEPS as f64;
    let add = |s: [f64; 6], d: [f64; 6], c: f64| -> [f64; 6] {
        let mut o = s;
        for i in 0..6 {
            o[i] += c * d[i];
        }
        o
    };
    let f = |s| bicycle(s, jerk, steer_rate, wheelbase);
    for _ in 0..KINEMATIC_SUBSTEPS {
        let k1 = f(s);
        let k2 = f(add(s, k1, h / 2.0));
        let k3 = f(add(s, k2, h / 2.0));
        let k4 = f(add(s, k3, h));
        for i in 0..6 {
            s[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
    }
    s
}

/// The first time t in [0, dt] at which the speed chain
/// v + a t + jerk t^2 / 2 (v >= 0, its value at dt below 0) falls from at
/// least 0 to below 0: a root of the quadratic, in closed form. For jerk > 0
/// the chain is negative between its two roots (the smaller one); for
/// jerk < 0 it is positive between them (the larger one); for jerk = 0 it
/// is the line's root -v / a. The roots come from q = -(a + sign(a)
/// sqrt(a^2 - 2 jerk v)) / 2 as q / (jerk / 2) and v / q, which avoids the
/// cancellation of the textbook formula at a small v.
fn first_stop(v: f64, a: f64, jerk: f64, dt: f64) -> f64 {
    if !(v > 0.0) {
        // At rest: a brake (a < 0, or a = 0 with jerk < 0) stops at once;
        // a = 0 with jerk = 0 cannot end below 0; from a > 0 (so jerk < 0)
        // the chain returns through 0 at -2 a / jerk.
        return if a > 0.0 && jerk < 0.0 {
            (-2.0 * a / jerk).clamp(0.0, dt)
        } else {
            0.0
        };
    }
    let t = if jerk == 0.0 {
        -v / a
    } else {
        let disc = (a * a - 2.0 * jerk * v).max(0.0);
        let q = -0.5 * (a + a.signum() * disc.sqrt());
        if q == 0.0 {
            // a = 0 with a^2 - 2 jerk v <= 0, so jerk > 0: the chain
            // v + jerk t^2 / 2 stays above 0 (no crossing in the step).
            return dt;
        }
        let (x, y) = (q / (0.5 * jerk), v / q);
        let (r1, r2) = (x.min(y), x.max(y));
        if jerk > 0.0 {
            r1
        } else {
            r2
        }
    };
    if t.is_nan() {
        dt
    } else {
        t.clamp(0.0, dt)
    }
}

fn point_finite(p: &PlanPoint) -> usize {
    [
        p.t,
        p.x,
        p.y,
        p.yaw,
        p.v,
        p.a,
        p.steer,
        p.jerk,
        p.steer_rate,
    ]
    .iter()
    .filter(|v| !v.is_finite())
    .count()
}

/// The limits of a plan whose ego starts beyond them: "an ego beyond a
/// limit may return at the rate limits". Each bound at time t after point
/// 0 is the larger of the limit and what the ego's state forces when it
/// returns at the rate limits from t = 0:
///
/// * acceleration: ego.a + jerk_min t above `accel_max`, ego.a + jerk_max t
///   below `accel_min`;
/// * steering: |ego.steer| - steer_rate_max t above `steer_max`;
/// * lateral acceleration (model and path) at point speed v: v^2
///   tan(|ego.steer| - steer_rate_max t) / L while that angle is > 0 (the
///   steering returning at its rate limit, at whatever speed the plan has);
/// * speed: ego.v + the speed gained while the ego's acceleration is
///   released at jerk_min, int_0^t max(0, ego.a + jerk_min tau) dtau (the
///   speed the plan cannot avoid; beyond it a plan above `speed_max` is
///   accelerating away from a limit it could hold).
///
/// For an ego within every limit each bound is the limit itself.
#[derive(Clone, Copy, Debug)]
struct Return {
    ego: EgoState,
    lim: Limits,
    wheelbase: f64,
}

impl Return {
    fn new(ego: &EgoState, lim: &Limits, veh: &Vehicle) -> Return {
        Return {
            ego: *ego,
            lim: *lim,
            wheelbase: veh.wheelbase,
        }
    }

    /// Upper bound of |steer| at t.
    fn steer_max(&self, t: f64) -> f64 {
        self.lim
            .steer_max
            .max(self.ego.steer.abs() - self.lim.steer_rate_max * t)
    }

    /// Upper bound of the lateral acceleration at t and speed v.
    fn lateral_accel_max(&self, t: f64, v: f64) -> f64 {
        let beta = self.ego.steer.abs() - self.lim.steer_rate_max * t;
        let forced = if beta > 0.0 {
            v * v * beta.min(0.5 * PI).tan() / self.wheelbase
        } else {
            0.0
        };
        self.lim.lateral_accel_max.max(forced)
    }

    /// Upper bound of the speed at t.
    fn speed_max(&self, t: f64) -> f64 {
        let a0 = self.ego.a;
        let gain = if a0 > 0.0 && self.lim.jerk_min < 0.0 {
            let tau = t.min(a0 / -self.lim.jerk_min).max(0.0);
            a0 * tau + 0.5 * self.lim.jerk_min * tau * tau
        } else {
            0.0
        };
        self.lim.speed_max.max(self.ego.v + gain)
    }
}

/// Checks `plan` against `scene` with the tolerances `tol`.
///
/// An empty plan fails the `finite` check (excess +infinity) and nothing
/// else is evaluated. Geometric checks skip points with non-finite fields
/// (which fail `finite`).
pub fn check(scene: &Scene, plan: &[PlanPoint], tol: &Tolerances) -> Report {
    let lim = &scene.limits;
    let veh = &scene.vehicle;
    let ego = &scene.ego;
    let mut r = Report {
        points: plan.len(),
        finite: Check::new(0.0),
        start_position: Check::new(tol.start_position),
        start_heading: Check::new(tol.start_heading),
        start_speed: Check::new(tol.start_state),
        start_accel: Check::new(tol.start_state),
        start_steer: Check::new(tol.start_state),
        speed_min: Check::new(tol.limits),
        speed_max: Check::new(tol.limits),
        accel: Check::new(tol.limits),
        jerk: Check::new(tol.limits),
        steer: Check::new(tol.limits),
        steer_rate: Check::new(tol.limits),
        lateral_accel: Check::new(tol.lateral_accel),
        lateral_accel_path: Check::new(
            tol.lateral_accel_path_rel * lim.lateral_accel_max + tol.lateral_accel_path_abs,
        ),
        heading_range: Check::new(0.0),
        kinematic_position: Check::new(tol.kinematic_position),
        kinematic_heading: Check::new(tol.kinematic_heading),
        kinematic_speed: Check::new(tol.kinematic_speed),
        kinematic_actuator: Check::new(tol.kinematic_actuator),
        obstacle: Check::new(tol.obstacle_penetration),
        obstacle_clearance: f64::INFINITY,
        obstacle_id: None,
        obstacle_overlaps: 0,
        map: Check::new(tol.map_penetration),
        map_blocked_cells: 0,
        map_blocked_cells_max: 0,
    };
    let Some(p0) = plan.first() else {
        r.finite.update(f64::INFINITY, 0.0, 0);
        return r;
    };
    let n = plan.len();
    let ok: Vec<bool> = plan.iter().map(|p| point_finite(p) == 0).collect();
    for (k, p) in plan.iter().enumerate() {
        let bad = point_finite(p) as f64;
        r.finite.update(bad, bad, k);
    }

    // Point 0 is the ego.
    let d0 = (p0.x - ego.x).hypot(p0.y - ego.y);
    r.start_position.update(d0, d0, 0);
    let dh = wrap(p0.yaw - ego.heading);
    r.start_heading.update(dh.abs(), dh, 0);
    r.start_speed.update((p0.v - ego.v).abs(), p0.v - ego.v, 0);
    r.start_accel.update((p0.a - ego.a).abs(), p0.a - ego.a, 0);
    r.start_steer
        .update((p0.steer - ego.steer).abs(), p0.steer - ego.steer, 0);

    // Vehicle limits, point by point.
    let ret = Return::new(ego, lim, veh);
    for (k, p) in plan.iter().enumerate() {
        let t = p.t - p0.t;
        r.speed_min.update(-p.v, p.v, k);
        if lim.speed_max.is_finite() {
            r.speed_max.update(p.v - ret.speed_max(t), p.v, k);
        }
        let a_hi = lim.accel_max.max(ego.a + lim.jerk_min * t);
        let a_lo = lim.accel_min.min(ego.a + lim.jerk_max * t);
        r.accel.update((p.a - a_hi).max(a_lo - p.a), p.a, k);
        let steer_hi = ret.steer_max(t);
        r.steer.update(p.steer.abs() - steer_hi, p.steer, k);
        if k + 1 < n {
            r.jerk.update(
                (p.jerk - lim.jerk_max).max(lim.jerk_min - p.jerk),
                p.jerk,
                k,
            );
            r.steer_rate
                .update(p.steer_rate.abs() - lim.steer_rate_max, p.steer_rate, k);
        }
        if k >= 1 {
            let lat = p.v * p.v * p.steer.tan() / veh.wheelbase;
            r.lateral_accel
                .update(lat.abs() - ret.lateral_accel_max(t, p.v), lat, k);
        }
    }

    // The path's own geometry: chord headings and curvature.
    let mut chords: Vec<Option<(f64, f64)>> = Vec::with_capacity(n);
    for k in 0..n.saturating_sub(1) {
        let (p, q) = (&plan[k], &plan[k + 1]);
        let len = (q.x - p.x).hypot(q.y - p.y);
        chords.push(if ok[k] && ok[k + 1] && len >= MIN_CHORD {
            // The chord as a vehicle heading: a chord against the yaw (a
            // step backwards, which the kinematic checks bound) is turned
            // by pi, so that a cusp is not read as a half turn.
            let mut h = (q.y - p.y).atan2(q.x - p.x);
            if (h - p.yaw).cos() < 0.0 {
                h = wrap(h + PI);
            }
            Some((h, len))
        } else {
            None
        });
    }
    for k in 1..n.saturating_sub(1) {
        if let (Some((h0, l0)), Some((h1, l1))) = (chords[k - 1], chords[k]) {
            let kappa = wrap(h1 - h0) / (0.5 * (l0 + l1));
            let v = plan[k].v;
            let lat = v * v * kappa;
            let bound = ret.lateral_accel_max(plan[k].t - p0.t, v);
            r.lateral_accel_path.update(lat.abs() - bound, lat, k);
        }
    }
    let yaw_range = unwrapped_range(
        &mut plan
            .iter()
            .zip(ok.iter())
            .filter(|(_, &f)| f)
            .map(|(p, _)| p.yaw),
    );
    let chord_range = unwrapped_range(&mut chords.iter().flatten().map(|c| c.0));
    let turn = yaw_range.max(chord_range);
    r.heading_range.update(turn - tol.heading_range, turn, 0);

    // Kinematic consistency, step by step.
    for k in 0..n.saturating_sub(1) {
        let (p, q) = (&plan[k], &plan[k + 1]);
        if !(ok[k] && ok[k + 1]) {
            continue;
        }
        let dt = q.t - p.t;
        if !(dt > 0.0) {
            r.kinematic_actuator.update(f64::INFINITY, dt, k);
            continue;
        }
        let s = integrate(p, dt, veh.wheelbase);
        let dp = (s[0] - q.x).hypot(s[1] - q.y);
        r.kinematic_position.update(dp, dp, k);
        let dh = wrap(q.yaw - s[2]);
        r.kinematic_heading.update(dh.abs(), dh, k);
        r.kinematic_speed.update((q.v - s[3]).abs(), q.v - s[3], k);
        let da = q.a - s[4];
        let ds = q.steer - s[5];
        if da.abs() >= ds.abs() {
            r.kinematic_actuator.update(da.abs(), da, k);
        } else {
            r.kinematic_actuator.update(ds.abs(), ds, k);
        }
    }

    // The footprint against obstacles and the map.
    let hulls: Vec<Vec<Vec<Point>>> = scene
        .obstacles
        .iter()
        .map(|ob| ob.steps.iter().map(|s| convex_hull(s)).collect())
        .collect();
    for (k, p) in plan.iter().enumerate() {
        if !ok[k] {
            continue;
        }
        let fp = footprint(
            p.x,
            p.y,
            p.yaw,
            veh.front_length,
            veh.rear_length,
            veh.width,
        );
        for (ob, hull) in scene.obstacles.iter().zip(hulls.iter()) {
            let Some(h) = hull.get(k).filter(|h| !h.is_empty()) else {
                continue;
            };
            let d = signed_distance(&fp, h);
            if d < 0.0 {
                r.obstacle_overlaps += 1;
            }
            if d < r.obstacle_clearance {
                r.obstacle_clearance = d;
            }
            let before = r.obstacle.excess;
            r.obstacle.update(-d, d, k);
            if r.obstacle.excess > before || r.obstacle_id.is_none() {
                r.obstacle_id = Some(ob.id);
            }
        }
        if let Some(map) = scene.raster.as_ref() {
            map_check(&mut r, map, &fp, k);
        }
    }
    r
}

/// The blocked cells under one footprint (plan point `k`) into `r`.
fn map_check(r: &mut Report, map: &Raster, fp: &[Point; 4], k: usize) {
    let res = map.resolution;
    let (mut lo_x, mut hi_x, mut lo_y, mut hi_y) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for q in fp {
        lo_x = lo_x.min(q[0]);
        hi_x = hi_x.max(q[0]);
        lo_y = lo_y.min(q[1]);
        hi_y = hi_y.max(q[1]);
    }
    let cell = |v: f64, o: f64| ((v - o) / res).floor();
    let (i0, i1) = (cell(lo_x, map.origin_x), cell(hi_x, map.origin_x));
    let (j0, j1) = (cell(lo_y, map.origin_y), cell(hi_y, map.origin_y));
    let span = (i1 - i0 + 1.0) * (j1 - j0 + 1.0);
    if !(res > 0.0 && span.is_finite() && span <= MAX_CELLS_PER_FOOTPRINT as f64) {
        r.map.update(f64::INFINITY, span, k);
        return;
    }
    let (i0, i1, j0, j1) = (i0 as i64, i1 as i64, j0 as i64, j1 as i64);
    let mut here = 0u32;
    for j in j0..=j1 {
        for i in i0..=i1 {
            if !map.blocked(i, j) {
                continue;
            }
            let depth = penetration_depth(fp, &map.cell_square(i, j));
            if depth > 0.0 {
                here += 1;
                r.map.update(depth, depth, k);
            }
        }
    }
    r.map_blocked_cells += here;
    r.map_blocked_cells_max = r.map_blocked_cells_max.max(here);
}
