"""Exact Jacobians of the maps with gravity in stance against finite differences.

The Jacobian comes from the variational equations integrated with the state plus the saltation
terms at liftoff and touchdown; here it is compared with central differences of the map itself
at tight tolerances. With step h = 1e-5 and a map accurate to ~1e-12, the differences carry
~h² truncation and ~1e-12/h rounding: ~1e-7 absolute, hence the 1e-6 tolerances.
"""

from __future__ import annotations

import numpy as np
from hypothesis import assume, given, settings
from hypothesis import strategies as st

import slipfast
from helpers import LAW_CLASSES, inside
from slipfast import Status

TIGHT = {"rtol": 1e-13, "atol": 1e-14}
H = 1e-5


def _central(f, x: np.ndarray) -> np.ndarray:
    """Central differences of a vector map f at x, columns the inputs."""
    cols = []
    for j in range(x.size):
        e = np.zeros_like(x)
        e[j] = H
        cols.append((f(x + e) - f(x - e)) / (2 * H))
    return np.stack(cols, axis=1)


@st.composite
def point_mass(draw):
    law = draw(st.sampled_from(sorted(LAW_CLASSES)))
    p = draw(st.floats(30.0, 3000.0)) if law == "linear" else draw(st.floats(5.0, 200.0))
    eta0 = draw(st.floats(0.5, 2.0))
    beta = draw(st.floats(0.8, 1.35))
    v = draw(st.floats(2.0, 12.0))
    delta = inside(beta, draw(st.floats(0.1, 0.9)))
    return slipfast.Hopper(LAW_CLASSES[law](p), eta0=eta0, beta=beta), v, delta


@settings(max_examples=80, deadline=None)
@given(point_mass())
def test_point_mass_jacobian_matches_central_differences(case):
    hopper, v, delta = case
    res = hopper.return_map(v, delta, stance="gravity", derivative=True, **TIGHT)
    assume(res.status == Status.OK)

    def f(x):
        r = hopper.return_map(float(x[0]), float(x[1]), stance="gravity", **TIGHT)
        return np.array([r.v, r.delta])

    # Stay away from the edges where a nearby point changes status.
    fd = _central(f, np.array([v, delta]))
    assume(np.all(np.isfinite(fd)))
    assert res.jacobian is not None
    np.testing.assert_allclose(res.jacobian, fd, rtol=1e-6, atol=1e-6)
    # Energy: v_{n+1} = v_n for every touchdown state.
    np.testing.assert_allclose(res.jacobian[0], [1.0, 0.0], atol=1e-9)
    assert res.ddelta == res.jacobian[1, 1]


@st.composite
def pitching(draw):
    law = draw(st.sampled_from(["linear", "air"]))
    p = draw(st.floats(60.0, 400.0)) if law == "linear" else draw(st.floats(10.0, 100.0))
    beta = draw(st.floats(0.9, 1.2))
    d = draw(st.floats(0.005, 0.2))
    inertia = draw(st.floats(0.005, 0.1))
    protocol = draw(st.sampled_from(["inertial", "body"]))
    hopper = slipfast.Hopper(
        LAW_CLASSES[law](p), eta0=1.0, beta=beta, d=d, inertia=inertia, protocol=protocol
    )
    v = draw(st.floats(3.0, 8.0))
    delta = inside(beta, draw(st.floats(0.2, 0.8)))
    theta = draw(st.floats(-0.2, 0.2))
    omega = draw(st.floats(-2.0, 2.0))
    return hopper, np.array([v, delta, theta, omega])


@settings(max_examples=60, deadline=None)
@given(pitching())
def test_pitching_jacobian_matches_central_differences(case):
    hopper, x = case
    res = hopper.return_map(*x, derivative=True, **TIGHT)
    assume(res.status == Status.OK)

    def f(y):
        r = hopper.return_map(*map(float, y), **TIGHT)
        return np.array([r.v, r.delta, r.theta, r.omega])

    fd = _central(f, x)
    assume(np.all(np.isfinite(fd)))
    assert res.jacobian is not None and res.jacobian.shape == (4, 4)
    np.testing.assert_allclose(res.jacobian, fd, rtol=1e-6, atol=1e-6)


def test_batch_jacobians_equal_the_scalar_ones():
    hopper = slipfast.Hopper(slipfast.LinearSpring(100.0), eta0=1.5, beta=1.0)
    deltas = np.array([0.1, 0.3, 1.3])
    batch = hopper.return_map(8.0, deltas, stance="gravity", derivative=True)
    assert batch.jacobian is not None and batch.jacobian.shape == (3, 2, 2)
    for i, d in enumerate(deltas):
        if batch.status[i] == Status.TOUCHDOWN_OUT_OF_RANGE:  # a scalar call raises there
            assert np.all(np.isnan(batch.jacobian[i]))
            continue
        one = hopper.return_map(8.0, float(d), stance="gravity", derivative=True)
        if one.status == Status.OK:
            np.testing.assert_array_equal(one.jacobian, batch.jacobian[i])
        else:
            assert np.all(np.isnan(batch.jacobian[i]))
    eig = batch.eigenvalues
    assert eig is not None and eig.shape == (3, 2)
    assert np.all(np.isnan(eig[2]))


def test_values_with_and_without_derivatives_agree_to_integration_accuracy():
    hopper = slipfast.Hopper(slipfast.AirSpring(20.0), eta0=1.0, beta=1.1, d=0.05, inertia=0.03)
    plain = hopper.return_map(4.0, 0.3, 0.05, -0.4)
    deriv = hopper.return_map(4.0, 0.3, 0.05, -0.4, derivative=True)
    for name in ["v", "delta", "theta", "omega", "sweep"]:
        assert abs(getattr(plain, name) - getattr(deriv, name)) < 1e-8
