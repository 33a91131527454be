"""Two-parameter sheets over the nondimensional groups (section 4, Figures 14 and 15)."""

from __future__ import annotations

import numpy as np
import pytest

import slipfast


@pytest.fixture(scope="module")
def fig14():
    # Figure 14(a)/(c): the linear spring at β = 1.25, gravity in stance.
    return slipfast.sheet(
        slipfast.LinearSpring, 1.25, (0.3, 20.0), [0.01, 0.1, 0.5, 1.0], gap_samples=11,
        progress=False,
    )  # fmt: skip


def test_slices_are_the_dimensional_hoppers_gaits(fig14):
    # A physical hopper at speed v has k̃ = kη0²/(mv²) and g̃ = gη0/v² (4.2): its gaits are the
    # sheet's, point by point.
    m, eta0, v = 2.0, 1.5, 7.0
    for gt, d in zip(fig14.g_tilde, fig14.slices, strict=True):
        for b in d.branches:
            for i in range(3, len(b), max(1, len(b) // 4)):
                k = b.p[i] * m * v**2 / eta0**2
                h = slipfast.Hopper(
                    slipfast.LinearSpring(k), m=m, eta0=eta0, beta=1.25, g=gt * v**2 / eta0
                )
                lam = b.multiplier[i]
                step = h.return_map(v, b.delta[i], stance="gravity")
                assert abs(step.delta - b.delta[i]) < 1e-9 * max(1.0, abs(lam - 1))
                # The grid search resolves the gaits outside boundary layers; near the upper
                # branch's end at g̃ = 1 a gait with λ ≈ 750 sits in an island of the map's
                # domain (falls on both sides) narrower than its grid, which only the
                # continuation reaches.
                if abs(lam) < 100:
                    gaits = h.fixed_points(v, stance="gravity")
                    assert np.min(np.abs(gaits.delta - b.delta[i])) < 1e-8


def test_saddle_nodes_are_where_the_unit_hoppers_gaits_appear(fig14):
    g, k = fig14.saddle_nodes
    assert g.size >= 3
    for gt, kt in zip(g, k, strict=True):
        unit = slipfast.Hopper(slipfast.LinearSpring(1.0), m=1.0, eta0=1.0, beta=1.25, g=gt)
        counts = [
            len(
                unit.replace(spring=slipfast.LinearSpring(kt * f)).fixed_points(
                    1.0, stance="gravity"
                )
            )
            for f in (1 - 1e-6, 1 + 1e-6)
        ]
        assert abs(counts[0] - counts[1]) == 2, (gt, kt, counts)


def test_the_papers_story_of_figure_14(fig14):
    lower = []
    for d in fig14.slices:
        stable_k = np.concatenate([b.p[b.stable] for b in d.branches] or [np.empty(0)])
        lower.append(np.ptp(stable_k) if stable_k.size else 0.0)
    # "increases in g̃ cause the lower (stable) branch to shrink until it disappears"
    assert lower[0] > lower[1] > lower[2] > 0 and lower[3] == 0
    # "... there is only one unstable fixed point; cf. Figure 14(c) with g̃ ≈ 1"
    last = fig14.slices[3]
    assert len(last.branches) == 1 and not last.branches[0].stable.any()
    # "the upper branch terminates ... near β = 1.25, k̃ ≈ 1, g̃ ≈ 0.01"
    ends = [e for b in fig14.slices[0].branches for e in b.ends if e.delta > 1.0]
    assert len(ends) == 1 and 0.9 < ends[0].p < 1.1


def test_air_spring_sheet_has_no_change_of_type():
    # Figure 15's law: the upper branch reaches the low end of the c̃ range at every g̃.
    s = slipfast.sheet(slipfast.AirSpring, 1.25, (0.02, 10.0), [0.01, 0.5], gap_samples=0,
                       progress=False)  # fmt: skip
    for d in s.slices:
        tops = [e for b in d.branches for e in b.ends if e.delta > 1.0]
        assert tops and all(e.reason == "bound" and e.p == 0.02 for e in tops)
    k, g, delta, lam = s.points()
    assert k.size == g.size == delta.size == lam.size > 100


def test_bad_arguments():
    with pytest.raises(ValueError, match="spring must be"):
        slipfast.sheet(slipfast.LinearSpring(1.0), 1.25, (0.3, 3.0), [0.1])  # an instance
    with pytest.raises(ValueError, match="g_tilde"):
        slipfast.sheet(slipfast.LinearSpring, 1.25, (0.3, 3.0), [])
    with pytest.raises(ValueError, match="g must be"):
        slipfast.sheet(slipfast.LinearSpring, 1.25, (0.3, 3.0), [0.1, -1.0])
    with pytest.raises(ValueError, match="beta"):
        slipfast.sheet(slipfast.LinearSpring, 2.0, (0.3, 3.0), [0.1])
    with pytest.raises(ValueError, match="stiffness"):
        slipfast.sheet(slipfast.LinearSpring, 1.25, (3.0, 0.3), [0.1])


def test_a_branch_in_the_lowest_decade_of_the_range_is_seeded():
    """Figure 15(b)'s air spring at β = 1: the gaits end at c̃_SN = 0.316, in the first of the
    range's 2.7 decades; evenly spaced seeds (the first at 0.64) missed the branch entirely."""
    s = slipfast.sheet(slipfast.AirSpring, 1.0, (0.02, 10.0), [0.5], stance="gravity-free",
                       gap_samples=0, progress=False)  # fmt: skip
    _, c = s.saddle_nodes
    assert c.size == 1 and 0.3 < c[0] < 0.33
    # The fold is the gravity-free sweep's: the same at every g̃.
    h = slipfast.Hopper(slipfast.AirSpring(float(c[0]) * 1.001), m=1.0, eta0=1.0, beta=1.0, g=0.5)
    assert h.fixed_points(1.0).delta.size == 0
    h = slipfast.Hopper(slipfast.AirSpring(float(c[0]) * 0.999), m=1.0, eta0=1.0, beta=1.0, g=0.5)
    assert h.fixed_points(1.0).delta.size == 2
