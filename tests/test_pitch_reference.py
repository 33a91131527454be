"""The pitching map (d > 0, (2.4)) against the SciPy DOP853 reference in tests/reference.

The reference integrates the paper's polar equations (2.4); slipfast integrates the rigid body
in Cartesian coordinates: agreement checks the equations, the touchdown geometry of both
protocols, the liftoff and touchdown events and the flight.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import assume, event, given, settings
from hypothesis import strategies as st
from scipy.optimize import fsolve

import slipfast
from helpers import LAW_CLASSES, inside
from reference import scipy_pitch
from slipfast import Status

OURS = {"rtol": 1e-12, "atol": 1e-13}
NUMERICAL_FAILURE = 6


@st.composite
def cases(draw):
    law = draw(st.sampled_from(["linear", "air"]))
    p = draw(st.floats(40.0, 2000.0)) if law == "linear" else draw(st.floats(5.0, 300.0))
    m = draw(st.floats(0.5, 3.0))
    eta0 = draw(st.floats(0.6, 1.8))
    beta = draw(st.floats(0.7, 1.4))
    g = draw(st.sampled_from([9.81, 3.7]))
    d = draw(st.floats(0.001, 0.3)) * eta0
    inertia = draw(st.floats(0.002, 0.2)) * m * eta0**2
    protocol = draw(st.sampled_from(["inertial", "body"]))
    v = draw(st.floats(1.5, 15.0))
    theta = draw(st.floats(-0.3, 0.3))
    omega = draw(st.floats(-3.0, 3.0))
    delta = inside(beta, draw(st.floats(0.05, 0.95)))
    params = (law, p, m, eta0, beta, g, d, inertia, protocol)
    return params, (v, delta, theta, omega)


def _hopper(law, p, m, eta0, beta, g, d, inertia, protocol):
    return slipfast.Hopper(
        LAW_CLASSES[law](p),
        m=m,
        eta0=eta0,
        beta=beta,
        g=g,
        d=d,
        inertia=inertia,
        protocol=protocol,
    )


def _margin(ref, params):
    """How close the reference's step is to a status threshold (reversal, stumble)."""
    v_lo = ref["v_lo"]
    if math.isnan(v_lo):
        return math.inf
    return abs(ref["vx_lo"]) / v_lo


@settings(max_examples=60, deadline=None)
@given(cases())
def test_pitching_map_matches_scipy_dop853(case):
    params, state = case
    hopper = _hopper(*params)
    ref = scipy_pitch.return_map(*params, *state)
    assume(ref["status"] != NUMERICAL_FAILURE)
    try:
        ours = hopper.return_map(*state, **OURS)
    except slipfast.InvalidParameterError:
        # A scalar call whose touchdown enters no stance raises (a batch marks the point).
        assert ref["status"] == Status.TOUCHDOWN_OUT_OF_RANGE
        assert hopper.return_map(*([x] for x in state), **OURS).status[0] == ref["status"]
        event("status TOUCHDOWN_OUT_OF_RANGE")
        return
    event(f"status {Status(int(ours.status)).name}")
    if int(ours.status) != ref["status"]:
        # Only at a threshold: liftoff moving almost vertically, or a flight that grazes the
        # touchdown height (the reference reports its apex's distance via the status only).
        stumble_pair = {int(ours.status), ref["status"]} <= {Status.OK, Status.STUMBLE}
        assert _margin(ref, params) < 1e-8 or stumble_pair, (ours, ref)
        if stumble_pair:
            # A grazing flight: both agree on the liftoff.
            assert abs(ours.sweep - ref["sweep"]) < 1e-8
        return
    if ours.status in (Status.OK, Status.REVERSAL, Status.STUMBLE):
        v = state[0]
        assert abs(ours.sweep - ref["sweep"]) < 1e-8
        assert abs(ours.delta_lo - ref["delta_lo"]) < 1e-8
        assert abs(ours.v_lo - ref["v_lo"]) < 1e-8 * v
        assert abs(ours.t_stance - ref["t_stance"]) < 1e-8 * ref["t_stance"]
    if ours.status == Status.OK:
        for name in ["delta", "theta", "omega"]:
            assert abs(getattr(ours, name) - ref[name]) < 1e-7 * (1 + abs(ref[name])), name
        assert abs(ours.v - ref["v"]) < 1e-8 * v
        assert abs(ours.t_flight - ref["t_flight"]) < 1e-8 * (1 + ref["t_flight"])


FIGURE_5 = {
    "a": {"d": 0.015, "inertia": 2.25e-2, "v": 7.93},
    "b": {"d": 0.15, "inertia": 2.25e-4, "v": 8.26},
}
# Starting guesses (δ, θ, θ̇) for the search; panel (b)'s inertial gait pitches backwards fast.
GUESS = {
    ("a", "inertial"): [0.147, -0.01, -0.09],
    ("a", "body"): [0.130, -0.01, -0.08],
    ("b", "inertial"): [0.124, -0.32, -3.0],
    ("b", "body"): [0.134, 0.01, 0.09],
}


@pytest.mark.parametrize("panel", ["a", "b"])
@pytest.mark.parametrize("protocol", ["inertial", "body"])
def test_figure_5_period_one_gaits_are_fixed_points_of_the_reference(panel, protocol):
    """Figure 5 (k = 100, m = 1, η0 = 1.5, β = 1): a period-1 pitching gait near the caption's
    speeds. Found with slipfast's map and Jacobian at the energy of the caption's speed, then
    mapped once by the reference, which must return it."""
    fig = FIGURE_5[panel]
    hopper = slipfast.Hopper(
        slipfast.LinearSpring(100.0),
        eta0=1.5,
        beta=1.0,
        d=fig["d"],
        inertia=fig["inertia"],
        protocol=protocol,
    )
    v = fig["v"]

    def residual(x):
        r = hopper.return_map(v, *x, **OURS)
        return [r.delta - x[0], r.theta - x[1], r.omega - x[2]]

    x, _info, ok, msg = fsolve(residual, GUESS[panel, protocol], full_output=True, xtol=1e-13)
    assert ok == 1, msg
    step = hopper.return_map(v, *x, **OURS)
    assert step.status == Status.OK
    assert abs(step.v - v) < 1e-9  # the gait keeps its touchdown speed
    ref = scipy_pitch.return_map("linear", 100.0, 1.0, 1.5, 1.0, 9.81, fig["d"], fig["inertia"],
                                 protocol, v, *x)  # fmt: skip
    assert ref["status"] == 0
    np.testing.assert_allclose([ref["delta"], ref["theta"], ref["omega"]], x, atol=1e-8)
    assert abs(ref["v"] - v) < 1e-8
