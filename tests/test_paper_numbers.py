"""The paper's qualitative results as tests: Figure 3's four cases, Figure 4's stable gaits with
gravity in stance, and the period-doubling cascade of Figure 7's hopper (docs/paper-notes.md)."""

from __future__ import annotations

import math

import numpy as np
import pytest

import slipfast
from slipfast import Status


@pytest.mark.parametrize(("v", "case"), [(1.75, "a"), (3.5, "b"), (5.0, "c"), (6.0, "d")])
def test_figure_3_four_cases(v, case):
    """Figure 3 (k = 100, m = 1, η0 = 1.5, β = 1.25), section 2.1.5: (a) Δψ_max < π/2 − β;
    (b) π/2 − β ≤ Δψ_max < π − 2β; (c) π − 2β < Δψ_max and (2.26) holds everywhere;
    (d) π − 2β < Δψ_max and (2.26) fails inside the range."""
    h = slipfast.Hopper(slipfast.LinearSpring(100.0), eta0=1.5, beta=1.25)
    d = np.linspace(h.beta - math.pi / 2, h.beta, 20001)[1:-1]
    top = float(np.max(h.sweep_angle(v, d)))
    stumbles = bool(np.any(h.return_map(v, d).status == Status.STUMBLE))
    low, high = math.pi / 2 - h.beta, math.pi - 2 * h.beta
    expected = {
        "a": top < low,
        "b": low <= top < high,
        "c": top > high and not stumbles,
        "d": top > high and stumbles,
    }
    assert expected[case], (v, top, low, high, stumbles)


@pytest.mark.parametrize(
    ("k", "beta", "v"),
    [(2000.0, 0.95, 45.0), (1000.0, 0.95, 35.0), (250.0, 0.95, 15.0),
     (2000.0, 1.0, 45.0), (1000.0, 1.0, 35.0), (250.0, 1.0, 15.0), (100.0, 1.0, 8.0)],
)  # fmt: skip
def test_figure_4_stable_gaits_with_gravity_in_stance(k, beta, v):
    """Figure 4 (m = 1, η0 = 1.5): stable gaits with gravity in stance at each (k, β, v)."""
    h = slipfast.Hopper(slipfast.LinearSpring(k), eta0=1.5, beta=beta)
    fps = h.fixed_points(v, stance="gravity")
    assert np.any(fps.stable), fps


def test_figure_4d_upper_sits_at_its_saddle_node():
    """Figure 4(d) upper (k = 100, β = 0.95, v = 8): the computed saddle node with gravity in
    stance is 8.0007, so v = 8 lies just below it (a slow passage, not a gait); the stable gait
    exists a little faster."""
    h = slipfast.Hopper(slipfast.LinearSpring(100.0), eta0=1.5, beta=0.95)
    v_sn = h.saddle_node_speed(stance="gravity")
    assert v_sn is not None and abs(v_sn / 8.0 - 1) < 2e-4
    assert np.any(h.fixed_points(8.01, stance="gravity").stable)


def test_figure_7_period_doubling_cascade_reaches_chaos_before_the_gap():
    """Chaos for the linear spring (docs/paper-notes.md): for Figure 7's hopper (k = 10,
    β = π/4), gravity-free, the lower gait period-doubles, a stable period-4 orbit follows,
    and λ > 0 before the gap opens."""
    h = slipfast.Hopper(slipfast.LinearSpring(10.0), eta0=1.5, beta=math.pi / 4)
    v_gp = h.gap_onset_speed()
    assert v_gp is not None
    assert any(o.stable for o in h.periodic_orbits(3.90, 2))
    assert any(o.stable for o in h.periodic_orbits(3.936, 4))
    v = np.linspace(3.945, v_gp * (1 - 1e-4), 25)
    res = h.lyapunov(v, full=True)
    assert np.all(res.status == Status.OK) and np.any(res.exponent > 0)
