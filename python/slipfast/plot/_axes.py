"""The axes a plot draws on, and where on them a box hides the least data."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any, Literal, get_args

import numpy as np
import numpy.typing as npt
from matplotlib.axes import Axes
from matplotlib.collections import PathCollection, QuadMesh
from matplotlib.figure import Figure
from matplotlib.legend import Legend
from matplotlib.path import Path

Box = tuple[float, float, float, float]
"""``(x0, y0, width, height)`` in axes fractions."""

# Lines are sampled this finely (in axes fractions) when counting what a box would hide, so
# that a straight segment crossing a box counts as much as a curve with many vertices.
_SAMPLE_STEP = 0.005


def figure(**kw: Any) -> Figure:
    """A new pyplot figure (so that ``plt.show()`` shows it) with constrained layout.

    The layout makes room for every label, tick label, colour bar and legend outside the axes,
    so that a plain ``savefig`` clips none of them. ``kw`` goes to
    :func:`matplotlib.pyplot.figure` (``figsize=...``).
    """
    import matplotlib.pyplot as plt

    return plt.figure(**{"layout": "constrained", **kw})


def axes(ax: Axes | None, **kw: Any) -> Axes:
    """``ax``, or the axes of a :func:`figure` (``kw`` goes to it)."""
    if ax is not None:
        return ax
    return figure(**kw).add_subplot()


def data_points(ax: Axes) -> npt.NDArray[np.float64]:
    """What ``ax`` shows, as points in axes fractions, shape (n, 2): what a box would hide.

    Connected lines (and the paths of line-like collections, such as contours) are sampled
    every ``_SAMPLE_STEP`` along each segment, so that the count of points inside a box
    measures how much of them it covers; markers count their markers, scatter collections
    their offsets. Patches and colour meshes fill their areas with a grid of that spacing.
    Points off the axes are kept (no candidate box holds them).
    """
    # The limits first: autoscaling is lazy, and the transforms read the current view.
    ax.get_xlim(), ax.get_ylim()
    to_axes = ax.transAxes.inverted()
    out = [np.empty((0, 2))]
    for line in ax.get_lines():
        if not line.get_visible():
            continue
        xy = np.column_stack(
            [
                np.asarray(line.get_xdata(), dtype=np.float64),
                np.asarray(line.get_ydata(), dtype=np.float64),
            ]
        )
        if xy.size == 0:
            continue
        xy = to_axes.transform(line.get_transform().transform(xy))
        out.append(_finite(xy))
        if line.get_linestyle() not in ("None", "none", "", " "):
            out.append(_sampled(xy))
    for patch in ax.patches:
        if patch.get_visible():
            shape = (patch.get_transform() + to_axes).transform_path(patch.get_path())
            out.append(_filled(shape))
    for collection in ax.collections:
        if not collection.get_visible():
            continue
        if isinstance(collection, QuadMesh):
            corners = np.asarray(collection.get_coordinates(), dtype=np.float64).reshape(-1, 2)
            xy = (collection.get_transform() + to_axes).transform(corners)
            lo, hi = np.nanmin(xy, axis=0), np.nanmax(xy, axis=0)
            out.append(_grid_in(lo, hi))
            continue
        offsets = np.asarray(collection.get_offsets(), dtype=np.float64).reshape(-1, 2)
        if isinstance(collection, PathCollection) and offsets.size:
            xy = to_axes.transform(collection.get_offset_transform().transform(offsets))
            out.append(_finite(xy))
            continue
        to = collection.get_transform() + to_axes
        for path in collection.get_paths():
            for piece in path.to_polygons(closed_only=False):
                out.append(_sampled(to.transform(piece)))
    return np.concatenate(out)


def _finite(xy: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    return xy[np.all(np.isfinite(xy), axis=1)]


def _sampled(xy: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    """Points every ``_SAMPLE_STEP`` along the segments between consecutive finite points."""
    a, b = xy[:-1], xy[1:]
    ok = np.all(np.isfinite(a), axis=1) & np.all(np.isfinite(b), axis=1)
    a, b = a[ok], b[ok]
    if a.size == 0:
        return np.empty((0, 2))
    lengths = np.hypot(*(b - a).T)
    # A segment running far off the axes is sampled as if it were 4 long, more sparsely: its
    # points off the axes would count for nothing.
    steps = np.ceil(np.minimum(lengths, 4.0) / _SAMPLE_STEP).astype(np.int64)
    steps = np.maximum(steps, 1)
    t = np.concatenate([np.arange(n) / n for n in steps])
    start = np.repeat(a, steps, axis=0)
    return np.asarray(start + t[:, None] * (np.repeat(b, steps, axis=0) - start), np.float64)


def _grid_in(lo: npt.NDArray[np.float64], hi: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    """A grid of ``_SAMPLE_STEP`` spacing over the box lo..hi, clipped to the axes."""
    lo, hi = np.clip(lo, 0.0, 1.0), np.clip(hi, 0.0, 1.0)
    if not np.all(hi > lo):
        return np.empty((0, 2))
    gx = np.arange(lo[0], hi[0] + 0.5 * _SAMPLE_STEP, _SAMPLE_STEP)
    gy = np.arange(lo[1], hi[1] + 0.5 * _SAMPLE_STEP, _SAMPLE_STEP)
    return np.column_stack([c.ravel() for c in np.meshgrid(gx, gy)])


def _filled(shape: Path) -> npt.NDArray[np.float64]:
    """A grid of points inside a closed shape (in axes fractions), and its outline."""
    vertices = _finite(np.asarray(shape.vertices, dtype=np.float64))
    if vertices.size == 0:
        return np.empty((0, 2))
    grid = _grid_in(vertices.min(axis=0), vertices.max(axis=0))
    inside = grid[shape.contains_points(grid)] if grid.size else grid
    outline = [_sampled(np.asarray(p, dtype=np.float64)) for p in shape.to_polygons()]
    return np.concatenate([inside, *outline])


def covered(points: npt.NDArray[np.float64], box: Box) -> int:
    """How many of ``points`` (axes fractions) lie inside ``box``."""
    x0, y0, w, h = box
    inside = (
        (points[:, 0] >= x0)
        & (points[:, 0] <= x0 + w)
        & (points[:, 1] >= y0)
        & (points[:, 1] <= y0 + h)
    )
    return int(np.count_nonzero(inside))


def overlap(a: Box, b: Box) -> bool:
    """Whether two boxes intersect."""
    return a[0] < b[0] + b[2] and b[0] < a[0] + a[2] and a[1] < b[1] + b[3] and b[1] < a[1] + a[3]


def emptiest(
    points: npt.NDArray[np.float64], candidates: Sequence[Box], *, keep_clear: Sequence[Box] = ()
) -> int:
    """The index of the candidate box that covers the fewest points (the first on a tie).

    Candidates that overlap a box of ``keep_clear`` come last, whatever they cover.
    """
    scores = [
        (any(overlap(c, k) for k in keep_clear), covered(points, c), i)
        for i, c in enumerate(candidates)
    ]
    return min(scores)[2]


def place_legend(
    ax: Axes, legend: Legend, *, keep_clear: Sequence[Box] = (), grow: bool = False
) -> bool:
    """Put ``legend`` where it hides none of what ``ax`` shows, else outside on the right.

    Of the corners, the edge middles and the centre (in that order of preference), the legend
    takes the first place whose box covers none of :func:`data_points` and overlaps no box of
    ``keep_clear`` (an inset, which the points do not see). When every place hides something
    and the figure has a layout engine (which makes room for it), the legend goes outside the
    axes, to the right, and with ``grow`` (for a figure the plot made itself) the figure widens
    by the legend's width, so that the axes keep theirs; without a layout engine the legend
    takes the place that hides the least. The places are measured for the current limits and
    sizes. Returns whether the legend went outside.
    """
    size = legend.get_window_extent()
    frame = ax.bbox
    if not (frame.width > 0 and frame.height > 0):
        return False
    # A tenth to spare: the layout may still shrink the axes.
    w, h = 1.1 * size.width / frame.width, 1.1 * size.height / frame.height
    pad = legend.borderaxespad * legend.prop.get_size_in_points() * ax.figure.dpi / 72.0
    px, py = pad / frame.width, pad / frame.height
    xs = {"left": px, "center": 0.5 - 0.5 * w, "right": 1.0 - px - w}
    ys = {"lower": py, "center": 0.5 - 0.5 * h, "upper": 1.0 - py - h}
    places = [(loc, (xs[loc.split()[-1]], ys[loc.split()[0]], w, h)) for loc in _LEGEND_PLACES]
    points = data_points(ax)
    scores = [
        (any(overlap(box, k) for k in keep_clear), covered(points, box), i)
        for i, (_, box) in enumerate(places)
    ]
    clear, count, best = min(scores)
    if not clear and count == 0:
        legend.set_loc(places[best][0])
        return False
    figure = ax.get_figure()
    if figure is not None and figure.get_layout_engine() is not None:
        beside(ax, legend)
        if grow:
            root = ax.figure.figure
            root.set_figwidth(root.get_figwidth() + (size.width + 2 * pad) / root.dpi)
        return True
    legend.set_loc(places[best][0])
    return False


Place = Literal[
    "upper right",
    "upper left",
    "lower left",
    "lower right",
    "upper center",
    "lower center",
    "center left",
    "center right",
    "center",
]


def beside(ax: Axes, legend: Legend) -> None:
    """Put ``legend`` outside ``ax``, to the right of its top."""
    legend.set_loc("upper left")
    legend.set_bbox_to_anchor((1.0, 1.0), transform=ax.transAxes)


# Where a legend may go inside the axes, in order of preference (the order of ``Place``).
_LEGEND_PLACES: tuple[Place, ...] = get_args(Place)


__all__ = [
    "Box",
    "axes",
    "beside",
    "covered",
    "data_points",
    "emptiest",
    "figure",
    "overlap",
    "place_legend",
]
