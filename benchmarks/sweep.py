"""Sweep throughput: ``python benchmarks/sweep.py [--runs N] [--sobol N] [--out DIR]``.

Measures, on this machine, the runs per second of a sweep of the paper's model (odd basis,
N = 5, event integrator, 5 s) with 1 and 2 local worker processes, and the wall time of a
Sobol study (Saltelli design over speed, right-bump height and tyre damping, ``N (D + 2)``
runs). Targets (issue 15): at least 300 runs per second on 2 cores, a Sobol study of 10^4
runs in under a minute. Each run is ``simulate(record="summary")``. Writes ``sweep.json`` to DIR (default ``benchmarks/results``).
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from galerkin.sweep import SweepSpec, run_sweep  # noqa: E402


def throughput(runs, workers):
    """Runs per second of a random design of ``runs`` points."""
    spec = SweepSpec.from_text(f'design = "random"\nsamples = {runs}\nseed = 1\n[vary]\n'
                               'speed = [2.0, 4.0]\n')
    with tempfile.TemporaryDirectory() as directory:
        started = time.perf_counter()
        rows = run_sweep(spec, directory, workers=workers, quiet=True)
        seconds = time.perf_counter() - started
    assert all(row["status"] == "ok" for row in rows)
    return runs / seconds


def sobol_study(base_samples, workers):
    """Wall time (s) and run count of a three-parameter Sobol study with analysis."""
    from galerkin.sweep.analysis import sensitivity

    spec = SweepSpec.from_text(
        f'design = "sobol"\nsamples = {base_samples}\nseed = 1\n[vary]\n'
        'speed = [2.0, 8.0]\n"profile.right_height" = [0.05, 0.2]\n'
        '"vehicle.tyre_damping" = [31000.0, 124000.0]\n')
    with tempfile.TemporaryDirectory() as directory:
        started = time.perf_counter()
        rows = run_sweep(spec, directory, workers=workers, quiet=True)
        sensitivity(spec, rows)
        seconds = time.perf_counter() - started
    return seconds, len(rows)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=200)
    parser.add_argument("--sobol", type=int, default=256,
                        help="Sobol base samples (runs = 5 x this); 2000 gives 10^4 runs")
    parser.add_argument("--out", default=str(Path(__file__).parent / "results"))
    arguments = parser.parse_args(argv)
    results = {"runs": arguments.runs}
    for workers in (1, 2):
        rate = throughput(arguments.runs, workers)
        results[f"runs_per_second_{workers}_workers"] = rate
        print(f"{workers} worker(s): {rate:7.1f} runs/s (target with 2: >= 300)")
    seconds, count = sobol_study(arguments.sobol, 2)
    results.update(sobol_runs=count, sobol_seconds=seconds,
                   sobol_seconds_per_10k_runs=seconds * 1e4 / count)
    print(f"Sobol study, {count} runs with analysis: {seconds:.1f} s "
          f"({seconds * 1e4 / count:.0f} s per 10^4 runs; target < 60)")
    out = Path(arguments.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "sweep.json").write_text(json.dumps(results, indent=2) + "\n")
    print(f"wrote {out / 'sweep.json'}")


if __name__ == "__main__":
    main()
