"""The spatial-convergence study: the sine bases and the FE road refined on the paper's example.

The study itself is :func:`verification.study_spatial.spatial_study` (what is
refined, against which references and why is in that module's docstring);
this package holds its parts, one concept per module, general to specific:

:mod:`~verification.spatial.plan`
    :class:`~verification.spatial.plan.Plan`: the levels of the quick and the
    full study (:data:`~verification.spatial.plan.QUICK`,
    :data:`~verification.spatial.plan.FULL`), and the fixed parameters
    (dynamic window, eigenmodes examined, FE base mesh and ``rho_inf``, the
    switch agreement band).
:mod:`~verification.spatial.qois`
    The quantities of interest: their keys, labels and units.
:mod:`~verification.spatial.outcome`
    :class:`~verification.spatial.outcome.DynamicOutcome`: what the study keeps
    of one dynamic run; the RMS difference of two histories.
:mod:`~verification.spatial.inputs`
    :class:`~verification.spatial.inputs.StudyInputs`: what every part shares;
    every dynamic run is simulated once through its runner.
:mod:`~verification.spatial.sequence_analysis`
    :func:`~verification.spatial.sequence_analysis.analyse_sequence`: the
    convergence diagnostics of one QoI over levels (reference, errors, orders,
    GCI).
:mod:`~verification.spatial.rows`
    Rows and columns of the level tables and of the summary table.
:mod:`~verification.spatial.statics`
    The exact static sine series (tail sums) and a road model's static deflection.
``measure_*``
    The measurements, one record each: ``galerkin_static`` (both sine bases
    against the exact series), ``fe_family`` (statics and frequencies of the
    self-similar FE family), ``fe_eigen`` (its frequency errors),
    ``galerkin_dynamics`` (dynamic runs of both sine bases), ``fe_dynamics``
    (the FE road and its same-integrator reference).
``section_*``
    The report's sections (text, tables, checks, data) in report order:
    ``introduction``, ``galerkin_static``, ``fe_static``, ``fe_eigen``,
    ``galerkin_eigen``, ``galerkin_dynamics``, ``fe_dynamics``, ``summary``.
:mod:`~verification.spatial.figures`
    The study's figures (static errors, FE frequency errors, dynamic switch QoIs).
"""
