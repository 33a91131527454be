"""A new user's mistakes, caught the same way everywhere, with a message that says what to do."""

from __future__ import annotations

import math
import re
import sys

import numpy as np
import pytest

import slipfast
from slipfast import InvalidParameterError, Status
from slipfast.cli import main as cli

FIG3 = slipfast.Hopper(slipfast.LinearSpring(100.0), eta0=1.5, beta=1.25)
FIG7 = slipfast.Hopper(slipfast.LinearSpring(10.0), eta0=1.5, beta=math.pi / 4)
# Figure 5(a)'s pitching body.
FIG5A = slipfast.Hopper(slipfast.LinearSpring(100.0), eta0=1.5, beta=1.0, d=0.15, inertia=2.25e-4)

# ---------------------------------------------------------------- to_dataset without xarray

SWEEPS = {
    "LyapunovResult": lambda: FIG7.lyapunov(np.array([3.8, 3.9]), n_max=20, progress=False),
    "Basins": lambda: FIG7.basins(3.8, np.array([0.2, 0.5]), n_max=20, progress=False),
    "OrbitDiagram": lambda: FIG7.orbit_diagram(np.array([3.8]), keep=3, progress=False),
    "BifurcationDiagram": lambda: slipfast.Hopper(
        slipfast.LinearSpring(50.0), eta0=1.5, beta=0.8
    ).bifurcation_diagram((8.0, 9.0), seeds=2, gap_samples=0, progress=False),
    "Sheet": lambda: slipfast.sheet(
        slipfast.LinearSpring, 1.25, (10.0, 15.0), [0.1], seeds=2, gap_samples=0, progress=False
    ),
}


def test_every_result_with_to_dataset_is_covered():
    public = {n for n in slipfast.__all__ if hasattr(getattr(slipfast, n), "to_dataset")}
    assert public == set(SWEEPS)


@pytest.mark.parametrize("name", sorted(SWEEPS))
def test_to_dataset_without_xarray_says_how_to_install_it(name, monkeypatch):
    result = SWEEPS[name]()
    assert type(result).__name__ == name
    monkeypatch.setitem(sys.modules, "xarray", None)  # as if xarray were not installed
    with pytest.raises(ModuleNotFoundError) as info:
        result.to_dataset()
    text = str(info.value)
    assert text == "to_dataset needs xarray: pip install 'slipfast[xarray]'"
    assert info.value.name == "xarray" and info.value.__suppress_context__


# ----------------------------------------------------------------- angles outside the range

OPEN = "delta must lie in (β − π/2, β) = (-0.320796, 1.25) rad; got "
CLOSED = "delta must lie in [β − π/2, β] = [-0.320796, 1.25] rad; got "
SCALAR_CALLS = [
    (lambda: FIG3.return_map(5.0, 20.0), OPEN + "20"),
    (lambda: FIG3.return_map(5.0, 20.0, derivative=True), OPEN + "20"),
    (lambda: FIG3.return_map(5.0, 20.0, stance="gravity"), OPEN + "20"),
    (lambda: FIG3.return_map(5.0, 20.0, stance="gravity", derivative=True), OPEN + "20"),
    (lambda: FIG3.stance_map(5.0, 20.0), OPEN + "20"),
    (lambda: FIG3.stance_map(5.0, 20.0, stance="gravity"), OPEN + "20"),
    (lambda: FIG3.simulate(5.0, 20.0), OPEN + "20"),
    (lambda: FIG3.simulate(5.0, 20.0, stance="gravity"), OPEN + "20"),
    # Scalar means every input 0-d: numpy numbers and 0-d arrays too.
    (lambda: FIG3.return_map(np.float64(5.0), np.float64(20.0)), OPEN + "20"),
    (lambda: FIG3.return_map(np.array(5.0), np.array(20.0), stance="gravity"), OPEN + "20"),
    (lambda: FIG3.return_map(5, -1), OPEN + "-1"),
    # The sweep's range is closed (Δψ is 0 at both ends), and a batch refuses it too.
    (lambda: FIG3.sweep_angle(5.0, 20.0), CLOSED + "20"),
    (lambda: FIG3.sweep_angle([5.0, 5.0], [0.3, 20.0]), CLOSED + "20"),
    (lambda: FIG3.turning_point(5.0, -1.0), CLOSED + "-1"),
    (lambda: FIG3.turning_point(np.array([5.0]), -1.0), CLOSED + "-1"),
]


@pytest.mark.parametrize(("call", "message"), SCALAR_CALLS)
def test_a_scalar_call_outside_the_touchdown_range_states_the_range(call, message):
    with pytest.raises(InvalidParameterError) as info:
        call()
    assert str(info.value) == message


def test_a_bad_speed_keeps_its_message():
    with pytest.raises(InvalidParameterError, match=r"^v must be"):
        FIG3.sweep_angle(-5.0, 0.3)
    with pytest.raises(InvalidParameterError, match=r"^v must be"):
        FIG3.return_map(-5.0, 20.0)


def test_the_ends_of_the_range_are_outside_it():
    lo, hi = FIG3.touchdown_range
    for end in (lo, hi):
        with pytest.raises(InvalidParameterError, match="delta must lie in"):
            FIG3.return_map(5.0, end)
        assert FIG3.sweep_angle(5.0, end) == 0.0  # the closed range of the sweep


def test_a_batch_marks_the_point_and_computes_the_rest():
    for stance in ("gravity-free", "gravity"):
        res = FIG3.return_map(5.0, [0.9, 20.0], stance=stance)
        assert res.status.tolist() == [Status.OK, Status.TOUCHDOWN_OUT_OF_RANGE]
        assert math.isnan(res.delta[1])
        assert res.delta[0] == FIG3.return_map(5.0, 0.9, stance=stance).delta
    one = FIG3.return_map([5.0], 20.0)  # shape (1,) is a batch
    assert one.status.tolist() == [Status.TOUCHDOWN_OUT_OF_RANGE]
    nan = FIG3.return_map(5.0, math.nan)  # NaN keeps its status in a scalar call
    assert nan.status is Status.NAN_INPUT


def test_a_run_that_later_lands_outside_the_range_ends_with_the_status():
    # β = 0.5: the first step lands at δ ≈ 1.30 > β, where no stance begins.
    run = slipfast.Hopper(slipfast.LinearSpring(100.0), eta0=1.5, beta=0.5).simulate(
        2.0, -1.0, strides=3
    )
    assert run.status is Status.TOUCHDOWN_OUT_OF_RANGE and run.strides == 1
    assert run.touchdown_delta[1] > 0.5


INTERVAL = re.compile(r"\((-?[\d.]+(?:e-?\d+)?), (-?[\d.]+(?:e-?\d+)?)\)")


@pytest.mark.parametrize("protocol", ["inertial", "body"])
@pytest.mark.parametrize(
    ("v", "theta", "omega"),
    [(7.93, 0.0, 0.0), (3.0, 0.05, -0.5), (2.0, 0.3, 20.0), (1.0, -0.4, -30.0)],
)
def test_a_pitching_hopper_states_the_range_at_its_touchdown_state(protocol, v, theta, omega):
    h = FIG5A.replace(protocol=protocol)
    with pytest.raises(InvalidParameterError) as info:
        h.return_map(v, 3.0, theta, omega)
    text = str(info.value)
    assert text.startswith("delta must lie in (") and text.endswith("; got 3")
    assert f"at v = {v:g}, theta = {theta:g}, omega = {omega:g}" in text
    pieces = [(float(a), float(b)) for a, b in INTERVAL.findall(text.split(" rad ")[0])]
    assert pieces
    # The stated ends (6 digits) are the core's: just inside a stance begins, just outside not.
    e = 1e-5
    for a, b in pieces:
        inside = np.array([a + e, 0.5 * (a + b), b - e])
        outside = np.array([a - e, b + e])
        n_in, n_out = inside.size, outside.size
        got_in = h.stance_map(np.full(n_in, v), inside, theta, omega).status
        got_out = h.stance_map(np.full(n_out, v), outside, theta, omega).status
        assert (got_in != Status.TOUCHDOWN_OUT_OF_RANGE).all(), (a, b, got_in)
        assert (got_out == Status.TOUCHDOWN_OUT_OF_RANGE).all(), (a, b, got_out)


def test_a_pitching_run_refuses_its_first_touchdown_the_same_way():
    with pytest.raises(InvalidParameterError, match=r"delta must lie in \(-0.570796, 0.94"):
        FIG5A.simulate(7.93, 1.2)


def test_a_body_pitched_past_beta_is_told_the_leg_points_up():
    body = FIG5A.replace(protocol="body")
    with pytest.raises(InvalidParameterError, match=r"theta = 1.2 places the leg at β − θ = -0.2"):
        body.return_map(7.93, 0.147, 1.2, 0.0)
    assert body.return_map(7.93, 0.147, [1.2], 0.0).status[0] == Status.TOUCHDOWN_OUT_OF_RANGE


# ------------------------------------------------------------------ unknown parameter names

LINEAR_NAMES = "'v', 'beta', 'eta0', 'm', 'g', 'k'"


@pytest.mark.parametrize(
    "call",
    [
        # Every other argument is wrong too: the name is reported first.
        lambda h: h.branch(0.3, 8.0, (10.0, 6.0), parameter="bogus", stance="nope"),
        lambda h: h.branch(0.3, 8.0, (6.0, 10.0), parameter="bogus", v=-1.0, max_points=0),
        lambda h: h.bifurcation_diagram((10.0, 6.0), parameter="bogus", stance="nope"),
        lambda h: h.bifurcation_diagram((6.0, 10.0), parameter="bogus", seeds=0),
        lambda h: h.branch(0.3, 8.0, (6.0, 10.0), parameter="c", v=9.0),  # an air spring's
    ],
)
def test_an_unknown_parameter_is_reported_first_with_the_valid_names(call):
    with pytest.raises(InvalidParameterError) as info:
        call(FIG3)
    assert str(info.value).startswith(f"parameter must be one of {LINEAR_NAMES} ")


def test_the_valid_names_are_the_hoppers():
    air = slipfast.Hopper(slipfast.AirSpring(0.05), eta0=1.5, beta=1.25)
    with pytest.raises(InvalidParameterError, match=r"'g', 'c' for this hopper \(AirSpring\)"):
        air.branch(0.3, 8.0, (6.0, 10.0), parameter="k", v=9.0)
    # A pitching hopper also continues in the energy; its diagram is refused after the name.
    with pytest.raises(InvalidParameterError, match="one of 'v', 'energy', 'beta'"):
        FIG5A.bifurcation_diagram((1.0, 2.0), parameter="q")
    with pytest.raises(InvalidParameterError, match="not available"):
        FIG5A.bifurcation_diagram((1.0, 2.0), parameter="energy")
    with pytest.raises(InvalidParameterError, match="energy' is for a pitching hopper"):
        FIG3.bifurcation_diagram((1.0, 2.0), parameter="energy", stance="nope")
    # A formula's own parameters are names to follow a branch in.
    law = slipfast.CustomSpring("k/2*(eta0 - eta)^2", k=50.0)
    custom = slipfast.Hopper(law, eta0=1.5, beta=0.8)
    delta = custom.fixed_points(9.0).delta[0]
    b = custom.branch(delta, 50.0, (45.0, 55.0), parameter="k", v=9.0)
    assert b.parameter == "k" and len(b.p) > 2
    with pytest.raises(InvalidParameterError, match=r"'g', 'k' for this hopper \(CustomSpring\)"):
        custom.branch(delta, 50.0, (45.0, 55.0), parameter="a", v=9.0)


def test_the_command_line_reports_the_unknown_name_first(capsys):
    code = cli(["bifurcation", "--range", "4", "1", "--parameter", "q"])
    assert code == 2
    err = capsys.readouterr().err
    assert f"parameter must be one of {LINEAR_NAMES}" in err and "range" not in err


# ------------------------------------------------------------------- d > 0 without inertia

REQUIRED = "inertia is required when d > 0"


def test_a_pitching_hopper_without_inertia_is_told_it_is_required(capsys):
    calls = [
        lambda: slipfast.Hopper(slipfast.LinearSpring(100.0), eta0=1.5, beta=1.0, d=0.15),
        lambda: FIG3.replace(d=0.15),
    ]
    for call in calls:
        with pytest.raises(InvalidParameterError) as info:
            call()
        assert str(info.value).startswith(REQUIRED) and "nan" not in str(info.value).lower()
    with pytest.raises(InvalidParameterError) as info:
        slipfast.Hopper.from_groups(k_tilde=2.0, g_tilde=0.2, beta=1.25, d_tilde=0.1)
    assert str(info.value).startswith("inertia_tilde is required when d_tilde > 0")
    assert cli(["map", "--d", "0.1", "--delta", "0.3"]) == 2
    assert REQUIRED in capsys.readouterr().err


def test_the_other_parameters_are_still_checked_first():
    law = slipfast.LinearSpring(100.0)
    for bad, name in [(dict(m=-1.0), "m"), (dict(beta=2.0), "beta"), (dict(g=-1.0), "g")]:
        kw = {"eta0": 1.5, "beta": 1.0, "d": 0.15, **bad}
        with pytest.raises(InvalidParameterError, match=f"^{name} must be"):
            slipfast.Hopper(law, **kw)
    with pytest.raises(InvalidParameterError, match=r"^protocol must be"):
        slipfast.Hopper(law, eta0=1.5, beta=1.0, d=0.15, protocol="sideways")
    with pytest.raises(InvalidParameterError, match=r"^d must be"):
        slipfast.Hopper(law, eta0=1.5, beta=1.0, d=math.inf)
    with pytest.raises(InvalidParameterError, match=r"^inertia must be finite and > 0; got nan"):
        slipfast.Hopper(law, eta0=1.5, beta=1.0, d=0.15, inertia=math.nan)
