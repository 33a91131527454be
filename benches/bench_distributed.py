"""Local (rayon) against a dask.distributed LocalCluster, side by side in one run.

Run from the repository root after ``pip install '.[distributed]'``::

    python benches/bench_distributed.py [--workers 2] [--repeats 3] [--markdown] [--json PATH]

* A 10⁶-point batch of the exact map (stance integrated with gravity, Figure 4's hopper,
  k = 100, η0 = 1.5, β = 1, random v ∈ [5, 9] and δ across the touchdown range) with its
  Jacobian.
* A 200-speed × 10⁴-iteration Lyapunov sweep (``full=True``) with gravity in stance (section
  3.2.1's c/m = 0.03839, η0 = 0.17, v̄ ∈ [1.6, 1.697], from the stable gait at 1.65), and one
  gravity-free over Figure 12's window.
* The per-chunk overhead: 400 chunks of one point each, the wall time per chunk.

Each row runs locally on all cores (``n_threads=None``) and on a LocalCluster of ``--workers``
processes of one thread, alternately, ``--repeats`` times; the table gives the medians and the
ratio cluster / local (the scheduling overhead: 1 means none). The cluster is started before
the clock starts, and every cluster run is checked bit for bit against the local one.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

import slipfast
from bench_json import Results
from slipfast import _cluster
from slipfast.distributed import local_cluster


def median_pair(
    call: Callable[[Any], Any], client: Any, repeats: int
) -> tuple[float, float, Any, Any]:
    """Medians of ``call(None)`` and ``call(client)``, run alternately, and their last results."""
    t_local, t_cluster = [], []
    a = b = None
    for _ in range(repeats):
        t0 = time.perf_counter()
        a = call(None)
        t1 = time.perf_counter()
        b = call(client)
        t2 = time.perf_counter()
        t_local.append(t1 - t0)
        t_cluster.append(t2 - t1)
    return statistics.median(t_local), statistics.median(t_cluster), a, b


def identical(a: Any, b: Any, names: tuple[str, ...]) -> bool:
    return all(
        np.array_equal(np.asarray(getattr(a, n)), np.asarray(getattr(b, n)), equal_nan=True)
        for n in names
    )


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--points", type=int, default=1_000_000)
    parser.add_argument("--markdown", action="store_true")
    parser.add_argument("--json", metavar="PATH")
    args = parser.parse_args()

    fig4 = slipfast.Hopper(slipfast.LinearSpring(100.0), eta0=1.5, beta=1.0)
    rng = np.random.default_rng(0)
    lo, hi = fig4.touchdown_range
    v = rng.uniform(5.0, 9.0, args.points)
    d = rng.uniform(lo, hi, args.points)
    grav = slipfast.Hopper(slipfast.AirSpring(0.03839), eta0=0.17, beta=0.961)
    fig12 = slipfast.Hopper(slipfast.AirSpring(0.01839), eta0=0.173, beta=0.961)
    speeds = np.linspace(1.6, 1.697, 200)
    # Orbits from the stable gait at 1.65, as bench_analysis.py's sweep (from β/2 they stumble).
    d0 = float(grav.fixed_points(1.65, stance="gravity").delta[0])
    speeds12 = np.linspace(1.515, 1.7162, 200)

    rows: list[tuple[str, float, float, bool]] = []
    out = Results()
    client = local_cluster(args.workers, dashboard=False, quiet=True)
    try:
        client.wait_for_workers(args.workers)
        # Warm the workers (imports, the first core call) off the clock.
        fig4.return_map(v[:20_000], d[:20_000], stance="gravity", client=client)

        cases: list[tuple[str, Callable[..., Any], tuple[str, ...]]] = [
            (
                f"exact map + Jacobian, {args.points:,} points",
                lambda c: fig4.return_map(v, d, stance="gravity", derivative=True, client=c),
                ("delta", "jacobian", "status"),
            ),
            (
                "Lyapunov, 200 speeds × 10⁴ iterations, gravity in stance",
                lambda c: grav.lyapunov(
                    speeds,
                    delta0=d0,
                    n_max=10_000,
                    full=True,
                    stance="gravity",
                    progress=False,
                    client=c,
                ),
                ("exponent", "iterations", "status"),
            ),
            (
                "Lyapunov, 200 speeds × 10⁴ iterations, gravity-free",
                lambda c: fig12.lyapunov(
                    speeds12, n_max=10_000, full=True, progress=False, client=c
                ),
                ("exponent", "iterations", "status"),
            ),
        ]
        for name, call, fields in cases:
            t_l, t_c, a, b = median_pair(call, client, args.repeats)
            same = identical(a, b, fields)
            rows.append((name, t_l, t_c, same))
            out.add(f"{name}, local", t_l)
            out.add(f"{name}, cluster", t_c)
            print(f"{name}: local {t_l:.2f} s, cluster {t_c:.2f} s, ratio {t_c / t_l:.3f}"
                  f"{'' if same else ', NOT IDENTICAL'}", file=sys.stderr)  # fmt: skip

        # Per-chunk overhead: chunks of one point of the gravity-free map.
        n_chunks = 400
        small = np.full(n_chunks + 1, 5.0)
        saved = (_cluster.PILOT_SECONDS, _cluster.chunk_size)
        _cluster.PILOT_SECONDS = 0.0
        _cluster.chunk_size = lambda per_point, remaining, threads: 1
        try:
            times = []
            for _ in range(args.repeats):
                t0 = time.perf_counter()
                fig12.return_map(small, 0.5, client=client)
                times.append(time.perf_counter() - t0)
        finally:
            _cluster.PILOT_SECONDS, _cluster.chunk_size = saved
        per_chunk = statistics.median(times) / n_chunks
        out.add("per-chunk overhead", per_chunk)
    finally:
        client.close()

    if args.markdown:
        print(f"LocalCluster of {args.workers} worker processes × 1 thread against local "
              f"rayon on all cores; medians of {args.repeats}.\n")  # fmt: skip
        print("| sweep | local | cluster | cluster / local | bit-identical |")
        print("|---|---:|---:|---:|---|")
        for name, t_l, t_c, same in rows:
            print(f"| {name} | {t_l:.2f} s | {t_c:.2f} s | {t_c / t_l:.3f} | "
                  f"{'yes' if same else 'NO'} |")  # fmt: skip
        print(f"\nPer-chunk overhead ({n_chunks} chunks of one point, {args.workers} "
              f"workers): {per_chunk * 1e3:.2f} ms of wall time per chunk.")  # fmt: skip
    out.write(args.json)
    return 0 if all(r[3] for r in rows) else 1


if __name__ == "__main__":
    sys.exit(main())
