"""Hostile inputs to the exact maps (gravity in stance): touchdowns at both ends of the touchdown
range, and the same hopper in any units.

Near glancing contact (δ → β − π/2) the stance is short and shallow: its compression is about η0
times the square of the angle from glancing, below the rounding of positions of size η0. The
references here are a 50-digit integration of (2.4)/(2.6) in the paper's Cartesian form (mpmath,
where that rounding is far away), the asymptote of the sweep as the angle from glancing vanishes,
the gravity-free stance (the same equations with g = 0), and the SciPy references where their
own accuracy allows (away from glancing contact, see ``reference/scipy_gravity.py``).
"""

from __future__ import annotations

import json
import math
import subprocess
import sys
import textwrap

import mpmath as mp
import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st

import slipfast
from reference import scipy_gravity, scipy_pitch
from slipfast import Status

# Figure 7's hopper (the issue's), an air spring, and a formula law with a stiffening term.
LINEAR = ("linear", {"k": 100.0}, 1.5, 1.25)
AIR = ("air", {"c": 20.0}, 1.0, 1.1)
FORMULA = ("formula", {"k": 100.0, "a": 400.0}, 1.5, 1.25)
FORMULA_TEXT = "k/2*(eta0 - eta)^2 + a/4*(eta0 - eta)^4"

# Figure 5's pitching hoppers (k = 100, m = 1, η0 = 1.5, β = 1).
FIG5A = {"d": 0.015, "inertia": 2.25e-2}
FIG5B = {"d": 0.15, "inertia": 2.25e-4}

UNDEFINED_BY_THE_INTEGRATOR = (Status.NO_LIFTOFF, Status.NUMERICAL_FAILURE)


def spring(law: str, params: dict) -> slipfast.Spring:
    if law == "linear":
        return slipfast.LinearSpring(params["k"])
    if law == "air":
        return slipfast.AirSpring(params["c"])
    return slipfast.CustomSpring(FORMULA_TEXT, **params)


def hopper(case, *, g: float = 9.81, **kw) -> slipfast.Hopper:
    law, params, eta0, beta = case
    return slipfast.Hopper(spring(law, params), eta0=eta0, beta=beta, g=g, **kw)


def isolated(code: str, timeout: float = 120.0):
    """Runs `code` (which prints one JSON line) in a fresh interpreter, with a timeout: a stance
    the integrator cannot end must fail the test, not hang it."""
    done = subprocess.run(
        [sys.executable, "-c", textwrap.dedent(code)],
        capture_output=True,
        text=True,
        timeout=timeout,
        check=False,
    )
    assert done.returncode == 0, done.stderr[-2000:]
    return json.loads(done.stdout.strip().splitlines()[-1])


def from_glancing(beta_e: float, delta: float) -> float:
    """δ − (β_e − π/2) to full precision (the float inputs, π/2 exact)."""
    with mp.workdps(40):
        return float(mp.mpf(delta) - (mp.mpf(beta_e) - mp.pi / 2))


# ---------------------------------------------------------------------------------------------
# A 50-digit reference of the stance, in the paper's foot-centred Cartesian form
# ---------------------------------------------------------------------------------------------


def reference_stance(case, v, delta, theta=0.0, omega=0.0, *, g=9.81, d=0.0, inertia=None,
                     protocol="inertial"):  # fmt: skip
    """Liftoff (v_LO, δ_LO, stance time) of a stance near glancing contact, integrated with
    mpmath's Taylor method at 50 digits from the touchdown state formed from the float inputs;
    liftoff is the root of |H|² = η0² near the quadratic estimate of the contact time."""
    law, params, eta0, beta = case
    with mp.workdps(50):
        L, m, g_, d_ = mp.mpf(eta0), mp.mpf(1), mp.mpf(g), mp.mpf(d)
        inv_i = mp.mpf(0) if d == 0.0 else 1 / mp.mpf(inertia)

        def dV(eta):
            if law == "linear":
                return -mp.mpf(params["k"]) * (L - eta)
            if law == "air":
                return -mp.mpf(params["c"]) / eta**3
            s = L - eta
            return -mp.mpf(params["k"]) * s - mp.mpf(params["a"]) * s**3

        def hip(y):
            return y[0] - d_ * mp.sin(y[2]), y[1] + d_ * mp.cos(y[2])

        def rhs(_t, y):
            hx, hy = hip(y)
            eta = mp.sqrt(hx**2 + hy**2)
            phi = -dV(eta) / eta
            fx, fy = phi * hx, phi * hy
            alpha = d_ * (-mp.sin(y[2]) * fy - mp.cos(y[2]) * fx) * inv_i
            return [y[3], y[4], y[5], fx / m, fy / m - g_, alpha]

        be = mp.mpf(beta) - (mp.mpf(theta) if protocol == "body" else 0)
        th, dl, vv = mp.mpf(theta), mp.mpf(delta), mp.mpf(v)
        y0 = [-L * mp.cos(be) + d_ * mp.sin(th), L * mp.sin(be) - d_ * mp.cos(th), th,
              vv * mp.cos(dl), -vv * mp.sin(dl), mp.mpf(omega)]  # fmt: skip
        sol = mp.odefun(rhs, 0, y0)

        def stretch(t):
            hx, hy = hip(sol(t))
            return hx**2 + hy**2 - L**2

        # |H|² − η0² ≈ q1 t + q2 t² / 2 from the hip's velocity and acceleration at touchdown.
        f0 = rhs(0, y0)
        c, s = mp.cos(th), mp.sin(th)
        hx, hy = hip(y0)
        hvx, hvy = y0[3] - d_ * y0[5] * c, y0[4] - d_ * y0[5] * s
        hax = f0[3] - d_ * (f0[5] * c - y0[5] ** 2 * s)
        hay = f0[4] - d_ * (f0[5] * s + y0[5] ** 2 * c)
        q1, q2 = 2 * (hx * hvx + hy * hvy), 2 * (hvx**2 + hvy**2 + hx * hax + hy * hay)
        t_est = -2 * q1 / q2
        t = mp.findroot(stretch, (0.9 * t_est, 1.1 * t_est), solver="anderson")
        y = sol(t)
        return float(mp.hypot(y[3], y[4])), float(mp.atan2(y[4], y[3])), float(t)


# ---------------------------------------------------------------------------------------------
# Item 8: glancing contact and running straight into the leg
# ---------------------------------------------------------------------------------------------


def test_the_glancing_touchdowns_of_the_issue_lift_off_at_a_small_cost():
    # Each of these raised IntegrationError (or took a million evaluations): the liftoff event
    # η = η0 never armed, the compression staying below the rounding of positions of size η0.
    out = isolated(
        """
        import json, slipfast
        h = slipfast.Hopper(slipfast.LinearSpring(100.0), eta0=1.5, beta=1.25)
        lo = h.touchdown_range[0]
        rows = []
        for e in [1e-15, 1e-12, 1e-11, 1e-10, 1e-9, 1e-8, 1e-7]:
            r = h.return_map(5.0, lo + e, stance="gravity")
            run = h.simulate(5.0, lo + e, strides=1, stance="gravity")
            rows.append([lo + e, int(r.status), r.evaluations, r.sweep, r.v, int(run.status)])
        print(json.dumps(rows))
        """
    )
    v, g, eta0, beta = 5.0, 9.81, 1.5, 1.25
    # Short stance: the centre of mass leaves the leg circle where its parabola does,
    # sweep → 2 v² e / (v² − g η0 sin β) with e the angle from glancing (relative error O(e)).
    slope = 2 * v**2 / (v**2 - g * eta0 * math.sin(beta))
    for delta, status, evaluations, sweep, v_next, run_status in out:
        assert status == Status.OK and run_status == Status.OK
        assert evaluations <= 200
        e = from_glancing(beta, delta)
        assert sweep == pytest.approx(slope * e, rel=1e-6)
        assert abs(v_next - v) <= 1e-12 * v


@pytest.mark.parametrize("case", [LINEAR, AIR, FORMULA], ids=["linear", "air", "formula"])
@pytest.mark.parametrize("v", [3.0, 5.0, 8.0, 20.0])
def test_the_whole_neighbourhood_of_both_ends_is_integrated_at_a_bounded_cost(case, v):
    h = hopper(case)
    lo, hi = h.touchdown_range
    e = np.logspace(-16, -1, 46)
    delta = np.concatenate([lo + e, hi - e])
    inside = (delta > lo) & (delta < hi)
    r = h.return_map(np.full(delta.shape, v), delta, stance="gravity")
    assert not np.isin(r.status[inside], UNDEFINED_BY_THE_INTEGRATOR).any(), r.status
    assert (r.status[~inside] == Status.TOUCHDOWN_OUT_OF_RANGE).all()
    assert r.evaluations.max() <= 1000, r.evaluations
    # The limits at both ends exist: over the last decades of the approach (within rounding of
    # the end the touchdown may be outside) one status, and a sweep that moves by O(e).
    n = e.size
    for end in (slice(1, 12), slice(n + 1, n + 12)):
        st_, sw = r.status[end], r.sweep[end]
        assert (st_ == st_[-1]).all(), st_
        if np.isfinite(sw).all():
            assert np.ptp(sw) <= 1e-9 * max(1.0, abs(sw[-1]))


GLANCING_CASES = [
    (LINEAR, 5.0, 1e-12, {}),
    (LINEAR, 8.0, 1e-8, {}),
    (LINEAR, 20.0, 1e-4, {}),
    (AIR, 5.0, 1e-10, {}),
    (AIR, 8.0, 1e-3, {}),
    (FORMULA, 5.0, 1e-9, {}),
    ((*LINEAR[:3], 1.0), 7.93, 1e-12, {**FIG5A, "protocol": "inertial"}),
    ((*LINEAR[:3], 1.0), 5.0, 1e-8, {**FIG5A, "protocol": "body", "theta": 0.05}),
    ((*LINEAR[:3], 1.0), 5.0, 1e-5, {**FIG5B, "protocol": "inertial"}),
]


@pytest.mark.parametrize(("case", "v", "e", "kw"), GLANCING_CASES)
def test_a_stance_near_glancing_contact_matches_a_50_digit_integration(case, v, e, kw):
    kw = dict(kw)
    theta = kw.pop("theta", 0.0)
    h = hopper(case, **kw)
    beta_e = case[3] - (theta if kw.get("protocol") == "body" else 0.0)
    delta = beta_e - math.pi / 2 + e  # with θ̇ = 0 the hip grazes the leg circle
    args = (v, delta, theta, 0.0) if kw else (v, delta)
    got = h.stance_map(*args, stance="gravity")
    assert got.status == Status.OK
    v_lo, delta_lo, t = reference_stance(case, v, delta, theta, **kw)
    # At default tolerances: the steps are a small fraction of the stance's natural time, so
    # what is left is rounding.
    assert got.v_lo == pytest.approx(v_lo, rel=1e-14)
    assert got.delta_lo == pytest.approx(delta_lo, abs=1e-14)
    assert got.t_stance == pytest.approx(t, rel=1e-13)


@pytest.mark.parametrize("case", [LINEAR, AIR, FORMULA], ids=["linear", "air", "formula"])
@pytest.mark.parametrize("v", [3.0, 5.0, 8.0])
def test_without_gravity_the_exact_stance_is_the_gravity_free_one_at_both_ends(case, v):
    # With g = 0 the integrated stance and the quadrature (2.10) solve the same problem, the
    # quadrature to about 1e-14 rad: near both ends the sweep goes to zero and the integrated
    # one must follow it to its own relative precision.
    h = hopper(case, g=0.0)
    lo, hi = h.touchdown_range
    e = np.logspace(-15, -1, 29)
    delta = np.concatenate([lo + e, hi - e])
    vv = np.full(delta.shape, v)
    exact = h.stance_map(vv, delta, stance="gravity")
    free = h.stance_map(vv, delta, stance="gravity-free")
    assert (exact.status == free.status).all()
    # Forwards or reversing (running into the leg below the change of type the body bounces
    # back), both lift off.
    both = np.isin(free.status, [Status.OK, Status.REVERSAL])
    assert both.sum() >= 0.9 * delta.size
    err = np.abs(exact.sweep - free.sweep)[both]
    assert (err <= 1e-9 * np.abs(free.sweep[both]) + 2e-15).all(), err.max()
    assert np.abs(exact.delta_lo - free.delta_lo)[both].max() <= 1e-9
    assert (np.abs(exact.v_lo - free.v_lo)[both] <= 1e-9 * v).all()


@pytest.mark.parametrize("case", [LINEAR, AIR], ids=["linear", "air"])
@pytest.mark.parametrize("v", [3.0, 5.0, 8.0])
def test_near_both_ends_the_map_agrees_with_the_scipy_reference(case, v):
    law, params, eta0, beta = case
    h = hopper(case)
    lo, hi = h.touchdown_range
    p = next(iter(params.values()))
    # The reference's accuracy near glancing contact is about 1e-16 η0 over the compression:
    # glancing points from 1e-2 on; running into the leg it has no such limit.
    for delta in [lo + 1e-2, lo + 0.2, hi - 1e-6, hi - 1e-4, hi - 1e-2]:
        ref = scipy_gravity.return_map(law, p, 1.0, eta0, beta, 9.81, v, delta)
        got = h.return_map(v, delta, stance="gravity", rtol=1e-13, atol=1e-15)
        assert got.status == ref["status"], (delta, got.status, ref["status"])
        assert got.sweep == pytest.approx(ref["sweep"], abs=1e-12)
        if ref["status"] == Status.OK:
            assert got.delta == pytest.approx(ref["delta"], abs=1e-12)


def touchdown_end(h, v, theta, omega, upper):
    """The end of the range of δ in which a pitching hopper's stance is entered, to the last
    bit (bisection on the status)."""
    inside = 0.0 if not upper else 0.5 * h.beta
    outside = h.beta + 0.5 if upper else -math.pi / 2

    def enters(d):  # a batch of one: a scalar call out of the range raises
        return h.return_map(v, [d], theta, omega).status[0] != Status.TOUCHDOWN_OUT_OF_RANGE

    assert enters(inside) and not enters(outside)
    while True:
        mid = 0.5 * (inside + outside)
        if mid in (inside, outside):
            return inside
        inside, outside = (mid, outside) if enters(mid) else (inside, mid)


@pytest.mark.parametrize(
    ("body", "protocol"),
    [(FIG5A, "inertial"), (FIG5A, "body"), (FIG5B, "inertial")],
    ids=["5a-inertial", "5a-body", "5b-inertial"],
)
@pytest.mark.parametrize("v", [3.0, 7.93])
@pytest.mark.parametrize(("theta", "omega"), [(0.0, 0.0), (0.05, -0.5)])
def test_pitching_stances_near_both_ends(body, protocol, v, theta, omega):
    h = slipfast.Hopper(slipfast.LinearSpring(100.0), eta0=1.5, beta=1.0, protocol=protocol,
                        **body)  # fmt: skip
    for upper in (False, True):
        end = touchdown_end(h, v, theta, omega, upper)
        e = np.logspace(-15, -2, 14)
        delta = end - e if upper else end + e
        n = delta.size
        r = h.return_map(np.full(n, v), delta, np.full(n, theta), np.full(n, omega))
        assert not np.isin(r.status, UNDEFINED_BY_THE_INTEGRATOR).any(), r.status
        assert r.evaluations.max() <= 3000
        assert (r.status[:6] == r.status[5]).all()  # one status as e → 0
        for k in (12, 13):  # e = 1e-3, 1e-2: where the reference resolves the compression
            ref = scipy_pitch.return_map("linear", 100.0, 1.0, 1.5, 1.0, 9.81, body["d"],
                                         body["inertia"], protocol, v, float(delta[k]), theta,
                                         omega, rtol=1e-13, atol=1e-13)  # fmt: skip
            got = h.return_map(v, delta[k], theta, omega, rtol=1e-13, atol=1e-15)
            assert got.status == ref["status"]
            if ref["status"] == Status.OK:
                assert got.delta == pytest.approx(ref["delta"], abs=1e-10)
                assert got.theta == pytest.approx(ref["theta"], abs=1e-10)


def test_the_jacobian_near_glancing_contact_is_exact():
    # ∂Δψ/∂δ → 2 v² / (v² − g η0 sin β) as the angle from glancing vanishes; the variational
    # equations and the saltation term at liftoff carry it to that limit, and it matches
    # central differences of the map where those resolve it.
    h = hopper(LINEAR)
    v, g, eta0, beta = 5.0, 9.81, 1.5, 1.25
    lo = h.touchdown_range[0]
    slope = 2 * v**2 / (v**2 - g * eta0 * math.sin(beta))
    for e in (1e-14, 1e-10, 1e-7):
        r = h.return_map(v, lo + e, stance="gravity", derivative=True)
        assert r.status == Status.OK and np.isfinite(r.jacobian).all()
        assert r.dsweep == pytest.approx(slope, rel=1e-6)
    delta, step = lo + 1e-4, 1e-7
    r = h.return_map(v, delta, stance="gravity", derivative=True, rtol=1e-13, atol=1e-15)
    up, dn = (h.return_map(v, delta + s, stance="gravity", rtol=1e-13, atol=1e-15)
              for s in (step, -step))  # fmt: skip
    assert r.jacobian[1, 1] == pytest.approx((up.delta - dn.delta) / (2 * step), rel=1e-6)
    assert r.dsweep == pytest.approx((up.sweep - dn.sweep) / (2 * step), rel=1e-6)
    # The pitching body, likewise.
    hp = slipfast.Hopper(slipfast.LinearSpring(100.0), eta0=1.5, beta=1.0, **FIG5A)
    d0 = hp.beta - math.pi / 2
    for e in (1e-12, 1e-6):
        r = hp.return_map(7.93, d0 + e, 0.0, 0.0, derivative=True)
        assert r.status == Status.OK and np.isfinite(r.jacobian).all()
    delta = d0 + 1e-4
    r = hp.return_map(7.93, delta, 0.0, 0.0, derivative=True, rtol=1e-13, atol=1e-15)
    up, dn = (hp.return_map(7.93, delta + s, 0.0, 0.0, rtol=1e-13, atol=1e-15)
              for s in (step, -step))  # fmt: skip
    assert r.jacobian[1, 1] == pytest.approx((up.delta - dn.delta) / (2 * step), rel=1e-6)


# ---------------------------------------------------------------------------------------------
# Item 9: units
# ---------------------------------------------------------------------------------------------


def in_units(L, T, M, *, law="linear", pitching=False, protocol="inertial"):
    """Figure 4's hopper (or Figure 5(a)'s pitching body; an air spring for ``law="air"``) with
    lengths in units of 1/L, times of 1/T and masses of 1/M."""
    if law == "linear":
        sp, eta0 = slipfast.LinearSpring(100.0 * M / T**2), 1.5 * L
    else:
        sp, eta0 = slipfast.AirSpring(20.0 * M * L**4 / T**2), 1.0 * L
    kw = {"d": 0.015 * L, "inertia": 2.25e-2 * M * L**2, "protocol": protocol} if pitching else {}
    return slipfast.Hopper(sp, m=1.0 * M, eta0=eta0, beta=1.0, g=9.81 * L / T**2, **kw)


# Touchdown angles across the range, with both ends' neighbourhoods (so both stance systems).
DELTAS = np.array([-0.5707963, -0.5707963267, -0.3, 0.0, 0.3, 0.6, 0.9, 0.99999999])


def map_in_units(L, T, M, **kw):
    h = in_units(L, T, M, **kw)
    n = DELTAS.size
    args = [np.full(n, 8.0 * L / T), DELTAS]
    if kw.get("pitching"):
        args += [np.full(n, 0.01), np.full(n, -0.2 / T)]
    r = h.return_map(*args, stance="gravity", derivative=True)
    scaled = [r.v * T / L, r.delta]
    units = [L / T, 1.0]
    if kw.get("pitching"):
        scaled += [r.theta, r.omega * T]
        units += [1.0, 1.0 / T]
    # ∂out_i/∂in_j in units of out_i over in_j.
    u = np.array(units)
    jac = r.jacobian * u[None, None, :] / u[None, :, None]
    return r, np.vstack([np.array(scaled), jac.reshape(n, -1).T])


def assert_defined_means_finite(r):
    ok = r.status == Status.OK
    for x in (r.v, r.delta, r.sweep, r.v_lo, r.delta_lo, r.t_stance, r.t_flight):
        assert np.isfinite(np.asarray(x)[ok]).all()
    assert np.isfinite(r.jacobian[ok]).all()


kinds = st.sampled_from(
    [
        {"law": "linear"},
        {"law": "air"},
        {"law": "linear", "pitching": True},
        {"law": "linear", "pitching": True, "protocol": "body"},
    ]
)


@given(
    kind=kinds,
    length=st.integers(-40, 40),
    time=st.integers(-40, 40),
    mass=st.integers(-660, 660),
)
def test_in_units_scaled_by_powers_of_two_the_map_is_the_same_to_the_bit(kind, length, time,
                                                                         mass):  # fmt: skip
    L, T, M = 2.0**length, 2.0**time, 2.0**mass
    assume(1e-290 < M * (8.0 * L / T) ** 2 < 1e290)
    base, want = map_in_units(1.0, 1.0, 1.0, **kind)
    got, have = map_in_units(L, T, M, **kind)
    assert (got.status == base.status).all()
    assert (got.evaluations == base.evaluations).all()
    np.testing.assert_array_equal(have, want)
    assert_defined_means_finite(got)


@given(
    kind=kinds,
    length=st.floats(-12, 12),
    time=st.floats(-12, 12),
    mass=st.floats(-200, 200),
)
def test_in_any_units_the_map_is_the_same_to_rounding(kind, length, time, mass):
    L, T, M = 10.0**length, 10.0**time, 10.0**mass
    assume(1e-290 < M * (8.0 * L / T) ** 2 < 1e290)
    base, want = map_in_units(1.0, 1.0, 1.0, **kind)
    got, have = map_in_units(L, T, M, **kind)
    assert (got.status == base.status).all()
    assert (got.evaluations == base.evaluations).all()
    ok = base.status == Status.OK
    # The inputs in other units round differently; the conditioning of the map turns ulps of
    # the inputs into these.
    np.testing.assert_allclose(have[:, ok], want[:, ok], rtol=0, atol=1e-12)
    assert_defined_means_finite(got)


def test_a_tenth_of_a_nanometre_leg_conserves_speed():
    # Figure 4's hopper with η0 = 1e-10 (lengths scaled, g kept): the absolute tolerance was
    # 1e-12 in the hopper's units, larger than its compressions; speed drifted by 8e-10.
    scale = 1e-10 / 1.5
    L, T = scale, math.sqrt(scale)
    h = in_units(L, T, 1.0)
    assert h.eta0 == pytest.approx(1e-10) and h.g == pytest.approx(9.81)
    v = 8.0 * L / T
    r = h.return_map(v, 0.3, stance="gravity")
    assert r.status == Status.OK
    assert abs(r.v - v) <= 2e-10 * v
    assert r.delta == pytest.approx(in_units(1, 1, 1).return_map(8.0, 0.3, stance="gravity").delta,
                                    abs=1e-13)  # fmt: skip


def test_no_defined_exact_step_carries_a_nan():
    # The issue's hopper of extreme constants: a denormal stiffness, a tiny mass and speed.
    h = slipfast.Hopper(slipfast.LinearSpring(k=5e-324), m=1e-200, eta0=1.0, beta=1.0)
    hp = slipfast.Hopper(slipfast.LinearSpring(k=5e-324), m=1e-200, eta0=1.0, beta=1.0, d=0.01,
                         inertia=2e-202)  # fmt: skip
    for g in (9.81, 1e-80, 0.0):
        for hh in (h.replace(g=g), hp.replace(g=g)):
            lo, hi = hh.touchdown_range
            delta = np.linspace(lo, hi, 41)[1:-1]
            v = np.full(delta.shape, 1e-30)
            args = (v, delta) if hh.d == 0 else (v, delta, 0 * v, 0 * v)
            assert_defined_means_finite(hh.return_map(*args, stance="gravity", derivative=True))
            r = hh.return_map(*args, stance="gravity")
            ok = r.status == Status.OK
            assert np.isfinite(r.delta[ok]).all() and np.isfinite(r.v[ok]).all()


def test_no_defined_gravity_free_step_carries_a_nan():
    h = slipfast.Hopper(slipfast.LinearSpring(k=5e-324), m=1e-200, eta0=1.0, beta=1.0, g=1e-80)
    lo, hi = h.touchdown_range
    delta = np.linspace(lo, hi, 41)[1:-1]
    r = h.return_map(np.full(delta.shape, 1e-30), delta, derivative=True)
    ok = r.status == Status.OK
    assert ok.any()
    assert np.isfinite(r.ddelta[ok]).all() and np.isfinite(r.dsweep[ok]).all()


def test_a_stance_whose_fall_speed_overflows_gives_finite_samples_and_short_messages():
    # g η0 = 1e600: the stance's unit of speed is √g √η0 = 1e300, not inf.
    h = slipfast.Hopper(slipfast.AirSpring(1.7976931348623157e308), m=1.0, eta0=1e300,
                        beta=1.5707963267948963, g=1e300)  # fmt: skip
    r = h.simulate(5.0, 0.3, points=2, stance="gravity")
    s = r.samples
    for x in (s.t, s.x, s.y, s.vx, s.vy):
        assert np.isfinite(x).all()
    # An integrator bound's message prints times like any other number (six digits).
    # Figure 7's hopper in units of 1e-100 m and 1e-100 s: three steps take it to t = 4.5e98
    # (0.0454 s in the paper's units), which the message gives in the hopper's units.
    big = slipfast.Hopper(slipfast.LinearSpring(1e-198), m=1.0, eta0=1.5e100, beta=1.25,
                          g=9.81e-100)  # fmt: skip
    with pytest.raises(slipfast.IntegrationError, match=r"before t = 4\.54\d+e\+98$"):
        big.return_map(5.0, 0.3, stance="gravity", max_steps=3)
