"""Calibrate the run-cost estimate: ``python benchmarks/cost_calibration.py [--out DIR] [--large]``.

Runs :func:`galerkin.simulate` on the paper's example over a range of road
models, sizes, integrators and durations, records the wall time of each
phase (:func:`galerkin.phases.recording`: stability check, static state,
integrator set-up, integration), fits the constants of the power laws of
:mod:`galerkin.cost` by least squares on relative errors, and compares the
estimate made with the fitted constants against every measured run. Writes
``cost_calibration.json`` (the constants, the runs, estimate/measured) to
``DIR`` (default ``benchmarks/results``); copy the constants into
:data:`galerkin.cost.CONSTANTS`. ``--large`` adds the issue's two long runs
(complete basis N = 5000 and the FE road with 4096 elements, 0.01 s each; and
N = 3200, 2048 elements, and N = 1200 with ``propagation="expm"``: about
8 minutes) to the fit; the committed constants are fitted with it.

One process, BLAS limited to one thread by :func:`galerkin.simulate`; each
point is run once (the machine is shared: the fit uses many points).
About 2 minutes without ``--large``. A phase's power law is fitted only to the
points where that phase took at least :data:`SIGNIFICANT_S` (shorter times are
the shared machine's noise).
"""

from __future__ import annotations

import argparse
import sys
import warnings
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import numpy as np  # noqa: E402

from galerkin import paper_scenario, simulate, stability  # noqa: E402
from galerkin.cost import CONSTANTS, PHASES, estimate_run, stability_seconds  # noqa: E402
from galerkin.integrators import METHODS  # noqa: E402
from halfcar.safe_files import write_json  # noqa: E402
from galerkin.phases import recording  # noqa: E402
from galerkin.road_models import build_road  # noqa: E402
from galerkin.system import CoupledSystem  # noqa: E402

SIGNIFICANT_S = 0.3
"""Shortest measured phase (s) a single-term power law is fitted to."""

DENSE_ANALYSIS = "fem, stability(method='dense')"
"""Label of the points that time the dense eigen-analysis of one contact state."""

DURATIONS = (0.6, 1.2)
"""Simulated seconds: the paper's example enters one contact state by 0.6 s
and three by 1.2 s (switches at 0.68, 0.84, 1.07 and 1.13 s)."""


def plan(large=False):
    """``[(label, road, options, durations)]`` of the runs to measure."""
    runs = []
    for modes in (20, 60, 100, 200, 400, 800, 1600):
        runs.append(("galerkin full, event", "galerkin",
                     {"basis": "full", "modes": modes}, DURATIONS))
    for modes in (150, 250):
        runs.append(("galerkin full, event, expm", "galerkin",
                     {"basis": "full", "modes": modes, "propagation": "expm"}, DURATIONS))
    runs.append(("galerkin full, event, expm", "galerkin",
                 {"basis": "full", "modes": 600, "propagation": "expm"}, (0.01, 0.6)))
    for modes in (5, 100, 400):
        runs.append(("galerkin full, event-implicit", "galerkin",
                     {"basis": "full", "modes": modes, "integrator": "event-implicit"}, (0.6,)))
        runs.append(("galerkin odd, paper", "galerkin",
                     {"basis": "odd", "modes": modes, "integrator": "paper"}, (0.6,)))
    for elements in (112, 256, 512, 1024):
        runs.append(("fem, event-implicit", "fem",
                     {"elements": elements, "tyre_reading": "patch-mean"}, (0.6,)))
    for integrator in ("event", "event-implicit", "paper"):
        runs.append((f"rigid, {integrator}", "rigid", {"integrator": integrator}, (0.6,)))
    for elements in (256, 512):  # dense QR at large sizes: stability(method="dense")
        runs.append((DENSE_ANALYSIS, "fem", {"elements": elements}, (0.6,)))
    if large:
        for modes in (3200, 5000):
            runs.append(("galerkin full, event", "galerkin",
                         {"basis": "full", "modes": modes, "allow_long": True}, (0.01,)))
        for elements in (2048, 4096):
            runs.append(("fem, event-implicit", "fem",
                         {"elements": elements, "allow_long": True}, (0.01,)))
        runs.append(("galerkin full, event, expm", "galerkin",
                     {"basis": "full", "modes": 1200, "propagation": "expm",
                      "allow_long": True}, (0.01,)))
    return runs


def measure(runs, progress=print):
    """One measured point per run and duration: sizes, measured and estimated phases."""
    points = []
    for label, road, options, durations in runs:
        for duration in durations:
            scenario = paper_scenario().replace(duration=duration)
            if label == DENSE_ANALYSIS:
                points.append(_dense_analysis_point(scenario, road, options))
                progress(f"  {label:34s} {_size_text(options):12s}: stability "
                         f"{points[-1]['measured_s']['stability']:8.3f}")
                continue
            with recording() as recorded, warnings.catch_warnings():
                warnings.simplefilter("ignore")
                result = simulate(scenario, road=road, **options)
            measured = recorded[0]
            settings = result.integrator
            entered = {tuple(state) for state in _states_entered(result)}
            point = {"label": label, "road": road, "options": {k: v for k, v in options.items()
                                                               if k != "allow_long"},
                     "duration_s": duration, "sizes": settings["cost_estimate"]["sizes"],
                     "states_entered": len(entered), "substeps": settings.get("substeps"),
                     "measured_s": measured, "measured_total_s": sum(measured.values())}
            points.append(point)
            progress(f"  {label:34s} {_size_text(options):12s} {duration:5.2f} s: "
                     + ", ".join(f"{k} {v:8.3f}" for k, v in measured.items()))
    return points


def _dense_analysis_point(scenario, road, options):
    """One contact state's dense QR (``stability(separation=False, method="dense")``)."""
    with recording() as recorded:
        report = stability(scenario, road=road, separation=False, method="dense", shapes=False,
                           **options)
    size = report.states[0].eigenvalue_count // 2 - 4
    return {"label": DENSE_ANALYSIS, "road": road, "options": dict(options), "duration_s": None,
            "sizes": {"road_coordinates": size, "states": 1}, "measured_s": recorded[0],
            "measured_total_s": sum(recorded[0].values())}


def _states_entered(result):
    state = [1, 1]
    seen = [tuple(state)]
    for switch in result.switches:
        state[switch.wheel] = switch.contact
        seen.append(tuple(state))
    return seen


def _size_text(options):
    for name in ("modes", "elements"):
        if name in options:
            return f"{name} {options[name]}"
    return ""


def _relative_lstsq(rows, targets):
    """Non-negative-ish least squares of ``rows @ x = targets`` on relative errors."""
    rows, targets = np.asarray(rows, float), np.asarray(targets, float)
    weights = 1.0 / np.maximum(targets, 1e-3)
    solution, *_ = np.linalg.lstsq(rows * weights[:, None], targets * weights, rcond=None)
    return np.maximum(solution, 0.0)


def _power_fit(points, measured, term):
    """``c`` minimising the relative error of ``c term(p) = measured(p)`` over the
    points whose measured time is at least :data:`SIGNIFICANT_S` (all, if none is)."""
    chosen = [p for p in points if measured(p) >= SIGNIFICANT_S] or points
    ratios = np.array([term(p) / measured(p) for p in chosen])
    return float(ratios.sum() / (ratios**2).sum())


def fit(points):
    """The constants of :data:`galerkin.cost.CONSTANTS` from the measured points."""
    constants = dict(CONSTANTS)

    def chosen(*labels):
        return [p for p in points if p["label"] in labels]

    constants["stability_per_state"] = float(np.median(
        [p["measured_s"]["stability"] / p["sizes"]["states"] for p in points
         if p["road"] == "rigid"]))

    def n(p):
        return p["sizes"]["road_coordinates"]

    def first(p):
        return 2 * (4 + n(p))

    # the calibration's runs are on roads of degree 2: the augmented matrix is f + 7
    # (galerkin.cost.RunSizes.augmented; f + 9 only on an enveloped road with curved features)

    galerkin = chosen("galerkin full, event", "galerkin full, event, expm",
                      "galerkin full, event-implicit", "galerkin odd, paper")
    constants["qr_per_f3"] = _power_fit(chosen(DENSE_ANALYSIS),
                                        lambda p: p["measured_s"]["stability"],
                                        lambda p: first(p) ** 3)
    large = [p for p in galerkin if first(p) > 200]
    constants["structured_per_n2"] = _power_fit(
        large, lambda p: p["measured_s"]["stability"], lambda p: p["sizes"]["states"] * n(p) ** 2)
    constants["dense_solve_per_d3"] = _power_fit(
        large, lambda p: p["measured_s"]["static"], lambda p: (4 + n(p)) ** 3)
    fem = chosen("fem, event-implicit")
    structured = constants["structured_per_n2"]
    constants["road_modes_per_n3"] = _power_fit(
        [p for p in fem if n(p) >= 1000],
        lambda p: p["measured_s"]["stability"] - p["sizes"]["states"] * structured * n(p) ** 2,
        lambda p: n(p) ** 3)
    constants["sparse_solve_per_n"] = float(np.median(
        [p["measured_s"]["static"] / n(p) for p in fem]))
    modal = [p for p in chosen("galerkin full, event") if p["sizes"].get("propagation") == "modal"]
    constants["modal_form_per_n2"] = _power_fit(
        modal, lambda p: p["measured_s"]["integrator"] - 2 * structured * n(p) ** 2,
        lambda p: n(p) ** 2)
    # integration: per-state propagators (the states entered) and per-step costs
    x = _relative_lstsq([[(p["states_entered"] - 1) * n(p) ** 2, p["sizes"]["output_steps"],
                          p["sizes"]["output_steps"] * n(p)] for p in modal],
                        [p["measured_s"]["integration"] for p in modal])
    constants["modal_state_per_n2"] = float(x[0])
    constants["event_modal_step"] = (float(x[1]), float(x[2]))
    expm = [p for p in chosen("galerkin full, event", "galerkin full, event, expm", "rigid, event")
            if p["sizes"].get("propagation") == "expm"]
    x = _relative_lstsq([[p["states_entered"] * (first(p) + 7) ** 3, p["sizes"]["output_steps"],
                          p["sizes"]["output_steps"] * (first(p) + 7) ** 2] for p in expm],
                        [p["measured_s"]["integration"] for p in expm])
    constants["expm_per_m3"] = float(x[0])
    constants["event_expm_step"] = (float(x[1]), float(x[2]))
    implicit = chosen("galerkin full, event-implicit", "fem, event-implicit",
                      "rigid, event-implicit")
    x = _relative_lstsq([[p["sizes"]["internal_steps"], p["sizes"]["internal_steps"] * n(p)]
                         for p in implicit],
                        [p["measured_s"]["integration"] for p in implicit])
    constants["implicit_step"] = (float(x[0]), float(x[1]))
    paper = chosen("galerkin odd, paper", "rigid, paper")
    x = _relative_lstsq([[p["sizes"]["output_steps"], p["sizes"]["output_steps"] * (4 + n(p)) ** 2]
                         for p in paper],
                        [p["measured_s"]["integration"] for p in paper])
    constants["paper_step"] = (float(x[0]), float(x[1]))
    return constants


def compare(points, constants, progress=print):
    """Estimate (with ``constants``) against measurement for every point: ratios."""
    ratios = []
    for p in points:
        if p["label"] == DENSE_ANALYSIS:
            estimate = stability_seconds(p["sizes"]["road_coordinates"], 1, False, dense=True,
                                         constants=constants)
            ratios.append(estimate / p["measured_total_s"])
            p["estimated_total_s"] = estimate
            progress(f"  {p['label']:34s} {_size_text(p['options']):12s}        : measured "
                     f"{p['measured_total_s']:8.3f} s, estimated {estimate:8.3f} s "
                     f"(x{ratios[-1]:.2f})")
            continue
        scenario = paper_scenario().replace(duration=p["duration_s"])
        options = dict(p["options"])
        integrator = options.pop("integrator", "event")
        tyre_reading = options.pop("tyre_reading", "centre")
        propagation = options.pop("propagation", "auto")
        road = build_road(scenario, p["road"], **options)
        system = CoupledSystem(scenario, road, tyre_reading=tyre_reading)
        estimate = estimate_run(system, METHODS[integrator], {"propagation": propagation},
                                constants=constants)
        ratio = estimate.total / p["measured_total_s"]
        ratios.append(ratio)
        p["estimated_s"] = {k: estimate.phases[k] for k in PHASES}
        p["estimated_total_s"] = estimate.total
        progress(f"  {p['label']:34s} {_size_text(p['options']):12s} {p['duration_s']:5.2f} s: "
                 f"measured {p['measured_total_s']:8.3f} s, estimated {estimate.total:8.3f} s "
                 f"(x{ratio:.2f})")
    return ratios


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="benchmarks/results", help="output directory")
    parser.add_argument("--large", action="store_true",
                        help="also compare the N = 5000 and 4096-element runs (4 minutes)")
    arguments = parser.parse_args(argv)
    print("Measuring the phases of each run (s):")
    points = measure(plan(large=arguments.large))
    constants = fit(points)
    print("Estimate against measurement, fitted constants:")
    ratios = compare(points, constants)
    print(f"ratios estimate/measured: {min(ratios):.2f} to {max(ratios):.2f}")
    print("CONSTANTS = {")
    for key, value in constants.items():
        text = f"({value[0]:.2g}, {value[1]:.2g})" if isinstance(value, tuple) else f"{value:.2g}"
        print(f'    "{key}": {text},')
    print("}")
    out = Path(arguments.out)
    write_json(out / "cost_calibration.json",
               {"constants": constants, "ratio_range": [min(ratios), max(ratios)],
                "large": arguments.large, "points": points})
    print(f"wrote {out / 'cost_calibration.json'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
