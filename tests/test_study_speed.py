"""The speed measurements (verification/benchmark.py) behind benchmarks/ and the speed study.

Timings are not asserted (they depend on the machine's load); what is asserted is
deterministic: which runs are made and in what order, the sizes measured, the output
bytes counted, the agreement of the switch instants. The quick study itself runs in
tests/test_report.py (its checks pass, its figures draw).
"""

import json
from pathlib import Path

import pytest

from galerkin import ParameterError, paper_scenario, simulate
from galerkin.integrators import Switch
from verification.benchmark import (COST_LEVELS, SETUP_DURATION, cost_against_size,
                                    cost_scenario, cost_series, interleaved_times,
                                    output_bytes, paper_example_side_by_side,
                                    readme_speed_text, switch_agreement)

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "benchmarks" / "results"


def test_interleaved_times_call_every_function_once_per_round():
    calls = []
    times, values = interleaved_times(
        {"a": lambda: calls.append("a") or 1, "b": lambda: calls.append("b") or 2}, 3)
    assert calls == ["a", "b"] * 3
    assert values == {"a": 1, "b": 2}
    assert [len(seconds) for seconds in times.values()] == [3, 3]
    assert all(s >= 0.0 for seconds in times.values() for s in seconds)


def test_switch_agreement_compares_only_the_same_switch_sequence():
    first = [Switch(0.5, 1, 0), Switch(0.7, 1, 1)]
    assert switch_agreement(first, [Switch(0.5 + 2e-13, 1, 0), Switch(0.7, 1, 1)]) == \
        pytest.approx(2e-13, rel=1e-3)  # the difference of two floats near 0.5
    assert switch_agreement([], []) == 0.0
    with pytest.raises(RuntimeError, match="different switch sequences"):
        switch_agreement(first, [Switch(0.5, 0, 0), Switch(0.7, 0, 1)])
    with pytest.raises(RuntimeError):
        switch_agreement(first, first[:1])


def test_cost_series_levels_are_nested_and_checked():
    benchmark = cost_series("benchmark")
    for level in COST_LEVELS:
        for label, (road, options, size_name, sizes) in cost_series(level).items():
            assert sizes and set(sizes) <= set(benchmark[label][3]), (level, label)
    assert set(cost_series("quick")) <= set(cost_series("report")) == set(benchmark)
    with pytest.raises(ParameterError):
        cost_series("huge")


def test_cost_scenario_keeps_the_examples_contact_loss_times():
    # the bumps begin 0.45 s earlier on a road at rest: the same motion, shifted; the
    # switch instants move by 0.45 s up to round-off in their location (~1e-15 s)
    shifted = simulate(cost_scenario(0.7)).contact_loss_time
    example = simulate(paper_scenario().replace(duration=1.2)).contact_loss_time
    for wheel in ("left", "right"):
        assert shifted[wheel] == pytest.approx(example[wheel], abs=1e-12)
        assert shifted[wheel] > 0.05  # both wheels separate within the window


def test_cost_against_size_measures_rate_setup_and_stability_check():
    series = {"rigid, event": ("rigid", {}, None, (0,)),
              "Galerkin odd, event": ("galerkin", {"basis": "odd"}, "modes", (5, 10))}
    lines = []
    measured = cost_against_size(cost_scenario(0.05), series, repeat=2, progress=lines.append)
    assert list(measured) == list(series)
    assert [p["degrees_of_freedom"] for p in measured["Galerkin odd, event"]] == [9, 14]
    assert measured["rigid, event"][0]["degrees_of_freedom"] == 4
    for points in measured.values():
        for point in points:
            assert point["integrator"] == "event" and point["runs"] == 2
            assert point["setup_s"] > 0 and point["stability_check_s"] > 0
    assert len(lines) == 3
    with pytest.raises(ParameterError):
        cost_against_size(cost_scenario(SETUP_DURATION), series)


def test_side_by_side_agrees_with_solve_ivp_and_counts_the_output():
    scenario = paper_scenario().replace(duration=1.2)  # all four switches of the example
    data = paper_example_side_by_side(scenario, repeat=1, events_only=True)
    assert data["switch_count"] == 4
    # solve_ivp's own error at rtol 1e-10 (5e-13 s on the full example): the target
    assert data["switch_agreement_s"] <= 1e-12
    # without restarts at the kinks solve_ivp finds the same switches 1.2e-12 s off at
    # rtol 1e-10 (4e-15 s at rtol 1e-12: its own error); 5e-12 s is four times that and
    # an eighth of its error at rtol 1e-8 (4e-11 s)
    assert data["events_only_switch_agreement_s"] <= 5e-12
    assert data["ratio_solve_ivp_events_only"] == pytest.approx(
        data["median_s"]["solve_ivp_dop853_events_only"] / data["median_s"]["event_full"])
    assert data["contact_loss_agreement_s"] <= 2e-12  # two interval ends per wheel
    assert data["summary_switch_difference_s"] == 0.0
    full = simulate(scenario)
    assert data["output_bytes"] == output_bytes(full)
    # per output instant: the time, q, q', q'' (9 each), 3 pairs of per-wheel floats, 2 int8
    assert data["output_bytes"] == scenario.run.sample_count * (8 + 8 * (27 + 6) + 2)
    assert data["ratio_solve_ivp"] == pytest.approx(
        data["median_s"]["solve_ivp_dop853"] / data["median_s"]["event_full"])
    assert "ratio_paper" not in data and "tighter_rtol" not in data


@pytest.mark.skipif(not (RESULTS / "results.json").exists(), reason="no benchmark results")
def test_readme_speed_paragraph_is_the_committed_benchmarks():
    results = json.loads((RESULTS / "results.json").read_text())
    cost = json.loads((RESULTS / "cost_vs_size.json").read_text())
    assert not results["quick"] and cost["level"] == "benchmark"
    text = readme_speed_text(results["paper_example"], cost)
    readme = (ROOT / "README.md").read_text()
    table, *paragraphs = text.split("\n\n")
    assert table in readme, "README speed table: run python benchmarks/run.py --readme"
    prose = " ".join(readme.split())
    for paragraph in paragraphs:
        assert " ".join(paragraph.split()) in prose, paragraph
