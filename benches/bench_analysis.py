"""Benchmarks of the analysis loops against the SciPy reference, side by side in one process.

Run from the repository root after installing slipfast (``pip install .``)::

    python benches/bench_analysis.py [--markdown] [--quick] [--json PATH]

* Figure 12's Lyapunov sweep: 1000 speeds over [1.515, 1.7162] (β = 0.961, c/m = 0.01839,
  η0 = 0.173), 10⁴ iterations each (``full=True``), gravity-free; and with gravity in stance
  for section 3.2.1's c/m = 0.03839, η0 = 0.17 over [1.6, 1.697] by the rule (3.2) ("up to
  10⁴"). The SciPy reference (the gravity-free map of
  ``tests/reference/scipy_map.py`` with a central-difference derivative, 3 maps per iteration)
  is timed on 300 iterations and extrapolated to the whole sweep, as it would take hours.
* Fixed points with multipliers at one speed: Figure 4(d)'s hopper (k = 100, β = 1) at v = 8
  with gravity in stance, and Figure 7's gravity-free.
* A 200 × 200 basin grid (Figure 13's parameters), gravity-free.

Times are medians of ``--repeats`` runs (1 for the long sweeps; a run of the fixed points is the
mean of 50 or 200 consecutive calls), on all cores. ``--json PATH`` also writes the times in
seconds by name (see ``bench_json.py``), the SciPy reference's as measured (300 iterations).
"""

from __future__ import annotations

import argparse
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

C, ETA0, BETA = 0.01839, 0.173, 0.961


def timed(fn: Callable[[], object], repeats: int, number: int = 1) -> float:
    """Median over ``repeats`` of the mean time of ``number`` consecutive calls."""
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(number):
            fn()
        times.append((time.perf_counter() - t0) / number)
    return statistics.median(times)


def reference_lyapunov(v: float, n: int) -> float:
    """The SciPy reference's λ_n with central-difference derivatives (3 maps per iteration)."""
    d, total, h = 0.5 * BETA, 0.0, 1e-7

    def p(x: float) -> float:
        return float(scipy_map.return_map("air", C, 1.0, ETA0, BETA, 9.81, v, x)["delta"])

    for _ in range(n):
        slope = (p(d + h) - p(d - h)) / (2 * h)
        total += float(np.log(abs(slope)))
        d = p(d)
    return total / n


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--markdown", action="store_true")
    parser.add_argument("--quick", action="store_true", help="skip the sweep with gravity")
    parser.add_argument("--json", metavar="PATH", help="also write the times to PATH as JSON")
    args = parser.parse_args()
    rows: list[tuple[str, str, str, str]] = []
    out = Results()
    fig12 = slipfast.Hopper(slipfast.AirSpring(C), eta0=ETA0, beta=BETA)
    speeds = np.linspace(1.515, 1.7162, 1000)

    t_free = timed(lambda: fig12.lyapunov(speeds, full=True, progress=False), 1)
    n_ref = 300
    t_ref = timed(lambda: reference_lyapunov(1.6, n_ref), 1)
    t_ref_sweep = t_ref / n_ref * 1e4 * speeds.size
    out.add("Figure 12 Lyapunov sweep, gravity-free", t_free)
    out.add(f"SciPy reference λ_n, {n_ref} iterations", t_ref, reference=True)
    rows.append(("Figure 12 Lyapunov sweep, 1000 speeds × 10⁴ iterations, gravity-free",
                 f"{t_free:.2f} s", f"{t_ref_sweep / 3600:.1f} h (extrapolated)",
                 f"{t_ref_sweep / t_free:.0f}×"))  # fmt: skip
    if not args.quick:
        # Section 3.2.1's parameters with gravity in stance, orbits from the stable gait at 1.65.
        grav = slipfast.Hopper(slipfast.AirSpring(0.03839), eta0=0.17, beta=BETA)
        d0 = float(grav.fixed_points(1.65, stance="gravity").delta[0])
        v_grav = np.linspace(1.6, 1.697, 1000)
        res: list[slipfast.LyapunovResult] = []
        t_grav = timed(lambda: res.append(grav.lyapunov(v_grav, delta0=d0, stance="gravity",
                                                        progress=False)), 1)  # fmt: skip
        its = float(np.mean(res[0].iterations))
        out.add("Lyapunov sweep with gravity in stance (section 3.2.1)", t_grav)
        rows.append(("Lyapunov sweep with gravity in stance (section 3.2.1), 1000 speeds, "
                     f"rule (3.2) (mean K = {its:.0f})", f"{t_grav:.1f} s", "", ""))  # fmt: skip

    fig4 = slipfast.Hopper(slipfast.LinearSpring(100.0), eta0=1.5, beta=1.0)
    t_fp = timed(lambda: fig4.fixed_points(8.0, stance="gravity"), args.repeats, 50)
    out.add("fixed points + multipliers at one speed, exact map (Figure 4(d), v = 8)", t_fp)
    rows.append(("fixed points + multipliers at one speed, exact map (Figure 4(d), v = 8)",
                 f"{t_fp * 1e3:.2f} ms", "", ""))  # fmt: skip
    fig7 = slipfast.Hopper(slipfast.LinearSpring(100.0), eta0=1.5, beta=1.25)
    t_fp0 = timed(lambda: fig7.fixed_points(5.0), args.repeats, 200)
    out.add("fixed points + multipliers at one speed, gravity-free (Figure 7, v = 5)", t_fp0)
    rows.append(("fixed points + multipliers at one speed, gravity-free (Figure 7, v = 5)",
                 f"{t_fp0 * 1e3:.3f} ms", "", ""))  # fmt: skip
    v = np.linspace(1.5, 1.72, 200)[:, None]
    d = np.linspace(0.0, BETA, 200)[None, :]
    t_basin = timed(lambda: fig12.basins(v, d, progress=False), args.repeats)
    out.add("200 × 200 basin grid, gravity-free", t_basin)
    rows.append(("200 × 200 basin grid, gravity-free (Figure 13's parameters)",
                 f"{t_basin:.2f} s", "", ""))  # fmt: skip

    fig8a = slipfast.Hopper(slipfast.LinearSpring(50.0), eta0=1.5, beta=0.8)
    for stance in ("gravity-free", "gravity"):
        t_bd = timed(
            lambda stance=stance: fig8a.bifurcation_diagram(
                (6.0, 14.0), stance=stance, progress=False
            ),
            args.repeats,
        )
        out.add(f"Figure 8(a) bifurcation diagram over v̄ ∈ [6, 14], {stance}", t_bd)
        rows.append((f"Figure 8(a) bifurcation diagram over v̄ ∈ [6, 14], {stance} "
                     "(branches, fold, doubling, change of type, 101 gap slices)",
                     f"{t_bd:.2f} s", "", ""))  # fmt: skip
    g_tilde = np.linspace(0.01, 1.0, 40)
    t_sheet = timed(lambda: slipfast.sheet(slipfast.LinearSpring, 1.25, (0.3, 20.0), g_tilde,
                                           progress=False), 1)  # fmt: skip
    out.add("Figure 14(a) sheet, 40 slices of g̃, gravity in stance", t_sheet)
    rows.append(("Figure 14(a) sheet, β = 1.25, k̃ ∈ [0.3, 20], 40 slices of g̃, gravity in "
                 "stance", f"{t_sheet:.1f} s", "", ""))  # fmt: skip
    fig7k10 = slipfast.Hopper(slipfast.LinearSpring(10.0), eta0=1.5, beta=np.pi / 4)
    t_od = timed(lambda: fig7k10.orbit_diagram(np.linspace(3.8, 3.98, 1000), progress=False),
                 args.repeats)  # fmt: skip
    out.add("orbit diagram, Figure 7's cascade, 1000 speeds, gravity-free", t_od)
    rows.append(("orbit diagram, Figure 7's cascade, 1000 speeds × (1000 + 200) strides, "
                 "gravity-free", f"{t_od:.2f} s", "", ""))  # fmt: skip

    header = ("benchmark", "slipfast", "SciPy reference", "ratio")
    if args.markdown:
        print("| " + " | ".join(header) + " |")
        print("|---|---:|---:|---:|")
        for r in rows:
            print("| " + " | ".join(r) + " |")
    else:
        for r in rows:
            print("  ".join(r))
    out.write(args.json)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
