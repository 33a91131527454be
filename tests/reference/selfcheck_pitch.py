"""Self-check of the pitching reference ``scipy_pitch``.

Run from the repository root as ``python tests/reference/selfcheck_pitch.py``.
Prints a summary and exits non-zero if a target is missed:

0. (2.4) re-derived: (a) sympy: eta^2 of (2.1) equals |H|^2 of the Cartesian
   hip, T of (2.2) equals m/2 |G'|^2 + I/2 theta'^2, and the Euler-Lagrange
   equations of L = T - V_tot (2.2)-(2.3) (generic V) are satisfied by the
   printed (2.4) accelerations; (b) mpmath (30 digits) finite-difference
   Euler-Lagrange residual of a Lagrangian written from the Cartesian hip
   position (not from (2.1)) at the accelerations of the reference's RHS;
1. d = 0 (and d = 1e-9) against ``scipy_gravity.return_map`` for random cases
   of each law; for d = 1e-9 the difference is O(d) (touchdown COM shifted by
   d, pitch torque O(d)), so it is checked to be linear in d;
2. energy conservation at liftoff and next touchdown, random d > 0, both
   protocols;
3. an independent Cartesian rigid-body stance (COM m a = F - m g, I theta'' =
   torque of F = -V'(eta) H/eta applied at H, other event strategy) against the
   polar one;
4. Figure 5 parameters: a few strides from (v, delta, 0, 0), both protocols,
   and a period-1 gait found by fsolve (printed, not asserted);
5. the flight root finder: closed form for omega = 0, grazing, the zero at
   t = 0, two falling crossings (body protocol, fast spin);
6. one example of each status, and the timing of a call.
"""

import math
import os
import sys
import time

import numpy as np
from scipy import optimize
from scipy.integrate import solve_ivp

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import scipy_gravity as G
import scipy_pitch as P

ST = P.STATUS
NAME = {v: k for k, v in ST.items()}
LIFTED = (ST["OK"], ST["REVERSAL"], ST["STUMBLE"])

TARGET_EL = 1e-13  # relative Euler-Lagrange residual (mpmath FD)
TARGET_D0 = 1e-10  # d = 0 vs scipy_gravity: v (rel), delta, theta, sweep, v_lo, delta_lo
TARGET_LIN = 0.05  # |D(2d) - 2 D(d)| / |D(d)| for d = 1e-9
TARGET_ENERGY = 1e-10  # relative
TARGET_CART = 1e-9  # polar vs Cartesian liftoff state
TARGET_FLIGHT = 1e-13  # closed-form flight time (relative)

failures = []
timings = []


def check(label, err, target):
    ok = err <= target
    if not ok:
        failures.append(f"{label}: {err:.3g} > {target:.3g}")
    return "ok" if ok else "FAIL"


def timed_map(*args, **kw):
    t0 = time.perf_counter()
    r = P.return_map(*args, **kw)
    timings.append(time.perf_counter() - t0)
    return r


def law_param(law, kk, eta0):
    """Spring parameter with V''(eta0) = kk."""
    return {"linear": kk, "air": kk * eta0**4 / 3.0, "air_lls": kk * eta0**4}[law]


# ----------------------------------------------------------------------------
# 0. derivation of (2.4)
# ----------------------------------------------------------------------------
def section0():
    print("0. (2.4) from the Lagrangian (2.2)-(2.3) with eta from (2.1)")
    try:
        import sympy as sp
    except ImportError:
        sp = None
        print("   (a) sympy not installed: skipped")
    if sp is not None:
        t = sp.symbols("t")
        m, g, d, inertia = sp.symbols("m g d I", positive=True)
        zf, pf, hf = (sp.Function(n)(t) for n in ("zeta", "psi", "theta"))
        Vp = sp.Function("Vp")

        class V(sp.Function):  # generic spring potential with V' = Vp
            def fdiff(self, argindex=1):
                return Vp(self.args[0])

        eta21 = sp.sqrt(d**2 + zf**2 + 2 * d * zf * sp.cos(pf + hf))  # (2.1)
        gx, gy = zf * sp.sin(pf), zf * sp.cos(pf)
        hx, hy = gx - d * sp.sin(hf), gy + d * sp.cos(hf)
        e1 = sp.simplify(sp.expand_trig(sp.expand(hx**2 + hy**2 - eta21**2)))
        T22 = m / 2 * (zf.diff(t) ** 2 + zf**2 * pf.diff(t) ** 2) + inertia / 2 * hf.diff(t) ** 2
        Tc = m / 2 * (gx.diff(t) ** 2 + gy.diff(t) ** 2) + inertia / 2 * hf.diff(t) ** 2
        e2 = sp.simplify(Tc - T22)
        L = T22 - (m * g * zf * sp.cos(pf) + V(eta21))
        el = [sp.diff(L.diff(q.diff(t)), t) - L.diff(q) for q in (zf, pf, hf)]
        W = sp.Symbol("W")  # V'(eta)
        eta_s = sp.Symbol("eta", positive=True)
        zdd = zf * pf.diff(t) ** 2 - g * sp.cos(pf) - W / (m * eta_s) * (zf + d * sp.cos(pf + hf))
        pdd = (
            -2 * zf.diff(t) * pf.diff(t) + g * sp.sin(pf) + d * W / (m * eta_s) * sp.sin(pf + hf)
        ) / zf
        hdd = d * zf * W / (eta_s * inertia) * sp.sin(pf + hf)
        subs_acc = {zf.diff(t, 2): zdd, pf.diff(t, 2): pdd, hf.diff(t, 2): hdd}
        res = []
        for e in el:
            e = e.subs(Vp(eta21), W).subs(subs_acc).subs(eta21, eta_s)
            res.append(sp.simplify(e))
        ok = e1 == 0 and e2 == 0 and all(r == 0 for r in res)
        if not ok:
            failures.append(f"sympy derivation: {e1}, {e2}, {res}")
        print(
            f"   (a) sympy: |H|^2 - eta(2.1)^2 = {e1}, T_cart - T(2.2) = {e2},"
            f" EL residuals at (2.4) = {res}  [{'ok' if ok else 'FAIL'}]"
        )

    # (b) mpmath finite-difference Euler-Lagrange residual, Cartesian Lagrangian
    import mpmath as mp

    mp.mp.dps = 30
    rng = np.random.default_rng(20030508)
    worst = 0.0
    for law in P.LAWS:
        for _ in range(3):
            m, eta0, g = rng.uniform(0.5, 2.0), rng.uniform(1.0, 1.5), 9.81
            d, inertia = rng.uniform(0.05, 0.4), rng.uniform(0.01, 0.2)
            p = law_param(law, rng.uniform(50.0, 300.0), eta0)
            z, ps, th = rng.uniform(0.7, 1.2) * eta0, rng.uniform(-0.6, 0.6), rng.uniform(-0.5, 0.5)
            zd, pd, td = rng.uniform(-2, 2), rng.uniform(1, 6), rng.uniform(-3, 3)
            acc = P._polar_rhs(law, p, m, eta0, g, d, inertia)([z, ps, th, zd, pd, td])[3:]

            def Vmp(eta, law=law, p=p, eta0=eta0):
                if law == "linear":
                    return p / 2 * (eta - eta0) ** 2
                if law == "air":
                    return p / 2 * (1 / eta**2 - 1 / mp.mpf(eta0) ** 2)
                return p / 2 * (1 / eta - 1 / mp.mpf(eta0)) ** 2

            def Lag(z, ps, th, zd, pd, td, m=m, g=g, d=d, inertia=inertia, Vmp=Vmp):
                gx, gy = z * mp.sin(ps), z * mp.cos(ps)
                vx = zd * mp.sin(ps) + z * pd * mp.cos(ps)
                vy = zd * mp.cos(ps) - z * pd * mp.sin(ps)
                hx, hy = gx - d * mp.sin(th), gy + d * mp.cos(th)  # hip, Cartesian
                eta = mp.sqrt(hx**2 + hy**2)
                return m / 2 * (vx**2 + vy**2) + inertia / 2 * td**2 - m * g * gy - Vmp(eta)

            x = [mp.mpf(a) for a in (z, ps, th, zd, pd, td)]
            qd = x[3:]
            for i in range(3):
                terms = []
                for j in range(3):
                    o = [0] * 6
                    o[3 + i] += 1
                    o[j] += 1
                    terms.append(mp.diff(Lag, x, tuple(o)) * qd[j])
                    o = [0] * 6
                    o[3 + i] += 1
                    o[3 + j] += 1
                    terms.append(mp.diff(Lag, x, tuple(o)) * acc[j])
                o = [0] * 6
                o[i] = 1
                terms.append(-mp.diff(Lag, x, tuple(o)))
                r = abs(mp.fsum(terms)) / mp.fsum(abs(a) for a in terms)
                worst = max(worst, float(r))
    print(
        f"   (b) mpmath FD Euler-Lagrange residual of the Cartesian-hip Lagrangian at the"
        f" reference RHS (9 random states): worst relative {worst:.2e}"
        f"  [{check('EL residual', worst, TARGET_EL)}]"
    )
    print("   -> the printed (2.4) is the correct Euler-Lagrange system; no correction needed.")


# ----------------------------------------------------------------------------
# 1. d = 0 against scipy_gravity
# ----------------------------------------------------------------------------
def _vec(r):
    return np.array([r["v"], r["delta"], r["theta"], r["omega"]])


def section1():
    print("1. d = 0 (and d = 1e-9) vs scipy_gravity.return_map")
    rng = np.random.default_rng(12345)
    worst = 0.0
    worst_lin = 0.0
    n_ok = {law: 0 for law in P.LAWS}
    n_cmp = 0
    for law in P.LAWS:
        tries = 0
        while n_ok[law] < 5 and tries < 40:
            tries += 1
            m, eta0, beta, g = rng.uniform(0.5, 2), rng.uniform(1, 1.5), rng.uniform(0.9, 1.3), 9.81
            p = law_param(law, rng.uniform(15, 60) * m * g / eta0, eta0)
            v, delta = rng.uniform(4, 9), rng.uniform(-0.1, 0.5)
            inertia = rng.uniform(0.01, 0.1) * m * eta0**2
            q = G.return_map(law, p, m, eta0, beta, g, v, delta)
            for protocol, th, om in (
                ("inertial", rng.uniform(-0.3, 0.3), rng.uniform(-2, 2)),
                ("body", 0.0, 0.0),
            ):
                r = timed_map(law, p, m, eta0, beta, g, 0.0, inertia, protocol, v, delta, th, om)
                n_cmp += 1
                if r["status"] != q["status"]:
                    failures.append(f"d=0 status {NAME[r['status']]} vs {NAME[q['status']]}")
                    continue
                if q["status"] in LIFTED:
                    e = max(
                        abs(r["sweep"] - q["sweep"]),
                        abs(r["v_lo"] - q["v_lo"]) / v,
                        abs(r["delta_lo"] - q["delta_lo"]),
                        abs(r["t_stance"] - q["t_stance"]) / q["t_stance"],
                        abs(r["theta_lo"] - (th + om * q["t_stance"])),
                        abs(r["omega_lo"] - om),
                    )
                    worst = max(worst, e)
                if q["status"] == ST["OK"]:
                    t_all = q["t_stance"] + q["t_flight"]
                    e = max(
                        abs(r["v"] - q["v"]) / v,
                        abs(r["delta"] - q["delta"]),
                        abs(r["theta"] - (th + om * t_all)),
                        abs(r["omega"] - om),
                        abs(r["t_flight"] - q["t_flight"]) / q["t_flight"],
                    )
                    worst = max(worst, e)
                    if protocol == "inertial":
                        n_ok[law] += 1
                        # d = 1e-9, 2e-9: O(d) and linear in d
                        r1 = timed_map(
                            law, p, m, eta0, beta, g, 1e-9, inertia, protocol, v, delta, th, om
                        )
                        r2 = timed_map(
                            law, p, m, eta0, beta, g, 2e-9, inertia, protocol, v, delta, th, om
                        )
                        if r1["status"] != ST["OK"] or r2["status"] != ST["OK"]:
                            failures.append("d=1e-9 status not OK")
                            continue
                        D1, D2 = _vec(r1) - _vec(r), _vec(r2) - _vec(r)
                        nd = float(np.max(np.abs(D1)))
                        lin = float(np.max(np.abs(D2 - 2 * D1))) / max(nd, 1e-300)
                        worst_lin = max(worst_lin, lin)
                        if n_ok[law] == 1:
                            print(
                                f"   {law:8s} d=1e-9: |r(d) - r(0)| = {nd:.2e}"
                                f" (v {D1[0]:+.1e}, delta {D1[1]:+.1e}, theta {D1[2]:+.1e},"
                                f" omega {D1[3]:+.1e}); |D(2d) - 2 D(d)|/|D(d)| = {lin:.1e}"
                            )
    print(
        f"   {n_cmp} comparisons, OK cases per law {n_ok}; worst difference (d = 0) {worst:.2e}"
        f"  [{check('d=0 vs gravity', worst, TARGET_D0)}]"
    )
    print(
        f"   d = 1e-9: difference is O(d) (not 1e-10): linearity |D(2d) - 2 D(d)|/|D(d)|"
        f" worst {worst_lin:.2e}  [{check('d->0 linear', worst_lin, TARGET_LIN)}]"
    )
    for law, n in n_ok.items():
        if n < 3:
            failures.append(f"too few OK d=0 cases for {law}: {n}")


# ----------------------------------------------------------------------------
# 2. energy
# ----------------------------------------------------------------------------
def random_pitch_case(rng, law):
    m, eta0, beta, g = rng.uniform(0.5, 2), rng.uniform(1, 1.5), rng.uniform(0.9, 1.3), 9.81
    p = law_param(law, rng.uniform(15, 60) * m * g / eta0, eta0)
    d = rng.uniform(0.01, 0.25) * eta0
    inertia = 10 ** rng.uniform(-3, -1) * m * eta0**2
    v, delta = rng.uniform(4, 9), rng.uniform(-0.05, 0.45)
    th, om = rng.uniform(-0.2, 0.2), rng.uniform(-2, 2)
    return (law, p, m, eta0, beta, g, d, inertia), (v, delta, th, om)


def section2():
    print("2. energy conservation, d > 0, both protocols (relative to E at touchdown)")
    rng = np.random.default_rng(777)
    worst_lo = worst_td = 0.0
    count = {}
    for protocol in P.PROTOCOLS:
        for law in P.LAWS:
            n_lo = n_td = 0
            tries = 0
            while (n_td < 3 or n_lo < 3) and tries < 60:
                tries += 1
                par, s = random_pitch_case(rng, law)
                law, p, m, eta0, beta, g, d, inertia = par
                r = timed_map(*par, protocol, *s)
                if r["status"] not in LIFTED:
                    continue
                e_td = P.touchdown_energy(m, eta0, beta, g, d, inertia, protocol, *s)
                e_lo = P.energy(
                    law, p, m, eta0, g, d, inertia, r["x_lo"], r["y_lo"], r["vx_lo"], r["vy_lo"],
                    r["theta_lo"], r["omega_lo"],
                )  # fmt: skip
                worst_lo = max(worst_lo, abs(e_lo - e_td) / abs(e_td))
                n_lo += 1
                if r["status"] == ST["OK"]:
                    e_nx = P.touchdown_energy(
                        m,
                        eta0,
                        beta,
                        g,
                        d,
                        inertia,
                        protocol,
                        r["v"],
                        r["delta"],
                        r["theta"],
                        r["omega"],
                    )
                    worst_td = max(worst_td, abs(e_nx - e_td) / abs(e_td))
                    n_td += 1
            count[(protocol, law)] = (n_lo, n_td)
            if n_td == 0:
                failures.append(f"energy: no OK case for {protocol} {law}")
    print(f"   cases (liftoff, next touchdown): {count}")
    print(
        f"   worst |dE|/E at liftoff {worst_lo:.2e}"
        f"  [{check('energy lo', worst_lo, TARGET_ENERGY)}]"
        f"   at next touchdown {worst_td:.2e}  [{check('energy td', worst_td, TARGET_ENERGY)}]"
    )


# ----------------------------------------------------------------------------
# 3. Cartesian rigid body
# ----------------------------------------------------------------------------
def dV(law, p, eta, eta0):
    if law == "linear":
        return p * (eta - eta0)
    if law == "air":
        return -p / eta**3
    return -p * (1.0 / eta - 1.0 / eta0) / eta**2


def cartesian_stance(law, p, m, eta0, beta, g, d, inertia, protocol, v, delta, theta, omega):
    """Rigid body in Cartesian COM coordinates; liftoff found as: first the bottom
    (eta' = 0, +1), then eta = eta0 (+1) from there, both with a small max_step."""
    be = beta if protocol == "inertial" else beta - theta
    hx, hy = -eta0 * math.cos(be), eta0 * math.sin(be)
    x0, y0 = hx + d * math.sin(theta), hy - d * math.cos(theta)
    s0 = [x0, y0, theta, v * math.cos(delta), -v * math.sin(delta), omega]

    def parts(s):
        x, y, th, vx, vy, om = s
        rx, ry = -d * math.sin(th), d * math.cos(th)
        Hx, Hy = x + rx, y + ry
        eta = math.hypot(Hx, Hy)
        return x, y, th, vx, vy, om, rx, ry, Hx, Hy, eta

    def rhs(t, s):
        _x, _y, _th, vx, vy, om, rx, ry, Hx, Hy, eta = parts(s)
        f = -dV(law, p, eta, eta0) / eta
        Fx, Fy = f * Hx, f * Hy
        return [vx, vy, om, Fx / m, Fy / m - g, (rx * Fy - ry * Fx) / inertia]

    def ev_bottom(t, s):
        _x, _y, _th, vx, vy, om, rx, ry, Hx, Hy, _eta = parts(s)
        return Hx * (vx - om * ry) + Hy * (vy + om * rx)  # H . v_H

    def ev_lo(t, s):
        return parts(s)[-1] - eta0

    ev_bottom.terminal = ev_lo.terminal = True
    ev_bottom.direction = ev_lo.direction = 1.0
    w = math.sqrt(P._w2(law, p, m, eta0, d, inertia))
    h = min(eta0 / max(v, 1e-3), 1.0 / w) / 100.0
    kw = dict(method="DOP853", rtol=1e-13, atol=1e-13, max_step=h)
    a = solve_ivp(rhs, (0.0, 50.0), s0, events=[ev_bottom], **kw)
    tb, sb = a.t_events[0][0], a.y_events[0][0]
    b = solve_ivp(rhs, (tb, tb + 50.0), sb, events=[ev_lo], **kw)
    x, y, th, vx, vy, om = b.y_events[0][0]
    return dict(t_lo=b.t_events[0][0], x_lo=x, y_lo=y, vx_lo=vx, vy_lo=vy, theta_lo=th, omega_lo=om)


def section3():
    print("3. polar (2.4) vs an independent Cartesian rigid-body stance")
    rng = np.random.default_rng(4242)
    worst = 0.0
    cases = []
    for protocol in P.PROTOCOLS:
        for law in P.LAWS:
            n = 0
            while n < 2:
                par, s = random_pitch_case(rng, law)
                st = P.stance(*par, protocol, *s)
                if st["status"] == ST["OK"]:
                    cases.append((par, protocol, s))
                    n += 1
    k, m, eta0, beta, g = 100.0, 1.0, 1.5, 1.0, 9.81
    cases.append(
        (("linear", k, m, eta0, beta, g, 0.15, 2.25e-4), "inertial", (8.26, 0.12, 0.0, 0.0))
    )
    cases.append(
        (("linear", k, m, eta0, beta, g, 0.15, 2.25e-4), "body", (8.26, 0.1335, 0.01, 0.09))
    )
    for par, protocol, s in cases:
        st = P.stance(*par, protocol, *s)
        c = cartesian_stance(*par, protocol, *s)
        e = max(
            abs(st["t_lo"] - c["t_lo"]) / c["t_lo"],
            *(abs(st[q] - c[q]) for q in ("x_lo", "y_lo", "theta_lo")),
            *(abs(st[q] - c[q]) / par[3] * c["t_lo"] for q in ("vx_lo", "vy_lo", "omega_lo")),
        )
        worst = max(worst, e)
        print(
            f"   {par[0]:8s} {protocol:8s} d={par[6]:.3f} I={par[7]:.2e} v={s[0]:.2f}"
            f" delta={s[1]:+.3f}"
            f"  t_lo={st['t_lo']:.10f} theta_lo={st['theta_lo']:+.6f}  max diff {e:.1e}"
        )
    print(
        f"   worst (times rel., positions and velocity*t_lo / eta0) {worst:.2e}"
        f"  [{check('Cartesian', worst, TARGET_CART)}]"
    )


# ----------------------------------------------------------------------------
# 4. Figure 5
# ----------------------------------------------------------------------------
def section4():
    print("4. Figure 5 parameters: k=100, m=1, eta0=1.5, beta=1, g=9.81 (printed only)")
    k, m, eta0, beta, g = 100.0, 1.0, 1.5, 1.0, 9.81
    figs = (("a", 0.015, 2.25e-2, 7.93), ("b", 0.15, 2.25e-4, 8.26))
    for tag, d, inertia, v in figs:
        par = ("linear", k, m, eta0, beta, g, d, inertia)
        for protocol in P.PROTOCOLS:
            s = (v, 0.13, 0.0, 0.0)
            seq = []
            th_max = 0.0
            status = ST["OK"]
            for _ in range(8):
                r = timed_map(*par, protocol, *s)
                status = r["status"]
                if status != ST["OK"]:
                    break
                s = (r["v"], r["delta"], r["theta"], r["omega"])
                th_max = max(th_max, abs(r["theta"]), abs(r["theta_lo"]))
                seq.append(s)
            print(
                f"   ({tag}) d={d} I={inertia:g} {protocol:8s} from (v={v}, delta=0.13, 0, 0):"
                f" {len(seq)} OK strides, then {NAME[status] if status != ST['OK'] else 'OK'};"
                f" max |theta| at touchdown/liftoff {th_max:.3f}"
            )
            for i, q in enumerate(seq[:4]):
                print(
                    f"      stride {i + 1}: v={q[0]:.6f} delta={q[1]:+.6f} theta={q[2]:+.6f}"
                    f" omega={q[3]:+.6f}"
                )

            # a period-1 gait at this speed (3 unknowns; v then follows from energy)
            def F(x, par=par, protocol=protocol, v=v):
                r = P.return_map(*par, protocol, v, *x)
                if r["status"] != ST["OK"]:
                    return [1e3, 1e3, 1e3]
                return [r["delta"] - x[0], r["theta"] - x[1], r["omega"] - x[2]]

            guess = [0.147, 0.0, 0.0] if protocol == "inertial" else [0.12, 0.0, 0.0]
            sol, info, ier, _msg = optimize.fsolve(F, guess, full_output=True, xtol=1e-12)
            res = float(np.max(np.abs(info["fvec"])))
            if ier == 1 and res < 1e-9:
                r = P.return_map(*par, protocol, v, *sol)
                print(
                    f"      period-1 gait: delta={sol[0]:+.10f} theta={sol[1]:+.10f}"
                    f" omega={sol[2]:+.10f} (residual {res:.1e}); theta_lo={r['theta_lo']:+.6f}"
                    f" omega_lo={r['omega_lo']:+.6f} sweep={r['sweep']:.6f}"
                )
            else:
                print(
                    f"      period-1 gait: fsolve from {guess} did not converge"
                    f" (residual {res:.1e})"
                )


# ----------------------------------------------------------------------------
# 5. flight
# ----------------------------------------------------------------------------
def closed_form_flight(eta0, beta, g, d, protocol, y_lo, vy, theta):
    """omega = 0: f(t) = c0 + vy t - g t^2/2, c0 = y_lo + d cos theta - eta0 sin(beta_e)."""
    be = beta if protocol == "inertial" else beta - theta
    c0 = y_lo + d * math.cos(theta) - eta0 * math.sin(be)
    D = vy * vy + 2 * g * c0
    if D < 0:
        return None
    sq = math.sqrt(D)
    return (vy + sq) / g if vy >= 0 else 2 * c0 / (sq - vy)


def section5():
    print("5. flight root finder")
    rng = np.random.default_rng(99)
    eta0, beta, g = 1.5, 1.0, 9.81
    worst = 0.0
    n = 0
    for protocol in P.PROTOCOLS:
        for _ in range(20):
            d, th = rng.uniform(0, 0.3), rng.uniform(-0.3, 0.3)
            vx, vy = rng.uniform(1, 8), rng.uniform(-1.0, 3.0)
            be = beta if protocol == "inertial" else beta - th
            y_lo = eta0 * math.sin(be) - d * math.cos(th) + rng.uniform(-0.1, 0.3)
            t_ref = closed_form_flight(eta0, beta, g, d, protocol, y_lo, vy, th)
            fl = P.flight(eta0, beta, g, d, protocol, 0.0, y_lo, vx, vy, th, 0.0)
            if t_ref is None or (vy < 0 and y_lo + d * math.cos(th) < eta0 * math.sin(be)):
                if fl["status"] != ST["STUMBLE"]:
                    failures.append(f"flight: expected STUMBLE, got {NAME[fl['status']]}")
                continue
            if fl["status"] != ST["OK"]:
                failures.append(f"flight: expected OK, got {NAME[fl['status']]}")
                continue
            n += 1
            worst = max(worst, abs(fl["t_flight"] - t_ref) / t_ref)
    print(
        f"   omega = 0, {n} OK cases vs the quadratic formula: worst relative t error {worst:.2e}"
        f"  [{check('flight closed form', worst, TARGET_FLIGHT)}]"
    )

    # grazing: apex exactly at touchdown height (vy = 2, g = 8: rise 0.25 exactly)
    d, th, vy, gg = 0.1, 0.0, 2.0, 8.0
    y_td = eta0 * math.sin(beta) - d * math.cos(th)
    rows = []
    for label, dy, want in (
        ("apex = touchdown height", 0.0, "OK"),
        ("apex 1e-9 below", -1e-9, "STUMBLE"),
        ("apex 1e-9 above", 1e-9, "OK"),
    ):
        y_lo = y_td - 0.25 + dy
        fl = P.flight(eta0, beta, gg, d, "inertial", 0.0, y_lo, 3.0, vy, th, 0.0)
        got = NAME[fl["status"]]
        ok = got == want
        t_ref = closed_form_flight(eta0, beta, gg, d, "inertial", y_lo, vy, th)
        if ok and want == "OK":
            # grazing: t = vy/g = 0.25 to ~sqrt(rounding); 1e-9 above: the closed form
            tr = 0.25 if dy == 0.0 else t_ref
            tol = 1e-7 if dy == 0.0 else 1e-10
            ok = abs(fl["t_flight"] - tr) <= tol
        if not ok:
            failures.append(f"grazing {label}: {got}")
        rows.append(
            f"   grazing, {label:24s}: {got:8s} t={fl['t_flight']:.12f}"
            f" delta_next={fl['delta']:+.2e}"
            f"  [{'ok' if ok else 'FAIL'}]"
        )
    print("\n".join(rows))
    print(
        "   (decision: a tangency of the foot height with the ground is a touchdown,"
        " delta_next ~ 0)"
    )

    # the zero at t = 0: foot exactly at the ground at liftoff
    y_lo = eta0 * math.sin(beta) - d
    fl_up = P.flight(eta0, beta, g, d, "inertial", 0.0, y_lo, 5.0, 1.5, 0.0, 0.0)
    fl_dn = P.flight(eta0, beta, g, d, "inertial", 0.0, y_lo, 5.0, -1.5, 0.0, 0.0)
    ok_up = fl_up["status"] == ST["OK"] and abs(fl_up["t_flight"] - 2 * 1.5 / g) < 1e-12
    ok_dn = fl_dn["status"] == ST["STUMBLE"]
    if not (ok_up and ok_dn):
        failures.append("zero at t = 0 not skipped")
    print(
        f"   f(0) = 0, rising: {NAME[fl_up['status']]} t={fl_up['t_flight']:.15f} (2 vy/g ="
        f" {2 * 1.5 / g:.15f}); falling: {NAME[fl_dn['status']]} (zero at t = 0 skipped)"
        f"  [{'ok' if ok_up and ok_dn else 'FAIL'}]"
    )

    # two falling crossings: body protocol, fast spin
    d, th0, om = 0.1, 0.0, -12.0
    eta0b, betab = 1.0, 1.0
    y_lo = eta0b * math.sin(betab) - d + 0.05
    vy = 2.0
    fl = P.flight(eta0b, betab, g, d, "body", 0.0, y_lo, 4.0, vy, th0, om)
    tt = np.linspace(0.0, 2 * vy / g + 1.0, 2_000_001)
    thv = th0 + om * tt
    yy = y_lo + vy * tt - 0.5 * g * tt * tt
    hip = yy + d * np.cos(thv)
    foot = hip - eta0b * np.sin(betab - thv)
    falls = np.nonzero((foot[:-1] > 0) & (foot[1:] <= 0))[0]
    hip0 = np.nonzero(hip <= 0)[0]
    t_hip0 = tt[hip0[0]] if hip0.size else math.inf
    t_falls = [tt[i] for i in falls if tt[i] < t_hip0]
    ok = (
        len(t_falls) >= 2
        and fl["status"] == ST["OK"]
        and abs(fl["t_flight"] - t_falls[0]) <= 2 * (tt[1] - tt[0])
    )
    if not ok:
        failures.append(f"two crossings: {fl['status']} {fl['t_flight']} vs {t_falls[:3]}")
    print(
        f"   body protocol, omega={om}: falling crossings of the foot height before the hip lands"
        f" (brute force, 2e6 samples) at t = {', '.join(f'{t:.6f}' for t in t_falls[:4])};"
        f" flight() took t = {fl['t_flight']:.12f}  [{'ok' if ok else 'FAIL'}]"
    )
    # the same, with the first crossing made a near-tangency (two roots 1e-6 apart)
    # by lowering the liftoff height to the first local maximum of f
    fun = lambda t: foot_at(t, y_lo, vy, g, d, th0, om, eta0b, betab)  # noqa: E731
    dfun = lambda t: (  # noqa: E731
        vy - g * t - d * om * math.sin(th0 + om * t) + eta0b * om * math.cos(betab - th0 - om * t)
    )
    i_max = [i for i in range(1, len(tt) - 1) if foot[i] > foot[i - 1] and foot[i] >= foot[i + 1]]
    i_max = [i for i in i_max if tt[i] > 0.01]
    if i_max:
        tm = optimize.brentq(dfun, tt[i_max[0] - 1], tt[i_max[0] + 1], xtol=1e-15)
        shift = fun(tm) - 1e-12  # lower the curve so the max is 1e-12 above ground
        fl2 = P.flight(eta0b, betab, g, d, "body", 0.0, y_lo - shift, 4.0, vy, th0, om)
        ok2 = fl2["status"] == ST["OK"] and abs(fl2["t_flight"] - tm) < 1e-5
        if not ok2:
            failures.append(
                f"near-tangent crossing missed: {NAME[fl2['status']]} {fl2['t_flight']}"
            )
        print(
            f"   same spin, local max of f lowered to 1e-12 above ground at t={tm:.9f}:"
            f" {NAME[fl2['status']]} t = {fl2['t_flight']:.9f}  [{'ok' if ok2 else 'FAIL'}]"
        )


def foot_at(t, y_lo, vy, g, d, th0, om, eta0, beta):
    th = th0 + om * t
    return y_lo + vy * t - 0.5 * g * t * t + d * math.cos(th) - eta0 * math.sin(beta - th)


# ----------------------------------------------------------------------------
# 6. statuses and timing
# ----------------------------------------------------------------------------
def section6():
    print("6. statuses")
    k, m, eta0, beta, g = 100.0, 1.0, 1.5, 1.0, 9.81
    lin = ("linear", k, m, eta0, beta, g)
    ex = [
        ("OK", (*lin, 0.05, 0.02, "inertial"), (8.0, 0.15, 0.0, 0.0), {}),
        ("OK", (*lin, 0.05, 0.02, "body"), (8.0, 0.15, 0.05, -0.3), {}),
        (
            "FALL",
            ("linear", 5.0, m, eta0, beta, g, 0.05, 0.02, "inertial"),
            (3.0, 0.3, 0.0, 0.0),
            {},
        ),
        # valid touchdown, COM below the ground (d cos theta > eta0 sin beta_e): FALL at t = 0
        ("FALL", ("linear", k, m, eta0, 0.5, g, 1.0, 0.02, "inertial"), (5.0, -0.5, 0.0, 0.0), {}),
        (
            "REVERSAL",
            ("linear", 1000.0, m, eta0, beta, g, 0.05, 0.02, "inertial"),
            (1.0, 0.0, 0.0, 0.0),
            {},
        ),
        (
            "STUMBLE",
            ("linear", k, m, eta0, 1.25, g, 0.05, 0.02, "inertial"),
            (6.0, 0.1, 0.0, 0.0),
            {},
        ),
        ("TOUCHDOWN_OUT_OF_RANGE", (*lin, 0.0, 0.02, "inertial"), (8.0, 1.0, 0.0, 0.0), {}),
        ("TOUCHDOWN_OUT_OF_RANGE", (*lin, 0.05, 0.02, "body"), (8.0, 0.15, 1.2, 0.0), {}),
        ("NAN_INPUT", (*lin, 0.05, 0.02, "inertial"), (8.0, 0.15, math.nan, 0.0), {}),
        ("NO_LIFTOFF", (*lin, 0.05, 0.02, "inertial"), (8.0, 0.15, 0.0, 0.0), {"t_max": 0.05}),
        (
            "NUMERICAL_FAILURE",
            (*lin, 0.0, 0.02, "inertial"),
            (8.0, 1.0 - math.pi / 2 + 1e-7, 0.0, 0.0),
            {},
        ),
    ]
    for want, par, s, kw in ex:
        r = timed_map(*par, *s, **kw)
        got = NAME[r["status"]]
        ok = got == want and (want != "OK") == math.isnan(r["delta"])
        ok = ok and (r["status"] in LIFTED) == math.isfinite(r["v_lo"])
        if not ok:
            failures.append(f"status {want}: got {got}")
        print(
            f"   {want:22s} {par[0]} p={par[1]:g} beta={par[4]:g} d={par[6]:g} {par[8]:8s}"
            f" state={tuple(round(a, 4) for a in s)} {kw or ''} -> {got}"
            f"  [{'ok' if ok else 'FAIL'}]"
        )
    t = np.array(timings)
    print(
        f"   timing of {t.size} return_map calls: median {np.median(t) * 1e3:.1f} ms,"
        f" max {t.max() * 1e3:.1f} ms"
    )
    if np.median(t) > 0.5:
        failures.append(f"median call time {np.median(t):.2f} s")


def main():
    t0 = time.perf_counter()
    for sec in (section0, section1, section2, section3, section4, section5, section6):
        ts = time.perf_counter()
        sec()
        print(f"   ({time.perf_counter() - ts:.1f} s)")
    print(f"done in {time.perf_counter() - t0:.1f} s")
    if failures:
        print("FAILURES:")
        for f in failures:
            print("  ", f)
        sys.exit(1)
    print("all targets met")


if __name__ == "__main__":
    main()
