"""Sweeps as labelled data: xarray Datasets.

Each sweep result (:class:`~slipfast.LyapunovResult`, :class:`~slipfast.Basins`,
:class:`~slipfast.OrbitDiagram`, :class:`~slipfast.BifurcationDiagram`,
:class:`~slipfast.Sheet`) has ``to_dataset()``, which needs xarray (``pip install
'slipfast[xarray]'``; without it, ``to_dataset()`` raises ``ModuleNotFoundError`` saying so). It
builds the dictionary of ``xarray.Dataset.to_dict(data="array")`` (``coords``, ``data_vars``,
``attrs``, ``dims``): named dimensions such as ``v``, ``delta0``, ``k_tilde``, ``g_tilde``, and
attributes with the hopper's parameters, the stance model and the integrator's tolerances, and
makes it an ``xarray.Dataset`` (``Dataset.from_dict``). The data types are those netCDF-3 holds
(no bool, no unsigned integers), so that ``Dataset.to_netcdf`` round-trips with any engine,
SciPy's included.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

from slipfast.springs import CustomSpring

if TYPE_CHECKING:
    from slipfast._hopper_view import HopperView

Attrs = dict[str, str | float | int]
Variable = dict[str, Any]


def hopper_attrs(hopper: HopperView, stance: str, integrator: tuple[Any, ...] | None) -> Attrs:
    """The attributes of a sweep: the hopper's parameters, the stance model, the tolerances.

    ``integrator`` is ``(rtol, atol, max_steps, method)``; it is recorded for the integrated
    stance only (the gravity-free map has no integrator).
    """
    spring = hopper.spring
    attrs: Attrs = {"spring": repr(spring), "law": type(spring).__name__}
    for name in ("k", "c"):
        if hasattr(spring, name):
            attrs[name] = float(getattr(spring, name))
    if isinstance(spring, CustomSpring):
        attrs["expression"] = spring.expression
        for name, value in spring.parameters.items():
            attrs[f"parameter_{name}"] = float(value)
    for name, value in hopper._kwargs().items():
        if value is not None:
            attrs[name] = value if isinstance(value, str) else float(value)
    attrs["stance"] = stance
    if integrator is not None and stance == "gravity":
        rtol, atol, max_steps, method = integrator
        attrs.update(rtol=float(rtol), atol=float(atol), max_steps=int(max_steps), method=method)
    return attrs


def _storable(a: Any) -> npt.NDArray[Any]:
    """``a`` as an array netCDF-3 can hold: bool as int8, unsigned as signed (or float)."""
    x = np.asarray(a)
    if x.dtype == np.bool_:
        return x.astype(np.int8)
    if x.dtype.kind == "u":
        big = x.size and int(x.max()) > np.iinfo(np.int32).max
        return x.astype(np.float64 if big else np.int32)
    if x.dtype.kind == "i" and x.dtype.itemsize > 4:
        fits = not x.size or (
            int(x.max()) <= np.iinfo(np.int32).max and int(x.min()) >= np.iinfo(np.int32).min
        )
        return x.astype(np.int32 if fits else np.float64)
    return x


def variable(dims: tuple[str, ...], data: Any, **attrs: str | float | int) -> Variable:
    """One variable of the dictionary form."""
    return {"dims": dims, "data": _storable(data), "attrs": dict(attrs)}


def grid(
    inputs: Mapping[str, Any], shape: tuple[int, ...]
) -> tuple[tuple[str, ...], dict[str, Variable]]:
    """Dimensions and coordinates of a broadcast sweep over ``inputs`` (name → array).

    An axis along which exactly one input varies, and that input along no other axis, is named
    after it, with the input as its 1-D coordinate (a (v, δ0) basin grid gets dimensions
    ``v`` and ``delta0``). Otherwise the axes are ``point``, ``point_1``, … and the inputs are
    coordinates of the full shape.
    """
    full = {k: np.broadcast_to(np.asarray(v, dtype=np.float64), shape) for k, v in inputs.items()}

    def varies(a: npt.NDArray[np.float64], axis: int) -> bool:
        return a.shape[axis] > 1 and not np.all(a == np.take(a, [0], axis=axis))

    names: list[str] = []
    coords: dict[str, Variable] = {}
    used: set[str] = set()
    for axis in range(len(shape)):
        along = [k for k, a in full.items() if varies(a, axis)]
        if len(along) == 1 and all(
            not varies(full[along[0]], other) for other in range(len(shape)) if other != axis
        ):
            name = along[0]
            index = tuple(slice(None) if i == axis else 0 for i in range(len(shape)))
            coords[name] = variable((name,), full[name][index])
            used.add(name)
        else:
            name = "point" if axis == 0 else f"point_{axis}"
        names.append(name)
    dims = tuple(names)
    for k, a in full.items():
        if k in used:
            continue
        if a.size and np.all(a == a.flat[0]):
            # The same everywhere: a scalar coordinate.
            coords[k] = variable((), a.flat[0])
        else:
            coords[k] = variable(dims, a)
    return dims, coords


def finish(
    coords: dict[str, Variable], data_vars: dict[str, Variable], attrs: Mapping[str, Any]
) -> Any:
    """The Dataset of the dictionary form.

    Raises
    ------
    ModuleNotFoundError
        Without xarray: one line saying how to install it.

    """
    try:
        import xarray
    except ImportError:
        # A bare ImportError from deep inside would not say which extra to install.
        raise ModuleNotFoundError(
            "to_dataset needs xarray: pip install 'slipfast[xarray]'", name="xarray"
        ) from None
    dims: dict[str, int] = {}
    for v in (*coords.values(), *data_vars.values()):
        for name, size in zip(v["dims"], np.shape(v["data"]), strict=True):
            dims[name] = size
    form = {"coords": coords, "data_vars": data_vars, "attrs": dict(attrs), "dims": dims}
    return xarray.Dataset.from_dict(form)
