"""Report section: what is compared, and the table of every level."""

from __future__ import annotations

from ..study import Section, Table
from .levels import ALPHA_MODES, EVENT_WINDOW, SHORT_SEPARATION


def levels_section(setting, references, level_runs):
    """What is compared, and the table of every level."""
    levels, dt = setting.levels, setting.time_step
    text = (
        "**What is compared.** The paper's example (Sec. 4) with the complete sine basis "
        f"(N = {', '.join(map(str, levels.galerkin))}; exact propagation) and with the "
        f"cubic-Hermite FE road (E = {', '.join(map(str, levels.fem_levels))} elements; "
        f"generalized-alpha at the output step dt = {dt:g} s, rho_inf = "
        f"{', '.join(f'{r:g}' for r in levels.fem_rho)}), with separation on and off, over "
        f"{levels.duration:g} s. To tell the spatial from the temporal part of every "
        "difference the Galerkin road is also run with the FE road's integrator "
        f"(N = {ALPHA_MODES}).")
    table = Table(
        "cross_model_levels",
        "Separation on: per discretisation level, the paper's example",
        ["model", "road_dofs", "rho_inf", "contact_loss_left_s", "contact_loss_right_s",
         "switches", "short_separations", "first_separation_s", "peak_force_left_N",
         "peak_force_right_N", "rms_force_diff_left_N", "rms_force_diff_right_N",
         "rms_force_diff_own_finest_N", "max_re_eigenvalue_1_per_s"],
        level_runs.rows,
        note=(f"Run of {levels.duration:g} s, output step {dt:g} s. 'exact' = event "
              "integrator (exact propagation, switches located to ~1e-14 s); 'alpha rho' = "
              "generalized-alpha at the output step with rho_inf = rho. RMS tyre-force "
              f"differences over {EVENT_WINDOW[0]}-{EVENT_WINDOW[1]} s against the other "
              f"model's finest level: Galerkin rows against {references.fem_label}, FEM and "
              f"alpha rows against {references.galerkin_label}; 'own finest': max over "
              "wheels against the finest level of the same family (same basis, or same "
              f"rho_inf). Short separations: shorter than {SHORT_SEPARATION * 1e3:g} ms. Last "
              "column: largest real part of the coupled system's eigenvalues, both wheels in "
              "contact (positive = unstable)."))
    return Section(text=text, tables=(table,))
