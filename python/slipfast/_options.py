"""The settings a call hands to the core as one ``_core.Options``: stance, integrator, threads.

The Python side checks the types (and the integer bounds) with its own messages; the core
checks the names and, for the integrated stance, the tolerances' ranges when the options are
made.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, Literal, cast

from slipfast import _core as _ext
from slipfast._validate import MAX_STEPS, option, real_parameter, size_int, thread_count

if TYPE_CHECKING:
    from slipfast._hopper_view import HopperView

Stance = Literal["gravity-free", "gravity"]
STANCES = ("gravity-free", "gravity")

DEFAULT_RTOL = 1e-10
"""Default relative tolerance of the stance integration (``stance="gravity"``).

With :data:`DEFAULT_ATOL` it gives the next touchdown state to about 1e-10 (δ, v/v) and 6e-10
(θ, θ̇) in the worst case and a few 1e-12 typically, measured against SciPy's DOP853 at 1e-13
over random hoppers (``benches/accuracy_exact_vs_dop853.py``, table in ``benches/README.md``).
"""
DEFAULT_ATOL = 1e-12
"""Default absolute tolerance of the stance integration."""
DEFAULT_MAX_STEPS = 100_000
"""Default step bound of the stance integration."""
Method = Literal["dop853", "dopri5"]
DEFAULT_METHOD: Method = "dop853"
"""Default integrator of the stance: Dormand–Prince 8(5,3)."""


def stance_of(hopper: HopperView, stance: str | None) -> Stance:
    """The stance model asked for, or the hopper's default.

    The default is the integrated stance for a pitching hopper (its only model), the
    gravity-free one otherwise.
    """
    if stance is None:
        return "gravity" if hopper.pitching else "gravity-free"
    option("stance", stance, STANCES)
    return cast(Stance, stance)


def integrator(rtol: Any, atol: Any, max_steps: Any, method: Any) -> tuple[float, float, int, str]:
    """The integrator settings, checked, in the order the core takes them."""
    return (
        real_parameter("rtol", rtol),
        real_parameter("atol", atol),
        size_int("max_steps", max_steps, 1, MAX_STEPS),
        option("method", method, ("dop853", "dopri5")),
    )


def options(
    stance: str, settings: tuple[Any, Any, Any, Any], n_threads: Any = None
) -> _ext.Options:
    """The core's options for ``stance``, the integrator and ``n_threads``.

    ``settings`` is (rtol, atol, max_steps, method); the types are checked here in that order,
    then the threads, then the core checks the rest.
    """
    rtol, atol, max_steps, method = integrator(*settings)
    return _ext.Options(stance, rtol, atol, max_steps, method, thread_count(n_threads))


def threads(n_threads: Any) -> _ext.Options:
    """The core's options of a call that does not integrate: only its threads."""
    return _ext.Options(n_threads=thread_count(n_threads))


def settings_of(opts: _ext.Options) -> tuple[float, float, int, str]:
    """The integrator settings of ``opts`` (rtol, atol, max_steps, method), as checked."""
    return (opts.rtol, opts.atol, opts.max_steps, opts.method)
