"""One run of a sweep: a point of the design in, one row of summary quantities out.

A run that fails - a bad parameter, an unstable discretisation, chattering,
or any other named error of the solver - is a row with ``status = "failed"``
and the error, not the end of the sweep. The summary quantities are
deterministic; only ``wall_time_s`` is not.

>>> from galerkin.scenario import paper_scenario
>>> row = run_point(paper_scenario().replace(duration=1.2), {}, {})
>>> row["status"], round(row["left_contact_loss_time_s"], 6)
('ok', 0.057027)
"""

from __future__ import annotations

import math
import time

import numpy as np

from ..errors import ChatteringError, ParameterError
from ..road_profile import WHEELS
from .spec import INTEGER_OPTIONS

SUMMARY_COLUMNS = (
    "left_contact_loss_time_s", "right_contact_loss_time_s",
    "left_separations", "right_separations", "switches", "first_separation_time_s",
    "left_peak_tyre_force_N", "left_peak_tyre_force_time_s",
    "right_peak_tyre_force_N", "right_peak_tyre_force_time_s",
    "peak_body_acceleration_m_s2", "peak_body_acceleration_time_s",
    "left_least_verifying_value_N", "right_least_verifying_value_N",
)
"""Summary quantities of a run (NaN where undefined, e.g. no separation)."""

STATUS_COLUMNS = ("status", "error", "wall_time_s")

def summary_row(result):
    """The summary quantities of a :class:`~galerkin.result.SimulationResult`."""
    forces, body = result.tyre_forces, np.abs(result.body_acceleration)
    row = {}
    for j, wheel in enumerate(WHEELS):
        row[f"{wheel}_contact_loss_time_s"] = result.contact_loss_time[wheel]
        row[f"{wheel}_separations"] = len(result.separation_intervals[j])
        k = int(np.argmax(forces[:, j]))
        row[f"{wheel}_peak_tyre_force_N"] = float(forces[k, j])
        row[f"{wheel}_peak_tyre_force_time_s"] = float(result.times[k])
        row[f"{wheel}_least_verifying_value_N"] = float(result.verifying_values[:, j].min())
    k = int(np.argmax(body))
    row["peak_body_acceleration_m_s2"] = float(body[k])
    row["peak_body_acceleration_time_s"] = float(result.times[k])
    row["switches"] = len(result.switches)
    first = result.first_separation_time
    row["first_separation_time_s"] = math.nan if first is None else first
    return {name: row[name] for name in SUMMARY_COLUMNS}


def uses_summary_mode():
    """True when :func:`galerkin.simulate` offers ``record="summary"`` (no histories)."""
    import inspect

    from .. import simulate

    return "record" in inspect.signature(simulate).parameters


def split_point(point):
    """``(scenario changes, simulate options)`` of a design point."""
    changes = {k: v for k, v in point.items() if k not in INTEGER_OPTIONS}
    options = {k: int(v) for k, v in point.items() if k in INTEGER_OPTIONS}
    return changes, options


def run_point(scenario, options, point):
    """Run the design point ``point`` on ``scenario``.

    Parameters
    ----------
    scenario : Scenario
        The sweep's base scenario with its common changes.
    options : dict
        Keyword arguments of :func:`galerkin.simulate` common to every run.
    point : dict
        The varied values of this run.

    Returns
    -------
    dict
        :data:`SUMMARY_COLUMNS` and :data:`STATUS_COLUMNS`.
    """
    from .. import simulate
    from ..stability import UnstableDiscretisationError

    started = time.perf_counter()
    varied_changes, varied_options = split_point(point)
    try:
        arguments = {**options, **varied_options}
        if uses_summary_mode():
            summary = simulate(scenario.replace(**varied_changes), record="summary", **arguments)
            row = dict(summary.row(), status="ok", error="")
        else:
            result = simulate(scenario.replace(**varied_changes), **arguments)
            row = dict(summary_row(result), status="ok", error="")
    except (ParameterError, ChatteringError, UnstableDiscretisationError) as error:
        row = dict(dict.fromkeys(SUMMARY_COLUMNS, math.nan), status="failed",
                   error=f"{type(error).__name__}: {error}")
    row["wall_time_s"] = time.perf_counter() - started
    return row
