"""High-precision (mpmath) evaluation of the sweep angle (2.10).

Deliberately a different route from ``scipy_map`` so that the two check each
other:

* the radicand is used in the form Q(zeta) = zeta^2 - 2 zeta^2 V(zeta)/(m v^2)
  - a^2 (a = eta0 sin(beta - delta)) straight from the potential, with no
  hand-expanded per-law formulas;
* the turning point zeta_b (largest root of Q below eta0) is bracketed and
  found by plain bisection at an elevated working precision (extra digits for
  the cancellation near glancing contact and near delta = beta);
* the divided difference D(zeta) = Q(zeta)/(zeta - zeta_b) is evaluated as
  int_0^1 Q'(zeta_b + t (zeta - zeta_b)) dt by 3-point Gauss-Legendre, which
  is exact because zeta^2 V(zeta) is a polynomial of degree <= 4 for all three
  laws (Q' has degree <= 3);
* the substitution is zeta = zeta_b / cos(phi), phi in [0, arccos(zeta_b/eta0)]
  (the substitution of the core), which gives

      dpsi = int_0^phi_max 2 sqrt(2) a cos(phi/2) sqrt(zeta) / (zeta_b sqrt(D(zeta))) dphi,

  an integrand that is identically 2 when V = 0;
* mp.quad (tanh-sinh) on [0, phi_max], split at phi_j = arccos(zeta_b/zeta_j)
  for geometric zeta_j = eta0/2^j when zeta_b << eta0 (these cluster at
  phi_max, where zeta changes fast) and at zeta - zeta_b = (eta0 - zeta_b)/4^j
  when D(zeta_b) << D(eta0) (near the linear spring's change of type).
"""

import mpmath
from mpmath import mp

__all__ = ["air_sweep_closed_form_mp", "sweep_angle_mp", "turning_point_mp"]

LAWS = ("linear", "air", "air_lls")

# 3-point Gauss-Legendre on [0, 1]: nodes 1/2 +- sqrt(15)/10, 1/2; weights 5/18, 5/18, 4/9


def _V(law, p, z, eta0):
    if law == "linear":
        return p / 2 * (z - eta0) ** 2
    if law == "air":
        return p / 2 * (1 / z**2 - 1 / eta0**2)
    if law == "air_lls":
        return p / 2 * (1 / z - 1 / eta0) ** 2
    raise ValueError(f"unknown spring law {law!r}")


def _dV(law, p, z, eta0):
    if law == "linear":
        return p * (z - eta0)
    if law == "air":
        return -p / z**3
    if law == "air_lls":
        return -p * (1 / z - 1 / eta0) / z**2
    raise ValueError(f"unknown spring law {law!r}")


def _problem(law, p, m, eta0, beta, v, delta, extra_digits):
    """Convert inputs exactly and set up Q, Q' at the current precision."""
    p, m, eta0, beta, v, delta = (mp.mpf(x) for x in (p, m, eta0, beta, v, delta))
    if law not in LAWS:
        raise ValueError(f"unknown spring law {law!r}")
    theta = beta - delta
    if not (0 < theta < mp.pi / 2):
        return None
    a = eta0 * mp.sin(theta)
    two_over_mv2 = 2 / (m * v * v)

    def Q(z):
        return z * z - two_over_mv2 * z * z * _V(law, p, z, eta0) - a * a

    def dQ(z):
        return 2 * z - two_over_mv2 * (2 * z * _V(law, p, z, eta0) + z * z * _dV(law, p, z, eta0))

    return dict(a=a, eta0=eta0, Q=Q, dQ=dQ, theta=theta)


def _turning_point(pb):
    """Bisection for the largest root of Q in (0, eta0)."""
    Q, eta0 = pb["Q"], pb["eta0"]
    hi = eta0  # Q(eta0) = eta0^2 cos^2(theta) > 0
    lo = eta0 / 2
    n = 0
    while Q(lo) >= 0:
        hi = lo  # Q has a single sign change on (0, eta0] for all three laws
        lo /= 2
        n += 1
        if n > 10 * mp.prec:
            raise ArithmeticError("cannot bracket the turning point")
    # Q < 0 on (0, lo] is not needed: Q changes sign exactly once on [lo, eta0]
    tol = eta0 * mp.mpf(2) ** (-mp.prec + 4)
    while hi - lo > tol:
        mid = (lo + hi) / 2
        if Q(mid) >= 0:
            hi = mid
        else:
            lo = mid
    return (lo + hi) / 2


def _extra_digits(law, p, m, eta0, beta, v, delta):
    """Digits lost to cancellation.

    About 2 log10(eta0/b) near glancing contact and log10(eta0/a) near delta = beta.
    """
    with mp.workdps(30):
        th = mp.mpf(beta) - mp.mpf(delta)
        sa = abs(mp.sin(th))
        sb = abs(mp.cos(th))
        ex = 0
        if sb > 0:
            ex = max(ex, int(2 * -mp.log10(sb)) + 1)
        if sa > 0:
            ex = max(ex, int(-mp.log10(sa)) + 1)
    return ex


def turning_point_mp(law, p, m, eta0, beta, v, delta, dps=30):
    """Midstance leg length zeta_b of (2.10) at ``dps`` significant digits.

    The largest root below eta0 of zeta^2 (1 - 2V/(m v^2)) - eta0^2
    sin^2(beta - delta) (energy balance (B.2); (A.1) for the air law), by
    bisection at dps + 20 + (digits lost to cancellation) digits.

    Returns
    -------
    mpmath.mpf
        zeta_b (carrying the working precision), or mp.nan if
        delta is outside (beta - pi/2, beta).
    """
    ex = _extra_digits(law, p, m, eta0, beta, v, delta)
    with mp.workdps(dps + 20 + ex):
        pb = _problem(law, p, m, eta0, beta, v, delta, ex)
        if pb is None:
            return mp.nan
        zb = _turning_point(pb)
    return zb


def sweep_angle_mp(law, p, m, eta0, beta, v, delta, dps=30):
    """Sweep angle dpsi(v, delta) of (2.10) with mpmath at ``dps`` digits.

    Parameters
    ----------
    law : {"linear", "air", "air_lls"}
        Spring law (see ``scipy_map.potential``).
    p, m, eta0, beta, v, delta : float or mpmath.mpf
        As in ``scipy_map.sweep_angle``; Python floats are converted exactly.
    dps : int, optional
        Target number of correct decimal digits (default 30).

    Returns
    -------
    mpmath.mpf
        dpsi (mp.nan if delta is not strictly inside (beta - pi/2, beta)).
        The global mpmath precision is left untouched.

    Notes
    -----
    Turning point by bisection at dps + 20 + extra digits; integral by
    tanh-sinh after zeta = zeta_b / cos(phi) (module docstring).  A
    RuntimeWarning-free result has a quadrature error estimate below
    10^-(dps+2).
    """
    ex = _extra_digits(law, p, m, eta0, beta, v, delta)
    wp = dps + 20 + ex
    with mp.workdps(wp):
        pb = _problem(law, p, m, eta0, beta, v, delta, ex)
        if pb is None:
            return mp.nan
        zb = _turning_point(pb)
        a, eta0_, dQ = pb["a"], pb["eta0"], pb["dQ"]
        s_b = eta0_ - zb
        phi_max = mp.atan2(mp.sqrt(s_b * (eta0_ + zb)), zb)
        r15 = mp.sqrt(15) / 10
        nodes = [
            (mp.mpf(1) / 2 - r15, mp.mpf(5) / 18),
            (mp.mpf(1) / 2, mp.mpf(4) / 9),
            (mp.mpf(1) / 2 + r15, mp.mpf(5) / 18),
        ]

        def D(dz):  # (Q(zb + dz) - Q(zb)) / dz, exact for polynomial Q of degree <= 6
            return sum(w * dQ(zb + t * dz) for t, w in nodes)

        pref = 2 * mp.sqrt(2) * a / zb

        def integrand(phi):
            c = mp.cos(phi)
            z = zb / c
            dz = 2 * zb * mp.sin(phi / 2) ** 2 / c  # z - zb
            return pref * mp.cos(phi / 2) * mp.sqrt(z / D(dz))

        pts = {mp.mpf(0), phi_max}
        if zb < eta0_ / 8:
            zj = eta0_ / 2
            while zj > 2 * zb:
                pts.add(mp.acos(zb / zj))
                zj /= 2
        d_mid, d_out = D(mp.mpf(0)), D(s_b)
        if d_mid < d_out / 64:
            j = 1
            while True:
                dz = s_b / mp.mpf(4) ** j
                if dz * d_out < d_mid * s_b / 16 or j > 200:
                    break
                pts.add(mp.acos(zb / (zb + dz)))
                j += 1
        pts = sorted(pts)
        with mp.workdps(dps + 15):
            val, err = mp.quad(integrand, pts, method="tanh-sinh", error=True, maxdegree=10)
        if err > mp.mpf(10) ** (-(dps + 2)):
            import warnings

            warnings.warn(
                f"sweep_angle_mp: quadrature error estimate {mpmath.nstr(err, 3)}",
                RuntimeWarning,
                stacklevel=2,
            )
    return val


def air_sweep_closed_form_mp(c, m, eta0, beta, v, delta, dps=30, form="A.2"):
    """Closed-form air-spring sweep, (A.2) or (A.3), evaluated with mpmath.

    ``form="A.2"``: 2 p/sqrt(mc + p^2) arccos(sqrt((p^2 + mc)/(m^2 v^2 eta0^2 + mc)));
    ``form="A.3"``: 2 sqrt(1 - c^/z^^2) arccos(z^), c~ = c/(m eta0^2 v^2),
    z = sin(beta - delta), c^ = c~/(1 + c~), z^ = sqrt((z^2 + c~)/(1 + c~)).
    The arccos is evaluated literally (at elevated precision); this is the
    printed formula, used to check the mp quadrature and the paper.
    """
    with mp.workdps(2 * dps + 20):
        c, m, eta0, beta, v, delta = (mp.mpf(x) for x in (c, m, eta0, beta, v, delta))
        th = beta - delta
        if not (0 < th < mp.pi / 2):
            return mp.nan
        if form == "A.2":
            pp = m * eta0 * v * mp.sin(th)
            res = (
                2
                * pp
                / mp.sqrt(m * c + pp**2)
                * mp.acos(mp.sqrt((pp**2 + m * c) / (m**2 * v**2 * eta0**2 + m * c)))
            )
        elif form == "A.3":
            ct = c / (m * eta0**2 * v**2)
            z = mp.sin(th)
            ch = ct / (1 + ct)
            zh = mp.sqrt((z**2 + ct) / (1 + ct))
            res = 2 * mp.sqrt(1 - ch / zh**2) * mp.acos(zh)
        else:
            raise ValueError("form must be 'A.2' or 'A.3'")
    return res
