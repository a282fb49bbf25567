"""The memory guard (issue 26, item 6): the peak memory estimated before a run, a run
that would not fit the memory available refused unless ``allow_large``.

The estimate is checked against measured peaks here for two sizes (cheap enough for
every run of the suite) and over the calibration's range by
``benchmarks/memory_calibration.py`` (``benchmarks/results/memory_calibration.json``).
"""

import importlib
import json
import subprocess
import sys

import pytest

from galerkin import paper_scenario, simulate
from galerkin.integrators import METHODS
from galerkin.memory import (MEMORY_CONSTANTS, LargeRunError, check_run_memory,
                             estimate_memory, history_bytes, peak_resident_memory)
from galerkin.road_models import build_road
from galerkin.system import CoupledSystem

GiB = 2**30


def system_of(road="galerkin", duration=5.0, **options):
    scenario = paper_scenario().replace(duration=duration)
    return CoupledSystem(scenario, build_road(scenario, road, **options))


def test_the_largest_sine_basis_is_estimated_near_its_measured_peak():
    """N = 5000 at the default duration peaked at 12 GB measured (docs/architecture.md
    section 6, three contact states entered); the guard counts all four reachable states,
    so its estimate lies above that, by at most one state's modal form (17 of the
    69 n^2-matrices) and the stability check's."""
    system = system_of(basis="full", modes=5000)
    estimate = estimate_memory(system, METHODS["event"])
    entered = estimate_memory(system, METHODS["event"], states=3)
    assert 11 * GiB < entered.total < 15 * GiB
    assert entered.total < estimate.total < 1.4 * entered.total
    assert estimate.parts["integrator"] == 8 * 5000**2 * (
        MEMORY_CONSTANTS["modal_first_per_n2"] + 3 * MEMORY_CONSTANTS["modal_state_per_n2"])


def test_summary_runs_count_no_histories_and_no_stability_check_counts_none():
    system = system_of(duration=1.0)
    full = estimate_memory(system, METHODS["event"])
    assert full.parts["history"] == history_bytes(system, None) > 0
    assert estimate_memory(system, METHODS["event"], summary_only=True).parts["history"] == 0
    assert estimate_memory(system, METHODS["event"],
                           check_stability=False).parts["stability"] == 0


def test_a_run_too_large_is_refused_naming_the_size_and_the_opt_in():
    system = system_of(basis="full", modes=2000)
    estimate = estimate_memory(system, METHODS["event"])
    with pytest.raises(LargeRunError) as info:
        check_run_memory(estimate, system.scenario, "modes", 2000, available=estimate.total // 2)
    error = info.value
    assert (error.name, error.value) == ("modes", 2000)
    assert "make modes smaller" in error.allowed and "--allow-large" in error.allowed
    assert error.available == estimate.total // 2
    check_run_memory(estimate, system.scenario, "modes", 2000, available=estimate.total)
    check_run_memory(estimate, system.scenario, "modes", 2000, available=1, allow_large=True)


def test_simulate_refuses_before_any_work_and_runs_with_allow_large(monkeypatch):
    """With the memory available made smaller than the paper's run needs (its process
    alone, the baseline, is about 100 MB), simulate refuses, with the estimate;
    ``allow_large`` runs it."""
    module = importlib.import_module("galerkin.simulate")  # the module, not the function

    monkeypatch.setattr(module, "available_memory", lambda: 10 * 2**20)
    scenario = paper_scenario().replace(duration=0.05)
    with pytest.raises(LargeRunError) as info:
        simulate(scenario)
    assert info.value.name == "modes"  # the road model's size: the largest input part
    record = info.value.estimate.record()
    assert record["estimated_bytes"] == sum(record["parts_bytes"].values()) > 10 * 2**20
    assert info.value.available == 10 * 2**20
    assert simulate(scenario, allow_large=True).tyre_forces.shape[0] == 501


def test_the_command_line_refuses_a_run_whose_histories_do_not_fit():
    """1e8 output samples of the paper's run: 34 GB of histories, beyond the memory of any
    machine the suite runs on; exit 2 naming run.duration and --allow-large."""
    done = subprocess.run([sys.executable, "-m", "halfcar", "simulate", "--quiet",
                           "--set", "duration=1e4"], capture_output=True, text=True, timeout=120)
    assert done.returncode == 2, done.stderr
    assert "run.duration = 10000.0" in done.stderr and "--allow-large" in done.stderr


MEASURE = r"""
import json, sys
from galerkin import paper_scenario, simulate
from galerkin.memory import peak_resident_memory
options = json.loads(sys.argv[1])
result = simulate(paper_scenario().replace(duration=0.6), **options)
print(json.dumps({"peak": peak_resident_memory(),
                  "states": len({tuple(s) for s in result.contact_states})}))
"""


def measured(**options):
    done = subprocess.run([sys.executable, "-c", MEASURE, json.dumps(options)], check=True,
                          capture_output=True, text=True, timeout=300)
    return json.loads(done.stdout.strip().splitlines()[-1])


@pytest.mark.skipif(peak_resident_memory() is None, reason="needs Linux's /proc/self/status")
def test_the_estimate_follows_the_measured_growth_with_the_basis():
    """The complete sine basis at N = 700 against the paper's small default basis, each
    in a fresh process (0.6 s: one contact state entered). What the estimate models is
    the growth, the n^2-matrices the stability check and the event integrator keep
    (the baseline, Python and its libraries, cancels): measured 135 MiB, estimated
    within 1 % of it on the development machine. The count of matrices is a property of
    the algorithms, not of round-off; what another machine changes is allocator slack
    and LAPACK's workspace (its block sizes), a few of the 36 matrices: hence 25 %."""
    small, large = measured(), measured(basis="full", modes=700)
    assert small["states"] == large["states"] == 1
    growth = large["peak"] - small["peak"]
    estimate = (estimate_memory(system_of(basis="full", modes=700, duration=0.6),
                                METHODS["event"], states=1).total
                - estimate_memory(system_of(duration=0.6), METHODS["event"], states=1).total)
    assert 0.75 < estimate / growth < 1.25, (estimate, growth)


def test_a_summary_run_counts_histories_where_the_integrator_forms_them():
    """record="summary": the event integrator records summaries and forms no histories;
    the paper's procedure runs in full and reduces the result, so its histories count."""
    system = system_of(duration=1.0)
    event = estimate_memory(system, METHODS["event"], summary_only=True)
    paper = estimate_memory(system, METHODS["paper"], summary_only=True)
    assert event.parts["history"] == 0
    assert paper.parts["history"] == history_bytes(system, None) > 0


def test_a_sweep_whose_runs_at_once_do_not_fit_is_refused_before_its_first_run(monkeypatch):
    """Each of a sweep's local workers runs one run at a time: the largest run's estimate
    times the workers must fit the memory available. Made to fit one run and not two
    here; a Dask cluster's workers are elsewhere (local=False) and guard each run."""
    from verification.sweep import checks
    from verification.sweep.checks import LargeSweepError, check_sweep
    from halfcar.sweep import sweep_spec_from_text

    spec = sweep_spec_from_text('[set]\nduration = 0.1\n[options]\nbasis = "full"\n'
                                'modes = 300\n[vary]\nspeed = {low = 2.0, high = 5.0, '
                                'count = 4}\n')
    scenario = spec.scenario()
    one = estimate_memory(system_of(basis="full", modes=300, duration=0.1), METHODS["event"],
                          summary_only=True).total
    assert scenario.run.duration == 0.1
    monkeypatch.setattr(checks, "available_memory", lambda: int(1.5 * one))
    check_sweep(spec, workers=1)
    with pytest.raises(LargeSweepError) as info:
        check_sweep(spec, workers=2)
    assert (info.value.name, info.value.value) == ("--workers", 2)
    assert "--allow-large" in info.value.allowed
    check_sweep(spec, workers=2, allow_large=True)
    check_sweep(spec, workers=2, local=False)


def test_a_memory_cgroup_limit_is_the_memory_available(tmp_path):
    """A container's or batch job's limit is what a run must fit, not the machine's free
    memory: version 2 (memory.max less memory.current) and version 1 (limit_in_bytes less
    usage_in_bytes); "max", or a limit of about 2^63, is none."""
    from galerkin.memory import cgroup_headroom

    v2 = tmp_path / "job"
    v2.mkdir()
    (v2 / "memory.max").write_text("4294967296\n")
    (v2 / "memory.current").write_text("1073741824\n")
    assert cgroup_headroom("0::/job\n", root=str(tmp_path)) == 3 * GiB
    (v2 / "memory.max").write_text("max\n")
    assert cgroup_headroom("0::/job\n", root=str(tmp_path)) is None
    v1 = tmp_path / "memory" / "box"
    v1.mkdir(parents=True)
    (v1 / "memory.limit_in_bytes").write_text(str(2 * GiB))
    (v1 / "memory.usage_in_bytes").write_text(str(3 * GiB))  # over: no headroom at all
    assert cgroup_headroom("4:memory:/box\n1:cpu:/\n", root=str(tmp_path)) == 0
    (v1 / "memory.limit_in_bytes").write_text("9223372036854771712")
    assert cgroup_headroom("4:memory:/box\n", root=str(tmp_path)) is None
    assert cgroup_headroom("", root=str(tmp_path)) is None


@pytest.mark.parametrize("envelope_length, degree", [(0.0, 2), (0.25, 3)])
def test_the_estimates_size_the_augmented_matrix_the_integrator_builds(envelope_length,
                                                                       degree):
    """RunSizes.augmented is the size of the matrix the event integrator exponentiates:
    f + 7 on the paper's road, f + 9 with its curved bumps enveloped (a fourth road datum
    per wheel), so the expm estimates grow with it."""
    from galerkin.augmented import augmented_matrix
    from galerkin.cost import RunSizes

    scenario = paper_scenario().replace(**{"profile.envelope_length": envelope_length})
    system = CoupledSystem(scenario, build_road(scenario, "galerkin"))
    sizes = RunSizes.of(system)
    assert scenario.profile.road_degree == degree
    assert sizes.augmented == augmented_matrix(system, (1, 1)).shape[0] \
        == sizes.first_order + 1 + 2 * (degree + 1)


def test_a_stability_analysis_too_large_is_refused_before_any_work(monkeypatch, capsys):
    """halfcar stability and galerkin.stability were not memory-guarded: a dense QR of a
    large system (8 f^2 doubles at f = 2 (4 + N)) could exhaust the machine. With the
    memory available made smaller than the process itself (the 110 MB baseline), the
    analysis is refused naming the road's size and the opt-in; allow_large runs it."""
    from halfcar.cli import main
    from galerkin.stability import stability

    module = importlib.import_module("galerkin.stability.analysis")
    monkeypatch.setattr(module, "available_memory", lambda: 10 * 2**20)
    with pytest.raises(LargeRunError) as info:
        stability(modes=8)
    assert (info.value.name, info.value.value) == ("modes", 8)
    assert info.value.estimate.parts["stability"] > 0
    assert stability(modes=8, allow_large=True).stable
    assert main(["stability", "--road", "galerkin", "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "modes = 5" in err and "--allow-large" in err, err
    assert main(["stability", "--road", "galerkin", "--quiet", "--allow-large"]) == 0


def test_the_dense_method_is_counted_as_dense_at_any_size():
    """stability(method="dense") takes a QR of the whole first-order matrix even where auto
    would take the structured method: the estimate counts that (f = 2 (4 + 400) = 808)."""
    from galerkin.memory import analysis_memory

    system = system_of(basis="full", modes=400)
    dense = analysis_memory(system, "dense").parts["stability"]
    auto = analysis_memory(system).parts["stability"]
    assert dense == int(8 * MEMORY_CONSTANTS["qr_per_f2"] * 808**2) > auto
