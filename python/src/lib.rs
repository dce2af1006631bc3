//! `lab2car._native`: the pyo3 extension module behind the `lab2car` Python
//! package. It calls lab2car's Rust API (`lab2car::plan::plan`, the stage
//! functions) on buffers it owns, never the C ABI, so that the package's
//! tests can compare it with the C ABI as an independent path.
//!
//! The Python layer (`python/lab2car/__init__.py`) turns what this module
//! returns (plain ints, floats, dicts and numpy arrays) into dataclasses and
//! raises the library's statuses as exceptions; this module returns status
//! codes and never raises for a status itself, except `ValueError` /
//! `TypeError` for arguments that are not what the signature says (shape,
//! dtype, an unknown parameter name).
//!
//! Units are the library's: SI (m, s, rad), map frame, angles counter-clockwise.

#![warn(missing_docs)]

use lab2car::config::{
    coordinate_in_range, Configuration, L2C_HORIZON, L2C_MAX_ABS_COORDINATE, L2C_MAX_HULL_POINTS,
    L2C_MAX_OBSTACLES, L2C_MAX_TUBE_KNOTS, L2C_MAX_WAYPOINTS, L2C_MPC_ROWS, L2C_TIME_POINTS,
};
use lab2car::ffi::L2C_ABI_VERSION;
use lab2car::maneuver::ManeuverScratch;
use lab2car::maneuver::{extract_maneuver, validate_input, EgoState, Maneuver, ManeuverInput};
use lab2car::mpc::output::Output;
use lab2car::mpc::solve::{MpcScratch, WarmStartState};
use lab2car::obstacles::Obstacle;
use lab2car::plan::{plan, PlanBuffers};
use lab2car::raster::RasterView;
use lab2car::spline::anchor::FitAnchor;
use lab2car::spline::fit::fit_baseline_anchored;
use lab2car::{fit_baseline, Baseline, FrenetPoint, Params, Sketch, SplinePoint, Status, Waypoint};
use numpy::{
    PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2, PyReadonlyArray3,
};
use pyo3::exceptions::{PyKeyError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict};

// ---------------------------------------------------------------------------
// Statuses.

/// Every status of the library, in code order.
const STATUSES: [Status; 22] = [
    Status::Ok,
    Status::StationarySketch,
    Status::ConstraintViolated,
    Status::Fallback,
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
    Status::ErrNotInitialised,
    Status::ErrSketchNotConnected,
    Status::ErrAbiMismatch,
    Status::ErrStaleManeuver,
    Status::ErrEgoAccel,
    Status::ErrEgoSteer,
    Status::ErrEgoLateralAccel,
];

/// The C name of a status (the header's enumerator). The match has no
/// wildcard: a status added to the library fails to compile here.
fn c_name(s: Status) -> &'static str {
    match s {
        Status::Ok => "L2C_OK",
        Status::StationarySketch => "L2C_STATIONARY_SKETCH",
        Status::ConstraintViolated => "L2C_CONSTRAINT_VIOLATED",
        Status::Fallback => "L2C_FALLBACK",
        Status::ErrNullPointer => "L2C_ERR_NULL_POINTER",
        Status::ErrInvalidParams => "L2C_ERR_INVALID_PARAMS",
        Status::ErrNonFinite => "L2C_ERR_NON_FINITE",
        Status::ErrEmptySketch => "L2C_ERR_EMPTY_SKETCH",
        Status::ErrTooManyWaypoints => "L2C_ERR_TOO_MANY_WAYPOINTS",
        Status::ErrUnsortedTimestamps => "L2C_ERR_UNSORTED_TIMESTAMPS",
        Status::ErrInvalidBaseline => "L2C_ERR_INVALID_BASELINE",
        Status::ErrOutOfDomain => "L2C_ERR_OUT_OF_DOMAIN",
        Status::ErrNumerical => "L2C_ERR_NUMERICAL",
        Status::ErrInvalidArgument => "L2C_ERR_INVALID_ARGUMENT",
        Status::ErrOutOfRange => "L2C_ERR_OUT_OF_RANGE",
        Status::ErrNotInitialised => "L2C_ERR_NOT_INITIALISED",
        Status::ErrSketchNotConnected => "L2C_ERR_SKETCH_NOT_CONNECTED",
        Status::ErrAbiMismatch => "L2C_ERR_ABI_MISMATCH",
        Status::ErrStaleManeuver => "L2C_ERR_STALE_MANEUVER",
        Status::ErrEgoAccel => "L2C_ERR_EGO_ACCEL",
        Status::ErrEgoSteer => "L2C_ERR_EGO_STEER",
        Status::ErrEgoLateralAccel => "L2C_ERR_EGO_LATERAL_ACCEL",
    }
}

/// The status table: `(code, rust_name, c_name, description)` per status.
#[pyfunction]
fn statuses() -> Vec<(u32, String, &'static str, &'static str)> {
    STATUSES
        .iter()
        .map(|&s| (s as u32, format!("{s:?}"), c_name(s), s.as_str()))
        .collect()
}

// ---------------------------------------------------------------------------
// Parameters as a nested dict.

/// A parameter field, borrowed mutably.
enum Slot<'a> {
    Real(&'a mut f64),
    Word(&'a mut u32),
}

/// The parameter groups and their fields (`mpc.weights` is the group
/// `weights`, nested in the dict under `mpc`).
const PARAM_FIELDS: &[(&str, &[&str])] = &[
    (
        "vehicle",
        &["front_length", "rear_length", "width", "wheelbase"],
    ),
    (
        "baseline",
        &[
            "dist_max",
            "c_reg",
            "extension_behind",
            "merge_distance",
            "projection_samples_per_unit",
            "projection_iterations",
            "stop_at_path_end",
        ],
    ),
    (
        "maneuver",
        &[
            "configuration",
            "tube_qp_max_iterations",
            "dt",
            "lateral_threshold",
            "longitudinal_threshold",
            "min_tube_width",
            "longitudinal_margin",
            "tube_knot_spacing",
            "tube_smoothing",
            "soft_clearance",
            "ray_spacing",
            "hull_spacing",
        ],
    ),
    (
        "mpc",
        &[
            "jerk_min",
            "jerk_max",
            "steer_rate_max",
            "steer_max",
            "accel_min",
            "accel_max",
            "lateral_accel_max",
            "fallback_accel",
            "admm_tolerance",
            "sqp_tolerance",
            "violation_tolerance",
            "sqp_max_iterations",
            "admm_max_iterations",
            "rk4_substeps",
            "fixed_iterations",
            "qp_solver",
            "ipm_max_iterations",
            "ipm_tolerance",
        ],
    ),
    (
        "weights",
        &[
            "progress",
            "speed_ref",
            "accel_ref",
            "cruise",
            "speed_limit",
            "lateral",
            "heading",
            "accel",
            "jerk",
            "steer",
            "steer_rate",
            "lateral_accel",
            "terminal",
            "hard_slack",
            "soft_tube",
        ],
    ),
];

/// The field `group.name` of `p`.
fn slot<'a>(p: &'a mut Params, group: &str, name: &str) -> Option<Slot<'a>> {
    use Slot::{Real as R, Word as W};
    let (v, b, m, c) = (&mut p.vehicle, &mut p.baseline, &mut p.maneuver, &mut p.mpc);
    Some(match (group, name) {
        ("vehicle", "front_length") => R(&mut v.front_length),
        ("vehicle", "rear_length") => R(&mut v.rear_length),
        ("vehicle", "width") => R(&mut v.width),
        ("vehicle", "wheelbase") => R(&mut v.wheelbase),
        ("baseline", "dist_max") => R(&mut b.dist_max),
        ("baseline", "c_reg") => R(&mut b.c_reg),
        ("baseline", "extension_behind") => R(&mut b.extension_behind),
        ("baseline", "merge_distance") => R(&mut b.merge_distance),
        ("baseline", "projection_samples_per_unit") => W(&mut b.projection_samples_per_unit),
        ("baseline", "projection_iterations") => W(&mut b.projection_iterations),
        ("baseline", "stop_at_path_end") => W(&mut b.stop_at_path_end),
        ("maneuver", "configuration") => W(&mut m.configuration),
        ("maneuver", "tube_qp_max_iterations") => W(&mut m.tube_qp_max_iterations),
        ("maneuver", "dt") => R(&mut m.dt),
        ("maneuver", "lateral_threshold") => R(&mut m.lateral_threshold),
        ("maneuver", "longitudinal_threshold") => R(&mut m.longitudinal_threshold),
        ("maneuver", "min_tube_width") => R(&mut m.min_tube_width),
        ("maneuver", "longitudinal_margin") => R(&mut m.longitudinal_margin),
        ("maneuver", "tube_knot_spacing") => R(&mut m.tube_knot_spacing),
        ("maneuver", "tube_smoothing") => R(&mut m.tube_smoothing),
        ("maneuver", "soft_clearance") => R(&mut m.soft_clearance),
        ("maneuver", "ray_spacing") => R(&mut m.ray_spacing),
        ("maneuver", "hull_spacing") => R(&mut m.hull_spacing),
        ("mpc", "jerk_min") => R(&mut c.jerk_min),
        ("mpc", "jerk_max") => R(&mut c.jerk_max),
        ("mpc", "steer_rate_max") => R(&mut c.steer_rate_max),
        ("mpc", "steer_max") => R(&mut c.steer_max),
        ("mpc", "accel_min") => R(&mut c.accel_min),
        ("mpc", "accel_max") => R(&mut c.accel_max),
        ("mpc", "lateral_accel_max") => R(&mut c.lateral_accel_max),
        ("mpc", "fallback_accel") => R(&mut c.fallback_accel),
        ("mpc", "admm_tolerance") => R(&mut c.admm_tolerance),
        ("mpc", "sqp_tolerance") => R(&mut c.sqp_tolerance),
        ("mpc", "violation_tolerance") => R(&mut c.violation_tolerance),
        ("mpc", "sqp_max_iterations") => W(&mut c.sqp_max_iterations),
        ("mpc", "admm_max_iterations") => W(&mut c.admm_max_iterations),
        ("mpc", "rk4_substeps") => W(&mut c.rk4_substeps),
        ("mpc", "fixed_iterations") => W(&mut c.fixed_iterations),
        ("mpc", "qp_solver") => W(&mut c.qp_solver),
        ("mpc", "ipm_max_iterations") => W(&mut c.ipm_max_iterations),
        ("mpc", "ipm_tolerance") => R(&mut c.ipm_tolerance),
        ("weights", "progress") => R(&mut c.weights.progress),
        ("weights", "speed_ref") => R(&mut c.weights.speed_ref),
        ("weights", "accel_ref") => R(&mut c.weights.accel_ref),
        ("weights", "cruise") => R(&mut c.weights.cruise),
        ("weights", "speed_limit") => R(&mut c.weights.speed_limit),
        ("weights", "lateral") => R(&mut c.weights.lateral),
        ("weights", "heading") => R(&mut c.weights.heading),
        ("weights", "accel") => R(&mut c.weights.accel),
        ("weights", "jerk") => R(&mut c.weights.jerk),
        ("weights", "steer") => R(&mut c.weights.steer),
        ("weights", "steer_rate") => R(&mut c.weights.steer_rate),
        ("weights", "lateral_accel") => R(&mut c.weights.lateral_accel),
        ("weights", "terminal") => R(&mut c.weights.terminal),
        ("weights", "hard_slack") => R(&mut c.weights.hard_slack),
        ("weights", "soft_tube") => R(&mut c.weights.soft_tube),
        _ => return None,
    })
}

/// `p` as a nested dict `{group: {field: value}}`, `weights` inside `mpc`.
fn params_to_dict<'py>(py: Python<'py>, p: &Params) -> PyResult<Bound<'py, PyDict>> {
    let mut p = *p;
    let top = PyDict::new(py);
    for (group, names) in PARAM_FIELDS {
        let d = PyDict::new(py);
        for name in names.iter() {
            match slot(&mut p, group, name) {
                Some(Slot::Real(v)) => d.set_item(name, *v)?,
                Some(Slot::Word(v)) => d.set_item(name, *v)?,
                None => return Err(PyKeyError::new_err(format!("{group}.{name}"))),
            }
        }
        if *group == "weights" {
            let mpc = top
                .get_item("mpc")?
                .ok_or_else(|| PyKeyError::new_err("mpc"))?;
            mpc.set_item("weights", d)?;
        } else {
            top.set_item(group, d)?;
        }
    }
    Ok(top)
}

/// Overrides the fields of `p` named in the nested dict `d` (any subset).
fn apply_group(p: &mut Params, group: &str, d: &Bound<'_, PyDict>) -> PyResult<()> {
    for (k, v) in d.iter() {
        let name: String = k.extract()?;
        if group == "mpc" && name == "weights" {
            let w = v.downcast::<PyDict>()?;
            apply_group(p, "weights", w)?;
            continue;
        }
        match slot(p, group, &name) {
            Some(Slot::Real(f)) => *f = v.extract()?,
            Some(Slot::Word(f)) => {
                *f = v.extract().map_err(|_| {
                    PyTypeError::new_err(format!("{group}.{name}: an integer in 0..2^32"))
                })?
            }
            None => return Err(PyKeyError::new_err(format!("no parameter {group}.{name}"))),
        }
    }
    Ok(())
}

/// The default parameters with the overrides of `d` (None: the defaults).
fn params_from(d: Option<&Bound<'_, PyDict>>) -> PyResult<Params> {
    let mut p = Params::default();
    if let Some(d) = d {
        for (k, v) in d.iter() {
            let group: String = k.extract()?;
            if !PARAM_FIELDS.iter().any(|(g, _)| *g == group) || group == "weights" {
                return Err(PyKeyError::new_err(format!("no parameter group {group}")));
            }
            apply_group(&mut p, &group, v.downcast::<PyDict>()?)?;
        }
    }
    Ok(p)
}

/// The default parameters as a nested dict.
#[pyfunction]
fn default_params(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    params_to_dict(py, &Params::default())
}

/// `(status, params)`: the defaults with `overrides` applied and the status
/// of the library's validation of them (`Params::validate`).
#[pyfunction]
#[pyo3(signature = (overrides=None))]
fn resolve_params<'py>(
    py: Python<'py>,
    overrides: Option<&Bound<'py, PyDict>>,
) -> PyResult<(u32, Bound<'py, PyDict>)> {
    let p = params_from(overrides)?;
    Ok((p.validate() as u32, params_to_dict(py, &p)?))
}

// ---------------------------------------------------------------------------
// Inputs.

/// Why a Python argument cannot be handed to the library: a status (the
/// one the C ABI returns for the same input) or a Python error.
enum InputError {
    Status(Status),
    Py(PyErr),
}

impl From<PyErr> for InputError {
    fn from(e: PyErr) -> Self {
        InputError::Py(e)
    }
}

/// The sketch of an `(n, 2)` (path) or `(n, 3)` (x, y, t) array. More than
/// `L2C_MAX_WAYPOINTS` rows is the library's `ErrTooManyWaypoints`.
fn sketch_of(points: &PyReadonlyArray2<'_, f64>, timed: bool) -> Result<Sketch, InputError> {
    let a = points.as_array();
    let (n, cols) = a.dim();
    let shape_ok = if timed {
        cols == 3
    } else {
        cols == 2 || cols == 3
    };
    if !shape_ok {
        return Err(PyValueError::new_err(
            "sketch: an (n, 2) array of x, y [m], or (n, 3) of x, y [m], t [s] (timed needs 3 columns)",
        )
        .into());
    }
    if n > L2C_MAX_WAYPOINTS {
        return Err(InputError::Status(Status::ErrTooManyWaypoints));
    }
    let wps: Vec<Waypoint> = a
        .rows()
        .into_iter()
        .map(|r| Waypoint {
            x: r[0],
            y: r[1],
            t: if cols == 3 { r[2] } else { 0.0 },
        })
        .collect();
    Sketch::from_points(&wps, timed).ok_or(InputError::Status(Status::ErrTooManyWaypoints))
}

/// The ego state of a 6-vector (x [m], y [m], heading [rad], v [m/s],
/// a [m/s^2], steer [rad]).
fn ego_of(e: &PyReadonlyArray1<'_, f64>) -> Result<EgoState, InputError> {
    let e = e.as_array();
    if e.len() != 6 {
        return Err(PyValueError::new_err("ego: 6 values x, y, heading, v, a, steer").into());
    }
    Ok(EgoState {
        x: e[0],
        y: e[1],
        heading: e[2],
        v: e[3],
        a: e[4],
        steer: e[5],
    })
}

/// Obstacles from dense arrays: `ids` (m,), `classes` (m,), `counts`
/// (m, L2C_TIME_POINTS) and `points` (m, L2C_TIME_POINTS, L2C_MAX_HULL_POINTS * 2).
/// More than `L2C_MAX_OBSTACLES`, a class or count beyond its range: the
/// C ABI's `ErrInvalidArgument` (the library's check for the count and
/// class fields).
fn obstacles_of(
    ids: &PyReadonlyArray1<'_, u32>,
    classes: &PyReadonlyArray1<'_, u32>,
    counts: &PyReadonlyArray2<'_, u32>,
    points: &PyReadonlyArray3<'_, f64>,
) -> Result<Vec<Obstacle>, InputError> {
    let (ids, classes, counts, points) = (
        ids.as_array(),
        classes.as_array(),
        counts.as_array(),
        points.as_array(),
    );
    let m = ids.len();
    if classes.len() != m
        || counts.dim() != (m, L2C_TIME_POINTS)
        || points.dim() != (m, L2C_TIME_POINTS, 2 * L2C_MAX_HULL_POINTS)
    {
        return Err(PyValueError::new_err("obstacles: inconsistent array shapes").into());
    }
    if m > L2C_MAX_OBSTACLES {
        return Err(InputError::Status(Status::ErrInvalidArgument));
    }
    let mut out = vec![Obstacle::EMPTY; m];
    for (i, o) in out.iter_mut().enumerate() {
        o.id = ids[i];
        o.class = classes[i];
        for (k, step) in o.steps.iter_mut().enumerate() {
            step.count = counts[(i, k)];
            for (j, q) in step.points.iter_mut().enumerate() {
                *q = [points[(i, k, 2 * j)], points[(i, k, 2 * j + 1)]];
            }
        }
    }
    Ok(out)
}

/// A drivable raster: `cells` (height, width) uint8, row 0 at `origin_y`.
struct MapArgs<'a> {
    cells: &'a [u8],
    width: usize,
    height: usize,
    resolution: f64,
    origin: (f64, f64),
}

/// The map view of the library (its checks: `RasterView::new`).
fn view_of<'a>(m: &Option<MapArgs<'a>>) -> Result<Option<RasterView<'a>>, InputError> {
    match m {
        None => Ok(None),
        Some(m) => RasterView::new(
            m.cells,
            m.width,
            m.height,
            m.resolution,
            m.origin.0,
            m.origin.1,
        )
        .map(Some)
        .map_err(InputError::Status),
    }
}

/// The anchor `l2c_plan` fits the baseline from.
fn anchor_of(ego: &EgoState, speed_limit: f64) -> FitAnchor {
    FitAnchor {
        x: ego.x,
        y: ego.y,
        heading: ego.heading,
        speed: ego.v,
        speed_limit,
    }
}

// ---------------------------------------------------------------------------
// Outputs.

/// FNV-1a over the `Debug` text of a status and an output: the digest the
/// simulator's cycle records carry (`sim/src/record.rs`, `output_digest`).
fn digest(status: Status, out: &Output) -> u64 {
    let text = format!("{status:?} {out:?}");
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in text.bytes() {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    h
}

/// The bytes of `l2c_output` as the C ABI lays it out (repr(C), no
/// padding: every field in order, native endianness), written field by
/// field without `unsafe`.
fn output_bytes(out: &Output) -> Vec<u8> {
    let mut b = Vec::with_capacity(core::mem::size_of::<Output>());
    let w = |b: &mut Vec<u8>, v: u32| b.extend_from_slice(&v.to_ne_bytes());
    let r = |b: &mut Vec<u8>, v: f64| b.extend_from_slice(&v.to_ne_bytes());
    w(&mut b, out.valid);
    w(&mut b, out.outcome);
    w(&mut b, out.count);
    w(&mut b, out.fallback_reason);
    r(&mut b, out.dt);
    for p in &out.points {
        for v in [
            p.t,
            p.x,
            p.y,
            p.yaw,
            p.v,
            p.a,
            p.steer,
            p.jerk,
            p.steer_rate,
            p.curvature,
            p.s,
            p.n,
        ] {
            r(&mut b, v);
        }
    }
    for d in &out.deviation {
        r(&mut b, d.lateral);
        r(&mut b, d.longitudinal);
        r(&mut b, d.speed);
        w(&mut b, d.cause);
        w(&mut b, d.source);
    }
    let s = &out.stats;
    w(&mut b, s.sqp_iterations);
    w(&mut b, s.admm_iterations);
    for v in [
        s.primal_residual,
        s.dual_residual,
        s.max_violation,
        s.slack,
        s.cost,
        s.merit,
    ] {
        r(&mut b, v);
    }
    b
}

/// A column of `n` values as a numpy array.
fn column<'py, T: numpy::Element + Copy>(
    py: Python<'py>,
    n: usize,
    f: impl Fn(usize) -> T,
) -> Bound<'py, PyArray1<T>> {
    let v: Vec<T> = (0..n).map(f).collect();
    PyArray1::from_vec(py, v)
}

/// An output as a dict: scalars, one numpy array per trajectory and
/// deviation field, the statistics, the digest and the C bytes.
fn output_dict<'py>(py: Python<'py>, st: Status, out: &Output) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let n = L2C_TIME_POINTS;
    let pts = &out.points;
    d.set_item("status", st as u32)?;
    d.set_item("valid", out.valid)?;
    d.set_item("outcome", out.outcome)?;
    d.set_item("count", out.count)?;
    d.set_item("fallback_reason", out.fallback_reason)?;
    d.set_item("dt", out.dt)?;
    d.set_item("t", column(py, n, |k| pts[k].t))?;
    d.set_item("x", column(py, n, |k| pts[k].x))?;
    d.set_item("y", column(py, n, |k| pts[k].y))?;
    d.set_item("yaw", column(py, n, |k| pts[k].yaw))?;
    d.set_item("v", column(py, n, |k| pts[k].v))?;
    d.set_item("a", column(py, n, |k| pts[k].a))?;
    d.set_item("steer", column(py, n, |k| pts[k].steer))?;
    d.set_item("jerk", column(py, n, |k| pts[k].jerk))?;
    d.set_item("steer_rate", column(py, n, |k| pts[k].steer_rate))?;
    d.set_item("curvature", column(py, n, |k| pts[k].curvature))?;
    d.set_item("s", column(py, n, |k| pts[k].s))?;
    d.set_item("n", column(py, n, |k| pts[k].n))?;
    let dev = &out.deviation;
    d.set_item("dev_lateral", column(py, n, |k| dev[k].lateral))?;
    d.set_item("dev_longitudinal", column(py, n, |k| dev[k].longitudinal))?;
    d.set_item("dev_speed", column(py, n, |k| dev[k].speed))?;
    d.set_item("dev_cause", column(py, n, |k| dev[k].cause))?;
    d.set_item("dev_source", column(py, n, |k| dev[k].source))?;
    let s = &out.stats;
    let stats = PyDict::new(py);
    stats.set_item("sqp_iterations", s.sqp_iterations)?;
    stats.set_item("qp_iterations", s.admm_iterations)?;
    stats.set_item("primal_residual", s.primal_residual)?;
    stats.set_item("dual_residual", s.dual_residual)?;
    stats.set_item("max_violation", s.max_violation)?;
    stats.set_item("slack", s.slack)?;
    stats.set_item("cost", s.cost)?;
    stats.set_item("merit", s.merit)?;
    d.set_item("stats", stats)?;
    d.set_item("digest", digest(st, out))?;
    d.set_item("raw", PyBytes::new(py, &output_bytes(out)))?;
    Ok(d)
}

/// A maneuver as a dict of numpy arrays (tubes as (L2C_TIME_POINTS, 4,
/// knot_count): left hard, right hard, left soft, right soft).
fn maneuver_dict<'py>(py: Python<'py>, st: Status, m: &Maneuver) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let n = L2C_TIME_POINTS;
    d.set_item("status", st as u32)?;
    d.set_item("configuration", m.configuration)?;
    d.set_item("stay_ahead", m.stay_ahead)?;
    d.set_item("dt", m.dt)?;
    d.set_item("ego_s", m.ego.s)?;
    d.set_item("ego_n", m.ego.n)?;
    d.set_item("ego_heading_error", m.ego_heading_error)?;
    d.set_item("speed_limit", m.speed_limit)?;
    d.set_item("has_references", m.has_references)?;
    d.set_item("tracking", m.tracking)?;
    d.set_item("s_ref", column(py, n, |k| m.s_ref[k]))?;
    d.set_item("v_ref", column(py, n, |k| m.v_ref[k]))?;
    d.set_item("a_ref", column(py, n, |k| m.a_ref[k]))?;
    d.set_item("s_lower", column(py, n, |k| m.s_lower[k]))?;
    d.set_item("s_upper", column(py, n, |k| m.s_upper[k]))?;
    d.set_item("lower_source", column(py, n, |k| m.lower_source[k]))?;
    d.set_item("upper_source", column(py, n, |k| m.upper_source[k]))?;
    let knots = (m.knot_count as usize).min(L2C_MAX_TUBE_KNOTS);
    d.set_item("knot_spacing", m.knot_spacing)?;
    d.set_item("soft_clearance", m.soft_clearance)?;
    let mut tubes = Vec::with_capacity(n);
    for step in &m.tubes {
        // The hard tubes; the soft ones lie `soft_clearance` inside.
        tubes.push([step[0][..knots].to_vec(), step[1][..knots].to_vec()].concat());
    }
    let arr = PyArray2::from_vec2(py, &tubes).map_err(|e| PyValueError::new_err(e.to_string()))?;
    d.set_item("tubes", arr.reshape([n, 2, knots])?)?;
    let st = &m.stats;
    let stats = PyDict::new(py);
    stats.set_item("considered", st.considered)?;
    stats.set_item("lateral_samples", st.lateral_samples)?;
    stats.set_item("longitudinal_samples", st.longitudinal_samples)?;
    stats.set_item("obstacles_behind", st.obstacles_behind)?;
    stats.set_item("obstacles_ahead", st.obstacles_ahead)?;
    stats.set_item("tube_qp_iterations", st.tube_qp_iterations)?;
    stats.set_item("tube_qp_failures", st.tube_qp_failures)?;
    d.set_item("stats", stats)?;
    Ok(d)
}

/// A spline point as a dict.
fn spline_point_dict<'py>(py: Python<'py>, p: &SplinePoint) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("p", p.p)?;
    d.set_item("s", p.s)?;
    d.set_item("x", p.x)?;
    d.set_item("y", p.y)?;
    d.set_item("heading", p.heading)?;
    d.set_item("curvature", p.curvature)?;
    Ok(d)
}

/// A Frenet point as `(s, n, domain)`.
fn frenet_tuple(f: &FrenetPoint) -> (f64, f64, u32) {
    (f.s, f.n, f.domain)
}

// ---------------------------------------------------------------------------
// The baseline.

/// A fitted baseline (quartic cardinal B-spline, Sec. III-A), owned by
/// Python: from `fit_baseline`, or a copy of a planner's.
#[pyclass(module = "lab2car._native")]
struct NativeBaseline {
    b: Box<Baseline>,
}

#[pymethods]
impl NativeBaseline {
    /// True when the baseline holds a successful fit.
    #[getter]
    fn valid(&self) -> bool {
        self.b.is_valid()
    }

    /// Arc length of the valid domain [m].
    #[getter]
    fn length(&self) -> f64 {
        self.b.length
    }

    /// Number of control points.
    #[getter]
    fn control_points(&self) -> u32 {
        self.b.n_ctrl
    }

    /// `(status, point)` at arc length `s` [m] (`l2c_spline_eval`'s checks).
    fn eval<'py>(&self, py: Python<'py>, s: f64) -> PyResult<(u32, Option<Bound<'py, PyDict>>)> {
        if !self.b.is_valid() {
            return Ok((Status::ErrInvalidBaseline as u32, None));
        }
        if !s.is_finite() {
            return Ok((Status::ErrNonFinite as u32, None));
        }
        match self.b.point_at_s(s) {
            Some(p) => Ok((Status::Ok as u32, Some(spline_point_dict(py, &p)?))),
            None => Ok((Status::ErrOutOfDomain as u32, None)),
        }
    }

    /// `(status, s, n, domain)` of the projection of (x, y) [m] onto the
    /// baseline (supplement Alg. 1; `l2c_spline_project`'s checks).
    fn project(&self, x: f64, y: f64) -> (u32, f64, f64, u32) {
        if !self.b.is_valid() {
            return (Status::ErrInvalidBaseline as u32, 0.0, 0.0, 0);
        }
        if !x.is_finite() || !y.is_finite() {
            return (Status::ErrNonFinite as u32, 0.0, 0.0, 0);
        }
        if !coordinate_in_range(x) || !coordinate_in_range(y) {
            return (Status::ErrOutOfRange as u32, 0.0, 0.0, 0);
        }
        let (s, n, dom) = frenet_tuple(&self.b.project(x, y, self.b.projection_iterations));
        (Status::Ok as u32, s, n, dom)
    }

    /// `(status, x, y)` of the spline-space point (s, n) [m]
    /// (`l2c_spline_to_cartesian`'s checks).
    fn to_cartesian(&self, s: f64, n: f64) -> (u32, f64, f64) {
        if !self.b.is_valid() {
            return (Status::ErrInvalidBaseline as u32, 0.0, 0.0);
        }
        if !s.is_finite() || !n.is_finite() {
            return (Status::ErrNonFinite as u32, 0.0, 0.0);
        }
        if !(s >= 0.0 && s <= self.b.length) {
            return (Status::ErrOutOfDomain as u32, 0.0, 0.0);
        }
        if !coordinate_in_range(n) {
            return (Status::ErrOutOfRange as u32, 0.0, 0.0);
        }
        let (x, y) = self.b.to_cartesian(s, n);
        (Status::Ok as u32, x, y)
    }

    /// The baseline sampled every `step` [m] of arc length (and at its
    /// end): an (m, 4) array of s [m], x [m], y [m], heading [rad].
    fn sample<'py>(&self, py: Python<'py>, step: f64) -> PyResult<Bound<'py, PyArray2<f64>>> {
        if step.is_nan() || step <= 0.0 || !self.b.is_valid() {
            return Err(PyValueError::new_err(
                "sample: a valid baseline and step > 0 [m]",
            ));
        }
        let len = self.b.length;
        let count = ((len / step).ceil() as usize).min(1_000_000);
        let mut rows = Vec::with_capacity(count + 1);
        for i in 0..=count {
            let s = (i as f64 * step).min(len);
            if let Some(p) = self.b.point_at_s(s) {
                rows.push(vec![p.s, p.x, p.y, p.heading]);
            }
        }
        PyArray2::from_vec2(py, &rows).map_err(|e| PyValueError::new_err(e.to_string()))
    }

    /// The fit report: residual and extension facts of the last fit.
    fn report<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let r = &self.b.report;
        let d = PyDict::new(py);
        d.set_item("effective_dist_max", r.effective_dist_max)?;
        d.set_item("merged_waypoints", r.merged_waypoints)?;
        d.set_item("fit_points", r.fit_points)?;
        d.set_item("first_waypoint_s", r.first_waypoint_s)?;
        d.set_item("max_residual", r.max_residual)?;
        Ok(d)
    }
}

/// `(status, baseline)`: the baseline fitted to a sketch alone
/// (`l2c_fit_baseline`; `ego_heading` [rad] orients the extension behind
/// the first waypoint). The baseline is returned on every status.
#[pyfunction]
#[pyo3(signature = (sketch, timed, params=None, ego_heading=None))]
fn fit_baseline_native(
    sketch: PyReadonlyArray2<'_, f64>,
    timed: bool,
    params: Option<&Bound<'_, PyDict>>,
    ego_heading: Option<f64>,
) -> PyResult<(u32, NativeBaseline)> {
    let p = params_from(params)?;
    let mut b = Box::new(Baseline::zeroed());
    let st = match sketch_of(&sketch, timed) {
        Ok(sk) => fit_baseline(&mut b, &p, &sk, ego_heading),
        Err(InputError::Status(s)) => s,
        Err(InputError::Py(e)) => return Err(e),
    };
    Ok((st as u32, NativeBaseline { b }))
}

// ---------------------------------------------------------------------------
// The planner.

/// One planner instance: the parameters and every buffer of the pipeline
/// (the workspace's parts), about 0.5 MB on the heap.
#[pyclass(module = "lab2car._native")]
struct NativePlanner {
    params: Params,
    baseline: Box<Baseline>,
    scratch: Box<ManeuverScratch>,
    maneuver: Box<Maneuver>,
    mpc: Box<MpcScratch>,
    output: Box<Output>,
}

/// The arguments of one cycle, converted.
struct Cycle<'a> {
    ego: EgoState,
    sketch: Sketch,
    obstacles: Vec<Obstacle>,
    map: Option<MapArgs<'a>>,
}

/// Converts the arguments of `plan` / `extract_maneuver`.
#[allow(clippy::too_many_arguments)]
fn cycle_of<'a>(
    ego: &PyReadonlyArray1<'_, f64>,
    sketch: &PyReadonlyArray2<'_, f64>,
    timed: bool,
    obstacles: (
        &PyReadonlyArray1<'_, u32>,
        &PyReadonlyArray1<'_, u32>,
        &PyReadonlyArray2<'_, u32>,
        &PyReadonlyArray3<'_, f64>,
    ),
    cells: Option<&'a PyReadonlyArray2<'_, u8>>,
    map_geometry: (f64, f64, f64),
) -> Result<Cycle<'a>, InputError> {
    let ego = ego_of(ego)?;
    let sketch = sketch_of(sketch, timed)?;
    let obstacles = obstacles_of(obstacles.0, obstacles.1, obstacles.2, obstacles.3)?;
    let map = match cells {
        None => None,
        Some(c) => {
            let (height, width) = c.as_array().dim();
            let slice = c.as_slice().map_err(|_| {
                PyValueError::new_err("map cells: a C-contiguous (height, width) uint8 array")
            })?;
            Some(MapArgs {
                cells: slice,
                width,
                height,
                resolution: map_geometry.0,
                origin: (map_geometry.1, map_geometry.2),
            })
        }
    };
    Ok(Cycle {
        ego,
        sketch,
        obstacles,
        map,
    })
}

#[pymethods]
impl NativePlanner {
    /// A planner with the default parameters overridden by `params`
    /// (a nested dict, any subset); ValueError naming the status when
    /// they do not validate (the Python layer raises the status instead).
    #[new]
    #[pyo3(signature = (params=None))]
    fn new(params: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let params = params_from(params)?;
        let st = params.validate();
        if st != Status::Ok {
            return Err(PyValueError::new_err(format!("{}", st as u32)));
        }
        Ok(NativePlanner {
            params,
            baseline: Box::new(Baseline::zeroed()),
            scratch: Box::new(ManeuverScratch::ZEROED),
            maneuver: Box::new(Maneuver::ZEROED),
            mpc: Box::new(MpcScratch::new()),
            output: Box::new(Output::ZEROED),
        })
    }

    /// The parameters as a nested dict.
    fn params<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        params_to_dict(py, &self.params)
    }

    /// One planning cycle (`l2c_plan` through the Rust API): returns the
    /// output dict (see `output_dict`); on an error status only
    /// `{"status": code}`, and the planner is unchanged but for what the
    /// library itself leaves (as the C ABI).
    #[allow(clippy::too_many_arguments)]
    #[pyo3(signature = (ego, sketch, timed, ids, classes, counts, points, cells, resolution, origin_x, origin_y, speed_limit, time))]
    fn plan<'py>(
        &mut self,
        py: Python<'py>,
        ego: PyReadonlyArray1<'py, f64>,
        sketch: PyReadonlyArray2<'py, f64>,
        timed: bool,
        ids: PyReadonlyArray1<'py, u32>,
        classes: PyReadonlyArray1<'py, u32>,
        counts: PyReadonlyArray2<'py, u32>,
        points: PyReadonlyArray3<'py, f64>,
        cells: Option<PyReadonlyArray2<'py, u8>>,
        resolution: f64,
        origin_x: f64,
        origin_y: f64,
        speed_limit: f64,
        time: f64,
    ) -> PyResult<Bound<'py, PyDict>> {
        let err = |py: Python<'py>, s: Status| -> PyResult<Bound<'py, PyDict>> {
            let d = PyDict::new(py);
            d.set_item("status", s as u32)?;
            Ok(d)
        };
        let cycle = match cycle_of(
            &ego,
            &sketch,
            timed,
            (&ids, &classes, &counts, &points),
            cells.as_ref(),
            (resolution, origin_x, origin_y),
        ) {
            Ok(c) => c,
            Err(InputError::Status(s)) => return err(py, s),
            Err(InputError::Py(e)) => return Err(e),
        };
        let map = match view_of(&cycle.map) {
            Ok(m) => m,
            Err(InputError::Status(s)) => return err(py, s),
            Err(InputError::Py(e)) => return Err(e),
        };
        let input = ManeuverInput {
            ego: cycle.ego,
            speed_limit,
            obstacles: &cycle.obstacles,
            map,
        };
        let params = self.params;
        let mut buffers = PlanBuffers {
            params: &params,
            baseline: &mut self.baseline,
            maneuver_scratch: &mut self.scratch,
            maneuver: &mut self.maneuver,
            mpc: &mut self.mpc,
        };
        let st = plan(&mut buffers, &cycle.sketch, &input, time, &mut self.output);
        if !st.is_success() {
            return err(py, st);
        }
        output_dict(py, st, &self.output)
    }

    /// Fits the baseline from the ego and extracts the maneuver
    /// (`l2c_extract_maneuver` through the Rust API): the maneuver dict, or
    /// `{"status": code}` on an error.
    #[allow(clippy::too_many_arguments)]
    #[pyo3(signature = (ego, sketch, timed, ids, classes, counts, points, cells, resolution, origin_x, origin_y, speed_limit))]
    fn extract_maneuver<'py>(
        &mut self,
        py: Python<'py>,
        ego: PyReadonlyArray1<'py, f64>,
        sketch: PyReadonlyArray2<'py, f64>,
        timed: bool,
        ids: PyReadonlyArray1<'py, u32>,
        classes: PyReadonlyArray1<'py, u32>,
        counts: PyReadonlyArray2<'py, u32>,
        points: PyReadonlyArray3<'py, f64>,
        cells: Option<PyReadonlyArray2<'py, u8>>,
        resolution: f64,
        origin_x: f64,
        origin_y: f64,
        speed_limit: f64,
    ) -> PyResult<Bound<'py, PyDict>> {
        let err = |py: Python<'py>, s: Status| -> PyResult<Bound<'py, PyDict>> {
            let d = PyDict::new(py);
            d.set_item("status", s as u32)?;
            Ok(d)
        };
        let cycle = match cycle_of(
            &ego,
            &sketch,
            timed,
            (&ids, &classes, &counts, &points),
            cells.as_ref(),
            (resolution, origin_x, origin_y),
        ) {
            Ok(c) => c,
            Err(InputError::Status(s)) => return err(py, s),
            Err(InputError::Py(e)) => return Err(e),
        };
        let map = match view_of(&cycle.map) {
            Ok(m) => m,
            Err(InputError::Status(s)) => return err(py, s),
            Err(InputError::Py(e)) => return Err(e),
        };
        let input = ManeuverInput {
            ego: cycle.ego,
            speed_limit,
            obstacles: &cycle.obstacles,
            map,
        };
        let st = validate_input(&self.params, &input);
        if st != Status::Ok {
            return err(py, st);
        }
        let anchor = anchor_of(&cycle.ego, speed_limit);
        let fit = fit_baseline_anchored(&mut self.baseline, &self.params, &cycle.sketch, &anchor);
        if !fit.is_success() {
            return err(py, fit);
        }
        let st = extract_maneuver(
            &self.baseline,
            &self.params,
            &input,
            &mut self.scratch,
            &mut self.maneuver,
        );
        if st != Status::Ok {
            self.baseline.valid = 0;
            return err(py, st);
        }
        maneuver_dict(py, fit, &self.maneuver)
    }

    /// A copy of the baseline of the last cycle (or fit).
    fn baseline(&self) -> NativeBaseline {
        NativeBaseline {
            b: self.baseline.clone(),
        }
    }

    /// The warm start the next cycle uses (`l2c_get_warm_start`):
    /// `(valid, time [s], dt [s], rho, controls (L2C_HORIZON, 2) of jerk
    /// [m/s^3] and steering rate [rad/s], multipliers (L2C_TIME_POINTS,
    /// L2C_MPC_ROWS))`.
    #[allow(clippy::type_complexity)]
    fn get_warm_start<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<(
        u32,
        f64,
        f64,
        f64,
        Bound<'py, PyArray2<f64>>,
        Bound<'py, PyArray2<f64>>,
    )> {
        let w = self.mpc.warm_start_state();
        let controls: Vec<Vec<f64>> = w.controls.iter().map(|u| u.to_vec()).collect();
        let ys: Vec<Vec<f64>> = w.multipliers.iter().map(|y| y.to_vec()).collect();
        let e = |e: numpy::FromVecError| PyValueError::new_err(e.to_string());
        Ok((
            w.valid,
            w.time,
            w.dt,
            w.rho,
            PyArray2::from_vec2(py, &controls).map_err(e)?,
            PyArray2::from_vec2(py, &ys).map_err(e)?,
        ))
    }

    /// Replaces the warm start (`l2c_set_warm_start`); returns its status.
    fn set_warm_start(
        &mut self,
        valid: u32,
        time: f64,
        dt: f64,
        rho: f64,
        controls: PyReadonlyArray2<'_, f64>,
        multipliers: PyReadonlyArray2<'_, f64>,
    ) -> PyResult<u32> {
        let (c, y) = (controls.as_array(), multipliers.as_array());
        if c.dim() != (L2C_HORIZON, 2) || y.dim() != (L2C_TIME_POINTS, L2C_MPC_ROWS) {
            return Err(PyValueError::new_err(format!(
                "warm start: controls ({L2C_HORIZON}, 2), multipliers ({L2C_TIME_POINTS}, {L2C_MPC_ROWS})"
            )));
        }
        let mut w = WarmStartState {
            valid,
            reserved: 0,
            time,
            dt,
            rho,
            controls: [[0.0; 2]; L2C_HORIZON],
            multipliers: [[0.0; L2C_MPC_ROWS]; L2C_TIME_POINTS],
        };
        for (k, u) in w.controls.iter_mut().enumerate() {
            *u = [c[(k, 0)], c[(k, 1)]];
        }
        for (k, row) in w.multipliers.iter_mut().enumerate() {
            for (j, v) in row.iter_mut().enumerate() {
                *v = y[(k, j)];
            }
        }
        Ok(self.mpc.set_warm_start_state(&w) as u32)
    }
}

// ---------------------------------------------------------------------------
// The module.

/// Sizes of the C ABI's public structs [bytes], for a caller that drives
/// the shared library (`l2c_init_versioned` checks them).
#[pyfunction]
fn abi_sizes(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    use core::mem::size_of;
    let d = PyDict::new(py);
    d.set_item("workspace", size_of::<lab2car::ffi::WorkspaceStorage>())?;
    d.set_item("params", size_of::<Params>())?;
    d.set_item("input", size_of::<lab2car::ffi::PlanInput>())?;
    d.set_item("output", size_of::<Output>())?;
    d.set_item("maneuver", size_of::<Maneuver>())?;
    d.set_item("baseline", size_of::<Baseline>())?;
    d.set_item("obstacle", size_of::<Obstacle>())?;
    d.set_item("warm_start", size_of::<WarmStartState>())?;
    Ok(d)
}

/// The extension module `lab2car._native`.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<NativePlanner>()?;
    m.add_class::<NativeBaseline>()?;
    m.add_function(wrap_pyfunction!(statuses, m)?)?;
    m.add_function(wrap_pyfunction!(default_params, m)?)?;
    m.add_function(wrap_pyfunction!(resolve_params, m)?)?;
    m.add_function(wrap_pyfunction!(fit_baseline_native, m)?)?;
    m.add_function(wrap_pyfunction!(abi_sizes, m)?)?;
    m.add("VERSION", lab2car::VERSION)?;
    m.add("ABI_VERSION", L2C_ABI_VERSION)?;
    m.add("HORIZON", L2C_HORIZON)?;
    m.add("TIME_POINTS", L2C_TIME_POINTS)?;
    m.add("MAX_WAYPOINTS", L2C_MAX_WAYPOINTS)?;
    m.add("MAX_OBSTACLES", L2C_MAX_OBSTACLES)?;
    m.add("MAX_HULL_POINTS", L2C_MAX_HULL_POINTS)?;
    m.add("MAX_TUBE_KNOTS", L2C_MAX_TUBE_KNOTS)?;
    m.add("MPC_ROWS", L2C_MPC_ROWS)?;
    m.add("MAX_ABS_COORDINATE", L2C_MAX_ABS_COORDINATE)?;
    m.add("MAX_ABS_TIME", lab2car::config::L2C_MAX_ABS_TIME)?;
    let configs = PyDict::new(m.py());
    for c in [
        Configuration::Baseline,
        Configuration::Tracking,
        Configuration::Map,
        Configuration::StayBehind,
        Configuration::StayAhead,
        Configuration::StayAheadNoTracking,
    ] {
        configs.set_item(format!("{c:?}"), c as u32)?;
    }
    m.add("CONFIGURATIONS", configs)?;
    Ok(())
}
