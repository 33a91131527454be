"""Lyapunov exponents (3.1)–(3.2) of the gravity-free map against a SciPy orbit and Figure 12."""

from __future__ import annotations

import math

import numpy as np
import pytest

import slipfast
from reference import scipy_map
from slipfast import Status

FIG12 = {"c": 0.01839, "eta0": 0.173, "beta": 0.961}  # m = 1, g = 9.81


def fig12():
    return slipfast.Hopper(slipfast.AirSpring(FIG12["c"]), eta0=FIG12["eta0"], beta=FIG12["beta"])


def test_the_exponent_is_the_reference_orbit_average():
    """At v̄ = 1.6 (a stable period-2 regime: orbits do not separate) the exponent over 1500
    iterations equals the average of ln|dP₂/dδ| along the SciPy reference orbit, its
    derivative by Richardson central differences."""
    c, eta0, beta = FIG12["c"], FIG12["eta0"], FIG12["beta"]
    v, n = 1.6, 1500

    def ref(d):
        return scipy_map.return_map("air", c, 1.0, eta0, beta, 9.81, v, d)["delta"]

    def slope(d, h=1e-6):
        c1 = (ref(d + h) - ref(d - h)) / (2 * h)
        c2 = (ref(d + 2 * h) - ref(d - 2 * h)) / (4 * h)
        return (4 * c1 - c2) / 3

    d, total = 0.5 * beta, 0.0
    for _ in range(n):
        total += math.log(abs(slope(d)))
        d = ref(d)
    ours = fig12().lyapunov(v, n_max=n, full=True)
    assert ours.status == Status.OK and ours.iterations == n
    assert abs(ours.exponent - total / n) < 1e-6


def test_figure_12_exponent_turns_positive_near_1_713():
    """Section 3.2.1: λ > 0 from v̄_Chaos ≈ 1.713, before the gap at 1.7162 (gravity-free), within
    0.2 %. All 10⁴ iterations (full=True): the rule (3.2) can stop early by coincidence."""
    v = np.linspace(1.70, 1.7150, 151)
    res = fig12().lyapunov(v, full=True)
    assert np.all(res.status == Status.OK)
    positive = v[res.exponent > 0]
    assert positive.size and abs(positive[0] / 1.713 - 1) < 2e-3
    # Period-doubled but not chaotic just below: negative exponents there.
    assert np.all(res.exponent[v < 1.705] < 0)


def test_the_rule_stops_early_and_reports_k():
    res = fig12().lyapunov([1.55, 1.60], tol=1e-6)
    assert np.all(res.status == Status.OK)
    assert np.all(res.iterations < 10_000)
    full = fig12().lyapunov([1.55, 1.60], full=True)
    assert np.all(full.iterations == 10_000)
    # Where the rule stopped, the exponent is near the full one (not necessarily within tol).
    assert np.all(np.abs(np.asarray(res.exponent) - np.asarray(full.exponent)) < 0.05)


def test_orbits_that_leave_the_domain_say_why():
    # Past the gap's onset many orbits stumble into it (Figure 6(d)'s fate).
    hopper = slipfast.Hopper(slipfast.LinearSpring(100.0), eta0=1.5, beta=1.25)
    res = hopper.lyapunov(6.0, delta0=0.1)
    assert res.status == Status.STUMBLE and math.isnan(res.exponent) and res.iterations < 100


def test_results_do_not_depend_on_the_thread_count():
    v = np.linspace(1.6, 1.716, 40)
    one = fig12().lyapunov(v, full=True, n_max=2000, n_threads=1)
    two = fig12().lyapunov(v, full=True, n_max=2000, n_threads=2)
    np.testing.assert_array_equal(one.exponent, two.exponent)


@pytest.mark.parametrize(("kw", "name"), [({"n_max": 1}, "n_max"), ({"tol": 0.0}, "tol")])
def test_bad_input(kw, name):
    with pytest.raises(slipfast.InvalidParameterError, match=name):
        fig12().lyapunov(1.6, **kw)


def test_with_gravity_in_stance_the_exponent_turns_positive_near_1_6932():
    """Section 3.2.1 with gravity in stance (c/m = 0.03839, η0 = 0.17, β = 0.961): λ > 0 from
    v̄_Chaos = 1.6932, before the gap at 1.697; within 0.2 %. Orbits start on the stable gait
    at v̄ = 1.65."""
    hopper = slipfast.Hopper(slipfast.AirSpring(0.03839), eta0=0.17, beta=0.961)
    d0 = float(hopper.fixed_points(1.65, stance="gravity").delta[0])
    v = np.linspace(1.688, 1.6955, 16)
    res = hopper.lyapunov(v, delta0=d0, stance="gravity")
    ok = res.status == Status.OK
    positive = v[ok & (np.nan_to_num(res.exponent, nan=-1.0) > 0)]
    assert positive.size and abs(positive[0] / 1.6932 - 1) < 2e-3


def _interrupted_after(call, delay=0.3):
    """Run ``call`` and send Ctrl-C after ``delay``; the latency from the signal to the raise."""
    import _thread
    import threading
    import time

    sent = []

    def interrupt():
        sent.append(time.perf_counter())
        _thread.interrupt_main()

    timer = threading.Timer(delay, interrupt)
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            call()
    finally:
        timer.cancel()
    return time.perf_counter() - sent[0]


def test_ctrl_c_interrupts_long_sweeps_promptly():
    """A sweep of tens of seconds stops within half a second of Ctrl-C (chunks of 16 orbits for
    the exponents, 64 starts for basins, gravity-free)."""
    v = np.linspace(1.515, 1.7162, 20_000)
    assert _interrupted_after(lambda: fig12().lyapunov(v, full=True, n_threads=1)) < 0.5
    grid_v = np.linspace(1.5, 1.72, 2000)[:, None]
    grid_d = np.linspace(0.0, 0.961, 1000)[None, :]
    basins = fig12().basins
    assert _interrupted_after(lambda: basins(grid_v, grid_d, n_max=5000, n_threads=1)) < 0.5
