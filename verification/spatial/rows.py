"""Rows and columns of the spatial study's level tables and of its summary table.

The rows are built from an :func:`~verification.spatial.sequence_analysis.analyse_sequence`
result (or, for an RMS history difference, from the differences themselves).
"""

from __future__ import annotations

import numpy as np

from ..convergence import fitted_order, observed_order_pairwise
from .qois import QOI_LABELS


LEVEL_COLUMNS = ["quantity", "level", "h", "value", "reference", "error", "pairwise order"]


def qoi_level_rows(quantity, levels, h, values, analysis):
    """Rows of one QoI for a level table (:data:`LEVEL_COLUMNS`), from its analysis dict."""
    return [[quantity, level, float(size), float(value), analysis["reference_kind"],
             float(error), order]
            for level, size, value, error, order in zip(levels, h, values,
                                                        analysis["errors"], analysis["orders"])]


def rms_level_rows(levels, h, rms, reference_text):
    """Level rows and the fitted order of an RMS history difference (N).

    The RMS difference is itself an error measure against ``reference_text``;
    levels where it is 0 (the reference level itself) are left out of the orders.
    """
    rms = np.asarray(rms, dtype=float)
    positive = rms > 0
    analysis = {"errors": rms, "orders": [None], "reference_kind": reference_text}
    for i in range(1, rms.size):
        analysis["orders"].append(
            float(observed_order_pairwise(h[i - 1:i + 1], rms[i - 1:i + 1])[0])
            if positive[i - 1] and positive[i] else None)
    fitted = (fitted_order(np.asarray(h)[positive], rms[positive]).order
              if np.count_nonzero(positive) >= 2 else None)
    rows = [[QOI_LABELS["rms_force"][0], level, float(size), float(value), reference_text,
             float(value), order]
            for level, size, value, order in zip(levels, h, rms, analysis["orders"])]
    return rows, fitted


SUMMARY_COLUMNS = ["family", "quantity", "unit", "reference", "finest value",
                   "error of finest", "fitted order (all levels)", "GCI order p (3 finest)",
                   "p (next 3)", "Richardson extrapolate", "GCI_fine (relative)",
                   "Celik asymptotic ratio", "oscillatory", "monotone", "exact within GCI"]


def summary_row(family, key, values, analysis):
    """Summary-table row (:data:`SUMMARY_COLUMNS`) of one QoI of one family."""
    label, unit = QOI_LABELS[key]
    gci, previous = analysis["gci"], analysis["gci_previous"]
    return [family, label, unit, analysis["reference_kind"], float(values[-1]),
            float(analysis["errors"][-1]), analysis["fitted"],
            None if gci is None else gci.order,
            None if previous is None else previous.order,
            None if gci is None else gci.extrapolated,
            None if gci is None else gci.gci_fine,
            None if gci is None else gci.asymptotic_ratio,
            None if gci is None else gci.oscillatory,
            analysis["monotone"], analysis["covered"]]
