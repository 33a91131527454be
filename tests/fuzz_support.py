"""The child side of ``test_fuzz.py``: a worker that runs hostile calls and judges them.

Run as ``python fuzz_support.py``. It reads one JSON request per line on stdin and answers one
JSON line per request on the file descriptor that was its stdout when it started (its own fd 1
then goes to /dev/null, so that a print from a fuzzed callable or the core cannot corrupt the
protocol). A request is a *recipe*: a list of steps, each ``bind = callee(*args, **kwargs)``
written as Python source, evaluated in the namespace of :data:`PREAMBLE` (so that the source of
the steps is the reproducer). Each step's result is checked by its ``check``; an exception is
judged by :func:`judge`. The answer says, for the first step that did not return normally or
whose result broke a promise, what happened.

Nothing here imports pytest or hypothesis: the parent generates the recipes, watches this
process (a crash or a hang is its business) and minimises the violations.
"""

from __future__ import annotations

import contextlib
import io
import json
import math
import os
import pickle
import re
import sys
import tempfile
import time
import traceback
import warnings
from pathlib import Path
from typing import Any

import numpy as np

# What every reproducer assumes (printed with it).
PREAMBLE = (
    "import decimal, fractions, functools, math, time; import numpy as np; import slipfast; "
    "from slipfast import *"
)

# Documented statuses; an answer outside these is a violation.
STATUS_CODES: frozenset[int] = frozenset()

SPRING_FAILURE = re.compile(r"^the spring's (V|dV|d2V) failed at eta = ")


class Violation(Exception):
    """A broken promise found in a result (not an exception the call raised)."""


def namespace() -> dict[str, Any]:
    ns: dict[str, Any] = {}
    exec(PREAMBLE, ns)
    return ns


# ------------------------------------------------------------------------------ judging errors


def judge(err: BaseException, step: dict[str, Any]) -> str | None:
    """None if raising ``err`` keeps the API's promises, else what is wrong with it."""
    import slipfast

    if isinstance(err, slipfast.InvalidParameterError | slipfast.IntegrationError):
        return None
    msg = str(err)
    if isinstance(err, TypeError) and type(err).__module__ == "builtins":
        # A wrong type may be refused with any TypeError; valid arguments must not meet one.
        if step.get("valid"):
            return "a TypeError for valid arguments"
        return None
    if type(err) is ValueError and SPRING_FAILURE.match(msg) and err.__cause__ is not None:
        # Documented by CustomSpring.from_callables: the function's own error, wrapped.
        return None
    if isinstance(err, ValueError):
        return "a ValueError that is not an InvalidParameterError"
    if isinstance(err, MemoryError):
        return "a MemoryError: the size should be refused before allocating"
    if isinstance(err, RuntimeError) and "internal error" in msg:
        return "an internal error (a caught panic of the core)"
    if type(err).__module__ == "pyo3_runtime":
        return "a pyo3 PanicException"
    return f"an undocumented {type(err).__name__}"


# ------------------------------------------------------------------------------ checking results


def _finite(name: str, x: Any) -> None:
    a = np.asarray(x)
    if a.dtype.kind in "fc" and not np.all(np.isfinite(a)):
        raise Violation(f"{name} is not finite: {_short(a)}")


def _short(a: Any) -> str:
    text = np.array2string(np.asarray(a), threshold=6, precision=6)
    return text if len(text) < 160 else text[:157] + "..."


def _codes(name: str, status: Any) -> Any:
    """The status codes as an int array, checked to be documented ones."""
    from slipfast import Status

    if isinstance(status, np.ndarray):
        if status.dtype != np.int8:
            raise Violation(f"{name} has dtype {status.dtype}, not int8")
        codes = status.astype(np.int64)
    elif isinstance(status, Status):
        codes = np.asarray(int(status))
    else:
        raise Violation(f"{name} is a {type(status).__name__}, not a Status")
    bad = sorted({int(c) for c in np.ravel(codes)} - STATUS_CODES)
    if bad:
        raise Violation(f"{name} has codes outside slipfast.Status: {bad}")
    return codes


def _walk_finite(name: str, obj: Any, depth: int = 0) -> None:
    """Every float in a result's tree of dataclasses, lists, tuples and arrays is finite."""
    import dataclasses

    if depth > 6:
        return
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        for f in dataclasses.fields(obj):
            if f.name != "attrs":
                _walk_finite(f"{name}.{f.name}", getattr(obj, f.name), depth + 1)
    elif isinstance(obj, list | tuple):
        for i, x in enumerate(obj[:64]):
            _walk_finite(f"{name}[{i}]", x, depth + 1)
    elif isinstance(obj, float | np.ndarray | np.floating | complex):
        _finite(name, obj)


def check_map(result: Any, step: dict[str, Any], ctx: dict[str, Any]) -> None:
    """MapResult / StanceResult: documented codes, OK points finite, others NaN."""
    from slipfast import MapResult, Status

    codes = _codes("status", result.status)
    ok = codes == int(Status.OK)
    fields = [f for f in vars(type(result)).get("__dataclass_fields__", {}) if f != "status"]
    for name in fields:
        value = getattr(result, name)
        if value is None:
            continue
        a = np.asarray(value)
        if a.dtype.kind not in "fc":
            continue
        if name == "jacobian":
            a = a.reshape((*np.shape(codes), -1)) if a.size else a.reshape((*np.shape(codes), 0))
        elif a.shape != np.shape(codes):
            raise Violation(f"{name} has shape {a.shape}, status {np.shape(codes)}")
        sel = a[ok] if np.ndim(codes) else (a if bool(ok) else a.ravel()[:0])
        if np.any(~np.isfinite(sel)):
            raise Violation(f"{name} is not finite where the status is OK: {_short(a)}")
    if isinstance(result, MapResult):
        for name in ("v", "delta"):
            a = np.asarray(getattr(result, name))
            bad = ~ok & ~np.isnan(a)
            if np.any(bad):
                raise Violation(f"{name} is not NaN where the status is not OK: {_short(a)}")
        result.eigenvalues  # noqa: B018 (documented properties must work)
        _codes("liftoff.status", result.liftoff.status)
    result.ok  # noqa: B018


def _nan_inputs(step: dict[str, Any], ctx: dict[str, Any]) -> Any:
    """Where a sweep angle's or turning point's inputs (v, delta) are NaN, broadcast; or None.

    Those points are NaN by documentation (the maps give them ``Status.NAN_INPUT``).
    """
    args = step.get("args", [])
    if step.get("entry") not in ("Hopper.sweep_angle", "Hopper.turning_point") or len(args) < 2:
        return None
    ns = ctx.get("ns", {})
    v, d = (np.asarray(eval(compile(a, "<fuzz-argument>", "eval"), ns), float) for a in args[:2])
    return np.isnan(v) | np.isnan(d)


def check_finite(result: Any, step: dict[str, Any], ctx: dict[str, Any]) -> None:
    """A value without a status (a sweep angle, an energy): finite, but NaN for NaN inputs."""
    nan_in = _nan_inputs(step, ctx)
    for i, x in enumerate(result if isinstance(result, tuple) else (result,)):
        if not isinstance(x, float | np.ndarray):
            raise Violation(f"result[{i}] is a {type(x).__name__}")
        if nan_in is not None and np.any(nan_in):
            a = np.broadcast_to(np.asarray(x), np.broadcast_shapes(np.shape(x), nan_in.shape))
            mask = np.broadcast_to(nan_in, a.shape)
            if not np.all(np.isnan(a[mask])):
                raise Violation(f"result[{i}] is not NaN for a NaN input: {_short(x)}")
            x = a[~mask]
        _finite(f"result[{i}]", x)


def check_fixed(result: Any, step: dict[str, Any], ctx: dict[str, Any]) -> None:
    from slipfast import FixedPoints

    _walk_finite("gaits", result)
    len(result)
    result.stable  # noqa: B018
    if isinstance(result, FixedPoints):
        beta = ctx["hopper"].beta if ctx.get("hopper") is not None else math.pi / 2
        d = result.delta
        if np.any((d <= 0) | (d >= beta)) or np.any(np.diff(d) < 0):
            raise Violation(f"delta is not increasing in (0, beta): {_short(d)}")
    else:
        if np.any(np.abs(result.theta) > math.pi):
            raise Violation(f"theta is outside (-pi, pi]: {_short(result.theta)}")
        result.states  # noqa: B018
        for i in range(min(len(result), 2)):
            result.orbit(i)


def check_orbits(result: Any, step: dict[str, Any], ctx: dict[str, Any]) -> None:
    if not isinstance(result, list):
        raise Violation(f"a {type(result).__name__}, not a list")
    _walk_finite("orbits", result)
    for o in result:
        o.period  # noqa: B018
        o.stable  # noqa: B018


def check_speed(result: Any, step: dict[str, Any], ctx: dict[str, Any]) -> None:
    if result is not None and not (isinstance(result, float) and math.isfinite(result)):
        raise Violation(f"a speed search gave {result!r}")


def check_positive(result: Any, step: dict[str, Any], ctx: dict[str, Any]) -> None:
    if not (isinstance(result, float) and math.isfinite(result) and result > 0):
        raise Violation(f"gave {result!r}, not a finite positive float")


def check_basins(result: Any, step: dict[str, Any], ctx: dict[str, Any]) -> None:
    codes = _codes("status", result.status)
    period = np.asarray(result.period)
    delta = np.asarray(result.delta)
    for name in ("period", "strides", "delta"):
        if np.shape(getattr(result, name)) != np.shape(codes):
            raise Violation(f"{name} has shape {np.shape(getattr(result, name))}")
    if np.any(~np.isfinite(delta[period > 0])) or np.any(~np.isnan(delta[period == 0])):
        raise Violation(f"delta is not finite exactly where a start settled: {_short(delta)}")
    result.settled  # noqa: B018
    result.undecided  # noqa: B018
    result.to_dataset()


def check_lyapunov(result: Any, step: dict[str, Any], ctx: dict[str, Any]) -> None:
    from slipfast import Status

    codes = _codes("status", result.status)
    exp = np.asarray(result.exponent)
    if exp.shape != np.shape(codes):
        raise Violation(f"exponent has shape {exp.shape}, status {np.shape(codes)}")
    ok = codes == int(Status.OK)
    if np.any(~np.isfinite(exp[ok] if exp.ndim else (exp if bool(ok) else exp.ravel()[:0]))):
        raise Violation(f"exponent is not finite where the status is OK: {_short(exp)}")
    result.chaotic  # noqa: B018
    result.to_dataset()


def check_orbit_diagram(result: Any, step: dict[str, Any], ctx: dict[str, Any]) -> None:
    from slipfast import Status

    codes = _codes("status", result.status)
    pts = np.asarray(result.points)
    if pts.shape[:1] != codes.shape:
        raise Violation(f"points have shape {pts.shape}, status {codes.shape}")
    if np.any(~np.isfinite(pts[codes == int(Status.OK)])):
        raise Violation(f"points are not finite where the status is OK: {_short(pts)}")
    result.scatter()
    result.to_dataset()


def check_tree(result: Any, step: dict[str, Any], ctx: dict[str, Any]) -> None:
    """Branches, diagrams, sheets, groups: every float finite, their methods working."""
    from slipfast import Status

    _walk_finite("result", result)
    for end in getattr(result, "ends", ()):
        _codes("ends.status", end.status)
    for name in ("bifurcations", "saddle_nodes", "period_doublings", "stable"):
        if hasattr(result, name):
            getattr(result, name)
    if hasattr(result, "to_dataset"):
        result.to_dataset()
    if hasattr(result, "points") and callable(result.points):
        result.points()
    del Status


def check_simulate(result: Any, step: dict[str, Any], ctx: dict[str, Any]) -> None:
    _codes("status", result.status)
    for part in ("samples", "events"):
        s = getattr(result, part)
        for name in ("t", "x", "y", "theta", "vx", "vy", "omega"):
            _finite(f"{part}.{name}", getattr(s, name))
    for name in ("touchdown_v", "touchdown_delta", "touchdown_theta", "touchdown_omega"):
        _finite(name, getattr(result, name))
    result.strides  # noqa: B018


def check_groups(result: Any, step: dict[str, Any], ctx: dict[str, Any]) -> None:
    if result is None:
        return
    for name in ("stiffness", "g", "beta", "d", "v0"):
        _finite(f"groups.{name}", float(getattr(result, name)))


def check_hopper(result: Any, step: dict[str, Any], ctx: dict[str, Any]) -> None:
    """A hopper or spring law: repr, hash, equality, pickling (formula laws) work."""
    if result is None:
        return
    from slipfast import AirSpring, AirSpringLLS, CustomSpring, Hopper, LinearSpring

    ctx["hopper"] = result if isinstance(result, Hopper) else ctx.get("hopper")
    repr(result)
    hash(result)
    if result != result:
        raise Violation("not equal to itself")
    law = result.spring if isinstance(result, Hopper) else result
    if type(law) in (LinearSpring, AirSpring, AirSpringLLS, CustomSpring):
        again = pickle.loads(pickle.dumps(result))
        if again != result:
            raise Violation(f"does not survive pickling: {again!r}")
    if isinstance(result, Hopper):
        _finite("touchdown_range", np.array(result.touchdown_range))


def check_potential(result: Any, step: dict[str, Any], ctx: dict[str, Any]) -> None:
    if not isinstance(result, float | np.ndarray):
        raise Violation(f"a {type(result).__name__}, not a float or an array")


def check_plot(result: Any, step: dict[str, Any], ctx: dict[str, Any]) -> None:
    import matplotlib.pyplot as plt

    plt.close("all")


def _same(name: str, a: Any, b: Any) -> None:
    """``a`` and ``b`` are the same values (NaN where NaN), of the same shape."""
    import dataclasses

    if dataclasses.is_dataclass(a):
        for f in dataclasses.fields(a):
            if f.name not in ("attrs", "inputs"):
                _same(f"{name}.{f.name}", getattr(a, f.name), getattr(b, f.name))
        return
    if isinstance(a, tuple):
        for i, (x, y) in enumerate(zip(a, b, strict=True)):
            _same(f"{name}[{i}]", x, y)
        return
    x, y = np.asarray(a), np.asarray(b)
    if x is None or y is None or x.shape != y.shape:
        raise Violation(f"{name}: {_short(x)} vs {_short(y)}")
    if x.dtype.kind in "fc":
        equal = np.array_equal(x, y, equal_nan=True)
    else:
        equal = np.array_equal(x, y)
    if not equal:
        raise Violation(f"{name} differs: {_short(x)} vs {_short(y)}")


def _point(result: Any, i: int) -> Any:
    """Point ``i`` of a batch result, as the scalar call would give it."""
    import dataclasses

    if dataclasses.is_dataclass(result):
        values = {}
        for f in dataclasses.fields(result):
            x = getattr(result, f.name)
            values[f.name] = None if x is None else np.asarray(x)[i]
        return values
    if isinstance(result, tuple):
        return tuple(np.asarray(x)[i] for x in result)
    return np.asarray(result)[i]


def check_agree(result: Any, step: dict[str, Any], ctx: dict[str, Any]) -> None:
    """One thread, two threads and point by point: the same numbers, bit for bit."""
    one, two, points = result
    _same("n_threads=1 vs 2", one, two)
    for i, p in enumerate(points):
        got = _point(one, i)
        if isinstance(got, dict):
            for name, value in got.items():
                alone = getattr(p, name)
                if value is None or alone is None:
                    if (value is None) != (alone is None):
                        raise Violation(f"point {i}: {name} is given by one path only")
                    continue
                if name == "status":
                    value, alone = int(value), int(alone)
                _same(f"point {i} batch vs alone: {name}", value, alone)
        else:
            _same(f"point {i} batch vs alone", got, p)
    nan_inputs = step.get("nan_inputs", [])
    for i, r in enumerate((one, *points)):
        if hasattr(r, "status"):
            check_map(r, step, ctx)
        elif i == 0:
            keep = np.ones(np.shape(r if not isinstance(r, tuple) else r[0]), dtype=bool)
            keep[nan_inputs] = False
            parts = r if isinstance(r, tuple) else (r,)
            check_finite(tuple(np.asarray(x)[keep] for x in parts), step, ctx)
            for x in parts:
                if not np.all(np.isnan(np.asarray(x)[~keep])):
                    raise Violation(f"a NaN input did not give NaN: {_short(x)}")
        elif i - 1 not in nan_inputs:
            check_finite(r, step, ctx)


CHECKS = {
    "map": check_map,
    "finite": check_finite,
    "fixed": check_fixed,
    "orbits": check_orbits,
    "speed": check_speed,
    "positive": check_positive,
    "basins": check_basins,
    "lyapunov": check_lyapunov,
    "orbit_diagram": check_orbit_diagram,
    "tree": check_tree,
    "simulate": check_simulate,
    "groups": check_groups,
    "hopper": check_hopper,
    "potential": check_potential,
    "plot": check_plot,
    "agree": check_agree,
    "none": lambda result, step, ctx: None,
}


# ------------------------------------------------------------------------------ the CLI


def run_cli(step: dict[str, Any]) -> str | None:
    """Run ``slipfast.cli.main`` in-process on the step's argv; None if its outcome is allowed."""
    from slipfast import cli

    with tempfile.TemporaryDirectory() as tmp:
        argv = []
        for arg in step["argv"]:
            for name, (suffix, content) in step.get("files", {}).items():
                if "{" + name + "}" in arg:
                    path = Path(tmp) / f"{name}{suffix}"
                    if content == "DIRECTORY":
                        path.mkdir()
                    elif content != "MISSING":
                        path.write_bytes(eval(content, {}))
                    arg = arg.replace("{" + name + "}", str(path))
            argv.append(arg)
        out, err = io.StringIO(), io.StringIO()
        try:
            with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
                code = cli.main(argv)
        except SystemExit as e:
            code = e.code if isinstance(e.code, int) else 1 if e.code else 0
        except BaseException as e:  # an uncaught error: the command would print a traceback
            return f"a traceback: {type(e).__name__} | {_one_line(str(e))}"
    return judge_cli(code, out.getvalue(), err.getvalue())


def judge_cli(code: int, out: str, err: str) -> str | None:
    """The CLI's promises: exit 0 to 3, a one-line message for 1 and 2, no traceback.

    The answer is the broken promise, then `` | `` and what was seen.
    """
    if "Traceback" in err:
        last = err.strip().splitlines()[-1] if err.strip() else ""
        return f"exit {code} with a traceback | {_one_line(last)}"
    if code not in (0, 1, 2, 3):
        return f"exit code {code} | {_one_line(err[-300:])}"
    if code in (1, 2):
        lines = err.splitlines()
        # argparse's own errors come after its usage block ("usage:" and indented lines).
        if lines and lines[0].startswith("usage:"):
            lines = lines[1:]
            while lines and lines[0].startswith(" "):
                lines = lines[1:]
        if len(lines) != 1:
            return f"exit {code} with a message of {len(lines)} lines | {_one_line(err[:300])}"
    if code == 0 and "nan" in out.lower() and "OK" in out:
        # The table's OK rows must be numbers.
        for row in out.splitlines():
            cells = row.replace(",", " ").split()
            bad = any(c.lower() in ("nan", "inf", "-inf") for c in cells)
            if cells and cells[-1] == "OK" and bad:
                return f"an OK row with a non-finite number | {row.strip()[:200]}"
    return None


def _one_line(text: str) -> str:
    """``text`` on one line, shortened, printable (a lone surrogate escaped)."""
    return " ".join(text.encode("utf-8", "backslashreplace").decode().split())[:300]


# ------------------------------------------------------------------------------ running recipes


def source(step: dict[str, Any]) -> str:
    """The step as a line of Python."""
    if step.get("cli"):
        files = step.get("files", {})
        made = "; ".join(
            f"{n}{s}: {c if len(c) < 120 else c[:117] + '...'}" for n, (s, c) in files.items()
        )
        call = f"slipfast.cli.main({step['argv']!r})"
        return f"{call}  # files: {made}" if made else call
    kwargs = step.get("kwargs", {}).items()
    args = [*step.get("args", []), *(f"**{v}" if k == "**" else f"{k}={v}" for k, v in kwargs)]
    expr = step["callee"] if step.get("attribute") else f"{step['callee']}({', '.join(args)})"
    return f"{step['bind']} = {expr}" if step.get("bind") else expr


def run_recipe(steps: list[dict[str, Any]]) -> dict[str, Any]:
    """Run the steps; the answer names the first step that broke a promise, if any."""
    ns = namespace()
    ctx: dict[str, Any] = {}
    for i, step in enumerate(steps):
        started = time.perf_counter()
        REPLY.write(json.dumps({"at": i}) + "\n")
        if step.get("cli"):
            problem = run_cli(step)
            if problem:
                what, _, seen = problem.partition(" | ")
                return {"violation": what, "kind": "cli", "step": i, "message": seen}
            continue
        try:
            code = compile(source(step), "<fuzz>", "exec")
        except SyntaxError as err:
            return {"harness": f"the recipe is not Python: {err}: {source(step)[:300]}"}
        bad = _bad_arguments(step, ns)
        if bad:
            return {"harness": bad}
        try:
            exec(code, ns)
        except BaseException as err:
            problem = judge(err, step)
            if problem is None:
                return {
                    "refused": type(err).__name__,
                    "step": i,
                    "message": _one_line(str(err))[:120],
                }
            return {
                "violation": problem,
                "kind": "raised",
                "step": i,
                "error": f"{type(err).__module__}.{type(err).__qualname__}",
                "message": _one_line(str(err)),
                "where": _where(err),
            }
        result = ns.get(step["bind"]) if step.get("bind") else None
        ctx["ns"] = ns
        try:
            CHECKS[step.get("check", "none")](result, step, ctx)
        except Violation as v:
            return {"violation": f"a broken result: {v}", "kind": "result", "step": i}
        except BaseException as err:
            return {
                "violation": f"checking the result raised {type(err).__name__}",
                "kind": "raised",
                "step": i,
                "error": f"{type(err).__module__}.{type(err).__qualname__}",
                "message": _one_line(str(err)),
                "where": _where(err),
            }
        if time.perf_counter() - started > 5.0:
            return {"slow": time.perf_counter() - started, "step": i}
    return {"ok": True}


def _bad_arguments(step: dict[str, Any], ns: dict[str, Any]) -> str | None:
    """Why an argument's own expression fails without slipfast's help (a bad recipe), or None.

    Arguments are evaluated once here and again by the step: they are cheap expressions.
    """
    for src in [*step.get("args", []), *step.get("kwargs", {}).values()]:
        try:
            eval(compile(src, "<fuzz-argument>", "eval"), ns)
        except BaseException as err:
            frames = traceback.extract_tb(err.__traceback__)
            if not any("slipfast" in f.filename for f in frames):
                return f"the argument {src[:200]} fails by itself: {type(err).__name__}: {err}"
    return None


def _where(err: BaseException) -> str:
    """The innermost frame of slipfast's (or numpy's) that the error came through."""
    frames = [f for f in traceback.extract_tb(err.__traceback__) if f.filename != "<fuzz>"]
    if not frames:
        return ""
    f = frames[-1]
    return f"{Path(f.filename).name}:{f.lineno}"


REPLY: Any = sys.stderr


def serve() -> None:
    """Answer requests until stdin closes."""
    global REPLY, STATUS_CODES
    import resource

    limit = int(os.environ.get("FUZZ_MEMORY_LIMIT", "0"))
    if limit:
        resource.setrlimit(resource.RLIMIT_AS, (limit, limit))
    reply = REPLY = os.fdopen(os.dup(1), "w", buffering=1)
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, 1)
    sys.stdout = open(os.devnull, "w")
    warnings.simplefilter("ignore")
    import slipfast

    STATUS_CODES = frozenset(int(s) for s in slipfast.Status)
    import matplotlib

    matplotlib.use("Agg")
    reply.write(json.dumps({"ready": os.getpid()}) + "\n")
    for line in sys.stdin:
        request = json.loads(line)
        try:
            answer = run_recipe(request["steps"])
        except BaseException as err:  # the harness's own bug: say so rather than die
            answer = {"harness": f"{type(err).__name__}: {err}", "trace": traceback.format_exc()}
        answer["id"] = request["id"]
        reply.write(json.dumps(answer) + "\n")


if __name__ == "__main__":
    serve()
