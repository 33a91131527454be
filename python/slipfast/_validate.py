"""Conversion of user inputs into what the core takes, with clear errors.

One helper per kind of argument: real parameters, speeds, sizes and counts, flags, ranges,
arrays and batches, pickled states. Messages read "NAME must be RANGE; got VALUE", with
floats to 6 significant digits (:func:`show`).

The documented upper bounds of the integer arguments are the ``MAX_*`` constants below; each
is checked here, before anything is allocated or handed to the core.
"""

from __future__ import annotations

import math
import numbers
import pickle
import reprlib
from collections.abc import Iterable, Mapping
from decimal import Decimal
from typing import Any

import numpy as np
import numpy.typing as npt

from slipfast.exceptions import InvalidParameterError

FloatArray = npt.NDArray[np.float64]

MAX_BATCH = 2**31
"""Most points of one batch call (the broadcast shape of its inputs): 16 GiB per float column."""
MAX_THREADS = 1024
"""Most threads of ``n_threads``."""
MAX_STEPS = 10**12
"""Largest ``max_steps`` of the stance integration (steps cost time, not memory)."""
MAX_ITERATIONS = 10**12
"""Largest iteration count (``n_max`` of :meth:`~slipfast.Hopper.lyapunov`, ``transient``)."""
MAX_BASIN_STRIDES = 2**32 - 1
"""Largest ``n_max`` of :meth:`~slipfast.Hopper.basins` (its strides are stored as uint32)."""
MAX_GRID = 10**7
"""Most points of a fixed-point search grid (``grid``; ``grid * period`` for periodic orbits)."""
MAX_RATES = 100_000
"""Most pitch rates per point-mass gait (``grid`` of a pitching hopper's search)."""
MAX_PERIOD = 64
"""Longest period (``period``, ``k_max``)."""
MAX_CONTINUATION_POINTS = 10**7
"""Most points of a branch (``max_points``)."""
MAX_SEEDS = 10_000
"""Most seed values of a bifurcation diagram (``seeds``)."""
MAX_GAP_SAMPLES = 100_000
"""Most gap samples of a bifurcation diagram (``gap_samples``)."""
MAX_SCAN = 10**6
"""Most geometric steps of a speed scan (``scan`` of the saddle-node and gap searches)."""
MAX_PHASE_POINTS = 10**7
"""Most samples per phase of a simulated run (``points``)."""
MAX_STRIDES = 10**6
"""Most strides of a simulated run (``strides``)."""
MAX_RUN_SAMPLES = 10**7
"""Largest ``strides * points`` of a simulated run (it holds about twice that many samples)."""
MAX_ORBIT_POINTS = 10**8
"""Most points of an orbit diagram, ``len(v) * keep``."""

# Short, and safe on deep or self-referencing containers (a plain repr recurses).
_REPR = reprlib.Repr()
_REPR.maxlevel, _REPR.maxstring, _REPR.maxother = 3, 40, 40
_REPR.maxlist = _REPR.maxtuple = _REPR.maxdict = 4

SPEED_RULE = "finite and > 0, with m v^2 in [1e-300, 1e300]"
"""The core's rule for a speed: finite and positive, m v² far from the ends of float range."""


def show(value: Any) -> str:
    """``value`` for a message: floats to 6 significant digits, integers exactly below 10^15.

    Huge integers (which may not even convert to a float) get 6 significant digits too;
    anything else its ``repr``, cut to 60 characters.
    """
    if isinstance(value, bool | np.bool_):
        return str(bool(value))
    if isinstance(value, numbers.Integral):
        n = int(value)
        if abs(n) < 10**15:
            return str(n)
        mantissa, exponent = format(Decimal(n), ".5e").split("e")
        mantissa = mantissa.rstrip("0").rstrip(".")
        return f"{mantissa}e{int(exponent):+03d}"
    if isinstance(value, numbers.Real):
        try:
            return f"{float(value):.6g}"
        except OverflowError:
            return "a number beyond float range"
    try:
        text = _REPR.repr(value)
    except Exception:  # a repr that raises says nothing useful
        text = f"a {type(value).__name__}"
    return text if len(text) <= 60 else text[:57] + "..."


def bound_text(n: int) -> str:
    """An integer bound as written in messages and docs: 10^k, 2^k, 2^k - 1, or its digits."""
    if n >= 10**5 and 10 ** round(math.log10(n)) == n:
        return f"10^{round(math.log10(n))}"
    if n >= 2**20 and n & (n - 1) == 0:
        return f"2^{n.bit_length() - 1}"
    if n >= 2**20 and (n + 1) & n == 0:
        return f"2^{n.bit_length()} - 1"
    return str(n)


def real_parameter(name: str, value: Any) -> float:
    """Return ``value`` as a float, or raise ``TypeError`` if it is not a real number.

    An integer beyond float range (``10**400``) raises ``InvalidParameterError``. Other range
    checks are the core's (they raise ``InvalidParameterError``, a ``ValueError``).
    """
    if type(value) is float:
        return value
    if isinstance(value, bool | np.bool_) or not isinstance(value, numbers.Real):
        raise TypeError(f"{name} must be a real number; got {type(value).__name__} {show(value)}")
    try:
        return float(value)
    except OverflowError:
        raise InvalidParameterError(
            f"{name} must be a real number within float range (|{name}| <= 1.79769e+308); "
            f"got {show(value)}"
        ) from None


def finite_real(name: str, value: Any, at_least: float | None = None) -> float:
    """A finite real number (at least ``at_least`` if given), for the checks the core leaves."""
    x = real_parameter(name, value)
    if not math.isfinite(x) or (at_least is not None and x < at_least):
        words = "finite" if at_least is None else f"finite and >= {show(at_least)}"
        raise InvalidParameterError(f"{name} must be {words}; got {show(x)}")
    return x


def speed(name: str, value: Any, m: float) -> float:
    """A speed, checked by the core's rule: finite and > 0, with m v² in [1e-300, 1e300].

    The core applies the rule to every map and batch; the searches (fixed points, orbits,
    branches, speed scans) are checked here, so that they refuse what the maps refuse.
    """
    v = real_parameter(name, value)
    mv2 = m * v * v
    if not (math.isfinite(v) and v > 0.0 and 1e-300 <= mv2 <= 1e300):
        extra = f" (m {name}^2 = {show(mv2)})" if math.isfinite(v) and v > 0.0 else ""
        raise InvalidParameterError(
            f"{name} must be {SPEED_RULE.replace(' v^2', f' {name}^2')}; got {show(v)}{extra}"
        )
    return v


def size_int(name: str, value: Any, low: int, high: int, words: str | None = None) -> int:
    """``value`` as an int in [low, high] (``TypeError`` if not an integer).

    Every count and size argument goes through here, so that none reaches the core (or an
    allocation) beyond its documented bound. ``words`` describes the range in the message
    (default "an integer in [low, high]").
    """
    if isinstance(value, bool | np.bool_) or not isinstance(value, numbers.Integral):
        raise TypeError(f"{name} must be an int; got {type(value).__name__} {show(value)}")
    n = int(value)
    if not low <= n <= high:
        words = words or f"an integer in [{bound_text(low)}, {bound_text(high)}]"
        raise InvalidParameterError(f"{name} must be {words}; got {show(n)}")
    return n


def positive_int(name: str, value: Any, high: int = MAX_BATCH) -> int:
    """``value`` as an int in [1, high] (by default at most :data:`MAX_BATCH`)."""
    return size_int(name, value, 1, high)


def product_at_most(names: str, values: Iterable[int], high: int, hint: str = "") -> None:
    """Refuse sizes whose product exceeds ``high`` (names like ``"strides * points"``)."""
    total = math.prod(values)
    if total > high:
        raise InvalidParameterError(
            f"{names} must be at most {bound_text(high)}; got {show(total)}{hint}"
        )


def thread_count(n_threads: Any) -> int | None:
    """Check an ``n_threads`` argument: None (all cores) or an integer in [1, 1024]."""
    if n_threads is None:
        return None
    words = f"None or a positive integer, at most {MAX_THREADS}"
    return size_int("n_threads", n_threads, 1, MAX_THREADS, words)


def flag(name: str, value: Any) -> bool:
    """A ``bool`` argument (``numpy.bool_`` too); ``TypeError`` for anything else."""
    if isinstance(value, bool | np.bool_):
        return bool(value)
    raise TypeError(f"{name} must be a bool; got {type(value).__name__} {show(value)}")


def progress_flag(progress: Any) -> bool | None:
    """A ``progress`` argument: True, False or None (automatic); ``TypeError`` otherwise."""
    if progress is None:
        return None
    if isinstance(progress, bool | np.bool_):
        return bool(progress)
    raise TypeError(
        f"progress must be True, False or None; got {type(progress).__name__} {show(progress)}"
    )


def text(name: str, value: Any) -> str:
    """A string argument that the core can read.

    ``TypeError`` for a non-string, and ``InvalidParameterError`` for one that is not valid
    Unicode (a lone surrogate has no UTF-8 form).
    """
    if not isinstance(value, str):
        raise TypeError(f"{name} must be a str; got {type(value).__name__} {show(value)}")
    try:
        value.encode("utf-8")
    except UnicodeEncodeError as err:
        raise InvalidParameterError(
            f"{name} must be valid Unicode text; got {show(value)} ({err.reason} at position "
            f"{err.start})"
        ) from None
    return value


def option(name: str, value: Any, allowed: tuple[str, ...]) -> str:
    """A string option among ``allowed`` (``TypeError`` for a non-string)."""
    if not isinstance(value, str):
        raise TypeError(f"{name} must be a str; got {type(value).__name__} {show(value)}")
    if value not in allowed:
        choices = ", ".join(repr(a) for a in allowed)
        raise InvalidParameterError(f"{name} must be one of {choices}; got {show(value)}")
    return value


def value_range(name: str, value: Any) -> tuple[float, float]:
    """A (low, high) pair of finite floats with low < high."""
    if isinstance(value, str | bytes):
        raise TypeError(f"{name} must be a pair (low, high); got {show(value)}")
    try:
        lo, hi = value
    except (TypeError, ValueError):
        raise TypeError(f"{name} must be a pair (low, high); got {show(value)}") from None
    lo, hi = real_parameter(f"{name}[0]", lo), real_parameter(f"{name}[1]", hi)
    if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
        raise InvalidParameterError(
            f"{name} must be finite with {name}[0] < {name}[1]; got ({show(lo)}, {show(hi)})"
        )
    return lo, hi


def _refuse_objects(name: str, arr: npt.NDArray[Any]) -> None:
    """Refuse an object array: out of float range if it holds such an integer, else its type."""
    for x in arr.reshape(-1):
        if isinstance(x, numbers.Integral) and not isinstance(x, bool | np.bool_):
            real_parameter(name, x)  # raises InvalidParameterError beyond float range
    raise TypeError(f"{name} must be real numbers (an int or float dtype); got dtype object")


def float_array(name: str, value: Any) -> FloatArray:
    """Return ``value`` as a float64 array (integers and floats are converted).

    Raises
    ------
    TypeError
        For booleans, complex numbers, strings, objects and other non-real dtypes (an
        ``object`` array too, such as a list holding ints beyond int64).
    InvalidParameterError
        For a ragged nested sequence, an integer beyond float range (``[10**400]``), or more
        than :data:`MAX_BATCH` elements.

    """
    try:
        arr = np.asarray(value)
    except (ValueError, TypeError, RecursionError) as err:
        raise InvalidParameterError(
            f"{name} must be a number or a rectangular array of numbers; {err}"
        ) from None
    if arr.size > MAX_BATCH:
        raise InvalidParameterError(
            f"{name} must have at most {bound_text(MAX_BATCH)} elements; got shape {arr.shape}"
        )
    if arr.dtype == object:
        _refuse_objects(name, arr)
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
    1-D float64 arrays of equal length. A broadcast shape of more than :data:`MAX_BATCH`
    points is refused before anything is allocated.
    """
    converted = [float_array(name, value) for name, value in arrays.items()]
    scalar = all(a.ndim == 0 for a in converted)
    names = ", ".join(arrays)
    try:
        shape = np.broadcast_shapes(*(a.shape for a in converted))
    except (ValueError, RuntimeError) as err:  # RuntimeError: numpy's 32-dimension limit
        shapes = ", ".join(str(a.shape) for a in converted)
        raise InvalidParameterError(f"{names} do not broadcast together: shapes {shapes}") from err
    size = math.prod(shape)
    if size > MAX_BATCH:
        raise InvalidParameterError(
            f"{names} must broadcast to at most {bound_text(MAX_BATCH)} points per call; got shape "
            f"{shape} ({show(size)} points): split the batch"
        )
    b = np.broadcast_arrays(*converted)
    flat = [np.ascontiguousarray(a.reshape(-1), dtype=np.float64) for a in b]
    return shape, scalar, flat


def pickled_state(
    cls: type, state: Any, fields: tuple[str, ...], optional: tuple[str, ...] = ()
) -> dict[str, Any]:
    """The fields of a pickled ``state`` of ``cls`` (a dict, or slots' ``(None, dict)``).

    slipfast's objects pickle through their constructors (``__reduce__``), with no state; a
    state comes only from a crafted pickle. Its fields are returned for the constructor to
    check, and anything else raises ``pickle.UnpicklingError``. ``optional`` fields (added in
    later versions, with the constructor's defaults) may be missing.
    """
    if isinstance(state, tuple) and len(state) == 2 and state[0] is None:
        state = state[1]
    if not (
        isinstance(state, Mapping) and set(fields) <= set(state) <= set(fields) | set(optional)
    ):
        extra = f" (and optionally {', '.join(optional)})" if optional else ""
        raise pickle.UnpicklingError(
            f"a pickled {cls.__name__} must hold exactly the fields {', '.join(fields)}{extra}; "
            f"got {show(state)}"
        )
    return dict(state)
