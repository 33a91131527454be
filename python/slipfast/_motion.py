"""Simulated runs behind :meth:`slipfast.Hopper.simulate`."""

from __future__ import annotations

from typing import Any

from slipfast import _core as _ext
from slipfast._hopper_view import HopperView
from slipfast._maps import out_of_range
from slipfast._options import integrator, stance_of
from slipfast._validate import (
    MAX_PHASE_POINTS,
    MAX_RUN_SAMPLES,
    MAX_STRIDES,
    product_at_most,
    real_parameter,
    size_int,
)
from slipfast.exceptions import InvalidParameterError
from slipfast.status import Status
from slipfast.trajectory import Trajectory, from_core


def simulate(
    hopper: HopperView,
    touchdown: tuple[Any, Any, Any, Any],
    strides: Any,
    stance: str | None,
    points: Any,
    settings: tuple[Any, Any, Any, Any],
) -> Trajectory:
    """The run from ``touchdown`` (v, δ, θ, θ̇): see :meth:`slipfast.Hopper.simulate`."""
    v, delta, theta, omega = touchdown
    stance = stance_of(hopper, stance)
    if (theta is not None or omega is not None) and not hopper.pitching:
        raise InvalidParameterError(
            "theta and omega are the pitch state of a pitching hopper (d > 0); "
            "this hopper has d = 0"
        )
    strides = size_int("strides", strides, 1, MAX_STRIDES)
    points = size_int("points", points, 2, MAX_PHASE_POINTS)
    product_at_most("strides * points", (strides, points), MAX_RUN_SAMPLES)
    raw = hopper._core.simulate(
        real_parameter("v", v),
        real_parameter("delta", delta),
        0.0 if theta is None else real_parameter("theta", theta),
        0.0 if omega is None else real_parameter("omega", omega),
        strides,
        points,
        _ext.Options(stance, *integrator(*settings)),
    )
    run = from_core(raw, hopper.d, hopper.units)
    if run.status is Status.TOUCHDOWN_OUT_OF_RANGE and len(run.events) == 0:
        # The first touchdown entered no stance: the arguments, not the run, are at fault.
        raise out_of_range(hopper, v, delta, theta, omega)
    return run
