"""Study 3: the complete-basis Galerkin road against the finite-element road.

The same vehicle on the same road beam, discretised two independent ways:
the sine series with the complete basis ``sin(n pi y / L)`` (growing ``N``,
:mod:`galerkin.road_models.sine`) and cubic-Hermite finite elements
(growing element count ``E``, :mod:`fem_reference`). For the linear,
always-in-contact problem the complete sine series is an exact modal
decomposition of the beam, so both must converge to the same solution
(docs/model.md §3); with unilateral tyres only the switch instants can separate
them. The study measures how close they get, finds what limits the
agreement, and quantifies the paper's odd-basis defect (docs/model.md §2.1)
against both.

Two integrators are involved and must be kept apart:

* ``event`` - exact propagation between located events, used for the
  Galerkin road (its modes up to ``N = 100``, 5e4 rad/s, are propagated
  exactly);
* ``event-implicit`` - generalized-alpha at the output step ``dt = 1e-4 s``
  (or ``dt / substeps``) with located switches, which the FE road needs
  (its spurious modes reach 1e6 rad/s). The Galerkin road is also run with
  it (``N = 200``) so that FE-versus-Galerkin differences can be split into
  a spatial part (same integrator) and a temporal part (same road).

Everything reported is computed here; nothing is typed in. ``quick=True``
shortens the run to 1.2 s (every contact switch of the paper's example lies
in 0.68-1.14 s) and uses fewer levels.

Layout: the parts live in the package :mod:`verification.cross_model`, one
concept per module. :func:`_study` first measures (the ``measure_*`` modules,
one function per measurement, each returning a small record:
:class:`~verification.cross_model.measure_modes.Eigenvalues`,
:class:`~verification.cross_model.measure_level_runs.LevelRuns`,
:class:`~verification.cross_model.measure_bonded.Bonded`,
:class:`~verification.cross_model.measure_limits.Limits`, ...; every
simulation goes through the one :class:`~verification.runs.Runner` of the
:class:`~verification.cross_model.setting.Setting`, so each runs once), then
assembles the report's sections (the ``section_*`` modules and
:mod:`~verification.cross_model.figures`), merged in report order by
:func:`~verification.study.merge_sections`.
"""

from __future__ import annotations

from galerkin.scenario import paper_scenario
from galerkin.threads import single_threaded_blas

from .cross_model.figures import figures_section
from .cross_model.levels import LEVELS
from .cross_model.measure_bonded import measure_bonded
from .cross_model.measure_level_runs import measure_level_runs
from .cross_model.measure_limits import (measure_first_separation, measure_limits,
                                         measure_switch_times)
from .cross_model.measure_modes import measure_eigenvalues, measure_high_modes
from .cross_model.measure_odd_basis import measure_odd_basis
from .cross_model.measure_static import measure_static_agreement
from .cross_model.section_bonded import bonded_section
from .cross_model.section_consequences import consequences_section
from .cross_model.section_data import data_section
from .cross_model.section_levels import levels_section
from .cross_model.section_limits import limits_section, static_section
from .cross_model.section_mesh_stability import mesh_stability_section
from .cross_model.section_odd_basis import odd_basis_section
from .cross_model.section_switches import switch_section
from .cross_model.setting import Setting, measure_references
from .runs import Runner
from .study import merge_sections


def cross_model_study(quick=False):
    """Galerkin (complete basis) versus FEM; see the module docstring."""
    # many small dense products and eigenproblems: multithreaded BLAS only adds
    # overhead (and is badly slowed on a shared machine), as in simulate()
    with single_threaded_blas():
        return _study(bool(quick))


def _study(quick):
    setting = Setting(LEVELS[quick], paper_scenario(), Runner())
    # measurements; the order of the runs is the order of report.json's run lists
    references = measure_references(setting)
    eigenvalues = measure_eigenvalues(setting)
    level_runs = measure_level_runs(setting, references, eigenvalues)
    bonded = measure_bonded(setting, eigenvalues)
    limits = measure_limits(setting, references)
    switch_times = measure_switch_times(setting, references, limits)
    high_modes = measure_high_modes(setting)
    static = measure_static_agreement(setting, references)
    odd_basis = measure_odd_basis(setting, references, limits)
    first_separation = measure_first_separation(setting, references)
    sections = [
        levels_section(setting, references, level_runs),
        limits_section(setting, references, limits, bonded, switch_times, static),
        bonded_section(setting, bonded, switch_times),
        switch_section(setting, references, switch_times, high_modes, first_separation,
                       bonded),
        odd_basis_section(setting, references, odd_basis, static),
        static_section(static),
        mesh_stability_section(setting, eigenvalues, bonded),
        consequences_section(setting, bonded, switch_times),
        figures_section(setting, references, level_runs, bonded),
        data_section(setting, level_runs, eigenvalues, bonded, static, first_separation),
    ]
    return merge_sections("cross_model", "Galerkin (complete basis) versus the finite-element road",
                          sections)
