"""Leg-spring laws V(η).

Each law is an immutable value object; the hopper's rest length η0 completes it. Every law stores
no energy at rest length, V(η0) = 0.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, ClassVar

from slipfast import _core as _ext
from slipfast._validate import real_parameter


class _Law:
    """Validation, the core object and pickling, shared by the one-parameter laws."""

    _param: ClassVar[str]
    _kind: ClassVar[str]

    def __post_init__(self) -> None:
        value = real_parameter(self._param, getattr(self, self._param))
        object.__setattr__(self, self._param, value)
        object.__setattr__(self, "_core", _BUILD[self._kind](value))

    def __reduce__(self) -> tuple[type, tuple[float]]:
        return (type(self), (getattr(self, self._param),))


@dataclass(frozen=True)
class LinearSpring(_Law):
    """Hooke's law ``V(η) = k/2 (η − η0)²`` (section 3.1).

    Parameters
    ----------
    k : float
        Stiffness in N/m, finite and > 0.
    """

    k: float
    _core: Any = field(init=False, repr=False, compare=False)
    _param = "k"
    _kind = "linear"


@dataclass(frozen=True)
class AirSpring(_Law):
    """The paper's air spring ``V(η) = c/2 (1/η² − 1/η0²)`` (sections 3.2, 4.2; Appendix A).

    Its force −V′ = c/η³ is not zero at rest length; the stance still ends at η = η0.

    Parameters
    ----------
    c : float
        Strength in N·m, finite and > 0.
    """

    c: float
    _core: Any = field(init=False, repr=False, compare=False)
    _param = "c"
    _kind = "air"


@dataclass(frozen=True)
class AirSpringLLS(_Law):
    """The air spring of the lateral leg spring model, ``V(η) = c/2 (1/η − 1/η0)²`` (ref. [17]).

    Parameters
    ----------
    c : float
        Strength in N·m, finite and > 0.
    """

    c: float
    _core: Any = field(init=False, repr=False, compare=False)
    _param = "c"
    _kind = "air_lls"


_BUILD: dict[str, Callable[[float], _ext.Spring]] = {
    "linear": _ext.Spring.linear,
    "air": _ext.Spring.air,
    "air_lls": _ext.Spring.air_lls,
}

Spring = LinearSpring | AirSpring | AirSpringLLS
"""Any of the built-in spring laws."""
