"""Tyre enveloping: the road as a tyre of contact length ``a`` meets it, the moving average.

A point-follower tyre reads the road at one point; a real tyre's contact patch
spans a length ``a`` and bridges what is shorter. The simplest model of that
is the *fixed footprint* of Captain, Boghani and Wormley ("Analytical tire
models for dynamic vehicle simulation", *Vehicle System Dynamics* 8(1), 1979):
the patch presses uniformly over a fixed length, so the tyre meets the moving
average of the road over it,

    r_a(x) = (1/a) int_(x - a/2)^(x + a/2) r(xi) dxi,

the filter the International Roughness Index applies before its quarter-car
(a 250 mm moving average of a profile sampled more closely: Sayers, Gillespie
and Paterson, World Bank Technical Paper 46, 1986; FHWA-HRT-05-054, 2005,
ch. 7). It is linear and
time-invariant - ``sinc(nu a)`` on a component of ``nu`` cycles/m (normalised
sinc) - and keeps the event integrator exact: on a piecewise-linear road
``r`` (slopes ``s`` jumping by ``D_i`` at the samples ``X_i``)

    r_a'(x) = (r(x + a/2) - r(x - a/2)) / a,   r_a''(x) = (s(x + a/2) - s(x - a/2)) / a,

so ``r_a`` is C1 and piecewise quadratic, its knots at ``X_i - a/2`` (the
curvature jumps by ``+D_i / a``) and ``X_i + a/2`` (by ``-D_i / a``): no slope
jumps, so no tyre-force steps. With ``a = k dx`` on equal samples the two
families coincide (``X_i + a/2 = X_(i+k) - a/2``): one knot per sample, still
equally spaced (for odd ``k`` at the samples' midpoints).

On a piecewise-quadratic road (curved features: a parabola, the smooth shapes)
the same reasoning one derivative up gives ``r_a''' = (r''(x + a/2) -
r''(x - a/2)) / a``: ``r_a`` is piecewise *cubic* where the window straddles
a curvature jump, its knots at ``X_i -+ a/2`` for every break ``X_i``; C1,
and C2 where the road's slope is continuous. The event integrator propagates
it exactly with a fourth road datum per wheel, ``r'''`` (the profile's
``road_degree`` 3, :mod:`galerkin.augmented`).

:class:`EnvelopedTracks` is the enveloped road of a
:class:`~galerkin.profiles.sampled.PiecewiseLinearTracks`, with its interface;
:class:`EnvelopedPieces` that of piecewise-quadratic tracks, the features of
a :class:`~galerkin.profiles.features.FeatureProfile` with a curved piece.
Both give exact heights: the window's integral is the sum of the exact
integrals of the pieces it overlaps (a trapezoid for a straight one), local to
the window (no running sum along the road); the level continuation before the
first sample or break and after the last is included. Like every profile they
start at height 0 (the static state): ``r_a(0)`` is subtracted.

>>> from galerkin.profiles.sampled import PiecewiseLinearTracks
>>> step = PiecewiseLinearTracks([1.0, 1.1], [[0.0, 0.1], [0.0, 0.0]], speed=1.0)
>>> road = EnvelopedTracks(step, 0.2)          # a 10 cm ramp seen through 20 cm
>>> [round(t, 12) for t in road.kink_times()]
[0.9, 1.0, 1.1, 1.2]
>>> road.samples(np.array([1.05]))[0, :, 0].round(12).tolist()   # r, r', r'' at the middle
[0.05, 0.5, 0.0]
"""

from __future__ import annotations

import numpy as np

from ..errors import ParameterError

MIN_LENGTH = 1e-3
"""m: the shortest contact length taken (a tyre's is 0.1-0.3 m). Shorter is a point
contact in all but round-off: its two knots per break ``a`` apart would sit within the
integrator's tolerances of each other."""


def checked_length(length):
    """``length`` as a float if it is a contact length (at least :data:`MIN_LENGTH`),
    else a ParameterError naming ``profile.envelope_length``."""
    a = float(length)
    if not a >= MIN_LENGTH:
        raise ParameterError("profile.envelope_length", length,
                             f"0 (a point contact) or a contact length of at least "
                             f"{MIN_LENGTH:g} m (a tyre's is 0.1-0.3 m)")
    return a


class _MovingAverage:
    """What both enveloped roads share: their knots, kinks, level end and heights.

    A subclass sets ``length``, ``speed`` and ``_x`` (the breaks, m), provides
    ``_average(at)`` and calls :meth:`_place_knots` at the end of its set-up.
    """

    def _place_knots(self, jumps):
        """The knots ``X_i -+ a/2`` of the breaks ``X_i`` where some row of ``jumps``
        (shape (k, breaks): a derivative's right limit less its left) is non-zero, with
        ``-jumps`` at ``X_i + a/2``; then ``r_a(0)``, subtracted from every height."""
        x, a = self._x, self.length
        knots = np.concatenate([x - 0.5 * a, x + 0.5 * a])
        order = np.argsort(knots, kind="stable")
        knots = knots[order]
        changes = np.concatenate([jumps, -jumps], axis=1)[:, order]
        # coincident knots (a = k dx) are one: within a billionth of the least spacing
        # of the breaks or of the knots of one break, a
        keep = np.concatenate([[True], np.diff(knots)
                               > 1e-9 * min(float(np.min(np.diff(x))), a)])
        groups = np.cumsum(keep) - 1
        merged = np.zeros((changes.shape[0], groups[-1] + 1))
        np.add.at(merged, (slice(None), groups), changes)
        live = (merged != 0.0).any(axis=0)
        self.knots = knots[keep][live]
        self._tol_x = 1e-12 * max(1.0, float(np.abs(x).max()) + a)
        self._offset = np.zeros((2, 1))
        self._offset = self._average(np.array([0.0]))                    # r_a(0)
        self._kinks = (self.knots[self.knots > self._tol_x] / self.speed).tolist()

    @property
    def end_distance(self):
        """Travelled distance beyond which the enveloped road is level, m."""
        return float(self._x[-1] + 0.5 * self.length)

    def kink_times(self):
        """Instants ``t > 0`` (s) of the knots, where some track's curvature (or, on
        cubic pieces, its height, slope or third derivative) jumps."""
        return list(self._kinks)

    def heights_at(self, distances):
        """``(2, n)`` heights of the enveloped road at travelled ``distances`` (m)."""
        return self._average(np.atleast_1d(np.asarray(distances, dtype=float)))


class EnvelopedTracks(_MovingAverage):
    """The moving average over ``length`` m of piecewise-linear tracks (module docstring).

    Quadratic pieces: Taylor data ``r, r', r''`` (:attr:`degree` 2).

    Parameters
    ----------
    tracks : PiecewiseLinearTracks
    length : float
        ``a``, the contact length, m (> 0).
    """

    degree = 2
    """Degree of the pieces in time."""

    def __init__(self, tracks, length):
        a = checked_length(length)
        x, h = tracks.distances, tracks.heights
        self.length, self.speed, self.distances = a, tracks.speed, x
        self._x, self._h = x, h
        self._slopes = np.diff(h, axis=1) / np.diff(x)                   # (2, n - 1)
        slope = np.concatenate([np.zeros((2, 1)), self._slopes, np.zeros((2, 1))], axis=1)
        self._place_knots(np.diff(slope, axis=1))                        # slope jumps at X_i

    def _road(self, u):
        """Height and right-limit slope of the piecewise-linear road at ``u`` (n,): (2, n) each."""
        x, h = self._x, self._h
        k = np.searchsorted(x, u + self._tol_x, side="right")  # 0 before the first sample
        piece = np.clip(k - 1, 0, x.size - 2)
        inside = (k >= 1) & (k <= x.size - 1)
        slope = np.where(inside, self._slopes[:, piece], 0.0)
        origin = np.where(k == 0, x[0], np.where(k >= x.size, x[-1], x[piece]))
        base = np.where(k == 0, h[:, :1], np.where(k >= x.size, h[:, -1:], h[:, piece]))
        return base + slope * (u - origin), slope

    def _average(self, at):
        """``r_a`` at distances ``at`` (n,), less ``r_a(0)``: (2, n), m."""
        a, x, h = self.length, self._x, self._h
        low, high = at - 0.5 * a, at + 0.5 * a
        first = np.searchsorted(x, low, side="right")     # samples strictly inside a window
        last = np.searchsorted(x, high, side="left")
        total = np.zeros((2, at.size))
        left, left_height = low, self._road(low)[0]
        high_height = self._road(high)[0]
        for j in range(int((last - first).max(initial=0)) + 1):
            index = first + j
            inner = index < last
            sample = np.clip(index, 0, x.size - 1)
            right = np.where(inner, x[sample], high)
            right_height = np.where(inner, h[:, sample], high_height)
            # a straight piece: its trapezoid is its exact integral
            total += 0.5 * (left_height + right_height) * (right - left)
            left, left_height = right, right_height
        return total / a - self._offset

    def samples(self, t):
        """``(2, 3, n)`` right-limit Taylor data ``r_a, dr_a/dt, d2r_a/dt2`` at ``t`` (n,)."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        at = t * self.speed
        behind, behind_slope = self._road(at - 0.5 * self.length)
        ahead, ahead_slope = self._road(at + 0.5 * self.length)
        data = np.empty((2, 3, t.size))
        data[:, 0] = self._average(at)
        data[:, 1] = self.speed * (ahead - behind) / self.length
        data[:, 2] = self.speed ** 2 * (ahead_slope - behind_slope) / self.length
        return data


class EnvelopedPieces(_MovingAverage):
    """The moving average over ``length`` m of piecewise-quadratic tracks (module docstring).

    The tracks are polynomials of degree <= 2 in the distance between ``breaks``
    ``X_0 < .. < X_m`` and level before ``X_0`` (at the first piece's height) and
    after ``X_m`` (at the last piece's end): the roads of features
    (:class:`~galerkin.profiles.features.FeatureProfile`), curved pieces included.
    The result is piecewise cubic, its knots at ``X_i -+ a/2`` wherever the height,
    slope or curvature jumps at ``X_i``; Taylor data up to ``d3r_a/dt3``
    (:attr:`degree` 3).

    Parameters
    ----------
    breaks : ndarray, shape (m + 1,)
        Increasing distances ``X_i``, m.
    coefficients : ndarray, shape (2, m, 3)
        Per track and piece ``c_0, c_1, c_2`` of ``r = c_0 + c_1 xi + c_2 xi^2`` with
        ``xi = x - X_i`` (m, 1, 1/m).
    speed : float
        ``V``, m/s.
    length : float
        ``a``, the contact length, m (> 0).

    Examples
    --------
    A parabola ``xi (1 - xi)`` on ``[1, 2]`` m seen through 0.2 m: cubic where the
    window straddles an end.

    >>> road = EnvelopedPieces([1.0, 2.0], [[[0.0, 1.0, -1.0]], [[0.0, 0.0, 0.0]]],
    ...                        speed=1.0, length=0.2)
    >>> [round(t, 12) for t in road.kink_times()]
    [0.9, 1.1, 1.9, 2.1]
    >>> road.samples(np.array([1.5]))[0, :, 0].round(6).tolist()   # r, r', r'', r'''
    [0.246667, 0.0, -2.0, 0.0]
    """

    degree = 3
    """Degree of the pieces in time: Taylor data ``r, r', r'', r'''``."""

    def __init__(self, breaks, coefficients, speed, length):
        a = checked_length(length)
        x = np.asarray(breaks, dtype=float)
        c = np.asarray(coefficients, dtype=float)
        assert x.ndim == 1 and x.size >= 2 and np.all(np.diff(x) > 0.0)
        assert c.shape == (2, x.size - 1, 3)
        self.length, self.speed, self.distances = a, float(speed), x
        self._x, self._c = x, c
        widths = np.diff(x)
        # r, r', r'' at each piece's start (right limits) and end (left limits)
        starts = np.stack([c[:, :, 0], c[:, :, 1], 2.0 * c[:, :, 2]], axis=1)   # (2, 3, m)
        ends = np.stack([c[:, :, 0] + (c[:, :, 1] + c[:, :, 2] * widths) * widths,
                         c[:, :, 1] + 2.0 * c[:, :, 2] * widths,
                         2.0 * c[:, :, 2]], axis=1)
        self._end_height = ends[:, 0, -1]
        level = np.zeros((2, 3, 1))
        before = np.concatenate([level, ends], axis=2)                          # at X_i
        after = np.concatenate([starts, level], axis=2)
        before[:, 0, 0] = starts[:, 0, 0]        # the levels continue the ends' heights
        after[:, 0, -1] = ends[:, 0, -1]
        self._place_knots((after - before).reshape(6, x.size))   # r, r', r'' jumps at X_i

    def _road(self, u):
        """Height, slope and curvature (right limits) of the tracks at ``u`` (n,):
        (2, n) each, m, 1, 1/m."""
        x, c = self._x, self._c
        k = np.searchsorted(x, u + self._tol_x, side="right")  # 0 before the first break
        piece = np.clip(k - 1, 0, x.size - 2)
        inside = (k >= 1) & (k <= x.size - 1)
        xi = np.where(inside, u - x[piece], 0.0)
        c0, c1, c2 = c[:, piece, 0], c[:, piece, 1], c[:, piece, 2]
        height = np.where(k >= x.size, self._end_height[:, None], c0 + (c1 + c2 * xi) * xi)
        slope = np.where(inside, c1 + 2.0 * c2 * xi, 0.0)
        return height, slope, np.where(inside, 2.0 * c2, 0.0)

    def _average(self, at):
        """``r_a`` at distances ``at`` (n,), less ``r_a(0)``: (2, n), m. The window's
        integral is the sum of the exact integrals of the pieces it overlaps."""
        a, x, c = self.length, self._x, self._c
        low, high = at - 0.5 * a, at + 0.5 * a
        first = np.searchsorted(x, low, side="right")     # breaks at or before the low end
        last = np.searchsorted(x, high, side="left")
        total = np.zeros((2, at.size))
        left = low
        for j in range(int((last - first).max(initial=0)) + 1):
            index = first + j                 # the segment [left, right] lies in piece index-1
            right = np.where(index < last, x[np.clip(index, 0, x.size - 1)], high)
            piece = np.clip(index - 1, 0, x.size - 2)
            inside = (index >= 1) & (index <= x.size - 1)
            origin = x[piece]
            u, w = np.where(inside, left - origin, 0.0), np.where(inside, right - origin, 0.0)
            c0, c1, c2 = c[:, piece, 0], c[:, piece, 1], c[:, piece, 2]
            # int_u^w (c0 + c1 xi + c2 xi^2) dxi, factored about the segment
            mean = c0 + 0.5 * c1 * (u + w) + c2 * (u * u + u * w + w * w) / 3.0
            mean = np.where(index <= 0, c[:, :1, 0],
                            np.where(index >= x.size, self._end_height[:, None], mean))
            total += mean * (right - left)
            left = right
        return total / a - self._offset

    def samples(self, t):
        """``(2, 4, n)`` right-limit Taylor data ``r_a`` and its first three time
        derivatives at ``t`` (n,): m, m/s, m/s^2, m/s^3."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        at = t * self.speed
        behind = self._road(at - 0.5 * self.length)
        ahead = self._road(at + 0.5 * self.length)
        data = np.empty((2, 4, t.size))
        data[:, 0] = self._average(at)
        for order in range(3):
            data[:, order + 1] = self.speed ** (order + 1) * (ahead[order] - behind[order]) \
                / self.length
        return data


__all__ = ["EnvelopedTracks", "EnvelopedPieces"]
