"""What the private modules behind :class:`slipfast.Hopper` see of a hopper.

They take the hopper as this protocol rather than as the class, so that the façade
(``slipfast.hopper``) imports them and none of them imports it back.
"""

from __future__ import annotations

from typing import Any, Protocol

from slipfast import _core as _ext
from slipfast.springs import Spring


class HopperView(Protocol):
    """A hopper's parameters, its core, and the properties derived from them."""

    _core: _ext.Hopper
    spring: Spring
    m: float
    eta0: float
    beta: float
    g: float
    d: float
    inertia: float | None
    protocol: str
    units: str

    @property
    def pitching(self) -> bool:
        """Whether the body pitches (d > 0)."""
        ...

    @property
    def touchdown_range(self) -> tuple[float, float]:
        """The touchdown angles of a stance for d = 0, (β − π/2, β)."""
        ...

    def _kwargs(self) -> dict[str, Any]: ...
