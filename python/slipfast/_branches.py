"""Continuation behind :class:`slipfast.Hopper`: branches of gaits, bifurcation diagrams.

Branches of gaits are followed in a parameter; the diagrams hold every branch of the point
mass's gaits over a range, and the gap.
"""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np
import numpy.typing as npt

from slipfast._gaits import search_grid
from slipfast._hopper_view import HopperView
from slipfast._options import options, settings_of, stance_of
from slipfast._progress import progress_callback
from slipfast._validate import (
    MAX_CONTINUATION_POINTS,
    MAX_GAP_SAMPLES,
    MAX_SEEDS,
    bound_text,
    float_array,
    real_parameter,
    show,
    size_int,
    speed,
    text,
    value_range,
)
from slipfast.bifurcation import BifurcationDiagram, Branch, branch_from_core, diagram_from_core
from slipfast.exceptions import InvalidParameterError
from slipfast.labelled import hopper_attrs
from slipfast.pitching import PitchingBranch
from slipfast.pitching import branch_from_core as pitching_branch_from_core
from slipfast.springs import AirSpring, AirSpringLLS, CustomSpring, LinearSpring

Settings = tuple[Any, Any, Any, Any]


def branch(
    hopper: HopperView,
    start: tuple[float | npt.ArrayLike, Any, Any],
    parameter: Any,
    v: Any,
    stance: str | None,
    steps: tuple[Any, Any],
    settings: Settings,
) -> Branch | PitchingBranch:
    """The branch through ``start``: see :meth:`slipfast.Hopper.branch`.

    ``start`` is (delta, at, range) and ``steps`` is (step, max_points).
    """
    delta, at, over = start
    step, max_points = steps
    parameter_name(hopper, parameter)
    stance = stance_of(hopper, stance)
    lo_hi = value_range("range", over)
    name, v_at = continuation_parameter(hopper, parameter, v, lo_hi)
    n_points = size_int("max_points", max_points, 2, MAX_CONTINUATION_POINTS)
    if hopper.pitching:
        if stance != "gravity":
            raise InvalidParameterError(
                "a pitching hopper (d > 0) has only the integrated stance: use stance='gravity'"
            )
        gait = float_array("delta", delta)
        if gait.shape != (3,) or not np.all(np.isfinite(gait)):
            raise InvalidParameterError(
                "delta must be a pitching gait's finite (delta, theta, omega) "
                f"for a pitching hopper; got {show(delta)}"
            )
        pitch_raw = hopper._core.pitch_branch(
            name,
            v_at,
            lo_hi,
            real_parameter("at", at),
            [float(x) for x in gait],
            real_parameter("step", step),
            n_points,
            options("gravity", settings),
        )
        return pitching_branch_from_core(name, pitch_raw)
    raw = hopper._core.branch(
        name,
        v_at,
        lo_hi,
        real_parameter("at", at),
        real_parameter("delta", delta),
        real_parameter("step", step),
        n_points,
        search_grid(stance, None),
        options(stance, settings),
    )
    return branch_from_core(name, raw)


def bifurcation_diagram(
    hopper: HopperView,
    over: tuple[Any, Any, Any],
    stance: str | None,
    sampling: tuple[Any, Any, Any, Any, Any],
    settings: Settings,
    n_threads: Any,
    progress: Any,
) -> BifurcationDiagram:
    """The branches and the gap: see :meth:`slipfast.Hopper.bifurcation_diagram`.

    ``over`` is (range, parameter, v) and ``sampling`` is (seeds, gap_samples, step,
    max_points, grid).
    """
    span, parameter, v = over
    seeds, gap_samples, step, max_points, grid = sampling
    parameter_name(hopper, parameter)
    stance = stance_of(hopper, stance)
    if hopper.pitching:
        raise InvalidParameterError(
            "bifurcation diagrams of the pitching map (d > 0) are not available; "
            "follow its gaits with branch()"
        )
    lo_hi = value_range("range", span)
    name, v_at = continuation_parameter(hopper, parameter, v, lo_hi)
    n_seeds = size_int("seeds", seeds, 1, MAX_SEEDS)
    n_gap = gap_sample_count(gap_samples)
    total = 2 * n_seeds + n_gap
    step_f = real_parameter("step", step)
    n_points = size_int("max_points", max_points, 2, MAX_CONTINUATION_POINTS)
    points = search_grid(stance, grid)
    opts = options(stance, settings, n_threads)
    raw = hopper._core.bifurcation_diagram(
        name,
        v_at,
        lo_hi,
        step_f,
        n_points,
        n_seeds,
        n_gap,
        points,
        opts,
        progress_callback(
            progress, total, weight=5_000 if stance == "gravity" else 500, unit="step"
        ),
    )
    attrs = hopper_attrs(hopper, opts.stance, settings_of(opts))
    attrs.update(seeds=n_seeds, gap_samples=n_gap)
    if name != "v":
        attrs["v"] = float(v_at)
    return dataclasses.replace(diagram_from_core(name, lo_hi, raw), attrs=attrs)


def parameter_names(hopper: HopperView) -> tuple[str, ...]:
    """The names a branch of this hopper's gaits can be followed in (``parameter=``)."""
    law = hopper.spring
    constants: tuple[str, ...] = ()
    if isinstance(law, LinearSpring):
        constants = ("k",)
    elif isinstance(law, AirSpring | AirSpringLLS):
        constants = ("c",)
    elif isinstance(law, CustomSpring):
        constants = tuple(law.parameters)
    return ("v", *(("energy",) if hopper.pitching else ()), "beta", "eta0", "m", "g", *constants)


def parameter_name(hopper: HopperView, parameter: Any) -> str:
    """``parameter``, checked before anything else: a misspelt name is the likeliest slip."""
    name = text("parameter", parameter)
    if name == "energy" and not hopper.pitching:
        raise InvalidParameterError(
            "parameter='energy' is for a pitching hopper; a point mass's energy is its speed"
        )
    names = parameter_names(hopper)
    if name not in names:
        raise InvalidParameterError(
            f"parameter must be one of {', '.join(repr(n) for n in names)} for this hopper "
            f"({type(hopper.spring).__name__}); got {show(name)}"
        )
    return name


def continuation_parameter(
    hopper: HopperView, parameter: Any, v: Any, lo_hi: tuple[float, float]
) -> tuple[str, float]:
    """The parameter's name and the speed of a continuation over ``lo_hi``, checked.

    Speeds obey the maps' rule: the range's ends for ``parameter="v"``, else ``v`` (at both
    ends of a range of masses).
    """
    parameter = text("parameter", parameter)
    if parameter in ("v", "energy") and (parameter == "v" or hopper.pitching):
        if v is not None:
            raise InvalidParameterError(f"v must not be given when parameter={parameter!r}")
        if parameter == "v":
            speed("range[0]", lo_hi[0], hopper.m)
            speed("range[1]", lo_hi[1], hopper.m)
        return parameter, 1.0
    if v is None:
        raise InvalidParameterError(f"v (the speed) is required when parameter={parameter!r}")
    if parameter == "m":
        for m in lo_hi:
            if m > 0.0:  # a range of masses that is not positive is the core's to refuse
                speed("v", v, m)
        return parameter, real_parameter("v", v)
    return parameter, speed("v", v, hopper.m)


def gap_sample_count(gap_samples: Any) -> int:
    """A bifurcation diagram's gap samples: 0 (none) or 2 to 10^5."""
    words = f"0 or an integer in [2, {bound_text(MAX_GAP_SAMPLES)}]"
    n = size_int("gap_samples", gap_samples, 0, MAX_GAP_SAMPLES, words)
    if n == 1:
        raise InvalidParameterError(f"gap_samples must be {words}; got 1")
    return n
