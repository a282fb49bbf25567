"""Measurement: the paper's odd basis against the complete basis and the FE road.

:func:`measure_odd_basis` compares the road under the wheels and the
contact losses of each odd-basis level and of the two references
(:class:`OddBasisComparison`, the rows of the table ``cross_model_odd_basis``).
"""

from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np

from .comparisons import (common_length, loss_times, tyre_force_rms_difference,
                          wheel_deflection_difference)
from .levels import FEM_FINEST
from .setting import run_label


@dataclass(frozen=True)
class OddBasisComparison:
    """Separation on: the road under the wheels and the contact losses of one run.

    Distances in m, times in s, forces in N; ``*_vs_fem`` against the FE
    reference, ``*_vs_galerkin`` against the complete basis (exact),
    ``*_vs_quarter_step`` against the first FE run at ``dt / substeps``.
    """

    label: str
    wheel_difference: float
    deflection_vs_fem_left: float
    deflection_vs_fem_right: float
    loss_left: float
    loss_right: float
    loss_vs_fem_left: float
    loss_vs_fem_right: float
    loss_vs_galerkin_left: float
    loss_vs_galerkin_right: float
    rms_vs_galerkin: float
    rms_vs_fem: float
    loss_vs_quarter_step_left: float
    loss_vs_quarter_step_right: float

    def cells(self):
        """The row of the table ``cross_model_odd_basis``."""
        return [getattr(self, item.name) for item in fields(self)]


def _odd_basis_comparison(label, result, references, quarter):
    fem = references.fem
    k = common_length(result, fem)
    deflection = np.abs(result.road_deflection[:k] - fem.road_deflection[:k]).max(axis=0)
    losses = loss_times(result)
    return OddBasisComparison(
        label, wheel_deflection_difference(result), float(deflection[0]), float(deflection[1]),
        losses[0], losses[1], *(losses - loss_times(fem)),
        *(losses - loss_times(references.galerkin)),
        float(tyre_force_rms_difference(result, references.galerkin).max()),
        float(tyre_force_rms_difference(result, fem).max()), *(losses - loss_times(quarter)))


def odd_basis_runs(setting):
    """The odd-basis levels, then the two references: the runs of the odd-basis table."""
    return ([setting.galerkin(n, "odd") for n in setting.levels.odd]
            + [setting.galerkin(setting.finest_modes), setting.fem(FEM_FINEST, 0.9)])


def measure_odd_basis(setting, references, limits):
    """One comparison per run of :func:`odd_basis_runs` (the FE reference last)."""
    quarter = limits.substeps[setting.levels.substep_fem[0]]  # the most accurate FE run
    return [_odd_basis_comparison(run_label(run), setting.result(run), references, quarter)
            for run in odd_basis_runs(setting)]
