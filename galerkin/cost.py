"""What a run will cost, before it starts: :func:`estimate_run` and the long-run guard.

The estimate is a sum over the run's phases of power laws in its sizes
(:class:`RunSizes`: ``n`` the road's coordinates, ``d = 4 + n`` the coupled
system's, ``f = 2 d`` the first-order size, ``S`` the contact states the run
can reach (4 with separation, else 1), ``K`` the output steps
``duration / time_step``), with constants measured on the development machine
(2 cores, one BLAS thread, as :func:`galerkin.simulate` runs):

``"stability"``
    the eigenvalue guard (:mod:`galerkin.stability`), every state: dense QR,
    ``f^3`` per state, while ``f <= 200``; else the structured method,
    ``n^2`` per state, after the road's own modes - free for the diagonal
    sine bases, a dense symmetric eigen-decomposition ``n^3`` for others
    (:func:`stability_seconds`).
``"static"``
    the static state: a dense solve, ``d^3`` (sparse roads: ``n``).
``"integrator"``, ``"integration"``
    the integrator's set-up and its run: each integrator prices its own
    (:meth:`galerkin.integrators.Integrator.estimate_cost`, an
    :class:`IntegratorCost`) from the constants here.

How close the estimate comes to measured runs is in ``docs/architecture.md``
section 6 and ``benchmarks/results/cost_calibration.json``. The guard
compares the estimate:

* :data:`LONG_RUN_S` (10 minutes): a run estimated longer is refused with
  :class:`LongRunError` unless ``allow_long=True`` (``--allow-long``);
* :data:`galerkin.phases.SHOW_ESTIMATE_S`: from a few seconds, a run with
  ``progress=True`` shows its estimate and its phases on stderr.

>>> from galerkin import paper_scenario
>>> from galerkin.integrators import METHODS
>>> from galerkin.road_models import build_road
>>> from galerkin.system import CoupledSystem
>>> system = CoupledSystem(paper_scenario(), build_road(paper_scenario(), "galerkin"))
>>> estimate = estimate_run(system, METHODS["event"])
>>> estimate.total < 1.0                      # the paper's example: a fraction of a second
True
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .augmented import AugmentedLayout, as_dense
from .errors import ParameterError

LONG_RUN_S = 600.0
"""Estimated wall time (s) beyond which a run needs ``allow_long=True``: ten
minutes, the budget of the whole verification report; a run estimated longer
than that is rarely what was meant (``--modes 5000`` at the default
duration), and the estimate says what it would cost."""

DENSE_EIGEN_LIMIT = 200
"""First-order size up to which the guard uses dense QR
(:data:`galerkin.stability.DENSE_LIMIT`)."""

CONSTANTS = {
    "stability_per_state": 2.6e-4,
    "qr_per_f3": 3.6e-10,
    "structured_per_n2": 9.1e-8,
    "road_modes_per_n3": 2.8e-10,
    "dense_solve_per_d3": 2.2e-11,
    "sparse_solve_per_n": 1.0e-6,
    "modal_form_per_n2": 6.2e-7,
    "modal_state_per_n2": 1.1e-6,
    "expm_per_m3": 1.4e-9,
    "event_modal_step": (0.0, 3.1e-8),
    "event_expm_step": (1.9e-7, 1.1e-10),
    "implicit_step": (3.9e-6, 3.9e-8),
    "paper_step": (1.9e-5, 1.2e-9),
}
"""The calibrated constants, s: ``*_per_x``: per unit of the power law named;
``*_step``: ``(a, b)`` of ``a + b n^p`` per step (the integrators'
:meth:`~galerkin.integrators.Integrator.estimate_cost` say which ``n^p``).
Fitted by ``benchmarks/cost_calibration.py --large`` on the development
machine (its output: ``benchmarks/results/cost_calibration.json``); rerun it
and copy them when an integrator's speed changes."""

PHASES = ("stability", "static", "integrator", "integration")
"""Phases of a run, in order; the keys of :attr:`CostEstimate.phases`."""


class LongRunError(ParameterError):
    """A run whose estimated wall time exceeds :data:`LONG_RUN_S`, refused.

    A :class:`~galerkin.errors.ParameterError` (the CLI exits 2): it names the
    input that makes the run long - the road model's size or
    ``run.duration`` - with the estimate and the opt-in, ``allow_long=True``
    (``--allow-long``).

    Attributes
    ----------
    estimate : CostEstimate
    """

    def __init__(self, name, value, estimate, allowed):
        self.estimate = estimate
        super().__init__(name, value, allowed)


@dataclass(frozen=True)
class CostEstimate:
    """Estimated wall time of one run, s, by phase (:data:`PHASES`).

    Attributes
    ----------
    phases : dict
        ``{phase: seconds}``.
    sizes : dict
        What the estimate was made from (road coordinates, states, output
        steps, ...).
    stepping_s : float
        The part of the integration that grows with ``run.duration`` (the
        steps; not the propagators formed once per state).
    """

    phases: dict = field(default_factory=dict)
    sizes: dict = field(default_factory=dict)
    stepping_s: float = 0.0

    @property
    def total(self):
        """The whole run, s."""
        return float(sum(self.phases.values()))

    @property
    def setup(self):
        """Everything before the integration, s."""
        return float(sum(v for k, v in self.phases.items() if k != "integration"))

    def text(self):
        """``estimated 45 s (stability check 13 s, ...)`` for messages."""
        from .phases import format_seconds

        parts = ", ".join(f"{PHASE_LABELS[k]} {format_seconds(v)}"
                          for k, v in self.phases.items() if v >= 0.05 * self.total)
        return f"estimated {format_seconds(self.total)} on this machine ({parts})"

    def record(self, allowed_long=False):
        """The JSON-ready record kept in the result's settings."""
        return {"estimated_s": _round(self.total),
                "phases_s": {k: _round(v) for k, v in self.phases.items()},
                "stepping_s": _round(self.stepping_s),
                "limit_s": LONG_RUN_S, "allowed_long": bool(allowed_long),
                "sizes": dict(self.sizes)}


PHASE_LABELS = {"stability": "stability check", "static": "static state",
                "integrator": "integrator set-up", "integration": "integration"}
"""How each phase is named in messages."""


def _round(seconds):
    return float(f"{seconds:.3g}")


def is_diagonal(road):
    """True for a road whose mass and stiffness are diagonal (the sine bases)."""
    if road.size == 0 or road.is_sparse:
        return False
    return all(np.count_nonzero(x - np.diag(np.diag(x))) == 0
               for x in (as_dense(road.mass), as_dense(road.stiffness)))


def stability_seconds(size, states, diagonal, dense=False, constants=CONSTANTS):
    """Estimated seconds of the eigenvalue analysis of ``states`` contact states
    (``dense``: QR at every size, ``method="dense"``)."""
    first = 2 * (4 + size)
    overhead = states * constants["stability_per_state"]
    if size == 0 or first <= DENSE_EIGEN_LIMIT or dense:
        return overhead + states * constants["qr_per_f3"] * first**3
    modes = 0.0 if diagonal else constants["road_modes_per_n3"] * size**3
    return overhead + modes + states * constants["structured_per_n2"] * size**2


def shape_seconds(system, constants=CONSTANTS):
    """Estimated seconds of one worst-mode shape (:func:`galerkin.stability.mode_shape`:
    a complex LU of the ``d x d`` quadratic pencil, four times a real one)."""
    n = system.road.size
    if n == 0:
        return 0.0
    if system.road.is_sparse:
        return 4.0 * constants["sparse_solve_per_n"] * n
    return 4.0 * constants["dense_solve_per_d3"] * (4 + n) ** 3


@dataclass(frozen=True)
class RunSizes:
    """The sizes a run's cost grows with (see the module docstring).

    Attributes
    ----------
    road_coordinates : int
        ``n``.
    coupled : int
        ``d = 4 + n``.
    first_order : int
        ``f = 2 d``.
    augmented : int
        ``m``, the augmented matrix's size without extra forcing: ``f + 7`` on a road
        of degree 2, ``f + 9`` on one of degree 3
        (:class:`~galerkin.augmented.AugmentedLayout`).
    states : int
        ``S``, the contact states the run can reach.
    output_steps : int
        ``K``, at least 1.
    sparse : bool
        The road's matrices are sparse (the FE road).
    diagonal : bool
        The road's mass and stiffness are diagonal (the sine bases, :func:`is_diagonal`).
    """

    road_coordinates: int
    coupled: int
    first_order: int
    augmented: int
    states: int
    output_steps: int
    sparse: bool
    diagonal: bool

    @classmethod
    def of(cls, system):
        """The sizes of a run of the :class:`~galerkin.system.CoupledSystem` ``system``."""
        n = int(system.size - 4)
        augmented = AugmentedLayout(system.size,
                                    road_degree=system.scenario.profile.road_degree).dimension
        return cls(road_coordinates=n, coupled=4 + n, first_order=2 * (4 + n),
                   augmented=augmented,
                   states=len(system.states),
                   output_steps=max(system.scenario.run.sample_count - 1, 1),
                   sparse=bool(system.road.is_sparse), diagonal=is_diagonal(system.road))


@dataclass(frozen=True)
class IntegratorCost:
    """An integrator's part of a run's estimate, s (:meth:`Integrator.estimate_cost
    <galerkin.integrators.Integrator.estimate_cost>`).

    Attributes
    ----------
    setup : float
        The ``"integrator"`` phase: what is formed before the first step.
    integration : float
        The ``"integration"`` phase: the steps and what is formed on the way.
    stepping : float or None
        The part of ``integration`` that grows with ``run.duration``; None: all of it.
    sizes : dict
        What else the estimate was made from, for the record (e.g. ``propagation``).
    """

    setup: float = 0.0
    integration: float = 0.0
    stepping: float | None = None
    sizes: dict = field(default_factory=dict)


def estimate_run(system, integrator, options=None, check_stability=True, constants=CONSTANTS):
    """Estimated wall time of a run of ``system`` by ``integrator``.

    Parameters
    ----------
    system : CoupledSystem
    integrator : type
        An :class:`~galerkin.integrators.Integrator` subclass (e.g.
        ``galerkin.integrators.METHODS["event"]``); the one that runs on
        ``system`` (:meth:`~galerkin.integrators.Integrator.for_system`) is priced.
    options : dict, optional
        The integrator's options as given (not yet validated: each integrator
        prices a value it will reject as its default).
    check_stability : bool
    constants : dict
        :data:`CONSTANTS` or a fit of them.

    Returns
    -------
    CostEstimate
    """
    if not callable(getattr(integrator, "for_system", None)):
        raise ParameterError("integrator", integrator,
                             "an Integrator subclass (galerkin.integrators.METHODS[name])")
    integrator = integrator.for_system(system)
    sizes = RunSizes.of(system)
    n, d, c = sizes.road_coordinates, sizes.coupled, constants
    phases = dict.fromkeys(PHASES, 0.0)
    if check_stability:
        phases["stability"] = stability_seconds(n, sizes.states, sizes.diagonal, constants=c)
    phases["static"] = c["sparse_solve_per_n"] * n if sizes.sparse \
        else c["dense_solve_per_d3"] * d**3
    cost = integrator.estimate_cost(system, dict(options or {}), sizes, c)
    phases["integrator"], phases["integration"] = cost.setup, cost.integration
    record = {"road_coordinates": n, "states": sizes.states, "output_steps": sizes.output_steps,
              "integrator": integrator.name, **cost.sizes}
    stepping = cost.integration if cost.stepping is None else cost.stepping
    return CostEstimate(phases={k: float(v) for k, v in phases.items()}, sizes=record,
                        stepping_s=float(stepping))


def check_run_cost(estimate, scenario, size_name, size, allow_long=False):
    """Raise :class:`LongRunError` if ``estimate`` exceeds :data:`LONG_RUN_S` (unless allowed).

    The error blames ``run.duration`` when the steps (the part that grows with
    it, :attr:`CostEstimate.stepping_s`) are most of the estimate, else the
    road model's size option ``size_name`` (``"modes"``, ``"elements"``;
    value ``size``), or ``road`` (its coordinate count) if it has none.
    """
    if estimate.total <= LONG_RUN_S or allow_long:
        return
    stepping = estimate.stepping_s
    fixed = estimate.total - stepping
    opt_in = "or allow_long=True (--allow-long) to run it anyway"
    if size_name is None and stepping < fixed:
        size_name, size = "road", estimate.sizes.get("road_coordinates")
    if stepping >= fixed:
        duration = scenario.run.duration
        # what is formed once stays; the steps scale with the duration
        room = max(LONG_RUN_S - fixed, 0.0)
        shorter = duration * room / stepping
        raise LongRunError(
            "run.duration", duration, estimate,
            f"a run that fits in {LONG_RUN_S / 60:g} minutes: this one is "
            f"{estimate.text()}; a duration of at most {_floor(shorter):g} s fits, "
            + opt_in)
    raise LongRunError(
        size_name, size, estimate,
        f"a run that fits in {LONG_RUN_S / 60:g} minutes: this one is {estimate.text()}, "
        f"most of it independent of the duration; make {size_name} smaller, " + opt_in)


def _floor(value):
    """``value`` rounded down to two significant digits."""
    if value <= 0:
        return 0.0
    scale = 10.0 ** (math.floor(math.log10(value)) - 1)
    return math.floor(value / scale) * scale


__all__ = ["LONG_RUN_S", "CONSTANTS", "PHASES", "PHASE_LABELS", "CostEstimate",
           "IntegratorCost", "RunSizes", "LongRunError", "estimate_run", "stability_seconds",
           "shape_seconds", "is_diagonal", "check_run_cost"]
