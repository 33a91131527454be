"""The maps behind :class:`slipfast.Hopper`: sweep angle, turning point, stance and return maps.

The stance and return maps are gravity-free or exact, at one point or over a batch.

A call is scalar when every state input is a plain number: it skips numpy, returns scalars,
and raises where its touchdown enters no stance; a batch marks such points with their status.
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterator
from typing import Any, TypeGuard

import numpy as np
import numpy.typing as npt

from slipfast import _core as _ext
from slipfast._cluster import Points, run
from slipfast._hopper_view import HopperView
from slipfast._lazy import Layout, blockwise, is_lazy
from slipfast._options import (
    DEFAULT_ATOL,
    DEFAULT_MAX_STEPS,
    DEFAULT_METHOD,
    DEFAULT_RTOL,
    integrator,
    stance_of,
    threads,
)
from slipfast._validate import (
    broadcast_points,
    flag,
    progress_flag,
    real_parameter,
    show,
    thread_count,
)
from slipfast.exceptions import InvalidParameterError
from slipfast.results import MapResult, StanceResult
from slipfast.status import Status

ArrayLike = float | npt.ArrayLike
FloatOrArray = float | npt.NDArray[np.float64]
State = tuple[ArrayLike, ArrayLike, ArrayLike | None, ArrayLike | None]
Settings = tuple[Any, Any, Any, Any]


def is_scalar(x: object) -> TypeGuard[float]:
    """A plain real number (not a bool), taking the fast path that skips numpy."""
    return isinstance(x, float | int) and not isinstance(x, bool)


def shaped(values: npt.NDArray[np.float64], shape: tuple[int, ...], scalar: bool) -> FloatOrArray:
    """A batch's column in the inputs' shape, or its one value for a scalar call."""
    if scalar:
        return float(values[0])
    return values.reshape(shape)


def statuses(
    codes: npt.NDArray[np.int8], shape: tuple[int, ...], scalar: bool
) -> Status | npt.NDArray[np.int8]:
    """A batch's status codes in the inputs' shape, or its one :class:`Status`."""
    if scalar:
        return Status(int(codes[0]))
    return codes.reshape(shape)


def sweep_angle(
    hopper: HopperView,
    v: ArrayLike,
    delta: ArrayLike,
    derivative: Any,
    n_threads: Any,
    progress: Any,
    client: Any = None,
) -> FloatOrArray | tuple[FloatOrArray, FloatOrArray]:
    """Δψ(v, δ), and ∂Δψ/∂δ when ``derivative``: see :meth:`slipfast.Hopper.sweep_angle`."""
    derivative = flag("derivative", derivative)
    if is_scalar(v) and is_scalar(delta):
        thread_count(n_threads)
        progress_flag(progress)
        vs, ds = real_parameter("v", v), real_parameter("delta", delta)
        with closed_range(hopper, ds):
            x, dx = hopper._core.sweep_angle_scalar(vs, ds, derivative)
        return (x, dx) if derivative else x
    progress_flag(progress)
    if is_lazy(v, delta):
        return lazy_sweep_angle(hopper, v, delta, derivative, n_threads)  # type: ignore[no-any-return]
    shape, scalar, (vf, df) = broadcast_points(v=v, delta=delta)
    opts = threads(n_threads)
    with closed_range(hopper, df):
        values, derivs = run(
            client, hopper, "sweep_angle", (Points(vf), Points(df), derivative), opts, progress
        )
    out = shaped(values, shape, scalar)
    if derivs is not None:
        return out, shaped(derivs, shape, scalar)
    return out


def turning_point(
    hopper: HopperView, v: ArrayLike, delta: ArrayLike, n_threads: Any, progress: Any
) -> FloatOrArray:
    """ζ_b(v, δ): see :meth:`slipfast.Hopper.turning_point`."""
    if is_scalar(v) and is_scalar(delta):
        thread_count(n_threads)
        progress_flag(progress)
        vs, ds = real_parameter("v", v), real_parameter("delta", delta)
        with closed_range(hopper, ds):
            return hopper._core.turning_point_scalar(vs, ds)
    progress_flag(progress)
    shape, scalar, (vf, df) = broadcast_points(v=v, delta=delta)
    with closed_range(hopper, df):
        values = run(None, hopper, "turning_point", (Points(vf), Points(df)), threads(n_threads),
                     progress)  # fmt: skip
    return shaped(values, shape, scalar)


@contextlib.contextmanager
def closed_range(hopper: HopperView, delta: float | npt.NDArray[np.float64]) -> Iterator[None]:
    """Restate the core's refusal of an angle outside [β − π/2, β] with the range's values.

    Where an angle is outside the range (NaN is not: it gives NaN) the error names it with
    the range; any other error of the core (a bad speed) stands.
    """
    try:
        yield
    except InvalidParameterError:
        d = np.asarray(delta, dtype=np.float64)
        lo, hi = hopper.touchdown_range
        outside = ~np.isnan(d) & ~((d >= lo) & (d <= hi))
        if not np.any(outside):
            raise
        bad = float(d[outside].flat[0])
        raise InvalidParameterError(
            f"delta must lie in [β − π/2, β] = [{show(lo)}, {show(hi)}] rad; got {show(bad)}"
        ) from None


def stance_map(
    hopper: HopperView,
    state: State,
    stance: str | None,
    derivative: bool,
    settings: Settings,
    n_threads: int | None,
    progress: bool | None,
    client: Any = None,
) -> StanceResult:
    """The stance map: see :meth:`slipfast.Hopper.stance_map`."""
    r = evaluate(hopper, "stance", state, stance, derivative, settings, n_threads, progress, client)
    return StanceResult(
        r["v_lo"], r["delta_lo"], r["sweep"], r["status"], r.get("dsweep"), r.get("t_stance")
    )


def return_map(
    hopper: HopperView,
    state: State,
    stance: str | None,
    derivative: bool,
    settings: Settings,
    n_threads: int | None,
    progress: bool | None,
    client: Any = None,
) -> MapResult:
    """The return map: see :meth:`slipfast.Hopper.return_map`."""
    r = evaluate(hopper, "return", state, stance, derivative, settings, n_threads, progress, client)
    return MapResult(
        r["v"],
        r["delta"],
        r["status"],
        r["v_lo"],
        r["delta_lo"],
        r["sweep"],
        r.get("ddelta"),
        r.get("dsweep"),
        theta=r.get("theta"),
        omega=r.get("omega"),
        t_stance=r.get("t_stance"),
        t_flight=r.get("t_flight"),
        jacobian=r.get("jacobian"),
        evaluations=r.get("evaluations"),
    )


def evaluate(
    hopper: HopperView,
    stage: str,
    state: State,
    stance: str | None,
    derivative: bool,
    settings: Settings,
    n_threads: int | None,
    progress: bool | None,
    client: Any = None,
) -> dict[str, Any]:
    """Run one of the core's maps; scalars for scalar inputs, arrays otherwise.

    A scalar call whose touchdown enters no stance raises (a batch marks the point).
    """
    stance = stance_of(hopper, stance)
    n = thread_count(n_threads)
    derivative = flag("derivative", derivative)
    progress_flag(progress)
    v, delta, theta, omega = state
    if (theta is not None or omega is not None) and not hopper.pitching:
        raise InvalidParameterError(
            "theta and omega are the pitch state of a pitching hopper (d > 0); "
            "this hopper has d = 0"
        )
    if stance == "gravity":
        out = _exact(hopper, stage, state, derivative, settings, n, progress, client)
    elif hopper.pitching:
        raise InvalidParameterError(
            "the gravity-free map of section 2.1 needs d = 0 (the hip at the centre of "
            "mass); use stance='gravity' for a pitching hopper"
        )
    else:
        out = _gravity_free(hopper, stage, v, delta, derivative, n, progress, client)
    if out["status"] is Status.TOUCHDOWN_OUT_OF_RANGE:  # a Status, not an array: scalar
        raise out_of_range(hopper, v, delta, theta, omega)
    return out


def _gravity_free(
    hopper: HopperView,
    stage: str,
    v: ArrayLike,
    delta: ArrayLike,
    derivative: bool,
    n_threads: int | None,
    progress: bool | None,
    client: Any,
) -> dict[str, Any]:
    names = ("status", "v", "delta", "v_lo", "delta_lo", "sweep")
    if is_scalar(v) and is_scalar(delta):
        values8 = hopper._core.gravity_free_scalar(
            stage, real_parameter("v", v), real_parameter("delta", delta), derivative
        )
        out: dict[str, Any] = dict(zip((*names, "ddelta", "dsweep"), values8, strict=True))
        out["status"] = Status(int(values8[0]))
        if not derivative:
            out.pop("ddelta", None)
            out.pop("dsweep", None)
        return out
    if is_lazy(v, delta):
        return lazy_evaluate(hopper, stage, (v, delta, None, None), "gravity-free", derivative,
                             (DEFAULT_RTOL, DEFAULT_ATOL, DEFAULT_MAX_STEPS, DEFAULT_METHOD),
                             n_threads)  # fmt: skip
    shape, scalar, (vf, df) = broadcast_points(v=v, delta=delta)
    raw = run(
        client, hopper, "gravity_free", (stage, Points(vf), Points(df), derivative),
        threads(n_threads), progress,
    )  # fmt: skip
    out = {name: shaped(arr, shape, scalar) for name, arr in raw.items() if name != "status"}
    out["status"] = statuses(raw["status"], shape, scalar)
    return out


def _exact(
    hopper: HopperView,
    stage: str,
    state: State,
    derivative: bool,
    settings: Settings,
    n_threads: int | None,
    progress: bool | None,
    client: Any,
) -> dict[str, Any]:
    """The exact maps (stance integrated with gravity) for d = 0 and d > 0."""
    checked = integrator(*settings)
    v, delta, theta, omega = state
    pitching = hopper.pitching
    dim = 4 if pitching else 2
    if pitching:
        theta = 0.0 if theta is None else theta
        omega = 0.0 if omega is None else omega
    given = [x for x in (theta, omega) if x is not None]
    if is_scalar(v) and is_scalar(delta) and all(is_scalar(x) for x in given):
        th = real_parameter("theta", theta) if is_scalar(theta) else None
        om = real_parameter("omega", omega) if is_scalar(omega) else None
        status, nxt, lift, times, evals, jac, dlift = hopper._core.exact_scalar(
            stage,
            real_parameter("v", v),
            real_parameter("delta", delta),
            th,
            om,
            derivative,
            _ext.Options("gravity", *checked),
        )
        out: dict[str, Any] = {"status": Status(status)}
        out.update(zip(("v", "delta"), nxt[:2], strict=True))
        if pitching:
            out.update(zip(("theta", "omega"), nxt[2:], strict=True))
        out.update(zip(("v_lo", "delta_lo", "sweep"), lift, strict=True))
        out.update(zip(("t_stance", "t_flight"), times, strict=True))
        out["evaluations"] = evals
        if derivative:
            j = np.asarray(jac, dtype=np.float64).reshape(dim, dim)
            dl = np.asarray(dlift, dtype=np.float64).reshape(3, dim)
            out.update(jacobian=j, ddelta=float(j[1, 1]), dsweep=float(dl[2, 1]))
        return out
    if is_lazy(v, delta, theta, omega):
        return lazy_evaluate(hopper, stage, state, "gravity", derivative, settings, n_threads)
    named: dict[str, Any] = {"v": v, "delta": delta}
    if pitching:
        named.update(theta=theta, omega=omega)
    shape, scalar, flat = broadcast_points(**named)
    th_f, om_f = (Points(flat[2]), Points(flat[3])) if pitching else (None, None)
    opts = _ext.Options("gravity", *checked, n_threads)
    raw = run(
        client, hopper, "exact", (stage, Points(flat[0]), Points(flat[1]), th_f, om_f, derivative),
        opts, progress,
    )  # fmt: skip
    columns = ["v", "delta", "v_lo", "delta_lo", "sweep", "t_stance", "t_flight"]
    if pitching:
        columns += ["theta", "omega"]
    out = {name: shaped(raw[name], shape, scalar) for name in columns}
    out["status"] = statuses(raw["status"], shape, scalar)
    evals = raw["evaluations"]
    out["evaluations"] = int(evals[0]) if scalar else evals.reshape(shape)
    if derivative:
        j = raw["jacobian"].reshape((*shape, dim, dim))
        dl = raw["dliftoff"].reshape((*shape, 3, dim))
        out.update(jacobian=j, ddelta=j[..., 1, 1], dsweep=dl[..., 2, 1])
    return out


def out_of_range(
    hopper: HopperView, v: Any, delta: Any, theta: Any = None, omega: Any = None
) -> InvalidParameterError:
    """The error of a scalar call whose touchdown (v, δ, θ, θ̇) enters no stance.

    It states the range of δ that would: (β − π/2, β) for d = 0, and for a pitching body
    the angles at which the hip moves towards the foot and the centre of mass swings
    forward about it, at this v, θ and θ̇ (the core's ``touchdown_range``).
    """
    got = show(float(delta))
    if not hopper.pitching:
        lo, hi = hopper.touchdown_range
        return InvalidParameterError(
            f"delta must lie in (β − π/2, β) = ({show(lo)}, {show(hi)}) rad; got {got}"
        )
    th = 0.0 if theta is None else float(theta)
    om = 0.0 if omega is None else float(omega)
    at = f"at v = {show(float(v))}, theta = {show(th)}, omega = {show(om)}"
    leg_up, pieces = hopper._core.touchdown_range(float(v), th, om)
    if leg_up is not None:
        return InvalidParameterError(
            f"theta = {show(th)} places the leg at β − θ = {show(leg_up)} rad from the ground "
            "(the body protocol), pointing up from the hip: no touchdown angle starts a "
            "stance; sin(β − θ) must be > 0"
        )
    if not pieces:
        return InvalidParameterError(
            f"no touchdown angle delta starts a stance {at}: the hip moves away from the "
            "foot or the body swings backwards about it; got delta = " + got
        )
    ranges = " or ".join(f"({show(a)}, {show(b)})" for a, b in pieces)
    return InvalidParameterError(
        f"delta must lie in {ranges} rad {at}, where the leg is compressed and the body "
        f"swings forward over the foot; got {got}"
    )


def lazy_evaluate(
    hopper: HopperView,
    stage: str,
    state: State,
    stance: str | None,
    derivative: bool,
    settings: Settings,
    n_threads: int | None,
) -> dict[str, Any]:
    """:func:`evaluate` of dask arrays: its columns as dask arrays (see ``_lazy``)."""
    given = [i for i, x in enumerate(state) if x is not None]

    def at(*blocks: Any) -> State:
        full: list[Any] = [None] * 4
        for i, b in zip(given, blocks, strict=True):
            full[i] = b
        return (full[0], full[1], full[2], full[3])

    # The settings checked now, on an empty batch, which also gives the columns.
    empty = evaluate(hopper, stage, at(*(np.empty(0) for _ in given)), stance, derivative,
                     settings, n_threads, False)  # fmt: skip
    layout = {k: (np.shape(a)[1:], np.asarray(a).dtype) for k, a in empty.items()}

    def compute(*blocks: Any) -> dict[str, Any]:
        return evaluate(hopper, stage, at(*blocks), stance, derivative, settings, n_threads, False)

    return blockwise([state[i] for i in given], compute, layout)


def lazy_sweep_angle(
    hopper: HopperView, v: Any, delta: Any, derivative: bool, n_threads: Any
) -> Any:
    """Δψ (and ∂Δψ/∂δ) of dask arrays, as dask arrays."""
    sweep_angle(hopper, np.empty(0), np.empty(0), derivative, n_threads, False)

    def compute(vb: Any, db: Any) -> dict[str, Any]:
        r = sweep_angle(hopper, vb, db, derivative, n_threads, False)
        return {"sweep": r[0], "dsweep": r[1]} if isinstance(r, tuple) else {"sweep": r}

    layout: Layout = {"sweep": ((), np.float64)}
    if derivative:
        layout["dsweep"] = ((), np.float64)
    out = blockwise([v, delta], compute, layout)
    return (out["sweep"], out["dsweep"]) if derivative else out["sweep"]
