"""What every part of the spatial study shares: :class:`StudyInputs`.

Its :meth:`StudyInputs.dynamic_run` is the one way the study simulates: each
dynamic run is a :class:`~verification.runs.Run` simulated once by the study's
:class:`~verification.runs.Runner`.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

from galerkin.stability import UnstableDiscretisationWarning

from ..runs import Run, Runner
from .plan import Plan


@dataclass(frozen=True)
class StudyInputs:
    """What every part of the study shares.

    Attributes
    ----------
    plan : Plan
    quick : bool
    scenario : Scenario
        The paper's example (5 s).
    window : Scenario
        The same, shortened to :data:`~verification.spatial.plan.DYNAMIC_DURATION`
        for the dynamic runs.
    runner : verification.runs.Runner
        Simulates each dynamic run once and keeps its
        :class:`~verification.spatial.outcome.DynamicOutcome`.
    """

    plan: Plan
    quick: bool
    scenario: object
    window: object
    runner: Runner

    def dynamic_run(self, scenario, road="galerkin", **options):
        """The :class:`~verification.spatial.outcome.DynamicOutcome` of
        ``simulate(scenario, road=road, **options)``.

        The run is a :class:`~verification.runs.Run` with ``allow_unstable=True``:
        unstable discretisations (the FE road on some meshes, docs/model.md §2.7)
        are integrated anyway - the study reports what they do, and the stability
        check that :func:`~galerkin.simulate` runs is kept in the outcome.
        """
        run = Run.of(scenario, road, allow_unstable=True, **options)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", UnstableDiscretisationWarning)
            return self.runner(run)
