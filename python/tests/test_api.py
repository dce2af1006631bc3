"""The package's API: plans, maneuvers, baselines, warm starts, records."""

from __future__ import annotations

import subprocess

import numpy as np

import lab2car
from lab2car import EgoState, Obstacle, Planner
from lab2car.record import read_record, record_cycle, replay, write_record

EGO = EgoState(x=0.0, y=0.0, heading=0.0, v=10.0)
PATH = np.column_stack([np.linspace(0.0, 80.0, 17), np.zeros(17)])


def lead_car(x0: float, v: float, dt: float = 0.2) -> Obstacle:
    hulls = []
    for k in range(lab2car.TIME_POINTS):
        x = x0 + v * k * dt
        hulls.append(np.array([[x, -0.9], [x + 4.5, -0.9], [x + 4.5, 0.9], [x, 0.9]]))
    return Obstacle(id=7, hulls=hulls, cls="Vehicle")


def test_plan_shapes_and_units():
    plan = Planner().plan(EGO, PATH, speed_limit=15.0, time=3.0)
    tr = plan.trajectory
    assert tr.x.shape == (lab2car.TIME_POINTS,)
    assert tr.as_array().shape == (lab2car.TIME_POINTS, 12)
    assert tr.t[0] == 3.0 and np.allclose(np.diff(tr.t), plan.dt)
    assert tr.x[0] == 0.0 and tr.v[0] == 10.0
    assert plan.status.name == "Ok" and plan.outcome in ("Converged", "MaxIterations")
    assert len(plan.raw) == lab2car._native.abi_sizes()["output"]


def test_stay_behind_a_slow_lead_car():
    params = {"maneuver": {"dt": 0.2}}
    planner = Planner(params, configuration="StayBehind")
    plan = planner.plan(EGO, PATH, [lead_car(25.0, 2.0)], speed_limit=15.0)
    m = planner.extract_maneuver(EGO, PATH, [lead_car(25.0, 2.0)], speed_limit=15.0)
    assert m.tubes.shape[:2] == (lab2car.TIME_POINTS, 2)
    assert np.isfinite(m.s_upper).any()
    # The front bumper stays behind the lead car's rear.
    front = plan.trajectory.x + planner.params["vehicle"]["front_length"]
    lead_rear = 25.0 + 2.0 * np.arange(lab2car.TIME_POINTS) * 0.2
    assert np.all(front <= lead_rear + 1e-3)


def test_drivable_map_and_baseline():
    cells = np.zeros((100, 600), dtype=np.uint8)
    cells[35:65, :] = 1  # a 6 m road along y = 0 at 0.2 m
    road = lab2car.DrivableMap(cells, 0.2, -20.0, -10.0)
    planner = Planner(configuration="Map")
    plan = planner.plan(EGO, PATH, drivable_map=road, speed_limit=15.0)
    assert np.all(np.abs(plan.trajectory.y) < 3.0)
    b = planner.baseline
    s, n = b.project(10.0, 0.5)
    assert abs(n - 0.5) < 1e-9
    x, y = b.to_cartesian(s, n)
    assert abs(x - 10.0) < 1e-6 and abs(y - 0.5) < 1e-6
    assert b.sample(1.0).shape[1] == 4
    fitted = lab2car.fit_baseline(PATH)
    assert fitted.valid and fitted.length > 70.0


def test_warm_start_carries_the_cycle():
    a, b = Planner(), Planner()
    a.plan(EGO, PATH, time=0.0)
    b.set_warm_start(a.get_warm_start())
    ego2 = EgoState(x=1.0, y=0.0, heading=0.0, v=10.0)
    pa = a.plan(ego2, PATH, time=0.1)
    pb = b.plan(ego2, PATH, time=0.1)
    assert pa.raw == pb.raw
    c = Planner()
    c.set_warm_start(lab2car.WarmStart.cold())
    assert c.get_warm_start().valid == 0


def test_python_records_replay_in_the_simulator(sim, tmp_path):
    planner = Planner(configuration="StayAhead")
    planner.plan(EGO, PATH, [lead_car(30.0, 5.0, 0.1)], time=0.0)
    ego2 = EgoState(x=1.0, y=0.0, heading=0.0, v=10.0)
    timed = np.column_stack([PATH, np.linspace(0.0, 8.0, len(PATH))])
    plan, rec = record_cycle(planner, ego2, timed, [lead_car(30.5, 5.0, 0.1)], None, 15.0, 0.1)
    path = tmp_path / "cycle.l2c"
    write_record(rec, str(path))
    again, same = replay(read_record(str(path)))
    assert same and again.raw == plan.raw
    r = subprocess.run([str(sim), "replay", str(path)], capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr
