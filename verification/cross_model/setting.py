"""What every part of the cross-model study shares: the runs and their references.

:class:`Setting` names the study's runs (:class:`~verification.runs.Run`:
the sine road with exact propagation or generalized-alpha, the FE road
under generalized-alpha) and simulates each once through its
:class:`~verification.runs.Runner`; :func:`run_label` is how the tables name
a run; :func:`measure_references` makes the separation-on runs that the
comparisons are made against (:class:`References`).
"""

from __future__ import annotations

from dataclasses import dataclass

from ..runs import Run, Runner
from .levels import ALPHA_MODES, FEM_FINEST, Levels


RUN_OPTIONS = dict(full_history=False, tyre_reading="centre", check_stability=False)
"""Options of every run. The study computes every level's eigenvalues itself
(:func:`~verification.cross_model.spectra.max_real_part`) and integrates the
unstable meshes on purpose, so simulate's stability guard is off."""


@dataclass(frozen=True)
class Setting:
    """What every part of the study shares.

    Attributes
    ----------
    levels : Levels
    scenario : galerkin.scenario.Scenario
        The paper's example (its duration is replaced per run).
    runner : verification.runs.Runner
        Simulates each run once.
    """

    levels: Levels
    scenario: object
    runner: Runner

    @property
    def time_step(self):
        """The output step ``dt``, s."""
        return self.scenario.run.time_step

    @property
    def finest_modes(self):
        """``N`` of the complete-basis reference (exact propagation)."""
        return self.levels.galerkin[-1]

    @property
    def second_finest_modes(self):
        """``N`` of the complete-basis level below the reference."""
        return self.levels.galerkin[-2]

    def _run(self, duration, road, **options):
        scenario = self.scenario.replace(
            duration=self.levels.duration if duration is None else duration)
        return Run.of(scenario, road, **options, **RUN_OPTIONS)

    def galerkin(self, modes, basis="full", separation=True, duration=None):
        """Sine-series road, ``modes`` functions of ``basis``, exact propagation."""
        return self._run(duration, "galerkin", modes=modes, basis=basis, integrator="event",
                         separation=separation)

    def galerkin_alpha(self, modes, rho, separation=True, substeps=1, duration=None):
        """Complete-basis sine road under generalized-alpha (``rho_inf = rho``)."""
        return self._run(duration, "galerkin", modes=modes, basis="full",
                         integrator="event-implicit", spectral_radius=rho,
                         substeps=substeps, separation=separation)

    def fem(self, elements, rho, separation=True, substeps=1, duration=None):
        """FE road of ``elements`` elements under generalized-alpha (``rho_inf = rho``)."""
        return self._run(duration, "fem", elements=elements, integrator="event-implicit",
                         spectral_radius=rho, substeps=substeps, separation=separation)

    def result(self, run):
        """The result of ``run`` (simulated once)."""
        return self.runner(run)


def run_label(run):
    """How the tables name a run, e.g. ``"FEM E=128 alpha rho=0.9 dt/4"``."""
    if run.road == "fem":
        text = f"FEM E={run.option('elements')} alpha rho={run.option('spectral_radius'):g}"
    else:
        text = f"Galerkin {run.option('basis')} N={run.option('modes')}"
        text += (" exact" if run.option("integrator") == "event"
                 else f" alpha rho={run.option('spectral_radius'):g}")
    substeps = run.option("substeps", 1)
    if substeps != 1:
        text += f" dt/{substeps}"
    return text


@dataclass(frozen=True)
class References:
    """The separation-on runs that the comparisons are made against.

    Attributes
    ----------
    galerkin : SimulationResult
        Complete basis at the finest ``N``, exact propagation.
    fem : SimulationResult
        FE road, :data:`FEM_FINEST` elements, ``rho_inf = 0.9``.
    alpha : SimulationResult
        Complete basis, :data:`ALPHA_MODES` functions, the FE road's
        integrator (generalized-alpha, ``rho_inf = 0.9``).
    alpha_undamped : SimulationResult
        The same with ``rho_inf = 1``.
    galerkin_label, fem_label : str
        Table names of the first two.
    """

    galerkin: object
    fem: object
    alpha: object
    alpha_undamped: object
    galerkin_label: str
    fem_label: str


def measure_references(setting):
    """The separation-on runs the comparisons are made against (:class:`References`)."""
    galerkin_run = setting.galerkin(setting.finest_modes)
    fem_run = setting.fem(FEM_FINEST, 0.9)
    return References(galerkin=setting.result(galerkin_run), fem=setting.result(fem_run),
                      alpha=setting.result(setting.galerkin_alpha(ALPHA_MODES, 0.9)),
                      alpha_undamped=setting.result(setting.galerkin_alpha(ALPHA_MODES, 1.0)),
                      galerkin_label=run_label(galerkin_run), fem_label=run_label(fem_run))
