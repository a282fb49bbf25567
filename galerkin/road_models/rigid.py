"""The rigid road of Sec. 2.5b: ``w = 0`` everywhere, no road coordinates."""

import numpy as np

from .road_model import RoadModel


def rigid_road(scenario=None):
    """A road with no coordinates (``k_S, c_S -> inf``): the tyre sees ``r`` only.

    >>> rigid_road().size
    0
    """
    empty = np.zeros((0, 0))
    return RoadModel(name="rigid", mass=empty, damping=empty, stiffness=empty,
                     gravity_load=np.zeros(0), load=np.zeros((2, 0)),
                     reading=np.zeros((2, 0)),
                     description={"road_model": "rigid"},
                     patch_mean_reading=np.zeros((2, 0)), row_scale=np.zeros(0))
