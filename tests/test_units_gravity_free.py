"""The gravity-free map (section 2.1) in any units.

Its values depend on the hopper only through dimensionless groups (section 4), so the same hopper
in other units must give the same angles and derivatives, and speeds in proportion. In units
scaled by powers of two every operation is exact, so the agreement is to the bit. The ranges
reach lengths of 1e±150 and energies of 1e±300, where a product of three lengths or ζ² V, formed
in the hopper's own units, leaves the range of doubles: before the stance was computed in units
of its own scales, η0 = 1e-80 gave sweep angles wrong in the fifth digit and η0 = 1e-100 in the
first, with status OK.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st

import slipfast
from slipfast import Status

# Figure 7's hopper (k = 100, m = 1, η0 = 1.5, β = 1.25), an air spring and an LLS air spring;
# the constant's dimension: energy times length**power.
LAWS = {
    "linear": (slipfast.LinearSpring, 100.0, -2, 1.5, 1.25),
    "air": (slipfast.AirSpring, 20.0, 2, 1.0, 1.1),
    "air_lls": (slipfast.AirSpringLLS, 30.0, 2, 1.0, 1.1),
}
SPEEDS = (3.0, 5.0, 12.0)


def constants(law, L, T, M):
    """The law's constant, m, η0, g and the largest and smallest m v² of ``SPEEDS`` with
    lengths in units of 1/L, times of 1/T and masses of 1/M (inf or 0 where out of range)."""
    _, const, power, eta0, _ = LAWS[law]
    with np.errstate(over="ignore", under="ignore"):
        L, T, M = np.float64(L), np.float64(T), np.float64(M)
        energy = M * (L / T) * (L / T)  # (M L L would be subnormal at M = L = 1e-104)
        return (const * energy * L**power, M, eta0 * L, 9.81 * L / T / T,
                energy * max(SPEEDS) ** 2, energy * min(SPEEDS) ** 2)  # fmt: skip


def representable(law, L, T, M):
    """Whether the hopper and its speeds are within the maps' ranges in these units."""
    *values, hi, lo = constants(law, L, T, M)
    return all(np.isfinite(x) and x > 1e-300 for x in values) and 1e-300 <= lo and hi <= 1e300


def in_units(law, L, T, M):
    """The law's hopper with lengths in units of 1/L, times of 1/T, masses of 1/M."""
    cls, _, _, _, beta = LAWS[law]
    const, m, eta0, g, _, _ = (float(x) for x in constants(law, L, T, M))
    return slipfast.Hopper(cls(const), m=m, eta0=eta0, beta=beta, g=g)


def scaled_map(law, L, T, M):
    h = in_units(law, L, T, M)
    lo, hi = h.touchdown_range
    delta = np.concatenate([np.linspace(lo, hi, 13)[1:-1], [lo + 1e-9, hi - 1e-9]])
    v = np.repeat(np.array(SPEEDS) * L / T, delta.size)
    delta = np.tile(delta, len(SPEEDS))
    r = h.return_map(v, delta, derivative=True)
    columns = [r.v * T / L, r.v_lo * T / L, r.delta, r.delta_lo, r.sweep, r.ddelta, r.dsweep]
    return r, np.vstack(columns), (lo, hi)


def assert_ok_means_finite(r):
    ok = r.status == Status.OK
    for x in (r.v, r.delta, r.v_lo, r.delta_lo, r.sweep, r.ddelta, r.dsweep):
        assert np.isfinite(x[ok]).all()


@given(
    law=st.sampled_from(sorted(LAWS)),
    length=st.integers(-500, 500),
    time=st.integers(-500, 500),
    mass=st.integers(-990, 990),
)
def test_in_units_scaled_by_powers_of_two_the_map_is_the_same_to_the_bit(law, length, time,
                                                                         mass):  # fmt: skip
    L, T, M = 2.0**length, 2.0**time, 2.0**mass
    assume(representable(law, L, T, M))
    base, want, ends = scaled_map(law, 1.0, 1.0, 1.0)
    got, have, got_ends = scaled_map(law, L, T, M)
    assert got_ends == ends
    np.testing.assert_array_equal(got.status, base.status)
    np.testing.assert_array_equal(have, want)
    assert_ok_means_finite(got)


@given(
    law=st.sampled_from(sorted(LAWS)),
    length=st.floats(-140, 140),
    time=st.floats(-140, 140),
    mass=st.floats(-280, 280),
)
def test_in_any_units_the_map_is_the_same_to_rounding(law, length, time, mass):
    L, T, M = 10.0**length, 10.0**time, 10.0**mass
    assume(representable(law, L, T, M))
    base, want, _ = scaled_map(law, 1.0, 1.0, 1.0)
    got, have, _ = scaled_map(law, L, T, M)
    ok = (base.status == Status.OK) & (got.status == Status.OK)
    # Inputs rounded in other units differ by ulps; over 500 random unit systems the angles
    # moved by at most 3.6e-15 and the derivatives by 1.9e-14 of max(1, |x|).
    assert ok.mean() > 0.5
    np.testing.assert_allclose(have[:5, ok], want[:5, ok], rtol=0, atol=1e-13)
    np.testing.assert_allclose(have[5:, ok], want[5:, ok], rtol=1e-12, atol=1e-12)
    assert_ok_means_finite(got)


def test_the_sweep_and_turning_point_of_a_far_too_small_leg():
    # Lengths of 1e-100: ζ² V would be 1e-400 in these units.
    base = in_units("linear", 1.0, 1.0, 1.0)
    tiny = in_units("linear", 1e-100, 1.0, 1.0)
    for delta in (-0.2, 0.3, 1.0):
        assert abs(tiny.sweep_angle(5e-100, delta) - base.sweep_angle(5.0, delta)) < 1e-14
        zb = tiny.turning_point(5e-100, delta) / 1e-100
        assert abs(zb - base.turning_point(5.0, delta)) < 1e-14


@given(
    k=st.floats(-320, 300),
    m=st.floats(-300, 300),
    eta0=st.floats(-300, 300),
    g=st.one_of(st.just(None), st.floats(-300, 300)),
    stiffness=st.floats(-2, 2),
    beta=st.floats(0.01, 1.56),
)
def test_at_any_constants_an_ok_step_is_finite(k, m, eta0, g, stiffness, beta):
    k, m, eta0 = 10.0**k, 10.0**m, 10.0**eta0
    g = 0.0 if g is None else 10.0**g
    v = np.sqrt(k * eta0 * eta0 / m / 10.0**stiffness)
    assume(np.isfinite(v) and v > 0 and 1e-300 <= m * v * v <= 1e300)
    h = slipfast.Hopper(slipfast.LinearSpring(k), m=m, eta0=eta0, beta=beta, g=g)
    lo, hi = h.touchdown_range
    delta = np.linspace(lo, hi, 9)[1:-1]
    r = h.return_map(np.full(delta.shape, v), delta, derivative=True)
    assert_ok_means_finite(r)
    s = h.stance_map(np.full(delta.shape, v), delta, derivative=True)
    ok = s.status == Status.OK
    assert np.isfinite(s.sweep[ok]).all() and np.isfinite(s.dsweep[ok]).all()


def test_a_gait_whose_multiplier_overflows_is_not_reported():
    # A vanishing law and gravity: the map's derivative at the root is not finite, and the map
    # says NUMERICAL_FAILURE there, so the search must not report a gait with λ = −inf.
    h = slipfast.Hopper(slipfast.AirSpringLLS(5e-324), m=1.0, eta0=1.0, beta=0.5, g=5e-324)
    r = h.fixed_points(1e-8)
    assert np.isfinite(r.multiplier).all() and np.isfinite(r.delta).all()


def test_a_sweep_derivative_out_of_range_is_an_error_not_a_nan():
    # k η0² / (m v²) ≈ 1.6e314: the law cannot be put in the stance's units.
    h = slipfast.Hopper(slipfast.LinearSpring(1.0), m=1e-300, eta0=1e8, beta=1e-8, g=9.81)
    with pytest.raises(slipfast.InvalidParameterError, match="derivative is not representable"):
        h.sweep_angle(np.array([8.0]), np.array([1e-9]), derivative=True)
