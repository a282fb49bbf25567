"""The spatial study's quantities of interest (QoIs): their keys, labels and units.

A key names a :class:`~verification.spatial.outcome.DynamicOutcome` attribute
(dynamic QoIs) or a static deflection; :data:`QOI_LABELS` is how the tables
name each key and in which unit.
"""

from __future__ import annotations




SWITCH_QOIS = ("contact_loss_left", "contact_loss_right", "first_separation")

DYNAMIC_QOIS = ("contact_loss_left", "contact_loss_right", "first_separation",
                "peak_force_left", "peak_body_acceleration")
"""Dynamic QoIs with a convergence analysis."""

STATIC_QOIS = ("static_left", "static_right")

QOI_LABELS = {
    "static_left": ("static deflection w(y_D1)", "m"),
    "static_right": ("static deflection w(y_D2)", "m"),
    "contact_loss_left": ("contact-loss time, left", "s"),
    "contact_loss_right": ("contact-loss time, right", "s"),
    "first_separation": ("first separation instant", "s"),
    "peak_force_left": ("peak tyre force, left", "N"),
    "peak_force_right": ("peak tyre force, right", "N"),
    "peak_body_acceleration": ("peak |body vertical acceleration|", "m/s^2"),
    "rms_force": ("RMS tyre-force difference", "N"),
}
