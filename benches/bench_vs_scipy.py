"""Side-by-side benchmark: slipfast against the plain SciPy reference, in one process.

Run from the repository root after installing slipfast (``pip install .``)::

    python benches/bench_vs_scipy.py [--repeats 7] [--markdown] [--json PATH]

Both implementations evaluate the same random points of the gravity-free map (Figure 7's
hopper: k = 100, m = 1, η0 = 1.5, β = 1.25). Each timing is the median of ``--repeats`` runs;
the ratio column is SciPy's time per evaluation over slipfast's, measured side by side so that
machine noise affects both alike. ``--json PATH`` also writes the times per evaluation in seconds
by name (see ``bench_json.py``).
"""

from __future__ import annotations

import argparse
import math
import statistics
import sys
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

import slipfast
from bench_json import Results
from reference import scipy_map

K, M, ETA0, BETA, G = 100.0, 1.0, 1.5, 1.25, 9.81


def median_time(fn: Callable[[], object], repeats: int) -> float:
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument("--ref-points", type=int, default=400, help="points for SciPy")
    parser.add_argument("--markdown", action="store_true", help="print a Markdown table")
    parser.add_argument("--json", metavar="PATH", help="also write the times to PATH as JSON")
    args = parser.parse_args()

    hopper = slipfast.Hopper(slipfast.LinearSpring(K), m=M, eta0=ETA0, beta=BETA, g=G)
    rng = np.random.default_rng(2026)
    n_ref = args.ref_points
    v_ref = rng.uniform(3.0, 8.0, n_ref)
    d_ref = rng.uniform(BETA - math.pi / 2 + 1e-3, BETA - 1e-3, n_ref)
    n_big = 1_000_000
    v_big = rng.uniform(3.0, 8.0, n_big)
    d_big = rng.uniform(BETA - math.pi / 2 + 1e-3, BETA - 1e-3, n_big)

    def ref_sweep() -> None:
        for v, d in zip(v_ref, d_ref, strict=True):
            scipy_map.sweep_angle("linear", K, M, ETA0, BETA, float(v), float(d))

    def ref_map() -> None:
        for v, d in zip(v_ref, d_ref, strict=True):
            scipy_map.return_map("linear", K, M, ETA0, BETA, G, float(v), float(d))

    def sf_scalar_sweep() -> None:
        for v, d in zip(v_ref, d_ref, strict=True):
            hopper.sweep_angle(float(v), float(d))

    rows = []

    def row(name: str, ref_s: float, n_ref_: int, ours_s: float, n_ours: int) -> None:
        ref_each = ref_s / n_ref_
        ours_each = ours_s / n_ours
        rows.append((name, ref_each, ours_each, ref_each / ours_each))

    # Interleave the two implementations in every repeat, so noise hits both.
    t_ref_sweep = median_time(ref_sweep, args.repeats)
    t_sf_sweep1 = median_time(lambda: hopper.sweep_angle(v_big, d_big, n_threads=1), args.repeats)
    t_sf_sweep = median_time(lambda: hopper.sweep_angle(v_big, d_big), args.repeats)
    t_sf_scalar = median_time(sf_scalar_sweep, args.repeats)
    t_ref_map = median_time(ref_map, args.repeats)
    t_sf_map1 = median_time(lambda: hopper.return_map(v_big, d_big, n_threads=1), args.repeats)
    t_sf_map = median_time(lambda: hopper.return_map(v_big, d_big), args.repeats)
    t_sf_mapd = median_time(lambda: hopper.return_map(v_big, d_big, derivative=True), args.repeats)

    row("sweep_angle, 10^6-point array, 1 thread", t_ref_sweep, n_ref, t_sf_sweep1, n_big)
    row("sweep_angle, 10^6-point array, all threads", t_ref_sweep, n_ref, t_sf_sweep, n_big)
    row("sweep_angle, one Python call per point", t_ref_sweep, n_ref, t_sf_scalar, n_ref)
    row("return_map, 10^6-point array, 1 thread", t_ref_map, n_ref, t_sf_map1, n_big)
    row("return_map, 10^6-point array, all threads", t_ref_map, n_ref, t_sf_map, n_big)
    row("return_map + exact derivatives, 10^6, all threads", t_ref_map, n_ref, t_sf_mapd, n_big)

    print(
        f"slipfast {slipfast.__version__}; median of {args.repeats} runs; "
        f"SciPy reference over {n_ref} points, slipfast arrays of {n_big:,} points"
    )
    print(
        f"return_map over 10^6 points from Python: {t_sf_map:.3f} s (all threads), "
        f"{t_sf_map1:.3f} s (1 thread)"
    )
    if args.markdown:
        print("\n| benchmark | SciPy reference per eval | slipfast per eval | ratio |")
        print("|---|---:|---:|---:|")
        for name, r, o, q in rows:
            print(f"| {name} | {r * 1e6:.1f} µs | {o * 1e9:.0f} ns | {q:,.0f}× |")
    else:
        print(f"\n{'benchmark':52} {'SciPy/eval':>12} {'slipfast/eval':>14} {'ratio':>9}")
        for name, r, o, q in rows:
            print(f"{name:52} {r * 1e6:10.1f}µs {o * 1e9:12.0f}ns {q:8,.0f}×")
    out = Results()
    out.add("SciPy reference sweep_angle, per eval", t_ref_sweep / n_ref, reference=True)
    out.add("SciPy reference return_map, per eval", t_ref_map / n_ref, reference=True)
    for name, _, o, _ in rows:
        out.add(f"{name}, per eval", o)
    out.write(args.json)
    return 0


if __name__ == "__main__":
    sys.exit(main())
