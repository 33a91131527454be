"""``python -m slipfast``: a first look at the gravity-free return map of Figure 6(c)."""

from __future__ import annotations

import argparse
import math
import sys
import time

import numpy as np

from slipfast import Hopper, LinearSpring, Status


def _rows(text: str) -> int:
    """The table's row count: an integer from 1 to 1000."""
    try:
        n = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be an integer; got {text!r}") from None
    if not 1 <= n <= 1000:
        raise argparse.ArgumentTypeError(f"must be in [1, 1000]; got {n}")
    return n


def main(argv: list[str] | None = None) -> int:
    """Print the sweep angle and the return map P₂ of (2.20) for one hopper and speed."""
    parser = argparse.ArgumentParser(
        prog="python -m slipfast",
        description="Gravity-free SLIP return map (section 2.1) of a linear-spring hopper.",
    )
    parser.add_argument(
        "--k", type=float, default=100.0, help="stiffness k in N/m (default %(default)g)"
    )
    parser.add_argument("--m", type=float, default=1.0, help="mass m in kg (default %(default)g)")
    parser.add_argument(
        "--eta0", type=float, default=1.5, help="leg rest length η0 in m (default %(default)g)"
    )
    parser.add_argument(
        "--beta",
        type=float,
        default=1.25,
        help="touchdown leg angle β in rad (default %(default)g)",
    )
    parser.add_argument(
        "--v",
        type=float,
        default=5.0,
        help="touchdown speed v̄ in m/s (default %(default)g, Figure 6(c))",
    )
    parser.add_argument(
        "--points",
        type=_rows,
        default=12,
        help="rows of the table, 1 to 1000 (default %(default)s)",
    )
    args = parser.parse_args(argv)
    try:
        hopper = Hopper(LinearSpring(args.k), m=args.m, eta0=args.eta0, beta=args.beta)
        lo, hi = hopper.touchdown_range
        deltas = np.linspace(lo, hi, args.points + 2)[1:-1]
        res = hopper.return_map(args.v, deltas, derivative=True)
    except ValueError as err:
        parser.error(str(err))
    print(f"{hopper}, v̄ = {args.v}")
    print(f"fixed points solve Δψ = π − 2β = {math.pi - 2 * args.beta:.6f}")
    print(f"{'δ_n':>10} {'Δψ':>10} {'δ_n+1':>10} {'dδ_n+1/dδ_n':>12}  status")
    columns = [np.asarray(c) for c in (res.sweep, res.delta, res.ddelta, res.status)]
    for d, s, dn, dd, st in zip(deltas, *columns, strict=True):
        print(f"{d:10.5f} {s:10.6f} {dn:10.6f} {dd:12.5f}  {Status(int(st)).name}")
    n = 1_000_000
    rng = np.random.default_rng(0)
    v = rng.uniform(0.5 * args.v, 1.5 * args.v, n)
    d = rng.uniform(lo, hi, n)
    t0 = time.perf_counter()
    batch = hopper.return_map(v, d)
    dt = time.perf_counter() - t0
    counts = np.bincount(batch.status, minlength=len(Status))
    summary = ", ".join(f"{Status(i).name} {c}" for i, c in enumerate(counts) if c)
    print(f"\n{n:,} random points in {dt:.3f} s: {summary}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
