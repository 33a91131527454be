"""Accuracy of the sweep angle Δψ of (2.10) and its turning point.

References: a 30-digit mpmath quadrature (tests/reference/mp_sweep.py), the SciPy reference
(tests/reference/scipy_map.py), the air spring's closed form (A.2)/(A.3), the high-speed limit of
the order of (2.30) as docs/paper-notes.md corrects it, and the limits at both ends of the
touchdown range.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy import integrate

from helpers import inside, make_hopper
from reference import mp_sweep, scipy_map

# The acceptance bound of the issue: 1e-12 rad against 30-digit mpmath.
MP_TOL = 1e-12

# Parameter sets: Figure 3/7 (linear), Figure 11 (air, η0 = 1.25: see the paper notes), others.
PARAMS = [
    ("linear", 100.0, 1.0, 1.5, 1.25),
    ("linear", 10.0, 1.0, 1.25, math.pi / 4),
    ("linear", 2000.0, 1.0, 1.5, 0.95),
    ("air", 10.0, 1.0, 1.25, 1.25),
    ("air", 0.5, 2.0, 0.9, 0.4),
    ("air_lls", 10.0, 1.0, 1.25, 1.25),
    ("air_lls", 3.0, 0.7, 1.1, 1.4),
]
SPEEDS = [0.5, 1.75, 3.5, 5.0, 6.0, 20.0, 50.0, 200.0]
# Fractions across the touchdown range, with points 1e-9 and 1e-6 of the range from both ends.
FRACTIONS = [1e-9, 1e-6, 1e-3, 0.1, 0.35, 0.6, 0.85, 0.999, 1 - 1e-6, 1 - 1e-9]


def _mp(law, p, m, eta0, beta, v, d):
    return float(mp_sweep.sweep_angle_mp(law, p, m, eta0, beta, v, d, dps=30))


@pytest.mark.parametrize(("law", "p", "m", "eta0", "beta"), PARAMS)
def test_sweep_matches_30_digit_mpmath_over_the_whole_range(law, p, m, eta0, beta):
    hopper = make_hopper(law, p, m, eta0, beta)
    deltas = np.array([inside(beta, f) for f in FRACTIONS])
    worst = 0.0
    for v in SPEEDS:
        ours = hopper.sweep_angle(v, deltas)
        for d, x in zip(deltas, ours, strict=True):
            err = abs(x - _mp(law, p, m, eta0, beta, v, float(d)))
            worst = max(worst, err)
            assert err <= MP_TOL, (v, d, x)
    # Not just within the bar: at rounding level almost everywhere.
    assert worst < 1e-13


@pytest.mark.parametrize("v_over_vc", [0.999, 1 - 1e-7, 1.0, 1 + 1e-7, 1 + 1e-4, 1.01, 1.5])
def test_sweep_is_accurate_at_the_linear_springs_change_of_type(v_over_vc):
    # v_c = η0 √(k/m) (section 2.1.6): Δψ(β⁻) jumps from 0 to π and a boundary layer near δ = β
    # shrinks to zero width; the quadrature must stay accurate through it.
    k, m, eta0, beta = 100.0, 1.0, 1.5, 1.25
    v = v_over_vc * eta0 * math.sqrt(k / m)
    hopper = make_hopper("linear", k, m, eta0, beta)
    for gap in [1e-3, 1e-6, 1e-9, 1e-12, 1e-15]:
        d = beta - gap
        assert abs(hopper.sweep_angle(v, d) - _mp("linear", k, m, eta0, beta, v, d)) <= MP_TOL


def test_sweep_limits_through_the_change_of_type():
    k, m, eta0, beta = 100.0, 1.0, 1.5, 1.25
    hopper = make_hopper("linear", k, m, eta0, beta)
    vc = eta0 * math.sqrt(k / m)
    d = beta - 1e-13
    assert hopper.sweep_angle(0.9 * vc, d) < 1e-10  # below v_c: Δψ → 0 as δ → β
    assert abs(hopper.sweep_angle(1.1 * vc, d) - math.pi) < 1e-6  # above: Δψ → π
    assert abs(hopper.sweep_angle(vc, d) - 2 * math.pi / 3) < 1e-3  # at v_c: the cubic case


@pytest.mark.parametrize(("law", "p", "m", "eta0", "beta"), PARAMS)
def test_turning_point_to_the_last_bits(law, p, m, eta0, beta):
    hopper = make_hopper(law, p, m, eta0, beta)
    for v in [1.0, 5.0, 60.0]:
        for f in [1e-10, 1e-4, 0.3, 0.7, 1 - 1e-8]:
            d = inside(beta, f)
            zb = hopper.turning_point(v, d)
            exact = mp_sweep.turning_point_mp(law, p, m, eta0, beta, v, d, dps=40)
            assert abs(zb - float(exact)) <= 2 * math.ulp(float(exact)), (v, d)
            # the compression too, which matters near glancing contact
            comp = float(eta0 - exact)
            assert abs((eta0 - zb) - comp) <= 2 * math.ulp(eta0)


laws = st.sampled_from(["linear", "air", "air_lls"])


@st.composite
def stances(draw):
    law = draw(laws)
    p = draw(st.floats(0.1, 5000.0))
    m = draw(st.floats(0.2, 80.0))
    eta0 = draw(st.floats(0.3, 2.0))
    beta = draw(st.floats(0.05, math.pi / 2 - 0.05))
    v = draw(st.floats(0.2, 80.0))
    frac = draw(st.floats(1e-6, 1 - 1e-6))
    return law, p, m, eta0, beta, v, inside(beta, frac)


@given(stances())
def test_sweep_matches_the_scipy_reference(case):
    law, p, m, eta0, beta, v, d = case
    ours = make_hopper(law, p, m, eta0, beta).sweep_angle(v, d)
    ref = scipy_map.sweep_angle(law, p, m, eta0, beta, v, d)
    # The reference agrees with 30-digit mpmath to ~1e-15 (its self-check); allow for both.
    assert abs(ours - ref) <= 1e-12


@given(
    c=st.floats(0.01, 1000.0),
    m=st.floats(0.2, 50.0),
    eta0=st.floats(0.3, 2.0),
    beta=st.floats(0.05, math.pi / 2 - 0.05),
    v=st.floats(0.1, 100.0),
    frac=st.floats(1e-9, 1 - 1e-9),
)
def test_air_spring_matches_the_closed_form_a2(c, m, eta0, beta, v, frac):
    d = inside(beta, frac)
    ours = make_hopper("air", c, m, eta0, beta).sweep_angle(v, d)
    closed = scipy_map.air_sweep_closed_form(c, m, eta0, beta, v, d)
    assert abs(ours - closed) <= 1e-13


@pytest.mark.parametrize("form", ["A.2", "A.3"])
def test_air_spring_matches_the_printed_closed_forms_in_high_precision(form):
    c, m, eta0, beta = 10.0, 1.0, 1.25, 1.25
    hopper = make_hopper("air", c, m, eta0, beta)
    for v in [1.0, 3.95, 12.0]:
        for f in [1e-6, 0.2, 0.5, 0.9]:
            d = inside(beta, f)
            exact = mp_sweep.air_sweep_closed_form_mp(c, m, eta0, beta, v, d, dps=30, form=form)
            assert abs(hopper.sweep_angle(v, d) - float(exact)) <= 1e-14


def _k_coefficient(law, p, m, eta0, beta, d):
    """The coefficient of the paper notes' "The order of (2.30)": K = (2a/m) ∫₀ᵀ (−V′(ρ))/ρ dt.

    With a = η0 sin(β − δ), T = η0 cos(β − δ), ρ = √(a² + t²).
    """
    a, T = eta0 * math.sin(beta - d), eta0 * math.cos(beta - d)
    if law == "linear":
        return 2 * a * p / m * (eta0 * math.asinh(T / a) - T)

    def minus_dv(rho):
        return p / rho**3 if law == "air" else p * (1 / rho - 1 / eta0) / rho**2

    val, _ = integrate.quad(
        lambda t: minus_dv(math.hypot(a, t)) / math.hypot(a, t), 0, T, epsabs=1e-14, epsrel=1e-12
    )
    return 2 * a / m * val


@pytest.mark.parametrize(("law", "p", "m", "eta0", "beta"), PARAMS)
def test_high_speed_limit_is_the_line_with_a_one_over_v_squared_deficit(law, p, m, eta0, beta):
    # The printed (2.30) has the wrong order (paper notes): Δψ = π − 2β + 2δ − K/v̄² + O(v̄⁻⁴).
    hopper = make_hopper(law, p, m, eta0, beta)
    for f in [0.3, 0.6, 0.8]:
        d = inside(beta, f)
        line = math.pi - 2 * beta + 2 * d
        k = _k_coefficient(law, p, m, eta0, beta, d)
        speeds = np.array([100.0, 200.0, 400.0, 800.0]) * math.sqrt(max(k, 1.0))
        deficit = line - hopper.sweep_angle(speeds, d)
        assert np.all(deficit > 0)  # from below
        residual = speeds**2 * deficit - k
        # Relative residual O(1/v̄²): it drops by about 4 when v̄ doubles.
        ratios = residual[1:] / residual[:-1]
        assert np.all(np.abs(ratios - 0.25) < 0.03), ratios
        assert abs(residual[-1]) < 1e-4 * k


@pytest.mark.parametrize(("law", "p", "m", "eta0", "beta"), PARAMS)
def test_sweep_vanishes_at_both_ends_of_the_touchdown_range(law, p, m, eta0, beta):
    hopper = make_hopper(law, p, m, eta0, beta)
    lo, hi = hopper.touchdown_range
    # Below the linear spring's change of type v_c = η0 √(k/m), where Δψ(β⁻) = 0.
    v = 0.8 * eta0 * math.sqrt(p / m) if law == "linear" else 4.0
    assert hopper.sweep_angle(v, lo) == 0.0
    assert hopper.sweep_angle(v, hi) == 0.0
    gaps = np.array([1e-2, 1e-4, 1e-6, 1e-8])
    near_glancing = hopper.sweep_angle(v, lo + gaps)
    near_straight = hopper.sweep_angle(v, hi - gaps)
    assert np.all(np.diff(near_glancing) < 0) and near_glancing[-1] < 1e-6
    assert np.all(np.diff(near_straight) < 0) and near_straight[-1] < 1e-6
    assert np.all(near_glancing > 0) and np.all(near_straight > 0)
