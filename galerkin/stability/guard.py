"""The guard of :func:`galerkin.simulate`: refuse a discretisation that grows.

Before integrating, :func:`galerkin.simulate` analyses every contact state
the run can reach (:func:`check_discretisation`); an unstable one raises
:class:`~galerkin.stability.records.UnstableDiscretisationError`, whose
message holds the worst mode's shape, unless the caller allows it.

Cost: 0.07 s for the FE road with 112 elements, 0.26 s with 256, 1 s with
512 and 9 s with 1024 elements (about 40 s expected at 2048). Beyond some
1000 elements it is noticeable, though still small against integrating such
a model; ``simulate(check_stability=False)`` skips it. A second run of the
same system in the same thread reuses the report (:mod:`galerkin.setup_cache`).
"""

from __future__ import annotations

import dataclasses
import warnings

from ..setup_cache import cached
from ..threads import single_threaded_blas
from .analysis import GROWTH_TOLERANCE, analyse_stability
from .records import UnstableDiscretisationError, UnstableDiscretisationWarning, unstable_message
from .shapes import mode_shape


def check_discretisation(system, allow_unstable=False, method="auto",
                         tolerance=GROWTH_TOLERANCE):
    """The guard of :func:`galerkin.simulate`: analyse every reachable state.

    Raises
    ------
    UnstableDiscretisationError
        If some state is unstable and ``allow_unstable`` is False. With
        ``allow_unstable`` True an :class:`UnstableDiscretisationWarning` is
        issued instead.

    Returns
    -------
    StabilityReport
    """
    # the same system in the same thread: the same report (galerkin.setup_cache)
    report = cached(system, ("stability", method, float(tolerance)),
                    lambda: analyse_stability(system, method=method, shapes=False,
                                              tolerance=tolerance), any_size=True)
    if report.stable:
        return report
    # the worst mode's shape goes into the message
    worst = report.worst
    with single_threaded_blas():
        shape = mode_shape(system, worst.state, worst.eigenvalue)
    shaped = tuple(
        dataclasses.replace(entry, shape=shape) if entry is worst else entry
        for entry in report.states)
    report = dataclasses.replace(report, states=shaped)
    if not allow_unstable:
        raise UnstableDiscretisationError(report)
    warnings.warn(unstable_message(report), UnstableDiscretisationWarning, stacklevel=3)
    return report


__all__ = ["check_discretisation"]
