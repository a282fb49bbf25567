"""The set-up cache (galerkin.setup_cache): shared work, never a different result."""

import threading

import numpy as np
import pytest

from galerkin import paper_scenario, simulate
from galerkin.road_models import build_road
from galerkin.setup_cache import SETUP_CACHE, SetupCache
from galerkin.system import CoupledSystem

SHORT = paper_scenario().replace(duration=1.2)


def fingerprint(scenario, road="galerkin", **options):
    return CoupledSystem(scenario, build_road(scenario, road, **options)).fingerprint


def test_fingerprint_ignores_the_run_and_the_profile_but_not_the_matrices():
    base = fingerprint(SHORT)
    assert fingerprint(SHORT.replace(speed=7.0, duration=0.3, right_height=0.05)) == base
    assert fingerprint(SHORT.replace(tyre_damping=SHORT.vehicle.tyre_damping * (1 + 1e-15))) \
        != base
    assert fingerprint(SHORT, modes=6) != base
    assert fingerprint(SHORT.replace(wheel_width=0.21)) != base


@pytest.mark.parametrize("record", ["full", "summary"])
def test_cold_and_warm_runs_are_bit_identical(record):
    SETUP_CACHE.clear()
    cold = simulate(SHORT, record=record)
    misses = SETUP_CACHE.misses
    assert misses > 0 and SETUP_CACHE.hits == 0
    warm = simulate(SHORT, record=record)
    assert SETUP_CACHE.misses == misses and SETUP_CACHE.hits > 0  # nothing built twice
    assert [s.time for s in warm.switches] == [s.time for s in cold.switches]
    if record == "full":
        assert np.array_equal(warm.coordinates, cold.coordinates)
        assert np.array_equal(warm.verifying_values, cold.verifying_values)
    else:
        assert warm.row() == cold.row()


def test_a_warm_cache_does_not_change_another_system():
    """A run after runs of other systems equals the same run on a cold cache."""
    other = SHORT.replace(speed=4.0, tyre_damping=50000.0)
    SETUP_CACHE.clear()
    cold = simulate(other, record="summary")
    simulate(SHORT, record="summary")
    simulate(SHORT, record="full")
    assert simulate(other, record="summary").row() == cold.row()


def test_full_and_summary_runs_do_not_share_propagators_wrongly():
    """The full run's propagators carry its output rows; a summary run's do not."""
    SETUP_CACHE.clear()
    summary = simulate(SHORT, record="summary")
    full = simulate(SHORT, record="full")
    assert [s.time for s in full.switches] == [s.time for s in summary.switches]
    assert summary.peak_body_acceleration == pytest.approx(
        float(np.abs(full.accelerations[:, 0]).max()), rel=0, abs=0)


def test_each_thread_has_its_own_cache():
    SETUP_CACHE.clear()
    simulate(SHORT, record="summary")
    seen = {}

    def worker():
        seen["entries_before"] = SETUP_CACHE.entries
        seen["row"] = simulate(SHORT, record="summary").row()

    thread = threading.Thread(target=worker)
    thread.start()
    thread.join()
    assert seen["entries_before"] == 0
    assert seen["row"] == simulate(SHORT, record="summary").row()


def test_the_cache_is_bounded():
    cache = SetupCache(max_entries=3)
    for key in range(5):
        cache.get((key,), lambda key=key: key * key)
    assert cache.entries == 3
    assert cache.get((4,), lambda: None) == 16 and cache.hits == 1
    assert cache.get((0,), lambda: "rebuilt") == "rebuilt"  # the oldest went first


def test_the_cache_is_bounded_in_bytes():
    """Declared sizes count: a large value is not kept, and the oldest go first."""
    cache = SetupCache(max_entries=100, max_bytes=4000)
    assert cache.get(("big",), lambda: "big", weight=lambda value: 1001) == "big"
    assert cache.entries == 0  # over a quarter of the budget: returned, not kept
    for key in range(5):
        cache.get((key,), lambda: key, weight=lambda value: 1000)
    assert cache.entries == 4 and cache.bytes == 4000
    assert cache.get((0,), lambda: "rebuilt") == "rebuilt"


def test_a_loop_over_large_systems_does_not_keep_their_tables():
    """A full run of the complete basis at N = 60 declares some 58 MB of tables per
    contact state: more than a quarter of the budget, so they are not kept."""
    SETUP_CACHE.clear()
    simulate(SHORT.replace(duration=0.05), modes=60, basis="full")
    assert SETUP_CACHE.bytes < 1e6
