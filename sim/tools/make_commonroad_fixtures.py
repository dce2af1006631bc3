#!/usr/bin/env python3
"""Builds the CommonRoad (2020a XML) fixtures of sim/tests/commonroad.rs.

The scenarios are constructed programmatically with `commonroad-io` and
written with its CommonRoadFileWriter, so the files are what the reference
implementation of the format produces. Every number the Rust tests check
is a closed-form function of the constants below; the tests repeat those
constants (keep the two in step when changing one).

Regenerate (CI does not run this; the XML is checked in):

    python3 -m venv /tmp/crvenv && /tmp/crvenv/bin/pip install commonroad-io
    /tmp/crvenv/bin/python sim/tools/make_commonroad_fixtures.py

Fixtures (sim/tests/data/commonroad/):

* straight_lead_brake.xml: a straight two-lane road along +x (y in [0, 7],
  the ego's lane y in [0, 3.5] split into lanelets 1 -> 2 at x = 100), a
  lead car braking, a 274 (MAX_SPEED) sign on lanelet 1, a rectangle goal;
  time step 0.2 s (twice SIM_DT).
* curved_parked_oncoming.xml: a left-hand quarter circle (radius 100 m) with
  an opposite-direction lane inside it, a parked car (static obstacle) in
  the ego's lane, an oncoming car, a pedestrian (circle); no speed sign; a
  circle goal; time step 0.1 s.
* merge_chain.xml: a ramp (20) -> taper (21) that merges into the main road
  and has two successors, an exit (30, listed first) and the main lane (12,
  the goal lanelet); a truck on the main road; a MAX_SPEED sign on the
  taper and a lower one on the exit; time step 0.05 s.

Every file is checked against the 2020a XSD that ships with commonroad-io
(which, e.g., wants every obstacle's initial time step to be 0; obstacles
appearing later are tested with hand-written XML in the Rust tests).
"""

import math
import os

import numpy as np
import shapely

from commonroad.common.common_scenario import ScenarioID
from commonroad.common.file_writer import CommonRoadFileWriter
from commonroad.common.util import AngleInterval, FileFormat, Interval
from commonroad.common.writer.file_writer_interface import OverwriteExistingFile
from commonroad.geometry.obstacle_shapes.circle_obstacle_shape import CircleObstacleShape
from commonroad.geometry.obstacle_shapes.rect_obstacle_shape import RectObstacleShape
from commonroad.geometry.occupancy.circle_occupancy import CircleOccupancy
from commonroad.geometry.occupancy.polygon_occupancy import PolygonOccupancy
from commonroad.geometry.occupancy.rect_occupancy import RectOccupancy
from commonroad.planning.goal import GoalRegion
from commonroad.planning.planning_problem import PlanningProblem, PlanningProblemSet
from commonroad.prediction.prediction import TrajectoryPrediction
from commonroad.scenario.lanelet import Lanelet, LaneletType
from commonroad.scenario.obstacle import DynamicObstacle, ObstacleType, StaticObstacle
from commonroad.scenario.scenario import Scenario
from commonroad.scenario.state import CustomState, InitialState
from commonroad.scenario.traffic_sign import (
    TrafficSign,
    TrafficSignElement,
    TrafficSignIDGermany,
)
from commonroad.scenario.trajectory import Trajectory

HERE = os.path.dirname(os.path.abspath(__file__))
OUT = os.path.join(HERE, "..", "tests", "data", "commonroad")
# Enough digits that the written values equal the constructed ones to 1e-9.
PRECISION = 10

LANE_W = 3.5


def lanelet(lid, left, right, pred=(), succ=(), signs=(), **kw):
    left = np.array(left, dtype=float)
    right = np.array(right, dtype=float)
    return Lanelet(
        left,
        0.5 * (left + right),
        right,
        lid,
        predecessor=list(pred),
        successor=list(succ),
        lanelet_type={LaneletType.URBAN},
        traffic_signs=set(signs),
        **kw,
    )


def line(p0, p1, n):
    return [[p0[0] + (p1[0] - p0[0]) * k / (n - 1), p0[1] + (p1[1] - p0[1]) * k / (n - 1)] for k in range(n)]


def trajectory_obstacle(oid, otype, shape, states, t0):
    """states: list of (x, y, yaw, v) at consecutive time steps from t0."""
    x, y, yaw, v = states[0]
    init = InitialState(
        position=np.array([x, y]),
        orientation=yaw,
        velocity=v,
        acceleration=0.0,
        yaw_rate=0.0,
        slip_angle=0.0,
        time_step=t0,
    )
    trace = [
        CustomState(position=np.array([x, y]), orientation=yaw, velocity=v, time_step=t0 + k)
        for k, (x, y, yaw, v) in enumerate(states)
        if k > 0
    ]
    traj = Trajectory(t0 + 1, trace)
    return DynamicObstacle(oid, otype, shape, init, TrajectoryPrediction(traj, shape))


def planning_problem(x, y, yaw, v, goal_state, lanelets_of_goal=None):
    init = InitialState(
        position=np.array([x, y]),
        orientation=yaw,
        velocity=v,
        acceleration=0.0,
        yaw_rate=0.0,
        slip_angle=0.0,
        time_step=0,
    )
    return PlanningProblem(1000, init, GoalRegion([goal_state], lanelets_of_goal))


def write(scenario, problem, name):
    path = os.path.join(OUT, name)
    CommonRoadFileWriter(
        scenario,
        PlanningProblemSet([problem]),
        author="lab2car",
        affiliation="lab2car",
        source="sim/tools/make_commonroad_fixtures.py",
        tags=set(),
        decimal_precision=PRECISION,
        file_format=FileFormat.XML,
    ).write_to_file(path, OverwriteExistingFile.ALWAYS)
    with open(path, "rb") as f:
        if not CommonRoadFileWriter.check_validity_of_commonroad_file(f.read(), FileFormat.XML):
            raise SystemExit(f"{path} does not validate against the 2020a XSD")
    print("wrote", os.path.relpath(path))


# --- straight_lead_brake -------------------------------------------------
# Lead car: starts at x = LEAD_X0 in the ego lane at LEAD_V0, cruises until
# LEAD_BRAKE_T, then brakes at LEAD_DECEL to a stop; state k at k * DT.
S_DT = 0.2
LEAD_X0, LEAD_V0, LEAD_BRAKE_T, LEAD_DECEL, LEAD_STEPS = 50.0, 15.0, 2.0, 4.0, 60


def lead_state(t):
    if t <= LEAD_BRAKE_T:
        return LEAD_X0 + LEAD_V0 * t, LEAD_V0
    tb = min(t - LEAD_BRAKE_T, LEAD_V0 / LEAD_DECEL)
    return LEAD_X0 + LEAD_V0 * LEAD_BRAKE_T + LEAD_V0 * tb - 0.5 * LEAD_DECEL * tb * tb, LEAD_V0 - LEAD_DECEL * tb


def straight_lead_brake():
    sc = Scenario(S_DT, ScenarioID(country_id="ZAM", map_name="StraightLeadBrake", map_id=1))
    n = 11  # points per 100 m bound
    sign = TrafficSign(
        500, [TrafficSignElement(TrafficSignIDGermany.MAX_SPEED, ["22.22"])], {1}, np.array([1.0, -1.0])
    )
    net = sc.lanelet_network
    net.add_lanelet(lanelet(1, line((0, LANE_W), (100, LANE_W), n), line((0, 0), (100, 0), n), succ=[2], signs=[500],
                            adjacent_left=3, adjacent_left_same_direction=True))
    net.add_lanelet(lanelet(2, line((100, LANE_W), (200, LANE_W), n), line((100, 0), (200, 0), n), pred=[1],
                            adjacent_left=4, adjacent_left_same_direction=True))
    net.add_lanelet(lanelet(3, line((0, 2 * LANE_W), (100, 2 * LANE_W), n), line((0, LANE_W), (100, LANE_W), n),
                            succ=[4], adjacent_right=1, adjacent_right_same_direction=True))
    net.add_lanelet(lanelet(4, line((100, 2 * LANE_W), (200, 2 * LANE_W), n), line((100, LANE_W), (200, LANE_W), n),
                            pred=[3], adjacent_right=2, adjacent_right_same_direction=True))
    net.add_traffic_sign(sign, {1})
    states = []
    for k in range(LEAD_STEPS + 1):
        x, v = lead_state(k * S_DT)
        states.append((x, 0.5 * LANE_W, 0.0, v))
    sc.add_objects(trajectory_obstacle(100, ObstacleType.CAR, RectObstacleShape(width=1.8, length=4.5), states, 0))
    goal = CustomState(
        position=RectOccupancy(rect_center=shapely.Point(180.0, 0.5 * LANE_W), width=3.5, length=10.0, orientation=0.0),
        orientation=AngleInterval(-0.2, 0.2),
        time_step=Interval(0, 300),
    )
    write(sc, planning_problem(20.0, 0.5 * LANE_W, 0.0, 15.0, goal), "straight_lead_brake.xml")


# --- curved_parked_oncoming ----------------------------------------------
# Left-hand arc about (0, R): the point at angle phi and radius r is
# (r sin phi, R - r cos phi), heading phi. Ego lane centre r = R.
C_DT = 0.1
R = 100.0
ARC_DEG = 90
PARKED_PHI = 0.6
ONC_PHI0, ONC_V, ONC_STEPS = 1.5, 10.0, 140
PED_STEPS, PED_X0, PED_Y0, PED_VY = 30, 30.0, 12.0, 1.2


def arc_pt(r, phi):
    return [r * math.sin(phi), R - r * math.cos(phi)]


def curved_parked_oncoming():
    sc = Scenario(C_DT, ScenarioID(country_id="ZAM", map_name="CurvedParkedOncoming", map_id=1))
    phis = [math.radians(d) for d in range(ARC_DEG + 1)]
    ego_left = [arc_pt(R - 0.5 * LANE_W, p) for p in phis]
    ego_right = [arc_pt(R + 0.5 * LANE_W, p) for p in phis]
    opp_left = [arc_pt(R - 0.5 * LANE_W, p) for p in reversed(phis)]
    opp_right = [arc_pt(R - 1.5 * LANE_W, p) for p in reversed(phis)]
    net = sc.lanelet_network
    net.add_lanelet(lanelet(1, ego_left, ego_right, adjacent_left=2, adjacent_left_same_direction=False))
    net.add_lanelet(lanelet(2, opp_left, opp_right, adjacent_left=1, adjacent_left_same_direction=False))
    px, py = arc_pt(R, PARKED_PHI)
    parked = StaticObstacle(
        200,
        ObstacleType.PARKED_VEHICLE,
        RectObstacleShape(width=1.9, length=4.6),
        InitialState(position=np.array([px, py]), orientation=PARKED_PHI, velocity=0.0, acceleration=0.0,
                     yaw_rate=0.0, slip_angle=0.0, time_step=0),
    )
    sc.add_objects(parked)
    rc = R - LANE_W
    states = []
    for k in range(ONC_STEPS + 1):
        phi = ONC_PHI0 - ONC_V * k * C_DT / rc
        x, y = arc_pt(rc, phi)
        yaw = phi + math.pi
        if yaw > math.pi:
            yaw -= 2 * math.pi
        states.append((x, y, yaw, ONC_V))
    sc.add_objects(trajectory_obstacle(201, ObstacleType.CAR, RectObstacleShape(width=1.8, length=4.4), states, 0))
    ped = [(PED_X0, PED_Y0 + PED_VY * k * C_DT, 0.5 * math.pi, PED_VY) for k in range(PED_STEPS + 1)]
    sc.add_objects(trajectory_obstacle(202, ObstacleType.PEDESTRIAN, CircleObstacleShape(radius=0.35), ped, 0))
    gx, gy = arc_pt(R, 1.4)
    goal = CustomState(
        position=CircleOccupancy(radius=2.0, circle_center=shapely.Point(gx, gy)),
        orientation=AngleInterval(1.3, 1.5),
        time_step=Interval(0, 300),
    )
    ex, ey = arc_pt(R, 0.05)
    write(sc, planning_problem(ex, ey, 0.05, 8.0, goal), "curved_parked_oncoming.xml")


# --- merge_chain -----------------------------------------------------------
M_DT = 0.05
TRUCK_STEPS, TRUCK_X0, TRUCK_V = 200, 5.0, 20.0


def merge_chain():
    sc = Scenario(M_DT, ScenarioID(country_id="DEU", map_name="MergeChain", map_id=1))
    n = 7
    net = sc.lanelet_network
    # Main road y in [0, 3.5]: 10 (x 0..60) -> 11 (60..120) -> 12 (120..180).
    net.add_lanelet(lanelet(10, line((0, LANE_W), (60, LANE_W), n), line((0, 0), (60, 0), n), succ=[11]))
    net.add_lanelet(lanelet(11, line((60, LANE_W), (120, LANE_W), n), line((60, 0), (120, 0), n), pred=[10], succ=[12]))
    net.add_lanelet(lanelet(12, line((120, LANE_W), (180, LANE_W), n), line((120, 0), (180, 0), n), pred=[11, 21]))
    # Ramp 20 from below, taper 21 beside 11 shifting into the main lane.
    net.add_lanelet(lanelet(20, line((0, -10.25), (60, 0), n), line((0, -13.75), (60, -LANE_W), n), succ=[21]))
    net.add_lanelet(lanelet(21, line((60, 0), (120, LANE_W), n), line((60, -LANE_W), (120, 0), n), pred=[20],
                            succ=[30, 12], signs=[600]))
    # Exit 30 leaves downwards from the taper's end.
    net.add_lanelet(lanelet(30, line((120, LANE_W), (180, -6.5), n), line((120, 0), (180, -10), n), pred=[21],
                            signs=[601]))
    net.add_traffic_sign(TrafficSign(600, [TrafficSignElement(TrafficSignIDGermany.MAX_SPEED, ["16.67"])], {21},
                                     np.array([60.0, -4.0])), {21})
    net.add_traffic_sign(TrafficSign(601, [TrafficSignElement(TrafficSignIDGermany.MAX_SPEED, ["8.33"])], {30},
                                     np.array([120.0, -1.0])), {30})
    states = [(TRUCK_X0 + TRUCK_V * k * M_DT, 0.5 * LANE_W, 0.0, TRUCK_V) for k in range(TRUCK_STEPS + 1)]
    sc.add_objects(trajectory_obstacle(300, ObstacleType.TRUCK, RectObstacleShape(width=2.5, length=12.0), states, 0))
    # A lanelet goal: commonroad-io keeps the lanelet's polygon as the
    # position and writes the lanelet reference.
    goal_poly = PolygonOccupancy(shapely.Polygon([(120, 0), (180, 0), (180, LANE_W), (120, LANE_W)]))
    goal = CustomState(position=goal_poly, time_step=Interval(0, 400))
    # The ego's centre on the ramp's centreline at x = 10.
    ex = 10.0
    ey = -12.0 + 10.25 * ex / 60.0
    yaw = math.atan2(10.25, 60.0)
    write(sc, planning_problem(ex, ey, yaw, 12.0, goal, {0: [12]}), "merge_chain.xml")


if __name__ == "__main__":
    os.makedirs(OUT, exist_ok=True)
    straight_lead_brake()
    curved_parked_oncoming()
    merge_chain()
