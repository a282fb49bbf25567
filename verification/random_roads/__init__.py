"""The random-road study: lift-off and the dynamic load on ISO 8608 roads, by class and speed.

The study itself is :func:`verification.study_random_roads.random_roads_study`;
this package holds its parts, one concept per module, general to specific:

:mod:`~verification.random_roads.plan`
    The cells (class by speed), the roads and run-in, the seeds of the quick
    and full forms (:data:`~verification.random_roads.plan.QUICK`,
    :data:`~verification.random_roads.plan.FULL`).
:mod:`~verification.random_roads.response`
    The linear system's frequency response of the tyre forces.
:mod:`~verification.random_roads.spectra`
    The tyre force's variance from the spectrum (the images of the straight
    lines between samples included), Rice's crossing rate.
:mod:`~verification.random_roads.lattice`
    The Gaussian model of the crossings on the kink lattice (by a jump at the
    kinks and within the pieces between them).
:mod:`~verification.random_roads.estimates`
    Bootstrap and Wilson intervals over the seeds.
:mod:`~verification.random_roads.runs`
    The runs, one sweep (:mod:`verification.sweep`) per cell.
"""
