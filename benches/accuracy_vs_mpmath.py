"""Accuracy of slipfast's sweep angle (2.10) against a 30-digit mpmath quadrature.

Run from the repository root after installing slipfast::

    python benches/accuracy_vs_mpmath.py [--points 300] [--seed 1]

For each spring law, random hoppers and touchdowns are drawn, with a third of the touchdown angles
within 1e-12..1e-3 of an end of the range and speeds up to 20 times the linear spring's change of
type; the table gives the largest and the median absolute error in radians.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

from helpers import make_hopper
from reference import mp_sweep


def draw(rng: np.random.Generator, law: str) -> tuple[float, ...]:
    p = float(10 ** rng.uniform(-0.5, 3.5))
    m = float(10 ** rng.uniform(-0.5, 1.0))
    eta0 = float(rng.uniform(0.5, 2.0))
    beta = float(rng.uniform(0.1, math.pi / 2 - 0.1))
    scale = eta0 * math.sqrt(p / m) if law == "linear" else math.sqrt(p / m) / eta0
    v = float(scale * 10 ** rng.uniform(-1.0, 1.3))
    lo = beta - math.pi / 2
    kind = rng.integers(3)
    gap = float(10 ** rng.uniform(-12, -3))
    if kind == 0:
        delta = lo + gap
    elif kind == 1:
        delta = beta - gap
    else:
        delta = float(rng.uniform(lo, beta))
    return p, m, eta0, beta, v, delta


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--points", type=int, default=300, help="points per spring law")
    parser.add_argument("--seed", type=int, default=1)
    args = parser.parse_args()
    rng = np.random.default_rng(args.seed)
    print(
        "| spring law | points | max error (rad) | median error (rad) "
        "| worst case (p, m, η0, β, v, δ) |"
    )
    print("|---|---:|---:|---:|---|")
    for law in ["linear", "air", "air_lls"]:
        errors, worst = [], (0.0, None)
        for _ in range(args.points):
            case = draw(rng, law)
            p, m, eta0, beta, v, delta = case
            ours = make_hopper(law, p, m, eta0, beta).sweep_angle(v, delta)
            exact = float(mp_sweep.sweep_angle_mp(law, p, m, eta0, beta, v, delta, dps=30))
            err = abs(ours - exact)
            errors.append(err)
            if err >= worst[0]:
                worst = (err, case)
        case_text = ", ".join(f"{x:.6g}" for x in worst[1])
        print(
            f"| {law} | {len(errors)} | {max(errors):.2e} | {np.median(errors):.2e} | {case_text} |"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
