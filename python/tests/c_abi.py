"""lab2car's C ABI through ctypes, written from ``include/lab2car.h`` alone.

The structs a cycle passes in are mirrored here field by field (the
library's ``l2c_init_versioned`` refuses a workspace when a mirrored size
differs from its own, so the mirrors are checked on every run); the output
is kept as the raw bytes of ``l2c_output``. This is the path a C or C++
stack takes: ``l2c_init`` -> ``l2c_set_warm_start`` -> ``l2c_plan``.
"""

from __future__ import annotations

import ctypes as C

import numpy as np

import lab2car

D, U32 = C.c_double, C.c_uint32


class Vehicle(C.Structure):
    _fields_ = [(n, D) for n in ("front_length", "rear_length", "width", "wheelbase")]


class BaselineParams(C.Structure):
    _fields_ = [(n, D) for n in ("dist_max", "c_reg", "extension_behind", "merge_distance")] + [
        (n, U32)
        for n in ("projection_samples_per_unit", "projection_iterations", "stop_at_path_end", "reserved")
    ]


class ManeuverParams(C.Structure):
    _fields_ = [("configuration", U32), ("tube_qp_max_iterations", U32)] + [
        (n, D)
        for n in (
            "dt", "lateral_threshold", "longitudinal_threshold", "min_tube_width", "longitudinal_margin",
            "tube_knot_spacing", "tube_smoothing", "soft_clearance", "ray_spacing", "hull_spacing",
        )
    ]


class Weights(C.Structure):
    _fields_ = [
        (n, D)
        for n in (
            "progress", "speed_ref", "accel_ref", "cruise", "speed_limit", "lateral", "heading", "accel",
            "jerk", "steer", "steer_rate", "lateral_accel", "terminal", "hard_slack", "soft_tube",
        )
    ]


class MpcParams(C.Structure):
    _fields_ = (
        [("weights", Weights)]
        + [
            (n, D)
            for n in (
                "jerk_min", "jerk_max", "steer_rate_max", "steer_max", "accel_min", "accel_max",
                "lateral_accel_max", "fallback_accel", "admm_tolerance", "sqp_tolerance",
                "violation_tolerance",
            )
        ]
        + [
            (n, U32)
            for n in (
                "sqp_max_iterations", "admm_max_iterations", "rk4_substeps", "fixed_iterations",
                "qp_solver", "ipm_max_iterations",
            )
        ]
        + [("ipm_tolerance", D)]
    )


class Params(C.Structure):
    _fields_ = [("vehicle", Vehicle), ("baseline", BaselineParams), ("maneuver", ManeuverParams), ("mpc", MpcParams)]


class Ego(C.Structure):
    _fields_ = [(n, D) for n in ("x", "y", "heading", "v", "a", "steer")]


class Waypoint(C.Structure):
    _fields_ = [("x", D), ("y", D), ("t", D)]


class Sketch(C.Structure):
    _fields_ = [("count", U32), ("has_timestamps", U32), ("points", Waypoint * lab2car.MAX_WAYPOINTS)]


class HullStep(C.Structure):
    _fields_ = [("count", U32), ("points", (D * 2) * lab2car.MAX_HULL_POINTS)]


class Obstacle(C.Structure):
    _fields_ = [("id", U32), ("class_", U32), ("steps", HullStep * lab2car.TIME_POINTS)]


class MapInput(C.Structure):
    _fields_ = [
        ("cells", C.POINTER(C.c_uint8)),
        ("cells_len", C.c_size_t),
        ("width", U32),
        ("height", U32),
        ("resolution", D),
        ("origin_x", D),
        ("origin_y", D),
    ]


class Input(C.Structure):
    _fields_ = [
        ("ego", Ego),
        ("speed_limit", D),
        ("sketch", Sketch),
        ("obstacles", C.POINTER(Obstacle)),
        ("obstacle_count", U32),
        ("reserved", U32),
        ("map", MapInput),
        ("time", D),
    ]


class WarmStart(C.Structure):
    _fields_ = [
        ("valid", U32),
        ("reserved", U32),
        ("time", D),
        ("dt", D),
        ("rho", D),
        ("controls", (D * 2) * lab2car.HORIZON),
        ("multipliers", (D * lab2car.MPC_ROWS) * lab2car.TIME_POINTS),
    ]


class CLibrary:
    """The shared library with the prototypes of the functions used."""

    def __init__(self, path: str) -> None:
        lib = C.CDLL(path)
        lib.l2c_abi_version.restype = U32
        lib.l2c_params_default.argtypes = [C.POINTER(Params)]
        lib.l2c_params_default.restype = U32
        lib.l2c_init_versioned.argtypes = [C.c_void_p, C.POINTER(Params), U32] + [C.c_size_t] * 8
        lib.l2c_init_versioned.restype = U32
        lib.l2c_set_warm_start.argtypes = [C.c_void_p, C.POINTER(WarmStart)]
        lib.l2c_set_warm_start.restype = U32
        lib.l2c_plan.argtypes = [C.c_void_p, C.POINTER(Input), C.c_void_p]
        lib.l2c_plan.restype = U32
        lib.l2c_status_str.argtypes = [U32]
        lib.l2c_status_str.restype = C.c_char_p
        self.lib = lib
        # Sizes the library must agree with: ours for the mirrored structs, the
        # package's for the ones kept opaque here.
        sizes = lab2car._native.abi_sizes()
        self.workspace_size = sizes["workspace"]
        self.output_size = sizes["output"]
        self.sizes = [
            self.workspace_size,
            C.sizeof(Params),
            C.sizeof(Input),
            self.output_size,
            sizes["maneuver"],
            sizes["baseline"],
            C.sizeof(Obstacle),
            C.sizeof(WarmStart),
        ]

    def params(self, nested: dict) -> Params:
        """``l2c_params_default``, then every field of the nested dict."""
        p = Params()
        assert self.lib.l2c_params_default(C.byref(p)) == 0
        for group, fields in nested.items():
            target = getattr(p, group)
            for name, value in fields.items():
                if name == "weights":
                    for w, wv in value.items():
                        setattr(target.weights, w, wv)
                else:
                    setattr(target, name, value)
        return p

    def plan(self, rec) -> tuple:
        """One recorded cycle as a C stack runs it: ``(status, output bytes)``."""
        ws = (C.c_uint64 * (self.workspace_size // 8))()
        params = self.params(rec.params)
        st = self.lib.l2c_init_versioned(ws, C.byref(params), lab2car._native.ABI_VERSION, *self.sizes)
        assert st == 0, f"l2c_init: {self.lib.l2c_status_str(st)}"
        w = WarmStart()
        w.valid, w.time, w.dt, w.rho = rec.warm.valid, rec.warm.time, rec.warm.dt, rec.warm.rho
        for k, (j, s) in enumerate(rec.warm.controls):
            w.controls[k][0], w.controls[k][1] = j, s
        for k, row in enumerate(rec.warm.multipliers):
            for i, y in enumerate(row):
                w.multipliers[k][i] = y
        st = self.lib.l2c_set_warm_start(ws, C.byref(w))
        assert st == 0, f"l2c_set_warm_start: {self.lib.l2c_status_str(st)}"
        inp = Input()
        inp.ego = Ego(rec.ego.x, rec.ego.y, rec.ego.heading, rec.ego.v, rec.ego.a, rec.ego.steer)
        inp.speed_limit = rec.speed_limit
        inp.time = rec.time
        inp.sketch.count = len(rec.sketch)
        inp.sketch.has_timestamps = int(rec.timed)
        for k, (x, y, t) in enumerate(rec.sketch):
            inp.sketch.points[k] = Waypoint(x, y, t)
        obstacles = (Obstacle * max(1, len(rec.obstacles)))()
        for i, o in enumerate(rec.obstacles):
            obstacles[i].id = o.id
            obstacles[i].class_ = rec.obstacle_classes[i]
            for k, hull in enumerate(o.hulls):
                step = obstacles[i].steps[k]
                step.count = len(hull)
                for j, (x, y) in enumerate(hull):
                    step.points[j][0], step.points[j][1] = x, y
        inp.obstacles = obstacles
        inp.obstacle_count = len(rec.obstacles)
        cells = None
        if rec.drivable_map is not None:
            m = rec.drivable_map
            cells = np.ascontiguousarray(m.cells, dtype=np.uint8)
            inp.map.cells = cells.ctypes.data_as(C.POINTER(C.c_uint8))
            inp.map.cells_len = cells.size
            inp.map.height, inp.map.width = cells.shape
            inp.map.resolution, inp.map.origin_x, inp.map.origin_y = m.resolution, m.origin_x, m.origin_y
        out = (C.c_uint8 * self.output_size)()
        st = self.lib.l2c_plan(ws, C.byref(inp), out)
        del cells
        return st, bytes(out)
