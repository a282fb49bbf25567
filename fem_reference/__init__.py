"""Independent finite-element reference for the road beam.

Cubic-Hermite elements (scikit-fem) on a mesh with nodes at the beam ends
and at the patch edges and centres of both wheels; the road implements the
:class:`galerkin.road_models.RoadModel` contract and is registered as the road
model ``"fem"`` in :data:`galerkin.road_models.ROAD_MODELS`.

* :mod:`fem_reference.mesh` - node layout (the mesh rule),
* :mod:`fem_reference.hermite_beam` - the FE space, assembly, evaluation,
* :mod:`fem_reference.road_model_fem` - :func:`fem_road`, :class:`FemRoad`.
"""

from .road_model_fem import DEFAULT_ELEMENTS, FemRoad, fem_road, fem_road_on_nodes

__all__ = ["DEFAULT_ELEMENTS", "FemRoad", "fem_road", "fem_road_on_nodes"]
