"""Pictures of simulated runs: paths in physical space, pitch against time, stance portraits.

Each function draws a :class:`slipfast.Trajectory` of :meth:`slipfast.Hopper.simulate`. The
conventions are the paper's: stance dash-dotted and flight solid (Figures 4, 6 and 10), the
touchdown height dotted (Figures 6 and 10).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any, Final

import numpy as np
import numpy.typing as npt
from matplotlib.axes import Axes
from matplotlib.lines import Line2D

from slipfast.exceptions import InvalidParameterError
from slipfast.plot import _axes
from slipfast.plot._labels import axis_label
from slipfast.trajectory import Phase, Samples, Trajectory

STANCE_STYLE: Final = "-."
"""Line style of stance phases (the paper's "chain dotted")."""
FLIGHT_STYLE: Final = "-"
"""Line style of flight phases."""
TOUCHDOWN_STYLE: Final = ":"
"""Line style of the touchdown height."""

# The legend's keys of the two line styles, grey: they stand for every path's colour.
_STYLE_KEY_COLOR = "0.3"

# Touchdown heights closer than this (relative) are one height: the inertial protocol places
# every touchdown at η0 sin β up to the event location's rounding.
_SAME_HEIGHT = 1e-9


def trajectory(
    traj: Trajectory,
    *,
    ax: Axes | None = None,
    hip: bool = True,
    touchdown_height: bool = True,
    legend: bool = True,
) -> Axes:
    """Draw the paths of a run in physical space (x, y): the paper's Figures 4, 5, 6 and 10.

    The centre of mass is drawn phase by phase, stance dash-dotted and flight solid (one line
    per phase, in one colour). For a pitching hopper (d > 0) the hip H = G + d (−sin θ, cos θ)
    follows in the next colour of the axes' cycle, with the same line styles (Figure 5, left
    panels). The aspect is equal, so that angles look as they are; call
    ``ax.set_aspect("auto")`` on the result to stretch the heights as Figure 4 does.

    The touchdown height is the hip's height at touchdown, read from the run's events. With
    the inertial protocol (and for d = 0) it is η0 sin β at every touchdown: one dotted
    horizontal line across the axes. With the body protocol it is η0 sin(β − θ_n) and moves
    with the touchdown pitch θ_n: when the touchdowns are not all at one height (as they are
    on a period-1 gait), each flight that ends in a touchdown gets a dotted segment at that
    touchdown's height, spanning the flight's hip path; the first touchdown, which no flight
    precedes, gets none.

    The legend names the paths by their colours, the two line styles (stance and flight, in
    grey) and the touchdown height; it is placed where it hides the least of the paths.

    Parameters
    ----------
    traj : Trajectory
        A run of :meth:`slipfast.Hopper.simulate`.
    ax : Axes, optional
        The axes to draw on; a new figure's by default.
    hip : bool, default True
        Draw the hip's path too (only for d > 0: for d = 0 the hip is the centre of mass).
    touchdown_height : bool, default True
        Draw the touchdown height, dotted.
    legend : bool, default True
        Draw the legend.

    Returns
    -------
    Axes
        The axes drawn on. The lines carry gids: ``"com-stance"``, ``"com-flight"``,
        ``"hip-stance"``, ``"hip-flight"`` and ``"touchdown-height"``. The legend's keys for
        the two line styles are not lines of the axes.

    Examples
    --------
    Figure 4(d): the stable gait at v = 8 of k = 100, m = 1, η0 = 1.5, β = 1.

    >>> import slipfast
    >>> from slipfast.plot.motion import trajectory
    >>> hopper = slipfast.Hopper(slipfast.LinearSpring(100.0), eta0=1.5, beta=1.0)
    >>> delta = hopper.fixed_points(8.0, stance="gravity").delta[0]
    >>> ax = trajectory(hopper.simulate(8.0, delta, strides=3, stance="gravity"))
    >>> sorted({line.get_linestyle() for line in ax.get_lines()})
    ['-', '-.', ':']

    """
    s = traj.samples
    grow = ax is None
    ax = _axes.axes(ax, figsize=_path_figsize(s))
    keys = [_paths(ax, traj, s.x, s.y, "com", "centre of mass", linewidth=1.5)]
    if hip and s.d > 0.0:
        keys.append(_paths(ax, traj, s.hip_x, s.hip_y, "hip", "hip", linewidth=1.0))
    phases = set(np.unique(s.phase).tolist())
    if Phase.STANCE in phases:
        keys.append(Line2D([], [], color=_STYLE_KEY_COLOR, linestyle=STANCE_STYLE, label="stance"))
    if Phase.FLIGHT in phases:
        keys.append(Line2D([], [], color=_STYLE_KEY_COLOR, linestyle=FLIGHT_STYLE, label="flight"))
    if touchdown_height:
        drawn = _touchdown_height(ax, traj)
        if drawn is not None:
            keys.append(drawn)
    ax.set_aspect("equal")
    ax.set_xlabel(axis_label("x", traj.units))
    ax.set_ylabel(axis_label("y", traj.units))
    found = [k for k in keys if k is not None]
    if legend and found:
        _axes.place_legend(ax, ax.legend(handles=found, fontsize="small"), grow=grow)
    return ax


def pitch(
    traj: Trajectory,
    *,
    axes: Sequence[Axes] | None = None,
    legend: bool = True,
) -> tuple[Axes, Axes]:
    """Draw the pitch angle θ and rate θ̇ against time, stance shaded: Figure 5's right panels.

    Each panel's legend names the shading.

    Parameters
    ----------
    traj : Trajectory
        A run of a pitching hopper (d > 0) of :meth:`slipfast.Hopper.simulate`.
    axes : pair of Axes, optional
        The axes for θ and for θ̇; by default a new figure's, stacked and sharing the time
        axis.
    legend : bool, default True
        Draw the legends.

    Returns
    -------
    tuple of Axes
        The axes of θ and of θ̇. The curves carry the gids ``"theta"`` and ``"omega"``, the
        shaded stance intervals ``"stance"``.

    Raises
    ------
    InvalidParameterError
        For a run of a point-mass hopper (d = 0), whose pitch is not part of the model (the
        samples hold θ = θ̇ = 0), or when ``axes`` is not two Axes.

    Examples
    --------
    Figure 5(a): the slowly pitching gait at v = 7.93.

    >>> import slipfast
    >>> from slipfast.plot.motion import pitch
    >>> hopper = slipfast.Hopper(
    ...     slipfast.LinearSpring(100.0), eta0=1.5, beta=1.0, d=0.015, inertia=2.25e-2
    ... )
    >>> top, bottom = pitch(hopper.simulate(7.93, 0.147, -0.0103, -0.0871, strides=2))
    >>> top.get_ylabel(), bottom.get_ylabel()
    ('θ (rad)', 'θ̇ (rad/s)')

    """
    if traj.samples.d == 0.0:
        raise InvalidParameterError(
            "pitch needs a run of a pitching hopper (d > 0); with d = 0 the pitch is not "
            "part of the model and the samples hold θ = θ̇ = 0"
        )
    grow = axes is None
    top, bottom = _pair(axes)
    s = traj.samples
    top.plot(s.t, s.theta, gid="theta")
    bottom.plot(s.t, s.omega, gid="omega")
    for i, (start, end) in enumerate(_stance_intervals(traj)):
        for panel in (top, bottom):
            # Below the curves and light, so that the shading does not hide them.
            panel.axvspan(
                start, end, color="0.9", zorder=0, linewidth=0, gid="stance",
                label="stance" if i == 0 else "_nolegend_",
            )  # fmt: skip
    top.set_ylabel("θ (rad)")
    bottom.set_ylabel(axis_label("omega", traj.units))
    bottom.set_xlabel(axis_label("t", traj.units))
    if legend and _stance_intervals(traj):
        # The panels share their width and their key: where one goes outside, both do, and
        # the figure widens once.
        upper = top.legend(fontsize="small")
        if _axes.place_legend(top, upper, grow=grow):
            _axes.beside(bottom, bottom.legend(fontsize="small"))
        elif _axes.place_legend(bottom, bottom.legend(fontsize="small"), grow=grow):
            _axes.beside(top, upper)
    return top, bottom


def phase_portrait(
    traj: Trajectory,
    *,
    stride: int = 0,
    ax: Axes | None = None,
    label: str | None = None,
    **line: Any,
) -> Axes:
    """Draw the stance phase portrait, ζ̇ against ζ, of one stance: Figure 2.

    The abscissa is the distance ζ from the foot to the centre of mass and the ordinate its
    rate ζ̇, as in a phase plane: a stance enters at ζ = η0 with ζ̇ < 0, turns at midstance
    (ζ̇ = 0) and leaves with ζ̇ > 0. Figure 2 compares the integrable (gravity-free) stance with
    the full one: draw both runs from the same touchdown on one axes, one call each, with
    labels (the legend is updated) and, as in the paper, ``linestyle="--"`` for the full one.

    Parameters
    ----------
    traj : Trajectory
        A run of :meth:`slipfast.Hopper.simulate`; ``stance="gravity-free"`` integrates the
        integrable stance (2.7), ``stance="gravity"`` the full one (2.6).
    stride : int, default 0
        Which stance to draw.
    ax : Axes, optional
        The axes to draw on; a new figure's by default.
    label : str, optional
        Legend label of the curve; a legend is drawn when given.
    **line
        Line properties for :meth:`matplotlib.axes.Axes.plot` (``linestyle``, ``color``, ...).

    Returns
    -------
    Axes
        The axes drawn on; the curve carries the gid ``"phase-portrait"``.

    Raises
    ------
    InvalidParameterError
        When the run has no stance ``stride``.

    Examples
    --------
    Figure 2(c) (k = 65.4, m = 1, η0 = 1.5, β = π/4): gravity-free and full stance.

    >>> import math
    >>> import slipfast
    >>> from slipfast.plot.motion import phase_portrait
    >>> hopper = slipfast.Hopper(slipfast.LinearSpring(65.4), eta0=1.5, beta=math.pi / 4)
    >>> free = hopper.simulate(5.0, 0.2, stance="gravity-free")
    >>> full = hopper.simulate(5.0, 0.2, stance="gravity")
    >>> ax = phase_portrait(free, label="integrable")
    >>> ax = phase_portrait(full, ax=ax, label="with gravity", linestyle="--")
    >>> [text.get_text() for text in ax.get_legend().get_texts()]
    ['integrable', 'with gravity']

    """
    if isinstance(stride, bool) or not isinstance(stride, int | np.integer):
        raise InvalidParameterError(f"stride must be an integer; got {stride!r}")
    stance = traj.stance(int(stride))
    if len(stance) == 0:
        count = len(_stance_intervals(traj))
        raise InvalidParameterError(
            f"stride must be a stance of the run, 0 to {count - 1}; got {stride}"
        )
    grow = ax is None
    ax = _axes.axes(ax)
    ax.plot(stance.zeta, stance.zeta_dot, label=label, gid="phase-portrait", **line)
    ax.set_xlabel(axis_label("zeta", traj.units))
    ax.set_ylabel(axis_label("zeta_dot", traj.units))
    if label is not None:
        _axes.place_legend(ax, ax.legend(), grow=grow)
    return ax


def _paths(
    ax: Axes,
    traj: Trajectory,
    x: npt.NDArray[np.float64],
    y: npt.NDArray[np.float64],
    name: str,
    label: str,
    linewidth: float,
) -> Line2D | None:
    """Draw a point's path phase by phase, in the axes' next colour; return its legend key.

    The key is a solid line of the path's colour, not one of the axes' lines: the path's first
    line may be a stance, whose style the key of the colour should not suggest.
    """
    s = traj.samples
    color: Any = None
    for stride in range(_stride_count(s)):
        for phase, style in ((Phase.STANCE, STANCE_STYLE), (Phase.FLIGHT, FLIGHT_STYLE)):
            mask = (s.stride == stride) & (s.phase == phase)
            if not mask.any():
                continue
            (drawn,) = ax.plot(
                x[mask],
                y[mask],
                linestyle=style,
                linewidth=linewidth,
                # The first line takes the cycle's next colour; the rest of the path keeps it.
                color=color,
                label=label if color is None else "_nolegend_",
                gid=f"{name}-{phase.name.lower()}",
            )
            color = drawn.get_color()
    if color is None:
        return None
    return Line2D([], [], color=color, linewidth=linewidth, linestyle=FLIGHT_STYLE, label=label)


def _path_figsize(s: Samples) -> tuple[float, float]:
    """A figure size that an equal-aspect picture of the paths fills without wide margins."""
    width = 8.0
    if len(s) == 0:
        return width, 4.0
    xs = np.concatenate([s.x, s.hip_x])
    ys = np.concatenate([s.y, s.hip_y])
    run, rise = float(np.ptp(xs)), float(np.ptp(ys))
    if not run > 0.0:
        return width, 4.0
    # About 1.5 in of the height go to the tick labels and the axis label.
    return width, float(np.clip(width * rise / run + 1.5, 2.5, 8.0))


def _touchdown_height(ax: Axes, traj: Trajectory) -> Line2D | None:
    """The hip's touchdown height, dotted: one line, or one segment per flight if it moves."""
    events = traj.events
    first = events.hip_y[events.phase == Phase.STANCE][:1]
    # Flight i ends in touchdown i + 1 for the completed strides; the last touchdown is no
    # event, so every later height is read at the end of the flight that reaches it.
    flights = [traj.flight(i) for i in range(traj.strides)]
    later = np.array([f.hip_y[-1] for f in flights if len(f)], dtype=np.float64)
    heights = np.concatenate([first, later])
    if heights.size == 0:
        return None
    style: dict[str, Any] = {
        "linestyle": TOUCHDOWN_STYLE,
        "color": "0.4",
        "linewidth": 1.0,
        "zorder": 1.5,
        "label": "touchdown height",
        "gid": "touchdown-height",
    }
    scale = max(1.0, float(np.max(np.abs(heights))))
    if np.ptp(heights) <= _SAME_HEIGHT * scale:
        return ax.axhline(float(heights[0]), **style)
    xs: list[float] = []
    ys: list[float] = []
    for f in flights:
        if len(f):
            # NaN breaks the line between segments, so that they are one artist.
            xs += [float(f.hip_x[0]), float(f.hip_x[-1]), np.nan]
            ys += [float(f.hip_y[-1])] * 2 + [np.nan]
    (line,) = ax.plot(xs, ys, **style)
    return line


def _stride_count(s: Samples) -> int:
    """Number of strides the samples reach into (the last may be cut short by a failure)."""
    return int(s.stride.max()) + 1 if len(s) else 0


def _stance_intervals(traj: Trajectory) -> list[tuple[float, float]]:
    """Start and end times of the stances sampled."""
    out = []
    for stride in range(_stride_count(traj.samples)):
        t = traj.stance(stride).t
        if t.size:
            out.append((float(t[0]), float(t[-1])))
    return out


def _pair(axes: Sequence[Axes] | None) -> tuple[Axes, Axes]:
    """The two axes given, or a new figure's two stacked axes sharing the time axis."""
    if axes is None:
        fig = _axes.figure()
        top = fig.add_subplot(2, 1, 1)
        bottom = fig.add_subplot(2, 1, 2, sharex=top)
        top.tick_params(labelbottom=False)
        return top, bottom
    pair = list(axes)
    if len(pair) != 2 or not all(isinstance(a, Axes) for a in pair):
        raise InvalidParameterError(f"axes must be two matplotlib Axes; got {axes!r}")
    return pair[0], pair[1]


__all__ = ["phase_portrait", "pitch", "trajectory"]
