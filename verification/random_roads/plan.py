"""What the random-road study runs: the cells (class by speed), the roads, the seeds.

Each cell is an ISO 8608 class and a speed. A run of a cell is the paper's
vehicle on its Galerkin road (odd basis, N = 5, event integrator) over a
random road of that class (:class:`~galerkin.profiles.iso8608.ISO8608Profile`:
5 cm samples, the ISO band 0.011-2.83 cycles/m, the tracks correlated as on an
isotropic surface with the wheels 1.8 m apart), from rest, for a run-in of
:data:`RUN_IN` s and then :data:`STRETCH` m: the statistics are those of the
stretch (:func:`galerkin.simulate`'s ``statistics_start``; the slowest mode,
the roll at 1.37 1/s, has decayed to 6.5 % of the start's transient by then).
The output step divides the time between two samples into whole steps of at
most 1e-4 s, so that every kink lies on the grid (:func:`cell_scenario`).
Seed ``s`` is the same realisation (the same phases) in every class: the
classes differ by the amplitude only, a factor 2 per class (common random
numbers across the classes).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

from galerkin.profiles.iso8608 import ISO8608Profile, ROAD_CLASSES
from galerkin.scenario import paper_scenario

RUN_IN = 2.0
"""s before the stretch: the transient from rest decays (module docstring)."""
STRETCH = 100.0
"""m: the stretch of road whose statistics are taken."""
SPACING = 0.05
"""m between the road's samples (the ISO example's; the lift-off rate depends on it: the
study's text says why)."""
MAX_STEP = 1e-4
"""s: the longest output step (the paper's)."""
ENVELOPE_LENGTH = 0.25
"""m: the contact length of the enveloped linear runs (the IRI's 250 mm moving average;
about the chord of the paper's tyre pressed in by its static deflection)."""


@dataclass(frozen=True)
class Levels:
    """The cells and the seeds of one form of the study.

    Attributes
    ----------
    classes : tuple of str
        ISO 8608 classes.
    speeds : tuple of float
        km/h.
    seeds : int
        Realisations per cell with separation (seeds ``1 .. seeds``).
    linear_class : str
        The class whose cells also run with separation off (the linear system):
        the spectral and the kink-lattice cross-checks.
    linear_seeds : int
        Realisations per cell of the linear runs.
    scaling_seeds : int
        Realisations per speed of a second class with separation off: the
        linear system's exact scaling with the class.
    enveloped_seeds : int
        Realisations per speed of the linear class with separation off, seen through
        :data:`ENVELOPE_LENGTH`: Rice's formula where the road has no kinks.
    """

    classes: tuple
    speeds: tuple
    seeds: int
    linear_class: str
    linear_seeds: int
    scaling_seeds: int
    enveloped_seeds: int

    @property
    def cells(self):
        """``(class, speed)`` in report order: by class, then by speed."""
        return [(c, v) for c in self.classes for v in self.speeds]

    @property
    def runs(self):
        """Runs of the study: the cells' seeds, and per speed the linear, the scaling and
        the enveloped linear runs.

        >>> FULL.runs
        7010
        """
        return (self.seeds * len(self.cells) + (self.linear_seeds + self.scaling_seeds
                                                 + self.enveloped_seeds) * len(self.speeds))


QUICK = Levels(classes=("A", "C", "E"), speeds=(20.0, 60.0, 100.0), seeds=2,
               linear_class="C", linear_seeds=24, scaling_seeds=1, enveloped_seeds=24)
"""The quick report's form: three classes at three speeds, two seeds per cell."""
FULL = Levels(classes=("A", "B", "C", "D", "E"), speeds=(20.0, 40.0, 60.0, 80.0, 100.0),
              seeds=200, linear_class="C", linear_seeds=200, scaling_seeds=2,
              enveloped_seeds=200)
"""The full report's form (and ``halfcar random-roads``'s default): 200 seeds per cell,
classes A-E at 20-100 km/h, 7010 runs."""


def output_step(speed_kmh):
    """The longest step of at most :data:`MAX_STEP` s that divides the time between two
    samples into whole steps, s."""
    interval = SPACING / (speed_kmh / 3.6)
    return interval / math.ceil(interval / MAX_STEP * (1.0 - 1e-12))


def cell_scenario(road_class, speed_kmh, seed=1, envelope_length=0.0):
    """The scenario of one run of a cell (module docstring), the road seen through
    ``envelope_length`` (m; 0: the paper's point contact).

    >>> scenario = cell_scenario("C", 60.0)
    >>> round(scenario.run.duration, 6), round(scenario.profile.length, 4)
    (8.0, 133.3333)
    >>> round(SPACING / scenario.profile.speed / scenario.run.time_step, 9)  # steps per sample
    30.0
    """
    if road_class not in ROAD_CLASSES:
        raise ValueError(f"no ISO 8608 class {road_class!r}")
    speed = speed_kmh / 3.6
    profile = ISO8608Profile(road_class=road_class, seed=int(seed), speed=speed,
                             spacing=SPACING, length=speed * RUN_IN + STRETCH,
                             envelope_length=envelope_length)
    base = paper_scenario()
    scenario = dataclasses.replace(base, name=f"random road {road_class} {speed_kmh:g} km/h",
                                   profile=profile)
    return scenario.replace(**{"run.duration": RUN_IN + STRETCH / speed,
                               "run.time_step": output_step(speed_kmh)})


def stretch_duration(speed_kmh):
    """s taken by :data:`STRETCH` at ``speed_kmh``."""
    return STRETCH / (speed_kmh / 3.6)


__all__ = ["RUN_IN", "STRETCH", "SPACING", "MAX_STEP", "ENVELOPE_LENGTH", "Levels", "QUICK", "FULL",
           "output_step", "cell_scenario", "stretch_duration"]
