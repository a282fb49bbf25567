"""The report's studies: the registry and how they run.

:data:`STUDIES` lists the verification studies in report order; :func:`run_studies`
runs them. A study that raises does not stop the others: :func:`run_study`
records it as failed (:func:`verification.study.failed_study`: its error and
traceback, one failed check). The report itself - Markdown, figures, CSV and
JSON written as one output set - is written by :mod:`halfcar.report`
(``halfcar report``, the project's main job).
"""

from __future__ import annotations

import inspect
import sys
import time

from galerkin.registry import Registry

from .study import ProgressLines, failed_study

STUDIES = Registry("study", "--only", {
    "paper_example": "verification.study_paper_example:paper_example_study",
    "published": "verification.study_published:published_study",
    "model_form": "verification.study_model_form:model_form_study",
    "closed_form": "verification.study_closed_form:closed_form_study",
    "manufactured": "verification.study_manufactured:manufactured_study",
    "invariance": "verification.study_invariance:invariance_study",
    "spatial": "verification.study_spatial:spatial_study",
    "temporal": "verification.study_temporal:temporal_study",
    "cross_model": "verification.study_cross_model:cross_model_study",
    "gap": "verification.study_gap:gap_study",
    "stability": "verification.study_stability:stability_study",
    "speed": "verification.study_speed:speed_study",
    "profiles": "verification.study_profiles:profiles_study",
    "sweep": "verification.study_sweep:sweep_study",
    "random_roads": "verification.study_random_roads:random_roads_study",
})
"""Studies in run order: key -> ``"module:function"`` (or the study function)."""

PARTS = {
    "Code verification": (
        "Is the model solved as documented? Closed forms, exact series, invariances, "
        "theorems (Rayleigh-Ritz, passivity, the work-energy identity), observed orders "
        "against exact references, and independent integrators. (Manufactured solutions "
        "belong here.)"),
    "Solution verification": (
        "How large is the numerical error of each headline quantity? Convergence in the "
        "modes N, the mesh and the time step, with the method and the safety factor of "
        "each uncertainty stated (GCI only within its domain, a range bound otherwise)."),
    "Model-form uncertainty": (
        "What do the modelling choices the paper leaves open, and the inputs' "
        "uncertainty, do to the headline quantities, beside their numerical uncertainty?"),
    "External comparison and validation status": (
        "The paper's published values against this project's computation, and which "
        "levels of a validation hierarchy have measured data."),
    "Inputs, sweeps and speed": (
        "The road-profile generators, the sweep machinery and the solver's speed and "
        "accuracy against the independent reference."),
}
"""The report's parts, in report order: title -> what the part answers."""

STUDY_PARTS = {
    "closed_form": "Code verification", "manufactured": "Code verification",
    "invariance": "Code verification",
    "temporal": "Code verification", "stability": "Code verification",
    "paper_example": "Solution verification", "spatial": "Solution verification",
    "cross_model": "Solution verification", "gap": "Solution verification",
    "model_form": "Model-form uncertainty",
    "published": "External comparison and validation status",
    "speed": "Inputs, sweeps and speed", "profiles": "Inputs, sweeps and speed",
    "sweep": "Inputs, sweeps and speed",
}
"""Study key -> the part of :data:`PARTS` it is reported in (a new study adds itself)."""


def study_part(key):
    """The part of :data:`PARTS` study ``key`` is reported in ("Other studies" if none)."""
    return STUDY_PARTS.get(key, "Other studies")


def study_keys(keys=None):
    """The study keys to run, in the order given, duplicates dropped; all by default."""
    if keys is None:
        return list(STUDIES)
    keys = list(dict.fromkeys(keys))
    for key in keys:
        STUDIES.entry(key)  # ParameterError naming --only, with the closest key
    return keys


def load_study(key):
    """The study function registered under ``key``."""
    return STUDIES[key]


def run_study(key, quick=False, progress=None, dask=None):
    """Run study ``key``; a study that raises gives its :func:`failed_study` record.

    ``progress`` and ``dask`` go to a study that takes them (a parameter of that
    name): ``progress`` is told its runs as they end, ``dask`` (a scheduler address)
    runs its sweeps on a Dask cluster (:func:`verification.sweep.run_design`).
    Interrupts (``KeyboardInterrupt``, SIGTERM) are not caught: they end the report.
    """
    started = time.perf_counter()
    try:
        study = load_study(key)
        taken = inspect.signature(study).parameters
        told = {name: value for name, value in (("progress", progress), ("dask", dask))
                if value is not None and name in taken}
        result = study(quick=quick, **told)
    except Exception as error:  # noqa: BLE001 - a defect of the study: recorded, reported
        result = failed_study(key, error)
    result.seconds = time.perf_counter() - started
    return result


def run_studies(quick=False, keys=None, progress=True, stream=None, dask=None):
    """Run the studies (all, or ``keys``) and return their results in order.

    Every study runs, whatever an earlier one did: one that raises is
    recorded as failed (:func:`run_study`). With ``progress``, each study's start
    and end and a long study's runs (:class:`~verification.study.ProgressLines`)
    are written to ``stream`` (stderr); ``dask`` goes to the studies that take it.
    """
    stream = stream or sys.stderr
    keys = list(STUDIES) if keys is None else list(keys)
    results = []
    for index, key in enumerate(keys, 1):
        if progress:
            stream.write(f"[{index}/{len(keys)}] {key} ...\n")
            stream.flush()
        result = run_study(key, quick, ProgressLines(stream, f"[{index}/{len(keys)}] {key}")
                           if progress else None, dask)
        if progress:
            if result.failed_to_run:
                stream.write(f"[{index}/{len(keys)}] {key}: FAILED TO RUN after "
                             f"{result.seconds:.1f} s: {result.error['type']}: "
                             f"{result.error['message']}\n")
            else:
                counted = [check for check in result.checks if check.counted]
                failed = sum(not check.passed for check in counted)
                findings = len(result.checks) - len(counted)
                stream.write(f"[{index}/{len(keys)}] {key}: {len(counted) - failed}/"
                             f"{len(counted)} checks passed"
                             + (f", {findings} findings" if findings else "")
                             + f" in {result.seconds:.1f} s\n")
            stream.flush()
        results.append(result)
    return results


__all__ = ["STUDIES", "PARTS", "STUDY_PARTS", "study_part", "study_keys", "load_study", "run_study", "run_studies"]
