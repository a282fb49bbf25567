"""Parameter studies at scale: ``halfcar sweep``.

* :mod:`~galerkin.sweep.spec` - what is varied, over which design;
* :mod:`~galerkin.sweep.designs` - grid, random, Latin hypercube, Sobol, Morris;
* :mod:`~galerkin.sweep.run` - one run: a design point in, a summary row out;
* :mod:`~galerkin.sweep.store` - results written as they come, resumable, locked;
* :mod:`~galerkin.sweep.execute` - serial, local processes, or Dask;
* :mod:`~galerkin.sweep.analysis` - Sobol indices and Morris screening (SALib), plots.
"""

from .designs import design_points
from .execute import run_sweep
from .run import SUMMARY_COLUMNS, run_point
from .spec import DESIGNS, Parameter, SweepSpec
from .store import SweepLockedError, read_results

__all__ = ["SweepSpec", "Parameter", "DESIGNS", "design_points", "run_sweep", "run_point",
           "SUMMARY_COLUMNS", "read_results", "SweepLockedError"]
