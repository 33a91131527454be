"""Period-n orbits (section 2.1.5, Figure 9) against the SciPy reference map."""

from __future__ import annotations

import math

import numpy as np
import pytest

import slipfast
from reference import scipy_map

K, ETA0, BETA = 10.0, 1.5, math.pi / 4  # Figure 9


def fig9():
    return slipfast.Hopper(slipfast.LinearSpring(K), eta0=ETA0, beta=BETA)


def ref(v, d):
    return scipy_map.return_map("linear", K, 1.0, ETA0, BETA, 9.81, v, d)["delta"]


@pytest.mark.parametrize(("v", "stable"), [(3.87, True), (3.95, False)])
def test_figure_9_period_two_orbit(v, stable):
    """A period-2 gait at Figure 9's parameters; at the caption's v̄ = 3.95 it exists but does
    not attract (docs/paper-notes.md), just below (3.87, past the period doubling) it does."""
    orbits = fig9().periodic_orbits(v, 2)
    assert len(orbits) == 1
    orbit = orbits[0]
    assert orbit.period == 2 and orbit.stable is stable
    d1, d2 = map(float, orbit.points)
    assert d1 < d2
    assert abs(ref(v, d1) - d2) < 1e-10 and abs(ref(v, d2) - d1) < 1e-10

    def slope(d, h=1e-6):
        c1 = (ref(v, d + h) - ref(v, d - h)) / (2 * h)
        c2 = (ref(v, d + 2 * h) - ref(v, d - 2 * h)) / (4 * h)
        return (4 * c1 - c2) / 3

    assert abs(slope(d1) * slope(d2) - orbit.multiplier) < 1e-6 * (1 + abs(orbit.multiplier))


def test_period_one_orbits_are_the_fixed_points():
    h = slipfast.Hopper(slipfast.LinearSpring(100.0), eta0=1.5, beta=1.25)
    orbits = h.periodic_orbits(5.0, 1)
    fps = h.fixed_points(5.0)
    np.testing.assert_allclose([o.points[0] for o in orbits], fps.delta, atol=1e-12)
    np.testing.assert_allclose([o.multiplier for o in orbits], fps.multiplier, rtol=1e-12)


def test_no_period_two_before_the_period_doubling():
    # At 3.8 the lower gait still attracts (λ₂ > −1): no period-2 orbit yet.
    assert fig9().fixed_points(3.8).multiplier[0] > -1
    assert fig9().periodic_orbits(3.8, 2) == []


def test_bad_period():
    with pytest.raises(slipfast.InvalidParameterError, match="period"):
        fig9().periodic_orbits(3.9, 65)
