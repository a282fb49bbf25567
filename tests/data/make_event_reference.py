"""Write ``event_reference.npz``: fingerprints of the event integrator's output.

Run once, at commit d3e750a (the event integrator before the speed work of
issue 16), from the repository root::

    PYTHONPATH=$PWD python tests/data/make_event_reference.py

It stores, for the paper's example and for the complete sine basis at N = 40
(both with separation, 5 s, 50001 outputs): every switch instant, every
history at 101 evenly spaced samples and at the samples around each switch,
and each history's minimum, maximum, mean and the instants of its extrema
over all samples. ``tests/test_event_speed_equivalence.py`` compares the
faster integrator against them (the whole histories would be 14 MB and
25 MB). Pass ``--full DIR`` to also write the complete histories there (for
a one-off comparison; not committed).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from galerkin import simulate

CASES = {"paper": {}, "full40": {"modes": 40, "basis": "full"}}
"""Case name -> options of :func:`galerkin.simulate` (the paper's example otherwise)."""
EVERY = 500
"""Stored samples are every EVERY-th output, plus those around each switch."""


def histories(result):
    """``{column name: array (K,)}`` of every history the result holds."""
    columns = {}
    for name, array in (("q", result.coordinates), ("v", result.velocities),
                        ("a", result.accelerations), ("verifying", result.verifying_values),
                        ("tyre_deflection", result.tyre_deflection),
                        ("road_deflection", result.road_deflection),
                        ("tyre_force", result.tyre_forces),
                        ("state", result.contact_states.astype(float))):
        for i in range(array.shape[1]):
            columns[f"{name}_{i}"] = np.asarray(array[:, i], dtype=float)
    return columns


def fingerprint(result):
    """The arrays stored for one run (see the module docstring)."""
    dt = result.scenario.run.time_step
    count = result.times.size
    near = [int(s.time / dt) + d for s in result.switches for d in (-2, -1, 0, 1, 2)]
    samples = np.unique(np.clip(np.concatenate([np.arange(0, count, EVERY), near]),
                                0, count - 1))
    columns = histories(result)
    names = sorted(columns)
    table = np.array([columns[name] for name in names])  # (columns, K)
    return {
        "names": np.array(names),
        "switch_times": np.array([s.time for s in result.switches]),
        "switch_wheels": np.array([s.wheel for s in result.switches]),
        "switch_contacts": np.array([s.contact for s in result.switches]),
        "samples": samples,
        "values": table[:, samples],
        "minimum": table.min(axis=1), "maximum": table.max(axis=1),
        "mean": table.mean(axis=1),
        "argmin": table.argmin(axis=1), "argmax": table.argmax(axis=1),
    }


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--full", help="also write the complete histories to this directory")
    arguments = parser.parse_args(argv)
    stored = {}
    for case, options in CASES.items():
        result = simulate(**options)
        for key, value in fingerprint(result).items():
            stored[f"{case}/{key}"] = value
        if arguments.full:
            columns = histories(result)
            Path(arguments.full).mkdir(parents=True, exist_ok=True)
            np.savez(Path(arguments.full) / f"{case}.npz",
                     switch_times=stored[f"{case}/switch_times"], **columns)
    out = Path(__file__).with_name("event_reference.npz")
    np.savez_compressed(out, **stored)
    print(f"wrote {out} ({out.stat().st_size / 1e3:.0f} kB)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
