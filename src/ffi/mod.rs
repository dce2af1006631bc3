//! The C ABI (DESIGN.md, "The C contract"). The only module with `unsafe`.
//!
//! Every exported function NULL-checks and alignment-checks each pointer,
//! validates its inputs, computes into locals, and writes an output only when
//! the call succeeds, so a failing call leaves its outputs untouched (the
//! fit, which works in the caller's baseline, marks it invalid instead).
//! Enum-typed values that arrive from C (`l2c_status` in `l2c_status_str`)
//! are taken as `uint32_t` so that no bit pattern is undefined behaviour.

use core::ffi::c_char;

use crate::config::L2C_MAX_CONTROL_POINTS;
use crate::config::L2C_MAX_OBSTACLES;
use crate::config::{coordinate_in_range, Params};
use crate::frenet::FrenetPoint;
use crate::maneuver::{extract_maneuver, validate_input, EgoState, Maneuver, ManeuverInput};
use crate::mpc::output::Output;
use crate::mpc::solve::{solve_maneuver, MpcScratch};
use crate::obstacles::Obstacle;
use crate::plan::{plan, PlanBuffers};
use crate::raster::RasterView;
use crate::sketch::Sketch;
use crate::spline::anchor::FitAnchor;
use crate::spline::fit::{fit_baseline, fit_baseline_anchored};
use crate::spline::{Baseline, FitReport, SplinePoint};
use crate::status::Status;
use crate::workspace::{MpcStorage, Workspace, L2C_WORKSPACE_MAGIC};
use crate::Real;
use core::mem::{align_of, size_of};

/// Borrows `*ptr` when it is non-NULL and aligned.
///
/// # Safety
/// A non-NULL, aligned `ptr` must point to a live, initialised `T` that is
/// not mutated for the returned lifetime (the C caller's contract).
unsafe fn borrow<'a, T>(ptr: *const T) -> Option<&'a T> {
    if ptr.is_null() || !ptr.is_aligned() {
        return None;
    }
    // SAFETY: non-NULL and aligned checked above; validity and absence of
    // concurrent mutation are the documented caller contract. Every type
    // passed here is plain old data (f64/u32 fields only), so any bit
    // pattern is a valid value.
    unsafe { ptr.as_ref() }
}

/// Mutably borrows `*ptr` when it is non-NULL and aligned.
///
/// # Safety
/// A non-NULL, aligned `ptr` must point to writable memory of a `T` that no
/// other reference aliases for the returned lifetime.
unsafe fn borrow_mut<'a, T>(ptr: *mut T) -> Option<&'a mut T> {
    if ptr.is_null() || !ptr.is_aligned() {
        return None;
    }
    // SAFETY: as in `borrow`, plus exclusivity, which the caller guarantees.
    unsafe { ptr.as_mut() }
}

/// Writes `value` to `*ptr` (already checked non-NULL and aligned).
///
/// # Safety
/// `ptr` must be valid for a write of `T`.
unsafe fn write<T>(ptr: *mut T, value: T) {
    // SAFETY: the callers check NULL and alignment before computing value;
    // writability is the caller's contract. `write` does not read or drop
    // the old contents, which may be uninitialised C memory.
    unsafe { ptr.write(value) }
}

fn writable<T>(ptr: *mut T) -> bool {
    !ptr.is_null() && ptr.is_aligned()
}

/// Number of 4-byte words of a baseline's internal part (`l2c_baseline`).
pub const L2C_BASELINE_INTERNAL_WORDS: usize = 11_769;

/// A fitted baseline as C sees it (`l2c_baseline`): what a caller reads,
/// then the precomputed tables the evaluations and projections use, opaque.
/// The header declares this view under the name of `Baseline`, which the
/// functions take: the two share one layout (asserted below), so C reads
/// the public fields at the baseline's own offsets.
///
/// Owned by the caller (about 50 KiB: place it in static memory on an
/// MCU); written only by `l2c_fit_baseline`, read by everything else.
/// Read-only for the caller; all-zero bytes are an invalid (unfitted)
/// baseline, which every function reports as `L2C_ERR_INVALID_BASELINE`.
#[repr(C)]
pub struct BaselineView {
    /// 1 when the baseline holds a successful fit, 0 otherwise.
    pub valid: u32,
    /// Number of control points N, 5..=`L2C_MAX_CONTROL_POINTS`.
    pub n_ctrl: u32,
    /// Control point x [m], entries 0..N.
    pub ctrl_x: [Real; L2C_MAX_CONTROL_POINTS],
    /// Control point y [m], entries 0..N.
    pub ctrl_y: [Real; L2C_MAX_CONTROL_POINTS],
    /// Start of the valid domain in progress p (always 1.5).
    pub p_min: Real,
    /// End of the valid domain in progress p (N - 2.5).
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
    /// Opaque: the evaluation and projection tables.
    pub internal: [u32; L2C_BASELINE_INTERNAL_WORDS],
}

// The view is the baseline's own layout: same size and alignment, and every
// public field at the baseline's offset, so the C declaration describes the
// object the `l2c_*baseline*` functions read and write.
const _: () = {
    use core::mem::{align_of, offset_of, size_of};
    assert!(size_of::<BaselineView>() == size_of::<Baseline>());
    assert!(align_of::<BaselineView>() == align_of::<Baseline>());
    assert!(offset_of!(BaselineView, valid) == offset_of!(Baseline, valid));
    assert!(offset_of!(BaselineView, n_ctrl) == offset_of!(Baseline, n_ctrl));
    assert!(offset_of!(BaselineView, ctrl_x) == offset_of!(Baseline, ctrl_x));
    assert!(offset_of!(BaselineView, ctrl_y) == offset_of!(Baseline, ctrl_y));
    assert!(offset_of!(BaselineView, p_min) == offset_of!(Baseline, p_min));
    assert!(offset_of!(BaselineView, p_max) == offset_of!(Baseline, p_max));
    assert!(offset_of!(BaselineView, length) == offset_of!(Baseline, length));
    assert!(offset_of!(BaselineView, report) == offset_of!(Baseline, report));
    assert!(offset_of!(BaselineView, sketch) == offset_of!(Baseline, sketch));
    assert!(
        offset_of!(BaselineView, projection_iterations)
            == offset_of!(Baseline, projection_iterations)
    );
    assert!(offset_of!(BaselineView, internal) == offset_of!(Baseline, n_chunks));
};

/// Writes the default parameters (named constants in the `config` module)
/// to `*out`.
///
/// `out`: caller-owned `l2c_params`, written completely.
/// Returns `L2C_OK`, or `L2C_ERR_NULL_POINTER` when `out` is NULL or misaligned.
///
/// # Safety
/// Each pointer is NULL (reported, never dereferenced) or points to a valid,
/// properly aligned object of its type that no other thread mutates during
/// the call; output objects do not overlap inputs.
#[no_mangle]
pub unsafe extern "C" fn l2c_params_default(out: *mut Params) -> Status {
    if !writable(out) {
        return Status::ErrNullPointer;
    }
    // SAFETY: checked writable above.
    unsafe { write(out, Params::default()) };
    Status::Ok
}

/// Checks every field of `*params` against its documented range.
///
/// Returns `L2C_OK`, `L2C_ERR_NON_FINITE` (a NaN or infinite value),
/// `L2C_ERR_INVALID_PARAMS` (a finite value out of range) or
/// `L2C_ERR_NULL_POINTER`.
///
/// # Safety
/// Each pointer is NULL (reported, never dereferenced) or points to a valid,
/// properly aligned object of its type that no other thread mutates during
/// the call; output objects do not overlap inputs.
#[no_mangle]
pub unsafe extern "C" fn l2c_params_validate(params: *const Params) -> Status {
    // SAFETY: caller contract on `params`.
    match unsafe { borrow(params) } {
        Some(p) => p.validate(),
        None => Status::ErrNullPointer,
    }
}

/// `l2c_params_validate`, naming the offending field.
///
/// `field`: NULL, or where to write a static NUL-terminated string (never
/// freed): the dotted name of the first field found invalid, as spelled in
/// C (`"baseline.c_reg"`, `"mpc.weights.jerk"`), or `""` on `L2C_OK`. NaN
/// or infinite fields are reported before finite ones out of range. Returns
/// the status `l2c_params_validate` returns; `*field` is written on every
/// return but `L2C_ERR_NULL_POINTER` for `params` (then it is untouched).
///
/// # Safety
/// Each pointer is NULL or points to a valid, aligned object of its type;
/// no overlap; not mutated by another thread during the call.
#[no_mangle]
pub unsafe extern "C" fn l2c_params_check(
    params: *const Params,
    field: *mut *const c_char,
) -> Status {
    // SAFETY: caller contract on `params`.
    let (st, name) = match unsafe { borrow(params) } {
        Some(p) => p.check(),
        None => return Status::ErrNullPointer,
    };
    if writable(field) {
        // SAFETY: checked writable; a pointer has no validity requirement.
        unsafe { write(field, name.as_ptr()) };
    }
    st
}

/// Replaces the parameters of an initialised workspace without `l2c_init`
/// (switching configuration mid-drive), keeping what stays valid.
///
/// `params`: read only, validated first (an error leaves `ws` untouched).
/// The warm start (the previous plan, refined by the next `l2c_plan` /
/// `l2c_solve_mpc`) is kept unless `maneuver.dt` or `mpc.qp_solver`
/// changes: its time grid or its multipliers then mean something else, and
/// the next plan starts cold, exactly as after `l2c_init` with `params`.
/// The baseline is kept (`l2c_spline_*` still work on it); the last
/// maneuver of `l2c_plan` is marked invalid (it was made with the old
/// parameters). `warm_start_kept`: NULL, or receives 1 when the warm start
/// was kept and 0 when it was dropped (written only on `L2C_OK`).
/// Returns `L2C_OK`, `L2C_ERR_NULL_POINTER`, `L2C_ERR_NOT_INITIALISED`, or
/// the parameter error of `l2c_params_validate`.
///
/// # Safety
/// Each pointer is NULL or points to a valid, aligned object of its type;
/// no overlap; not used by another thread during the call.
#[no_mangle]
pub unsafe extern "C" fn l2c_update_params(
    ws: *mut WorkspaceStorage,
    params: *const Params,
    warm_start_kept: *mut u32,
) -> Status {
    // SAFETY: caller contract.
    let ws = match unsafe { workspace(ws) } {
        Ok(w) => w,
        Err(e) => return e,
    };
    // SAFETY: caller contract.
    let params = match unsafe { borrow(params) } {
        Some(p) => *p,
        None => return Status::ErrNullPointer,
    };
    let st = params.validate();
    if st != Status::Ok {
        return st;
    }
    let old = ws.params;
    let keep = old.maneuver.dt.to_bits() == params.maneuver.dt.to_bits()
        && old.mpc.qp_solver == params.mpc.qp_solver;
    if !keep {
        let cold = WarmStartState {
            valid: 0,
            ..mpc_scratch_ref(&ws.mpc).warm_start_state()
        };
        let st = mpc_scratch(&mut ws.mpc).set_warm_start_state(&cold);
        if st != Status::Ok {
            return st;
        }
    }
    ws.params = params;
    ws.last_maneuver.valid = 0;
    // Maneuvers extracted with the old parameters are stale now.
    ws.params_generation = ws.params_generation.wrapping_add(1);
    if writable(warm_start_kept) {
        // SAFETY: checked writable.
        unsafe { write(warm_start_kept, u32::from(keep)) };
    }
    Status::Ok
}

/// Fits the baseline spline to a sketch (Sec. III-A of the paper).
///
/// `baseline`: caller-owned `l2c_baseline` (about 50 KiB: place it in static
/// or heap memory, not on a small stack); it need not be initialised.
/// `params`: validated parameters. `sketch`: waypoints `points[0..count]`
/// in the map frame [m], timestamps [s] when `has_timestamps` is 1.
/// `ego_heading`: optional pointer to the ego heading [rad]; when non-NULL,
/// the baseline's extension behind the first waypoint follows it, else the
/// sketch's first segment.
///
/// Returns `L2C_OK`; `L2C_STATIONARY_SKETCH` when the sketch has a single
/// distinct point (a valid straight baseline is written, the plan stops);
/// on an input error (`L2C_ERR_*` for NULL, NaN, counts, unsorted
/// timestamps, coordinates beyond `L2C_MAX_ABS_COORDINATE`, parameters)
/// `*baseline` is untouched; on `L2C_ERR_NUMERICAL`
/// its `valid` field is 0.
///
/// # Safety
/// Each pointer is NULL (reported, never dereferenced) or points to a valid,
/// properly aligned object of its type that no other thread mutates during
/// the call; output objects do not overlap inputs.
#[no_mangle]
pub unsafe extern "C" fn l2c_fit_baseline(
    baseline: *mut Baseline,
    params: *const Params,
    sketch: *const Sketch,
    ego_heading: *const Real,
) -> Status {
    // SAFETY: caller contract on each pointer (distinct objects).
    let (params, sketch) = match unsafe { (borrow(params), borrow(sketch)) } {
        (Some(p), Some(s)) => (p, s),
        _ => return Status::ErrNullPointer,
    };
    let heading = if ego_heading.is_null() {
        None
    } else {
        // SAFETY: non-NULL; caller contract.
        match unsafe { borrow(ego_heading) } {
            Some(h) => Some(*h),
            None => return Status::ErrNullPointer,
        }
    };
    // SAFETY: caller contract: `baseline` does not alias the inputs.
    match unsafe { borrow_mut(baseline) } {
        Some(out) => fit_baseline(out, params, sketch, heading),
        None => Status::ErrNullPointer,
    }
}

/// Evaluates the baseline at arc length `s` [m] from the start of its
/// valid domain (0 <= s <= `baseline->length`).
///
/// Writes position [m], unit tangent, heading [rad], curvature [1/m] and its
/// arc-length derivative [1/m^2] to `*out`. Returns `L2C_OK`,
/// `L2C_ERR_NULL_POINTER`, `L2C_ERR_INVALID_BASELINE`, `L2C_ERR_NON_FINITE`
/// or `L2C_ERR_OUT_OF_DOMAIN`; on error `*out` is untouched.
///
/// # Safety
/// Each pointer is NULL (reported, never dereferenced) or points to a valid,
/// properly aligned object of its type that no other thread mutates during
/// the call; output objects do not overlap inputs.
#[no_mangle]
pub unsafe extern "C" fn l2c_spline_eval(
    baseline: *const Baseline,
    s: Real,
    out: *mut SplinePoint,
) -> Status {
    // SAFETY: caller contract on `baseline`.
    let b = match unsafe { borrow(baseline) } {
        Some(b) => b,
        None => return Status::ErrNullPointer,
    };
    if !writable(out) {
        return Status::ErrNullPointer;
    }
    if !b.is_valid() {
        return Status::ErrInvalidBaseline;
    }
    if !s.is_finite() {
        return Status::ErrNonFinite;
    }
    match b.point_at_s(s) {
        Some(pt) => {
            // SAFETY: checked writable above.
            unsafe { write(out, pt) };
            Status::Ok
        }
        None => Status::ErrOutOfDomain,
    }
}

/// Projects the map point (x, y) [m] onto the baseline (supplement Alg. 1)
/// and writes its spline-space coordinates (p, s [m], n [m], domain flag)
/// to `*out`. Points whose closest point lies beyond either end are clamped
/// to that end and flagged in `out->domain`.
///
/// Returns `L2C_OK`, `L2C_ERR_NULL_POINTER`, `L2C_ERR_INVALID_BASELINE`,
/// `L2C_ERR_NON_FINITE` or `L2C_ERR_OUT_OF_RANGE` (|x| or |y| above
/// `L2C_MAX_ABS_COORDINATE`); on error `*out` is untouched.
///
/// # Safety
/// Each pointer is NULL (reported, never dereferenced) or points to a valid,
/// properly aligned object of its type that no other thread mutates during
/// the call; output objects do not overlap inputs.
#[no_mangle]
pub unsafe extern "C" fn l2c_spline_project(
    baseline: *const Baseline,
    x: Real,
    y: Real,
    out: *mut FrenetPoint,
) -> Status {
    // SAFETY: caller contract on `baseline`.
    let b = match unsafe { borrow(baseline) } {
        Some(b) => b,
        None => return Status::ErrNullPointer,
    };
    if !writable(out) {
        return Status::ErrNullPointer;
    }
    if !b.is_valid() {
        return Status::ErrInvalidBaseline;
    }
    if !x.is_finite() || !y.is_finite() {
        return Status::ErrNonFinite;
    }
    if !coordinate_in_range(x) || !coordinate_in_range(y) {
        return Status::ErrOutOfRange;
    }
    let fp = b.project(x, y, b.projection_iterations);
    // SAFETY: checked writable above.
    unsafe { write(out, fp) };
    Status::Ok
}

/// Converts spline-space (s [m], n [m], n > 0 left) to the map frame and
/// writes x, y [m] to `*out_x`, `*out_y`. `s` must lie in
/// [0, `baseline->length`].
///
/// Returns `L2C_OK`, `L2C_ERR_NULL_POINTER`, `L2C_ERR_INVALID_BASELINE`,
/// `L2C_ERR_NON_FINITE`, `L2C_ERR_OUT_OF_DOMAIN` or `L2C_ERR_OUT_OF_RANGE`
/// (|n| above `L2C_MAX_ABS_COORDINATE`); on error nothing is written.
///
/// # Safety
/// Each pointer is NULL (reported, never dereferenced) or points to a valid,
/// properly aligned object of its type that no other thread mutates during
/// the call; output objects do not overlap inputs.
#[no_mangle]
pub unsafe extern "C" fn l2c_spline_to_cartesian(
    baseline: *const Baseline,
    s: Real,
    n: Real,
    out_x: *mut Real,
    out_y: *mut Real,
) -> Status {
    // SAFETY: caller contract on `baseline`.
    let b = match unsafe { borrow(baseline) } {
        Some(b) => b,
        None => return Status::ErrNullPointer,
    };
    if !writable(out_x) || !writable(out_y) {
        return Status::ErrNullPointer;
    }
    if !b.is_valid() {
        return Status::ErrInvalidBaseline;
    }
    if !s.is_finite() || !n.is_finite() {
        return Status::ErrNonFinite;
    }
    if !(s >= 0.0 && s <= b.length) {
        return Status::ErrOutOfDomain;
    }
    if !coordinate_in_range(n) {
        return Status::ErrOutOfRange;
    }
    let (x, y) = b.to_cartesian(s, n);
    // SAFETY: both checked writable above.
    unsafe {
        write(out_x, x);
        write(out_y, y);
    }
    Status::Ok
}

/// Raster of the drivable map, borrowed for the duration of a call.
///
/// `cells`: a buffer of `cells_len` bytes, of which the first
/// `width * height` are the raster, row-major (cell (i, j) at byte
/// `j * width + i`), row 0 at `origin_y`; nonzero means drivable, 0
/// non-drivable, outside the raster is non-drivable. The caller owns the
/// memory; the library never copies or keeps it, and reads no byte at or
/// beyond `cells_len`. NULL `cells` (with `cells_len = width = height = 0`)
/// means "no map".
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct MapInput {
    /// Cell bytes, or NULL for no map.
    pub cells: *const u8,
    /// Length of the buffer at `cells` [bytes], >= `width * height`
    /// (`L2C_ERR_INVALID_ARGUMENT` when shorter); 0 for no map.
    pub cells_len: usize,
    /// Columns (x).
    pub width: u32,
    /// Rows (y).
    pub height: u32,
    /// Cell edge [m], >= `L2C_MIN_RASTER_RESOLUTION` (smaller is
    /// `L2C_ERR_OUT_OF_RANGE`).
    pub resolution: Real,
    /// Map-frame x of the lower-left corner of cell (0, 0) [m].
    pub origin_x: Real,
    /// Map-frame y of the lower-left corner of cell (0, 0) [m].
    pub origin_y: Real,
}

/// Everything one planning cycle reads (also the unit of record and replay).
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct PlanInput {
    /// The ego state at t = 0, rear axle, map frame.
    pub ego: EgoState,
    /// Speed limit [m/s], in [0, 100].
    pub speed_limit: Real,
    /// The experimental planner's sketch.
    pub sketch: Sketch,
    /// Obstacle predictions on the time grid t_k = k dt: an array of
    /// `obstacle_count` `l2c_obstacle`s in the caller's memory (read only,
    /// during the call; NULL when `obstacle_count` is 0). Obstacle i is
    /// bound source `L2C_SOURCE_OBSTACLE + i`.
    pub obstacles: *const Obstacle,
    /// Number of obstacles in `obstacles`, 0..=`L2C_MAX_OBSTACLES` (more is
    /// `L2C_ERR_INVALID_ARGUMENT`).
    pub obstacle_count: u32,
    /// Always 0 (keeps the struct free of padding bytes).
    pub reserved: u32,
    /// The drivable map.
    pub map: MapInput,
    /// Time of the ego state [s] (any clock, |time| <= `L2C_MAX_ABS_TIME`):
    /// the plan's points are at time + k dt, and the previous cycle's plan
    /// is shifted by the elapsed time to warm-start this one.
    pub time: Real,
}

/// Size of `l2c_workspace` in 8-byte words.
pub const L2C_WORKSPACE_WORDS: usize = 65_536;
/// Size of `l2c_workspace` [bytes]: 512 KiB, the budget of the planner's
/// memory (the internal layout may grow within it without an ABI change).
pub const L2C_WORKSPACE_SIZE: usize = 8 * L2C_WORKSPACE_WORDS;

/// All memory of one planner instance, opaque to C: caller-owned storage
/// of `L2C_WORKSPACE_SIZE` bytes, 8-byte aligned (so it can be a `static`).
/// Initialise it with `l2c_init`, then pass it to the other functions;
/// never copy it (copies are not tracked) and never read its bytes. All
/// zero bytes are a valid, uninitialised workspace (every function but
/// `l2c_init` then returns `L2C_ERR_NOT_INITIALISED`). Two workspaces never
/// interact; one workspace is used by one thread at a time.
#[repr(C)]
pub struct WorkspaceStorage {
    /// Opaque contents.
    pub opaque: [u64; L2C_WORKSPACE_WORDS],
}

impl WorkspaceStorage {
    /// An all-zero (uninitialised) workspace, for static placement.
    pub const ZEROED: WorkspaceStorage = WorkspaceStorage {
        opaque: [0; L2C_WORKSPACE_WORDS],
    };
}

const _: () = assert!(size_of::<Workspace>() <= L2C_WORKSPACE_SIZE);
const _: () = assert!(align_of::<Workspace>() <= align_of::<WorkspaceStorage>());
const _: () = assert!(size_of::<WorkspaceStorage>() == L2C_WORKSPACE_SIZE);

/// The workspace's parts inside its storage (no access is made).
fn parts(ws: *mut WorkspaceStorage) -> *mut Workspace {
    ws.cast::<Workspace>()
}

/// ABI version of the header and the library: changes whenever a public
/// struct's layout, a function's signature or a constant's meaning changes.
/// `l2c_init` passes the header's value; the library refuses another one.
pub const L2C_ABI_VERSION: u32 = 4;
/// Library version, major part (the header's; `l2c_version()` is the library's).
pub const L2C_VERSION_MAJOR: u32 = 0;
/// Library version, minor part.
pub const L2C_VERSION_MINOR: u32 = 1;
/// Library version, patch part.
pub const L2C_VERSION_PATCH: u32 = 0;

/// Decimal digits to a number, at compile time (for the checks below).
const fn decimal(s: &str) -> u32 {
    let b = s.as_bytes();
    let mut v = 0u32;
    let mut i = 0;
    while i < b.len() {
        v = v * 10 + (b[i] - b'0') as u32;
        i += 1;
    }
    v
}

const _: () = assert!(L2C_VERSION_MAJOR == decimal(env!("CARGO_PKG_VERSION_MAJOR")));
const _: () = assert!(L2C_VERSION_MINOR == decimal(env!("CARGO_PKG_VERSION_MINOR")));
const _: () = assert!(L2C_VERSION_PATCH == decimal(env!("CARGO_PKG_VERSION_PATCH")));

/// The library's ABI version (`L2C_ABI_VERSION` of the header it was built
/// with), for a caller that loads the shared library at run time.
#[no_mangle]
pub extern "C" fn l2c_abi_version() -> u32 {
    L2C_ABI_VERSION
}

/// Initialises a workspace in place with validated parameters, after
/// checking that the caller was compiled against this library's header.
/// Call it through the `l2c_init(ws, params)` macro, which passes the
/// header's `L2C_ABI_VERSION` and the `sizeof` of each public struct.
///
/// `ws`: caller-owned `l2c_workspace` (any contents; place it in static
/// storage: `L2C_WORKSPACE_SIZE` = 512 KiB). `params`: read only.
/// Returns `L2C_OK`; `L2C_ERR_ABI_MISMATCH` when `abi_version` or any size
/// differs from the library's (checked first: nothing is read or written);
/// `L2C_ERR_NULL_POINTER`; or a parameter error (then `ws` is untouched).
///
/// # Safety
/// `ws` is NULL or points to writable memory of `sizeof(l2c_workspace)`
/// bytes, aligned for it, not used by another thread during the call.
#[no_mangle]
#[allow(clippy::too_many_arguments)] // one size per public struct, as the C macro passes them
pub unsafe extern "C" fn l2c_init_versioned(
    ws: *mut WorkspaceStorage,
    params: *const Params,
    abi_version: u32,
    workspace_size: usize,
    params_size: usize,
    input_size: usize,
    output_size: usize,
    maneuver_size: usize,
    baseline_size: usize,
    obstacle_size: usize,
    warm_start_size: usize,
) -> Status {
    let sizes_match = workspace_size == size_of::<WorkspaceStorage>()
        && params_size == size_of::<Params>()
        && input_size == size_of::<PlanInput>()
        && output_size == size_of::<Output>()
        && maneuver_size == size_of::<Maneuver>()
        && baseline_size == size_of::<Baseline>()
        && obstacle_size == size_of::<Obstacle>()
        && warm_start_size == size_of::<WarmStartState>();
    if abi_version != L2C_ABI_VERSION || !sizes_match {
        return Status::ErrAbiMismatch;
    }
    // SAFETY: caller contract on `params`.
    let params = match unsafe { borrow(params) } {
        Some(p) => *p,
        None => return Status::ErrNullPointer,
    };
    if !writable(ws) {
        return Status::ErrNullPointer;
    }
    let st = params.validate();
    if st != Status::Ok {
        return st;
    }
    // SAFETY: `ws` is non-NULL, aligned and writable for
    // `L2C_WORKSPACE_SIZE` bytes (caller contract). Zero bytes are a valid
    // `Workspace` (every field is a number, an array of numbers or a
    // `#[repr(u32)]` enum whose zero is a variant), which fits in the
    // storage with its alignment (const assertions above), so the reference
    // created below points to a valid value whatever the memory held
    // before. The zeroing happens in place: nothing large is on the stack.
    unsafe { core::ptr::write_bytes(ws, 0u8, 1) };
    // SAFETY: just initialised; exclusive per the caller contract.
    let w = match unsafe { parts(ws).as_mut() } {
        Some(w) => w,
        None => return Status::ErrNullPointer,
    };
    w.params = params;
    w.params_generation = 0;
    w.magic = L2C_WORKSPACE_MAGIC;
    Status::Ok
}

/// `l2c_init` for Rust callers: [`l2c_init_versioned`] with this crate's
/// own ABI version and struct sizes (C callers get the same from the
/// header's `l2c_init` macro).
///
/// # Safety
/// As for [`l2c_init_versioned`].
pub unsafe fn l2c_init(ws: *mut WorkspaceStorage, params: *const Params) -> Status {
    // SAFETY: forwarded caller contract.
    unsafe {
        l2c_init_versioned(
            ws,
            params,
            L2C_ABI_VERSION,
            size_of::<WorkspaceStorage>(),
            size_of::<Params>(),
            size_of::<PlanInput>(),
            size_of::<Output>(),
            size_of::<Maneuver>(),
            size_of::<Baseline>(),
            size_of::<Obstacle>(),
            size_of::<WarmStartState>(),
        )
    }
}

/// Borrows an initialised workspace: reads the magic through the raw
/// pointer first, so an uninitialised workspace is rejected before any
/// reference to it exists.
///
/// # Safety
/// As for `l2c_init`.
unsafe fn workspace<'a>(ws: *mut WorkspaceStorage) -> Result<&'a mut Workspace, Status> {
    // SAFETY: caller contract (as `workspace_ref`, plus exclusivity).
    unsafe { workspace_ref(ws) }?;
    // SAFETY: initialised by `l2c_init` (magic), exclusive per contract.
    unsafe { parts(ws).as_mut() }.ok_or(Status::ErrNullPointer)
}

/// Borrows an initialised workspace read-only: NULL or misaligned ->
/// `ErrNullPointer`, no `l2c_init` magic -> `ErrNotInitialised`.
///
/// # Safety
/// `ws` is NULL or points to a live `l2c_workspace` not mutated by another
/// thread for the returned lifetime.
unsafe fn workspace_ref<'a>(ws: *const WorkspaceStorage) -> Result<&'a Workspace, Status> {
    if ws.is_null() || !ws.is_aligned() {
        return Err(Status::ErrNullPointer);
    }
    let p = parts(ws.cast_mut()).cast_const();
    // SAFETY: non-NULL and aligned (the parts need no more alignment than
    // the storage); reading one u32 of caller memory, any bit pattern valid.
    let magic = unsafe { core::ptr::addr_of!((*p).magic).read() };
    if magic != L2C_WORKSPACE_MAGIC {
        return Err(Status::ErrNotInitialised);
    }
    // SAFETY: initialised by `l2c_init` (magic); not mutated per contract.
    unsafe { p.as_ref() }.ok_or(Status::ErrNullPointer)
}

/// Copies the parameters of an initialised workspace (those of `l2c_init`
/// or the last `l2c_update_params`) to `*out`.
///
/// Returns `L2C_OK`, `L2C_ERR_NULL_POINTER` or `L2C_ERR_NOT_INITIALISED`
/// (then `*out` is untouched).
///
/// # Safety
/// Each pointer is NULL or points to a valid, aligned object of its type;
/// no overlap; `ws` not mutated by another thread during the call.
#[no_mangle]
pub unsafe extern "C" fn l2c_get_params(ws: *const WorkspaceStorage, out: *mut Params) -> Status {
    if !writable(out) {
        return Status::ErrNullPointer;
    }
    // SAFETY: caller contract.
    let ws = match unsafe { workspace_ref(ws) } {
        Ok(w) => w,
        Err(e) => return e,
    };
    // SAFETY: checked writable.
    unsafe { write(out, ws.params) };
    Status::Ok
}

/// The baseline inside an initialised workspace (the last one fitted by
/// `l2c_plan` or `l2c_extract_maneuver`; `valid` = 0 before the first),
/// for drawing and for the `l2c_spline_*` queries, or NULL when `ws` is
/// NULL or not initialised. The pointer is owned by the workspace: valid
/// until the next call that modifies `ws`; do not write through it.
///
/// # Safety
/// `ws` is NULL or points to a live `l2c_workspace`.
#[no_mangle]
pub unsafe extern "C" fn l2c_workspace_baseline(ws: *const WorkspaceStorage) -> *const Baseline {
    // SAFETY: caller contract.
    match unsafe { workspace_ref(ws) } {
        Ok(w) => &w.baseline,
        Err(_) => core::ptr::null(),
    }
}

/// The maneuver of the last `l2c_plan` inside an initialised workspace
/// (`valid` = 1 after a successful plan), for drawing, or NULL when `ws` is
/// NULL or not initialised. Owned by the workspace, as for
/// `l2c_workspace_baseline`.
///
/// # Safety
/// `ws` is NULL or points to a live `l2c_workspace`.
#[no_mangle]
pub unsafe extern "C" fn l2c_workspace_last_maneuver(
    ws: *const WorkspaceStorage,
) -> *const Maneuver {
    // SAFETY: caller contract.
    match unsafe { workspace_ref(ws) } {
        Ok(w) => &w.last_maneuver,
        Err(_) => core::ptr::null(),
    }
}

/// The obstacle predictions of an input as a slice.
///
/// # Safety
/// `input.obstacles` is NULL or points to `input.obstacle_count` valid,
/// aligned `l2c_obstacle`s that stay unchanged during the call.
unsafe fn obstacle_slice<'a>(input: &PlanInput) -> Result<&'a [Obstacle], Status> {
    let count = input.obstacle_count as usize;
    if count > L2C_MAX_OBSTACLES || input.reserved != 0 {
        return Err(Status::ErrInvalidArgument);
    }
    if count == 0 {
        return Ok(&[]);
    }
    if input.obstacles.is_null() {
        return Err(Status::ErrNullPointer);
    }
    if !input.obstacles.is_aligned() {
        return Err(Status::ErrInvalidArgument);
    }
    // SAFETY: non-NULL, aligned, `count` (<= L2C_MAX_OBSTACLES, so the byte
    // size is far below isize::MAX) valid obstacles per the caller contract;
    // an `Obstacle` is plain numbers, valid for any bit pattern.
    Ok(unsafe { core::slice::from_raw_parts(input.obstacles, count) })
}

/// Converts the C map description into a raster view (None for "no map").
///
/// # Safety
/// `map.cells` is NULL or points to `map.cells_len` readable bytes that
/// stay unchanged during the call.
unsafe fn map_view<'a>(map: &MapInput) -> Result<Option<RasterView<'a>>, Status> {
    if map.cells.is_null() {
        return if map.width == 0 && map.height == 0 && map.cells_len == 0 {
            Ok(None)
        } else {
            Err(Status::ErrNullPointer)
        };
    }
    let len = (map.width as usize)
        .checked_mul(map.height as usize)
        .ok_or(Status::ErrInvalidArgument)?;
    if len == 0 || len > map.cells_len || map.cells_len > isize::MAX as usize {
        return Err(Status::ErrInvalidArgument);
    }
    // SAFETY: non-NULL; the caller's buffer holds `cells_len` readable bytes
    // (caller contract) and only the first `len` <= `cells_len` are borrowed;
    // u8 has no alignment or validity requirements.
    let cells = unsafe { core::slice::from_raw_parts(map.cells, len) };
    RasterView::new(
        cells,
        map.width as usize,
        map.height as usize,
        map.resolution,
        map.origin_x,
        map.origin_y,
    )
    .map(Some)
}

/// Fits the baseline to `input->sketch` from the ego, as `l2c_plan` does
/// (connected back to the ego when the sketch starts ahead of it, continued
/// beyond its last waypoint) and extracts the maneuver (Sec. III of the
/// paper) into `*out`: tracking
/// references, longitudinal bounds, the hard tubes per time step (the soft
/// tubes follow from them, see `l2c_maneuver.tubes`), and the source of
/// every bound, for drawing and debugging.
///
/// `ws`: initialised workspace (its baseline is refitted). `out`:
/// caller-owned `l2c_maneuver` (~190 KB: static storage); on any error it is
/// left untouched. All of `*input` is checked before the workspace is
/// written: after an input error (NULL, NaN, counts, classes, ranges) the
/// workspace's previous baseline is kept; after `L2C_ERR_NUMERICAL` in the
/// fit, or `L2C_ERR_SKETCH_NOT_CONNECTED` found on the new baseline, it is
/// marked invalid (so an earlier maneuver is no longer solved on it). Returns `L2C_OK`, `L2C_STATIONARY_SKETCH`
/// (maneuver valid, plan will stop), or an `L2C_ERR_*` code:
/// `L2C_ERR_NULL_POINTER` also when `input->map.cells` is NULL with a
/// nonzero width, height or `cells_len`; `L2C_ERR_INVALID_ARGUMENT` also
/// when `cells_len` < width * height; `L2C_ERR_OUT_OF_RANGE` for coordinates beyond
/// `L2C_MAX_ABS_COORDINATE`, a speed limit outside [0, 100] m/s, or an ego
/// state outside v in [0, 100] m/s, |a| <= 50 m/s^2, |steer| <= 1.5 rad,
/// |heading| <= 1000 rad; `L2C_ERR_SKETCH_NOT_CONNECTED` when no baseline
/// through the ego follows the sketch (it starts behind the ego and never
/// comes within `lateral_threshold` of it, starts far beside it, or runs
/// against the ego's heading).
///
/// # Safety
/// Each pointer is NULL or points to a valid, aligned object of its type;
/// `input->map.cells` as documented in `l2c_map_input`; no overlap between
/// `ws`, `input` and `out`; not used by another thread during the call.
#[no_mangle]
pub unsafe extern "C" fn l2c_extract_maneuver(
    ws: *mut WorkspaceStorage,
    input: *const PlanInput,
    out: *mut Maneuver,
) -> Status {
    // SAFETY: caller contract.
    let ws = match unsafe { workspace(ws) } {
        Ok(w) => w,
        Err(e) => return e,
    };
    // SAFETY: caller contract.
    let input = match unsafe { borrow(input) } {
        Some(i) => i,
        None => return Status::ErrNullPointer,
    };
    if !writable(out) {
        return Status::ErrNullPointer;
    }
    // SAFETY: caller contract on the map cells.
    let map = match unsafe { map_view(&input.map) } {
        Ok(m) => m,
        Err(e) => return e,
    };
    // SAFETY: caller contract on the obstacle array.
    let obstacles = match unsafe { obstacle_slice(input) } {
        Ok(o) => o,
        Err(e) => return e,
    };
    let minput = ManeuverInput {
        ego: input.ego,
        speed_limit: input.speed_limit,
        obstacles,
        map,
    };
    // All of the input is checked before the workspace is written: the
    // maneuver's inputs here, the sketch inside the fit (which checks
    // before it writes).
    let st = validate_input(&ws.params, &minput);
    if st != Status::Ok {
        return st;
    }
    // The same baseline as `l2c_plan` fits: from the ego.
    let anchor = FitAnchor {
        x: input.ego.x,
        y: input.ego.y,
        heading: input.ego.heading,
        speed: input.ego.v,
        speed_limit: input.speed_limit,
    };
    let fit = fit_baseline_anchored(&mut ws.baseline, &ws.params, &input.sketch, &anchor);
    if !fit.is_success() {
        return fit;
    }
    // SAFETY: checked writable; the maneuver is plain numbers, and
    // `extract_maneuver` writes it only after validating its inputs.
    let out = match unsafe { out.as_mut() } {
        Some(o) => o,
        None => return Status::ErrNullPointer,
    };
    let st = extract_maneuver(&ws.baseline, &ws.params, &minput, &mut ws.maneuver, out);
    if st == Status::Ok {
        out.workspace_stamp = ws.stamp();
        fit
    } else {
        // The baseline was refitted but no maneuver belongs to it (the ego
        // is off its domain): mark it invalid, so that no earlier maneuver
        // is solved against a baseline it was not extracted on.
        ws.baseline.valid = 0;
        st
    }
}

/// Borrows the MPC memory inside a workspace.
fn mpc_scratch(storage: &mut MpcStorage) -> &mut MpcScratch {
    let ptr = storage.words.as_mut_ptr().cast::<MpcScratch>();
    // SAFETY: `MpcStorage` is an array of u64 (8-byte aligned) of at least
    // `size_of::<MpcScratch>()` bytes (const assertion in `workspace`), and
    // `MpcScratch` needs at most 8-byte alignment. Its fields are numbers,
    // arrays of numbers and `usize`s (no `bool`, enum or reference), so
    // every bit pattern, in particular the zeros written by `l2c_init`, is
    // a valid `MpcScratch`. The returned borrow is tied to `storage`'s exclusive borrow.
    unsafe { &mut *ptr }
}

/// Borrows the MPC memory inside a workspace, read-only.
fn mpc_scratch_ref(storage: &MpcStorage) -> &MpcScratch {
    let ptr = storage.words.as_ptr().cast::<MpcScratch>();
    // SAFETY: as in `mpc_scratch` (size, alignment, every bit pattern
    // valid); shared borrow tied to `storage`'s shared borrow.
    unsafe { &*ptr }
}

pub use crate::mpc::solve::WarmStartState;

/// Reads the warm start the next `l2c_plan` / `l2c_solve_mpc` on `ws` will
/// use (for recording a cycle's complete input before it runs).
///
/// `ws`: initialised workspace, not modified. `out`: caller-owned
/// `l2c_warm_start`, written completely on success.
/// Returns `L2C_OK`, `L2C_ERR_NULL_POINTER` or `L2C_ERR_NOT_INITIALISED`.
///
/// # Safety
/// Each pointer is NULL or points to a valid, aligned object of its type;
/// no overlap; `ws` not mutated by another thread during the call.
#[no_mangle]
pub unsafe extern "C" fn l2c_get_warm_start(
    ws: *const WorkspaceStorage,
    out: *mut WarmStartState,
) -> Status {
    if !writable(out) {
        return Status::ErrNullPointer;
    }
    // SAFETY: caller contract.
    let ws = match unsafe { workspace_ref(ws) } {
        Ok(w) => w,
        Err(e) => return e,
    };
    let state = mpc_scratch_ref(&ws.mpc).warm_start_state();
    // SAFETY: checked writable above.
    unsafe { write(out, state) };
    Status::Ok
}

/// Replaces the warm start of `ws` (for replaying a recorded cycle, or for
/// a cold start with `valid = 0`).
///
/// `warm`: read only. With `valid = 1`, `time` must be finite with
/// |time| <= 1e6 s, `dt` in [0.01, 1] s, every control finite with
/// magnitude <= 1e3, `rho` in [1e-6, 1e6] and every multiplier finite with
/// magnitude <= 1e15; `reserved` must be 0.
/// Returns `L2C_OK`, `L2C_ERR_NULL_POINTER`, `L2C_ERR_NOT_INITIALISED`,
/// `L2C_ERR_NON_FINITE`, `L2C_ERR_OUT_OF_RANGE` or
/// `L2C_ERR_INVALID_ARGUMENT`; on an error `ws` is unchanged.
///
/// # Safety
/// Each pointer is NULL or points to a valid, aligned object of its type;
/// no overlap; not used by another thread during the call.
#[no_mangle]
pub unsafe extern "C" fn l2c_set_warm_start(
    ws: *mut WorkspaceStorage,
    warm: *const WarmStartState,
) -> Status {
    // SAFETY: caller contract.
    let ws = match unsafe { workspace(ws) } {
        Ok(w) => w,
        Err(e) => return e,
    };
    // SAFETY: caller contract.
    let warm = match unsafe { borrow(warm) } {
        Some(w) => *w,
        None => return Status::ErrNullPointer,
    };
    mpc_scratch(&mut ws.mpc).set_warm_start_state(&warm)
}

/// Runs one whole planning cycle (Sec. III and IV): fits the baseline to
/// `input->sketch`, extracts the maneuver, solves the MPC, and writes the
/// trajectory at `input->time + k dt` (k = 0..`L2C_HORIZON`), the solve
/// statistics and the deviation report into `*out`.
///
/// `ws`: initialised workspace; it keeps the last maneuver and the plan
/// (warm start of the next call). `out`: caller-owned `l2c_output`.
/// Returns:
/// - `L2C_OK`: `out` holds a plan that satisfies every constraint (SQP
///   converged, or stopped at its iteration cap with an admissible plan:
///   see `out->outcome`);
/// - `L2C_STATIONARY_SKETCH`: the sketch does not move; `out` is a stop;
/// - `L2C_CONSTRAINT_VIOLATED`: `out` obeys the dynamics and limits but a
///   tube, bound or limit needed slack above `violation_tolerance`;
/// - `L2C_FALLBACK`: the solve failed; `out` is a braking trajectory;
/// - an `L2C_ERR_*` code (as for `l2c_extract_maneuver`, and
///   `L2C_ERR_NON_FINITE` / `L2C_ERR_OUT_OF_RANGE` for `time`): `out` is untouched.
///
/// Cost: bounded by the iteration caps; the worst case per parameter
/// setting is stated with `l2c_mpc_params`.
///
/// # Safety
/// As for `l2c_extract_maneuver`; `out` points to a writable `l2c_output`.
#[no_mangle]
pub unsafe extern "C" fn l2c_plan(
    ws: *mut WorkspaceStorage,
    input: *const PlanInput,
    out: *mut Output,
) -> Status {
    // SAFETY: caller contract.
    let ws = match unsafe { workspace(ws) } {
        Ok(w) => w,
        Err(e) => return e,
    };
    // SAFETY: caller contract.
    let input = match unsafe { borrow(input) } {
        Some(i) => i,
        None => return Status::ErrNullPointer,
    };
    if !writable(out) {
        return Status::ErrNullPointer;
    }
    // SAFETY: caller contract on the map cells.
    let map = match unsafe { map_view(&input.map) } {
        Ok(m) => m,
        Err(e) => return e,
    };
    // SAFETY: caller contract on the obstacle array.
    let obstacles = match unsafe { obstacle_slice(input) } {
        Ok(o) => o,
        Err(e) => return e,
    };
    // SAFETY: checked writable; plain numbers, written only after validation.
    let out = match unsafe { out.as_mut() } {
        Some(o) => o,
        None => return Status::ErrNullPointer,
    };
    let minput = ManeuverInput {
        ego: input.ego,
        speed_limit: input.speed_limit,
        obstacles,
        map,
    };
    let params = ws.params;
    let mut buffers = PlanBuffers {
        params: &params,
        baseline: &mut ws.baseline,
        maneuver_scratch: &mut ws.maneuver,
        maneuver: &mut ws.last_maneuver,
        mpc: mpc_scratch(&mut ws.mpc),
    };
    let st = plan(&mut buffers, &input.sketch, &minput, input.time, out);
    // The last maneuver carries the stamp `l2c_extract_maneuver`'s would.
    if ws.last_maneuver.valid == 1 {
        ws.last_maneuver.workspace_stamp = ws.stamp();
    }
    st
}

/// Solves the MPC (Sec. IV) on a given maneuver: `maneuver` must come from
/// `l2c_extract_maneuver` (or be a copy of `l2c_plan`'s last maneuver) on
/// this workspace in its current state: the same baseline and parameters
/// (`l2c_maneuver.workspace_stamp`; else `L2C_ERR_STALE_MANEUVER`, nothing
/// written);
/// `ego` is the state it was extracted for (its v, a and steer start the
/// plan) and `time` [s] the time of that state. Writes `*out` as
/// `l2c_plan` does (bit for bit the same output as `l2c_plan` on the same
/// input, but for a stationary sketch, whose stop `l2c_plan` reports as
/// `L2C_STATIONARY_SKETCH`) and returns the same codes
/// (`L2C_ERR_INVALID_ARGUMENT` for a maneuver that is not valid).
///
/// # Safety
/// Each pointer is NULL or points to a valid, aligned object of its type;
/// no overlap; not used by another thread during the call.
#[no_mangle]
pub unsafe extern "C" fn l2c_solve_mpc(
    ws: *mut WorkspaceStorage,
    maneuver: *const Maneuver,
    ego: *const EgoState,
    time: Real,
    out: *mut Output,
) -> Status {
    // SAFETY: caller contract.
    let ws = match unsafe { workspace(ws) } {
        Ok(w) => w,
        Err(e) => return e,
    };
    // SAFETY: caller contract.
    let (maneuver, ego) = match unsafe { (borrow(maneuver), borrow(ego)) } {
        (Some(m), Some(e)) => (m, e),
        _ => return Status::ErrNullPointer,
    };
    if !writable(out) {
        return Status::ErrNullPointer;
    }
    if maneuver.workspace_stamp != ws.stamp() {
        return Status::ErrStaleManeuver;
    }
    // SAFETY: checked writable; written only after validation.
    let out = match unsafe { out.as_mut() } {
        Some(o) => o,
        None => return Status::ErrNullPointer,
    };
    let params = ws.params;
    let mpc = mpc_scratch(&mut ws.mpc);
    // The deviation report measures against the sketch the baseline was
    // fitted to, as `l2c_plan` does (the baseline keeps a copy of it).
    if ws.baseline.is_valid() {
        mpc.set_sketch(&ws.baseline, &ws.baseline.sketch);
    } else {
        mpc.sketch_count = 0;
    }
    solve_maneuver(&ws.baseline, &params, maneuver, ego, time, false, mpc, out)
}

/// Static description of a status code (NUL-terminated, never freed).
/// Unknown codes give "unknown status".
#[no_mangle]
pub extern "C" fn l2c_status_str(status: u32) -> *const c_char {
    let s: &'static core::ffi::CStr = match Status::from_u32(status) {
        Some(st) => st.as_cstr(),
        None => c"unknown status",
    };
    s.as_ptr()
}

/// The library version as a NUL-terminated static string, "major.minor.patch".
#[no_mangle]
pub extern "C" fn l2c_version() -> *const c_char {
    VERSION_CSTR.as_ptr()
}

const VERSION_CSTR: &core::ffi::CStr =
    match core::ffi::CStr::from_bytes_with_nul(concat!(env!("CARGO_PKG_VERSION"), "\0").as_bytes())
    {
        Ok(c) => c,
        Err(_) => c"unknown",
    };
