"""The front end: :func:`simulate` runs one scenario and returns its result.

Before integrating, :func:`simulate` checks that the discretisation is
stable in every contact state the run can reach (:mod:`galerkin.stability`):
an unstable one raises :class:`UnstableDiscretisationError` unless
``allow_unstable=True``.
"""

from __future__ import annotations

import dataclasses
import inspect

from .errors import ParameterError
from .integrators import METHODS, Recorder, separation_intervals
from .result import SimulationResult
from .road_models import build_road, road_option_names
from .scenario import Scenario, paper_scenario
from .stability import (UnstableDiscretisationError, UnstableDiscretisationWarning,
                        check_discretisation)
from .static import static_state
from .summary import SimulationSummary, SummaryRecorder, check_record
from .system import CoupledSystem
from .threads import single_threaded_blas


def split_options(road, options):
    """Split keyword options into the road model's and the integrator's.

    An option goes to the road model when its builder accepts it
    (:func:`~galerkin.road_models.road_option_names`); every other option
    goes to the integrator, which rejects what it does not know.

    >>> split_options("galerkin", {"modes": 40, "substeps": 2})
    ({'modes': 40}, {'substeps': 2})
    """
    accepted = road_option_names(road)
    road_options = {k: v for k, v in options.items() if k in accepted}
    return road_options, {k: v for k, v in options.items() if k not in accepted}


def integrator_option_names(integrator):
    """Names of the options the integrator class ``integrator`` accepts."""
    parameters = list(inspect.signature(integrator.__init__).parameters)
    return [name for name in parameters if name not in ("self", "system", "initial", "progress")]


def simulate(scenario=None, *, road="galerkin", integrator="event", separation=True,
             full_history=None, progress=False, tyre_reading="centre",
             check_stability=True, allow_unstable=False, record="full", **options):
    """Simulate the half-car on the road from its static state.

    In the spirit of :func:`scipy.integrate.solve_ivp`: one call, a scenario
    and options in, a result object out.

    Parameters
    ----------
    scenario : Scenario, optional
        Defaults to the paper's example (:func:`~galerkin.scenario.paper_scenario`).
    road : str or RoadModel
        A registered road model (:data:`galerkin.road_models.ROAD_MODELS`:
        ``"galerkin"``, the sine-series road; ``"fem"``, the finite-element
        road; ``"rigid"``, Sec. 2.5b, ``w = 0``) or a road model built already.
    integrator : {"event", "event-implicit", "paper"}
        See :data:`galerkin.integrators.METHODS`. ``"event"`` on a sparse
        (finite-element) road selects ``"event-implicit"``: its spurious
        modes (up to 1e6-1e7 rad/s) make exact propagation of the whole
        system impractical; the settings record the substitution.
    separation : bool
        ``False`` keeps both wheels in contact (Sec. 2.5a).
    full_history : bool or None
        Keep the road coordinates' histories (default: for small models).
    progress : bool
        Show a progress line on stderr for long runs.
    tyre_reading : {"centre", "patch-mean"}
        How the tyre reads the road deflection: at the patch centre (the
        paper, default) or as the patch mean, weighted as the load is spread
        (energy-consistent, passive; :data:`galerkin.road_models.road_model.TYRE_READINGS`).
        Recorded in the result's road-model description.
    check_stability : bool
        Run the eigenvalue check of every reachable contact state before
        integrating (default; a few tenths of a millisecond for the Galerkin
        road at N = 5, see :mod:`galerkin.stability`).
    allow_unstable : bool
        Integrate an unstable discretisation anyway (for study), with an
        :class:`~galerkin.stability.UnstableDiscretisationWarning`.
    record : {"full", "summary"}
        ``"full"`` (default): the output histories, a :class:`SimulationResult`.
        ``"summary"``: only the summary quantities, a
        :class:`~galerkin.summary.SimulationSummary` (switches, separation
        intervals, contact-loss times, peaks on the output grid). The event
        integrator then forms no histories (its switch instants and peaks are
        bit-identical to the full run's); the other integrators run in full
        and reduce the result.
    **options
        The road model's options - for ``"galerkin"`` ``modes`` (``N``,
        default 5) and ``basis`` (``"odd"``, the paper's, or ``"full"``, the
        complete sine basis; MODEL_NOTES 2.1), for ``"fem"`` ``elements``
        (default :data:`fem_reference.road_model_fem.DEFAULT_ELEMENTS`) -
        and the integrator's (e.g. ``substeps`` for ``"event"``,
        ``spectral_radius`` for ``"event-implicit"``); see :func:`split_options`.

    Returns
    -------
    SimulationResult or SimulationSummary
        ``integrator["stability_check"]`` records the check.

    Raises
    ------
    UnstableDiscretisationError
        Some reachable contact state has an eigenvalue with a positive real
        part (and ``allow_unstable`` is False); the message names the state,
        the growth rate, the frequency and the road model's mesh or basis.
    """
    scenario = paper_scenario() if scenario is None else scenario
    if not isinstance(scenario, Scenario):
        raise ParameterError("scenario", scenario, "a galerkin.scenario.Scenario")
    if not isinstance(separation, bool):
        raise ParameterError("separation", separation, "True or False")
    if integrator not in METHODS:
        raise ParameterError("integrator", integrator, "one of " + ", ".join(METHODS))
    for name, flag in (("check_stability", check_stability), ("allow_unstable", allow_unstable)):
        if not isinstance(flag, bool):
            raise ParameterError(name, flag, "True or False")
    road_options, integrator_options = split_options(road, options)
    road_model = build_road(scenario, road, **road_options)
    road_model = dataclasses.replace(
        road_model, description=dict(road_model.description, tyre_reading=tyre_reading))
    system = CoupledSystem(scenario, road_model, separation=separation,
                           tyre_reading=tyre_reading)
    check = {"checked": False}
    if check_stability:
        report = check_discretisation(system, allow_unstable=allow_unstable)
        worst = report.worst
        check = {"checked": True, "stable": report.stable,
                 "max_real_part_1_s": worst.max_real_part, "worst_state": list(worst.state),
                 "worst_frequency_rad_s": worst.frequency,
                 "states": [list(entry.state) for entry in report.states],
                 "allowed_unstable": bool(allow_unstable and not report.stable)}
    initial = static_state(system)
    chosen = "event-implicit" if integrator == "event" and system.sparse else integrator
    allowed = integrator_option_names(METHODS[chosen])
    for name in sorted(integrator_options):
        if name not in allowed:
            raise ParameterError(
                name, integrator_options[name],
                f"an option of the {chosen!r} integrator ({', '.join(allowed) or 'none'})"
                + (f" or of road model {road!r} ({', '.join(sorted(road_option_names(road)))})"
                   if isinstance(road, str) else ""))
    stepper = METHODS[chosen](system, initial, progress=progress, **integrator_options)
    summary_only = check_record(record) == "summary"
    recorder = SummaryRecorder(system) if summary_only and getattr(
        stepper, "records_summary", False) else Recorder(system, full_history=full_history)
    # The integrators work with many small products; multithreaded BLAS only
    # adds overhead there (and slows them badly on a loaded machine).
    with single_threaded_blas():
        switches = stepper.run(recorder)
    settings = dict(stepper.settings(), requested=integrator, stability_check=check)
    if isinstance(recorder, SummaryRecorder):
        return recorder.summary(scenario, road_model, settings, initial, switches)
    result = SimulationResult(
        scenario=scenario, road=road_model, separation=system.separation,
        integrator=settings, static=initial, times=recorder.times,
        coordinates=recorder.coordinates, velocities=recorder.velocities,
        accelerations=recorder.accelerations, verifying_values=recorder.verifying,
        contact_states=recorder.state, road_deflection=recorder.road_deflection,
        tyre_deflection=recorder.tyre_deflection, switches=switches,
        separation_intervals=separation_intervals(switches, (1, 1), float(recorder.times[-1])),
    )
    return SimulationSummary.from_result(result) if summary_only else result


__all__ = ["simulate", "split_options", "integrator_option_names",
           "UnstableDiscretisationError", "UnstableDiscretisationWarning"]
