"""The mechanism: the damping the tyre damper gives each road mode.

Why a discretisation can be unstable (docs/model.md §2.6-2.7): the paper reads
the tyre deflection at the patch centre but spreads the tyre force over the
patch. Take a road mode ``phi_k`` of the road alone, normalised to unit
(physical) modal mass, with centre value ``chi_jk`` and patch mean ``pi_jk``
under wheel ``j``. To first order in the tyre coupling its eigenvalue moves
from ``-alpha/2 + i omega_k`` (``alpha = c_S / (rho h_B)``, the foundation's
modal damping rate, the same for every mode) by about ``-eps_k / 2`` in real
part, where

    eps_k = c_L sum_j s_j chi_jk pi_jk        (1/s)

is the damping the tyre damper gives the mode: it acts on the velocity at
the centre and its reaction is spread over the patch. A mode whose centre
value and patch mean have opposite signs gets *negative* damping, and the
mode grows when ``eps_k < -alpha``. :func:`modal_tyre_damping` computes
``eps_k`` numerically for any road model, :func:`sine_tyre_damping` in
closed form for the sine bases (``pi = sinc(n pi b_L / 2L) chi``; the most
negative sinc, -0.2172, bounds ``eps`` from below by ``-0.434 c_L /
(rho h_B b_B L / 2)`` = -6.4 1/s for the paper's data against ``alpha`` = 24
1/s: every sine basis is stable). With the patch-mean reading
``eps_k = c_L sum_j s_j pi_jk^2 >= 0`` and, exactly, the coupled matrices
are symmetric after the row scaling ``row_scale`` of the road model, so the
system is passive: no eigenvalue with a positive real part, for any mesh or
basis, and the work-energy identity of :func:`galerkin.energy.energy_balance`
holds exactly.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..augmented import as_dense
from ..errors import ParameterError
from .matrices import active_wheels, road_modes

SINC_MINIMUM = -0.21723362821122166
"""``min_x sin(x) / x``, at ``x = 4.4934`` (``tan x = x``)."""


@dataclass(frozen=True)
class ModalTyreDamping:
    """First-order damping of the road's modes by the tyre dampers.

    Attributes
    ----------
    omega : ndarray, shape (n,)
        Natural frequencies of the road alone, rad/s, increasing.
    centre, patch_mean : ndarray, shape (2, n)
        Centre value and patch mean of each mode normalised to unit physical
        modal mass (m per sqrt(kg)).
    tyre_rate : ndarray, shape (n,)
        ``eps_k = c_L sum_j s_j (reading_j . phi_k)(load_j . phi_k)``, 1/s,
        with the system's reading: ``c_L sum_j s_j chi_jk pi_jk`` for the
        centre reading, ``c_L sum_j s_j pi_jk^2`` for the patch mean.
    foundation_rate : float
        ``alpha = c_S / (rho h_B)``, 1/s.
    predicted : ndarray, shape (n,), complex
        First-order eigenvalue of each mode in the coupled system
        (``Im >= 0`` branch), for comparison with :func:`eigenvalues`.
    state : tuple
    """

    omega: np.ndarray
    centre: np.ndarray
    patch_mean: np.ndarray
    tyre_rate: np.ndarray
    foundation_rate: float
    predicted: np.ndarray
    state: tuple

    @property
    def predicted_real_part(self):
        """``Re`` of the first-order eigenvalues, 1/s (about ``-(alpha + eps) / 2``)."""
        return self.predicted.real

    @property
    def negative(self):
        """Indices of the modes the tyre damper de-stabilises (``eps_k < 0``)."""
        return np.flatnonzero(self.tyre_rate < 0.0)


def modal_tyre_damping(system, state=(1, 1), modes=None):
    """Per-mode tyre damping of the road of ``system`` (:class:`ModalTyreDamping`).

    Numerical for any road model: the modes of the road alone
    (:func:`road_modes`) and the coupling vectors of ``system`` (so the
    system's tyre reading is the one analysed).
    """
    road = system.road
    state = tuple(int(v) for v in state)
    modes = road_modes(road) if modes is None else modes
    if modes.damping_rate is None:
        raise ParameterError("road damping", "not proportional to the mass",
                             "a Kelvin foundation (C_r = alpha M_r) for the modal analysis")
    phi = modes.vectors
    active = active_wheels(state)
    gr = system.tyre_gradient[active, 4:] @ phi
    hr = system.tyre_load[active, 4:] @ phi
    coupling = np.einsum("jk,jk->k", gr, hr)
    rate = -system.tyre_damping * coupling
    alpha = modes.damping_rate
    root = np.sqrt((0.25 * alpha**2 - modes.omega_squared).astype(complex))
    pole = -0.5 * alpha + np.where(root.imag < 0, -root, root)
    derivative = 2.0 * pole + alpha
    with np.errstate(divide="ignore", invalid="ignore"):
        shift = np.where(np.abs(derivative) > 0,
                         (system.tyre_stiffness + system.tyre_damping * pole) * coupling
                         / derivative, 0.0)
    scale = np.ones(road.size) if road.row_scale is None else np.asarray(road.row_scale)
    physical = phi / np.sqrt(np.einsum("ik,i,ik->k", phi, scale, as_dense(road.mass) @ phi))
    centre = road.reading @ physical
    patch = (road.patch_mean_reading @ physical if road.patch_mean_reading is not None
             else np.full_like(centre, np.nan))
    return ModalTyreDamping(omega=modes.omega, centre=centre, patch_mean=patch,
                            tyre_rate=rate, foundation_rate=alpha, predicted=pole + shift,
                            state=state)


def sine_tyre_damping(scenario, wave_numbers, state=(1, 1), tyre_reading="centre"):
    """The tyre damping of the sine modes ``sin(n pi y / L)`` in closed form.

    ``chi_jn = sin(n pi y_Dj / L)``, ``pi_jn = sinc_n chi_jn`` with
    ``sinc_n = sin(n pi b_L / 2L) / (n pi b_L / 2L)``, modal mass
    ``m = rho h_B b_B L / 2``:

        eps_n = (c_L / m) sum_j s_j chi_jn pi_jn        (centre reading)
        eps_n = (c_L / m) sum_j s_j pi_jn^2             (patch-mean reading)

    Returns
    -------
    dict
        ``wave_numbers``, ``centre`` (2, N), ``patch_mean`` (2, N),
        ``sinc`` (N,), ``modal_mass`` (kg), ``tyre_rate`` (N,) 1/s,
        ``foundation_rate`` (1/s), ``predicted_real_part`` (N,) 1/s
        (``-(alpha + eps) / 2``, valid for modes far above the vehicle's),
        and ``lower_bound``: the least ``eps`` over *all* n, 1/s
        (``(c_L / m) (sum_j s_j) min sinc``, centre reading; 0 for patch mean).
    """
    beam, vehicle = scenario.road_beam, scenario.vehicle
    numbers = np.asarray(wave_numbers)
    length = beam.length
    chi = np.sin(np.outer(scenario.wheel_positions, numbers) * np.pi / length)
    x = numbers * np.pi * vehicle.wheel_width / (2.0 * length)
    sinc = np.sin(x) / x
    patch = sinc * chi
    mass = beam.mass_per_area * beam.width * length / 2.0
    s = np.asarray(state, dtype=float)[:, None]
    read = chi if tyre_reading == "centre" else patch
    rate = vehicle.tyre_damping / mass * np.sum(s * read * patch, axis=0)
    alpha = beam.foundation_damping / beam.mass_per_area
    bound = (vehicle.tyre_damping / mass * float(np.sum(state)) * SINC_MINIMUM
             if tyre_reading == "centre" else 0.0)
    return {"wave_numbers": numbers, "centre": chi, "patch_mean": patch, "sinc": sinc,
            "modal_mass": mass, "tyre_rate": rate, "foundation_rate": alpha,
            "predicted_real_part": -0.5 * (alpha + rate), "lower_bound": bound}


__all__ = ["SINC_MINIMUM", "ModalTyreDamping", "modal_tyre_damping", "sine_tyre_damping"]
