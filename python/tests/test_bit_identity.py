"""Bit-identical plans: the package (Rust API via pyo3) against the C ABI.

Each cycle is recorded by the simulator (``lab2car-sim record``: a closed
loop of one of its planners on one of its scenarios, the record holding the
cycle's complete input and the digest of the output it produced), then
planned twice on fresh workspaces with the recorded warm start: through
this package, and through ``liblab2car.so``'s C functions via ctypes
(``c_abi.py``, no code of the package on that path but the struct sizes it
reports, which the library checks). The status and every byte of
``l2c_output`` must agree, and both must carry the simulator's digest.
"""

from __future__ import annotations

import collections

from c_abi import CLibrary

import lab2car
from lab2car.record import format_record, read_record, replay


def test_plans_are_bit_identical_to_the_c_abi(recorded_cycles, cdylib):
    c = CLibrary(str(cdylib))
    statuses = collections.Counter()
    for path in recorded_cycles:
        rec = read_record(str(path))
        plan, same_as_recorded = replay(rec)
        c_status, c_bytes = c.plan(rec)
        assert c_status == plan.status.code, path.name
        assert c_bytes == plan.raw, f"{path.name}: the output differs from the C ABI's"
        assert same_as_recorded, f"{path.name}: the digest differs from the simulator's"
        statuses[plan.status.name] += 1
    assert sum(statuses.values()) >= 100
    print(f"\n{sum(statuses.values())} recorded cycles bit-identical to the C ABI: {dict(statuses)}")


def test_records_round_trip_exactly(recorded_cycles):
    for path in recorded_cycles[:20]:
        text = path.read_text()
        assert format_record(read_record(str(path))) == text, path.name


def test_trajectory_arrays_are_the_output(recorded_cycles):
    """The numpy arrays of a plan are the floats of its l2c_output (bytes at their offsets)."""
    import numpy as np

    rec = read_record(str(recorded_cycles[0]))
    plan, _ = replay(rec)
    # l2c_output: 4 u32, dt, then TIME_POINTS points of 12 f64 (t, x, y, yaw, ...).
    pts = np.frombuffer(plan.raw, dtype=np.float64, count=12 * lab2car.TIME_POINTS, offset=24)
    pts = pts.reshape(lab2car.TIME_POINTS, 12)
    assert np.array_equal(pts, plan.trajectory.as_array())
    assert np.frombuffer(plan.raw, dtype=np.float64, count=1, offset=16)[0] == plan.dt
