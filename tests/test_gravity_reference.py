"""The exact map with gravity against the SciPy DOP853 reference in tests/reference."""

from __future__ import annotations

import math

from hypothesis import assume, given, settings
from hypothesis import strategies as st

from helpers import inside, make_hopper
from reference import scipy_gravity
from slipfast import Status

OURS = {"rtol": 1e-12, "atol": 1e-13}


@st.composite
def cases(draw):
    law = draw(st.sampled_from(["linear", "air", "air_lls"]))
    p = draw(st.floats(20.0, 3000.0))
    m = draw(st.floats(0.5, 5.0))
    eta0 = draw(st.floats(0.5, 2.0))
    beta = draw(st.floats(0.6, 1.45))
    g = draw(st.sampled_from([9.81, 1.62, 3.7]))
    v = draw(st.floats(1.0, 20.0))
    frac = draw(st.floats(0.02, 0.98))
    return law, p, m, eta0, beta, g, v, inside(beta, frac)


def _margin(ref, eta0, beta, g):
    """Distance of the reference's liftoff from the REVERSAL and STUMBLE thresholds."""
    v_lo, d_lo = ref["v_lo"], ref["delta_lo"]
    if math.isnan(v_lo):
        return math.inf
    vx, vy = v_lo * math.cos(d_lo), v_lo * math.sin(d_lo)
    y_lo = eta0 * math.cos(ref["sweep"] + beta - math.pi / 2)
    disc = vy * vy + 2 * g * (y_lo - eta0 * math.sin(beta))
    return min(abs(vx) / v_lo, abs(disc) / v_lo**2)


@settings(max_examples=40)
@given(cases())
def test_exact_map_matches_scipy_dop853(case):
    law, p, m, eta0, beta, g, v, d = case
    hopper = make_hopper(law, p, m, eta0, beta, g)
    ours = hopper.return_map(v, d, stance="gravity", **OURS)
    ref = scipy_gravity.return_map(law, p, m, eta0, beta, g, v, d)
    # The reference declines compressions below 1e-10 η0 (near glancing contact).
    assume(ref["status"] != scipy_gravity.STATUS["NUMERICAL_FAILURE"])
    if int(ours.status) != ref["status"]:
        assert _margin(ref, eta0, beta, g) < 1e-8, (ours, ref)
        return
    if ours.status in (Status.OK, Status.REVERSAL, Status.STUMBLE):
        assert abs(ours.sweep - ref["sweep"]) < 1e-8
        assert abs(ours.delta_lo - ref["delta_lo"]) < 1e-8
        assert abs(ours.v_lo - ref["v_lo"]) < 1e-8 * v
    if ours.status == Status.OK:
        assert abs(ours.delta - ref["delta"]) < 1e-8
        assert abs(ours.v - ref["v"]) < 1e-8 * v


def test_a_short_stiff_stance_is_not_taken_in_one_step():
    """A near-glancing stance of a stiff air spring lasts 9 ms: DOP853 once covered it in one
    step and missed δ by 3e-9 at rtol 1e-10; now every stance takes at least a few steps."""
    law, p, m, eta0, beta, v, delta = ("air", 1686.2003186692452, 9.42163554876626,
                                       0.9180955562207758, 0.9039400649717092, 5.10675690935577,
                                       -0.45231012476922117)  # fmt: skip
    hopper = make_hopper(law, p, m, eta0, beta)
    ref = scipy_gravity.return_map(law, p, m, eta0, beta, 9.81, v, delta, rtol=1e-13, atol=1e-13)
    for method in ["dop853", "dopri5"]:
        ours = hopper.return_map(v, delta, stance="gravity", method=method)
        assert ours.status == Status.OK
        assert abs(ours.delta - ref["delta"]) < 1e-9, method
        assert abs(ours.t_stance - ref["t_stance"]) < 1e-11
