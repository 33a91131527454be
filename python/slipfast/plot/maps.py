"""The sweep angle, the stumble condition and the return map at fixed speeds (section 2.1).

Figure 3 of the paper: the sweep angle Δψ(δ) (2.10) against the conditions Δψ = π − 2β and
Δψ = π/2 − β, and the two sides of the stumble inequality (2.26). Figures 6, 7, 10 and 11: the
return map δ_n ↦ δ_{n+1} (2.20), its stance map δ_n ↦ δ_n^LO (2.18), the identity, the fixed
points and the gap where the hopper stumbles.
"""

from __future__ import annotations

import math
from typing import Any

import matplotlib as mpl
import numpy as np
import numpy.typing as npt
from matplotlib.axes import Axes
from matplotlib.colors import to_rgba

from slipfast._validate import float_array
from slipfast.exceptions import InvalidParameterError
from slipfast.hopper import Hopper, Stance
from slipfast.plot._axes import axes, place_legend
from slipfast.results import FixedPoints, MapResult
from slipfast.status import Status

Array = npt.NDArray[np.float64]

DEFAULT_POINTS = 2001
"""Touchdown angles of the default grid over the touchdown range (β − π/2, β)."""

# Each halving of a gap edge's cell costs one evaluation of the map per edge; 48 take a cell
# of the default grid (8e-4 rad) below the spacing of doubles near δ ~ 1.
_EDGE_BISECTIONS = 48
# The bound's bracket is at most β < π/2 wide: 60 halvings reach the last bit.
_BOUND_BISECTIONS = 60

# Several speeds' gaps are bands along the bottom, one per speed, at this pitch (a fraction
# of the axes' height), closer for many speeds so that they keep to the lowest third.
_BAND_PITCH = 0.03
_BANDS_AT_MOST = 0.3

_IDENTITY_LABEL = r"$\delta_{n+1} = \delta_n$"
_GAP_LABEL = "gap (stumble)"


def sweep_angle(
    hopper: Hopper,
    v: float | npt.ArrayLike,
    *,
    delta: npt.ArrayLike | None = None,
    stumble_bound: bool = True,
    ax: Axes | None = None,
    **line_kw: Any,
) -> Axes:
    r"""Plot the sweep angle Δψ(δ) of the gravity-free stance, the first column of Figure 3.

    For each speed v̄ the curve Δψ(v̄, δ) of the quadrature (2.10) over the touchdown range,
    with horizontal lines at Δψ = π − 2β (dotted: the fixed points of P, section 2.1.3) and
    Δψ = π/2 − β (dashed: the leg is vertical at liftoff, section 2.1.5).

    With ``stumble_bound`` the stumble inequality (2.26) is drawn in the same plane, as the
    largest sweep Δψ*(v̄, δ) after which the flight still reaches the touchdown height
    η0 sin β on its way down (dash-dotted, one per speed): the map is undefined, the gap of
    case (d), exactly where the sweep curve lies above its bound. For δ ≤ 0 the bound is
    π − 2β; for δ > 0 it lies between π − 2β and π − 2β + δ, its value without gravity in
    the flight. Unlike (2.26) as printed, which compares squares, the bound also counts as
    stumbles the liftoffs that move downwards from below the touchdown height (δ_LO < 0,
    Δψ > π − 2β); the hopper's :meth:`~slipfast.Hopper.return_map` does the same. The two
    sides of (2.26) themselves are drawn by :func:`stumble_condition`.

    Parameters
    ----------
    hopper : Hopper
        The hopper; its spring enters only through Δψ.
    v : float or sequence of float
        The speed v̄ or speeds, finite and > 0; several speeds get viridis colours.
    delta : array_like, optional
        Touchdown angles δ, one-dimensional, inside the closed range [β − π/2, β]; default
        2001 evenly spaced points over all of it (Δψ = 0 at both ends).
    stumble_bound : bool, default True
        Also draw the bound Δψ* of (2.26) for each speed.
    ax : Axes, optional
        The axes to draw on; default a new figure's.
    **line_kw
        Passed to :meth:`~matplotlib.axes.Axes.plot` for the sweep curves (``color`` colours
        every speed alike).

    Returns
    -------
    Axes
        The axes drawn on: one line per speed, one bound per speed, then the two reference
        lines.

    Raises
    ------
    InvalidParameterError
        If a speed is not finite and > 0, or an angle is outside [β − π/2, β].
    TypeError
        If a speed or an angle is not a real number.

    Examples
    --------
    Figure 3(a)-(d): k = 100, m = 1, η0 = 1.5, β = 1.25 at v̄ = 1.75, 3.5, 5 and 6.

    >>> import matplotlib.pyplot as plt
    >>> import slipfast
    >>> from slipfast.plot.maps import sweep_angle
    >>> hopper = slipfast.Hopper(slipfast.LinearSpring(100.0), m=1.0, eta0=1.5, beta=1.25)
    >>> ax = sweep_angle(hopper, [1.75, 3.5, 5.0, 6.0])
    >>> len(ax.get_lines())
    10
    >>> plt.close(ax.figure)

    """
    speeds = _speeds(v)
    d = _deltas(hopper, delta, closed=True)
    colors = _colors(len(speeds), line_kw)
    sweeps = [np.asarray(hopper.sweep_angle(s, d), dtype=np.float64) for s in speeds]
    grow = ax is None
    ax = axes(ax)
    for s, c, sweep in zip(speeds, colors, sweeps, strict=True):
        ax.plot(d, sweep, **{"color": c, "label": _speed_label(s), **line_kw})
    if stumble_bound:
        for i, (s, c) in enumerate(zip(speeds, colors, strict=True)):
            ax.plot(
                d,
                _stumble_bound(hopper, s, d),
                color=c,
                ls="-.",
                lw=0.9,
                label=r"stumble bound $\Delta\psi^*$ (2.26)" if i == 0 else "_nolegend_",
            )
    beta = hopper.beta
    ax.axhline(math.pi - 2 * beta, color="k", ls=":", lw=1, label=r"$\pi - 2\beta$ (fixed points)")
    ax.axhline(math.pi / 2 - beta, color="k", ls="--", lw=1, label=r"$\pi/2 - \beta$")
    ax.set_xlim(d[0], d[-1])
    ax.set_xlabel(r"touchdown angle $\delta_n$ (rad)")
    ax.set_ylabel(r"sweep angle $\Delta\psi$ (rad)")
    place_legend(ax, ax.legend(fontsize="small"), grow=grow)
    return ax


def stumble_condition(
    hopper: Hopper,
    v: float | npt.ArrayLike,
    *,
    delta: npt.ArrayLike | None = None,
    show_gap: bool = True,
    ax: Axes | None = None,
    **line_kw: Any,
) -> Axes:
    r"""Plot the two sides of the stumble inequality (2.26), the second column of Figure 3.

    The gravity-free map P is defined where

    .. math::

        \sin^2(\delta_n + \pi - \Delta\psi - 2\beta) \ge
        \frac{2 g \eta_0 (\sin\beta - \sin(\beta + \Delta\psi))}
             {\bar v^2 + 2 g \eta_0 (\sin\beta - \sin(\beta + \Delta\psi))}:

    the left side (dotted) is sin² δ_LO of (2.16), the right side (solid) the share of the
    liftoff's kinetic energy that the climb back to the touchdown height takes. The right
    side is negative where the body lifts off above the touchdown height, and is not drawn
    where the liftoff energy is insufficient (``Status.NO_LIFTOFF_ENERGY``, paper notes). The
    gap, where :meth:`~slipfast.Hopper.return_map` stumbles, is shaded; it also holds the
    downward liftoffs from below the touchdown height, which (2.26) misses because it
    compares squares (see :func:`sweep_angle`).

    Parameters
    ----------
    hopper : Hopper
        The hopper.
    v : float or sequence of float
        The speed v̄ or speeds, finite and > 0.
    delta : array_like, optional
        Touchdown angles δ in [β − π/2, β]; default 2001 points over all of it.
    show_gap : bool, default True
        Shade the intervals of δ where the map stumbles.
    ax : Axes, optional
        The axes to draw on; default a new figure's.
    **line_kw
        Passed to :meth:`~matplotlib.axes.Axes.plot` for both sides.

    Returns
    -------
    Axes
        The axes drawn on: per speed the left side, then the right side.

    Raises
    ------
    InvalidParameterError
        If a speed is not finite and > 0, or an angle is outside [β − π/2, β].
    TypeError
        If a speed or an angle is not a real number.

    Examples
    --------
    Figure 3(d): (2.26) fails inside the touchdown range at v̄ = 6.

    >>> import matplotlib.pyplot as plt
    >>> import slipfast
    >>> from slipfast.plot.maps import stumble_condition
    >>> hopper = slipfast.Hopper(slipfast.LinearSpring(100.0), m=1.0, eta0=1.5, beta=1.25)
    >>> ax = stumble_condition(hopper, 6.0)
    >>> len(ax.get_lines()), len(ax.patches)
    (2, 1)
    >>> plt.close(ax.figure)

    """
    speeds = _speeds(v)
    d = _deltas(hopper, delta, closed=True)
    colors = _colors(len(speeds), line_kw)
    sides = [_inequality_sides(hopper, s, d) for s in speeds]
    grow = ax is None
    ax = axes(ax)
    for i, (s, c, (left, right)) in enumerate(zip(speeds, colors, sides, strict=True)):
        ax.plot(
            d,
            left,
            **{
                "color": c,
                "ls": ":",
                "label": r"left: $\sin^2\delta_n^{LO}$" if i == 0 else "_nolegend_",
                **line_kw,
            },
        )
        ax.plot(d, right, **{"color": c, "label": "right, " + _speed_label(s), **line_kw})
    if show_gap:
        _shade_gaps(ax, hopper, speeds, colors, d, "gravity-free")
    ax.set_xlim(d[0], d[-1])
    ax.set_xlabel(r"touchdown angle $\delta_n$ (rad)")
    ax.set_ylabel("sides of (2.26)")
    place_legend(ax, ax.legend(fontsize="small"), grow=grow)
    return ax


def return_map(
    hopper: Hopper,
    v: float | npt.ArrayLike,
    *,
    delta: npt.ArrayLike | None = None,
    stance: Stance = "gravity-free",
    show_stance_map: bool = True,
    show_fixed_points: bool = True,
    show_gap: bool = True,
    ax: Axes | None = None,
    **line_kw: Any,
) -> Axes:
    r"""Plot the return map δ_n ↦ δ_{n+1} at fixed speed, as in Figures 6, 7, 10 and 11.

    For each speed v̄: the map P (solid; (2.20) for the gravity-free stance), the stance map
    δ_n ↦ δ_n^LO (dotted; (2.18)), which is defined also in the gap, the identity
    δ_{n+1} = δ_n, the fixed points of :meth:`~slipfast.Hopper.fixed_points` on it (filled
    when stable, |λ| < 1, open when unstable), and the gap: the intervals of δ where the
    hopper stumbles (``Status.STUMBLE``; (2.26) fails for the gravity-free stance),
    cross-hatched, with edges located by bisection between the grid's points. One speed's
    gap spans the axes' height; several speeds' gaps are nested, so each gets a band along
    the bottom, slowest lowest. Where P is undefined for another reason (a reversal,
    δ_LO ≥ π/2, or too little energy to lift off) its curve simply breaks. Figure 6 draws the
    stance map solid and P dotted; here the map itself is the solid line.

    Parameters
    ----------
    hopper : Hopper
        A point-mass hopper (d = 0): the map is one-dimensional in δ at fixed speed.
    v : float or sequence of float
        The speed v̄ or speeds (Figures 7 and 11 show several), finite and > 0.
    delta : array_like, optional
        Touchdown angles δ_n, one-dimensional; default 2001 points inside the open touchdown
        range (β − π/2, β). Points outside it are undefined
        (``Status.TOUCHDOWN_OUT_OF_RANGE``).
    stance : {"gravity-free", "gravity"}, default "gravity-free"
        The stance model, as for :meth:`~slipfast.Hopper.return_map`.
    show_stance_map : bool, default True
        Draw the stance map δ_n^LO.
    show_fixed_points : bool, default True
        Mark the period-1 fixed points.
    show_gap : bool, default True
        Shade the gap.
    ax : Axes, optional
        The axes to draw on; default a new figure's.
    **line_kw
        Passed to :meth:`~matplotlib.axes.Axes.plot` for the map's curves (``color`` colours
        every speed alike).

    Returns
    -------
    Axes
        The axes drawn on. Its lines are, per speed, the map, then its stance map; then the
        identity; then, per speed, the stable and the unstable fixed points (where there are
        any). Its patches are the gaps.

    Raises
    ------
    InvalidParameterError
        If a speed is not finite and > 0, ``stance`` is unknown, or the hopper pitches
        (d > 0).
    TypeError
        If a speed or an angle is not a real number.

    Examples
    --------
    Figure 7: k = 10, m = 1, η0 = 1.5, β = π/4; at v̄ = 4.5 a gap has opened between the two
    (now unstable) fixed points.

    >>> import math
    >>> import matplotlib.pyplot as plt
    >>> import slipfast
    >>> from slipfast.plot.maps import return_map
    >>> hopper = slipfast.Hopper(slipfast.LinearSpring(10.0), m=1.0, eta0=1.5, beta=math.pi / 4)
    >>> ax = return_map(hopper, 4.5)
    >>> [t.get_text() for t in ax.get_legend().get_texts()][-2:]
    ['unstable fixed point', 'gap (stumble)']
    >>> plt.close(ax.figure)

    """
    if hopper.pitching:
        raise InvalidParameterError(
            "return_map plots the one-dimensional map of a point mass (d = 0); "
            f"this hopper pitches (d = {hopper.d!r})"
        )
    speeds = _speeds(v)
    d = _deltas(hopper, delta, closed=False)
    colors = _colors(len(speeds), line_kw)
    steps = [hopper.return_map(s, d, stance=stance) for s in speeds]
    gaits = [_fixed_points(hopper, s, stance) if show_fixed_points else None for s in speeds]
    grow = ax is None
    ax = axes(ax)
    for i, (s, c, step) in enumerate(zip(speeds, colors, steps, strict=True)):
        ax.plot(d, step.delta, **{"color": c, "label": "P, " + _speed_label(s), **line_kw})
        if show_stance_map:
            ax.plot(
                d,
                step.liftoff.delta_lo,
                color=c,
                ls=":",
                lw=1.0,
                label=r"stance map $\delta_n^{LO}$" if i == 0 else "_nolegend_",
            )
    ax.plot(d[[0, -1]], d[[0, -1]], color="k", lw=0.8, label=_IDENTITY_LABEL)
    labelled: set[bool] = set()
    for c, gait in zip(colors, gaits, strict=True):
        if gait is None:
            continue
        inside = (gait.delta >= d[0]) & (gait.delta <= d[-1])
        for stable in (True, False):
            at = gait.delta[inside & (gait.stable == stable)]
            if at.size == 0:
                continue
            name = "stable fixed point" if stable else "unstable fixed point"
            ax.plot(
                at,
                at,
                ls="none",
                marker="o",
                ms=6,
                mec=c,
                mfc=c if stable else "white",
                zorder=3,
                label=name if stable not in labelled else "_nolegend_",
            )
            labelled.add(stable)
    if show_gap:
        _shade_gaps(ax, hopper, speeds, colors, d, stance, steps)
    ax.set_xlim(d[0], d[-1])
    ax.set_xlabel(r"$\delta_n$ (rad)")
    ax.set_ylabel(r"$\delta_{n+1}$ (rad)" + (r", $\delta_n^{LO}$" if show_stance_map else ""))
    place_legend(ax, ax.legend(fontsize="small"), grow=grow)
    return ax


# ---------------------------------------------------------------------------------- helpers


def _speeds(v: Any) -> list[float]:
    """The speeds to draw, checked: one or a one-dimensional sequence, each finite and > 0."""
    arr = float_array("v", v)
    if arr.ndim > 1:
        raise InvalidParameterError(
            f"v must be a speed or a sequence of speeds; got shape {arr.shape}"
        )
    flat = arr.reshape(-1)
    if flat.size == 0:
        raise InvalidParameterError("v must hold at least one speed")
    bad = flat[~(np.isfinite(flat) & (flat > 0.0))]
    if bad.size:
        raise InvalidParameterError(f"v must be finite and > 0; got {float(bad[0])!r}")
    return [float(s) for s in flat]


def _deltas(hopper: Hopper, delta: Any, *, closed: bool) -> Array:
    """The touchdown angles, sorted: the given ones, or the default grid.

    ``closed`` includes the touchdown range's ends, where Δψ is defined (it is 0) but the
    return map is not.
    """
    if delta is None:
        lo, hi = hopper.touchdown_range
        if closed:
            return np.linspace(lo, hi, DEFAULT_POINTS)
        return np.linspace(lo, hi, DEFAULT_POINTS + 2)[1:-1]
    d = float_array("delta", delta)
    if d.ndim != 1 or d.size < 2:
        raise InvalidParameterError(
            f"delta must be a one-dimensional array of at least two angles; got shape {d.shape}"
        )
    if not np.all(np.isfinite(d)):
        raise InvalidParameterError("delta must be finite")
    return np.sort(d)


def _colors(n: int, line_kw: dict[str, Any]) -> list[Any]:
    """One colour per speed: the caller's (taken out of ``line_kw``), or viridis."""
    given = line_kw.pop("color", None)
    given = line_kw.pop("c", given)
    if given is not None:
        return [given] * n
    if n == 1:
        return ["C0"]
    cmap = mpl.colormaps["viridis"]
    return [cmap(x) for x in np.linspace(0.0, 0.85, n)]


def _speed_label(v: float) -> str:
    return rf"$\bar v$ = {v:g}"


def _fixed_points(hopper: Hopper, v: float, stance: Stance) -> FixedPoints:
    gaits = hopper.fixed_points(v, stance=stance)
    assert isinstance(gaits, FixedPoints)  # a point mass: checked by the caller
    return gaits


def _stumbles(hopper: Hopper, v: float, delta: Array, sweep: Array) -> npt.NDArray[np.bool_]:
    """Where the flight after a gravity-free stance sweeping ``sweep`` from (v, δ) stumbles.

    As the library's map decides it: a liftoff below the touchdown height stumbles when it
    moves downwards, or upwards with an apex below the touchdown height ((2.26) in the
    stable form sin²θ + (1 − S) cos²θ < 0, θ = δ_LO).
    """
    beta = hopper.beta
    half = 0.5 * sweep
    # (sin(β + Δψ) − sin β) / 2 as a product, whose sign is exact near Δψ = π − 2β.
    rise = np.cos(beta + half) * np.sin(half)
    theta = delta + (math.pi - 2.0 * beta) - sweep
    one_minus_s = rise * (4.0 * hopper.g * hopper.eta0 / (v * v))
    margin = np.sin(theta) ** 2 + one_minus_s * np.cos(theta) ** 2
    return np.asarray((rise < 0.0) & ((np.sin(theta) <= 0.0) | (margin < 0.0)), dtype=np.bool_)


def _stumble_bound(hopper: Hopper, v: float, delta: Array) -> Array:
    """The largest sweep Δψ*(v, δ) whose flight still reaches the touchdown height.

    A sweep of at most π − 2β lifts off at or above the touchdown height and never stumbles;
    beyond it the liftoff is lower and, for δ ≤ 0, moving downwards. For δ > 0 the apex
    height falls monotonically with the sweep over (π − 2β, π − 2β + δ], where δ_LO reaches
    0, so the bound is the single root there, found by bisection.
    """
    fixed = math.pi - 2.0 * hopper.beta
    bound = np.full(delta.shape, fixed)
    up = delta > 0.0
    if not np.any(up):
        return bound
    d = delta[up]
    ok = np.full(d.shape, fixed)
    stumbling = fixed + d
    for _ in range(_BOUND_BISECTIONS):
        mid = 0.5 * (ok + stumbling)
        s = _stumbles(hopper, v, d, mid)
        stumbling = np.where(s, mid, stumbling)
        ok = np.where(s, ok, mid)
    bound[up] = ok
    return bound


def _inequality_sides(hopper: Hopper, v: float, delta: Array) -> tuple[Array, Array]:
    """The left and right sides of (2.26) at speed v, NaN where the right one is undefined."""
    beta, g, eta0 = hopper.beta, hopper.g, hopper.eta0
    sweep = np.asarray(hopper.sweep_angle(v, delta), dtype=np.float64)
    left = np.sin(delta + math.pi - sweep - 2.0 * beta) ** 2
    # 2gη0 (sin β − sin(β + Δψ)) / v² as a product: no cancellation near Δψ = π − 2β.
    climb = -(4.0 * g * eta0 / (v * v)) * np.cos(beta + 0.5 * sweep) * np.sin(0.5 * sweep)
    s = 1.0 + climb  # (v_LO / v)², (2.14)
    right = np.full(delta.shape, np.nan)
    lifts = s > 0.0
    right[lifts] = climb[lifts] / s[lifts]
    return left, right


def _gap_intervals(
    hopper: Hopper, v: float, delta: Array, status: Any, stance: Stance
) -> list[tuple[float, float]]:
    """The intervals of δ where the map stumbles, from the grid's runs of ``Status.STUMBLE``.

    An edge between a stumbling grid point and a neighbour that does not stumble is bisected
    on the map's status; at the grid's ends the run ends at its last point.
    """
    stumble = np.asarray(status) == Status.STUMBLE
    if not np.any(stumble):
        return []
    steps = np.diff(np.concatenate(([0], stumble.astype(np.int8), [0])))
    starts = np.flatnonzero(steps == 1)
    ends = np.flatnonzero(steps == -1) - 1
    inside: list[float] = []
    outside: list[float] = []
    for i, j in zip(starts, ends, strict=True):
        if i > 0:
            inside.append(delta[i])
            outside.append(delta[i - 1])
        if j < delta.size - 1:
            inside.append(delta[j])
            outside.append(delta[j + 1])
    a, b = np.array(inside), np.array(outside)
    for _ in range(_EDGE_BISECTIONS if a.size else 0):
        mid = 0.5 * (a + b)
        s = hopper.return_map(v, mid, stance=stance).status == Status.STUMBLE
        a = np.where(s, mid, a)
        b = np.where(s, b, mid)
    edges = iter(a.tolist())
    intervals = []
    for i, j in zip(starts, ends, strict=True):
        left = next(edges) if i > 0 else float(delta[i])
        right = next(edges) if j < delta.size - 1 else float(delta[j])
        intervals.append((left, right))
    return intervals


def _shade_gaps(
    ax: Axes,
    hopper: Hopper,
    speeds: list[float],
    colors: list[Any],
    delta: Array,
    stance: Stance,
    steps: list[MapResult] | None = None,
) -> None:
    """Cross-hatch each speed's gap, labelled once.

    One speed's gap spans the axes' height. Several speeds' gaps are nested (the gap widens
    with the speed), so full-height spans would pile up: each gets a band of its own along
    the bottom instead, slowest lowest (as the bars of ``docs/make_readme_figure.py``).
    """
    labelled = False
    several = len(speeds) > 1
    pitch = min(_BAND_PITCH, _BANDS_AT_MOST / len(speeds))
    for k, (s, c) in enumerate(zip(speeds, colors, strict=True)):
        status = (steps[k] if steps else hopper.return_map(s, delta, stance=stance)).status
        ymin = (k + 0.3) * pitch if several else 0.0
        ymax = ymin + 0.8 * pitch if several else 1.0
        for x0, x1 in _gap_intervals(hopper, s, delta, status, stance):
            ax.axvspan(
                x0,
                x1,
                ymin=ymin,
                ymax=ymax,
                facecolor=to_rgba(c, 0.35 if several else 0.12),
                edgecolor=to_rgba(c, 0.9 if several else 0.5),
                hatch="///",
                lw=0.0,
                zorder=0,
                label="_nolegend_" if labelled else _GAP_LABEL,
            )
            labelled = True


__all__ = ["return_map", "stumble_condition", "sweep_angle"]
