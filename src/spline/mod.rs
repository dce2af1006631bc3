//! The baseline: a 2D quartic cardinal B-spline fitted to the sketch
//! (Sec. II "The baseline", Sec. III-A, supplement "Control point optimization").
//!
//! `p` is the spline parameter (progress, Eq. 1 divides by `dist_max`, so it
//! is not a length); `s` is arc length in metres from the start of the valid
//! domain p = 1.5. Every stage after this one works in `s`.

pub mod anchor;
pub mod arclength;
pub mod banded;
pub mod basis;
pub mod fit;
pub mod segments;

use crate::config::{
    L2C_ARC_TABLE_LEN, L2C_BASIS_FUNCTIONS, L2C_MAX_CONTROL_POINTS, L2C_MAX_FIT_POINTS,
    L2C_MAX_PROJECTION_SAMPLES, L2C_MAX_SPLINE_UNITS, L2C_MAX_WAYPOINTS,
};
use crate::frenet::L2C_MAX_PROJECTION_CHUNKS;
use crate::sketch::Sketch;
use crate::Real;
use basis::ACTIVE;

/// Start of the valid domain of every baseline, in progress units.
pub const P_MIN: Real = 1.5;

/// Where the direction of the baseline extension behind the first waypoint came from.
#[repr(u32)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ExtensionDirection {
    /// The ego heading passed to the fit.
    EgoHeading = 0,
    /// The direction of the sketch's first segment.
    FirstSegment = 1,
    /// The +x axis of the map (a stationary sketch without ego heading).
    MapXAxis = 2,
}

/// What the fit did, for users and tests.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FitReport {
    /// Control point spacing actually used [m]: `dist_max`, or larger when
    /// the sketch is too long for `L2C_MAX_CONTROL_POINTS` at `dist_max`.
    pub effective_dist_max: Real,
    /// 1 when `effective_dist_max > dist_max` (spacing was stretched).
    pub stretched: u32,
    /// Number of sketch waypoints merged into their predecessor (closer than `merge_distance`).
    pub merged_waypoints: u32,
    /// Number of synthetic points of the extension behind the first waypoint.
    pub extension_points: u32,
    /// Number of points in the least-squares fit (distinct waypoints + extension).
    pub fit_points: u32,
    /// Source of the extension direction, an `ExtensionDirection` value
    /// (0 ego heading, 1 first segment, 2 map +x axis).
    pub extension_direction: u32,
    /// How the ego was placed on the baseline: `L2C_EGO_NOT_GIVEN` (fit
    /// without an ego state), `L2C_EGO_ON_SKETCH` (the sketch passes the
    /// ego) or `L2C_EGO_CONNECTED` (the sketch starts ahead of the ego and
    /// the baseline connects the ego to its first waypoint).
    pub ego_connection: u32,
    /// Progress p of the first sketch waypoint (Eq. 1, shifted into the domain).
    pub first_waypoint_p: Real,
    /// Arc length s of the first sketch waypoint along the baseline [m].
    pub first_waypoint_s: Real,
    /// Largest distance between a fit point and the spline at its progress [m].
    pub max_residual: Real,
    /// Root-mean-square of those distances [m].
    pub rms_residual: Real,
    /// Progress p where the ego lies (the start of its projection); the
    /// first waypoint's progress when no ego was given.
    pub ego_p: Real,
    /// Arc length s at `ego_p` [m].
    pub ego_s: Real,
    /// Number of synthetic points connecting the ego to the first waypoint
    /// (0 unless `ego_connection` is `L2C_EGO_CONNECTED`).
    pub connection_points: u32,
    /// Always 0 (keeps the struct free of padding bytes).
    pub reserved: u32,
    /// Length of the continuation beyond the last waypoint [m] (0 without
    /// an ego state or for a stationary sketch).
    pub end_extension: Real,
}

/// `l2c_fit_report.ego_connection`: the fit had no ego state (`l2c_fit_baseline`).
pub const L2C_EGO_NOT_GIVEN: u32 = 0;
/// `l2c_fit_report.ego_connection`: the sketch passes within the lateral
/// threshold of the ego; the ego lies on the fitted sketch.
pub const L2C_EGO_ON_SKETCH: u32 = 1;
/// `l2c_fit_report.ego_connection`: the sketch starts ahead of the ego; the
/// baseline runs from behind the ego through it to the first waypoint.
pub const L2C_EGO_CONNECTED: u32 = 2;

impl Default for FitReport {
    fn default() -> Self {
        FitReport {
            effective_dist_max: 0.0,
            stretched: 0,
            merged_waypoints: 0,
            extension_points: 0,
            fit_points: 0,
            extension_direction: ExtensionDirection::FirstSegment as u32,
            ego_connection: L2C_EGO_NOT_GIVEN,
            first_waypoint_p: 0.0,
            first_waypoint_s: 0.0,
            max_residual: 0.0,
            rms_residual: 0.0,
            ego_p: 0.0,
            ego_s: 0.0,
            connection_points: 0,
            reserved: 0,
            end_extension: 0.0,
        }
    }
}

/// Scratch memory of the fit (internal; contents are meaningless to callers).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FitScratch {
    /// Lower band of the normal matrix, `band[i][k] = A[i][i-k]`, 5 wide.
    pub band: [[Real; L2C_BASIS_FUNCTIONS]; L2C_MAX_CONTROL_POINTS],
    /// Fit point x [m].
    pub x: [Real; L2C_MAX_FIT_POINTS],
    /// Fit point y [m].
    pub y: [Real; L2C_MAX_FIT_POINTS],
    /// Fit point progress.
    pub p: [Real; L2C_MAX_FIT_POINTS],
}

/// A fitted baseline with everything precomputed for evaluation and projection.
///
/// Owned by the caller (place it in static memory on an MCU: it is about
/// 50 KiB); written only by `l2c_fit_baseline`, read by everything else.
/// Treat every field as read-only; fields documented as internal may change
/// between versions.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Baseline {
    /// 1 when the baseline holds a successful fit, 0 otherwise.
    pub valid: u32,
    /// Number of control points N, 5..=`L2C_MAX_CONTROL_POINTS`.
    pub n_ctrl: u32,
    /// Control point x [m], entries 0..N.
    pub ctrl_x: [Real; L2C_MAX_CONTROL_POINTS],
    /// Control point y [m], entries 0..N.
    pub ctrl_y: [Real; L2C_MAX_CONTROL_POINTS],
    /// Start of the valid domain in progress (always 1.5).
    pub p_min: Real,
    /// End of the valid domain in progress (N - 2.5).
    pub p_max: Real,
    /// Arc length of the whole valid domain [m]; s runs over [0, length].
    pub length: Real,
    /// What the fit did.
    pub report: FitReport,
    /// The sketch as given (timestamps carried through for tracking references).
    pub sketch: Sketch,
    /// Circle-approximation steps used by projections on this baseline
    /// (`projection_iterations` at fit time).
    pub projection_iterations: u32,
    /// Internal: number of sample chunks.
    pub n_chunks: u32,
    /// Internal: power-basis x coefficients per segment (knot interval).
    pub seg_x: [[Real; L2C_BASIS_FUNCTIONS]; L2C_MAX_SPLINE_UNITS],
    /// Internal: power-basis y coefficients per segment.
    pub seg_y: [[Real; L2C_BASIS_FUNCTIONS]; L2C_MAX_SPLINE_UNITS],
    /// Internal: cumulative arc length [m] at p_min + k / `L2C_ARC_SUBDIVISIONS`.
    pub arc_table: [Real; L2C_ARC_TABLE_LEN],
    /// Internal: ds/dp at the same progress values [m].
    pub arc_speed: [Real; L2C_ARC_TABLE_LEN],
    /// Internal: d2s/dp2 at the same progress values [m].
    pub arc_rate: [Real; L2C_ARC_TABLE_LEN],
    /// Internal: number of used entries of `arc_table`.
    pub arc_table_len: u32,
    /// Internal: number of projection samples.
    pub n_samples: u32,
    /// Internal: progress step between projection samples.
    pub sample_step: Real,
    /// Internal: projection sample x [m].
    pub sample_x: [Real; L2C_MAX_PROJECTION_SAMPLES],
    /// Internal: projection sample y [m].
    pub sample_y: [Real; L2C_MAX_PROJECTION_SAMPLES],
    /// Internal: chunk bounding circles, (centre x [m], centre y [m], radius [m]).
    pub chunks: [[Real; 3]; L2C_MAX_PROJECTION_CHUNKS],
    /// Internal: scratch memory of the fit.
    pub scratch: FitScratch,
}

/// Position and derivatives of the baseline with respect to progress p.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Derivatives {
    /// Position [m].
    pub x: Real,
    /// Position [m].
    pub y: Real,
    /// dx/dp, dy/dp [m].
    pub dx: Real,
    /// See `dx`.
    pub dy: Real,
    /// d2x/dp2, d2y/dp2 [m].
    pub ddx: Real,
    /// See `ddx`.
    pub ddy: Real,
    /// d3x/dp3, d3y/dp3 [m].
    pub dddx: Real,
    /// See `dddx`.
    pub dddy: Real,
}

impl Derivatives {
    /// |dC/dp| = ds/dp [m per progress unit].
    pub fn speed(&self) -> Real {
        libm::sqrt(self.dx * self.dx + self.dy * self.dy)
    }

    /// Heading of the tangent [rad], counter-clockwise from +x.
    pub fn heading(&self) -> Real {
        libm::atan2(self.dy, self.dx)
    }

    /// Signed curvature kappa = (x'y'' - y'x'') / |C'|^3 [1/m], > 0 turning left.
    pub fn curvature(&self) -> Real {
        let sp2 = self.dx * self.dx + self.dy * self.dy;
        let cross = self.dx * self.ddy - self.dy * self.ddx;
        let denom = sp2 * libm::sqrt(sp2);
        if denom > 0.0 {
            cross / denom
        } else {
            0.0
        }
    }

    /// d kappa / ds [1/m^2]: with c = x'y'' - y'x'' and q = |C'|^2,
    /// dkappa/dp = (c' q - 1.5 c q') / q^2.5 with c' = x'y''' - y'x''' and
    /// q' = 2 (x'x'' + y'y''); divide by ds/dp = sqrt(q).
    pub fn curvature_rate(&self) -> Real {
        let q = self.dx * self.dx + self.dy * self.dy;
        if !(q > 0.0) {
            return 0.0;
        }
        let c = self.dx * self.ddy - self.dy * self.ddx;
        let dc = self.dx * self.dddy - self.dy * self.dddx;
        let dq = 2.0 * (self.dx * self.ddx + self.dy * self.ddy);
        (dc * q - 1.5 * c * dq) / (q * q * q)
    }
}

/// A point on the baseline with its local geometry, as returned by `l2c_spline_eval`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SplinePoint {
    /// Progress p (spline parameter).
    pub p: Real,
    /// Arc length s from the start of the valid domain [m].
    pub s: Real,
    /// Position x [m], map frame.
    pub x: Real,
    /// Position y [m], map frame.
    pub y: Real,
    /// Unit tangent x component.
    pub tangent_x: Real,
    /// Unit tangent y component.
    pub tangent_y: Real,
    /// Heading of the tangent [rad], counter-clockwise from +x, in (-pi, pi].
    pub heading: Real,
    /// Signed curvature [1/m], > 0 turning left.
    pub curvature: Real,
    /// Derivative of curvature with respect to arc length [1/m^2].
    pub curvature_rate: Real,
}

impl Baseline {
    /// An empty, invalid baseline (all zeros, `valid = 0`).
    pub const fn zeroed() -> Baseline {
        Baseline {
            valid: 0,
            n_ctrl: 0,
            ctrl_x: [0.0; L2C_MAX_CONTROL_POINTS],
            ctrl_y: [0.0; L2C_MAX_CONTROL_POINTS],
            p_min: 0.0,
            p_max: 0.0,
            length: 0.0,
            report: FitReport {
                effective_dist_max: 0.0,
                stretched: 0,
                merged_waypoints: 0,
                extension_points: 0,
                fit_points: 0,
                extension_direction: ExtensionDirection::FirstSegment as u32,
                ego_connection: L2C_EGO_NOT_GIVEN,
                first_waypoint_p: 0.0,
                first_waypoint_s: 0.0,
                max_residual: 0.0,
                rms_residual: 0.0,
                ego_p: 0.0,
                ego_s: 0.0,
                connection_points: 0,
                reserved: 0,
                end_extension: 0.0,
            },
            sketch: Sketch {
                count: 0,
                has_timestamps: 0,
                points: [crate::sketch::Waypoint {
                    x: 0.0,
                    y: 0.0,
                    t: 0.0,
                }; L2C_MAX_WAYPOINTS],
            },
            projection_iterations: 0,
            seg_x: [[0.0; L2C_BASIS_FUNCTIONS]; L2C_MAX_SPLINE_UNITS],
            seg_y: [[0.0; L2C_BASIS_FUNCTIONS]; L2C_MAX_SPLINE_UNITS],
            arc_table: [0.0; L2C_ARC_TABLE_LEN],
            arc_speed: [0.0; L2C_ARC_TABLE_LEN],
            arc_rate: [0.0; L2C_ARC_TABLE_LEN],
            arc_table_len: 0,
            n_samples: 0,
            sample_step: 0.0,
            sample_x: [0.0; L2C_MAX_PROJECTION_SAMPLES],
            sample_y: [0.0; L2C_MAX_PROJECTION_SAMPLES],
            n_chunks: 0,
            chunks: [[0.0; 3]; L2C_MAX_PROJECTION_CHUNKS],
            scratch: FitScratch {
                band: [[0.0; ACTIVE]; L2C_MAX_CONTROL_POINTS],
                x: [0.0; L2C_MAX_FIT_POINTS],
                y: [0.0; L2C_MAX_FIT_POINTS],
                p: [0.0; L2C_MAX_FIT_POINTS],
            },
        }
    }

    /// A 64-bit fingerprint of the fitted curve (FNV-1a over the bit
    /// patterns of `valid`, N, the N control points, the domain end and the
    /// length): equal for bit-identical fits, different (up to hash
    /// collisions) for any other. Ties a maneuver to the baseline it was
    /// extracted on (`l2c_maneuver.workspace_stamp`).
    pub fn fingerprint(&self) -> u64 {
        const OFFSET: u64 = 0xcbf2_9ce4_8422_2325;
        const PRIME: u64 = 0x0000_0100_0000_01b3;
        let mut h = OFFSET;
        let mut eat = |word: u64| {
            for byte in word.to_le_bytes() {
                h ^= u64::from(byte);
                h = h.wrapping_mul(PRIME);
            }
        };
        eat(u64::from(self.valid));
        eat(u64::from(self.n_ctrl));
        let n = self.n();
        for (x, y) in self.ctrl_x.iter().zip(self.ctrl_y.iter()).take(n) {
            eat(x.to_bits());
            eat(y.to_bits());
        }
        eat(self.p_max.to_bits());
        eat(self.length.to_bits());
        h
    }

    /// True when the baseline holds a successful fit whose sizes are consistent.
    pub fn is_valid(&self) -> bool {
        let n = self.n_ctrl as usize;
        self.valid == 1
            && (5..=L2C_MAX_CONTROL_POINTS).contains(&n)
            && (self.arc_table_len as usize) <= L2C_ARC_TABLE_LEN
            && self.arc_table_len >= 2
            && (self.n_samples as usize) <= L2C_MAX_PROJECTION_SAMPLES
            && self.n_samples >= 2
            && (self.n_chunks as usize) <= L2C_MAX_PROJECTION_CHUNKS
            && self.n_chunks >= 1
    }

    /// Number of control points as a `usize` bounded by the capacity.
    pub(crate) fn n(&self) -> usize {
        (self.n_ctrl as usize).min(L2C_MAX_CONTROL_POINTS)
    }

    /// Clamps p into [p_min, p_max] (NaN maps to p_min).
    pub fn clamp_p(&self, p: Real) -> Real {
        if !(p >= self.p_min) {
            self.p_min
        } else if p > self.p_max {
            self.p_max
        } else {
            p
        }
    }

    /// The point at progress p with its local geometry; p is clamped to the
    /// valid domain.
    pub fn point_at_p(&self, p: Real) -> SplinePoint {
        let p = self.clamp_p(p);
        let d = self.derivatives(p);
        let speed = d.speed();
        let (tx, ty) = if speed > 0.0 {
            (d.dx / speed, d.dy / speed)
        } else {
            (1.0, 0.0)
        };
        SplinePoint {
            p,
            s: self.s_of_p(p),
            x: d.x,
            y: d.y,
            tangent_x: tx,
            tangent_y: ty,
            heading: d.heading(),
            curvature: d.curvature(),
            curvature_rate: d.curvature_rate(),
        }
    }

    /// Position (x, y) and unit tangent (tangent_x, tangent_y) at arc length
    /// s [m]: the same four values as [`Baseline::point_at_s`], bit for bit
    /// (the same p, the same polynomial forms), without the heading (an
    /// atan2), the curvature terms and s. For the ray stations of the map
    /// (Sec. III-C), which need only these. `None` as for `point_at_s`.
    pub(crate) fn position_tangent_at_s(&self, s: Real) -> Option<(Real, Real, Real, Real)> {
        if !(s >= 0.0 && s <= self.length) {
            return None;
        }
        let p = self.clamp_p(self.p_of_s(s));
        let (sx, sy, u) = self.segment_at(p);
        let (dx, dy) = (segments::slope(sx, u), segments::slope(sy, u));
        // As `Derivatives::speed` and the normalisation in `point_at_p`.
        let speed = libm::sqrt(dx * dx + dy * dy);
        let (tx, ty) = if speed > 0.0 {
            (dx / speed, dy / speed)
        } else {
            (1.0, 0.0)
        };
        Some((segments::value(sx, u), segments::value(sy, u), tx, ty))
    }

    /// The point at arc length s [m] with its local geometry. Returns `None`
    /// when s is not finite or lies outside [0, length].
    pub fn point_at_s(&self, s: Real) -> Option<SplinePoint> {
        if !(s >= 0.0 && s <= self.length) {
            return None;
        }
        let p = self.p_of_s(s);
        let mut pt = self.point_at_p(p);
        pt.s = s;
        Some(pt)
    }
}
