"""Sweeps as labelled data: xarray Datasets with named dimensions, and their netCDF round trip."""

from __future__ import annotations

import math

import numpy as np
import pytest

import slipfast

xr = pytest.importorskip("xarray")

# Figure 7's hopper: k = 10, η0 = 1.5, β = π/4 (gravity-free map).
FIG7 = slipfast.Hopper(slipfast.LinearSpring(10.0), eta0=1.5, beta=math.pi / 4)


def roundtrip(ds, tmp_path):
    path = tmp_path / "sweep.nc"
    ds.to_netcdf(path, engine="scipy")
    with xr.open_dataset(path, engine="scipy") as back:
        xr.testing.assert_identical(ds, back.load())


def test_lyapunov_sweep_is_labelled_by_speed_with_the_hoppers_parameters(tmp_path):
    v = np.linspace(3.8, 3.9, 5)
    ly = FIG7.lyapunov(v, n_max=200, progress=False)
    ds = ly.to_dataset()
    assert ds["exponent"].dims == ("v",)
    np.testing.assert_array_equal(ds["v"], v)
    np.testing.assert_array_equal(ds["exponent"], ly.exponent)
    np.testing.assert_array_equal(ds["iterations"], ly.iterations)
    assert float(ds["delta0"]) == FIG7.beta / 2
    assert ds.attrs["k"] == 10.0 and ds.attrs["eta0"] == 1.5 and ds.attrs["beta"] == FIG7.beta
    assert ds.attrs["stance"] == "gravity-free" and ds.attrs["n_max"] == 200
    assert "rtol" not in ds.attrs  # the gravity-free map has no integrator
    roundtrip(ds, tmp_path)


def test_the_integrated_stance_records_its_tolerances():
    # Figure 4(d)'s hopper at v = 8, where the exact map has a stable gait.
    h = slipfast.Hopper(slipfast.LinearSpring(100.0), eta0=1.5, beta=1.0)
    ly = h.lyapunov(8.0, n_max=20, stance="gravity", rtol=1e-9, progress=False)
    ds = ly.to_dataset()
    assert ly.status == slipfast.Status.OK
    assert ds["exponent"].dims == () and float(ds["exponent"]) == ly.exponent
    assert ds.attrs["rtol"] == 1e-9 and ds.attrs["method"] == "dop853"


def test_a_basin_grid_has_dimensions_v_and_delta0(tmp_path):
    v = np.linspace(3.8, 3.9, 4)
    d0 = np.linspace(0.1, 0.6, 3)
    b = FIG7.basins(v[:, None], d0[None, :], n_max=100, progress=False)
    ds = b.to_dataset()
    assert ds["period"].dims == ("v", "delta0")
    np.testing.assert_array_equal(ds["v"], v)
    np.testing.assert_array_equal(ds["delta0"], d0)
    for name in ("period", "status", "strides", "delta"):
        np.testing.assert_array_equal(ds[name], getattr(b, name))
    # netCDF-3 has no unsigned integers.
    assert ds["period"].dtype == np.int32 and ds.attrs["k_max"] == 16
    roundtrip(ds, tmp_path)


def test_starts_that_are_not_a_grid_share_one_point_dimension():
    v = np.array([3.8, 3.85, 3.9])
    d0 = np.array([0.2, 0.3, 0.4])
    ds = FIG7.basins(v, d0, n_max=50, progress=False).to_dataset()
    assert ds["period"].dims == ("point",)
    np.testing.assert_array_equal(ds["v"], v)
    np.testing.assert_array_equal(ds["delta0"], d0)
    assert ds["v"].dims == ("point",)


def test_a_bifurcation_diagram_keeps_its_ragged_branches_and_bifurcations(tmp_path):
    d = FIG7.bifurcation_diagram((3.0, 5.0), progress=False)
    ds = d.to_dataset()
    assert ds.sizes["point"] == sum(len(b) for b in d.branches)
    for i, br in enumerate(d.branches):
        on = ds["branch"].values == i
        np.testing.assert_array_equal(ds["p"].values[on], br.p)
        np.testing.assert_array_equal(ds["delta"].values[on], br.delta)
        np.testing.assert_array_equal(ds["stable"].values[on], br.stable.astype(np.int8))
    assert list(ds["bifurcation_kind"].values) == [b.kind for b in d.bifurcations]
    np.testing.assert_array_equal(ds["gap_onsets"], d.gap_onsets)
    np.testing.assert_array_equal(ds["gap_upper"], d.gap_upper)
    assert ds.attrs["parameter"] == "v" and ds.attrs["range_hi"] == 5.0
    roundtrip(ds, tmp_path)


def test_an_orbit_diagram_is_points_over_speed_and_stride(tmp_path):
    od = FIG7.orbit_diagram(np.array([3.8, 3.9]), keep=4, progress=False)
    ds = od.to_dataset()
    assert ds["points"].dims == ("v", "stride")
    np.testing.assert_array_equal(ds["points"], od.points)
    assert ds.attrs["transient"] == 1000
    roundtrip(ds, tmp_path)


def test_a_sheet_has_its_points_and_boundaries(tmp_path):
    s = slipfast.sheet(
        slipfast.LinearSpring, 1.25, (0.3, 20.0), [0.1, 0.5], gap_samples=3,
        stance="gravity-free", progress=False,
    )  # fmt: skip
    ds = s.to_dataset()
    k, g, delta, _ = s.points()
    np.testing.assert_array_equal(ds["k_tilde"], k)
    np.testing.assert_array_equal(ds["point_g_tilde"], g)
    np.testing.assert_array_equal(ds["delta"], delta)
    sg, sk = s.saddle_nodes
    np.testing.assert_array_equal(ds["saddle_node_g_tilde"], sg)
    np.testing.assert_array_equal(ds["saddle_node_k_tilde"], sk)
    np.testing.assert_array_equal(ds["g_tilde"], [0.1, 0.5])
    assert ds.attrs["stiffness"] == "k_tilde" and ds.attrs["beta"] == 1.25
    roundtrip(ds, tmp_path)
