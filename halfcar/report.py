"""The verification report: Markdown, PNG, CSV and JSON of the studies' results.

``halfcar report`` (the project's main job) calls :func:`generate_report`:
the studies of :data:`verification.studies.STUDIES` run
(:func:`verification.studies.run_studies`) and their results are written
here. Every number in the report is computed by the studies; this module only
formats.

The report is one output set (:class:`halfcar.output_set.OutputSet`): its
location is checked and locked before any study runs, its files are staged
and moved into place with a manifest (``manifest.json``) written last, so an
interrupted or failed run leaves the previous report as it was and never a
mixture. A run never replaces a report that holds studies it does not run:
``--only`` without ``--out`` writes to ``<default>/partial/<keys>``
(:func:`report_directory`), and ``--only`` into a directory with a fuller
report is refused (:func:`check_no_studies_dropped`). A report in which a
study failed to run never replaces the report in a default directory: it goes
to ``<default>/failed`` (:func:`failed_report_directory`) unless the caller
named the directory.
"""

from __future__ import annotations

import csv
import datetime
import importlib
import io
import math
import os
import platform
import subprocess
import sys
from pathlib import Path

import numpy as np

from galerkin.errors import OutputLocationError
from verification.requirements import INTENDED_USE, REQUIREMENTS
from verification.studies import PARTS, STUDIES, run_studies, study_keys, study_part

from .output_set import OutputSet, check_output_directory, open_output_set
from .safe_files import InputFileError, read_json

REPORT_FILE = "verification_report.md"

REPORT_MEMBERS = ("report.json", REPORT_FILE, "csv", "figures")
"""Top-level members of a report written before manifests existed."""

PARTIAL_DIRECTORY = "partial"
"""Subdirectory of the default report directory for runs of some studies only."""

FAILED_DIRECTORY = "failed"
"""Subdirectory of a default report directory for a report in which a study failed to run."""


def report_directory(quick=False, keys=None):
    """Default output directory: ``reports`` (``reports/quick``), and for some
    studies only ``<that>/partial/<key>+<key>``, so a partial run never lands
    on a complete report.

    >>> report_directory(), report_directory(True, ["closed_form", "speed"])
    ('reports', 'reports/quick/partial/closed_form+speed')
    """
    base = "reports/quick" if quick else "reports"
    keys = study_keys(keys)
    if keys == list(STUDIES):
        return base
    return f"{base}/{PARTIAL_DIRECTORY}/{'+'.join(keys)}"


def failed_report_directory(directory):
    """Where a report with a failed study goes instead of the default ``directory``.

    >>> failed_report_directory("reports")
    'reports/failed'
    """
    return f"{directory}/{FAILED_DIRECTORY}"


def existing_studies(directory):
    """Study keys of the report in ``directory`` (from its report.json), empty if none or
    if it is not a report's (read bounded, never through a link: :mod:`halfcar.safe_files`)."""
    try:
        data = read_json(Path(directory) / "report.json", "report.json", "report-json",
                         follow_links=False)
        return [str(key) for key in data["studies"]]
    except (InputFileError, KeyError, TypeError):
        return []


def check_no_studies_dropped(directory, keys, name="directory"):
    """Raise OutputLocationError if the report in ``directory`` has studies ``keys`` lacks.

    Writing there would replace a fuller report with a partial one.
    """
    dropped = [key for key in existing_studies(directory) if key not in keys]
    if dropped:
        raise OutputLocationError(
            name, str(directory),
            f"a directory without a report of other studies: it holds a report with "
            f"{', '.join(dropped)} as well, which a run of {', '.join(keys)} would replace; "
            "leave --out out (a partial run goes to "
            f"{PARTIAL_DIRECTORY}/{'+'.join(keys)} under the default directory) or choose "
            "another directory")


def environment_record(results):
    """Package versions, machine, date, git revision and study run times."""
    versions = {}
    for package in ("numpy", "scipy", "skfem", "matplotlib", "galerkin"):
        try:
            versions[package] = getattr(importlib.import_module(package), "__version__", "?")
        except ImportError:  # pragma: no cover
            versions[package] = "not installed"
    try:
        revision = subprocess.run(["git", "rev-parse", "HEAD"], capture_output=True, text=True,
                                  cwd=Path(__file__).resolve().parent, check=False,
                                  timeout=10).stdout.strip() or "unknown"
    except (OSError, subprocess.SubprocessError):  # pragma: no cover
        revision = "unknown"
    return {
        "date_utc": datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M:%S"),
        "git_revision": revision,
        "python": sys.version.split()[0],
        "platform": platform.platform(),
        "processor": platform.machine(),
        "cpu_count": os.cpu_count(),
        "versions": versions,
        "study_seconds": {r.key: round(r.seconds, 2) for r in results},
    }


def _cell(value):
    if value is None:
        return "-"
    if isinstance(value, (bool, np.bool_)):
        return "yes" if value else "no"
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    if isinstance(value, (float, np.floating)):
        value = float(value)
        if math.isnan(value) or math.isinf(value):
            return str(value)
        return f"{value:.6g}" if value != 0 else "0"
    return str(value)


def markdown_table(columns, rows):
    """A GitHub-flavoured Markdown table."""
    lines = ["| " + " | ".join(str(c).replace("|", "\\|") for c in columns) + " |",
             "|" + "---|" * len(columns)]
    for row in rows:
        lines.append("| " + " | ".join(_cell(v).replace("|", "\\|") for v in row) + " |")
    return "\n".join(lines)


def _csv_text(columns, rows):
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(columns)
    for row in rows:
        writer.writerow([repr(float(v)) if isinstance(v, (float, np.floating)) else
                         ("" if v is None else v) for v in row])
    return buffer.getvalue()


def _jsonable(value):
    if isinstance(value, dict):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return _jsonable(value.tolist())
    if isinstance(value, (np.floating, float)):
        value = float(value)
        return value if math.isfinite(value) else str(value)
    if isinstance(value, (np.integer,)):
        return int(value)
    if isinstance(value, np.bool_):
        return bool(value)
    return value


def write_report(target, results, quick=False, command=None):
    """Write the report for ``results``; return the member paths.

    ``target`` is a directory (an output set is opened and committed) or an
    open :class:`~halfcar.output_set.OutputSet`. ``command`` is what the report
    says generated it (default ``halfcar report``, with ``--quick``).
    """
    if not isinstance(target, OutputSet):
        with open_output_set(target, kind="report", legacy_members=REPORT_MEMBERS) as output:
            write_report(output, results, quick, command)
        return output.written
    return _write_report(target, results, quick, command)


def check_record(check):
    """The JSON record of one check."""
    return {"name": check.name, "kind": check.kind, "value": check.value, "low": check.low,
            "high": check.high, "unit": check.unit, "passed": check.passed,
            "note": check.note, "perturbation": check.perturbation}


def check_counts(records):
    """Counts by kind from check records (:func:`check_record`): the report's tally.

    Returns
    -------
    dict
        ``{"verification": {"passed", "total", "perturbed"}, "regression":
        {"passed", "total"}, "finding": {"recorded"}}``; ``perturbed`` counts the
        verification checks shown to fail by a perturbed computation.

    >>> check_counts([{"kind": "verification", "passed": True, "perturbation": "x"},
    ...               {"kind": "finding", "passed": False, "perturbation": ""}])["finding"]
    {'recorded': 1}
    """
    def of(kind):
        return [r for r in records if r["kind"] == kind]

    verification, regression = of("verification"), of("regression")
    return {"verification": {"passed": sum(r["passed"] for r in verification),
                             "total": len(verification),
                             "perturbed": sum(bool(r["perturbation"]) for r in verification)},
            "regression": {"passed": sum(r["passed"] for r in regression),
                           "total": len(regression)},
            "finding": {"recorded": len(of("finding"))}}


def summary_lines(data):
    """The summary's lines of a report, from its ``report.json`` data.

    The README prints the same lines (``tests/test_readme_numbers.py``).
    """
    counts = data["counts"]
    verification, regression = counts["verification"], counts["regression"]
    lines = [f"**Verification: {verification['passed']} of {verification['total']} checks "
             "pass.** Each can fail: a value beyond its band fails it, and "
             f"{verification['perturbed']} of them are shown to fail by a perturbed "
             "computation (`tests/test_checks_can_fail.py`; column \"shown to fail by\")."]
    lines += [headline["markdown"] for headline in data["headlines"]]
    lines.append(f"Regressions: {regression['passed']} of {regression['total']} pass "
                 "(counted apart: true by construction while the code is as intended, they "
                 f"guard against change and verify nothing). Findings: "
                 f"{counts['finding']['recorded']} recorded (measured facts, model-form effects "
                 "and requirements not met at the report's levels; never counted as passes).")
    return lines


def _checks_table(checks):
    return markdown_table(
        ["check", "value", "unit", "band", "pass", "why this band", "shown to fail by"],
        [[c.name, c.value, c.unit, c.band_text(), c.passed, c.note,
          c.perturbation or "a value beyond the band"] for c in checks])


def _regressions_table(checks):
    return markdown_table(["regression", "value", "unit", "band", "pass", "why it holds"],
                          [[c.name, c.value, c.unit, c.band_text(), c.passed, c.note]
                           for c in checks])


def _findings_table(checks):
    return markdown_table(
        ["finding", "value", "unit", "compared with", "met", "note"],
        [[c.name, c.value, c.unit, c.band_text(),
          c.passed if c.band_text() != "-" else None, c.note] for c in checks])


def _write_report(output, results, quick, command=None):
    from matplotlib.figure import Figure

    first = len(output.written)
    environment = environment_record(results)
    counted = [(r, c) for r in results for c in r.checks if c.counted]
    failed = [(r, c) for r, c in counted if not c.passed]
    not_run = [r for r in results if r.failed_to_run]
    records = {r.key: [check_record(c) for c in r.checks] for r in results}
    counts = check_counts([record for study in records.values() for record in study])
    headlines = [{"study": r.key, "label": h.label, "outcome": h.outcome, "text": h.text,
                  "markdown": h.markdown()} for r in results for h in r.headlines]
    data = {"quick": quick, "environment": environment,
            "checks_passed": counts["verification"]["passed"],
            "checks_total": counts["verification"]["total"],
            "counts": counts, "headlines": headlines,
            "failed_studies": [r.key for r in not_run],
            "studies": {r.key: {"title": r.title, "part": study_part(r.key), "passed": r.passed,
                                "seconds": r.seconds, "error": r.error,
                                "checks": records[r.key], "data": r.data} for r in results}}
    parts = list(PARTS) + sorted({study_part(r.key) for r in results} - set(PARTS))
    lines = [
        "# Verification report: half-car with wheel separation on a deformable road",
        "",
        "Model of Vu Cong, Phung Manh and Tran Quang (2021), *J. Vibroengineering*, "
        "doi:10.21595/jve.2020.21670. Generated by `"
        + (command or "halfcar report" + (" --quick" if quick else ""))
        + f"` at git revision `{environment['git_revision'][:12]}`"
        f" on {environment['date_utc']} UTC. Every number below is computed by the studies in "
        "`verification/`; the raw numbers are in `report.json` and `csv/`.",
        "",
        "## Summary",
        "",
    ]
    for line in summary_lines(data):
        lines += [line, ""]
    if not_run:
        lines += [f"**{len(not_run)} stud{'y' if len(not_run) == 1 else 'ies'} failed to run "
                  f"(an internal error: {', '.join(r.key for r in not_run)}); see "
                  f"{'its' if len(not_run) == 1 else 'their'} section below.**", ""]
    lines += [markdown_table(
        ["part", "study", "verification checks passed", "regressions passed", "findings",
         "run time, s"],
        [[part, r.title,
          f"{sum(c.passed for c in r.checks_of('verification'))}/"
          f"{len(r.checks_of('verification'))}",
          f"{sum(c.passed for c in r.checks_of('regression'))}/"
          f"{len(r.checks_of('regression'))}",
          len(r.checks_of("finding")), round(r.seconds, 1)]
         for part in parts for r in results if study_part(r.key) == part]), ""]
    if failed:
        lines += ["Failed checks:", ""] + [f"- {r.title}: {c.name} = {_cell(c.value)} "
                                           f"(band {c.band_text()})" for r, c in failed] + [""]
    lines += ["## Requirements and intended use", "", INTENDED_USE, "",
              markdown_table(["requirement", "value", "unit", "intended use, and how bands "
                              "follow from it"],
                             [[r.key, r.value, r.unit, r.use] for r in REQUIREMENTS.values()]),
              ""]
    for part in parts:
        members = [r for r in results if study_part(r.key) == part]
        lines += [f"## {part}", "", PARTS.get(part, ""), ""]
        if not members:
            lines += ["(No study of this part in this report.)", ""]
        for result in members:
            lines += [f"### {result.title}", "", result.text.strip(), ""]
            for heading, kind, table in (("Checks", "verification", _checks_table),
                                         ("Regressions", "regression", _regressions_table),
                                         ("Findings", "finding", _findings_table)):
                if result.checks_of(kind):
                    lines += [f"#### {heading}", "", table(result.checks_of(kind)), ""]
            for table in result.tables:
                output.write_text(f"csv/{table.key}.csv", _csv_text(table.columns, table.rows))
                lines += [f"#### {table.title}", "", markdown_table(table.columns, table.rows),
                          ""]
                if table.note:
                    lines += [table.note, ""]
                lines += [f"Data: [`csv/{table.key}.csv`](csv/{table.key}.csv)", ""]
            for figure_spec in result.figures:
                figure = Figure(figsize=figure_spec.size)
                figure_spec.draw(figure)
                output.save_figure(figure, f"figures/{figure_spec.filename}")
                lines += [f"![{figure_spec.caption}](figures/{figure_spec.filename})", "",
                          f"*{figure_spec.caption}*", ""]
    lines += ["## Environment", "", markdown_table(
        ["item", "value"],
        [["date (UTC)", environment["date_utc"]], ["git revision", environment["git_revision"]],
         ["python", environment["python"]], ["platform", environment["platform"]],
         ["cpu count", environment["cpu_count"]]]
        + [[f"{name} version", version] for name, version in environment["versions"].items()]
        + [[f"run time of {key}, s", seconds]
           for key, seconds in environment["study_seconds"].items()]), ""]
    output.write_json("report.json", _jsonable(data))
    output.write_text(REPORT_FILE, "\n".join(lines))
    return output.written[first:]


def check_dask_address(address):
    """A ParameterError naming ``--dask`` unless a Dask scheduler answers at ``address``
    (None: nothing to check): before any study runs, not when a study reaches it."""
    if address is not None:
        from verification.sweep.execute import dask_client

        client, owned = dask_client(address)
        if owned:
            client.close()


def generate_report(directory=None, quick=False, keys=None, progress=True, name="directory",
                    dask=None):
    """Run the studies and write the report; returns ``(results, paths)``.

    The location is checked and locked before any study runs (a bad one
    raises :class:`~galerkin.errors.OutputLocationError` at once, not after
    ten minutes of studies). ``directory`` defaults to
    :func:`report_directory`; a report in which a study failed to run goes
    to :func:`failed_report_directory` of the default instead, never over
    it. ``name`` is how the caller named the directory, for messages
    (``"--out"``); ``dask``, a scheduler address, runs the studies' sweeps there.
    """
    keys = study_keys(keys)
    default = directory is None
    directory = report_directory(quick, keys) if default else directory
    check_output_directory(directory, name)
    check_no_studies_dropped(directory, keys, name)
    check_dask_address(dask)
    with open_output_set(directory, name=name, kind="report",
                         legacy_members=REPORT_MEMBERS) as output:
        check_no_studies_dropped(directory, keys, name)  # again, now under the lock
        results = run_studies(quick=quick, keys=keys, progress=progress, dask=dask)
        _write_report(output, results, quick)
        if default and any(result.failed_to_run for result in results):
            output.move_to(failed_report_directory(directory), name)
    return results, output.written


__all__ = ["generate_report", "check_dask_address", "write_report", "report_directory",
           "failed_report_directory", "check_counts", "check_record", "summary_lines",
           "check_no_studies_dropped", "existing_studies", "markdown_table", "REPORT_FILE",
           "REPORT_MEMBERS"]
