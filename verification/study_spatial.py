"""Spatial convergence of the road discretisations on the paper's example.

Three discretisations of the road beam are refined on the paper's example
(:func:`galerkin.scenario.paper_scenario`):

* the paper's odd sine basis ``sin((2l-1) pi y / L)``, ``l = 1..N``;
* the complete sine basis ``sin(n pi y / L)``, ``n = 1..N``;
* the cubic-Hermite finite-element road (:mod:`fem_reference`).

Quantities of interest (QoIs) and their references
--------------------------------------------------
Static deflection under each wheel
    Exact: the complete sine series of the static beam problem, summed here
    from the beam equation (Eq. 17) to :data:`EXACT_TERMS` terms, independently
    of the solver. The static tyre force is ``(M_b + M_c) g / 2`` per wheel
    (Eq. 52; vertical equilibrium and symmetry), so the static road problem is
    known in closed form.
Beam natural frequencies
    Exact: ``omega_n^2 = (k_S + (EI/b_B)(n pi/L)^4) / (rho h_B)``. FE values from
    a sparse shift-invert generalised eigen-solve of the road's own ``M, K``.
Dynamic QoIs of the coupled run
    Contact-loss time per wheel, first separation instant, peak tyre force
    per wheel, peak body vertical acceleration, and the RMS difference of the
    tyre-force histories. No exact value exists: errors are measured against
    the Richardson extrapolate where the three finest levels are in the
    asymptotic range, else against the finest level (the tables say which).

Run settings
------------
The dynamic runs cover ``[0, DYNAMIC_DURATION]`` of the paper's 5-s run: the
road excitation ends at 1.13 s (end of the left bump) and every contact
switch of the example lies before it; a check compares a 5-s run with the
shortened one. The Galerkin runs use the exact-propagation integrator
(``"event"``) with ``substeps=1``: the propagator is exact for any internal
step, the substeps only refine the detection of brief excursions of the
verifying value between samples; a check compares ``substeps=1`` with the
automatic choice (``omega_max h <= pi/4``) on one level. The FE road is
integrated with ``"event-implicit"`` (generalized-alpha, dt = 1e-4 s) at
``rho_inf =`` :data:`FE_SPECTRAL_RADIUS`; see the study text for why.

The orders are in the level size ``h``: ``1/N`` for the sine bases and the
largest element length (m) for the FE road. ``error ~ h**p`` is ``N**-p``.
"""

from __future__ import annotations

import math
import time
import warnings
from dataclasses import dataclass

import numpy as np
import scipy.linalg as la
import scipy.sparse.linalg as spla
from galerkin.threads import single_threaded_blas

from fem_reference.mesh import interval_element_counts, mandatory_nodes, patch_points, subdivide
from fem_reference.road_model_fem import fem_road, fem_road_on_nodes
from galerkin import simulate
from galerkin.road_models.sine import galerkin_road
from galerkin.scenario import paper_scenario
from galerkin.stability import UnstableDiscretisationWarning
from galerkin.static import static_state
from galerkin.system import CoupledSystem

from .convergence import (fitted_order, grid_convergence_index, observed_order_pairwise)
from .study import Check, Figure, StudyResult, Table

DYNAMIC_DURATION = 1.5
"""End of the dynamic runs, s (the excitation ends at 1.13 s)."""

EXACT_TERMS = 2_000_000
"""Terms of the exact static sine series. The terms fall like ``n**-5``; the
tail beyond this many terms is below ``1e-28`` m, far below round-off."""

EIGEN_MODES = 6
"""Lowest FE road frequencies examined."""

EIGEN_FLOOR_FACTOR = 10.0
"""Relative frequency errors below this many times the measured eigen-solver
floor are left out of the order fits. The floor is measured in the study: mode
1 is 99.93 % foundation, its discretisation error (1.9e-9 on the coarsest mesh)
falls as h^4, so its error on the finer meshes (~1e-10, either sign) is the
round-off of the shift-invert solve; the floor is the largest of those."""

FE_BASE_ELEMENTS = 16
"""The self-similar FE family of the static and eigen studies: the mesh rule's
16-element mesh with every interval's element count multiplied by ``k``."""

FE_SPECTRAL_RADIUS = 0.8
"""``rho_inf`` of the generalized-alpha integrator on the FE road. The
integrator's default, 1 (no numerical damping), leaves the FE road's
unresolved modes undamped and the wheels chatter (8-34 switches instead of 4
on the 16-256-element meshes, measured in the full study); 0.8 is a common
choice and gives the Galerkin's four switches from 32 elements on."""

SWITCH_AGREEMENT_BAND = 5e-5
"""s: half the paper's time step. Switch QoIs of the two finest levels of a
family must agree within it (measured: see the check notes)."""

ASYMPTOTIC_ORDER_SPREAD = 0.25
"""Relative spread allowed between the apparent orders of the finest and the
next-finest level triplets for the Richardson extrapolate to be used as the
reference of a QoI without an exact value."""


@dataclass(frozen=True)
class Plan:
    """Levels of one run of the study.

    Attributes
    ----------
    static_modes : tuple of int
        Complete-basis ``N`` of the static study (even; the odd basis is
        run at ``N / 2``).
    envelope_range : tuple of int
        ``(N_lo, N_hi)``: complete-basis range of the error-envelope fit.
    fem_factors : tuple of int
        Multipliers ``k`` of the self-similar FE family (static, eigen).
    odd_modes, full_modes : tuple of int
        ``N`` of the dynamic runs, odd and complete basis.
    fem_elements : tuple of int
        Element counts of the dynamic FE runs (mesh rule, ``fem_road``).
    substep_check_modes : int
        Complete-basis ``N`` at which ``substeps=1`` is compared with the
        automatic choice.
    undamped_fe : bool
        Also run the FE levels with ``rho_inf = 1`` (information only).
    """

    static_modes: tuple
    envelope_range: tuple
    fem_factors: tuple
    odd_modes: tuple
    full_modes: tuple
    fem_elements: tuple
    substep_check_modes: int
    undamped_fe: bool


QUICK = Plan(static_modes=(10, 20, 40, 80, 160, 320, 640), envelope_range=(40, 640),
             fem_factors=(1, 2, 4, 8), odd_modes=(5, 10, 20, 40), full_modes=(20, 40, 80),
             fem_elements=(32, 64, 128), substep_check_modes=40, undamped_fe=False)
FULL = Plan(static_modes=(10, 20, 40, 80, 160, 320, 640, 1280), envelope_range=(40, 1280),
            fem_factors=(1, 2, 4, 8, 16), odd_modes=(5, 10, 20, 40, 80, 160),
            full_modes=(10, 20, 40, 80, 160, 320), fem_elements=(16, 32, 64, 128, 256),
            substep_check_modes=80, undamped_fe=True)

SWITCH_QOIS = ("contact_loss_left", "contact_loss_right", "first_separation")
QOI_LABELS = {
    "static_left": ("static deflection w(y_D1)", "m"),
    "static_right": ("static deflection w(y_D2)", "m"),
    "contact_loss_left": ("contact-loss time, left", "s"),
    "contact_loss_right": ("contact-loss time, right", "s"),
    "first_separation": ("first separation instant", "s"),
    "peak_force_left": ("peak tyre force, left", "N"),
    "peak_force_right": ("peak tyre force, right", "N"),
    "peak_body_acceleration": ("peak |body vertical acceleration|", "m/s^2"),
    "rms_force": ("RMS tyre-force difference", "N"),
}


# --- exact references ---------------------------------------------------------------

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


def tail_sums(terms):
    """``tails[:, N] = sum_{n > N} terms[:, n-1]``, summed smallest first.

    Parameters
    ----------
    terms : ndarray, shape (k, m)

    Returns
    -------
    ndarray, shape (k, m + 1)
        ``tails[:, 0]`` is the whole sum, ``tails[:, m]`` is 0.
    """
    reverse = np.cumsum(terms[:, ::-1], axis=1)[:, ::-1]
    return np.hstack([reverse, np.zeros((terms.shape[0], 1))])


def exact_frequencies(beam, count):
    """``omega_n``, rad/s, ``n = 1..count``, of the beam on its foundation."""
    kappa = np.arange(1, count + 1) * np.pi / beam.length
    return np.sqrt((beam.foundation_stiffness + beam.bending_stiffness_per_width * kappa**4)
                   / beam.mass_per_area)


def exact_first_bump_peak_force(scenario):
    """Tyre force just after the first bump starts, N, and the wheel index.

    Until the first bump the system rests in its static state, so the
    verifying value there is ``F0 + c_L r'(t_start+)`` exactly, with the
    parabolic bump's initial slope rate ``r' = 4 h V / l``.
    """
    profile, vehicle = scenario.profile, scenario.vehicle
    starts = profile.start_positions
    wheel = int(np.argmin(starts))
    height = (profile.left_height, profile.right_height)[wheel]
    length = (profile.left_length, profile.right_length)[wheel]
    rate = 4.0 * height * profile.speed / length
    return static_tyre_force(scenario) + vehicle.tyre_damping * rate, wheel


# --- discretisations ----------------------------------------------------------------

def self_similar_nodes(scenario, factor):
    """Nodes of the :data:`FE_BASE_ELEMENTS`-element rule mesh, interval counts times ``factor``."""
    breaks = mandatory_nodes(scenario.road_beam.length, patch_points(scenario))
    counts = interval_element_counts(breaks, FE_BASE_ELEMENTS)
    return subdivide(breaks, counts * factor)


def fem_frequencies(road, count):
    """Lowest ``count`` FE road frequencies, rad/s (sparse shift-invert about 0)."""
    # a fixed start vector: ARPACK's default is random, which is not reproducible
    values = spla.eigsh(road.stiffness.tocsc(), k=count, M=road.mass.tocsc(), sigma=0.0,
                        v0=np.ones(road.size),
                        which="LM", return_eigenvectors=False)
    return np.sqrt(np.sort(values))


def dynamic_run(scenario, **options):
    """Run :func:`galerkin.simulate` and extract the dynamic QoIs.

    Unstable discretisations (the FE road on some meshes, MODEL_NOTES 2.7)
    are integrated anyway: the study reports what they do, and the stability
    check that :func:`~galerkin.simulate` runs is recorded with the QoIs.

    Returns
    -------
    dict
        QoIs (s, N, m/s^2), the switch sequence ``[(wheel, contact), ...]``,
        the switch instants (s), the tyre-force history ``forces`` (K, 2), N,
        the integrator settings and ``stability`` (the recorded check).
    """
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UnstableDiscretisationWarning)
        result = simulate(scenario, allow_unstable=True, **options)
    forces = result.tyre_forces
    body = np.abs(result.body_acceleration)
    loss = result.contact_loss_time
    return {
        "contact_loss_left": loss["left"],
        "contact_loss_right": loss["right"],
        "first_separation": result.first_separation_time,
        "peak_force_left": float(forces[:, 0].max()),
        "peak_force_right": float(forces[:, 1].max()),
        "peak_body_acceleration": float(body.max()),
        "peak_body_acceleration_time": float(result.times[int(np.argmax(body))]),
        "switches": len(result.switches),
        "sequence": [(s.wheel, s.contact) for s in result.switches],
        "switch_times": np.array([s.time for s in result.switches]),
        "forces": forces,
        "settings": result.integrator,
        "stability": result.integrator["stability_check"],
    }


def rms_difference(a, b):
    """RMS over samples and both wheels of ``a - b``, same unit (N for forces)."""
    return float(np.sqrt(np.mean((np.asarray(a) - np.asarray(b)) ** 2)))


# --- convergence diagnostics ----------------------------------------------------------

def _safe_gci(values, sizes):
    """GCI of three levels given fine to coarse, or ``(None, reason)``."""
    try:
        return grid_convergence_index(values, sizes), ""
    except ValueError as error:
        return None, str(error)


def analyse_sequence(h, values, exact=None, reference_label="exact"):
    """Convergence diagnostics of one QoI over levels ordered coarse to fine.

    Parameters
    ----------
    h : array_like, shape (n,)
        Level sizes, strictly decreasing (coarse to fine).
    values : array_like, shape (n,)
        The QoI on those levels.
    exact : float, optional
        Exact value, same unit (or another fixed reference value).
    reference_label : str
        How the tables name ``exact`` (``"exact"`` unless another reference
        is passed in its place).

    Returns
    -------
    dict
        ``reference`` (value) and ``reference_kind`` (``"exact"``,
        ``"Richardson extrapolate"`` or ``"finest level"``); ``errors``
        (``|value - reference|``), ``orders`` (pairwise, None where undefined),
        ``fitted`` (order over all levels with a nonzero error, or None);
        ``gci`` and ``gci_previous``
        (:class:`~verification.convergence.GridConvergence` of the three finest
        and of the next three levels, or None with ``gci_note``);
        ``monotone`` (successive differences of one sign) and ``covered``
        (exact error within the GCI band, when an exact value exists).

    Notes
    -----
    With a constant refinement ratio Celik's asymptotic ratio
    ``GCI_32 / (r^p GCI_21)`` reduces to ``phi1 / phi2`` and is ~1 whatever
    the data, so it cannot detect a pre-asymptotic sequence. The apparent
    orders of two overlapping triplets are compared instead: the extrapolate
    is used as a reference only when both converge monotonically and their
    orders differ by at most :data:`ASYMPTOTIC_ORDER_SPREAD` relative.
    """
    h = np.asarray(h, dtype=float)
    values = np.asarray(values, dtype=float)
    gci, note = (_safe_gci(values[::-1][:3], h[::-1][:3]) if values.size >= 3
                 else (None, "fewer than three levels"))
    previous, note_previous = (_safe_gci(values[::-1][1:4], h[::-1][1:4]) if values.size >= 4
                               else (None, "fewer than four levels"))
    differences = np.diff(values)
    monotone = bool(np.all(differences > 0) or np.all(differences < 0))
    asymptotic = (gci is not None and previous is not None and gci.converged
                  and previous.converged and gci.order is not None
                  and previous.order is not None and not gci.oscillatory
                  and not previous.oscillatory
                  and abs(gci.order - previous.order) <= ASYMPTOTIC_ORDER_SPREAD * gci.order)
    if exact is not None:
        reference, kind = float(exact), reference_label
    elif asymptotic:
        reference, kind = gci.extrapolated, "Richardson extrapolate"
    else:
        reference, kind = float(values[-1]), "finest level"
    errors = np.abs(values - reference)
    orders = [None]
    for i in range(1, values.size):
        if errors[i - 1] > 0 and errors[i] > 0:
            orders.append(float(observed_order_pairwise(h[i - 1:i + 1], errors[i - 1:i + 1])[0]))
        else:
            orders.append(None)
    positive = errors > 0
    fitted = (fitted_order(h[positive], errors[positive]).order
              if np.count_nonzero(positive) >= 2 else None)
    covered = None
    if exact is not None and gci is not None and gci.gci_fine is not None and values[-1] != 0:
        covered = bool(abs(values[-1] - exact) / abs(values[-1]) <= gci.gci_fine)
    return {"reference": reference, "reference_kind": kind, "errors": errors,
            "orders": orders, "fitted": fitted, "gci": gci, "gci_previous": previous,
            "gci_note": note or note_previous, "monotone": monotone, "covered": covered}


def _level_rows(quantity, levels, h, values, analysis):
    return [[quantity, level, float(size), float(value), analysis["reference_kind"],
             float(error), order]
            for level, size, value, error, order in zip(levels, h, values,
                                                        analysis["errors"], analysis["orders"])]


LEVEL_COLUMNS = ["quantity", "level", "h", "value", "reference", "error", "pairwise order"]
SUMMARY_COLUMNS = ["family", "quantity", "unit", "reference", "finest value",
                   "error of finest", "fitted order (all levels)", "GCI order p (3 finest)",
                   "p (next 3)", "Richardson extrapolate", "GCI_fine (relative)",
                   "Celik asymptotic ratio", "oscillatory", "monotone", "exact within GCI"]


def _rms_rows(levels, h, rms, reference_text):
    """Level rows and the fitted order of an RMS history difference (N).

    The RMS difference is itself an error measure against ``reference_text``;
    levels where it is 0 (the reference level itself) are left out of the orders.
    """
    rms = np.asarray(rms, dtype=float)
    positive = rms > 0
    analysis = {"errors": rms, "orders": [None], "reference_kind": reference_text}
    for i in range(1, rms.size):
        analysis["orders"].append(
            float(observed_order_pairwise(h[i - 1:i + 1], rms[i - 1:i + 1])[0])
            if positive[i - 1] and positive[i] else None)
    fitted = (fitted_order(np.asarray(h)[positive], rms[positive]).order
              if np.count_nonzero(positive) >= 2 else None)
    rows = [[QOI_LABELS["rms_force"][0], level, float(size), float(value), reference_text,
             float(value), order]
            for level, size, value, order in zip(levels, h, rms, analysis["orders"])]
    return rows, fitted


def _summary_row(family, key, values, analysis):
    label, unit = QOI_LABELS[key]
    gci, previous = analysis["gci"], analysis["gci_previous"]
    return [family, label, unit, analysis["reference_kind"], float(values[-1]),
            float(analysis["errors"][-1]), analysis["fitted"],
            None if gci is None else gci.order,
            None if previous is None else previous.order,
            None if gci is None else gci.extrapolated,
            None if gci is None else gci.gci_fine,
            None if gci is None else gci.asymptotic_ratio,
            None if gci is None else gci.oscillatory,
            analysis["monotone"], analysis["covered"]]


def _envelope(tails, low, high):
    """``max_{N <= N' <= 2 high} |tails[N']|`` for ``N = low..high``."""
    magnitude = np.abs(tails[low:2 * high + 1])
    running = np.maximum.accumulate(magnitude[::-1])[::-1]
    return running[:high - low + 1]


def _log_levels(low, high, count=48):
    return np.unique(np.geomspace(low, high, count).round().astype(int))


def _reference_slope(axis, x, anchor_x, anchor_y, order, label, style="k:"):
    x = np.asarray(x, dtype=float)
    axis.loglog(x, anchor_y * (x / anchor_x) ** order, style, lw=1, label=label)


# --- the study --------------------------------------------------------------------------

def spatial_study(quick=False):
    """Spatial convergence of the odd and complete sine bases and the FE road.

    Parameters
    ----------
    quick : bool
        Reduced level sets (about 20 s on two shared cores); the full study
        takes about 1.5 minutes.

    Returns
    -------
    StudyResult
    """
    started = time.perf_counter()
    with single_threaded_blas():
        result = _spatial_study(QUICK if quick else FULL, quick)
    result.seconds = time.perf_counter() - started
    return result


def _spatial_study(plan, quick):
    scenario = paper_scenario()
    beam = scenario.road_beam
    checks, tables, figures, data = [], [], [], {"quick": quick}
    summary_rows = []

    # ---- 1. static deflection: Galerkin ---------------------------------------------
    terms = exact_static_terms(scenario)
    tails = tail_sums(terms)
    bounds = tail_sums(np.abs(terms))
    exact_static = tails[:, 0]
    full_n = np.array(plan.static_modes)
    odd_n = full_n // 2
    full_w = np.array([static_state(CoupledSystem(scenario, galerkin_road(scenario, int(n),
                                                                          "full"))).road_deflections
                       for n in full_n])
    odd_w = np.array([static_state(CoupledSystem(scenario, galerkin_road(scenario, int(n),
                                                                         "odd"))).road_deflections
                      for n in odd_n])
    partial = exact_static[None, :] - tails[:, full_n].T
    truncation_mismatch = float(np.max(np.abs(full_w - partial)) / np.max(np.abs(exact_static)))
    odd_vs_full = float(np.max(np.abs(odd_w - full_w)) / np.max(np.abs(exact_static)))
    symmetry = float(np.max(np.abs(full_w[:, 0] - full_w[:, 1])) / np.max(np.abs(exact_static)))
    signed_error = full_w - exact_static[None, :]
    h_static = 1.0 / full_n
    static_analysis = [analyse_sequence(h_static, full_w[:, j], exact_static[j]) for j in range(2)]
    low, high = plan.envelope_range
    dense_n = _log_levels(low, high)
    envelope = _envelope(tails[0], low, high)[dense_n - low]
    envelope_fit = fitted_order(1.0 / dense_n, envelope).order
    bound_fit = fitted_order(1.0 / dense_n, bounds[0, dense_n]).order
    in_range = (full_n >= low) & (full_n <= high)
    level_fit = fitted_order(h_static[in_range], np.abs(signed_error[in_range, 0])).order
    bound_ratio = float(np.max(np.abs(signed_error) / bounds[:, full_n].T))
    patch_resolution = 2.0 * beam.length / (np.pi * scenario.vehicle.wheel_width)  # 1/eps

    rows = []
    for i, n in enumerate(full_n):
        rows.append([int(odd_n[i]), int(n), float(full_w[i, 0]), float(full_w[i, 1]),
                     float(signed_error[i, 0]), static_analysis[0]["orders"][i],
                     float(bounds[0, n]), float(abs(odd_w[i, 0] - full_w[i, 0]))])
    tables.append(Table(
        "spatial_static_galerkin",
        "Static road deflection under the wheels, sine bases (exact: "
        f"{exact_static[0]:.12e} m under both wheels)",
        ["N odd basis", "N complete basis", "w(y_D1), m", "w(y_D2), m",
         "signed error, m", "pairwise order", "tail bound: sum over n > N of abs(t_n), m",
         "abs(odd(N/2) - full(N)), m"], rows,
        note=("The odd basis with N/2 modes and the complete basis with N modes give the same "
              "static solution: the static loads are symmetric about L/2, so every even sine "
              "mode has a zero load (the two wheels' contributions cancel). Order in N "
              "(h = 1/N). The signed error changes sign: the convergence oscillates.")))
    for j, key in enumerate(("static_left", "static_right")):
        summary_rows.append(_summary_row("Galerkin (complete; odd = N/2)", key, full_w[:, j],
                                         static_analysis[j]))
    data["static_galerkin"] = {
        "exact_m": exact_static.tolist(), "full_modes": full_n.tolist(),
        "full_m": full_w.tolist(), "odd_m": odd_w.tolist(),
        "envelope_fit_order": envelope_fit, "bound_fit_order": bound_fit,
        "level_fit_order": level_fit, "truncation_mismatch_relative": truncation_mismatch}
    checks += [
        Check("Galerkin static = exact series truncated at N, max relative difference",
              truncation_mismatch, 0.0, 1e-12,
              note="the solver's static state must be the partial sum of the exact series "
                   "(only round-off of a dense solve of size <= N + 4 allowed)"),
        Check("odd basis (N/2) = complete basis (N), static, max relative difference",
              odd_vs_full, 0.0, 1e-12,
              note="even modes carry no static load (symmetric loads): identical to round-off"),
        Check("Galerkin static left = right, max relative difference", symmetry, 0.0, 1e-12,
              note="symmetric static loads give symmetric deflections in either basis"),
        Check(f"Galerkin static error envelope order, N = {low}..{high}", envelope_fit,
              4.0, 5.0,
              note="theory (study text): between the tail bound's N^-4 and the asymptotic "
                   "N^-5 of the sign-oscillating tail"),
        Check(f"tail bound sum_(n>N)|t_n| order, N = {low}..{high}", bound_fit, 3.8, 4.2,
              note="|t_n| ~ n^-5 |sin(n eps)| sin^2: the bound falls like N^-4; band 0.2 "
                   "for the |sin| oscillation about its mean"),
        Check("Galerkin static |error| / tail bound, max over levels", bound_ratio, 0.0, 1.0,
              note="triangle inequality: the error can never exceed the bound"),
    ]

    # ---- 2. static deflection: FEM (self-similar family) ---------------------------------
    fem_h, fem_w, fem_sizes = [], [], []
    fem_omega = []
    for factor in plan.fem_factors:
        nodes = self_similar_nodes(scenario, factor)
        road = fem_road_on_nodes(scenario, nodes)
        fem_w.append(static_state(CoupledSystem(scenario, road)).road_deflections)
        fem_h.append(float(np.diff(nodes).max()))
        fem_sizes.append(int(nodes.size - 1))
        fem_omega.append(fem_frequencies(road, EIGEN_MODES))
    fem_h, fem_w, fem_omega = np.array(fem_h), np.array(fem_w), np.array(fem_omega)
    fem_static_analysis = [analyse_sequence(fem_h, fem_w[:, j], exact_static[j]) for j in range(2)]
    level_rows = []
    for j, key in enumerate(("static_left", "static_right")):
        level_rows += _level_rows(QOI_LABELS[key][0], fem_sizes, fem_h, fem_w[:, j],
                                  fem_static_analysis[j])
        summary_rows.append(_summary_row("FEM (self-similar)", key, fem_w[:, j],
                                         fem_static_analysis[j]))
    tables.append(Table(
        "spatial_static_fem", "Static road deflection under the wheels, FE road "
        f"(self-similar family from the {FE_BASE_ELEMENTS}-element rule mesh; h = largest "
        "element, m; level = elements)", LEVEL_COLUMNS, level_rows,
        note="Error against the exact sine series. Nodal value at the patch centre."))
    for j, wheel in enumerate(("left", "right")):
        checks.append(Check(f"FEM static order, {wheel} wheel (fit over all levels)",
                            fem_static_analysis[j]["fitted"], 3.9, 4.1,
                            note="cubic Hermite: O(h^4) nodal error with the foundation term; "
                                 "pairwise orders measured 3.88 (16->32, pre-asymptotic) "
                                 "to 4.0 (4.25 at 256 on the right wheel, where round-off "
                                 "of ~3e-12 m starts to show); fits 3.95 (quick), 3.96-4.02 "
                                 "(full)"))
    data["static_fem"] = {"elements": fem_sizes, "h_m": fem_h.tolist(), "w_m": fem_w.tolist(),
                          "orders": [a["fitted"] for a in fem_static_analysis]}

    # ---- 3. natural frequencies --------------------------------------------------------
    omega_exact = exact_frequencies(beam, max(EIGEN_MODES, 10))
    relative = fem_omega / omega_exact[None, :EIGEN_MODES] - 1.0
    eigen_floor = EIGEN_FLOOR_FACTOR * float(np.max(np.abs(relative[1:, 0])))
    eigen_rows, eigen_fits = [], {}
    for mode in range(EIGEN_MODES):
        usable = np.abs(relative[:, mode]) > eigen_floor
        analysis = None
        if np.count_nonzero(usable) >= 2:
            analysis = analyse_sequence(fem_h[usable], fem_omega[usable, mode],
                                        omega_exact[mode])
            eigen_fits[mode + 1] = analysis["fitted"]
        for i, elements in enumerate(fem_sizes):
            order = None
            if analysis is not None and usable[i]:
                order = analysis["orders"][int(np.flatnonzero(usable).tolist().index(i))]
            eigen_rows.append([mode + 1, elements, float(fem_h[i]), float(fem_omega[i, mode]),
                               float(omega_exact[mode]), float(relative[i, mode]),
                               order if usable[i] else None,
                               "yes" if usable[i] else "round-off floor"])
    tables.append(Table(
        "spatial_eigen_fem", "FE road natural frequencies against the exact ones "
        "(self-similar family; rad/s)",
        ["mode n", "elements", "h, m", "omega FE", "omega exact", "relative error",
         "pairwise order", f"used in fit (abs error > {eigen_floor:.2g})"], eigen_rows,
        note="Mode 1 is 99.93 % foundation (the FE error only acts on the bending share), "
             "so its error reaches the eigen-solver floor at once."))
    upper_bound_violations = int(np.count_nonzero(relative[np.abs(relative) > eigen_floor] < 0))
    for mode in range(2, EIGEN_MODES + 1):
        value = eigen_fits.get(mode)
        checks.append(Check(f"FEM eigenfrequency order, mode {mode}",
                            math.nan if value is None else value, 3.9, 4.1,
                            note="cubic Hermite: O(h^4) for eigenvalues; levels with a "
                                 f"relative error above {eigen_floor:.2g} (ten times the "
                                 "measured eigen-solver floor)"))
    checks.append(Check("FE frequencies below the exact ones (count, above the floor)",
                        upper_bound_violations, 0, 0,
                        note="Rayleigh-Ritz: conforming FE frequencies are upper bounds"))
    full_road = galerkin_road(scenario, 10, "full")
    odd_road = galerkin_road(scenario, 5, "odd")
    omega_full = np.sqrt(la.eigh(full_road.stiffness, full_road.mass, eigvals_only=True))
    omega_odd = np.sqrt(la.eigh(odd_road.stiffness, odd_road.mass, eigvals_only=True))
    galerkin_eigen_error = float(np.max(np.abs(omega_full / omega_exact[:10] - 1.0)))
    rows = []
    for n in range(1, 11):
        match = np.flatnonzero(np.isclose(omega_odd, omega_exact[n - 1], rtol=1e-12))
        rows.append([n, float(omega_exact[n - 1]), float(omega_full[n - 1]),
                     float(omega_full[n - 1] / omega_exact[n - 1] - 1.0),
                     float(omega_odd[match[0]]) if match.size else "missing"])
    tables.append(Table(
        "spatial_eigen_galerkin", "Road natural frequencies of the sine bases (rad/s)",
        ["mode n", "exact", "complete basis N = 10", "relative error",
         "odd basis N = 5 (the paper)"], rows,
        note="The sine modes are the exact modes: every mode in the basis has its exact "
             "frequency (a spectral method has no eigenvalue error). The paper's odd basis "
             "lacks every antisymmetric mode (even n)."))
    checks.append(Check("Galerkin (complete, N = 10) road frequencies, max relative error",
                        galerkin_eigen_error, 0.0, 1e-13,
                        note="diagonal M and K with the exact H_n: round-off only"))
    data["eigen"] = {"exact_rad_s": omega_exact.tolist(), "fem_rad_s": fem_omega.tolist(),
                     "fem_orders": {str(k): v for k, v in eigen_fits.items()},
                     "floor": eigen_floor,
                     "odd_rad_s": omega_odd.tolist()}

    # ---- 4. dynamics: Galerkin ------------------------------------------------------------
    window = scenario.replace(duration=DYNAMIC_DURATION)
    runs = {"odd": [dynamic_run(window, modes=n, basis="odd", substeps=1)
                    for n in plan.odd_modes],
            "full": [dynamic_run(window, modes=n, basis="full", substeps=1)
                     for n in plan.full_modes]}
    finest_full = runs["full"][-1]
    families = {"odd": ("Galerkin odd (paper)", plan.odd_modes),
                "full": ("Galerkin complete", plan.full_modes)}
    dynamic_keys = ("contact_loss_left", "contact_loss_right", "first_separation",
                    "peak_force_left", "peak_body_acceleration")
    dynamic_analysis = {}
    for family, (label, modes) in families.items():
        family_runs = runs[family]
        h = 1.0 / np.array(modes, dtype=float)
        level_rows = []
        for key in dynamic_keys:
            values = np.array([run[key] for run in family_runs])
            analysis = analyse_sequence(h, values)
            dynamic_analysis[(family, key)] = (values, analysis)
            level_rows += _level_rows(QOI_LABELS[key][0], modes, h, values, analysis)
            summary_rows.append(_summary_row(label, key, values, analysis))
        rms = np.array([rms_difference(run["forces"], family_runs[-1]["forces"])
                        for run in family_runs])
        dynamic_analysis[(family, "rms_force")] = (rms, None)
        rms_rows, rms_fit = _rms_rows(modes, h, rms, "finest level")
        level_rows += rms_rows
        summary_rows.append([label, QOI_LABELS["rms_force"][0], "N", "finest level", 0.0, 0.0,
                             rms_fit] + [None] * 8)
        raw = [[n, run["contact_loss_left"], run["contact_loss_right"], run["first_separation"],
                run["switches"], run["peak_force_left"], run["peak_force_right"],
                run["peak_body_acceleration"], float(rms[i]),
                rms_difference(run["forces"], finest_full["forces"])]
               for i, (n, run) in enumerate(zip(modes, family_runs))]
        tables.append(Table(
            f"spatial_dynamic_{family}_levels",
            f"{label}: dynamic QoIs of the paper's example, t <= {DYNAMIC_DURATION:g} s "
            "(event integrator, exact propagation)",
            ["N", "contact loss left, s", "contact loss right, s", "first separation, s",
             "switches", "peak F left, N", "peak F right, N", "peak abs(a_body), m/s^2",
             "RMS dF vs finest of family, N",
             f"RMS dF vs complete N = {plan.full_modes[-1]}, N"], raw))
        tables.append(Table(f"spatial_dynamic_{family}", f"{label}: convergence of the "
                            "dynamic QoIs (h = 1/N)", LEVEL_COLUMNS, level_rows))
    data["dynamic_galerkin"] = {
        family: {"modes": list(families[family][1]),
                 **{key: [run[key] for run in runs[family]]
                    for key in dynamic_keys + ("switches", "peak_force_right")}}
        for family in families}

    def finest_pair_spread(family):
        family_runs = runs[family]
        return max(abs(family_runs[-1][key] - family_runs[-2][key]) for key in SWITCH_QOIS)

    spread = {family: finest_pair_spread(family) for family in families}
    basis_defect = max(abs(runs["odd"][-1][key] - finest_full[key]) for key in SWITCH_QOIS)
    for family, (label, modes) in families.items():
        checks.append(Check(
            f"{label}: switch QoIs of N = {modes[-2]} and {modes[-1]} agree (max |diff|)",
            spread[family], 0.0, SWITCH_AGREEMENT_BAND, "s",
            note="contact-loss times and first separation; band half an output step "
                 "(the convergence in N is not monotone, see text); measured odd 1.4e-5 s "
                 "(N = 20/40) and 4.8e-6 s (80/160), complete 2.5e-5 s (40/80) and "
                 "7.7e-6 s (160/320)"))
    checks.append(Check(
        "odd-basis defect / complete-basis spread (switch QoIs, finest levels)",
        basis_defect / spread["full"], 3.0, math.inf,
        note="the paper's basis changes the switch QoIs by more than three times the "
             "discretisation uncertainty of the complete basis: the defect is resolved; "
             "measured 11 (quick) and 37 (full)"))
    body = np.array([run["peak_body_acceleration"] for run in runs["full"]])
    checks.append(Check("complete basis: peak body acceleration, relative change between the "
                        "two finest levels", float(abs(body[-1] - body[-2]) / body[-1]),
                        0.0, 1e-5, note="smooth QoI (body response): converges fast and "
                        "monotonically; measured 3e-6 (N = 40/80) and below"))
    peak_exact, peak_wheel = exact_first_bump_peak_force(scenario)
    peak_key = ("peak_force_left", "peak_force_right")[peak_wheel]

    # substeps and window checks
    automatic = dynamic_run(window, modes=plan.substep_check_modes, basis="full")
    single = runs["full"][list(plan.full_modes).index(plan.substep_check_modes)]
    substep_difference = (float(np.max(np.abs(automatic["switch_times"] - single["switch_times"])))
                          if automatic["sequence"] == single["sequence"] else math.inf)
    checks.append(Check(
        f"substeps = 1 vs automatic ({automatic['settings']['substeps']}), complete N = "
        f"{plan.substep_check_modes}: max switch-instant difference", substep_difference,
        0.0, 1e-10, "s", note="exact propagator: the internal step only matters for "
        "detection; same sequence and instants to round-off (inf = different sequence); "
        "measured 3e-14 s (N = 40) and 1e-13 s (N = 80)"))
    long_run = dynamic_run(scenario, modes=plan.odd_modes[0], basis="odd")
    short_run = runs["odd"][0]
    window_difference = (max(abs(long_run[key] - short_run[key]) for key in
                             SWITCH_QOIS + ("peak_force_left", "peak_force_right",
                                            "peak_body_acceleration"))
                         if long_run["sequence"] == short_run["sequence"] else math.inf)
    checks.append(Check(
        f"5-s run vs {DYNAMIC_DURATION:g}-s window (odd N = {plan.odd_modes[0]}): max QoI "
        "difference", window_difference, 0.0, 1e-9, note="no switch and no peak after the "
        "window (inf = the 5-s run has other switches)"))

    # ---- 5. dynamics: FE road ---------------------------------------------------------------
    fe_runs = [dynamic_run(window, road="fem", elements=e, integrator="event-implicit",
                           spectral_radius=FE_SPECTRAL_RADIUS) for e in plan.fem_elements]
    same_integrator = dynamic_run(window, modes=plan.full_modes[-1], basis="full",
                                  integrator="event-implicit",
                                  spectral_radius=FE_SPECTRAL_RADIUS)
    stability = [(run["stability"].get("max_real_part_1_s", math.nan),
                  run["stability"].get("worst_frequency_rad_s", math.nan),
                  tuple(run["stability"].get("worst_state", ()))) for run in fe_runs]
    undamped = ([dynamic_run(window, road="fem", elements=e, integrator="event-implicit",
                             spectral_radius=1.0) for e in plan.fem_elements]
                if plan.undamped_fe else [None] * len(plan.fem_elements))
    fe_h = np.array([float(np.diff(fem_road(scenario, e).nodes).max())
                     for e in plan.fem_elements])
    reference_sequence = finest_full["sequence"]
    rows, level_rows = [], []
    for i, (elements, run) in enumerate(zip(plan.fem_elements, fe_runs)):
        rows.append([elements, float(fe_h[i]), run["contact_loss_left"],
                     run["contact_loss_right"], run["first_separation"], run["switches"],
                     run["sequence"] == reference_sequence, run["peak_force_left"],
                     run["peak_body_acceleration"],
                     rms_difference(run["forces"], same_integrator["forces"]),
                     rms_difference(run["forces"], finest_full["forces"]),
                     stability[i][0], stability[i][1], str(stability[i][2]),
                     None if undamped[i] is None else undamped[i]["switches"]])
    fe_reference = f"complete N = {plan.full_modes[-1]}, same integrator"
    for key in dynamic_keys:
        values = np.array([run[key] for run in fe_runs])
        analysis = analyse_sequence(fe_h, values, same_integrator[key], fe_reference)
        dynamic_analysis[("fem", key)] = (values, analysis)
        level_rows += _level_rows(QOI_LABELS[key][0], plan.fem_elements, fe_h, values, analysis)
        summary_rows.append(_summary_row("FEM (mesh rule)", key, values, analysis))
    fe_rms = np.array([rms_difference(run["forces"], same_integrator["forces"])
                       for run in fe_runs])
    rms_rows, fe_rms_fit = _rms_rows(plan.fem_elements, fe_h, fe_rms, fe_reference)
    level_rows += rms_rows
    summary_rows.append(["FEM (mesh rule)", "RMS tyre-force difference", "N", fe_reference,
                         float(fe_rms[-1]), float(fe_rms[-1]), fe_rms_fit] + [None] * 8)
    tables.append(Table(
        "spatial_dynamic_fem_levels",
        f"FE road: dynamic QoIs (event-implicit, rho_inf = {FE_SPECTRAL_RADIUS:g}, "
        f"dt = {scenario.run.time_step:g} s, t <= {DYNAMIC_DURATION:g} s), and the stability "
        "of the coupled system (worst contact state, galerkin.stability)",
        ["elements", "h, m", "contact loss left, s", "contact loss right, s",
         "first separation, s", "switches", "same switch sequence as Galerkin",
         "peak F left, N", "peak abs(a_body), m/s^2",
         f"RMS dF vs complete N = {plan.full_modes[-1]} (same integrator), N",
         f"RMS dF vs complete N = {plan.full_modes[-1]} (exact propagation), N",
         "max Re(lambda), 1/s", "frequency of that mode, rad/s", "its contact state",
         "switches with rho_inf = 1"], rows,
        note="Positive max Re(lambda): the FE coupled system has a growing mode (MODEL_NOTES "
             "2.7: the tyre damper reads the patch-centre velocity but loads the patch). "
             "'-' in the last column: not run in the quick study."))
    tables.append(Table("spatial_dynamic_fem", "FE road: convergence of the dynamic QoIs "
                        "(h = largest element, m) against the complete sine basis integrated "
                        "the same way", LEVEL_COLUMNS, level_rows,
                        note="The FE road and the complete basis discretise the same beam; "
                             "with the same time integrator their difference is the FE "
                             "road's spatial error plus the complete basis's truncation."))
    offsets = {key: same_integrator[key] - finest_full[key] for key in SWITCH_QOIS}
    fe_vs_same = max(abs(fe_runs[-1][key] - same_integrator[key]) for key in SWITCH_QOIS)
    fe_vs_exact = max(abs(fe_runs[-1][key] - finest_full[key]) for key in SWITCH_QOIS)
    comparison_rows = []
    for key in SWITCH_QOIS:
        comparison_rows.append([QOI_LABELS[key][0], finest_full[key], same_integrator[key],
                                offsets[key]] + [run[key] for run in fe_runs[-2:]]
                               + [fe_runs[-1][key] - same_integrator[key],
                                  fe_runs[-1][key] - finest_full[key]])
    tables.append(Table(
        "spatial_fem_vs_galerkin",
        f"Switch QoIs, s: complete basis N = {plan.full_modes[-1]} with exact propagation and "
        f"with the FE road's integrator, against the two finest FE meshes",
        ["quantity", "complete, event (exact)", "complete, event-implicit",
         "time-integration offset", f"FEM {plan.fem_elements[-2]}",
         f"FEM {plan.fem_elements[-1]}", "FEM finest - complete (same integrator)",
         "FEM finest - complete (exact)"], comparison_rows,
        note="The generalized-alpha step (dt = 1e-4 s) does not resolve the road modes above "
             "~1e4 rad/s; their treatment moves the switch instants by the offset shown, "
             "for the Galerkin and the FE road alike."))
    mismatched = sum(run["sequence"] != reference_sequence for run in fe_runs[-2:])
    checks += [
        Check("FE road, two finest meshes: switch sequences differing from the Galerkin's",
              mismatched, 0, 0, note=f"with rho_inf = {FE_SPECTRAL_RADIUS:g} the FE run has "
              "the same four switches (wheel, direction) as the Galerkin runs"),
        Check(f"FE road ({plan.fem_elements[-1]} elements) vs complete basis with the same "
              "integrator: max |diff| of switch QoIs", fe_vs_same, 0.0, SWITCH_AGREEMENT_BAND,
              "s", note="isolates the spatial part of the FE-Galerkin difference; band half "
              "an output step; measured 1.7e-5 s (quick: 128 elements vs N = 80) and "
              "1.1e-6 s (full: 256 vs N = 320)"),
        Check(f"FE road ({plan.fem_elements[-1]} elements) vs complete basis with exact "
              "propagation: max |diff| of switch QoIs", fe_vs_exact, 0.0, 2.5e-4, "s",
              note="dominated by the time-integration offset of generalized-alpha at "
              "dt = 1e-4 s (measured 1.26e-4 s quick, 1.21e-4 s full); band 2.5 output "
              "steps"),
    ]
    peak_values = [run[peak_key] for family in runs.values() for run in family] \
        + [run[peak_key] for run in fe_runs]
    checks.append(Check(
        f"peak tyre force of the {('left', 'right')[peak_wheel]} wheel = F0 + c_L r'(bump "
        "start), max relative deviation over all levels",
        float(max(abs(v / peak_exact - 1.0) for v in peak_values)), 0.0, 1e-9,
        note="attained just after its bump starts, from the static state: discretisation "
             "independent"))
    data["dynamic_fem"] = {
        "elements": list(plan.fem_elements), "h_m": fe_h.tolist(),
        **{key: [run[key] for run in fe_runs] for key in dynamic_keys + ("switches",)},
        "stability": [list(s) for s in stability],
        "undamped_switches": [None if u is None else u["switches"] for u in undamped],
        "same_integrator": {key: same_integrator[key] for key in SWITCH_QOIS},
        "time_integration_offset_s": offsets}

    tables.append(Table("spatial_summary", "Convergence summary of every QoI",
                        SUMMARY_COLUMNS, summary_rows,
                        note="Orders in h (1/N for the sine bases, largest element for the "
                             "FE road). Celik's ratio is ~1 by construction for a constant "
                             "refinement ratio; compare the two triplet orders instead."))

    # ---- figures ----------------------------------------------------------------------------
    figure_n = np.arange(low, 2 * high + 1)
    figure_tail = np.abs(tails[0, figure_n])

    def draw_static(figure):
        left, right = figure.subplots(1, 2)
        left.loglog(figure_n, figure_tail, color="0.75", lw=0.6,
                    label="|error| for every N (exact series)")
        left.loglog(dense_n, envelope, "b-", lw=1.2, label="error envelope")
        left.loglog(full_n, bounds[0, full_n], "g--", lw=1, label="tail bound sum |t_n|")
        negative = signed_error[:, 0] < 0
        left.loglog(full_n[~negative], np.abs(signed_error[~negative, 0]), "ko",
                    label="solver, error > 0")
        left.loglog(full_n[negative], np.abs(signed_error[negative, 0]), "ko", mfc="none",
                    label="solver, error < 0")
        for order, style in ((3, "r:"), (4, "g:"), (5, "b:")):
            _reference_slope(left, [full_n[0], full_n[-1]], full_n[0],
                             abs(signed_error[0, 0]), -order, f"N^-{order}", style)
        left.set_xlabel("N (complete basis; odd basis N/2)")
        left.set_ylabel("|w_N(y_D) - w(y_D)|, m")
        left.set_title("Galerkin static deflection")
        left.legend(fontsize=7)
        for j, marker in enumerate(("o-", "s--")):
            right.loglog(fem_h, np.abs(fem_w[:, j] - exact_static[j]), marker,
                         label=("left", "right")[j] + " wheel")
        _reference_slope(right, fem_h, fem_h[0], abs(fem_w[0, 0] - exact_static[0]), 4,
                         "h^4")
        right.set_xlabel("largest element h, m")
        right.set_ylabel("|error|, m")
        right.set_title("FE static deflection")
        right.legend(fontsize=7)
        figure.tight_layout()

    def draw_eigen(figure):
        axis = figure.subplots()
        for mode in range(EIGEN_MODES):
            axis.loglog(fem_h, np.maximum(np.abs(relative[:, mode]), 1e-16), "o-",
                        label=f"n = {mode + 1}")
        axis.axhline(eigen_floor, color="0.5", ls="--", lw=1,
                     label=f"{EIGEN_FLOOR_FACTOR:g} x eigen-solver floor")
        _reference_slope(axis, fem_h, fem_h[0], abs(relative[0, EIGEN_MODES - 1]), 4, "h^4")
        axis.set_xlabel("largest element h, m")
        axis.set_ylabel("relative frequency error")
        axis.legend(fontsize=7, ncol=2)
        figure.tight_layout()

    def draw_dynamic(figure):
        axes = figure.subplots(1, 3)
        styles = {"contact_loss_left": "o-", "contact_loss_right": "s-",
                  "first_separation": "^-"}
        for axis, family in zip(axes[:2], ("odd", "full")):
            modes = np.array(families[family][1], dtype=float)
            for key in SWITCH_QOIS:
                values = np.array([run[key] for run in runs[family]])
                difference = np.abs(values[:-1] - values[-1])
                axis.loglog(modes[:-1], np.maximum(difference, 1e-16), styles[key],
                            label=QOI_LABELS[key][0])
            rms = dynamic_analysis[(family, "rms_force")][0][:-1]
            twin = axis.twinx()
            twin.loglog(modes[:-1], rms, "k--", label="RMS tyre-force difference (right axis)")
            twin.set_ylabel("RMS dF, N")
            _reference_slope(axis, modes[:-1], modes[0],
                             abs(runs[family][0]["first_separation"]
                                 - runs[family][-1]["first_separation"]), -2, "N^-2")
            axis.axhline(SWITCH_AGREEMENT_BAND, color="0.6", lw=0.8)
            axis.set_xlabel("N")
            axis.set_ylabel("|QoI - finest|, s")
            axis.set_title(families[family][0] + f", vs N = {int(modes[-1])}", fontsize=9)
            axis.legend(fontsize=6, loc="lower left")
            twin.legend(fontsize=6, loc="upper right")
        axis = axes[2]
        for key in SWITCH_QOIS:
            values = np.array([run[key] for run in fe_runs])
            axis.loglog(fe_h, np.maximum(np.abs(values - same_integrator[key]), 1e-16),
                        styles[key], label=QOI_LABELS[key][0] + " (same integrator)")
            axis.loglog(fe_h, np.maximum(np.abs(values - finest_full[key]), 1e-16),
                        styles[key][0] + ":", color="0.4")
        axis.axhline(SWITCH_AGREEMENT_BAND, color="0.6", lw=0.8)
        axis.set_xlabel("largest element h, m")
        axis.set_ylabel("|FE - complete basis|, s")
        axis.set_title("FE road vs complete basis\n(solid: same integrator, dotted: exact)",
                       fontsize=9)
        axis.legend(fontsize=6)
        figure.tight_layout()

    figures += [
        Figure("spatial_static.png", "Static deflection error under the wheels: Galerkin "
               "(left; complete basis N, the odd basis with N/2 modes is identical) with the "
               "exact-series error for every N, its envelope and the tail bound; FE road "
               "(right) on the self-similar family.", draw_static, (11.0, 4.5)),
        Figure("spatial_eigen.png", "Relative error of the lowest FE road frequencies "
               "(self-similar family) with the h^4 slope and the eigen-solver floor.",
               draw_eigen, (6.5, 4.5)),
        Figure("spatial_dynamic.png", "Dynamic switch QoIs: distance to the finest level of "
               "the odd (left) and complete (middle) sine bases with the RMS tyre-force "
               "difference; FE road against the complete basis (right). Grey line: "
               f"{SWITCH_AGREEMENT_BAND:g} s.", draw_dynamic, (14.0, 4.5)),
    ]

    text = _text(plan, quick, scenario, exact_static, signed_error, static_analysis,
                 envelope_fit, bound_fit, level_fit, patch_resolution, fem_static_analysis,
                 eigen_fits, runs, families, spread, basis_defect, offsets, stability, undamped,
                 fe_vs_same, fe_vs_exact, body, fe_rms, fe_rms_fit)
    return StudyResult("spatial", "Spatial convergence: sine bases and FE road", text, tables,
                       figures, checks, data)


def _text(plan, quick, scenario, exact_static, signed_error, static_analysis, envelope_fit,
          bound_fit, level_fit, patch_resolution, fem_static_analysis, eigen_fits, runs,
          families, spread, basis_defect, offsets, stability, undamped, fe_vs_same,
          fe_vs_exact, body, fe_rms, fe_rms_fit):
    """The study's Markdown text, with every number taken from the computation."""
    low, high = plan.envelope_range
    sign_changes = int(np.count_nonzero(np.diff(np.sign(signed_error[:, 0]))))
    gci_static = static_analysis[0]["gci"]
    gci_static_previous = static_analysis[0]["gci_previous"]
    static_covered = static_analysis[0]["covered"]
    static_range = ("in an asymptotic range"
                    if abs(gci_static.order - gci_static_previous.order)
                    <= ASYMPTOTIC_ORDER_SPREAD * gci_static.order
                    else "not in an asymptotic range")
    odd, full = runs["odd"], runs["full"]
    beam, vehicle = scenario.road_beam, scenario.vehicle
    patch_pressure_ratio = (static_tyre_force(scenario) / (beam.width * vehicle.wheel_width)
                            / (beam.mass_per_area * scenario.run.gravity))
    basis_rms = rms_difference(odd[-1]["forces"], full[-1]["forces"])

    def qoi_list(family_runs, key):
        return ", ".join(f"{run[key]:.7f}" for run in family_runs)

    unstable = [e for e, s in zip(plan.fem_elements, stability) if s[0] > 0]
    growth = [s[0] for s in stability if not math.isnan(s[0])]
    if unstable:
        stability_text = (
            "Stability (the check that `simulate` runs; worst contact state): the coupled "
            "system has a growing mode on the " + ", ".join(str(e) for e in unstable)
            + "-element mesh" + ("es" if len(unstable) > 1 else "")
            + f" (max Re(lambda) up to {max(growth):.1f} 1/s) - the patch-centre reading of "
            "MODEL_NOTES 2.7. It is integrated here anyway (`allow_unstable=True`): at "
            "dt = 1e-4 s the integrator's numerical damping (rho_inf < 1) suppresses the "
            "growing mode.")
    else:
        stability_text = ("Stability (the check that `simulate` runs): every mesh used is "
                          "stable in every contact state.")
    undamped_text = ""
    if plan.undamped_fe:
        undamped_text = (
            " Without numerical damping (rho_inf = 1) the meshes give "
            + ", ".join(f"{u['switches']}" for u in undamped)
            + " switches instead of four, stable meshes as well as unstable ones: the "
            "trapezoidal limit leaves the unresolved FE modes undamped, the tyre damper sees "
            "them through the beam's point velocity, and the wheels chatter around each "
            "separation. Numerical damping is therefore part of the FE reference's definition.")
    return f"""
Refinement of the three road discretisations on the paper's example: the paper's odd sine
basis, the complete sine basis and the cubic-Hermite FE road. Orders are in the level size
h (h = 1/N for the sine bases, the largest element length for the FE road). Every error is
against an exact value where one exists (static deflection: the exact sine series summed to
{EXACT_TERMS:.0e} terms in this module; frequencies: the closed form), else against the
Richardson extrapolate when two overlapping level triplets give the same apparent order
within {ASYMPTOTIC_ORDER_SPREAD:.0%}, else against the finest level; the tables say which.
The GCI (Celik et al. 2008) is reported for the three finest levels of every QoI.
{"This is the quick version (fewer levels)." if quick else ""}

**Static deflection, sine bases.** The static loads (gravity, and the two wheel loads
(M_b + M_c) g / 2 = {static_tyre_force(scenario):.1f} N at y = L/2 -+ b) are symmetric about
L/2, so every even sine mode gets zero load: the paper's odd basis with N/2 modes gives the
complete basis's N-mode static solution to round-off, and it converges to the exact static
deflection {exact_static[0]:.10e} m as well. The error is the series tail. For odd n the
term is t_n = -(4 / (n pi H_n)) [rho g h_B sin(n theta) + (F / (b_B b_L)) sin(n eps)
(1 - cos 2n theta)] (even n: 0), with H_n ~ n^4, eps = pi b_L / (2L), theta = pi y_D / L and
F / (b_B b_L) = {patch_pressure_ratio:.1f} rho g h_B. So |t_n| ~ n^-5 and the triangle
inequality bounds the tail by sum |t_n| ~ N^-4 (the estimate in the issue; fitted
{bound_fit:.2f} over N = {low}..{high}). But sin(n eps) changes sign with period
2 pi / eps = {2.0 * patch_resolution * math.pi:.0f} in n, so the signed tail cancels:
asymptotically (N eps >> 1) it is ~ cos(N eps) N^-5 / eps,
and the error oscillates in sign (sign changes between levels: {sign_changes}) and decays
faster than N^-4. For N < 1/eps = {patch_resolution:.0f} the patch is not resolved,
sin(n eps) ~ n eps, and the tail behaves like that of a point load, ~ N^-3. Measured: the
error envelope (running maximum over all N) falls with order {envelope_fit:.2f} over
N = {low}..{high} (theory: between 4 and 5); a fit through the solver's levels alone gives
{level_fit:.2f}, and the pairwise orders scatter widely because single levels fall near zero
crossings. GCI of the three finest levels: apparent order {gci_static.order:.2f}
(next triplet {gci_static_previous.order:.2f}), so the levels are {static_range} in Celik's
sense, and the GCI band {"covers" if static_covered else "does not cover"} the exact error
of the finest level ({abs(signed_error[-1, 0]) / abs(exact_static[0]):.1e} relative against
GCI_fine = {gci_static.gci_fine:.1e}).

**Static deflection, FE road.** On the self-similar family the nodal deflection under each
wheel converges at the cubic-Hermite rate: fitted orders
{fem_static_analysis[0]['fitted']:.3f} (left) and {fem_static_analysis[1]['fitted']:.3f}
(right); the coarsest mesh is slightly pre-asymptotic.

**Natural frequencies.** The sine modes are the beam's exact modes, so the Galerkin road has
no eigenvalue error at all; the paper's odd basis simply lacks every antisymmetric mode
(n = 2, 4, ...). The FE frequencies converge from above at O(h^4): fitted orders
{", ".join(f"n = {k}: {v:.3f}" for k, v in sorted(eigen_fits.items()))} (levels above the
eigen-solver floor; mode 1 is 99.93 % foundation and at the floor immediately).

**Dynamic QoIs, sine bases (exact propagation, t <= {DYNAMIC_DURATION:g} s).** The convergence
in N is *not* monotone for the QoIs decided by the verifying value at one instant: the
contact-loss times, the first separation and the peak tyre force of the left wheel (attained
just after its bump starts, so it is Qbar at one instant). Complete basis, N =
{", ".join(str(n) for n in families['full'][1])}: first separation
{qoi_list(full, 'first_separation')} s; right contact loss
{qoi_list(full, 'contact_loss_right')} s. Odd basis, N =
{", ".join(str(n) for n in families['odd'][1])}: first separation
{qoi_list(odd, 'first_separation')} s.
The reason: the tyre damper reads the beam's velocity at the patch centre, and each step of
the damper force at a bump edge (c_L times the slope-rate jump, ~1e5 N) excites every road
mode; the truncated modes leave an error in Qbar that is a sum of lightly damped
oscillations with mode-dependent phases, so its value at one instant is pseudo-random in N
while its envelope falls. The RMS tyre-force difference to the finest level (a whole-history
measure) falls steadily. The switch QoIs of the two finest levels agree within
{spread['full']:.2e} s (complete) and {spread['odd']:.2e} s (odd). The body acceleration
peak, a smooth response of the sprung mass, converges fast (relative change
{abs(body[-1] - body[-2]) / body[-1]:.1e} between the finest levels). GCI values are
reported, but for the switch QoIs their apparent orders are not asymptotic and they should
not be read as error bars.

**Cost of the paper's basis.** The odd basis forces equal deflection under both wheels.
At the finest levels it moves the switch QoIs by up to {basis_defect:.2e} s against the
complete basis, {basis_defect / spread['full']:.0f} times the complete basis's own spread,
and its tyre-force history stays {basis_rms:.0f} N RMS away from the complete basis's finest
(the difference levels off at every N instead of falling): a model error of the paper, not
a discretisation error.

**FE road, dynamics.** With the generalized-alpha integrator at dt = 1e-4 s and
rho_inf = {FE_SPECTRAL_RADIUS:g} the finest meshes give the Galerkin's four switches; their
switch QoIs differ from the complete basis integrated *with the same integrator* by
{fe_vs_same:.2e} s, but from the exact propagation by {fe_vs_exact:.2e} s. The difference is
a time-integration error, not a spatial one: the same integrator on the complete basis
N = {plan.full_modes[-1]} moves the first separation by
{offsets['first_separation']:+.2e} s against exact propagation. Road modes above ~1/dt
(~1e4 rad/s; the FE road has spurious ones up to ~1e6 rad/s) are not resolved by the step,
and their numerically damped response reaches the contact law through the damper's point
velocity; the implicit integrator's second order holds only once dt resolves them, so on a
road model with such modes the FE reference needs a time-step study of its own.
Against that same-integrator reference the FE road converges: RMS tyre-force difference
{", ".join(f"{r:.3g}" for r in fe_rms)} N on {", ".join(str(e) for e in plan.fem_elements)}
elements (fitted order {fe_rms_fit:.2f} in h), while its switch QoIs again move
non-monotonically. {stability_text}{undamped_text}
""".strip()
