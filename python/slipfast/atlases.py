"""A study over parameter planes: at every grid point the gaits, the gap and the exponent.

:func:`atlas` computes, on a grid over any of a hopper's parameters and the speed, the period-1
gaits (how many, their δ̄ and multipliers, which are stable), whether the gap is open, and the
Lyapunov exponent (3.1) of one orbit, into an ``xarray.Dataset``. It runs on all cores here, or
on a dask cluster (``client=``), and with ``store=`` it writes a Zarr store as it goes, so that an
interrupted atlas resumes where it stopped.
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable, Iterator, Mapping
from concurrent.futures import FIRST_COMPLETED, Future, ThreadPoolExecutor, wait
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from slipfast import _cluster
from slipfast import _core as _ext
from slipfast._branches import parameter_names
from slipfast._gaits import search_grid
from slipfast._options import (
    DEFAULT_ATOL,
    DEFAULT_MAX_STEPS,
    DEFAULT_METHOD,
    DEFAULT_RTOL,
    options,
    settings_of,
    stance_of,
)
from slipfast._progress import progress_callback
from slipfast._validate import (
    MAX_ITERATIONS,
    flag,
    float_array,
    progress_flag,
    real_parameter,
    show,
    size_int,
    text,
    thread_count,
)
from slipfast.exceptions import InvalidParameterError
from slipfast.hopper import Hopper
from slipfast.labelled import hopper_attrs
from slipfast.springs import AirSpring, AirSpringLLS, CustomSpring, LinearSpring

GROUPS = ("k_tilde", "c_tilde", "g_tilde")
"""The nondimensional groups of section 4 an atlas can run over."""

MAX_POINTS = 10**11
"""The most grid points of one atlas."""

MAX_TILES = 10**6
"""The most tiles an atlas is cut into."""

MEMORY_FRACTION = 0.5
"""An atlas held in memory (no ``store``) may take at most this part of the machine's RAM."""

FORMAT = 1
"""The layout of an atlas's Zarr store; a store of another layout is not resumed."""

#: The variables of an atlas, each with its dtype and fill value in a store.
VARIABLES: dict[str, tuple[str, Any]] = {
    "gaits": ("int32", -1),
    "delta": ("float64", np.nan),
    "multiplier": ("float64", np.nan),
    "stable": ("int8", 0),
    "search_status": ("int8", -1),
    "gap_open": ("int8", -1),
    "exponent": ("float64", np.nan),
    "iterations": ("float64", np.nan),
    "status": ("int8", -1),
}


GAIT_VARIABLES = ("delta", "multiplier", "stable")
"""The variables with a ``gait`` dimension."""


@dataclass(frozen=True)
class Plan:
    """What an atlas computes: the base hopper, the grid (speed last), and the settings."""

    base: Hopper
    names: tuple[str, ...]  # the hopper's dimensions, then "v"
    values: tuple[npt.NDArray[np.float64], ...]
    delta0: float | None  # None: β/2 of each point's hopper
    core: tuple[int, int, float, bool]  # grid, n_max, tol, full
    fields: tuple[Any, ...]  # the options but the threads
    max_gaits: int

    @property
    def shape(self) -> tuple[int, ...]:
        return tuple(len(v) for v in self.values)

    def hopper_at(self, index: tuple[int, ...]) -> Hopper:
        """The hopper at the grid index ``index`` of the hopper's dimensions."""
        named = zip(self.names, index, strict=False)  # index has no speed
        return with_values(
            self.base, {n: float(self.values[i][k]) for i, (n, k) in enumerate(named)}
        )


def with_values(base: Hopper, values: Mapping[str, float]) -> Hopper:
    """``base`` with the named parameters (or groups) set."""
    spring = base.spring
    kwargs: dict[str, float] = {}
    for name, x in values.items():
        if name in ("k", "k_tilde"):
            spring = LinearSpring(x)
        elif name in ("c", "c_tilde"):
            spring = AirSpringLLS(x) if isinstance(spring, AirSpringLLS) else AirSpring(x)
        elif name == "g_tilde":
            kwargs["g"] = x
        elif isinstance(spring, CustomSpring) and name in spring.parameters:
            spring = CustomSpring(
                spring.expression, checked=spring.checked, **{**spring.parameters, name: x}
            )
        else:
            kwargs[name] = x
    return base.replace(spring=spring, **kwargs)


def tile_task(plan: Plan, tile: tuple[slice, ...]) -> dict[str, npt.NDArray[Any]]:
    """The atlas over one tile of the grid: one core call per hopper, on one thread.

    ``tile`` holds slices of the hopper's dimensions and of the speeds.
    """
    grid, n_max, tol, full = plan.core
    opts = _cluster.core_options(plan.fields, 1)
    *outer, speeds = tile
    v = np.ascontiguousarray(plan.values[-1][speeds])
    shape = tuple(len(range(*s.indices(n))) for s, n in zip(tile, plan.shape, strict=True))
    out = empty(shape, plan.max_gaits)
    ranges = [range(*s.indices(n)) for s, n in zip(outer, plan.shape[:-1], strict=True)]
    k, width = plan.max_gaits, core_max_gaits()
    for local, index in enumerate_product(ranges):
        hopper = plan.hopper_at(index)
        d0 = 0.5 * hopper.beta if plan.delta0 is None else plan.delta0
        cols = hopper._core.atlas(v, np.full(v.size, d0), grid, n_max, tol, full, opts, None)
        count, delta, mult, search, gap, exponent, its, status = cols
        row = out_row(out, local)
        row["gaits"][...] = count
        row["delta"][...] = delta.reshape(v.size, width)[:, :k]
        row["multiplier"][...] = mult.reshape(v.size, width)[:, :k]
        row["stable"][...] = np.abs(row["multiplier"]) < 1.0
        row["search_status"][...] = search
        row["gap_open"][...] = gap
        row["exponent"][...] = exponent
        row["iterations"][...] = its
        row["status"][...] = status
    return out


def core_max_gaits() -> int:
    """The gaits per speed the core returns."""
    return int(_ext.Hopper.max_gaits())


def enumerate_product(ranges: list[range]) -> Iterator[tuple[tuple[int, ...], tuple[int, ...]]]:
    """(local index, grid index) over the product of ``ranges``, in C order."""
    for local in np.ndindex(*(len(r) for r in ranges)):
        yield local, tuple(r[i] for r, i in zip(ranges, local, strict=True))


def empty(shape: tuple[int, ...], max_gaits: int) -> dict[str, npt.NDArray[Any]]:
    """The variables of a tile, at their fill values."""
    out: dict[str, npt.NDArray[Any]] = {}
    for name, (dtype, fill) in VARIABLES.items():
        extra = (max_gaits,) if name in GAIT_VARIABLES else ()
        out[name] = np.full(shape + extra, fill, dtype=dtype)
    return out


def out_row(out: dict[str, npt.NDArray[Any]], local: tuple[int, ...]) -> dict[str, Any]:
    """The views of ``out`` at one hopper of a tile: its speeds (and gaits)."""
    return {name: arr[local] for name, arr in out.items()}


def tiles_of(shape: tuple[int, ...], tile: tuple[int, ...]) -> list[tuple[slice, ...]]:
    """The tiles of ``tile``'s shape covering ``shape``, in C order."""
    counts = [math.ceil(n / t) for n, t in zip(shape, tile, strict=True)]
    return [
        tuple(slice(i * t, min((i + 1) * t, n)) for i, t, n in zip(idx, tile, shape, strict=True))
        for idx in np.ndindex(*counts)
    ]


def tile_shape(shape: tuple[int, ...], per_point: float, threads: int) -> tuple[int, ...]:
    """A tile whole in its last dimensions and cut in the first it must be.

    It holds about the work :func:`slipfast._cluster.chunk_size` picks for a batch of the
    atlas's size.
    """
    total = math.prod(shape)
    # At most MAX_TILES tiles, however dear a point: the tiles are listed, and marked in a store.
    target = max(_cluster.chunk_size(per_point, total, threads), math.ceil(total / MAX_TILES))
    tile = list(shape)
    inner = 1
    for d in range(len(shape) - 1, -1, -1):
        if inner * shape[d] <= target:
            inner *= shape[d]
            continue
        tile[d] = max(1, target // inner)
        for e in range(d):
            tile[e] = 1
        break
    return tuple(tile)


def atlas(
    hopper: Hopper,
    *,
    delta0: float | None = None,
    stance: str | None = None,
    n_max: int = 10_000,
    tol: float = 1e-6,
    full: bool = False,
    grid: int | None = None,
    max_gaits: int = 4,
    v0: float | None = None,
    rtol: float = DEFAULT_RTOL,
    atol: float = DEFAULT_ATOL,
    max_steps: int = DEFAULT_MAX_STEPS,
    method: str = DEFAULT_METHOD,
    n_threads: int | None = None,
    progress: bool | None = None,
    client: Any = None,
    store: str | os.PathLike[str] | None = None,
    **axes: npt.ArrayLike,
) -> Any:
    """A study over parameter planes: gaits, gap and Lyapunov exponent at every grid point.

    The grid is the product of the keyword arrays ``axes``, in the order given: the speed
    ``v`` (required) and any of the hopper's parameters (``beta``, ``eta0``, ``m``, ``g``, the
    spring's constant ``k`` or ``c``, a formula law's parameters) or, for the paper's laws, the
    nondimensional groups of section 4 (``k_tilde`` or ``c_tilde``, ``g_tilde``: then the
    hopper is ``hopper.groups(v0).hopper()``, with m = η0 = 1, and ``v`` is in units of
    ``v0``). At each point it finds every period-1 gait (as :meth:`Hopper.fixed_points`),
    decides whether the gap is open (some touchdown angle stumbles, (2.26)), and computes the
    Lyapunov exponent of the orbit of ``delta0`` (as :meth:`Hopper.lyapunov`).

    Parameters
    ----------
    hopper : Hopper
        The point-mass hopper (d = 0) whose parameters the grid varies.
    delta0 : float, optional
        The orbit's start; default β/2 at each point (β as the grid sets it).
    stance : {"gravity-free", "gravity"}, optional
        The stance model; default "gravity-free".
    n_max, tol, full
        The exponent's rule (3.2), as for :meth:`Hopper.lyapunov`.
    grid : int, optional
        The fixed-point search's grid, as for :meth:`Hopper.fixed_points`.
    max_gaits : int, default 4
        Gaits kept per point, 1 to 8 (``gaits`` counts them all).
    v0 : float, optional
        The characteristic speed of the groups, when ``axes`` has any (a nondimensional
        hopper, ``units="nondimensional"``, needs none).
    rtol, atol, max_steps, method
        The integrator of ``stance="gravity"``, as for :meth:`Hopper.return_map`.
    n_threads : int, optional
        Threads here (default: all cores); ignored with ``client``.
    progress : bool, optional
        A progress bar over the grid points (default: for atlases of a few seconds or more).
    client : dask.distributed.Client or "auto", optional
        Compute on a dask cluster (see :mod:`slipfast.distributed`): the grid is cut into tiles
        of at least 0.2 s of work and the workers compute them. The result is the same, bit
        for bit.
    store : str or path, optional
        A Zarr store (a directory) that the atlas writes tile by tile. If it holds a part of
        this same atlas (the same hopper, grid and settings), only the missing tiles are
        computed; another atlas there raises. The result is then read from the store (lazily,
        backed by dask). Needs ``pip install 'slipfast[distributed]'``.
    **axes : array_like
        The grid: one-dimensional, finite values per name (a scalar is a dimension of one).

    Returns
    -------
    xarray.Dataset
        Dimensions the ``axes`` in order, and ``gait`` (``max_gaits``); variables ``gaits``
        (the count), ``delta`` and ``multiplier`` (NaN past the count), ``stable`` (1 where
        |multiplier| < 1), ``search_status`` (0, or the :class:`Status` code of why the search
        failed), ``gap_open`` (1, 0, or −1 undecided), ``exponent``, ``iterations`` and
        ``status`` (as :class:`LyapunovResult`); attributes the base hopper and the settings.

    Examples
    --------
    >>> import numpy as np, slipfast
    >>> hopper = slipfast.Hopper(slipfast.LinearSpring(100.0), eta0=1.5, beta=1.25)
    >>> ds = slipfast.atlas(hopper, beta=[1.0, 1.25], v=[4.0, 5.0], n_max=500, progress=False)
    >>> ds.gaits.dims, ds.gaits.values.tolist()
    (('beta', 'v'), [[2, 2], [2, 2]])

    """
    plan, attrs = make_plan(
        hopper, axes, delta0, stance, (n_max, tol, full, grid, max_gaits), v0,
        (rtol, atol, max_steps, method), n_threads,
    )  # fmt: skip
    progress_flag(progress)
    client = _cluster.resolve(client)
    threads = thread_count(n_threads)
    if store is None:
        fits_in_memory(plan)
    target = None if store is None else Target.open(os.fspath(store), plan, attrs)
    if target is not None and target.complete():
        return target.dataset()
    if target is not None:
        tile = target.tile
    else:
        tile = tile_shape(plan.shape, pilot(plan), workers(client, threads))
    tiles = tiles_of(plan.shape, tile)
    marked = np.zeros(len(tiles), dtype=bool) if target is None else target.marked()
    todo = [i for i in range(len(tiles)) if not marked[i]]
    weight = 1.0 + plan.core[1] * (1.0 if plan.core[3] else 0.1)
    update = progress_callback(progress, math.prod(plan.shape), weight=weight)
    result = None if target is not None else empty(plan.shape, plan.max_gaits)
    pending = set(todo)
    done = sum(points(t) for i, t in enumerate(tiles) if i not in pending)

    def keep(i: int, part: dict[str, npt.NDArray[Any]]) -> None:
        nonlocal done
        if target is not None:
            target.write(i, tiles[i], part)
        else:
            assert result is not None
            for name, arr in part.items():
                result[name][tiles[i]] = arr
        done += points(tiles[i])
        if update is not None:
            update(done)

    if client is None:
        run_here(plan, tiles, todo, threads, keep)
    else:
        run_on(client, plan, tiles, todo, keep)
    if target is not None:
        return target.dataset()
    assert result is not None
    return dataset(plan, result, attrs)


def fits_in_memory(plan: Plan) -> None:
    """Refuse an atlas held in memory that would take much of the machine's RAM.

    Past :data:`MEMORY_FRACTION` of it, the atlas belongs in a ``store``.
    """
    per_point = sum(
        np.dtype(dtype).itemsize * (plan.max_gaits if name in GAIT_VARIABLES else 1)
        for name, (dtype, _) in VARIABLES.items()
    )
    need = per_point * math.prod(plan.shape)
    try:
        ram = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    except (ValueError, OSError, AttributeError):
        return
    if need > MEMORY_FRACTION * ram:
        raise InvalidParameterError(
            f"an atlas of {math.prod(plan.shape):,} points needs {need / 2**30:.1f} GiB in memory, "
            f"more than half of this machine's {ram / 2**30:.1f} GiB: give store='atlas.zarr' "
            "to write it to disk tile by tile"
        )


def points(tile: tuple[slice, ...]) -> int:
    """The grid points of a tile."""
    return math.prod(s.stop - s.start for s in tile)


def workers(client: Any, threads: int | None) -> int:
    """The threads the tiles are spread over."""
    if client is not None:
        return sum(client.nthreads().values())
    return threads or os.cpu_count() or 1


def pilot(plan: Plan) -> float:
    """Seconds per grid point, timed here on the first hopper by :func:`slipfast._cluster.pilot`."""
    first = plan.hopper_at(tuple(0 for _ in plan.shape[:-1]))
    d0 = 0.5 * first.beta if plan.delta0 is None else plan.delta0
    speeds = plan.values[-1]
    args = (_cluster.Points(speeds), _cluster.Points(np.full(speeds.size, d0)), *plan.core)
    _, per_point = _cluster.pilot(first, "atlas", args, plan.fields, speeds.size)
    return per_point


def run_here(
    plan: Plan,
    tiles: list[tuple[slice, ...]],
    todo: list[int],
    threads: int | None,
    keep: Callable[[int, dict[str, npt.NDArray[Any]]], None],
) -> None:
    """The tiles on this machine's threads (the core releases the GIL), kept as they end."""
    width = threads or os.cpu_count() or 1
    pool = ThreadPoolExecutor(max_workers=width)
    running: dict[Future[dict[str, npt.NDArray[Any]]], int] = {}
    queue = list(reversed(todo))
    try:
        while queue or running:
            while queue and len(running) < 2 * width:
                i = queue.pop()
                running[pool.submit(tile_task, plan, tiles[i])] = i
            finished, _ = wait(list(running), timeout=0.1, return_when=FIRST_COMPLETED)
            for f in finished:
                keep(running.pop(f), f.result())
    finally:
        # On Ctrl-C the queued tiles are dropped; the ones running end within seconds.
        pool.shutdown(wait=False, cancel_futures=True)


def run_on(
    client: Any,
    plan: Plan,
    tiles: list[tuple[slice, ...]],
    todo: list[int],
    keep: Callable[[int, dict[str, npt.NDArray[Any]]], None],
) -> None:
    """The tiles on the cluster's workers, kept as they end."""
    _cluster.sendable(plan.base)
    [remote] = client.scatter([plan], broadcast=True, hash=False)
    futures = [client.submit(tile_task, remote, tiles[i], pure=False) for i in todo]
    _cluster.gather(client, futures, lambda k, part: keep(todo[k], part))


def make_plan(
    hopper: Any,
    axes: Mapping[str, npt.ArrayLike],
    delta0: Any,
    stance: Any,
    rule: tuple[Any, Any, Any, Any, Any],
    v0: Any,
    settings: tuple[Any, Any, Any, Any],
    n_threads: Any,
) -> tuple[Plan, dict[str, Any]]:
    """Everything an atlas computes, checked before anything is computed."""
    if not isinstance(hopper, Hopper):
        raise TypeError(f"hopper must be a slipfast.Hopper; got {type(hopper).__name__}")
    if hopper.pitching:
        raise InvalidParameterError(
            "an atlas of the pitching map (d > 0) is not available; use a point mass (d = 0)"
        )
    if "v" not in axes:
        raise InvalidParameterError("the grid needs the speeds: give v=[...]")
    n_max, tol, full, grid, max_gaits = rule
    stance = stance_of(hopper, stance)
    n_max = size_int("n_max", n_max, 2, MAX_ITERATIONS)
    tol_f = real_parameter("tol", tol)
    full = flag("full", full)
    grid_n = search_grid(stance, grid)
    max_gaits = size_int("max_gaits", max_gaits, 1, core_max_gaits())
    opts = options(stance, settings, n_threads)
    groups = [n for n in axes if n in GROUPS]
    base = group_hopper(hopper, groups, v0)
    allowed = groups_allowed(base) if groups else parameter_names(base)
    values: dict[str, npt.NDArray[np.float64]] = {}
    for name, given in axes.items():
        name = text("axis", name)
        if name not in allowed:
            raise InvalidParameterError(
                f"the grid's axes must be among {', '.join(repr(n) for n in allowed)} for "
                f"this hopper; got {name!r}"
            )
        arr = np.atleast_1d(float_array(name, given))
        if arr.ndim != 1 or arr.size == 0 or not np.all(np.isfinite(arr)):
            raise InvalidParameterError(
                f"{name} must be a non-empty one-dimensional array of finite values"
            )
        values[name] = arr
    names = tuple(n for n in values if n != "v")
    total = math.prod(a.size for a in values.values())
    if total > MAX_POINTS:
        raise InvalidParameterError(f"the grid must have at most 1e11 points; got {total}")
    # Each value checked with the others at their first: a bad one raises here, not mid-way.
    first = {n: float(values[n][0]) for n in names}
    for n in names:
        for x in np.unique(values[n]):
            with_values(base, {**first, n: float(x)})
    v = values["v"]
    if np.any(v <= 0.0):
        raise InvalidParameterError(f"v must be > 0; got {show(float(v[v <= 0.0][0]))}")
    d0 = None if delta0 is None else real_parameter("delta0", delta0)
    plan = Plan(
        base=base,
        names=(*names, "v"),
        values=(*(values[n] for n in names), v),
        delta0=d0,
        core=(grid_n, n_max, tol_f, full),
        fields=_cluster.options_fields(opts),
        max_gaits=max_gaits,
    )
    attrs: dict[str, Any] = hopper_attrs(base, opts.stance, settings_of(opts))
    attrs.update(n_max=n_max, tol=tol_f, full=int(full), grid=grid_n)
    attrs["delta0"] = "beta/2" if d0 is None else d0
    if groups:
        attrs["v0"] = float("nan") if v0 is None else float(v0)
    attrs["order"] = " ".join(values)  # the user's order of the dimensions
    return plan, attrs


def group_hopper(hopper: Hopper, groups: list[str], v0: Any) -> Hopper:
    """The hopper the groups apply to.

    That is ``hopper`` if there are no groups or it is nondimensional already, else its unit
    hopper at ``v0``.
    """
    if not groups:
        if v0 is not None:
            raise InvalidParameterError("v0 is for an atlas over the groups (k_tilde, ...)")
        return hopper
    if hopper.units == "nondimensional":
        if v0 is not None:
            raise InvalidParameterError("v0 must not be given for a nondimensional hopper")
        return hopper
    if v0 is None:
        raise InvalidParameterError(
            f"an atlas over {', '.join(groups)} needs v0, the characteristic speed of the "
            "groups (or a nondimensional hopper: Hopper.from_groups)"
        )
    return hopper.groups(v0).hopper()


def groups_allowed(base: Hopper) -> tuple[str, ...]:
    """The axes of an atlas over the groups."""
    stiffness = "k_tilde" if isinstance(base.spring, LinearSpring) else "c_tilde"
    if not isinstance(base.spring, LinearSpring | AirSpring | AirSpringLLS):
        raise InvalidParameterError(
            "the groups k_tilde, c_tilde, g_tilde belong to the paper's spring laws"
        )
    return ("v", stiffness, "g_tilde", "beta")


UNITS_SI = {"v": "m/s", "beta": "rad", "eta0": "m", "m": "kg", "g": "m/s^2", "k": "N/m", "c": "J"}


def coordinate_attrs(name: str, nondimensional: bool) -> dict[str, str]:
    """Units and a long name of a grid axis."""
    if name in GROUPS:
        return {"units": "1", "long_name": name.replace("_tilde", "~")}
    if nondimensional:
        return {"units": "1" if name != "beta" else "rad"}
    return {"units": UNITS_SI[name]} if name in UNITS_SI else {}


def dataset(plan: Plan, values: dict[str, npt.NDArray[Any]], attrs: dict[str, Any]) -> Any:
    """The atlas as an ``xarray.Dataset`` in the user's order of dimensions."""
    import xarray

    internal = plan.names
    ds = xarray.Dataset(
        {
            name: ((*internal, "gait") if arr.ndim > len(internal) else internal, arr)
            for name, arr in values.items()
        },
        coords={n: (n, vals) for n, vals in zip(internal, plan.values, strict=True)},
        attrs=attrs,
    )
    return finish(ds, plan, attrs)


def finish(ds: Any, plan: Plan, attrs: Mapping[str, Any]) -> Any:
    """Names, units and the user's order of an atlas's Dataset."""
    nondimensional = plan.base.units == "nondimensional"
    for n in plan.names:
        ds[n].attrs.update(coordinate_attrs(n, nondimensional))
    long = {
        "gaits": "period-1 gaits found",
        "delta": "touchdown angle of the gait",
        "multiplier": "stability multiplier of the gait (2.24)",
        "stable": "gait stable (|multiplier| < 1)",
        "search_status": "status of the gait search (0: found all)",
        "gap_open": "gap open (1), closed (0), undecided (-1)",
        "exponent": "Lyapunov exponent (3.1)",
        "iterations": "iterations K summed",
        "status": "status of the orbit",
    }
    for name, text_ in long.items():
        ds[name].attrs["long_name"] = text_
    ds["delta"].attrs["units"] = "rad"
    order = str(attrs["order"]).split()
    return ds.transpose(*order, "gait")


class Target:
    """An atlas's Zarr store: its arrays, the tile shape, and which tiles are done."""

    def __init__(self, path: str, plan: Plan, group: Any, tile: tuple[int, ...]) -> None:
        self.path = path
        self.plan = plan
        self.group = group
        self.tile = tile
        self.marks = group["tile_done"]

    @classmethod
    def open(cls, path: str, plan: Plan, attrs: Mapping[str, Any]) -> Target:
        """The store at ``path``: created for this atlas, or opened to resume it."""
        zarr = zarr_module()
        key = fingerprint(plan, attrs)
        if os.path.exists(path):
            try:
                group = zarr.open_group(path, mode="r+")
                held = group.attrs.get("slipfast_atlas")
            except Exception:
                held = None
            if held != key:
                raise InvalidParameterError(
                    f"store {path!r} holds another atlas (or none): give a new path, or the "
                    "same hopper, grid and settings to resume it"
                )
            tile = tuple(int(t) for t in group.attrs["slipfast_tile"])
            return cls(path, plan, group, tile)
        tile = tile_shape(plan.shape, pilot(plan), os.cpu_count() or 1)
        cls.create(path, plan, attrs, tile)
        group = zarr.open_group(path, mode="r+")
        group.attrs["slipfast_atlas"] = key
        group.attrs["slipfast_tile"] = list(tile)
        return cls(path, plan, group, tile)

    @staticmethod
    def create(path: str, plan: Plan, attrs: Mapping[str, Any], tile: tuple[int, ...]) -> None:
        """Write the store's layout (coordinates and empty variables, chunked by tile)."""
        import xarray

        from slipfast._lazy import dask_array

        da = dask_array()
        internal = plan.names
        data = {}
        for name, (dtype, fill) in VARIABLES.items():
            gait = name in GAIT_VARIABLES
            shape = plan.shape + ((plan.max_gaits,) if gait else ())
            chunks = tile + ((plan.max_gaits,) if gait else ())
            dims = (*internal, "gait") if gait else internal
            data[name] = (dims, da.full(shape, fill, dtype=dtype, chunks=chunks))
        ds = xarray.Dataset(
            data,
            coords={n: (n, v) for n, v in zip(internal, plan.values, strict=True)},
            attrs={k: v for k, v in attrs.items()},
        )
        n_tiles = len(tiles_of(plan.shape, tile))
        ds["tile_done"] = (("tile",), np.zeros(n_tiles, dtype=np.int8))
        encoding = {name: {"fill_value": fill} for name, (_, fill) in VARIABLES.items()}
        # The dask variables' layout only; the coordinates and the marks are written now.
        ds.to_zarr(path, mode="w-", compute=False, encoding=encoding, consolidated=False)

    def marked(self) -> npt.NDArray[np.bool_]:
        """Which tiles are done, read at once."""
        return np.asarray(self.marks[:] == 1)

    def complete(self) -> bool:
        return bool(np.all(self.marked()))

    def write(self, i: int, tile: tuple[slice, ...], part: dict[str, npt.NDArray[Any]]) -> None:
        """Write a finished tile: its values first, then its mark.

        An interruption between them leaves the tile to compute again, never marked done
        without its values.
        """
        for name, arr in part.items():
            self.group[name][tile + (slice(None),) * (arr.ndim - len(tile))] = arr
        self.marks[i] = 1

    def dataset(self) -> Any:
        import xarray

        ds = xarray.open_zarr(self.path, consolidated=False).drop_vars("tile_done")
        for key in ("slipfast_atlas", "slipfast_tile"):
            ds.attrs.pop(key, None)
        return finish(ds, self.plan, ds.attrs)


def fingerprint(plan: Plan, attrs: Mapping[str, Any]) -> str:
    """What identifies an atlas: the hopper, the grid and the settings."""
    import hashlib

    h = hashlib.sha256()
    h.update(repr(plan.base).encode())
    h.update(
        repr((plan.names, plan.delta0, plan.core, plan.fields, plan.max_gaits, FORMAT)).encode()
    )
    for v in plan.values:
        h.update(np.ascontiguousarray(v, dtype=np.float64).tobytes())
    h.update(repr(sorted((k, str(v)) for k, v in attrs.items())).encode())
    return h.hexdigest()


def zarr_module() -> Any:
    """``zarr``, with dask (which writes the store's layout), else an ImportError.

    The error names the extra that brings them.
    """
    try:
        import dask.array  # noqa: F401
        import zarr
    except ImportError:
        raise ImportError(f"atlas(store=...) needs zarr and dask: {_cluster.EXTRA}") from None
    return zarr


__all__ = ["atlas"]
