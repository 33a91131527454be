"""Side-by-side benchmark of the custom spring laws against the built-in ones, in one process.

Run from the repository root after installing slipfast (``pip install .``)::

    python benches/bench_custom_law.py [--repeats 7] [--markdown] [--quick] [--json PATH]

Two hoppers, each with the same potential given three ways:

* Figure 7's hopper (m = 1, η0 = 1.5, β = 1.25, g = 9.81) with ``LinearSpring(100)``, against
  ``CustomSpring("k/2*(eta-eta0)^2", k=100)``;
* an air spring (c = 10, η0 = 1.25, β = 1.25, m = 1, g = 9.81), ``AirSpring(10)`` against
  ``CustomSpring("c/2*(1/eta^2 - 1/eta0^2)", c=10)``;

and for both ``CustomSpring.from_callables`` with Python lambdas of V, V′ and V″ (each
evaluation calls Python and holds the GIL, so it gets far fewer points).

Timed per map evaluation, on random speeds v ∈ [3, 8] and touchdown angles spread across the
touchdown range, on one thread and on all: ``sweep_angle``, ``return_map`` with the gravity-free
stance and with gravity in stance (the exact map at its default tolerances), each also with
``derivative=True``. In every repeat the three laws run one after the other, so machine noise
hits them alike; each number is the median of ``--repeats``. The ratio columns are the custom
law's time per evaluation over the built-in one's (larger is slower). ``--json PATH`` also writes
the times per evaluation in seconds by name (see ``bench_json.py``), also when the agreement
check below fails.

Before timing, the custom laws' results are compared with the built-in law's on the same points
(the first ``--callable-points`` for the callable law): the largest absolute difference of every
output, and the number of points whose status (or finiteness) differs. A difference beyond the
tolerance makes the script exit with status 1, so it cannot silently time different things.
(The air-spring formula, written as 1/η² − 1/η0² rather than in the compression η0 − η, loses
relative precision near rest length: near-grazing touchdowns differ from the built-in law by up
to ~2e-8 relative in Δψ and ∂Δψ/∂δ, which the default tolerance accepts.)
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass
from functools import partial
from typing import Any

import numpy as np

import slipfast
from bench_json import Results

M, BETA, G = 1.0, 1.25, 9.81
K, ETA0_LINEAR = 100.0, 1.5
C, ETA0_AIR = 10.0, 1.25


@dataclass(frozen=True)
class Law:
    """One potential, given three ways, on its hopper."""

    name: str
    builtin: slipfast.Hopper
    formula: slipfast.Hopper
    callable: slipfast.Hopper


def make_laws() -> list[Law]:
    def hopper(spring: Any, eta0: float) -> slipfast.Hopper:
        return slipfast.Hopper(spring, m=M, eta0=eta0, beta=BETA, g=G)

    e0, e1 = ETA0_LINEAR, ETA0_AIR
    linear_callables = slipfast.CustomSpring.from_callables(
        lambda eta: K / 2 * (eta - e0) ** 2, lambda eta: K * (eta - e0), lambda eta: K
    )
    air_callables = slipfast.CustomSpring.from_callables(
        lambda eta: C / 2 * (1 / eta**2 - 1 / e1**2),
        lambda eta: -C / eta**3,
        lambda eta: 3 * C / eta**4,
    )
    return [
        Law(
            f"linear k={K:g}",
            hopper(slipfast.LinearSpring(K), e0),
            hopper(slipfast.CustomSpring("k/2*(eta-eta0)^2", k=K), e0),
            hopper(linear_callables, e0),
        ),
        Law(
            f"air c={C:g}",
            hopper(slipfast.AirSpring(C), e1),
            hopper(slipfast.CustomSpring("c/2*(1/eta^2 - 1/eta0^2)", c=C), e1),
            hopper(air_callables, e1),
        ),
    ]


@dataclass(frozen=True)
class Bench:
    label: str
    kind: str  # "sweep", "gravity-free" or "gravity"
    derivative: bool


BENCHES = [
    Bench("sweep_angle", "sweep", False),
    Bench("sweep_angle + ∂Δψ/∂δ", "sweep", True),
    Bench("return_map gravity-free", "gravity-free", False),
    Bench("return_map gravity-free + derivatives", "gravity-free", True),
    Bench("return_map gravity (exact)", "gravity", False),
    Bench("return_map gravity (exact) + Jacobian", "gravity", True),
]


def call(hopper: slipfast.Hopper, bench: Bench, v: np.ndarray, d: np.ndarray, threads: Any) -> Any:
    if bench.kind == "sweep":
        return hopper.sweep_angle(
            v, d, derivative=bench.derivative, n_threads=threads, progress=False
        )
    return hopper.return_map(
        v, d, stance=bench.kind, derivative=bench.derivative, n_threads=threads, progress=False
    )


def quantities(bench: Bench, out: Any) -> dict[str, np.ndarray]:
    """The outputs to compare, by name."""
    if bench.kind == "sweep":
        if bench.derivative:
            return {"Δψ": np.asarray(out[0]), "∂Δψ/∂δ": np.asarray(out[1])}
        return {"Δψ": np.asarray(out)}
    q = {"status": np.asarray(out.status), "δ'": np.asarray(out.delta)}
    if bench.kind == "gravity":
        q["v'"] = np.asarray(out.v)
    q["Δψ"] = np.asarray(out.sweep)
    if bench.derivative:
        q["dδ'/dδ"] = np.asarray(out.ddelta)
        q["∂Δψ/∂δ"] = np.asarray(out.dsweep)
        if bench.kind == "gravity":
            q["J"] = np.asarray(out.jacobian).reshape(len(q["δ'"]), -1)
    return q


@dataclass
class Agreement:
    worst: float = 0.0  # largest |custom − built-in| over all outputs
    worst_name: str = ""
    worst_scaled: float = 0.0  # largest |custom − built-in| / (1 + |built-in|)
    mismatches: int = 0  # points whose status or finiteness differs


def compare(ours: dict[str, np.ndarray], ref: dict[str, np.ndarray], n: int) -> Agreement:
    agr = Agreement()
    bad = np.zeros(n, dtype=bool)
    for name, r in ref.items():
        a, r = ours[name][:n], r[:n]
        if name == "status":
            bad |= a != r
            continue
        fa, fr = np.isfinite(a), np.isfinite(r)
        bad |= (fa != fr).reshape(n, -1).any(axis=1)
        both = fa & fr
        if not both.any():
            continue
        diff = np.abs(a[both] - r[both])
        worst = float(diff.max())
        if worst >= agr.worst:
            agr.worst, agr.worst_name = worst, name
        agr.worst_scaled = max(agr.worst_scaled, float((diff / (1 + np.abs(r[both]))).max()))
    agr.mismatches = int(bad.sum())
    return agr


def median_times(fns: list[Callable[[], object]], repeats: int) -> list[float]:
    """Median time of each of ``fns``, run one after the other in every repeat."""
    times: list[list[float]] = [[] for _ in fns]
    for _ in range(repeats):
        for fn, ts in zip(fns, times, strict=True):
            t0 = time.perf_counter()
            fn()
            ts.append(time.perf_counter() - t0)
    return [statistics.median(ts) for ts in times]


def fmt_time(seconds: float) -> str:
    if seconds < 1e-6:
        return f"{seconds * 1e9:.0f} ns"
    if seconds < 1e-3:
        return f"{seconds * 1e6:.2f} µs" if seconds < 1e-5 else f"{seconds * 1e6:.1f} µs"
    return f"{seconds * 1e3:.2f} ms"


def print_table(header: tuple[str, ...], rows: list[tuple[str, ...]], markdown: bool) -> None:
    if markdown:
        print("| " + " | ".join(header) + " |")
        print("|---|" + "---:|" * (len(header) - 1))
        for r in rows:
            print("| " + " | ".join(r) + " |")
    else:
        widths = [max(len(h), *(len(r[i]) for r in rows)) for i, h in enumerate(header)]
        print("  ".join(h.ljust(w) for h, w in zip(header, widths, strict=True)))
        for r in rows:
            cells = [r[0].ljust(widths[0])]
            cells += [c.rjust(w) for c, w in zip(r[1:], widths[1:], strict=True)]
            print("  ".join(cells))


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=None, help="default 7 (3 with --quick)")
    parser.add_argument("--points", type=int, default=None, help="compiled laws, default 10^5")
    parser.add_argument(
        "--exact-points", type=int, default=None, help="compiled laws, exact map, default 2·10^4"
    )
    parser.add_argument("--callable-points", type=int, default=None, help="default 1000")
    parser.add_argument(
        "--callable-exact-points", type=int, default=None, help="exact map, default 500"
    )
    parser.add_argument("--markdown", action="store_true", help="print Markdown tables")
    parser.add_argument("--quick", action="store_true", help="fewer points and repeats (< 30 s)")
    parser.add_argument(
        "--tolerance",
        type=float,
        default=1e-6,
        help="largest accepted |custom − built-in| / (1 + |built-in|), default 1e-6",
    )
    parser.add_argument("--json", metavar="PATH", help="also write the times to PATH as JSON")
    args = parser.parse_args()
    quick = args.quick
    repeats = args.repeats or (3 if quick else 7)
    n_big = args.points or (20_000 if quick else 100_000)
    n_exact = args.exact_points or (4_000 if quick else 20_000)
    n_call = args.callable_points or (200 if quick else 1_000)
    n_call_exact = args.callable_exact_points or (100 if quick else 500)
    n_cpu = os.cpu_count() or 1

    laws = make_laws()
    rng = np.random.default_rng(2026)
    time_rows: list[tuple[str, ...]] = []
    out = Results()
    agree_rows: list[tuple[str, ...]] = []
    failed = False
    t_start = time.perf_counter()
    load_start = os.getloadavg()[0]

    for law in laws:
        lo, hi = law.builtin.touchdown_range
        n_max = max(n_big, n_exact)
        v_all = rng.uniform(3.0, 8.0, n_max)
        d_all = lo + (hi - lo) * rng.uniform(1e-6, 1 - 1e-6, n_max)
        for bench in BENCHES:
            n = n_exact if bench.kind == "gravity" else n_big
            nc = min(n, n_call_exact if bench.kind == "gravity" else n_call)
            v, d = v_all[:n], d_all[:n]
            vc, dc = v[:nc], d[:nc]

            # Agreement, on one thread (also the warm-up).
            ref = quantities(bench, call(law.builtin, bench, v, d, 1))
            a_f = compare(quantities(bench, call(law.formula, bench, v, d, 1)), ref, n)
            a_c = compare(quantities(bench, call(law.callable, bench, vc, dc, 1)), ref, nc)
            ok = ref["status"][:n] == 0 if "status" in ref else np.ones(n, dtype=bool)
            for a in (a_f, a_c):
                if a.worst_scaled > args.tolerance or a.mismatches > 0:
                    failed = True
            agree_rows.append((
                f"{law.name}: {bench.label}",
                f"{n:,} ({ok.mean():.0%} OK)",
                f"{a_f.worst:.1e} ({a_f.worst_name})",
                f"{a_f.mismatches}",
                f"{nc:,}",
                f"{a_c.worst:.1e} ({a_c.worst_name})",
                f"{a_c.mismatches}",
            ))  # fmt: skip

            for threads in (1, None):
                fns = [
                    partial(call, law.builtin, bench, v, d, threads),
                    partial(call, law.formula, bench, v, d, threads),
                    partial(call, law.callable, bench, vc, dc, threads),
                ]
                t_b, t_f, t_c = median_times(fns, repeats)
                e_b, e_f, e_c = t_b / n, t_f / n, t_c / nc
                where = "1 thread" if threads == 1 else f"all threads ({n_cpu})"
                for how, e in (("built-in", e_b), ("formula", e_f), ("callable", e_c)):
                    out.add(f"{law.name}: {bench.label}, {where}, {how}, per eval", e)
                time_rows.append((
                    f"{law.name}: {bench.label}, {where}",
                    fmt_time(e_b),
                    fmt_time(e_f),
                    f"{e_f / e_b:.2f}×",
                    fmt_time(e_c),
                    f"{e_c / e_b:,.0f}×",
                ))  # fmt: skip

    elapsed = time.perf_counter() - t_start
    load = os.getloadavg()[0]
    print(
        f"slipfast {slipfast.__version__}; {n_cpu} cores; median of {repeats} runs; "
        f"compiled laws over {n_big:,} points ({n_exact:,} for the exact map), "
        f"the callable law over {n_call:,} ({n_call_exact:,}); v ∈ [3, 8], δ uniform across "
        f"the touchdown range; {elapsed:.0f} s (load average {load_start:.2f} → {load:.2f})\n"
    )
    header = ("benchmark", "built-in per eval", "formula per eval", "formula/built-in",
              "callable per eval", "callable/built-in")  # fmt: skip
    print_table(header, time_rows, args.markdown)
    print(
        "\nAgreement with the built-in law on the same points (one thread): largest "
        "|custom − built-in| over all outputs (the output where it occurs), and points whose "
        "status or finiteness differs.\n"
    )
    header = ("benchmark", "points", "formula max abs diff", "formula mismatches",
              "callable points", "callable max abs diff", "callable mismatches")  # fmt: skip
    print_table(header, agree_rows, args.markdown)
    out.write(args.json)
    if failed:
        print(
            f"\nFAILED: a custom law differs from the built-in one by more than "
            f"{args.tolerance:g} (relative to 1 + |built-in|) or in status",
            file=sys.stderr,
        )
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
