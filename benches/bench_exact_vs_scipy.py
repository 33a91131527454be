"""Side-by-side benchmark of the exact maps (gravity in stance) against SciPy's solve_ivp.

Run from the repository root after installing slipfast (``pip install .``)::

    python benches/bench_exact_vs_scipy.py [--repeats 7] [--markdown] [--json PATH]

Two maps, each on a set of touchdown states:

* the point mass, d = 0 (2.6): Figure 4's hopper (k = 100, m = 1, η0 = 1.5, β = 1, g = 9.81)
  at v = 8, touchdown angles across the range where the step is defined;
* the pitching body, d > 0 (2.4): Figure 5(a)'s (d = 0.015, I = 2.25e-2, inertial protocol) at
  v = 7.93, touchdown states around its period-1 gait.

For each: the largest error of δ_{n+1} (for the pitching body of δ, θ and θ̇, with δ's alone in
brackets) against the SciPy DOP853 references of ``tests/reference`` at rtol 1e-13; slipfast's
evaluations and time per map (one thread, a batch of the points, median of ``--repeats``) at several
tolerances and both methods; and a plain ``solve_ivp(method="RK45")`` map at rtol = atol = 1e-8
(terminal directional events, flight in closed form or by brentq), timed in the same process.
``--json PATH`` also writes the times per map in seconds by name (see ``bench_json.py``).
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
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

import slipfast
from bench_json import Results
from reference import scipy_gravity, scipy_pitch

K, M, ETA0, BETA, G = 100.0, 1.0, 1.5, 1.0, 9.81
D, INERTIA = 0.015, 2.25e-2


def median_time(fn: Callable[[], object], repeats: int) -> float:
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


# ---------------------------------------------------------------- plain SciPy RK45 maps


def rk45_point_mass(v: float, delta: float, tol: float) -> tuple[float, int]:
    """δ_{n+1} and the evaluations of one exact d = 0 step with solve_ivp RK45."""

    def rhs(_t, s):
        x, y, vx, vy = s
        rho = math.hypot(x, y)
        f = K * (ETA0 - rho) / (M * rho)
        return [vx, vy, f * x, f * y - G]

    def leg(_t, s):
        return math.hypot(s[0], s[1]) - ETA0

    def ground(_t, s):
        return s[1]

    leg.terminal, leg.direction = True, 1.0  # type: ignore[attr-defined]
    ground.terminal, ground.direction = True, -1.0  # type: ignore[attr-defined]
    s0 = [-ETA0 * math.cos(BETA), ETA0 * math.sin(BETA), v * math.cos(delta), -v * math.sin(delta)]
    sol = solve_ivp(rhs, (0.0, 10.0), s0, method="RK45", rtol=tol, atol=tol, events=[leg, ground])
    _, y, vx, vy = sol.y_events[0][0]
    disc = vy * vy + 2 * G * (y - ETA0 * math.sin(BETA))
    return math.atan2(math.sqrt(disc), vx), int(sol.nfev)


def rk45_pitch(state: tuple[float, float, float, float], tol: float) -> tuple[np.ndarray, int]:
    """(δ, θ, θ̇)_{n+1} and the evaluations of one pitching step with solve_ivp RK45."""
    v, delta, theta, omega = state

    def hip(s):
        return s[0] - D * math.sin(s[2]), s[1] + D * math.cos(s[2])

    def rhs(_t, s):
        th, vx, vy, om = s[2:]
        hx, hy = hip(s)
        eta = math.hypot(hx, hy)
        phi = K * (ETA0 - eta) / eta
        fx, fy = phi * hx, phi * hy
        torque = -D * (math.sin(th) * fy + math.cos(th) * fx)
        return [vx, vy, om, fx / M, fy / M - G, torque / INERTIA]

    def leg(_t, s):
        return math.hypot(*hip(s)) - ETA0

    leg.terminal, leg.direction = True, 1.0  # type: ignore[attr-defined]
    hx, hy = -ETA0 * math.cos(BETA), ETA0 * math.sin(BETA)
    s0 = [hx + D * math.sin(theta), hy - D * math.cos(theta), theta,
          v * math.cos(delta), -v * math.sin(delta), omega]  # fmt: skip
    sol = solve_ivp(rhs, (0.0, 10.0), s0, method="RK45", rtol=tol, atol=tol, events=[leg])
    _, y, th, vx, vy, om = sol.y_events[0][0]

    def f(t):
        return y + vy * t - 0.5 * G * t * t + D * math.cos(th + om * t) - ETA0 * math.sin(BETA)

    ts = np.linspace(0.0, 2.0 * (vy + math.sqrt(vy * vy + 2 * G * (y + D))) / G, 65)
    fs = [f(t) for t in ts]
    i = next(i for i in range(1, len(ts)) if fs[i - 1] > 0 >= fs[i])
    t = brentq(f, ts[i - 1], ts[i], xtol=1e-15)
    vy_td = vy - G * t
    return np.array([math.atan2(-vy_td, vx), th + om * t, om]), int(sol.nfev)


# ---------------------------------------------------------------- the benchmark


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument("--batch", type=int, default=2000, help="slipfast maps per timing")
    parser.add_argument("--markdown", action="store_true")
    parser.add_argument("--json", metavar="PATH", help="also write the times to PATH as JSON")
    args = parser.parse_args()
    rows: list[tuple[str, ...]] = []
    timings = Results()

    # d = 0 -------------------------------------------------------------------------------
    point = slipfast.Hopper(slipfast.LinearSpring(K), m=M, eta0=ETA0, beta=BETA, g=G)
    deltas = np.linspace(-0.1, 0.6, 15)
    ref = np.array([
        scipy_gravity.return_map("linear", K, M, ETA0, BETA, G, 8.0, float(d))["delta"]
        for d in deltas
    ])  # fmt: skip
    assert np.all(np.isfinite(ref))
    reps = args.batch // deltas.size + 1
    v_big = np.full(deltas.size * reps, 8.0)
    d_big = np.tile(deltas, reps)

    def ours(tol: float, method: str, hopper=point, states=(v_big, d_big), deriv=False):
        return hopper.return_map(*states, stance="gravity", rtol=tol, atol=tol, method=method,
                                 derivative=deriv,
                                 n_threads=1, progress=False)  # fmt: skip

    rk_err, rk_nfev, rk_time = 0.0, [], []
    for d, r in zip(deltas, ref, strict=True):
        dn, nfev = rk45_point_mass(8.0, float(d), 1e-8)
        rk_err = max(rk_err, abs(dn - r))
        rk_nfev.append(nfev)
    rk_time_per = median_time(lambda: [rk45_point_mass(8.0, float(d), 1e-8) for d in deltas],
                              args.repeats) / deltas.size  # fmt: skip
    rk_time.append(rk_time_per)
    timings.add("d = 0 SciPy RK45 1e-8, per map", rk_time_per, reference=True)
    rows.append(("d = 0", "SciPy RK45", "1e-8", f"{rk_err:.1e}", f"{np.mean(rk_nfev):.0f}",
                 f"{rk_time_per * 1e6:.0f} µs", "1×"))  # fmt: skip
    for method in ("dop853", "dopri5"):
        tols = (1e-8, 1e-9, 1e-10, 1e-12) if method == "dop853" else (1e-8, 1e-9, 1e-10)
        for tol in tols:
            res = ours(tol, method)
            err = float(np.max(np.abs(res.delta[: deltas.size] - ref)))
            t = median_time(lambda m=method, tl=tol: ours(tl, m), args.repeats) / v_big.size
            timings.add(f"d = 0 slipfast {method} {tol:g}, per map", t)
            rows.append(("d = 0", f"slipfast {method}", f"{tol:g}", f"{err:.1e}",
                         f"{np.mean(res.evaluations):.0f}", f"{t * 1e6:.2f} µs",
                         f"{rk_time_per / t:.0f}×"))  # fmt: skip
    t = median_time(lambda: ours(1e-8, "dop853", deriv=True), args.repeats) / v_big.size
    timings.add("d = 0 slipfast dop853 + Jacobian 1e-8, per map", t)
    rows.append(("d = 0", "slipfast dop853 + Jacobian", "1e-8", "", "", f"{t * 1e6:.2f} µs",
                 f"{rk_time_per / t:.0f}×"))  # fmt: skip

    # d > 0 -------------------------------------------------------------------------------
    pitch = point.replace(d=D, inertia=INERTIA)
    rng = np.random.default_rng(5)
    n = 12
    states = (np.full(n, 7.93), 0.147 + rng.uniform(-0.05, 0.05, n),
              rng.uniform(-0.02, 0.02, n), rng.uniform(-0.2, 0.2, n))  # fmt: skip
    pref = []
    for i in range(n):
        state = (float(s[i]) for s in states)
        r = scipy_pitch.return_map("linear", K, M, ETA0, BETA, G, D, INERTIA, "inertial",
                                   *state, rtol=1e-13, atol=1e-13)  # fmt: skip
        pref.append([r["delta"], r["theta"], r["omega"]])
    pref_a = np.array(pref)
    assert np.all(np.isfinite(pref_a))
    rk_err, rk_derr, nf = 0.0, 0.0, []
    for i in range(n):
        out, nfev = rk45_pitch(tuple(float(s[i]) for s in states), 1e-8)
        rk_err = max(rk_err, float(np.max(np.abs(out - pref_a[i]))))
        rk_derr = max(rk_derr, abs(float(out[0] - pref_a[i, 0])))
        nf.append(nfev)
    rk_p = median_time(lambda: [rk45_pitch(tuple(float(s[i]) for s in states), 1e-8)
                                for i in range(n)], args.repeats) / n  # fmt: skip
    timings.add("d > 0 SciPy RK45 1e-8, per map", rk_p, reference=True)
    rows.append(("d > 0", "SciPy RK45", "1e-8", f"{rk_err:.1e} ({rk_derr:.1e})",
                 f"{np.mean(nf):.0f}", f"{rk_p * 1e6:.0f} µs", "1×"))  # fmt: skip
    reps = args.batch // n + 1
    big = tuple(np.tile(s, reps) for s in states)
    for method in ("dop853", "dopri5"):
        tols = (1e-8, 1e-9, 5e-10, 1e-10, 1e-12) if method == "dop853" else (1e-8, 1e-10)
        for tol in tols:
            res = ours(tol, method, pitch, big)
            got = np.stack([res.delta[:n], res.theta[:n], res.omega[:n]], axis=1)
            err = float(np.max(np.abs(got - pref_a)))
            derr = float(np.max(np.abs(got[:, 0] - pref_a[:, 0])))
            t = median_time(lambda m=method, tl=tol: ours(tl, m, pitch, big), args.repeats)
            t /= big[0].size
            timings.add(f"d > 0 slipfast {method} {tol:g}, per map", t)
            rows.append(("d > 0", f"slipfast {method}", f"{tol:g}", f"{err:.1e} ({derr:.1e})",
                         f"{np.mean(res.evaluations):.0f}", f"{t * 1e6:.2f} µs",
                         f"{rk_p / t:.0f}×"))  # fmt: skip
    t = median_time(lambda: ours(1e-8, "dop853", pitch, big, True), args.repeats) / big[0].size
    timings.add("d > 0 slipfast dop853 + Jacobian 1e-8, per map", t)
    rows.append(("d > 0", "slipfast dop853 + Jacobian", "1e-8", "", "", f"{t * 1e6:.2f} µs",
                 f"{rk_p / t:.0f}×"))  # fmt: skip

    header = ("map", "integrator", "rtol = atol", "max error (δ only)", "evaluations",
              "time per map", "speed-up over RK45")  # fmt: skip
    if args.markdown:
        print("| " + " | ".join(header) + " |")
        print("|" + "---|" * len(header))
        for r in rows:
            print("| " + " | ".join(r) + " |")
    else:
        widths = [max(len(h), *(len(r[i]) for r in rows)) for i, h in enumerate(header)]
        print("  ".join(h.ljust(w) for h, w in zip(header, widths, strict=True)))
        for r in rows:
            print("  ".join(c.ljust(w) for c, w in zip(r, widths, strict=True)))
    timings.write(args.json)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
