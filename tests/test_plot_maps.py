"""The pictures of slipfast.plot.maps (Figures 3, 6, 7 and 11), checked artist by artist."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import doctest
import itertools
import math
import warnings

import matplotlib.pyplot as plt
import numpy as np
import pytest
from matplotlib.axes import Axes
from matplotlib.colors import to_rgba

import slipfast
import slipfast.plot.maps
from slipfast import InvalidParameterError, Status
from slipfast.plot import maps

BETA3 = 1.25
BETA7 = math.pi / 4


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    plt.close("all")


@pytest.fixture
def fig3():
    """Figure 3's hopper (and Figure 6's): k = 100, m = 1, η0 = 1.5, β = 1.25."""
    return slipfast.Hopper(slipfast.LinearSpring(100.0), m=1.0, eta0=1.5, beta=BETA3)


@pytest.fixture
def fig7():
    """Figure 7's hopper: k = 10, m = 1, η0 = 1.5, β = π/4."""
    return slipfast.Hopper(slipfast.LinearSpring(10.0), m=1.0, eta0=1.5, beta=BETA7)


def render(plot, *args, **kwargs):
    """Call a plot function and draw its figure, with every warning an error."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        ax = plot(*args, **kwargs)
        ax.figure.canvas.draw()
    assert isinstance(ax, Axes)
    return ax


def legend_texts(ax):
    return [t.get_text() for t in ax.get_legend().get_texts()]


def span(patch):
    """A patch's extent: (x0, x1) in data coordinates, (y0, y1) in axes fractions."""
    xy = patch.get_patch_transform().transform(patch.get_path().vertices)
    return (xy[:, 0].min(), xy[:, 0].max()), (xy[:, 1].min(), xy[:, 1].max())


def assert_span_is_the_stumble_set(hopper, v, x0, x1, stance="gravity-free"):
    """[x0, x1] is one interval of the gap: every point inside stumbles, just outside not."""
    lo, hi = hopper.touchdown_range
    assert lo < x0 < x1 < hi
    grid = np.linspace(lo, hi, 20_003)[1:-1]
    inside = (grid > x0) & (grid < x1)
    status = hopper.return_map(v, grid, stance=stance).status
    assert np.all(status[inside] == Status.STUMBLE)
    # The edges are bisected to ~1e-15: a nanometre-radian step crosses them.
    edges = np.array([x0, x1])
    at = hopper.return_map(v, edges, stance=stance).status
    assert np.all(at == Status.STUMBLE)
    out = np.array([x0 - 1e-9, x1 + 1e-9])
    beyond = hopper.return_map(v, out[(out > lo) & (out < hi)], stance=stance).status
    assert np.all(beyond != Status.STUMBLE)


# ------------------------------------------------------------------------------ sweep angle


def test_sweep_angle_draws_figure_3s_first_column(fig3):
    speeds = [1.75, 3.5, 5.0, 6.0]
    ax = render(maps.sweep_angle, fig3, speeds)
    lines = ax.get_lines()
    assert len(lines) == 2 * len(speeds) + 2
    lo, hi = fig3.touchdown_range
    for line, v in zip(lines[:4], speeds, strict=True):
        x, y = line.get_xdata(), line.get_ydata()
        assert x[0] == lo and x[-1] == hi and np.all(np.diff(x) > 0)
        np.testing.assert_array_equal(y, fig3.sweep_angle(v, x))
        assert f"{v:g}" in line.get_label()
    fixed, vertical = lines[-2], lines[-1]
    np.testing.assert_allclose(fixed.get_ydata(), [math.pi - 2 * BETA3] * 2, rtol=0, atol=1e-15)
    np.testing.assert_allclose(vertical.get_ydata(), [math.pi / 2 - BETA3] * 2, rtol=0, atol=1e-15)
    # The caption: π − 2β dotted, π/2 − β dashed.
    assert fixed.get_linestyle() == ":" and vertical.get_linestyle() == "--"
    # Section 2.1.5's cases (a) to (d) by the maximum sweep.
    peak = [float(np.max(line.get_ydata())) for line in lines[:4]]
    assert peak[0] < math.pi / 2 - BETA3 < peak[1] < math.pi - 2 * BETA3 < peak[2] < peak[3]
    texts = legend_texts(ax)
    assert r"$\pi - 2\beta$ (fixed points)" in texts and r"$\pi/2 - \beta$" in texts
    assert r"\Delta\psi" in ax.get_ylabel() and r"\delta_n" in ax.get_xlabel()
    assert ax.get_xlim() == (lo, hi)


@pytest.mark.parametrize(
    ("which", "v", "gap"),
    [
        ("fig3", 5.0, False),  # Figure 3(c): (2.26) holds everywhere
        ("fig3", 6.0, True),  # Figure 3(d): it fails inside the range
        ("fig7", 4.5, True),
        ("fig7", 8.0, True),  # downward liftoffs from below the touchdown height too
    ],
)
def test_sweep_angle_exceeds_its_stumble_bound_exactly_in_the_gap(request, which, v, gap):
    hopper = request.getfixturevalue(which)
    ax = render(maps.sweep_angle, hopper, v)
    sweep, bound = ax.get_lines()[:2]
    assert bound.get_linestyle() == "-."
    x, dpsi, top = sweep.get_xdata(), sweep.get_ydata(), bound.get_ydata()
    np.testing.assert_array_equal(bound.get_xdata(), x)
    # The touchdown range's ends are not in the map's (open) domain.
    x, dpsi, top = x[1:-1], dpsi[1:-1], top[1:-1]
    stumble = hopper.return_map(v, x).status == Status.STUMBLE
    np.testing.assert_array_equal(dpsi > top, stumble)
    assert bool(stumble.any()) is gap
    fixed = math.pi - 2 * hopper.beta
    np.testing.assert_array_equal(top[x <= 0], fixed)
    up = x > 0
    assert np.all(top[up] > fixed) and np.all(top[up] < fixed + x[up])


def test_sweep_angle_bound_without_gravity_is_a_level_liftoff(fig3):
    # g = 0: the flight is a straight line, so only a downward liftoff from below stumbles.
    hopper = fig3.replace(g=0.0)
    ax = render(maps.sweep_angle, hopper, 6.0)
    bound = ax.get_lines()[1]
    x = bound.get_xdata()
    expected = math.pi - 2 * BETA3 + np.maximum(x, 0.0)
    np.testing.assert_allclose(bound.get_ydata(), expected, rtol=0, atol=1e-14)


def test_sweep_angle_options(fig3):
    delta = np.array([0.9, -0.2, 0.3, 0.0])
    ax = render(maps.sweep_angle, fig3, [5.0, 6.0], delta=delta, stumble_bound=False, color="k")
    lines = ax.get_lines()
    assert len(lines) == 2 + 2
    for line, v in zip(lines[:2], [5.0, 6.0], strict=True):
        np.testing.assert_array_equal(line.get_xdata(), np.sort(delta))
        np.testing.assert_array_equal(line.get_ydata(), fig3.sweep_angle(v, np.sort(delta)))
        assert to_rgba(line.get_color()) == to_rgba("k")


# ------------------------------------------------------------------------ stumble condition


def printed_sides(hopper, v, delta):
    """Both sides of (2.26) as printed."""
    dpsi = hopper.sweep_angle(v, delta)
    b, g, eta0 = hopper.beta, hopper.g, hopper.eta0
    climb = 2 * g * eta0 * (math.sin(b) - np.sin(b + dpsi))
    return np.sin(delta + math.pi - dpsi - 2 * b) ** 2, climb / (v**2 + climb)


def test_stumble_condition_draws_figure_3s_second_column(fig3):
    ax = render(maps.stumble_condition, fig3, 6.0)
    left, right = ax.get_lines()
    # The caption: left-hand side dotted, right-hand side solid.
    assert left.get_linestyle() == ":" and right.get_linestyle() == "-"
    x = left.get_xdata()
    expected_left, expected_right = printed_sides(fig3, 6.0, x)
    np.testing.assert_allclose(left.get_ydata(), expected_left, rtol=0, atol=1e-12)
    np.testing.assert_allclose(right.get_ydata(), expected_right, rtol=0, atol=1e-12)
    # Figure 3(d): (2.26) fails on an interval inside the range, which is the gap.
    inner = slice(1, -1)
    stumble = fig3.return_map(6.0, x[inner]).status == Status.STUMBLE
    fails = left.get_ydata()[inner] < right.get_ydata()[inner]
    np.testing.assert_array_equal(fails, stumble)
    (patch,) = ax.patches
    (x0, x1), (y0, y1) = span(patch)
    assert (y0, y1) == (0.0, 1.0)
    assert_span_is_the_stumble_set(fig3, 6.0, x0, x1)
    assert "gap (stumble)" in legend_texts(ax)


def test_stumble_condition_has_no_gap_in_figure_3c(fig3):
    ax = render(maps.stumble_condition, fig3, 5.0)
    left, right = ax.get_lines()
    assert np.all(left.get_ydata() >= right.get_ydata())
    assert not ax.patches
    assert "gap (stumble)" not in legend_texts(ax)


def test_stumble_condition_gap_holds_the_downward_liftoffs(fig7):
    # Figure 7's hopper at v̄ = 8: (2.26) compares squares and misses liftoffs that move
    # downwards from below the touchdown height; they stumble, and are shaded.
    ax = render(maps.stumble_condition, fig7, 8.0)
    left, right = ax.get_lines()
    x = left.get_xdata()[1:-1]
    fails = left.get_ydata()[1:-1] < right.get_ydata()[1:-1]
    stumble = fig7.return_map(8.0, x).status == Status.STUMBLE
    missed = stumble & ~fails
    assert missed.any() and not (fails & ~stumble).any()
    (x0, x1), _ = span(ax.patches[0])
    assert np.all((x[missed] >= x0) & (x[missed] <= x1))


# ------------------------------------------------------------------------------ return map


def test_return_map_draws_figure_6c(fig3):
    v = 5.0
    ax = render(maps.return_map, fig3, v)
    gaits = fig3.fixed_points(v)
    assert gaits.stable.tolist() == [True, False]
    lines = ax.get_lines()
    assert len(lines) == 5  # map, stance map, identity, stable, unstable
    p, stance, identity, stable, unstable = lines
    x = p.get_xdata()
    lo, hi = fig3.touchdown_range
    assert lo < x[0] < x[1] and x[-2] < x[-1] < hi and x.size == maps.DEFAULT_POINTS
    step = fig3.return_map(v, x)
    np.testing.assert_array_equal(p.get_ydata(), step.delta)
    np.testing.assert_array_equal(stance.get_xdata(), x)
    np.testing.assert_array_equal(stance.get_ydata(), step.delta_lo)
    assert np.all(np.isfinite(stance.get_ydata()))
    assert stance.get_linestyle() == ":"
    np.testing.assert_array_equal(identity.get_xdata(), identity.get_ydata())
    assert tuple(identity.get_xdata()) == (x[0], x[-1])
    # Filled where stable, open where not, on the identity at the gaits.
    np.testing.assert_array_equal(stable.get_xdata(), gaits.delta[gaits.stable])
    np.testing.assert_array_equal(stable.get_ydata(), gaits.delta[gaits.stable])
    np.testing.assert_array_equal(unstable.get_xdata(), gaits.delta[~gaits.stable])
    np.testing.assert_array_equal(unstable.get_ydata(), gaits.delta[~gaits.stable])
    assert to_rgba(stable.get_markerfacecolor()) == to_rgba(stable.get_markeredgecolor())
    assert to_rgba(unstable.get_markerfacecolor()) == to_rgba("white")
    # The markers sit where the drawn map crosses the identity.
    np.testing.assert_allclose(np.interp(gaits.delta, x, p.get_ydata()), gaits.delta, atol=1e-5)
    assert not ax.patches
    texts = legend_texts(ax)
    for label in ["stable fixed point", "unstable fixed point", r"$\delta_{n+1} = \delta_n$"]:
        assert label in texts
    assert "gap (stumble)" not in texts
    assert r"\delta_n" in ax.get_xlabel() and r"\delta_{n+1}" in ax.get_ylabel()


def test_return_map_shades_figure_6ds_gap(fig3):
    v = 6.0
    ax = render(maps.return_map, fig3, v)
    p, stance, _identity, unstable = ax.get_lines()
    gaits = fig3.fixed_points(v)
    assert not gaits.stable.any()
    np.testing.assert_array_equal(unstable.get_xdata(), gaits.delta)
    (patch,) = ax.patches
    (x0, x1), (y0, y1) = span(patch)
    assert (y0, y1) == (0.0, 1.0)
    assert patch.get_hatch() == "///"
    assert_span_is_the_stumble_set(fig3, v, x0, x1)
    # The gap lies between the two fixed points (section 2.1.5, case (d)).
    assert gaits.delta[0] < x0 < x1 < gaits.delta[1]
    x = p.get_xdata()
    in_gap = (x >= x0) & (x <= x1)
    assert in_gap.sum() > 100
    # P is undefined in the gap; the stance map is not.
    assert np.all(np.isnan(p.get_ydata()[in_gap]))
    assert np.all(np.isfinite(stance.get_ydata()[in_gap]))
    assert legend_texts(ax).count("gap (stumble)") == 1


def test_return_map_draws_figure_7s_speeds(fig7):
    speeds = [3.2, 3.8, 4.5, 5.0, 6.0, 8.0]
    ax = render(maps.return_map, fig7, speeds, show_stance_map=False)
    gaits = [fig7.fixed_points(v) for v in speeds]
    # The caption: a saddle node, then only one fixed point at high speed.
    assert [len(g) for g in gaits] == [0, 2, 2, 1, 1, 1]
    markers = sum(int(g.stable.any()) + int((~g.stable).any()) for g in gaits)
    lines = ax.get_lines()
    assert len(lines) == len(speeds) + 1 + markers
    for line, v in zip(lines[: len(speeds)], speeds, strict=True):
        np.testing.assert_array_equal(line.get_ydata(), fig7.return_map(v, line.get_xdata()).delta)
    drawn = np.sort(np.concatenate([m.get_xdata() for m in lines[len(speeds) + 1 :]]))
    np.testing.assert_array_equal(drawn, np.sort(np.concatenate([g.delta for g in gaits])))
    # One band per speed with a gap (4.5 and up), along the bottom, slowest lowest.
    bands = [span(patch) for patch in ax.patches]
    assert len(bands) == 4
    tops = [y1 for _, (_, y1) in bands]
    assert tops == sorted(tops) and tops[-1] < 0.25
    for (_, (y0, y1)), (_, (next_y0, _)) in itertools.pairwise(bands):
        assert y0 < y1 < next_y0
    # The gap widens with the speed; at 5 and above it reaches the top of the range.
    (a0, a1), _ = bands[0]
    assert_span_is_the_stumble_set(fig7, 4.5, a0, a1)
    widths = [x1 - x0 for (x0, x1), _ in bands]
    assert widths == sorted(widths)
    x = lines[0].get_xdata()
    for (_, x1), _ in bands[1:]:
        assert x1 == x[-1]
    assert legend_texts(ax).count("gap (stumble)") == 1


def test_return_map_with_gravity_in_stance(fig3):
    v = 6.0
    ax = render(maps.return_map, fig3, v, stance="gravity")
    p, stance = ax.get_lines()[:2]
    step = fig3.return_map(v, p.get_xdata(), stance="gravity")
    np.testing.assert_array_equal(p.get_ydata(), step.delta)
    np.testing.assert_array_equal(stance.get_ydata(), step.delta_lo)
    gaits = fig3.fixed_points(v, stance="gravity")
    drawn = np.concatenate([m.get_xdata() for m in ax.get_lines()[3:]])
    np.testing.assert_array_equal(np.sort(drawn), gaits.delta)
    assert ax.patches
    for patch in ax.patches:
        (x0, x1), _ = span(patch)
        assert_span_is_the_stumble_set(fig3, v, x0, x1, stance="gravity")


def test_return_map_figure_11_air_spring():
    # Figure 11: c = 23, m = 1, η0 = 1.25 (SPEC §4.1), β = 1.25; the upper fixed point persists.
    hopper = slipfast.Hopper(slipfast.AirSpring(23.0), m=1.0, eta0=1.25, beta=1.25)
    ax = render(maps.return_map, hopper, 12.2)
    gaits = hopper.fixed_points(12.2)
    assert len(gaits) == 2
    drawn = np.concatenate([m.get_xdata() for m in ax.get_lines()[3:]])
    np.testing.assert_array_equal(np.sort(drawn), gaits.delta)
    (patch,) = ax.patches
    (x0, x1), _ = span(patch)
    assert_span_is_the_stumble_set(hopper, 12.2, x0, x1)


def test_return_map_options(fig3):
    ax = render(
        maps.return_map,
        fig3,
        6.0,
        show_stance_map=False,
        show_fixed_points=False,
        show_gap=False,
        color="k",
        lw=2.5,
    )
    p, identity = ax.get_lines()
    assert to_rgba(p.get_color()) == to_rgba("k") and p.get_linewidth() == 2.5
    np.testing.assert_array_equal(identity.get_xdata(), identity.get_ydata())
    assert not ax.patches
    assert r"\delta_n^{LO}" not in ax.get_ylabel()


def test_return_map_on_a_given_range(fig3):
    delta = np.linspace(0.0, 0.6, 301)[::-1]
    ax = render(maps.return_map, fig3, 5.0, delta=delta)
    p = ax.get_lines()[0]
    np.testing.assert_array_equal(p.get_xdata(), np.sort(delta))
    assert ax.get_xlim() == (0.0, 0.6)
    # Only the gait inside the range is marked.
    gaits = fig3.fixed_points(5.0)
    markers = ax.get_lines()[3:]
    assert len(markers) == 1
    np.testing.assert_array_equal(markers[0].get_xdata(), gaits.delta[gaits.delta <= 0.6])


# ------------------------------------------------------------------------- common behaviour

PLOTS = [maps.sweep_angle, maps.stumble_condition, maps.return_map]


@pytest.mark.parametrize("plot", PLOTS)
def test_draws_on_the_given_axes(fig3, plot):
    _fig, ax = plt.subplots()
    before = plt.get_fignums()
    out = render(plot, fig3, 6.0, ax=ax)
    assert out is ax
    assert ax.get_lines() and ax.get_legend() is not None
    assert plt.get_fignums() == before


@pytest.mark.parametrize("plot", PLOTS)
def test_makes_a_new_figure_without_axes(fig3, plot):
    before = set(plt.get_fignums())
    ax = render(plot, fig3, 6.0)
    new = set(plt.get_fignums()) - before
    assert new == {ax.figure.number}
    assert ax.figure.axes == [ax]


@pytest.mark.parametrize("plot", PLOTS)
@pytest.mark.parametrize("v", [-1.0, 0.0, math.nan, math.inf, [5.0, -5.0], [], [[5.0]]])
def test_bad_speeds_raise_before_drawing(fig3, plot, v):
    before = plt.get_fignums()
    with pytest.raises(InvalidParameterError):
        plot(fig3, v)
    assert plt.get_fignums() == before


@pytest.mark.parametrize("plot", PLOTS)
@pytest.mark.parametrize("v", [True, "fast", [5.0, 1j]])
def test_speeds_that_are_not_real_numbers_raise(fig3, plot, v):
    with pytest.raises(TypeError):
        plot(fig3, v)


@pytest.mark.parametrize("plot", PLOTS)
@pytest.mark.parametrize("delta", [[0.3], [[0.1, 0.2]], [0.1, math.nan]])
def test_bad_angle_grids_raise(fig3, plot, delta):
    with pytest.raises(InvalidParameterError):
        plot(fig3, 5.0, delta=delta)


@pytest.mark.parametrize("plot", [maps.sweep_angle, maps.stumble_condition])
def test_angles_outside_the_touchdown_range_raise(fig3, plot):
    with pytest.raises(InvalidParameterError):
        plot(fig3, 5.0, delta=[0.0, BETA3 + 0.1])


def test_return_map_rejects_a_bad_stance_and_a_pitching_body(fig3):
    with pytest.raises(InvalidParameterError):
        maps.return_map(fig3, 5.0, stance="sideways")
    body = fig3.replace(d=0.1, inertia=0.01)
    with pytest.raises(InvalidParameterError):
        maps.return_map(body, 5.0, stance="gravity")
    assert not plt.get_fignums()


def test_docstring_examples():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        result = doctest.testmod(slipfast.plot.maps, optionflags=doctest.ELLIPSIS)
    assert result.attempted > 0
    assert result.failed == 0
