"""Periodic gaits of the pitching body (d > 0, section 2.3, Figure 5).

slipfast solves them by Newton's method on the energy level with its exact Jacobian; each
gait is checked here against the SciPy DOP853 reference of tests/reference (which integrates
the paper's polar equations (2.4)): the reference maps it back onto itself, and the
eigenvalues of the reference's finite-difference Jacobian are slipfast's four eigenvalues.
"""

from __future__ import annotations

import functools
import math

import numpy as np
import pytest

import slipfast
from helpers import RecordingBar
from reference import scipy_pitch
from slipfast import InvalidParameterError

# Figure 5: k = 100, m = 1, η0 = 1.5, β = 1 and the panels' offsets, inertias and speeds.
FIGURE_5 = {
    "a": {"d": 0.015, "inertia": 2.25e-2, "v": 7.93},
    "b": {"d": 0.15, "inertia": 2.25e-4, "v": 8.26},
}
# Where the gaits of the figure are (found once with SciPy's fsolve on slipfast's map, and
# checked against the reference in test_pitch_reference.py): (δ, θ, θ̇) to about 0.01.
FIGURE_5_GAIT = {
    ("a", "inertial"): (0.147, -0.010, -0.087),
    ("a", "body"): (0.130, -0.009, -0.083),
    ("b", "inertial"): (0.124, -0.318, -3.048),
}


def figure5(panel: str, protocol: str) -> slipfast.Hopper:
    fig = FIGURE_5[panel]
    return slipfast.Hopper(
        slipfast.LinearSpring(100.0),
        eta0=1.5,
        beta=1.0,
        d=fig["d"],
        inertia=fig["inertia"],
        protocol=protocol,
    )


def reference_step(h: slipfast.Hopper, state) -> np.ndarray:
    r = scipy_pitch.return_map(
        "linear", h.spring.k, h.m, h.eta0, h.beta, h.g, h.d, h.inertia, h.protocol, *state
    )
    assert r["status"] == 0, r
    return np.array([r["v"], r["delta"], r["theta"], r["omega"]])


def _central(h: slipfast.Hopper, state: np.ndarray, rel: float) -> np.ndarray:
    jac = np.empty((4, 4))
    for j in range(4):
        step = rel * (1.0 + abs(state[j]))
        e = np.zeros(4)
        e[j] = step
        jac[:, j] = (reference_step(h, state + e) - reference_step(h, state - e)) / (2 * step)
    return jac


def reference_jacobian(h: slipfast.Hopper, state) -> np.ndarray:
    """Central differences of the reference map (rtol 1e-12), Richardson-extrapolated from
    steps of 1e-5 and 2e-5 of each coordinate's scale. Panel (b)'s fast pitch curves the map
    so much that a plain central difference is off by 1.6e-4 at 1e-5; the extrapolation's
    O(h⁴) error is ~1e-8 there."""
    state = np.asarray(state, dtype=np.float64)
    return (4.0 * _central(h, state, 1e-5) - _central(h, state, 2e-5)) / 3.0


def find(gaits: slipfast.PitchingFixedPoints, near) -> int:
    d = np.max(np.abs(gaits.states[:, 1:] - np.asarray(near)), axis=1)
    assert d.size and d.min() < 0.01, gaits.states
    return int(d.argmin())


@pytest.mark.parametrize("panel, protocol", sorted(FIGURE_5_GAIT))
def test_figure_5_gaits_are_found_and_are_fixed_points_of_the_reference(panel, protocol):
    h = figure5(panel, protocol)
    v = FIGURE_5[panel]["v"]
    gaits = h.fixed_points(v, progress=False)
    i = find(gaits, FIGURE_5_GAIT[panel, protocol])
    state = gaits.states[i]
    assert state[0] == v and gaits.turns[i] == 0
    # The reference at rtol 1e-12 maps it back onto itself to slipfast's integration error
    # (rtol 1e-10: a few 1e-9 in θ̇ for panel (b)'s fast pitch).
    back = reference_step(h, state)
    np.testing.assert_allclose(back[1:3], state[1:3], atol=1e-8)
    assert abs(back[3] - state[3]) < 1e-8 * (1 + abs(state[3]))
    assert abs(back[0] - v) < 1e-9 * v


@pytest.mark.parametrize("panel, protocol", [("a", "inertial"), ("b", "inertial")])
def test_eigenvalues_are_those_of_the_reference_jacobian(panel, protocol):
    h = figure5(panel, protocol)
    # The multi-start finds these gaits; the scan is tested on its own below.
    gaits = h.fixed_points(FIGURE_5[panel]["v"], scan=0, progress=False)
    i = find(gaits, FIGURE_5_GAIT[panel, protocol])
    ref = np.linalg.eigvals(reference_jacobian(h, gaits.states[i]))
    ours = gaits.eigenvalues[i]
    for lam in ours:
        # The extrapolated differences agree to 3e-8 (panel b) and 1e-10 (panel a).
        assert np.min(np.abs(ref - lam)) < 1e-6 * max(1.0, abs(lam)), (ours, ref)
    # One eigenvalue is energy's 1; the multipliers on the level are the other three.
    k = int(np.argmin(np.abs(ours - 1.0)))
    assert abs(ours[k] - 1.0) < 1e-8
    rest = np.delete(ours, k)
    for mu in gaits.multipliers[i]:
        assert np.min(np.abs(rest - mu)) < 1e-8 * max(1.0, abs(mu))
    assert bool(gaits.stable[i]) == bool(np.all(np.abs(gaits.multipliers[i]) < 1.0))


def test_figure_5b_inertial_gait_is_unstable_and_figure_5a_is_weakly_so():
    """What the multipliers say of Figure 5's gaits (the paper shows them without their
    stability): (b) has two real multipliers outside the unit circle; (a)'s pitch pair lies
    just outside it, |μ| ≈ 1.0003, with the point mass's multiplier inside, moved by the hip
    offset's order d/η0 = 0.01."""
    a = figure5("a", "inertial").fixed_points(7.93, progress=False)
    i = find(a, FIGURE_5_GAIT["a", "inertial"])
    mods = np.sort(np.abs(a.multipliers[i]))
    point = slipfast.Hopper(slipfast.LinearSpring(100.0), eta0=1.5, beta=1.0)
    lam = point.fixed_points(7.93, stance="gravity").multiplier[0]
    real = a.multipliers[i][np.abs(a.multipliers[i].imag) < 1e-12]
    assert real.size == 1 and abs(real[0].real - lam) < 2 * 0.01 * abs(lam)
    assert 1.0 < mods[1] < 1.001 and abs(mods[2] - mods[1]) < 1e-9
    b = figure5("b", "inertial").fixed_points(8.26, scan=0, progress=False)
    j = find(b, FIGURE_5_GAIT["b", "inertial"])
    assert np.sum(np.abs(b.multipliers[j]) > 1.0) == 2
    assert not b.stable[j]


@functools.cache
def figure_5b_body_gaits() -> slipfast.PitchingFixedPoints:
    """Figure 5(b)'s gaits with the body protocol, the default search (a few seconds)."""
    return figure5("b", "body").fixed_points(8.26, progress=False)


# Figure 5(b) with the body protocol: a symmetric gait with a multiplier of ~550, whose Newton
# basin is too thin for the multi-start; the symmetric scan brackets it.
FIGURE_5B_BODY_GAIT = (0.1335, 0.0102, 0.0914)


def test_the_scan_finds_a_gait_the_multistart_misses():
    h = figure5("b", "body")
    gaits = h.fixed_points(8.26, progress=False)
    i = find(gaits, FIGURE_5B_BODY_GAIT)
    back = reference_step(h, gaits.states[i])
    np.testing.assert_allclose(back[1:3], gaits.states[i, 1:3], atol=1e-8)
    assert abs(back[3] - gaits.states[i, 3]) < 1e-8 * (1 + abs(gaits.states[i, 3]))
    assert np.max(np.abs(gaits.multipliers[i])) > 100
    without = h.fixed_points(8.26, scan=0, progress=False)
    near = np.max(np.abs(without.states[:, 1:] - FIGURE_5B_BODY_GAIT), axis=1)
    assert near.min() > 0.01
    # A guess near it is the way without the scan.
    guessed = h.fixed_points(8.26, scan=0, guess=[(0.134, 0.01, 0.09)], progress=False)
    np.testing.assert_allclose(
        guessed.states[find(guessed, FIGURE_5B_BODY_GAIT)], gaits.states[i], atol=1e-9
    )


def apex_pitch(h: slipfast.Hopper, state) -> tuple[float, float]:
    """The pitch at the apex before a touchdown (v, δ, θ, θ̇), wrapped to (−π, π], and the pitch
    s turned from there to the touchdown."""
    v, delta, theta, omega = state
    s = omega * v * math.sin(delta) / h.g
    return math.remainder(theta - s, 2 * math.pi), s


def symmetric_in_window(h: slipfast.Hopper, states) -> np.ndarray:
    """The gaits with an apex pitch of 0 or π and |s| ≤ π: those the scan brackets."""
    keep = []
    for state in states:
        a, s = apex_pitch(h, state)
        keep.append(min(abs(a), math.pi - abs(a)) < 1e-6 and abs(s) <= math.pi)
    return np.asarray(states)[np.asarray(keep, dtype=bool)]


def reference_symmetry_defect(h: slipfast.Hopper, state) -> float:
    """How far the reference's stance from `state` is from its own mirror image: the liftoff
    state against the touchdown's reflection (x, y, θ, ẋ, ẏ, θ̇) → (−x, y, −θ, ẋ, −ẏ, θ̇)."""
    td = scipy_pitch.touchdown_state(h.eta0, h.beta, h.d, h.protocol, *state)
    lo = scipy_pitch.stance(
        "linear", h.spring.k, h.m, h.eta0, h.beta, h.g, h.d, h.inertia, h.protocol, *state
    )
    assert lo["status"] == 0, lo
    return max(
        abs(lo["x_lo"] + td["x"]),
        abs(lo["y_lo"] - td["y"]),
        abs(math.remainder(lo["theta_lo"] + td["theta"], 2 * math.pi)),
        abs(lo["vx_lo"] - td["vx"]) / state[0],
        abs(lo["vy_lo"] + td["vy"]) / state[0],
        abs(lo["omega_lo"] - td["omega"]) / (1 + abs(td["omega"])),
    )


@pytest.mark.parametrize("panel, protocol", [("a", "inertial"), ("b", "body")])
def test_gaits_with_a_symmetric_apex_have_a_symmetric_stance_in_the_reference(panel, protocol):
    """The scan's gaits are those whose apex pitch is 0 or π; the reference's stance from each
    is its own mirror image in time, as the reversibility argument says (section 2.3)."""
    h = figure5(panel, protocol)
    gaits = h.fixed_points(FIGURE_5[panel]["v"], progress=False)
    symmetric = symmetric_in_window(h, gaits.states)
    assert len(symmetric) >= 8
    for s in symmetric:
        assert reference_symmetry_defect(h, s) < 1e-7, s


@pytest.mark.parametrize(
    "panel, protocol, count", [("a", "inertial", 14), ("a", "body", 14), ("b", "body", 11)]
)
def test_the_scan_is_converged(panel, protocol, count):
    """A coarse and a fine base grid bracket the same symmetric gaits in the window: smooth
    residuals (5(a) inertial), a grazing family of fast-spinning gaits near δ = 0 (5(a) body),
    and a stiff pitch whose residuals oscillate on a scale finer than the coarse grid, resolved
    by halving its cells (5(b) body, multipliers up to 3000)."""
    h = figure5(panel, protocol)
    v = FIGURE_5[panel]["v"]
    coarse = h.fixed_points(v, scan=24, progress=False)
    fine = h.fixed_points(v, scan=(48, 40), progress=False)
    a, b = symmetric_in_window(h, coarse.states), symmetric_in_window(h, fine.states)
    assert len(a) == count
    np.testing.assert_allclose(a, b, atol=1e-8)


def test_the_energy_level_scan_finds_the_gait_of_its_energy():
    """The energy-level scan solves a quadratic in v² per touchdown: Figure 5(b)'s body gait is
    bracketed on its own energy level too, at its speed."""
    h = figure5("b", "body")
    at_speed = h.fixed_points(8.26, progress=False)
    i = find(at_speed, FIGURE_5B_BODY_GAIT)
    on_level = h.fixed_points(energy=float(at_speed.energy[i]), scan=16, progress=False)
    j = find(on_level, FIGURE_5B_BODY_GAIT)
    np.testing.assert_allclose(on_level.states[j], at_speed.states[i], atol=1e-8)
    without = h.fixed_points(energy=float(at_speed.energy[i]), scan=0, progress=False)
    assert np.max(np.abs(without.states[:, 1:] - FIGURE_5B_BODY_GAIT), axis=1).min() > 0.01


def test_energy_level_gaits_have_that_energy_and_include_the_speeds_gaits():
    h = figure5("a", "inertial")
    at_speed = h.fixed_points(7.93, progress=False)
    i = find(at_speed, FIGURE_5_GAIT["a", "inertial"])
    e = at_speed.energy[i]
    v, _, theta, omega = at_speed.states[i]
    assert e == pytest.approx(h.energy(v, theta, omega), rel=1e-15)
    assert e == pytest.approx(
        scipy_pitch.touchdown_energy(h.m, h.eta0, h.beta, h.g, h.d, h.inertia, h.protocol,
                                     v, 0.0, theta, omega), rel=1e-14)  # fmt: skip
    on_level = h.fixed_points(energy=e, progress=False)
    assert len(on_level) >= 1
    for k in range(len(on_level)):
        vk, _, tk, wk = on_level.states[k]
        assert h.energy(vk, tk, wk) == pytest.approx(e, rel=1e-12)
    j = find(on_level, at_speed.states[i, 1:])
    np.testing.assert_allclose(on_level.states[j], at_speed.states[i], atol=1e-9)
    np.testing.assert_allclose(on_level.multipliers[j], at_speed.multipliers[i], atol=1e-8)


def test_period_two_orbits_return_after_two_strides_not_one():
    h = figure5("a", "inertial")
    orbits = h.periodic_orbits(7.93, 2, progress=False)
    assert orbits
    for o in orbits[:4]:
        assert o.period == 2 and o.points.shape == (2, 4)
        first, second = o.points
        one = reference_step(h, first)
        two = reference_step(h, one)
        turn = 2 * math.pi * o.turns
        assert abs(two[1] - first[1]) < 1e-8
        assert abs(two[2] - turn - first[2]) < 1e-7
        assert abs(two[3] - first[3]) < 1e-7 * (1 + abs(first[3]))
        # The second stride is another state (least period 2), the orbit's other point.
        assert np.max(np.abs(one[1:] - first[1:])) > 1e-6
        assert abs(one[1] - second[1]) < 1e-8
        k = int(np.argmin(np.abs(o.eigenvalues - 1.0)))
        assert abs(o.eigenvalues[k] - 1.0) < 1e-7


def test_the_search_does_not_depend_on_the_thread_count():
    h = figure5("a", "body")
    one = h.fixed_points(7.93, n_threads=1, progress=False)
    two = h.fixed_points(7.93, n_threads=2, progress=False)
    np.testing.assert_array_equal(one.states, two.states)
    np.testing.assert_array_equal(one.multipliers, two.multipliers)


def test_progress_bar_counts_the_starts_and_closes(monkeypatch):
    import tqdm.auto

    monkeypatch.setattr(tqdm.auto, "tqdm", RecordingBar)
    RecordingBar.made.clear()
    figure5("a", "body").fixed_points(7.93, grid=5, scan=(8, 6), progress=True)
    # The scan: eight touchdown angles on each of the two apex pitches, each counted for its
    # nodes and for its share of the cells. Then the starts: the
    # scan's, two point-mass gaits times five rates and θ̇ = 0 (five is odd: 0 is among them),
    # and 16 touchdown angles at rest.
    scan, starts = RecordingBar.made
    assert (scan.total, scan.n, scan.closed, scan.unit) == (32, 32, True, "row")
    assert starts.total >= 26 and starts.n == starts.total and starts.closed
    assert starts.unit == "start"
    RecordingBar.made.clear()
    figure5("a", "body").fixed_points(7.93, grid=5, scan=0, progress=True)
    assert [(b.total, b.n, b.closed) for b in RecordingBar.made] == [(26, 26, True)]
    RecordingBar.made.clear()
    figure5("a", "body").fixed_points(7.93, grid=5, progress=False)
    assert RecordingBar.made == []


def test_energy_of_a_point_mass_and_its_gaits_at_an_energy():
    h = slipfast.Hopper(slipfast.LinearSpring(100.0), eta0=1.5, beta=1.25)
    e = h.energy(5.0)
    assert e == pytest.approx(0.5 * 25.0 + 9.81 * 1.5 * math.sin(1.25), rel=1e-15)
    by_energy = h.fixed_points(energy=e)
    by_speed = h.fixed_points(5.0)
    assert by_energy.v == pytest.approx(5.0, rel=1e-15)
    np.testing.assert_allclose(by_energy.delta, by_speed.delta, rtol=1e-12)
    orbits = h.periodic_orbits(None, 1, energy=e)
    np.testing.assert_allclose([o.points[0] for o in orbits], by_speed.delta, rtol=1e-12)


@pytest.mark.parametrize(
    "call, match",
    [
        (lambda h: h.fixed_points(), "exactly one of v and energy"),
        (lambda h: h.fixed_points(7.9, energy=50.0), "exactly one of v and energy"),
        (lambda h: h.fixed_points(-1.0), "v must be finite and > 0"),
        (lambda h: h.fixed_points(energy=math.nan), "energy must be finite and > 0"),
        (lambda h: h.fixed_points(7.9, stance="gravity-free"), "only the integrated stance"),
        (lambda h: h.fixed_points(7.9, guess=[0.1, 0.0]), r"shape \(k, 3\)"),
        (lambda h: h.fixed_points(7.9, guess=[0.1, math.inf, 0.0]), "guess must be finite"),
        (lambda h: h.fixed_points(7.9, grid=0), "grid"),
        (lambda h: h.periodic_orbits(7.9, 0), "period"),
        (lambda h: h.periodic_orbits(7.9, 65), "period"),
        (lambda h: h.fixed_points(7.9, n_threads=0), "n_threads"),
        (lambda h: h.fixed_points(7.9, scan=3), r"scan must be 0 or have nodes in \[4, 4096\]"),
        (lambda h: h.fixed_points(7.9, scan=(64, 5000)), r"\[4, 4096\]"),
        (lambda h: h.fixed_points(7.9, scan=(64,)), "scan must be an int or a pair"),
        (lambda h: h.fixed_points(7.9, scan=2.5), "scan must be an int or a pair"),
        (lambda h: h.fixed_points(7.9, scan=True), "scan must be an int or a pair"),
    ],
)
def test_bad_arguments_name_the_parameter(call, match):
    with pytest.raises(InvalidParameterError, match=match):
        call(figure5("a", "inertial"))


def test_point_mass_arguments_are_checked():
    h = slipfast.Hopper(slipfast.LinearSpring(100.0), eta0=1.5, beta=1.25)
    with pytest.raises(InvalidParameterError, match="guess is for a pitching hopper"):
        h.fixed_points(5.0, guess=[0.1, 0.0, 0.0])
    with pytest.raises(InvalidParameterError, match="scan is for a pitching hopper"):
        h.fixed_points(5.0, scan=32)
    with pytest.raises(InvalidParameterError, match="potential energy"):
        h.fixed_points(energy=1.0)
    with pytest.raises(InvalidParameterError, match="pitch state"):
        h.energy(5.0, theta=0.1)


FIGURE_5A_GAIT = (0.147, -0.0103, -0.0871)


def test_speed_branch_points_are_reference_gaits_and_bifurcations_are_located():
    """Figure 5(a)'s gait continued in v over [6, 12]: the branch folds back onto the upper
    branch. Its points are fixed points of the reference, its bifurcations have a multiplier at
    1 or −1 or a complex pair on the unit circle, and at the saddle node the energy along the
    branch turns (μ = 1 is a fold in energy)."""
    h = figure5("a", "inertial")
    b = h.branch(FIGURE_5A_GAIT, 7.93, (6.0, 12.0))
    assert len(b) > 20
    assert [e.reason for e in b.ends] == ["bound", "bound"]
    for k in np.linspace(0, len(b) - 1, 5).astype(int):
        state = b.states[k]
        assert state[0] == pytest.approx(b.p[k], rel=1e-14)
        back = reference_step(h, state)
        np.testing.assert_allclose(back[1:], state[1:], atol=1e-8)
    kinds = [x.kind for x in b.bifurcations]
    assert "saddle-node" in kinds and "torus" in kinds and "period-doubling" in kinds
    for x in b.bifurcations:
        mu = x.multipliers
        if x.kind == "saddle-node":
            assert np.min(np.abs(mu - 1.0)) < 1e-8
        elif x.kind == "period-doubling":
            assert np.min(np.abs(mu + 1.0)) < 1e-8
        else:
            pair = mu[np.abs(mu.imag) > 1e-6]
            assert pair.size == 2 and np.all(np.abs(np.abs(pair) - 1.0) < 1e-8)
    sn = next(x for x in b.bifurcations if x.kind == "saddle-node")
    energies = np.array([h.energy(s[0], s[2], s[3]) for s in b.states])
    e_sn = h.energy(sn.state[0], sn.state[2], sn.state[3])
    near = np.abs(b.p - sn.p) < 0.3
    side = np.sign(energies[near] - e_sn)
    assert np.all(side == side[0])


def test_the_torus_bifurcation_is_one_of_the_reference_map():
    h = figure5("a", "inertial")
    b = h.branch(FIGURE_5A_GAIT, 7.93, (6.0, 12.0))
    torus = next(x for x in b.bifurcations if x.kind == "torus")
    ref = np.linalg.eigvals(reference_jacobian(h, torus.state))
    pair = ref[np.abs(ref.imag) > 1e-6]
    assert pair.size == 2
    # The extrapolated differences are good to ~1e-8 here (see reference_jacobian).
    assert np.all(np.abs(np.abs(pair) - 1.0) < 1e-6), ref


def test_energy_and_stiffness_branches_are_gaits_of_their_level_and_hopper():
    h = figure5("a", "body")
    gaits = h.fixed_points(7.93, progress=False)
    i = find(gaits, FIGURE_5_GAIT["a", "body"])
    start = gaits.states[i, 1:]
    e0 = float(gaits.energy[i])
    by_energy = h.branch(start, e0, (e0 - 3.0, e0 + 3.0), parameter="energy")
    for k in np.linspace(0, len(by_energy) - 1, 4).astype(int):
        v, _, theta, omega = by_energy.states[k]
        assert h.energy(v, theta, omega) == pytest.approx(by_energy.p[k], rel=1e-12)
    by_k = h.branch(start, 100.0, (90.0, 110.0), parameter="k", v=7.93)
    for k in np.linspace(0, len(by_k) - 1, 3).astype(int):
        stiff = h.replace(spring=slipfast.LinearSpring(float(by_k.p[k])))
        state = by_k.states[k]
        assert state[0] == 7.93
        back = reference_step(stiff, state)
        np.testing.assert_allclose(back[1:], state[1:], atol=1e-8)


def test_pitching_branch_arguments_are_checked():
    h = figure5("a", "inertial")
    with pytest.raises(InvalidParameterError, match=r"\(delta, theta, omega\)"):
        h.branch(0.147, 7.93, (6.0, 12.0))
    with pytest.raises(InvalidParameterError, match="v must not be given"):
        h.branch(FIGURE_5A_GAIT, 50.0, (40.0, 60.0), parameter="energy", v=7.9)
    with pytest.raises(InvalidParameterError, match="at"):
        h.branch(FIGURE_5A_GAIT, 13.0, (6.0, 12.0))
    with pytest.raises(InvalidParameterError, match="pitching"):
        h.bifurcation_diagram((6.0, 12.0))
    point = slipfast.Hopper(slipfast.LinearSpring(100.0), eta0=1.5, beta=1.25)
    with pytest.raises(InvalidParameterError, match="energy"):
        point.branch(0.3, 50.0, (40.0, 60.0), parameter="energy")


def clustered_delta(beta: float, n: int, i: int) -> float:
    """The scan's i-th of n touchdown angles, clustered towards both ends of (0, β)."""
    u = i / (n + 1)
    return beta * u * u * (3 - 2 * u)


@pytest.mark.parametrize("scan, nodes", [(None, (32, 32)), (24, (24, 24)), ((20, 12), (20, 12))])
def test_the_window_is_the_grid_the_scan_searched(scan, nodes):
    """The window reports the grid the scan ran on: the nodes given (32 by default), the δ of
    its first and last node, one turn per flight either way, the multiplier bound 10⁵ and six
    halvings."""
    h = figure5("a", "inertial")
    given = {} if scan is None else {"scan": scan}
    w = h.fixed_points(7.93, progress=False, **given).window
    assert isinstance(w, slipfast.SymmetricWindow)
    n = nodes[0]
    assert w.nodes == nodes
    assert w.delta == (clustered_delta(h.beta, n, 1), clustered_delta(h.beta, n, n))
    assert (w.turns_per_flight, w.max_multiplier, w.halvings) == (1.0, 1e5, 6)


def test_without_the_scan_there_is_no_window_and_nothing_is_certified():
    h = figure5("a", "inertial")
    gaits = h.fixed_points(7.93, scan=0, progress=False)
    assert gaits.window is None
    assert len(gaits) > 0
    assert np.all(gaits.source == "multi-start") and not np.any(gaits.certified)
    # Figure 5(a)'s gait is symmetric, but without the scan it is the multi-start's.
    i = find(gaits, FIGURE_5_GAIT["a", "inertial"])
    assert reference_symmetry_defect(h, gaits.states[i]) < 1e-7


def test_the_symmetric_gaits_of_the_window_are_certified_and_the_rest_are_not():
    """Figure 5(a), inertial: each gait is certified exactly when it came from the scan and is a
    symmetric gait inside the window (apex pitch 0 or π, δ in range, |s| ≤ π, multipliers
    within the bound), and every such gait the multi-start finds, the scan finds too. The
    certified gaits' stances are their own mirror images in the reference. The symmetric gaits
    with more than a turn per flight lie outside the window: only the multi-start finds
    them, and they are not certified."""
    h = figure5("a", "inertial")
    gaits = h.fixed_points(7.93, progress=False)
    w = gaits.window
    outside = 0
    for k, state in enumerate(gaits.states):
        apex, s = apex_pitch(h, state)
        symmetric = min(abs(apex), math.pi - abs(apex)) < 1e-6
        inside = (
            symmetric
            and abs(s) <= math.pi * w.turns_per_flight
            and w.delta[0] <= state[1] <= w.delta[1]
            and np.max(np.abs(gaits.multipliers[k])) <= w.max_multiplier
        )
        if inside:
            assert gaits.source[k] == "symmetric scan", state
        assert gaits.certified[k] == inside, (state, gaits.source[k])
        if gaits.certified[k]:
            assert reference_symmetry_defect(h, state) < 1e-7, state
        if symmetric and abs(s) > math.pi and gaits.source[k] == "multi-start":
            assert reference_symmetry_defect(h, state) < 1e-7, state
            outside += 1
    assert outside >= 3 and np.sum(gaits.certified) >= 10
    # Figure 5(a)'s gait: the multi-start finds it too (scan=0, above); it counts as the scan's.
    i = find(gaits, FIGURE_5_GAIT["a", "inertial"])
    assert gaits.source[i] == "symmetric scan" and gaits.certified[i]


def test_asymmetric_gaits_come_from_the_multistart_and_are_not_certified():
    """Figure 5(b), body protocol: besides the scan's symmetric gaits the multi-start finds
    asymmetric ones, whose apex pitch is neither 0 nor π and whose stance in the reference is
    not its own mirror image. None is certified."""
    h = figure5("b", "body")
    gaits = figure_5b_body_gaits()
    asymmetric = []
    for k, state in enumerate(gaits.states):
        apex, _ = apex_pitch(h, state)
        if min(abs(apex), math.pi - abs(apex)) > 0.1:
            asymmetric.append(k)
            assert not gaits.certified[k]
    from_multistart = [k for k in asymmetric if gaits.source[k] == "multi-start"]
    assert from_multistart
    for k in from_multistart:
        assert reference_symmetry_defect(h, gaits.states[k]) > 1e-3
    # The gait only the scan brackets (see above) is certified.
    j = find(gaits, FIGURE_5B_BODY_GAIT)
    assert gaits.source[j] == "symmetric scan" and gaits.certified[j]


def test_a_coarse_grid_says_where_it_is_unresolved():
    """Figure 5(b)'s stiff pitch on a base grid of 4 nodes per axis: cells stay unresolved
    after the last halving, and the grid certifies fewer gaits than the default one, which
    resolves every cell where a gait may lie."""
    h = figure5("b", "body")
    fine = figure_5b_body_gaits()
    coarse = h.fixed_points(8.26, scan=4, grid=1, progress=False)
    assert fine.window.unresolved == 0 and coarse.window.unresolved > 0
    certified = fine.states[fine.certified]
    found = coarse.states[coarse.certified]
    assert 0 < len(found) < len(certified)
    for state in found:
        assert np.min(np.max(np.abs(certified - state), axis=1)) < 1e-8


def test_the_repr_states_the_window():
    h = figure5("a", "inertial")
    gaits = h.fixed_points(7.93, scan=(20, 12), progress=False)
    w = gaits.window
    lo, hi = (f"{x:.6g}" for x in w.delta)
    assert repr(w) == (
        f"SymmetricWindow(δ in [{lo}, {hi}], at most 1 turn per flight either way, "
        "multipliers |μ| ≤ 100000; base grid 20 × 12 halved up to 6 times, 0 cells unresolved)"
    )
    assert f"window={w!r}" in repr(gaits)
    assert "window=None" in repr(h.fixed_points(7.93, scan=0, progress=False))
