"""A new user's mistakes, caught the same way everywhere, with a message that says what to do."""

from __future__ import annotations

import math
import sys

import numpy as np
import pytest

import slipfast

FIG7 = slipfast.Hopper(slipfast.LinearSpring(10.0), eta0=1.5, beta=math.pi / 4)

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
