"""Generalized-alpha steps of one size, many at a time: the inner loop of ``event-implicit``.

Between two events (a road-slope jump, a contact switch) the coupled system
is linear and time-invariant, so a run of equal steps ``h`` is one linear
recursion. :class:`AlphaSteps` takes such a run with five calls into
compiled code per step and no per-step Python arithmetic, from operators
prepared once per step size:

* the predictor and the alpha-level averages are folded into one sparse
  operator ``R = [K_0, C_0 + (1 - a_f) h K_0, a_m M + ...]`` acting on the
  stacked state ``x = [q, q', q'']``, built from the *state-independent*
  base matrices ``M, C_0, K_0`` (vehicle and road without the tyres);
* the effective matrix is ``S(s) = S_0 - kappa H diag(s) G`` (``H`` the
  tyre-load columns ``h_j``, ``G`` the tyre-gradient rows ``g_j``,
  ``kappa = (1 - a_f)(gamma h c_L + beta h^2 k_L)``): ``S_0`` is
  block-diagonal, banded for the FE road and diagonal for the sine road,
  and factorised once (banded Cholesky); the two tyres enter through the
  Woodbury identity, which also absorbs the tyre forces of the right-hand
  side. With ``y = S_0^-1 (f_gravity - R x)`` the new accelerations are
  ``q''_new = y + Z c``, ``Z = S_0^-1 H``, ``c = A(s) [rho, x, y]``: a
  two-vector from one dot product with a per-state row pair ``A(s)``
  (``rho`` the road's part of the verifying values at the alpha level);
* the corrector is one ``(3, 5)`` matrix applied to ``[q, q', q'', y, Z c]``.

Each step writes its record ``[rho, q, q', q'', y, Z c]`` into a block
buffer, so the caller gets the states of the whole run as array views and
checks them for contact switches at once. The arithmetic differs from a
step-by-step sparse LU solve only by round-off (``tests/test_implicit_kernel.py``
holds it to today's outputs).
"""

from __future__ import annotations

import numpy as np
import scipy.linalg as la
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from scipy.linalg import lapack

from ..profiles.base import taylor_road

try:  # the compiled kernel behind ``csr_matrix @ vector``, without its Python wrapper
    from scipy.sparse._sparsetools import csr_matvec as _csr_matvec
except ImportError:  # pragma: no cover - a scipy that moved it: the public product
    _csr_matvec = None


def accumulate_product(rows, columns, indptr, indices, data, x, y):
    """``y += A x`` in place for the CSR matrix ``A = (data, indices, indptr)``.

    scipy's compiled ``csr_matvec`` (what ``A @ x`` runs, so the sums are the
    same) without the public wrapper's per-call overhead; if a scipy version
    does not have it, the public product is used (:data:`COMPILED_PRODUCT`).
    """
    if _csr_matvec is not None:
        _csr_matvec(rows, columns, indptr, indices, data, x, y)
    else:  # pragma: no cover
        y += sp.csr_matrix((data, indices, indptr), shape=(rows, columns)) @ x


COMPILED_PRODUCT = _csr_matvec is not None
"""True when :func:`accumulate_product` calls scipy's compiled kernel directly."""

BLOCK_DOUBLES = 600_000
"""Size of the block buffer (doubles, ~4.8 MB): it holds ``BLOCK_DOUBLES / (5 n)``
steps, at most :data:`MAX_BLOCK` and at least :data:`MIN_BLOCK`."""
MAX_BLOCK = 256
MIN_BLOCK = 16

BAND_LIMIT = 64
"""Largest half-bandwidth of ``S_0`` factorised in band storage."""
SPARSE_LU_SIZE = 1000
"""Beyond this size an ``S_0`` that is not banded SPD gets a sparse LU (dense LU below)."""


class AlphaCoefficients:
    """Chung-Hulbert parameters for ``rho_inf`` and the step-size-dependent factors.

    Parameters
    ----------
    alpha_m, alpha_f, beta, gamma : float
    step : float
        ``h``, s.
    """

    def __init__(self, alpha_m, alpha_f, beta, gamma, step):
        h, am, af = step, alpha_m, alpha_f
        self.step = h
        self.alpha_m, self.alpha_f, self.beta, self.gamma = am, af, beta, gamma
        # the alpha-level averages: w_q = q + wq_v v + wq_a a, w_v = v + wv_a a
        self.wq_v = (1.0 - af) * h
        self.wq_a = (1.0 - af) * h * h * (0.5 - beta)
        self.wv_a = (1.0 - af) * h * (1.0 - gamma)
        # effective matrix S = m_mass M + m_damping C + m_stiffness K
        self.m_mass = 1.0 - am
        self.m_damping = (1.0 - af) * gamma * h
        self.m_stiffness = (1.0 - af) * beta * h * h
        # corrector: rows q, v, a of the new state from [q, v, a, y, Zc] (a_new = y + Zc)
        hh = h * h
        self.corrector = np.array([
            [1.0, h, hh * (0.5 - beta), hh * beta, hh * beta],
            [0.0, 1.0, h * (1.0 - gamma), h * gamma, h * gamma],
            [0.0, 0.0, 0.0, 1.0, 1.0]])

    @property
    def alpha_time(self):
        """Where in the step the loads are taken: ``(1 - a_f) h``, s."""
        return (1.0 - self.alpha_f) * self.step


def half_bandwidth(matrix):
    """Largest ``|i - j|`` of a nonzero entry (dense or sparse square matrix)."""
    coo = sp.coo_matrix(matrix)
    nonzero = coo.data != 0.0
    if not nonzero.any():
        return 0
    return int(np.abs(coo.row[nonzero] - coo.col[nonzero]).max())


class BaseSolver:
    """In-place solves with the state-independent effective matrix ``S_0``.

    Banded Cholesky (LAPACK ``dpbtrf``/``dpbtrs``) when ``S_0`` is symmetric
    positive definite with a half-bandwidth up to :data:`BAND_LIMIT` (the FE
    road: 3; the sine road: the vehicle's 3); otherwise a dense or sparse LU.
    ``solve_in_place(b)`` overwrites the contiguous 1-D array ``b``.
    """

    def __init__(self, matrix):
        n = matrix.shape[0]
        symmetric = _is_symmetric(matrix)
        bandwidth = half_bandwidth(matrix)
        self.kind = None
        if symmetric and bandwidth <= BAND_LIMIT:
            band = np.zeros((bandwidth + 1, n))  # upper band storage
            csr = sp.csr_matrix(matrix)
            for offset in range(bandwidth + 1):
                band[bandwidth - offset, offset:] = csr.diagonal(offset)
            factor, info = lapack.dpbtrf(band)
            if info == 0:
                self.kind = "banded-cholesky"
                self._factor = factor
                self.solve_in_place = self._banded
                return
        if sp.issparse(matrix) and n > SPARSE_LU_SIZE:
            self.kind = "sparse-lu"
            self._lu = spla.splu(sp.csc_matrix(matrix))
            self.solve_in_place = self._sparse
            return
        self.kind = "dense-lu"
        dense = matrix.toarray() if sp.issparse(matrix) else np.asarray(matrix, dtype=float)
        self._lu, self._pivots = la.lu_factor(dense)
        self.solve_in_place = self._dense

    def _banded(self, b):
        lapack.dpbtrs(self._factor, b, overwrite_b=1)

    def _sparse(self, b):
        b[:] = self._lu.solve(b)

    def _dense(self, b):
        lapack.dgetrs(self._lu, self._pivots, b, overwrite_b=1)

    def solve(self, matrix):
        """``S_0^-1 matrix`` for a dense ``(n, k)`` array, as a new ``(n, k)`` array."""
        columns = np.array(np.asarray(matrix, dtype=float).T, order="C")  # (k, n)
        for column in columns:
            self.solve_in_place(column)
        return np.ascontiguousarray(columns.T)


def _is_symmetric(matrix):
    if sp.issparse(matrix):
        difference = abs(matrix - matrix.T)
        return difference.nnz == 0 or difference.max() == 0.0
    matrix = np.asarray(matrix)
    return bool(np.array_equal(matrix, matrix.T))


class AlphaSteps:
    """Generalized-alpha steps of size ``coefficients.step`` for every contact state.

    Parameters
    ----------
    system : CoupledSystem
    coefficients : AlphaCoefficients
    block : int, optional
        Steps held by the block buffer (default from :data:`BLOCK_DOUBLES`).

    Notes
    -----
    The record of step ``k`` in :attr:`records` is ``[rho_k (2), q_k, v_k,
    a_k, y_k, (Z c)_k]``; ``q_k, v_k, a_k`` is the state *before* step ``k``,
    so after ``advance(..., count)`` rows ``0 .. count`` hold the states at
    the step ends (row 0 the start).
    """

    def __init__(self, system, coefficients, block=None):
        self.system = system
        self.coefficients = co = coefficients
        n = self.size = system.size
        if block is None:
            block = int(np.clip(BLOCK_DOUBLES // (5 * n + 2), MIN_BLOCK, MAX_BLOCK))
        self.block = block
        mass = system.mass
        damping, stiffness = system.operators((0, 0))  # the base: no tyre
        if not sp.issparse(mass):
            mass, damping, stiffness = (sp.csr_matrix(np.asarray(m)) for m in
                                        (mass, damping, stiffness))
        # R x = K_0 w_q + C_0 w_v + a_m M a, with w_q, w_v the alpha-level averages
        operator = sp.hstack([
            stiffness,
            damping + co.wq_v * stiffness,
            co.alpha_m * mass + co.wv_a * damping + co.wq_a * stiffness]).tocsr()
        operator.sum_duplicates()
        self._indptr, self._indices = operator.indptr, operator.indices
        self._negated = -operator.data
        base = (co.m_mass * mass + co.m_damping * damping + co.m_stiffness * stiffness)
        self.base_solver = BaseSolver(base.tocsr())
        self.kappa = co.m_damping * system.tyre_damping + co.m_stiffness * system.tyre_stiffness
        # Z = S_0^-1 H, H the tyre-load columns h_j
        self.tyre_response = np.ascontiguousarray(
            self.base_solver.solve(system.tyre_load.T))
        self._rows = {}
        self.records = np.zeros((block + 1, 5 * n + 2))
        self._views = _RecordViews(self.records, n)

    # -- per contact state ----------------------------------------------------
    def coupling_rows(self, state):
        """``A(s)``, shape (2, 4 n + 2): ``c = A(s) [rho, q, v, a, y]``."""
        state = tuple(int(v) for v in state)
        if state not in self._rows:
            self._rows[state] = self._coupling_rows(state)
        return self._rows[state]

    def _coupling_rows(self, state):
        system, co, n = self.system, self.coefficients, self.size
        kl, cl = system.tyre_stiffness, system.tyre_damping
        gradient = system.tyre_gradient
        active = np.diag(np.asarray(state, dtype=float))
        capacitance = np.linalg.inv(
            np.eye(2) - self.kappa * (gradient @ self.tyre_response) @ active)
        weight = active @ capacitance  # rows of separated wheels are zero
        rows = np.zeros((2, 4 * n + 2))
        rows[:, :2] = weight
        for block, factor in enumerate((kl, kl * co.wq_v + cl, kl * co.wq_a + cl * co.wv_a,
                                        self.kappa)):
            rows[:, 2 + block * n:2 + (block + 1) * n] = factor * (weight @ gradient)
        return rows

    # -- stepping -------------------------------------------------------------
    def road_terms(self, polynomial, taus):
        """``rho = k_L r + c_L r'`` per wheel at road times ``taus`` (s), shape (k, 2)."""
        system = self.system
        tau = np.asarray(taus, dtype=float)[:, None]
        height, rate, _ = taylor_road(polynomial, tau)
        return system.tyre_stiffness * height + system.tyre_damping * rate

    def advance(self, state, q, v, a, polynomial, taus, origin=0.0):
        """Take one step from each road time of ``taus``, in contact state ``state``.

        Parameters
        ----------
        state : tuple of int
        q, v, a : ndarray, shape (n,)
            Start state (coordinates, rates, accelerations).
        polynomial : ndarray, shape (2, d + 1)
            Road Taylor data at its origin (:meth:`RoadProfile.polynomial`).
        taus : ndarray, shape (count,)
            Road time of each step's start, s after the polynomial's origin
            (consecutive: ``taus[k + 1] = taus[k] + h``); at most :attr:`block`.
        origin : float
            The polynomial's origin, s: the instants are ``origin + taus`` (the extra
            forcing's time, :mod:`galerkin.forcing`).

        Returns
        -------
        q, v, a : ndarray, shape (count + 1, n)
            Views into :attr:`records`: row ``k`` is the state after ``k``
            steps (row 0 the start). Valid until the next call.
        """
        count = len(taus)
        if not 1 <= count <= self.block:
            raise ValueError(f"{count} steps, outside 1..{self.block}")
        n, views, records = self.size, self._views, self.records
        records[0, 2:2 + n] = q
        records[0, 2 + n:2 + 2 * n] = v
        records[0, 2 + 2 * n:2 + 3 * n] = a
        times = np.asarray(taus, dtype=float) + self.coefficients.alpha_time
        records[:count, :2] = self.road_terms(polynomial, times)
        records[:count, 2 + 3 * n:2 + 4 * n] = self.system.gravity_force
        extra = self.system.extra_forcing
        if extra is not None:  # at the alpha level, as the road: B(s) theta(origin + t)
            theta = extra.values(origin + times)
            records[:count, 2 + 3 * n:2 + 4 * n] += (self.system.extra_matrix((0, 0)) @ theta).T
            if extra.gated is not None:  # with the road's term: gated by the contact state
                records[:count, :2] += (np.asarray(extra.gated, dtype=float) @ theta).T
        self._run(self.coupling_rows(state), count)
        return views.q[:count + 1], views.v[:count + 1], views.a[:count + 1]

    def _run(self, rows, count):
        """The inner loop: five calls per step (see the module docstring)."""
        n = self.size
        matvec, solve, dot = accumulate_product, self.base_solver.solve_in_place, np.dot
        indptr, indices, negated = self._indptr, self._indices, self._negated
        response, corrector = self.tyre_response, self.coefficients.corrector
        views = self._views
        c = np.empty(2)
        for k in range(count):
            y = views.y[k]
            matvec(n, 3 * n, indptr, indices, negated, views.x[k], y)  # y += -R x
            solve(y)
            dot(rows, views.head[k], out=c)
            dot(response, c, out=views.zc[k])
            dot(corrector, views.five[k], out=views.next_three[k])


class _RecordViews:
    """Per-step views into the block buffer, made once (views cost time too)."""

    def __init__(self, records, n):
        steps = records.shape[0]
        self.x = [records[k, 2:2 + 3 * n] for k in range(steps)]
        self.y = [records[k, 2 + 3 * n:2 + 4 * n] for k in range(steps)]
        self.zc = [records[k, 2 + 4 * n:2 + 5 * n] for k in range(steps)]
        self.head = [records[k, :2 + 4 * n] for k in range(steps)]
        self.five = [records[k, 2:2 + 5 * n].reshape(5, n) for k in range(steps)]
        self.next_three = [records[k + 1, 2:2 + 3 * n].reshape(3, n)
                           for k in range(steps - 1)]
        self.q = records[:, 2:2 + n]
        self.v = records[:, 2 + n:2 + 2 * n]
        self.a = records[:, 2 + 2 * n:2 + 3 * n]


__all__ = ["AlphaCoefficients", "AlphaSteps", "BaseSolver", "COMPILED_PRODUCT",
           "accumulate_product", "half_bandwidth"]
