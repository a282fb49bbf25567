"""Every scenario file in examples/ checks, shows, runs, and does what its comment says.

Runs go through the command line (``halfcar simulate FILE --json``); long
ones are shortened with ``--set run.duration=...``.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from galerkin import simulate
from halfcar.cli import main
from galerkin.profiles.measured import read_profile_csv
from galerkin.scenario import Scenario, paper_scenario
from halfcar.scenario_file import read_scenario, scenario_to_toml
from verification.measured_example import measured_example_rows

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"

DURATIONS = {"paper": None, "single_track_bump": None, "speed_bump": None,
             "speed_table": None, "pothole": None, "iso8608_class_c": 2.0, "measured": 3.0,
             "smooth_bump": None, "enveloped_bump": None}
"""Every example and the shortened duration of its test run (None: as written), s."""


def run_cli(capsys, *argv):
    status = main(list(argv))
    out, err = capsys.readouterr()
    assert status == 0, err
    return out


def simulated(capsys, name):
    duration = DURATIONS[name]
    extra = [] if duration is None else ["--set", f"run.duration={duration}"]
    return json.loads(run_cli(capsys, "simulate", str(EXAMPLES / f"{name}.toml"), "--json",
                              "--quiet", *extra))


def test_every_example_is_listed():
    assert sorted(p.stem for p in EXAMPLES.glob("*.toml")) == sorted(DURATIONS)


@pytest.mark.parametrize("name", sorted(DURATIONS))
def test_example_checks_shows_and_runs(capsys, name):
    path = EXAMPLES / f"{name}.toml"
    assert "valid" in run_cli(capsys, "scenario", "check", str(path))
    shown = run_cli(capsys, "scenario", "show", str(path))
    assert read_scenario(shown) == read_scenario(path)
    summary = simulated(capsys, name)
    assert summary["scenario"] == name
    assert summary["samples"] > 1000


def intervals(summary, wheel):
    return summary["separation_intervals_s"][wheel]


def test_paper_example_file_is_the_paper_scenario(capsys):
    assert read_scenario(EXAMPLES / "paper.toml") == paper_scenario()
    summary = simulated(capsys, "paper")
    assert summary["contact_loss_time_s"] == simulate(paper_scenario()).contact_loss_time


def test_single_track_bump_lifts_only_the_right_wheel(capsys):
    summary = simulated(capsys, "single_track_bump")
    assert intervals(summary, "left") == [] and len(intervals(summary, "right")) == 1


@pytest.mark.parametrize("name", ["speed_bump", "speed_table"])
def test_full_width_features_lift_both_wheels_alike(capsys, name):
    """Both tracks see the same road: the wheels separate together (to the
    round-off of the located instants)."""
    summary = simulated(capsys, name)
    left, right = intervals(summary, "left"), intervals(summary, "right")
    assert left and len(left) == len(right)
    np.testing.assert_allclose(left, right, rtol=0, atol=1e-12)


def test_the_smooth_bump_has_no_tyre_force_step_where_the_parabolic_one_jumps():
    """Between consecutive samples (1e-4 s) the smooth bump's tyre force changes by less
    than 5 kN (measured: 0.5 kN), where the same bump with the paper's parabolic shape
    jumps by c_L V 4 h / l = 62 kN s/m x 5.56 m/s x 0.31 = 107 kN at its start."""
    smooth = read_scenario(EXAMPLES / "smooth_bump.toml")
    assert [f.shape for f in smooth.profile.features] == ["smooth"]
    parabolic = smooth.replace(**{"profile.features": tuple(
        f.replace(shape="parabolic") for f in smooth.profile.features)})
    forces = {name: simulate(s).tyre_forces for name, s in (("smooth", smooth),
                                                           ("parabolic", parabolic))}
    steps = {name: np.abs(np.diff(f, axis=0)).max() for name, f in forces.items()}
    assert steps["smooth"] < 1e3 < 5e3 < 20e3 < steps["parabolic"]
    # docs/scenarios.md: the peak falls from 121 kN to 35 kN
    assert forces["parabolic"].max() == pytest.approx(121e3, rel=0.01)
    assert forces["smooth"].max() == pytest.approx(35e3, rel=0.02)
    assert steps["parabolic"] == pytest.approx(
        smooth.vehicle.tyre_damping * smooth.profile.speed * 4 * 0.07 / 0.9, rel=1e-3)


def test_pothole_lifts_the_left_wheel_where_the_dip_starts(capsys):
    """Entering the dip the road's rate jumps down by 4 D V / l; the tyre
    damper's force c_L dr/dt drops by 177 kN, far more than the static load,
    so the wheel leaves the road at that kink, t = 2.0 m / V."""
    summary = simulated(capsys, "pothole")
    speed = read_scenario(EXAMPLES / "pothole.toml").profile.speed
    assert intervals(summary, "left")[0][0] == pytest.approx(2.0 / speed, abs=1e-12)
    assert summary["first_separation_time_s"] == intervals(summary, "left")[0][0]
    assert intervals(summary, "right")[0][0] == pytest.approx(4.0 / speed, abs=1e-12)


def test_iso_example_is_class_c_with_277_kinks_in_its_run():
    scenario = read_scenario(EXAMPLES / "iso8608_class_c.toml")
    assert scenario.profile.gd_n0 == 256e-6 and scenario.profile.tracks == "correlated"
    assert len([t for t in scenario.profile.kink_times() if t <= scenario.run.duration]) == 277


def test_measured_example_lifts_the_right_wheel_on_the_hump(capsys):
    """The 9 cm hump is 5.0-5.8 m along the right track: t = 1.8-2.09 s."""
    summary = simulated(capsys, "measured")
    assert intervals(summary, "right") and 1.8 < intervals(summary, "right")[0][0] < 2.09


def test_measured_example_csv_is_its_generator_output_and_exports_back_exactly(capsys,
                                                                              tmp_path):
    distances, heights = measured_example_rows()
    read = read_profile_csv(str(EXAMPLES / "measured_profile.csv"))
    assert np.array_equal(read[0], distances) and np.array_equal(read[1:], heights)
    out = tmp_path / "export.csv"
    run_cli(capsys, "scenario", "profile", str(EXAMPLES / "measured.toml"), "--spacing",
            "0.02", "--out", str(out), "--set", "run.duration=7.19")
    exported = read_profile_csv(str(out))
    rows = exported[0].size
    assert rows > 900
    np.testing.assert_allclose(exported[0], distances[:rows], rtol=0, atol=1e-12)
    # the export's distances are k * 0.02, the file's rounded to 1e-6 m: the same
    # heights up to the slope times that rounding (below 1e-16 m)
    np.testing.assert_allclose(exported[1:], heights[:, :rows], rtol=0, atol=1e-15)
