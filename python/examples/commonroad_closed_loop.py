"""A small closed loop on a real CommonRoad recording.

A constant-velocity "experimental planner" sketches the ego's lane ahead
(timed waypoints every 0.5 s along the lanelet centreline); lab2car turns
each sketch into a plan; the ego follows the plan exactly for 0.1 s (10 Hz
replanning); the recorded traffic moves as in the file. Printed: the
status of every cycle, distance and speed, the smallest gap to another
road user and the plan time.

    python python/examples/commonroad_closed_loop.py [FILE.xml] [--seconds 8]
"""

from __future__ import annotations

import argparse
import collections
import math
import pathlib
import sys
import time as clock

import numpy as np
from shapely.geometry import Polygon

import lab2car
from lab2car import commonroad as cr

DEFAULT_FILE = (
    pathlib.Path(__file__).resolve().parents[3]
    / "shared/scenarios/commonroad-real/DEU_AachenBrand-1_431955_T-2030.cr.xml"
)
CYCLE = 0.1  # replanning period [s]


def sketch_ahead(route: np.ndarray, ego: lab2car.EgoState, speed: float) -> np.ndarray:
    """Timed waypoints (x, y, t) every 0.5 s at ``speed`` [m/s] along ``route`` from the ego.

    """
    seg = np.hypot(*np.diff(route, axis=0).T)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    # Densified to 0.5 m (the simulator's route spacing), so that the
    # nearest point is the ego's projection within 0.25 m.
    dense = np.arange(0.0, s[-1], 0.5)
    route = np.column_stack([np.interp(dense, s, route[:, 0]), np.interp(dense, s, route[:, 1])])
    s = dense
    s0 = s[int(np.argmin(np.hypot(route[:, 0] - ego.x, route[:, 1] - ego.y)))]
    t = 0.5 * np.arange(1, 17)
    q = np.minimum(s0 + speed * t, s[-1])
    return np.column_stack([np.interp(q, s, route[:, 0]), np.interp(q, s, route[:, 1]), t])


def ego_box(e: lab2car.EgoState, v: dict) -> Polygon:
    c, s = math.cos(e.heading), math.sin(e.heading)
    h = 0.5 * v["width"]
    pts = [(d, l) for d, l in ((v["front_length"], -h), (v["front_length"], h), (-v["rear_length"], h), (-v["rear_length"], -h))]
    return Polygon([(e.x + d * c - l * s, e.y + d * s + l * c) for d, l in pts])


def run(path: pathlib.Path, seconds: float) -> dict:
    scenario, problem = cr.load(str(path))
    planner = lab2car.Planner(configuration="StayAhead")
    params = planner.params
    ego = cr.ego_state(problem, params)
    initial_speed = ego.v
    # One raster for the run: the lanelets within what the ego can cover
    # over the run and a plan's horizon (8 s), with 30 m around.
    reach = max(initial_speed, cr.speed_limit(scenario, ego)) * (seconds + 8.0) + 30.0
    # The road goes on past the end of the recorded map (as in the simulator).
    extension = cr.route_extension(scenario, ego, reach)
    road = cr.drivable_raster(scenario, (ego.x, ego.y), reach, extra=[extension] if extension is not None else [])
    route = cr.route_centreline(scenario, ego, extension=reach)
    statuses, causes, gaps, plan_ms = collections.Counter(), collections.Counter(), [], []
    start = (ego.x, ego.y)
    distance = 0.0
    plan = None
    for i in range(int(round(seconds / CYCLE))):
        t = i * CYCLE
        inputs = cr.cycle_inputs(scenario, problem, t, ego, params, drivable_map=road)
        # The recorded ego may drive faster than a sign-less map's default
        # limit: as in the simulator, the limit is at least its initial speed.
        limit = max(inputs.speed_limit, initial_speed)
        speed = min(limit, max(ego.v, 2.0))
        sketch = sketch_ahead(route, ego, speed)
        if i == 0:
            print(f"cycle 0: {len(inputs.obstacles)} obstacles, raster {inputs.drivable_map.cells.shape}")
        tic = clock.perf_counter()
        try:
            plan = planner.plan(ego, sketch, inputs.obstacles, inputs.drivable_map, limit, t)
            statuses[plan.status.name] += 1
            causes.update(int(c) for c in plan.deviation.cause if c)
        except lab2car.Lab2CarError as err:
            # An AV stack keeps following its previous plan (there is always
            # one here: the first cycle succeeds on this file).
            statuses[err.status.name] += 1
            if plan is None:
                raise
        plan_ms.append(1e3 * (clock.perf_counter() - tic))
        # Follow the plan for one cycle (linear between its points at t).
        tr = plan.trajectory
        k = min(int((t + CYCLE - tr.t[0]) / plan.dt), len(tr.t) - 2)
        f = (t + CYCLE - tr.t[k]) / plan.dt
        nxt = {c: (1 - f) * getattr(tr, c)[k] + f * getattr(tr, c)[k + 1] for c in ("x", "y", "v", "a", "steer")}
        yaw = tr.yaw[k] + f * math.remainder(tr.yaw[k + 1] - tr.yaw[k], 2 * math.pi)
        distance += math.hypot(nxt["x"] - ego.x, nxt["y"] - ego.y)
        ego = lab2car.EgoState(nxt["x"], nxt["y"], yaw, max(nxt["v"], 0.0), nxt["a"], nxt["steer"])
        box = ego_box(ego, params["vehicle"])
        now = cr.predictions(scenario, problem, t + CYCLE, ego, 0.2, 16)
        gaps += [box.distance(Polygon(o.hulls[0])) for o in now if o.hulls[0] is not None]
    return {
        "file": path.name,
        "cycles": sum(statuses.values()),
        "statuses": dict(statuses),
        "deviation_causes": dict(causes),
        "distance_m": round(distance, 2),
        "mean_speed_mps": round(distance / seconds, 2),
        "min_gap_m": round(min(gaps), 2) if gaps else None,
        "collisions": sum(g == 0.0 for g in gaps),
        "plan_ms_median": round(float(np.median(plan_ms)), 2),
        "start": tuple(round(c, 2) for c in start),
    }


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("file", nargs="?", default=str(DEFAULT_FILE))
    ap.add_argument("--seconds", type=float, default=8.0)
    a = ap.parse_args()
    result = run(pathlib.Path(a.file), a.seconds)
    for k, v in result.items():
        print(f"{k:>16}: {v}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
