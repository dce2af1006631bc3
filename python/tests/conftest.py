"""Shared fixtures: the repository's C library and simulator, and cycles it records.

The bit-identity tests compare the package (the Rust API through pyo3)
with the C ABI of the shared library ``liblab2car.so`` (driven through
ctypes, ``c_abi.py``) on cycles the simulator records (``lab2car-sim
record``: its closed loop, its planners, its scenarios). Both binaries are
built with cargo from the repository unless ``L2C_CDYLIB`` / ``L2C_SIM``
name them.
"""

from __future__ import annotations

import itertools
import os
import pathlib
import subprocess
from concurrent.futures import ThreadPoolExecutor

import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]

# What the simulator records: procedural families x planners x modes, each
# at a time when lab2car runs (the first seconds are the planners' warm-up).
FAMILIES = [
    "lane_follow",
    "acc_cruise",
    "acc_brake",
    "stop_and_go",
    "cut_in",
    "parked_car",
    "yield_overtake",
    "narrow_gap",
    "lot",
    "overtakers",
    "dense_highway",
]
PLANNERS = ["IDM", "ML stand-in", "Constant velocity", "A*"]
MODES = ["Baseline", "Tracking", "Map", "Stay-behind", "Stay-ahead", "Stay-ahead w/o tracking"]
#: How many cycles the simulator is asked to record (some combinations have no lab2car cycle).
RECORD_TARGET = 120


def _cargo_build(package: str) -> None:
    subprocess.run(
        ["cargo", "build", "--release", "--quiet", "-p", package],
        cwd=REPO,
        check=True,
    )


def _target_dir() -> pathlib.Path:
    return pathlib.Path(os.environ.get("CARGO_TARGET_DIR", REPO / "target")) / "release"


@pytest.fixture(scope="session")
def cdylib() -> pathlib.Path:
    """The C shared library (``lab2car-capi``'s cdylib)."""
    if "L2C_CDYLIB" in os.environ:
        return pathlib.Path(os.environ["L2C_CDYLIB"])
    _cargo_build("lab2car-capi")
    return _target_dir() / "liblab2car.so"


@pytest.fixture(scope="session")
def sim() -> pathlib.Path:
    """The simulator's binary."""
    if "L2C_SIM" in os.environ:
        return pathlib.Path(os.environ["L2C_SIM"])
    _cargo_build("lab2car-sim")
    return _target_dir() / "lab2car-sim"


def combinations():
    """The (family, seed, planner, mode, time) the simulator records, in a fixed order."""
    combos = itertools.product(FAMILIES, PLANNERS, MODES)
    for i, (family, planner, mode) in enumerate(combos):
        yield family, 1 + i % 7, planner, mode, 2.0 + (i * 0.7) % 6.0


@pytest.fixture(scope="session")
def recorded_cycles(sim, tmp_path_factory) -> list:
    """Paths of cycles recorded by the simulator (at least 100)."""
    out = tmp_path_factory.mktemp("cycles")
    jobs = list(itertools.islice(combinations(), RECORD_TARGET + 40))

    def record(job):
        i, (family, seed, planner, mode, time) = job
        path = out / f"{i:03d}-{family}.l2c"
        r = subprocess.run(
            [str(sim), "record", "--family", family, "--seed", str(seed), "--planner", planner,
             "--mode", mode, "--time", f"{time:.1f}", "--out", str(path)],
            capture_output=True,
            text=True,
        )
        return path if r.returncode == 0 and path.exists() else None

    with ThreadPoolExecutor(max_workers=2) as pool:
        paths = [p for p in pool.map(record, enumerate(jobs)) if p is not None]
    assert len(paths) >= 100, f"the simulator recorded only {len(paths)} cycles"
    return paths[:RECORD_TARGET]
