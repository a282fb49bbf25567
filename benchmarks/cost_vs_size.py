"""Cost against size: ``python benchmarks/cost_vs_size.py [--quick] [--out DIR]``.

Wall time per simulated second against the degrees of freedom (the
coordinates ``4 + n`` of the coupled system) for each road model and
integrator, on the paper's vehicle and road profile run to 1.2 s (the bumps
and all four contact switches of the example), outputs every 1e-4 s, one
core (BLAS limited to one thread, as :func:`galerkin.simulate` does). Each
time is the best of a few runs in this process and includes the setup (the
stability check, the propagators or factorisations), spread over the 1.2 s.

Writes ``cost_vs_size.json`` and the log-log figure ``cost_vs_size.png`` to
``DIR`` (default ``benchmarks/results``). Series:

* Galerkin road, odd (the paper's) and complete sine basis, under ``event``
  (exact propagation; the complete basis switches to the eigenbasis above
  N = 121, shown apart with ``propagation="expm"`` where that is affordable),
  ``event-implicit`` and the paper's fixed-step procedure;
* the finite-element road under ``event-implicit`` (``event`` selects it there),
  with the patch-mean tyre reading (passive on every mesh; with the centre
  reading some meshes are unstable, :mod:`galerkin.stability`);
* the rigid road (4 degrees of freedom) under each integrator.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from matplotlib.figure import Figure  # noqa: E402

from galerkin import paper_scenario, simulate  # noqa: E402
from galerkin.output import save_figure, write_json  # noqa: E402

DURATION = 1.2
"""Simulated seconds per run (s)."""


def series(quick):
    """``{label: (road, integrator options, size option name, sizes)}``."""
    full_event = (5, 10, 20, 50, 100, 200) if quick else (5, 10, 20, 50, 100, 200, 400, 1000)
    return {
        "Galerkin odd, event": ("galerkin", {"basis": "odd"}, "modes", (5, 10, 20, 40, 80)),
        "Galerkin full, event": ("galerkin", {"basis": "full"}, "modes", full_event),
        "Galerkin full, event, propagation=expm": (
            "galerkin", {"basis": "full", "propagation": "expm"}, "modes",
            (100, 200) if quick else (100, 200, 400)),
        "Galerkin full, event-implicit": (
            "galerkin", {"basis": "full", "integrator": "event-implicit"}, "modes",
            (5, 20, 50) if quick else (5, 20, 50, 100, 200)),
        "Galerkin odd, paper procedure": (
            "galerkin", {"basis": "odd", "integrator": "paper"}, "modes",
            (5, 20) if quick else (5, 20, 80)),
        "FEM, event-implicit": ("fem", {"tyre_reading": "patch-mean"}, "elements",
                                (16, 64, 128) if quick else (16, 32, 64, 128, 256, 512, 1024)),
        "rigid, event": ("rigid", {}, None, (0,)),
        "rigid, event-implicit": ("rigid", {"integrator": "event-implicit"}, None, (0,)),
        "rigid, paper procedure": ("rigid", {"integrator": "paper"}, None, (0,)),
    }


def best_time(function, repeat):
    """Smallest wall time (s) of ``repeat`` calls, and the last return value."""
    best, value = float("inf"), None
    for _ in range(repeat):
        started = time.perf_counter()
        value = function()
        best = min(best, time.perf_counter() - started)
    return best, value


def measure(quick=False, progress=print):
    """Run every series; returns ``{label: [point, ...]}`` with per point
    ``degrees_of_freedom``, ``size`` (N or elements), ``seconds_per_simulated_second``,
    ``substeps`` and ``propagation`` (event integrator) and ``integrator`` (used)."""
    scenario = paper_scenario().replace(duration=DURATION)
    results = {}
    for label, (road, options, size_name, sizes) in series(quick).items():
        points = []
        for size in sizes:
            arguments = dict(options, road=road)
            if size_name:
                arguments[size_name] = size
            run = lambda: simulate(scenario, **arguments)  # noqa: E731
            seconds, result = best_time(run, 1)
            if seconds < 0.5:  # small runs: the best of three
                seconds = min(seconds, best_time(run, 2)[0])
            point = {"size": size, "degrees_of_freedom": int(result.road.size + 4),
                     "seconds_per_simulated_second": seconds / DURATION,
                     "integrator": result.integrator["integrator"],
                     "substeps": result.integrator.get("substeps"),
                     "propagation": result.integrator.get("propagation")}
            points.append(point)
            progress(f"   {label:42s} {size_name or '':8s} {size:5d} "
                     f"({point['degrees_of_freedom']:5d} dof): "
                     f"{point['seconds_per_simulated_second']:9.4f} s/s"
                     + (f"  substeps {point['substeps']}, {point['propagation']}"
                        if point["propagation"] else ""))
        results[label] = points
    return results


def draw(figure, results):
    """Log-log time per simulated second against degrees of freedom, one line per series."""
    axes = figure.subplots()
    for label, points in results.items():
        dof = [p["degrees_of_freedom"] for p in points]
        cost = [p["seconds_per_simulated_second"] for p in points]
        axes.loglog(dof, cost, "o-" if len(points) > 1 else "s", label=label, linewidth=1.0,
                    markersize=4)
    axes.axhline(1.0, color="grey", linewidth=0.6, linestyle=":")
    axes.set_xlabel("degrees of freedom (4 + road coordinates)")
    axes.set_ylabel("wall time per simulated second, s")
    axes.set_title(f"Cost against size (paper's example to {DURATION} s, one core)")
    axes.grid(True, which="both", alpha=0.3)
    axes.legend(fontsize=7)
    figure.tight_layout()


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer sizes")
    parser.add_argument("--out", default="benchmarks/results", help="output directory")
    arguments = parser.parse_args(argv)
    print("Cost against size (wall time per simulated second)")
    results = measure(arguments.quick)
    out = Path(arguments.out)
    write_json(out / "cost_vs_size.json",
               {"duration_s": DURATION, "quick": arguments.quick, "series": results})
    figure = Figure(figsize=(8, 5.5))
    draw(figure, results)
    save_figure(figure, out / "cost_vs_size.png")
    print(f"wrote {out / 'cost_vs_size.json'} and {out / 'cost_vs_size.png'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
