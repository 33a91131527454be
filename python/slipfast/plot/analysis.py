"""Pictures of the sweeps: bifurcation diagrams, Lyapunov exponents, orbit diagrams, basins, sheets.

Each function draws one result type of the analyses of sections 3 and 4: a
:class:`slipfast.BifurcationDiagram` (Figures 8 and 13), a :class:`slipfast.LyapunovResult`
(Figure 12), a :class:`slipfast.OrbitDiagram` (the attractors behind Figures 7, 9 and 13), a
:class:`slipfast.Basins` grid (Figure 13) and a :class:`slipfast.Sheet` (Figures 14 and 15).
The conventions are the paper's: stable branches solid and unstable dashed, the gap, where the
map is not defined, cross-hatched, period doublings as triangles, the gap's boundaries thick
and black. The artists carry gids, so that they can be found and restyled.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any, Literal

import numpy as np
import numpy.typing as npt
from matplotlib.axes import Axes
from matplotlib.colors import BoundaryNorm, ListedColormap, to_rgba
from matplotlib.patches import Patch, PathPatch
from matplotlib.path import Path

from slipfast._validate import float_array, positive_int, value_range
from slipfast.bifurcation import BifurcationDiagram, Branch, OrbitDiagram
from slipfast.exceptions import InvalidParameterError
from slipfast.plot import _axes
from slipfast.plot._labels import axis_label, units_of
from slipfast.results import Basins, LyapunovResult
from slipfast.sheets import Sheet
from slipfast.status import Status

Array = npt.NDArray[np.float64]

STABLE_STYLE = "-"
"""Line style of stable branches (|λ| < 1)."""
UNSTABLE_STYLE = "--"
"""Line style of unstable branches."""
GAP_HATCH = "///"
"""Hatch of the gap, the region where the map is not defined (a stumble, (2.26) failing)."""
SADDLE_NODE_MARKER = "o"
"""Marker of saddle-node bifurcations."""
PERIOD_DOUBLING_MARKER = "^"
"""Marker of period doublings (the triangles of Figures 14 and 15)."""


# Fixed colours for the ways an orbit leaves the map's domain, so that a class keeps its
# colour from one picture to the next.
_FAILURE_COLORS = {
    Status.STUMBLE: "0.82",
    Status.REVERSAL: "#e3c08d",
    Status.FALL: "#c0504d",
    Status.TOUCHDOWN_OUT_OF_RANGE: "0.6",
    Status.NO_LIFTOFF_ENERGY: "#b9a3d6",
    Status.NAN_INPUT: "0.4",
    Status.NUMERICAL_FAILURE: "0.3",
    Status.NO_LIFTOFF: "#8c6d46",
}
_UNDECIDED_COLOR = "black"

# The automatic inset: its size and margin in axes fractions, and how far above the bottom
# its tick labels stay, so that the undefined speeds' ticks there remain visible.
_INSET_SIZE = (0.42, 0.4)
_INSET_MARGIN = 0.02
_RUG_CLEARANCE = 0.05

# The lofted surface's colours by the stability of the gaits it joins, as ``_loft`` gives them,
# and its opacity.
_SURFACE_KEYS = (("C0", "stable"), ("C3", "unstable"))
_SURFACE_ALPHA = 0.35

_SHEET_CLASSES = ("no period-1 gait", "unstable gaits only", "a stable gait")
_SHEET_COLORS = ("white", "#f6cfc9", "#bcd8ec")
_BIFURCATION_MARKERS = (
    ("saddle-node", SADDLE_NODE_MARKER, "C3", "saddle node"),
    ("period-doubling", PERIOD_DOUBLING_MARKER, "C0", "period doubling"),
)
_BOUNDARY_NAMES = {
    "saddle-node": "saddle node",
    "period-doubling": "period doubling",
    "gap-onset": "gap opens",
    "gap-closing": "gap closes",
}


def bifurcation_diagram(
    diagram: BifurcationDiagram,
    *,
    ax: Axes | None = None,
    basin: tuple[Basins, npt.ArrayLike | None, npt.ArrayLike | None] | None = None,
    color: Any = "black",
    legend: bool = True,
) -> Axes:
    """Draw the period-1 gaits δ̄ against the parameter: Figure 8 (and the branches of 13).

    Each branch is drawn solid where it is stable (|λ| < 1) and dashed where it is not,
    switching at the located bifurcation. Saddle nodes are marked by circles and period
    doublings by triangles. The gap, the touchdown angles whose stance ends in a stumble, is
    cross-hatched: between consecutive parameter samples of the diagram each of its intervals
    is joined to the intervals of the next sample that it overlaps, and at a located onset
    (closing) the region narrows to a point there, at the middle of the nearest interval.
    Optionally the boundary of a basin of attraction is drawn as Figure 13 does.

    Parameters
    ----------
    diagram : BifurcationDiagram
        A diagram of :meth:`slipfast.Hopper.bifurcation_diagram`.
    ax : Axes, optional
        The axes to draw on; a new figure's by default.
    basin : tuple, optional
        ``(basins, v, delta0)``: a :class:`slipfast.Basins` grid of starts of the same hopper
        and its speeds and starting angles (``None`` for those the result records, as in
        :func:`basins`). Its boundary is drawn as a contour: the edge of the starts that stay
        in the map's domain (settled on a periodic orbit or still running after the stride
        bound), Figure 13's lower line and, near the unstable branch, its upper one.
    color : color, default "black"
        The branches' colour.
    legend : bool, default True
        Draw a legend of the artists drawn.

    Returns
    -------
    Axes
        The axes drawn on. The branches carry the gids ``"stable-branch"`` and
        ``"unstable-branch"``, the gap ``"gap"``, the markers ``"saddle-node"`` and
        ``"period-doubling"``, the basin's contour ``"basin-boundary"``.

    Raises
    ------
    TypeError
        When ``diagram`` is not a BifurcationDiagram or ``basin`` not a (Basins, v, delta0)
        triple.
    InvalidParameterError
        When the basin's coordinates do not fit its grid (see :func:`basins`).

    Examples
    --------
    Figure 8(a): k = 50, m = 1, η0 = 1.5, β = 0.8, the gravity-free map.

    >>> import slipfast
    >>> from slipfast.plot.analysis import bifurcation_diagram
    >>> hopper = slipfast.Hopper(slipfast.LinearSpring(50.0), eta0=1.5, beta=0.8)
    >>> d = hopper.bifurcation_diagram((6.0, 14.0), progress=False)
    >>> ax = bifurcation_diagram(d)
    >>> [t.get_text() for t in ax.get_legend().get_texts()]
    ['stable', 'unstable', 'gap (map undefined)', 'saddle node', 'period doubling']

    """
    if not isinstance(diagram, BifurcationDiagram):
        raise TypeError(f"diagram must be a BifurcationDiagram; got {type(diagram).__name__}")
    grid = None
    if basin is not None:
        if not (isinstance(basin, tuple) and len(basin) == 3 and isinstance(basin[0], Basins)):
            raise TypeError("basin must be a triple (Basins, v, delta0)")
        grid = _grid(basin[0], basin[1], basin[2], name="basin")
    grow = ax is None
    ax = _axes.axes(ax)
    runs = [run for branch in diagram.branches for run in _runs(branch)]
    # Stable runs first, so that the legend lists "stable" first whichever way branches run.
    runs.sort(key=lambda run: not run[2])
    labelled: set[bool] = set()
    for x, y, stable in runs:
        ax.plot(
            x,
            y,
            linestyle=STABLE_STYLE if stable else UNSTABLE_STYLE,
            color=color,
            linewidth=1.5,
            # One legend entry per style, also when a later call rebuilds the legend.
            label=("stable" if stable else "unstable") if stable not in labelled else "_nolegend_",
            gid="stable-branch" if stable else "unstable-branch",
        )
        labelled.add(stable)
    path = _gap_path(diagram)
    if path is not None:
        patch = PathPatch(
            path,
            facecolor="none",
            edgecolor="0.45",
            hatch=GAP_HATCH,
            # The polygons of the gap share edges; no outline, so that only the hatch shows.
            linewidth=0.0,
            label="gap (map undefined)",
            gid="gap",
            zorder=1,
        )
        ax.add_patch(patch)
    for kind, marker, face, name in _BIFURCATION_MARKERS:
        points = [b for b in diagram.bifurcations if b.kind == kind]
        if points:
            ax.plot(
                [b.p for b in points],
                [b.delta for b in points],
                linestyle="none",
                marker=marker,
                markersize=7,
                markerfacecolor=face,
                markeredgecolor="black",
                label=name,
                gid=kind,
                zorder=3,
            )
    if grid is not None:
        _basin_boundary(ax, *grid)
    ax.set_xlabel(axis_label(diagram.parameter, units_of(diagram)))
    ax.set_ylabel("δ̄ (rad)")
    if legend:
        _legend(ax, grow=grow)
    return ax


def lyapunov(
    result: LyapunovResult,
    v: npt.ArrayLike | None = None,
    *,
    ax: Axes | None = None,
    inset: tuple[float, float] | None = None,
    inset_bounds: Sequence[float] | None = None,
) -> Axes:
    """Draw the Lyapunov exponents λ against the speed v̄, with a zero line: Figure 12.

    Where an orbit left the map's domain (a stumble into the gap, ...) the exponent is
    undefined: the curve breaks and a tick at the bottom of the axes marks the speed. With
    ``inset`` a magnified inset axes shows that speed range (Figure 12(b)), its frame
    indicated on the main axes. Unless ``inset_bounds`` places it, the inset goes where it
    hides the least of the curves: of six places along the top and the bottom of the axes,
    the one whose box (with the inset's tick labels) covers the fewest points of the lines
    drawn, sampled evenly along them, and never over the magnified range itself. The legend
    then goes where it hides neither the curves nor the inset, else beside the axes. Both are
    placed for the limits at the time of the call.

    Parameters
    ----------
    result : LyapunovResult
        Exponents of :meth:`slipfast.Hopper.lyapunov`, one-dimensional, or a grid over
        (v̄, δ0) (one curve per starting angle).
    v : array_like, optional
        The speeds the exponents were computed at, broadcastable to their shape; by default
        those the result records.
    ax : Axes, optional
        The axes to draw on; a new figure's by default.
    inset : tuple of float, optional
        ``(v_lo, v_hi)``: the speed range of a magnified inset, vertically scaled to the
        defined exponents in it.
    inset_bounds : sequence of float, optional
        The inset's ``(x0, y0, width, height)`` in axes fractions, finite with width and
        height > 0; by default a box 0.42 wide and 0.4 high where it hides the least data.

    Returns
    -------
    Axes
        The main axes (the inset is in its ``child_axes``, gid ``"inset"``). The curves carry
        the gid ``"exponent"``, the zero line ``"zero"``, the ticks ``"undefined"``.

    Raises
    ------
    InvalidParameterError
        When ``v`` does not fit the exponents, is not recorded, ``inset`` is not an
        increasing pair, or ``inset_bounds`` is not four finite numbers with width and
        height > 0.

    Examples
    --------
    Figure 12: c/m = 0.01839, η0 = 0.173, β = 0.961, with its magnified range.

    >>> import numpy as np, slipfast
    >>> from slipfast.plot.analysis import lyapunov
    >>> hopper = slipfast.Hopper(slipfast.AirSpring(0.01839), eta0=0.173, beta=0.961)
    >>> v = np.linspace(1.515, 1.7162, 60)
    >>> ax = lyapunov(hopper.lyapunov(v, n_max=2000, full=True), inset=(1.70, 1.7162))
    >>> [float(x) for x in ax.child_axes[0].get_xlim()]
    [1.7, 1.7162]

    """
    if not isinstance(result, LyapunovResult):
        raise TypeError(f"result must be a LyapunovResult; got {type(result).__name__}")
    exponent = np.atleast_1d(np.asarray(result.exponent, dtype=np.float64))
    status = np.atleast_1d(np.asarray(result.status))
    speeds = _recorded("v", v, result, exponent.shape)
    window = None if inset is None else value_range("inset", inset)
    bounds = None if inset_bounds is None else _box("inset_bounds", inset_bounds)
    xs, ys, bad = _curves(speeds, exponent, status)
    grow = ax is None
    ax = _axes.axes(ax)
    _exponents(ax, xs, ys, bad, label=True)
    ax.set_xlabel(axis_label("v", units_of(result)))
    ax.set_ylabel("λ")
    keyed = bool(bad.size) or ax.get_legend() is not None
    if window is None:
        if keyed:
            _legend(ax, grow=grow)
        return ax
    seen = [
        y[(x >= window[0]) & (x <= window[1]) & np.isfinite(y)] for x, y in zip(xs, ys, strict=True)
    ]
    inside = np.concatenate(seen) if seen else np.empty(0)
    lo, hi = (min(inside.min(), 0.0), max(inside.max(), 0.0)) if inside.size else (-1.0, 1.0)
    pad = 0.05 * (hi - lo) if hi > lo else 1.0
    ylim = (float(lo - pad), float(hi + pad))

    def zoom(box: _axes.Box) -> Axes:
        child = ax.inset_axes(box)
        child.set_gid("inset")
        _exponents(child, xs, ys, bad, label=False)
        child.set_xlim(*window)
        child.set_ylim(*ylim)
        child.tick_params(labelsize="small")
        return child

    clear: list[_axes.Box] = []
    if bounds is None:
        # Limits first: autoscaling is lazy, and the transforms read the current view.
        ax.get_xlim(), ax.get_ylim()
        to_axes = ax.transData + ax.transAxes.inverted()
        (x0, y0), (x1, y1) = to_axes.transform([(window[0], ylim[0]), (window[1], ylim[1])])
        magnified = (float(x0), float(y0), float(x1 - x0), float(y1 - y0))
        trial = zoom((0.3, 0.3, *_INSET_SIZE))
        room = _label_room(ax, trial)
        trial.remove()
        boxes = _inset_places(room)
        points = _axes.data_points(ax)
        cover = [_with_room(b, room) for b in boxes]
        best = _axes.emptiest(points, cover, keep_clear=[magnified])
        bounds, clear = boxes[best], [cover[best], magnified]
    child = zoom(bounds)
    ax.indicate_inset_zoom(child, edgecolor="0.3")
    if keyed:
        avoid = clear or [_with_room(bounds, _label_room(ax, child))]
        _legend(ax, keep_clear=avoid, grow=grow)
    return ax


def orbit_diagram(
    diagram: OrbitDiagram,
    *,
    ax: Axes | None = None,
    color: Any = "black",
    markersize: float = 1.0,
) -> Axes:
    """Draw the attractor, its touchdown angles after the transient, against v̄: small dots.

    Period-k attractors show as k points per speed and chaos as a band (the cascade of
    Figures 9, 12 and 13). Speeds whose orbit left the map's domain get a tick at the bottom
    of the axes.

    Parameters
    ----------
    diagram : OrbitDiagram
        A diagram of :meth:`slipfast.Hopper.orbit_diagram`.
    ax : Axes, optional
        The axes to draw on; a new figure's by default.
    color : color, default "black"
        The dots' colour.
    markersize : float, default 1.0
        The dots' size in points.

    Returns
    -------
    Axes
        The axes drawn on; the dots carry the gid ``"attractor"``, the ticks ``"undefined"``.

    Examples
    --------
    The period doubling of Figure 7's hopper (k = 10, η0 = 1.5, β = π/4) near v̄ = 3.87.

    >>> import math, numpy as np, slipfast
    >>> from slipfast.plot.analysis import orbit_diagram
    >>> hopper = slipfast.Hopper(slipfast.LinearSpring(10.0), eta0=1.5, beta=math.pi / 4)
    >>> od = hopper.orbit_diagram(np.linspace(3.7, 4.0, 31), keep=32, progress=False)
    >>> ax = orbit_diagram(od)
    >>> dots = ax.get_lines()[0]
    >>> dots.get_marker(), dots.get_xdata().size == int(np.isfinite(od.points).sum())
    ('.', True)

    """
    if not isinstance(diagram, OrbitDiagram):
        raise TypeError(f"diagram must be an OrbitDiagram; got {type(diagram).__name__}")
    if not markersize > 0:
        raise InvalidParameterError(f"markersize must be positive; got {markersize!r}")
    grow = ax is None
    ax = _axes.axes(ax)
    v, delta = diagram.scatter()
    ax.plot(
        v,
        delta,
        linestyle="none",
        marker=".",
        markersize=markersize,
        markeredgewidth=0.0,
        color=color,
        gid="attractor",
        # Thousands of dots make vector output slow to render; pixels lose nothing here.
        rasterized=v.size > 5000,
    )
    bad = np.asarray(diagram.v)[np.asarray(diagram.status) != Status.OK]
    if bad.size:
        _rug(ax, bad)
    if bad.size or ax.get_legend() is not None:
        # Rebuilt from the axes' labelled artists: a legend drawn before keeps its entries.
        _legend(ax, grow=grow)
    ax.set_xlabel(axis_label("v", units_of(diagram)))
    ax.set_ylabel("δ (rad)")
    return ax


def basins(
    basins: Basins,
    v: npt.ArrayLike | None = None,
    delta0: npt.ArrayLike | None = None,
    *,
    ax: Axes | None = None,
) -> Axes:
    """Draw the fate of each start (v̄, δ0) as a map of classes: Figure 13's basins.

    The classes are the outcomes present in the grid: ``"period k"`` for every period k that
    starts settled on, ``"undecided"`` for starts still in the map's domain after the stride
    bound (chaos, or slow convergence), and one class per way of leaving the domain, named
    after its :class:`slipfast.Status` (``"stumble"``, ``"reversal"``, ``"fall"``, ...).
    Speeds run along the horizontal axis and starting angles up, each start a cell; a
    colourbar names the classes.

    Parameters
    ----------
    basins : Basins
        A grid of :meth:`slipfast.Hopper.basins` over ``v[:, None]`` and
        ``delta0[None, :]`` (or the transposed grid).
    v, delta0 : array_like, optional
        The grid's speeds and starting angles: one value per row (column), or arrays
        broadcastable to the grid; by default those the result records. They need not be
        sorted or evenly spaced.
    ax : Axes, optional
        The axes to draw on; a new figure's by default.

    Returns
    -------
    Axes
        The axes drawn on. The map is a QuadMesh with gid ``"basins"`` whose values index
        its colourbar's tick labels, the class names.

    Raises
    ------
    InvalidParameterError
        When the grid is not two-dimensional, ``v`` or ``delta0`` does not fit it, is not
        recorded, or repeats a value.

    Examples
    --------
    Figure 13's hopper (c/m = 0.01839, η0 = 0.173, β = 0.961) on a coarse grid.

    >>> import numpy as np, slipfast
    >>> from slipfast.plot.analysis import basins
    >>> hopper = slipfast.Hopper(slipfast.AirSpring(0.01839), eta0=0.173, beta=0.961)
    >>> v, d0 = np.linspace(1.5, 1.72, 23), np.linspace(0.0, 0.961, 21)
    >>> ax = basins(hopper.basins(v[:, None], d0[None, :], n_max=300), v, d0)
    >>> mesh = ax.collections[0]
    >>> [t.get_text() for t in mesh.colorbar.ax.get_yticklabels()][:2]
    ['period 1', 'period 2']

    """
    if not isinstance(basins, Basins):
        raise TypeError(f"basins must be a Basins result; got {type(basins).__name__}")
    speeds, angles, period, status = _grid(basins, v, delta0, name="basins")
    names, colors, index = _classes(period, status)
    ax = _axes.axes(ax)
    cmap = ListedColormap(colors)
    norm = BoundaryNorm(np.arange(len(names) + 1) - 0.5, len(names))
    mesh = ax.pcolormesh(
        _edges(speeds), _edges(angles), index.T, cmap=cmap, norm=norm, gid="basins"
    )
    figure = ax.get_figure()
    if figure is not None:
        bar = figure.colorbar(mesh, ax=ax)
        bar.set_ticks([float(i) for i in range(len(names))], labels=names)
        bar.minorticks_off()
    ax.set_xlabel(axis_label("v", units_of(basins)))
    ax.set_ylabel("δ0 (rad)")
    return ax


def sheet(
    sheet: Sheet,
    *,
    ax: Axes | None = None,
    kind: Literal["map", "surface"] = "map",
    resolution: int = 400,
    legend: bool = True,
) -> Axes:
    """Draw a sheet of period-1 gaits over (k̃ or c̃, g̃): Figures 14 and 15.

    ``kind="map"`` shows, over the (stiffness group, g̃) plane, where a stable gait exists,
    where only unstable ones do and where there is none, each slice of the sheet a row of
    cells (classified ``resolution`` times across the stiffness range). The saddle-node,
    period-doubling and gap boundaries are drawn over it as lines through the sheet's points
    (:attr:`slipfast.Sheet.saddle_nodes`, ...): the i-th smallest value of a slice is joined
    to the i-th of the next.

    ``kind="surface"`` draws the sheet in (stiffness group, g̃, δ̄) space on a 3-D axes, as the
    upper panels do: each slice's branches (stable solid, unstable dashed), a surface lofted
    between consecutive slices (stable blue, unstable red), the saddle nodes and period
    doublings, and the gap's edges δ in each slice, thick and black. Its legend names the
    surface's two colours too.

    Parameters
    ----------
    sheet : Sheet
        A sheet of :func:`slipfast.sheet`.
    ax : Axes, optional
        The axes to draw on; a new figure's by default (a 3-D one for ``kind="surface"``).
    kind : {"map", "surface"}, default "map"
        The picture.
    resolution : int, default 400
        Stiffness cells of the map.
    legend : bool, default True
        Draw a legend.

    Returns
    -------
    Axes
        The axes drawn on. In the map the classes are a QuadMesh with gid ``"stability"``
        (values index ``("no period-1 gait", "unstable gaits only", "a stable gait")``) and
        the boundaries lines with gids ``"saddle-node"``, ``"period-doubling"``,
        ``"gap-onset"`` and ``"gap-closing"``. In the surface the branches carry the gids
        ``"stable-branch"`` and ``"unstable-branch"``, the surface ``"surface"``, the gap's
        edges ``"gap-edge"``.

    Raises
    ------
    InvalidParameterError
        For an unknown ``kind``, or an ``ax`` of the wrong kind: ``kind="surface"`` needs a
        3-D axes (``projection="3d"``), ``kind="map"`` a 2-D one.

    Examples
    --------
    Figure 14(a)'s β = 1.25 for the linear spring, with the gravity-free stance for speed.

    >>> import slipfast
    >>> from slipfast.plot.analysis import sheet
    >>> s = slipfast.sheet(slipfast.LinearSpring, 1.25, (0.3, 20.0), [0.01, 0.1, 0.5, 1.0],
    ...                    stance="gravity-free", gap_samples=11, progress=False)
    >>> ax = sheet(s)
    >>> [t.get_text() for t in ax.get_legend().get_texts()][3:]
    ['saddle node', 'period doubling', 'gap closes']
    >>> sheet(s, kind="surface").name
    '3d'

    """
    if not isinstance(sheet, Sheet):
        raise TypeError(f"sheet must be a Sheet; got {type(sheet).__name__}")
    if kind not in ("map", "surface"):
        raise InvalidParameterError(f"kind must be 'map' or 'surface'; got {kind!r}")
    cells = positive_int("resolution", resolution)
    if ax is not None and (ax.name == "3d") != (kind == "surface"):
        want = "a 3-D Axes (projection='3d')" if kind == "surface" else "a 2-D Axes"
        raise InvalidParameterError(f"ax must be {want} for kind={kind!r}; got a {ax.name!r} one")
    if not sheet.slices:
        raise InvalidParameterError("sheet must have at least one slice")
    order = np.argsort(sheet.g_tilde, kind="stable")
    g = np.asarray(sheet.g_tilde, dtype=np.float64)[order]
    slices = [sheet.slices[i] for i in order]
    if kind == "surface":
        return _surface(sheet, g, slices, ax, legend)
    grow = ax is None
    ax = _axes.axes(ax)
    lo, hi = slices[0].range
    edges = np.linspace(lo, hi, cells + 1)
    centres = 0.5 * (edges[1:] + edges[:-1])
    classes = np.array([_stability(d.branches, centres) for d in slices])
    ax.pcolormesh(
        edges,
        _edges(g, floor=0.0 if g.size and g[0] >= 0.0 else None),
        classes,
        cmap=ListedColormap(list(_SHEET_COLORS)),
        norm=BoundaryNorm(np.arange(4) - 0.5, 3),
        gid="stability",
    )
    handles: list[Any] = [
        Patch(facecolor=c, edgecolor="0.5", label=n)
        for n, c in zip(_SHEET_CLASSES, _SHEET_COLORS, strict=True)
    ]
    for name, (bg, bs), style in (
        ("saddle-node", sheet.saddle_nodes, {"color": "C3", "marker": SADDLE_NODE_MARKER}),
        (
            "period-doubling",
            sheet.period_doublings,
            {"color": "C0", "marker": PERIOD_DOUBLING_MARKER},
        ),
        ("gap-onset", sheet.gap_onsets, {"color": "black", "linewidth": 3.0, "marker": "s"}),
        ("gap-closing", sheet.gap_closings, {"color": "black", "linewidth": 3.0, "marker": "D"}),
    ):
        if bg.size == 0:
            continue
        x, y = _link(g, bg, bs)
        (line,) = ax.plot(x, y, markersize=4, label=_BOUNDARY_NAMES[name], gid=name, **style)
        handles.append(line)
    ax.set_xlim(lo, hi)
    ax.set_xlabel(axis_label(sheet.stiffness))
    ax.set_ylabel("g̃")
    if legend:
        _axes.place_legend(ax, ax.legend(handles=handles, fontsize="small"), grow=grow)
    return ax


def _legend(ax: Axes, keep_clear: Sequence[_axes.Box] = (), *, grow: bool = False) -> None:
    """A legend of the axes' labelled artists, if there are any (else matplotlib warns).

    It goes where it hides none of the data (and none of the boxes ``keep_clear``, such as an
    inset), or else outside the axes on the right when the figure has a layout engine; with
    ``grow`` (a figure the plot made) the figure widens to make room.
    """
    if ax.get_legend_handles_labels()[0]:
        _axes.place_legend(ax, ax.legend(), keep_clear=keep_clear, grow=grow)


def _box(label: str, bounds: Sequence[float]) -> _axes.Box:
    """``(x0, y0, width, height)``, checked: four finite numbers, width and height > 0."""
    b = float_array(label, bounds).reshape(-1)
    if b.size != 4 or not np.all(np.isfinite(b)) or not (b[2] > 0 and b[3] > 0):
        raise InvalidParameterError(
            f"{label} must be (x0, y0, width, height), finite with width and height > 0; "
            f"got {list(b.tolist())}"
        )
    return float(b[0]), float(b[1]), float(b[2]), float(b[3])


def _label_room(ax: Axes, child: Axes) -> tuple[float, float, float, float]:
    """The room ``child``'s tick labels take on its left, bottom, right and top.

    In fractions of ``ax``, with a tenth to spare for the layout's shrinking of ``ax``.
    """
    tight, frame = child.get_tightbbox(), child.get_window_extent()
    if tight is None:
        return 0.0, 0.0, 0.0, 0.0
    w, h = ax.bbox.width, ax.bbox.height
    return (
        1.1 * max(frame.x0 - tight.x0, 0.0) / w,
        1.1 * max(frame.y0 - tight.y0, 0.0) / h,
        1.1 * max(tight.x1 - frame.x1, 0.0) / w,
        1.1 * max(tight.y1 - frame.y1, 0.0) / h,
    )


def _inset_places(room: tuple[float, float, float, float]) -> list[_axes.Box]:
    """The inset's candidate boxes: left, middle and right, along the bottom, then the top.

    Along the bottom the inset keeps clear of the undefined speeds' ticks.
    """
    w, h = _INSET_SIZE
    left, bottom, right, top = room
    xs = [left + _INSET_MARGIN, 0.5 * (1.0 - w + left - right), 1.0 - w - right - _INSET_MARGIN]
    ys = [bottom + _RUG_CLEARANCE, 1.0 - h - top - _INSET_MARGIN]
    return [(x, y, w, h) for y in ys for x in xs]


def _with_room(box: _axes.Box, room: tuple[float, float, float, float]) -> _axes.Box:
    """``box`` grown by the room of its tick labels."""
    left, bottom, right, top = room
    return box[0] - left, box[1] - bottom, box[2] + left + right, box[3] + bottom + top


def _runs(branch: Branch) -> list[tuple[Array, Array, bool]]:
    """A branch cut into runs of constant stability, consecutive runs sharing their joint.

    The joint is the bifurcation located between the two points where the stability changes,
    so that the line style switches where the multiplier crosses ±1; without one it is the
    segment's midpoint.
    """
    p, delta, stable = branch.p, branch.delta, branch.stable
    if p.size == 0:
        return []
    runs: list[tuple[Array, Array, bool]] = []
    head: tuple[float, float] | None = None
    start = 0
    for i in np.flatnonzero(stable[1:] != stable[:-1]):
        joint = _joint(branch, int(i))
        xs = ([head[0]] if head else []) + p[start : i + 1].tolist() + [joint[0]]
        ys = ([head[1]] if head else []) + delta[start : i + 1].tolist() + [joint[1]]
        runs.append((np.array(xs), np.array(ys), bool(stable[i])))
        head, start = joint, int(i) + 1
    xs = ([head[0]] if head else []) + p[start:].tolist()
    ys = ([head[1]] if head else []) + delta[start:].tolist()
    runs.append((np.array(xs), np.array(ys), bool(stable[-1])))
    return runs


def _joint(branch: Branch, i: int) -> tuple[float, float]:
    """Where the stability changes between points i and i + 1 of a branch."""
    d0, d1 = sorted((float(branch.delta[i]), float(branch.delta[i + 1])))
    # At a fold both neighbours lie on one side of the located point in p: the test is on δ,
    # which passes through the located value between the two points.
    slack = 1e-9 * max(1.0, abs(d1))
    for b in branch.bifurcations:
        if d0 - slack <= b.delta <= d1 + slack:
            return b.p, b.delta
    return (
        0.5 * float(branch.p[i] + branch.p[i + 1]),
        0.5 * float(branch.delta[i] + branch.delta[i + 1]),
    )


def _gap_path(diagram: BifurcationDiagram) -> Path | None:
    """The gap's region in the (parameter, δ) plane as one compound path, or None."""
    p, lower, upper = diagram.gap_p, diagram.gap_lower, diagram.gap_upper
    if p.size == 0:
        return None
    samples = np.unique(p)
    rows = [np.flatnonzero(p == x) for x in samples]
    rows = [r[np.argsort(lower[r])] for r in rows]
    # Samples with a gap may be far apart where it closed in between: join only neighbours of
    # the sampling grid, whose step is the smallest spacing seen.
    step = 1.5 * float(np.min(np.diff(samples))) if samples.size > 1 else np.inf
    polygons: list[list[tuple[float, float]]] = []

    def overlap(a: int, b: int) -> bool:
        return bool(lower[a] <= upper[b] and lower[b] <= upper[a])

    for j, x in enumerate(samples):
        joined_right = j + 1 < samples.size and samples[j + 1] - x <= step
        joined_left = j > 0 and x - samples[j - 1] <= step
        for a in (int(i) for i in rows[j]):
            right = [int(b) for b in rows[j + 1] if overlap(a, int(b))] if joined_right else []
            left = [int(b) for b in rows[j - 1] if overlap(a, int(b))] if joined_left else []
            for b in right:
                nxt = samples[j + 1]
                polygons.append([(x, lower[a]), (nxt, lower[b]), (nxt, upper[b]), (x, upper[a])])
            mid = 0.5 * float(lower[a] + upper[a])
            if not right:
                ends = diagram.gap_closings[
                    (diagram.gap_closings > x) & (diagram.gap_closings < x + step)
                ]
                if ends.size:
                    polygons.append([(x, lower[a]), (float(ends.min()), mid), (x, upper[a])])
            if not left:
                ends = diagram.gap_onsets[
                    (diagram.gap_onsets < x) & (diagram.gap_onsets > x - step)
                ]
                if ends.size:
                    polygons.append([(float(ends.max()), mid), (x, lower[a]), (x, upper[a])])
    if not polygons:
        return None
    vertices: list[tuple[float, float]] = []
    codes: list[np.uint8] = []
    for poly in polygons:
        vertices += [*poly, poly[0]]
        codes += [Path.MOVETO] + [Path.LINETO] * (len(poly) - 1) + [Path.CLOSEPOLY]
    return Path(np.array(vertices, dtype=np.float64), np.array(codes, dtype=np.uint8))


def _grid(
    basins: Basins, v: npt.ArrayLike | None, delta0: npt.ArrayLike | None, *, name: str
) -> tuple[Array, Array, npt.NDArray[np.uint32], npt.NDArray[np.int8]]:
    """A basin grid as sorted coordinates and its period and status with speeds along rows."""
    period, status = np.asarray(basins.period), np.asarray(basins.status)
    if period.ndim != 2:
        raise InvalidParameterError(
            f"{name} must be a two-dimensional grid of starts (hopper.basins(v[:, None], "
            f"delta0[None, :])); got shape {period.shape}"
        )
    shape = period.shape
    speeds = _full("v", _recorded("v", v, basins, shape), shape, axis=0)
    angles = _full("delta0", _recorded("delta0", delta0, basins, shape), shape, axis=1)

    def along(a: Array, axis: int) -> bool:
        """Whether ``a`` is constant across ``axis``: it varies along the other one only."""
        return bool(np.all(a == np.take(a, [0], axis=axis)))

    if along(speeds, 1) and along(angles, 0):
        sv, sd = speeds[:, 0], angles[0, :]
    elif along(speeds, 0) and along(angles, 1):
        # The transposed grid, hopper.basins(v[None, :], delta0[:, None]).
        sv, sd, period, status = speeds[0, :], angles[:, 0], period.T, status.T
    else:
        raise InvalidParameterError(
            f"v and delta0 must each vary along one axis of the {name} grid, v along its rows "
            "and delta0 along its columns (or the transpose)"
        )
    for label, c in (("v", sv), ("delta0", sd)):
        if not np.all(np.isfinite(c)):
            raise InvalidParameterError(f"{label} must be finite")
        if np.unique(c).size != c.size:
            raise InvalidParameterError(f"{label} must not repeat a value along the grid")
    iv, idelta = np.argsort(sv), np.argsort(sd)
    return sv[iv], sd[idelta], period[iv][:, idelta], status[iv][:, idelta]


def _recorded(
    label: str, given: npt.ArrayLike | None, result: Any, shape: tuple[int, ...]
) -> Array:
    """``given`` as floats, or the input ``label`` the result records."""
    if given is not None:
        return float_array(label, given)
    recorded = getattr(result, "inputs", None) or {}
    if label not in recorded:
        raise InvalidParameterError(
            f"{label} is required: the result does not record the {label} it was computed at"
        )
    return np.broadcast_to(np.asarray(recorded[label], dtype=np.float64), shape)


def _full(label: str, a: Array, shape: tuple[int, ...], axis: int) -> Array:
    """``a`` broadcast to the grid's shape; a 1-D ``a`` of the axis' length runs along it."""
    if a.ndim == 1 and a.size == shape[axis]:
        a = a.reshape(-1, 1) if axis == 0 else a.reshape(1, -1)
    try:
        return np.broadcast_to(a, shape)
    except ValueError:
        raise InvalidParameterError(
            f"{label} must have one value per {'row' if axis == 0 else 'column'} of the grid "
            f"({shape[axis]}) or broadcast to its shape {shape}; got shape {a.shape}"
        ) from None


def _basin_boundary(
    ax: Axes,
    speeds: Array,
    angles: Array,
    period: npt.NDArray[np.uint32],
    status: npt.NDArray[np.int8],
) -> None:
    """Draw the edge of the starts that stay in the domain, with a legend key."""
    if speeds.size < 2 or angles.size < 2:
        raise InvalidParameterError(
            f"basin needs a grid of at least 2 × 2 starts for a boundary; got "
            f"{speeds.size} × {angles.size}"
        )
    staying = (status == Status.OK).astype(np.float64)
    if staying.min() == staying.max():
        # Every start stays, or none does: there is no boundary inside the grid.
        return
    ax.contour(
        speeds,
        angles,
        staying.T,
        levels=[0.5],
        colors="C0",
        linewidths=1.5,
        gid="basin-boundary",
    )
    # Legends take no contour sets; an empty line stands for it, so that ax.legend() finds it.
    ax.plot([], [], color="C0", linewidth=1.5, label="basin boundary", gid="basin-boundary-key")


def _curves(
    speeds: Array, exponent: Array, status: npt.NDArray[Any]
) -> tuple[list[Array], list[Array], Array]:
    """The exponents as curves over increasing speed, and the speeds of undefined ones."""
    if exponent.ndim > 2:
        raise InvalidParameterError(
            f"the exponents must be one- or two-dimensional; got shape {exponent.shape}"
        )
    try:
        full = np.broadcast_to(
            speeds.reshape(-1, 1)
            if speeds.ndim == 1 and exponent.ndim == 2 and speeds.size == exponent.shape[0]
            else speeds,
            exponent.shape,
        )
    except ValueError:
        raise InvalidParameterError(
            f"v must broadcast to the exponents' shape {exponent.shape}; got shape {speeds.shape}"
        ) from None
    if exponent.ndim == 1:
        columns = [(full, exponent, status)]
    elif np.all(full == full[:, :1]):
        columns = [(full[:, j], exponent[:, j], status[:, j]) for j in range(exponent.shape[1])]
    elif np.all(full == full[:1, :]):
        columns = [(full[i, :], exponent[i, :], status[i, :]) for i in range(exponent.shape[0])]
    else:
        raise InvalidParameterError("v must vary along one axis of a grid of exponents")
    xs, ys, bad = [], [], []
    for x, y, s in columns:
        order = np.argsort(x, kind="stable")
        xs.append(x[order])
        ys.append(np.where(s[order] == Status.OK, y[order], np.nan))
        bad.append(x[s != Status.OK])
    return xs, ys, np.unique(np.concatenate(bad))


def _exponents(ax: Axes, xs: list[Array], ys: list[Array], bad: Array, *, label: bool) -> None:
    """The exponent curves, the zero line and the undefined speeds' ticks."""
    ax.axhline(0.0, color="0.5", linewidth=0.8, zorder=1, gid="zero")
    for x, y in zip(xs, ys, strict=True):
        ax.plot(x, y, color="C0", linewidth=1.0, gid="exponent")
    if bad.size:
        _rug(ax, bad, label=label)


def _rug(ax: Axes, speeds: Array, *, label: bool = True) -> None:
    """Ticks at the bottom of the axes at speeds whose orbit left the map's domain."""
    ax.plot(
        speeds,
        np.full(speeds.size, 0.015),
        linestyle="none",
        marker="|",
        markersize=6,
        color="C3",
        # Axes coordinates vertically: the ticks stay at the bottom whatever the scale.
        transform=ax.get_xaxis_transform(),
        label="orbit left the domain" if label else "_nolegend_",
        gid="undefined",
    )


def _classes(
    period: npt.NDArray[np.uint32], status: npt.NDArray[np.int8]
) -> tuple[list[str], list[Any], npt.NDArray[np.int64]]:
    """The outcome classes present in a grid: names, colours, and each cell's class index."""
    index = np.full(period.shape, -1, dtype=np.int64)
    names: list[str] = []
    colors: list[Any] = []
    from matplotlib import colormaps

    for k in np.unique(period[period > 0]):
        index[period == k] = len(names)
        names.append(f"period {int(k)}")
        # A fixed shade per period, by its doublings, so that period k looks the same in every
        # picture.
        colors.append(colormaps["viridis"](0.1 + 0.2 * min(float(np.log2(k)), 4.25)))
    undecided = (period == 0) & (status == Status.OK)
    if undecided.any():
        index[undecided] = len(names)
        names.append("undecided")
        colors.append(_UNDECIDED_COLOR)
    for code in np.unique(status[(period == 0) & (status != Status.OK)]):
        where = (period == 0) & (status == code)
        index[where] = len(names)
        try:
            known = Status(int(code))
            names.append(known.name.lower().replace("_", " "))
            colors.append(_FAILURE_COLORS.get(known, "0.5"))
        except ValueError:
            names.append(f"status {int(code)}")
            colors.append("0.5")
    return names, colors, index


def _edges(c: Array, floor: float | None = None) -> Array:
    """Cell edges around increasing centres: midpoints, the ends mirrored."""
    if c.size == 1:
        half = 0.5 * max(abs(float(c[0])), 1.0) * 0.1
        e = np.array([c[0] - half, c[0] + half])
    else:
        mid = 0.5 * (c[1:] + c[:-1])
        e = np.concatenate([[2 * c[0] - mid[0]], mid, [2 * c[-1] - mid[-1]]])
    if floor is not None:
        e[0] = max(e[0], floor)
    return e


def _stability(branches: list[Branch], s: Array) -> npt.NDArray[np.int64]:
    """Per stiffness value: 2 if a stable gait exists, 1 if only unstable ones, 0 if none."""
    out = np.zeros(s.size, dtype=np.int64)
    for b in branches:
        if b.p.size < 2:
            continue
        p0, p1 = b.p[:-1], b.p[1:]
        covered = (s[:, None] >= np.minimum(p0, p1)) & (s[:, None] <= np.maximum(p0, p1))
        # Between two points of unequal stability the nearer one decides: the bifurcation lies
        # between them, within one continuation step.
        nearer = np.abs(s[:, None] - p0) <= np.abs(s[:, None] - p1)
        stable = np.where(nearer, b.stable[:-1], b.stable[1:])
        level = np.where(covered, np.where(stable, 2, 1), 0).max(axis=1)
        out = np.maximum(out, level)
    return out


def _link(slices: Array, g: Array, s: Array) -> tuple[Array, Array]:
    """Boundary points (g̃, stiffness) as polylines (stiffness, g̃), broken by NaN.

    The i-th smallest stiffness of a slice joins the i-th of the next slice; a slice without
    an i-th point breaks the i-th line.
    """
    per = [np.sort(s[g == x]) for x in slices]
    xs: list[float] = []
    ys: list[float] = []
    for rank in range(max((v.size for v in per), default=0)):
        for x, values in zip(slices, per, strict=True):
            if values.size > rank:
                xs.append(float(values[rank]))
                ys.append(float(x))
            else:
                xs.append(np.nan)
                ys.append(np.nan)
        xs.append(np.nan)
        ys.append(np.nan)
    return np.array(xs), np.array(ys)


def _resampled(b: Branch, scale: tuple[float, float], n: int) -> tuple[Array, Array, Array] | None:
    """A branch at ``n`` points evenly spaced in scaled arclength, from its upper end."""
    if b.p.size < 2:
        return None
    p, delta, stable = b.p, b.delta, b.stable.astype(np.float64)
    if delta[-1] > delta[0]:
        # Lofting pairs points by arclength: every branch runs from its upper end.
        p, delta, stable = p[::-1], delta[::-1], stable[::-1]
    t = np.concatenate(
        [[0.0], np.cumsum(np.hypot(np.diff(p) / scale[0], np.diff(delta) / scale[1]))]
    )
    if not t[-1] > 0:
        return None
    u = np.linspace(0.0, 1.0, n)
    return (
        np.interp(u, t / t[-1], p),
        np.interp(u, t / t[-1], delta),
        np.interp(u, t / t[-1], stable),
    )


def _surface(
    sheet: Sheet, g: Array, slices: list[BifurcationDiagram], ax: Axes | None, legend: bool
) -> Axes:
    """The sheet in (stiffness, g̃, δ̄) space on a 3-D axes."""
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection  # type: ignore[import-untyped]

    if ax is None:
        ax = _axes.figure().add_subplot(projection="3d")
    # Axes3D's methods take z; the 2-D Axes type that the stubs give does not know them.
    ax3: Any = ax
    lo, hi = slices[0].range
    scale = (hi - lo, max(sheet.beta, 1e-12))
    handles: dict[str, Any] = {}
    for gt, d in zip(g, slices, strict=True):
        for branch in d.branches:
            for x, y, stable in _runs(branch):
                gid = "stable-branch" if stable else "unstable-branch"
                (line,) = ax3.plot(
                    x, np.full(x.size, gt), y, color="black", linewidth=1.2, gid=gid,
                    linestyle=STABLE_STYLE if stable else UNSTABLE_STYLE,
                    label="stable" if stable else "unstable",
                )  # fmt: skip
                handles.setdefault(gid, line)
        samples = np.unique(d.gap_p)
        for edge in (d.gap_lower, d.gap_upper):
            delta, p = _link(samples, d.gap_p, edge)
            if p.size:
                (line,) = ax3.plot(
                    p, np.full(p.size, gt), delta, color="black", linewidth=2.5,
                    gid="gap-edge", label="gap edge",
                )  # fmt: skip
                handles.setdefault("gap-edge", line)
    faces, colors = _loft(g, slices, scale)
    if faces:
        surface = Poly3DCollection(
            faces, facecolors=colors, edgecolors="none", alpha=_SURFACE_ALPHA
        )
        surface.set_gid("surface")
        ax3.add_collection3d(surface)
        for color, name in _SURFACE_KEYS:
            if color in colors:
                handles[f"surface-{name}"] = Patch(
                    facecolor=to_rgba(color, _SURFACE_ALPHA),
                    edgecolor="none",
                    label=f"surface: {name}",
                )
    for kind, marker, face, name in _BIFURCATION_MARKERS:
        found = [
            (b.p, gt, b.delta)
            for gt, d in zip(g, slices, strict=True)
            for b in d.bifurcations
            if b.kind == kind
        ]
        if found:
            px, py, pz = (np.array(c) for c in zip(*found, strict=True))
            (mark,) = ax3.plot(
                px, py, pz, linestyle="none", marker=marker, markerfacecolor=face,
                markeredgecolor="black", markersize=6, gid=kind, label=name,
            )  # fmt: skip
            handles[kind] = mark
    ax3.set_xlabel(axis_label(sheet.stiffness))
    ax3.set_ylabel("g̃")
    ax3.set_zlabel("δ̄ (rad)")
    if legend and handles:
        order = [
            "stable-branch",
            "unstable-branch",
            "surface-stable",
            "surface-unstable",
            "saddle-node",
            "period-doubling",
            "gap-edge",
        ]
        ax3.legend(handles=[handles[k] for k in order if k in handles], fontsize="small")
    return ax


def _loft(
    g: Array, slices: list[BifurcationDiagram], scale: tuple[float, float], n: int = 60
) -> tuple[list[Array], list[str]]:
    """Quadrilaterals between the branches of consecutive slices, coloured by stability.

    Each branch of the slice with fewer branches is joined to the nearest branch (by
    centroid, in scaled coordinates) of the other, point i to point i in arclength.
    """
    faces: list[Array] = []
    colors: list[str] = []
    sampled = [
        [r for b in d.branches if (r := _resampled(b, scale, n)) is not None] for d in slices
    ]

    def centre(r: tuple[Array, Array, Array]) -> Array:
        return np.array([r[0].mean() / scale[0], r[1].mean() / scale[1]])

    for j in range(len(slices) - 1):
        few, many, g_few, g_many = sampled[j], sampled[j + 1], g[j], g[j + 1]
        if len(few) > len(many):
            few, many, g_few, g_many = many, few, g_many, g_few
        if not few:
            continue
        for a in few:
            b = min(many, key=lambda r: float(np.linalg.norm(centre(r) - centre(a))))
            for i in range(n - 1):
                faces.append(
                    np.array(
                        [
                            (a[0][i], g_few, a[1][i]),
                            (a[0][i + 1], g_few, a[1][i + 1]),
                            (b[0][i + 1], g_many, b[1][i + 1]),
                            (b[0][i], g_many, b[1][i]),
                        ]
                    )
                )
                share = (a[2][i] + a[2][i + 1] + b[2][i] + b[2][i + 1]) / 4
                colors.append(_SURFACE_KEYS[0][0] if share >= 0.5 else _SURFACE_KEYS[1][0])
    return faces, colors


__all__ = ["basins", "bifurcation_diagram", "lyapunov", "orbit_diagram", "sheet"]
