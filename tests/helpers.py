"""Small helpers shared by the test modules."""

from __future__ import annotations

import math
from typing import ClassVar

import slipfast

LAW_CLASSES = {
    "linear": slipfast.LinearSpring,
    "air": slipfast.AirSpring,
    "air_lls": slipfast.AirSpringLLS,
}


def make_hopper(law: str, p: float, m: float, eta0: float, beta: float, g: float = 9.81):
    """A slipfast hopper with the reference's (law, p) spring naming."""
    return slipfast.Hopper(LAW_CLASSES[law](p), m=m, eta0=eta0, beta=beta, g=g)


def inside(beta: float, frac: float) -> float:
    """The touchdown angle a fraction ``frac`` of the way across (β − π/2, β)."""
    return beta - math.pi / 2 + frac * (math.pi / 2)


class RecordingBar:
    """Stands in for tqdm: records the bar's total, position and whether it was closed."""

    made: ClassVar[list[RecordingBar]] = []

    def __init__(self, total, unit="it", **kw):
        self.total, self.n, self.closed, self.unit = total, 0, False, unit
        RecordingBar.made.append(self)

    def update(self, k):
        self.n += k

    def close(self):
        self.closed = True
