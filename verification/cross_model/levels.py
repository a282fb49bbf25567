"""The cross-model study's levels and fixed parameters.

:data:`LEVELS` holds the discretisation levels of the quick and the full
study (:class:`Levels`); the constants around it are the parameters that do
not change between the two: the finest FE level, the complete-basis size run
with the FE road's integrator, the time windows of the RMS differences and
of the figures.
"""

from __future__ import annotations

from dataclasses import dataclass, fields


QUICK_DURATION = 1.2
"""s; every contact switch of the paper's example lies in 0.68-1.14 s."""

EVENT_WINDOW = (0.45, 1.2)
"""s; tyre-force RMS differences are taken over this window (bump edges,
all separations and landings), the same in the quick and the full study."""

SHORT_SEPARATION = 1e-3
"""s; a separation shorter than this counts as "short" (spurious chatter)."""

ALPHA_MODES = 200
"""Complete-basis Galerkin size run with the FE road's integrator. With
``rho_inf = 0.9`` its contact-loss times are converged in ``N`` to ~1e-9 s
(measured: N = 100, 200, 400 agree to 1e-9 s), because the unresolved modes
are numerically damped anyway."""

GALERKIN_FINEST = 100
"""Finest complete-basis Galerkin level propagated exactly in the full study
(80 in the quick one). The cost grows like ``N^3`` times the substeps, which
grow like ``N^2``: 5 s take ~5 s at N = 100, ~25 s at N = 160, >2 min at
N = 200."""

STATIC_REFERENCE_MODES = 500
"""Complete sine series for the static reference (static truncation error
below 1e-13 m at this N)."""

@dataclass(frozen=True)
class Levels:
    """The discretisation levels of one version of the study (quick or full).

    Attributes
    ----------
    duration : float
        Length of the runs, s.
    galerkin : tuple of int
        Complete-basis sizes ``N``, exact propagation; the last is the reference.
    odd : tuple of int
        Sizes ``N`` of the paper's odd basis, exact propagation.
    fem_rho : dict
        ``{rho_inf: element counts}``: FE road under generalized-alpha at ``dt``.
    bonded_fem : tuple of int
        Element counts run with separation off and ``rho_inf = 1``.
    bonded_fem_damped : tuple of int
        Element counts run with separation off and ``rho_inf = 0.9``.
    substep_fem : tuple of (int, int)
        ``(elements, substeps)``: FE runs (``rho_inf = 0.9``) at ``dt / substeps``,
        :data:`QUICK_DURATION` long.
    stability_scan : tuple of int
        Further element counts whose eigenvalues are computed (not run).
    """

    duration: float
    galerkin: tuple
    odd: tuple
    fem_rho: dict
    bonded_fem: tuple
    bonded_fem_damped: tuple
    substep_fem: tuple
    stability_scan: tuple

    @property
    def fem_levels(self):
        """Every element count run with separation on, ascending (list)."""
        return sorted({e for levels in self.fem_rho.values() for e in levels})

    def as_data(self):
        """JSON-ready: the fields in order, the keys of ``fem_rho`` as text."""
        data = {}
        for item in fields(self):
            value = getattr(self, item.name)
            data[item.name] = ({str(a): b for a, b in value.items()}
                               if isinstance(value, dict) else value)
        return data


LEVELS = {
    True: Levels(  # quick
        duration=QUICK_DURATION,
        galerkin=(20, 40, 80),
        odd=(5,),
        fem_rho={1.0: (16, 128), 0.9: (16, 32, 64, 128, 256)},
        bonded_fem=(32, 64, 128, 256),
        bonded_fem_damped=(),
        substep_fem=((128, 4),),
        stability_scan=()),
    False: Levels(  # full
        duration=5.0,
        galerkin=(12, 25, 50, GALERKIN_FINEST),
        odd=(5, 50),
        fem_rho={1.0: (16, 32, 64, 128, 256), 0.9: (16, 32, 64, 128, 256),
                 0.8: (128, 256)},
        bonded_fem=(16, 32, 64, 128, 256),
        bonded_fem_damped=(128,),
        substep_fem=((128, 4), (256, 4)),
        stability_scan=tuple(range(16, 129, 8))),
}
"""The levels of the quick (``True``) and the full (``False``) study."""

FEM_FINEST = 256
"""Finest FE level (both studies)."""

FEM_RHO1_PROBE = 128
"""FE level whose undamped (rho_inf = 1) run is shown in the zoom figure."""

FIGURE_WINDOW = (0.45, 1.2)
"""s; the time window of the road-deflection and tyre-force figures."""
