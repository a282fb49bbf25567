"""``halfcar stability``: eigenvalues of the coupled system in every contact state."""

from __future__ import annotations

import json
import math
import sys

from galerkin.errors import ParameterError
from galerkin.road_models import ROAD_MODELS, build_road, road_option_names
from galerkin.stability import METHODS as STABILITY_METHODS
from galerkin.stability import stability
from galerkin.validation import check_finite_arrays

from ..interrupt import call_interruptibly
from .common import (ROAD_OPTIONS, add_allow_large, add_allow_long, add_command,
                     add_model_options, non_finite_path, road_options_from_arguments,
                     scenario_from_arguments)


def add_parser(commands):
    stab = add_command(
        commands, "stability", "eigenvalues of the coupled system in every contact state: the "
                               "largest real part, the worst mode, stable or not", (
            "halfcar stability                                  # every road model, every "
            "contact state",
            "halfcar stability --road fem --elements 64 --json  # unstable: exit 1, the worst "
            "mode in JSON",
            "halfcar stability --road fem --elements 64 --tyre-reading patch-mean   # stable",
        ), description="Eigenvalues of the coupled system in every contact state the run can "
                       "reach: the largest real part (rigid-body zeros excluded), the worst "
                       "mode and its shape. Exit 0 if stable, 1 if not.")
    add_model_options(stab, road_choices=("all",) + ROAD_MODELS.names(), road_default="all")
    stab.add_argument("--no-separation", action="store_true",
                      help="analyse only the state with both wheels in contact")
    stab.add_argument("--method", default="auto", choices=STABILITY_METHODS,
                      help="eigen-solver: dense QR, structured (exact, O(n^2) after the "
                           "road's modes) or auto (default: dense for small systems)")
    stab.add_argument("--json", action="store_true",
                      help="print the results as JSON on stdout (and nothing else)")
    stab.add_argument("--quiet", action="store_true", help="no progress on stderr")
    add_allow_long(stab)
    add_allow_large(stab, "analyse even if the estimated peak memory exceeds the memory "
                          "available")
    stab.set_defaults(handler=run)
    return stab


def _stability_report(scenario, road, arguments):
    """One road model's stability report, its inputs checked first, its numbers after."""
    road_model = build_road(scenario, road,
                            **road_options_from_arguments(arguments, road, strict=False))
    report = stability(scenario, road=road_model, separation=not arguments.no_separation,
                       tyre_reading=arguments.tyre_reading, method=arguments.method,
                       progress=not arguments.quiet, allow_long=arguments.allow_long,
                       allow_large=arguments.allow_large)
    where = non_finite_path(report.summary())
    if where:
        check_finite_arrays(scenario, {where: [math.nan]})
    return report


def stability_reports(scenario, roads, arguments):
    """The reports of ``halfcar stability``, one per road model (in a child process)."""
    return [_stability_report(scenario, road, arguments) for road in roads]


def run(arguments):
    scenario = scenario_from_arguments(arguments)
    if arguments.rigid_road:
        roads = ["rigid"]
    elif arguments.road == "all":
        roads = list(ROAD_MODELS.names())
    else:
        roads = [arguments.road]
    for name in ROAD_OPTIONS:
        value = getattr(arguments, name)
        if value is not None and not any(name in road_option_names(road) for road in roads):
            raise ParameterError(f"--{name}", value, "a road model that takes it: "
                                 + ", ".join(r for r in ROAD_MODELS.names()
                                             if name in road_option_names(r)))
    reports = call_interruptibly(stability_reports, scenario, roads, arguments)
    stable = all(report.stable for report in reports)
    if arguments.json:
        json.dump({"scenario": scenario.name, "stable": stable,
                   "analyses": [report.summary() for report in reports]}, sys.stdout, indent=2,
                  allow_nan=False)
        sys.stdout.write("")
    else:
        print(f"scenario {scenario.name}: {'stable' if stable else 'UNSTABLE'} "
              "(largest real part of the coupled system's eigenvalues, rigid-body zeros "
              "excluded)")
        for report in reports:
            print(report.text())
    return 0 if stable else 1
