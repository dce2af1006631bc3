"""lab2car for Python: the Lab2Car trajectory wrapper over the Rust library.

An experimental planner hands a rough sketch (a path, or a trajectory with
timestamps); lab2car fits a baseline spline, builds a maneuver from the
obstacle predictions and the drivable raster, and solves a nonlinear MPC so
that the car gets a safe, comfortable, dynamically feasible trajectory.

Units are SI throughout: metres, seconds, radians (counter-clockwise from
+x), one map frame for everything; the ego is referenced at its rear axle.

Quick use::

    import numpy as np, lab2car
    planner = lab2car.Planner(configuration="StayAhead")
    ego = lab2car.EgoState(x=0.0, y=0.0, heading=0.0, v=10.0)
    sketch = np.column_stack([np.linspace(0, 60, 13), np.zeros(13)])
    plan = planner.plan(ego, sketch, speed_limit=15.0, time=0.0)
    print(plan.outcome.name, plan.trajectory.v[-1])

The library's statuses are raised as exceptions (``lab2car.ErrNonFinite``
and so on, all subclasses of :class:`Lab2CarError`, whose message starts
with the C name, e.g. ``L2C_ERR_NON_FINITE``); the non-error outcomes
(``L2C_STATIONARY_SKETCH``, ``L2C_CONSTRAINT_VIOLATED``, ``L2C_FALLBACK``)
return a plan whose :attr:`Plan.status` names them.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

from . import _native

__all__ = [
    "VERSION",
    "HORIZON",
    "TIME_POINTS",
    "MAX_WAYPOINTS",
    "MAX_OBSTACLES",
    "MAX_HULL_POINTS",
    "MAX_TUBE_KNOTS",
    "MPC_ROWS",
    "MAX_ABS_COORDINATE",
    "MAX_ABS_TIME",
    "CONFIGURATIONS",
    "OBSTACLE_CLASSES",
    "OUTCOMES",
    "Status",
    "STATUSES",
    "Lab2CarError",
    "EgoState",
    "Obstacle",
    "DrivableMap",
    "Trajectory",
    "Deviation",
    "SolveStats",
    "Plan",
    "Maneuver",
    "WarmStart",
    "Baseline",
    "Planner",
    "default_params",
    "validate_params",
    "fit_baseline",
    "raise_for_status",
]

#: Library version, ``major.minor.patch``.
VERSION: str = _native.VERSION
#: Steps of the MPC horizon (``L2C_HORIZON``); a plan has ``HORIZON + 1`` points.
HORIZON: int = _native.HORIZON
#: Points of a plan and of an obstacle prediction (``L2C_TIME_POINTS``).
TIME_POINTS: int = _native.TIME_POINTS
#: Most sketch waypoints (``L2C_MAX_WAYPOINTS``).
MAX_WAYPOINTS: int = _native.MAX_WAYPOINTS
#: Most obstacles per cycle (``L2C_MAX_OBSTACLES``).
MAX_OBSTACLES: int = _native.MAX_OBSTACLES
#: Most hull points per obstacle and time step (``L2C_MAX_HULL_POINTS``).
MAX_HULL_POINTS: int = _native.MAX_HULL_POINTS
#: Most tube knots along the baseline (``L2C_MAX_TUBE_KNOTS``).
MAX_TUBE_KNOTS: int = _native.MAX_TUBE_KNOTS
#: Constraint rows per time step of the MPC (``L2C_MPC_ROWS``): the warm start's multipliers.
MPC_ROWS: int = _native.MPC_ROWS
#: Largest coordinate magnitude accepted [m] (``L2C_MAX_ABS_COORDINATE``).
MAX_ABS_COORDINATE: float = _native.MAX_ABS_COORDINATE
#: Largest time magnitude accepted [s] (``L2C_MAX_ABS_TIME``).
MAX_ABS_TIME: float = _native.MAX_ABS_TIME
#: Maneuver configurations by name (supplement "Ablations"; each a superset of the one before).
CONFIGURATIONS: Dict[str, int] = dict(_native.CONFIGURATIONS)
#: Obstacle classes by name (``l2c_obstacle.class_``).
OBSTACLE_CLASSES: Dict[str, int] = {"Vehicle": 0, "Pedestrian": 1, "Cyclist": 2, "StaticObject": 3}
#: Solve outcomes by code (``L2C_OUTCOME_*``).
OUTCOMES: Dict[int, str] = {
    0: "Converged",
    1: "MaxIterations",
    2: "ConstraintViolated",
    3: "Fallback",
    4: "Stop",
}


@dataclass(frozen=True)
class Status:
    """One of the library's statuses (``l2c_status``)."""

    #: The numeric code (``L2C_OK`` = 0; errors from 100 up).
    code: int
    #: The Rust name, e.g. ``ErrNonFinite``.
    name: str
    #: The C name, e.g. ``L2C_ERR_NON_FINITE``.
    c_name: str
    #: The library's description (``l2c_status_str``).
    description: str

    @property
    def is_error(self) -> bool:
        """True for the error codes (100 and up): nothing was planned."""
        return self.code >= 100


#: Every status by code.
STATUSES: Dict[int, Status] = {
    code: Status(code, name, c_name, text) for code, name, c_name, text in _native.statuses()
}


class Lab2CarError(Exception):
    """A status of the library returned for an input (an error code, 100 and up).

    Each error status has its own subclass, named as in Rust
    (``ErrNonFinite``, ``ErrSketchNotConnected``, ...); the message starts
    with the C name.
    """

    #: The status raised (set on each subclass).
    status: Status

    def __init__(self, detail: str = "") -> None:
        text = f"{self.status.c_name}: {self.status.description}"
        super().__init__(f"{text} ({detail})" if detail else text)


_ERRORS: Dict[int, type] = {}
for _code, _st in STATUSES.items():
    if _st.is_error:
        _cls = type(_st.name, (Lab2CarError,), {"status": _st, "__doc__": _st.description})
        _cls.__module__ = __name__
        globals()[_st.name] = _cls
        __all__.append(_st.name)
        _ERRORS[_code] = _cls


def raise_for_status(code: int, detail: str = "") -> Status:
    """Raises the exception of an error status; returns the :class:`Status` otherwise."""
    if code in _ERRORS:
        raise _ERRORS[code](detail)
    return STATUSES[code]


def default_params() -> Dict[str, Dict[str, Any]]:
    """The default parameters as a nested dict (``l2c_params_default``).

    Groups ``vehicle``, ``baseline``, ``maneuver``, ``mpc`` (with ``mpc["weights"]``),
    fields named as in ``l2c_params``; SI units (see ``include/lab2car.h``).
    """
    return _native.default_params()


def validate_params(params: Optional[Mapping[str, Any]] = None) -> Dict[str, Dict[str, Any]]:
    """The defaults overridden by ``params`` (any subset of the nested dict),
    validated by the library; raises ``ErrInvalidParams`` when out of range,
    ``KeyError`` for an unknown name."""
    code, resolved = _native.resolve_params(_plain(params))
    raise_for_status(code, "params")
    return resolved


def _plain(params: Optional[Mapping[str, Any]]) -> Optional[dict]:
    """Nested mappings as plain dicts (what the native module reads)."""
    if params is None:
        return None
    return {k: _plain(v) if isinstance(v, Mapping) else v for k, v in params.items()}


# ---------------------------------------------------------------------------
# Inputs.


@dataclass
class EgoState:
    """The ego state at the planning instant (rear axle, map frame)."""

    #: Rear axle x [m].
    x: float
    #: Rear axle y [m].
    y: float
    #: Heading [rad], counter-clockwise from +x.
    heading: float
    #: Longitudinal speed [m/s], >= 0.
    v: float = 0.0
    #: Longitudinal acceleration [m/s^2].
    a: float = 0.0
    #: Steering angle [rad].
    steer: float = 0.0

    def as_array(self) -> np.ndarray:
        """``[x, y, heading, v, a, steer]`` as float64."""
        return np.array([self.x, self.y, self.heading, self.v, self.a, self.steer], dtype=np.float64)


@dataclass
class Obstacle:
    """One obstacle's prediction on the plan's time grid t_k = k dt (k = 0..HORIZON).

    ``hulls[k]`` is the convex hull at t_k: an (m, 2) array of map-frame
    points [m] in order around the hull (m <= MAX_HULL_POINTS), or an empty
    array / None when the obstacle is absent then; fewer than TIME_POINTS
    entries mean absent afterwards.
    """

    #: Caller's identifier, reported back in bound sources.
    id: int
    #: Hull per time step.
    hulls: Sequence[Optional[np.ndarray]]
    #: Class name (a key of OBSTACLE_CLASSES) or code.
    cls: Union[str, int] = "Vehicle"


@dataclass
class DrivableMap:
    """A drivable raster: ``cells[j, i]`` nonzero when cell (i, j) is drivable.

    Row 0 is at ``origin_y``; cell (i, j) covers x in origin_x + [i, i+1) *
    resolution and y in origin_y + [j, j+1) * resolution. Outside is not drivable.
    """

    #: (height, width) uint8 cells.
    cells: np.ndarray
    #: Cell edge [m].
    resolution: float
    #: Map-frame x of the lower-left corner of cell (0, 0) [m].
    origin_x: float
    #: Map-frame y of the lower-left corner of cell (0, 0) [m].
    origin_y: float


def _pack_obstacles(obstacles: Sequence[Obstacle]):
    """The dense arrays the native module reads: ids, classes, counts, points."""
    m = len(obstacles)
    ids = np.zeros(m, dtype=np.uint32)
    classes = np.zeros(m, dtype=np.uint32)
    counts = np.zeros((m, TIME_POINTS), dtype=np.uint32)
    points = np.zeros((m, TIME_POINTS, 2 * MAX_HULL_POINTS), dtype=np.float64)
    for i, o in enumerate(obstacles):
        ids[i] = o.id
        cls = OBSTACLE_CLASSES.get(o.cls, o.cls) if isinstance(o.cls, str) else o.cls
        if not isinstance(cls, (int, np.integer)) or not 0 <= int(cls) < 2**32:
            raise_for_status(109, f"obstacle {o.id}: class {o.cls!r}")
        classes[i] = int(cls)
        if len(o.hulls) > TIME_POINTS:
            raise ValueError(f"obstacle {o.id}: more than TIME_POINTS = {TIME_POINTS} hulls")
        for k, hull in enumerate(o.hulls):
            if hull is None:
                continue
            h = np.asarray(hull, dtype=np.float64).reshape(-1, 2)
            if len(h) > MAX_HULL_POINTS:
                # The library's answer to a count beyond its capacity.
                raise_for_status(109, f"obstacle {o.id}, step {k}: {len(h)} hull points")
            counts[i, k] = len(h)
            points[i, k, : 2 * len(h)] = h.ravel()
    return ids, classes, counts, points


def _map_args(drivable_map: Optional[DrivableMap]):
    if drivable_map is None:
        return None, 0.0, 0.0, 0.0
    cells = np.ascontiguousarray(drivable_map.cells, dtype=np.uint8)
    if cells.ndim != 2:
        raise ValueError("drivable_map.cells: a (height, width) array")
    return (
        cells,
        float(drivable_map.resolution),
        float(drivable_map.origin_x),
        float(drivable_map.origin_y),
    )


def _sketch_array(sketch: Any) -> Tuple[np.ndarray, bool]:
    """An (n, 2) path or (n, 3) timed sketch as float64; timed when 3 columns."""
    a = np.ascontiguousarray(sketch, dtype=np.float64)
    if a.ndim == 1 and a.size == 0:
        a = a.reshape(0, 2)
    if a.ndim != 2 or a.shape[1] not in (2, 3):
        raise ValueError("sketch: an (n, 2) array of x, y [m] or (n, 3) of x, y [m], t [s]")
    return a, a.shape[1] == 3


# ---------------------------------------------------------------------------
# Outputs.


@dataclass
class Trajectory:
    """The plan at t_k = time + k dt, k = 0..HORIZON (rear axle, map frame); arrays of TIME_POINTS."""

    #: Time [s].
    t: np.ndarray
    #: Rear axle x [m].
    x: np.ndarray
    #: Rear axle y [m].
    y: np.ndarray
    #: Heading [rad], in [-pi, pi].
    yaw: np.ndarray
    #: Speed [m/s].
    v: np.ndarray
    #: Longitudinal acceleration [m/s^2].
    a: np.ndarray
    #: Steering angle [rad].
    steer: np.ndarray
    #: Jerk held from t to t + dt [m/s^3] (0 at the last point).
    jerk: np.ndarray
    #: Steering rate held from t to t + dt [rad/s] (0 at the last point).
    steer_rate: np.ndarray
    #: Path curvature tan(steer) / wheelbase [1/m].
    curvature: np.ndarray
    #: Arc length along the baseline [m].
    s: np.ndarray
    #: Lateral offset from the baseline [m], > 0 left.
    n: np.ndarray

    def as_array(self) -> np.ndarray:
        """(TIME_POINTS, 12) columns t, x, y, yaw, v, a, steer, jerk, steer_rate, curvature, s, n."""
        return np.column_stack([getattr(self, f) for f in _TRAJECTORY_FIELDS])


_TRAJECTORY_FIELDS = ("t", "x", "y", "yaw", "v", "a", "steer", "jerk", "steer_rate", "curvature", "s", "n")


@dataclass
class Deviation:
    """How far each plan point departs from the sketch, and why (arrays of TIME_POINTS)."""

    #: n minus the sketch's lateral offset at the same arc length [m].
    lateral: np.ndarray
    #: s minus the tracking reference s_ref(t) [m]; NaN for a path sketch.
    longitudinal: np.ndarray
    #: v minus the speed reference [m/s]; NaN for a path sketch.
    speed: np.ndarray
    #: The constraint with the largest multiplier (``L2C_CAUSE_*``), 0 for none.
    cause: np.ndarray
    #: The bound's or tube's source (``L2C_SOURCE_*``; obstacle i is 100 + i).
    source: np.ndarray


@dataclass
class SolveStats:
    """Solve statistics of a plan."""

    #: SQP iterations.
    sqp_iterations: int
    #: QP iterations summed over the SQP (ADMM or interior point).
    qp_iterations: int
    #: Primal residual of the last QP.
    primal_residual: float
    #: Dual residual of the last QP.
    dual_residual: float
    #: Largest hard-constraint slack over the horizon [m for tubes and bounds].
    max_violation: float
    #: Sum of hard-constraint slacks.
    slack: float
    #: Cost J of the trajectory (without penalties).
    cost: float
    #: Cost plus constraint penalties.
    merit: float


@dataclass
class Plan:
    """The result of one cycle (``l2c_output``)."""

    #: The status of the cycle (Ok, StationarySketch, ConstraintViolated or Fallback).
    status: Status
    #: ``L2C_OUTCOME_*`` code (see OUTCOMES).
    outcome_code: int
    #: ``L2C_FALLBACK_*`` reason, 0 unless the outcome is a fallback.
    fallback_reason: int
    #: Time step [s].
    dt: float
    #: The trajectory.
    trajectory: Trajectory
    #: The deviation report.
    deviation: Deviation
    #: Solve statistics.
    stats: SolveStats
    #: FNV-1a digest of the output's exact contents (the simulator's record digest).
    digest: int
    #: The ``l2c_output`` bytes as the C ABI lays them out.
    raw: bytes = field(repr=False)

    @property
    def outcome(self) -> str:
        """The outcome's name: Converged, MaxIterations, ConstraintViolated, Fallback or Stop."""
        return OUTCOMES.get(self.outcome_code, str(self.outcome_code))


def _plan_of(d: dict) -> Plan:
    return Plan(
        status=STATUSES[d["status"]],
        outcome_code=d["outcome"],
        fallback_reason=d["fallback_reason"],
        dt=d["dt"],
        trajectory=Trajectory(**{f: d[f] for f in _TRAJECTORY_FIELDS}),
        deviation=Deviation(
            lateral=d["dev_lateral"],
            longitudinal=d["dev_longitudinal"],
            speed=d["dev_speed"],
            cause=d["dev_cause"],
            source=d["dev_source"],
        ),
        stats=SolveStats(**d["stats"]),
        digest=d["digest"],
        raw=d["raw"],
    )


@dataclass
class Maneuver:
    """The maneuver of a cycle (Sec. III): references, bounds and tubes in spline space."""

    #: Ok or StationarySketch.
    status: Status
    #: The configuration code (CONFIGURATIONS).
    configuration: int
    #: 1 when the longitudinal bounds follow the stay-ahead regime.
    stay_ahead: int
    #: Time step [s].
    dt: float
    #: The ego's arc length on the baseline [m].
    ego_s: float
    #: The ego's lateral offset [m].
    ego_n: float
    #: 1 when the sketch is timed (references exist).
    has_references: int
    #: Tracking reference s_ref(t_k) [m].
    s_ref: np.ndarray
    #: Speed reference [m/s].
    v_ref: np.ndarray
    #: Acceleration reference [m/s^2].
    a_ref: np.ndarray
    #: Lower bound on the rear bumper's s [m] (-inf: none).
    s_lower: np.ndarray
    #: Upper bound on the front bumper's s [m] (+inf: none).
    s_upper: np.ndarray
    #: Source of each lower bound (``L2C_SOURCE_*``).
    lower_source: np.ndarray
    #: Source of each upper bound.
    upper_source: np.ndarray
    #: Tube knot spacing [m] (knot j at arc length j * knot_spacing).
    knot_spacing: float
    #: Clearance of the soft tubes inside the hard ones [m].
    soft_clearance: float
    #: Hard tubes (TIME_POINTS, 2, knots): [:, 0] left, [:, 1] right (signed, < 0 right) [m].
    tubes: np.ndarray
    #: Extraction statistics.
    stats: Dict[str, int]


@dataclass
class WarmStart:
    """The state a planner carries between cycles (``l2c_warm_start``)."""

    #: 1 when the fields hold a plan, 0 for a cold start.
    valid: int
    #: Time of the plan's first point [s].
    time: float
    #: The plan's time step [s].
    dt: float
    #: ADMM penalty of the last QP.
    rho: float
    #: (HORIZON, 2) jerk [m/s^3] and steering rate [rad/s] per step.
    controls: np.ndarray
    #: (TIME_POINTS, MPC_ROWS) multipliers of the last QP.
    multipliers: np.ndarray

    @staticmethod
    def cold() -> "WarmStart":
        """No warm start: the next plan is a cold start."""
        return WarmStart(0, 0.0, 0.0, 0.0, np.zeros((HORIZON, 2)), np.zeros((TIME_POINTS, MPC_ROWS)))


class Baseline:
    """A fitted baseline (quartic cardinal B-spline through the sketch, Sec. III-A)."""

    def __init__(self, native: Any) -> None:
        self._b = native

    @property
    def valid(self) -> bool:
        """True when the baseline holds a successful fit."""
        return self._b.valid

    @property
    def length(self) -> float:
        """Arc length of the valid domain [m]."""
        return self._b.length

    def eval(self, s: float) -> Dict[str, float]:
        """The point at arc length ``s`` [m]: p, s, x, y [m], heading [rad], curvature [1/m].

        Raises ``ErrInvalidBaseline``, ``ErrNonFinite`` or ``ErrOutOfDomain``."""
        code, pt = self._b.eval(float(s))
        raise_for_status(code, f"s = {s}")
        return pt

    def project(self, x: float, y: float) -> Tuple[float, float]:
        """Spline-space (s, n) [m] of map point (x, y) [m] (supplement Alg. 1; n > 0 left).

        Raises ``ErrInvalidBaseline``, ``ErrNonFinite`` or ``ErrOutOfRange``."""
        code, s, n, _domain = self._b.project(float(x), float(y))
        raise_for_status(code, f"({x}, {y})")
        return s, n

    def to_cartesian(self, s: float, n: float) -> Tuple[float, float]:
        """Map point (x, y) [m] of spline-space (s, n) [m]."""
        code, x, y = self._b.to_cartesian(float(s), float(n))
        raise_for_status(code, f"(s, n) = ({s}, {n})")
        return x, y

    def sample(self, step: float = 0.5) -> np.ndarray:
        """(m, 4) array of s [m], x [m], y [m], heading [rad] every ``step`` [m]."""
        return self._b.sample(float(step))

    def report(self) -> Dict[str, float]:
        """The fit report (effective control point spacing, residual, ...)."""
        return self._b.report()


def fit_baseline(
    sketch: Any, params: Optional[Mapping[str, Any]] = None, ego_heading: Optional[float] = None
) -> Baseline:
    """The baseline fitted to a sketch alone (``l2c_fit_baseline``).

    ``sketch``: (n, 2) x, y [m] or (n, 3) x, y [m], t [s]; ``ego_heading``
    [rad] orients the extension behind the first waypoint. For the baseline
    a plan runs on (fitted from the ego), use :meth:`Planner.fit_baseline`.
    """
    a, timed = _sketch_array(sketch)
    code, native = _native.fit_baseline_native(a, timed, _plain(params), ego_heading)
    raise_for_status(code, "fit_baseline")
    return Baseline(native)


# ---------------------------------------------------------------------------
# The planner.


class Planner:
    """One lab2car planner instance: the parameters and one workspace.

    ``params``: overrides of :func:`default_params` (a nested dict, any
    subset); ``configuration``: a name of CONFIGURATIONS (or its code),
    overriding ``params["maneuver"]["configuration"]``. Raises
    ``ErrInvalidParams`` for parameters out of range. One planner is used
    by one thread at a time; planners never interact.
    """

    def __init__(
        self,
        params: Optional[Mapping[str, Any]] = None,
        configuration: Union[str, int, None] = None,
    ) -> None:
        p = _plain(params) or {}
        if configuration is not None:
            code = CONFIGURATIONS[configuration] if isinstance(configuration, str) else int(configuration)
            p.setdefault("maneuver", {})["configuration"] = code
        resolved = validate_params(p)
        self._native: Any = _native.NativePlanner(p)
        self._params = resolved

    @property
    def params(self) -> Dict[str, Dict[str, Any]]:
        """The planner's parameters (a copy)."""
        return self._native.params()

    def _args(self, ego, sketch, obstacles, drivable_map):
        e = ego.as_array() if isinstance(ego, EgoState) else np.ascontiguousarray(ego, dtype=np.float64)
        a, timed = _sketch_array(sketch)
        ids, classes, counts, points = _pack_obstacles(list(obstacles or ()))
        cells, res, ox, oy = _map_args(drivable_map)
        return e, a, timed, ids, classes, counts, points, cells, res, ox, oy

    def plan(
        self,
        ego: Union[EgoState, Sequence[float]],
        sketch: Any,
        obstacles: Sequence[Obstacle] = (),
        drivable_map: Optional[DrivableMap] = None,
        speed_limit: float = 13.89,
        time: float = 0.0,
    ) -> Plan:
        """One planning cycle (``l2c_plan``): fit, maneuver, MPC.

        ``ego``: :class:`EgoState` or [x, y, heading, v, a, steer];
        ``sketch``: (n, 2) path or (n, 3) timed sketch (t [s] relative to
        now); ``obstacles``: predictions on the grid k * dt; ``speed_limit``
        [m/s]; ``time`` [s]: the ego's time (plan points at time + k dt; the
        previous plan, shifted by the elapsed time, warm-starts this one).
        Raises the error statuses; returns the plan otherwise.
        """
        d = self._native.plan(*self._args(ego, sketch, obstacles, drivable_map), float(speed_limit), float(time))
        raise_for_status(d["status"], "plan")
        return _plan_of(d)

    def extract_maneuver(
        self,
        ego: Union[EgoState, Sequence[float]],
        sketch: Any,
        obstacles: Sequence[Obstacle] = (),
        drivable_map: Optional[DrivableMap] = None,
        speed_limit: float = 13.89,
    ) -> Maneuver:
        """Fits the baseline from the ego and extracts the maneuver (``l2c_extract_maneuver``)."""
        d = self._native.extract_maneuver(*self._args(ego, sketch, obstacles, drivable_map), float(speed_limit))
        st = raise_for_status(d["status"], "extract_maneuver")
        d = dict(d)
        d["status"] = st
        for k in ("ego_heading_error", "speed_limit", "tracking"):
            d.pop(k)
        return Maneuver(**d)

    def fit_baseline(self, sketch: Any, ego_heading: Optional[float] = None) -> Baseline:
        """The baseline of ``sketch`` alone with this planner's parameters (see :func:`fit_baseline`)."""
        return fit_baseline(sketch, self._native.params(), ego_heading)

    @property
    def baseline(self) -> Baseline:
        """A copy of the baseline of the last cycle (fitted from the ego)."""
        return Baseline(self._native.baseline())

    def project(self, x: float, y: float) -> Tuple[float, float]:
        """Spline-space (s, n) [m] of (x, y) [m] on the last cycle's baseline."""
        return self.baseline.project(x, y)

    def get_warm_start(self) -> WarmStart:
        """The warm start the next cycle will use (``l2c_get_warm_start``)."""
        return WarmStart(*self._native.get_warm_start())

    def set_warm_start(self, warm: WarmStart) -> None:
        """Replaces the warm start (``l2c_set_warm_start``); a :meth:`WarmStart.cold` one forces a cold start.

        Raises ``ErrNonFinite``, ``ErrOutOfRange`` or ``ErrInvalidArgument``."""
        code = self._native.set_warm_start(
            int(warm.valid),
            float(warm.time),
            float(warm.dt),
            float(warm.rho),
            np.ascontiguousarray(warm.controls, dtype=np.float64),
            np.ascontiguousarray(warm.multipliers, dtype=np.float64),
        )
        raise_for_status(code, "set_warm_start")
