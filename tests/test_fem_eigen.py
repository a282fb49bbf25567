"""Natural frequencies of the cubic-Hermite FE road against the exact PDE values.

Exact: ``omega_n^2 = (k_S + (E I / b_B) (n pi / L)^4) / (rho h_B)`` for the
simply supported beam on a Kelvin foundation (docs/model.md §3;
:func:`verification.references.beam_frequencies`). The FE rows are
per unit length (``K = E I B + k_S b_B G``, ``M = rho h_B b_B G``); the ratio
is the same.

The generalised problem ``K v = omega^2 M v`` is solved with
``scipy.sparse.linalg.eigsh`` in shift-invert mode about 0, from a fixed start
vector (:func:`verification.references.fem_frequencies`). Dense
``scipy.linalg.eigh`` is *not* used for the fits: its relative error on the
lowest frequencies grows with the spectral spread of the pencil, measured
1e-11 at 16 elements but 1e-6 at 128 and 1e-5 at 256 on this beam, while
shift-invert stays at ~1e-10 up to 256 elements.
"""

import numpy as np
import pytest
import scipy.linalg as sla

from galerkin.scenario import paper_scenario
from fem_reference.mesh import interval_element_counts, mandatory_nodes, patch_points, subdivide
from fem_reference.road_model_fem import fem_road, fem_road_on_nodes
from verification.references import beam_frequencies, fem_frequencies

SCENARIO = paper_scenario()
BEAM = SCENARIO.road_beam
LENGTH = BEAM.length
MODES = np.arange(1, 6)
EXACT = beam_frequencies(BEAM, MODES)
"""omega_n, rad/s, n = 1..5: the reference of every test here."""


def relative_errors(road):
    """``omega_FE / omega - 1`` of the five lowest modes of ``road``."""
    return fem_frequencies(road, MODES.size) / EXACT - 1.0


def observed_order(sizes, errors):
    """Least-squares slope of log(error) against log(h)."""
    return float(np.polyfit(np.log(sizes), np.log(errors), 1)[0])


def self_similar_family(base, factors):
    """Nodes of the rule's ``base``-element mesh with every interval count times k."""
    breaks = mandatory_nodes(LENGTH, patch_points(SCENARIO))
    counts = interval_element_counts(breaks, base)
    return [subdivide(breaks, counts * k) for k in factors]


def test_beam_frequencies_of_the_paper_beam():
    """The reference values themselves (rad/s): all five lie within 20 % of
    sqrt(k_S / (rho h_B)) = 196.0 rad/s - the foundation dominates."""
    assert EXACT == pytest.approx(
        [196.0246, 197.0038, 201.1916, 212.0559, 233.3118], rel=1e-6)


@pytest.fixture(scope="module")
def family_errors():
    """Relative frequency errors on the self-similar family 16 k, k = 2, 3, 4, 6."""
    sizes, errors = [], []
    for nodes in self_similar_family(16, [2, 3, 4, 6]):
        road = fem_road_on_nodes(SCENARIO, nodes)
        errors.append(relative_errors(road))
        sizes.append(np.diff(nodes).max())
    return np.array(sizes), np.array(errors)


@pytest.mark.parametrize("mode", [2, 3, 4, 5])
def test_frequencies_converge_at_fourth_order(family_errors, mode):
    """Meshes of 32, 48, 64, 96 elements (h_max 0.648 .. 0.216 m).

    Measured relative errors of omega_n, e.g. n = 2: 3.91e-8 .. 4.87e-10,
    n = 5: 3.53e-5 .. 4.43e-7; local orders 3.98 - 4.00 for every n, fitted
    orders n = 2: 3.99, n = 3: 3.99, n = 4: 4.00, n = 5: 3.99. Band (3.9, 4.1).
    The FE frequencies lie above the exact ones (Rayleigh-Ritz upper bounds).
    """
    sizes, errors = family_errors
    error = errors[:, mode - 1]
    assert np.all(error > 0.0)
    assert 3.9 < observed_order(sizes, error) < 4.1


def test_first_frequency_is_at_round_off_already(family_errors):
    """Mode 1 is 99.93 % foundation: its bending share (E I/b_B)(pi/L)^4 is
    6.7e-4 of k_S, and the FE error acts only on that share (the foundation
    and mass terms share the Gram matrix G, so the foundation adds exactly
    k_S / (rho h_B) to every FE eigenvalue). Its error, 1.9e-9 at 16 elements,
    is at the eigensolver floor (~1e-10) from 32 elements on: measured
    1.2e-10, 1.4e-11, -1.1e-12, 3.6e-11 on the family. Bound 3e-10."""
    _, errors = family_errors
    assert np.all(abs(errors[:, 0]) < 3e-10)
    road = fem_road(SCENARIO, 16)
    assert relative_errors(road)[0] == pytest.approx(1.89e-9, rel=0.02)


def test_fem_road_rule_meshes():
    """``fem_road`` with 64 elements (h_max 0.249 m): measured relative errors
    2.8e-12, 8.0e-10, 1.77e-8, 1.72e-7, 8.11e-7 for n = 1..5. Bounds 1e-10
    (round-off, n = 1) and 1.2 x the measured values for n = 2..5; and each
    frequency error falls from 32 to 64 elements (n = 2..5)."""
    errors64 = relative_errors(fem_road(SCENARIO, 64))
    errors32 = relative_errors(fem_road(SCENARIO, 32))
    assert abs(errors64[0]) < 1e-10
    assert np.all(errors64[1:] > 0.0)
    assert np.all(errors64[1:] < 1.2 * np.array([8.0e-10, 1.77e-8, 1.72e-7, 8.11e-7]))
    assert np.all(errors64[1:] < errors32[1:] / 10)


def test_dense_and_sparse_eigensolvers_agree_on_a_small_mesh():
    """16 elements: dense eigh and shift-invert eigsh agree to 1e-10 relative
    (measured 2e-11)."""
    road = fem_road(SCENARIO, 16)
    dense = np.sqrt(sla.eigh(road.stiffness.toarray(), road.mass.toarray(),
                             eigvals_only=True, subset_by_index=[0, 4]))
    assert dense == pytest.approx(fem_frequencies(road, MODES.size), rel=1e-10)


def test_damping_is_proportional_to_mass():
    """C = (c_S / (rho h_B)) M exactly (same Gram matrix), so every FE mode has
    the modal damping ratio c_S / (2 rho h_B omega) - 6.1e-2 at omega_1, and
    tiny for the spurious high modes (see the report)."""
    road = fem_road(SCENARIO, 64)
    ratio = BEAM.foundation_damping / BEAM.mass_per_area
    difference = road.damping - ratio * road.mass
    assert abs(difference).max() <= 1e-15 * abs(road.damping).max()
    omega_1 = fem_frequencies(road, MODES.size)[0]
    zeta_1 = BEAM.foundation_damping / (2 * BEAM.mass_per_area * omega_1)
    assert zeta_1 == pytest.approx(0.0612, rel=1e-3)
