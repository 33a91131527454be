"""Domains of attraction (Figure 13): hopper.basins against a reference iteration."""

from __future__ import annotations

import numpy as np
import pytest

import slipfast
from reference import scipy_map
from slipfast import Status


def fig7():
    return slipfast.Hopper(slipfast.LinearSpring(100.0), eta0=1.5, beta=1.25)


def reference_fate(v, d, n_max=1000, tol=1e-9):
    """Iterate the SciPy reference map: ('settled', δ) on a period-1 gait, or the failure."""
    prev = d
    for _ in range(n_max):
        r = scipy_map.return_map("linear", 100.0, 1.0, 1.5, 1.25, 9.81, v, prev)
        if r["status"] != 0:
            return ("failed", r["status"])
        if abs(r["delta"] - prev) < tol:
            return ("settled", r["delta"])
        prev = r["delta"]
    return ("undecided", None)


def test_fates_match_a_reference_iteration():
    rng = np.random.default_rng(7)
    starts = rng.uniform(-0.3, 1.2, 24)
    ours = fig7().basins(5.0, starts)
    stable = fig7().fixed_points(5.0)
    for i, d in enumerate(starts):
        kind, what = reference_fate(5.0, float(d))
        if kind == "failed":
            assert int(ours.status[i]) == what, (d, ours.status[i], what)
        elif kind == "settled":
            assert ours.period[i] == 1 and ours.status[i] == Status.OK
            assert abs(ours.delta[i] - what) < 1e-8
            assert np.any(np.abs(stable.delta[stable.stable] - ours.delta[i]) < 1e-8)


def test_figure_13_grid_shows_the_period_doubling_cascade():
    """Figure 12/13's air spring (c/m = 0.01839, η0 = 0.173, β = 0.961): starts settle on
    period 1, 2, 4 and 8 orbits across v̄ ∈ [1.5, 1.72], and each settled orbit is periodic."""
    hopper = slipfast.Hopper(slipfast.AirSpring(0.01839), eta0=0.173, beta=0.961)
    v = np.linspace(1.5, 1.72, 200)
    grid = hopper.basins(v[:, None], np.linspace(0.05, 0.9, 20)[None, :])
    assert grid.period.shape == (200, 20)
    assert {1, 2, 4, 8} <= set(np.unique(grid.period).tolist())
    rows, cols = np.nonzero(grid.period > 0)
    for r, c in list(zip(rows, cols, strict=True))[::97]:
        d, k = float(grid.delta[r, c]), int(grid.period[r, c])
        for _ in range(k):
            d = float(hopper.return_map(float(v[r]), d).delta)
        assert abs(d - grid.delta[r, c]) < 1e-7
    # Settled period-1 starts sit on the stable gait of fixed_points at that speed.
    r = int(np.nonzero(np.any(grid.period == 1, axis=1))[0][0])
    fps = hopper.fixed_points(float(v[r]))
    got = grid.delta[r][grid.period[r] == 1]
    assert np.all(np.min(np.abs(got[:, None] - fps.delta[None, :]), axis=1) < 1e-7)


def test_thread_count_does_not_change_the_fates():
    v = np.linspace(4.5, 6.0, 30)[:, None]
    d = np.linspace(-0.2, 1.1, 30)[None, :]
    one, two = fig7().basins(v, d, n_threads=1), fig7().basins(v, d, n_threads=2)
    np.testing.assert_array_equal(one.period, two.period)
    np.testing.assert_array_equal(one.status, two.status)


@pytest.mark.parametrize(("kw", "name"), [({"k_max": 65}, "k_max"), ({"tol": -1.0}, "tol")])
def test_bad_input(kw, name):
    with pytest.raises(slipfast.InvalidParameterError, match=name):
        fig7().basins(5.0, 0.1, **kw)
