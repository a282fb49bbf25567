"""Road profiles: the road under the two wheel tracks as functions of time.

One module per concept:

* :mod:`~galerkin.profiles.base` - the :class:`RoadProfile` contract (a
  profile kind implements it), the :class:`Feature` contract, :data:`WHEELS`
  and the even road :class:`FlatRoad`;
* :mod:`~galerkin.profiles.features` - the feature kinds :class:`Bump` (a
  dip is a bump of negative height) and :class:`Table`, and the profiles of
  features (:class:`FeatureSequence`);
* :mod:`~galerkin.profiles.bumps` - the paper's two parabolic bumps
  (:class:`ParabolicBumps`, a profile of two bumps);
* :mod:`~galerkin.profiles.sampled` - the piecewise-linear tracks of sampled
  profiles; :mod:`~galerkin.profiles.measured` (a CSV file) and
  :mod:`~galerkin.profiles.iso8608` (ISO 8608 random roads) build on it;
* :mod:`~galerkin.profiles.keys` - what a kind declares for scenario files;
* :mod:`~galerkin.profiles.registry` - :data:`PROFILE_KINDS` and
  :data:`FEATURE_KINDS`, the kinds by their names in scenario files.

Adding a profile kind is one module (a :class:`RoadProfile` dataclass) and one
``PROFILE_KINDS.register(kind, "module:Class")`` line (docs/scenarios.md).
"""

from .base import (LINEAR, PAPER_SPEED, PARABOLA, QUADRATIC, TRACKS, WHEELS, Feature, FlatRoad,
                   RoadProfile, taylor_road)
from .bumps import ParabolicBumps
from .features import Bump, FeatureProfile, FeatureSequence, Table
from .iso8608 import ISO8608Profile
from .keys import Key, TableKind
from .measured import MeasuredProfile
from .registry import FEATURE_KINDS, PROFILE_KINDS
from .sampled import PiecewiseLinearTracks, SampledProfile

__all__ = ["RoadProfile", "Feature", "FlatRoad", "WHEELS", "TRACKS", "PAPER_SPEED",
           "PARABOLA", "LINEAR", "QUADRATIC", "taylor_road",
           "Bump", "Table", "FeatureProfile", "FeatureSequence", "ParabolicBumps",
           "PiecewiseLinearTracks", "SampledProfile", "MeasuredProfile", "ISO8608Profile",
           "Key", "TableKind", "PROFILE_KINDS", "FEATURE_KINDS"]
