"""Every figure is readable: no text cut at its edge, and a key wherever it draws several things.

Each public function of ``slipfast.plot`` is drawn on a new figure of its own (as a user's
``plot.basins(result).figure.savefig(...)`` draws it) from small inputs, and every figure of
``slipfast reproduce --quick`` is caught as it is saved. Each is then drawn and checked:

- every text drawn (titles, axis labels, tick labels, legends' texts and frames, annotations,
  colour bars' labels) lies inside the figure, to a pixel;
- no legend of a 2-D axes covers any of its lines;
- every axes that draws things of two or more meanings has a key. An artist's meaning is its
  gid, else its legend label, else the artist alone (the phases of one path share a gid, so
  they are one meaning); empty and invisible artists have none. An axes passes with its own
  legend, or with a figure legend that names every label its artists carry. An inset passes
  when its parent passes and it draws nothing its parent does not. The one exemption is the
  λ = 0 line of the Lyapunov plots (gid ``"zero"``), which its axis' labelled 0 tick names.
"""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import math
import warnings
from collections.abc import Callable
from dataclasses import replace

import matplotlib.pyplot as plt
import numpy as np
import pytest
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.text import Text
from mpl_toolkits.mplot3d import proj3d

import slipfast
from slipfast import plot
from slipfast.reproduce import FIGURES, reproduce

# The reference line that its tick names, and why it needs no key.
EXEMPT_GIDS = {"zero": "plot.lyapunov's λ = 0 line lies on the labelled 0 tick of its axis"}
TOLERANCE = 1.0  # pixels


@pytest.fixture(autouse=True)
def _strict_and_closed():
    """Warnings are errors (a layout that cannot fit warns); every figure is closed after."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        yield
    plt.close("all")


# ---------------------------------------------------------------------------- the checks


def drawn_texts(fig: Figure, monkeypatch: pytest.MonkeyPatch) -> list[Text]:
    """Draw ``fig`` and return the texts that were drawn (the visible, non-empty ones).

    Recorded as they draw, so that the tick labels that matplotlib keeps but does not draw (off
    the view, unused) are not taken for clipped ones.
    """
    seen: list[Text] = []
    original = Text.draw

    def record(self: Text, renderer) -> None:
        if self.get_visible() and self.get_text().strip():
            seen.append(self)
        original(self, renderer)

    with monkeypatch.context() as m:
        m.setattr(Text, "draw", record)
        fig.canvas.draw()
    return seen


def outside(fig: Figure, monkeypatch: pytest.MonkeyPatch) -> list[str]:
    """The texts and legends that reach beyond the figure's edge, described."""
    texts = drawn_texts(fig, monkeypatch)
    renderer = fig.canvas.get_renderer()
    frame = fig.bbox
    legends = [ax.get_legend() for ax in every_axes(fig)] + list(fig.legends)
    found = []
    for artist in [*texts, *(legend for legend in legends if legend is not None)]:
        box = artist.get_window_extent(renderer)
        if (
            box.x0 < frame.x0 - TOLERANCE
            or box.y0 < frame.y0 - TOLERANCE
            or box.x1 > frame.x1 + TOLERANCE
            or box.y1 > frame.y1 + TOLERANCE
        ):
            name = artist.get_text() if isinstance(artist, Text) else "a legend"
            found.append(f"{name!r} at {box.bounds} beyond {frame.bounds}")
    return found


def every_axes(fig: Figure) -> list[Axes]:
    """The figure's axes and their insets."""
    out: list[Axes] = []
    todo = list(fig.axes)
    while todo:
        ax = todo.pop(0)
        out.append(ax)
        todo += ax.child_axes
    return out


def empty(artist) -> bool:
    if isinstance(artist, Line2D):
        return len(artist.get_xdata()) == 0
    paths = getattr(artist, "get_paths", None)
    return paths is not None and len(paths()) == 0


def real(label) -> bool:
    return isinstance(label, str) and bool(label) and not label.startswith("_")


def meanings(ax: Axes) -> set:
    """The distinct meanings of what ``ax`` draws (see the module's docstring)."""
    keys = set()
    for artist in [*ax.lines, *ax.collections, *ax.patches]:
        if not artist.get_visible() or empty(artist) or artist.get_gid() in EXEMPT_GIDS:
            continue
        label = artist.get_label()
        keys.add(artist.get_gid() or (label if real(label) else id(artist)))
    return keys


def labels(ax: Axes) -> set[str]:
    return {
        a.get_label()
        for a in [*ax.lines, *ax.collections, *ax.patches]
        if real(a.get_label()) and a.get_visible() and not empty(a)
    }


def keyed(ax: Axes) -> bool:
    """Whether ``ax`` has a key for what it draws (see the module's docstring)."""
    if len(meanings(ax)) < 2:
        return True
    legend = ax.get_legend()
    if legend is not None and legend.get_visible():
        return True
    parent = ax.axes if ax.axes is not ax else None
    if parent is not None and ax in parent.child_axes:
        return meanings(ax) <= meanings(parent) and keyed(parent)
    named = {t.get_text() for legend in ax.figure.legends for t in legend.get_texts()}
    return bool(ax.figure.legends) and labels(ax) <= named


def unkeyed(fig: Figure) -> list[str]:
    return [
        f"{ax.get_title() or ax.get_ylabel()!r}: {sorted(map(str, meanings(ax)))}"
        for ax in every_axes(fig)
        if not keyed(ax)
    ]


def line_points(ax: Axes) -> np.ndarray:
    """The points of ``ax``'s lines in pixels.

    Connected lines give 20 points a segment, so that one crossing a box between two vertices
    counts too.
    """
    out = [np.empty((0, 2))]
    for line in ax.get_lines():
        if not line.get_visible():
            continue
        xy = np.column_stack([line.get_xdata(), line.get_ydata()]).astype(float)
        xy = line.get_transform().transform(xy)
        if line.get_linestyle() != "None" and len(xy) > 1:
            t = np.linspace(0.0, 1.0, 20)[:, None, None]
            xy = (xy[:-1] + t * (xy[1:] - xy[:-1])).reshape(-1, 2)
        out.append(xy[np.all(np.isfinite(xy), axis=1)])
    return np.concatenate(out)


def inside(points: np.ndarray, box) -> int:
    x, y = points.T
    return int(np.count_nonzero((x >= box.x0) & (x <= box.x1) & (y >= box.y0) & (y <= box.y1)))


def hiding_legends(fig: Figure) -> list[str]:
    """The 2-D axes whose legend covers some of their lines (a 3-D axes' are projected)."""
    found = []
    for ax in every_axes(fig):
        legend = ax.get_legend()
        if legend is None or ax.name == "3d":
            continue
        count = inside(line_points(ax), legend.get_window_extent())
        if count:
            found.append(f"{ax.get_title() or ax.get_ylabel()!r}: {count} points")
    return found


def check(fig: Figure, monkeypatch: pytest.MonkeyPatch) -> None:
    assert outside(fig, monkeypatch) == []
    assert unkeyed(fig) == []
    assert hiding_legends(fig) == []


# --------------------------------------------------------------------- slipfast.plot, each

FIG3 = slipfast.Hopper(slipfast.LinearSpring(100.0), eta0=1.5, beta=1.25)
FIG4D = slipfast.Hopper(slipfast.LinearSpring(100.0), eta0=1.5, beta=1.0)
FIG5A = FIG4D.replace(d=0.015, inertia=2.25e-2)
FIG8A = slipfast.Hopper(slipfast.LinearSpring(50.0), eta0=1.5, beta=0.8)
FIG12 = slipfast.Hopper(slipfast.AirSpring(0.01839), eta0=0.173, beta=0.961)


@pytest.fixture(scope="module")
def inputs():
    """Small, cheap results of every kind that slipfast.plot draws."""
    delta = float(FIG4D.fixed_points(8.0, stance="gravity").delta[0])
    gait = FIG4D.simulate(8.0, delta, strides=3, stance="gravity")
    v = np.linspace(1.45, 1.75, 16)
    d0 = np.linspace(0.02, FIG12.beta - 0.02, 12)
    return {
        "gait": gait,
        "pitching": FIG5A.simulate(7.93, 0.147, -0.0103, -0.0871, strides=3),
        "diagram": FIG8A.bifurcation_diagram((6.0, 14.0), progress=False),
        "exponents": FIG12.lyapunov(
            np.linspace(1.515, 1.7162, 80), n_max=1000, full=True, progress=False
        ),
        "orbits": FIG8A.orbit_diagram(np.linspace(8.5, 11.0, 12), keep=8, progress=False),
        "basins": FIG12.basins(v[:, None], d0[None, :], n_max=200, progress=False),
        "diagram_13": FIG12.bifurcation_diagram((1.45, 1.75), progress=False),
        "sheet": slipfast.sheet(
            slipfast.LinearSpring,
            1.25,
            (0.3, 20.0),
            [0.05, 0.4, 1.0],
            stance="gravity-free",
            gap_samples=5,
            progress=False,
        ),
    }


def _phase_portraits(inputs) -> Axes:
    h = slipfast.Hopper(slipfast.LinearSpring(65.4), eta0=1.5, beta=math.pi / 4)
    ax = plot.phase_portrait(h.simulate(5.0, 0.2, stance="gravity-free"), label="integrable")
    return plot.phase_portrait(h.simulate(5.0, 0.2), ax=ax, label="full", linestyle="--")


# name → (the slipfast.plot function it draws, how)
PLOTS: dict[str, tuple[str, Callable[[dict], object]]] = {
    "sweep_angle": ("sweep_angle", lambda i: plot.sweep_angle(FIG3, [1.75, 6.0])),
    "stumble_condition": ("stumble_condition", lambda i: plot.stumble_condition(FIG3, 6.0)),
    "return_map": ("return_map", lambda i: plot.return_map(FIG3, 6.0)),
    "return_map, several speeds": (
        "return_map",
        lambda i: plot.return_map(FIG3, [4.5, 5.0, 6.0]),
    ),
    "trajectory": ("trajectory", lambda i: plot.trajectory(i["gait"])),
    "trajectory, stretched": (
        # As the tutorial draws it: the equal aspect undone after.
        "trajectory",
        lambda i: plot.trajectory(i["gait"]).set_aspect("auto"),
    ),
    "trajectory, pitching": ("trajectory", lambda i: plot.trajectory(i["pitching"])),
    "pitch": ("pitch", lambda i: plot.pitch(i["pitching"])),
    "phase_portrait": ("phase_portrait", _phase_portraits),
    "bifurcation_diagram": (
        "bifurcation_diagram",
        lambda i: plot.bifurcation_diagram(i["diagram"]),
    ),
    "bifurcation_diagram, basin": (
        "bifurcation_diagram",
        lambda i: plot.bifurcation_diagram(i["diagram_13"], basin=(i["basins"], None, None)),
    ),
    "lyapunov": ("lyapunov", lambda i: plot.lyapunov(i["exponents"])),
    "lyapunov, inset": ("lyapunov", lambda i: plot.lyapunov(i["exponents"], inset=(1.70, 1.7162))),
    "orbit_diagram": ("orbit_diagram", lambda i: plot.orbit_diagram(i["orbits"])),
    "basins": ("basins", lambda i: plot.basins(i["basins"])),
    "sheet": ("sheet", lambda i: plot.sheet(i["sheet"], resolution=50)),
    "sheet, surface": ("sheet", lambda i: plot.sheet(i["sheet"], kind="surface")),
}


def test_every_public_plot_function_is_drawn_here():
    assert {function for function, _ in PLOTS.values()} == set(plot.__all__)


@pytest.mark.parametrize("name", list(PLOTS))
def test_a_plot_on_its_own_figure_is_readable(name, inputs, monkeypatch):
    plt.close("all")
    PLOTS[name][1](inputs)
    (number,) = plt.get_fignums()
    check(plt.figure(number), monkeypatch)


# ------------------------------------------------------------------ slipfast reproduce, all


@pytest.fixture(scope="module")
def reproduced(tmp_path_factory):
    """Every figure of ``slipfast reproduce --quick``, as it was when saved."""
    saved: dict[str, Figure] = {}
    original = Figure.savefig

    def keep(self: Figure, fname, *args, **kwargs):
        saved[str(fname)] = self
        return original(self, fname, *args, **kwargs)

    out = tmp_path_factory.mktemp("reproduce")
    with pytest.MonkeyPatch.context() as m, warnings.catch_warnings():
        warnings.simplefilter("error")
        m.setattr(Figure, "savefig", keep)
        reproduce(out, quick=True, progress=False)
    figures = {key: saved[str(out / f"figure-{key}.png")] for key in FIGURES}
    for fig in figures.values():
        # Closing a pyplot figure takes its canvas: an Agg one draws it again.
        FigureCanvasAgg(fig)
    return figures


@pytest.mark.parametrize("key", list(FIGURES))
def test_every_reproduced_figure_is_readable(key, reproduced, monkeypatch):
    check(reproduced[key], monkeypatch)


def test_figures_14_and_15_have_panel_titles_on_their_axes_and_a_colour_key(reproduced):
    for key in ("14", "15"):
        fig = reproduced[key]
        fig.canvas.draw()
        titles = [ax.get_title() for ax in fig.axes]
        assert titles == ["(a) β = 1.25", "(b) β = 1.0"]
        # Nothing floats on the figure but its title.
        assert [t.get_text() for t in fig.texts] == [f"Figure {key}: {FIGURES[key][0]}"]
        (legend,) = fig.legends
        names = [t.get_text() for t in legend.get_texts()]
        assert {"surface: stable", "surface: unstable"} <= set(names)
        for ax in fig.axes:
            # The title sits on the cube it names: less than two lines above its top.
            x, y, z = np.meshgrid(ax.get_xlim3d(), ax.get_ylim3d(), ax.get_zlim3d())
            px, py, _ = proj3d.proj_transform(x.ravel(), y.ravel(), z.ravel(), ax.get_proj())
            top = float(np.max(ax.transData.transform(np.column_stack([px, py]))[:, 1]))
            title = ax.title.get_window_extent(fig.canvas.get_renderer())
            assert 0.0 <= title.y0 - top < 2.0 * title.height


def test_figure_12s_panels_are_a_and_b(reproduced):
    left, right = reproduced["12"].axes
    assert left.get_title().startswith("(a) ") and right.get_title().startswith("(b) ")


def test_figures_5_6_and_10_name_the_paths_styles_and_maps(reproduced):
    for key in ("5", "6", "10"):
        (legend,) = reproduced[key].legends
        entries = {
            t.get_text(): h for t, h in zip(legend.get_texts(), legend.legend_handles, strict=True)
        }
        assert entries["stance"].get_linestyle() == "-."
        assert entries["flight"].get_linestyle() == "-"
        assert entries["touchdown height"].get_linestyle() == ":"
        assert "centre of mass" in entries
    (fig5,) = reproduced["5"].legends
    assert "hip" in {t.get_text() for t in fig5.get_texts()}
    for key in ("6", "10"):
        (legend,) = reproduced[key].legends
        names = {t.get_text() for t in legend.get_texts()}
        assert {
            "P, the return map",
            r"stance map $\delta_n^{LO}$",
            r"$\delta_{n+1} = \delta_n$",
            "stable fixed point",
            "unstable fixed point",
            "gap (stumble)",
        } <= names


# ---------------------------------------------------------------------- the Lyapunov inset


def hidden(ax: Axes, inset: Axes) -> int:
    """How many points of the main axes' lines the inset (with its tick labels) covers."""
    return inside(line_points(ax), inset.get_tightbbox())


@pytest.mark.parametrize("flip", [False, True], ids=["figure 12", "mirrored"])
def test_the_lyapunov_inset_hides_none_of_the_curves(flip, inputs):
    exponents = inputs["exponents"]
    if flip:
        # The same curve upside down: its empty corners are elsewhere.
        exponents = replace(exponents, exponent=-np.asarray(exponents.exponent))
    ax = plot.lyapunov(exponents, inset=(1.70, 1.7162))
    ax.figure.canvas.draw()
    (inset,) = ax.child_axes
    assert hidden(ax, inset) == 0
    legend = ax.get_legend().get_window_extent()
    assert not legend.overlaps(inset.get_tightbbox())


def test_the_lyapunov_inset_moves_with_the_data(inputs):
    exponents = inputs["exponents"]
    heights = []
    for sign in (1.0, -1.0):
        flipped = replace(exponents, exponent=sign * np.asarray(exponents.exponent))
        ax = plot.lyapunov(flipped, inset=(1.70, 1.7162))
        ax.figure.canvas.draw()
        frame, inset = ax.get_position(), ax.child_axes[0].get_position()
        heights.append((inset.y0 - frame.y0) / frame.height)
    # Figure 12's curve leaves the lower middle empty; upside down, the upper middle.
    assert heights[0] < 0.3 < heights[1]


def test_lyapunov_inset_bounds_place_it_as_given(inputs):
    ax = plot.lyapunov(inputs["exponents"], inset=(1.70, 1.7162), inset_bounds=(0.5, 0.1, 0.3, 0.3))
    ax.figure.canvas.draw()
    frame, inset = ax.get_position(), ax.child_axes[0].get_position()
    assert inset.x0 == pytest.approx(frame.x0 + 0.5 * frame.width)
    assert inset.width == pytest.approx(0.3 * frame.width)
    for bad in [(0.1, 0.1, 0.0, 0.3), (math.nan, 0.1, 0.3, 0.3), (0.1, 0.1, 0.3)]:
        with pytest.raises(slipfast.InvalidParameterError, match="inset_bounds"):
            plot.lyapunov(inputs["exponents"], inset=(1.70, 1.7162), inset_bounds=bad)
