"""The contracts of road profiles and of their features; the wheels; the even road.

A road profile gives, for each wheel (index 0 = left, 1 = right, :data:`WHEELS`),
the height ``r_Dj(t)`` of the road surface under the contact-patch centre (m,
positive up) as a function of time. :class:`RoadProfile` is the contract a
profile kind implements; :class:`Feature` the one a feature kind of a
:class:`~galerkin.profiles.features.FeatureSequence` implements.
:class:`FlatRoad`, the even road, is the smallest profile kind.

>>> road = FlatRoad()
>>> road.kink_times(), road.polynomial(1.0).shape, road.heights_at([0.0, 3.0]).tolist()
([], (2, 3), [[0.0, 0.0], [0.0, 0.0]])
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from ..errors import ParameterError
from ..records import Record
from .keys import TableKind

WHEELS = ("left", "right")
"""Wheel names by index: 0 = left (``y_D1 = L/2 - b``), 1 = right."""

TRACKS = ("left", "right", "both")
"""Where a feature lies: under the left or right wheel track, or across the
whole width of the road (both tracks)."""

PAPER_SPEED = 10.0 / 3.6
"""The paper's speed, 10 km/h in m/s: the default ``speed`` of every profile."""

COMMON_UNITS = {"height_scale": "dimensionless", "envelope_length": "m"}
"""Units of the two fields every profile kind has (:class:`RoadProfile`'s contract);
a kind's ``_units`` ends with them."""

COMMON_RULES = {"height_scale": "finite", "envelope_length": "nonnegative"}
"""Rules of the same two fields; a kind's ``_rules`` ends with them."""


def taylor_road(polynomial, tau):
    """Height, rate and curvature ``tau`` s after the origin of Taylor data.

    Parameters
    ----------
    polynomial : ndarray, shape (2, 3) or (2, 4)
        ``r, dr/dt, d2r/dt2`` (and ``d3r/dt3``) per wheel at the origin
        (:meth:`RoadProfile.polynomial`), m, m/s, m/s^2, m/s^3.
    tau : float or ndarray
        s after the origin (broadcast against the wheel axis last: ``(k, 1)``
        gives ``(k, 2)``).

    Returns
    -------
    height, rate, curvature : ndarray
        m, m/s, m/s^2. The quadratic's terms are formed first, in one order for
        both degrees: a quadratic road gives the same bits either way.

    Examples
    --------
    >>> cubic = np.array([[0.0, 1.0, 0.0, 6.0], [0.0, 0.0, 0.0, 0.0]])
    >>> [x.tolist() for x in taylor_road(cubic, 1.0)]
    [[2.0, 0.0], [4.0, 0.0], [6.0, 0.0]]
    """
    height = polynomial[:, 0] + polynomial[:, 1] * tau + 0.5 * polynomial[:, 2] * tau**2
    rate = polynomial[:, 1] + polynomial[:, 2] * tau
    curvature = polynomial[:, 2]
    if polynomial.shape[1] > 3:  # a road of degree 3
        third = polynomial[:, 3]
        height = height + third * tau**3 / 6.0
        rate = rate + 0.5 * third * tau**2
        curvature = curvature + third * tau
    return height, rate, curvature


class RoadProfile(TableKind, Record):
    """Contract for road profiles: what a profile kind implements.

    A profile kind is a frozen dataclass subclass with

    * a ``speed`` field ``V`` (m/s): the vehicle has travelled ``x = V t`` at
      time ``t``;
    * :meth:`kink_times`, the sorted instants ``t > 0`` where the rate
      ``dr/dt`` of some wheel jumps (or, on a road of degree 3, any of its
      first three derivatives);
    * :meth:`polynomial`, the right-limit Taylor data ``r, dr/dt, d2r/dt2``
      (and ``d3r/dt3`` on a road of degree 3) at an instant. Between
      consecutive kinks every profile is a polynomial in time of degree at
      most :attr:`road_degree` (the event integrator propagates it exactly),
      so the data at ``t`` give the road on ``[t, next kink)``
      (:func:`taylor_road`);
    * height zero at ``t = 0`` for both wheels (the static state is the
      equilibrium on the even road, :mod:`galerkin.static`);
    * no field named as one of this contract's methods (``height``,
      ``rate``; the registry refuses such a kind);
    * a ``height_scale`` field (dimensionless, default 1): every height, rate and
      curvature times it - the one amplitude of every kind, for sweeps;
    * an ``envelope_length`` field ``a`` (m, default 0): the road as a tyre of
      that contact length meets it, the moving average over ``a``
      (:mod:`galerkin.profiles.enveloping`); 0 is the paper's point contact.

    A vectorised :meth:`samples` and :meth:`heights_at` are usually worth
    writing; :meth:`height` and :meth:`rate` follow from :meth:`samples`.

    For scenario files a kind has a ``kind`` name, registered in
    :data:`~galerkin.profiles.registry.PROFILE_KINDS`; its fields are the
    keys of ``[profile]``, with the units of ``_units`` and validated by
    ``_rules`` (:class:`~galerkin.records.Record`), and ``_key_options`` says
    what the fields do not (:class:`~galerkin.profiles.keys.TableKind`).
    The scenario's checks ask the profile :meth:`implied_quantities`; the
    resolution guard asks it :meth:`event_durations`. Both have defaults
    that fit any profile.
    """

    _prefix = "profile."
    kind: ClassVar[str] = ""
    _key_options = {"height_scale": {"note": "dimensionless: every height times this "
                                             "(default 1)", "optional": True},
                    "envelope_length": {"note": "m: the tyre's contact length the road is "
                                                "averaged over (default 0: a point contact)",
                                        "optional": True}}
    _quiet_defaults = ("height_scale", "envelope_length")

    road_degree = 2
    """Degree of the road in time between kinks: 2 (quadratic pieces), or 3 for an
    enveloped road with curved features (cubic pieces; the Taylor data have a fourth
    row ``d3r/dt3``)."""

    def kink_times(self):
        """Sorted instants ``t > 0`` (s) where the road of some wheel stops being one
        polynomial: ``dr/dt`` jumps (or, on an enveloped road, a higher derivative)."""
        raise NotImplementedError

    def polynomial(self, t):
        """Right-limit Taylor data at ``t``: array ``(2, 3)`` of ``r, dr/dt, d2r/dt2``,
        ``(2, 4)`` with ``d3r/dt3`` on a road of :attr:`road_degree` 3.

        Row ``j`` is wheel ``j``. Valid on ``[t, next kink)`` as the polynomial
        ``r(t + tau) = r + r' tau + r'' tau^2 / 2`` (``+ r''' tau^3 / 6``;
        :func:`taylor_road`).
        """
        raise NotImplementedError

    def height(self, t):
        """``r_Dj(t)``, m; shape ``(2,)`` for scalar ``t``, ``(2, n)`` for arrays."""
        return self.samples(t)[:, 0]

    def rate(self, t):
        """``dr_Dj/dt`` (right limit at kinks), m/s; shapes as :meth:`height`."""
        return self.samples(t)[:, 1]

    def samples(self, t):
        """:meth:`polynomial` at many instants: shape ``(2, d + 1)`` or ``(2, d + 1, n)``
        (``d``: :attr:`road_degree`)."""
        if np.ndim(t) == 0:
            return self.polynomial(float(t))
        return np.stack([self.polynomial(float(ti)) for ti in np.asarray(t)], axis=-1)

    def heights_at(self, distances):
        """Heights under both wheels where the vehicle has travelled ``distances``.

        Parameters
        ----------
        distances : array_like
            ``x = V t``, m.

        Returns
        -------
        ndarray, shape (2, n)
            ``r_Dj``, m (row 0 left, row 1 right).
        """
        x = np.atleast_1d(np.asarray(distances, dtype=float))
        return self.samples(x / self.speed)[:, 0]

    def event_durations(self, duration):
        """Durations (s) of the road events under the wheels that start within
        ``[0, duration]``: ``{label: seconds}``, for the resolution guard
        (:mod:`galerkin.resolution`), which wants each event resolved by
        enough steps.

        The default: the intervals between consecutive kinks.
        """
        kinks = [t for t in self.kink_times() if t <= duration]
        return {f"road interval from {a:.6g} s": b - a for a, b in zip(kinks, kinks[1:])}

    def implied_quantities(self, vehicle):
        """The scales the profile's values imply, for the scenario's checks
        (:func:`galerkin.validation.check_implied_scales`): a list of
        :class:`~galerkin.validation.Implied`, each naming the inputs
        (``"profile.<field>"``, ``"vehicle.<field>"``) to blame.

        The default: none (every profile's heights and rates at its kinks
        are checked to be finite in any case).
        """
        return []

    def file_name(self):
        return self.kind


@dataclass(frozen=True)
class FlatRoad(RoadProfile):
    """An even road: ``r = 0`` under both wheels at all times.

    Parameters
    ----------
    speed : float
        ``V``, m/s. It does not change the motion on an even road; it gives
        the distance of :meth:`heights_at`.
    """

    speed: float = PAPER_SPEED
    height_scale: float = 1.0
    envelope_length: float = 0.0

    kind: ClassVar[str] = "flat"
    _units = {"speed": "m/s"} | COMMON_UNITS
    _rules = {"speed": "positive"} | COMMON_RULES

    def kink_times(self):
        return []

    def polynomial(self, t):
        return np.zeros((2, 3))

    def samples(self, t):
        return np.zeros((2, 3) + np.shape(t))

    def heights_at(self, distances):
        return np.zeros((2, np.atleast_1d(distances).size))


PARABOLA, LINEAR, QUADRATIC = 0, 1, 2
"""Forms of a feature's piece: ``a xi (l - xi)``, ``a + b xi`` and ``a + b xi + c xi^2``,
``xi`` (m) from the piece's start."""


class Feature(TableKind, Record):
    """Contract for features: a shape on one or both tracks starting at ``position``.

    A feature kind is a frozen dataclass subclass with a ``track`` field (one
    of :data:`TRACKS`), a ``position`` field (m travelled when the wheel
    reaches it, >= 0) and :meth:`pieces`: the feature as consecutive
    polynomial pieces in the distance, each of degree at most two. For
    scenario files it has a ``type`` name, registered in
    :data:`~galerkin.profiles.registry.FEATURE_KINDS`; its fields are the keys
    of its ``[[profile.features]]`` table.
    """

    _prefix = "feature."
    _key_options = {"track": {"note": ", ".join(TRACKS)}}
    type: ClassVar[str] = ""

    def __post_init__(self):
        if self.track not in TRACKS:
            raise ParameterError(f"{self._prefix}track", self.track,
                                 "one of " + ", ".join(TRACKS))
        super().__post_init__()
        try:
            finite = all(math.isfinite(value) for piece in self.pieces() for value in piece[1:])
        except ArithmeticError:  # 4 h / l**2 of a length whose square underflows
            finite = False
        if not finite:
            # the input to blame: the one furthest from 1 m in orders of magnitude
            name = max(self._rules, key=lambda n: abs(math.log10(abs(getattr(self, n)) or 1.0)))
            raise ParameterError(f"{self._prefix}{name}", getattr(self, name),
                                 "a value for which the feature's slopes and curvatures "
                                 "are finite")

    def pieces(self):
        """``[(form, start, length, a, b), ...]`` (a :data:`QUADRATIC` piece: ``(form,
        start, length, a, b, c)``), consecutive, in metres.

        ``form`` is :data:`PARABOLA` (``r = a xi (l - xi)``, ``b`` unused),
        :data:`LINEAR` (``r = a + b xi``) or :data:`QUADRATIC` (``r = a + b xi +
        c xi^2``), ``xi`` from the piece's ``start``, ``l`` its ``length``.
        """
        raise NotImplementedError

    def file_name(self):
        return self.type

    def as_dict(self):
        """The feature as written in scenario files: its ``type`` first, then its keys."""
        return {"type": self.file_name()} | self.file_values()


__all__ = ["RoadProfile", "Feature", "FlatRoad", "WHEELS", "TRACKS", "PAPER_SPEED",
           "taylor_road",
           "COMMON_UNITS", "COMMON_RULES",
           "PARABOLA", "LINEAR", "QUADRATIC"]
