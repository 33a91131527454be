"""The nondimensional form of section 4: parameter groups and unit hoppers.

With the characteristic time t0 = η0 / v0 (v0 a characteristic speed, such as the touchdown
speed), lengths in units of η0 and times in units of t0, the linear spring's motion depends
on (k̃, g̃, β, Ĩ, d̃) (4.2)–(4.3) and the air spring's on (c̃, g̃, β, Ĩ, d̃) (4.5)–(4.6):

    k̃ = k η0² / (m v0²),   c̃ = c / (m v0² η0²),   g̃ = g η0 / v0²,   Ĩ = I / (m η0²),   d̃ = d / η0.

A hopper with m = 1, η0 = 1, spring constant k̃ (or c̃), gravity g̃, inertia Ĩ and offset d̃
*is* the nondimensional system: its maps at touchdown speed 1 are the nondimensional maps.
"""

from __future__ import annotations

from slipfast.hopper import Groups, Hopper, unit_hopper


def groups_of(hopper: Hopper, v0: float) -> Groups:
    """The groups of ``hopper`` at the characteristic speed ``v0`` (:meth:`Hopper.groups`).

    ``v0`` is a speed as the maps take it: finite and > 0 with m v0² in [1e-300, 1e300]
    (``InvalidParameterError`` otherwise, ``TypeError`` for a value that is not a real
    number); the groups must come out finite and > 0.
    """
    return hopper.groups(v0)


__all__ = ["Groups", "groups_of", "unit_hopper"]
