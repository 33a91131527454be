"""Two-parameter sheets of period-1 gaits over the nondimensional groups (section 4, (4.3)).

Figures 14 and 15 show the fixed points δ̄ over (k̃, g̃) (linear spring) or (c̃, g̃) (air
spring) at a given β, with gravity in stance. :func:`sheet` computes them as one bifurcation
diagram in the stiffness group per value of g̃, for the unit hopper of the nondimensional form
(m = η0 = 1 at v̄ = 1, where the spring's constant is k̃ or c̃ and g is g̃).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import numpy.typing as npt

from slipfast._branches import gap_sample_count
from slipfast._cluster import Points, resolve, run
from slipfast._gaits import search_grid
from slipfast._options import integrator, options
from slipfast._validate import (
    MAX_CONTINUATION_POINTS,
    MAX_SEEDS,
    float_array,
    option,
    progress_flag,
    real_parameter,
    size_int,
    value_range,
)
from slipfast.bifurcation import BifurcationDiagram, diagram_from_core
from slipfast.exceptions import InvalidParameterError
from slipfast.hopper import Hopper
from slipfast.springs import AirSpring, AirSpringLLS, LinearSpring, Spring

Array = npt.NDArray[np.float64]


@dataclass(frozen=True)
class Sheet:
    """Period-1 gaits over (stiffness group, g̃) at one β: a bifurcation diagram per g̃.

    Attributes
    ----------
    law : {"linear", "air", "air_lls"}
        The spring law.
    stiffness : str
        ``"k_tilde"`` (k̃ = kη0²/(m v̄²)) or ``"c_tilde"`` (c̃ = c/(m v̄² η0²)).
    beta : float
        The touchdown angle β.
    stance : str
        The stance model.
    g_tilde : ndarray
        The slices' g̃ = g η0 / v̄².
    slices : list of BifurcationDiagram
        One per g̃, in the stiffness group (its ``parameter`` is the spring's constant of the
        unit hopper, ``"k"`` or ``"c"``).
    attrs : dict
        The hopper's parameters, stance and tolerances; see :meth:`to_dataset`.

    """

    law: str
    stiffness: str
    beta: float
    stance: str
    g_tilde: Array
    slices: list[BifurcationDiagram]
    attrs: dict[str, Any] = field(default_factory=dict, repr=False, compare=False)

    def _curve(self, pick: str) -> tuple[Array, Array]:
        g: list[float] = []
        s: list[float] = []
        for gt, d in zip(self.g_tilde, self.slices, strict=True):
            values = getattr(d, pick)
            g.extend([float(gt)] * len(values))
            s.extend(float(x) for x in values)
        return np.array(g), np.array(s)

    @property
    def saddle_nodes(self) -> tuple[Array, Array]:
        """The saddle-node boundary as points (g̃, stiffness), slice by slice."""
        return self._curve("saddle_nodes")

    @property
    def period_doublings(self) -> tuple[Array, Array]:
        """The period-doubling boundary as points (g̃, stiffness)."""
        return self._curve("period_doublings")

    @property
    def gap_onsets(self) -> tuple[Array, Array]:
        """Where the gap opens with increasing stiffness group, as points (g̃, stiffness)."""
        return self._curve("gap_onsets")

    @property
    def gap_closings(self) -> tuple[Array, Array]:
        """Where the gap closes with increasing stiffness group, as points (g̃, stiffness)."""
        return self._curve("gap_closings")

    def to_dataset(self) -> Any:
        """The sheet as labelled data (see :mod:`slipfast.labelled`).

        The branch points of every slice share the dimension ``point``: the stiffness group
        (``k_tilde`` or ``c_tilde``), ``g_tilde``, ``delta``, ``multiplier``, ``stable``. Each
        boundary has its own dimension (``saddle_node``, ``period_doubling``, ``gap_onset``,
        ``gap_closing``) with its points' ``<boundary>_g_tilde`` and ``<boundary>_<stiffness>``.
        ``g_tilde`` is also the slices' coordinate. Attributes: the law, the group, β, the
        stance and the sheet's settings.
        """
        from slipfast.labelled import finish, variable

        k, g, delta, mult = self.points()
        data: dict[str, Any] = {
            self.stiffness: variable(("point",), k),
            "point_g_tilde": variable(("point",), g),
            "delta": variable(("point",), delta),
            "multiplier": variable(("point",), mult),
            "stable": variable(("point",), np.abs(mult) < 1.0),
        }
        for name in ("saddle_node", "period_doubling", "gap_onset", "gap_closing"):
            bg, bk = getattr(self, name + "s")
            data[f"{name}_g_tilde"] = variable((name,), bg)
            data[f"{name}_{self.stiffness}"] = variable((name,), bk)
        coords = {"g_tilde": variable(("g_tilde",), self.g_tilde)}
        attrs = {
            "law": self.law,
            "stiffness": self.stiffness,
            "beta": self.beta,
            "stance": self.stance,
            **self.attrs,
        }
        return finish(coords, data, attrs)

    def points(self) -> tuple[Array, Array, Array, Array]:
        """Every branch point as flat arrays (stiffness, g̃, δ̄, multiplier), for a surface."""
        cols: list[list[Array]] = [[], [], [], []]
        for gt, d in zip(self.g_tilde, self.slices, strict=True):
            for br in d.branches:
                cols[0].append(br.p)
                cols[1].append(np.full(br.p.size, float(gt)))
                cols[2].append(br.delta)
                cols[3].append(br.multiplier)
        flat = [np.concatenate(c) if c else np.empty(0) for c in cols]
        return flat[0], flat[1], flat[2], flat[3]


def sheet(
    spring: type[Spring],
    beta: float,
    stiffness: tuple[float, float],
    g_tilde: Sequence[float] | npt.ArrayLike,
    *,
    stance: str | None = "gravity",
    seeds: int = 8,
    gap_samples: int = 41,
    step: float = 0.01,
    max_points: int = 20_000,
    grid: int | None = None,
    rtol: float = 1e-10,
    atol: float = 1e-12,
    max_steps: int = 100_000,
    method: str = "dop853",
    n_threads: int | None = None,
    progress: bool | None = None,
    client: Any = None,
) -> Sheet:
    """The sheet of period-1 gaits over (k̃ or c̃, g̃) at ``beta`` (Figures 14, 15).

    Each slice is :meth:`slipfast.Hopper.bifurcation_diagram` of the unit hopper in its
    spring constant over ``stiffness``, at g = g̃; slices run in parallel. The saddle-node,
    period-doubling and gap boundaries come out as points (g̃, stiffness) per slice
    (:attr:`Sheet.saddle_nodes`, ...), located to about 1e-8 of the range.

    Parameters
    ----------
    spring : type
        ``slipfast.LinearSpring`` (stiffness k̃), ``AirSpring`` or ``AirSpringLLS`` (c̃).
    beta : float
        The touchdown angle β, in (0, π/2).
    stiffness : tuple of float
        The range of k̃ or c̃, both > 0.
    g_tilde : array_like
        The slices' g̃ ≥ 0, one-dimensional and not empty.
    stance : {"gravity", "gravity-free"}, default "gravity"
        The stance model; the paper includes gravity in stance here (section 4), and None
        means that default, as it means a hopper's default in its methods.
    seeds, gap_samples, step, max_points, grid
        As for :meth:`slipfast.Hopper.bifurcation_diagram`, per slice.
    rtol, atol, max_steps, method, n_threads, progress
        As for :meth:`slipfast.Hopper.return_map`; the bar counts slices.
    client : dask.distributed.Client or "auto", optional
        Compute the slices on a dask cluster, as :meth:`slipfast.Hopper.lyapunov` does its
        speeds (see :mod:`slipfast.distributed`); the sheet is the same, bit for bit.

    Returns
    -------
    Sheet

    Examples
    --------
    >>> import slipfast
    >>> s = slipfast.sheet(slipfast.LinearSpring, 1.25, (0.3, 20.0), [0.1, 0.5],
    ...                    gap_samples=0, progress=False)   # Figure 14(a)'s β
    >>> s.saddle_nodes[1].round(2).tolist()   # k̃_SN at g̃ = 0.1 and 0.5
    [13.5, 17.57]

    """
    kinds = {LinearSpring: ("linear", "k_tilde", "k"), AirSpring: ("air", "c_tilde", "c")}
    kinds[AirSpringLLS] = ("air_lls", "c_tilde", "c")
    if not isinstance(spring, type) or spring not in kinds:
        raise InvalidParameterError(
            "spring must be slipfast.LinearSpring, AirSpring or AirSpringLLS (the class)"
        )
    law, group, constant = kinds[spring]
    g = float_array("g_tilde", g_tilde)
    if g.ndim != 1 or g.size == 0:
        raise InvalidParameterError("g_tilde must be a non-empty one-dimensional array")
    lo, hi = value_range("stiffness", stiffness)
    stance = option("stance", "gravity" if stance is None else stance, ("gravity", "gravity-free"))
    progress_flag(progress)
    n_seeds = size_int("seeds", seeds, 1, MAX_SEEDS)
    unit = Hopper(spring(lo), m=1.0, eta0=1.0, beta=real_parameter("beta", beta), g=float(g[0]))

    sampling = (
        real_parameter("step", step),
        size_int("max_points", max_points, 2, MAX_CONTINUATION_POINTS),
        n_seeds,
        gap_sample_count(gap_samples),
        search_grid(stance, grid),
    )
    opts = options(stance, (rtol, atol, max_steps, method), n_threads)
    raw = run(
        resolve(client), unit, "sheet", (constant, 1.0, (lo, hi), Points([float(x) for x in g]),
        *sampling), opts, progress, weight=100_000 if stance == "gravity" else 5_000,
    )  # fmt: skip
    slices = [diagram_from_core(constant, (lo, hi), d) for d in raw]
    attrs: dict[str, Any] = {f"{group}_lo": lo, f"{group}_hi": hi, "seeds": n_seeds}
    if stance == "gravity":
        rtol_f, atol_f, steps, method_s = integrator(rtol, atol, max_steps, method)
        attrs.update(rtol=rtol_f, atol=atol_f, max_steps=steps, method=method_s)
    return Sheet(law, group, float(beta), stance, g.copy(), slices, attrs)


__all__ = ["Sheet", "sheet"]
