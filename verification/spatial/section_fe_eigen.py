"""Report section: the FE road's natural frequencies, O(h^4) from above."""

from __future__ import annotations

import math

import numpy as np

from ..study import Check, Section, Table
from .figures import eigen_figure
from .plan import EIGEN_MODES


def fe_eigen_section(family, eigen):
    """FE road frequencies: O(h^4) from above (table, order checks, figure)."""
    table = Table(
        "spatial_eigen_fem", "FE road natural frequencies against the exact ones "
        "(self-similar family; rad/s)",
        ["mode n", "elements", "h, m", "omega FE", "omega exact", "relative error",
         "pairwise order", f"used in fit (abs error > {eigen.floor:.2g})"], eigen.rows,
        note="Mode 1 is 99.93 % foundation (the FE error only acts on the bending share), "
             "so its error reaches the eigen-solver floor at once.")
    relative = eigen.relative
    upper_bound_violations = int(np.count_nonzero(relative[np.abs(relative) > eigen.floor] < 0))
    checks = []
    for mode in range(2, EIGEN_MODES + 1):
        value = eigen.orders.get(mode)
        checks.append(Check(f"FEM eigenfrequency order, mode {mode}",
                            math.nan if value is None else value, 3.9, 4.1,
                            note="cubic Hermite: O(h^4) for eigenvalues; levels with a "
                                 f"relative error above {eigen.floor:.2g} (ten times the "
                                 "measured eigen-solver floor)"))
    checks.append(Check("FE frequencies below the exact ones (count, above the floor)",
                        upper_bound_violations, 0, 0,
                        note="Rayleigh-Ritz: conforming FE frequencies are upper bounds"))
    return Section(checks=tuple(checks), tables=(table,),
                   figures=(eigen_figure(family, eigen),))
