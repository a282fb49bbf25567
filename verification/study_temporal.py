"""Temporal convergence of the three integrators on the paper's example.

The road is the paper's: Galerkin, odd basis, N = 5 (Sec. 4). Three
integrators (:data:`galerkin.integrators.METHODS`) are run at several time
steps ``dt`` (s; the output interval and, for the fixed-step methods, the
step):

``"event"``
    Exact propagation between road-slope jumps and located switches. It is
    the reference: its switch instants must not depend on ``dt`` at all.
``"event-implicit"``
    Generalized-alpha (``rho_inf = 1``, its default) with located switches:
    second order.
``"paper"``
    The paper's fixed-step Newmark procedure (Sec. 3.4) with the contact
    state lagged by one step: a switch is known only at the first grid
    instant after it, so switch instants and contact-loss times carry an
    O(dt) error.

Grid phase, and how the study removes it
----------------------------------------
The error of a lagged switch instant is the distance from the true instant
to the next grid point - between 0 and ``dt``, depending on where the instant
falls between grid points. One run per ``dt`` therefore gives a pseudo-random
error coefficient. Two measures make the dependence on ``dt`` visible:

* **Switch instants: grid-phase averaging.** The whole example is translated
  in time: the bump start ``t_0`` is moved by ``phi dt`` for ``M`` phases
  ``phi = k / M``. The vehicle rests in its static state until the first
  bump, so the exact solution is the same, shifted by ``phi dt``; only the
  position of the events on the time grid changes. The RMS of the lags over
  the phases and the switches is a smooth function of ``dt``.
* **Contact-loss times: interval-aligned steps.** A contact-loss time found
  by a lagged detector is a whole number of steps; its error is the distance
  of ``T_loss / dt`` to that integer, and *translating* the example moves both
  ends of the interval together, so phase averaging does not remove its
  dependence on ``frac(T_loss / dt)``. For steps ``dt = T_loss / (m + 1/2)``
  the distance is exactly half a step whatever the phase: the error is
  ``+-dt/2`` exactly if the grid quantisation is the only error source (a
  trajectory shift of more than half a step would show as ``3 dt / 2``). The
  order is fitted over such steps, one set per wheel; the errors at the
  nominal steps are reported too.

The runs cover ``[0, DURATION]`` (every switch of the example happens
before 1.14 s); the paper's ``dt = 1e-4`` s result is also computed on the
full 5-s run, and a check compares the two.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np
from galerkin.threads import single_threaded_blas

from galerkin import simulate
from galerkin.scenario import paper_scenario

from .convergence import fitted_order, observed_order_pairwise
from .study import Check, Figure, StudyResult, Table

MODES, BASIS = 5, "odd"
"""The paper's road discretisation."""

DURATION = 1.2
"""End of the convergence runs, s: after the last switch (1.13 s, the left
wheel landing at the end of its bump) and every road-slope jump."""

PAPER_STEP = 1.0e-4
"""The paper's time step, s."""

EVENT_INVARIANCE_BAND = 1e-10
"""s. Exact propagation: switch instants (after removing the shift) may differ
between time steps only by round-off (measured ~1e-14 s)."""


@dataclass(frozen=True)
class Plan:
    """Time steps of one run of the study.

    Attributes
    ----------
    paper_steps : tuple of float
        Nominal steps of the paper's procedure, s (each at every phase).
    phases : int
        ``M``: grid phases ``phi = k / M``, ``k = 0..M-1``.
    aligned_steps : tuple of float
        Nominal steps near which the interval-aligned steps are chosen, s.
    implicit_steps : tuple of float
        Steps of the generalized-alpha integrator (phase 0), s.
    """

    paper_steps: tuple
    phases: int
    aligned_steps: tuple
    implicit_steps: tuple


def _halvings(largest, count):
    """``count`` steps from ``largest`` down by factors of sqrt(2), s."""
    return tuple(float(largest * 2.0 ** (-k / 2.0)) for k in range(count))


QUICK = Plan(paper_steps=_halvings(1.6e-3, 7), phases=4,
             aligned_steps=(1.6e-3, 8e-4, 4e-4, 2e-4), implicit_steps=(4e-4, 2e-4, 1e-4))
FULL = Plan(paper_steps=_halvings(1.6e-3, 11), phases=8,
            aligned_steps=(1.6e-3, 8e-4, 4e-4, 2e-4, 1e-4, 5e-5),
            implicit_steps=(8e-4, 4e-4, 2e-4, 1e-4, 5e-5, 2.5e-5))

WHEELS = ("left", "right")


def shifted_scenario(step, phase, duration=DURATION):
    """The paper's example with time step ``step`` (s) and the bumps delayed by ``phase * step``."""
    base = paper_scenario()
    return base.replace(duration=duration, time_step=step,
                        **{"profile.start_time": base.profile.start_time + phase * step})


def run(scenario, integrator, **options):
    """Simulate with the paper's road and return what the study needs.

    Returns
    -------
    dict
        ``switch_times`` (s), ``sequence`` ``[(wheel, contact)]``,
        ``contact_loss`` (s, per wheel), ``forces`` (K, 2) N, ``bounce`` (K,) m.
    """
    result = simulate(scenario, modes=MODES, basis=BASIS, integrator=integrator, **options)
    return {"switch_times": np.array([s.time for s in result.switches]),
            "sequence": [(s.wheel, s.contact) for s in result.switches],
            "contact_loss": np.array([result.contact_loss_time[w] for w in WHEELS]),
            "forces": result.tyre_forces, "bounce": result.coordinates[:, 0],
            "settings": result.integrator}


def _orders_row(steps, errors):
    """Pairwise orders aligned with ``steps`` (None first and where undefined)."""
    orders = [None]
    for i in range(1, len(steps)):
        if errors[i - 1] > 0 and errors[i] > 0:
            orders.append(float(observed_order_pairwise(steps[i - 1:i + 1],
                                                        errors[i - 1:i + 1])[0]))
        else:
            orders.append(None)
    return orders


def temporal_study(quick=False):
    """Temporal convergence of the event, event-implicit and paper integrators.

    Parameters
    ----------
    quick : bool
        Fewer time steps and phases (about 15 s on two shared cores instead of
        about a minute).

    Returns
    -------
    StudyResult
    """
    started = time.perf_counter()
    with single_threaded_blas():
        result = _temporal_study(QUICK if quick else FULL, quick)
    result.seconds = time.perf_counter() - started
    return result


def aligned_step(loss_time, nominal):
    """A step close to ``nominal`` (s) that fits ``m + 1/2`` times into ``loss_time`` (s).

    ``m = floor(loss_time / nominal)``, so the step differs from ``nominal`` by
    less than a factor ``(m + 1) / (m + 1/2)``.
    """
    count = math.floor(loss_time / nominal)
    return loss_time / (count + 0.5)


def _temporal_study(plan, quick):
    checks, tables, figures, data = [], [], [], {"quick": quick}
    reference = run(shifted_scenario(PAPER_STEP, 0.0), "event")
    ref_times, ref_sequence = reference["switch_times"], reference["sequence"]
    ref_loss = reference["contact_loss"]
    phases = np.arange(plan.phases) / plan.phases
    event_drift, mismatches = 0.0, 0

    def event_check(exact, shift):
        """Largest distance of the event run's switches from the shifted reference."""
        if exact["sequence"] != ref_sequence:
            return math.inf
        return float(np.max(np.abs(exact["switch_times"] - (ref_times + shift))))

    # ---- paper procedure and event integrator at every nominal step and phase ------------
    paper_steps = np.array(plan.paper_steps)
    lags = np.full((paper_steps.size, phases.size, ref_times.size), np.nan)
    loss_errors = np.full((paper_steps.size, phases.size, 2), np.nan)
    force_errors = np.zeros((paper_steps.size, phases.size))
    bounce_errors = np.zeros((paper_steps.size, phases.size))
    for i, step in enumerate(paper_steps):
        for k, phase in enumerate(phases):
            scenario = shifted_scenario(step, phase)
            exact = run(scenario, "event")
            lagged = run(scenario, "paper")
            event_drift = max(event_drift, event_check(exact, phase * step))
            if lagged["sequence"] == ref_sequence:
                lags[i, k] = lagged["switch_times"] - exact["switch_times"]
            else:
                mismatches += 1
            loss_errors[i, k] = lagged["contact_loss"] - ref_loss
            force_errors[i, k] = np.abs(lagged["forces"] - exact["forces"]).max()
            bounce_errors[i, k] = np.abs(lagged["bounce"] - exact["bounce"]).max()
    switch_rms = np.sqrt(np.nanmean(lags**2, axis=(1, 2)))
    loss_rms = np.sqrt(np.nanmean(loss_errors**2, axis=1))  # (steps, 2)
    loss_fraction = (ref_loss[None, :] / paper_steps[:, None]) % 1.0
    force_mean = force_errors.mean(axis=1)
    bounce_mean = bounce_errors.mean(axis=1)
    normalised_lags = lags / paper_steps[:, None, None]
    max_loss_ratio = float(np.nanmax(np.abs(loss_errors) / paper_steps[:, None, None]))
    fits = {"switch": fitted_order(paper_steps, switch_rms).order,
            "loss_left_nominal": fitted_order(paper_steps, loss_rms[:, 0]).order,
            "loss_right_nominal": fitted_order(paper_steps, loss_rms[:, 1]).order,
            "force": fitted_order(paper_steps, force_mean).order,
            "bounce": fitted_order(paper_steps, bounce_mean).order}
    phase0_switch = np.nanmax(np.abs(lags[:, 0]), axis=1)
    single_switch_fit = fitted_order(paper_steps, phase0_switch).order
    orders = {"switch": _orders_row(paper_steps, switch_rms),
              "force": _orders_row(paper_steps, force_mean)}
    rows = []
    for i, step in enumerate(paper_steps):
        rows.append([float(step), float(switch_rms[i]), orders["switch"][i],
                     float(phase0_switch[i]), float(np.nanmin(normalised_lags[i])),
                     float(np.nanmax(normalised_lags[i])), float(loss_rms[i, 0]),
                     float(loss_fraction[i, 0]), float(loss_rms[i, 1]),
                     float(loss_fraction[i, 1]), float(force_mean[i]), orders["force"][i],
                     float(bounce_mean[i])])
    tables.append(Table(
        "temporal_paper",
        f"Paper's procedure (Sec. 3.4) against exact propagation, t <= {DURATION:g} s, "
        f"{phases.size} grid phases per step",
        ["dt, s", "switch-instant lag, RMS over phases and switches, s", "order",
         "max abs(lag), paper's t_0 only, s", "min lag / dt", "max lag / dt",
         "contact-loss error left, RMS over phases, s", "frac(T_loss,left / dt)",
         "contact-loss error right, RMS over phases, s", "frac(T_loss,right / dt)",
         "max abs(tyre-force error), mean over phases, N", "order",
         "max abs(body-bounce error), mean over phases, m"], rows,
        note=f"Fitted orders over all steps: switch instants {fits['switch']:.3f} "
             f"(paper's t_0 only: {single_switch_fit:.3f}), tyre-force history "
             f"{fits['force']:.3f}, body bounce {fits['bounce']:.3f}; contact-loss times at "
             f"these nominal steps {fits['loss_left_nominal']:.3f} (left) and "
             f"{fits['loss_right_nominal']:.3f} (right) - not an order: the RMS over phases "
             "is ~dt sqrt(f (1 - f)) with f = frac(T_loss / dt), which jumps between steps. "
             "The lag of a switch is the paper's instant minus the exact one."))

    # ---- contact-loss times on interval-aligned steps ----------------------------------
    aligned = {}
    quantisation = 0.0
    for j, wheel in enumerate(WHEELS):
        steps = np.array([aligned_step(ref_loss[j], nominal) for nominal in plan.aligned_steps])
        errors = []
        for step in steps:
            scenario = shifted_scenario(step, 0.0)
            lagged = run(scenario, "paper")
            event_drift = max(event_drift, event_check(run(scenario, "event"), 0.0))
            error = float(lagged["contact_loss"][j] - ref_loss[j])
            errors.append(error)
            quantisation = max(quantisation, abs(abs(error) / (0.5 * step) - 1.0))
        errors = np.array(errors)
        aligned[wheel] = {"steps": steps, "errors": errors,
                          "fit": fitted_order(steps, np.abs(errors)).order,
                          "orders": _orders_row(steps, np.abs(errors))}
    rows = []
    for j, wheel in enumerate(WHEELS):
        entry = aligned[wheel]
        for step, error, order in zip(entry["steps"], entry["errors"], entry["orders"]):
            rows.append([wheel, float(step), float(ref_loss[j] / step), float(error),
                         float(error / step), order])
    tables.append(Table(
        "temporal_paper_aligned",
        "Paper's procedure: contact-loss-time errors on interval-aligned steps "
        "(T_loss / dt = m + 1/2)",
        ["wheel", "dt, s", "T_loss / dt", "contact-loss error, s", "error / dt",
         "pairwise order"], rows,
        note=f"Fitted orders: left {aligned['left']['fit']:.4f}, right "
             f"{aligned['right']['fit']:.4f}. |error| = dt/2 means the error is the grid "
             "quantisation of the interval and nothing else."))
    data["paper"] = {"steps_s": paper_steps.tolist(), "phases": phases.tolist(),
                     "lags_s": lags.tolist(), "contact_loss_errors_s": loss_errors.tolist(),
                     "tyre_force_errors_N": force_errors.tolist(),
                     "body_bounce_errors_m": bounce_errors.tolist(), "fitted_orders": fits,
                     "aligned": {w: {"steps_s": a["steps"].tolist(),
                                     "errors_s": a["errors"].tolist(), "order": a["fit"]}
                                 for w, a in aligned.items()}}

    # ---- generalized-alpha -------------------------------------------------------------------
    implicit_steps = np.array(plan.implicit_steps)
    implicit_switch, implicit_force, implicit_kink, implicit_mismatch = [], [], [], 0
    kinks = np.array(paper_scenario().profile.kink_times())
    at_kink = np.array([np.min(np.abs(kinks - t)) < 1e-9 for t in ref_times])
    for step in implicit_steps:
        scenario = shifted_scenario(step, 0.0)
        exact = run(scenario, "event")
        event_drift = max(event_drift, event_check(exact, 0.0))
        implicit = run(scenario, "event-implicit")
        if implicit["sequence"] == ref_sequence:
            error = np.abs(implicit["switch_times"] - exact["switch_times"])
            implicit_switch.append(float(error[~at_kink].max()))
            implicit_kink.append(float(error[at_kink].max()) if at_kink.any() else 0.0)
        else:
            implicit_mismatch += 1
            implicit_switch.append(math.nan)
            implicit_kink.append(math.nan)
        implicit_force.append(float(np.abs(implicit["forces"] - exact["forces"]).max()))
    implicit_switch, implicit_force = np.array(implicit_switch), np.array(implicit_force)
    finite = np.isfinite(implicit_switch)
    implicit_fits = {"switch": (fitted_order(implicit_steps[finite], implicit_switch[finite]).order
                                if np.count_nonzero(finite) >= 2 else math.nan),
                     "force": fitted_order(implicit_steps, implicit_force).order}
    implicit_orders = {"switch": _orders_row(implicit_steps, implicit_switch),
                       "force": _orders_row(implicit_steps, implicit_force)}
    tables.append(Table(
        "temporal_implicit",
        "Generalized-alpha with located switches (rho_inf = 1) against exact propagation, "
        f"t <= {DURATION:g} s",
        ["dt, s", "max abs(switch-instant error) (switches between road kinks), s", "order",
         "switch at a road kink: abs(error), s", "max abs(tyre-force error), N", "order"],
        [[float(s), float(e), o, float(kink), float(f), of] for s, e, o, kink, f, of in
         zip(implicit_steps, implicit_switch, implicit_orders["switch"], implicit_kink,
             implicit_force, implicit_orders["force"])],
        note=f"Fitted orders: switch instants {implicit_fits['switch']:.3f}, tyre-force "
             f"history {implicit_fits['force']:.3f}. Steps stop at road-slope jumps, so a "
             "switch there (the left wheel landing at the end of its bump) is exact."))
    data["implicit"] = {"steps_s": implicit_steps.tolist(),
                        "switch_errors_s": implicit_switch.tolist(),
                        "kink_switch_errors_s": implicit_kink,
                        "tyre_force_errors_N": implicit_force.tolist(),
                        "fitted_orders": implicit_fits}

    # ---- the paper's example as published: dt = 1e-4 s, 5 s --------------------------------
    published = paper_scenario()
    paper_full = run(published, "paper")
    exact_full = run(published, "event")
    window_run = run(shifted_scenario(PAPER_STEP, 0.0), "paper")
    window_difference = (float(np.max(np.abs(window_run["contact_loss"]
                                             - paper_full["contact_loss"])))
                         if window_run["sequence"] == paper_full["sequence"] else math.inf)
    loss_rows = []
    for j, wheel in enumerate(WHEELS):
        difference = paper_full["contact_loss"][j] - exact_full["contact_loss"][j]
        fraction = (exact_full["contact_loss"][j] / PAPER_STEP) % 1.0
        loss_rows.append([wheel, float(paper_full["contact_loss"][j]),
                          float(exact_full["contact_loss"][j]), float(difference),
                          float(difference / PAPER_STEP), float(fraction),
                          float(PAPER_STEP * math.sqrt(fraction * (1.0 - fraction)))])
    tables.append(Table(
        "temporal_paper_step",
        f"Contact-loss times of the paper's example (5 s) with the paper's procedure at "
        f"dt = {PAPER_STEP:g} s, against exact propagation",
        ["wheel", "paper's procedure, s", "exact, s", "difference, s", "difference / dt",
         "f = frac(T_loss / dt)", "RMS over a uniform grid phase, dt sqrt(f (1-f)), s"],
        loss_rows,
        note="The paper's contact-loss time is a whole number of steps: the difference is "
             "-f dt or (1 - f) dt depending on where the interval falls on the grid; the "
             "last column is its RMS over a uniformly distributed grid phase."))
    switch_rows = []
    if paper_full["sequence"] == exact_full["sequence"]:
        for (wheel, contact), t_paper, t_exact in zip(exact_full["sequence"],
                                                      paper_full["switch_times"],
                                                      exact_full["switch_times"]):
            switch_rows.append([WHEELS[wheel], "lands" if contact else "lifts off",
                                float(t_exact), float(t_paper), float(t_paper - t_exact),
                                float((t_paper - t_exact) / PAPER_STEP)])
    tables.append(Table(
        "temporal_paper_step_switches",
        f"Switch instants of the paper's example, paper's procedure at dt = {PAPER_STEP:g} s",
        ["wheel", "switch", "exact instant, s", "paper's procedure, s", "lag, s", "lag / dt"],
        switch_rows))
    data["paper_step"] = {"paper_contact_loss_s": paper_full["contact_loss"].tolist(),
                          "exact_contact_loss_s": exact_full["contact_loss"].tolist(),
                          "paper_switches_s": paper_full["switch_times"].tolist(),
                          "exact_switches_s": exact_full["switch_times"].tolist()}

    # ---- checks ---------------------------------------------------------------------------
    published_error = float(np.max(np.abs(paper_full["contact_loss"]
                                          - exact_full["contact_loss"])))
    checks += [
        Check("event: switch instants independent of dt and grid phase (max |t - phi dt - "
              "t_ref|)", event_drift, 0.0, EVENT_INVARIANCE_BAND, "s",
              note="exact propagation and root finding on the exact solution: round-off "
                   "only (inf: a different switch sequence)"),
        Check("paper: runs whose switch sequence differs from the exact one", mismatches, 0, 0,
              note="every step and phase must find the same four switches"),
        Check("paper: smallest lag / dt", float(np.nanmin(normalised_lags)), -0.5, 0.0,
              note="a switch is detected at the first grid point after the discrete "
                   "crossing, which is itself O(dt) off (trajectory error); measured -0.21"),
        Check("paper: largest lag / dt", float(np.nanmax(normalised_lags)), 0.5, 1.5,
              note="at most one step plus the O(dt) trajectory shift; measured 1.09 (quick) "
                   "and 1.14 (full)"),
        Check("paper: switch-instant order (RMS over grid phases)", fits["switch"], 0.8, 1.2,
              note="lag ~ U dt with U in [0, 1): first order; with M phases the RMS carries "
                   "a lattice error ~1/M, hence the band; measured 0.97 (quick, M = 4) and "
                   "1.00 (full, M = 8)"),
        Check("paper: contact-loss-time order, left (interval-aligned steps)",
              aligned["left"]["fit"], 0.7, 1.3,
              note="first order: |error| = dt/2 on these steps (see the next check)"),
        Check("paper: contact-loss-time order, right (interval-aligned steps)",
              aligned["right"]["fit"], 0.7, 1.3, note="as for the left wheel"),
        Check("paper: contact-loss error on aligned steps, max ||error| / (dt/2) - 1|",
              quantisation, 0.0, 1e-6,
              note="the contact-loss error is the grid quantisation of the interval alone; "
                   "a trajectory shift beyond half a step would give 2"),
        Check("paper: max |contact-loss error| / dt, nominal steps and all phases",
              max_loss_ratio, 0.0, 1.5, note="a whole number of steps against T_loss: at most "
              "one step plus the trajectory shifts of its two ends (lags in [-0.21, 1.14] "
              "steps); measured 0.98 (quick) and 1.03 (full)"),
        Check("paper: tyre-force history order (max error, mean over phases)",
              fits["force"], 0.8, 1.2,
              note="lagged state, road sampled at step ends: first order; the max norm is "
                   "grid-phase sensitive too (pairwise orders 0.2-1.4), the fit over all "
                   "steps measured 0.91 (quick) and 0.96 (full)"),
        Check("event-implicit: switch-instant order", implicit_fits["switch"], 1.8, 2.2,
              note="generalized-alpha is second order and the switch is located on the cubic "
                   "Hermite interpolant of Qbar: second order; measured 1.98 (quick) and "
                   "1.95 (full; pairwise 1.75 from 8e-4 to 4e-4 s, then 1.96-2.00)"),
        Check("event-implicit: tyre-force history order", implicit_fits["force"], 1.8, 2.2,
              note="second order; measured 2.000 (pairwise 1.999-2.000)"),
        Check("event-implicit: runs whose switch sequence differs", implicit_mismatch, 0, 0,
              note="same four switches at every step"),
        Check(f"paper's example at dt = {PAPER_STEP:g} s: max |contact-loss-time error|",
              published_error, 0.0, PAPER_STEP, "s",
              note="a whole number of steps against the exact interval: within one step"),
        Check(f"5-s run vs {DURATION:g}-s window (paper, dt = {PAPER_STEP:g} s): contact-loss "
              "difference", window_difference, 0.0, 1e-12, "s",
              note="no switch after the window (inf: a different switch sequence)"),
    ]

    # ---- figure -----------------------------------------------------------------------------
    def draw(figure):
        times_axis, force_axis, lag_axis = figure.subplots(1, 3)
        times_axis.loglog(paper_steps, switch_rms, "ko-", label="paper: switch lag (RMS)")
        times_axis.loglog(paper_steps, phase0_switch, "k:", lw=0.8,
                          label="paper: max switch lag, t_0 only")
        for wheel, style in (("left", "bs-"), ("right", "r^-")):
            entry = aligned[wheel]
            times_axis.loglog(entry["steps"], np.abs(entry["errors"]), style,
                              label=f"paper: contact loss {wheel} (aligned steps)")
        times_axis.loglog(paper_steps, np.maximum(loss_rms[:, 0], 1e-12), "b:", lw=0.8,
                          label="paper: contact loss left (nominal steps, RMS)")
        times_axis.loglog(implicit_steps, implicit_switch, "gd-",
                          label="event-implicit: switch instants (max)")
        times_axis.loglog(paper_steps, paper_steps * switch_rms[0] / paper_steps[0], "k--",
                          lw=0.8, label="slope 1")
        times_axis.loglog(implicit_steps,
                          implicit_switch[0] * (implicit_steps / implicit_steps[0]) ** 2,
                          "g--", lw=0.8, label="slope 2")
        times_axis.text(0.03, 0.03, f"event: switch instants drift by at most {event_drift:.1e} s",
                        transform=times_axis.transAxes, fontsize=7, color="m")
        times_axis.set_xlabel("dt, s")
        times_axis.set_ylabel("error, s")
        times_axis.legend(fontsize=6)
        force_axis.loglog(paper_steps, force_mean, "ko-", label="paper (mean over phases)")
        force_axis.loglog(implicit_steps, implicit_force, "gd-", label="event-implicit")
        force_axis.loglog(paper_steps, force_mean[0] * paper_steps / paper_steps[0], "k--",
                          lw=0.8, label="slope 1")
        force_axis.loglog(implicit_steps,
                          implicit_force[0] * (implicit_steps / implicit_steps[0]) ** 2,
                          "g--", lw=0.8, label="slope 2")
        force_axis.set_xlabel("dt, s")
        force_axis.set_ylabel("max abs(tyre-force error), N")
        force_axis.legend(fontsize=7)
        for switch in range(ref_times.size):
            for k in range(phases.size):
                lag_axis.semilogx(paper_steps, normalised_lags[:, k, switch], ".",
                                  color=f"C{switch}",
                                  label=f"switch {switch + 1}" if k == 0 else None)
        lag_axis.axhline(0.0, color="0.5", lw=0.8)
        lag_axis.axhline(1.0, color="0.5", lw=0.8)
        lag_axis.set_xlabel("dt, s")
        lag_axis.set_ylabel("paper's switch lag / dt (all phases)")
        lag_axis.legend(fontsize=7)
        figure.tight_layout()

    figures.append(Figure(
        "temporal_convergence.png",
        "Time-step convergence on the paper's example (odd basis, N = 5): switch-instant and "
        "contact-loss errors (left), tyre-force history errors (middle), and the paper's "
        "switch lag in steps for every grid phase (right): a grid-phase lottery within one "
        "step.", draw, (14.0, 4.5)))

    text = _text(plan, quick, ref_times, phases, fits, single_switch_fit,
                 _orders_row(paper_steps, phase0_switch), normalised_lags,
                 aligned, quantisation, implicit_fits, implicit_switch, implicit_steps,
                 event_drift, loss_rows, max_loss_ratio,
                 reference["settings"]["omega_max_rad_s"])
    return StudyResult("temporal", "Temporal convergence of the integrators", text, tables,
                       figures, checks, data)


def _text(plan, quick, ref_times, phases, fits, single_switch_fit, single_pairwise,
          normalised_lags, aligned,
          quantisation, implicit_fits, implicit_switch, implicit_steps, event_drift,
          loss_rows, max_loss_ratio, omega_max):
    """The study's Markdown text, with every number taken from the computation."""
    steps = f"{min(plan.paper_steps):.3g} to {max(plan.paper_steps):.3g}"
    single_orders = [o for o in single_pairwise if o is not None]
    left, right = loss_rows
    return f"""
Time-step refinement on the paper's example (odd sine basis, N = 5, t <= {DURATION:g} s) for
the three integrators; the reference is the event integrator (exact propagation, switches
located by root finding on the exact solution).
{"Quick version: fewer steps and phases." if quick else ""}

**Event integrator.** Its {len(ref_times)} switch instants do not depend on dt: over every
step used ({steps} s and the aligned and implicit-study steps) and {phases.size} grid phases
they agree with the reference (after removing the applied time shift) to
{event_drift:.1e} s. The output step only samples the exact solution.

**The paper's procedure** takes each step with the contact state of the previous one, so a
switch is found at the first grid instant after it: over all steps and phases the lag lies
in [{np.nanmin(normalised_lags):.2f}, {np.nanmax(normalised_lags):.2f}] steps (the part outside
[0, 1] is the O(dt) shift of the discrete trajectory). Where the true instant falls between
grid points decides the lag, so single runs give erratic errors (on the paper's own t_0
alone the largest lag has pairwise orders from {min(single_orders):.2f} to
{max(single_orders):.2f}; fitted over all steps {single_switch_fit:.2f}). Translating the
example in time by phi dt, phi = k/{phases.size} (the exact solution only shifts), and taking
the RMS over phases
and switches gives a clean first order: {fits['switch']:.3f}. Contact-loss times are whole
numbers of steps; their error is -f dt or (1 - f) dt with f = frac(T_loss / dt), so it
depends on dt through f and translation cannot average it out (the RMS over phases at
the nominal steps gives meaningless "orders" {fits['loss_left_nominal']:.2f} and
{fits['loss_right_nominal']:.2f}). On steps with T_loss / dt = m + 1/2 the error is
+-dt/2 exactly (measured to {quantisation:.1e} relative): the contact-loss error of the
paper's procedure is the grid quantisation of the interval and nothing else, first order
(fitted {aligned['left']['fit']:.4f} left, {aligned['right']['fit']:.4f} right), never larger
than one step plus the trajectory shifts of its ends (largest |error| / dt over all
nominal runs: {max_loss_ratio:.2f}). The
tyre-force and body-bounce histories converge at first order too (fitted
{fits['force']:.3f} and {fits['bounce']:.3f}), because of the lagged state and the road
sampled at step ends.

**What dt = {PAPER_STEP:g} s leaves in the paper's contact-loss times** (5-s run): left
{left[1]:.6f} s against the exact {left[2]:.6f} s (difference {left[3]:+.2e} s =
{left[4]:+.2f} dt, f = {left[5]:.3f}); right {right[1]:.6f} s against {right[2]:.6f} s
({right[3]:+.2e} s = {right[4]:+.2f} dt, f = {right[5]:.3f}). Over a random grid phase the
typical (RMS) error would be {left[6]:.1e} s and {right[6]:.1e} s. Relative to the
contact-loss times this is {abs(left[3]) / left[2]:.1e} (left) and
{abs(right[3]) / right[2]:.1e} (right): the paper's step resolves these QoIs to within one
step, but its digits below 1e-4 s are not significant.

**Generalized-alpha with located switches** (rho_inf = 1): second order in the switch
instants (fitted {implicit_fits['switch']:.3f}; {implicit_switch[-1]:.1e} s at
dt = {implicit_steps[-1]:g} s) and in the tyre-force history (fitted
{implicit_fits['force']:.3f}); the switch at the end of the left bump coincides with a
road-slope jump, where the steps stop, and is exact. On this road (largest eigenvalue modulus
of the coupled system {omega_max:.0f} rad/s, so omega dt <= {omega_max * max(implicit_steps):.2f}
for every step used) the implicit integrator is an accurate alternative to exact propagation;
the spatial study shows that on road models with modes far above 1/dt it is not.
""".strip()
