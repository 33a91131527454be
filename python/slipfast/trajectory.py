"""Simulated runs: dense samples of the hybrid motion and its touchdown and liftoff events."""

from __future__ import annotations

import enum
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from slipfast.status import Status

Array = npt.NDArray[np.float64]


class Phase(enum.IntEnum):
    """The phase of a sample (or the phase an event enters)."""

    FLIGHT = 0
    """Ballistic flight (2.5)."""
    STANCE = 1
    """Stance on the foot."""


@dataclass(frozen=True)
class Samples:
    """Samples (or events) of a run, one entry per time, in the world frame.

    The ground is y = 0 and the first foot is at x = 0. Stance quantities (``zeta``, ``psi``,
    ``zeta_dot``, ``psi_dot``, ``eta``) are NaN in flight.

    Attributes
    ----------
    t : ndarray
        Time since the first touchdown.
    stride : ndarray of uint32
        Stride number (a stride is a stance and the flight after it).
    phase : ndarray of uint8
        :class:`Phase` of each sample; for events, the phase entered.
    x, y, theta, vx, vy, omega : ndarray
        Centre of mass, pitch angle θ (counter-clockwise) and their rates.
    foot : ndarray
        The foot's x in stance, NaN in flight.

    """

    t: Array
    stride: npt.NDArray[np.uint32]
    phase: npt.NDArray[np.uint8]
    x: Array
    y: Array
    theta: Array
    vx: Array
    vy: Array
    omega: Array
    foot: Array
    d: float

    @property
    def hip_x(self) -> Array:
        """The hip's x, H = G + d (−sin θ, cos θ) (2.1)."""
        return self.x - self.d * np.sin(self.theta)

    @property
    def hip_y(self) -> Array:
        """The hip's height."""
        return self.y + self.d * np.cos(self.theta)

    @property
    def zeta(self) -> Array:
        """Distance ζ from the foot to the centre of mass (stance)."""
        return np.hypot(self.x - self.foot, self.y)

    @property
    def psi(self) -> Array:
        """Angle ψ of the foot–centre-of-mass ray from the upward vertical, clockwise."""
        return np.arctan2(self.x - self.foot, self.y)

    @property
    def zeta_dot(self) -> Array:
        """ζ̇ (stance): the radial velocity of the centre of mass about the foot."""
        return ((self.x - self.foot) * self.vx + self.y * self.vy) / self.zeta

    @property
    def psi_dot(self) -> Array:
        """ψ̇ (stance)."""
        return (self.y * self.vx - (self.x - self.foot) * self.vy) / self.zeta**2

    @property
    def eta(self) -> Array:
        """Leg length η, foot to hip (2.1) (stance)."""
        return np.hypot(self.hip_x - self.foot, self.hip_y)

    @property
    def speed(self) -> Array:
        """Speed of the centre of mass."""
        return np.hypot(self.vx, self.vy)

    def __len__(self) -> int:
        return int(self.t.size)

    def select(self, mask: npt.NDArray[np.bool_]) -> Samples:
        """The samples where ``mask`` holds (for instance ``run.samples.phase == Phase.STANCE``)."""
        cut = {name: getattr(self, name)[mask] for name in _COLUMNS}
        return Samples(**cut, d=self.d)


_COLUMNS = ("t", "stride", "phase", "x", "y", "theta", "vx", "vy", "omega", "foot")


@dataclass(frozen=True)
class Trajectory:
    """A simulated run of :meth:`slipfast.Hopper.simulate`.

    Attributes
    ----------
    samples : Samples
        Dense samples, each phase from its start to its end.
    events : Samples
        Touchdowns (``phase == Phase.STANCE``) and liftoffs (``Phase.FLIGHT``), in time order.
    touchdown_v, touchdown_delta, touchdown_theta, touchdown_omega : ndarray
        The touchdown states met, the first included: the iterates of the return map.
    status : Status
        ``Status.OK`` when every stride was completed; otherwise why the run stopped (the
        samples then run up to the failure: the fall, or the hip reaching the ground after a
        stumble).
    units : {"SI", "nondimensional"}
        The hopper's units (see :class:`~slipfast.Hopper`): SI, or lengths in η0 and times in
        t0 = η0/v0.

    """

    samples: Samples
    events: Samples
    touchdown_v: Array
    touchdown_delta: Array
    touchdown_theta: Array
    touchdown_omega: Array
    status: Status
    units: str = "SI"

    @property
    def strides(self) -> int:
        """Number of strides completed (touchdown to touchdown)."""
        return int(self.touchdown_v.size) - 1

    def stance(self, stride: int) -> Samples:
        """The samples of one stance phase."""
        s = self.samples
        return s.select((s.stride == stride) & (s.phase == Phase.STANCE))

    def flight(self, stride: int) -> Samples:
        """The samples of one flight phase."""
        s = self.samples
        return s.select((s.stride == stride) & (s.phase == Phase.FLIGHT))


def from_core(raw: dict[str, Any], d: float, units: str = "SI") -> Trajectory:
    """Build a :class:`Trajectory` from the extension's dict."""

    def samples(cols: dict[str, Any]) -> Samples:
        return Samples(**{name: cols[name] for name in _COLUMNS}, d=d)

    tds = raw["touchdowns"]
    return Trajectory(
        samples=samples(raw["samples"]),
        events=samples(raw["events"]),
        touchdown_v=tds["v"],
        touchdown_delta=tds["delta"],
        touchdown_theta=tds["theta"],
        touchdown_omega=tds["omega"],
        status=Status(raw["status"]),
        units=units,
    )


__all__ = ["Phase", "Samples", "Trajectory"]
