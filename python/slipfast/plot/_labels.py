"""Axis labels in a hopper's units: SI, or the nondimensional system of section 4.

A nondimensional hopper (``Hopper.from_groups``, ``units="nondimensional"``) measures lengths in
η0, speeds in the characteristic speed v0 and times in t0 = η0/v0; its spring constant and
gravity are the groups k̃ (or c̃) and g̃ of (4.2)–(4.6). Angles are radians in both.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

_SI = {
    "v": "v̄ (m/s)",
    "energy": "E (J)",
    "beta": "β (rad)",
    "k": "k (N/m)",
    "c": "c (N m³)",
    "g": "g (m/s²)",
    "eta0": "η0 (m)",
    "m": "m (kg)",
    "k_tilde": "k̃",
    "c_tilde": "c̃",
    "x": "x (m)",
    "y": "y (m)",
    "t": "t (s)",
    "zeta": "ζ (m)",
    "zeta_dot": "ζ̇ (m/s)",
    "omega": "θ̇ (rad/s)",
}
_NONDIMENSIONAL = {
    **_SI,
    "v": "v̄ / v0",
    "energy": "E / (m v0²)",
    "k": "k̃ = k η0² / (m v0²)",
    "c": "c̃ = c / (m v0² η0²)",
    "g": "g̃ = g η0 / v0²",
    "eta0": "η0 (= 1)",
    "m": "m (= 1)",
    "x": "x / η0",
    "y": "y / η0",
    "t": "t / t0",
    "zeta": "ζ / η0",
    "zeta_dot": "ζ̇ t0 / η0",
    "omega": "θ̇ t0 (rad)",
}


def axis_label(quantity: str, units: str = "SI") -> str:
    """The axis label of ``quantity`` in ``units``; an unknown quantity is its own label."""
    table = _NONDIMENSIONAL if units == "nondimensional" else _SI
    return table.get(quantity, quantity)


def units_of(result: Any) -> str:
    """The units a result was computed in, from its ``attrs`` (SI when it does not say)."""
    attrs = getattr(result, "attrs", None)
    units = attrs.get("units", "SI") if isinstance(attrs, Mapping) else "SI"
    return str(units)


__all__ = ["axis_label", "units_of"]
