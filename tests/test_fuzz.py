"""Hostile input everywhere (issue 14): a fuzz test of every public entry point and the CLI.

The promise under test: whatever the arguments, a call returns a result that keeps its
documented promises, or raises ``InvalidParameterError``, ``TypeError`` or ``IntegrationError``;
never a panic, an abort, a signal, a hang, a stray exception (``OverflowError``,
``ZeroDivisionError``, ``IndexError``, ``MemoryError``, a plain ``ValueError``, ...) or a NaN
behind an OK status. The CLI exits 0, 1 (a file could not be read or written), 2 (a usage
error: a one-line message on stderr, no traceback) or 3 (``reproduce`` disagrees).

How it works
------------
Crashes and hangs cannot be caught in-process, so nothing hostile runs in the test process.

- **Recipes.** Hypothesis (the "ci" profile of ``conftest.py``: derandomised, so CI always runs
  the same examples) draws *recipes*: short lists of steps ``name = callee(args, kwargs)``
  written as Python source, for instance a hopper and a call of one of its methods. Of ten
  calls, six have exactly one hostile argument among valid ones (so that each reaches the
  check it tests), two none (valid but extreme values and grazing touchdowns: numerics), two
  several. Hostile values: extreme floats (±0, 5e-324, 1e308, ±inf, NaN), huge integers
  (2**63, 2**64, 10**400), bools, complex numbers, strings (NUL, lone surrogates), None,
  (nested, ragged) lists, numpy arrays of odd dtypes, shapes and layouts (object, complex,
  bool, datetime, strings, 0-d, empty, 33-d, non-contiguous, read-only, zero-stride
  broadcasts of 10**12 points), every keyword of every method, unknown keywords, wrong
  stance/method/protocol strings, deep, long and malformed formulas, Python spring functions
  that raise, return NaN or strings, are slow or call slipfast, hostile hopper files (TOML and
  JSON: deep nesting, huge integers, wrong types, binary garbage, empty, a directory) and CLI
  options. The work of each call is capped (small grids, few strides and iterations, a low
  ``max_steps``), except for the fixed list :data:`HUGE` of sizes that must be *refused*.
  Generation only collects recipes (no feedback from the runs), so it is quick.
- **Workers.** The recipes run in two persistent child interpreters (``fuzz_support.py``), one
  per core. A worker evaluates the steps, judges any exception and checks every result (status
  codes in ``slipfast.Status``, OK points finite, undefined points NaN, shapes, the results'
  own methods such as ``to_dataset``; for the "agreement" family, a batch on one thread, on
  two and point by point must agree to the bit), and answers one JSON line per recipe. A
  worker that dies (a signal, an abort, a non-zero exit) or does not answer within
  :data:`TIMEOUT` seconds (a hang) is reported with the step it was running, and replaced. Its
  address space is limited, so that a runaway allocation fails instead of exhausting the
  machine. The CLI runs in-process in the workers (``slipfast.cli.main``, its stdout and stderr
  captured); a few command lines also run as ``slipfast`` and ``python -m slipfast`` processes.
- **Verdict.** Violations are grouped by entry point, kind and (number-free) message; the first
  of each group is minimised greedily (keywords and CLI words dropped, arguments replaced by
  valid ones, the hopper by Figure 3's) while it fails the same way, and printed as a
  reproducer line. Each family of entry points is one test, which fails listing every distinct
  violation.

Judging
-------
- ``InvalidParameterError`` (a ``ValueError``) and ``IntegrationError`` are always allowed.
- ``TypeError`` is allowed for a call with a hostile argument (any wrong type may be refused
  with one), and a violation for a call whose arguments are all valid.
- A plain ``ValueError`` is allowed only as ``CustomSpring.from_callables`` documents it: "the
  spring's V failed at eta = ..." with the function's error as ``__cause__``. Anything else,
  numpy's broadcast error included ("... do not broadcast together", raised today as a plain
  ``ValueError`` and documented nowhere), is a violation: it should be an
  ``InvalidParameterError``. So is a ``UnicodeEncodeError`` (a ``ValueError``) for a string
  that is not valid UTF-8.
- ``MemoryError`` is a violation: the sizes drawn are either small or impossible (10**12
  points, 2**40 grid points), and an impossible size must be refused before allocating.
- A value without a status (a sweep angle, an energy, a speed scale, a group) must be finite.
- Arguments that go straight to matplotlib (colors, line keywords) are not fuzzed: their errors
  are matplotlib's.

Budget
------
About half a minute on two cores once nothing is violated (minimising violations adds to it),
deterministic under the "ci" profile. The profiles "dev" and "thorough" of ``conftest.py`` scale
every count up (by their ``max_examples`` over the "ci" profile's 60) and draw new examples on
each run, for a longer search.
"""

from __future__ import annotations

import itertools
import json
import math
import os
import queue
import re
import select
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path
from typing import Any

import pytest
from hypothesis import HealthCheck, Phase, given, settings
from hypothesis import strategies as st

import fuzz_support


def pick(values: str) -> st.SearchStrategy[str]:
    """One of the ``|``-separated values."""
    return st.sampled_from(values.split("|"))


SUPPORT = Path(__file__).with_name("fuzz_support.py")
TIMEOUT = 12.0  # seconds for one recipe: a worker that takes longer has hung
WORKERS = max(1, min(2, os.cpu_count() or 1))
MEMORY_LIMIT = 8 << 30  # bytes of address space per worker
SCALE = max(1, settings().max_examples // 60)
MINIMISE_TIMEOUT = 1.0  # seconds for one simplified recipe
MINIMISE_SECONDS = 3.0  # seconds spent minimising one violation
MINIMISE_BUDGET = 12.0  # seconds spent minimising a family's violations
MAX_HANGS = 3  # hangs after which a family's remaining recipes are skipped


# =============================================================================== the workers


class Worker:
    """A persistent child interpreter running ``fuzz_support.serve``."""

    def __init__(self) -> None:
        self.proc: subprocess.Popen[bytes] | None = None
        self.buffer = b""
        self.starts = 0

    def start(self) -> None:
        self.stderr = tempfile.TemporaryFile()
        env = {
            **os.environ,
            "OPENBLAS_NUM_THREADS": "1",
            "MPLBACKEND": "Agg",
            "PYTHONFAULTHANDLER": "1",
            "FUZZ_MEMORY_LIMIT": str(MEMORY_LIMIT),
        }
        self.proc = subprocess.Popen(
            [sys.executable, str(SUPPORT)],
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            stderr=self.stderr,
            env=env,
            cwd=tempfile.gettempdir(),
        )
        self.buffer = b""
        self.starts += 1
        ready = self._line(120.0)
        if ready is None or "ready" not in ready:
            raise RuntimeError(f"the fuzz worker did not start: {self._stderr_tail()}")

    def _line(self, timeout: float) -> dict[str, Any] | None:
        """The next JSON line from the worker, or None on EOF or timeout (``self.eof`` says)."""
        assert self.proc is not None and self.proc.stdout is not None
        fd = self.proc.stdout.fileno()
        deadline = time.monotonic() + timeout
        self.eof = False
        while b"\n" not in self.buffer:
            left = deadline - time.monotonic()
            if left <= 0:
                return None
            ready, _, _ = select.select([fd], [], [], left)
            if not ready:
                return None
            chunk = os.read(fd, 1 << 16)
            if not chunk:
                self.eof = True
                return None
            self.buffer += chunk
        line, self.buffer = self.buffer.split(b"\n", 1)
        return json.loads(line)

    def _stderr_tail(self) -> str:
        self.stderr.seek(0)
        text = self.stderr.read().decode(errors="replace")
        lines = [x.strip() for x in text.splitlines() if x.strip()]
        key = [x for x in lines if re.search(r"panicked|Fatal Python|memory allocation|abort", x)]
        return " | ".join([*key[:3], *lines[-2:]])[-600:]

    def stop(self) -> None:
        if self.proc is not None:
            if self.proc.poll() is None:
                self.proc.kill()
            self.proc.wait()
            self.proc = None
            self.stderr.close()

    def run(self, steps: list[dict[str, Any]], timeout: float = TIMEOUT) -> dict[str, Any]:
        """Run one recipe; a crash or a hang is an answer too (and the worker is replaced)."""
        if self.proc is None:
            self.start()
        assert self.proc is not None and self.proc.stdin is not None
        request = json.dumps({"id": 0, "steps": steps}) + "\n"
        started = time.monotonic()
        try:
            self.proc.stdin.write(request.encode())
            self.proc.stdin.flush()
        except BrokenPipeError:
            pass
        step = 0
        while True:
            left = timeout - (time.monotonic() - started)
            answer = self._line(max(left, 0.0))
            if answer is not None and "at" in answer:
                step = answer["at"]
                continue
            if answer is not None:
                answer["seconds"] = time.monotonic() - started
                return answer
            if self.eof or self.proc.poll() is not None:
                code = self.proc.wait()
                tail = self._stderr_tail()
                self.stop()
                how = f"signal {-code}" if code < 0 else f"exit code {code}"
                return {
                    "violation": f"the interpreter died ({how})",
                    "kind": "crash",
                    "step": step,
                    "message": tail,
                }
            self.stop()
            return {
                "violation": f"no answer within {timeout:.0f} s (a hang)",
                "kind": "hang",
                "step": step,
                "message": "",
            }


class Pool:
    """Workers that run recipes in parallel, in order of submission."""

    def __init__(self, n: int) -> None:
        self.workers = [Worker() for _ in range(n)]

    def run(self, recipes: list[list[dict[str, Any]]]) -> list[dict[str, Any]]:
        answers: list[dict[str, Any]] = [{} for _ in recipes]
        todo: queue.Queue[int] = queue.Queue()
        for i in range(len(recipes)):
            todo.put(i)

        hangs = [0]

        def serve(worker: Worker) -> None:
            while True:
                try:
                    i = todo.get_nowait()
                except queue.Empty:
                    return
                if hangs[0] >= MAX_HANGS:  # each costs a timeout: the rest would too
                    answers[i] = {"skipped": True}
                    continue
                answers[i] = worker.run(recipes[i])
                hangs[0] += answers[i].get("kind") == "hang"

        threads = [threading.Thread(target=serve, args=(w,)) for w in self.workers]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        return answers

    def close(self) -> None:
        for w in self.workers:
            w.stop()


@pytest.fixture(scope="module")
def pool():
    p = Pool(WORKERS)
    yield p
    p.close()


# =============================================================================== verdicts


def signature(steps: list[dict[str, Any]], answer: dict[str, Any]) -> str:
    """What makes two violations the same: entry point, kind, error and message without numbers."""
    step = steps[min(answer.get("step", 0), len(steps) - 1)]
    message = answer.get("message") or ""
    if answer.get("kind") in ("crash", "cli"):  # what was seen varies with the input
        message = ""
    text = f"{answer['violation']} {answer.get('error') or ''} {message}"
    text = re.sub(r"0x[0-9a-fA-F]+", "0x_", text)
    text = re.sub(r"'[^']{12,}'", "'…'", text)
    text = re.sub(r"\d+(\.\d+)?(e[-+]?\d+)?", "#", text)
    return f"{step.get('entry', '?')}: {' '.join(text.split())[:160]}"


def reproducer(steps: list[dict[str, Any]], answer: dict[str, Any]) -> str:
    upto = steps[: answer.get("step", len(steps) - 1) + 1]
    return "; ".join(fuzz_support.source(s) for s in upto)


def simplifications(steps: list[dict[str, Any]], upto: int) -> list[list[dict[str, Any]]]:
    """Smaller variants of a recipe: a keyword dropped, an argument made valid, a step cut."""
    out = [[*steps[:i], *steps[i + 1 :]] for i in range(upto)]  # a step cut
    for i, step in enumerate(steps[: upto + 1]):
        argv = step.get("argv", [])
        starts = [j for j in range(1, len(argv)) if argv[j].startswith("-")] + [len(argv)]
        for a, b in itertools.pairwise(starts):  # an option cut, with its values
            out.append([*steps[:i], dict(step, argv=argv[:a] + argv[b:]), *steps[i + 1 :]])
        for k in list(step.get("kwargs", {})):
            if k in step.get("keep", ()):
                continue
            s = dict(step, kwargs={x: v for x, v in step["kwargs"].items() if x != k})
            out.append([*steps[:i], s, *steps[i + 1 :]])
        for j, (arg, benign) in enumerate(
            zip(step.get("args", []), step.get("benign", []), strict=False)
        ):
            if benign is not None and arg != benign:
                args = list(step["args"])
                args[j] = benign
                out.append([*steps[:i], dict(step, args=args), *steps[i + 1 :]])
        if step.get("simple") and step["simple"] != step:
            out.append([*steps[:i], step["simple"], *steps[i + 1 :]])
    return out


def minimise(pool: Pool, steps: list[dict[str, Any]], answer: dict[str, Any]) -> tuple:
    """Greedily simplify a violating recipe while it fails the same way."""
    if answer.get("kind") == "hang":
        return steps, answer  # each try would cost a timeout
    want = signature(steps, answer)
    worker = pool.workers[0]
    budget = 40 if answer.get("kind") != "crash" else 12
    deadline = time.monotonic() + MINIMISE_SECONDS
    changed = True
    while changed and budget > 0:
        changed = False
        for candidate in simplifications(steps, answer.get("step", 0)):
            if budget <= 0 or time.monotonic() > deadline:
                break
            budget -= 1
            # A simpler call may be a long one (a valid batch of 10**6 points): not a match.
            got = worker.run(candidate, timeout=MINIMISE_TIMEOUT)
            if "violation" in got and signature(candidate, got) == want:
                steps, answer, changed = candidate, got, True
                break
    return steps, answer


def verdict(pool: Pool, family: str, recipes: list[list[dict[str, Any]]]) -> None:
    """Run the recipes; fail listing every distinct violation with a minimal reproducer."""
    started = time.monotonic()
    answers = pool.run(recipes)
    first: dict[str, tuple[list[dict[str, Any]], dict[str, Any], int]] = {}
    harness = []
    slow = []
    for steps, answer in zip(recipes, answers, strict=True):
        if "harness" in answer:
            harness.append(f"{reproducer(steps, {})}\n    {answer['harness']}")
        elif "violation" in answer:
            sig = signature(steps, answer)
            kept = first.get(sig)
            first[sig] = (kept[0], kept[1], kept[2] + 1) if kept else (steps, answer, 1)
        elif answer.get("seconds", 0) > 4.0 or "slow" in answer:
            slow.append(f"{answer.get('seconds', 0):.1f} s: {reproducer(steps, {})}"[:300])
    ran = time.monotonic() - started
    skipped = sum("skipped" in a for a in answers)
    lines = [f"- {skipped} recipes skipped after {MAX_HANGS} hangs"] if skipped else []
    budget = time.monotonic() + MINIMISE_BUDGET
    for sig, (steps, answer, count) in sorted(first.items()):
        if time.monotonic() < budget:
            steps, answer = minimise(pool, steps, answer)
        detail = answer.get("message") or ""
        error = answer.get("error") or ""
        lines.append(
            f"- {sig}  [{count}x]\n    {reproducer(steps, answer)}\n"
            f"    -> {error} {detail} {answer.get('where', '')}".rstrip()
        )
    print(f"{family}: {len(recipes)} recipes in {ran:.1f} s, {len(first)} distinct violations")
    for s in slow:
        print(f"  slow: {s}")
    assert not harness, "the fuzz harness failed:\n" + "\n".join(harness)
    assert not first and not skipped, (
        f"{len(first)} distinct violations of the hostile-input promise in {family} "
        f"(reproducers assume `{fuzz_support.PREAMBLE}`):\n" + "\n".join(lines)
    )


def draw(strategy: st.SearchStrategy[Any], n: int) -> list[Any]:
    """``n`` examples of ``strategy`` (derandomised under the "ci" profile), duplicates dropped."""
    out: list[Any] = []

    @settings(
        max_examples=n * SCALE,
        deadline=None,
        database=None,
        phases=[Phase.explicit, Phase.generate],
        suppress_health_check=list(HealthCheck),
    )
    @given(strategy)
    def collect(recipe: Any) -> None:
        out.append(recipe)

    collect()
    seen = set()
    unique = []
    for r in out:
        key = json.dumps(r, sort_keys=True)
        if key not in seen:
            seen.add(key)
            unique.append(r)
    return unique


# =============================================================================== values


def fsrc(x: float) -> str:
    if math.isnan(x):
        return "math.nan"
    if math.isinf(x):
        return "math.inf" if x > 0 else "-math.inf"
    return repr(x)


# fmt: off
EXTREME_FLOATS = [
    "0.0", "-0.0", "5e-324", "-5e-324", "1e-308", "2.2250738585072014e-308", "1e-300", "1e-150",
    "1e-16", "1e16", "1e150", "1e300", "1e308", "1.7976931348623157e308", "-1e308", "math.inf",
    "-math.inf", "math.nan", "-math.nan", "-1.0", "np.float64('nan')", "np.float32(3e38)",
    "np.float16(65504)", "np.longdouble('1e4000')", "np.float32('nan')",
]
HUGE_INTS = [
    "2**31", "2**32", "2**53 + 1", "2**63 - 1", "2**63", "2**64", "2**64 + 1", "-2**63", "-2**64",
    "10**400", "-10**400", "np.uint64(2**64 - 1)", "np.int64(-2**63)",
]
# fmt: on
SMALL_BAD_INTS = ["0", "-1", "-2", "True", "False", "np.int8(-128)"]
# fmt: off
WRONG_TYPES = [
    "None", "'5'", "''", "'\\x00'", "'nan'", "'\\U0001d7d3'", "b'5'", "bytearray(b'5')", "1+2j",
    "np.complex128(1)", "[]", "[5.0]", "[[5.0], [5.0, 6.0]]", "(5.0,)", "{}", "{5.0}", "{'v': 5.0}",
    "object()", "float", "len", "lambda: 5.0", "range(3)", "np.array(5.0)", "np.array([5.0])",
    "np.ma.masked", "np.datetime64('2020-01-01')", "np.timedelta64(1, 's')", "np.str_('5')",
    "np.bool_(True)", "Ellipsis", "slice(1)", "memoryview(b'5')",
    "functools.reduce(lambda a, _: [a], range(5000), 5.0)", "np.void(b'12345678')",
    "decimal.Decimal('5')", "fractions.Fraction(1, 3)",
]
# fmt: on

any_float = st.floats(allow_nan=True, allow_infinity=True).map(fsrc)
hostile_scalar = st.one_of(
    st.sampled_from(EXTREME_FLOATS),
    st.sampled_from(EXTREME_FLOATS),
    any_float,
    st.sampled_from(HUGE_INTS + SMALL_BAD_INTS),
    st.sampled_from(WRONG_TYPES),
)

# fmt: off
DTYPES = [
    "'float64'", "'float32'", "'float16'", "'>f8'", "np.longdouble", "'int64'", "'uint8'", "'int8'",
    "bool", "complex", "object", "'U3'", "'S3'", "'datetime64[s]'", "'timedelta64[s]'",
    "[('a', 'f8')]", "'V8'",
]
# fmt: on
SHAPES = [(), (0,), (1,), (3,), (2, 3), (0, 3), (3, 0), (2, 1, 2), (1,) * 33]


def scalars(good: list[str]) -> list[str]:
    """The scalar expressions among ``good`` (to fill arrays with)."""
    out = [g for g in good if not re.search(r"linspace|array|^\[|^\(|^None$", g)]
    return out or ["1.0"]


@st.composite
def hostile_array(draw: Any, good: list[str]) -> str:
    """A numpy array of odd dtype, shape, layout or contents."""
    good = scalars(good)
    shape = draw(st.sampled_from(SHAPES))
    value = draw(st.one_of(st.sampled_from(good), st.sampled_from(EXTREME_FLOATS[:20])))
    kind = draw(st.integers(0, 7))
    if kind == 0:
        dtype = draw(st.sampled_from(DTYPES))
        return f"np.full({shape}, {value}).astype({dtype})"
    if kind == 1 and shape:
        wide = (*shape[:-1], 2 * shape[-1])
        return f"np.full({wide}, {value})[..., ::2]"
    if kind == 2:
        return f"np.full({shape[::-1]}, {value}).T"
    if kind == 3:
        return f"np.broadcast_to({value}, {shape})"
    if kind == 4:
        n = draw(st.integers(0, 6))
        vals = draw(
            st.lists(st.one_of(st.sampled_from(good), hostile_scalar), min_size=n, max_size=n)
        )
        return f"np.array([{', '.join(vals)}], dtype=object)"
    if kind == 5:
        vals = draw(
            st.lists(
                st.one_of(st.sampled_from(good), st.sampled_from(EXTREME_FLOATS), any_float),
                min_size=1,
                max_size=6,
            )
        )
        return f"np.array([{', '.join(vals)}])"
    if kind == 6:
        return draw(
            pick(
                "np.array([5.0, None], dtype=object)|np.array(['5.0'])|"
                "np.array([b'5'])|np.array(['2020-01-01'], dtype='datetime64[D]')|"
                "np.array([1+1j])|np.array([True, False])|"
                "np.zeros(2, dtype=[('a', 'f8')])|"
                "np.ma.masked_invalid([5.0, math.nan])|np.matrix([[5.0, 6.0]])|"
                "np.frombuffer(np.full(3, 5.0).tobytes())|np.empty((0,))|"
                "np.zeros((0, 0))|[[5.0, 6.0], [7.0]]|[5.0, '6']|[5.0, None]|"
                "[[5.0]] * 3|[np.nan] * 4|list(range(1, 5))|np.arange(1, 6)|"
                "np.arange(1, 6, dtype=np.uint64)"
            )
        )
    vals = ", ".join(draw(st.lists(st.sampled_from(good), min_size=1, max_size=5)))
    return f"[{vals}]"


class Arg:
    """An argument's valid values and its hostile ones, as two strategies of source text."""

    def __init__(self, good: st.SearchStrategy[str], bad: st.SearchStrategy[str]) -> None:
        self.good, self.bad = good, bad
        self.any = st.one_of(good, good, bad)


def fixed(src: str) -> Arg:
    return Arg(st.just(src), st.just(src))


def param(good: list[str], arrays: bool = True) -> Arg:
    """Good values (and arrays of them); hostile scalars, arrays or types."""
    goods = [st.sampled_from(good)] * 3
    bad = [hostile_scalar]
    if arrays:
        fill = scalars(good)
        goods.append(
            st.lists(st.sampled_from(fill), min_size=1, max_size=4).map(
                lambda xs: f"np.array([{', '.join(xs)}])"
            )
        )
        bad += [hostile_array(good), hostile_array(good)]
    return Arg(st.one_of(*goods), st.one_of(*bad))


def choice(good: list[str], bad: list[str]) -> Arg:
    return Arg(st.sampled_from(good), st.sampled_from(bad))


def count(good: list[str], bad: list[str] = (), huge: list[str] = ()) -> Arg:
    """An integer argument: small valid values; refused ones and impossible sizes."""
    refused = [
        *SMALL_BAD_INTS,
        "2**64",
        "10**400",
        "-2**63",
        "1.5",
        "None",
        "'3'",
        "[3]",
        "np.float64(3.0)",
        "3+0j",
        *bad,
    ]
    bad_s = st.sampled_from(refused)
    return Arg(st.sampled_from(good), st.one_of(bad_s, st.sampled_from(huge)) if huge else bad_s)


# fmt: off
V_GOOD = [
    "5.0", "3.0", "8.0", "1.6", "20.0", "0.5", "np.float64(5.0)", "5", "np.float32(4.0)", "1e-300",
    "5e-324", "1e300", "1.7976931348623157e308", "1e-8", "1e8",
]
DELTA_GOOD = [
    "0.3", "0.1", "0.6", "1.0", "-0.2", "0.0", "-0.0", "5e-324", "1e-9", "1.2", "1.2499999",
    "-0.32", "np.float64(0.3)", "0.7",
]
# fmt: on
ANGLE_GOOD = ["0.0", "0.01", "-0.01", "0.1", "1.0", "-3.0", "3.1"]
BOOL = choice(["True", "False"], ["None", "1", "0", "'yes'", "np.bool_(True)", "[True]", "2"])
THREADS = choice(
    ["None", "1", "2", "np.int64(2)"],
    ["0", "-1", "1025", "2**31", "2**64", "10**400", "True", "1.5", "'2'", "[2]", "np.uint8(0)"],
)
PROGRESS = choice(["None", "False"], ["True", "'yes'", "1", "0", "[]"])
STANCE = choice(
    ["None", "'gravity-free'", "'gravity'"],
    [
        "'Gravity'",
        "'gravity '",
        "''",
        "'gravity\\x00'",
        "1",
        "b'gravity'",
        "['gravity']",
        "'gravity-free\\u200b'",
        "'\\ud800'",
        "'exact'",
    ],
)
METHOD = choice(
    ["'dop853'", "'dopri5'"], ["'rk45'", "''", "None", "'DOP853'", "1", "'dop853\\x00'"]
)
TOL = param(["1e-8", "1e-6", "1e-10", "1e-12", "1e-3"], arrays=False)
STEPS = count(["2000", "500", "np.int64(1000)", "50"], ["-2**63", "1e3"])
UNKNOWN = ["bogus", "n_thread", "Stance", "derivatives", "tolerance", "rtol_", "kwargs"]

# Cheap integrator settings for every call that may integrate a stance.
CHEAP_STANCE = {"max_steps": "2000", "rtol": "1e-8", "atol": "1e-10"}

# ------------------------------------------------------------------------------ receivers

FIG3 = "Hopper(LinearSpring(100.0), eta0=1.5, beta=1.25)"
RECEIVERS = [
    FIG3,
    FIG3,
    "Hopper(AirSpring(0.01839), eta0=0.173, beta=0.961)",
    "Hopper(AirSpringLLS(0.02), eta0=0.2, beta=1.0, g=0.0)",
    "Hopper(CustomSpring('k/2*(eta0 - eta)^2 + a/4*(eta0 - eta)^4', k=50.0, a=400.0), "
    "eta0=1.5, beta=1.25)",
    "Hopper(CustomSpring.from_callables(lambda eta: 50.0 * (1.5 - eta) ** 2, "
    "lambda eta: -100.0 * (1.5 - eta)), eta0=1.5, beta=1.25)",
    "Hopper(LinearSpring(100.0), eta0=1.5, beta=1.0, d=0.15, inertia=2.25e-4)",
    "Hopper(LinearSpring(100.0), eta0=1.5, beta=1.0, d=0.015, inertia=2.25e-2, protocol='body')",
]
EXTREME_VALID = {
    "k": ["5e-324", "1e-300", "1e-8", "1.0", "1e8", "1e300", "1.7976931348623157e308"],
    "m": ["5e-324", "1e-300", "1e-8", "1.0", "1e8", "1e300", "1.7976931348623157e308"],
    "eta0": ["5e-324", "1e-300", "1e-8", "1.0", "1e8", "1e300", "1.7976931348623157e308"],
    "beta": ["5e-324", "1e-300", "1e-8", "0.5", "1.25", "1.5707963", "1.5707963267948963"],
    "g": ["0.0", "5e-324", "1e-300", "9.81", "1e8", "1e300"],
}


@st.composite
def extreme_hopper(draw: Any) -> str:
    """A valid hopper with extreme parameters (the point is numerics, not validation)."""
    law = draw(st.sampled_from(["LinearSpring", "AirSpring", "AirSpringLLS"]))
    k = draw(st.sampled_from(EXTREME_VALID["k"]))
    kw = ", ".join(
        f"{n}={draw(st.sampled_from(EXTREME_VALID[n]))}" for n in ("m", "eta0", "beta", "g")
    )
    return f"Hopper({law}({k}), {kw})"


def receiver(pitching_ok: bool = True) -> st.SearchStrategy[str]:
    pool = RECEIVERS if pitching_ok else [r for r in RECEIVERS if "d=" not in r]
    return st.one_of(st.sampled_from(pool), st.sampled_from(pool), extreme_hopper())


def hopper_step(src: str) -> dict[str, Any]:
    return {
        "entry": "Hopper",
        "bind": "h",
        "callee": src,
        "attribute": True,
        "check": "hopper",
        "simple": {
            "entry": "Hopper",
            "bind": "h",
            "callee": FIG3,
            "attribute": True,
            "check": "hopper",
        },
    }


@st.composite
def method(
    draw: Any,
    name: str,
    positional: list[tuple[str, Arg, str | None]],
    keywords: dict[str, Arg],
    check: str,
    cheap: dict[str, str] | None = None,
    owner: str = "h",
    entry: str | None = None,
    unknown: bool = True,
) -> dict[str, Any]:
    """A call ``owner.name(...)``: mostly one hostile argument among valid ones.

    Of ten calls six have exactly one hostile argument (positional or keyword), two none (valid
    and often extreme values: numerics), two several. Keywords not made hostile are passed now
    and then with a valid value, or their cheap setting.
    """
    items = [*(a for _, a, _ in positional), *keywords.values()]
    mode = draw(st.integers(0, 9))
    if mode < 6 and items:
        hostile = {draw(st.integers(0, len(items) - 1))}
    elif mode < 8:
        hostile = set()
    else:
        hostile = {i for i in range(len(items)) if draw(st.integers(0, 2)) == 0}
    args, benign = [], []
    for i, (_, arg, good) in enumerate(positional):
        args.append(draw(arg.bad if i in hostile else arg.good))
        benign.append(good)
    kwargs = dict(cheap or {})
    for i, (kw, arg) in enumerate(keywords.items(), start=len(positional)):
        if i in hostile:
            kwargs[kw] = draw(arg.bad)
        elif draw(st.integers(0, 4)) == 0:
            kwargs[kw] = draw(arg.good)
    return {
        "valid": not hostile,
        "entry": entry or f"Hopper.{name}",
        "bind": "r",
        "callee": f"{owner}.{name}",
        "args": args,
        "benign": benign,
        "kwargs": kwargs,
        "check": check,
        "keep": [k for k in (cheap or {}) if k not in keywords],
    }


# fmt: off
GRAZING = [
    "h.beta", "np.nextafter(h.beta, 0)", "h.touchdown_range[0]",
    "np.nextafter(h.touchdown_range[0], 1)", "h.beta - 1e-12", "h.touchdown_range[0] + 1e-12",
    "h.beta - 1e-6", "h.touchdown_range[0] + 1e-6", "h.beta * (1 - 2**-52)",
]
# fmt: on
STANCES = ["'gravity-free'", "'gravity'"]
V = param(V_GOOD)
DELTA = param(
    DELTA_GOOD
    + GRAZING
    + ["np.linspace(-0.3, 1.2, 9)", "np.linspace(h.touchdown_range[0], h.beta, 9)"]
)
ANGLE = param(ANGLE_GOOD)
INTEGRATOR = {"rtol": TOL, "atol": TOL, "max_steps": STEPS, "method": METHOD}
BATCH = {"n_threads": THREADS, "progress": PROGRESS}

# Broadcast shapes that must be refused before allocating: 10**12 and 2**40 points.
# fmt: off
HUGE_PAIRS = [
    ("np.broadcast_to(5.0, (10**6, 1))", "np.broadcast_to(0.3, (1, 10**6))"),
    ("np.broadcast_to(5.0, (2**40,))", "0.3"), ("5.0", "np.broadcast_to(0.3, (2**20, 2**20))"),
    ("np.zeros(3) + 5.0", "np.zeros(4) + 0.3"), ("np.empty((0,))", "np.zeros(3) + 0.3"),
    ("np.full((2, 1), 5.0)", "np.full((1, 3), 0.3)"),
]
# fmt: on


def map_call(name: str, check: str, extra: dict[str, st.SearchStrategy[str]]) -> Any:
    @st.composite
    def build(draw: Any) -> list[dict[str, Any]]:
        recv = draw(receiver())
        pitching = "d=" in recv
        pos: list[tuple[str, Any, str | None]] = [("v", V, "5.0"), ("delta", DELTA, "0.3")]
        if name in ("stance_map", "return_map") and (pitching or draw(st.integers(0, 5)) == 0):
            pos += [("theta", ANGLE, "0.0"), ("omega", ANGLE, "0.0")]
        cheap = dict(CHEAP_STANCE) if name in ("stance_map", "return_map") else {}
        call = draw(method(name, pos, extra, check, cheap))
        if draw(st.integers(0, 15)) == 0:
            v, d = draw(st.sampled_from(HUGE_PAIRS))
            call["args"][:2] = [v, d]
        return [hopper_step(recv), call]

    return build()


MAP_KW = {"stance": STANCE, "derivative": BOOL, **INTEGRATOR, **BATCH}


AGREE_RECEIVERS = [r for r in RECEIVERS if "from_callables" not in r]


@st.composite
def agreement(draw: Any, name: str) -> list[dict[str, Any]]:
    """A batch, the same batch on one thread, and each point alone: all must agree exactly."""
    recv = draw(st.one_of(st.sampled_from(AGREE_RECEIVERS), extreme_hopper()))
    pitching = "d=" in recv
    n = draw(st.integers(1, 5))
    v = [draw(st.sampled_from([*V_GOOD[:9], "1e-3", "1e3"])) for _ in range(n)]
    d = [draw(st.sampled_from(DELTA_GOOD + GRAZING + ["math.nan"])) for _ in range(n)]
    kw: dict[str, str] = {}
    if name in ("return_map", "stance_map"):
        kw["stance"] = "'gravity'" if pitching else draw(st.sampled_from(STANCES))
        kw["max_steps"] = "3000"
        if draw(st.booleans()):
            kw["method"] = "'dopri5'"
    if name != "turning_point":
        kw["derivative"] = draw(BOOL.good)
    extra = [draw(st.sampled_from(ANGLE_GOOD)) for _ in range(2 * n)] if pitching else []
    if pitching and name in ("sweep_angle", "turning_point"):
        recv, extra = FIG3, []
    opts = "".join(f", {k}={x}" for k, x in kw.items())
    cols = [f"np.array([{', '.join(v)}])", f"np.array([{', '.join(d)}])"]
    if extra:
        cols += [f"np.array([{', '.join(extra[:n])}])", f"np.array([{', '.join(extra[n:])}])"]
    batch = f"h.{name}({', '.join(cols)}{opts}"
    points = [
        f"h.{name}({v[i]}, {d[i]}{f', {extra[i]}, {extra[n + i]}' if extra else ''}{opts})"
        for i in range(n)
    ]
    src = f"({batch}, n_threads=1), {batch}, n_threads=2), [{', '.join(points)}])"
    step = follow(f"Hopper.{name}", src, "agree")
    # A NaN input gives NaN from sweep_angle and turning_point (the maps give it a status).
    step["nan_inputs"] = [i for i in range(n) if "nan" in v[i] or "nan" in d[i]]
    return [hopper_step(recv), step]


@st.composite
def energy_call(draw: Any) -> list[dict[str, Any]]:
    recv = draw(receiver())
    pos = [("v", param(V_GOOD, arrays=False), "5.0")]
    if "d=" in recv or draw(st.integers(0, 3)) == 0:
        pos += [
            ("theta", param(ANGLE_GOOD, arrays=False), "0.0"),
            ("omega", param(ANGLE_GOOD, arrays=False), "0.0"),
        ]
    return [hopper_step(recv), draw(method("energy", pos, {}, "finite"))]


# ------------------------------------------------------------------------------ searches

ENERGY = param(["100.0", "50.0", "20.0", "1e3"], arrays=False)
SCAN = choice(
    ["0", "(0, 0)"],
    [
        "4",
        "(4, 4)",
        "3",
        "4097",
        "(4, 4097)",
        "10**6",
        "2**64",
        "(4, 2**64)",
        "[4, 4]",
        "(4,)",
        "(4, 4, 4)",
        "'4'",
        "4.0",
        "True",
        "(True, 4)",
        "(np.int64(4), 4)",
        "-4",
        "(0, 4)",
        "(4, None)",
        "None",
    ],
)
GUESS = choice(
    ["None", "[[0.3, 0.0, 0.0]]", "[0.2, 0.01, -0.5]"],
    [
        "[[0.3, 0.0]]",
        "np.zeros((0, 3))",
        "[[math.nan, 0, 0]]",
        "'abc'",
        "[[0.3, 0.0, 0.0], [0.3]]",
        "np.zeros((2, 3, 1))",
        "[[1e308, 1e308, 1e308]]",
        "[[0.3, 0.0, 1e300]]",
        "np.array([[1 + 1j, 0, 0]])",
        "[[0.3, 0.0, 0.0]] * 3",
        "np.full((1, 3), 5e-324)",
        "[[None, 0, 0]]",
        "{}",
        "[[10**400, 0, 0]]",
        "np.array([['0.3', '0', '0']])",
    ],
)
GRID_BAD = ["15", "1", "4"]
GRID_HUGE = ["2**40", "2**62", "2**63"]


@st.composite
def search_call(draw: Any, which: str) -> list[dict[str, Any]]:
    recv = draw(receiver())
    pitching = "d=" in recv
    if pitching:  # each start of a pitching search integrates ~10 stances: keep them few
        grid_good = ["1", "2"]
        cheap = {**CHEAP_STANCE, "grid": "1", "progress": "False"}
    else:
        grid_good = ["16", "32", "None"]
        cheap = {**CHEAP_STANCE, "grid": "16"}
    grid = count(grid_good, GRID_BAD, GRID_HUGE)
    common = {"stance": STANCE, "grid": grid, **INTEGRATOR}
    # The level: a speed, or (now and then) an energy instead.
    by_energy = draw(st.integers(0, 3)) == 0
    v = param(["None"] if by_energy else V_GOOD, arrays=False)
    energy = ENERGY if by_energy else Arg(st.just("None"), ENERGY.bad)
    # guess and scan are for a pitching hopper; for a point mass only None is valid.
    guess = GUESS if pitching else Arg(st.just("None"), GUESS.bad)
    scan = SCAN if pitching else Arg(st.just("None"), SCAN.bad)
    if which == "fixed_points":
        if pitching:
            cheap["scan"] = "0"
        if by_energy:
            cheap["energy"] = draw(ENERGY.good)
        kw = {"energy": energy, "guess": guess, "scan": scan, **common, **BATCH}
        call = method(which, [("v", v, "5.0")], kw, "fixed", cheap)
    elif which == "periodic_orbits":
        # Period 1 of a pitching hopper also scans for symmetric gaits (seconds): 2 there.
        period = count(["1", "2", "3"] if not pitching else ["2"], ["65", "64 + 1"], ["2**40"])
        if by_energy:
            cheap["energy"] = draw(ENERGY.good)
        kw = {"energy": energy, "guess": guess, **common, **BATCH}
        pos = [("v", v, "5.0"), ("period", period, "2")]
        call = method(which, pos, kw, "orbits", cheap)
    elif which == "natural_speed":
        call = method(which, [], {}, "positive")
    else:
        if pitching:
            recv = FIG3
        cheap = {**CHEAP_STANCE, "grid": "16", "scan": "4", "stance": "'gravity-free'"}
        scan = count(["4", "2", "8"], [], ["2**40"])
        kw = {**common, "scan": scan}
        pos = [
            ("v_min", param(["1.0", "None", "0.5", "3.0"], arrays=False), "None"),
            ("v_max", param(["20.0", "None", "12.0"], arrays=False), "None"),
        ]
        call = method(which, pos, kw, "speed", cheap)
    return [hopper_step(recv), draw(call)]


# ------------------------------------------------------------------------------ sweeps


@st.composite
def sweep_call(draw: Any, which: str) -> list[dict[str, Any]]:
    recv = draw(receiver(pitching_ok=draw(st.integers(0, 9)) == 0))
    common = {"stance": STANCE, **INTEGRATOR, **BATCH}
    v = param([*V_GOOD, "np.linspace(3.0, 6.0, 4)", "np.array([[4.0], [6.0]])"])
    d0 = param([*DELTA_GOOD, "np.linspace(0.1, 1.0, 3)", "None"])
    if which == "basins":
        cheap = {**CHEAP_STANCE, "n_max": "30", "k_max": "4"}
        kw = {
            "n_max": count(["30", "1", "10"], []),
            "k_max": count(["4", "1", "64"], ["65"]),
            "tol": TOL,
            **common,
        }
        start = param([*DELTA_GOOD, "np.linspace(0.1, 1.0, 3)"])  # required: no None
        call = method(which, [("v", v, "5.0"), ("delta0", start, "0.3")], kw, "basins", cheap)
    elif which == "lyapunov":
        cheap = {**CHEAP_STANCE, "n_max": "40"}
        kw = {
            "delta0": d0,
            "n_max": count(["40", "1", "2"], []),
            "tol": TOL,
            "full": BOOL,
            **common,
        }
        call = method(which, [("v", v, "5.0")], kw, "lyapunov", cheap)
    else:
        cheap = {**CHEAP_STANCE, "transient": "10", "keep": "4"}
        kw = {
            "delta0": d0,
            "transient": count(["10", "0", "1"], []),
            "keep": count(["4", "1"], [], ["2**40", "2**60"]),
            **common,
        }
        call = method(which, [("v", v, "5.0")], kw, "orbit_diagram", cheap)
    return [hopper_step(recv), draw(call)]


# ------------------------------------------------------------------------------ continuation

RANGE = choice(
    ["(6.0, 14.0)", "(4.0, 6.0)", "[8.0, 9.0]", "np.array([5.0, 7.0])"],
    [
        "(1.0,)",
        "(math.nan, 1.0)",
        "(2.0, 1.0)",
        "(1.0, 1.0)",
        "(0.0, 1e308)",
        "(-1.0, 1.0)",
        "(5e-324, 1e-300)",
        "'ab'",
        "(6.0, 14.0, 20.0)",
        "None",
        "(np.float32(6), 14)",
        "(10**400, 10**401)",
        "(6.0, 2**1024)",
        "(6.0, math.inf)",
        "((6.0,), (14.0,))",
        "(6.0 + 0j, 14.0)",
        "(True, 14.0)",
        "{6.0, 14.0}",
        "np.zeros((2, 2))",
    ],
)
PARAMETER = choice(
    ["'v'", "'v'", "'beta'", "'k'", "'eta0'", "'m'", "'g'", "'a'", "'c'"],
    [
        "'energy'",
        "'c'",
        "'V'",
        "''",
        "'d'",
        "'inertia'",
        "'a'",
        "'k\\x00'",
        "1",
        "None",
        "b'v'",
        "'\\ud800'",
        "'spring'",
    ],
)


@st.composite
def continuation_call(draw: Any, which: str) -> list[dict[str, Any]]:
    recv = draw(st.one_of(st.sampled_from(RECEIVERS[:5]), extreme_hopper()))
    step = param(["0.05", "0.1", "0.01"], arrays=False)
    max_points = count(["40", "10", "2"], [], ["2**40", "2**63"])
    speed = param(["5.0", "9.0", "None"], arrays=False)
    if which == "branch":
        cheap = {**CHEAP_STANCE, "max_points": "40", "step": "0.05"}
        kw = {
            "parameter": PARAMETER,
            "v": speed,
            "stance": STANCE,
            "step": step,
            "max_points": max_points,
            **INTEGRATOR,
        }
        pos = [
            ("delta", param(["0.3", "0.5", "0.9", "0.1"], arrays=False), "0.3"),
            ("at", param(["9.0", "7.0", "13.0"], arrays=False), "9.0"),
            ("range", RANGE, "(6.0, 14.0)"),
        ]
        return [hopper_step(recv), draw(method(which, pos, kw, "tree", cheap))]
    if which == "bifurcation_diagram":
        cheap = {
            **CHEAP_STANCE,
            "max_points": "40",
            "step": "0.05",
            "seeds": "1",
            "gap_samples": "2",
            "grid": "16",
        }
        kw = {
            "parameter": PARAMETER,
            "v": speed,
            "stance": STANCE,
            "seeds": count(["1", "2"], []),
            "gap_samples": count(["0", "2", "3"], ["1"]),
            "step": step,
            "max_points": max_points,
            "grid": count(["16"], GRID_BAD, GRID_HUGE),
            **INTEGRATOR,
            **BATCH,
        }
        return [
            hopper_step(recv),
            draw(method(which, [("range", RANGE, "(6.0, 14.0)")], kw, "tree", cheap)),
        ]
    law = choice(
        ["LinearSpring", "AirSpring", "AirSpringLLS"],
        ["CustomSpring", "Hopper", "None", "'linear'", "LinearSpring(1.0)", "float"],
    )
    stiff = choice(
        ["(0.3, 20.0)", "(1.0, 5.0)"],
        [
            "(0.0, 1.0)",
            "(-1.0, 1.0)",
            "(1.0, math.inf)",
            "(5.0, 1.0)",
            "(1.0,)",
            "(5e-324, 1e-300)",
            "(1.0, 1e308)",
            "None",
            "(10**400, 10**401)",
        ],
    )
    g = choice(
        ["[0.1, 0.5]", "[0.2]", "np.array([0.1])", "(0.1, 0.3)"],
        [
            "[]",
            "[math.nan]",
            "[-1.0]",
            "0.1",
            "[[0.1]]",
            "['0.1']",
            "[math.inf]",
            "np.zeros((0,))",
            "[1e308]",
            "[0.1, None]",
            "np.broadcast_to(0.1, (2**40,))",
            "[1+1j]",
            "[True]",
            "[10**400]",
        ],
    )
    beta = param(["1.25", "1.0", "0.8"], arrays=False)
    cheap = {
        **CHEAP_STANCE,
        "max_points": "30",
        "step": "0.05",
        "seeds": "1",
        "gap_samples": "0",
        "grid": "16",
        "stance": "'gravity-free'",
        "n_threads": "1",
    }
    kw = {
        "stance": STANCE,
        "seeds": count(["1"], []),
        "gap_samples": count(["0", "2"], ["1"]),
        "step": step,
        "max_points": max_points,
        "grid": count(["16"], GRID_BAD, GRID_HUGE),
        **INTEGRATOR,
        **BATCH,
    }
    pos = [
        ("spring", law, "LinearSpring"),
        ("beta", beta, "1.25"),
        ("stiffness", stiff, "(0.3, 20.0)"),
        ("g_tilde", g, "[0.1, 0.5]"),
    ]
    return [draw(method("sheet", pos, kw, "tree", cheap, owner="slipfast", entry="sheet"))]


# ------------------------------------------------------------------------------ hoppers

HOPPER_PARAM = {
    "m": ["1.0", "2.0", "0.5"],
    "eta0": ["1.5", "1.0", "0.173"],
    "beta": ["1.25", "1.0", "0.961", "math.pi / 2 - 1e-9", "1e-9"],
    "g": ["9.81", "0.0", "1.62"],
    "d": ["0.0", "0.15", "0.015"],
    "inertia": ["None", "2.25e-4", "2.25e-2"],
}
SPRING = choice(
    [
        "LinearSpring(100.0)",
        "AirSpring(0.01839)",
        "AirSpringLLS(0.02)",
        "CustomSpring('k/2*(eta0 - eta)^2', k=100.0)",
        "CustomSpring.from_callables(lambda eta: 50.0 * (1.5 - eta) ** 2, "
        "lambda eta: -100.0 * (1.5 - eta))",
    ],
    [
        "None",
        "LinearSpring",
        "'linear'",
        "100.0",
        "type('S', (LinearSpring,), {})(1.0)",
        "object()",
        "[LinearSpring(1.0)]",
    ],
)
PROTOCOL = choice(
    ["'inertial'", "'body'"],
    ["'Body'", "''", "None", "1", "'inertial\\x00'", "b'body'", "'\\ud800'"],
)


@st.composite
def hopper_recipe(draw: Any) -> list[dict[str, Any]]:
    """A hopper from hostile parameters, then a cheap call or two on it."""
    kwargs = {}
    for name, good in HOPPER_PARAM.items():
        extreme = EXTREME_VALID.get(name, good)
        kwargs[name] = draw(
            st.one_of(
                st.sampled_from(good),
                st.sampled_from(good),
                st.sampled_from(extreme),
                hostile_scalar,
            )
        )
    kwargs["protocol"] = draw(PROTOCOL.any)
    for name in list(kwargs):
        if draw(st.integers(0, 4)) == 0 and name not in ("eta0", "beta"):
            del kwargs[name]
    if kwargs.get("d") in ("0.15", "0.015") and kwargs.get("inertia") in (None, "None"):
        kwargs["inertia"] = "2.25e-4"
    spring = draw(SPRING.any)
    build = {
        "entry": "Hopper",
        "bind": "h",
        "callee": "Hopper",
        "args": [spring],
        "benign": ["LinearSpring(100.0)"],
        "kwargs": kwargs,
        "check": "hopper",
        "keep": ["eta0", "beta"],
    }
    follow = draw(st.lists(st.sampled_from(FOLLOW_UPS), min_size=1, max_size=3))
    return [build, *(dict(f) for f in follow)]


PAPER_LAW = "isinstance(h.spring, LinearSpring | AirSpring | AirSpringLLS)"


def follow(entry: str, src: str, check: str, bind: str = "r", valid: bool = True) -> dict[str, Any]:
    """A step written out whole; ``valid`` if its arguments are (given a valid receiver)."""
    return {
        "entry": entry,
        "bind": bind,
        "callee": src,
        "attribute": True,
        "check": check,
        "valid": valid,
    }


FOLLOW_UPS = [
    follow(
        "Hopper.return_map",
        "h.return_map(5.0, 0.3, stance='gravity', max_steps=2000, derivative=True)",
        "map",
    ),
    follow(
        "Hopper.return_map",
        "h.return_map(np.linspace(0.5, 20.0, 5)[:, None], "
        "np.linspace(h.touchdown_range[0], h.beta, 7), derivative=not h.pitching)",
        "map",
    ),
    follow(
        "Hopper.stance_map",
        "h.stance_map(5.0, np.linspace(h.touchdown_range[0], h.beta, 7),"
        " stance='gravity', max_steps=2000)",
        "map",
    ),
    follow(
        "Hopper.sweep_angle",
        "h.sweep_angle(5.0, np.linspace(h.touchdown_range[0], h.beta, 7), derivative=True)",
        "finite",
    ),
    follow("Hopper.turning_point", "h.turning_point(np.array([0.5, 5.0, 50.0]), 0.3)", "finite"),
    follow(
        "Hopper.simulate", "h.simulate(5.0, 0.3, strides=2, points=5, max_steps=2000)", "simulate"
    ),
    follow("Hopper.natural_speed", "h.natural_speed()", "positive"),
    follow("Hopper.energy", "h.energy(5.0)", "finite"),
    # The groups are defined for the paper's laws only (a TypeError for the others).
    follow("Hopper.groups", f"h.groups(5.0) if {PAPER_LAW} else None", "groups"),
    follow("Groups.hopper", f"h.groups(5.0).hopper() if {PAPER_LAW} else None", "hopper"),
    follow(
        "Hopper.fixed_points", "h.fixed_points(5.0, grid=16) if not h.pitching else None", "none"
    ),
    follow("Hopper.replace", "h.replace(m=2.0)", "hopper"),
]


@st.composite
def replace_recipe(draw: Any) -> list[dict[str, Any]]:
    recv = draw(receiver())
    names = ["m", "eta0", "beta", "g", "d", "inertia", "protocol", "spring", "k", "bogus"]
    kwargs = {}
    for name in draw(st.lists(st.sampled_from(names), min_size=1, max_size=3, unique=True)):
        good = HOPPER_PARAM.get(name, ["1.0"])
        if name == "protocol":
            kwargs[name] = draw(PROTOCOL.any)
        elif name == "spring":
            kwargs[name] = draw(SPRING.any)
        else:
            kwargs[name] = draw(st.one_of(st.sampled_from(good), hostile_scalar))
    call = {
        "entry": "Hopper.replace",
        "bind": "r",
        "callee": "h.replace",
        "args": [],
        "kwargs": kwargs,
        "check": "hopper",
    }
    return [hopper_step(recv), call, follow("Hopper.return_map", "r.return_map(5.0, 0.3)", "map")]


@st.composite
def groups_recipe(draw: Any, which: str) -> list[dict[str, Any]]:
    if which == "groups":
        recv = draw(receiver())
        call = draw(method("groups", [("v0", param(V_GOOD, arrays=False), "5.0")], {}, "groups"))
        call["valid"] = call["valid"] and "CustomSpring" not in recv  # a TypeError documented
        return [hopper_step(recv), call, follow("Groups.hopper", "r.hopper()", "hopper")]
    if which == "touchdown_range":
        return [
            hopper_step(draw(receiver())),
            follow("Hopper.touchdown_range", "h.touchdown_range", "none"),
        ]
    g = param(["0.2", "0.0", "1.0"], arrays=False)
    kw = {
        "k_tilde": param(["2.0", "None", "10.0"], arrays=False),
        "c_tilde": param(["None", "0.5"], arrays=False),
        "air_lls": BOOL,
        "inertia_tilde": param(["None", "0.01"], arrays=False),
        "d_tilde": param(["0.0", "0.1"], arrays=False),
        "protocol": PROTOCOL,
    }
    call = draw(
        method(
            "from_groups",
            [],
            kw,
            "hopper",
            {"beta": "1.25", "g_tilde": "0.2", "k_tilde": "2.0"},
            owner="Hopper",
            entry="Hopper.from_groups",
        )
    )
    for name, strategy in (("beta", param(["1.25", "1.0"], arrays=False)), ("g_tilde", g)):
        if draw(st.integers(0, 2)) == 0:
            call["kwargs"][name] = draw(strategy.any)
            call["valid"] = False
    call["keep"] = []
    return [call, follow("Hopper.return_map", "r.return_map(1.0, 0.3)", "map")]


@st.composite
def simulate_recipe(draw: Any) -> list[dict[str, Any]]:
    recv = draw(receiver())
    pos = [
        ("v", param(V_GOOD, arrays=False), "5.0"),
        ("delta", param(DELTA_GOOD, arrays=False), "0.3"),
    ]
    if "d=" in recv or draw(st.integers(0, 5)) == 0:
        pos += [
            ("theta", param(ANGLE_GOOD, arrays=False), "0.0"),
            ("omega", param(ANGLE_GOOD, arrays=False), "0.0"),
        ]
    cheap = {**CHEAP_STANCE, "strides": "2", "points": "5"}
    kw = {
        "strides": count(["2", "1", "3"], ["10**6 + 1"], ["2**40"]),
        "points": count(["5", "2"], ["1"], ["2**40", "2**62"]),
        "stance": STANCE,
        **INTEGRATOR,
    }
    steps = [hopper_step(recv), draw(method("simulate", pos, kw, "simulate", cheap))]
    if draw(st.booleans()):  # the run's own methods, with hostile strides
        what = draw(st.sampled_from(["stance", "flight"]))
        stride = draw(pick("0|1|-1|10**400|2**64|1.5|'x'|None|np.int64(1)|True|[0]"))
        steps.append(follow(f"Trajectory.{what}", f"r.{what}({stride})", "none", "t", valid=False))
        prop = draw(pick("zeta|psi|zeta_dot|psi_dot|eta|speed|hip_x|hip_y"))
        steps.append(follow(f"Samples.{prop}", f"t.{prop}", "none", "p", valid=False))
    return steps


# ------------------------------------------------------------------------------ spring laws

# fmt: off
NUMBERS = [
    "1", "0.5", "1e999", "1e-999", "0", "-0", ".5", "5.", "1e", "0x10", "1_0", "\\uff11", "\\u0663",
    "1e308", "4.9e-324", "123456789012345678901234567890", "2", "1e+", "--1", "1.2.3", "0e0",
]
NAMES = [
    "eta", "eta0", "\\u03b7", "\\u03b70", "k", "a", "pi", "x", "Eta", "e", "inf", "nan", "eta0eta",
    "etA", "k_", "_",
]
FUNCS = [
    "sqrt", "cbrt", "exp", "expm1", "log", "ln", "log1p", "sin", "cos", "tan", "sinh", "cosh",
    "tanh", "atan", "asinh", "abs", "foo", "SQRT", "eta",
]
# fmt: on
OPS = ["+", "-", "*", "/", "^", "**", "%", "//", "<", "==", "&", "!", ""]
# fmt: off
JUNK = [
    "\\x00", "\\u200b", "\\u202e", "\\U0001f600", "e\\u0301", "\\n", "\\t", " " * 50, "\\ud800",
    "\\ufeff", ";", ",", "(", ")", "[", "]", "\\'", '"', "\\\\",
]
# fmt: on


@st.composite
def formula(draw: Any, depth: int = 0) -> str:
    """A random formula (escaped for a Python string literal), often valid, often not."""
    kind = draw(st.integers(0, 9 if depth < 4 else 2))
    if kind == 0:
        return draw(st.sampled_from(NUMBERS))
    if kind in (1, 2):
        return draw(st.sampled_from(NAMES))
    if kind in (3, 4, 5):
        op = draw(st.sampled_from(OPS[:6] * 3 + OPS[6:]))
        return f"{draw(formula(depth + 1))}{op}{draw(formula(depth + 1))}"
    if kind == 6:
        n = draw(st.sampled_from([1, 1, 1, 0, 2]))
        args = ", ".join(draw(formula(depth + 1)) for _ in range(n))
        return f"{draw(st.sampled_from(FUNCS))}({args})"
    if kind == 7:
        fn = draw(st.sampled_from(["min", "max", "pow", "if"]))
        n = draw(st.sampled_from([2, 2, 3, 1]))
        first = draw(formula(depth + 1))
        if fn == "if":
            first += draw(st.sampled_from(["<", "<=", ">", ">=", ""])) + draw(formula(depth + 1))
        rest = [draw(formula(depth + 1)) for _ in range(n - 1)]
        return f"{fn}({', '.join([first, *rest])})"
    if kind == 8:
        return f"({draw(formula(depth + 1))})"
    return draw(formula(depth + 1)) + draw(st.sampled_from(JUNK))


def repeat(piece: str, n: int, tail: str = "") -> str:
    return f"{piece!r} * {n} + {tail!r}" if tail else f"{piece!r} * {n}"


# Formulas at and past the compiler's limits (MAX_DEPTH 256, MAX_CHARS 10000), as Python source.
# fmt: off
LIMIT_FORMULAS = [
    "'(' * 255 + 'k/2*(eta0-eta)^2' + ')' * 255", "'(' * 9000 + 'eta' + ')' * 9000",
    "'+'.join(['(eta0-eta)^2'] * 254)", "'+'.join(['(eta0-eta)^2'] * 300)",
    "'+'.join(['1'] * 40000) + '+eta'", "'-' * 255 + '(eta0-eta)^2'", "'-' * 40000 + 'eta'",
    "'2^' * 4000 + 'eta'", "'sqrt(' * 1500 + 'eta' + ')' * 1500",
    "'abs(' * 253 + '(eta0-eta)^2' + ')' * 253", "'if(eta<1,' * 700 + 'eta' + ',0)' * 700",
    "'k/2*(eta0-eta)^2' + ' ' * (10000 - 16)", "'k/2*(eta0-eta)^2' + ' ' * (10001 - 16)",
    "'k/2*(eta0-eta)^2' + '-0' * 3000", "'(eta0-eta)^2' + '^1' * 255",
    "'(eta0-eta)^2' + '*1' * 5000", "'exp(' * 40 + 'eta' + ')' * 40",
    "'(eta0-eta)^2*' + '1e308*' * 5 + '1'", "'(' * 100000", "'\\u03b7' * 5000", "'eta' * 3334",
    "'(eta0-eta)^2+' + '+'.join(f'x{i}' for i in range(2000))",
]
GOOD_FORMULAS = [
    "'k/2*(eta0 - eta)^2'", "'k/2*(eta0 - eta)^2 + a/4*(eta0 - eta)^4'",
    "'c/2*(1/eta^2 - 1/eta0^2)'", "'k/2*(\\u03b70 - \\u03b7)**2'",
    "'if(eta < eta0, k/2*(eta0 - eta)^2, 0)'", "'k*(eta0 - eta - log(1 + eta0 - eta))'",
    "'k/2*(eta0-eta)^2 + a*(cosh(eta0-eta) - 1)'", "'k/2*abs(eta0 - eta)^2.5'",
    "'max(k/2*(eta0 - eta)^2, 0)'", "'pow(eta0 - eta, 2)*k'",
    "'k/2*(eta0 - eta)^2 - k/2*(eta0 - eta)^3'",
]
PARAM_NAMES = [
    "'k'", "'a'", "'c'", "'b'", "'eta'", "'pi'", "'sqrt'", "''", "'k k'", "'1k'", "'\\u03ba'",
    "'_'", "'__class__'", "'k\\x00'", "'\\ud800'", "'eta0'",
]
# fmt: on
CALLABLES = [
    "lambda eta: 50.0 * (1.5 - eta) ** 2",
    "lambda eta: -100.0 * (1.5 - eta)",
    "lambda eta: 1 / 0",
    "lambda eta: math.nan",
    "lambda eta: 'x'",
    "lambda eta: None",
    "lambda eta: 1e308",
    "lambda eta: -eta",
    "lambda eta: [eta]",
    "lambda eta: eta ** -400.5",
    "lambda eta: 1 + 0j",
    "lambda eta: np.float64(eta)",
    "lambda eta: True",
    "lambda: 1.0",
    "lambda eta, x: 1.0",
    "lambda eta: 10 ** 400",
    "lambda eta: math.inf",
    "lambda eta: sum(range(300)) * 0.0 + 50.0 * (1.5 - eta) ** 2",  # slow: a few µs
    "lambda eta: np.array([1.0, 2.0])",
    "lambda eta: {}[eta]",
    "lambda eta: [][0]",
    "lambda eta, h=Hopper(LinearSpring(100.0), eta0=1.5, beta=1.25): "
    "h.sweep_angle(5.0, 0.3) * 0.0 + 50.0 * (1.5 - eta) ** 2",
    "lambda eta: (_ for _ in ()).throw(RecursionError('deep'))",
    "lambda eta: (_ for _ in ()).throw(MemoryError())",
    "lambda eta: -100.0 * (1.5 - eta) if eta > 0.5 else math.nan",
    "1.0",
    "None",
    "'V'",
    "[]",
]
ETA = param(["1.0", "1.4", "0.5", "1.5", "0.0", "np.linspace(0.1, 1.5, 5)"])
ETA0 = param(["1.5", "1.0"], arrays=False)


@st.composite
def spring_recipe(draw: Any) -> list[dict[str, Any]]:
    kind = draw(st.sampled_from(["simple", "formula", "formula", "formula", "callables"]))
    if kind == "simple":
        law = draw(st.sampled_from(["LinearSpring", "AirSpring", "AirSpringLLS"]))
        value = draw(param(["100.0", "0.02", "1.0"]).any)
        build = {
            "entry": law,
            "bind": "s",
            "callee": law,
            "args": [value],
            "benign": ["1.0"],
            "kwargs": {},
            "check": "hopper",
        }
        if draw(st.integers(0, 5)) == 0:
            build["kwargs"]["k" if law == "LinearSpring" else "c"] = draw(param(["1.0"]).any)
    elif kind == "formula":
        which = draw(st.integers(0, 3))
        if which == 0:
            src = draw(st.sampled_from(LIMIT_FORMULAS))
        elif which == 1:
            src = draw(st.sampled_from(GOOD_FORMULAS))
        else:
            body = draw(formula())
            src = draw(
                st.sampled_from(
                    [
                        f"'{body}'",
                        f"'k/2*(eta0 - eta)^2 + {body}'",
                        f"'k/2*(eta0 - eta)^2 + a*(eta0 - eta)^2*({body})'",
                    ]
                )
            )
        if draw(st.integers(0, 9)) == 0:
            src = draw(
                st.sampled_from(
                    ["None", "b'k/2*(eta0-eta)^2'", "42", "['eta']", "np.str_('k/2*(eta0-eta)^2')"]
                )
            )
        params = {}
        for name in ("'k'", "'a'", "'c'"):
            if name.strip("'") in src or draw(st.integers(0, 5)) == 0:
                params[name] = draw(param(["100.0", "50.0", "400.0", "0.02"], arrays=False).any)
        if draw(st.integers(0, 7)) == 0:
            params[draw(st.sampled_from(PARAM_NAMES))] = draw(param(["1.0"], arrays=False).any)
        kwargs = {}
        if draw(st.integers(0, 3)) == 0:
            kwargs["checked"] = draw(BOOL.any)
        if params:
            kwargs["**"] = "{" + ", ".join(f"{k}: {v}" for k, v in params.items()) + "}"
        build = {
            "entry": "CustomSpring",
            "bind": "s",
            "callee": "CustomSpring",
            "args": [src],
            "benign": [None],
            "kwargs": kwargs,
            "check": "hopper",
        }
    else:
        good = [
            "lambda eta: 50.0 * (1.5 - eta) ** 2",
            "lambda eta: -100.0 * (1.5 - eta)",
            "lambda eta: 100.0",
        ]
        fns = [draw(choice([g], CALLABLES).any) for g in good]
        kwargs = {}
        if draw(st.integers(0, 2)) == 0:
            kwargs["d2V"] = fns[2] if draw(st.booleans()) else "None"
        if draw(st.integers(0, 3)) == 0:
            kwargs["checked"] = draw(BOOL.any)
        build = {
            "entry": "CustomSpring.from_callables",
            "bind": "s",
            "callee": "CustomSpring.from_callables",
            "args": fns[:2],
            "benign": good[:2],
            "kwargs": kwargs,
            "check": "hopper",
        }
    steps = [build]
    for _ in range(draw(st.integers(1, 3))):
        what = draw(st.integers(0, 5))
        if what <= 1:
            fn = draw(st.sampled_from(["potential", "dpotential", "d2potential"]))
            call = {
                "entry": f"Spring.{fn}",
                "bind": "r",
                "callee": f"s.{fn}",
                "args": [draw(ETA.any)],
                "benign": ["1.0"],
                "kwargs": {"eta0": draw(ETA0.any)},
                "check": "potential",
            }
            steps.append(call)
        else:
            eta0 = draw(st.sampled_from(["1.5", "1.0", "0.173"]))
            steps.append(
                {
                    "entry": "Hopper",
                    "bind": "h",
                    "callee": "Hopper",
                    "args": ["s"],
                    "kwargs": {"eta0": eta0, "beta": "1.25"},
                    "check": "hopper",
                }
            )
            steps.append(dict(draw(st.sampled_from(FOLLOW_UPS[:8]))))
    return steps


# ------------------------------------------------------------------------------ plots

PLOT_RESULTS = {
    "traj": "h.simulate(5.0, 0.3, strides=2, points=5, max_steps=2000)",
    "lyap": "h.lyapunov(np.linspace(4.0, 6.0, 4), n_max=40)",
    "od": "h.orbit_diagram(np.linspace(4.0, 6.0, 3), transient=10, keep=4)",
    "bas": "h.basins(np.linspace(4.0, 6.0, 3)[:, None], np.linspace(0.1, 1.0, 3), n_max=30)",
    "bif": "h.bifurcation_diagram((4.0, 6.0), seeds=1, gap_samples=2, max_points=40, grid=16)",
    "sh": "sheet(LinearSpring, 1.25, (0.3, 20.0), [0.1, 0.5], stance='gravity-free', seeds=1, "
    "gap_samples=0, max_points=30, grid=16)",
}


# fmt: off
PLOTS = [
    "sweep_angle", "stumble_condition", "return_map", "trajectory", "pitch", "phase_portrait",
    "lyapunov", "orbit_diagram", "basins", "bifurcation_diagram", "sheet",
]
# fmt: on


@st.composite
def plot_recipe(draw: Any, which: str) -> list[dict[str, Any]]:
    # The return map's picture integrates hundreds of stances at the default max_steps: an
    # extreme hopper would take minutes there (validly).
    extreme = [] if which == "return_map" else [extreme_hopper()]
    recv = draw(st.one_of(st.sampled_from(RECEIVERS[:5]), *extreme))
    steps = [
        hopper_step(recv),
        {"entry": "import", "callee": "import slipfast.plot", "attribute": True},
    ]
    delta = param([*DELTA_GOOD, "None", "np.linspace(0.0, 1.2, 7)"])
    if which in ("sweep_angle", "stumble_condition", "return_map"):
        kw = {"delta": delta}
        if which == "sweep_angle":
            kw["stumble_bound"] = BOOL
        if which == "stumble_condition":
            kw["show_gap"] = BOOL
        if which == "return_map":
            kw.update(stance=STANCE, show_stance_map=BOOL, show_fixed_points=BOOL, show_gap=BOOL)
        v = param(["5.0", "[3.0, 5.0]", "8.0"])
        call = draw(
            method(
                which,
                [("hopper", fixed("h"), "h"), ("v", v, "5.0")],
                kw,
                "plot",
                owner="slipfast.plot",
                entry=f"plot.{which}",
                unknown=False,
            )
        )
        return [*steps, call]
    source_of = {
        "trajectory": "traj",
        "pitch": "traj",
        "phase_portrait": "traj",
        "lyapunov": "lyap",
        "orbit_diagram": "od",
        "basins": "bas",
        "bifurcation_diagram": "bif",
        "sheet": "sh",
    }
    name = source_of[which]
    steps.append(
        {
            "entry": f"(result for plot.{which})",
            "bind": name,
            "callee": PLOT_RESULTS[name],
            "attribute": True,
            "check": "none",
        }
    )
    kw: dict[str, Any] = {}
    pos = [(name, fixed(name), name)]
    if which == "trajectory":
        kw = {"hip": BOOL, "touchdown_height": BOOL}
    elif which == "phase_portrait":
        kw = {
            "stride": count(["0", "1"], ["5", "-1"], ["2**40"]),
            "label": choice(["None", "'x'"], ["1", "b'x'"]),
        }
    elif which == "lyapunov":
        pos.append(("v", param(["None", "np.linspace(4.0, 6.0, 4)"], arrays=False), "None"))
        kw = {
            "inset": choice(
                ["None", "(4.5, 5.5)"],
                ["(5.5, 4.5)", "(math.nan, 1.0)", "(1.0,)", "(4.5, math.inf)", "'ab'"],
            ),
            "inset_bounds": choice(
                ["(0.1, 0.1, 0.42, 0.4)"], ["(0.1,)", "(math.nan,) * 4", "(0, 0, 0, 0)", "None"]
            ),
        }
    elif which == "orbit_diagram":
        kw = {"markersize": param(["1.0", "0.5"], arrays=False)}
    elif which == "basins":
        pos += [
            ("v", param(["None", "np.linspace(4.0, 6.0, 3)"], arrays=False), "None"),
            ("delta0", param(["None", "np.linspace(0.1, 1.0, 3)"], arrays=False), "None"),
        ]
    elif which == "bifurcation_diagram":
        kw = {"legend": BOOL, "basin": choice(["None"], ["(bif, None, None)", "(1, 2)", "()"])}
    elif which == "sheet":
        kw = {
            "kind": choice(["'map'", "'surface'"], ["'Map'", "''", "None", "1"]),
            "resolution": count(["20", "50"], [], ["2**40", "2**62"]),
            "legend": BOOL,
        }
    call = draw(
        method(
            which,
            pos,
            kw,
            "plot",
            {"resolution": "20"} if which == "sheet" else {},
            owner="slipfast.plot",
            entry=f"plot.{which}",
            unknown=False,
        )
    )
    return [*steps, call]


# ------------------------------------------------------------------------------ the CLI

# fmt: off
CLI_FLOATS = [
    "inf", "-inf", "nan", "-0", "1e999", "0x10", "1_000", "  5  ", "5e-324", "-1e308", "",
    "\u0661\u0662", "Infinity", "+nan", "1e308", "abc", "--", "5,0", "\x00",
]
# fmt: on
TOML_FILES = [
    "b'k = ['",
    "b''",
    "b'spring = \"air\"'",
    "b'k = 1e999'",
    "b'k = inf'",
    "b'k = nan'",
    "b'k = \"100\"'",
    "b'k = true'",
    "b'k = 10'",
    "b'k = 1' + b'0' * 400",
    "b'm = 1' + b'0' * 400",
    "b'a = ' + b'[' * 100000 + b']' * 100000",
    "b'k = 2024-01-01'",
    "b'parameters = {k = 1e999}'",
    "b'parameters = [1]'",
    'b\'spring = "custom"\\nexpression = "(" \'',
    "b'checked = \"no\"'",
    "b'inertia = \"x\"'",
    "b'protocol = 3'",
    "b'spring = [\"linear\"]'",
    "b'spring = {a = 1}'",
    "b'd = 0.1'",
    "b'beta = {a = 1}'",
    "b'k = [1, 2]'",
    "b'\\x00\\x01\\xff'",
    'b\'spring = "custom"\\nexpression = "k/2*(eta0-eta)^2"\\n\''
    " + b'parameters = {k = 1' + b'0' * 400 + b'}'",
    'b\'spring = "custom"\\nexpression = "k/2*(eta0-eta)^2"\\nparameters = {k = "abc"}\'',
    'b\'spring = "custom"\\nexpression = "k/2*(eta0-eta)^2"\\n\''
    " + b'parameters = {k = 100.0}\\nchecked = true'",
    "b'expression = 123\\nspring = \"custom\"'",
    "b'eta0 = -1'",
    "b'k = 100\\nk = 200'",
    "b'[hopper]\\nk = 1'",
    "b'spring = \"air-lls\"\\nc = 0.02\\neta0 = 0.2\\nbeta = 1.0'",
]
# fmt: off
JSON_FILES = [
    "b'{\"k\": 1e999}'", "b'{\"k\": NaN}'", "b'[]'", "b'\"str\"'", "b'null'",
    "b'{\"k\": 1' + b'0' * 5000 + b'}'", "b'{\"k\": 1' + b'0' * 400 + b'}'",
    "b'[' * 100000 + b']' * 100000", "b'{\"a\": ' * 50000 + b'1' + b'}' * 50000",
    "b'\\xff\\xfe\\x00\\x00'", 'b\'{"spring": ["linear"]}\'', "b'{\"k\": [1, 2]}'",
    'b\'{"m": {"a": 1}}\'', 'b\'{"parameters": {"k": 1e999}, "spring": "custom"}\'',
    'b\'{"d": 0.1, "inertia": 1e-300}\'', "b'{\"beta\": 1' + b'0' * 400 + b'}'",
    "b'{\"k\": -Infinity}'", "b'{\"spring\": null}'", 'b\'{"protocol": "\\\\u0000"}\'',
    "b'\\xef\\xbb\\xbf{\"k\": 50}'", "b'{\"k\": 50} trailing'", "b'{\"k\": 50}'",
    'b\'{"spring": "air", "c": 0.01839, "eta0": 0.173, "beta": 0.961}\'',
]
# fmt: on


GOOD_FILES = [
    (".toml", "b'spring = \"air\"\\nc = 0.01839\\neta0 = 0.173\\nbeta = 0.961'"),
    (".json", 'b\'{"k": 50, "eta0": 1.5, "beta": 0.8}\''),
    (
        ".toml",
        'b\'spring = "custom"\\nexpression = "k/2*(eta0-eta)^2"\\nparameters = {k = 100.0}\'',
    ),
]
# A pitching hopper's gaits take seconds to search: only its map is fuzzed.
PITCHING_FILE = (".json", 'b\'{"d": 0.15, "inertia": 2.25e-4, "beta": 1.0}\'')
CLI_GOOD = {
    "map": [
        ["map"],
        ["map", "--v", "5", "--delta", "0.3", "0.5"],
        ["map", "--v", "3", "8"],
        ["map", "--v-range", "4", "6", "3", "--delta-range", "0.1", "1.0", "4"],
    ],
    "fixed-points": [
        ["fixed-points"],
        ["fixed-points", "--v", "4", "6"],
        ["fixed-points", "--v-range", "4", "6", "3"],
    ],
    "lyapunov": [
        ["lyapunov", "--v", "5", "--n-max", "50"],
        ["lyapunov", "--v-range", "4", "6", "3", "--n-max", "50"],
    ],
    "bifurcation": [["bifurcation", "--range", "5", "5.5"], ["bifurcation", "--range", "9", "9.4"]],
    "reproduce": [["reproduce", "--only", "nope", "--no-progress"]],
    "other": [["map"], ["lyapunov", "--v", "5", "--n-max", "50"], ["fixed-points"]],
}
HOPPER_OPTIONS = ["--k", "--c", "--m", "--eta0", "--beta", "--g"]
PITCH_OPTIONS = ["--d", "--inertia"]  # for the map only: a pitching search takes seconds
SPEED_OPTIONS = ["--v", "--v-range", "--delta", "--delta-range"]


@st.composite
def cli_recipe(draw: Any, which: str) -> list[dict[str, Any]]:
    """A valid command line, then one to three hostile changes."""
    argv = list(draw(st.sampled_from(CLI_GOOD[which])))
    command = argv[0]
    files: dict[str, Any] = {}
    hostile_num = st.sampled_from(CLI_FLOATS)
    counts = pick("3|2|inf|nan|-3|2.5|1e15|0|1e999|-inf|1|1e18|-0")

    def put(option: str, *values: str) -> None:
        if option in argv:  # replace the option's values
            i = argv.index(option)
            j = i + 1
            while j < len(argv) and not argv[j].startswith("--"):
                j += 1
            argv[i:j] = [option, *values]
        else:
            argv.extend([option, *values])

    for _ in range(draw(st.integers(1, 3))):
        change = draw(st.integers(0, 12))
        if command == "reproduce":
            change = 20 + draw(st.integers(0, 1))
        if change == 0 and command in ("map", "fixed-points", "lyapunov"):
            put(
                "--v", *draw(st.lists(st.one_of(hostile_num, st.just("5")), min_size=1, max_size=3))
            )
        elif change == 1 and command in ("map", "fixed-points", "lyapunov"):
            put(
                "--v-range",
                draw(st.sampled_from(["4", "1", *CLI_FLOATS])),
                draw(st.sampled_from(["6", "2", *CLI_FLOATS])),
                draw(counts),
            )
        elif change == 2 and command == "map":
            which_opt = draw(st.sampled_from(["--delta", "--delta-range"]))
            n = 1 if which_opt == "--delta" else 2
            put(
                which_opt,
                *[draw(st.one_of(hostile_num, st.just("0.3"))) for _ in range(n)],
                *([draw(counts)] if n == 2 else []),
            )
        elif change == 3:
            extra = PITCH_OPTIONS if command == "map" else []
            put(draw(st.sampled_from([*HOPPER_OPTIONS, *extra])), draw(hostile_num))
        elif change == 4:
            extra = PITCH_OPTIONS if command == "map" else []
            opt = draw(st.sampled_from([*HOPPER_OPTIONS, *extra]))
            put(opt, draw(st.sampled_from(["1e-300", "5e-324", "1e300", "1.5707963", "0"])))
        elif change == 5:
            suffix, content = draw(
                st.one_of(
                    st.sampled_from([*GOOD_FILES, *([PITCHING_FILE] if command == "map" else [])]),
                    st.sampled_from(TOML_FILES).map(lambda c: (".toml", c)),
                    st.sampled_from(JSON_FILES).map(lambda c: (".json", c)),
                    st.tuples(st.sampled_from([".TOML", "", ".yaml"]), st.sampled_from(TOML_FILES)),
                    st.tuples(
                        st.sampled_from([".toml", ".json"]),
                        st.sampled_from(["DIRECTORY", "MISSING"]),
                    ),
                )
            )
            files["HOPPER"] = (suffix, content)
            put("--hopper", draw(st.sampled_from(["{HOPPER}"] * 4 + ["/dev/null", "/"])))
        elif change == 6:
            put("--spring", "custom")
            expr = draw(
                st.one_of(
                    st.sampled_from(GOOD_FORMULAS),
                    st.sampled_from(LIMIT_FORMULAS),
                    formula().map(lambda b: f"'{b}'"),
                )
            )
            put("--expression", eval(expr))
            for _ in range(draw(st.integers(0, 2))):
                argv.extend(
                    [
                        "--spring-parameter",
                        draw(
                            st.sampled_from(
                                [
                                    "k=100",
                                    "k=1e999",
                                    "=3",
                                    "k",
                                    "k=abc",
                                    "k=nan",
                                    "a=1",
                                    "k=1" + "0" * 400,
                                    "k==1",
                                    " k = 5 ",
                                    "\x00=1",
                                    "k=100",
                                    "a=400",
                                ]
                            )
                        ),
                    ]
                )
        elif change == 7:
            put("--spring", draw(st.sampled_from(["air", "air-lls", "custom", "rubber", ""])))
        elif change == 8:
            put("--format", draw(st.sampled_from(["json", "csv", "table", "xml", ""])))
        elif change == 9:
            files["OUT"] = (".txt", draw(st.sampled_from(["DIRECTORY", "MISSING"])))
            put("--output", draw(st.sampled_from(["{OUT}", "/dev/full", "/nonexistent/x", ""])))
        elif change == 10:
            argv.insert(
                draw(st.integers(0, len(argv))),
                draw(pick("--bogus|-x|--v|--|-|--help=x")),
            )
        elif change == 11 and command == "lyapunov":
            put(
                draw(st.sampled_from(["--n-max", "--tol"])),
                draw(
                    st.sampled_from(
                        [
                            "-1",
                            "0",
                            "18446744073709551616",
                            "1e3",
                            "10" * 15,
                            "x",
                            "inf",
                            "nan",
                            "-0",
                            "1e-300",
                            "9223372036854775808",
                        ]
                    )
                ),
            )
        elif change == 11 and command == "bifurcation":
            put(
                "--range",
                *draw(
                    st.sampled_from(
                        [
                            ["inf", "6"],
                            ["nan", "nan"],
                            ["6", "5"],
                            ["5", "5"],
                            ["1e999", "2"],
                            ["-1", "1"],
                            ["5e-324", "1e-300"],
                            ["x", "1"],
                            ["5"],
                            ["0", "1e308"],
                        ]
                    )
                ),
            )
        elif change == 12 and command == "bifurcation":
            put(
                "--parameter",
                draw(pick("beta|k|bogus||energy|\x00|c|m|eta0|g")),
            )
        elif change == 12 and command == "map":
            put("--stance", draw(st.sampled_from(["gravity", "gravity-free", "exact"])))
            put("--protocol", draw(st.sampled_from(["body", "inertial", "Body"])))
        elif change == 20:
            put(
                "--only",
                draw(
                    st.sampled_from(
                        ["99", ",,,", "3,,x", "", "8c", "3" * 50, "\x00", "3,3,x", "nope"]
                    )
                ),
            )
        elif change == 21:
            files["FILE"] = (".txt", "b'x'")
            put("--out", draw(st.sampled_from(["{FILE}", "/dev/null/x", ""])))
    return [{"entry": f"cli {command}", "cli": True, "argv": argv, "files": files}]


# =============================================================================== sizes to refuse

# Impossible sizes, which must be refused quickly (within the timeout), never allocated.
HUGE = [
    (FIG3, "h.return_map(np.broadcast_to(5.0, (10**6, 1)), np.broadcast_to(0.3, (1, 10**6)))"),
    (FIG3, "h.return_map(5.0, np.broadcast_to(0.3, (2**40,)), stance='gravity')"),
    (FIG3, "h.sweep_angle(np.broadcast_to(5.0, (2**20, 2**20)), 0.3)"),
    (FIG3, "h.turning_point(np.broadcast_to(5.0, (2**45,)), 0.3)"),
    (FIG3, "h.basins(np.broadcast_to(5.0, (10**6, 1)), np.broadcast_to(0.3, (1, 10**6)))"),
    (FIG3, "h.lyapunov(np.broadcast_to(5.0, (2**40,)), n_max=10)"),
    (FIG3, "h.orbit_diagram(np.broadcast_to(5.0, (2**40,)), transient=1, keep=1)"),
    (FIG3, "h.orbit_diagram(np.array([5.0]), transient=1, keep=2**60)"),
    (FIG3, "h.orbit_diagram(np.linspace(4.0, 6.0, 2**10), transient=1, keep=2**40)"),
    (FIG3, "h.fixed_points(5.0, grid=2**40)"),
    (FIG3, "h.fixed_points(5.0, grid=2**62, stance='gravity')"),
    (FIG3, "h.periodic_orbits(5.0, 2, grid=2**40)"),
    (FIG3, "h.periodic_orbits(5.0, 2**40)"),
    (FIG3, "h.simulate(5.0, 0.3, strides=2**40)"),
    (FIG3, "h.simulate(5.0, 0.3, points=2**40)"),
    (FIG3, "h.simulate(5.0, 0.3, strides=10**6, points=2**30)"),
    (FIG3, "h.basins(5.0, 0.3, k_max=2**40)"),
    (FIG3, "h.saddle_node_speed(scan=2**40)"),
    (FIG3, "h.saddle_node_speed(grid=2**40)"),
    (FIG3, "h.bifurcation_diagram((6.0, 14.0), grid=2**40, seeds=1, gap_samples=0)"),
    (FIG3, "h.return_map(5.0, 0.3, stance='gravity', max_steps=2**63)"),
    (FIG3, "h.return_map(np.full(4, 5.0), 0.3, n_threads=2**31)"),
    (FIG3, "h.return_map(np.full(4, 5.0), 0.3, n_threads=1025)"),
    (RECEIVERS[6], "h.fixed_points(8.26, scan=(4, 4097), grid=1, max_steps=2000)"),
    (RECEIVERS[6], "h.fixed_points(8.26, scan=2**40, grid=1)"),
    (RECEIVERS[6], "h.fixed_points(8.26, grid=2**40, scan=0)"),
    (RECEIVERS[6], "h.fixed_points(8.26, guess=np.broadcast_to(0.3, (2**40, 3)), scan=0, grid=1)"),
    (RECEIVERS[6], "h.return_map(5.0, 0.3, np.broadcast_to(0.0, (2**40,)), 0.0)"),
    (None, "sheet(LinearSpring, 1.25, (0.3, 20.0), np.broadcast_to(0.1, (2**40,)))"),
    (
        None,
        "CustomSpring('k/2*(eta0-eta)^2', k=100.0).potential(np.broadcast_to(1.0, (2**40,)), "
        "eta0=1.5)",
    ),
]


def huge_recipes() -> list[list[dict[str, Any]]]:
    out = []
    for recv, call in HUGE:
        steps = [hopper_step(recv)] if recv else []
        steps.append(follow(call.split("(")[0].replace("h.", "Hopper."), call, "none", valid=False))
        out.append(steps)
    return out


# =============================================================================== the tests


def each(make: Any, names: list[str], n: int) -> list[tuple[st.SearchStrategy[Any], int]]:
    return [(make(name), n) for name in names]


FAMILIES: dict[str, list[tuple[st.SearchStrategy[Any], int]]] = {
    "maps": [
        (map_call("sweep_angle", "finite", {"derivative": BOOL, **BATCH}), 150),
        (map_call("turning_point", "finite", BATCH), 80),
        (map_call("stance_map", "map", MAP_KW), 180),
        (map_call("return_map", "map", MAP_KW), 350),
        (energy_call(), 80),
    ],
    "agreement": each(agreement, ["sweep_angle", "turning_point", "stance_map", "return_map"], 60),
    "searches": [
        *each(search_call, ["fixed_points", "periodic_orbits"], 120),
        *each(search_call, ["saddle_node_speed", "gap_onset_speed"], 60),
        *each(search_call, ["natural_speed"], 40),
    ],
    "sweeps": each(sweep_call, ["basins", "lyapunov", "orbit_diagram"], 120),
    "continuation": each(continuation_call, ["branch", "bifurcation_diagram", "sheet"], 60),
    "hoppers": [
        (hopper_recipe(), 350),
        (replace_recipe(), 80),
        (simulate_recipe(), 120),
        *each(groups_recipe, ["from_groups", "groups", "touchdown_range"], 40),
    ],
    "springs": [(spring_recipe(), 600)],
    "plots": each(plot_recipe, PLOTS, 8),
    "cli": each(
        cli_recipe, ["map", "fixed-points", "lyapunov", "bifurcation", "reproduce", "other"], 80
    ),
}


_DRAWN: dict[str, list[Any]] = {}


def recipes_of(family: str) -> list[Any]:
    """The family's recipes, drawn once per session."""
    if family not in _DRAWN:
        _DRAWN[family] = [r for strategy, n in FAMILIES[family] for r in draw(strategy, n)]
    return _DRAWN[family]


@pytest.mark.parametrize("family", list(FAMILIES))
def test_hostile_input_keeps_the_promise(pool, family):
    verdict(pool, family, recipes_of(family))


def test_impossible_sizes_are_refused_quickly(pool):
    verdict(pool, "huge sizes", huge_recipes())


# fmt: off
CONSOLE_CASES = [
    ["lyapunov", "--v-range", "1", "2", "inf"],
    ["lyapunov", "--v", "5", "--n-max", "18446744073709551616"],
    ["map", "--v", "nan", "--delta", "0.3"], ["map", "--v-range", "1", "2", "1e15"],
    ["bifurcation", "--range", "inf", "6"], ["map", "--k", "1e999"],
]
# fmt: on


# ``python -m slipfast``: a first look at the map; its errors are usage errors too (exit 2).
MODULE_CASES = [["--v", "inf"], ["--points", "1000000000000"], ["--points", "-5"], ["--k", "nan"]]


def test_the_console_commands_exit_with_a_documented_code(tmp_path):
    deep = tmp_path / "deep.json"
    deep.write_bytes(b"[" * 100000 + b"]" * 100000)
    cases = [*CONSOLE_CASES, ["map", "--hopper", str(deep)], ["map", "--hopper", str(tmp_path)]]
    runs = [("slipfast", "from slipfast.cli import main_exit; main_exit()", a) for a in cases]
    runs += [("python -m slipfast", "import runpy; runpy.run_module('slipfast', run_name="
              "'__main__')", a) for a in MODULE_CASES]  # fmt: skip
    started = [
        (name, argv, subprocess.Popen([sys.executable, "-c", script, *argv], text=True,
                                      stdout=subprocess.PIPE, stderr=subprocess.PIPE))
        for name, script, argv in runs
    ]  # fmt: skip
    problems = []
    for name, argv, proc in started:
        try:
            out, err = proc.communicate(timeout=60)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.communicate()
            problems.append(f"{name} {' '.join(argv)}: no exit within 60 s")
            continue
        if proc.returncode < 0:
            problem = f"killed by signal {-proc.returncode}"
        else:
            problem = fuzz_support.judge_cli(proc.returncode, out, err)
        if problem:
            problems.append(f"{name} {' '.join(argv)}: {problem}")
    assert not problems, "\n".join(problems)


def _all_entry_points() -> set[str]:
    import inspect

    import slipfast.plot
    from slipfast import Hopper

    names = {
        f"Hopper.{n}"
        for n, v in vars(Hopper).items()
        if not n.startswith("_") and (inspect.isfunction(v) or isinstance(v, classmethod))
    }
    names |= {f"plot.{n}" for n in slipfast.plot.__all__}
    names |= {
        "Hopper",
        "LinearSpring",
        "AirSpring",
        "AirSpringLLS",
        "CustomSpring",
        "CustomSpring.from_callables",
        "sheet",
        "Groups.hopper",
        "Hopper.touchdown_range",
    }
    names |= {f"Spring.{n}" for n in ("potential", "dpotential", "d2potential")}
    names |= {f"cli {c}" for c in ("map", "fixed-points", "lyapunov", "bifurcation", "reproduce")}
    return names


def test_every_entry_point_is_fuzzed():
    """A new public method must get a fuzz strategy: the recipes drawn cover every one."""
    covered = set()
    for family in FAMILIES:
        for recipe in recipes_of(family):
            for step in recipe:
                covered.add(step.get("entry", ""))
                for name in re.findall(r"\bh\.(\w+)", step.get("callee", "")):
                    covered.add(f"Hopper.{name}")
    missing = sorted(_all_entry_points() - covered)
    assert not missing, f"no fuzz strategy draws {missing}"


# =============================================================================== the harness itself


def test_the_harness_reports_crashes_hangs_and_broken_results():
    """The worker's watch and checks catch what they are for (on purpose-built recipes)."""
    worker = Worker()
    try:
        aborted = worker.run([follow("abort", "__import__('os').abort()", "none")])
        assert aborted["kind"] == "crash" and "signal 6" in aborted["violation"], aborted
        hung = worker.run([follow("sleep", "time.sleep(30)", "none")], timeout=1.0)
        assert hung["kind"] == "hang", hung
        bad = "MapResult(math.nan, 0.3, Status.OK, 5.0, 0.3, 0.1)"
        broken = worker.run([follow("map", bad, "map")])
        assert broken["kind"] == "result" and "not finite" in broken["violation"], broken
        code = "np.array([9], dtype=np.int8)"
        odd = f"MapResult(np.array([1.0]), np.array([0.3]), {code}, *[np.array([1.0])] * 3)"
        assert "outside slipfast.Status" in worker.run([follow("m", odd, "map")])["violation"]
        ok = worker.run([hopper_step(FIG3), follow("map", "h.return_map(5.0, 0.3)", "map")])
        assert ok.get("ok") is True, ok
    finally:
        worker.stop()


def test_the_judging_rules():
    import slipfast

    judge = fuzz_support.judge
    assert judge(slipfast.InvalidParameterError("v must be > 0"), {}) is None
    assert judge(slipfast.IntegrationError("max_steps"), {}) is None
    assert judge(TypeError("v must be a real number"), {}) is None
    assert judge(TypeError("v must be a real number"), {"valid": True})
    assert judge(ValueError("v, delta do not broadcast together"), {})
    wrapped = ValueError("the spring's V failed at eta = 1.5")
    wrapped.__cause__ = ZeroDivisionError()
    assert judge(wrapped, {}) is None
    assert judge(MemoryError(), {})
    assert judge(OverflowError("int too big to convert"), {})
    assert judge(RuntimeError("internal error in slipfast's core (please report it)"), {})
    cli = fuzz_support.judge_cli
    assert cli(0, "table", "") is None
    assert cli(2, "", "slipfast map: v must be > 0\n") is None
    assert cli(2, "", "usage: slipfast map [-h]\n       [--v V]\nslipfast map: error: x\n") is None
    assert cli(2, "", "slipfast map: expression: bad at 3: k*\n    ^\n")
    assert cli(1, "", "Traceback (most recent call last):\n  ...\nOverflowError: x\n")
    assert cli(-11, "", "")
    assert cli(0, "v delta status\n5 nan OK\n", "")
