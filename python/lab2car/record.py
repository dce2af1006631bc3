"""Record and replay of one planning cycle in the simulator's format.

The format is ``lab2car-sim record``'s (``sim/src/record.rs``): UTF-8 lines
``key value...``, every float as the 16 hex digits of its IEEE-754 bits
(exact, -0.0 included), integers in decimal, the map's cells run-length
encoded; the first line is ``lab2car-cycle 1``, the last ``expect STATUS
DIGEST``. A record holds a cycle's complete input: parameters, ego, speed
limit, time, sketch, obstacle predictions, map and the MPC's warm start.
Replaying it on a fresh planner reproduces the output bit for bit, which
the digest confirms. Records written here replay in ``lab2car-sim replay``
and the other way round.

The format names the parameters below; the others (``stop_at_path_end``,
``qp_solver``, ``ipm_max_iterations``, ``ipm_tolerance``) take their defaults
on reading, and a record is written only for a planner that has them.
"""

from __future__ import annotations

import struct
from dataclasses import dataclass, field
from typing import Any, Dict, List, Optional, Tuple

import numpy as np

from . import (
    HORIZON,
    MAX_HULL_POINTS,
    MAX_OBSTACLES,
    MPC_ROWS,
    TIME_POINTS,
    DrivableMap,
    EgoState,
    Obstacle,
    Plan,
    Planner,
    WarmStart,
    default_params,
)

__all__ = ["CycleRecord", "read_record", "write_record", "parse_record", "format_record", "replay"]

# The f64 parameters in the file's order (group, name).
_REALS: List[Tuple[str, str]] = [
    ("vehicle", n) for n in ("front_length", "rear_length", "width", "wheelbase")
] + [
    ("baseline", n) for n in ("dist_max", "c_reg", "extension_behind", "merge_distance")
] + [
    ("maneuver", n)
    for n in (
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
    )
] + [
    ("weights", n)
    for n in (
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
    )
] + [
    ("mpc", n)
    for n in (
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
    )
]

# The u32 parameters in the file's order.
_WORDS: List[Tuple[str, str]] = [
    ("baseline", "projection_samples_per_unit"),
    ("baseline", "projection_iterations"),
    ("maneuver", "configuration"),
    ("maneuver", "tube_qp_max_iterations"),
    ("mpc", "sqp_max_iterations"),
    ("mpc", "admm_max_iterations"),
    ("mpc", "rk4_substeps"),
    ("mpc", "fixed_iterations"),
]

# Parameters the format does not carry: a record is exact only with their defaults.
_UNRECORDED: List[Tuple[str, str]] = [
    ("baseline", "stop_at_path_end"),
    ("mpc", "qp_solver"),
    ("mpc", "ipm_max_iterations"),
    ("mpc", "ipm_tolerance"),
]


def _group(params: Dict[str, Any], group: str) -> Dict[str, Any]:
    return params["mpc"]["weights"] if group == "weights" else params[group]


def _hx(v: float) -> str:
    return struct.pack(">d", float(v)).hex()


def _real(token: str) -> float:
    if len(token) != 16:
        raise ValueError(f"bad hex float {token!r}")
    return struct.unpack(">d", bytes.fromhex(token))[0]


@dataclass
class CycleRecord:
    """One cycle's complete input, and the status and digest recorded with it."""

    #: The parameters (nested dict, as :func:`lab2car.default_params`).
    params: Dict[str, Any]
    #: The ego state.
    ego: EgoState
    #: Speed limit [m/s].
    speed_limit: float
    #: Time of the ego state [s].
    time: float
    #: The sketch: (n, 3) x [m], y [m], t [s] (t is 0 for a path).
    sketch: np.ndarray
    #: True when the sketch's t are timestamps.
    timed: bool
    #: Obstacle predictions (hulls on the grid k * dt).
    obstacles: List[Obstacle]
    #: The drivable raster, or None.
    drivable_map: Optional[DrivableMap]
    #: The warm start the cycle ran with.
    warm: WarmStart
    #: The status code recorded.
    expected_status: int = 0
    #: The output digest recorded (:attr:`lab2car.Plan.digest`).
    expected_digest: int = 0
    #: The raw class codes of the obstacles (kept exact).
    obstacle_classes: List[int] = field(default_factory=list)

    def sketch_input(self) -> np.ndarray:
        """The sketch as :meth:`lab2car.Planner.plan` reads it: (n, 3) when timed, else (n, 2)."""
        return self.sketch if self.timed else self.sketch[:, :2]


def parse_record(text: str) -> CycleRecord:
    """Parses the text of a record (``ValueError`` naming what is wrong)."""
    lines = iter(text.splitlines())

    def line(key: str) -> List[str]:
        try:
            parts = next(lines).split()
        except StopIteration:
            raise ValueError(f"missing line {key!r}") from None
        if not parts or parts[0] != key:
            raise ValueError(f"expected {key!r}, found {parts[:1]!r}")
        return parts[1:]

    if next(lines, None) != "lab2car-cycle 1":
        raise ValueError("not a lab2car-cycle 1 record")
    params = default_params()
    reals = line("params_real")
    if len(reals) != len(_REALS):
        raise ValueError(f"params_real: {len(reals)} values, expected {len(_REALS)}")
    for (g, n), t in zip(_REALS, reals):
        _group(params, g)[n] = _real(t)
    words = line("params_word")
    if len(words) != len(_WORDS):
        raise ValueError(f"params_word: {len(words)} values, expected {len(_WORDS)}")
    for (g, n), t in zip(_WORDS, words):
        _group(params, g)[n] = int(t)
    e = [_real(t) for t in line("ego")]
    ego = EgoState(*e)
    speed_limit = _real(line("speed_limit")[0])
    time = _real(line("time")[0])
    timed_s, count_s = line("sketch")
    timed, count = timed_s == "1", int(count_s)
    sketch = np.array([[_real(t) for t in line("wp")] for _ in range(count)], dtype=np.float64).reshape(count, 3)
    n_obs = int(line("obstacles")[0])
    if n_obs > MAX_OBSTACLES:
        raise ValueError("obstacles: more than MAX_OBSTACLES")
    obstacles: List[Obstacle] = []
    classes: List[int] = []
    for _ in range(n_obs):
        oid, ocls = line("obstacle")
        hulls: List[Optional[np.ndarray]] = []
        for _k in range(TIME_POINTS):
            h = line("hull")
            count_h = int(h[0])
            if count_h > MAX_HULL_POINTS:
                raise ValueError("hull: more than MAX_HULL_POINTS")
            flat = [_real(tok) for tok in h[1 : 1 + 2 * count_h]]
            hulls.append(np.array(flat, dtype=np.float64).reshape(count_h, 2))
        obstacles.append(Obstacle(int(oid), hulls, int(ocls)))
        classes.append(int(ocls))
    m = line("map")
    drivable_map = None
    if m != ["none"]:
        width, height = int(m[0]), int(m[1])
        res, ox, oy = (_real(t) for t in m[2:5])
        values, runs = [], []
        for run in line("cells"):
            value, length = run.split(":")
            values.append(int(value))
            runs.append(int(length))
        cells = np.repeat(np.array(values, dtype=np.uint8), np.array(runs, dtype=np.int64))
        if cells.size != width * height:
            raise ValueError("cells: not width x height")
        drivable_map = DrivableMap(cells.reshape(height, width), res, ox, oy)
    w = line("warm")
    controls = np.array([_real(t) for t in line("warm_u")], dtype=np.float64).reshape(HORIZON, 2)
    multipliers = np.array([_real(t) for t in line("warm_y")], dtype=np.float64).reshape(TIME_POINTS, MPC_ROWS)
    warm = WarmStart(int(w[0]), _real(w[1]), _real(w[2]), _real(w[3]), controls, multipliers)
    status, digest = line("expect")
    return CycleRecord(
        params=params,
        ego=ego,
        speed_limit=speed_limit,
        time=time,
        sketch=sketch,
        timed=timed,
        obstacles=obstacles,
        drivable_map=drivable_map,
        warm=warm,
        expected_status=int(status),
        expected_digest=int(digest, 16),
        obstacle_classes=classes,
    )


def read_record(path: str) -> CycleRecord:
    """Reads a record file."""
    with open(path, encoding="utf-8") as f:
        return parse_record(f.read())


def format_record(rec: CycleRecord) -> str:
    """The text of a record (the simulator's ``write_record``)."""
    defaults = default_params()
    for g, n in _UNRECORDED:
        if _group(rec.params, g)[n] != _group(defaults, g)[n]:
            raise ValueError(f"the record format has no field for {g}.{n} (non-default)")
    out = ["lab2car-cycle 1"]
    out.append("params_real " + " ".join(_hx(_group(rec.params, g)[n]) for g, n in _REALS))
    out.append("params_word " + " ".join(str(int(_group(rec.params, g)[n])) for g, n in _WORDS))
    e = rec.ego
    out.append("ego " + " ".join(_hx(v) for v in (e.x, e.y, e.heading, e.v, e.a, e.steer)))
    out.append(f"speed_limit {_hx(rec.speed_limit)}")
    out.append(f"time {_hx(rec.time)}")
    sk = np.asarray(rec.sketch, dtype=np.float64)
    if sk.shape[1] == 2:
        sk = np.column_stack([sk, np.zeros(len(sk))])
    out.append(f"sketch {int(rec.timed)} {len(sk)}")
    out.extend("wp " + " ".join(_hx(v) for v in row) for row in sk)
    out.append(f"obstacles {len(rec.obstacles)}")
    from . import OBSTACLE_CLASSES

    for o in rec.obstacles:
        cls = OBSTACLE_CLASSES[o.cls] if isinstance(o.cls, str) else int(o.cls)
        out.append(f"obstacle {o.id} {cls}")
        for k in range(TIME_POINTS):
            h = o.hulls[k] if k < len(o.hulls) else None
            h = np.zeros((0, 2)) if h is None else np.asarray(h, dtype=np.float64).reshape(-1, 2)
            pts = " ".join(f"{_hx(p[0])} {_hx(p[1])}" for p in h)
            out.append(f"hull {len(h)} {pts}")
    if rec.drivable_map is None:
        out.append("map none")
    else:
        m = rec.drivable_map
        cells = np.ascontiguousarray(m.cells, dtype=np.uint8)
        rows, cols = cells.shape
        out.append(f"map {cols} {rows} {_hx(m.resolution)} {_hx(m.origin_x)} {_hx(m.origin_y)}")
        flat = cells.ravel()
        edges = np.flatnonzero(np.diff(flat)) + 1
        starts = np.concatenate([[0], edges])
        ends = np.concatenate([edges, [flat.size]])
        out.append("cells " + " ".join(f"{flat[a]}:{b - a}" for a, b in zip(starts, ends)))
    wm = rec.warm
    out.append(f"warm {int(wm.valid)} {_hx(wm.time)} {_hx(wm.dt)} {_hx(wm.rho)}")
    out.append("warm_u " + " ".join(_hx(v) for v in np.asarray(wm.controls).ravel()))
    out.append("warm_y " + " ".join(_hx(v) for v in np.asarray(wm.multipliers).ravel()))
    out.append(f"expect {rec.expected_status} {rec.expected_digest:016x}")
    return "\n".join(out) + "\n"


def write_record(rec: CycleRecord, path: str) -> None:
    """Writes a record file."""
    with open(path, "w", encoding="utf-8") as f:
        f.write(format_record(rec))


def record_cycle(
    planner: Planner,
    ego: EgoState,
    sketch: Any,
    obstacles: List[Obstacle],
    drivable_map: Optional[DrivableMap],
    speed_limit: float,
    time: float,
) -> Tuple[Plan, CycleRecord]:
    """Runs one cycle on ``planner`` and returns the plan with the record of its input.

    The warm start is read before the cycle (:meth:`Planner.get_warm_start`)."""
    warm = planner.get_warm_start()
    plan = planner.plan(ego, sketch, obstacles, drivable_map, speed_limit, time)
    sk = np.asarray(sketch, dtype=np.float64)
    timed = sk.shape[1] == 3
    if not timed:
        sk = np.column_stack([sk, np.zeros(len(sk))])
    rec = CycleRecord(
        params=planner.params,
        ego=ego,
        speed_limit=speed_limit,
        time=time,
        sketch=sk,
        timed=timed,
        obstacles=list(obstacles),
        drivable_map=drivable_map,
        warm=warm,
        expected_status=plan.status.code,
        expected_digest=plan.digest,
    )
    return plan, rec


def replay(rec: CycleRecord) -> Tuple[Plan, bool]:
    """Replays a record on a fresh planner with the recorded parameters and
    warm start; returns the plan and whether its status and digest equal the
    recording's. An error status is raised as its exception."""
    planner = Planner(rec.params)
    planner.set_warm_start(rec.warm)
    plan = planner.plan(
        rec.ego, rec.sketch_input(), rec.obstacles, rec.drivable_map, rec.speed_limit, rec.time
    )
    same = plan.status.code == rec.expected_status and plan.digest == rec.expected_digest
    return plan, same
