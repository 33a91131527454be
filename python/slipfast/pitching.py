"""Periodic gaits of the pitching body (d > 0, section 2.3, Figure 5) as data."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
import numpy.typing as npt

from slipfast.status import Status


@dataclass(frozen=True)
class PitchingOrbit:
    """A periodic orbit of the pitching body's map (v, δ, θ, θ̇) ↦ (v, δ, θ, θ̇)′.

    Attributes
    ----------
    points : ndarray, shape (period, 4)
        Its touchdown states (v, δ, θ, θ̇), one per stride in stride order, starting from the
        one of smallest δ, with θ in (−π, π].
    turns : int
        Whole turns of the body over one period: θ returns to itself plus 2π · turns (0 for a
        pitching gait, ±1 for a somersault per period).
    energy : float
        Its total mechanical energy ½ m v² + ½ I θ̇² + m g y_G at touchdown (the potential from
        the ground; see :meth:`Hopper.energy`).
    eigenvalues : ndarray of complex, shape (4,)
        Eigenvalues of the period-n map's exact Jacobian in (v, δ, θ, θ̇), in decreasing
        modulus. One is 1, from energy conservation.
    multipliers : ndarray of complex, shape (3,)
        The other three: eigenvalues of the period-n map restricted to the energy level, in
        (δ, θ, θ̇). They decide stability.

    """

    points: npt.NDArray[np.float64]
    turns: int
    energy: float
    eigenvalues: npt.NDArray[np.complex128]
    multipliers: npt.NDArray[np.complex128]

    @property
    def period(self) -> int:
        """n, the least period."""
        return int(self.points.shape[0])

    @property
    def stable(self) -> bool:
        """Asymptotically stable on its energy level: every multiplier inside the unit circle."""
        return bool(np.all(np.abs(self.multipliers) < 1.0))


@dataclass(frozen=True, repr=False)
class SymmetricWindow:
    """The window a symmetric scan searched, and is certified over.

    Every symmetric gait within the window is bracketed on an adaptively resolved grid. A gait
    is symmetric (section 2.3's "symmetric 1:1 motions") when the body's pitch is 0 or π at the
    flight's apex and as the centre of mass passes over the foot, where also ẏ = 0: flight and
    stance are then each their own mirror image in time. A touchdown after such an apex is
    fixed by δ and the pitch s turned since the apex (half the flight's turning); the scan
    covers both apex pitches and, on an energy level, both touchdown speeds of each (δ, s), in
    the search's domain d |θ̇| < v.

    Attributes
    ----------
    delta : (float, float)
        The touchdown angles searched: the grid's first and last δ, inside (0, β). Below the
        first, gaits accumulate at grazing touchdown and none is promised.
    turns_per_flight : float
        Whole turns of the body per flight searched, either way: |s| ≤ π · turns_per_flight.
    max_multiplier : float
        The multiplier bound: gaits whose multipliers on the energy level all have modulus at
        most this. Larger multipliers vary on scales finer than the halvings reach, so such
        gaits may be missed (they are reported when found, not certified).
    nodes : (int, int)
        The base grid's nodes in δ and in s (the ``scan`` argument).
    halvings : int
        How often a cell is halved at most where the residuals curve, oscillate or fold on it.
    unresolved : int
        Cells where a gait may lie that were still unresolved after the last halving (a fold
        or a curvature finer than the finest cell, or a jump where the stance changes type):
        the promise does not reach into them, and a gait there may be missed. 0: the grid
        was resolved wherever a gait may lie.

    """

    delta: tuple[float, float]
    turns_per_flight: float
    max_multiplier: float
    nodes: tuple[int, int]
    halvings: int
    unresolved: int

    def __repr__(self) -> str:
        def plural(n: float, word: str) -> str:
            return f"{n:g} {word}{'' if n == 1 else 's'}"

        return (
            f"SymmetricWindow(δ in [{self.delta[0]:.6g}, {self.delta[1]:.6g}], at most "
            f"{plural(self.turns_per_flight, 'turn')} per flight either way, multipliers "
            f"|μ| ≤ {self.max_multiplier:g}; base grid {self.nodes[0]} × {self.nodes[1]} "
            f"halved up to {self.halvings} times, {plural(self.unresolved, 'cell')} unresolved)"
        )


@dataclass(frozen=True)
class PitchingFixedPoints:
    """The period-1 gaits of a pitching body found on one level (speed or energy).

    Every symmetric gait within the declared window (``window``: δ range, turns per flight, a
    multiplier bound) is bracketed on an adaptively resolved grid; asymmetric gaits come from
    a multi-start and are not certified. ``source`` says which found each gait and
    ``certified`` which are the window's symmetric gaits.

    Attributes
    ----------
    v, delta, theta, omega : ndarray
        Touchdown state of each gait: speed, angle of the velocity below the horizontal, pitch
        angle in (−π, π] and pitch rate. Ordered by δ, then θ, then θ̇.
    turns : ndarray of int64
        Whole turns of the body per stride (0 unless the body somersaults).
    energy : ndarray
        Total mechanical energy of each gait.
    eigenvalues : ndarray of complex, shape (n, 4)
        Eigenvalues of the map's exact Jacobian at each gait, in decreasing modulus; one is 1.
    multipliers : ndarray of complex, shape (n, 3)
        Eigenvalues of the map on the gait's energy level: the other three.
    source : ndarray of str
        ``"symmetric scan"`` for a gait reached from the scan's brackets (whether or not the
        multi-start reached it too), ``"multi-start"`` for one reached only from the
        multi-start's starts (point-mass gaits with pitch rates, touchdowns at rest, ``guess``).
    certified : ndarray of bool
        From the scan and a symmetric gait inside ``window`` (apex pitch 0 or π, δ, turns per
        flight and multipliers within its bounds): the window's symmetric gaits, of which
        none is missed but in its unresolved cells.
    window : SymmetricWindow or None
        What the symmetric scan searched; None when it was off (``scan=0``): nothing is
        certified then.

    """

    v: npt.NDArray[np.float64]
    delta: npt.NDArray[np.float64]
    theta: npt.NDArray[np.float64]
    omega: npt.NDArray[np.float64]
    turns: npt.NDArray[np.int64]
    energy: npt.NDArray[np.float64]
    eigenvalues: npt.NDArray[np.complex128]
    multipliers: npt.NDArray[np.complex128]
    source: npt.NDArray[np.str_]
    certified: npt.NDArray[np.bool_]
    window: SymmetricWindow | None

    @property
    def stable(self) -> npt.NDArray[np.bool_]:
        """Asymptotically stable on the energy level: all three multipliers inside the circle."""
        return np.asarray(np.all(np.abs(self.multipliers) < 1.0, axis=-1), dtype=np.bool_)

    @property
    def states(self) -> npt.NDArray[np.float64]:
        """The touchdown states (v, δ, θ, θ̇) as rows, shape (n, 4)."""
        return np.stack([self.v, self.delta, self.theta, self.omega], axis=-1)

    def __len__(self) -> int:
        return int(self.delta.size)

    def orbit(self, i: int) -> PitchingOrbit:
        """Gait ``i`` as a period-1 :class:`PitchingOrbit`."""
        return PitchingOrbit(
            self.states[i : i + 1].copy(),
            int(self.turns[i]),
            float(self.energy[i]),
            self.eigenvalues[i].copy(),
            self.multipliers[i].copy(),
        )


def _complex(pairs: Sequence[tuple[float, float]]) -> npt.NDArray[np.complex128]:
    a = np.asarray(pairs, dtype=np.float64).reshape(-1, 2)
    return np.asarray(a[:, 0] + 1j * a[:, 1], dtype=np.complex128)


def orbits_from_core(raw: Sequence[Any]) -> list[PitchingOrbit]:
    """Orbits from the core's (points, turns, energy, eigenvalues, multipliers) tuples."""
    return [
        PitchingOrbit(
            np.asarray(points, dtype=np.float64).reshape(-1, 4),
            int(turns),
            float(energy),
            _complex(eig),
            _complex(mult),
        )
        for points, turns, energy, eig, mult in raw
    ]


def window_from_core(raw: Any) -> SymmetricWindow | None:
    """The scan's window from the core's tuple (None without a scan)."""
    if raw is None:
        return None
    (lo, hi), turns, bound, (n_delta, n_s), halvings, unresolved = raw
    return SymmetricWindow(
        (float(lo), float(hi)),
        float(turns),
        float(bound),
        (int(n_delta), int(n_s)),
        int(halvings),
        int(unresolved),
    )


def fixed_points_from_core(raw: Any) -> PitchingFixedPoints:
    """Period-1 gaits from the core's ((orbit, source, certified) tuples, window)."""
    gaits, window = raw
    orbits = orbits_from_core([g[0] for g in gaits])
    states = np.array([o.points[0] for o in orbits], dtype=np.float64).reshape(-1, 4)
    return PitchingFixedPoints(
        v=states[:, 0].copy(),
        delta=states[:, 1].copy(),
        theta=states[:, 2].copy(),
        omega=states[:, 3].copy(),
        turns=np.array([o.turns for o in orbits], dtype=np.int64),
        energy=np.array([o.energy for o in orbits], dtype=np.float64),
        eigenvalues=np.array([o.eigenvalues for o in orbits], dtype=np.complex128).reshape(-1, 4),
        multipliers=np.array([o.multipliers for o in orbits], dtype=np.complex128).reshape(-1, 3),
        source=np.array([g[1] for g in gaits], dtype="U14"),
        certified=np.array([g[2] for g in gaits], dtype=np.bool_),
        window=window_from_core(window),
    )


PitchingBifurcationKind = Literal["saddle-node", "period-doubling", "torus"]


@dataclass(frozen=True)
class PitchingBifurcation:
    """A located bifurcation on a branch of pitching gaits.

    Attributes
    ----------
    kind : {"saddle-node", "period-doubling", "torus"}
        A multiplier on the energy level passes through 1 (the gaits fold in energy) or −1
        (a period-2 orbit is born), or a complex pair crosses the unit circle (a torus, or
        Neimark–Sacker, bifurcation: quasi-periodic pitching motions are born).
    p : float
        The parameter's value there.
    state : ndarray, shape (4,)
        The gait's touchdown state (v, δ, θ, θ̇) there.
    multipliers : ndarray of complex, shape (3,)
        Its multipliers there.

    """

    kind: PitchingBifurcationKind
    p: float
    state: npt.NDArray[np.float64]
    multipliers: npt.NDArray[np.complex128]


@dataclass(frozen=True)
class PitchingBranchEnd:
    """Why a branch of pitching gaits ends where it does.

    Attributes
    ----------
    reason : str
        ``"bound"``: the parameter range ends; ``"undefined"``: the map is undefined next to
        the branch (``status`` says why); ``"invalid-parameter"``: the parameter leaves its
        valid range; ``"no-convergence"``: the corrector stopped converging;
        ``"max-points"``: the branch has ``max_points``.
    status : Status
        The map's status for ``"undefined"``, ``Status.OK`` otherwise.
    p : float
        The parameter at the branch's first or last point.

    """

    reason: str
    status: Status
    p: float


@dataclass(frozen=True)
class PitchingBranch:
    """A branch of period-1 pitching gaits, ordered along its arclength.

    Attributes
    ----------
    parameter : str
        What it was continued in.
    p : ndarray
        The parameter at each point.
    states : ndarray, shape (n, 4)
        The gaits' touchdown states (v, δ, θ, θ̇), θ in (−π, π].
    multipliers : ndarray of complex, shape (n, 3)
        Their multipliers on the energy level, in decreasing modulus.
    bifurcations : list of PitchingBifurcation
        Located on the way, in branch order.
    ends : tuple of PitchingBranchEnd
        Why the branch ends before its first point and after its last.

    """

    parameter: str
    p: npt.NDArray[np.float64]
    states: npt.NDArray[np.float64]
    multipliers: npt.NDArray[np.complex128]
    bifurcations: list[PitchingBifurcation]
    ends: tuple[PitchingBranchEnd, PitchingBranchEnd]

    @property
    def stable(self) -> npt.NDArray[np.bool_]:
        """Asymptotically stable on the energy level at each point."""
        return np.asarray(np.all(np.abs(self.multipliers) < 1.0, axis=-1), dtype=np.bool_)

    def __len__(self) -> int:
        return int(self.p.size)


def branch_from_core(parameter: str, raw: Any) -> PitchingBranch:
    """A branch from the core's (points, bifurcations, ends) tuple."""
    points, special, ends = raw
    return PitchingBranch(
        parameter=parameter,
        p=np.array([pt[0] for pt in points], dtype=np.float64),
        states=np.array([pt[1] for pt in points], dtype=np.float64).reshape(-1, 4),
        multipliers=np.array([_complex(pt[2]) for pt in points], dtype=np.complex128).reshape(
            -1, 3
        ),
        bifurcations=[
            PitchingBifurcation(
                kind, float(pt[0]), np.asarray(pt[1], dtype=np.float64), _complex(pt[2])
            )
            for kind, pt in special
        ],
        ends=(
            PitchingBranchEnd(ends[0][0], Status(ends[0][1]), float(ends[0][2])),
            PitchingBranchEnd(ends[1][0], Status(ends[1][1]), float(ends[1][2])),
        ),
    )
