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

Only small systems' propagators are kept (:data:`MAX_CACHED_SIZE`), and the
cache is bounded in entries and in bytes (:data:`MAX_ENTRIES`,
:data:`MAX_BYTES`): at large sizes the set-up is small beside the run, and
the tables are large.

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
"""Most entries a thread's cache holds (least recently used go first): some 20
systems' set-up at four contact states each."""
MAX_BYTES = 64 * 2**20
"""Most bytes a thread's cache holds, by its entries' declared sizes (the
propagators' tables; 0.3 MB a contact state for the paper's example, 35 MB
for a full run of the complete basis at N = 60, which therefore is hardly
kept)."""
MAX_CACHED_SIZE = 64
"""Largest number of coordinates ``4 + n`` of a system whose propagators are kept."""
SMALL_VALUE_BYTES = 1024
"""Size counted for an entry that declares none (a report, a rate, a flag)."""


class SetupCache(threading.local):
    """A least-recently-used map bounded in entries and bytes, one per thread.

    Keys are tuples beginning with a kind (``"stability"``, ``"propagator"``,
    ...) and holding a system fingerprint; values are built on the first
    request by the caller's function and are treated as immutable by every
    user (the propagators' lazily extended tables are deterministic). A value
    may declare an upper bound of its size (``weight``), so that a loop over
    many large systems does not fill the memory with their tables.
    """

    def __init__(self, max_entries=MAX_ENTRIES, max_bytes=MAX_BYTES):
        self.max_entries = max_entries
        self.max_bytes = max_bytes
        self._entries = OrderedDict()  # key -> (value, bytes)
        self.bytes = 0
        self.hits = 0
        self.misses = 0

    @property
    def entries(self):
        """Number of entries held."""
        return len(self._entries)

    def get(self, key, build, weight=None):
        """The value kept under ``key``, built by ``build()`` on the first request.

        ``weight(value)``: an upper bound of the value's size in bytes (default
        :data:`SMALL_VALUE_BYTES`). A value larger than a quarter of the budget
        is returned without being kept (it would push out all the rest).
        """
        try:
            value, _ = self._entries[key]
        except KeyError:
            self.misses += 1
            value = build()
            size = SMALL_VALUE_BYTES if weight is None else int(weight(value))
            if size <= self.max_bytes // 4:
                self._entries[key] = (value, size)
                self.bytes += size
                while len(self._entries) > self.max_entries or self.bytes > self.max_bytes:
                    _, (_, dropped) = self._entries.popitem(last=False)
                    self.bytes -= dropped
            return value
        self.hits += 1
        self._entries.move_to_end(key)
        return value

    def clear(self):
        """Drop every entry of this thread's cache (and reset the counters)."""
        self._entries.clear()
        self.bytes = self.hits = self.misses = 0


SETUP_CACHE = SetupCache()
"""This thread's cache of set-up work."""


def cached(system, key, build, any_size=False, weight=None):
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
    weight : callable, optional
        ``weight(value)``: an upper bound of its size, bytes (:meth:`SetupCache.get`).
    """
    if system.size > MAX_CACHED_SIZE and not any_size:
        return build()
    return SETUP_CACHE.get(key + (system.fingerprint,), build, weight)


__all__ = ["MAX_ENTRIES", "MAX_BYTES", "MAX_CACHED_SIZE", "SMALL_VALUE_BYTES", "SetupCache",
           "SETUP_CACHE", "cached"]
