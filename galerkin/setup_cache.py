"""Set-up work that runs of the same coupled system share, within one thread.

A sweep over the speed, the road profile or the run length changes no matrix
of the coupled system, yet each run would redo the same set-up: the
eigenvalue guard of every contact state, the largest eigenvalue modulus,
the augmented matrices and the propagators (matrix exponentials and their
powers). For the paper's example that set-up is about a third of a
summary-only run. Here it is kept, keyed by what it is computed from:
:attr:`galerkin.system.CoupledSystem.fingerprint` (a digest of every array
and coefficient the dynamics depend on) and the run's own settings (time
step, substeps, ...).

What is kept is exactly what would be recomputed - the same operations on
the same numbers - so a run's result does not depend on what ran before it
(``tests/test_setup_cache.py`` compares runs with a cold and a warm cache bit
for bit). Each thread has its own cache: the propagators extend their
internal tables lazily and are not safe to share between threads (a Dask
worker may run several runs at once in threads).

Only small systems are kept (:data:`MAX_CACHED_SIZE`): at large sizes the
set-up is small beside the run, and the tables are large.

>>> from galerkin import paper_scenario, simulate
>>> SETUP_CACHE.clear()
>>> first = simulate(paper_scenario().replace(duration=0.5), record="summary")
>>> SETUP_CACHE.entries > 0
True
>>> again = simulate(paper_scenario().replace(duration=0.5), record="summary")
>>> again.row() == first.row()
True
"""

from __future__ import annotations

import threading
from collections import OrderedDict

MAX_ENTRIES = 256
"""Most entries a thread's cache holds (least recently used go first): some 40
systems' set-up at four contact states each."""
MAX_CACHED_SIZE = 64
"""Largest number of coordinates ``4 + n`` of a system whose propagators are kept
(at 64, about 1.5 MB per contact state)."""


class SetupCache(threading.local):
    """A bounded least-recently-used map, one per thread.

    Keys are tuples beginning with a kind (``"stability"``, ``"propagator"``,
    ...) and holding a system fingerprint; values are built on the first
    request by the caller's function and are treated as immutable by every
    user (the propagators' lazily extended tables are deterministic).
    """

    def __init__(self, max_entries=MAX_ENTRIES):
        self.max_entries = max_entries
        self._entries = OrderedDict()
        self.hits = 0
        self.misses = 0

    @property
    def entries(self):
        """Number of entries held."""
        return len(self._entries)

    def get(self, key, build):
        """The value kept under ``key``, built by ``build()`` on the first request."""
        try:
            value = self._entries[key]
        except KeyError:
            self.misses += 1
            value = build()
            self._entries[key] = value
            if len(self._entries) > self.max_entries:
                self._entries.popitem(last=False)
            return value
        self.hits += 1
        self._entries.move_to_end(key)
        return value

    def clear(self):
        """Drop every entry of this thread's cache (and reset the counters)."""
        self._entries.clear()
        self.hits = self.misses = 0


SETUP_CACHE = SetupCache()
"""This thread's cache of set-up work."""


def cached(system, key, build, any_size=False):
    """``build()``, kept under ``(key, system.fingerprint)`` if ``system`` is small.

    Parameters
    ----------
    system : CoupledSystem
    key : tuple
        What besides the system the value depends on, kind first.
    build : callable
        Computes the value.
    any_size : bool
        Keep it whatever the system's size (for small values of costly set-up,
        such as a stability report).
    """
    if system.size > MAX_CACHED_SIZE and not any_size:
        return build()
    return SETUP_CACHE.get(key + (system.fingerprint,), build)


__all__ = ["MAX_ENTRIES", "MAX_CACHED_SIZE", "SetupCache", "SETUP_CACHE", "cached"]
