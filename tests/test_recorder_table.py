"""The Recorder's table: whole rows written in place, and the in-order promise."""

from __future__ import annotations

import numpy as np
import pytest

from galerkin import paper_scenario
from galerkin.integrators.common import Recorder
from galerkin.road_models import build_road
from galerkin.system import CoupledSystem


@pytest.fixture
def recorder():
    scenario = paper_scenario().replace(duration=0.001)  # 11 outputs
    system = CoupledSystem(scenario, build_road(scenario, "galerkin"))
    return Recorder(system)


def test_views_share_the_table_in_column_order(recorder):
    assert recorder.width == 3 * recorder.stored + 6
    recorder.record_rows(slice(0, 11), np.arange(11 * recorder.width, dtype=float).reshape(
        11, recorder.width), (1, 0))
    for name, columns in recorder.columns.items():
        assert np.shares_memory(getattr(recorder, name), recorder.table)
        assert np.array_equal(getattr(recorder, name), recorder.table[:, columns])
    assert recorder.state.tolist() == [[1, 0]] * 11 and recorder.filled == 11


def test_in_order_writes_need_no_clearing_and_unwritten_rows_read_zero(recorder):
    recorder.write_in_order()
    rows = recorder.table_rows(0, 4)
    rows[:] = 1.0
    recorder.record_rows(slice(0, 4), None, (1, 1))
    recorder.record_rows(4, np.full(recorder.width, 2.0), (1, 1))
    assert recorder.filled == 5
    assert np.all(recorder.table[:4] == 1.0) and np.all(recorder.table[4] == 2.0)
    assert np.all(recorder.table[5:] == 0.0)  # never written: zeros


@pytest.mark.parametrize("index", [slice(1, 3), 2, np.array([0, 2])])
def test_in_order_promise_refuses_gaps_and_repeats(recorder, index):
    recorder.write_in_order()
    with pytest.raises(RuntimeError, match="out of order"):  # a gap, or not contiguous
        recorder.record_rows(index, np.zeros((np.size(np.arange(11)[index]), recorder.width)),
                             (1, 1))
    recorder.record_rows(slice(0, 2), np.zeros((2, recorder.width)), (1, 1))
    with pytest.raises(RuntimeError, match="out of order"):
        recorder.record_rows(0, np.zeros(recorder.width), (1, 1))  # an earlier row again
    # the last row again is allowed: an event at that output instant records it in the
    # new state (found by tests/test_fuzz.py: a bump starting 5e-14 s after t = 0)
    recorder.record_rows(1, np.ones(recorder.width), (0, 1))
    assert recorder.filled == 2 and tuple(recorder.state[1]) == (0, 1)
