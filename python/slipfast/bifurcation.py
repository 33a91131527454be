"""Branches of period-1 gaits and bifurcation diagrams as data (section 3, Figures 8, 14, 15).

The results of :meth:`slipfast.Hopper.branch` and :meth:`slipfast.Hopper.bifurcation_diagram`:
plain arrays, so that they plot, save and compare without slipfast.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np
import numpy.typing as npt

from slipfast.results import ReadableStatus
from slipfast.status import Status

Array = npt.NDArray[np.float64]
EndReason = Literal[
    "bound",
    "touchdown-range",
    "undefined",
    "invalid-parameter",
    "no-convergence",
    "max-points",
]
BifurcationKind = Literal["saddle-node", "period-doubling"]


@dataclass(frozen=True)
class BifurcationPoint:
    """A located bifurcation on a branch.

    Attributes
    ----------
    kind : {"saddle-node", "period-doubling"}
        A fold of the branch in the parameter, where the multiplier is 1 (2.27), or a period
        doubling, where it is −1.
    p : float
        The parameter's value there.
    delta : float
        The fixed point δ̄ there.
    multiplier : float
        λ at the located point (±1 to the location's accuracy).

    """

    kind: BifurcationKind
    p: float
    delta: float
    multiplier: float


@dataclass(frozen=True)
class BranchEnd:
    """Why a branch ends where it does.

    Attributes
    ----------
    reason : str
        ``"bound"``: the parameter range ends; ``"touchdown-range"``: δ̄ leaves (0, β) (at
        δ̄ → β for the linear spring this is the change of type of section 2.1.6);
        ``"undefined"``: the map is undefined next to the branch (``status`` says why);
        ``"invalid-parameter"``: the parameter leaves its valid range; ``"no-convergence"``:
        the corrector stopped converging; ``"max-points"``: the branch has ``max_points``.
    status : Status
        The map's status for ``"undefined"``, ``Status.OK`` otherwise.
    p, delta : float
        The end: the branch's first or last point, or, where a gait meets the gap's edge as
        δ̄ → 0 (``"touchdown-range"`` with ``delta = 0``), the located limit: the parameter
        value where P(0; p) becomes undefined, to about 1e-13 of the range.

    """

    reason: EndReason
    status: Status
    p: float
    delta: float


@dataclass(frozen=True)
class Branch:
    """A branch of period-1 gaits δ̄(p), ordered along its arclength (it may fold back in p).

    Attributes
    ----------
    parameter : str
        The parameter it is followed in (``"v"``, ``"beta"``, ``"k"``, ...).
    p, delta, multiplier : ndarray
        The branch's points and their multipliers λ = ∂P/∂δ.
    bifurcations : list of BifurcationPoint
        Saddle nodes and period doublings on it, in branch order.
    ends : tuple of BranchEnd
        Why it ends, at its first and at its last point.

    """

    parameter: str
    p: Array
    delta: Array
    multiplier: Array
    bifurcations: list[BifurcationPoint]
    ends: tuple[BranchEnd, BranchEnd]

    @property
    def stable(self) -> npt.NDArray[np.bool_]:
        """|λ| < 1 at each point."""
        return np.abs(self.multiplier) < 1.0

    def __len__(self) -> int:
        return int(self.p.size)


@dataclass(frozen=True)
class BifurcationDiagram:
    """Every branch of period-1 gaits over a parameter range, with the gap.

    Attributes
    ----------
    parameter : str
        The parameter on the horizontal axis.
    range : tuple of float
        Its range.
    branches : list of Branch
        The branches found (seeded at ``seeds`` parameter values; each found once).
    gap_p, gap_lower, gap_upper : ndarray
        The gap: one row per interval of touchdown angles δ (within (β − π/2, β)) whose
        stance ends in a stumble, (2.26) failing, at sampled parameter values ``gap_p``.
    gap_onsets, gap_closings : ndarray
        The parameter values where the gap opens (v̄_GP for the speed) or closes as the
        parameter increases, located to a relative 1e-10 of the range.
    attrs : dict
        The hopper's parameters, stance and tolerances; see :meth:`to_dataset`.

    """

    parameter: str
    range: tuple[float, float]
    branches: list[Branch]
    gap_p: Array
    gap_lower: Array
    gap_upper: Array
    gap_onsets: Array
    gap_closings: Array
    attrs: dict[str, Any] = field(default_factory=dict, repr=False, compare=False)

    @property
    def bifurcations(self) -> list[BifurcationPoint]:
        """Every located bifurcation, ordered by the parameter."""
        return sorted((b for br in self.branches for b in br.bifurcations), key=lambda b: b.p)

    @property
    def saddle_nodes(self) -> Array:
        """The parameter values of the saddle nodes, increasing."""
        return np.array([b.p for b in self.bifurcations if b.kind == "saddle-node"])

    @property
    def period_doublings(self) -> Array:
        """The parameter values of the period doublings, increasing."""
        return np.array([b.p for b in self.bifurcations if b.kind == "period-doubling"])

    def to_dataset(self) -> Any:
        """The diagram as labelled data (see :mod:`slipfast.labelled`).

        Branches are ragged, so their points share one dimension ``point`` with a ``branch``
        index: ``p`` (the parameter), ``delta``, ``multiplier``, ``stable``. The bifurcations
        have dimension ``bifurcation`` (``bifurcation_kind``, ``bifurcation_p``, ...), the gap
        ``gap_sample`` (``gap_p``, ``gap_lower``, ``gap_upper``), its onsets and closings their
        own. Attributes: the parameter, its range, the hopper, the stance.
        """
        from slipfast.labelled import finish

        return finish({}, diagram_variables(self), {**diagram_attrs(self), **self.attrs})


@dataclass(frozen=True, repr=False)
class OrbitDiagram(ReadableStatus):
    """The attractor of δ ↦ P(v̄, δ) sampled speed by speed, after a transient.

    Attributes
    ----------
    v : ndarray
        The speeds, shape (n,).
    points : ndarray
        Shape (n, keep): the touchdown angles of the strides after the transient, NaN from
        the stride where the orbit left the map's domain.
    status : ndarray of int8
        Per speed: ``Status.OK``, or why the orbit ended (a stumble into the gap, ...).
    attrs : dict
        The hopper's parameters, stance and tolerances; see :meth:`to_dataset`.

    """

    v: Array
    points: Array
    status: npt.NDArray[np.int8]
    attrs: dict[str, Any] = field(default_factory=dict, repr=False, compare=False)

    def to_dataset(self) -> Any:
        """The diagram as labelled data (see :mod:`slipfast.labelled`).

        ``points`` over dimensions ``v`` and ``stride``, ``status`` over ``v``; attributes: the
        hopper, the stance, ``transient``.
        """
        from slipfast.labelled import finish, variable

        coords = {"v": variable(("v",), self.v)}
        data = {
            "points": variable(("v", "stride"), self.points, long_name="delta after transient"),
            "status": variable(("v",), self.status),
        }
        return finish(coords, data, self.attrs)

    def scatter(self) -> tuple[Array, Array]:
        """The defined points as flat (v, δ) arrays, ready for a scatter plot."""
        vv = np.broadcast_to(self.v[:, None], self.points.shape)
        ok = np.isfinite(self.points)
        return vv[ok], self.points[ok]


def diagram_attrs(d: BifurcationDiagram) -> dict[str, Any]:
    """The attributes every diagram has."""
    return {"parameter": d.parameter, "range_lo": d.range[0], "range_hi": d.range[1]}


def diagram_variables(d: BifurcationDiagram, prefix: str = "") -> dict[str, Any]:
    """The variables of a diagram's labelled form, their names and dimensions ``prefix``-ed."""
    from slipfast.labelled import variable

    def cat(arrays: list[Array]) -> Array:
        return np.concatenate(arrays) if arrays else np.empty(0)

    point = (f"{prefix}point",)
    br = d.branches
    bif = d.bifurcations
    b = (f"{prefix}bifurcation",)
    gap = (f"{prefix}gap_sample",)
    return {
        f"{prefix}branch": variable(point, cat([np.full(len(x), i) for i, x in enumerate(br)])),
        f"{prefix}p": variable(point, cat([x.p for x in br]), long_name=d.parameter),
        f"{prefix}delta": variable(point, cat([x.delta for x in br])),
        f"{prefix}multiplier": variable(point, cat([x.multiplier for x in br])),
        f"{prefix}stable": variable(
            point, np.concatenate([x.stable for x in br]) if br else np.empty(0, dtype=bool)
        ),
        f"{prefix}bifurcation_kind": variable(b, np.array([x.kind for x in bif], dtype=str)),
        f"{prefix}bifurcation_p": variable(b, np.array([x.p for x in bif], dtype=np.float64)),
        f"{prefix}bifurcation_delta": variable(
            b, np.array([x.delta for x in bif], dtype=np.float64)
        ),
        f"{prefix}gap_p": variable(gap, d.gap_p),
        f"{prefix}gap_lower": variable(gap, d.gap_lower),
        f"{prefix}gap_upper": variable(gap, d.gap_upper),
        f"{prefix}gap_onsets": variable((f"{prefix}gap_onset",), d.gap_onsets),
        f"{prefix}gap_closings": variable((f"{prefix}gap_closing",), d.gap_closings),
    }


def branch_from_core(parameter: str, raw: Any) -> Branch:
    """A :class:`Branch` from the core's tuple."""
    p, delta, mult, special, ends = raw
    pa = np.asarray(p, dtype=np.float64)
    da = np.asarray(delta, dtype=np.float64)
    points = [BifurcationPoint(k, float(bp), float(bd), float(bm)) for k, bp, bd, bm in special]
    end = tuple(BranchEnd(name, Status(code), float(ep), float(ed)) for name, code, ep, ed in ends)
    return Branch(parameter, pa, da, np.asarray(mult, dtype=np.float64), points, (end[0], end[1]))


def diagram_from_core(parameter: str, range_: tuple[float, float], raw: Any) -> BifurcationDiagram:
    """A :class:`BifurcationDiagram` from the core's tuple."""
    branches, (gp, glo, ghi), changes = raw
    return BifurcationDiagram(
        parameter,
        range_,
        [branch_from_core(parameter, b) for b in branches],
        np.asarray(gp, dtype=np.float64),
        np.asarray(glo, dtype=np.float64),
        np.asarray(ghi, dtype=np.float64),
        np.array([p for p, opening in changes if opening], dtype=np.float64),
        np.array([p for p, opening in changes if not opening], dtype=np.float64),
    )
