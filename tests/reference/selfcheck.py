"""Self-check of the reference implementation.

Run from the repository root as ``python tests/reference/selfcheck.py``
(``--quick`` for a smaller grid).  Compares

1. ``scipy_map.sweep_angle`` with ``mp_sweep.sweep_angle_mp`` (30 digits) for
   the three spring laws over a spread of parameters, with delta within 1e-9,
   1e-6 and 1e-3 of both ends of the touchdown range and v above the linear
   spring's change of type v_c = eta0 sqrt(k/m) (including v at and next to v_c);
2. the air-spring closed form (A.2) (double) with the mp quadrature, and the
   printed (A.2)/(A.3) evaluated with mpmath with the mp quadrature;
3. ``turning_point`` with ``turning_point_mp``;
4. mp at 30 digits with mp at 45 digits;
5. ``sweep_angle_ddelta`` (finite differences) with an mp central difference;
6. ``return_map`` with the literal (2.18)-(2.20) evaluated in mpmath with the
   mp sweep, plus fixed-point symmetry and status codes.

Prints the maximum errors and exits non-zero if a target is missed.
"""

import math
import os
import sys
import time

from mpmath import mp

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import mp_sweep as M
import scipy_map as S

TARGET_SWEEP = 1e-11  # |scipy - mp|
TARGET_CLOSED = 1e-13  # |closed form (double) - mp|
TARGET_MP_FORMS = 1e-25  # |printed (A.2)/(A.3) in mp - mp quadrature|
TARGET_MP_SELF = 1e-28  # |mp(30) - mp(45)|
TARGET_ZB = 1e-14  # relative error of zeta_b
TARGET_FD = 1e-7  # FD derivative vs mp derivative, relative (loose)
TARGET_MAP = 1e-11  # delta_{n+1}, delta_lo, v_lo vs literal formulas in mp


def delta_grid(beta, quick):
    lo, hi = beta - math.pi / 2, beta
    offs = [1e-6, 1e-3] if quick else [1e-9, 1e-6, 1e-3]
    n_in = 5 if quick else 9
    ds = [lo + o for o in offs] + [hi - o for o in offs]
    ds += [lo + (hi - lo) * (i + 1) / (n_in + 1) for i in range(n_in)]
    return sorted(ds)


def param_sets(quick):
    """(law, p, m, eta0, beta, [v...])"""
    vs = [1.75, 3.5, 5.0, 6.0, 20.0, 50.0]
    sets = [
        ("linear", 100.0, 1.0, 1.5, 1.25, [*vs, 14.99, 15.0, 15.01]),  # Fig. 3/6/7; v_c = 15
        ("linear", 10.0, 1.0, 1.25, math.pi / 4, [2.0, 3.95, 10.0]),  # Fig. 9; v_c = 3.953
        ("linear", 654.0, 2.5, 1.5, math.pi / 4, [3.0, 30.0]),
        ("air", 23.0, 1.0, 1.5, 1.25, vs),  # Fig. 10/11 (as printed)
        ("air", 23.0, 1.0, 1.25, 1.25, [3.95, 8.0]),  # eta0 = 1.25: see the paper notes
        ("air", 2.0, 1.7, 1.0, math.pi / 4, [0.5, 4.0]),
        ("air_lls", 5.0, 1.0, 1.5, 1.25, vs),
        ("air_lls", 0.5, 2.0, 1.0, 1.0, [0.3, 3.0]),
    ]
    if quick:
        sets = [(law, p, m, e, b, v[::2]) for law, p, m, e, b, v in sets]
    return sets


def main():
    quick = "--quick" in sys.argv
    ok = True
    t0 = time.time()

    def report(name, value, target, extra=""):
        nonlocal ok
        flag = "ok" if value <= target else "FAIL"
        if value > target:
            ok = False
        print(f"  {name:58s} {value:10.3e}  (target {target:.0e}) {flag} {extra}")

    # 1-3: sweep angle, closed form, turning point -----------------------------
    print("1. sweep angle: scipy_map vs mp_sweep (30 digits)")
    worst = {}
    worst_rel = {}
    worst_zb = {}
    n = 0
    cf_err = 0.0
    cf_mp_err = mp.mpf(0)
    for law, p, m, eta0, beta, vs in param_sets(quick):
        for v in vs:
            for d in delta_grid(beta, quick):
                args = (law, p, m, eta0, beta, v, d)
                ref = M.sweep_angle_mp(*args)
                got = S.sweep_angle(*args)
                err = abs(got - float(ref))
                rel = err / float(ref)
                n += 1
                key = law
                if err > worst.get(key, (0.0,))[0]:
                    worst[key] = (err, args)
                if rel > worst_rel.get(key, (0.0,))[0]:
                    worst_rel[key] = (rel, args)
                zb = S.turning_point(*args)
                zb_ref = M.turning_point_mp(*args)
                zrel = abs(zb - float(zb_ref)) / float(zb_ref)
                if zrel > worst_zb.get(key, (0.0,))[0]:
                    worst_zb[key] = (zrel, args)
                if law == "air":
                    cf = S.air_sweep_closed_form(p, m, eta0, beta, v, d)
                    cf_err = max(cf_err, abs(cf - float(ref)))
                    with mp.workdps(50):
                        for form in ("A.2", "A.3"):
                            e = abs(
                                M.air_sweep_closed_form_mp(p, m, eta0, beta, v, d, form=form) - ref
                            )
                            cf_mp_err = max(cf_mp_err, e)
    print(f"  ({n} points)")
    for law in S.LAWS:
        e, a = worst[law]
        report(f"max |dpsi_scipy - dpsi_mp|, {law}", e, TARGET_SWEEP, f"at {a[1:]}")
    for law in S.LAWS:
        e, a = worst_rel[law]
        print(f"  {'max relative error, ' + law:58s} {e:10.3e}  at {a[1:]}")
    print("2. air spring closed form")
    report("max |(A.2) double (atan2 form) - mp quadrature|", cf_err, TARGET_CLOSED)
    report("max |printed (A.2), (A.3) in mp - mp quadrature|", float(cf_mp_err), TARGET_MP_FORMS)
    print("3. turning point")
    for law in S.LAWS:
        e, a = worst_zb[law]
        report(f"max rel |zeta_b - zeta_b_mp|, {law}", e, TARGET_ZB, f"at {a[1:]}")

    # 4: mp self-consistency ---------------------------------------------------
    print("4. mp_sweep at 30 vs 45 digits")
    sub = [
        ("linear", 100.0, 1.0, 1.5, 1.25, 50.0, 1.25 - 1e-9),
        ("linear", 100.0, 1.0, 1.5, 1.25, 15.0, 1.25 - 1e-9),
        ("linear", 100.0, 1.0, 1.5, 1.25, 1.75, 1.25 - math.pi / 2 + 1e-9),
        ("linear", 10.0, 1.0, 1.25, math.pi / 4, 3.95, 0.2),
        ("air", 23.0, 1.0, 1.5, 1.25, 3.5, 0.4),
        ("air_lls", 5.0, 1.0, 1.5, 1.25, 6.0, 1.25 - 1e-6),
    ]
    e_self = mp.mpf(0)
    for args in sub:
        with mp.workdps(60):
            e_self = max(
                e_self, abs(M.sweep_angle_mp(*args, dps=30) - M.sweep_angle_mp(*args, dps=45))
            )
    report("max |mp(30) - mp(45)|", float(e_self), TARGET_MP_SELF)

    # 5: derivative ------------------------------------------------------------
    print("5. sweep_angle_ddelta (Richardson FD) vs mp central difference")
    e_fd = 0.0
    fd_pts = [
        ("linear", 100.0, 1.0, 1.5, 1.25, 5.0, 0.3),
        ("linear", 100.0, 1.0, 1.5, 1.25, 20.0, 0.9),
        ("linear", 100.0, 1.0, 1.5, 1.25, 3.5, 1.25 - math.pi / 2 + 1e-6),
        ("air", 23.0, 1.0, 1.5, 1.25, 5.0, 0.3),
        ("air_lls", 5.0, 1.0, 1.5, 1.25, 5.0, 1.2),
    ]
    for args in fd_pts:
        fd = S.sweep_angle_ddelta(*args)
        with mp.workdps(40):
            h = mp.mpf("1e-15")
            d = mp.mpf(args[-1])
            ex = (
                M.sweep_angle_mp(*args[:-1], d + h, dps=40)
                - M.sweep_angle_mp(*args[:-1], d - h, dps=40)
            ) / (2 * h)
        e_fd = max(e_fd, abs(fd - float(ex)) / max(1.0, abs(float(ex))))
    report("max |FD - mp| / max(1, |d dpsi/d delta|)", e_fd, TARGET_FD)

    # 6: return map ------------------------------------------------------------
    print("6. return_map vs literal (2.18)-(2.20) in mpmath")
    e_map = 0.0
    counts = {k: 0 for k in S.STATUS}
    inv = {v: k for k, v in S.STATUS.items()}
    g_cases = [
        ("linear", 100.0, 1.0, 1.5, 1.25, 9.81, [1.75, 3.5, 5.0, 6.0]),
        ("air", 23.0, 1.0, 1.5, 1.25, 9.81, [1.75, 3.5, 6.0]),
        ("air_lls", 5.0, 1.0, 1.5, 1.25, 9.81, [2.0, 6.0]),
        ("linear", 100.0, 1.0, 1.5, 1.25, 0.0, [5.0]),
        ("linear", 100.0, 1.0, 1.5, 1.0, 9.81, [1.0, 1.5]),  # NO_LIFTOFF_ENERGY gaps (paper notes)
    ]
    for law, p, m, eta0, beta, g, vs in g_cases:
        for v in vs:
            for d in [*delta_grid(beta, True), beta + 0.1, beta - math.pi / 2 - 0.1]:
                r = S.return_map(law, p, m, eta0, beta, g, v, d)
                counts[inv[r["status"]]] += 1
                if r["status"] == S.STATUS["TOUCHDOWN_OUT_OF_RANGE"]:
                    assert all(
                        math.isnan(r[k]) for k in ("v", "delta", "v_lo", "delta_lo", "sweep")
                    )
                    continue
                with mp.workdps(40):
                    dpsi = M.sweep_angle_mp(law, p, m, eta0, beta, v, d, dps=40)
                    bm, vm, dm, gm, em = (mp.mpf(x) for x in (beta, v, d, g, eta0))
                    vlo2 = vm**2 + 2 * gm * em * (mp.sin(bm) - mp.sin(bm + dpsi))  # (2.14)
                    dlo = dm + mp.pi - dpsi - 2 * bm  # (2.16)
                    no_energy = r["status"] == S.STATUS["NO_LIFTOFF_ENERGY"]
                    assert (vlo2 < 0) == no_energy, (law, v, d, r)
                    if no_energy:
                        assert all(math.isnan(r[k]) for k in ("v", "delta", "v_lo", "delta_lo"))
                        continue
                    e_map = max(
                        e_map,
                        abs(r["v_lo"] - float(mp.sqrt(vlo2))),
                        abs(r["delta_lo"] - float(dlo)),
                    )
                    if r["status"] in (S.STATUS["OK"], S.STATUS["STUMBLE"]) and gm > 0:
                        # (2.25)/(2.26) when delta_lo > 0; a downward liftoff below h_td stumbles
                        drop = 2 * gm * em * (mp.sin(bm) - mp.sin(bm + dpsi))
                        if dlo > 0:
                            stumble = mp.sin(dlo) ** 2 < drop / (vm**2 + drop)
                        else:
                            stumble = drop > 0
                        assert stumble == (r["status"] == S.STATUS["STUMBLE"]), (law, v, d, r)
                    if r["status"] != S.STATUS["OK"]:
                        assert math.isnan(r["v"]) and math.isnan(r["delta"])
                        continue
                    cosn = mp.sqrt(
                        1 - 2 * gm * em / vm**2 * (mp.sin(bm + dpsi) - mp.sin(bm))
                    ) * mp.cos(dlo)  # (2.20)
                    e_map = max(e_map, abs(r["delta"] - float(mp.acos(cosn))), abs(r["v"] - v))
    report("max |return_map - literal formulas| (v_lo, delta_lo, delta)", e_map, TARGET_MAP)
    print("  status counts:", counts)
    # fixed points are reflection symmetric: delta_lo = delta_next = delta (section 2.1.3)
    from scipy.optimize import brentq

    law, p, m, eta0, beta, g, v = "linear", 100.0, 1.0, 1.5, 1.25, 9.81, 5.0
    lo = beta - math.pi / 2
    ds = [lo + (math.pi / 2) * (i + 0.5) / 100 for i in range(100)]
    f = [S.sweep_angle(law, p, m, eta0, beta, v, d) - (math.pi - 2 * beta) for d in ds]
    e_fp = 0.0
    nfp = 0
    for i in range(len(ds) - 1):
        if f[i] * f[i + 1] < 0:
            dfp = brentq(
                lambda d: S.sweep_angle(law, p, m, eta0, beta, v, d) - (math.pi - 2 * beta),
                ds[i],
                ds[i + 1],
                xtol=1e-15,
                rtol=1e-15,
            )
            r = S.return_map(law, p, m, eta0, beta, g, v, dfp)
            e_fp = max(e_fp, abs(r["delta"] - dfp), abs(r["delta_lo"] - dfp))
            nfp += 1
    report(f"fixed points (n={nfp}, k=100, v=5): |delta_next - delta|", e_fp, 1e-12)
    if nfp != 2:
        print("  FAIL: expected two fixed points")
        ok = False

    print(f"done in {time.time() - t0:.1f} s: {'ALL OK' if ok else 'SOME TARGETS MISSED'}")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
