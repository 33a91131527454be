"""User-defined spring laws: formulas (`CustomSpring`) and Python functions (`CallableSpring`).

A formula equal to a built-in law must reproduce the built-in's maps to rounding error; its
derivatives must match finite differences; bad laws must be refused with the reason.
"""

from __future__ import annotations

import json
import math
import pickle
import re
import threading

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

import slipfast
from helpers import inside
from slipfast import CustomSpring, Hopper, InvalidParameterError, Status
from slipfast.cli import main

FORMULAS = {
    "linear": ("k/2*(eta-eta0)^2", "k", slipfast.LinearSpring),
    "air": ("c/2*(1/eta^2 - 1/eta0^2)", "c", slipfast.AirSpring),
    "air_lls": ("c/2*(1/eta - 1/eta0)^2", "c", slipfast.AirSpringLLS),
}


def pair(law: str, p: float, **kw):
    src, name, cls = FORMULAS[law]
    return Hopper(cls(p), **kw), Hopper(CustomSpring(src, **{name: p}), **kw)


@st.composite
def hoppers(draw):
    law = draw(st.sampled_from(sorted(FORMULAS)))
    p = draw(st.floats(0.5, 3000.0))
    m = draw(st.floats(0.5, 5.0))
    eta0 = draw(st.floats(0.5, 2.0))
    beta = draw(st.floats(0.3, 1.45))
    return law, p, {"m": m, "eta0": eta0, "beta": beta}


def kinetic_factor_at_zero(law: str, p: float, kw: dict, v: float) -> float:
    """1 − k η0²/(m v²) for the linear law (its change of type, where the generic form of a
    formula law loses the digits the built-in's special form keeps); 1 otherwise."""
    if law != "linear":
        return 1.0
    return 1.0 - p * kw["eta0"] ** 2 / (kw["m"] * v * v)


@settings(max_examples=60, deadline=None)
@given(hoppers(), st.floats(0.5, 20.0), st.lists(st.floats(0.01, 0.99), min_size=8, max_size=8))
def test_formulas_equal_to_built_ins_give_the_same_gravity_free_maps(case, vfac, fracs):
    law, p, kw = case
    builtin, formula = pair(law, p, **kw)
    v = vfac * builtin.natural_speed()
    assume(abs(kinetic_factor_at_zero(law, p, kw, v)) > 0.05)
    delta = np.array([inside(kw["beta"], f) for f in fracs])
    a = builtin.return_map(v, delta, derivative=True, n_threads=1)
    b = formula.return_map(v, delta, derivative=True, n_threads=1)
    np.testing.assert_array_equal(a.status, b.status)
    ok = a.status == Status.OK
    np.testing.assert_allclose(b.sweep, a.sweep, rtol=0, atol=2e-13)
    np.testing.assert_allclose(b.delta[ok], a.delta[ok], rtol=0, atol=5e-13)
    np.testing.assert_allclose(b.ddelta[ok], a.ddelta[ok], rtol=1e-10, atol=1e-11)


@settings(max_examples=25, deadline=None)
@given(hoppers(), st.floats(0.8, 8.0), st.floats(0.05, 0.95))
def test_formulas_equal_to_built_ins_give_the_same_exact_maps(case, vfac, frac):
    law, p, kw = case
    builtin, formula = pair(law, p, g=9.81, **kw)
    v = vfac * builtin.natural_speed()
    delta = inside(kw["beta"], frac)
    opts = {"stance": "gravity", "derivative": True}
    try:
        a = builtin.return_map(v, delta, **opts)
    except slipfast.IntegrationError:
        assume(False)
    b = formula.return_map(v, delta, **opts)
    assert a.status == b.status
    assume(a.status == Status.OK)
    # The integrator takes the same steps: the right-hand sides agree to rounding.
    assert a.evaluations == b.evaluations
    assert b.delta == pytest.approx(a.delta, abs=1e-12)
    assert b.v == pytest.approx(a.v, rel=1e-12)
    np.testing.assert_allclose(b.jacobian, a.jacobian, rtol=1e-9, atol=1e-9)


def test_a_formula_pitches_like_its_built_in():
    kw = {"m": 1.0, "eta0": 1.5, "beta": 1.0, "d": 0.015, "inertia": 2.25e-2}
    builtin, formula = pair("linear", 100.0, **kw)
    td = (7.93, np.array([0.12, 0.147, 0.17]), np.array([-0.01, 0.0, 0.02]), -0.09)
    a = builtin.return_map(*td[:2], theta=td[2], omega=td[3])
    b = formula.return_map(*td[:2], theta=td[2], omega=td[3])
    for name in ("v", "delta", "theta", "omega"):
        np.testing.assert_allclose(getattr(b, name), getattr(a, name), rtol=1e-12, atol=1e-13)


def test_fixed_points_and_continuation_in_a_formula_parameter():
    kw = {"m": 1.0, "eta0": 1.5, "beta": 1.25}
    builtin, formula = pair("linear", 100.0, **kw)
    fa, fb = builtin.fixed_points(5.0), formula.fixed_points(5.0)
    np.testing.assert_allclose(fb.delta, fa.delta, atol=1e-12)
    np.testing.assert_allclose(fb.multiplier, fa.multiplier, atol=1e-10)
    ba = builtin.branch(fa.delta[0], 100.0, (60.0, 140.0), parameter="k", v=5.0)
    bb = formula.branch(fa.delta[0], 100.0, (60.0, 140.0), parameter="k", v=5.0)
    assert len(bb.p) == len(ba.p)
    np.testing.assert_allclose(bb.p, ba.p, atol=1e-9)
    np.testing.assert_allclose(bb.delta, ba.delta, atol=1e-10)


def test_a_stiffening_law_continues_in_its_own_parameter():
    law = CustomSpring("k/2*(eta0-eta)^2 + a/4*(eta0-eta)^4", k=100.0, a=400.0)
    h = Hopper(law, eta0=1.5, beta=1.25)
    fp = h.fixed_points(5.0)
    assert len(fp.delta) >= 1
    b = h.branch(fp.delta[0], 400.0, (200.0, 800.0), parameter="a", v=5.0)
    assert b.p.min() <= 200.0 + 1e-9 or b.p.max() >= 800.0 - 1e-9
    # Each point of the branch is a fixed point of the law with that a.
    for a_val, d in zip(b.p[::5], b.delta[::5], strict=True):
        ha = Hopper(CustomSpring(law.expression, k=100.0, a=float(a_val)), eta0=1.5, beta=1.25)
        assert ha.return_map(5.0, d).delta == pytest.approx(d, abs=1e-9)


@pytest.mark.parametrize(
    "src",
    [
        "k/2*(eta0-eta)^2 + a/4*(eta0-eta)^4",
        "k*b^2*(exp((eta0-eta)/b) - 1 - (eta0-eta)/b)",
        "if(eta < 1, k*(eta0-eta)^2 + a*(1-eta)^3, k*(eta0-eta)^2)",
        "k*log(eta0/eta) - k*(eta0-eta)/eta0 + a*sin(eta0-eta)^2",
        "c*(eta0/eta)^1.7 - c",
    ],
)
def test_derivatives_match_finite_differences(src):
    names = {"k": 80.0, "a": 300.0, "b": 0.2, "c": 3.0}
    law = CustomSpring(src, **{n: v for n, v in names.items() if re.search(rf"\b{n}\b", src)})
    eta0 = 1.5
    eta = np.linspace(0.2, 1.45, 37)
    eta = eta[np.abs(eta - 1.0) > 1e-3]
    h = 1e-5
    v = lambda e: law.potential(e, eta0=eta0)  # noqa: E731
    dv = lambda e: law.dpotential(e, eta0=eta0)  # noqa: E731
    fd1 = (v(eta - 2 * h) - 8 * v(eta - h) + 8 * v(eta + h) - v(eta + 2 * h)) / (12 * h)
    fd2 = (dv(eta - 2 * h) - 8 * dv(eta - h) + 8 * dv(eta + h) - dv(eta + 2 * h)) / (12 * h)
    np.testing.assert_allclose(dv(eta), fd1, rtol=1e-8, atol=1e-8)
    np.testing.assert_allclose(law.d2potential(eta, eta0=eta0), fd2, rtol=1e-8, atol=1e-7)


@pytest.mark.parametrize(
    ("src", "params", "words"),
    [
        ("k/2*(eta-eta0))^2", {"k": 1.0}, "position 14"),
        ("k/2*(eta-eta0)^", {"k": 1.0}, "position 15"),
        ("k eta", {"k": 1.0}, "multiplication is written '*'"),
        ("kk*(eta0-eta)", {"k": 1.0}, "unknown name 'kk'"),
        ("k*(eta0-eta)", {"k": 1.0, "b": 2.0}, "parameter b does not appear"),
        ("k*(eta0-eta)", {"k": math.inf}, "parameter k must be finite"),
        ("k*(eta0-eta)", {"eta": 1.0}, "not allowed"),
        ("", {}, "empty"),
        ("foo(eta)", {}, "unknown function 'foo'"),
        ("if(eta, 1, 2)", {}, "comparison"),
    ],
)
def test_malformed_formulas_are_refused_with_the_reason(src, params, words):
    with pytest.raises(InvalidParameterError, match=words.replace("(", r"\(").replace("*", r"\*")):
        CustomSpring(src, **params)


@pytest.mark.parametrize(
    ("src", "params", "words"),
    [
        ("k*log(eta - 0.5)^2", {"k": 1.0}, "not finite at eta"),
        ("k/eta", {"k": 1.0}, "stores energy at rest length"),
        ("k*(eta0-eta)^2 + 1e-9", {"k": 1.0}, "stores energy at rest length"),
        ("1/sqrt(eta0 - eta - 0.1)", {}, "not finite"),
    ],
)
def test_unfit_laws_are_refused_when_a_hopper_is_built(src, params, words):
    law = CustomSpring(src, **params)
    with pytest.raises(InvalidParameterError, match=words):
        Hopper(law, eta0=1.5, beta=1.0)
    with pytest.raises(ValueError, match=words):
        law.potential(1.0, eta0=1.5)


def test_checked_refuses_a_pulling_force():
    pulls = CustomSpring("k*(eta0 - eta)^2 - a*(eta0-eta)", k=10.0, a=1.0, checked=True)
    with pytest.raises(InvalidParameterError, match="outwards"):
        Hopper(pulls, eta0=1.5, beta=1.0)
    assert Hopper(CustomSpring("k*(eta0 - eta)^2 - a*(eta0-eta)", k=10.0, a=1.0), eta0=1.5, beta=1)
    assert Hopper(CustomSpring("k*(eta0-eta)^2", k=10.0, checked=True), eta0=1.5, beta=1.0)


def test_types_are_checked():
    with pytest.raises(TypeError, match="expression"):
        CustomSpring(3.0)
    with pytest.raises(TypeError, match="k must be a real number"):
        CustomSpring("k*(eta0-eta)^2", k="stiff")
    with pytest.raises(TypeError, match="checked"):
        CustomSpring("(eta0-eta)^2", checked=1)
    with pytest.raises(TypeError, match="V must be callable"):
        CustomSpring.from_callables(1.0, abs)


def test_repr_equality_and_pickling_round_trip():
    law = CustomSpring("k/2*(eta0-eta)^2 + a*(eta0-eta)^4", k=50.0, a=4e2, checked=True)
    assert (
        repr(law)
        == "CustomSpring('k/2*(eta0-eta)^2 + a*(eta0-eta)^4', k=50.0, a=400.0, checked=True)"
    )
    assert eval(repr(law), {"CustomSpring": CustomSpring}) == law
    assert pickle.loads(pickle.dumps(law)) == law
    assert hash(pickle.loads(pickle.dumps(law))) == hash(law)
    assert law != CustomSpring(law.expression, k=50.0, a=400.0)
    h = Hopper(law, eta0=1.5, beta=1.25)
    h2 = pickle.loads(pickle.dumps(h))
    assert h2.spring == law
    assert h2.sweep_angle(5.0, 0.3) == h.sweep_angle(5.0, 0.3)
    with pytest.raises(AttributeError):
        law.expression = "eta"


def _v(e):
    return 50.0 * (1.5 - e) ** 2


def _dv(e):
    return -100.0 * (1.5 - e)


def test_python_functions_give_the_formula_s_maps():
    law = CustomSpring.from_callables(_v, _dv)
    hb = Hopper(slipfast.LinearSpring(100.0), eta0=1.5, beta=1.25)
    hc = Hopper(law, eta0=1.5, beta=1.25)
    delta = np.linspace(-0.25, 1.2, 40)
    for n_threads in (1, 2):
        a = hb.return_map(5.0, delta, derivative=True)
        b = hc.return_map(5.0, delta, derivative=True, n_threads=n_threads)
        np.testing.assert_array_equal(a.status, b.status)
        np.testing.assert_allclose(b.delta, a.delta, atol=1e-12)
        np.testing.assert_allclose(b.ddelta, a.ddelta, rtol=1e-8, atol=1e-9)
    exact_a = hb.replace(beta=1.0).return_map(8.0, 0.3, stance="gravity")
    exact_b = hc.replace(beta=1.0).return_map(8.0, 0.3, stance="gravity")
    assert exact_a.status == Status.OK
    assert exact_b.delta == pytest.approx(exact_a.delta, abs=1e-11)
    assert pickle.loads(pickle.dumps(law)) == law
    assert "CallableSpring(V=_v, dV=_dv, d2V=None)" == repr(law)


def test_python_functions_work_from_other_threads_at_once():
    hc = Hopper(CustomSpring.from_callables(_v, _dv, lambda e: 100.0), eta0=1.5, beta=1.25)
    results = []

    def work():
        results.append(hc.sweep_angle(np.full(50, 5.0), np.linspace(0.0, 1.0, 50), n_threads=2))

    threads = [threading.Thread(target=work) for _ in range(3)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(timeout=60)
    assert len(results) == 3
    for r in results:
        np.testing.assert_array_equal(r, results[0])


def test_an_error_in_a_python_function_is_raised_not_hidden():
    calls = {"n": 0}

    def v(e):
        calls["n"] += 1
        if calls["n"] > 2000:
            raise RuntimeError("the fit is undefined here")
        return _v(e)

    hc = Hopper(CustomSpring.from_callables(v, _dv), eta0=1.5, beta=1.25)
    with pytest.raises(ValueError, match="spring's V failed") as info:
        hc.return_map(5.0, np.linspace(0.0, 1.0, 500))
    assert isinstance(info.value.__cause__, RuntimeError)
    # Not sticky: once the function works again, so do the maps.
    calls["n"] = -(10**9)
    assert np.isfinite(hc.sweep_angle(5.0, 0.3))
    with pytest.raises(ValueError, match="dV failed"):
        Hopper(CustomSpring.from_callables(_v, lambda e: "x"), eta0=1.5, beta=1.25)


def test_the_cli_reads_a_custom_spring_from_a_hopper_file(tmp_path, capsys):
    path = tmp_path / "hopper.json"
    spec = {
        "spring": "custom",
        "expression": "k/2*(eta0-eta)^2",
        "parameters": {"k": 100.0},
        "eta0": 1.5,
        "beta": 1.25,
    }
    path.write_text(json.dumps(spec))
    assert (
        main(["map", "--hopper", str(path), "--v", "5", "--delta", "0.3", "--format", "json"]) == 0
    )
    ours = json.loads(capsys.readouterr().out)
    ref = Hopper(slipfast.LinearSpring(100.0), eta0=1.5, beta=1.25).return_map(5.0, 0.3)
    row = ours[0] if isinstance(ours, list) else ours
    assert float(np.ravel(row["delta_next"])[0]) == pytest.approx(ref.delta, abs=1e-14)
    spec["expression"] = "k/2*(eta0-eta)^^2"
    path.write_text(json.dumps(spec))
    assert main(["map", "--hopper", str(path), "--v", "5", "--delta", "0.3"]) == 2
    assert "position" in capsys.readouterr().err


def test_a_custom_law_has_a_speed_scale_and_labelled_attributes():
    law = CustomSpring("k/2*(eta0-eta)^2 + a*(eta0-eta)^4", k=100.0, a=10.0)
    h = Hopper(law, eta0=1.5, beta=1.25)
    assert h.natural_speed() == pytest.approx(1.5 * 10.0)
    from slipfast.labelled import hopper_attrs

    attrs = hopper_attrs(h, "gravity-free", None)
    assert attrs["expression"] == law.expression
    assert attrs["parameter_a"] == 10.0
