"""Work-precision: error in the contact-loss time against wall time.

The figure of issue "Speed": the paper's fixed-step procedure at several
steps, ``solve_ivp`` (DOP853 and Radau, terminal events with restart at every
switch and every road-slope kink) at several tolerances, and this project's
integrators, on the paper's example. Wall times depend on the machine; the
errors do not. The ratios against ``solve_ivp`` and the paper's procedure are
measured by ``benchmarks/run.py``.
"""

from __future__ import annotations

import time

from galerkin.scenario import paper_scenario

from .benchmark import (EVENT_LABEL, PAPER_LABEL, draw_work_precision, solve_ivp_label,
                        work_precision)
from .study import Check, Figure, Section, Table, merge_sections

DURATION = 1.5
"""s: every separation of the example ends by 1.13 s; 1.5 s keeps all of them."""


def measurements_section(data):
    """The work-precision points as a table, the paragraph and the raw data."""
    rows = [[label, seconds, error] for label, points in data["points"].items()
            for seconds, error in sorted(points)]
    table = Table("speed_work_precision", "Error in the contact-loss time against wall time "
                  "(paper's example to t = 1.5 s, one core)", ["method", "wall_time_s",
                                                               "contact_loss_error_s"], rows,
                  note="Reference: exact propagation on a 4x finer internal grid. Times are "
                       "this machine's; see benchmarks/run.py for the ratios.")
    text = ("Error in the total contact-loss time against wall time, every method on the same "
            "assembled model (`verification/benchmark.py`). The paper's procedure converges at "
            "first order; `solve_ivp` with terminal events reaches the reference only at tight "
            "tolerances; exact propagation with located switches is at round-off for the cost "
            "of one run.")
    return Section(text=text, tables=(table,),
                   data={"reference": data["reference"],
                         "points": {k: [list(p) for p in v] for k, v in data["points"].items()}})


def accuracy_section(scenario, data):
    """Checks: the event integrator, solve_ivp and the paper's procedure reach the reference."""
    points = data["points"]
    event = points[EVENT_LABEL][0][1]
    dop = min(error for _, error in points[solve_ivp_label("DOP853")])
    paper = [error for _, error in points[PAPER_LABEL]]
    return Section(checks=(
        Check("event integrator: contact-loss time error", event, 0.0, 1e-9, "s",
              "exact propagation with located switches (issue: 1e-9 s or better)"),
        Check("solve_ivp DOP853, tightest tolerance: contact-loss time error", dop, 0.0, 1e-6,
              "s", "an independent check of the reference: it converges to the same times"),
        Check("paper procedure: contact-loss time error at its finest step", paper[-1], 0.0,
              2 * scenario.run.time_step, "s", "first order: at most about two steps"),
    ))


def figure_section(data):
    """The work-precision diagram."""
    return Section(figures=(Figure(
        "work_precision.png", "Work-precision: error in the contact-loss time against wall "
        "time on the paper's example (to 1.5 s).", lambda f: draw_work_precision(f, data),
        (8.0, 5.0)),))


def speed_study(quick=False):
    """Work-precision data and figure for the paper's example."""
    started = time.perf_counter()
    scenario = paper_scenario().replace(duration=DURATION)
    data = work_precision(scenario, quick=quick)
    result = merge_sections("speed", "Work-precision of the integrators", [
        measurements_section(data), accuracy_section(scenario, data), figure_section(data)])
    result.seconds = time.perf_counter() - started
    return result
