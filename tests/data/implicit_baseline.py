"""Write ``implicit_baseline.json``: the event-implicit outputs that the blocked kernel must keep.

Run from a checkout of the code being recorded (the file in the repository
was written by commit d3e750a, the last with step-by-step sparse LU solves)::

    PYTHONPATH=. python tests/data/implicit_baseline.py tests/data/implicit_baseline.json

Each case is the paper's example over 1.2 s (every contact switch lies in
0.68-1.14 s); the file keeps its switches and, every ``EVERY``-th output
sample, the vehicle coordinates, rates and accelerations, the verifying
values and the road deflection under the wheels, with the largest magnitude
(the scale of the relative tolerances) and the root-mean-square of each
series over the whole run.
"""

import json
import sys

import numpy as np

EVERY = 200
"""Output samples kept: every 200th (every 20 ms at the paper's step); the
root-mean-square of every series over all samples is kept too."""

CASES = {
    "fem-E32": dict(road="fem", elements=32),
    "fem-E112": dict(road="fem", elements=112),
    "fem-E128": dict(road="fem", elements=128),
    "fem-E256": dict(road="fem", elements=256),
    "fem-E128-rho1": dict(road="fem", elements=128, spectral_radius=1.0),
    "fem-E128-substeps4": dict(road="fem", elements=128, substeps=4),
    "fem-E128-rho1-bonded": dict(road="fem", elements=128, spectral_radius=1.0,
                                 separation=False),
    "galerkin-full-N200": dict(road="galerkin", modes=200, basis="full"),
    "galerkin-full-N40-rho1-substeps2": dict(road="galerkin", modes=40, basis="full",
                                             spectral_radius=1.0, substeps=2),
}
"""Case name -> options of ``simulate`` (besides the common ones below)."""

COMMON = dict(integrator="event-implicit", check_stability=False, full_history=False)
DURATION = 1.2


def series(result):
    """The recorded histories, name -> array (samples, columns)."""
    return {"coordinates": result.coordinates[:, :4], "velocities": result.velocities[:, :4],
            "accelerations": result.accelerations[:, :4],
            "verifying_values": result.verifying_values,
            "road_deflection": result.road_deflection}


def record(result):
    histories = series(result)
    return {
        "switches": [[s.time, s.wheel, s.contact] for s in result.switches],
        "samples": result.times[::EVERY].tolist(),
        "histories": {name: values[::EVERY].tolist() for name, values in histories.items()},
        "scales": {name: np.abs(values).max(axis=0).tolist()
                   for name, values in histories.items()},
        "rms": {name: np.sqrt(np.mean(values**2, axis=0)).tolist()
                for name, values in histories.items()},
    }


def main(path):
    from galerkin import paper_scenario, simulate

    scenario = paper_scenario().replace(duration=DURATION)
    data = {"every": EVERY, "duration_s": DURATION, "cases": {}}
    for name, options in CASES.items():
        data["cases"][name] = record(simulate(scenario, **options, **COMMON))
        print(name, len(data["cases"][name]["switches"]), "switches", flush=True)
    with open(path, "w") as stream:
        json.dump(data, stream, separators=(",", ":"))


if __name__ == "__main__":
    main(sys.argv[1])
