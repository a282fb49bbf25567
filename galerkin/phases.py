"""The phases of one run, timed and, for a long run, shown on stderr.

:func:`galerkin.simulate` and :func:`galerkin.stability.stability` go
through set-up phases before they integrate (the stability guard, the static
state, the integrator's propagators) that take from microseconds to minutes
(FE road with 4096 elements: 3.5 minutes of eigenvalues). :class:`RunPhases`
times each and, when the run's estimate (:mod:`galerkin.cost`) is long
enough to be worth it, writes one line per phase to stderr - what it does, its
estimate, and then the time it took - like the integrators' progress line.

The measured times are not part of any result (a result is deterministic);
:func:`recording` collects them for the calibration benchmark
(``benchmarks/cost_calibration.py``).

>>> with recording() as runs:
...     phases = RunPhases({"static": 0.0}, show=False)
...     with phases.phase("static", "static state"):
...         pass
>>> sorted(runs[0])
['static']
"""

from __future__ import annotations

import contextlib
import sys
import time

SHOW_ESTIMATE_S = 3.0
"""Estimated wall time (s) from which a run's estimate and phases are shown
(with ``progress=True``): a run that takes longer than a few seconds says
what it is doing."""

_recorders = []


@contextlib.contextmanager
def recording():
    """Collect the measured phase times of every run in the block: a list, one
    ``{phase: seconds}`` per run, in order."""
    runs = []
    _recorders.append(runs)
    try:
        yield runs
    finally:
        _recorders.remove(runs)


def shown(estimate_s, progress):
    """True if a run with this estimate (s) shows its phases (``progress`` on)."""
    return bool(progress) and estimate_s >= SHOW_ESTIMATE_S


class RunPhases:
    """Time the phases of one run; show them on stderr if ``show``.

    Parameters
    ----------
    estimates : dict
        ``{phase: estimated seconds}`` (:attr:`galerkin.cost.CostEstimate.phases`).
    show : bool
    stream : file, optional
        Default: ``sys.stderr`` at the time of writing.
    """

    def __init__(self, estimates, show, stream=None):
        self.estimates = dict(estimates)
        self.show = show
        self.stream = stream
        self.measured = {}
        for runs in _recorders:
            runs.append(self.measured)

    def _write(self, text):
        stream = self.stream or sys.stderr
        stream.write(text)
        stream.flush()

    def announce(self, text):
        """Write ``halfcar: text`` on stderr if shown (the run's estimate)."""
        if self.show:
            self._write(f"halfcar: {text}\n")

    @contextlib.contextmanager
    def phase(self, key, label):
        """Time the block as phase ``key``, described as ``label`` on stderr."""
        if self.show:
            estimate = self.estimates.get(key)
            self._write(f"halfcar: {label}" + (f" (estimated {format_seconds(estimate)})"
                                               if estimate else "") + " ...\n")
        started = time.perf_counter()
        try:
            yield
        finally:
            elapsed = time.perf_counter() - started
            self.measured[key] = self.measured.get(key, 0.0) + elapsed
            if self.show:
                self._write(f"halfcar: {label}: done in {format_seconds(elapsed)}\n")


def format_seconds(seconds):
    """``0.012 s``, ``45 s``, ``12 min``, ``3.1 h``."""
    if seconds < 10:
        return f"{seconds:.2g} s"
    if seconds < 600:
        return f"{seconds:.0f} s"
    if seconds < 36000:
        return f"{seconds / 60:.0f} min"
    return f"{seconds / 3600:.2g} h"


__all__ = ["SHOW_ESTIMATE_S", "RunPhases", "recording", "shown", "format_seconds"]
