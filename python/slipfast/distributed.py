"""Sweeps past one machine, on ``dask.distributed``.

Every long sweep (batch :meth:`~slipfast.Hopper.return_map`, :meth:`~slipfast.Hopper.stance_map`
and :meth:`~slipfast.Hopper.sweep_angle`, :meth:`~slipfast.Hopper.lyapunov`,
:meth:`~slipfast.Hopper.basins`, :meth:`~slipfast.Hopper.orbit_diagram`, :func:`slipfast.sheet`
and :func:`slipfast.atlas`) takes ``client=``: a ``distributed.Client``, or ``"auto"`` for
dask's current client if there is one. The sweep is then timed on a small pilot here, cut into
chunks of at least 0.2 s of work, computed by the workers (the Rust core on one thread each,
with the GIL released) and joined in order into the same result object as a local call, bit
for bit. A worker lost in the middle costs only its chunks, which dask computes again.

Start with :func:`local_cluster` on one machine; on a cluster, pass a ``Client`` connected to
its scheduler (``Client("tcp://HOST:8786")``, or dask-jobqueue's ``SLURMCluster``: see the
"Scaling out" page of the docs).

Needs ``pip install 'slipfast[distributed]'``.
"""

from __future__ import annotations

import os
import sys
from typing import Any

from slipfast._cluster import EXTRA, distributed_module, resolve
from slipfast._validate import flag, size_int

WORKERS_PER_CORE = 4
"""The most worker processes :func:`local_cluster` starts per core of the machine: more only
share the cores and cost memory."""


def local_cluster(
    n_workers: int | None = None, *, dashboard: bool = True, quiet: bool = False, **kwargs: Any
) -> Any:
    """Start a ``distributed.LocalCluster`` on this machine and return a ``Client`` of it.

    The cluster has ``n_workers`` processes of one thread each (default: one per core), the
    shape the sweeps want: the Rust core runs one chunk per worker thread, and processes keep
    the workers' Python apart. Close it with ``client.close(); client.cluster.close()``, or
    use the client as a context manager (``with local_cluster() as client: ...``), which
    closes both.

    Parameters
    ----------
    n_workers : int, optional
        Worker processes, 1 to 4 per core; default one per core (``os.cpu_count()``).
    dashboard : bool, default True
        Serve dask's dashboard (on a free port); its link is printed unless ``quiet``.
    quiet : bool, default False
        Print nothing.
    **kwargs
        Passed on to ``distributed.LocalCluster`` (``memory_limit=``, ``local_directory=``,
        ...).

    Returns
    -------
    distributed.Client
        Connected to the new cluster; closing it also closes the cluster.

    Examples
    --------
    >>> import numpy as np, slipfast
    >>> from slipfast.distributed import local_cluster
    >>> hopper = slipfast.Hopper(slipfast.AirSpring(0.01839), eta0=0.173, beta=0.961)
    >>> with local_cluster(2, dashboard=False, quiet=True) as client:     # doctest: +SKIP
    ...     res = hopper.lyapunov(np.linspace(1.5, 1.72, 200), client=client)

    """
    distributed = distributed_module()
    cores = os.cpu_count() or 1
    n = cores if n_workers is None else n_workers
    n = size_int("n_workers", n, 1, WORKERS_PER_CORE * cores)
    dashboard = flag("dashboard", dashboard)
    quiet = flag("quiet", quiet)
    settings: dict[str, Any] = {
        "n_workers": n,
        "threads_per_worker": 1,
        "processes": True,
        "dashboard_address": ":0" if dashboard else None,
    }
    settings.update(kwargs)
    # A Client given no address starts a LocalCluster of these settings, and closes it when
    # it is closed.
    client = distributed.Client(**settings)
    if not quiet:
        link = client.dashboard_link if dashboard else "off"
        workers = f"{n} worker process{'es' if n > 1 else ''} of 1 thread"
        print(f"slipfast: dask LocalCluster, {workers}; dashboard: {link}", file=sys.stderr)
    return client


__all__ = ["EXTRA", "local_cluster", "resolve"]
