"""Dask arrays in, dask arrays out: the batch maps and the Lyapunov sweep, block by block.

A call whose state inputs include a dask array does not compute: it broadcasts them, checks
its settings at once on an empty batch (so that a bad tolerance raises here, not at
``compute()``), and returns a result whose arrays are dask arrays of the broadcast shape and
chunks, each block computed by the eager call (``map_blocks``). All of a result's arrays
come from one task per block, so computing them together computes each block once.
"""

from __future__ import annotations

import sys
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np
import numpy.typing as npt


def is_lazy(*inputs: Any) -> bool:
    """Whether any input is a dask array (dask is then imported already)."""
    da = sys.modules.get("dask.array")
    return da is not None and any(isinstance(x, da.Array) for x in inputs)


Layout = dict[str, tuple[tuple[int, ...], Any]]
"""Per output: its shape per point and its dtype."""


def dask_array() -> Any:
    """``dask.array``, untyped."""
    import dask.array

    return dask.array


def blockwise(
    inputs: Sequence[Any], compute: Callable[..., dict[str, Any]], layout: Layout
) -> dict[str, Any]:
    """Dask arrays of ``compute``'s outputs over the broadcast blocks of ``inputs``.

    ``compute(*blocks)`` returns numpy arrays by name, each of the block's shape followed by
    ``layout[name][0]`` (the per-point shape, () for one value), cast to ``layout[name][1]``.
    The outputs are packed as float64 columns of one block array and unpacked lazily.
    """
    da = dask_array()
    arrays = da.broadcast_arrays(*(da.asarray(x, dtype=np.float64) for x in inputs))
    ndim = arrays[0].ndim
    widths = {name: int(np.prod(shape)) for name, (shape, _) in layout.items()}
    total = sum(widths.values())

    def block(*parts: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
        out = compute(*parts)
        cols = [
            np.asarray(out[name], dtype=np.float64).reshape((*parts[0].shape, widths[name]))
            for name in layout
        ]
        return np.concatenate(cols, axis=-1)

    packed = da.map_blocks(
        block,
        *arrays,
        new_axis=ndim,
        chunks=(*arrays[0].chunks, (total,)),
        dtype=np.float64,
        meta=np.empty((0,) * (ndim + 1), dtype=np.float64),
    )
    result: dict[str, Any] = {}
    start = 0
    for name, (shape, dtype) in layout.items():
        col = packed[..., start : start + widths[name]]
        start += widths[name]
        col = col.reshape(arrays[0].shape + shape) if shape else col[..., 0]
        result[name] = col.astype(dtype)
    return result
