"""Pictures of the sweeps (slipfast.plot.analysis): each draws what its result holds.

Every test renders its figure with warnings as errors and checks the artists against the
result drawn: line styles against the branches' stability, the hatched gap against the
diagram's gap intervals, markers against the located bifurcations, the inset's range, the
basin map's cells against the grid's outcomes, the sheet's lines against its boundary points.
"""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import doctest
import warnings

import matplotlib.pyplot as plt
import numpy as np
import pytest
from matplotlib.collections import QuadMesh
from matplotlib.contour import ContourSet
from matplotlib.patches import PathPatch

import slipfast
import slipfast.plot.analysis as analysis
from slipfast import Status


@pytest.fixture(autouse=True)
def _strict_and_closed():
    """Warnings are errors inside every test; every figure is closed after it."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        yield
    plt.close("all")


def render(ax):
    """Draw the figure (tick labels, legends, hatches are made only when drawn)."""
    ax.figure.canvas.draw()


def by_gid(ax, gid):
    return [a for a in ax.get_children() if a.get_gid() == gid]


def legend_texts(ax):
    return [t.get_text() for t in ax.get_legend().get_texts()]


def fig8a():
    return slipfast.Hopper(slipfast.LinearSpring(50.0), eta0=1.5, beta=0.8)


def fig8b():
    # SPEC §4.1: η0 = 1.25, not the caption's 1.5.
    return slipfast.Hopper(slipfast.AirSpring(23.0), eta0=1.25, beta=1.25)


def fig12():
    return slipfast.Hopper(slipfast.AirSpring(0.01839), eta0=0.173, beta=0.961)


@pytest.fixture(scope="module")
def diagram_8a():
    return fig8a().bifurcation_diagram((6.0, 14.0), progress=False)


@pytest.fixture(scope="module")
def diagram_8b():
    return fig8b().bifurcation_diagram((2.0, 12.0), progress=False)


@pytest.fixture(scope="module")
def grid_13():
    v = np.linspace(1.5, 1.75, 26)
    d0 = np.linspace(0.0, 0.961, 21)
    return fig12().basins(v[:, None], d0[None, :], n_max=300), v, d0


@pytest.fixture(scope="module")
def exponents_12():
    v = np.linspace(1.69, 1.73, 41)
    return fig12().lyapunov(v, n_max=2000, full=True), v


@pytest.fixture(scope="module")
def sheet_14():
    # Figure 14(a)/(c): the linear spring at β = 1.25, gravity in stance; at g̃ = 1 every gait
    # is unstable.
    return slipfast.sheet(
        slipfast.LinearSpring, 1.25, (0.3, 20.0), [0.01, 0.1, 0.5, 1.0], gap_samples=11,
        progress=False,
    )  # fmt: skip


# --- bifurcation_diagram ------------------------------------------------------------------


@pytest.mark.parametrize("name", ["diagram_8a", "diagram_8b"])
def test_branches_are_solid_where_stable_and_dashed_where_not(name, request):
    d = request.getfixturevalue(name)
    ax = analysis.bifurcation_diagram(d)
    render(ax)
    stability = {
        (float(p), float(x)): bool(s)
        for b in d.branches
        for p, x, s in zip(b.p, b.delta, b.stable, strict=True)
    }
    lines = by_gid(ax, "stable-branch") + by_gid(ax, "unstable-branch")
    assert {line.get_linestyle() for line in by_gid(ax, "stable-branch")} == {"-"}
    assert {line.get_linestyle() for line in by_gid(ax, "unstable-branch")} == {"--"}
    seen = set()
    for line in lines:
        solid = line.get_linestyle() == "-"
        xy = list(zip(line.get_xdata(), line.get_ydata(), strict=True))
        # The end points may be joints (the located bifurcations); every other vertex is a
        # branch point of the line's stability.
        for point in xy[1:-1]:
            assert stability[point] is solid, point
        seen.update(p for p in xy if p in stability)
    assert seen == set(stability)
    # Both styles meet at each located bifurcation: the style switches there.
    for b in d.bifurcations:
        styles = {
            line.get_linestyle()
            for line in lines
            if (b.p, b.delta) in zip(line.get_xdata(), line.get_ydata(), strict=True)
        }
        assert styles == {"-", "--"}, b


@pytest.mark.parametrize("name", ["diagram_8a", "diagram_8b"])
def test_the_gap_is_one_hatched_patch_spanning_the_diagrams_gap(name, request):
    d = request.getfixturevalue(name)
    ax = analysis.bifurcation_diagram(d)
    render(ax)
    (patch,) = by_gid(ax, "gap")
    assert isinstance(patch, PathPatch) and patch.get_hatch() == analysis.GAP_HATCH
    path = patch.get_path()
    (x0, y0), (x1, y1) = path.get_extents().get_points()
    # It opens at the located onset (a point there) and runs to the last sample with a gap.
    assert d.gap_onsets.size == 1 and d.gap_closings.size == 0
    assert x0 == pytest.approx(d.gap_onsets[0], abs=1e-12)
    assert x1 == pytest.approx(d.gap_p.max(), abs=1e-12)
    assert y0 == pytest.approx(d.gap_lower.min(), abs=1e-12)
    assert y1 == pytest.approx(d.gap_upper.max(), abs=1e-12)
    # Inside each sampled interval, outside it just above and below.
    width = 1e-3 * (d.gap_upper.max() - d.gap_lower.min())
    for p, lo, hi in zip(d.gap_p, d.gap_lower, d.gap_upper, strict=True):
        assert path.contains_point((p, 0.5 * (lo + hi)))
        assert not path.contains_point((p, hi + width))
        assert not path.contains_point((p, lo - width))
    # Nothing below the onset, where the map is defined for every δ.
    mid = 0.5 * (d.gap_lower[0] + d.gap_upper[0])
    assert not path.contains_point((d.gap_onsets[0] - 0.01, mid))
    assert "gap (map undefined)" in legend_texts(ax)


def test_a_diagram_without_gap_draws_no_hatch():
    d = fig8a().bifurcation_diagram((6.0, 9.0), progress=False)  # below v̄_GP ≈ 9.59
    assert d.gap_p.size == 0
    ax = analysis.bifurcation_diagram(d)
    render(ax)
    assert by_gid(ax, "gap") == [] and not any(p.get_hatch() for p in ax.patches)
    assert "gap (map undefined)" not in legend_texts(ax)


def gap_diagram(p, lower, upper, onsets=(), closings=()):
    """A diagram holding only a gap, as the core reports one."""
    f = lambda x: np.array(x, dtype=np.float64)  # noqa: E731
    return slipfast.BifurcationDiagram(
        "v", (0.0, 10.0), [], f(p), f(lower), f(upper), f(onsets), f(closings)
    )


def test_a_gap_that_closes_and_reopens_is_two_regions():
    # Sampled at 0, 1, ..., 10: open on [0.5, 3.5] and [6.5, 8], closed in between.
    d = gap_diagram(
        [1, 2, 3, 7, 8], [0.4, 0.3, 0.35, 0.4, 0.3], [0.5, 0.6, 0.45, 0.5, 0.6],
        onsets=[0.5, 6.5], closings=[3.5],
    )  # fmt: skip
    ax = analysis.bifurcation_diagram(d)
    render(ax)
    (patch,) = by_gid(ax, "gap")
    path = patch.get_path()
    assert path.contains_point((2.5, 0.45)) and path.contains_point((7.5, 0.45))
    # The tips: towards the located onsets and closing, not beyond them.
    assert path.contains_point((3.3, 0.4)) and not path.contains_point((3.6, 0.4))
    assert path.contains_point((0.7, 0.45)) and not path.contains_point((0.4, 0.45))
    assert path.contains_point((6.7, 0.45)) and not path.contains_point((6.4, 0.45))
    # Not joined across the closed stretch.
    assert not path.contains_point((5.0, 0.45))
    (x0, _), (x1, _) = path.get_extents().get_points()
    assert (x0, x1) == (0.5, 8.0)


def test_a_gap_seen_at_one_sample_narrows_to_its_onset():
    d = gap_diagram([2.0], [0.2], [0.4], onsets=[1.8])
    ax = analysis.bifurcation_diagram(d)
    render(ax)
    (patch,) = by_gid(ax, "gap")
    (x0, y0), (x1, y1) = patch.get_path().get_extents().get_points()
    assert (x0, x1) == (1.8, 2.0) and (y0, y1) == (0.2, 0.4)


def test_an_empty_diagram_draws_nothing_and_does_not_warn():
    ax = analysis.bifurcation_diagram(gap_diagram([], [], []))
    render(ax)
    assert not ax.has_data() and ax.get_legend() is None


@pytest.mark.parametrize("name", ["diagram_8a", "diagram_8b"])
def test_bifurcations_are_marked_where_the_diagram_locates_them(name, request):
    d = request.getfixturevalue(name)
    ax = analysis.bifurcation_diagram(d)
    render(ax)
    (sn,) = by_gid(ax, "saddle-node")
    (pd,) = by_gid(ax, "period-doubling")
    assert sn.get_marker() == "o" and pd.get_marker() == "^"
    assert sn.get_linestyle() == pd.get_linestyle() == "None"
    np.testing.assert_array_equal(sn.get_xdata(), d.saddle_nodes)
    np.testing.assert_array_equal(pd.get_xdata(), d.period_doublings)
    kinds = {"saddle-node": sn, "period-doubling": pd}
    for b in d.bifurcations:
        line = kinds[b.kind]
        assert b.delta in line.get_ydata()
    assert legend_texts(ax) == [
        "stable",
        "unstable",
        "gap (map undefined)",
        "saddle node",
        "period doubling",
    ]
    # Figure 8(a) and (b): v̄_SN = 8.12 and 3.95 (the computed folds are 0.2 % above/below).
    assert sn.get_xdata()[0] == pytest.approx(8.12 if name == "diagram_8a" else 3.95, rel=5e-3)


def test_the_basin_boundary_separates_staying_from_failing_starts(grid_13):
    result, v, d0 = grid_13
    d = fig12().bifurcation_diagram((1.5, 1.75), progress=False)
    ax = analysis.bifurcation_diagram(d, basin=(result, v, d0))
    render(ax)
    (contour,) = by_gid(ax, "basin-boundary")
    assert isinstance(contour, ContourSet) and list(contour.levels) == [0.5]
    vertices = np.concatenate([p.vertices for p in contour.get_paths()])
    staying = result.status == Status.OK
    assert staying.any() and not staying.all()
    # On every speed of the grid, the boundary crosses midway between a start that stays and
    # its neighbour that fails, and only there.
    crossings = 0
    for i, speed in enumerate(v):
        at = vertices[np.isclose(vertices[:, 0], speed, rtol=0, atol=1e-12)]
        change = np.flatnonzero(staying[i, 1:] != staying[i, :-1])
        expected = 0.5 * (d0[change] + d0[change + 1])
        got = np.unique(at[:, 1].round(12))
        assert got.shape == expected.shape and np.allclose(got, expected, atol=1e-9), speed
        crossings += change.size
    assert crossings > 10
    assert "basin boundary" in legend_texts(ax)


def test_the_recorded_basin_coordinates_give_the_same_boundary(grid_13):
    result, v, d0 = grid_13
    d = fig12().bifurcation_diagram((1.5, 1.75), gap_samples=0, progress=False)
    given = analysis.bifurcation_diagram(d, basin=(result, v, d0))
    recorded = analysis.bifurcation_diagram(d, basin=(result, None, None))
    (a,), (b,) = by_gid(given, "basin-boundary"), by_gid(recorded, "basin-boundary")
    np.testing.assert_array_equal(
        np.concatenate([p.vertices for p in a.get_paths()]),
        np.concatenate([p.vertices for p in b.get_paths()]),
    )


def test_bifurcation_diagram_bad_arguments(diagram_8a, grid_13):
    result, v, d0 = grid_13
    with pytest.raises(TypeError, match="diagram"):
        analysis.bifurcation_diagram(result)
    with pytest.raises(TypeError, match="basin"):
        analysis.bifurcation_diagram(diagram_8a, basin=result)
    with pytest.raises(slipfast.InvalidParameterError, match="v must have one value per row"):
        analysis.bifurcation_diagram(diagram_8a, basin=(result, v[:-1], d0))


# --- lyapunov ------------------------------------------------------------------------------


def test_the_exponent_curve_zero_line_and_undefined_speeds(exponents_12):
    result, v = exponents_12
    ax = analysis.lyapunov(result, v)
    render(ax)
    ok = result.status == Status.OK
    assert ok.any() and not ok.all()  # the gap opens at v̄_GP ≈ 1.7155 inside the range
    (curve,) = by_gid(ax, "exponent")
    np.testing.assert_array_equal(curve.get_xdata(), v)
    np.testing.assert_array_equal(curve.get_ydata(), np.where(ok, result.exponent, np.nan))
    (zero,) = by_gid(ax, "zero")
    assert list(zero.get_ydata()) == [0.0, 0.0]
    (rug,) = by_gid(ax, "undefined")
    np.testing.assert_array_equal(rug.get_xdata(), v[~ok])
    assert legend_texts(ax) == ["orbit left the domain"]
    # Figure 12: positive exponents (chaos) just below the gap.
    assert np.any(np.asarray(result.exponent)[ok] > 0)


def test_the_inset_magnifies_the_requested_speeds(exponents_12):
    result, v = exponents_12
    window = (1.70, 1.716)
    ax = analysis.lyapunov(result, v, inset=window)
    render(ax)
    (inset,) = ax.child_axes
    assert inset.get_gid() == "inset"
    assert inset.get_xlim() == pytest.approx(window, abs=0)
    (curve,) = by_gid(inset, "exponent")
    np.testing.assert_array_equal(curve.get_xdata(), v)
    ok = result.status == Status.OK
    inside = np.asarray(result.exponent)[ok & (v >= window[0]) & (v <= window[1])]
    bottom, top = inset.get_ylim()
    assert bottom < min(inside.min(), 0.0) and top > max(inside.max(), 0.0)
    # Magnified: the inset spans less than the main axes vertically.
    assert top - bottom < 0.5 * np.ptp(ax.get_ylim())


def test_a_grid_of_starts_draws_one_curve_per_starting_angle():
    v = np.linspace(1.60, 1.70, 11)
    d0 = np.array([0.3, 0.5])
    result = fig12().lyapunov(v[:, None], delta0=d0[None, :], n_max=500, full=True)
    ax = analysis.lyapunov(result, v[:, None])
    render(ax)
    curves = by_gid(ax, "exponent")
    assert len(curves) == 2
    for j, curve in enumerate(curves):
        np.testing.assert_array_equal(curve.get_xdata(), v)
        np.testing.assert_array_equal(curve.get_ydata(), result.exponent[:, j])


def test_lyapunov_bad_arguments(exponents_12):
    result, v = exponents_12
    with pytest.raises(slipfast.InvalidParameterError, match="inset"):
        analysis.lyapunov(result, v, inset=(1.72, 1.70))
    with pytest.raises(slipfast.InvalidParameterError, match="v must broadcast"):
        analysis.lyapunov(result, v[:-1])
    with pytest.raises(slipfast.InvalidParameterError, match="inset_bounds"):
        analysis.lyapunov(result, v, inset=(1.70, 1.72), inset_bounds=(0.1, 0.1))
    with pytest.raises(TypeError, match="LyapunovResult"):
        analysis.lyapunov(v, v)


# --- orbit_diagram -------------------------------------------------------------------------


def test_the_orbit_diagram_dots_are_the_attractor_points():
    hopper = fig12()
    od = hopper.orbit_diagram(np.linspace(1.60, 1.80, 21), keep=16, transient=200, progress=False)
    ax = analysis.orbit_diagram(od)
    render(ax)
    (dots,) = by_gid(ax, "attractor")
    assert dots.get_marker() == "." and dots.get_linestyle() == "None"
    assert dots.get_markersize() <= 2
    v, d = od.scatter()
    np.testing.assert_array_equal(dots.get_xdata(), v)
    np.testing.assert_array_equal(dots.get_ydata(), d)
    stumbled = od.status != Status.OK
    assert stumbled.any() and not stumbled.all()  # orbits fall into the gap above v̄_GP
    (rug,) = by_gid(ax, "undefined")
    np.testing.assert_array_equal(rug.get_xdata(), od.v[stumbled])


def test_an_orbit_diagram_over_a_bifurcation_diagram_keeps_its_legend(diagram_8a):
    hopper = fig8a()
    ax = analysis.bifurcation_diagram(diagram_8a)
    od = hopper.orbit_diagram(np.linspace(8.5, 12.0, 15), keep=8, transient=100, progress=False)
    assert analysis.orbit_diagram(od, ax=ax) is ax
    render(ax)
    texts = legend_texts(ax)
    assert texts[:5] == [
        "stable",
        "unstable",
        "gap (map undefined)",
        "saddle node",
        "period doubling",
    ]
    assert ("orbit left the domain" in texts) == bool(np.any(od.status != Status.OK))


# --- basins --------------------------------------------------------------------------------


def expected_names(result):
    """Each start's class name, derived directly from the grid."""
    names = np.empty(result.period.shape, dtype=object)
    for idx in np.ndindex(result.period.shape):
        k, s = int(result.period[idx]), int(result.status[idx])
        if k > 0:
            names[idx] = f"period {k}"
        elif s == Status.OK:
            names[idx] = "undecided"
        else:
            names[idx] = Status(s).name.lower().replace("_", " ")
    return names


def mesh_names(ax):
    """The class name of each cell of the basin map, through its colourbar's labels."""
    (mesh,) = by_gid(ax, "basins")
    assert isinstance(mesh, QuadMesh)
    labels = [t.get_text() for t in mesh.colorbar.ax.get_yticklabels()]
    ticks = mesh.colorbar.get_ticks()
    assert list(ticks) == list(range(len(labels)))
    values = np.asarray(mesh.get_array())
    return np.array(labels, dtype=object)[values.astype(int)], labels


def test_the_basin_map_has_a_cell_per_start_named_by_its_outcome(grid_13):
    result, v, d0 = grid_13
    ax = analysis.basins(result, v, d0)
    render(ax)
    names, labels = mesh_names(ax)
    # Speeds along x, starting angles up: the image is the grid transposed.
    assert names.shape == (d0.size, v.size) == result.period.T.shape
    expected = expected_names(result)
    np.testing.assert_array_equal(names, expected.T)
    assert set(labels) == set(expected.ravel())
    assert {"period 1", "period 2", "stumble", "reversal"} <= set(labels)
    # Periods first, increasing, then the others.
    periods = [int(x.split()[1]) for x in labels if x.startswith("period")]
    assert labels[: len(periods)] == [f"period {k}" for k in sorted(periods)]
    # The cells sit at the grid's coordinates: their edges midway between starts.
    (mesh,) = by_gid(ax, "basins")
    corners = mesh.get_coordinates()
    np.testing.assert_allclose(corners[0, 1:-1, 0], 0.5 * (v[1:] + v[:-1]), rtol=1e-15)
    np.testing.assert_allclose(corners[1:-1, 0, 1], 0.5 * (d0[1:] + d0[:-1]), rtol=1e-15)
    assert ax.get_xlabel().startswith("v̄") and ax.get_ylabel().startswith("δ0")


def test_unsorted_and_transposed_grids_give_the_same_map(grid_13):
    result, v, d0 = grid_13
    reference, _ = mesh_names(analysis.basins(result, v, d0))
    flipped = slipfast.Basins(*(a[::-1, ::-1] for a in (
        result.period, result.status, result.strides, result.delta)))  # fmt: skip
    names, _ = mesh_names(analysis.basins(flipped, v[::-1], d0[::-1]))
    np.testing.assert_array_equal(names, reference)
    transposed = slipfast.Basins(result.period.T, result.status.T, result.strides.T, result.delta.T)
    names, _ = mesh_names(analysis.basins(transposed, v[None, :], d0[:, None]))
    np.testing.assert_array_equal(names, reference)


def test_the_recorded_coordinates_are_used_when_none_are_given(grid_13):
    result, v, d0 = grid_13
    reference, _ = mesh_names(analysis.basins(result, v, d0))
    names, _ = mesh_names(analysis.basins(result))
    np.testing.assert_array_equal(names, reference)


def test_basins_bad_arguments(grid_13):
    result, v, d0 = grid_13
    line = fig12().basins(1.6, np.linspace(0.1, 0.8, 5), n_max=50)
    with pytest.raises(slipfast.InvalidParameterError, match="basins must be a two-dimensional"):
        analysis.basins(line, 1.6, np.linspace(0.1, 0.8, 5))
    with pytest.raises(slipfast.InvalidParameterError, match="delta0 must have one value"):
        analysis.basins(result, v, d0[:-2])
    with pytest.raises(slipfast.InvalidParameterError, match="v must not repeat"):
        analysis.basins(result, np.full(v.size, 1.6), d0)
    bare = slipfast.Basins(result.period, result.status, result.strides, result.delta)
    with pytest.raises(slipfast.InvalidParameterError, match="v is required"):
        analysis.basins(bare)


# --- sheet ---------------------------------------------------------------------------------


def finite_points(line):
    x, y = np.asarray(line.get_xdata()), np.asarray(line.get_ydata())
    keep = np.isfinite(x)
    return sorted(zip(x[keep].tolist(), y[keep].tolist(), strict=True))


def test_the_sheets_boundary_lines_are_its_curves(sheet_14):
    ax = analysis.sheet(sheet_14)
    render(ax)
    drawn = 0
    for gid, (g, s) in {
        "saddle-node": sheet_14.saddle_nodes,
        "period-doubling": sheet_14.period_doublings,
        "gap-onset": sheet_14.gap_onsets,
        "gap-closing": sheet_14.gap_closings,
    }.items():
        lines = by_gid(ax, gid)
        if g.size == 0:
            assert lines == []
            continue
        (line,) = lines
        # Drawn in the (stiffness, g̃) plane: x the stiffness, y g̃.
        assert finite_points(line) == sorted(zip(s.tolist(), g.tolist(), strict=True))
        drawn += 1
    assert drawn >= 3
    texts = legend_texts(ax)
    assert texts[:3] == ["no period-1 gait", "unstable gaits only", "a stable gait"]
    assert {"saddle node", "period doubling", "gap closes"} <= set(texts)
    assert ax.get_xlabel() == "k̃" and ax.get_ylabel() == "g̃"


def test_the_sheets_map_shows_where_stable_gaits_exist(sheet_14):
    cells = 200
    ax = analysis.sheet(sheet_14, resolution=cells)
    render(ax)
    (mesh,) = by_gid(ax, "stability")
    classes = np.asarray(mesh.get_array()).astype(int)
    assert classes.shape == (sheet_14.g_tilde.size, cells)
    lo, hi = sheet_14.slices[0].range
    edges = np.linspace(lo, hi, cells + 1)
    centres = 0.5 * (edges[1:] + edges[:-1])
    for row, d in zip(classes, sheet_14.slices, strict=True):
        p = np.concatenate([b.p for b in d.branches])
        # No gait outside the branches' extent in the stiffness group.
        outside = (centres < p.min() - (hi - lo) / cells) | (centres > p.max() + (hi - lo) / cells)
        assert np.all(row[outside] == 0)
        for b in d.branches:
            for i in range(3, len(b) - 3):
                # The cell whose centre is nearest the point, when that centre lies on the
                # same short run of the branch (not past a fold).
                j = int(np.argmin(np.abs(centres - b.p[i])))
                near = b.p[i - 3 : i + 4]
                if not near.min() <= centres[j] <= near.max():
                    continue
                if b.stable[i - 3 : i + 4].all():
                    assert row[j] == 2, b.p[i]
                elif not b.stable[i - 3 : i + 4].any():
                    assert row[j] >= 1, b.p[i]
        if not any(b.stable.any() for b in d.branches):
            assert 2 not in row
    # Figure 14(c): at g̃ = 1 only the unstable gait remains; below, stable gaits exist.
    assert 2 not in classes[-1] and 1 in classes[-1]
    assert all(2 in r for r in classes[:-1])


def polylines(line):
    """A NaN-broken line's pieces as lists of (x, y)."""
    pieces, current = [], []
    for x, y in zip(line.get_xdata(), line.get_ydata(), strict=True):
        if np.isfinite(x):
            current.append((float(x), float(y)))
        elif current:
            pieces.append(current)
            current = []
    return pieces + ([current] if current else [])


def test_boundary_points_are_joined_rank_by_rank_across_slices():
    # Two gap onsets per slice but one in the last: the i-th smallest joins the i-th of the
    # next slice, and the second line stops where the slices stop having a second point. The
    # slices come unsorted in g̃.
    def slice_(onsets):
        empty = np.empty(0)
        return slipfast.BifurcationDiagram(
            "k", (0.0, 10.0), [], empty, empty, empty, np.array(onsets), empty
        )

    s = slipfast.Sheet(
        "linear", "k_tilde", 1.25, "gravity", np.array([0.3, 0.1, 0.2]),
        [slice_([3.0]), slice_([6.0, 2.0]), slice_([2.5, 6.5])],
    )  # fmt: skip
    ax = analysis.sheet(s, resolution=10)
    render(ax)
    (line,) = by_gid(ax, "gap-onset")
    assert polylines(line) == [[(2.0, 0.1), (2.5, 0.2), (3.0, 0.3)], [(6.0, 0.1), (6.5, 0.2)]]
    assert by_gid(ax, "saddle-node") == []
    (mesh,) = by_gid(ax, "stability")
    assert not np.asarray(mesh.get_array()).any()  # no branches: no gait anywhere


def test_the_sheet_surface_needs_a_3d_axes(sheet_14):
    ax = analysis.sheet(sheet_14, kind="surface")
    render(ax)
    assert ax.name == "3d"
    (surface,) = by_gid(ax, "surface")
    assert len(surface.get_paths()) > 100
    stable, unstable = by_gid(ax, "stable-branch"), by_gid(ax, "unstable-branch")
    assert {line.get_linestyle() for line in stable} == {"-"}
    assert {line.get_linestyle() for line in unstable} == {"--"}
    # Every slice's branches are drawn at its g̃.
    slices = {float(line.get_data_3d()[1][0]) for line in stable + unstable}
    assert slices == set(sheet_14.g_tilde.tolist())
    (sn,) = by_gid(ax, "saddle-node")
    np.testing.assert_array_equal(np.sort(sn.get_data_3d()[0]), np.sort(sheet_14.saddle_nodes[1]))
    flat = plt.figure().add_subplot()
    with pytest.raises(slipfast.InvalidParameterError, match="3-D"):
        analysis.sheet(sheet_14, ax=flat, kind="surface")
    three = plt.figure().add_subplot(projection="3d")
    assert analysis.sheet(sheet_14, ax=three, kind="surface") is three
    with pytest.raises(slipfast.InvalidParameterError, match="2-D"):
        analysis.sheet(sheet_14, ax=three, kind="map")


def test_the_sheet_surfaces_legend_names_its_colours(sheet_14):
    ax = analysis.sheet(sheet_14, kind="surface")
    render(ax)
    legend = ax.get_legend()
    keys = dict(zip((t.get_text() for t in legend.get_texts()), legend.legend_handles, strict=True))
    (surface,) = by_gid(ax, "surface")
    # The surface's faces have exactly the two colours its legend names.
    faces = {tuple(np.round(c, 6)) for c in surface.get_facecolor()}
    named = {
        tuple(np.round(keys[f"surface: {n}"].get_facecolor(), 6)) for n in ("stable", "unstable")
    }
    assert faces == named


def test_a_legend_that_would_hide_data_goes_outside_the_axes(sheet_14):
    # The map's cells fill the axes: on a new figure (whose layout makes room), the legend
    # is beside the axes; on a figure without a layout engine, inside it.
    ax = analysis.sheet(sheet_14, resolution=50)
    render(ax)
    assert ax.get_legend().get_window_extent().x0 >= ax.get_window_extent().x1
    # The plot's own figure widens for it, by the legend's width: the axes keep theirs.
    plain = analysis.sheet(sheet_14, resolution=50, legend=False)
    render(plain)
    legend = ax.get_legend().get_window_extent().width / ax.figure.dpi
    widened = ax.figure.get_figwidth() - plain.figure.get_figwidth()
    assert legend < widened < 1.5 * legend
    assert ax.get_window_extent().width == pytest.approx(plain.get_window_extent().width, rel=0.05)
    bare = analysis.sheet(sheet_14, ax=plt.figure().add_subplot(), resolution=50)
    render(bare)
    assert bare.get_window_extent().contains(*bare.get_legend().get_window_extent().p0)


def test_sheet_bad_arguments(sheet_14):
    with pytest.raises(slipfast.InvalidParameterError, match="kind"):
        analysis.sheet(sheet_14, kind="contour")
    with pytest.raises(slipfast.InvalidParameterError, match="resolution"):
        analysis.sheet(sheet_14, resolution=0)
    with pytest.raises(TypeError, match="Sheet"):
        analysis.sheet(sheet_14.slices[0])


# --- all -----------------------------------------------------------------------------------


def test_every_function_draws_on_the_axes_given_and_returns_it(
    diagram_8a, exponents_12, grid_13, sheet_14
):
    fig, axes = plt.subplots(2, 3)
    result, v, d0 = grid_13
    od = fig8a().orbit_diagram(np.linspace(8.5, 9.5, 5), keep=4, transient=50, progress=False)
    calls = [
        lambda ax: analysis.bifurcation_diagram(diagram_8a, ax=ax),
        lambda ax: analysis.lyapunov(*exponents_12, ax=ax, inset=(1.70, 1.71)),
        lambda ax: analysis.orbit_diagram(od, ax=ax),
        lambda ax: analysis.basins(result, v, d0, ax=ax),
        lambda ax: analysis.sheet(sheet_14, ax=ax),
    ]
    for call, ax in zip(calls, axes.flat, strict=False):
        assert call(ax) is ax
        assert ax.has_data()
    assert not axes.flat[5].has_data()
    # One figure: nothing opened another (the basin map's colourbar is an axes of this one).
    assert plt.get_fignums() == [fig.number]
    render(axes.flat[0])


def test_new_figures_when_no_axes_is_given(diagram_8a):
    before = set(plt.get_fignums())
    ax = analysis.bifurcation_diagram(diagram_8a)
    assert set(plt.get_fignums()) - before == {ax.figure.number}


def test_the_docstring_examples():
    result = doctest.testmod(analysis, optionflags=doctest.ELLIPSIS)
    assert result.attempted >= 10 and result.failed == 0


def test_axis_labels_name_the_parameter(diagram_8a):
    ax = analysis.bifurcation_diagram(diagram_8a)
    assert ax.get_xlabel() == "v̄ (m/s)" and ax.get_ylabel() == "δ̄ (rad)"
    in_k = fig8a().bifurcation_diagram((20.0, 120.0), parameter="k", v=9.0, progress=False)
    assert analysis.bifurcation_diagram(in_k).get_xlabel() == "k (N/m)"
