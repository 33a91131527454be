"""Pictures of simulated runs (slipfast.plot.motion): the artists hold the run's samples."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import contextlib
import doctest
import math
import warnings

import matplotlib.pyplot as plt
import numpy as np
import pytest

import slipfast
import slipfast.plot.motion as plot_module
from slipfast import Status
from slipfast.plot.motion import phase_portrait, pitch, trajectory

ETA0, BETA = 1.5, 1.0  # Figures 4(d) and 5: k = 100, m = 1, η0 = 1.5, β = 1
FIG5A = {"d": 0.015, "inertia": 2.25e-2}
FIG5A_TOUCHDOWN = (7.93, 0.147, -0.0103, -0.0871)  # (v̄, δ, θ, θ̇) near the period-1 gait


def hopper(k=100.0, **kw):
    return slipfast.Hopper(slipfast.LinearSpring(k), **{"eta0": ETA0, "beta": BETA, **kw})


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    plt.close("all")


@pytest.fixture(scope="module")
def figure_4d():
    """Figure 4(d): the stable gait of k = 100, β = 1 at v̄ = 8, gravity in stance."""
    h = hopper()
    delta = float(h.fixed_points(8.0, stance="gravity").delta[0])
    run = h.simulate(8.0, delta, strides=3, stance="gravity")
    assert run.status == Status.OK and run.strides == 3
    return run


@pytest.fixture(scope="module")
def figure_5a():
    run = hopper(**FIG5A).simulate(*FIG5A_TOUCHDOWN, strides=3)
    assert run.status == Status.OK and run.strides == 3
    return run


@contextlib.contextmanager
def no_warnings():
    """Warnings are errors, while drawing and while rendering (missing glyphs warn there)."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        yield
        for number in plt.get_fignums():
            plt.figure(number).canvas.draw()


def lines(ax, gid):
    return [line for line in ax.get_lines() if line.get_gid() == gid]


def patches(ax, gid):
    return [patch for patch in ax.patches if patch.get_gid() == gid]


# ------------------------------------------------------------------------------ trajectory


def test_trajectory_draws_stance_dash_dotted_and_flight_solid(figure_4d):
    run = figure_4d
    with no_warnings():
        ax = trajectory(run)
    stances, flights = lines(ax, "com-stance"), lines(ax, "com-flight")
    assert len(stances) == len(flights) == 3
    for i, (stance, flight) in enumerate(zip(stances, flights, strict=True)):
        assert stance.get_linestyle() == "-."
        assert flight.get_linestyle() == "-"
        np.testing.assert_array_equal(stance.get_xdata(), run.stance(i).x)
        np.testing.assert_array_equal(stance.get_ydata(), run.stance(i).y)
        np.testing.assert_array_equal(flight.get_xdata(), run.flight(i).x)
        np.testing.assert_array_equal(flight.get_ydata(), run.flight(i).y)
    # The phases together are the whole run, in one colour.
    assert sum(len(line.get_xdata()) for line in stances + flights) == len(run.samples)
    assert len({line.get_color() for line in stances + flights}) == 1
    assert ax.get_aspect() == 1.0
    assert "(m)" in ax.get_xlabel() and "(m)" in ax.get_ylabel()


def test_touchdown_height_is_one_dotted_line_at_eta0_sin_beta(figure_4d):
    with no_warnings():
        ax = trajectory(figure_4d)
    (line,) = lines(ax, "touchdown-height")
    assert line.get_linestyle() == ":"
    np.testing.assert_allclose(line.get_ydata(), ETA0 * math.sin(BETA), rtol=1e-12)
    # Across the axes (axes coordinates), as in Figures 6 and 10.
    np.testing.assert_array_equal(line.get_xdata(), [0.0, 1.0])
    # The path touches it at every touchdown: the centre of mass is the hip for d = 0.
    for i in range(1, 3):
        assert abs(figure_4d.stance(i).y[0] - ETA0 * math.sin(BETA)) < 1e-12


def test_no_hip_for_a_point_mass_and_no_touchdown_line_when_not_asked(figure_4d):
    with no_warnings():
        ax = trajectory(figure_4d, touchdown_height=False)
    assert not lines(ax, "hip-stance") and not lines(ax, "hip-flight")
    assert not lines(ax, "touchdown-height")
    assert {line.get_gid() for line in ax.get_lines()} == {"com-stance", "com-flight"}


def test_hip_path_of_a_pitching_hopper_in_another_colour(figure_5a):
    run = figure_5a
    with no_warnings():
        ax = trajectory(run)
    hip_stances, hip_flights = lines(ax, "hip-stance"), lines(ax, "hip-flight")
    assert len(hip_stances) == len(hip_flights) == 3
    for i, (stance, flight) in enumerate(zip(hip_stances, hip_flights, strict=True)):
        assert stance.get_linestyle() == "-." and flight.get_linestyle() == "-"
        np.testing.assert_array_equal(stance.get_xdata(), run.stance(i).hip_x)
        np.testing.assert_array_equal(stance.get_ydata(), run.stance(i).hip_y)
        np.testing.assert_array_equal(flight.get_xdata(), run.flight(i).hip_x)
        np.testing.assert_array_equal(flight.get_ydata(), run.flight(i).hip_y)
    hips = hip_stances + hip_flights
    s = run.samples
    # The hip is not the centre of mass here (d = 0.015 moves it up by about d).
    np.testing.assert_allclose(s.hip_y - s.y, 0.015, rtol=1e-3)
    com_colour = lines(ax, "com-stance")[0].get_color()
    assert {line.get_color() for line in hips} == {hips[0].get_color()} != {com_colour}
    # The inertial protocol: every hip touchdown at η0 sin β.
    (height,) = lines(ax, "touchdown-height")
    np.testing.assert_allclose(height.get_ydata(), ETA0 * math.sin(BETA), rtol=1e-12)
    with no_warnings():
        bare = trajectory(run, hip=False)
    assert not lines(bare, "hip-stance") and not lines(bare, "hip-flight")


def test_body_protocol_touchdown_heights_follow_the_pitch():
    """Body protocol: touchdown n is at η0 sin(β − θ_n); a segment over each flight."""
    run = hopper(**FIG5A, protocol="body").simulate(*FIG5A_TOUCHDOWN, strides=3)
    assert run.status == Status.OK
    with no_warnings():
        ax = trajectory(run)
    (line,) = lines(ax, "touchdown-height")
    assert line.get_linestyle() == ":"
    x = np.asarray(line.get_xdata(), dtype=float).reshape(-1, 3)
    y = np.asarray(line.get_ydata(), dtype=float).reshape(-1, 3)
    assert np.isnan(x[:, 2]).all() and np.isnan(y[:, 2]).all()
    expected = ETA0 * np.sin(BETA - run.touchdown_theta[1:])
    np.testing.assert_allclose(y[:, 0], expected, rtol=1e-9)
    np.testing.assert_array_equal(y[:, 0], y[:, 1])
    assert np.ptp(expected) > 1e-3  # the heights do move: one line would be wrong
    for i in range(3):
        flight = run.flight(i)
        np.testing.assert_array_equal(x[i, :2], flight.hip_x[[0, -1]])


def test_a_stumble_is_drawn_to_the_ground():
    run = hopper(k=60.0, beta=1.1).simulate(6.0, 0.2, strides=2, stance="gravity")
    assert run.status == Status.STUMBLE
    with no_warnings():
        ax = trajectory(run)
    last = lines(ax, "com-flight")[-1]
    assert abs(last.get_ydata()[-1]) < 1e-9
    (height,) = lines(ax, "touchdown-height")
    np.testing.assert_allclose(height.get_ydata(), ETA0 * math.sin(1.1), rtol=1e-12)


def legend_entries(ax):
    legend = ax.get_legend()
    return {t.get_text(): h for t, h in zip(legend.get_texts(), legend.legend_handles, strict=True)}


def test_the_legend_names_the_path_the_line_styles_and_the_touchdown_height(figure_4d):
    with no_warnings():
        ax = trajectory(figure_4d)
    entries = legend_entries(ax)
    assert list(entries) == ["centre of mass", "stance", "flight", "touchdown height"]
    com = lines(ax, "com-stance")[0]
    # The path's key is its colour, solid: not its first line, which is a stance.
    assert entries["centre of mass"].get_color() == com.get_color()
    assert entries["centre of mass"].get_linestyle() == "-"
    assert entries["stance"].get_linestyle() == "-." and entries["flight"].get_linestyle() == "-"
    assert entries["touchdown height"].get_linestyle() == ":"
    # The keys of the styles are no lines of the axes.
    assert {line.get_gid() for line in ax.get_lines()} == {
        "com-stance", "com-flight", "touchdown-height",
    }  # fmt: skip
    with no_warnings():
        bare = trajectory(figure_4d, legend=False, touchdown_height=False)
    assert bare.get_legend() is None


def test_a_pitching_hoppers_legend_names_the_hip_in_its_colour(figure_5a):
    with no_warnings():
        ax = trajectory(figure_5a)
    entries = legend_entries(ax)
    assert list(entries) == ["centre of mass", "hip", "stance", "flight", "touchdown height"]
    assert entries["hip"].get_color() == lines(ax, "hip-flight")[0].get_color()


def test_trajectory_draws_on_the_axes_given(figure_4d):
    _, given = plt.subplots()
    before = plt.get_fignums()
    with no_warnings():
        ax = trajectory(figure_4d, ax=given)
    assert ax is given and plt.get_fignums() == before
    assert len(lines(given, "com-stance")) == 3


# ------------------------------------------------------------------------------- pitch


def test_pitch_panels_hold_theta_and_its_rate(figure_5a):
    run = figure_5a
    with no_warnings():
        top, bottom = pitch(run)
    s = run.samples
    (theta,) = lines(top, "theta")
    (omega,) = lines(bottom, "omega")
    np.testing.assert_array_equal(theta.get_xdata(), s.t)
    np.testing.assert_array_equal(theta.get_ydata(), s.theta)
    np.testing.assert_array_equal(omega.get_xdata(), s.t)
    np.testing.assert_array_equal(omega.get_ydata(), s.omega)
    # Figure 5(a) pitches slowly: θ stays near its touchdown value −0.0103.
    assert np.max(np.abs(s.theta)) < 0.05
    assert top.get_shared_x_axes().joined(top, bottom)
    assert "θ" in top.get_ylabel() and "θ̇" in bottom.get_ylabel()
    assert "t" in bottom.get_xlabel()


def test_pitch_shades_the_stances_in_both_panels(figure_5a):
    run = figure_5a
    with no_warnings():
        panels = pitch(run)
    intervals = [(run.stance(i).t[0], run.stance(i).t[-1]) for i in range(3)]
    for panel in panels:
        shaded = patches(panel, "stance")
        assert len(shaded) == 3
        got = [(p.get_x(), p.get_x() + p.get_width()) for p in shaded]
        np.testing.assert_allclose(got, intervals, rtol=0, atol=1e-12)
        # Light and beneath the curve.
        assert all(p.get_zorder() < 1 for p in shaded)
        assert all(np.mean(p.get_facecolor()[:3]) > 0.8 for p in shaded)
    # The flights are not shaded: the first flight starts where the first stance ends.
    assert run.flight(0).t[-1] > intervals[0][1] + 0.1


def test_each_pitch_panel_names_the_shading(figure_5a):
    with no_warnings():
        panels = pitch(figure_5a)
    for panel in panels:
        (stance,) = panel.get_legend().legend_handles
        assert panel.get_legend().get_texts()[0].get_text() == "stance"
        assert stance.get_facecolor() == patches(panel, "stance")[0].get_facecolor()
    with no_warnings():
        bare = pitch(figure_5a, legend=False)
    assert bare[0].get_legend() is None and bare[1].get_legend() is None


def test_pitch_draws_on_the_axes_given(figure_5a):
    _, given = plt.subplots(2, 1)
    with no_warnings():
        got = pitch(figure_5a, axes=given)
    assert got[0] is given[0] and got[1] is given[1]
    assert lines(given[0], "theta") and lines(given[1], "omega")
    with pytest.raises(slipfast.InvalidParameterError, match="two"):
        pitch(figure_5a, axes=[given[0]])


def test_pitch_of_a_point_mass_raises(figure_4d):
    # d = 0: the samples hold θ = θ̇ = 0, not a pitch motion.
    assert not figure_4d.samples.theta.any() and not figure_4d.samples.omega.any()
    with pytest.raises(slipfast.InvalidParameterError, match="d > 0"):
        pitch(figure_4d)
    assert plt.get_fignums() == []


# ------------------------------------------------------------------------ phase portrait


@pytest.fixture(scope="module")
def figure_2c():
    """Figure 2(c): k = 65.4 (γ = 10), m = 1, η0 = 1.5, β = π/4; integrable and full stance.

    The caption gives no touchdown state and these parameters have no gait; one stance each.
    """
    h = slipfast.Hopper(slipfast.LinearSpring(65.4), eta0=ETA0, beta=math.pi / 4)
    free = h.simulate(5.0, 0.2, stance="gravity-free", points=200)
    full = h.simulate(5.0, 0.2, stance="gravity", points=200)
    assert len(free.stance(0)) == len(full.stance(0)) == 200
    return free, full


def test_phase_portrait_is_zeta_dot_against_zeta(figure_2c):
    free, _ = figure_2c
    with no_warnings():
        ax = phase_portrait(free)
    (line,) = lines(ax, "phase-portrait")
    stance = free.stance(0)
    np.testing.assert_array_equal(line.get_xdata(), stance.zeta)
    np.testing.assert_array_equal(line.get_ydata(), stance.zeta_dot)
    # Orientation: ζ on the abscissa, from η0 (touchdown, compressing) back to η0.
    x, y = line.get_xdata(), line.get_ydata()
    assert abs(x[0] - ETA0) < 1e-12 and abs(x[-1] - ETA0) < 1e-9
    assert y[0] < 0 < y[-1] and np.all(x <= ETA0 + 1e-12)
    assert ax.get_xlabel().startswith("ζ ") and ax.get_ylabel().startswith("ζ̇")
    assert ax.get_legend() is None


def test_phase_portraits_of_both_stances_on_one_axes(figure_2c):
    free, full = figure_2c
    with no_warnings():
        ax = phase_portrait(free, label="integrable")
        again = phase_portrait(full, ax=ax, label="with gravity", linestyle="--")
    assert again is ax
    integrable, gravity = lines(ax, "phase-portrait")
    np.testing.assert_array_equal(gravity.get_xdata(), full.stance(0).zeta)
    np.testing.assert_array_equal(gravity.get_ydata(), full.stance(0).zeta_dot)
    assert integrable.get_linestyle() == "-" and gravity.get_linestyle() == "--"
    assert integrable.get_color() != gravity.get_color()
    assert [t.get_text() for t in ax.get_legend().get_texts()] == ["integrable", "with gravity"]
    # γ = 10: gravity compresses the leg further at midstance (Figure 2(c)).
    assert np.min(gravity.get_xdata()) < np.min(integrable.get_xdata()) - 0.05


def test_phase_portrait_of_a_later_stance_and_bad_strides():
    # Off the gait (δ0 = 0.3 at v = 8, Figure 4(d)'s hopper) the stances differ.
    run = hopper().simulate(8.0, 0.3, strides=3, stance="gravity")
    assert run.status == Status.OK
    with no_warnings():
        ax = phase_portrait(run, stride=2)
    (line,) = lines(ax, "phase-portrait")
    np.testing.assert_array_equal(line.get_xdata(), run.stance(2).zeta)
    np.testing.assert_array_equal(line.get_ydata(), run.stance(2).zeta_dot)
    assert abs(np.min(run.stance(2).zeta) - np.min(run.stance(0).zeta)) > 1e-3
    for bad in (3, -1, 0.5, True):
        with pytest.raises(slipfast.InvalidParameterError, match="stride"):
            phase_portrait(run, stride=bad)


def test_docstring_examples_run():
    result = doctest.testmod(plot_module, optionflags=doctest.ELLIPSIS)
    assert result.attempted > 0 and result.failed == 0
