"""The gap study (FE road against the exact Galerkin road, each converged), quick version.

The study runs once per module (about 8 s of CPU); the tests check that
every check passes - the bands in the report are the bands tested here -
that its numbers hang together, and that its figure draws.
"""

import math

import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402
import pytest  # noqa: E402
from matplotlib.figure import Figure as MplFigure  # noqa: E402

from galerkin import paper_scenario, simulate  # noqa: E402
from verification.report import STUDIES  # noqa: E402
from verification.study_gap import (LEVELS, SHIFT, gap_study, instants_of,  # noqa: E402
                                    shifted_scenario)


@pytest.fixture(scope="module")
def study():
    return gap_study(quick=True)


def test_every_check_passes(study):
    failed = [(c.name, c.value, c.band_text(), c.note) for c in study.checks if not c.passed]
    assert study.checks and not failed


def test_study_is_registered_after_cross_model():
    keys = list(STUDIES)
    assert keys[keys.index("cross_model") + 1] == "gap"


def test_shape(study):
    assert study.key == "gap" and study.text.strip()
    assert len({check.name for check in study.checks}) == len(study.checks)
    for table in study.tables:
        assert table.rows and all(len(row) == len(table.columns) for row in table.rows), \
            table.key


def test_shifted_example_has_the_paper_instants():
    """The shift only moves the clock: on a coarse basis (N = 5, odd, exact time) the
    switch instants of the shifted run plus SHIFT are the paper's to 1e-10 s (the
    output grid, on which both start from rest, is the same up to round-off)."""
    paper = simulate(paper_scenario().replace(duration=1.2), full_history=False)
    shifted = simulate(shifted_scenario(), full_history=False)
    assert len(paper.switches) == len(shifted.switches) == 4
    got = instants_of(shifted)
    expected = [s.time for s in paper.switches]
    assert np.allclose([*got.located, got.landing], expected, rtol=0, atol=1e-10)


def test_agreement_table_is_consistent(study):
    """The agreement rows are the differences of the two finest levels, and the
    stored gap is the same numbers."""
    table = next(t for t in study.tables if t.key == "gap_agreement")
    for row, gap in zip(table.rows[:3], study.data["gap_s"]):
        assert row[3] == pytest.approx(row[2] - row[1], abs=1e-15)
        assert row[3] == pytest.approx(gap, abs=1e-15)
        assert abs(row[3]) <= row[6]


def test_levels_compare_like_with_like():
    """The same-integrator comparison needs the Galerkin road at the FE road's
    finest step, and the mesh refinement the finest mesh at it (the study's
    budget, <= 15 s quick and <= 90 s full on one core, is measured by
    ``halfcar report``, not here)."""
    for levels in LEVELS.values():
        assert levels.fem_substeps[-1] in levels.alpha_substeps
        assert list(levels.fem_elements) == sorted(levels.fem_elements)
        assert list(levels.galerkin) == sorted(levels.galerkin)


def test_figure_draws(study):
    for spec in study.figures:
        figure = MplFigure(figsize=spec.size)
        spec.draw(figure)
        assert figure.axes


def test_landing_is_the_bump_end(study):
    end = paper_scenario().profile.kink_times()[-1]
    assert study.data["kink_s"] == pytest.approx(end, abs=1e-12)
    assert not math.isnan(study.data["fem_time"][str(LEVELS[True].fem_substeps[-1])]
                          ["landing_s"])
    assert SHIFT == pytest.approx(0.45)
