"""Period-1 gaits (section 2.1.5): hopper.fixed_points against independent checks.

The fixed points must be fixed points of the SciPy reference maps, none may be missed (a dense
scan of P(δ) − δ finds no sign change the search did not), the multiplier is the map's
derivative there, and the counts follow the paper's Figure 7 story: none below the saddle node,
two above it, one once the upper branch has ended at the change of type.
"""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

import slipfast
from helpers import LAW_CLASSES
from reference import scipy_gravity, scipy_map


def scan(hopper, v, stance, n=20000):
    """Sign changes of P(δ) − δ on a dense uniform grid of (0, β)."""
    d = np.linspace(1e-7, hopper.beta * (1 - 1e-9), n)
    res = hopper.return_map(np.full(n, float(v)), d, stance=stance)
    f = res.delta - d
    ok = np.isfinite(f[:-1]) & np.isfinite(f[1:])
    return d[:-1][ok & (np.sign(f[:-1]) != np.sign(f[1:]))]


def test_figure_7_counts_across_the_saddle_node_and_the_change_of_type():
    # k = 10, β = π/4 (Figure 7): no gait at 3.3, two at 4, one above v_c = η0 √(k/m) = 4.74.
    h = slipfast.Hopper(slipfast.LinearSpring(10.0), eta0=1.5, beta=math.pi / 4)
    assert len(h.fixed_points(3.3)) == 0
    two = h.fixed_points(4.0)
    assert len(two) == 2
    assert two.stable.tolist() == [False, False]  # past the period doubling, both unstable
    assert len(h.fixed_points(5.0)) == 1
    assert len(h.fixed_points(1.5 * math.sqrt(10.0) * 0.999)) == 2


def test_a_pair_just_past_the_saddle_node_is_found():
    h = slipfast.Hopper(slipfast.LinearSpring(100.0), eta0=1.5, beta=1.25)
    lo, hi = 3.5, 5.0  # no gait at 3.5, two at 5
    for _ in range(50):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if len(h.fixed_points(mid)) == 0 else (lo, mid)
    pair = h.fixed_points(hi * (1 + 1e-9))
    assert len(pair) == 2
    # Close to the fold: the two roots are near each other and λ near 1 (2.27).
    assert pair.delta[1] - pair.delta[0] < 1e-3
    assert np.all(np.abs(pair.multiplier - 1.0) < 0.05)


@st.composite
def hoppers(draw):
    law = draw(st.sampled_from(["linear", "air"]))
    p = draw(st.floats(5.0, 300.0)) if law == "linear" else draw(st.floats(2.0, 60.0))
    eta0 = draw(st.floats(0.8, 1.8))
    beta = draw(st.floats(0.7, 1.35))
    v = draw(st.floats(1.5, 10.0))
    return slipfast.Hopper(LAW_CLASSES[law](p), eta0=eta0, beta=beta), v


@settings(max_examples=40, deadline=None)
@given(hoppers())
def test_no_gait_is_missed_and_each_is_a_gait_of_the_reference(case):
    hopper, v = case
    fps = hopper.fixed_points(v)
    found = fps.delta
    for d in scan(hopper, v, "gravity-free"):
        # every sign change of the dense scan is a found root within its grid spacing
        assert np.any(np.abs(found - d) < 2 * hopper.beta / 20000), (d, found)
    law = "linear" if isinstance(hopper.spring, slipfast.LinearSpring) else "air"
    p = hopper.spring.k if law == "linear" else hopper.spring.c  # type: ignore[union-attr]
    for d, lam in zip(fps.delta, fps.multiplier, strict=True):
        ref = scipy_map.return_map(law, p, 1.0, hopper.eta0, hopper.beta, 9.81, v, float(d))
        assert abs(ref["delta"] - d) < 1e-10

        def ref_map(x):
            return scipy_map.return_map(law, p, 1.0, hopper.eta0, hopper.beta, 9.81, v, x)["delta"]

        def central(h, at=float(d)):
            return (ref_map(at + h) - ref_map(at - h)) / (2 * h)

        # Richardson-extrapolated central differences. Near a gap's edge (δ̄ small, where
        # P → 0) P curves on the scale of δ̄ itself, so the step is a small fraction of it.
        h = 1e-4 * min(1.0, float(d))
        fd1, fd2 = central(2 * h), central(h)
        if math.isfinite(fd1) and math.isfinite(fd2):
            fd = (4 * fd2 - fd1) / 3
            # |λ| reaches hundreds at a gap's edge, where the differences lose digits.
            assert abs(fd - lam) < 1e-5 * (1 + abs(lam)), (fd, lam)


def test_gaits_with_gravity_in_stance_are_gaits_of_the_dop853_reference():
    h = slipfast.Hopper(slipfast.LinearSpring(100.0), eta0=1.5, beta=1.0)  # Figure 4(d)
    fps = h.fixed_points(8.0, stance="gravity")
    assert len(fps) >= 1
    found = fps.delta
    for d in scan(h, 8.0, "gravity", n=4000):
        assert np.any(np.abs(found - d) < 2 * h.beta / 4000)
    for d, lam in zip(fps.delta, fps.multiplier, strict=True):
        ref = scipy_gravity.return_map("linear", 100.0, 1.0, 1.5, 1.0, 9.81, 8.0, float(d))
        assert abs(ref["delta"] - d) < 1e-9
        step = h.return_map(8.0, float(d), stance="gravity", derivative=True)
        assert step.jacobian is not None and abs(step.jacobian[1, 1] - lam) < 1e-12
    # Figure 4's gaits are stable.
    assert np.any(fps.stable)


def test_bad_input():
    h = slipfast.Hopper(slipfast.LinearSpring(100.0), eta0=1.5, beta=1.25)
    for bad, name in [({"grid": 4}, "grid"), ({"stance": "x"}, "stance")]:
        try:
            h.fixed_points(5.0, **bad)  # type: ignore[arg-type]
        except slipfast.InvalidParameterError as err:
            assert name in str(err)
        else:
            raise AssertionError(f"{bad} accepted")
    try:
        h.fixed_points(-1.0)
    except slipfast.InvalidParameterError as err:
        assert "v" in str(err)
    else:
        raise AssertionError("v < 0 accepted")


def test_figure_8_saddle_node_speeds():
    """Figure 8: v̄_SN = 8.12 for the linear spring (k = 50, η0 = 1.5, β = 0.8) and 3.95 for the
    air spring (c = 23, β = 1.25) with η0 = 1.25 (the caption's 1.5 gives 3.28: see the paper
    notes), each within 0.5 %. The gravity-free v̄_SN does not depend on g."""
    lin = slipfast.Hopper(slipfast.LinearSpring(50.0), eta0=1.5, beta=0.8)
    air = slipfast.Hopper(slipfast.AirSpring(23.0), eta0=1.25, beta=1.25)
    v_lin, v_air = lin.saddle_node_speed(), air.saddle_node_speed()
    assert v_lin is not None and abs(v_lin / 8.12 - 1) < 5e-3
    assert v_air is not None and abs(v_air / 3.95 - 1) < 5e-3
    assert lin.replace(g=1.62).saddle_node_speed() == v_lin


def test_saddle_node_is_where_the_reference_sweep_first_reaches_pi_minus_2_beta():
    """Independent of the fixed-point search: at v̄_SN the largest sweep of the SciPy reference
    over δ ∈ (0, β) crosses π − 2β (the fixed-point condition (2.22) with (2.27))."""
    from scipy.optimize import minimize_scalar

    k, eta0, beta = 50.0, 1.5, 0.8
    v_sn = slipfast.Hopper(slipfast.LinearSpring(k), eta0=eta0, beta=beta).saddle_node_speed()
    assert v_sn is not None

    def max_sweep(v):
        grid = np.linspace(1e-3, beta - 1e-3, 64)
        vals = [scipy_map.sweep_angle("linear", k, 1.0, eta0, beta, v, float(d)) for d in grid]
        i = int(np.argmax(vals))
        lo, hi = grid[max(i - 1, 0)], grid[min(i + 1, grid.size - 1)]
        res = minimize_scalar(
            lambda d: -scipy_map.sweep_angle("linear", k, 1.0, eta0, beta, v, d),
            bounds=(lo, hi),
            method="bounded",
            options={"xatol": 1e-10},
        )
        return -res.fun

    target = math.pi - 2 * beta
    assert max_sweep(v_sn * (1 - 1e-5)) < target < max_sweep(v_sn * (1 + 1e-5))


def test_section_3_2_1_gap_onset_speeds():
    """Section 3.2.1: the gap opens at v̄_GP = 1.7162 for the gravity-free map (β = 0.961,
    c/m = 0.01839, η0 = 0.173) and at 1.697 with gravity in stance (c/m = 0.03839, η0 = 0.17),
    each within 0.2 % (sensitive to the last printed digits of β and η0: docs/paper-notes.md). The
    saddle node of the first, 1.5128, is where the paper's speed range starts (1.515)."""
    free = slipfast.Hopper(slipfast.AirSpring(0.01839), eta0=0.173, beta=0.961)
    v_free = free.gap_onset_speed()
    assert v_free is not None and abs(v_free / 1.7162 - 1) < 2e-3
    sn = free.saddle_node_speed()
    assert sn is not None and abs(sn / 1.515 - 1) < 2e-3
    grav = slipfast.Hopper(slipfast.AirSpring(0.03839), eta0=0.17, beta=0.961)
    v_grav = grav.gap_onset_speed(stance="gravity")
    assert v_grav is not None and abs(v_grav / 1.697 - 1) < 2e-3
    # Just above v̄_GP the map stumbles somewhere in (0, β); just below it does not.
    for hopper, v, stance in [(free, v_free, "gravity-free"), (grav, v_grav, "gravity")]:
        d = np.linspace(0.0, hopper.beta, 20001)[1:-1]
        above = hopper.return_map(np.full(d.size, v * (1 + 1e-4)), d, stance=stance)
        below = hopper.return_map(np.full(d.size, v * (1 - 1e-4)), d, stance=stance)
        assert np.any(above.status == slipfast.Status.STUMBLE)
        assert not np.any(below.status == slipfast.Status.STUMBLE)
