//! The maneuver (Sec. II, III-D, III-E): tracking references, longitudinal
//! bounds and lateral tubes on the time grid t_k = k dt, k = 0..=`L2C_HORIZON`,
//! all in spline space (arc length s, lateral offset n, metres).
//!
//! Data flow: the ego and the sketch's waypoints are projected (references),
//! the map's rays give static per-knot tube bounds, then each time step adds
//! its obstacles (lateral samples bound tube knots, longitudinal samples bound
//! the bumpers), fits the four tubes by QP, and turns too-narrow tubes into
//! longitudinal bounds.

pub mod reach;
pub mod references;
pub mod tubes;

use crate::config::{
    coordinate_in_range, Configuration, Params, L2C_EGO_LATERAL_RELATIVE, L2C_EGO_LIMIT_RELATIVE,
    L2C_MAX_OBSTACLES, L2C_MAX_TUBE_KNOTS, L2C_TIME_POINTS,
};
use crate::frenet::FrenetPoint;
use crate::obstacles::{
    distance_lower_bound, project_hull, validate_obstacles, HullStep, Obstacle, ObstacleSamples,
};
use crate::raster::{cast_baseline_rays, RasterView, RaySamples};
use crate::spline::Baseline;
use crate::status::Status;
use crate::tube_qp::{TubeProblem, TubeSolution};
use crate::Real;

/// Source code of a bound: no constraint (the lateral threshold or the domain).
pub const L2C_SOURCE_NONE: u32 = 0;
/// Source code: the drivable map (a ray hit).
pub const L2C_SOURCE_MAP: u32 = 1;
/// Source code: the end (or start) of the baseline's valid domain.
pub const L2C_SOURCE_DOMAIN: u32 = 2;
/// Source code: a tube narrower than `min_tube_width`.
pub const L2C_SOURCE_NARROW_TUBE: u32 = 3;
/// Source code of obstacle i is `L2C_SOURCE_OBSTACLE + i` (i = index in the input).
pub const L2C_SOURCE_OBSTACLE: u32 = 100;

// Every source code fits the `uint16_t` of `Maneuver::tube_source`.
const _: () = assert!(L2C_SOURCE_OBSTACLE as usize + L2C_MAX_OBSTACLES < 1 << 16);

/// The ego state in the map frame, reference point at the rear axle.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct EgoState {
    /// Rear axle x [m].
    pub x: Real,
    /// Rear axle y [m].
    pub y: Real,
    /// Heading [rad], counter-clockwise from +x.
    pub heading: Real,
    /// Longitudinal speed [m/s], >= 0.
    pub v: Real,
    /// Longitudinal acceleration [m/s^2], in [-50, 50] and at most
    /// `mpc.accel_max` + `L2C_EGO_LIMIT_RELATIVE` (accel_max - accel_min)
    /// (`L2C_ERR_EGO_ACCEL` above). Braking harder than `mpc.accel_min` is
    /// planned: the plan releases the brake at the jerk limit and stands
    /// still at v = 0 rather than reverse.
    pub a: Real,
    /// Steering angle [rad], |steer| <= 1.5 and at most
    /// `mpc.steer_max` (1 + `L2C_EGO_LIMIT_RELATIVE`) (`L2C_ERR_EGO_STEER`
    /// above), with a lateral acceleration v^2 tan|steer| / wheelbase of at
    /// most `mpc.lateral_accel_max` (1 + `L2C_EGO_LIMIT_RELATIVE`)
    /// (`L2C_ERR_EGO_LATERAL_ACCEL` above). Within these bands an ego
    /// beyond a limit is planned back inside it at the steering-rate limit.
    pub steer: Real,
}

impl EgoState {
    /// Checks finiteness and magnitudes.
    pub fn validate(&self) -> Status {
        let all = [self.x, self.y, self.heading, self.v, self.a, self.steer];
        if all.iter().any(|v| !v.is_finite()) {
            return Status::ErrNonFinite;
        }
        if !coordinate_in_range(self.x) || !coordinate_in_range(self.y) {
            return Status::ErrOutOfRange;
        }
        if self.v < 0.0 || self.v > 100.0 || self.a.abs() > 50.0 || self.steer.abs() > 1.5 {
            return Status::ErrOutOfRange;
        }
        if self.heading.abs() > 1e3 {
            return Status::ErrOutOfRange;
        }
        Status::Ok
    }

    /// [`EgoState::validate`], then the state against the vehicle's limits
    /// in `params`: an ego the plan cannot return from within physics is
    /// refused, each with a status naming the field. An acceleration above
    /// `accel_max` is released at the jerk limit, which keeps accelerating
    /// the car by a^2 / (2 |jerk_min|) (+20 m/s^2 at the default -6 m/s^3:
    /// 33 m/s more, far beyond any speed limit), so beyond the band
    /// `L2C_EGO_LIMIT_RELATIVE` of the acceleration range it is
    /// `ErrEgoAccel`; a steering angle beyond `steer_max` by more than the
    /// band is `ErrEgoSteer` (beyond the steering's travel); a lateral
    /// acceleration v^2 tan|steer| / L above (1 + `L2C_EGO_LATERAL_RELATIVE`)
    /// times its limit is `ErrEgoLateralAccel` (the bicycle model no longer
    /// describes the car: at 10 m/s and 1 rad it is 55 m/s^2, and the
    /// model's car turns a loop). The acceleration and steering bands are
    /// the ones the admissibility gate allows the plan's own points; the
    /// lateral one is wider, because `lateral_accel_max` is a comfort limit,
    /// not the tyres': recorded drivers turn above it (4.4-5.3 m/s^2 in one
    /// of the real-traffic files), and such an ego is planned back within
    /// the limit at the steering rate.
    /// Braking below `accel_min` and a speed above the input's speed limit
    /// are planned (the plan brakes back; neither reverses nor gains speed
    /// beyond what releasing the ego's acceleration at the jerk limit
    /// gives).
    pub fn validate_for(&self, params: &Params) -> Status {
        let st = self.validate();
        if st != Status::Ok {
            return st;
        }
        let m = &params.mpc;
        let band = L2C_EGO_LIMIT_RELATIVE;
        if self.a > m.accel_max + band * (m.accel_max - m.accel_min) {
            return Status::ErrEgoAccel;
        }
        if self.steer.abs() > m.steer_max * (1.0 + band) {
            return Status::ErrEgoSteer;
        }
        let lateral = self.v * self.v * libm::tan(self.steer.abs()) / params.vehicle.wheelbase;
        if !(lateral <= m.lateral_accel_max * (1.0 + L2C_EGO_LATERAL_RELATIVE)) {
            return Status::ErrEgoLateralAccel;
        }
        Status::Ok
    }
}

/// Counters of what the extraction did.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ManeuverStats {
    /// Obstacle-steps rejected by the cheap distance bound before projection.
    pub rejected_far: u32,
    /// Obstacle-steps projected whose closest point was beyond the lateral threshold.
    pub ignored_beyond_threshold: u32,
    /// Obstacle-steps that constrained the maneuver.
    pub considered: u32,
    /// Obstacle samples projected in total.
    pub projected_samples: u32,
    /// Samples that bounded a tube.
    pub lateral_samples: u32,
    /// Samples that gave a longitudinal bound.
    pub longitudinal_samples: u32,
    /// Longitudinal samples dropped because they overlap the deciding footprint.
    pub dropped_overlapping: u32,
    /// Map stations whose drivable width is below `min_tube_width`.
    pub narrow_map_stations: u32,
    /// Tube knots narrower than `min_tube_width` after fitting (all steps).
    pub narrow_tube_knots: u32,
    /// Steps at which s_lower > s_upper (the MPC's slack decides).
    pub crossed_bounds: u32,
    /// Tube QP iterations, all tubes.
    pub tube_qp_iterations: u32,
    /// Tube QPs that did not report `Solved`.
    pub tube_qp_failures: u32,
    /// Obstacle-steps whose hull equals the same obstacle's at the step
    /// before (bit for bit), whose projection was reused.
    pub reused_obstacle_steps: u32,
    /// Hard tubes whose bounds equal the step before's (bit for bit), whose
    /// fit was reused (no QP).
    pub reused_tubes: u32,
    /// Obstacles the ego stays behind (their longitudinal points bound the
    /// front bumper from above), decided once per obstacle.
    pub obstacles_behind: u32,
    /// Obstacles the ego stays ahead of (lower bounds on the rear bumper).
    pub obstacles_ahead: u32,
    /// Obstacle-steps whose upper bound lay closer than the ego's hardest
    /// stop allows: the bound was moved to that stop (the ego brakes as hard
    /// as it can; the scene forces what is left).
    pub clamped_upper_steps: u32,
    /// Obstacle-steps whose lower bound lay beyond what the ego can reach
    /// at full acceleration: dropped from that step on (an actor faster than
    /// the ego from behind is not something it can stay ahead of).
    pub dropped_lower_steps: u32,
    /// Map-narrowing and narrow-tube bounds (per step and station) that the
    /// ego cannot meet from its state (an upper bound before its hardest
    /// stop, a lower bound beyond its reach): dropped; the tubes still bound
    /// the narrow stretch laterally.
    pub dropped_narrow_bounds: u32,
    /// Always 0 (keeps the struct free of padding bytes).
    pub reserved: u32,
}

/// Index of the four tubes: the left hard tube, row 0 of `tubes` in
/// `l2c_maneuver` (indices 2 and 3, the soft tubes, are derived from rows 0
/// and 1 as documented there).
pub const L2C_TUBE_LEFT_HARD: usize = 0;
/// Right hard tube, row 1 of `tubes`.
pub const L2C_TUBE_RIGHT_HARD: usize = 1;
/// Left soft tube (not stored: derived from the hard tubes, see `tubes`).
pub const L2C_TUBE_LEFT_SOFT: usize = 2;
/// Right soft tube (not stored: derived from the hard tubes).
pub const L2C_TUBE_RIGHT_SOFT: usize = 3;

/// The maneuver the MPC solves, as returned by `l2c_extract_maneuver`.
/// Arrays indexed `[k]` are on the time grid t_k = k dt; tube arrays are
/// `[k][j]` at knots s_j = j `knot_spacing`.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Maneuver {
    /// 1 when the maneuver is complete and valid.
    pub valid: u32,
    /// The `Configuration` used.
    pub configuration: u32,
    /// 1 when longitudinal bounds were decided at the reference position
    /// (stay-ahead); 0 for stay-behind (also when stay-ahead was asked for a path).
    pub stay_ahead: u32,
    /// Always 0 (keeps the struct free of padding bytes).
    pub reserved: u32,
    /// Which workspace state made the maneuver (set by
    /// `l2c_extract_maneuver` and `l2c_plan`: a fingerprint of the
    /// workspace's baseline mixed with its count of `l2c_update_params`
    /// calls): `l2c_solve_mpc` accepts the maneuver only on a workspace
    /// that holds that baseline, bit for bit, after as many parameter
    /// updates (not after a refit to another sketch, not after new
    /// parameters, not on a workspace fitted to another sketch); 0 from
    /// the Rust API.
    pub workspace_stamp: u64,
    /// Time step [s].
    pub dt: Real,
    /// The ego rear axle in spline space at t = 0.
    pub ego: FrenetPoint,
    /// Ego heading relative to the baseline tangent at its projection [rad].
    pub ego_heading_error: Real,
    /// Speed limit [m/s] as given.
    pub speed_limit: Real,
    /// 1 when the sketch has timestamps and references were computed.
    pub has_references: u32,
    /// 1 when the configuration tracks the references (MPC cost term on).
    pub tracking: u32,
    /// Progress reference s_ref(t_k) [m].
    pub s_ref: [Real; L2C_TIME_POINTS],
    /// Speed reference v_ref(t_k) [m/s].
    pub v_ref: [Real; L2C_TIME_POINTS],
    /// Acceleration reference a_ref(t_k) [m/s^2].
    pub a_ref: [Real; L2C_TIME_POINTS],
    /// Lower bound on the rear bumper's arc length s_rear(t_k) [m].
    pub s_lower: [Real; L2C_TIME_POINTS],
    /// Upper bound on the front bumper's arc length s_front(t_k) [m].
    pub s_upper: [Real; L2C_TIME_POINTS],
    /// Source code of `s_lower[k]` (`L2C_SOURCE_*`).
    pub lower_source: [u32; L2C_TIME_POINTS],
    /// Source code of `s_upper[k]`.
    pub upper_source: [u32; L2C_TIME_POINTS],
    /// Number of tube knots.
    pub knot_count: u32,
    /// Always 0 (keeps the struct free of padding bytes).
    pub reserved_knots: u32,
    /// Knot spacing [m].
    pub knot_spacing: Real,
    /// Clearance of the soft tubes inside the hard ones [m] (the parameter
    /// `soft_clearance` used for this maneuver).
    pub soft_clearance: Real,
    /// Hard tubes `[k][tube][j]`: lateral offset n [m] of the left
    /// (`L2C_TUBE_LEFT_HARD`) and right (`L2C_TUBE_RIGHT_HARD`) boundary at
    /// knot j; the right tube is signed (negative to the right);
    /// +-INFINITY when unconstrained. Entries from `knot_count` on are 0.
    ///
    /// The soft tubes are not stored: they are the hard tubes moved
    /// `soft_clearance` inwards, but never past the hard tube's midline
    /// m = (left + right) / 2: at knot j, left soft = max(left - c, m),
    /// right soft = min(right + c, m), c = `soft_clearance`. Infinite hard
    /// values stay infinite (an unconstrained side's soft tube is
    /// +-INFINITY): apply this formula to get the soft tubes.
    pub tubes: [[[Real; L2C_MAX_TUBE_KNOTS]; 2]; L2C_TIME_POINTS],
    /// The per-knot bounds the hard tubes were fitted to `[k][side][j]`
    /// (side 0 left: n <= bound; side 1 right: n >= bound, signed): the
    /// lateral threshold, the map and the obstacle samples, before the QP.
    pub tube_bound: [[[Real; L2C_MAX_TUBE_KNOTS]; 2]; L2C_TIME_POINTS],
    /// Source code (`L2C_SOURCE_*`) of the hard tube bound at each knot
    /// `[k][side][j]`, side 0 left, 1 right. Every code fits 16 bits:
    /// `L2C_SOURCE_OBSTACLE + L2C_MAX_OBSTACLES` < 65536.
    pub tube_source: [[[u16; L2C_MAX_TUBE_KNOTS]; 2]; L2C_TIME_POINTS],
    /// Counters.
    pub stats: ManeuverStats,
}

// No padding bytes: the size is the sum of the fields' sizes.
const _: () = {
    use core::mem::size_of;
    const T: usize = L2C_TIME_POINTS;
    const J: usize = L2C_MAX_TUBE_KNOTS;
    let real = size_of::<Real>();
    let fields = 4 * 4 + 8 // valid, configuration, stay_ahead, reserved, workspace_stamp
        + real + size_of::<FrenetPoint>() + 2 * real // dt, ego, heading error, speed limit
        + 2 * 4 // has_references, tracking
        + 5 * T * real + 2 * T * 4 // references, bounds, sources
        + 2 * 4 + 2 * real // knot_count, reserved_knots, knot_spacing, soft_clearance
        + 2 * (T * 2 * J * real) // tubes, tube_bound
        + T * 2 * J * 2 // tube_source
        + size_of::<ManeuverStats>();
    assert!(size_of::<Maneuver>() == fields);
    assert!(size_of::<ManeuverStats>() == 20 * 4);
};

/// Scratch memory of the extraction (internal; all-zero bytes are a valid value).
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct ManeuverScratch {
    /// One obstacle's samples at one step.
    pub samples: ObstacleSamples,
    /// Map rays.
    pub rays: RaySamples,
    /// Static per-knot bounds from the map, (left distance, right distance) [m].
    pub map_bound: [[Real; L2C_MAX_TUBE_KNOTS]; 2],
    /// Per-knot bounds (left, right distance) [m] of the latest step whose
    /// tubes were fitted (a step with equal bounds reuses its tubes).
    pub previous_bound: [[Real; L2C_MAX_TUBE_KNOTS]; 2],
    /// Indices (into `rays`) of map stations narrower than `min_tube_width`.
    pub narrow_station: [u16; crate::config::L2C_MAX_RAY_SAMPLES],
    /// Lowest front-bumper arc length the ego can have at t_k [m] (its
    /// hardest stop, `reach::braking_distance`).
    pub front_min: [Real; L2C_TIME_POINTS],
    /// Highest rear-bumper arc length the ego can have at t_k [m] (full
    /// acceleration, `reach::accelerating_distance`).
    pub rear_max: [Real; L2C_TIME_POINTS],
    /// The QP of one tube.
    pub problem: TubeProblem,
    /// Its solution.
    pub solution: TubeSolution,
    /// Initial working set of each tube QP (`tubes::fit_step_tubes`); rows
    /// 0 and 1 are used, the hard tubes'.
    pub warm: [[u8; L2C_MAX_TUBE_KNOTS]; 4],
}

impl ManeuverScratch {
    /// Zeroed scratch.
    pub const ZEROED: ManeuverScratch = ManeuverScratch {
        samples: ObstacleSamples::EMPTY,
        rays: RaySamples::zeroed(),
        map_bound: [[0.0; L2C_MAX_TUBE_KNOTS]; 2],
        previous_bound: [[0.0; L2C_MAX_TUBE_KNOTS]; 2],
        narrow_station: [0; crate::config::L2C_MAX_RAY_SAMPLES],
        front_min: [0.0; L2C_TIME_POINTS],
        rear_max: [0.0; L2C_TIME_POINTS],
        problem: TubeProblem::new(0, crate::tube_qp::BoundSide::Upper),
        solution: TubeSolution::zeroed(),
        warm: [[0; L2C_MAX_TUBE_KNOTS]; 4],
    };
}

impl Maneuver {
    /// An invalid, all-zero maneuver.
    pub const ZEROED: Maneuver = Maneuver {
        valid: 0,
        configuration: 0,
        stay_ahead: 0,
        reserved: 0,
        workspace_stamp: 0,
        dt: 0.0,
        ego: FrenetPoint {
            p: 0.0,
            s: 0.0,
            n: 0.0,
            domain: 0,
            reserved: 0,
        },
        ego_heading_error: 0.0,
        speed_limit: 0.0,
        has_references: 0,
        tracking: 0,
        s_ref: [0.0; L2C_TIME_POINTS],
        v_ref: [0.0; L2C_TIME_POINTS],
        a_ref: [0.0; L2C_TIME_POINTS],
        s_lower: [0.0; L2C_TIME_POINTS],
        s_upper: [0.0; L2C_TIME_POINTS],
        lower_source: [0; L2C_TIME_POINTS],
        upper_source: [0; L2C_TIME_POINTS],
        knot_count: 0,
        reserved_knots: 0,
        knot_spacing: 0.0,
        soft_clearance: 0.0,
        tubes: [[[0.0; L2C_MAX_TUBE_KNOTS]; 2]; L2C_TIME_POINTS],
        tube_bound: [[[0.0; L2C_MAX_TUBE_KNOTS]; 2]; L2C_TIME_POINTS],
        tube_source: [[[0; L2C_MAX_TUBE_KNOTS]; 2]; L2C_TIME_POINTS],
        stats: ManeuverStats {
            rejected_far: 0,
            ignored_beyond_threshold: 0,
            considered: 0,
            projected_samples: 0,
            lateral_samples: 0,
            longitudinal_samples: 0,
            dropped_overlapping: 0,
            narrow_map_stations: 0,
            narrow_tube_knots: 0,
            crossed_bounds: 0,
            tube_qp_iterations: 0,
            tube_qp_failures: 0,
            reused_obstacle_steps: 0,
            reused_tubes: 0,
            obstacles_behind: 0,
            obstacles_ahead: 0,
            clamped_upper_steps: 0,
            dropped_lower_steps: 0,
            dropped_narrow_bounds: 0,
            reserved: 0,
        },
    };

    /// Arc length of knot j [m].
    pub fn knot_s(&self, j: usize) -> Real {
        j as Real * self.knot_spacing
    }

    /// Value at knot j of tube `tube` (`L2C_TUBE_*`) at step k: a stored hard
    /// tube, or a soft tube derived as documented at `tubes`. None when k, j
    /// or `tube` is out of range.
    pub fn tube_knot(&self, k: usize, tube: usize, j: usize) -> Option<Real> {
        let rows = self.tubes.get(k)?;
        let l = *rows.get(L2C_TUBE_LEFT_HARD)?.get(j)?;
        let r = *rows.get(L2C_TUBE_RIGHT_HARD)?.get(j)?;
        // (f64::max / min ignore the NaN midline of an unconstrained knot,
        // +INFINITY and -INFINITY: the soft tube stays infinite.)
        match tube {
            L2C_TUBE_LEFT_HARD => Some(l),
            L2C_TUBE_RIGHT_HARD => Some(r),
            L2C_TUBE_LEFT_SOFT => Some((l - self.soft_clearance).max(0.5 * (l + r))),
            L2C_TUBE_RIGHT_SOFT => Some((r + self.soft_clearance).min(0.5 * (l + r))),
            _ => None,
        }
    }

    /// Piecewise-linear value of tube `tube` (`L2C_TUBE_*`, hard or soft) at
    /// step k and arc length s [m] (clamped to the knot range); 0 when k or
    /// `tube` is out of range. Between two equal knot values (also two
    /// infinite ones) the value is that value.
    pub fn tube_at(&self, k: usize, tube: usize, s: Real) -> Real {
        let n = (self.knot_count as usize).min(L2C_MAX_TUBE_KNOTS);
        if n == 0 || !(self.knot_spacing > 0.0) || tube > L2C_TUBE_RIGHT_SOFT {
            return 0.0;
        }
        let pos = (s / self.knot_spacing).clamp(0.0, (n - 1) as Real);
        let j = (pos as usize).min(n.saturating_sub(2));
        let w = pos - j as Real;
        let a = match self.tube_knot(k, tube, j) {
            Some(a) => a,
            None => return 0.0,
        };
        let b = self.tube_knot(k, tube, j + 1).unwrap_or(a);
        if w == 0.0 || a == b {
            a
        } else {
            a + (b - a) * w
        }
    }
}

/// What the extraction reads besides the baseline and the parameters.
#[derive(Clone, Copy, Debug)]
pub struct ManeuverInput<'a> {
    /// The ego state at t = 0.
    pub ego: EgoState,
    /// Speed limit [m/s], >= 0.
    pub speed_limit: Real,
    /// Dynamic obstacles (predictions on the time grid), at most
    /// `L2C_MAX_OBSTACLES`; the bound source of obstacle i is
    /// `L2C_SOURCE_OBSTACLE + i`.
    pub obstacles: &'a [Obstacle],
    /// The drivable map, if any.
    pub map: Option<RasterView<'a>>,
}

/// The side of an obstacle the ego keeps to, decided once per obstacle at
/// its first step with longitudinal points.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum LongitudinalSide {
    /// Not decided yet (no longitudinal points so far, or only points
    /// overlapping the ego's footprint at t = 0).
    Undecided,
    /// The ego stays behind: upper bounds on the front bumper.
    Behind,
    /// The ego stays ahead: lower bounds on the rear bumper.
    Ahead,
}

/// One obstacle's longitudinal state over the horizon.
#[derive(Clone, Copy, Debug)]
struct ObstacleLongitudinal {
    /// The side decided.
    side: LongitudinalSide,
    /// False once a lower bound was out of the ego's reach (the rest of the
    /// horizon's lower bounds of this obstacle are dropped).
    lower_alive: bool,
}

/// The ego's footprints and reach that decide longitudinal bounds at one step.
#[derive(Clone, Copy, Debug)]
struct StepFootprint {
    /// Deciding footprint (rear, front) for moving obstacles [m]: the
    /// footprint at the reference (stay-ahead) or carried forward at the
    /// current speed (stay-behind; the initial footprint at t = 0).
    moving: (Real, Real),
    /// Deciding footprint for static bounds (map narrowing, narrow tubes):
    /// the reference's (stay-ahead) or the initial one (stay-behind).
    fixed: (Real, Real),
    /// Lowest reachable front bumper and highest reachable rear bumper.
    front_min: Real,
    /// See `front_min`.
    rear_max: Real,
}

/// Tightens the upper bound of step k to `bound` (first source wins ties).
fn set_upper(out: &mut Maneuver, k: usize, bound: Real, source: u32) {
    if let (Some(u), Some(src)) = (out.s_upper.get_mut(k), out.upper_source.get_mut(k)) {
        if bound < *u {
            *u = bound;
            *src = source;
        }
    }
}

/// Tightens the lower bound of step k to `bound`.
fn set_lower(out: &mut Maneuver, k: usize, bound: Real, source: u32) {
    if let (Some(l), Some(src)) = (out.s_lower.get_mut(k), out.lower_source.get_mut(k)) {
        if bound > *l {
            *l = bound;
            *src = source;
        }
    }
}

/// A static longitudinal bound (a narrow map station or tube knot at arc
/// length s) at step k: ahead of the deciding footprint it bounds the front
/// bumper, behind it the rear bumper, overlapping it nothing; a bound the
/// ego cannot meet from its state is dropped (counted).
fn bound_static(
    s: Real,
    at: &StepFootprint,
    margin: Real,
    k: usize,
    source: u32,
    out: &mut Maneuver,
) {
    let (rear, front) = at.fixed;
    if s >= front {
        if s - margin >= at.front_min {
            set_upper(out, k, s - margin, source);
            out.stats.longitudinal_samples += 1;
        } else {
            out.stats.dropped_narrow_bounds += 1;
        }
    } else if s <= rear {
        if s + margin <= at.rear_max {
            set_lower(out, k, s + margin, source);
            out.stats.longitudinal_samples += 1;
        } else {
            out.stats.dropped_narrow_bounds += 1;
        }
    } else {
        out.stats.dropped_overlapping += 1;
    }
}

/// An obstacle's longitudinal points at step k, spanning arc lengths
/// [lo, hi] (`count` points). The first step with points decides the side
/// against the moving footprint: wholly ahead -> behind it, wholly behind
/// -> ahead of it, overlapping -> by the midpoints (at t = 0 an overlap
/// is the ego's own position: those points are dropped and the decision
/// waits). Then: behind -> front bumper <= lo - margin, moved to the
/// ego's hardest stop where that is closer (clamped, counted); ahead ->
/// rear bumper >= hi + margin while the ego can reach it at full
/// acceleration, dropped from the first step it cannot.
#[allow(clippy::too_many_arguments)]
fn bound_obstacle(
    (lo, hi, count): (Real, Real, u32),
    at: &StepFootprint,
    state: &mut ObstacleLongitudinal,
    margin: Real,
    k: usize,
    source: u32,
    out: &mut Maneuver,
) {
    if state.side == LongitudinalSide::Undecided {
        let (rear, front) = at.moving;
        state.side = if lo >= front {
            LongitudinalSide::Behind
        } else if hi <= rear {
            LongitudinalSide::Ahead
        } else if k == 0 {
            LongitudinalSide::Undecided
        } else if lo + hi >= rear + front {
            LongitudinalSide::Behind
        } else {
            LongitudinalSide::Ahead
        };
        match state.side {
            LongitudinalSide::Behind => out.stats.obstacles_behind += 1,
            LongitudinalSide::Ahead => out.stats.obstacles_ahead += 1,
            LongitudinalSide::Undecided => {
                out.stats.dropped_overlapping += count;
                return;
            }
        }
    }
    out.stats.longitudinal_samples += count;
    match state.side {
        LongitudinalSide::Behind => {
            let bound = lo - margin;
            if bound >= at.front_min {
                set_upper(out, k, bound, source);
            } else {
                out.stats.clamped_upper_steps += 1;
                set_upper(out, k, at.front_min, source);
            }
        }
        LongitudinalSide::Ahead => {
            let bound = hi + margin;
            if state.lower_alive && bound <= at.rear_max {
                set_lower(out, k, bound, source);
            } else {
                state.lower_alive = false;
                out.stats.dropped_lower_steps += 1;
            }
        }
        LongitudinalSide::Undecided => {}
    }
}

/// Largest distance [m] between the ego and its spline-space point mapped
/// back to the map frame before the global projection is tried.
const EGO_ROUND_TRIP: Real = 1e-6;

/// Checks everything of `input` (and `params`) that the extraction reads
/// besides the baseline, without writing anything: the parameters, the ego
/// state, the speed limit (finite, in [0, 100] m/s) and the obstacles
/// (count, class, hull point counts, coordinates). A caller that refits
/// the baseline before extracting runs this first, so that an input error
/// leaves its previous baseline in place.
pub fn validate_input(params: &Params, input: &ManeuverInput) -> Status {
    let st = params.validate();
    if st != Status::Ok {
        return st;
    }
    let st = input.ego.validate_for(params);
    if st != Status::Ok {
        return st;
    }
    if !input.speed_limit.is_finite() {
        return Status::ErrNonFinite;
    }
    if !(0.0..=100.0).contains(&input.speed_limit) {
        return Status::ErrOutOfRange;
    }
    validate_obstacles(input.obstacles)
}

/// Extracts the maneuver from a fitted baseline (Sec. III-B to III-E).
///
/// On an input error nothing is written to `out`; on success `out.valid` is 1.
pub fn extract_maneuver(
    baseline: &Baseline,
    params: &Params,
    input: &ManeuverInput,
    scratch: &mut ManeuverScratch,
    out: &mut Maneuver,
) -> Status {
    let st = validate_input(params, input);
    if st != Status::Ok {
        return st;
    }
    if !baseline.is_valid() {
        return Status::ErrInvalidBaseline;
    }
    let config = match Configuration::from_u32(params.maneuver.configuration) {
        Some(c) => c,
        None => return Status::ErrInvalidParams,
    };
    // The ego in spline space, from where the fit placed it (the ego's own
    // progress for a fit from the ego, else the first waypoint's), so a
    // looping sketch cannot capture the ego elsewhere. An ego off either
    // end of the baseline's domain has no plan on it.
    // The ego is the plan's point 0, so its projection runs every circle
    // step the capacity allows (converged steps change nothing), and a
    // round trip that misses the ego by more than `EGO_ROUND_TRIP` falls
    // back to the global projection when that one is closer.
    let (ex, ey) = (input.ego.x, input.ego.y);
    let iterations = crate::config::L2C_MAX_PROJECTION_ITERATIONS;
    let mut ego = baseline.refine(ex, ey, baseline.report.ego_p, iterations);
    let miss = |f: &FrenetPoint| {
        let (x, y) = baseline.to_cartesian(f.s, f.n);
        libm::sqrt((x - ex) * (x - ex) + (y - ey) * (y - ey))
    };
    if !(miss(&ego) <= EGO_ROUND_TRIP) {
        let global = baseline.project(ex, ey, iterations);
        if global.domain == crate::frenet::DomainFlag::Inside as u32 && miss(&global) < miss(&ego) {
            ego = global;
        }
    }
    if ego.domain != crate::frenet::DomainFlag::Inside as u32 || ego.s < params.vehicle.rear_length
    {
        return Status::ErrSketchNotConnected;
    }
    out.valid = 0;
    let st = extract_validated(baseline, params, config, input, ego, scratch, out);
    if st == Status::Ok {
        out.valid = 1;
    }
    st
}

fn extract_validated(
    baseline: &Baseline,
    params: &Params,
    config: Configuration,
    input: &ManeuverInput,
    ego: FrenetPoint,
    scratch: &mut ManeuverScratch,
    out: &mut Maneuver,
) -> Status {
    let mp = &params.maneuver;
    let veh = &params.vehicle;
    out.stats = ManeuverStats::default();
    out.configuration = config as u32;
    out.dt = mp.dt;
    out.speed_limit = input.speed_limit;
    out.soft_clearance = mp.soft_clearance;
    out.ego = ego;
    let tangent = baseline.point_at_p(ego.p);
    out.ego_heading_error = wrap_angle(input.ego.heading - tangent.heading);

    // References (always computed for a trajectory; the configuration only
    // switches their cost on).
    let has_refs = references::tracking_references(
        baseline,
        (ego.s, input.ego.v),
        mp.dt,
        &mut out.s_ref,
        &mut out.v_ref,
        &mut out.a_ref,
    );
    out.has_references = u32::from(has_refs);
    out.tracking = u32::from(has_refs && config.tracks());
    let stay_ahead = has_refs && config.stays_ahead();
    out.stay_ahead = u32::from(stay_ahead);

    // Longitudinal bounds start at the valid domain.
    out.s_lower = [0.0; L2C_TIME_POINTS];
    out.s_upper = [baseline.length; L2C_TIME_POINTS];
    out.lower_source = [L2C_SOURCE_DOMAIN; L2C_TIME_POINTS];
    out.upper_source = [L2C_SOURCE_DOMAIN; L2C_TIME_POINTS];

    // Tube knots over [0, length].
    let mut spacing = mp.tube_knot_spacing;
    let max_intervals = (L2C_MAX_TUBE_KNOTS - 1) as Real;
    if baseline.length / spacing > max_intervals {
        spacing = baseline.length / max_intervals;
    }
    let knots = ((baseline.length / spacing) as usize + 1).clamp(2, L2C_MAX_TUBE_KNOTS);
    out.knot_spacing = spacing;
    out.knot_count = knots as u32;

    let cap = mp.lateral_threshold;
    let front0 = ego.s + veh.front_length;
    let rear0 = ego.s - veh.rear_length;

    // Static bounds from the map rays (Sec. III-C).
    scratch.map_bound = [[Real::INFINITY; L2C_MAX_TUBE_KNOTS]; 2];
    let mut narrow_count = 0usize;
    if config.uses_map() {
        if let Some(map) = input.map.as_ref() {
            // Stations every half cell: between two neighbouring rays (gap g
            // <= resolution while |kappa| * range <= 1) no cell fits, and a
            // cell corner reaches at most g / 2 < g closer than the nearer of
            // the two hits, so every distance is reduced by the effective
            // station spacing (and the rays look that much farther).
            let spacing_rays = mp.ray_spacing.min(0.5 * map.resolution());
            let st = cast_baseline_rays(
                baseline,
                map,
                spacing_rays,
                cap + map.resolution(),
                &mut scratch.rays,
            );
            if st != Status::Ok {
                return st;
            }
            let rays = &scratch.rays;
            let margin = rays.spacing.max(0.5 * map.resolution());
            let count = rays.len();
            for i in 0..count {
                let (s, l, r) = (rays.s[i], rays.left[i] - margin, rays.right[i] - margin);
                if l + r < mp.min_tube_width {
                    // Too narrow to pass: a longitudinal bound at this station
                    // (the tube is still bounded, so it never covers the cells).
                    if let Some(slot) = scratch.narrow_station.get_mut(narrow_count) {
                        *slot = u16::try_from(i).unwrap_or(u16::MAX);
                        narrow_count += 1;
                    }
                }
                tubes::bound_window(&mut scratch.map_bound[0], s, l.max(0.0), spacing, knots);
                tubes::bound_window(&mut scratch.map_bound[1], s, r.max(0.0), spacing, knots);
            }
            out.stats.narrow_map_stations = narrow_count as u32;
        }
    }

    // Per-knot bounds of every step start from the cap and the map; they
    // are distances (side 0 left, side 1 right, both >= 0) until the step's
    // tubes are fitted, which stores the right side signed.
    // (Step 0 is filled, the other steps are copies of it.)
    if let (Some((bounds, other_bounds)), Some((sources, other_sources))) = (
        out.tube_bound.split_first_mut(),
        out.tube_source.split_first_mut(),
    ) {
        for side in 0..2 {
            for j in 0..L2C_MAX_TUBE_KNOTS {
                let m = scratch.map_bound[side][j];
                let (b, src) = if m < cap {
                    (m, L2C_SOURCE_MAP)
                } else {
                    (cap, L2C_SOURCE_NONE)
                };
                bounds[side][j] = b;
                sources[side][j] = source16(src);
            }
        }
        for b in other_bounds.iter_mut() {
            *b = *bounds;
        }
        for o in other_sources.iter_mut() {
            *o = *sources;
        }
    }
    // The ego's reach (Sec. III-D bounds must be meetable from its state).
    reach::braking_distance(
        input.ego.v,
        input.ego.a,
        &params.mpc,
        mp.dt,
        &mut scratch.front_min,
    );
    reach::accelerating_distance(
        input.ego.v,
        input.ego.a,
        input.speed_limit,
        &params.mpc,
        mp.dt,
        &mut scratch.rear_max,
    );
    for (f, r) in scratch
        .front_min
        .iter_mut()
        .zip(scratch.rear_max.iter_mut())
    {
        *f += front0;
        *r += rear0;
    }
    // Deciding footprints at step k (see `StepFootprint`).
    let (ego_v, dt) = (input.ego.v, mp.dt);
    let footprint = |k: usize, out: &Maneuver, scratch: &ManeuverScratch| {
        let reference = if stay_ahead {
            out.s_ref
                .get(k)
                .map(|&s| (s - veh.rear_length, s + veh.front_length))
        } else {
            None
        };
        let carried = ego_v * dt * k as Real;
        StepFootprint {
            moving: reference.unwrap_or((rear0 + carried, front0 + carried)),
            fixed: reference.unwrap_or((rear0, front0)),
            front_min: scratch.front_min.get(k).copied().unwrap_or(front0),
            rear_max: scratch.rear_max.get(k).copied().unwrap_or(rear0),
        }
    };
    // Every step sees the bounds in the same order as a step-by-step pass
    // would apply them (narrow map stations, then the obstacles in input
    // order, then the narrow tube knots); ties keep the first source, so the
    // result does not depend on the loop order.
    for k in 0..L2C_TIME_POINTS {
        let at = footprint(k, out, scratch);
        for i in 0..narrow_count {
            let station = scratch.narrow_station.get(i).copied().unwrap_or(0) as usize;
            let s = scratch.rays.s.get(station).copied().unwrap_or(0.0);
            bound_static(s, &at, mp.longitudinal_margin, k, L2C_SOURCE_MAP, out);
        }
    }

    if config.uses_obstacles() {
        for (i, ob) in input.obstacles.iter().enumerate() {
            let source = L2C_SOURCE_OBSTACLE + i as u32;
            // Warm start: (x, y, p) of the first vertex at the latest step
            // this obstacle was projected.
            let mut warm: Option<(Real, Real, Real)> = None;
            // The previous step's hull and what became of it: a hull equal
            // (bit for bit) to the previous step's gives the same rejection
            // decision and the same samples, which are still in
            // `scratch.samples` (static obstacles are projected once).
            let mut previous: Option<(&HullStep, HullOutcome)> = None;
            // The side (ahead / behind) this obstacle's longitudinal points
            // were first decided on (see `bound_obstacle`).
            let mut state = ObstacleLongitudinal {
                side: LongitudinalSide::Undecided,
                lower_alive: true,
            };
            for (k, hull) in ob.steps.iter().enumerate() {
                if hull.count == 0 {
                    previous = None;
                    continue;
                }
                let outcome = match previous {
                    Some((h, o)) if same_hull(h, hull) => {
                        out.stats.reused_obstacle_steps += 1;
                        o
                    }
                    _ => {
                        let o =
                            project_obstacle_step(baseline, hull, mp, warm, &mut scratch.samples);
                        if o != HullOutcome::Rejected {
                            let xy = scratch.samples.first_xy;
                            warm = Some((xy[0], xy[1], scratch.samples.first_p));
                            out.stats.projected_samples += scratch.samples.count as u32;
                        }
                        o
                    }
                };
                previous = Some((hull, outcome));
                match outcome {
                    HullOutcome::Rejected => {
                        out.stats.rejected_far += 1;
                        continue;
                    }
                    HullOutcome::Beyond => {
                        out.stats.ignored_beyond_threshold += 1;
                        continue;
                    }
                    HullOutcome::Considered => out.stats.considered += 1,
                }
                let at = footprint(k, out, scratch);
                apply_samples(
                    &scratch.samples,
                    mp,
                    &at,
                    &mut state,
                    (spacing, knots),
                    k,
                    source,
                    out,
                );
            }
        }
    }

    let constrained = config.uses_map() || config.uses_obstacles();
    scratch.warm = [[0; L2C_MAX_TUBE_KNOTS]; 4];
    tubes::prepare_problem(params, knots, scratch);
    for k in 0..L2C_TIME_POINTS {
        tubes::fit_step_tubes(params, constrained, knots, k, scratch, out);

        // Tubes narrower than the minimum become longitudinal bounds.
        if constrained {
            let at = footprint(k, out, scratch);
            let tube = match out.tubes.get(k) {
                Some(t) => *t,
                None => continue,
            };
            for j in 0..knots.min(L2C_MAX_TUBE_KNOTS) {
                let width = tube[L2C_TUBE_LEFT_HARD][j] - tube[L2C_TUBE_RIGHT_HARD][j];
                if width < mp.min_tube_width {
                    out.stats.narrow_tube_knots += 1;
                    let s = j as Real * spacing;
                    bound_static(
                        s,
                        &at,
                        mp.longitudinal_margin,
                        k,
                        L2C_SOURCE_NARROW_TUBE,
                        out,
                    );
                }
            }
        }
        if let (Some(l), Some(u)) = (out.s_lower.get(k), out.s_upper.get(k)) {
            if l > u {
                out.stats.crossed_bounds += 1;
            }
        }
    }
    Status::Ok
}

/// A source code as stored in `Maneuver::tube_source` (every code fits: see
/// the assertion at `L2C_SOURCE_OBSTACLE`; obstacle indices are below
/// `L2C_MAX_OBSTACLES`).
fn source16(source: u32) -> u16 {
    u16::try_from(source).unwrap_or(u16::MAX)
}

/// What became of one obstacle at one step.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum HullOutcome {
    /// Rejected by the cheap distance bound (not projected).
    Rejected,
    /// Projected; every sample lies beyond the lateral threshold.
    Beyond,
    /// Projected; the samples constrain the maneuver.
    Considered,
}

/// Whether two hulls have the same points, bit for bit.
fn same_hull(a: &HullStep, b: &HullStep) -> bool {
    let (pa, pb) = (a.valid_points(), b.valid_points());
    pa.len() == pb.len()
        && pa
            .iter()
            .zip(pb)
            .all(|(p, q)| p[0].to_bits() == q[0].to_bits() && p[1].to_bits() == q[1].to_bits())
}

/// Rejects a hull by the cheap distance bound or projects it into `samples`.
fn project_obstacle_step(
    baseline: &Baseline,
    hull: &HullStep,
    mp: &crate::config::ManeuverParams,
    warm: Option<(Real, Real, Real)>,
    samples: &mut ObstacleSamples,
) -> HullOutcome {
    let cap = mp.lateral_threshold;
    // Cheap rejection: hull centre and radius against the sample chunks.
    let pts = hull.valid_points();
    let inv = 1.0 / pts.len() as Real;
    let cx = pts.iter().map(|p| p[0]).sum::<Real>() * inv;
    let cy = pts.iter().map(|p| p[1]).sum::<Real>() * inv;
    let radius = pts
        .iter()
        .map(|p| libm::sqrt((p[0] - cx) * (p[0] - cx) + (p[1] - cy) * (p[1] - cy)))
        .fold(0.0, Real::max);
    if distance_lower_bound(baseline, cx, cy) - radius > cap {
        return HullOutcome::Rejected;
    }
    project_hull(
        baseline,
        hull,
        mp.hull_spacing,
        (mp.longitudinal_threshold, cap),
        warm,
        samples,
    );
    if samples.min_abs_n > cap {
        HullOutcome::Beyond
    } else {
        HullOutcome::Considered
    }
}

/// Applies one obstacle's samples at step k: lateral samples (|n| at
/// least the longitudinal threshold) bound the tube knots of step k
/// (`out.tube_bound[k]`, as distances), the others the bumpers
/// (`bound_obstacle`).
#[allow(clippy::too_many_arguments)]
fn apply_samples(
    samples: &ObstacleSamples,
    mp: &crate::config::ManeuverParams,
    at: &StepFootprint,
    state: &mut ObstacleLongitudinal,
    grid: (Real, usize),
    k: usize,
    source: u32,
    out: &mut Maneuver,
) {
    let (spacing, knots) = grid;
    // Per side: s-range and smallest |n| of the lateral samples.
    let mut range = [(Real::INFINITY, Real::NEG_INFINITY, Real::INFINITY); 2];
    // s-range and count of the longitudinal samples.
    let mut longitudinal = (Real::INFINITY, Real::NEG_INFINITY, 0u32);
    for (s, n) in samples.pairs() {
        if n.abs() < mp.longitudinal_threshold {
            if s < longitudinal.0 {
                longitudinal.0 = s;
            }
            if s > longitudinal.1 {
                longitudinal.1 = s;
            }
            longitudinal.2 += 1;
            continue;
        }
        let side = usize::from(n < 0.0);
        let d = n.abs();
        out.stats.lateral_samples += 1;
        if let (Some(b), Some(o)) = (
            out.tube_bound.get_mut(k).and_then(|b| b.get_mut(side)),
            out.tube_source.get_mut(k).and_then(|o| o.get_mut(side)),
        ) {
            tubes::bound_window_sourced(b, o, s, d, spacing, knots, source16(source));
        }
        // Plain comparisons (finite values; cheaper than f64::min/max).
        let r = &mut range[side];
        if s < r.0 {
            r.0 = s;
        }
        if s > r.1 {
            r.1 = s;
        }
        if d < r.2 {
            r.2 = d;
        }
    }
    if longitudinal.2 > 0 {
        bound_obstacle(
            longitudinal,
            at,
            state,
            mp.longitudinal_margin,
            k,
            source,
            out,
        );
    }
    // Every knot inside the obstacle's s-interval is constrained.
    for (side, r) in range.iter().enumerate() {
        if r.0 <= r.1 {
            if let (Some(b), Some(o)) = (
                out.tube_bound.get_mut(k).and_then(|b| b.get_mut(side)),
                out.tube_source.get_mut(k).and_then(|o| o.get_mut(side)),
            ) {
                tubes::bound_range(b, o, r.0, r.1, r.2, spacing, knots, source16(source));
            }
        }
    }
}

/// Wraps an angle to (-pi, pi].
pub fn wrap_angle(a: Real) -> Real {
    let two_pi = 2.0 * core::f64::consts::PI;
    let mut x = libm::fmod(a + core::f64::consts::PI, two_pi);
    if x < 0.0 {
        x += two_pi;
    }
    x - core::f64::consts::PI
}
