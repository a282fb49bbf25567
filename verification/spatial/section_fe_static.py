"""Report section: the static deflection of the self-similar FE family against the exact series."""

from __future__ import annotations

from ..study import Check, Section, Table
from .figures import static_figure
from .plan import FE_BASE_ELEMENTS
from .qois import QOI_LABELS, STATIC_QOIS
from .rows import LEVEL_COLUMNS, qoi_level_rows


def fe_static_section(exact, static, family):
    """Static deflection of the self-similar FE family against the exact series."""
    level_rows = []
    for j, key in enumerate(STATIC_QOIS):
        level_rows += qoi_level_rows(QOI_LABELS[key][0], family.elements, family.h,
                                     family.deflection[:, j], family.analyses[j])
    table = Table(
        "spatial_static_fem", "Static road deflection under the wheels, FE road "
        f"(self-similar family from the {FE_BASE_ELEMENTS}-element rule mesh; h = largest "
        "element, m; level = elements)", LEVEL_COLUMNS, level_rows,
        note="Error against the exact sine series. Nodal value at the patch centre.")
    checks = tuple(
        Check(f"FEM static order, {wheel} wheel (fit over all levels)",
              family.analyses[j]["fitted"], 3.9, 4.1,
              note="cubic Hermite: O(h^4) nodal error with the foundation term; "
                   "pairwise orders measured 3.88 (16->32, pre-asymptotic) "
                   "to 4.0 (4.25 at 256 on the right wheel, where round-off "
                   "of ~3e-12 m starts to show); fits 3.95 (quick), 3.96-4.02 "
                   "(full)")
        for j, wheel in enumerate(("left", "right")))
    text = f"""
**Static deflection, FE road.** On the self-similar family the nodal deflection under each
wheel converges at the cubic-Hermite rate: fitted orders
{family.analyses[0]['fitted']:.3f} (left) and {family.analyses[1]['fitted']:.3f}
(right); the coarsest mesh is slightly pre-asymptotic.
""".strip()
    data = {"static_fem": {"elements": family.elements, "h_m": family.h.tolist(),
                           "w_m": family.deflection.tolist(),
                           "orders": [a["fitted"] for a in family.analyses]}}
    return Section(text=text, checks=checks, tables=(table,),
                   figures=(static_figure(exact, static, family),), data=data)
