"""Measurement: the static state of the FE road against a converged complete sine series."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from galerkin.road_models.sine import galerkin_road
from galerkin.static import static_state
from galerkin.system import CoupledSystem

from .levels import STATIC_REFERENCE_MODES


@dataclass(frozen=True)
class StaticAgreement:
    """The static state: FE road against a converged complete sine series.

    Attributes
    ----------
    deflection : float
        Static road deflection under a wheel, m (complete series).
    vehicle_relative : float
        Largest vehicle-coordinate difference over the largest coordinate.
    road : float
        Largest difference of the road deflections under the wheels, m.
    """

    deflection: float
    vehicle_relative: float
    road: float


def measure_static_agreement(setting, references):
    """The finest FE road's static state against the complete series (:class:`StaticAgreement`)."""
    base = setting.scenario
    reference = static_state(CoupledSystem(
        base, galerkin_road(base, STATIC_REFERENCE_MODES, "full")))
    fem = references.fem.static
    return StaticAgreement(
        deflection=float(abs(reference.road_deflections[0])),
        vehicle_relative=float(np.abs(fem.coordinates[:4] - reference.coordinates[:4]).max()
                               / np.abs(reference.coordinates[:4]).max()),
        road=float(np.abs(fem.road_deflections - reference.road_deflections).max()))
