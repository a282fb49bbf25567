"""``halfcar report``: the verification studies and their report (the main job)."""

from __future__ import annotations

import sys

from verification.random_roads.plan import FULL
from verification.studies import STUDIES, run_studies, study_keys

from ..interrupt import call_interruptibly
from ..output_set import check_output_directory, open_output_set
from ..report import (REPORT_FILE, REPORT_MEMBERS, check_dask_address, check_no_studies_dropped,
                      failed_report_directory, report_directory, write_report)
from .common import add_command


REPORT_TIMES = {"full": "about 11 minutes on 2 cores", "quick": "about a minute"}
"""How long the report takes, as the README states it (tests/test_cli_help.py holds
the two to the same words)."""


def add_parser(commands):
    rep = add_command(
        commands, "report", "run the verification studies on the paper's example and write "
                            "the verification report (the main job)", (
            "halfcar report                          # every study: reports/ "
            f"({REPORT_TIMES['full']})",
            f"halfcar report --quick --out DIR        # reduced studies ({REPORT_TIMES['quick']})",
            "halfcar report --only published sweep   # two studies: reports/partial/...",
        ), description="Run the verification studies on the paper's example and write the "
                       "report (Markdown, figures, CSV, JSON) as one output set; "
                       f"{REPORT_TIMES['full']}. Exit 1 if a check fails, 70 if a study "
                       "fails to run.")
    rep.add_argument("--quick", action="store_true",
                     help=f"reduced studies ({REPORT_TIMES['quick']}); default output "
                          "reports/quick")
    rep.add_argument("--out", metavar="DIR", default=None,
                     help="output directory (default: reports, or reports/quick; "
                          "reports/partial/KEYS with --only)")
    rep.add_argument("--only", nargs="+", metavar="STUDY", default=None,
                     help="run only these studies, in this order: " + ", ".join(STUDIES))
    rep.add_argument("--dask", default=None, metavar="ADDRESS",
                     help=f"run the studies' sweeps (random_roads: {FULL.runs} runs in the "
                          "full report) on this Dask distributed scheduler (extra [dask]); the "
                          "address is checked before any study runs")
    rep.add_argument("--quiet", action="store_true", help="no progress on stderr")
    rep.set_defaults(handler=run)
    return rep


def run(arguments):
    keys = study_keys(arguments.only)
    directory = arguments.out if arguments.out is not None \
        else report_directory(arguments.quick, keys)
    # generate_report's steps: the output set checked, locked and opened here;
    # the studies run in an interruptible child that stages the files (a killed
    # child's staging is discarded here); the set is committed here
    check_output_directory(directory, "--out")
    check_no_studies_dropped(directory, keys, "--out")
    check_dask_address(arguments.dask)
    with open_output_set(directory, name="--out", kind="report",
                         legacy_members=REPORT_MEMBERS) as output:
        check_no_studies_dropped(directory, keys, "--out")  # again, under the lock
        checks, not_run = call_interruptibly(staged_report, output, keys, arguments.quick,
                                             not arguments.quiet, arguments.dask)
        if not_run and arguments.out is None:  # never over the default report
            directory = failed_report_directory(directory)
            output.move_to(directory, "--out")
    # counted apart as the report's summary counts them; findings never pass or fail
    verification = [c for c in checks if c.kind == "verification"]
    regressions = [c for c in checks if c.kind == "regression"]
    findings = len(checks) - len(verification) - len(regressions)
    failed = [c for c in verification + regressions if not c.passed]
    print(f"{sum(c.passed for c in verification)}/{len(verification)} checks passed"
          + (f", {sum(c.passed for c in regressions)}/{len(regressions)} regressions"
             if regressions else "")
          + (f", {findings} findings recorded" if findings else "")
          + f"; report: {directory}/{REPORT_FILE}")
    for check in failed:
        print(f"  FAILED: {check.name} = {check.value!r} (band {check.band_text()})")
    if not_run:
        for key, error in not_run:
            print(f"halfcar: internal error: study {key!r} failed to run ({error}); the other "
                  "studies ran", file=sys.stderr)
        print(f"halfcar: this is a defect: please report the command line and the traceback "
              f"in {directory}/{REPORT_FILE}", file=sys.stderr)
        return 70
    return 1 if failed else 0


def staged_report(output, keys, quick, progress, dask=None):
    """Run the studies ``keys`` and stage the report's files in ``output`` (an open
    OutputSet, committed by the caller).

    Returns
    -------
    checks : list of Check
        Every check, those of studies that failed to run included.
    not_run : list of (str, str)
        ``(key, "Type: message")`` of each study that raised.
    """
    results = run_studies(quick=quick, keys=keys, progress=progress, dask=dask)
    write_report(output, results, quick=quick)
    return ([check for result in results for check in result.checks],
            [(result.key, f"{result.error['type']}: {result.error['message']}")
             for result in results if result.failed_to_run])
