"""Branches and bifurcation diagrams (section 3, Figure 8) against independent checks.

Every branch point must be a fixed point of the SciPy reference map, its multiplier the
reference's derivative; the located saddle node must be where the reference's P(δ) − δ first
touches zero (its extremum over δ changes sign across it), the located period doubling where the
reference's derivative is −1, and the change of type must end the linear spring's upper branch at
v_c = η0 √(k/m) (docs/paper-notes.md) but not the air spring's (section 3.2).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import minimize_scalar

import slipfast
from helpers import RecordingBar
from reference import scipy_gravity, scipy_map


def fig8a(**kw):
    return slipfast.Hopper(slipfast.LinearSpring(50.0), eta0=1.5, beta=0.8, **kw)


def fig8b():
    return slipfast.Hopper(slipfast.AirSpring(23.0), eta0=1.25, beta=1.25)


def spring_of(h):
    law = h.spring
    if isinstance(law, slipfast.LinearSpring):
        return "linear", law.k
    return ("air" if isinstance(law, slipfast.AirSpring) else "air_lls"), law.c


def ref_p(h, v, d):
    law, p = spring_of(h)
    return scipy_map.return_map(law, p, h.m, h.eta0, h.beta, h.g, v, d)["delta"]


def ref_slope(h, v, d, step=1e-6):
    return (ref_p(h, v, d + step) - ref_p(h, v, d - step)) / (2 * step)


def test_figure_8a_branch_against_the_reference():
    h = fig8a()
    b = h.branch(h.fixed_points(9.0).delta[0], 9.0, (6.0, 14.0))
    assert len(b) > 50
    # Away from the ends' boundary layers, every point is a reference fixed point and its
    # multiplier the reference's slope.
    inner = np.flatnonzero((b.delta > 0.02) & (b.delta < 0.78))
    for i in inner[:: max(1, inner.size // 12)]:
        v, d, lam = b.p[i], b.delta[i], b.multiplier[i]
        assert abs(ref_p(h, v, d) - d) < 1e-11 * max(1.0, abs(lam - 1.0))
        assert abs(ref_slope(h, v, d) - lam) < 1e-5 * max(1.0, abs(lam))
    kinds = [x.kind for x in b.bifurcations]
    assert kinds == ["saddle-node", "period-doubling"]
    # Figure 8(a) prints 8.12; the computed fold is 8.139 (0.23 %, within the 0.5 % of item 8).
    sn = b.bifurcations[0]
    assert abs(sn.p / 8.12 - 1) < 5e-3
    assert abs(sn.multiplier - 1) < 1e-9
    # The change of type ends the upper branch at v_c = η0 √(k/m), δ̄ → β.
    v_c = 1.5 * math.sqrt(50.0)
    assert b.ends[0].reason == "touchdown-range"
    assert abs(b.ends[0].p / v_c - 1) < 1e-8 and abs(b.ends[0].delta - 0.8) < 1e-8
    assert b.ends[1].reason == "bound" and b.ends[1].p == 14.0


def _extremum(h, v, d0, width=0.01):
    """The extremum over δ near d0 of the reference's P(δ) − δ (a minimum or a maximum)."""
    f = lambda d: ref_p(h, v, d) - d  # noqa: E731
    curvature = f(d0 - width) + f(d0 + width) - 2 * f(d0)
    sign = 1.0 if curvature > 0 else -1.0
    res = minimize_scalar(
        lambda d: sign * f(d), bounds=(d0 - width, d0 + width), method="bounded",
        options={"xatol": 1e-9},
    )  # fmt: skip
    return sign * res.fun


@pytest.mark.parametrize("hopper", [fig8a(), fig8b()], ids=["linear", "air"])
def test_the_saddle_node_is_where_the_reference_map_first_touches_the_identity(hopper):
    d = hopper.bifurcation_diagram((2.0, 12.0), gap_samples=0, progress=False)
    assert d.saddle_nodes.size == 1
    sn = next(x for x in d.bifurcations if x.kind == "saddle-node")
    # The bisection of saddle_node_speed is an independent algorithm: same speed to 1e-9.
    assert abs(sn.p / hopper.saddle_node_speed() - 1) < 1e-9
    below = _extremum(hopper, sn.p * (1 - 1e-7), sn.delta)
    above = _extremum(hopper, sn.p * (1 + 1e-7), sn.delta)
    assert below * above < 0, (below, above)


def test_the_period_doubling_is_where_the_reference_slope_is_minus_one():
    h = fig8a()
    b = h.branch(h.fixed_points(9.0).delta[0], 9.0, (6.0, 14.0))
    pd = next(x for x in b.bifurcations if x.kind == "period-doubling")
    assert abs(ref_p(h, pd.p, pd.delta) - pd.delta) < 1e-12
    assert abs(ref_slope(h, pd.p, pd.delta) + 1) < 1e-6
    # A period-2 orbit surrounds the fixed point on one side of it (here below it: the
    # doubling is subcritical, its period-2 orbit unstable) and not on the other.
    sides = [h.periodic_orbits(pd.p * (1 + s * 1e-3), 2) for s in (-1, 1)]
    around = [any(o.points[0] < pd.delta < o.points[1] for o in side) for side in sides]
    assert around == [True, False]
    assert not sides[0][0].stable


def test_the_air_spring_has_no_change_of_type():
    # Section 3.2: the upper, unstable branch continues to arbitrarily high speeds.
    d = fig8b().bifurcation_diagram((3.0, 40.0), gap_samples=0, progress=False)
    assert len(d.branches) == 1
    b = d.branches[0]
    assert [e.reason for e in b.ends] == ["bound", "bound"]
    assert b.p[0] == 40.0 and b.p[-1] == 40.0
    assert not b.stable[0]


def test_the_diagrams_gap_onset_is_the_gap_onset_speed():
    # Figure 12's air spring: v̄_GP = 1.7155 (section 3.2.1 prints 1.7162).
    h = slipfast.Hopper(slipfast.AirSpring(0.01839), eta0=0.173, beta=0.961)
    d = h.bifurcation_diagram((1.6, 1.8), gap_samples=41, progress=False)
    assert d.gap_onsets.size == 1
    assert abs(d.gap_onsets[0] / h.gap_onset_speed() - 1) < 1e-9
    # Each gap interval's edges: stumbles just inside (reference), none just outside.
    rows = np.flatnonzero(d.gap_p > d.gap_onsets[0])
    assert rows.size
    law, p = spring_of(h)
    stumble = scipy_map.STATUS["STUMBLE"]

    def status(v, x):
        return scipy_map.return_map(law, p, h.m, h.eta0, h.beta, h.g, v, x)["status"]

    for i in rows[:: max(1, rows.size // 5)]:
        v, lo, hi = d.gap_p[i], d.gap_lower[i], d.gap_upper[i]
        w = 1e-7 * (hi - lo)
        assert status(v, lo + w) == stumble and status(v, hi - w) == stumble
        assert status(v, lo - w) != stumble and status(v, hi + w) != stumble


@settings(max_examples=15, deadline=None)
@given(
    law=st.sampled_from(["linear", "air"]),
    beta=st.floats(0.7, 1.35),
    stiff=st.floats(0.5, 3.0),
)
def test_random_branches_are_reference_fixed_points(law, beta, stiff):
    spring = (
        slipfast.LinearSpring(40.0 * stiff) if law == "linear" else slipfast.AirSpring(8.0 * stiff)
    )
    h = slipfast.Hopper(spring, eta0=1.2, beta=beta)
    v_sn = h.saddle_node_speed()
    if v_sn is None:
        return
    at = 1.3 * v_sn
    gaits = h.fixed_points(at)
    if len(gaits) == 0:
        return
    b = h.branch(gaits.delta[-1], at, (0.8 * v_sn, 2.0 * v_sn))
    # The fold of the branch is the saddle node found by bisection (an independent search).
    folds = [x.p for x in b.bifurcations if x.kind == "saddle-node"]
    assert len(folds) == 1 and abs(folds[0] / v_sn - 1) < 1e-8
    inner = np.flatnonzero((b.delta > 0.02) & (b.delta < beta - 0.02))
    for i in inner[:: max(1, inner.size // 4)]:
        v, d, lam = b.p[i], b.delta[i], b.multiplier[i]
        assert abs(ref_p(h, v, d) - d) < 1e-10 * max(1.0, abs(lam - 1.0))


def test_branches_in_other_parameters_are_fixed_points_there():
    h = fig8a()
    gait = h.fixed_points(9.0).delta[0]
    # The gravity-free map's gaits depend on k/v² only (k̃, (4.2)): the fold in k at v = 9 is
    # the fold in v scaled by (4.4).
    bk = h.branch(gait, 50.0, (20.0, 120.0), parameter="k", v=9.0)
    k_sn = [x.p for x in bk.bifurcations if x.kind == "saddle-node"]
    assert len(k_sn) == 1
    assert abs(k_sn[0] / (50.0 * (9.0 / h.saddle_node_speed()) ** 2) - 1) < 1e-8
    for param, rng, at in [
        ("beta", (0.5, 1.2), 0.8),
        ("g", (1.0, 30.0), 9.81),
        ("eta0", (1.0, 2.0), 1.5),
    ]:
        b = h.branch(gait, at, rng, parameter=param, v=9.0)
        for i in range(0, len(b), max(1, len(b) // 6)):
            hp = h.replace(**{param: float(b.p[i])})
            d, lam = b.delta[i], b.multiplier[i]
            if 0.02 < d < hp.beta - 0.02:
                assert abs(ref_p(hp, 9.0, d) - d) < 1e-10 * max(1.0, abs(lam - 1.0)), param


def test_gravity_branches_against_the_scipy_gravity_reference():
    h = fig8a()
    gait = h.fixed_points(9.0, stance="gravity").delta
    b = h.branch(gait[0], 9.81, (1.0, 30.0), parameter="g", v=9.0, stance="gravity")
    for i in range(5, len(b), max(1, len(b) // 5)):
        g, d, lam = b.p[i], b.delta[i], b.multiplier[i]
        ref = scipy_gravity.return_map("linear", 50.0, 1.0, 1.5, 0.8, g, 9.0, d)["delta"]
        assert abs(ref - d) < 1e-8 * max(1.0, abs(lam - 1.0))
    # The lower branch ends where it meets the gap's edge, δ̄ → 0: there P(0; g) stops being
    # defined (a stumble).
    end = b.ends[1]
    assert end.reason == "touchdown-range" and end.delta == 0.0
    ok = scipy_gravity.return_map("linear", 50.0, 1.0, 1.5, 0.8, end.p * (1 - 1e-6), 9.0, 0.0)
    bad = scipy_gravity.return_map("linear", 50.0, 1.0, 1.5, 0.8, end.p * (1 + 1e-6), 9.0, 0.0)
    assert ok["status"] == scipy_gravity.STATUS["OK"]
    assert bad["status"] == scipy_gravity.STATUS["STUMBLE"]


def test_with_gravity_the_diagram_is_seeded_by_the_exact_fixed_points():
    h = fig8a()
    d = h.bifurcation_diagram((6.0, 12.0), stance="gravity", seeds=4, gap_samples=0, progress=False)
    sn = d.saddle_nodes
    assert sn.size == 1
    assert abs(sn[0] / h.saddle_node_speed(stance="gravity") - 1) < 1e-8


def test_results_do_not_depend_on_the_thread_count():
    h = fig8a()
    one = h.bifurcation_diagram((6.0, 14.0), n_threads=1, progress=False)
    two = h.bifurcation_diagram((6.0, 14.0), n_threads=2, progress=False)
    assert len(one.branches) == len(two.branches)
    for a, b in zip(one.branches, two.branches, strict=True):
        assert np.array_equal(a.delta, b.delta) and np.array_equal(a.p, b.p)
    assert np.array_equal(one.gap_lower, two.gap_lower)


def test_progress_bars_reach_their_totals_and_close(monkeypatch):
    import tqdm.auto

    monkeypatch.setattr(tqdm.auto, "tqdm", RecordingBar)
    RecordingBar.made.clear()
    h = fig8a()
    h.bifurcation_diagram((6.0, 14.0), seeds=3, gap_samples=5, progress=True)
    h.lyapunov(np.linspace(8.5, 9.0, 5), n_max=50, progress=True)
    h.basins(np.full(7, 9.0), np.linspace(0.1, 0.7, 7), n_max=50, progress=True)
    assert [(b.total, b.n, b.closed) for b in RecordingBar.made] == [
        (11, 11, True),
        (5, 5, True),
        (7, 7, True),
    ]
    RecordingBar.made.clear()
    h.bifurcation_diagram((6.0, 14.0), seeds=3, gap_samples=5, progress=False)
    assert RecordingBar.made == []


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(parameter="q", v=9.0), "parameter must be one of"),
        (dict(parameter="c", v=9.0), "parameter must be one of"),
        (dict(parameter="k"), "v .the speed. is required"),
        (dict(parameter="v", v=9.0), "v must not be given"),
        (dict(range=(14.0, 6.0)), "range"),
        (dict(range=(6.0, math.inf)), "range"),
        (dict(at=20.0), "at must be inside the range"),
        (dict(delta=0.79), "no fixed point near delta"),
        (dict(step=0.0), "step must be in"),
        (dict(parameter="beta", v=9.0, range=(0.5, 2.0), at=0.8), "beta must be"),
    ],
)
def test_bad_arguments_raise_value_errors(kwargs, match):
    h = fig8a()
    args = dict(delta=h.fixed_points(9.0).delta[0], at=9.0, range=(6.0, 14.0)) | kwargs
    with pytest.raises(ValueError, match=match):
        h.branch(args.pop("delta"), args.pop("at"), args.pop("range"), **args)


def test_pitching_hoppers_are_refused():
    h = fig8a(d=0.1, inertia=0.2)
    with pytest.raises(ValueError, match="pitching"):
        h.bifurcation_diagram((6.0, 14.0))
