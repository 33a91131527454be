"""Double-precision SciPy reference for the SLIP maps with an arbitrary leg-spring potential.

Written from the paper's (2.5)-(2.20) and the project's conventions only; the spring law
enters as two Python callables, ``V(eta)`` and ``dV(eta)`` (= dV/deta, negative under
compression), which must accept NumPy arrays.  Point mass (d = 0) throughout.  Plain scalar
code: clarity over speed.

Gravity-free stance, the quadrature (2.10)
------------------------------------------
With no gravity in stance the angular momentum about the foot, p = m zeta^2 psi' =
m eta0 v sin(beta - delta) =: m v A (A the impact parameter), and the energy
m/2 (zeta'^2 + zeta^2 psi'^2) + V(zeta) = m v^2 / 2 are conserved, (2.7)-(2.8).  Eliminating time,
dpsi/dzeta = psi'/zeta' = A / (zeta sqrt(F(zeta))), with

    F(zeta) = zeta^2 (1 - c V(zeta)) - A^2,        c = 2 / (m v^2),

and the stance, symmetric about its turning point zeta_b (the largest root of F below eta0),
sweeps Δψ = 2 int_{zeta_b}^{eta0} A dzeta / (zeta sqrt(F)).  F(eta0) = eta0^2 cos^2(beta - delta)
because V(eta0) = 0.  On the stance F' = 2 zeta (1 - c V) - c zeta^2 V' is a sum of two
positive terms (V' < 0, c V < 1 where F >= 0), so F is increasing there and zeta_b is unique.

Radicand.  F(zeta) = (zeta - zeta_b) D(zeta) with the divided difference
D(zeta) = int_0^1 F'(zeta_b + t (zeta - zeta_b)) dt, evaluated by 24-point Gauss-Legendre
(exact for polynomial laws, converged to rounding for the smooth laws used here): the
radicand is never formed as a difference of nearly equal numbers, and the integrand is the
exact one for the computed zeta_b, so an error in zeta_b only perturbs A smoothly.

Substitution.  zeta = zeta_b / cos(phi), phi in [0, phi_1], cos(phi_1) = zeta_b / eta0:

    Δψ = int_0^{phi_1} 4 A cos(phi/2) / sqrt(2 zeta_b cos(phi) D(zeta)) dphi,

with zeta - zeta_b = 2 zeta_b sin^2(phi/2) / cos(phi) and phi_1 = 2 asin(sqrt(s_b / (2 eta0))),
s_b = eta0 - zeta_b.  The integrand is smooth (it is exactly 2 when V = 0, which gives the
straight line π - 2β + 2δ).  When zeta_b << eta0 the interval is split at
zeta = 2^j zeta_b (phi = acos(2^-j)), where the integrand changes on the scale zeta_b / eta0.

Turning point.  Solved by brentq to rtol = 4 eps: on the compression s_b = eta0 - zeta_b when
s_b <= eta0 / 2 (full relative precision near glancing contact), on zeta_b itself otherwise.

Flight (2.5), (2.14)-(2.20) and the project's conventions
-----------------------------------------------
The foot is at the origin on the ground y = 0; touchdown puts the centre of mass at
(-eta0 cos beta, eta0 sin beta) with velocity v (cos delta, -sin delta); the next touchdown is
the first crossing of y = eta0 sin beta on the descending branch of the ballistic flight.  With
dh = y_LO - y_TD, the touchdown vertical speed is sqrt(vy_LO^2 + 2 g dh), the horizontal speed
is constant, and delta_next = atan2(|vy_TD|, vx).

Gravity in stance, (2.6)
------------------------
Foot-centred Cartesian coordinates, m x'' = -V'(rho) x / rho, m y'' = -V'(rho) y / rho - m g,
rho = hypot(x, y), by ``solve_ivp(method="DOP853")`` with terminal events: liftoff
(rho - eta0 = 0 while extending, direction +1; it is ~0 at the start, where rho decreases,
so a root there is never taken as liftoff) and a fall (y = 0, direction -1).  A liftoff whose
excursion above eta0 fits inside one step (rho returns below eta0 before the step ends) shows
no sign change at the step ends; the extrema of rho are recorded as events (rho' changes sign
once at each), and a maximum at or above eta0 brackets the missed liftoff with the minimum
before it.  The liftoff state is re-integrated from the last accepted step to the event time
(not read from the dense output) and polished by one Newton step in time on rho = eta0.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
from scipy import integrate, optimize

__all__ = [
    "gravity_free_step",
    "gravity_step",
    "return_map_gravity",
    "return_map_gravity_free",
    "stance_gravity",
    "sweep_angle",
    "turning_point",
]

_EPS = np.finfo(float).eps
_NAN = math.nan
_GL_X, _GL_W = np.polynomial.legendre.leggauss(24)
_GL_T = 0.5 * (_GL_X + 1.0)  # nodes on [0, 1]
_GL_W = 0.5 * _GL_W
_QUAD = {"epsabs": 1e-15, "epsrel": 1e-13, "limit": 200}


# ------------------------------------------------------------------------------- stance geometry
def _impact(eta0, beta, delta):
    """(A, B) = eta0 (sin, cos)(beta - delta), or None outside the touchdown range."""
    theta = float(beta) - float(delta)
    if not 0.0 < theta < 0.5 * math.pi:
        return None
    return eta0 * math.sin(theta), eta0 * math.cos(theta)


def _turning(V, m, eta0, v, A, B):
    """(zeta_b, s_b) of the gravity-free stance: the largest root of F below eta0."""
    c = 2.0 / (m * v * v)

    def f_of_s(s):  # F(eta0 - s) = B^2 - s (2 eta0 - s) - c (eta0 - s)^2 V(eta0 - s)
        z = eta0 - s
        return B * B - s * (2.0 * eta0 - s) - c * z * z * float(V(z))

    def f_of_zeta(z):
        return z * z * (1.0 - c * float(V(z))) - A * A

    half = 0.5 * eta0
    if f_of_s(half) <= 0.0:
        sb = optimize.brentq(f_of_s, 0.0, half, xtol=1e-300, rtol=4 * _EPS, maxiter=1000)
        return eta0 - sb, sb
    lo = 0.0
    try:
        with np.errstate(all="ignore"):
            v0 = float(V(0.0))
    except (ZeroDivisionError, OverflowError, ValueError):
        v0 = _NAN
    if not math.isfinite(v0):  # a potential singular at zero length: find F < 0 near it
        lo = half
        while f_of_zeta(lo) >= 0.0:
            lo *= 0.5
            if lo < 1e-300:
                raise FloatingPointError("no sign change of the radicand above zeta = 0")
        fa = f_of_zeta
    else:

        def fa(z):
            return -A * A if z == 0.0 else f_of_zeta(z)

    zb = optimize.brentq(fa, lo, half, xtol=1e-300, rtol=4 * _EPS, maxiter=1000)
    return zb, eta0 - zb


def turning_point(V, dV, m, eta0, beta, v, delta):
    """Midstance (most compressed) leg length zeta_b of the gravity-free stance (2.10).

    Parameters
    ----------
    V, dV : callable
        The leg-spring potential V(eta) (with V(eta0) = 0) and its derivative dV/deta; both
        must accept NumPy arrays.
    m, eta0, beta : float
        Mass, leg rest length and touchdown leg angle from the ground.
    v, delta : float
        Touchdown speed and velocity angle below the horizontal.

    Returns
    -------
    float
        zeta_b, the largest root below eta0 of zeta^2 (1 - 2 V / (m v^2)) - eta0^2 sin^2(beta -
        delta); NaN if delta is not strictly inside (beta - pi/2, beta).
    """
    ab = _impact(float(eta0), beta, delta)
    if ab is None:
        return _NAN
    return _turning(V, float(m), float(eta0), float(v), *ab)[0]


def sweep_angle(V, dV, m, eta0, beta, v, delta):
    """Leg sweep angle Δψ(v, δ) of the gravity-free stance, the quadrature (2.10).

    ``scipy.integrate.quad`` of the smooth integrand obtained with zeta = zeta_b / cos(phi)
    and the radicand written as (zeta - zeta_b) D(zeta), D a Gauss-Legendre mean of F'
    (module docstring); zeta_b by brentq to full precision.

    Parameters
    ----------
    V, dV : callable
        The leg-spring potential V(eta) (with V(eta0) = 0) and its derivative dV/deta; both
        must accept NumPy arrays.
    m, eta0, beta : float
        Mass, leg rest length and touchdown leg angle from the ground.
    v, delta : float
        Touchdown speed and velocity angle below the horizontal.

    Returns
    -------
    float
        Δψ in radians; NaN if delta is not strictly inside (beta - pi/2, beta).
    """
    m, eta0, v = float(m), float(eta0), float(v)
    ab = _impact(eta0, beta, delta)
    if ab is None:
        return _NAN
    A, B = ab
    zb, sb = _turning(V, m, eta0, v, A, B)
    c = 2.0 / (m * v * v)

    def mean_slope(dz):  # D = int_0^1 F'(zeta_b + t dz) dt
        x = zb + dz * _GL_T
        fp = 2.0 * x * (1.0 - c * np.asarray(V(x))) - c * x * x * np.asarray(dV(x))
        return float(_GL_W @ fp)

    def integrand(phi):
        cp = math.cos(phi)
        sh = math.sin(0.5 * phi)
        dz = 2.0 * zb * sh * sh / cp
        return 4.0 * A * math.cos(0.5 * phi) / math.sqrt(2.0 * zb * cp * mean_slope(dz))

    d0, d1 = mean_slope(0.0), mean_slope(sb)
    if not (d0 > 0.0 and d1 > 0.0):
        raise FloatingPointError(f"radicand slope not positive (D = {d0:g}, {d1:g})")
    phi1 = 2.0 * math.asin(math.sqrt(sb / (2.0 * eta0)))
    cuts = [0.0]
    j = 1
    while zb * 2.0**j < eta0:
        cuts.append(math.acos(2.0**-j))
        j += 1
    cuts.append(phi1)
    total = 0.0
    for lo, hi in itertools.pairwise(cuts):
        total += integrate.quad(integrand, lo, hi, **_QUAD)[0]
    return total


# ------------------------------------------------------------------------------------ the flight
def _flight(y_lo, vx, vy, eta0, beta, g):
    """Next touchdown (v, delta) from a liftoff state, or the reason there is none."""
    if not vx > 0.0:
        return "REVERSAL", _NAN, _NAN
    dh = y_lo - eta0 * math.sin(beta)
    return _land(dh, vx, vy, g)


def _land(dh, vx, vy, g):
    """Descending crossing of the touchdown height from dh above it, velocity (vx, vy)."""
    vy2 = vy * vy + 2.0 * g * dh  # vertical speed squared at the touchdown height
    if dh > 0.0:
        ok = g > 0.0 or vy < 0.0
    else:
        ok = vy > 0.0 and g > 0.0 and vy2 >= 0.0
    if not ok:
        return "STUMBLE", _NAN, _NAN
    vy_td = math.sqrt(max(vy2, 0.0))
    return "OK", math.hypot(vx, vy_td), math.atan2(vy_td, vx)


# ----------------------------------------------------------------------------- gravity-free map
def gravity_free_step(V, dV, m, eta0, beta, g, v, delta):
    """One step of the gravity-free ("mixed approximation") map with its liftoff state.

    Stance by :func:`sweep_angle`; liftoff (2.14), (2.16): the liftoff point is
    dh = eta0 (sin(beta + Δψ) - sin beta) = 2 eta0 cos(beta + Δψ/2) sin(Δψ/2) above the
    touchdown height, v_LO^2 = v^2 - 2 g dh, delta_LO = delta + pi - Δψ - 2 beta (above the
    horizontal); then the ballistic flight to the descending crossing of eta0 sin beta.

    Parameters
    ----------
    V, dV, m, eta0, beta : see :func:`sweep_angle`.
    g : float
        Gravitational acceleration (>= 0), in the flight and the liftoff speed only.
    v, delta : float
        Touchdown speed and velocity angle below the horizontal.

    Returns
    -------
    dict
        ``status`` (a ``slipfast.Status`` name: OK, TOUCHDOWN_OUT_OF_RANGE, NO_LIFTOFF_ENERGY,
        REVERSAL, STUMBLE), ``v`` and ``delta`` (next touchdown, NaN unless OK; ``v`` is the
        flight's landing speed, equal to the touchdown speed up to rounding), ``sweep``,
        ``v_lo``, ``delta_lo`` and ``dh`` (NaN where not reached).
    """
    m, eta0, beta, g, v, delta = (float(x) for x in (m, eta0, beta, g, v, delta))
    out = {
        "status": "TOUCHDOWN_OUT_OF_RANGE",
        "v": _NAN,
        "delta": _NAN,
        "sweep": _NAN,
        "v_lo": _NAN,
        "delta_lo": _NAN,
        "dh": _NAN,
    }
    sweep = sweep_angle(V, dV, m, eta0, beta, v, delta)
    if math.isnan(sweep):
        return out
    out["sweep"] = sweep
    dh = 2.0 * eta0 * math.cos(beta + 0.5 * sweep) * math.sin(0.5 * sweep)
    out["dh"] = dh
    vlo2 = v * v - 2.0 * g * dh
    if vlo2 < 0.0:
        out["status"] = "NO_LIFTOFF_ENERGY"
        return out
    v_lo = math.sqrt(vlo2)
    d_lo = (delta - 2.0 * beta) + math.pi - sweep
    out["v_lo"], out["delta_lo"] = v_lo, d_lo
    vx, vy = v_lo * math.cos(d_lo), v_lo * math.sin(d_lo)
    if not vx > 0.0:
        out["status"] = "REVERSAL"
        return out
    out["status"], out["v"], out["delta"] = _land(dh, vx, vy, g)
    return out


def return_map_gravity_free(V, dV, m, eta0, beta, g, v, delta):
    """Gravity-free touchdown-to-touchdown map (2.18)-(2.20) for an arbitrary spring.

    Parameters
    ----------
    V, dV, m, eta0, beta, g, v, delta : see :func:`gravity_free_step`.

    Returns
    -------
    tuple of float
        ``(v_next, delta_next)``: v_next = v (energy is conserved, (2.20)); both NaN where the
        map is undefined (touchdown out of range, no liftoff energy, reversal, stumble).
    """
    r = gravity_free_step(V, dV, m, eta0, beta, g, v, delta)
    if r["status"] != "OK":
        return _NAN, _NAN
    return float(v), r["delta"]


# ---------------------------------------------------------------------------------- gravity map
def stance_gravity(V, dV, m, eta0, beta, g, v, delta, rtol=1e-12, atol=1e-12):
    """Integrate the stance with gravity, (2.6) with d = 0, from touchdown to liftoff.

    Parameters
    ----------
    V, dV, m, eta0, beta : see :func:`sweep_angle`.
    g : float
        Gravitational acceleration (>= 0).
    v, delta : float
        Touchdown speed and velocity angle below the horizontal.
    rtol, atol : float
        DOP853 tolerances.

    Returns
    -------
    dict
        ``status`` (OK, TOUCHDOWN_OUT_OF_RANGE, FALL or NO_LIFTOFF), and for OK the
        foot-centred liftoff state ``x, y, vx, vy``, the stance time ``t`` and the energy
        drift ``denergy`` (liftoff minus touchdown energy, per unit mass).
    """
    m, eta0, beta, g, v, delta = (float(x) for x in (m, eta0, beta, g, v, delta))
    out = {"status": "TOUCHDOWN_OUT_OF_RANGE"}
    ab = _impact(eta0, beta, delta)
    if ab is None:
        return out
    s0 = np.array([-eta0 * math.cos(beta), eta0 * math.sin(beta), v * math.cos(delta), 0.0])
    s0[3] = -v * math.sin(delta)

    def rhs(t, s):
        x, y, vx, vy = s
        r = math.hypot(x, y)
        f = -float(dV(r)) / (m * r)
        return np.array([vx, vy, f * x, f * y - g])

    def liftoff(t, s):
        return math.hypot(s[0], s[1]) - eta0

    liftoff.terminal, liftoff.direction = True, 1.0

    def fall(t, s):
        return s[1]

    fall.terminal, fall.direction = True, -1.0

    def rho_min(t, s):  # radial velocity (times rho): up through 0 at a minimum of rho
        return s[0] * s[2] + s[1] * s[3]

    def rho_max(t, s):
        return s[0] * s[2] + s[1] * s[3]

    rho_min.direction, rho_max.direction = 1.0, -1.0

    # time scale of the stance: the chord time, or half a radial period if that is shorter
    t_scale = 2.0 * ab[1] / v
    h = 1e-6 * eta0
    w2 = (float(dV(eta0)) - float(dV(eta0 - h))) / (h * m)  # V''(eta0) / m
    if w2 > 0.0:
        t_scale = min(t_scale, math.pi / math.sqrt(w2))
    t_max = 1000.0 * eta0 / v + (100.0 * math.sqrt(eta0 / g) if g > 0.0 else 0.0)
    opts = {"method": "DOP853", "rtol": rtol, "atol": atol}
    # the first step is short so that the liftoff function's zero at t = 0 and its zero at
    # liftoff cannot share a step
    res = integrate.solve_ivp(
        rhs,
        (0.0, t_max),
        s0,
        events=[liftoff, fall, rho_min, rho_max],
        first_step=t_scale / 1000.0,
        max_step=t_scale / 4.0,
        dense_output=True,
        **opts,
    )
    t_lo = float(res.t_events[0][0]) if len(res.t_events[0]) else math.inf
    # A shallow excursion above eta0 can fit inside one step (two sign changes of rho - eta0,
    # none at the step ends): rho then has a maximum at or above eta0, and the liftoff is
    # between that maximum and the minimum before it, where rho increases.
    for t_m, s_m in zip(res.t_events[3], res.y_events[3], strict=True):
        if t_m < t_lo and math.hypot(s_m[0], s_m[1]) >= eta0:
            t_a = max([0.0, *(t for t in res.t_events[2] if t < t_m)])
            t_lo = optimize.brentq(
                lambda t: math.hypot(*res.sol(t)[:2]) - eta0, t_a, t_m, xtol=1e-16, rtol=4 * _EPS
            )
            break
    if math.isinf(t_lo):
        return {"status": "FALL" if len(res.t_events[1]) else "NO_LIFTOFF"}
    # re-integrate the last partial step instead of reading the dense output
    i = int(np.searchsorted(res.t, t_lo, side="left")) - 1
    t_a, s_a = float(res.t[i]), res.y[:, i]
    if t_lo > t_a:
        s = integrate.solve_ivp(rhs, (t_a, t_lo), s_a, first_step=t_lo - t_a, **opts).y[:, -1]
    else:
        s = s_a
    # one Newton step in time on rho = eta0
    r = math.hypot(s[0], s[1])
    rdot = (s[0] * s[2] + s[1] * s[3]) / r
    dt = -(r - eta0) / rdot
    s = s + dt * rhs(t_lo, s)
    x, y, vx, vy = (float(q) for q in s)
    e_lo = 0.5 * (vx * vx + vy * vy) + g * y + float(V(math.hypot(x, y))) / m
    e_td = 0.5 * v * v + g * eta0 * math.sin(beta)
    return {
        "status": "OK",
        "x": x,
        "y": y,
        "vx": vx,
        "vy": vy,
        "t": t_lo + dt,
        "denergy": e_lo - e_td,
    }


def gravity_step(V, dV, m, eta0, beta, g, v, delta, rtol=1e-12, atol=1e-12):
    """One step of the map with gravity in stance, with its liftoff state.

    Parameters
    ----------
    V, dV, m, eta0, beta, g, v, delta, rtol, atol : see :func:`stance_gravity`.

    Returns
    -------
    dict
        ``status`` (a ``slipfast.Status`` name), ``v`` and ``delta`` (next touchdown, NaN
        unless OK), and where the stance lifted off ``v_lo``, ``delta_lo`` (above the
        horizontal), ``sweep`` (psi_LO - psi_TD, psi = atan2(x, y)), ``y_lo``, ``t_stance``,
        ``denergy`` (else NaN).
    """
    st = stance_gravity(V, dV, m, eta0, beta, g, v, delta, rtol=rtol, atol=atol)
    out = dict.fromkeys(("v", "delta", "v_lo", "delta_lo", "sweep", "y_lo", "t_stance"), _NAN)
    out["denergy"] = _NAN
    out["status"] = st["status"]
    if st["status"] != "OK":
        return out
    x, y, vx, vy = st["x"], st["y"], st["vx"], st["vy"]
    out.update(
        v_lo=math.hypot(vx, vy),
        delta_lo=math.atan2(vy, vx),
        sweep=math.atan2(x, y) - (float(beta) - 0.5 * math.pi),
        y_lo=y,
        t_stance=st["t"],
        denergy=st["denergy"],
    )
    out["status"], out["v"], out["delta"] = _flight(y, vx, vy, float(eta0), float(beta), float(g))
    return out


def return_map_gravity(V, dV, m, eta0, beta, g, v, delta, rtol=1e-12, atol=1e-12):
    """Touchdown-to-touchdown map with gravity in stance (d = 0) for an arbitrary spring.

    Stance by :func:`stance_gravity` (DOP853 in Cartesian coordinates, liftoff at rho = eta0
    while extending), then the closed-form flight (2.5) to the descending crossing of the
    touchdown height eta0 sin beta.

    Parameters
    ----------
    V, dV, m, eta0, beta, g, v, delta, rtol, atol : see :func:`stance_gravity`.

    Returns
    -------
    tuple of float
        ``(v_next, delta_next)``, both NaN where the map is undefined (touchdown out of
        range, a fall or no liftoff in stance, reversal, stumble).
    """
    r = gravity_step(V, dV, m, eta0, beta, g, v, delta, rtol=rtol, atol=atol)
    return r["v"], r["delta"]
