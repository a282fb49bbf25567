"""The work-energy identity of a run, with every integral exact.

With ``E`` the kinetic, elastic and gravitational energy of vehicle and road
(tyres excluded; road rows brought to virtual-work form by the road model's
``row_scale``), the equations of motion give, exactly,

    E(t) - E(0) = - W_suspension - W_foundation - W_tyre + W_road + W_mismatch

(:data:`ENERGY_TERMS`). Every term is a quadratic form in the augmented
state ``z = [q, q', 1, r_1, r_1', r_1'', r_2, r_2', r_2'']``
(:mod:`galerkin.augmented`), whose motion between events is
``z(t + tau) = expm(A(s) tau) z(t)``; so each step's integrals are Van Loan
block exponentials, and :func:`energy_balance` checks the identity to
round-off on an exact-propagation run. The mismatch term vanishes
identically with the patch-mean reading - the energy consistency of that
reading (:mod:`galerkin.stability.mechanism`) - and not with the centre
reading.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg as la

from .augmented import AugmentedLayout, as_dense, augmented_matrix, verifying_rows
from .errors import ParameterError
from .system import CONTACT_STATES, CoupledSystem

ENERGY_TERMS = ("suspension_dissipation", "foundation_dissipation", "tyre_work",
                "road_work", "patch_mismatch")
"""The power integrals of the identity, in the order of the power forms."""


def _scaled_matrices(system):
    """Mass, free damping and free stiffness with the road rows in virtual-work form.

    Returns ``(scale, mass, damping, stiffness)``; ``scale`` (size,) is 1 on
    the vehicle rows and the road model's ``row_scale`` on the road rows.
    """
    road = system.road
    if road.row_scale is None or road.patch_mean_reading is None:
        raise ParameterError("road model", road.name,
                             "a road model with row_scale and patch_mean_reading")
    scale = np.concatenate([np.ones(4), np.asarray(road.row_scale, dtype=float)])
    mass = as_dense(system.mass)
    damping0, stiffness0 = (as_dense(x) for x in system.operators((0, 0)))
    return scale, scale[:, None] * mass, scale[:, None] * damping0, scale[:, None] * stiffness0


def _energy_form(system, layout, scaled):
    """``E`` with ``z^T E z`` = kinetic + elastic + gravity potential (tyres excluded), J."""
    scale, mass_p, _, stiffness_p = scaled
    m = layout.dimension
    q, v, one = layout.positions, layout.velocities, layout.constant
    energy = np.zeros((m, m))
    energy[v, v] = 0.5 * mass_p
    energy[q, q] = 0.5 * 0.5 * (stiffness_p + stiffness_p.T)
    gravity = scale * system.gravity_force
    energy[q, one] -= 0.5 * gravity
    energy[one, q] -= 0.5 * gravity
    return energy


def _tyre_rows(system, layout):
    """Per wheel, rows in ``z`` of: the tyre force ``Qbar_j``, the tyre deflection
    rate ``d(dz_j)/dt``, the road rate ``r_j'`` and the reading mismatch
    ``(reading_j - patch_mean_j) . a'``."""
    road = system.road
    m = layout.dimension
    force_rows = verifying_rows(system)
    rows = {}
    for j in range(2):
        deflection_rate = np.zeros(m)
        deflection_rate[layout.velocities] = system.tyre_gradient[j]
        deflection_rate[layout.road_rate(j)] = 1.0
        road_rate = np.zeros(m)
        road_rate[layout.road_rate(j)] = 1.0
        mismatch = np.zeros(m)
        mismatch[layout.road_velocities] = system.reading_rows[j] - road.patch_mean_reading[j]
        rows[j] = (force_rows[j], deflection_rate, road_rate, mismatch)
    return rows


def _symmetric_product(a, b):
    """The symmetric form of ``(a . z)(b . z)``."""
    return 0.5 * (np.outer(a, b) + np.outer(b, a))


def _power_forms(system, layout, scaled):
    """Per contact state, the power forms of :data:`ENERGY_TERMS` (``z^T P z``, W)."""
    _, _, damping_p, _ = scaled
    m = layout.dimension
    vehicle, road_part = layout.vehicle_velocities, layout.road_velocities
    rows = _tyre_rows(system, layout)
    vehicle_damping = np.zeros((m, m))
    vehicle_damping[vehicle, vehicle] = damping_p[:4, :4]
    foundation = np.zeros((m, m))
    foundation[road_part, road_part] = 0.5 * (damping_p[4:, 4:] + damping_p[4:, 4:].T)
    forms = {}
    for state in CONTACT_STATES:
        tyre, supplied, leak = (np.zeros((m, m)) for _ in range(3))
        for j in range(2):
            if state[j]:
                force, deflection_rate, road_rate, mismatch = rows[j]
                tyre += _symmetric_product(force, deflection_rate)
                supplied += _symmetric_product(force, road_rate)
                leak += _symmetric_product(force, mismatch)
        forms[state] = (vehicle_damping, foundation, tyre, supplied, leak)
    return forms


def _integrals(matrix, forms, tau):
    """``W_i = int_0^tau exp(A^T t) P_i exp(A t) dt`` for each form (Van Loan)."""
    m = matrix.shape[0]
    out = []
    for form in forms:
        block = np.zeros((2 * m, 2 * m))
        block[:m, :m] = -matrix.T
        block[:m, m:] = form
        block[m:, m:] = matrix
        exp = la.expm(block * tau)
        out.append(exp[m:, m:].T @ exp[:m, m:])
    return out


class _ExactSteps:
    """The augmented matrices and power integrals of one system, cached per contact state."""

    def __init__(self, system, forms):
        self.system = system
        self.forms = forms
        self._matrices = {}
        self._step_integrals = {}

    def matrix(self, state):
        """``A(s)`` (the Cholesky solve of the energy accounting)."""
        if state not in self._matrices:
            self._matrices[state] = augmented_matrix(self.system, state, divide_diagonal=False)
        return self._matrices[state]

    def integrals(self, state, tau):
        """The power integrals over ``tau`` seconds from any state in ``s``."""
        return _integrals(self.matrix(state), self.forms[state], tau)

    def regular_integrals(self, state, dt):
        """:meth:`integrals` over one output step (cached)."""
        key = (state, dt)
        if key not in self._step_integrals:
            self._step_integrals[key] = self.integrals(state, dt)
        return self._step_integrals[key]


def _augmented_history(result, layout):
    """``z`` at every output instant, shape (K, dimension); road data are right limits."""
    times = np.asarray(result.times)
    z = np.zeros((times.size, layout.dimension))
    z[:, layout.positions] = result.coordinates
    z[:, layout.velocities] = result.velocities
    z[:, layout.constant] = 1.0
    road = result.scenario.profile.samples(times)  # (2, d + 1, K), right limits
    layout.set_road(z, road.transpose(0, 2, 1))
    return z


def _events(result):
    """Road-slope jumps and recorded switches in time order: ``(t, kind, wheel)``."""
    kinks = list(result.scenario.profile.kink_times())
    return sorted([(t, "kink", None) for t in kinks]
                  + [(s.time, "switch", s.wheel) for s in result.switches])


def _step_across_events(steps, layout, profile, start, span, events):
    """Power integrals over one output step that holds events, piece by piece.

    Parameters
    ----------
    steps : _ExactSteps
    layout : AugmentedLayout
    profile : RoadProfile
    start : tuple
        ``(z, t, state)`` at the step's start.
    span : tuple
        ``(t_end, slack)``: the step's end and the margin (s) within which an
        event counts as being at an end.
    events : list
        Output of :func:`_events`.
    """
    point, current, state = start
    point = point.copy()
    end, slack = span
    increments = np.zeros(len(ENERGY_TERMS))
    for t_event, kind, wheel in events:
        if not start[1] + slack < t_event < end - slack:
            continue
        tau = t_event - current
        if tau > 0:
            for i, w in enumerate(steps.integrals(state, tau)):
                increments[i] += point @ w @ point
            point = la.expm(steps.matrix(state) * tau) @ point
        current = t_event
        if kind == "kink":
            layout.set_road(point, profile.polynomial(t_event))
        else:
            flipped = list(state)
            flipped[wheel] = 1 - flipped[wheel]
            state = tuple(flipped)
    tau = end - current
    if tau > 0:
        for i, w in enumerate(steps.integrals(state, tau)):
            increments[i] += point @ w @ point
    return increments


def _step_increments(result, steps, layout, z):
    """Each output step's power integrals, shape (K - 1, len(ENERGY_TERMS)), J."""
    times = np.asarray(result.times)
    states = np.asarray(result.contact_states, dtype=int)
    dt = result.scenario.run.time_step
    slack = 1e-9 * dt
    events = _events(result)
    event_times = np.array([t for t, _, _ in events])
    increments = np.zeros((times.size - 1, len(ENERGY_TERMS)))
    # steps with no event strictly inside: one precomputed integral per state
    inside = np.zeros(times.size - 1, dtype=bool)
    if event_times.size:
        first = np.searchsorted(event_times, times[:-1] + slack, side="right")
        last = np.searchsorted(event_times, times[1:] - slack, side="left")
        inside = last > first
    for code in {tuple(s) for s in states[:-1]}:
        rows = np.flatnonzero(np.all(states[:-1] == code, axis=1) & ~inside)
        if rows.size == 0:
            continue
        for i, w in enumerate(steps.regular_integrals(code, dt)):
            increments[rows, i] = np.einsum("ki,ij,kj->k", z[rows], w, z[rows])
    profile = result.scenario.profile
    for k in np.flatnonzero(inside):
        increments[k] += _step_across_events(
            steps, layout, profile, (z[k], times[k], tuple(states[k])),
            (times[k + 1], slack), events)
    return increments


def energy_balance(result):
    """The work-energy identity of a run, with every integral exact.

    ``E(t) - E(0) = - W_suspension - W_foundation - W_tyre + W_road + W_mismatch``
    (module docstring), with ``W_tyre = int sum_j F_Lj d(dz_j)/dt dt`` (the
    work the tyres absorb), ``W_road = int sum_j F_Lj dr_j/dt dt`` (supplied
    by the road profile) and ``W_mismatch = int sum_j F_Lj (reading_j -
    patch_mean_j) . a' dt``: the power the tyre force delivers to the road
    that the tyre's own deflection does not account for. It vanishes
    identically with the patch-mean reading and not with the centre reading.

    Each output step is integrated exactly: the augmented state is
    propagated by the matrix exponential between the road-slope jumps and
    the recorded switch instants, and the integrals of the quadratic power
    forms are Van Loan block exponentials. With an exact-propagation run
    (``integrator="event"``) the residual of the identity is round-off.

    Meant for the dense (Galerkin) road: the cost is one product of the
    augmented state size squared per output step.

    Parameters
    ----------
    result : SimulationResult
        With the road coordinates' histories (``full_history``).

    Returns
    -------
    dict
        ``times`` (K,), ``energy`` (K,) J, cumulative ``suspension_dissipation``,
        ``foundation_dissipation``, ``tyre_work``, ``road_work``,
        ``patch_mismatch`` (K,) J, ``residual`` (K,) J (the identity *with*
        the mismatch term: round-off), ``residual_without_mismatch`` (K,) J
        and ``scale`` J (the largest of the terms, for relative tolerances).
    """
    if "extra_forcing" in result.integrator:
        raise ParameterError("result", "a run with extra forcing",
                             "a run without extra forcing (the identity has no term for its work)")
    reading = result.road.description.get("tyre_reading", "centre")
    system = CoupledSystem(result.scenario, result.road, separation=result.separation,
                           tyre_reading=reading)
    if result.coordinates.shape[1] != system.size:
        raise ParameterError("result", "without road histories",
                             "a result of simulate(..., full_history=True)")
    layout = AugmentedLayout(system.size, road_degree=result.scenario.profile.road_degree)
    scaled = _scaled_matrices(system)
    energy_form = _energy_form(system, layout, scaled)
    steps = _ExactSteps(system, _power_forms(system, layout, scaled))
    z = _augmented_history(result, layout)
    increments = _step_increments(result, steps, layout, z)
    energy = np.einsum("ki,ij,kj->k", z, energy_form, z)
    cumulative = np.vstack([np.zeros(len(ENERGY_TERMS)), np.cumsum(increments, axis=0)])
    terms = {name: cumulative[:, i] for i, name in enumerate(ENERGY_TERMS)}
    change = energy - energy[0]
    without = change + terms["suspension_dissipation"] + terms["foundation_dissipation"] \
        + terms["tyre_work"] - terms["road_work"]
    scale = float(max(np.abs(change).max(), *(np.abs(v).max() for v in terms.values())))
    return dict(times=np.asarray(result.times), energy=energy, **terms,
                residual=without - terms["patch_mismatch"],
                residual_without_mismatch=without, scale=scale, tyre_reading=reading)


__all__ = ["ENERGY_TERMS", "energy_balance"]
