"""Formula spring laws (`CustomSpring`) against an independent SciPy reference for any V(η).

The reference (tests/reference/scipy_general.py) takes the potential as Python callables V and
V′ and knows nothing of slipfast's formula compiler: the gravity-free sweep (2.10) by quad
after ζ = ζ_b / cos φ, the map (2.20) by the flight geometry, and the stance with gravity
(2.6) by DOP853 in Cartesian coordinates. Two laws beyond the paper's, with s = η0 − η:

- stiffening quartic  V = k/2 s² + a/4 s⁴, force k s + a s³;
- softening exponential  V = k b² (s/b − 1 + e^(−s/b)), force k b (1 − e^(−s/b)), which is
  k s near rest length and saturates at k b.

Both store no energy at rest length (checked below), so touchdown and liftoff conserve
kinetic energy. Tolerances are 10-100 times the largest errors measured over thousands of draws
of these strategies (the maxima are noted beside each); the reference itself is checked first
against the built-in linear spring and the paper's air spring.

With gravity, slipfast's liftoff state (read from the DOP853 step's dense output) carries most
of the error: up to 4e-10 in v_LO / v at rtol = 1e-12 for the stiffest quartic laws drawn, where
the reference (the last partial step re-integrated) stays within a few 1e-13.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

import slipfast
from helpers import inside
from reference import scipy_general as ref
from slipfast import Status

QUARTIC = "k/2*(eta0-eta)^2 + a/4*(eta0-eta)^4"
EXPONENTIAL = "k*b^2*((eta0-eta)/b + expm1(-(eta0-eta)/b))"

# Tolerances: 10-100 times the largest errors measured over 2500-8000 draws of these strategies
# per law (the measured maxima in the comments).
SWEEP_TOL = 3e-13  # Δψ: 9.7e-15 (quartic, exponential), 6.2e-15 (linear, air)
ZB_TOL = 1e-14  # ζ_b / η0: 6e-16
GF_DELTA_TOL = 2e-12  # gravity-free δ_{n+1}: 7.3e-14 (δ_LO follows Δψ: SWEEP_TOL)
GF_SPEED_TOL = 2e-12  # gravity-free v_LO² / v²: 9.3e-14 (the sweep's error times 2 g η0 / v²)
FLIGHT_TOL = 1e-14  # the reference's landing speed / v − 1: 3.2e-16
BALANCE_TOL = 5e-14  # (½ v_LO² + g Δh − ½ v²) / v² of the gravity-free map: 1.5e-15
# With gravity: slipfast at rtol = atol = 1e-12 against the reference at 1e-13. The error is
# slipfast's (at rtol 1e-14 it agrees with the reference to 2e-12), and heavy-tailed.
GRAVITY_TOL = 5e-9  # δ_{n+1}, v_{n+1}/v, v_LO/v, (v_LO/v) δ_LO: 1.2e-10, 6e-11, 4.0e-10, 1.0e-10
GRAVITY_SWEEP_TOL = 5e-10  # liftoff Δψ and t_stance v/η0: 2.9e-11, 1.8e-11
REF_ENERGY_TOL = 5e-11  # the reference's energy drift over a stance with gravity / v²: 1.9e-12
# The integrated gravity-free stance (g = 0) of the quartic law.
STANCE_SPEED_TOL = 1e-9  # slipfast's |v_LO / v − 1|: 6.7e-11
STANCE_SWEEP_TOL = 1e-9  # slipfast's Δψ and δ_LO against the quadrature and (2.16): 1.6e-11, 5e-11
REF_STANCE_TOL = 1e-11  # the reference's |v_LO / v − 1| and Δψ: 2.2e-13, 2.3e-13
OURS = {"stance": "gravity", "rtol": 1e-12, "atol": 1e-12}
REFERENCE = {"rtol": 1e-13, "atol": 1e-13}
MARGIN = 1e-3  # accuracy is compared this far from the map's undefined set (relative)
STATUS_MARGIN = {"gravity-free": 1e-11, "gravity": 1e-8}  # status may differ only this close


# ---------------------------------------------------------------------------------- the laws
def quartic(k: float, a: float, eta0: float):
    """The quartic law as (V, V′) callables for the reference and as a CustomSpring."""

    def V(eta):
        s = eta0 - eta
        return 0.5 * k * s * s + 0.25 * a * s**4

    def dV(eta):
        s = eta0 - eta
        return -(k * s + a * s**3)

    return V, dV, slipfast.CustomSpring(QUARTIC, k=k, a=a)


def exponential(k: float, b: float, eta0: float):
    """The softening exponential law as (V, V′) callables and as a CustomSpring."""

    def V(eta):
        s = (eta0 - eta) / b
        return k * b * b * (s + np.expm1(-s))

    def dV(eta):
        return k * b * np.expm1(-(eta0 - eta) / b)

    return V, dV, slipfast.CustomSpring(EXPONENTIAL, k=k, b=b)


def linear(k: float, eta0: float):
    return (lambda e: 0.5 * k * (eta0 - e) ** 2), (lambda e: -k * (eta0 - e))


def air(c: float, eta0: float):
    """The paper's air spring V = c/2 (1/η² − 1/η0²), singular at η = 0."""
    return (
        lambda e: 0.5 * c * (eta0 - e) * (eta0 + e) / (e * e * eta0 * eta0),
        lambda e: -c / e**3,
    )


LAWS = {"quartic": quartic, "exponential": exponential}


@st.composite
def cases(draw, law: str):
    """A hopper with the law, and a touchdown state inside the range (β − π/2, β)."""
    k = draw(st.floats(20.0, 3000.0))
    m = draw(st.floats(0.5, 5.0))
    eta0 = draw(st.floats(0.5, 2.0))
    beta = draw(st.floats(0.6, 1.45))
    g = draw(st.sampled_from([9.81, 1.62, 3.7]))
    if law == "quartic":
        p = draw(st.floats(0.0, 100.0)) * k / eta0**2  # a η0²/k up to 100
    else:
        p = draw(st.floats(0.2, 5.0)) * eta0  # b/η0: saturating early to nearly linear
    v = draw(st.floats(1.0, 20.0))
    delta = inside(beta, draw(st.floats(0.02, 0.98)))
    V, dV, spring = LAWS[law](k, p, eta0)
    hopper = slipfast.Hopper(spring, m=m, eta0=eta0, beta=beta, g=g)
    return hopper, (V, dV, m, eta0, beta), g, v, delta


# ------------------------------------------------------------------------------ comparisons
def _margin(step, v, g):
    """Relative distance of a reference step's liftoff from the map's undefined set.

    The thresholds: no liftoff energy (v_LO² = 0), reversal (horizontal liftoff velocity 0),
    stumble (apex at the touchdown height, or a downward liftoff exactly at it).
    """
    v_lo, d_lo, dh = step["v_lo"], step["delta_lo"], step["dh"]
    if math.isnan(dh):
        return math.inf
    if math.isnan(v_lo):  # NO_LIFTOFF_ENERGY
        return abs(v * v - 2 * g * dh) / v**2
    vx, vy = v_lo * math.cos(d_lo), v_lo * math.sin(d_lo)
    out = min(abs(v * v - 2 * g * dh) / v**2, abs(vx) / v, abs(vy * vy + 2 * g * dh) / v**2)
    if vy < 0:
        out = min(out, abs(dh) * g / v**2)
    return out


def gravity_free_errors(case):
    """Errors of slipfast's gravity-free map against the reference: a dict, or None where the
    status differs (the reference step's margin is returned alongside)."""
    hopper, (V, dV, m, eta0, beta), g, v, delta = case
    ours = hopper.return_map(v, delta)
    step = ref.gravity_free_step(V, dV, m, eta0, beta, g, v, delta)
    margin = _margin(step, v, g)
    if ours.status.name != step["status"]:
        return None, margin, (ours, step)
    err = {"sweep": abs(ours.sweep - step["sweep"])}
    if step["status"] in ("OK", "REVERSAL", "STUMBLE"):
        err["delta_lo"] = abs(ours.delta_lo - step["delta_lo"])
        err["v_lo"] = abs(ours.v_lo**2 - step["v_lo"] ** 2) / v**2
    if step["status"] == "OK":
        v_ref, d_ref = ref.return_map_gravity_free(V, dV, m, eta0, beta, g, v, delta)
        assert v_ref == v
        err["delta"] = abs(ours.delta - d_ref)
        err["v"] = abs(ours.v - v) / v
        err["v_flight"] = abs(step["v"] - v) / v  # the reference's own landing speed
    return err, margin, (ours, step)


def _gravity_margin(step, v, eta0, beta, g):
    if math.isnan(step["v_lo"]):
        return math.inf
    vx = step["v_lo"] * math.cos(step["delta_lo"])
    vy = step["v_lo"] * math.sin(step["delta_lo"])
    dh = step["y_lo"] - eta0 * math.sin(beta)
    out = min(abs(vx) / v, abs(vy * vy + 2 * g * dh) / v**2)
    if vy < 0:
        out = min(out, abs(dh) * g / v**2)
    return out


def gravity_errors(case):
    """Errors of slipfast's map with gravity in stance against the reference's DOP853."""
    hopper, (V, dV, m, eta0, beta), g, v, delta = case
    ours = hopper.return_map(v, delta, **OURS)
    step = ref.gravity_step(V, dV, m, eta0, beta, g, v, delta, **REFERENCE)
    margin = _gravity_margin(step, v, eta0, beta, g)
    if ours.status.name != step["status"]:
        return None, margin, (ours, step)
    err = {}
    if step["status"] in ("OK", "REVERSAL", "STUMBLE"):
        err["sweep"] = abs(ours.sweep - step["sweep"])
        # the liftoff velocity's direction, weighted by its size (δ_LO is ill-conditioned
        # when the body nearly stalls at liftoff)
        err["delta_lo"] = abs(ours.delta_lo - step["delta_lo"]) * step["v_lo"] / v
        err["v_lo"] = abs(ours.v_lo - step["v_lo"]) / v
        err["t_stance"] = abs(ours.t_stance - step["t_stance"]) * v / eta0
        err["energy"] = abs(step["denergy"]) / v**2  # the reference's own drift
    if step["status"] == "OK":
        v_ref, d_ref = ref.return_map_gravity(V, dV, m, eta0, beta, g, v, delta, **REFERENCE)
        err["delta"] = abs(ours.delta - d_ref)
        err["v"] = abs(ours.v - v_ref) / v
    return err, margin, (ours, step)


# ------------------------------------------------------------------- (a) the reference itself
@settings(max_examples=200, deadline=None)
@given(
    st.sampled_from(["linear", "air"]),
    st.floats(20.0, 3000.0),
    st.floats(0.5, 5.0),
    st.floats(0.5, 2.0),
    st.floats(0.6, 1.45),
    st.floats(1.0, 20.0),
    st.floats(0.02, 0.98),
)
def test_reference_sweep_equals_the_built_in_laws(law, p, m, eta0, beta, v, frac):
    """The reference, given a built-in law's V and V′, reproduces slipfast's sweep of that law
    (the linear spring also above its change of type v_c = η0 √(k/m))."""
    if law == "linear":
        V, dV = linear(p, eta0)
        spring = slipfast.LinearSpring(p)
    else:
        p = p / 10.0  # c: the same natural speeds as the linear spring's k
        V, dV = air(p, eta0)
        spring = slipfast.AirSpring(p)
    hopper = slipfast.Hopper(spring, m=m, eta0=eta0, beta=beta)
    delta = inside(beta, frac)
    expected = hopper.sweep_angle(v, delta)
    assert abs(ref.sweep_angle(V, dV, m, eta0, beta, v, delta) - expected) < SWEEP_TOL
    zb = ref.turning_point(V, dV, m, eta0, beta, v, delta)
    assert abs(zb - hopper.turning_point(v, delta)) < ZB_TOL * eta0


def test_reference_sweep_limits():
    """With V = 0 the sweep is the straight line π − 2β + 2δ; outside the range it is NaN."""
    zero = (lambda e: 0.0 * e), (lambda e: 0.0 * e)
    for delta in (-0.5, 0.0, 0.3, 0.9):
        sweep = ref.sweep_angle(*zero, 1.0, 1.5, 1.0, 4.0, delta)
        assert sweep == pytest.approx(math.pi - 2.0 + 2 * delta, abs=1e-14)
    assert math.isnan(ref.sweep_angle(*zero, 1.0, 1.5, 1.0, 4.0, 1.0))
    assert math.isnan(ref.return_map_gravity(*zero, 1.0, 1.5, 1.0, 9.81, 4.0, -0.6)[1])


@pytest.mark.parametrize("law", sorted(LAWS))
def test_the_laws_store_no_energy_at_rest_and_agree_with_their_callables(law):
    eta0 = 1.3
    V, dV, spring = LAWS[law](120.0, 400.0 if law == "quartic" else 0.4, eta0)
    assert V(eta0) == 0.0
    assert spring.potential(eta0, eta0=eta0) == 0.0
    assert spring.dpotential(eta0, eta0=eta0) == 0.0
    eta = np.linspace(0.05, eta0, 60)
    np.testing.assert_allclose(spring.potential(eta, eta0=eta0), V(eta), rtol=1e-14, atol=1e-15)
    np.testing.assert_allclose(spring.dpotential(eta, eta0=eta0), dV(eta), rtol=1e-14, atol=1e-14)
    assert np.all(dV(eta[:-1]) < 0.0)  # the leg pushes outwards


# ------------------------------------------------------------ (b) CustomSpring vs reference
@pytest.mark.parametrize("law", sorted(LAWS))
@settings(max_examples=200, deadline=None)
@given(data=st.data())
def test_custom_sweep_matches_reference(law, data):
    hopper, (V, dV, m, eta0, beta), _, v, delta = data.draw(cases(law))
    expected = ref.sweep_angle(V, dV, m, eta0, beta, v, delta)
    assert abs(hopper.sweep_angle(v, delta) - expected) < SWEEP_TOL
    zb = ref.turning_point(V, dV, m, eta0, beta, v, delta)
    assert abs(hopper.turning_point(v, delta) - zb) < ZB_TOL * eta0


@pytest.mark.parametrize("law", sorted(LAWS))
@settings(max_examples=200, deadline=None)
@given(data=st.data())
def test_custom_gravity_free_map_matches_reference(law, data):
    case = data.draw(cases(law))
    err, margin, (ours, step) = gravity_free_errors(case)
    if err is None:  # different outcomes only at a threshold
        assert margin < STATUS_MARGIN["gravity-free"], (ours, step)
        return
    assert err["sweep"] < SWEEP_TOL
    assume(margin > MARGIN)
    assert err.get("delta_lo", 0.0) < SWEEP_TOL, (ours, step)
    assert err.get("v_lo", 0.0) < GF_SPEED_TOL, (ours, step)
    assert err.get("delta", 0.0) < GF_DELTA_TOL, (ours, step)
    assert err.get("v", 0.0) == 0.0  # (2.20): v_{n+1} = v_n
    assert err.get("v_flight", 0.0) < FLIGHT_TOL


@pytest.mark.parametrize("law", sorted(LAWS))
@settings(max_examples=120, deadline=None)
@given(data=st.data())
def test_custom_gravity_map_matches_reference(law, data):
    case = data.draw(cases(law))
    err, margin, (ours, step) = gravity_errors(case)
    if err is None:
        assert margin < STATUS_MARGIN["gravity"], (ours, step)
        return
    assume(margin > MARGIN)
    for name in ("sweep", "t_stance"):
        assert err.get(name, 0.0) < GRAVITY_SWEEP_TOL, (name, ours, step)
    for name in ("delta_lo", "v_lo"):
        assert err.get(name, 0.0) < GRAVITY_TOL, (name, ours, step)
    assert err.get("energy", 0.0) < REF_ENERGY_TOL
    assert err.get("delta", 0.0) < GRAVITY_TOL, (ours, step)
    assert err.get("v", 0.0) < GRAVITY_TOL, (ours, step)


# -------------------------------------------------------------- (c) energy at liftoff, quartic
@settings(max_examples=100, deadline=None)
@given(data=st.data())
def test_quartic_gravity_free_stance_conserves_energy(data):
    """The gravity-free stance of the quartic law ends with the touchdown speed.

    Integrated (slipfast's and the reference's ODE stance with g = 0) the liftoff speed equals
    the touchdown speed, the sweep is the quadrature's and δ_LO is (2.16); in the map with
    g > 0 the liftoff speed is the energy balance (2.14) and the next touchdown speed is v.
    """
    hopper, (V, dV, m, eta0, beta), g, v, delta = data.draw(cases("quartic"))
    stance = hopper.replace(g=0.0).stance_map(v, delta, stance="gravity", rtol=1e-12, atol=1e-12)
    mine = ref.stance_gravity(V, dV, m, eta0, beta, 0.0, v, delta, **REFERENCE)
    # A stance that sweeps far past the vertical can pass below the ground: both see it fall.
    if mine["status"] == "FALL":
        assert stance.status == Status.FALL
        return
    assert mine["status"] == "OK"
    # slipfast's stance map reports a backward liftoff (then v_LO is NaN)
    if abs(mine["vx"]) > 1e-9 * v:
        assert stance.status == (Status.REVERSAL if mine["vx"] < 0 else Status.OK)
    sweep = hopper.sweep_angle(v, delta)
    assert abs(math.hypot(mine["vx"], mine["vy"]) / v - 1.0) < REF_STANCE_TOL
    assert abs(math.hypot(mine["x"], mine["y"]) / eta0 - 1.0) < 1e-14
    assert abs(math.atan2(mine["x"], mine["y"]) - (beta - math.pi / 2) - sweep) < REF_STANCE_TOL
    if stance.status == Status.OK:
        assert abs(stance.v_lo / v - 1.0) < STANCE_SPEED_TOL
    if stance.status in (Status.OK, Status.REVERSAL):
        assert abs(stance.sweep - sweep) < STANCE_SWEEP_TOL
        assert abs(stance.delta_lo - (delta + math.pi - sweep - 2 * beta)) < STANCE_SWEEP_TOL

    step = hopper.return_map(v, delta)
    if step.status in (Status.OK, Status.REVERSAL, Status.STUMBLE):
        dh = eta0 * (math.sin(beta + step.sweep) - math.sin(beta))
        assert abs(0.5 * step.v_lo**2 + g * dh - 0.5 * v * v) < BALANCE_TOL * v * v
    if step.status == Status.OK:
        assert step.v == v


def test_a_weightless_flight_rising_away_stumbles():
    V, dV, spring = quartic(50.0, 400.0, 1.5)
    hopper = slipfast.Hopper(spring, m=1.0, eta0=1.5, beta=1.0, g=0.0)
    step = ref.gravity_free_step(V, dV, 1.0, 1.5, 1.0, 0.0, 5.0, 0.2)
    # lifts off above the touchdown height, rising: with g = 0 it never descends to it
    assert step["dh"] > 0.0 and step["delta_lo"] > 0.0
    assert step["status"] == "STUMBLE"
    assert hopper.return_map(5.0, 0.2, stance="gravity").status == Status.STUMBLE
    assert hopper.return_map(5.0, 0.2).status == Status.STUMBLE
