"""Write ``measured_profile.csv``, the example "measured" road profile.

``python examples/make_measured_profile.py`` regenerates it; the committed
file is its output. The profile stands in for a profilometer record: 20 m
sampled every 2 cm, heights rounded to 0.1 mm, made of an ISO 8608 class B
roughness (independent tracks, seed 2008), a 9 cm hump 0.8 m long on the
right track 5 m in (debris, or a badly repaired patch) and a 3 cm deep
depression 1.2 m long on the left track 12 m in. The hump lifts the right
wheel at the paper's speed, so the example exercises separation.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from galerkin.road_profile import Bump, Dip, FeatureSequence  # noqa: E402
from galerkin.road_profile_iso import ISO8608Profile  # noqa: E402
from galerkin.road_profile_measured import write_profile_csv  # noqa: E402

LENGTH, SPACING, RESOLUTION = 20.0, 0.02, 1e-4  # m


def measured_profile_rows():
    """``(distances, heights)`` of the example file: (n,) and (2, n), m."""
    distances = np.round(np.arange(int(round(LENGTH / SPACING)) + 1) * SPACING, 6)
    roughness = ISO8608Profile(road_class="B", seed=2008, spacing=SPACING, length=LENGTH,
                               tracks="independent").heights_at(distances)
    features = FeatureSequence((Bump("right", position=5.0, length=0.8, height=0.09),
                                Dip("left", position=12.0, length=1.2, depth=0.03)))
    heights = np.round((roughness + features.heights_at(distances)) / RESOLUTION) * RESOLUTION
    return distances, np.round(heights, 4) + 0.0  # + 0.0: no "-0.0" in the file


def main():
    path = Path(__file__).with_name("measured_profile.csv")
    distances, heights = measured_profile_rows()
    write_profile_csv(path, distances, heights)
    print(f"wrote {path} ({distances.size} rows)")


if __name__ == "__main__":
    main()
