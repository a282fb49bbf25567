"""Kinks at the price of a step: equal intervals between road kinks, batched.

On a piecewise-linear road at constant speed (a measured profile, an ISO 8608
road) the kinks ``T_i = X_i / V`` of equally spaced samples are equally spaced
in time. When they lie on the internal grid, consecutive intervals all have
``L`` internal steps, and between two kinks the augmented state evolves by
``P^i`` (``P = expm(A h)``, :mod:`galerkin.integrators.propagators`); at a
kink only the road's Taylor data are reset. So per contact state and ``L``
a few tables, made once (:class:`KinkTables`, kept by the set-up cache):

* ``G = P^L``, the interval map, and ``R G`` (the detection rows at an
  interval's end, before the kink: its left limit);
* ``R_L = [R P^0, .., R P^(L-1)]``: the detection rows ``R`` (verifying
  values, their rates, the body acceleration) at every point of an interval;
* ``O_L``: the recorder's observation rows at an interval's output instants
  (full runs only).

A *batch* of ``n`` equal intervals from a kink (:meth:`KinkBatcher.batch`):

1. the chain ``Z[i+1] = G Z[i]``, then the road data of kink ``i + 1`` written
   into ``Z[i+1]``: one matrix-vector product per kink, the only per-kink work;
2. the skeleton, one matrix product ``Z[:n] R_L``: every interval's detection
   rows at every internal step, in time order, and ``Z[:n] (R G)^T`` their left
   limits at the kinks;
3. the screen, vectorised over the intervals: an interval passes when no
   signed verifying value comes within the switch tolerance of zero at its
   points and its end, the early-out bound of the per-chunk detection
   (least value at least ``(4/27) h 2 max |rate|``, with the same margin) holds,
   and the contact law keeps both wheels' states at the kink's right limit. The
   first interval that fails is handed back untouched, at the exact state of
   its first kink, to the per-chunk code (:mod:`galerkin.integrators.event`),
   which detects, locates and switches as without batches: every interval the
   screen passes is one the per-chunk code would pass too (it tests the same
   conditions on a subset of the points, and the margin covers the round-off
   by which the two computations differ);
4. the record: the skeleton's rows at the output instants in one call; in a
   full run one matrix product ``Z O_L`` straight into the recorder's table
   rows, the verifying values and body acceleration then taken from the
   skeleton, so that a summary run and a full run report the same numbers.

The state at a kink is ``P^L`` times the state at the one before: the exact
grid. The per-chunk code reaches a kink through block starts, binary powers
and a last step of ``T_k - T_(k-1)`` (which differs from ``h`` by up to
``k eps h``), so a batched run's histories differ from an unbatched one's at
round-off; its switches are the same ones, at instants that agree to far
below 1e-13 s. Runs whose kinks are not equally spaced on the grid (features,
the paper's bumps) never batch and are unchanged.
"""

from __future__ import annotations

import math

import numpy as np

from .propagators import WORK_BUFFERS
from .switching import hermite_minimum, may_dip

MIN_BATCH = 2
"""Fewest equal intervals worth a batch."""
MAX_INTERVAL = 4096
"""Longest interval batched, internal steps (longer ones cost little per step anyway)."""
MAX_TABLE_BYTES = 8 * 2**20
"""Largest detection or observation table of one interval; beyond it, no batch."""
MAX_WINDOW = 4096
"""Most intervals in one batch (bounds the work arrays: a few MB)."""
VALUES, RATES, BODY = slice(0, 2), slice(2, 4), 4


class KinkTables:
    """``G``, ``R G``, ``R_L`` and (full runs) ``O_L`` of one contact state and interval.

    Parameters
    ----------
    propagator : DensePropagator
        The contact state's propagator (its ``P`` and detection rows).
    length : int
        ``L``, internal steps per interval.
    offset : int
        Internal steps from an interval's start to its first output instant
        (``0 .. stride - 1``).
    observation : ndarray (w, m) or None
        The recorder's observation rows (None: a summary run).
    """

    def __init__(self, propagator, length, offset, observation):
        m = propagator.dimension
        rows = propagator.rows
        self.length, self.offset, self.width = length, offset, rows.shape[0]
        self.interval_map = propagator.power(length)
        self.end_rows = np.ascontiguousarray((rows @ self.interval_map).T)   # (m, r)
        stack = propagator._row_powers(rows, 0, 1, length)                  # (L, r, m)
        self.rows = np.ascontiguousarray(stack.reshape(-1, m).T)             # (m, L r)
        self.outputs = None
        if observation is not None:
            count = len(range(offset, length, propagator.stride))
            stack = propagator._row_powers(observation, offset, propagator.stride, count)
            self.outputs = np.ascontiguousarray(stack.reshape(-1, m).T)      # (m, count w)
            self.output_count = count

    def nbytes(self):
        """Bytes held (for the set-up cache's budget)."""
        arrays = [self.interval_map, self.end_rows, self.rows]
        if self.outputs is not None:
            arrays.append(self.outputs)
        return sum(a.nbytes for a in arrays)

    @staticmethod
    def fits(propagator, length, observation):
        """True when the tables of an interval of ``length`` steps stay within
        :data:`MAX_TABLE_BYTES` each."""
        m = propagator.dimension
        if 8 * m * length * propagator.rows.shape[0] > MAX_TABLE_BYTES:
            return False
        return observation is None or \
            8 * m * math.ceil(length / propagator.stride) * observation.shape[0] \
            <= MAX_TABLE_BYTES


class KinkBatcher:
    """The batches of one run of the event integrator (module docstring).

    Parameters
    ----------
    integrator : EventExact
        The run's integrator (its propagators, tables, tracker and recorder rules).
    indices : ndarray of int
        Internal grid index of each kink of the run, -1 for one off the grid.
    road : ndarray (kinks, 2 (d + 1))
        The road data of each kink: ``r, r', r''`` (and the third derivative on a road
        of degree ``d = 3``) of both wheels (right limits).
    last : int
        Internal grid index of the run's end.
    max_chunk : int
        The integrator's longest chunk (a whole batch grows its chunk, as a chunk
        without a switch does).
    """

    def __init__(self, integrator, indices, road, last, max_chunk):
        self.integrator = integrator
        self.max_chunk = max_chunk
        self.indices = indices
        self.road = road
        self.last = last
        self.window = 64
        self.intervals = 0          # batched, for the record

    def batch(self, recorder, z, k, position):
        """Batch the equal intervals from kink ``position`` - 1 (or the start) at grid
        index ``k``, state ``z``.

        Returns
        -------
        (z, k, count)
            The state and grid index at the last batched kink (its right limit,
            its road data set) and the number of kinks passed; ``count = 0``: no
            batch, ``z`` and ``k`` unchanged.
        """
        integrator = self.integrator
        if position + MIN_BATCH > len(self.indices):
            return z, k, 0
        first = int(self.indices[position])
        length = first - k
        sub = integrator.substeps
        if first < 0 or not 1 <= length <= MAX_INTERVAL or length % sub \
                or length - 1 > integrator._chunk:
            return z, k, 0
        most = max(1, min(len(self.indices) - position, integrator._chunk // length,
                          self.window, MAX_WINDOW))
        window = self.indices[position:position + most]
        expected = k + length * np.arange(1, window.size + 1)
        same = (window == expected) & (window < self.last)
        count = int(np.argmin(same)) if not same.all() else window.size
        if count < MIN_BATCH:
            return z, k, 0
        state = integrator.tracker.state
        propagator = integrator._propagator(state)
        observation = integrator._observation(state) if integrator._histories else None
        if not KinkTables.fits(propagator, length, observation):
            return z, k, 0
        offset = (-k) % sub
        states, contacts, count = self._chain(z, state, length, offset, position, count)
        if count == 0:
            return z, k, 0
        tables = {s: integrator._kink_tables(s, length, offset) for s in set(contacts)}
        skeleton, ends = self._skeleton(states, contacts, tables, count, length)
        accepted = self._screen(skeleton, ends, contacts, count, length) \
            if integrator.system.separation else count
        self._adapt(accepted, count, position)
        if accepted == 0:
            return z, k, 0
        for i in range(accepted):  # the contact changes at the kinks passed, in order
            before, after = contacts[i], contacts[i + 1]
            for wheel in range(2):
                if before[wheel] != after[wheel]:
                    integrator.tracker.flip((k + (i + 1) * length) * integrator.h, wheel)
        self._record(recorder, states, skeleton, contacts, tables, k, accepted, length)
        if accepted == count:
            integrator._chunk = min(self.max_chunk, 4 * integrator._chunk)
        self.intervals += accepted
        return states[accepted].copy(), k + accepted * length, accepted

    def _chain(self, z, state, length, offset, position, count):
        """``Z[0] = z``, ``Z[i+1] = G Z[i]`` with kink ``position + i``'s road data, and
        the contact state of each interval and after the last kink: the contact law at
        each kink's right limit, where it is decisive (a signed verifying value beyond
        twice the switch tolerance from zero; a wheel whose value has the other sign
        switches there). The chain stops before an interval whose end kink is not
        decisive (the per-chunk code resolves it). Returns ``(Z, contacts, count)``."""
        integrator = self.integrator
        states = WORK_BUFFERS.array("kink states", (count + 1, z.size))
        states[0] = z
        layout = integrator.layout
        road = slice(layout.road_data(0).start, layout.road_data(1).stop)
        data = self.road[position:position + count]
        rows = integrator._verify_rows
        margin = 2.0 * integrator._tolerance
        separation = integrator.system.separation
        contacts = [state]
        interval_map = integrator._kink_tables(state, length, offset).interval_map
        for i in range(count):
            np.dot(interval_map, states[i], out=states[i + 1])
            states[i + 1, road] = data[i]
            if not separation:
                contacts.append(state)
                continue
            values = rows @ states[i + 1]
            signed = (values[0] if state[0] else -values[0],
                      values[1] if state[1] else -values[1])
            if abs(signed[0]) <= margin or abs(signed[1]) <= margin:
                return states, contacts[:i + 1], i
            if signed[0] < 0.0 or signed[1] < 0.0:
                state = (1 - state[0] if signed[0] < 0.0 else state[0],
                         1 - state[1] if signed[1] < 0.0 else state[1])
                interval_map = integrator._kink_tables(state, length, offset).interval_map
            contacts.append(state)
        return states, contacts, count

    def _skeleton(self, states, contacts, tables, count, length):
        """The detection rows at every point of the intervals, in time order, shape
        ``(count L + 1, r)`` (the last row: the last kink's right limit), and their left
        limits at the kinks ``(count, r)``; each interval with its own contact state's
        rows (one product per state)."""
        width = next(iter(tables.values())).width
        skeleton = WORK_BUFFERS.array("kink skeleton", (count * length + 1, width))
        ends = WORK_BUFFERS.array("kink ends", (count, width))
        blocks = skeleton[:count * length].reshape(count, length * width)
        if len(set(contacts[:count])) == 1:
            state = contacts[0]
            np.matmul(states[:count], tables[state].rows, out=blocks)
            np.matmul(states[:count], tables[state].end_rows, out=ends)
        else:
            for state, members in _groups(contacts[:count]).items():
                chosen = states[members]
                blocks[members] = chosen @ tables[state].rows
                ends[members] = chosen @ tables[state].end_rows
        skeleton[-1] = self.integrator._propagator(contacts[count]).rows @ states[count]
        return skeleton, ends

    def _screen(self, skeleton, ends, contacts, count, length):
        """Intervals from the first that pass the screen (module docstring), a count;
        each interval's values signed by its own contact state.

        An interval passes when every signed value at its points and its end exceeds
        the switch tolerance, the contact law keeps the state at its end kink (with
        twice the tolerance), and no step can dip: the per-chunk code's early-out
        bound holds, or else none of its steps passes that code's dip test (the rate
        falling then rising, :func:`~galerkin.integrators.switching.may_dip`, and the
        cubic Hermite interpolant's minimum within the tolerance of zero) - the steps
        the per-chunk code would examine on the exact solution. Its tests on the same
        points, with the tolerance as a margin for the round-off between the two
        computations."""
        integrator = self.integrator
        margin, span = integrator._tolerance, integrator.h
        bound = (4.0 / 27.0) * span * 2.0
        points = skeleton[:count * length].reshape(count, length, -1)
        right = skeleton[length::length]                 # right limits at the end kinks
        signs = np.array([[1.0 if c else -1.0 for c in state] for state in contacts])
        passed = np.ones(count, dtype=bool)
        for j in range(2):
            sign = signs[:count, j]
            values = np.empty((count, length + 1))       # points 0 .. L (L: left limit)
            values[:, :length] = points[:, :, j]
            values[:, length] = ends[:, j]
            values *= sign[:, None]
            rates = np.empty((count, length + 1))
            rates[:, :length] = points[:, :, 2 + j]
            rates[:, length] = ends[:, 2 + j]
            rates *= sign[:, None]
            ending = values[:, 1:].min(axis=1)
            least = np.minimum(ending, values[:, 0])
            rate = np.abs(rates).max(axis=1)
            passed &= ending > margin
            # the contact law at the kink's right limit (in the state after it) keeps
            # the state, with the margin (ContactTracker.resolve flips below -margin, or
            # within it when falling)
            passed &= signs[1:count + 1, j] * right[:, j] > 2.0 * margin
            doubtful = passed & ~(least - margin >= bound * rate)
            if doubtful.any():
                passed[doubtful] &= ~self._may_dip(values[doubtful], rates[doubtful], span,
                                                   margin)
        return count if passed.all() else int(np.argmin(passed))

    @staticmethod
    def _may_dip(values, rates, span, margin):
        """Per interval (rows of signed ``values`` and ``rates`` at its points): whether
        some step passes the per-chunk code's dip test, within ``margin``."""
        f0, f1, d0, d1 = values[:, :-1], values[:, 1:], rates[:, :-1], rates[:, 1:]
        near = may_dip(f0, d0, f1, d1) & (
            np.minimum(f0, f1) - margin < (4.0 / 27.0) * span * (np.abs(d0) + np.abs(d1)))
        dips = np.zeros(values.shape[0], dtype=bool)
        if near.any():
            _, lowest = hermite_minimum(f0[near], d0[near], f1[near], d1[near], span)
            rows = np.nonzero(near)[0]
            dips[rows[lowest < margin]] = True
        return dips

    def _adapt(self, accepted, count, position):
        """The next window: fourfold after a whole batch, else twice what was accepted (at
        least two), so that a batch that fails early costs little - a screen of two
        intervals against the per-chunk code's interval that follows."""
        if accepted == count:
            self.window = 4 * self.window
        else:
            self.window = max(MIN_BATCH, 2 * accepted)

    def _record(self, recorder, states, skeleton, contacts, tables, k, count, length):
        """The outputs of the first ``count`` intervals (module docstring), in runs of one
        contact state (an output at a kink: the state after it)."""
        integrator = self.integrator
        sub = integrator.substeps
        step = sub - k % sub                             # the first output after k
        end = count * length
        first_index = (k + step) // sub
        outputs = (end - step) // sub + 1
        detected = skeleton[step:end + 1:sub]
        # the state of each output: interval p // L's (the last kink's: the state after it)
        positions = np.arange(step, end + 1, sub)
        owner = np.minimum(positions // length, count)
        runs = _runs(owner, contacts)
        if not integrator._histories:
            for a, b, state in runs:
                recorder.record_detected(slice(first_index + a, first_index + b),
                                         detected[a:b, VALUES], detected[a:b, BODY], state)
            return
        rows = recorder.table_rows(first_index, outputs)
        width = rows.shape[1]
        table = tables[contacts[0]]                      # the state of interval 0
        per, offset = table.output_count, table.offset
        one_state = len(set(contacts[:count + 1])) == 1
        if one_state and offset == 0:
            # interval 0's outputs after its start, the middle intervals, the last kink
            outputs_rows = table.outputs
            np.matmul(states[0], outputs_rows[:, width:], out=rows[:per - 1].reshape(-1))
            if count > 1:
                np.matmul(states[1:count], outputs_rows,
                          out=rows[per - 1:per - 1 + (count - 1) * per].reshape(count - 1, -1))
            np.matmul(states[count], outputs_rows[:, :width], out=rows[-1])
        elif one_state:
            np.matmul(states[:count], table.outputs, out=rows.reshape(count, per * width))
        else:
            # each interval's outputs with its own state's rows, gathered, then placed
            block = WORK_BUFFERS.array("kink outputs", (count, per * width))
            for state, members in _groups(contacts[:count]).items():
                block[members] = states[members] @ tables[state].outputs
            flat = block.reshape(count * per, width)
            if offset == 0:
                rows[:-1] = flat[1:]
                rows[-1] = integrator._observation(contacts[count]) @ states[count]
            else:
                rows[:] = flat
        integrator._detected_columns(rows, detected.T)
        for a, b, state in runs:
            recorder.record_rows(slice(first_index + a, first_index + b), None, state)


def _groups(contacts):
    """``{state: indices}`` of the intervals in each contact state."""
    groups = {}
    for i, state in enumerate(contacts):
        groups.setdefault(state, []).append(i)
    return {state: np.array(members) for state, members in groups.items()}


def _runs(owner, contacts):
    """``[(first, stop, state)]``: the runs of outputs (``owner``: each output's interval,
    non-decreasing) whose intervals' contact states agree."""
    last = int(owner[-1]) if len(owner) else 0
    starts = [0] + [i for i in range(1, last + 1) if contacts[i] != contacts[i - 1]]
    bounds = np.searchsorted(owner, starts + [last + 1], side="left")
    return [(int(a), int(b), contacts[i]) for a, b, i in zip(bounds[:-1], bounds[1:], starts)
            if b > a]


__all__ = ["KinkTables", "KinkBatcher", "MIN_BATCH", "MAX_INTERVAL", "MAX_TABLE_BYTES"]
