"""Conversion of user inputs into what the core takes, with clear errors."""

from __future__ import annotations

import math
import numbers
from typing import Any

import numpy as np
import numpy.typing as npt

from slipfast.exceptions import InvalidParameterError

FloatArray = npt.NDArray[np.float64]


def real_parameter(name: str, value: Any) -> float:
    """Return ``value`` as a float, or raise ``TypeError`` if it is not a real number.

    Range checks are the core's (they raise ``InvalidParameterError``, a ``ValueError``).
    """
    if isinstance(value, bool | np.bool_) or not isinstance(value, numbers.Real):
        raise TypeError(f"{name} must be a real number; got {type(value).__name__} {value!r}")
    return float(value)


def _integer_at_least(name: str, value: Any, low: int, words: str) -> int:
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise TypeError(f"{name} must be an int; got {type(value).__name__}")
    if value < low:
        raise InvalidParameterError(f"{name} must be a {words} integer; got {value}")
    return int(value)


def positive_int(name: str, value: Any) -> int:
    """``value`` as an int ≥ 1 (``TypeError`` if not an integer, else ``InvalidParameterError``)."""
    return _integer_at_least(name, value, 1, "positive")


def non_negative_int(name: str, value: Any) -> int:
    """``value`` as an int ≥ 0."""
    return _integer_at_least(name, value, 0, "non-negative")


def value_range(name: str, value: Any) -> tuple[float, float]:
    """A (low, high) pair of finite floats with low < high."""
    try:
        lo, hi = value
    except (TypeError, ValueError):
        raise TypeError(f"{name} must be a pair (low, high); got {value!r}") from None
    lo, hi = real_parameter(f"{name}[0]", lo), real_parameter(f"{name}[1]", hi)
    if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
        raise InvalidParameterError(
            f"{name} must be finite with {name}[0] < {name}[1]; got {value!r}"
        )
    return lo, hi


def float_array(name: str, value: Any) -> FloatArray:
    """Return ``value`` as a float64 array (integers and floats are converted).

    Raises
    ------
    TypeError
        For booleans, complex numbers, strings, objects and other non-real dtypes.

    """
    arr = np.asarray(value)
    if arr.dtype.kind not in "iuf":
        raise TypeError(
            f"{name} must be real numbers (an int or float dtype); got dtype {arr.dtype}"
        )
    return arr.astype(np.float64, copy=False)


def broadcast_points(
    **arrays: Any,
) -> tuple[tuple[int, ...], bool, list[FloatArray]]:
    """Broadcast named inputs like a ufunc.

    Returns the common shape, whether every input was a scalar, and the inputs as contiguous
    1-D float64 arrays of equal length.
    """
    converted = [float_array(name, value) for name, value in arrays.items()]
    scalar = all(a.ndim == 0 for a in converted)
    try:
        b = np.broadcast_arrays(*converted)
    except ValueError as err:
        names = ", ".join(arrays)
        shapes = ", ".join(str(a.shape) for a in converted)
        raise ValueError(f"{names} do not broadcast together: shapes {shapes}") from err
    shape = b[0].shape
    flat = [np.ascontiguousarray(a.reshape(-1), dtype=np.float64) for a in b]
    return shape, scalar, flat


def thread_count(n_threads: Any) -> int | None:
    """Check an ``n_threads`` argument: None (all cores) or a positive integer."""
    if n_threads is None:
        return None
    if isinstance(n_threads, bool | np.bool_) or not isinstance(n_threads, numbers.Integral):
        raise TypeError(f"n_threads must be an int or None; got {type(n_threads).__name__}")
    if n_threads < 1:
        from slipfast.exceptions import InvalidParameterError

        raise InvalidParameterError(
            f"n_threads must be a positive integer or None; got {n_threads}"
        )
    return int(n_threads)
