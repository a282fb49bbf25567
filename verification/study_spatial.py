"""Spatial convergence of the road discretisations on the paper's example.

Three discretisations of the road beam are refined on the paper's example
(:func:`galerkin.scenario.paper_scenario`):

* the paper's odd sine basis ``sin((2l-1) pi y / L)``, ``l = 1..N``;
* the complete sine basis ``sin(n pi y / L)``, ``n = 1..N``;
* the cubic-Hermite finite-element road (:mod:`fem_reference`).

Quantities of interest (QoIs) and their references
--------------------------------------------------
Static deflection under each wheel
    Exact: the complete sine series of the static beam problem
    (:func:`verification.references.exact_static_terms`), summed to
    :data:`~verification.references.EXACT_TERMS` terms, independently of the
    solver. The static tyre force is ``(M_b + M_c) g / 2`` per wheel (Eq. 52;
    vertical equilibrium and symmetry), so the static road problem is known in
    closed form.
Beam natural frequencies
    Exact: ``omega_n^2 = (k_S + (EI/b_B)(n pi/L)^4) / (rho h_B)``
    (:func:`verification.references.beam_frequencies`). FE values from a sparse
    shift-invert generalised eigen-solve of the road's own ``M, K``.
Dynamic QoIs of the coupled run
    Contact-loss time per wheel, first separation instant, peak tyre force
    per wheel, peak body vertical acceleration, and the RMS difference of the
    tyre-force histories. No exact value exists: errors are measured against
    the Richardson extrapolate where the three finest levels are in the
    asymptotic range, else against the finest level (the tables say which).

Run settings
------------
The dynamic runs cover ``[0, DYNAMIC_DURATION]`` of the paper's 5-s run: the
road excitation ends at 1.13 s (end of the left bump) and every contact
switch of the example lies before it; a check compares a 5-s run with the
shortened one. The Galerkin runs use the exact-propagation integrator
(``"event"``) with ``substeps=1``: the propagator is exact for any internal
step, the substeps only refine the detection of brief excursions of the
verifying value between samples; a check compares ``substeps=1`` with the
automatic choice (``omega_max h <= pi/4``) on one level. The FE road is
integrated with ``"event-implicit"`` (generalized-alpha, dt = 1e-4 s) at
``rho_inf =`` :data:`~verification.spatial.plan.FE_SPECTRAL_RADIUS`; see the study
text for why.

The orders are in the level size ``h``: ``1/N`` for the sine bases and the
largest element length (m) for the FE road. ``error ~ h**p`` is ``N**-p``.

Layout
------
The parts live in the package :mod:`verification.spatial`, one concept per
module. :func:`spatial_study` first measures (the ``measure_*`` modules, one
function per part of the study, each returning a record:
:class:`~verification.spatial.measure_galerkin_static.GalerkinStatic`,
:class:`~verification.spatial.measure_fe_family.FeFamily`,
:class:`~verification.spatial.measure_fe_eigen.FeEigen`,
:class:`~verification.spatial.measure_galerkin_dynamics.GalerkinDynamics`,
:class:`~verification.spatial.measure_fe_dynamics.FeDynamics`), then turns the
records into the report's sections (the ``section_*`` modules: paragraph,
checks, tables, figures, data), merged in report order by
:func:`~verification.study.merge_sections`. Every dynamic run is a
:class:`~verification.runs.Run` simulated once by the study's
:class:`~verification.runs.Runner`
(:meth:`~verification.spatial.inputs.StudyInputs.dynamic_run`), which keeps
only its :class:`~verification.spatial.outcome.DynamicOutcome`.
"""

from __future__ import annotations

import time

from galerkin.scenario import paper_scenario
from galerkin.threads import single_threaded_blas

from .runs import Runner
from .spatial.inputs import StudyInputs
from .spatial.measure_fe_dynamics import measure_fe_dynamics
from .spatial.measure_fe_eigen import measure_fe_eigen
from .spatial.measure_fe_family import measure_fe_family
from .spatial.measure_galerkin_dynamics import measure_galerkin_dynamics
from .spatial.measure_galerkin_static import measure_galerkin_static
from .spatial.outcome import dynamic_outcome
from .spatial.plan import DYNAMIC_DURATION, FULL, QUICK
from .spatial.section_fe_dynamics import fe_dynamics_section
from .spatial.section_fe_eigen import fe_eigen_section
from .spatial.section_fe_static import fe_static_section
from .spatial.section_galerkin_dynamics import galerkin_dynamics_section
from .spatial.section_galerkin_eigen import galerkin_eigen_section
from .spatial.section_galerkin_static import galerkin_static_section
from .spatial.section_introduction import introduction_section
from .spatial.section_summary import summary_section
from .spatial.statics import exact_static_series
from .study import merge_sections


TITLE = "Spatial convergence: sine bases and FE road"


def spatial_study(quick=False):
    """Spatial convergence of the odd and complete sine bases and the FE road.

    Parameters
    ----------
    quick : bool
        Reduced level sets (about 20 s on two shared cores); the full study
        takes about 1.5 minutes.

    Returns
    -------
    StudyResult
    """
    started = time.perf_counter()
    plan = QUICK if quick else FULL
    scenario = paper_scenario()
    inputs = StudyInputs(plan=plan, quick=quick, scenario=scenario,
                         window=scenario.replace(duration=DYNAMIC_DURATION),
                         runner=Runner(keep=dynamic_outcome))
    with single_threaded_blas():
        exact = exact_static_series(scenario)
        galerkin_static = measure_galerkin_static(inputs, exact)
        fe_family = measure_fe_family(inputs, exact)
        fe_eigen = measure_fe_eigen(inputs, fe_family)
        dynamics = measure_galerkin_dynamics(inputs)
        fe_dynamics = measure_fe_dynamics(inputs, dynamics)
        sections = [
            introduction_section(inputs),
            galerkin_static_section(inputs, exact, galerkin_static),
            fe_static_section(exact, galerkin_static, fe_family),
            fe_eigen_section(fe_family, fe_eigen),
            galerkin_eigen_section(inputs, fe_family, fe_eigen),
            galerkin_dynamics_section(inputs, dynamics),
            fe_dynamics_section(inputs, dynamics, fe_dynamics),
            summary_section([galerkin_static, fe_family, dynamics, fe_dynamics]),
        ]
    result = merge_sections("spatial", TITLE, sections)
    result.seconds = time.perf_counter() - started
    return result
