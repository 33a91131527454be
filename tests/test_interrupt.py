"""Ctrl-C: every long entry point stops within a second of SIGINT and leaves the process healthy.

Each case runs in a subprocess. A timer thread sends SIGINT to the process once the call has
run for a while and notes when; the main thread's call must raise ``KeyboardInterrupt``
(nothing else, and not a result) within ``LATENCY`` of it, after which a quick map still gives
the right answer. The calls are chosen to take minutes if not interrupted, and each is a case
that did not stop in time before (an orbit of 3e7 strides, a grid of 1e7 points, a branch of
1e7 points, ...).
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import textwrap
import time

import pytest

# Measured from the signal to the exception; the core polls within ~1 ms of work and the
# watching thread every 25 ms, so this leaves room for a loaded 2-core machine.
LATENCY = 1.0

HARNESS = textwrap.dedent(
    """
    import json, math, os, signal, sys, threading, time
    import numpy as np
    import slipfast
    from slipfast import Hopper, LinearSpring, AirSpring, CustomSpring, CallableSpring

    FIG3 = Hopper(LinearSpring(100.0), eta0=1.5, beta=1.25)
    FIG5A = Hopper(LinearSpring(100.0), eta0=1.5, beta=1.0, d=0.015, inertia=2.25e-2)
    AIR = Hopper(AirSpring(0.01839), eta0=0.173, beta=0.961)
    sent = []
    before = FIG3.return_map(5.0, 0.3).delta
    SETUP

    def interrupt(after):
        time.sleep(after)
        sent.append(time.perf_counter())
        os.kill(os.getpid(), signal.SIGINT)

    threading.Thread(target=interrupt, args=(DELAY,), daemon=True).start()
    start = time.perf_counter()
    outcome = "returned"
    try:
        CALL
    except KeyboardInterrupt:
        outcome = "interrupted"
    except BaseException as e:
        outcome = f"{type(e).__name__}: {e}"
    caught = time.perf_counter()
    # Healthy after: the same map, the same answer, and a batch on the pool.
    healthy = FIG3.return_map(5.0, 0.3).delta == before and bool(
        np.all(FIG3.return_map(np.full(1000, 5.0), 0.3).delta == before))
    print(json.dumps({
        "outcome": outcome,
        "latency": caught - sent[0] if sent else None,
        "ran": caught - start,
        "healthy": bool(healthy),
    }))
    """
)


def run_case(call: str, delay: float = 0.5, timeout: float = 120.0) -> dict[str, object]:
    # Inputs are made before the clock starts: numpy's own copies are not ours to interrupt.
    setup, _, call = call.rpartition("\n")
    code = HARNESS.replace("SETUP", setup).replace("CALL", call).replace("DELAY", repr(delay))
    proc = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=timeout
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    return json.loads(proc.stdout.strip().splitlines()[-1])


# Each call would run for minutes (or hours) if not interrupted.
# A case is "setup\ncall": the setup (one line) runs before the clock starts.
CASES = {
    "return_map": "v = np.full(3 * 10**7, 5.0)\nFIG3.return_map(v, 0.3, progress=False)",
    "sweep_angle": "v = np.full(3 * 10**7, 5.0)\nFIG3.sweep_angle(v, 0.3, progress=False)",
    "turning_point": "v = np.full(3 * 10**7, 5.0)\nFIG3.turning_point(v, 0.3, progress=False)",
    "exact_map": (
        "v = np.full(10**7, 5.0)\n"
        "FIG3.return_map(v, 0.3, stance='gravity', derivative=True, progress=False)"
    ),
    "exact_stiff_custom": (
        "Hopper(CustomSpring('k/2*(eta0-eta)^2 + a*(eta0-eta)^4', k=100.0, a=1e9), eta0=1.5,"
        " beta=1.25).return_map(np.full(10**6, 5.0), 0.3, stance='gravity', rtol=1e-13,"
        " progress=False)"
    ),
    "pitching_map": (
        "v = np.full(10**7, 7.93)\n"
        "FIG5A.return_map(v, 0.147, -0.01, -0.09, derivative=True, progress=False)"
    ),
    "fixed_points": "FIG3.fixed_points(5.0, grid=10**7)",
    "fixed_points_gravity": "FIG3.fixed_points(5.0, stance='gravity', grid=10**7)",
    "periodic_orbits": "FIG3.periodic_orbits(5.0, 64, grid=10**5)",
    "branch": "FIG3.branch(0.3, 5.0, (3.0, 14.0), step=1e-7, max_points=10**7)",
    "saddle_node_speed": "FIG3.saddle_node_speed(0.1, 100.0, scan=10**6, grid=10**5)",
    "gap_onset_speed": "AIR.gap_onset_speed(0.5, 1.7, scan=10**6, grid=10**6)",
    "lyapunov": (
        "AIR.lyapunov(np.linspace(1.6, 1.7, 32), n_max=3 * 10**7, full=True, progress=False)"
    ),
    "lyapunov_one_orbit": "AIR.lyapunov(1.714, n_max=10**12, full=True, progress=False)",
    "basins": (
        # Chaotic speeds, and only an exact fixed point ends an orbit: each runs all of n_max.
        "AIR.basins(np.linspace(1.705, 1.712, 32), 0.5, n_max=3 * 10**7, k_max=1, tol=1e-300,"
        " progress=False)"
    ),
    "orbit_diagram": (
        "AIR.orbit_diagram(np.linspace(1.6, 1.7, 4), transient=10**12, keep=10, progress=False)"
    ),
    "bifurcation_diagram": (
        "FIG3.bifurcation_diagram((3.0, 14.0), seeds=10**4, step=1e-6, progress=False)"
    ),
    "sheet": (
        "slipfast.sheet(LinearSpring, 1.0, (1.0, 100.0), np.linspace(0.1, 0.5, 64),"
        " stance='gravity-free', seeds=10**4, step=1e-6, progress=False)"
    ),
    # The stable gait of Figure 3's hopper at v = 5 runs a million strides (~20 s).
    "simulate": "FIG3.simulate(5.0, 0.15522445, strides=10**6, points=2)",
    "pitching_fixed_points": "FIG5A.fixed_points(7.93, scan=(4096, 4096), progress=False)",
    "pitching_branch": (
        "FIG5A.branch([0.147, -0.0103, -0.0871], 7.93, (6.0, 12.0), step=1e-7, max_points=10**7)"
    ),
    "callable_law_batch": (
        "Hopper(CustomSpring.from_callables(lambda e: 50.0*(1.5-e)**2, lambda e: -100.0*(1.5-e)),"
        " eta0=1.5, beta=1.25).return_map(np.full(10**6, 5.0), 0.3, progress=False)"
    ),
    "callable_law_scalar_loop": (
        "h = Hopper(CustomSpring.from_callables(lambda e: 50.0*(1.5-e)**2,"
        " lambda e: -100.0*(1.5-e)), eta0=1.5, beta=1.25)\n"
        "while True: h.return_map(5.0, 0.3, stance='gravity')"
    ),
    "callable_law_lyapunov": (
        "Hopper(CustomSpring.from_callables(lambda e: 50.0*(1.5-e)**2, lambda e: -100.0*(1.5-e)),"
        " eta0=1.5, beta=1.25).lyapunov(np.linspace(4.5, 5.5, 16), n_max=10**9, full=True,"
        " progress=False)"
    ),
}


@pytest.mark.parametrize("name", sorted(CASES))
def test_ctrl_c_stops_the_call_promptly(name):
    r = run_case(CASES[name])
    assert r["outcome"] == "interrupted", r
    assert r["latency"] is not None and r["latency"] <= LATENCY, r
    assert r["healthy"], r


def test_ctrl_c_during_progress_bars_too():
    # A progress callback on the watching thread must not hide the interrupt.
    r = run_case("AIR.lyapunov(np.linspace(1.6, 1.7, 8), n_max=10**9, full=True, progress=True)")
    assert r["outcome"] == "interrupted", r
    assert r["latency"] <= LATENCY, r


def test_ctrl_c_stops_the_command_with_one_line_and_code_130():
    command = ["lyapunov", "--v-range", "4", "6", "4", "--n-max", "1000000000", "--tol", "1e-300"]
    proc = subprocess.Popen(
        [sys.executable, "-c", "from slipfast.cli import main_exit; main_exit()", *command],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    time.sleep(2.0)
    os.kill(proc.pid, signal.SIGINT)
    sent = time.perf_counter()
    _, err = proc.communicate(timeout=60)
    assert time.perf_counter() - sent <= 2 * LATENCY
    assert proc.returncode == 130, err
    assert err.strip() == "slipfast: interrupted"
