"""Helpers shared by the integrators: switch records, output recording, progress."""

from __future__ import annotations

import sys
import time as _time
from dataclasses import dataclass

import numpy as np

from ..contact import verifying_value
from ..errors import ChatteringError, SwitchLimitError
from ..memory import AUTO_FULL_HISTORY_SIZE
from ..profiles import WHEELS

CHATTER_COUNT = 12
"""More switches than this of one wheel within :data:`CHATTER_WINDOW` is chattering."""
CHATTER_WINDOW = 1e-9  # s
MAX_SWITCHES = 200000
"""A run with more contact switches than this is stopped with an error."""


def _read_only_signs():
    """``{state: sign array}``, shared and read-only."""
    signs = {}
    for state in ((1, 1), (1, 0), (0, 1), (0, 0)):
        signs[state] = np.where(np.array(state) == 1, 1.0, -1.0)
        signs[state].flags.writeable = False
    return signs


_SIGNS = _read_only_signs()


@dataclass(frozen=True)
class Switch:
    """One change of contact state.

    Attributes
    ----------
    time : float
        Instant of the switch, s.
    wheel : int
        0 = left, 1 = right.
    contact : int
        State after the switch: 1 contact, 0 separated.
    """

    time: float
    wheel: int
    contact: int


class ContactTracker:
    """Current contact state, the switch record and the chattering guard.

    Shared by the event-locating integrators. :meth:`flip` raises
    :class:`~galerkin.errors.ChatteringError` when one wheel switches more
    than :data:`CHATTER_COUNT` times within :data:`CHATTER_WINDOW` seconds,
    and :class:`~galerkin.errors.SwitchLimitError` (a ChatteringError) beyond
    :data:`MAX_SWITCHES` switches in all.
    """

    def __init__(self, state=(1, 1)):
        self.state = tuple(state)
        self.switches = []
        self._recent = [[], []]

    @property
    def sign(self):
        """+1 for wheels in contact, -1 for separated ones: ``sign * Qbar < 0`` triggers.

        A shared read-only array per state (the detection asks for it at every step).
        """
        return _SIGNS[self.state]

    def flip(self, t, wheel):
        """Switch ``wheel`` at instant ``t`` (s)."""
        state = list(self.state)
        state[wheel] = 1 - state[wheel]
        self.state = tuple(state)
        self.switches.append(Switch(float(t), int(wheel), state[wheel]))
        if len(self.switches) > MAX_SWITCHES:
            raise SwitchLimitError(float(t), len(self.switches), MAX_SWITCHES)
        recent = self._recent[wheel]
        recent.append(t)
        while recent and recent[0] < t - CHATTER_WINDOW:
            recent.pop(0)
        if len(recent) > CHATTER_COUNT:
            raise ChatteringError(t, WHEELS[wheel], len(recent), CHATTER_WINDOW)

    def resolve(self, t, values, rates, tolerance, rates_for_state=None):
        """Flip every wheel that is in the wrong state at instant ``t``.

        Parameters
        ----------
        values, rates : ndarray, shape (2,)
            ``Qbar_j`` (N) and ``dQbar_j/dt`` (N/s) in the current state.
        tolerance : float
            N. A wheel is wrong when its signed value ``sign * Qbar`` is below
            ``-tolerance``, or within ``tolerance`` of zero and moving to the
            triggering side. ``Qbar`` does not depend on the state (only its
            rate does, through the accelerations), so a flip never changes the
            other wheel's value.
        rates_for_state : callable, optional
            ``rates_for_state(state)`` gives the rates after a flip.
        """
        values = [float(v) for v in values]
        for _ in range(2 * CHATTER_COUNT + 2):
            wrong = None
            for j in range(2):  # plain floats: two wheels are not worth arrays
                sign = 1.0 if self.state[j] == 1 else -1.0
                f, d = sign * values[j], sign * float(rates[j])
                if f < -tolerance or (abs(f) <= tolerance and d < 0.0):
                    wrong = j
                    break
            if wrong is None:
                return
            self.flip(t, wrong)
            if rates_for_state is not None:
                rates = rates_for_state(self.state)
        raise ChatteringError(t, "left or right", 2 * CHATTER_COUNT + 2, 0.0)


def output_times(run):
    """Output instants ``0, dt, 2 dt, ...`` up to ``run.duration``, s."""
    return np.arange(run.sample_count) * run.time_step


class Recorder:
    """Collects the output histories on the output grid.

    Integrators call :meth:`record` with the coordinates, rates and
    accelerations at grid indices (one sample or a block) and the contact
    state that holds there; the verifying values and deflections are
    computed here from the recorded state, so every integrator reports them
    identically. An integrator that can evaluate linear functions of its
    state cheaply (the event integrator) may instead write whole rows of
    :attr:`table` (:meth:`table_rows`, :meth:`record_rows`).

    Parameters
    ----------
    system : CoupledSystem
    full_history : bool or None
        Keep every coordinate (True), only the vehicle's (False) or decide by
        size (None: full up to :data:`AUTO_FULL_HISTORY_SIZE` coordinates).

    Attributes
    ----------
    table : ndarray, shape (K, width)
        Every recorded float history, one row per output instant, columns as
        :attr:`columns` says; ``coordinates``, ``velocities``,
        ``accelerations`` (the first :attr:`stored` coordinates), ``verifying``,
        ``tyre_deflection`` and ``road_deflection`` are views of it.
    columns : dict
        Name -> slice of the table's columns.
    state : ndarray, shape (K, 2) of int8
        The contact state holding at each instant.
    """

    histories = True
    """The integrator forms the output histories (a summary recorder has False)."""

    def __init__(self, system, full_history=None):
        self.system = system
        run = system.scenario.run
        self.times = output_times(run)
        count = self.times.size
        if full_history is None:
            full_history = system.size <= AUTO_FULL_HISTORY_SIZE
        self.stored = system.size if full_history else 4
        widths = {"coordinates": self.stored, "velocities": self.stored, "verifying": 2,
                  "accelerations": self.stored, "tyre_deflection": 2, "road_deflection": 2}
        self.columns, start = {}, 0
        for name, width in widths.items():
            self.columns[name] = slice(start, start + width)
            start += width
        self._shape = (count, start)
        self._table = None
        self._in_order = False
        self.state = np.zeros((count, 2), dtype=np.int8)
        self.filled = 0
        self._road = None
        self._buffer = []

    @property
    def width(self):
        """Columns of :attr:`table`."""
        return self._shape[1]

    def write_in_order(self):
        """Promise to write every row once, in time order (the event integrator).

        The table (13 MB for the paper's example) is then not cleared before
        it is written, a noticeable part of a short run. A row written out of order raises RuntimeError; rows left unwritten
        at the end read as zeros, as without the promise.
        """
        if self._table is None:
            self._table = np.empty(self._shape)
            self._in_order = True

    @property
    def table(self):
        """The table of histories (see the class docstring)."""
        if self._table is None:
            self._table = np.zeros(self._shape)
        elif self._in_order and self.filled < self._shape[0]:
            self._table[self.filled:] = 0.0  # never written: zeros, as a cleared table
        return self._table

    def _history(name):
        def view(self):
            return self.table[:, self.columns[name]]
        view.__doc__ = f"``{name}`` history: a view of :attr:`table`."
        return property(view)

    coordinates = _history("coordinates")
    velocities = _history("velocities")
    accelerations = _history("accelerations")
    verifying = _history("verifying")
    tyre_deflection = _history("tyre_deflection")
    road_deflection = _history("road_deflection")
    del _history

    def _road_samples(self, rows):
        """Road heights and rates under the wheels at output ``rows``: (2, d + 1, k)."""
        if self._road is None:
            self._road = self.system.scenario.profile.samples(self.times)  # (2, d + 1, K)
        return self._road[:, :, rows]

    def append(self, index, coordinates, velocities, accelerations, state):
        """Buffer one sample; samples reach :meth:`record` in vectorised chunks.

        Call :meth:`flush` after the last one.
        """
        self._buffer.append((index, coordinates.copy(), velocities.copy(),
                             accelerations.copy(), tuple(state)))
        if len(self._buffer) >= 2048:
            self.flush()

    def flush(self):
        """Record the buffered samples, one contact state at a time."""
        buffered, self._buffer = self._buffer, []
        for state in {item[4] for item in buffered}:
            rows = [item for item in buffered if item[4] == state]
            self.record(np.array([item[0] for item in rows]),
                        np.array([item[1] for item in rows]),
                        np.array([item[2] for item in rows]),
                        np.array([item[3] for item in rows]), state)

    @staticmethod
    def _rows(index):
        """Table rows of ``index``: a slice (consecutive samples copy fastest) or an int array."""
        return index if isinstance(index, slice) else np.atleast_1d(
            np.asarray(index, dtype=np.intp))

    def _mark(self, rows, state):
        """Store the contact state at ``rows`` and advance :attr:`filled`."""
        self.state[rows] = np.asarray(state, dtype=np.int8)
        if isinstance(rows, slice):
            first, last = rows.start, rows.stop - 1
        else:
            first, last = int(rows.min()), int(rows.max())
        # in order: the next rows, or the last one again - an event at an output
        # instant (a kink within round-off of t = 0, a switch snapped to the grid)
        # records that instant again in the new contact state
        if self._in_order and (first not in (self.filled, self.filled - 1)
                               or last - first + 1 != (rows.stop - rows.start
                                                       if isinstance(rows, slice)
                                                       else rows.size)):
            raise RuntimeError(f"internal error: outputs {first}..{last} written out of "
                               f"order (next expected {self.filled})")
        self.filled = max(self.filled, last + 1)

    def record(self, index, coordinates, velocities, accelerations, state):
        """Store samples at grid ``index`` (int or slice/array of ints).

        ``coordinates`` etc. have shape (size,) for one sample or (k, size).
        """
        q = np.atleast_2d(coordinates)
        v = np.atleast_2d(velocities)
        a = np.atleast_2d(accelerations)
        rows = self._rows(index)
        system = self.system
        road = self._road_samples(rows)
        deflection = q @ system.tyre_gradient.T + road[:, 0].T
        rate = v @ system.tyre_gradient.T + road[:, 1].T
        table, columns = self._writable(), self.columns
        table[rows, columns["coordinates"]] = q[:, :self.stored]
        table[rows, columns["velocities"]] = v[:, :self.stored]
        table[rows, columns["accelerations"]] = a[:, :self.stored]
        table[rows, columns["tyre_deflection"]] = deflection
        table[rows, columns["verifying"]] = verifying_value(
            system.tyre_stiffness, system.tyre_damping, deflection, rate)
        # the road deflection as the tyre reads it
        table[rows, columns["road_deflection"]] = q[:, 4:] @ system.reading_rows.T
        self._mark(rows, state)

    def _writable(self):
        """The table for writing (allocated, the unwritten tail left alone)."""
        if self._table is None:
            self._table = np.zeros(self._shape)
        return self._table

    def table_rows(self, start, count):
        """The (contiguous) rows ``start .. start + count - 1`` of :attr:`table`, to be
        filled in place; then call :meth:`record_rows` with ``values=None``."""
        return self._writable()[start:start + count]

    def record_rows(self, index, values, state):
        """Store whole :attr:`table` rows at grid ``index``.

        ``values`` has shape (width,) or (k, width), columns as :attr:`columns`
        (None: the rows were filled in place through :meth:`table_rows`).
        """
        rows = self._rows(index)
        if values is not None:
            self._writable()[rows] = values
        self._mark(rows, state)


class Progress:
    """Throttled progress line on stderr for long runs (silent if ``enabled`` is False)."""

    def __init__(self, label, total, enabled=True, stream=None, interval=1.0):
        self.label = label
        self.total = float(total)
        self.enabled = enabled
        self.stream = stream or sys.stderr
        self.interval = interval
        self._started = _time.monotonic()
        self._last = self._started
        self._shown = False

    def update(self, done):
        if not self.enabled:
            return
        now = _time.monotonic()
        if now - self._last < self.interval:
            return
        self._last = now
        self._shown = True
        fraction = min(1.0, done / self.total) if self.total else 1.0
        self.stream.write(f"\r{self.label}: {100 * fraction:5.1f}% "
                          f"({now - self._started:.1f} s)")
        self.stream.flush()

    def close(self):
        if self.enabled and self._shown:
            self.stream.write(f"\r{self.label}: done in "
                              f"{_time.monotonic() - self._started:.1f} s\n")
            self.stream.flush()
