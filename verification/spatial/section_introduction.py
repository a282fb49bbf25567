"""Report section: what is refined, and against which references."""

from __future__ import annotations

from ..references import EXACT_TERMS
from ..study import Section
from .sequence_analysis import ASYMPTOTIC_ORDER_SPREAD


def introduction_section(inputs):
    """What is refined, and against which references (text and the ``quick`` flag)."""
    text = f"""
Refinement of the three road discretisations on the paper's example: the paper's odd sine
basis, the complete sine basis and the cubic-Hermite FE road. Orders are in the level size
h (h = 1/N for the sine bases, the largest element length for the FE road). Every error is
against an exact value where one exists (static deflection: the exact sine series summed to
{EXACT_TERMS:.0e} terms in `verification/references.py`; frequencies: the closed form), else
against the Richardson extrapolate when two overlapping level triplets give the same apparent
order within {ASYMPTOTIC_ORDER_SPREAD:.0%}, else against the finest level; the tables say
which. The GCI (Celik et al. 2008) is reported for the three finest levels of every QoI.
{"This is the quick version (fewer levels)." if inputs.quick else ""}
""".strip()
    return Section(text=text, data={"quick": inputs.quick})
