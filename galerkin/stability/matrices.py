"""The pieces of the coupled system that the eigen-solvers and the mechanism share.

Per contact state, the vehicle's matrices and the tyre coupling vectors of
the wheels in contact (:func:`vehicle_blocks`) and the number of rigid-body
zero eigenvalues (:func:`rigid_mode_count`); once per road model, the modes
of the road alone (:func:`road_modes`). The first-order matrix ``A(s)``
itself is built in :mod:`galerkin.augmented`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg as la

from ..augmented import as_dense
from ..vehicle import suspension_matrices


def active_wheels(state):
    """Indices of the wheels in contact in ``state``."""
    return [j for j in range(2) if state[j]]


def vehicle_blocks(system, state):
    """Vehicle matrices and coupling vectors of the wheels in contact.

    Returns
    -------
    mass, damping, stiffness : ndarray, shape (4, 4)
        The vehicle's own matrices (:func:`galerkin.vehicle.suspension_matrices`).
    g, h : ndarray, shape (m, size)
        Tyre gradients ``g_j`` and loads ``h_j`` of the ``m`` wheels in contact.
    """
    vehicle = system.scenario.vehicle
    mass, damping, stiffness = suspension_matrices(vehicle)
    active = active_wheels(state)
    g = system.tyre_gradient[active]          # (m, size)
    h = system.tyre_load[active]              # (m, size)
    return mass, damping, stiffness, g, h


def rigid_mode_count(system, state):
    """Number of rigid-body zero eigenvalues of ``A(s)``: twice the free rigid motions.

    A rigid motion ``x`` of the vehicle with no tyre of the state stretched
    (``K_v x = 0`` and ``g_j . x = 0`` for the active wheels) leaves the road
    at rest and meets no damper either, so it is a Jordan block of ``0``.
    """
    mass, damping, stiffness, g, h = vehicle_blocks(system, state)
    tyred = stiffness - system.tyre_stiffness * h[:, :4].T @ g[:, :4]
    values = np.linalg.svd(tyred, compute_uv=False)
    return 2 * int(np.sum(values <= 1e-10 * values.max()))


@dataclass(frozen=True)
class RoadModes:
    """Modes of the road alone: ``K_r phi = omega^2 M_r phi``, ``phi^T M_r phi = 1``.

    Attributes
    ----------
    omega_squared : ndarray, shape (n,)
    vectors : ndarray, shape (n, n)
        Columns ``phi_k`` (in the road model's own row scaling).
    damping_rate : float or None
        ``alpha`` with ``C_r = alpha M_r``; None if the damping is not
        proportional to the mass.
    """

    omega_squared: np.ndarray
    vectors: np.ndarray
    damping_rate: float

    @property
    def omega(self):
        """Natural frequencies, rad/s."""
        return np.sqrt(np.maximum(self.omega_squared, 0.0))


def road_modes(road):
    """The modes of ``road`` alone (:class:`RoadModes`).

    Diagonal roads (the sine bases) in closed form; others by a dense
    symmetric generalised eigen-decomposition.
    """
    if road.size == 0:
        return RoadModes(np.zeros(0), np.zeros((0, 0)), 0.0)
    mass, stiffness, damping = (as_dense(x) for x in (road.mass, road.stiffness, road.damping))
    rate = float(np.trace(damping) / np.trace(mass))
    proportional = np.abs(damping - rate * mass).max() <= 1e-12 * np.abs(damping).max() \
        if np.any(damping) else True
    diagonal = all(np.count_nonzero(x - np.diag(np.diag(x))) == 0
                   for x in (mass, stiffness))
    if diagonal:
        m = np.diag(mass)
        omega2 = np.diag(stiffness) / m
        order = np.argsort(omega2, kind="stable")
        vectors = np.zeros((road.size, road.size))
        vectors[order, np.arange(road.size)] = 1.0 / np.sqrt(m[order])
        omega2 = omega2[order]
    else:
        omega2, vectors = la.eigh(stiffness, mass, driver="gvd")
    return RoadModes(omega2, vectors, rate if proportional else None)


__all__ = ["active_wheels", "vehicle_blocks", "rigid_mode_count", "RoadModes", "road_modes"]
