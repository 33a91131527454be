"""Thread pools: ``n_threads`` is bounded, and a loop over thread counts leaves few threads behind.

In child processes with timeouts: an unbounded ``n_threads`` once built a pool of that many
threads (``10**5`` did not return in two minutes), and every distinct count kept its pool
forever (counts 1 to 200 left 20,102 threads).
"""

from __future__ import annotations

import json
import subprocess
import sys
import textwrap

import numpy as np
import pytest

import slipfast

FIG3 = slipfast.Hopper(slipfast.LinearSpring(100.0), eta0=1.5, beta=1.25)


def child(code: str, timeout: float = 120.0) -> dict[str, object]:
    proc = subprocess.run(
        [sys.executable, "-c", textwrap.dedent(code)],
        capture_output=True,
        text=True,
        timeout=timeout,
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    return json.loads(proc.stdout.strip().splitlines()[-1])


@pytest.mark.parametrize("n", [1025, 40_000, 10**5, 2**63 - 1])
def test_too_many_threads_are_refused_at_once(n):
    r = child(
        f"""
        import json, time, numpy as np, slipfast
        h = slipfast.Hopper(slipfast.LinearSpring(100.0), eta0=1.5, beta=1.25)
        t = time.perf_counter()
        try:
            h.return_map(np.full(1000, 5.0), 0.3, n_threads={n})
            out = "returned"
        except slipfast.InvalidParameterError as e:
            out = str(e)
        print(json.dumps({{"out": out, "seconds": time.perf_counter() - t}}))
        """,
        timeout=60,
    )
    assert "n_threads" in r["out"] and "1024" in r["out"], r
    assert r["seconds"] < 1.0, r


def test_a_loop_over_thread_counts_leaves_a_bounded_number_of_threads():
    r = child(
        """
        import json, time, numpy as np, slipfast

        def threads():
            with open("/proc/self/status") as f:
                return next(int(l.split()[1]) for l in f if l.startswith("Threads:"))

        h = slipfast.Hopper(slipfast.LinearSpring(100.0), eta0=1.5, beta=1.25)
        v = np.full(4096, 5.0)
        h.return_map(v, 0.3)
        base = threads()
        ref = h.return_map(v, 0.3).delta
        same = True
        for n in range(1, 201):
            same &= bool(np.array_equal(h.return_map(v, 0.3, n_threads=n).delta, ref))
        # Dropped pools end their threads asynchronously: wait (up to 10 s) for the bound the
        # test holds them to, not for a looser one.
        for _ in range(200):
            if threads() <= base + 256 + 8:
                break
            time.sleep(0.05)
        print(json.dumps({"base": base, "after": threads(), "same": same}))
        """
    )
    assert r["same"], r
    # The pools kept hold at most 256 threads in all.
    assert r["after"] <= r["base"] + 256 + 8, r


def test_the_largest_pool_works_and_gives_the_same_results():
    v = [4.5, 5.0, 5.5] * 200
    ref = FIG3.return_map(v, 0.3).delta
    for n in (1024, 1):
        assert np.array_equal(FIG3.return_map(v, 0.3, n_threads=n).delta, ref, equal_nan=True)
