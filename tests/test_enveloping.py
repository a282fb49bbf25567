"""Tyre enveloping (galerkin.profiles.enveloping): the moving average of a road over the
contact length - piecewise linear (quadratic pieces) or with curved features (cubic
pieces) - exact, C1, integrated exactly by the event integrator."""

import numpy as np
import pytest
from scipy.integrate import quad

import galerkin.integrators.kink_batch as kink_batch
from galerkin import simulate
from galerkin.errors import ParameterError
from galerkin.peaks import kink_rate_jumps
from galerkin.profiles import Bump, FeatureSequence, ISO8608Profile, Table
from galerkin.profiles.enveloping import EnvelopedPieces, EnvelopedTracks
from galerkin.profiles.sampled import PiecewiseLinearTracks
from galerkin.scenario import paper_scenario
from halfcar import read_scenario
from halfcar.example_files import example_path


@pytest.fixture(scope="module")
def rough():
    """Random samples 5 cm apart from x = 0.3 m: level before and after."""
    rng = np.random.default_rng(4)
    x = 0.3 + 0.05 * np.arange(60)
    heights = np.cumsum(rng.normal(0.0, 0.004, (2, 60)), axis=1)
    heights -= heights[:, :1]
    return PiecewiseLinearTracks(x, heights, speed=2.0)


@pytest.mark.parametrize("length", [0.25, 0.17])
def test_the_heights_are_the_moving_average_of_the_road(rough, length):
    """Against the trapezoid rule on 40,001 points per window (exact on each straight
    piece; at a kink between two points it errs by at most (a / 40000)^2 |D| / 8, a few
    1e-13 m per kink, so the band is 1e-11 m), less the average at x = 0 (every profile
    starts at 0)."""
    road = EnvelopedTracks(rough, length)
    at = np.array([0.0, 0.41, 0.777, 1.5, 2.1, 3.3, 3.5])

    def average(x):
        xi = np.linspace(x - length / 2, x + length / 2, 40001)
        return np.trapezoid(rough.heights_at(xi), xi, axis=1) / length

    expected = np.array([average(x) for x in at]).T - average(0.0)[:, None]
    np.testing.assert_allclose(road.heights_at(at), expected, rtol=0, atol=1e-11)


def test_the_road_is_c1_and_its_curvature_jumps_at_the_knots(rough):
    """At each knot the height and the rate are continuous (to round-off: 1e-12 m,
    1e-10 m/s) and the curvature jumps; a = 5 dx makes the knots of X + a/2 and of
    X - a/2 one family: one knot per sample and five more (65 for 60 samples)."""
    road = EnvelopedTracks(rough, 0.25)
    knots = np.array(road.kink_times())
    assert knots.size == 65
    right = road.samples(knots)
    before = road.samples(knots - 1e-9)     # the piece before, 1 ns earlier
    left = before.copy()                    # carried to the knot by its Taylor data
    left[:, 0] += before[:, 1] * 1e-9 + 0.5 * before[:, 2] * 1e-18
    left[:, 1] += before[:, 2] * 1e-9
    np.testing.assert_allclose(right[:, 0], left[:, 0], rtol=0, atol=1e-12)
    np.testing.assert_allclose(right[:, 1], left[:, 1], rtol=0, atol=1e-10)
    assert np.abs(right[:, 2] - before[:, 2]).max() > 1e-3
    assert len(EnvelopedTracks(rough, 0.17).kink_times()) > 100   # two families


def test_the_iso_roads_tyre_force_has_no_steps_and_its_kinks_batch(monkeypatch):
    """Point contact: the force steps by kN at every sample; through 25 cm (five
    samples) it changes by less than 100 N between samples 1e-4 s apart, and its knots
    are equally spaced on the grid, so the run batches."""
    point = read_scenario(example_path("iso8608_class_c")).replace(duration=4.0)
    tyre = point.replace(**{"profile.envelope_length": 0.25})
    batched = []
    original = kink_batch.KinkBatcher.batch
    monkeypatch.setattr(kink_batch.KinkBatcher, "batch",
                        lambda self, *a: batched.append(original(self, *a)) or batched[-1])
    steps = {name: np.abs(np.diff(simulate(s).tyre_forces, axis=0)).max()
             for name, s in (("point", point), ("tyre", tyre))}
    assert steps["tyre"] < 100.0 < 1000.0 < steps["point"]
    assert sum(outcome[2] for outcome in batched) > 100


def test_the_event_integrator_is_exact_on_the_enveloped_road():
    """The measured example through 25 cm lifts the right wheel; its switch instants
    against solve_ivp restarted at every knot (DOP853, rtol 1e-10): within 1e-9 s (the
    band of tests/test_profiles_vs_solve_ivp.py)."""
    from verification.references import solve_ivp_reference

    scenario = read_scenario(example_path("measured")).replace(
        **{"profile.envelope_length": 0.25, "run.duration": 2.3})
    ours = simulate(scenario).switches
    theirs = solve_ivp_reference(scenario, road="galerkin", method="DOP853", rtol=1e-10,
                                 atol=1e-12, separation=True, tyre_reading="centre").switches
    assert ours and [(s.wheel, s.contact) for s in ours] == \
        [(s.wheel, s.contact) for s in theirs]
    assert max(abs(a.time - b.time) for a, b in zip(ours, theirs)) < 1e-9


def test_straight_features_are_enveloped_as_piecewise_linear_tracks():
    """Straight ramps: quadratic pieces (degree 2), as a measured road's."""
    table = FeatureSequence((Table("both", 1.0, 0.075, 0.5, 1.0),), speed=5.0,
                            envelope_length=0.2)
    assert table.road_degree == 2 and isinstance(table._enveloped, EnvelopedTracks)
    kinks = table.kink_times()
    assert len(kinks) == 8 and kinks[0] == pytest.approx(0.9 / 5.0)  # 1.0 - 0.2/2 m
    rates = table.samples(np.array(kinks))[:, 1]
    before = table.samples(np.array(kinks) - 1e-9)[:, 1]
    np.testing.assert_allclose(rates, before, rtol=0, atol=1e-6)     # no rate jump


# -- curved features: cubic pieces ---------------------------------------------------------
CURVED = {"parabolic": (Bump("left", 1.0, 0.75, 0.1), Bump.dip("right", 1.2, 0.6, 0.04)),
          "smooth": (Bump("left", 1.0, 0.75, 0.1, "smooth"),
                     Bump.dip("right", 1.2, 0.6, 0.04, "smooth"),
                     Table("both", 2.0, 0.05, 0.4, 0.3, ramps="smooth"))}
"""Curved features on each track, overlapping on the road (their windows too)."""


def _breaks(features):
    """Distances where a feature's piece starts or ends, m."""
    return sorted({x for f in features for _, start, length, *_ in f.pieces()
                   for x in (start, start + length)})


@pytest.mark.parametrize("shape", sorted(CURVED))
@pytest.mark.parametrize("length", [0.25, 0.1])
def test_curved_features_heights_are_the_moving_average_of_the_road(shape, length):
    """Against scipy.integrate.quad of the point-contact road over the window, split at
    the features' breaks: Gauss-Kronrod is exact on each piece of degree <= 2, so the
    reference errs by round-off (~1e-17 m); the band, 1e-12 m, is far below what a wrong
    piece would give (a curvature of 1.4 /m wrong over a 0.1 m window: ~1e-3 m)."""
    point = FeatureSequence(CURVED[shape], speed=3.0)
    road = point.replace(envelope_length=length)
    assert road.road_degree == 3 and isinstance(road._enveloped, EnvelopedPieces)
    breaks = _breaks(CURVED[shape])

    def average(x, wheel):
        low, high = x - length / 2, x + length / 2
        inner = [b for b in breaks if low < b < high]
        value, _ = quad(lambda u: point.heights_at([u])[wheel, 0], low, high,
                        points=inner or None, epsabs=1e-15, epsrel=1e-14, limit=200)
        return value / length

    at = np.concatenate([np.linspace(0.0, 3.0, 37), [1.0, 1.375, 1.2 + 0.05, 2.4]])
    expected = np.array([[average(x, j) - average(0.0, j) for x in at] for j in range(2)])
    np.testing.assert_allclose(road.heights_at(at), expected, rtol=0, atol=1e-12)
    # in time as in distance; the amplitude scales every height
    np.testing.assert_allclose(road.samples(at / road.speed)[:, 0], expected, rtol=0,
                               atol=1e-12)
    np.testing.assert_allclose(road.replace(height_scale=-0.5).heights_at(at),
                               -0.5 * expected, rtol=0, atol=1e-12)


@pytest.mark.parametrize("shape", sorted(CURVED))
def test_curved_features_enveloped_road_is_smooth_across_its_knots(shape):
    """At each knot the left limit (the piece before, from 1 ns earlier, carried by its
    cubic Taylor data: exact but for round-off, ~1e-16 of each datum) equals the right
    one: the height and rate always (1e-12 m, 1e-10 m/s: C1, no tyre-force step); for
    the smooth shapes, whose slope is continuous, the curvature too (1e-8 m/s^2: C2).
    What may jump does, somewhere: the paper's parabola's curvature (its slope jumps by
    4 h / l), the smooth shapes' third derivative (their curvature jumps)."""
    road = FeatureSequence(CURVED[shape], speed=3.0, envelope_length=0.25)
    knots = np.array(road.kink_times())
    # X -+ a/2 at each break (where X_j - X_i = a, one knot)
    expected = sorted({round(x + side * 0.125, 9) for x in _breaks(CURVED[shape])
                       for side in (-1, 1)})
    np.testing.assert_allclose(knots * road.speed, expected, rtol=0, atol=1e-9)
    right = road.samples(knots)
    before = road.samples(knots - 1e-9)
    assert right.shape == (2, 4, knots.size)
    d = 1e-9
    left = np.stack([before[:, 0] + before[:, 1] * d + before[:, 2] * d**2 / 2
                     + before[:, 3] * d**3 / 6,
                     before[:, 1] + before[:, 2] * d + before[:, 3] * d**2 / 2,
                     before[:, 2] + before[:, 3] * d, before[:, 3]], axis=1)
    np.testing.assert_allclose(right[:, 0], left[:, 0], rtol=0, atol=1e-12)
    np.testing.assert_allclose(right[:, 1], left[:, 1], rtol=0, atol=1e-10)
    # what the peaks read: no rate jump, each piece carried over its whole length
    _, rate_jumps = kink_rate_jumps(road, 2.0)
    assert np.abs(rate_jumps).max() < 1e-10
    jumps = np.abs(right - left).max(axis=(0, 2))
    if shape == "parabolic":
        assert jumps[2] > 1.0                     # V^2 4 h / (l a) = 19 m/s^2 at the bump
    else:
        np.testing.assert_allclose(right[:, 2], left[:, 2], rtol=0, atol=1e-8)
        assert jumps[3] > 1.0


def test_paper_bump_enveloped_tyre_force_has_no_step():
    """The paper's scenario: the parabola's slope jump steps the point-contact tyre
    force by c_L V 4 h / l (about 107 kN); through 0.25 m (cubic pieces) the force
    changes by less than 5 kN between samples 1e-4 s apart."""
    point = paper_scenario()
    tyre = point.replace(**{"profile.envelope_length": 0.25})
    assert tyre.profile.road_degree == 3 and point.run.time_step == 1e-4
    steps = [np.abs(np.diff(simulate(s).tyre_forces, axis=0)).max() for s in (point, tyre)]
    assert steps[1] < 5e3 < 1e5 < steps[0]


def test_the_event_integrator_is_exact_on_an_enveloped_parabolic_bump():
    """The paper's vehicle and bumps through 0.25 m: both wheels lift off. Against
    solve_ivp (DOP853, rtol 1e-10) restarted at every knot and reading the cubic
    Taylor data (verification.references): the same switches, at instants within 1e-9 s
    (the band of tests/test_profiles_vs_solve_ivp.py; they agree to ~1e-12 s here). The
    heights themselves are checked against quadrature above."""
    from verification.references import solve_ivp_reference

    scenario = paper_scenario().replace(**{"profile.envelope_length": 0.25})
    ours = simulate(scenario).switches
    theirs = solve_ivp_reference(scenario, road="galerkin", method="DOP853", rtol=1e-10,
                                 atol=1e-12, separation=True, tyre_reading="centre").switches
    assert len(ours) >= 4 and {s.wheel for s in ours} == {0, 1}
    assert [(s.wheel, s.contact) for s in ours] == [(s.wheel, s.contact) for s in theirs]
    assert max(abs(a.time - b.time) for a, b in zip(ours, theirs)) < 1e-9


def test_a_cubic_road_is_propagated_the_same_every_way():
    """The eigenbasis propagation, a summary run and the energy accounting take the
    degree-3 road data too: the same switches as the dense propagation (to 1e-12 s: the
    two differ by round-off), a summary's bit for bit, and the work-energy identity
    closes (residual below 1e-9 of the largest term, the band of exact propagation)."""
    from galerkin.energy import energy_balance

    scenario = paper_scenario().replace(duration=1.5, **{"profile.envelope_length": 0.25})
    dense = simulate(scenario, full_history=True)
    modal = simulate(scenario, propagation="modal")
    summary = simulate(scenario, record="summary")
    assert [s.time for s in summary.switches] == [s.time for s in dense.switches]
    assert max(abs(a.time - b.time) for a, b in zip(modal.switches, dense.switches)) < 1e-12
    balance = energy_balance(dense)
    assert np.abs(balance["residual"]).max() < 1e-9 * balance["scale"]


@pytest.mark.parametrize("options", [dict(integrator="event-implicit"),
                                     dict(integrator="paper"), dict(road="fem")],
                         ids=["event-implicit", "paper", "fem"])
def test_the_inexact_integrators_read_the_cubic_road(options):
    """Integrators that step read heights and rates at their step times (the cubic
    evaluated): their switch instants approach the exact ones - within 1e-3 s at
    the paper's step (the Newmark scheme's error at 1e-4 s, the FE road's
    discretisation difference ~1.5e-3 s allowed 2e-3 s)."""
    scenario = paper_scenario().replace(duration=1.5, **{"profile.envelope_length": 0.25})
    exact = simulate(scenario).switches
    theirs = simulate(scenario, **options).switches
    assert [(s.wheel, s.contact) for s in theirs] == [(s.wheel, s.contact) for s in exact]
    band = 2e-3 if "road" in options else 1e-3
    assert max(abs(a.time - b.time) for a, b in zip(theirs, exact)) < band


def test_an_enveloped_iso_road_keeps_its_spacing_and_starts_at_rest():
    profile = ISO8608Profile(road_class="C", seed=2, length=20.0, envelope_length=0.25)
    np.testing.assert_array_equal(profile.polynomial(0.0)[:, 0], [0.0, 0.0])
    np.testing.assert_array_equal(profile.sample_distances,
                                  ISO8608Profile(road_class="C", seed=2,
                                                 length=20.0).sample_distances)


def test_the_docs_figure_draws():
    """docs/scenarios.md's figure is made by docs/enveloping_figure.py: it draws."""
    import runpy
    from pathlib import Path

    from matplotlib.figure import Figure

    script = runpy.run_path(str(Path(__file__).resolve().parents[1] / "docs"
                                / "enveloping_figure.py"))
    figure = Figure(figsize=(8.0, 6.5))
    script["draw"](figure)
    assert len(figure.axes) == 3 and all(len(ax.lines) == 2 for ax in figure.axes)


@pytest.mark.parametrize("make", [
    lambda a: paper_scenario().replace(**{"profile.envelope_length": a}).profile,
    lambda a: ISO8608Profile(road_class="C", seed=2, length=20.0, envelope_length=a),
], ids=["paper-bumps", "iso"])
@pytest.mark.parametrize("length", [1e-10, 1e-6, 9.9e-4])
def test_a_contact_length_below_a_millimetre_is_refused_by_name(make, length):
    """Below 1e-9 of the break spacing the two knots of a break merged and cancelled: the
    paper's bumps through 1e-10 m had no kink left and a run gave the static load as its
    peak force. Now any length between 0 and 1 mm is refused, naming the field."""
    with pytest.raises(ParameterError, match=r"profile\.envelope_length .* at least 0\.001 m"):
        make(length)


def test_the_shortest_contact_length_keeps_both_knots_of_every_break():
    """At 1 mm the paper's bumps keep two knots per break (8: 4 breaks of slope or
    curvature per bump, each split in two) and the run sees the bumps' force (far above
    the static 13.8 kN wheel load)."""
    scenario = paper_scenario().replace(**{"profile.envelope_length": 1e-3})
    point = paper_scenario()
    assert len(scenario.profile.kink_times()) == 2 * len(point.profile.kink_times())
    summary = simulate(scenario, record="summary")
    peak = max(summary.peak_tyre_force["left"], summary.peak_tyre_force["right"])
    assert peak > 5 * summary.static.tyre_forces[0]
