"""Trajectories: samples, events and touchdowns of hopper.simulate against the maps and
conservation laws."""

from __future__ import annotations

import numpy as np
import pytest

import slipfast
from slipfast import Phase, Status

FIG4 = {"eta0": 1.5, "beta": 1.0}  # k = 100, m = 1 (Figures 4 and 5)


def linear(k=100.0, **kw):
    return slipfast.Hopper(slipfast.LinearSpring(k), **{**FIG4, **kw})


def energy(hopper, s, stance_gravity=True):
    """Kinetic + gravitational + spring energy of samples (spring only in stance)."""
    k = hopper.spring.k
    spring = np.where(s.phase == Phase.STANCE, 0.5 * k * (s.eta - hopper.eta0) ** 2, 0.0)
    spring = np.nan_to_num(spring)
    inertia = hopper.inertia or 0.0
    return 0.5 * hopper.m * s.speed**2 + 0.5 * inertia * s.omega**2 + hopper.m * 9.81 * s.y + spring


@pytest.mark.parametrize("stance", ["gravity", "gravity-free"])
def test_touchdowns_are_the_return_map_iterates(stance):
    hopper = linear()
    run = hopper.simulate(8.0, 0.3, strides=5, stance=stance)
    assert run.status == Status.OK and run.strides == 5
    v, d = 8.0, 0.3
    for i in range(1, 6):
        step = hopper.return_map(v, d, stance=stance)
        v, d = step.v, step.delta
        assert abs(run.touchdown_delta[i] - d) < 1e-12
        assert abs(run.touchdown_v[i] - v) < 1e-12


def test_pitching_touchdowns_are_the_pitching_map_iterates():
    hopper = linear(d=0.15, inertia=2.25e-4)
    x = (8.26, 0.12, 0.01, 0.1)
    run = hopper.simulate(*x, strides=3)
    assert run.strides == 3
    for i in range(1, 4):
        step = hopper.return_map(*x)
        x = (step.v, step.delta, step.theta, step.omega)
        got = (run.touchdown_v[i], run.touchdown_delta[i], run.touchdown_theta[i])
        np.testing.assert_allclose(got, x[:3], atol=1e-12)


@pytest.mark.parametrize(
    ("kw", "start"),
    [
        ({}, (8.0, 0.15)),
        # Near Figure 5's period-1 pitching gaits, (b) pitching fast and (a) slowly.
        ({"d": 0.15, "inertia": 2.25e-4}, (8.26, 0.1244, -0.318, -3.05)),
        ({"d": 0.015, "inertia": 0.0225}, (7.93, 0.147, -0.01, -0.09)),
    ],
)
def test_energy_is_conserved_along_the_samples(kw, start):
    hopper = linear(**kw)
    run = hopper.simulate(*start, strides=3, stance="gravity", points=400)
    assert run.status == Status.OK
    s = run.samples
    e = energy(hopper, s)
    # The dense output is 4th order between steps; its error stays near the tolerance.
    assert np.ptp(e) < 1e-7 * e[0]
    # Events alternate touchdown, liftoff, ...; samples are in time order.
    assert list(run.events.phase[:4]) == [Phase.STANCE, Phase.FLIGHT] * 2
    assert np.all(np.diff(s.t) >= 0)
    # In stance the leg is compressed, and at the events it is at rest length.
    stance = s.select(s.phase == Phase.STANCE)
    # The samples' hip is placed by θ; the integration carries cos θ and sin θ alongside θ
    # (they agree to the tolerance, 1e-10), so the leg length is at most η0 to about 1e-10 d.
    assert np.all(stance.eta <= hopper.eta0 + 1e-10 * (1.0 + hopper.d))
    ev = run.events
    np.testing.assert_allclose(np.hypot(ev.hip_x - np.nan_to_num(ev.foot), ev.hip_y)[::2], 1.5)


def test_gravity_free_stance_conserves_its_integrals():
    """The integrable stance (Figure 2's level sets): H and p_ψ are constant in stance."""
    hopper = linear()
    run = hopper.simulate(5.0, 0.3, stance="gravity-free", points=300)
    st = run.stance(0)
    p_psi = st.zeta**2 * st.psi_dot
    np.testing.assert_allclose(p_psi, 1.5 * 5.0 * np.sin(1.0 - 0.3), rtol=1e-8)
    h = 0.5 * (st.zeta_dot**2 + (st.zeta * st.psi_dot) ** 2) + 50.0 * (st.zeta - 1.5) ** 2
    np.testing.assert_allclose(h, 12.5, rtol=1e-8)
    # With gravity the same touchdown gives a different portrait (Figure 2's comparison).
    full = hopper.simulate(5.0, 0.3, stance="gravity", points=300).stance(0)
    assert abs(full.zeta.min() - st.zeta.min()) > 1e-3


def test_failures_stop_the_run_with_samples_up_to_there():
    soft = linear(k=5.0)
    run = soft.simulate(3.0, 0.3, strides=3, stance="gravity")
    assert run.status == Status.FALL and run.strides == 0
    assert abs(run.samples.y[-1]) < 1e-9
    stumble = linear(k=60.0, beta=1.1).simulate(6.0, 0.2, strides=2, stance="gravity")
    assert stumble.status == Status.STUMBLE
    assert abs(stumble.samples.hip_y[-1]) < 1e-9  # the flight is drawn to the ground


@pytest.mark.parametrize(
    ("kw", "name"),
    [
        ({"strides": 0}, "strides"),
        ({"points": 1}, "points"),
        ({"rtol": -1.0}, "rtol"),
        ({"stance": "none"}, "stance"),
        ({"theta": 0.1}, "d > 0"),
    ],
)
def test_bad_input_raises(kw, name):
    with pytest.raises(slipfast.InvalidParameterError, match=name):
        linear().simulate(8.0, 0.3, **kw)


def test_bad_states_raise():
    with pytest.raises(slipfast.InvalidParameterError, match="v"):
        linear().simulate(float("nan"), 0.3)
    with pytest.raises(slipfast.InvalidParameterError, match="delta"):
        linear().simulate(8.0, float("inf"))
    with pytest.raises(slipfast.InvalidParameterError, match="d = 0"):
        linear(d=0.1, inertia=0.01).simulate(8.0, 0.3, stance="gravity-free")


def test_figure_6_runs_converge_or_stumble_as_the_paper_shows():
    """Figure 6 (k = 100, m = 1, η0 = 1.5, β = 1.25, δ0 = 0.1, gravity-free map): at v = 5 the
    run settles on the stable gait; at v = 6 it enters the gap and stumbles (case (d))."""
    hopper = slipfast.Hopper(slipfast.LinearSpring(100.0), eta0=1.5, beta=1.25)
    settled = hopper.simulate(5.0, 0.1, strides=60, stance="gravity-free")
    assert settled.status == Status.OK
    last = settled.touchdown_delta[-5:]
    assert np.ptp(last) < 1e-6
    step = hopper.return_map(5.0, float(last[-1]))
    assert abs(step.delta - last[-1]) < 1e-6  # a fixed point of the map
    stumbled = hopper.simulate(6.0, 0.1, strides=60, stance="gravity-free")
    assert stumbled.status == Status.STUMBLE and stumbled.strides < 60
