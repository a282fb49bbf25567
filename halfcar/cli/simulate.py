"""``halfcar simulate``: one scenario, its summary, and with ``--out`` its files."""

from __future__ import annotations

import json
import sys

from galerkin import simulate
from galerkin.contact import CONTACT_LAWS
from galerkin.errors import ParameterError
from galerkin.integrators import METHODS
from galerkin.road_models import build_road
from galerkin.profiles import WHEELS

from ..interrupt import call_interruptibly
from ..result_files import HISTORY_FORMATS, HistoryOutput
from ..run_notes import level_road, published_note, road_notes
from .common import (add_allow_large, add_allow_long, add_command, add_model_options,
                     road_options_from_arguments, scenario_from_arguments)


def add_parser(commands):
    sim = add_command(commands, "simulate", "run one scenario (default: the paper's example)", (
        "halfcar simulate                          # the paper's example: odd basis N = 5, "
        "event integrator",
        "halfcar simulate pothole                  # an installed example (halfcar examples)",
        "halfcar simulate mine.toml --set speed=30km/h   # a scenario file, one change",
        "halfcar simulate --basis full --modes 40  # the complete sine basis",
        "halfcar simulate --integrator paper       # the paper's fixed-step procedure (Sec. 3.4)",
        "halfcar simulate --out run --format parquet --output-step 1e-3   # files, 1 ms rows",
        "halfcar simulate --json | jq .contact_loss_time_s"),
        description="Run one scenario and print the contact-loss time of each wheel, its "
                    "separation intervals and the peak body acceleration; with --out also "
                    "the histories, summary.json and Figs. 6-9.")
    add_model_options(sim)
    sim.add_argument("--integrator", default="event", choices=sorted(METHODS),
                     help="event (exact propagation, located switches; default; "
                          "event-implicit on the FE road), event-implicit "
                          "(generalized-alpha, located switches) or paper "
                          "(Sec. 3.4 fixed-step Newmark)")
    sim.add_argument("--spectral-radius", type=float, default=None, metavar="RHO",
                     help="event-implicit only: generalized-alpha rho_inf in [0, 1] "
                          "(default 0.9; 1 = no numerical damping)")
    sim.add_argument("--contact-law", default=None, choices=CONTACT_LAWS,
                     help="event only: what decides contact - verifying-value (the paper's "
                          "Eq. (6): Qbar >= 0; default) or geometric (also the tyre "
                          "compressed, dz >= 0: contact cannot start with the wheel above "
                          "the road)")
    sim.add_argument("--no-separation", action="store_true",
                     help="keep both wheels on the road (Sec. 2.5a)")
    sim.add_argument("--out", metavar="DIR",
                     help="write the run's files to DIR: history.csv (26 MB for the paper's "
                          "5 s; see the options below), summary.json and Figs. 6-9 as PNG")
    files = sim.add_argument_group("output files (with --out)")
    files.add_argument("--format", default="csv", choices=HISTORY_FORMATS,
                       help="history file format: csv (17 digits; default) or parquet "
                            "(Apache Parquet, 11 MB for the paper's run)")
    files.add_argument("--columns", default=None, metavar="NAME,...",
                       help="write only these history columns (time_s always): names of "
                            "history.csv or patterns, e.g. 'body_*,*_tyre_force_N'")
    files.add_argument("--output-step", type=float, default=None, metavar="SECONDS",
                       help="write a row every SECONDS, a whole multiple of the run's output "
                            "step (--dt); peaks and intervals still come from every step")
    files.add_argument("--road-coordinates", action="store_true",
                       help="also write the road's coordinates, rates and accelerations "
                            "(road_coordinates.csv or .parquet; 18 MB for the paper's run)")
    sim.add_argument("--json", action="store_true",
                     help="print the JSON summary on stdout (and nothing else)")
    sim.add_argument("--quiet", action="store_true", help="no progress on stderr")
    sim.add_argument("--allow-unstable", action="store_true",
                     help="integrate even if the eigenvalue check finds a growing mode "
                          "(for study; a warning goes to stderr)")
    sim.add_argument("--allow-unresolved", action="store_true",
                     help="run the paper (or event-implicit) integrator even if its step "
                          "does not resolve the contact's time scales (a warning goes to "
                          "stderr)")
    add_allow_long(sim)
    add_allow_large(sim)
    sim.add_argument("file", nargs="?", default=None, metavar="FILE",
                     help="scenario file (TOML) to run; the same as --scenario FILE")
    sim.set_defaults(handler=run)
    return sim


def simulate_runs(scenario, separations, **options):
    """``[simulate(scenario, separation=s, **options) for s in separations]``: the
    runs of ``halfcar simulate`` (one, or with ``--out`` the companion too)."""
    return [simulate(scenario, separation=separation, **options) for separation in separations]


def history_output(arguments):
    """The :class:`HistoryOutput` of the command line, checked before the run."""
    given = [option for option, value in (
        ("--format", arguments.format != "csv"), ("--columns", arguments.columns is not None),
        ("--output-step", arguments.output_step is not None),
        ("--road-coordinates", arguments.road_coordinates)) if value]
    if given and arguments.out is None:
        raise ParameterError(given[0], getattr(arguments, given[0][2:].replace("-", "_")),
                             "used with --out DIR (it chooses what the files hold)")
    columns = tuple(filter(None, (part.strip() for part in (arguments.columns or "").split(","))))
    return HistoryOutput(format=arguments.format, columns=columns, step=arguments.output_step,
                         road_coordinates=arguments.road_coordinates)


def run(arguments):
    history = history_output(arguments)
    scenario = scenario_from_arguments(arguments)
    history.stride(scenario.run.time_step)  # a step that is no multiple: refused now
    road = "rigid" if arguments.rigid_road else arguments.road
    # built here, shared with the computing child: its matrices are not copied back
    road_model = build_road(scenario, road, **road_options_from_arguments(arguments, road))
    options = dict(road=road_model, integrator=arguments.integrator,
                   progress=not arguments.quiet, tyre_reading=arguments.tyre_reading,
                   allow_unstable=arguments.allow_unstable,
                   allow_unresolved=arguments.allow_unresolved,
                   allow_long=arguments.allow_long, allow_large=arguments.allow_large)
    if arguments.spectral_radius is not None:
        options["spectral_radius"] = arguments.spectral_radius
    if arguments.contact_law is not None:
        options["contact_law"] = arguments.contact_law
    separations = [not arguments.no_separation]
    if arguments.out is None:
        result, = call_interruptibly(simulate_runs, scenario, separations, shared=(road_model,),
                                     **options)
    else:
        from ..output_set import open_output_set
        from ..result_files import SIMULATE_MEMBERS, write_result

        # checked and locked before the runs: a bad --out costs nothing; the
        # runs compute in a child process, the set is written here
        with open_output_set(arguments.out, name="--out", kind="simulate",
                             legacy_members=SIMULATE_MEMBERS) as output:
            result, companion = call_interruptibly(
                simulate_runs, scenario, separations + [arguments.no_separation],
                shared=(road_model,), **options)
            write_result(output, result, companion, history=history)
        for path in output.written:
            print(f"wrote {path}", file=sys.stderr)
    for note in road_notes(scenario):  # after the run: an error comes first, alone
        print(f"halfcar: note: {note}", file=sys.stderr)
    summary = result.summary()
    if arguments.json:
        json.dump(summary, sys.stdout, indent=2, allow_nan=False)
        sys.stdout.write("")
        return 0
    print(f"scenario {scenario.name}: road {result.road.name}, "
          f"integrator {result.integrator['integrator']}, "
          f"separation {'on' if result.separation else 'off'}")
    for j, wheel in enumerate(WHEELS):
        intervals = ", ".join(f"[{a:.9f}, {b:.9f}]" for a, b in result.separation_intervals[j])
        print(f"  {wheel:5s} wheel: contact lost for {result.contact_loss_time[wheel]:.9f} s"
              f"{' in ' + intervals if intervals else ''}")
    published = published_note(scenario, result.separation)
    if published:
        print(f"  {published}")
    peak = summary["peak_body_vertical_acceleration_m_s2"]
    if level_road(scenario):  # the body stays at rest: what |u_b''| holds is round-off
        print(f"  peak body vertical acceleration: none (the road is level during the run; "
              f"{peak['value']:.2g} m/s^2 is round-off)")
    else:
        print(f"  peak body vertical acceleration {peak['value']:.6g} m/s^2 at "
              f"t = {peak['time_s']:.4f} s")
    return 0
