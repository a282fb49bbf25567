"""Stability of the coupled vehicle-road system: eigenvalues, the guard, the mechanism.

Between contact switches the model is the linear time-invariant system
``M q'' + C(s) q' + K(s) q = F(t, s)`` (:mod:`galerkin.system`). It is
*stable* in contact state ``s`` when no eigenvalue of the first-order matrix

    A(s) = [[0, I], [-M^-1 K(s), -M^-1 C(s)]]

has a positive real part, apart from the rigid-body zero eigenvalues that a
vehicle with fewer than two wheels on the road has (free flight: two per free
rigid motion, a Jordan block; they are counted and reported, never called
unstable). :func:`stability` (and ``halfcar stability``) reports, for every
contact state, the largest real part, the frequency of that worst mode and its
shape in the wheel regions; :func:`check_discretisation` is the guard that
:func:`galerkin.simulate` runs before integrating.

Why a discretisation can be unstable (MODEL_NOTES 2.6-2.7)
----------------------------------------------------------
The paper reads the tyre deflection at the patch centre but spreads the tyre
force over the patch. Take a road mode ``phi_k`` of the road alone, normalised
to unit (physical) modal mass, with centre value ``chi_jk`` and patch mean
``pi_jk`` under wheel ``j``. To first order in the tyre coupling its
eigenvalue moves from ``-alpha/2 + i omega_k`` (``alpha = c_S / (rho h_B)``,
the foundation's modal damping rate, the same for every mode) by about
``-eps_k / 2`` in real part, where

    eps_k = c_L sum_j s_j chi_jk pi_jk        (1/s)

is the damping the tyre damper gives the mode: it acts on the velocity at
the centre and its reaction is spread over the patch. A mode whose centre
value and patch mean have opposite signs gets *negative* damping, and the
mode grows when ``eps_k < -alpha``. :func:`modal_tyre_damping` computes
``eps_k`` numerically for any road model, :func:`sine_tyre_damping` in
closed form for the sine bases (``pi = sinc(n pi b_L / 2L) chi``; the most
negative sinc, -0.2172, bounds ``eps`` from below by ``-0.434 c_L /
(rho h_B b_B L / 2)`` = -6.4 1/s for the paper's data against ``alpha`` = 24
1/s: every sine basis is stable). With the patch-mean reading
``eps_k = c_L sum_j s_j pi_jk^2 >= 0`` and, exactly, the coupled matrices
are symmetric after the row scaling ``row_scale`` of the road model, so the
system is passive: no eigenvalue with a positive real part, for any mesh or
basis, and the work-energy identity of :func:`energy_balance` holds exactly.

How the eigenvalues are computed
--------------------------------
``"dense"``
    LAPACK's QR algorithm on the dense ``A(s)`` (``2 (4 + n)`` square):
    exact to round-off, ``O(n^3)``; 0.01 s at 200, about 0.8 s at 1032
    (FE road, 256 elements) per contact state on one core.
``"structured"`` (the default for large systems)
    Exact as well, in ``O(n^2)`` after one symmetric eigen-decomposition of
    the road alone. The road's own damping is proportional to its mass
    (``C_r = alpha M_r``, a Kelvin foundation), so in the road's modal
    coordinates the decoupled system is diagonal, and the tyres couple it to
    the 4-DOF vehicle through rank ``m`` (``m`` = wheels in contact). By the
    matrix determinant lemma the characteristic polynomial is

        det(Q_v(l)) prod_k (l^2 + alpha l + omega_k^2) det(I_m + tau(l) Z(l)),

    ``Q_v = l^2 M_v + l C_v + K_v``, ``tau = k_L + c_L l``,
    ``Z = G_v Q_v^-1 H_v + sum_k G_k H_k^T / (l^2 + alpha l + omega_k^2)``.
    All its ``2 (4 + n)`` roots are found at once by the Aberth-Ehrlich
    iteration (each root repelled by all others, so no root is found twice),
    started from the decoupled eigenvalues moved by the first-order shift
    above - which is already accurate to 1e-6 for the high road modes, so the
    iteration converges in 5-10 sweeps. The rigid-body zeros are deflated
    exactly; modes the tyres do not see are exact eigenvalues and are not
    iterated. Certificates: every root converged (relative Newton step below
    1e-14) and the sum of the eigenvalues equals the trace of ``A(s)``; if
    either fails the dense method is used. Measured against ``"dense"``:
    eigenvalues agree to 1e-9 relative up to 256 elements (2e-8 at 512,
    where the FE matrices' own round-off grows); FE road, 256 elements:
    0.1 s per state plus 0.07 s for the road's modes, against 0.8 s; 512
    elements: 1 s against 5 s (one core).
``"auto"``
    ``"dense"`` up to a first-order size of :data:`DENSE_LIMIT`, else
    ``"structured"`` (falling back to ``"dense"`` when the road's damping is
    not proportional to its mass).

The worst mode's shape is the null vector of ``Q(l) = l^2 M + l C(s) + K(s)``
(two steps of inverse iteration with a sparse LU for the FE road); its
relative residual is reported, an independent check that the eigenvalue
belongs to the (sparse) operator.

Limits: the road's modes cost a dense symmetric eigen-decomposition,
``O(n^3)`` (0.07 s at 256 elements, 0.4 s at 512, 5 s at 1024, one core);
the whole guard takes 0.07 s for the FE road with 112 elements, 0.26 s
with 256, 1 s with 512 and 9 s with 1024 elements (about 40 s expected at
2048). Beyond some 1000 elements it is noticeable, though still small
against integrating such a model; ``simulate(check_stability=False)``
skips it.
"""

from __future__ import annotations

import dataclasses
import math
import time
import warnings
from dataclasses import dataclass, field

import numpy as np
import scipy.linalg as la
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from .errors import ParameterError
from .road_models import build_road
from .scenario import Scenario, paper_scenario
from .system import CONTACT_STATES, CoupledSystem
from .threads import single_threaded_blas
from .vehicle import suspension_matrices

GROWTH_TOLERANCE = 1e-6
"""Largest real part (1/s) still called stable. Far below the slowest decay
of the paper's example (-1.36 1/s, the body roll mode) and the weakest
instability found (+0.02 1/s, FE road with 136 elements); far above the
round-off in the real parts of the non-rigid eigenvalues (below 1e-9 1/s
measured: dense and structured methods agree to that)."""

RIGID_TOLERANCE = 1e-3
"""Modulus (1/s) below which a computed eigenvalue may be one of the exact
rigid-body zeros (the dense method gives them as round-off, up to 3e-5
measured, from their Jordan blocks)."""

DENSE_LIMIT = 200
"""First-order size up to which ``method="auto"`` uses the dense method."""

METHODS = ("auto", "dense", "structured")

STATE_NAMES = {
    (1, 1): "both wheels in contact",
    (1, 0): "left wheel in contact, right wheel off",
    (0, 1): "left wheel off, right wheel in contact",
    (0, 0): "both wheels off the road",
}

SINC_MINIMUM = -0.21723362821122166
"""``min_x sin(x) / x``, at ``x = 4.4934`` (``tan x = x``)."""

_STEP_TOLERANCE = 1e-14
_MAX_SWEEPS = 80
_CHUNK = 256


class UnstableDiscretisationError(RuntimeError):
    """The coupled system has a growing mode in a contact state the run can reach.

    Raised by :func:`galerkin.simulate` (unless ``allow_unstable=True``)
    before it integrates anything.

    Attributes
    ----------
    report : StabilityReport
    state : tuple
        The contact state with the largest growth rate.
    growth_rate : float
        Its largest real part, 1/s.
    frequency : float
        The worst mode's angular frequency, rad/s.
    road : str
        Road model name.
    """

    def __init__(self, report):
        self.report = report
        worst = report.worst
        self.state = worst.state
        self.growth_rate = worst.max_real_part
        self.frequency = worst.frequency
        self.road = report.road_name
        super().__init__(unstable_message(report))


class UnstableDiscretisationWarning(RuntimeWarning):
    """Issued when an unstable discretisation is integrated on request."""


def unstable_message(report):
    """The text of :class:`UnstableDiscretisationError` for ``report``."""
    worst = report.worst
    parts = [f"unstable discretisation: road model {report.road_text}, "
             f"tyre reading {report.tyre_reading!r}."]
    for entry in report.unstable:
        parts.append(
            f" In contact state {entry.state} ({STATE_NAMES[entry.state]}) the coupled "
            f"system has an eigenvalue with real part {entry.max_real_part:+.4g} 1/s "
            f"(growth rate; e-folding time {1.0 / entry.max_real_part:.3g} s) at "
            f"{entry.frequency:.5g} rad/s ({entry.frequency / (2 * math.pi):.5g} Hz)"
            f"{'' if entry.unstable_modes == 1 else f', {entry.unstable_modes} growing modes'}.")
    shape = worst.shape
    if shape is not None:
        j = shape.wheel
        parts.append(
            f" Worst mode, under the {('left', 'right')[j]} wheel: centre value "
            f"{shape.centre[j]:+.3g}, patch mean {shape.patch_mean[j]:+.3g} (mode scaled "
            "to max |w| = 1 near the wheels).")
    parts.append(
        " The tyre damper reads the road velocity at the patch centre but its force is "
        "spread over the patch, so it feeds modes whose centre value and patch mean have "
        "opposite signs (MODEL_NOTES 2.7). Use tyre_reading='patch-mean' "
        "(--tyre-reading patch-mean: passive for every mesh and basis), a mesh or basis "
        "that `halfcar stability` reports stable, or allow_unstable=True "
        "(--allow-unstable) to integrate it anyway.")
    return "".join(parts)


# ---------------------------------------------------------------------------
# results
# ---------------------------------------------------------------------------
@dataclass(frozen=True)
class ModeShape:
    """Shape of one coupled mode in the wheel regions.

    The complex mode is turned to make its largest sample real and scaled
    to ``max |w| = 1`` over the samples; ``w`` is the real part.

    Attributes
    ----------
    y : ndarray, shape (2, k)
        Sample positions across the road around each wheel, m
        (patch centre +- 2 patch widths).
    w : ndarray, shape (2, k)
        Road deflection of the mode at ``y``.
    centre, patch_mean : ndarray, shape (2,)
        The mode's road deflection at each patch centre and its patch mean.
    wheel : int
        The wheel whose region holds the largest deflection.
    residual : float
        ``|Q(l) x| / (|Q(l)|_1 |x|)`` of the computed mode (round-off size if
        ``l`` is an eigenvalue of the operator).
    """

    y: np.ndarray
    w: np.ndarray
    centre: np.ndarray
    patch_mean: np.ndarray
    wheel: int
    residual: float

    def summary(self):
        """JSON-ready dict (the samples rounded to 6 digits)."""
        return {"wheel": ("left", "right")[self.wheel],
                "centre_value": [float(v) for v in self.centre],
                "patch_mean": [float(v) for v in self.patch_mean],
                "relative_residual": float(self.residual),
                "y_m": np.round(self.y, 6).tolist(), "w": np.round(self.w, 6).tolist()}


@dataclass(frozen=True)
class StateStability:
    """Eigenvalue facts of one contact state.

    Attributes
    ----------
    state : tuple
    max_real_part : float
        Largest real part of the eigenvalues other than the rigid-body zeros, 1/s.
    eigenvalue : complex
        That eigenvalue (the one with ``Im >= 0``).
    stable : bool
        ``max_real_part <= tolerance``.
    unstable_modes : int
        Eigenvalues (counted once per conjugate pair) above the tolerance.
    rigid_modes : int
        Rigid-body zero eigenvalues (2 per free rigid motion).
    eigenvalue_count : int
        All eigenvalues, rigid ones included: ``2 (4 + n)``.
    method : str
        ``"dense"`` or ``"structured"``.
    seconds : float
        Computing time (not part of any result).
    shape : ModeShape or None
        The worst mode in the wheel regions (when requested).
    eigenvalues : ndarray or None
        All non-rigid eigenvalues (when requested).
    """

    state: tuple
    max_real_part: float
    eigenvalue: complex
    stable: bool
    unstable_modes: int
    rigid_modes: int
    eigenvalue_count: int
    method: str
    seconds: float = 0.0
    shape: ModeShape = None
    eigenvalues: np.ndarray = field(default=None, repr=False)

    @property
    def frequency(self):
        """Angular frequency of the worst mode, rad/s."""
        return float(abs(self.eigenvalue.imag))

    def summary(self):
        """JSON-ready dict."""
        out = {"state": list(self.state), "description": STATE_NAMES[self.state],
               "stable": self.stable, "max_real_part_1_s": self.max_real_part,
               "worst_frequency_rad_s": self.frequency,
               "worst_frequency_hz": self.frequency / (2 * math.pi),
               "unstable_modes": self.unstable_modes, "rigid_modes": self.rigid_modes,
               "eigenvalues": self.eigenvalue_count, "method": self.method}
        if self.shape is not None:
            out["worst_mode"] = self.shape.summary()
        return out


@dataclass(frozen=True)
class StabilityReport:
    """Stability of one coupled discretisation in the contact states analysed.

    Attributes
    ----------
    road_name : str
    road_text : str
        The road model and its mesh or basis, in words.
    description : dict
        The road model's description.
    tyre_reading : str
    tolerance : float
        Growth rate (1/s) above which a state is unstable.
    states : tuple of StateStability
    """

    road_name: str
    road_text: str
    description: dict
    tyre_reading: str
    tolerance: float
    states: tuple

    @property
    def stable(self):
        """True when every analysed state is stable."""
        return all(entry.stable for entry in self.states)

    @property
    def worst(self):
        """The state with the largest real part."""
        return max(self.states, key=lambda entry: entry.max_real_part)

    @property
    def unstable(self):
        """The unstable states."""
        return [entry for entry in self.states if not entry.stable]

    @property
    def max_real_part(self):
        """Largest real part over the analysed states, 1/s."""
        return self.worst.max_real_part

    def state(self, state):
        """The entry of contact state ``state``."""
        for entry in self.states:
            if entry.state == tuple(state):
                return entry
        raise KeyError(state)

    def summary(self):
        """JSON-ready dict."""
        return {"road_model": dict(self.description, name=self.road_name),
                "road": self.road_text, "tyre_reading": self.tyre_reading,
                "stable": self.stable, "max_real_part_1_s": self.max_real_part,
                "tolerance_1_s": self.tolerance,
                "states": [entry.summary() for entry in self.states]}

    def text(self):
        """A few lines for the terminal."""
        lines = [f"{self.road_text}, tyre reading {self.tyre_reading}: "
                 f"{'stable' if self.stable else 'UNSTABLE'}"]
        for e in self.states:
            line = (f"  state {e.state[0]}{e.state[1]} ({STATE_NAMES[e.state]}): largest real "
                    f"part {e.max_real_part:+.6g} 1/s at {e.frequency:.6g} rad/s"
                    f"{'' if e.stable else f', {e.unstable_modes} growing mode(s)'}"
                    f"{f', {e.rigid_modes} rigid-body zeros' if e.rigid_modes else ''}"
                    f" [{e.method}]")
            if e.shape is not None and not e.stable:
                j = e.shape.wheel
                line += (f"; worst mode under the {('left', 'right')[j]} wheel: centre "
                         f"{e.shape.centre[j]:+.3g}, patch mean {e.shape.patch_mean[j]:+.3g}")
            lines.append(line)
        return "\n".join(lines)


# ---------------------------------------------------------------------------
# building blocks
# ---------------------------------------------------------------------------
def _dense(matrix):
    return matrix.toarray() if sp.issparse(matrix) else np.asarray(matrix)


def first_order_matrix(system, state):
    """The dense first-order matrix ``A(s)`` of size ``2 (4 + n)``."""
    state = tuple(int(v) for v in state)
    damping, stiffness = system.operators(state)
    mass = _dense(system.mass)
    damping, stiffness = _dense(damping), _dense(stiffness)
    n = system.size
    matrix = np.zeros((2 * n, 2 * n))
    matrix[:n, n:] = np.eye(n)
    right = np.hstack([-stiffness, -damping])
    if np.count_nonzero(mass - np.diag(np.diag(mass))) == 0:
        matrix[n:] = right / np.diag(mass)[:, None]
    else:
        matrix[n:] = la.solve(mass, right, assume_a="pos")
    return matrix


def _active(state):
    return [j for j in range(2) if state[j]]


def _vehicle_blocks(system, state):
    """Vehicle matrices and coupling vectors of the active wheels."""
    vehicle = system.scenario.vehicle
    mass, damping, stiffness = suspension_matrices(vehicle)
    active = _active(state)
    g = system.tyre_gradient[active]          # (m, size)
    h = system.tyre_load[active]              # (m, size)
    return mass, damping, stiffness, g, h


def rigid_mode_count(system, state):
    """Number of rigid-body zero eigenvalues of ``A(s)``: twice the free rigid motions.

    A rigid motion ``x`` of the vehicle with no tyre of the state stretched
    (``K_v x = 0`` and ``g_j . x = 0`` for the active wheels) leaves the road
    at rest and meets no damper either, so it is a Jordan block of ``0``.
    """
    mass, damping, stiffness, g, h = _vehicle_blocks(system, state)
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
    mass, stiffness, damping = _dense(road.mass), _dense(road.stiffness), _dense(road.damping)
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


# ---------------------------------------------------------------------------
# eigenvalues
# ---------------------------------------------------------------------------
class _NoStructure(Exception):
    """The structured method does not apply or did not certify its roots."""


def _remove_rigid(values, rigid):
    """Drop the ``rigid`` eigenvalues nearest 0 if they are round-off zeros."""
    if rigid == 0:
        return values, 0
    order = np.argsort(np.abs(values), kind="stable")
    if np.abs(values[order[rigid - 1]]) > RIGID_TOLERANCE:
        return values, 0  # not recognisable: keep them all, report them as they are
    return values[np.sort(order[rigid:])], rigid


def _dense_eigenvalues(system, state):
    values = la.eigvals(first_order_matrix(system, state), check_finite=False)
    return _remove_rigid(values, rigid_mode_count(system, state))


def _structured_eigenvalues(system, state, modes):
    """All eigenvalues of ``A(s)`` from the secular equation; see the module docstring."""
    if modes.damping_rate is None:
        raise _NoStructure("road damping not proportional to its mass")
    alpha = modes.damping_rate
    omega2 = modes.omega_squared
    phi = modes.vectors
    kl, cl = system.tyre_stiffness, system.tyre_damping
    mv, cv, kv, g, h = _vehicle_blocks(system, state)
    m = g.shape[0]
    n = omega2.size
    gv, hv = g[:, :4], h[:, :4].T               # (m, 4), (4, m)
    gr = g[:, 4:] @ phi                          # (m, n): g_j . phi_k
    hr = h[:, 4:] @ phi                          # (m, n): phi_k . h_j
    # vehicle on the rigid road through the active tyres: starting values
    kt = kv - kl * hv @ gv
    ct = cv - cl * hv @ gv
    rigid = rigid_mode_count(system, state)
    a8 = np.zeros((8, 8))
    a8[:4, 4:] = np.eye(4)
    a8[4:] = np.hstack([-np.linalg.solve(mv, kt), -np.linalg.solve(mv, ct)])
    vehicle_start = la.eigvals(a8)
    vehicle_start = vehicle_start[np.argsort(np.abs(vehicle_start), kind="stable")][rigid:]
    # road poles and their first-order shifts
    root = np.sqrt((0.25 * alpha**2 - omega2).astype(complex))
    poles = np.concatenate([-0.5 * alpha + root, -0.5 * alpha - root])
    coupling = np.einsum("jk,jk->k", gr, hr)     # sum_j (g_j . phi_k)(phi_k . h_j)
    coupling2 = np.tile(coupling, 2)
    derivative = 2.0 * poles + alpha
    critical = np.abs(derivative) <= 1e-8 * np.maximum(np.abs(poles), 1.0)
    shift = np.where(critical, 0.0,
                     (kl + cl * poles) * coupling2 / np.where(critical, 1.0, derivative))
    scale = np.maximum(np.abs(poles), 1.0)
    seen = np.abs(shift) > _STEP_TOLERANCE * scale
    seen_mode = seen[:n] | seen[n:]
    if m == 0 or not np.any(seen_mode):
        # nothing couples: the decoupled eigenvalues are exact
        values = np.concatenate([vehicle_start, poles])
        return values, rigid
    fixed = np.concatenate([poles[:n][~seen_mode], poles[n:][~seen_mode]])
    keep = np.flatnonzero(seen_mode)
    w2 = omega2[keep]
    pair = np.einsum("ik,jk->kij", gr[:, keep], hr[:, keep]).reshape(keep.size, m * m)
    start = np.concatenate([poles[:n][keep] + shift[:n][keep],
                            poles[n:][keep] + shift[n:][keep]])
    start = np.where(critical[np.concatenate([keep, keep + n])],
                     start + 1e-6 * scale[np.concatenate([keep, keep + n])], start)
    z = np.concatenate([vehicle_start, start]).astype(complex)
    # separate coincident starting values (repulsion needs distinct points)
    order = np.argsort(z.real + 1e-3 * z.imag)
    close = np.abs(np.diff(z[order])) <= 1e-12 * np.maximum(np.abs(z[order][1:]), 1.0)
    if np.any(close):
        z[order[1:][close]] *= 1.0 + 1e-9 * (1 + np.arange(np.count_nonzero(close)))
    eye = np.eye(m)

    def log_derivative(x):
        """``chi'(x) / chi(x)`` of the deflated characteristic polynomial."""
        x3 = x[:, None, None]
        qv = x3**2 * mv + x3 * cv + kv
        dqv = 2.0 * x3 * mv + cv
        qinv = np.linalg.inv(qv)
        out = np.einsum("nij,nji->n", qinv, dqv)
        q = x[:, None] ** 2 + alpha * x[:, None] + w2[None, :]
        with np.errstate(divide="ignore", invalid="ignore"):
            iq = 1.0 / q
        dq = 2.0 * x[:, None] + alpha
        out = out + np.sum(dq * iq, axis=1)
        qh = qinv @ hv                                          # (N, 4, m)
        gq = np.einsum("ik,nkl->nil", gv, qinv)                 # (N, m, 4)
        zmat = np.einsum("ik,nkj->nij", gv, qh) + (iq @ pair).reshape(-1, m, m)
        dz = -np.einsum("nil,nlk,nkj->nij", gq, dqv, qh) \
            - ((dq * iq * iq) @ pair).reshape(-1, m, m)
        tau = (kl + cl * x)[:, None, None]
        smat = eye[None] - tau * zmat
        dsmat = -cl * zmat - tau * dz
        if m == 1:
            det, ddet = smat[:, 0, 0], dsmat[:, 0, 0]
        else:
            det = smat[:, 0, 0] * smat[:, 1, 1] - smat[:, 0, 1] * smat[:, 1, 0]
            ddet = (dsmat[:, 0, 0] * smat[:, 1, 1] + smat[:, 0, 0] * dsmat[:, 1, 1]
                    - dsmat[:, 0, 1] * smat[:, 1, 0] - smat[:, 0, 1] * dsmat[:, 1, 0])
        with np.errstate(divide="ignore", invalid="ignore"):
            out = out + ddet / det
            if rigid:
                out = out - rigid / x
        return out

    active = np.ones(z.size, dtype=bool)
    for _ in range(_MAX_SWEEPS):
        index = np.flatnonzero(active)
        steps = np.empty(index.size, dtype=complex)
        for lo in range(0, index.size, _CHUNK):
            part = index[lo:lo + _CHUNK]
            x = z[part]
            with np.errstate(all="ignore"):
                ld = log_derivative(x)
                newton = np.where(np.isfinite(ld) & (ld != 0), 1.0 / ld, 0.0)
                diff = x[:, None] - z[None, :]
                repel = 1.0 / diff
            repel[~np.isfinite(repel)] = 0.0
            total = repel.sum(axis=1)
            with np.errstate(all="ignore"):
                steps[lo:lo + _CHUNK] = newton / (1.0 - newton * total)
        if not np.all(np.isfinite(steps)):
            raise _NoStructure("non-finite Aberth step")
        z[index] -= steps
        done = np.abs(steps) <= _STEP_TOLERANCE * np.maximum(np.abs(z[index]), 1.0)
        active[index[done]] = False
        if not active.any():
            break
    else:
        raise _NoStructure(f"{np.count_nonzero(active)} roots not converged")
    values = np.concatenate([z, fixed])
    # certificate: the eigenvalues sum to the trace of A(s)
    trace = -(np.trace(np.linalg.solve(mv, ct)) + alpha * n - cl * float(np.sum(coupling)))
    if abs(values.real.sum() - trace) > 1e-8 * (np.abs(values.real).sum() + abs(trace)):
        raise _NoStructure("eigenvalue sum differs from the trace")
    return values, rigid


def eigenvalues(system, state, method="auto", modes=None):
    """Eigenvalues of ``A(s)`` other than its rigid-body zeros.

    Parameters
    ----------
    system : CoupledSystem
    state : tuple
    method : {"auto", "dense", "structured"}
        See the module docstring.
    modes : RoadModes, optional
        The road's modes, if already computed (structured method).

    Returns
    -------
    values : ndarray, complex
    rigid : int
        Number of rigid-body zero eigenvalues removed.
    used : str
        The method used.
    """
    if method not in METHODS:
        raise ParameterError("method", method, "one of " + ", ".join(METHODS))
    state = tuple(int(v) for v in state)
    if 2 * system.size > 100:
        with single_threaded_blas():
            return _eigenvalues(system, state, method, modes)
    return _eigenvalues(system, state, method, modes)


def _eigenvalues(system, state, method, modes):
    size = 2 * system.size
    if method == "dense" or (method == "auto" and size <= DENSE_LIMIT) or system.road.size == 0:
        values, rigid = _dense_eigenvalues(system, state)
        return values, rigid, "dense"
    try:
        modes = road_modes(system.road) if modes is None else modes
        values, rigid = _structured_eigenvalues(system, state, modes)
        return values, rigid, "structured"
    except (_NoStructure, np.linalg.LinAlgError):
        if method == "structured":
            raise
        values, rigid = _dense_eigenvalues(system, state)
        return values, rigid, "dense"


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
            return x * x * _dense(system.mass) + x * _dense(damping) + _dense(stiffness)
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


def analyse_stability(system, states=None, method="auto", shapes=True,
                      tolerance=GROWTH_TOLERANCE, keep_eigenvalues=False):
    """Eigenvalue analysis of ``system`` in each contact state.

    Parameters
    ----------
    system : CoupledSystem
    states : sequence of tuple, optional
        Default: ``system.states`` (every state the run can reach).
    method : {"auto", "dense", "structured"}
    shapes : bool
        Compute the worst mode's shape in each state.
    tolerance : float
        Growth rate (1/s) above which a state is unstable.
    keep_eigenvalues : bool
        Keep all eigenvalues in the result.

    Returns
    -------
    StabilityReport
    """
    if method not in METHODS:
        raise ParameterError("method", method, "one of " + ", ".join(METHODS))
    if not (isinstance(tolerance, (int, float)) and math.isfinite(tolerance) and tolerance >= 0):
        raise ParameterError("tolerance", tolerance, "a finite number >= 0 (1/s)")
    states = system.states if states is None else tuple(tuple(int(v) for v in s) for s in states)
    for state in states:
        if state not in CONTACT_STATES:
            raise ParameterError("state", state, "one of " + ", ".join(map(str, CONTACT_STATES)))
    if 2 * system.size <= 100:  # tiny: BLAS threads are never started
        return _analyse(system, states, method, shapes, tolerance, keep_eigenvalues)
    # one thread: faster at these sizes, and much faster on a loaded machine
    with single_threaded_blas():
        return _analyse(system, states, method, shapes, tolerance, keep_eigenvalues)


def _analyse(system, states, method, shapes, tolerance, keep_eigenvalues):
    modes = None
    if method != "dense" and 2 * system.size > DENSE_LIMIT and system.road.size:
        modes = road_modes(system.road)
    entries = []
    for state in states:
        started = time.perf_counter()
        values, rigid, used = eigenvalues(system, state, method, modes)
        upper = values[values.imag >= 0.0]
        worst = upper[np.argmax(upper.real)] if upper.size else 0j
        largest = float(worst.real)
        shape = mode_shape(system, state, worst) if shapes and upper.size else None
        entries.append(StateStability(
            state=state, max_real_part=largest, eigenvalue=complex(worst),
            stable=largest <= tolerance,
            unstable_modes=int(np.count_nonzero(upper.real > tolerance)),
            rigid_modes=rigid, eigenvalue_count=int(values.size + rigid), method=used,
            seconds=time.perf_counter() - started, shape=shape,
            eigenvalues=values if keep_eigenvalues else None))
    return StabilityReport(road_name=system.road.name, road_text=system.road.describe(),
                           description=dict(system.road.description),
                           tyre_reading=system.tyre_reading, tolerance=float(tolerance),
                           states=tuple(entries))


def stability(scenario=None, *, road="galerkin", separation=True, tyre_reading="centre",
              method="auto", shapes=True, tolerance=GROWTH_TOLERANCE, **road_options):
    """Eigenvalue analysis of the coupled system, with the options of :func:`~galerkin.simulate`.

    Every contact state the run can reach is analysed (all four, or
    ``(1, 1)`` with ``separation=False``). ``road`` is a registered name or a
    :class:`~galerkin.road_models.RoadModel`; ``road_options`` are the road
    model's (``modes``, ``basis``; ``elements``), with the same defaults as
    in :func:`~galerkin.simulate`.

    Returns
    -------
    StabilityReport

    Examples
    --------
    >>> report = stability()                       # the paper's model
    >>> report.stable, round(report.state((1, 1)).max_real_part, 2)
    (True, -1.36)
    """
    scenario = paper_scenario() if scenario is None else scenario
    if not isinstance(scenario, Scenario):
        raise ParameterError("scenario", scenario, "a galerkin.scenario.Scenario")
    if not isinstance(separation, bool):
        raise ParameterError("separation", separation, "True or False")
    road_model = build_road(scenario, road, **road_options)
    system = CoupledSystem(scenario, road_model, separation=separation, tyre_reading=tyre_reading)
    return analyse_stability(system, method=method, shapes=shapes, tolerance=tolerance)


def check_discretisation(system, allow_unstable=False, method="auto",
                         tolerance=GROWTH_TOLERANCE):
    """The guard of :func:`galerkin.simulate`: analyse every reachable state.

    Raises
    ------
    UnstableDiscretisationError
        If some state is unstable and ``allow_unstable`` is False. With
        ``allow_unstable`` True an :class:`UnstableDiscretisationWarning` is
        issued instead.

    Returns
    -------
    StabilityReport
    """
    report = analyse_stability(system, method=method, shapes=False, tolerance=tolerance)
    if report.stable:
        return report
    # the worst mode's shape goes into the message
    worst = report.worst
    with single_threaded_blas():
        shape = mode_shape(system, worst.state, worst.eigenvalue)
    shaped = tuple(
        dataclasses.replace(entry, shape=shape) if entry is worst else entry
        for entry in report.states)
    report = dataclasses.replace(report, states=shaped)
    if not allow_unstable:
        raise UnstableDiscretisationError(report)
    warnings.warn(unstable_message(report), UnstableDiscretisationWarning, stacklevel=3)
    return report


# ---------------------------------------------------------------------------
# the mechanism: damping given to each road mode by the tyre damper
# ---------------------------------------------------------------------------
@dataclass(frozen=True)
class ModalTyreDamping:
    """First-order damping of the road's modes by the tyre dampers.

    Attributes
    ----------
    omega : ndarray, shape (n,)
        Natural frequencies of the road alone, rad/s, increasing.
    centre, patch_mean : ndarray, shape (2, n)
        Centre value and patch mean of each mode normalised to unit physical
        modal mass (m per sqrt(kg)).
    tyre_rate : ndarray, shape (n,)
        ``eps_k = c_L sum_j s_j (reading_j . phi_k)(load_j . phi_k)``, 1/s,
        with the system's reading: ``c_L sum_j s_j chi_jk pi_jk`` for the
        centre reading, ``c_L sum_j s_j pi_jk^2`` for the patch mean.
    foundation_rate : float
        ``alpha = c_S / (rho h_B)``, 1/s.
    predicted : ndarray, shape (n,), complex
        First-order eigenvalue of each mode in the coupled system
        (``Im >= 0`` branch), for comparison with :func:`eigenvalues`.
    state : tuple
    """

    omega: np.ndarray
    centre: np.ndarray
    patch_mean: np.ndarray
    tyre_rate: np.ndarray
    foundation_rate: float
    predicted: np.ndarray
    state: tuple

    @property
    def predicted_real_part(self):
        """``Re`` of the first-order eigenvalues, 1/s (about ``-(alpha + eps) / 2``)."""
        return self.predicted.real

    @property
    def negative(self):
        """Indices of the modes the tyre damper de-stabilises (``eps_k < 0``)."""
        return np.flatnonzero(self.tyre_rate < 0.0)


def modal_tyre_damping(system, state=(1, 1), modes=None):
    """Per-mode tyre damping of the road of ``system`` (:class:`ModalTyreDamping`).

    Numerical for any road model: the modes of the road alone
    (:func:`road_modes`) and the coupling vectors of ``system`` (so the
    system's tyre reading is the one analysed).
    """
    road = system.road
    state = tuple(int(v) for v in state)
    modes = road_modes(road) if modes is None else modes
    if modes.damping_rate is None:
        raise ParameterError("road damping", "not proportional to the mass",
                             "a Kelvin foundation (C_r = alpha M_r) for the modal analysis")
    phi = modes.vectors
    active = _active(state)
    gr = system.tyre_gradient[active, 4:] @ phi
    hr = system.tyre_load[active, 4:] @ phi
    coupling = np.einsum("jk,jk->k", gr, hr)
    rate = -system.tyre_damping * coupling
    alpha = modes.damping_rate
    root = np.sqrt((0.25 * alpha**2 - modes.omega_squared).astype(complex))
    pole = -0.5 * alpha + np.where(root.imag < 0, -root, root)
    derivative = 2.0 * pole + alpha
    with np.errstate(divide="ignore", invalid="ignore"):
        shift = np.where(np.abs(derivative) > 0,
                         (system.tyre_stiffness + system.tyre_damping * pole) * coupling
                         / derivative, 0.0)
    scale = np.ones(road.size) if road.row_scale is None else np.asarray(road.row_scale)
    physical = phi / np.sqrt(np.einsum("ik,i,ik->k", phi, scale, _dense(road.mass) @ phi))
    centre = road.reading @ physical
    patch = (road.patch_mean_reading @ physical if road.patch_mean_reading is not None
             else np.full_like(centre, np.nan))
    return ModalTyreDamping(omega=modes.omega, centre=centre, patch_mean=patch,
                            tyre_rate=rate, foundation_rate=alpha, predicted=pole + shift,
                            state=state)


def sine_tyre_damping(scenario, wave_numbers, state=(1, 1), tyre_reading="centre"):
    """The tyre damping of the sine modes ``sin(n pi y / L)`` in closed form.

    ``chi_jn = sin(n pi y_Dj / L)``, ``pi_jn = sinc_n chi_jn`` with
    ``sinc_n = sin(n pi b_L / 2L) / (n pi b_L / 2L)``, modal mass
    ``m = rho h_B b_B L / 2``:

        eps_n = (c_L / m) sum_j s_j chi_jn pi_jn        (centre reading)
        eps_n = (c_L / m) sum_j s_j pi_jn^2             (patch-mean reading)

    Returns
    -------
    dict
        ``wave_numbers``, ``centre`` (2, N), ``patch_mean`` (2, N),
        ``sinc`` (N,), ``modal_mass`` (kg), ``tyre_rate`` (N,) 1/s,
        ``foundation_rate`` (1/s), ``predicted_real_part`` (N,) 1/s
        (``-(alpha + eps) / 2``, valid for modes far above the vehicle's),
        and ``lower_bound``: the least ``eps`` over *all* n, 1/s
        (``(c_L / m) (sum_j s_j) min sinc``, centre reading; 0 for patch mean).
    """
    beam, vehicle = scenario.road_beam, scenario.vehicle
    numbers = np.asarray(wave_numbers)
    length = beam.length
    chi = np.sin(np.outer(scenario.wheel_positions, numbers) * np.pi / length)
    x = numbers * np.pi * vehicle.wheel_width / (2.0 * length)
    sinc = np.sin(x) / x
    patch = sinc * chi
    mass = beam.mass_per_area * beam.width * length / 2.0
    s = np.asarray(state, dtype=float)[:, None]
    read = chi if tyre_reading == "centre" else patch
    rate = vehicle.tyre_damping / mass * np.sum(s * read * patch, axis=0)
    alpha = beam.foundation_damping / beam.mass_per_area
    bound = (vehicle.tyre_damping / mass * float(np.sum(state)) * SINC_MINIMUM
             if tyre_reading == "centre" else 0.0)
    return {"wave_numbers": numbers, "centre": chi, "patch_mean": patch, "sinc": sinc,
            "modal_mass": mass, "tyre_rate": rate, "foundation_rate": alpha,
            "predicted_real_part": -0.5 * (alpha + rate), "lower_bound": bound}


# ---------------------------------------------------------------------------
# the work-energy identity
# ---------------------------------------------------------------------------
ENERGY_TERMS = ("suspension_dissipation", "foundation_dissipation", "tyre_work",
                "road_work", "patch_mismatch")


def _energy_forms(system):
    """Quadratic forms in the augmented state ``z = [q, q', 1, r1, r1', r1'', r2, ...]``.

    Returns the energy form ``E`` (``z^T E z`` = kinetic + elastic + gravity
    potential, tyres excluded) and, per contact state, the power forms of
    :data:`ENERGY_TERMS` and the matrix ``A(s)`` of the augmented system.
    """
    road = system.road
    if road.row_scale is None or road.patch_mean_reading is None:
        raise ParameterError("road model", road.name,
                             "a road model with row_scale and patch_mean_reading")
    n = system.size
    m = 2 * n + 7
    e = 2 * n
    scale = np.concatenate([np.ones(4), np.asarray(road.row_scale, dtype=float)])
    mass = _dense(system.mass)
    damping0, stiffness0 = (_dense(x) for x in system.operators((0, 0)))
    mass_p = scale[:, None] * mass
    stiffness_p = scale[:, None] * stiffness0
    damping_p = scale[:, None] * damping0
    energy = np.zeros((m, m))
    energy[n:e, n:e] = 0.5 * mass_p
    energy[:n, :n] = 0.5 * 0.5 * (stiffness_p + stiffness_p.T)
    gravity = scale * system.gravity_force
    energy[:n, e] -= 0.5 * gravity
    energy[e, :n] -= 0.5 * gravity

    def sym(a, b):
        return 0.5 * (np.outer(a, b) + np.outer(b, a))

    kl, cl = system.tyre_stiffness, system.tyre_damping
    rows = {}
    for j in range(2):
        qbar = np.zeros(m)
        qbar[:n] = kl * system.tyre_gradient[j]
        qbar[n:e] = cl * system.tyre_gradient[j]
        qbar[e + 1 + 3 * j] = kl
        qbar[e + 2 + 3 * j] = cl
        dz_rate = np.zeros(m)
        dz_rate[n:e] = system.tyre_gradient[j]
        dz_rate[e + 2 + 3 * j] = 1.0
        r_rate = np.zeros(m)
        r_rate[e + 2 + 3 * j] = 1.0
        mismatch = np.zeros(m)
        mismatch[n + 4:e] = system.reading_rows[j] - road.patch_mean_reading[j]
        rows[j] = (qbar, dz_rate, r_rate, mismatch)
    vehicle_damping = np.zeros((m, m))
    vehicle_damping[n:n + 4, n:n + 4] = damping_p[:4, :4]
    foundation = np.zeros((m, m))
    foundation[n + 4:e, n + 4:e] = 0.5 * (damping_p[4:, 4:] + damping_p[4:, 4:].T)
    forms = {}
    for state in CONTACT_STATES:
        tyre, supplied, leak = (np.zeros((m, m)) for _ in range(3))
        for j in range(2):
            if state[j]:
                qbar, dz_rate, r_rate, mismatch = rows[j]
                tyre += sym(qbar, dz_rate)
                supplied += sym(qbar, r_rate)
                leak += sym(qbar, mismatch)
        forms[state] = (vehicle_damping, foundation, tyre, supplied, leak)
    return energy, forms


def _augmented_matrix(system, state):
    n = system.size
    m, e = 2 * n + 7, 2 * n
    damping, stiffness = (_dense(x) for x in system.operators(state))
    mass = _dense(system.mass)
    forcing = np.zeros((n, 7))
    forcing[:, 0] = system.gravity_force
    forcing[:, [1, 2, 4, 5]] = system.forcing_map(state)
    right = np.hstack([-stiffness, -damping, forcing])
    matrix = np.zeros((m, m))
    matrix[:n, n:e] = np.eye(n)
    matrix[n:e] = la.solve(mass, right, assume_a="pos")
    for j in range(2):
        base = e + 1 + 3 * j
        matrix[base, base + 1] = 1.0
        matrix[base + 1, base + 2] = 1.0
    return matrix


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


def energy_balance(result):
    """The work-energy identity of a run, with every integral exact.

    With ``E`` the kinetic, elastic and gravitational energy of vehicle and
    road (tyres excluded; road rows brought to virtual-work form by the road
    model's ``row_scale``), the equations of motion give, exactly,

        E(t) - E(0) = - W_suspension - W_foundation - W_tyre + W_road + W_mismatch,

    ``W_tyre = int sum_j F_Lj d(dz_j)/dt dt`` (the work the tyres absorb),
    ``W_road = int sum_j F_Lj dr_j/dt dt`` (supplied by the road profile) and
    ``W_mismatch = int sum_j F_Lj (reading_j - patch_mean_j) . a' dt``: the
    power the tyre force delivers to the road that the tyre's own deflection
    does not account for. It vanishes identically with the patch-mean
    reading - that is the energy consistency - and not with the centre
    reading.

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
    reading = result.road.description.get("tyre_reading", "centre")
    system = CoupledSystem(result.scenario, result.road, separation=result.separation,
                           tyre_reading=reading)
    n = system.size
    if result.coordinates.shape[1] != n:
        raise ParameterError("result", "without road histories",
                             "a result of simulate(..., full_history=True)")
    energy_form, forms = _energy_forms(system)
    profile = result.scenario.profile
    times = np.asarray(result.times)
    count = times.size
    z = np.zeros((count, 2 * n + 7))
    z[:, :n] = result.coordinates
    z[:, n:2 * n] = result.velocities
    z[:, 2 * n] = 1.0
    kinks = list(profile.kink_times())
    road = profile.samples(times)  # (2, 3, K), right limits
    z[:, 2 * n + 1:2 * n + 4] = road[0].T
    z[:, 2 * n + 4:2 * n + 7] = road[1].T
    states = np.asarray(result.contact_states, dtype=int)
    dt = result.scenario.run.time_step
    slack = 1e-9 * dt
    events = sorted([(t, "kink", None) for t in kinks]
                    + [(s.time, "switch", s.wheel) for s in result.switches])
    event_times = np.array([t for t, _, _ in events])
    matrices, step_integrals = {}, {}

    def matrix_of(state):
        if state not in matrices:
            matrices[state] = _augmented_matrix(system, state)
        return matrices[state]

    increments = np.zeros((count - 1, len(ENERGY_TERMS)))
    # steps with no event strictly inside: one precomputed integral per state
    inside = np.zeros(count - 1, dtype=bool)
    if event_times.size:
        first = np.searchsorted(event_times, times[:-1] + slack, side="right")
        last = np.searchsorted(event_times, times[1:] - slack, side="left")
        inside = last > first
    for code in {tuple(s) for s in states[:-1]}:
        rows = np.flatnonzero(np.all(states[:-1] == code, axis=1) & ~inside)
        if rows.size == 0:
            continue
        key = (code, dt)
        if key not in step_integrals:
            step_integrals[key] = _integrals(matrix_of(code), forms[code], dt)
        for i, w in enumerate(step_integrals[key]):
            increments[rows, i] = np.einsum("ki,ij,kj->k", z[rows], w, z[rows])
    for k in np.flatnonzero(inside):
        state = tuple(states[k])
        point, current = z[k].copy(), times[k]
        for t_event, kind, wheel in events:
            if not times[k] + slack < t_event < times[k + 1] - slack:
                continue
            tau = t_event - current
            if tau > 0:
                for i, w in enumerate(_integrals(matrix_of(state), forms[state], tau)):
                    increments[k, i] += point @ w @ point
                point = la.expm(matrix_of(state) * tau) @ point
            current = t_event
            if kind == "kink":
                data = profile.polynomial(t_event)
                point[2 * n + 1:2 * n + 4] = data[0]
                point[2 * n + 4:2 * n + 7] = data[1]
            else:
                flipped = list(state)
                flipped[wheel] = 1 - flipped[wheel]
                state = tuple(flipped)
        tau = times[k + 1] - current
        if tau > 0:
            for i, w in enumerate(_integrals(matrix_of(state), forms[state], tau)):
                increments[k, i] += point @ w @ point
    energy = np.einsum("ki,ij,kj->k", z, energy_form, z)
    cumulative = np.vstack([np.zeros(len(ENERGY_TERMS)), np.cumsum(increments, axis=0)])
    terms = {name: cumulative[:, i] for i, name in enumerate(ENERGY_TERMS)}
    change = energy - energy[0]
    without = change + terms["suspension_dissipation"] + terms["foundation_dissipation"] \
        + terms["tyre_work"] - terms["road_work"]
    scale = float(max(np.abs(change).max(), *(np.abs(v).max() for v in terms.values())))
    return dict(times=times, energy=energy, **terms,
                residual=without - terms["patch_mismatch"],
                residual_without_mismatch=without, scale=scale, tyre_reading=reading)


__all__ = ["GROWTH_TOLERANCE", "DENSE_LIMIT", "METHODS", "STATE_NAMES",
           "UnstableDiscretisationError", "UnstableDiscretisationWarning",
           "ModeShape", "StateStability", "StabilityReport", "RoadModes",
           "ModalTyreDamping", "first_order_matrix", "rigid_mode_count", "road_modes",
           "eigenvalues", "mode_shape", "analyse_stability", "stability",
           "check_discretisation", "modal_tyre_damping", "sine_tyre_damping",
           "energy_balance", "unstable_message"]
