"""Type hints of the extension module ``lab2car._native`` (python/src/lib.rs).

Use the ``lab2car`` package instead: this module returns status codes and
plain dicts; the package raises the statuses and returns dataclasses.
"""

from typing import Any, Dict, List, Optional, Tuple

import numpy as np
import numpy.typing as npt

F64 = npt.NDArray[np.float64]
U32 = npt.NDArray[np.uint32]
U8 = npt.NDArray[np.uint8]

VERSION: str
ABI_VERSION: int
HORIZON: int
TIME_POINTS: int
MAX_WAYPOINTS: int
MAX_OBSTACLES: int
MAX_HULL_POINTS: int
MAX_TUBE_KNOTS: int
MPC_ROWS: int
MAX_ABS_COORDINATE: float
MAX_ABS_TIME: float
CONFIGURATIONS: Dict[str, int]

def statuses() -> List[Tuple[int, str, str, str]]:
    """``(code, rust_name, c_name, description)`` of every status."""

def default_params() -> Dict[str, Dict[str, Any]]:
    """The default parameters, nested (``mpc["weights"]`` inside ``mpc``)."""

def resolve_params(overrides: Optional[Dict[str, Any]] = None) -> Tuple[int, Dict[str, Dict[str, Any]]]:
    """``(status of validation, defaults with the overrides)``; KeyError for an unknown name."""

def fit_baseline_native(
    sketch: F64, timed: bool, params: Optional[Dict[str, Any]] = None, ego_heading: Optional[float] = None
) -> Tuple[int, NativeBaseline]:
    """``(status, baseline)`` of ``l2c_fit_baseline`` on an (n, 2) or (n, 3) sketch [m, s]."""

def abi_sizes() -> Dict[str, int]:
    """Sizes [bytes] of the C ABI's public structs (workspace, params, input, output, ...)."""

class NativeBaseline:
    """A fitted baseline."""

    @property
    def valid(self) -> bool: ...
    @property
    def length(self) -> float:
        """Arc length [m]."""
    @property
    def control_points(self) -> int: ...
    def eval(self, s: float) -> Tuple[int, Optional[Dict[str, float]]]:
        """``(status, point)`` at arc length s [m]."""
    def project(self, x: float, y: float) -> Tuple[int, float, float, int]:
        """``(status, s [m], n [m], domain flag)``."""
    def to_cartesian(self, s: float, n: float) -> Tuple[int, float, float]:
        """``(status, x [m], y [m])``."""
    def sample(self, step: float) -> F64:
        """(m, 4): s, x, y [m], heading [rad] every step [m]."""
    def report(self) -> Dict[str, float]: ...

class NativePlanner:
    """One planner: parameters and the workspace's buffers."""

    def __init__(self, params: Optional[Dict[str, Any]] = None) -> None: ...
    def params(self) -> Dict[str, Dict[str, Any]]: ...
    def plan(
        self,
        ego: F64,
        sketch: F64,
        timed: bool,
        ids: U32,
        classes: U32,
        counts: U32,
        points: F64,
        cells: Optional[U8],
        resolution: float,
        origin_x: float,
        origin_y: float,
        speed_limit: float,
        time: float,
    ) -> Dict[str, Any]:
        """The output dict (``status`` only on an error code)."""
    def extract_maneuver(
        self,
        ego: F64,
        sketch: F64,
        timed: bool,
        ids: U32,
        classes: U32,
        counts: U32,
        points: F64,
        cells: Optional[U8],
        resolution: float,
        origin_x: float,
        origin_y: float,
        speed_limit: float,
    ) -> Dict[str, Any]:
        """The maneuver dict (``status`` only on an error code)."""
    def baseline(self) -> NativeBaseline: ...
    def get_warm_start(self) -> Tuple[int, float, float, float, F64, F64]: ...
    def set_warm_start(
        self, valid: int, time: float, dt: float, rho: float, controls: F64, multipliers: F64
    ) -> int: ...
