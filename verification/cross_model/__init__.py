"""The cross-model study: the complete-basis Galerkin road against the FE road.

The study itself is :func:`verification.study_cross_model.cross_model_study`
(what it compares and why is in that module's docstring); this package holds
its parts, one concept per module, general to specific:

:mod:`~verification.cross_model.levels`
    The levels of the quick and the full study, and the fixed parameters.
:mod:`~verification.cross_model.setting`
    :class:`~verification.cross_model.setting.Setting`: the study's runs,
    each simulated once; run labels; the reference runs.
:mod:`~verification.cross_model.comparisons`
    Differences between two runs (tyre forces, vehicle coordinates,
    verifying values, contact-loss times) and what one run shows.
:mod:`~verification.cross_model.spectra`
    Eigenvalues of the coupled system, the road's top frequency, the decay
    of a mode under generalized-alpha.
``measure_*``
    The measurements, one record each: ``modes`` (eigenvalues per level,
    unresolved road modes), ``level_runs`` (every level, separation on),
    ``bonded`` (separation off), ``limits`` (what separates the models,
    switch times, the first separation), ``static``, ``odd_basis``.
``section_*``
    The report's sections (text, tables, checks) in report order: ``levels``,
    ``limits`` (and the static check), ``bonded``, ``switches``,
    ``odd_basis``, ``mesh_stability``, ``consequences``, ``data``.
:mod:`~verification.cross_model.figures`
    The study's figures.
"""
