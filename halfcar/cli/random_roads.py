"""``halfcar random-roads``: lift-off and the dynamic load on ISO 8608 roads, at full size.

The full report's random-road study (:mod:`verification.study_random_roads`)
alone, with the classes, speeds and seeds given here - by default the full
report's, 200 seeds per cell - on local worker processes or a Dask cluster,
written as a report of its own (Markdown, ``report.json``, CSV, the figure) to
DIR.
"""

from __future__ import annotations

import dataclasses
import sys
import time

from galerkin.errors import ParameterError
from galerkin.profiles.iso8608 import ROAD_CLASSES
from verification.random_roads.plan import FULL

from ..interrupt import call_interruptibly
from ..output_set import check_output_directory, open_output_set
from ..report import REPORT_FILE, REPORT_MEMBERS, write_report
from .common import add_command

COMMAND = "halfcar random-roads"


def add_parser(commands):
    roads = add_command(
        commands, "random-roads",
        "lift-off probability, airborne time and dynamic load on ISO 8608 random roads by "
        "class and speed, with confidence intervals (the full report's study alone)", (
            "halfcar random-roads --out roads                  # 200 seeds per cell, A-E, "
            "20-100 km/h",
            "halfcar random-roads --out quick --seeds 10 --classes B,C --speeds 40,80",
            "halfcar random-roads --out roads --dask tcp://scheduler:8786  # on a cluster"))
    roads.add_argument("--out", required=True, metavar="DIR", help="report directory")
    roads.add_argument("--seeds", type=int, default=FULL.seeds,
                       help=f"realisations per cell (default {FULL.seeds})")
    roads.add_argument("--linear-seeds", type=int, default=None,
                       help="realisations per speed with separation off, at a point contact "
                            "and through a contact length (default: --seeds)")
    roads.add_argument("--classes", default=",".join(FULL.classes), metavar="A,B,...",
                       help="ISO 8608 classes (default " + ",".join(FULL.classes) + ")")
    roads.add_argument("--speeds", default=",".join(f"{v:g}" for v in FULL.speeds),
                       metavar="KMH,...", help="speeds, km/h (default "
                       + ",".join(f"{v:g}" for v in FULL.speeds) + ")")
    roads.add_argument("--workers", type=int, default=None,
                       help="local worker processes (default: the available cores)")
    roads.add_argument("--dask", default=None, metavar="ADDRESS",
                       help="run on this Dask distributed scheduler (extra [dask])")
    roads.add_argument("--quiet", action="store_true", help="no progress bar")
    roads.set_defaults(handler=run)
    return roads


def levels_from_arguments(arguments):
    """The study's :class:`~verification.random_roads.plan.Levels` from the options."""
    classes = tuple(c.strip() for c in arguments.classes.split(",") if c.strip())
    for road_class in classes:
        if road_class not in ROAD_CLASSES:
            raise ParameterError("--classes", road_class, "ISO 8608 classes among "
                                 + ", ".join(ROAD_CLASSES))
    if len(set(classes)) != len(classes) or len(classes) < 2:
        raise ParameterError("--classes", arguments.classes, "two or more classes, each once")
    try:
        speeds = tuple(float(v) for v in arguments.speeds.split(","))
    except ValueError:
        raise ParameterError("--speeds", arguments.speeds, "numbers, km/h") from None
    if not speeds or any(not 1.0 <= v <= 200.0 for v in speeds) or len(set(speeds)) != len(speeds):
        raise ParameterError("--speeds", arguments.speeds, "distinct speeds from 1 to 200 km/h")
    seeds = arguments.seeds
    linear = seeds if arguments.linear_seeds is None else arguments.linear_seeds
    for name, value in (("--seeds", seeds), ("--linear-seeds", linear)):
        if not 2 <= value <= 100000:
            raise ParameterError(name, value, "an integer from 2 to 100000")
    linear_class = "C" if "C" in classes else classes[0]
    return dataclasses.replace(FULL, classes=classes, speeds=tuple(sorted(speeds)),
                               seeds=seeds, linear_class=linear_class, linear_seeds=linear,
                               enveloped_seeds=linear)


def run(arguments):
    levels = levels_from_arguments(arguments)
    runs = levels.runs
    print(f"random roads: classes {', '.join(levels.classes)} at "
          f"{', '.join(f'{v:g}' for v in levels.speeds)} km/h, {levels.seeds} seeds per cell "
          f"({runs} runs) ...", file=sys.stderr, flush=True)
    check_output_directory(arguments.out, "--out")
    started = time.perf_counter()
    with open_output_set(arguments.out, name="--out", kind="report",
                         legacy_members=REPORT_MEMBERS) as output:
        # the study and its files in an interruptible child (its figures are drawn
        # there); the set is committed here
        checks = call_interruptibly(staged_study, output, levels, arguments.workers,
                                    arguments.dask, arguments.quiet, runs)
    seconds = time.perf_counter() - started
    failed = [check for check in checks if not check.passed]
    print(f"{len(checks) - len(failed)}/{len(checks)} checks passed in {seconds:.0f} s; "
          f"report: {arguments.out}/{REPORT_FILE}")
    for check in failed:
        print(f"  FAILED: {check.name} = {check.value!r} (band {check.band_text()})")
    return 1 if failed else 0


def staged_study(output, levels, workers, dask, quiet, runs):
    """Run the study at ``levels`` and stage its report in ``output`` (an open OutputSet,
    committed by the caller); return its checks."""
    from verification.study_random_roads import random_roads_study

    from ..sweep import progress_bar

    started = time.perf_counter()
    with progress_bar(runs, quiet) as bar:
        result = random_roads_study(levels=levels, workers=workers, dask=dask, progress=bar)
    result.seconds = time.perf_counter() - started
    write_report(output, [result], command=COMMAND)
    return list(result.checks)


__all__ = ["add_parser", "run", "staged_study", "levels_from_arguments", "COMMAND"]
