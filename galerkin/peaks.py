"""One definition of a peak: the supremum over the run, one-sided limits at road kinks included.

At a road kink (:meth:`~galerkin.profiles.RoadProfile.kink_times`) the road
rate ``r_Dj'`` jumps, and with it the verifying value
``Qbar_j = k_L dz_j + c_L dz_j'`` (docs/model.md §1) by ``c_L`` times the jump,
and the tyre force; the displacements, the road's own velocity and the body
acceleration are continuous there. An output sample at a kink holds the right
limit. Every peak and trough that halfcar reports - the summary of
:func:`galerkin.simulate` (``summary.json``, :class:`~galerkin.summary.SimulationSummary`,
the columns of a sweep) and the reference suite's peaks - is

    peak(q) = sup over the output samples t_k of max(|q(t_k-)|, |q(t_k+)|)

with its first instant: the left limit counts at the kinks that fall on the
output grid (elsewhere the two limits are equal). On the paper's bumps every
jump of ``Qbar`` is upward, so the sample (the right limit) is the peak; a
downward jump (an ISO road, the far edge of a pothole) can make the left limit
the peak of the tyre force and the right limit the trough of the verifying
value. Leaving the kink instants out instead would make the peak depend on the
output spacing (the force falls at about 2e7 N/s right after the jump).

>>> import numpy as np
>>> from galerkin import paper_scenario
>>> profile = paper_scenario().profile
>>> times, jumps = kink_rate_jumps(profile, 5.0)
>>> [round(float(t), 3) for t in times]     # each bump's start and end
[0.5, 0.788, 0.86, 1.13]
>>> jumps.round(3).tolist()                # m/s, left and right wheel: all upward
[[0.0, 1.667], [0.0, 1.667], [1.481, 0.0], [1.481, 0.0]]
"""

from __future__ import annotations

import numpy as np

from .profiles.base import taylor_road


def kink_rate_jumps(profile, end):
    """Kinks up to ``end`` and the jump ``r'(t+) - r'(t-)`` of each wheel's road rate there.

    Parameters
    ----------
    profile : RoadProfile
    end : float
        The last instant of the run, s.

    Returns
    -------
    times : ndarray (n,)
        The kink instants ``0 < t <= end``, s.
    jumps : ndarray (n, 2)
        ``dr_Dj/dt`` right limit minus left limit, m/s.
    """
    kinks = np.array([float(t) for t in profile.kink_times() if 0.0 < t <= end])
    # each piece [previous, kink) read at its start and carried to the kink (one call
    # for all: the samples of a profile are its polynomials, element by element)
    previous = np.concatenate([[0.0], kinks[:-1]])
    before = profile.samples(previous) if kinks.size else np.zeros((2, 3, 0))
    _, left, _ = taylor_road(before, kinks - previous)
    jumps = (profile.samples(kinks)[:, 1] - left).T if kinks.size else np.zeros((0, 2))
    return kinks, np.ascontiguousarray(jumps)


class KinkLimits:
    """The left limits of the verifying values at the kinks on a run's output grid.

    Parameters
    ----------
    scenario : Scenario
        Its profile, tyre damping and output grid.

    Attributes
    ----------
    indices : ndarray of int
        Output indices that are kinks, increasing.
    jumps : ndarray (n, 2)
        ``c_L (r'(t+) - r'(t-))`` there: the right limit of ``Qbar_j`` minus the left one, N.
    """

    def __init__(self, scenario):
        step, count = scenario.run.time_step, scenario.run.sample_count
        times, jumps = kink_rate_jumps(scenario.profile, (count - 1) * step)
        indices = np.rint(times / step).astype(np.intp)
        on_grid = np.abs(indices * step - times) <= 1e-9 * step
        self.indices = indices[on_grid]
        self.jumps = scenario.vehicle.tyre_damping * jumps[on_grid]

    def left_verifying_values(self, verifying_at_indices):
        """``Qbar_j(t-)`` from the right limits ``Qbar_j(t+)`` at :attr:`indices` (n, 2), N."""
        return np.asarray(verifying_at_indices, dtype=float) - self.jumps


def left_tyre_forces(left_verifying, separation):
    """Tyre forces just before the kinks: ``max(0, Qbar_j(t-))``; bilateral ``Qbar_j(t-)``.

    A wheel in contact before a kink has ``Qbar_j(t-) >= 0``, one in the air
    ``Qbar_j(t-) <= 0`` (it lands where ``Qbar_j`` rises through zero), so the
    contact state before the kink is not needed.
    """
    return left_verifying if not separation else np.maximum(left_verifying, 0.0)


def first_extreme(sample_value, sample_index, limit_value, limit_index, larger=True):
    """The peak (``larger``) or trough of a sample extreme and a kink-limit extreme.

    The limit wins when it is strictly beyond the sample, or equal and earlier
    (the first instant where the extreme is attained). Returns ``(value, index)``.
    """
    if limit_index is None:
        return sample_value, sample_index
    beyond = limit_value > sample_value if larger else limit_value < sample_value
    if beyond or (limit_value == sample_value and limit_index < sample_index):
        return limit_value, limit_index
    return sample_value, sample_index


__all__ = ["KinkLimits", "first_extreme", "kink_rate_jumps", "left_tyre_forces"]
