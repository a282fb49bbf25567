"""The tyre force's variance on an ISO 8608 road from the spectrum: the spectral integral.

The road the solver integrates (:mod:`galerkin.profiles.iso8608`): ``K``
harmonics ``n_k = n_min + (k + 1/2) dn``, ``dn = 1 / (M dx)``, of amplitudes
``A_k = sqrt(2 G_d(n_k) dn)``, the right track correlated with the left by
``rho_k`` (:func:`~galerkin.profiles.iso8608.isotropic_track_correlation`),
sampled every ``dx`` and **joined by straight lines**. The linear interpolant
of ``exp(2 pi i n x)`` through its samples is

    sum_i sinc^2(n dx + i) exp(2 pi i (n + i / dx) x)        (numpy's normalised sinc),

the images ``n + i/dx`` of every harmonic, weighted by the Fourier transform
of the hat function. Averaged over the random phases, the variance of the
linear system's dynamic tyre force (:mod:`~verification.random_roads.response`)
of wheel ``j`` at speed ``V`` is therefore

    sigma_j^2 = sum_k A_k^2 / 2 sum_i sinc^4(n_k dx + i)
                  [|H_jL|^2 + |H_jR|^2 + 2 rho_k Re(H_jL conj(H_jR))]   at w = 2 pi V |n_k + i/dx|

(cross terms between harmonics, and between the images of one harmonic,
average to zero over the phases and over a window of whole kink intervals).
The images ``|i| <= J`` are summed exactly; beyond them ``H -> tau delta``
(:mod:`~verification.random_roads.response`) and the tail is a Hurwitz zeta
sum (:func:`image_tail`). ``images = 0`` gives the band-limited sum - what the
ISO spectrum alone says, without the straight lines between samples.

A road seen through a tyre's contact length ``a`` (``profile.envelope_length``,
:mod:`galerkin.profiles.enveloping`) is the moving average over ``a`` of the
piecewise-linear road: each component of ``nu`` cycles/m times ``sinc(nu a)``,
so every term above times ``sinc^2((n_k + i/dx) a)``.

The rate's variance ``m2`` (the ``w^2``-weighted sum) is finite only for the
band-limited sum (or an enveloped road): the slope of the piecewise-linear road jumps at every
sample, and so does the tyre force (by ``c_L V`` times the slope jump), so
the images' ``w^2 |tau|^2`` weights decay like a constant.

>>> from galerkin.profiles.iso8608 import ISO8608Profile
>>> profile = ISO8608Profile(road_class="C", length=20.0, seed=1)
>>> n, amplitude, rho = road_harmonics(profile)
>>> samples = profile.heights_at(profile.sample_distances)       # the solver's road
>>> x = profile.sample_distances[None, :] - profile.start_distance
>>> phases = np.random.default_rng(1).uniform(0.0, 2.0 * np.pi, size=(2, n.size))
>>> left = (amplitude[:, None] * np.cos(2 * np.pi * n[:, None] * x + phases[0][:, None])).sum(0)
>>> bool(np.allclose(samples[0], left - left[0], atol=1e-15))
True
"""

from __future__ import annotations

import math

import numpy as np
from scipy.special import zeta

from .response import tyre_force_response

IMAGES = 40
"""Images of each harmonic summed exactly on each side (``|i| <= J``); the rest is
:func:`image_tail` (the sum to ``J = 40`` leaves 0.05-0.16 % of the variance to the
tail on the study's roads, which the tail then carries to better than 1e-4 of it)."""


def road_harmonics(profile):
    """``(n_k, A_k, rho_k)`` of an ISO 8608 profile, exactly as it was generated
    (:meth:`~galerkin.profiles.iso8608.ISO8608Profile.harmonics`): cycles/m, m, and the
    correlation of the right track's harmonic with the left's."""
    return profile.harmonics()


def _wheel_power(response, rho):
    """``|H_jL|^2 + |H_jR|^2 + 2 rho Re(H_jL conj H_jR)``, shape (K, 2)."""
    left, right = response[:, :, 0], response[:, :, 1]
    return (np.abs(left) ** 2 + np.abs(right) ** 2
            + 2.0 * rho[:, None] * np.real(left * right.conj()))


def image_tail(system, profile, images, n, weights):
    """The variance (N^2, per wheel) of the images ``|i| > images``, with ``H = tau delta``.

    ``sinc^4(u + i) = sin^4(pi u) / (pi (u + i))^4`` (``u = n dx``) and
    ``|tau|^2 = k_L^2 + c_L^2 w^2`` with ``w = (2 pi V / dx)(u + i)``, so the
    sum over ``i > J`` and ``i < -J`` is ``sin^4(pi u) / pi^4 [k_L^2 S_4 +
    c_L^2 (2 pi V / dx)^2 S_2]`` with ``S_p = zeta(p, J + 1 + u) + zeta(p, J + 1 - u)``
    (Hurwitz zeta). ``weights`` are ``A_k^2 / 2``. Seen through a contact length
    ``a = r dx`` the terms gain ``sinc^2(r (u + i)) = sin^2(pi r (u + i)) / (pi r
    (u + i))^2``: for a whole ``r`` the sine is ``sin(pi r u)`` for every image (the
    sums then run over ``S_4`` and ``S_6``); otherwise its square is taken at its mean,
    1/2 (the tail is then a bound of its size, not its value: a few parts in 1e5 of
    the variance at 40 images).
    """
    u = n * profile.spacing
    start = images + 1.0
    sums = {p: zeta(p, start + u) + zeta(p, start - u) for p in (2, 4, 6)}
    rate = 2.0 * math.pi * profile.speed / profile.spacing
    stiffness, damping = system.tyre_stiffness ** 2, (system.tyre_damping * rate) ** 2
    ratio = profile.envelope_length / profile.spacing
    if ratio == 0.0:
        inner = stiffness * sums[4] + damping * sums[2]
    else:
        window = np.sin(math.pi * ratio * u) ** 2 if float(ratio).is_integer() else 0.5
        inner = window / (math.pi * ratio) ** 2 * (stiffness * sums[6] + damping * sums[4])
    per_harmonic = np.sin(math.pi * u) ** 4 / math.pi ** 4 * inner
    total = float(weights @ per_harmonic)
    return np.array([total, total])


def force_variance(system, profile, images=IMAGES):
    """``sigma_j^2`` (N^2), per wheel (2,), of the linear system's dynamic tyre force.

    Parameters
    ----------
    system : CoupledSystem
    profile : ISO8608Profile
        Its harmonics, spacing and speed.
    images : int or None
        Images summed exactly on each side, the rest by :func:`image_tail`;
        None: the band-limited sum (no images, no tail).
    """
    n, amplitude, rho = road_harmonics(profile)
    weights = amplitude ** 2 / 2.0
    dx, speed = profile.spacing, profile.speed
    envelope = profile.envelope_length
    if images is None:
        response = tyre_force_response(system, 2.0 * math.pi * speed * n)
        return (weights * np.sinc(n * envelope) ** 2) @ _wheel_power(response, rho)
    shifts = np.arange(-images, images + 1)[:, None]                 # the images, (I, 1)
    frequencies = np.abs(2.0 * math.pi * speed * (n[None, :] + shifts / dx)).ravel()
    response = tyre_force_response(system, frequencies)              # one batched solve
    power = _wheel_power(response, np.tile(rho, shifts.size))        # (I K, 2)
    image_weights = (weights[None, :] * np.sinc(n[None, :] * dx + shifts) ** 4
                     * np.sinc((n[None, :] + shifts / dx) * envelope) ** 2).ravel()
    variance = image_weights @ power
    return variance + image_tail(system, profile, images, n, weights)


def band_limited_moments(system, profile):
    """``(m0, m2)`` per wheel (two arrays (2,)): the variance of the dynamic tyre force
    (N^2) and of its rate (N^2/s^2) from the ISO spectrum alone (no images)."""
    n, amplitude, rho = road_harmonics(profile)
    omega = 2.0 * math.pi * profile.speed * n
    weights = amplitude ** 2 / 2.0 * np.sinc(n * profile.envelope_length) ** 2
    power = weights[:, None] * _wheel_power(tyre_force_response(system, omega), rho)
    return power.sum(axis=0), (omega[:, None] ** 2 * power).sum(axis=0)


RATE_IMAGES = 200
"""Images summed on each side for the rate's variance ``m2`` of an enveloped road
(:func:`enveloped_moments`): its terms decay like ``i^-2`` (``sinc^4`` of the straight
lines, ``sinc^2`` of the contact length, ``w^4 |tau|^2``), and 200 images leave less than
4e-4 of it (against 800; a part in 1e4 of Rice's rate)."""


def enveloped_moments(system, profile, images=RATE_IMAGES):
    """``(m0, m2)`` per wheel (two arrays (2,)) of the dynamic tyre force on the road
    the solver integrates seen through ``profile.envelope_length`` (> 0): the images of
    the straight lines included, each weighted by ``sinc^2(nu a)``; ``m2``, infinite at a
    point contact, is finite through a contact length (the rate is then continuous).
    """
    if not profile.envelope_length > 0.0:
        raise ValueError("the rate's variance is finite only through a contact length")
    n, amplitude, rho = road_harmonics(profile)
    dx, speed, length = profile.spacing, profile.speed, profile.envelope_length
    shifts = np.arange(-images, images + 1)[:, None]
    cycles = n[None, :] + shifts / dx
    omega = np.abs(2.0 * math.pi * speed * cycles).ravel()
    power = _wheel_power(tyre_force_response(system, omega), np.tile(rho, shifts.size))
    weights = ((amplitude ** 2 / 2.0)[None, :] * np.sinc(n[None, :] * dx + shifts) ** 4
               * np.sinc(cycles * length) ** 2).ravel()
    return weights @ power, (weights * omega ** 2) @ power


def rice_rate(m0, m2, level):
    """Rice's rate (1/s) of down-crossings of zero by ``level + x(t)``, ``x`` a zero-mean
    stationary Gaussian process with variances ``m0`` (of ``x``) and ``m2`` (of ``x'``):
    ``sqrt(m2 / m0) / (2 pi) exp(-level^2 / (2 m0))`` (Rice 1944, 1945)."""
    m0, m2 = np.asarray(m0, dtype=float), np.asarray(m2, dtype=float)
    return np.sqrt(m2 / m0) / (2.0 * math.pi) * np.exp(-np.asarray(level) ** 2 / (2.0 * m0))


__all__ = ["IMAGES", "RATE_IMAGES", "road_harmonics", "image_tail", "force_variance",
           "band_limited_moments", "enveloped_moments", "rice_rate"]
