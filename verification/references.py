"""Independent references of the verification studies and tests, each written once.

A reference is only worth something if it does not share the code it checks.
Each function here says what it is independent of:

Closed forms (no solver code at all)
    :func:`beam_frequencies` - natural frequencies of the simply supported
    beam on a Kelvin foundation; :func:`exact_static_terms` - the exact sine
    series of the static road problem; :func:`exact_first_bump_peak_force` -
    the tyre force just after the first bump starts; :func:`hetenyi_midspan`
    and :func:`sine_series_midspan` - a midspan point load on a beam on a
    Winkler foundation; :func:`static_tyre_force` - Eq. (52).
Written out from the paper's equations
    :func:`vehicle_only_reference` - Eqs. (7), (8), (22), (23) (rigid road,
    bilateral tyres) integrated by DOP853, independent of the solver's
    assembly.
A generic solver on the solver's assembled system
    :func:`solve_ivp_reference` - :func:`scipy.integrate.solve_ivp` with
    event location on the verifying values, restarted at every contact switch
    and at every road-slope kink. It shares the assembly (``M``, ``C(s)``,
    ``K(s)``, ``F(t, s)`` of :class:`~galerkin.system.CoupledSystem`) but not
    the time integration, the switch detection and location or the kink
    handling, so it checks the integrators; the assembly has references of its
    own (the closed forms above and ``tests/test_hand_derived.py``).
    :func:`fem_frequencies` - the FE road's lowest frequencies by a generic
    sparse eigen-solve of the road model's own ``M, K``, to be compared with
    :func:`beam_frequencies`.

>>> from galerkin.scenario import paper_scenario
>>> beam = paper_scenario().road_beam
>>> [round(float(w), 4) for w in beam_frequencies(beam, [1, 2])]
[196.0246, 197.0038]
"""

from __future__ import annotations

import bisect
import math
from dataclasses import dataclass

import numpy as np
import scipy.linalg as la
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from scipy.integrate import solve_ivp

from galerkin.contact import verifying_value
from galerkin.errors import ParameterError
from galerkin.integrators import Switch, separation_intervals
from galerkin.road_models import build_road
from galerkin.profiles import WHEELS, taylor_road
from galerkin.static import static_state
from galerkin.system import CoupledSystem

EXACT_TERMS = 2_000_000
"""Terms of the exact static sine series. The terms fall like ``n**-5``; the
tail beyond this many terms is below ``1e-28`` m, far below round-off."""

CONTACT_LAWS = ("verifying-value", "geometric", "touching")
"""What activates a wheel's tyre spring-damper in :func:`solve_ivp_reference` (the state
``s_j = 1``; the force is then ``Qbar_j`` in every law):

``"verifying-value"``
    Eq. (6), the paper's and the solver's: ``Qbar_j >= 0``.
``"geometric"``
    The tyre is compressed and pushes: ``dz_j >= 0`` and ``Qbar_j >= 0`` (force
    ``max(0, Qbar)`` while touching, none in the air).
``"touching"``
    ``dz_j >= 0`` alone (the force ``Qbar_j`` may pull): the exact-time form of the
    paper's procedure with ``contact_test = "tyre-deflection"``.

Each is decided by a continuous function that is >= 0 exactly where the tyre is active
(``Qbar``, ``min(k_L dz, Qbar)``, ``k_L dz``), whose zero crossings are the events."""

GROUND_TOLERANCE = 1e-6
"""A switch is at ``dz = 0`` when the tyre spring's force there is at most this fraction of
the larger of the spring's and the damper's (at ``Qbar = 0`` they are equal)."""

IMPLICIT_METHODS = ("Radau", "BDF", "LSODA")
"""``solve_ivp`` methods that use a Jacobian; :func:`solve_ivp_reference` gives
them the exact one (constant in each contact state)."""

MAX_REFERENCE_SWITCHES = 10_000
"""A :func:`solve_ivp_reference` run with more contact switches stops with an error
(chattering: a wheel that switches back at once)."""


# --- beam and road closed forms ---------------------------------------------------------

def beam_frequencies(beam, mode_numbers):
    """Natural frequencies of the simply supported beam on a Kelvin foundation.

    ``omega_n^2 = (k_S + (EI/b_B)(n pi/L)^4) / (rho h_B)``: the sine modes
    ``sin(n pi y / L)`` are the exact modes of the beam equation (Eq. 17).

    Parameters
    ----------
    beam : RoadBeam
    mode_numbers : int or array_like of int
        ``n >= 1``, e.g. ``np.arange(1, 6)``.

    Returns
    -------
    float or ndarray
        ``omega_n``, rad/s, same shape as ``mode_numbers``.
    """
    kappa = np.asarray(mode_numbers) * np.pi / beam.length
    return np.sqrt((beam.foundation_stiffness + beam.bending_stiffness_per_width * kappa**4)
                   / beam.mass_per_area)


def static_tyre_force(scenario):
    """Static tyre force of each wheel, ``(M_b + M_c) g / 2`` (Eq. 52), N."""
    vehicle = scenario.vehicle
    return 0.5 * (vehicle.body_mass + vehicle.axle_mass) * scenario.run.gravity


def exact_static_terms(scenario, terms=EXACT_TERMS):
    """Terms of the exact static road deflection under each wheel.

    The static beam problem (Eq. 17 with the time derivatives dropped),
    ``k_S w + (EI/b_B) w'''' = -rho g h_B - sum_j F/(b_B b_L) [patch j]``,
    has the exact solution ``w = sum_n a_n sin(n pi y / L)`` with
    ``a_n = (2/L) int_0^L p sin(n pi y/L) dy / H_n``,
    ``H_n = k_S + (EI/b_B)(n pi/L)^4``; the integrals are
    ``int_0^L sin = 2L/(n pi)`` (odd n, 0 even n) and
    ``int_patch sin = (2L/(n pi)) sin(n pi y_D/L) sin(n pi b_L/(2L))``.
    The static tyre force ``F`` is :func:`static_tyre_force`.

    Parameters
    ----------
    scenario : Scenario
    terms : int
        Number of terms ``n = 1..terms``.

    Returns
    -------
    ndarray, shape (2, terms)
        ``t[j, n-1] = a_n sin(n pi y_Dj / L)``, m.
    """
    beam, vehicle = scenario.road_beam, scenario.vehicle
    length, g = beam.length, scenario.run.gravity
    n = np.arange(1, terms + 1, dtype=float)
    kappa = n * np.pi / length
    modal_stiffness = beam.foundation_stiffness + beam.bending_stiffness_per_width * kappa**4
    gravity = np.where(n % 2 == 1, -4.0 * beam.mass_per_area * g / (n * np.pi), 0.0)
    patch = (4.0 / (n * np.pi * beam.width * vehicle.wheel_width)
             * np.sin(n * np.pi * vehicle.wheel_width / (2.0 * length)))
    y = np.array(scenario.wheel_positions)
    load = gravity - static_tyre_force(scenario) * patch * np.sin(np.outer(y, kappa)).sum(axis=0)
    return (load / modal_stiffness) * np.sin(np.outer(y, kappa))


def exact_first_bump_peak_force(scenario):
    """Tyre force just after the first bump starts, N, and the wheel index.

    Until the first bump the system rests in its static state, so the
    verifying value there is ``F0 + c_L r'(t_start+)`` exactly, with the
    parabolic bump's initial slope rate ``r' = 4 h V / l``
    (:class:`~galerkin.profiles.ParabolicBumps` profiles only).
    """
    profile, vehicle = scenario.profile, scenario.vehicle
    starts = profile.start_positions
    wheel = int(np.argmin(starts))
    height = (profile.left_height, profile.right_height)[wheel]
    length = (profile.left_length, profile.right_length)[wheel]
    rate = 4.0 * height * profile.speed / length
    return static_tyre_force(scenario) + vehicle.tyre_damping * rate, wheel


def hetenyi_midspan(beam, force):
    """Midspan deflection (m, down positive) under a midspan point load ``force`` (N).

    Simply supported beam on a Winkler foundation of stiffness
    ``k = k_S b_B`` per unit length (Hetenyi 1946):
    ``w = (P lam / 2k) (sinh lam L - sin lam L) / (cosh lam L + cos lam L)``,
    ``lam = (k / 4 EI)^(1/4)``.
    """
    k = beam.foundation_stiffness * beam.width
    lam = (k / (4.0 * beam.young_modulus * beam.second_moment)) ** 0.25
    x = lam * beam.length
    return force * lam / (2.0 * k) * (math.sinh(x) - math.sin(x)) / (math.cosh(x) + math.cos(x))


def sine_series_midspan(beam, force, terms):
    """:func:`hetenyi_midspan` from the exact sine series, summed to ``terms`` terms, m."""
    n = np.arange(1, terms + 1)
    kappa = n * np.pi / beam.length
    k = beam.foundation_stiffness * beam.width
    ei = beam.young_modulus * beam.second_moment
    return float(np.sum(2.0 / beam.length * force * np.sin(n * np.pi / 2) ** 2
                        / (ei * kappa**4 + k)))


def series_tail(beam, force, terms):
    """The tail of :func:`sine_series_midspan` beyond ``terms`` terms, m.

    The terms are positive (odd ``n`` only) and fall like ``n**-4``; the tail
    ``sum_{odd n > N} 2 F / (L (EI kappa_n^4 + k))`` is bounded above by
    ``(2 F L^3 / (EI pi^4)) sum_{odd n > N} n^-4 <= (2 F L^3 / (EI pi^4)) / (6 N^3)``
    (the integral bound, first odd ``n`` after ``N`` included).
    """
    ei = beam.young_modulus * beam.second_moment
    return float(2.0 * force * beam.length ** 3 / (ei * np.pi ** 4) / (6.0 * terms ** 3))


def fem_frequencies(road, count):
    """Lowest ``count`` frequencies of a sparse road model, rad/s.

    Shift-invert ``eigsh`` about 0 of the road's own ``K v = omega^2 M v``;
    dense ``eigh`` loses accuracy on the lowest modes as the pencil's
    spectral spread grows with the mesh (``tests/test_fem_eigen.py``).
    """
    # a fixed start vector: ARPACK's default is random, which is not reproducible
    values = spla.eigsh(road.stiffness.tocsc(), k=count, M=road.mass.tocsc(), sigma=0.0,
                        v0=np.ones(road.size),
                        which="LM", return_eigenvectors=False)
    return np.sqrt(np.sort(values))


# --- the vehicle alone, from the paper's equations ----------------------------------------

def vehicle_only_reference(scenario, rtol=1e-11):
    """Eqs. (7), (8), (22), (23) - rigid road, no separation - by DOP853 at ``rtol``
    (``atol = rtol / 100``, m, rad, m/s).

    Written out from the paper's equations, independently of the solver's
    assembly; integrated piecewise between the road-slope jumps.

    Returns
    -------
    times : ndarray, shape (K,)
        The scenario's output instants, s.
    coordinates : ndarray, shape (K, 4)
        ``u_b`` (m), ``psi_b`` (rad), ``u_c`` (m), ``psi_c`` (rad).
    """
    v, g = scenario.vehicle, scenario.run.gravity
    kt, ct, kl, cl = (v.suspension_stiffness, v.suspension_damping, v.tyre_stiffness,
                      v.tyre_damping)
    b, c = v.wheel_half_track, v.suspension_half_spacing
    profile = scenario.profile

    def rhs(t, x, start, poly):
        ub, pb, uc, pc, dub, dpb, duc, dpc = x
        tau = t - start  # the road is evaluated on its piece, never across a jump
        r, dr, _ = taylor_road(poly, tau)
        acc_ub = (-2 * ct * dub + 2 * ct * duc - 2 * kt * ub + 2 * kt * uc - v.body_mass * g) \
            / v.body_mass
        acc_pb = (-2 * ct * c * c * (dpb - dpc) - 2 * kt * c * c * (pb - pc)) / v.body_roll_inertia
        acc_uc = (2 * ct * dub - 2 * (ct + cl) * duc + 2 * kt * ub - 2 * (kt + kl) * uc
                  - v.axle_mass * g + kl * (r[0] + r[1]) + cl * (dr[0] + dr[1])) / v.axle_mass
        acc_pc = (2 * ct * c * c * dpb - 2 * (ct * c * c + cl * b * b) * dpc
                  + 2 * kt * c * c * pb - 2 * (kt * c * c + kl * b * b) * pc
                  - kl * b * (r[0] - r[1]) - cl * b * (dr[0] - dr[1])) / v.axle_roll_inertia
        return [dub, dpb, duc, dpc, acc_ub, acc_pb, acc_uc, acc_pc]

    tyre = 0.5 * (v.body_mass + v.axle_mass) * g / kl
    uc0 = -tyre
    ub0 = uc0 - 0.5 * v.body_mass * g / kt
    times = np.arange(scenario.run.sample_count) * scenario.run.time_step
    stops = [0.0] + [t for t in profile.kink_times() if t < times[-1]] + [times[-1]]
    state = np.array([ub0, 0.0, uc0, 0.0, 0.0, 0.0, 0.0, 0.0])
    out = np.zeros((times.size, 4))
    for start, stop in zip(stops[:-1], stops[1:]):
        solution = solve_ivp(rhs, (start, stop), state, method="DOP853", rtol=rtol,
                             atol=1e-2 * rtol, dense_output=True,
                             args=(start, profile.polynomial(start)))
        inside = (times >= start) & (times <= stop)
        out[inside] = solution.sol(times[inside])[:4].T
        state = solution.y[:, -1]
    return times, out


# --- solve_ivp with events on the assembled system --------------------------------------------

@dataclass(frozen=True)
class IvpReference:
    """What :func:`solve_ivp_reference` returns.

    Attributes
    ----------
    switches : list of Switch
        Contact switches in time order (time s, wheel 0 = left, contact after).
    separation_intervals : list of two lists of (start, end)
        Per wheel, s (:func:`galerkin.integrators.separation_intervals`).
    contact_loss_time : dict
        ``{"left": s, "right": s}``: total time of losing contact per wheel.
    final_state : ndarray, shape (2 * size,)
        ``[q, q']`` at the end of the run (the last output instant).
    final_contact : tuple of int
        Contact state ``(s_1, s_2)`` at the end.
    end_time : float
        The last output instant of the scenario, s.
    outputs : ndarray, shape (K, 2 * size), or None
        ``[q, q']`` at the scenario's output instants (``record_outputs=True``).
    gap_intervals : list of two lists of (start, end)
        Per wheel, s: where the tyre deflection is negative (the wheel off the
        ground), located as the zero crossings of ``dz``.
    """

    switches: list
    separation_intervals: list
    contact_loss_time: dict
    final_state: np.ndarray
    final_contact: tuple
    end_time: float
    outputs: np.ndarray = None
    gap_intervals: list = None

    @property
    def gap_time(self):
        """``{"left": s, "right": s}``: total time with the wheel off the ground (dz < 0)."""
        return {w: sum(b - a for a, b in wheel) for w, wheel in zip(WHEELS, self.gap_intervals)}


class _RoadPiece:
    """The road between two kinks: the polynomial (quadratic, or cubic on an enveloped
    road with curved features) that starts at ``start`` (s).

    Evaluated as a Taylor polynomial about its own start, so that the
    solver's trial points never see the next piece's slope.
    """

    def __init__(self, profile, start):
        self.start = float(start)
        self.taylor = np.asarray(profile.polynomial(self.start), dtype=float)

    def height_and_rate(self, t):
        """``(r_j, r_j')`` under both wheels at ``t`` in this piece, m and m/s."""
        tau = t - self.start
        taylor = self.taylor
        height, rate, _ = taylor_road(taylor, tau)
        return height, rate


class _WholeRoad:
    """The whole road, kinks and all: what a ``solve_ivp`` run without restarts
    at the kinks sees (its step control meets each kink as a jump of the slope).

    Each instant is read from the :class:`_RoadPiece` it falls in, found by
    bisecting the kink times (right limits at a kink): as cheap as one piece,
    where building ``profile.polynomial(t)`` at every reading would make the
    run slower for no reason of its method.
    """

    def __init__(self, profile, end):
        self.kinks = [t for t in profile.kink_times() if 0.0 < t <= end]
        self.pieces = [_RoadPiece(profile, start) for start in [0.0] + self.kinks]

    def height_and_rate(self, t):
        """``(r_j, r_j')`` under both wheels at ``t`` (right limits at a kink), m and m/s."""
        return self.pieces[bisect.bisect_right(self.kinks, t)].height_and_rate(t)


class _FirstOrderSystem:
    """``x = [q, q']``, ``x' = [q', M^-1 (F(t, s) - C(s) q' - K(s) q)]`` for one system.

    The mass solve is a division for a diagonal mass, a sparse LU for a
    sparse one and a Cholesky factorisation otherwise.
    """

    def __init__(self, system):
        self.system = system
        self.size = system.size
        mass = system.mass
        if sp.issparse(mass):
            self.solve_mass = spla.splu(sp.csc_matrix(mass)).solve
        elif np.count_nonzero(mass - np.diag(np.diag(mass))) == 0:
            inverse = 1.0 / np.diag(mass)
            self.solve_mass = lambda right: (inverse * right.T).T  # rows of a matrix too
        else:
            factor = la.cho_factor(mass)
            self.solve_mass = lambda right: la.cho_solve(factor, right)

    def right_hand_side(self, contact, piece):
        """``f(t, x)`` in contact state ``contact`` on road ``piece``."""
        damping, stiffness = self.system.operators(contact)
        forcing_map = self.system.forcing_map(contact)
        gravity, n = self.system.gravity_force, self.size

        def rhs(t, x):
            height, rate = piece.height_and_rate(t)
            load = gravity + forcing_map @ np.array([height[0], rate[0], height[1], rate[1]])
            return np.concatenate([x[n:], self.solve_mass(load - damping @ x[n:]
                                                          - stiffness @ x[:n])])
        return rhs

    def jacobian(self, contact):
        """``df/dx`` in contact state ``contact`` (constant), as a dense matrix.

        Dense even for a sparse road: with a consistent FE mass the lower
        block ``-M^-1 [K, C]`` is full anyway. (The FE road works, but its
        spurious modes, up to ~1e6 rad/s, make an implicit solver take tiny
        steps: impractically slow.)
        """
        damping, stiffness = self.system.operators(contact)
        if sp.issparse(stiffness):
            damping, stiffness = damping.toarray(), stiffness.toarray()
        n = self.size
        lower = -self.solve_mass(np.hstack([stiffness, damping]))
        return np.vstack([np.hstack([np.zeros((n, n)), np.eye(n)]), lower])

    def verifying_values(self, t, x, piece):
        """``Qbar_j`` (N, Eq. 6) of both wheels, whatever the contact state."""
        system, n = self.system, self.size
        height, rate = piece.height_and_rate(t)
        return verifying_value(system.tyre_stiffness, system.tyre_damping,
                               system.tyre_gradient @ x[:n] + height,
                               system.tyre_gradient @ x[n:] + rate)

    def deflections(self, t, x, piece):
        """``(dz_j, dz_j')`` of both wheels: tyre deflection (m) and its rate (m/s)."""
        system, n = self.system, self.size
        height, rate = piece.height_and_rate(t)
        return system.tyre_gradient @ x[:n] + height, system.tyre_gradient @ x[n:] + rate

    def activation(self, t, x, piece, law):
        """What decides each wheel's state under ``law`` (:data:`CONTACT_LAWS`), N: the
        tyre spring-damper is active where it is >= 0 (continuous in ``t``)."""
        deflection, rate = self.deflections(t, x, piece)
        stiffness = np.broadcast_to(self.system.tyre_stiffness, (2,))
        verifying = verifying_value(self.system.tyre_stiffness, self.system.tyre_damping,
                                    deflection, rate)
        if law == "verifying-value":
            return verifying
        if law == "geometric":
            return np.minimum(stiffness * deflection, verifying)
        return stiffness * deflection  # "touching"

    def switch_events(self, contact, piece, law="verifying-value"):
        """Terminal events: the signed activation of each wheel falls through zero."""
        events = []
        for wheel in range(2):
            sign = 1.0 if contact[wheel] else -1.0

            def event(t, x, wheel=wheel, sign=sign):
                return sign * self.activation(t, x, piece, law)[wheel]
            event.terminal = True
            event.direction = -1
            events.append(event)
        return events

    def gap_events(self, piece):
        """Non-terminal events: each wheel's tyre deflection crosses zero (either way)."""
        events = []
        for wheel in range(2):
            def event(t, x, wheel=wheel):
                return self.deflections(t, x, piece)[0][wheel]
            event.terminal = False
            event.direction = 0
            events.append(event)
        return events


def _flip(contact, wheel):
    return tuple(1 - s if i == wheel else s for i, s in enumerate(contact))


class _ReferenceRun:
    """The bookkeeping of one :func:`solve_ivp_reference` run.

    Holds the first-order model, the ``solve_ivp`` options, the switch record
    and, when outputs are recorded, the output grid and the states on it.
    """

    def __init__(self, model, options, output_times=None, law="verifying-value"):
        self.model = model
        self.options = options
        self.law = law
        self.switches = []
        self.gap_crossings = ([], [])
        self.times = output_times
        self.outputs = None if output_times is None else np.full(
            (output_times.size, 2 * model.size), np.nan)

    def settle_at(self, t, x, contact):
        """Put every wheel in the state its contact law requires at ``t`` (a kink or 0).

        Eq. (6) by default: contact when ``Qbar >= 0``. ``Qbar`` jumps where
        the road slope jumps; neither it nor ``dz`` depends on the contact
        state, so one pass over the wheels is enough.
        """
        piece = _RoadPiece(self.model.system.scenario.profile, t)
        values = self.model.activation(t, x, piece, self.law)
        for wheel in range(2):
            if (values[wheel] >= 0.0) != bool(contact[wheel]):
                contact = _flip(contact, wheel)
                self.switches.append(Switch(float(t), wheel, contact[wheel]))
        return contact

    def integrate_piece(self, start, stop, x, contact, piece=None):
        """From ``start`` to ``stop``, restarting at every event.

        ``piece`` reads the road (default: the :class:`_RoadPiece` from
        ``start``, valid when no kink lies inside). Returns the state at
        ``stop`` and the contact state there.
        """
        model, t = self.model, start
        piece = _RoadPiece(model.system.scenario.profile, start) if piece is None else piece
        while t < stop:
            arguments = dict(self.options, **self._output_request(t, stop))
            if self.options["method"] in IMPLICIT_METHODS:
                arguments["jac"] = model.jacobian(contact)
            events = (model.switch_events(contact, piece, self.law) + model.gap_events(piece)
                      if model.system.separation else None)
            solution = solve_ivp(model.right_hand_side(contact, piece), (t, stop), x,
                                 events=events, **arguments)
            if solution.status < 0:
                raise RuntimeError(f"solve_ivp failed at t = {solution.t[-1]:.9g} s: "
                                   f"{solution.message}")
            self._store(solution.t, solution.y)
            fired = [(float(solution.t_events[j][0]), j) for j in range(2)
                     if events and solution.t_events[j].size]
            if events:  # the deflection's zero crossings, with the sign of its rate
                for wheel in range(2):
                    for crossing, state in zip(solution.t_events[2 + wheel],
                                               solution.y_events[2 + wheel]):
                        rate = model.deflections(crossing, state, piece)[1][wheel]
                        self.gap_crossings[wheel].append((float(crossing), rate < 0.0))
            if not fired:
                return solution.y[:, -1], contact
            t, wheel = min(fired)
            x = solution.y_events[wheel][0]
            contact = _flip(contact, wheel)
            self.switches.append(Switch(t, wheel, contact[wheel]))
            if self._switches_on_the_ground(t, x, piece, wheel):
                # the switch is the deflection's zero crossing itself, which the
                # restarted integration cannot see at its first instant
                self.gap_crossings[wheel].append((t, not contact[wheel]))
            if len(self.switches) > MAX_REFERENCE_SWITCHES:
                raise RuntimeError(f"more than {MAX_REFERENCE_SWITCHES} switches by t = "
                                   f"{t:.9g} s ({WHEELS[wheel]} wheel): chattering")
        return x, contact

    def _switches_on_the_ground(self, t, x, piece, wheel):
        """Whether a switch of ``wheel`` at ``t`` is decided by ``dz = 0`` (the touching
        and the geometric laws' re-activation) rather than by ``Qbar = 0``."""
        if self.law == "verifying-value":
            return False
        deflection, rate = self.model.deflections(t, x, piece)
        stiffness = float(np.broadcast_to(self.model.system.tyre_stiffness, (2,))[wheel])
        damping = float(np.broadcast_to(self.model.system.tyre_damping, (2,))[wheel])
        spring, damper = abs(stiffness * deflection[wheel]), abs(damping * rate[wheel])
        # at Qbar = 0 the two terms are equal and opposite; at dz = 0 the spring's is
        # the event location's residual only
        return spring <= GROUND_TOLERANCE * max(spring, damper)

    def _output_request(self, t, stop):
        """``t_eval`` for ``[t, stop]``: the output instants there and ``stop`` itself."""
        if self.times is None:
            return {}
        inside = self.times[(self.times >= t) & (self.times <= stop)]
        if inside.size == 0 or inside[-1] != stop:
            inside = np.append(inside, stop)  # so that the last column is the state at stop
        return {"t_eval": inside}

    def _store(self, times, states):
        """Keep the columns of ``states`` that lie on the output grid (``solve_ivp`` gives
        ``t = []``, a list, when an event ends a restart before any ``t_eval`` instant)."""
        times = np.asarray(times, dtype=float)
        if self.times is None or times.size == 0:
            return
        index = np.minimum(np.searchsorted(self.times, times), self.times.size - 1)
        on_grid = self.times[index] == times
        self.outputs[index[on_grid]] = states[:, on_grid].T


def solve_ivp_reference(scenario, road="galerkin", method="DOP853", rtol=1e-10, atol=1e-12,
                        separation=True, tyre_reading="centre", *, record_outputs=False,
                        restart_at_kinks=True, contact_law="verifying-value", **road_options):
    """The coupled model integrated by ``solve_ivp`` with events and restarts.

    How one would write the model with SciPy alone: the first-order form of
    the assembled system, terminal events on the verifying values (signed by
    the contact state, so that a zero crossing towards the other state fires),
    a restart in the new contact state at every event, and a restart at every
    road-slope kink (:meth:`~galerkin.profiles.RoadProfile.kink_times`),
    where the road is re-read from :meth:`~galerkin.profiles.RoadProfile.
    polynomial` and every wheel whose verifying value jumped across zero
    switches at once. At ``t = 0`` the same check is made (a bump may start
    there). Between kinks the road is the piece's own quadratic, so no step
    straddles a kink. Independent of the solver's integrators (see the module
    docstring).

    Parameters
    ----------
    scenario : Scenario
        Any road profile with ``kink_times()`` and ``polynomial(t)``.
    road : str or RoadModel
        As for :func:`galerkin.simulate`; ``**road_options`` go to its builder
        (e.g. ``modes=20, basis="full"``).
    method : str
        A :func:`scipy.integrate.solve_ivp` method; the implicit ones
        (:data:`IMPLICIT_METHODS`) get the exact Jacobian.
    rtol, atol : float
        ``solve_ivp`` tolerances (``atol`` in the units of ``x``: m, rad, m/s).
    separation : bool
        ``False``: bilateral tyres, no events (Sec. 2.5a).
    tyre_reading : {"centre", "patch-mean"}
        As for :class:`~galerkin.system.CoupledSystem`.
    record_outputs : bool
        Also evaluate the state at every output instant of the scenario
        (``t_eval``), as the integrators do: the like-for-like work of the
        speed benchmark. It does not change the steps taken, so neither the
        switches nor the final state.
    restart_at_kinks : bool
        ``True`` (default): as above. ``False``: one ``solve_ivp`` call per
        contact state over the whole run, restarts only at events - the
        form one writes first, and the form the speed benchmark's target is
        measured against. Its step control meets every kink as a jump of
        the slope, and a switch that falls at a kink, where the verifying
        value jumps rather than crosses zero, is located only as well as
        the event root-finder meets a jump (the paper's example has no such
        switch: its instants agree with the kink-restarted run's to about
        1e-12 s at rtol 1e-10). For comparison, not as the accuracy
        reference.

    contact_law : str
        What activates a wheel's tyre spring-damper (:data:`CONTACT_LAWS`):
        ``"verifying-value"`` (Eq. 6, the paper's and the solver's), or, as
        model-form alternatives the solver does not offer, ``"geometric"`` or
        ``"touching"``.

    Returns
    -------
    IvpReference
        Switches, separation intervals (the tyre inactive: zero force),
        contact-loss times, gap intervals (``dz < 0``: the wheel off the
        ground), the final state and (``record_outputs``) the states on the
        output grid.

    Raises
    ------
    ParameterError
        Unknown road model or road option (from :func:`galerkin.road_models.build_road`).
    RuntimeError
        ``solve_ivp`` failed, or more than :data:`MAX_REFERENCE_SWITCHES` switches.
    """
    if contact_law not in CONTACT_LAWS:
        raise ParameterError("contact_law", contact_law, "one of " + ", ".join(CONTACT_LAWS))
    system = CoupledSystem(scenario, build_road(scenario, road, **road_options),
                           separation=separation, tyre_reading=tyre_reading)
    grid = np.arange(scenario.run.sample_count) * scenario.run.time_step  # as simulate's
    end = float(grid[-1])
    run = _ReferenceRun(_FirstOrderSystem(system), {"method": method, "rtol": rtol,
                                                    "atol": atol},
                        grid if record_outputs else None, contact_law)
    x = np.concatenate([static_state(system).coordinates, np.zeros(system.size)])
    contact = (1, 1)
    if restart_at_kinks:
        kinks = [t for t in scenario.profile.kink_times() if 0.0 < t < end]
        for start, stop in zip([0.0] + kinks, kinks + [end]):
            if separation:  # at t = 0 a bump may start with a jump of Qbar, as at every kink
                contact = run.settle_at(start, x, contact)
            x, contact = run.integrate_piece(start, stop, x, contact)
    else:
        if separation:
            contact = run.settle_at(0.0, x, contact)
        x, contact = run.integrate_piece(0.0, end, x, contact,
                                         _WholeRoad(scenario.profile, end))
    intervals = separation_intervals(run.switches, (1, 1), end)
    loss = [sum(b - a for a, b in wheel) for wheel in intervals]
    gaps = [_gap_intervals(sorted(crossings), end) for crossings in run.gap_crossings]
    return IvpReference(switches=run.switches, separation_intervals=intervals,
                        contact_loss_time=dict(zip(WHEELS, loss)), final_state=x,
                        final_contact=contact, end_time=end, outputs=run.outputs,
                        gap_intervals=gaps)


def _gap_intervals(crossings, end):
    """``(start, end)`` of ``dz < 0`` from the deflection's zero crossings, s.

    ``crossings``: ``(t, downward)`` in time order. The static state compresses
    both tyres (``dz > 0`` at ``t = 0``) and ``dz`` is continuous (the road
    height is), so a gap opens at a downward crossing and closes at the next
    upward one; a crossing found again at a restart (same direction) is ignored.
    """
    intervals, opened = [], None
    for t, downward in crossings:
        if downward and opened is None:
            opened = t
        elif not downward and opened is not None:
            intervals.append((opened, t))
            opened = None
    if opened is not None:
        intervals.append((opened, end))
    return intervals


__all__ = ["CONTACT_LAWS", "EXACT_TERMS", "IvpReference", "beam_frequencies", "exact_first_bump_peak_force",
           "exact_static_terms", "fem_frequencies", "hetenyi_midspan", "series_tail",
           "sine_series_midspan",
           "solve_ivp_reference", "static_tyre_force", "vehicle_only_reference"]
