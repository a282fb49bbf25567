"""Closed-form checks: statics against Hetenyi and the sine series, natural
frequencies, and the reductions of Sec. 2.5.

Every reference here is computed from a formula written in this module, not
from the solver: Hetenyi's midspan deflection of a simply supported beam on a
Winkler foundation, the exact static sine series, the analytic beam
frequencies ``omega_n^2 = (k_S + (EI/b_B)(n pi/L)^4) / (rho h_B)``, and the
vehicle-only equations (7), (8), (22), (23) integrated by DOP853.
"""

from __future__ import annotations

import math
import time

import numpy as np
import scipy.sparse.linalg as spla
from scipy.integrate import solve_ivp

from fem_reference.mesh import interval_element_counts, mandatory_nodes, patch_points, subdivide
from fem_reference.road_model_fem import fem_road, fem_road_on_nodes
from galerkin import simulate
from galerkin.road_models.sine import galerkin_road
from galerkin.scenario import paper_scenario

from .study import Check, Figure, StudyResult, Table
from .study_spatial import fem_frequencies


def hetenyi_midspan(beam, force):
    """Midspan deflection (m, down positive) under a midspan point load ``force`` (N).

    Simply supported beam on a Winkler foundation of stiffness
    ``k = k_S b_B`` per unit length (Hetenyi 1946):
    ``w = (P lam / 2k) (sinh lam L - sin lam L) / (cosh lam L + cos lam L)``,
    ``lam = (k / 4 EI)^(1/4)``.
    """
    k = beam.foundation_stiffness * beam.width
    lam = (k / (4.0 * beam.young_modulus * beam.second_moment)) ** 0.25
    x = lam * beam.length
    return force * lam / (2.0 * k) * (math.sinh(x) - math.sin(x)) / (math.cosh(x) + math.cos(x))


def sine_series_midspan(beam, force, terms):
    """The same deflection from the exact sine series, summed to ``terms`` terms."""
    n = np.arange(1, terms + 1)
    kappa = n * np.pi / beam.length
    k = beam.foundation_stiffness * beam.width
    ei = beam.young_modulus * beam.second_moment
    return float(np.sum(2.0 / beam.length * force * np.sin(n * np.pi / 2) ** 2
                        / (ei * kappa**4 + k)))


def analytic_frequencies(beam, count):
    """``omega_n``, rad/s, n = 1..count, of the beam on its foundation."""
    n = np.arange(1, count + 1)
    return np.sqrt((beam.foundation_stiffness + beam.bending_stiffness_per_width
                    * (n * np.pi / beam.length) ** 4) / beam.mass_per_area)


def vehicle_only_reference(scenario):
    """Eqs. (7), (8), (22), (23) - rigid road, no separation - by DOP853.

    Written out from the paper's equations, independently of the solver's
    assembly; integrated piecewise between the road-slope jumps.
    """
    v, g = scenario.vehicle, scenario.run.gravity
    kt, ct, kl, cl = (v.suspension_stiffness, v.suspension_damping, v.tyre_stiffness,
                      v.tyre_damping)
    b, c = v.wheel_half_track, v.suspension_half_spacing
    profile = scenario.profile

    def rhs(t, x, start, poly):
        ub, pb, uc, pc, dub, dpb, duc, dpc = x
        tau = t - start  # the road is evaluated on its piece, never across a jump
        r = poly[:, 0] + poly[:, 1] * tau + 0.5 * poly[:, 2] * tau**2
        dr = poly[:, 1] + poly[:, 2] * tau
        acc_ub = (-2 * ct * dub + 2 * ct * duc - 2 * kt * ub + 2 * kt * uc - v.body_mass * g) \
            / v.body_mass
        acc_pb = (-2 * ct * c * c * (dpb - dpc) - 2 * kt * c * c * (pb - pc)) / v.body_roll_inertia
        acc_uc = (2 * ct * dub - 2 * (ct + cl) * duc + 2 * kt * ub - 2 * (kt + kl) * uc
                  - v.axle_mass * g + kl * (r[0] + r[1]) + cl * (dr[0] + dr[1])) / v.axle_mass
        acc_pc = (2 * ct * c * c * dpb - 2 * (ct * c * c + cl * b * b) * dpc
                  + 2 * kt * c * c * pb - 2 * (kt * c * c + kl * b * b) * pc
                  - kl * b * (r[0] - r[1]) - cl * b * (dr[0] - dr[1])) / v.axle_roll_inertia
        return [dub, dpb, duc, dpc, acc_ub, acc_pb, acc_uc, acc_pc]

    tyre = 0.5 * (v.body_mass + v.axle_mass) * g / kl
    uc0 = -tyre
    ub0 = uc0 - 0.5 * v.body_mass * g / kt
    times = np.arange(scenario.run.sample_count) * scenario.run.time_step
    stops = [0.0] + [t for t in profile.kink_times() if t < times[-1]] + [times[-1]]
    state = np.array([ub0, 0.0, uc0, 0.0, 0.0, 0.0, 0.0, 0.0])
    out = np.zeros((times.size, 4))
    for start, stop in zip(stops[:-1], stops[1:]):
        solution = solve_ivp(rhs, (start, stop), state, method="DOP853", rtol=1e-11,
                             atol=1e-13, dense_output=True,
                             args=(start, profile.polynomial(start)))
        inside = (times >= start) & (times <= stop)
        out[inside] = solution.sol(times[inside])[:4].T
        state = solution.y[:, -1]
    return times, out


def closed_form_study(quick=False):
    """Run the closed-form checks; see the module docstring."""
    started = time.perf_counter()
    scenario = paper_scenario()
    beam = scenario.road_beam
    checks, tables, figures, data = [], [], [], {}

    # 1. statics: Hetenyi vs sine series vs FEM (midspan point load)
    force = 10000.0
    exact = hetenyi_midspan(beam, force)
    terms = 400001
    series = sine_series_midspan(beam, force, terms)
    rows = [["Hetenyi closed form", exact, 0.0], [f"sine series, {terms} terms", series,
                                                   abs(series - exact) / exact]]
    # A self-similar family (every element halved at each level) through the
    # patch nodes and midspan, so the fitted slope measures the order alone.
    breaks = mandatory_nodes(beam.length, np.append(patch_points(scenario), 0.5 * beam.length))
    base = np.array(interval_element_counts(breaks, 16))
    refinements = (1, 2, 4, 8)  # cheap: static solves only
    element_counts = tuple(int(base.sum() * k) for k in refinements)
    fem_errors = []
    for k, elements in zip(refinements, element_counts):
        road = fem_road_on_nodes(scenario, subdivide(breaks, base * k))
        mid = road.deflection(np.eye(road.size), 0.5 * beam.length)[0]
        load = force * mid  # a point load's generalised force is the point value row
        solution = spla.spsolve(road.stiffness.tocsc(), load)
        value = float(mid @ solution)
        fem_errors.append(abs(value - exact) / exact)
        rows.append([f"FEM, {elements} elements", value, fem_errors[-1]])
    tables.append(Table("closed_form_hetenyi",
                        f"Midspan deflection under a {force:g} N midspan point load (m, down)",
                        ["method", "deflection_m", "relative_error"], rows))
    checks.append(Check("sine series vs Hetenyi, relative", abs(series - exact) / exact,
                        0.0, 1e-13, note="both exact; the tail of the series beyond N "
                        "terms is about (2 P L^3 / (EI pi^4)) / (6 N^3), 2e-17 m here"))
    h = float(np.max(np.diff(subdivide(breaks, base)))) / np.array(refinements, dtype=float)
    # the coarsest mesh (16 elements) is pre-asymptotic: fit the finest three
    fem_order = float(np.polyfit(np.log(h[1:]), np.log(fem_errors[1:]), 1)[0])
    checks.append(Check("FEM point-load deflection order (finest three meshes)", fem_order,
                        3.8, 4.2, note="cubic Hermite elements: O(h^4); pairwise orders "
                        "measured 3.79, 3.95, 3.99"))
    data["hetenyi"] = {"exact_m": exact, "series_m": series, "fem_elements": list(element_counts),
                       "fem_relative_errors": fem_errors, "fem_order": fem_order}

    # 2. natural frequencies
    count = 5
    analytic = analytic_frequencies(beam, count)
    modal = galerkin_road(scenario, count, "full")
    galerkin_omega = np.sqrt(np.diag(modal.stiffness) / np.diag(modal.mass))
    rows = []
    for i in range(count):
        rows.append([i + 1, analytic[i], galerkin_omega[i]])
    fem_columns = []
    for elements in (32, 64) if quick else (64, 128):
        omega = fem_frequencies(fem_road(scenario, elements), count)
        fem_columns.append((elements, omega))
        for i in range(count):
            rows[i].append(omega[i])
    tables.append(Table("closed_form_frequencies", "Beam natural frequencies (rad/s)",
                        ["n", "analytic", "galerkin_full"] + [f"fem_{e}" for e, _ in fem_columns],
                        rows))
    checks.append(Check("Galerkin modal frequencies vs analytic, max relative",
                        float(np.max(np.abs(galerkin_omega / analytic - 1))), 0.0, 1e-14,
                        note="the sine modes are the exact modes: equal to round-off"))
    finest = fem_columns[-1][1]
    checks.append(Check(f"FEM ({fem_columns[-1][0]} elements) frequencies vs analytic, "
                        "max relative", float(np.max(np.abs(finest / analytic - 1))), 0.0,
                        1e-6, note="O(h^4): measured 8e-7 at 64 and 5e-8 at 128 elements"))
    data["frequencies"] = {"analytic": analytic.tolist(), "galerkin": galerkin_omega.tolist(),
                           "fem": {str(e): w.tolist() for e, w in fem_columns}}

    # 3. Sec. 2.5 reductions
    short = scenario.replace(duration=1.5)
    times, reference = vehicle_only_reference(short)
    rigid_linear = simulate(short, road="rigid", separation=False)
    scale = np.abs(reference - reference[0]).max(axis=0)
    deviation = np.abs(rigid_linear.coordinates[:, :4] - reference).max(axis=0) / scale
    checks.append(Check("Sec. 2.5c: rigid road, no separation vs Eqs. (7),(8),(22),(23) "
                        "by DOP853, max relative", float(deviation.max()), 0.0, 1e-8,
                        note="DOP853 at rtol 1e-11; measured ~1e-10"))
    stiffness_factors = (1.0, 1e2, 1e4) if quick else (1.0, 1e1, 1e2, 1e3, 1e4, 1e5)
    rigid = simulate(short, road="rigid")
    rows, gaps = [], []
    for factor in stiffness_factors:
        stiff = short.replace(foundation_stiffness=short.road_beam.foundation_stiffness * factor,
                              young_modulus=short.road_beam.young_modulus * factor)
        run = simulate(stiff, modes=5, basis="full")
        gap = float(np.abs(run.coordinates[:, 0] - rigid.coordinates[:, 0]).max())
        gaps.append(gap)
        rows.append([factor, gap, run.contact_loss_time["left"], run.contact_loss_time["right"]])
    rows.append(["rigid (Sec. 2.5b)", 0.0, rigid.contact_loss_time["left"],
                 rigid.contact_loss_time["right"]])
    tables.append(Table("closed_form_stiff_road",
                        "Sec. 2.5b: a stiffer road approaches the rigid road "
                        "(k_S and E scaled by the factor; full basis N = 5)",
                        ["factor", "max_body_bounce_difference_m", "loss_left_s",
                         "loss_right_s"], rows))
    slope = float(np.polyfit(np.log(stiffness_factors[1:]), np.log(gaps[1:]), 1)[0])
    checks.append(Check("stiff road -> rigid road: slope of the gap vs stiffness",
                        slope, -1.15, -0.85,
                        note="road compliance ~ 1/stiffness, so the gap falls as factor^-1"))
    linear = simulate(short, separation=False)
    doubled = simulate(short.replace(left_height=0.2, right_height=0.24), separation=False)
    static = linear.static.coordinates[:4]
    superposition = np.abs((doubled.coordinates[:, :4] - static)
                           - 2.0 * (linear.coordinates[:, :4] - static)).max() \
        / np.abs(linear.coordinates[:, :4] - static).max()
    checks.append(Check("Sec. 2.5a: no separation is linear (doubled bumps double the "
                        "response), relative", float(superposition), 0.0, 1e-9,
                        note="exact propagation: only round-off"))
    data["reductions"] = {"vehicle_only_max_relative": float(deviation.max()),
                          "stiff_road_gaps_m": gaps, "stiff_road_slope": slope,
                          "superposition_relative": float(superposition)}

    def draw(figure):
        axes = figure.subplots(1, 2)
        axes[0].loglog(h, fem_errors, "o-", label="FEM point load vs Hetenyi")
        axes[0].loglog(h, fem_errors[0] * (h / h[0]) ** 4, "k--", label="slope 4")
        axes[0].set_xlabel("largest element length h, m")
        axes[0].set_ylabel("relative error")
        axes[0].legend()
        axes[1].loglog(stiffness_factors[1:], gaps[1:], "o-", label="|u_b - u_b(rigid)|")
        axes[1].loglog(stiffness_factors[1:], gaps[1] * (np.array(stiffness_factors[1:])
                                                       / stiffness_factors[1]) ** -1,
                       "k--", label="slope -1")
        axes[1].set_xlabel("road stiffness factor")
        axes[1].set_ylabel("max body-bounce difference, m")
        axes[1].legend()
        figure.tight_layout()

    figures.append(Figure("closed_form.png", "FEM statics against Hetenyi (left); a stiffer "
                          "road approaches the rigid road (right).", draw, (10.0, 4.0)))
    text = (
        "References computed from formulas in `verification/study_closed_form.py`, "
        "independent of the solver: Hetenyi's midspan deflection of a simply supported "
        "beam on a Winkler foundation; the exact sine series; the analytic frequencies "
        "`omega_n^2 = (k_S + (EI/b_B)(n pi/L)^4)/(rho h_B)`; Eqs. (7), (8), (22), (23) "
        "integrated by DOP853. The sine modes are the exact modes of the beam, so the "
        "Galerkin frequencies equal the analytic ones to round-off; the FE ones converge "
        "at O(h^4) from above. The reductions of Sec. 2.5 hold: without separation the "
        "model is linear, and a stiffening road approaches the rigid-road solution at "
        "the rate of its compliance.")
    return StudyResult("closed_form", "Closed-form checks", text, tables, figures, checks,
                       data, time.perf_counter() - started)
