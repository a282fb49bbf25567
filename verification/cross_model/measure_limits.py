"""Measurements: what separates the two models, separation on.

:class:`Limits` (the table ``cross_model_limits``: modal truncation, FE
space, time integration, time step, numerical damping, the odd basis, each
as a difference of two runs), :class:`SwitchTimes` (the contact-loss-time
differences and switch counts the checks are stated on) and
:class:`FirstSeparation` (the integrator's ``Qbar`` error just before the
first separation, and the shift of the instant it predicts).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .comparisons import (common_length, first_separation_slope, loss_times,
                          tyre_force_rms_difference, window_mask)
from .levels import ALPHA_MODES, FEM_FINEST, QUICK_DURATION


@dataclass(frozen=True)
class Limits:
    """Separation on: what separates the two models.

    Attributes
    ----------
    rows : list
        Rows of the table ``cross_model_limits``.
    substeps : dict
        ``(elements, substeps) -> SimulationResult`` of the FE runs at ``dt / substeps``.
    """

    rows: list
    substeps: dict


def _difference_row(name, a, b):
    """A row of the limits table: the contact-loss and force differences ``a - b``."""
    loss = loss_times(a) - loss_times(b)
    first_a, first_b = a.first_separation_time, b.first_separation_time
    rms = tyre_force_rms_difference(a, b)
    return [name, float(loss[0]), float(loss[1]),
            None if first_a is None or first_b is None else first_a - first_b,
            f"{len(a.switches)} / {len(b.switches)}", float(rms.max())]


def measure_limits(setting, references):
    """Separation on: the differences of the table ``cross_model_limits`` (:class:`Limits`)."""
    levels, finest = setting.levels, setting.finest_modes
    galerkin, fem, alpha = references.galerkin, references.fem, references.alpha
    rows = [
        _difference_row(f"modal truncation: Galerkin exact N={setting.second_finest_modes} - "
                        f"N={finest}",
                        setting.result(setting.galerkin(setting.second_finest_modes)), galerkin),
        _difference_row(f"FE space, same integrator (rho 0.9): FEM E=128 - Galerkin "
                        f"N={ALPHA_MODES}", setting.result(setting.fem(128, 0.9)), alpha),
        _difference_row(f"FE space, same integrator (rho 0.9): FEM E={FEM_FINEST} - Galerkin "
                        f"N={ALPHA_MODES}", fem, alpha),
        _difference_row(f"time integration (same road): Galerkin N={ALPHA_MODES} alpha rho "
                        f"0.9 - Galerkin N={finest} exact", alpha, galerkin)]
    substeps = {}
    for e, sub in levels.substep_fem:
        substeps[(e, sub)] = setting.result(
            setting.fem(e, 0.9, substeps=sub, duration=QUICK_DURATION))
        rows.append(_difference_row(
            f"time step dt/{sub}: FEM E={e} rho 0.9 - Galerkin N={finest} exact",
            substeps[(e, sub)], galerkin))
    rows.append(_difference_row(
        f"total at dt: FEM E={FEM_FINEST} rho 0.9 - Galerkin N={finest} exact", fem, galerkin))
    undamped_elements = max(levels.fem_rho[1.0])
    undamped = setting.result(setting.fem(undamped_elements, 1.0))
    rows.append(_difference_row(
        f"no numerical damping (rho 1): FEM E={undamped_elements} - Galerkin N={ALPHA_MODES} "
        "alpha rho 1", undamped, references.alpha_undamped))
    rows.append(_difference_row(
        f"no numerical damping (rho 1): Galerkin N={ALPHA_MODES} alpha rho 1 - "
        f"Galerkin N={finest} exact", references.alpha_undamped, galerkin))
    odd_paper = setting.result(setting.galerkin(5, "odd"))
    rows.append(_difference_row(
        f"odd basis (paper) N=5 - complete basis N={finest}, both exact", odd_paper, galerkin))
    rows.append(_difference_row(
        f"odd basis (paper) N=5 exact - FEM E={FEM_FINEST} rho 0.9", odd_paper, fem))
    e_quarter, sub_quarter = levels.substep_fem[0]
    rows.append(_difference_row(
        f"odd basis (paper) N=5 exact - FEM E={e_quarter} rho 0.9 dt/{sub_quarter}", odd_paper,
        substeps[(e_quarter, sub_quarter)]))
    return Limits(rows, substeps)


@dataclass(frozen=True)
class SwitchTimes:
    """Separation on: contact-loss-time differences per wheel (arrays, s) and switch counts.

    Attributes
    ----------
    spatial : ndarray
        FEM :data:`FEM_FINEST` vs Galerkin :data:`ALPHA_MODES`, both generalized-alpha (rho 0.9).
    spatial_128 : ndarray
        The same with FEM E = 128.
    temporal : ndarray
        Galerkin generalized-alpha (rho 0.9) vs Galerkin exact.
    total : ndarray
        FEM finest (rho 0.9) vs Galerkin exact.
    substep_total : ndarray
        The first substep FE run vs Galerkin exact.
    first_separation_total : float
        ``|t_first|`` FEM finest vs Galerkin exact, s.
    truncation : float
        Largest change from the second-finest to the finest Galerkin level, s.
    switch_mismatch : int
        Largest ``|switches|`` difference, FEM rho 0.9 (``E >= 32``) vs Galerkin exact.
    undamped_switches : list of int
        Switches of FEM rho 1, per element count of ``levels.fem_rho[1.0]``.
    extra_switches_undamped : int
        Most switches of FEM rho 1 minus the Galerkin road's.
    """

    spatial: np.ndarray
    spatial_128: np.ndarray
    temporal: np.ndarray
    total: np.ndarray
    substep_total: np.ndarray
    first_separation_total: float
    truncation: float
    switch_mismatch: int
    undamped_switches: list
    extra_switches_undamped: int


def measure_switch_times(setting, references, limits):
    """Contact-loss-time differences and switch counts of the checks (:class:`SwitchTimes`)."""
    levels = setting.levels
    galerkin, fem, alpha = references.galerkin, references.fem, references.alpha
    damped = [setting.result(setting.fem(e, 0.9)) for e in levels.fem_rho[0.9] if e >= 32]
    undamped = [len(setting.result(setting.fem(e, 1.0)).switches) for e in levels.fem_rho[1.0]]
    second = setting.result(setting.galerkin(setting.second_finest_modes))
    return SwitchTimes(
        spatial=np.abs(loss_times(fem) - loss_times(alpha)),
        spatial_128=np.abs(loss_times(setting.result(setting.fem(128, 0.9))) - loss_times(alpha)),
        temporal=np.abs(loss_times(alpha) - loss_times(galerkin)),
        total=np.abs(loss_times(fem) - loss_times(galerkin)),
        substep_total=np.abs(loss_times(limits.substeps[levels.substep_fem[0]])
                             - loss_times(galerkin)),
        first_separation_total=abs(fem.first_separation_time - galerkin.first_separation_time),
        truncation=float(np.abs(loss_times(second) - loss_times(galerkin)).max()),
        switch_mismatch=max(abs(len(r.switches) - len(galerkin.switches)) for r in damped),
        undamped_switches=undamped,
        extra_switches_undamped=max(undamped) - len(galerkin.switches))


@dataclass(frozen=True)
class FirstSeparation:
    """The Galerkin reference at its first separation.

    Attributes
    ----------
    slope : float
        ``dQbar/dt`` just before it, N/s.
    first_kink : float
        The first road-slope jump, s.
    ringing : dict
        The generalized-alpha run's ``Qbar`` error over the 10 ms before it,
        N, and the shift of the instant it predicts and the measured one, s.
    """

    slope: float
    first_kink: float
    ringing: dict


def measure_first_separation(setting, references):
    """The Galerkin reference at its first separation (:class:`FirstSeparation`)."""
    exact, alpha = references.galerkin, references.alpha
    slope = first_separation_slope(exact)
    # the integrator's Qbar error just before the first separation, same road
    wheel = exact.switches[0].wheel
    before = window_mask(exact, (exact.first_separation_time - 0.01,
                                 exact.first_separation_time - 0.5 * setting.time_step))
    k = common_length(exact, alpha)
    gap = (exact.verifying_values[:k, wheel] - alpha.verifying_values[:k, wheel])[before[:k]]
    ringing = {"max_10ms_N": float(np.abs(gap).max()), "mean_10ms_N": float(gap.mean()),
               "last_sample_N": float(gap[-1]),
               "predicted_shift_s": float(abs(gap[-1] / slope)),
               "measured_shift_s": float(abs(alpha.first_separation_time
                                             - exact.first_separation_time))}
    return FirstSeparation(slope, setting.scenario.profile.kink_times()[0], ringing)
