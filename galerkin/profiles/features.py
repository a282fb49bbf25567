"""Features - bumps, dips, speed tables - and the profiles made of them.

A feature lies on one track or across the road (``track``) from a travelled
distance ``position`` on; it is a few polynomial pieces of degree at most two
in the distance (:meth:`~galerkin.profiles.base.Feature.pieces`). A profile of
features (:class:`FeatureProfile`) is their sum per track, so it is exactly
integrable: :class:`FeatureSequence` holds any features,
:class:`~galerkin.profiles.bumps.ParabolicBumps` the paper's two.

>>> table = FeatureSequence((Table("both", position=2.0, height=0.075, ramp_length=0.5,
...                                plateau_length=2.0),), speed=5.0)
>>> table.kink_times()
[0.4, 0.5, 0.9, 1.0]
>>> table.heights_at([2.25, 3.0])[0].tolist()
[0.0375, 0.075]
>>> Bump.dip("left", 1.0, 0.6, 0.04) == Bump("left", 1.0, 0.6, -0.04)
True
"""

from __future__ import annotations

import dataclasses
import functools
import inspect
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from ..errors import ParameterError
from ..records import check_finite
from .base import (COMMON_RULES, COMMON_UNITS, LINEAR, PAPER_SPEED, PARABOLA, QUADRATIC, WHEELS,
                   Feature, RoadProfile)
from .enveloping import EnvelopedPieces, EnvelopedTracks
from .sampled import PiecewiseLinearTracks
from .registry import FEATURE_KINDS


SHAPES = ("parabolic", "smooth")
"""Shapes of a :class:`Bump`: the paper's parabola, whose slope jumps at both ends,
and a smooth (C1) one of four parabolas whose slope is continuous everywhere."""
RAMPS = ("linear", "smooth")
"""Ramps of a :class:`Table`: straight, with slope jumps at the foot and the top, or
smooth (C1) S-curves of two parabolas each."""


def _shape_key(shapes):
    return {"note": ", ".join(shapes) + " (default " + shapes[0] + ")", "optional": True}


@dataclass(frozen=True)
class Bump(Feature):
    """Bump, or dip for a negative height, of length ``l`` and height ``h``.

    ``shape = "parabolic"`` (the paper's): ``r(xi) = 4 h xi (l - xi) / l^2`` for
    ``0 <= xi <= l``; its slope jumps by ``4 h / l`` at both ends, and with a
    point-contact tyre of damping ``c_L`` the tyre force by ``c_L V 4 h / l``.
    ``shape = "smooth"``: four parabolas, ``8 h xi^2 / l^2`` up to ``l / 4``,
    mirrored about the quarter and the half points - height ``h`` at the middle,
    the slope continuous everywhere and zero at both ends and at the top (the
    curvature ``+-16 h / l^2`` jumps, the force does not); the same height and
    length, a steepest slope of ``4 h / l`` at the quarter points.

    Scenario files write a bump of negative height as ``type = "dip"`` with
    its ``depth`` ``D = -h`` (:meth:`dip`).

    Parameters
    ----------
    track : {"left", "right", "both"}
        ``"both"``: full width (a speed bump).
    position : float
        Distance travelled when the wheel reaches the bump's start, m (>= 0).
    length : float
        ``l``, along the road, m.
    height : float
        ``h``, m: positive a bump, negative a dip (a pothole), not zero.
    shape : {"parabolic", "smooth"}
        See above (:data:`SHAPES`).
    """

    track: str = "both"
    position: float = 1.0
    length: float = 0.5
    height: float = 0.05
    shape: str = "parabolic"

    _units = {"position": "m", "length": "m", "height": "m"}
    _rules = {"position": "nonnegative", "length": "positive", "height": "finite"}
    _key_options = {"shape": _shape_key(SHAPES)}
    _quiet_defaults = ("shape",)

    def __post_init__(self):
        if self.shape not in SHAPES:
            raise ParameterError(f"{self._prefix}shape", self.shape,
                                 "one of " + ", ".join(SHAPES))
        super().__post_init__()
        if self.height == 0.0:
            raise ParameterError(f"{self._prefix}height", self.height,
                                 "a non-zero finite number (m): positive for a bump, "
                                 "negative for a dip")

    @classmethod
    def dip(cls, track="left", position=1.0, length=0.6, depth=0.04, shape="parabolic"):
        """A dip (pothole) of ``depth`` ``D`` (m, > 0): the bump of height ``-D``."""
        depth = check_finite(f"{cls._prefix}depth", depth, "m", positive=True)
        return cls(track, position, length, -depth, shape)

    @property
    def type(self):
        """``"bump"``, or ``"dip"`` for a negative height."""
        return "dip" if self.height < 0.0 else "bump"

    @property
    def depth(self):
        """``D = -h``, m: a dip's depth."""
        return -self.height

    @classmethod
    def file_keys(cls, name):
        keys = super().file_keys(name)
        if name != "dip":
            return keys
        # a dip's keys: depth for height, and the defaults of dip()
        defaults = {p.name: p.default for p in inspect.signature(cls.dip).parameters.values()}
        renamed = (dataclasses.replace(key, name="depth") if key.name == "height" else key
                   for key in keys)
        return tuple(dataclasses.replace(key, default=defaults[key.name]) for key in renamed)

    @classmethod
    def from_file(cls, name, values, base=None):
        return cls.dip(**values) if name == "dip" else super().from_file(name, values, base)

    def pieces(self):
        if self.shape == "parabolic":
            return [(PARABOLA, self.position, self.length,
                     4.0 * self.height / self.length**2, 0.0)]
        h, quarter = self.height, 0.25 * self.length
        curvature = 8.0 * h / self.length**2          # r = c xi^2 up to the quarter point
        slope = 4.0 * h / self.length                 # the steepest, at the quarter points
        starts = [self.position]
        for _ in range(3):                            # each piece starts where one ends
            starts.append(starts[-1] + quarter)
        return [(QUADRATIC, starts[0], quarter, 0.0, 0.0, curvature),
                (QUADRATIC, starts[1], quarter, 0.5 * h, slope, -curvature),
                (QUADRATIC, starts[2], quarter, h, 0.0, -curvature),
                (QUADRATIC, starts[3], quarter, 0.5 * h, -slope, curvature)]


@dataclass(frozen=True)
class Table(Feature):
    """Speed table: a ramp up, a plateau and a ramp down.

    ``ramps = "linear"``: straight ramps (slope jumps at the foot and the top of
    each); ``ramps = "smooth"``: each ramp an S of two parabolas over the same
    length (``2 H xi^2 / L^2`` up to the middle, mirrored), the slope continuous
    everywhere, zero at the foot and the top, steepest ``2 H / L`` at the middle.

    Parameters
    ----------
    track : {"left", "right", "both"}
    position : float
        Distance travelled when the wheel reaches the foot of the ramp up, m (>= 0).
    height : float
        Plateau height, m (> 0).
    ramp_length : float
        Length of the ramp up, m.
    plateau_length : float
        m (0: a triangle).
    down_length : float
        Length of the ramp down, m (default: ``ramp_length``).
    ramps : {"linear", "smooth"}
        See above (:data:`RAMPS`).
    """

    track: str = "both"
    position: float = 1.0
    height: float = 0.075
    ramp_length: float = 0.6
    plateau_length: float = 2.0
    down_length: float = None
    ramps: str = "linear"

    type: ClassVar[str] = "table"
    _units = {"position": "m", "height": "m", "ramp_length": "m",
              "plateau_length": "m", "down_length": "m"}
    _rules = {"position": "nonnegative", "height": "positive", "ramp_length": "positive",
              "plateau_length": "nonnegative", "down_length": "positive"}
    _key_options = {"down_length": {"optional": True}, "ramps": _shape_key(RAMPS)}
    _quiet_defaults = ("ramps",)

    def __post_init__(self):
        if self.down_length is None:
            object.__setattr__(self, "down_length", self.ramp_length)
        if self.ramps not in RAMPS:
            raise ParameterError(f"{self._prefix}ramps", self.ramps,
                                 "one of " + ", ".join(RAMPS))
        super().__post_init__()

    def pieces(self):
        top = self.position + self.ramp_length
        down = top + self.plateau_length
        plateau = [(LINEAR, top, self.plateau_length, self.height, 0.0)] \
            if self.plateau_length > 0.0 else []
        if self.ramps == "linear":
            return [(LINEAR, self.position, self.ramp_length, 0.0,
                     self.height / self.ramp_length), *plateau,
                    (LINEAR, down, self.down_length, self.height,
                     -self.height / self.down_length)]
        return [*_s_ramp(self.position, self.ramp_length, 0.0, self.height), *plateau,
                *_s_ramp(down, self.down_length, self.height, -self.height)]


def _s_ramp(start, length, base, rise):
    """A smooth ramp from ``base`` by ``rise`` (m) over ``length``: two parabolas,
    ``2 rise xi^2 / L^2`` then its mirror, the slope zero at both ends."""
    half, curvature = 0.5 * length, 2.0 * rise / length**2
    return [(QUADRATIC, start, half, base, 0.0, curvature),
            (QUADRATIC, start + half, half, base + 0.5 * rise, 2.0 * rise / length,
             -curvature)]


DENSE_PIECES = 64
"""Pieces up to which every piece is evaluated at every instant (the paper's roads have
a few); beyond, each instant evaluates only the pieces that can be on there, so that
the cost grows with the pieces and instants, not with their product."""


class _Pieces:
    """All pieces of a feature sequence as arrays, evaluated together.

    A piece is "on" on ``[start, start + length)`` (the right limit at its
    ends); a tolerance of 1e-12 of the feature's extent keeps an instant
    computed as ``start / V`` on the correct side. Pieces that overlap add,
    in the order of the features.
    """

    def __init__(self, features):
        rows = []
        for feature in features:
            pieces = feature.pieces()
            tol = 1e-12 * max(1.0, abs(pieces[0][1]) + sum(p[2] for p in pieces))
            for form, start, length, a, b, *c in pieces:
                rows.append((feature.track, form, start, length, a, b, c[0] if c else 0.0, tol))
        self.count = len(rows)
        column = list(zip(*rows)) if rows else [()] * 8
        tracks, form = column[0], np.array(column[1], dtype=int)
        self.on_track = np.array([[t in (w, "both") for t in tracks] for w in WHEELS],
                                 dtype=bool).reshape(2, self.count)
        self.rows = [np.flatnonzero(on) for on in self.on_track]
        self.parabola = (form == PARABOLA)[:, None]
        self.quadratic = (form == QUADRATIC)[:, None]
        self.any_quadratic = bool(self.quadratic.any())
        self.start, self.length, self.a, self.b, self.c, self.tol = (
            np.array(c, dtype=float)[:, None] for c in column[2:])
        self.ends = [(start, start + length) for _, _, start, length, _, _, _, _ in rows]
        if self.count > DENSE_PIECES:
            lower = (self.start - self.tol)[:, 0]
            self._by_lower = np.argsort(lower, kind="stable")
            self._lower = lower[self._by_lower]
            # the running maximum of the pieces' upper ends, in that order: pieces before
            # the first whose maximum exceeds x are all off at x
            self._reach = np.maximum.accumulate(
                (self.start + self.length - self.tol)[self._by_lower, 0])

    def kink_distances(self):
        """Piece ends (m travelled)."""
        return [x for pair in self.ends for x in pair]

    def evaluate(self, distance, speed):
        """``(2, 3, n)`` Taylor data in time at travelled ``distance`` (n,)."""
        data = np.zeros((2, 3, distance.size))
        if self.count == 0:
            return data
        if self.count > DENSE_PIECES:
            return self._evaluate_candidates(distance, speed, data)
        chunk = max(1, 65536 // self.count)
        for lo in range(0, distance.size, chunk):
            xi = distance[None, lo:lo + chunk] - self.start
            on = (xi >= -self.tol) & (xi < self.length - self.tol)
            xi = np.clip(xi, 0.0, self.length)
            parts = (
                np.where(self.parabola, self.a * xi * (self.length - xi), self.a + self.b * xi),
                np.where(self.parabola, self.a * (self.length - 2.0 * xi) * speed,
                         self.b * speed),
                np.where(self.parabola, -2.0 * self.a * speed**2, 0.0))
            if self.any_quadratic:  # r = a + b xi + c xi^2 (the other forms as above)
                parts = (
                    np.where(self.quadratic, self.a + (self.b + self.c * xi) * xi, parts[0]),
                    np.where(self.quadratic, (self.b + 2.0 * self.c * xi) * speed, parts[1]),
                    np.where(self.quadratic, 2.0 * self.c * speed**2, parts[2]))
            for i, part in enumerate(parts):
                part = np.where(on, part, 0.0)
                for j, rows in enumerate(self.rows):
                    # one piece: copied, so a lone feature keeps its exact bits (-0.0 too)
                    data[j, i, lo:lo + chunk] = part[rows[0]] if len(rows) == 1 \
                        else part[rows].sum(axis=0)
        return data

    def candidates(self, x):
        """``(instant, piece)`` index pairs to evaluate at distances ``x`` (more than
        :data:`DENSE_PIECES` pieces): per instant, the pieces whose lower end is at or
        before it, after the last piece wholly behind it - O(n log P) to find, and as
        many pairs as pieces near each instant - in the order of the features."""
        first = np.searchsorted(self._reach, x, side="right")
        stop = np.searchsorted(self._lower, x, side="right")
        counts = np.maximum(stop - first, 0)
        instant = np.repeat(np.arange(x.size), counts)
        offsets = np.arange(counts.sum()) - np.repeat(np.cumsum(counts) - counts, counts)
        piece = self._by_lower[np.repeat(first, counts) + offsets]
        order = np.lexsort((piece, instant))
        return instant[order], piece[order]

    def _evaluate_candidates(self, distance, speed, data):
        """:meth:`evaluate` over each instant's candidate pieces only: those whose lower
        end is at or before it and after the last piece wholly behind it."""
        x = np.asarray(distance, dtype=float)
        instant, piece = self.candidates(x)
        start, length = self.start[piece, 0], self.length[piece, 0]
        a, b, c, tol = self.a[piece, 0], self.b[piece, 0], self.c[piece, 0], self.tol[piece, 0]
        xi = x[instant] - start
        on = (xi >= -tol) & (xi < length - tol)
        instant, piece, xi = instant[on], piece[on], np.clip(xi[on], 0.0, length[on])
        start, length, a, b, c = start[on], length[on], a[on], b[on], c[on]
        parabola = self.parabola[piece, 0]
        parts = (np.where(parabola, a * xi * (length - xi), a + b * xi),
                 np.where(parabola, a * (length - 2.0 * xi) * speed, b * speed),
                 np.where(parabola, -2.0 * a * speed**2, 0.0))
        if self.any_quadratic:  # r = a + b xi + c xi^2, as in evaluate
            quadratic = self.quadratic[piece, 0]
            parts = (np.where(quadratic, a + (b + c * xi) * xi, parts[0]),
                     np.where(quadratic, (b + 2.0 * c * xi) * speed, parts[1]),
                     np.where(quadratic, 2.0 * c * speed**2, parts[2]))
        for j in range(2):
            mine = self.on_track[j, piece]
            for i, part in enumerate(parts):
                np.add.at(data[j, i], instant[mine], part[mine])
        return data


class FeatureProfile(RoadProfile):
    """A profile that is the sum of its ``features`` per track (``"both"``: on both).

    Subclasses provide ``features`` (a tuple of
    :class:`~galerkin.profiles.base.Feature`) and ``speed``; this class
    evaluates them. Each feature is a polynomial of degree <= 2 in ``x = V t``
    between its breakpoints, so the profile is exactly integrable; features
    may overlap (their heights add).
    """

    @functools.cached_property
    def _pieces(self):
        return _Pieces(self.features)

    @functools.cached_property
    def _curved(self):
        """True if some piece is curved (a parabola, a quadratic of non-zero curvature)."""
        return any(piece[0] == PARABOLA or (piece[0] == QUADRATIC and piece[5] != 0.0)
                   for feature in self.features for piece in feature.pieces())

    @functools.cached_property
    def _enveloped(self):
        """The road seen through ``envelope_length`` (None for a point contact), the
        moving average of the features (:mod:`galerkin.profiles.enveloping`): of their
        straight pieces as piecewise-linear tracks (quadratic pieces), or, with a curved
        piece, of the piecewise quadratic tracks (cubic pieces, :attr:`road_degree` 3)."""
        if self.envelope_length == 0.0:
            return None
        distances = np.array(sorted({0.0, *self._pieces.kink_distances()}))
        distances = distances[np.concatenate([[True], np.diff(distances) > 1e-9])]
        if self._curved:
            # at speed 1 the Taylor data in time are those in distance: r, dr/dx, d2r/dx2
            # at each piece's start, its quadratic's coefficients
            data = self._scaled(self._pieces.evaluate(distances[:-1], 1.0))
            coefficients = np.stack([data[:, 0], data[:, 1], 0.5 * data[:, 2]], axis=-1)
            return EnvelopedPieces(distances, coefficients, self.speed, self.envelope_length)
        if distances.size < 2:
            distances = np.array([0.0, 1.0])
        heights = self._pieces.evaluate(distances, self.speed)[:, 0]
        if self.height_scale != 1.0:
            heights = heights * self.height_scale
        return EnvelopedTracks(PiecewiseLinearTracks(distances, heights, self.speed),
                               self.envelope_length)

    @property
    def road_degree(self):
        """3 for an enveloped road with curved features (cubic pieces), else 2."""
        return 2 if self._enveloped is None else self._enveloped.degree

    def kink_times(self):
        if self._enveloped is not None:
            return self._enveloped.kink_times()
        times = sorted({x / self.speed for x in self._pieces.kink_distances()})
        kept = []
        for t in times:  # the ends of consecutive pieces may differ in the last bits
            if t > 0.0 and not (kept and t - kept[-1] <= 1e-12 * max(1.0, t)):
                kept.append(t)
        return kept

    def polynomial(self, t):
        return self.samples(np.array([float(t)]))[:, :, 0]

    def samples(self, t):
        if np.ndim(t) == 0:
            return self.polynomial(t)
        times = np.asarray(t, dtype=float)
        if self._enveloped is not None:
            return self._enveloped.samples(times.ravel()).reshape(
                (2, self._enveloped.degree + 1) + times.shape)
        return self._scaled(self._pieces.evaluate(self.speed * times.ravel(), self.speed)
                            ).reshape((2, 3) + times.shape)

    def heights_at(self, distances):
        x = np.atleast_1d(np.asarray(distances, dtype=float))
        if self._enveloped is not None:
            return self._enveloped.heights_at(x)
        return self._scaled(self._pieces.evaluate(x, self.speed)[:, 0])

    def _scaled(self, data):
        """``data`` times ``height_scale`` (untouched at 1: the same bits)."""
        return data if self.height_scale == 1.0 else data * self.height_scale


@dataclass(frozen=True)
class FeatureSequence(FeatureProfile):
    """Bumps, dips and speed tables on either track or across the road.

    Parameters
    ----------
    features : sequence of Feature
        In any order (:data:`~galerkin.profiles.registry.FEATURE_KINDS`).
    speed : float
        ``V``, m/s.
    """

    features: tuple = ()
    speed: float = PAPER_SPEED
    height_scale: float = 1.0
    envelope_length: float = 0.0

    kind: ClassVar[str] = "features"
    _units = {"speed": "m/s"} | COMMON_UNITS
    _rules = {"speed": "positive"} | COMMON_RULES
    _key_options = {"features": {"type": FEATURE_KINDS, "note": "none: an even road",
                                 "required": True}}

    def __post_init__(self):
        features = self.features
        if isinstance(features, (list, tuple)) and all(isinstance(f, Feature) for f in features):
            object.__setattr__(self, "features", tuple(features))
        else:
            raise ParameterError("profile.features", features,
                                 "a sequence of features (Feature instances: Bump, Table)")
        super().__post_init__()
        self._pieces  # built now: a feature that cannot be evaluated fails on construction
        self._enveloped  # and its enveloped road (a contact length too short is refused)

    def as_dict(self):
        """Field values; the features as dicts (JSON-ready)."""
        return {"features": [f.as_dict() for f in self.features], "speed": self.speed,
                "height_scale": self.height_scale, "envelope_length": self.envelope_length}

    def mirrored(self):
        """The same features with the left and right tracks swapped."""
        swap = {"left": "right", "right": "left", "both": "both"}
        return FeatureSequence(tuple(f.replace(track=swap[f.track]) for f in self.features),
                               speed=self.speed, height_scale=self.height_scale,
                               envelope_length=self.envelope_length)


__all__ = ["Bump", "Table", "FeatureProfile", "FeatureSequence", "SHAPES", "RAMPS"]
