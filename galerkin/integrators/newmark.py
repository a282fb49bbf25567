"""The paper's procedure (Sec. 3.4): fixed step, Newmark average acceleration.

Steps 8-12 of Sec. 3.4, as published: the step from ``t_i`` to
``t_{i+1} = t_i + dt`` is taken with the contact state found at ``t_i``
(step 10 of the previous step) and the road excitation at ``t_{i+1}``; the
verifying values at ``t_{i+1}`` then give the state for the next step. A
switch is therefore only known to within one step: contact-loss times carry
an O(dt) error (docs/model.md §4), and the reported switch instants are grid
instants. The paper names Newmark's method without its parameters; the
unconditionally stable average-acceleration variant (beta = 1/4,
gamma = 1/2) is used.

Options (defaults: the procedure as written). Each alternative is a
plausible slip in implementing the procedure, kept so that its effect can be
measured (``verification/published_readings.py``); none is a better model.

``contact_test``
    What decides ``s_j`` at the end of a step: ``"verifying-value"``
    (``Qbar_j >= 0``, Eq. 6, default); ``"tyre-deflection"`` (``dz_j >= 0``:
    the damper's part of Eq. 6 forgotten); ``"tyre-force"`` (``s_j Qbar_j >= 0``
    with the state of the step just taken: Eq. 5's force tested instead of
    Eq. 6's verifying value; a separated wheel has force 0 and so is put back
    in contact at the next step, which halves a separation's length, about).
``road_rate``
    ``True`` (default): the tyre damper sees the road rate ``dr_Dj/dt`` in
    the excitation vector (Eq. 45) and in the verifying value (Eq. 6).
    ``False``: ``c_L dr_Dj/dt`` is left out of both (the rate of the road's
    deflection ``w`` and of the axle stay).
``lagged``
    ``True`` (default): the step is taken with the state found at its start.
    ``False``: if the verifying values at the end of a step call for another
    state, the step is taken again with that state (at most
    :data:`CONSISTENCY_ITERATIONS` times; the last state tried is kept).
``start``
    ``"static"`` (default): ``q(0) = q_0`` of Eq. (49) at rest. ``"rest"``:
    ``q(0) = 0`` - the natural position, every spring and the road undeformed
    - with ``q' = q'' = 0`` (Eq. 48 with ``q_0`` forgotten); the vehicle then
    drops onto its tyres.
``initial_state``
    Contact state for the first step: ``(1, 1)`` (step 6 of Sec. 3.4,
    default) or Eq. (50)'s ``(0, 0)`` (or a mixed one). A wheel that starts
    separated is recorded as switching off at ``t = 0``, so the separation
    intervals include its first step(s) in the air.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg as la
import scipy.sparse.linalg as spla

from ..contact import verifying_value
from ..errors import ParameterError
from .base import Integrator
from .common import Progress, Switch

BETA = 0.25
GAMMA = 0.5

CONTACT_TESTS = ("verifying-value", "tyre-deflection", "tyre-force")
"""Values of the ``contact_test`` option; the first is the paper's Eq. (6)."""
STARTS = ("static", "rest")
"""Values of the ``start`` option; the first is the paper's Sec. 3.3."""
CONSISTENCY_ITERATIONS = 4
"""Re-takes of one step with ``lagged=False`` before the last state is kept."""


def _check_flag(name, value):
    if not isinstance(value, (bool, np.bool_)):
        raise ParameterError(name, value, "True or False")
    return bool(value)


def _check_initial_state(value, separation):
    try:
        state = tuple(int(v) for v in value)
        valid = len(state) == 2 and all(v in (0, 1) for v in state) \
            and all(v == w for v, w in zip(state, value))
    except (TypeError, ValueError):
        valid = False
    if not valid:
        raise ParameterError("initial_state", value, "a pair of 0/1 contact states, e.g. (1, 1)")
    if not separation and state != (1, 1):
        raise ParameterError("initial_state", value,
                             "(1, 1) when separation is off (bilateral tyres)")
    return state


def _dense_solver(factor):
    """``solve(rhs)`` with an LU factorisation: LAPACK ``getrs``, as ``scipy.linalg.lu_solve``.

    The same LAPACK call as ``lu_solve`` (so the same bits) without its
    per-call argument checks, which cost more than the 9 x 9 solve itself.
    """
    lu, pivots = factor
    getrs, = la.get_lapack_funcs(("getrs",), (lu,))

    def solve(rhs):
        solution, info = getrs(lu, pivots, rhs)
        if info != 0:  # pragma: no cover - only for a malformed call
            raise ValueError(f"LAPACK getrs: illegal value in argument {-info}")
        return solution
    return solve


class NewmarkPaper(Integrator):
    """Fixed-step Newmark with the contact state lagged by one step (the paper).

    Parameters
    ----------
    contact_test : {"verifying-value", "tyre-deflection", "tyre-force"}
    road_rate : bool
    lagged : bool
    start : {"static", "rest"}
    initial_state : pair of {0, 1}
        See the module docstring; the defaults are the procedure as written.

    Its cost is the base estimate (:meth:`Integrator.estimate_cost`: one
    factorised solve per step, with the constants fitted on this procedure).
    """

    name = "paper"
    exact = False
    fixed_step = True
    locates_switches = False  # the state is lagged: switches fall on the grid
    takes_extra_forcing = True

    def __init__(self, system, initial, progress=False, contact_test="verifying-value",
                 road_rate=True, lagged=True, start="static", initial_state=(1, 1)):
        super().__init__(system, initial, progress)
        if contact_test not in CONTACT_TESTS:
            raise ParameterError("contact_test", contact_test, "one of " + ", ".join(CONTACT_TESTS))
        if start not in STARTS:
            raise ParameterError("start", start, "one of " + ", ".join(STARTS))
        self.contact_test = contact_test
        self.road_rate = _check_flag("road_rate", road_rate)
        self.lagged = _check_flag("lagged", lagged)
        self.start = start
        self.initial_state = _check_initial_state(initial_state, system.separation)
        self.step = system.scenario.run.time_step
        self._solvers = {}

    def settings(self):
        return {"integrator": self.name, "time_step_s": self.step,
                "newmark_beta": BETA, "newmark_gamma": GAMMA,
                "contact_state": ("from the previous step (Sec. 3.4)" if self.lagged
                                  else "consistent with the end of the step"),
                "contact_test": self.contact_test, "road_rate": self.road_rate,
                "start": self.start, "initial_state": list(self.initial_state)}

    def _solver(self, state):
        """Factorised effective stiffness for one contact state (cached)."""
        if state not in self._solvers:
            system, dt = self.system, self.step
            damping, stiffness = system.operators(state)
            effective = stiffness + (GAMMA / (BETA * dt)) * damping \
                + system.mass / (BETA * dt * dt)
            if system.sparse:
                solve = spla.splu(effective.tocsc()).solve
            else:
                solve = _dense_solver(la.lu_factor(effective))
            self._solvers[state] = (solve, damping)
        return self._solvers[state]

    def _contact(self, state, q, v, road_now):
        """Contact state called for at the end of a step, by the chosen test."""
        system = self.system
        deflection = system.tyre_gradient @ q + road_now[:, 0]
        if self.contact_test == "tyre-deflection":
            return (int(deflection[0] >= 0.0), int(deflection[1] >= 0.0))
        verifying = verifying_value(system.tyre_stiffness, system.tyre_damping, deflection,
                                    system.tyre_gradient @ v + road_now[:, 1])
        if self.contact_test == "tyre-force":
            verifying = np.array(state) * verifying
        return (int(verifying[0] >= 0.0), int(verifying[1] >= 0.0))

    def run(self, recorder):
        system, dt = self.system, self.step
        profile = system.scenario.profile
        times = recorder.times
        mass = system.mass
        if self.start == "static":
            q = self.initial.coordinates.copy()
        else:
            q = np.zeros_like(self.initial.coordinates)
        v = np.zeros_like(q)
        a = np.zeros_like(q)
        state = self.initial_state
        # a wheel starting in the air switches off at t = 0 (the run's record starts in contact)
        switches = [Switch(0.0, j, 0) for j in range(2) if state[j] == 0]
        progress = Progress("paper integrator", times.size, self.progress)
        road = profile.samples(times)  # (2, d + 1, count)
        if not self.road_rate:
            road = road.copy()
            road[:, 1] = 0.0
        c1, c2, c3 = 1.0 / (BETA * dt * dt), 1.0 / (BETA * dt), 1.0 / (2.0 * BETA) - 1.0
        d1, d2, d3 = GAMMA / (BETA * dt), GAMMA / BETA - 1.0, dt * (GAMMA / (2.0 * BETA) - 1.0)
        count = times.size
        recorder.append(0, q, v, a, state)
        forcing = {s: (system.gravity_force, system.forcing_map(s))
                   for s in system.states}
        road_terms = road[:, :2].transpose(2, 0, 1).reshape(count, 4)  # r1 r1' r2 r2'
        extra = system.extra_forcing  # B(s) theta(t_{i+1}), as the road excitation
        theta = None if extra is None else extra.values(times)

        def newmark_step(step_state, i):
            solve, damping = self._solver(step_state)
            gravity, road_map = forcing[step_state]
            rhs = gravity + road_map @ road_terms[i] + mass @ (c1 * q + c2 * v + c3 * a) \
                + damping @ (d1 * q + d2 * v + d3 * a)
            if extra is not None:
                rhs = rhs + system.extra_matrix(step_state) @ theta[:, i]
            q_new = solve(rhs)
            a_new = c1 * (q_new - q) - c2 * v - c3 * a
            v_new = v + dt * ((1.0 - GAMMA) * a + GAMMA * a_new)
            return q_new, v_new, a_new

        for i in range(1, count):
            q_new, v_new, a_new = newmark_step(state, i)
            if system.separation:
                new_state = self._contact(state, q_new, v_new, road[:, :, i])
                previous = state
                if not self.lagged:
                    for _ in range(CONSISTENCY_ITERATIONS):
                        if new_state == state:
                            break
                        state = new_state
                        q_new, v_new, a_new = newmark_step(state, i)
                        new_state = self._contact(state, q_new, v_new, road[:, :, i])
                for j in range(2):
                    if new_state[j] != previous[j]:
                        switches.append(Switch(float(times[i]), j, new_state[j]))
                q, v, a = q_new, v_new, a_new
                state = new_state
            else:
                q, v, a = q_new, v_new, a_new
            recorder.append(i, q, v, a, state)
            if i % 4096 == 0:
                progress.update(i)
        recorder.flush()
        progress.close()
        return switches
