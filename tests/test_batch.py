"""Batch calls: threads, progress, the GIL and Ctrl-C."""

from __future__ import annotations

import _thread
import threading
import time

import numpy as np
import pytest

import slipfast


@pytest.fixture(scope="module")
def hopper():
    return slipfast.Hopper(slipfast.LinearSpring(100.0), eta0=1.5, beta=1.25)


def grid(n):
    rng = np.random.default_rng(3)
    return rng.uniform(2.0, 9.0, n), rng.uniform(-0.32, 1.25, n)


def test_results_do_not_depend_on_the_thread_count(hopper):
    v, d = grid(50_000)
    one = hopper.return_map(v, d, derivative=True, n_threads=1)
    two = hopper.return_map(v, d, derivative=True, n_threads=2)
    default = hopper.return_map(v, d, derivative=True)
    for name in ["v", "delta", "status", "sweep", "ddelta", "dsweep"]:
        np.testing.assert_array_equal(getattr(one, name), getattr(two, name))
        np.testing.assert_array_equal(getattr(one, name), getattr(default, name))


def test_progress_bar_reports_every_point(hopper, capsys):
    v, d = grid(20_000)
    hopper.return_map(v, d, progress=True)
    err = capsys.readouterr().err
    assert "20.0k" in err or "20000" in err
    hopper.return_map(v, d, progress=False)
    assert capsys.readouterr().err == ""


def test_the_gil_is_released_during_long_calls(hopper):
    v, d = grid(1_500_000)
    ticks = 0
    done = threading.Event()

    def work():
        hopper.return_map(v, d, n_threads=1)
        done.set()

    worker = threading.Thread(target=work)
    worker.start()
    while not done.is_set():
        ticks += 1
        time.sleep(0.001)
    worker.join()
    # The main thread kept running Python while the map was computed.
    assert ticks > 20


def test_ctrl_c_interrupts_a_long_call_promptly(hopper):
    v, d = grid(200_000)
    t0 = time.perf_counter()
    hopper.return_map(v, d, n_threads=1)
    per_point = (time.perf_counter() - t0) / v.size
    n = int(10.0 / per_point)  # about ten seconds of work on one thread
    big_v, big_d = np.resize(v, n), np.resize(d, n)
    sent = []

    def interrupt():
        sent.append(time.perf_counter())
        _thread.interrupt_main()

    timer = threading.Timer(0.3, interrupt)
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        hopper.return_map(big_v, big_d, n_threads=1)
    latency = time.perf_counter() - sent[0]
    timer.cancel()
    # Chunks are about a millisecond of work; allow for a loaded machine.
    assert latency < 0.5
