"""The study's runs, through the sweep engine: one design of explicit points.

Each run is a point of a ``points`` design (:func:`verification.sweep.spec.points_spec`):
the class (as ``G_d(n0)``), the speed, the seed and what goes with the speed -
the road's length, the run's duration and output step
(:func:`~verification.random_roads.plan.cell_scenario`) - run by
:func:`~verification.sweep.execute.run_design` in summary mode with the
road-holding statistics over the stretch (``statistics_start``): serially, on
local processes, or on a Dask cluster (``dask``), like any ``halfcar sweep``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from galerkin.profiles.iso8608 import ROAD_CLASSES

from ..sweep import points_spec, run_design
from .plan import RUN_IN, cell_scenario

POINT_FIELDS = ("profile.gd_n0", "profile.speed", "profile.length", "profile.seed",
                "run.duration", "run.time_step")
"""What a point of the study's design sets."""


@dataclass(frozen=True)
class CellRuns:
    """The rows of one cell's runs, by seed.

    Attributes
    ----------
    road_class : str
    speed : float
        km/h.
    separation : bool
    rows : list of dict
        :func:`~verification.sweep.run.run_point` rows, by seed.
    """

    road_class: str
    speed: float
    separation: bool
    rows: list

    def column(self, name):
        """The values of summary column ``name`` over the seeds, an array."""
        return np.array([row[name] for row in self.rows], dtype=float)

    def wheels(self, stem):
        """``(seeds, 2)``: the left and right columns ``left_<stem>``, ``right_<stem>``."""
        return np.column_stack([self.column(f"left_{stem}"), self.column(f"right_{stem}")])

    @property
    def failed(self):
        """Runs that did not finish (their errors)."""
        return [row["error"] for row in self.rows if row["status"] != "ok"]


def point(road_class, speed, seed):
    """The design point of one run: the fields of :func:`cell_scenario` it sets."""
    scenario = cell_scenario(road_class, speed, seed)
    profile, run = scenario.profile, scenario.run
    return {"profile.gd_n0": ROAD_CLASSES[road_class], "profile.speed": profile.speed,
            "profile.length": profile.length, "profile.seed": float(seed),
            "run.duration": run.duration, "run.time_step": run.time_step}


def cells_spec(cells, seeds, separation, envelope_length=0.0):
    """The ``points`` sweep of every ``(class, speed)`` of ``cells`` over seeds
    ``1 .. seeds``, in that order (cell by cell, seed by seed), the roads seen through
    ``envelope_length`` (m)."""
    base = cell_scenario(*cells[0], envelope_length=envelope_length)
    options = {"statistics_start": RUN_IN}
    if not separation:
        options["separation"] = False
    points = [point(c, v, s) for c, v in cells for s in range(1, seeds + 1)]
    return points_spec(points, base="random road", base_scenario=base, options=options)


def run_cells(cells, seeds, separation, workers=None, dask=None, progress=None,
              envelope_length=0.0):
    """:class:`CellRuns` of every ``(class, speed)`` of ``cells``, ``seeds`` each.

    Parameters
    ----------
    envelope_length : float
        The roads seen through this contact length, m (0: a point contact).
    workers : int, optional
        Local processes (default: the cores available).
    dask : str or distributed.Client, optional
        A Dask scheduler (or client): the runs go to its workers.
    progress : object, optional
        ``update(count)`` as runs end (a tqdm bar).
    """
    rows = run_design(cells_spec(cells, seeds, separation, envelope_length), workers=workers,
                      dask=dask, progress=progress)
    return [CellRuns(c, v, separation, rows[i * seeds:(i + 1) * seeds])
            for i, (c, v) in enumerate(cells)]


__all__ = ["CellRuns", "POINT_FIELDS", "point", "cells_spec", "run_cells"]
