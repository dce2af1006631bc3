//! The C ABI (DESIGN.md, "The C contract"). The only module with `unsafe`.
//!
//! Every exported function NULL-checks and alignment-checks each pointer,
//! validates its inputs, computes into locals, and writes an output only when
//! the call succeeds, so a failing call leaves its outputs untouched (the
//! fit, which works in the caller's baseline, marks it invalid instead).
//! Enum-typed values that arrive from C (`l2c_status` in `l2c_status_str`)
//! are taken as `uint32_t` so that no bit pattern is undefined behaviour.

use core::ffi::c_char;

use crate::config::{coordinate_in_range, Params};
use crate::frenet::FrenetPoint;
use crate::sketch::Sketch;
use crate::spline::fit::fit_baseline;
use crate::spline::{Baseline, SplinePoint};
use crate::status::Status;
use crate::Real;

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

/// Static description of a status code (NUL-terminated, never freed).
/// Unknown codes give "unknown status".
#[no_mangle]
pub extern "C" fn l2c_status_str(status: u32) -> *const c_char {
    let s: &'static core::ffi::CStr = match status_from_u32(status) {
        Some(st) => status_cstr(st),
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

fn status_from_u32(v: u32) -> Option<Status> {
    const ALL: [Status; 13] = [
        Status::Ok,
        Status::StationarySketch,
        Status::ErrNullPointer,
        Status::ErrInvalidParams,
        Status::ErrNonFinite,
        Status::ErrEmptySketch,
        Status::ErrTooManyWaypoints,
        Status::ErrUnsortedTimestamps,
        Status::ErrInvalidBaseline,
        Status::ErrOutOfDomain,
        Status::ErrNumerical,
        Status::ErrInvalidArgument,
        Status::ErrOutOfRange,
    ];
    ALL.iter().copied().find(|s| *s as u32 == v)
}

fn status_cstr(s: Status) -> &'static core::ffi::CStr {
    match s {
        Status::Ok => c"ok",
        Status::StationarySketch => {
            c"stationary sketch: straight baseline produced, plan will stop"
        }
        Status::ErrNullPointer => c"a required pointer argument is NULL",
        Status::ErrInvalidParams => c"a parameter is out of range",
        Status::ErrNonFinite => c"an input value is NaN or infinite",
        Status::ErrEmptySketch => c"the sketch has no waypoints",
        Status::ErrTooManyWaypoints => c"the sketch has more waypoints than L2C_MAX_WAYPOINTS",
        Status::ErrUnsortedTimestamps => c"sketch timestamps are not strictly increasing",
        Status::ErrInvalidBaseline => c"the baseline is not a valid fitted baseline",
        Status::ErrOutOfDomain => c"the query lies outside the baseline's valid domain",
        Status::ErrNumerical => c"the least-squares system is numerically singular",
        Status::ErrInvalidArgument => c"a count or flag argument is out of range",
        Status::ErrOutOfRange => c"a coordinate or timestamp exceeds its documented magnitude",
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_status_round_trips_and_has_the_rust_text() {
        for v in 0..256u32 {
            if let Some(st) = status_from_u32(v) {
                assert_eq!(st as u32, v);
                assert_eq!(status_cstr(st).to_str().unwrap(), st.as_str());
            }
        }
        assert_eq!(status_from_u32(12345), None);
    }
}
