"""The nondimensional groups of section 4 from a hopper's parameters.

They are behind :meth:`slipfast.Hopper.groups`; :mod:`slipfast.nondimensional` documents them.
"""

from __future__ import annotations

import math
from typing import Any

from slipfast._hopper_view import HopperView
from slipfast._validate import show, speed
from slipfast.exceptions import InvalidParameterError
from slipfast.springs import AirSpring, AirSpringLLS, LinearSpring, Spring

# The fields of a Groups, in order: spring, stiffness, g, beta, inertia, d, gamma, v0,
# protocol.
Values = tuple[str, float, float, float, float | None, float, float, float, str]


def kind(spring: Spring) -> str:
    """The law's name among the paper's: "linear", "air" or "air_lls"."""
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


def spring_of(kind: str, stiffness: float) -> Spring:
    """The unit hopper's law of a kind with the stiffness group as its constant."""
    if kind == "linear":
        return LinearSpring(stiffness)
    if kind == "air":
        return AirSpring(stiffness)
    return AirSpringLLS(stiffness)


def values(hopper: HopperView, v0: Any) -> Values:
    """The groups of ``hopper`` at the characteristic speed ``v0``.

    ``v0`` is a speed as the maps take it: finite and > 0 with m v0² in [1e-300, 1e300]
    (``InvalidParameterError`` otherwise, ``TypeError`` for a value that is not a real
    number); the groups must come out finite and > 0.
    """
    v0 = speed("v0", v0, hopper.m)
    name = kind(hopper.spring)
    m, eta0, g = hopper.m, hopper.eta0, hopper.g
    kinetic = m * v0 * v0
    law = hopper.spring
    try:  # a denominator that underflows to 0 is a group beyond float range
        if isinstance(law, LinearSpring):
            stiffness = law.k * (eta0 * eta0) / kinetic
        elif isinstance(law, AirSpring | AirSpringLLS):
            stiffness = law.c / (kinetic * (eta0 * eta0))
        else:  # refused by kind above
            raise TypeError(type(law).__name__)
        g_tilde = g * eta0 / (v0 * v0)
        inertia = None if hopper.inertia is None else hopper.inertia / (m * eta0 * eta0)
    except ZeroDivisionError:
        raise InvalidParameterError(
            f"v0 must give finite groups for this hopper; got {show(v0)}"
        ) from None
    gamma = stiffness / g_tilde if g_tilde > 0.0 else float("inf")
    d_tilde = hopper.d / eta0
    for group, value in (("k~" if name == "linear" else "c~", stiffness), ("g~", g_tilde),
                         ("I~", inertia), ("d~", d_tilde)):  # fmt: skip
        if value is not None and not math.isfinite(value):
            raise InvalidParameterError(
                f"v0 must give finite groups; got {show(v0)}, where {group} = {show(value)}"
            )
    if stiffness == 0.0:
        raise InvalidParameterError(
            f"v0 must give groups > 0; got {show(v0)}, where the stiffness group underflows to 0"
        )
    return (name, stiffness, g_tilde, hopper.beta, inertia, d_tilde, gamma, v0, hopper.protocol)
