"""Speed measurements: the project's integrators against what a user would run.

Used by ``benchmarks/run.py`` (ratios, cost versus size) and by the report's
work-precision study. Timings are wall-clock, best of ``repeat`` runs in this
process; ratios measured in one run on one machine are comparable, absolute
numbers are not.

The user-style reference is :func:`verification.references.solve_ivp_reference`:
``scipy.integrate.solve_ivp`` on the first-order form of the same assembled
system, with terminal events on the verifying values, a restart in the new
contact state at every event and a restart at every road-slope kink - how one
would write it with SciPy alone. It records the state at every output instant,
as the integrators do, so that the timings compare the same work.
"""

from __future__ import annotations

import time

import numpy as np

from galerkin import simulate
from galerkin.threads import single_threaded_blas

from .references import solve_ivp_reference

PAPER_LABEL = "paper procedure (Newmark, lagged state)"
IMPLICIT_LABEL = "event-implicit (generalized-alpha)"
EVENT_LABEL = "event (exact propagation)"


def solve_ivp_label(method):
    """Work-precision label of ``solve_ivp`` with ``method`` (e.g. ``"DOP853"``)."""
    return f"solve_ivp {method} with events"


def best_time(function, repeat=3):
    """Smallest wall time (s) of ``repeat`` calls, and the last return value."""
    best, value = np.inf, None
    for _ in range(repeat):
        started = time.perf_counter()
        value = function()
        best = min(best, time.perf_counter() - started)
    return best, value


def contact_loss_error(candidate, reference):
    """Largest error of the per-wheel contact-loss times, s."""
    return max(abs(candidate[w] - reference[w]) for w in ("left", "right"))


def _time_steps(quick):
    """Output steps of the fixed-step integrators, s."""
    return (4e-4, 2e-4, 1e-4) if quick else (8e-4, 4e-4, 2e-4, 1e-4, 5e-5, 2.5e-5)


def _tolerances(quick):
    """``(method, rtol)`` pairs of the ``solve_ivp`` runs, in report order."""
    tolerances = (1e-4, 1e-6, 1e-8) if quick else (1e-4, 1e-6, 1e-8, 1e-10)
    # Radau at tighter tolerances takes minutes here
    return [(method, rtol) for rtol in tolerances for method in ("DOP853", "Radau")
            if not (method == "Radau" and rtol < 1e-8)]


def _candidates(scenario, quick):
    """``(label, run)`` of every work-precision point, in report order.

    ``run()`` returns the per-wheel contact-loss times, s.
    """
    candidates = []
    for dt in _time_steps(quick):
        scaled = scenario.replace(time_step=dt)
        candidates.append((PAPER_LABEL, lambda s=scaled: simulate(
            s, integrator="paper").contact_loss_time))
        candidates.append((IMPLICIT_LABEL, lambda s=scaled: simulate(
            s, integrator="event-implicit").contact_loss_time))
    for method, rtol in _tolerances(quick):
        candidates.append((solve_ivp_label(method), lambda m=method, r=rtol: solve_ivp_reference(
            scenario, method=m, rtol=r, atol=r * 1e-2, record_outputs=True).contact_loss_time))
    candidates.append((EVENT_LABEL, lambda: simulate(scenario).contact_loss_time))
    return candidates


def work_precision(scenario, quick=False, repeat=1):
    """Error in the contact-loss time against wall time for each method.

    Returns
    -------
    dict
        ``"points"``: ``{method label: [(seconds, error_s), ...]}`` (errors
        floored at 1e-16 s for the log axes), and ``"reference"``: the
        contact-loss times they are measured against (the exact propagation
        on a 4x finer internal grid), s.
    """
    reference = simulate(scenario, substeps=4).contact_loss_time
    points = {}
    for label, run in _candidates(scenario, quick):
        with single_threaded_blas():
            seconds, loss = best_time(run, repeat)
        points.setdefault(label, []).append(
            (seconds, max(contact_loss_error(loss, reference), 1e-16)))
    return {"reference": reference, "points": points}


def draw_work_precision(figure, data):
    """Log-log work-precision diagram on a matplotlib Figure."""
    axes = figure.subplots()
    markers = iter("osD^v<>x+")
    for label, points in data["points"].items():
        seconds, errors = zip(*sorted(points))
        axes.loglog(seconds, errors, marker=next(markers), label=label)
    axes.set_xlabel("wall time, s")
    axes.set_ylabel("error in the contact-loss time, s")
    axes.grid(True, which="both", alpha=0.3)
    axes.legend(fontsize=8)
    figure.tight_layout()
