"""Speed benchmarks: ``python benchmarks/run.py [--quick] [--out DIR]``.

Prints, in one run on this machine (one core: BLAS limited to one thread):

1. the paper's example (Galerkin, odd basis, N = 5, outputs every 1e-4 s over
   5 s, switches located), side by side in this process: the event integrator
   with full output and with ``record="summary"``, scipy's solve_ivp (DOP853,
   rtol 1e-10, atol 1e-12, terminal events with restart) and the paper's
   fixed-step procedure at dt = 1e-4 s - medians, the ratios, and how far
   solve_ivp's switch instants are from the event integrator's (targets: full
   output <= 15 ms and >= 100x solve_ivp, agreement <= 1e-12 s; summary <= 3 ms);
2. cost against size (:mod:`cost_vs_size`): time per simulated second
   against degrees of freedom for every road model and integrator;
3. cost against the number of output samples (event, N = 5);
4. the work-precision data (error in the contact-loss time against wall time),

and writes ``results.json``, ``work_precision.png``, ``cost_vs_size.json`` and
``cost_vs_size.png`` to ``DIR`` (default ``benchmarks/results``).
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
sys.path.insert(0, str(Path(__file__).resolve().parent))

from matplotlib.figure import Figure  # noqa: E402

import cost_vs_size  # noqa: E402
from galerkin import paper_scenario, simulate  # noqa: E402
from galerkin.output import save_figure, write_json  # noqa: E402
from galerkin.threads import single_threaded_blas  # noqa: E402
from verification.benchmark import (  # noqa: E402
    best_time, contact_loss_error, draw_work_precision, solve_ivp_reference, work_precision)

TARGETS = {"event_full_s": 15e-3, "ratio_solve_ivp": 100.0, "switch_agreement_s": 1e-12,
           "event_summary_s": 3e-3}
"""Issue 16 item 1 and issue 15 item 1."""


def timed(function, repeat):
    """``(median, best, last value)`` of the wall times (s) of ``repeat`` calls."""
    times, value = [], None
    for _ in range(repeat):
        started = time.perf_counter()
        value = function()
        times.append(time.perf_counter() - started)
    return statistics.median(times), min(times), value


def paper_example(quick):
    """Section 1: the paper's example, side by side."""
    scenario = paper_scenario()
    simulate(scenario), simulate(scenario, record="summary")  # warm up (imports, caches)
    event_median, event_best, event = timed(lambda: simulate(scenario), 7)
    summary_median, summary_best, summary = timed(
        lambda: simulate(scenario, record="summary"), 11)
    with single_threaded_blas():
        ivp_median, ivp_best, ivp = timed(lambda: solve_ivp_reference(scenario), 1 if quick else 3)
    paper_time, paper = best_time(lambda: simulate(scenario, integrator="paper"), 1 if quick else 2)
    agreement = max(abs(a.time - b[0]) for a, b in zip(event.switches, ivp["switches"]))
    assert len(event.switches) == len(ivp["switches"])
    assert [s.time for s in summary.switches] == [s.time for s in event.switches]
    data = {
        "event_s": event_median, "event_best_s": event_best,
        "event_summary_s": summary_median, "event_summary_best_s": summary_best,
        "solve_ivp_dop853_s": ivp_median, "solve_ivp_dop853_best_s": ivp_best,
        "paper_procedure_s": paper_time,
        "ratio_solve_ivp": ivp_median / event_median,
        "ratio_solve_ivp_summary": ivp_median / summary_median,
        "ratio_paper": paper_time / event_median,
        "switch_agreement_s": agreement,
        "paper_procedure_error_s": contact_loss_error(paper.contact_loss_time,
                                                      event.contact_loss_time),
        "solve_ivp_error_s": contact_loss_error(ivp["contact_loss_time"],
                                                event.contact_loss_time),
        "targets": TARGETS,
    }
    rows = [("event, full output (this project)", event_median, event_best),
            ("event, record='summary'", summary_median, summary_best),
            ("solve_ivp DOP853 rtol 1e-10 + events", ivp_median, ivp_best),
            ("paper procedure, dt = 1e-4 s", paper_time, paper_time)]
    for label, median, best in rows:
        print(f"   {label:40s} median {median * 1e3:9.2f} ms   best {best * 1e3:9.2f} ms")
    print(f"   ratio solve_ivp / event (medians)   = {data['ratio_solve_ivp']:8.1f}"
          f"  (target >= {TARGETS['ratio_solve_ivp']:g})")
    print(f"   ratio solve_ivp / summary (medians) = {data['ratio_solve_ivp_summary']:8.1f}")
    print(f"   ratio paper procedure / event       = {data['ratio_paper']:8.1f}")
    print(f"   switch instants, event vs solve_ivp : {agreement:.1e} s"
          f"  (target <= {TARGETS['switch_agreement_s']:g} s)")
    print(f"   contact-loss error: paper procedure {data['paper_procedure_error_s']:.2e} s, "
          f"solve_ivp {data['solve_ivp_error_s']:.2e} s")
    return data


def output_samples(quick):
    """Section 3: the event integrator's cost against the output step."""
    short = paper_scenario().replace(duration=0.5 if quick else 1.0)
    cost = {}
    for step in (1e-3, 1e-4, 1e-5):
        seconds, _ = best_time(lambda d=step: simulate(short.replace(time_step=d)), 2)
        cost[step] = seconds / short.run.duration
        print(f"   event, N = 5, output step {step:.0e} s: {cost[step]:8.4f} s/s")
    return cost


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer sizes and points")
    parser.add_argument("--out", default="benchmarks/results", help="output directory")
    arguments = parser.parse_args(argv)
    out = Path(arguments.out)
    results = {}

    print("1. The paper's example (odd basis, N = 5, 50001 outputs, 5 s)")
    results["paper_example"] = paper_example(arguments.quick)

    print("2. Cost against size (time per simulated second, outputs every 1e-4 s)")
    cost = cost_vs_size.measure(arguments.quick)
    results["cost_vs_size"] = cost
    write_json(out / "cost_vs_size.json", {"duration_s": cost_vs_size.DURATION,
                                           "quick": arguments.quick, "series": cost})
    figure = Figure(figsize=(8, 5.5))
    cost_vs_size.draw(figure, cost)
    save_figure(figure, out / "cost_vs_size.png")

    print("3. Cost against the number of output samples")
    results["samples"] = output_samples(arguments.quick)

    print("4. Work-precision (error in the contact-loss time against wall time)")
    data = work_precision(paper_scenario(), quick=arguments.quick)
    for label, points in data["points"].items():
        for seconds, error in points:
            print(f"   {label:42s} {seconds:9.3f} s   error {error:.2e} s")
    results["work_precision"] = data
    write_json(out / "results.json", json.loads(json.dumps(results, default=float)))
    figure = Figure(figsize=(8, 5))
    draw_work_precision(figure, data)
    save_figure(figure, out / "work_precision.png")
    print(f"wrote {out / 'results.json'}, work_precision.png, cost_vs_size.json and "
          f"cost_vs_size.png in {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
