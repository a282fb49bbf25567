"""Report section: what the comparison means for a reference solution."""

from __future__ import annotations

from ..study import Section


def consequences_section(setting, bonded, switch_times):
    """What the comparison means for a reference solution."""
    dt = setting.time_step
    fem = bonded.by_model[max(setting.levels.bonded_fem)]
    substeps = setting.levels.substep_fem[0][1]
    return Section(text=(
        "**Consequences for a reference.** (1) Separation-off vehicle histories of the FE road "
        f"are a sharp check of the Galerkin road ({fem.vehicle_vs_alpha:.1g} relative with the "
        "same integrator); its verifying values are not, below the "
        f"{fem.qbar_vs_exact / 1e3:.2g} kN that the unresolved high-mode ringing makes. (2) An "
        "FE reference for switch instants needs high-frequency dissipation (rho_inf < 1) and a "
        f"time step finer than the output step: at dt = {dt:g} s its contact-loss times carry "
        f"{switch_times.total.max():.1g} s of integrator error, at dt/{substeps} "
        f"{switch_times.substep_total.max():.1g} s. (3) The exact-propagation Galerkin road "
        "with the complete basis moves its contact-loss times by "
        f"{switch_times.truncation:.1g} s from N = {setting.second_finest_modes} to "
        f"{setting.finest_modes} and is the sharper reference for them."))
