"""Accuracy of the exact maps at slipfast's default tolerances, against SciPy DOP853 at 1e-13.

Run from the repository root after installing slipfast (``pip install .``)::

    python benches/accuracy_exact_vs_dop853.py [--points 200] [--markdown]

Random hoppers and touchdown states (linear and air springs; the point mass, d = 0, and the
pitching body, d > 0, with both leg-placement protocols), mapped once by slipfast with its
default tolerances (rtol 1e-10, atol 1e-12) for both methods and by the SciPy DOP853 references
of ``tests/reference`` at rtol = atol = 1e-13. Reported: over the points where both give a
defined step, the largest and median errors of the next touchdown state (v relative to v).
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

import slipfast
from reference import scipy_gravity, scipy_pitch

LAWS = {"linear": slipfast.LinearSpring, "air": slipfast.AirSpring}
REF = {"rtol": 1e-13, "atol": 1e-13}


def draw(rng: np.random.Generator, pitching: bool) -> tuple[tuple, tuple]:
    law = str(rng.choice(list(LAWS)))
    p = 10 ** rng.uniform(1.5, 3.3) if law == "linear" else 10 ** rng.uniform(0.7, 2.5)
    m = 10 ** rng.uniform(-0.3, 1.0)
    eta0 = rng.uniform(0.6, 1.8)
    beta = rng.uniform(0.8, 1.4)
    g = 9.81
    d = rng.uniform(0.005, 0.15) * eta0 if pitching else 0.0
    inertia = rng.uniform(0.005, 0.1) * m * eta0**2 if pitching else None
    protocol = str(rng.choice(["inertial", "body"])) if pitching else "inertial"
    v = rng.uniform(2.0, 10.0) * math.sqrt(eta0)
    delta = beta - math.pi / 2 + rng.uniform(0.1, 0.9) * math.pi / 2
    theta = rng.uniform(-0.1, 0.1) if pitching else 0.0
    omega = rng.uniform(-1.0, 1.0) if pitching else 0.0
    return (law, p * m, m, eta0, beta, g, d, inertia, protocol), (v, delta, theta, omega)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--points", type=int, default=200, help="points per kind of map")
    parser.add_argument("--markdown", action="store_true")
    args = parser.parse_args()
    rng = np.random.default_rng(2027)
    rows = []
    for pitching in (False, True):
        errs: dict[str, list[list[float]]] = {"dop853": [], "dopri5": []}
        evals: dict[str, list[float]] = {"dop853": [], "dopri5": []}
        n_ok = 0
        while n_ok < args.points:
            (law, p, m, eta0, beta, g, d, inertia, protocol), state = draw(rng, pitching)
            v, delta, theta, omega = state
            hopper = slipfast.Hopper(LAWS[law](p), m=m, eta0=eta0, beta=beta, g=g, d=d,
                                     inertia=inertia, protocol=protocol)  # fmt: skip
            if pitching:
                ref = scipy_pitch.return_map(law, p, m, eta0, beta, g, d, inertia, protocol,
                                             *state, **REF)  # fmt: skip
                want = [ref["v"], ref["delta"], ref["theta"], ref["omega"]]
            else:
                ref = scipy_gravity.return_map(law, p, m, eta0, beta, g, v, delta, **REF)
                want = [ref["v"], ref["delta"]]
            if ref["status"] != 0:
                continue
            results = {}
            for method in errs:
                args_ = (v, delta, theta, omega) if pitching else (v, delta)
                r = hopper.return_map(*args_, stance="gravity", method=method)
                if r.status != slipfast.Status.OK:
                    break
                got = [r.v, r.delta, r.theta, r.omega] if pitching else [r.v, r.delta]
                e = [abs(a - b) for a, b in zip(got, want, strict=True)]
                e[0] /= v
                results[method] = (e, float(r.evaluations))
            if len(results) != len(errs):
                continue  # a threshold case (status differs at rounding level)
            n_ok += 1
            for method, (e, ev) in results.items():
                errs[method].append(e)
                evals[method].append(ev)
        for method, e in errs.items():
            a = np.array(e)
            names = ["v/v", "δ", "θ", "θ̇"][: a.shape[1]]
            cells = [f"{np.max(a[:, i]):.1e} / {np.median(a[:, i]):.1e}" for i in range(len(names))]
            kind = "d > 0 (both protocols)" if pitching else "d = 0"
            rows.append((kind, method, str(n_ok), *cells, f"{np.mean(evals[method]):.0f}"))
    header = ("map", "method", "points", "v error / v (max / median)", "δ (rad)", "θ (rad)",
              "θ̇ (rad/s)", "mean evaluations")  # fmt: skip
    rows = [r if len(r) == len(header) else (*r[:5], "–", "–", r[5]) for r in rows]
    if args.markdown:
        print("| " + " | ".join(header) + " |")
        print("|" + "---|" * len(header))
        for r in rows:
            print("| " + " | ".join(r) + " |")
    else:
        for r in rows:
            print("  ".join(r))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
