"""Measurements: the coupled system's eigenvalues per level, and the unresolved road modes.

:class:`Eigenvalues` (stability of every level, both wheels in contact) and
:class:`HighModes` (the road modes that the output step does not resolve and
their decay under generalized-alpha); :func:`growth_under_alpha` is what
generalized-alpha makes of an unstable mesh's growing mode.
"""

from __future__ import annotations

from dataclasses import dataclass

from galerkin.road_models.sine import galerkin_road
from fem_reference.road_model_fem import fem_road

from ..references import beam_frequencies
from .levels import FEM_FINEST
from .spectra import alpha_decay_rate, max_real_part, road_frequency_range


@dataclass(frozen=True)
class Eigenvalues:
    """Stability of the coupled system per level, both wheels in contact.

    Attributes
    ----------
    by_model : dict
        ``("galerkin", N)`` (complete basis) or ``("fem", E)`` ->
        ``(max Re lambda 1/s, |lambda| rad/s)``; the Galerkin levels, the FE
        levels, then the other meshes of the scan.
    odd_basis : dict
        ``N -> (max Re lambda, |lambda|)`` of the paper's odd basis.
    element_sizes : dict
        ``E -> (smallest, largest)`` element length, m.
    patch_mean : dict
        ``E -> max Re lambda`` (1/s) with the patch-mean reading (``E <= 128``).
    """

    by_model: dict
    odd_basis: dict
    element_sizes: dict
    patch_mean: dict

    @property
    def meshes(self):
        """Every element count examined, ascending."""
        return sorted(self.element_sizes)

    @property
    def unstable_meshes(self):
        """Element counts with a positive largest real part."""
        return [e for e in self.meshes if self.by_model[("fem", e)][0] > 0]


def measure_eigenvalues(setting):
    """Largest real part per level, both wheels in contact (:class:`Eigenvalues`)."""
    base, levels = setting.scenario, setting.levels
    by_model = {("galerkin", n): max_real_part(galerkin_road(base, n, "full"), base)
                for n in levels.galerkin}
    scan_only = sorted(set(levels.stability_scan) - set(levels.fem_levels))
    sizes = {}
    for elements in levels.fem_levels + scan_only:
        road = fem_road(base, elements)
        by_model[("fem", elements)] = max_real_part(road, base)
        sizes[elements] = (road.description["smallest_element"],
                           road.description["largest_element"])
    patch_mean = {e: max_real_part(fem_road(base, e), base, tyre_reading="patch-mean")[0]
                  for e in sorted(sizes) if e <= 128}
    odd_basis = {n: max_real_part(galerkin_road(base, n, "odd"), base) for n in levels.odd}
    return Eigenvalues(by_model, odd_basis, sizes, patch_mean)


def growth_under_alpha(eigenvalues, step, elements=64):
    """``{rho_inf: growth rate 1/s}`` of the unstable mode of mesh ``elements`` under
    generalized-alpha at ``step`` s, or None when that mesh is stable (or not examined)."""
    key = ("fem", elements)
    if key not in eigenvalues.by_model or eigenvalues.by_model[key][0] <= 0:
        return None
    real, magnitude = eigenvalues.by_model[key]
    return {rho: -alpha_decay_rate(rho, magnitude, -real, step) for rho in (1.0, 0.9)}


@dataclass(frozen=True)
class HighModes:
    """The road modes that ``dt`` does not resolve, under generalized-alpha.

    Attributes
    ----------
    sigma : float
        Decay rate of every road mode, ``c_S / (2 rho h_B)``, 1/s.
    modes : tuple of (float, str)
        ``(omega rad/s, name)``: beam mode 40, the Galerkin road's highest, the
        patch-load cut-off, the FE road's highest.
    cutoff : int
        ``n ~ 2 L / b_L``, the patch-load sinc zero.
    decay : dict
        ``(rho_inf, name) -> numerical decay rate``, 1/s.
    rows : list
        Rows of the table ``cross_model_high_modes``.
    """

    sigma: float
    modes: tuple
    cutoff: int
    decay: dict
    rows: list

    @property
    def galerkin_top(self):
        """``(omega, name)`` of the Galerkin road's highest mode."""
        return self.modes[1]

    @property
    def fem_top(self):
        """``(omega, name)`` of the FE road's highest mode."""
        return self.modes[3]


def measure_high_modes(setting):
    """The unresolved road modes and their decay under generalized-alpha (:class:`HighModes`)."""
    base, dt = setting.scenario, setting.time_step
    beam, vehicle = base.road_beam, base.vehicle
    sigma = beam.foundation_damping / (2.0 * beam.mass_per_area)
    omega_fem = road_frequency_range(fem_road(base, FEM_FINEST))
    omega_galerkin = road_frequency_range(galerkin_road(base, setting.finest_modes, "full"))
    cutoff = int(round(2 * beam.length / vehicle.wheel_width))  # patch-load sinc zero

    def beam_mode(n):
        return float(beam_frequencies(beam, n))

    modes = ((beam_mode(40), "beam mode n=40"),
             (omega_galerkin, f"beam mode n={setting.finest_modes} (Galerkin highest)"),
             (beam_mode(cutoff), f"beam mode n={cutoff} (patch-load cut-off 2L/b_L)"),
             (omega_fem, f"FEM E={FEM_FINEST} highest mode"))
    rows, decay = [], {}
    for rho in (1.0, 0.9, 0.8):
        for omega, name in modes:
            rate = alpha_decay_rate(rho, omega, sigma, dt)
            decay[(rho, name)] = rate
            rows.append([rho, name, omega, omega * dt, sigma / omega, sigma, rate])
    return HighModes(sigma, modes, cutoff, decay, rows)
