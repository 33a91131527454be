"""A nondimensional hopper says so, and its pictures are labelled in η0, v0 and t0."""

from __future__ import annotations

import pickle
import re

import matplotlib
import numpy as np
import pytest

import slipfast
from slipfast import plot

matplotlib.use("Agg")
import matplotlib.pyplot as plt

# Figure 14's hopper at one point of its sheet, and a physical one of the same groups.
UNIT = slipfast.Hopper.from_groups(k_tilde=4.5, g_tilde=0.3, beta=1.25)
PHYSICAL = slipfast.Hopper(slipfast.LinearSpring(100.0), eta0=1.5, beta=1.25)
PITCHING = slipfast.Hopper.from_groups(
    k_tilde=4.5, g_tilde=0.3, beta=1.0, d_tilde=0.01, inertia_tilde=0.01
)
DIMENSIONAL = re.compile(r"\((?:m|s|m/s|rad/s|J|N/m|kg|m/s²)\)")


def test_the_groups_make_a_hopper_that_says_it_is_nondimensional():
    assert UNIT.units == "nondimensional" and PHYSICAL.units == "SI"
    assert PHYSICAL.groups(5.0).hopper().units == "nondimensional"
    assert UNIT.replace(beta=1.0).units == "nondimensional"
    assert pickle.loads(pickle.dumps(UNIT)) == UNIT
    assert "units='nondimensional'" in repr(UNIT) and "units" not in repr(PHYSICAL)
    # The same numbers read in other units are another hopper, with the same maps.
    same = slipfast.Hopper(UNIT.spring, m=1.0, eta0=1.0, beta=1.25, g=0.3)
    assert same != UNIT and same.replace(units="nondimensional") == UNIT
    assert same.return_map(1.0, 0.3).sweep == UNIT.return_map(1.0, 0.3).sweep


def test_a_crafted_pickle_state_may_give_the_units_and_they_are_checked():
    base = {"spring": UNIT.spring, "m": 1.0, "eta0": 1.0, "beta": 1.25, "g": 0.3, "d": 0.0,
            "inertia": None, "protocol": "inertial"}  # fmt: skip
    for units in ("SI", "nondimensional"):
        h = slipfast.Hopper.__new__(slipfast.Hopper)
        h.__setstate__({**base, "units": units})
        assert h.units == units
    h = slipfast.Hopper.__new__(slipfast.Hopper)
    h.__setstate__(base)  # a state from before units existed reads as SI
    assert h.units == "SI"
    with pytest.raises(slipfast.InvalidParameterError, match="units must be one of"):
        slipfast.Hopper.__new__(slipfast.Hopper).__setstate__({**base, "units": "cgs"})
    with pytest.raises(pickle.UnpicklingError, match="optionally units"):
        slipfast.Hopper.__new__(slipfast.Hopper).__setstate__({**base, "colour": "red"})


def test_units_are_checked():
    with pytest.raises(slipfast.InvalidParameterError, match="units must be one of"):
        slipfast.Hopper(slipfast.LinearSpring(1.0), eta0=1.0, beta=1.0, units="cgs")
    with pytest.raises(TypeError, match="units"):
        slipfast.Hopper(slipfast.LinearSpring(1.0), eta0=1.0, beta=1.0, units=1)


def test_results_and_trajectories_carry_the_units():
    assert UNIT.lyapunov([1.0], n_max=20, progress=False).attrs["units"] == "nondimensional"
    assert PHYSICAL.lyapunov([5.0], n_max=20, progress=False).attrs["units"] == "SI"
    assert UNIT.simulate(1.0, 0.3).units == "nondimensional"
    assert PHYSICAL.simulate(5.0, 0.3).units == "SI"


def _labels(ax):
    return [ax.get_xlabel(), ax.get_ylabel()]


def _drawings(hopper, v):
    """Every picture whose axes carry a unit, for ``hopper`` at speed ``v``."""
    gait = hopper.fixed_points(v, stance="gravity").delta
    run = hopper.simulate(v, float(gait[0]), strides=2, stance="gravity")
    speeds = np.linspace(0.9 * v, 1.1 * v, 5)
    yield plot.trajectory(run)
    yield plot.phase_portrait(run)
    yield plot.lyapunov(hopper.lyapunov(speeds, n_max=50, progress=False))
    yield plot.orbit_diagram(hopper.orbit_diagram(speeds, transient=10, keep=5, progress=False))
    yield plot.basins(hopper.basins(speeds[:, None], gait[None, :], n_max=20, progress=False))
    yield plot.bifurcation_diagram(
        hopper.bifurcation_diagram((0.8 * v, 1.2 * v), gap_samples=5, progress=False)
    )


@pytest.mark.parametrize(("hopper", "v"), [(UNIT, 1.0), (PHYSICAL, 5.0)], ids=["unit", "SI"])
def test_axis_labels_follow_the_hoppers_units(hopper, v):
    for ax in _drawings(hopper, v):
        labels = _labels(ax)
        if hopper.units == "SI":
            assert any(DIMENSIONAL.search(x) for x in labels), labels
        else:
            assert not any(DIMENSIONAL.search(x) for x in labels), labels
            assert any(re.search(r"/ (?:η0|v0|t0)|t0 / η0", x) for x in labels), labels
        plt.close(ax.figure)


def test_the_pitch_of_a_nondimensional_body_is_in_t0():
    run = PITCHING.simulate(1.0, 0.15, 0.0, 0.0, strides=2)
    assert run.units == "nondimensional" and run.strides >= 1
    top, bottom = plot.pitch(run)
    assert bottom.get_xlabel() == "t / t0" and "t0" in bottom.get_ylabel()
    plt.close(top.figure)
