"""Hostile input (issue 14, items 10 and 12, and the Python side of item 2).

Bad input is a clear ``InvalidParameterError`` (a ``ValueError``) naming the parameter and its
valid range, or a ``TypeError`` for a wrong type: never a raw ``OverflowError``,
``ZeroDivisionError`` or ``IndexError``, a hang, or a silent NaN or empty result. What could
hang or allocate without bound on a build that lacks the checks runs in a subprocess with a
timeout and a memory limit.
"""

from __future__ import annotations

import json
import math
import pickle
import pickletools
import re
import subprocess
import sys
import textwrap

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import slipfast
from slipfast import (
    AirSpring,
    AirSpringLLS,
    CallableSpring,
    CustomSpring,
    Hopper,
    InvalidParameterError,
    LinearSpring,
)

H = Hopper(LinearSpring(100.0), eta0=1.5, beta=1.25)  # Figures 3 and 6
PITCH = Hopper(LinearSpring(100.0), eta0=1.5, beta=1.0, d=0.015, inertia=2.25e-2)  # Figure 5(a)
GAIT = 0.7708630386  # a fixed point of H at v = 5
HUGE = 10**400  # an int beyond float range
WIDE = 2**64  # an int beyond any index


def hopper(**changes):
    kwargs = {"eta0": 1.5, "beta": 1.25, **changes}
    return Hopper(LinearSpring(100.0), **kwargs)


def no_long_digit_runs(message: str) -> None:
    """Numbers in messages have 6 significant digits (5e-324 once printed as 300 digits)."""
    assert not re.search(r"\d{17}", message), message


# ----------------------------------------------------------------- integers beyond float range

REAL_PARAMETERS = [
    ("m", lambda x: hopper(m=x)),
    ("eta0", lambda x: hopper(eta0=x)),
    ("beta", lambda x: hopper(beta=x)),
    ("g", lambda x: hopper(g=x)),
    ("d", lambda x: hopper(d=x)),
    ("inertia", lambda x: hopper(d=0.1, inertia=x)),
    ("k", LinearSpring),
    ("c", AirSpring),
    ("c", AirSpringLLS),
    ("a", lambda x: CustomSpring("a*(eta0 - eta)^2", a=x)),
    ("eta0", lambda x: LinearSpring(1.0).potential(0.5, eta0=x)),
    ("v", lambda x: H.sweep_angle(x, 0.3)),
    ("delta", lambda x: H.sweep_angle(5.0, x, derivative=True)),
    ("v", lambda x: H.turning_point(x, 0.3)),
    ("v", lambda x: H.return_map(x, 0.3)),
    ("v", lambda x: H.return_map([x], [0.3])),
    ("delta", lambda x: H.stance_map(5.0, x, stance="gravity")),
    ("theta", lambda x: PITCH.return_map(8.0, 0.1, x)),
    ("omega", lambda x: PITCH.return_map(8.0, 0.1, 0.0, x)),
    ("rtol", lambda x: H.return_map(5.0, 0.3, stance="gravity", rtol=x)),
    ("atol", lambda x: H.return_map([5.0], [0.3], stance="gravity", atol=x)),
    ("tol", lambda x: H.basins(5.0, 0.3, tol=x)),
    ("tol", lambda x: H.lyapunov(5.0, tol=x)),
    ("v", lambda x: H.fixed_points(x)),
    ("energy", lambda x: H.fixed_points(energy=x)),
    ("v", lambda x: H.periodic_orbits(x, 2)),
    ("v_min", lambda x: H.saddle_node_speed(v_min=x, v_max=10.0)),
    ("v_max", lambda x: H.gap_onset_speed(v_min=1.0, v_max=x)),
    ("at", lambda x: H.branch(GAIT, x, (4.5, 5.5))),
    ("delta", lambda x: H.branch(x, 5.0, (4.5, 5.5))),
    ("step", lambda x: H.branch(GAIT, 5.0, (4.5, 5.5), step=x)),
    ("range[1]", lambda x: H.bifurcation_diagram((6.0, x))),
    ("v", lambda x: H.bifurcation_diagram((1.2, 1.3), parameter="beta", v=x)),
    ("v", lambda x: H.simulate(x, 0.3)),
    ("v", lambda x: H.energy(x)),
    ("omega", lambda x: PITCH.energy(8.0, 0.0, x)),
    ("v0", lambda x: H.groups(x)),
    ("beta", lambda x: slipfast.sheet(LinearSpring, x, (0.3, 3.0), [0.1])),
    ("k_tilde", lambda x: Hopper.from_groups(k_tilde=x, g_tilde=0.1, beta=1.0)),
]


@pytest.mark.parametrize("name, call", REAL_PARAMETERS)
def test_an_integer_beyond_float_range_names_the_parameter(name, call):
    """Item 10: ``m=10**400`` raised a raw OverflowError from float()."""
    for value in (HUGE, -HUGE):
        with pytest.raises(InvalidParameterError, match=rf"^{re.escape(name)} must be") as info:
            call(value)
        assert "float range" in str(info.value) and "1e+400" in str(info.value)


# ------------------------------------------------------------------------ counts and sizes

# (argument, call with X, the documented bound) for every integer argument.
COUNTS = [
    ("n_threads", "H.sweep_angle([5.0], [0.3], n_threads=X)", "1024"),
    ("n_threads", "H.turning_point(5.0, 0.3, n_threads=X)", "1024"),
    ("max_steps", "H.return_map(5.0, 0.3, stance='gravity', max_steps=X)", "10^12"),
    ("period", "H.periodic_orbits(5.0, X)", "64"),
    ("k_max", "H.basins(5.0, 0.3, k_max=X)", "64"),
    ("n_max", "H.basins(5.0, 0.3, n_max=X)", "2^32 - 1"),
    ("n_max", "H.lyapunov(4.0, n_max=X, full=True)", "10^12"),
    ("transient", "H.orbit_diagram([4.0], transient=X, keep=1)", "10^12"),
    ("keep", "H.orbit_diagram([4.0], transient=0, keep=X)", "10^8"),
    ("points", "H.simulate(5.0, 0.3, points=X)", "10^7"),
    ("strides", "H.simulate(5.0, 0.3, strides=X)", "10^6"),
    ("grid", "H.fixed_points(5.0, grid=X)", "10^7"),
    ("grid", "PITCH.fixed_points(8.0, grid=X, scan=0, progress=False)", "10^5"),
    ("max_points", f"H.branch({GAIT}, 5.0, (4.5, 5.5), max_points=X)", "10^7"),
    ("seeds", "H.bifurcation_diagram((6.0, 14.0), seeds=X, progress=False)", "10000"),
    ("gap_samples", "H.bifurcation_diagram((6.0, 14.0), gap_samples=X)", "10^5"),
    ("max_points", "H.bifurcation_diagram((6.0, 14.0), max_points=X)", "10^7"),
    ("scan", "H.saddle_node_speed(scan=X)", "10^6"),
    ("scan", "H.gap_onset_speed(v_min=5.0, scan=X)", "10^6"),
    ("seeds", "slipfast.sheet(slipfast.LinearSpring, 1.25, (0.3, 3.0), [0.1], seeds=X)", "10000"),
]
BOUNDS = {
    "1024": 1024, "10^12": 10**12, "64": 64, "2^32 - 1": 2**32 - 1, "10^8": 10**8,
    "10^7": 10**7, "10^6": 10**6, "10^5": 10**5, "10000": 10_000,
}  # fmt: skip

PRELUDE = """
import json, resource
resource.setrlimit(resource.RLIMIT_AS, (4 << 30, 4 << 30))
import numpy as np
import slipfast
H = slipfast.Hopper(slipfast.LinearSpring(100.0), eta0=1.5, beta=1.25)
PITCH = slipfast.Hopper(slipfast.LinearSpring(100.0), eta0=1.5, beta=1.0, d=0.015,
                        inertia=2.25e-2)
"""


def isolated(statement: str, timeout: float = 60.0) -> dict[str, str | None]:
    """Run ``statement`` in a fresh interpreter (4 GiB of address space); what it raised."""
    code = PRELUDE + textwrap.dedent(f"""
        try:
            {statement}
            out = {{"raised": None, "message": ""}}
        except BaseException as err:
            out = {{"raised": type(err).__name__, "message": str(err)}}
        print(json.dumps(out))
    """)
    try:
        done = subprocess.run(
            [sys.executable, "-c", code], capture_output=True, text=True, timeout=timeout,
            check=False,
        )  # fmt: skip
    except subprocess.TimeoutExpired:
        pytest.fail(f"{statement} did not return within {timeout:g} s")
    assert done.returncode == 0, done.stderr[-3000:]
    result: dict[str, str | None] = json.loads(done.stdout.strip().splitlines()[-1])
    return result


@pytest.mark.parametrize("name, call, bound", COUNTS)
def test_a_count_beyond_any_index_names_its_bound(name, call, bound):
    """Item 10: ``n_threads=2**64`` and the like raised a raw OverflowError."""
    with pytest.raises(InvalidParameterError, match=rf"^{name} must be") as info:
        eval(call.replace("X", str(WIDE)), {"H": H, "PITCH": PITCH, "slipfast": slipfast})
    assert bound in str(info.value) and "1.84467e+19" in str(info.value)


@pytest.mark.parametrize("name, call, bound", COUNTS)
def test_a_count_just_past_its_bound_is_refused_before_any_work(name, call, bound):
    """Item 10 and item 2: the first value past each documented bound is refused at once
    (without the check, some of these ran for hours or allocated gigabytes)."""
    got = isolated(call.replace("X", str(BOUNDS[bound] + 1)), timeout=30)
    assert got["raised"] == "InvalidParameterError", got
    assert got["message"].startswith(f"{name} must be") and bound in got["message"], got


@pytest.mark.parametrize(
    "statement, names",
    [
        # 10^12 points: refused before the 8 TB of copies are made.
        ("H.return_map(np.zeros((10**6,)), np.zeros((10**6, 1)))", "v, delta"),
        ("H.sweep_angle(np.broadcast_to(5.0, (2**31 + 1,)), 0.3)", "v"),
        ("H.lyapunov(np.full((2**16, 1), 4.0), delta0=np.full(2**16, 0.3))", "v, delta0"),
        ("H.basins(np.broadcast_to(5.0, (2**16, 2**16)), 0.3)", "v"),
        ("H.orbit_diagram(np.full(3, 4.0), keep=40_000_000)", "len(v) * keep"),
        ("H.simulate(5.0, 0.3, strides=1000, points=10_001)", "strides * points"),
        ("H.periodic_orbits(5.0, 4, grid=2_500_001)", "grid * period"),
    ],
)
def test_batch_sizes_are_refused_before_allocation(statement, names):
    """Item 2: ``return_map(zeros(10**6), zeros((10**6, 1)))`` broadcast to 10^12 points and
    died allocating; the message gives the shape and the limit."""
    got = isolated(statement, timeout=30)
    assert got["raised"] == "InvalidParameterError", got
    assert got["message"].startswith(names), got
    no_long_digit_runs(got["message"] or "")


def test_the_batch_message_gives_the_shape_and_the_limit():
    with pytest.raises(InvalidParameterError) as info:
        H.return_map(np.zeros((10**6,)), np.zeros((10**6, 1)))
    message = str(info.value)
    assert "(1000000, 1000000)" in message and "2^31" in message


# ------------------------------------------------------------------------ groups


@pytest.mark.parametrize("v0", [5e-324, 1e-160, 1e151, 1e308, math.inf, math.nan, 0.0, -1.0])
def test_groups_refuse_the_speeds_the_maps_refuse(v0):
    """Item 10: ``groups(5e-324)`` raised ZeroDivisionError and ``groups(1e308)``
    OverflowError; the valid range is the maps' rule for a speed."""
    with pytest.raises(InvalidParameterError, match=r"^v0 must be finite and > 0, with m v0\^2"):
        H.groups(v0)
    with pytest.raises(InvalidParameterError, match=r"m v\^2 in \[1e-300, 1e300\]"):
        H.return_map(v0, 0.3) if not math.isnan(v0) else H.fixed_points(v0)


def test_groups_messages_have_six_significant_digits():
    with pytest.raises(InvalidParameterError) as info:
        H.groups(5e-324)
    assert "4.94066e-324" in str(info.value)
    no_long_digit_runs(str(info.value))


@pytest.mark.parametrize("v0", [1 + 2j, "5", None, True, [5.0], np.array([5.0])])
def test_groups_of_a_non_real_speed_are_a_type_error(v0):
    """Item 10: complex input was accepted with a warning; a string was parsed."""
    with pytest.raises(TypeError, match="v0 must be a real number"):
        H.groups(v0)


def test_groups_that_leave_float_range_are_refused():
    tiny = Hopper(AirSpring(1.0), eta0=1e-200, beta=1.0)  # c̃ = c/(m v² η0²) overflows
    with pytest.raises(InvalidParameterError, match="v0 must give finite groups"):
        tiny.groups(1.0)
    assert H.groups(5.0).stiffness == pytest.approx(9.0)


# ------------------------------------------------------------------------ empty batches

EMPTY = np.array([])
EMPTY_CALLS = [
    ("sweep_angle", lambda: H.sweep_angle(EMPTY, EMPTY)),
    ("sweep_angle, derivative", lambda: H.sweep_angle(EMPTY, 0.3, derivative=True)[1]),
    ("turning_point", lambda: H.turning_point([], 0.3)),
    ("return_map", lambda: H.return_map(EMPTY, 0.3).delta),
    ("stance_map", lambda: H.stance_map([], [], derivative=True).dsweep),
    ("return_map, gravity", lambda: H.return_map(EMPTY, 0.3, stance="gravity").delta),
    ("return_map, pitching", lambda: PITCH.return_map(EMPTY, 0.1, 0.0, 0.0).theta),
    ("lyapunov", lambda: H.lyapunov(EMPTY).exponent),
    ("basins", lambda: H.basins(EMPTY, 0.3).period),
    ("orbit_diagram", lambda: H.orbit_diagram(EMPTY).status),
    ("orbit_diagram, list", lambda: H.orbit_diagram([]).v),
    ("potential", lambda: LinearSpring(1.0).potential(EMPTY, eta0=1.0)),
]


@pytest.mark.parametrize("what, call", EMPTY_CALLS)
def test_an_empty_batch_gives_empty_results(what, call):
    """Item 10: ``orbit_diagram(np.array([]))`` raised IndexError where every other batch
    entry point returns empty results."""
    out = np.asarray(call())
    assert out.shape == (0,)


def test_an_empty_orbit_diagram_is_complete():
    od = H.orbit_diagram(np.array([]), keep=7)
    assert od.points.shape == (0, 7)
    v, delta = od.scatter()
    assert v.size == delta.size == 0
    assert od.to_dataset() is not None


# ------------------------------------------------------------------------ speeds of searches

SEARCHES = [
    ("v", lambda v: H.fixed_points(v)),
    ("v", lambda v: H.fixed_points(v, stance="gravity")),
    ("v", lambda v: H.periodic_orbits(v, 2)),
    ("v", lambda v: PITCH.fixed_points(v, scan=0, grid=1, progress=False)),
    ("v", lambda v: PITCH.periodic_orbits(v, 2, grid=1, progress=False)),
    ("v", lambda v: H.branch(0.3, 1.2, (1.1, 1.3), parameter="beta", v=v)),
    ("v", lambda v: H.bifurcation_diagram((50.0, 100.0), parameter="k", v=v, progress=False)),
    ("range[0]", lambda v: H.branch(0.3, 2 * v, (v, 3 * v))),
    ("range[0]", lambda v: H.bifurcation_diagram((v, 3 * v), progress=False)),
    ("v_min", lambda v: H.saddle_node_speed(v_min=v, v_max=20.0)),
    ("v_max", lambda v: H.gap_onset_speed(v_min=5.0, v_max=v)),
]


@pytest.mark.parametrize("name, call", SEARCHES)
@pytest.mark.parametrize("v", [1e300, 1e-200])
def test_searches_refuse_the_speeds_the_maps_refuse(name, call, v):
    """Item 10: ``fixed_points(1e300)`` silently found nothing where every map refuses
    m v² > 1e300; the searches now apply the same rule."""
    with pytest.raises(InvalidParameterError, match=r"m v\^2 in \[1e-300, 1e300\]"):
        H.return_map(v, 0.3)
    with pytest.raises(InvalidParameterError, match=rf"^{re.escape(name)} must be finite and > 0"):
        call(v)


def test_an_energy_whose_speed_the_maps_refuse_is_refused():
    with pytest.raises(InvalidParameterError, match=r"^energy must give a touchdown speed"):
        H.fixed_points(energy=1e305)


def test_a_range_of_masses_checks_the_speed_at_both_ends():
    with pytest.raises(InvalidParameterError, match=r"^v must be .*\(m v\^2 = 1e\+302\)"):
        H.branch(0.3, 1.0, (0.5, 1e2), parameter="m", v=1e150)


# ------------------------------------------------------------------------ progress

PROGRESS_CALLS = [
    lambda p: H.sweep_angle(5.0, 0.3, progress=p),
    lambda p: H.sweep_angle([5.0], [0.3], progress=p),
    lambda p: H.turning_point(5.0, 0.3, progress=p),
    lambda p: H.turning_point([5.0], [0.3], progress=p),
    lambda p: H.return_map(5.0, 0.3, progress=p),
    lambda p: H.return_map([5.0], [0.3], progress=p),
    lambda p: H.stance_map([5.0], [0.3], stance="gravity", progress=p),
    lambda p: PITCH.return_map(8.0, 0.1, progress=p),
    lambda p: H.fixed_points(5.0, progress=p),
    lambda p: PITCH.fixed_points(8.0, scan=0, grid=1, progress=p),
    lambda p: H.periodic_orbits(3.87, 2, progress=p),
    lambda p: H.basins(5.0, 0.3, n_max=10, progress=p),
    lambda p: H.lyapunov(5.0, n_max=10, progress=p),
    lambda p: H.orbit_diagram([5.0], transient=1, keep=1, progress=p),
    lambda p: H.bifurcation_diagram((6.0, 7.0), seeds=1, gap_samples=0, progress=p),
    lambda p: slipfast.sheet(
        LinearSpring,
        1.25,
        (0.3, 3.0),
        [0.1],
        stance="gravity-free",
        seeds=1,
        gap_samples=0,
        progress=p,
    ),
]


@pytest.mark.parametrize("call", PROGRESS_CALLS)
@pytest.mark.parametrize("progress", ["no", 5, 1.0, "", [], 0])
def test_progress_takes_a_bool_or_none_only(call, progress):
    """Item 10: ``progress="no"`` and ``progress=5`` drew a bar."""
    with pytest.raises(TypeError, match=r"^progress must be True, False or None"):
        call(progress)


def test_reproduce_takes_a_bool_or_none_for_progress(tmp_path):
    from slipfast.reproduce import reproduce

    with pytest.raises(TypeError, match=r"^progress must be"):
        reproduce(tmp_path, only=["3"], progress="no")
    assert not list(tmp_path.iterdir())  # refused before anything was drawn


@given(st.one_of(st.text(max_size=3), st.integers(), st.floats(), st.complex_numbers()))
def test_any_progress_but_a_bool_or_none_is_a_type_error(progress):
    with pytest.raises(TypeError):
        H.sweep_angle(5.0, 0.3, progress=progress)


@pytest.mark.parametrize("flag", ["derivative", "full"])
def test_flags_take_a_bool(flag):
    call = H.lyapunov if flag == "full" else H.return_map
    args = (5.0,) if flag == "full" else (5.0, 0.3)
    with pytest.raises(TypeError, match=f"^{flag} must be a bool"):
        call(*args, **{flag: "no"})
    with pytest.raises(TypeError, match=r"^air_lls must be a bool"):
        Hopper.from_groups(c_tilde=1.0, g_tilde=0.1, beta=1.0, air_lls="yes")


# ------------------------------------------------------------------------ NaN in a batch


@pytest.mark.parametrize("which", ["v", "delta"])
def test_one_nan_in_a_sweep_batch_gives_that_point_nan(which):
    """Item 10: a NaN in a batch of sweep angles raised for the whole batch, where the maps
    give that point ``Status.NAN_INPUT`` and leave the rest alone."""
    v = np.array([5.0, 5.0, 6.0])
    delta = np.array([0.3, 0.4, 0.5])
    (v if which == "v" else delta)[1] = math.nan
    for f in (H.sweep_angle, H.turning_point):
        out = f(v, delta)
        assert math.isnan(out[1])
        np.testing.assert_array_equal(np.delete(out, 1), f(np.delete(v, 1), np.delete(delta, 1)))
        # A scalar NaN is NaN too, as a map's is NAN_INPUT.
        assert math.isnan(f(float(v[1]), float(delta[1])))


# ------------------------------------------------------------------------ pickles


def crafted(cls: type, state: object) -> bytes:
    """A pickle that makes ``cls`` without its constructor and gives it ``state``."""
    body = pickle.dumps(state, protocol=2)[2:-1]  # the state, without PROTO and STOP
    return b"\x80\x02c%s\n%s\n)\x81%sb." % (cls.__module__.encode(), cls.__name__.encode(), body)


def f(eta):
    return 0.0


GOOD_HOPPER = {"spring": LinearSpring(100.0), "m": 1.0, "eta0": 1.5, "beta": 1.25, "g": 9.81,
               "d": 0.0, "inertia": None, "protocol": "inertial"}  # fmt: skip
CUSTOM = {"expression": "k/2*(eta0 - eta)^2", "parameters": {"k": 5.0}, "checked": False}
CALLABLE = {"V": f, "dV": f, "d2V": None, "checked": False}
CRAFTED = [
    (LinearSpring, {"k": -5.0}, InvalidParameterError, "^k must be finite and > 0"),
    (AirSpring, {"c": "x"}, TypeError, "^c must be a real number"),
    (AirSpringLLS, {"c": HUGE}, InvalidParameterError, "^c must be a real number within float"),
    (LinearSpring, {"k": 5.0, "_core": None}, pickle.UnpicklingError, "exactly the fields k"),
    (LinearSpring, [5.0], pickle.UnpicklingError, "a pickled LinearSpring"),
    (Hopper, (None, {**GOOD_HOPPER, "m": -1.0}), InvalidParameterError, "^m must be finite"),
    (Hopper, (None, {**GOOD_HOPPER, "spring": 3}), TypeError, "^spring must be"),
    (Hopper, {"m": 1.0}, pickle.UnpicklingError, "a pickled Hopper must hold exactly"),
    (CustomSpring, (None, {**CUSTOM, "expression": "k*("}), InvalidParameterError, "expression"),
    (CustomSpring, (None, {**CUSTOM, "checked": "no"}), TypeError, "^checked must be a bool"),
    (CustomSpring, (None, {**CUSTOM, "parameters": [1]}), TypeError, "^parameters must map"),
    (CallableSpring, (None, {**CALLABLE, "V": 1}), TypeError, "^V must be callable"),
    (CallableSpring, (None, {"V": f}), pickle.UnpicklingError, "a pickled CallableSpring"),
]


@pytest.mark.parametrize("cls, state, error, match", CRAFTED)
def test_a_crafted_pickle_state_is_checked_at_unpickling(cls, state, error, match):
    """Item 12: a crafted state built ``LinearSpring(k=-5.0)`` with no core (an
    AttributeError much later)."""
    with pytest.raises(error, match=match):
        pickle.loads(crafted(cls, state))


@pytest.mark.parametrize(
    "cls, state",
    [(LinearSpring, {"k": 5.0}), (Hopper, (None, GOOD_HOPPER)), (CustomSpring, (None, CUSTOM)),
     (CallableSpring, (None, CALLABLE))],
)  # fmt: skip
def test_a_valid_crafted_state_builds_a_working_object(cls, state):
    obj = pickle.loads(crafted(cls, state))
    assert obj == pickle.loads(pickle.dumps(obj))
    if isinstance(obj, Hopper):
        assert obj.sweep_angle(5.0, 0.3) == H.sweep_angle(5.0, 0.3)
    else:
        assert math.isfinite(obj.potential(1.0, eta0=1.5))


LAWS = [LinearSpring(100.0), AirSpring(2.0), AirSpringLLS(3.0),
        CustomSpring("k/2*(eta0 - eta)^2 + a*(eta0 - eta)^4", k=50.0, a=2.0, checked=True),
        CallableSpring(f, f)]  # fmt: skip


@pytest.mark.parametrize("obj", [*LAWS, H, PITCH, hopper(protocol="body", d=0.1, inertia=0.5)])
@pytest.mark.parametrize("protocol", range(pickle.HIGHEST_PROTOCOL + 1))
def test_pickles_still_go_through_the_constructor(obj, protocol):
    """Round trips are what they were: a call of the constructor, no state to check."""
    data = pickle.dumps(obj, protocol=protocol)
    assert "BUILD" not in {op.name for op, _, _ in pickletools.genops(data)}
    back = pickle.loads(data)
    assert back == obj and hash(back) == hash(obj) and repr(back) == repr(obj)


def test_a_spring_made_without_its_constructor_cannot_build_a_hopper():
    with pytest.raises(TypeError, match="not built by its constructor"):
        Hopper(object.__new__(LinearSpring), eta0=1.5, beta=1.25)


# ------------------------------------------------------------------------ properties


def not_an_int(low: int) -> st.SearchStrategy[object]:
    """Anything but an int in range: too small, beyond any index, or not an int at all."""
    return st.one_of(
        st.integers(max_value=low - 1),
        st.integers(min_value=2**64),
        st.floats(allow_nan=True, allow_infinity=True),
        st.complex_numbers(),
        st.text(max_size=3),
        st.booleans(),
        st.binary(max_size=3),
        st.lists(st.integers(0, 3), max_size=2),
        st.just(np.float64(3.0)),
    )


INT_ARGUMENTS = [
    (1, lambda x: H.sweep_angle([5.0], [0.3], n_threads=x)),
    (1, lambda x: H.return_map(5.0, 0.3, stance="gravity", max_steps=x)),
    (1, lambda x: H.periodic_orbits(5.0, x)),
    (1, lambda x: H.basins(5.0, 0.3, k_max=x)),
    (1, lambda x: H.basins(5.0, 0.3, n_max=x)),
    (2, lambda x: H.lyapunov(4.0, n_max=x)),
    (0, lambda x: H.orbit_diagram([4.0], transient=x, keep=1)),
    (1, lambda x: H.orbit_diagram([4.0], transient=0, keep=x)),
    (2, lambda x: H.simulate(5.0, 0.3, points=x)),
    (1, lambda x: H.simulate(5.0, 0.3, strides=x)),
    (16, lambda x: H.fixed_points(5.0, grid=x)),
    (2, lambda x: H.branch(GAIT, 5.0, (4.5, 5.5), max_points=x)),
    (1, lambda x: H.bifurcation_diagram((6.0, 14.0), seeds=x)),
    (0, lambda x: H.bifurcation_diagram((6.0, 14.0), gap_samples=x)),
    (1, lambda x: H.saddle_node_speed(scan=x)),
]


@pytest.mark.parametrize("low, call", INT_ARGUMENTS)
@given(value=st.data())
def test_any_bad_count_is_an_invalid_parameter_or_a_type_error(low, call, value):
    x = value.draw(not_an_int(low))
    with pytest.raises((InvalidParameterError, TypeError)):
        call(x)


def anything() -> st.SearchStrategy[object]:
    return st.one_of(
        st.floats(allow_nan=True, allow_infinity=True),
        st.integers(min_value=2**1024),
        st.integers(max_value=-(2**1024)),
        st.integers(-3, 3),
        st.complex_numbers(),
        st.text(max_size=3),
        st.none(),
        st.booleans(),
        st.binary(max_size=2),
        st.lists(st.floats(allow_nan=True), max_size=2),
    )


REAL_ARGUMENTS = [
    lambda x: hopper(m=x),
    lambda x: hopper(beta=x),
    lambda x: hopper(d=x, inertia=1.0),
    lambda x: LinearSpring(x),
    lambda x: CustomSpring("a*(eta0 - eta)^2", a=x),
    lambda x: H.sweep_angle(x, 0.3),
    lambda x: H.turning_point(5.0, x),
    lambda x: H.return_map(5.0, x),
    lambda x: H.return_map(5.0, 0.3, stance="gravity", rtol=x),
    lambda x: H.groups(x),
    lambda x: H.energy(x),
    lambda x: H.fixed_points(x),
    lambda x: H.return_map(5.0, 0.3, stance=x),
    lambda x: H.return_map(5.0, 0.3, stance="gravity", method=x),
    lambda x: H.branch(GAIT, 5.0, (4.5, 5.5), parameter=x),
]


@pytest.mark.parametrize("call", REAL_ARGUMENTS)
@given(value=anything())
def test_any_value_gives_a_result_an_invalid_parameter_or_a_type_error(call, value):
    """Nothing else escapes: no OverflowError, ZeroDivisionError, IndexError or panic."""
    try:
        call(value)
    except (InvalidParameterError, TypeError):
        pass
