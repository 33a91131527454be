"""SciPy reference for the exact touchdown-to-touchdown map of the pitching SLIP (d >= 0).

Written from Ghigliazza, Altendorfer, Holmes & Koditschek, "A Simply Stabilized
Running Model" (SIAM J. Appl. Dyn. Syst. 2003), section 2: (2.1)-(2.5) and the
two touchdown protocols of section 2, with the project's conventions
(the project's conventions, README).  It is meant to check an independent implementation (which
integrates the stance in Cartesian coordinates), so it integrates the stance in
the paper's *polar* coordinates (zeta, psi, theta) with (2.4) as printed.  It
favours clarity and robustness over speed: plain scalar Python, SciPy's DOP853.

Model
-----
Foot O at the origin during stance, x forward, y up.  psi is measured from the
upward vertical, clockwise positive, so the centre of mass (COM) is
G = zeta (sin psi, cos psi); theta (pitch) is counter-clockwise positive; the
hip is H = G + d (-sin theta, cos theta) and the leg length is

    eta = |H| = sqrt(d^2 + zeta^2 + 2 d zeta cos(psi + theta))          (2.1)

Kinetic and potential energy (2.2)-(2.3):
T = m/2 (zeta'^2 + zeta^2 psi'^2) + I/2 theta'^2,
V_tot = m g zeta cos psi + V(eta).  The Euler-Lagrange equations are (2.4)

    zeta''      = zeta psi'^2 - g cos psi - V'(eta)/(m eta) (zeta + d cos(psi + theta))
    zeta psi''  = -2 zeta' psi' + g sin psi + d V'(eta)/(m eta) sin(psi + theta)
    theta''     = d zeta V'(eta)/(eta I) sin(psi + theta)

exactly as printed; selfcheck_pitch.py re-derives them from the Lagrangian
(sympy, and an mpmath finite-difference Euler-Lagrange residual of a Lagrangian
written from the Cartesian hip position, i.e. without using (2.1)).  No error
was found in (2.4).  (The text of section 2.3 says the body pitches "in response
to the combined moments due to gravity and the leg-spring force"; gravity acts at
G and has no moment about it, and (2.4) correctly has no gravity term in theta''.)

Touchdown (section 2 and the project's conventions)
--------------------------------------------------
Effective leg angle from the ground beta_e = beta ("inertial") or beta - theta
("body", theta at touchdown).  With the touchdown state (v, delta, theta,
omega = theta'):

    H_TD = eta0 (-cos beta_e, sin beta_e)   (foot ahead of the hip),
    G_TD = H_TD - d (-sin theta, cos theta),
    v_G  = v (cos delta, -sin delta)          (delta > 0 descending),
    v_H  = v_G + d omega (-cos theta, -sin theta).

Valid (else TOUCHDOWN_OUT_OF_RANGE) iff sin beta_e > 0, eta' = H.v_H/eta0 < 0
(the leg is being compressed) and psi' = (y_G vx - x_G vy)/zeta^2 > 0 (the COM
swings forward about the foot).  For d = 0 these are delta in (beta - pi/2,
beta).  A valid touchdown with the COM at or below the ground (y_G <= 0, only
possible when d cos theta >= eta0 sin beta_e) is reported as FALL at t = 0.

Stance
------
(2.4) in the state (zeta, psi, theta, zeta', psi', theta'), psi continuous (not
wrapped), with ``solve_ivp(method="DOP853")`` and terminal directional events:

* liftoff: eta - eta0, direction +1.  It is zero at the start; eta' < 0 at
  touchdown, so eta first decreases below eta0 and the first +1 crossing is
  liftoff (SciPy triggers a +1 event on g_old <= 0 <= g_new, so the rounding-
  level value at t = 0 does not trigger once the first step ends with
  eta < eta0).
* FALL: y_G = zeta cos psi (direction -1) and the hip height
  H_y = zeta cos psi + d cos theta (direction -1); whichever comes first.
* overshoot guard: eta - eta0 (1 + 1e-9), +1 (a liftoff was stepped over).
* singularity guard: zeta or eta below 1e-6 eta0 (direction -1): the polar form
  (1/zeta) or the leg direction (H/eta) is singular there -> NUMERICAL_FAILURE.

As in scipy_gravity.py, SciPy only looks at the event functions at step ends,
so the stance is integrated in two segments.  Segment 1, [0, T_est], has
``max_step = T_est / 10``, T_est = min(t_chord, pi/w, pi/(2 |omega|)), where
t_chord = 2 (-H.v_H)/|v_H|^2 is the time the hip, moving straight at v_H, spends
inside the circle |H| <= eta0 (the scale of a near-glancing stance),
w^2 = V''(eta0) (1/m + d^2/I) bounds the squared rate of the leg-length
oscillation (effective mass of the hip along the leg: 1/m + (d sin)^2/I), and
1/|omega| is the scale on which the hip path about G curves.  Segment 2,
[T_est, t_max], starts with eta < eta0 and has no step cap.  Every run is
verified: (i) a liftoff in segment 1 needs >= 8 accepted steps; (ii) eta,
y_G and H_y are sampled on the dense output (16 points per step): eta - eta0 >
1e-12 eta0, or y_G or H_y < -1e-12 eta0, before the end of the run means an
event was stepped over; (iii) the overshoot event.  On failure the run is
repeated with a 16 times smaller max_step in the segment concerned, at most 6
times, then NUMERICAL_FAILURE.  A cap of 3e6 right-hand-side evaluations per
stance also gives NUMERICAL_FAILURE.  If the maximal compression
eta0 - min(eta) is below 1e-10 eta0 (glancing within rounding), the liftoff
root is rounding-dominated: NUMERICAL_FAILURE.

The liftoff state is polished by one Newton step in time,
dt = -(eta - eta0)/eta', state += dt * rhs(state), so eta_lo = eta0 to rounding.

Accuracy: with the default rtol = atol = 1e-12 the liftoff state agrees with
a Cartesian integration at 1e-13 to ~1e-11 for ordinary stances; the liftoff
time of a near-glancing stance (compression c << eta0) is ill-conditioned,
error ~ atol eta0 / c relative (e.g. ~2e-9 at c = 3e-6 eta0).

Time bound (NO_LIFTOFF): ``t_max = 1000 eta0/|v_H| + 100 sqrt(eta0/g) +
100 pi/w`` (terms with g = 0 or w = 0 dropped); for d = 0 this is
scipy_gravity's bound.  Callers may pass a smaller ``t_max``.

Flight (2.5)
------------
COM ballistic, theta(t) = theta_lo + omega_lo t.  The touchdown function

    f(t) = H_y(t) - eta0 sin(beta_e(t)),   H_y(t) = y_G(t) + d cos theta(t),

(beta_e(t) = beta or beta - theta(t)) is the height above the ground of the
foot of the leg held at its touchdown angle.  The next touchdown is the first
time t > 0 at which f reaches 0 from above (crosses from > 0 to <= 0), or
touches 0 at a local extremum (grazing, below); STUMBLE if the hip height H_y
reaches 0 first (in the same sense), or if neither ever happens.

* The zero at t = 0: f(0) is often ~0 (a symmetric liftoff has the leg at
  eta0 and the mirrored angle).  If f(0) <= tol (tol = 16 eps (|y_lo| +
  |vy_lo| T + g T^2/2 + d + eta0), T the search horizon), f(0) counts as "not
  above": a falling zero at t = 0 is skipped, a rising one is not a touchdown
  anyway.  f(0) > tol with f'(0) < 0 is a genuine touchdown shortly after
  liftoff (as in scipy_gravity for d = 0).
* Search horizon T: g > 0: the time y_G reaches -d (H_y < 0 afterwards);
  g = 0: vy < 0: the same; vy > 0: the time y_G reaches eta0 + d (f > 0 for
  ever afterwards); vy = 0: one period 2 pi/|omega| of f (no crossing:
  STUMBLE), omega = 0: f is constant (STUMBLE).
* Sampling: f, f', H_y and H_y' at steps h <= min(T/128, pi/(16 |omega|)) on
  [0, T].  In each step, a falling sign change brackets a crossing; an interior
  local maximum (f' from > 0 to < 0, located by brentq on f') with f > 0 between
  two non-positive samples brackets the two close crossings of a near-grazing
  flight; a local minimum <= 0 between positive samples likewise.  The bracket
  is resampled at 32 points and the first falling sign change is refined by
  brentq to rtol = 4 eps.  (Assumes f' changes sign at most once per step,
  which the step bound makes true except in contrived cases.)
* Grazing (decision): a local extremum of f with |f| <= tol and no sign change,
  e.g. the apex exactly at touchdown height, IS a touchdown, at the extremum.
  The foot reaches the ground; for d = 0 this is delta_next = 0, a valid
  touchdown, and matches scipy_gravity (D = vy^2 - 2 g (h_td - y_lo) >= 0 is
  a touchdown there).  An apex more than tol below touchdown height is STUMBLE.
* Next state: v = |v_G|, delta = atan2(-vy, vx), theta = theta(t_td) (not
  wrapped), omega unchanged.

Energy
------
E = m/2 |v_G|^2 + I/2 theta'^2 + m g y_G + V(eta) (y_G from the ground) is
conserved through stance and flight; V(eta0) = 0 for all laws, so the stance
and flight energies agree at touchdown and liftoff.  See :func:`energy`,
:func:`energy_polar`, :func:`touchdown_energy`.

Statuses (``STATUS`` of scipy_gravity; the first failure in time order):
NAN_INPUT, TOUCHDOWN_OUT_OF_RANGE, FALL / NO_LIFTOFF / NUMERICAL_FAILURE
(stance), REVERSAL (vx_lo <= 0), STUMBLE (flight), OK.
"""

import math

import numpy as np
from scipy import optimize
from scipy.integrate import solve_ivp

try:  # imported as tests.reference.scipy_pitch
    from .scipy_gravity import STATUS
    from .scipy_map import potential
except ImportError:  # imported with tests/reference on sys.path
    from scipy_gravity import STATUS
    from scipy_map import potential

__all__ = [
    "LAWS",
    "PROTOCOLS",
    "STATUS",
    "T_MAX_DOC",
    "energy",
    "energy_polar",
    "flight",
    "potential_derivative",
    "return_map",
    "stance",
    "stance_time_bound",
    "touchdown_energy",
    "touchdown_state",
]

LAWS = ("linear", "air", "air_lls")
PROTOCOLS = ("inertial", "body")

T_MAX_DOC = "1000 eta0/|v_H| + 100 sqrt(eta0/g) + 100 pi/w,  w^2 = V''(eta0) (1/m + d^2/I)"

_MIN_STEPS = 8
_STEP_FRACTION = 10.0
_SAMPLES_PER_STEP = 16
_EXCURSION_TOL = 1e-12  # relative to eta0
_MAX_ATTEMPTS = 6
_OVERSHOOT = 1e-9
_MIN_COMPRESSION = 1e-10
_SINGULAR = 1e-6  # zeta or eta below this * eta0: NUMERICAL_FAILURE
_MAX_RHS_EVALS = 3_000_000

_FLIGHT_MIN_STEPS = 128  # h <= T / 128
_FLIGHT_OMEGA_DIV = 16.0  # h <= pi / (16 |omega|)
_FLIGHT_MAX_SAMPLES = 4_000_000
_FLIGHT_SUBSAMPLES = 32
_EPS = np.finfo(float).eps

_NAN = math.nan


class _TooMuchWork(Exception):
    pass


# ----------------------------------------------------------------------------
# helpers
# ----------------------------------------------------------------------------
def _isnan(a):
    try:
        return math.isnan(float(a))
    except (TypeError, ValueError):
        return False


def _check_params(law, p, m, eta0, beta, g, d, inertia, protocol):
    if law not in LAWS:
        raise ValueError(f"unknown spring law {law!r}; expected one of {LAWS}")
    if protocol not in PROTOCOLS:
        raise ValueError(f"unknown protocol {protocol!r}; expected one of {PROTOCOLS}")
    for name, val in (
        ("p", p),
        ("m", m),
        ("eta0", eta0),
        ("beta", beta),
        ("g", g),
        ("d", d),
        ("inertia", inertia),
    ):
        if not math.isfinite(val):
            raise ValueError(f"{name} must be finite, got {val!r}")
    if p < 0.0:
        raise ValueError(f"spring parameter must be >= 0, got {p!r}")
    if m <= 0.0 or eta0 <= 0.0 or inertia <= 0.0:
        raise ValueError("m, eta0 and inertia must be > 0")
    if d < 0.0:
        raise ValueError(f"d must be >= 0, got {d!r}")
    if g < 0.0:
        raise ValueError(f"g must be >= 0, got {g!r}")
    if not 0.0 < beta < 0.5 * math.pi:
        raise ValueError(f"beta must lie in (0, pi/2), got {beta!r}")


def _check_state(v, delta, theta, omega):
    for name, val in (("v", v), ("delta", delta), ("theta", theta), ("omega", omega)):
        if not math.isfinite(val):
            raise ValueError(f"{name} must be finite, got {val!r}")
    if v < 0.0:
        raise ValueError(f"v must be >= 0, got {v!r}")


def potential_derivative(law, p, eta, eta0):
    """V'(eta): ``"linear"`` k (eta - eta0); ``"air"`` -c/eta^3;
    ``"air_lls"`` -c (eta0 - eta)/(eta^3 eta0)."""
    if law == "linear":
        return p * (eta - eta0)
    if law == "air":
        return -p / (eta * eta * eta)
    if law == "air_lls":
        return -p * (eta0 - eta) / (eta * eta * eta * eta0)
    raise ValueError(f"unknown spring law {law!r}; expected one of {LAWS}")


def _stiffness(law, p, eta0):
    """V''(eta0)."""
    if law == "linear":
        return p
    if law == "air":
        return 3.0 * p / eta0**4
    return p / eta0**4


def _w2(law, p, m, eta0, d, inertia):
    """Bound on the squared leg-length oscillation rate, V''(eta0) (1/m + d^2/I)."""
    return _stiffness(law, p, eta0) * (1.0 / m + d * d / inertia)


def stance_time_bound(law, p, m, eta0, g, d, inertia, v_hip):
    """The NO_LIFTOFF bound ``1000 eta0/|v_H| + 100 sqrt(eta0/g) + 100 pi/w`` (see T_MAX_DOC)."""
    t = 1000.0 * eta0 / v_hip if v_hip > 0.0 else 0.0
    if g > 0.0:
        t += 100.0 * math.sqrt(eta0 / g)
    w2 = _w2(law, p, m, eta0, d, inertia)
    if w2 > 0.0:
        t += 100.0 * math.pi / math.sqrt(w2)
    return t


def _beta_e(beta, protocol, theta):
    return beta if protocol == "inertial" else beta - theta


def touchdown_state(eta0, beta, d, protocol, v, delta, theta, omega):
    """Cartesian touchdown state and its validity.

    Returns
    -------
    dict
        ``valid`` (sin beta_e > 0, eta' < 0, psi' > 0), ``beta_e``, COM
        ``x, y, vx, vy``, hip ``hx, hy, vhx, vhy``, ``eta_dot``, ``psi_dot``,
        polar ``zeta, psi, zeta_dot``, and ``theta, omega``.
    """
    be = _beta_e(beta, protocol, theta)
    sb, cb = math.sin(be), math.cos(be)
    hx, hy = -eta0 * cb, eta0 * sb
    sth, cth = math.sin(theta), math.cos(theta)
    x, y = hx + d * sth, hy - d * cth
    vx, vy = v * math.cos(delta), -v * math.sin(delta)
    vhx, vhy = vx - d * omega * cth, vy - d * omega * sth
    eta_dot = (hx * vhx + hy * vhy) / eta0
    zeta = math.hypot(x, y)
    if zeta > 0.0:
        psi = math.atan2(x, y)
        psi_dot = (y * vx - x * vy) / (zeta * zeta)
        zeta_dot = (x * vx + y * vy) / zeta
    else:
        psi = psi_dot = zeta_dot = _NAN
    valid = sb > 0.0 and eta_dot < 0.0 and zeta > 0.0 and psi_dot > 0.0
    return dict(
        valid=valid,
        beta_e=be,
        x=x,
        y=y,
        vx=vx,
        vy=vy,
        hx=hx,
        hy=hy,
        vhx=vhx,
        vhy=vhy,
        eta_dot=eta_dot,
        psi_dot=psi_dot,
        zeta=zeta,
        psi=psi,
        zeta_dot=zeta_dot,
        theta=theta,
        omega=omega,
    )


# ----------------------------------------------------------------------------
# energy
# ----------------------------------------------------------------------------
def energy(law, p, m, eta0, g, d, inertia, x, y, vx, vy, theta, omega, in_stance=True):
    """Total energy of a Cartesian state (foot at the origin in stance).

    E = m/2 (vx^2 + vy^2) + I/2 omega^2 + m g y + V(eta), eta = |H|,
    H = (x - d sin theta, y + d cos theta); without V in flight.  y is the COM
    height above the ground.  Scalars or arrays.
    """
    x, y, vx, vy, theta, omega = (np.asarray(a, dtype=float) for a in (x, y, vx, vy, theta, omega))
    e = 0.5 * m * (vx * vx + vy * vy) + 0.5 * inertia * omega * omega + m * g * y
    if in_stance:
        hx = x - d * np.sin(theta)
        hy = y + d * np.cos(theta)
        e = e + potential(law, p, np.hypot(hx, hy), eta0)
    return float(e) if np.ndim(e) == 0 else e


def energy_polar(law, p, m, eta0, g, d, inertia, zeta, psi, theta, zeta_dot, psi_dot, omega):
    """Stance energy T + V_tot of (2.2)-(2.3) in polar coordinates, eta from (2.1)."""
    eta = math.sqrt(max(d * d + zeta * zeta + 2.0 * d * zeta * math.cos(psi + theta), 0.0))
    return (
        0.5 * m * (zeta_dot * zeta_dot + zeta * zeta * psi_dot * psi_dot)
        + 0.5 * inertia * omega * omega
        + m * g * zeta * math.cos(psi)
        + potential(law, p, eta, eta0)
    )


def touchdown_energy(m, eta0, beta, g, d, inertia, protocol, v, delta, theta, omega):
    """Energy at touchdown, m/2 v^2 + I/2 omega^2 + m g y_G_TD (spring at rest length)."""
    td = touchdown_state(eta0, beta, d, protocol, v, delta, theta, omega)
    return 0.5 * m * v * v + 0.5 * inertia * omega * omega + m * g * td["y"]


# ----------------------------------------------------------------------------
# stance
# ----------------------------------------------------------------------------
def _stance_result(status, **kw):
    out = dict(
        status=status,
        t_lo=_NAN,
        x_lo=_NAN,
        y_lo=_NAN,
        vx_lo=_NAN,
        vy_lo=_NAN,
        theta_lo=_NAN,
        omega_lo=_NAN,
        zeta_lo=_NAN,
        psi_lo=_NAN,
        zeta_dot_lo=_NAN,
        psi_dot_lo=_NAN,
        psi_td=_NAN,
        eta_min=_NAN,
        t_end=_NAN,
        n_steps=0,
        attempts=0,
    )
    out.update(kw)
    return out


def _polar_rhs(law, p, m, eta0, g, d, inertia):
    inv_m = 1.0 / m

    def rhs(s):
        z, ps, th, zd, pd, td = s
        a = ps + th
        ca, sa = math.cos(a), math.sin(a)
        eta = math.sqrt(max(d * d + z * z + 2.0 * d * z * ca, 0.0))  # (2.1)
        dv = potential_derivative(law, p, eta, eta0)
        fe = dv * inv_m / eta  # V'(eta) / (m eta)
        zdd = z * pd * pd - g * math.cos(ps) - fe * (z + d * ca)  # (2.4a)
        pdd = (-2.0 * zd * pd + g * math.sin(ps) + d * fe * sa) / z  # (2.4b)
        tdd = d * z * dv * sa / (eta * inertia)  # (2.4c)
        return [zd, pd, td, zdd, pdd, tdd]

    return rhs


def _eta_of(d, z, ps, th):
    return np.sqrt(np.maximum(d * d + z * z + 2.0 * d * z * np.cos(ps + th), 0.0))


def stance(
    law,
    p,
    m,
    eta0,
    beta,
    g,
    d,
    inertia,
    protocol,
    v,
    delta,
    theta,
    omega,
    rtol=1e-12,
    atol=1e-12,
    t_max=None,
):
    """Integrate the stance (2.4) in polar coordinates from touchdown to liftoff.

    Parameters
    ----------
    law : {"linear", "air", "air_lls"}
        Spring law (V of :func:`scipy_map.potential`).
    p : float
        k or c (>= 0).
    m, eta0, inertia : float
        Mass, leg rest length, moment of inertia about G (> 0).
    beta : float
        Touchdown leg angle from the ground, in (0, pi/2).
    g : float
        Gravitational acceleration, >= 0.
    d : float
        COM-to-hip distance, >= 0.
    protocol : {"inertial", "body"}
        beta_e = beta or beta - theta.
    v, delta, theta, omega : float
        Touchdown state: COM speed (>= 0), velocity angle below the
        horizontal, pitch, pitch rate.
    rtol, atol : float
        DOP853 tolerances.
    t_max : float, optional
        NO_LIFTOFF bound; default :func:`stance_time_bound`.

    Returns
    -------
    dict
        ``status`` (OK, NAN_INPUT, TOUCHDOWN_OUT_OF_RANGE, FALL, NO_LIFTOFF,
        NUMERICAL_FAILURE); at liftoff (OK): ``t_lo``, the COM state relative
        to the foot ``x_lo, y_lo, vx_lo, vy_lo``, ``theta_lo, omega_lo``, polar
        ``zeta_lo, psi_lo, zeta_dot_lo, psi_dot_lo``; always (when the
        touchdown is valid) ``psi_td``; extra ``eta_min`` (smallest sampled leg
        length), ``t_end``, ``n_steps``, ``attempts``.

    Raises
    ------
    ValueError
        Unknown law or protocol, infinite inputs, or invalid parameters.
    """
    vals = (p, m, eta0, beta, g, d, inertia, v, delta, theta, omega)
    if any(_isnan(a) for a in vals):
        return _stance_result(STATUS["NAN_INPUT"])
    p, m, eta0, beta, g, d, inertia, v, delta, theta, omega = (float(a) for a in vals)
    _check_params(law, p, m, eta0, beta, g, d, inertia, protocol)
    _check_state(v, delta, theta, omega)

    td = touchdown_state(eta0, beta, d, protocol, v, delta, theta, omega)
    if not td["valid"]:
        return _stance_result(STATUS["TOUCHDOWN_OUT_OF_RANGE"])
    psi_td = td["psi"]
    if td["y"] <= 0.0:  # COM at or below the ground at touchdown
        return _stance_result(STATUS["FALL"], psi_td=psi_td, t_end=0.0)

    s0 = np.array([td["zeta"], psi_td, theta, td["zeta_dot"], td["psi_dot"], omega])

    f_rhs = _polar_rhs(law, p, m, eta0, g, d, inertia)
    n_eval = [0]

    def rhs(t, s):
        n_eval[0] += 1
        if n_eval[0] > _MAX_RHS_EVALS:
            raise _TooMuchWork
        return f_rhs(s)

    def ev_liftoff(t, s):
        return _eta_scalar(s) - eta0

    def _eta_scalar(s):
        return math.sqrt(max(d * d + s[0] * s[0] + 2.0 * d * s[0] * math.cos(s[1] + s[2]), 0.0))

    ev_liftoff.terminal = True
    ev_liftoff.direction = 1.0

    def ev_fall_com(t, s):
        return s[0] * math.cos(s[1])

    ev_fall_com.terminal = True
    ev_fall_com.direction = -1.0

    def ev_fall_hip(t, s):
        return s[0] * math.cos(s[1]) + d * math.cos(s[2])

    ev_fall_hip.terminal = True
    ev_fall_hip.direction = -1.0

    r_over = eta0 * (1.0 + _OVERSHOOT)

    def ev_overshoot(t, s):
        return _eta_scalar(s) - r_over

    ev_overshoot.terminal = True
    ev_overshoot.direction = 1.0

    r_sing = _SINGULAR * eta0

    def ev_singular(t, s):
        return min(s[0], _eta_scalar(s)) - r_sing

    ev_singular.terminal = True
    ev_singular.direction = -1.0

    events = [ev_liftoff, ev_fall_com, ev_fall_hip, ev_overshoot, ev_singular]

    v_hip = math.hypot(td["vhx"], td["vhy"])
    t_bound = (
        stance_time_bound(law, p, m, eta0, g, d, inertia, v_hip) if t_max is None else float(t_max)
    )
    # segment-1 time scale
    t_chord = 2.0 * (-(td["hx"] * td["vhx"] + td["hy"] * td["vhy"])) / (v_hip * v_hip)
    t_est = t_chord
    w2 = _w2(law, p, m, eta0, d, inertia)
    if w2 > 0.0:
        t_est = min(t_est, math.pi / math.sqrt(w2))
    if omega != 0.0:
        t_est = min(t_est, 0.5 * math.pi / abs(omega))
    t_1 = min(t_est, t_bound)
    h1 = t_est / _STEP_FRACTION
    h2 = math.inf
    tol_exc = _EXCURSION_TOL * eta0
    tt = np.linspace(0.0, 1.0, _SAMPLES_PER_STEP + 1)[1:-1]

    def run(s_start, t_a, t_b, hmax):
        return solve_ivp(
            rhs,
            (t_a, t_b),
            s_start,
            method="DOP853",
            rtol=rtol,
            atol=atol,
            events=events,
            dense_output=True,
            max_step=hmax,
        )

    for attempt in range(1, _MAX_ATTEMPTS + 1):
        try:
            segs = [run(s0, 0.0, t_1, h1)]
            if segs[0].status == 0 and t_1 < t_bound:
                segs.append(run(segs[0].y[:, -1], t_1, t_bound, h2))
        except _TooMuchWork:
            return _stance_result(STATUS["NUMERICAL_FAILURE"], psi_td=psi_td, attempts=attempt)
        last = segs[-1]
        in_first = len(segs) == 1
        if last.status == -1:
            return _stance_result(
                STATUS["NUMERICAL_FAILURE"],
                psi_td=psi_td,
                t_end=float(last.t[-1]),
                attempts=attempt,
            )
        n_steps = sum(len(sg.t) - 1 for sg in segs)

        def shrink(t_bad, first):
            nonlocal h1, h2
            if first:
                h1 = min(h1, t_bad) / 16.0
            else:
                h2 = min(h2, t_bad - t_1) / 16.0

        if len(last.t_events[3]) > 0:  # (iii) overshoot
            shrink(float(last.t_events[3][0]), in_first)
            continue
        if len(last.t_events[4]) > 0:  # singular polar form / leg direction
            return _stance_result(
                STATUS["NUMERICAL_FAILURE"],
                psi_td=psi_td,
                t_end=float(last.t_events[4][0]),
                n_steps=n_steps,
                attempts=attempt,
            )

        # (ii) dense-output sampling: a stepped-over liftoff or fall
        retry = False
        eta_min = math.inf
        for k, sg in enumerate(segs):
            eta_min = min(eta_min, float(np.min(_eta_of(d, sg.y[0], sg.y[1], sg.y[2]))))
            ts = (sg.t[:-1, None] + np.diff(sg.t)[:, None] * tt[None, :]).ravel()
            if ts.size == 0:
                continue
            yy = sg.sol(ts)
            ee = _eta_of(d, yy[0], yy[1], yy[2])
            eta_min = min(eta_min, float(np.min(ee)))
            yg = yy[0] * np.cos(yy[1])
            hy = yg + d * np.cos(yy[2])
            bad = (ee - eta0 > tol_exc) | (yg < -tol_exc) | (hy < -tol_exc)
            if np.any(bad):
                shrink(float(ts[np.argmax(bad)]), k == 0)
                retry = True
                break
        if retry:
            continue

        if len(last.t_events[0]) > 0:
            t_lo = float(last.t_events[0][0])
            if in_first and (n_steps < _MIN_STEPS or t_lo <= 0.0):  # (i)
                shrink(t_lo if t_lo > 0.0 else h1, True)
                continue
            if eta0 - eta_min < _MIN_COMPRESSION * eta0:
                return _stance_result(
                    STATUS["NUMERICAL_FAILURE"],
                    psi_td=psi_td,
                    eta_min=eta_min,
                    t_end=t_lo,
                    n_steps=n_steps,
                    attempts=attempt,
                )
            s_lo = np.array(last.y_events[0][0], dtype=float)
            # Newton polish in time: eta(t_lo + dt) = eta0
            z, ps, th, zd, pd, thd = s_lo
            eta = _eta_scalar(s_lo)
            a = ps + th
            eta_dot = (z * zd + d * (zd * math.cos(a) - z * math.sin(a) * (pd + thd))) / eta
            if eta_dot > 0.0:
                dt = -(eta - eta0) / eta_dot
                s_lo = s_lo + dt * np.asarray(f_rhs(s_lo))
                t_lo = float(t_lo + dt)
            z, ps, th, zd, pd, thd = (float(q) for q in s_lo)
            sps, cps = math.sin(ps), math.cos(ps)
            return _stance_result(
                STATUS["OK"],
                t_lo=t_lo,
                x_lo=z * sps,
                y_lo=z * cps,
                vx_lo=zd * sps + z * pd * cps,
                vy_lo=zd * cps - z * pd * sps,
                theta_lo=th,
                omega_lo=thd,
                zeta_lo=z,
                psi_lo=ps,
                zeta_dot_lo=zd,
                psi_dot_lo=pd,
                psi_td=psi_td,
                eta_min=eta_min,
                t_end=t_lo,
                n_steps=n_steps,
                attempts=attempt,
            )
        t_fall = [float(last.t_events[i][0]) for i in (1, 2) if len(last.t_events[i]) > 0]
        if t_fall:
            return _stance_result(
                STATUS["FALL"],
                psi_td=psi_td,
                eta_min=eta_min,
                t_end=min(t_fall),
                n_steps=n_steps,
                attempts=attempt,
            )
        return _stance_result(
            STATUS["NO_LIFTOFF"],
            psi_td=psi_td,
            eta_min=eta_min,
            t_end=float(last.t[-1]),
            n_steps=n_steps,
            attempts=attempt,
        )
    return _stance_result(STATUS["NUMERICAL_FAILURE"], psi_td=psi_td, attempts=_MAX_ATTEMPTS)


# ----------------------------------------------------------------------------
# flight
# ----------------------------------------------------------------------------
def _root(fun, a, b):
    """Root of fun in [a, b] with fun(a) > 0 >= fun(b), to rtol = 4 eps."""
    fb = fun(b)
    if fb == 0.0:
        return b
    return optimize.brentq(fun, a, b, xtol=1e-300, rtol=4.0 * _EPS, maxiter=500)


def _first_root(fun, a, b):
    """First falling zero of fun in (a, b], fun(a) > 0 >= fun(b): resample, then brentq."""
    ts = np.linspace(a, b, _FLIGHT_SUBSAMPLES + 1)
    prev = a
    for t in ts[1:]:
        t = float(t)
        if fun(t) <= 0.0:
            return _root(fun, prev, t)
        prev = t
    return _root(fun, a, b)  # pragma: no cover  (fun(b) <= 0 by assumption)


def _first_reach(fun, dfun, ts, fv, dfv, tol):
    """First t in (0, ts[-1]] where fun reaches 0 from above, or touches 0 (|fun| <= tol)
    at a local extremum.  ``fv[0]`` has already been adjusted for the zero at t = 0.
    Returns t or None."""
    fa, fb = fv[:-1], fv[1:]
    da, db = dfv[:-1], dfv[1:]
    cand = (
        ((fa > 0) & (fb <= 0))  # falling sign change
        | ((fa > 0) & (da < 0) & (db > 0))  # interior local minimum
        | ((fa <= 0) & (da > 0) & (db < 0))  # interior local maximum
    )
    for i in np.nonzero(cand)[0]:
        a, b = float(ts[i]), float(ts[i + 1])
        if fa[i] > 0:
            if fb[i] <= 0:
                return _first_root(fun, a, b)
            # both ends above: an interior local minimum
            tm = optimize.brentq(dfun, a, b, xtol=1e-300, rtol=4.0 * _EPS, maxiter=500)
            fm = fun(tm)
            if fm <= 0.0:
                return _first_root(fun, a, tm)
            if fm <= tol:
                return tm  # grazing from above
        else:
            # both ends not above (or rising into the next step): interior local maximum
            tm = optimize.brentq(dfun, a, b, xtol=1e-300, rtol=4.0 * _EPS, maxiter=500)
            fm = fun(tm)
            if fm > 0.0:
                if fb[i] <= 0:
                    return _first_root(fun, tm, b)
                # fb > 0: the next step starts above; handled there
            elif fm >= -tol:
                return tm  # grazing from below (apex at touchdown height)
    return None


def flight(eta0, beta, g, d, protocol, x_lo, y_lo, vx_lo, vy_lo, theta_lo, omega_lo):
    """Ballistic flight (2.5) from liftoff to the next touchdown (see module docstring).

    Parameters
    ----------
    eta0, beta, g, d, protocol : see :func:`stance`.
    x_lo, y_lo, vx_lo, vy_lo : float
        COM state at liftoff (x_lo enters only the returned position).
    theta_lo, omega_lo : float
        Pitch and pitch rate at liftoff.

    Returns
    -------
    dict
        ``status`` (OK, STUMBLE, NUMERICAL_FAILURE), ``t_flight``; at
        touchdown (OK): COM ``x, y, vx, vy``, ``theta``, ``omega``, ``v``,
        ``delta``, and ``t_hip`` (first time the hip height reaches 0, or NaN);
        always ``t_horizon`` (search horizon) and ``n_samples``.
    """
    vx, vy, y0, th0, om = float(vx_lo), float(vy_lo), float(y_lo), float(theta_lo), float(omega_lo)
    body = protocol == "body"
    out = dict(
        status=STATUS["STUMBLE"],
        t_flight=_NAN,
        x=_NAN,
        y=_NAN,
        vx=_NAN,
        vy=_NAN,
        theta=_NAN,
        omega=_NAN,
        v=_NAN,
        delta=_NAN,
        t_hip=_NAN,
        t_horizon=_NAN,
        n_samples=0,
    )
    sin_b = math.sin(beta)

    def hip(t):
        return y0 + vy * t - 0.5 * g * t * t + d * math.cos(th0 + om * t)

    def dhip(t):
        return vy - g * t - d * om * math.sin(th0 + om * t)

    def foot(t):
        th = th0 + om * t
        return (
            y0
            + vy * t
            - 0.5 * g * t * t
            + d * math.cos(th)
            - eta0 * (math.sin(beta - th) if body else sin_b)
        )

    def dfoot(t):
        th = th0 + om * t
        r = vy - g * t - d * om * math.sin(th)
        if body:
            r += eta0 * om * math.cos(beta - th)
        return r

    # search horizon
    if g > 0.0:
        t_hi = (vy + math.sqrt(vy * vy + 2.0 * g * max(y0 + d, 0.0))) / g
        if vy < 0.0:  # same root without cancellation
            t_hi = 2.0 * max(y0 + d, 0.0) / (math.sqrt(vy * vy + 2.0 * g * max(y0 + d, 0.0)) - vy)
    elif vy < 0.0:
        t_hi = (y0 + d) / (-vy)
    elif vy > 0.0:
        t_hi = (eta0 + d - y0) / vy
    elif om != 0.0:
        t_hi = 2.0 * math.pi / abs(om)
    else:
        t_hi = 0.0
    if not t_hi > 0.0:
        return out  # f never crosses (constant, or above for ever): no touchdown
    out["t_horizon"] = t_hi
    h = t_hi / _FLIGHT_MIN_STEPS
    if om != 0.0:
        h = min(h, math.pi / (_FLIGHT_OMEGA_DIV * abs(om)))
    n = math.ceil(t_hi / h)
    if n > _FLIGHT_MAX_SAMPLES:
        out["status"] = STATUS["NUMERICAL_FAILURE"]
        return out
    out["n_samples"] = n + 1
    ts = np.linspace(0.0, t_hi, n + 1)
    thv = th0 + om * ts
    yg = y0 + vy * ts - 0.5 * g * ts * ts
    hv = yg + d * np.cos(thv)
    dhv = vy - g * ts - d * om * np.sin(thv)
    fv = hv - eta0 * (np.sin(beta - thv) if body else sin_b)
    dfv = dhv + (eta0 * om * np.cos(beta - thv) if body else 0.0)
    tol = 16.0 * _EPS * (abs(y0) + abs(vy) * t_hi + 0.5 * g * t_hi * t_hi + d + eta0)
    # the zero at t = 0 is skipped: a value within rounding of 0 counts as "not above"
    if fv[0] <= tol:
        fv[0] = min(fv[0], 0.0)
    if hv[0] <= tol:
        hv[0] = min(hv[0], 0.0)

    t_td = _first_reach(foot, dfoot, ts, fv, dfv, tol)
    if t_td is not None:
        n_hip = int(np.searchsorted(ts, t_td, side="right"))
        ts_h = np.append(ts[:n_hip], t_td)
        hv_h = np.append(hv[:n_hip], hip(t_td))
        dhv_h = np.append(dhv[:n_hip], dhip(t_td))
        t_hip = _first_reach(hip, dhip, ts_h, hv_h, dhv_h, tol)
    else:
        t_hip = _first_reach(hip, dhip, ts, hv, dhv, tol)
    if t_hip is not None:
        out["t_hip"] = t_hip
    if t_td is None or (t_hip is not None and t_hip <= t_td):
        return out  # STUMBLE
    t = t_td
    vy_td = vy - g * t
    out.update(
        status=STATUS["OK"],
        t_flight=t,
        x=float(x_lo) + vx * t,
        y=y0 + vy * t - 0.5 * g * t * t,
        vx=vx,
        vy=vy_td,
        theta=th0 + om * t,
        omega=om,
        v=math.hypot(vx, vy_td),
        delta=math.atan2(-vy_td, vx),
    )
    return out


# ----------------------------------------------------------------------------
# the map
# ----------------------------------------------------------------------------
def return_map(
    law,
    p,
    m,
    eta0,
    beta,
    g,
    d,
    inertia,
    protocol,
    v,
    delta,
    theta,
    omega,
    rtol=1e-12,
    atol=1e-12,
    t_max=None,
):
    """Exact touchdown-to-touchdown map of the pitching SLIP.

    Stance: :func:`stance` ((2.4) in polar coordinates); flight:
    :func:`flight` ((2.5) with the protocol's touchdown condition).

    Parameters
    ----------
    law, p, m, eta0, beta, g, d, inertia, protocol, v, delta, theta, omega,
    rtol, atol, t_max : see :func:`stance`.

    Returns
    -------
    dict
        ``status`` (int, ``STATUS``); next touchdown ``v, delta, theta, omega``
        (NaN unless OK); liftoff ``v_lo = |v_G|``, ``delta_lo = atan2(vy, vx)``,
        ``theta_lo``, ``omega_lo``, ``sweep = psi_lo - psi_td`` (COM),
        ``t_stance``, and the COM state relative to the foot ``x_lo, y_lo,
        vx_lo, vy_lo`` (defined when the stance lifted off: OK, REVERSAL,
        STUMBLE); ``t_flight`` (OK only).
    """
    out = dict(
        status=None,
        v=_NAN,
        delta=_NAN,
        theta=_NAN,
        omega=_NAN,
        v_lo=_NAN,
        delta_lo=_NAN,
        theta_lo=_NAN,
        omega_lo=_NAN,
        sweep=_NAN,
        t_stance=_NAN,
        t_flight=_NAN,
        x_lo=_NAN,
        y_lo=_NAN,
        vx_lo=_NAN,
        vy_lo=_NAN,
    )
    st = stance(
        law, p, m, eta0, beta, g, d, inertia, protocol, v, delta, theta, omega,
        rtol=rtol, atol=atol, t_max=t_max,
    )  # fmt: skip
    if st["status"] != STATUS["OK"]:
        out["status"] = st["status"]
        return out
    x, y, vx, vy = st["x_lo"], st["y_lo"], st["vx_lo"], st["vy_lo"]
    out.update(
        v_lo=math.hypot(vx, vy),
        delta_lo=math.atan2(vy, vx),
        theta_lo=st["theta_lo"],
        omega_lo=st["omega_lo"],
        sweep=st["psi_lo"] - st["psi_td"],
        t_stance=st["t_lo"],
        x_lo=x,
        y_lo=y,
        vx_lo=vx,
        vy_lo=vy,
    )
    if vx <= 0.0:
        out["status"] = STATUS["REVERSAL"]
        return out
    fl = flight(
        float(eta0), float(beta), float(g), float(d), protocol, x, y, vx, vy,
        st["theta_lo"], st["omega_lo"],
    )  # fmt: skip
    if fl["status"] != STATUS["OK"]:
        out["status"] = fl["status"]
        return out
    out.update(
        status=STATUS["OK"],
        v=fl["v"],
        delta=fl["delta"],
        theta=fl["theta"],
        omega=fl["omega"],
        t_flight=fl["t_flight"],
    )
    return out
