"""The gravity-free stance and return maps (2.14)–(2.20): values, statuses, derivatives."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st
from scipy import optimize

import slipfast
from helpers import inside, make_hopper
from reference import scipy_map
from slipfast import Status

FIG7 = {"k": 100.0, "m": 1.0, "eta0": 1.5, "beta": 1.25}  # Figures 3, 6 and 7


def fig7_hopper(**changes):
    p = {**FIG7, **changes}
    return slipfast.Hopper(slipfast.LinearSpring(p["k"]), m=p["m"], eta0=p["eta0"], beta=p["beta"])


@st.composite
def map_cases(draw):
    law = draw(st.sampled_from(["linear", "air", "air_lls"]))
    p = draw(st.floats(0.5, 3000.0))
    m = draw(st.floats(0.2, 50.0))
    eta0 = draw(st.floats(0.3, 2.0))
    beta = draw(st.floats(0.1, math.pi / 2 - 0.1))
    g = draw(st.sampled_from([9.81, 1.62, 0.0]) | st.floats(0.0, 30.0))
    v = draw(st.floats(0.3, 40.0))
    frac = draw(st.floats(1e-6, 1 - 1e-6))
    return law, p, m, eta0, beta, g, v, inside(beta, frac)


def _margins(ref, beta, eta0, g, v):
    """How far the reference's deciding quantities are from each status threshold."""
    dpsi, dlo = ref["sweep"], ref["delta_lo"]
    dh = 2 * eta0 * math.cos(beta + dpsi / 2) * math.sin(dpsi / 2)
    out = [abs(v * v - 2 * g * dh) / (v * v)]
    if not math.isnan(dlo):
        out.append(abs(dlo - math.pi / 2))
        out.append(abs(dh) / eta0)
        out.append(abs(math.sin(dlo)))
        one_minus_s = 2 * g * dh / (v * v)
        out.append(abs(math.sin(dlo) ** 2 + one_minus_s * math.cos(dlo) ** 2))
    return min(out)


@given(map_cases())
def test_return_map_matches_the_scipy_reference(case):
    law, p, m, eta0, beta, g, v, d = case
    hopper = make_hopper(law, p, m, eta0, beta, g)
    ours = hopper.return_map(v, d, derivative=True)
    ref = scipy_map.return_map(law, p, m, eta0, beta, g, v, d)
    if int(ours.status) != ref["status"]:
        # Only allowed within rounding of a threshold (both sides compute Δψ to ~1e-15).
        assert _margins(ref, beta, eta0, g, v) < 1e-11, (ours, ref)
        return
    assert abs(ours.sweep - ref["sweep"]) <= 1e-12
    if ours.status == Status.OK:
        assert ours.v == v
        # δ_{n+1} inherits Δψ's error through dδ_{n+1}/dΔψ, large at the gap's edges.
        amplification = 1 + abs(ours.ddelta) + abs(ours.ddelta / (ours.dsweep or 1.0))
        assert abs(ours.delta - ref["delta"]) <= 1e-12 * amplification
        assert abs(ours.v_lo - ref["v_lo"]) <= 1e-12 * v
        assert abs(ours.delta_lo - ref["delta_lo"]) <= 1e-12
    else:
        assert math.isnan(ours.delta) and math.isnan(ours.v)


def test_every_status_occurs_and_matches_the_reference():
    seen = set()
    rng = np.random.default_rng(7)
    for v in [0.6, 1.0, 1.75, 3.5, 5.0, 6.0, 9.0]:
        hopper = fig7_hopper()
        deltas = np.concatenate([rng.uniform(-0.5, 1.4, 60), [1.25, 1.3, -0.4]])
        res = hopper.return_map(v, deltas)
        for d, s in zip(deltas, res.status, strict=True):
            ref = scipy_map.return_map("linear", 100.0, 1.0, 1.5, 1.25, 9.81, v, float(d))
            assert s == ref["status"], (v, d)
            seen.add(int(s))
    assert seen == {0, 1, 2, 3, 4}


def test_figure_3_cases_and_their_statuses():
    # Figure 3: k = 100, m = 1, η0 = 1.5, β = 1.25, v̄ = 1.75, 3.5, 5, 6 for cases (a)–(d).
    hopper = fig7_hopper()
    beta = 1.25
    lo, hi = hopper.touchdown_range
    deltas = np.linspace(lo, hi, 2001)[1:-1]
    for v, case in [(1.75, "a"), (3.5, "b"), (5.0, "c"), (6.0, "d")]:
        sweep = hopper.sweep_angle(v, deltas)
        res = hopper.return_map(v, deltas)
        peak = sweep.max()
        if case == "a":
            assert peak < math.pi / 2 - beta
        elif case == "b":
            assert math.pi / 2 - beta < peak < math.pi - 2 * beta
        else:
            assert peak > math.pi - 2 * beta
        stumbles = res.status == Status.STUMBLE
        # (2.26) fails in the interior only in case (d): a gap between the fixed points.
        if case == "d":
            assert stumbles.any()
            gap = deltas[stumbles]
            assert gap.min() > 0 and gap.max() < beta
        else:
            assert not (stumbles & (deltas > 0)).any()
    # Case (a): the leg is still forward at liftoff; steep touchdowns reverse.
    steep = hopper.return_map(1.75, np.linspace(1.0, beta - 1e-6, 50))
    assert (steep.status == Status.REVERSAL).any()
    assert np.all(steep.delta_lo[steep.status == Status.REVERSAL] >= math.pi / 2)


def test_low_speed_gaps_at_negative_delta_are_missing_liftoff_energy():
    # SPEC §4.7: the "gaps below v̄_SN at δ < 0" are v_LO² < 0, not failures of (2.26).
    hopper = fig7_hopper()
    res = hopper.return_map(0.8, np.linspace(-0.3, -0.01, 50))
    assert (res.status == Status.NO_LIFTOFF_ENERGY).any()
    assert not (res.status == Status.STUMBLE).any()


def test_speed_is_conserved_exactly():
    hopper = fig7_hopper()
    v = np.array([2.0, 4.4, 5.0, 7.3, 11.0])
    res = hopper.return_map(v[:, None], np.linspace(-0.2, 1.2, 30)[None, :])
    ok = res.ok
    assert ok.any()
    np.testing.assert_array_equal(res.v[ok], np.broadcast_to(v[:, None], ok.shape)[ok])


def test_second_component_is_equation_2_20():
    hopper = fig7_hopper()
    g, eta0, beta = 9.81, 1.5, 1.25
    for v, d in [(5.0, 0.3), (5.0, 0.9), (4.4, 0.5), (7.0, 1.1), (7.0, 0.02)]:
        res = hopper.return_map(v, d)
        assert res.status == Status.OK
        dpsi = res.sweep
        cos_next = math.sqrt(
            1 - 2 * g * eta0 / v**2 * (math.sin(beta + dpsi) - math.sin(beta))
        ) * math.cos(d + math.pi - dpsi - 2 * beta)
        assert abs(math.cos(res.delta) - cos_next) < 1e-14
        # stance map (2.18)
        assert abs(res.delta_lo - (d + math.pi - dpsi - 2 * beta)) < 1e-15
        v_lo = math.sqrt(v**2 + 2 * g * eta0 * (math.sin(beta) - math.sin(beta + dpsi)))
        assert abs(res.v_lo - v_lo) < 1e-13


def test_stance_map_agrees_with_the_return_maps_liftoff():
    hopper = fig7_hopper()
    deltas = np.linspace(-0.3, 1.24, 40)
    step = hopper.return_map(5.5, deltas, derivative=True)
    stance = hopper.stance_map(5.5, deltas, derivative=True)
    np.testing.assert_array_equal(stance.sweep, step.sweep)
    np.testing.assert_array_equal(stance.delta_lo, step.delta_lo)
    np.testing.assert_array_equal(stance.v_lo, step.v_lo)
    np.testing.assert_array_equal(stance.dsweep, step.dsweep)
    np.testing.assert_array_equal(stance.status, step.liftoff.status)
    assert (step.status == Status.STUMBLE).any()


def _richardson(f, x, h):
    d1 = (f(x + h) - f(x - h)) / (2 * h)
    d2 = (f(x + h / 2) - f(x - h / 2)) / h
    return (4 * d2 - d1) / 3


@given(map_cases())
def test_exact_derivatives_match_finite_differences(case):
    law, p, m, eta0, beta, g, v, d = case
    hopper = make_hopper(law, p, m, eta0, beta, g)
    lo, hi = hopper.touchdown_range
    h = 1e-4 * min(1.0, (d - lo), (hi - d))
    assume(h > 1e-9)
    res = hopper.return_map(v, d, derivative=True)
    # Sweep derivative: always defined inside the range.
    fd = _richardson(lambda x: hopper.sweep_angle(v, x), d, h)
    assume(abs(res.dsweep) < 1e3)
    assert abs(res.dsweep - fd) <= 1e-6 * (1 + abs(res.dsweep))
    nearby = hopper.return_map(v, np.array([d - h, d - h / 2, d + h / 2, d + h]))
    assume(res.status == Status.OK and bool(np.all(nearby.ok)))
    assume(abs(res.ddelta) < 1e3)
    fd = _richardson(lambda x: hopper.return_map(v, x).delta, d, h)
    assert abs(res.ddelta - fd) <= 1e-6 * (1 + abs(res.ddelta))


def _fixed_points(hopper, v):
    """δ̄ with Δψ(v̄, δ̄) = π − 2β (section 2.1.3), bracketed on a fine grid."""
    beta = hopper.beta
    target = math.pi - 2 * beta
    grid = np.linspace(1e-6, beta - 1e-9, 4001)
    f = hopper.sweep_angle(v, grid) - target
    roots = []
    for i in np.nonzero(np.sign(f[:-1]) != np.sign(f[1:]))[0]:
        roots.append(
            optimize.brentq(
                lambda x: hopper.sweep_angle(v, x) - target,
                grid[i],
                grid[i + 1],
                xtol=1e-15,
                rtol=4 * np.finfo(float).eps,
            )
        )
    return roots


@pytest.mark.parametrize(
    ("spring", "eta0", "beta", "v"),
    [
        (slipfast.LinearSpring(100.0), 1.5, 1.25, 5.0),  # Figure 7
        (slipfast.LinearSpring(100.0), 1.5, 1.25, 5.9),
        (slipfast.LinearSpring(10.0), 1.25, math.pi / 4, 3.95),  # Figure 9's spring
        (slipfast.AirSpring(10.0), 1.25, 1.25, 4.5),  # Figure 11 (η0 = 1.25, SPEC §4.1)
        (slipfast.AirSpringLLS(10.0), 1.25, 1.25, 6.0),
    ],
)
def test_derivative_at_a_fixed_point_is_lambda_2_of_2_24(spring, eta0, beta, v):
    hopper = slipfast.Hopper(spring, eta0=eta0, beta=beta)
    roots = _fixed_points(hopper, v)
    assert roots, "no fixed point found"
    g = hopper.g
    for db in roots:
        res = hopper.return_map(v, db, derivative=True)
        assert res.status == Status.OK
        assert abs(res.delta - db) < 1e-12  # a fixed point of P
        assert abs(res.delta_lo - db) < 1e-12  # symmetric stance: δ_LO = δ (section 2.1.3)
        lam = 1 - (1 + g * eta0 * math.cos(beta) / (math.tan(db) * v**2)) * res.dsweep
        assert abs(res.ddelta - lam) < 1e-10 * (1 + abs(lam))


def test_undefined_points_do_not_disturb_the_rest_of_a_batch():
    hopper = fig7_hopper()
    deltas = np.array([0.3, 1.3, np.nan, 0.9, -0.6, 0.5, 0.62])
    batch = hopper.return_map(6.0, deltas, derivative=True)
    for i, d in enumerate(deltas):
        if batch.status[i] == Status.TOUCHDOWN_OUT_OF_RANGE:
            # A point alone is a scalar call: it raises where the batch marks the point.
            with pytest.raises(slipfast.InvalidParameterError, match="delta must lie in"):
                hopper.return_map(6.0, float(d), derivative=True)
            continue
        one = hopper.return_map(6.0, float(d), derivative=True)
        assert int(one.status) == batch.status[i]
        for name in ["v", "delta", "v_lo", "delta_lo", "sweep", "ddelta", "dsweep"]:
            a, b = getattr(one, name), getattr(batch, name)[i]
            assert (math.isnan(a) and math.isnan(b)) or a == b, name
    assert batch.status[1] == Status.TOUCHDOWN_OUT_OF_RANGE
    assert batch.status[2] == Status.NAN_INPUT
    assert batch.status[4] == Status.TOUCHDOWN_OUT_OF_RANGE
    undefined = batch.status != Status.OK
    assert np.all(np.isnan(batch.delta[undefined])) and np.all(np.isnan(batch.ddelta[undefined]))
    assert np.all(np.isfinite(batch.delta[~undefined]))


def test_nan_speed_gives_a_status_not_an_error():
    hopper = fig7_hopper()
    res = hopper.return_map(np.array([5.0, np.nan]), 0.3)
    assert list(res.status) == [Status.OK, Status.NAN_INPUT]


def test_iterating_the_map_converges_to_the_stable_gait():
    # Figure 7 at v̄ = 5: the smaller fixed point is stable (|λ₂| < 1), an attractor of P.
    hopper = fig7_hopper()
    roots = _fixed_points(hopper, 5.0)
    stable = min(roots)
    lam = hopper.return_map(5.0, stable, derivative=True).ddelta
    assert abs(lam) < 1
    d = stable + 0.02
    for _ in range(400):
        d = hopper.return_map(5.0, d).delta
    assert abs(d - stable) < 1e-10
