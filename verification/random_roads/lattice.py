"""Down-crossings of zero by the tyre force: the Gaussian model on the kink lattice.

On the piecewise-linear road the slope jumps at every sample, and with it the
tyre force, by ``c_L V Delta s`` (the coordinates and their rates are
continuous): a wheel of the linear system "leaves the road" mostly *at a
kink*, where ``F(t-) > 0 > F(t+)``, a crossing Rice's formula for a smooth
process does not count; the rest cross zero *within a piece*, between two
kinks, where ``F(t_m+) > 0 > F(t_(m+1)-)``. At constant speed the kinks are the
lattice ``t_m = m dT``, ``dT = dx / V``, and between two of them the system is
linear and time-invariant with the road data ``d_m = [h_m, V s_m, 0]`` per
track (``s_m = (h_(m+1) - h_m) / dx``), so the state ``x = [q, q']`` (the
dynamic part) obeys

    x_(m+1) = G_xx x_m + G_xd d_m,    G = expm(A dT)            (A: galerkin.augmented).

For one harmonic ``h_m = exp(i theta m)`` (``theta = 2 pi n dx``) the
stationary response is ``x_m = X exp(i theta m)`` with
``X = (exp(i theta) I - G_xx)^-1 G_xd delta``, ``delta = [1, V (e^(i theta) - 1) / dx, 0]``;
the force just after the kink is ``c . [X; delta]`` and just before it
``c . [X; delta^-]`` with ``delta^- = [1, V (e^(i theta) - 1) / (dx e^(i theta)), 0]``
(the height is continuous, the rate is the previous piece's); just before the
next kink it is ``c . G [X; delta]`` (the piece propagated: by stationarity
``e^(i theta)`` times the force just before this kink). Summing the harmonics' powers (with
the tracks' correlation) gives the exact Gaussian-model variances of ``F(t-)``
and ``F(t+)``, their covariance across a kink and the covariance of
``F(t_m+)`` and ``F(t_(m+1)-)`` along a piece (:class:`KinkMoments`), and the
rate of down-crossings

    nu = [P(F(t_m-) > 0 > F(t_m+)) + P(F(t_m+) > 0 > F(t_(m+1)-))] / dT,

``(F, F)`` jointly normal with mean ``F_static``: the first term the crossings
by a jump, the second those within a piece. The second counts a piece whose
ends have opposite signs, so it takes at most one crossing per piece: a
second would need the smooth force to turn back within ``dT`` (at most 9 ms at
20 km/h), against the wheel hop's period of about 0.1 s.

No parameter is fitted: the same spectrum, the same straight lines between
samples and the same system as :mod:`~verification.random_roads.spectra`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.linalg as la
from scipy.integrate import quad
from scipy.special import ndtr

from galerkin.augmented import AugmentedLayout, augmented_matrix, verifying_rows

from .spectra import road_harmonics


@dataclass(frozen=True)
class KinkMoments:
    """Second moments of the dynamic tyre force on the kink lattice, per wheel (arrays (2,),
    N^2; module docstring).

    Attributes
    ----------
    before, after : ndarray
        Variances of ``F(t_m-)`` and ``F(t_m+)``.
    across : ndarray
        Covariance of ``F(t_m-)`` and ``F(t_m+)``: across a kink.
    along : ndarray
        Covariance of ``F(t_m+)`` and ``F(t_(m+1)-)``: along a piece.
    """

    before: np.ndarray
    after: np.ndarray
    across: np.ndarray
    along: np.ndarray

    def scaled(self, factor):
        """The moments of a road whose heights are ``sqrt(factor)`` times these'."""
        return KinkMoments(*(factor * getattr(self, name)
                             for name in ("before", "after", "across", "along")))


def harmonic_forces(system, profile):
    """The dynamic tyre forces of each road harmonic of unit height on the kink lattice
    (module docstring): ``before``, ``after``, ``before_next`` - ``F(t_m-)``, ``F(t_m+)``
    and ``F(t_(m+1)-)`` at ``m = 0`` - complex arrays [harmonic, wheel, track], N/m."""
    layout = AugmentedLayout.of(system)
    first = layout.first_order
    interval = profile.spacing / profile.speed
    propagator = la.expm(augmented_matrix(system, (1, 1)) * interval)
    transition = propagator[first, first]
    rows = verifying_rows(system)
    n, _, _ = road_harmonics(profile)
    turn = np.exp(2j * math.pi * n * profile.spacing)
    size = transition.shape[0]
    after = np.zeros((n.size, 2, 2), dtype=complex)                # [harmonic, wheel, track]
    before = np.zeros_like(after)
    before_next = np.zeros_like(after)                              # F(t_(m+1)-)
    for track in range(2):
        data = layout.road_data(track)
        now = np.zeros((n.size, 3), dtype=complex)
        now[:, 0] = 1.0
        now[:, 1] = profile.speed * (turn - 1.0) / profile.spacing
        previous = now.copy()
        previous[:, 1] = now[:, 1] / turn
        forcing = now @ propagator[first, data].T                   # (K, size)
        states = np.linalg.solve(turn[:, None, None] * np.eye(size)[None] - transition[None],
                                 forcing[:, :, None])[:, :, 0]
        start = np.zeros((n.size, layout.dimension), dtype=complex)  # z(t_m+), dynamic part
        start[:, first] = states
        start[:, data] = now
        end = start @ propagator.T                                   # z(t_(m+1)-)
        for wheel in range(2):
            dynamic = states @ rows[wheel, first]
            after[:, wheel, track] = dynamic + now @ rows[wheel, data]
            before[:, wheel, track] = dynamic + previous @ rows[wheel, data]
            before_next[:, wheel, track] = end @ rows[wheel]
    return before, after, before_next


def kink_moments(system, profile):
    """The :class:`KinkMoments` of ``system`` on ``profile``'s stationary random road."""
    before, after, before_next = harmonic_forces(system, profile)
    _, amplitude, rho = road_harmonics(profile)
    weights = amplitude ** 2 / 2.0

    def covariance(a, b):
        """``E[Re a Re b]`` summed over the harmonics, both tracks, with their correlation."""
        return weights @ np.real(a[:, :, 0] * b[:, :, 0].conj() + a[:, :, 1] * b[:, :, 1].conj()
                                 + rho[:, None] * (a[:, :, 0] * b[:, :, 1].conj()
                                                   + a[:, :, 1] * b[:, :, 0].conj()))

    return KinkMoments(before=covariance(before, before), after=covariance(after, after),
                       across=covariance(before, after), along=covariance(after, before_next))


def crossing_probability(level, var_before, var_after, cov):
    """``P(F- > 0 > F+)`` for ``(F-, F+)`` jointly normal with mean ``level`` (> 0): a
    down-crossing of zero from a force ``F-`` to a later one ``F+``.

    Computed as ``phi(b) int_0^inf exp(-b w - w^2/2) Phi(g(w)) dw``
    (``b = level / sd+``, ``F+ = level - sd+ (b + w)``, ``g``: the standardised
    ``F- > 0`` given ``F+``), which keeps its relative accuracy far in the tail.
    """
    sd_after, sd_before = math.sqrt(var_after), math.sqrt(var_before)
    correlation = cov / (sd_after * sd_before)
    residual = sd_before * math.sqrt(max(1.0 - correlation ** 2, 0.0))
    b = level / sd_after

    def integrand(w):
        z = -b - w                                      # standardised F+ (below zero)
        mean_before = level + correlation * sd_before * z
        given = ndtr(mean_before / residual) if residual > 0.0 else float(mean_before > 0.0)
        return math.exp(-b * w - 0.5 * w * w) * given

    integral, _ = quad(integrand, 0.0, math.inf, epsabs=0.0, epsrel=1e-10, limit=200)
    return math.exp(-0.5 * b * b) / math.sqrt(2.0 * math.pi) * integral


def crossing_rates(moments, interval, level):
    """The rates of down-crossings of zero by ``level + F_dynamic`` by a jump at the kinks
    and within the pieces, per wheel: two arrays (2,), 1/s (module docstring).

    ``moments`` are :class:`KinkMoments`, ``interval`` the time between two kinks, s.
    """
    level = np.broadcast_to(np.asarray(level, dtype=float), (2,))
    jumps = [crossing_probability(level[j], moments.before[j], moments.after[j],
                                  moments.across[j]) for j in range(2)]
    pieces = [crossing_probability(level[j], moments.after[j], moments.before[j],
                                   moments.along[j]) for j in range(2)]
    return np.array(jumps) / interval, np.array(pieces) / interval


__all__ = ["KinkMoments", "harmonic_forces", "kink_moments", "crossing_probability",
           "crossing_rates"]
