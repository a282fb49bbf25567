"""Stability of the coupled system: where the centre-vs-patch mismatch makes it unstable.

The paper reads the tyre deflection at the patch centre and spreads the tyre
force over the patch (MODEL_NOTES 2.6-2.7). This study computes the
eigenvalues of the coupled first-order system (:mod:`galerkin.stability`) for
every contact state, for the sine bases against N and for the FE road against
its element count, with the paper's centre reading and with the
energy-consistent patch-mean reading; explains the instabilities by the
damping the tyre damper gives each road mode (closed form for the sine modes,
numerical for the FE modes), checks the discrete work-energy identity, and
shows the effect of the reading on the paper's example and on the
Galerkin-FEM agreement.
"""

from __future__ import annotations

import time

import numpy as np

from fem_reference.road_model_fem import fem_road
from galerkin import simulate
from galerkin.road_models.sine import galerkin_road
from galerkin.road_profile import WHEELS
from galerkin.scenario import paper_scenario
from fem_reference.road_model_fem import DEFAULT_ELEMENTS
from galerkin.simulate import UnstableDiscretisationError
from galerkin.energy import energy_balance
from galerkin.stability import (GROWTH_TOLERANCE, analyse_stability, eigenvalues,
                                modal_tyre_damping, road_modes, sine_tyre_damping)
from galerkin.static import static_state
from galerkin.system import CoupledSystem

from .study import Check, Figure, StudyResult, Table

READINGS = ("centre", "patch-mean")


def _mesh_facts(road, scenario):
    """Element layout at the left patch: elements per half-patch, their length and
    the length of the outer neighbour element."""
    nodes = road.nodes
    centre = scenario.wheel_positions[0]
    half = 0.5 * scenario.vehicle.wheel_width
    inside = np.flatnonzero((nodes >= centre - 1e-9) & (nodes <= centre + half + 1e-9))
    per_half = int(inside.size - 1)
    patch_element = float(nodes[inside[1]] - nodes[inside[0]])
    edge = inside[-1]
    neighbour = float(nodes[edge + 1] - nodes[edge])
    return per_half, patch_element, neighbour


def _report(system):
    return analyse_stability(system, shapes=False)


def stability_study(quick=False):
    """Run the stability study; see the module docstring."""
    started = time.perf_counter()
    scenario = paper_scenario()
    beam, vehicle = scenario.road_beam, scenario.vehicle
    alpha = beam.foundation_damping / beam.mass_per_area
    checks, tables, figures, data = [], [], [], {}

    # -- 1. sine bases against N ------------------------------------------
    levels = (5, 10, 20, 40, 100, 200) if quick else (5, 10, 20, 40, 100, 200, 400, 1000)
    sine_rows, sine_max = [], {r: [] for r in READINGS}
    for basis in ("odd", "full"):
        for n in levels:
            road = galerkin_road(scenario, n, basis)
            row = [basis, n]
            for reading in READINGS:
                report = _report(CoupledSystem(scenario, road, tyre_reading=reading))
                row += [report.state((1, 1)).max_real_part, report.max_real_part]
                sine_max[reading].append(report.max_real_part)
            sine_rows.append(row)
    tables.append(Table(
        "stability_sine_bases", "Largest real part of the eigenvalues against N, sine "
        "bases (1/s; 'all states': the largest over the four contact states, rigid-body "
        "zeros excluded)",
        ["basis", "N", "centre_state_11", "centre_all_states", "patch_mean_state_11",
         "patch_mean_all_states"], sine_rows,
        note="The largest real part is the body-roll mode of the vehicle (about 16 rad/s) "
             "at every N: no road mode comes near the imaginary axis."))
    data["sine_bases"] = {"levels": list(levels), "rows": sine_rows}

    # mechanism, sine modes: closed form against the eigenvalues (complete basis N = 200)
    full200 = galerkin_road(scenario, 200, "full")
    system200 = CoupledSystem(scenario, full200)
    analytic = sine_tyre_damping(scenario, full200.wave_numbers, (1, 1))
    numeric = modal_tyre_damping(system200, (1, 1))
    values, _, _ = eigenvalues(system200, (1, 1))
    upper = values[values.imag > 0]
    high = full200.wave_numbers > 120
    nearest = np.abs(upper[None, :] - numeric.predicted[high, None]).argmin(axis=1)
    first_order_error = float(np.abs(upper[nearest].real
                                     - analytic["predicted_real_part"][high]).max())
    formula_gap = float(np.abs(numeric.tyre_rate - analytic["tyre_rate"]).max())
    data["sine_mechanism"] = {
        "least_tyre_rate_1_s": float(analytic["tyre_rate"].min()),
        "least_at_wave_number": int(full200.wave_numbers[np.argmin(analytic["tyre_rate"])]),
        "lower_bound_1_s": analytic["lower_bound"], "foundation_rate_1_s": alpha,
        "first_order_error_n_above_120_1_s": first_order_error}

    # -- 2. FE meshes against the element count -----------------------------
    counts = ((16, 24, 32, 40, 48, 56, 64, 72, 80, 96, 112, 128, 160, 192, 256) if quick
              else tuple(range(8, 257, 4)) + (320, 384, 512))
    fe_rows, fe_data = [], []
    mechanism_rows = []
    for elements in counts:
        road = fem_road(scenario, elements)
        modes = road_modes(road)
        reports = {r: _report(CoupledSystem(scenario, road, tyre_reading=r)) for r in READINGS}
        centre = reports["centre"]
        worst = centre.worst
        per_half, patch_element, neighbour = _mesh_facts(road, scenario)
        modal = modal_tyre_damping(CoupledSystem(scenario, road), (1, 1), modes)
        k = int(np.argmin(modal.tyre_rate))
        fe_rows.append([elements, road.description["smallest_element"],
                        road.description["largest_element"], per_half,
                        round(neighbour / patch_element, 4), worst.max_real_part,
                        "".join(map(str, worst.state)), worst.frequency, centre.stable,
                        reports["patch-mean"].max_real_part, reports["patch-mean"].stable])
        fe_data.append({"elements": elements, "centre_max_real_part": worst.max_real_part,
                        "centre_state": list(worst.state), "frequency": worst.frequency,
                        "patch_mean_max_real_part": reports["patch-mean"].max_real_part,
                        "least_tyre_rate": float(modal.tyre_rate[k]),
                        "least_tyre_rate_omega": float(modal.omega[k]),
                        "predicted_max_real_part": float(modal.predicted_real_part.max()),
                        "state_11": centre.state((1, 1)).max_real_part,
                        "per_half_patch": per_half, "ratio": neighbour / patch_element})
        if not centre.stable or elements in (32, 96, 128, 256):
            mechanism_rows.append([
                elements, per_half, round(neighbour / patch_element, 4), float(modal.omega[k]),
                float(modal.centre[0, k] * modal.patch_mean[0, k]
                      + modal.centre[1, k] * modal.patch_mean[1, k]),
                float(modal.tyre_rate[k]), alpha,
                float(modal.predicted_real_part.max()), centre.state((1, 1)).max_real_part])
    tables.append(Table(
        "stability_fem_meshes", "Largest real part against the element count, FE road "
        "(mesh rule of fem_reference/mesh.py; all four contact states)",
        ["elements", "smallest_element_m", "largest_element_m", "elements_per_half_patch",
         "neighbour_to_patch_element", "centre_max_real_part_1_s", "centre_worst_state",
         "centre_worst_frequency_rad_s", "centre_stable", "patch_mean_max_real_part_1_s",
         "patch_mean_stable"], fe_rows,
        note="neighbour_to_patch_element: length of the element just outside the patch "
             "edge over the length of the patch elements. With the patch-mean reading the "
             "largest real part is the vehicle's roll mode on every mesh."))
    tables.append(Table(
        "stability_mechanism", "The mechanism: the road mode the tyre damper damps least "
        "(first order, state (1, 1)), against the foundation",
        ["elements", "elements_per_half_patch", "neighbour_to_patch_element",
         "mode_omega_rad_s", "sum_j chi_j pi_j (per kg)", "tyre_rate_eps_1_s",
         "foundation_rate_alpha_1_s", "first_order_max_real_part_road_modes_1_s",
         "eigenvalue_max_real_part_1_s"], mechanism_rows,
        note="eps = c_L sum_j chi_j pi_j (centre value times patch mean of the mode "
             "normalised to unit modal mass); the mode grows when eps < -alpha, i.e. the "
             "first-order real part -(alpha + eps)/2 is positive."))
    data["fem_meshes"] = fe_data
    unstable = [row["elements"] for row in fe_data if row["centre_max_real_part"] > GROWTH_TOLERANCE]
    passive_max = max([row["patch_mean_max_real_part"] for row in fe_data]
                      + sine_max["patch-mean"])
    prediction_gap = max((abs(row["predicted_max_real_part"] - row["state_11"])
                          for row in fe_data if row["state_11"] > GROWTH_TOLERANCE), default=0.0)

    # structured method against dense (independent of the secular equation)
    check_road = fem_road(scenario, 64)
    gaps = []
    for reading in READINGS:
        system = CoupledSystem(scenario, check_road, tyre_reading=reading)
        for state in ((1, 1), (1, 0)):
            fast, _, _ = eigenvalues(system, state, "structured")
            slow, _, _ = eigenvalues(system, state, "dense")
            gaps.append(float((np.abs(slow[:, None] - fast[None, :]).min(axis=1)
                               / np.maximum(np.abs(slow), 1.0)).max()))

    # -- 3. the mechanism in pictures: the trapped patch modes ------------
    shape_meshes = (64, 128)
    shapes = {}
    for elements in shape_meshes:
        road = fem_road(scenario, elements)
        modes = road_modes(road)
        modal = modal_tyre_damping(CoupledSystem(scenario, road), (1, 1), modes)
        k = int(np.argmin(modal.tyre_rate))
        centre = scenario.wheel_positions[0]
        y = np.linspace(centre - 0.5, centre + 0.5, 801)
        w = road.deflection(modes.vectors[:, k], y)
        scale = np.abs(w).max()
        shapes[elements] = {"y": y - centre, "w": w / scale,
                            "nodes": road.nodes[np.abs(road.nodes - centre) <= 0.5] - centre,
                            "omega": float(modal.omega[k]), "eps": float(modal.tyre_rate[k])}
    sine_eps = analytic["tyre_rate"]
    fe_eps = {e: modal_tyre_damping(CoupledSystem(scenario, fem_road(scenario, e)), (1, 1))
              for e in (64, 128)}

    def draw_growth(figure):
        axes = figure.subplots(1, 2)
        for reading, marker in zip(READINGS, ("o-", "s--")):
            for basis in ("odd", "full"):
                rows = [r for r in sine_rows if r[0] == basis]
                column = 3 if reading == "centre" else 5
                axes[0].semilogx([r[1] for r in rows], [r[column] for r in rows], marker,
                                 label=f"{basis} basis, {reading}")
        axes[0].axhline(0.0, color="k", lw=0.8)
        axes[0].set_xlabel("N (sine functions)")
        axes[0].set_ylabel("largest real part, 1/s")
        axes[0].set_title("sine bases")
        axes[0].legend(fontsize=7)
        el = [r["elements"] for r in fe_data]
        axes[1].plot(el, [r["centre_max_real_part"] for r in fe_data], "o-", ms=3,
                     label="centre reading (paper)")
        axes[1].plot(el, [r["patch_mean_max_real_part"] for r in fe_data], "s--", ms=3,
                     label="patch-mean reading")
        axes[1].axhline(0.0, color="k", lw=0.8)
        axes[1].set_xscale("log")
        ticks = [t for t in (8, 16, 32, 64, 128, 256, 512) if el[0] <= t <= el[-1]]
        axes[1].set_xticks(ticks, [str(t) for t in ticks])
        axes[1].minorticks_off()
        axes[1].set_xlabel("elements")
        axes[1].set_title("FE road (mesh rule)")
        axes[1].legend(fontsize=7)
        figure.tight_layout()

    def draw_mechanism(figure):
        axes = figure.subplots(1, 3)
        axes[0].plot(numeric.omega, sine_eps, ".", ms=3, label="sine, N = 200 (closed form)")
        for e, marker in zip((64, 128), ("x", "+")):
            axes[0].plot(fe_eps[e].omega, fe_eps[e].tyre_rate, marker, ms=4,
                         label=f"FE, {e} elements")
        axes[0].axhline(-alpha, color="r", lw=1.0, label="-alpha (foundation)")
        axes[0].set_xscale("log")
        axes[0].set_xlabel("road mode frequency, rad/s")
        axes[0].set_ylabel("tyre damping eps_k, 1/s")
        axes[0].legend(fontsize=6)
        for ax, e in zip(axes[1:], shape_meshes):
            s = shapes[e]
            ax.axvspan(-0.5 * vehicle.wheel_width, 0.5 * vehicle.wheel_width, color="0.9")
            ax.plot(s["y"], s["w"], "b-")
            ax.plot(s["nodes"], np.interp(s["nodes"], s["y"], s["w"]), "ko", ms=3)
            ax.axhline(0.0, color="k", lw=0.5)
            ax.set_title(f"FE {e}: omega {s['omega']:.3g} rad/s, eps {s['eps']:.3g} 1/s",
                         fontsize=8)
            ax.set_xlabel("y - y_D1, m (patch shaded, nodes dots)")
        figure.tight_layout()

    figures.append(Figure("stability_growth.png", "Largest real part of the coupled "
                          "system's eigenvalues against N (sine bases, left) and the element "
                          "count (FE road, right), for the paper's centre reading and the "
                          "patch-mean reading.", draw_growth, (10.0, 4.0)))
    figures.append(Figure("stability_mechanism.png", "Left: the damping eps_k the tyre "
                          "damper gives each road mode (first order, both wheels on the "
                          "road); modes below the red line grow. Middle and right: the road "
                          "mode with the most negative eps on the 64- (unstable) and "
                          "128-element (stable) meshes, near the left patch: trapped in the "
                          "short patch elements, centre node against the rest of the patch.",
                          draw_mechanism, (12.0, 3.8)))

    # -- 4. the guard -----------------------------------------------------
    try:
        simulate(scenario.replace(duration=0.01), road="fem", elements=64)
        refused, refusal = 0.0, "not refused"
    except UnstableDiscretisationError as error:
        refused, refusal = 1.0, str(error)
    data["guard_message_fem_64"] = refusal

    # -- 5. the work-energy identity ------------------------------------------
    window = scenario.replace(duration=1.5)
    energy_rows, energy = [], {}
    for label, options in (("odd N = 5", {}), ("full N = 20", {"basis": "full", "modes": 20})):
        for reading in READINGS:
            balance = energy_balance(simulate(window, tyre_reading=reading, full_history=True,
                                              **options))
            energy[(label, reading)] = balance
            energy_rows.append([label, reading, balance["scale"],
                                float(balance["suspension_dissipation"][-1]),
                                float(balance["foundation_dissipation"][-1]),
                                float(balance["tyre_work"][-1]), float(balance["road_work"][-1]),
                                float(np.abs(balance["residual_without_mismatch"]).max()),
                                float(np.abs(balance["patch_mismatch"]).max()),
                                float(np.abs(balance["residual"]).max())])
    tables.append(Table(
        "stability_energy", "Work-energy identity on the paper's example to 1.5 s "
        "(exact propagation, exact integrals), J",
        ["road", "reading", "energy_scale", "suspension_dissipation", "foundation_dissipation",
         "tyre_work", "road_work", "max_residual_of_identity", "max_patch_mismatch_work",
         "max_residual_with_mismatch_term"], energy_rows,
        note="Identity: E(t) - E(0) = -W_suspension - W_foundation - W_tyre + W_road. It "
             "holds to round-off with the patch-mean reading; with the centre reading it "
             "misses by the patch-mismatch work int F_L (centre - patch mean) . a' dt."))
    pm_residual = max(np.abs(energy[(lab, "patch-mean")]["residual_without_mismatch"]).max()
                      / energy[(lab, "patch-mean")]["scale"] for lab in ("odd N = 5", "full N = 20"))
    centre_leak = max(np.abs(energy[(lab, "centre")]["patch_mismatch"]).max()
                      for lab in ("odd N = 5", "full N = 20"))

    # -- 6. effect on the paper's example --------------------------------------
    run_scenario = scenario.replace(duration=1.5) if quick else scenario
    galerkin_modes = 40 if quick else 100
    models = [("Galerkin odd N = 5 (paper)", {}),
              (f"Galerkin full N = {galerkin_modes}",
               {"basis": "full", "modes": galerkin_modes}),
              (f"FE {DEFAULT_ELEMENTS} elements", {"road": "fem", "elements": DEFAULT_ELEMENTS})]
    if not quick:
        models.append(("FE 256 elements", {"road": "fem", "elements": 256}))
    models.append(("FE 64 elements", {"road": "fem", "elements": 64}))
    runs, effect_rows = {}, []
    for label, options in models:
        for reading in READINGS:
            try:
                run = simulate(run_scenario, tyre_reading=reading, **options)
            except UnstableDiscretisationError as error:
                effect_rows.append([label, reading, None, None, None, None, None, None,
                                    f"refused: +{error.growth_rate:.4g} 1/s in state "
                                    f"{error.state}"])
                continue
            runs[(label, reading)] = run
            forces = run.tyre_forces
            intervals = "; ".join(
                f"{w}: " + ", ".join(f"[{a:.5f}, {b:.5f}]" for a, b in run.separation_intervals[j])
                for j, w in enumerate(WHEELS))
            effect_rows.append([label, reading, run.contact_loss_time["left"],
                                run.contact_loss_time["right"], len(run.switches),
                                float(forces[:, 0].max()), float(forces[:, 1].max()),
                                float(run.static.coordinates[2]), intervals])
    tables.append(Table(
        "stability_effect", "The paper's example with both readings"
        + (" (to 1.5 s: every separation has ended by 1.14 s)" if quick else ""),
        ["model", "reading", "loss_left_s", "loss_right_s", "switches", "peak_tyre_force_left_N",
         "peak_tyre_force_right_N", "static_axle_bounce_m", "separation_intervals_s"],
        effect_rows))
    reference_label = f"Galerkin full N = {galerkin_modes}"
    agreement_rows, agreement = [], {}
    static_force = 0.5 * (vehicle.body_mass + vehicle.axle_mass) * scenario.run.gravity
    for label, _ in models:
        if not label.startswith("FE"):
            continue
        for reading in READINGS:
            if (label, reading) not in runs:
                continue
            fe, ref = runs[(label, reading)], runs[(reference_label, reading)]
            loss = max(abs(fe.contact_loss_time[w] - ref.contact_loss_time[w]) for w in WHEELS)
            force = float(np.abs(fe.tyre_forces - ref.tyre_forces).max())
            agreement[(label, reading)] = {"loss": loss, "force": force,
                                           "switches": len(fe.switches)}
            agreement_rows.append([label, reading, loss, force, force / static_force,
                                   len(fe.switches), len(ref.switches)])
    tables.append(Table(
        "stability_agreement", f"Galerkin-FEM agreement under each reading (reference: "
        f"{reference_label})",
        ["fe_model", "reading", "max_contact_loss_time_difference_s",
         "max_tyre_force_difference_N", "relative_to_static_tyre_force", "fe_switches",
         "galerkin_switches"], agreement_rows,
        note="The FE road's extra switches are spurious brief separations at the first "
             "lift-off, driven by its high modes through the tyre damper (MODEL_NOTES 4); "
             "the patch-mean reading removes most of them."))
    static_shift = float(np.abs(
        static_state(CoupledSystem(scenario, galerkin_road(scenario, 40, "full"))).coordinates[:4]
        - static_state(CoupledSystem(scenario, galerkin_road(scenario, 40, "full"),
                                     tyre_reading="patch-mean")).coordinates[:4]).max())
    paper_model_change = max(
        abs(runs[("Galerkin odd N = 5 (paper)", "centre")].contact_loss_time[w]
            - runs[("Galerkin odd N = 5 (paper)", "patch-mean")].contact_loss_time[w])
        for w in WHEELS)
    data["effect"] = {f"{k[0]} | {k[1]}": {"contact_loss_time_s": r.contact_loss_time,
                                            "switches": len(r.switches),
                                            "separation_intervals_s":
                                                r.summary()["separation_intervals_s"]}
                      for k, r in runs.items()}
    data["agreement"] = {f"{k[0]} | {k[1]}": v for k, v in agreement.items()}

    # -- checks ---------------------------------------------------------------
    sine_centre_max = max(sine_max["centre"])
    checks += [
        Check("sine bases, centre reading: largest real part over N and states",
              sine_centre_max, -np.inf, -1.0, "1/s",
              f"N = {levels[0]}..{levels[-1]}, odd and full; measured -1.3619 (the body-roll "
              "mode): stable, as MODEL_NOTES 2.7 states"),
        Check("sine modes: foundation rate + least possible tyre damping (all n)",
              alpha + analytic["lower_bound"], 0.0, np.inf, "1/s",
              "closed form 24 - 6.39 = 17.6 > 0: no sine mode of any N can be destabilised "
              "(first order)"),
        Check("sine modes: tyre damping, closed form vs numerical", formula_gap, 0.0, 1e-10,
              "1/s", "the same quantity two ways: round-off"),
        Check("sine modes n > 120: first-order real part vs eigenvalues", first_order_error,
              0.0, 1e-3, "1/s", "measured 1.3e-4: the neglected terms fall as the modes "
              "spread apart"),
        Check("FE meshes unstable with the centre reading (count)", float(len(unstable)), 1.0,
              np.inf, "", "meshes: " + ", ".join(map(str, unstable))),
        Check("every patch-mean discretisation: largest real part", passive_max, -np.inf,
              GROWTH_TOLERANCE, "1/s", "passive by construction (symmetric after row "
              "scaling); every sine basis and FE mesh above; tolerance 1e-6 1/s"),
        Check("unstable FE meshes: first-order growth rate vs eigenvalue", prediction_gap,
              0.0, 0.05, "1/s", "the per-mode tyre damping explains the growth rate "
              "(measured within 2e-3 1/s)"),
        Check("structured eigen-solver vs dense QR (FE 64, relative)", max(gaps), 0.0, 1e-8,
              "", "both exact; measured 2e-11"),
        Check("simulate refuses the 64-element FE mesh (centre reading)", refused, 1.0, 1.0,
              "", "UnstableDiscretisationError raised before integrating"),
        Check("work-energy identity, patch-mean reading (relative residual)", pm_residual,
              0.0, 1e-11, "", "exact propagation, exact integrals: round-off (1e-13 measured)"),
        Check("patch-mismatch work with the centre reading", centre_leak, 1e-3, np.inf, "J",
              "the energy the centre reading leaks: 0.05 J (N = 5) to 0.4 J (N = 20)"),
        Check("patch-mean reading: static vehicle shift", static_shift, 0.0, 1e-6, "m",
              "MODEL_NOTES 2.7: under 1 micrometre"),
        Check("paper's model (odd N = 5): contact-loss time change from the reading",
              paper_model_change, 0.0, 1e-5, "s",
              "the paper's own results are unaffected (measured 1e-6 s)"),
    ]
    default_label = f"FE {DEFAULT_ELEMENTS} elements"
    fe_pm, fe_c = agreement[(default_label, "patch-mean")], agreement[(default_label, "centre")]
    checks += [
        Check(f"Galerkin-FEM contact-loss times ({default_label}), both readings",
              max(fe_pm["loss"], fe_c["loss"]), 0.0, 3e-4, "s",
              "within the FE integrator's switch-time error (generalized-alpha, 3 dt; the "
              "cross-model study's band): the reading does not decide it"),
        Check(f"Galerkin-FEM max tyre-force difference ({default_label}): patch-mean / centre",
              fe_pm["force"] / fe_c["force"], 0.0, 1.0, "",
              "measured 0.83 (0.85 at 128, 0.82 at 256 elements): the patch mean averages "
              "the FE road's spurious high-mode content over the patch instead of sampling "
              "it at the centre node"),
        Check(f"FE switches ({default_label}): patch-mean minus centre",
              float(fe_pm["switches"] - fe_c["switches"]), -np.inf, 0.0, "",
              "fewer spurious brief separations with the patch mean (6 -> 4 here, 26 -> 6 at "
              "128, 18 -> 4 at 256 elements; the Galerkin road has 4)"),
    ]

    worst_fe = max(fe_data, key=lambda r: r["centre_max_real_part"])
    text = (
        "The coupled first-order system `A(s) = [[0, I], [-M^-1 K(s), -M^-1 C(s)]]` is "
        "analysed in every contact state by `galerkin.stability` (`halfcar stability`), "
        "dense QR for small systems and, for large ones, an exact O(n^2) method: the "
        "road's damping is proportional to its mass, so in the road's modal coordinates "
        "the tyres couple a diagonal system to the vehicle through rank one per wheel; the "
        "characteristic polynomial follows from the matrix determinant lemma and all its "
        "roots are found at once by the Aberth-Ehrlich iteration (checked against dense QR "
        f"to {max(gaps):.1e}). Rigid-body zeros (a vehicle with a wheel off) are excluded.\n\n"
        "**Mechanism.** The tyre damper acts on the road velocity at the patch centre, its "
        "reaction is spread over the patch. To first order it damps road mode k at the rate "
        "`eps_k = c_L sum_j chi_jk pi_jk` (centre value times patch mean, per unit modal "
        f"mass), against the foundation's `alpha = c_S/(rho h_B)` = {alpha:.3g} 1/s; the "
        "mode grows when `eps_k < -alpha`. For the sine modes `pi = sinc(n pi b_L/2L) chi`, "
        f"so eps is negative only where the sinc is (n > {int(2 * beam.length / vehicle.wheel_width)}), "
        f"and never below {analytic['lower_bound']:.3g} 1/s: every sine basis is stable, at "
        "any N, with either reading. The FE road has high modes concentrated in the short "
        "patch elements (their local cut-off frequency lies above that of the longer "
        "neighbours), in which the centre node moves against the rest of the patch: the "
        "centre value and the patch mean of the cubic interpolant have opposite signs and "
        f"eps reaches {min(r['least_tyre_rate'] for r in fe_data):.3g} 1/s. Whether that "
        "beats the foundation depends on the element layout at the patch, not "
        "monotonically on the element count: with the mesh rule the meshes with "
        f"{', '.join(map(str, unstable))} elements are unstable (worst "
        f"{worst_fe['elements']} elements, +{worst_fe['centre_max_real_part']:.4g} 1/s at "
        f"{worst_fe['frequency']:.3g} rad/s). The instability appears where the patch "
        "elements are markedly shorter than their neighbours (neighbour-to-patch length "
        "ratio about 1.2 to 3), which the mesh rule produces each time the half-patches "
        "receive one more element; where the element length is nearly uniform across the "
        "patch edges (ratio up to 1.13) every mesh measured is stable, and so are the "
        "coarse meshes whose patch elements are so much shorter (ratio above 4) that the "
        "trapped mode hardly moves the centre node.\n\n"
        "**The patch-mean reading** (`--tyre-reading patch-mean`) reads the deflection "
        "exactly as the load is spread; after the row scaling of the road model the coupled "
        "matrices are symmetric, so the system is passive: no eigenvalue with a positive "
        "real part on any mesh or basis tried, and the work-energy identity holds to "
        "round-off, where the centre reading leaks the patch-mismatch work. On the "
        "paper's example it changes the paper's own model (odd basis, N = 5) by "
        f"{paper_model_change:.1e} s in the contact-loss times, and the static state by "
        f"{static_shift * 1e6:.2f} micrometre.\n\n"
        "**Recommendation.** Keep the centre reading as the default only to reproduce the "
        "paper; for reference computations, above all with the FE road, use the "
        "patch-mean reading, which is energy-consistent and stable for every "
        "discretisation, and removes most of the FE road's spurious switches (its "
        "contact-loss times agree with the Galerkin road's within the FE integrator's "
        "switch-time error under either reading). `simulate` "
        "refuses an unstable discretisation unless `allow_unstable=True`; "
        "`halfcar stability` says which meshes and bases are safe.")
    return StudyResult("stability", "Stability of the coupled system and the tyre reading",
                       text, tables, figures, checks, data, time.perf_counter() - started)
