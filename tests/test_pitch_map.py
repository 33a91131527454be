"""The pitching map's interface: inputs, statuses, bounds and errors (d > 0)."""

from __future__ import annotations

import math

import numpy as np
import pytest

import slipfast
from slipfast import Status


def body(k=100.0, **kw):
    kw = {"eta0": 1.5, "beta": 1.0, "d": 0.015, "inertia": 2.25e-2, **kw}
    return slipfast.Hopper(slipfast.LinearSpring(k), **kw)


def test_defaults_are_an_upright_still_body_and_the_integrated_stance():
    h = body()
    a = h.return_map(7.93, 0.147)
    b = h.return_map(7.93, 0.147, 0.0, 0.0, stance="gravity")
    assert all(getattr(a, f) == getattr(b, f) for f in ("v", "delta", "theta", "omega", "sweep"))
    assert a.status == Status.OK and isinstance(a.theta, float)


@pytest.mark.parametrize(
    ("name", "kw"), [("theta", {"theta": math.inf}), ("omega", {"omega": -math.inf})]
)
def test_infinite_pitch_state_is_a_value_error(name, kw):
    with pytest.raises(slipfast.InvalidParameterError, match=name):
        body().return_map(7.93, 0.147, **kw)
    with pytest.raises(slipfast.InvalidParameterError, match=name):
        body().return_map([7.93, 7.9], 0.147, **{k: [v, 0.0] for k, v in kw.items()})


def test_nan_in_a_batch_is_a_status_and_leaves_the_rest():
    res = body().return_map(7.93, 0.147, [0.0, math.nan, 0.01], 0.0)
    assert list(res.status) == [Status.OK, Status.NAN_INPUT, Status.OK]
    assert np.isnan(res.theta[1]) and np.isfinite(res.theta[[0, 2]]).all()
    alone = body().return_map(7.93, 0.147, 0.01, 0.0)
    assert res.delta[2] == alone.delta


def test_every_failure_has_its_status():
    h = body()
    assert h.return_map([7.93], 1.2).status[0] == Status.TOUCHDOWN_OUT_OF_RANGE
    assert body(k=5.0).return_map(3.0, 0.3).status == Status.FALL
    assert body(beta=1.4).return_map(1.0, 1.35).status == Status.REVERSAL
    assert body(k=60.0, beta=1.1).return_map(6.0, 0.2).status == Status.STUMBLE
    # The body protocol with the body pitched past β: the leg points up, no touchdown.
    assert body(protocol="body").return_map(7.93, 0.147, [1.2], 0.0).status[0] == (
        Status.TOUCHDOWN_OUT_OF_RANGE
    )


def test_integrator_bounds_raise_for_one_point_and_mark_a_batch():
    with pytest.raises(slipfast.IntegrationError, match="no liftoff"):
        body().return_map(7.93, 0.147, max_steps=3)
    res = body().return_map([7.93, 7.93], 0.147, max_steps=3)
    assert list(res.status) == [Status.NO_LIFTOFF] * 2


def test_bad_method_and_tolerances_name_themselves():
    with pytest.raises(slipfast.InvalidParameterError, match="method"):
        body().return_map(7.93, 0.147, method="rk4")  # type: ignore[arg-type]
    with pytest.raises(slipfast.InvalidParameterError, match="rtol"):
        body().return_map(7.93, 0.147, rtol=0.0)


def test_both_protocols_differ_only_through_the_pitch():
    inertial, placed = body(), body(protocol="body")
    a = inertial.return_map(7.93, 0.147, 0.0, 0.0)
    b = placed.return_map(7.93, 0.147, 0.0, 0.0)
    # Same touchdown (θ = 0), different next touchdown height (θ_{n+1} ≠ 0).
    assert a.sweep == b.sweep and a.delta != b.delta
