"""verification.runs: a Runner simulates each Run once, here or on worker processes."""

import pytest

from galerkin.errors import ParameterError
from galerkin.scenario import paper_scenario
from verification.runs import Run, Runner

SHORT = paper_scenario().replace(duration=0.9)  # the first separation and its landing


def _runs():
    return [Run.of(SHORT, modes=modes, basis="odd", full_history=False) for modes in (3, 5, 7)]


def test_prefetch_on_workers_gives_what_the_runner_computes_itself():
    here, there = Runner(), Runner()
    expected = [here(run) for run in _runs()]
    reported = []
    there.prefetch(list(reversed(_runs())) + _runs()[:1], workers=2,  # a duplicate too
                   progress=lambda done, total, run, seconds: reported.append((done, total)))
    assert reported == [(1, 3), (2, 3), (3, 3)]
    assert len(there.records) == 3
    # kept in the order given, each once
    assert [record.run for record in there.records] == list(reversed(_runs()))
    for run, result in zip(_runs(), expected):
        record = there.record(run)
        assert record.wall_seconds > 0
        # the same arithmetic in another process: the same bits
        assert [s.time for s in record.result.switches] == [s.time for s in result.switches]
        assert len(result.switches) == 2
    records = there.records
    there.prefetch(_runs(), workers=2)  # nothing left to simulate
    assert all(a is b for a, b in zip(there.records, records))


def test_prefetch_applies_keep_and_runs_here_with_one_worker():
    runner = Runner(keep=lambda result: len(result.switches))
    runner.prefetch(_runs()[:2], workers=1)
    assert [record.result for record in runner.records] == [2, 2]


@pytest.mark.parametrize("workers", [0, -1, 1.5, True, "2"])
def test_prefetch_refuses_a_bad_worker_count(workers):
    with pytest.raises(ParameterError, match="workers"):
        Runner().prefetch(_runs(), workers=workers)


def test_prefetch_refuses_what_is_not_a_run():
    with pytest.raises(ParameterError, match="run"):
        Runner().prefetch([object()], workers=2)


def test_a_failing_run_keeps_what_finished_and_raises_its_own_error():
    """The error comes back as itself (a ParameterError, whose constructor plain
    pickling cannot call) without waiting for the queue; what finished is kept."""
    import time

    slow = [Run.of(SHORT.replace(duration=10.0), modes=modes, basis="full",
                   full_history=False) for modes in (120, 121, 122, 123)]
    bad = Run.of(SHORT, modes=5, basis="odd", integrator="no-such-integrator")
    runner, reported = Runner(), []
    started = time.perf_counter()
    with pytest.raises(ParameterError) as caught:
        runner.prefetch(_runs() + [bad] + slow, workers=2,
                        progress=lambda done, total, run, seconds: reported.append(run))
    elapsed = time.perf_counter() - started
    assert caught.value.name == "integrator"
    assert "child process" in "".join(getattr(caught.value, "__notes__", []))
    # kept: exactly the runs that finished, in the order given
    assert [record.run for record in runner.records] == \
        [run for run in _runs() + slow if run in reported]
    # not waited for: the four slow runs would take two slow runs' time on two workers
    one_slow = Runner().record(slow[0]).wall_seconds
    assert elapsed < one_slow


def test_with_another_thread_running_prefetch_simulates_here():
    import os
    import threading

    release = threading.Event()
    other = threading.Thread(target=release.wait, daemon=True)
    other.start()
    try:
        runner = Runner(keep=lambda result: os.getpid())
        runner.prefetch(_runs(), workers=2)
    finally:
        release.set()
        other.join()
    assert {record.result for record in runner.records} == {os.getpid()}
