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
"""

from __future__ import annotations

import numpy as np
import scipy.linalg as la
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from ..errors import ParameterError
from .base import Integrator
from .common import ContactTracker, Progress
from .switching import StepEnds, earliest_switch, interpolated_switch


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
    substeps : int
        Internal steps per output step.
    """

    name = "event-implicit"

    def __init__(self, system, initial, progress=False, spectral_radius=0.9, substeps=1):
        super().__init__(system, initial, progress)
        if isinstance(spectral_radius, bool) or not isinstance(spectral_radius, (int, float)) \
                or not 0.0 <= spectral_radius <= 1.0:
            raise ParameterError("spectral_radius", spectral_radius, "a number in [0, 1]")
        if isinstance(substeps, bool) or not isinstance(substeps, int) \
                or not 1 <= substeps <= 100000:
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
        self._solvers = {}
        self._mass_solve = self._factor(system.mass)
        self._tolerance = 1e-9 * max(float(np.max(np.abs(initial.tyre_forces))), 1.0)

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

    def _solver(self, state, step):
        key = (state, step)
        if key in self._solvers:
            return self._solvers[key]
        damping, stiffness = self.system.operators(state)
        effective = (1.0 - self.alpha_m) * self.system.mass \
            + (1.0 - self.alpha_f) * self.gamma * step * damping \
            + (1.0 - self.alpha_f) * self.beta * step * step * stiffness
        solve = self._factor(effective)
        if step == self.h:  # only the regular step is worth keeping
            self._solvers[key] = solve
        return solve

    # -- dynamics -----------------------------------------------------------
    def _road(self, polynomial, tau):
        """Road heights and rates ``tau`` after the polynomial's origin."""
        height = polynomial[:, 0] + polynomial[:, 1] * tau + 0.5 * polynomial[:, 2] * tau**2
        rate = polynomial[:, 1] + polynomial[:, 2] * tau
        return height, rate

    def _acceleration(self, state, q, v, polynomial, tau):
        damping, stiffness = self.system.operators(state)
        height, rate = self._road(polynomial, tau)
        load = self.system.forcing(state, height, rate)
        return self._mass_solve(load - damping @ v - stiffness @ q)

    def _step(self, state, q, v, a, polynomial, tau, step):
        """One generalized-alpha step of size ``step`` from road time ``tau``."""
        am, af, beta, gamma = self.alpha_m, self.alpha_f, self.beta, self.gamma
        damping, stiffness = self.system.operators(state)
        height, rate = self._road(polynomial, tau + (1.0 - af) * step)
        load = self.system.forcing(state, height, rate)
        q_pred = q + step * v + step * step * (0.5 - beta) * a
        v_pred = v + step * (1.0 - gamma) * a
        rhs = load - am * (self.system.mass @ a) \
            - damping @ ((1.0 - af) * v_pred + af * v) \
            - stiffness @ ((1.0 - af) * q_pred + af * q)
        a_new = self._solver(state, step)(rhs)
        return q_pred + step * step * beta * a_new, v_pred + step * gamma * a_new, a_new

    def _verifying(self, q, v, a, polynomial, tau):
        """``Qbar`` and its rate for every wheel."""
        system = self.system
        height, rate = self._road(polynomial, tau)
        curvature = polynomial[:, 2]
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
            target, kink_at_target = grid_next, False
            if kinks and kinks[0] <= grid_next + 1e-9 * h:
                kink_at_target = True
                if kinks[0] < grid_next - 1e-9 * h:
                    target = kinks[0]
            step = target - t
            if abs(step - h) <= 1e-9 * h:
                step = h  # the regular step, whose factorisation is cached
            q1, v1, a1 = self._step(tracker.state, q, v, a, polynomial, t - origin, step)
            root = self._first_switch(tracker, (q, v, a), (q1, v1, a1), polynomial,
                                      t - origin, step) if system.separation else None
            if root is not None:
                theta, wheel = root
                if theta > 1e-15:
                    q, v, a = self._step(tracker.state, q, v, a, polynomial, t - origin, theta)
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
                a = self._acceleration(tracker.state, q, v, polynomial, 0.0)
                if system.separation:
                    values, rates = self._verifying(q, v, a, polynomial, 0.0)
                    before = tracker.state
                    tracker.resolve(t, values, rates, self._tolerance)
                    if tracker.state != before:
                        a = self._acceleration(tracker.state, q, v, polynomial, 0.0)
            if target == grid_next:
                k += 1
                if k % sub == 0:
                    recorder.append(k // sub, q, v, a, tracker.state)
                    if k % (256 * sub) == 0:
                        progress.update(k)
        recorder.flush()
        progress.close()
        return tracker.switches

    def _first_switch(self, tracker, start, end, polynomial, tau, step):
        """``(theta, wheel)`` of the first switch within the step, or None.

        The switch instant is the first downward root of the cubic Hermite
        interpolant of ``Qbar`` (:func:`~galerkin.integrators.switching.interpolated_switch`).
        """
        ends = StepEnds.signed(self._verifying(*start, polynomial, tau),
                               self._verifying(*end, polynomial, tau + step),
                               tracker.sign, step)
        return earliest_switch(lambda wheel: interpolated_switch(ends, wheel))
