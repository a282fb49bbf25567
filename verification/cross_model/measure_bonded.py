"""Measurement: separation off (bilateral tyres), every run against the complete basis.

Each run is compared with the complete basis propagated exactly and with
the complete basis under the FE road's integrator (:class:`BondedComparison`);
:func:`measure_bonded` collects them and the observed order in the element
size (:class:`Bonded`).
"""

from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np

from ..convergence import fitted_order
from .comparisons import vehicle_difference, verifying_difference
from .levels import ALPHA_MODES
from .setting import run_label


@dataclass(frozen=True)
class BondedComparison:
    """Separation off: one run against the two complete-basis references.

    Attributes
    ----------
    label : str
    vehicle_vs_exact, vehicle_vs_alpha : float
        Largest relative vehicle-coordinate difference (:func:`vehicle_difference`)
        to the exact and to the generalized-alpha reference.
    qbar_vs_exact : float
        ``max |dQbar|`` to the exact reference, N.
    damper_share : float or None
        ``1 - max |k_L d(dz)| / max |dQbar|``: the tyre damper's part.
    qbar_vs_alpha : float
        ``max |dQbar|`` to the generalized-alpha reference, N.
    qbar_vs_exact_late : float
        ``max |dQbar|`` to the exact reference over the last 0.5 s, N.
    road_deflection_vs_exact : float
        Largest road-deflection difference to the exact reference, m.
    """

    label: str
    vehicle_vs_exact: float
    vehicle_vs_alpha: float
    qbar_vs_exact: float
    damper_share: object
    qbar_vs_alpha: float
    qbar_vs_exact_late: float
    road_deflection_vs_exact: float

    def cells(self):
        """The row of the table ``cross_model_bonded``."""
        return [getattr(self, item.name) for item in fields(self)]


@dataclass(frozen=True)
class Bonded:
    """Separation off (bilateral tyres).

    Attributes
    ----------
    exact : SimulationResult
        Complete basis at the finest ``N``, exact propagation.
    alpha : SimulationResult
        Complete basis, :data:`ALPHA_MODES`, generalized-alpha ``rho_inf = 1``.
    rows : list of BondedComparison
        In table order.
    by_model : dict
        ``"alpha"``, ``E`` (``rho_inf = 1``) or ``(E, 0.9)`` -> BondedComparison.
    order : OrderFit
        Of ``vehicle_vs_alpha`` in the largest element size (``E >= 32``).
    """

    exact: object
    alpha: object
    rows: list
    by_model: dict
    order: object


def _bonded_comparison(setting, run, exact, alpha):
    result = setting.result(run)
    duration = setting.levels.duration
    qbar_exact, spring_exact = verifying_difference(result, exact)
    qbar_alpha, _ = verifying_difference(result, alpha)
    qbar_late, _ = verifying_difference(result, exact, (duration - 0.5, duration))
    return BondedComparison(
        run_label(run), vehicle_difference(result, exact, exact),
        vehicle_difference(result, alpha, exact), qbar_exact,
        1.0 - spring_exact / qbar_exact if qbar_exact > 0 else None, qbar_alpha, qbar_late,
        float(np.abs(result.road_deflection - exact.road_deflection[:result.times.size]).max()))


def measure_bonded(setting, eigenvalues):
    """Separation off: every run against the two complete-basis references (:class:`Bonded`)."""
    levels = setting.levels
    exact = setting.result(setting.galerkin(setting.finest_modes, separation=False))
    alpha = setting.result(setting.galerkin_alpha(ALPHA_MODES, 1.0, separation=False))

    def compare(run):
        return _bonded_comparison(setting, run, exact, alpha)

    second = compare(setting.galerkin(setting.second_finest_modes, separation=False))
    by_model = {"alpha": compare(setting.galerkin_alpha(ALPHA_MODES, 1.0, separation=False))}
    for e in levels.bonded_fem:
        by_model[e] = compare(setting.fem(e, 1.0, separation=False))
    for e in levels.bonded_fem_damped:
        by_model[(e, 0.9)] = compare(setting.fem(e, 0.9, separation=False))
    fitted = [e for e in levels.bonded_fem if e >= 32]
    order = fitted_order([eigenvalues.element_sizes[e][1] for e in fitted],
                         [by_model[e].vehicle_vs_alpha for e in fitted])
    return Bonded(exact, alpha, [second, *by_model.values()], by_model, order)
