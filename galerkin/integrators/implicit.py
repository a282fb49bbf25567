"""Event-located generalized-alpha integration, for large and stiff (FE) systems.

The exact propagation of :mod:`galerkin.integrators.event` needs dense matrix
exponentials of the whole system and steps that resolve its fastest mode;
a finite-element road has thousands of coordinates and spurious modes up to
1e6-1e7 rad/s, so it is propagated here by the generalized-alpha method
(Chung and Hulbert 1993) with sparse factorisations instead:

* second order; the spectral radius at infinite frequency ``rho_inf`` sets
  the numerical damping of the unresolved high modes: 1 gives none (the
  trapezoidal rule), smaller values damp them (0.8-0.9 is common);
* steps stop exactly at every road-slope jump, where the accelerations are
  made consistent with the new road data;
* a contact switch is flagged on a step when the end value has the
  triggering sign, or the cubic Hermite interpolant of ``Qbar`` (values and
  rates at both ends) dips across zero; its instant is the interpolant's
  first downward root, and the step is re-taken to that instant before the
  state is flipped (the rules shared with ``event``:
  :mod:`galerkin.integrators.switching`). Switch instants are second order in the step once the
  step resolves the modes that the tyre damper sees; modes far above
  ``1/h`` (the FE road's, or a sine basis at large N) are not resolved and
  leave an offset of about one step (measured: 1.1e-4 s at dt = 1e-4 s for
  the complete basis at N = 320 and the FE road; ``verification/study_spatial.py``).

Runs of regular steps (no road-slope jump in them) are taken as blocks by
:class:`~galerkin.integrators.implicit_kernel.AlphaSteps` (five compiled calls
per step, operators prepared once per step size) and scanned for switches
at once; the first step of a block that the rule above flags is then
treated as here, step by step. The scan skips only the root search of
wheels whose interpolant stays clearly above zero (:data:`CLEAR_MARGIN`), so
it flags the same steps as checking each step by itself.

The step is fixed, ``h = dt / substeps``, and the resolution guard judges
it (:mod:`galerkin.resolution`); without ``substeps`` the integrator takes
the fewest that the guard calls ok.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg as la
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from ..cost import IntegratorCost
from ..errors import ParameterError
from ..profiles.base import taylor_road
from ..resolution import step_decision
from .base import Integrator
from .common import ContactTracker, Progress
from .implicit_kernel import AlphaCoefficients, AlphaSteps
from .switching import (StepEnds, earliest_switch, hermite_coefficients, hermite_minimum,
                        interpolated_switch, may_dip)

CLEAR_MARGIN = 1e-6
"""A wheel whose Hermite interpolant stays above ``CLEAR_MARGIN`` times the
size of its coefficients over the step cannot have a root that
:func:`~galerkin.integrators.switching.first_downward_root` accepts (its
round-off is ~1e-9 of that size), so the block scan skips its root search."""


def first_switch_in_block(values, rates, span, prune=True):
    """``(j, theta, wheel)`` of the first switch in a block of equal steps, or None.

    Parameters
    ----------
    values, rates : ndarray, shape (k + 1, 2)
        Signed verifying values ``f`` (N) and rates (N/s) at the step ends.
    span : float
        Step length, s.
    prune : bool
        Skip the root search of wheels that may dip but whose interpolant stays
        above :data:`CLEAR_MARGIN` times its coefficients (it finds nothing
        there); False searches every candidate (the same answer, slower).

    Returns
    -------
    tuple or None
        Step index ``j``, instant ``theta`` (s into step ``j``) and wheel of the
        earliest switch by the rule of ``event-implicit``
        (:func:`~galerkin.integrators.switching.interpolated_switch`, one step
        after the other).
    """
    f0, d0, f1, d1 = values[:-1], rates[:-1], values[1:], rates[1:]
    dips = may_dip(f0, d0, f1, d1)
    candidate = (f1 < 0.0) | dips
    if not candidate.any():
        return None
    if prune and dips.any():
        a1, a2, a3 = hermite_coefficients(f0, d0, f1, d1, span)
        _, lowest = hermite_minimum(f0, d0, f1, d1, span)
        scale = np.abs(f0) + np.abs(a1) + np.abs(a2) + np.abs(a3)
        candidate &= (f1 < 0.0) | (lowest <= CLEAR_MARGIN * scale)
    for j in np.flatnonzero(candidate.any(axis=1)):
        ends = StepEnds(f0[j], d0[j], f1[j], d1[j], span)
        root = earliest_switch(lambda wheel: interpolated_switch(ends, wheel)
                               if candidate[j, wheel] else None)
        if root is not None:
            return int(j), root[0], root[1]
    return None


def _valid_substeps(substeps):
    """True for an ``int`` (not a bool) from 1 to 100000."""
    return not isinstance(substeps, bool) and isinstance(substeps, int) \
        and 1 <= substeps <= 100000


class EventImplicit(Integrator):
    """Generalized-alpha with located events; see the module docstring.

    Parameters
    ----------
    spectral_radius : float
        ``rho_inf`` in [0, 1]; default 0.9. With 1 (no numerical damping) the
        unresolved road modes, which the mass-proportional foundation damping
        barely damps, ring after every damper-force step at a bump edge and
        make ``Qbar`` cross zero several times at each separation (measured:
        8-34 switches instead of 4 on the FE road, and 8 on the complete sine
        basis under the same integrator); 0.9 damps them at about 880 1/s and
        gives the 4 switches of the exact solution for 32-256 elements
        (``verification/study_cross_model.py``).
    substeps : int or None
        Internal steps per output step; None (default): the fewest that make the
        internal step resolve the contact's time scales (the resolution guard,
        :func:`galerkin.resolution.step_decision`).
    """

    name = "event-implicit"
    exact = False
    fixed_step = True
    locates_switches = True
    takes_extra_forcing = True

    @classmethod
    def estimate_cost(cls, system, options, sizes, constants):
        """Per internal step ``a + b n`` (constants ``implicit_step``); no set-up worth
        naming. Without valid ``substeps``, those the guard will choose."""
        substeps = options.get("substeps")
        if not _valid_substeps(substeps):
            substeps = step_decision(system, choose=True)["substeps"]
        internal = sizes.output_steps * substeps
        a, b = constants["implicit_step"]
        return IntegratorCost(integration=internal * (a + b * sizes.road_coordinates),
                              sizes={"internal_steps": internal})

    @classmethod
    def estimate_memory(cls, system, options, sizes, constants):
        """The factorised step matrices: ``implicit_per_d2`` dense ``d x d`` matrices
        (``sparse_per_n`` doubles per coordinate on a sparse road)."""
        if sizes.sparse:
            return 8 * constants["sparse_per_n"] * sizes.road_coordinates
        return 8 * constants["implicit_per_d2"] * sizes.coupled**2

    def __init__(self, system, initial, progress=False, spectral_radius=0.9, substeps=None):
        super().__init__(system, initial, progress)
        if isinstance(spectral_radius, bool) or not isinstance(spectral_radius, (int, float)) \
                or not 0.0 <= spectral_radius <= 1.0:
            raise ParameterError("spectral_radius", spectral_radius, "a number in [0, 1]")
        self._decision = None
        if substeps is None:  # the guard's choice, and its decision on it
            self._decision = step_decision(system, choose=True)
            substeps = self._decision["substeps"]
        elif not _valid_substeps(substeps):
            raise ParameterError("substeps", substeps, "an integer from 1 to 100000")
        rho = float(spectral_radius)
        self.rho = rho
        self.alpha_m = (2.0 * rho - 1.0) / (rho + 1.0)
        self.alpha_f = rho / (rho + 1.0)
        self.gamma = 0.5 - self.alpha_m + self.alpha_f
        self.beta = 0.25 * (1.0 - self.alpha_m + self.alpha_f) ** 2
        self.substeps = substeps
        self.dt = system.scenario.run.time_step
        self.h = self.dt / substeps
        self._regular_steps = None
        self._mass_solve = self._factor(system.mass)
        self._tolerance = 1e-9 * max(float(np.max(np.abs(initial.tyre_forces))), 1.0)

    def resolution(self):
        """The guard's decision on the internal step ``h = dt / substeps``."""
        return self._decision or step_decision(self.system, self.substeps)

    def settings(self):
        return {"integrator": self.name, "method": "generalized-alpha (Chung-Hulbert 1993)",
                "spectral_radius_infinity": self.rho, "output_step_s": self.dt,
                "substeps": self.substeps, "internal_step_s": self.h,
                "switch_location": "first downward root of the cubic Hermite interpolant"}

    def _factor(self, matrix):
        if sp.issparse(matrix):
            return spla.splu(sp.csc_matrix(matrix)).solve
        factor = la.lu_factor(matrix)
        return lambda rhs: la.lu_solve(factor, rhs)

    def _coefficients(self, step):
        return AlphaCoefficients(self.alpha_m, self.alpha_f, self.beta, self.gamma, step)

    @property
    def _regular(self):
        """The stepper of the regular step ``h`` (built on first use)."""
        if self._regular_steps is None:
            self._regular_steps = AlphaSteps(self.system, self._coefficients(self.h))
        return self._regular_steps

    # -- dynamics -----------------------------------------------------------
    def _road(self, polynomial, tau):
        """Road heights and rates ``tau`` after the polynomial's origin."""
        height, rate, _ = taylor_road(polynomial, tau)
        return height, rate

    def _acceleration(self, state, q, v, polynomial, tau, origin=0.0):
        """``q''`` from the equations at road time ``tau`` (the instant ``origin + tau``)."""
        damping, stiffness = self.system.operators(state)
        height, rate = self._road(polynomial, tau)
        load = self.system.forcing(state, height, rate, time=origin + tau)
        return self._mass_solve(load - damping @ v - stiffness @ q)

    def _step(self, state, q, v, a, polynomial, tau, step, origin=0.0):
        """One generalized-alpha step of size ``step`` from road time ``tau`` (copies);
        ``origin`` (s) is the road polynomial's (the instant is ``origin + tau``)."""
        stepper = self._regular if step == self.h else AlphaSteps(
            self.system, self._coefficients(step), block=1)
        qs, vs, accelerations = stepper.advance(state, q, v, a, polynomial, [tau], origin)
        return qs[1].copy(), vs[1].copy(), accelerations[1].copy()

    def _verifying(self, q, v, a, polynomial, tau):
        """``Qbar`` and its rate for every wheel."""
        system = self.system
        height, rate, curvature = taylor_road(polynomial, tau)
        g = system.tyre_gradient
        values = system.tyre_stiffness * (g @ q + height) + system.tyre_damping * (g @ v + rate)
        rates = system.tyre_stiffness * (g @ v + rate) + system.tyre_damping * (g @ a + curvature)
        return values, rates

    # -- main loop ------------------------------------------------------------
    def run(self, recorder):
        system, h, sub = self.system, self.h, self.substeps
        profile = system.scenario.profile
        last = (recorder.times.size - 1) * sub
        kinks = [t for t in profile.kink_times() if t < last * h * (1 + 1e-15)]
        q = self.initial.coordinates.copy()
        v = np.zeros_like(q)
        a = np.zeros_like(q)
        origin, polynomial = 0.0, profile.polynomial(0.0)
        tracker = ContactTracker((1, 1))
        if system.separation:  # a bump may start at t = 0 with a jump of Qbar
            a = self._acceleration(tracker.state, q, v, polynomial, 0.0)
            values, rates = self._verifying(q, v, a, polynomial, 0.0)
            tracker.resolve(0.0, values, rates, self._tolerance)
            a = self._acceleration(tracker.state, q, v, polynomial, 0.0)
        recorder.append(0, q, v, a, tracker.state)
        t, k = 0.0, 0
        progress = Progress("event-implicit integrator", last, self.progress)
        while k < last:
            grid_next = (k + 1) * h
            regular = self._regular_count(k, kinks, last) if t == k * h else 0
            if regular:
                # a run of regular steps, taken as one block and scanned for switches
                q, v, a, switch = self._block(recorder, tracker, q, v, a, polynomial,
                                              origin, k, min(regular, self._regular.block))
                if switch is None:
                    k += min(regular, self._regular.block)
                    t = k * h
                    progress.update(k)
                    continue
                taken, theta, wheel = switch
                k += taken
                t, grid_next = k * h, (k + 1) * h
                root = theta, wheel
            else:
                # one step by itself: to or from a road-slope jump
                target, kink_at_target = grid_next, False
                if kinks and kinks[0] <= grid_next + 1e-9 * h:
                    kink_at_target = True
                    if kinks[0] < grid_next - 1e-9 * h:
                        target = kinks[0]
                step = target - t
                if abs(step - h) <= 1e-9 * h:
                    step = h  # the regular step, whose operators are kept
                q1, v1, a1 = self._step(tracker.state, q, v, a, polynomial, t - origin, step,
                                        origin)
                root = self._first_switch(tracker, (q, v, a), (q1, v1, a1), polynomial,
                                          t - origin, step) if system.separation else None
            if root is not None:
                theta, wheel = root
                if theta > 1e-15:
                    q, v, a = self._step(tracker.state, q, v, a, polynomial, t - origin, theta,
                                         origin)
                    t += theta
                tracker.flip(t, wheel)
                if abs(t - grid_next) <= 1e-9 * h:  # the switch is at the grid point
                    t, k = grid_next, k + 1
                    if k % sub == 0:
                        recorder.append(k // sub, q, v, a, tracker.state)
                continue
            q, v, a, t = q1, v1, a1, target
            if kink_at_target:
                kinks.pop(0)
                origin, polynomial = t, profile.polynomial(t)
                a = self._acceleration(tracker.state, q, v, polynomial, 0.0, origin)
                if system.separation:
                    values, rates = self._verifying(q, v, a, polynomial, 0.0)
                    before = tracker.state
                    tracker.resolve(t, values, rates, self._tolerance)
                    if tracker.state != before:
                        a = self._acceleration(tracker.state, q, v, polynomial, 0.0, origin)
            if target == grid_next:
                k += 1
                if k % sub == 0:
                    recorder.append(k // sub, q, v, a, tracker.state)
        recorder.flush()
        progress.close()
        return tracker.switches

    def _regular_count(self, k, kinks, last):
        """Number of regular steps from grid point ``k``: steps of size ``h`` that
        neither end at nor cross the next road-slope jump (at most ``last - k``)."""
        limit = last - k
        if not kinks:
            return limit
        h, kink = self.h, kinks[0]
        count = min(max(int(kink / h) - k - 2, 0), limit)  # all well before the jump
        while count < limit and kink > (k + count + 1) * h + 1e-9 * h:
            count += 1
        return count

    def _block(self, recorder, tracker, q, v, a, polynomial, origin, k, count):
        """``count`` regular steps from grid point ``k``, recorded up to the first switch.

        Returns ``(q, v, a, switch)``: the state at the last accepted grid point
        (copies) and ``None`` or ``(steps taken, theta, wheel)`` of the step in
        which a wheel switches (the first one; ``theta`` s into it).
        """
        h = self.h
        taus = np.arange(k, k + count) * h - origin
        qs, vs, accelerations = self._regular.advance(tracker.state, q, v, a, polynomial, taus,
                                                      origin)
        switch = None
        if self.system.separation:
            ends = np.append(taus, (k + count) * h - origin)
            switch = self._block_switch(tracker, qs, vs, accelerations, polynomial, ends, h)
        taken = count if switch is None else switch[0]
        self._record_block(recorder, k, qs, vs, accelerations, taken, tracker.state)
        return qs[taken].copy(), vs[taken].copy(), accelerations[taken].copy(), switch

    def _record_block(self, recorder, k, qs, vs, accelerations, taken, state):
        """Record the states after steps ``1 .. taken`` of a block from grid point ``k``
        that fall on the output grid."""
        if not taken:
            return
        sub = self.substeps
        if sub == 1:
            recorder.record(slice(k + 1, k + taken + 1), qs[1:taken + 1], vs[1:taken + 1],
                            accelerations[1:taken + 1], state)
            return
        grid = np.arange(k + 1, k + taken + 1)
        on_output = grid % sub == 0
        if on_output.any():
            rows = 1 + np.flatnonzero(on_output)
            recorder.record(grid[on_output] // sub, qs[rows], vs[rows], accelerations[rows],
                            state)

    def _block_switch(self, tracker, qs, vs, accelerations, polynomial, taus, step):
        """``(j, theta, wheel)`` of the first switch in a block of steps, or None.

        ``qs, vs, accelerations`` (k + 1, n) are the states at the block's step
        ends and ``taus`` (k + 1,) their road times (:func:`first_switch_in_block`).
        """
        values, rates = self._verifying_block(qs, vs, accelerations, polynomial, taus)
        sign = tracker.sign
        return first_switch_in_block(values * sign, rates * sign, step)

    def _verifying_block(self, qs, vs, accelerations, polynomial, taus):
        """``Qbar`` and its rate (k, 2) at the road times ``taus`` (k,) of states (k, n)."""
        system = self.system
        g = system.tyre_gradient.T
        tau = np.asarray(taus)[:, None]
        height, rate, curvature = taylor_road(polynomial, tau)
        deflection_rate = vs @ g + rate
        values = system.tyre_stiffness * (qs @ g + height) \
            + system.tyre_damping * deflection_rate
        rates = system.tyre_stiffness * deflection_rate \
            + system.tyre_damping * (accelerations @ g + curvature)
        return values, rates

    def _first_switch(self, tracker, start, end, polynomial, tau, step):
        """``(theta, wheel)`` of the first switch within the step, or None.

        The switch instant is the first downward root of the cubic Hermite
        interpolant of ``Qbar`` (:func:`~galerkin.integrators.switching.interpolated_switch`).
        """
        ends = StepEnds.signed(self._verifying(*start, polynomial, tau),
                               self._verifying(*end, polynomial, tau + step),
                               tracker.sign, step)
        return earliest_switch(lambda wheel: interpolated_switch(ends, wheel))
