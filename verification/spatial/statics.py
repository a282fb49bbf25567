"""The static problem of the spatial study: the exact sine series and a road model's static state.

:class:`ExactStatic` holds the tail sums of the exact series
(:func:`verification.references.exact_static_terms`) under both wheels: the
error of every partial sum and its triangle-inequality bound.
:func:`static_road_deflection` is what a discretisation gives.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from galerkin.static import static_state
from galerkin.system import CoupledSystem

from ..references import exact_static_terms


def tail_sums(terms):
    """``tails[:, N] = sum_{n > N} terms[:, n-1]``, summed smallest first.

    Parameters
    ----------
    terms : ndarray, shape (k, m)

    Returns
    -------
    ndarray, shape (k, m + 1)
        ``tails[:, 0]`` is the whole sum, ``tails[:, m]`` is 0.
    """
    reverse = np.cumsum(terms[:, ::-1], axis=1)[:, ::-1]
    return np.hstack([reverse, np.zeros((terms.shape[0], 1))])


@dataclass(frozen=True)
class ExactStatic:
    """The exact static sine series under both wheels, as tail sums.

    Attributes
    ----------
    tails : ndarray, shape (2, EXACT_TERMS + 1)
        ``tails[j, N]``: the series' tail beyond ``N`` terms (the error of the
        ``N``-term partial sum), m; ``tails[:, 0]`` is the exact deflection.
    bounds : ndarray, shape (2, EXACT_TERMS + 1)
        ``sum_{n > N} |t_n|``: the triangle-inequality bound of the tail, m.
    """

    tails: np.ndarray
    bounds: np.ndarray

    @property
    def deflection(self):
        """The exact static deflection under each wheel, m (down negative)."""
        return self.tails[:, 0]


def exact_static_series(scenario):
    """:class:`ExactStatic` of ``scenario`` from the exact series' terms."""
    terms = exact_static_terms(scenario)
    return ExactStatic(tails=tail_sums(terms), bounds=tail_sums(np.abs(terms)))


def static_road_deflection(scenario, road):
    """Static road deflection under the wheels (m) on road model ``road``."""
    return static_state(CoupledSystem(scenario, road)).road_deflections
