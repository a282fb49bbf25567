"""What the spectrum predicts for a cell, before any run: the linear system's statistics.

For each cell (class, speed), from the ISO spectrum of its road, the linear
system's frequency response and nothing else (no fitted parameter):

* the dynamic load coefficient of the road the solver integrates (the
  straight lines between samples: :func:`~verification.random_roads.spectra.force_variance`)
  and of the band-limited spectrum alone;
* Rice's rate of down-crossings of zero by the tyre force from the
  band-limited spectrum (:func:`~verification.random_roads.spectra.rice_rate`);
* the rates of crossings by a jump at the kinks and within the pieces between
  them (:func:`~verification.random_roads.lattice.crossing_rates`);
* Rice's rate on the same road seen through a contact length
  (:data:`~verification.random_roads.plan.ENVELOPE_LENGTH`): no kinks, a rate of
  finite variance (:func:`~verification.random_roads.spectra.enveloped_moments`);
* the Poisson probabilities of at least one event on the stretch, either wheel.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

from galerkin.road_models import build_road
from galerkin.profiles.iso8608 import ROAD_CLASSES
from galerkin.static import static_state
from galerkin.system import CoupledSystem

from . import lattice, spectra
from .plan import ENVELOPE_LENGTH, cell_scenario, stretch_duration


@dataclass(frozen=True)
class CellTheory:
    """The linear system's predicted statistics of one cell (per wheel: the left one;
    the vehicle is symmetric, so the right one's are the same).

    Attributes
    ----------
    road_class : str
    speed : float
        km/h.
    static_load : float
        N.
    dlc, dlc_band : float
        Dynamic load coefficient of the piecewise-linear road and of the band alone.
    rice_rate : float
        1/s per wheel, band-limited.
    jump_rate : float
        1/s per wheel, crossings by a jump at the kinks.
    piece_rate : float
        1/s per wheel, crossings within the pieces between the kinks.
    rice_enveloped : float
        1/s per wheel, Rice's rate through :data:`~verification.random_roads.plan.ENVELOPE_LENGTH`.
    """

    road_class: str
    speed: float
    static_load: float
    dlc: float
    dlc_band: float
    rice_rate: float
    jump_rate: float
    piece_rate: float
    rice_enveloped: float

    @property
    def crossing_rate(self):
        """1/s per wheel: every down-crossing of the kink-lattice model (at and between the
        kinks)."""
        return self.jump_rate + self.piece_rate

    def probability(self, rate):
        """``1 - exp(-2 rate T)``: at least one Poisson event on the stretch, either wheel."""
        return -math.expm1(-2.0 * rate * stretch_duration(self.speed))


def linear_system(scenario):
    """The coupled system of ``scenario`` with separation off (the paper's road model)."""
    return CoupledSystem(scenario, build_road(scenario, "galerkin"), separation=False)


def speed_theory(speed, classes, reference="C"):
    """:class:`CellTheory` of each of ``classes`` at ``speed`` (km/h), by class.

    The spectral integrals are made once, for class ``reference``: the roads of two
    classes differ by the amplitude factor ``sqrt(G_d ratio)`` only (the same
    harmonics), so every variance scales with the ``G_d`` ratio.
    """
    scenario = cell_scenario(reference, speed)
    system = linear_system(scenario)
    level = float(static_state(system).tyre_forces[0])
    profile = scenario.profile
    variance = float(spectra.force_variance(system, profile)[0])
    m0, m2 = (float(x[0]) for x in spectra.band_limited_moments(system, profile))
    moments = lattice.kink_moments(system, profile)
    # the same system: a contact length changes the road the tyre meets, not the car
    enveloped = dataclasses.replace(profile, envelope_length=ENVELOPE_LENGTH)
    e0, e2 = (float(x[0]) for x in spectra.enveloped_moments(system, enveloped))
    interval = profile.spacing / profile.speed
    cells = {}
    for road_class in classes:
        ratio = ROAD_CLASSES[road_class] / ROAD_CLASSES[reference]
        jumps, pieces = lattice.crossing_rates(moments.scaled(ratio), interval, level)
        cells[road_class] = CellTheory(
            road_class=road_class, speed=speed, static_load=level,
            dlc=math.sqrt(variance * ratio) / level, dlc_band=math.sqrt(m0 * ratio) / level,
            rice_rate=float(spectra.rice_rate(m0 * ratio, m2 * ratio, level)),
            jump_rate=float(jumps[0]), piece_rate=float(pieces[0]),
            rice_enveloped=float(spectra.rice_rate(e0 * ratio, e2 * ratio, level)))
    return cells


__all__ = ["CellTheory", "speed_theory", "linear_system"]
