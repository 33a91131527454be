"""One batch call of the core, run here or split into chunks on a ``dask.distributed`` cluster.

Every sweep of :class:`slipfast.Hopper` ends in one call of its core over flat arrays of
points (``Points``), with scalar settings beside them. :func:`run` makes that call here, as
it always has, or, given a client, times a small pilot of it here, cuts the rest into chunks
of at least :data:`CHUNK_SECONDS` of work, has the workers compute them (one core thread
each: the workers' processes are the parallelism), and joins the chunks' results in order.
Each point's result depends on that point alone, so the joined result is bit for bit the
local one, whatever the chunks and the workers.

Nothing here holds global state: the client is the caller's (or dask's current default).
"""

from __future__ import annotations

import itertools
import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from slipfast import _core as _ext
from slipfast._progress import progress_callback
from slipfast.exceptions import InvalidParameterError

EXTRA = "pip install 'slipfast[distributed]'"
"""What brings dask.distributed."""

CHUNK_SECONDS = 0.2
"""The least work in one chunk, measured by the pilot: less and the scheduler's overhead
(a few ms a task) shows."""

CHUNK_SECONDS_MAX = 5.0
"""The most work in one chunk, so that a cancelled sweep stops soon and a lost worker costs
little to recompute."""

CHUNKS_PER_THREAD = 4
"""Chunks per worker thread when the work allows, so that uneven chunks balance."""

PILOT_SECONDS = 0.05
"""The pilot grows until its points took this long here."""


@dataclass(frozen=True)
class Points:
    """One value per point of a batch (an array, or a list): the argument the chunks split."""

    values: npt.NDArray[Any] | list[Any]


def distributed_module() -> Any:
    """``distributed``, or an ImportError naming the extra that brings it."""
    try:
        import distributed
    except ImportError:
        raise ImportError(
            f"client= needs dask.distributed, which is not installed: {EXTRA}"
        ) from None
    return distributed


def resolve(client: Any) -> Any:
    """The client a sweep runs on, or None to run here.

    ``None`` runs here; ``"auto"`` uses dask's current default client if there is one
    (``distributed.get_client()``), else runs here; a ``distributed.Client`` is used as it is.
    Anything but None needs dask.distributed installed.
    """
    if client is None:
        return None
    distributed = distributed_module()
    if isinstance(client, str):
        if client != "auto":
            raise InvalidParameterError(
                f"client must be a dask.distributed.Client, 'auto' or None; got {client!r} "
                "(to connect to a scheduler, pass Client('tcp://HOST:PORT'))"
            )
        try:
            return distributed.get_client()
        except ValueError:
            return None
    if not isinstance(client, distributed.Client):
        raise TypeError(
            f"client must be a dask.distributed.Client, 'auto' or None; got {type(client).__name__}"
        )
    if client.status != "running":
        raise InvalidParameterError(f"client must be running; its status is {client.status!r}")
    return client


def run(
    client: Any,
    hopper: Any,
    method: str,
    args: Sequence[Any],
    opts: _ext.Options,
    progress: Any,
    weight: float = 1.0,
    unit: str = "pt",
) -> Any:
    """``hopper._core.<method>(*args, opts, callback)``, here or in chunks on ``client``.

    The ``Points`` among ``args`` are split; the results (arrays, tuples or dicts of them,
    lists, or None) are joined along their first axis, which must run over the points in
    order (flattened row-major where a point has several values).
    """
    client = resolve(client)
    total = points_in(args)
    if client is None or total == 0:
        here = [a.values if isinstance(a, Points) else a for a in args]
        callback = progress_callback(progress, total, weight, unit)
        return getattr(hopper._core, method)(*here, opts, callback)
    return _on_cluster(client, hopper, method, args, opts, progress, total, weight, unit)


def points_in(args: Sequence[Any]) -> int:
    """The number of points of a call: the length of its ``Points`` (all the same)."""
    sizes = {len(a.values) for a in args if isinstance(a, Points)}
    if len(sizes) != 1:
        raise AssertionError(f"a batch call needs Points of one length; got {sorted(sizes)}")
    return sizes.pop()


def options_fields(opts: _ext.Options) -> tuple[Any, ...]:
    """The constructor's arguments of ``opts`` but the threads."""
    return (opts.stance, opts.rtol, opts.atol, opts.max_steps, opts.method)


def core_options(fields: tuple[Any, ...], n_threads: int | None) -> _ext.Options:
    """The options of :func:`options_fields` on ``n_threads`` threads."""
    stance, rtol, atol, max_steps, method = fields
    return _ext.Options(stance, rtol, atol, max_steps, method, n_threads)


def chunk_task(hopper: Any, method: str, args: Sequence[Any], fields: tuple[Any, ...]) -> Any:
    """One chunk, on a worker (or here, for the pilot): the core call on one thread."""
    opts = core_options(fields, 1)
    # dask's zero-copy transfer can leave an array's buffer misaligned; the core reads aligned
    # contiguous arrays.
    here = [aligned(a.values) if isinstance(a, Points) else a for a in args]
    return getattr(hopper._core, method)(*here, opts, None)


def aligned(values: Any) -> Any:
    """An array as the core reads it: aligned and contiguous (a copy only if it is not)."""
    if isinstance(values, np.ndarray):
        return np.require(values, requirements=["C", "A"])
    return values


def sliced(args: Sequence[Any], start: int, stop: int) -> list[Any]:
    """The arguments of the points ``start:stop``."""
    return [Points(a.values[start:stop]) if isinstance(a, Points) else a for a in args]


def join(parts: list[Any]) -> Any:
    """The chunks' results as one: concatenated along the first axis, leaf by leaf.

    A constant that every chunk returns (the state's dimension) is kept once.
    """
    first = parts[0]
    if first is None:
        return None
    if isinstance(first, np.ndarray):
        return np.concatenate(parts)
    if isinstance(first, tuple):
        return tuple(join([p[i] for p in parts]) for i in range(len(first)))
    if isinstance(first, dict):
        return {k: join([p[k] for p in parts]) for k in first}
    if isinstance(first, list):
        return [x for p in parts for x in p]
    if isinstance(first, int | float | str) and all(p == first for p in parts):
        return first  # a constant of the call, such as the state's dimension
    raise TypeError(f"cannot join chunk results of type {type(first).__name__}")


def chunk_size(per_point: float, remaining: int, threads: int) -> int:
    """Points per chunk: enough chunks to balance the threads, within bounds.

    Each chunk holds at least :data:`CHUNK_SECONDS` and at most :data:`CHUNK_SECONDS_MAX` of
    work at ``per_point`` seconds a point.
    """
    work = per_point * remaining
    seconds = min(max(work / (CHUNKS_PER_THREAD * max(threads, 1)), CHUNK_SECONDS),
                  CHUNK_SECONDS_MAX)  # fmt: skip
    return max(1, min(remaining, math.ceil(seconds / max(per_point, 1e-12))))


def pilot(
    hopper: Any, method: str, args: Sequence[Any], fields: tuple[Any, ...], total: int
) -> tuple[Any, float]:
    """Time samples of the points here until they took :data:`PILOT_SECONDS`.

    Returns (the result of all the points, or None, seconds per point). Each sample is spread
    evenly over the batch, so that a batch whose first points are cheap (orbits that stumble
    at once) and whose later ones are dear is not misjudged, and the next sample is sized by
    the cost measured so far. A batch of less work than the pilot is computed whole, here,
    and its result returned. The pilot also refuses bad input before anything is submitted:
    it raises what a local call would.
    """
    m, spent, sampled = 1, 0.0, 0
    while True:
        t0 = time.perf_counter()
        if m >= total:
            whole = chunk_task(hopper, method, args, fields)
            return whole, (spent + time.perf_counter() - t0) / (sampled + total)
        at = np.unique(np.linspace(0, total - 1, m).round().astype(np.int64))
        chunk_task(hopper, method, taken(args, at), fields)
        spent += time.perf_counter() - t0
        sampled += at.size
        if spent >= PILOT_SECONDS:
            return None, spent / sampled
        budget = (PILOT_SECONDS - spent) * sampled / max(spent, 1e-9)
        m = max(m + 1, min(4 * m, math.ceil(budget)))


def taken(args: Sequence[Any], at: npt.NDArray[np.int64]) -> list[Any]:
    """The arguments of the points ``at``."""
    return [
        Points(a.values[at] if isinstance(a.values, np.ndarray) else [a.values[i] for i in at])
        if isinstance(a, Points)
        else a
        for a in args
    ]


def _on_cluster(
    client: Any,
    hopper: Any,
    method: str,
    args: Sequence[Any],
    opts: _ext.Options,
    progress: Any,
    total: int,
    weight: float,
    unit: str,
) -> Any:
    fields = options_fields(opts)
    sendable(hopper)
    whole, per_point = pilot(hopper, method, args, fields, total)
    if whole is not None:
        return whole
    update: Callable[[int], None] | None = progress_callback(progress, total, weight, unit)
    threads = sum(client.nthreads().values())
    size = chunk_size(per_point, total, threads)
    bounds = [*range(0, total, size), total]
    done = 0
    [remote] = client.scatter([hopper], broadcast=True, hash=False)
    futures = [
        client.submit(chunk_task, remote, method, sliced(args, a, b), fields, pure=False)
        for a, b in itertools.pairwise(bounds)
    ]
    results: list[Any] = [None] * len(futures)

    def keep(i: int, result: Any) -> None:
        nonlocal done
        results[i] = result
        done += bounds[i + 1] - bounds[i]
        if update is not None:
            update(done)

    gather(client, futures, keep)
    return join(results)


def gather(client: Any, futures: list[Any], keep: Callable[[int, Any], None]) -> None:
    """``keep(i, result)`` for each of ``futures`` as it ends (i its place in the list).

    On Ctrl-C, or a task's error, every task of the list still queued or running on the
    cluster is cancelled before the exception goes on.
    """
    distributed = distributed_module()
    index = {f.key: i for i, f in enumerate(futures)}
    try:
        for future in distributed.as_completed(futures, loop=client.loop):
            keep(index[future.key], future.result())
    except BaseException:
        client.cancel(futures, force=True)
        raise


def sendable(hopper: Any) -> None:
    """Refuse, before submitting anything, a hopper that cannot be sent to the workers.

    Built-in and formula spring laws always can; a law of Python callables can when they
    pickle (cloudpickle sends lambdas and local functions by value, not a function that
    holds, say, an open file or a lock).
    """
    try:
        import cloudpickle

        cloudpickle.dumps(hopper)
    except Exception as err:
        raise InvalidParameterError(
            "this hopper cannot be sent to the cluster's workers: its spring law's Python "
            f"functions do not pickle ({type(err).__name__}: {err}); use a CustomSpring "
            "formula, or functions that pickle, or run locally (client=None)"
        ) from err
