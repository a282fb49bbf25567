"""The augmented state of the coupled system and its autonomous matrix, written once.

Between two events (a road kink or a contact switch) the coupled
system ``M q'' + C(s) q' + K(s) q = F(t, s)`` (:mod:`galerkin.system`) is
linear and time-invariant, and each wheel's road height is a polynomial in
time of the profile's degree ``d`` (:attr:`~galerkin.profiles.RoadProfile.road_degree`:
2, or 3 for an enveloped road with curved features). Appending the constant 1
and each wheel's road Taylor data makes it autonomous:

    z = [q, q', 1, r_1, r_1', r_1'', r_2, r_2', r_2''],    z' = A(s) z,

with ``(r_j'')' = 0``; on a road of degree 3 each wheel's data end with
``r_j'''`` (``(r_j'')' = r_j'''``, ``(r_j''')' = 0``); a road of degree 2 has no
such entries.
A system with extra forcing (:mod:`galerkin.forcing`) appends
its exosystem ``theta`` (``theta' = Lambda theta``, its forces ``B(s) theta`` in the
accelerations): ``z = [q, q', 1, road data, theta]``. :class:`AugmentedLayout` says where each part of
``z`` sits; :func:`augmented_matrix` builds ``A(s)``, :func:`first_order_matrix`
its leading block ``[[0, I], [-M^-1 K(s), -M^-1 C(s)]]`` (the matrix whose
eigenvalues decide stability), :func:`verifying_rows` the rows ``c_j``
with ``Qbar_j = c_j . z`` (Eq. 6), and :func:`observation_matrix` the rows
giving what a recorder stores. Used by the event integrator
(:mod:`galerkin.integrators.event`), the eigen-solvers
(:mod:`galerkin.stability`) and the energy accounting (:mod:`galerkin.energy`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg as la
import scipy.sparse as sp


@dataclass(frozen=True)
class AugmentedLayout:
    """Index layout of ``z = [q, q', 1, r_1, r_1', r_1'', r_2, r_2', r_2'', theta]``.

    On a road of degree 3 each wheel's road data are ``r_j, r_j', r_j'', r_j'''``.

    Parameters
    ----------
    coordinates : int
        Number of generalised coordinates ``4 + n`` (``CoupledSystem.size``).
    forcing : int
        Size ``K`` of the extra forcing's exosystem ``theta`` (0: none).
    road_degree : {2, 3}
        Degree ``d`` of the road in time between kinks
        (:attr:`~galerkin.profiles.RoadProfile.road_degree`).

    Examples
    --------
    >>> layout = AugmentedLayout(9)
    >>> layout.dimension, layout.constant, layout.road_data(1)
    (25, 18, slice(22, 25, None))
    >>> AugmentedLayout(9, forcing=3).forcing_data
    slice(25, 28, None)
    >>> AugmentedLayout(9, road_degree=3).road_data(1)
    slice(23, 27, None)
    """

    coordinates: int
    forcing: int = 0
    road_degree: int = 2

    def __post_init__(self):
        assert self.road_degree in (2, 3), self.road_degree

    @classmethod
    def of(cls, system):
        """The layout of a :class:`~galerkin.system.CoupledSystem` (the degree: its
        scenario's profile's)."""
        return cls(system.size, system.extra_size, system.scenario.profile.road_degree)

    @property
    def road_data_size(self):
        """Road Taylor data per wheel, ``d + 1``."""
        return self.road_degree + 1

    @property
    def dimension(self):
        """Length of ``z``: ``2 (4 + n) + 1 + 2 (d + 1) + K``."""
        return 2 * self.coordinates + 1 + 2 * self.road_data_size + self.forcing

    @property
    def forcing_data(self):
        """Slice of the extra forcing's ``theta`` (empty without extra forcing)."""
        return slice(self.dimension - self.forcing, self.dimension)

    @property
    def positions(self):
        """Slice of ``q``."""
        return slice(0, self.coordinates)

    @property
    def velocities(self):
        """Slice of ``q'``."""
        return slice(self.coordinates, 2 * self.coordinates)

    @property
    def vehicle_velocities(self):
        """Slice of the vehicle's four velocities in ``q'``."""
        return slice(self.coordinates, self.coordinates + 4)

    @property
    def road_velocities(self):
        """Slice of the road model's part of ``q'`` (after the vehicle's four)."""
        return slice(self.coordinates + 4, 2 * self.coordinates)

    @property
    def first_order(self):
        """Slice of ``[q, q']``, the state of the first-order system."""
        return slice(0, 2 * self.coordinates)

    @property
    def constant(self):
        """Index of the constant 1 (carries gravity)."""
        return 2 * self.coordinates

    def road_height(self, wheel):
        """Index of ``r_j`` of ``wheel`` (0 = left, 1 = right)."""
        return self.constant + 1 + self.road_data_size * wheel

    def road_rate(self, wheel):
        """Index of ``r_j'``."""
        return self.road_height(wheel) + 1

    def road_curvature(self, wheel):
        """Index of ``r_j''``."""
        return self.road_height(wheel) + 2

    def road_derivative(self, wheel, order):
        """Index of the ``order``-th time derivative of ``r_j`` (0 .. d)."""
        return self.road_height(wheel) + order

    def road_data(self, wheel):
        """Slice of ``[r_j, r_j', r_j'']`` (``.., r_j'''`` on a road of degree 3)."""
        start = self.road_height(wheel)
        return slice(start, start + self.road_data_size)

    def set_road(self, z, road_data):
        """Write both wheels' road data into ``z`` (in place).

        Parameters
        ----------
        z : ndarray, shape (dimension,) or (K, dimension)
        road_data : ndarray, shape (2, d + 1) or (2, K, d + 1)
            Per wheel ``[r_j, r_j', r_j'']`` (m, m/s, m/s^2; ``r_j'''``, m/s^3, on a
            road of degree 3), as :meth:`~galerkin.profiles.RoadProfile.polynomial`
            gives them.
        """
        for wheel in range(2):
            z[..., self.road_data(wheel)] = road_data[wheel]


def as_dense(matrix):
    """``matrix`` as a dense ndarray (sparse matrices are converted)."""
    return matrix.toarray() if sp.issparse(matrix) else np.asarray(matrix)


def solve_with_mass(mass, right, divide_diagonal=True):
    """``M^-1 right`` for the symmetric positive definite mass matrix ``M``.

    Parameters
    ----------
    mass : ndarray, shape (size, size)
    right : ndarray, shape (size, k)
    divide_diagonal : bool
        Divide directly when ``M`` is diagonal (the sine bases); otherwise
        always a Cholesky solve. Both are exact to round-off; the energy
        accounting keeps the Cholesky solve so that its numbers stay as
        they were.
    """
    if divide_diagonal and np.count_nonzero(mass - np.diag(np.diag(mass))) == 0:
        return right / np.diag(mass)[:, None]
    return la.solve(mass, right, assume_a="pos")


def first_order_matrix(system, state):
    """The dense first-order matrix ``A(s) = [[0, I], [-M^-1 K(s), -M^-1 C(s)]]``.

    Size ``2 (4 + n)``: the leading block of :func:`augmented_matrix`.
    """
    state = tuple(int(v) for v in state)
    damping, stiffness = system.operators(state)
    mass = as_dense(system.mass)
    damping, stiffness = as_dense(damping), as_dense(stiffness)
    n = system.size
    matrix = np.zeros((2 * n, 2 * n))
    matrix[:n, n:] = np.eye(n)
    matrix[n:] = solve_with_mass(mass, np.hstack([-stiffness, -damping]))
    return matrix


def augmented_matrix(system, state, divide_diagonal=True):
    """``A(s)`` of the augmented system ``z' = A(s) z`` (:class:`AugmentedLayout`).

    The rows of ``q'`` hold the accelerations
    ``M^-1 (-K(s) q - C(s) q' + g f_gravity + sum_j s_j h_j (k_L r_j + c_L r_j') + B(s) theta)``;
    the road rows shift each wheel's Taylor data (``r' = r'``, ``(r')' = r''``,
    ``(r'')' = 0``, or on a road of degree 3 ``(r'')' = r'''``, ``(r''')' = 0``); the
    rows of ``theta`` hold ``Lambda`` (extra forcing only).

    Parameters
    ----------
    system : CoupledSystem
    state : tuple
        Contact state ``(s_1, s_2)``.
    divide_diagonal : bool
        See :func:`solve_with_mass`.

    Returns
    -------
    ndarray, shape (dimension, dimension)
    """
    layout = AugmentedLayout.of(system)
    n = system.size
    damping, stiffness = (as_dense(x) for x in system.operators(state))
    mass = as_dense(system.mass)
    forcing = np.zeros((n, layout.dimension - 2 * n))  # columns of [1, r_1 .., r_2'', theta]
    forcing[:, 0] = system.gravity_force
    road_columns = [layout.road_height(0), layout.road_rate(0),
                    layout.road_height(1), layout.road_rate(1)]
    forcing[:, [c - layout.constant for c in road_columns]] = system.forcing_map(state)
    if layout.forcing:
        forcing[:, layout.forcing_data.start - layout.constant:] = system.extra_matrix(state)
    right = np.hstack([-stiffness, -damping, forcing])
    matrix = np.zeros((layout.dimension, layout.dimension))
    matrix[layout.positions, layout.velocities] = np.eye(n)
    matrix[layout.velocities] = solve_with_mass(mass, right, divide_diagonal)
    for wheel in range(2):
        for order in range(layout.road_degree):  # (d^k r / dt^k)' = d^(k+1) r / dt^(k+1)
            matrix[layout.road_derivative(wheel, order),
                   layout.road_derivative(wheel, order + 1)] = 1.0
    if layout.forcing:
        matrix[layout.forcing_data, layout.forcing_data] = system.extra_forcing.generator
    return matrix


def verifying_rows(system):
    """Rows ``c_j`` (shape (2, dimension)) with ``Qbar_j = c_j . z``, N.

    ``Qbar_j = k_L (g_j . q + r_j) + c_L (g_j . q' + r_j')`` (Eq. 6).
    """
    layout = AugmentedLayout.of(system)
    rows = compression_rows(system)
    for wheel in range(2):
        rows[wheel, layout.velocities] = system.tyre_damping * system.tyre_gradient[wheel]
        rows[wheel, layout.road_rate(wheel)] = system.tyre_damping
    return rows


def compression_rows(system):
    """Rows ``d_j`` (shape (2, dimension)) with ``k_L dz_j = d_j . z``, N: the tyre
    spring's part of :func:`verifying_rows`."""
    layout = AugmentedLayout.of(system)
    rows = np.zeros((2, layout.dimension))
    for wheel in range(2):
        rows[wheel, layout.positions] = system.tyre_stiffness * system.tyre_gradient[wheel]
        rows[wheel, layout.road_height(wheel)] = system.tyre_stiffness
    return rows


def observation_matrix(system, matrix, columns):
    """Rows ``O`` with ``O z`` = one row of a recorder's table (shape (width, dimension)).

    Parameters
    ----------
    system : CoupledSystem
    matrix : ndarray
        ``A(s)`` of the contact state (:func:`augmented_matrix`): the
        accelerations are rows of it.
    columns : dict
        Column name -> slice, as :attr:`galerkin.integrators.common.Recorder.columns`:
        ``coordinates``, ``velocities``, ``accelerations`` (the first
        ``stored`` coordinates), ``verifying`` (``Qbar_j``, N),
        ``tyre_deflection`` (``dz_j = g_j . q + r_j``, m) and
        ``road_deflection`` (the road rows of ``g_j`` on the road
        coordinates, m).
    """
    layout = AugmentedLayout.of(system)
    width = max(c.stop for c in columns.values())
    rows = np.zeros((width, layout.dimension))
    stored = columns["coordinates"].stop - columns["coordinates"].start
    eye = np.eye(stored)
    rows[columns["coordinates"], layout.positions.start:layout.positions.start + stored] = eye
    rows[columns["velocities"], layout.velocities.start:layout.velocities.start + stored] = eye
    rows[columns["accelerations"]] = matrix[layout.velocities][:stored]
    rows[columns["verifying"]] = verifying_rows(system)
    deflection = np.zeros((2, layout.dimension))
    deflection[:, layout.positions] = system.tyre_gradient
    for wheel in range(2):
        deflection[wheel, layout.road_height(wheel)] = 1.0
    rows[columns["tyre_deflection"]] = deflection
    rows[columns["road_deflection"], 4:system.size] = system.reading_rows
    return rows


__all__ = ["AugmentedLayout", "as_dense", "compression_rows",
           "solve_with_mass", "first_order_matrix", "augmented_matrix", "verifying_rows",
           "observation_matrix"]
