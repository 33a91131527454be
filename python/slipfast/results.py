"""Result types of the maps: arrays (or scalars) plus a status per point."""

from __future__ import annotations

from dataclasses import dataclass, field, fields
from typing import Any, cast

import numpy as np
import numpy.typing as npt

from slipfast.status import Status

FloatOrArray = float | npt.NDArray[np.float64]
StatusOrArray = Status | npt.NDArray[np.int8]

_NAMES = np.array([s.name for s in Status])


def status_names(status: Any) -> str | npt.NDArray[np.str_]:
    """The names of status codes: a ``str`` for one status, else an array of the same shape.

    A code that is no :class:`Status` (only a hand-made result has one) is named by its number.
    """
    if not isinstance(status, np.ndarray):
        try:
            return Status(status).name
        except ValueError:
            return str(status)
    codes = status.astype(np.int64, copy=False).reshape(-1)
    known = (codes >= 0) & (codes < _NAMES.size)
    names: npt.NDArray[np.str_] = _NAMES[np.where(known, codes, 0)]
    if not np.all(known):
        names[~known] = codes[~known].astype(str)
    return names.reshape(status.shape)


def status_repr(status: Any) -> str:
    """A status for a ``repr``, by name.

    Arrays past numpy's print threshold (1000 elements by default) get a count per name
    instead, so that a huge batch's ``repr`` stays short.
    """
    if not isinstance(status, np.ndarray):
        return repr(status)
    if status.size <= np.get_printoptions()["threshold"]:
        names = np.asarray(status_names(status))
        return np.array2string(names, separator=", ", formatter={"all": str})
    # One comparison per code: no copy of the array wider than its bool mask.
    counts = [(int(np.count_nonzero(status == s)), s.name) for s in Status]
    other = status.size - sum(n for n, _ in counts)
    parts = [f"{n:,} {name}" for n, name in counts if n]
    if other:
        parts.append(f"{other:,} with other codes")
    return f"<shape {status.shape}: {', '.join(parts)}>"


class ReadableStatus:
    """The statuses of a result by name: :attr:`status_names`, and a ``repr`` that uses them.

    A mixin of the (frozen) result dataclasses that have a ``status`` field, declared with
    ``repr=False`` so that its ``__repr__`` is kept; fields that are None are left out.
    """

    status: Any

    @property
    def status_names(self) -> str | npt.NDArray[np.str_]:
        """The status by name: ``"OK"``, ``"STUMBLE"``, ...

        A ``str`` for a scalar result, a numpy array of ``str`` of the status's shape for a
        batch.
        """
        return status_names(self.status)

    def __repr__(self) -> str:
        parts = []
        for f in fields(cast(Any, self)):
            value = getattr(self, f.name)
            if not f.repr or (value is None and f.default is None):
                continue
            text = status_repr(value) if f.name == "status" else repr(value)
            parts.append(f"{f.name}={text}")
        return f"{type(self).__name__}({', '.join(parts)})"


@dataclass(frozen=True, repr=False)
class StanceResult(ReadableStatus):
    """The liftoff state of a stance, the stance map P_st of (2.18).

    Attributes
    ----------
    v_lo : float or ndarray
        Liftoff speed v_LO (2.14).
    delta_lo : float or ndarray
        Liftoff angle δ_LO above the horizontal (2.16).
    sweep : float or ndarray
        The leg's sweep angle Δψ (2.10).
    status : Status or ndarray of int8
        ``Status.OK`` where the stance is defined; the reason otherwise (values are then NaN,
        except that ``sweep`` and ``delta_lo`` stay defined for ``NO_LIFTOFF_ENERGY`` and
        ``REVERSAL``).
    dsweep : float or ndarray or None
        ∂Δψ/∂δ, exact, when requested with ``derivative=True``.
    t_stance : float or ndarray or None
        Stance duration, for ``stance="gravity"``.

    """

    v_lo: FloatOrArray
    delta_lo: FloatOrArray
    sweep: FloatOrArray
    status: StatusOrArray
    dsweep: FloatOrArray | None = None
    t_stance: FloatOrArray | None = None

    @property
    def ok(self) -> bool | npt.NDArray[np.bool_]:
        """Where the stance is defined."""
        return _ok(self.status)


@dataclass(frozen=True, repr=False)
class MapResult(ReadableStatus):
    """One touchdown-to-touchdown step of the return map P (2.20).

    Attributes
    ----------
    v : float or ndarray
        Next touchdown speed v_{n+1} (equal to v_n: energy is conserved).
    delta : float or ndarray
        Next touchdown angle δ_{n+1} below the horizontal.
    status : Status or ndarray of int8
        ``Status.OK`` where the step is defined; the reason otherwise (``v`` and ``delta`` are
        then NaN).
    v_lo, delta_lo, sweep : float or ndarray
        The liftoff state of the stance that led there (see :class:`StanceResult`).
    ddelta : float or ndarray or None
        dδ_{n+1}/dδ_n, exact, when requested with ``derivative=True``. At a fixed point it is
        the stability eigenvalue λ₂ of (2.24).
    dsweep : float or ndarray or None
        ∂Δψ/∂δ_n, exact, when requested with ``derivative=True``.
    theta, omega : float or ndarray or None
        Next touchdown pitch angle θ_{n+1} and rate θ̇_{n+1} (pitching hoppers, d > 0).
    t_stance, t_flight : float or ndarray or None
        Stance and flight durations (``stance="gravity"``).
    jacobian : ndarray or None
        The exact Jacobian of the map (``stance="gravity"`` with ``derivative=True``), shape
        ``(..., D, D)``: rows the next state, columns the current one, the state being (v, δ)
        for d = 0 and (v, δ, θ, θ̇) for d > 0. Energy conservation makes one eigenvalue 1 at a
        fixed point; see :attr:`eigenvalues`.
    evaluations : int or ndarray of uint64 or None
        Right-hand-side evaluations of the stance integration (``stance="gravity"``), the
        cost measure of the benchmarks.

    """

    v: FloatOrArray
    delta: FloatOrArray
    status: StatusOrArray
    v_lo: FloatOrArray
    delta_lo: FloatOrArray
    sweep: FloatOrArray
    ddelta: FloatOrArray | None = None
    dsweep: FloatOrArray | None = None
    theta: FloatOrArray | None = None
    omega: FloatOrArray | None = None
    t_stance: FloatOrArray | None = None
    t_flight: FloatOrArray | None = None
    jacobian: npt.NDArray[np.float64] | None = None
    evaluations: int | npt.NDArray[np.uint64] | None = None

    @property
    def eigenvalues(self) -> npt.NDArray[np.complex128] | None:
        """Eigenvalues of :attr:`jacobian` (NaN where the step is undefined), or None.

        Meaningful as stability multipliers at a fixed point of the map.
        """
        if self.jacobian is None:
            return None
        j = np.asarray(self.jacobian)
        out = np.full(j.shape[:-1], np.nan, dtype=np.complex128)
        good = np.all(np.isfinite(j), axis=(-2, -1))
        if np.any(good):
            out[good] = np.linalg.eigvals(j[good])
        return out

    @property
    def ok(self) -> bool | npt.NDArray[np.bool_]:
        """Where the step is defined."""
        return _ok(self.status)

    @property
    def liftoff(self) -> StanceResult:
        """The liftoff state of the stance (a stumble happens later, in the flight)."""
        status: StatusOrArray
        if isinstance(self.status, np.ndarray):
            status = np.where(self.status == Status.STUMBLE, Status.OK, self.status).astype(np.int8)
        else:
            status = Status.OK if self.status == Status.STUMBLE else self.status
        return StanceResult(
            v_lo=self.v_lo,
            delta_lo=self.delta_lo,
            sweep=self.sweep,
            status=status,
            dsweep=self.dsweep,
            t_stance=self.t_stance,
        )


def _ok(status: Any) -> bool | npt.NDArray[np.bool_]:
    if isinstance(status, np.ndarray):
        return np.asarray(status == Status.OK, dtype=np.bool_)
    return bool(status == Status.OK)


@dataclass(frozen=True)
class FixedPoints:
    """The period-1 gaits of a map at one speed (section 2.1.5).

    Attributes
    ----------
    v : float
        The speed v̄.
    delta : ndarray
        Touchdown angles δ̄ of the fixed points, increasing, in (0, β).
    multiplier : ndarray
        Stability multipliers λ = ∂P/∂δ at δ̄ (λ₂ of (2.24); the other eigenvalue is 1, from
        energy conservation), exact.
    stable : ndarray of bool
        |λ| < 1.

    """

    v: float
    delta: npt.NDArray[np.float64]
    multiplier: npt.NDArray[np.float64]

    @property
    def stable(self) -> npt.NDArray[np.bool_]:
        """Asymptotically stable fixed points: |λ| < 1."""
        return np.asarray(np.abs(self.multiplier) < 1.0, dtype=np.bool_)

    def __len__(self) -> int:
        return int(self.delta.size)


@dataclass(frozen=True, repr=False)
class LyapunovResult(ReadableStatus):
    """Lyapunov exponents (3.1) of the one-dimensional map, one per starting point.

    Attributes
    ----------
    exponent : float or ndarray
        λ_K (NaN where the orbit left the map's domain).
    iterations : int or ndarray
        K, the iterations summed: where the rule (3.2) stopped, N̄, or where the orbit ended.
    status : Status or ndarray of int8
        ``Status.OK``, or why the orbit ended (``STUMBLE`` into the gap, ``REVERSAL``, ...).
    inputs, attrs : dict
        What the sweep was computed from: the broadcast inputs (``v``, ``delta0``) and the
        hopper's parameters, stance and tolerances; see :meth:`to_dataset`.

    """

    exponent: FloatOrArray
    iterations: int | npt.NDArray[np.uint64]
    status: StatusOrArray
    inputs: dict[str, Any] = field(default_factory=dict, repr=False, compare=False)
    attrs: dict[str, Any] = field(default_factory=dict, repr=False, compare=False)

    @property
    def chaotic(self) -> bool | npt.NDArray[np.bool_]:
        """Where the exponent is positive."""
        e = np.asarray(self.exponent)
        out = np.asarray(np.nan_to_num(e, nan=-np.inf) > 0.0)
        return bool(out) if out.ndim == 0 else out

    def to_dataset(self) -> Any:
        """The exponents as an ``xarray.Dataset`` (see :mod:`slipfast.labelled`; needs xarray).

        Dimensions ``v`` (and ``delta0`` for a grid of starts); variables ``exponent``,
        ``iterations``, ``status``; attributes: the hopper, the stance, ``n_max``, ``tol``.
        """
        from slipfast.labelled import finish, grid, variable

        shape = np.shape(self.exponent)
        dims, coords = grid(self.inputs, shape)
        data = {
            "exponent": variable(dims, self.exponent, long_name="Lyapunov exponent (3.1)"),
            "iterations": variable(dims, self.iterations, long_name="iterations K summed"),
            "status": variable(dims, np.asarray(self.status, dtype=np.int8)),
        }
        return finish(coords, data, self.attrs)


@dataclass(frozen=True, repr=False)
class Basins(ReadableStatus):
    """Where each start (v̄, δ0) goes under the return map (Figure 13).

    Attributes
    ----------
    period : ndarray of uint32
        The period k of the orbit a start settled on; 0 if it did not settle within the stride
        bound or left the map's domain.
    status : ndarray of int8
        ``Status.OK`` while the orbit stayed in the domain; else why it left (``STUMBLE``,
        ``REVERSAL``, ``TOUCHDOWN_OUT_OF_RANGE``, ...).
    strides : ndarray of uint32
        Strides taken to settle, to fail, or the bound.
    delta : ndarray
        The smallest δ of the settled orbit (NaN otherwise): tells apart coexisting attractors.
    inputs, attrs : dict
        What the sweep was computed from: the broadcast inputs (``v``, ``delta0``) and the
        hopper's parameters, stance and tolerances; see :meth:`to_dataset`.

    """

    period: npt.NDArray[np.uint32]
    status: npt.NDArray[np.int8]
    strides: npt.NDArray[np.uint32]
    delta: npt.NDArray[np.float64]
    inputs: dict[str, Any] = field(default_factory=dict, repr=False, compare=False)
    attrs: dict[str, Any] = field(default_factory=dict, repr=False, compare=False)

    def to_dataset(self) -> Any:
        """The basins as an ``xarray.Dataset`` (see :mod:`slipfast.labelled`; needs xarray).

        Dimensions ``v`` and ``delta0`` for a grid of starts; variables ``period``,
        ``status``, ``strides``, ``delta`` (the settled orbit's smallest δ); attributes: the
        hopper, the stance, ``n_max``, ``k_max``, ``tol``.
        """
        from slipfast.labelled import finish, grid, variable

        dims, coords = grid(self.inputs, self.period.shape)
        data = {
            "period": variable(dims, self.period, long_name="period of the settled orbit"),
            "status": variable(dims, self.status),
            "strides": variable(dims, self.strides),
            "delta": variable(dims, self.delta, long_name="smallest delta of the orbit"),
        }
        return finish(coords, data, self.attrs)

    @property
    def settled(self) -> npt.NDArray[np.bool_]:
        """Starts that settled on a periodic orbit."""
        return np.asarray(self.period > 0)

    @property
    def undecided(self) -> npt.NDArray[np.bool_]:
        """Starts still in the domain but not periodic after the stride bound (chaos, slow)."""
        return np.asarray((self.period == 0) & (self.status == Status.OK))


@dataclass(frozen=True)
class Orbit:
    """A periodic orbit of the return map at one speed (a period-n gait).

    Attributes
    ----------
    points : ndarray
        Its touchdown angles δ₁, …, δₙ in stride order, starting from the smallest.
    multiplier : float
        (Pⁿ)′ = ∏ P′(δᵢ), exact.

    """

    points: npt.NDArray[np.float64]
    multiplier: float

    @property
    def period(self) -> int:
        """n, the least period."""
        return int(self.points.size)

    @property
    def stable(self) -> bool:
        """|(Pⁿ)′| < 1."""
        return bool(abs(self.multiplier) < 1.0)
