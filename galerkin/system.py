"""The coupled vehicle-road system ``M q'' + C(s) q' + K(s) q = F(t, s)`` (Eqs. 43-47).

Generalised coordinates ``q = [u_b, psi_b, u_c, psi_c, a_1 .. a_n]``: the
vehicle's four (:mod:`galerkin.vehicle`) followed by the road model's
(:mod:`galerkin.road_models.road_model`). For any road model the tyre couples them through
two vectors per wheel:

* ``g_j`` with ``dz_j = g_j . q + r_Dj`` (tyre deflection, Eq. 3):
  ``g_j = [-(base row of wheel j), reading_j]``, where ``reading_j`` is the
  road model's centre reading (the paper, ``tyre_reading="centre"``) or its
  patch-mean reading (``tyre_reading="patch-mean"``, energy-consistent; see
  :data:`galerkin.road_models.road_model.TYRE_READINGS`);
* ``h_j``, the generalised force of a unit tyre force of wheel ``j``: up on
  the axle, down on the road: ``h_j = [base row of wheel j, -load_j]``.

With the tyre force ``F_Lj = s_j Qbar_j`` and ``Qbar_j = k_L dz_j + c_L dz_j'``,

    K(s) = K_0 - k_L sum_j s_j h_j g_j^T,    C(s) = C_0 - c_L sum_j s_j h_j g_j^T,
    F(t, s) = g f_gravity + sum_j s_j h_j (k_L r_Dj + c_L r_Dj').

For the Galerkin road this reproduces Eqs. (44)-(47) term by term (see
``test_stiffness_and_damping_matrices_equation_47`` in
``tests/test_hand_derived.py``). The four contact states are assembled once, on
first use, never per time step.

Extra forces ``F_x(t, s) = B(s) theta(t)`` (:class:`galerkin.forcing.ExtraForcing`,
option ``extra_forcing``; manufactured solutions) add to ``F(t, s)``:
``B(s) = [vehicle; Pi(beam)] + H (tyre + diag(s) gated)`` with ``H = [h_1, h_2]`` and
``Pi`` the road model's projection of a distributed load
(:meth:`~galerkin.road_models.road_model.RoadModel.distributed_load`). Without them
nothing here changes, to the bit.

With the patch-mean reading ``diag(1, 1, 1, 1, row_scale) h_j = -g_j``, so
after scaling the road rows by ``row_scale`` the tyre terms become
``+k_L g_j g_j^T`` and ``+c_L g_j g_j^T``: symmetric positive semi-definite,
and the coupled system is passive in every contact state. With the centre
reading they are not symmetric (:mod:`galerkin.stability`).
"""

from __future__ import annotations

import hashlib
import itertools

import numpy as np
import scipy.sparse as sp

from .errors import ParameterError
from .road_models import TYRE_READINGS
from .vehicle import gravity_load, suspension_matrices, tyre_base_rows

CONTACT_STATES = tuple(itertools.product((1, 0), repeat=2))
"""All contact states ``(s_1, s_2)``: (1, 1), (1, 0), (0, 1), (0, 0)."""


class CoupledSystem:
    """Vehicle + road + contact coupling for one scenario.

    Parameters
    ----------
    scenario : Scenario
    road : RoadModel
    separation : bool
        ``False`` fixes ``s = (1, 1)`` (bilateral tyres, Sec. 2.5a).
    tyre_reading : {"centre", "patch-mean"}
        How the tyre reads the road deflection (:data:`~galerkin.road_models.road_model.TYRE_READINGS`):
        at the patch centre (the paper, default) or as the patch mean.
    extra_forcing : ExtraForcing, optional
        Extra generalised forces (:mod:`galerkin.forcing`); checked here.

    Attributes
    ----------
    size : int
        Number of coordinates ``4 + n``.
    mass : ndarray or sparse matrix
    gravity_force : ndarray
        ``g f_gravity``, N (vehicle rows) and road-row units.
    tyre_gradient : ndarray, shape (2, size)
        ``g_j`` rows.
    tyre_load : ndarray, shape (2, size)
        ``h_j`` rows.
    states : tuple of tuple
        Contact states the run may visit.
    tyre_reading : str
    reading_rows : ndarray, shape (2, n)
        The road rows of ``g_j``: ``road.reading`` or ``road.patch_mean_reading``.
    extra_forcing : ExtraForcing or None
    extra_size : int
        ``K``, the extra forcing's exosystem size; 0 without extra forcing.
    """

    def __init__(self, scenario, road, separation=True, tyre_reading="centre",
                 extra_forcing=None):
        if tyre_reading not in TYRE_READINGS:
            raise ParameterError("tyre_reading", tyre_reading,
                                 "one of " + ", ".join(TYRE_READINGS))
        if tyre_reading == "patch-mean":
            if road.patch_mean_reading is None:
                raise ParameterError("tyre_reading", tyre_reading,
                                     f"'centre': road model {road.name!r} has no "
                                     "patch_mean_reading")
            reading = np.asarray(road.patch_mean_reading, dtype=float)
        else:
            reading = np.asarray(road.reading, dtype=float)
        self.scenario = scenario
        self.road = road
        self.separation = bool(separation)
        self.tyre_reading = tyre_reading
        self.reading_rows = reading
        vehicle = scenario.vehicle
        self.tyre_stiffness = vehicle.tyre_stiffness
        self.tyre_damping = vehicle.tyre_damping
        self.size = 4 + road.size
        self.sparse = road.is_sparse
        mass_v, damping_v, stiffness_v = suspension_matrices(vehicle)
        self.mass = self._block_diag(mass_v, road.mass)
        self._damping_base = self._block_diag(damping_v, road.damping)
        self._stiffness_base = self._block_diag(stiffness_v, road.stiffness)
        gravity = scenario.run.gravity
        self.gravity_force = gravity * np.concatenate(
            [gravity_load(vehicle), road.gravity_load])
        base = tyre_base_rows(vehicle)
        self.tyre_gradient = np.hstack([-base, reading])
        self.tyre_load = np.hstack([base, -road.load])
        self.states = CONTACT_STATES if self.separation else ((1, 1),)
        self._operators = {}
        self._fingerprint = None
        self.extra_forcing = extra_forcing
        self.extra_size = 0
        if extra_forcing is not None:
            self._set_extra_forcing(extra_forcing)

    def _set_extra_forcing(self, extra):
        """Check ``extra`` and assemble the state-independent part of ``B(s)``."""
        from .forcing import ExtraForcing
        if not isinstance(extra, ExtraForcing):
            raise ParameterError("extra_forcing", extra, "a galerkin.forcing.ExtraForcing or None")
        extra.check()
        size = self.extra_size = extra.size
        base = np.zeros((self.size, size))
        if extra.vehicle is not None:
            base[:4] = extra.vehicle
        if extra.beam is not None:
            width = self.scenario.road_beam.width

            def line_load(y):  # N/m^2 over the beam's width: N/m
                values = np.asarray(extra.beam(y), dtype=float)
                if values.shape != (np.size(y), size) or not np.all(np.isfinite(values)):
                    raise ParameterError("extra_forcing.beam", f"values of shape {values.shape}",
                                         f"finite values of shape ({np.size(y)}, {size})")
                return width * values
            base[4:] = self.road.distributed_load(line_load, kinks=extra.beam_kinks)
        if extra.tyre is not None:
            base += self.tyre_load.T @ np.asarray(extra.tyre, dtype=float)
        self._extra_base = base
        self._extra_matrices = {}

    @property
    def fingerprint(self):
        """A digest (hex str) of everything the system's dynamics depend on.

        The mass, the damping and stiffness of the road and vehicle, the
        tyre vectors, coefficients and gravity load, the contact states and
        the road model's name and description: two systems with the same
        fingerprint have the same matrices in every contact state, bit for
        bit. The run controls and the road profile are not part of it, but
        for the profile's degree (:attr:`~galerkin.profiles.RoadProfile.road_degree`)
        when it is not 2: it sizes the augmented matrices.
        :mod:`galerkin.setup_cache` keys shared set-up work on it.
        """
        if self._fingerprint is None:
            digest = hashlib.blake2b(digest_size=20)
            digest.update(repr((self.road.name, sorted(self.road.description.items(),
                                                          key=lambda item: item[0]),
                                self.size, self.sparse, self.states, self.tyre_reading,
                                float(self.tyre_stiffness), float(self.tyre_damping))).encode())
            for matrix in (self.mass, self._damping_base, self._stiffness_base):
                arrays = (matrix.data, matrix.indices, matrix.indptr) if self.sparse \
                    else (matrix,)
                for array in arrays:
                    digest.update(np.ascontiguousarray(array).tobytes())
            for array in (self.tyre_gradient, self.tyre_load, self.gravity_force):
                digest.update(np.ascontiguousarray(array, dtype=float).tobytes())
            if self.extra_forcing is not None:  # only then: the digests of today stay
                digest.update(self.extra_forcing.digest().encode())
                for state in self.states:
                    digest.update(np.ascontiguousarray(self.extra_matrix(state)).tobytes())
            degree = self.scenario.profile.road_degree
            if degree != 2:  # the augmented matrices' size (only then: today's digests stay)
                digest.update(f"road degree {degree}".encode())
            self._fingerprint = digest.hexdigest()
        return self._fingerprint

    def _block_diag(self, vehicle_block, road_block):
        if self.sparse:
            return sp.block_diag([sp.csr_matrix(vehicle_block), road_block],
                                 format="csr")
        out = np.zeros((self.size, self.size))
        out[:4, :4] = vehicle_block
        out[4:, 4:] = road_block
        return out

    def _coupling(self, state):
        """``sum_j s_j h_j g_j^T`` (dense or sparse)."""
        active = [j for j in range(2) if state[j]]
        if not active:
            return sp.csr_matrix((self.size, self.size)) if self.sparse \
                else np.zeros((self.size, self.size))
        h = self.tyre_load[active].T
        g = self.tyre_gradient[active]
        if self.sparse:
            return sp.csr_matrix(h) @ sp.csr_matrix(g)
        return h @ g

    def operators(self, state):
        """Damping and stiffness ``C(s), K(s)`` for contact state ``s``.

        Cached: each state is assembled once.
        """
        state = tuple(int(v) for v in state)
        if state not in self._operators:
            coupling = self._coupling(state)
            damping = self._damping_base - self.tyre_damping * coupling
            stiffness = self._stiffness_base - self.tyre_stiffness * coupling
            if self.sparse:
                damping, stiffness = damping.tocsr(), stiffness.tocsr()
            self._operators[state] = (damping, stiffness)
        return self._operators[state]

    def forcing_map(self, state):
        """Matrix ``B(s)`` with ``F(t, s) = g f_gravity + B(s) [r_1, r_1', r_2, r_2']``."""
        block = np.zeros((self.size, 4))
        for j in range(2):
            if state[j]:
                block[:, 2 * j] = self.tyre_stiffness * self.tyre_load[j]
                block[:, 2 * j + 1] = self.tyre_damping * self.tyre_load[j]
        return block

    def forcing(self, state, road_height, road_rate, time=None):
        """``F(t, s)`` for road heights and rates ``(2,)`` under the wheels.

        With extra forcing, ``B(s) theta(time)`` is added; ``time`` (s) is then required.
        """
        road = np.array([road_height[0], road_rate[0], road_height[1], road_rate[1]])
        load = self.gravity_force + self.forcing_map(state) @ road
        if self.extra_forcing is not None:
            load = load + self.extra_force(state, time)
        return load

    def extra_matrix(self, state):
        """``B(s)`` (size, K) of the extra forcing in contact state ``s`` (cached)."""
        if self.extra_forcing is None:
            raise ParameterError("extra_forcing", None, "an ExtraForcing (this system has none)")
        state = tuple(int(v) for v in state)
        if state not in self._extra_matrices:
            matrix = self._extra_base.copy()
            gated = self.extra_forcing.gated
            if gated is not None:
                active = [j for j in range(2) if state[j]]
                if active:
                    matrix += self.tyre_load[active].T @ np.asarray(gated, dtype=float)[active]
            self._extra_matrices[state] = matrix
        return self._extra_matrices[state]

    def extra_force(self, state, time):
        """``F_x = B(s) theta(time)``: shape (size,) for a scalar ``time`` (s), else (size, k)."""
        if time is None:
            raise ParameterError("time", None, "the instant (s) of the extra forcing")
        values = self.extra_forcing.values(time)
        force = self.extra_matrix(state) @ values
        return force[:, 0] if np.ndim(time) == 0 else force

    def tyre_deflection(self, coordinates, road_height):
        """``dz_j = g_j . q + r_Dj``, m; ``coordinates`` (size,) or (size, k)."""
        deflection = self.tyre_gradient @ coordinates
        height = np.asarray(road_height)
        return deflection + (height if deflection.ndim == height.ndim
                             else height[:, None])

    def road_deflection_at_wheels(self, coordinates):
        """Road deflection under each wheel as the tyre reads it, m; shape (2,) or (2, k).

        ``w(y_Dj)`` with the centre reading, the patch mean of ``w`` with the
        patch-mean reading.
        """
        return self.reading_rows @ np.asarray(coordinates)[4:]
