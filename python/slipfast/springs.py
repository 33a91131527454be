"""Leg-spring laws V(η).

Each law is an immutable value object; the hopper's rest length η0 completes it. Every law stores
no energy at rest length, V(η0) = 0.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from slipfast import _core
from slipfast._validate import real_parameter


@dataclass(frozen=True)
class LinearSpring:
    """Hooke's law ``V(η) = k/2 (η − η0)²`` (section 3.1).

    Parameters
    ----------
    k : float
        Stiffness in N/m, finite and > 0.

    """

    k: float
    _core: Any = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        k = real_parameter("k", self.k)
        object.__setattr__(self, "k", k)
        object.__setattr__(self, "_core", _core.Spring.linear(k))

    def __reduce__(self) -> tuple[type, tuple[float]]:
        return (type(self), (self.k,))


@dataclass(frozen=True)
class AirSpring:
    """The paper's air spring ``V(η) = c/2 (1/η² − 1/η0²)`` (sections 3.2, 4.2; Appendix A).

    Its force −V′ = c/η³ is not zero at rest length; the stance still ends at η = η0.

    Parameters
    ----------
    c : float
        Strength in N·m, finite and > 0.

    """

    c: float
    _core: Any = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        c = real_parameter("c", self.c)
        object.__setattr__(self, "c", c)
        object.__setattr__(self, "_core", _core.Spring.air(c))

    def __reduce__(self) -> tuple[type, tuple[float]]:
        return (type(self), (self.c,))


@dataclass(frozen=True)
class AirSpringLLS:
    """The air spring of the lateral leg spring model, ``V(η) = c/2 (1/η − 1/η0)²`` (ref. [17]).

    Parameters
    ----------
    c : float
        Strength in N·m, finite and > 0.

    """

    c: float
    _core: Any = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        c = real_parameter("c", self.c)
        object.__setattr__(self, "c", c)
        object.__setattr__(self, "_core", _core.Spring.air_lls(c))

    def __reduce__(self) -> tuple[type, tuple[float]]:
        return (type(self), (self.c,))


Spring = LinearSpring | AirSpring | AirSpringLLS
"""Any of the built-in spring laws."""
