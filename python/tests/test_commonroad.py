"""The CommonRoad adapter, and the closed-loop example on a real recording."""

from __future__ import annotations

import math
import os
import pathlib
import sys

import numpy as np
import pytest

pytest.importorskip("commonroad")

import lab2car  # noqa: E402
from lab2car import commonroad as cr  # noqa: E402

REAL = pathlib.Path(
    os.environ.get("L2C_REAL_SCENARIOS", pathlib.Path(__file__).resolve().parents[3] / "shared/scenarios/commonroad-real")
)
FILE = REAL / "DEU_AachenBrand-1_431955_T-2030.cr.xml"
needs_file = pytest.mark.skipif(not FILE.exists(), reason=f"{FILE} not found (set L2C_REAL_SCENARIOS)")


class _Lanelet:
    def __init__(self, left, right):
        self.left_vertices, self.right_vertices = np.array(left, float), np.array(right, float)


class _Network:
    def __init__(self, lanelets):
        self.lanelets = lanelets


class _Scenario:
    def __init__(self, lanelets):
        self.lanelet_network = _Network(lanelets)


def test_raster_matches_the_simulators_rule():
    # Two adjacent lanes sharing a bound: no seam between them; a cell centre
    # on an edge counts as inside; outside the lanes nothing is drivable.
    lanes = [
        _Lanelet([[0, 3.5], [20, 3.5]], [[0, 0], [20, 0]]),
        _Lanelet([[0, 0], [10, 0], [20, 0]], [[0, -3.5], [20, -3.5]]),  # 3 vs 2 points: resampled
    ]
    m = cr.drivable_raster(_Scenario(lanes), (10.0, 0.0), 50.0, resolution=0.5)
    assert (m.origin_x, m.origin_y) == (-5.0, -8.5)
    ys = m.origin_y + (np.arange(m.cells.shape[0]) + 0.5) * m.resolution
    column = m.cells[:, int((10.0 - m.origin_x) / m.resolution)]
    assert np.array_equal(column.astype(bool), (ys >= -3.5) & (ys <= 3.5))


@needs_file
def test_cycle_inputs_from_a_real_file():
    scenario, problem = cr.load(str(FILE))
    params = lab2car.default_params()
    inputs = cr.cycle_inputs(scenario, problem, 0.0, params=params)
    st = problem.initial_state
    v = params["vehicle"]
    # The rear axle, (front - rear) / 2 behind the recorded centre.
    back = math.hypot(inputs.ego.x - st.position[0], inputs.ego.y - st.position[1])
    assert abs(back - 0.5 * (v["front_length"] - v["rear_length"])) < 1e-9
    assert 0 < len(inputs.obstacles) <= lab2car.MAX_OBSTACLES
    first = inputs.obstacles[0]
    assert len(first.hulls) == lab2car.TIME_POINTS and first.hulls[0].shape == (4, 2)
    m = inputs.drivable_map
    i = int((inputs.ego.x - m.origin_x) / m.resolution)
    j = int((inputs.ego.y - m.origin_y) / m.resolution)
    assert m.cells[j, i] == 1  # the ego is on the road
    plan = lab2car.Planner().plan(
        inputs.ego,
        np.column_stack([cr.route_centreline(scenario, inputs.ego)[:, :2]]),
        inputs.obstacles,
        inputs.drivable_map,
        max(inputs.speed_limit, inputs.ego.v),
    )
    assert plan.trajectory.x.shape == (lab2car.TIME_POINTS,)


@needs_file
def test_closed_loop_example_runs(capsys):
    sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "examples"))
    import commonroad_closed_loop as example

    result = example.run(FILE, 4.0)
    print(result)
    assert result["cycles"] == 40
    assert result["statuses"].get("Ok", 0) >= 30
    assert result["collisions"] == 0
    assert result["distance_m"] > 50.0
