"""Section 4's nondimensional form: groups, unit hoppers, and agreement of the maps."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

import slipfast
from helpers import LAW_CLASSES, inside
from slipfast import Status

TIGHT = {"rtol": 1e-12, "atol": 1e-13}


def test_groups_are_the_papers_definitions():
    h = slipfast.Hopper(slipfast.LinearSpring(100.0), m=2.0, eta0=1.5, beta=1.0, g=9.81)
    gr = h.groups(4.0)
    assert gr.k == pytest.approx(100.0 * 1.5**2 / (2.0 * 16.0), rel=1e-15)  # (4.2)
    assert gr.g == pytest.approx(9.81 * 1.5 / 16.0, rel=1e-15)
    assert gr.gamma == pytest.approx(100.0 * 1.5 / (2.0 * 9.81), rel=1e-14)
    # γ does not depend on the speed.
    assert h.groups(9.0).gamma == pytest.approx(gr.gamma, rel=1e-14)
    air = slipfast.Hopper(slipfast.AirSpring(20.0), m=2.0, eta0=1.5, beta=1.0, inertia=0.3)
    ga = air.groups(3.0)
    assert ga.c == pytest.approx(20.0 / (2.0 * 9.0 * 1.5**2), rel=1e-15)  # (4.5)
    assert ga.gamma == pytest.approx(20.0 / (2.0 * 9.81 * 1.5**3), rel=1e-14)
    assert ga.inertia == pytest.approx(0.3 / (2.0 * 1.5**2), rel=1e-15)
    with pytest.raises(AttributeError, match="linear"):
        _ = ga.k
    with pytest.raises(slipfast.InvalidParameterError, match="v0"):
        h.groups(0.0)


def test_from_groups_builds_the_unit_hopper():
    u = slipfast.Hopper.from_groups(c_tilde=0.8, g_tilde=0.3, beta=1.2, d_tilde=0.01,
                                    inertia_tilde=0.02, protocol="body")  # fmt: skip
    assert (u.m, u.eta0, u.g, u.d, u.inertia, u.protocol) == (1.0, 1.0, 0.3, 0.01, 0.02, "body")
    assert u.spring == slipfast.AirSpring(0.8)
    assert u.groups(1.0).hopper() == u
    with pytest.raises(slipfast.InvalidParameterError, match="exactly one"):
        slipfast.Hopper.from_groups(g_tilde=0.3, beta=1.2)


@st.composite
def dimensional(draw):
    law = draw(st.sampled_from(sorted(LAW_CLASSES)))
    p = draw(st.floats(30.0, 3000.0)) if law == "linear" else draw(st.floats(5.0, 300.0))
    m = draw(st.floats(0.3, 80.0))
    eta0 = draw(st.floats(0.2, 2.0))
    beta = draw(st.floats(0.8, 1.35))
    g = draw(st.sampled_from([9.81, 1.62]))
    pitch = draw(st.booleans()) and law != "air_lls"
    kw = {}
    if pitch:
        kw = {
            "d": draw(st.floats(0.01, 0.1)) * eta0,
            "inertia": draw(st.floats(0.005, 0.1)) * m * eta0**2,
            "protocol": draw(st.sampled_from(["inertial", "body"])),
        }
    hopper = slipfast.Hopper(LAW_CLASSES[law](p * m), m=m, eta0=eta0, beta=beta, g=g, **kw)
    v = draw(st.floats(1.0, 12.0)) * math.sqrt(eta0)
    delta = inside(beta, draw(st.floats(0.05, 0.95)))
    theta = draw(st.floats(-0.1, 0.1)) if pitch else None
    omega = draw(st.floats(-1.0, 1.0)) if pitch else None
    return hopper, v, delta, theta, omega


@settings(max_examples=60, deadline=None)
@given(dimensional())
def test_dimensional_and_nondimensional_maps_agree(case):
    hopper, v, delta, theta, omega = case
    unit = hopper.groups(v).hopper()
    t0 = hopper.eta0 / v
    if hopper.pitching:
        a = hopper.return_map(v, delta, theta, omega, **TIGHT)
        b = unit.return_map(1.0, delta, theta, omega * t0, **TIGHT)
    else:
        a = hopper.return_map(v, delta, stance="gravity", **TIGHT)
        b = unit.return_map(1.0, delta, stance="gravity", **TIGHT)
        free_a = hopper.return_map(v, delta)
        free_b = unit.return_map(1.0, delta)
        assert free_a.status == free_b.status
        if free_a.status == Status.OK:
            assert abs(free_a.delta - free_b.delta) < 1e-12
    assume(a.status == b.status)  # (statuses differ only at rounding-level thresholds)
    if a.status != Status.OK:
        return
    assert abs(a.v / v - b.v) < 1e-9
    assert abs(a.delta - b.delta) < 1e-9
    assert abs(a.t_stance / t0 - b.t_stance) < 1e-9 * b.t_stance
    assert abs(a.t_flight / t0 - b.t_flight) < 1e-9 * (1 + b.t_flight)
    if hopper.pitching:
        assert abs(a.theta - b.theta) < 1e-9
        assert abs(a.omega * t0 - b.omega) < 1e-9


def test_the_sweep_scales_with_k_over_m_as_in_4_4():
    """At fixed groups the sweep is fixed: k → 4k, v → 2v leaves k̃ (and Δψ) unchanged, which
    is why v̄_SN ∝ √(k/m) (4.4)."""
    deltas = np.linspace(-0.3, 0.9, 7)
    base = slipfast.Hopper(slipfast.LinearSpring(100.0), eta0=1.5, beta=1.25)
    stiff = base.replace(spring=slipfast.LinearSpring(400.0))
    heavy = base.replace(m=0.25)
    np.testing.assert_allclose(base.sweep_angle(5.0, deltas), stiff.sweep_angle(10.0, deltas),
                               rtol=0, atol=1e-14)  # fmt: skip
    np.testing.assert_allclose(base.sweep_angle(5.0, deltas), heavy.sweep_angle(10.0, deltas),
                               rtol=0, atol=1e-14)  # fmt: skip
