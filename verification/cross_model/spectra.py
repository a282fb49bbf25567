"""Eigenvalues and decay rates that the cross-model study computes itself.

The largest real part of the coupled system's eigenvalues (dense, apart
from :mod:`galerkin.stability`), the road's highest natural frequency, and
the decay rate of one mode's free vibration under generalized-alpha.
"""

from __future__ import annotations

import math

import numpy as np
import scipy.linalg as la

from galerkin.system import CoupledSystem


def max_real_part(road, scenario, state=(1, 1), tyre_reading="centre"):
    """Largest real part (1/s) of the coupled first-order system's eigenvalues.

    Dense: ``A = [[0, I], [-M^-1 K(s), -M^-1 C(s)]]`` for contact state ``s``
    (computed here, independently of :mod:`galerkin.stability`).
    Returns ``(max Re lambda, |lambda| of that eigenvalue)``.
    """
    system = CoupledSystem(scenario, road, tyre_reading=tyre_reading)
    damping, stiffness = system.operators(state)
    mass = system.mass
    if hasattr(mass, "toarray"):
        mass, damping, stiffness = mass.toarray(), damping.toarray(), stiffness.toarray()
    n = mass.shape[0]
    matrix = np.zeros((2 * n, 2 * n))
    matrix[:n, n:] = np.eye(n)
    matrix[n:, :n] = -la.solve(mass, stiffness)
    matrix[n:, n:] = -la.solve(mass, damping)
    values = la.eigvals(matrix)
    i = int(np.argmax(values.real))
    return float(values.real[i]), float(abs(values[i]))


def road_frequency_range(road):
    """Largest natural frequency of the road alone (rad/s)."""
    mass, stiffness = road.mass, road.stiffness
    if hasattr(mass, "toarray"):
        mass, stiffness = mass.toarray(), stiffness.toarray()
    return float(np.sqrt(la.eigh(stiffness, mass, eigvals_only=True).max()))


def alpha_decay_rate(rho, omega, sigma, step, span=1.0, window=64):
    """Decay rate (1/s) of a mode's free vibration under generalized-alpha.

    Mode ``x'' + 2 sigma x' + omega^2 x = 0`` (``sigma`` 1/s, ``omega``
    rad/s), step ``step`` s, Chung-Hulbert parameters for ``rho_inf = rho``
    as in :mod:`galerkin.integrators.implicit`. The free vibration from
    ``x = 1, x' = 0`` (consistent ``x''``) is propagated with the method's
    amplification matrix, formed in the scaled variables ``(x, h x', h^2 x'')``
    (well conditioned for ``omega h >> 1``), and the rate is read off the
    envelope ``max |x|`` over ``window`` steps at the start and after
    ``span`` seconds (shortened tenfold while the envelope underflows); the
    window is widened to the period of ``|x_n|`` (slow modes, and the slow
    beat of a near-Nyquist oscillation).
    The exact rate is ``sigma``.

    Returns
    -------
    float
        ``ln(envelope_start / envelope_end) / elapsed``, 1/s.
    """
    am = (2.0 * rho - 1.0) / (rho + 1.0)
    af = rho / (rho + 1.0)
    gamma = 0.5 - am + af
    beta = 0.25 * (1.0 - am + af) ** 2
    big, small = omega * step, 2.0 * sigma * step
    new = np.array([[1.0, 0.0, -beta],
                    [0.0, 1.0, -gamma],
                    [(1 - af) * big ** 2, (1 - af) * small, 1 - am]])
    old = np.array([[1.0, 1.0, 0.5 - beta],
                    [0.0, 1.0, 1 - gamma],
                    [-af * big ** 2, -af * small, -am]])
    amplification = np.linalg.solve(new, old)
    # |x_n| repeats after pi / theta steps (theta: the discrete phase per step,
    # folded to [0, pi/2] - near pi the mode is a Nyquist oscillation with a slow beat)
    angles = np.abs(np.angle(la.eigvals(amplification)))
    angles = np.minimum(angles, math.pi - angles)
    angles = angles[angles > 1e-12]
    if angles.size:
        window = max(window, int(math.pi / angles.min()) + 2)
    def envelope(z):
        peak = 0.0
        for _ in range(window):
            peak = max(peak, abs(z[0]))
            z = amplification @ z
        return peak

    start = np.array([1.0, 0.0, -big ** 2])
    first = envelope(start)
    while True:  # shorten the span until the envelope is still representable
        steps = max(int(round(span / step)), window)
        last = envelope(np.linalg.matrix_power(amplification, steps) @ start)
        if last > 1e-200 or steps == window:
            return math.log(first / max(last, 1e-300)) / (steps * step)
        span /= 10.0
