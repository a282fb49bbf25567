"""Static verification of the cubic-Hermite FE road (fem_reference).

References, both independent of the FE code:

* Hetenyi's closed form for a simply supported beam on a Winkler foundation
  under a midspan point load (docs/model.md §3), and
* the complete sine series, which is the exact static solution for any load
  (the modal quantities come from ``galerkin_road(..., basis="full")``; the
  series is summed to N = 4000 terms and its tail checked; N = 20000 is out
  of reach because ``galerkin_road`` stores dense N x N matrices, 3.2 GB
  each at N = 20000).

Observed orders are fitted on *self-similar* mesh families (every element
length divided by the same integer k), which the observed-order method
needs: the mesh rule of :func:`fem_reference.mesh.graded_nodes` is not
self-similar at coarse meshes (the half-patch intervals keep one element while
the others shrink), so its error constant changes from mesh to mesh.
"""

import pickle

import numpy as np
import pytest
import scipy.sparse.linalg as spla
from numpy.polynomial import Polynomial

from galerkin.errors import ParameterError
from galerkin.road_models import RoadModel
from galerkin.road_models.sine import galerkin_road
from galerkin.scenario import paper_scenario
from fem_reference.hermite_beam import hermite_space
from fem_reference.mesh import (MAX_ELEMENTS, interval_element_counts, mandatory_nodes,
                                patch_points, road_mesh_nodes, subdivide)
from fem_reference.road_model_fem import FemRoad, beam_matrices, fem_road, fem_road_on_nodes

SCENARIO = paper_scenario()
BEAM = SCENARIO.road_beam
LENGTH = BEAM.length
GRAVITY = SCENARIO.run.gravity
WHEEL_FORCE = (SCENARIO.vehicle.body_mass + SCENARIO.vehicle.axle_mass) * GRAVITY / 2
"""Static tyre force of each wheel, N: (M_b + M_c) g / 2 (Eq. 52)."""
SERIES_MODES = 4000


def observed_order(sizes, errors):
    """Least-squares slope of log(error) against log(h)."""
    return float(np.polyfit(np.log(sizes), np.log(errors), 1)[0])


def static_solution(road, load):
    """Solve ``K a = load`` (sparse)."""
    return spla.spsolve(road.tocsc() if hasattr(road, "tocsc") else road, load)


def paper_static_load(road):
    """Gravity plus the static tyre force F on each wheel, per the RoadModel contract."""
    return GRAVITY * road.gravity_load - WHEEL_FORCE * road.load.sum(axis=0)


def chunked_deflection(road, coordinates, y, chunk=256):
    """``road.deflection`` evaluated in chunks of points (limits memory)."""
    y = np.asarray(y, dtype=float)
    return np.concatenate([road.deflection(coordinates, y[i:i + chunk])
                           for i in range(0, y.size, chunk)])


@pytest.fixture(scope="module")
def series():
    """Exact static deflection of the paper's loads: (road, coefficients)."""
    modal = galerkin_road(SCENARIO, modes=SERIES_MODES, basis="full")
    coefficients = paper_static_load(modal) / np.diag(modal.stiffness)
    return modal, coefficients


def test_series_reference_has_negligible_tail(series):
    """Truncating at N/2 = 2000 changes w by 4.9e-15 m (measured; bound 1e-14 m,
    |w| <= 6.2e-4 m). The terms fall like n^-5, so the tail beyond N is about
    2^4 times smaller still, ~3e-16 m: a millionth of the smallest FE error
    fitted below, and below the round-off floor of the FE (~1e-12 m)."""
    modal, coefficients = series
    y = np.linspace(0.05, LENGTH - 0.05, 297)
    full = chunked_deflection(modal, coefficients, y)
    half = coefficients.copy()
    half[SERIES_MODES // 2:] = 0.0
    assert abs(full).max() == pytest.approx(6.184e-4, rel=1e-3)
    assert abs(chunked_deflection(modal, half, y) - full).max() < 1e-14
    assert full.max() < 0.0  # everything pushes down, the road deflects down


# --- Hetenyi: midspan point load --------------------------------------------------

def hetenyi_midspan(load):
    """Hetenyi's midspan deflection (m, positive downward) under a downward point load (N)."""
    k = BEAM.foundation_stiffness * BEAM.width  # N/m^2, per unit length of beam
    lam = (k / (4.0 * BEAM.young_modulus * BEAM.second_moment)) ** 0.25
    ll = lam * LENGTH
    return load * lam / (2.0 * k) * (np.sinh(ll) - np.sin(ll)) / (np.cosh(ll) + np.cos(ll))


def test_hetenyi_formula_matches_point_load_sine_series():
    """Sanity of the reference itself: equal to 2e-14 (docs/model.md §3)."""
    load, ei, k = 1.0e5, BEAM.young_modulus * BEAM.second_moment, \
        BEAM.foundation_stiffness * BEAM.width
    n = np.arange(1, 200001)
    series_value = np.sum(2 / LENGTH * load * np.sin(n * np.pi / 2) ** 2
                          / (ei * (n * np.pi / LENGTH) ** 4 + k))
    assert series_value == pytest.approx(hetenyi_midspan(load), rel=2e-14)


def midspan_point_load_deflection(nodes, load):
    """FE deflection (m, positive up) at L/2 under a downward point load at a node there."""
    space = hermite_space(nodes)
    _, _, stiffness = beam_matrices(space, BEAM)
    index = space.deflection_index(space.node_index(0.5 * LENGTH))
    force = np.zeros(space.size)
    force[index] = -load  # generalised force of a point load at a node: unit u row
    return static_solution(stiffness, force)[index]


def test_hetenyi_midspan_point_load_converges_at_fourth_order():
    """Uniform meshes of 16, 32, 64, 128 elements, nodal value at L/2.

    Measured relative errors 2.28e-3, 1.44e-4, 9.04e-6, 5.66e-7 (local orders
    3.97, 3.99, 4.00; fit 3.989): the nodal value is O(h^4), not exact, because
    of the foundation term. The band (3.9, 4.1) is ten times wider than the
    scatter of the local orders. The FE value lies below Hetenyi's (the
    discrete beam is stiffer), and the deflection is downward (negative).
    """
    load = 1.0e5
    exact = -hetenyi_midspan(load)
    counts = [16, 32, 64, 128]
    values = np.array([midspan_point_load_deflection(np.linspace(0.0, LENGTH, e + 1), load)
                       for e in counts])
    relative = values / exact - 1.0
    assert np.all(values < 0.0)
    assert np.all(relative < 0.0)  # |w_h| < |w|: stiffer
    assert abs(relative[2]) == pytest.approx(9.04e-6, rel=0.01)
    assert 3.9 < observed_order(LENGTH / np.array(counts), abs(relative)) < 4.1


def test_hetenyi_on_a_graded_road_mesh_with_a_midspan_node():
    """The road mesh rule with an extra node at L/2 (64 elements, patch nodes
    present but unloaded, h_max 0.249 m): relative error 4.77e-6 measured;
    bound 6e-6."""
    load = 1.0e5
    nodes = road_mesh_nodes(SCENARIO, 64, extra_points=[0.5 * LENGTH])
    assert nodes.size == 65
    value = midspan_point_load_deflection(nodes, load)
    assert abs(value / -hetenyi_midspan(load) - 1.0) < 6e-6


# --- the paper's patch loads plus gravity ----------------------------------------

def self_similar_family(base, factors):
    """Nodes of the rule's ``base``-element mesh with every interval count times k."""
    breaks = mandatory_nodes(LENGTH, patch_points(SCENARIO))
    counts = interval_element_counts(breaks, base)
    return [subdivide(breaks, counts * k) for k in factors]


def gauss_points(nodes, order=5):
    """Gauss-Legendre points and weights (m) on every element."""
    x, w = np.polynomial.legendre.leggauss(order)
    h = np.diff(nodes)
    mid = 0.5 * (nodes[1:] + nodes[:-1])
    return ((mid[:, None] + 0.5 * h[:, None] * x).ravel(),
            (0.5 * h[:, None] * w).ravel())


def test_patch_loads_and_gravity_converge_at_fourth_order(series):
    """Self-similar family 32 k elements, k = 1..4 (h_max 0.540 .. 0.135 m).

    Two error measures against the exact series: the max nodal error and the
    L2 error over the beam (5-point Gauss per element). Measured
    nodal: 8.57e-8, 5.37e-9, 1.06e-9, 3.36e-10 m (fit 3.996);
    L2:    1.46e-7, 9.19e-9, 1.82e-9, 5.76e-10 m^1.5 (fit 3.992).
    Nodal values converge at O(h^4) like the L2 error (no nodal exactness:
    the foundation term spoils it), so both are checked. All errors are at
    least 300 times the round-off floor (~1e-12 m, test_fem_roundoff.py).
    """
    modal, coefficients = series
    sizes, nodal, l2 = [], [], []
    for nodes in self_similar_family(32, [1, 2, 3, 4]):
        road = fem_road_on_nodes(SCENARIO, nodes)
        a = static_solution(road.stiffness, paper_static_load(road))
        nodal.append(abs(road.deflection(a, nodes)
                         - chunked_deflection(modal, coefficients, nodes)).max())
        y, weights = gauss_points(nodes)
        error = road.deflection(a, y) - chunked_deflection(modal, coefficients, y)
        l2.append(np.sqrt(np.sum(weights * error**2)))
        sizes.append(np.diff(nodes).max())
    assert nodal[0] == pytest.approx(8.57e-8, rel=0.01)
    assert 3.9 < observed_order(sizes, nodal) < 4.1
    assert 3.9 < observed_order(sizes, l2) < 4.1


def test_fem_road_rule_meshes_reach_the_series(series):
    """``fem_road`` meshes 16, 32, 64, 128 elements: the max error over 1001
    points falls monotonically; measured 2.9e-6, 1.2e-7, 6.8e-9, 4.5e-10 m, i.e.
    1.1e-5 of max|w| = 6.18e-4 m at 64 elements (bound 1.5e-5). The rule's
    family is not self-similar, so no order is fitted here."""
    modal, coefficients = series
    y = np.linspace(0.0, LENGTH, 1001)
    exact = chunked_deflection(modal, coefficients, y)
    errors = []
    for elements in [16, 32, 64, 128]:
        road = fem_road(SCENARIO, elements)
        a = static_solution(road.stiffness, paper_static_load(road))
        errors.append(abs(road.deflection(a, y) - exact).max())
    assert np.all(np.diff(errors) < 0)
    assert errors[2] / abs(exact).max() < 1.5e-5
    # the static tyre readings (nodal values) match the series too: measured
    # relative errors -4.25e-6 (left), -4.58e-6 (right; the 64-element mesh is
    # not mirror-symmetric), bound 1e-5
    road = fem_road(SCENARIO, 64)
    a = static_solution(road.stiffness, paper_static_load(road))
    centres = chunked_deflection(modal, coefficients, list(SCENARIO.wheel_positions))
    assert road.reading @ a == pytest.approx(centres, rel=1e-5, abs=0)


# --- the RoadModel contract: scaling checked on an exactly representable field ---

def test_matrices_and_loads_integrate_a_cubic_exactly():
    """A cubic w(y) = y (L - y) (y + 2), zero at both supports, lies in the FE
    space. Its coordinates (nodal w in m, dw/dy in rad) must reproduce, to
    round-off, w(y) itself, the tyre readings w(y_Dj), the patch means
    (1/b_L) int_patch w, the weight -rho h_B b_B int w, and the energies
    a.M.a = rho h_B b_B int w^2, a.K.a = E I int w''^2 + k_S b_B int w^2."""
    road = fem_road(SCENARIO, 16)
    w = Polynomial.fromroots([0.0, LENGTH, -2.0])
    nodes = road.nodes
    a = road.space.coordinates(w(nodes), w.deriv()(nodes))

    def integral(p, lo, hi):
        q = p.integ()
        return q(hi) - q(lo)

    y = np.linspace(0.0, LENGTH, 97)
    assert road.deflection(a, y) == pytest.approx(w(y), rel=1e-12, abs=1e-12 * abs(w(y)).max())
    assert road.reading @ a == pytest.approx(w(np.array(SCENARIO.wheel_positions)), rel=1e-12)
    half = 0.5 * SCENARIO.vehicle.wheel_width
    patch_means = [integral(w, c - half, c + half) / (2 * half) for c in SCENARIO.wheel_positions]
    assert road.load @ a == pytest.approx(patch_means, rel=1e-12)
    rho_hb = BEAM.mass_per_area * BEAM.width
    assert road.gravity_load @ a == pytest.approx(-rho_hb * integral(w, 0, LENGTH), rel=1e-12)
    w2 = integral(w * w, 0, LENGTH)
    assert a @ (road.mass @ a) == pytest.approx(rho_hb * w2, rel=1e-11)
    assert a @ (road.damping @ a) == pytest.approx(
        BEAM.foundation_damping * BEAM.width * w2, rel=1e-11)
    curvature2 = integral(w.deriv(2) ** 2, 0, LENGTH)
    assert a @ (road.stiffness @ a) == pytest.approx(
        BEAM.young_modulus * BEAM.second_moment * curvature2
        + BEAM.foundation_stiffness * BEAM.width * w2, rel=1e-11)
    for matrix in (road.mass, road.damping, road.stiffness):
        assert abs(matrix - matrix.T).max() <= 1e-14 * abs(matrix).max()


def test_contract_shapes_name_and_description():
    road = fem_road(SCENARIO, 64)
    assert isinstance(road, FemRoad) and isinstance(road, RoadModel)
    n = 2 * 64
    assert road.name == "fem-E64" and road.size == n and road.is_sparse
    assert all(m.format == "csr" and m.shape == (n, n)
               for m in (road.mass, road.damping, road.stiffness))
    assert road.gravity_load.shape == (n,)
    assert road.load.shape == road.reading.shape == (2, n)
    assert road.description["road_model"] == "fem"
    assert (road.description["elements"], road.description["nodes"],
            road.description["dofs"]) == (64, 65, n)
    assert road.description["smallest_element"] == 0.125
    # one newton on a patch is one newton in total: int_patch (sum of u shapes) / b_L = 1
    ones = road.space.coordinates(np.r_[0.0, np.ones(63), 0.0], np.zeros(65))
    assert road.load @ ones == pytest.approx([1.0, 1.0], rel=1e-12)
    # deflection accepts (n,) and (n, k) coordinates
    y = np.array([1.0, 7.0, 14.0])
    assert road.deflection(np.zeros(n), y).shape == (3,)
    assert road.deflection(np.zeros((n, 4)), y).shape == (3, 4)


def test_fem_road_pickles():
    """Needed for multiprocessing; the scikit-fem space is rebuilt from the nodes."""
    road = fem_road(SCENARIO, 16)
    copy = pickle.loads(pickle.dumps(road))
    coordinates = np.linspace(-1.0, 1.0, road.size)
    y = np.linspace(0.0, LENGTH, 7)
    assert np.array_equal(copy.deflection(coordinates, y), road.deflection(coordinates, y))
    assert (copy.stiffness != road.stiffness).nnz == 0


# --- mesh rule and input validation ------------------------------------------------

@pytest.mark.parametrize("elements", [7, 8, 16, 63, 64, 65, 200, 1000])
def test_mesh_rule_has_mandatory_nodes_and_no_slivers(elements):
    nodes = road_mesh_nodes(SCENARIO, elements)
    assert nodes.size == elements + 1
    assert nodes[0] == 0.0 and nodes[-1] == LENGTH and np.all(np.diff(nodes) > 0)
    for point in patch_points(SCENARIO):
        assert np.any(nodes == point)  # exactly, not approximately
    sizes = np.diff(nodes)
    breaks = mandatory_nodes(LENGTH, patch_points(SCENARIO))
    counts = interval_element_counts(breaks, elements)
    # every interval with >= 2 elements has elements >= half the longest
    multi = np.repeat(counts >= 2, counts)
    assert np.all(sizes[multi] >= 0.5 * sizes.max() * (1 - 1e-12))


@pytest.mark.parametrize("elements", [6, 0, -5, 7.0, 64.5, True, "64", None, MAX_ELEMENTS + 1])
def test_bad_element_counts_raise_parameter_error(elements):
    with pytest.raises(ParameterError) as info:
        fem_road(SCENARIO, elements)
    assert info.value.name == "elements"


def test_nodes_without_patch_nodes_are_rejected():
    with pytest.raises(ParameterError):
        fem_road_on_nodes(SCENARIO, np.linspace(0.0, LENGTH, 65))  # 6.475 is no node


def test_deflection_outside_the_beam_is_rejected():
    road = fem_road(SCENARIO, 16)
    with pytest.raises(ParameterError):
        road.deflection(np.zeros(road.size), [-0.1])
