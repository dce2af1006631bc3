//! Status codes returned by every fallible operation (DESIGN.md, "The C contract").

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
}

impl Status {
    /// True for `Ok` and the non-error outcomes below 100.
    pub const fn is_success(self) -> bool {
        (self as u32) < 100
    }

    /// A static, NUL-free, human readable description.
    pub const fn as_str(self) -> &'static str {
        match self {
            Status::Ok => "ok",
            Status::StationarySketch => {
                "stationary sketch: straight baseline produced, plan will stop"
            }
            Status::ErrNullPointer => "a required pointer argument is NULL",
            Status::ErrInvalidParams => "a parameter is out of range",
            Status::ErrNonFinite => "an input value is NaN or infinite",
            Status::ErrEmptySketch => "the sketch has no waypoints",
            Status::ErrTooManyWaypoints => "the sketch has more waypoints than L2C_MAX_WAYPOINTS",
            Status::ErrUnsortedTimestamps => "sketch timestamps are not strictly increasing",
            Status::ErrInvalidBaseline => "the baseline is not a valid fitted baseline",
            Status::ErrOutOfDomain => "the query lies outside the baseline's valid domain",
            Status::ErrNumerical => "the least-squares system is numerically singular",
            Status::ErrInvalidArgument => "a count or flag argument is out of range",
            Status::ErrOutOfRange => "a coordinate or timestamp exceeds its documented magnitude",
            Status::ErrNotInitialised => "the workspace was not initialised by l2c_init",
        }
    }
}
