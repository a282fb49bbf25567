"""Kinks at the price of a step: ``python benchmarks/kinks.py [--repeat N] [--out DIR] [--readme]``.

The ISO 8608 class C example (``examples/iso8608_class_c.toml``: 5 cm samples at
10 km/h) run over 35 s - its whole 100 m, 1944 slope changes, each an event
of the exact integrator - against the paper's 5 s example (4 kinks), in summary
mode and with full output, interleaved in one process (CPU time, best of
``repeat`` rounds; warm: the set-up cache holds each system's propagators).
The targets: the ISO run at most 15 times the paper's in summary mode
and at most 20 times with full output (the duration alone is 7 times). Also
the same runs without kink batches (``galerkin.integrators.kink_batch``), for
the record. Writes ``kinks.json`` to DIR (default ``benchmarks/results``);
``--readme`` measures nothing and prints the README's paragraph from it.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import galerkin.integrators.event as event  # noqa: E402
from galerkin import simulate  # noqa: E402
from halfcar.safe_files import write_json  # noqa: E402
from halfcar.scenario_file import read_scenario  # noqa: E402
from verification.benchmark import KINK_TARGETS, readme_kinks_text  # noqa: E402

ISO_DURATION = 35.0
"""s: the ISO example's whole 100 m at 10 km/h."""


def cases():
    """``{label: (scenario, record)}``: the paper's example and the ISO run, both modes."""
    paper = read_scenario(ROOT / "examples" / "paper.toml")
    iso = read_scenario(ROOT / "examples" / "iso8608_class_c.toml").replace(
        duration=ISO_DURATION)
    return {f"{name}_{record}": (scenario, record) for name, scenario in
            (("paper", paper), ("iso", iso)) for record in ("summary", "full")}


def cpu_times(runs, repeat):
    """Best CPU time of each run over ``repeat`` interleaved rounds, s."""
    times = {label: [] for label in runs}
    for _ in range(repeat):
        for label, (scenario, record) in runs.items():
            started = time.process_time()
            simulate(scenario, record=record)
            times[label].append(time.process_time() - started)
    return {label: min(values) for label, values in times.items()}


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=7, help="interleaved rounds")
    parser.add_argument("--out", default=str(ROOT / "benchmarks" / "results"))
    parser.add_argument("--readme", action="store_true",
                        help="print the README's paragraph from the results in --out")
    arguments = parser.parse_args(argv)
    if arguments.readme:
        print(readme_kinks_text(json.loads((Path(arguments.out) / "kinks.json").read_text())))
        return 0
    runs = cases()
    for scenario, record in runs.values():  # warm: imports and the set-up cache
        simulate(scenario, record=record)
    batched = cpu_times(runs, arguments.repeat)
    event.MIN_BATCH = 10**9  # the per-chunk code only, for the record
    plain = cpu_times({k: v for k, v in runs.items() if k.startswith("iso")}, arguments.repeat)
    iso = runs["iso_summary"][0]
    results = {
        "seconds": batched, "seconds_without_batches": plain,
        "iso_kinks": len([t for t in iso.profile.kink_times() if t <= ISO_DURATION]),
        "iso_duration_s": ISO_DURATION, "paper_duration_s": runs["paper_summary"][0].run.duration,
        "ratio_summary": batched["iso_summary"] / batched["paper_summary"],
        "ratio_full": batched["iso_full"] / batched["paper_full"],
        "ratio_summary_without_batches": plain["iso_summary"] / batched["paper_summary"],
        "ratio_full_without_batches": plain["iso_full"] / batched["paper_full"],
        "targets": KINK_TARGETS, "repeat": arguments.repeat}
    for label, seconds in batched.items():
        print(f"{label:14s} {seconds * 1e3:8.2f} ms")
    print(f"ISO 35 s / paper 5 s: summary {results['ratio_summary']:.1f}x (target "
          f"{KINK_TARGETS['ratio_summary']:g}), full {results['ratio_full']:.1f}x (target "
          f"{KINK_TARGETS['ratio_full']:g}); without batches "
          f"{results['ratio_summary_without_batches']:.1f}x and "
          f"{results['ratio_full_without_batches']:.1f}x")
    out = Path(arguments.out)
    out.mkdir(parents=True, exist_ok=True)
    write_json(out / "kinks.json", results)
    print(f"wrote {out / 'kinks.json'}")
    met = results["ratio_summary"] <= KINK_TARGETS["ratio_summary"] \
        and results["ratio_full"] <= KINK_TARGETS["ratio_full"]
    return 0 if met else 1


if __name__ == "__main__":
    sys.exit(main())
