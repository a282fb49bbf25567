"""The shape of one coupled mode in the wheel regions.

The worst mode's shape is the null vector of ``Q(l) = l^2 M + l C(s) + K(s)``
(two steps of inverse iteration with a sparse LU for the FE road); its
relative residual is reported, an independent check that the eigenvalue
belongs to the (sparse) operator.
"""

from __future__ import annotations

import warnings

import numpy as np
import scipy.linalg as la
import scipy.sparse.linalg as spla

from ..augmented import as_dense
from .records import ModeShape


def mode_shape(system, state, eigenvalue, samples=81):
    """Shape of the coupled mode of ``eigenvalue`` in the wheel regions (:class:`ModeShape`).

    Two steps of inverse iteration on ``Q(l) = l^2 M + l C(s) + K(s)``.
    Returns None for a road without coordinates or without :meth:`deflection`.
    """
    road = system.road
    if road.size == 0:
        return None
    lam = complex(eigenvalue)
    damping, stiffness = system.operators(tuple(state))
    shifted = lam * (1.0 + 1e-11)
    if system.sparse:
        def matrix(x):
            return (x * x * system.mass + x * damping + stiffness).tocsc().astype(complex)
        solve = spla.splu(matrix(shifted)).solve
        exact = matrix(lam)
        norm = spla.norm(exact, 1)
    else:
        def matrix(x):
            return x * x * as_dense(system.mass) + x * as_dense(damping) + as_dense(stiffness)
        factor = la.lu_factor(matrix(shifted), check_finite=False)

        def solve(rhs):
            return la.lu_solve(factor, rhs, check_finite=False)
        exact = matrix(lam)
        norm = np.abs(exact).sum(axis=0).max()
    vector = np.ones(system.size, dtype=complex)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for _ in range(2):
            vector = solve(vector)
            vector /= np.abs(vector).max()
    residual = float(np.abs(exact @ vector).max() / (norm * np.abs(vector).max()))
    a = vector[4:]
    half = system.scenario.vehicle.wheel_width
    length = system.scenario.road_beam.length
    y = np.array([np.clip(np.linspace(c - 2 * half, c + 2 * half, samples), 0.0, length)
                  for c in system.scenario.wheel_positions])
    try:
        w = np.array([road.deflection(a, row) for row in y])
    except NotImplementedError:
        return None
    peak = np.unravel_index(np.argmax(np.abs(w)), w.shape)
    turn = np.conj(w[peak]) / abs(w[peak]) ** 2  # peak -> +1
    w = (w * turn).real
    centre = (road.reading @ a * turn).real
    patch = None if road.patch_mean_reading is None else (road.patch_mean_reading @ a * turn).real
    return ModeShape(y=y, w=w, centre=centre,
                     patch_mean=patch if patch is not None else np.full(2, np.nan),
                     wheel=int(peak[0]), residual=residual)


__all__ = ["mode_shape"]
