"""How fine the cubic-Hermite FE road can go before round-off dominates.

Two round-off sources were measured on the paper's beam (double precision):

1. **The element's global monomial basis** (docs/model.md §5): the assembled
   Gram matrix ``int phi_i phi_j dy`` deviates from the textbook consistent
   mass matrix by 2.4e-11 (relative to its largest entry) at 64 uniform
   elements, 2.5e-9 at 256, 1.3e-7 at 1024 and 1.2e-5 at 4096: growth like
   ``E^3`` (fitted 3.07). Centring the scaled coordinate (``s = y/L - 1/2``)
   makes it 7-10 times smaller than on ``[0, 1]``. The bending matrix stays
   exact to < 1e-12.
2. **The conditioning of the fourth-order operator**, which dominates the
   solves: with the textbook matrices assembled exactly the static error
   floor is the same as with scikit-fem's.

Static nodal error of ``fem_road`` meshes (paper's patch loads plus gravity,
max over up to 513 nodes, against the full sine series; max|w| = 6.18e-4 m):

======== =========== ===================================
elements  error (m)   regime
======== =========== ===================================
 128      2.27e-10    discretisation, O(h^4)
 256      1.13e-11    discretisation
 512      3.4e-13     smallest error (5.6e-10 relative)
 768      1.6e-12     round-off
1024      2.0e-12     round-off
2048      8.8e-11     round-off, growing about like E^3
4096      5.0e-10     round-off (8e-7 relative)
======== =========== ===================================

Lowest five frequencies (shift-invert eigsh): relative errors at most 1e-10
at 512 elements, 1.2e-9 at 1024, 3.4e-8 at 2048 and 4.7e-7 at 4096. The
limit depends on the *smallest* element: a self-similar family that keeps
the 0.125 m half-patches as single elements scaled by k (elements of
0.98 mm at 2048 elements) reaches 4e-5 at 2048 elements.

Conclusion: about 500 - 1000 elements is the useful limit on this beam; the
mesh rule caps ``elements`` at 4096 (:data:`fem_reference.mesh.MAX_ELEMENTS`).
"""

import numpy as np
import pytest
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from galerkin.road_models.sine import galerkin_road
from galerkin.scenario import paper_scenario
from fem_reference.hermite_beam import hermite_space
from fem_reference.road_model_fem import fem_road

SCENARIO = paper_scenario()
BEAM = SCENARIO.road_beam
LENGTH = BEAM.length
GRAVITY = SCENARIO.run.gravity
WHEEL_FORCE = (SCENARIO.vehicle.body_mass + SCENARIO.vehicle.axle_mass) * GRAVITY / 2


def paper_static_load(road):
    return GRAVITY * road.gravity_load - WHEEL_FORCE * road.load.sum(axis=0)


def textbook_matrices(nodes):
    """Textbook Hermite beam element matrices, assembled and condensed.

    Returns the Gram matrix (consistent mass per unit rho A) and the bending
    matrix (stiffness per unit E I), in the node-by-node (w, dw/dy) order with
    the two end deflections removed.
    """
    h = np.diff(nodes)[:, None, None]
    unit = np.ones_like(h)
    bending = np.block([[12 * unit, 6 * h, -12 * unit, 6 * h],
                        [6 * h, 4 * h**2, -6 * h, 2 * h**2],
                        [-12 * unit, -6 * h, 12 * unit, -6 * h],
                        [6 * h, 2 * h**2, -6 * h, 4 * h**2]]) / h**3
    gram = np.block([[156 * unit, 22 * h, 54 * unit, -13 * h],
                     [22 * h, 4 * h**2, 13 * h, -3 * h**2],
                     [54 * unit, 13 * h, 156 * unit, -22 * h],
                     [-13 * h, -3 * h**2, -22 * h, 4 * h**2]]) * h / 420
    first = 2 * np.arange(h.shape[0])
    dofs = first[:, None] + np.arange(4)
    rows = np.repeat(dofs, 4, axis=1).ravel()
    cols = np.tile(dofs, (1, 4)).ravel()
    size = 2 * nodes.size
    keep = np.setdiff1d(np.arange(size), [0, size - 2])
    out = []
    for local in (gram, bending):
        matrix = sp.csr_matrix((local.ravel(), (rows, cols)), shape=(size, size))
        out.append(matrix[keep][:, keep].toarray())
    return out


def matrix_deviation(elements):
    """Relative max deviation of (Gram, bending) from the textbook matrices."""
    nodes = np.linspace(0.0, LENGTH, elements + 1)
    space = hermite_space(nodes)
    gram, bending = textbook_matrices(nodes)
    return (abs(space.gram().toarray() - gram).max() / abs(gram).max(),
            abs(space.bending().toarray() - bending).max() / abs(bending).max())


def test_assembled_matrices_equal_textbook_matrices_up_to_growing_round_off():
    """Uniform meshes of 64, 256, 1024 elements: Gram deviations measured
    2.4e-11, 2.5e-9, 1.3e-7; bending < 2e-13. Asserted: Gram < 1e-10 at 64 (bound 4x), growth exponent
    between 2.5 and 3.5 (measured 2.85 from 256 to 1024), bending < 1e-11."""
    deviations = np.array([matrix_deviation(e) for e in (64, 256, 1024)])
    gram, bending = deviations[:, 0], deviations[:, 1]
    assert gram[0] < 1e-10
    assert gram[2] < 1e-6
    assert 2.5 < np.log(gram[2] / gram[1]) / np.log(4.0) < 3.5
    assert np.all(bending < 1e-11)


@pytest.fixture(scope="module")
def static_errors():
    """Max nodal static error (m) of fem_road meshes, keyed by element count."""
    modal = galerkin_road(SCENARIO, modes=4000, basis="full")
    coefficients = paper_static_load(modal) / np.diag(modal.stiffness)
    errors = {}
    for elements in (128, 256, 512, 1024, 2048, 4096):
        road = fem_road(SCENARIO, elements)
        a = spla.spsolve(road.stiffness.tocsc(), paper_static_load(road))
        nodes = road.nodes[::max(1, elements // 512)]
        errors[elements] = abs(road.deflection(a, nodes)
                               - modal.deflection(coefficients, nodes)).max()
    return errors


def test_static_error_falls_until_about_512_elements_then_round_off_grows(static_errors):
    """See the module table. Asserted with margins of 5x or more on the
    measured values: O(h^4) fall from 128 to 256 (ratio 20 measured, > 10
    asserted); the smallest error < 2e-12 m; the error at 2048 more than 10
    times that at 512 (256x measured); bounded by 5e-10 m at 2048 and 5e-9 m
    at 4096 elements."""
    e = static_errors
    assert e[128] / e[256] > 10
    assert min(e.values()) < 2e-12
    assert e[2048] > 10 * e[512]
    assert e[2048] < 5e-10
    assert e[4096] < 5e-9


def test_frequency_round_off_floor():
    """Lowest five frequencies of fem_road meshes: the error no longer falls
    past 512 elements; measured max relative error 1.3e-10 at 512, 4.7e-7 at
    4096. Asserted: < 1e-9 at 512, > 1e-8 and < 5e-6 at 4096."""
    modes = np.arange(1, 6)
    exact = np.sqrt((BEAM.foundation_stiffness
                     + BEAM.bending_stiffness_per_width * (modes * np.pi / LENGTH) ** 4)
                    / BEAM.mass_per_area)

    def worst_error(elements):
        road = fem_road(SCENARIO, elements)
        values = spla.eigsh(road.stiffness.tocsc(), k=5, M=road.mass.tocsc(), sigma=0.0,
                            return_eigenvectors=False)
        return abs(np.sqrt(np.sort(values)) / exact - 1.0).max()

    assert worst_error(512) < 1e-9
    assert 1e-8 < worst_error(4096) < 5e-6
