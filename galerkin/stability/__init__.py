"""Stability of the coupled vehicle-road system: eigenvalues, the guard, the mechanism.

Between contact switches the model is the linear time-invariant system
``M q'' + C(s) q' + K(s) q = F(t, s)`` (:mod:`galerkin.system`). It is
*stable* in contact state ``s`` when no eigenvalue of the first-order matrix

    A(s) = [[0, I], [-M^-1 K(s), -M^-1 C(s)]]

has a positive real part, apart from the rigid-body zero eigenvalues that a
vehicle with fewer than two wheels on the road has (free flight: two per free
rigid motion, a Jordan block; they are counted and reported, never called
unstable). :func:`stability` (and ``halfcar stability``) reports, for every
contact state, the largest real part, the frequency of that worst mode and its
shape in the wheel regions; :func:`check_discretisation` is the guard that
:func:`galerkin.simulate` runs before integrating.

One module per concern:

:mod:`~galerkin.stability.records`
    The result records (:class:`StabilityReport`, :class:`StateStability`,
    :class:`ModeShape`) and :class:`UnstableDiscretisationError`.
:mod:`~galerkin.stability.matrices`
    Vehicle blocks and tyre coupling per contact state, the rigid-body
    count, the modes of the road alone (:func:`road_modes`).
:mod:`~galerkin.stability.eigen`
    :func:`eigenvalues` of ``A(s)``: dense QR, or the exact ``O(n^2)``
    secular-equation method of :mod:`~galerkin.stability.structured`.
:mod:`~galerkin.stability.shapes`
    :func:`mode_shape`: a mode in the wheel regions.
:mod:`~galerkin.stability.analysis`
    :func:`analyse_stability` and :func:`stability`, the front end.
:mod:`~galerkin.stability.guard`
    :func:`check_discretisation`, run by :func:`galerkin.simulate`.
:mod:`~galerkin.stability.mechanism`
    Why a discretisation grows: the damping the tyre damper gives each road
    mode (:func:`modal_tyre_damping`, :func:`sine_tyre_damping`).

The work-energy identity is in :mod:`galerkin.energy`; the augmented state
and ``A(s)`` in :mod:`galerkin.augmented`.
"""

from .analysis import GROWTH_TOLERANCE, analyse_stability, stability
from .eigen import DENSE_LIMIT, METHODS, RIGID_TOLERANCE, eigenvalues, first_order_matrix
from .guard import check_discretisation
from .matrices import RoadModes, rigid_mode_count, road_modes
from .mechanism import SINC_MINIMUM, ModalTyreDamping, modal_tyre_damping, sine_tyre_damping
from .records import (STATE_NAMES, ModeShape, StabilityReport, StateStability,
                      UnstableDiscretisationError, UnstableDiscretisationWarning,
                      unstable_message)
from .shapes import mode_shape

__all__ = ["GROWTH_TOLERANCE", "DENSE_LIMIT", "METHODS", "RIGID_TOLERANCE", "STATE_NAMES",
           "SINC_MINIMUM", "UnstableDiscretisationError", "UnstableDiscretisationWarning",
           "ModeShape", "StateStability", "StabilityReport", "RoadModes",
           "ModalTyreDamping", "first_order_matrix", "rigid_mode_count", "road_modes",
           "eigenvalues", "mode_shape", "analyse_stability", "stability",
           "check_discretisation", "modal_tyre_damping", "sine_tyre_damping",
           "unstable_message"]
