"""Report section: the raw numbers of report.json (every separation-on run, by its label)."""

from __future__ import annotations

import numpy as np

from ..study import Section
from .comparisons import loss_times
from .setting import run_label


def _num(value):
    """``value`` as a plain float or int for JSON (None stays None)."""
    if value is None:
        return None
    return float(value) if isinstance(value, (float, np.floating)) else int(value)


def data_section(setting, level_runs, eigenvalues, bonded, static, first_separation):
    """The raw numbers of report.json."""
    separating = [record for record in setting.runner.records
                  if record.run.option("separation")]
    return Section(data={
        "duration_s": setting.levels.duration,
        "time_step_s": setting.time_step,
        "levels": setting.levels.as_data(),
        "convergence": {str(k): [list(map(_num, row)) for row in rows]
                        for k, rows in level_runs.convergence.items()},
        "contact_loss_s": {run_label(record.run): loss_times(record.result).tolist()
                           for record in separating},
        "switches": {run_label(record.run): [[s.time, s.wheel, s.contact]
                                             for s in record.result.switches]
                     for record in separating},
        "stability": {f"{road}-{level}": list(value)
                      for (road, level), value in eigenvalues.by_model.items()},
        "bonded_order": bonded.order.order,
        "static_relative_difference": static.vehicle_relative,
        "static_road_deflection_difference_m": static.road,
        "first_separation_slope_N_per_s": first_separation.slope,
        "unstable_meshes": eigenvalues.unstable_meshes,
        "first_separation_qbar_gap": first_separation.ringing,
    })
