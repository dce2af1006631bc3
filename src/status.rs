//! Status codes returned by every fallible operation (DESIGN.md, "The C contract").

use core::ffi::CStr;

/// Outcome of a lab2car call.
///
/// `L2C_OK` is zero. Codes below `L2C_ERR_NULL_POINTER` (100) are outcomes
/// that still produce a valid output (for example a stationary sketch, which
/// the planner turns into a stop); codes from 100 up are errors, after which
/// the output is either untouched or explicitly marked invalid.
#[repr(u32)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Status {
    /// Success.
    Ok = 0,
    /// The sketch has a single distinct point (or all points coincide). A
    /// straight baseline through it (along the ego heading, else the +x axis)
    /// was produced; the planner turns this into a stop.
    StationarySketch = 1,
    /// The plan needed slack above `violation_tolerance` on a hard
    /// constraint (tube, longitudinal bound, v >= 0, lateral acceleration):
    /// the trajectory is written and obeys the dynamics and actuator limits,
    /// but it is NOT safe; `l2c_output.deviation` says which constraint.
    ConstraintViolated = 2,
    /// The solve failed on a valid input; the trajectory is the braking
    /// fallback (a controlled stop from the current state).
    Fallback = 3,
    /// A required pointer argument was NULL.
    ErrNullPointer = 100,
    /// A parameter is out of its documented range (see `l2c_params_validate`).
    ErrInvalidParams = 101,
    /// An input value is NaN or infinite.
    ErrNonFinite = 102,
    /// The sketch has no waypoints.
    ErrEmptySketch = 103,
    /// More waypoints than `L2C_MAX_WAYPOINTS`.
    ErrTooManyWaypoints = 104,
    /// Timestamps are present but not strictly increasing.
    ErrUnsortedTimestamps = 105,
    /// The baseline passed in was never fitted, or its fit failed.
    ErrInvalidBaseline = 106,
    /// A spline parameter or arc length lies outside the baseline's valid domain.
    ErrOutOfDomain = 107,
    /// The least-squares system was numerically singular (should not happen
    /// with `c_reg > 0`; reported rather than trusted).
    ErrNumerical = 108,
    /// A count or flag field holds a value outside its documented set.
    ErrInvalidArgument = 109,
    /// A coordinate exceeds `L2C_MAX_ABS_COORDINATE` or a timestamp
    /// `L2C_MAX_ABS_TIME` in magnitude.
    ErrOutOfRange = 110,
    /// The workspace was not initialised by `l2c_init`.
    ErrNotInitialised = 111,
    /// The sketch cannot be connected to the ego: it starts behind the ego
    /// and never passes within the lateral threshold of it, starts far
    /// beside it, or leaves its first waypoint backwards. Nothing is
    /// planned (no baseline through the ego follows such a sketch).
    ErrSketchNotConnected = 112,
    /// The caller was compiled against another version of the header: its
    /// ABI version or the size of a public struct differs from the
    /// library's (`l2c_init`). Nothing was read or written.
    ErrAbiMismatch = 113,
    /// The maneuver given to `l2c_solve_mpc` was not made by this workspace
    /// in its current state: it comes from another workspace, or the
    /// workspace's baseline was refitted or its parameters changed since
    /// (`l2c_maneuver.workspace_stamp`). Nothing was written.
    ErrStaleManeuver = 114,
    /// The ego's acceleration `ego.a` is above `mpc.accel_max` by more
    /// than `L2C_EGO_LIMIT_RELATIVE` of the acceleration range: releasing
    /// it at the jerk limit would accelerate the car far beyond any speed
    /// limit. Nothing is written.
    ErrEgoAccel = 115,
    /// The ego's steering angle `|ego.steer|` is above
    /// `mpc.steer_max` (1 + `L2C_EGO_LIMIT_RELATIVE`): beyond the
    /// steering's travel. Nothing is written.
    ErrEgoSteer = 116,
    /// The ego's lateral acceleration `ego.v`^2 tan|`ego.steer`| /
    /// `vehicle.wheelbase` is above `mpc.lateral_accel_max` (1 +
    /// `L2C_EGO_LIMIT_RELATIVE`): the kinematic bicycle does not describe
    /// a car in that state (it would turn a loop). Nothing is written.
    ErrEgoLateralAccel = 117,
}

impl Status {
    /// True for `Ok` and the non-error outcomes below 100.
    pub const fn is_success(self) -> bool {
        (self as u32) < 100
    }

    /// A static, human readable description (the text of `l2c_status_str`).
    pub fn as_str(self) -> &'static str {
        // Every text is ASCII, so the conversion never fails.
        self.as_cstr().to_str().unwrap_or_default()
    }

    /// The same description as a NUL-terminated C string: the one table of
    /// status texts, shared by Rust callers and `l2c_status_str`.
    pub const fn as_cstr(self) -> &'static CStr {
        match self {
            Status::Ok => c"ok",
            Status::StationarySketch => {
                c"stationary sketch: straight baseline produced, plan will stop"
            }
            Status::ConstraintViolated => {
                c"a hard constraint is violated: the trajectory is feasible but not safe"
            }
            Status::Fallback => c"the solve failed: the trajectory is the braking fallback",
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
            Status::ErrNotInitialised => c"the workspace was not initialised by l2c_init",
            Status::ErrSketchNotConnected => {
                c"the sketch cannot be connected to the ego (behind it, beside it, or backwards)"
            }
            Status::ErrAbiMismatch => {
                c"the header the caller was compiled with does not match the library (ABI version or struct size)"
            }
            Status::ErrStaleManeuver => {
                c"the maneuver was not made by this workspace in its current state (another workspace, a refit or new parameters since)"
            }
            Status::ErrEgoAccel => c"ego.a is above mpc.accel_max beyond L2C_EGO_LIMIT_RELATIVE",
            Status::ErrEgoSteer => c"|ego.steer| is above mpc.steer_max beyond L2C_EGO_LIMIT_RELATIVE",
            Status::ErrEgoLateralAccel => {
                c"the ego's lateral acceleration ego.v^2 tan|ego.steer| / wheelbase is above mpc.lateral_accel_max beyond L2C_EGO_LIMIT_RELATIVE"
            }
        }
    }

    /// The status with numeric value `v` (as received from C), if any.
    pub const fn from_u32(v: u32) -> Option<Status> {
        Some(match v {
            0 => Status::Ok,
            1 => Status::StationarySketch,
            2 => Status::ConstraintViolated,
            3 => Status::Fallback,
            100 => Status::ErrNullPointer,
            101 => Status::ErrInvalidParams,
            102 => Status::ErrNonFinite,
            103 => Status::ErrEmptySketch,
            104 => Status::ErrTooManyWaypoints,
            105 => Status::ErrUnsortedTimestamps,
            106 => Status::ErrInvalidBaseline,
            107 => Status::ErrOutOfDomain,
            108 => Status::ErrNumerical,
            109 => Status::ErrInvalidArgument,
            110 => Status::ErrOutOfRange,
            111 => Status::ErrNotInitialised,
            112 => Status::ErrSketchNotConnected,
            113 => Status::ErrAbiMismatch,
            114 => Status::ErrStaleManeuver,
            115 => Status::ErrEgoAccel,
            116 => Status::ErrEgoSteer,
            117 => Status::ErrEgoLateralAccel,
            _ => return None,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_code_round_trips_and_has_a_distinct_text() {
        let mut seen = 0;
        for v in 0..1000u32 {
            if let Some(st) = Status::from_u32(v) {
                assert_eq!(st as u32, v);
                assert!(!st.as_str().is_empty());
                for w in 0..v {
                    if let Some(other) = Status::from_u32(w) {
                        assert_ne!(other.as_str(), st.as_str());
                    }
                }
                seen += 1;
            }
        }
        assert_eq!(seen, 22);
    }
}
