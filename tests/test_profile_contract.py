"""Contract tests: every registered profile kind and feature kind.

The tests are parametrised over :data:`galerkin.profiles.PROFILE_KINDS` and
:data:`galerkin.profiles.FEATURE_KINDS`, so a kind registered there is
checked without new test code. Each kind is built from the defaults its keys
declare (:meth:`~galerkin.profiles.keys.TableKind.file_keys`); a kind whose
defaults cannot make an instance (a measured profile needs a file, a feature
sequence its features) takes the values of :data:`EXAMPLE_VALUES`.

* the file format: a scenario with the kind reads back equal from the TOML
  it writes, the text is a fixed point, every key carries its unit or its
  allowed values, giving the declared defaults equals leaving them out;
* the road: shapes, sorted finite kinks, level at ``t = 0``, finite samples
  at every kink and just before it, the Taylor data at each kink predict the
  road up to the next one (a polynomial of the profile's ``road_degree``;
  features also seen through a tyre's contact length, cubic for curved
  ones), the vectorised evaluations agree with the scalar one, heights in distance agree with heights in time;
* what the scenario's checks and the resolution guard ask: the scenario
  validates, event durations are positive, implied quantities name inputs
  of the scenario;
* the event integrator runs a scenario on the kind (rigid road, short run);
* a kind registered here - a profile kind and a feature kind - is read from
  TOML, written back and checked by the same functions, with no change to
  the file format.

Tolerances. The Taylor prediction and the evaluations compared below are a
handful of floating-point operations on distances of at most ~100 m and
heights of centimetres, so they agree to ~1e-14 m; 1e-12 m leaves a factor
of 100 and still fails on a wrong slope (1 cm/m over 1 mm is 1e-5 m) or a
wrong curvature. Rates are ``V`` times larger: 1e-10 m/s.
"""

from __future__ import annotations

import dataclasses
import math
import tomllib
from dataclasses import dataclass
from typing import ClassVar

import numpy as np
import pytest

from galerkin import simulate
from galerkin.errors import ParameterError
from galerkin.profiles import (FEATURE_KINDS, LINEAR, PARABOLA, PROFILE_KINDS, Feature,
                               FeatureSequence, RoadProfile)
from galerkin.profiles.measured import write_profile_csv
from galerkin.scenario import paper_scenario
from galerkin.validation import Implied
from halfcar.scenario_file import ScenarioFileError, read_scenario, scenario_to_toml

HEIGHT_TOL = 1e-12
"""m (module docstring)."""
RATE_TOL = 1e-10
"""m/s (module docstring)."""


def _measured_csv(folder):
    path = folder / "contract_profile.csv"
    distances = np.linspace(0.0, 6.0, 61)
    heights = np.vstack([0.01 * np.sin(distances), 0.005 * np.cos(3.0 * distances)])
    write_profile_csv(path, distances, heights)
    return str(path)


def _one_of_each_feature(folder):
    return {"features": tuple(feature_instance(name) for name in FEATURE_KINDS)}


EXAMPLE_VALUES = {"measured": lambda folder: {"path": _measured_csv(folder)},
                  "features": _one_of_each_feature}
"""Values for the kinds whose defaults make no instance, by kind: ``f(folder) -> values``."""


def defaults(cls, name):
    """The declared defaults of kind ``name`` (keys without a default left out)."""
    return {key.name: key.default for key in cls.file_keys(name) if key.default is not None}


def feature_instance(name):
    cls = FEATURE_KINDS[name]
    return cls.from_file(name, defaults(cls, name))


def profile_instance(name, folder):
    cls = PROFILE_KINDS[name]
    values = defaults(cls, name) | EXAMPLE_VALUES.get(name, lambda _: {})(folder)
    return cls.from_file(name, values)


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    return tmp_path_factory.mktemp("profile-contract")


# ---------------------------------------------------------------------------
# the checks, one function per part of the contract (used for the registered
# kinds and for the kinds registered by the tests below)
# ---------------------------------------------------------------------------
def check_file_format(profile, name):
    assert profile.file_name() == name
    scenario = dataclasses.replace(paper_scenario(), profile=profile)
    text = scenario_to_toml(scenario)
    back = read_scenario(text)
    assert back == scenario
    assert scenario_to_toml(back) == text
    table = tomllib.loads(text)["profile"]
    assert table["kind"] == name
    keys = type(profile).file_keys(name)
    assert all(key.note for key in keys), "every key declares its unit or allowed values"
    quiet = {name for klass in type(profile).__mro__
             for name in vars(klass).get("_quiet_defaults", ())}
    at_default = {key.name for key in keys if key.name in quiet
                  and getattr(profile, key.name) == key.default}
    assert {key.name for key in keys if not key.tables} - at_default <= set(table)
    # the declared defaults are what leaving the keys out gives
    cls = type(profile)
    required = {key.name: profile.file_values()[key.name] for key in keys
                if key.required or key.default is None}
    assert cls.from_file(name, required) == cls.from_file(name, defaults(cls, name) | required)


def check_road(profile, duration):
    kinks = profile.kink_times()
    assert kinks == sorted(kinks) and all(math.isfinite(t) and t > 0.0 for t in kinks)
    assert profile.road_degree in (2, 3)
    width = profile.road_degree + 1  # r, r', r'' (and r''' on a cubic road)
    assert profile.polynomial(0.0).shape == (2, width)
    np.testing.assert_array_equal(profile.polynomial(0.0)[:, 0], [0.0, 0.0])
    instants = np.array([0.0] + kinks + list(np.nextafter(kinks, 0.0)))
    assert np.all(np.isfinite(profile.samples(instants)))
    # the Taylor data at each kink are the road up to the next one
    ends = [0.0] + [t for t in kinks if t < duration] + [duration]
    for a, b in zip(ends[:-1], ends[1:]):
        taylor = np.zeros((2, 4))
        taylor[:, :width] = profile.polynomial(a)
        r, rate, curvature, third = (column[:, None] for column in np.moveaxis(taylor, 1, 0))
        tau = np.linspace(0.0, b - a, 6)[:-1]
        data = profile.samples(a + tau)
        np.testing.assert_allclose(data[:, 0], r + rate * tau + 0.5 * curvature * tau**2
                                   + third * tau**3 / 6.0, rtol=0, atol=HEIGHT_TOL)
        np.testing.assert_allclose(data[:, 1], rate + curvature * tau + 0.5 * third * tau**2,
                                   rtol=0, atol=RATE_TOL)
    # the evaluations agree with one another
    times = np.linspace(0.0, duration, 257)
    data = profile.samples(times)
    assert data.shape == (2, width, times.size)
    scalar = np.stack([profile.polynomial(float(t)) for t in times], axis=-1)
    np.testing.assert_allclose(data, scalar, rtol=0, atol=HEIGHT_TOL)
    np.testing.assert_allclose(profile.height(times), data[:, 0], rtol=0, atol=HEIGHT_TOL)
    np.testing.assert_allclose(profile.rate(times), data[:, 1], rtol=0, atol=RATE_TOL)
    np.testing.assert_allclose(profile.heights_at(profile.speed * times), data[:, 0],
                               rtol=0, atol=HEIGHT_TOL)


def check_questions(profile):
    """What the scenario's checks and the resolution guard ask the profile."""
    scenario = dataclasses.replace(paper_scenario(), profile=profile)  # validates
    durations = profile.event_durations(scenario.run.duration)
    assert all(isinstance(label, str) and seconds > 0.0 and math.isfinite(seconds)
               for label, seconds in durations.items())
    parameters = scenario.parameters()
    for quantity in profile.implied_quantities(scenario.vehicle):
        assert isinstance(quantity, Implied) and math.isfinite(quantity.value)
        assert all(name in parameters for name in quantity.inputs), quantity.inputs


def check_runs(profile):
    scenario = dataclasses.replace(paper_scenario(), profile=profile).replace(duration=1.5)
    result = simulate(scenario, road="rigid")
    assert np.all(np.isfinite(result.coordinates)) and np.all(result.tyre_forces >= 0.0)


def check_feature(feature, name):
    assert feature.file_name() == name
    pieces = feature.pieces()
    assert pieces and pieces[0][1] == feature.position
    end = feature.position
    height = 0.0
    for form, start, length, a, b in pieces:
        assert form in (PARABOLA, LINEAR) and length > 0.0
        assert start == pytest.approx(end, abs=HEIGHT_TOL)  # consecutive
        at_start = 0.0 if form == PARABOLA else a
        assert at_start == pytest.approx(height, abs=HEIGHT_TOL)  # continuous
        height = 0.0 if form == PARABOLA else a + b * length
        end = start + length
    assert height == pytest.approx(0.0, abs=HEIGHT_TOL)  # back to the level road
    assert feature.as_dict()["type"] == name


# ---------------------------------------------------------------------------
# every registered kind
# ---------------------------------------------------------------------------
@pytest.mark.parametrize("name", PROFILE_KINDS.names())
def test_every_profile_kind_keeps_the_contract(name, folder):
    profile = profile_instance(name, folder)
    assert isinstance(profile, RoadProfile)
    check_file_format(profile, name)
    check_road(profile, duration=paper_scenario().run.duration)
    check_questions(profile)
    check_runs(profile)


@pytest.mark.parametrize("name", FEATURE_KINDS.names())
def test_every_feature_kind_keeps_the_contract(name):
    feature = feature_instance(name)
    assert isinstance(feature, Feature)
    check_feature(feature, name)
    for profile in (FeatureSequence((feature,)), FeatureSequence((feature,), speed=7.5),
                    FeatureSequence((feature, feature.replace(track="left"),
                                     feature.replace(position=feature.position + 0.3))),
                    FeatureSequence((feature,), envelope_length=0.25)):  # seen by a tyre
        check_file_format(profile, "features")
        check_road(profile, duration=3.0)
        check_questions(profile)


# ---------------------------------------------------------------------------
# a kind registered at test time
# ---------------------------------------------------------------------------
@dataclass(frozen=True)
class Wedge(RoadProfile):
    """Both tracks rise linearly by ``rise`` over ``length`` from ``position``
    on and fall back over the same length (one kink in the middle)."""

    position: float = 1.0
    length: float = 1.5
    rise: float = 0.02
    label: str = "wedge"
    speed: float = 4.0

    kind: ClassVar[str] = "wedge"
    _units = {"position": "m", "length": "m", "rise": "m", "speed": "m/s"}
    _rules = {"position": "nonnegative", "length": "positive", "rise": "finite",
              "speed": "positive"}
    _key_options = {"label": {"note": "any text", "optional": True}}

    def kink_times(self):
        ends = [(self.position + k * self.length) / self.speed for k in range(3)]
        return [t for t in ends if t > 0.0]

    def polynomial(self, t):
        start, top, end = ((self.position + k * self.length) / self.speed for k in range(3))
        rate = self.rise / self.length * self.speed
        if start <= t < top:
            r, dr = rate * (t - start), rate
        elif top <= t < end:
            r, dr = self.rise - rate * (t - top), -rate
        else:
            r, dr = 0.0, 0.0
        return np.array([[r, dr, 0.0], [r, dr, 0.0]])


@dataclass(frozen=True)
class Notch(Feature):
    """A V-shaped groove: down by ``depth`` over ``width / 2``, up again."""

    track: str = "both"
    position: float = 1.0
    width: float = 0.2
    depth: float = 0.01

    type: ClassVar[str] = "notch"
    _units = {"position": "m", "width": "m", "depth": "m"}
    _rules = {"position": "nonnegative", "width": "positive", "depth": "positive"}

    def pieces(self):
        half = 0.5 * self.width
        slope = self.depth / half
        return [(LINEAR, self.position, half, 0.0, -slope),
                (LINEAR, self.position + half, half, -self.depth, slope)]


@pytest.fixture
def registered():
    PROFILE_KINDS.register("wedge", Wedge)
    FEATURE_KINDS.register("notch", Notch)
    try:
        yield
    finally:
        PROFILE_KINDS.unregister("wedge")
        FEATURE_KINDS.unregister("notch")


def test_a_registered_profile_kind_is_read_written_and_checked(registered):
    scenario = read_scenario('base = "paper"\n[profile]\nkind = "wedge"\nrise = 0.03\n'
                             'label = "a \\"quoted\\" wedge"\n')
    assert scenario.profile == Wedge(rise=0.03, label='a "quoted" wedge')
    text = scenario_to_toml(scenario)
    assert "flat, parabolic_bumps, features, measured, iso8608, wedge" in text
    assert read_scenario(text) == scenario
    # a complete file may leave the optional key out, not a required one
    complete = "\n".join(line for line in text.splitlines() if not line.startswith("label"))
    assert read_scenario(complete).profile == Wedge(rise=0.03)
    with pytest.raises(ScenarioFileError, match="profile.position is missing"):
        read_scenario("\n".join(line for line in text.splitlines()
                                if not line.startswith("position")))
    check_file_format(scenario.profile, "wedge")
    check_road(scenario.profile, duration=2.0)
    check_questions(scenario.profile)


def test_a_registered_kind_gets_the_file_formats_errors(registered):
    text = 'base = "paper"\n[profile]\nkind = "wedge"\nrsie = 0.03\n'
    with pytest.raises(ScenarioFileError) as caught:
        read_scenario(text)
    assert caught.value.line == 4 and caught.value.name == "profile.rsie"
    assert "did you mean 'rise'?" in str(caught.value)
    with pytest.raises(ScenarioFileError) as caught:
        read_scenario('base = "paper"\n[profile]\nkind = "wedge"\nlength = -1.0\n')
    assert caught.value.line == 4 and caught.value.name == "profile.length"
    with pytest.raises(ScenarioFileError) as caught:
        read_scenario('base = "paper"\n[profile]\nkind = "wedge"\nlabel = 3\n')
    assert caught.value.line == 4 and "a string: any text" in str(caught.value)
    with pytest.raises(ScenarioFileError, match="did you mean 'wedge'"):
        read_scenario('base = "paper"\n[profile]\nkind = "wedgee"\n')


def test_a_registered_feature_kind_is_read_written_and_checked(registered):
    scenario = read_scenario(
        'base = "paper"\n[profile]\nkind = "features"\n[[profile.features]]\n'
        'type = "notch"\ntrack = "right"\nposition = 2.0\nwidth = 0.3\ndepth = 0.02\n'
        '[[profile.features]]\ntype = "dip"\ntrack = "left"\nposition = 2.0\n'
        'length = 0.5\ndepth = 0.01\n')
    notch = Notch("right", 2.0, 0.3, 0.02)
    assert scenario.profile.features[0] == notch
    assert read_scenario(scenario_to_toml(scenario)) == scenario
    with pytest.raises(ScenarioFileError) as caught:
        read_scenario('base = "paper"\n[profile]\nkind = "features"\n[[profile.features]]\n'
                      'type = "notch"\ntrack = "right"\nposition = 2.0\nwidth = 0.3\n')
    assert caught.value.name == "profile.features[1].depth"
    assert "every notch gives track, position, width, depth" in str(caught.value)
    check_feature(notch, "notch")
    check_road(scenario.profile, duration=2.0)
    check_file_format(scenario.profile, "features")


def test_a_kind_that_is_not_a_profile_is_refused_on_use():
    PROFILE_KINDS.register("not-a-profile", "galerkin.profiles.features:Bump")
    try:
        with pytest.raises(ParameterError, match="RoadProfile dataclass subclass"):
            PROFILE_KINDS["not-a-profile"]
        with pytest.raises(ScenarioFileError) as caught:
            read_scenario('base = "paper"\n[profile]\nkind = "not-a-profile"\n')
        assert caught.value.line == 3
    finally:
        PROFILE_KINDS.unregister("not-a-profile")


def test_a_kind_whose_field_hides_a_contract_method_is_refused():
    @dataclass(frozen=True)
    class Shadowing(RoadProfile):
        height: float = 0.1  # would hide RoadProfile.height(t)
        speed: float = 3.0
        kind: ClassVar[str] = "shadowing"

    PROFILE_KINDS.register("shadowing", Shadowing)
    try:
        with pytest.raises(ParameterError, match="do not hide the RoadProfile contract's height"):
            PROFILE_KINDS["shadowing"]
    finally:
        PROFILE_KINDS.unregister("shadowing")
