"""Hostile formulas: too long, too deep, or slow to compile (issue 14).

A formula past the core's limits must be refused with an ``InvalidParameterError`` that names
the limit and the position, never crash the interpreter; one within them must compile, bind and
evaluate correctly, quickly. The limits are the core's ``MAX_CHARS`` and ``MAX_DEPTH``. Cases that
used to crash run in a child interpreter, so that a crash fails the test instead of the session.
"""

from __future__ import annotations

import json
import math
import subprocess
import sys

import pytest

from slipfast import CustomSpring, Hopper

MAX_CHARS = 10_000
MAX_DEPTH = 256
TIMEOUT = 120  # seconds: a child that takes this long has hung

CHILD = """
import json, sys
import slipfast
src, params, eta0 = json.loads(sys.stdin.read())
try:
    law = slipfast.CustomSpring(src, **params)
    if eta0 is not None:
        slipfast.Hopper(law, eta0=eta0, beta=1.25)
except slipfast.InvalidParameterError as err:
    print(json.dumps({"refused": str(err), "value_error": isinstance(err, ValueError)}))
else:
    print(json.dumps({"accepted": True}))
"""


def in_child(src: str, params: dict[str, float] | None = None, eta0: float | None = None) -> dict:
    """What building the law (and a hopper, when eta0 is given) does in a fresh interpreter."""
    done = subprocess.run(
        [sys.executable, "-c", CHILD],
        input=json.dumps([src, params or {}, eta0]),
        capture_output=True, text=True, timeout=TIMEOUT, check=False,
    )  # fmt: skip
    assert done.returncode == 0, f"the child died with {done.returncode}: {done.stderr[-2000:]}"
    return json.loads(done.stdout)


def refused(src: str, params: dict[str, float] | None = None, eta0: float | None = None) -> str:
    out = in_child(src, params, eta0)
    assert "refused" in out, f"accepted: {src[:80]}..."
    assert out["value_error"]
    assert "\n" not in out["refused"], "one line"
    return out["refused"]


TOO_LONG = f"longer than {MAX_CHARS} characters"
TOO_DEEP = f"more than {MAX_DEPTH} operations"

# (formula, what is refused, position): the crashes, then the same shapes within the
# length, where the depth is what is refused, at the operation that nests one too many.
HOSTILE = [
    ("(" * 9000 + "eta" + ")" * 9000, TOO_LONG, MAX_CHARS),
    ("+".join(["1"] * 40000) + "+eta", TOO_LONG, MAX_CHARS),
    ("-" * 40000 + "eta", TOO_LONG, MAX_CHARS),
    ("2^" * 40000 + "eta", TOO_LONG, MAX_CHARS),
    # The 257th '+' of a left-to-right sum.
    ("+".join(["1"] * 4000) + "+eta", TOO_DEEP, 2 * (MAX_DEPTH + 1) - 1),
    # Signs, powers and calls apply from the inside out.
    ("-" * 9000 + "eta", TOO_DEEP, 9000 - 1 - MAX_DEPTH),
    ("2^" * 4000 + "eta", TOO_DEEP, 2 * (4000 - 1 - MAX_DEPTH) + 1),
    ("sqrt(" * 1500 + "eta" + ")" * 1500, TOO_DEEP, 5 * (1500 - 1 - MAX_DEPTH)),
    ("(1+" * 2000 + "eta" + ")" * 2000, TOO_DEEP, 3 * (2000 - 1 - MAX_DEPTH) + 2),
    ("if(eta<1," * 700 + "eta" + ",0)" * 700, TOO_DEEP, 9 * (700 - 1 - MAX_DEPTH)),
]


@pytest.mark.parametrize(("src", "limit", "position"), HOSTILE, ids=lambda x: str(x)[:12])
def test_hostile_formulas_are_refused_with_the_limit_and_the_position(src, limit, position):
    message = refused(src)
    assert limit in message, message
    assert f"at position {position}" in message, message


def test_a_long_subtraction_chain_is_refused_not_crashed():
    # k/2 s² − 0 − ... − 0 with 3000 terms took 46 s and then crashed the interpreter.
    message = refused("k/2*(eta0-eta)^2" + "-0" * 3000, {"k": 100.0}, eta0=1.5)
    assert TOO_DEEP in message and f"at position {16 + 2 * (MAX_DEPTH - 3)}" in message, message


def cli(*argv: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "slipfast.cli", *argv],
        capture_output=True, text=True, timeout=TIMEOUT, check=False,
    )  # fmt: skip


@pytest.mark.parametrize(
    ("src", "limit"),
    [
        ("(" * 9000 + "eta" + ")" * 9000, TOO_LONG),
        ("+".join(["1"] * 4000) + "+eta", TOO_DEEP),
    ],
    ids=["long", "deep"],
)
def test_the_cli_refuses_a_hostile_formula_as_a_usage_error(src, limit):
    done = cli("map", "--v", "5", "--delta", "0.3", "--spring", "custom", "--expression", src)
    assert done.returncode == 2, (done.returncode, done.stderr[-2000:])
    lines = done.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("slipfast map: "), done.stderr[:2000]
    assert limit in lines[0] and "at position" in lines[0]
    assert "Traceback" not in done.stderr and done.stdout == ""


def python_value(src: str, eta: float, eta0: float, **params: float) -> float:
    """The formula evaluated by Python itself (its ``**`` binds like the formula's ``^``)."""
    names = {"eta": eta, "eta0": eta0, "sqrt": math.sqrt, "abs": abs, **params}
    return eval(src.replace("^", "**"), {"__builtins__": {}}, names)


def signs(n: int) -> str:
    return "-" * (n - 2) + "(eta0-eta)^2"


def powers(n: int) -> str:
    return "(eta0-eta)^2" + "^1" * (n - 1)


def terms(n: int) -> str:
    return "+".join(f"{i % 7 + 1}e-1*(eta0-eta)^2" for i in range(n - 2))


def differences(n: int) -> str:
    return "k/2*(eta0-eta)^2" + "-0" * (n - 3)


@pytest.mark.parametrize("make", [signs, powers, terms, differences])
def test_the_deepest_formulas_work_and_evaluate_like_python(make):
    for n, ok in [(MAX_DEPTH, True), (MAX_DEPTH + 1, False)]:
        src = make(n)
        if not ok:
            assert TOO_DEEP in refused(src, {"k": 3.0} if "k" in src else {})
            continue
        params = {"k": 3.0} if "k" in src else {}
        law = CustomSpring(src, **params)
        hopper = Hopper(law, eta0=1.5, beta=1.25)
        for eta in (0.1, 0.77, 1.2, 1.5 - 1e-6):
            want = python_value(src, eta, 1.5, **params)
            assert math.isclose(law.potential(eta, eta0=1.5), want, rel_tol=1e-12, abs_tol=1e-300)
        if law.potential(1.0, eta0=1.5) > 0:
            assert math.isfinite(hopper.sweep_angle(5.0, 0.1))


def test_calls_and_parentheses_nested_to_the_limits_evaluate_like_python():
    # Python itself cannot read these (it nests 200 parentheses at most): apply the functions.
    inner = "(eta0-eta)^2-(eta0-eta)*0.1"
    law = CustomSpring("abs(" * (MAX_DEPTH - 3) + inner + ")" * (MAX_DEPTH - 3))
    for eta in (0.2, 1.45):
        value = python_value(inner, eta, 1.5)
        for _ in range(MAX_DEPTH - 3):
            value = abs(value)
        assert math.isclose(law.potential(eta, eta0=1.5), value, rel_tol=1e-15)
    n = (MAX_CHARS - 12) // 2
    law = CustomSpring("(" * n + "(eta0-eta)^2" + ")" * n)
    assert math.isclose(law.potential(1.0, eta0=1.5), 0.25, rel_tol=1e-15)


def test_the_longest_formula_works_and_one_more_character_is_refused():
    # Terms written with many digits, grouped within the depth, padded to the limit.
    term = "+1.000000000000000000000000000000000000001e-3*(eta0-eta)^2"
    src = "k/2*(eta0-eta)^2"
    while len(src) + len(term) <= MAX_CHARS:
        src += term
    src += " " * (MAX_CHARS - len(src))
    assert len(src) == MAX_CHARS
    law = CustomSpring(src, k=100.0)
    Hopper(law, eta0=1.5, beta=1.25)
    for eta in (0.3, 1.0, 1.4999):
        want = python_value(src, eta, 1.5, k=100.0)
        assert math.isclose(law.potential(eta, eta0=1.5), want, rel_tol=1e-13)
    message = refused(src + "+")
    assert TOO_LONG in message and f"at position {MAX_CHARS}" in message


SQUARES = "+".join(["(eta0-eta)^2"] * 100)
ONES = "+".join(["1"] * 100)
LARGEST = [
    # Groups of 100 terms keep within the depth. Each group a difference from rest length of a
    # 100-term sum (100 operations, shared by the groups).
    "(eta0-eta)^2" + f"+(({SQUARES})-0-0-0)" * 7,
    # A hundred differences from rest length, each its own subtape.
    "(eta0-eta)^2+(" + "+".join(["(1/eta-1/eta0)^2"] * 100) + ")",
    # Folded constants as far as the length goes.
    "(eta0-eta)^2" + f"+(({ONES})*(eta0-eta)^2)" * 46,
    # The subtraction chain of the issue, as deep as allowed.
    "k/2*(eta0-eta)^2" + "-0" * (MAX_DEPTH - 3),
]


@pytest.mark.parametrize("src", LARGEST, ids=["groups", "differences", "constants", "chain"])
def test_the_largest_formulas_compile_and_bind(src):
    assert len(src) <= MAX_CHARS
    params = {"k": 100.0} if "k" in src else {}
    assert in_child(src, params, eta0=1.5) == {"accepted": True}
    law = CustomSpring(src, **params)
    Hopper(law, eta0=1.5, beta=1.25)
    want = python_value(src, 1.0, 1.5, **params)
    assert math.isclose(law.potential(1.0, eta0=1.5), want, rel_tol=1e-12)
