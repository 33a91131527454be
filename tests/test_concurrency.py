"""Many Python threads at once: each thread's results and errors are its own.

Eight threads share the process: some run laws of Python functions (two of them raise inside a
band of leg lengths, each with its own exception), the others built-in and formula laws, with
scalar calls and batches, gravity-free and exact. Every result must equal the one computed
alone beforehand, bit for bit; a thread whose law raises must get its own error on every call
whose stance reaches the band and on no other; the others must never see an error. It runs in
a subprocess with a timeout, so that a deadlock fails the test instead of hanging it.
"""

from __future__ import annotations

import subprocess
import sys
import textwrap

SCRIPT = textwrap.dedent(
    """
    import threading, sys
    import numpy as np
    import slipfast
    from slipfast import CustomSpring, Hopper, LinearSpring, AirSpring

    K = 100.0

    class BandError(Exception):
        pass

    # Armed once the hoppers are built: building one samples the law across (0, η0].
    armed = []

    def law(raises, tag):
        def V(e):
            if raises and armed and 1.2 < e < 1.4:
                raise BandError(tag)
            return 0.5 * K * (1.5 - e) ** 2
        def dV(e):
            if raises and armed and 1.2 < e < 1.4:
                raise BandError(tag)
            return -K * (1.5 - e)
        return CustomSpring.from_callables(V, dV, lambda e: K)

    def hopper(kind, tag):
        laws = {
            "py-raises": lambda: law(True, tag),
            "py": lambda: law(False, tag),
            "linear": lambda: LinearSpring(K),
            "air": lambda: AirSpring(2.0),
            "formula": lambda: CustomSpring("k/2*(eta0-eta)^2", k=K),
        }
        return Hopper(laws[kind](), eta0=1.5, beta=1.25)

    ref = hopper("linear", "ref")
    # Touchdown angles whose stance stays above η = 1.4 (no error) and ones that reach below
    # 1.3 (through the band), by the gravity-free turning point.
    deltas = np.linspace(-0.3, 1.2, 61)
    zb = ref.turning_point(5.0, deltas)
    shallow = deltas[zb > 1.42][:6]
    deep = deltas[(zb < 1.28) & (zb > 1.05)][:6]
    assert len(shallow) >= 3 and len(deep) >= 3, (zb, deltas)

    def calls(h):
        # (name, thunk, reaches the band)
        out = []
        for d in shallow[:3]:
            out.append(("scalar", lambda d=d: h.return_map(5.0, float(d)).delta, False))
            out.append(("exact", lambda d=d: h.return_map(5.0, float(d), stance="gravity",
                                                             derivative=True).jacobian, False))
        out.append(("batch", lambda: h.return_map(5.0, shallow).delta, False))
        out.append(("exact-batch", lambda: h.return_map(5.0, shallow, stance="gravity").delta,
                    False))
        for d in deep[:3]:
            out.append(("scalar-deep", lambda d=d: h.return_map(5.0, float(d)).delta, True))
            out.append(("exact-deep", lambda d=d: h.return_map(5.0, float(d),
                                                                  stance="gravity").delta, True))
        out.append(("batch-deep", lambda: h.return_map(5.0, deep).delta, True))
        out.append(("sweep-deep", lambda: h.sweep_angle(5.0, deep), True))
        return out

    def same(a, b):
        return np.array_equal(np.asarray(a), np.asarray(b), equal_nan=True)

    kinds = ["py-raises", "py-raises", "py", "py", "linear", "air", "formula", "linear"]
    hoppers = [hopper(k, f"thread-{i}") for i, k in enumerate(kinds)]
    armed.append(True)
    # Alone first: the expected results, and which calls raise.
    expected = []
    for h, kind in zip(hoppers, kinds):
        exp = []
        for name, f, deepcall in calls(h):
            try:
                exp.append(("ok", f()))
            except ValueError as e:
                exp.append(("error", str(e.__cause__)))
        expected.append(exp)
    for kind, exp, (h) in zip(kinds, expected, hoppers):
        for (name, _, deepcall), (what, _) in zip(calls(h), exp):
            raises = kind == "py-raises" and deepcall
            assert (what == "error") == raises, (kind, name, what)

    failures = []
    ROUNDS = 6
    barrier = threading.Barrier(len(kinds))

    def worker(i):
        h, kind = hoppers[i], kinds[i]
        barrier.wait()
        for r in range(ROUNDS):
            for (name, f, deepcall), (what, value) in zip(calls(h), expected[i]):
                try:
                    got = ("ok", f())
                except ValueError as e:
                    cause = e.__cause__
                    if not isinstance(cause, BandError) or str(cause) != f"thread-{i}":
                        failures.append((i, kind, name, "foreign error", repr(e), repr(cause)))
                        continue
                    got = ("error", str(cause))
                except BaseException as e:
                    failures.append((i, kind, name, "unexpected", repr(e)))
                    continue
                if got[0] != what:
                    failures.append((i, kind, name, "expected " + what, got[0]))
                elif what == "ok" and not same(got[1], value):
                    failures.append((i, kind, name, "different result"))

    threads = [threading.Thread(target=worker, args=(i,)) for i in range(len(kinds))]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for f in failures[:20]:
        print(f)
    print("FAILURES", len(failures))
    sys.exit(1 if failures else 0)
    """
)


def test_threads_keep_their_own_results_and_errors():
    proc = subprocess.run(
        [sys.executable, "-c", SCRIPT], capture_output=True, text=True, timeout=600
    )
    assert proc.returncode == 0, proc.stdout[-4000:] + proc.stderr[-4000:]
    assert "FAILURES 0" in proc.stdout


RAISE_IN_CALLABLE = textwrap.dedent(
    """
    from slipfast import CustomSpring, Hopper

    def dV(e):
        if e < 1.45:
            raise EXC
        return -100.0 * (1.5 - e)

    try:
        law = CustomSpring.from_callables(lambda e: 50.0 * (1.5 - e) ** 2, dV, lambda e: 100.0)
        Hopper(law, eta0=1.5, beta=1.25).return_map(5.0, 0.3)
        print("returned")
    except ValueError as e:
        print("ValueError", type(e.__cause__).__name__)
    except BaseException as e:
        print("raised", type(e).__name__)
    """
)


def _raise_inside_callable(exc: str) -> str:
    code = RAISE_IN_CALLABLE.replace("EXC", exc)
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    return proc.stdout.strip() + proc.stderr[-2000:]


def test_keyboard_interrupt_and_system_exit_in_a_spring_function_are_not_value_errors():
    # Raised as themselves, so that code catching ValueError does not swallow them.
    assert _raise_inside_callable("KeyboardInterrupt()") == "raised KeyboardInterrupt"
    assert _raise_inside_callable("SystemExit(3)") == "raised SystemExit"
    # An ordinary error is a ValueError naming the function, chained to the original.
    assert _raise_inside_callable("ZeroDivisionError()") == "ValueError ZeroDivisionError"


NESTED = textwrap.dedent(
    """
    import numpy as np
    from slipfast import CustomSpring, Hopper, LinearSpring

    inner = Hopper(LinearSpring(100.0), eta0=1.5, beta=1.0)
    probe = np.full(70, 8.0)
    calls = []

    def dV(e):
        # A spring function that itself runs a batch on the pool (and a watched one).
        calls.append(inner.return_map(probe, 0.3, stance="gravity").delta[0])
        return -100.0 * (1.5 - e)

    law = CustomSpring.from_callables(lambda e: 50.0 * (1.5 - e) ** 2, dV, lambda e: 100.0)
    outer = Hopper(law, eta0=1.5, beta=1.0)
    # Four points run on the calling thread, 65 on another one (watched): both nest.
    for n in (4, 65):
        r = outer.return_map(np.full(n, 8.0), 0.3, stance="gravity")
    ref = inner.return_map(8.0, 0.3, stance="gravity")
    assert abs(r.delta[0] - ref.delta) < 1e-9, (r.delta[0], ref.delta)
    assert len(set(calls)) == 1
    print("ok", len(calls))
    """
)


def test_a_spring_function_may_call_slipfast_without_a_deadlock():
    proc = subprocess.run(
        [sys.executable, "-c", NESTED], capture_output=True, text=True, timeout=300
    )
    assert proc.returncode == 0 and proc.stdout.startswith("ok"), proc.stderr[-3000:]
