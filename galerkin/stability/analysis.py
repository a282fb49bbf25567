"""The analysis front end: every reachable contact state of one discretisation.

:func:`stability` (and ``halfcar stability``) builds the coupled system from
a scenario and a road model; :func:`analyse_stability` analyses a system
already built. For every contact state they report the largest real part,
the frequency of that worst mode and its shape in the wheel regions
(:class:`~galerkin.stability.records.StabilityReport`).

:func:`stability` checks first what :func:`galerkin.simulate` checks before
its guard: that the eigenvalues can resolve the growth tolerance at all
(:func:`galerkin.stability.precision.check_guard_precision`), and that the analysis is
not estimated longer than :data:`galerkin.cost.LONG_RUN_S` (FE road with 4096
elements: 3.5 minutes, the road's modes; ``allow_long=True`` past the limit).
"""

from __future__ import annotations

import math
import time

import numpy as np

from ..cost import CostEstimate, check_run_cost, is_diagonal, shape_seconds, stability_seconds
from ..errors import ParameterError
from ..memory import analysis_memory, available_memory, check_run_memory
from ..phases import RunPhases, shown
from ..road_models import build_road
from ..scenario import Scenario, paper_scenario
from ..system import CONTACT_STATES, CoupledSystem
from ..threads import single_threaded_blas
from ..validation import flag
from .precision import check_guard_precision
from .eigen import DENSE_LIMIT, METHODS, eigenvalues
from .matrices import road_modes
from .records import StabilityReport, StateStability
from .shapes import mode_shape

GROWTH_TOLERANCE = 1e-6
"""Largest real part (1/s) still called stable. Far below the slowest decay
of the paper's example (-1.36 1/s, the body roll mode) and the weakest
instability found (+0.02 1/s, FE road with 136 elements); far above the
round-off in the real parts of the non-rigid eigenvalues (below 1e-9 1/s
measured: dense and structured methods agree to that)."""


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
              method="auto", shapes=True, tolerance=GROWTH_TOLERANCE, progress=False,
              allow_long=False, allow_large=False, **road_options):
    """Eigenvalue analysis of the coupled system, with the options of :func:`~galerkin.simulate`.

    Every contact state the run can reach is analysed (all four, or
    ``(1, 1)`` with ``separation=False``). ``road`` is a registered name or a
    :class:`~galerkin.road_models.RoadModel`; ``road_options`` are the road
    model's (``modes``, ``basis``; ``elements``), with the same defaults as
    in :func:`~galerkin.simulate`. ``progress`` shows the estimate and the
    time taken on stderr when the analysis is estimated longer than a few
    seconds; ``allow_long`` runs an analysis estimated longer than
    :data:`galerkin.cost.LONG_RUN_S`, ``allow_large`` one whose estimated peak memory
    (:func:`~galerkin.memory.analysis_memory`) exceeds the memory available.

    Returns
    -------
    StabilityReport

    Raises
    ------
    ParameterError
        Bad input; also where the eigenvalues could not resolve the growth
        tolerance (:func:`~galerkin.stability.precision.check_guard_precision`, as in
        :func:`~galerkin.simulate`), ``method="structured"`` where the
        structured method does not apply (use ``"auto"``, which falls back to
        ``"dense"``), :class:`~galerkin.cost.LongRunError` and
        :class:`~galerkin.memory.LargeRunError`.

    Examples
    --------
    >>> report = stability()                       # the paper's model
    >>> report.stable, round(report.state((1, 1)).max_real_part, 2)
    (True, -1.36)
    """
    scenario = paper_scenario() if scenario is None else scenario
    if not isinstance(scenario, Scenario):
        raise ParameterError("scenario", scenario, "a galerkin.scenario.Scenario")
    separation = flag("separation", separation)
    shapes = flag("shapes", shapes)
    progress = flag("progress", progress)
    allow_long = flag("allow_long", allow_long)
    allow_large = flag("allow_large", allow_large)
    if method not in METHODS:
        raise ParameterError("method", method, "one of " + ", ".join(METHODS))
    road_model = build_road(scenario, road, **road_options)
    system = CoupledSystem(scenario, road_model, separation=separation, tyre_reading=tyre_reading)
    estimate = analysis_estimate(system, method, shapes)
    size_name, size = next(((name, road_model.description[name]) for name in ("modes", "elements")
                            if name in road_model.description), (None, None))
    check_run_cost(estimate, scenario, size_name, size, allow_long=allow_long)
    check_run_memory(analysis_memory(system, method), scenario, size_name, size,
                     available=available_memory(), allow_large=allow_large)
    check_guard_precision(system)
    phases = RunPhases(estimate.phases, shown(estimate.total, progress))
    with phases.phase("stability", f"stability analysis of {road_model.name}: "
                                   f"{len(system.states)} contact state(s), "
                                   f"{2 * system.size} eigenvalues each"):
        return analyse_stability(system, method=method, shapes=shapes, tolerance=tolerance)


def analysis_estimate(system, method="auto", shapes=True):
    """The :class:`~galerkin.cost.CostEstimate` of :func:`analyse_stability` (one phase,
    ``"stability"``; the dense method taken as the structured one's cost where
    it is chosen only as a fallback)."""
    size, states = system.road.size, len(system.states)
    seconds = stability_seconds(size, states, is_diagonal(system.road), dense=method == "dense")
    if shapes:
        seconds += states * shape_seconds(system)
    return CostEstimate(phases={"stability": seconds},
                        sizes={"road_coordinates": size, "states": states, "method": method})


__all__ = ["GROWTH_TOLERANCE", "analyse_stability", "stability"]
