"""The nondimensional form of section 4: parameter groups and unit hoppers.

With the characteristic time t0 = η0 / v0 (v0 a characteristic speed, such as the touchdown
speed), lengths in units of η0 and times in units of t0, the linear spring's motion depends
on (k̃, g̃, β, Ĩ, d̃) (4.2)–(4.3) and the air spring's on (c̃, g̃, β, Ĩ, d̃) (4.5)–(4.6):

    k̃ = k η0² / (m v0²),   c̃ = c / (m v0² η0²),   g̃ = g η0 / v0²,   Ĩ = I / (m η0²),   d̃ = d / η0.

A hopper with m = 1, η0 = 1, spring constant k̃ (or c̃), gravity g̃, inertia Ĩ and offset d̃
*is* the nondimensional system: its maps at touchdown speed 1 are the nondimensional maps.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

from slipfast._validate import show, speed
from slipfast.exceptions import InvalidParameterError
from slipfast.springs import AirSpring, AirSpringLLS, LinearSpring, Spring

if TYPE_CHECKING:
    from slipfast.hopper import Hopper


@dataclass(frozen=True)
class Groups:
    """The nondimensional groups of a hopper at a characteristic speed v0 (section 4).

    Attributes
    ----------
    spring : {"linear", "air", "air_lls"}
        The spring law.
    stiffness : float
        k̃ = k η0²/(m v0²) for the linear spring (4.2); c̃ = c/(m v0² η0²) for the air springs
        (4.5): the spring's energy scale over the touchdown kinetic energy.
    g : float
        g̃ = g η0 / v0², a Froude number.
    beta : float
        Touchdown leg angle β.
    inertia : float or None
        Ĩ = I / (m η0²).
    d : float
        d̃ = d / η0.
    gamma : float
        k̃/g̃ = k η0/(m g) (linear) or c̃/g̃ = c/(m g η0³) (air): fixed for a physical system,
        independent of the speed (infinite when g = 0).
    v0 : float
        The characteristic speed the groups were formed at.
    protocol : str
        The leg-placement protocol (matters for d̃ > 0).

    """

    spring: str
    stiffness: float
    g: float
    beta: float
    inertia: float | None
    d: float
    gamma: float
    v0: float
    protocol: str = "inertial"

    def hopper(self) -> Hopper:
        """The nondimensional (unit) hopper with these groups."""
        spring: Spring
        if self.spring == "linear":
            spring = LinearSpring(self.stiffness)
        elif self.spring == "air":
            spring = AirSpring(self.stiffness)
        else:
            spring = AirSpringLLS(self.stiffness)
        return unit_hopper(
            spring,
            g=self.g,
            beta=self.beta,
            d=self.d,
            inertia=self.inertia,
            protocol=self.protocol,
        )

    @property
    def k(self) -> float:
        """k̃ (linear spring only)."""
        if self.spring != "linear":
            raise AttributeError("k_tilde belongs to the linear spring; use .stiffness (c~)")
        return self.stiffness

    @property
    def c(self) -> float:
        """c̃ (air springs only)."""
        if self.spring == "linear":
            raise AttributeError("c_tilde belongs to the air springs; use .stiffness (k~)")
        return self.stiffness


def _kind(spring: Spring) -> str:
    if isinstance(spring, LinearSpring):
        return "linear"
    if isinstance(spring, AirSpring):
        return "air"
    if isinstance(spring, AirSpringLLS):
        return "air_lls"
    raise TypeError(
        f"the nondimensional groups (section 4) are defined for the paper's laws (LinearSpring, "
        f"AirSpring, AirSpringLLS); got {type(spring).__name__}"
    )


def groups_of(hopper: Hopper, v0: float) -> Groups:
    """The groups of ``hopper`` at the characteristic speed ``v0``.

    ``v0`` is a speed as the maps take it: finite and > 0 with m v0² in [1e-300, 1e300]
    (``InvalidParameterError`` otherwise, ``TypeError`` for a value that is not a real
    number); the groups must come out finite and > 0.
    """
    v0 = speed("v0", v0, hopper.m)
    kind = _kind(hopper.spring)
    m, eta0, g = hopper.m, hopper.eta0, hopper.g
    kinetic = m * v0 * v0
    law = hopper.spring
    try:  # a denominator that underflows to 0 is a group beyond float range
        if isinstance(law, LinearSpring):
            stiffness = law.k * (eta0 * eta0) / kinetic
        elif isinstance(law, AirSpring | AirSpringLLS):
            stiffness = law.c / (kinetic * (eta0 * eta0))
        else:  # refused by _kind above
            raise TypeError(type(law).__name__)
        g_tilde = g * eta0 / (v0 * v0)
        inertia = None if hopper.inertia is None else hopper.inertia / (m * eta0 * eta0)
    except ZeroDivisionError:
        raise InvalidParameterError(
            f"v0 must give finite groups for this hopper; got {show(v0)}"
        ) from None
    gamma = stiffness / g_tilde if g_tilde > 0.0 else float("inf")
    d_tilde = hopper.d / eta0
    for name, value in (("k~" if kind == "linear" else "c~", stiffness), ("g~", g_tilde),
                        ("I~", inertia), ("d~", d_tilde)):  # fmt: skip
        if value is not None and not math.isfinite(value):
            raise InvalidParameterError(
                f"v0 must give finite groups; got {show(v0)}, where {name} = {show(value)}"
            )
    if stiffness == 0.0:
        raise InvalidParameterError(
            f"v0 must give groups > 0; got {show(v0)}, where the stiffness group underflows to 0"
        )
    return Groups(
        kind, stiffness, g_tilde, hopper.beta, inertia, d_tilde, gamma, v0, hopper.protocol
    )


def unit_hopper(
    spring: Spring,
    *,
    g: float,
    beta: float,
    d: float = 0.0,
    inertia: float | None = None,
    protocol: str = "inertial",
) -> Hopper:
    """The nondimensional hopper: m = 1, η0 = 1, the spring's constant and g the groups.

    It says so (``units="nondimensional"``), so that pictures label their axes x/η0, t/t0,
    v̄/v0, ... instead of metres and seconds.
    """
    from slipfast.hopper import Hopper

    return Hopper(
        spring, m=1.0, eta0=1.0, beta=beta, g=g, d=d, inertia=inertia, protocol=protocol,
        units="nondimensional",
    )  # fmt: skip


__all__ = ["Groups", "groups_of", "unit_hopper"]
