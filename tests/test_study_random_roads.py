"""The random-road study: its spectral and kink-lattice theory against closed forms, its
intervals, its runs through the sweep engine, the quick study and the command line."""

import math

import numpy as np
import pytest
from matplotlib.figure import Figure

from halfcar.cli import main
from verification.random_roads import lattice, spectra
from verification.random_roads.estimates import bootstrap, wilson_interval
from verification.random_roads.plan import ENVELOPE_LENGTH, SPACING, cell_scenario
from verification.random_roads.response import tyre_force_response
from verification.random_roads.runs import cells_spec
from verification.random_roads.theory import linear_system, speed_theory
from verification.studies import STUDIES


@pytest.fixture(scope="module")
def cell():
    scenario = cell_scenario("C", 40.0)
    return linear_system(scenario), scenario.profile


def test_a_road_raised_evenly_moves_no_tyre_force(cell):
    """At zero frequency the whole car rides up with the road: the tyre forces'
    response vanishes (like omega^2 M: 1e-12 of k_L at 1e-6 rad/s)."""
    system, _ = cell
    response = tyre_force_response(system, [1e-6])
    assert np.abs(response).max() < 1e-6 * system.tyre_stiffness


def test_the_image_tail_in_closed_form_carries_the_images_beyond_forty(cell):
    """40 images summed and the tail by the Hurwitz zeta against 200 images summed and
    the (then negligible) tail: equal to 1e-7 (the tail's error is the O(1) part of
    |H|^2 beyond |tau|^2, a few parts in 1e5 of a tail of 1e-3 of the variance)."""
    system, profile = cell
    coarse = spectra.force_variance(system, profile, images=40)
    fine = spectra.force_variance(system, profile, images=200)
    assert coarse == pytest.approx(fine, rel=1e-7)
    band = spectra.force_variance(system, profile, images=None)
    assert 0.8 < band[0] / coarse[0] < 1.2  # the straight lines move the variance


def test_the_force_jump_at_a_kink_is_c_L_V_times_the_slope_jump(cell):
    """The lattice model's jump F+ - F- has the variance of c_L V (s_m - s_(m-1)) exactly
    (the state is continuous at a kink): c_L^2 V^2 sum A^2/2 (4 sin^2(pi n dx) / dx)^2."""
    system, profile = cell
    moments = lattice.kink_moments(system, profile)
    before, after, cov = moments.before, moments.after, moments.across
    n, amplitude, _ = spectra.road_harmonics(profile)
    slope_jump = np.sum(amplitude ** 2 / 2 * (4 * np.sin(math.pi * n * SPACING) ** 2
                                              / SPACING) ** 2)
    expected = (system.tyre_damping * profile.speed) ** 2 * slope_jump
    assert before + after - 2 * cov == pytest.approx(np.full(2, expected), rel=1e-9)


def test_the_force_before_the_next_kink_is_the_stationary_turn_of_the_one_before_this(cell):
    """F(t_(m+1)-), the piece's start propagated by expm(A dT), against the stationary
    solution's e^(i theta) F(t_m-): equal to 1e-9 of the largest force (the harmonics'
    linear solves and one expm, each good to ~1e-13; the identity fails if the stationary
    state or the road data of a piece were wrong)."""
    system, profile = cell
    before, _, before_next = lattice.harmonic_forces(system, profile)
    n, _, _ = spectra.road_harmonics(profile)
    turn = np.exp(2j * math.pi * n * SPACING)[:, None, None]
    scale = np.abs(before).max()
    assert np.abs(before_next - turn * before).max() < 1e-9 * scale


def test_a_piece_is_shorter_than_the_force_can_turn_so_its_crossings_are_rare(cell):
    """Within a 4.5 ms piece (40 km/h) the dynamic force barely changes: F(t_m+) and
    F(t_(m+1)-) are correlated above 0.9 (the wheel hop's period is about 0.1 s), so a
    crossing within a piece is far rarer than one by a jump at class C (ratio below 1e-3:
    the study's table has 3e-6 at this speed)."""
    system, profile = cell
    moments = lattice.kink_moments(system, profile)
    correlation = moments.along / np.sqrt(moments.after * moments.before)
    assert np.all(correlation > 0.9) and np.all(correlation < 1.0)
    cells = speed_theory(40.0, ("C",))
    assert 0.0 < cells["C"].piece_rate < 1e-3 * cells["C"].jump_rate


def test_crossing_probability_against_quadrature_of_the_bivariate_normal():
    """P(F- > 0 > F+) by the tail-stable integral against scipy's bivariate normal
    (at a level where both are accurate: 2 standard deviations)."""
    from scipy.stats import multivariate_normal

    level, var_before, var_after, cov = 2.0, 1.0, 1.3, 0.4
    both = multivariate_normal([level, level], [[var_before, cov], [cov, var_after]])
    from scipy.special import ndtr
    expected = ndtr(-level / math.sqrt(var_after)) - both.cdf([0.0, 0.0])
    assert lattice.crossing_probability(level, var_before, var_after, cov) == \
        pytest.approx(expected, rel=1e-4)


def test_the_enveloped_moments_are_the_spectral_variance_and_a_converged_rate_variance():
    """Through 0.25 m: m0 equals the spectral integral of force_variance (its 40 images and
    their tail) to 1e-6; m2 at 200 images is within 4e-4 of m2 at 800 (RATE_IMAGES' claim;
    its terms fall like i^-2); at a point contact m2 is infinite and refused."""
    scenario = cell_scenario("C", 60.0, envelope_length=ENVELOPE_LENGTH)
    system, profile = linear_system(scenario), scenario.profile
    m0, m2 = spectra.enveloped_moments(system, profile)
    assert m0 == pytest.approx(spectra.force_variance(system, profile), rel=1e-6)
    _, finer = spectra.enveloped_moments(system, profile, images=800)
    assert np.all(np.abs(m2 / finer - 1.0) < 4e-4)
    point = cell_scenario("C", 60.0)
    with pytest.raises(ValueError, match="contact length"):
        spectra.enveloped_moments(linear_system(point), point.profile)


def test_rice_counts_one_crossing_per_period_of_a_narrow_band_process_at_its_mean():
    assert float(spectra.rice_rate(1.0, (2 * math.pi) ** 2, 0.0)) == pytest.approx(1.0)


def test_the_classes_scale_exactly_in_the_theory():
    """Every variance is proportional to G_d(n0): the DLC of class E (16 times C's G_d)
    is 4 times class C's."""
    cells = speed_theory(40.0, ("C", "E"))
    assert cells["E"].dlc == pytest.approx(4.0 * cells["C"].dlc, rel=1e-14)
    assert cells["E"].jump_rate > cells["C"].jump_rate


def test_intervals_repeat_and_a_proportion_at_zero_keeps_its_width():
    values = np.random.default_rng(1).normal(size=50)
    first = bootstrap(values, lambda v: v.mean(axis=1))
    assert first == bootstrap(values, lambda v: v.mean(axis=1))
    assert first.low < values.mean() < first.high
    low, high = wilson_interval(0, 200)
    assert low == 0.0 and 0.015 < high < 0.02       # z^2 / (n + z^2) = 0.0188


def test_the_runs_are_one_points_sweep_whose_points_are_the_cells_scenarios():
    spec = cells_spec([("A", 20.0), ("E", 100.0)], 2, separation=False)
    assert spec.design == "points" and spec.run_count == 4
    assert spec.options == {"statistics_start": 2.0, "separation": False}
    last = spec.scenario().replace(**spec.points[-1])
    direct = cell_scenario("E", 100.0, 2)
    assert last.profile == direct.profile and last.run == direct.run


@pytest.mark.slow  # runs the quick study (shared: tests/conftest.py)
def test_random_roads_study_is_registered_passes_and_draws(quick_study):
    assert "random_roads" in STUDIES
    result = quick_study("random_roads")
    assert result.checks and all(check.passed for check in result.checks), \
        [(c.name, c.value, c.band_text()) for c in result.checks if not c.passed]
    assert {t.key for t in result.tables} == {"random_roads_dlc", "random_roads_cells",
                                              "random_roads_rates"}
    for spec in result.figures:
        figure = Figure(figsize=spec.size)
        spec.draw(figure)
        assert len(figure.axes) >= 4


@pytest.mark.parametrize("extra, name", [
    (["--classes", "A,Q"], "--classes"), (["--speeds", "20,fast"], "--speeds"),
    (["--seeds", "1"], "--seeds"), (["--classes", "C"], "--classes"),
])
def test_random_roads_command_refuses_bad_input(tmp_path, capsys, extra, name):
    status = main(["random-roads", "--out", str(tmp_path / "out"), *extra])
    assert status == 2 and name in capsys.readouterr().err


def test_readme_random_roads_text_is_the_committed_full_report(capsys):
    """The README's random-road table and paragraph are those of the committed full report
    (reports/report.json: at least 200 seeds per cell), as printed by
    python docs/readme_random_roads.py."""
    import json
    from pathlib import Path

    from verification.study_random_roads import readme_random_roads_text

    root = Path(__file__).resolve().parents[1]
    report = json.loads((root / "reports" / "report.json").read_text())
    data = report["studies"]["random_roads"]["data"]
    assert data["seeds_per_cell"] >= 200 and data["linear_seeds"] >= 200
    assert data["classes"] == ["A", "B", "C", "D", "E"] and len(data["speeds_kmh"]) >= 5
    prose = " ".join((root / "README.md").read_text().split())
    assert " ".join(readme_random_roads_text(report).split()) in prose, \
        "README random-road text: run python docs/readme_random_roads.py"
    import runpy

    script = runpy.run_path(str(root / "docs" / "readme_random_roads.py"))
    assert script["main"]([]) == 0
    assert capsys.readouterr().out == readme_random_roads_text(report) + "\n"
