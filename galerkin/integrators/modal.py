"""Exact propagation in the eigenbasis of a contact state, for large sine-series roads.

The sine bases' road matrices are diagonal, and the two tyres couple the road
modes to each other and to the vehicle only through the wheels: in contact
state ``s`` the quadratic eigenproblem is

    Q(mu) v = 0,   Q(mu) = Q0(mu) - tau(mu) H G^T,   tau = k_L + c_L mu,

with ``Q0 = mu^2 M + mu C0 + K0`` block diagonal (the vehicle's 4 x 4 block,
then one scalar ``q_k(mu)`` per road mode) and ``H``, ``G`` the loads ``h_j``
and gradients ``g_j`` of the ``a`` wheels in contact (rank ``a <= 2``).

Road modes (:func:`road_eigenpairs`). Each decoupled road pole ``p_k`` moves
by ``delta`` to an eigenvalue ``mu = p_k + delta`` of the coupled system;
eliminating every coordinate but ``k`` gives the secular equation in the
shift,

    m_k delta (delta + p_k - p_k') = tau(mu) H_k^T S_k(mu)^-1 G_k,
    S_k = I - tau G_o^T Q0_o^-1 H_o     (``o``: every coordinate but ``k``),

solved by fixed-point iteration from ``delta = 0`` (``p_k'``: the other root
of ``q_k``). In the shift the small coupling is resolved to full relative
precision, and the right and left eigenvectors follow without dividing by
``q_k(mu)`` (which is tiny near the pole): ``v = e_k + tau Q0_o^-1 H_o S_k^-1 G_k``,
``w = e_k + tau Q0_o^-1 G_o S_k^-T H_k``. A mode whose shift is not small
against the distance to the other root (:data:`WEAK_COUPLING`), or whose
iteration does not settle, is kept in the dense part instead.

The dense part. What is left - the vehicle, the road's Taylor data and the
constant, any strongly coupled road mode - is an invariant subspace of the
augmented matrix ``A(s)`` (:mod:`galerkin.augmented`) of about 15 dimensions,
with the rigid-body Jordan blocks of a wheel off the road in it. It is
propagated exactly by the matrix exponential of its small matrix
``N = W A U``: the rigid modes need no eigenvectors at all.

So ``z(t) = Re(X diag(weight exp(mu t)) Y z) + U expm(N t) W z``, with one
representative of each complex-conjugate pair (weight 2) and real roots
(weight 1). Setup costs ``O(n^2)``; a step costs ``O(n)`` per evaluated
row. :class:`ModalPropagator` has the interface of
:class:`~galerkin.integrators.propagators.DensePropagator`.

Accuracy: the histories agree with the dense matrix exponential to about
1e-13 of each quantity's range (complete basis, N = 40 and 200; tests in
``tests/test_event_speed_equivalence.py``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg as la

from ..augmented import AugmentedLayout, as_dense
from ..vehicle import suspension_matrices
from .propagators import Propagator

WEAK_COUPLING = 0.25
"""Largest ``|delta| / |p_k - p_k'|`` of a road mode propagated in its eigenbasis."""
SHIFT_ITERATIONS = 60
"""Most fixed-point iterations for a road mode's shift."""
RESOLVED = np.pi / 4.0
"""``|mu| h`` up to which the internal grid resolves a mode (the dense rule's bound)."""
SHIFT_TOLERANCE = 8.0 * np.finfo(float).eps
"""Change of the shift, relative to the pole, at which a root's iteration stops."""


class NoModalForm(Exception):
    """The system has no diagonal road part to propagate in its eigenbasis."""


def diagonal_road(road):
    """``(mass, damping, stiffness)`` diagonals of ``road``; NoModalForm unless all are diagonal."""
    if road.size == 0 or road.is_sparse:
        raise NoModalForm("no dense road coordinates")
    blocks = [as_dense(x) for x in (road.mass, road.damping, road.stiffness)]
    if any(np.count_nonzero(x - np.diag(np.diag(x))) for x in blocks):
        raise NoModalForm("road matrices not diagonal")
    return tuple(np.diag(x).astype(float) for x in blocks)


@dataclass(frozen=True)
class RoadEigenpairs:
    """The coupled eigenpairs that belong to road modes (see the module docstring).

    Attributes
    ----------
    modes : ndarray of int
        Road coordinate (0-based, within the road) of each pair.
    values : ndarray, complex
        ``mu``, 1/s: one representative per conjugate pair (``Im mu > 0``) or
        each of two real roots.
    weights : ndarray
        2 for a conjugate pair's representative, 1 for a real root.
    right, left : ndarray, complex, shape (K, n)
        ``v`` and ``w`` (coordinates of ``q``; ``v_k = w_k = 1``).
    dense_modes : ndarray of int
        Road modes kept in the dense part.
    """

    modes: np.ndarray
    values: np.ndarray
    weights: np.ndarray
    right: np.ndarray
    left: np.ndarray
    dense_modes: np.ndarray


def _decoupled_poles(mass, damping, stiffness):
    """Both roots of ``q_k(mu) = m mu^2 + c mu + k`` per mode: ``(p, p_other)``."""
    root = np.sqrt((damping**2 - 4.0 * mass * stiffness).astype(complex))
    plus = (-damping + root) / (2.0 * mass)
    minus = (-damping - root) / (2.0 * mass)
    # the root with the larger imaginary part first; real roots: the one nearer 0 first
    return plus, minus


class _Coupling:
    """The pieces of ``Q(mu)`` for one contact state, vectorised over eigenvalues."""

    def __init__(self, system, state):
        self.road_mass, self.road_damping, self.road_stiffness = diagonal_road(system.road)
        mv, cv, kv = suspension_matrices(system.scenario.vehicle)
        self.vehicle = (mv, cv, kv)
        active = [j for j in range(2) if state[j]]
        self.g = system.tyre_gradient[active]   # (a, n)
        self.h = system.tyre_load[active]       # (a, n)
        self.kl, self.cl = system.tyre_stiffness, system.tyre_damping

    def tau(self, mu):
        return self.kl + self.cl * mu

    def parts(self, mu, modes):
        """For eigenvalues ``mu`` near road modes ``modes``: the pieces without mode ``k``.

        Returns ``(vehicle_inverse, road_inverse, s_matrix)``:
        ``Q_v(mu)^-1`` (K, 4, 4); ``1 / q_i(mu)`` with the own mode zeroed (K, nr);
        ``S_k = I - tau G_o^T Q0_o^-1 H_o`` (K, a, a).
        """
        mv, cv, kv = self.vehicle
        m3 = mu[:, None, None]
        vehicle_inverse = np.linalg.inv(m3 * m3 * mv + m3 * cv + kv)
        q = (self.road_mass * mu[:, None] + self.road_damping) * mu[:, None] + self.road_stiffness
        # the own mode's q_k(mu) is zero (or round-off): leave it out rather than divide
        # (1 / 0 printed a divide-by-zero warning from about N = 1600 on)
        others = np.ones(q.shape, dtype=bool)
        others[np.arange(mu.size), modes] = False
        road_inverse = np.divide(1.0, q, out=np.zeros_like(q), where=others)
        gv, hv, gr, hr = self.g[:, :4], self.h[:, :4], self.g[:, 4:], self.h[:, 4:]
        a = self.g.shape[0]
        pairs = (gr[:, None, :] * hr[None, :, :]).reshape(a * a, -1)   # g_ai h_bi
        z = np.einsum("ai,kij,bj->kab", gv, vehicle_inverse, hv) \
            + (road_inverse @ pairs.T).reshape(-1, a, a)
        s_matrix = np.eye(a)[None] - self.tau(mu)[:, None, None] * z
        return vehicle_inverse, road_inverse, s_matrix


def road_eigenpairs(system, state):
    """The road modes' eigenpairs in contact state ``state`` (:class:`RoadEigenpairs`).

    Raises
    ------
    NoModalForm
        The road matrices are not diagonal.
    """
    coupling = _Coupling(system, state)
    mass, damping, stiffness = (coupling.road_mass, coupling.road_damping,
                                coupling.road_stiffness)
    plus, minus = _decoupled_poles(mass, damping, stiffness)
    complex_pair = np.abs(plus.imag) > 1e-12 * np.abs(plus)
    critical = np.abs(plus - minus) <= 1e-8 * np.maximum(np.abs(plus), 1.0)
    # representatives: the upper root of a complex pair; both real roots otherwise
    real = ~complex_pair & ~critical
    modes = np.concatenate([np.flatnonzero(complex_pair | real), np.flatnonzero(real)])
    poles = np.concatenate([plus[complex_pair | real], minus[real]])
    other = np.concatenate([minus[complex_pair | real], plus[real]])
    weights = np.concatenate([np.where(complex_pair[complex_pair | real], 2.0, 1.0),
                              np.ones(np.count_nonzero(real))])
    a = coupling.g.shape[0]
    n = system.size
    gap = poles - other
    if a == 0:  # nothing couples: the decoupled poles and unit vectors are exact
        values = poles
        right = np.zeros((poles.size, n), dtype=complex)
        right[np.arange(poles.size), 4 + modes] = 1.0
        return RoadEigenpairs(modes, values, weights, right, right.copy(),
                              np.flatnonzero(critical))
    g_k = coupling.g[:, 4 + modes].T.astype(complex)   # (K, a)
    h_k = coupling.h[:, 4 + modes].T.astype(complex)
    delta = np.zeros(poles.size, dtype=complex)
    settled = np.zeros(poles.size, dtype=bool)
    for _ in range(SHIFT_ITERATIONS):
        moving = np.flatnonzero(~settled)  # each root iterates until it settles
        if moving.size == 0:
            break
        mu = poles[moving] + delta[moving]
        _, _, s_matrix = coupling.parts(mu, modes[moving])
        solved = np.linalg.solve(s_matrix, g_k[moving, :, None])[:, :, 0]
        right_side = coupling.tau(mu) * np.einsum("ka,ka->k", h_k[moving], solved)
        new = right_side / (mass[modes[moving]] * (delta[moving] + gap[moving]))
        settled[moving] = np.abs(new - delta[moving]) <= SHIFT_TOLERANCE * np.abs(poles[moving])
        delta[moving] = new
    weak = settled & (np.abs(delta) <= WEAK_COUPLING * np.abs(gap))
    dense_modes = np.union1d(np.flatnonzero(critical), modes[~weak])
    keep = ~np.isin(modes, dense_modes)
    modes, poles, delta, weights = modes[keep], poles[keep], delta[keep], weights[keep]
    g_k, h_k = g_k[keep], h_k[keep]
    mu = poles + delta
    vehicle_inverse, road_inverse, s_matrix = coupling.parts(mu, modes)
    tau = coupling.tau(mu)
    k = np.arange(mu.size)
    # v = e_k + tau Q0_o^-1 H_o s,  s = S^-1 G_k ;  w = e_k + tau Q0_o^-1 G_o s',  s' = S^-T H_k
    s_right = np.linalg.solve(s_matrix, g_k[:, :, None])[:, :, 0]
    s_left = np.linalg.solve(np.swapaxes(s_matrix, 1, 2), h_k[:, :, None])[:, :, 0]
    right = np.empty((mu.size, n), dtype=complex)
    left = np.empty((mu.size, n), dtype=complex)
    for out, rows, s in ((right, coupling.h, s_right), (left, coupling.g, s_left)):
        load = s @ rows                       # (K, n): sum_j s_j (row_j)
        out[:, :4] = tau[:, None] * np.einsum("kij,kj->ki", vehicle_inverse, load[:, :4])
        out[:, 4:] = tau[:, None] * road_inverse * load[:, 4:]
        out[k, 4 + modes] = 1.0
    return RoadEigenpairs(modes, mu, weights, right, left, dense_modes)


@dataclass(frozen=True)
class ModalForm:
    """``A(s)`` of the augmented system split into road eigenpairs and a dense part.

    ``z(t) = Re(right diag(weights exp(values t)) left z) + dense_right expm(dense_matrix t)
    dense_left z``.

    Attributes
    ----------
    values, weights : ndarray, shape (K,)
    right : ndarray, complex, shape (m, K)
    left : ndarray, complex, shape (K, m)
        ``left @ right = I``.
    dense_right : ndarray, shape (m, d)
    dense_left : ndarray, shape (d, m)
    dense_matrix : ndarray, shape (d, d)
    """

    values: np.ndarray
    weights: np.ndarray
    right: np.ndarray
    left: np.ndarray
    dense_right: np.ndarray
    dense_left: np.ndarray
    dense_matrix: np.ndarray

    def project(self, z):
        """Modal coordinates ``(eta, zeta)`` of the augmented state ``z``."""
        return self.left @ z, self.dense_left @ z

    def assemble(self, eta, zeta):
        """The augmented state of modal coordinates ``(eta, zeta)``."""
        return (self.right @ (self.weights * eta)).real + self.dense_right @ zeta


def _times_mass_and_damping(system, state, w):
    """``(w M, w C(s))`` for rows ``w`` (K, n), using the block structure of ``M`` and ``C(s)``.

    ``M = diag(M_v, M_r)``, ``C(s) = diag(C_v, C_r) - c_L sum_j s_j h_j g_j^T``.
    """
    mass_road, damping_road, _ = diagonal_road(system.road)
    mv, cv, _ = suspension_matrices(system.scenario.vehicle)
    wm = np.empty_like(w)
    wc = np.empty_like(w)
    wm[:, :4], wm[:, 4:] = w[:, :4] @ mv, w[:, 4:] * mass_road
    wc[:, :4], wc[:, 4:] = w[:, :4] @ cv, w[:, 4:] * damping_road
    for j in range(2):
        if state[j]:
            wc -= system.tyre_damping * np.outer(w @ system.tyre_load[j], system.tyre_gradient[j])
    return wm, wc


def modal_form(system, state, matrix):
    """The :class:`ModalForm` of ``A(s)``.

    ``matrix`` is ``A(s)`` (:func:`~galerkin.augmented.augmented_matrix`).

    Raises
    ------
    NoModalForm
        The road matrices are not diagonal.
    """
    pairs = road_eigenpairs(system, state)
    layout = AugmentedLayout.of(system)
    n, m = system.size, layout.dimension
    mu, v, w = pairs.values, pairs.right, pairs.left
    # first-order right vectors [v; mu v; 0] and left rows
    # [w^T (mu M + C), w^T M, (w^T F)(mu I - N)^-1] / (w^T (2 mu M + C) v)
    right = np.zeros((m, mu.size), dtype=complex)
    right[layout.positions] = v.T
    right[layout.velocities] = (mu[:, None] * v).T
    wm, wc = _times_mass_and_damping(system, state, w)
    norm = np.einsum("ki,ki->k", 2.0 * mu[:, None] * wm + wc, v)
    left = np.zeros((mu.size, m), dtype=complex)
    left[:, layout.positions] = mu[:, None] * wm + wc
    left[:, layout.velocities] = wm
    poly = slice(layout.constant, m)
    forcing = wm @ matrix[layout.velocities, poly]       # w^T M A[q'', data] = w^T F
    shift = matrix[poly, poly]
    if layout.forcing:
        # an exosystem's Lambda is not nilpotent (sines, cosines): solve the small system
        # (mu I - N)^T x = (w^T F)^T for each eigenvalue instead of summing the series
        eye = np.eye(shift.shape[0])
        left[:, poly] = np.linalg.solve(mu[:, None, None] * eye - shift.T[None],
                                        forcing[:, :, None])[:, :, 0]
    else:
        # the road data's shift is nilpotent (N^(d+1) = 0, d the road's degree): the series ends
        term = forcing / mu[:, None]
        total = term.copy()
        for _ in range(shift.shape[0]):
            term = (term @ shift) / mu[:, None]
            if not np.any(term):
                break
            total += term
        left[:, poly] = total
    left /= norm[:, None]
    # the dense part: the complement of the road eigenvectors, spanned by
    # (I - Pi) on the vehicle's coordinates, the road data and the dense road modes
    chosen = np.concatenate([np.arange(4), n + np.arange(4), np.arange(layout.constant, m),
                             4 + pairs.dense_modes, n + 4 + pairs.dense_modes]).astype(int)
    weights = pairs.weights
    projected = ((right * weights) @ left[:, chosen]).real      # Pi E, (m, d)
    dense_right = -projected
    dense_right[chosen, np.arange(chosen.size)] += 1.0
    rows = ((right[chosen] * weights) @ left).real              # E^T Pi, (d, m)
    selection = -rows
    selection[np.arange(chosen.size), chosen] += 1.0
    dense_left = la.solve(dense_right[chosen], selection)
    dense_matrix = dense_left @ matrix @ dense_right
    return ModalForm(mu, weights, right, left, dense_right, dense_left, dense_matrix)


class ModalPropagator(Propagator):
    """Exact propagation in a contact state's :class:`ModalForm` (the event integrator's
    interface: :class:`~galerkin.integrators.propagators.Propagator`).

    A chunk's block starts are kept in modal coordinates, one row
    ``[Re eta, Im eta, zeta]`` each; a step multiplies ``eta`` by
    ``exp(mu h)`` and ``zeta`` by ``expm(N h)``.

    Parameters
    ----------
    form : ModalForm
    step, rows, stride, observation
        As for :class:`~galerkin.integrators.propagators.Propagator`.
    """

    def __init__(self, form, step, rows, stride=1, observation=None):
        super().__init__(step, rows, stride, observation)
        self.form = form
        self.modes = form.values.size
        self.dimension = form.right.shape[0]
        dense_rates = np.abs(la.eigvals(form.dense_matrix))
        self.fastest = float(max(np.abs(form.values).max(initial=0.0),
                                 dense_rates.max(initial=0.0)))
        """Largest eigenvalue modulus, 1/s."""
        self.unresolved = np.abs(form.values) * step > RESOLVED
        self.guarded = bool(self.unresolved.any()) and rows.shape[0] >= 4
        if self.guarded:
            u = self.unresolved
            part = ((rows[:4] @ form.right[:, u]) * form.weights[u]) @ form.left[u]
            self.rows = np.vstack([rows, part.real])  # + the unresolved modes' Qbar_j, rates
            self._unresolved_rows = np.abs(rows[:2] @ form.right[:, u]) * form.weights[u]
        self._dense_squares = [la.expm(form.dense_matrix * step)]  # E^(2^l)
        self._block_factors = []  # (exp(mu h block)^(2^l), ((E^block)^(2^l))^T)
        self._projected = (None, None)

    def table_bytes(self):
        """An upper bound of the bytes it holds (:mod:`galerkin.setup_cache`): the modal
        form (complex ``m x K`` twice), the dense part's powers (at most 64 of each
        kind), the detection and observation rows at every step of a block (two
        output offsets)."""
        m, k, d = self.dimension, self.modes, self.form.dense_matrix.shape[0]
        width = 2 * k + d  # real coordinates of a block start
        observed = 0 if self.observation is None else self.observation.shape[0]
        return 8 * (4 * m * k + m * (m + 2 * d) + 64 * 2 * (d * d + 2 * k)
                    + width * self.block * (2 * self.rows.shape[0] + 2 * observed))

    # -- coordinates ----------------------------------------------------------
    def _coordinates(self, z):
        """``(eta, zeta)`` of ``z``.

        The last state this propagator formed is remembered with its modal
        coordinates (chunks chain: the end of one is the start of the next);
        a state changed since (the road data reset at a kink) is projected anew.
        """
        known, coordinates = self._projected
        if known is not None and np.array_equal(known, z):
            return coordinates
        coordinates = self.form.project(z)
        self._projected = (z.copy(), coordinates)
        return coordinates

    def _state(self, eta, zeta):
        z = self.form.assemble(eta, zeta)
        self._projected = (z.copy(), (eta, zeta))
        return z

    def _dense_square(self, level):
        while len(self._dense_squares) <= level:
            self._dense_squares.append(self._dense_squares[-1] @ self._dense_squares[-1])
        return self._dense_squares[level]

    def _dense_advance(self, zeta, steps):
        for level in range(int(steps).bit_length()):
            if steps >> level & 1:
                zeta = self._dense_square(level) @ zeta
        return zeta

    def _factor(self, steps):
        """``exp(mu h steps)``."""
        return np.exp(self.form.values * (self.step * steps))

    # -- the skeleton -----------------------------------------------------------
    def _block_factor(self, level):
        if not self._block_factors:
            dense = np.eye(self.form.dense_matrix.shape[0])
            dense = self._dense_advance(dense, self.block)
            self._block_factors.append((self._factor(self.block), dense.T.copy()))
        while len(self._block_factors) <= level:
            factor, dense = self._block_factors[-1]
            self._block_factors.append((factor * factor, dense @ dense))
        return self._block_factors[level]

    def block_starts(self, z, count):
        """Modal coordinates ``[Re eta, Im eta, zeta]`` at internal steps ``0, block, ..``."""
        eta0, zeta0 = self._coordinates(z)
        eta = np.empty((count, self.modes), dtype=complex)
        zeta = np.empty((count, zeta0.size))
        eta[0], zeta[0] = eta0, zeta0
        filled, level = 1, 0
        while filled < count:
            take = min(filled, count - filled)
            factor, dense = self._block_factor(level)
            np.multiply(eta[:take], factor, out=eta[filled:filled + take])
            np.matmul(zeta[:take], dense, out=zeta[filled:filled + take])
            filled += take
            level += 1
        starts = self.buffer("starts", (count, 2 * self.modes + zeta0.size))
        starts[:, :self.modes], starts[:, self.modes:2 * self.modes] = eta.real, eta.imag
        starts[:, 2 * self.modes:] = zeta
        return starts

    def _split(self, row):
        k = self.modes
        return row[:k] + 1j * row[k:2 * k], row[2 * k:]

    def state_at(self, starts, steps):
        """State ``steps`` internal steps after the first block start."""
        j = min(steps // self.block, starts.shape[0] - 1)
        offset = steps - j * self.block
        # a copy: ``starts`` is a pooled work array that the next chunk overwrites
        eta, zeta = self._split(starts[j].copy())
        return self._state(eta * self._factor(offset), self._dense_advance(zeta, offset))

    def _stack(self, rows, offsets):
        """Real stack acting on ``[Re eta, Im eta, zeta]``: ``rows z`` at each offset.

        Shape (2 K + d, len(offsets) * r), columns ordered ``(offset, row)``.
        """
        form = self.form
        modal = (rows @ form.right) * form.weights                 # (r, K)
        dense = rows @ form.dense_right                           # (r, d)
        factors = np.exp(np.outer(offsets * self.step, form.values))  # (o, K)
        product = modal[None, :, :] * factors[:, None, :]          # (o, r, K)
        powers = np.empty((len(offsets), dense.shape[0], dense.shape[1]))
        identity = np.eye(dense.shape[1])
        for i, offset in enumerate(offsets):
            powers[i] = dense @ self._dense_advance(identity, offset)  # rows E^offset
        # Re(eta . c) = Re(eta) Re(c) - Im(eta) Im(c)
        stack = np.concatenate([product.real, -product.imag, powers], axis=2)
        return np.ascontiguousarray(stack.reshape(-1, stack.shape[2]).T)

    def _rows_transposed(self):
        """``R`` at steps ``1 .. block``, ordered ``(row, step)`` (kept only as
        :meth:`_row_stacks`' split)."""
        r, block = self.rows.shape[0], self.block
        stack = self._stack(self.rows, np.arange(1, block + 1))   # columns (step, row)
        return stack.reshape(-1, block, r).transpose(0, 2, 1).reshape(stack.shape[0], -1)

    def _outputs_transposed(self, first):
        """``O`` at the block's output offsets from ``first``, ordered ``(offset, column)``."""
        if first not in self._output_stacks:
            self._output_stacks[first] = self._stack(self.observation,
                                                      self.output_offsets(first))
        return self._output_stacks[first]

    # -- the modes the internal grid does not resolve ------------------------------
    def unresolved_bound(self, z, duration):
        """``sum_k weight_k |c_j x_k eta_k| max(1, exp(Re mu_k duration))`` over the
        unresolved modes: a bound on their part of ``Qbar_j`` (N) for ``duration`` s."""
        if not self.guarded:
            return None
        eta = self._coordinates(z)[0][self.unresolved]
        growth = np.exp(np.maximum(self.form.values[self.unresolved].real, 0.0) * duration)
        return self._unresolved_rows @ (np.abs(eta) * growth)

    def fine_values(self, z, span, count):
        """:attr:`rows` at ``count + 1`` evenly spaced instants over ``[0, span]`` from ``z``:
        shape (r, count + 1)."""
        eta, zeta = self._coordinates(z)
        form = self.form
        times = np.linspace(0.0, span, count + 1)
        modal = (self.rows @ form.right) * form.weights                # (r, K)
        values = (modal @ (eta[:, None] * np.exp(np.outer(form.values, times)))).real
        dense = np.empty((count + 1, zeta.size))
        dense[0] = zeta
        small_step = la.expm(form.dense_matrix * (span / count))
        for i in range(count):
            dense[i + 1] = small_step @ dense[i]
        return values + (self.rows @ form.dense_right) @ dense.T

    # -- anywhere in a step -------------------------------------------------------
    def propagate(self, z, tau):
        """The state ``tau`` seconds after ``z``."""
        eta, zeta = self._coordinates(z)
        return self._state(eta * np.exp(self.form.values * tau),
                           la.expm(self.form.dense_matrix * tau) @ zeta)

    def step_solution(self, z, span, end):
        """``Qbar_j`` on the step from ``z`` (:class:`ModalStepSolution`)."""
        return ModalStepSolution(self, z)


class ModalStepSolution:
    """The verifying values on one step in modal coordinates: ``O(n)`` per instant."""

    def __init__(self, propagator, z):
        form = propagator.form
        eta, zeta = propagator._coordinates(z)
        verifying = propagator.rows[:2]
        self._modal = (verifying @ form.right) * form.weights * eta   # (2, K)
        self._dense = verifying @ form.dense_right                   # (2, d)
        self._zeta, self._values, self._matrix = zeta, form.values, form.dense_matrix

    def value(self, theta, wheel):
        """``Qbar`` of ``wheel`` ``theta`` seconds into the step, N."""
        modal = (self._modal[wheel] @ np.exp(self._values * theta)).real
        return float(modal + self._dense[wheel] @ (la.expm(self._matrix * theta) @ self._zeta))


__all__ = ["WEAK_COUPLING", "SHIFT_ITERATIONS", "SHIFT_TOLERANCE", "NoModalForm",
           "RoadEigenpairs", "ModalForm", "ModalPropagator", "ModalStepSolution",
           "diagonal_road", "road_eigenpairs", "modal_form"]
