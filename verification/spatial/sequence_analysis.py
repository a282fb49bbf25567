"""Convergence diagnostics of one QoI over a sequence of levels.

:func:`analyse_sequence` picks the reference of the errors (exact value,
Richardson extrapolate or finest level; :data:`ASYMPTOTIC_ORDER_SPREAD`
decides between the last two) and reports pairwise and fitted orders and the
GCI of the finest level triplets (:mod:`verification.convergence`).
"""

from __future__ import annotations

import numpy as np

from ..convergence import fitted_order, grid_convergence_index, observed_order_pairwise


ASYMPTOTIC_ORDER_SPREAD = 0.25
"""Relative spread allowed between the apparent orders of the finest and the
next-finest level triplets for the Richardson extrapolate to be used as the
reference of a QoI without an exact value."""


def _safe_gci(values, sizes):
    """GCI of three levels given fine to coarse, or ``(None, reason)``."""
    try:
        return grid_convergence_index(values, sizes), ""
    except ValueError as error:
        return None, str(error)


def analyse_sequence(h, values, exact=None, reference_label="exact"):
    """Convergence diagnostics of one QoI over levels ordered coarse to fine.

    Parameters
    ----------
    h : array_like, shape (n,)
        Level sizes, strictly decreasing (coarse to fine).
    values : array_like, shape (n,)
        The QoI on those levels.
    exact : float, optional
        Exact value, same unit (or another fixed reference value).
    reference_label : str
        How the tables name ``exact`` (``"exact"`` unless another reference
        is passed in its place).

    Returns
    -------
    dict
        ``reference`` (value) and ``reference_kind`` (``"exact"``,
        ``"Richardson extrapolate"`` or ``"finest level"``); ``errors``
        (``|value - reference|``), ``orders`` (pairwise, None where undefined),
        ``fitted`` (order over all levels with a nonzero error, or None);
        ``gci`` and ``gci_previous``
        (:class:`~verification.convergence.GridConvergence` of the three finest
        and of the next three levels, or None with ``gci_note``);
        ``monotone`` (successive differences of one sign) and ``covered``
        (exact error within the GCI band, when an exact value exists).

    Notes
    -----
    With a constant refinement ratio Celik's asymptotic ratio
    ``GCI_32 / (r^p GCI_21)`` reduces to ``phi1 / phi2`` and is ~1 whatever
    the data, so it cannot detect a pre-asymptotic sequence. The apparent
    orders of two overlapping triplets are compared instead: the extrapolate
    is used as a reference only when both converge monotonically and their
    orders differ by at most :data:`ASYMPTOTIC_ORDER_SPREAD` relative.
    """
    h = np.asarray(h, dtype=float)
    values = np.asarray(values, dtype=float)
    gci, note = (_safe_gci(values[::-1][:3], h[::-1][:3]) if values.size >= 3
                 else (None, "fewer than three levels"))
    previous, note_previous = (_safe_gci(values[::-1][1:4], h[::-1][1:4]) if values.size >= 4
                               else (None, "fewer than four levels"))
    differences = np.diff(values)
    monotone = bool(np.all(differences > 0) or np.all(differences < 0))
    asymptotic = (gci is not None and previous is not None and gci.converged
                  and previous.converged and gci.order is not None
                  and previous.order is not None and not gci.oscillatory
                  and not previous.oscillatory
                  and abs(gci.order - previous.order) <= ASYMPTOTIC_ORDER_SPREAD * gci.order)
    if exact is not None:
        reference, kind = float(exact), reference_label
    elif asymptotic:
        reference, kind = gci.extrapolated, "Richardson extrapolate"
    else:
        reference, kind = float(values[-1]), "finest level"
    errors = np.abs(values - reference)
    orders = [None]
    for i in range(1, values.size):
        if errors[i - 1] > 0 and errors[i] > 0:
            orders.append(float(observed_order_pairwise(h[i - 1:i + 1], errors[i - 1:i + 1])[0]))
        else:
            orders.append(None)
    positive = errors > 0
    fitted = (fitted_order(h[positive], errors[positive]).order
              if np.count_nonzero(positive) >= 2 else None)
    covered = None
    if exact is not None and gci is not None and gci.gci_fine is not None and values[-1] != 0:
        covered = bool(abs(values[-1] - exact) / abs(values[-1]) <= gci.gci_fine)
    return {"reference": reference, "reference_kind": kind, "errors": errors,
            "orders": orders, "fitted": fitted, "gci": gci, "gci_previous": previous,
            "gci_note": note or note_previous, "monotone": monotone, "covered": covered}
