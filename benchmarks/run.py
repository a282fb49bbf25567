"""Speed benchmarks: ``python benchmarks/run.py [--quick] [--out DIR]``.

Prints, in one run on this machine:

1. the paper's example (Galerkin, odd basis, N = 5, outputs every 1e-4 s over
   5 s, switches located): the event integrator against scipy's solve_ivp
   (DOP853, rtol 1e-10, atol 1e-12, terminal events with restart at every
   switch and every road-slope kink, outputs every 1e-4 s:
   :func:`verification.references.solve_ivp_reference`) and against the
   paper's fixed-step procedure at dt = 1e-4 s - as ratios;
2. cost against size: time per simulated second for the Galerkin road
   (complete basis) and the FE road, and against the number of output samples;
3. the work-precision data (error in the contact-loss time against wall time),

and writes ``results.json`` and ``work_precision.png`` to ``DIR``
(default ``benchmarks/results``).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from matplotlib.figure import Figure  # noqa: E402
from galerkin.threads import single_threaded_blas  # noqa: E402

from galerkin import paper_scenario, simulate  # noqa: E402
from galerkin.output import save_figure, write_json  # noqa: E402
from verification.benchmark import (best_time, contact_loss_error,  # noqa: E402
                                    draw_work_precision, work_precision)
from verification.references import solve_ivp_reference  # noqa: E402


def paper_example_ratios(scenario):
    """Part 1: the event integrator against solve_ivp and the paper's procedure."""
    print("1. The paper's example (odd basis, N = 5, 50001 outputs, 5 s)")
    event_time, event = best_time(lambda: simulate(scenario), repeat=5)
    paper_time, paper = best_time(lambda: simulate(scenario, integrator="paper"), repeat=2)
    with single_threaded_blas():
        ivp_time, ivp = best_time(lambda: solve_ivp_reference(scenario, record_outputs=True),
                                  repeat=1)
    rows = [("event (this project)", event_time, 0.0),
            ("paper procedure, dt = 1e-4 s", paper_time,
             contact_loss_error(paper.contact_loss_time, event.contact_loss_time)),
            ("solve_ivp DOP853 rtol 1e-10 + events", ivp_time,
             contact_loss_error(ivp.contact_loss_time, event.contact_loss_time))]
    for label, seconds, error in rows:
        print(f"   {label:40s} {seconds * 1e3:10.1f} ms   contact-loss error {error:.2e} s")
    print(f"   ratio solve_ivp / event      = {ivp_time / event_time:8.1f}  (target >= 100)")
    print(f"   ratio paper procedure / event = {paper_time / event_time:8.1f}  (target >= 10)")
    return {"event_s": event_time, "paper_procedure_s": paper_time,
            "solve_ivp_dop853_s": ivp_time, "ratio_solve_ivp": ivp_time / event_time,
            "ratio_paper": paper_time / event_time, "paper_procedure_error_s": rows[1][2],
            "solve_ivp_error_s": rows[2][2]}


def cost_against_size(scenario, quick):
    """Part 2: time per simulated second against basis size, mesh size and output count."""
    print("2. Cost against size (time per simulated second, outputs every 1e-4 s)")
    short = scenario.replace(duration=0.5 if quick else 1.0)
    cost = {"galerkin_full": {}, "fem": {}, "samples": {}}
    for modes in ((5, 20, 50) if quick else (5, 10, 20, 50, 100, 200)):
        seconds, run = best_time(lambda m=modes: simulate(short, modes=m, basis="full"), 1)
        per_second = seconds / short.run.duration
        cost["galerkin_full"][modes] = {"seconds_per_simulated_second": per_second,
                                        "substeps": run.integrator["substeps"]}
        print(f"   Galerkin full N = {modes:4d}: {per_second:8.3f} s/s "
              f"(substeps {run.integrator['substeps']})")
    for elements in ((16, 128, 256) if quick else (16, 128, 256, 1024, 2048)):
        # the eigenvalue guard is timed separately below: here only the integration
        seconds, run = best_time(lambda e=elements: simulate(
            short, road="fem", elements=e, check_stability=False), 1)
        per_second = seconds / short.run.duration
        cost["fem"][elements] = {"seconds_per_simulated_second": per_second,
                                 "coordinates": run.road.size + 4}
        print(f"   FEM {elements:5d} elements ({run.road.size + 4:5d} coordinates): "
              f"{per_second:8.3f} s/s")
    for step in (1e-3, 1e-4, 1e-5):
        seconds, _ = best_time(lambda d=step: simulate(short.replace(time_step=d)), 2)
        cost["samples"][step] = seconds / short.run.duration
        print(f"   event, N = 5, output step {step:.0e} s: {seconds / short.run.duration:8.4f} s/s")
    return cost


def work_precision_points(scenario, quick):
    """Part 3: the work-precision data (:func:`verification.benchmark.work_precision`)."""
    print("3. Work-precision (error in the contact-loss time against wall time)")
    data = work_precision(scenario, quick=quick)
    for label, points in data["points"].items():
        for seconds, error in points:
            print(f"   {label:42s} {seconds:9.3f} s   error {error:.2e} s")
    return data


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer sizes and points")
    parser.add_argument("--out", default="benchmarks/results", help="output directory")
    arguments = parser.parse_args(argv)
    scenario = paper_scenario()
    results = {"paper_example": paper_example_ratios(scenario),
               "cost": cost_against_size(scenario, arguments.quick)}
    data = work_precision_points(scenario, arguments.quick)
    results["work_precision"] = data
    out = Path(arguments.out)
    write_json(out / "results.json", json.loads(json.dumps(results, default=float)))
    figure = Figure(figsize=(8, 5))
    draw_work_precision(figure, data)
    save_figure(figure, out / "work_precision.png")
    print(f"wrote {out / 'results.json'} and {out / 'work_precision.png'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
