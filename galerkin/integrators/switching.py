"""Contact-switch detection and location on one step, shared by the event integrators.

A wheel switches when its *signed* verifying value ``f = sign_j Qbar_j``
(``sign_j`` = +1 in contact, -1 separated: :attr:`ContactTracker.sign`)
becomes negative. On a step of length ``span`` each integrator knows ``f``
and its rate ``d = df/dt`` at both ends (:class:`StepEnds`). A switch is in
the step when

* the end value is negative (:meth:`StepEnds.ends_negative`), or
* both ends are non-negative but the cubic Hermite interpolant of the end
  values and rates dips below zero inside (:func:`hermite_dips`): a brief
  excursion that the end values alone would miss.

What is done with a candidate is the integrator's: ``event`` confirms a dip
and locates the instant on its exact solution (Brent's method), while
``event-implicit`` takes the interpolant's first downward root
(:func:`first_downward_root`). Each supplies a per-wheel location function
to :func:`earliest_switch`, which picks the wheel that switches first.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


def hermite_coefficients(f0, d0, f1, d1, span):
    """``(a1, a2, a3)`` of the cubic Hermite interpolant ``p(u) = f0 + a1 u + a2 u^2 + a3 u^3``.

    ``u = t / span`` in [0, 1]; ``p(0) = f0``, ``p(1) = f1``, ``p'(0) = span d0``,
    ``p'(1) = span d1`` (``d`` per unit time).
    """
    a1 = span * d0
    a2 = 3.0 * (f1 - f0) - 2.0 * span * d0 - span * d1
    a3 = 2.0 * (f0 - f1) + span * d0 + span * d1
    return a1, a2, a3


def hermite_minimum(f0, d0, f1, d1, span):
    """``(u, p(u))``: the smallest value of the cubic Hermite interpolant on ``u`` in [0, 1].

    Vectorised over arrays of end values and rates; the ends count too.
    """
    f0, d0, f1, d1 = (np.asarray(x, dtype=float) for x in (f0, d0, f1, d1))
    a1, a2, a3 = hermite_coefficients(f0, d0, f1, d1, span)
    best_u = np.where(f1 < f0, 1.0, 0.0)
    best = np.minimum(f0, f1)
    # critical points: 3 a3 u^2 + 2 a2 u + a1 = 0
    qa, qb, qc = 3.0 * a3, 2.0 * a2, a1
    disc = qb * qb - 4.0 * qa * qc
    with np.errstate(divide="ignore", invalid="ignore"):
        root = np.sqrt(np.maximum(disc, 0.0))
        linear = -qc / qb
        candidates = [np.where(np.abs(qa) > 1e-300, (-qb + root) / (2.0 * qa), linear),
                      np.where(np.abs(qa) > 1e-300, (-qb - root) / (2.0 * qa), linear)]
    for u in candidates:
        valid = (disc >= 0.0) & np.isfinite(u) & (u > 0.0) & (u < 1.0)
        value = ((a3 * u + a2) * u + a1) * u + f0
        better = valid & (value < best)
        best = np.where(better, value, best)
        best_u = np.where(better, u, best_u)
    return best_u, best


def first_downward_root(f0, d0, f1, d1, span):
    """Smallest ``u`` in (0, 1] where the cubic Hermite interpolant crosses zero
    downwards, or None (scalars)."""
    a1, a2, a3 = hermite_coefficients(f0, d0, f1, d1, span)
    roots = np.roots([a3, a2, a1, f0]) if abs(a3) > 0 else np.roots([a2, a1, f0])
    candidates = []
    for root in roots:
        if abs(root.imag) > 1e-9:
            continue
        u = root.real
        slope = (3.0 * a3 * u + 2.0 * a2) * u + a1
        if 0.0 < u <= 1.0 + 1e-12 and slope <= 0.0:
            candidates.append(min(u, 1.0))
    return min(candidates) if candidates else None


def may_dip(f0, d0, f1, d1):
    """True where both ends are non-negative and ``f`` falls at the start and
    rises at the end: the interpolant may dip below zero in between.

    Scalars or arrays of end values ``f`` and rates ``d``.
    """
    return (d0 < 0.0) & (d1 > 0.0) & (f0 >= 0.0) & (f1 >= 0.0)


@dataclass(frozen=True)
class StepEnds:
    """Signed verifying values and rates at both ends of one step (or of a block of steps).

    Attributes
    ----------
    start_value, start_rate, end_value, end_rate : ndarray
        ``f`` (N) and ``df/dt`` (N/s); shape (2,) for one step, (k, 2) for
        ``k`` consecutive steps, one column per wheel.
    span : float
        Step length, s.
    """

    start_value: np.ndarray
    start_rate: np.ndarray
    end_value: np.ndarray
    end_rate: np.ndarray
    span: float

    @classmethod
    def signed(cls, start, end, sign, span):
        """From ``(values, rates)`` pairs of ``Qbar`` at both ends and the tracker's sign."""
        (f0, d0), (f1, d1) = ((x * sign for x in pair) for pair in (start, end))
        return cls(f0, d0, f1, d1, span)

    def ends_negative(self):
        """True where the step ends on the triggering side."""
        return self.end_value < 0.0

    def may_dip(self):
        """:func:`may_dip` of every wheel (and step)."""
        return may_dip(self.start_value, self.start_rate, self.end_value, self.end_rate)

    def wheel(self, wheel):
        """The end values and rates of one wheel: ``(f0, d0, f1, d1)`` (scalars
        for a single step)."""
        return (self.start_value[..., wheel], self.start_rate[..., wheel],
                self.end_value[..., wheel], self.end_rate[..., wheel])

    def hermite_minimum(self, wheel):
        """:func:`hermite_minimum` of ``wheel``: ``(u, p(u))``."""
        return hermite_minimum(*self.wheel(wheel), self.span)

    def first_downward_root(self, wheel):
        """:func:`first_downward_root` of ``wheel``: ``u`` in (0, 1], or None."""
        return first_downward_root(*self.wheel(wheel), self.span)


def hermite_dips(ends):
    """True where the cubic Hermite interpolant dips below zero inside the step.

    Vectorised over the wheels (and steps) of ``ends`` (:class:`StepEnds`);
    only the :meth:`~StepEnds.may_dip` entries are evaluated.
    """
    candidate = ends.may_dip()
    if not candidate.any():
        return candidate
    _, value = hermite_minimum(ends.start_value[candidate], ends.start_rate[candidate],
                               ends.end_value[candidate], ends.end_rate[candidate], ends.span)
    dip = np.zeros_like(candidate)
    dip[candidate] = value < 0.0
    return dip


def earliest_switch(locate, wheels=2):
    """``(theta, wheel)`` of the wheel that switches first on a step, or None.

    Parameters
    ----------
    locate : callable
        ``locate(wheel)`` gives the instant of that wheel's switch within the
        step (s from the step's start) or None: the integrator's own
        detection and location.
    wheels : int
        Number of wheels.

    Ties go to the lower wheel index.
    """
    best = None
    for wheel in range(wheels):
        theta = locate(wheel)
        if theta is not None and (best is None or theta < best[0]):
            best = (theta, wheel)
    return best


def interpolated_switch(ends, wheel):
    """Switch instant of ``wheel`` within the step from the Hermite interpolant alone, s, or None.

    The rule of ``event-implicit``: a wheel that ends negative or may dip
    switches at the interpolant's first downward root; one that ends
    negative while the interpolant shows no root switches at the step's end.
    """
    f0, d0, f1, d1 = ends.wheel(wheel)
    ends_negative = f1 < 0.0
    if not (ends_negative or may_dip(f0, d0, f1, d1)):
        return None
    u = first_downward_root(f0, d0, f1, d1, ends.span)
    if u is None:
        if ends_negative:
            u = 1.0  # the interpolant missed it; switch at the step end
        else:
            return None
    return u * ends.span


__all__ = ["StepEnds", "may_dip", "hermite_coefficients", "hermite_minimum", "first_downward_root",
           "hermite_dips", "earliest_switch", "interpolated_switch"]
