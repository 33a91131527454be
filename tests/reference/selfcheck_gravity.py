"""Self-check of the gravity-in-stance reference ``scipy_gravity``.

Run from the repository root as ``python tests/reference/selfcheck_gravity.py``.
Prints, and exits non-zero if a target is missed:

0. the Cartesian stance against a direct integration of the polar equations
   (2.6) (zeta, psi) with gravity, which locates liftoff differently (first
   the bottom zeta' = 0, then zeta = eta0);
1. energy conservation: total energy at liftoff (``energy``) and v_next^2
   against v^2 at the next touchdown;
2. the g -> 0 limit: with g = 1e-9 (and g = 0) the sweep against the
   gravity-free sweep (2.10) of ``scipy_map.sweep_angle``; also the
   tolerance convergence of the sweep;
3. period-1 fixed points of the exact map for k = 100, m = 1, eta0 = 1.5,
   beta = 1.0, g = 9.81, v = 8 (Figure 4(d)), found by brentq on
   delta_next - delta, with the symmetry checks delta_lo = delta*,
   sweep = pi - 2 beta, y_lo = eta0 sin beta, v_lo = v;
4. one example of each status, and the SciPy pitfall that motivates max_step
   (a plain terminal +1 event finds a spurious liftoff at t = 0 for a short,
   near-glancing stance).
"""

import itertools
import math
import os
import sys
import time

import numpy as np
from scipy import optimize
from scipy.integrate import solve_ivp

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import scipy_gravity as G
import scipy_map as S

ST = G.STATUS
NAME = {v: k for k, v in ST.items()}

TARGET_POLAR = 1e-10  # Cartesian vs polar (2.6): sweep, v_lo, delta_lo
TARGET_ENERGY = 1e-11  # relative energy error at liftoff / next touchdown
TARGET_G0 = 1e-8  # |sweep(g = 1e-9) - sweep_free|
TARGET_G_ZERO = 1e-11  # |sweep(g = 0) - sweep_free|
TARGET_SYM = 1e-9  # fixed-point symmetry
TARGET_TOL = 1e-10  # |sweep(rtol 1e-13) - sweep(rtol 1e-11)|

CASES = [  # law, p, m, eta0, beta, g, v, delta
    ("linear", 100.0, 1.0, 1.5, 1.0, 9.81, 8.0, 0.15),  # Fig. 4(d), near the stable gait
    ("linear", 100.0, 1.0, 1.5, 1.0, 9.81, 8.0, -0.3),
    ("linear", 100.0, 1.0, 1.5, 1.0, 9.81, 8.0, 0.8),
    ("linear", 2000.0, 1.0, 1.5, 0.95, 9.81, 45.0, 0.3),  # Fig. 4(a)
    ("linear", 250.0, 1.0, 1.5, 1.0, 9.81, 15.0, 0.2),  # Fig. 4(c)
    ("linear", 100.0, 1.0, 1.5, 1.0, 9.81, 8.0, 1.0 - math.pi / 2 + 1e-2),  # near glancing
    ("air", 23.0, 1.0, 1.25, 1.25, 9.81, 3.95, 0.1),
    ("air", 23.0, 1.0, 1.5, 1.0, 9.81, 8.0, 0.5),
    ("air_lls", 23.0, 1.0, 1.5, 1.0, 9.81, 8.0, 0.2),
    ("air_lls", 50.0, 2.0, 1.0, 0.8, 9.81, 5.0, 0.3),
]

failures = []


def check(label, err, target):
    ok = err <= target
    if not ok:
        failures.append(f"{label}: {err:.3g} > {target:.3g}")
    return "ok" if ok else "FAIL"


def polar_stance(law, p, m, eta0, beta, g, v, delta, rtol=1e-13, atol=1e-13):
    """Liftoff from the polar form (2.6), d = 0:
    zeta'' = zeta psi'^2 - g cos psi - V'(zeta)/m,  zeta psi'' = -2 zeta' psi' + g sin psi.

    A different event strategy from ``scipy_gravity.stance``: integrate first to
    the bottom (zeta' = 0, direction +1; zeta' < 0 at touchdown), then from there
    to zeta = eta0 (direction +1), so no event function is zero at a start.
    """
    th = beta - delta

    def rhs(t, s):
        z, ps, zd, psd = s
        zdd = z * psd * psd - g * math.cos(ps) - G.potential_derivative(law, p, z, eta0) / m
        return [zd, psd, zdd, (-2.0 * zd * psd + g * math.sin(ps)) / z]

    def ev_bottom(t, s):
        return s[2]

    def ev_lo(t, s):
        return s[0] - eta0

    ev_bottom.terminal = ev_lo.terminal = True
    ev_bottom.direction = ev_lo.direction = 1.0
    s0 = [eta0, beta - math.pi / 2, -v * math.cos(th), v * math.sin(th) / eta0]
    h = 2.0 * eta0 * math.cos(th) / v / 20.0
    kw = dict(method="DOP853", rtol=rtol, atol=atol)
    a = solve_ivp(rhs, (0.0, 100.0), s0, events=[ev_bottom], max_step=h, **kw)
    t_b, s_b = a.t_events[0][0], a.y_events[0][0]
    sol = solve_ivp(rhs, (t_b, t_b + 100.0), s_b, events=[ev_lo], **kw)
    z, ps, zd, psd = sol.y_events[0][0]
    vx = zd * math.sin(ps) + z * psd * math.cos(ps)
    vy = zd * math.cos(ps) - z * psd * math.sin(ps)
    return dict(
        t_lo=sol.t_events[0][0],
        sweep=ps - (beta - math.pi / 2),
        v_lo=math.hypot(vx, vy),
        delta_lo=math.atan2(vy, vx),
    )


def section0():
    print("0. Cartesian stance vs polar equations (2.6)")
    worst = 0.0
    for c in CASES:
        r = G.return_map(*c)
        q = polar_stance(*c)
        e = max(
            abs(r["sweep"] - q["sweep"]),
            abs(r["v_lo"] - q["v_lo"]) / q["v_lo"],
            abs(r["delta_lo"] - q["delta_lo"]),
            abs(r["t_stance"] - q["t_lo"]) / q["t_lo"],
        )
        worst = max(worst, e)
        print(
            f"   {c[0]:8s} p={c[1]:<6g} v={c[6]:<5g} delta={c[7]:+.4f}"
            f"  status={NAME[r['status']]:9s}"
            f" sweep={r['sweep']:.12f}  max diff {e:.2e}"
        )
    print(f"   worst {worst:.2e}  [{check('polar', worst, TARGET_POLAR)}]")


def section1():
    print("1. energy conservation (relative)")
    worst = 0.0
    for c in CASES:
        law, p, m, eta0, beta, g, v, delta = c
        st = G.stance(*c)
        r = G.return_map(*c)
        e_td = G.energy(
            law,
            p,
            m,
            eta0,
            g,
            -eta0 * math.cos(beta),
            eta0 * math.sin(beta),
            v * math.cos(delta),
            -v * math.sin(delta),
        )
        e_lo = G.energy(law, p, m, eta0, g, st["x_lo"], st["y_lo"], st["vx_lo"], st["vy_lo"])
        rel_lo = abs(e_lo - e_td) / e_td
        rel_td = abs(r["v"] ** 2 - v * v) / (v * v) if r["status"] == ST["OK"] else float("nan")
        worst = max(worst, rel_lo, 0.0 if math.isnan(rel_td) else rel_td)
        print(
            f"   {law:8s} v={v:<5g} delta={delta:+.4f}  |dE_lo|/E = {rel_lo:.2e}"
            f"  |v_next^2 - v^2|/v^2 = {rel_td:.2e}  ({NAME[r['status']]}, rho_lo - eta0 ="
            f" {math.hypot(st['x_lo'], st['y_lo']) - eta0:+.1e}, {st['n_steps']} steps)"
        )
    print(f"   worst {worst:.2e}  [{check('energy', worst, TARGET_ENERGY)}]")


def section2():
    print("2. g -> 0 limit vs the gravity-free sweep (2.10) of scipy_map.sweep_angle")
    w9 = w0 = 0.0
    for law, p, m, eta0, beta, _g, v, delta in CASES:
        free = S.sweep_angle(law, p, m, eta0, beta, v, delta)
        s9 = G.return_map(law, p, m, eta0, beta, 1e-9, v, delta)["sweep"]
        s0 = G.return_map(law, p, m, eta0, beta, 0.0, v, delta)["sweep"]
        w9, w0 = max(w9, abs(s9 - free)), max(w0, abs(s0 - free))
        print(
            f"   {law:8s} v={v:<5g} delta={delta:+.4f}  free={free:.12f}  g=1e-9: {s9 - free:+.2e}"
            f"  g=0: {s0 - free:+.2e}"
        )
    print(
        f"   worst g=1e-9 {w9:.2e}  [{check('g->0', w9, TARGET_G0)}]"
        f"   worst g=0 {w0:.2e}  [{check('g=0', w0, TARGET_G_ZERO)}]"
    )
    wt = 0.0
    for c in CASES:
        a = G.return_map(*c)["sweep"]
        b = G.return_map(*c, rtol=1e-11, atol=1e-11)["sweep"]
        wt = max(wt, abs(a - b))
    print(
        f"   tolerance convergence |sweep(1e-13) - sweep(1e-11)| worst {wt:.2e}"
        f"  [{check('tol', wt, TARGET_TOL)}]"
    )


def section3():
    law, p, m, eta0, beta, g, v = "linear", 100.0, 1.0, 1.5, 1.0, 9.81, 8.0
    print(
        f"3. period-1 fixed points: {law} k={p:g} m={m:g} eta0={eta0:g} beta={beta:g}"
        f" g={g:g} v={v:g}"
    )

    def f(d):
        r = G.return_map(law, p, m, eta0, beta, g, v, d)
        return r["delta"] - d if r["status"] == ST["OK"] else float("nan")

    grid = np.linspace(0.0, beta, 201)[1:-1]
    vals = [f(d) for d in grid]
    roots = []
    pairs = list(zip(grid, vals, strict=True))
    for (a, fa), (b, fb) in itertools.pairwise(pairs):
        if math.isfinite(fa) and math.isfinite(fb) and fa * fb < 0.0:
            roots.append(
                optimize.brentq(f, a, b, xtol=1e-15, rtol=4 * np.finfo(float).eps, maxiter=200)
            )
    if not roots:
        failures.append("no fixed point found")
    h_td = eta0 * math.sin(beta)
    for d in roots:
        r = G.return_map(law, p, m, eta0, beta, g, v, d)
        st = G.stance(law, p, m, eta0, beta, g, v, d)
        hh = 1e-6
        lam = (
            G.return_map(law, p, m, eta0, beta, g, v, d + hh)["delta"]
            - G.return_map(law, p, m, eta0, beta, g, v, d - hh)["delta"]
        ) / (2 * hh)
        e_sym = max(
            abs(r["delta_lo"] - d),
            abs(r["sweep"] - (math.pi - 2 * beta)),
            abs(st["y_lo"] - h_td) / eta0,
            abs(r["v_lo"] - v) / v,
            abs(r["delta"] - d),
        )
        print(
            f"   delta* = {d:.15f}  delta_next - delta* = {r['delta'] - d:+.1e}"
            f"  lambda_2 ~ {lam:+.6f}"
            f" ({'stable' if abs(lam) < 1 else 'unstable'})"
        )
        print(
            f"     delta_lo - delta* = {r['delta_lo'] - d:+.2e}, sweep - (pi - 2 beta) ="
            f" {r['sweep'] - (math.pi - 2 * beta):+.2e},"
            f" y_lo - eta0 sin beta = {st['y_lo'] - h_td:+.2e},"
            f" v_lo - v = {r['v_lo'] - v:+.2e}  [{check('symmetry', e_sym, TARGET_SYM)}]"
        )
        print(f"     t_stance = {r['t_stance']:.12f}, t_flight = {r['t_flight']:.12f}")


def section4():
    print("4. statuses")
    ex = [
        ("OK", ("linear", 100.0, 1.0, 1.5, 1.0, 9.81, 8.0, 0.15), {}),
        ("FALL", ("linear", 5.0, 1.0, 1.5, 1.0, 9.81, 3.0, 0.3), {}),  # soft spring collapses
        (
            "REVERSAL",
            ("linear", 1000.0, 1.0, 1.5, 1.0, 9.81, 1.0, 0.0),
            {},
        ),  # slow, steep: vaults back
        (
            "STUMBLE",
            ("linear", 100.0, 1.0, 1.5, 1.25, 9.81, 6.0, 0.1),
            {},
        ),  # inside the gap (case (d))
        ("TOUCHDOWN_OUT_OF_RANGE", ("linear", 100.0, 1.0, 1.5, 1.0, 9.81, 8.0, 1.0), {}),
        (
            "TOUCHDOWN_OUT_OF_RANGE",
            ("linear", 100.0, 1.0, 1.5, 1.0, 9.81, 8.0, 1.0 - math.pi / 2 - 1e-3),
            {},
        ),
        ("NAN_INPUT", ("linear", 100.0, 1.0, 1.5, 1.0, 9.81, float("nan"), 0.2), {}),
        (
            "NO_LIFTOFF",
            ("linear", 100.0, 1.0, 1.5, 1.0, 9.81, 8.0, 0.15),
            {"t_max": 0.05},
        ),  # forced bound
        # compression ~ eta0 cos^2(beta - delta)/2 below the state's resolution
        (
            "NUMERICAL_FAILURE",
            ("linear", 100.0, 1.0, 1.5, 1.0, 9.81, 8.0, 1.0 - math.pi / 2 + 1e-6),
            {},
        ),
        # fl(pi/2) < pi/2, so this delta is inside the range by ~6e-17 (glancing within rounding)
        ("NUMERICAL_FAILURE", ("linear", 100.0, 1.0, 1.5, 1.0, 9.81, 8.0, 1.0 - math.pi / 2), {}),
    ]
    for want, c, kw in ex:
        r = G.return_map(*c, **kw)
        got = NAME[r["status"]]
        ok = got == want and (want != "OK") == math.isnan(r["delta"])
        if not ok:
            failures.append(f"status {want}: got {got}")
        extra = ""
        if math.isfinite(r["v_lo"]):
            extra = f" v_lo={r['v_lo']:.4f} delta_lo={r['delta_lo']:+.4f} sweep={r['sweep']:.4f}"
        print(
            f"   {want:22s} {c[0]} p={c[1]:g} beta={c[4]:g} v={c[6]:g} delta={c[7]:+.6f} {kw or ''}"
            f" -> {got}{extra}  [{'ok' if ok else 'FAIL'}]"
        )

    # the pitfall: no max_step, a plain +1 event -> spurious root at t = 0
    law, p, m, eta0, beta, g, v = "linear", 100.0, 1.0, 1.5, 1.0, 9.81, 8.0
    d = beta - math.pi / 2 + 1e-2
    s0 = [-eta0 * math.cos(beta), eta0 * math.sin(beta), v * math.cos(d), -v * math.sin(d)]

    def rhs(t, s):
        rr = math.hypot(s[0], s[1])
        fr = -p * (rr - eta0) / (m * rr)
        return [s[2], s[3], fr * s[0], fr * s[1] - g]

    def ev(t, s):
        return math.hypot(s[0], s[1]) - eta0

    ev.terminal, ev.direction = True, 1.0
    sol = solve_ivp(rhs, (0.0, 10.0), s0, method="DOP853", rtol=1e-13, atol=1e-13, events=[ev])
    st = G.stance(law, p, m, eta0, beta, g, v, d)
    print(
        f"   pitfall (near glancing, cos(beta - delta) = 1e-2): plain solve_ivp liftoff t ="
        f" {sol.t_events[0][0]:.3g} after {len(sol.t) - 1} step(s);"
        f" stance() t_lo = {st['t_lo']:.12f}"
        f" ({st['n_steps']} steps)"
    )


def main():
    t0 = time.perf_counter()
    section0()
    section1()
    section2()
    section3()
    section4()
    print(f"done in {time.perf_counter() - t0:.1f} s")
    if failures:
        print("FAILURES:")
        for f in failures:
            print("  ", f)
        sys.exit(1)
    print("all targets met")


if __name__ == "__main__":
    main()
