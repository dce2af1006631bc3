"""CommonRoad scenarios (``commonroad-io``) as the inputs of one lab2car cycle.

From a ``commonroad-io`` scenario and planning problem this module builds
what :meth:`lab2car.Planner.plan` reads, the way the simulator does
(``sim/src/commonroad.rs``, ``sim/src/closed_loop.rs``):

* **ego**: the planning problem's initial state is the vehicle's centre;
  lab2car's ego is referenced at the rear axle, ``centre = rear axle +
  (front_length - rear_length) / 2`` along the heading (the vehicle of the
  planner's parameters).
* **predictions**: every dynamic obstacle present at the cycle's time, its
  states interpolated linearly between the file's time steps (heading along
  the shorter arc) at ``time + k dt`` (k = 0..HORIZON, dt the maneuver's);
  the hull at each step is the footprint's four corners (a rectangle's
  length x width; a circle as the square of its diameter; a polygon as its
  axis-aligned bounding box), absent after the obstacle's last state. The
  :data:`lab2car.MAX_OBSTACLES` closest to the ego are kept (ties by id).
  Class: pedestrian -> Pedestrian, bicycle / motorcycle -> Cyclist, other
  dynamic obstacles -> Vehicle; static obstacles -> StaticObject (a parked
  vehicle -> Vehicle), present over the whole horizon.
* **drivable raster**: the lanelets around the ego at :data:`RESOLUTION`
  (0.2 m), a square of ``2 * radius`` centred on the ego clipped to the
  lanelets' extent plus :data:`MAP_MARGIN`: a cell is drivable when its
  centre lies inside the quadrilateral between two consecutive points of a
  lanelet's left and right bounds (bounds of different point counts
  resampled to a common count by arc-length fraction), points within 1e-6 m
  of a quadrilateral's edge counting as inside, so adjacent lanes leave no
  seam.
* **speed limit**: the first ``MAX_SPEED`` traffic sign referenced by the
  ego's lanelet, else :data:`DEFAULT_SPEED_LIMIT` (13.89 m/s).

Units: m, s, rad, m/s, map frame of the scenario.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, List, Optional, Sequence, Tuple

import numpy as np

from . import MAX_OBSTACLES, TIME_POINTS, DrivableMap, EgoState, Obstacle, default_params

__all__ = [
    "RESOLUTION",
    "MAP_MARGIN",
    "DEFAULT_SPEED_LIMIT",
    "CycleInputs",
    "load",
    "ego_state",
    "predictions",
    "drivable_raster",
    "speed_limit",
    "route_centreline",
    "route_extension",
    "cycle_inputs",
]

#: Raster cell edge [m] (the simulator's).
RESOLUTION = 0.2
#: Margin of the raster around the lanelets [m].
MAP_MARGIN = 5.0
#: Speed limit without a sign [m/s] (50 km/h).
DEFAULT_SPEED_LIMIT = 13.89
#: Tolerance of the raster's inside test [m].
EDGE_EPS = 1e-6


@dataclass
class CycleInputs:
    """What one cycle at ``time`` reads (see :meth:`lab2car.Planner.plan`)."""

    #: The ego (rear axle).
    ego: EgoState
    #: Obstacle predictions on the grid time + k dt.
    obstacles: List[Obstacle]
    #: The drivable raster around the ego.
    drivable_map: DrivableMap
    #: Speed limit [m/s].
    speed_limit: float
    #: Scenario time of the cycle [s] (0 at the planning problem's initial time step).
    time: float


def load(path: str) -> Tuple[Any, Any]:
    """``(scenario, planning_problem)`` of a CommonRoad file (the first planning problem)."""
    from commonroad.common.file_reader import CommonRoadFileReader

    scenario, problems = CommonRoadFileReader(str(path)).open()
    problem = next(iter(problems.planning_problem_dict.values()))
    return scenario, problem


def _vehicle(params: Optional[dict]) -> dict:
    return (params or default_params())["vehicle"]


def ego_state(problem: Any, params: Optional[dict] = None) -> EgoState:
    """The planning problem's initial state as lab2car's ego (rear axle)."""
    st = problem.initial_state
    v = _vehicle(params)
    yaw = float(st.orientation)
    to_axle = 0.5 * (v["front_length"] - v["rear_length"])
    x, y = float(st.position[0]), float(st.position[1])
    speed = float(getattr(st, "velocity", 0.0) or 0.0)
    accel = float(getattr(st, "acceleration", 0.0) or 0.0)
    return EgoState(x - to_axle * math.cos(yaw), y - to_axle * math.sin(yaw), yaw, max(speed, 0.0), accel, 0.0)


def _wrap(a: float) -> float:
    return math.atan2(math.sin(a), math.cos(a))


def _footprint(shape: Any) -> Tuple[float, float, Tuple[float, float]]:
    """(length, width, centre offset) of a shape, as the simulator reads it."""
    name = type(shape).__name__
    if name == "Rectangle":
        c = getattr(shape, "center", np.zeros(2))
        return float(shape.length), float(shape.width), (float(c[0]), float(c[1]))
    if name == "Circle":
        c = getattr(shape, "center", np.zeros(2))
        return 2.0 * float(shape.radius), 2.0 * float(shape.radius), (float(c[0]), float(c[1]))
    if name == "Polygon":
        v = np.asarray(shape.vertices, dtype=np.float64)
        lo, hi = v.min(axis=0), v.max(axis=0)
        c = 0.5 * (lo + hi)
        return float(hi[0] - lo[0]), float(hi[1] - lo[1]), (float(c[0]), float(c[1]))
    raise ValueError(f"unsupported obstacle shape {name}")


def _corners(x: float, y: float, yaw: float, length: float, width: float) -> np.ndarray:
    """The footprint's corners (front right, front left, rear left, rear right)."""
    s, c = math.sin(yaw), math.cos(yaw)
    h, d = 0.5 * width, 0.5 * length
    at = lambda a, l: [x + a * c - l * s, y + a * s + l * c]  # noqa: E731
    return np.array([at(d, -h), at(d, h), at(-d, h), at(-d, -h)])


def _states(obstacle: Any) -> List[Tuple[int, float, float, float]]:
    """(time step, x, y, yaw) of an obstacle's initial state and trajectory."""
    out = []
    states = [obstacle.initial_state]
    pred = getattr(obstacle, "prediction", None)
    if pred is not None and hasattr(pred, "trajectory"):
        states += list(pred.trajectory.state_list)
    for st in states:
        ts = st.time_step
        ts = getattr(ts, "start", ts)
        pos = st.position
        p = pos.center if hasattr(pos, "center") else pos
        raw: Any = getattr(st, "orientation", 0.0)
        # An interval's midpoint, as the simulator reads it.
        yaw = 0.5 * (float(raw.start) + float(raw.end)) if hasattr(raw, "end") else float(raw)
        out.append((int(ts), float(p[0]), float(p[1]), _wrap(yaw)))
    out.sort()
    return out


def _class_of(obstacle: Any, static: bool) -> str:
    t = obstacle.obstacle_type.name.lower()
    if static:
        return "Vehicle" if t == "parked_vehicle" else "StaticObject"
    if t == "pedestrian":
        return "Pedestrian"
    if t in ("bicycle", "motorcycle"):
        return "Cyclist"
    return "Vehicle"


def _pose_at(track: List[Tuple[int, float, float, float]], step: float) -> Optional[Tuple[float, float, float]]:
    """The pose at a fractional time step (linear, heading along the shorter arc); None outside the track."""
    if not track or step < track[0][0] - 1e-9 or step > track[-1][0] + 1e-9:
        return None
    steps = [t[0] for t in track]
    i = int(np.searchsorted(steps, step, side="right")) - 1
    i = min(max(i, 0), len(track) - 1)
    if i == len(track) - 1:
        return track[i][1:]
    (t0, x0, y0, a0), (t1, x1, y1, a1) = track[i], track[i + 1]
    f = min(max((step - t0) / (t1 - t0), 0.0), 1.0) if t1 > t0 else 0.0
    return x0 + f * (x1 - x0), y0 + f * (y1 - y0), a0 + f * _wrap(a1 - a0)


def predictions(
    scenario: Any,
    problem: Any,
    time: float,
    ego: EgoState,
    dt: float = 0.2,
    max_obstacles: int = MAX_OBSTACLES,
) -> List[Obstacle]:
    """Obstacle predictions at scenario time ``time`` [s] on the grid time + k dt [s].

    ``time`` is counted from the planning problem's initial time step; the
    file's states are interpolated between its steps (``scenario.dt``).
    """
    t0 = int(problem.initial_state.time_step)
    step_of = lambda t: t0 + t / float(scenario.dt)  # noqa: E731
    found = []
    for static, obstacles in ((False, scenario.dynamic_obstacles), (True, scenario.static_obstacles)):
        for o in obstacles:
            length, width, (cx, cy) = _footprint(o.obstacle_shape)
            track = _states(o)
            poses: List[Optional[Tuple[float, float, float]]]
            if static:
                x, y, yaw = track[0][1:]
                poses = [(x, y, yaw)] * TIME_POINTS
            else:
                poses = [_pose_at(track, step_of(time + k * dt)) for k in range(TIME_POINTS)]
            if poses[0] is None:
                continue
            hulls: List[Optional[np.ndarray]] = []
            for p in poses:
                if p is None:
                    hulls.append(None)
                    continue
                x, y, yaw = p
                s, c = math.sin(yaw), math.cos(yaw)
                x, y = x + cx * c - cy * s, y + cx * s + cy * c
                hulls.append(_corners(x, y, yaw, length, width))
            d = math.hypot(poses[0][0] - ego.x, poses[0][1] - ego.y)
            found.append((d, int(o.obstacle_id), Obstacle(int(o.obstacle_id), hulls, _class_of(o, static))))
    found.sort(key=lambda f: (f[0], f[1]))
    return [f[2] for f in found[:max_obstacles]]


def _resample(pts: np.ndarray, m: int) -> np.ndarray:
    """``m`` points at equal arc-length fractions of a polyline."""
    seg = np.hypot(*np.diff(pts, axis=0).T)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    if s[-1] <= 0.0:
        return np.repeat(pts[:1], m, axis=0)
    q = s[-1] * np.arange(m) / (m - 1)
    return np.column_stack([np.interp(q, s, pts[:, 0]), np.interp(q, s, pts[:, 1])])


def _bounds(lanelet: Any) -> Tuple[np.ndarray, np.ndarray]:
    left = np.asarray(lanelet.left_vertices, dtype=np.float64)
    right = np.asarray(lanelet.right_vertices, dtype=np.float64)
    if len(left) != len(right):
        m = max(len(left), len(right))
        left, right = _resample(left, m), _resample(right, m)
    return left, right


def _in_quads(q: np.ndarray, px: np.ndarray, py: np.ndarray) -> np.ndarray:
    """Inside quadrilateral ``q`` (4, 2), even-odd rule, or within EDGE_EPS of an edge."""
    inside = np.zeros(px.shape, dtype=bool)
    near = np.zeros(px.shape, dtype=bool)
    for i in range(4):
        a, b = q[i], q[(i + 1) % 4]
        crosses = (a[1] > py) != (b[1] > py)
        with np.errstate(divide="ignore", invalid="ignore"):
            x = a[0] + (py - a[1]) / (b[1] - a[1]) * (b[0] - a[0])
        inside ^= crosses & (px < x)
        d = b - a
        l2 = d @ d
        f = np.clip(((px - a[0]) * d[0] + (py - a[1]) * d[1]) / l2, 0.0, 1.0) if l2 > 0 else 0.0
        near |= np.hypot(px - a[0] - f * d[0], py - a[1] - f * d[1]) <= EDGE_EPS
    return inside | near


def drivable_raster(
    scenario: Any,
    centre: Tuple[float, float],
    radius: float = 100.0,
    resolution: float = RESOLUTION,
    extra: Sequence[np.ndarray] = (),
) -> DrivableMap:
    """The lanelets within a square of ``2 radius`` [m] around ``centre`` as a drivable raster.

    ``extra``: further drivable quadrilaterals (4, 2) [m], e.g. the
    :func:`route_extension` past the end of the recorded map."""
    lanelets = [_bounds(l) for l in scenario.lanelet_network.lanelets]
    for q in extra:
        q = np.asarray(q, dtype=np.float64)
        lanelets.append((q[:2], q[[3, 2]]))
    pts = np.concatenate([np.concatenate([l, r]) for l, r in lanelets])
    lo = np.maximum(pts.min(axis=0) - MAP_MARGIN, np.asarray(centre) - radius)
    hi = np.minimum(pts.max(axis=0) + MAP_MARGIN, np.asarray(centre) + radius)
    w = max(1, int(math.ceil((hi[0] - lo[0]) / resolution)))
    h = max(1, int(math.ceil((hi[1] - lo[1]) / resolution)))
    cells = np.zeros((h, w), dtype=np.uint8)
    for left, right in lanelets:
        for i in range(1, len(left)):
            q = np.array([left[i - 1], left[i], right[i], right[i - 1]])
            (x0, y0), (x1, y1) = q.min(axis=0), q.max(axis=0)
            i0 = max(0, math.ceil((x0 - EDGE_EPS - lo[0]) / resolution - 0.5))
            i1 = min(w - 1, math.floor((x1 + EDGE_EPS - lo[0]) / resolution - 0.5))
            j0 = max(0, math.ceil((y0 - EDGE_EPS - lo[1]) / resolution - 0.5))
            j1 = min(h - 1, math.floor((y1 + EDGE_EPS - lo[1]) / resolution - 0.5))
            if i1 < i0 or j1 < j0:
                continue
            px = lo[0] + (np.arange(i0, i1 + 1) + 0.5) * resolution
            py = lo[1] + (np.arange(j0, j1 + 1) + 0.5) * resolution
            gx, gy = np.meshgrid(px, py)
            cells[j0 : j1 + 1, i0 : i1 + 1] |= _in_quads(q, gx, gy).astype(np.uint8)
    return DrivableMap(cells, resolution, float(lo[0]), float(lo[1]))


def _lanelet_at(scenario: Any, x: float, y: float, yaw: float) -> Optional[Any]:
    net = scenario.lanelet_network
    ids = net.find_lanelet_by_position([np.array([x, y])])[0]
    best, best_err = None, math.inf
    for lid in ids:
        l = net.find_lanelet_by_id(lid)
        c = np.asarray(l.center_vertices)
        k = int(np.argmin(np.hypot(c[:, 0] - x, c[:, 1] - y)))
        k2 = min(k + 1, len(c) - 1)
        k1 = k2 - 1
        err = abs(_wrap(math.atan2(c[k2, 1] - c[k1, 1], c[k2, 0] - c[k1, 0]) - yaw))
        if err < best_err:
            best, best_err = l, err
    return best


def speed_limit(scenario: Any, ego: EgoState) -> float:
    """The first MAX_SPEED sign of the ego's lanelet [m/s], else DEFAULT_SPEED_LIMIT."""
    lane = _lanelet_at(scenario, ego.x, ego.y, ego.heading)
    if lane is not None:
        for sid in sorted(getattr(lane, "traffic_signs", ()) or ()):
            sign = scenario.lanelet_network.find_traffic_sign_by_id(sid)
            for el in getattr(sign, "traffic_sign_elements", ()):
                if el.traffic_sign_element_id.name == "MAX_SPEED" and el.additional_values:
                    return float(el.additional_values[0])
    return DEFAULT_SPEED_LIMIT


def _route_lanelets(scenario: Any, ego: EgoState, max_lanelets: int) -> List[Any]:
    lane = _lanelet_at(scenario, ego.x, ego.y, ego.heading)
    net = scenario.lanelet_network
    chain: List[Any] = []
    seen: set = set()
    while lane is not None and lane.lanelet_id not in seen and len(seen) < max_lanelets:
        seen.add(lane.lanelet_id)
        chain.append(lane)
        lane = net.find_lanelet_by_id(lane.successor[0]) if lane.successor else None
    return chain


def route_centreline(
    scenario: Any, ego: EgoState, max_lanelets: int = 64, extension: float = 0.0
) -> np.ndarray:
    """The centreline (m, 2) [m] of the ego's lanelet and its first successors,
    continued straight along its last segment by ``extension`` [m] (a point
    every 5 m). Empty when the ego is on no lanelet."""
    pts: List[np.ndarray] = []
    for lane in _route_lanelets(scenario, ego, max_lanelets):
        c = np.asarray(lane.center_vertices, dtype=np.float64)
        pts.append(c if not pts else c[1:])
    if not pts:
        return np.zeros((0, 2))
    line = np.concatenate(pts)
    if extension > 0.0 and len(line) >= 2:
        d = line[-1] - line[-2]
        d = d / np.hypot(*d)
        steps = np.arange(1, int(math.ceil(extension / 5.0)) + 1) * (extension / math.ceil(extension / 5.0))
        line = np.concatenate([line, line[-1] + np.outer(steps, d)])
    return line


def route_extension(scenario: Any, ego: EgoState, length: float, max_lanelets: int = 64) -> Optional[np.ndarray]:
    """The drivable quadrilateral (4, 2) [m] continuing the route's last
    lanelet straight for ``length`` [m], as wide as the lanelet's end (the
    road goes on past the end of the recorded map, as in the simulator):
    left end, left end ahead, right end ahead, right end. None without a route."""
    chain = _route_lanelets(scenario, ego, max_lanelets)
    if not chain:
        return None
    left, right = _bounds(chain[-1])
    c = 0.5 * (left + right)
    d = c[-1] - c[-2]
    d = d / np.hypot(*d) * length
    return np.array([left[-1], left[-1] + d, right[-1] + d, right[-1]])


def cycle_inputs(
    scenario: Any,
    problem: Any,
    time: float = 0.0,
    ego: Optional[EgoState] = None,
    params: Optional[dict] = None,
    radius: float = 100.0,
    drivable_map: Optional[DrivableMap] = None,
) -> CycleInputs:
    """The inputs of the cycle at scenario time ``time`` [s]: the ego (the
    planning problem's initial state unless given), the predictions on the
    maneuver's time grid, the drivable raster within ``radius`` [m] of the
    ego (unless ``drivable_map`` is given: a closed loop rasterises once, as
    the simulator does) and the speed limit."""
    p = params or default_params()
    ego = ego or ego_state(problem, p)
    return CycleInputs(
        ego=ego,
        obstacles=predictions(scenario, problem, time, ego, p["maneuver"]["dt"]),
        drivable_map=drivable_map or drivable_raster(scenario, (ego.x, ego.y), radius),
        speed_limit=speed_limit(scenario, ego),
        time=time,
    )
