"""Result records of the stability analysis, and the error the guard raises.

:class:`StabilityReport` holds one :class:`StateStability` per contact state
analysed, each with the worst mode's :class:`ModeShape` when it was asked
for; :class:`UnstableDiscretisationError` carries a report and says, in
:func:`unstable_message`, which state grows, how fast, and what to do.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

STATE_NAMES = {
    (1, 1): "both wheels in contact",
    (1, 0): "left wheel in contact, right wheel off",
    (0, 1): "left wheel off, right wheel in contact",
    (0, 0): "both wheels off the road",
}


class UnstableDiscretisationError(RuntimeError):
    """The coupled system has a growing mode in a contact state the run can reach.

    Raised by :func:`galerkin.simulate` (unless ``allow_unstable=True``)
    before it integrates anything.

    Attributes
    ----------
    report : StabilityReport
    state : tuple
        The contact state with the largest growth rate.
    growth_rate : float
        Its largest real part, 1/s.
    frequency : float
        The worst mode's angular frequency, rad/s.
    road : str
        Road model name.
    """

    def __init__(self, report):
        self.report = report
        worst = report.worst
        self.state = worst.state
        self.growth_rate = worst.max_real_part
        self.frequency = worst.frequency
        self.road = report.road_name
        super().__init__(unstable_message(report))


class UnstableDiscretisationWarning(RuntimeWarning):
    """Issued when an unstable discretisation is integrated on request."""


def unstable_message(report):
    """The text of :class:`UnstableDiscretisationError` for ``report``."""
    worst = report.worst
    parts = [f"unstable discretisation: road model {report.road_text}, "
             f"tyre reading {report.tyre_reading!r}."]
    for entry in report.unstable:
        parts.append(
            f" In contact state {entry.state} ({STATE_NAMES[entry.state]}) the coupled "
            f"system has an eigenvalue with real part {entry.max_real_part:+.4g} 1/s "
            f"(growth rate; e-folding time {1.0 / entry.max_real_part:.3g} s) at "
            f"{entry.frequency:.5g} rad/s ({entry.frequency / (2 * math.pi):.5g} Hz)"
            f"{'' if entry.unstable_modes == 1 else f', {entry.unstable_modes} growing modes'}.")
    shape = worst.shape
    if shape is not None:
        j = shape.wheel
        parts.append(
            f" Worst mode, under the {('left', 'right')[j]} wheel: centre value "
            f"{shape.centre[j]:+.3g}, patch mean {shape.patch_mean[j]:+.3g} (mode scaled "
            "to max |w| = 1 near the wheels).")
    parts.append(
        " The tyre damper reads the road velocity at the patch centre but its force is "
        "spread over the patch, so it feeds modes whose centre value and patch mean have "
        "opposite signs (docs/model.md §2.7). Use tyre_reading='patch-mean' "
        "(--tyre-reading patch-mean: passive for every mesh and basis), a mesh or basis "
        "that `halfcar stability` reports stable, or allow_unstable=True "
        "(--allow-unstable) to integrate it anyway.")
    return "".join(parts)


@dataclass(frozen=True)
class ModeShape:
    """Shape of one coupled mode in the wheel regions.

    The complex mode is turned to make its largest sample real and scaled
    to ``max |w| = 1`` over the samples; ``w`` is the real part.

    Attributes
    ----------
    y : ndarray, shape (2, k)
        Sample positions across the road around each wheel, m
        (patch centre +- 2 patch widths).
    w : ndarray, shape (2, k)
        Road deflection of the mode at ``y``.
    centre, patch_mean : ndarray, shape (2,)
        The mode's road deflection at each patch centre and its patch mean.
    wheel : int
        The wheel whose region holds the largest deflection.
    residual : float
        ``|Q(l) x| / (|Q(l)|_1 |x|)`` of the computed mode (round-off size if
        ``l`` is an eigenvalue of the operator).
    """

    y: np.ndarray
    w: np.ndarray
    centre: np.ndarray
    patch_mean: np.ndarray
    wheel: int
    residual: float

    def summary(self):
        """JSON-ready dict (the samples rounded to 6 digits)."""
        return {"wheel": ("left", "right")[self.wheel],
                "centre_value": [float(v) for v in self.centre],
                "patch_mean": [float(v) for v in self.patch_mean],
                "relative_residual": float(self.residual),
                "y_m": np.round(self.y, 6).tolist(), "w": np.round(self.w, 6).tolist()}


@dataclass(frozen=True)
class StateStability:
    """Eigenvalue facts of one contact state.

    Attributes
    ----------
    state : tuple
    max_real_part : float
        Largest real part of the eigenvalues other than the rigid-body zeros, 1/s.
    eigenvalue : complex
        That eigenvalue (the one with ``Im >= 0``).
    stable : bool
        ``max_real_part <= tolerance``.
    unstable_modes : int
        Eigenvalues (counted once per conjugate pair) above the tolerance.
    rigid_modes : int
        Rigid-body zero eigenvalues (2 per free rigid motion).
    eigenvalue_count : int
        All eigenvalues, rigid ones included: ``2 (4 + n)``.
    method : str
        ``"dense"`` or ``"structured"``.
    seconds : float
        Computing time (not part of any result).
    shape : ModeShape or None
        The worst mode in the wheel regions (when requested).
    eigenvalues : ndarray or None
        All non-rigid eigenvalues (when requested).
    """

    state: tuple
    max_real_part: float
    eigenvalue: complex
    stable: bool
    unstable_modes: int
    rigid_modes: int
    eigenvalue_count: int
    method: str
    seconds: float = 0.0
    shape: ModeShape = None
    eigenvalues: np.ndarray = field(default=None, repr=False)

    @property
    def frequency(self):
        """Angular frequency of the worst mode, rad/s."""
        return float(abs(self.eigenvalue.imag))

    def summary(self):
        """JSON-ready dict."""
        out = {"state": list(self.state), "description": STATE_NAMES[self.state],
               "stable": self.stable, "max_real_part_1_s": self.max_real_part,
               "worst_frequency_rad_s": self.frequency,
               "worst_frequency_hz": self.frequency / (2 * math.pi),
               "unstable_modes": self.unstable_modes, "rigid_modes": self.rigid_modes,
               "eigenvalues": self.eigenvalue_count, "method": self.method}
        if self.shape is not None:
            out["worst_mode"] = self.shape.summary()
        return out


@dataclass(frozen=True)
class StabilityReport:
    """Stability of one coupled discretisation in the contact states analysed.

    Attributes
    ----------
    road_name : str
    road_text : str
        The road model and its mesh or basis, in words.
    description : dict
        The road model's description.
    tyre_reading : str
    tolerance : float
        Growth rate (1/s) above which a state is unstable.
    states : tuple of StateStability
    """

    road_name: str
    road_text: str
    description: dict
    tyre_reading: str
    tolerance: float
    states: tuple

    @property
    def stable(self):
        """True when every analysed state is stable."""
        return all(entry.stable for entry in self.states)

    @property
    def worst(self):
        """The state with the largest real part."""
        return max(self.states, key=lambda entry: entry.max_real_part)

    @property
    def unstable(self):
        """The unstable states."""
        return [entry for entry in self.states if not entry.stable]

    @property
    def max_real_part(self):
        """Largest real part over the analysed states, 1/s."""
        return self.worst.max_real_part

    def state(self, state):
        """The entry of contact state ``state``."""
        for entry in self.states:
            if entry.state == tuple(state):
                return entry
        raise KeyError(state)

    def summary(self):
        """JSON-ready dict."""
        return {"road_model": dict(self.description, name=self.road_name),
                "road": self.road_text, "tyre_reading": self.tyre_reading,
                "stable": self.stable, "max_real_part_1_s": self.max_real_part,
                "tolerance_1_s": self.tolerance,
                "states": [entry.summary() for entry in self.states]}

    def text(self):
        """A few lines for the terminal."""
        lines = [f"{self.road_text}, tyre reading {self.tyre_reading}: "
                 f"{'stable' if self.stable else 'UNSTABLE'}"]
        for e in self.states:
            line = (f"  state {e.state[0]}{e.state[1]} ({STATE_NAMES[e.state]}): largest real "
                    f"part {e.max_real_part:+.6g} 1/s at {e.frequency:.6g} rad/s"
                    f"{'' if e.stable else f', {e.unstable_modes} growing mode(s)'}"
                    f"{f', {e.rigid_modes} rigid-body zeros' if e.rigid_modes else ''}"
                    f" [{e.method}]")
            if e.shape is not None and not e.stable:
                j = e.shape.wheel
                line += (f"; worst mode under the {('left', 'right')[j]} wheel: centre "
                         f"{e.shape.centre[j]:+.3g}, patch mean {e.shape.patch_mean[j]:+.3g}")
            lines.append(line)
        return "\n".join(lines)


__all__ = ["STATE_NAMES", "UnstableDiscretisationError", "UnstableDiscretisationWarning",
           "unstable_message", "ModeShape", "StateStability", "StabilityReport"]
