"""``slipfast reproduce``: every figure of the paper (2–15) and a report of its numbers.

Each figure is computed with the paper's parameters (where the printed paper slips, corrected
as ``docs/paper-notes.md`` explains, and said where), drawn with :mod:`slipfast.plot` and saved
as a PNG. The report (``report.md`` and a self-contained ``report.html`` with the figures
inline) lists each published number or claim, ours, the relative difference and whether they
agree within the stated tolerance; a row the paper notes explain links to its section.
``quick=True`` lowers the sweeps' resolutions (not the numbers' accuracy) to run in well under
a minute on two cores.
"""

from __future__ import annotations

import base64
import html
import math
import time
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from slipfast import _paper_notes
from slipfast._progress import AUTO_THRESHOLD, progress_callback
from slipfast._validate import progress_flag, show
from slipfast.exceptions import InvalidParameterError
from slipfast.hopper import Hopper
from slipfast.pitching import PitchingFixedPoints
from slipfast.springs import AirSpring, LinearSpring
from slipfast.status import Status

PI = math.pi


@dataclass(frozen=True)
class Comparison:
    """One published number or claim against ours.

    Attributes
    ----------
    figure : str
        The figure (or section) it belongs to.
    quantity : str
        What is compared.
    paper, ours : str
        The printed value or claim, and ours.
    relative : float or None
        |ours / paper − 1| for numbers; None for claims.
    agrees : bool
        Within ``tolerance`` for numbers; the same claim otherwise.
    tolerance : float or None
        The relative tolerance a number is held to.
    note : str
        Why a printed value differs, in a phrase.
    corrected : bool
        The printed value is one of the paper's slips: ours is the corrected one, checked
        against the independent reference in the test suite.
    slip : str
        The heading of the section of the paper notes (``docs/paper-notes.md``) that explains
        the difference, or ``""``.

    """

    figure: str
    quantity: str
    paper: str
    ours: str
    relative: float | None
    agrees: bool
    tolerance: float | None = None
    note: str = ""
    corrected: bool = False
    slip: str = ""


def number(
    figure: str, quantity: str, paper: float, ours: float | None, tol: float, note: str = "",
    slip: str = "",
) -> Comparison:  # fmt: skip
    """A published number against ours, held to a relative tolerance."""
    if ours is None or not math.isfinite(ours):
        return Comparison(figure, quantity, f"{paper:g}", "none", None, False, tol, note, slip=slip)
    rel = abs(ours / paper - 1.0)
    return Comparison(
        figure, quantity, f"{paper:g}", f"{ours:.6g}", rel, rel <= tol, tol, note, slip=slip
    )


def claim(
    figure: str, quantity: str, paper: str, ours: str, agrees: bool, note: str = "",
    slip: str = "",
) -> Comparison:  # fmt: skip
    """A published claim (a case, an existence, a stability) against ours."""
    return Comparison(figure, quantity, paper, ours, None, agrees, None, note, slip=slip)


@dataclass
class Made:
    """One reproduced figure: its PNG, its comparisons and how long it took."""

    key: str
    title: str
    png: Path
    comparisons: list[Comparison] = field(default_factory=list)
    seconds: float = 0.0


Maker = Callable[[Any, bool], list[Comparison]]


def _hopper(k: float, beta: float, eta0: float = 1.5) -> Hopper:
    return Hopper(LinearSpring(k), m=1.0, eta0=eta0, beta=beta)


def _air(c: float, beta: float, eta0: float) -> Hopper:
    return Hopper(AirSpring(c), m=1.0, eta0=eta0, beta=beta)


def _figure_legend(
    fig: Any,
    axes: Iterable[Any],
    rename: Callable[[str], str] | None = None,
    extra: Sequence[tuple[Any, str]] = (),
) -> None:
    """One legend below the figure for panels that draw the same things.

    The panels' own legends are removed; the figure's names every label they had, once, in
    the order first met, then ``extra``'s (handle, label) pairs. ``rename`` maps a label to
    the figure's (such as one without the speed that a panel's title gives), in the legend
    and on the panels' artists alike.
    """
    handles: dict[str, Any] = {}
    for ax in axes:
        if rename is not None:
            for artist in [*ax.lines, *ax.patches, *ax.collections]:
                label = artist.get_label()
                if label and not label.startswith("_"):
                    artist.set_label(rename(label))
        legend = ax.get_legend()
        if legend is None:
            continue
        for handle, text in zip(legend.legend_handles, legend.get_texts(), strict=True):
            label = text.get_text() if rename is None else rename(text.get_text())
            handles.setdefault(label, handle)
        legend.remove()
    for handle, label in extra:
        handles.setdefault(label, handle)
    if handles:
        # At most six entries a row, the rows filled evenly.
        rows = math.ceil(len(handles) / 6)
        fig.legend(
            list(handles.values()), list(handles), loc="outside lower center",
            ncols=math.ceil(len(handles) / rows), fontsize="small",
        )  # fmt: skip


def _cube_top(ax: Any) -> float:
    """The height of a 3-D axes' projected box of limits, in its axes fractions."""
    from mpl_toolkits.mplot3d import proj3d  # type: ignore[import-untyped]

    x, y, z = np.meshgrid(ax.get_xlim3d(), ax.get_ylim3d(), ax.get_zlim3d())
    px, py, _ = proj3d.proj_transform(x.ravel(), y.ravel(), z.ravel(), ax.get_proj())
    corners = ax.transAxes.inverted().transform(ax.transData.transform(np.column_stack([px, py])))
    return float(np.max(corners[:, 1]))


def fig2(fig: Any, quick: bool) -> list[Comparison]:
    """Figure 2: stance phase portraits, integrable (gravity-free) against full."""
    from slipfast.plot import phase_portrait

    axs = fig.subplots(1, 3)
    for ax, (k, gamma) in zip(axs, [(654.0, 100), (163.5, 25), (65.4, 10)], strict=True):
        h = _hopper(k, PI / 4)
        # The caption gives no touchdown state: one stance from (v, δ) = (5, 0.2).
        free = h.simulate(5.0, 0.2, strides=1, stance="gravity-free", points=200)
        full = h.simulate(5.0, 0.2, strides=1, stance="gravity", points=200)
        phase_portrait(free, ax=ax, label="integrable (2.7)", linestyle="-")
        phase_portrait(full, ax=ax, label="full, d = 0", linestyle="--")
        ax.set_title(f"k = {k:g} (γ = {gamma})")
    return []


def fig3(fig: Any, quick: bool) -> list[Comparison]:
    """Figure 3: the sweep angle's four cases and the two sides of (2.26)."""
    from slipfast.plot import stumble_condition, sweep_angle

    h = _hopper(100.0, 1.25)
    axs = fig.subplots(4, 2)
    out = []
    d = np.linspace(h.beta - PI / 2, h.beta, 4001)[1:-1]
    low, high = PI / 2 - h.beta, PI - 2 * h.beta
    for row, (v, case) in enumerate(zip([1.75, 3.5, 5.0, 6.0], "abcd", strict=True)):
        sweep_angle(h, v, ax=axs[row, 0])
        stumble_condition(h, v, ax=axs[row, 1])
        axs[row, 0].set_title(f"({case}) v̄ = {v}")
        top = float(np.max(h.sweep_angle(v, d)))
        stumbles = bool(np.any(h.return_map(v, d).status == Status.STUMBLE))
        ours = "a" if top < low else "b" if top < high else "d" if stumbles else "c"
        out.append(claim("3", f"case at v̄ = {v}", f"({case})", f"({ours})", ours == case))
    # The rows' titles give the speeds: one key for all of them.
    _figure_legend(fig, axs.flat, rename=_without_speed)
    # The sweep approaches π − 2β + 2δ as 1/v̄², not as the printed 1/v̄ of (2.30).
    delta = 0.3
    gaps = [PI - 2 * h.beta + 2 * delta - h.sweep_angle(v, delta) for v in (100.0, 200.0)]
    rate = math.log2(gaps[0] / gaps[1])
    out.append(Comparison(
        "(2.30)", "order of Δψ → π − 2β + 2δ as v̄ → ∞", "1/v̄", f"1/v̄^{rate:.3f}", None,
        False, note="the deviation is O(1/v̄²); (2.31), (B.8)–(B.10), (C.2), (C.3) inherit the "
        "slip", corrected=abs(rate - 2.0) < 0.01, slip="The order of (2.30)",
    ))  # fmt: skip
    return out


def fig4(fig: Any, quick: bool) -> list[Comparison]:
    """Figure 4: stable gaits with gravity in stance, four stiffnesses, two touchdown angles."""
    from slipfast.plot import trajectory

    axs = fig.subplots(2, 4)
    out = []
    for col, (k, v) in enumerate([(2000.0, 45.0), (1000.0, 35.0), (250.0, 15.0), (100.0, 8.0)]):
        for row, beta in enumerate([0.95, 1.0]):
            h = _hopper(k, beta)
            speed, note, slip = v, "", ""
            fp = h.fixed_points(speed, stance="gravity")
            found = "exists"
            if not np.any(fp.stable):
                # Figure 4(d) upper: v = 8 is just below the computed saddle node (8.0007).
                sn = h.saddle_node_speed(stance="gravity")
                speed = 1.001 * v
                fp = h.fixed_points(speed, stance="gravity")
                found = f"exists from v̄_SN = {sn:.5g}" if sn is not None else "none"
                note = f"v̄ = {v:g} is just below the saddle node; drawn at v̄ = {speed:g}"
                slip = "The upper gait of Figure 4(d)"
            stable = fp.delta[fp.stable]
            ax = axs[row, col]
            if stable.size:
                run = h.simulate(speed, float(stable[0]), strides=3, stance="gravity")
                trajectory(run, ax=ax)
                ax.set_aspect("auto")
            ax.set_title(f"k = {k:g}, β = {beta}, v̄ = {speed:g}", fontsize=8)
            out.append(claim("4", f"stable gait, k = {k:g}, β = {beta}, v̄ = {v:g}",
                             "exists", found if stable.size else "none",
                             bool(stable.size) and abs(speed / v - 1) < 2e-3, note,
                             slip))  # fmt: skip
    # The eight panels draw the same four things: one key below them all.
    _figure_legend(fig, axs.flat)
    return out


def fig5(fig: Any, quick: bool) -> list[Comparison]:
    """Figure 5: the pitching gaits, paths and pitch."""
    from slipfast.plot import pitch, trajectory

    grid = fig.add_gridspec(2, 2, width_ratios=[1.6, 1])
    out = []
    panels: list[Any] = []
    shading: list[tuple[Any, str]] = []
    for row, (panel, d, inertia, v, near) in enumerate([
        ("a", 0.015, 2.25e-2, 7.93, (0.147, -0.010, -0.087)),
        ("b", 0.15, 2.25e-4, 8.26, (0.124, -0.318, -3.048)),
    ]):  # fmt: skip
        h = Hopper(LinearSpring(100.0), m=1.0, eta0=1.5, beta=1.0, d=d, inertia=inertia)
        # The multi-start finds both panels' gaits; the scan is the slow part of the search.
        gaits = h.fixed_points(v, scan=0, progress=False)
        if not isinstance(gaits, PitchingFixedPoints) or not len(gaits.delta):
            out.append(claim("5", f"({panel}) periodic gait", "exists", "none", False))
            continue
        i = int(np.argmin(np.max(np.abs(gaits.states[:, 1:] - near), axis=1)))
        s = gaits.states[i]
        run = h.simulate(v, float(s[1]), float(s[2]), float(s[3]), strides=3)
        ax = fig.add_subplot(grid[row, 0])
        trajectory(run, ax=ax)
        ax.set_aspect("auto")
        ax.set_title(f"({panel}) d = {d}, I = {inertia:g}, v̄ = {v}", fontsize=9)
        sub = grid[row, 1].subgridspec(2, 1, hspace=0.05)
        top = fig.add_subplot(sub[0])
        pitch(run, axes=(top, fig.add_subplot(sub[1], sharex=top)), legend=False)
        panels.append(ax)
        stances = [p for p in top.patches if p.get_gid() == "stance"]
        shading = [(stances[0], "stance (shaded, θ and θ̇)")] if stances else shading
        mods = np.abs(gaits.multipliers[i])
        out.append(claim(
            "5", f"({panel}) 1:1 gait (δ, θ, θ̇) = ({s[1]:.4f}, {s[2]:.4f}, {s[3]:.4f})",
            "exists", f"exists, max |μ| = {mods.max():.5g}", True,
            "the paper gives no stability; ours is on its energy level",
        ))  # fmt: skip
    # One key for both rows; the pitch panels' shading is the stance too.
    _figure_legend(fig, panels, extra=shading)
    return out


def _motion_and_maps(fig: Any, h: Hopper, speeds: Sequence[float], figure: str) -> None:
    from slipfast.plot import return_map, trajectory

    axs = fig.subplots(len(speeds), 2, gridspec_kw={"width_ratios": [2, 1]})
    for row, (v, case) in enumerate(zip(speeds, "abcd", strict=False)):
        run = h.simulate(v, 0.1, strides=6)
        trajectory(run, ax=axs[row, 0])
        axs[row, 0].set_aspect("auto")
        axs[row, 0].set_title(f"({case}) v̄ = {v}, δ0 = 0.1", fontsize=9)
        return_map(h, v, ax=axs[row, 1])
    # The rows' titles give the speeds: one key for all of them.
    _figure_legend(fig, axs.flat, rename=_without_speed)


def _without_speed(label: str) -> str:
    """A panel's label without the speed that the panel's title gives."""
    for prefix, name in _SPEED_LABELS:
        if label.startswith(prefix):
            return name
    return label


# Labels of one speed's curves in slipfast.plot, and their names in a key shared by speeds.
_SPEED_LABELS = (
    ("P, ", "P, the return map"),
    ("right, ", "right side of (2.26)"),
    (r"$\bar v$ = ", "sweep angle Δψ"),
)


def fig6(fig: Any, quick: bool) -> list[Comparison]:
    """Figure 6: motions and return maps of Figure 3's hopper."""
    _motion_and_maps(fig, _hopper(100.0, 1.25), [1.75, 3.5, 5.0, 6.0], "6")
    return []


def fig7(fig: Any, quick: bool) -> list[Comparison]:
    """Figure 7: the return map over speeds from 3.2 to 8."""
    from slipfast.plot import return_map

    h = _hopper(10.0, PI / 4)
    return_map(h, [3.2, 3.6, 4.0, 4.5, 5.0, 6.0, 8.0], ax=fig.subplots(), show_stance_map=False)
    sn = h.saddle_node_speed()
    gp = h.gap_onset_speed()
    out = [
        claim("7", "two fixed points born in a saddle node, then a gap opens",
              "v̄_SN < v̄_GP", f"v̄_SN = {sn:.4f} < v̄_GP = {gp:.4f}",
              sn is not None and gp is not None and sn < gp),
    ]  # fmt: skip
    if gp is not None:
        # A period-doubling cascade reaches λ > 0 before the gap opens.
        v = np.linspace(3.945, gp * (1 - 1e-4), 25)
        res = h.lyapunov(v, full=True, progress=False)
        chaos = np.nan_to_num(np.asarray(res.exponent), nan=-1.0) > 0
        first = f"λ > 0 from v̄ = {v[chaos][0]:.4f}, below v̄_GP" if chaos.any() else "none"
        out.append(Comparison(
            "§3.1", "chaos for the linear spring", "not seen", first, None, not chaos.any(),
            note="a period-doubling cascade of the gravity-free map reaches λ > 0",
            corrected=bool(chaos.any()), slip="Chaos for the linear spring",
        ))  # fmt: skip
    # The low-speed gaps at δ < 0 have no liftoff energy; they are not failures of (2.26).
    low = np.asarray(h.return_map(0.8, np.linspace(-0.3, -0.01, 50)).status)
    empty = int(np.count_nonzero(low == Status.NO_LIFTOFF_ENERGY))
    out.append(Comparison(
        "§2.1.5, §3.1", "gaps at δ < 0 below v̄_SN (v̄ = 0.8)", "(2.26) fails",
        f"v_LO² < 0 at {empty} of {low.size} angles", None, False,
        note="no liftoff energy (its own status), not a stumble", corrected=empty == low.size,
        slip="Gaps at negative touchdown angles",
    ))  # fmt: skip
    # (2.26) compares squares: it passes downward liftoffs from below the touchdown height.
    from slipfast.plot.maps import _inequality_sides

    d = np.linspace(h.beta - PI / 2, h.beta, 2001)[1:-1]
    left, right = _inequality_sides(h, 8.0, d)
    printed = left >= right
    stumble = np.asarray(h.return_map(8.0, d).status) == Status.STUMBLE
    missed = int(np.count_nonzero(stumble & printed))
    out.append(Comparison(
        "(2.26)", "every stumble at v̄ = 8 violates (2.26)", "yes",
        f"no: {missed} of {int(np.count_nonzero(stumble))} stumbles satisfy it", None, missed == 0,
        note="downward liftoffs from below the touchdown height stumble", corrected=missed > 0,
        slip="Downward liftoff below the touchdown height",
    ))  # fmt: skip
    # The upper branch ends at the change of type, not at 5.9.
    vc = h.natural_speed()
    upper_below = h.fixed_points(0.99 * vc).delta.size == 2
    upper_above = h.fixed_points(1.01 * vc).delta.size == 2
    out.append(Comparison(
        "§3.1", "the larger fixed point disappears at", "v̄ ≈ 5.9",
        f"v̄_c = η0 √(k/m) = {vc:.4f} (change of type)", None, False,
        note="no parameter set of the paper gives 5.9 in the gravity-free map",
        corrected=upper_below and not upper_above, slip="The end of the upper branch",
    ))  # fmt: skip
    return out


def _diagram(fig: Any, h: Hopper, lo: float, hi: float) -> Any:
    from slipfast.plot import bifurcation_diagram

    d = h.bifurcation_diagram((lo, hi), progress=False)
    bifurcation_diagram(d, ax=fig.subplots())
    return d


def fig8a(fig: Any, quick: bool) -> list[Comparison]:
    """Figure 8(a): the linear spring's bifurcation diagram."""
    h = _hopper(50.0, 0.8)
    _diagram(fig, h, 6.0, 20.0)
    return [number("8(a)", "saddle-node speed v̄_SN", 8.12, h.saddle_node_speed(), 5e-3)]


def fig8b(fig: Any, quick: bool) -> list[Comparison]:
    """Figure 8(b): the air spring's bifurcation diagram (η0 = 1.25, see the paper notes)."""
    h = _air(23.0, 1.25, 1.25)
    _diagram(fig, h, 2.0, 12.0)
    note = "the caption's η0 = 1.5 gives no 3.95; η0 = 1.25 (Figures 10, 11) does"
    return [number("8(b)", "saddle-node speed v̄_SN", 3.95, h.saddle_node_speed(), 5e-3, note,
                   "The leg length of Figure 8(b)")]  # fmt: skip


def fig9(fig: Any, quick: bool) -> list[Comparison]:
    """Figure 9: the period-two gait of Figure 7's hopper."""
    from slipfast.plot import return_map, trajectory

    h = _hopper(10.0, PI / 4)
    axs = fig.subplots(1, 2, gridspec_kw={"width_ratios": [2, 1]})
    at_caption = h.periodic_orbits(3.95, 2)
    attracting = [o for o in at_caption if o.stable]
    below = [o for o in h.periodic_orbits(3.87, 2) if o.stable]
    ours = "yes" if attracting else f"no: {len(at_caption)} unstable; attracting at v̄ = 3.87"
    out = [
        Comparison(
            "9",
            "attracting period-2 gait at v̄ = 3.95",
            "yes",
            ours,
            None,
            bool(attracting),
            note="it exists at 3.95 but is not attracting in the gravity-free map; the "
            "attracting period-2 window lies just below",
            corrected=not attracting and bool(below) and bool(at_caption),
            slip="The period-2 gait of Figure 9",
        )
    ]
    best = [o for o in h.periodic_orbits(3.87, 2) if o.stable]
    if best:
        run = h.simulate(3.87, float(best[0].points[0]), strides=4)
        trajectory(run, ax=axs[0])
        axs[0].set_aspect("auto")
        axs[0].set_title(
            "period-2 gait at v̄ = 3.87 (at 3.95 it is not attracting: see the paper notes)",
            fontsize=9,
        )
        return_map(h, 3.87, ax=axs[1], show_stance_map=False)
        p = best[0].points
        axs[1].plot(p, np.roll(p, -1), "s", color="C3", label="period-2 orbit")
        axs[1].legend(fontsize=7)
    return out


def fig10(fig: Any, quick: bool) -> list[Comparison]:
    """Figure 10: motions and return maps of the air spring hopper (c = 23, η0 = 1.25)."""
    _motion_and_maps(fig, _air(23.0, 1.25, 1.25), [1.75, 3.5, 5.0, 6.0], "10")
    return []


def fig11(fig: Any, quick: bool) -> list[Comparison]:
    """Figure 11: the air spring's return map over speeds from 1.75 to 12.2."""
    from slipfast.plot import return_map

    h = _air(23.0, 1.25, 1.25)
    return_map(h, [1.75, 3.0, 4.0, 6.0, 9.0, 12.2], ax=fig.subplots(), show_stance_map=False)
    fp = h.fixed_points(12.2)
    upper = fp.delta.size > 0 and float(fp.delta.max()) > 0.5 * h.beta
    return [claim("11", "the upper fixed point persists at v̄ = 12.2", "yes",
                  "yes" if upper else "no", bool(upper))]  # fmt: skip


def _fig12_hopper() -> Hopper:
    return _air(0.01839, 0.961, 0.173)


def fig12(fig: Any, quick: bool) -> list[Comparison]:
    """Figure 12: Lyapunov exponents over [1.515, 1.7162] (printed 7.162), magnified near chaos."""
    from slipfast.plot import lyapunov

    h = _fig12_hopper()
    v = np.linspace(1.515, 1.7162, 200 if quick else 1000)
    res = h.lyapunov(v, n_max=2000 if quick else 10_000, progress=False)
    axs = fig.subplots(1, 2)
    lyapunov(res, ax=axs[0])
    axs[0].set_title(f"(a) v̄ from {v[0]:g} to {v[-1]:g}", fontsize=9)
    fine = np.linspace(1.70, 1.7150, 151)
    near = h.lyapunov(fine, full=True, progress=False)
    lyapunov(near, ax=axs[1])
    axs[1].set_title("(b) magnified", fontsize=9)
    positive = fine[np.nan_to_num(np.asarray(near.exponent), nan=-1.0) > 0]
    chaos = float(positive[0]) if positive.size else None
    gp = h.gap_onset_speed()
    # With gravity in stance (section 3.2.1): c/m = 0.03839, η0 = 0.17.
    hg = _air(0.03839, 0.961, 0.17)
    gp_g = hg.gap_onset_speed(stance="gravity")
    d0 = float(hg.fixed_points(1.65, stance="gravity").delta[0])
    vg = np.linspace(1.688, 1.6955, 16)
    rg = hg.lyapunov(vg, delta0=d0, stance="gravity", progress=False)
    ok = (np.asarray(rg.status) == Status.OK) & (np.nan_to_num(rg.exponent, nan=-1.0) > 0)
    chaos_g = float(vg[ok][0]) if ok.any() else None
    note = "the printed range [1.515, 7.162] is read as [1.515, 1.7162]"
    slip = "The speed range of section 3.2.1"
    return [
        number("12, §3.2.1", "gap onset v̄_GP, gravity-free", 1.7162, gp, 2e-3, note, slip),
        number("12, §3.2.1", "first λ > 0, gravity-free", 1.713, chaos, 2e-3),
        number("§3.2.1", "gap onset v̄_GP, gravity in stance", 1.697, gp_g, 2e-3),
        number("§3.2.1", "first λ > 0, gravity in stance", 1.6932, chaos_g, 2e-3),
    ]


def fig13(fig: Any, quick: bool) -> list[Comparison]:
    """Figure 13: the bifurcating fixed points of Figure 12's hopper with the basin."""
    from slipfast.plot import bifurcation_diagram

    h = _fig12_hopper()
    d = h.bifurcation_diagram((1.45, 1.75), progress=False)
    n = 60 if quick else 200
    v = np.linspace(1.45, 1.75, n)
    d0 = np.linspace(0.02, h.beta - 0.02, n)
    b = h.basins(v[:, None], d0[None, :], n_max=300 if quick else 1000, progress=False)
    bifurcation_diagram(d, ax=fig.subplots(), basin=(b, None, None))
    return []


def _sheets(fig: Any, spring: Any, stiffness: tuple[float, float], quick: bool) -> None:
    import slipfast
    from slipfast.plot import sheet

    g = np.linspace(0.05, 1.0, 6 if quick else 20)
    axs = [fig.add_subplot(1, 2, 1, projection="3d"), fig.add_subplot(1, 2, 2, projection="3d")]
    for ax, beta in zip(axs, [1.25, 1.0], strict=True):
        s = slipfast.sheet(spring, beta, stiffness, g, stance="gravity-free",
                           gap_samples=5 if quick else 21, progress=False)  # fmt: skip
        sheet(s, ax=ax, kind="surface")
    # Both panels' keys (the surface's colours, the branches' styles, the markers) as one.
    _figure_legend(fig, axs)
    # A 3-D axes' title sits at the top of its box, far above the projected cube: it is
    # brought down to just above the cube, once the layout has settled the limits.
    fig.draw_without_rendering()
    for ax, beta, panel in zip(axs, [1.25, 1.0], "ab", strict=True):
        top = _cube_top(ax) + 0.01
        # A height given fixes the title there (none lets the axes move it back to its top);
        # it is set again after, as a 3-D axes' set_title scales the height it is given.
        ax.set_title(f"({panel}) β = {beta}", fontsize=10, y=top)
        ax.title.set_y(top)


def fig14(fig: Any, quick: bool) -> list[Comparison]:
    """Figure 14: the linear spring's sheet over (k̃, g̃), β = 1.25 and 1."""
    _sheets(fig, LinearSpring, (0.3, 20.0), quick)
    return []


def fig15(fig: Any, quick: bool) -> list[Comparison]:
    """Figure 15: the air spring's sheet over (c̃, g̃), β = 1.25 and 1."""
    _sheets(fig, AirSpring, (0.02, 10.0), quick)
    return []


# key → (title, maker, figure size in inches)
FIGURES: dict[str, tuple[str, Maker, tuple[float, float]]] = {
    "2": ("Stance phase portraits, integrable and full", fig2, (12, 3.8)),
    "3": ("Sweep angle and the stumble condition", fig3, (10, 13)),
    "4": ("Stable gaits with gravity in stance", fig4, (14, 5.5)),
    "5": ("Pitching gaits", fig5, (12, 7)),
    "6": ("Motions and return maps, linear spring", fig6, (12, 12)),
    "7": ("Return map over speeds", fig7, (7, 6)),
    "8a": ("Bifurcation diagram, linear spring", fig8a, (7, 5)),
    "8b": ("Bifurcation diagram, air spring", fig8b, (7, 5)),
    "9": ("A period-two gait", fig9, (11, 4)),
    "10": ("Motions and return maps, air spring", fig10, (12, 12)),
    "11": ("Return map over speeds, air spring", fig11, (7, 6)),
    "12": ("Lyapunov exponents", fig12, (12, 4.5)),
    "13": ("Fixed points and the basin of attraction", fig13, (7, 5)),
    "14": ("Nondimensional sheets, linear spring", fig14, (12, 5.5)),
    "15": ("Nondimensional sheets, air spring", fig15, (12, 5.5)),
}


def selected(only: Iterable[str] | None) -> list[str]:
    """The figure keys of ``only`` ("8" stands for 8a and 8b), in the paper's order.

    ``only`` is None (every figure) or an iterable of figure names such as ``["3", "8a"]``;
    a string, a name that is not a string, and an empty selection are refused.
    """
    if only is None:
        return list(FIGURES)
    if isinstance(only, str | bytes):
        raise TypeError(f"only must be a list of figure names such as ['3', '8a']; got {only!r}")
    keys: list[str] = []
    names = list(only)
    if not names:
        raise InvalidParameterError(
            f"only must name at least one figure; known: {', '.join(FIGURES)}"
        )
    for raw in names:
        if not isinstance(raw, str):
            raise TypeError(f"only must hold figure names (str); got {type(raw).__name__}")
        name = raw.strip().lower().removeprefix("fig").removeprefix("ure").strip()
        match = [k for k in FIGURES if k == name or (k.rstrip("ab") == name and k != name)]
        if not match:
            raise InvalidParameterError(
                f"unknown figure {show(raw)}; known: {', '.join(FIGURES)} (8 means 8a and 8b)"
            )
        keys.extend(k for k in match if k not in keys)
    return [k for k in FIGURES if k in keys]


def reproduce(
    out: Path | str, *, only: Iterable[str] | None = None, quick: bool = False,
    progress: bool | None = None,
) -> list[Made]:  # fmt: skip
    """Make the figures ``only`` (default all) in ``out`` and write the report there.

    Returns the figures made, with their comparisons. Raises ``InvalidParameterError`` for an
    unknown figure or an empty selection, ``TypeError`` for a ``progress`` that is not a bool or
    None, and ``OSError`` for a directory that cannot be written.
    """
    progress = progress_flag(progress)
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    keys = selected(only)
    folder = Path(out)
    folder.mkdir(parents=True, exist_ok=True)
    # Every figure is long enough to show: the bar is on whenever tqdm is (unless silenced).
    bar = progress_callback(progress, len(keys), weight=AUTO_THRESHOLD, unit="figure")
    made: list[Made] = []
    for key in keys:
        title, maker, size = FIGURES[key]
        t0 = time.perf_counter()
        fig = plt.figure(figsize=size, layout="constrained")
        fig.suptitle(f"Figure {key}: {title}")
        comparisons = maker(fig, quick)
        png = folder / f"figure-{key}.png"
        fig.savefig(png, dpi=90)
        plt.close(fig)
        made.append(Made(key, title, png, comparisons, time.perf_counter() - t0))
        if bar is not None:
            bar(len(made))
    write_report(made, folder, quick)
    return made


def _rows(made: Sequence[Made], link: Callable[[str], str]) -> list[list[str]]:
    rows = []
    for m in made:
        for c in m.comparisons:
            rel = "" if c.relative is None else f"{100 * c.relative:.3f} %"
            tol = "" if c.tolerance is None else f"{100 * c.tolerance:g} %"
            verdict = "yes" if c.agrees else "corrected" if c.corrected else "**no**"
            note = c.note + (f" ({link(c.slip)})" if c.slip else "")
            rows.append([c.figure, c.quantity, c.paper, c.ours, rel, tol, verdict, note])
    return rows


HEADER = ["figure", "quantity", "paper", "slipfast", "difference", "tolerance", "agrees", "note"]


def write_report(made: Sequence[Made], folder: Path, quick: bool) -> None:
    """``report.md``, the self-contained ``report.html`` and the paper notes in ``folder``.

    A row that differs from the print, or agrees only once a slip of the paper is corrected,
    links to the section of the paper notes that explains it: ``paper-notes.md`` (written
    beside ``report.md``) from the Markdown report, the notes' copy inside the HTML page.
    """
    notes_name = _paper_notes.FILE_NAME
    (folder / notes_name).write_text(_paper_notes.text(), encoding="utf-8")
    rows = _rows(made, lambda s: f"[paper notes]({_paper_notes.link(s)})")
    agree = sum(r[6] == "yes" for r in rows)
    corrected = sum(r[6] == "corrected" for r in rows)
    mode = "quick (reduced sweep resolution)" if quick else "full resolution"
    lines = [
        "# slipfast reproduces *A Simply Stabilized Running Model*",
        "",
        f"{len(made)} figures, {mode}; {agree} of {len(rows)} comparisons agree, "
        f"{corrected} differ by a documented slip of the paper ([paper notes]({notes_name})).",
        "",
        "| " + " | ".join(HEADER) + " |",
        "|" + "---|" * len(HEADER),
        *["| " + " | ".join(x.replace("|", "\\|") for x in r) + " |" for r in rows],
        "",
    ]
    for m in made:
        lines += [f"## Figure {m.key}: {m.title}", "", f"![Figure {m.key}]({m.png.name})",
                  "", f"({m.seconds:.1f} s)", ""]  # fmt: skip
    (folder / "report.md").write_text("\n".join(lines), encoding="utf-8")
    marker = "\x00"  # stands for a link while the cells are escaped
    html_rows = _rows(made, lambda s: marker + _paper_notes.link(s, base=""))

    def cell(x: str) -> str:
        text, _, target = x.partition(marker)
        out = html.escape(text).replace("**", "")
        if target:
            out += f'<a href="{html.escape(target.rstrip(")"))}">paper notes</a>)'
        return out

    cells = "".join("<tr>" + "".join(f"<td>{cell(x)}</td>" for x in r) + "</tr>" for r in html_rows)
    figures = "".join(
        f"<h2>Figure {html.escape(m.key)}: {html.escape(m.title)}</h2>"
        f'<img alt="Figure {html.escape(m.key)}" style="max-width:100%" '
        f'src="data:image/png;base64,{base64.b64encode(m.png.read_bytes()).decode()}">'
        f"<p>{m.seconds:.1f} s</p>"
        for m in made
    )
    page = (
        "<!doctype html><html><head><meta charset='utf-8'><title>slipfast reproduce</title>"
        "<style>body{font-family:sans-serif;max-width:1100px;margin:auto}"
        "td,th{border:1px solid #ccc;padding:3px 6px;font-size:90%}table{border-collapse:collapse}"
        "pre{background:#f4f4f4;padding:6px}</style></head><body>"
        "<h1>slipfast reproduces <i>A Simply Stabilized Running Model</i></h1>"
        f"<p>{len(made)} figures, {mode}; {agree} of {len(rows)} comparisons agree, "
        f'{corrected} differ by a documented slip of the paper (<a href="#notes-on-the-printed-'
        'paper">paper notes</a>, at the end of this page).</p>'
        "<table><tr>" + "".join(f"<th>{h}</th>" for h in HEADER) + f"</tr>{cells}</table>"
        f"{figures}{_paper_notes.to_html()}</body></html>"
    )
    (folder / "report.html").write_text(page, encoding="utf-8")
