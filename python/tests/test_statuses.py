"""Every status of the library raised as its Python exception on the matching bad input."""

from __future__ import annotations

import numpy as np
import pytest

import lab2car
from lab2car import EgoState, Obstacle, Planner

EGO = EgoState(x=0.0, y=0.0, heading=0.0, v=10.0)
PATH = np.column_stack([np.linspace(0.0, 60.0, 13), np.zeros(13)])

# Statuses the package cannot produce, and why: it passes no pointers, its
# planners are initialised on construction, it calls no header-versioned
# init, it has no l2c_solve_mpc, and the least-squares fit is regularised
# (c_reg >= 1e-8) so that it is never singular.
UNREACHABLE = {
    "ErrNullPointer": "the package passes no pointers",
    "ErrNotInitialised": "a Planner is initialised when it is made",
    "ErrAbiMismatch": "the package is built with the library; no header is involved",
    "ErrStaleManeuver": "the package has no l2c_solve_mpc",
    "ErrNumerical": "the regularised fit is never singular (c_reg >= L2C_MIN_C_REG)",
}


def planner():
    return Planner()


def obstacle(cls=0, points=4):
    square = np.array([[20.0, -1.0], [24.0, -1.0], [24.0, 1.0], [20.0, 1.0], [22.0, 1.5]])[:points]
    if points > 5:
        square = np.array([[20.0 + np.cos(a), np.sin(a)] for a in np.linspace(0, 6, points)])
    return Obstacle(id=1, hulls=[square] * lab2car.TIME_POINTS, cls=cls)


CASES = {
    "ErrInvalidParams": lambda: Planner({"vehicle": {"width": -1.0}}),
    "ErrNonFinite": lambda: planner().plan(EgoState(np.nan, 0.0, 0.0, 10.0), PATH),
    "ErrEmptySketch": lambda: planner().plan(EGO, np.zeros((0, 2))),
    "ErrTooManyWaypoints": lambda: planner().plan(
        EGO, np.column_stack([np.linspace(0, 60, lab2car.MAX_WAYPOINTS + 1), np.zeros(lab2car.MAX_WAYPOINTS + 1)])
    ),
    "ErrUnsortedTimestamps": lambda: planner().plan(
        EGO, np.array([[0.0, 0.0, 0.0], [10.0, 0.0, 2.0], [20.0, 0.0, 1.0]])
    ),
    "ErrInvalidBaseline": lambda: planner().project(1.0, 2.0),
    "ErrOutOfDomain": lambda: lab2car.fit_baseline(PATH).eval(1e4),
    "ErrInvalidArgument": lambda: planner().plan(EGO, PATH, [obstacle(cls=7)]),
    "ErrOutOfRange": lambda: planner().plan(EGO, PATH, speed_limit=500.0),
    "ErrSketchNotConnected": lambda: planner().plan(
        EGO, np.column_stack([np.linspace(-120.0, -60.0, 13), np.full(13, 30.0)])
    ),
    "ErrEgoAccel": lambda: planner().plan(EgoState(0.0, 0.0, 0.0, 10.0, a=30.0), PATH),
    "ErrEgoSteer": lambda: planner().plan(EgoState(0.0, 0.0, 0.0, 1.0, steer=1.4), PATH),
    "ErrEgoLateralAccel": lambda: planner().plan(EgoState(0.0, 0.0, 0.0, 30.0, steer=0.4), PATH),
}


@pytest.mark.parametrize("name", sorted(CASES))
def test_status_raised(name):
    with pytest.raises(getattr(lab2car, name)) as err:
        CASES[name]()
    status = err.value.status
    assert status.name == name
    assert str(err.value).startswith(status.c_name + ":")
    assert isinstance(err.value, lab2car.Lab2CarError)


def test_every_error_status_is_covered():
    errors = {s.name for s in lab2car.STATUSES.values() if s.is_error}
    assert errors == set(CASES) | set(UNREACHABLE)
    for name in UNREACHABLE:
        with pytest.raises(getattr(lab2car, name)):
            lab2car.raise_for_status(getattr(lab2car, name).status.code)


def test_capacities_beyond_the_arrays():
    with pytest.raises(lab2car.ErrInvalidArgument):
        planner().plan(EGO, PATH, [obstacle(points=lab2car.MAX_HULL_POINTS + 1)])
    with pytest.raises(lab2car.ErrInvalidArgument):
        planner().plan(EGO, PATH, [obstacle()] * (lab2car.MAX_OBSTACLES + 1))


def test_warm_start_checks():
    p = planner()
    p.plan(EGO, PATH)
    w = p.get_warm_start()
    assert w.valid == 1
    w.dt = 5.0
    with pytest.raises(lab2car.ErrOutOfRange):
        p.set_warm_start(w)
    w = p.get_warm_start()
    w.controls[0, 0] = np.inf
    with pytest.raises(lab2car.ErrNonFinite):
        p.set_warm_start(w)


def test_outcomes_that_are_not_errors_return_a_plan():
    # A stationary sketch is a stop, reported as the status, not raised.
    plan = planner().plan(EgoState(0.0, 0.0, 0.0, 0.0), np.array([[5.0, 0.0]]))
    assert plan.status.name == "StationarySketch"
    assert plan.outcome == "Stop"


def test_unknown_parameter_names():
    with pytest.raises(KeyError):
        Planner({"vehicle": {"wingspan": 1.0}})
    with pytest.raises(KeyError):
        Planner({"engine": {}})
    with pytest.raises(KeyError):
        Planner(configuration="Everything")
