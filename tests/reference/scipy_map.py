"""Double-precision reference for the gravity-free SLIP return map (section 2.1).

Written from the paper's equations (2.7)-(2.26) and Appendix A only, with the
project's conventions (README).  Plain scalar Python (math + SciPy); clarity over speed.

Notation used throughout
------------------------
theta = beta - delta                  in (0, pi/2) for touchdown inside the range
a     = eta0 sin(theta)               (= p_psi / (m v), the impact parameter)
b     = eta0 cos(theta)               (b**2 = eta0**2 - a**2)
s     = eta0 - zeta                   (leg compression), s_b = eta0 - zeta_b
Q     = zeta**2 (1 - 2 V(zeta)/(m v**2)) - a**2   (= zeta**2 * radicand / v**2)

so that (2.10) reads  dpsi = 2 int_{zeta_b}^{eta0} a dzeta / (zeta sqrt(Q)).
For the three spring laws Q is, as a function of the compression s,

    linear   Q = b^2 - s(2 eta0 - s) - kappa (s (eta0 - s))^2,  kappa = k/(m v^2)
    air      Q = b^2 - s(2 eta0 - s) (1 + gamma/eta0^2),       gamma = c/(m v^2)
    air_lls  Q = b^2 - 2 eta0 s + (1 - gamma/eta0^2) s^2,      gamma = c/(m v^2)

and Q(s) = (s_b - s) E(s) with the divided difference E written out exactly:

    linear   E = (zeta + zeta_b) + kappa (zeta_b - s) (s zeta + s_b zeta_b)
               = w0 (zeta + zeta_b) + kappa [(zeta^2 + zeta_b^2)(s + s_b) + 2 eta0 zeta zeta_b]
             (w0 = 1 - kappa eta0^2; the form with less cancellation is used)
    air      E = (zeta + zeta_b) (1 + gamma/eta0^2)
    air_lls  E = (zeta + zeta_b) + (gamma/eta0^2) (s + s_b)

Substitution: s = s_b (1 - u^2), i.e. zeta = zeta_b + s_b u^2, u in [0, 1]
(the brief's zeta = zeta_b + (eta0 - zeta_b) u^2).  Then s_b - s = s_b u^2 and

    dpsi = 4 a sqrt(s_b) int_0^1 du / (zeta(u) sqrt(E(u))),

whose integrand is smooth and never evaluates a difference of nearly equal
numbers.  When zeta_b << eta0 (linear spring above the change of type near
delta = beta) or E(s_b) << E(0), the integrand varies on the scale
u_c = sqrt(min(zeta_b/eta0, E(s_b)/E(0))) near u = 0 and [0, 1] is split
geometrically at u_c, 2 u_c, 4 u_c, ...
"""

import itertools
import math
import warnings
from fractions import Fraction

import numpy as np
from scipy import integrate, optimize

__all__ = [
    "LAWS",
    "STATUS",
    "air_sweep_closed_form",
    "potential",
    "return_map",
    "sweep_angle",
    "sweep_angle_ddelta",
    "turning_point",
]

STATUS = {
    "OK": 0,
    "TOUCHDOWN_OUT_OF_RANGE": 1,
    "NO_LIFTOFF_ENERGY": 2,
    "REVERSAL": 3,
    "STUMBLE": 4,
}

LAWS = ("linear", "air", "air_lls")

_EPS = np.finfo(float).eps
_TINY = np.finfo(float).tiny
_PIO2_HI = 1.5707963267948966  # pi/2 rounded to double
_PIO2_LO = 6.123233995736766e-17  # pi/2 - _PIO2_HI

_QUAD_EPSABS = 1e-14
_QUAD_EPSREL = 1e-13
_QUAD_LIMIT = 200


# ----------------------------------------------------------------------------
# small helpers
# ----------------------------------------------------------------------------
def _two_sum(x, y):
    """Error-free sum: returns (s, e) with s = fl(x + y) and x + y = s + e exactly."""
    s = x + y
    bb = s - x
    e = (x - (s - bb)) + (y - bb)
    return s, e


def _touchdown_angles(beta, delta):
    """Accurate trigonometry of the touchdown geometry.

    Returns ``(inside, sin_theta, cos_theta)`` with theta = beta - delta and
    ``inside`` true iff delta lies strictly inside (beta - pi/2, beta).  theta
    and phi = pi/2 - theta are formed in double-double arithmetic, and the
    smaller of the two angles is used for both sine and cosine, so that
    cos(theta) (glancing contact, delta -> beta - pi/2) and sin(theta) (delta ->
    beta) keep full relative precision.
    """
    th_hi, th_lo = _two_sum(float(beta), -float(delta))
    ph_hi, ph_lo = _two_sum(_PIO2_HI, -th_hi)
    ph_lo += _PIO2_LO - th_lo
    ph_hi, ph_lo = _two_sum(ph_hi, ph_lo)
    theta_pos = th_hi > 0.0 or (th_hi == 0.0 and th_lo > 0.0)
    phi_pos = ph_hi > 0.0 or (ph_hi == 0.0 and ph_lo > 0.0)
    inside = bool(theta_pos and phi_pos)
    if not (math.isfinite(th_hi) and math.isfinite(ph_hi)):
        return False, math.nan, math.nan
    if th_hi <= 0.7853981633974483:
        st = math.sin(th_hi) + math.cos(th_hi) * th_lo
        ct = math.cos(th_hi) - math.sin(th_hi) * th_lo
    else:
        st = math.cos(ph_hi) - math.sin(ph_hi) * ph_lo
        ct = math.sin(ph_hi) + math.cos(ph_hi) * ph_lo
    return inside, st, ct


def _check_params(law, p, m, eta0, v):
    if law not in LAWS:
        raise ValueError(f"unknown spring law {law!r}; expected one of {LAWS}")
    for name, val in (("p", p), ("m", m), ("eta0", eta0), ("v", v)):
        if not math.isfinite(val):
            raise ValueError(f"{name} must be finite, got {val!r}")
    if p < 0.0:
        raise ValueError(f"spring parameter must be >= 0, got {p!r}")
    if m <= 0.0 or eta0 <= 0.0 or v <= 0.0:
        raise ValueError("m, eta0 and v must be > 0")


# ----------------------------------------------------------------------------
# spring potentials
# ----------------------------------------------------------------------------
def potential(law, p, eta, eta0):
    """Leg-spring potential V(eta) (paper section 2.1).

    Parameters
    ----------
    law : {"linear", "air", "air_lls"}
        ``"linear"``: V = k/2 (eta - eta0)^2 (Hooke, section 3.1);
        ``"air"``: V = c/2 (1/eta^2 - 1/eta0^2) (the paper's air spring,
        section 3.2 and Appendix A); ``"air_lls"``: V = c/2 (1/eta - 1/eta0)^2
        (the air spring of ref. [17]).
    p : float
        Spring parameter, k for ``"linear"``, c for the air laws.
    eta : float or array_like
        Leg length (equal to zeta, the foot-to-COM distance, for d = 0).
    eta0 : float
        Rest length.

    Returns
    -------
    float or ndarray
        V(eta); a float for scalar ``eta``.
    """
    x = np.asarray(eta, dtype=float)
    if law == "linear":
        out = 0.5 * p * (x - eta0) ** 2
    elif law == "air":
        # 1/x^2 - 1/eta0^2 written without cancellation near eta0
        out = 0.5 * p * (eta0 - x) * (eta0 + x) / (x * x * eta0 * eta0)
    elif law == "air_lls":
        out = 0.5 * p * ((eta0 - x) / (x * eta0)) ** 2
    else:
        raise ValueError(f"unknown spring law {law!r}; expected one of {LAWS}")
    return float(out) if out.ndim == 0 else out


# ----------------------------------------------------------------------------
# turning point
# ----------------------------------------------------------------------------
def _stance(law, p, m, eta0, beta, v, delta):
    """Turning point and the data needed by the integrand.

    Returns a dict with a, b, zb (zeta_b), sb (s_b = eta0 - zeta_b), and the
    law coefficient ``q`` (kappa = k/(m v^2) or gamma = c/(m v^2)), or None if
    delta is outside the touchdown range.
    """
    p, m, eta0, beta, v, delta = (float(x) for x in (p, m, eta0, beta, v, delta))
    _check_params(law, p, m, eta0, v)
    inside, st, ct = _touchdown_angles(beta, delta)
    if not inside:
        return None
    a = eta0 * st
    b = eta0 * ct
    b2 = b * b
    if law == "linear":
        kap = p / (m * v * v)

        def q_of_s(s):
            return b2 - s * (2.0 * eta0 - s) - kap * (s * (eta0 - s)) ** 2

        # w0 = 1 - kappa eta0^2 = (m v^2 - k eta0^2)/(m v^2), rounded once from
        # the exact rational value (it is tiny near v_c and enters E and Q).
        w0 = float(1 - Fraction(p) * Fraction(eta0) ** 2 / (Fraction(m) * Fraction(v) ** 2))

        def q_of_zeta(z):
            # zeta^2 (1 - kappa (eta0 - zeta)^2) - a^2,
            # with 1 - kappa s^2 = w0 + kappa zeta (2 eta0 - zeta)
            return z * z * (w0 + kap * z * (2.0 * eta0 - z)) - a * a

        # Root of Q in (zeta*, eta0], zeta* = max(0, eta0 - 1/sqrt(kappa)); it is
        # unique there (zeta^2 (1 - kappa (eta0-zeta)^2) is increasing on that
        # interval).  Solve for the smaller of s_b and zeta_b directly.
        s_max = math.inf if kap == 0.0 else v * math.sqrt(m / p)  # 1/sqrt(kappa)
        half = 0.5 * eta0
        if s_max <= half or q_of_s(half) <= 0.0:
            hi = min(half, s_max)
            if q_of_s(hi) >= 0.0:
                # Only possible when hi = 1/sqrt(kappa) and a^2 is below the
                # rounding level of Q: the root is within rounding of hi.
                sb = hi
            else:
                sb = optimize.brentq(q_of_s, 0.0, hi, xtol=_TINY, rtol=4 * _EPS, maxiter=500)
            zb = eta0 - sb
        else:
            lo = max(0.0, eta0 - s_max)
            if q_of_zeta(lo) >= 0.0:  # as above: root within rounding of zeta*
                zb = lo
            else:
                zb = optimize.brentq(q_of_zeta, lo, half, xtol=_TINY, rtol=4 * _EPS, maxiter=500)
            sb = eta0 - zb
        return dict(law=law, a=a, b=b, zb=zb, sb=sb, q=kap, eta0=eta0, w0=w0)
    gam = p / (m * v * v)
    if law == "air":
        # (A.1): zeta_b^2 = (a^2 + gamma)/(1 + gamma/eta0^2);
        # s_b (2 eta0 - s_b) = b^2/(1 + gamma/eta0^2) =: B, s_b = B/(eta0 + zeta_b)
        cc = 1.0 + gam / (eta0 * eta0)
        zb = math.sqrt((a * a + gam) / cc)
        sb = (b2 / cc) / (eta0 + zb)
    else:  # air_lls: b^2 - 2 eta0 s + (1 - gamma/eta0^2) s^2 = 0, smallest root
        r = math.sqrt(a * a + gam * b2 / (eta0 * eta0))  # sqrt(eta0^2 - A b^2)
        sb = b2 / (eta0 + r)
        zb = (a * a + eta0 * r) / (eta0 + r)  # = eta0 - s_b without cancellation
    return dict(law=law, a=a, b=b, zb=zb, sb=sb, q=gam, eta0=eta0)


def turning_point(law, p, m, eta0, beta, v, delta):
    """Midstance (most compressed) leg length zeta_b of (2.10).

    zeta_b is the largest root below eta0 of the radicand of (2.10),
    equivalently of the energy balance (B.2)
    ``[1 - 2 V(zeta_b)/(m v^2)] zeta_b^2 = eta0^2 sin^2(beta - delta)``.
    For the air law this is (A.1); for ``"air_lls"`` a quadratic in the
    compression; for the linear spring it is solved by Brent's method to
    rtol = 4 eps on the compression s_b = eta0 - zeta_b when s_b < eta0/2
    (glancing contact) and on zeta_b itself otherwise (zeta_b -> 0 above the
    change of type).

    Parameters
    ----------
    law, p : see :func:`potential`.
    m, eta0, beta : float
        Mass, leg rest length, touchdown leg angle from the ground.
    v, delta : float
        Touchdown speed and velocity angle below the horizontal.

    Returns
    -------
    float
        zeta_b, or NaN if delta is not strictly inside (beta - pi/2, beta).
    """
    st = _stance(law, p, m, eta0, beta, v, delta)
    return math.nan if st is None else st["zb"]


# ----------------------------------------------------------------------------
# sweep angle
# ----------------------------------------------------------------------------
def _divided_difference(st, u):
    """E(u) with Q(s) = (s_b - s) E(s), at s = s_b (1 - u^2)."""
    zb, sb, q, eta0 = st["zb"], st["sb"], st["q"], st["eta0"]
    s = sb * (1.0 - u) * (1.0 + u)
    z = zb + sb * u * u
    law = st["law"]
    if law == "linear":
        # Two exact forms of the same divided difference; use the one with the
        # smaller cancellation.  Form 2 separates w0 = 1 - kappa eta0^2, which
        # is small near the change of type v_c and is computed exactly.
        t1, t2 = z + zb, q * (zb - s) * (s * z + sb * zb)
        w0 = st["w0"]
        u1, u2 = w0 * (z + zb), q * ((z * z + zb * zb) * (s + sb) + 2.0 * eta0 * z * zb)
        return t1 + t2 if abs(t1) + abs(t2) <= abs(u1) + abs(u2) else u1 + u2
    if law == "air":
        return (z + zb) * (1.0 + q / (eta0 * eta0))
    return (z + zb) + (q / (eta0 * eta0)) * (s + sb)


def _sweep_from_stance(st):
    a, zb, sb = st["a"], st["zb"], st["sb"]
    pref = 4.0 * a * math.sqrt(sb)

    def f(u):
        z = zb + sb * u * u
        return pref / (z * math.sqrt(_divided_difference(st, u)))

    e_mid = _divided_difference(st, 0.0)  # at zeta = zeta_b
    e_out = _divided_difference(st, 1.0)  # at zeta = eta0
    if not (e_mid > 0.0 and e_out > 0.0):
        raise FloatingPointError("non-positive divided difference; turning point not isolated")
    uc = math.sqrt(min(zb / st["eta0"], e_mid / e_out))
    pts = [0.0]
    if uc < 0.25:
        x = uc
        while x < 0.5:
            pts.append(x)
            x *= 2.0
    pts.append(1.0)
    total = 0.0
    err = 0.0
    npc = len(pts) - 1
    for lo, hi in itertools.pairwise(pts):
        val, e = integrate.quad(
            f, lo, hi, epsabs=_QUAD_EPSABS / npc, epsrel=_QUAD_EPSREL, limit=_QUAD_LIMIT
        )
        total += val
        err += e
    if err > 1e-12 * max(1.0, abs(total)):
        warnings.warn(f"sweep_angle: quad error estimate {err:.3g}", RuntimeWarning, stacklevel=3)
    return total


def sweep_angle(law, p, m, eta0, beta, v, delta):
    """Gravity-free stance sweep angle dpsi(v, delta), equation (2.10).

    Computed as ``4 a sqrt(s_b) int_0^1 du / (zeta sqrt(E))`` after the
    substitution zeta = zeta_b + (eta0 - zeta_b) u^2 (module docstring), with
    ``scipy.integrate.quad`` (epsabs 1e-14, epsrel 1e-13, limit 200) on a
    geometrically split interval when the integrand is multi-scale.

    Parameters
    ----------
    law, p, m, eta0, beta, v, delta : see :func:`turning_point`.

    Returns
    -------
    float
        dpsi in radians, or NaN if delta is not strictly inside
        (beta - pi/2, beta).  dpsi -> 0 at both ends of the range, except for
        the linear spring above the change of type v_c = eta0 sqrt(k/m), where
        dpsi -> pi as delta -> beta^- (section 2.1.6).
    """
    st = _stance(law, p, m, eta0, beta, v, delta)
    if st is None:
        return math.nan
    return _sweep_from_stance(st)


def sweep_angle_ddelta(law, p, m, eta0, beta, v, delta, h=1e-5):
    """d(dpsi)/d(delta) of (2.10) by a Richardson-extrapolated central difference.

    This is a finite difference (FD) of :func:`sweep_angle`, intended only as
    a loose independent check of exact derivatives (such as the one entering
    lambda_2 of (2.24)).  With D(h) = [dpsi(delta+h) - dpsi(delta-h)]/(2h) it
    returns (4 D(h/2) - D(h))/3, whose truncation error is O(h^4); the rounding
    error is about 1e-14/h.  h is rounded down to a power of two (so that
    delta +- h are exact) and, near the ends of the touchdown range, reduced
    to a quarter of the distance to the nearer end.  Unreliable inside the
    boundary layer near delta = beta of a linear spring just above v_c.

    Parameters
    ----------
    law, p, m, eta0, beta, v, delta : see :func:`turning_point`.
    h : float, optional
        Base step (default 1e-5).

    Returns
    -------
    float
        Approximate derivative, NaN if delta is outside the touchdown range.
    """
    inside, _, _ = _touchdown_angles(beta, delta)
    if not inside:
        return math.nan
    delta = float(delta)
    dist = min(beta - delta, delta - (beta - 0.5 * math.pi))
    h = min(h, 0.25 * dist)
    h = 2.0 ** math.floor(math.log2(h))  # power of two: delta +- h is (almost always) exact

    def cd(hh):
        dp, dm = delta + hh, delta - hh
        fp = sweep_angle(law, p, m, eta0, beta, v, dp)
        fm = sweep_angle(law, p, m, eta0, beta, v, dm)
        return (fp - fm) / (dp - dm)  # divide by the step actually taken

    d1 = cd(h)
    d2 = cd(0.5 * h)
    return (4.0 * d2 - d1) / 3.0


def air_sweep_closed_form(c, m, eta0, beta, v, delta):
    """Closed-form sweep angle for the air spring V = c/2 (1/eta^2 - 1/eta0^2).

    Equation (A.2) with zeta_0 = eta0, v_0 = v and p_psi = m eta0 v
    sin(beta - delta):

        dpsi = 2 p_psi / sqrt(m c + p_psi^2) * arccos(zeta_min / eta0),

    zeta_min from (A.1).  Since 1 - (zeta_min/eta0)^2 = (m v eta0 cos(beta -
    delta))^2 / (m^2 v^2 eta0^2 + m c), the arccos is evaluated as
    ``atan2(m v eta0 cos(beta - delta), sqrt(m c + p_psi^2))``, which has full
    accuracy near glancing contact where the arccos argument tends to 1.
    (A.3) is the same expression in the variables c~, z.

    Parameters
    ----------
    c, m, eta0, beta, v, delta : float
        Air-spring constant and the quantities of :func:`turning_point`.

    Returns
    -------
    float
        dpsi, NaN if delta is outside the touchdown range.
    """
    _check_params("air", c, m, eta0, v)
    inside, st, ct = _touchdown_angles(beta, delta)
    if not inside:
        return math.nan
    pp = m * eta0 * v * st
    q = math.sqrt(m * c + pp * pp)
    return 2.0 * pp / q * math.atan2(m * v * eta0 * ct, q)


# ----------------------------------------------------------------------------
# return map
# ----------------------------------------------------------------------------
def return_map(law, p, m, eta0, beta, g, v, delta):
    """Gravity-free ("mixed approximation") touchdown-to-touchdown map.

    Stance: dpsi from (2.10); liftoff (2.18) = (2.14), (2.16):
    ``v_lo^2 = v^2 + 2 g eta0 (sin beta - sin(beta + dpsi))``,
    ``delta_lo = delta + pi - dpsi - 2 beta``.  Flight (2.19)-(2.20) with
    v_{n+1} = v and, in the stable form,
    ``S = 1 - (4 g eta0 / v^2) cos(beta + dpsi/2) sin(dpsi/2)`` (= v_lo^2/v^2),
    ``delta_next = atan2(sqrt(1 - S cos^2 delta_lo), sqrt(S) cos delta_lo)``,
    where 1 - S cos^2 = sin^2 delta_lo + (1 - S) cos^2 delta_lo is summed
    without cancellation.

    Status (first that applies, in this order; ``STATUS`` gives the codes):
    TOUCHDOWN_OUT_OF_RANGE if delta is not strictly inside (beta - pi/2, beta);
    NO_LIFTOFF_ENERGY if v_lo^2 < 0 (see the paper notes); REVERSAL if delta_lo >= pi/2;
    STUMBLE if the liftoff height h_lo = eta0 sin(beta + dpsi) is below the
    touchdown height h_td = eta0 sin(beta) and the flight cannot reach h_td on
    a descending branch: w <= 0 or w^2 < 2 g (h_td - h_lo), w = v_lo
    sin(delta_lo) (inequalities (2.25)/(2.26) plus a downward liftoff below
    h_td); with g = 0, whenever w >= 0 (a straight flight that is not downward
    never descends to h_td).  h_lo - h_td is evaluated as
    2 eta0 cos(beta + dpsi/2) sin(dpsi/2).

    Parameters
    ----------
    law, p, m, eta0, beta : see :func:`turning_point`.
    g : float
        Gravitational acceleration (>= 0), used in the flight and liftoff
        speed only.
    v, delta : float
        Touchdown speed and angle below the horizontal.

    Returns
    -------
    dict
        ``v``, ``delta``: next touchdown state (NaN unless status is OK);
        ``status``: int code; ``v_lo``, ``delta_lo``: liftoff speed and angle
        above the horizontal (NaN for TOUCHDOWN_OUT_OF_RANGE and
        NO_LIFTOFF_ENERGY); ``sweep``: dpsi (NaN only for
        TOUCHDOWN_OUT_OF_RANGE).
    """
    p, m, eta0, beta, g, v, delta = (float(x) for x in (p, m, eta0, beta, g, v, delta))
    if not (math.isfinite(g) and g >= 0.0):
        raise ValueError(f"g must be finite and >= 0, got {g!r}")
    nan = math.nan
    out = dict(
        v=nan, delta=nan, status=STATUS["TOUCHDOWN_OUT_OF_RANGE"], v_lo=nan, delta_lo=nan, sweep=nan
    )
    st = _stance(law, p, m, eta0, beta, v, delta)
    if st is None:
        return out
    dpsi = _sweep_from_stance(st)
    out["sweep"] = dpsi

    # h_lo - h_td = eta0 (sin(beta + dpsi) - sin beta)
    dh = 2.0 * eta0 * math.cos(beta + 0.5 * dpsi) * math.sin(0.5 * dpsi)
    vlo2 = v * v - 2.0 * g * dh  # (2.14)
    if vlo2 < 0.0:
        out["status"] = STATUS["NO_LIFTOFF_ENERGY"]
        return out
    vlo = math.sqrt(vlo2)
    dlo = (delta - 2.0 * beta) + math.pi - dpsi  # (2.16)
    out["v_lo"] = vlo
    out["delta_lo"] = dlo
    if dlo >= 0.5 * math.pi:
        out["status"] = STATUS["REVERSAL"]
        return out
    w = vlo * math.sin(dlo)
    if dh < 0.0 and (w <= 0.0 or w * w < 2.0 * g * (-dh)):
        out["status"] = STATUS["STUMBLE"]
        return out
    if g == 0.0 and w >= 0.0:
        # a straight flight that is not downward never descends to h_td
        out["status"] = STATUS["STUMBLE"]
        return out
    one_minus_s = 2.0 * g * dh / (v * v)  # 1 - S
    S = vlo2 / (v * v)
    c, s = math.cos(dlo), math.sin(dlo)
    rad = s * s + one_minus_s * c * c  # 1 - S cos^2(delta_lo)
    out["delta"] = math.atan2(math.sqrt(max(rad, 0.0)), math.sqrt(S) * c)
    out["v"] = v
    out["status"] = STATUS["OK"]
    return out
