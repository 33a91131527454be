"""The exact map with gravity in stance (2.6), d = 0: conservation, limits, symmetry, statuses."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import optimize

import slipfast
from slipfast import IntegrationError, Status

TIGHT = {"rtol": 1e-12, "atol": 1e-13}


def fig4(k=100.0, beta=1.0):
    # Figure 4(d): k = 100, m = 1, η0 = 1.5, β = 1.0, v = 8
    return slipfast.Hopper(slipfast.LinearSpring(k), m=1.0, eta0=1.5, beta=beta)


def test_energy_is_conserved_over_many_strides():
    hopper = fig4()
    v, d = 8.0, 0.2
    for _ in range(50):
        step = hopper.return_map(v, d, stance="gravity", **TIGHT)
        assert step.status == Status.OK
        v, d = step.v, step.delta
    assert abs(v - 8.0) < 1e-9


def test_speed_is_conserved_to_integration_accuracy_across_a_batch():
    hopper = slipfast.Hopper(slipfast.AirSpring(30.0), eta0=1.25, beta=1.1)
    deltas = np.linspace(-0.2, 1.0, 60)
    res = hopper.return_map(9.0, deltas, stance="gravity", **TIGHT)
    assert res.ok.sum() > 20
    assert np.all(np.abs(res.v[res.ok] - 9.0) < 1e-9)


@pytest.mark.parametrize(
    "spring", [slipfast.LinearSpring(300.0), slipfast.AirSpring(20.0), slipfast.AirSpringLLS(20.0)]
)
def test_vanishing_gravity_gives_the_quadrature_sweep(spring):
    # g → 0: the stance is the integrable central-force problem (2.7) and Δψ is (2.10).
    hopper = slipfast.Hopper(spring, eta0=1.5, beta=1.2, g=0.0)
    for d in [-0.2, 0.2, 0.6, 1.0]:
        exact = hopper.stance_map(6.0, d, stance="gravity", **TIGHT)
        free = hopper.stance_map(6.0, d)
        assert exact.status == Status.OK
        assert abs(exact.sweep - free.sweep) < 1e-9, (d, exact.sweep, free.sweep)
        assert abs(exact.delta_lo - free.delta_lo) < 1e-9
        assert abs(exact.v_lo - 6.0) < 1e-9


def test_period_one_gaits_have_symmetric_stance():
    # Figure 4(d)'s hopper at v = 8: a fixed point of the exact map, with δ_LO = δ̄ and the leg
    # sweeping π − 2β (liftoff at the touchdown height).
    hopper = fig4()
    v = 8.0

    def f(d):
        return hopper.return_map(v, d, stance="gravity", **TIGHT).delta - d

    grid = np.linspace(0.01, 0.95, 95)
    values = np.array([f(d) for d in grid])
    sign_changes = np.nonzero(np.sign(values[:-1]) * np.sign(values[1:]) < 0)[0]
    assert len(sign_changes) >= 1
    i = sign_changes[0]
    fixed = optimize.brentq(f, grid[i], grid[i + 1], xtol=1e-14)
    stance = hopper.stance_map(v, fixed, stance="gravity", **TIGHT)
    assert abs(stance.delta_lo - fixed) < 1e-9
    assert abs(stance.sweep - (math.pi - 2 * hopper.beta)) < 1e-9
    assert abs(stance.v_lo - v) < 1e-9


def test_failures_have_their_statuses():
    assert fig4(k=5.0).return_map(3.0, 0.3, stance="gravity").status == Status.FALL
    steep = slipfast.Hopper(slipfast.LinearSpring(100.0), eta0=1.5, beta=1.4)
    assert steep.return_map(1.0, 1.35, stance="gravity").status == Status.REVERSAL
    assert fig4().return_map([8.0], 1.2, stance="gravity").status[0] == (
        Status.TOUCHDOWN_OUT_OF_RANGE
    )
    assert fig4().return_map(8.0, math.nan, stance="gravity").status == Status.NAN_INPUT
    # Stumbles: Figure 3(d)'s hopper (k = 100, η0 = 1.5, β = 1.25, v = 6) has a gap with
    # gravity in stance too.
    fig3 = slipfast.Hopper(slipfast.LinearSpring(100.0), eta0=1.5, beta=1.25)
    deltas = np.linspace(-0.32, 1.24, 300)
    res = fig3.return_map(6.0, deltas, stance="gravity")
    assert (res.status == Status.STUMBLE).any()
    stumbles = res.status == Status.STUMBLE
    assert np.all(np.isnan(res.delta[stumbles]))


def test_integrator_bounds_raise_for_one_point_and_mark_a_batch():
    hopper = fig4()
    with pytest.raises(IntegrationError, match="no liftoff"):
        hopper.return_map(8.0, 0.3, stance="gravity", max_steps=3)
    res = hopper.return_map([8.0, 8.0], [0.3, 0.4], stance="gravity", max_steps=3)
    assert list(res.status) == [Status.NO_LIFTOFF, Status.NO_LIFTOFF]
    assert np.all(np.isnan(res.delta))


@pytest.mark.parametrize(
    ("kw", "name"),
    [
        ({"rtol": 0.0}, "rtol"),
        ({"atol": -1.0}, "atol"),
        ({"rtol": 1e-17}, "rtol"),
        ({"max_steps": 0}, "max_steps"),
    ],
)
def test_bad_tolerances_are_value_errors(kw, name):
    with pytest.raises(slipfast.InvalidParameterError, match=name):
        fig4().return_map(8.0, 0.3, stance="gravity", **kw)
    with pytest.raises(slipfast.InvalidParameterError, match=name):
        fig4().return_map([8.0], 0.3, stance="gravity", **kw)


def test_the_pitch_state_belongs_to_pitching_hoppers():
    h = slipfast.Hopper(slipfast.LinearSpring(100.0), eta0=1.5, beta=1.0, d=0.1, inertia=0.02)
    with pytest.raises(slipfast.InvalidParameterError, match="d = 0"):
        h.return_map(8.0, 0.3, stance="gravity-free")
    with pytest.raises(slipfast.InvalidParameterError, match="d > 0"):
        fig4().return_map(8.0, 0.3, theta=0.1, stance="gravity")
    with pytest.raises(slipfast.InvalidParameterError, match="d > 0"):
        fig4().return_map([8.0], 0.3, omega=[0.1])


def test_scalar_and_batch_paths_agree():
    hopper = fig4()
    deltas = [0.1, 0.3, 0.9, 1.3]
    batch = hopper.return_map(8.0, deltas, stance="gravity")
    for i, d in enumerate(deltas):
        if batch.status[i] == Status.TOUCHDOWN_OUT_OF_RANGE:
            with pytest.raises(slipfast.InvalidParameterError, match="delta must lie in"):
                hopper.return_map(8.0, d, stance="gravity")
            continue
        one = hopper.return_map(8.0, d, stance="gravity")
        assert int(one.status) == batch.status[i]
        for name in ["v", "delta", "v_lo", "delta_lo", "sweep"]:
            a, b = getattr(one, name), getattr(batch, name)[i]
            assert (math.isnan(a) and math.isnan(b)) or a == b
