"""Event-located exact propagation (the default integrator).

Between two events - a jump of a road slope (known in advance) or a contact
switch (located) - the coupled system is linear and time-invariant and the
road heights are quadratic in time. Augmenting the state with the road's
Taylor data makes it autonomous:

    z = [q, q', 1, r_1, r_1', r_1'', r_2, r_2', r_2''],   z' = A(s) z,

with ``(r_j'')' = 0`` (the layout and ``A(s)``: :mod:`galerkin.augmented`).
So ``z(t + tau) = expm(A(s) tau) z(t)`` exactly (up to
round-off in the matrix exponential, which, unlike an eigendecomposition,
is unaffected by the rigid-body Jordan blocks of the state (0, 0)).

Stepping: the propagator of one internal step ``h = dt / substeps`` and its
powers are computed once per contact state, and blocks of steps are taken
with one matrix product. ``substeps`` is chosen so that ``omega_max h <=
pi / 4`` (``omega_max``: the largest eigenvalue modulus of the system), so
that a brief excursion of a verifying value cannot hide between two samples.

Switch detection: on each step the verifying values ``Qbar_j`` and their
exact rates are known at both ends; a switch is flagged if the end value has
the triggering sign, or if the cubic Hermite interpolant dips across zero and
the exact solution confirms it (the rules shared with ``event-implicit``:
:mod:`galerkin.integrators.switching`). The instant is then found by Brent's
method on the exact solution, to about 1e-15 s.

Road-slope jumps are stepped to exactly; there the road data are reset from
the profile and any wheel whose verifying value jumped across zero switches
at that instant.

Chattering (a wheel switching more than ``CHATTER_COUNT`` times within
``CHATTER_WINDOW`` s, which needs ``Qbar = 0`` and ``dQbar/dt = 0`` together)
raises :class:`~galerkin.errors.ChatteringError`.
"""

from __future__ import annotations

import math

import numpy as np
import scipy.linalg as la
from scipy.optimize import brentq

from ..augmented import AugmentedLayout, augmented_matrix, verifying_rows
from ..errors import ParameterError
from .base import Integrator
from .common import ContactTracker, Progress
from .switching import StepEnds, earliest_switch, hermite_dips

MAX_SUBSTEPS = 256
BLOCK_FLOATS = 4_000_000  # memory budget of the stacked propagator powers
MAX_BLOCK = 512  # steps per block
POWERS_FLOPS = 20_000_000
ROOT_RTOL = 4.0 * np.finfo(float).eps


class EventExact(Integrator):
    """Exact propagation between located events; see the module docstring.

    Parameters
    ----------
    substeps : int or None
        Internal steps per output step; ``None`` chooses from ``omega_max``.
    """

    name = "event"

    def __init__(self, system, initial, progress=False, substeps=None):
        super().__init__(system, initial, progress)
        self.layout = AugmentedLayout(system.size)
        self.m = self.layout.dimension
        self.dt = system.scenario.run.time_step
        self._matrices = {}
        self._verify_rows = verifying_rows(system)  # Qbar_j = c_j . z
        self.omega_max = self._largest_rate()
        if substeps is None:
            substeps = max(1, math.ceil(self.dt * self.omega_max / (math.pi / 4)))
            substeps = min(substeps, MAX_SUBSTEPS)
        elif isinstance(substeps, bool) or not isinstance(substeps, int) \
                or not 1 <= substeps <= 100000:
            raise ParameterError("substeps", substeps, "an integer from 1 to 100000")
        self.substeps = int(substeps)
        self.h = self.dt / self.substeps
        self._tolerance = 1e-9 * max(float(np.max(np.abs(initial.tyre_forces))), 1.0)

    def settings(self):
        return {"integrator": self.name, "output_step_s": self.dt,
                "substeps": self.substeps, "internal_step_s": self.h,
                "omega_max_rad_s": self.omega_max,
                "root_finding": "Brent on the exact solution, rtol 4 eps"}

    # -- the augmented linear system ------------------------------------
    def _system_matrix(self, state):
        """``A(s)`` and ``c A(s)`` for contact state ``s`` (cached)."""
        if state in self._matrices:
            return self._matrices[state]
        matrix = augmented_matrix(self.system, state)
        entry = {"A": matrix, "rate_rows": self._verify_rows @ matrix}
        self._matrices[state] = entry
        return entry

    def _largest_rate(self):
        states = {(1, 1), (0, 0)} & set(self.system.states) or {(1, 1)}
        largest = 0.0
        first_order = self.layout.first_order
        for state in states:
            dynamic = self._system_matrix(state)["A"][first_order, first_order]
            largest = max(largest, float(np.max(np.abs(la.eigvals(dynamic)))))
        return largest

    def _block(self, state):
        """Stacked powers ``[Phi, Phi^2, .., Phi^B]`` of the internal step."""
        entry = self._system_matrix(state)
        if "powers" not in entry:
            phi = la.expm(entry["A"] * self.h)
            # the powers cost count * m^3 flops per contact state: keep that
            # near POWERS_FLOPS, so that large systems step one at a time
            count = int(max(1, min(MAX_BLOCK, BLOCK_FLOATS // (self.m * self.m),
                                   POWERS_FLOPS // self.m**3)))
            powers = np.empty((count, self.m, self.m))
            powers[0] = phi
            filled = 1
            while filled < count:  # doubling: [P^(k+1) .. P^(2k)] = P^k [P^1 .. P^k]
                take = min(filled, count - filled)
                powers[filled:filled + take] = powers[filled - 1] @ powers[:take]
                filled += take
            entry["phi"] = phi
            entry["powers"] = powers.reshape(count * self.m, self.m)
            entry["count"] = count
        return entry

    def _propagate(self, state, z, tau):
        return la.expm(self._system_matrix(state)["A"] * tau) @ z

    # -- the main loop -----------------------------------------------------
    def run(self, recorder):
        system, m, h = self.system, self.m, self.h
        profile = system.scenario.profile
        sub = self.substeps
        last = (recorder.times.size - 1) * sub  # internal index of the end
        end_time = last * h
        kinks = [t for t in profile.kink_times() if t < end_time * (1 + 1e-15)]
        z = np.zeros(m)
        z[self.layout.positions] = self.initial.coordinates
        z[self.layout.constant] = 1.0
        self.layout.set_road(z, profile.polynomial(0.0))
        self.tracker = ContactTracker((1, 1))
        self._resolve(0.0, z)  # a bump may start at t = 0 with a jump of Qbar
        self._record(recorder, 0, z)
        t, k, on_grid = 0.0, 0, True
        progress = Progress("event integrator", last, self.progress)
        while k < last or not on_grid:
            next_kink = kinks[0] if kinks else math.inf
            kink_index = next_kink / h
            kink_on_grid = kinks != [] and abs(kink_index - round(kink_index)) <= 1e-9
            if on_grid:
                # internal grid points strictly before the next kink
                steps_free = last - k
                if next_kink < math.inf:
                    limit = round(kink_index) if kink_on_grid else math.floor(kink_index)
                    steps_free = min(steps_free, limit - k - (1 if kink_on_grid else 0))
                if steps_free >= 1:
                    z, k, t, on_grid = self._advance_block(recorder, z, k, steps_free)
                    progress.update(k)
                    continue
            # single (possibly partial) step to the next grid point or kink
            grid_next = (k + 1) * h if on_grid else (math.floor(t / h + 1e-9) + 1) * h
            if kink_on_grid and next_kink < math.inf:
                next_kink = round(kink_index) * h
            target = min(grid_next, next_kink)
            z_new = self._propagate(self.tracker.state, z, target - t)
            root = self._first_switch(z, z_new, target - t)
            if root is not None:
                theta, wheel = root
                z = self._propagate(self.tracker.state, z, theta) if theta > 0 else z
                self._switch(t + theta, wheel, z)
                t, k, on_grid = self._snap(recorder, z, t + theta, k)
                continue
            z, t = z_new, target
            if target == next_kink:
                kinks.pop(0)
                self.layout.set_road(z, profile.polynomial(t))
                self._resolve(t, z)
            grid_index = t / h
            if abs(grid_index - round(grid_index)) <= 1e-9:
                k, t, on_grid = int(round(grid_index)), round(grid_index) * h, True
                if k % sub == 0:
                    self._record(recorder, k // sub, z)
            else:
                on_grid = False
        progress.close()
        return self.tracker.switches

    def _advance_block(self, recorder, z, k, steps_free):
        """Take up to ``steps_free`` internal steps from grid index ``k``."""
        entry = self._block(self.tracker.state)
        count = min(entry["count"], steps_free)
        block = (entry["powers"][:count * self.m] @ z).reshape(count, self.m)
        trigger = self._first_trigger(z, block)
        accepted = count if trigger is None else trigger
        if accepted:
            indices = k + np.arange(1, accepted + 1)
            on_output = np.flatnonzero(indices % self.substeps == 0)
            if on_output.size:
                # output instants of a block are consecutive: record a slice
                first = int(indices[on_output[0]]) // self.substeps
                self._record(recorder, slice(first, first + on_output.size),
                             block[on_output])
        if trigger is None:
            k += count
            return block[-1], k, k * self.h, True
        start = z if trigger == 0 else block[trigger - 1]
        k += trigger
        t = k * self.h
        located = self._locate(start, block[trigger], self.h)
        if located is None:  # pragma: no cover - _first_trigger confirmed it
            raise RuntimeError(f"internal error: switch at t = {t:.12g} s not located")
        theta, wheel = located
        z_root = self._propagate(self.tracker.state, start, theta) if theta > 0 else start
        self._switch(t + theta, wheel, z_root)
        t, k, on_grid = self._snap(recorder, z_root, t + theta, k)
        return z_root, k, t, on_grid

    def _snap(self, recorder, z, t, k):
        """After a switch at ``t``: put ``t`` on the internal grid if it is there.

        A switch within 1e-9 internal steps of a grid point is taken to be at
        it (a shift below 1e-13 s of the state's clock; the switch record keeps
        the located instant). A grid point reached this way that is an output
        instant is recorded, in the new state.
        """
        index = t / self.h
        nearest = int(round(index))
        if abs(index - nearest) > 1e-9:
            return t, k, False
        if nearest > k and nearest % self.substeps == 0:
            self._record(recorder, nearest // self.substeps, z)
        return nearest * self.h, max(k, nearest), True

    # -- detection and location (shared rules: galerkin.integrators.switching) --
    def _signed(self, values):
        """Verifying values signed so that a negative value triggers a switch."""
        return values * self.tracker.sign

    def _first_trigger(self, z, block, span=None):
        """Index of the first step in ``block`` (from ``z``) that holds a switch.

        A step holds a switch when a signed verifying value ends negative, or
        when its cubic Hermite interpolant dips below zero and the exact
        solution at the dip confirms it.
        """
        if not self.system.separation:
            return None
        span = self.h if span is None else span
        entry = self._system_matrix(self.tracker.state)
        points = np.vstack([z, block])
        f = self._signed(points @ self._verify_rows.T)
        d = self._signed(points @ entry["rate_rows"].T)
        steps = StepEnds(f[:-1], d[:-1], f[1:], d[1:], span)
        ends = steps.ends_negative()
        dips = hermite_dips(steps) & ~ends
        for i in np.flatnonzero((ends | dips).any(axis=1)):
            if ends[i].any():
                return int(i)
            step = StepEnds(f[i], d[i], f[i + 1], d[i + 1], span)
            for j in np.flatnonzero(dips[i]):
                if self._confirmed_dip(points[i], step, j) is not None:
                    return int(i)
        return None

    def _confirmed_dip(self, z, step, wheel):
        """Time in the step (from ``z``, :class:`StepEnds` ``step``) where the exact
        signed value of ``wheel`` is negative at the Hermite interpolant's minimum,
        or None."""
        u, value = step.hermite_minimum(wheel)
        u = float(u)
        if not (value < 0.0 and 0.0 < u < 1.0):
            return None
        theta = u * step.span
        exact = self._signed(self._verify_rows @ self._propagate(self.tracker.state, z, theta))
        return theta if exact[wheel] < 0.0 else None

    def _locate(self, z, z_end, span):
        """Earliest switch in ``[0, span]`` from ``z``: ``(theta, wheel)``, or None."""
        entry = self._system_matrix(self.tracker.state)
        step = StepEnds.signed((self._verify_rows @ z, entry["rate_rows"] @ z),
                               (self._verify_rows @ z_end, entry["rate_rows"] @ z_end),
                               self.tracker.sign, span)

        def locate(wheel):
            """Brent's method on the exact solution, bracketed by the step end or
            the confirmed dip."""
            def signed(theta):
                return self._signed(self._verify_rows @ self._propagate(
                    self.tracker.state, z, theta))[wheel]
            if step.end_value[wheel] < 0.0:
                hi = span
            elif step.start_value[wheel] >= 0.0:
                hi = self._confirmed_dip(z, step, wheel)
            else:
                hi = None
            if hi is None:
                return None
            lo = 0.0
            if step.start_value[wheel] <= 0.0:
                lo = self._positive_point(signed, hi)
            return 0.0 if lo is None else brentq(
                signed, lo, hi, xtol=1e-15, rtol=ROOT_RTOL, maxiter=200)

        return earliest_switch(locate)

    @staticmethod
    def _positive_point(signed, hi):
        """A point in (0, hi) where ``signed > 0``, or None (switch back at once)."""
        for fraction in np.linspace(0.0, 1.0, 33)[1:-1]:
            if signed(fraction * hi) > 0.0:
                return fraction * hi
        return None

    def _first_switch(self, z, z_end, span):
        """``(theta, wheel)`` of the first switch in a single step, or None."""
        if self._first_trigger(z, z_end[None, :], span) is None:
            return None
        return self._locate(z, z_end, span)

    # -- state changes ------------------------------------------------------
    def _switch(self, t, wheel, z):
        """Flip the contact of ``wheel`` at ``t``, then make the state consistent."""
        self.tracker.flip(t, wheel)
        self._resolve(t, z)

    def _resolve(self, t, z):
        """Switch every wheel whose verifying value has the wrong sign at ``t``."""
        if not self.system.separation:
            return
        values = self._verify_rows @ z
        self.tracker.resolve(
            t, values, self._system_matrix(self.tracker.state)["rate_rows"] @ z,
            self._tolerance,
            rates_for_state=lambda state: self._system_matrix(state)["rate_rows"] @ z)

    def _record(self, recorder, index, z):
        points = np.atleast_2d(z)
        layout = self.layout
        # only the acceleration rows of z' = A z are needed
        accelerations = points @ self._system_matrix(self.tracker.state)["A"][
            layout.velocities].T
        recorder.record(index, points[:, layout.positions], points[:, layout.velocities],
                        accelerations, self.tracker.state)

