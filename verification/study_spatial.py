"""Spatial convergence of the road discretisations on the paper's example.

Three discretisations of the road beam are refined on the paper's example
(:func:`galerkin.scenario.paper_scenario`):

* the paper's odd sine basis ``sin((2l-1) pi y / L)``, ``l = 1..N``;
* the complete sine basis ``sin(n pi y / L)``, ``n = 1..N``;
* the cubic-Hermite finite-element road (:mod:`fem_reference`).

Quantities of interest (QoIs) and their references
--------------------------------------------------
Static deflection under each wheel
    Exact: the complete sine series of the static beam problem
    (:func:`verification.references.exact_static_terms`), summed to
    :data:`~verification.references.EXACT_TERMS` terms, independently of the
    solver. The static tyre force is ``(M_b + M_c) g / 2`` per wheel (Eq. 52;
    vertical equilibrium and symmetry), so the static road problem is known in
    closed form.
Beam natural frequencies
    Exact: ``omega_n^2 = (k_S + (EI/b_B)(n pi/L)^4) / (rho h_B)``
    (:func:`verification.references.beam_frequencies`). FE values from a sparse
    shift-invert generalised eigen-solve of the road's own ``M, K``.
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

Structure
---------
``measure_*`` functions compute (one record per part of the study);
``*_section`` functions turn a record into a :class:`~verification.study.Section`
(paragraph, checks, tables, figures, data); :func:`spatial_study` runs the
measurements and merges the sections in report order. Every dynamic run is a
:class:`~verification.runs.Run` simulated once by the study's
:class:`~verification.runs.Runner` (:meth:`StudyInputs.dynamic_run`), which
keeps only its :class:`DynamicOutcome`.
"""

from __future__ import annotations

import math
import time
import warnings
from dataclasses import dataclass

import numpy as np
import scipy.linalg as la

from fem_reference.mesh import interval_element_counts, mandatory_nodes, patch_points, subdivide
from fem_reference.road_model_fem import fem_road, fem_road_on_nodes
from galerkin.road_models.sine import galerkin_road
from galerkin.scenario import paper_scenario
from galerkin.stability import UnstableDiscretisationWarning
from galerkin.static import static_state
from galerkin.system import CoupledSystem
from galerkin.threads import single_threaded_blas

from .convergence import fitted_order, grid_convergence_index, observed_order_pairwise
from .runs import Run, Runner
from .references import (EXACT_TERMS, beam_frequencies, exact_first_bump_peak_force,
                         exact_static_terms, fem_frequencies, static_tyre_force)
from .study import Check, Figure, Section, Table, merge_sections

TITLE = "Spatial convergence: sine bases and FE road"

DYNAMIC_DURATION = 1.5
"""End of the dynamic runs, s (the excitation ends at 1.13 s)."""

EIGEN_MODES = 6
"""Lowest FE road frequencies examined."""

GALERKIN_EIGEN_MODES = 10
"""Modes of the complete sine basis whose frequencies are compared (the odd
basis is run with half as many)."""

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
DYNAMIC_QOIS = ("contact_loss_left", "contact_loss_right", "first_separation",
                "peak_force_left", "peak_body_acceleration")
"""Dynamic QoIs with a convergence analysis."""
STATIC_QOIS = ("static_left", "static_right")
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


# --- series arithmetic ----------------------------------------------------------------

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


# --- discretisations ----------------------------------------------------------------

def self_similar_nodes(scenario, factor):
    """Nodes of the :data:`FE_BASE_ELEMENTS`-element rule mesh, interval counts times ``factor``."""
    breaks = mandatory_nodes(scenario.road_beam.length, patch_points(scenario))
    counts = interval_element_counts(breaks, FE_BASE_ELEMENTS)
    return subdivide(breaks, counts * factor)


@dataclass(frozen=True)
class DynamicOutcome:
    """What the study keeps of one dynamic run (:func:`dynamic_outcome`).

    Attributes
    ----------
    contact_loss_left, contact_loss_right : float
        Contact-loss time per wheel, s.
    first_separation : float
        First separation instant, s.
    peak_force_left, peak_force_right : float
        Largest tyre force per wheel, N.
    peak_body_acceleration : float
        Largest ``|body vertical acceleration|``, m/s^2.
    peak_body_acceleration_time : float
        When it is attained, s.
    switches : int
        Number of contact switches.
    sequence : list of (int, bool)
        ``(wheel, contact)`` of each switch.
    switch_times : ndarray
        The switch instants, s.
    forces : ndarray, shape (K, 2)
        Tyre forces at the output instants, N.
    settings : dict
        The integrator's record (``SimulationResult.integrator``).
    stability : dict
        The stability check that :func:`galerkin.simulate` ran (``settings["stability_check"]``).
    """

    contact_loss_left: float
    contact_loss_right: float
    first_separation: float
    peak_force_left: float
    peak_force_right: float
    peak_body_acceleration: float
    peak_body_acceleration_time: float
    switches: int
    sequence: list
    switch_times: np.ndarray
    forces: np.ndarray
    settings: dict
    stability: dict

    def qoi(self, key):
        """The quantity named ``key`` (one of :data:`DYNAMIC_QOIS`, ``"peak_force_right"``,
        ``"switches"``), in its unit (:data:`QOI_LABELS`)."""
        return getattr(self, key)


def dynamic_outcome(result):
    """The :class:`DynamicOutcome` of a :class:`~galerkin.result.SimulationResult`."""
    forces = result.tyre_forces
    body = np.abs(result.body_acceleration)
    loss = result.contact_loss_time
    return DynamicOutcome(
        contact_loss_left=loss["left"],
        contact_loss_right=loss["right"],
        first_separation=result.first_separation_time,
        peak_force_left=float(forces[:, 0].max()),
        peak_force_right=float(forces[:, 1].max()),
        peak_body_acceleration=float(body.max()),
        peak_body_acceleration_time=float(result.times[int(np.argmax(body))]),
        switches=len(result.switches),
        sequence=[(s.wheel, s.contact) for s in result.switches],
        switch_times=np.array([s.time for s in result.switches]),
        forces=forces,
        settings=result.integrator,
        stability=result.integrator["stability_check"],
    )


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


# --- inputs and the static measurements ---------------------------------------------------

@dataclass(frozen=True)
class StudyInputs:
    """What every part of the study shares.

    Attributes
    ----------
    plan : Plan
    quick : bool
    scenario : Scenario
        The paper's example (5 s).
    window : Scenario
        The same, shortened to :data:`DYNAMIC_DURATION` for the dynamic runs.
    runner : verification.runs.Runner
        Simulates each dynamic run once and keeps its :class:`DynamicOutcome`.
    """

    plan: Plan
    quick: bool
    scenario: object
    window: object
    runner: Runner

    def dynamic_run(self, scenario, road="galerkin", **options):
        """The :class:`DynamicOutcome` of ``simulate(scenario, road=road, **options)``.

        The run is a :class:`~verification.runs.Run` with ``allow_unstable=True``:
        unstable discretisations (the FE road on some meshes, docs/model.md §2.7)
        are integrated anyway - the study reports what they do, and the stability
        check that :func:`~galerkin.simulate` runs is kept in the outcome.
        """
        run = Run.of(scenario, road, allow_unstable=True, **options)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", UnstableDiscretisationWarning)
            return self.runner(run)


@dataclass(frozen=True)
class ExactStatic:
    """The exact static sine series under both wheels, as tail sums.

    Attributes
    ----------
    tails : ndarray, shape (2, EXACT_TERMS + 1)
        ``tails[j, N]``: the series' tail beyond ``N`` terms (the error of the
        ``N``-term partial sum), m; ``tails[:, 0]`` is the exact deflection.
    bounds : ndarray, shape (2, EXACT_TERMS + 1)
        ``sum_{n > N} |t_n|``: the triangle-inequality bound of the tail, m.
    """

    tails: np.ndarray
    bounds: np.ndarray

    @property
    def deflection(self):
        """The exact static deflection under each wheel, m (down negative)."""
        return self.tails[:, 0]


def exact_static_series(scenario):
    """:class:`ExactStatic` of ``scenario`` from the exact series' terms."""
    terms = exact_static_terms(scenario)
    return ExactStatic(tails=tail_sums(terms), bounds=tail_sums(np.abs(terms)))


def static_road_deflection(scenario, road):
    """Static road deflection under the wheels (m) on road model ``road``."""
    return static_state(CoupledSystem(scenario, road)).road_deflections


@dataclass(frozen=True)
class GalerkinStatic:
    """Static deflections of the two sine bases and their error analysis.

    Attributes
    ----------
    full_modes, odd_modes : ndarray of int
        ``N`` of the complete basis and ``N / 2`` of the odd basis.
    full_deflection, odd_deflection : ndarray, shape (levels, 2)
        Under each wheel, m.
    signed_error : ndarray, shape (levels, 2)
        Complete basis minus exact, m.
    analyses : list of dict
        :func:`analyse_sequence` per wheel, against the exact value.
    envelope_range : tuple of int
        :attr:`Plan.envelope_range`.
    dense_modes : ndarray of int
        ``N`` at which the exact series' error envelope is fitted.
    envelope : ndarray
        The envelope there, m.
    envelope_order, bound_order, level_order : float
        Fitted orders of the envelope, of the tail bound and of the solver's
        own levels, over :attr:`Plan.envelope_range`.
    summary_rows : list
        Rows of the summary table.
    """

    full_modes: np.ndarray
    odd_modes: np.ndarray
    full_deflection: np.ndarray
    odd_deflection: np.ndarray
    signed_error: np.ndarray
    analyses: list
    envelope_range: tuple
    dense_modes: np.ndarray
    envelope: np.ndarray
    envelope_order: float
    bound_order: float
    level_order: float
    summary_rows: list


def measure_galerkin_static(inputs, exact):
    """Static states of both sine bases against the exact series: :class:`GalerkinStatic`."""
    scenario, plan = inputs.scenario, inputs.plan
    full_modes = np.array(plan.static_modes)
    odd_modes = full_modes // 2
    full_deflection = np.array([static_road_deflection(
        scenario, galerkin_road(scenario, int(n), "full")) for n in full_modes])
    odd_deflection = np.array([static_road_deflection(
        scenario, galerkin_road(scenario, int(n), "odd")) for n in odd_modes])
    signed_error = full_deflection - exact.deflection[None, :]
    h_static = 1.0 / full_modes
    analyses = [analyse_sequence(h_static, full_deflection[:, j], exact.deflection[j])
                for j in range(2)]
    low, high = plan.envelope_range
    dense_modes = _log_levels(low, high)
    envelope = _envelope(exact.tails[0], low, high)[dense_modes - low]
    in_range = (full_modes >= low) & (full_modes <= high)
    return GalerkinStatic(
        full_modes=full_modes, odd_modes=odd_modes, full_deflection=full_deflection,
        odd_deflection=odd_deflection, signed_error=signed_error, analyses=analyses,
        envelope_range=(low, high), dense_modes=dense_modes, envelope=envelope,
        envelope_order=fitted_order(1.0 / dense_modes, envelope).order,
        bound_order=fitted_order(1.0 / dense_modes, exact.bounds[0, dense_modes]).order,
        level_order=fitted_order(h_static[in_range],
                                 np.abs(signed_error[in_range, 0])).order,
        summary_rows=[_summary_row("Galerkin (complete; odd = N/2)", key,
                                   full_deflection[:, j], analyses[j])
                      for j, key in enumerate(STATIC_QOIS)])


@dataclass(frozen=True)
class FeFamily:
    """The self-similar FE family: static deflections and lowest frequencies.

    Attributes
    ----------
    elements : list of int
    h : ndarray
        Largest element length per level, m.
    deflection : ndarray, shape (levels, 2)
        Static road deflection under each wheel (nodal value), m.
    frequencies : ndarray, shape (levels, EIGEN_MODES)
        Lowest road frequencies, rad/s.
    analyses : list of dict
        :func:`analyse_sequence` of the static deflection per wheel.
    summary_rows : list
    """

    elements: list
    h: np.ndarray
    deflection: np.ndarray
    frequencies: np.ndarray
    analyses: list
    summary_rows: list


def measure_fe_family(inputs, exact):
    """Static states and frequencies of the self-similar FE family: :class:`FeFamily`."""
    scenario = inputs.scenario
    h, deflection, elements, frequencies = [], [], [], []
    for factor in inputs.plan.fem_factors:
        nodes = self_similar_nodes(scenario, factor)
        road = fem_road_on_nodes(scenario, nodes)
        deflection.append(static_road_deflection(scenario, road))
        h.append(float(np.diff(nodes).max()))
        elements.append(int(nodes.size - 1))
        frequencies.append(fem_frequencies(road, EIGEN_MODES))
    h, deflection = np.array(h), np.array(deflection)
    analyses = [analyse_sequence(h, deflection[:, j], exact.deflection[j]) for j in range(2)]
    return FeFamily(elements=elements, h=h, deflection=deflection,
                    frequencies=np.array(frequencies), analyses=analyses,
                    summary_rows=[_summary_row("FEM (self-similar)", key, deflection[:, j],
                                               analyses[j])
                                  for j, key in enumerate(STATIC_QOIS)])


# --- introduction and statics -------------------------------------------------------------

def introduction_section(inputs):
    """What is refined, and against which references (text and the ``quick`` flag)."""
    text = f"""
Refinement of the three road discretisations on the paper's example: the paper's odd sine
basis, the complete sine basis and the cubic-Hermite FE road. Orders are in the level size
h (h = 1/N for the sine bases, the largest element length for the FE road). Every error is
against an exact value where one exists (static deflection: the exact sine series summed to
{EXACT_TERMS:.0e} terms in `verification/references.py`; frequencies: the closed form), else
against the Richardson extrapolate when two overlapping level triplets give the same apparent
order within {ASYMPTOTIC_ORDER_SPREAD:.0%}, else against the finest level; the tables say
which. The GCI (Celik et al. 2008) is reported for the three finest levels of every QoI.
{"This is the quick version (fewer levels)." if inputs.quick else ""}
""".strip()
    return Section(text=text, data={"quick": inputs.quick})


def galerkin_static_section(inputs, exact, static):
    """Static deflection of the sine bases against the exact series."""
    low, high = inputs.plan.envelope_range
    exact_static, full_modes = exact.deflection, static.full_modes
    scale = np.max(np.abs(exact_static))
    partial = exact_static[None, :] - exact.tails[:, full_modes].T
    truncation_mismatch = float(np.max(np.abs(static.full_deflection - partial)) / scale)
    odd_vs_full = float(np.max(np.abs(static.odd_deflection - static.full_deflection)) / scale)
    symmetry = float(np.max(np.abs(static.full_deflection[:, 0]
                                   - static.full_deflection[:, 1])) / scale)
    bound_ratio = float(np.max(np.abs(static.signed_error) / exact.bounds[:, full_modes].T))
    rows = [[int(static.odd_modes[i]), int(n), float(static.full_deflection[i, 0]),
             float(static.full_deflection[i, 1]), float(static.signed_error[i, 0]),
             static.analyses[0]["orders"][i], float(exact.bounds[0, n]),
             float(abs(static.odd_deflection[i, 0] - static.full_deflection[i, 0]))]
            for i, n in enumerate(full_modes)]
    table = Table(
        "spatial_static_galerkin",
        "Static road deflection under the wheels, sine bases (exact: "
        f"{exact_static[0]:.12e} m under both wheels)",
        ["N odd basis", "N complete basis", "w(y_D1), m", "w(y_D2), m",
         "signed error, m", "pairwise order", "tail bound: sum over n > N of abs(t_n), m",
         "abs(odd(N/2) - full(N)), m"], rows,
        note=("The odd basis with N/2 modes and the complete basis with N modes give the same "
              "static solution: the static loads are symmetric about L/2, so every even sine "
              "mode has a zero load (the two wheels' contributions cancel). Order in N "
              "(h = 1/N). The signed error changes sign: the convergence oscillates."))
    checks = (
        Check("Galerkin static = exact series truncated at N, max relative difference",
              truncation_mismatch, 0.0, 1e-12,
              note="the solver's static state must be the partial sum of the exact series "
                   "(only round-off of a dense solve of size <= N + 4 allowed)"),
        Check("odd basis (N/2) = complete basis (N), static, max relative difference",
              odd_vs_full, 0.0, 1e-12,
              note="even modes carry no static load (symmetric loads): identical to round-off"),
        Check("Galerkin static left = right, max relative difference", symmetry, 0.0, 1e-12,
              note="symmetric static loads give symmetric deflections in either basis"),
        Check(f"Galerkin static error envelope order, N = {low}..{high}",
              static.envelope_order, 4.0, 5.0,
              note="theory (study text): between the tail bound's N^-4 and the asymptotic "
                   "N^-5 of the sign-oscillating tail"),
        Check(f"tail bound sum_(n>N)|t_n| order, N = {low}..{high}", static.bound_order,
              3.8, 4.2,
              note="|t_n| ~ n^-5 |sin(n eps)| sin^2: the bound falls like N^-4; band 0.2 "
                   "for the |sin| oscillation about its mean"),
        Check("Galerkin static |error| / tail bound, max over levels", bound_ratio, 0.0, 1.0,
              note="triangle inequality: the error can never exceed the bound"),
    )
    data = {"static_galerkin": {
        "exact_m": exact_static.tolist(), "full_modes": full_modes.tolist(),
        "full_m": static.full_deflection.tolist(), "odd_m": static.odd_deflection.tolist(),
        "envelope_fit_order": static.envelope_order, "bound_fit_order": static.bound_order,
        "level_fit_order": static.level_order,
        "truncation_mismatch_relative": truncation_mismatch}}
    return Section(text=_galerkin_static_text(inputs, exact_static, static), checks=checks,
                   tables=(table,), data=data)


def _galerkin_static_text(inputs, exact_static, static):
    """The paragraph on the sine bases' static error, every number from the computation."""
    scenario = inputs.scenario
    low, high = inputs.plan.envelope_range
    beam, vehicle = scenario.road_beam, scenario.vehicle
    signed_error = static.signed_error
    patch_resolution = 2.0 * beam.length / (np.pi * vehicle.wheel_width)  # 1/eps
    patch_pressure_ratio = (static_tyre_force(scenario) / (beam.width * vehicle.wheel_width)
                            / (beam.mass_per_area * scenario.run.gravity))
    sign_changes = int(np.count_nonzero(np.diff(np.sign(signed_error[:, 0]))))
    gci, gci_previous = static.analyses[0]["gci"], static.analyses[0]["gci_previous"]
    static_range = ("in an asymptotic range"
                    if abs(gci.order - gci_previous.order) <= ASYMPTOTIC_ORDER_SPREAD * gci.order
                    else "not in an asymptotic range")
    covers = "covers" if static.analyses[0]["covered"] else "does not cover"
    level_fit = static.level_order
    return f"""
**Static deflection, sine bases.** The static loads (gravity, and the two wheel loads
(M_b + M_c) g / 2 = {static_tyre_force(scenario):.1f} N at y = L/2 -+ b) are symmetric about
L/2, so every even sine mode gets zero load: the paper's odd basis with N/2 modes gives the
complete basis's N-mode static solution to round-off, and it converges to the exact static
deflection {exact_static[0]:.10e} m as well. The error is the series tail. For odd n the
term is t_n = -(4 / (n pi H_n)) [rho g h_B sin(n theta) + (F / (b_B b_L)) sin(n eps)
(1 - cos 2n theta)] (even n: 0), with H_n ~ n^4, eps = pi b_L / (2L), theta = pi y_D / L and
F / (b_B b_L) = {patch_pressure_ratio:.1f} rho g h_B. So |t_n| ~ n^-5 and the triangle
inequality bounds the tail by sum |t_n| ~ N^-4 (the estimate in the issue; fitted
{static.bound_order:.2f} over N = {low}..{high}). But sin(n eps) changes sign with period
2 pi / eps = {2.0 * patch_resolution * math.pi:.0f} in n, so the signed tail cancels:
asymptotically (N eps >> 1) it is ~ cos(N eps) N^-5 / eps,
and the error oscillates in sign (sign changes between levels: {sign_changes}) and decays
faster than N^-4. For N < 1/eps = {patch_resolution:.0f} the patch is not resolved,
sin(n eps) ~ n eps, and the tail behaves like that of a point load, ~ N^-3. Measured: the
error envelope (running maximum over all N) falls with order {static.envelope_order:.2f} over
N = {low}..{high} (theory: between 4 and 5); a fit through the solver's levels alone gives
{level_fit:.2f}, and the pairwise orders scatter widely because single levels fall near zero
crossings. GCI of the three finest levels: apparent order {gci.order:.2f}
(next triplet {gci_previous.order:.2f}), so the levels are {static_range} in Celik's
sense, and the GCI band {covers} the exact error
of the finest level ({abs(signed_error[-1, 0]) / abs(exact_static[0]):.1e} relative against
GCI_fine = {gci.gci_fine:.1e}).
""".strip()


def fe_static_section(exact, static, family):
    """Static deflection of the self-similar FE family against the exact series."""
    level_rows = []
    for j, key in enumerate(STATIC_QOIS):
        level_rows += _level_rows(QOI_LABELS[key][0], family.elements, family.h,
                                  family.deflection[:, j], family.analyses[j])
    table = Table(
        "spatial_static_fem", "Static road deflection under the wheels, FE road "
        f"(self-similar family from the {FE_BASE_ELEMENTS}-element rule mesh; h = largest "
        "element, m; level = elements)", LEVEL_COLUMNS, level_rows,
        note="Error against the exact sine series. Nodal value at the patch centre.")
    checks = tuple(
        Check(f"FEM static order, {wheel} wheel (fit over all levels)",
              family.analyses[j]["fitted"], 3.9, 4.1,
              note="cubic Hermite: O(h^4) nodal error with the foundation term; "
                   "pairwise orders measured 3.88 (16->32, pre-asymptotic) "
                   "to 4.0 (4.25 at 256 on the right wheel, where round-off "
                   "of ~3e-12 m starts to show); fits 3.95 (quick), 3.96-4.02 "
                   "(full)")
        for j, wheel in enumerate(("left", "right")))
    text = f"""
**Static deflection, FE road.** On the self-similar family the nodal deflection under each
wheel converges at the cubic-Hermite rate: fitted orders
{family.analyses[0]['fitted']:.3f} (left) and {family.analyses[1]['fitted']:.3f}
(right); the coarsest mesh is slightly pre-asymptotic.
""".strip()
    data = {"static_fem": {"elements": family.elements, "h_m": family.h.tolist(),
                           "w_m": family.deflection.tolist(),
                           "orders": [a["fitted"] for a in family.analyses]}}
    return Section(text=text, checks=checks, tables=(table,),
                   figures=(_static_figure(exact, static, family),), data=data)


def _static_figure(exact, static, family):
    """Figure: the static error of the sine bases (left) and of the FE road (right)."""
    low, high = static.envelope_range
    every_n = np.arange(low, 2 * high + 1)
    every_tail = np.abs(exact.tails[0, every_n])
    full_n, signed_error = static.full_modes, static.signed_error
    bound = exact.bounds[0, full_n]
    exact_static = exact.deflection.copy()

    def draw(figure):
        left, right = figure.subplots(1, 2)
        left.loglog(every_n, every_tail, color="0.75", lw=0.6,
                    label="|error| for every N (exact series)")
        left.loglog(static.dense_modes, static.envelope, "b-", lw=1.2, label="error envelope")
        left.loglog(full_n, bound, "g--", lw=1, label="tail bound sum |t_n|")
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
            right.loglog(family.h, np.abs(family.deflection[:, j] - exact_static[j]), marker,
                         label=("left", "right")[j] + " wheel")
        _reference_slope(right, family.h, family.h[0],
                         abs(family.deflection[0, 0] - exact_static[0]), 4, "h^4")
        right.set_xlabel("largest element h, m")
        right.set_ylabel("|error|, m")
        right.set_title("FE static deflection")
        right.legend(fontsize=7)
        figure.tight_layout()

    return Figure("spatial_static.png", "Static deflection error under the wheels: Galerkin "
                  "(left; complete basis N, the odd basis with N/2 modes is identical) with "
                  "the exact-series error for every N, its envelope and the tail bound; FE "
                  "road (right) on the self-similar family.", draw, (11.0, 4.5))


# --- natural frequencies --------------------------------------------------------------------

@dataclass(frozen=True)
class FeEigen:
    """FE road frequencies of the self-similar family against the exact ones.

    Attributes
    ----------
    exact : ndarray
        ``omega_n``, rad/s, ``n = 1..max(EIGEN_MODES, GALERKIN_EIGEN_MODES)``.
    relative : ndarray, shape (levels, EIGEN_MODES)
        ``omega_FE / omega - 1``.
    floor : float
        :data:`EIGEN_FLOOR_FACTOR` times the measured eigen-solver floor.
    orders : dict
        Mode number -> fitted order (modes with two usable levels).
    rows : list
        Rows of the level table.
    """

    exact: np.ndarray
    relative: np.ndarray
    floor: float
    orders: dict
    rows: list


def measure_fe_eigen(inputs, family):
    """The FE family's frequency errors and their orders: :class:`FeEigen`."""
    exact = beam_frequencies(inputs.scenario.road_beam,
                             np.arange(1, max(EIGEN_MODES, GALERKIN_EIGEN_MODES) + 1))
    relative = family.frequencies / exact[None, :EIGEN_MODES] - 1.0
    floor = EIGEN_FLOOR_FACTOR * float(np.max(np.abs(relative[1:, 0])))
    rows, orders = [], {}
    for mode in range(EIGEN_MODES):
        usable = np.abs(relative[:, mode]) > floor
        analysis = None
        if np.count_nonzero(usable) >= 2:
            analysis = analyse_sequence(family.h[usable], family.frequencies[usable, mode],
                                        exact[mode])
            orders[mode + 1] = analysis["fitted"]
        for i, elements in enumerate(family.elements):
            order = None
            if analysis is not None and usable[i]:
                order = analysis["orders"][int(np.flatnonzero(usable).tolist().index(i))]
            rows.append([mode + 1, elements, float(family.h[i]),
                         float(family.frequencies[i, mode]), float(exact[mode]),
                         float(relative[i, mode]), order if usable[i] else None,
                         "yes" if usable[i] else "round-off floor"])
    return FeEigen(exact=exact, relative=relative, floor=floor, orders=orders, rows=rows)


def fe_eigen_section(family, eigen):
    """FE road frequencies: O(h^4) from above (table, order checks, figure)."""
    table = Table(
        "spatial_eigen_fem", "FE road natural frequencies against the exact ones "
        "(self-similar family; rad/s)",
        ["mode n", "elements", "h, m", "omega FE", "omega exact", "relative error",
         "pairwise order", f"used in fit (abs error > {eigen.floor:.2g})"], eigen.rows,
        note="Mode 1 is 99.93 % foundation (the FE error only acts on the bending share), "
             "so its error reaches the eigen-solver floor at once.")
    relative = eigen.relative
    upper_bound_violations = int(np.count_nonzero(relative[np.abs(relative) > eigen.floor] < 0))
    checks = []
    for mode in range(2, EIGEN_MODES + 1):
        value = eigen.orders.get(mode)
        checks.append(Check(f"FEM eigenfrequency order, mode {mode}",
                            math.nan if value is None else value, 3.9, 4.1,
                            note="cubic Hermite: O(h^4) for eigenvalues; levels with a "
                                 f"relative error above {eigen.floor:.2g} (ten times the "
                                 "measured eigen-solver floor)"))
    checks.append(Check("FE frequencies below the exact ones (count, above the floor)",
                        upper_bound_violations, 0, 0,
                        note="Rayleigh-Ritz: conforming FE frequencies are upper bounds"))
    return Section(checks=tuple(checks), tables=(table,),
                   figures=(_eigen_figure(family, eigen),))


def _eigen_figure(family, eigen):
    """Figure: relative FE frequency errors with the h^4 slope and the floor."""
    def draw(figure):
        axis = figure.subplots()
        for mode in range(EIGEN_MODES):
            axis.loglog(family.h, np.maximum(np.abs(eigen.relative[:, mode]), 1e-16), "o-",
                        label=f"n = {mode + 1}")
        axis.axhline(eigen.floor, color="0.5", ls="--", lw=1,
                     label=f"{EIGEN_FLOOR_FACTOR:g} x eigen-solver floor")
        _reference_slope(axis, family.h, family.h[0],
                         abs(eigen.relative[0, EIGEN_MODES - 1]), 4, "h^4")
        axis.set_xlabel("largest element h, m")
        axis.set_ylabel("relative frequency error")
        axis.legend(fontsize=7, ncol=2)
        figure.tight_layout()

    return Figure("spatial_eigen.png", "Relative error of the lowest FE road frequencies "
                  "(self-similar family) with the h^4 slope and the eigen-solver floor.",
                  draw, (6.5, 4.5))


def galerkin_eigen_section(inputs, family, eigen):
    """Sine-basis frequencies (exact modes), and the paragraph on frequencies."""
    scenario, exact, count = inputs.scenario, eigen.exact, GALERKIN_EIGEN_MODES
    full_road = galerkin_road(scenario, count, "full")
    odd_road = galerkin_road(scenario, count // 2, "odd")
    omega_full = np.sqrt(la.eigh(full_road.stiffness, full_road.mass, eigvals_only=True))
    omega_odd = np.sqrt(la.eigh(odd_road.stiffness, odd_road.mass, eigvals_only=True))
    galerkin_error = float(np.max(np.abs(omega_full / exact[:count] - 1.0)))
    rows = []
    for n in range(1, count + 1):
        match = np.flatnonzero(np.isclose(omega_odd, exact[n - 1], rtol=1e-12))
        rows.append([n, float(exact[n - 1]), float(omega_full[n - 1]),
                     float(omega_full[n - 1] / exact[n - 1] - 1.0),
                     float(omega_odd[match[0]]) if match.size else "missing"])
    table = Table(
        "spatial_eigen_galerkin", "Road natural frequencies of the sine bases (rad/s)",
        ["mode n", "exact", f"complete basis N = {count}", "relative error",
         f"odd basis N = {count // 2} (the paper)"], rows,
        note="The sine modes are the exact modes: every mode in the basis has its exact "
             "frequency (a spectral method has no eigenvalue error). The paper's odd basis "
             "lacks every antisymmetric mode (even n).")
    check = Check(f"Galerkin (complete, N = {count}) road frequencies, max relative error",
                  galerkin_error, 0.0, 1e-13,
                  note="diagonal M and K with the exact H_n: round-off only")
    data = {"eigen": {"exact_rad_s": exact.tolist(), "fem_rad_s": family.frequencies.tolist(),
                      "fem_orders": {str(k): v for k, v in eigen.orders.items()},
                      "floor": eigen.floor,
                      "odd_rad_s": omega_odd.tolist()}}
    orders = ", ".join(f"n = {k}: {v:.3f}" for k, v in sorted(eigen.orders.items()))
    text = f"""
**Natural frequencies.** The sine modes are the beam's exact modes, so the Galerkin road has
no eigenvalue error at all; the paper's odd basis simply lacks every antisymmetric mode
(n = 2, 4, ...). The FE frequencies converge from above at O(h^4): fitted orders
{orders} (levels above the
eigen-solver floor; mode 1 is 99.93 % foundation and at the floor immediately).
""".strip()
    return Section(text=text, checks=(check,), tables=(table,), data=data)


# --- dynamics: the sine bases ----------------------------------------------------------------

FAMILIES = {"odd": "Galerkin odd (paper)", "full": "Galerkin complete"}
"""Sine-basis families of the dynamic study: key -> label."""


@dataclass(frozen=True)
class GalerkinDynamics:
    """Dynamic runs of both sine bases and their convergence analysis.

    Attributes
    ----------
    modes : dict
        Family (``"odd"``, ``"full"``) -> tuple of ``N``.
    runs : dict
        Family -> list of :class:`DynamicOutcome`, coarse to fine.
    analyses : dict
        ``(family, qoi)`` -> ``(values, analysis)`` for :data:`DYNAMIC_QOIS`.
    rms : dict
        Family -> RMS tyre-force difference to the family's finest level, N.
    rms_levels : dict
        Family -> ``(level rows, fitted order)`` of that RMS difference.
    summary_rows : list
    """

    modes: dict
    runs: dict
    analyses: dict
    rms: dict
    rms_levels: dict
    summary_rows: list

    @property
    def finest_full(self):
        """The finest complete-basis run: the dynamic reference of the study."""
        return self.runs["full"][-1]

    def finest_pair_spread(self, family):
        """Largest change of a switch QoI between the two finest levels, s."""
        family_runs = self.runs[family]
        return max(abs(family_runs[-1].qoi(key) - family_runs[-2].qoi(key)) for key in SWITCH_QOIS)

    @property
    def basis_defect(self):
        """Largest switch-QoI difference of the finest odd and complete bases, s."""
        return max(abs(self.runs["odd"][-1].qoi(key) - self.finest_full.qoi(key))
                   for key in SWITCH_QOIS)


def measure_galerkin_dynamics(inputs):
    """Run both sine bases on the window: :class:`GalerkinDynamics`."""
    plan, window = inputs.plan, inputs.window
    modes = {"odd": plan.odd_modes, "full": plan.full_modes}
    runs = {family: [inputs.dynamic_run(window, modes=n, basis=family, substeps=1)
                     for n in modes[family]] for family in FAMILIES}
    analyses, rms, rms_levels, summary_rows = {}, {}, {}, []
    for family, label in FAMILIES.items():
        family_runs = runs[family]
        h = 1.0 / np.array(modes[family], dtype=float)
        for key in DYNAMIC_QOIS:
            values = np.array([run.qoi(key) for run in family_runs])
            analysis = analyse_sequence(h, values)
            analyses[(family, key)] = (values, analysis)
            summary_rows.append(_summary_row(label, key, values, analysis))
        rms[family] = np.array([rms_difference(run.forces, family_runs[-1].forces)
                                for run in family_runs])
        rms_levels[family] = _rms_rows(modes[family], h, rms[family], "finest level")
        summary_rows.append([label, QOI_LABELS["rms_force"][0], "N", "finest level", 0.0, 0.0,
                             rms_levels[family][1]] + [None] * 8)
    return GalerkinDynamics(modes=modes, runs=runs, analyses=analyses, rms=rms,
                            rms_levels=rms_levels, summary_rows=summary_rows)


def galerkin_dynamics_section(inputs, dynamics):
    """Dynamic QoIs of the sine bases, and the cost of the paper's odd basis."""
    tables = []
    for family in FAMILIES:
        tables += _family_tables(inputs, dynamics, family)
    data = {"dynamic_galerkin": {
        family: {"modes": list(dynamics.modes[family]),
                 **{key: [run.qoi(key) for run in dynamics.runs[family]]
                    for key in DYNAMIC_QOIS + ("switches", "peak_force_right")}}
        for family in FAMILIES}}
    text = (_galerkin_dynamics_text(dynamics) + "\n\n" + _basis_cost_text(dynamics))
    return Section(text=text, checks=_galerkin_dynamics_checks(inputs, dynamics),
                   tables=tuple(tables), data=data)


def _family_tables(inputs, dynamics, family):
    """The raw level table and the convergence table of one sine-basis family."""
    label, modes, family_runs = FAMILIES[family], dynamics.modes[family], dynamics.runs[family]
    h = 1.0 / np.array(modes, dtype=float)
    level_rows = []
    for key in DYNAMIC_QOIS:
        values, analysis = dynamics.analyses[(family, key)]
        level_rows += _level_rows(QOI_LABELS[key][0], modes, h, values, analysis)
    level_rows += dynamics.rms_levels[family][0]
    rms = dynamics.rms[family]
    raw = [[n, run.contact_loss_left, run.contact_loss_right, run.first_separation,
            run.switches, run.peak_force_left, run.peak_force_right,
            run.peak_body_acceleration, float(rms[i]),
            rms_difference(run.forces, dynamics.finest_full.forces)]
           for i, (n, run) in enumerate(zip(modes, family_runs))]
    return [
        Table(f"spatial_dynamic_{family}_levels",
              f"{label}: dynamic QoIs of the paper's example, t <= {DYNAMIC_DURATION:g} s "
              "(event integrator, exact propagation)",
              ["N", "contact loss left, s", "contact loss right, s", "first separation, s",
               "switches", "peak F left, N", "peak F right, N", "peak abs(a_body), m/s^2",
               "RMS dF vs finest of family, N",
               f"RMS dF vs complete N = {inputs.plan.full_modes[-1]}, N"], raw),
        Table(f"spatial_dynamic_{family}", f"{label}: convergence of the "
              "dynamic QoIs (h = 1/N)", LEVEL_COLUMNS, level_rows),
    ]


def _galerkin_dynamics_checks(inputs, dynamics):
    """Agreement of the finest levels, the basis defect, and the run-setting checks."""
    checks = [Check(
        f"{FAMILIES[family]}: switch QoIs of N = {modes[-2]} and {modes[-1]} agree (max |diff|)",
        dynamics.finest_pair_spread(family), 0.0, SWITCH_AGREEMENT_BAND, "s",
        note="contact-loss times and first separation; band half an output step "
             "(the convergence in N is not monotone, see text); measured odd 1.4e-5 s "
             "(N = 20/40) and 4.8e-6 s (80/160), complete 2.5e-5 s (40/80) and "
             "7.7e-6 s (160/320)")
        for family, modes in dynamics.modes.items()]
    checks.append(Check(
        "odd-basis defect / complete-basis spread (switch QoIs, finest levels)",
        dynamics.basis_defect / dynamics.finest_pair_spread("full"), 3.0, math.inf,
        note="the paper's basis changes the switch QoIs by more than three times the "
             "discretisation uncertainty of the complete basis: the defect is resolved; "
             "measured 11 (quick) and 37 (full)"))
    body = np.array([run.peak_body_acceleration for run in dynamics.runs["full"]])
    checks.append(Check("complete basis: peak body acceleration, relative change between the "
                        "two finest levels", float(abs(body[-1] - body[-2]) / body[-1]),
                        0.0, 1e-5, note="smooth QoI (body response): converges fast and "
                        "monotonically; measured 3e-6 (N = 40/80) and below"))
    return tuple(checks) + _run_setting_checks(inputs, dynamics)


def _run_setting_checks(inputs, dynamics):
    """``substeps=1`` against the automatic choice, and the window against the 5-s run."""
    plan = inputs.plan
    automatic = inputs.dynamic_run(inputs.window, modes=plan.substep_check_modes, basis="full")
    single = dynamics.runs["full"][list(plan.full_modes).index(plan.substep_check_modes)]
    substep_difference = (float(np.max(np.abs(automatic.switch_times - single.switch_times)))
                          if automatic.sequence == single.sequence else math.inf)
    long_run = inputs.dynamic_run(inputs.scenario, modes=plan.odd_modes[0], basis="odd")
    short_run = dynamics.runs["odd"][0]
    window_difference = (max(abs(long_run.qoi(key) - short_run.qoi(key)) for key in
                             SWITCH_QOIS + ("peak_force_left", "peak_force_right",
                                            "peak_body_acceleration"))
                         if long_run.sequence == short_run.sequence else math.inf)
    return (
        Check(f"substeps = 1 vs automatic ({automatic.settings['substeps']}), complete N = "
              f"{plan.substep_check_modes}: max switch-instant difference", substep_difference,
              0.0, 1e-10, "s", note="exact propagator: the internal step only matters for "
              "detection; same sequence and instants to round-off (inf = different sequence); "
              "measured 3e-14 s (N = 40) and 1e-13 s (N = 80)"),
        Check(f"5-s run vs {DYNAMIC_DURATION:g}-s window (odd N = {plan.odd_modes[0]}): max QoI "
              "difference", window_difference, 0.0, 1e-9, note="no switch and no peak after the "
              "window (inf = the 5-s run has other switches)"),
    )


def _galerkin_dynamics_text(dynamics):
    """The paragraph on the non-monotone convergence of the switch QoIs in N."""
    odd, full = dynamics.runs["odd"], dynamics.runs["full"]
    body = np.array([run.peak_body_acceleration for run in full])
    spread = {family: dynamics.finest_pair_spread(family) for family in FAMILIES}

    def levels(family):
        return ", ".join(str(n) for n in dynamics.modes[family])

    def qoi_list(family_runs, key):
        return ", ".join(f"{run.qoi(key):.7f}" for run in family_runs)

    return f"""
**Dynamic QoIs, sine bases (exact propagation, t <= {DYNAMIC_DURATION:g} s).** The convergence
in N is *not* monotone for the QoIs decided by the verifying value at one instant: the
contact-loss times, the first separation and the peak tyre force of the left wheel (attained
just after its bump starts, so it is Qbar at one instant). Complete basis, N =
{levels('full')}: first separation
{qoi_list(full, 'first_separation')} s; right contact loss
{qoi_list(full, 'contact_loss_right')} s. Odd basis, N =
{levels('odd')}: first separation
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
""".strip()


def _basis_cost_text(dynamics):
    """The paragraph on the model error of the paper's odd basis."""
    basis_defect, full_spread = dynamics.basis_defect, dynamics.finest_pair_spread("full")
    basis_rms = rms_difference(dynamics.runs["odd"][-1].forces,
                               dynamics.finest_full.forces)
    return f"""
**Cost of the paper's basis.** The odd basis forces equal deflection under both wheels.
At the finest levels it moves the switch QoIs by up to {basis_defect:.2e} s against the
complete basis, {basis_defect / full_spread:.0f} times the complete basis's own spread,
and its tyre-force history stays {basis_rms:.0f} N RMS away from the complete basis's finest
(the difference levels off at every N instead of falling): a model error of the paper, not
a discretisation error.
""".strip()


# --- dynamics: the FE road -------------------------------------------------------------------

@dataclass(frozen=True)
class FeDynamics:
    """Dynamic runs of the FE road (mesh rule) and their reference runs.

    Attributes
    ----------
    runs : list
        :class:`DynamicOutcome` per element count, rho_inf =
        :data:`FE_SPECTRAL_RADIUS`.
    same_integrator : DynamicOutcome
        The finest complete basis integrated like the FE road (event-implicit).
    reference_label : str
        How the tables name ``same_integrator``.
    stability : list of tuple
        Per mesh: ``(max Re(lambda) 1/s, its frequency rad/s, contact state)``.
    undamped : list
        :class:`DynamicOutcome` with rho_inf = 1 per element count (None where not run).
    h : ndarray
        Largest element length per mesh, m.
    analyses : dict
        QoI -> ``(values, analysis)`` against ``same_integrator``.
    rms : ndarray
        RMS tyre-force difference to ``same_integrator``, N.
    rms_levels : tuple
        ``(level rows, fitted order)`` of ``rms``.
    offsets : dict
        Switch QoI -> ``same_integrator`` minus the exact propagation, s.
    summary_rows : list
    """

    runs: list
    same_integrator: dict
    reference_label: str
    stability: list
    undamped: list
    h: np.ndarray
    analyses: dict
    rms: np.ndarray
    rms_levels: tuple
    offsets: dict
    summary_rows: list

    def finest_difference(self, reference):
        """Largest switch-QoI difference of the finest mesh to ``reference`` (a run), s."""
        return max(abs(self.runs[-1].qoi(key) - reference.qoi(key)) for key in SWITCH_QOIS)


def measure_fe_dynamics(inputs, dynamics):
    """Run the FE road and its same-integrator reference: :class:`FeDynamics`."""
    plan, window = inputs.plan, inputs.window
    runs = [inputs.dynamic_run(window, road="fem", elements=e, integrator="event-implicit",
                               spectral_radius=FE_SPECTRAL_RADIUS) for e in plan.fem_elements]
    same_integrator = inputs.dynamic_run(window, modes=plan.full_modes[-1], basis="full",
                                         integrator="event-implicit",
                                         spectral_radius=FE_SPECTRAL_RADIUS)
    stability = [(run.stability.get("max_real_part_1_s", math.nan),
                  run.stability.get("worst_frequency_rad_s", math.nan),
                  tuple(run.stability.get("worst_state", ()))) for run in runs]
    undamped = ([inputs.dynamic_run(window, road="fem", elements=e,
                                    integrator="event-implicit", spectral_radius=1.0)
                 for e in plan.fem_elements]
                if plan.undamped_fe else [None] * len(plan.fem_elements))
    h = np.array([float(np.diff(fem_road(inputs.scenario, e).nodes).max())
                  for e in plan.fem_elements])
    reference_label = f"complete N = {plan.full_modes[-1]}, same integrator"
    analyses, summary_rows = {}, []
    for key in DYNAMIC_QOIS:
        values = np.array([run.qoi(key) for run in runs])
        analysis = analyse_sequence(h, values, same_integrator.qoi(key), reference_label)
        analyses[key] = (values, analysis)
        summary_rows.append(_summary_row("FEM (mesh rule)", key, values, analysis))
    rms = np.array([rms_difference(run.forces, same_integrator.forces) for run in runs])
    rms_levels = _rms_rows(plan.fem_elements, h, rms, reference_label)
    summary_rows.append(["FEM (mesh rule)", "RMS tyre-force difference", "N", reference_label,
                         float(rms[-1]), float(rms[-1]), rms_levels[1]] + [None] * 8)
    offsets = {key: same_integrator.qoi(key) - dynamics.finest_full.qoi(key) for key in SWITCH_QOIS}
    return FeDynamics(runs=runs, same_integrator=same_integrator,
                      reference_label=reference_label, stability=stability, undamped=undamped,
                      h=h, analyses=analyses, rms=rms, rms_levels=rms_levels, offsets=offsets,
                      summary_rows=summary_rows)


def fe_dynamics_section(inputs, dynamics, fe):
    """The FE road's dynamics against the complete basis, with and without its integrator."""
    plan = inputs.plan
    level_rows = []
    for key in DYNAMIC_QOIS:
        values, analysis = fe.analyses[key]
        level_rows += _level_rows(QOI_LABELS[key][0], plan.fem_elements, fe.h, values,
                                  analysis)
    level_rows += fe.rms_levels[0]
    tables = (
        _fe_level_table(inputs, dynamics, fe),
        Table("spatial_dynamic_fem", "FE road: convergence of the dynamic QoIs "
              "(h = largest element, m) against the complete sine basis integrated "
              "the same way", LEVEL_COLUMNS, level_rows,
              note="The FE road and the complete basis discretise the same beam; "
                   "with the same time integrator their difference is the FE "
                   "road's spatial error plus the complete basis's truncation."),
        _fe_comparison_table(plan, dynamics, fe),
    )
    data = {"dynamic_fem": {
        "elements": list(plan.fem_elements), "h_m": fe.h.tolist(),
        **{key: [run.qoi(key) for run in fe.runs] for key in DYNAMIC_QOIS + ("switches",)},
        "stability": [list(s) for s in fe.stability],
        "undamped_switches": [None if u is None else u.switches for u in fe.undamped],
        "same_integrator": {key: fe.same_integrator.qoi(key) for key in SWITCH_QOIS},
        "time_integration_offset_s": fe.offsets}}
    return Section(text=_fe_dynamics_text(plan, dynamics, fe),
                   checks=_fe_dynamics_checks(inputs, dynamics, fe), tables=tables,
                   figures=(_dynamic_figure(dynamics, fe),), data=data)


def _fe_level_table(inputs, dynamics, fe):
    """Per mesh: the dynamic QoIs, the RMS differences and the stability record."""
    plan, finest_full = inputs.plan, dynamics.finest_full
    rows = []
    for i, (elements, run) in enumerate(zip(plan.fem_elements, fe.runs)):
        growth, frequency, state = fe.stability[i]
        rows.append([elements, float(fe.h[i]), run.contact_loss_left,
                     run.contact_loss_right, run.first_separation, run.switches,
                     run.sequence == finest_full.sequence, run.peak_force_left,
                     run.peak_body_acceleration,
                     rms_difference(run.forces, fe.same_integrator.forces),
                     rms_difference(run.forces, finest_full.forces),
                     growth, frequency, str(state),
                     None if fe.undamped[i] is None else fe.undamped[i].switches])
    return Table(
        "spatial_dynamic_fem_levels",
        f"FE road: dynamic QoIs (event-implicit, rho_inf = {FE_SPECTRAL_RADIUS:g}, "
        f"dt = {inputs.scenario.run.time_step:g} s, t <= {DYNAMIC_DURATION:g} s), and the "
        "stability of the coupled system (worst contact state, galerkin.stability)",
        ["elements", "h, m", "contact loss left, s", "contact loss right, s",
         "first separation, s", "switches", "same switch sequence as Galerkin",
         "peak F left, N", "peak abs(a_body), m/s^2",
         f"RMS dF vs complete N = {plan.full_modes[-1]} (same integrator), N",
         f"RMS dF vs complete N = {plan.full_modes[-1]} (exact propagation), N",
         "max Re(lambda), 1/s", "frequency of that mode, rad/s", "its contact state",
         "switches with rho_inf = 1"], rows,
        note="Positive max Re(lambda): the FE coupled system has a growing mode (docs/model.md "
             "§2.7: the tyre damper reads the patch-centre velocity but loads the patch). "
             "'-' in the last column: not run in the quick study.")


def _fe_comparison_table(plan, dynamics, fe):
    """Switch QoIs of the complete basis (both integrators) and the two finest meshes."""
    finest_full, same = dynamics.finest_full, fe.same_integrator
    rows = [[QOI_LABELS[key][0], finest_full.qoi(key), same.qoi(key), fe.offsets[key]]
            + [run.qoi(key) for run in fe.runs[-2:]]
            + [fe.runs[-1].qoi(key) - same.qoi(key),
               fe.runs[-1].qoi(key) - finest_full.qoi(key)]
            for key in SWITCH_QOIS]
    return Table(
        "spatial_fem_vs_galerkin",
        f"Switch QoIs, s: complete basis N = {plan.full_modes[-1]} with exact propagation and "
        f"with the FE road's integrator, against the two finest FE meshes",
        ["quantity", "complete, event (exact)", "complete, event-implicit",
         "time-integration offset", f"FEM {plan.fem_elements[-2]}",
         f"FEM {plan.fem_elements[-1]}", "FEM finest - complete (same integrator)",
         "FEM finest - complete (exact)"], rows,
        note="The generalized-alpha step (dt = 1e-4 s) does not resolve the road modes above "
             "~1e4 rad/s; their treatment moves the switch instants by the offset shown, "
             "for the Galerkin and the FE road alike.")


def _fe_dynamics_checks(inputs, dynamics, fe):
    """Switch sequences and QoIs of the finest meshes, and the exact first-bump peak force."""
    plan = inputs.plan
    mismatched = sum(run.sequence != dynamics.finest_full.sequence
                     for run in fe.runs[-2:])
    peak_exact, peak_wheel = exact_first_bump_peak_force(inputs.scenario)
    peak_key = ("peak_force_left", "peak_force_right")[peak_wheel]
    peak_values = [run.qoi(peak_key) for family in dynamics.runs.values() for run in family] \
        + [run.qoi(peak_key) for run in fe.runs]
    return (
        Check("FE road, two finest meshes: switch sequences differing from the Galerkin's",
              mismatched, 0, 0, note=f"with rho_inf = {FE_SPECTRAL_RADIUS:g} the FE run has "
              "the same four switches (wheel, direction) as the Galerkin runs"),
        Check(f"FE road ({plan.fem_elements[-1]} elements) vs complete basis with the same "
              "integrator: max |diff| of switch QoIs", fe.finest_difference(fe.same_integrator),
              0.0, SWITCH_AGREEMENT_BAND,
              "s", note="isolates the spatial part of the FE-Galerkin difference; band half "
              "an output step; measured 1.7e-5 s (quick: 128 elements vs N = 80) and "
              "1.1e-6 s (full: 256 vs N = 320)"),
        Check(f"FE road ({plan.fem_elements[-1]} elements) vs complete basis with exact "
              "propagation: max |diff| of switch QoIs",
              fe.finest_difference(dynamics.finest_full), 0.0, 2.5e-4, "s",
              note="dominated by the time-integration offset of generalized-alpha at "
              "dt = 1e-4 s (measured 1.26e-4 s quick, 1.21e-4 s full); band 2.5 output "
              "steps"),
        Check(f"peak tyre force of the {('left', 'right')[peak_wheel]} wheel = F0 + c_L r'(bump "
              "start), max relative deviation over all levels",
              float(max(abs(v / peak_exact - 1.0) for v in peak_values)), 0.0, 1e-9,
              note="attained just after its bump starts, from the static state: "
                   "discretisation independent"),
    )


def _fe_stability_text(plan, fe):
    """Sentences on the stability of the FE meshes and on running them undamped."""
    unstable = [e for e, s in zip(plan.fem_elements, fe.stability) if s[0] > 0]
    growth = [s[0] for s in fe.stability if not math.isnan(s[0])]
    if unstable:
        text = (
            "Stability (the check that `simulate` runs; worst contact state): the coupled "
            "system has a growing mode on the " + ", ".join(str(e) for e in unstable)
            + "-element mesh" + ("es" if len(unstable) > 1 else "")
            + f" (max Re(lambda) up to {max(growth):.1f} 1/s) - the patch-centre reading of "
            "docs/model.md §2.7. It is integrated here anyway (`allow_unstable=True`): at "
            "dt = 1e-4 s the integrator's numerical damping (rho_inf < 1) suppresses the "
            "growing mode.")
    else:
        text = ("Stability (the check that `simulate` runs): every mesh used is "
                "stable in every contact state.")
    if plan.undamped_fe:
        text += (
            " Without numerical damping (rho_inf = 1) the meshes give "
            + ", ".join(f"{u.switches}" for u in fe.undamped)
            + " switches instead of four, stable meshes as well as unstable ones: the "
            "trapezoidal limit leaves the unresolved FE modes undamped, the tyre damper sees "
            "them through the beam's point velocity, and the wheels chatter around each "
            "separation. Numerical damping is therefore part of the FE reference's definition.")
    return text


def _fe_dynamics_text(plan, dynamics, fe):
    """The paragraph on the FE road's dynamics, every number from the computation."""
    fe_vs_same = fe.finest_difference(fe.same_integrator)
    fe_vs_exact = fe.finest_difference(dynamics.finest_full)
    return f"""
**FE road, dynamics.** With the generalized-alpha integrator at dt = 1e-4 s and
rho_inf = {FE_SPECTRAL_RADIUS:g} the finest meshes give the Galerkin's four switches; their
switch QoIs differ from the complete basis integrated *with the same integrator* by
{fe_vs_same:.2e} s, but from the exact propagation by {fe_vs_exact:.2e} s. The difference is
a time-integration error, not a spatial one: the same integrator on the complete basis
N = {plan.full_modes[-1]} moves the first separation by
{fe.offsets['first_separation']:+.2e} s against exact propagation. Road modes above ~1/dt
(~1e4 rad/s; the FE road has spurious ones up to ~1e6 rad/s) are not resolved by the step,
and their numerically damped response reaches the contact law through the damper's point
velocity; the implicit integrator's second order holds only once dt resolves them, so on a
road model with such modes the FE reference needs a time-step study of its own.
Against that same-integrator reference the FE road converges: RMS tyre-force difference
{", ".join(f"{r:.3g}" for r in fe.rms)} N on {", ".join(str(e) for e in plan.fem_elements)}
elements (fitted order {fe.rms_levels[1]:.2f} in h), while its switch QoIs again move
non-monotonically. {_fe_stability_text(plan, fe)}
""".strip()


def _dynamic_figure(dynamics, fe):
    """Figure: switch QoIs against the finest level (sine bases) and the FE road."""
    styles = {"contact_loss_left": "o-", "contact_loss_right": "s-", "first_separation": "^-"}

    def draw_family(axis, family):
        modes = np.array(dynamics.modes[family], dtype=float)
        runs = dynamics.runs[family]
        for key in SWITCH_QOIS:
            values = np.array([run.qoi(key) for run in runs])
            difference = np.abs(values[:-1] - values[-1])
            axis.loglog(modes[:-1], np.maximum(difference, 1e-16), styles[key],
                        label=QOI_LABELS[key][0])
        twin = axis.twinx()
        twin.loglog(modes[:-1], dynamics.rms[family][:-1], "k--",
                    label="RMS tyre-force difference (right axis)")
        twin.set_ylabel("RMS dF, N")
        _reference_slope(axis, modes[:-1], modes[0],
                         abs(runs[0].first_separation - runs[-1].first_separation), -2,
                         "N^-2")
        axis.axhline(SWITCH_AGREEMENT_BAND, color="0.6", lw=0.8)
        axis.set_xlabel("N")
        axis.set_ylabel("|QoI - finest|, s")
        axis.set_title(FAMILIES[family] + f", vs N = {int(modes[-1])}", fontsize=9)
        axis.legend(fontsize=6, loc="lower left")
        twin.legend(fontsize=6, loc="upper right")

    def draw(figure):
        axes = figure.subplots(1, 3)
        for axis, family in zip(axes[:2], ("odd", "full")):
            draw_family(axis, family)
        axis = axes[2]
        for key in SWITCH_QOIS:
            values = np.array([run.qoi(key) for run in fe.runs])
            axis.loglog(fe.h, np.maximum(np.abs(values - fe.same_integrator.qoi(key)), 1e-16),
                        styles[key], label=QOI_LABELS[key][0] + " (same integrator)")
            axis.loglog(fe.h, np.maximum(np.abs(values - dynamics.finest_full.qoi(key)), 1e-16),
                        styles[key][0] + ":", color="0.4")
        axis.axhline(SWITCH_AGREEMENT_BAND, color="0.6", lw=0.8)
        axis.set_xlabel("largest element h, m")
        axis.set_ylabel("|FE - complete basis|, s")
        axis.set_title("FE road vs complete basis\n(solid: same integrator, dotted: exact)",
                       fontsize=9)
        axis.legend(fontsize=6)
        figure.tight_layout()

    return Figure("spatial_dynamic.png", "Dynamic switch QoIs: distance to the finest level "
                  "of the odd (left) and complete (middle) sine bases with the RMS tyre-force "
                  "difference; FE road against the complete basis (right). Grey line: "
                  f"{SWITCH_AGREEMENT_BAND:g} s.", draw, (14.0, 4.5))


# --- summary and the study ---------------------------------------------------------------------

def summary_section(parts):
    """The convergence summary of every QoI, from the measurement records in report order."""
    rows = [row for part in parts for row in part.summary_rows]
    return Section(tables=(Table(
        "spatial_summary", "Convergence summary of every QoI", SUMMARY_COLUMNS, rows,
        note="Orders in h (1/N for the sine bases, largest element for the "
             "FE road). Celik's ratio is ~1 by construction for a constant "
             "refinement ratio; compare the two triplet orders instead."),))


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
    plan = QUICK if quick else FULL
    scenario = paper_scenario()
    inputs = StudyInputs(plan=plan, quick=quick, scenario=scenario,
                         window=scenario.replace(duration=DYNAMIC_DURATION),
                         runner=Runner(keep=dynamic_outcome))
    with single_threaded_blas():
        exact = exact_static_series(scenario)
        galerkin_static = measure_galerkin_static(inputs, exact)
        fe_family = measure_fe_family(inputs, exact)
        fe_eigen = measure_fe_eigen(inputs, fe_family)
        dynamics = measure_galerkin_dynamics(inputs)
        fe_dynamics = measure_fe_dynamics(inputs, dynamics)
        sections = [
            introduction_section(inputs),
            galerkin_static_section(inputs, exact, galerkin_static),
            fe_static_section(exact, galerkin_static, fe_family),
            fe_eigen_section(fe_family, fe_eigen),
            galerkin_eigen_section(inputs, fe_family, fe_eigen),
            galerkin_dynamics_section(inputs, dynamics),
            fe_dynamics_section(inputs, dynamics, fe_dynamics),
            summary_section([galerkin_static, fe_family, dynamics, fe_dynamics]),
        ]
    result = merge_sections("spatial", TITLE, sections)
    result.seconds = time.perf_counter() - started
    return result
