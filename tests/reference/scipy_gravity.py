"""SciPy reference for the exact SLIP touchdown-to-touchdown map with gravity in stance (d = 0).

Written from Ghigliazza, Altendorfer, Holmes & Koditschek, "A Simply Stabilized
Running Model" (SIAM J. Appl. Dyn. Syst. 2003), section 2 (equations (2.2)-(2.6),
the touchdown condition of section 2.1.4, and section 2.2), with the project's
conventions (README).  It is meant to check an independent implementation, so it favours
clarity and robustness over speed: plain scalar Python, SciPy's DOP853.

Model
-----
Foot O at the origin during stance, x forward, y up.  psi is measured from the
upward vertical, clockwise positive, so the centre of mass is
G = zeta (sin psi, cos psi), and with d = 0 the leg length is eta = zeta.

Touchdown (section 2.1.4): the leg, uncompressed and at angle beta from the
ground, touches down when G reaches the height eta0 sin(beta):

    G_TD = (-eta0 cos beta, eta0 sin beta),  psi_TD = beta - pi/2,
    v_TD = v (cos delta, -sin delta)          (delta > 0 descending).

Stance: the Lagrangian of (2.2)-(2.3) with d = 0 gives the polar equations
(2.6).  They are integrated here in the equivalent foot-centred Cartesian form
(free of the polar singularity),

    m x'' = -V'(rho) x / rho,   m y'' = -V'(rho) y / rho - m g,   rho = |G|,

which has no trigonometry and no 1/zeta singularity.  selfcheck_gravity.py
compares it with a direct integration of (2.6).

Liftoff (the project's conventions): the first time after touchdown that rho returns to
eta0 while extending (rho increasing), also for the air spring whose force is
not zero there.

Flight: the ballistic solution (2.5) in closed form; the next touchdown is the
crossing of the height eta0 sin(beta) on the descending branch.

Event handling
--------------
* The liftoff function rho - eta0 is zero at the start of stance.  It is a
  terminal event with direction +1 and is *not* moved off the start: at
  touchdown the radial velocity is -v cos(beta - delta) < 0 for delta strictly
  inside (beta - pi/2, beta), so rho first decreases below eta0 and the first
  +1 crossing is liftoff.  SciPy tests a +1 crossing as g_old <= 0 <= g_new, so
  a zero (or rounding-level) value at t = 0 does not trigger as long as the
  first step ends with rho < eta0.  A radial velocity >= 0 formed from the
  rounded touchdown state (possible only within rounding of glancing contact,
  which the resolution guard below already rejects) gives NUMERICAL_FAILURE.
* SciPy only compares the event function at step ends, so two sign changes
  inside one step are invisible (STYLE.md section 4, scipy #9228).  The stance
  is therefore integrated in two segments.  Segment 1, [0, T_est], with
  ``max_step = T_est / 10`` and ``T_est = min(2 b / v, pi / w)`` (b = eta0
  cos(beta - delta) is half the chord, 2 b / v the chord time of an unloaded
  leg, the scale of a near-glancing stance, which the error control alone
  would cross in one step; w^2 = V''(eta0)/m, pi / w the half period of a
  head-on bounce).  Segment 2, [T_est, t_max], starts with rho < eta0, so its
  first +1 crossing is liftoff, and has no step cap.  Every run is verified:
  (i) a liftoff in segment 1 must come after at least 8 accepted steps (rules
  out a spurious root at t = 0, where brentq would be started on a bracket
  whose left end is the zero at touchdown, and a stance hidden inside the
  first step); (ii) rho is sampled on the dense output, 16 points per step; an
  excursion rho - eta0 > 1e-12 eta0 before the end means a liftoff was stepped
  over; (iii) a terminal event at rho = eta0 (1 + 1e-9) stops a run that has
  stepped over one (the stance ODE would otherwise run on outside the leg).
  On failure the run is repeated with a 16 times smaller max_step in the
  segment concerned, at most 6 times, then NUMERICAL_FAILURE.  A cap of 3e6
  right-hand-side evaluations per stance also gives NUMERICAL_FAILURE.
* FALL: terminal event y = 0 with direction -1 (y > 0 is psi in (-pi/2, pi/2)).
  With the spring compressed, y'' < 0 whenever y < 0, so y cannot dip below 0
  and come back inside one step.  Events found in the same step are taken in
  time order (SciPy sorts them).
* The liftoff state from the dense output is polished by one Newton step in
  time (dt = -(rho - eta0) / rho'), so rho_lo = eta0 to rounding.
* Time bound (NO_LIFTOFF): ``t_max = 1000 eta0 / v + 100 sqrt(eta0 / g) +
  100 pi / w`` (terms with g = 0 or w = 0 are dropped); callers may pass a
  smaller ``t_max``.  A trapped stance that never lifts off and never falls is
  not expected for these potentials (the inverted pendulum has no well in psi),
  so NO_LIFTOFF is a safety net.

Accuracy limit: the Cartesian state resolves the compression only above the
rounding level of eta0 (~1e-16 eta0), and the error of the liftoff root is
about 1e-16 eta0 / (maximal compression).  Near glancing the maximal
compression is at most the sagitta eta0 (1 - sin(beta - delta)) ~ eta0
cos^2(beta - delta) / 2, so: if sagitta + g T^2 / 2 (T = chord time) is
below 1e-10 eta0 (cos(beta - delta) below ~1.4e-5), or if the integrated
compression is below 1e-10 eta0, the status is NUMERICAL_FAILURE rather than
a value with a relative error above ~1e-6.  (For beta = 1, delta = 1 - fl(pi/2)
is inside the range by ~6e-17 and lands here.)

Statuses (``STATUS``; the first failure in time order): NAN_INPUT (any input
is NaN), TOUCHDOWN_OUT_OF_RANGE (delta not strictly inside (beta - pi/2,
beta)), FALL / NO_LIFTOFF / NUMERICAL_FAILURE (stance), REVERSAL (vx_lo <= 0 at
liftoff), STUMBLE (flight never reaches eta0 sin beta on a descending branch).
NO_LIFTOFF_ENERGY (code 2) belongs to the gravity-free map and is not used.
"""

import math

import numpy as np
from scipy.integrate import solve_ivp

try:  # imported as tests.reference.scipy_gravity
    from .scipy_map import potential
except ImportError:  # imported with tests/reference on sys.path
    from scipy_map import potential

__all__ = [
    "LAWS",
    "STATUS",
    "T_MAX_DOC",
    "energy",
    "potential_derivative",
    "return_map",
    "stance",
    "stance_time_bound",
]

STATUS = {
    "OK": 0,
    "TOUCHDOWN_OUT_OF_RANGE": 1,
    "NO_LIFTOFF_ENERGY": 2,  # gravity-free map only; not produced here
    "REVERSAL": 3,
    "STUMBLE": 4,
    "NAN_INPUT": 5,
    "NUMERICAL_FAILURE": 6,
    "FALL": 7,
    "NO_LIFTOFF": 8,
}

LAWS = ("linear", "air", "air_lls")

T_MAX_DOC = "1000 eta0/v + 100 sqrt(eta0/g) + 100 pi/w,  w = sqrt(V''(eta0)/m)"

_MIN_STEPS = 8  # accepted steps required in a stance that lifts off
_STEP_FRACTION = 10.0  # max_step = T_est / _STEP_FRACTION
_SAMPLES_PER_STEP = 16  # dense-output samples per step in the excursion check
_EXCURSION_TOL = 1e-12  # relative to eta0
_MAX_ATTEMPTS = 6
_OVERSHOOT = 1e-9  # relative; rho > eta0 (1 + _OVERSHOOT) means a liftoff was stepped over
_MIN_COMPRESSION = 1e-10  # relative; below it the liftoff time is rounding-dominated

_MAX_RHS_EVALS = 3_000_000  # work cap over all attempts of one stance (NUMERICAL_FAILURE)

_NAN = math.nan


class _TooMuchWork(Exception):
    pass


# ----------------------------------------------------------------------------
# helpers
# ----------------------------------------------------------------------------
def _two_sum(x, y):
    s = x + y
    bb = s - x
    return s, (x - (s - bb)) + (y - bb)


def _theta_trig(beta, delta):
    """sin and cos of theta = beta - delta, with theta formed in double-double.

    Returns ``(inside, sin_theta, cos_theta)``; ``inside`` is true iff delta is
    strictly inside (beta - pi/2, beta), i.e. theta in (0, pi/2).
    """
    th, th_lo = _two_sum(beta, -delta)
    st = math.sin(th) + math.cos(th) * th_lo
    ct = math.cos(th) - math.sin(th) * th_lo
    inside = (th > 0.0 or (th == 0.0 and th_lo > 0.0)) and th < 3.0 and ct > 0.0
    return inside, st, ct


def _isnan(a):
    try:
        return math.isnan(float(a))
    except (TypeError, ValueError):
        return False


def _check_params(law, p, m, eta0, beta, g, v):
    if law not in LAWS:
        raise ValueError(f"unknown spring law {law!r}; expected one of {LAWS}")
    for name, val in (("p", p), ("m", m), ("eta0", eta0), ("beta", beta), ("g", g), ("v", v)):
        if not math.isfinite(val):
            raise ValueError(f"{name} must be finite, got {val!r}")
    if p < 0.0:
        raise ValueError(f"spring parameter must be >= 0, got {p!r}")
    if m <= 0.0 or eta0 <= 0.0 or v <= 0.0:
        raise ValueError("m, eta0 and v must be > 0")
    if g < 0.0:
        raise ValueError(f"g must be >= 0, got {g!r}")
    if not 0.0 < beta < math.pi:
        raise ValueError(f"beta must lie in (0, pi) (touchdown height > 0), got {beta!r}")


def potential_derivative(law, p, eta, eta0):
    """V'(eta) for the built-in spring laws (d = 0, so eta = zeta).

    ``"linear"``: k (eta - eta0); ``"air"``: -c / eta^3 (the inverse cubic
    force of section 2.1.1); ``"air_lls"``: -c (eta0 - eta) / (eta^3 eta0).

    Parameters
    ----------
    law : {"linear", "air", "air_lls"}
    p : float
        k or c.
    eta, eta0 : float
        Leg length and rest length.

    Returns
    -------
    float
    """
    if law == "linear":
        return p * (eta - eta0)
    if law == "air":
        return -p / (eta * eta * eta)
    if law == "air_lls":
        return -p * (eta0 - eta) / (eta * eta * eta * eta0)
    raise ValueError(f"unknown spring law {law!r}; expected one of {LAWS}")


def _omega2(law, p, m, eta0):
    """V''(eta0) / m, the small-oscillation rate of the leg at rest length."""
    if law == "linear":
        kk = p
    elif law == "air":
        kk = 3.0 * p / eta0**4
    else:
        kk = p / eta0**4
    return kk / m


def stance_time_bound(law, p, m, eta0, g, v):
    """The NO_LIFTOFF time bound ``1000 eta0/v + 100 sqrt(eta0/g) + 100 pi/w``.

    w = sqrt(V''(eta0)/m); the gravity term is dropped for g = 0 and the spring
    term for w = 0.

    Returns
    -------
    float
    """
    t = 1000.0 * eta0 / v
    if g > 0.0:
        t += 100.0 * math.sqrt(eta0 / g)
    w2 = _omega2(law, p, m, eta0)
    if w2 > 0.0:
        t += 100.0 * math.pi / math.sqrt(w2)
    return t


def _stance_time_estimate(law, p, m, eta0, v, ct):
    """Time scale of a short stance, min(chord time 2 b / v, pi / w): segment 1."""
    b = eta0 * ct
    t_chord = 2.0 * b / v
    w2 = _omega2(law, p, m, eta0)
    est = t_chord
    if w2 > 0.0:
        est = min(est, math.pi / math.sqrt(w2))
    return est


def energy(law, p, m, eta0, g, x, y, vx, vy, in_stance=True):
    """Total energy T + V_tot of a state, (2.2)-(2.3) with d = 0.

    E = m/2 (vx^2 + vy^2) + m g y + V(rho) in stance (foot at the origin,
    rho = sqrt(x^2 + y^2)), and without the spring term in flight.  The zero of
    gravitational energy is the ground (the paper's section 2.1.1 puts it at
    eta0 sin beta; only differences matter).  V(eta0) = 0 for all three laws, so
    stance and flight energies agree at touchdown and liftoff.

    Parameters
    ----------
    law, p : see :func:`scipy_map.potential`.
    m, eta0, g : float
    x, y, vx, vy : float or array_like
        Foot-centred position and velocity of the centre of mass.
    in_stance : bool
        Include the spring potential.

    Returns
    -------
    float or ndarray
    """
    x, y, vx, vy = (np.asarray(a, dtype=float) for a in (x, y, vx, vy))
    e = 0.5 * m * (vx * vx + vy * vy) + m * g * y
    if in_stance:
        e = e + potential(law, p, np.hypot(x, y), eta0)
    return float(e) if np.ndim(e) == 0 else e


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
        psi_lo=_NAN,
        t_end=_NAN,
        n_steps=0,
        attempts=0,
    )
    out.update(kw)
    return out


def stance(law, p, m, eta0, beta, g, v, delta, rtol=1e-13, atol=1e-13, t_max=None):
    """Integrate the stance phase with gravity from touchdown to liftoff.

    Equations (2.6) (d = 0) in foot-centred Cartesian coordinates,
    ``m x'' = -V'(rho) x/rho``, ``m y'' = -V'(rho) y/rho - m g``, from the
    touchdown state of section 2.1.4, G = (-eta0 cos beta, eta0 sin beta),
    velocity v (cos delta, -sin delta), with ``solve_ivp(method="DOP853")`` and
    terminal directional events: liftoff (rho - eta0, direction +1), fall
    (y, direction -1) and an overshoot guard (rho - eta0 (1 + 1e-9), +1).  See
    the module docstring for the two segments, max_step and the checks.

    Parameters
    ----------
    law : {"linear", "air", "air_lls"}
        Spring law; V as in :func:`scipy_map.potential`.
    p : float
        k (linear) or c (air laws), >= 0.
    m, eta0 : float
        Mass and leg rest length, > 0.
    beta : float
        Leg angle from the ground at touchdown, in (0, pi).
    g : float
        Gravitational acceleration, >= 0.
    v, delta : float
        Touchdown speed (> 0) and velocity angle below the horizontal.
    rtol, atol : float
        DOP853 tolerances.
    t_max : float, optional
        Time bound for NO_LIFTOFF; default :func:`stance_time_bound`.

    Returns
    -------
    dict
        ``status`` (``STATUS`` code: OK, NAN_INPUT, TOUCHDOWN_OUT_OF_RANGE,
        FALL, NO_LIFTOFF, NUMERICAL_FAILURE); at liftoff (status OK) ``t_lo``,
        the foot-centred state ``x_lo, y_lo, vx_lo, vy_lo`` and
        ``psi_lo = atan2(x_lo, y_lo)``, else NaN.  Extra keys: ``t_end`` (time
        the stance ended: liftoff, fall, or the bound), ``n_steps`` (accepted
        steps of the final run, both segments), ``attempts`` (runs made).

    Raises
    ------
    ValueError
        For an unknown law or finite-but-invalid parameters (m, eta0, v <= 0,
        p < 0, g < 0, beta outside (0, pi)) or infinite inputs.
    """
    vals = (p, m, eta0, beta, g, v, delta)
    if any(_isnan(a) for a in vals):
        return _stance_result(STATUS["NAN_INPUT"])
    p, m, eta0, beta, g, v, delta = (float(a) for a in vals)
    _check_params(law, p, m, eta0, beta, g, v)
    if not math.isfinite(delta):
        raise ValueError(f"delta must be finite, got {delta!r}")
    inside, st, ct = _theta_trig(beta, delta)
    if not inside:
        return _stance_result(STATUS["TOUCHDOWN_OUT_OF_RANGE"])

    x0, y0 = -eta0 * math.cos(beta), eta0 * math.sin(beta)
    vx0, vy0 = v * math.cos(delta), -v * math.sin(delta)
    s0 = np.array([x0, y0, vx0, vy0])

    # A priori resolution guard: the compression of a short (near-glancing)
    # stance is at most about the sagitta of its chord, eta0 (1 - sin theta),
    # plus the gravitational sag g T^2/2 over the chord time T = 2 b / v.
    t_chord = 2.0 * eta0 * ct / v
    if eta0 * ct * ct / (1.0 + st) + 0.5 * g * t_chord * t_chord < _MIN_COMPRESSION * eta0:
        return _stance_result(STATUS["NUMERICAL_FAILURE"])

    # Radial velocity of the rounded state; -v cos(beta - delta) < 0 in exact
    # arithmetic, and past the guard above cos(beta - delta) > 1e-5, so a leg
    # that would start by extending cannot occur.  Kept as a defensive check.
    if x0 * vx0 + y0 * vy0 >= 0.0:
        return _stance_result(STATUS["NUMERICAL_FAILURE"])

    inv_m = 1.0 / m
    n_eval = [0]

    def rhs(t, s):
        n_eval[0] += 1
        if n_eval[0] > _MAX_RHS_EVALS:
            raise _TooMuchWork
        x, y, vx, vy = s
        rho = math.hypot(x, y)
        f = -potential_derivative(law, p, rho, eta0) * inv_m / rho
        return [vx, vy, f * x, f * y - g]

    def ev_liftoff(t, s):
        return math.hypot(s[0], s[1]) - eta0

    ev_liftoff.terminal = True
    ev_liftoff.direction = 1.0

    def ev_fall(t, s):
        return s[1]

    ev_fall.terminal = True
    ev_fall.direction = -1.0

    # Safety net for a stepped-over liftoff: rho clearly beyond eta0.
    r_over = eta0 * (1.0 + _OVERSHOOT)

    def ev_overshoot(t, s):
        return math.hypot(s[0], s[1]) - r_over

    ev_overshoot.terminal = True
    ev_overshoot.direction = 1.0

    t_bound = stance_time_bound(law, p, m, eta0, g, v) if t_max is None else float(t_max)
    t_est = _stance_time_estimate(law, p, m, eta0, v, ct)
    # Segment 1, [0, t_1]: the liftoff function starts at zero here, so the
    # step is capped.  Segment 2, [t_1, t_bound]: rho < eta0 at its start, so
    # the first +1 crossing is liftoff; no cap unless a check fails.
    t_1 = min(t_est, t_bound)
    h1 = t_est / _STEP_FRACTION
    h2 = math.inf
    tol_exc = _EXCURSION_TOL * eta0
    tt = np.linspace(0.0, 1.0, _SAMPLES_PER_STEP + 1)[1:-1]
    events = [ev_liftoff, ev_fall, ev_overshoot]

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
            if segs[0].status == 0 and t_1 < t_bound:  # no terminal event in segment 1
                segs.append(run(segs[0].y[:, -1], t_1, t_bound, h2))
        except _TooMuchWork:
            return _stance_result(STATUS["NUMERICAL_FAILURE"], attempts=attempt)
        last = segs[-1]
        in_first = len(segs) == 1
        if last.status == -1:
            return _stance_result(
                STATUS["NUMERICAL_FAILURE"], t_end=float(last.t[-1]), attempts=attempt
            )
        n_steps = sum(len(sg.t) - 1 for sg in segs)

        def shrink(t_bad, first):
            # smaller cap for the segment in which a check failed
            nonlocal h1, h2
            if first:
                h1 = min(h1, t_bad) / 16.0
            else:
                h2 = min(h2, t_bad - t_1) / 16.0

        if len(last.t_events[2]) > 0:  # (iii) overshoot: a liftoff was stepped over
            shrink(float(last.t_events[2][0]), in_first)
            continue

        # (ii) excursion above eta0 before the end: a liftoff was stepped over.
        retry = False
        rho_min = math.inf
        for k, sg in enumerate(segs):
            rho_min = min(rho_min, float(np.min(np.hypot(sg.y[0], sg.y[1]))))
            ts = (sg.t[:-1, None] + np.diff(sg.t)[:, None] * tt[None, :]).ravel()
            if ts.size == 0:
                continue
            yy = sg.sol(ts)
            rr = np.hypot(yy[0], yy[1])
            rho_min = min(rho_min, float(np.min(rr)))
            exc = rr - eta0 > tol_exc
            if np.any(exc):
                shrink(float(ts[np.argmax(exc)]), k == 0)
                retry = True
                break
        if retry:
            continue

        if len(last.t_events[0]) > 0:
            t_lo = float(last.t_events[0][0])
            # (i) enough steps, no root at the start
            if in_first and (n_steps < _MIN_STEPS or t_lo <= 0.0):
                shrink(t_lo if t_lo > 0.0 else h1, True)
                continue
            if eta0 - rho_min < _MIN_COMPRESSION * eta0:
                # compression near the rounding level of the state: the
                # liftoff root is dominated by rounding noise
                return _stance_result(
                    STATUS["NUMERICAL_FAILURE"], t_end=t_lo, n_steps=n_steps, attempts=attempt
                )
            s_lo = np.array(last.y_events[0][0], dtype=float)
            # Newton polish in time: rho(t_lo + dt) = eta0
            rho = math.hypot(s_lo[0], s_lo[1])
            rdot = (s_lo[0] * s_lo[2] + s_lo[1] * s_lo[3]) / rho
            if rdot > 0.0:
                dt = -(rho - eta0) / rdot
                s_lo = s_lo + dt * np.asarray(rhs(t_lo, s_lo))
                t_lo = float(t_lo + dt)
            x, y, vx, vy = (float(a) for a in s_lo)
            return _stance_result(
                STATUS["OK"],
                t_lo=t_lo,
                x_lo=x,
                y_lo=y,
                vx_lo=vx,
                vy_lo=vy,
                psi_lo=math.atan2(x, y),
                t_end=t_lo,
                n_steps=n_steps,
                attempts=attempt,
            )
        if len(last.t_events[1]) > 0:
            return _stance_result(
                STATUS["FALL"],
                t_end=float(last.t_events[1][0]),
                n_steps=n_steps,
                attempts=attempt,
            )
        return _stance_result(
            STATUS["NO_LIFTOFF"], t_end=float(last.t[-1]), n_steps=n_steps, attempts=attempt
        )
    return _stance_result(STATUS["NUMERICAL_FAILURE"], attempts=_MAX_ATTEMPTS)


# ----------------------------------------------------------------------------
# flight and the map
# ----------------------------------------------------------------------------
def _flight(y_lo, vy_lo, h_td, g):
    """Closed-form ballistic flight (2.5) to the descending crossing of y = h_td.

    Returns ``(t_flight, vy_td)`` or None if the descending crossing does not
    exist (stumble).  With D = vy^2 - 2 g (h_td - y_lo) the crossing is at
    t = (vy + sqrt(D)) / g = 2 (y_lo - h_td) / (sqrt(D) - vy), the second form
    used for vy < 0 (no cancellation, and valid for g = 0).
    """
    dy = y_lo - h_td
    D = vy_lo * vy_lo + 2.0 * g * dy
    if D < 0.0:  # apex below the touchdown height (2.25)
        return None
    sq = math.sqrt(D)
    if vy_lo < 0.0:
        if dy < 0.0:  # below the touchdown height and moving down
            return None
        t = 2.0 * dy / (sq - vy_lo)
    else:
        if g == 0.0:  # never comes down
            return None
        t = (vy_lo + sq) / g
    return t, -sq


def return_map(law, p, m, eta0, beta, g, v, delta, rtol=1e-13, atol=1e-13, t_max=None):
    """Exact touchdown-to-touchdown map with gravity in stance (d = 0).

    Stance: :func:`stance` (integration of (2.6) in Cartesian form) from the
    touchdown state of section 2.1.4 to liftoff at rho = eta0.  Liftoff
    quantities: ``v_lo = |v(t_lo)|``, ``delta_lo = atan2(vy_lo, vx_lo)`` (angle
    above the horizontal, as in (2.16)), ``sweep = psi_lo - psi_TD`` with
    psi_TD = beta - pi/2, evaluated as the clockwise angle between the
    touchdown and liftoff rays, ``atan2(x_lo y_TD - x_TD y_lo, x_TD x_lo +
    y_TD y_lo)``.  Flight: (2.5) in closed form to the descending crossing of
    the touchdown height eta0 sin(beta) (section 2.1.4); the next state is
    ``v_next = sqrt(vx_lo^2 + vy_td^2)``, ``delta_next = atan2(-vy_td,
    vx_lo)``, vy_td = -sqrt(vy_lo^2 + 2 g (y_lo - eta0 sin beta)).

    Status, the first failure in time order: NAN_INPUT,
    TOUCHDOWN_OUT_OF_RANGE, then the stance statuses (FALL, NO_LIFTOFF,
    NUMERICAL_FAILURE), REVERSAL if vx_lo <= 0, STUMBLE if the flight from
    the liftoff state never reaches eta0 sin(beta) on a descending branch
    (apex below it (2.25)-(2.26), or below it and moving down at liftoff;
    with g = 0 also vy_lo >= 0).

    Parameters
    ----------
    law, p, m, eta0, beta, g, v, delta, rtol, atol, t_max : see :func:`stance`.

    Returns
    -------
    dict
        ``v``, ``delta``: next touchdown state (NaN unless OK); ``status``;
        ``v_lo``, ``delta_lo``, ``sweep``, ``t_stance``: defined whenever the
        stance lifted off (OK, REVERSAL, STUMBLE), else NaN; ``t_flight``:
        defined for OK only.
    """
    out = dict(
        v=_NAN,
        delta=_NAN,
        status=None,
        v_lo=_NAN,
        delta_lo=_NAN,
        sweep=_NAN,
        t_stance=_NAN,
        t_flight=_NAN,
    )
    st = stance(law, p, m, eta0, beta, g, v, delta, rtol=rtol, atol=atol, t_max=t_max)
    if st["status"] != STATUS["OK"]:
        out["status"] = st["status"]
        return out
    beta, eta0, g = float(beta), float(eta0), float(g)
    x_td, y_td = -eta0 * math.cos(beta), eta0 * math.sin(beta)
    x, y, vx, vy = st["x_lo"], st["y_lo"], st["vx_lo"], st["vy_lo"]
    out["t_stance"] = st["t_lo"]
    out["v_lo"] = math.hypot(vx, vy)
    out["delta_lo"] = math.atan2(vy, vx)
    out["sweep"] = math.atan2(x * y_td - x_td * y, x_td * x + y_td * y)
    if vx <= 0.0:
        out["status"] = STATUS["REVERSAL"]
        return out
    fl = _flight(y, vy, y_td, g)
    if fl is None:
        out["status"] = STATUS["STUMBLE"]
        return out
    t_fl, vy_next = fl
    out["t_flight"] = t_fl
    out["v"] = math.hypot(vx, vy_next)
    out["delta"] = math.atan2(-vy_next, vx)
    out["status"] = STATUS["OK"]
    return out
