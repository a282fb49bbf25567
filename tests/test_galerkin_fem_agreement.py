"""Direct tests of the agreement between the complete-basis Galerkin road and the FE road.

Not via the study: each test builds its own runs of the paper's example,
shortened to 1.2 s (every contact switch lies in 0.68-1.14 s). Two integrators
are involved: ``event`` (exact propagation) for the Galerkin road and
generalized-alpha (``event-implicit``) at dt = 1e-4 s, which the FE road needs;
the Galerkin road is also run with generalized-alpha (N = 200) so that the FE
road can be compared with the integrator held fixed.

Every tolerance is a measured value times a margin (measured on this
machine, numpy/scipy as installed; see verification/study_cross_model.py for
the full study):

===========================================================  =========  =========
quantity                                                     measured   tolerance
===========================================================  =========  =========
static axle bounce, FE (16 * k elements) vs sine series:
  fitted order over k = 1, 2, 4, 8                           3.95       3.6-4.4
  error at 128 elements                                      3.3e-10 m  1e-9 m
separation off, FEM vs Galerkin N=200, both gen.-alpha:
  vehicle coordinates (relative), E = 128 / 256              9.1e-8 /   3e-7 /
                                                             7.1e-9     3e-8
  verifying values, E = 256                                  109 N      300 N
  road deflection under the wheels, E = 256                  4.8e-8 m   2e-7 m
separation off, FEM E=256 vs Galerkin N=50 exact:
  vehicle coordinates (relative)                             9.0e-6     3e-5
  max dQbar / (gen.-alpha Galerkin vs exact Galerkin)        1.00       0.8-1.25
separation on, contact-loss times:
  FEM E=256 vs Galerkin N=200, both gen.-alpha rho 0.9       2.5e-6 s   1e-5 s
  FEM E=256 rho 0.9 vs Galerkin N=50 exact                   1.5e-4 s   3e-4 s
  FEM E=128 rho 0.9 at dt/4 vs Galerkin N=50 exact (right)   1.2e-5 s   5e-5 s
odd basis: max |w_left - w_right|                            9e-19 m    1e-15 m
FEM: max |w_left - w_right|                                  1.3e-3 m   > 1e-3 m
===========================================================  =========  =========
"""

import numpy as np
import pytest
from galerkin.threads import single_threaded_blas

from fem_reference.mesh import interval_element_counts, mandatory_nodes, patch_points, subdivide
from fem_reference.road_model_fem import fem_road, fem_road_on_nodes
from galerkin import simulate
from galerkin.road_models.sine import galerkin_road
from galerkin.scenario import paper_scenario
from galerkin.static import static_state
from galerkin.system import CoupledSystem

DURATION = 1.2
SCENARIO = paper_scenario().replace(duration=DURATION)
OPTIONS = dict(full_history=False, check_stability=False)

_RUNS = {}


def run(name):
    """The named run of the paper's example (cached for the module)."""
    if name not in _RUNS:
        _RUNS[name] = _simulate(name)
    return _RUNS[name]


def _simulate(name):
    alpha = dict(integrator="event-implicit")
    specs = {
        # separation off (bilateral tyres)
        "galerkin-exact-bonded": dict(road="galerkin", basis="full", modes=50,
                                      separation=False),
        "galerkin-alpha-bonded": dict(road="galerkin", basis="full", modes=200,
                                      spectral_radius=1.0, separation=False, **alpha),
        "fem128-bonded": dict(road="fem", elements=128, spectral_radius=1.0,
                              separation=False, **alpha),
        "fem256-bonded": dict(road="fem", elements=256, spectral_radius=1.0,
                              separation=False, **alpha),
        # separation on
        "galerkin-exact": dict(road="galerkin", basis="full", modes=50),
        "galerkin-alpha": dict(road="galerkin", basis="full", modes=200, spectral_radius=0.9,
                               **alpha),
        "fem256": dict(road="fem", elements=256, spectral_radius=0.9, **alpha),
        "odd": dict(road="galerkin", basis="odd", modes=5),
    }
    if name == "fem128-quarter-step":
        # right-wheel separation only (0.684-0.838 s): 0.9 s suffice
        return simulate(SCENARIO.replace(duration=0.9), road="fem", elements=128,
                        spectral_radius=0.9, substeps=4, **alpha, **OPTIONS)
    return simulate(SCENARIO, **specs[name], **OPTIONS)


def vehicle_difference(a, b, reference):
    """max_i max_t |q_a,i - q_b,i| / max_t |q_ref,i - q_ref,i(0)| over the vehicle coordinates."""
    scale = np.abs(reference.coordinates[:, :4] - reference.coordinates[0, :4]).max(axis=0)
    return float((np.abs(a.coordinates[:, :4] - b.coordinates[:, :4]).max(axis=0) / scale).max())


def losses(result):
    return np.array([result.contact_loss_time["left"], result.contact_loss_time["right"]])


@pytest.fixture(scope="module", autouse=True)
def blas_on_one_thread():
    with single_threaded_blas():
        yield


# ---------------------------------------------------------------- static state
def test_static_state_converges_at_fourth_order():
    """FE static state against the complete sine series (exact for N -> inf;
    N = 1000 and 500 agree to 3e-12 m). Self-similar meshes: the mesh rule's
    16-element interval counts times k."""
    reference = static_state(CoupledSystem(SCENARIO, galerkin_road(SCENARIO, 1000, "full")))
    breaks = mandatory_nodes(SCENARIO.road_beam.length, patch_points(SCENARIO))
    counts = interval_element_counts(breaks, 16)
    sizes, errors = [], []
    for k in (1, 2, 4, 8):
        nodes = subdivide(breaks, counts * k)
        state = static_state(CoupledSystem(SCENARIO, fem_road_on_nodes(SCENARIO, nodes)))
        sizes.append(np.diff(nodes).max())
        errors.append(abs(state.coordinates[2] - reference.coordinates[2]))
        # the road under the wheels carries the same error (the tyre reads it)
        assert np.abs(state.road_deflections - reference.road_deflections).max() \
            == pytest.approx(errors[-1], rel=0.05)
    order = np.polyfit(np.log(sizes), np.log(errors), 1)[0]
    assert 3.6 < order < 4.4
    assert errors[-1] < 1e-9


# ------------------------------------------------------------- separation off
def test_bonded_vehicle_histories_with_the_same_integrator():
    """Only the spatial error is left: it falls like h^4 (E=128 -> 256: /13)."""
    galerkin = run("galerkin-alpha-bonded")
    coarse, fine = run("fem128-bonded"), run("fem256-bonded")
    d_coarse = vehicle_difference(coarse, galerkin, galerkin)
    d_fine = vehicle_difference(fine, galerkin, galerkin)
    assert d_coarse < 3e-7
    assert d_fine < 3e-8
    assert d_coarse / d_fine > 8.0
    assert np.abs(fine.verifying_values - galerkin.verifying_values).max() < 300.0
    assert np.abs(fine.road_deflection - galerkin.road_deflection).max() < 2e-7


def test_bonded_against_exact_propagation_is_limited_by_the_integrator():
    """FE vs exact Galerkin: vehicle 1e-5 relative, but Qbar kN apart - as much
    as the Galerkin road itself integrated by generalized-alpha."""
    exact, galerkin_alpha, fine = (run("galerkin-exact-bonded"), run("galerkin-alpha-bonded"),
                                   run("fem256-bonded"))
    assert vehicle_difference(fine, exact, exact) < 3e-5
    fem_gap = np.abs(fine.verifying_values - exact.verifying_values).max()
    integrator_gap = np.abs(galerkin_alpha.verifying_values - exact.verifying_values).max()
    assert fem_gap > 500.0
    assert 0.8 < fem_gap / integrator_gap < 1.25


# -------------------------------------------------------------- separation on
def test_contact_loss_times_with_the_same_integrator():
    fem, galerkin = run("fem256"), run("galerkin-alpha")
    assert len(fem.switches) == len(galerkin.switches) == 4
    assert np.abs(losses(fem) - losses(galerkin)).max() < 1e-5
    assert abs(fem.first_separation_time - galerkin.first_separation_time) < 1e-5


def test_contact_loss_times_of_the_finest_levels():
    """FE road at dt = 1e-4 s against exact propagation: within 3 dt."""
    fem, exact = run("fem256"), run("galerkin-exact")
    assert len(exact.switches) == 4
    assert np.abs(losses(fem) - losses(exact)).max() < 3e-4
    assert abs(fem.first_separation_time - exact.first_separation_time) < 3e-4


def test_quarter_step_brings_the_fe_road_onto_the_exact_galerkin_road():
    fem, exact = run("fem128-quarter-step"), run("galerkin-exact")
    (start, end), = fem.separation_intervals[1]
    (exact_start, exact_end), = exact.separation_intervals[1]
    assert abs(start - exact_start) < 5e-5
    assert abs((end - start) - (exact_end - exact_start)) < 5e-5


# ------------------------------------------------------------------ odd basis
def test_odd_basis_forces_equal_deflection_under_both_wheels():
    odd, full, fem = run("odd"), run("galerkin-exact"), run("fem256")
    road = galerkin_road(SCENARIO, 20, "odd")
    assert np.abs(road.reading[0] - road.reading[1]).max() < 1e-13
    assert np.abs(odd.road_deflection[:, 0] - odd.road_deflection[:, 1]).max() < 1e-15
    fem_gap = np.abs(fem.road_deflection[:, 0] - fem.road_deflection[:, 1]).max()
    assert fem_gap > 1e-3                                   # 1.3 mm
    # the complete basis follows the FEM under each wheel; the odd basis cannot
    full_error = np.abs(full.road_deflection - fem.road_deflection).max()
    odd_error = np.abs(odd.road_deflection - fem.road_deflection).max()
    assert full_error < 1e-5                                # 3.8e-6 m
    assert odd_error > 100 * full_error                     # 6.9e-4 m


def test_odd_basis_contact_loss_error_exceeds_the_cross_model_difference():
    odd, full = run("odd"), run("galerkin-exact")
    fem = run("fem128-quarter-step")
    (start, end), = fem.separation_intervals[1]
    (full_start, full_end), = full.separation_intervals[1]
    cross_model = abs((end - start) - (full_end - full_start))
    odd_error = abs(losses(odd)[1] - losses(full)[1])       # 3.7e-4 s
    assert odd_error > 10 * cross_model


def test_fem_road_reads_the_patch_centre_node():
    """Sanity of the comparison: both roads read w at the patch centres."""
    road = fem_road(SCENARIO, 32)
    for wheel, y in enumerate(SCENARIO.wheel_positions):
        assert road.deflection(road.reading[wheel], y)[0] == pytest.approx(1.0, abs=1e-12)
