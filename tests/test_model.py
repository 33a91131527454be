"""Model objects: validation, errors, immutability, equality, pickling, input conversion."""

from __future__ import annotations

import math
import pickle

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import slipfast
from slipfast import (
    AirSpring,
    AirSpringLLS,
    Hopper,
    InvalidParameterError,
    LinearSpring,
    Status,
    _core,
)


def hopper(**kw):
    args = {"eta0": 1.5, "beta": 1.25, **kw}
    spring = args.pop("spring", LinearSpring(100.0))
    return Hopper(spring, **args)


@pytest.mark.parametrize(
    ("make", "name", "range_text"),
    [
        (lambda: LinearSpring(0.0), "k", "> 0"),
        (lambda: LinearSpring(-3.0), "k", "> 0"),
        (lambda: LinearSpring(math.inf), "k", "finite"),
        (lambda: AirSpring(0.0), "c", "> 0"),
        (lambda: AirSpringLLS(math.nan), "c", "finite"),
        (lambda: hopper(m=0.0), "m", "> 0"),
        (lambda: hopper(m=-1.0), "m", "> 0"),
        (lambda: hopper(eta0=0.0), "eta0", "> 0"),
        (lambda: hopper(eta0=math.nan), "eta0", "finite"),
        (lambda: hopper(beta=0.0), "beta", "(0, pi/2)"),
        (lambda: hopper(beta=math.pi / 2), "beta", "(0, pi/2)"),
        (lambda: hopper(beta=-0.3), "beta", "(0, pi/2)"),
        (lambda: hopper(beta=math.inf), "beta", "(0, pi/2)"),
        (lambda: hopper(g=-9.81), "g", ">= 0"),
        (lambda: hopper(d=-0.1), "d", ">= 0"),
        (lambda: hopper(d=0.1), "inertia", "d > 0"),
        (lambda: hopper(d=0.1, inertia=0.0), "inertia", "> 0"),
        (lambda: hopper(protocol="sideways"), "protocol", "'inertial', 'body'"),
        (lambda: hopper().return_map(5.0, 0.3, stance="magic"), "stance", "'gravity-free'"),
        (lambda: hopper().return_map(0.0, 0.3), "v", "> 0"),
        (lambda: hopper().return_map(-2.0, 0.3), "v", "> 0"),
        (lambda: hopper().return_map(math.inf, 0.3), "v", "finite"),
        (lambda: hopper().return_map(5.0, math.inf), "delta", "finite"),
        (lambda: hopper().sweep_angle(5.0, 1.3), "delta", "[β − π/2, β] = [-0.320796, 1.25]"),
        (lambda: hopper().sweep_angle(0.0, 0.3), "v", "> 0"),
        (lambda: hopper().turning_point(5.0, -1.0), "delta", "[β − π/2, β] = [-0.320796, 1.25]"),
        (lambda: hopper().return_map(5.0, 0.3, n_threads=0), "n_threads", "positive"),
        (lambda: hopper().sweep_angle(5.0, 0.3, n_threads=-2), "n_threads", "positive"),
        (
            lambda: hopper(d=0.1, inertia=0.01).return_map(5.0, 0.3, stance="gravity-free"),
            "d = 0",
            "gravity-free",
        ),
    ],
)
def test_bad_input_raises_a_value_error_naming_the_parameter(make, name, range_text):
    with pytest.raises(InvalidParameterError) as info:
        make()
    assert isinstance(info.value, ValueError)
    assert name in str(info.value)
    assert range_text in str(info.value)


@pytest.mark.parametrize(
    "make",
    [
        lambda: LinearSpring("100"),
        lambda: LinearSpring(True),
        lambda: hopper(eta0="1.5"),
        lambda: hopper(beta=None),
        lambda: hopper(protocol=3),
        lambda: Hopper("linear", eta0=1.5, beta=1.0),
        lambda: hopper().return_map(np.array([5.0 + 1j]), 0.3),
        lambda: hopper().return_map(5.0, np.array([True, False])),
        lambda: hopper().return_map(5.0, np.array(["0.3"])),
        lambda: hopper().return_map(5.0, [0.3, None]),
        lambda: hopper().sweep_angle(np.array([5], dtype=object), 0.3),
        lambda: hopper().return_map(5.0, 0.3, n_threads=1.5),
        lambda: hopper().return_map(5.0, 0.3, n_threads=True),
    ],
)
def test_wrong_types_raise_type_error(make):
    with pytest.raises(TypeError):
        make()


def test_integer_arrays_and_lists_are_converted():
    h = hopper()
    a = h.return_map(np.array([5, 6], dtype=np.int32), [0.3, 0.4])
    b = h.return_map(np.array([5.0, 6.0]), np.array([0.3, 0.4]))
    np.testing.assert_array_equal(a.delta, b.delta)
    assert h.sweep_angle(5, 0) == h.sweep_angle(5.0, 0.0)
    # non-contiguous and float32 views
    big = np.linspace(-0.2, 1.2, 20)
    np.testing.assert_allclose(
        h.sweep_angle(5.0, big[::3]), h.sweep_angle(5.0, big[::3].copy()), rtol=0, atol=0
    )
    assert isinstance(h.sweep_angle(np.float32(5.0), np.float32(0.25)), float)


def test_broadcasting_follows_numpy():
    h = hopper()
    v = np.array([4.0, 5.0, 6.0])[:, None]
    d = np.linspace(-0.2, 1.2, 7)
    res = h.return_map(v, d, derivative=True)
    assert res.delta.shape == (3, 7) and res.status.shape == (3, 7) and res.ddelta.shape == (3, 7)
    assert res.status.dtype == np.int8
    for i in range(3):
        for j in range(7):
            one = h.return_map(float(v[i, 0]), float(d[j]))
            assert int(one.status) == res.status[i, j]
    with pytest.raises(ValueError, match="broadcast"):
        h.return_map(np.ones(3), np.ones(4))
    empty = h.return_map(np.array([]), 0.3)
    assert empty.delta.shape == (0,)
    zero_d = h.return_map(np.array(5.0), np.array(0.3))
    assert isinstance(zero_d.delta, float) and isinstance(zero_d.status, Status)


def test_scalars_in_give_scalars_out():
    res = hopper().return_map(5.0, 0.3, derivative=True)
    assert isinstance(res.v, float) and isinstance(res.delta, float)
    assert isinstance(res.ddelta, float) and res.status is Status.OK and res.ok is True
    dpsi, ddpsi = hopper().sweep_angle(5.0, 0.3, derivative=True)
    assert isinstance(dpsi, float) and isinstance(ddpsi, float)


def test_the_scalar_fast_path_agrees_with_arrays_bit_for_bit():
    h = hopper()
    for v, d in [(5.0, 0.3), (6, 0.4), (5.0, 1.3), (5.0, math.nan), (1.75, 1.2), (0.8, -0.2)]:
        arr = h.return_map(np.array([v], dtype=float), np.array([d]), derivative=True)
        if arr.status[0] == Status.TOUCHDOWN_OUT_OF_RANGE:
            with pytest.raises(InvalidParameterError, match="delta must lie in"):
                h.return_map(v, d, derivative=True)
            continue
        one = h.return_map(v, d, derivative=True)
        assert int(one.status) == arr.status[0]
        for name in ["v", "delta", "v_lo", "delta_lo", "sweep", "ddelta", "dsweep"]:
            a, b = getattr(one, name), getattr(arr, name)[0]
            assert (math.isnan(a) and math.isnan(b)) or a == b, name
        st = h.stance_map(v, d, derivative=True)
        assert st.sweep == one.sweep or (math.isnan(st.sweep) and math.isnan(one.sweep))
        if -0.32 < d < 1.25:
            assert h.sweep_angle(v, d, derivative=True) == (one.sweep, one.dsweep)
            assert h.turning_point(v, d) == h.turning_point(np.array([v], dtype=float), d)[0]
    assert h.return_map(5.0, 0.3).ddelta is None


def test_hoppers_are_immutable_values():
    a = hopper(g=9.81)
    b = hopper()
    c = hopper(g=1.62)
    assert a == b and hash(a) == hash(b) and a != c
    assert {a, b, c} == {a, c}
    with pytest.raises(AttributeError):
        a.g = 1.0
    with pytest.raises(AttributeError):
        del a.beta
    assert a.replace(g=1.62) == c
    assert a.replace(spring=AirSpring(3.0)).spring == AirSpring(3.0)
    with pytest.raises(TypeError, match="unknown"):
        a.replace(gravity=1.0)
    with pytest.raises(AttributeError):
        LinearSpring(3.0).k = 4.0  # type: ignore[misc]


def test_repr_is_readable_and_round_trips():
    h = Hopper(AirSpring(10.0), m=2.0, eta0=1.25, beta=1.25, d=0.1, inertia=0.02, protocol="body")
    text = repr(h)
    assert text == (
        "Hopper(AirSpring(c=10.0), m=2.0, eta0=1.25, beta=1.25, g=9.81, d=0.1, inertia=0.02, "
        "protocol='body')"
    )
    assert eval(text, vars(slipfast)) == h
    assert repr(LinearSpring(100)) == "LinearSpring(k=100.0)"
    assert eval(repr(hopper()), vars(slipfast)) == hopper()


def test_pickle_round_trip_keeps_the_numerics():
    for spring in [LinearSpring(100.0), AirSpring(3.0), AirSpringLLS(7.5)]:
        h = hopper(spring=spring)
        h2 = pickle.loads(pickle.dumps(h))
        assert h2 == h
        assert h2.sweep_angle(5.0, 0.3) == h.sweep_angle(5.0, 0.3)
        assert pickle.loads(pickle.dumps(spring)) == spring


def test_status_enum_matches_the_core():
    assert dict(_core.STATUS_CODES) == {s.name: s.value for s in Status}


def test_public_names_exist():
    for name in ["LinearSpring", "AirSpring", "AirSpringLLS", "Hopper", "Status", "MapResult"]:
        assert hasattr(slipfast, name)
    assert slipfast.__version__


any_float = st.floats(allow_nan=True, allow_infinity=True)


@given(m=any_float, eta0=any_float, beta=any_float, g=any_float, k=any_float)
def test_no_parameter_makes_construction_panic(m, eta0, beta, g, k):
    try:
        Hopper(LinearSpring(k), m=m, eta0=eta0, beta=beta, g=g)
    except InvalidParameterError:
        pass


def _usable_speed(v, m):
    mv2 = m * v * v
    return math.isfinite(v) and v > 0 and 1e-300 <= mv2 <= 1e300


@given(
    v=any_float,
    delta=any_float,
    k=st.floats(1e-3, 1e6),
    eta0=st.floats(1e-3, 1e3),
    beta=st.floats(1e-6, math.pi / 2 - 1e-6),
    m=st.floats(1e-3, 1e3),
    g=st.floats(0, 1e3),
    law=st.sampled_from([LinearSpring, AirSpring, AirSpringLLS]),
)
def test_no_state_makes_the_map_panic_or_return_nan_without_status(
    v, delta, k, eta0, beta, m, g, law
):
    h = Hopper(law(k), m=m, eta0=eta0, beta=beta, g=g)
    try:
        res = h.return_map(v, delta, derivative=True)
    except InvalidParameterError:
        # A scalar call also raises where the touchdown enters no stance.
        outside = not math.isnan(delta) and not beta - math.pi / 2 < delta < beta
        assert (not math.isnan(v) and not _usable_speed(v, m)) or math.isinf(delta) or outside
        return
    if res.status == Status.OK:
        assert math.isfinite(res.delta) and res.v == v
        assert 0 <= res.delta <= math.pi / 2
    else:
        assert math.isnan(res.delta)


def test_speeds_outside_floating_point_range_are_rejected():
    for v in [1e-151, 1e151]:
        with pytest.raises(InvalidParameterError, match="m v\\^2"):
            hopper().return_map(v, 0.3)
        with pytest.raises(InvalidParameterError, match="m v\\^2"):
            hopper().sweep_angle(v, 0.3)
