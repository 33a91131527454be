"""Orbit diagrams (the attractors behind Figures 7–9 and 12) against independent checks."""

from __future__ import annotations

import math

import numpy as np
import pytest

import slipfast
from reference import scipy_map
from slipfast import Status


def fig7():
    return slipfast.Hopper(slipfast.LinearSpring(10.0), eta0=1.5, beta=math.pi / 4)


def test_points_continue_the_reference_orbit():
    h = fig7()
    v = np.array([3.80, 3.90])
    od = h.orbit_diagram(v, delta0=0.3, transient=60, keep=6, progress=False)
    assert od.points.shape == (2, 6) and (od.status == Status.OK).all()
    for row, speed in zip(od.points, v, strict=True):
        d = 0.3
        for _ in range(60):
            d = scipy_map.return_map("linear", 10.0, 1.0, 1.5, math.pi / 4, 9.81, speed, d)["delta"]
        for x in row:
            d = scipy_map.return_map("linear", 10.0, 1.0, 1.5, math.pi / 4, 9.81, speed, d)["delta"]
            assert abs(x - d) < 1e-9


def test_attractors_are_the_stable_periodic_orbits():
    # Below the doubling the fixed point, then the stable period-2 orbit (near 3.87).
    h = fig7()
    od = h.orbit_diagram(np.array([3.80, 3.90]), keep=8, progress=False)
    fixed = h.fixed_points(3.80)
    stable = fixed.delta[fixed.stable]
    assert stable.size == 1 and np.allclose(od.points[0], stable[0], atol=1e-9)
    two = [o for o in h.periodic_orbits(3.90, 2) if o.stable]
    assert len(two) == 1
    assert np.allclose(np.sort(np.unique(od.points[1].round(9))), two[0].points, atol=1e-8)


def test_orbits_that_fall_into_the_gap_say_so():
    # Figure 12's air spring above the gap's onset: most starts end in a stumble.
    h = slipfast.Hopper(slipfast.AirSpring(0.01839), eta0=0.173, beta=0.961)
    od = h.orbit_diagram(np.linspace(1.75, 1.8, 20), progress=False)
    stumbled = od.status == Status.STUMBLE
    assert stumbled.any()
    assert np.isnan(od.points[stumbled, -1]).all()
    v, d = od.scatter()
    assert v.size == d.size == np.isfinite(od.points).sum()


def test_results_do_not_depend_on_the_thread_count():
    h = fig7()
    v = np.linspace(3.8, 3.97, 300)
    one = h.orbit_diagram(v, n_threads=1, keep=20, progress=False)
    two = h.orbit_diagram(v, n_threads=2, keep=20, progress=False)
    assert np.array_equal(one.points, two.points, equal_nan=True)
    assert np.array_equal(one.status, two.status)


def test_with_gravity_in_stance():
    h = slipfast.Hopper(slipfast.LinearSpring(50.0), eta0=1.5, beta=0.8)  # Figure 8(a)
    od = h.orbit_diagram(np.array([7.0]), keep=4, transient=300, stance="gravity", progress=False)
    assert od.status[0] == Status.OK
    step = h.return_map(7.0, od.points[0, :-1], stance="gravity")
    assert np.allclose(step.delta, od.points[0, 1:], atol=1e-12)


@pytest.mark.parametrize(
    "kwargs, error",
    [
        (dict(v=np.ones((2, 2)) * 3.9), ValueError),
        (dict(v=[3.9], keep=0), ValueError),
        (dict(v=[3.9], transient=-1), ValueError),
        (dict(v=[-1.0]), ValueError),
        (dict(v=[3.9], keep=1.5), TypeError),
        # 2·10⁸ points would be 1.6 GB: refused before anything is allocated.
        (dict(v=np.full(1000, 3.9), keep=200_000), ValueError),
    ],
)
def test_bad_arguments(kwargs, error):
    with pytest.raises(error):
        fig7().orbit_diagram(**kwargs, progress=False)


def test_pitching_hoppers_are_refused():
    h = fig7().replace(d=0.1, inertia=0.2)
    with pytest.raises(ValueError, match="pitching"):
        h.orbit_diagram([3.9], progress=False)
