"""Instructions per call of two builds, counted by callgrind: a speed comparison without noise.

On a shared 2-core virtual machine the wall-clock comparison of ``compare_revisions.py`` varies
by ±40 % between rounds even for identical code (its SciPy reference rows). Instruction counts
do not: valgrind's callgrind counts every instruction executed, the same from run to run to a
few in 10⁸ once the BLAS threads are pinned to one. This script runs each workload under
callgrind in both builds, with no call and with two calls after a warm-up call, and reports the
instructions per call: on the main thread (Python, and the core where it runs inline) and on
the core's pool threads, without the pool's idle spinning (the self cost of rayon's and
crossbeam's functions and of the futex waits).

Run from the repository root, with two builds of the extension (for instance the worktrees
``compare_revisions.py`` leaves under its scratch directory)::

    python benches/count_instructions.py --before SCRATCH/<sha>/src/python \\
        --after SCRATCH/<sha>/src/python [--only NAME ...] [--jobs 2] [--json PATH]

Instructions are not time: a cache miss or a branch mispredicted costs more than an add. They
show whether the code does the same work; ``compare_revisions.py`` shows what that costs on
a quiet machine. One workload takes 20–90 s under valgrind per build.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import subprocess
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

# Each workload is Python that `slipfast` and `np` are in scope for; all run on one thread.
SETUP = """
import numpy as np, slipfast
fig7 = slipfast.Hopper(slipfast.LinearSpring(100.0), eta0=1.5, beta=1.25)
fig4 = slipfast.Hopper(slipfast.LinearSpring(100.0), eta0=1.5, beta=1.0)
fig5a = slipfast.Hopper(slipfast.LinearSpring(100.0), eta0=1.5, beta=1.0, d=0.015,
                        inertia=2.25e-2)
fig12 = slipfast.Hopper(slipfast.AirSpring(0.01839), eta0=0.173, beta=0.961)
formula = slipfast.Hopper(slipfast.CustomSpring("k/2*(eta0-eta)^2", k=100.0), eta0=1.5,
                          beta=1.25)
rng = np.random.default_rng(0)
v = rng.uniform(3, 8, 20000)
lo, hi = fig7.touchdown_range
d = rng.uniform(lo, hi, 20000)
"""

ONE = "n_threads=1"
WORKLOADS = {
    "sweep_angle, 2·10⁴-point batch": f"fig7.sweep_angle(v, d, {ONE})",
    "sweep_angle, 2000 scalar calls": "[fig7.sweep_angle(5.0, 0.3) for _ in range(2000)]",
    "return_map + derivative, 2·10⁴-point batch": f"fig7.return_map(v, d, derivative=True, {ONE})",
    "return_map, 2000 scalar calls": "[fig7.return_map(5.0, 0.3) for _ in range(2000)]",
    "formula law return_map, 2·10⁴-point batch": f"formula.return_map(v, d, {ONE})",
    "exact map d = 0 + Jacobian, 3000 points": (
        f"fig4.return_map(v[:3000] + 1, d[:3000], stance='gravity', derivative=True, {ONE})"
    ),
    "exact map d > 0, 1000 points": (
        f"fig5a.return_map(7.93, np.linspace(0.1, 0.2, 1000), 0.01, 0.1, {ONE})"
    ),
    "fixed points, gravity-free, 20 searches": (
        f"[fig7.fixed_points(5.0, {ONE}) for _ in range(20)]"
    ),
    "fixed points, exact map": f"fig4.fixed_points(8.0, stance='gravity', {ONE})",
    "pitching fixed points (Figure 5(a))": f"fig5a.fixed_points(7.93, {ONE})",
    "Lyapunov sweep, 40 speeds × 10⁴": (
        f"fig12.lyapunov(np.linspace(1.515, 1.7162, 40), full=True, {ONE}, progress=False)"
    ),
    "basins, 20 × 20": (
        f"fig12.basins(np.linspace(1.55, 1.7, 20)[:, None], np.linspace(0.2, 0.9, 20), {ONE})"
    ),
    "orbit diagram, 40 speeds": (
        f"fig12.orbit_diagram(np.linspace(1.515, 1.7162, 40), {ONE}, progress=False)"
    ),
    "bifurcation diagram (Figure 3)": (
        f"fig7.bifurcation_diagram((3.0, 14.0), {ONE}, progress=False)"
    ),
}

# Functions whose self cost is the pool idling, not work.
IDLE = re.compile(r"rayon_core::|crossbeam|sched_yield|yield_now|std::thread::park|futex|"
                  r"__GI___lll_lock_wait|syscall")  # fmt: skip


def script(code: str, calls: int) -> str:
    return f"{SETUP}\nf = lambda: {code}\nf()\nfor _ in range({calls}):\n    f()\n"


def counted(python_path: str, code: str, calls: int) -> tuple[int, int]:
    """(main thread, pool threads without idling) instructions of the script."""
    env = {**os.environ, "PYTHONPATH": python_path, "OPENBLAS_NUM_THREADS": "1",
           "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}  # fmt: skip
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "cg"
        subprocess.run(
            ["valgrind", "--tool=callgrind", "--separate-threads=yes",
             f"--callgrind-out-file={out}", sys.executable, "-c", script(code, calls)],
            env=env, check=True, capture_output=True,
        )  # fmt: skip
        main = pool = 0
        for f in sorted(Path(tmp).glob("cg-*")):
            total = next(
                int(line.split()[1])
                for line in f.read_text().splitlines()
                if line.startswith(("totals:", "summary:"))
            )
            if f.name.endswith("-01"):
                main = total
                continue
            table = subprocess.run(
                ["callgrind_annotate", "--threshold=100", "--inclusive=no", str(f)],
                capture_output=True,
                text=True,
                check=True,
            ).stdout
            idle = 0
            for line in table.splitlines():
                m = re.match(r"\s*([\d,]+)\s+\([^)]*\)\s+(.*)", line)
                if m and IDLE.search(m.group(2)):
                    idle += int(m.group(1).replace(",", ""))
            pool += total - idle
        return main, pool


def per_call(python_path: str, code: str) -> tuple[float, float]:
    """Instructions per call on the main thread and on the pool."""
    m0, p0 = counted(python_path, code, 0)
    m2, p2 = counted(python_path, code, 2)
    return (m2 - m0) / 2, (p2 - p0) / 2


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--before", required=True, help="PYTHONPATH of the first build")
    parser.add_argument("--after", required=True, help="PYTHONPATH of the second build")
    parser.add_argument("--only", nargs="+", metavar="NAME", help="workloads whose names "
                        "contain one of these (default: all)")  # fmt: skip
    parser.add_argument("--jobs", type=int, default=os.cpu_count() or 1)
    parser.add_argument("--json", metavar="PATH")
    args = parser.parse_args()
    names = [n for n in WORKLOADS if not args.only or any(o in n for o in args.only)]
    jobs = [(n, side) for n in names for side in ("before", "after")]
    with ThreadPoolExecutor(max_workers=args.jobs) as pool:
        counts = dict(zip(jobs, pool.map(
            lambda job: per_call(getattr(args, job[1]), WORKLOADS[job[0]]), jobs
        ), strict=True))  # fmt: skip
    print("| workload (one thread) | before: instructions per call | after | after/before |")
    print("|---|---:|---:|---:|")
    rows = []
    for n in names:
        (bm, bp), (am, ap) = counts[(n, "before")], counts[(n, "after")]
        ratio = (am + ap) / (bm + bp)
        rows.append({"name": n, "before": [bm, bp], "after": [am, ap], "ratio": ratio})
        print(f"| {n} | {(bm + bp) / 1e6:.2f} M | {(am + ap) / 1e6:.2f} M | {ratio:.3f} |")
    if args.json:
        Path(args.json).write_text(json.dumps(rows, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
