"""Sweeps behind :class:`slipfast.Hopper`: basins, Lyapunov exponents and orbit diagrams.

Each iterates the point mass's return map from many starts; the results are labelled with
the hopper and the settings.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from slipfast._cluster import Points, resolve, run
from slipfast._hopper_view import HopperView
from slipfast._lazy import Layout, blockwise, dask_array
from slipfast._options import options, settings_of, stance_of
from slipfast._validate import (
    MAX_BASIN_STRIDES,
    MAX_ITERATIONS,
    MAX_ORBIT_POINTS,
    MAX_PERIOD,
    broadcast_points,
    flag,
    product_at_most,
    progress_flag,
    real_parameter,
    size_int,
)
from slipfast.bifurcation import OrbitDiagram
from slipfast.exceptions import InvalidParameterError
from slipfast.labelled import hopper_attrs
from slipfast.results import Basins, LyapunovResult
from slipfast.status import Status

Settings = tuple[Any, Any, Any, Any]


def basins(
    hopper: HopperView,
    starts: tuple[Any, Any],
    settling: tuple[Any, Any, Any],
    stance: str | None,
    settings: Settings,
    n_threads: Any,
    progress: Any,
    client: Any = None,
) -> Basins:
    """The fate of every start: see :meth:`slipfast.Hopper.basins`.

    ``starts`` is (v, delta0) and ``settling`` is (n_max, k_max, tol).
    """
    v, delta0 = starts
    n_max, k_max, tol = settling
    stance = stance_of(hopper, stance)
    n_max = size_int("n_max", n_max, 1, MAX_BASIN_STRIDES)
    k_max = size_int("k_max", k_max, 1, MAX_PERIOD)
    progress_flag(progress)
    shape, _scalar, (vf, df) = broadcast_points(v=v, delta0=delta0)
    tol_f = real_parameter("tol", tol)
    opts = options(stance, settings, n_threads)
    client = resolve(client)
    period, status, strides, delta = run(
        client, hopper, "basins", (Points(vf), Points(df), n_max, k_max, tol_f), opts,
        progress, weight=100,
    )  # fmt: skip
    attrs = hopper_attrs(hopper, opts.stance, settings_of(opts))
    attrs.update(n_max=int(n_max), k_max=int(k_max), tol=float(tol))
    return Basins(
        period.reshape(shape), status.reshape(shape), strides.reshape(shape),
        delta.reshape(shape),
        inputs={"v": vf.reshape(shape), "delta0": df.reshape(shape)}, attrs=attrs,
    )  # fmt: skip


def lyapunov(
    hopper: HopperView,
    starts: tuple[Any, Any],
    rule: tuple[Any, Any, Any],
    stance: str | None,
    settings: Settings,
    n_threads: Any,
    progress: Any,
    client: Any = None,
) -> LyapunovResult:
    """Lyapunov exponents: see :meth:`slipfast.Hopper.lyapunov`.

    ``starts`` is (v, delta0 or None) and ``rule`` is (n_max, tol, full).
    """
    v, delta0 = starts
    n_max, tol, full = rule
    stance = stance_of(hopper, stance)
    full = flag("full", full)
    n_max = size_int("n_max", n_max, 2, MAX_ITERATIONS)
    progress_flag(progress)
    d0 = 0.5 * hopper.beta if delta0 is None else delta0
    shape, scalar, (vf, df) = broadcast_points(v=v, delta0=d0)
    tol_f = real_parameter("tol", tol)
    opts = options(stance, settings, n_threads)
    client = resolve(client)
    exp, its, st = run(
        client, hopper, "lyapunov", (Points(vf), Points(df), n_max, tol_f, full), opts,
        progress, weight=1000,
    )  # fmt: skip
    attrs = hopper_attrs(hopper, opts.stance, settings_of(opts))
    attrs.update(n_max=int(n_max), tol=float(tol), full=int(full))
    inputs = {"v": vf.reshape(shape), "delta0": df.reshape(shape)}
    if scalar:
        return LyapunovResult(
            float(exp[0]), int(its[0]), Status(int(st[0])), inputs=inputs, attrs=attrs
        )
    return LyapunovResult(
        exp.reshape(shape), its.reshape(shape), st.reshape(shape), inputs=inputs, attrs=attrs
    )


def orbit_diagram(
    hopper: HopperView,
    starts: tuple[Any, Any],
    strides: tuple[Any, Any],
    stance: str | None,
    settings: Settings,
    n_threads: Any,
    progress: Any,
    client: Any = None,
) -> OrbitDiagram:
    """The orbit diagram: see :meth:`slipfast.Hopper.orbit_diagram`.

    ``starts`` is (v, delta0 or None) and ``strides`` is (transient, keep).
    """
    v, delta0 = starts
    transient, keep = strides
    stance = stance_of(hopper, stance)
    n_transient = size_int("transient", transient, 0, MAX_ITERATIONS)
    n_keep = size_int("keep", keep, 1, MAX_ORBIT_POINTS)
    progress_flag(progress)
    d0 = 0.5 * hopper.beta if delta0 is None else delta0
    shape, _scalar, (vf, df) = broadcast_points(v=v, delta0=d0)
    if len(shape) > 1:
        raise InvalidParameterError(f"v must be one-dimensional; got shape {shape}")
    product_at_most("len(v) * keep", (vf.size, n_keep), MAX_ORBIT_POINTS, ": split the speeds")
    opts = options(stance, settings, n_threads)
    client = resolve(client)
    points, status = run(
        client, hopper, "orbit_diagram", (Points(vf), Points(df), n_transient, n_keep), opts,
        progress, weight=n_transient + n_keep,
    )  # fmt: skip
    attrs = hopper_attrs(hopper, opts.stance, settings_of(opts))
    attrs.update(transient=n_transient)
    if df.size and np.all(df == df[0]):
        attrs["delta0"] = float(df[0])
    return OrbitDiagram(vf.copy(), points.reshape(vf.size, n_keep), status, attrs)


def lazy_lyapunov(
    hopper: HopperView,
    starts: tuple[Any, Any],
    rule: tuple[Any, Any, Any],
    stance: str | None,
    settings: Settings,
    n_threads: Any,
) -> LyapunovResult:
    """Lyapunov exponents of dask arrays: a result of dask arrays (see ``_lazy``)."""
    v, delta0 = starts
    d0 = 0.5 * hopper.beta if delta0 is None else delta0
    # The settings checked now, on an empty batch, which also gives the attributes.
    empty = lyapunov(hopper, (np.empty(0), np.empty(0)), rule, stance, settings, n_threads, False)

    def compute(vb: Any, db: Any) -> dict[str, Any]:
        r = lyapunov(hopper, (vb, db), rule, stance, settings, n_threads, False)
        return {"exponent": r.exponent, "iterations": r.iterations, "status": r.status}

    layout: Layout = {
        "exponent": ((), np.float64),
        "iterations": ((), np.uint64),
        "status": ((), np.int8),
    }
    out = blockwise([v, d0], compute, layout)
    da = dask_array()
    v_b, d_b = da.broadcast_arrays(*(da.asarray(x, dtype=np.float64) for x in (v, d0)))
    return LyapunovResult(**out, inputs={"v": v_b, "delta0": d_b}, attrs=empty.attrs)
